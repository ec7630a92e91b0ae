"""The mitigation slot: what drives a mitigator once a faulty robot is shut down (thesis 5.4, 7.4).

When the swarm shuts a faulty robot down under ``recovery="push"``, one healthy robot (the
announcer, or else the nearest one that hears the announcement) becomes its mitigator. The
simulator hands the mitigator's wheels to a :class:`Mitigation` until it says the job is done;
then the task controller gets the robot back. The thesis's scripted push-aside
(:class:`~swarm_env.recovery.push_aside.PushAside`), a trained policy
(:class:`~swarm_env.recovery.learned.LearnedMitigation`) and one of one's own, named by import
path in ``detector.mitigation``, all fill it the same way.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol

import numpy as np

if TYPE_CHECKING:
    from swarm_env.views import SwarmView

END_REASONS = ("wall", "stall", "timeout", "stopped", "released")
"""Why a job ends: its mitigator got as close to its wall as it does with a robot in front of it (with
that robot or without it), it made no progress towards the wall for 4 s, the job ran past its timeout,
the mitigator itself stopped (shut down, flat or halted), or a learned mitigation let go."""


class Mitigation(Protocol):
    """A recovery behaviour that drives mitigators until their jobs end.

    A mitigation may also keep ``ended_by``, a dict from each mitigator to why its last job ended (as
    :class:`PushAside` does); the simulator then logs that reason with the job's ``mitigation_end`` event.
    """

    def assign(self, view: SwarmView, mitigator: int, faulty: int) -> None:
        """Start a job: ``mitigator`` deals with the shut-down robot ``faulty``."""

    def act(self, view: SwarmView) -> tuple[np.ndarray, np.ndarray]:
        """(robots (M,), wheels (M, 2)) for every mitigator still at work."""

    def busy(self) -> np.ndarray:
        """The robots now at work on a job."""
