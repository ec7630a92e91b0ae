"""The compass and motor checks over each sender's broadcast stream, as compiled kernels:
:class:`~swarm_env.detection.exogenous.ExogenousDetector`'s ``_fold_numpy``, ``_fold_block`` and
``_judge_numpy`` are their numpy references, equal bit for bit.
"""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np

from swarm_env import compiled
from swarm_env.detection import tables
from swarm_env.radio import GPS, HEADING, IR, PAYLOAD_START, WHEELS

ABS_MATCHES = compiled.ABS_FORM != "other"
"""Whether the compiled motion judgement can run: it needs numpy's complex absolute value in a form
:func:`compiled.cabs` matches."""
_HEADING, _LEFT, _RIGHT = HEADING, WHEELS.start, WHEELS.start + 1
_GPS_COLUMN, _IR_START, _IR_STOP = GPS.start, IR.start, IR.stop
CONTACT = PAYLOAD_START
"""The motion block's column past the broadcast fields: 1 where the sender touched a neighbour that step."""


class MotionLimits(NamedTuple):
    """What the fold needs of the robot and the config: turn rate and step per unit of wheel command,
    the step length, twice the wheels' angular acceleration, the largest turn a step allows, and
    ``DetectorConfig.obstacle_ir``."""

    rate_per_command: float
    step_per_command: float
    dt: float
    twice_acceleration: float
    max_turn: float
    obstacle_ir: float


class Window(NamedTuple):
    """The motion window's buffers, filled in place: the totals' difference, and the GPS displacement,
    the predicted one and the first times the second's conjugate, as complex numbers."""

    delta: np.ndarray
    moved: np.ndarray
    predicted: np.ndarray
    course: np.ndarray


@numba.njit(cache=True)
def fold_compiled(
    block: np.ndarray, cos_heading: np.ndarray, sin_heading: np.ndarray, totals: np.ndarray, rows: np.ndarray,
    limits: tuple,
) -> None:
    """``ExogenousDetector._fold_numpy`` as one loop over senders, writing the history ``rows`` in place;
    the cumulative sums start from each first increment and add the running totals after, as numpy's
    ``totals + cumsum`` does. ``limits`` is a :class:`MotionLimits` as a plain tuple."""
    rate_per_command, step_per_command, dt, twice_acceleration, max_turn, obstacle_ir = limits
    steps, n = block.shape[0] - 1, block.shape[1]
    increments = np.empty(tables.GPS_X)
    running = np.empty(tables.GPS_X)
    for robot in range(n):
        for k in range(steps):
            before, now = block[k, robot], block[k + 1, robot]
            turn = compiled.remainder(now[_HEADING] - before[_HEADING] + np.pi, 2.0 * np.pi) - np.pi
            rate_before = (before[_LEFT] - before[_RIGHT]) * rate_per_command
            rate = (now[_LEFT] - now[_RIGHT]) * rate_per_command
            step = (now[_LEFT] + now[_RIGHT]) * step_per_command
            spin_up = rate - rate_before
            increments[tables.PREDICTED_X] = step * cos_heading[k, robot]
            increments[tables.PREDICTED_Y] = step * sin_heading[k, robot]
            increments[tables.TURNED] = turn
            increments[tables.COMMANDED] = rate * dt
            increments[tables.LAG] = spin_up * spin_up / twice_acceleration
            increments[tables.COMPASS_MOVED] = 1.0 if turn != 0.0 else 0.0
            increments[tables.COMPASS_JUMPED] = 1.0 if abs(turn) > max_turn else 0.0
            touched = now[CONTACT] > 0.0 or now[_IR_START:_IR_STOP].max() > obstacle_ir
            increments[tables.OBSTACLE] = 1.0 if touched else 0.0
            for row in range(tables.GPS_X):
                running[row] = increments[row] if k == 0 else running[row] + increments[row]
                rows[k, row, robot] = totals[row, robot] + running[row]
            rows[k, tables.GPS_X, robot] = now[_GPS_COLUMN]
            rows[k, tables.GPS_Y, robot] = now[_GPS_COLUMN + 1]


@numba.njit(inline="always")
def as_complex(x: float, y: float) -> complex:
    """``x + 1j * y`` rounded as numpy computes it for arrays (a complex product, then a sum)."""
    times_i = compiled.cmul(complex(0.0, 1.0), complex(y, 0.0))
    return complex(x + times_i.real, 0.0 + times_i.imag)


@numba.njit(cache=True)
def window_into(history: np.ndarray, newest: int, oldest: int, window: tuple) -> None:
    """The motion checks' window as ``ExogenousDetector._check_motion`` computes it in numpy: the totals'
    difference ``delta`` between two history rows, the GPS and predicted displacements as complex
    numbers, and the first times the second's conjugate (whose angle says how far off course the robot
    went), each written into its buffer of ``window`` (a :class:`Window` as a plain tuple)."""
    delta, moved, predicted, course = window
    rows, n = history.shape[1], history.shape[2]
    for row in range(rows):
        for robot in range(n):
            delta[row, robot] = history[newest, row, robot] - history[oldest, row, robot]
    for robot in range(n):
        moved[robot] = as_complex(delta[tables.GPS_X, robot], delta[tables.GPS_Y, robot])
        predicted[robot] = as_complex(delta[tables.PREDICTED_X, robot], delta[tables.PREDICTED_Y, robot])
        course[robot] = compiled.cmul(moved[robot], predicted[robot].conjugate())


@numba.njit(cache=True)
def fold_and_window_compiled(
    block: np.ndarray, cos_heading: np.ndarray, sin_heading: np.ndarray, totals: np.ndarray, history: np.ndarray,
    start: int, newest: int, oldest: int, judged: bool, limits: tuple, window: tuple,
) -> None:
    """``ExogenousDetector._fold_block`` (the history rows from ``start``, the running totals carried
    over from the last of them, and the block's last row moved to its first) and, when ``judged``,
    :func:`window_into`."""
    rows = history[start : start + block.shape[0] - 1]
    fold_compiled(block, cos_heading, sin_heading, totals, rows, limits)
    totals[:, :] = rows[-1]
    block[0] = block[-1]
    if judged:
        window_into(history, newest, oldest, window)


@numba.njit(cache=True)
def judge_compiled(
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
        turned, commanded, lag = delta[tables.TURNED, robot], delta[tables.COMMANDED, robot], delta[tables.LAG, robot]
        calm = (delta[tables.OBSTACLE, robot] == 0 and listeners[robot] >= confirmations + 1
                and not announced[robot] and not suspected[robot])
        length = compiled.cabs(moved[robot].real, moved[robot].imag)
        predicted_length = compiled.cabs(predicted[robot].real, predicted[robot].imag)
        commanded_turn = abs(commanded)
        travelling = calm and predicted_length >= min_displacement
        spin = abs(turned)
        turning = calm and (spin if spin >= commanded_turn else commanded_turn) >= turn_tolerance
        frozen = delta[tables.COMPASS_MOVED, robot] == 0
        jumped = calm and delta[tables.COMPASS_JUMPED, robot] > 0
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
