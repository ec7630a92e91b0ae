"""The built-in fault modes (thesis 5.3, 7.3, A.5), each a fault model like one of one's own.

Every mode is a class with the members of :class:`~swarm_env.faults.models.FaultModel`:
``device``, ``default_magnitude``, optionally ``max_magnitude``, and ``apply`` (each step, on the
device's readings or commands) or ``start`` (once, at the fault's onset, on what the fault
switches: the battery, the transmitter). :data:`BUILT_IN` lists them by device and mode name,
in the order the injector applies them, before the models named by import path. A spec names a
built-in mode by its name (``FaultSpec("gps", "bias")``) and one of one's own by its path.

Directions (of a bias, a drift or a forged offset) are random unit vectors, one per faulty
robot, drawn when the episode starts and handed to the model in its ``Strike``.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from swarm_env import compiled
from swarm_env.faults.models import FaultModel, Onset, Strike


def _xy(offset: np.ndarray) -> np.ndarray:
    """Complex offsets (K,) as (K, 2) columns x and y: what ``np.column_stack((offset.real,
    offset.imag))`` gives, without its general machinery."""
    xy = np.empty((len(offset), 2))
    xy[:, 0] = offset.real
    xy[:, 1] = offset.imag
    return xy


@numba.njit(cache=True)
def _add_noise_compiled(
    gps: np.ndarray, robots: np.ndarray, magnitude: np.ndarray, depth: np.ndarray, direction: np.ndarray
) -> None:
    """The GPS noise fault's offsets (``magnitude * sqrt(depth)`` along ``direction``, a point uniform in
    the disc) added to the faulty robots' readings in place, rounded as the numpy path rounds them (each
    robot has at most one fault, so no reading is offset twice)."""
    for k in range(robots.shape[0]):
        offset = compiled.cmul(complex(magnitude[k] * np.sqrt(depth[k]), 0.0), direction[k])
        gps[robots[k], 0] += offset.real
        gps[robots[k], 1] += offset.imag


class _Held:
    """A mode that holds each faulty robot's reading from the first step of its fault."""

    def __init__(self) -> None:
        self.held: np.ndarray | None = None
        self.kept = np.zeros(0, dtype=bool)

    default_magnitude = 0.0

    def apply(self, values: np.ndarray, strike: Strike) -> None:
        if self.held is None:
            self.held = np.zeros_like(values)
            self.kept = np.zeros(len(values), dtype=bool)
        robots = strike.robots
        new = robots[~self.kept[robots]]
        self.held[new] = values[new]
        self.kept[new] = True
        values[robots] = self.held[robots]


class GpsNoise:
    """The thesis's navigation fault: each reading lands uniformly in a disc of ``magnitude`` metres."""

    device = "gps"
    default_magnitude = 1.0

    def apply(self, values: np.ndarray, strike: Strike) -> None:
        robots, magnitude, rng = strike.robots, strike.magnitude, strike.rng
        depth = rng.random(len(robots))
        direction = np.exp(1j * rng.uniform(-np.pi, np.pi, size=len(robots)))
        if compiled.ENABLED:
            _add_noise_compiled(values, robots, magnitude, depth, direction)
        else:
            values[robots] += _xy(magnitude * np.sqrt(depth) * direction)


class _Offset:
    """A mode that moves a position ``magnitude`` metres along each robot's direction."""

    def apply(self, values: np.ndarray, strike: Strike) -> None:
        values[strike.robots] += _xy(strike.magnitude * strike.direction)


class GpsBias(_Offset):
    """A step offset of ``magnitude`` metres along the robot's direction."""

    device = "gps"
    default_magnitude = 0.5


class GpsDrift:
    """An offset growing at ``magnitude`` m/s along the robot's direction."""

    device = "gps"
    default_magnitude = 0.05

    def apply(self, values: np.ndarray, strike: Strike) -> None:
        values[strike.robots] += _xy(strike.magnitude * strike.since_onset * strike.direction)


class GpsFreeze(_Held):
    """The reading stops at its value at onset."""

    device = "gps"


class CompassBias:
    """The heading reads ``magnitude`` radians off, wrapped to (-pi, pi]."""

    device = "compass"
    default_magnitude = math.pi / 2

    def apply(self, values: np.ndarray, strike: Strike) -> None:
        values[strike.robots] = np.angle(np.exp(1j * (values[strike.robots] + strike.magnitude)))


class CompassStuck(_Held):
    """The heading stops at its value at onset."""

    device = "compass"


class _StuckWheels:
    """Wheels that no longer turn, whatever they are commanded."""

    device = "motors"
    default_magnitude = 0.0
    wheels: tuple[int, ...] = ()

    def apply(self, values: np.ndarray, strike: Strike) -> None:
        values[np.ix_(strike.robots, self.wheels)] = 0.0


class LeftStuck(_StuckWheels):
    """The left wheel no longer turns."""

    wheels = (0,)


class RightStuck(_StuckWheels):
    """The right wheel no longer turns."""

    wheels = (1,)


class BothStuck(_StuckWheels):
    """Neither wheel turns."""

    wheels = (0, 1)


class MotorGain:
    """Both wheels turn at a fraction ``magnitude`` of the command."""

    device = "motors"
    default_magnitude = 0.4
    max_magnitude = 1.0

    def apply(self, values: np.ndarray, strike: Strike) -> None:
        values[strike.robots] *= strike.magnitude[:, None]


class IrStuckLow:
    """Every IR sensor reads 0 (nothing there)."""

    device = "proximity"
    default_magnitude = 0.0

    def apply(self, values: np.ndarray, strike: Strike) -> None:
        values[strike.robots] = 0.0


class IrStuckHigh:
    """Every IR sensor reads 1 (touching)."""

    device = "proximity"
    default_magnitude = 0.0

    def apply(self, values: np.ndarray, strike: Strike) -> None:
        values[strike.robots] = 1.0


class IrRandom:
    """Every IR sensor reads uniformly in [0, 1]."""

    device = "proximity"
    default_magnitude = 0.0

    def apply(self, values: np.ndarray, strike: Strike) -> None:
        if len(strike.robots):
            values[strike.robots] = strike.rng.random((len(strike.robots), values.shape[1]))


class RadioMute:
    """The transmitter sends nothing from onset on (the receiver still hears)."""

    device = "radio"
    default_magnitude = 0.0

    def start(self, strike: Strike, swarm: Onset) -> None:
        swarm.sending[strike.robots] = False


class RadioLoss:
    """What the robot sends is lost with probability ``magnitude``, on top of the radio's own loss."""

    device = "radio"
    default_magnitude = 0.9
    max_magnitude = 1.0

    def start(self, strike: Strike, swarm: Onset) -> None:
        swarm.extra_loss[strike.robots] = strike.magnitude


class RadioForge(_Offset):
    """A Byzantine robot: it broadcasts a position ``magnitude`` metres off its own GPS reading."""

    device = "radio"
    default_magnitude = 1.0


class PowerDeath:
    """The battery empties at once."""

    device = "power"
    default_magnitude = 0.0

    def start(self, strike: Strike, swarm: Onset) -> None:
        swarm.battery[strike.robots] = 0.0


BUILT_IN: dict[str, dict[str, type[FaultModel]]] = {
    "gps": {"noise": GpsNoise, "bias": GpsBias, "drift": GpsDrift, "freeze": GpsFreeze},
    "compass": {"bias": CompassBias, "stuck": CompassStuck},
    "motors": {"left_stuck": LeftStuck, "right_stuck": RightStuck, "both_stuck": BothStuck, "gain": MotorGain},
    "proximity": {"stuck_low": IrStuckLow, "stuck_high": IrStuckHigh, "random": IrRandom},
    "radio": {"mute": RadioMute, "loss": RadioLoss, "forge": RadioForge},
    "power": {"death": PowerDeath},
}
"""Each device's built-in modes by name; a spec without a mode gets its device's first."""
