"""Ground sensors, camera, GPS and compass, and the shared pair query."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import QUIET_SENSORS

from swarm_env.config import ObjectConfig, RadioConfig, ScenarioConfig, ZoneConfig
from swarm_env.neighbours import Neighbours
from swarm_env.robot import epuck
from swarm_env.simulator import Simulator
from swarm_env.tasks import foraging, transport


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
