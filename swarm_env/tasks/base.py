"""What every scenario's task provides to the simulator.

A task reads the simulator's ground-truth state after each step and says
what it means for the scenario: rewards, completion and task metrics
(the VMAS pattern: the scenario is a small class, the simulator apart).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from swarm_env.config import ScenarioConfig

if TYPE_CHECKING:
    from swarm_env.views import TaskView


class Task(Protocol):
    """Scenario logic on top of the simulator."""

    completed: bool

    def reset(self, view: TaskView) -> None:
        """Start a new episode on a freshly reset simulator."""

    def step(self, view: TaskView) -> np.ndarray:
        """Update the task after a step and return each robot's reward, (N,)."""

    def info(self) -> dict[str, Any]:
        """Task state for ``infos`` (counts, completion)."""


def delivered_at(delivery_time: np.ndarray) -> dict[int, float]:
    """Object index -> delivery time (s), for the objects delivered so far."""
    done = np.flatnonzero(~np.isnan(delivery_time))
    return {int(i): float(delivery_time[i]) for i in done}


@dataclass(frozen=True)
class Scenario:
    """What a module of ``swarm_env/tasks/`` declares, as its module-level ``SCENARIO``, to be found.

    ``id`` is the PettingZoo id (``Foraging-v0``; the Gymnasium ids and the
    CLI name, ``foraging``, follow from it), ``task`` the ``config.task``
    it runs, ``config`` the preset (overrides -> validated config),
    ``task_class`` the task logic, ``zones`` the floor zones it reads by
    name, and ``controller`` the ``"module:Class"`` of its scripted
    controller, built with the wander slot's policy (``None``: the wander
    slot alone drives every robot).
    """

    id: str
    task: str
    config: Callable[..., ScenarioConfig]
    task_class: Callable[[], Task]
    zones: tuple[str, ...] = ()
    controller: str | None = None

    @property
    def name(self) -> str:
        """The command-line name: the id without its version, in lower case."""
        return self.id.rsplit("-v", 1)[0].lower()
