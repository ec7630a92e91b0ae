"""Property-based tests: random valid configs and action sequences keep the simulator's invariants, and
random invalid configs are always refused with a named ConfigError.

Invariants, for every valid config and actions: no NaN or infinity in an observation, no robot outside
the walls, no overlap of 1 cm or more, the same seed giving the same bits, and the compiled kernels
giving the numpy references' bits. The CI runs ``EXAMPLES`` examples of each, the same ones every time
(derandomised); the ``slow`` variants draw ``FUZZ_EXAMPLES`` new ones each run.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from swarm_env import ConfigError, compiled, scenario_config
from swarm_env.config import MAX_SUBSTEP_TRAVEL, DetectorConfig, EnergyConfig, RadioConfig, RobotConfig, SensorConfig
from swarm_env.simulator import Simulator

EXAMPLES = 25
FUZZ_EXAMPLES = 300
STEPS = 40
OVERLAP = 0.01
SECTIONS = {"robot": RobotConfig, "sensors": SensorConfig, "radio": RadioConfig, "energy": EnergyConfig,
            "detector": DetectorConfig}


@st.composite
def valid_scenarios(draw: st.DrawFn) -> tuple[dict, int]:
    """Overrides of a valid scenario (a random swarm in a random arena, random noise, physics within the
    substep bound, sometimes the detector) and a seed."""
    env_id = draw(st.sampled_from(["Wander-v0", "Foraging-v0"]))
    arena = 1.5 if env_id == "Foraging-v0" else draw(st.floats(0.6, 3.0))
    max_speed = draw(st.floats(0.02, 0.4))
    substeps = draw(st.integers(1, 4))
    dt = draw(st.floats(0.01, 0.2).filter(lambda d: max_speed * d / substeps <= MAX_SUBSTEP_TRAVEL))
    overrides = {
        "n_robots": draw(st.integers(1, 24)),
        "starts": None,
        "dt": dt,
        "substeps": substeps,
        "max_time": 1000.0,
        "wander_speed": draw(st.floats(0.01, max_speed)),
        "robot": {"max_speed": max_speed, "motor_force": draw(st.floats(0.05, 5.0)),
                  "unpowered_hold": draw(st.floats(0.0, 1.0))},
        "sensors": {"gps_sigma": draw(st.floats(0.0, 0.05)), "compass_sigma": draw(st.floats(0.0, 0.1)),
                    "ir_noise": draw(st.floats(0.0, 0.3))},
        "radio": {"range": draw(st.floats(0.1, 3.0)), "strength_noise": draw(st.floats(0.0, 1.0)),
                  "loss": draw(st.floats(0.0, 0.9))},
    }
    if env_id == "Wander-v0":
        overrides["arena_size"] = arena
        overrides["objects"] = None
    if draw(st.booleans()):
        overrides["detector"] = {"recovery": draw(st.sampled_from(["none", "shutdown", "bridge"]))}
    return {"env_id": env_id, **overrides}, draw(st.integers(0, 2**32 - 1))


def rollout(overrides: dict, seed: int) -> tuple[bytes, Simulator]:
    """STEPS steps of random wheel commands drawn from ``seed``; the observations' bytes and the simulator."""
    overrides = dict(overrides)
    config = scenario_config(overrides.pop("env_id"), **overrides)
    sim = Simulator(config)
    obs = [sim.reset(seed)]
    actions = np.random.default_rng(seed).uniform(-1.0, 1.0, (STEPS, config.n_robots, 2))
    for wheels in actions:
        obs.append(sim.step(wheels)[0])
        r = config.robot.radius
        inside = (sim.world.robot_pos >= r - OVERLAP) & (sim.world.robot_pos <= config.arena_size - r + OVERLAP)
        assert inside.all(), f"a robot left the arena at step {sim.steps}: {sim.world.robot_pos[~inside.all(1)]}"
        assert sim.world.max_penetration() < OVERLAP, f"overlap {sim.world.max_penetration():.4f} m"
    stacked = np.stack(obs)
    assert np.isfinite(stacked).all(), "an observation is not finite"
    return stacked.tobytes(), sim


def check_invariants(overrides: dict, seed: int) -> None:
    first, _ = rollout(overrides, seed)
    again, _ = rollout(overrides, seed)
    assert first == again, "the same seed gave different bits"
    enabled = compiled.ENABLED
    try:
        compiled.ENABLED = not enabled
        other, _ = rollout(overrides, seed)
    finally:
        compiled.ENABLED = enabled
    assert first == other, "the compiled kernels and the numpy references gave different bits"


@settings(max_examples=EXAMPLES, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(valid_scenarios())
def test_valid_configs_and_actions_keep_the_invariants(case: tuple[dict, int]) -> None:
    check_invariants(*case)


@pytest.mark.slow
@settings(max_examples=FUZZ_EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(valid_scenarios())
def test_valid_configs_and_actions_keep_the_invariants_fuzz(case: tuple[dict, int]) -> None:
    check_invariants(*case)


BAD_VALUES = st.one_of(
    st.sampled_from([-1, 0, -0.5, 1e9, -1e9, math.nan, math.inf, -math.inf, True, False, None, "x", "1", "",
                     [], [1, 2], (0.5,), {}, {"a": 1}, 1j, 10**30]),
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(-10**6, 10**6),
    st.text(max_size=5),
)


def top_fields() -> list[str]:
    from swarm_env.config import ScenarioConfig

    return [f.name for f in dataclasses.fields(ScenarioConfig)]


def section_fields() -> list[tuple[str, str]]:
    return [(name, f.name) for name, cls in SECTIONS.items() for f in dataclasses.fields(cls)]


@st.composite
def bad_overrides(draw: st.DrawFn) -> dict:
    """One field, top level or in a section, set to a value that is likely bad."""
    value = draw(BAD_VALUES)
    if draw(st.booleans()):
        return {draw(st.sampled_from(top_fields())): value}
    section, name = draw(st.sampled_from(section_fields()))
    return {section: {name: value}}


def check_refused_or_runs(overrides: dict) -> None:
    try:
        config = scenario_config("Foraging-v0", **overrides)
    except ConfigError as error:
        assert " is not allowed: " in str(error)
        return
    sim = Simulator(config)
    obs = sim.reset(0)
    for _ in range(3):
        obs, _, _, truncated = sim.step(np.zeros((config.n_robots, 2)))
        assert np.isfinite(obs).all()
        if truncated.all():
            break


@settings(max_examples=10 * EXAMPLES, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(bad_overrides())
def test_a_random_bad_field_is_refused_by_name_or_the_config_runs(overrides: dict) -> None:
    check_refused_or_runs(overrides)


@pytest.mark.slow
@settings(max_examples=10 * FUZZ_EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(bad_overrides())
def test_a_random_bad_field_is_refused_by_name_or_the_config_runs_fuzz(overrides: dict) -> None:
    check_refused_or_runs(overrides)


EDGES = {
    "robots touching": {"env_id": "Wander-v0", "n_robots": 3, "objects": None,
                        "starts": ((0.5, 0.5, 0.0), (0.5750001, 0.5, math.pi), (0.5, 0.5750001, 1.0))},
    "robots against the walls": {"env_id": "Wander-v0", "n_robots": 2, "objects": None,
                                 "starts": ((0.0375, 0.0375, -2.4), (1.4625, 1.4625, 0.8))},
    "the largest strength noise": {"env_id": "Foraging-v0", "radio": {"strength_noise": 1.0}, "detector": {}},
    "no noise at all": {"env_id": "Foraging-v0", "detector": {},
                        "sensors": {"gps_sigma": 0.0, "compass_sigma": 0.0, "ir_noise": 0.0, "ir_gain_spread": 0.0,
                                    "ground_noise": 0.0},
                        "radio": {"strength_noise": 0.0}},
    "the substep bound itself": {"env_id": "Foraging-v0", "substeps": 1,
                                 "dt": MAX_SUBSTEP_TRAVEL / RobotConfig().max_speed},
}


@pytest.mark.parametrize("edge", sorted(EDGES))
def test_the_two_compute_paths_agree_at_the_edges(edge: str) -> None:
    check_invariants(EDGES[edge], 3)
