"""Ground sensors, camera, GPS and compass, and the shared pair query."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import QUIET_SENSORS

import swarm_env
from swarm_env import compiled, neighbours, odometry, radio
from swarm_env.config import EnergyConfig, ObjectConfig, RadioConfig, ScenarioConfig, ZoneConfig
from swarm_env.errors import ConfigError
from swarm_env.neighbours import Neighbours
from swarm_env.physics.zones import ZoneMap
from swarm_env.robot import actuators, battery, camera, epuck, ground, navigation, proximity, sensing
from swarm_env.simulator import Simulator
from swarm_env.tasks import foraging, transport, wander


def _with_objects(starts, positions, collar=False, zones=()):
    return ScenarioConfig(
        name="test",
        task="wander",
        arena_size=2.0,
        n_robots=len(starts),
        starts=tuple(starts),
        zones=zones,
        objects=ObjectConfig(positions=positions, collar=collar),
        sensors=QUIET_SENSORS,
        radio=RadioConfig(strength_noise=0.0),
    )


def test_ground_tells_floor_zone_and_collar_apart():
    zone = ZoneConfig(name="strip", shape="rect", center=(1.0, 1.8), size=(2.0, 0.4), reflectance=0.6)
    # robot 0 on plain floor, robot 1 over the strip, robot 2 with its sensors on a collar
    starts = [(0.3, 0.3, 0.0), (1.0, 1.8, 0.0), (1.0 - 0.03 - 0.065, 1.0, 0.0)]
    sim = Simulator(_with_objects(starts, ((1.0, 1.0),), collar=True, zones=(zone,)))
    sim.reset(seed=0)
    assert sim.ground[0] == pytest.approx([epuck.FLOOR_REFLECTANCE] * 3)
    assert sim.ground[1] == pytest.approx([0.6] * 3)
    assert sim.ground[2] == pytest.approx([epuck.COLLAR_REFLECTANCE] * 3)


def test_camera_sees_red_object_in_cone_with_bearing_and_size():
    # The object is 0.3 m ahead and a little to the right (+y is the robot's right at heading 0).
    sim = Simulator(_with_objects([(0.5, 1.0, 0.0)], ((0.8, 1.05),)))
    sim.reset(seed=0)
    seen, bearing, width = sim.camera[0]
    true_bearing = np.arctan2(0.05, 0.3)
    assert seen == 1.0
    assert bearing * np.radians(30) == pytest.approx(true_bearing)
    assert width * 2 * np.radians(30) == pytest.approx(2 * np.arcsin(0.05 / np.hypot(0.3, 0.05)))


def test_camera_misses_object_outside_cone_and_behind_another_body():
    behind = Simulator(_with_objects([(0.5, 1.0, np.pi)], ((0.8, 1.0),)))
    behind.reset(seed=0)
    assert behind.camera[0, 0] == 0.0
    blocked = Simulator(_with_objects([(0.5, 1.0, 0.0), (0.65, 1.0, 0.0)], ((0.9, 1.0),)))
    blocked.reset(seed=0)
    assert blocked.camera[0, 0] == 0.0, "robot 1 stands between robot 0 and the object"
    assert blocked.camera[1, 0] == 1.0


def test_gps_and_compass_noise_have_configured_sigma(quiet):
    sensors = QUIET_SENSORS.__class__(gps_sigma=0.02, compass_sigma=0.05)
    sim = Simulator(quiet([(0.75, 0.75, 0.3)], sensors=sensors))
    sim.reset(seed=0)
    gps, compass = [], []
    for _ in range(400):
        sim.step(np.zeros((1, 2)))
        gps.append(sim.gps[0] - sim.world.robot_pos[0])
        compass.append(sim.compass[0] - sim.world.robot_angle[0])
    assert np.std(gps, axis=0) == pytest.approx([0.02, 0.02], rel=0.15)
    assert np.std(compass) == pytest.approx(0.05, rel=0.15)


@pytest.mark.parametrize("n", [20, 300])
def test_the_pair_query_finds_every_pair_within_range_sorted(n):
    rng = np.random.default_rng(n)
    centres = rng.uniform(0, np.sqrt(n * 0.225), size=(n, 2))
    near = Neighbours(centres, 0.4)
    d = np.linalg.norm(centres[:, None] - centres[None], axis=-1)
    expected = sorted((i, j) for i, j in zip(*np.nonzero(d <= 0.4), strict=True) if i != j)
    assert list(zip(near.src.tolist(), near.dst.tolist(), strict=True)) == expected
    assert near.dist == pytest.approx(d[near.src, near.dst])


def test_presets_use_the_thesis_layouts():
    f = foraging.config(n_robots=20)
    assert f.starts[0][:2] == (0.87, 1.09) and len(f.objects.positions) == 6
    t = transport.config(n_robots=20)
    assert t.starts[19] == pytest.approx((0.8, 4.2, -np.pi / 2))
    assert t.objects.positions[0] == (2.8, 2.8) and t.objects.collar
    # Webots heading 0 faces -Z, i.e. north: -pi/2 in swarm_env's frame.
    assert f.starts[6][2] == pytest.approx(np.arctan2(-np.cos(np.radians(6)), -np.sin(np.radians(6))))


def test_disabled_sensors_read_zero_and_a_swarm_without_radio_hears_nothing():
    """Only GPS and the IR on: the other fields are zeros, no packet is sent or received, and the
    battery spends no radio power (the same swarm with every sensor on hears its neighbours)."""
    from dataclasses import replace

    from conftest import quiet_scenario

    starts = [(0.5, 0.5, 0.0), (0.7, 0.5, 0.0), (0.5, 0.7, 1.0)]
    full = quiet_scenario(starts)
    sparse = replace(full, sensors=replace(full.sensors, enabled=("proximity", "gps")))
    sims = {}
    for name, config in (("full", full), ("sparse", sparse)):
        sim = Simulator(config)
        sim.reset(seed=0)
        for _ in range(5):
            obs, *_ = sim.step(np.full((3, 2), 0.3))
        sims[name] = (sim, obs)
    sim, obs = sims["sparse"]
    fields = sim.layout.fields
    for name in ("ground", "compass", "camera", "battery", "radio"):
        assert not obs[:, fields[name].slice].any(), name
    assert obs[:, fields["gps"].slice].any() and obs[:, fields["ir"].slice].any()
    assert not sim.radio.inbox.valid.any() and not sim.radio.delivered.any()
    full_sim, full_obs = sims["full"]
    assert full_sim.radio.inbox.valid.any() and full_obs[:, fields["radio"].slice].any()
    assert sim.power == pytest.approx(full_sim.power - full.energy.radio_w)


def _ir_scene(rng: np.random.Generator, n: int, size: float) -> proximity.Surroundings:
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
    return proximity.Surroundings(near.points[:n], np.exp(1j * heading), size, near, proximity.REACH + 0.06, radius)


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
            readings.append(proximity.sense(scene, gain, noise, np.random.default_rng(7)))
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
    around = proximity.Surroundings(position, world.robot_facing, cfg.arena_size, near, sim._ir_reach, sim._radius)
    together = sensing.read(
        around, world.robot_pos, world.robot_angle, sim.ir_gain, sim.zones, world.object_pos, collar_radius,
        cfg.sensors, sim._gps_bounds, commands, payload, rngs[0],
    )
    s, rng = cfg.sensors, rngs[1]
    ir = proximity.sense(around, sim.ir_gain, s.ir_noise, rng)
    floor = ground.sense(position, world.robot_facing, sim.zones, world.object_pos, collar_radius, s.ground_noise, rng)
    gps, compass = navigation.read(world.robot_pos, world.robot_angle, s.gps_sigma, s.compass_sigma, rng,
                                   sim._gps_bounds)
    one_by_one = (ir, floor, gps, compass, radio.pack(gps, compass, commands, ir, payload))
    assert all(np.array_equal(a, b) for a, b in zip(together, one_by_one, strict=True))
    assert rngs[0].random() == rngs[1].random()


def test_the_compiled_odometry_equals_the_numpy_reference(monkeypatch):
    rng = np.random.default_rng(4)
    n = 50
    pos_before, pos, gps_before, gps = (rng.normal(0.0, 1.0, (n, 2)) for _ in range(4))
    powered = rng.random(n) < 0.7
    totals = []
    for enabled in (True, False):
        monkeypatch.setattr(compiled, "ENABLED", enabled)
        distance, gps_distance = np.full(n, 2.0), np.full(n, 3.0)
        odometry.advance(odometry.Fixes(pos_before, gps_before), odometry.Fixes(pos, gps), powered,
                         odometry.Travelled(distance, gps_distance))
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
        watts = drain(EnergyConfig(), battery.Draw(powered, radio_on, commands, load), 0.064, battery.Cells(left, used))
        results.append((watts, left, used))
    (watts, left, used), compiled_result = results
    assert (left == 0.0).sum() > 5 and (watts == 0.0).sum() > 5
    assert all(np.array_equal(a, b) for a, b in zip(results[0], compiled_result, strict=True))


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
        args = (camera.Scene(n_robots, heading, near, radius, red), 1.0, np.radians(30))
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
