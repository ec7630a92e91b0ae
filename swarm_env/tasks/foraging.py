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

import numba
import numpy as np

from swarm_env import compiled
from swarm_env.config import ObjectConfig, ScenarioConfig, ZoneConfig
from swarm_env.physics.zones import inside_zone
from swarm_env.tasks.base import Scenario
from swarm_env.tasks.base import delivered_at as _delivered_at
from swarm_env.tasks.layouts import robot_starts

if TYPE_CHECKING:
    from swarm_env.views import TaskView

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


WANDER_SPEED = 0.10
"""m/s: the foragers' wander speed with nothing in sight. The thesis's foragers covered 0.098-0.104 m of
distance per second of task at every swarm size (Tables B.1-B.12: one robot that pushes most of the time
and twenty that mostly wander, alike), faster than eq. A.1's offset of 500 units (0.065 m/s) lets any
robot drive."""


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
        wander_speed=WANDER_SPEED,
    )
    return base.with_overrides(**overrides)


class ForagingTask:
    """Deliver every cylinder to the destination strip."""

    def __init__(self) -> None:
        self.completed = False
        self.delivered = np.zeros(0, dtype=bool)
        self.delivery_time = np.zeros(0)

    def reset(self, view: TaskView) -> None:
        self.completed = False
        self.delivered = np.zeros(view.n_objects, dtype=bool)
        self.delivery_time = np.full(view.n_objects, np.nan)
        self._zone = view.zones.index("destination")

    def step(self, view: TaskView) -> np.ndarray:
        """Mark the cylinders delivered this step (in place); every robot's reward, the number delivered."""
        if compiled.ENABLED:
            n_new = _deliveries_compiled(
                view.object_positions, *view.zones.geometry, self._zone, self.delivered, self.delivery_time, view.time
            )
        else:
            n_new = self.deliveries_numpy(view.zones.contains(view.object_positions), view.time)
        if n_new or not len(self.delivered):
            self.completed = np.count_nonzero(self.delivered) == len(self.delivered)
        return np.full(view.n_robots, float(n_new))

    def deliveries_numpy(self, inside: np.ndarray, time: float) -> int:
        """The numpy reference of the step's kernel: ``inside`` is (cylinders, zones) from
        ``ZoneMap.contains``; returns how many were newly delivered."""
        new = inside[:, self._zone] & ~self.delivered
        self.delivered |= new
        self.delivery_time[new] = time
        return int(np.count_nonzero(new))

    def info(self) -> dict[str, Any]:
        return {"delivered": int(self.delivered.sum()), "delivery_times": _delivered_at(self.delivery_time)}


@numba.njit(cache=True)
def _deliveries_compiled(
    points: np.ndarray,
    is_circle: np.ndarray,
    centre: np.ndarray,
    half: np.ndarray,
    radius: np.ndarray,
    zone: int,
    delivered: np.ndarray,
    delivery_time: np.ndarray,
    time: float,
) -> int:
    """:meth:`ForagingTask.deliveries_numpy` with the zone test, as one loop over cylinders."""
    n_new = 0
    for c in range(points.shape[0]):
        if not delivered[c] and inside_zone(points[c, 0], points[c, 1], zone, is_circle, centre, half, radius):
            delivered[c] = True
            delivery_time[c] = time
            n_new += 1
    return n_new


SCENARIO = Scenario(
    id="Foraging-v0",
    task="foraging",
    config=config,
    task_class=ForagingTask,
    zones=("destination",),
    controller="swarm_env.agents.forager:Forager",
)
