"""Where the foragers' time goes as the swarm grows: the search for each object and its push.

For each swarm size of the ``chapter4`` preset asked for, over seeds 0 to N-1, the thesis's foragers
run to completion and each of the six objects is followed: when a robot first pushes it (a robot in
the push state whose target lies within ``SAME_OBJECT`` of it), when it reaches the destination strip,
how many pushes it took, and how many robots, on average, approached or circled it while it was
undelivered. Printed per size: the medians of the first two and of the time between them (with its
90th percentile), pushes per object and robots approaching per object. Each run appends a row per
size and figure to ``bench/results.csv``.
"""

from __future__ import annotations

import argparse

import numpy as np
from result_rows import append_rows

from swarm_env.agents.base import Knowledge
from swarm_env.agents.forager_rules import ALIGN, APPROACH, PUSH, SAME_OBJECT
from swarm_env.registry import scenario_config
from swarm_env.simulator import Simulator
from swarm_env.train.episode import controller_for
from swarm_env.train.presets import PRESETS


def follow(n_robots: int, seed: int) -> dict[str, np.ndarray | float]:
    """One chapter 4 run of ``n_robots``: each object's first push and delivery time (s), the pushes
    started, and the mean number of robots approaching each object while it was undelivered."""
    preset = PRESETS["chapter4"]
    config = scenario_config(preset.scenario, n_robots=n_robots, **preset.conditions["no_faults"])
    sim = Simulator(config)
    controller = controller_for(config.task)
    obs = sim.reset(seed)
    controller.reset(Knowledge.from_config(config), sim.rng)
    n_objects = len(sim.task.delivered)
    first_push = np.full(n_objects, np.nan)
    approaching = np.zeros(n_objects)
    undelivered_steps = np.zeros(n_objects)
    pushes = 0
    before = controller.state.copy()
    while True:
        command = controller.act(obs, sim.radio.inbox)
        obs, _, _, truncated = sim.step(command.wheels, command.payload)
        state = controller.state
        pushes += int(np.count_nonzero((state == PUSH) & (before != PUSH)))
        gap = controller.target[:, None, :] - sim.world.object_pos[None]
        near = np.hypot(gap[..., 0], gap[..., 1]) < SAME_OBJECT
        pushing = ((state == PUSH)[:, None] & near).any(axis=0)
        first_push[np.isnan(first_push) & pushing] = sim.time
        live = ~sim.task.delivered
        approaching += (np.isin(state, (APPROACH, ALIGN))[:, None] & near).sum(axis=0) * live
        undelivered_steps += live
        before = state.copy()
        if sim.task.completed or truncated.all():
            break
    return {"first_push": first_push, "delivered": sim.task.delivery_time, "pushes": pushes / n_objects,
            "approaching": float(np.mean(approaching / np.maximum(undelivered_steps, 1)))}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", type=int, nargs="+", default=[7, 20])
    parser.add_argument("--seeds", type=int, default=10)
    args = parser.parse_args()
    rows = []
    print(f"seeds 0-{args.seeds - 1}; medians over objects")
    print(f"{'robots':>7} {'first push s':>13} {'push to strip s':>16} {'p90':>6} {'pushes/object':>14} "
          f"{'approaching/object':>19}")
    for n in args.robots:
        runs = [follow(n, seed) for seed in range(args.seeds)]
        first = np.concatenate([r["first_push"] for r in runs])
        push = np.concatenate([r["delivered"] - r["first_push"] for r in runs])
        figures = {"first push": (float(np.nanmedian(first)), "s"),
                   "push to strip": (float(np.nanmedian(push)), "s"),
                   "push to strip, p90": (float(np.nanpercentile(push, 90)), "s"),
                   "pushes per object": (float(np.mean([r["pushes"] for r in runs])), "pushes"),
                   "approaching per object": (float(np.mean([r["approaching"] for r in runs])), "robots")}
        values = [v for v, _ in figures.values()]
        print(f"{n:>7} {values[0]:>13.1f} {values[1]:>16.1f} {values[2]:>6.1f} {values[3]:>14.1f} {values[4]:>19.2f}")
        for name, (value, unit) in figures.items():
            rows.append({"benchmark": "forager_pushes", "side": f"{name}, {n} robots", "value": round(value, 3),
                         "unit": unit, "repeats": args.seeds})
    append_rows(rows)


if __name__ == "__main__":
    main()
