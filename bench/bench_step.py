"""Step-cost benchmark: raw pymunk against our array API and PettingZoo dicts, side by side.

For 12, 100 and 1,000 robots in a wander arena at the foraging density
(0.225 m^2 per robot), each round times, on the same bodies:

* ``pymunk``: ``space.step`` alone (the physics substeps of one control step);
* ``array``: ``Simulator.step`` through the array API (sensors, radio, task);
* ``dicts``: ``SwarmParallelEnv.step`` with PettingZoo dicts.

Figures are medians over rounds, printed as robot-steps/s and as a ratio
to raw pymunk. Every comparison is timed in rounds, one short run of each
side per round, and its ratio is the median of the rounds' ratios: the
load on a shared machine drifts over seconds (step times here have varied
twofold between runs a minute apart), and two runs in the same round see
much the same load. Also printed: the real-time factor at 12 robots, the
real-time factor of a 10-robot foraging and a 12-robot transport run
driven by the thesis controllers (and of the transport with 4 GPS faults
shut down and with 6 relay bridges, ``bench/fingerprint.py``'s cases, once
every fault has begun), each with its control step over a raw pymunk step
of the same bodies timed in the same rounds, what pymunk's step costs for the same
bodies as bare circles against ours with the drive joints (and so the most
robot-steps/s our physics allows, with nothing else in the step), what the
exogenous detector adds to the
step at 12 and 1,000 robots (twin swarms timed in rounds), and what the compiled
kernels save against their numpy references (``swarm_env/compiled.py``;
the same swarm timed alternately both ways, which the kernels' bit-for-bit
equality allows), and what the two controllers' kernels save against
their numpy steps (``agents/*_kernels.py``, timed the same way), and,
where ``compiled.LIBM_MATH`` lets the controllers run as one kernel, what
that saves against their four. Machines here are shared and noisy: compare
the ratios, not the absolute numbers. Each run appends its figures to
``bench/results.csv`` with the date, the machine and the commit.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time
from collections.abc import Callable

import numpy as np
import pymunk
from result_rows import append_rows

from swarm_env.config import ScenarioConfig
from swarm_env.env import SwarmParallelEnv
from swarm_env.simulator import Simulator

AREA_PER_ROBOT = 1.5**2 / 10
REPEATS = 15
FAULTS_BEGUN_BY = 60.0
"""Simulated seconds by which every fault of the timed fault cases has begun (``bench/fingerprint.py``)."""
MAX_TIME = 24 * 3600.0
"""Simulated seconds before truncation, far beyond what a benchmark steps: at 600 s (the default) the
12-robot comparison's last rounds ran with every PettingZoo agent truncated, so its dicts went unbuilt."""


def scenario(n_robots: int) -> ScenarioConfig:
    return ScenarioConfig(
        name=f"bench{n_robots}",
        task="wander",
        arena_size=math.sqrt(n_robots * AREA_PER_ROBOT),
        n_robots=n_robots,
        starts=None,
        max_time=MAX_TIME,
    )


def steps_per_round(n_robots: int) -> int:
    """Steps each side runs per round: about 4,000 robot-steps, at least 20 steps."""
    return max(20, 4000 // n_robots)


def per_step(fn: Callable[[], None], steps: int) -> float:
    """Seconds per call of ``fn`` over ``steps`` calls."""
    start = time.perf_counter()
    for _ in range(steps):
        fn()
    return (time.perf_counter() - start) / steps


def rounds(sides: list[Callable[[], None]], steps: int, repeats: int) -> tuple[list[float], list[float]]:
    """Time ``sides`` in ``repeats`` rounds of ``steps`` calls each, one side after another.

    Returns each side's median seconds per call, and the median over rounds of each side's time divided
    by the first side's in the same round.
    """
    times = [[per_step(side, steps) for side in sides] for _ in range(repeats)]
    medians = [statistics.median(row[i] for row in times) for i in range(len(sides))]
    ratios = [statistics.median(row[i] / row[0] for row in times) for i in range(len(sides))]
    return medians, ratios


def measure(n_robots: int, repeats: int) -> dict[str, float]:
    env = SwarmParallelEnv(scenario(n_robots))
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    actions = rng.uniform(0.2, 1.0, size=(n_robots, 2))
    action_dict = {agent: actions[i] for i, agent in enumerate(env.possible_agents)}
    steps = steps_per_round(n_robots)
    cfg = env.config
    space = env.sim.world.space
    sub_dt = cfg.dt / cfg.substeps

    def raw() -> None:
        for _ in range(cfg.substeps):
            space.step(sub_dt)

    for _ in range(steps):
        env.step_array(actions)
    (t_raw, t_array, t_dict), (_, x_array, x_dict) = rounds(
        [raw, lambda: env.step_array(actions), lambda: env.step(action_dict)], steps, repeats
    )
    return {"pymunk": t_raw, "array": t_array, "dicts": t_dict, "x_array": x_array, "x_dicts": x_dict, "dt": cfg.dt}


def detector_overhead(n_robots: int, repeats: int) -> tuple[float, float, float]:
    """Median step time without and with the exogenous detector, timed in rounds on twin swarms, and the
    median ratio of the two."""
    from swarm_env.config import DetectorConfig

    plain = scenario(n_robots)
    sims = [Simulator(plain), Simulator(plain.with_overrides(detector=DetectorConfig()))]
    rng = np.random.default_rng(0)
    actions = rng.uniform(0.2, 1.0, size=(n_robots, 2))
    steps = steps_per_round(n_robots)
    for sim in sims:
        sim.reset(0)
        for _ in range(steps):
            sim.step(actions)
    (without, with_detector), (_, ratio) = rounds(
        [lambda sim=sim: sim.step(actions) for sim in sims], steps, repeats
    )
    return without, with_detector, ratio


def bare_bodies_space(world_space: pymunk.Space) -> pymunk.Space:
    """A copy of a world's dynamic bodies and shapes (same masses, positions, velocities, friction, walls)
    with no drive joints, no control bodies and no floor friction joints."""
    space = pymunk.Space()
    space.collision_slop = world_space.collision_slop
    space.iterations = world_space.iterations
    for shape in world_space.shapes:
        source = shape.body
        if source.body_type == pymunk.Body.STATIC:
            copy = pymunk.Segment(space.static_body, shape.a, shape.b, shape.radius)
        else:
            body = pymunk.Body(source.mass, source.moment)
            body.position, body.angle = source.position, source.angle
            body.velocity, body.angular_velocity = source.velocity, source.angular_velocity
            copy = pymunk.Circle(body, shape.radius)
            space.add(body)
        copy.friction = shape.friction
        space.add(copy)
    return space


def drive_joint_cost(n_robots: int, repeats: int) -> tuple[float, float, float]:
    """Median pymunk step time of the same bodies without and with the drive and floor joints, timed in
    rounds, and the median ratio (the joints give motors a force limit and keep overlaps under 5 mm)."""
    env = SwarmParallelEnv(scenario(n_robots))
    env.reset(seed=0)
    actions = np.random.default_rng(0).uniform(0.2, 1.0, size=(n_robots, 2))
    steps = steps_per_round(n_robots)
    for _ in range(steps):
        env.step_array(actions)
    cfg = env.config
    ours = env.sim.world.space
    bare = bare_bodies_space(ours)
    sub_dt = cfg.dt / cfg.substeps

    def stepping(space: pymunk.Space) -> Callable[[], None]:
        def step() -> None:
            for _ in range(cfg.substeps):
                space.step(sub_dt)
        return step

    (without, with_joints), (_, ratio) = rounds([stepping(bare), stepping(ours)], steps, repeats)
    return without, with_joints, ratio


def controller_rtf(
    config: ScenarioConfig, seed: int, steps: int, repeats: int, warmup: int = 0
) -> tuple[float, float, float]:
    """Median real-time factor of a scenario run with its thesis controller, over ``repeats`` rounds of
    ``steps`` steps after ``warmup`` untimed ones: (sim + controller, sim alone, and the median over rounds
    of the control step's time over raw pymunk's on the same bodies). Each round also times ``steps`` raw
    pymunk steps of a twin simulator's space (the same bodies, left where its reset put them), so that a
    slow round shows as a slow machine rather than a slow step."""
    from swarm_env.agents.base import Knowledge
    from swarm_env.train.episode import controller_for

    sim = Simulator(config)
    obs = sim.reset(seed)
    controller = controller_for(config.task)
    controller.reset(Knowledge.from_config(config), sim.rng)
    twin = Simulator(config)
    twin.reset(seed)
    space, sub_dt = twin.world.space, config.dt / config.substeps
    for _ in range(warmup):
        command = controller.act(obs, sim.radio.inbox)
        obs, _, _, _ = sim.step(command.wheels, command.payload)
    times, sim_times, over_raw = [], [], []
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
        raw = per_step(lambda: [space.step(sub_dt) for _ in range(config.substeps)], steps)
        over_raw.append(times[-1] / raw)
    return config.dt / statistics.median(times), config.dt / statistics.median(sim_times), statistics.median(over_raw)


def fault_case_rtf(case: str, steps: int, repeats: int) -> tuple[float, float, float]:
    """:func:`controller_rtf` of one of ``bench/fingerprint.py``'s fault cases, timed once every fault has
    begun (the onsets are uniform in the first 60 s)."""
    from fingerprint import CASES

    from swarm_env.registry import scenario_config

    scenario_id, n_robots, seed, _, overrides = CASES[case]
    config = scenario_config(scenario_id, n_robots=n_robots, **overrides)
    return controller_rtf(config, seed, steps, repeats, warmup=round(FAULTS_BEGUN_BY / config.dt))


def compiled_saving(n_robots: int, repeats: int) -> tuple[float, float, float]:
    """Median step time with the numpy references and with the compiled kernels, on one swarm, timed in
    rounds, and the median ratio of the two (references over kernels)."""
    from swarm_env import compiled

    sim = Simulator(scenario(n_robots))
    sim.reset(0)
    actions = np.random.default_rng(0).uniform(0.2, 1.0, size=(n_robots, 2))
    steps = steps_per_round(n_robots)
    for _ in range(steps):
        sim.step(actions)
    original = compiled.ENABLED

    def stepping(enabled: bool) -> Callable[[], None]:
        def step() -> None:
            compiled.ENABLED = enabled
            sim.step(actions)
        return step

    try:
        (reference, kernels), (_, ratio) = rounds([stepping(False), stepping(True)], steps, repeats)
    finally:
        compiled.ENABLED = original
    return reference, kernels, 1.0 / ratio


def controller_saving(
    scenario_id: str, n_robots: int, repeats: int, switch: str = "ENABLED"
) -> tuple[float, float, float]:
    """Median time of a control step (controller and simulator) with ``compiled.<switch>`` off for the
    controller and with it on, on one run timed in rounds, and the median ratio of the two (off over on).
    ``ENABLED`` compares the controller's numpy step with its kernels; ``LIBM_MATH`` its four kernels
    with its one-kernel step. The simulator keeps the switch as it was throughout."""
    import swarm_env
    from swarm_env import compiled
    from swarm_env.agents.base import Knowledge
    from swarm_env.train.episode import controller_for

    config = swarm_env.scenario_config(scenario_id, n_robots=n_robots)
    sim = Simulator(config)
    run = {"obs": sim.reset(0)}
    controller = controller_for(config.task)
    controller.reset(Knowledge.from_config(config), sim.rng)
    original = getattr(compiled, switch)

    def stepping(on: bool) -> Callable[[], None]:
        def step() -> None:
            setattr(compiled, switch, on)
            command = controller.act(run["obs"], sim.radio.inbox)
            setattr(compiled, switch, original)
            run["obs"], _, _, _ = sim.step(command.wheels, command.payload)
        return step

    try:
        for _ in range(200):
            stepping(True)()
        (off, on), (_, ratio) = rounds([stepping(False), stepping(True)], 250, repeats)
    finally:
        setattr(compiled, switch, original)
    return off, on, 1.0 / ratio


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=REPEATS)
    parser.add_argument("--robots", type=int, nargs="+", default=[12, 100, 1000])
    args = parser.parse_args()
    rows: list[dict[str, object]] = []

    def note(benchmark: str, side: str, value: float, unit: str, ratio: float | None = None, to: str = "") -> None:
        rows.append({"benchmark": benchmark, "side": side, "value": round(value, 3), "unit": unit,
                     "ratio": None if ratio is None else round(ratio, 3), "ratio_to": to, "repeats": args.repeats})

    print(f"median of {args.repeats} rounds; robot-steps/s (step time over raw pymunk's, median round)")
    print(f"{'robots':>7} {'pymunk us':>10} {'array us':>10} {'array rs/s':>11} {'x pymunk':>9} "
          f"{'dicts us':>10} {'dicts rs/s':>11} {'x pymunk':>9}")
    results = {}
    for n in args.robots:
        r = measure(n, args.repeats)
        results[n] = r
        print(f"{n:>7} {r['pymunk'] * 1e6:>10.1f} {r['array'] * 1e6:>10.1f} {n / r['array']:>11.0f} "
              f"{r['x_array']:>9.1f} {r['dicts'] * 1e6:>10.1f} {n / r['dicts']:>11.0f} "
              f"{r['x_dicts']:>9.1f}")
        note("step", f"raw pymunk, {n} robots", n / r["pymunk"], "robot-steps/s")
        note("step", f"array API, {n} robots", n / r["array"], "robot-steps/s", r["x_array"], "raw pymunk step")
        note("step", f"PettingZoo dicts, {n} robots", n / r["dicts"], "robot-steps/s", r["x_dicts"], "raw pymunk step")
    if 12 in results:
        r = results[12]
        print(f"real-time factor at 12 robots: array {r['dt'] / r['array']:.0f}x, dicts {r['dt'] / r['dicts']:.0f}x")
        note("real_time_factor", "array API, 12 robots", r["dt"] / r["array"], "x real time")
    if 100 in results and 1000 in results:
        ratio = (results[1000]["array"] / 1000) / (results[100]["array"] / 100)
        print(f"per-robot cost at 1000 robots / at 100 robots: {ratio:.2f}")
        note("per_robot_cost", "1000 robots", ratio, "x", ratio, "100 robots, per robot")
    print("pymunk alone: the same bodies as bare circles / with our drive and floor joints")
    for n in (12, 1000):
        without, with_joints, ratio = drive_joint_cost(n, args.repeats)
        print(f"  {n:>5} robots: {without * 1e6:.0f} us / {with_joints * 1e6:.0f} us, median round {ratio:.2f}x; "
              f"our pymunk step alone caps the array API at {n / with_joints / 1e3:.0f} k robot-steps/s")
        note("drive_joints", f"{n} robots", n / with_joints, "robot-steps/s", ratio, "bare circles' pymunk step")
    print("exogenous detector (no faults, every packet checked): step without / with it")
    for n in (12, 1000):
        without, with_detector, ratio = detector_overhead(n, args.repeats)
        print(f"  {n:>5} robots: {without * 1e6:.0f} us / {with_detector * 1e6:.0f} us, "
              f"median round {100 * (ratio - 1):+.0f} %")
        note("detector_cost", f"{n} robots", with_detector * 1e6, "us/step", ratio, "step without the detector")
    print("compiled kernels: step with the numpy references / with the kernels")
    for n in (12, 1000):
        reference, kernels, ratio = compiled_saving(n, args.repeats)
        print(f"  {n:>5} robots: {reference * 1e6:.0f} us / {kernels * 1e6:.0f} us, median round {ratio:.2f}x")
        note("kernel_saving", f"{n} robots", kernels * 1e6, "us/step", ratio, "numpy references' step")
    print("real-time factor with the thesis controllers, one core (controller + simulator; simulator alone),")
    print("  and the control step over raw pymunk's on the same bodies, timed in the same rounds:")
    import swarm_env

    for scenario_id, n in (("Foraging-v0", 10), ("Transport-v0", 12)):
        config = swarm_env.scenario_config(scenario_id, n_robots=n)
        total, alone, over_raw = controller_rtf(config, 0, steps=500, repeats=args.repeats)
        print(f"  {scenario_id} {n} robots: {total:.0f}x ({alone:.0f}x), {over_raw:.1f}x raw pymunk")
        note("controller_rtf", f"{scenario_id} {n} robots", total, "x real time", over_raw, "raw pymunk step")
    for case, label in (("transport12_shutdown", "4 GPS faults shut down"), ("transport12_bridge", "6 relay bridges")):
        total, alone, over_raw = fault_case_rtf(case, steps=200, repeats=args.repeats)
        print(f"  Transport-v0 12 robots, {label}: {total:.0f}x ({alone:.0f}x), {over_raw:.1f}x raw pymunk")
        note("controller_rtf", f"Transport-v0 12 robots, {label}", total, "x real time", over_raw, "raw pymunk step")
    print("thesis controllers: control step with the controller's numpy step / with its kernels")
    for scenario_id, n in (("Foraging-v0", 10), ("Transport-v0", 12)):
        reference, kernels, ratio = controller_saving(scenario_id, n, args.repeats)
        print(f"  {scenario_id} {n} robots: {reference * 1e6:.0f} us / {kernels * 1e6:.0f} us, "
              f"median round {ratio:.2f}x")
        note("controller_kernel_saving", f"{scenario_id} {n} robots", kernels * 1e6, "us/step", ratio,
             "controller's numpy step")
    from swarm_env import compiled

    if not compiled.LIBM_MATH:
        print("thesis controllers: four kernels each (numpy's sin, cos and arctan2 are not libm's here)")
    else:
        print("thesis controllers: control step with four kernels / with the one-kernel step (compiled.LIBM_MATH)")
        for scenario_id, n in (("Foraging-v0", 10), ("Transport-v0", 12)):
            split, one, ratio = controller_saving(scenario_id, n, args.repeats, "LIBM_MATH")
            print(f"  {scenario_id} {n} robots: {split * 1e6:.0f} us / {one * 1e6:.0f} us, median round {ratio:.2f}x")
            note("one_kernel_saving", f"{scenario_id} {n} robots", one * 1e6, "us/step", ratio, "four kernels")
    append_rows(rows)


if __name__ == "__main__":
    main()
