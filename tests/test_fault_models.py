"""Fault models of one's own, named by import path: validation, where they act, the seed, and workers."""

from __future__ import annotations

import multiprocessing
import pickle
from concurrent.futures import ProcessPoolExecutor
from typing import ClassVar

import numpy as np
import pytest

from swarm_env.errors import ConfigError
from swarm_env.faults import FaultSpec
from swarm_env.registry import scenario_config
from swarm_env.simulator import Simulator
from swarm_env.train.cli import fault_spec

STARTS = ((0.3, 0.3, 0.0), (0.6, 0.3, 0.0), (0.9, 0.3, 0.0), (0.3, 0.8, 0.0), (0.9, 0.8, 0.0))
EXAMPLES = "swarm_env.fault_examples"


class BrokenIR:
    """A model that leaves readings no IR sensor can give."""

    device: ClassVar[str] = "proximity"
    default_magnitude: ClassVar[float] = 2.0

    def apply(self, values, robots, magnitude, since_onset, rng):
        values[robots] = magnitude[:, None]


class NotAModel:
    device: ClassVar[str] = "gps"
    default_magnitude: ClassVar[float] = 1.0


class NoDevice:
    default_magnitude: ClassVar[float] = 1.0

    def apply(self, values, robots, magnitude, since_onset, rng):
        """Never called: the class has no device."""


class HugeDefault(BrokenIR):
    max_magnitude: ClassVar[float] = 1.0


def _config(spec, **overrides):
    return scenario_config("Wander-v0", n_robots=len(STARTS), starts=STARTS, faults=[spec], **overrides)


def _sim(spec, seed=0, **overrides):
    sim = Simulator(_config(spec, **overrides))
    sim.reset(seed)
    return sim


def _drive(sim, wheels, steps):
    for _ in range(steps):
        sim.step(np.tile(wheels, (sim.n_robots, 1)))


@pytest.mark.parametrize(
    ("device", "mode", "field", "allowed"),
    [
        ("gps", "no_such_module:Model", "faults[gps].mode", "importable"),
        ("gps", f"{EXAMPLES}:NoSuchModel", "faults[gps].mode", "importable"),
        ("gps", f"{EXAMPLES}:CompassDrift", "faults[gps].mode", "device 'gps'"),
        ("radio", f"{EXAMPLES}:GpsDropout", "faults[radio].mode", "built-in mode"),
        ("gps", f"{__name__}:NotAModel", "faults[gps].mode", "has no apply"),
        ("gps", f"{__name__}:NoDevice", "faults[gps].mode", "has no device"),
        ("proximity", f"{__name__}:HugeDefault", f"{__name__}:HugeDefault.default_magnitude", "[0, 1]"),
    ],
)
def test_a_bad_fault_model_path_names_the_field(device, mode, field, allowed):
    with pytest.raises(ConfigError) as error:
        FaultSpec(device, mode, count=1)
    assert error.value.field == field
    assert allowed in error.value.allowed


def test_a_magnitude_beyond_the_models_limit_is_refused():
    with pytest.raises(ConfigError, match=r"faults\[gps\]\.magnitude=1\.5.*at most 1 for"):
        FaultSpec("gps", f"{EXAMPLES}:GpsDropout", magnitude=1.5, count=1)
    assert FaultSpec("gps", f"{EXAMPLES}:GpsDropout", count=1).size == 0.5


def test_compass_drift_grows_from_its_onset_and_is_wrapped():
    spec = {"device": "compass", "mode": f"{EXAMPLES}:CompassDrift", "magnitude": 0.5, "onset_time": 1.0,
            "robots": (2,)}
    sim = _sim(spec, sensors={"compass_sigma": 0.0})
    _drive(sim, [0.0, 0.0], 10)
    assert sim.compass[2] == pytest.approx(sim.world.robot_angle[2], abs=1e-9), "before onset"
    _drive(sim, [0.0, 0.0], 110)
    error = np.angle(np.exp(1j * (sim.compass - sim.world.robot_angle)))
    assert error[2] == pytest.approx(np.angle(np.exp(1j * 0.5 * (sim.time - 1.0))), abs=1e-9)
    assert np.abs(error[[0, 1, 3, 4]]).max() < 1e-9
    assert -np.pi < sim.compass[2] <= np.pi


def test_wheel_jitter_changes_what_the_wheels_do_not_what_the_robot_commanded():
    spec = {"device": "motors", "mode": f"{EXAMPLES}:WheelJitter", "magnitude": 0.2, "robots": (0,)}
    sim = _sim(spec)
    errors = []
    for _ in range(400):
        sim.step(np.full((sim.n_robots, 2), 0.3))
        errors.append(sim.wheels[0] - 0.3)
        assert np.array_equal(sim.wheels[1:], sim.commands[1:])
    assert np.array_equal(sim.commands[0], [0.3, 0.3]), "robots broadcast what they commanded"
    assert np.std(errors) == pytest.approx(0.2, rel=0.1)
    assert np.abs(sim.wheels).max() <= 1.0


def test_gps_dropout_holds_its_fix_for_one_episode_only():
    spec = {"device": "gps", "mode": f"{EXAMPLES}:GpsDropout", "magnitude": 1.0, "onset_time": 0.5,
            "robots": (1,)}
    sim = _sim(spec, seed=1)
    _drive(sim, [0.5, 0.5], 8)
    held = sim.gps[1].copy()
    _drive(sim, [0.5, 0.5], 60)
    assert np.array_equal(sim.gps[1], held), "a fix lost on every step stays at the last one"
    assert np.hypot(*(sim.world.robot_pos[1] - held)) > 0.05
    sim.reset(2)
    _drive(sim, [0.5, 0.5], 8)
    assert not np.array_equal(sim.gps[1], held), "the next episode starts with no fix held"
    assert np.hypot(*(sim.gps[1] - sim.world.robot_pos[1])) < 0.03


def test_a_model_that_draws_from_the_env_generator_keeps_the_run_seeded():
    spec = {"device": "motors", "mode": f"{EXAMPLES}:WheelJitter", "count": 2}

    def trajectory(seed):
        sim = _sim(spec, seed=seed)
        _drive(sim, [0.4, 0.4], 100)
        return sim.world.robot_pos.copy()

    assert np.array_equal(trajectory(3), trajectory(3))
    assert not np.array_equal(trajectory(3), trajectory(4))


def test_what_a_model_leaves_is_checked_and_the_error_names_the_robot():
    sim = Simulator(_config({"device": "proximity", "mode": f"{__name__}:BrokenIR", "robots": (3,)}))
    with pytest.raises(ConfigError, match=rf"{__name__}:BrokenIR output for robot 3=\[2\.0.*in \[0, 1\]"):
        sim.reset(0)


def test_the_cli_passes_a_model_path_through_fault_type():
    spec = fault_spec(2, f"compass:{EXAMPLES}:CompassDrift", "uniform:30")
    assert spec["mode"] == f"{EXAMPLES}:CompassDrift"
    assert FaultSpec(**spec).device == "compass"


def _final_positions(config):
    sim = Simulator(config)
    sim.reset(5)
    _drive(sim, [0.4, 0.4], 50)
    return sim.world.robot_pos


def test_a_config_with_a_model_runs_the_same_in_a_fresh_worker_process():
    config = _config({"device": "motors", "mode": f"{EXAMPLES}:WheelJitter", "count": 2})
    assert pickle.loads(pickle.dumps(config)) == config
    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as pool:
        remote = pool.submit(_final_positions, config).result()
    assert np.array_equal(remote, _final_positions(config))
