"""The front camera reduced to a red-blob detector (thesis 3.2.1, chapters 4-5).

A robot sees a red cylinder when the cylinder's centre lies within the
camera's cone (+-30 degrees by default) and range, and no other body (robot
or cylinder) nearer to the robot covers the line of sight to that centre.
Of the visible blobs, the one that looks largest is reported: its bearing
(positive to the right) and its apparent width, the angle it subtends.
"""

from __future__ import annotations

import numpy as np

from swarm_env.neighbours import Neighbours
from swarm_env.robot.navigation import wrap_angle


def detect(
    n_robots: int,
    heading: np.ndarray,
    near: Neighbours,
    radius: np.ndarray,
    is_red: np.ndarray,
    view_range: float,
    half_fov: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Largest visible red blob per robot: (seen, bearing rad, apparent width rad)."""
    seen = np.zeros(n_robots, dtype=bool)
    bearing = np.zeros(n_robots)
    width = np.zeros(n_robots)
    looks = (near.src < n_robots) & is_red[near.dst] & (near.dist <= view_range)
    candidates = np.flatnonzero(looks)
    if len(candidates) == 0:
        return seen, bearing, width
    viewer = near.src[candidates]
    sight = near.delta[candidates]
    angle = wrap_angle(np.arctan2(sight[:, 1], sight[:, 0]) - heading[viewer])
    in_cone = np.abs(angle) <= half_fov
    candidates, viewer, sight, angle = candidates[in_cone], viewer[in_cone], sight[in_cone], angle[in_cone]
    target_dist = near.dist[candidates]
    blocked = _occluded(near, candidates, viewer, sight, target_dist, radius)
    visible = ~blocked
    candidates, viewer, angle, target_dist = (
        candidates[visible],
        viewer[visible],
        angle[visible],
        target_dist[visible],
    )
    target_radius = radius[near.dst[candidates]]
    apparent = 2.0 * np.arcsin(np.minimum(target_radius / target_dist, 1.0))
    order = np.lexsort((-apparent, viewer))
    first = np.ones(len(order), dtype=bool)
    first[1:] = viewer[order][1:] != viewer[order][:-1]
    best = order[first]
    seen[viewer[best]] = True
    bearing[viewer[best]] = angle[best]
    width[viewer[best]] = apparent[best]
    return seen, bearing, width


def _occluded(
    near: Neighbours,
    candidates: np.ndarray,
    viewer: np.ndarray,
    sight: np.ndarray,
    target_dist: np.ndarray,
    radius: np.ndarray,
) -> np.ndarray:
    """Whether some other body nearer the viewer crosses each line of sight."""
    blocked = np.zeros(len(candidates), dtype=bool)
    if len(candidates) == 0:
        return blocked
    owner, pair = near.expand(viewer)
    other = near.dst[pair]
    nearer = (other != near.dst[candidates][owner]) & (near.dist[pair] < target_dist[owner])
    owner, pair, other = owner[nearer], pair[nearer], other[nearer]
    unit = sight[owner] / target_dist[owner, None]
    along = np.einsum("pk,pk->p", near.delta[pair], unit)
    across = np.abs(near.delta[pair, 0] * unit[:, 1] - near.delta[pair, 1] * unit[:, 0])
    covers = (along > 0.0) & (across < radius[other])
    np.logical_or.at(blocked, owner[covers], True)
    return blocked
