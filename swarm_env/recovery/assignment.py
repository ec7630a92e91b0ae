"""Who deals with a shut-down robot (thesis 5.4): the robot that announced it, when it is free, or else
the nearest free robot within radio range of it.

The distance is the true one: it stands in for the thesis's "nearest robot that heard the
announcement", which the swarm settles over the radio and the simulator does not model.
"""

from __future__ import annotations

import numpy as np


def choose_mitigator(
    faulty: int, free: np.ndarray, announcer: np.ndarray, positions: np.ndarray, radio_range: float
) -> int:
    """The mitigator of robot ``faulty``: its announcer if ``free`` (N,) says it can take the job, else the
    nearest free robot by ``positions`` (N, 2) within ``radio_range``; -1 when there is none."""
    by = int(announcer[faulty])
    if by >= 0 and free[by]:
        return by
    offset = positions - positions[faulty]
    distance = np.where(free, np.hypot(offset[:, 0], offset[:, 1]), np.inf)
    nearest = int(np.argmin(distance))
    return nearest if distance[nearest] <= radio_range else -1
