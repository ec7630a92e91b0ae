"""The exogenous fault detector: robots diagnose each other over the radio (thesis 5.2, 7.4, 9.2).

The thesis's protocol, made precise (the numbers are :class:`DetectorConfig`):

1. **Distance check.** Every packet a robot receives directly gives two
   distances to its sender: ``d_nav`` from the two GPS positions (eq. 5.1;
   the sender's from the packet, the receiver's its own reading) and
   ``d_signal`` from the received strength (eq. 5.2). They agree when they
   match to the contrast rate (80 %, 5.2) or within ``tolerance`` metres.
   Each robot keeps, per peer, its run of consecutive agreements and
   disagreements and when it last checked; after ``suspicion_streak``
   disagreements in a row it suspects the peer (and, the check being
   symmetric, the peer soon suspects it back). It keeps the suspicion, and
   the evidence, until as many agreements in a row clear it or no
   disagreement has come for ``memory`` seconds.
2. **Confirmation.** A robot A that suspects B asks the robots it hears. A
   third robot C confirms when C suspects B too, and A and C trust each
   other (each one's last ``suspicion_streak`` checks of the other agreed);
   then A is cleared and B is announced faulty.
   If C cannot tell, a fourth robot may (every robot A hears is asked at
   once). The question goes out in A's packet and C's answer returns in
   C's next one, so the exchange costs one step of radio delay: A uses its
   own and C's verdicts as they stood when C sent the packet A just got.
3. **Announcement and shutdown.** The announcement is broadcast to the
   swarm, which from then on ignores the faulty robot's packets. The faulty
   robot shuts down (or, for the relay bridge, stops moving and only
   relays) the first step it hears a healthy robot after the announcement.
4. **Device diagnosis** (9.2), in the thesis's order. Navigation: the
   distance check failed; but a robot whose own checks of its accusers pass
   while theirs of it fail is lying about its position, diagnosed ``radio``
   (a forged broadcast). Compass: the heading of the sender's GPS
   displacement over ``window`` against its broadcast compass; a compass
   that reads exactly the same all window while the robot is told to turn
   is stuck, and one that turns faster than the wheels can turn the robot
   has jumped. Motors: the distance its broadcast wheel commands predict
   against the length of its GPS displacement, and the turn they predict
   against the turn its compass measured, allowing for the turn lost while
   the motors change the robot's spin (at most torque / inertia, designer
   knowledge of the e-puck); blamed only while the compass check passes.
   The compass and motor checks also catch faults the distance check
   cannot see.
5. **Silence.** Two e-pucks part at most twice their top speed, so a robot
   last heard well inside its listener's range (closer than the range less
   what they can part in ``silence`` seconds, with a margin for the
   strength's error) that nobody hears for ``silence`` seconds has not
   driven away: its radio is announced faulty. Only a listener that still
   listens, and whose inbox was not full (it may have dropped the packets),
   can tell.

Every neighbour that hears a sender's packets gets the same broadcast
stream, so the motion checks are computed once per sender over that stream,
and count only while at least ``confirmations + 1`` robots hear it (the
suspicion and its confirmation). ``motion_streak`` seconds of failing
windows, judged every ``MOTION_EVERY`` steps, convict. Per-pair verdicts
are (N, N) arrays updated only where packets arrived, so a step costs
O(packets).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING, Any, NamedTuple, Protocol

import numpy as np

from swarm_env.config import DetectorConfig, RobotConfig
from swarm_env.radio import GPS, HEADING, IR, WHEELS

if TYPE_CHECKING:
    from swarm_env.simulator import Simulator

DIAGNOSES: tuple[str, ...] = ("gps", "compass", "motors", "radio")
"""What the detector can name as the failed device."""
_NEVER = -(2**30)
_MAX_RUN = np.iinfo(np.int16).max
COMPASS_JUMP = 1.5
"""A compass reading that turns this many times faster in one step than the wheels can turn the robot
(both at full speed, opposite ways) has jumped: a compass fault, not a motion."""
MOTION_EVERY = 4
"""The motion checks slide their window every step but judge it every this many steps (windows a step
apart share almost all their data)."""
SIGNAL_MARGIN = 0.1
"""Relative allowance for the error of a signal-strength distance."""


@dataclass(frozen=True)
class Event:
    """One detection event: ``kind`` happened at ``time`` to ``robot``, seen by ``by`` (-1: the swarm)."""

    time: float
    kind: str
    robot: int
    by: int = -1
    device: str = ""

    def row(self) -> dict[str, Any]:
        return asdict(self)


class Packets(NamedTuple):
    """This step's direct packets from robots not announced: receiver, inbox slot, sender, signal distance."""

    rx: np.ndarray
    slot: np.ndarray
    tx: np.ndarray
    d_signal: np.ndarray


class Detector(Protocol):
    """What the simulator needs of a fault detector (replace the exogenous one with any of these)."""

    announced: np.ndarray
    """(N,) bool: robots the swarm knows to be faulty."""
    announcer: np.ndarray
    """(N,) int: who announced each robot (-1: nobody or the swarm)."""

    def reset(self, n_robots: int) -> None:
        """Forget everything for a new episode."""

    def step(self, sim: Simulator, content: np.ndarray) -> list[Event]:
        """Check this step's packets (``content``: what each robot broadcast); return new events."""


class ExogenousDetector:
    """The thesis's detector, vectorised over robots and packets."""

    def __init__(
        self, config: DetectorConfig, dt: float, robot: RobotConfig, radio_range: float
    ) -> None:
        max_speed, axle = robot.max_speed, robot.axle
        self.config = config
        self.axle = axle
        self._angular_acceleration = robot.motor_force * axle / (robot.mass * robot.radius**2)
        self._max_turn = COMPASS_JUMP * 2.0 * max_speed / axle * dt
        self.silence_range = (radio_range - 2.0 * max_speed * config.silence) / (1.0 + SIGNAL_MARGIN)
        self.dt = dt
        self.max_speed = max_speed
        self.memory = max(1, round(config.memory / dt))
        self.window = max(2, round(config.window / dt))
        self.motion_streak = max(1, round(config.motion_streak / (dt * MOTION_EVERY)))
        self.silence = max(1, round(config.silence / dt))

    def reset(self, n_robots: int) -> None:
        n = n_robots
        self.n_robots = n
        self.disagree = np.zeros((n, n), dtype=np.int16)
        self.agree = np.zeros((n, n), dtype=np.int16)
        self.checked = np.full((n, n), _NEVER, dtype=np.int32)
        self.suspects = np.zeros((n, n), dtype=bool)
        self.doubted = np.full((n, n), _NEVER, dtype=np.int32)
        self._disagree_flat, self._agree_flat = self.disagree.ravel(), self.agree.ravel()
        self._checked_flat, self._suspects_flat = self.checked.ravel(), self.suspects.ravel()
        self._doubted_flat = self.doubted.ravel()
        self.pairs = np.zeros((0, 2), dtype=np.intp)
        self.announced = np.zeros(n, dtype=bool)
        self.announcer = np.full(n, -1, dtype=np.intp)
        self.heard_step = np.full(n, _NEVER, dtype=np.int64)
        self.heard_close = np.zeros(n, dtype=bool)
        self.last_listener = np.full(n, -1, dtype=np.intp)
        w = self.window + 1
        self._gps = np.zeros((w, n), dtype=complex)
        self._predicted = np.zeros((w, n), dtype=complex)
        self._obstacle = np.zeros((w, n), dtype=bool)
        self._turns = np.zeros((w, n))
        self._commanded_turns = np.zeros((w, n))
        self._compass_moved = np.ones((w, n), dtype=bool)
        self._compass_jumped = np.zeros((w, n), dtype=bool)
        self._dead_reckoning = np.zeros(n, dtype=complex)
        self._turned = np.zeros(n)
        self._turn_commanded = np.zeros(n)
        self._turn_lag = np.zeros(n)
        self._turn_lags = np.zeros((w, n))
        self._last_turn_rate = np.zeros(n)
        self._last_compass = np.zeros(n)
        self._filled = 0
        self.compass_bad = np.zeros(n, dtype=np.int64)
        self.motor_bad = np.zeros(n, dtype=np.int64)

    # -- the step ---------------------------------------------------------

    def step(self, sim: Simulator, content: np.ndarray) -> list[Event]:
        t = sim.steps
        inbox = sim.radio.inbox
        direct = inbox.valid & (inbox.hops == 0)
        if self.announced.any():
            direct &= ~self.announced[inbox.origin] & ~self.announced[:, None]
        rx, slot = np.nonzero(direct)
        packets = Packets(rx, slot, inbox.origin[rx, slot], inbox.d_signal[rx, slot])
        events = self._confirm(t, sim.time, inbox.origin, direct)
        events += self._check_distances(t, sim.time, sim.gps, inbox, packets)
        listeners = np.bincount(packets.tx, minlength=self.n_robots)
        events += self._check_motion(sim.time, content, listeners, packets)
        events += self._check_silence(t, sim.time, inbox, packets, sim.powered)
        return events

    def _fresh(self, t: int, observer: np.ndarray, subject: np.ndarray) -> np.ndarray:
        return self.checked[observer, subject] >= t - self.memory

    def _agrees(self, t: int, observer: np.ndarray, subject: np.ndarray) -> np.ndarray:
        """Trust: the observer's latest ``suspicion_streak`` checks of the subject all agreed, and are fresh."""
        return self._fresh(t, observer, subject) & (self.agree[observer, subject] >= self.config.suspicion_streak)

    def _doubts(self, t: int, observer: np.ndarray, subject: np.ndarray) -> np.ndarray:
        """Standing suspicions: raised by a run of disagreements, kept while disagreements keep coming."""
        return self.suspects[observer, subject] & (self.doubted[observer, subject] >= t - self.memory)

    def _confirm(self, t: int, time: float, origin: np.ndarray, direct: np.ndarray) -> list[Event]:
        """Step 2: resolve standing suspicions with the verdicts of third robots heard this step."""
        if not len(self.pairs):
            return []
        a, b = self.pairs[:, 0], self.pairs[:, 1]
        standing = self._doubts(t - 1, a, b) & ~self.announced[a] & ~self.announced[b]
        a, b = a[standing], b[standing]
        self.pairs = self.pairs[standing]
        witness = origin[a]
        asked = direct[a] & (witness != b[:, None])
        aa, bb = a[:, None], b[:, None]
        confirms = (
            asked
            & self._agrees(t - 1, witness, aa)
            & self._agrees(t - 1, aa, witness)
            & self._doubts(t - 1, witness, bb)
        )
        convicted = np.flatnonzero(confirms.sum(axis=1) >= self.config.confirmations)
        events: list[Event] = []
        for i in convicted:
            accused, accuser = int(b[i]), int(a[i])
            if self.announced[accused]:
                continue
            first_witness = int(witness[i, np.argmax(confirms[i])])
            forged = bool(self._agrees(t - 1, np.array([accused]), np.array([accuser]))[0])
            events.append(Event(time, "confirmation", accused, first_witness))
            events += self._announce(time, accused, accuser, "radio" if forged else "gps")
        return events

    def _announce(self, time: float, robot: int, by: int, device: str) -> list[Event]:
        self.announced[robot] = True
        self.announcer[robot] = by
        return [Event(time, "announcement", robot, by), Event(time, "diagnosis", robot, by, device)]

    def _check_distances(self, t: int, time: float, gps: np.ndarray, inbox: Any, packets: Packets) -> list[Event]:
        """Step 1: the distance check of every direct packet, and the suspicions it raises."""
        cfg = self.config
        rx, tx, d_signal = packets.rx, packets.tx, packets.d_signal
        pair = rx * self.n_robots + tx
        sent = inbox.content[rx, packets.slot, GPS.start : GPS.stop]
        d_nav = np.hypot(sent[:, 0] - gps[rx, 0], sent[:, 1] - gps[rx, 1])
        allowed = np.maximum(cfg.tolerance, (1.0 - cfg.contrast) * np.maximum(d_nav, d_signal))
        disagree = np.abs(d_nav - d_signal) > allowed
        was = self._suspects_flat[pair] & (self._doubted_flat[pair] >= t - 1 - self.memory)
        runs = np.minimum(np.where(disagree, self._disagree_flat[pair], self._agree_flat[pair]) + 1, _MAX_RUN)
        streak = np.where(disagree, runs, 0)
        agree_run = np.where(disagree, 0, runs)
        self._disagree_flat[pair] = streak
        self._agree_flat[pair] = agree_run
        self._checked_flat[pair] = t
        self._doubted_flat[pair[disagree]] = t
        self._suspects_flat[pair] = (streak >= cfg.suspicion_streak) | (was & (agree_run < cfg.suspicion_streak))
        new = np.flatnonzero((streak >= cfg.suspicion_streak) & ~was)
        if not len(new):
            return []
        self.pairs = np.concatenate((self.pairs, np.column_stack((rx[new], tx[new]))))
        return [Event(time, "suspicion", int(tx[i]), int(rx[i])) for i in new]

    def _check_motion(
        self, time: float, content: np.ndarray, listeners: np.ndarray, packets: Packets
    ) -> list[Event]:
        """Step 4: compass and motor checks over each sender's broadcast stream."""
        cfg = self.config
        w = self.window
        compass = content[:, HEADING]
        left, right = content[:, WHEELS.start], content[:, WHEELS.start + 1]
        if not self._filled:
            self._last_compass = compass.copy()
        turn = np.angle(np.exp(1j * (compass - self._last_compass)))
        self._last_compass = compass.copy()
        self._dead_reckoning += 0.5 * (left + right) * self.max_speed * self.dt * np.exp(1j * compass)
        self._turned += turn
        turn_rate = (left - right) * self.max_speed / self.axle
        self._turn_commanded += turn_rate * self.dt
        self._turn_lag += (turn_rate - self._last_turn_rate) ** 2 / (2.0 * self._angular_acceleration)
        self._last_turn_rate = turn_rate
        newest = self._filled % (w + 1)
        oldest = (self._filled + 1) % (w + 1)
        self._gps[newest] = content[:, GPS.start] + 1j * content[:, GPS.start + 1]
        self._predicted[newest] = self._dead_reckoning
        self._turns[newest] = self._turned
        self._commanded_turns[newest] = self._turn_commanded
        self._turn_lags[newest] = self._turn_lag
        self._compass_moved[newest] = turn != 0.0
        self._compass_jumped[newest] = np.abs(turn) > self._max_turn
        self._obstacle[newest] = content[:, IR].max(axis=1) > cfg.obstacle_ir
        self._filled += 1
        if self._filled <= w or self._filled % MOTION_EVERY:
            return []
        calm = ~self._obstacle.any(axis=0) & (listeners >= cfg.confirmations + 1) & ~self.announced
        moved = self._gps[newest] - self._gps[oldest]
        predicted = self._predicted[newest] - self._predicted[oldest]
        turned = self._turns[newest] - self._turns[oldest]
        commanded = self._commanded_turns[newest] - self._commanded_turns[oldest]
        travelling = calm & (np.abs(predicted) >= cfg.min_displacement)
        turning = calm & (np.maximum(np.abs(turned), np.abs(commanded)) >= cfg.turn_tolerance)
        frozen = self._compass_moved.sum(axis=0) - self._compass_moved[oldest] == 0
        jumped = calm & (self._compass_jumped.sum(axis=0) - self._compass_jumped[oldest] > 0)
        still = np.abs(moved) < 0.5 * cfg.min_displacement
        off_course = np.abs(np.angle(moved * np.conj(predicted))) > cfg.heading_tolerance
        told_to_turn = np.abs(commanded) >= cfg.turn_tolerance
        compass_bad = (travelling & ~still & off_course) | (turning & frozen & told_to_turn) | jumped
        short = np.abs(np.abs(moved) - np.abs(predicted)) > cfg.motor_tolerance * np.abs(predicted)
        lag = self._turn_lags[newest] - self._turn_lags[oldest]
        allowed = np.maximum(cfg.turn_tolerance, cfg.motor_tolerance * np.abs(commanded)) + lag
        mistimed = np.abs(turned - commanded) > allowed
        motor_bad = (travelling & short) | (turning & ~frozen & mistimed)
        judged = travelling | turning | jumped
        self.compass_bad = np.where(judged, np.where(compass_bad, self.compass_bad + 1, 0), self.compass_bad)
        self.motor_bad = np.where(judged, np.where(motor_bad, self.motor_bad + 1, 0), self.motor_bad)
        # Sequential diagnosis (9.2): the motors are blamed only while the compass check passes.
        failing = (self.compass_bad >= self.motion_streak) | ((self.motor_bad >= self.motion_streak) & ~compass_bad)
        convicted = np.flatnonzero(failing & ~self.announced)
        events: list[Event] = []
        for robot in convicted:
            hearers = packets.rx[packets.tx == robot]
            by = int(hearers.min()) if len(hearers) else -1
            device = "compass" if self.compass_bad[robot] >= self.motion_streak else "motors"
            events.append(Event(time, "suspicion", int(robot), by))
            events += self._announce(time, int(robot), by, device)
        return events

    def _check_silence(
        self, t: int, time: float, inbox: Any, packets: Packets, powered: np.ndarray
    ) -> list[Event]:
        """Step 5: robots that fell silent while too close to their last listener to have left its range.

        Only a listener still listening (powered, not itself announced, its inbox not full) can tell.
        """
        tx = packets.tx
        self.heard_step[tx] = t
        self.heard_close[tx] = False
        close = packets.d_signal <= self.silence_range
        self.heard_close[tx[close]] = True
        self.last_listener[tx[close]] = packets.rx[close]
        silent = np.flatnonzero((t - self.heard_step == self.silence) & self.heard_close & ~self.announced)
        if not len(silent):
            return []
        listener = self.last_listener[silent]
        listening = ~self.announced[listener] & powered[listener] & ~inbox.valid[listener].all(axis=1)
        events: list[Event] = []
        for robot, by in zip(silent[listening], listener[listening], strict=True):
            events.append(Event(time, "silence", int(robot), int(by)))
            events += self._announce(time, int(robot), int(by), "radio")
        return events
