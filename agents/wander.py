"""Braitenberg wander (thesis A.4, eq. A.1-A.2), vectorised over robots.

The thesis computes each wheel's speed in e-puck units as
``Offset + sum(PS_side) * MaxSpeed`` with Offset = 500, MaxSpeed = 1000 and
proximity values normalised to [0, 1] (1 = obstacle). Read literally, with
ps0-ps3 on the robot's right (Table 3.2), eq. A.1-A.2 feed the left sensors
to the right wheel, which turns a robot *towards* what it senses. We keep
the equations' form and constants but wire each side's sum to the wheel on
the same side, minus the other side's sum, so that a robot turns away from
the nearer obstacle; with equal readings (an obstacle dead ahead) the
per-sensor gain spread and noise decide the side, which is the left/right
randomness the thesis reports (Table A.4). Speeds saturate at the motor
limit (1000 units).

The offset is eq. A.1's 500 units (6.5 cm/s with nothing in sight) unless
the scenario sets ``wander_speed``: the transporters keep it, and cover
0.047-0.051 m of distance per second of task with it as the thesis's do
(Tables D.1-D.15); the foraging scenario sets the 0.10 m/s of its Tables
B.1-B.12 (``swarm_env.tasks.foraging.WANDER_SPEED``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numba
import numpy as np

from swarm_env import compiled
from swarm_env.agents.perception import column_pair
from swarm_env.robot import epuck

if TYPE_CHECKING:
    from swarm_env.agents.base import Knowledge

OFFSET = 500.0
"""Eq. A.1's offset, e-puck speed units."""
MAX_SPEED = 1000.0


def offset_for(speed: float | None) -> float:
    """The offset, e-puck speed units, that drives a robot with nothing in sight at ``speed`` m/s
    (``None``: eq. A.1's :data:`OFFSET`)."""
    return OFFSET if speed is None else speed / epuck.MAX_SPEED * epuck.SPEED_UNITS


def braitenberg(ir: np.ndarray, offset: float = OFFSET, max_speed: float = MAX_SPEED) -> np.ndarray:
    """Wheel commands in [-1, 1], (N, 2), from normalised IR readings (N, 8), in the readings' float type
    (float32 for observations)."""
    if compiled.ENABLED and ir.dtype in (np.float32, np.float64):
        kind = ir.dtype.type
        command = np.empty((len(ir), 2), dtype=ir.dtype)
        _braitenberg_compiled(ir, kind(offset), kind(max_speed), kind(epuck.SPEED_UNITS), command)
        return command
    return braitenberg_numpy(ir, offset, max_speed)


_RIGHT = tuple(int(j) for j in epuck.IR_RIGHT_SIDE)
_LEFT = tuple(int(j) for j in epuck.IR_LEFT_SIDE)


@numba.njit(cache=True)
def _braitenberg_compiled(
    ir: np.ndarray, offset: float, max_speed: float, speed_units: float, command: np.ndarray
) -> None:
    """:func:`braitenberg_numpy` as one loop over robots, in the readings' float type (the constants come
    in that type): each side's readings summed left to right, as numpy's row sums of four add them."""
    for i in range(ir.shape[0]):
        right = ir[i, _RIGHT[0]]
        left = ir[i, _LEFT[0]]
        for j in range(1, len(_RIGHT)):
            right += ir[i, _RIGHT[j]]
            left += ir[i, _LEFT[j]]
        for wheel, units in enumerate((offset + (left - right) * max_speed, offset + (right - left) * max_speed)):
            speed = units / speed_units
            speed = speed if speed > -1.0 else -1.0
            command[i, wheel] = speed if speed < 1.0 else 1.0


def braitenberg_numpy(ir: np.ndarray, offset: float = OFFSET, max_speed: float = MAX_SPEED) -> np.ndarray:
    """The numpy reference of :func:`braitenberg`."""
    right = ir[:, epuck.IR_RIGHT_SIDE].sum(axis=1)
    left = ir[:, epuck.IR_LEFT_SIDE].sum(axis=1)
    units = column_pair(offset + (left - right) * max_speed, offset + (right - left) * max_speed)
    return (units / epuck.SPEED_UNITS).clip(-1.0, 1.0)


class BraitenbergWander:
    """The wander behaviour as a policy over flat observations (N, D)."""

    def __init__(self, ir_slice: slice = slice(0, epuck.N_IR), offset: float = OFFSET) -> None:
        self.ir_slice = ir_slice
        self.offset = offset

    @classmethod
    def of(cls, knowledge: Knowledge) -> BraitenbergWander:
        """The scenario's wander: its observation's IR slice, at its ``wander_speed``."""
        return cls(knowledge.layout.fields["ir"].slice, offset_for(knowledge.wander_speed))

    def __call__(self, observations: np.ndarray) -> np.ndarray:
        return braitenberg(np.asarray(observations)[:, self.ir_slice], self.offset)
