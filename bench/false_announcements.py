"""False announcements of healthy robots per robot-hour, over swarm densities, with and without noise.

Healthy foragers (the thesis controller, detector on, recovery ``shutdown``)
are placed at random (``starts=None``) in the 1.5 m foraging arena, at
densities up to 25 robots per m^2 of floor. Every announcement is false,
since no robot has a fault. Two noise settings: ``default`` (the preset's
sensors and radio) and ``realistic`` (the ``detection`` preset's noise:
GPS sigma 2 cm, 10 % strength noise, 5 % packet loss). A robot counts for
the time it is powered until it is announced.

Printed: announcements, robot-hours and their rate per density and noise,
with the device each false announcement named. Each run appends a row per
cell to ``bench/results.csv``. ``--robots 50 --hours 300`` gives the
dense-swarm figure alone; runs go over both cores.
"""

from __future__ import annotations

import argparse
import collections
import concurrent.futures
import math
import os
from typing import Any

from result_rows import append_rows

ARENA = 1.5
DENSITIES = (5, 10, 15, 22, 25)
"""Robots per m^2 of the 1.5 m arena's floor: 11, 22, 34, 50 and 56 robots."""
NOISE: dict[str, dict[str, Any]] = {
    "default": {},
    "realistic": {"sensors": {"gps_sigma": 0.02}, "radio": {"strength_noise": 0.1, "loss": 0.05}},
}


def one_run(n_robots: int, noise: str, seed: int, max_time: float) -> dict[str, Any]:
    """One healthy run: its robot-hours and the device named by each announcement."""
    import numpy as np

    from swarm_env.agents.base import Knowledge
    from swarm_env.registry import scenario_config
    from swarm_env.simulator import Simulator
    from swarm_env.train.episode import controller_for

    overrides = {**NOISE[noise], "n_robots": n_robots, "starts": None, "max_time": max_time,
                 "detector": {"recovery": "shutdown"}}
    config = scenario_config("Foraging-v0", **overrides)
    sim = Simulator(config)
    controller = controller_for("foraging")
    obs = sim.reset(seed)
    controller.reset(Knowledge.from_config(config), sim.rng)
    alive_s = 0.0
    while True:
        command = controller.act(obs, sim.radio.inbox)
        obs, _, terminated, truncated = sim.step(command.wheels, command.payload)
        alive_s += config.dt * float(np.count_nonzero(~sim.detector.announced & sim.powered))
        if truncated.all() or terminated.all():
            break
    named = [e.device for e in sim.events if e.kind == "diagnosis"]
    times = [round(e.time, 2) for e in sim.events if e.kind == "announcement"]
    robots = [e.robot for e in sim.events if e.kind == "announcement"]
    return {"robot_hours": alive_s / 3600.0, "devices": named, "times": times, "robots": robots, "seed": seed}


def cell(n_robots: int, noise: str, hours: float, run_s: float, workers: int) -> dict[str, Any]:
    """Runs of at most ``run_s`` seconds (a run ends sooner when the foraging completes), seeded 0, 1, ...,
    until ``hours`` robot-hours are simulated."""
    results: list[dict[str, Any]] = []
    with concurrent.futures.ProcessPoolExecutor(workers) as pool:
        while (done := sum(r["robot_hours"] for r in results)) < hours:
            per_run = done / len(results) if results else n_robots * run_s / 3600.0
            runs = max(workers, math.ceil((hours - done) / per_run))
            seeds = range(len(results), len(results) + runs)
            results += pool.map(one_run, [n_robots] * runs, [noise] * runs, seeds, [run_s] * runs)
    runs = len(results)
    devices = collections.Counter(d for r in results for d in r["devices"])
    robot_hours = sum(r["robot_hours"] for r in results)
    false = sum(len(r["devices"]) for r in results)
    examples = [(r["seed"], robot, t) for r in results for robot, t in zip(r["robots"], r["times"], strict=True)]
    return {"robots": n_robots, "noise": noise, "runs": runs, "false": false, "robot_hours": robot_hours,
            "rate": false / robot_hours, "devices": dict(devices), "examples": examples}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", type=int, nargs="*", help="swarm sizes (default: the densities' sizes)")
    parser.add_argument("--noise", nargs="*", default=list(NOISE), choices=list(NOISE))
    parser.add_argument("--hours", type=float, default=20.0, help="robot-hours per cell")
    parser.add_argument("--run-s", type=float, default=120.0, help="simulated seconds per run")
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    args = parser.parse_args()
    sizes = args.robots or [round(d * ARENA**2) for d in DENSITIES]
    print(f"healthy foragers in the {ARENA} m arena, runs of {args.run_s:g} s, detector on (shutdown)")
    rows = []
    for noise in args.noise:
        for n in sizes:
            c = cell(n, noise, args.hours, args.run_s, args.workers)
            print(f"  {n:3d} robots ({n / ARENA**2:4.1f}/m^2), {noise:9}: {c['false']:3d} false in "
                  f"{c['robot_hours']:6.1f} robot-h = {c['rate']:.4f}/h  {c['devices']}  e.g. {c['examples'][:3]}")
            rows.append({"benchmark": "false_announcements_per_robot_hour",
                         "side": f"{n} robots, {noise} noise, {c['false']} in {c['robot_hours']:.1f} robot-h",
                         "value": round(c["rate"], 4), "unit": "per robot-hour", "repeats": c["runs"]})
    append_rows(rows)


if __name__ == "__main__":
    main()
