"""Bad values fail at construction, naming the field, the value and what is allowed."""

from __future__ import annotations

import numpy as np
import pytest

import swarm_env
from swarm_env.config import DetectorConfig, ObjectConfig, RadioConfig, RobotConfig, ScenarioConfig, SensorConfig
from swarm_env.simulator import Simulator


@pytest.mark.parametrize(
    ("build", "field", "value"),
    [
        (lambda: ScenarioConfig(n_robots=0), "n_robots", "0"),
        (lambda: RadioConfig(range=-0.4), "radio.range", "-0.4"),
        (lambda: RadioConfig(loss=1.5), "radio.loss", "1.5"),
        (lambda: SensorConfig(enabled=("proximity", "lidar")), "sensors.enabled", "'lidar'"),
        (lambda: SensorConfig(gps_sigma=-1.0), "sensors.gps_sigma", "-1.0"),
        (lambda: ScenarioConfig(arena_size=0.3, n_robots=50), "n_robots", "50"),
        (lambda: ScenarioConfig(n_robots=1, starts=((2.0, 0.5, 0.0),)), "starts[0]", "(2.0, 0.5)"),
        (lambda: Simulator(ScenarioConfig(task="dance")), "task", "'dance'"),
        (lambda: ScenarioConfig(dt=0.0), "dt", "0.0"),
        (lambda: ScenarioConfig(objects=ObjectConfig(positions=((-1.0, 0.5),))), "objects.positions[0]", "(-1.0"),
        (lambda: ScenarioConfig(n_robots=3, radio=RadioConfig(relays=(5,))), "radio.relays[]", "5"),
        (lambda: RobotConfig(unpowered_hold=1.5), "robot.unpowered_hold", "1.5"),
        (lambda: RobotConfig(stopped_hold=-0.1), "robot.stopped_hold", "-0.1"),
        (lambda: ScenarioConfig(wander_speed=0.5), "wander_speed", "0.5"),
        (lambda: ScenarioConfig(wander_speed=0.0), "wander_speed", "0.0"),
        (lambda: DetectorConfig(suspicion_memory=0.0), "detector.suspicion_memory", "0.0"),
        (lambda: DetectorConfig(confirmation="vote"), "detector.confirmation", "'vote'"),
        (lambda: DetectorConfig(push_clearance=-0.1), "detector.push_clearance", "-0.1"),
        (lambda: DetectorConfig(push_retries=-1), "detector.push_retries", "-1"),
        (lambda: DetectorConfig(push_retries=1.5), "detector.push_retries", "1.5"),
        (lambda: DetectorConfig(jump_tolerance=0.0), "detector.jump_tolerance", "0.0"),
        (lambda: DetectorConfig(jump_streak=0), "detector.jump_streak", "0"),
        (lambda: DetectorConfig(track_check="yes"), "detector.track_check", "'yes'"),
        (lambda: DetectorConfig(track_alone=1), "detector.track_alone", "1"),
        (lambda: DetectorConfig(track_alone=True, track_check=False), "detector.track_alone", "True"),
    ],
)
def test_bad_config_names_field_value_and_allowed(build, field, value):
    with pytest.raises(swarm_env.ConfigError) as caught:
        build()
    message = str(caught.value)
    assert message.startswith(f"{field}=") and value in message and "is not allowed:" in message


def test_layout_too_short_for_swarm():
    with pytest.raises(swarm_env.ConfigError, match=r"n_robots=21 .*at most 20 robots for this start layout"):
        swarm_env.make("Foraging-v0", n_robots=21)


def test_random_placement_covers_larger_swarms():
    env = swarm_env.make("Foraging-v0", n_robots=30, starts=None)
    env.reset_array(seed=0)
    pos = env.sim.world.robot_pos
    gaps = np.linalg.norm(pos[:, None] - pos[None], axis=-1) + np.eye(30)
    assert gaps.min() >= 2 * env.config.robot.radius


def test_unknown_override_and_section_keys():
    with pytest.raises(swarm_env.ConfigError, match="config key='robots'"):
        swarm_env.make("Foraging-v0", robots=3)
    with pytest.raises(swarm_env.ConfigError, match="radio key='reach'"):
        swarm_env.make("Foraging-v0", radio={"reach": 1.0})
    with pytest.raises(swarm_env.ConfigError, match="id='Dance-v0'"):
        swarm_env.make("Dance-v0")


@pytest.mark.parametrize("bad", [1.5, np.nan, -2.0])
def test_bad_wheel_command_is_an_error_not_a_clamp(bad):
    env = swarm_env.make("Wander-v0", n_robots=3)
    env.reset_array(seed=0)
    actions = np.zeros((3, 2))
    actions[1, 0] = bad
    with pytest.raises(swarm_env.ConfigError, match=r"actions\[1, 0\]=.* a wheel command in \[-1, 1\]"):
        env.step_array(actions)


def test_wrong_action_shape_is_an_error():
    env = swarm_env.make("Wander-v0", n_robots=3)
    env.reset_array(seed=0)
    with pytest.raises(swarm_env.ConfigError, match=r"actions.shape=\(2, 2\)"):
        env.step_array(np.zeros((2, 2)))


def test_disabled_sensor_reads_zero():
    env = swarm_env.make("Wander-v0", n_robots=3, sensors={"enabled": ("proximity", "radio")})
    obs = env.reset_array(seed=0)
    fields = env.sim.layout.fields
    assert not obs[:, fields["gps"].slice].any()
    assert not obs[:, fields["camera"].slice].any()
    assert obs[:, fields["ir"].slice].all()


def test_bad_render_mode():
    with pytest.raises(swarm_env.ConfigError, match="render_mode='movie'"):
        swarm_env.make("Wander-v0", render_mode="movie")
