"""The thesis's scripted push-aside, the built-in mitigation (thesis 5.4, 7.4).

:class:`PushAside` fills the mitigation slot (:class:`~swarm_env.recovery.base.Mitigation`).
The mitigator estimates where the faulty robot is from the last packet it had from it: the receiver's
emitter direction (the bearing) and the signal-strength distance. It picks
the nearest spot on the arena's walls that lies ``clearance`` metres clear of
every task zone, drives round to the far side of the faulty robot, and pushes
it at that spot, keeping it centred on its front IR sensors; then it backs
off. While pushing it notes where its front IR sensors last felt the faulty
robot; with ``retries`` left, a push that loses the robot for
``LOST_AFTER`` seconds, or reaches the wall without it, starts again from
that spot instead of ending (a push that slides off the robot and drives
on to the wall alone would otherwise count as done).

Under ``recovery="tandem"`` (not in the thesis) a second healthy robot
helps each push: it lines up behind the mitigator on the same push line,
waits until the mitigator pushes, and pushes the mitigator from behind
until that push ends (:meth:`PushAside.assist`). One e-puck pushing a
robot that brakes with the same motor force (``robot.unpowered_hold =
1.0``) barely moves it, a few centimetres a second; two in a row move it
at their own pace, since their forces add through the contact between
them.

The thesis pushes to "the nearest side of the arena" (5.4), so that the
faulty robot no longer blocks the others: a clearance of 0, the default. In
the 5 m arena the nearest side of a robot at the loading or collection
circle is the strip of wall beside the circle, where pushed robots pinned a
swept container against the wall (chapter 7, 6 faults, seed 5); a clearance
keeps them out of it (the ``*_zone_clear`` presets). A learned
policy can take the slot (:mod:`swarm_env.recovery.learned`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from swarm_env.config import ScenarioConfig
from swarm_env.errors import ConfigError
from swarm_env.physics.zones import ZoneMap
from swarm_env.radio import GPS
from swarm_env.robot.epuck import FLOOR_REFLECTANCE, IR_BEARING, IR_FRONT, IR_TOUCH
from swarm_env.robot.navigation import wrap_angle

if TYPE_CHECKING:
    from swarm_env.views import SwarmView

APPROACH, ALIGN, PUSH, BACK_OFF, DONE = range(5)
_TURN_GAIN = 0.8
WALL_SPACING = 0.05
"""Metres between the candidate wall spots a mitigator weighs, besides the feet of the perpendiculars."""
MAX_SLANT = 0.5
"""The least cosine between a push and its wall's outward normal: a shallower push slides along the wall."""
CLOSE_BLOB = 0.5
"""Apparent width (a fraction of the camera's field) above which a red blob is close enough (within about
0.2 m, for the 0.1 m foraging objects) that what the front IR sensors touch is the object, not the robot."""
HEARD_NEAR = 0.05
"""Metres: a touch this close to where a packet heard this step puts its sender is that robot, which is
still broadcasting and so not the shut-down one (GPS noise and the packet's one-step delay stay far below)."""
SPOT_GAP = 0.04
"""Metres between the faulty robot's estimated edge and the mitigator's edge at the spot it pushes from."""
HELPER_GAP = 0.08
"""Metres of margin, beyond a robot's width, between the mitigator's spot and its helper's waiting spot."""
LOST_AFTER = 1.5
"""Seconds a push may go on with no front sensor touching anything before the robot counts as lost (the
mitigator starts about 4 cm behind its estimate, so the first touch comes within about half a second)."""
TIMEOUT = 90.0
"""Seconds after which a push job ends, whatever it has reached."""
CENTRING_GAIN = 1.5
"""While a push touches something, turn towards the side whose front IR sensors (ps0-ps1 right, ps6-ps7
left) see more, and nothing else: a round robot pushed off its centre slides off the pusher, and a push
that keeps it centred reaches a wall whichever way it turns, which is all the thesis asks of it (the
nearest side, 5.4). The push line steers only while nothing is touched."""


def _wheels(forward: np.ndarray, turn: np.ndarray) -> np.ndarray:
    return np.column_stack((forward + turn, forward - turn)).clip(-1.0, 1.0)


class PushAside:
    """Push the faulty robot to the nearest wall spot clear of the task zones, one job per mitigator.

    The scenario's zones and ``DetectorConfig.push_clearance`` say which
    spots are clear; with no zones, or a clearance of 0, every spot is, and
    the push goes straight at the nearest wall. ``DetectorConfig.push_retries``
    is how many times a job may start
    again from where it last felt the robot; with 0 a job ends the first
    time its mitigator stalls or reaches the wall, robot or no robot.
    """

    def __init__(self, config: ScenarioConfig) -> None:
        """Built from the scenario config, as a mitigation of one's own is (``detector.mitigation``)."""
        detector = config.detector
        if detector is None:
            raise ConfigError("detector", None, "a DetectorConfig: push-aside reads its clearance and retries")
        self.arena_size = config.arena_size
        self.radius = config.robot.radius
        self.zones = ZoneMap(config.zones, FLOOR_REFLECTANCE)
        self.clearance = detector.push_clearance
        self.timeout = TIMEOUT
        self.retries = detector.push_retries
        self.robot = np.zeros(0, dtype=np.intp)
        self.target = np.zeros((0, 2))
        self.direction = np.zeros((0, 2))
        """Each job's push direction (a unit vector)."""
        self.wall = np.zeros((0, 2))
        """The outward normal of the wall each job pushes at."""
        self.phase = np.zeros(0, dtype=np.intp)
        self.since = np.zeros(0)
        self.started = np.zeros(0)
        self.best = np.zeros(0)
        self.felt = np.zeros((0, 2))
        """Where each job's front IR sensors last put the faulty robot's centre."""
        self.felt_at = np.zeros(0)
        """When they did (or when the push began, before the first touch)."""
        self.touched = np.zeros(0, dtype=bool)
        """Whether they have touched anything since this attempt began."""
        self.tries = np.zeros(0, dtype=np.intp)
        """Retries each job has left."""
        self.ended_by: dict[int, str] = {}
        """Why each mitigator's last job ended (``END_REASONS``)."""
        self.helper = np.zeros(0, dtype=np.intp)
        """Robots that push a mitigator from behind (:meth:`assist`)."""
        self.helped = np.zeros(0, dtype=np.intp)
        """The mitigator each helper pushes."""
        self.helper_phase = np.zeros(0, dtype=np.intp)
        self.helper_since = np.zeros(0)
        self.helper_started = np.zeros(0)

    def assign(self, view: SwarmView, mitigator: int, faulty: int) -> None:
        estimate = view.locate(mitigator, faulty)
        direction, wall = self.push_towards(estimate)
        self.robot = np.append(self.robot, mitigator)
        self.target = np.vstack((self.target, estimate))
        self.direction = np.vstack((self.direction, direction))
        self.wall = np.vstack((self.wall, wall))
        self.phase = np.append(self.phase, APPROACH)
        self.since = np.append(self.since, view.time)
        self.started = np.append(self.started, view.time)
        self.best = np.append(self.best, np.inf)
        self.felt = np.vstack((self.felt, estimate))
        self.felt_at = np.append(self.felt_at, view.time)
        self.touched = np.append(self.touched, False)
        self.tries = np.append(self.tries, self.retries)

    def assist(self, view: SwarmView, helper: int, mitigator: int) -> None:
        """Start a helper job: ``helper`` pushes ``mitigator`` from behind for as long as its job pushes.

        The helper takes the mitigator's push line each step (so it follows a
        retry too) and waits on that line, a robot's width and ``HELPER_GAP``
        behind the mitigator's spot, until the mitigator pushes. Then it
        drives along the line, centred on what its front IR sensors feel. It
        backs off when the mitigator's job leaves its push, or ends."""
        self.helper = np.append(self.helper, helper)
        self.helped = np.append(self.helped, mitigator)
        self.helper_phase = np.append(self.helper_phase, APPROACH)
        self.helper_since = np.append(self.helper_since, view.time)
        self.helper_started = np.append(self.helper_started, view.time)

    def push_towards(self, estimate: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The push direction and the wall's outward normal for a faulty robot estimated at ``estimate``.

        Candidates are the feet of the perpendiculars from the estimate to
        the four walls (pushed straight at), then spots every
        ``WALL_SPACING`` along each wall that a push reaches within 60
        degrees of the wall's normal (``MAX_SLANT``). The nearest candidate
        clear of the zones wins; if none is clear, the nearest wall.
        """
        size, r = self.arena_size, self.radius
        x, y = estimate
        normals = np.array([[-1.0, 0.0], [1.0, 0.0], [0.0, -1.0], [0.0, 1.0]])
        feet = np.array([[r, y], [size - r, y], [x, r], [x, size - r]])
        gaps = np.array([x, size - x, y, size - y]) - r
        along = np.arange(r, size - r, WALL_SPACING)
        fixed = np.array([r, size - r])
        spots = np.concatenate((
            np.column_stack((np.repeat(fixed, len(along)), np.tile(along, 2))),
            np.column_stack((np.tile(along, 2), np.repeat(fixed, len(along)))),
        ))
        spot_normals = np.repeat(normals, len(along), axis=0)
        offset = spots - estimate
        length = np.hypot(offset[:, 0], offset[:, 1])
        direction = offset / np.maximum(length, 1e-9)[:, None]
        steep = np.sum(direction * spot_normals, axis=1) >= MAX_SLANT
        candidates = np.concatenate((feet, spots[steep]))
        distances = np.concatenate((gaps, length[steep]))
        directions = np.concatenate((normals, direction[steep]))
        walls = np.concatenate((normals, spot_normals[steep]))
        if self.zones.zones and self.clearance > 0.0:
            clear = self.zones.distance(candidates).min(axis=1) >= self.clearance
            if not clear.any():
                clear = np.arange(len(distances)) < len(feet)
            distances = np.where(clear, distances, np.inf)
        best = int(np.argmin(distances))
        return directions[best], walls[best]

    def busy(self) -> np.ndarray:
        return np.concatenate((self.robot[self.phase != DONE], self.helper[self.helper_phase != DONE]))

    def act(self, view: SwarmView) -> tuple[np.ndarray, np.ndarray]:
        robots, commands = self._act_jobs(view)
        if not len(self.helper):
            return robots, commands
        helpers, helping = self._act_helpers(view)
        return np.concatenate((robots, helpers)), np.concatenate((commands, helping))

    def _act_jobs(self, view: SwarmView) -> tuple[np.ndarray, np.ndarray]:
        """The mitigators' commands."""
        keep = (self.phase != DONE) & view.powered[self.robot] & ~view.halted[self.robot]
        self._note_ends((self.phase < BACK_OFF) & ~keep, "stopped")
        for name in ("robot", "target", "direction", "wall", "phase", "since", "started", "best", "felt", "felt_at",
                     "touched", "tries"):
            setattr(self, name, getattr(self, name)[keep])
        if not len(self.robot):
            return self.robot, np.zeros((0, 2))
        r = self.radius
        gps, heading = view.gps[self.robot], view.compass[self.robot]
        ir = view.ir[self.robot]
        now = view.time
        wall_gap = self._wall_gap(gps)
        if self.retries:
            inbox = view.inbox
            heard = np.where(inbox.valid[self.robot, :, None], inbox.content[self.robot][:, :, GPS], np.inf)
            self._feel(gps, heading, ir, view.camera[self.robot], heard, now)
            self._retry(wall_gap, now)
        behind = self.target - self.direction * (2 * r + SPOT_GAP)
        to_behind = behind - gps
        arrived = np.hypot(to_behind[:, 0], to_behind[:, 1]) < 0.03
        facing = np.abs(wrap_angle(np.arctan2(self.direction[:, 1], self.direction[:, 0]) - heading)) < 0.15
        self._advance(APPROACH, ALIGN, arrived, now)
        starting = facing & (self.phase == ALIGN)
        self._advance(ALIGN, PUSH, starting, now)
        self.felt_at[starting] = now
        self.touched[starting] = False
        pushed = self._at_wall(wall_gap)
        improved = wall_gap < self.best - 0.005
        self.best = np.where((self.phase == PUSH) & improved, wall_gap, self.best)
        self.since = np.where((self.phase == PUSH) & improved, now, self.since)
        stalled = (self.phase == PUSH) & (now - self.since > 4.0)
        self._note_ends((self.phase == PUSH) & pushed, "wall")
        self._note_ends(stalled & ~pushed, "stall")
        self._advance(PUSH, BACK_OFF, pushed | stalled, now)
        self._advance(BACK_OFF, DONE, (now - self.since) > 1.5, now)
        late = (now - self.started > self.timeout) & (self.phase < BACK_OFF)
        self._note_ends(late, "timeout")
        self.phase[late], self.since[late] = BACK_OFF, now
        return self.robot.copy(), self._steer(self.phase, gps, heading, ir, self.target, self.direction, behind)

    def _note_ends(self, ending: np.ndarray, reason: str) -> None:
        """Record ``reason`` for the jobs ``ending`` this step (rare: a loop over them is fine)."""
        for robot in self.robot[ending]:
            self.ended_by[int(robot)] = reason

    def _steer(
        self,
        phase: np.ndarray,
        gps: np.ndarray,
        heading: np.ndarray,
        ir: np.ndarray,
        target: np.ndarray,
        direction: np.ndarray,
        behind: np.ndarray,
    ) -> np.ndarray:
        """Wheel commands for each job in its ``phase``: drive to the spot ``behind`` (round the faulty robot,
        estimated at ``target``, when it lies between), turn to the push ``direction``, push along it centred
        on the front IR sensors, or back off; a finished job stands still for its last step."""
        r = self.radius
        # Go round the faulty robot when it lies between the pusher and the point behind it.
        side = np.column_stack((-direction[:, 1], direction[:, 0]))
        side *= np.sign(np.sum((gps - target) * side, axis=1) + 1e-9)[:, None]
        ahead = np.sum((target - gps) * direction, axis=1) < 0
        waypoint = np.where(ahead[:, None], target + side * (3 * r) - direction * r, behind)
        commands = np.zeros((len(phase), 2))
        goal = np.where((phase == APPROACH)[:, None], waypoint, behind)
        offset = goal - gps
        error = wrap_angle(np.arctan2(offset[:, 1], offset[:, 0]) - heading)
        approach = _wheels(0.8 * np.cos(error).clip(0.0, 1.0) ** 2, _TURN_GAIN * error)
        line_error = wrap_angle(np.arctan2(direction[:, 1], direction[:, 0]) - heading)
        align = _wheels(np.zeros(len(phase)), _TURN_GAIN * line_error)
        touching = ir[:, IR_FRONT].max(axis=1) > IR_TOUCH
        centring = CENTRING_GAIN * (ir[:, 0] + ir[:, 1] - ir[:, 6] - ir[:, 7])
        push = _wheels(np.full(len(phase), 0.7), np.where(touching, centring, _TURN_GAIN * line_error))
        back = np.full((len(phase), 2), -0.5)
        for state, wheels in ((APPROACH, approach), (ALIGN, align), (PUSH, push), (BACK_OFF, back)):
            commands[phase == state] = wheels[phase == state]
        return commands

    def _act_helpers(self, view: SwarmView) -> tuple[np.ndarray, np.ndarray]:
        """The helpers' commands (:meth:`assist`), after the mitigators' jobs have moved on this step."""
        keep = (self.helper_phase != DONE) & view.powered[self.helper] & ~view.halted[self.helper]
        self.helper, self.helped = self.helper[keep], self.helped[keep]
        self.helper_phase, self.helper_since = self.helper_phase[keep], self.helper_since[keep]
        self.helper_started = self.helper_started[keep]
        if not len(self.helper):
            return self.helper, np.zeros((0, 2))
        r, now = self.radius, view.time
        job_of = np.full(view.n_robots, -1, dtype=np.intp)
        job_of[self.robot] = np.arange(len(self.robot))
        job = job_of[self.helped]
        lead = np.maximum(job, 0)
        if len(self.robot):
            lead_phase = np.where(job >= 0, self.phase[lead], DONE)
            target, direction = self.target[lead], self.direction[lead]
        else:
            lead_phase = np.full(len(job), DONE)
            target, direction = view.gps[self.helper], np.tile([1.0, 0.0], (len(job), 1))
        gps, heading, ir = view.gps[self.helper], view.compass[self.helper], view.ir[self.helper]
        behind = target - direction * (2 * r + SPOT_GAP + 2 * r + HELPER_GAP)
        to_behind = behind - gps
        arrived = np.hypot(to_behind[:, 0], to_behind[:, 1]) < 0.03
        facing = np.abs(wrap_angle(np.arctan2(direction[:, 1], direction[:, 0]) - heading)) < 0.15
        phase = self.helper_phase
        moving = (phase == APPROACH) & arrived
        phase[moving], self.helper_since[moving] = ALIGN, now
        starting = (phase == ALIGN) & facing & (lead_phase == PUSH)
        phase[starting], self.helper_since[starting] = PUSH, now
        again = (phase == PUSH) & (lead_phase < PUSH)
        phase[again], self.helper_since[again] = APPROACH, now
        over = (phase < BACK_OFF) & ((lead_phase >= BACK_OFF) | (now - self.helper_started > self.timeout))
        phase[over], self.helper_since[over] = BACK_OFF, now
        done = (phase == BACK_OFF) & (now - self.helper_since > 1.5)
        phase[done] = DONE
        return self.helper.copy(), self._steer(phase, gps, heading, ir, target, direction, behind)

    def _advance(self, phase: int, to: int, condition: np.ndarray, now: float) -> None:
        moving = (self.phase == phase) & condition
        self.phase[moving] = to
        self.since[moving] = now

    def _feel(
        self, gps: np.ndarray, heading: np.ndarray, ir: np.ndarray, camera: np.ndarray, heard: np.ndarray, now: float
    ) -> None:
        """Note where pushing mitigators' front IR sensors touch the faulty robot: two radii out along
        the strongest sensor's direction (the rays' own geometry, ``proximity.sensor_rays``). A wall the
        mitigator reached alone reads below ``IR_TOUCH``: its push ends with its centre about 9 cm away.

        What they touch may be something else. A touch while the camera (columns seen, bearing, width)
        shows a close red object is the object's; one within ``HEARD_NEAR`` of a GPS position in the
        mitigator's inbox (``heard``, (M, K, 2), ``inf`` in empty slots) is a robot still broadcasting.
        """
        front = ir[:, IR_FRONT]
        object_ahead = (camera[:, 0] > 0.5) & (camera[:, 2] > CLOSE_BLOB)
        angle = heading + IR_BEARING[IR_FRONT[front.argmax(axis=1)]]
        point = gps + 2 * self.radius * np.column_stack((np.cos(angle), np.sin(angle)))
        offset = heard - point[:, None, :]
        talking = (np.hypot(offset[..., 0], offset[..., 1]) < HEARD_NEAR).any(axis=1)
        feel = (self.phase == PUSH) & (front.max(axis=1) > IR_TOUCH) & ~object_ahead & ~talking
        self.felt[feel] = point[feel]
        self.felt_at[feel] = now
        self.touched[feel] = True

    def _retry(self, wall_gap: np.ndarray, now: float) -> None:
        """Start again, from where it was last felt, each push with retries left that has lost its robot:
        untouched for ``LOST_AFTER`` seconds, or at the wall with nothing touching. A push that never
        touched anything had a wrong estimate to begin with, and carries on as before."""
        untouched = now - self.felt_at
        lost = untouched > LOST_AFTER
        alone = self._at_wall(wall_gap) & (untouched > 0.0)
        again = np.flatnonzero((self.phase == PUSH) & self.touched & (self.tries > 0) & (lost | alone))
        for job in again:
            self.direction[job], self.wall[job] = self.push_towards(self.felt[job])
        self.target[again] = self.felt[again]
        self.phase[again] = APPROACH
        self.since[again] = now
        self.started[again] = now
        self.best[again] = np.inf
        self.touched[again] = False
        self.tries[again] -= 1

    def _at_wall(self, wall_gap: np.ndarray) -> np.ndarray:
        """Whether each mitigator is as close to its wall as it gets with a robot in front of it."""
        slant = np.sum(self.direction * self.wall, axis=1)
        return wall_gap <= (1.0 + 2.0 * slant) * self.radius + 0.015

    def _wall_gap(self, gps: np.ndarray) -> np.ndarray:
        """Each mitigator's distance to the wall it pushes towards, along the wall's normal."""
        along = np.sum(gps * self.wall, axis=1)
        return np.where(self.wall.sum(axis=1) > 0, self.arena_size - along, -along)
