"""Where one array-API step spends its time, stage by stage, as shares of the whole step.

Wraps the simulator's stages (physics, sensors, radio, observations,
battery) with timers, runs the ``bench_step`` wander scenario, and prints
each stage's median share of the step. Stages nest (``sense`` holds the
pair query, the one call that reads IR, ground, GPS and compass and packs
each robot's packet (``robot/sensing.py``; the scenario has no faults), the
camera and the radio, indented); the last row is what
the top-level stages leave of the step (task, detector, and the step's own
bookkeeping).
The timers add about half a microsecond per call, which inflates the
12-robot step by a few per cent; compare shares, not absolute times.

Usage: ``python bench/step_breakdown.py [--robots 12 1000]``.
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections import defaultdict
from collections.abc import Callable
from typing import Any

import numpy as np
from bench_step import scenario

from swarm_env import radio, simulator
from swarm_env.physics import world
from swarm_env.robot import camera, sensing

STAGES: tuple[tuple[Any, str, str], ...] = (
    (world.World, "step", "physics (pymunk + body read)"),
    (world.World, "drive", "drive (body write)"),
    (simulator.Simulator, "_drain_battery", "battery (with contact read)"),
    (simulator.Simulator, "_sense", "sense"),
    (simulator, "Neighbours", "  pair query"),
    (sensing, "read", "  IR, ground, GPS, compass"),
    (camera, "sense", "  camera"),
    (radio.Radio, "step", "  radio"),
    (simulator.Simulator, "observe", "observe"),
)


def _timed(function: Callable[..., Any], label: str, spent: dict[str, float]) -> Callable[..., Any]:
    def timed(*args: Any, **kwargs: Any) -> Any:
        start = time.perf_counter()
        result = function(*args, **kwargs)
        spent[label] += time.perf_counter() - start
        return result

    return timed


def breakdown(n_robots: int, steps: int, repeats: int) -> tuple[float, dict[str, float]]:
    """Median step time (s) and each stage's median share of it, over ``repeats`` runs of ``steps`` steps."""
    spent: dict[str, float] = defaultdict(float)
    originals = [(owner, name, getattr(owner, name)) for owner, name, _ in STAGES]
    for owner, name, label in STAGES:
        setattr(owner, name, _timed(getattr(owner, name), label, spent))
    try:
        sim = simulator.Simulator(scenario(n_robots))
        sim.reset(0)
        actions = np.random.default_rng(0).uniform(0.2, 1.0, size=(n_robots, 2))
        for _ in range(steps):
            sim.step(actions)
        totals, shares = [], defaultdict(list)
        for _ in range(repeats):
            spent.clear()
            start = time.perf_counter()
            for _ in range(steps):
                sim.step(actions)
            total = time.perf_counter() - start
            totals.append(total / steps)
            for _, _, label in STAGES:
                shares[label].append(spent[label] / total)
    finally:
        for owner, name, original in originals:
            setattr(owner, name, original)
    return statistics.median(totals), {label: statistics.median(values) for label, values in shares.items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", type=int, nargs="+", default=[12, 1000])
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    results = {n: breakdown(n, max(20, 4000 // n), args.repeats) for n in args.robots}
    print("share of the array-API step, median of", args.repeats, "repeats")
    print(f"{'stage':30s}" + "".join(f"{n:>8d} rb" for n in args.robots))
    print(f"{'step, us':30s}" + "".join(f"{results[n][0] * 1e6:11.0f}" for n in args.robots))
    for _, _, label in STAGES:
        print(f"{label:30s}" + "".join(f"{results[n][1][label]:10.0%} " for n in args.robots))
    rest = {n: 1.0 - sum(share for label, share in results[n][1].items() if not label.startswith(" "))
            for n in args.robots}
    print(f"{'rest (task, detector, glue)':30s}" + "".join(f"{rest[n]:10.0%} " for n in args.robots))


if __name__ == "__main__":
    main()
