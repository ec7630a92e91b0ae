"""Static floor zones (destination strip, loading and collection circles).

Zones have no bodies: robots and objects drive over them. Sensors and tasks
ask which points lie in which zone, for many points at once. The test of
one point against one zone, :func:`inside_zone`, is shared by the compiled
kernels here and in ``robot/ground.py``; :meth:`ZoneMap.contains` runs it as
a kernel equal bit for bit to its numpy path (``swarm_env/compiled.py``).
"""

from __future__ import annotations

from collections.abc import Sequence

import numba
import numpy as np

from swarm_env import compiled
from swarm_env.config import ZoneConfig


class ZoneMap:
    """The zones of one arena, queried with arrays of points."""

    def __init__(self, zones: Sequence[ZoneConfig], floor_reflectance: float) -> None:
        self.zones = tuple(zones)
        self.names = tuple(zone.name for zone in zones)
        self.reflectance = np.array([*(zone.reflectance for zone in zones), floor_reflectance])
        """Each zone's reflectance, then the plain floor's: indexed by :meth:`first_zone` (-1 is the floor)."""
        self._is_circle = np.array([zone.shape == "circle" for zone in zones], dtype=bool)
        self._center = np.array([zone.center for zone in zones], dtype=float).reshape(-1, 2)
        half = [np.asarray(zone.size, dtype=float) / 2.0 for zone in zones]
        self._half = np.array(half).reshape(-1, 2)
        self._radius = np.array([zone.radius for zone in zones])
        self._all_circles = bool(self._is_circle.all())
        self._no_circles = not self._is_circle.any()

    @property
    def geometry(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Arrays for compiled kernels: (is_circle, centre (Z, 2), half size (Z, 2), radius)."""
        return self._is_circle, self._center, self._half, self._radius

    def index(self, name: str) -> int:
        """Position of the zone called ``name``."""
        return self.names.index(name)

    def contains(self, points: np.ndarray) -> np.ndarray:
        """Boolean (n_points, n_zones): whether each point (n_points, 2) lies in each zone. A compiled
        kernel unless ``SWARM_ENV_COMPILED=0``."""
        if compiled.ENABLED:
            return _contains_compiled(points, self._is_circle, self._center, self._half, self._radius)
        return self.contains_numpy(points)

    def contains_numpy(self, points: np.ndarray) -> np.ndarray:
        """The numpy reference of :meth:`contains` (an arena of one shape skips the other shape's test)."""
        delta = points[:, None, :] - self._center[None, :, :]
        if self._all_circles:
            return np.einsum("pzk,pzk->pz", delta, delta) <= self._radius**2
        in_rect = np.all(np.abs(delta) <= self._half[None, :, :], axis=2)
        if self._no_circles:
            return in_rect
        in_circle = np.einsum("pzk,pzk->pz", delta, delta) <= self._radius**2
        return np.where(self._is_circle[None, :], in_circle, in_rect)

    def distance(self, points: np.ndarray) -> np.ndarray:
        """(n_points, n_zones): how far each point lies outside each zone's edge (0 inside it)."""
        delta = points[:, None, :] - self._center[None, :, :]
        to_circle = np.maximum(np.hypot(delta[..., 0], delta[..., 1]) - self._radius[None, :], 0.0)
        outside = np.maximum(np.abs(delta) - self._half[None, :, :], 0.0)
        to_rect = np.hypot(outside[..., 0], outside[..., 1])
        return np.where(self._is_circle[None, :], to_circle, to_rect)

    def first_zone(self, points: np.ndarray) -> np.ndarray:
        """Index of the first zone containing each point, or -1 for plain floor."""
        if not self.zones:
            return np.full(len(points), -1)
        inside = self.contains(points)
        return np.where(inside.any(axis=1), inside.argmax(axis=1), -1)


@numba.njit(inline="always")
def inside_zone(
    x: float, y: float, zone: int, is_circle: np.ndarray, centre: np.ndarray, half: np.ndarray, radius: np.ndarray
) -> bool:
    """Whether the point (x, y) lies in ``zone`` (the arrays of :attr:`ZoneMap.geometry`), rounded as
    :meth:`ZoneMap.contains_numpy` rounds it."""
    dx, dy = x - centre[zone, 0], y - centre[zone, 1]
    if is_circle[zone]:
        return dx * dx + dy * dy <= radius[zone] ** 2
    return abs(dx) <= half[zone, 0] and abs(dy) <= half[zone, 1]


@numba.njit(cache=True)
def _contains_compiled(
    points: np.ndarray, is_circle: np.ndarray, centre: np.ndarray, half: np.ndarray, radius: np.ndarray
) -> np.ndarray:
    """:meth:`ZoneMap.contains_numpy` as one loop over points and zones."""
    out = np.empty((points.shape[0], is_circle.shape[0]), dtype=np.bool_)
    for p in range(points.shape[0]):
        for zone in range(is_circle.shape[0]):
            out[p, zone] = inside_zone(points[p, 0], points[p, 1], zone, is_circle, centre, half, radius)
    return out
