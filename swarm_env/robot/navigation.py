"""GPS ("navigation device") and compass, for all robots at once.

The thesis's GPS was ideal (A.5); ours has a small Gaussian error by default
so that detectors are tested against realistic readings. The compass adds
Gaussian noise to the true heading and reports it wrapped to (-pi, pi].

:func:`read` takes both readings in one compiled kernel, equal bit for bit
to :func:`read_gps` then :func:`read_compass` (``swarm_env/compiled.py``).
"""

from __future__ import annotations

import numba
import numpy as np

from swarm_env import compiled


def wrap_angle(angle: np.ndarray) -> np.ndarray:
    """Angles wrapped to (-pi, pi]."""
    return np.pi - np.mod(np.pi - angle, 2.0 * np.pi)


def read_gps(
    pos: np.ndarray, sigma: float, rng: np.random.Generator, bounds: tuple[float, float]
) -> np.ndarray:
    """GPS positions (N, 2), metres, saturated to the device's range ``bounds``."""
    reading = pos + sigma * rng.standard_normal(pos.shape) if sigma > 0.0 else pos
    return reading.clip(bounds[0], bounds[1])


def read_compass(heading: np.ndarray, sigma: float, rng: np.random.Generator) -> np.ndarray:
    """Compass headings (N,), radians."""
    if sigma > 0.0:
        heading = heading + sigma * rng.standard_normal(heading.shape)
    return wrap_angle(heading)


def read(
    pos: np.ndarray,
    heading: np.ndarray,
    gps_sigma: float,
    compass_sigma: float,
    rng: np.random.Generator,
    bounds: tuple[float, float],
) -> tuple[np.ndarray, np.ndarray]:
    """GPS positions (N, 2) and compass headings (N,): :func:`read_gps`, then :func:`read_compass`.

    The compiled kernel, unless ``SWARM_ENV_COMPILED=0``. It takes the GPS
    draws and then the compass draws in one call to ``rng``, which yields the
    same numbers as the two calls of the numpy path.
    """
    if not compiled.ENABLED:
        return read_gps(pos, gps_sigma, rng, bounds), read_compass(heading, compass_sigma, rng)
    n = len(heading)
    draws = rng.standard_normal(2 * n * (gps_sigma > 0.0) + n * (compass_sigma > 0.0))
    low, high = bounds
    gps, compass = np.empty((n, 2)), np.empty(n)
    read_into(pos, heading, float(gps_sigma), float(compass_sigma), draws, float(low), float(high), gps, compass)
    return gps, compass


@numba.njit(cache=True)
def read_into(
    pos: np.ndarray,
    heading: np.ndarray,
    gps_sigma: float,
    compass_sigma: float,
    draws: np.ndarray,
    low: float,
    high: float,
    gps: np.ndarray,
    compass: np.ndarray,
) -> None:
    """:func:`read`'s numpy path as one loop over robots (``draws``: the GPS draws row by row, then the
    compass draws), into ``gps`` (N, 2) and ``compass`` (N,), which the caller allocates."""
    n = heading.shape[0]
    compass_draws = 2 * n if gps_sigma > 0.0 else 0
    for i in range(n):
        for axis in range(2):
            value = pos[i, axis]
            if gps_sigma > 0.0:
                value = value + gps_sigma * draws[2 * i + axis]
            gps[i, axis] = min(max(value, low), high)
        angle = heading[i]
        if compass_sigma > 0.0:
            angle = angle + compass_sigma * draws[compass_draws + i]
        compass[i] = np.pi - compiled.remainder(np.pi - angle, 2.0 * np.pi)
