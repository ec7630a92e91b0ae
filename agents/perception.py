"""Reading observations and steering: the shared vocabulary of the scripted behaviours.

The numpy functions here work on arrays over robots. The compiled
controllers (``agents/*_kernels.py``) read the observation through
:class:`Glimpse` (or its kernel form :func:`glimpse`, in their one-kernel
steps), and use the scalar forms ``blob_at``, ``wrap_one``, ``clip_one``
and ``wheels_into``, which inline into their loops and round as the numpy
forms do.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numba
import numpy as np

from swarm_env.agents import messages
from swarm_env.agents.base import Knowledge
from swarm_env.compiled import remainder
from swarm_env.radio import Inbox
from swarm_env.robot.navigation import wrap_angle

TURN_GAIN = 0.8
"""Wheel-command difference per radian of heading error."""
FACING_TOLERANCE = np.radians(8)
"""How closely :func:`circle_to` must face along its line to count as in place, radians."""


@dataclass(frozen=True)
class Senses:
    """One step's observation split into what the behaviours use."""

    ir: np.ndarray
    ground: np.ndarray
    gps: np.ndarray
    heading: np.ndarray
    blob_seen: np.ndarray
    blob_bearing: np.ndarray
    blob_width: np.ndarray

    @classmethod
    def read(cls, obs: np.ndarray, knowledge: Knowledge) -> Senses:
        f = knowledge.layout.fields
        values = obs.astype(float)
        compass = values[:, f["compass"].slice]
        camera = values[:, f["camera"].slice]
        return cls(
            ir=values[:, f["ir"].slice],
            ground=values[:, f["ground"].slice],
            gps=values[:, f["gps"].slice],
            heading=np.arctan2(compass[:, 1], compass[:, 0]),
            blob_seen=camera[:, 0] > 0.5,
            blob_bearing=camera[:, 1] * knowledge.camera_half_fov,
            blob_width=camera[:, 2] * 2.0 * knowledge.camera_half_fov,
        )

    def blob_position(self, object_radius: float) -> np.ndarray:
        """Where each robot estimates the blob's centre (N, 2), from GPS, compass and apparent size.

        The apparent width ``w`` of a cylinder of radius ``R`` at centre
        distance ``d`` is ``2 asin(R / d)``; a blob wider than the camera's
        field saturates, which only happens within about two radii.
        """
        distance = object_radius / np.sin(np.maximum(self.blob_width, 1e-3) / 2.0)
        angle = self.heading + self.blob_bearing
        return self.gps + distance[:, None] * column_pair(np.cos(angle), np.sin(angle))


def perceive(obs: np.ndarray, inbox: Inbox, knowledge: Knowledge) -> tuple[Senses, messages.Heard, np.ndarray]:
    """What the numpy step of a scripted controller starts from: the senses, what each robot heard, and
    where each robot places the blob it sees (:meth:`Senses.blob_position`)."""
    senses = Senses.read(obs, knowledge)
    return senses, messages.Heard.read(inbox), senses.blob_position(knowledge.object_radius)


class Glimpse(NamedTuple):
    """One step's observation as the compiled controllers take it: the readings as float64 views, the
    compass heading, and the camera blob's half width and bearing already through ``sin`` and ``cos``
    (which stay in numpy, see ``agents/transporter_kernels.py``); :func:`blob_at` places the blob.

    A named tuple, not a frozen dataclass, because it is built every control step and a frozen
    dataclass sets each field through ``object.__setattr__``."""

    ir: np.ndarray
    gps: np.ndarray
    camera: np.ndarray
    heading: np.ndarray
    sin_half_width: np.ndarray
    cos_angle: np.ndarray
    sin_angle: np.ndarray

    @classmethod
    def read(cls, obs: np.ndarray, knowledge: Knowledge) -> Glimpse:
        at = knowledge.layout.slices
        values = obs.astype(float)
        compass, camera = values[:, at["compass"]], values[:, at["camera"]]
        heading = np.arctan2(compass[:, 1], compass[:, 0])
        half_width, angle = np.empty((2, len(values)))
        glance(camera, heading, knowledge.camera_half_fov, angle, half_width)
        return cls(
            values[:, at["ir"]], values[:, at["gps"]], camera, heading, np.sin(half_width), np.cos(angle), np.sin(angle)
        )


@numba.njit(cache=True)
def glimpse(
    obs: np.ndarray, columns: tuple[int, int, int, int, int], half_fov: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:meth:`Glimpse.read`'s fields, for a controller whose whole step is one kernel (where
    ``swarm_env.compiled.LIBM_MATH`` lets ``sin``, ``cos`` and ``atan2`` into kernels): the fields start at
    the ``columns`` of :func:`~swarm_env.agents.base.glimpse_columns`, and each reading widens to float64
    before any arithmetic, as ``obs.astype(float)`` widens it."""
    ir_start, ir_stop, gps_start, compass_start, camera_start = columns
    n = obs.shape[0]
    ir, gps, camera = np.empty((n, ir_stop - ir_start)), np.empty((n, 2)), np.empty((n, 3))
    heading = np.empty(n)
    for i in range(n):
        for j in range(ir_stop - ir_start):
            ir[i, j] = obs[i, ir_start + j]
        for j in range(2):
            gps[i, j] = obs[i, gps_start + j]
        for j in range(3):
            camera[i, j] = obs[i, camera_start + j]
        sine, cosine = np.float64(obs[i, compass_start + 1]), np.float64(obs[i, compass_start])
        heading[i] = math.atan2(sine, cosine)
    angle, half_width = np.empty(n), np.empty(n)
    glance(camera, heading, half_fov, angle, half_width)
    sin_half_width, cos_angle, sin_angle = np.empty(n), np.empty(n), np.empty(n)
    for i in range(n):
        sin_half_width[i] = math.sin(half_width[i])
        cos_angle[i] = math.cos(angle[i])
        sin_angle[i] = math.sin(angle[i])
    return ir, gps, camera, heading, sin_half_width, cos_angle, sin_angle


@numba.njit(inline="always")
def angles_into(vectors: np.ndarray, angle: np.ndarray) -> None:
    """``np.arctan2(vectors[:, 1], vectors[:, 0])`` into ``angle``, for the one-kernel controller steps."""
    for i in range(vectors.shape[0]):
        angle[i] = math.atan2(vectors[i, 1], vectors[i, 0])


@numba.njit(cache=True)
def glance(
    camera: np.ndarray, heading: np.ndarray, half_fov: float, angle: np.ndarray, half_width: np.ndarray
) -> None:
    """Each robot's bearing to its camera blob (``angle``, world frame) and half the blob's apparent width
    (at least 0.5 mrad), as ``Senses.read`` and ``Senses.blob_position`` compute them."""
    for i in range(len(heading)):
        angle[i] = heading[i] + camera[i, 1] * half_fov
        half_width[i] = max(camera[i, 2] * 2.0 * half_fov, 1e-3) / 2.0


@numba.njit(inline="always")
def blob_at(
    i: int,
    camera: np.ndarray,
    gps: np.ndarray,
    sin_half_width: np.ndarray,
    cos_angle: np.ndarray,
    sin_angle: np.ndarray,
    object_radius: float,
) -> tuple[bool, float, float]:
    """Whether robot ``i``'s camera sees a blob, and where :meth:`Senses.blob_position` places it, from
    the sine of half the blob's width and the cosine and sine of its bearing (:func:`glance`)."""
    distance = object_radius / sin_half_width[i]
    return camera[i, 0] > 0.5, gps[i, 0] + distance * cos_angle[i], gps[i, 1] + distance * sin_angle[i]


@numba.njit(inline="always")
def wrap_one(angle: float) -> float:
    """``swarm_env.robot.navigation.wrap_angle`` of one angle, for the compiled controllers."""
    return np.pi - remainder(np.pi - angle, 2.0 * np.pi)


@numba.njit(inline="always")
def clip_one(value: float, low: float, high: float) -> float:
    """numpy's ``clip`` of one value: the larger of it and ``low``, then the smaller of that and ``high``."""
    value = value if value > low else low
    return value if value < high else high


@numba.njit(inline="always")
def wheels_into(forward: float, turn: float, command: np.ndarray, i: int) -> None:
    """:func:`wheels` for robot ``i``, written into its row of ``command``."""
    command[i, 0] = clip_one(forward + turn, -1.0, 1.0)
    command[i, 1] = clip_one(forward - turn, -1.0, 1.0)


def column_pair(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """``np.column_stack((x, y))`` for two (N,) arrays, filled in place: the controllers build several such
    (N, 2) arrays a step, and this skips ``column_stack``'s general machinery."""
    pair = np.empty((len(x), 2), dtype=np.result_type(x, y))
    pair[:, 0] = x
    pair[:, 1] = y
    return pair


def unit(vectors: np.ndarray) -> np.ndarray:
    """Rows scaled to length 1 (zero rows stay zero)."""
    norm = np.hypot(vectors[:, 0], vectors[:, 1])
    return vectors / np.where(norm > 0, norm, 1.0)[:, None]


def wheels(forward: np.ndarray, turn: np.ndarray) -> np.ndarray:
    """Wheel commands (N, 2) in [-1, 1] from a forward command and a turn command (positive right).

    The motors saturate at full speed; the controller, not the simulator,
    owns that limit.
    """
    return column_pair(forward + turn, forward - turn).clip(-1.0, 1.0)


def heading_error(heading: np.ndarray, desired: np.ndarray) -> np.ndarray:
    """Signed angle (positive right) from each heading to the desired one."""
    return wrap_angle(desired - heading)


@numba.njit(cache=True)
def heading_error_into(heading: np.ndarray, desired: np.ndarray, error: np.ndarray) -> None:
    """:func:`heading_error` written into ``error``, for the compiled controllers (one call where numpy
    takes four)."""
    for i in range(heading.shape[0]):
        error[i] = wrap_one(desired[i] - heading[i])


def steer_to(gps: np.ndarray, heading: np.ndarray, target: np.ndarray, speed: float = 1.0) -> np.ndarray:
    """Wheel commands that drive each robot to its target point, turning on the spot when facing away."""
    offset = target - gps
    error = heading_error(heading, np.arctan2(offset[:, 1], offset[:, 0]))
    forward = speed * np.cos(error).clip(0.0, 1.0) ** 2
    return wheels(forward, TURN_GAIN * error)


def turn_to(heading: np.ndarray, desired: np.ndarray) -> np.ndarray:
    """Wheel commands that turn each robot on the spot towards a desired heading."""
    return wheels(np.zeros(len(heading)), (TURN_GAIN * heading_error(heading, desired)).clip(-0.6, 0.6))


def circle_to(
    gps: np.ndarray,
    heading: np.ndarray,
    centre: np.ndarray,
    line: np.ndarray,
    point: np.ndarray,
    reach: float,
    tolerance: float = 0.025,
    side: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Go round an object to a pushing ``point`` behind it on ``line``, then face along the line.

    A robot on the object's far side first heads for a waypoint beside it
    and just behind it, so as not to push the object while getting round:
    on ``side`` (+1 or -1 of the line, e.g. the side of the robot's slot),
    or by default on whichever side the robot already is. Returns the wheel
    commands and whether each robot is in place and facing along the line
    (within 8 degrees).
    """
    rel = gps - centre
    ahead = (rel * line).sum(axis=1) > -0.5 * reach
    if side is None:
        side = np.sign(rel[:, 0] * line[:, 1] - rel[:, 1] * line[:, 0])
        side = np.where(side == 0, 1.0, side)
    perpendicular = column_pair(line[:, 1], -line[:, 0])
    beside = centre + perpendicular * side[:, None] * (reach + 0.05) - line * (0.5 * reach + 0.03)
    waypoint = np.where(ahead[:, None], beside, point)
    gap = np.hypot(*(gps - point).T)
    at_point = ~ahead & (gap < tolerance)
    facing = np.arctan2(line[:, 1], line[:, 0])
    command = np.where(at_point[:, None], turn_to(heading, facing), steer_to(gps, heading, waypoint, speed=0.7))
    return command, at_point & (np.abs(heading_error(heading, facing)) < FACING_TOLERANCE)
