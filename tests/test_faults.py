"""Fault models at the device boundary: validation, onsets, and what each fault does to its device."""

from __future__ import annotations

import numpy as np
import pytest

from swarm_env import compiled
from swarm_env.errors import ConfigError
from swarm_env.faults import FaultSpec
from swarm_env.registry import scenario_config
from swarm_env.simulator import Simulator

STILL_STARTS = ((0.3, 0.3, 0.0), (0.6, 0.3, 0.0), (0.9, 0.3, 0.0), (0.3, 0.8, 0.0), (0.9, 0.8, 0.0))


def _sim(faults, starts=STILL_STARTS, **overrides):
    config = scenario_config("Wander-v0", n_robots=len(starts), starts=starts, faults=faults, **overrides)
    sim = Simulator(config)
    sim.reset(0)
    return sim


def _drive(sim, wheels, steps):
    for _ in range(steps):
        sim.step(np.tile(wheels, (sim.n_robots, 1)))


@pytest.mark.parametrize(
    ("spec", "field"),
    [
        ({"device": "laser", "count": 1}, "faults[].device"),
        ({"device": "gps", "mode": "stuck", "count": 1}, "faults[gps].mode"),
        ({"device": "gps", "count": 1, "robots": (0,)}, "faults[gps].robots/count"),
        ({"device": "gps"}, "faults[gps].robots/count"),
        ({"device": "gps", "count": 0}, "faults[gps].count"),
        ({"device": "gps", "count": 1, "onset": "sometime"}, "faults[gps].onset"),
        ({"device": "gps", "count": 1, "onset": "exponential"}, "faults[gps].onset_time"),
        ({"device": "radio", "mode": "loss", "magnitude": 1.5, "count": 1}, "faults[radio].magnitude"),
        ({"device": "gps", "magnitude": -1.0, "count": 1}, "faults[gps].magnitude"),
    ],
)
def test_bad_fault_specs_name_the_field(spec, field):
    with pytest.raises(ConfigError) as error:
        FaultSpec(**spec)
    assert error.value.field == field


def test_faults_must_fit_the_swarm():
    with pytest.raises(ConfigError, match=r"faults\[0\]\.robots"):
        scenario_config("Wander-v0", n_robots=4, faults=[{"device": "gps", "robots": (4,)}])
    with pytest.raises(ConfigError, match=r"faults\[1\]\.robots"):
        scenario_config("Wander-v0", n_robots=4, faults=[{"device": "gps", "robots": (1,)},
                                                          {"device": "compass", "robots": (1,)}])
    with pytest.raises(ConfigError, match="at most 4 faulty"):
        scenario_config("Wander-v0", n_robots=4, faults=[{"device": "gps", "count": 5}])


def test_random_robots_and_onsets_come_from_the_seed():
    faults = [{"device": "gps", "count": 3, "onset": "uniform", "onset_time": 100.0}]
    config = scenario_config("Wander-v0", faults=faults)
    truths = []
    for seed in (1, 1, 2):
        sim = Simulator(config)
        sim.reset(seed)
        truths.append([(f["robot"], f["onset_s"]) for f in sim.faults.truth()])
    assert truths[0] == truths[1]
    assert truths[0] != truths[2]
    assert len({robot for robot, _ in truths[0]}) == 3
    assert all(0.0 <= onset <= 100.0 for _, onset in truths[0])


def test_gps_bias_starts_at_its_onset():
    sim = _sim([{"device": "gps", "mode": "bias", "magnitude": 0.5, "onset_time": 1.0, "robots": (1,)}])
    error = []
    for _ in range(40):
        sim.step(np.zeros((sim.n_robots, 2)))
        error.append(np.hypot(*(sim.gps[1] - sim.world.robot_pos[1])))
    onset_step = round(1.0 / sim.config.dt)
    assert max(error[: onset_step - 1]) < 0.05
    assert min(error[onset_step:]) == pytest.approx(0.5, abs=0.05)
    assert np.hypot(*(sim.gps[0] - sim.world.robot_pos[0])) < 0.05


def test_gps_freeze_holds_the_reading_while_the_robot_moves():
    sim = _sim([{"device": "gps", "mode": "freeze", "robots": (0,)}])
    held = sim.gps[0].copy()
    _drive(sim, [0.5, 0.5], 30)
    assert np.array_equal(sim.gps[0], held)
    assert np.hypot(*(sim.world.robot_pos[0] - held)) > 0.05


def test_gps_noise_is_the_thesis_fault_of_1_m_radius():
    sim = _sim([{"device": "gps", "mode": "noise", "robots": (2,)}], sensors={"gps_sigma": 0.0})
    errors = []
    for _ in range(300):
        sim.step(np.zeros((sim.n_robots, 2)))
        errors.append(np.hypot(*(sim.gps[2] - sim.world.robot_pos[2])))
    assert max(errors) <= 1.0 + 1e-9
    assert np.mean(errors) == pytest.approx(2 / 3, abs=0.08)


def test_compass_bias_and_stuck():
    sim = _sim([{"device": "compass", "mode": "bias", "magnitude": 1.0, "robots": (0,)},
                {"device": "compass", "mode": "stuck", "robots": (1,)}], sensors={"compass_sigma": 0.0})
    stuck = sim.compass[1]
    _drive(sim, [0.5, -0.5], 10)
    heading = sim.world.robot_angle
    assert np.angle(np.exp(1j * (sim.compass[0] - heading[0]))) == pytest.approx(1.0, abs=1e-6)
    assert sim.compass[1] == stuck
    assert abs(np.angle(np.exp(1j * (heading[1] - stuck)))) > 0.5


def test_stuck_and_weak_motors():
    sim = _sim([{"device": "motors", "mode": "both_stuck", "robots": (0,)},
                {"device": "motors", "mode": "left_stuck", "robots": (1,)},
                {"device": "motors", "mode": "gain", "magnitude": 0.5, "robots": (3,)}])
    start = sim.world.robot_pos.copy()
    _drive(sim, [0.5, 0.5], 30)
    moved = np.hypot(*(sim.world.robot_pos - start).T)
    assert moved[0] < 0.002
    assert abs(sim.world.robot_angle[1]) > 0.3
    assert moved[3] == pytest.approx(0.5 * moved[4], rel=0.05)
    assert np.array_equal(sim.commands[0], [0.5, 0.5]), "robots broadcast what they commanded"


def test_proximity_faults():
    sim = _sim([{"device": "proximity", "mode": "stuck_high", "robots": (0,)},
                {"device": "proximity", "mode": "random", "robots": (1,)}])
    sim.step(np.zeros((sim.n_robots, 2)))
    assert np.all(sim.ir[0] == 1.0)
    assert sim.ir[1].std() > 0.1


def test_radio_mute_forge_and_power_death():
    sim = _sim([{"device": "radio", "mode": "mute", "robots": (0,)},
                {"device": "radio", "mode": "forge", "magnitude": 1.0, "robots": (1,)},
                {"device": "power", "mode": "death", "onset_time": 0.5, "robots": (4,)}])
    for _ in range(12):
        sim.step(np.zeros((sim.n_robots, 2)))
    inbox = sim.radio.inbox
    heard = inbox.origin[inbox.valid]
    assert 0 not in heard
    forged = inbox.content[inbox.valid & (inbox.origin == 1)][:, :2]
    assert len(forged)
    assert np.allclose(np.hypot(*(forged - sim.gps[1]).T), 1.0, atol=0.02)
    assert not sim.powered[4]
    assert 4 not in heard


def test_transmitter_loss():
    sim = _sim([{"device": "radio", "mode": "loss", "magnitude": 0.9, "robots": (1,)}])
    got = np.zeros(sim.n_robots)
    for _ in range(100):
        sim.step(np.zeros((sim.n_robots, 2)))
        got += np.bincount(sim.radio.inbox.origin[sim.radio.inbox.valid], minlength=sim.n_robots)
    assert got[1] < 0.25 * got[0]


def test_a_failed_robot_meets_only_healthy_powered_robots_in_radio_range():
    """Simulator.met_at: the first step after onset at which a healthy robot is within radio range (true distance)."""
    starts = ((0.2, 0.2, 0.0), (0.45, 0.2, 0.0), (1.3, 0.2, np.pi))
    sim = _sim([{"device": "gps", "mode": "bias", "robots": (0, 1), "magnitude": 0.5}], starts=starts)
    assert np.isnan(sim.met_at).all(), "two faulty robots in range of each other have met no healthy one"
    wheels = np.array([[0.0, 0.0], [0.0, 0.0], [1.0, 1.0]])
    gap_before = np.inf
    for _ in range(200):
        sim.step(wheels)
        gap = np.hypot(*(sim.world.robot_pos[2] - sim.world.robot_pos[1]))
        if not np.isnan(sim.met_at[1]):
            break
        gap_before = gap
    assert sim.met_at[1] == pytest.approx(sim.time) and gap <= sim.config.radio.range < gap_before
    assert np.isnan(sim.met_at[0]) and np.isnan(sim.met_at[2]), "robot 0 is still out of range; robot 2 is healthy"
    assert np.isnan(sim.ground_truth()["met_at"][0]) and sim.ground_truth()["met_at"][1] == sim.met_at[1]


def test_the_active_rows_follow_every_onset_and_only_onsets():
    """Specs of every device with staggered and random onsets: at each step the injector's active rows
    of each (device, mode) are exactly the rows whose onset has come, and ``update`` returns each row once,
    at the step its onset comes."""
    from swarm_env.faults import FaultInjector

    specs = (
        FaultSpec("gps", "noise", onset="uniform", onset_time=2.0, count=2),
        FaultSpec("gps", "bias", onset="fixed", onset_time=0.5, robots=(0,)),
        FaultSpec("compass", "stuck", onset="exponential", onset_time=1.0, count=2),
        FaultSpec("motors", "gain", onset="fixed", onset_time=1.3, robots=(1,)),
        FaultSpec("proximity", "random", onset="uniform", onset_time=3.0, count=1),
    )
    injector = FaultInjector(specs, 10)
    injector.reset(np.random.default_rng(7))
    battery = np.ones(10)
    started = []
    for step in range(80):
        time = step * 0.064
        started += injector.update(time, battery, np.random.default_rng(0)).tolist()
        due = injector.onset <= time + 1e-9
        assert np.array_equal(injector.active, due)
        for (device, mode), rows in injector._groups.items():
            assert np.array_equal(injector._rows(device, mode), rows[due[rows]])
    assert sorted(started) == list(range(len(injector.robot))) and len(started) == len(set(started))
    assert injector._rows("radio", "mute").size == 0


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
    injector.update(0.0, np.ones(30), np.random.default_rng(0))
    gps = np.random.default_rng(17).uniform(0.0, 5.0, (30, 2))
    for step in range(50):
        injector.update(0.064 * step, np.ones(30), np.random.default_rng(0))
        readings = []
        for enabled in (True, False):
            monkeypatch.setattr(compiled, "ENABLED", enabled)
            rng = np.random.default_rng(step)
            readings.append((injector.gps(gps, rng).tobytes(), rng.random()))
        assert readings[0] == readings[1]
    assert readings[0][0] != gps.tobytes()
