"""Wheel commands to body motion (differential drive).

A command of 1 drives a wheel forward at the e-puck's top speed (13 cm/s,
1000 e-puck units). The forward speed is the mean wheel speed and the turn
rate ``(v_left - v_right) / axle`` (positive turns right, as headings do in
swarm_env's frame, see ``epuck``). :func:`body_motion` and the check of the
commands run as compiled kernels equal to their numpy references
(``swarm_env/compiled.py``).
"""

from __future__ import annotations

import numba
import numpy as np

from swarm_env import compiled
from swarm_env.errors import ConfigError


def check_commands(actions: np.ndarray, n_robots: int) -> np.ndarray:
    """Return ``actions`` as float (N, 2), or raise naming the first bad entry."""
    commands = np.asarray(actions, dtype=float)
    if commands.shape != (n_robots, 2):
        raise ConfigError("actions.shape", commands.shape, f"({n_robots}, 2): left and right wheel per robot")
    bad = _first_bad_compiled(commands) if compiled.ENABLED else first_bad_numpy(commands)
    if bad >= 0:
        robot, wheel = divmod(bad, 2)
        raise ConfigError(f"actions[{robot}, {wheel}]", float(commands[robot, wheel]), "a wheel command in [-1, 1]")
    return commands


def first_bad_numpy(commands: np.ndarray) -> int:
    """The flat index of the first command (row by row) outside [-1, 1] or NaN, or -1 when all are good."""
    bad = ~(np.abs(commands) <= 1.0)
    return int(np.flatnonzero(bad)[0]) if np.count_nonzero(bad) else -1


@numba.njit(cache=True)
def _first_bad_compiled(commands: np.ndarray) -> int:
    """:func:`first_bad_numpy` as one loop, stopping at the first bad command."""
    for i in range(commands.shape[0]):
        for wheel in range(2):
            if not abs(commands[i, wheel]) <= 1.0:
                return 2 * i + wheel
    return -1


def body_motion(commands: np.ndarray, max_speed: float, axle: float) -> tuple[np.ndarray, np.ndarray]:
    """Forward speed (m/s) and turn rate (rad/s) for wheel commands (N, 2)."""
    if compiled.ENABLED:
        return _body_motion_compiled(commands, float(max_speed), float(axle))
    return body_motion_numpy(commands, max_speed, axle)


def body_motion_numpy(commands: np.ndarray, max_speed: float, axle: float) -> tuple[np.ndarray, np.ndarray]:
    """The numpy reference of :func:`body_motion`."""
    wheel = commands * max_speed
    speed = 0.5 * (wheel[:, 0] + wheel[:, 1])
    turn_rate = (wheel[:, 0] - wheel[:, 1]) / axle
    return speed, turn_rate


@numba.njit(cache=True)
def _body_motion_compiled(commands: np.ndarray, max_speed: float, axle: float) -> tuple[np.ndarray, np.ndarray]:
    """:func:`body_motion_numpy` as one loop over robots."""
    n = commands.shape[0]
    speed, turn_rate = np.empty(n), np.empty(n)
    for i in range(n):
        left, right = commands[i, 0] * max_speed, commands[i, 1] * max_speed
        speed[i] = 0.5 * (left + right)
        turn_rate[i] = (left - right) / axle
    return speed, turn_rate
