"""The eight IR proximity sensors, for all robots at once.

Each sensor is one ray from its Table 3.2 position along its Table 3.2
direction. The ray's free length (to a wall or a body) goes through the
Webots e-puck lookup table (distance -> raw value, ``epuck.IR_TABLE_*``),
beyond whose last row the value stays at the last entry, as in Webots. A
per-sensor gain (drawn once per episode) and relative Gaussian noise follow,
then the value saturates at the ADC's 4095 and is divided by it, so the
observation lies in [0, 1] (1 = touching).

Rays are cast in numpy against circles and the four walls: pymunk's own ray
queries are 10-28x slower (DESIGN.md).
"""

from __future__ import annotations

import numpy as np

from swarm_env.robot import epuck

REACH = float(np.hypot(epuck.IR_FORWARD, epuck.IR_RIGHT).max()) + epuck.IR_RANGE
"""How far from a robot's centre its rays can see, before adding a target's radius."""


def sensor_rays(pos: np.ndarray, heading: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Origins and unit directions of every robot's rays, each (N, 8, 2)."""
    cos, sin = np.cos(heading)[:, None], np.sin(heading)[:, None]
    origin = np.empty((len(pos), epuck.N_IR, 2))
    origin[..., 0] = pos[:, None, 0] + cos * epuck.IR_FORWARD - sin * epuck.IR_RIGHT
    origin[..., 1] = pos[:, None, 1] + sin * epuck.IR_FORWARD + cos * epuck.IR_RIGHT
    angle = heading[:, None] + epuck.IR_BEARING[None, :]
    direction = np.stack((np.cos(angle), np.sin(angle)), axis=-1)
    return origin, direction


def wall_distance(origin: np.ndarray, direction: np.ndarray, arena_size: float) -> np.ndarray:
    """Free length of each ray inside the square [0, arena_size]^2."""
    with np.errstate(divide="ignore", invalid="ignore"):
        target = np.where(direction > 0, arena_size, 0.0)
        t = np.where(direction != 0, (target - origin) / direction, np.inf)
    return np.maximum(t.min(axis=-1), 0.0)


def circle_distance(
    origin: np.ndarray,
    direction: np.ndarray,
    viewer: np.ndarray,
    centre: np.ndarray,
    radius: np.ndarray,
) -> np.ndarray:
    """Free length of each ray of robot ``viewer[p]`` to the circle ``(centre[p], radius[p])``.

    Returns (P, 8), ``inf`` where the ray misses.
    """
    o = origin[viewer]
    d = direction[viewer]
    w = centre[:, None, :] - o
    b = np.einsum("pkj,pkj->pk", w, d)
    c = np.einsum("pkj,pkj->pk", w, w) - radius[:, None] ** 2
    disc = b * b - c
    hit = disc >= 0.0
    t = b - np.sqrt(np.where(hit, disc, 0.0))
    t = np.where(c <= 0.0, 0.0, t)
    return np.where(hit & (t >= 0.0), t, np.inf)


def free_distance(
    pos: np.ndarray,
    heading: np.ndarray,
    arena_size: float,
    viewer: np.ndarray,
    centre: np.ndarray,
    radius: np.ndarray,
) -> np.ndarray:
    """Distance along each of the N x 8 rays to the nearest wall or candidate circle."""
    origin, direction = sensor_rays(pos, heading)
    dist = wall_distance(origin, direction, arena_size)
    if len(viewer):
        to_circle = circle_distance(origin, direction, viewer, centre, radius)
        flat = dist.reshape(-1)
        index = (viewer[:, None] * epuck.N_IR + np.arange(epuck.N_IR)[None, :]).reshape(-1)
        np.minimum.at(flat, index, to_circle.reshape(-1))
    return dist


def raw_value(distance: np.ndarray) -> np.ndarray:
    """Noise-free raw reading for a free ray length (the Webots lookup table)."""
    return np.interp(distance, epuck.IR_TABLE_DISTANCE, epuck.IR_TABLE_VALUE)


def read(distance: np.ndarray, gain: np.ndarray, relative_noise: float, rng: np.random.Generator) -> np.ndarray:
    """Normalised readings in [0, 1] from free ray lengths, with gain and noise."""
    value = raw_value(distance) * gain
    if relative_noise > 0.0:
        value = value * (1.0 + relative_noise * rng.standard_normal(value.shape))
    return np.clip(value, 0.0, epuck.IR_MAX_VALUE) / epuck.IR_MAX_VALUE
