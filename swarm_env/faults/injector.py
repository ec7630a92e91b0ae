"""The faults of one episode, applied at the device boundary (thesis 5.3, 7.3, A.5).

A :class:`FaultInjector` turns a scenario's :class:`~swarm_env.faults.spec.FaultSpec` list into
arrays over the faulty robots when an episode starts (drawing robots, onsets and directions from
the env's seeded generator), and then alters each device's reading or command as it crosses the
boundary between robot and world, through each mode's fault model. The ground truth (robot,
device, mode, onset) is kept here, apart from anything robots sense.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from swarm_env import plugins
from swarm_env.faults.models import FaultModel, Onset, Strike, check_onset, check_output
from swarm_env.faults.modes import BUILT_IN
from swarm_env.faults.spec import FaultSpec, model_of
from swarm_env.robot.navigation import wrap_angle

_NO_ROWS = np.zeros(0, dtype=np.intp)
_NO_ROWS.flags.writeable = False
"""The rows of a (device, mode) with no active fault (shared, so read-only)."""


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
        :data:`~swarm_env.faults.modes.BUILT_IN`'s order, then the models of one's own in spec order."""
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

    def update(self, time: float, battery: np.ndarray, rng: np.random.Generator) -> np.ndarray:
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
            self._start(starting, battery, rng)
        return starting

    def _start(self, starting: np.ndarray, battery: np.ndarray, rng: np.random.Generator) -> None:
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
            since_onset = self.time - self.onset[rows]
            model.start(Strike(self.robot[rows], self.magnitude[rows], since_onset, self.direction[rows], rng), swarm)
            if own:
                check_onset(key[1], swarm, before)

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
            model.apply(values, Strike(robots, self.magnitude[rows], self.time - self.onset[rows], self.direction[rows],
                                       rng))
            if plugins.is_path(key[1]):
                check_output(key[1], device, values, robots)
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
