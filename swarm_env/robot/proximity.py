"""The eight IR proximity sensors, for all robots at once.

Each sensor is one ray from its Table 3.2 position along its Table 3.2
direction. The ray's free length (to a wall or a body) goes through the
Webots e-puck lookup table (distance -> raw value, ``epuck.IR_TABLE_*``),
beyond whose last row the value stays at the last entry, as in Webots. A
per-sensor gain (drawn once per episode) and relative Gaussian noise follow,
then the value saturates at the ADC's 4095 and is divided by it, so the
observation lies in [0, 1] (1 = touching).

Rays are cast against circles and the four walls, not with pymunk's own
ray queries, which cost many times more per ray. Points and directions are
complex numbers ``x + iy``, so a rotation by the heading is one
multiplication. :func:`sense` runs a compiled kernel that repeats its numpy
path (:func:`free_distance_numpy`, then :func:`read`) operation for operation
(``swarm_env/compiled.py``).
"""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np

from swarm_env import compiled
from swarm_env.compiled import cmul
from swarm_env.neighbours import Neighbours
from swarm_env.robot import epuck

SENSOR_OFFSET = epuck.IR_FORWARD + 1j * epuck.IR_RIGHT
"""Sensor origins in the robot frame (forward + i * right)."""
SENSOR_DIRECTION = np.exp(1j * epuck.IR_BEARING)
"""Sensor directions in the robot frame."""
REACH = float(np.abs(SENSOR_OFFSET).max()) + epuck.IR_RANGE
"""How far from a robot's centre its rays can see, before adding a target's radius."""


class Surroundings(NamedTuple):
    """What the swarm's IR sensors look at."""

    position: np.ndarray
    """(N,) the robots' centres, complex ``x + iy`` (m)."""
    facing: np.ndarray
    """(N,) ``exp(i heading)`` of each robot."""
    arena_size: float
    """The square arena's side (m): the walls."""
    near: Neighbours
    """The step's pair query over every body, the N robots first."""
    reach: float
    """How far apart a robot and a body may be for its rays to reach it (m)."""
    radius: np.ndarray
    """Every body's radius (m)."""

    def kernel_form(self) -> tuple:
        """The record as the kernels take it: a plain tuple with ``near``'s pairs in place of ``near``."""
        near = self.near
        return (self.position, self.facing, float(self.arena_size), near.src, near.dst, near.dist,
                float(self.reach), near.points, self.radius)


def sensor_rays(position: np.ndarray, facing: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Origins and unit directions of every robot's rays, complex (N, 8).

    ``position`` and ``facing`` are complex (N,): centre and ``exp(i heading)``.
    """
    return position[:, None] + facing[:, None] * SENSOR_OFFSET, facing[:, None] * SENSOR_DIRECTION


def wall_distance(origin: np.ndarray, direction: np.ndarray, arena_size: float) -> np.ndarray:
    """Free length of each ray inside the square [0, arena_size]^2."""
    along_x = np.divide(
        np.where(direction.real > 0, arena_size, 0.0) - origin.real,
        direction.real,
        out=np.full(origin.shape, np.inf),
        where=direction.real != 0,
    )
    along_y = np.divide(
        np.where(direction.imag > 0, arena_size, 0.0) - origin.imag,
        direction.imag,
        out=np.full(origin.shape, np.inf),
        where=direction.imag != 0,
    )
    return np.maximum(np.minimum(along_x, along_y), 0.0)


def circle_distance(
    origin: np.ndarray, direction: np.ndarray, centre: np.ndarray, radius: np.ndarray
) -> np.ndarray:
    """Free length of each ray row ``origin[p], direction[p]`` (P, 8) to the circle ``centre[p], radius[p]``.

    Returns (P, 8), ``inf`` where the ray misses, 0 where the origin is inside the circle.
    """
    w = centre[:, None] - origin
    b = (w * direction.conj()).real
    c = w.real**2 + w.imag**2 - radius[:, None] ** 2
    disc = b * b - c
    t = b - np.sqrt(np.maximum(disc, 0.0))
    return np.where(c <= 0.0, 0.0, np.where((disc >= 0.0) & (t >= 0.0), t, np.inf))


def sense(around: Surroundings, gain: np.ndarray, relative_noise: float, rng: np.random.Generator) -> np.ndarray:
    """Every robot's eight normalised readings, (N, 8): its rays against the walls and against the bodies
    ``around.near`` pairs it with within ``around.reach``, through the lookup table, the (N, 8) gains and
    the noise. The compiled kernel, unless ``SWARM_ENV_COMPILED=0``; both draw the same noise.
    """
    position, facing, arena_size, near, reach, radius = around
    n = len(position)
    if compiled.ENABLED:
        noise = rng.standard_normal((n, epuck.N_IR)) if relative_noise > 0.0 else np.zeros((0, epuck.N_IR))
        readings = np.empty((n, epuck.N_IR))
        sense_into(around.kernel_form(), gain, noise, float(relative_noise), readings)
        return readings
    close = np.flatnonzero((near.src < n) & (near.dist <= reach))
    target = near.dst[close]
    free = free_distance_numpy(position, facing, arena_size, near.src[close], near.points[target], radius[target])
    return read(free, gain, relative_noise, rng)


@numba.njit(cache=True)
def _walls(
    position: np.ndarray, facing: np.ndarray, arena_size: float, dist: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`sensor_rays` and :func:`wall_distance` as one loop: the rays' free lengths to the walls (into
    ``dist``), and their origins and directions."""
    n = position.shape[0]
    origins = np.empty((n, epuck.N_IR), dtype=np.complex128)
    directions = np.empty((n, epuck.N_IR), dtype=np.complex128)
    for i in range(n):
        for s in range(epuck.N_IR):
            origin = origins[i, s] = position[i] + cmul(facing[i], SENSOR_OFFSET[s])
            direction = directions[i, s] = cmul(facing[i], SENSOR_DIRECTION[s])
            along_x = np.inf
            if direction.real != 0:
                along_x = ((arena_size if direction.real > 0 else 0.0) - origin.real) / direction.real
            along_y = np.inf
            if direction.imag != 0:
                along_y = ((arena_size if direction.imag > 0 else 0.0) - origin.imag) / direction.imag
            dist[i, s] = max(min(along_x, along_y), 0.0)
    return origins, directions


@numba.njit(inline="always")
def _shorten(
    dist: np.ndarray, origins: np.ndarray, directions: np.ndarray, i: int, centre: complex, radius: float
) -> None:
    """Cut robot ``i``'s rays at the circle ``(centre, radius)`` (:func:`circle_distance`, then the minimum)."""
    for s in range(epuck.N_IR):
        w = centre - origins[i, s]
        b = cmul(w, directions[i, s].conjugate()).real
        c = w.real * w.real + w.imag * w.imag - radius * radius
        disc = b * b - c
        t = b - np.sqrt(max(disc, 0.0))
        if c <= 0.0:
            dist[i, s] = 0.0
        elif disc >= 0.0 and t >= 0.0 and t < dist[i, s]:
            dist[i, s] = t


@numba.njit(cache=True)
def sense_into(around: tuple, gain: np.ndarray, noise: np.ndarray, relative_noise: float, dist: np.ndarray) -> None:
    """:func:`sense`'s numpy path as loops into ``dist`` (N, 8), which the caller allocates: the free
    lengths over the pairs within reach, then each reading as :func:`read` computes it, in place
    (``around`` is :meth:`Surroundings.kernel_form`; ``noise`` holds the standard normal draws, empty when
    ``relative_noise`` is 0)."""
    position, facing, arena_size, src, dst, pair_dist, reach, points, radius = around
    n = position.shape[0]
    origins, directions = _walls(position, facing, arena_size, dist)
    for p in range(src.shape[0]):
        i = src[p]
        if i < n and pair_dist[p] <= reach:
            _shorten(dist, origins, directions, i, points[dst[p]], radius[dst[p]])
    for i in range(n):
        for s in range(epuck.N_IR):
            value = _raw_value_compiled(dist[i, s]) * gain[i, s]
            if relative_noise > 0.0:
                value *= 1.0 + relative_noise * noise[i, s]
            dist[i, s] = min(max(value, 0.0), epuck.IR_MAX_VALUE) / epuck.IR_MAX_VALUE


@numba.njit(inline="always")
def _raw_value_compiled(distance: float) -> float:
    """:func:`raw_value` of one distance, as numpy's ``interp`` computes it (a binary search for the row,
    then ``slope * (x - x_j) + y_j``, with its special cases). With numba's own ``np.interp`` on each
    scalar the kernel took about ten times as long (43 against 4 us at 12 robots)."""
    xs, ys = epuck.IR_TABLE_DISTANCE, epuck.IR_TABLE_VALUE
    last = xs.shape[0] - 1
    if np.isnan(distance):
        return distance
    if distance >= xs[last]:
        return ys[last]
    if distance < xs[0]:
        return ys[0]
    low, high = 0, last
    while high - low > 1:
        middle = (low + high) // 2
        if xs[middle] <= distance:
            low = middle
        else:
            high = middle
    if xs[low] == distance:
        return ys[low]
    slope = (ys[low + 1] - ys[low]) / (xs[low + 1] - xs[low])
    value = slope * (distance - xs[low]) + ys[low]
    if np.isnan(value):
        value = slope * (distance - xs[low + 1]) + ys[low + 1]
        if np.isnan(value) and ys[low] == ys[low + 1]:
            value = ys[low]
    return value


def free_distance_numpy(
    position: np.ndarray,
    facing: np.ndarray,
    arena_size: float,
    viewer: np.ndarray,
    centre: np.ndarray,
    radius: np.ndarray,
) -> np.ndarray:
    """The numpy reference of :func:`free_distance`.

    ``viewer[p]`` sees the circle ``(centre[p], radius[p])`` (complex centres);
    ``viewer`` is sorted (as :class:`~swarm_env.neighbours.Neighbours` gives
    its pairs), so each robot's nearest circle is one ``minimum.reduceat``
    over its group, several times cheaper than ``np.minimum.at``.
    """
    origin, direction = sensor_rays(position, facing)
    dist = wall_distance(origin, direction, arena_size)
    if len(viewer):
        to_circle = circle_distance(origin[viewer], direction[viewer], centre, radius)
        starts = np.empty(len(viewer), dtype=bool)
        starts[0] = True
        np.not_equal(viewer[1:], viewer[:-1], out=starts[1:])
        first = np.flatnonzero(starts)
        robots = viewer[first]
        dist[robots] = np.minimum(dist[robots], np.minimum.reduceat(to_circle, first, axis=0))
    return dist


def raw_value(distance: np.ndarray) -> np.ndarray:
    """Noise-free raw reading for a free ray length (the Webots lookup table)."""
    return np.interp(distance, epuck.IR_TABLE_DISTANCE, epuck.IR_TABLE_VALUE)


def read(distance: np.ndarray, gain: np.ndarray, relative_noise: float, rng: np.random.Generator) -> np.ndarray:
    """Normalised readings in [0, 1] from free ray lengths, with gain and noise."""
    value = raw_value(distance) * gain
    if relative_noise > 0.0:
        value *= 1.0 + relative_noise * rng.standard_normal(value.shape)
    return value.clip(0.0, epuck.IR_MAX_VALUE) / epuck.IR_MAX_VALUE
