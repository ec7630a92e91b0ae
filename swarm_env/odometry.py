"""Distance travelled by each robot: the true path and the one its GPS readings trace.

The thesis measured distance by summing GPS displacements (section 4.1),
which a faulty GPS inflates (Table C.1: about 1,540 m for moving faulty
robots), so both are kept: the true one from the bodies' positions, and the
GPS one from the readings, counted only while the robot is powered.
:func:`advance` runs a compiled kernel equal bit for bit to
:func:`advance_numpy` (``swarm_env/compiled.py``).
"""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np

from swarm_env import compiled


class Fixes(NamedTuple):
    """Where each robot is and where its GPS says it is, (N, 2) metres each."""

    true: np.ndarray
    gps: np.ndarray


class Travelled(NamedTuple):
    """Each robot's distance so far (N,) metres, true and by GPS: :func:`advance` adds to both in place."""

    true: np.ndarray
    gps: np.ndarray


def advance(before: Fixes, after: Fixes, powered: np.ndarray, travelled: Travelled) -> None:
    """Add one step's displacements to ``travelled``: all of the true one, and the GPS one of the robots
    ``powered`` (N,) bool."""
    if compiled.ENABLED:
        (pos_before, gps_before), (pos, gps), (distance, gps_distance) = before, after, travelled
        _advance_compiled(pos_before, pos, gps_before, gps, powered, distance, gps_distance)
    else:
        advance_numpy(before, after, powered, travelled)


def advance_numpy(before: Fixes, after: Fixes, powered: np.ndarray, travelled: Travelled) -> None:
    """The numpy reference of :func:`advance`."""
    distance, gps_distance = travelled
    moved = after.true - before.true
    distance += np.hypot(moved[:, 0], moved[:, 1])
    gps_moved = after.gps - before.gps
    gps_distance += np.hypot(gps_moved[:, 0], gps_moved[:, 1]) * powered


@numba.njit(cache=True)
def _advance_compiled(
    pos_before: np.ndarray,
    pos: np.ndarray,
    gps_before: np.ndarray,
    gps: np.ndarray,
    powered: np.ndarray,
    distance: np.ndarray,
    gps_distance: np.ndarray,
) -> None:
    """:func:`advance_numpy` as one loop over robots, on the records' arrays."""
    for i in range(distance.shape[0]):
        distance[i] += np.hypot(pos[i, 0] - pos_before[i, 0], pos[i, 1] - pos_before[i, 1])
        gps_distance[i] += np.hypot(gps[i, 0] - gps_before[i, 0], gps[i, 1] - gps_before[i, 1]) * powered[i]
