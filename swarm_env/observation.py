"""The per-robot observation: a documented flat vector, or the same fields as a Dict.

Fields, in order (see docs/spaces.md for units and sources):

==================  =====  ==================================================
field               size   meaning
==================  =====  ==================================================
``ir``              8      proximity ps0-ps7, normalised, 1 = touching
``ground``          3      ground reflectance gs0-gs2 in [0, 1]
``gps``             2      sensed position (x, y), metres
``compass``         2      cos and sin of the sensed heading
``camera``          3      red blob: seen (0/1), bearing / half-FOV in [-1, 1]
                           (positive right), apparent width / (2 half-FOV),
                           at most 1
``battery``         1      state of charge in [0, 1]
``radio``           3k     the k nearest direct packets by signal distance:
                           (valid, d_signal m, d_navigation m) each
``diagnosis``       5      only with ``ScenarioConfig.diagnosis_observation``:
                           what the robot knows of the fault protocol
                           (:data:`DIAGNOSIS_FIELDS`)
==================  =====  ==================================================

A disabled sensor's field reads zeros. The GPS reports positions within one
arena size around the arena (:func:`gps_bounds`; a reading beyond saturates,
as a device's numeric range does), so every distance between two readings
is at most ``max_distance``; signal distances saturate there too. Every
field is therefore bounded and every observation lies in its space.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numba
import numpy as np
from gymnasium import spaces

from swarm_env import compiled
from swarm_env.config import ScenarioConfig
from swarm_env.robot import epuck

RADIO_FIELDS = ("valid", "d_signal", "d_navigation")
DIAGNOSIS_FIELDS = ("suspects", "announced", "mitigating", "target_distance", "target_bearing")
"""The optional ``diagnosis`` field: how many robots this robot suspects now, whether the swarm has
announced it faulty, whether it is a mitigator at work, and, for a mitigator, the distance (m) and the
bearing (over pi, positive right) at which it estimates the faulty robot it deals with."""


def gps_bounds(arena_size: float) -> tuple[float, float]:
    """The GPS's reporting range on each axis: one arena size beyond each wall."""
    return -arena_size, 2.0 * arena_size


def max_distance(arena_size: float) -> float:
    """The largest distance between two GPS readings; signal distances saturate here too."""
    low, high = gps_bounds(arena_size)
    return float(np.sqrt(2.0) * (high - low))


@dataclass(frozen=True)
class Field:
    """One named slice of the flat observation."""

    name: str
    start: int
    size: int
    low: np.ndarray
    high: np.ndarray

    @property
    def slice(self) -> slice:
        return slice(self.start, self.start + self.size)


class ObservationLayout:
    """Where each field sits in the flat vector, and the matching spaces."""

    def __init__(self, config: ScenarioConfig) -> None:
        k = config.radio.summary_k
        gps_low, gps_high = gps_bounds(config.arena_size)
        far = max_distance(config.arena_size)
        radio_low = np.tile([0.0, 0.0, 0.0], k)
        radio_high = np.tile([1.0, far, far], k)
        specs = [
            ("ir", np.zeros(epuck.N_IR), np.ones(epuck.N_IR)),
            ("ground", np.zeros(epuck.N_GROUND), np.ones(epuck.N_GROUND)),
            ("gps", np.full(2, gps_low), np.full(2, gps_high)),
            ("compass", np.full(2, -1.0), np.ones(2)),
            ("camera", np.array([0.0, -1.0, 0.0]), np.ones(3)),
            ("battery", np.zeros(1), np.ones(1)),
            ("radio", radio_low, radio_high),
        ]
        self.base_size = sum(len(low) for _, low, _ in specs)
        """The size of the fields the sensors fill (all but ``diagnosis``)."""
        if config.diagnosis_observation:
            specs.append(("diagnosis", np.array([0.0, 0.0, 0.0, 0.0, -1.0]),
                          np.array([float(config.n_robots - 1), 1.0, 1.0, far, 1.0])))
        fields = []
        start = 0
        for name, low, high in specs:
            fields.append(Field(name, start, len(low), low, high))
            start += len(low)
        self.fields = {f.name: f for f in fields}
        self.slices = {f.name: f.slice for f in fields}
        """Each field's slice of the flat vector, built once (controllers slice observations every step)."""
        self.size = start
        self.low = np.concatenate([f.low for f in fields]).astype(np.float32)
        self.high = np.concatenate([f.high for f in fields]).astype(np.float32)
        self.summary_k = k

    def box(self) -> spaces.Box:
        """The flat observation space of one robot."""
        return spaces.Box(self.low, self.high, dtype=np.float32)

    def dict_space(self) -> spaces.Dict:
        """The same fields as a Dict space."""
        return spaces.Dict(
            {
                name: spaces.Box(f.low.astype(np.float32), f.high.astype(np.float32), dtype=np.float32)
                for name, f in self.fields.items()
            }
        )

    def as_dict(self, row: np.ndarray) -> dict[str, np.ndarray]:
        """Split one robot's flat vector into its fields."""
        return {name: row[f.slice] for name, f in self.fields.items()}


class Readings(NamedTuple):
    """The sensor fields of the observation, arrays over robots: IR (N, 8), ground (N, 3), GPS (N, 2),
    the compass as ``cos + i sin`` (N,) and the camera (N, 3). The kernels take it as a plain tuple."""

    ir: np.ndarray
    ground: np.ndarray
    gps: np.ndarray
    pointing: np.ndarray
    camera: np.ndarray


class Heard(NamedTuple):
    """What the radio field reads of the inbox (N, capacity): which slots hold a packet, its hops, its
    signal-strength distance and the position its sender broadcast (N, capacity, 2)."""

    valid: np.ndarray
    hops: np.ndarray
    d_signal: np.ndarray
    sender_gps: np.ndarray


def flat(layout: ObservationLayout, readings: tuple, charge: np.ndarray, radio: np.ndarray,
         powered: np.ndarray) -> np.ndarray:
    """The sensors' part (N, ``layout.base_size``) of the flat float32 observations, from each field's
    values (``readings`` a :class:`Readings`, a disabled sensor's as zeros), zeroed for unpowered robots:
    a compiled kernel unless ``SWARM_ENV_COMPILED=0``."""
    if compiled.ENABLED:
        obs = np.empty((len(powered), layout.base_size), dtype=np.float32)
        _flat_into(tuple(readings), charge, radio, powered, obs)
        return obs
    return flat_numpy(layout, readings, charge, radio, powered)


def flat_numpy(layout: ObservationLayout, readings: tuple, charge: np.ndarray, radio: np.ndarray,
               powered: np.ndarray) -> np.ndarray:
    """The numpy reference of :func:`flat`."""
    ir, ground, gps, pointing, camera = readings
    f = layout.fields
    obs = np.zeros((len(powered), layout.base_size), dtype=np.float32)
    obs[:, f["ir"].slice] = ir
    obs[:, f["ground"].slice] = ground
    obs[:, f["gps"].slice] = gps
    obs[:, f["compass"].start] = pointing.real
    obs[:, f["compass"].start + 1] = pointing.imag
    obs[:, f["camera"].slice] = camera
    obs[:, f["battery"].start] = charge
    obs[:, f["radio"].slice] = radio
    obs *= powered[:, None]
    return obs


@numba.njit(cache=True)
def _flat_into(readings: tuple, charge: np.ndarray, radio: np.ndarray, powered: np.ndarray, obs: np.ndarray) -> None:
    """:func:`flat_numpy` as one loop over robots into ``obs`` (N, D) float32, in the fields' fixed order
    (each value rounded to float32, then multiplied by 1 or 0, so an unpowered robot's negative values
    read -0 there too). The caller allocates ``obs``."""
    ir, ground, gps, pointing, camera = readings
    n, size = obs.shape
    row = np.empty(size)
    for i in range(n):
        c = 0
        for j in range(ir.shape[1]):
            row[c] = ir[i, j]
            c += 1
        for j in range(ground.shape[1]):
            row[c] = ground[i, j]
            c += 1
        row[c], row[c + 1] = gps[i, 0], gps[i, 1]
        row[c + 2], row[c + 3] = pointing[i].real, pointing[i].imag
        c += 4
        for j in range(camera.shape[1]):
            row[c] = camera[i, j]
            c += 1
        row[c] = charge[i]
        c += 1
        for j in range(radio.shape[1]):
            row[c] = radio[i, j]
            c += 1
        on = np.float32(1.0) if powered[i] else np.float32(0.0)
        for j in range(size):
            obs[i, j] = np.float32(row[j]) * on
    return obs


def flat_with_summary(
    layout: ObservationLayout, readings: tuple, battery: np.ndarray, capacity: float, far: float, heard: tuple,
    powered: np.ndarray,
) -> np.ndarray:
    """:func:`flat` with the battery field ``battery / capacity`` and the radio field
    :func:`radio_summary` of the inbox (``heard``, a :class:`Heard`; ``layout.summary_k`` packets, seen
    from the readings' GPS), when every
    field is on: one compiled call unless ``SWARM_ENV_COMPILED=0``, equal to the calls one by one."""
    if compiled.ENABLED:
        obs = np.empty((len(powered), layout.base_size), dtype=np.float32)
        _flat_with_summary_into(
            layout.summary_k, tuple(readings), battery, float(capacity), float(far), tuple(heard), powered, obs
        )
        return obs
    summary = radio_summary_numpy(layout.summary_k, far, readings[2], heard)
    return flat_numpy(layout, readings, battery / capacity, summary, powered)


@numba.njit(cache=True)
def _flat_with_summary_into(
    k: int, readings: tuple, battery: np.ndarray, capacity: float, far: float, heard: tuple, powered: np.ndarray,
    obs: np.ndarray,
) -> None:
    """:func:`flat_with_summary`'s kernels, :func:`_radio_summary_compiled` then :func:`_flat_into` (into
    ``obs``), called from compiled code (so their intermediate arrays never go back to Python)."""
    charge = np.empty(battery.shape[0])
    for i in range(battery.shape[0]):
        charge[i] = battery[i] / capacity
    summary = _radio_summary_compiled(k, far, readings[2], heard)
    _flat_into(readings, charge, summary, powered, obs)


def radio_summary(k: int, far: float, gps: np.ndarray, heard: tuple) -> np.ndarray:
    """(N, 3k) summary of the k nearest direct packets (hops == 0) by d_signal: the compiled kernel,
    unless ``SWARM_ENV_COMPILED=0`` (``swarm_env/compiled.py``); ``heard`` is a :class:`Heard`."""
    if compiled.ENABLED:
        return _radio_summary_compiled(k, float(far), gps, tuple(heard))
    return radio_summary_numpy(k, far, gps, heard)


@numba.njit(cache=True)
def _radio_summary_compiled(k: int, far: float, gps: np.ndarray, heard: tuple) -> np.ndarray:
    """:func:`radio_summary_numpy` as one loop over robots, with a stable insertion sort of each inbox's
    direct packets. Packets with a finite ``d_signal`` (all in practice) sort ahead of the empty and
    relayed slots, so only they are sorted; an inbox holding a direct packet whose key is not finite
    sorts all its slots, as the reference does."""
    valid, hops, d_signal, sender_gps = heard
    n, capacity = valid.shape
    out = np.zeros((n, k, len(RADIO_FIELDS)))
    key = np.empty(capacity)
    order = np.empty(capacity, dtype=np.int64)
    for i in range(n):
        used = 0
        whole = False
        for slot in range(capacity):
            if valid[i, slot] and hops[i, slot] == 0:
                key[used], order[used] = d_signal[i, slot], slot
                used += 1
                whole |= not np.isfinite(d_signal[i, slot])
        if whole:
            used = capacity
            for slot in range(capacity):
                key[slot] = d_signal[i, slot] if valid[i, slot] and hops[i, slot] == 0 else np.inf
                order[slot] = slot
        for place in range(1, used):
            moving_key, moving, b = key[place], order[place], place - 1
            while b >= 0 and key[b] > moving_key:
                key[b + 1], order[b + 1] = key[b], order[b]
                b -= 1
            key[b + 1], order[b + 1] = moving_key, moving
        for rank in range(min(k, used)):
            slot = order[rank]
            if valid[i, slot] and hops[i, slot] == 0:
                out[i, rank, 0] = 1.0
                out[i, rank, 1] = min(d_signal[i, slot], far)
                out[i, rank, 2] = np.hypot(sender_gps[i, slot, 0] - gps[i, 0], sender_gps[i, slot, 1] - gps[i, 1])
    return out.reshape(n, k * len(RADIO_FIELDS))


def radio_summary_numpy(k: int, far: float, gps: np.ndarray, heard: tuple) -> np.ndarray:
    """The numpy reference of :func:`radio_summary`."""
    valid, hops, d_signal, sender_gps = heard
    n = len(gps)
    out = np.zeros((n, k, len(RADIO_FIELDS)))
    if k == 0:
        return out.reshape(n, 0)
    direct = valid & (hops == 0)
    key = np.where(direct, d_signal, np.inf)
    order = np.argsort(key, axis=1, kind="stable")[:, :k]
    rows = np.arange(n)[:, None]
    chosen = direct[rows, order]
    offset = sender_gps[rows, order] - gps[:, None, :]
    d_nav = np.hypot(offset[..., 0], offset[..., 1])
    width = order.shape[1]
    out[:, :width, 0] = chosen
    out[:, :width, 1] = np.where(chosen, np.minimum(d_signal[rows, order], far), 0.0)
    out[:, :width, 2] = np.where(chosen, d_nav, 0.0)
    return out.reshape(n, -1)
