"""Foraging in the 1.5 m arena (thesis 3.3, 4.2).

Six 100 mm red cylinders are to be pushed into the 1.5 x 0.2 m destination
strip along the bottom (+y) edge. A cylinder counts as delivered once its
centre is in the strip; the task completes when all six are. Every robot
gets +1 for each cylinder delivered in the step (a shared team reward).

The cylinders' start positions were in a figure lost from the thesis text;
``OBJECT_POSITIONS`` is our choice, clear of all 20 robot starts (Table A.1).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from swarm_env.config import ObjectConfig, ScenarioConfig, ZoneConfig
from swarm_env.tasks.base import delivered_at as _delivered_at
from swarm_env.tasks.layouts import robot_starts

if TYPE_CHECKING:
    from swarm_env.simulator import Simulator

ARENA_SIZE = 1.5
OBJECT_POSITIONS = ((0.3, 0.5), (0.75, 0.3), (1.2, 0.6), (0.25, 1.1), (0.7, 1.05), (1.05, 1.0))
DESTINATION = ZoneConfig(
    name="destination",
    shape="rect",
    center=(0.75, 1.4),
    size=(1.5, 0.2),
    reflectance=0.6,
    colour=(196, 164, 120),
)


def config(**overrides: Any) -> ScenarioConfig:
    """The thesis's foraging scenario (10 robots unless overridden)."""
    base = ScenarioConfig(
        name="foraging",
        task="foraging",
        arena_size=ARENA_SIZE,
        n_robots=10,
        starts=robot_starts("foraging_1.5m"),
        zones=(DESTINATION,),
        objects=ObjectConfig(positions=OBJECT_POSITIONS, radius=0.05, mass=0.05, colour="red"),
        max_time=600.0,
    )
    return base.with_overrides(**overrides)


class ForagingTask:
    """Deliver every cylinder to the destination strip."""

    def __init__(self) -> None:
        self.completed = False
        self.delivered = np.zeros(0, dtype=bool)
        self.delivery_time = np.zeros(0)

    def reset(self, sim: Simulator) -> None:
        self.completed = False
        self.delivered = np.zeros(sim.world.n_objects, dtype=bool)
        self.delivery_time = np.full(sim.world.n_objects, np.nan)
        self._zone = sim.zones.index("destination")

    def step(self, sim: Simulator) -> np.ndarray:
        inside = sim.zones.contains(sim.world.object_pos)[:, self._zone]
        new = inside & ~self.delivered
        self.delivered |= new
        self.delivery_time[new] = sim.time
        self.completed = np.count_nonzero(self.delivered) == len(self.delivered)
        return np.full(sim.n_robots, float(np.count_nonzero(new)))

    def info(self) -> dict[str, Any]:
        return {"delivered": int(self.delivered.sum()), "delivery_times": _delivered_at(self.delivery_time)}
