"""What every scenario's task provides to the simulator.

A task reads the simulator's ground-truth state after each step and says
what it means for the scenario: rewards, completion and task metrics
(the VMAS pattern: the scenario is a small class, the simulator apart).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

if TYPE_CHECKING:
    from swarm_env.simulator import Simulator


class Task(Protocol):
    """Scenario logic on top of the simulator."""

    completed: bool

    def reset(self, sim: Simulator) -> None:
        """Start a new episode on a freshly reset simulator."""

    def step(self, sim: Simulator) -> np.ndarray:
        """Update the task after a step and return each robot's reward, (N,)."""

    def info(self) -> dict[str, Any]:
        """Task state for ``infos`` (counts, completion)."""


def delivered_at(delivery_time: np.ndarray) -> dict[int, float]:
    """Object index -> delivery time (s), for the objects delivered so far."""
    done = np.flatnonzero(~np.isnan(delivery_time))
    return {int(i): float(delivery_time[i]) for i in done}
