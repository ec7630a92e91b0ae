"""The three ground sensors gs0-gs2, for all robots at once.

Each sensor reads the floor's reflectance under a point just ahead of the
robot (``epuck.GROUND_*``): plain floor, a zone (each zone has its own
reflectance, so sensors tell them apart) or the black collar around a
container's base (thesis 6.1), which is darkest and wins over zones. Additive
Gaussian noise follows; the reading saturates to [0, 1].

:func:`sense` runs a compiled kernel equal bit for bit to its numpy path,
:func:`sensor_points`, :func:`reflectance` and :func:`read`
(``swarm_env/compiled.py``).
"""

from __future__ import annotations

import numba
import numpy as np

from swarm_env import compiled
from swarm_env.compiled import cmul
from swarm_env.physics.zones import ZoneMap, inside_zone
from swarm_env.robot import epuck

SENSOR_OFFSET = epuck.GROUND_FORWARD + 1j * epuck.GROUND_RIGHT
"""Ground-sensor points in the robot frame (forward + i * right)."""


def sense(
    position: np.ndarray,
    facing: np.ndarray,
    zones: ZoneMap,
    collar_centres: np.ndarray,
    collar_radius: float,
    noise: float,
    rng: np.random.Generator,
) -> np.ndarray:
    """Readings of every robot's ground sensors, (N, 3): :func:`floor_under`, then :func:`read`.

    The compiled kernel, unless ``SWARM_ENV_COMPILED=0``; both draw the same noise.
    """
    if compiled.ENABLED:
        draws = rng.standard_normal((len(position), epuck.N_GROUND)) if noise > 0.0 else np.zeros((0, epuck.N_GROUND))
        is_circle, centre, half, radius = zones.geometry
        out = np.empty((len(position), epuck.N_GROUND))
        sense_into(
            position, facing, is_circle, centre, half, radius, zones.reflectance, collar_centres, float(collar_radius),
            draws, float(noise), out,
        )
        return out
    return read(floor_under(position, facing, zones, collar_centres, collar_radius), noise, rng)


def floor_under(
    position: np.ndarray, facing: np.ndarray, zones: ZoneMap, collar_centres: np.ndarray, collar_radius: float
) -> np.ndarray:
    """Noise-free reflectance under each robot's ground sensors, (N, 3).

    ``position`` and ``facing`` are complex (N,): centre and ``exp(i heading)``.
    """
    return reflectance(sensor_points(position, facing), zones, collar_centres, collar_radius)


@numba.njit(cache=True)
def sense_into(
    position: np.ndarray,
    facing: np.ndarray,
    is_circle: np.ndarray,
    centre: np.ndarray,
    half: np.ndarray,
    radius: np.ndarray,
    table: np.ndarray,
    collar_centres: np.ndarray,
    collar_radius: float,
    draws: np.ndarray,
    noise: float,
    out: np.ndarray,
) -> None:
    """:func:`sensor_points`, :func:`reflectance` and :func:`read` as one loop over sensor points
    (``draws`` holds the standard normal draws, empty when ``noise`` is 0), into ``out`` (N, 3), which the
    caller allocates."""
    n, n_sensors, n_zones = position.shape[0], SENSOR_OFFSET.shape[0], is_circle.shape[0]
    collar_squared = collar_radius**2
    for i in range(n):
        for s in range(n_sensors):
            point = position[i] + cmul(facing[i], SENSOR_OFFSET[s])
            x, y = point.real, point.imag
            value = table[n_zones]
            for z in range(n_zones):
                if inside_zone(x, y, z, is_circle, centre, half, radius):
                    value = table[z]
                    break
            for c in range(collar_centres.shape[0]):
                dx, dy = x - collar_centres[c, 0], y - collar_centres[c, 1]
                if dx * dx + dy * dy <= collar_squared:
                    value = epuck.COLLAR_REFLECTANCE
                    break
            if noise > 0.0:
                value = value + noise * draws[i, s]
            out[i, s] = min(max(value, 0.0), 1.0)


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
    value = zones.reflectance[zone]
    if len(collar_centres):
        delta = flat[:, None, :] - collar_centres[None, :, :]
        on_collar = (np.einsum("pck,pck->pc", delta, delta) <= collar_radius**2).any(axis=1)
        value = np.where(on_collar, epuck.COLLAR_REFLECTANCE, value)
    return value.reshape(points.shape[:-1])


def read(true_value: np.ndarray, noise: float, rng: np.random.Generator) -> np.ndarray:
    """Readings in [0, 1] with additive Gaussian noise."""
    if noise > 0.0:
        true_value = true_value + noise * rng.standard_normal(true_value.shape)
    return true_value.clip(0.0, 1.0)
