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
checks' fold and judgement run as compiled kernels (``distance``, ``confirmation`` and ``motion`` in
this package), equal bit for bit to this class's numpy methods; the motion checks' ``cos``, ``sin``
and ``angle`` stay in numpy, whose rounding of them depends on the CPU.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from swarm_env import compiled
from swarm_env.config import ScenarioConfig
from swarm_env.detection import confirmation, distance, motion, tables
from swarm_env.detection.base import Event
from swarm_env.detection.distance import SIGNAL_MARGIN, Packets
from swarm_env.errors import ConfigError
from swarm_env.radio import GPS, HEADING, HOPS, IR, ORIGIN, PAYLOAD_START, RX, WHEELS

if TYPE_CHECKING:
    from swarm_env.views import SwarmView

COMPASS_JUMP = 1.5
"""A compass reading that turns this many times faster in one step than the wheels can turn the robot
(both at full speed, opposite ways) has jumped: a compass fault, not a motion."""
MOTION_EVERY = 4
"""The motion checks slide their window every step but judge it every this many steps (windows a step
apart share almost all their data)."""
GPS_MOVE_SIGMAS = 5.0
"""A GPS displacement between two healthy fixes errs by more than this many times ``sqrt(2) * gps_sigma``
with odds of about 4e-6 (a Rayleigh tail), the margin the silence check adds to a listener's own move."""
JITTER_FACTOR = 4.0
"""How many times a healthy GPS track's mean squared second difference a window's must exceed to count
as jitter: averaged over a window's 31 steps, a healthy track's stays well below it."""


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
        self._distance_limits = tuple(distance.DistanceLimits(
            config.tolerance, config.contrast, config.suspicion_streak, self.suspicion_memory))
        self._track_limits = tuple(distance.TrackLimits(self.step_reach, config.jump_tolerance, config.jump_streak))
        self._silence_limits = tuple(distance.SilenceLimits(
            self.step_reach, self.silence, self.silence_reach, self.gps_move_margin))
        self._rule = tuple(confirmation.Rule(
            confirmation.CONFIRMATION_RULES[config.confirmation], config.confirmations, config.track_check,
            config.track_alone))
        self._motion_limits = tuple(motion.MotionLimits(
            max_speed / axle, 0.5 * max_speed * dt, dt, 2.0 * self._angular_acceleration, self._max_turn,
            config.obstacle_ir))
        """The kernels' settings, as the plain tuples they take (``distance``, ``confirmation``, ``motion``)."""

    def reset(self, n_robots: int) -> None:
        n = n_robots
        self.n_robots = n
        self._verdicts = np.zeros((n * n, len(tables.VERDICT)), dtype=np.int32)
        self._verdicts[:, [tables.CHECKED, tables.DOUBTED]] = tables.NEVER
        self.disagree, self.agree, self.checked, self.doubted, self.suspects = (
            self._verdicts[:, column].reshape(n, n) for column in tables.VERDICT
        )
        self.pairs = np.zeros((0, 2), dtype=np.intp)
        self.announced = np.zeros(n, dtype=bool)
        self.announcer = np.full(n, -1, dtype=np.intp)
        self.heard_step = np.full(n, tables.NEVER, dtype=np.int64)
        self.last_listener = np.full(n, -1, dtype=np.intp)
        """Each robot's nearest listener the last step it was heard (the silence check)..."""
        self.heard_d = np.full(n, np.inf)
        """... the strength distance that listener read ..."""
        self.listener_gps = np.zeros((n, 2))
        """... and the listener's own GPS reading then."""
        self._new = np.empty(0, dtype=np.int64)
        self._direct = distance.direct_buffers(0)
        self._silent = np.empty(n, dtype=np.int64)
        self._block: np.ndarray | None = None
        self._totals = np.zeros((len(tables.TOTALS), n))
        self._history = np.zeros((self._history_length, len(tables.TOTALS), n))
        self._delta = np.empty((len(tables.TOTALS), n))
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
        self.report_step = np.full((n, n), tables.NEVER, dtype=np.int64)
        """The step of that robot's last disagreement with b, which dates the report."""
        self.rumoured = np.zeros(n, dtype=bool)
        """Robots some report has been about, until they are announced (hearsay is only about robots
        under suspicion, so an announced robot is never a subject again)."""
        self.last_sent = np.zeros((n, 2))
        """The position each robot last broadcast in a packet heard directly (heard at ``heard_step``)."""
        self.jump_run = np.zeros(n, dtype=np.int64)
        """How many of each robot's last heard broadcasts in a row moved implausibly far (the track check)."""
        self.jumped = np.full((n, n), tables.NEVER, dtype=np.int32)
        """``jumped[i, b]``: the last step i heard b while b's track was implausible."""
        self._trust = tuple(confirmation.Trust(
            self._verdicts, n, self.memory, self.config.suspicion_streak, self.suspicion_memory))
        self._reports = tuple(confirmation.Reports(self.report_by, self.report_step))
        self._track_record = tuple(distance.TrackRecord(self.last_sent, self.jump_run, self.jumped))
        self._silence_record = tuple(distance.SilenceRecord(
            self.heard_step, self.last_listener, self.heard_d, self.listener_gps))
        self._window = tuple(motion.Window(self._delta, self._moved, self._predicted, self._course))
        """The arrays above that the kernels write, grouped as their records take them (plain tuples)."""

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
                self._direct = distance.direct_buffers(2 * len(header))
            rx, kept_slot, tx, kept_d_signal, sent_gps = self._direct
            m = distance.direct_compiled(header, body, slot, d_signal, self.announced, *self._direct)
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
        """:meth:`_confirm` after the hearsay, through :func:`confirmation.confirm_compiled`: it keeps the standing
        pairs and finds the convicted ones; the announcements are made here, in the same order."""
        self.pairs, convicted = confirmation.confirm_compiled(
            t, self.pairs, self.announced, self._trust, self._reports, inbox.header, tuple(packets), self._rule,
            self.jumped,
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
            confirmation.relay_reports_compiled(
                t, tuple(packets), self.pairs, self.rumoured, self.announced, self._trust, self._reports,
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
        step = np.where(newer, dated, tables.NEVER)[write]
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
        n_new, n_silent = distance.check_packets_compiled(
            self._verdicts, self.n_robots, tuple(packets), gps, t, self._distance_limits, self._new,
            self.config.track_check, self._track_limits, self._track_record, self._silence_limits,
            self._silence_record, self.announced, self._silent,
        )
        return self._new[:n_new], self._silent[:n_silent]

    def _track_numpy(self, t: int, packets: Packets) -> None:
        """The track check (the numpy reference of :func:`distance.track_into`): each sender heard this step moved
        its broadcast position plausibly since it was last heard (``heard_step``, which the silence record
        then moves on to this step), or not; while its run of implausible moves reaches ``jump_streak``,
        every robot hearing it records the evidence."""
        cfg = self.config
        senders, first = np.unique(packets.tx, return_index=True)
        sent = packets.sent_gps[first]
        heard_before = self.heard_step[senders] != tables.NEVER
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
        was = (verdict[:, tables.SUSPECT] != 0) & (verdict[:, tables.DOUBTED] >= t - 1 - self.suspicion_memory)
        runs = np.where(disagree, verdict[:, tables.DISAGREE], verdict[:, tables.AGREE]) + 1
        streak = runs * disagree
        raised = streak >= cfg.suspicion_streak
        agree_run = runs - streak
        verdict[:, tables.DISAGREE] = streak
        verdict[:, tables.AGREE] = agree_run
        verdict[:, tables.CHECKED] = t
        verdict[disagree, tables.DOUBTED] = t
        verdict[:, tables.SUSPECT] = raised | (was & (agree_run < cfg.suspicion_streak))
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
        row[:, motion.CONTACT] = self._touching(packets)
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
            moved = delta[tables.GPS_X] + 1j * delta[tables.GPS_Y]
            predicted = delta[tables.PREDICTED_X] + 1j * delta[tables.PREDICTED_Y]
            course = moved * np.conj(predicted)
        off_course = np.abs(np.angle(course)) > self.config.heading_tolerance
        if compiled.ENABLED and motion.ABS_MATCHES:
            failing = self._failing
            cfg = self.config
            if not motion.judge_compiled(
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
        who fails (the numpy reference of :func:`motion.judge_compiled`)."""
        cfg = self.config
        listeners = np.bincount(tx, minlength=self.n_robots)
        turned, commanded, lag = delta[tables.TURNED], delta[tables.COMMANDED], delta[tables.LAG]
        suspected = np.zeros(self.n_robots, dtype=bool)
        suspected[self.pairs[:, 1]] = True
        # 9.2: the compass is judged against a navigation device that has been validated, so a sender
        # whose distance checks are in doubt (a GPS fault, or a forged position) is not judged here.
        calm = (delta[tables.OBSTACLE] == 0) & (listeners >= cfg.confirmations + 1) & ~self.announced & ~suspected
        length, predicted_length, commanded_turn = np.abs(moved), np.abs(predicted), np.abs(commanded)
        travelling = calm & (predicted_length >= cfg.min_displacement)
        turning = calm & (np.maximum(np.abs(turned), commanded_turn) >= cfg.turn_tolerance)
        frozen = delta[tables.COMPASS_MOVED] == 0
        jumped = calm & (delta[tables.COMPASS_JUMPED] > 0)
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
        motion.fold_and_window_compiled(
            self._block, np.cos(compass), np.sin(compass), self._totals, self._history,
            (self._filled - MOTION_EVERY) % self._history_length, newest, oldest, judged, self._motion_limits,
            self._window,
        )

    def _fold_numpy(self, block: np.ndarray) -> np.ndarray:
        """The history rows of one block, (MOTION_EVERY, len(tables.TOTALS), N): the numpy reference of
        :func:`motion.fold_compiled`."""
        compass = block[:, :, HEADING]
        turn = np.remainder(compass[1:] - compass[:-1] + np.pi, 2.0 * np.pi) - np.pi
        left, right = block[:, :, WHEELS.start], block[:, :, WHEELS.start + 1]
        turn_rate = (left - right) * (self.max_speed / self.axle)
        step = (left[1:] + right[1:]) * (0.5 * self.max_speed * self.dt)
        increments = np.empty((MOTION_EVERY, len(tables.TOTALS), self.n_robots))
        increments[:, tables.PREDICTED_X] = step * np.cos(compass[1:])
        increments[:, tables.PREDICTED_Y] = step * np.sin(compass[1:])
        increments[:, tables.TURNED] = turn
        increments[:, tables.COMMANDED] = turn_rate[1:] * self.dt
        increments[:, tables.LAG] = (turn_rate[1:] - turn_rate[:-1]) ** 2 / (2.0 * self._angular_acceleration)
        increments[:, tables.COMPASS_MOVED] = turn != 0.0
        increments[:, tables.COMPASS_JUMPED] = np.abs(turn) > self._max_turn
        seen = block[1:, :, IR].max(axis=2) > self.config.obstacle_ir
        increments[:, tables.OBSTACLE] = seen | (block[1:, :, motion.CONTACT] > 0)
        increments[:, tables.GPS_X:] = 0.0
        totals = self._totals + np.cumsum(increments, axis=0)
        totals[:, tables.GPS_X:] = block[1:, :, GPS].transpose(0, 2, 1)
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
        :func:`distance.fallen_silent_into`)."""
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
