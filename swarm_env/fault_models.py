"""Fault models of one's own, plugged in at the device boundary beside the built-in modes.

The built-in modes (``faults.MODES``) cover the thesis's navigation fault (A.5) and the
issue's list. A researcher who wants another (a GPS that fails intermittently, a compass
that drifts, a wheel that slips at random) writes a class with the three members of
:class:`FaultModel` and names it in a fault spec by its import path::

    FaultSpec("gps", "mylab.faults:Intermittent", magnitude=0.8, count=2)

The spec keeps the path, not the class, so a scenario stays plain data
(``swarm_env/plugins.py``).

A model acts only where a reading or a command crosses the device boundary, on the four
devices that have one (:data:`PLUGGABLE`). The injector makes a new instance each episode,
so state kept on it lasts one episode, and passes it the env's seeded generator, the only
randomness it may use: the same seed then gives the same run. What the model leaves
must be something the device could report, else the step raises naming the model, the
robot and the value (never a silent clamp).
"""

from __future__ import annotations

from functools import cache
from typing import ClassVar, Protocol

import numpy as np

from swarm_env import plugins
from swarm_env.errors import ConfigError

PLUGGABLE: dict[str, str] = {
    "gps": "the (N, 2) GPS readings (m)",
    "compass": "the (N,) compass readings (rad; wrapped to (-pi, pi] afterwards)",
    "motors": "the (N, 2) wheel commands in [-1, 1] (robots still broadcast what they commanded)",
    "proximity": "the (N, 8) IR readings in [0, 1]",
}
"""The devices a fault model can act on, and what ``apply`` receives for each."""


class FaultModel(Protocol):
    """A fault mode: how one device's readings or commands change on the robots it strikes.

    A model may also set ``max_magnitude`` (a class attribute): a spec asking for more is refused
    when it is made. Magnitudes are never below 0.
    """

    device: ClassVar[str]
    """One of :data:`PLUGGABLE`; a spec that uses the model must name the same device."""
    default_magnitude: ClassVar[float]
    """The magnitude of a spec that gives none (its meaning is the model's)."""

    def apply(
        self,
        values: np.ndarray,
        robots: np.ndarray,
        magnitude: np.ndarray,
        since_onset: np.ndarray,
        rng: np.random.Generator,
    ) -> None:
        """Alter ``values[robots]`` in place, once a step while the faults are active.

        ``robots`` are the struck robots (distinct indices into ``values``), with each one's
        ``magnitude`` and seconds ``since_onset``; ``rng`` is the env's generator.
        """


@cache
def load(path: str, device: str) -> type[FaultModel]:
    """The fault-model class at ``path`` ("module:Class"), checked against the spec's ``device``."""
    field = f"faults[{device}].mode"
    found = plugins.resolve(path, field, ("device", "default_magnitude", "apply"))
    if getattr(found, "device", None) not in PLUGGABLE:
        raise ConfigError(f"{path}.device", getattr(found, "device", None), f"one of {tuple(PLUGGABLE)}")
    if found.device != device:
        raise ConfigError(field, path, f"a model of the spec's device {device!r}; this one is {found.device!r}")
    magnitude = getattr(found, "default_magnitude", None)
    number = isinstance(magnitude, int | float) and not isinstance(magnitude, bool)
    largest = getattr(found, "max_magnitude", np.inf)
    if not number or not np.isfinite(magnitude) or not 0 <= magnitude <= largest:
        raise ConfigError(f"{path}.default_magnitude", magnitude, f"a finite number in [0, {largest:g}]")
    return found


def max_magnitude(path: str, device: str) -> float:
    """The largest magnitude the model at ``path`` accepts (unbounded unless it sets ``max_magnitude``)."""
    return float(getattr(load(path, device), "max_magnitude", np.inf))


_RANGES: dict[str, tuple[float, float]] = {
    "gps": (-np.inf, np.inf),
    "compass": (-np.inf, np.inf),
    "motors": (-1.0, 1.0),
    "proximity": (0.0, 1.0),
}
"""What a device can report after a fault model: finite values within these bounds."""


def check_output(path: str, device: str, values: np.ndarray, robots: np.ndarray) -> None:
    """Refuse what a model left in ``values[robots]`` if the device could not report it."""
    low, high = _RANGES[device]
    left = values[robots]
    bad = ~np.isfinite(left) | (left < low) | (left > high)
    if bad.any():
        row = int(np.flatnonzero(bad.reshape(len(robots), -1).any(axis=1))[0])
        allowed = "finite values" if np.isinf(high) else f"finite values in [{low:g}, {high:g}]"
        raise ConfigError(f"{path} output for robot {int(robots[row])}", left[row].tolist(), allowed)
