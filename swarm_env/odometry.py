"""Distance travelled by each robot: the true path and the one its GPS readings trace.

The thesis measured distance by summing GPS displacements (section 4.1),
which a faulty GPS inflates (Table C.1: about 1,540 m for moving faulty
robots), so both are kept: the true one from the bodies' positions, and the
GPS one from the readings, counted only while the robot is powered.
:func:`advance` runs a compiled kernel equal bit for bit to
:func:`advance_numpy` (``swarm_env/compiled.py``).
"""

from __future__ import annotations

import numba
import numpy as np

from swarm_env import compiled


def advance(
    pos_before: np.ndarray,
    pos: np.ndarray,
    gps_before: np.ndarray,
    gps: np.ndarray,
    powered: np.ndarray,
    distance: np.ndarray,
    gps_distance: np.ndarray,
) -> None:
    """Add one step's displacements (N, 2) to ``distance`` and, for powered robots, ``gps_distance``, in place."""
    if compiled.ENABLED:
        _advance_compiled(pos_before, pos, gps_before, gps, powered, distance, gps_distance)
    else:
        advance_numpy(pos_before, pos, gps_before, gps, powered, distance, gps_distance)


def advance_numpy(
    pos_before: np.ndarray,
    pos: np.ndarray,
    gps_before: np.ndarray,
    gps: np.ndarray,
    powered: np.ndarray,
    distance: np.ndarray,
    gps_distance: np.ndarray,
) -> None:
    """The numpy reference of :func:`advance`."""
    moved = pos - pos_before
    distance += np.hypot(moved[:, 0], moved[:, 1])
    gps_moved = gps - gps_before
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
    """:func:`advance_numpy` as one loop over robots."""
    for i in range(distance.shape[0]):
        distance[i] += np.hypot(pos[i, 0] - pos_before[i, 0], pos[i, 1] - pos_before[i, 1])
        gps_distance[i] += np.hypot(gps[i, 0] - gps_before[i, 0], gps[i, 1] - gps_before[i, 1]) * powered[i]
