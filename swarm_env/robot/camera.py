"""The front camera reduced to a red-blob detector (thesis 3.2.1, chapters 4-5).

A robot sees a red cylinder when the cylinder's centre lies within the
camera's cone (+-30 degrees by default) and range, and no other body (robot
or cylinder) between them covers the line of sight to that centre. Of the
visible blobs, the one that looks largest is reported: its bearing
(positive to the right) and its apparent width, the angle it subtends.

Any body that can block the view of a cylinder lies within ``range +
radius`` of it, so one ball query around each red cylinder yields both its
possible viewers and its possible occluders. The direction of each sight
line and the arcsine behind each apparent width are computed in numpy: on
CPUs with AVX-512, numpy's ``arctan2`` and ``arcsin`` take SIMD paths whose
last bits differ from libm's, which numba calls, so a compiled ``atan2``
would change trajectories there. Where they agree
(``swarm_env.compiled.LIBM_MATH``), a small swarm's camera runs as one
kernel with those two inside it (:func:`_sense_into`). Everything else
(the sight lines and their lengths, the bearing from the viewer's heading,
the occlusion test, the choice of blob and the scaled observation slots)
runs in two compiled kernels, equal bit for bit to the numpy reference
:func:`detect_numpy` (``swarm_env/compiled.py``).
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numba
import numpy as np

from swarm_env import compiled
from swarm_env.neighbours import DENSE_LIMIT, USE_KERNELS, Neighbours, around_into, ragged_members
from swarm_env.robot.navigation import wrap_angle


class Scene(NamedTuple):
    """What the swarm's cameras look at."""

    n_robots: int
    """The viewers: the first ``n_robots`` bodies of ``near``."""
    heading: np.ndarray
    """(n_robots,) each viewer's heading, rad."""
    near: Neighbours
    """The step's pair query over every body, robots first."""
    radius: np.ndarray
    """Each body's radius, m."""
    red: np.ndarray
    """The bodies that are red cylinders."""


class SightBuffers:
    """The arrays :func:`sense` fills with each step's sight lines, kept by a simulator from step to step
    (a kernel that fills given arrays skips their allocation). Sized for the most a ball query can return
    (every body near every red cylinder), so they never grow."""

    def __init__(self, n_bodies: int, n_red: int) -> None:
        size = n_bodies * n_red
        self.ball, self.member = np.empty(size, dtype=np.intp), np.empty(size, dtype=np.intp)
        self.sight = np.empty((size, 2))
        self.dist, self.cover, self.direction = np.empty(size), np.empty(size), np.empty(size)


class Sight(NamedTuple):
    """What the cone test and the occlusion read, as :func:`_sight` gives it (a plain tuple in this
    order): the swarm's size and headings, the bodies' centres and radii, the red cylinders, the ball
    query around them (each entry's cylinder and member), and each viewer's sight-line length,
    direction and half apparent width, in the order of ``member``'s robots."""

    n_robots: int
    heading: np.ndarray
    centres: np.ndarray
    radius: np.ndarray
    red: np.ndarray
    ball: np.ndarray
    member: np.ndarray
    dist: np.ndarray
    direction: np.ndarray
    half_apparent: np.ndarray


def sense(scene: Scene, view_range: float, half_fov: float, largest_radius: float | None = None,
          buffers: SightBuffers | None = None) -> np.ndarray:
    """The camera's observation slots, (N, 3): 1 when a red blob is seen (else 0), its bearing over the
    half field of view, and its apparent width over the whole field of view, at most 1. All three are 0
    for a robot that sees nothing; an arena without red cylinders skips the detection.

    ``largest_radius`` is ``radius.max()``, which a caller stepping every control step passes once
    instead of having it taken again on every call; ``buffers`` (for ``near``'s bodies and ``red``), when
    given, receive the sight lines of a swarm of up to ``DENSE_LIMIT`` bodies."""
    n_robots, heading, near, radius, red = scene
    if len(red) == 0:
        return np.zeros((n_robots, 3))
    if compiled.ENABLED:
        readings = np.empty((n_robots, 3))
        if compiled.LIBM_MATH and buffers is not None and near.n_bodies <= DENSE_LIMIT and USE_KERNELS:
            _check_room(buffers, near.n_bodies, len(red))
            largest = float(radius.max()) if largest_radius is None else largest_radius
            b = buffers
            _sense_into(
                n_robots, heading, near.centres, radius, red, view_range + largest, view_range, half_fov, b.ball,
                b.member, b.sight, b.dist, b.cover, b.direction, readings,
            )  # fmt: skip
            return readings
        sight = _sight(scene, view_range, largest_radius, buffers)
        _readings_into(sight, view_range, half_fov, readings)
        return readings
    seen, bearing, width = detect_numpy(scene, view_range, half_fov)
    readings = np.empty((n_robots, 3))
    readings[:, 0] = seen
    readings[:, 1] = bearing / half_fov
    readings[:, 2] = np.minimum(width / (2 * half_fov), 1.0)
    return readings


def detect(scene: Scene, view_range: float, half_fov: float,
           largest_radius: float | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Largest visible red blob per robot: (seen, bearing rad, apparent width rad); ``largest_radius``
    as for :func:`sense`."""
    if not compiled.ENABLED or len(scene.red) == 0:
        return detect_numpy(scene, view_range, half_fov)
    sight = _sight(scene, view_range, largest_radius)
    return _detect_compiled(sight, view_range, half_fov)


def _sight(scene: Scene, view_range: float, largest_radius: float | None,
           buffers: SightBuffers | None = None) -> tuple[Any, ...]:
    """The compiled kernels' :class:`Sight` up to the view range: the ball query around each red cylinder, and
    each viewer's sight line, with its direction and half its apparent width (the arcsine) taken in numpy
    (see the module's note); the kernels double the half width, which is exact. A swarm of up to
    ``DENSE_LIMIT`` bodies gets them in one call, into ``buffers`` when given."""
    n_robots, heading, near, radius, red = scene
    centres = near.centres
    largest = float(radius.max()) if largest_radius is None else largest_radius
    if near.n_bodies <= DENSE_LIMIT and USE_KERNELS:
        if buffers is None:
            buffers = SightBuffers(near.n_bodies, len(red))
        _check_room(buffers, near.n_bodies, len(red))
        b = buffers
        p, q = _around_sightlines_into(
            n_robots, centres, radius, red, view_range + largest, b.ball, b.member, b.sight, b.dist, b.cover
        )
        ball, member, sight, dist, cover = b.ball[:p], b.member[:p], b.sight[:q], b.dist[:q], b.cover[:q]
        direction = np.arctan2(sight[:, 1], sight[:, 0], out=b.direction[:q])
    else:
        ball, member = near.around(red, view_range + largest)
        sight, dist, cover = _sightlines_compiled(n_robots, centres, radius, red, ball, member)
        direction = np.arctan2(sight[:, 1], sight[:, 0])
    half_apparent = np.arcsin(cover, out=cover)
    return n_robots, heading, centres, radius, red, ball, member, dist, direction, half_apparent


def _check_room(buffers: SightBuffers, n_bodies: int, n_red: int) -> None:
    """Refuse buffers too small for the sight lines of ``n_bodies`` bodies around ``n_red`` red cylinders."""
    if len(buffers.ball) < n_bodies * n_red:
        raise ValueError(
            f"buffers: room for {len(buffers.ball)} sight lines, but {n_bodies} bodies and {n_red} red "
            f"cylinders need {n_bodies * n_red}"
        )


def _sightlines(
    n_robots: int, heading: np.ndarray, centres: np.ndarray, red: np.ndarray, ball: np.ndarray, member: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """For each robot of the ball query around each red cylinder: the robot, its ball, the cylinder, the
    sight vector, its length and its bearing from the robot's heading (in numpy, see the module's note)."""
    is_viewer = member < n_robots
    viewer, ball_of = member[is_viewer], ball[is_viewer]
    target = red[ball_of]
    sight = centres[target] - centres[viewer]
    dist = np.hypot(sight[:, 0], sight[:, 1])
    return viewer, ball_of, target, sight, dist, _bearing(sight, heading[viewer])


def _bearing(sight: np.ndarray, heading: np.ndarray) -> np.ndarray:
    """Each sight vector's (P, 2) angle from its viewer's heading, in numpy (see the module's note)."""
    return wrap_angle(np.arctan2(sight[:, 1], sight[:, 0]) - heading)


@numba.njit(cache=True)
def _sightlines_compiled(
    n_robots: int, centres: np.ndarray, radius: np.ndarray, red: np.ndarray, ball: np.ndarray, member: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`_sightlines` up to the bearing, in one loop over the ball query: each viewer's sight
    vector (P, 2) and its length, and the sine of half the angle its cylinder subtends
    (``min(radius / length, 1)``, the argument of :func:`_apparent_width`'s arcsine)."""
    n_viewers = 0
    for p in range(member.shape[0]):
        n_viewers += member[p] < n_robots
    sight = np.empty((n_viewers, 2))
    dist, cover = np.empty(n_viewers), np.empty(n_viewers)
    _sightlines_into(n_robots, centres, radius, red, ball, member, member.shape[0], sight, dist, cover)
    return sight, dist, cover


@numba.njit(cache=True)
def _sightlines_into(
    n_robots: int,
    centres: np.ndarray,
    radius: np.ndarray,
    red: np.ndarray,
    ball: np.ndarray,
    member: np.ndarray,
    n_members: int,
    sight: np.ndarray,
    dist: np.ndarray,
    cover: np.ndarray,
) -> int:
    """:func:`_sightlines_compiled` over the first ``n_members`` entries of the ball query, into ``sight``,
    ``dist`` and ``cover``; returns how many viewers it wrote."""
    q = 0
    for p in range(n_members):
        if member[p] >= n_robots:
            continue
        target = red[ball[p]]
        sight[q, 0] = centres[target, 0] - centres[member[p], 0]
        sight[q, 1] = centres[target, 1] - centres[member[p], 1]
        dist[q] = np.hypot(sight[q, 0], sight[q, 1])
        cover[q] = min(radius[target] / dist[q], 1.0)
        q += 1
    return q


@numba.njit(cache=True)
def _around_sightlines_into(
    n_robots: int,
    centres: np.ndarray,
    radius: np.ndarray,
    red: np.ndarray,
    reach: float,
    ball: np.ndarray,
    member: np.ndarray,
    sight: np.ndarray,
    dist: np.ndarray,
    cover: np.ndarray,
) -> tuple[int, int]:
    """``Neighbours.around(red, reach)`` for a small swarm (its compiled form) and
    :func:`_sightlines_compiled` over it, in one call, into :class:`SightBuffers`' arrays: returns the
    sizes of the ball query and of the sight lines."""
    p = around_into(centres[:, 0], centres[:, 1], red, reach, ball, member)
    return p, _sightlines_into(n_robots, centres, radius, red, ball, member, p, sight, dist, cover)


@numba.njit(cache=True)
def _sense_into(
    n_robots: int,
    heading: np.ndarray,
    centres: np.ndarray,
    radius: np.ndarray,
    red: np.ndarray,
    reach: float,
    view_range: float,
    half_fov: float,
    ball: np.ndarray,
    member: np.ndarray,
    sight: np.ndarray,
    dist: np.ndarray,
    cover: np.ndarray,
    direction: np.ndarray,
    readings: np.ndarray,
) -> None:
    """:func:`sense` for a small swarm as one kernel, where ``compiled.LIBM_MATH`` lets ``atan2`` and
    ``asin`` into kernels: :func:`_around_sightlines_into`, each sight line's direction and half apparent
    width (taken in numpy between kernels elsewhere), and :func:`_readings_into`, into the buffers of
    :class:`SightBuffers` and ``readings``."""
    p, q = _around_sightlines_into(n_robots, centres, radius, red, reach, ball, member, sight, dist, cover)
    for k in range(q):
        direction[k] = math.atan2(sight[k, 1], sight[k, 0])
        cover[k] = math.asin(cover[k])
    sight = (n_robots, heading, centres, radius, red, ball[:p], member[:p], dist[:q], direction[:q], cover[:q])
    _readings_into(sight, view_range, half_fov, readings)


def _apparent_width(radius: np.ndarray, dist: np.ndarray) -> np.ndarray:
    """The angle a cylinder of ``radius`` subtends at centre distance ``dist``."""
    return 2.0 * np.arcsin(np.minimum(radius / dist, 1.0))


def detect_numpy(scene: Scene, view_range: float, half_fov: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The numpy reference of :func:`detect`."""
    n_robots, heading, near, radius, red = scene
    seen = np.zeros(n_robots, dtype=bool)
    bearing = np.zeros(n_robots)
    width = np.zeros(n_robots)
    if len(red) == 0:
        return seen, bearing, width
    centres = near.centres
    ball, member = near.around(red, view_range + float(radius.max()))
    counts = np.bincount(ball, minlength=len(red))
    viewer, ball_of, target, sight, dist, angle = _sightlines(n_robots, heading, centres, red, ball, member)
    ok = (dist <= view_range) & (np.abs(angle) <= half_fov)
    viewer, ball_of, target, sight, dist, angle = (
        viewer[ok], ball_of[ok], target[ok], sight[ok], dist[ok], angle[ok]
    )
    owner, slot = ragged_members(counts, ball_of)
    other = member[slot]
    unit = sight[owner] / dist[owner, None]
    to_other = centres[other] - centres[viewer[owner]]
    along = to_other[:, 0] * unit[:, 0] + to_other[:, 1] * unit[:, 1]
    across = np.abs(to_other[:, 0] * unit[:, 1] - to_other[:, 1] * unit[:, 0])
    covers = (
        (other != viewer[owner])
        & (other != target[owner])
        & (along > 0.0)
        & (along < dist[owner])
        & (across < radius[other])
    )
    visible = np.bincount(owner[covers], minlength=len(viewer)) == 0
    viewer, angle, dist, target = viewer[visible], angle[visible], dist[visible], target[visible]
    apparent = _apparent_width(radius[target], dist)
    order = np.lexsort((-apparent, viewer))
    first = np.ones(len(order), dtype=bool)
    first[1:] = viewer[order][1:] != viewer[order][:-1]
    best = order[first]
    seen[viewer[best]] = True
    bearing[viewer[best]] = angle[best]
    width[viewer[best]] = apparent[best]
    return seen, bearing, width


@numba.njit(cache=True)
def _detect_compiled(sight: tuple, view_range: float, half_fov: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`detect_numpy`'s cone test, occlusion and choice, as loops over the ball query's
    viewer-cylinder pairs, whose distance, sight direction and half apparent width come in (in the order of
    ``member``'s robots); the bearing is the direction less the viewer's heading, wrapped as
    ``wrap_angle`` wraps it. The first of the largest visible blobs (in the query's order) wins a tie, as
    the reference's stable sort gives. ``sight`` is a :class:`Sight`."""
    n_robots, heading, centres, radius, red, ball, member, dist, direction, half_apparent = sight
    seen = np.zeros(n_robots, dtype=np.bool_)
    bearing = np.zeros(n_robots)
    width = np.zeros(n_robots)
    first = np.zeros(red.shape[0] + 1, dtype=np.int64)
    for p in range(ball.shape[0]):
        first[ball[p] + 1] += 1
    first = np.cumsum(first)
    pair = -1
    for p in range(ball.shape[0]):
        viewer = member[p]
        if viewer >= n_robots:
            continue
        pair += 1
        distance = dist[pair]
        angle = np.pi - compiled.remainder(np.pi - (direction[pair] - heading[viewer]), 2.0 * np.pi)
        if not (distance <= view_range and abs(angle) <= half_fov):
            continue
        target = red[ball[p]]
        unit_x = (centres[target, 0] - centres[viewer, 0]) / distance
        unit_y = (centres[target, 1] - centres[viewer, 1]) / distance
        covered = False
        for q in range(first[ball[p]], first[ball[p] + 1]):
            other = member[q]
            to_x = centres[other, 0] - centres[viewer, 0]
            to_y = centres[other, 1] - centres[viewer, 1]
            along = to_x * unit_x + to_y * unit_y
            across = abs(to_x * unit_y - to_y * unit_x)
            if other != viewer and other != target and along > 0.0 and along < distance and across < radius[other]:
                covered = True
                break
        if covered:
            continue
        apparent = 2.0 * half_apparent[pair]
        if not seen[viewer] or apparent > width[viewer]:
            seen[viewer] = True
            bearing[viewer] = angle
            width[viewer] = apparent
    return seen, bearing, width


@numba.njit(cache=True)
def _readings_into(sight: tuple, view_range: float, half_fov: float, readings: np.ndarray) -> None:
    """:func:`sense`'s readings (N, 3) from :func:`_detect_compiled`'s, scaled as the numpy path scales them,
    into ``readings`` (given by the caller)."""
    seen, bearing, width = _detect_compiled(sight, view_range, half_fov)
    for i in range(sight[0]):
        readings[i, 0] = 1.0 if seen[i] else 0.0
        readings[i, 1] = bearing[i] / half_fov
        scaled = width[i] / (2 * half_fov)
        readings[i, 2] = scaled if scaled <= 1.0 else 1.0
