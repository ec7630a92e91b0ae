"""The compiled kernels equal their numpy references bit for bit, so trajectories do not depend on them."""

from __future__ import annotations

import functools
from collections.abc import Callable

import numba
import numpy as np
import pytest

import swarm_env
from swarm_env import compiled, neighbours, observation, odometry, radio
from swarm_env.agents import forager, forager_rules, messages, perception, transporter, transporter_rules
from swarm_env.agents import wander as wander_agent
from swarm_env.agents.base import Knowledge
from swarm_env.config import EnergyConfig, RadioConfig, ScenarioConfig, ZoneConfig
from swarm_env.errors import ConfigError
from swarm_env.physics import batch_io
from swarm_env.physics.zones import ZoneMap
from swarm_env.robot import actuators, battery, camera, epuck, ground, navigation, proximity, sensing
from swarm_env.simulator import Simulator
from swarm_env.tasks import foraging, transport, wander
from swarm_env.train.episode import controller_for


@numba.njit
def _products(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    out = np.empty_like(a)
    for i in range(a.shape[0]):
        out[i] = compiled.cmul(a[i], b[i])
    return out


def test_the_compiled_complex_multiply_rounds_as_numpy_does():
    rng = np.random.default_rng(0)
    a = rng.normal(size=10_000) + 1j * rng.normal(size=10_000)
    b = rng.normal(size=10_000) + 1j * rng.normal(size=10_000)
    assert np.array_equal(_products(a, b), a * b)


@numba.njit
def _absolutes(z: np.ndarray) -> np.ndarray:
    out = np.empty(z.shape[0])
    for i in range(z.shape[0]):
        out[i] = compiled.cabs(z[i].real, z[i].imag)
    return out


def test_the_compiled_complex_absolute_value_rounds_as_numpy_does():
    assert compiled.ABS_FORM != "other", "numpy's complex abs takes a form no kernel matches on this machine"
    rng = np.random.default_rng(1)
    z = rng.normal(size=10_000) * 10.0 ** rng.integers(-3, 3, 10_000) + 1j * rng.normal(size=10_000)
    z[:3] = [0.0, 3.0, 2.0j]
    assert np.array_equal(_absolutes(z), np.abs(z))


def test_the_libm_probe_holds_over_a_larger_sample():
    """Where the probe lets kernels take ``sin``, ``cos``, ``atan2``, ``asin`` and ``exp``, numpy agrees with
    them on 100,000 fresh arguments too, and the phasor kernel gives numpy's ``exp(1j * angle)``; where it
    does not, the sample shows a difference as well."""
    rng = np.random.default_rng(7)
    x, y = np.concatenate((rng.uniform(-50.0, 50.0, 100_000), [0.0, -0.0])), rng.uniform(-20.0, 20.0, 100_002)
    kernel = np.empty((5, len(x)))
    compiled._libm_math_into(x, y, kernel)
    functions_agree = kernel.tobytes() == compiled.numpy_math(x, y).tobytes()
    assert functions_agree == compiled.LIBM_MATH
    if functions_agree:
        units = np.empty(len(x), dtype=np.complex128)
        compiled._phasors_into(x, units)
        assert units.tobytes() == np.exp(1j * x).tobytes()


@pytest.mark.parametrize("libm", [True, False])
def test_phasors_equal_numpys_complex_exponential_bit_for_bit(monkeypatch, libm):
    """``compiled.phasors`` gives ``np.exp(1j * angle)``'s bits, signed zeros included, through its kernel
    (where the probe allows it) and through numpy."""
    if libm and not compiled.LIBM_MATH:
        pytest.skip("numpy's maths is not libm's on this machine")
    monkeypatch.setattr(compiled, "LIBM_MATH", libm)
    angle = np.concatenate((np.random.default_rng(3).uniform(-10.0, 10.0, 100_000), [0.0, -0.0, np.pi, -np.pi]))
    assert compiled.phasors(angle).tobytes() == np.exp(1j * angle).tobytes()


@pytest.mark.parametrize("one_kernel", [True, False])
@pytest.mark.parametrize("module", ["forager", "transporter"])
def test_the_compiled_controllers_take_one_kernel_exactly_where_the_probe_lets_them(monkeypatch, module, one_kernel):
    """``act`` runs the one-kernel step when ``compiled.LIBM_MATH`` holds and the split one otherwise."""
    controller = forager.Forager() if module == "forager" else transporter.PairTransporter()
    kernels = forager.kernels if module == "forager" else transporter.kernels
    config = swarm_env.scenario_config("Foraging-v0" if module == "forager" else "Transport-v0", n_robots=4)
    sim = Simulator(config)
    obs = sim.reset(0)
    controller.reset(Knowledge.from_config(config), sim.rng)
    monkeypatch.setattr(compiled, "LIBM_MATH", one_kernel)
    for name in ("act", "decide"):
        monkeypatch.setattr(kernels, name, functools.partial(_refuse, name))
    with pytest.raises(_Taken) as taken:
        controller.act(obs, sim.radio.inbox)
    assert taken.value.args == ("act" if one_kernel else "decide",)


class _Taken(Exception):
    """Raised by a stand-in kernel with its name, to see which kernel a step calls first."""


def _refuse(name: str, *args: object) -> None:
    raise _Taken(name)


def _reference_neighbours(centres: np.ndarray, radius: float, dense: bool) -> tuple:
    """Pairs and ``around`` from the numpy references: the distance matrix or the KD-tree."""
    near = neighbours.Neighbours.__new__(neighbours.Neighbours)
    near.n_bodies, near.centres = len(centres), centres
    near.points = centres[:, 0] + 1j * centres[:, 1]
    near._tree, near._matrix = None, None
    return near._pairs_dense(radius) if dense else near._pairs_tree(radius)


@pytest.mark.parametrize("n", [1, 2, 20, 64, 65, 400])
def test_the_compiled_pair_query_equals_both_numpy_references(n):
    rng = np.random.default_rng(n)
    centres = rng.uniform(0.0, np.sqrt(n * 0.225), size=(n, 2))
    centres[n // 2 :] = np.round(centres[n // 2 :], 1)
    near = neighbours.Neighbours(centres, 0.4)
    assert neighbours.USE_KERNELS
    for dense in (True, False):
        reference = _reference_neighbours(centres, 0.4, dense)
        assert all(np.array_equal(a, b) for a, b in zip((near.src, near.dst, near.dist), reference, strict=True))
    if n > 1:
        bodies = np.array([0, n - 1])
        matrix = np.abs(near.points[None, :] - near.points[:, None])
        np.fill_diagonal(matrix, np.inf)
        expected = np.nonzero(matrix[bodies] <= 1.0)
        if n <= neighbours.DENSE_LIMIT:
            assert all(np.array_equal(a, b) for a, b in zip(near.around(bodies, 1.0), expected, strict=True))


def test_the_compiled_complex_centres_equal_numpys_signed_zeros_and_all():
    rng = np.random.default_rng(15)
    centres = rng.normal(size=(20_000, 2)) * 10.0 ** rng.integers(-300, 300, (20_000, 2))
    centres[:16] = [[x, y] for x in (0.0, -0.0, 1.0, -1.0) for y in (0.0, -0.0, 2.0, -2.0)]
    centres[16:19] = [[np.inf, 1.0], [1.0, -np.inf], [-np.inf, -0.0]]
    points = np.empty(len(centres), dtype=complex)
    neighbours._points_into(centres, points)
    assert points.tobytes() == (centres[:, 0] + 1j * centres[:, 1]).tobytes()


def test_pair_buffers_grow_when_full_and_are_overwritten_by_the_next_query():
    rng = np.random.default_rng(3)
    crowded, spread = rng.uniform(0.0, 0.3, size=(40, 2)), rng.uniform(0.0, 6.0, size=(40, 2))
    fresh = [neighbours.Neighbours(centres, 0.4) for centres in (crowded, spread)]
    buffers = neighbours.PairBuffers(40)
    buffers._grow(5)
    assert len(fresh[0].src) > 5
    for centres, expected in zip((crowded, spread), fresh, strict=True):
        near = neighbours.Neighbours(centres, 0.4, buffers)
        assert all(np.array_equal(a, b) for a, b in zip((near.src, near.dst, near.dist, near.points),
                                                        (expected.src, expected.dst, expected.dist, expected.points),
                                                        strict=True))
    assert len(buffers.src) >= 2 * len(fresh[0].src) and np.shares_memory(near.src, buffers.src)
    with pytest.raises(ValueError, match="centres: 3 bodies, but the buffers hold 40"):
        neighbours.Neighbours(crowded[:3], 0.4, buffers)


def test_the_compiled_pair_query_handles_a_spread_out_swarm():
    centres = np.array([[0.0, 0.0], [0.3, 0.0], [5000.0, 0.0], [5000.0, 0.2]])
    near = neighbours.Neighbours(centres, 0.4)
    assert list(zip(near.src.tolist(), near.dst.tolist(), strict=True)) == [(0, 1), (1, 0), (2, 3), (3, 2)]


def _ir_scene(rng: np.random.Generator, n: int, size: float) -> tuple:
    """Robots and cylinders, a quarter of the robots overlapping others, one against the west wall facing
    it, some facing along the axes, with their pair query at the simulator's radius."""
    n_objects = max(1, n // 4)
    centres = rng.uniform(0.0, size, (n + n_objects, 2))
    centres[: n // 4] = rng.uniform(0.0, 0.05, (n // 4, 2)) + centres[n // 4 : n // 2]
    centres[n : n + n_objects // 2] = centres[n // 2 : n // 2 + n_objects // 2] + rng.uniform(0.08, 0.1, 2)
    heading = rng.uniform(-np.pi, np.pi, n)
    heading[1:4] = [0.0, np.pi / 2, -np.pi / 2]
    centres[0], heading[0] = (0.0, size / 2), np.pi
    radius = np.concatenate((np.full(n, 0.0375), rng.uniform(0.03, 0.06, n_objects)))
    near = neighbours.Neighbours(centres, 0.4)
    return near.points[:n], np.exp(1j * heading), size, near, proximity.REACH + 0.06, radius


@pytest.mark.parametrize(("n", "size"), [(4, 1.5), (12, 1.5), (100, 5.0), (400, 10.0)])
@pytest.mark.parametrize("noise", [0.0, 0.05])
def test_the_compiled_ir_kernel_equals_the_numpy_path(monkeypatch, n, size, noise):
    rng = np.random.default_rng(n)
    for _ in range(5):
        scene = _ir_scene(rng, n, size)
        gain = 1.0 + 0.05 * rng.standard_normal((n, 8))
        readings = []
        for enabled in (True, False):
            monkeypatch.setattr(compiled, "ENABLED", enabled)
            readings.append(proximity.sense(*scene, gain, noise, np.random.default_rng(7)))
        compiled_, reference = readings
        assert (reference > 0.5).any() and (reference < 0.1).any()
        assert np.array_equal(compiled_, reference)


def test_the_compiled_ir_lookup_equals_numpys_interp():
    rng = np.random.default_rng(8)
    table = epuck.IR_TABLE_DISTANCE
    distances = np.concatenate((
        rng.uniform(-0.01, 0.1, 20_000), table, np.nextafter(table, 1.0), np.nextafter(table, -1.0),
        [np.inf, -np.inf, -0.0, np.nan],
    ))
    ours = np.array([proximity._raw_value_compiled(d) for d in distances])
    assert np.array_equal(ours, proximity.raw_value(distances), equal_nan=True)


@pytest.mark.parametrize("k", [0, 1, 4, 20])
def test_the_compiled_radio_summary_equals_the_numpy_reference(k):
    rng = np.random.default_rng(k)
    n, capacity = 30, 16
    valid = rng.random((n, capacity)) < 0.6
    valid[0] = False
    hops = rng.integers(0, 3, (n, capacity)) * (rng.random((n, capacity)) < 0.3)
    d_signal = rng.uniform(0.0, 0.5, (n, capacity))
    d_signal[1, :8] = 0.25
    valid[1, :8], hops[1, :8] = True, 0
    d_signal[2, [3, 9]], valid[2, [3, 9]], hops[2, [3, 9]] = np.inf, [True, False], 0
    gps, sender_gps = rng.uniform(0, 5, (n, 2)), rng.uniform(0, 5, (n, capacity, 2))
    args = (k, 0.45, gps, (valid, hops, d_signal, sender_gps))
    reference = observation.radio_summary_numpy(*args)
    assert reference.shape == (n, 3 * k)
    assert np.array_equal(observation._radio_summary_compiled(*args), reference)


@pytest.mark.parametrize("noise", [0.0, 0.2])
def test_the_compiled_ground_kernel_equals_the_numpy_path(monkeypatch, noise):
    config = swarm_env.scenario_config("Transport-v0")
    zones = ZoneMap((*config.zones, ZoneConfig("strip", "rect", (2.5, 0.3), size=(5.0, 0.6), reflectance=0.2)), 0.9)
    rng = np.random.default_rng(0)
    n = 500
    position = rng.uniform(0.0, 5.0, n) + 1j * rng.uniform(0.0, 5.0, n)
    position[:100] = 4.25 + 0.75j + 0.5 * np.exp(1j * rng.uniform(0, 2 * np.pi, 100))
    facing = np.exp(1j * rng.uniform(-np.pi, np.pi, n))
    collars = np.column_stack((position[100:110].real, position[100:110].imag)) + rng.normal(0, 0.03, (10, 2))
    readings = []
    for enabled in (True, False):
        monkeypatch.setattr(compiled, "ENABLED", enabled)
        readings.append(ground.sense(position, facing, zones, collars, 0.06, noise, np.random.default_rng(1)))
    compiled_, reference = readings
    if noise:
        assert (reference == 0.0).any() and (reference == 1.0).any()
    else:
        assert len(np.unique(reference)) == 5, "floor, three zones and collars all appear"
    assert np.array_equal(compiled_, reference)


def test_the_compiled_zone_test_equals_the_numpy_reference():
    """Random points, points on the edges and the transport and foraging zones together."""
    zones = ZoneMap((*swarm_env.scenario_config("Transport-v0").zones,
                     *swarm_env.scenario_config("Foraging-v0").zones), 0.9)
    rng = np.random.default_rng(3)
    points = rng.uniform(-0.5, 5.5, (20_000, 2))
    edge = 4.25 + 0.75j + 0.5 * np.exp(1j * rng.uniform(0, 2 * np.pi, 2000))
    points[:2000] = np.column_stack((edge.real, edge.imag))
    points[2000:2100, 1] = 1.3
    compiled_ = zones.contains(points)
    reference = zones.contains_numpy(points)
    assert reference.any(axis=0).all() and not reference.all(axis=0).any()
    assert np.array_equal(compiled_, reference)
    assert zones.contains(points[:0]).shape == (0, 3)
    assert ZoneMap((), 0.9).contains(points[:5]).shape == (5, 0)


def _scattered_bookkeeping(monkeypatch, scenario: str, task_class: type, arena: float, seed: int, steps: int):
    """Step a kernel task and a numpy twin over objects scattered afresh across the arena each step, so
    they enter the zones in every order; asserts the rewards and completion agree and yields both tasks
    after each step."""
    sim = Simulator(swarm_env.scenario_config(scenario))
    sim.reset(0)
    rng = np.random.default_rng(seed)
    tasks = [task_class(), task_class()]
    for task in tasks:
        task.reset(sim.task_view)
    for step in range(steps):
        sim.world.object_pos = rng.uniform(0.0, arena, sim.world.object_pos.shape)
        sim.time = step * 0.064
        rewards = []
        for task, enabled in zip(tasks, (True, False), strict=True):
            monkeypatch.setattr(compiled, "ENABLED", enabled)
            rewards.append(task.step(sim.task_view))
        assert np.array_equal(*rewards)
        assert np.array_equal(tasks[0].delivery_time, tasks[1].delivery_time, equal_nan=True)
        assert tasks[0].completed == tasks[1].completed
        yield tasks


def test_the_compiled_transport_bookkeeping_equals_the_numpy_reference(monkeypatch):
    """Containers scattered afresh each step: the same loads, collections, times and rewards both ways."""
    partial = False
    for fast, reference in _scattered_bookkeeping(monkeypatch, "Transport-v0", transport.TransportTask, 5.0, 5, 400):
        assert np.array_equal(fast.loaded, reference.loaded)
        assert np.array_equal(fast.collected, reference.collected)
        partial |= reference.loaded.sum() > reference.collected.sum() > 0
    assert partial and reference.completed


def test_the_compiled_foraging_bookkeeping_equals_the_numpy_reference(monkeypatch):
    """Cylinders scattered afresh each step: the same deliveries, times, rewards and completion both ways."""
    for fast, reference in _scattered_bookkeeping(monkeypatch, "Foraging-v0", foraging.ForagingTask, 1.5, 13, 300):
        assert np.array_equal(fast.delivered, reference.delivered)
        assert reference.completed == bool(reference.delivered.all())
    assert reference.completed


def test_the_compiled_gps_noise_fault_equals_the_numpy_one(monkeypatch):
    """The thesis's GPS fault on 5 of 30 robots, with bias and drift faults beside it: the same readings
    and the same draws both ways."""
    from swarm_env.faults import FaultInjector, FaultSpec

    specs = (
        FaultSpec("gps", "noise", magnitude=1.3, count=5),
        FaultSpec("gps", "bias", count=2),
        FaultSpec("gps", "drift", count=2),
    )
    injector = FaultInjector(specs, 30)
    injector.reset(np.random.default_rng(16))
    injector.update(0.0, np.ones(30))
    gps = np.random.default_rng(17).uniform(0.0, 5.0, (30, 2))
    for step in range(50):
        injector.update(0.064 * step, np.ones(30))
        readings = []
        for enabled in (True, False):
            monkeypatch.setattr(compiled, "ENABLED", enabled)
            rng = np.random.default_rng(step)
            readings.append((injector.gps(gps, rng).tobytes(), rng.random()))
        assert readings[0] == readings[1]
    assert readings[0][0] != gps.tobytes()


def test_one_call_sensing_under_faults_equals_the_devices_read_one_by_one():
    """A swarm with a fault of every kind, their onsets spread over the run: sensing in one call (with the
    GPS and compass faults after it, and the devices one by one while a proximity fault is active) gives
    the trajectory that reading every device one by one gives, bit for bit."""
    faults = [
        {"device": "gps", "mode": mode, "count": 1, "onset": "uniform", "onset_time": 8.0}
        for mode in ("noise", "bias", "drift", "freeze")
    ] + [
        {"device": "compass", "mode": "bias", "count": 1, "onset": "fixed", "onset_time": 3.0},
        {"device": "compass", "mode": "stuck", "count": 1, "onset": "fixed", "onset_time": 5.0},
        {"device": "motors", "mode": "gain", "count": 1, "onset": "fixed", "onset_time": 2.0},
        {"device": "radio", "mode": "forge", "count": 1, "onset": "fixed", "onset_time": 4.0},
        {"device": "proximity", "mode": "random", "count": 1, "onset": "fixed", "onset_time": 12.0},
    ]
    config = swarm_env.scenario_config("Foraging-v0", n_robots=12, faults=faults, detector={})
    traces = []
    for one_call in (True, False):
        sim = Simulator(config)
        sim._body_sensors_on = one_call
        obs = sim.reset(8)
        actions = np.random.default_rng(8).uniform(-1.0, 1.0, (12, 2))
        trace = [obs]
        for _ in range(260):
            obs, *_ = sim.step(actions)
            trace += [obs, sim._content.copy()]
        traces.append((trace, [(e.kind, e.robot, e.time) for e in sim.events], sim.rng.random()))
    (fast, fast_events, fast_next), (reference, reference_events, reference_next) = traces
    assert all(a.tobytes() == b.tobytes() for a, b in zip(fast, reference, strict=True))
    assert fast_events == reference_events and fast_next == reference_next
    assert sim.faults.active.all() and len(reference_events) > 0


@pytest.mark.parametrize(("gps_sigma", "compass_sigma"), [(0.0, 0.0), (0.02, 0.0), (0.0, 0.05), (0.5, 0.05)])
def test_the_compiled_gps_and_compass_equal_the_numpy_path(monkeypatch, gps_sigma, compass_sigma):
    rng = np.random.default_rng(2)
    pos = rng.uniform(-0.5, 2.0, (300, 2))
    heading = np.concatenate((rng.uniform(-4 * np.pi, 4 * np.pi, 296), [np.pi, -np.pi, 0.0, 3 * np.pi]))
    readings = []
    for enabled in (True, False):
        monkeypatch.setattr(compiled, "ENABLED", enabled)
        generator = np.random.default_rng(3)
        readings.append((*navigation.read(pos, heading, gps_sigma, compass_sigma, generator, (-1.5, 3.0)), generator))
    (gps, compass, after), (gps_ref, compass_ref, after_ref) = readings
    assert np.array_equal(gps, gps_ref) and np.array_equal(compass, compass_ref)
    assert after.random() == after_ref.random(), "both paths take the same number of draws"
    if gps_sigma == 0.5:
        assert (gps_ref == -1.5).any() and (gps_ref == 3.0).any()


@pytest.mark.parametrize("noise", [True, False])
def test_one_call_sensing_equals_the_devices_read_one_by_one(noise):
    """``sensing.read`` against ``proximity.sense``, ``ground.sense``, ``navigation.read`` and ``radio.pack``
    called in turn, in a transport scene: the same readings, packets and generator state."""
    overrides = {} if noise else {"sensors": {"ir_noise": 0.0, "ground_noise": 0.0, "gps_sigma": 0.0,
                                              "compass_sigma": 0.0}}
    sim = Simulator(swarm_env.scenario_config("Transport-v0", **overrides))
    sim.reset(2)
    for _ in range(40):
        sim.step(np.random.default_rng(0).uniform(-1, 1, (sim.n_robots, 2)))
    world, cfg = sim.world, sim.config
    near = neighbours.Neighbours(np.concatenate((world.robot_pos, world.object_pos)), sim._query_radius)
    position = near.points[: sim.n_robots]
    collar_radius = cfg.objects.radius + cfg.objects.collar_width
    commands, payload = sim.commands, np.random.default_rng(1).normal(size=sim.payload.shape)
    rngs = [np.random.default_rng(7), np.random.default_rng(7)]
    together = sensing.read(
        position, world.robot_facing, world.robot_pos, world.robot_angle, cfg.arena_size, near, sim._ir_reach,
        sim._radius, sim.ir_gain, sim.zones, world.object_pos, collar_radius, cfg.sensors, sim._gps_bounds,
        commands, payload, rngs[0],
    )
    s, rng = cfg.sensors, rngs[1]
    ir = proximity.sense(position, world.robot_facing, cfg.arena_size, near, sim._ir_reach, sim._radius, sim.ir_gain,
                         s.ir_noise, rng)
    floor = ground.sense(position, world.robot_facing, sim.zones, world.object_pos, collar_radius, s.ground_noise, rng)
    gps, compass = navigation.read(world.robot_pos, world.robot_angle, s.gps_sigma, s.compass_sigma, rng,
                                   sim._gps_bounds)
    one_by_one = (ir, floor, gps, compass, radio.pack(gps, compass, commands, ir, payload))
    assert all(np.array_equal(a, b) for a, b in zip(together, one_by_one, strict=True))
    assert rngs[0].random() == rngs[1].random()


def test_the_compiled_motion_window_equals_the_numpy_reference():
    """Random totals with exact and signed zeros: the same difference rows and complex values, bit for bit."""
    from swarm_env.detection import tables
    from swarm_env.detection.motion import window_into

    rng = np.random.default_rng(8)
    history = rng.normal(0.0, 1.0, (12, len(tables.TOTALS), 500))
    history[:, :, :50] = 0.0
    history[3, :, 50:100] = -0.0
    history[7, :, 100:150] = history[2, :, 100:150]
    for newest, oldest in ((7, 2), (3, 7), (2, 3), (0, 11)):
        delta = history[newest] - history[oldest]
        moved = delta[tables.GPS_X] + 1j * delta[tables.GPS_Y]
        predicted = delta[tables.PREDICTED_X] + 1j * delta[tables.PREDICTED_Y]
        reference = (delta, moved, predicted, moved * np.conj(predicted))
        got = (np.full_like(delta, np.nan), *(np.full_like(moved, np.nan) for _ in range(3)))
        window_into(history, newest, oldest, got)
        for a, b in zip(got, reference, strict=True):
            assert a.tobytes() == b.tobytes()


def test_the_compiled_odometry_equals_the_numpy_reference(monkeypatch):
    rng = np.random.default_rng(4)
    n = 50
    pos_before, pos, gps_before, gps = (rng.normal(0.0, 1.0, (n, 2)) for _ in range(4))
    powered = rng.random(n) < 0.7
    totals = []
    for enabled in (True, False):
        monkeypatch.setattr(compiled, "ENABLED", enabled)
        distance, gps_distance = np.full(n, 2.0), np.full(n, 3.0)
        odometry.advance(pos_before, pos, gps_before, gps, powered, distance, gps_distance)
        totals.append((distance, gps_distance))
    (distance, gps_distance), (distance_ref, gps_distance_ref) = totals
    assert (gps_distance_ref == 3.0).sum() == (~powered).sum() and (distance_ref > 2.0).all()
    assert np.array_equal(distance, distance_ref) and np.array_equal(gps_distance, gps_distance_ref)


def test_the_compiled_packing_motion_and_wander_reward_equal_their_numpy_references():
    rng = np.random.default_rng(6)
    n = 40
    gps, compass = rng.uniform(-1.5, 3.0, (n, 2)), rng.uniform(-np.pi, np.pi, n)
    wheels_, ir, payload = rng.uniform(-1.0, 1.0, (n, 2)), rng.random((n, 8)), rng.normal(0.0, 1.0, (n, 6))
    wheels_[:5] = [[1.0, 1.0], [-1.0, 1.0], [0.0, -0.0], [-0.3, -0.7], [0.25, 0.25]]
    powered = rng.random(n) < 0.7
    powered[3] = False
    packed = radio.pack_numpy(gps, compass, wheels_, ir, payload)
    assert np.array_equal(radio.pack(gps, compass, wheels_, ir, payload), packed)
    assert np.array_equal(packed[:, radio.IR], ir) and np.array_equal(packed[:, radio.PAYLOAD_START :], payload)
    motion = actuators.body_motion_numpy(wheels_, 0.13, 0.052)
    out = np.full(n, np.nan), np.full(n, np.nan)
    assert actuators.body_motion(wheels_, 0.13, 0.052, out) is out
    assert all(np.array_equal(a, b) for a, b in zip(out, motion, strict=True))
    reward = wander.fitness_numpy(wheels_, ir, powered)
    assert np.signbit(reward[3]) and (reward[powered] != 0).all()
    assert np.array_equal(wander._fitness_compiled(wheels_, ir, powered).view(np.uint64), reward.view(np.uint64))


def test_the_compiled_command_check_finds_the_same_first_bad_entry():
    rng = np.random.default_rng(9)
    found = set()
    for trial in range(300):
        commands = rng.uniform(-1.0, 1.0, (12, 2))
        commands[0] = [1.0, -1.0]
        for _ in range(trial % 3):
            commands[rng.integers(12), rng.integers(2)] = rng.choice([np.nan, np.inf, -1.0000001, 3.0])
        bad = actuators.first_bad_numpy(commands)
        found.add(bad)
        assert actuators._first_bad_compiled(commands) == bad
    assert -1 in found and len(found) > 10


def test_the_compiled_masked_commands_equal_the_numpy_product_and_refuse_the_same_entry(monkeypatch):
    """The check and the stopped robots' zeros in one call: the same bits (a stopped robot's negative
    command reads -0 both ways) and the same error for the same first bad entry."""
    rng = np.random.default_rng(10)
    for trial in range(200):
        commands = rng.uniform(-1.0, 1.0, (12, 2))
        moving = rng.random(12) < 0.6
        if trial % 4 == 3:
            commands[rng.integers(12), rng.integers(2)] = rng.choice([np.nan, 1.5, -np.inf])
        outcomes = []
        for enabled in (True, False):
            monkeypatch.setattr(compiled, "ENABLED", enabled)
            try:
                outcomes.append(actuators.moving_commands(commands, 12, moving).tobytes())
            except ConfigError as error:
                outcomes.append(str(error))
        assert outcomes[0] == outcomes[1]
        if trial % 4 == 3:
            assert outcomes[0].startswith("actions[")
    masked = actuators.moving_commands(-np.ones((3, 2)), 3, np.array([True, False, True]))
    assert np.signbit(masked[1]).all() and (masked[1] == 0.0).all()


def test_the_compiled_finite_check_finds_the_same_first_bad_entry(monkeypatch):
    rng = np.random.default_rng(11)
    found = set()
    for trial in range(200):
        values = rng.normal(size=(int(rng.integers(0, 15)), int(rng.integers(1, 7))))
        for _ in range(trial % 3):
            if values.size:
                values[rng.integers(values.shape[0]), rng.integers(values.shape[1])] = rng.choice([np.nan, np.inf])
        answers = []
        for enabled in (True, False):
            monkeypatch.setattr(compiled, "ENABLED", enabled)
            answers.append(compiled.first_non_finite(values))
            answers.append(compiled.first_non_finite(values.T))
        assert answers[:2] == answers[2:]
        found.add(answers[0])
    assert -1 in found and len(found) > 10


def test_the_compiled_motion_write_fills_the_buffer_as_numpy_does(monkeypatch):
    sim = Simulator(ScenarioConfig(n_robots=5, task="wander", starts=None, arena_size=1.0))
    sim.reset(0)
    world, rng = sim.world, np.random.default_rng(10)
    velocity, spin = rng.normal(0.0, 0.1, 5) + 1j * rng.normal(0.0, 0.1, 5), rng.normal(0.0, 1.0, 5)
    buffers = []
    for enabled in (True, False):
        monkeypatch.setattr(compiled, "ENABLED", enabled)
        world.table._motion[:] = np.nan
        world.table.write_motion(world.control_rows, velocity, spin)
        buffers.append(world.table._motion.copy())
    assert not np.isnan(buffers[1]).any() and np.array_equal(buffers[0], buffers[1])


def test_the_compiled_impulse_sums_equal_the_numpy_reference():
    rng = np.random.default_rng(0)
    tracked = rng.choice(np.arange(1000, 2000), 40, replace=False)
    order = np.argsort(tracked, kind="stable")
    ids = rng.choice(np.concatenate((tracked, [0, 5, 2500])), (300, 2))
    impulses = rng.normal(0.0, 0.01, (300, 2))
    args = (ids, impulses, tracked[order], order, 40)
    reference = batch_io.impulse_sums_numpy(*args)
    assert (reference > 0).sum() > 30
    assert np.array_equal(batch_io._impulse_sums_compiled(*args), reference)


def test_the_compiled_contact_loads_equal_the_impulse_sums_divided_as_numpy_divides(monkeypatch):
    """Robots driven into the walls, the cylinders and each other in the foraging arena: the load
    fractions the battery reads, from the one-call kernel and from the numpy path."""
    sim = Simulator(swarm_env.scenario_config("Foraging-v0", n_robots=12))
    sim.reset(0)
    world = sim.world
    touched = 0
    for _ in range(250):
        sim.step(np.ones((12, 2)))
        loads = []
        for enabled in (True, False):
            monkeypatch.setattr(compiled, "ENABLED", enabled)
            loads.append(world.contact_load(0.032, 0.25))
        assert np.array_equal(*loads)
        assert np.array_equal(loads[1], world.contact_force(0.032) / 0.25)
        touched = max(touched, int(np.count_nonzero(loads[0])))
    assert touched >= 4


def test_the_native_batch_calls_read_and_write_what_pymunks_public_functions_do(monkeypatch):
    """Two copies of one run, one through :class:`batch_io._SpaceCall`'s prebuilt C calls and one through
    ``pymunk.batch``'s public functions: the same body states, contacts and motion buffers, step by step."""
    if not batch_io._NATIVE:
        pytest.skip("this pymunk does not expose what the native calls need")
    runs = []
    for native in (True, False):
        monkeypatch.setattr(batch_io, "_NATIVE", native)
        sim = Simulator(swarm_env.scenario_config("Foraging-v0", n_robots=12))
        sim.reset(3)
        actions = np.random.default_rng(3).uniform(-1.0, 1.0, (12, 2))
        trace = []
        for _ in range(200):
            sim.step(actions)
            table = sim.world.table
            trace += [table.state.copy(), table.contact_impulses(), table._motion.copy()]
        runs.append(trace)
    assert all(a.tobytes() == b.tobytes() for a, b in zip(*runs, strict=True))
    assert max(np.count_nonzero(impulses) for impulses in runs[0][1::3]) >= 2


def _hearsay_state(detector) -> tuple[np.ndarray, ...]:
    return (detector.report_by.copy(), detector.report_step.copy(), detector.rumoured.copy(),
            detector.pairs.copy(), detector.announced.copy())


def _track_state(detector) -> tuple[np.ndarray, ...]:
    return (detector.last_sent.copy(), detector.heard_step.copy(), detector.jump_run.copy(),
            detector.jumped.copy(), detector.announced.copy())


def _detector_trace(config, seed: int, steps: int, state=_hearsay_state) -> tuple[list[tuple[np.ndarray, ...]], list]:
    """``state(detector)`` after every step of a run with random wheel speeds (new ones every 50 steps), and
    the run's events."""
    sim = Simulator(config)
    sim.reset(seed)
    out = []
    for step in range(steps):
        if step % 50 == 0:
            actions = np.random.default_rng(seed + step).uniform(0.2, 1.0, (config.n_robots, 2))
        sim.step(actions)
        out.append(state(sim.detector))
    return out, list(sim.events)


@pytest.mark.parametrize(("rule", "confirmations"), [("relayed", 1), ("relayed", 2), ("witness", 1), ("clearing", 1)])
def test_the_compiled_hearsay_and_confirmation_equal_the_numpy_ones(monkeypatch, rule, confirmations):
    """GPS biases near the tolerance with the 0.4 m radio: suspicions stand for a while (briefly under the
    clearing rule), waiting for a second accuser, and their reports travel between robots that trust each
    other. Every step's report tables, suspicion pairs and announcements, and every event, match."""
    faults = [{"device": "gps", "mode": "bias", "magnitude": 0.15, "count": 3, "onset": "uniform",
               "onset_time": 20.0},
              {"device": "radio", "mode": "forge", "magnitude": 1.0, "count": 1, "onset": "fixed", "onset_time": 5.0}]
    detector = {"confirmation": rule, "confirmations": confirmations}
    config = swarm_env.scenario_config("Wander-v0", n_robots=12, faults=faults, detector=detector)
    fast, fast_events = _detector_trace(config, 0, 1500)
    monkeypatch.setattr(compiled, "ENABLED", False)
    reference, reference_events = _detector_trace(config, 0, 1500)
    assert sum(len(state[3]) > 0 for state in reference) > (5 if rule == "clearing" else 100), "suspicions stood"
    assert any(e.kind == "confirmation" for e in reference_events)
    assert any(e.device == "radio" for e in reference_events), "the forger was caught"
    if rule == "relayed":
        assert sum(int((a[1] != b[1]).sum()) for a, b in zip(reference[1:], reference[:-1], strict=True)) > 100
    for got, expected in zip(fast, reference, strict=True):
        assert all(np.array_equal(a, b) for a, b in zip(got, expected, strict=True))
    assert fast_events == reference_events


def test_the_compiled_direct_packet_filter_equals_the_numpy_one(monkeypatch):
    """Relayed copies (three relays) and packets from and to announced robots left out, in order, with the
    same fields as the numpy filter gives."""
    from swarm_env.config import DetectorConfig
    from swarm_env.detection import ExogenousDetector

    config = swarm_env.scenario_config("Foraging-v0", n_robots=12).with_overrides(
        radio=RadioConfig(relays=(0, 4, 8))
    )
    sim = Simulator(config)
    sim.reset(6)
    detector = ExogenousDetector(config.with_overrides(detector=DetectorConfig()))
    detector.reset(12)
    actions = np.random.default_rng(6).uniform(-1.0, 1.0, (12, 2))
    dropped = 0
    for step in range(40):
        sim.step(actions)
        detector.announced[:] = False
        detector.announced[[step % 12, (5 * step) % 12]] = True
        found = []
        for enabled in (True, False):
            monkeypatch.setattr(compiled, "ENABLED", enabled)
            found.append(detector._direct_packets(sim.radio.inbox))
        assert all(a.tobytes() == b.tobytes() and a.dtype == b.dtype for a, b in zip(*found, strict=True))
        dropped += len(sim.radio.inbox.packet_header) - len(found[0].rx)
    assert sim.radio.inbox.relayed_any and dropped > 100


def test_the_compiled_battery_drain_equals_the_numpy_reference():
    rng = np.random.default_rng(2)
    n = 50
    powered, radio_on = rng.random(n) < 0.8, rng.random(n) < 0.7
    commands, load = rng.uniform(-1.0, 1.0, (n, 2)), rng.uniform(0.0, 1.5, n)
    charge = rng.uniform(0.0, 0.2, n)
    charge[:5] = 0.0
    results = []
    for drain in (battery.drain_numpy, battery.drain):
        left, used = charge.copy(), np.full(n, 3.0)
        watts = drain(EnergyConfig(), powered, radio_on, commands, load, 0.064, left, used)
        results.append((watts, left, used))
    (watts, left, used), compiled_result = results
    assert (left == 0.0).sum() > 5 and (watts == 0.0).sum() > 5
    assert all(np.array_equal(a, b) for a, b in zip(results[0], compiled_result, strict=True))


def test_the_compiled_observation_assembly_equals_the_numpy_reference():
    layout = observation.ObservationLayout(ScenarioConfig(n_robots=3, radio=RadioConfig(summary_k=2)))
    rng = np.random.default_rng(3)
    n = 40
    readings = (
        rng.random((n, 8)), rng.random((n, 3)), rng.uniform(-1.5, 3.0, (n, 2)),
        np.exp(1j * rng.uniform(-np.pi, np.pi, n)), rng.uniform(-1.0, 1.0, (n, 3)),
    )
    args = (readings, rng.random(n), rng.random((n, 6)), rng.random(n) < 0.7)
    reference = observation.flat_numpy(layout, *args)
    assert reference.dtype == np.float32 and np.signbit(reference[~args[-1]]).any()
    assert np.array_equal(observation.flat(layout, *args).view(np.uint32), reference.view(np.uint32))


def test_the_one_call_observations_equal_the_summary_and_assembly_called_in_turn(monkeypatch):
    layout = observation.ObservationLayout(ScenarioConfig(n_robots=3, radio=RadioConfig(summary_k=3)))
    rng = np.random.default_rng(12)
    n, capacity = 30, 16
    valid = rng.random((n, capacity)) < 0.6
    hops = rng.integers(0, 3, (n, capacity)) * (rng.random((n, capacity)) < 0.3)
    inbox = (valid, hops, rng.uniform(0.0, 0.5, (n, capacity)), rng.uniform(0, 5, (n, capacity, 2)))
    gps, powered = rng.uniform(-1.5, 3.0, (n, 2)), rng.random(n) < 0.7
    camera_, battery_ = rng.uniform(-1.0, 1.0, (n, 3)), rng.uniform(0.0, 18_000.0, n)
    readings = (rng.random((n, 8)), rng.random((n, 3)), gps, np.exp(1j * rng.uniform(-np.pi, np.pi, n)), camera_)
    summary = observation.radio_summary_numpy(3, 0.45, gps, inbox)
    reference = observation.flat_numpy(layout, readings, battery_ / 18_000.0, summary, powered)
    for enabled in (True, False):
        monkeypatch.setattr(compiled, "ENABLED", enabled)
        obs = observation.flat_with_summary(layout, readings, battery_, 18_000.0, 0.45, inbox, powered)
        assert np.array_equal(obs.view(np.uint32), reference.view(np.uint32))
    assert (reference[:, -9:] > 0).any()


def test_the_compiled_camera_equals_the_numpy_reference(monkeypatch):
    """Random scenes of robots and red cylinders, some cylinders hiding others, seen from every side: the
    detections and the observation slots, bit for bit, with the one-kernel camera (where the libm probe
    allows it) and without."""
    rng = np.random.default_rng(4)
    seen = 0
    buffers = camera.SightBuffers(24 + 8, 8)
    for trial in range(100):
        n_robots, n_objects = int(rng.integers(1, 25)), int(rng.integers(1, 9))
        centres = rng.uniform(0.0, rng.uniform(0.5, 3.0), (n_robots + n_objects, 2))
        if n_objects >= 2 and trial % 3 == 0:
            centres[n_robots + 1] = centres[n_robots] + (0.0, 0.3)
        heading = rng.uniform(-np.pi, np.pi, n_robots)
        radius = np.concatenate((np.full(n_robots, 0.0375), np.full(n_objects, 0.05)))
        red = np.arange(n_robots, n_robots + n_objects)[rng.random(n_objects) < 0.8]
        near = neighbours.Neighbours(centres, 0.5)
        args = (n_robots, heading, near, radius, red, 1.0, np.radians(30))
        reference = camera.detect_numpy(*args)
        seen += int(reference[0].sum())
        assert all(a.tobytes() == b.tobytes() for a, b in zip(camera.detect(*args), reference, strict=True))
        readings = camera.sense(*args)
        assert readings.tobytes() == camera.sense(*args, float(radius.max())).tobytes()
        assert readings.tobytes() == camera.sense(*args, float(radius.max()), buffers).tobytes()
        monkeypatch.setattr(compiled, "LIBM_MATH", False)
        assert readings.tobytes() == camera.sense(*args, float(radius.max()), buffers).tobytes()
        monkeypatch.undo()
        if len(red) > 1:
            with pytest.raises(ValueError, match="room for 1 sight lines"):
                camera.sense(*args, float(radius.max()), camera.SightBuffers(1, 1))
        monkeypatch.setattr(compiled, "ENABLED", False)
        assert readings.tobytes() == camera.sense(*args).tobytes()
        monkeypatch.setattr(compiled, "ENABLED", True)
    assert seen > 100


def _radio_trace(config, steps: int, packet_rows: int | None = None) -> list[np.ndarray]:
    sim = Simulator(config)
    sim.reset(1)
    if packet_rows is not None:
        sim.radio._sent_rows.grow(packet_rows)
        sim.radio._kept_rows.grow(packet_rows)
    actions = np.random.default_rng(1).uniform(-1.0, 1.0, (config.n_robots, 2))
    out = []
    for step in range(steps):
        if step == steps // 2:
            sim.shut_down[:5] = True
            sim._update_powered()
            sim.radio.sending[5:8] = False
        sim.step(actions)
        inbox = sim.radio.inbox
        out += [inbox.valid.copy(), inbox.header.copy(), inbox.body.copy(), inbox.d_signal.copy(),
                inbox.packet_header.copy(), inbox.packet_slot.copy(), inbox.packet_d_signal.copy(),
                sim.radio.dropped.copy(),
                sim.radio.delivered.copy(), sim.radio.last_seen.copy(), sim.radio.sent.copy(),
                sim.radio.relayed.copy()]
    return out


@pytest.mark.parametrize("relays", [(), tuple(range(0, 30, 3))])
def test_the_compiled_broadcast_relay_and_delivery_fill_inboxes_as_the_numpy_reference_does(monkeypatch, relays):
    """A crowded swarm with a 3-packet inbox (so packets are dropped), loss, and robots that stop
    listening, or only stop sending, half-way; with relays, up to two hops, so that copies of one
    packet reach a robot by several paths and at several ages; the strength noise in a kernel (where the
    libm probe allows it) and in numpy."""
    radio_config = {"inbox_capacity": 3, "loss": 0.1, "strength_noise": 0.1, "relays": relays, "hop_limit": 2}
    config = swarm_env.scenario_config("Wander-v0", n_robots=30, starts=None, radio=radio_config)
    fast = _radio_trace(config, 40)
    grown = _radio_trace(config, 40, packet_rows=1)
    monkeypatch.setattr(compiled, "LIBM_MATH", False)
    numpy_noise = _radio_trace(config, 40)
    monkeypatch.setattr(compiled, "ENABLED", False)
    reference = _radio_trace(config, 40)
    assert reference[-5].sum() > 0, "packets were dropped"
    assert (reference[-1].sum() > 0) == bool(relays), "relayed copies were accepted"
    for trace in (fast, grown, numpy_noise):
        assert all(np.array_equal(a, b) for a, b in zip(trace, reference, strict=True))


def _trajectory(config, seed: int, steps: int) -> tuple[list[np.ndarray], list]:
    sim = Simulator(config)
    obs = sim.reset(seed)
    controller = controller_for(config.task)
    controller.reset(Knowledge.from_config(config), sim.rng)
    out = []
    for _ in range(steps):
        command = controller.act(obs, sim.radio.inbox)
        obs, *_ = sim.step(command.wheels, command.payload)
        out.append(np.concatenate((obs.ravel(), sim.world.robot_pos.ravel())))
    return out, list(sim.events)


NOISY = {"gps_sigma": 0.02}
FAULTY = [{"device": "gps", "mode": "bias", "magnitude": 0.3, "count": 2, "onset": "fixed", "onset_time": 5.0},
          {"device": "radio", "mode": "mute", "count": 1, "onset": "fixed", "onset_time": 8.0}]


MOVING_FAULTS = [{"device": "compass", "mode": "bias", "count": 1, "onset": "fixed", "onset_time": 5.0},
                 {"device": "motors", "mode": "gain", "count": 1, "onset": "fixed", "onset_time": 5.0}]


@pytest.mark.parametrize(("scenario", "overrides", "found"), [
    ("Foraging-v0", {}, set()),
    ("Transport-v0", {}, set()),
    ("Foraging-v0", {"sensors": NOISY, "radio": {"range": 2.2, "loss": 0.05, "strength_noise": 0.1},
                     "faults": FAULTY, "detector": {"recovery": "push"}}, {"gps", "radio"}),
    ("Wander-v0", {"radio": {"range": 2.2}, "faults": MOVING_FAULTS, "detector": {}}, {"compass", "motors"}),
])
def test_trajectories_are_the_same_with_and_without_the_compiled_kernels(monkeypatch, scenario, overrides, found):
    config = swarm_env.scenario_config(scenario, **overrides)
    fast, fast_events = _trajectory(config, 3, 600)
    monkeypatch.setattr(compiled, "ENABLED", False)
    reference, reference_events = _trajectory(config, 3, 600)
    assert all(np.array_equal(a, b) for a, b in zip(fast, reference, strict=True))
    assert fast_events == reference_events
    announced = {e.device for e in reference_events if e.kind == "diagnosis"}
    assert announced == found, "the detector named the failed devices"


@pytest.mark.parametrize("value", ["yes", "", "2"])
def test_a_bad_switch_value_is_refused_by_name(monkeypatch, value):
    monkeypatch.setenv("SWARM_ENV_COMPILED", value)
    with pytest.raises(ConfigError, match="SWARM_ENV_COMPILED"):
        compiled._enabled()


def test_the_compiled_remainder_equals_numpys_for_turns_and_headings():
    rng = np.random.default_rng(5)
    turns = np.concatenate((rng.uniform(-20.0, 20.0, 20000), np.arange(-6, 7) * np.pi, [0.0, -0.0, 1e-300, -1e-300]))
    reference = np.remainder(turns + np.pi, 2.0 * np.pi)
    ours = np.array([compiled.remainder(t + np.pi, 2.0 * np.pi) for t in turns])
    assert ours.tobytes() == reference.tobytes()


def test_the_compiled_heading_error_equals_the_numpy_one():
    rng = np.random.default_rng(14)
    heading = np.concatenate((rng.uniform(-np.pi, np.pi, 20_000), [np.pi, -np.pi, 0.0, 0.0]))
    desired = np.concatenate((rng.uniform(-np.pi, np.pi, 20_000), [-np.pi, np.pi, np.pi, -0.0]))
    error = np.empty_like(heading)
    perception.heading_error_into(heading, desired, error)
    assert error.tobytes() == perception.heading_error(heading, desired).tobytes()


_TRANSPORTER_MEMORY = (
    "state", "clock", "unseen", "peer_silent", "target", "last_gps", "sees", "pair_blind", "pair_unseen", "phase",
    "peer", "side", "ready", "lag", "line_angle", "lane", "best_distance", "stalled", "avoid", "avoid_until",
    "time", "relayed_answers",
)
_FORAGER_MEMORY = ("state", "target", "clock", "unseen", "detour", "best_depth", "stalled")


def _differences(a: object, b: object, memory: tuple[str, ...]) -> list[str]:
    """The memory fields in which two controllers differ, bit for bit."""
    return [name for name in memory if np.asarray(getattr(a, name)).tobytes() != np.asarray(getattr(b, name)).tobytes()]


def _lock_step(monkeypatch, config: ScenarioConfig, seed: int, steps: int, make: Callable, memory: tuple) -> list:
    """Step one run with a controller from ``make`` on each compiled path (the one-kernel step, where
    ``compiled.LIBM_MATH`` lets this machine take it, and the split one) while another reads the same
    observations and inboxes on numpy; asserts that commands, payloads and memories match at every step
    and returns the first compiled controller's memories, step by step."""
    sim = Simulator(config)
    obs = sim.reset(seed)
    one_kernel = (True, False) if compiled.LIBM_MATH else (False,)
    fast = {path: make() for path in one_kernel}
    reference = make()
    for controller in (*fast.values(), reference):
        controller.reset(Knowledge.from_config(config), sim.rng)
    history = []
    for step in range(steps):
        monkeypatch.setattr(compiled, "ENABLED", False)
        expected = reference.act(obs, sim.radio.inbox)
        monkeypatch.setattr(compiled, "ENABLED", True)
        for path, controller in fast.items():
            monkeypatch.setattr(compiled, "LIBM_MATH", path)
            command = controller.act(obs, sim.radio.inbox)
            assert command.wheels.tobytes() == expected.wheels.tobytes(), (step, path)
            assert command.payload.tobytes() == expected.payload.tobytes(), (step, path)
            assert _differences(controller, reference, memory) == [], (step, path)
        history.append({name: np.copy(getattr(fast[one_kernel[0]], name)) for name in memory})
        obs, *_ = sim.step(expected.wheels, expected.payload)
        if sim.task.completed:
            break
    return history


def test_the_compiled_transporter_equals_the_numpy_reference_step_by_step(monkeypatch):
    """The kernels and numpy match on a run with relay bridges, which takes robots through every state of
    the pair protocol."""
    faults = [{"device": "gps", "mode": "noise", "onset": "uniform", "onset_time": 60.0, "count": 6}]
    config = swarm_env.scenario_config("Transport-v0", n_robots=12, faults=faults, detector={"recovery": "bridge"})
    history = _lock_step(monkeypatch, config, 11, 3300, transporter.PairTransporter, _TRANSPORTER_MEMORY)
    visited = set(np.concatenate([memory["state"] for memory in history]).tolist())
    assert visited == set(range(len(transporter_rules.STATE_NAMES)))


def test_the_compiled_forager_equals_the_numpy_reference_step_by_step(monkeypatch):
    """The kernels and numpy match on a foraging run with faulty robots pushed aside, to completion, through
    every state and the stall watch's detours."""
    faults = [{"device": "gps", "mode": "noise", "count": 3, "onset": "fixed", "onset_time": 0.0}]
    config = swarm_env.scenario_config(
        "Foraging-v0", n_robots=10, radio={"range": 2.2}, faults=faults, detector={"recovery": "push"}
    )
    history = _lock_step(monkeypatch, config, 3, 3000, forager.Forager, _FORAGER_MEMORY)
    visited = set(np.concatenate([memory["state"] for memory in history]).tolist())
    assert visited == set(range(len(forager_rules.STATE_NAMES)))
    assert any(np.count_nonzero(memory["detour"]) for memory in history), "a blocked push turned its line"


@pytest.mark.parametrize("hops", [0, 1])
def test_the_compiled_transporter_answers_a_help_request_as_the_numpy_reference_does(monkeypatch, hops):
    """Robot 1 hears robot 0's help request (through a relay when ``hops`` is 1) and joins it, on both
    paths alike, counting the relayed answer."""
    config = swarm_env.scenario_config("Transport-v0", n_robots=2)
    sim = Simulator(config)
    obs = sim.reset(0)
    inbox = radio.Inbox(2, 1, radio.content_width(config.radio.payload_size))
    inbox.valid[1, 0] = True
    inbox.header[1, 0, [radio.TX, radio.RX, radio.ORIGIN, radio.HOPS]] = (1 - hops, 1, 0, hops)
    columns = radio.PAYLOAD_START + np.array([messages.KIND, messages.X, messages.Y, messages.PEER])
    inbox.content[1, 0, columns] = messages.HELP, 2.5, 2.5, -1
    controllers = []
    for enabled in (True, False):
        monkeypatch.setattr(compiled, "ENABLED", enabled)
        controller = transporter.PairTransporter()
        controller.reset(Knowledge.from_config(config), sim.rng)
        controller.act(obs, inbox)
        assert controller.state[1] == transporter.JOIN and controller.peer[1] == 0
        assert controller.stats() == {"relayed_help_answered": hops}
        controllers.append(controller)
    assert _differences(*controllers, _TRANSPORTER_MEMORY) == []


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
@pytest.mark.parametrize("n", [1, 2, 12, 1000])
def test_the_compiled_braitenberg_wander_equals_the_numpy_reference(dtype, n):
    rng = np.random.default_rng(n)
    ir = (rng.random((n, epuck.N_IR)) * (rng.random((n, 1)) < 0.7)).astype(dtype)
    ir[::3, 0] = 1.0
    command = wander_agent.braitenberg(ir)
    assert command.dtype == dtype
    assert command.tobytes() == wander_agent.braitenberg_numpy(ir).tobytes()


@pytest.mark.parametrize("track_alone", [False, True])
def test_the_compiled_track_check_equals_the_numpy_one(monkeypatch, track_alone):
    """The thesis's 1 m GPS noise on three of 12 wanderers, with the 0.4 m radio: every step's track state
    (last broadcast heard, its step, the runs of implausible moves, the evidence each robot holds) and
    every event match; only the faulty robots' tracks are ever implausible. With ``track_alone`` some
    accuser convicts on its own evidence."""
    from swarm_env.detection.tables import NEVER

    faults = [{"device": "gps", "mode": "noise", "count": 3, "onset": "uniform", "onset_time": 20.0}]
    config = swarm_env.scenario_config("Wander-v0", n_robots=12, faults=faults, detector={"track_alone": track_alone})
    fast, fast_events = _detector_trace(config, 0, 1200, _track_state)
    monkeypatch.setattr(compiled, "ENABLED", False)
    reference, reference_events = _detector_trace(config, 0, 1200, _track_state)
    drawn = Simulator(config)
    drawn.reset(0)
    faulty = drawn.faults.robot
    jumped = reference[-1][3]
    healthy = np.setdiff1d(np.arange(12), faulty)
    assert (jumped[:, faulty] > NEVER).any(), "some robot heard a faulty track"
    assert (jumped[:, healthy] == NEVER).all(), "no healthy robot's track was implausible"
    announcers = {e.robot: e.by for e in reference_events if e.kind == "announcement"}
    alone = [e for e in reference_events if e.kind == "confirmation" and e.by == announcers[e.robot]]
    assert bool(alone) is track_alone
    assert set(announcers) <= set(faulty.tolist())
    for got, expected in zip(fast, reference, strict=True):
        assert all(np.array_equal(a, b) for a, b in zip(got, expected, strict=True))
    assert fast_events == reference_events
