"""What fails, how, on which robots and when: the fault spec of a scenario (thesis 5.3, 7.3, A.5).

A :class:`FaultSpec` names a device and one of its modes
(:class:`~swarm_env.faults.injector.FaultInjector` applies them):

========== ============================================================
device     modes (``magnitude`` meaning, default)
========== ============================================================
gps        ``noise``: uniform in a disc (radius m, 1.0: the thesis's
           fault), ``bias``: a step offset (m, 0.5), ``drift``: an
           offset growing along a random direction (m/s, 0.05),
           ``freeze``: the reading stops at its value at onset
compass    ``bias`` (rad, pi/2), ``stuck``: frozen at onset
motors     ``left_stuck``, ``right_stuck``, ``both_stuck``: wheels that
           no longer turn; ``gain``: both wheels at a fraction of the
           command (fraction, 0.4)
proximity  ``stuck_low`` (reads 0), ``stuck_high`` (reads 1),
           ``random`` (uniform in [0, 1])
radio      ``mute``: sends nothing (still receives), ``loss``: extra
           loss on what it sends (probability, 0.9), ``forge``: a
           Byzantine robot that broadcasts a position offset from its
           own GPS reading (m, 1.0)
power      ``death``: the battery empties at once
========== ============================================================

Each mode is a fault model (``swarm_env/faults/modes.py``), and a spec may instead name a fault
model of one's own by import path (``mode="mylab.faults:Slip"``, ``swarm_env/faults/models.py``),
on any device.
A spec without a ``mode`` gets its device's first one (for the GPS, the thesis's noise fault).
Onsets are ``fixed`` (at ``onset_time``), ``uniform`` (in [0, onset_time]) or ``exponential``
(mean ``onset_time``, an MTBF). A spec names its ``robots`` or asks for ``count`` robots drawn at
random from those no earlier spec took, so each robot has at most one fault.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from swarm_env import plugins
from swarm_env.errors import ConfigError
from swarm_env.faults.models import FaultModel, load, max_magnitude
from swarm_env.faults.modes import BUILT_IN
from swarm_env.settings import ADDED_LATER

MODES: dict[str, dict[str, float]] = {
    device: {name: model.default_magnitude for name, model in modes.items()} for device, modes in BUILT_IN.items()
}
"""Each device's built-in modes and their default magnitudes."""
DEVICES: tuple[str, ...] = tuple(MODES)
ONSETS: tuple[str, ...] = ("fixed", "uniform", "exponential")


def _is_real(value: object) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


def _is_index(value: object) -> bool:
    return isinstance(value, int) and not isinstance(value, bool) and value >= 0


def model_of(device: str, mode: str) -> type[FaultModel]:
    """The fault-model class of a device's mode: a built-in one by name, or one of one's own by path."""
    return load(mode, device) if plugins.is_path(mode) else BUILT_IN[device][mode]


@dataclass(frozen=True)
class FaultSpec:
    """One kind of fault, its onset schedule and the robots it strikes.

    ``shutdown_at_onset`` switches each struck robot off at its onset, with no detector involved: the
    thesis's chapter-7 shutdown baseline, which terminates faulty robots when they fail (7.2, Tables
    7.1-7.2), against which chapters 7 and 8 measure detection and recovery.
    """

    device: str = "gps"
    mode: str | None = None
    magnitude: float | None = None
    onset: str = "fixed"
    onset_time: float = 0.0
    robots: tuple[int, ...] | None = None
    count: int | None = None
    shutdown_at_onset: bool = field(default=False, metadata=ADDED_LATER)

    def __post_init__(self) -> None:
        if self.device not in MODES:
            raise ConfigError("faults[].device", self.device, f"one of {DEVICES}")
        if self.mode is None:
            object.__setattr__(self, "mode", next(iter(MODES[self.device])))
        self._check_mode()
        self._check_magnitude()
        if self.onset not in ONSETS:
            raise ConfigError(f"faults[{self.device}].onset", self.onset, f"one of {ONSETS}")
        if not (_is_real(self.onset_time) and self.onset_time >= 0):
            raise ConfigError(f"faults[{self.device}].onset_time", self.onset_time, "a finite number >= 0 (s)")
        if self.onset == "exponential" and self.onset_time <= 0:
            raise ConfigError(f"faults[{self.device}].onset_time", self.onset_time, "an MTBF > 0 s")
        if (self.robots is None) == (self.count is None):
            raise ConfigError(f"faults[{self.device}].robots/count", (self.robots, self.count), "exactly one of them")
        if self.robots is not None:
            if not isinstance(self.robots, list | tuple):
                raise ConfigError(f"faults[{self.device}].robots", self.robots, "a list or tuple of robot indices")
            object.__setattr__(self, "robots", tuple(self.robots))
            if not self.robots or any(not _is_index(r) for r in self.robots):
                raise ConfigError(f"faults[{self.device}].robots", self.robots, "robot indices >= 0")
        elif not (_is_index(self.count) and self.count >= 1):
            raise ConfigError(f"faults[{self.device}].count", self.count, "an integer >= 1")
        if not isinstance(self.shutdown_at_onset, bool):
            raise ConfigError(f"faults[{self.device}].shutdown_at_onset", self.shutdown_at_onset, "True or False")

    def _check_mode(self) -> None:
        """Refuse a mode that is neither one of the device's built-in ones nor a fault model for it."""
        field = f"faults[{self.device}].mode"
        if not isinstance(self.mode, str):
            raise ConfigError(field, self.mode, "a mode name or a 'module:Class' fault model")
        if not plugins.is_path(self.mode) and self.mode not in MODES[self.device]:
            raise ConfigError(field, self.mode, f"one of {tuple(MODES[self.device])}, or 'module:Class'")
        self.model()

    def model(self) -> type[FaultModel]:
        """The fault-model class of the spec's mode."""
        return model_of(self.device, self.mode)

    def _check_magnitude(self) -> None:
        """Refuse a magnitude below 0, or above what the mode's model allows."""
        if self.magnitude is None:
            return
        field = f"faults[{self.device}].magnitude"
        if not (_is_real(self.magnitude) and self.magnitude >= 0):
            raise ConfigError(field, self.magnitude, "a finite number >= 0")
        largest = max_magnitude(self.model())
        if self.magnitude > largest:
            allowed = f"at most {largest:g} for {self.mode}" if plugins.is_path(self.mode) else "a fraction in [0, 1]"
            raise ConfigError(field, self.magnitude, allowed)

    @property
    def size(self) -> float:
        """The magnitude, or the mode's default."""
        if self.magnitude is not None:
            return float(self.magnitude)
        return float(self.model().default_magnitude)

    @property
    def n_robots(self) -> int:
        return len(self.robots) if self.robots is not None else int(self.count or 0)


def check_faults(faults: tuple[FaultSpec, ...], n_robots: int) -> None:
    """Refuse specs that name robots outside the swarm, overlap, or ask for more robots than exist."""
    named: set[int] = set()
    for i, spec in enumerate(faults):
        if not isinstance(spec, FaultSpec):
            raise ConfigError(f"faults[{i}]", spec, "a FaultSpec")
        for robot in spec.robots or ():
            if robot >= n_robots:
                raise ConfigError(f"faults[{i}].robots", spec.robots, f"indices in [0, {n_robots - 1}]")
            if robot in named:
                raise ConfigError(f"faults[{i}].robots", spec.robots, "robots no other fault spec names")
            named.add(robot)
    total = sum(spec.n_robots for spec in faults)
    if total > n_robots:
        raise ConfigError("faults", total, f"at most {n_robots} faulty robots in a swarm of {n_robots}")

def gps_fault(count: int, onset: str = "fixed", onset_time: float = 0.0, magnitude: float | None = None) -> FaultSpec:
    """The thesis's navigation fault (1 m radius noise) on ``count`` random robots."""
    return FaultSpec("gps", "noise", magnitude, onset, onset_time, count=count)
