"""Hardware faults, injected at the device boundary (thesis 5.3, 7.3, A.5).

A :class:`FaultSpec` says which device fails, how, on which robots and when.
A :class:`FaultInjector` turns the specs of a scenario into arrays over the
faulty robots when an episode starts (drawing robots, onsets and directions
from the env's seeded generator), and then alters each device's reading or
command as it crosses the boundary between robot and world:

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

Each mode is a fault model (``swarm_env/fault_modes.py``), and a spec may instead name a fault
model of one's own by import path (``mode="mylab.faults:Slip"``, ``swarm_env/fault_models.py``),
on any device.
A spec without a ``mode`` gets its device's first one (for the GPS, the thesis's noise fault).
Onsets are ``fixed`` (at ``onset_time``), ``uniform`` (in [0, onset_time]) or ``exponential``
(mean ``onset_time``, an MTBF). A spec names its ``robots`` or asks for ``count`` robots drawn at
random from those no earlier spec took, so each robot has at most one fault. The ground truth
(robot, device, mode, onset) is kept here, apart from anything robots sense.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from swarm_env import fault_models, plugins
from swarm_env.errors import ConfigError
from swarm_env.fault_models import FaultModel, Onset
from swarm_env.fault_modes import BUILT_IN
from swarm_env.robot.navigation import wrap_angle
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
    return fault_models.load(mode, device) if plugins.is_path(mode) else BUILT_IN[device][mode]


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
        largest = fault_models.max_magnitude(self.model())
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


_NO_ROWS = np.zeros(0, dtype=np.intp)
_NO_ROWS.flags.writeable = False
"""The rows of a (device, mode) with no active fault (shared, so read-only)."""


def gps_fault(count: int, onset: str = "fixed", onset_time: float = 0.0, magnitude: float | None = None) -> FaultSpec:
    """The thesis's navigation fault (1 m radius noise) on ``count`` random robots."""
    return FaultSpec("gps", "noise", magnitude, onset, onset_time, count=count)


class FaultInjector:
    """The faults of one episode, as arrays over the faulty robots."""

    def __init__(self, faults: tuple[FaultSpec, ...], n_robots: int) -> None:
        self.faults = faults
        self.n_robots = n_robots
        self.any = bool(faults)

    def reset(self, rng: np.random.Generator) -> None:
        """Draw robots, onsets and directions for a new episode (in spec order)."""
        robots: list[int] = []
        specs: list[FaultSpec] = []
        free = np.setdiff1d(np.arange(self.n_robots), [r for s in self.faults for r in s.robots or ()])
        for spec in self.faults:
            if spec.robots is not None:
                chosen = list(spec.robots)
            else:
                chosen = sorted(int(r) for r in rng.choice(free, size=spec.count, replace=False))
                free = np.setdiff1d(free, chosen)
            robots += chosen
            specs += [spec] * len(chosen)
        self.robot = np.array(robots, dtype=np.intp)
        self.device = [s.device for s in specs]
        self.mode = [s.mode for s in specs]
        self.magnitude = np.array([s.size for s in specs])
        self.shutdown_at_onset = np.array([s.shutdown_at_onset for s in specs], dtype=bool)
        self.onset = np.array([self._onset(s, rng) for s in specs])
        self.direction = np.exp(1j * rng.uniform(-np.pi, np.pi, size=len(specs)))
        self.active = np.zeros(len(specs), dtype=bool)
        groups: dict[tuple[str, str], list[int]] = {}
        for row, key in enumerate(zip(self.device, self.mode, strict=True)):
            groups.setdefault(key, []).append(row)
        self._groups = {key: np.array(rows, dtype=np.intp) for key, rows in groups.items()}
        self._order = {
            device: [(device, mode) for mode in modes if (device, mode) in groups]
            + [key for key in groups if key[0] == device and plugins.is_path(key[1])]
            for device, modes in BUILT_IN.items()
        }
        """Each device's (device, mode) groups in the order their models act: the built-in modes in
        :data:`~swarm_env.fault_modes.BUILT_IN`'s order, then the models of one's own in spec order."""
        self._models: dict[tuple[str, str], FaultModel] = {
            key: model_of(*key)() for keys in self._order.values() for key in keys
        }
        """A fresh instance of each mode's model, so what it keeps lasts one episode."""
        self.time = 0.0
        """The time of the last ``update``: what the fault models' ``since_onset`` counts to."""
        self._active_rows: dict[tuple[str, str], np.ndarray] = {}
        """Each (device, mode)'s active rows, kept from one onset to the next (faults switch on only at
        onsets, and the step asks for these rows about a dozen times)."""
        self._active_devices: set[str] = set()
        """The devices with an active fault."""
        self._next_onset = float(self.onset.min()) if len(self.onset) else math.inf
        """The earliest onset still to come: before it, no fault can switch on."""
        self.extra_loss = np.zeros(self.n_robots)
        self.sending = np.ones(self.n_robots, dtype=bool)
        self.faulty = np.zeros(self.n_robots, dtype=bool)
        self.faulty[self.robot] = True

    @staticmethod
    def _onset(spec: FaultSpec, rng: np.random.Generator) -> float:
        if spec.onset == "fixed":
            return spec.onset_time
        if spec.onset == "uniform":
            return float(rng.uniform(0.0, spec.onset_time))
        return float(rng.exponential(spec.onset_time))

    def _rows(self, device: str, mode: str) -> np.ndarray:
        """Fault rows of (device, mode) that are active now."""
        return self._active_rows.get((device, mode), _NO_ROWS)

    def update(self, time: float, battery: np.ndarray) -> np.ndarray:
        """Switch on faults whose onset has come; returns the rows that began now."""
        self.time = time
        if not self.any or time + 1e-9 < self._next_onset:
            return _NO_ROWS
        starting = np.flatnonzero(~self.active & (self.onset <= time + 1e-9))
        if len(starting):
            self.active[starting] = True
            waiting = self.onset[~self.active]
            self._next_onset = float(waiting.min()) if len(waiting) else math.inf
            self._active_rows = {
                key: rows[self.active[rows]] for key, rows in self._groups.items() if self.active[rows].any()
            }
            self._active_devices = {device for device, _ in self._active_rows}
            self._start(starting, battery)
        return starting

    def _start(self, starting: np.ndarray, battery: np.ndarray) -> None:
        """Hand each model with a ``start`` the robots whose faults began now, with what those may switch."""
        begun = np.zeros(len(self.active), dtype=bool)
        begun[starting] = True
        swarm = Onset(battery, self.sending, self.extra_loss)
        for key, model in self._models.items():
            rows = self._groups[key]
            rows = rows[begun[rows]]
            if not len(rows) or not hasattr(model, "start"):
                continue
            own = plugins.is_path(key[1])
            before = battery.copy() if own else battery
            model.start(self.robot[rows], self.magnitude[rows], self.direction[rows], swarm)
            if own:
                fault_models.check_onset(key[1], swarm, before)

    def alters(self, device: str) -> bool:
        """Whether a fault of ``device`` is active now."""
        return self.any and device in self._active_devices

    def commands(self, commands: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Wheel commands as the faulty motors carry them out (``commands`` itself while no motor fault
        is active)."""
        if not self.alters("motors"):
            return commands
        commands = commands.copy()
        self._apply("motors", commands, rng)
        return commands

    def gps(self, gps: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """GPS readings with navigation faults applied (``gps`` itself while none is active)."""
        if not self.alters("gps"):
            return gps
        gps = gps.copy()
        self._apply("gps", gps, rng)
        return gps

    def compass(self, compass: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Compass readings with compass faults applied (wrapped to (-pi, pi]); ``compass`` itself while
        none is active."""
        if not self.alters("compass"):
            return compass
        compass = compass.copy()
        for robots in self._apply("compass", compass, rng):
            compass[robots] = wrap_angle(compass[robots])
        return compass

    def ir(self, ir: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """IR readings with proximity faults applied (``ir`` itself while none is active)."""
        if not self.alters("proximity"):
            return ir
        ir = ir.copy()
        self._apply("proximity", ir, rng)
        return ir

    def broadcast_gps(self, gps: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """The positions robots put in their packets: forgers lie, the rest send their GPS."""
        if not self.alters("radio"):
            return gps
        gps = gps.copy()
        self._apply("radio", gps, rng)
        return gps

    def _apply(self, device: str, values: np.ndarray, rng: np.random.Generator) -> list[np.ndarray]:
        """Let each active model of ``device`` with an ``apply`` alter its robots' ``values`` in place, in
        :attr:`_order`; check what each model of one's own left, and return its robots."""
        struck = []
        for key in self._order[device]:
            rows = self._rows(*key)
            model = self._models[key]
            if not len(rows) or not hasattr(model, "apply"):
                continue
            robots = self.robot[rows]
            model.apply(values, robots, self.magnitude[rows], self.time - self.onset[rows], rng)
            if plugins.is_path(key[1]):
                fault_models.check_output(key[1], device, values, robots)
                struck.append(robots)
        return struck

    def truth(self) -> list[dict[str, Any]]:
        """Ground truth: one row per faulty robot."""
        return [
            {
                "robot": int(self.robot[i]),
                "device": self.device[i],
                "mode": self.mode[i],
                "magnitude": float(self.magnitude[i]),
                "onset_s": float(self.onset[i]),
                "active": bool(self.active[i]),
            }
            for i in range(len(self.robot))
        ]
