"""Compiled kernels of the forager's step (agents/forager.py), equal bit for bit to its numpy method.

As with the transporter (``agents/transporter_kernels.py``), each rule reads
only the robot's own memory, observation and inbox, so the step is a loop
over robots; ``arctan2``, ``cos`` and ``sin`` stay in numpy between the
kernels (or, where ``swarm_env.compiled.LIBM_MATH`` holds, :func:`act` takes
them in one kernel with the four):

1. :func:`decide`: tracking, claiming, giving up, delivering and the stall
   watch, up to the candidate angles of ``_push_line``;
2. :func:`line_up`: the push line that fits, the pushing point and the
   vector to the object;
3. :func:`steer`: the off-line check, the heading error towards the object,
   and for aligning robots the waypoint of ``circle_to``;
4. :func:`finish`: the wheel commands and the claims.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from swarm_env.agents import forager_rules as rules
from swarm_env.agents import messages, perception
from swarm_env.agents.messages import IN_KIND, IN_X, IN_Y
from swarm_env.agents.perception import Glimpse
from swarm_env.radio import ORIGIN

_SAME_OBJECT_SQUARED = rules.SAME_OBJECT * rules.SAME_OBJECT


@numba.njit(inline="always")
def _claimed_near(valid: np.ndarray, content: np.ndarray, i: int, x: float, y: float, k: int) -> bool:
    """Whether packet ``k`` of robot ``i`` is a claim on an object within ``rules.SAME_OBJECT`` of (x, y)."""
    dx = content[i, k, IN_X] - x
    dy = content[i, k, IN_Y] - y
    return valid[i, k] and content[i, k, IN_KIND] == messages.CLAIM and dx * dx + dy * dy <= _SAME_OBJECT_SQUARED


@numba.njit(cache=True)
def decide(
    g: tuple[np.ndarray, ...],
    mail: tuple[np.ndarray, np.ndarray, np.ndarray],
    memory: tuple[np.ndarray, ...],
    geometry: tuple[float, ...],
    dt: float,
    angles: np.ndarray,
) -> None:
    """``act`` up to ``_push_line``'s candidate angles (N, len(rules.TURNS)), which it writes into ``angles``.
    ``g``, ``memory`` and ``geometry`` hold the fields of ``Glimpse``, ``rules.ForagerMemory`` and
    ``rules.ForagerGeometry`` in order, and ``mail`` is ``messages.mail``'s (plain tuples, which numba takes
    faster than named ones)."""
    _, gps, camera, _, sin_half_width, cos_angle, sin_angle = g
    valid, header, content = mail
    state, target, clock, unseen, detour, best_depth, stalled = memory
    strip_top, arena_size, object_radius, _, _ = geometry
    n, capacity = valid.shape
    for i in range(n):
        blob_seen, seen_x, seen_y = perception.blob_at(
            i, camera, gps, sin_half_width, cos_angle, sin_angle, object_radius
        )
        clock[i] += dt
        unseen[i] = 0.0 if blob_seen else unseen[i] + dt
        busy = state[i] == rules.APPROACH or state[i] == rules.ALIGN or state[i] == rules.PUSH
        if busy and blob_seen and np.hypot(seen_x - target[i, 0], seen_y - target[i, 1]) < 2 * rules.SAME_OBJECT:
            target[i, 0] = seen_x
            target[i, 1] = seen_y
        claimed_by_other = False
        for k in range(capacity):
            claimed_by_other |= _claimed_near(valid, content, i, seen_x, seen_y, k)
        if blob_seen and not claimed_by_other and seen_y < strip_top and state[i] == rules.WANDER:
            target[i, 0] = seen_x
            target[i, 1] = seen_y
            state[i], clock[i] = rules.APPROACH, 0.0
        outranked = False
        for k in range(capacity):
            outranked |= _claimed_near(valid, content, i, target[i, 0], target[i, 1], k) and header[i, k, ORIGIN] < i
        if busy and (outranked or unseen[i] > rules.LOST_AFTER):
            state[i], clock[i] = rules.WANDER, 0.0
        if state[i] == rules.ALIGN and clock[i] > rules.ALIGN_TIMEOUT:
            state[i], clock[i] = rules.WANDER, 0.0
        if state[i] == rules.PUSH and target[i, 1] > strip_top + object_radius:
            state[i], clock[i] = rules.BACK_OFF, 0.0
        if not rules.LINED_UP[state[i]]:
            detour[i] = 0.0

        # _watch_for_stalls
        pushing = state[i] == rules.PUSH
        if target[i, 1] > best_depth[i] + rules.STALL_PROGRESS or not pushing:
            best_depth[i] = target[i, 1]
            stalled[i] = 0.0
        else:
            stalled[i] = stalled[i] + dt
        if pushing and stalled[i] > rules.STALL_TIME:
            detour[i] = -rules.DETOUR if detour[i] > 0 else rules.DETOUR
            state[i], clock[i] = rules.ALIGN, 0.0
        if state[i] == rules.BACK_OFF and clock[i] > rules.BACK_OFF_TIME:
            state[i], clock[i] = rules.WANDER, 0.0

        towards_centre = 1.0 if target[i, 0] < arena_size / 2 else -1.0
        for j in range(len(rules.TURNS)):
            angles[i, j] = (np.pi / 2 + detour[i]) - towards_centre * rules.TURNS[j]


@numba.njit(cache=True)
def line_up(
    gps: np.ndarray,
    state: np.ndarray,
    clock: np.ndarray,
    target: np.ndarray,
    cos_angles: np.ndarray,
    sin_angles: np.ndarray,
    reach: float,
    low: float,
    high: float,
    line: np.ndarray,
    behind: np.ndarray,
    to_target: np.ndarray,
) -> None:
    """``_push_line`` from the candidate lines' cosines and sines, the pushing point ``behind``, the vector
    ``to_target`` from GPS to the object, and the switch from approach to align."""
    for i in range(len(state)):
        choice = 0
        for j in range(cos_angles.shape[1]):
            x = target[i, 0] - cos_angles[i, j] * (reach + rules.CLEARANCE)
            y = target[i, 1] - sin_angles[i, j] * (reach + rules.CLEARANCE)
            if x >= low and x <= high and y >= low and y <= high:
                choice = j
                break
        line[i, 0] = cos_angles[i, choice]
        line[i, 1] = sin_angles[i, choice]
        behind[i, 0] = target[i, 0] - line[i, 0] * (reach + rules.CLEARANCE)
        behind[i, 1] = target[i, 1] - line[i, 1] * (reach + rules.CLEARANCE)
        to_target[i, 0] = target[i, 0] - gps[i, 0]
        to_target[i, 1] = target[i, 1] - gps[i, 1]
        if state[i] == rules.APPROACH and np.hypot(to_target[i, 0], to_target[i, 1]) < reach + 0.06:
            state[i], clock[i] = rules.ALIGN, 0.0


@numba.njit(cache=True)
def steer(
    gps: np.ndarray,
    heading: np.ndarray,
    state: np.ndarray,
    clock: np.ndarray,
    target: np.ndarray,
    line: np.ndarray,
    behind: np.ndarray,
    line_angle: np.ndarray,
    target_angle: np.ndarray,
    reach: float,
    aim_error: np.ndarray,
    to_waypoint: np.ndarray,
    at_point: np.ndarray,
) -> None:
    """The off-line check (push to align), each robot's heading error towards its object (``steer_to``'s),
    and for aligning robots the vector to ``circle_to``'s waypoint and whether they are at the point."""
    for i in range(len(state)):
        if state[i] == rules.PUSH and abs(perception.wrap_one(target_angle[i] - line_angle[i])) > rules.OFF_LINE:
            state[i], clock[i] = rules.ALIGN, 0.0
        aim_error[i] = perception.wrap_one(target_angle[i] - heading[i])
        at_point[i] = False
        to_waypoint[i, 0] = 0.0
        to_waypoint[i, 1] = 0.0
        if state[i] == rules.ALIGN:
            lx, ly = line[i, 0], line[i, 1]
            rel_x = gps[i, 0] - target[i, 0]
            rel_y = gps[i, 1] - target[i, 1]
            if rel_x * lx + rel_y * ly > -0.5 * reach:
                cross = rel_x * ly - rel_y * lx
                side = 1.0 if cross >= 0 else -1.0
                back = 0.5 * reach + 0.03
                to_waypoint[i, 0] = ((target[i, 0] + ly * side * (reach + 0.05)) - lx * back) - gps[i, 0]
                to_waypoint[i, 1] = ((target[i, 1] + -lx * side * (reach + 0.05)) - ly * back) - gps[i, 1]
            else:
                to_waypoint[i, 0] = behind[i, 0] - gps[i, 0]
                to_waypoint[i, 1] = behind[i, 1] - gps[i, 1]
                at_point[i] = np.hypot(gps[i, 0] - behind[i, 0], gps[i, 1] - behind[i, 1]) < 0.025


@numba.njit(cache=True)
def finish(
    heading: np.ndarray,
    camera: np.ndarray,
    half_fov: float,
    state: np.ndarray,
    clock: np.ndarray,
    target: np.ndarray,
    line_angle: np.ndarray,
    aim_error: np.ndarray,
    cos_aim_error: np.ndarray,
    waypoint_error: np.ndarray,
    cos_waypoint_error: np.ndarray,
    at_point: np.ndarray,
    command: np.ndarray,
    payload: np.ndarray,
) -> None:
    """The wheel commands of approaching, aligning (``circle_to``; a robot in place starts pushing),
    pushing and backing-off robots, and the claims."""
    for i in range(len(state)):
        if state[i] == rules.APPROACH:
            forward = perception.clip_one(cos_aim_error[i], 0.0, 1.0)
            perception.wheels_into(1.0 * (forward * forward), perception.TURN_GAIN * aim_error[i], command, i)
        if state[i] == rules.ALIGN:
            facing_error = perception.wrap_one(line_angle[i] - heading[i])
            if at_point[i]:
                turn = perception.clip_one(perception.TURN_GAIN * facing_error, -0.6, 0.6)
                perception.wheels_into(0.0, turn, command, i)
            else:
                forward = perception.clip_one(cos_waypoint_error[i], 0.0, 1.0)
                perception.wheels_into(0.7 * (forward * forward), perception.TURN_GAIN * waypoint_error[i], command, i)
            if at_point[i] and abs(facing_error) < perception.FACING_TOLERANCE:
                state[i], clock[i] = rules.PUSH, 0.0
        if state[i] == rules.PUSH:
            perception.wheels_into(0.8, 1.5 * (camera[i, 1] * half_fov) if camera[i, 0] > 0.5 else 0.0, command, i)
        if state[i] == rules.BACK_OFF:
            perception.wheels_into(-0.5, 0.3, command, i)
        if rules.CLAIMING[state[i]]:
            payload[i, messages.KIND] = messages.CLAIM
            payload[i, messages.X] = target[i, 0]
            payload[i, messages.Y] = target[i, 1]


@numba.njit(cache=True)
def act(
    reading: tuple[np.ndarray, tuple[int, int, int, int, int], float],
    mail: tuple[np.ndarray, np.ndarray, np.ndarray],
    memory: tuple[np.ndarray, ...],
    geometry: tuple[float, ...],
    dt: float,
    out: tuple[np.ndarray, np.ndarray],
) -> None:
    """``Forager._act_split`` as one kernel, for where ``swarm_env.compiled.LIBM_MATH`` lets ``sin``, ``cos`` and
    ``atan2`` into kernels. ``reading`` holds the observation rows, the columns of
    :func:`~swarm_env.agents.base.glimpse_columns` and the camera's half field of view, read as
    ``swarm_env.agents.perception.Glimpse`` reads them; the four kernels above follow, with the angles taken
    between them. ``out`` is the (command, payload) to write: the command arrives holding the wander
    behaviour's, and the payload zeroed."""
    obs, columns, half_fov = reading
    command, payload = out
    n = obs.shape[0]
    g = Glimpse(*perception.glimpse(obs, columns, half_fov))
    gps, heading, camera = g.gps, g.heading, g.camera
    state, target, clock, _, _, _, _ = memory
    _, arena_size, _, reach, low = geometry
    angles = np.empty((n, len(rules.TURNS)))
    decide(g, mail, memory, geometry, dt, angles)
    cos_angles, sin_angles = np.empty_like(angles), np.empty_like(angles)
    for i in range(n):
        for j in range(angles.shape[1]):
            cos_angles[i, j] = math.cos(angles[i, j])
            sin_angles[i, j] = math.sin(angles[i, j])
    line, behind, to_target = np.empty((n, 2)), np.empty((n, 2)), np.empty((n, 2))
    line_up(gps, state, clock, target, cos_angles, sin_angles, reach, low, arena_size - low, line, behind, to_target)
    line_angle, target_angle = np.empty(n), np.empty(n)
    perception.angles_into(line, line_angle)
    perception.angles_into(to_target, target_angle)
    aim_error, to_waypoint, at_point = np.empty(n), np.empty((n, 2)), np.empty(n, dtype=np.bool_)
    steer(
        gps, heading, state, clock, target, line, behind, line_angle, target_angle, reach, aim_error, to_waypoint,
        at_point,
    )  # fmt: skip
    waypoint_angle, waypoint_error = np.empty(n), np.empty(n)
    perception.angles_into(to_waypoint, waypoint_angle)
    perception.heading_error_into(heading, waypoint_angle, waypoint_error)
    cos_aim_error, cos_waypoint_error = np.empty(n), np.empty(n)
    for i in range(n):
        cos_aim_error[i] = math.cos(aim_error[i])
        cos_waypoint_error[i] = math.cos(waypoint_error[i])
    finish(
        heading, camera, half_fov, state, clock, target, line_angle, aim_error, cos_aim_error, waypoint_error,
        cos_waypoint_error, at_point, command, payload,
    )  # fmt: skip
