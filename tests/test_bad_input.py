"""Every bad input is refused at the API boundary with a ConfigError or an ActionError that names the field
or agent, the value and what is allowed: no silent broadcast, clamp or conversion, no bare numpy or Python
error, and no state corrupted by a config that validation let through."""

from __future__ import annotations

import math
from collections.abc import Callable

import gymnasium
import numpy as np
import pytest

from swarm_env import ConfigError, make, scenario_config
from swarm_env.config import PLACEABLE_FRACTION
from swarm_env.errors import ActionError
from swarm_env.robot import epuck
from swarm_env.simulator import Simulator

DESTINATION = {"name": "destination", "shape": "rect", "center": (0.75, 1.4), "size": (1.5, 0.2)}


def parallel(**overrides) -> object:
    env = make("Foraging-v0", **overrides)
    env.reset(seed=0)
    return env


def dict_step(value: object) -> None:
    env = parallel()
    env.step({agent: value for agent in env.agents})


def with_extra(agent: str, value: object) -> None:
    env = parallel()
    actions = {a: np.zeros(2) for a in env.agents}
    actions[agent] = value
    env.step(actions)


def done_agent() -> None:
    env = parallel()
    env.remove(["epuck_0"])
    env.step({a: np.zeros(2) for a in env.agents})
    env.step({**{a: np.zeros(2) for a in env.agents}, "epuck_0": np.full(2, np.nan)})


def after_truncation() -> None:
    env = parallel(max_time=0.128)
    while env.agents:
        env.step({a: np.zeros(2) for a in env.agents})
    env.step({})


def array_step(value: object) -> None:
    parallel().step_array(value)


def aec_step(value: object) -> None:
    env = make("Foraging-v0", api="aec")
    env.reset(seed=0)
    env.step(value)


def gym_step(view: str, value: object) -> None:
    env = gymnasium.make(f"swarm_env/Foraging-{view}-v0").unwrapped
    env.reset(seed=0)
    env.step(value)


def vec_step(value: object) -> None:
    from swarm_env.train.vec_env import WanderVecEnv

    env = WanderVecEnv("Foraging-v0")
    env.reset()
    env.step(value)


def sim_step(**overrides) -> None:
    sim = Simulator(scenario_config("Foraging-v0", **overrides))
    sim.reset(0)
    sim.step(np.zeros((sim.n_robots, 2)))


def payload_step(payload: np.ndarray) -> None:
    sim = Simulator(scenario_config("Foraging-v0"))
    sim.reset(0)
    sim.step(np.zeros((10, 2)), payload)


def config(**overrides) -> Callable[[], object]:
    return lambda: scenario_config("Foraging-v0", **overrides)


def fault(**spec) -> Callable[[], object]:
    return config(faults=[{"device": "gps", "count": 1, **spec}])


ACTION_CASES: dict[str, tuple[Callable[[], object], str]] = {
    "dict scalar": (lambda: dict_step(0.5), "actions['epuck_0'].shape"),
    "dict (1,)": (lambda: dict_step(np.array([0.5])), "actions['epuck_0'].shape"),
    "dict (3,)": (lambda: dict_step(np.zeros(3)), "actions['epuck_0'].shape"),
    "dict complex": (lambda: dict_step(np.array([0.1 + 0j, 0.2])), "actions['epuck_0'].dtype"),
    "dict numeric strings": (lambda: dict_step(["0.1", "0.2"]), "actions['epuck_0'].dtype"),
    "dict bools": (lambda: dict_step([True, False]), "actions['epuck_0'].dtype"),
    "dict None": (lambda: dict_step(None), "actions['epuck_0'].dtype"),
    "dict NaN": (lambda: dict_step(np.array([np.nan, 0.0])), "actions['epuck_0']"),
    "dict out of range": (lambda: dict_step(np.array([2.0, 0.0])), "actions['epuck_0']"),
    "dict not a dict": (lambda: parallel().step([np.zeros(2)] * 10), "actions"),
    "dict unknown agent": (lambda: with_extra("epuck_99", np.zeros(2)), "actions key"),
    "dict unknown agent NaN": (lambda: with_extra("nobody", np.full(2, np.nan)), "actions key"),
    "dict done agent NaN": (done_agent, "actions key"),
    "dict step after truncation": (after_truncation, "step"),
    "array scalar": (lambda: array_step(0.5), "actions.shape"),
    "array (N, 3)": (lambda: array_step(np.zeros((10, 3))), "actions.shape"),
    "array complex": (lambda: array_step(np.zeros((10, 2), complex)), "actions.dtype"),
    "array strings": (lambda: array_step(np.full((10, 2), "0.1")), "actions.dtype"),
    "array NaN": (lambda: array_step(np.full((10, 2), np.nan)), "actions[0, 0]"),
    "array before reset": (lambda: make("Foraging-v0").step_array(np.zeros((10, 2))), "step"),
    "aec scalar": (lambda: aec_step(0.5), "actions['epuck_0'].shape"),
    "aec NaN": (lambda: aec_step(np.array([np.nan, 0.0])), "actions['epuck_0']"),
    "gym single scalar": (lambda: gym_step("SingleRobot", 0.5), "action.shape"),
    "gym single (3,)": (lambda: gym_step("SingleRobot", np.zeros(3)), "action.shape"),
    "gym single NaN": (lambda: gym_step("SingleRobot", np.array([np.nan, 0.0])), "action"),
    "gym single strings": (lambda: gym_step("SingleRobot", np.array(["0.1", "0.2"])), "action.dtype"),
    "gym swarm (2,)": (lambda: gym_step("Swarm", np.zeros(2)), "actions.shape"),
    "gym swarm complex": (lambda: gym_step("Swarm", np.zeros((10, 2), complex)), "actions.dtype"),
    "vec wrong shape": (lambda: vec_step(np.zeros((10, 3))), "actions.shape"),
    "vec NaN": (lambda: vec_step(np.full((10, 2), np.nan)), "actions[0]"),
    "vec complex": (lambda: vec_step(np.zeros((10, 2), complex)), "actions.dtype"),
    "payload NaN": (lambda: payload_step(np.full((10, 16), np.nan)), "payload[0, 0]"),
    "payload complex": (lambda: payload_step(np.zeros((10, 16), complex)), "payload.dtype"),
    "seed -1": (lambda: make("Foraging-v0").reset(seed=-1), "seed"),
    "seed 'a'": (lambda: make("Foraging-v0").reset(seed="a"), "seed"),
    "seed 1.5": (lambda: Simulator(scenario_config("Foraging-v0")).reset(1.5), "seed"),
    "seed True": (lambda: Simulator(scenario_config("Foraging-v0")).reset(True), "seed"),
    "gym seed -1": (lambda: gymnasium.make("swarm_env/Foraging-Swarm-v0").reset(seed=-1), "seed"),
}

CONFIG_CASES: dict[str, tuple[Callable[[], object], str]] = {
    "radio strength_noise 1e6": (config(radio={"strength_noise": 1e6}), "radio.strength_noise"),
    "radio strength_noise 500": (config(radio={"strength_noise": 500.0}), "radio.strength_noise"),
    "dt 10": (config(dt=10.0), "dt, substeps, robot.max_speed"),
    "dt 1": (config(dt=1.0), "dt, substeps, robot.max_speed"),
    "max_speed 10, motor_force 1e3": (config(robot={"max_speed": 10.0, "motor_force": 1e3}), "robot.max_speed"),
    "max_speed 2": (config(robot={"max_speed": 2.0}), "dt, substeps, robot.max_speed"),
    "motor_force 1e6": (config(robot={"motor_force": 1e6}), "robot.motor_force"),
    "motor_force 20 N on 0.15 kg": (config(robot={"motor_force": 20.0}), "robot.motor_force"),
    "radius 1e154": (config(robot={"radius": 1e154}), "robot.radius"),
    "axle wider than the body": (config(robot={"axle": 0.2}), "robot.axle"),
    "arena_size 1e9": (lambda: scenario_config("Wander-v0", arena_size=1e9), "arena_size"),
    "max_time below dt": (config(max_time=0.01), "max_time"),
    "detector silence 6e17": (config(detector={"silence": 5.9e17}), "detector.silence"),
    "detector suspicion_streak 1e30": (config(detector={"suspicion_streak": 10**30}), "detector.suspicion_streak"),
    "substeps 1e6": (config(substeps=10**6), "substeps"),
    "n_robots 200, random starts": (config(n_robots=200, starts=None), "n_robots"),
    "radio 5": (config(radio=5), "radio"),
    "robot 'x'": (config(robot="x"), "robot"),
    "sensors enabled 5": (config(sensors={"enabled": 5}), "sensors.enabled"),
    "sensors enabled 'gps'": (config(sensors={"enabled": "gps"}), "sensors.enabled"),
    "fault magnitude 'big'": (fault(magnitude="big"), "faults[gps].magnitude"),
    "fault onset_time 'soon'": (fault(onset_time="soon"), "faults[gps].onset_time"),
    "fault unknown key": (fault(strength=1), "faults[0] key"),
    "fault count True": (lambda: scenario_config("Foraging-v0", faults=[{"device": "gps", "count": True}]),
                         "faults[gps].count"),
    "fault robots 'ab'": (lambda: scenario_config("Foraging-v0", faults=[{"device": "gps", "robots": "ab"}]),
                          "faults[gps].robots"),
    "faults 5": (config(faults=5), "faults"),
    "start rows of length 2": (config(starts=((0.5, 0.5),) * 10), "starts[0]"),
    "start rows of strings": (config(starts=(("a", "b", "c"),) * 10), "starts[0]"),
    "coincident starts": (config(starts=((0.5, 0.5, 0.0),) * 10), "starts[1]"),
    "overlapping starts": (config(starts=tuple((0.5 + 0.05 * i, 0.5, 0.0) for i in range(10))), "starts[1]"),
    "zones missing the task's": (config(zones=({**DESTINATION, "name": "d"},)), "zones"),
    "zone centre of 3": (config(zones=({**DESTINATION, "center": (0.75, 1.4, 0.0)},)), "zones[destination].center"),
    "zone reflectance 'x'": (config(zones=({**DESTINATION, "reflectance": "x"},)), "zones[destination].reflectance"),
    "zone without shape": (config(zones=({"name": "destination", "center": (0.75, 1.4)},)), "zones[0].shape"),
    "zone unknown key": (config(zones=({**DESTINATION, "colour_name": "red"},)), "zones[0] key"),
    "objects positions 5": (config(objects={"positions": 5}), "objects.positions"),
    "detector 5": (config(detector=5), "detector"),
    "detector unknown key": (config(detector={"tolerence": 0.1}), "detector key"),
    "dt True": (config(dt=True), "dt"),
    "n_robots 10.0": (config(n_robots=10.0), "n_robots"),
    "name 5": (config(name=5), "name"),
    "max_time '1'": (config(max_time="1"), "max_time"),
    "radio range 'far'": (config(radio={"range": "far"}), "radio.range"),
    "radio relays 'ab'": (config(radio={"relays": "ab"}), "radio.relays"),
    "radio relays 5": (config(radio={"relays": 5}), "radio.relays"),
    "radio loss True": (config(radio={"loss": True}), "radio.loss"),
    "energy capacity -1": (config(energy={"capacity_wh": -1}), "energy.capacity_wh"),
    "camera_half_fov 'x'": (config(sensors={"camera_half_fov": "x"}), "sensors.camera_half_fov"),
    "detector recovery 5": (config(detector={"recovery": 5}), "detector.recovery"),
    "diagnosis_observation 1": (config(diagnosis_observation=1), "diagnosis_observation"),
    "substeps 0": (config(substeps=0), "substeps"),
    "observation 'img'": (config(observation="img"), "observation"),
}


@pytest.mark.parametrize("case", sorted(ACTION_CASES))
def test_a_bad_action_is_an_action_error_naming_it(case: str) -> None:
    call, field = ACTION_CASES[case]
    with pytest.raises(ActionError) as caught:
        call()
    assert str(caught.value).startswith(f"{field}="), str(caught.value)
    assert "is not allowed:" in str(caught.value)


@pytest.mark.parametrize("case", sorted(CONFIG_CASES))
def test_a_bad_config_is_a_config_error_naming_the_field(case: str) -> None:
    call, field = CONFIG_CASES[case]
    with pytest.raises(ConfigError) as caught:
        call()
    assert str(caught.value).startswith(f"{field}="), str(caught.value)
    assert "is not allowed:" in str(caught.value)


def test_nested_sections_accept_the_plain_dict_form() -> None:
    cfg = scenario_config("Foraging-v0", zones=({**DESTINATION, "reflectance": 0.7},),
                          objects={"positions": ((0.5, 0.5),)}, detector={"recovery": "push"})
    assert cfg.zones[0].reflectance == 0.7 and cfg.zones[0].center == (0.75, 1.4)
    assert cfg.objects.positions == ((0.5, 0.5),) and cfg.detector.recovery == "push"
    wander = scenario_config("Wander-v0", objects={"positions": ((0.5, 0.5),)}, robot={"radius": 0.04})
    assert wander.objects.radius == 0.05 and wander.robot.radius == 0.04
    sim = Simulator(cfg)
    sim.reset(0)
    sim.step(np.zeros((10, 2)))


def test_the_substep_bound_names_the_substeps_that_would_resolve_it() -> None:
    with pytest.raises(ConfigError, match="raise substeps to at least 26"):
        scenario_config("Foraging-v0", dt=1.0)
    scenario_config("Foraging-v0", dt=1.0, substeps=26)


def test_every_swarm_the_fit_check_admits_can_be_placed_at_random() -> None:
    for env_id, arena in (("Foraging-v0", 1.5), ("Transport-v0", 5.0)):
        most = int(PLACEABLE_FRACTION * arena**2 / (math.pi * epuck.BODY_RADIUS**2))
        with pytest.raises(ConfigError, match=f"at most {most} robots"):
            scenario_config(env_id, n_robots=most + 1, starts=None)
        for seed in range(2):
            sim = Simulator(scenario_config(env_id, n_robots=most, starts=None))
            sim.reset(seed)
            pos = sim.world.robot_pos
            gaps = np.hypot(*(pos[:, None] - pos[None]).transpose(2, 0, 1)) + np.eye(most)
            assert gaps.min() >= 2 * epuck.BODY_RADIUS


def test_a_refused_action_leaves_the_episode_as_it_was() -> None:
    env, twin = parallel(), parallel()
    with pytest.raises(ActionError):
        env.step({**{a: np.zeros(2) for a in env.agents}, "epuck_3": np.array([np.nan, 0.0])})
    actions = {a: np.full(2, 0.5) for a in env.agents}
    assert env.step(actions)[0]["epuck_0"].tobytes() == twin.step(actions)[0]["epuck_0"].tobytes()
