"""Compiled kernels of the pair transporter's step, equal bit for bit to its numpy methods.

The numpy step of :class:`swarm_env.agents.transporter.PairTransporter` is some two
hundred array calls on a dozen robots, several times the simulator's own
step (``make bench`` prints the saving). Every rule of the state machine reads only the robot's own
memory, observation and inbox, so the step is a loop over robots, rule by
rule in the numpy order.

Where ``swarm_env.compiled.LIBM_MATH`` says numpy's ``arctan2``, ``cos``
and ``sin`` round as the C library's, which numba calls, :func:`act` runs
the whole step as one kernel. Elsewhere (numpy's ``arctan2`` uses SIMD
code on AVX-512 machines that rounds differently) those stay in numpy, and
the step runs as four kernels, split where the next rule needs an angle or
its cosine, after ``swarm_env.agents.perception.Glimpse`` has read the observation
(with its own small kernel for the camera blob's angle and width):

1. :func:`decide`: camera tracking, wandering, finding, partnering and the
   pair's bookkeeping (``_update_target`` to ``_pairs``); it leaves each
   robot's goal point and the vectors whose angles the next kernel needs;
2. :func:`turn_lines`: the push line's turn (``_slots``) and the heading
   error towards the container;
3. :func:`place`: slots, lags and the approach command; for robots taking a
   slot, the waypoint of ``circle_to``;
4. :func:`finish`: the slot-taking, pushing and backing-off commands, the
   readiness and the payload.

Each kernel repeats its numpy reference operation for operation, in the
same order, so IEEE rounding gives the same bits (tests/test_tasks.py
checks the whole controller step by step).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from swarm_env.agents import messages
from swarm_env.agents import transporter_rules as rules
from swarm_env.agents.messages import (
    IN_DETOUR,
    IN_KIND,
    IN_LAG,
    IN_LANE,
    IN_PEER,
    IN_READY,
    IN_SEEN,
    IN_TX,
    IN_TY,
    IN_X,
    IN_Y,
)
from swarm_env.agents.perception import (
    FACING_TOLERANCE,
    TURN_GAIN,
    Glimpse,
    angles_into,
    blob_at,
    clip_one,
    glimpse,
    heading_error_into,
    wheels_into,
    wrap_one,
)
from swarm_env.radio import GPS, HOPS, IR, ORIGIN
from swarm_env.robot.epuck import IR_FRONT, IR_TOUCH

_GPS_X, _GPS_Y = GPS.start, GPS.start + 1
_OWN_FRONT = tuple(int(j) for j in IR_FRONT)
_IR_FRONT = tuple(IR.start + j for j in _OWN_FRONT)
"""The front IR sensors, in an observation's IR block and in a packet's content."""
_NO_ORIGIN = np.iinfo(np.int64).max
_SAME_OBJECT_SQUARED = rules.SAME_OBJECT * rules.SAME_OBJECT


@numba.njit(inline="always")
def _enter(i: int, to: int, state: np.ndarray, clock: np.ndarray, ready: np.ndarray) -> None:
    """``PairTransporter._enter`` for robot ``i``."""
    state[i] = to
    clock[i] = 0.0
    ready[i] = False


@numba.njit(inline="always")
def _phase_towards(tx: float, ty: float, goals: np.ndarray) -> int:
    """``PairTransporter._phase_towards`` of one broadcast goal point."""
    to_loading = np.hypot(tx - goals[rules.TO_LOADING, 0], ty - goals[rules.TO_LOADING, 1])
    to_collection = np.hypot(tx - goals[rules.TO_COLLECTION, 0], ty - goals[rules.TO_COLLECTION, 1])
    return rules.TO_COLLECTION if to_collection < to_loading else rules.TO_LOADING


@numba.njit(inline="always")
def _next_lane(lane: float) -> float:
    """``swarm_env.agents.transporter._next_lane`` of one lane."""
    current = 0
    for j in range(1, len(rules.LANES)):
        if abs(rules.LANES[j] - lane) < abs(rules.LANES[current] - lane):
            current = j
    return rules.LANES[(current + 1) % len(rules.LANES)]


@numba.njit(inline="always")
def _near(content: np.ndarray, i: int, k: int, x: float, y: float) -> bool:
    """Whether packet ``k`` of robot ``i`` is about an object within ``rules.SAME_OBJECT`` of (x, y)
    (``messages.Heard.near``)."""
    dx = content[i, k, IN_X] - x
    dy = content[i, k, IN_Y] - y
    return dx * dx + dy * dy <= _SAME_OBJECT_SQUARED


@numba.njit(cache=True)
def decide(
    g: tuple[np.ndarray, ...],
    mail: tuple[np.ndarray, np.ndarray, np.ndarray],
    memory: tuple[np.ndarray, ...],
    geometry: tuple[np.ndarray | float, ...],
    time: float,
    dt: float,
    peer_slot: np.ndarray,
    peer_heard: np.ndarray,
    goal: np.ndarray,
    towards: np.ndarray,
    aim: np.ndarray,
) -> int:
    """``act`` from its start to ``_pairs``, for every robot; returns the help requests answered through a
    relay. ``g``, ``memory`` and ``geometry`` hold the fields of ``Glimpse``, ``rules.PairMemory`` and
    ``rules.PairGeometry`` in order, and ``mail`` is ``messages.mail``'s (plain tuples, which numba takes
    faster than named ones).

    The camera's blob is placed as ``Senses.blob_position`` places it, from the sine of half its width and
    the cosine and sine of its bearing (``swarm_env.agents.perception.glance``). Fills ``peer_slot`` and ``peer_heard``
    (``Heard.latest_from`` of the peer the step began with), the goal point ``goal`` (N, 2), ``towards`` =
    goal - target and ``aim`` = target - GPS.
    """
    ir, gps, camera, _, sin_half_width, cos_angle, sin_angle = g
    valid, header, content = mail
    (
        state, clock, unseen, peer_silent, target, last_gps, sees, pair_blind, pair_unseen, phase, peer, side,
        ready, lag, lane, best_distance, stalled, avoid, avoid_until, detour, detour_until, line_offset, _,
    ) = memory  # fmt: skip
    goals, collection, loading_radius, collection_radius, object_radius, reach, _, _ = geometry
    n, capacity = valid.shape
    relayed = 0
    for i in range(n):
        blob_seen, seen_x, seen_y = blob_at(i, camera, gps, sin_half_width, cos_angle, sin_angle, object_radius)
        clock[i] += dt
        unseen[i] = 0.0 if blob_seen else unseen[i] + dt
        near_target = blob_seen and np.hypot(seen_x - target[i, 0], seen_y - target[i, 1]) < rules.SAME_OBJECT
        slot = 0
        heard = False
        if peer[i] >= 0:
            for k in range(capacity):
                if valid[i, k] and header[i, k, ORIGIN] == peer[i]:
                    slot = k
                    heard = True
                    break
        peer_slot[i] = slot
        peer_heard[i] = heard
        peer_silent[i] = 0.0 if heard else peer_silent[i] + dt
        front = False
        for j in _OWN_FRONT:
            front |= ir[i, j] > IR_TOUCH
        peer_front = False
        if heard:
            for j in _IR_FRONT:
                peer_front |= content[i, slot, j] > IR_TOUCH
        touching = front or peer_front

        # _update_target
        if state[i] == rules.PUSH and not near_target and front:
            target[i, 0] += gps[i, 0] - last_gps[i, 0]
            target[i, 1] += gps[i, 1] - last_gps[i, 1]
        last_gps[i, 0] = gps[i, 0]
        last_gps[i, 1] = gps[i, 1]
        tracking = rules.SIGHTING[state[i]] and near_target
        if tracking:
            target[i, 0] = seen_x
            target[i, 1] = seen_y
        peer_sees = heard and content[i, slot, IN_SEEN] > 0.5
        if rules.PARTNERED[state[i]] and peer_sees:
            if tracking:
                target[i, 0] = 0.5 * (target[i, 0] + content[i, slot, IN_X])
                target[i, 1] = 0.5 * (target[i, 1] + content[i, slot, IN_Y])
            else:
                target[i, 0] = content[i, slot, IN_X]
                target[i, 1] = content[i, slot, IN_Y]
        sees[i] = tracking
        not_pushing = state[i] != rules.PUSH
        pair_blind[i] = 0.0 if near_target or touching or peer_sees or not_pushing else pair_blind[i] + dt
        pair_unseen[i] = 0.0 if near_target or peer_sees or not_pushing else pair_unseen[i] + dt

        # _wanderers
        if state[i] == rules.WANDER:
            choice = -1
            for k in range(capacity):
                if valid[i, k] and content[i, k, IN_KIND] == messages.HELP and content[i, k, IN_PEER] < 0:
                    avoided = np.hypot(content[i, k, IN_X] - avoid[i, 0], content[i, k, IN_Y] - avoid[i, 1])
                    if not (avoided < rules.SAME_OBJECT and time < avoid_until[i]):
                        choice = k
                        break
            if choice >= 0:
                if header[i, choice, HOPS] != 0:
                    relayed += 1
                peer[i] = header[i, choice, ORIGIN]
                peer_silent[i] = 0.0
                target[i, 0] = content[i, choice, IN_X]
                target[i, 1] = content[i, choice, IN_Y]
                lane[i] = content[i, choice, IN_LANE]
                phase[i] = _phase_towards(content[i, choice, IN_TX], content[i, choice, IN_TY], goals)
                side[i] = 1.0
                _enter(i, rules.JOIN, state, clock, ready)
        claimed = False
        for k in range(capacity):
            kind = content[i, k, IN_KIND]
            if valid[i, k] and (kind == messages.HELP or kind == messages.PARTNER):
                claimed |= _near(content, i, k, seen_x, seen_y)
        from_collection = np.hypot(seen_x - collection[0], seen_y - collection[1])
        collected = from_collection < collection_radius
        near_collection = from_collection < collection_radius + rules.LEFT_NEAR_COLLECTION
        loaded = (
            np.hypot(seen_x - goals[rules.TO_LOADING, 0], seen_y - goals[rules.TO_LOADING, 1])
            < loading_radius - rules.ARRIVE_DEPTH
        )
        avoided_blob = (
            np.hypot(seen_x - avoid[i, 0], seen_y - avoid[i, 1]) < rules.SAME_OBJECT and time < avoid_until[i]
        )
        if state[i] == rules.WANDER and blob_seen and not claimed and not collected and not avoided_blob:
            target[i, 0] = seen_x
            target[i, 1] = seen_y
            phase[i] = rules.TO_COLLECTION if near_collection or loaded else rules.TO_LOADING
            lane[i] = rules.LANES[i % len(rules.LANES)]
            side[i] = -1.0
            peer[i] = -1
            _enter(i, rules.APPROACH, state, clock, ready)

        # _finders
        if rules.FINDING[state[i]]:
            rival = False
            for k in range(capacity):
                if valid[i, k] and content[i, k, IN_KIND] == messages.HELP and header[i, k, ORIGIN] < i:
                    rival |= _near(content, i, k, target[i, 0], target[i, 1])
            if rival:
                peer[i] = -1
                _enter(i, rules.WANDER, state, clock, ready)
            if unseen[i] > rules.LOST_AFTER and state[i] != rules.WAIT:
                peer[i] = -1
                _enter(i, rules.WANDER, state, clock, ready)
        close = np.hypot(target[i, 0] - gps[i, 0], target[i, 1] - gps[i, 1]) < reach + 0.08
        if state[i] == rules.APPROACH and close:
            _enter(i, rules.ALIGN, state, clock, ready)
        if (
            (state[i] == rules.ALIGN and clock[i] > rules.ALIGN_TIMEOUT)
            or (state[i] == rules.APPROACH and clock[i] > rules.APPROACH_TIMEOUT)
            or (state[i] == rules.WAIT and peer[i] < 0 and clock[i] > rules.WAIT_TIMEOUT)
        ):
            avoid[i, 0] = target[i, 0]
            avoid[i, 1] = target[i, 1]
            avoid_until[i] = time + rules.AVOID_FOR
            peer[i] = -1
            _enter(i, rules.WANDER, state, clock, ready)
        if state[i] == rules.WAIT and peer[i] < 0:
            lowest = _NO_ORIGIN
            for k in range(capacity):
                if valid[i, k] and content[i, k, IN_KIND] == messages.PARTNER and content[i, k, IN_PEER] == i:
                    lowest = min(lowest, header[i, k, ORIGIN])
            if lowest != _NO_ORIGIN:
                peer[i] = lowest
                peer_silent[i] = 0.0

        # _partners
        if state[i] == rules.JOIN:
            finder_says = content[i, slot, IN_PEER]
            taken = heard and finder_says >= 0 and finder_says != i
            rival = False
            for k in range(capacity):
                rival |= (
                    valid[i, k]
                    and content[i, k, IN_KIND] == messages.PARTNER
                    and content[i, k, IN_PEER] == peer[i]
                    and header[i, k, ORIGIN] < i
                )
            if taken or rival or peer_silent[i] > rules.PEER_SILENT or clock[i] > rules.JOIN_TIMEOUT:
                avoid[i, 0] = target[i, 0]
                avoid[i, 1] = target[i, 1]
                avoid_until[i] = time + rules.AVOID_FOR
                peer[i] = -1
                _enter(i, rules.WANDER, state, clock, ready)

        # _pairs
        if rules.PAIRING[state[i]] and peer[i] >= 0 and peer_silent[i] > rules.PEER_SILENT:
            peer[i] = -1
            _enter(i, rules.WANDER, state, clock, ready)
        if rules.PAIRING[state[i]] and peer[i] >= 0 and heard:
            says = content[i, slot, IN_PEER]
            if side[i] < 0:
                names_me = content[i, slot, IN_KIND] == messages.PARTNER and says == i
            else:
                names_me = content[i, slot, IN_KIND] == messages.HELP and (says == i or says < 0)
            if not names_me:
                peer[i] = -1
                if state[i] != rules.WAIT:
                    _enter(i, rules.WANDER, state, clock, ready)
        peer_ready = heard and content[i, slot, IN_READY] > 0.5
        if rules.STARTING[state[i]] and peer[i] >= 0 and ready[i] and peer_ready:
            _enter(i, rules.PUSH, state, clock, ready)
        if state[i] == rules.PUSH and (pair_blind[i] > rules.PUSH_BLIND or pair_unseen[i] > rules.CARRY_UNSEEN):
            peer[i] = -1
            _enter(i, rules.WANDER, state, clock, ready)
        if state[i] == rules.PUSH:
            peer_lag = content[i, slot, IN_LAG] if heard else 0.0
            if max(lag[i], peer_lag) > rules.LAG_REGROUP:
                _enter(i, rules.REGROUP, state, clock, ready)
        carrying = rules.CARRYING[state[i]]
        partnered = rules.PARTNERED[state[i]]
        follows = partnered and side[i] > 0 and heard and content[i, slot, IN_KIND] == messages.HELP
        if follows:
            if content[i, slot, IN_LANE] != lane[i]:
                lane[i] = content[i, slot, IN_LANE]
                best_distance[i] = np.inf
                stalled[i] = 0.0
            phase[i] = _phase_towards(content[i, slot, IN_TX], content[i, slot, IN_TY], goals)
        to_loading = np.hypot(
            target[i, 0] - (goals[rules.TO_LOADING, 0] + lane[i]), target[i, 1] - goals[rules.TO_LOADING, 1]
        )
        to_collection = np.hypot(
            target[i, 0] - (goals[rules.TO_COLLECTION, 0] + lane[i]),
            target[i, 1] - (goals[rules.TO_COLLECTION, 1] + rules.FAR_SIDE),
        )
        to_goal = to_collection if phase[i] == rules.TO_COLLECTION else to_loading
        if to_goal < best_distance[i] - rules.STALL_PROGRESS or time < detour_until[i] or not carrying:
            best_distance[i] = to_goal
            stalled[i] = 0.0
        else:
            stalled[i] = stalled[i] + dt
        blocked_inside = to_collection < collection_radius - rules.INSIDE_DEPTH and stalled[i] > rules.STALL_TIME
        delivered = (
            carrying
            and phase[i] == rules.TO_COLLECTION
            and (to_collection < rules.COLLECTED_WITHIN or blocked_inside)
        )
        from_loading = np.hypot(target[i, 0] - goals[rules.TO_LOADING, 0], target[i, 1] - goals[rules.TO_LOADING, 1])
        if carrying and phase[i] == rules.TO_LOADING and from_loading < loading_radius - rules.ARRIVE_DEPTH:
            phase[i] = rules.TO_COLLECTION
        if carrying and side[i] < 0 and not delivered and stalled[i] > rules.REROUTE_AFTER:
            if phase[i] == rules.TO_LOADING and from_loading > loading_radius + rules.DETOUR_CLEARANCE:
                detour[i] = -detour[i]
                detour_until[i] = time + rules.DETOUR_TIME
                stalled[i] = 0.0
            else:
                lane[i] = _next_lane(lane[i])
                best_distance[i] = np.inf
                stalled[i] = 0.0
        if carrying and side[i] < 0:
            line_offset[i] = detour[i] if time < detour_until[i] else 0.0
        elif not (partnered and side[i] > 0):
            line_offset[i] = 0.0
        if follows:
            line_offset[i] = content[i, slot, IN_DETOUR]
        if delivered:
            avoid[i, 0] = target[i, 0]
            avoid[i, 1] = target[i, 1]
            avoid_until[i] = time + rules.AVOID_FOR
            peer[i] = -1
            _enter(i, rules.BACK_OFF, state, clock, ready)
        if state[i] == rules.BACK_OFF and clock[i] > rules.BACK_OFF_TIME:
            _enter(i, rules.WANDER, state, clock, ready)
        if state[i] == rules.REGROUP and clock[i] > rules.REGROUP_TIMEOUT:
            peer[i] = -1
            _enter(i, rules.WANDER, state, clock, ready)

        # the goal point of _slots, and the vectors whose angles turn_lines needs
        goal[i, 0] = goals[phase[i], 0] + lane[i]
        goal[i, 1] = goals[phase[i], 1] + rules.FAR_SIDE if phase[i] == rules.TO_COLLECTION else goals[phase[i], 1]
        towards[i, 0] = goal[i, 0] - target[i, 0]
        towards[i, 1] = goal[i, 1] - target[i, 1]
        aim[i, 0] = target[i, 0] - gps[i, 0]
        aim[i, 1] = target[i, 1] - gps[i, 1]
    return relayed


@numba.njit(cache=True)
def turn_lines(
    wanted: np.ndarray,
    aim_angle: np.ndarray,
    heading: np.ndarray,
    state: np.ndarray,
    line_offset: np.ndarray,
    line_angle: np.ndarray,
    dt: float,
    aim_error: np.ndarray,
) -> None:
    """The push line's turn of ``_slots`` (in place in ``line_angle``), and each robot's heading error
    towards its container (``steer_to``'s, in ``aim_error``)."""
    limit = rules.LINE_TURN_RATE * dt
    for i in range(len(state)):
        turned = wanted[i] + line_offset[i]
        step = clip_one(wrap_one(turned - line_angle[i]), -limit, limit)
        if state[i] == rules.PUSH:
            line_angle[i] = line_angle[i] + step
        elif state[i] != rules.REGROUP or line_offset[i] != 0.0:
            line_angle[i] = turned
        aim_error[i] = wrap_one(aim_angle[i] - heading[i])


@numba.njit(cache=True)
def place(
    gps: np.ndarray,
    state: np.ndarray,
    target: np.ndarray,
    side: np.ndarray,
    lag: np.ndarray,
    cos_line: np.ndarray,
    sin_line: np.ndarray,
    aim_error: np.ndarray,
    cos_aim_error: np.ndarray,
    peer_slot: np.ndarray,
    peer_heard: np.ndarray,
    content: np.ndarray,
    behind: float,
    side_offset: float,
    reach: float,
    command: np.ndarray,
    lateral: np.ndarray,
    to_waypoint: np.ndarray,
    at_point: np.ndarray,
) -> None:
    """``_command`` up to ``circle_to``'s turn: each robot's slot, lateral offset and lag, the approach
    command, and for robots taking a slot the vector to their waypoint and whether they are at the slot."""
    for i in range(len(state)):
        cl, sl = cos_line[i], sin_line[i]
        shift = side[i] * side_offset
        slot_x = (target[i, 0] - cl * behind) + sl * shift
        slot_y = (target[i, 1] - sl * behind) + -cl * shift
        offset_x = gps[i, 0] - slot_x
        offset_y = gps[i, 1] - slot_y
        across = offset_x * sl + offset_y * -cl
        if peer_heard[i]:
            k = peer_slot[i]
            spread = (
                (gps[i, 0] - content[i, k, _GPS_X]) * sl + (gps[i, 1] - content[i, k, _GPS_Y]) * -cl
            ) - 2.0 * side[i] * side_offset
            across = 0.5 * (across + spread)
        lateral[i] = across
        along = offset_x * cl + offset_y * sl
        off_slot = max(-along, 0.0) + max(along - rules.CONTACT_SLACK, 0.0)
        lag[i] = np.hypot(off_slot, across)
        if state[i] == rules.APPROACH:
            forward = clip_one(cos_aim_error[i], 0.0, 1.0)
            wheels_into(1.0 * (forward * forward), TURN_GAIN * aim_error[i], command, i)
        at_point[i] = False
        to_waypoint[i, 0] = 0.0
        to_waypoint[i, 1] = 0.0
        if rules.PLACING[state[i]]:
            rel_x = gps[i, 0] - target[i, 0]
            rel_y = gps[i, 1] - target[i, 1]
            if rel_x * cl + rel_y * sl > -0.5 * reach:
                back = 0.5 * reach + 0.03
                to_waypoint[i, 0] = ((target[i, 0] + sl * side[i] * (reach + 0.05)) - cl * back) - gps[i, 0]
                to_waypoint[i, 1] = ((target[i, 1] + -cl * side[i] * (reach + 0.05)) - sl * back) - gps[i, 1]
            else:
                to_waypoint[i, 0] = slot_x - gps[i, 0]
                to_waypoint[i, 1] = slot_y - gps[i, 1]
                at_point[i] = np.hypot(offset_x, offset_y) < 0.02


@numba.njit(cache=True)
def finish(
    heading: np.ndarray,
    state: np.ndarray,
    clock: np.ndarray,
    ready: np.ndarray,
    lag: np.ndarray,
    lateral: np.ndarray,
    facing: np.ndarray,
    waypoint_error: np.ndarray,
    cos_waypoint_error: np.ndarray,
    at_point: np.ndarray,
    peer_slot: np.ndarray,
    peer_heard: np.ndarray,
    content: np.ndarray,
    target: np.ndarray,
    goal: np.ndarray,
    peer: np.ndarray,
    side: np.ndarray,
    sees: np.ndarray,
    lane: np.ndarray,
    line_offset: np.ndarray,
    command: np.ndarray,
    payload: np.ndarray,
) -> None:
    """The rest of ``_command``: taking the slot (``circle_to``), readiness, pushing, backing off, and the
    payload each finder or partner broadcasts."""
    for i in range(len(state)):
        if rules.PLACING[state[i]]:
            facing_error = wrap_one(facing[i] - heading[i])
            if at_point[i]:
                wheels_into(0.0, clip_one(TURN_GAIN * facing_error, -0.6, 0.6), command, i)
            else:
                forward = clip_one(cos_waypoint_error[i], 0.0, 1.0)
                wheels_into(0.7 * (forward * forward), TURN_GAIN * waypoint_error[i], command, i)
            in_place = at_point[i] and abs(facing_error) < FACING_TOLERANCE
            ready[i] = in_place
            if in_place:
                command[i, 0] = 0.0
                command[i, 1] = 0.0
        if state[i] == rules.ALIGN and ready[i]:
            _enter(i, rules.WAIT, state, clock, ready)
        if state[i] == rules.WAIT:
            ready[i] = lag[i] < 0.03
        pushing = state[i] == rules.PUSH
        if pushing:
            peer_lag = content[i, peer_slot[i], IN_LAG] if peer_heard[i] else 0.0
            worst = lag[i] if lag[i] >= peer_lag else peer_lag
            speed = rules.PUSH_SPEED * clip_one(
                1.0 - (worst - rules.LAG_SLOW) / (rules.LAG_REGROUP - rules.LAG_SLOW), 0.0, 1.0
            )
            desired = facing[i] + clip_one(rules.LATERAL_GAIN * lateral[i], -0.4, 0.4)
            wheels_into(speed, 0.8 * wrap_one(desired - heading[i]), command, i)
        if state[i] == rules.BACK_OFF:
            wheels_into(-0.5, 0.4, command, i)
        carrying = rules.CARRYING[state[i]]
        finder = rules.FINDING[state[i]] or (carrying and side[i] < 0)
        partner = state[i] == rules.JOIN or (carrying and side[i] > 0)
        if finder or partner:
            payload[i, messages.KIND] = messages.HELP if finder else messages.PARTNER
            payload[i, messages.X] = target[i, 0]
            payload[i, messages.Y] = target[i, 1]
            payload[i, messages.TX] = goal[i, 0]
            payload[i, messages.TY] = goal[i, 1]
            payload[i, messages.PEER] = peer[i]
            payload[i, messages.READY] = 1.0 if ready[i] or pushing else 0.0
            payload[i, messages.LAG] = lag[i] if pushing else 0.0
            payload[i, messages.SEEN] = 1.0 if sees[i] else 0.0
            payload[i, messages.LANE] = lane[i]
            payload[i, messages.DETOUR] = line_offset[i]


@numba.njit(cache=True)
def act(
    reading: tuple[np.ndarray, tuple[int, int, int, int, int], float],
    mail: tuple[np.ndarray, np.ndarray, np.ndarray],
    memory: tuple[np.ndarray, ...],
    geometry: tuple[np.ndarray | float, ...],
    time: float,
    dt: float,
    out: tuple[np.ndarray, np.ndarray],
) -> int:
    """Returns the help requests answered through a relay, having run ``PairTransporter._act_split``'s four kernels
    as one, with the angles, their cosines and their sines taken between them: the one-kernel step of
    ``forager_kernels.act``, whose ``reading`` and ``out`` these are too."""
    obs, columns, half_fov = reading
    command, payload = out
    n = obs.shape[0]
    g = Glimpse(*glimpse(obs, columns, half_fov))
    peer_slot, peer_heard = np.empty(n, dtype=np.intp), np.empty(n, dtype=np.bool_)
    at_point = np.empty(n, dtype=np.bool_)
    goal, towards, aim, to_waypoint = np.empty((n, 2)), np.empty((n, 2)), np.empty((n, 2)), np.empty((n, 2))
    relayed = decide(g, mail, memory, geometry, time, dt, peer_slot, peer_heard, goal, towards, aim)
    (
        state, clock, _, _, target, _, sees, _, _, _, peer, side, ready, lag, lane, _, _, _, _, _, _, line_offset,
        line_angle,
    ) = memory  # fmt: skip
    _, _, content = mail
    _, _, _, _, _, reach, behind, side_offset = geometry
    wanted, aim_angle, aim_error = np.empty(n), np.empty(n), np.empty(n)
    angles_into(towards, wanted)
    angles_into(aim, aim_angle)
    turn_lines(wanted, aim_angle, g.heading, state, line_offset, line_angle, dt, aim_error)
    cos_line, sin_line, cos_aim_error = np.empty(n), np.empty(n), np.empty(n)
    for i in range(n):
        cos_line[i] = math.cos(line_angle[i])
        sin_line[i] = math.sin(line_angle[i])
        cos_aim_error[i] = math.cos(aim_error[i])
    lateral = np.empty(n)
    place(
        g.gps, state, target, side, lag, cos_line, sin_line, aim_error, cos_aim_error, peer_slot, peer_heard,
        content, behind, side_offset, reach, command, lateral, to_waypoint, at_point,
    )  # fmt: skip
    waypoint_angle, waypoint_error = np.empty(n), np.empty(n)
    angles_into(to_waypoint, waypoint_angle)
    heading_error_into(g.heading, waypoint_angle, waypoint_error)
    facing, cos_waypoint_error = np.empty(n), np.empty(n)
    for i in range(n):
        facing[i] = math.atan2(sin_line[i], cos_line[i])
        cos_waypoint_error[i] = math.cos(waypoint_error[i])
    finish(
        g.heading, state, clock, ready, lag, lateral, facing, waypoint_error, cos_waypoint_error, at_point,
        peer_slot, peer_heard, content, target, goal, peer, side, sees, lane, line_offset, command, payload,
    )  # fmt: skip
    return relayed
