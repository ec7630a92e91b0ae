"""The three ground sensors gs0-gs2, for all robots at once.

Each sensor reads the floor's reflectance under a point just ahead of the
robot (``epuck.GROUND_*``): plain floor, a zone (each zone has its own
reflectance, so sensors tell them apart) or the black collar around a
container's base (thesis 6.1), which is darkest and wins over zones. Additive
Gaussian noise follows; the reading saturates to [0, 1].
"""

from __future__ import annotations

import numpy as np

from swarm_env.physics.zones import ZoneMap
from swarm_env.robot import epuck

SENSOR_OFFSET = epuck.GROUND_FORWARD + 1j * epuck.GROUND_RIGHT
"""Ground-sensor points in the robot frame (forward + i * right)."""


def sensor_points(position: np.ndarray, facing: np.ndarray) -> np.ndarray:
    """Floor points under each robot's ground sensors, (N, 3, 2).

    ``position`` and ``facing`` are complex (N,): centre and ``exp(i heading)``.
    """
    points = position[:, None] + facing[:, None] * SENSOR_OFFSET
    return np.stack((points.real, points.imag), axis=-1)


def reflectance(
    points: np.ndarray,
    zones: ZoneMap,
    collar_centres: np.ndarray,
    collar_radius: float,
) -> np.ndarray:
    """Noise-free reflectance at each point (any leading shape, last axis 2)."""
    flat = points.reshape(-1, 2)
    zone = zones.first_zone(flat)
    table = np.append(zones.reflectance, epuck.FLOOR_REFLECTANCE)
    value = table[zone]
    if len(collar_centres):
        delta = flat[:, None, :] - collar_centres[None, :, :]
        on_collar = (np.einsum("pck,pck->pc", delta, delta) <= collar_radius**2).any(axis=1)
        value = np.where(on_collar, epuck.COLLAR_REFLECTANCE, value)
    return value.reshape(points.shape[:-1])


def read(true_value: np.ndarray, noise: float, rng: np.random.Generator) -> np.ndarray:
    """Readings in [0, 1] with additive Gaussian noise."""
    if noise > 0.0:
        true_value = true_value + noise * rng.standard_normal(true_value.shape)
    return np.clip(true_value, 0.0, 1.0)
