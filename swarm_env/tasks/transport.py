"""Pairwise container transport in the 5 m arena (thesis 6.1-6.2).

Eight red containers with black collars start at the centre (Table A.3);
each is to pass through the loading circle (top right) and then reach the
collection circle (bottom right). A container counts as collected once its
centre is in the collection circle after having been in the loading circle;
the task completes when all eight are. Robots start in the bottom-left
corner facing north (Table A.2). Every robot gets +0.5 for each container
loaded and +1 for each collected in the step.

The circles' size and exact place were in a lost figure: 0.5 m radius,
0.75 m from the two walls, is our choice.

The step's bookkeeping runs as a compiled kernel equal to its numpy
reference (``swarm_env/compiled.py``).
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
from swarm_env.tasks.layouts import object_positions, robot_starts

if TYPE_CHECKING:
    from swarm_env.views import TaskView

ARENA_SIZE = 5.0
LOADING = ZoneConfig(
    name="loading", shape="circle", center=(4.25, 0.75), radius=0.5, reflectance=0.5, colour=(150, 190, 230)
)
COLLECTION = ZoneConfig(
    name="collection", shape="circle", center=(4.25, 4.25), radius=0.5, reflectance=0.3, colour=(150, 220, 150)
)


def config(**overrides: Any) -> ScenarioConfig:
    """The thesis's transport scenario (12 robots unless overridden)."""
    base = ScenarioConfig(
        name="transport",
        task="transport",
        arena_size=ARENA_SIZE,
        n_robots=12,
        starts=robot_starts("transport_5m"),
        zones=(LOADING, COLLECTION),
        objects=ObjectConfig(
            positions=object_positions("transport_5m", "container"),
            radius=0.05,
            mass=0.1,
            colour="red",
            collar=True,
        ),
        max_time=3600.0,
    )
    return base.with_overrides(**overrides)


class TransportTask:
    """Take every container through the loading circle to the collection circle."""

    def __init__(self) -> None:
        self.completed = False
        self.loaded = np.zeros(0, dtype=bool)
        self.collected = np.zeros(0, dtype=bool)
        self.delivery_time = np.zeros(0)

    def reset(self, view: TaskView) -> None:
        n = view.n_objects
        self.completed = False
        self.loaded = np.zeros(n, dtype=bool)
        self.collected = np.zeros(n, dtype=bool)
        self.delivery_time = np.full(n, np.nan)
        self._loading = view.zones.index("loading")
        self._collection = view.zones.index("collection")

    def step(self, view: TaskView) -> np.ndarray:
        """Mark the containers loaded and collected this step (in place); every robot's reward."""
        if compiled.ENABLED:
            n_loaded, n_collected = _progress_compiled(
                view.object_positions, *view.zones.geometry, self._loading, self._collection, self.loaded,
                self.collected, self.delivery_time, view.time,
            )
        else:
            n_loaded, n_collected = self.progress_numpy(view.zones.contains(view.object_positions), view.time)
        if n_collected or not len(self.collected):
            self.completed = np.count_nonzero(self.collected) == len(self.collected)
        return np.full(view.n_robots, 0.5 * n_loaded + float(n_collected))

    def progress_numpy(self, inside: np.ndarray, time: float) -> tuple[int, int]:
        """The numpy reference of the step's kernel: ``inside`` is (containers, zones) from
        ``ZoneMap.contains``; returns how many were newly loaded and newly collected."""
        new_loaded = inside[:, self._loading] & ~self.loaded
        self.loaded |= new_loaded
        new_collected = inside[:, self._collection] & self.loaded & ~self.collected
        self.collected |= new_collected
        self.delivery_time[new_collected] = time
        return int(np.count_nonzero(new_loaded)), int(np.count_nonzero(new_collected))

    def info(self) -> dict[str, Any]:
        return {
            "loaded": int(self.loaded.sum()),
            "collected": int(self.collected.sum()),
            "delivery_times": _delivered_at(self.delivery_time),
        }


@numba.njit(cache=True)
def _progress_compiled(
    points: np.ndarray,
    is_circle: np.ndarray,
    centre: np.ndarray,
    half: np.ndarray,
    radius: np.ndarray,
    loading: int,
    collection: int,
    loaded: np.ndarray,
    collected: np.ndarray,
    delivery_time: np.ndarray,
    time: float,
) -> tuple[int, int]:
    """:meth:`TransportTask.progress_numpy` with the zone test, as one loop over containers."""
    n_loaded = n_collected = 0
    for c in range(points.shape[0]):
        x, y = points[c, 0], points[c, 1]
        if not loaded[c] and inside_zone(x, y, loading, is_circle, centre, half, radius):
            loaded[c] = True
            n_loaded += 1
        if loaded[c] and not collected[c] and inside_zone(x, y, collection, is_circle, centre, half, radius):
            collected[c] = True
            delivery_time[c] = time
            n_collected += 1
    return n_loaded, n_collected


SCENARIO = Scenario(
    id="Transport-v0",
    task="transport",
    config=config,
    task_class=TransportTask,
    zones=("loading", "collection"),
    controller="swarm_env.agents.transporter:PairTransporter",
)
