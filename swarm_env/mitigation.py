"""Recovery after a fault is announced: the mitigation slot and the scripted push-aside (thesis 5.4, 7.4).

When the swarm shuts a faulty robot down under ``recovery="push"``, one
healthy robot (the announcer, or else the nearest one that hears the
announcement) becomes its mitigator. The simulator hands the mitigator's
wheels to a :class:`Mitigation` until it says the job is done; then the
task controller gets the robot back.

:class:`PushAside` is the thesis's behaviour. The mitigator estimates where
the faulty robot is from the last packet it had from it: the receiver's
emitter direction (the bearing) and the signal-strength distance. It picks
the arena wall nearest that estimate, drives round to the far side of the
faulty robot, and pushes it at the wall, keeping it centred on its front IR
sensors; then it backs off. A
learned policy can take the slot by implementing :class:`Mitigation`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol

import numpy as np

from swarm_env.robot.navigation import wrap_angle

if TYPE_CHECKING:
    from swarm_env.simulator import Simulator

APPROACH, ALIGN, PUSH, BACK_OFF, DONE = range(5)
BEARING_SIGMA = 0.05
"""Radians: noise on the receiver's emitter direction."""
_TURN_GAIN = 0.8
CENTRING_GAIN = 0.6
"""While pushing, turn towards the side whose front IR sensors (ps0-ps1 right, ps6-ps7 left) see more,
so the faulty robot stays centred ahead although its position was only estimated."""


class Mitigation(Protocol):
    """A recovery behaviour that drives mitigators until their jobs end."""

    def assign(self, sim: Simulator, mitigator: int, faulty: int) -> None:
        """Start a job: ``mitigator`` deals with the shut-down robot ``faulty``."""

    def act(self, sim: Simulator) -> tuple[np.ndarray, np.ndarray]:
        """(robots (M,), wheels (M, 2)) for every mitigator still at work."""

    def busy(self) -> np.ndarray:
        """The robots now at work on a job."""


def _wheels(forward: np.ndarray, turn: np.ndarray) -> np.ndarray:
    return np.column_stack((forward + turn, forward - turn)).clip(-1.0, 1.0)


class PushAside:
    """Push the faulty robot to the nearest wall, one job per mitigator."""

    def __init__(self, arena_size: float, robot_radius: float, timeout: float = 90.0) -> None:
        self.arena_size = arena_size
        self.radius = robot_radius
        self.timeout = timeout
        self.robot = np.zeros(0, dtype=np.intp)
        self.target = np.zeros((0, 2))
        self.normal = np.zeros((0, 2))
        self.phase = np.zeros(0, dtype=np.intp)
        self.since = np.zeros(0)
        self.started = np.zeros(0)
        self.best = np.zeros(0)

    def assign(self, sim: Simulator, mitigator: int, faulty: int) -> None:
        truth = sim.world.robot_pos
        offset = truth[faulty] - truth[mitigator]
        strength_error = np.exp(sim.config.radio.strength_noise * sim.rng.standard_normal() / 2)
        distance = float(np.hypot(*offset) * strength_error)
        bearing = float(np.arctan2(offset[1], offset[0])) + BEARING_SIGMA * float(sim.rng.standard_normal())
        estimate = sim.gps[mitigator] + distance * np.array([np.cos(bearing), np.sin(bearing)])
        size = self.arena_size
        gaps = np.array([estimate[0], size - estimate[0], estimate[1], size - estimate[1]])
        normals = np.array([[-1.0, 0.0], [1.0, 0.0], [0.0, -1.0], [0.0, 1.0]])
        self.robot = np.append(self.robot, mitigator)
        self.target = np.vstack((self.target, estimate))
        self.normal = np.vstack((self.normal, normals[int(np.argmin(gaps))]))
        self.phase = np.append(self.phase, APPROACH)
        self.since = np.append(self.since, sim.time)
        self.started = np.append(self.started, sim.time)
        self.best = np.append(self.best, np.inf)

    def busy(self) -> np.ndarray:
        return self.robot[self.phase != DONE]

    def act(self, sim: Simulator) -> tuple[np.ndarray, np.ndarray]:
        keep = (self.phase != DONE) & sim.powered[self.robot] & ~sim.halted[self.robot]
        for name in ("robot", "target", "normal", "phase", "since", "started", "best"):
            setattr(self, name, getattr(self, name)[keep])
        if not len(self.robot):
            return self.robot, np.zeros((0, 2))
        r = self.radius
        gps, heading = sim.gps[self.robot], sim.compass[self.robot]
        behind = self.target - self.normal * (2 * r + 0.04)
        to_behind = behind - gps
        # Go round the faulty robot when it lies between the mitigator and the point behind it.
        side = np.column_stack((-self.normal[:, 1], self.normal[:, 0]))
        side *= np.sign(np.sum((gps - self.target) * side, axis=1) + 1e-9)[:, None]
        ahead = np.sum((self.target - gps) * self.normal, axis=1) < 0
        waypoint = np.where(ahead[:, None], self.target + side * (3 * r) - self.normal * r, behind)
        wall_gap = self._wall_gap(gps)
        arrived = np.hypot(to_behind[:, 0], to_behind[:, 1]) < 0.03
        facing = np.abs(wrap_angle(np.arctan2(self.normal[:, 1], self.normal[:, 0]) - heading)) < 0.15
        now = sim.time
        self._advance(APPROACH, ALIGN, arrived, now)
        self._advance(ALIGN, PUSH, facing & (self.phase == ALIGN), now)
        pushed = wall_gap <= 3 * r + 0.015
        improved = wall_gap < self.best - 0.005
        self.best = np.where((self.phase == PUSH) & improved, wall_gap, self.best)
        self.since = np.where((self.phase == PUSH) & improved, now, self.since)
        stalled = (self.phase == PUSH) & (now - self.since > 4.0)
        self._advance(PUSH, BACK_OFF, pushed | stalled, now)
        self._advance(BACK_OFF, DONE, (now - self.since) > 1.5, now)
        late = (now - self.started > self.timeout) & (self.phase < BACK_OFF)
        self.phase[late], self.since[late] = BACK_OFF, now
        commands = np.zeros((len(self.robot), 2))
        goal = np.where((self.phase == APPROACH)[:, None], waypoint, behind)
        offset = goal - gps
        error = wrap_angle(np.arctan2(offset[:, 1], offset[:, 0]) - heading)
        approach = _wheels(0.8 * np.cos(error).clip(0.0, 1.0) ** 2, _TURN_GAIN * error)
        wall_error = wrap_angle(np.arctan2(self.normal[:, 1], self.normal[:, 0]) - heading)
        align = _wheels(np.zeros(len(self.robot)), _TURN_GAIN * wall_error)
        ir = sim.ir[self.robot]
        centring = CENTRING_GAIN * (ir[:, 0] + ir[:, 1] - ir[:, 6] - ir[:, 7])
        push = _wheels(np.full(len(self.robot), 0.7), _TURN_GAIN * wall_error + centring)
        back = np.full((len(self.robot), 2), -0.5)
        for phase, wheels in ((APPROACH, approach), (ALIGN, align), (PUSH, push), (BACK_OFF, back)):
            commands[self.phase == phase] = wheels[self.phase == phase]
        return self.robot.copy(), commands

    def _advance(self, phase: int, to: int, condition: np.ndarray, now: float) -> None:
        moving = (self.phase == phase) & condition
        self.phase[moving] = to
        self.since[moving] = now

    def _wall_gap(self, gps: np.ndarray) -> np.ndarray:
        """Each mitigator's distance to the wall it pushes towards, along the wall's normal."""
        along = np.sum(gps * self.normal, axis=1)
        return np.where(self.normal.sum(axis=1) > 0, self.arena_size - along, -along)
