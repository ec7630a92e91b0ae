"""The distance check (eq. 5.1 against eq. 5.2), the track check and the silence check, as compiled
kernels: :class:`~swarm_env.detection.exogenous.ExogenousDetector`'s ``_direct_packets``,
``_new_suspicions_numpy``, ``_track_numpy`` and ``_fallen_silent_numpy`` are their numpy references,
equal bit for bit.
"""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np

from swarm_env.detection import tables
from swarm_env.radio import GPS, HOPS, ORIGIN, RX

SIGNAL_MARGIN = 0.1
"""Relative allowance for the error of a signal-strength distance."""


class Packets(NamedTuple):
    """This step's direct packets from robots not announced: receiver, inbox slot, sender, signal
    distance, and the position the sender broadcast."""

    rx: np.ndarray
    slot: np.ndarray
    tx: np.ndarray
    d_signal: np.ndarray
    sent_gps: np.ndarray



class DistanceLimits(NamedTuple):
    """The distance check's settings: ``DetectorConfig.tolerance``, ``contrast`` and
    ``suspicion_streak``, and ``suspicion_memory`` in steps."""

    tolerance: float
    contrast: float
    suspicion_streak: int
    suspicion_memory: int


class TrackLimits(NamedTuple):
    """The track check's settings: the farthest a robot drives in a step, and
    ``DetectorConfig.jump_tolerance`` and ``jump_streak``."""

    step_reach: float
    jump_tolerance: float
    jump_streak: int


class TrackRecord(NamedTuple):
    """The track check's state: each robot's last position heard directly, its run of implausible moves,
    and ``jumped[i, b]``, the last step i heard b while b's track was implausible."""

    last_sent: np.ndarray
    jump_run: np.ndarray
    jumped: np.ndarray


class SilenceLimits(NamedTuple):
    """The silence check's settings: the farthest a robot drives in a step, ``silence`` in steps, the
    range less what a silent robot drives in that time, and the margin of a listener's own GPS move."""

    step_reach: float
    silence: int
    silence_reach: float
    gps_move_margin: float


class SilenceRecord(NamedTuple):
    """The silence check's state: the step each robot was last heard, its nearest listener then, the
    strength distance that listener read, and the listener's own GPS reading."""

    heard_step: np.ndarray
    last_listener: np.ndarray
    heard_d: np.ndarray
    listener_gps: np.ndarray


@numba.njit(cache=True)
def direct_compiled(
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


def direct_buffers(size: int) -> tuple[np.ndarray, ...]:
    """Buffers for :func:`direct_compiled`: receiver, slot, sender, signal distance, sent position."""
    ints = (np.empty(size, dtype=np.int64) for _ in range(3))
    return (*ints, np.empty(size), np.empty((size, 2)))


@numba.njit(cache=True)
def new_suspicions_into(
    verdicts: np.ndarray, n_robots: int, packets: tuple, gps: np.ndarray, t: int, limits: tuple, new: np.ndarray,
) -> int:
    """``ExogenousDetector._new_suspicions_numpy`` as loops over packets (each pair appears at most
    once a step, so updating in place matches numpy's gather, update and scatter), ``packets`` a
    :class:`Packets` and ``limits`` a :class:`DistanceLimits` as plain tuples; the packets whose
    pair became suspicious go to the front of ``new``, and their count is returned.

    The distance checks run first, then the verdict updates in a loop of their own: with some 2,000
    packets a step in a 1,000-robot swarm, each update reads a row of a table too large to stay in
    cache, and a short loop lets the processor wait for many of those rows at once."""
    rx, _, tx, d_signal, sent_gps = packets
    tolerance, contrast, suspicion_streak, suspicion_memory = limits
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
        was = verdicts[row, tables.SUSPECT] != 0 and verdicts[row, tables.DOUBTED] >= t - 1 - suspicion_memory
        runs = (verdicts[row, tables.DISAGREE] if disagree else verdicts[row, tables.AGREE]) + 1
        streak = runs if disagree else 0
        raised = streak >= suspicion_streak
        agree_run = runs - streak
        verdicts[row, tables.DISAGREE] = streak
        verdicts[row, tables.AGREE] = agree_run
        verdicts[row, tables.CHECKED] = t
        if disagree:
            verdicts[row, tables.DOUBTED] = t
        verdicts[row, tables.SUSPECT] = 1 if raised or (was and agree_run < suspicion_streak) else 0
        if raised and not was:
            new[found] = p
            found += 1
    return found


@numba.njit(cache=True)
def track_into(t: int, packets: tuple, limits: tuple, record: tuple, heard_step: np.ndarray) -> None:
    """``ExogenousDetector._track_numpy`` as one loop over packets, before the silence record: a sender's
    first packet of the step judges its move since it was last heard (all its packets carry the one
    broadcast; ``heard_step`` is moved on to this step here, as the silence record would), and each
    packet from a sender whose run has reached ``jump_streak`` records the evidence for its receiver.
    ``limits`` is a :class:`TrackLimits` and ``record`` a :class:`TrackRecord`, as plain tuples;
    ``heard_step`` is the silence record's."""
    rx, _, tx, _, sent_gps = packets
    step_reach, jump_tolerance, jump_streak = limits
    last_sent, jump_run, jumped = record
    for p in range(tx.shape[0]):
        sender = tx[p]
        if heard_step[sender] != t:
            if heard_step[sender] != tables.NEVER:
                moved = np.hypot(sent_gps[p, 0] - last_sent[sender, 0], sent_gps[p, 1] - last_sent[sender, 1])
                reach = step_reach * (t - heard_step[sender]) + jump_tolerance
                jump_run[sender] = jump_run[sender] + 1 if moved > reach else 0
            last_sent[sender, 0], last_sent[sender, 1] = sent_gps[p, 0], sent_gps[p, 1]
            heard_step[sender] = t
        if jump_run[sender] >= jump_streak:
            jumped[rx[p], sender] = t


@numba.njit(cache=True)
def fallen_silent_into(
    verdicts: np.ndarray, n_robots: int, t: int, packets: tuple, gps: np.ndarray, limits: tuple, record: tuple,
    announced: np.ndarray, silent: np.ndarray,
) -> int:
    """``ExogenousDetector._fallen_silent_numpy`` as loops over packets and robots (a sender's nearest
    listener is its last packet of the smallest strength distance, as numpy's scatter in the stable order
    keeps it), ``limits`` a :class:`SilenceLimits` and ``record`` a :class:`SilenceRecord` as plain tuples;
    the silent robots go to the front of ``silent``, and their count is returned."""
    rx, _, tx, d_signal, _ = packets
    step_reach, silence, silence_reach, gps_move_margin = limits
    heard_step, last_listener, heard_d, listener_gps = record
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
        if verdicts[listener * n_robots + robot, tables.AGREE] > 0:
            moved = np.hypot(gps[listener, 0] - listener_gps[robot, 0], gps[listener, 1] - listener_gps[robot, 1])
            moved = min(moved + gps_move_margin, drive)
        if heard_d[robot] * (1.0 + SIGNAL_MARGIN) + moved <= silence_reach:
            silent[found] = robot
            found += 1
    return found


@numba.njit(cache=True)
def check_packets_compiled(
    verdicts: np.ndarray, n_robots: int, packets: tuple, gps: np.ndarray, t: int, distance_limits: tuple,
    new: np.ndarray, track: bool, track_limits: tuple, track_record: tuple, silence_limits: tuple,
    silence_record: tuple, announced: np.ndarray, silent: np.ndarray,
) -> tuple[int, int]:
    """:meth:`ExogenousDetector._check_packets`: the distance check, the track check when ``track``,
    then the silence record, the first and last filling their buffers; returns their two counts."""
    found = new_suspicions_into(verdicts, n_robots, packets, gps, t, distance_limits, new)
    if track:
        track_into(t, packets, track_limits, track_record, silence_record[0])
    quiet = fallen_silent_into(verdicts, n_robots, t, packets, gps, silence_limits, silence_record, announced, silent)
    return found, quiet
