"""Wheel commands to body motion (differential drive).

A command of 1 drives a wheel forward at the e-puck's top speed (13 cm/s,
1000 e-puck units). The forward speed is the mean wheel speed and the turn
rate ``(v_left - v_right) / axle`` (positive turns right, as headings do in
swarm_env's frame, see ``epuck``). :func:`body_motion` and the check of the
commands run as compiled kernels equal to their numpy references
(``swarm_env/compiled.py``).
"""

from __future__ import annotations

from typing import NoReturn

import numba
import numpy as np

from swarm_env import compiled
from swarm_env.errors import ActionError

REAL_KINDS = "fiu"
"""numpy dtype kinds taken as numbers: floats and integers (not bools, complex numbers, strings or objects)."""


def real_array(name: str, values: object, shape: tuple[int, ...], allowed: str) -> np.ndarray:
    """``values`` as a float array of ``shape``, or an :class:`ActionError` naming ``name``: no scalar or
    short row is broadcast, and no complex number, string, bool or object converted."""
    array = np.asarray(values)
    if array.dtype.kind not in REAL_KINDS:
        raise ActionError(f"{name}.dtype", str(array.dtype), f"real numbers (float or int): {allowed}")
    if array.shape != shape:
        raise ActionError(f"{name}.shape", array.shape, f"{shape}: {allowed}")
    return array.astype(float, copy=False)


def check_wheels(name: str, action: object) -> np.ndarray:
    """One robot's action as a (2,) float array, or an :class:`ActionError` naming ``name``: two real
    wheel commands in [-1, 1] (no scalar is broadcast, nothing is clamped)."""
    wheels = real_array(name, action, (2,), "left and right wheel commands")
    if not (np.abs(wheels) <= 1.0).all():
        raise ActionError(name, wheels.tolist(), "wheel commands in [-1, 1]")
    return wheels


def _as_commands(actions: np.ndarray, n_robots: int) -> np.ndarray:
    """``actions`` as a float array, refused unless it is (N, 2) of real numbers."""
    return real_array("actions", actions, (n_robots, 2), "left and right wheel per robot")


def check_commands(actions: np.ndarray, n_robots: int) -> np.ndarray:
    """Return ``actions`` as float (N, 2), or raise naming the first bad entry."""
    commands = _as_commands(actions, n_robots)
    bad = _first_bad_compiled(commands) if compiled.ENABLED else first_bad_numpy(commands)
    if bad >= 0:
        _raise_bad(commands, bad)
    return commands


def _raise_bad(commands: np.ndarray, bad: int) -> NoReturn:
    """Refuse the command at flat index ``bad``, naming its robot and wheel."""
    robot, wheel = divmod(bad, 2)
    raise ActionError(f"actions[{robot}, {wheel}]", float(commands[robot, wheel]), "a wheel command in [-1, 1]")


def moving_commands(actions: np.ndarray, n_robots: int, moving: np.ndarray) -> np.ndarray:
    """:func:`check_commands`, with the commands of robots that are not ``moving`` (N,) made zero: a new
    (N, 2) array, each command multiplied by 1 or 0 (so a stopped robot's negative command reads -0, as
    numpy's product with the mask gives). One compiled call unless ``SWARM_ENV_COMPILED=0``."""
    if not compiled.ENABLED:
        return check_commands(actions, n_robots) * moving[:, None]
    commands = _as_commands(actions, n_robots)
    masked = np.empty((n_robots, 2))
    bad = _masked_compiled(commands, moving, masked)
    if bad >= 0:
        _raise_bad(commands, bad)
    return masked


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


@numba.njit(cache=True)
def _masked_compiled(commands: np.ndarray, moving: np.ndarray, masked: np.ndarray) -> int:
    """:func:`moving_commands`' check (:func:`_first_bad_compiled`) and product with the mask into
    ``masked``; returns the first bad entry's flat index, or -1."""
    bad = _first_bad_compiled(commands)
    if bad >= 0:
        return bad
    for i in range(commands.shape[0]):
        on = 1.0 if moving[i] else 0.0
        masked[i, 0] = commands[i, 0] * on
        masked[i, 1] = commands[i, 1] * on
    return -1


def body_motion(
    commands: np.ndarray, max_speed: float, axle: float, out: tuple[np.ndarray, np.ndarray] | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Forward speed (m/s) and turn rate (rad/s) for wheel commands (N, 2), written into ``out`` (two
    (N,) arrays, which are returned) when given: the simulator keeps them from step to step, so the
    kernel allocates nothing."""
    if out is None:
        out = np.empty(len(commands)), np.empty(len(commands))
    if compiled.ENABLED:
        _body_motion_into(commands, float(max_speed), float(axle), *out)
    else:
        for target, value in zip(out, body_motion_numpy(commands, max_speed, axle), strict=True):
            target[:] = value
    return out


def body_motion_numpy(commands: np.ndarray, max_speed: float, axle: float) -> tuple[np.ndarray, np.ndarray]:
    """The numpy reference of :func:`body_motion`."""
    wheel = commands * max_speed
    speed = 0.5 * (wheel[:, 0] + wheel[:, 1])
    turn_rate = (wheel[:, 0] - wheel[:, 1]) / axle
    return speed, turn_rate


@numba.njit(cache=True)
def _body_motion_into(
    commands: np.ndarray, max_speed: float, axle: float, speed: np.ndarray, turn_rate: np.ndarray
) -> None:
    """:func:`body_motion_numpy` as one loop over robots, into ``speed`` and ``turn_rate``."""
    for i in range(commands.shape[0]):
        left, right = commands[i, 0] * max_speed, commands[i, 1] * max_speed
        speed[i] = 0.5 * (left + right)
        turn_rate[i] = (left - right) / axle
