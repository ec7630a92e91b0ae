"""One episode with the thesis controllers, and its metrics as tidy rows.

Metrics (thesis 4.1): completion time, distance travelled and energy
expended, per robot and per swarm, plus per-object delivery times.
Distance is given twice: from true positions (odometry the simulator
knows) and integrated from each robot's GPS readings, as the thesis did
(its Table C.1 shows what that does with a faulty GPS).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from tqdm import tqdm

from swarm_env import plugins
from swarm_env.agents.base import Command, Controller, Knowledge, Policy, ReportsStats
from swarm_env.agents.learned import wander_slot
from swarm_env.agents.wander import BraitenbergWander
from swarm_env.config import ScenarioConfig
from swarm_env.radio import Inbox
from swarm_env.simulator import Simulator
from swarm_env.tasks import for_task
from swarm_env.train.detection import events_json, robot_detection, run_detection


class WanderController:
    """The wander slot as a full controller (no messages): Braitenberg unless ``wander`` is given."""

    def __init__(self, wander: Policy | None = None) -> None:
        self.wander = wander

    def reset(self, knowledge: Knowledge, rng: np.random.Generator) -> None:
        self.policy = self.wander or BraitenbergWander.of(knowledge)
        self.payload = np.zeros((knowledge.n_robots, knowledge.payload_size))

    def act(self, obs: np.ndarray, inbox: Inbox) -> Command:
        return Command(wheels=self.policy(obs), payload=self.payload)


PROGRESS_EVERY = 64
"""Steps between updates of ``run_episode``'s progress bar."""


def controller_for(task: str, wander: Policy | None = None) -> Controller:
    """The scripted controller of the scenario that runs ``task`` (its ``SCENARIO.controller``), with
    ``wander`` in its wander slot (``None``: Braitenberg). A scenario without one is the wander slot alone."""
    scenario = for_task(task)
    if scenario.controller is None:
        return WanderController(wander)
    return plugins.resolve(scenario.controller, f"{scenario.id} controller", ("reset", "act"))(wander)


@dataclass
class EpisodeResult:
    """What one run produced: a run row, robot rows, and the frames if recorded."""

    run: dict[str, Any]
    robots: list[dict[str, Any]]
    frames: list[np.ndarray] = field(default_factory=list)


def run_episode(
    config: ScenarioConfig,
    seed: int,
    controller: Controller | None = None,
    frame_every: int = 0,
    labels: dict[str, Any] | None = None,
    progress: bool = False,
) -> EpisodeResult:
    """Run one episode to completion or ``max_time``; ``frame_every > 0`` records rgb frames, and
    ``progress`` shows a bar of simulated seconds."""
    sim = Simulator(config)
    controller = controller or controller_for(config.task, wander_slot(config))
    obs = sim.reset(seed)
    controller.reset(Knowledge.from_config(config), sim.rng)
    renderer = None
    frames: list[np.ndarray] = []
    if frame_every > 0:
        from swarm_env.render import Renderer

        renderer = Renderer(config, human=False)
        frames.append(renderer.draw(sim))
    bar = tqdm(total=round(config.max_time, 1), unit="sim s", disable=not progress, leave=False,
               bar_format="{l_bar}{bar}| {n:.1f}/{total:.1f} sim s [{elapsed}<{remaining}]")
    start = time.perf_counter()
    while True:
        command = controller.act(obs, sim.radio.inbox)
        obs, _, terminated, truncated = sim.step(command.wheels, command.payload)
        if renderer is not None and sim.steps % frame_every == 0:
            frames.append(renderer.draw(sim))
        if progress and sim.steps % PROGRESS_EVERY == 0:
            bar.update(sim.time - bar.n)
        if sim.task.completed or truncated.all() or terminated.all():
            break
    wall = time.perf_counter() - start
    bar.close()
    if renderer is not None:
        renderer.close()
    return _result(config, seed, sim, controller, wall, labels or {}, frames)


def _result(
    config: ScenarioConfig,
    seed: int,
    sim: Simulator,
    controller: Controller,
    wall: float,
    labels: dict[str, Any],
    frames: list[np.ndarray],
) -> EpisodeResult:
    truth = sim.ground_truth()
    n = config.n_robots
    info = sim.task.info()
    delivered = info.get("delivery_times", {})
    base = {**labels, "scenario": config.name, "n_robots": n, "seed": seed}
    run = {
        **base,
        "completed": bool(sim.task.completed),
        "outcome": "completed" if sim.task.completed else "not completed (time cap)",
        "time_s": float(sim.time),
        "max_time_s": float(config.max_time),
        "distance_per_robot_m": float(truth["distance"].mean()),
        "gps_distance_per_robot_m": float(truth["gps_distance"].mean()),
        "energy_per_robot_j": float(truth["energy_used"].mean()),
        "distance_swarm_m": float(truth["distance"].sum()),
        "gps_distance_swarm_m": float(truth["gps_distance"].sum()),
        "energy_swarm_j": float(truth["energy_used"].sum()),
        "power_per_robot_w": float(truth["energy_used"].mean() / sim.time),
        "objects_delivered": len(delivered),
        "delivery_times_s": [delivered[i] for i in sorted(delivered)],
        "steps": int(sim.steps),
        "wall_s": wall,
        "relayed_packets": int(sim.radio.relayed.sum()),
    }
    if isinstance(controller, ReportsStats):
        run.update(controller.stats())
    detection = robot_detection(sim.events, truth["faults"], n, truth["flat_at"], truth["met_at"], truth["push_gap"])
    if config.faults or config.detector is not None:
        run.update(run_detection(detection, sim.time))
        run["events"] = events_json(sim.events)
    robots = [
        {
            **base,
            "distance_m": float(truth["distance"][i]),
            "gps_distance_m": float(truth["gps_distance"][i]),
            "energy_j": float(truth["energy_used"][i]),
            **detection[i],
        }
        for i in range(n)
    ]
    return EpisodeResult(run=run, robots=robots, frames=frames)
