"""Step-cost benchmark: raw pymunk against our array API and PettingZoo dicts, side by side.

For 12, 100 and 1,000 robots in a wander arena at the foraging density
(0.225 m^2 per robot), each repeat times, on the same bodies:

* ``pymunk``: ``space.step`` alone (the physics substeps of one control step);
* ``array``: ``Simulator.step`` through the array API (sensors, radio, task);
* ``dicts``: ``SwarmParallelEnv.step`` with PettingZoo dicts.

Figures are medians over repeats, printed as robot-steps/s and as a ratio
to raw pymunk, plus the real-time factor at 12 robots, and the real-time
factor of a 10-robot foraging and a 12-robot transport run driven by the
thesis controllers, and what the exogenous detector adds to the step at 12
and 1,000 robots (twin swarms timed alternately), and what the compiled
kernels save against their numpy references (``swarm_env/compiled.py``;
the same swarm timed alternately both ways, which the kernels' bit-for-bit
equality allows). Machines here are shared and noisy: compare the ratios,
not the absolute numbers.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time
from collections.abc import Callable

import numpy as np

from swarm_env.config import ScenarioConfig
from swarm_env.env import SwarmParallelEnv
from swarm_env.simulator import Simulator

AREA_PER_ROBOT = 1.5**2 / 10


def scenario(n_robots: int) -> ScenarioConfig:
    return ScenarioConfig(
        name=f"bench{n_robots}",
        task="wander",
        arena_size=math.sqrt(n_robots * AREA_PER_ROBOT),
        n_robots=n_robots,
        starts=None,
    )


def per_step(fn: Callable[[], None], steps: int, repeats: int) -> float:
    """Median seconds per call of ``fn`` over ``repeats`` runs of ``steps`` calls."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(steps):
            fn()
        times.append((time.perf_counter() - start) / steps)
    return statistics.median(times)


def measure(n_robots: int, repeats: int) -> dict[str, float]:
    env = SwarmParallelEnv(scenario(n_robots))
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    actions = rng.uniform(0.2, 1.0, size=(n_robots, 2))
    action_dict = {agent: actions[i] for i, agent in enumerate(env.possible_agents)}
    steps = max(20, 4000 // n_robots)
    cfg = env.config
    space = env.sim.world.space
    sub_dt = cfg.dt / cfg.substeps

    def raw() -> None:
        for _ in range(cfg.substeps):
            space.step(sub_dt)

    for _ in range(steps):
        env.step_array(actions)
    t_raw = per_step(raw, steps, repeats)
    t_array = per_step(lambda: env.step_array(actions), steps, repeats)
    t_dict = per_step(lambda: env.step(action_dict), steps, repeats)
    return {"pymunk": t_raw, "array": t_array, "dicts": t_dict, "dt": cfg.dt}


def detector_overhead(n_robots: int, repeats: int) -> tuple[float, float]:
    """Median step time without and with the exogenous detector, timed alternately on twin swarms."""
    from swarm_env.config import DetectorConfig

    plain = scenario(n_robots)
    sims = [Simulator(plain), Simulator(plain.with_overrides(detector=DetectorConfig()))]
    rng = np.random.default_rng(0)
    actions = rng.uniform(0.2, 1.0, size=(n_robots, 2))
    steps = max(20, 4000 // n_robots)
    for sim in sims:
        sim.reset(0)
        for _ in range(steps):
            sim.step(actions)
    times: list[list[float]] = [[], []]
    for _ in range(repeats):
        for which, sim in enumerate(sims):
            times[which].append(per_step(lambda sim=sim: sim.step(actions), steps, 1))
    return statistics.median(times[0]), statistics.median(times[1])


def controller_rtf(scenario_id: str, n_robots: int, steps: int, repeats: int) -> tuple[float, float]:
    """Median real-time factor of a scenario run with its thesis controller: (sim + controller, sim alone)."""
    import swarm_env
    from agents.base import Knowledge
    from train.episode import controller_for

    config = swarm_env.scenario_config(scenario_id, n_robots=n_robots)
    sim = Simulator(config)
    obs = sim.reset(0)
    controller = controller_for(config.task)
    controller.reset(Knowledge.from_config(config), sim.rng)
    times, sim_times = [], []
    for _ in range(repeats):
        sim_time = 0.0
        start = time.perf_counter()
        for _ in range(steps):
            command = controller.act(obs, sim.radio.inbox)
            t0 = time.perf_counter()
            obs, _, _, _ = sim.step(command.wheels, command.payload)
            sim_time += time.perf_counter() - t0
        times.append((time.perf_counter() - start) / steps)
        sim_times.append(sim_time / steps)
    return config.dt / statistics.median(times), config.dt / statistics.median(sim_times)


def compiled_saving(n_robots: int, repeats: int) -> tuple[float, float]:
    """Median step time with the numpy references and with the compiled kernels, on one swarm."""
    from swarm_env import compiled

    sim = Simulator(scenario(n_robots))
    sim.reset(0)
    actions = np.random.default_rng(0).uniform(0.2, 1.0, size=(n_robots, 2))
    steps = max(20, 4000 // n_robots)
    for _ in range(steps):
        sim.step(actions)
    times: list[list[float]] = [[], []]
    original = compiled.ENABLED
    try:
        for _ in range(repeats):
            for which, enabled in enumerate((False, True)):
                compiled.ENABLED = enabled
                times[which].append(per_step(lambda: sim.step(actions), steps, 1))
    finally:
        compiled.ENABLED = original
    return statistics.median(times[0]), statistics.median(times[1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--robots", type=int, nargs="+", default=[12, 100, 1000])
    args = parser.parse_args()
    print(f"median of {args.repeats} repeats; robot-steps/s (ratio of step time to raw pymunk)")
    print(f"{'robots':>7} {'pymunk us':>10} {'array us':>10} {'array rs/s':>11} {'x pymunk':>9} "
          f"{'dicts us':>10} {'dicts rs/s':>11} {'x pymunk':>9}")
    results = {}
    for n in args.robots:
        r = measure(n, args.repeats)
        results[n] = r
        print(f"{n:>7} {r['pymunk'] * 1e6:>10.1f} {r['array'] * 1e6:>10.1f} {n / r['array']:>11.0f} "
              f"{r['array'] / r['pymunk']:>9.1f} {r['dicts'] * 1e6:>10.1f} {n / r['dicts']:>11.0f} "
              f"{r['dicts'] / r['pymunk']:>9.1f}")
    if 12 in results:
        r = results[12]
        print(f"real-time factor at 12 robots: array {r['dt'] / r['array']:.0f}x, dicts {r['dt'] / r['dicts']:.0f}x")
    if 100 in results and 1000 in results:
        ratio = (results[1000]["array"] / 1000) / (results[100]["array"] / 100)
        print(f"per-robot cost at 1000 robots / at 100 robots: {ratio:.2f}")
    print("exogenous detector (no faults, every packet checked): step without / with it")
    for n in (12, 1000):
        without, with_detector = detector_overhead(n, args.repeats)
        print(f"  {n:>5} robots: {without * 1e6:.0f} us / {with_detector * 1e6:.0f} us = "
              f"+{100 * (with_detector / without - 1):.0f} %")
    print("compiled kernels: step with the numpy references / with the kernels")
    for n in (12, 1000):
        reference, kernels = compiled_saving(n, args.repeats)
        print(f"  {n:>5} robots: {reference * 1e6:.0f} us / {kernels * 1e6:.0f} us = {reference / kernels:.2f}x")
    print("real-time factor with the thesis controllers, one core (controller + simulator; simulator alone):")
    for scenario_id, n in (("Foraging-v0", 10), ("Transport-v0", 12)):
        total, alone = controller_rtf(scenario_id, n, steps=500, repeats=args.repeats)
        print(f"  {scenario_id} {n} robots: {total:.0f}x ({alone:.0f}x)")


if __name__ == "__main__":
    main()
