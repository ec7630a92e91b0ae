"""Wander: robots roam an empty arena (thesis A.4), a task with no end.

The reward is the classic obstacle-avoidance fitness of Floreano and Mondada
(1994), so that learned wander policies have something to climb:
``V * (1 - sqrt(dV)) * (1 - i)`` with V the mean wheel command, dV the
absolute wheel difference over 2, and i the strongest IR reading. It runs
as a compiled kernel equal bit for bit to :func:`fitness_numpy`
(``swarm_env/compiled.py``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numba
import numpy as np

from swarm_env import compiled
from swarm_env.config import ScenarioConfig
from swarm_env.tasks.base import Scenario

if TYPE_CHECKING:
    from swarm_env.views import TaskView


class WanderTask:
    """Roam without hitting anything; never completes."""

    completed = False

    def reset(self, view: TaskView) -> None:
        self.completed = False

    def step(self, view: TaskView) -> np.ndarray:
        if compiled.ENABLED:
            return _fitness_compiled(view.commands, view.ir, view.powered)
        return fitness_numpy(view.commands, view.ir, view.powered)

    def info(self) -> dict[str, Any]:
        return {}


def fitness_numpy(commands: np.ndarray, ir: np.ndarray, powered: np.ndarray) -> np.ndarray:
    """Each robot's reward for wheel commands (N, 2) and IR readings (N, 8); 0 when unpowered."""
    speed = 0.5 * (commands[:, 0] + commands[:, 1])
    turning = 0.5 * np.abs(commands[:, 0] - commands[:, 1])
    proximity = ir.max(axis=1)
    return speed * (1.0 - np.sqrt(turning)) * (1.0 - proximity) * powered


@numba.njit(cache=True)
def _fitness_compiled(commands: np.ndarray, ir: np.ndarray, powered: np.ndarray) -> np.ndarray:
    """:func:`fitness_numpy` as one loop over robots."""
    n = commands.shape[0]
    reward = np.empty(n)
    for i in range(n):
        speed = 0.5 * (commands[i, 0] + commands[i, 1])
        turning = 0.5 * abs(commands[i, 0] - commands[i, 1])
        proximity = ir[i].max()
        reward[i] = speed * (1.0 - np.sqrt(turning)) * (1.0 - proximity) * powered[i]
    return reward


def config(**overrides: Any) -> ScenarioConfig:
    """Wander in the empty 1.5 m arena from the foraging start layout (Table A.1)."""
    from swarm_env.tasks.layouts import robot_starts

    base = ScenarioConfig(
        name="wander",
        task="wander",
        arena_size=1.5,
        n_robots=10,
        starts=robot_starts("foraging_1.5m"),
        max_time=600.0,
    )
    return base.with_overrides(**overrides)


SCENARIO = Scenario(
    id="Wander-v0",
    task="wander",
    config=config,
    task_class=WanderTask,
    zones=(),
    controller=None,
)
