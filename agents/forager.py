"""The thesis's forager (3.2.2, Fig. 3.3-3.4), as a state machine vectorised over robots.

wander -> (camera sees an unclaimed red object) approach -> align -> push
-> (object in the destination) back off -> wander.

* **wander**: the wander slot, Braitenberg (eq. A.1-A.2) unless a learned
  policy fills it.
* **approach**: steer at the blob, broadcasting a claim on it so that others
  leave it; a claim heard from a lower-numbered robot on the same object
  wins, and the loser goes back to wandering.
* **align**: circle round the object to the point behind it on the line to
  the destination, then face along that line.
* **push**: drive into the object, steering to keep it centred in the
  camera; when the object has slipped off the line to the destination
  (after a collision, say), align again.
* **back off**: reverse away from a delivered object, then wander.

The push line is straight down (+y) into the strip, turned towards the
arena's centre just enough to leave room for the robot behind an object
that lies against a wall.
"""

from __future__ import annotations

import numpy as np

from swarm_env import compiled
from swarm_env.agents import forager_kernels as kernels
from swarm_env.agents import messages
from swarm_env.agents.base import Command, KernelStep, Knowledge, Policy, glimpse_columns
from swarm_env.agents.forager_rules import (
    ALIGN,
    ALIGN_TIMEOUT,
    APPROACH,
    BACK_OFF,
    BACK_OFF_TIME,
    CLAIMING,
    CLEARANCE,
    DETOUR,
    LINED_UP,
    LOST_AFTER,
    OFF_LINE,
    PUSH,
    SAME_OBJECT,
    STALL_PROGRESS,
    STALL_TIME,
    TURNS,
    WANDER,
    ForagerGeometry,
    ForagerMemory,
)
from swarm_env.agents.perception import (
    Glimpse,
    circle_to,
    heading_error,
    heading_error_into,
    perceive,
    steer_to,
    wheels,
)
from swarm_env.agents.wander import BraitenbergWander
from swarm_env.radio import Inbox


class Forager(KernelStep):
    """Scripted foragers for the 1.5 m arena; ``wander`` is the replaceable wander slot."""

    def __init__(self, wander: Policy | None = None) -> None:
        self.wander = wander

    def reset(self, knowledge: Knowledge, rng: np.random.Generator) -> None:
        messages.check_payload_size(knowledge.payload_size)
        self.k = knowledge
        n = knowledge.n_robots
        if self.wander is None:
            self.wander = BraitenbergWander.of(knowledge)
        strip = knowledge.zones["destination"]
        self.strip_top = strip.center[1] - strip.size[1] / 2.0
        self.reach = knowledge.object_radius + knowledge.robot_radius
        self.low = knowledge.robot_radius + 0.005
        """The lowest coordinate of a pushing point that leaves the robot room inside the arena (the
        highest is ``arena_size - low``)."""
        self._columns = glimpse_columns(knowledge)
        self._geometry = tuple(ForagerGeometry(
            self.strip_top, knowledge.arena_size, knowledge.object_radius, self.reach, self.low
        ))
        self.state = np.full(n, WANDER)
        self.target = np.zeros((n, 2))
        self.clock = np.zeros(n)
        self.unseen = np.zeros(n)
        self.detour = np.zeros(n)
        self.best_depth = np.zeros(n)
        self.stalled = np.zeros(n)
        self.ids = np.arange(n)
        self._scratch = (
            np.empty((n, len(TURNS))), np.empty((n, 2)), np.empty((n, 2)), np.empty((n, 2)), np.empty(n),
            np.empty((n, 2)), np.empty(n, dtype=bool), np.empty(n),
        )  # fmt: skip
        """What the kernels hand each other within one step (the line angles, the line, behind and
        to-target vectors, the aim error, the waypoint vector, whether at the point, the waypoint error):
        allocated once, since every act overwrites them."""

    def _memory(self) -> tuple[np.ndarray, ...]:
        """The step-to-step arrays as one record, for the kernels (which change them in place); a plain
        tuple, which numba takes faster than a named one."""
        return tuple(ForagerMemory(self.state, self.target, self.clock, self.unseen, self.detour, self.best_depth,
                                   self.stalled))

    def wandering(self) -> np.ndarray:
        """Which robots are in the wander slot (their wheels come from ``wander`` this step), (N,) bool."""
        return self.state == WANDER

    def act(self, obs: np.ndarray, inbox: Inbox) -> Command:
        k = self.k
        if compiled.ENABLED:
            return self._act_compiled(obs, inbox)
        s, heard, seen_at = perceive(obs, inbox, k)
        self.clock += k.dt
        self.unseen = np.where(s.blob_seen, 0.0, self.unseen + k.dt)
        busy = (self.state == APPROACH) | (self.state == ALIGN) | (self.state == PUSH)
        tracking = busy & s.blob_seen & (np.hypot(*(seen_at - self.target).T) < 2 * SAME_OBJECT)
        self.target[tracking] = seen_at[tracking]

        claimed_by_other = heard.near((messages.CLAIM,), seen_at, SAME_OBJECT).any(axis=1)
        fresh = s.blob_seen & ~claimed_by_other & (seen_at[:, 1] < self.strip_top)
        start = fresh & (self.state == WANDER)
        self.target[start] = seen_at[start]
        self._enter(start, APPROACH)

        outranked = (heard.near((messages.CLAIM,), self.target, SAME_OBJECT) & (heard.origin < self.ids[:, None])).any(
            axis=1
        )
        lost = self.unseen > LOST_AFTER
        self._enter(busy & (outranked | lost), WANDER)
        self._enter((self.state == ALIGN) & (self.clock > ALIGN_TIMEOUT), WANDER)
        delivered = (self.state == PUSH) & (self.target[:, 1] > self.strip_top + k.object_radius)
        self._enter(delivered, BACK_OFF)
        self.detour[~LINED_UP[self.state]] = 0.0
        self._watch_for_stalls()
        self._enter((self.state == BACK_OFF) & (self.clock > BACK_OFF_TIME), WANDER)

        line = self._push_line(self.target, self.detour)
        behind = self.target - line * (self.reach + CLEARANCE)
        to_target = self.target - s.gps
        distance = np.hypot(to_target[:, 0], to_target[:, 1])
        self._enter((self.state == APPROACH) & (distance < self.reach + 0.06), ALIGN)
        line_angle = np.arctan2(line[:, 1], line[:, 0])
        push_error = np.abs(heading_error(line_angle, np.arctan2(to_target[:, 1], to_target[:, 0])))
        self._enter((self.state == PUSH) & (push_error > OFF_LINE), ALIGN)

        command = self.wander(obs)
        approach = self.state == APPROACH
        command[approach] = steer_to(s.gps[approach], s.heading[approach], self.target[approach])
        align = self.state == ALIGN
        if np.count_nonzero(align):
            command[align], ready = circle_to(
                s.gps[align], s.heading[align], self.target[align], line[align], behind[align], self.reach
            )
            self._enter(_scatter(align, ready), PUSH)
        push = self.state == PUSH
        if np.count_nonzero(push):
            turn = np.where(s.blob_seen[push], 1.5 * s.blob_bearing[push], 0.0)
            command[push] = wheels(np.full(np.count_nonzero(push), 0.8), turn)
        back = self.state == BACK_OFF
        backing = np.count_nonzero(back)
        command[back] = wheels(np.full(backing, -0.5), np.full(backing, 0.3))

        payload = messages.empty_payload(k.n_robots, k.payload_size)
        claiming = CLAIMING[self.state]
        payload[claiming, messages.KIND] = messages.CLAIM
        payload[claiming, messages.X] = self.target[claiming, 0]
        payload[claiming, messages.Y] = self.target[claiming, 1]
        return Command(wheels=command, payload=payload)

    def _one_kernel(self, reading: tuple, mail: tuple, out: tuple[np.ndarray, np.ndarray]) -> None:
        """:meth:`act` as ``forager_kernels.act``."""
        kernels.act(reading, mail, self._memory(), self._geometry, self.k.dt, out)

    def _act_split(self, obs: np.ndarray, inbox: Inbox) -> Command:
        k = self.k
        n = k.n_robots
        g = Glimpse.read(obs, k)
        angles, line, behind, to_target, aim_error, to_waypoint, at_point, waypoint_error = self._scratch
        kernels.decide(tuple(g), messages.mail(inbox), self._memory(), self._geometry, k.dt, angles)
        kernels.line_up(
            g.gps, self.state, self.clock, self.target, np.cos(angles), np.sin(angles), self.reach, self.low,
            k.arena_size - self.low, line, behind, to_target,
        )  # fmt: skip
        line_angle = np.arctan2(line[:, 1], line[:, 0])
        kernels.steer(
            g.gps, g.heading, self.state, self.clock, self.target, line, behind, line_angle,
            np.arctan2(to_target[:, 1], to_target[:, 0]), self.reach, aim_error, to_waypoint, at_point,
        )  # fmt: skip
        command = self.wander(obs)
        heading_error_into(g.heading, np.arctan2(to_waypoint[:, 1], to_waypoint[:, 0]), waypoint_error)
        payload = messages.empty_payload(n, k.payload_size)
        kernels.finish(
            g.heading, g.camera, k.camera_half_fov, self.state, self.clock, self.target, line_angle, aim_error,
            np.cos(aim_error), waypoint_error, np.cos(waypoint_error), at_point, command, payload,
        )  # fmt: skip
        return Command(wheels=command, payload=payload)

    def _enter(self, mask: np.ndarray, state: int) -> None:
        self.state[mask] = state
        self.clock[mask] = 0.0

    def _watch_for_stalls(self) -> None:
        """A push that has not moved the object ``STALL_PROGRESS`` deeper in ``STALL_TIME`` is blocked
        (by an object already in the strip, say): align again on a line turned by ``DETOUR``, the other
        way each time."""
        pushing = self.state == PUSH
        deeper = self.target[:, 1] > self.best_depth + STALL_PROGRESS
        reset = deeper | ~pushing
        self.best_depth = np.where(reset, self.target[:, 1], self.best_depth)
        self.stalled = np.where(reset, 0.0, self.stalled + self.k.dt)
        blocked = pushing & (self.stalled > STALL_TIME)
        self.detour[blocked] = np.where(self.detour[blocked] > 0, -DETOUR, DETOUR)
        self._enter(blocked, ALIGN)

    def _push_line(self, target: np.ndarray, detour: np.ndarray) -> np.ndarray:
        """The direction to push each object: towards the strip, turned just enough to leave room behind it.

        Straight down (+y), plus any ``detour`` round a blocked spot, is
        best; an object near a wall may leave no room for a robot behind it
        on that line, so the line is turned, by the smallest of ``TURNS``,
        until the pushing point lies inside the arena.
        """
        k = self.k
        low = self.low
        high = k.arena_size - low
        towards_centre = np.where(target[:, 0] < k.arena_size / 2, 1.0, -1.0)
        angles = np.pi / 2 + detour[:, None] - towards_centre[:, None] * TURNS[None, :]
        lines = np.stack((np.cos(angles), np.sin(angles)), axis=-1)
        behind = target[:, None, :] - lines * (self.reach + CLEARANCE)
        fits = np.all((behind >= low) & (behind <= high), axis=-1)
        choice = np.where(fits.any(axis=1), fits.argmax(axis=1), 0)
        return lines[np.arange(len(target)), choice]


def _scatter(mask: np.ndarray, values: np.ndarray) -> np.ndarray:
    """A full-length boolean array holding ``values`` at ``mask`` and False elsewhere."""
    out = np.zeros(len(mask), dtype=bool)
    out[mask] = values
    return out
