"""Trajectory fingerprints: a hash of every step of five canonical runs.

A speed change that claims to leave results alone (a compiled kernel, a
reordered numpy expression) should leave these hashes unchanged: run this
before and after the change on the same machine and compare. The runs cover
the paths the stored results depend on: 12 transporters, the same with 4
GPS faults shut down and with 6 relay bridges, 10 foragers with 3 pushed
aside, and noisy wandering robots with a GPS bias. Each line gives the
case; one hash of every step's observations, true robot poses and object
positions, and of the detection events; the number of events; and the
number of steps run.

The hashes are of floating-point bits, so they are comparable only on one
machine and one numpy build (numpy's SIMD paths differ between CPUs).
"""

from __future__ import annotations

import argparse
import hashlib
from typing import Any

import numpy as np

from swarm_env.agents.base import Knowledge
from swarm_env.registry import scenario_config
from swarm_env.simulator import Simulator
from swarm_env.train.episode import controller_for
from swarm_env.train.presets import NOISY

FAULTS_EARLY = {"device": "gps", "mode": "noise", "onset": "uniform", "onset_time": 60.0}
CASES: dict[str, tuple[str, int, int, int, dict[str, Any]]] = {
    "transport12": ("Transport-v0", 12, 3, 25_000, {}),
    "transport12_shutdown": (
        "Transport-v0", 12, 1, 8_000, {"faults": [{**FAULTS_EARLY, "count": 4}], "detector": {"recovery": "shutdown"}}
    ),
    "transport12_bridge": (
        "Transport-v0", 12, 2, 8_000, {"faults": [{**FAULTS_EARLY, "count": 6}], "detector": {"recovery": "bridge"}}
    ),
    "forage10_push": (
        "Foraging-v0", 10, 4, 3_000,
        {"radio": {"range": 2.2}, "faults": [{"device": "gps", "mode": "noise", "count": 3, "onset": "fixed",
                                              "onset_time": 0.0}], "detector": {"recovery": "push"}},
    ),
    "wander_noisy": (
        "Wander-v0", 10, 5, 3_000,
        {**NOISY, "faults": [{"device": "gps", "mode": "bias", "magnitude": 0.3, "count": 1, "onset": "uniform",
                              "onset_time": 10.0}], "detector": {}},
    ),
}
"""Case name: (scenario id, robots, seed, control steps unless the task ends first, config overrides). The
transport run goes to completion (deliveries, lane changes and backing off are then all exercised)."""


def fingerprint(case: str, steps: int | None = None) -> tuple[str, int, int]:
    """The hash of ``case``'s steps (``steps`` of them if given; fewer if the task ends first), its event
    count and the number of steps run."""
    scenario, n_robots, seed, case_steps, overrides = CASES[case]
    steps = case_steps if steps is None else steps
    config = scenario_config(scenario, n_robots=n_robots, **overrides)
    sim = Simulator(config)
    controller = controller_for(config.task)
    obs = sim.reset(seed)
    controller.reset(Knowledge.from_config(config), sim.rng)
    digest = hashlib.blake2b(digest_size=8)
    for _ in range(steps):
        command = controller.act(obs, sim.radio.inbox)
        obs, _, terminated, truncated = sim.step(command.wheels, command.payload)
        digest.update(np.ascontiguousarray(obs).tobytes())
        digest.update(np.ascontiguousarray(sim.ground_truth()["pose"]).tobytes())
        digest.update(np.ascontiguousarray(sim.world.object_pos).tobytes())
        if sim.task.completed or truncated.all() or terminated.all():
            break
    for event in sim.events:
        digest.update(repr(event).encode())
    return digest.hexdigest(), len(sim.events), sim.steps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=None, help="control steps per case (default: each case's own)")
    parser.add_argument("cases", nargs="*", default=list(CASES), help=f"some of {list(CASES)}")
    args = parser.parse_args()
    for case in args.cases:
        digest, events, steps = fingerprint(case, args.steps)
        print(f"{case:22s} {digest} {events:4d} events {steps:6d} steps", flush=True)


if __name__ == "__main__":
    main()
