"""Battery and energy model (thesis 8.1.2, Table 8.1; see ``EnergyConfig``).

Power per robot is the sum of

* CPU and sensors, whenever the robot is powered;
* the radio, whenever it is on;
* each motor, in proportion to its wheel speed;
* a load term, in proportion to the contact force the robot pushes against,
  as a fraction of its motor force limit (a stalled motor draws no more than
  its limit, so the fraction stops at 1).

A robot whose battery is empty is flat: no power, no motion, no radio.
:func:`drain` spends a step's energy as a compiled kernel equal bit for bit
to its numpy reference (``swarm_env/compiled.py``).
"""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np

from swarm_env import compiled
from swarm_env.config import EnergyConfig

JOULES_PER_WH = 3600.0


class Draw(NamedTuple):
    """What each robot draws power for this step."""

    powered: np.ndarray
    """(N,) bool: the robot is on (off, it draws nothing)."""
    radio_on: np.ndarray
    """(N,) bool: its radio is on."""
    commands: np.ndarray
    """(N, 2) the wheel commands its motors carry out, in [-1, 1]."""
    load_fraction: np.ndarray
    """(N,) the contact force it pushes against, as a fraction of its motor force limit."""


class Cells(NamedTuple):
    """Each robot's battery: its charge and the energy spent so far, (N,) joules each, changed in place."""

    charge: np.ndarray
    used: np.ndarray


def power(config: EnergyConfig, draw: Draw) -> np.ndarray:
    """Electrical power of each robot, watts."""
    motors = config.motor_w_per_wheel * np.abs(draw.commands).sum(axis=1)
    load = config.load_w * np.minimum(draw.load_fraction, 1.0)
    watts = config.cpu_w + motors + load + config.radio_w * draw.radio_on
    return np.where(draw.powered, watts, 0.0)


def drain(config: EnergyConfig, draw: Draw, dt: float, cells: Cells) -> np.ndarray:
    """Spend one step of :func:`power` from ``cells.charge`` (never below zero) and add what was spent to
    ``cells.used``; returns the power, watts."""
    if compiled.ENABLED:
        (powered, radio_on, commands, load_fraction), (charge, used) = draw, cells
        watts = np.empty(len(charge))
        _drain_into(
            config.cpu_w, config.radio_w, config.motor_w_per_wheel, config.load_w,
            powered, radio_on, commands, load_fraction, dt, charge, used, watts,
        )  # fmt: skip
        return watts
    return drain_numpy(config, draw, dt, cells)


def drain_numpy(config: EnergyConfig, draw: Draw, dt: float, cells: Cells) -> np.ndarray:
    """The numpy reference of :func:`drain`."""
    charge, used = cells
    watts = power(config, draw)
    spent = np.minimum(watts * dt, charge)
    charge -= spent
    used += spent
    return watts


@numba.njit(cache=True)
def _drain_into(
    cpu_w: float,
    radio_w: float,
    motor_w_per_wheel: float,
    load_w: float,
    powered: np.ndarray,
    radio_on: np.ndarray,
    commands: np.ndarray,
    load_fraction: np.ndarray,
    dt: float,
    charge: np.ndarray,
    used: np.ndarray,
    watts: np.ndarray,
) -> None:
    """:func:`drain_numpy` as one loop over robots, adding in the same order, the power into ``watts``
    (given by the caller), on the config's rates and the records' arrays."""
    for i in range(charge.shape[0]):
        watts[i] = 0.0
        if powered[i]:
            motors = motor_w_per_wheel * (abs(commands[i, 0]) + abs(commands[i, 1]))
            load = load_w * min(load_fraction[i], 1.0)
            watts[i] = cpu_w + motors + load + radio_w * (1.0 if radio_on[i] else 0.0)
        spent = min(watts[i] * dt, charge[i])
        charge[i] -= spent
        used[i] += spent
