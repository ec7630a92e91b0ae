"""The IR, ground, GPS and compass readings and each robot's packet content, in one compiled call.

Each device keeps its own module and kernel (``proximity``, ``ground``,
``navigation``, ``radio.pack``). Called one after another from Python, each
kernel call's overhead is of the order of the work it does at thesis swarm
sizes (docs/architecture.md). When nothing comes between the devices, that is
when the scenario has no fault model (faults change readings between
devices and draw from the generator in between), :func:`read` runs the four
kernels from one compiled call, with one draw of the noise for all of them.
It gives the same numbers, and leaves the generator in the same state, as
the devices read one by one (tested).
"""

from __future__ import annotations

import numba
import numpy as np

from swarm_env import radio
from swarm_env.config import SensorConfig
from swarm_env.physics.zones import ZoneMap
from swarm_env.robot import epuck, ground, navigation, proximity


def read(
    around: proximity.Surroundings,
    pos: np.ndarray,
    heading: np.ndarray,
    gain: np.ndarray,
    zones: ZoneMap,
    collars: np.ndarray,
    collar_radius: float,
    sensors: SensorConfig,
    bounds: tuple[float, float],
    commands: np.ndarray,
    payload: np.ndarray,
    rng: np.random.Generator,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(ir, ground, gps, compass, content)`` as ``proximity.sense``, ``ground.sense``,
    ``navigation.read`` and ``radio.pack`` give them in that order (the arguments are theirs: ``around`` what
    the IR sensors look at, ``pos`` and ``heading`` the true poses)."""
    n = len(heading)
    n_ir = n * epuck.N_IR if sensors.ir_noise > 0.0 else 0
    n_ground = n * epuck.N_GROUND if sensors.ground_noise > 0.0 else 0
    n_navigation = 2 * n * (sensors.gps_sigma > 0.0) + n * (sensors.compass_sigma > 0.0)
    draws = rng.standard_normal(n_ir + n_ground + n_navigation)
    is_circle, centre, half, zone_radius = zones.geometry
    low, high = bounds
    ir, floor, gps, compass = np.empty((n, epuck.N_IR)), np.empty((n, epuck.N_GROUND)), np.empty((n, 2)), np.empty(n)
    content = np.empty((n, radio.content_width(payload.shape[1])))
    _read_into(
        around.kernel_form(), pos, heading, gain, float(sensors.ir_noise), is_circle, centre, half, zone_radius,
        zones.reflectance, collars, float(collar_radius), float(sensors.ground_noise), float(sensors.gps_sigma),
        float(sensors.compass_sigma), float(low), float(high), commands, payload, draws, n_ir, n_ground, ir, floor,
        gps, compass, content,
    )
    return ir, floor, gps, compass, content


@numba.njit(cache=True)
def _read_into(
    around: tuple,
    pos: np.ndarray,
    heading: np.ndarray,
    gain: np.ndarray,
    ir_noise: float,
    is_circle: np.ndarray,
    centre: np.ndarray,
    half: np.ndarray,
    zone_radius: np.ndarray,
    table: np.ndarray,
    collars: np.ndarray,
    collar_radius: float,
    ground_noise: float,
    gps_sigma: float,
    compass_sigma: float,
    low: float,
    high: float,
    commands: np.ndarray,
    payload: np.ndarray,
    draws: np.ndarray,
    n_ir: int,
    n_ground: int,
    ir: np.ndarray,
    floor: np.ndarray,
    gps: np.ndarray,
    compass: np.ndarray,
    content: np.ndarray,
) -> None:
    """:func:`read`'s four device kernels, each given its share of ``draws`` (IR, ground, then
    navigation, in the order the devices read one by one draw them), into the five arrays the caller
    allocates; ``around`` is ``proximity.Surroundings.kernel_form``)."""
    n = heading.shape[0]
    ir_draws = draws[:n_ir].reshape((n if n_ir else 0, epuck.N_IR))
    ground_draws = draws[n_ir : n_ir + n_ground].reshape((n if n_ground else 0, epuck.N_GROUND))
    proximity.sense_into(around, gain, ir_draws, ir_noise, ir)
    position, facing = around[0], around[1]
    ground.sense_into(
        position, facing, is_circle, centre, half, zone_radius, table, collars, collar_radius, ground_draws,
        ground_noise, floor,
    )
    navigation.read_into(pos, heading, gps_sigma, compass_sigma, draws[n_ir + n_ground :], low, high, gps, compass)
    radio.pack_into(gps, compass, commands, ir, payload, content)
