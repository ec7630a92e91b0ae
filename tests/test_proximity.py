"""IR readings follow the Webots lookup table at known distances to a wall and to another robot."""

from __future__ import annotations

import numpy as np
import pytest

from swarm_env.config import SensorConfig
from swarm_env.robot import epuck, proximity
from swarm_env.simulator import Simulator


def _ray(heading: float, pos: tuple[float, float], sensor: int) -> tuple[np.ndarray, np.ndarray]:
    origin, direction = proximity.sensor_rays(np.array([complex(*pos)]), np.exp(1j * np.array([heading])))
    o, d = origin[0, sensor], direction[0, sensor]
    return np.array([o.real, o.imag]), np.array([d.real, d.imag])


def _expected(distance: float) -> float:
    return float(np.interp(distance, epuck.IR_TABLE_DISTANCE, epuck.IR_TABLE_VALUE)) / epuck.IR_MAX_VALUE


def test_sensor_geometry_follows_table_3_2():
    # ps0 looks 17.2 degrees right of forward, ps2 straight right, ps5 straight left.
    assert np.degrees(epuck.IR_BEARING[0]) == pytest.approx(17.2)
    assert np.degrees(epuck.IR_BEARING[2]) == pytest.approx(90.0)
    assert np.degrees(epuck.IR_BEARING[5]) == pytest.approx(-89.9)
    assert (epuck.IR_BEARING[epuck.IR_RIGHT_SIDE] > 0).all() and (epuck.IR_BEARING[epuck.IR_LEFT_SIDE] < 0).all()


@pytest.mark.parametrize("gap", [0.008, 0.01, 0.025, 0.045, 0.065])
def test_wall_reading_matches_table_without_noise(quiet, gap):
    # Robot faces the +x wall; ps0's origin sits 30 mm ahead of the centre.
    x = 1.5 - 0.030 - gap
    sim = Simulator(quiet([(x, 0.75, 0.0)]))
    sim.reset(seed=0)
    origin, direction = _ray(0.0, (x, 0.75), 0)
    distance = (1.5 - origin[0]) / direction[0]
    assert sim.ir[0, 0] == pytest.approx(_expected(distance), rel=1e-9)
    assert sim.ir[0, 0] > sim.ir[0, 3]


def test_wall_reading_noise_is_relative_gaussian(quiet):
    noise = 0.1
    sensors = SensorConfig(ir_noise=noise, ir_gain_spread=0.0, gps_sigma=0.0, compass_sigma=0.0)
    x = 1.5 - 0.030 - 0.02
    sim = Simulator(quiet([(x, 0.75, 0.0)], sensors=sensors))
    sim.reset(seed=1)
    readings = []
    for _ in range(400):
        sim.step(np.zeros((1, 2)))
        readings.append(sim.ir[0, 0])
    origin, direction = _ray(0.0, (x, 0.75), 0)
    expected = _expected((1.5 - origin[0]) / direction[0])
    readings = np.array(readings)
    assert readings.mean() == pytest.approx(expected, rel=4 * noise / np.sqrt(len(readings)))
    assert readings.std() == pytest.approx(noise * expected, rel=0.2)


def _march(origin: np.ndarray, direction: np.ndarray, centre: np.ndarray, radius: float) -> float:
    """Distance along a ray to a circle by bisection (independent of the implementation's algebra)."""
    lo, hi = 0.0, 0.2
    if np.linalg.norm(origin + hi * direction - centre) > radius and np.linalg.norm(origin - centre) > radius:
        samples = np.linspace(0, hi, 2001)
        inside = np.linalg.norm(origin + samples[:, None] * direction - centre, axis=1) <= radius
        if not inside.any():
            return np.inf
        hi = samples[np.argmax(inside)]
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if np.linalg.norm(origin + mid * direction - centre) <= radius:
            hi = mid
        else:
            lo = mid
    return hi


@pytest.mark.parametrize("gap", [0.01, 0.03, 0.05])
def test_robot_reading_matches_table_without_noise(quiet, gap):
    r = epuck.BODY_RADIUS
    a = (0.5, 0.75, 0.0)
    b = (0.5 + 2 * r + gap, 0.76, np.pi)
    sim = Simulator(quiet([a, b]))
    sim.reset(seed=0)
    for sensor in (0, 7, 1, 6):
        origin, direction = _ray(a[2], a[:2], sensor)
        distance = _march(origin, direction, np.array(b[:2]), r)
        assert sim.ir[0, sensor] == pytest.approx(_expected(distance), rel=1e-6), sensor


def test_gain_spread_makes_sensors_differ(quiet):
    sensors = SensorConfig(ir_noise=0.0, ir_gain_spread=0.05, gps_sigma=0.0, compass_sigma=0.0)
    sim = Simulator(quiet([(0.75, 0.75, 0.0)], sensors=sensors))
    sim.reset(seed=3)
    assert np.unique(np.round(sim.ir[0], 12)).size == epuck.N_IR
    assert np.std(sim.ir_gain) == pytest.approx(0.05, rel=0.8)


def test_each_ray_stops_at_its_nearest_wall_or_circle():
    """free_distance_numpy against a brute-force minimum over every candidate circle, many robots at once."""
    rng = np.random.default_rng(4)
    n, arena = 30, 1.0
    position = rng.uniform(0.05, 0.95, n) + 1j * rng.uniform(0.05, 0.95, n)
    facing = np.exp(1j * rng.uniform(-np.pi, np.pi, n))
    viewer = np.sort(rng.integers(0, n, 200))
    centre = rng.uniform(0.0, 1.0, 200) + 1j * rng.uniform(0.0, 1.0, 200)
    radius = rng.uniform(0.01, 0.05, 200)
    got = proximity.free_distance_numpy(position, facing, arena, viewer, centre, radius)
    origin, direction = proximity.sensor_rays(position, facing)
    expected = proximity.wall_distance(origin, direction, arena)
    for p in range(len(viewer)):
        row = viewer[p]
        one = proximity.circle_distance(origin[[row]], direction[[row]], centre[[p]], radius[[p]])[0]
        expected[row] = np.minimum(expected[row], one)
    assert np.array_equal(got, expected)
    assert np.isfinite(got).all()
