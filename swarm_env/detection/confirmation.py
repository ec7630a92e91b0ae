"""The confirmation of a suspicion by a third robot, first hand or relayed (thesis 5.2, 9.2), as compiled
kernels: :class:`~swarm_env.detection.exogenous.ExogenousDetector`'s ``_confirm`` and
``_relay_reports`` are their numpy references, equal bit for bit.
"""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np

from swarm_env import compiled
from swarm_env.detection import tables
from swarm_env.radio import ORIGIN

CONFIRMATION_RULES = {"witness": 0, "clearing": 1, "relayed": 2}
"""``DetectorConfig.confirmation`` as the kernels take it."""
_CLEARING, _RELAYED = CONFIRMATION_RULES["clearing"], CONFIRMATION_RULES["relayed"]


class Trust(NamedTuple):
    """What the trust and doubt tests read: the per-pair verdict table (row ``observer * n + subject``),
    ``n``, and, in steps, how far back a check counts (``memory``) and a disagreement
    (``suspicion_memory``), with the agreements in a row that make trust (``streak``)."""

    verdicts: np.ndarray
    n: int
    memory: int
    streak: int
    suspicion_memory: int


class Reports(NamedTuple):
    """The hearsay each robot holds: ``report_by[i, b]``, a robot other than i that i heard doubts b (-1:
    none), and ``report_step[i, b]``, the step of that robot's last disagreement with b."""

    report_by: np.ndarray
    report_step: np.ndarray


class Rule(NamedTuple):
    """How a suspicion is confirmed: ``DetectorConfig.confirmation`` (as :data:`CONFIRMATION_RULES`
    numbers it), ``confirmations``, ``track_check`` and ``track_alone``."""

    rule: int
    confirmations: int
    track: bool
    track_alone: bool


@numba.njit(inline="always")
def agrees_at(verdicts: np.ndarray, n: int, observer: int, subject: int, since: int, streak: int) -> bool:
    """``ExogenousDetector._agrees`` of one pair, its checks counted fresh from step ``since`` on."""
    row = observer * n + subject
    return verdicts[row, tables.CHECKED] >= since and verdicts[row, tables.AGREE] >= streak


@numba.njit(inline="always")
def doubts_at(verdicts: np.ndarray, n: int, observer: int, subject: int, since: int) -> bool:
    """``ExogenousDetector._doubts`` of one pair, its disagreements counted from step ``since`` on."""
    row = observer * n + subject
    return verdicts[row, tables.SUSPECT] != 0 and verdicts[row, tables.DOUBTED] >= since


@numba.njit(inline="always")
def reported_at(
    report_by: np.ndarray, report_step: np.ndarray, announced: np.ndarray, holder: int, subject: int, since: int
) -> bool:
    """``ExogenousDetector._reported`` of one holder and subject, reports dated from step ``since`` on."""
    reporter = report_by[holder, subject]
    return reporter >= 0 and report_step[holder, subject] >= since and not announced[reporter]


@numba.njit(cache=True)
def relay_reports_compiled(
    t: int, packets: tuple, pairs: np.ndarray, rumoured: np.ndarray, announced: np.ndarray, trust: tuple,
    reports: tuple,
) -> None:
    """``ExogenousDetector._relay_reports`` past its first check, as loops over the trusted packets and the
    subjects, in numpy's order. Every table is read as it stood before the step's writes; where several
    writes fall on one report, the one with the latest date wins, the last of equal dates (numpy's
    ``lexsort`` then its last row per cell). ``packets``, ``trust`` and ``reports`` are a
    :class:`~swarm_env.detection.distance.Packets`, a :class:`Trust` and :class:`Reports` as plain tuples."""
    rx, _, tx, _, _ = packets
    verdicts, n, memory, streak, suspicion_memory = trust
    report_by, report_step = reports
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
        if not (agrees_at(verdicts, n, receiver, sender, since_check, streak)
                and agrees_at(verdicts, n, sender, receiver, since_check, streak)):
            continue
        for j in range(subjects.shape[0]):
            subject = subjects[j]
            own = doubts_at(verdicts, n, sender, subject, since_doubt)
            if own:
                accuser, dated = sender, np.int64(verdicts[sender * n + subject, tables.DOUBTED])
            else:
                offered = reported_at(report_by, report_step, announced, sender, subject, since_doubt)
                accuser, dated = (report_by[sender, subject] if offered else -1), report_step[sender, subject]
            newer = (
                accuser >= 0 and accuser != receiver and subject != receiver
                and dated > report_step[receiver, subject]
            )
            revoked = report_by[receiver, subject] == sender and not own
            if newer:
                rumoured[subject] = True
            if newer or revoked:
                keys[0, w] = dated if newer else tables.NEVER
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
def confirm_compiled(
    t: int, pairs: np.ndarray, announced: np.ndarray, trust: tuple, reports: tuple, inbox_header: np.ndarray,
    packets: tuple, rule: tuple, jumped: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """``ExogenousDetector._confirm`` after the hearsay, as loops over the suspicion pairs and their
    accusers' inbox slots: the pairs still standing, and for each convicted one, in order, the accused,
    the accuser, the first confirming witness (else the reporter) and whether the accused trusts its
    accuser while its track is plausible to the accuser (a forged position). With ``track``, an accuser
    that heard the accused's implausible track needs only a witness it trusts, and with ``track_alone``
    none (the accuser is then its own witness). ``trust``, ``reports``, ``packets`` and ``rule`` are a
    :class:`Trust`, :class:`Reports`, a :class:`~swarm_env.detection.distance.Packets` and a
    :class:`Rule` as plain tuples."""
    verdicts, n, memory, streak, suspicion_memory = trust
    report_by, report_step = reports
    rx, slot, _, _, _ = packets
    rule_number, confirmations, track, track_alone = rule
    since_check, since_doubt = t - 1 - memory, t - 1 - suspicion_memory
    direct = np.zeros((inbox_header.shape[0], inbox_header.shape[1]), dtype=np.bool_)
    for p in range(rx.shape[0]):
        direct[rx[p], slot[p]] = True
    standing = np.empty(pairs.shape[0], dtype=np.bool_)
    for i in range(pairs.shape[0]):
        a, b = pairs[i, 0], pairs[i, 1]
        standing[i] = doubts_at(verdicts, n, a, b, since_doubt) and not announced[a] and not announced[b]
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
            if not (agrees_at(verdicts, n, witness, a, since_check, streak)
                    and agrees_at(verdicts, n, a, witness, since_check, streak)):
                continue
            if rule_number != _CLEARING and not tracked and not doubts_at(verdicts, n, witness, b, since_doubt):
                continue
            support += 1
            if first < 0:
                first = witness
            counted_reporter = counted_reporter or witness == reporter
        reported = rule_number == _RELAYED and not counted_reporter and reported_at(
            report_by, report_step, announced, a, b, since_doubt
        )
        support += reported
        if support >= confirmations or (tracked and track_alone):
            convicted[m, 0], convicted[m, 1] = b, a
            convicted[m, 2] = first if first >= 0 else reporter if reported or not track_alone else a
            convicted[m, 3] = agrees_at(verdicts, n, b, a, since_check, streak) and not tracked
            m += 1
    return kept, convicted[:m]

