"""Static floor zones (destination strip, loading and collection circles).

Zones have no bodies: robots and objects drive over them. Sensors and tasks
ask which points lie in which zone, for many points at once.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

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
        """Boolean (n_points, n_zones): whether each point lies in each zone (a task asks every step, so
        an arena of one shape skips the other shape's test)."""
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
