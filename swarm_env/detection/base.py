"""What the simulator needs of a fault detector, and what a detector reports (thesis 5.2).

A detector of one's own implements :class:`Detector` and is named by import path in
``detector.implementation``, as the built-in :class:`~swarm_env.detection.exogenous.ExogenousDetector`
is (``docs/plugins.md``).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

if TYPE_CHECKING:
    from swarm_env.views import SwarmView

DIAGNOSES: tuple[str, ...] = ("gps", "compass", "motors", "radio")
"""What the detector can name as the failed device."""


@dataclass(frozen=True)
class Event:
    """One detection event: ``kind`` happened at ``time`` to ``robot``, seen by ``by`` (-1: the swarm)."""

    time: float
    kind: str
    robot: int
    by: int = -1
    device: str = ""

    def row(self) -> dict[str, Any]:
        return asdict(self)



class Detector(Protocol):
    """What the simulator needs of a fault detector (replace the exogenous one with any of these)."""

    announced: np.ndarray
    """(N,) bool: robots the swarm knows to be faulty."""
    announcer: np.ndarray
    """(N,) int: who announced each robot (-1: nobody or the swarm)."""

    def reset(self, n_robots: int) -> None:
        """Forget everything for a new episode."""

    def step(self, view: SwarmView, content: np.ndarray) -> list[Event]:
        """Check this step's packets (``content``: what each robot broadcast); return new events."""
