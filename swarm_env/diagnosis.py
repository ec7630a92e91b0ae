"""The exogenous fault detector: robots diagnose each other over the radio (thesis 5.2, 7.4, 9.2).

Each robot checks every packet it hears directly: the distance between the sender's broadcast GPS
position and its own (eq. 5.1) against the distance the signal strength gives (eq. 5.2). Runs of
disagreement make it suspect the sender; a third robot that it trusts and that doubts the same robot
(or a relayed report of such a doubt, or the suspect's implausibly jumping track) confirms, and the
suspect is announced, diagnosed (navigation, radio, compass or motors, in the thesis's order) and
shut down, pushed aside or made a relay by the recovery the config names. Compass and motor checks
over each sender's broadcast stream catch what the distance check cannot see, and a robot nobody
hears although a listener must still be in range of it is announced for its radio.

``docs/faults.md`` ("The detector") states the protocol rule by rule, with every number's
:class:`~swarm_env.config.DetectorConfig` field and why it is what it is.

Every neighbour hears a sender's one broadcast stream, so the motion checks run once per sender.
Per-pair verdicts are (N, N) arrays touched only where packets arrived, so a step costs O(packets).
The distance and track checks, the silence bookkeeping, the hearsay, the confirmation and the motion
checks' fold and judgement run as compiled kernels, equal bit for bit to the numpy methods beside
them; the motion checks' ``cos``, ``sin`` and ``angle`` stay in numpy, whose rounding of them depends
on the CPU.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING, Any, NamedTuple, Protocol

import numba
import numpy as np

from swarm_env import compiled
from swarm_env.config import ScenarioConfig
from swarm_env.errors import ConfigError
from swarm_env.radio import GPS, HEADING, HOPS, IR, ORIGIN, PAYLOAD_START, RX, WHEELS

if TYPE_CHECKING:
    from swarm_env.views import SwarmView

DIAGNOSES: tuple[str, ...] = ("gps", "compass", "motors", "radio")
"""What the detector can name as the failed device."""
_NEVER = -(2**30)
COMPASS_JUMP = 1.5
"""A compass reading that turns this many times faster in one step than the wheels can turn the robot
(both at full speed, opposite ways) has jumped: a compass fault, not a motion."""
MOTION_EVERY = 4
"""The motion checks slide their window every step but judge it every this many steps (windows a step
apart share almost all their data)."""
SIGNAL_MARGIN = 0.1
"""Relative allowance for the error of a signal-strength distance."""
GPS_MOVE_SIGMAS = 5.0
"""A GPS displacement between two healthy fixes errs by more than this many times ``sqrt(2) * gps_sigma``
with odds of about 4e-6 (a Rayleigh tail), the margin the silence check adds to a listener's own move."""
JITTER_FACTOR = 4.0
"""How many times a healthy GPS track's mean squared second difference a window's must exceed to count
as jitter: averaged over a window's 31 steps, a healthy track's stays well below it."""
_VERDICT = _DISAGREE, _AGREE, _CHECKED, _DOUBTED, _SUSPECT = tuple(range(5))
"""Columns of the per-pair verdict table, row ``observer * N + subject``: the current runs of
disagreements and agreements, the step of the last check and of the last disagreement, and
whether the observer suspects the subject."""
_TOTALS = (
    _PREDICTED_X, _PREDICTED_Y, _TURNED, _COMMANDED, _LAG, _COMPASS_MOVED, _COMPASS_JUMPED, _OBSTACLE, _GPS_X, _GPS_Y
) = tuple(range(10))
"""Rows of the motion checks' running totals (the GPS rows hold the position itself)."""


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
    """This step's direct packets from robots not announced: receiver, inbox slot, sender, signal
    distance, and the position the sender broadcast."""

    rx: np.ndarray
    slot: np.ndarray
    tx: np.ndarray
    d_signal: np.ndarray
    sent_gps: np.ndarray


@numba.njit(cache=True)
def _direct_compiled(
    header: np.ndarray,
    body: np.ndarray,
    slot: np.ndarray,
    d_signal: np.ndarray,
    announced: np.ndarray,
    rx: np.ndarray,
    kept_slot: np.ndarray,
    tx: np.ndarray,
    kept_d_signal: np.ndarray,
    sent_gps: np.ndarray,
) -> int:
    """:meth:`ExogenousDetector._direct_packets`' filter as one pass over the packets, keeping their
    order: the direct packets neither from nor to an announced robot, written to the front of the
    buffers for :class:`Packets`' fields (as long as ``header`` at least); returns how many there are."""
    q = 0
    for p in range(header.shape[0]):
        if header[p, HOPS] == 0 and not announced[header[p, ORIGIN]] and not announced[header[p, RX]]:
            rx[q], kept_slot[q], tx[q], kept_d_signal[q] = header[p, RX], slot[p], header[p, ORIGIN], d_signal[p]
            sent_gps[q, 0], sent_gps[q, 1] = body[p, 1 + GPS.start], body[p, 2 + GPS.start]
            q += 1
    return q


def _direct_buffers(size: int) -> tuple[np.ndarray, ...]:
    """Buffers for :func:`_direct_compiled`: receiver, slot, sender, signal distance, sent position."""
    ints = (np.empty(size, dtype=np.int64) for _ in range(3))
    return (*ints, np.empty(size), np.empty((size, 2)))


class Detector(Protocol):
    """What the simulator needs of a fault detector (replace the exogenous one with any of these)."""

    announced: np.ndarray
    """(N,) bool: robots the swarm knows to be faulty."""
    announcer: np.ndarray
    """(N,) int: who announced each robot (-1: nobody or the swarm)."""

    def reset(self, n_robots: int) -> None:
        """Forget everything for a new episode."""

    def step(self, view: SwarmView, content: np.ndarray) -> list[Event]:
        """Check this step's packets (``content``: what each robot broadcast); return new events."""


class ExogenousDetector:
    """The thesis's detector, vectorised over robots and packets."""

    def __init__(self, scenario: ScenarioConfig) -> None:
        """Built from the scenario config, as a detector of one's own is (``detector.implementation``)."""
        if scenario.detector is None:
            raise ConfigError("detector", None, "a DetectorConfig: the exogenous detector reads its settings")
        config, dt, robot = scenario.detector, scenario.dt, scenario.robot
        radio_range, gps_sigma = scenario.radio.range, scenario.sensors.gps_sigma
        max_speed, axle = robot.max_speed, robot.axle
        self.config = config
        self.axle = axle
        self._angular_acceleration = robot.motor_force * axle / (robot.mass * robot.radius**2)
        self._max_turn = COMPASS_JUMP * 2.0 * max_speed / axle * dt
        self.dt = dt
        self.max_speed = max_speed
        self.memory = max(1, round(config.memory / dt))
        self.suspicion_memory = max(1, round(config.suspicion_memory / dt))
        self.window = max(2, round(config.window / dt))
        self._history_length = -(-(self.window + 1) // MOTION_EVERY) * MOTION_EVERY
        """At least ``window + 1`` steps, a whole number of blocks, so each block lands in consecutive rows."""
        self.motion_streak = max(1, round(config.motion_streak / (dt * MOTION_EVERY)))
        self.silence = max(1, round(config.silence / dt))
        self.step_reach = max_speed * dt
        """The farthest a robot drives in one step, which a working GPS's broadcast position follows."""
        self.silence_reach = radio_range - self.silence * self.step_reach
        """The range less what a silent robot can drive in ``silence`` steps: a listener whose bound on the
        distance to where it last heard that robot stays within this must still hear it."""
        self.gps_move_margin = GPS_MOVE_SIGMAS * np.sqrt(2.0) * gps_sigma
        self.jitter_bound = JITTER_FACTOR * 12.0 * gps_sigma**2 + (0.5 * self.step_reach) ** 2
        """A healthy fix's squared second difference averages ``12 * gps_sigma**2`` (6 per axis); a window
        whose mean exceeds this bound jittered (the second term covers a track's bends from driving)."""
        self.contact_reach = 2.0 * robot.radius * (1.0 + SIGNAL_MARGIN)
        """Two robots whose signal-strength distance is below this may be touching (two radii, plus the
        strength's error); the motion checks do not judge a window in which a robot was."""

    def reset(self, n_robots: int) -> None:
        n = n_robots
        self.n_robots = n
        self._verdicts = np.zeros((n * n, len(_VERDICT)), dtype=np.int32)
        self._verdicts[:, [_CHECKED, _DOUBTED]] = _NEVER
        self.disagree, self.agree, self.checked, self.doubted, self.suspects = (
            self._verdicts[:, column].reshape(n, n) for column in _VERDICT
        )
        self.pairs = np.zeros((0, 2), dtype=np.intp)
        self.announced = np.zeros(n, dtype=bool)
        self.announcer = np.full(n, -1, dtype=np.intp)
        self.heard_step = np.full(n, _NEVER, dtype=np.int64)
        self.last_listener = np.full(n, -1, dtype=np.intp)
        """Each robot's nearest listener the last step it was heard (the silence check)..."""
        self.heard_d = np.full(n, np.inf)
        """... the strength distance that listener read ..."""
        self.listener_gps = np.zeros((n, 2))
        """... and the listener's own GPS reading then."""
        self._new = np.empty(0, dtype=np.int64)
        self._direct = _direct_buffers(0)
        self._silent = np.empty(n, dtype=np.int64)
        self._block: np.ndarray | None = None
        self._totals = np.zeros((len(_TOTALS), n))
        self._history = np.zeros((self._history_length, len(_TOTALS), n))
        self._delta = np.empty((len(_TOTALS), n))
        self._moved, self._predicted, self._course = (np.empty(n, dtype=complex) for _ in range(3))
        self._failing = np.empty(n, dtype=bool)
        self._filled = 0
        self._track = np.zeros((self.window + 2, n, 2))
        """The positions each robot broadcast over the last ``window + 2`` steps, a ring indexed by step
        (zeros before the first): what the jitter of its GPS track is taken from (:meth:`_jitter`)."""
        self.compass_bad = np.zeros(n, dtype=np.int64)
        self.motor_bad = np.zeros(n, dtype=np.int64)
        self.report_by = np.full((n, n), -1, dtype=np.intp)
        """``report_by[i, b]``: a robot other than i that i has heard (first or second hand) doubts b; -1: none."""
        self.report_step = np.full((n, n), _NEVER, dtype=np.int64)
        """The step of that robot's last disagreement with b, which dates the report."""
        self.rumoured = np.zeros(n, dtype=bool)
        """Robots some report has been about, until they are announced (hearsay is only about robots
        under suspicion, so an announced robot is never a subject again)."""
        self.last_sent = np.zeros((n, 2))
        """The position each robot last broadcast in a packet heard directly (heard at ``heard_step``)."""
        self.jump_run = np.zeros(n, dtype=np.int64)
        """How many of each robot's last heard broadcasts in a row moved implausibly far (the track check)."""
        self.jumped = np.full((n, n), _NEVER, dtype=np.int32)
        """``jumped[i, b]``: the last step i heard b while b's track was implausible."""

    # -- the step ---------------------------------------------------------

    def step(self, view: SwarmView, content: np.ndarray) -> list[Event]:
        t = view.steps
        inbox = view.inbox
        packets = self._direct_packets(inbox)
        events = self._confirm(t, view.time, inbox, packets)
        new, silent = self._check_packets(t, view.gps, packets)
        events += self._suspicions(view.time, packets, new)
        events += self._check_motion(view.time, content, packets)
        events += self._silence(view.time, inbox, silent, view.powered)
        return events

    def _direct_packets(self, inbox: Any) -> Packets:
        """The packets received straight from their origin (not relayed), none to or from an announced robot
        (the compiled filter's fields are views of buffers kept from step to step, valid for this step)."""
        header, body = inbox.packet_header, inbox.packet_body
        slot, d_signal = inbox.packet_slot, inbox.packet_d_signal
        announced = np.count_nonzero(self.announced)
        if compiled.ENABLED and (inbox.relayed_any or announced):
            if len(self._direct[0]) < len(header):
                self._direct = _direct_buffers(2 * len(header))
            rx, kept_slot, tx, kept_d_signal, sent_gps = self._direct
            m = _direct_compiled(header, body, slot, d_signal, self.announced, *self._direct)
            return Packets(rx[:m], kept_slot[:m], tx[:m], kept_d_signal[:m], sent_gps[:m])
        rx, origin = header[:, RX], header[:, ORIGIN]
        if inbox.relayed_any or announced:
            direct = header[:, HOPS] == 0
            if announced:
                direct &= ~self.announced[origin] & ~self.announced[rx]
            if np.count_nonzero(direct) < len(direct):
                body, rx, origin = body[direct], rx[direct], origin[direct]
                slot, d_signal = slot[direct], d_signal[direct]
        return Packets(rx, slot, origin, d_signal, body[:, 1 + GPS.start : 1 + GPS.stop])

    def _fresh(self, t: int, observer: np.ndarray, subject: np.ndarray) -> np.ndarray:
        return self.checked[observer, subject] >= t - self.memory

    def _agrees(self, t: int, observer: np.ndarray, subject: np.ndarray) -> np.ndarray:
        """Trust: the observer's latest ``suspicion_streak`` checks of the subject all agreed, and are fresh."""
        return self._fresh(t, observer, subject) & (self.agree[observer, subject] >= self.config.suspicion_streak)

    def _doubts(self, t: int, observer: np.ndarray, subject: np.ndarray) -> np.ndarray:
        """Standing suspicions: raised by a run of disagreements, stored until agreements clear them or
        ``suspicion_memory`` passes without a disagreement."""
        return (self.suspects[observer, subject] != 0) & (self.doubted[observer, subject] >= t - self.suspicion_memory)

    def _confirm(self, t: int, time: float, inbox: Any, packets: Packets) -> list[Event]:
        """Step 2: resolve standing suspicions with the verdicts of third robots heard this step."""
        if self.config.confirmation == "relayed":
            self._relay_reports(t, packets)
        if not len(self.pairs):
            return []
        if compiled.ENABLED:
            return self._confirm_standing(t, time, inbox, packets)
        origin = inbox.origin
        direct = np.zeros(inbox.valid.shape, dtype=bool)
        direct[packets.rx, packets.slot] = True
        a, b = self.pairs[:, 0], self.pairs[:, 1]
        standing = self._doubts(t - 1, a, b) & ~self.announced[a] & ~self.announced[b]
        a, b = a[standing], b[standing]
        self.pairs = self.pairs[standing]
        witness = origin[a]
        asked = direct[a] & (witness != b[:, None])
        aa, bb = a[:, None], b[:, None]
        confirms = asked & self._agrees(t - 1, witness, aa) & self._agrees(t - 1, aa, witness)
        cfg = self.config
        tracked = self._tracked(t, a, b) if cfg.track_check else np.zeros(len(a), dtype=bool)
        if cfg.confirmation != "clearing":
            confirms &= self._doubts(t - 1, witness, bb) | tracked[:, None]
        support = confirms.sum(axis=1)
        reported = np.zeros(len(a), dtype=bool)
        if cfg.confirmation == "relayed":
            reporter = self.report_by[a, b]
            reported = self._reported(t, a, b) & ~(confirms & (witness == reporter[:, None])).any(axis=1)
            support += reported
        convicted = np.flatnonzero((support >= cfg.confirmations) | (tracked & cfg.track_alone))
        events: list[Event] = []
        for i in convicted:
            accused, accuser = int(b[i]), int(a[i])
            if self.announced[accused]:
                continue
            first_witness = (
                int(witness[i, np.argmax(confirms[i])]) if confirms[i].any()
                else int(self.report_by[accuser, accused]) if reported[i] or not cfg.track_alone
                else accuser
            )
            forged = bool(self._agrees(t - 1, np.array([accused]), np.array([accuser]))[0]) and not tracked[i]
            events.append(Event(time, "confirmation", accused, first_witness))
            events += self._announce(time, accused, accuser, "radio" if forged else "gps")
        return events

    def _tracked(self, t: int, observer: np.ndarray, subject: np.ndarray) -> np.ndarray:
        """Whether each observer heard its subject's implausible track within ``suspicion_memory`` of the
        previous step (the evidence that lets a trusted third robot confirm alone)."""
        return self.jumped[observer, subject] >= t - 1 - self.suspicion_memory

    def _confirm_standing(self, t: int, time: float, inbox: Any, packets: Packets) -> list[Event]:
        """:meth:`_confirm` after the hearsay, through :func:`_confirm_compiled`: it keeps the standing
        pairs and finds the convicted ones; the announcements are made here, in the same order."""
        cfg = self.config
        self.pairs, convicted = _confirm_compiled(
            t, self.pairs, self.announced, self._verdicts, self.n_robots, self.memory, cfg.suspicion_streak,
            self.suspicion_memory, inbox.header, packets.rx, packets.slot, _CONFIRMATION_RULES[cfg.confirmation],
            self.report_by, self.report_step, cfg.confirmations, cfg.track_check, cfg.track_alone, self.jumped,
        )
        events: list[Event] = []
        for accused, accuser, first_witness, forged in convicted.tolist():
            if self.announced[accused]:
                continue
            events.append(Event(time, "confirmation", accused, first_witness))
            events += self._announce(time, accused, accuser, "radio" if forged else "gps")
        return events

    def _reported(self, t: int, holder: np.ndarray, subject: np.ndarray) -> np.ndarray:
        """The holders' reports of the subjects that still count: dated within ``suspicion_memory`` of the
        previous step, by an accuser the swarm has not announced."""
        reporter = self.report_by[holder, subject]
        return (reporter >= 0) & (self.report_step[holder, subject] >= t - 1 - self.suspicion_memory) & ~(
            self.announced[reporter] & (reporter >= 0)
        )

    def _relay_reports(self, t: int, packets: Packets) -> None:
        """Hearsay: every receiver takes from each sender it trusts (both ways) the sender's own standing
        doubts, or else its reports, about every robot under suspicion, when they are newer than the report
        it holds; and drops a report whose accuser it hears no longer doubt the robot. The senders' tables
        are read as they stood before this step, as their packets were sent. A swarm with no suspicion and
        no report costs one check here."""
        if not len(self.pairs) and not np.count_nonzero(self.rumoured):
            return
        if compiled.ENABLED:
            _relay_reports_compiled(
                t, packets.rx, packets.tx, self.pairs, self.rumoured, self.announced, self._verdicts, self.n_robots,
                self.memory, self.config.suspicion_streak, self.suspicion_memory, self.report_by, self.report_step,
            )
            return
        under_suspicion = self.rumoured.copy()
        under_suspicion[self.pairs[:, 1]] = True
        subjects = np.flatnonzero(under_suspicion & ~self.announced)
        if not len(subjects) or not len(packets.rx):
            return
        rx, tx = packets.rx, packets.tx
        trusted = self._agrees(t - 1, rx, tx) & self._agrees(t - 1, tx, rx)
        if not trusted.any():
            return
        rx, tx, s = rx[trusted, None], tx[trusted, None], subjects[None, :]
        own = self._doubts(t - 1, tx, s)
        offered = self._reported(t, tx, s)
        accuser = np.where(own, tx, np.where(offered, self.report_by[tx, s], -1))
        dated = np.where(own, self.doubted[tx, s], self.report_step[tx, s])
        newer = (accuser >= 0) & (accuser != rx) & (s != rx) & (dated > self.report_step[rx, s])
        revoked = (self.report_by[rx, s] == tx) & ~own
        write = newer | revoked
        if not write.any():
            return
        cell = (rx * self.n_robots + s)[write]
        step = np.where(newer, dated, _NEVER)[write]
        by = np.where(newer, accuser, -1)[write]
        order = np.lexsort((step, cell))
        cell, step, by = cell[order], step[order], by[order]
        last = np.append(cell[1:] != cell[:-1], True)
        self.report_by.flat[cell[last]] = by[last]
        self.report_step.flat[cell[last]] = step[last]
        self.rumoured[np.broadcast_to(s, newer.shape)[newer]] = True

    def _announce(self, time: float, robot: int, by: int, device: str) -> list[Event]:
        self.announced[robot] = True
        self.rumoured[robot] = False
        self.announcer[robot] = by
        return [Event(time, "announcement", robot, by), Event(time, "diagnosis", robot, by, device)]

    def _check_packets(self, t: int, gps: np.ndarray, packets: Packets) -> tuple[np.ndarray, np.ndarray]:
        """Steps 1 and 5 over this step's direct packets: the distance check of each, which returns the
        packets whose pair became suspicious, the track check (with ``track_check``), and the silence
        record, which returns the robots last heard ``silence`` steps ago that their listener must still
        hear. One compiled call does all three (equal bit for bit to :meth:`_new_suspicions_numpy`,
        :meth:`_track_numpy` and :meth:`_fallen_silent_numpy`, unless ``SWARM_ENV_COMPILED=0``); it fills
        buffers kept from step to step, so the two arrays are only valid until the next step."""
        if not compiled.ENABLED:
            new = self._new_suspicions_numpy(t, gps, packets)
            if self.config.track_check:
                self._track_numpy(t, packets)
            return new, self._fallen_silent_numpy(t, gps, packets)
        if len(self._new) < len(packets.rx):
            self._new = np.empty(2 * len(packets.rx), dtype=np.int64)
        cfg = self.config
        n_new, n_silent = _check_packets_compiled(
            self._verdicts, self.n_robots, packets.rx, packets.tx, packets.d_signal, packets.sent_gps, gps, t,
            cfg.tolerance, cfg.contrast, cfg.suspicion_streak, self.suspicion_memory, self._new, cfg.track_check,
            self.step_reach, cfg.jump_tolerance, cfg.jump_streak, self.last_sent, self.jump_run, self.jumped,
            self.silence, self.silence_reach, self.gps_move_margin, self.heard_step, self.last_listener,
            self.heard_d, self.listener_gps, self.announced, self._silent,
        )
        return self._new[:n_new], self._silent[:n_silent]

    def _track_numpy(self, t: int, packets: Packets) -> None:
        """The track check (the numpy reference of :func:`_track_into`): each sender heard this step moved
        its broadcast position plausibly since it was last heard (``heard_step``, which the silence record
        then moves on to this step), or not; while its run of implausible moves reaches ``jump_streak``,
        every robot hearing it records the evidence."""
        cfg = self.config
        senders, first = np.unique(packets.tx, return_index=True)
        sent = packets.sent_gps[first]
        heard_before = self.heard_step[senders] != _NEVER
        moved = np.hypot(sent[:, 0] - self.last_sent[senders, 0], sent[:, 1] - self.last_sent[senders, 1])
        reach = self.step_reach * (t - self.heard_step[senders]) + cfg.jump_tolerance
        run = np.where(moved > reach, self.jump_run[senders] + 1, 0)
        self.jump_run[senders] = np.where(heard_before, run, self.jump_run[senders])
        self.last_sent[senders] = sent
        implausible = self.jump_run[packets.tx] >= cfg.jump_streak
        self.jumped[packets.rx[implausible], packets.tx[implausible]] = t

    def _suspicions(self, time: float, packets: Packets, new: np.ndarray) -> list[Event]:
        """Step 1's events: a suspicion for each packet whose pair the distance check made suspicious."""
        if not len(new):
            return []
        rx, tx = packets.rx, packets.tx
        self.pairs = np.concatenate((self.pairs, np.column_stack((rx[new], tx[new]))))
        return [Event(time, "suspicion", int(tx[i]), int(rx[i])) for i in new]

    def _new_suspicions_numpy(self, t: int, gps: np.ndarray, packets: Packets) -> np.ndarray:
        """Update the verdicts of every direct packet's pair; the packets whose pair became suspicious."""
        cfg = self.config
        rx, tx, d_signal = packets.rx, packets.tx, packets.d_signal
        pair = rx * self.n_robots + tx
        offset = packets.sent_gps - gps[rx]
        d_nav = np.hypot(offset[:, 0], offset[:, 1])
        allowed = np.maximum(cfg.tolerance, (1.0 - cfg.contrast) * np.maximum(d_nav, d_signal))
        disagree = np.abs(d_nav - d_signal) > allowed
        verdict = self._verdicts[pair]
        was = (verdict[:, _SUSPECT] != 0) & (verdict[:, _DOUBTED] >= t - 1 - self.suspicion_memory)
        runs = np.where(disagree, verdict[:, _DISAGREE], verdict[:, _AGREE]) + 1
        streak = runs * disagree
        raised = streak >= cfg.suspicion_streak
        agree_run = runs - streak
        verdict[:, _DISAGREE] = streak
        verdict[:, _AGREE] = agree_run
        verdict[:, _CHECKED] = t
        verdict[disagree, _DOUBTED] = t
        verdict[:, _SUSPECT] = raised | (was & (agree_run < cfg.suspicion_streak))
        self._verdicts[pair] = verdict
        return np.flatnonzero(raised > was)

    def _check_motion(self, time: float, content: np.ndarray, packets: Packets) -> list[Event]:
        """Step 4: compass and motor checks over each sender's broadcast stream.

        Every step only stores what each robot broadcast (up to its payload,
        which these checks do not read); every ``MOTION_EVERY`` steps the
        stored block is folded into running totals, whose history gives each
        window's sums as a difference of two rows.
        """
        if self._block is None:
            self._block = np.zeros((MOTION_EVERY + 1, len(content), PAYLOAD_START + 1))
        row = self._block[1 + self._filled % MOTION_EVERY]
        row[:, :PAYLOAD_START] = content[:, :PAYLOAD_START]
        row[:, _CONTACT] = self._touching(packets)
        self._note_track(content[:, GPS])
        self._filled += 1
        if self._filled % MOTION_EVERY:
            return []
        judged = self._filled > self.window
        newest = (self._filled - 1) % self._history_length
        oldest = (self._filled - 1 - self.window) % self._history_length
        if compiled.ENABLED:
            self._fold_and_window(newest, oldest, judged)
            if not judged:
                return []
            delta, moved, predicted, course = self._delta, self._moved, self._predicted, self._course
        else:
            self._fold_block(self._block)
            if not judged:
                return []
            delta = self._history[newest] - self._history[oldest]
            moved = delta[_GPS_X] + 1j * delta[_GPS_Y]
            predicted = delta[_PREDICTED_X] + 1j * delta[_PREDICTED_Y]
            course = moved * np.conj(predicted)
        off_course = np.abs(np.angle(course)) > self.config.heading_tolerance
        if compiled.ENABLED and _ABS_MATCHES:
            failing = self._failing
            cfg = self.config
            if not _judge_compiled(
                delta, moved, predicted, off_course, packets.tx, self.pairs[:, 1], self.announced,
                cfg.confirmations, cfg.min_displacement, cfg.turn_tolerance, cfg.motor_tolerance, self.motion_streak,
                self.compass_bad, self.motor_bad, failing,
            ):
                return []
        else:
            failing = self._judge_numpy(delta, moved, predicted, off_course, packets.tx)
        convicted = np.flatnonzero(failing & ~self.announced)
        events: list[Event] = []
        for robot in convicted:
            hearers = packets.rx[packets.tx == robot]
            by = int(hearers.min()) if len(hearers) else -1
            device = "compass" if self.compass_bad[robot] >= self.motion_streak else "motors"
            if self._jitter(robot) > self.jitter_bound:
                device = "gps"
            events.append(Event(time, "suspicion", int(robot), by))
            events += self._announce(time, int(robot), by, device)
        return events

    def _note_track(self, sent: np.ndarray) -> None:
        """Keep this step's broadcast positions (``_track``), for :meth:`_jitter`."""
        self._track[self._filled % len(self._track)] = sent

    def _jitter(self, robot: int) -> float:
        """The mean, over the last ``window`` steps, of the squared second difference of ``robot``'s broadcast
        position. Driving bends a track by millimetres a step, and a stuck or weak motor keeps it smooth; a
        GPS that errs by centimetres from fix to fix makes it jitter. A robot convicted by the motion checks
        whose track jittered over the window is diagnosed ``gps``: those checks need a working navigation
        device (thesis 9.2), so their failure is its fault. Taken only for a convicted robot, from the
        positions the ring keeps."""
        ring = len(self._track)
        jerk = np.zeros((self.window, self.n_robots))
        for step in range(self._filled - self.window, self._filled):
            sent, before, earlier = (self._track[(step - back) % ring] for back in (0, 1, 2))
            second = sent - 2.0 * before + earlier
            jerk[step % self.window] = second[:, 0] ** 2 + second[:, 1] ** 2
        return float(jerk[:, robot].mean())

    def _touching(self, packets: Packets) -> np.ndarray:
        """(N,) 1.0 for each robot that a direct packet's signal strength puts within :attr:`contact_reach`
        of another, else 0.0. A robot pushed from where its IR sensors do not look moves faster than its
        wheels drive it; its motion checks skip such a window, as they skip one in which its IR saw an
        obstacle. The strength, not the GPS, tells: a faulty GPS would put robots in contact that are not."""
        touching = np.zeros(self.n_robots)
        near = packets.d_signal < self.contact_reach
        if np.count_nonzero(near):
            touching[packets.rx[near]] = 1.0
            touching[packets.tx[near]] = 1.0
        return touching

    def _judge_numpy(
        self, delta: np.ndarray, moved: np.ndarray, predicted: np.ndarray, off_course: np.ndarray, tx: np.ndarray
    ) -> np.ndarray:
        """Judge each sender's window of totals ``delta``: update the compass and motor streaks, and return
        who fails (the numpy reference of :func:`_judge_compiled`)."""
        cfg = self.config
        listeners = np.bincount(tx, minlength=self.n_robots)
        turned, commanded, lag = delta[_TURNED], delta[_COMMANDED], delta[_LAG]
        suspected = np.zeros(self.n_robots, dtype=bool)
        suspected[self.pairs[:, 1]] = True
        # 9.2: the compass is judged against a navigation device that has been validated, so a sender
        # whose distance checks are in doubt (a GPS fault, or a forged position) is not judged here.
        calm = (delta[_OBSTACLE] == 0) & (listeners >= cfg.confirmations + 1) & ~self.announced & ~suspected
        length, predicted_length, commanded_turn = np.abs(moved), np.abs(predicted), np.abs(commanded)
        travelling = calm & (predicted_length >= cfg.min_displacement)
        turning = calm & (np.maximum(np.abs(turned), commanded_turn) >= cfg.turn_tolerance)
        frozen = delta[_COMPASS_MOVED] == 0
        jumped = calm & (delta[_COMPASS_JUMPED] > 0)
        still = length < 0.5 * cfg.min_displacement
        told_to_turn = commanded_turn >= cfg.turn_tolerance
        compass_bad = (travelling & ~still & off_course) | (turning & frozen & told_to_turn) | jumped
        short = np.abs(length - predicted_length) > cfg.motor_tolerance * predicted_length
        allowed = np.maximum(cfg.turn_tolerance, cfg.motor_tolerance * commanded_turn) + lag
        mistimed = np.abs(turned - commanded) > allowed
        motor_bad = (travelling & short) | (turning & ~frozen & mistimed)
        judged = travelling | turning | jumped
        self.compass_bad = np.where(judged, np.where(compass_bad, self.compass_bad + 1, 0), self.compass_bad)
        self.motor_bad = np.where(judged, np.where(motor_bad, self.motor_bad + 1, 0), self.motor_bad)
        # Sequential diagnosis (9.2): the motors are blamed only while the compass check passes.
        return (self.compass_bad >= self.motion_streak) | ((self.motor_bad >= self.motion_streak) & ~compass_bad)

    def _fold_block(self, block: np.ndarray) -> None:
        """Add the last ``MOTION_EVERY`` broadcasts (rows 1 on of ``block``; row 0 holds the one before)
        to the running totals, and record one history row per step.

        Per step and sender: the compass turn since the last broadcast, the
        displacement and turn its wheel commands predict (dead reckoning on
        its compass), the turn lost to spin-up, whether the compass moved or
        jumped, whether an IR sensor saw an obstacle; and its GPS position.
        The first block's row 0 is zeros: the increments of the very first
        step are never inside a judged window.
        """
        start = (self._filled - MOTION_EVERY) % self._history_length
        rows = self._history[start : start + MOTION_EVERY]
        rows[:] = self._fold_numpy(block)
        self._totals = rows[-1].copy()
        block[0] = block[-1]

    def _fold_and_window(self, newest: int, oldest: int, judged: bool) -> None:
        """:meth:`_fold_block` and, when ``judged``, the window between history rows ``newest`` and
        ``oldest``, in one compiled call that fills the window buffers (``_delta``, ``_moved``,
        ``_predicted``, ``_course``) in place. The block's compass readings go through numpy's ``cos``
        and ``sin`` first (see the module's note)."""
        compass = self._block[1:, :, HEADING]
        _fold_and_window_compiled(
            self._block, np.cos(compass), np.sin(compass), self._totals, self._history,
            (self._filled - MOTION_EVERY) % self._history_length, newest, oldest, judged,
            self.max_speed / self.axle, 0.5 * self.max_speed * self.dt, self.dt, 2.0 * self._angular_acceleration,
            self._max_turn, self.config.obstacle_ir, self._delta, self._moved, self._predicted, self._course,
        )

    def _fold_numpy(self, block: np.ndarray) -> np.ndarray:
        """The history rows of one block, (MOTION_EVERY, len(_TOTALS), N): the numpy reference of
        :func:`_fold_compiled`."""
        compass = block[:, :, HEADING]
        turn = np.remainder(compass[1:] - compass[:-1] + np.pi, 2.0 * np.pi) - np.pi
        left, right = block[:, :, WHEELS.start], block[:, :, WHEELS.start + 1]
        turn_rate = (left - right) * (self.max_speed / self.axle)
        step = (left[1:] + right[1:]) * (0.5 * self.max_speed * self.dt)
        increments = np.empty((MOTION_EVERY, len(_TOTALS), self.n_robots))
        increments[:, _PREDICTED_X] = step * np.cos(compass[1:])
        increments[:, _PREDICTED_Y] = step * np.sin(compass[1:])
        increments[:, _TURNED] = turn
        increments[:, _COMMANDED] = turn_rate[1:] * self.dt
        increments[:, _LAG] = (turn_rate[1:] - turn_rate[:-1]) ** 2 / (2.0 * self._angular_acceleration)
        increments[:, _COMPASS_MOVED] = turn != 0.0
        increments[:, _COMPASS_JUMPED] = np.abs(turn) > self._max_turn
        seen = block[1:, :, IR].max(axis=2) > self.config.obstacle_ir
        increments[:, _OBSTACLE] = seen | (block[1:, :, _CONTACT] > 0)
        increments[:, _GPS_X:] = 0.0
        totals = self._totals + np.cumsum(increments, axis=0)
        totals[:, _GPS_X:] = block[1:, :, GPS].transpose(0, 2, 1)
        return totals

    def _silence(self, time: float, inbox: Any, silent: np.ndarray, powered: np.ndarray) -> list[Event]:
        """Step 5: robots that fell silent while too close to their last listener to have left its range.

        Only a listener still listening (powered, not itself announced, its inbox not full) can tell. The
        silence record ran before the motion checks, so the robots those announced are left out here.
        """
        if not len(silent):
            return []
        silent = silent[~self.announced[silent]]
        listener = self.last_listener[silent]
        listening = ~self.announced[listener] & powered[listener] & ~inbox.valid[listener].all(axis=1)
        events: list[Event] = []
        for robot, by in zip(silent[listening], listener[listening], strict=True):
            events.append(Event(time, "silence", int(robot), int(by)))
            events += self._announce(time, int(robot), int(by), "radio")
        return events

    def _fallen_silent_numpy(self, t: int, gps: np.ndarray, packets: Packets) -> np.ndarray:
        """Record who was heard this step, and by whom nearest; return the robots last heard ``silence``
        steps ago whose listener then must still be within range of them (the numpy reference of
        :func:`_fallen_silent_into`)."""
        nearest_last = np.argsort(-packets.d_signal, kind="stable")
        tx, rx = packets.tx[nearest_last], packets.rx[nearest_last]
        self.heard_step[tx] = t
        self.last_listener[tx] = rx
        self.heard_d[tx] = packets.d_signal[nearest_last]
        self.listener_gps[tx] = gps[rx]
        quiet = np.flatnonzero((self.heard_step == t - self.silence) & ~self.announced)
        listener = self.last_listener[quiet]
        since = gps[listener] - self.listener_gps[quiet]
        gps_moved = np.hypot(since[:, 0], since[:, 1])
        drive = self.silence * self.step_reach
        vouched = self.agree[listener, quiet] > 0
        moved = np.where(vouched, np.minimum(gps_moved + self.gps_move_margin, drive), drive)
        return quiet[self.heard_d[quiet] * (1.0 + SIGNAL_MARGIN) + moved <= self.silence_reach]


@numba.njit(cache=True)
def _new_suspicions_into(
    verdicts: np.ndarray,
    n_robots: int,
    rx: np.ndarray,
    tx: np.ndarray,
    d_signal: np.ndarray,
    sent_gps: np.ndarray,
    gps: np.ndarray,
    t: int,
    tolerance: float,
    contrast: float,
    suspicion_streak: int,
    suspicion_memory: int,
    new: np.ndarray,
) -> int:
    """``ExogenousDetector._new_suspicions_numpy`` as loops over packets (each pair appears at most
    once a step, so updating in place matches numpy's gather, update and scatter); the packets whose
    pair became suspicious go to the front of ``new``, and their count is returned.

    The distance checks run first, then the verdict updates in a loop of their own: with some 2,000
    packets a step in a 1,000-robot swarm, each update reads a row of a table too large to stay in
    cache, and a short loop lets the processor wait for many of those rows at once."""
    n_packets = rx.shape[0]
    disagrees = np.empty(n_packets, dtype=np.bool_)
    spread = 1.0 - contrast
    for p in range(n_packets):
        d_nav = np.hypot(sent_gps[p, 0] - gps[rx[p], 0], sent_gps[p, 1] - gps[rx[p], 1])
        allowed = max(tolerance, spread * max(d_nav, d_signal[p]))
        disagrees[p] = abs(d_nav - d_signal[p]) > allowed
    found = 0
    for p in range(n_packets):
        row = rx[p] * n_robots + tx[p]
        disagree = disagrees[p]
        was = verdicts[row, _SUSPECT] != 0 and verdicts[row, _DOUBTED] >= t - 1 - suspicion_memory
        runs = (verdicts[row, _DISAGREE] if disagree else verdicts[row, _AGREE]) + 1
        streak = runs if disagree else 0
        raised = streak >= suspicion_streak
        agree_run = runs - streak
        verdicts[row, _DISAGREE] = streak
        verdicts[row, _AGREE] = agree_run
        verdicts[row, _CHECKED] = t
        if disagree:
            verdicts[row, _DOUBTED] = t
        verdicts[row, _SUSPECT] = 1 if raised or (was and agree_run < suspicion_streak) else 0
        if raised and not was:
            new[found] = p
            found += 1
    return found


@numba.njit(cache=True)
def _track_into(
    t: int,
    rx: np.ndarray,
    tx: np.ndarray,
    sent_gps: np.ndarray,
    step_reach: float,
    jump_tolerance: float,
    jump_streak: int,
    heard_step: np.ndarray,
    last_sent: np.ndarray,
    jump_run: np.ndarray,
    jumped: np.ndarray,
) -> None:
    """``ExogenousDetector._track_numpy`` as one loop over packets, before the silence record: a sender's
    first packet of the step judges its move since it was last heard (all its packets carry the one
    broadcast; ``heard_step`` is moved on to this step here, as the silence record would), and each
    packet from a sender whose run has reached ``jump_streak`` records the evidence for its receiver."""
    for p in range(tx.shape[0]):
        sender = tx[p]
        if heard_step[sender] != t:
            if heard_step[sender] != _NEVER:
                moved = np.hypot(sent_gps[p, 0] - last_sent[sender, 0], sent_gps[p, 1] - last_sent[sender, 1])
                reach = step_reach * (t - heard_step[sender]) + jump_tolerance
                jump_run[sender] = jump_run[sender] + 1 if moved > reach else 0
            last_sent[sender, 0], last_sent[sender, 1] = sent_gps[p, 0], sent_gps[p, 1]
            heard_step[sender] = t
        if jump_run[sender] >= jump_streak:
            jumped[rx[p], sender] = t


@numba.njit(cache=True)
def _fallen_silent_into(
    verdicts: np.ndarray,
    n_robots: int,
    t: int,
    tx: np.ndarray,
    rx: np.ndarray,
    d_signal: np.ndarray,
    gps: np.ndarray,
    step_reach: float,
    silence: int,
    silence_reach: float,
    gps_move_margin: float,
    heard_step: np.ndarray,
    last_listener: np.ndarray,
    heard_d: np.ndarray,
    listener_gps: np.ndarray,
    announced: np.ndarray,
    silent: np.ndarray,
) -> int:
    """``ExogenousDetector._fallen_silent_numpy`` as loops over packets and robots (a sender's nearest
    listener is its last packet of the smallest strength distance, as numpy's scatter in the stable order
    keeps it); the silent robots go to the front of ``silent``, and their count is returned."""
    for p in range(tx.shape[0]):
        heard_d[tx[p]] = np.inf
    for p in range(tx.shape[0]):
        sender = tx[p]
        if d_signal[p] <= heard_d[sender]:
            heard_step[sender] = t
            last_listener[sender] = rx[p]
            heard_d[sender] = d_signal[p]
            listener_gps[sender, 0], listener_gps[sender, 1] = gps[rx[p], 0], gps[rx[p], 1]
    found = 0
    for robot in range(heard_step.shape[0]):
        if heard_step[robot] != t - silence or announced[robot]:
            continue
        listener = last_listener[robot]
        drive = silence * step_reach
        moved = drive
        if verdicts[listener * n_robots + robot, _AGREE] > 0:
            moved = np.hypot(gps[listener, 0] - listener_gps[robot, 0], gps[listener, 1] - listener_gps[robot, 1])
            moved = min(moved + gps_move_margin, drive)
        if heard_d[robot] * (1.0 + SIGNAL_MARGIN) + moved <= silence_reach:
            silent[found] = robot
            found += 1
    return found


@numba.njit(cache=True)
def _check_packets_compiled(
    verdicts: np.ndarray,
    n_robots: int,
    rx: np.ndarray,
    tx: np.ndarray,
    d_signal: np.ndarray,
    sent_gps: np.ndarray,
    gps: np.ndarray,
    t: int,
    tolerance: float,
    contrast: float,
    suspicion_streak: int,
    suspicion_memory: int,
    new: np.ndarray,
    track: bool,
    step_reach: float,
    jump_tolerance: float,
    jump_streak: int,
    last_sent: np.ndarray,
    jump_run: np.ndarray,
    jumped: np.ndarray,
    silence: int,
    silence_reach: float,
    gps_move_margin: float,
    heard_step: np.ndarray,
    last_listener: np.ndarray,
    heard_d: np.ndarray,
    listener_gps: np.ndarray,
    announced: np.ndarray,
    silent: np.ndarray,
) -> tuple[int, int]:
    """:meth:`ExogenousDetector._check_packets`: the distance check, the track check when ``track``,
    then the silence record (its arguments from ``silence`` on), the first and last filling their
    buffers; returns their two counts."""
    found = _new_suspicions_into(
        verdicts, n_robots, rx, tx, d_signal, sent_gps, gps, t, tolerance, contrast, suspicion_streak,
        suspicion_memory, new,
    )
    if track:
        _track_into(t, rx, tx, sent_gps, step_reach, jump_tolerance, jump_streak, heard_step, last_sent, jump_run,
                    jumped)
    quiet = _fallen_silent_into(
        verdicts, n_robots, t, tx, rx, d_signal, gps, step_reach, silence, silence_reach, gps_move_margin,
        heard_step, last_listener, heard_d, listener_gps, announced, silent,
    )
    return found, quiet


_CONFIRMATION_RULES = {"witness": 0, "clearing": 1, "relayed": 2}
"""``DetectorConfig.confirmation`` as the kernels take it."""
_CLEARING, _RELAYED = _CONFIRMATION_RULES["clearing"], _CONFIRMATION_RULES["relayed"]


@numba.njit(inline="always")
def _agrees_at(verdicts: np.ndarray, n: int, observer: int, subject: int, since: int, streak: int) -> bool:
    """``ExogenousDetector._agrees`` of one pair, its checks counted fresh from step ``since`` on."""
    row = observer * n + subject
    return verdicts[row, _CHECKED] >= since and verdicts[row, _AGREE] >= streak


@numba.njit(inline="always")
def _doubts_at(verdicts: np.ndarray, n: int, observer: int, subject: int, since: int) -> bool:
    """``ExogenousDetector._doubts`` of one pair, its disagreements counted from step ``since`` on."""
    row = observer * n + subject
    return verdicts[row, _SUSPECT] != 0 and verdicts[row, _DOUBTED] >= since


@numba.njit(inline="always")
def _reported_at(
    report_by: np.ndarray, report_step: np.ndarray, announced: np.ndarray, holder: int, subject: int, since: int
) -> bool:
    """``ExogenousDetector._reported`` of one holder and subject, reports dated from step ``since`` on."""
    reporter = report_by[holder, subject]
    return reporter >= 0 and report_step[holder, subject] >= since and not announced[reporter]


@numba.njit(cache=True)
def _relay_reports_compiled(
    t: int,
    rx: np.ndarray,
    tx: np.ndarray,
    pairs: np.ndarray,
    rumoured: np.ndarray,
    announced: np.ndarray,
    verdicts: np.ndarray,
    n: int,
    memory: int,
    streak: int,
    suspicion_memory: int,
    report_by: np.ndarray,
    report_step: np.ndarray,
) -> None:
    """``ExogenousDetector._relay_reports`` past its first check, as loops over the trusted packets and the
    subjects, in numpy's order. Every table is read as it stood before the step's writes; where several
    writes fall on one report, the one with the latest date wins, the last of equal dates (numpy's
    ``lexsort`` then its last row per cell)."""
    subject_of = rumoured.copy()
    for k in range(pairs.shape[0]):
        subject_of[pairs[k, 1]] = True
    subjects = np.flatnonzero(subject_of & ~announced)
    if subjects.shape[0] == 0:
        return
    since_check, since_doubt = t - 1 - memory, t - 1 - suspicion_memory
    size = rx.shape[0] * subjects.shape[0]
    keys = np.empty((2, size), dtype=np.int64)
    by = np.empty(size, dtype=np.int64)
    w = 0
    for k in range(rx.shape[0]):
        receiver, sender = rx[k], tx[k]
        if not (_agrees_at(verdicts, n, receiver, sender, since_check, streak)
                and _agrees_at(verdicts, n, sender, receiver, since_check, streak)):
            continue
        for j in range(subjects.shape[0]):
            subject = subjects[j]
            own = _doubts_at(verdicts, n, sender, subject, since_doubt)
            if own:
                accuser, dated = sender, np.int64(verdicts[sender * n + subject, _DOUBTED])
            else:
                offered = _reported_at(report_by, report_step, announced, sender, subject, since_doubt)
                accuser, dated = (report_by[sender, subject] if offered else -1), report_step[sender, subject]
            newer = (
                accuser >= 0 and accuser != receiver and subject != receiver
                and dated > report_step[receiver, subject]
            )
            revoked = report_by[receiver, subject] == sender and not own
            if newer:
                rumoured[subject] = True
            if newer or revoked:
                keys[0, w] = dated if newer else _NEVER
                keys[1, w] = receiver * n + subject
                by[w] = accuser if newer else -1
                w += 1
    order = compiled.lexsort(keys[:, :w])
    for q in range(w):
        i = order[q]
        if q + 1 < w and keys[1, order[q + 1]] == keys[1, i]:
            continue
        receiver, subject = divmod(keys[1, i], n)
        report_by[receiver, subject] = by[i]
        report_step[receiver, subject] = keys[0, i]


@numba.njit(cache=True)
def _confirm_compiled(
    t: int,
    pairs: np.ndarray,
    announced: np.ndarray,
    verdicts: np.ndarray,
    n: int,
    memory: int,
    streak: int,
    suspicion_memory: int,
    inbox_header: np.ndarray,
    rx: np.ndarray,
    slot: np.ndarray,
    rule: int,
    report_by: np.ndarray,
    report_step: np.ndarray,
    confirmations: int,
    track: bool,
    track_alone: bool,
    jumped: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """``ExogenousDetector._confirm`` after the hearsay, as loops over the suspicion pairs and their
    accusers' inbox slots: the pairs still standing, and for each convicted one, in order, the accused,
    the accuser, the first confirming witness (else the reporter) and whether the accused trusts its
    accuser while its track is plausible to the accuser (a forged position). With ``track``, an accuser
    that heard the accused's implausible track needs only a witness it trusts, and with ``track_alone``
    none (the accuser is then its own witness)."""
    since_check, since_doubt = t - 1 - memory, t - 1 - suspicion_memory
    direct = np.zeros((inbox_header.shape[0], inbox_header.shape[1]), dtype=np.bool_)
    for p in range(rx.shape[0]):
        direct[rx[p], slot[p]] = True
    standing = np.empty(pairs.shape[0], dtype=np.bool_)
    for i in range(pairs.shape[0]):
        a, b = pairs[i, 0], pairs[i, 1]
        standing[i] = _doubts_at(verdicts, n, a, b, since_doubt) and not announced[a] and not announced[b]
    kept = pairs[standing]
    convicted = np.empty((kept.shape[0], 4), dtype=np.int64)
    m = 0
    for i in range(kept.shape[0]):
        a, b = kept[i, 0], kept[i, 1]
        reporter = report_by[a, b]
        support, first, counted_reporter = 0, -1, False
        tracked = track and jumped[a, b] >= since_doubt
        for c in range(inbox_header.shape[1]):
            witness = inbox_header[a, c, ORIGIN]
            if not direct[a, c] or witness == b:
                continue
            if not (_agrees_at(verdicts, n, witness, a, since_check, streak)
                    and _agrees_at(verdicts, n, a, witness, since_check, streak)):
                continue
            if rule != _CLEARING and not tracked and not _doubts_at(verdicts, n, witness, b, since_doubt):
                continue
            support += 1
            if first < 0:
                first = witness
            counted_reporter = counted_reporter or witness == reporter
        reported = rule == _RELAYED and not counted_reporter and _reported_at(
            report_by, report_step, announced, a, b, since_doubt
        )
        support += reported
        if support >= confirmations or (tracked and track_alone):
            convicted[m, 0], convicted[m, 1] = b, a
            convicted[m, 2] = first if first >= 0 else reporter if reported or not track_alone else a
            convicted[m, 3] = _agrees_at(verdicts, n, b, a, since_check, streak) and not tracked
            m += 1
    return kept, convicted[:m]


_ABS_MATCHES = compiled.ABS_FORM != "other"
"""Whether the compiled motion judgement can run: it needs numpy's complex absolute value in a form
:func:`compiled.cabs` matches."""
_HEADING, _LEFT, _RIGHT = HEADING, WHEELS.start, WHEELS.start + 1
_GPS_COLUMN, _IR_START, _IR_STOP = GPS.start, IR.start, IR.stop
_CONTACT = PAYLOAD_START
"""The motion block's column past the broadcast fields: 1 where the sender touched a neighbour that step."""


@numba.njit(cache=True)
def _fold_compiled(
    block: np.ndarray,
    cos_heading: np.ndarray,
    sin_heading: np.ndarray,
    totals: np.ndarray,
    rows: np.ndarray,
    rate_per_command: float,
    step_per_command: float,
    dt: float,
    twice_acceleration: float,
    max_turn: float,
    obstacle_ir: float,
) -> None:
    """``ExogenousDetector._fold_numpy`` as one loop over senders, writing the history ``rows`` in place;
    the cumulative sums start from each first increment and add the running totals after, as numpy's
    ``totals + cumsum`` does."""
    steps, n = block.shape[0] - 1, block.shape[1]
    increments = np.empty(_GPS_X)
    running = np.empty(_GPS_X)
    for robot in range(n):
        for k in range(steps):
            before, now = block[k, robot], block[k + 1, robot]
            turn = compiled.remainder(now[_HEADING] - before[_HEADING] + np.pi, 2.0 * np.pi) - np.pi
            rate_before = (before[_LEFT] - before[_RIGHT]) * rate_per_command
            rate = (now[_LEFT] - now[_RIGHT]) * rate_per_command
            step = (now[_LEFT] + now[_RIGHT]) * step_per_command
            spin_up = rate - rate_before
            increments[_PREDICTED_X] = step * cos_heading[k, robot]
            increments[_PREDICTED_Y] = step * sin_heading[k, robot]
            increments[_TURNED] = turn
            increments[_COMMANDED] = rate * dt
            increments[_LAG] = spin_up * spin_up / twice_acceleration
            increments[_COMPASS_MOVED] = 1.0 if turn != 0.0 else 0.0
            increments[_COMPASS_JUMPED] = 1.0 if abs(turn) > max_turn else 0.0
            touched = now[_CONTACT] > 0.0 or now[_IR_START:_IR_STOP].max() > obstacle_ir
            increments[_OBSTACLE] = 1.0 if touched else 0.0
            for row in range(_GPS_X):
                running[row] = increments[row] if k == 0 else running[row] + increments[row]
                rows[k, row, robot] = totals[row, robot] + running[row]
            rows[k, _GPS_X, robot] = now[_GPS_COLUMN]
            rows[k, _GPS_Y, robot] = now[_GPS_COLUMN + 1]


@numba.njit(inline="always")
def _as_complex(x: float, y: float) -> complex:
    """``x + 1j * y`` rounded as numpy computes it for arrays (a complex product, then a sum)."""
    times_i = compiled.cmul(complex(0.0, 1.0), complex(y, 0.0))
    return complex(x + times_i.real, 0.0 + times_i.imag)


@numba.njit(cache=True)
def _window_into(
    history: np.ndarray,
    newest: int,
    oldest: int,
    delta: np.ndarray,
    moved: np.ndarray,
    predicted: np.ndarray,
    course: np.ndarray,
) -> None:
    """The motion checks' window as ``ExogenousDetector._check_motion`` computes it in numpy: the totals'
    difference ``delta`` between two history rows, the GPS and predicted displacements as complex
    numbers, and the first times the second's conjugate (whose angle says how far off course the robot
    went), each written into the array given for it."""
    rows, n = history.shape[1], history.shape[2]
    for row in range(rows):
        for robot in range(n):
            delta[row, robot] = history[newest, row, robot] - history[oldest, row, robot]
    for robot in range(n):
        moved[robot] = _as_complex(delta[_GPS_X, robot], delta[_GPS_Y, robot])
        predicted[robot] = _as_complex(delta[_PREDICTED_X, robot], delta[_PREDICTED_Y, robot])
        course[robot] = compiled.cmul(moved[robot], predicted[robot].conjugate())


@numba.njit(cache=True)
def _fold_and_window_compiled(
    block: np.ndarray,
    cos_heading: np.ndarray,
    sin_heading: np.ndarray,
    totals: np.ndarray,
    history: np.ndarray,
    start: int,
    newest: int,
    oldest: int,
    judged: bool,
    rate_per_command: float,
    step_per_command: float,
    dt: float,
    twice_acceleration: float,
    max_turn: float,
    obstacle_ir: float,
    delta: np.ndarray,
    moved: np.ndarray,
    predicted: np.ndarray,
    course: np.ndarray,
) -> None:
    """``ExogenousDetector._fold_block`` (the history rows from ``start``, the running totals carried
    over from the last of them, and the block's last row moved to its first) and, when ``judged``,
    :func:`_window_into`."""
    rows = history[start : start + block.shape[0] - 1]
    _fold_compiled(
        block, cos_heading, sin_heading, totals, rows, rate_per_command, step_per_command, dt, twice_acceleration,
        max_turn, obstacle_ir,
    )
    totals[:, :] = rows[-1]
    block[0] = block[-1]
    if judged:
        _window_into(history, newest, oldest, delta, moved, predicted, course)


@numba.njit(cache=True)
def _judge_compiled(
    delta: np.ndarray,
    moved: np.ndarray,
    predicted: np.ndarray,
    off_course: np.ndarray,
    tx: np.ndarray,
    suspects: np.ndarray,
    announced: np.ndarray,
    confirmations: int,
    min_displacement: float,
    turn_tolerance: float,
    motor_tolerance: float,
    streak: int,
    compass_bad: np.ndarray,
    motor_bad: np.ndarray,
    failing: np.ndarray,
) -> int:
    """``ExogenousDetector._judge_numpy`` as one loop over senders: the streaks are updated in place and
    ``failing`` is filled (``np.maximum`` is ``a if a >= b else b`` for these finite values). Returns
    how many of the failing are not yet announced, so that the caller can skip the rest when none is."""
    n = announced.shape[0]
    new_convictions = 0
    listeners = np.zeros(n, dtype=np.int64)
    for p in range(tx.shape[0]):
        listeners[tx[p]] += 1
    suspected = np.zeros(n, dtype=np.bool_)
    for k in range(suspects.shape[0]):
        suspected[suspects[k]] = True
    for robot in range(n):
        turned, commanded, lag = delta[_TURNED, robot], delta[_COMMANDED, robot], delta[_LAG, robot]
        calm = (delta[_OBSTACLE, robot] == 0 and listeners[robot] >= confirmations + 1
                and not announced[robot] and not suspected[robot])
        length = compiled.cabs(moved[robot].real, moved[robot].imag)
        predicted_length = compiled.cabs(predicted[robot].real, predicted[robot].imag)
        commanded_turn = abs(commanded)
        travelling = calm and predicted_length >= min_displacement
        spin = abs(turned)
        turning = calm and (spin if spin >= commanded_turn else commanded_turn) >= turn_tolerance
        frozen = delta[_COMPASS_MOVED, robot] == 0
        jumped = calm and delta[_COMPASS_JUMPED, robot] > 0
        still = length < 0.5 * min_displacement
        told_to_turn = commanded_turn >= turn_tolerance
        compass_now = ((travelling and not still and off_course[robot]) or (turning and frozen and told_to_turn)
                       or jumped)
        short = abs(length - predicted_length) > motor_tolerance * predicted_length
        scaled = motor_tolerance * commanded_turn
        allowed = (turn_tolerance if turn_tolerance >= scaled else scaled) + lag
        mistimed = abs(turned - commanded) > allowed
        motor_now = (travelling and short) or (turning and not frozen and mistimed)
        if travelling or turning or jumped:
            compass_bad[robot] = compass_bad[robot] + 1 if compass_now else 0
            motor_bad[robot] = motor_bad[robot] + 1 if motor_now else 0
        failing[robot] = compass_bad[robot] >= streak or (motor_bad[robot] >= streak and not compass_now)
        new_convictions += failing[robot] and not announced[robot]
    return new_convictions
