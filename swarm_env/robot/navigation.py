"""GPS ("navigation device") and compass, for all robots at once.

The thesis's GPS was ideal (A.5); ours has a small Gaussian error by default
so that detectors are tested against realistic readings. The compass adds
Gaussian noise to the true heading and reports it wrapped to (-pi, pi].
"""

from __future__ import annotations

import numpy as np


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
