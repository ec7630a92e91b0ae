"""Fault models: the one interface every fault mode has, built-in or one's own.

A fault mode is a class with the members of :class:`FaultModel`. The built-in modes
(``swarm_env/faults/modes.py``: the thesis's navigation fault, A.5, and the rest of the table in
``swarm_env/faults/spec.py``) are such classes, named in a spec by their mode name; one of one's own
(a GPS that fails intermittently, a compass that drifts, a radio that fades) is named by its
import path::

    FaultSpec("gps", "mylab.faults:Intermittent", magnitude=0.8, count=2)

The spec keeps the path, not the class, so a scenario stays plain data
(``swarm_env/plugins.py``).

A model acts where a reading or a command crosses the device boundary (``apply``, each step), or
switches what the fault switches at its onset (``start``): the battery, the transmitter. The
injector makes a new instance of every model each episode, so state kept on it lasts one episode,
and passes it the env's seeded generator, the only randomness it may use: the same seed then
gives the same run. What a model of one's own leaves must be something the device could report,
else the step raises naming the model, the robot and the value (never a silent clamp).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from typing import ClassVar, NamedTuple, Protocol

import numpy as np

from swarm_env import plugins
from swarm_env.errors import ConfigError

RECEIVES: dict[str, str] = {
    "gps": "apply: the (N, 2) GPS readings (m)",
    "compass": "apply: the (N,) compass readings (rad; a model of one's own is wrapped to (-pi, pi] after)",
    "motors": "apply: the (N, 2) wheel commands in [-1, 1] (robots still broadcast what they commanded)",
    "proximity": "apply: the (N, 8) IR readings in [0, 1]",
    "radio": "apply: the (N, 2) positions robots put in their packets; start: which transmitters send, "
             "and each one's extra loss",
    "power": "start: the batteries' charge (J)",
}
"""The devices a fault model acts on, and what its ``apply`` and ``start`` receive for each."""


@dataclass(frozen=True)
class Onset:
    """What a fault may switch at its onset, as arrays over the swarm's robots, changed in place by
    :meth:`FaultModel.start`."""

    battery: np.ndarray
    """(N,) each battery's charge (J); 0 empties it."""
    sending: np.ndarray
    """(N,) bool: whether each robot's transmitter sends (it still receives)."""
    extra_loss: np.ndarray
    """(N,) the probability, on top of the radio's own loss, that what each robot sends is lost."""


class Strike(NamedTuple):
    """The robots one fault model acts on now, and each one's fault: what :meth:`FaultModel.apply` and
    :meth:`FaultModel.start` receive besides the values they change. One record, so that the interface
    can carry more without breaking the models written for it."""

    robots: np.ndarray
    """(K,) the struck robots: distinct indices into the swarm's arrays."""
    magnitude: np.ndarray
    """(K,) each fault's magnitude (its meaning is the model's; never below 0)."""
    since_onset: np.ndarray
    """(K,) seconds since each fault began (less than a step at ``start``)."""
    direction: np.ndarray
    """(K,) a random unit complex number per fault, drawn when the episode began, for a fault that acts
    along one (the built-in bias, drift and forged offset)."""
    rng: np.random.Generator
    """The env's seeded generator, the only randomness a model may use."""


class FaultModel(Protocol):
    """A fault mode: how a device's readings, commands or state change on the robots it strikes.

    A model has ``apply``, ``start`` or both. It may also set ``max_magnitude`` (a class
    attribute): a spec asking for more is refused when it is made. Magnitudes are never below 0.
    """

    device: ClassVar[str]
    """One of :data:`RECEIVES`; a spec that uses the model must name the same device."""
    default_magnitude: ClassVar[float]
    """The magnitude of a spec that gives none (its meaning is the model's)."""

    def apply(self, values: np.ndarray, strike: Strike) -> None:
        """Alter ``values[strike.robots]`` in place, once a step while the faults are active."""

    def start(self, strike: Strike, swarm: Onset) -> None:
        """At the onset of ``strike.robots``' faults (optional): ``swarm`` holds what a fault may switch,
        to change in place."""


def _check_class(found: type, field: str, device: str, path: str) -> type[FaultModel]:
    if getattr(found, "device", None) not in RECEIVES:
        raise ConfigError(f"{path}.device", getattr(found, "device", None), f"one of {tuple(RECEIVES)}")
    if found.device != device:
        raise ConfigError(field, path, f"a model of the spec's device {device!r}; this one is {found.device!r}")
    if not (hasattr(found, "apply") or hasattr(found, "start")):
        raise ConfigError(field, path, "a class with apply, start or both")
    if found.device == "power" and not hasattr(found, "start"):
        raise ConfigError(field, path, "a power model with start (the battery has no reading to apply to)")
    magnitude = getattr(found, "default_magnitude", None)
    number = isinstance(magnitude, int | float) and not isinstance(magnitude, bool)
    largest = getattr(found, "max_magnitude", np.inf)
    if not number or not np.isfinite(magnitude) or not 0 <= magnitude <= largest:
        raise ConfigError(f"{path}.default_magnitude", magnitude, f"a finite number in [0, {largest:g}]")
    return found


@cache
def load(path: str, device: str) -> type[FaultModel]:
    """The fault-model class at ``path`` ("module:Class"), checked against the spec's ``device``."""
    field = f"faults[{device}].mode"
    return _check_class(plugins.resolve(path, field, ("device", "default_magnitude")), field, device, path)


def max_magnitude(model: type[FaultModel]) -> float:
    """The largest magnitude ``model`` accepts (unbounded unless it sets ``max_magnitude``)."""
    return float(getattr(model, "max_magnitude", np.inf))


_RANGES: dict[str, tuple[float, float]] = {
    "gps": (-np.inf, np.inf),
    "compass": (-np.inf, np.inf),
    "motors": (-1.0, 1.0),
    "proximity": (0.0, 1.0),
    "radio": (-np.inf, np.inf),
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


def check_onset(path: str, swarm: Onset, battery_before: np.ndarray) -> None:
    """Refuse what a model's ``start`` left in ``swarm`` if no battery or radio could hold it: a fault can
    drain a battery but not charge it, and a loss is a probability."""
    for name, values, low, high in (("battery", swarm.battery, 0.0, battery_before),
                                    ("extra_loss", swarm.extra_loss, 0.0, 1.0)):
        bad = ~np.isfinite(values) | (values < low) | (values > high)
        if bad.any():
            robot = int(np.flatnonzero(bad)[0])
            top = high if np.isscalar(high) else high[robot]
            raise ConfigError(f"{path} {name} for robot {robot}", float(values[robot]),
                              f"a finite number in [0, {top:g}]")
