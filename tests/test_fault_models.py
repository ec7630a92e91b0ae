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
EXAMPLES = "swarm_env.faults.examples"


class BrokenIR:
    """A model that leaves readings no IR sensor can give."""

    device: ClassVar[str] = "proximity"
    default_magnitude: ClassVar[float] = 2.0

    def apply(self, values, strike):
        values[strike.robots] = strike.magnitude[:, None]


class NotAModel:
    device: ClassVar[str] = "gps"
    default_magnitude: ClassVar[float] = 1.0


class NoDevice:
    default_magnitude: ClassVar[float] = 1.0

    def apply(self, values, strike):
        """Never called: the class has no device."""


class HugeDefault(BrokenIR):
    max_magnitude: ClassVar[float] = 1.0


class PowerByApply:
    device: ClassVar[str] = "power"
    default_magnitude: ClassVar[float] = 0.5

    def apply(self, values, strike):
        """Never called: the battery has no reading to apply to."""


class HalfBattery:
    """A power fault of one's own: at onset the battery loses ``magnitude`` of its charge."""

    device: ClassVar[str] = "power"
    default_magnitude: ClassVar[float] = 0.5
    max_magnitude: ClassVar[float] = 1.0

    def start(self, strike, swarm):
        swarm.battery[strike.robots] *= 1.0 - strike.magnitude


class Charger(HalfBattery):
    """A power fault no battery could have: it charges."""

    def start(self, strike, swarm):
        swarm.battery[strike.robots] *= 2.0


class Whisper:
    """A radio fault of one's own: the transmitter loses what it sends with probability ``magnitude``, and
    broadcasts its position rounded to the nearest 0.5 m."""

    device: ClassVar[str] = "radio"
    default_magnitude: ClassVar[float] = 0.5

    def start(self, strike, swarm):
        swarm.extra_loss[strike.robots] = strike.magnitude

    def apply(self, values, strike):
        values[strike.robots] = np.round(values[strike.robots] * 2.0) / 2.0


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
        ("radio", f"{EXAMPLES}:GpsDropout", "faults[radio].mode", "device 'radio'"),
        ("gps", f"{__name__}:NotAModel", "faults[gps].mode", "apply, start or both"),
        ("power", f"{__name__}:PowerByApply", "faults[power].mode", "with start"),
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


def test_every_built_in_mode_is_a_fault_model_in_the_one_registry():
    from swarm_env.faults.modes import BUILT_IN
    from swarm_env.faults.spec import MODES, model_of

    assert set(BUILT_IN) == {"gps", "compass", "motors", "proximity", "radio", "power"}
    for device, modes in BUILT_IN.items():
        assert list(modes) == list(MODES[device])
        for mode, model in modes.items():
            assert model.device == device and model_of(device, mode) is model
            assert hasattr(model, "apply") or hasattr(model, "start")
            assert MODES[device][mode] == model.default_magnitude


def test_power_and_radio_faults_of_one_s_own_plug_in():
    spec = {"device": "power", "mode": f"{__name__}:HalfBattery", "robots": (1,), "onset_time": 1.0}
    sim = _sim(spec)
    _drive(sim, (0.5, 0.5), 20)
    before = sim.battery.copy()
    _drive(sim, (0.5, 0.5), 10)
    drop = before - sim.battery
    assert sim.battery[1] < 0.55 * sim.battery[0], "robot 1 lost half its charge at onset"
    assert drop[1] == pytest.approx(drop[0], rel=0.2), "and drains as the others do after it"
    spec = {"device": "radio", "mode": f"{__name__}:Whisper", "robots": (2,), "onset_time": 0.5}
    sim = _sim(spec)
    _drive(sim, (0.3, 0.3), 40)
    assert sim.radio.extra_loss[2] == 0.5 and not sim.radio.extra_loss[[0, 1, 3, 4]].any()
    sent = sim._packet_content()[2, :2]
    assert np.array_equal(sent, np.round(sim.gps[2] * 2.0) / 2.0), "robot 2 broadcasts its rounded position"


def test_a_power_fault_that_charges_a_battery_is_refused():
    spec = {"device": "power", "mode": f"{__name__}:Charger", "robots": (1,), "onset_time": 0.5}
    sim = _sim(spec)
    with pytest.raises(ConfigError, match="battery for robot 1"):
        _drive(sim, (0.5, 0.5), 20)
