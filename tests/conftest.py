"""Shared fixtures: small hand-built scenarios with noise switched off where a test needs exact values."""

from __future__ import annotations

import os

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")

import pytest

from swarm_env.config import RadioConfig, ScenarioConfig, SensorConfig

QUIET_SENSORS = SensorConfig(ir_noise=0.0, ir_gain_spread=0.0, ground_noise=0.0, gps_sigma=0.0, compass_sigma=0.0)


def quiet_scenario(starts, arena_size=1.5, radio=None, sensors=QUIET_SENSORS, **kw) -> ScenarioConfig:
    """A wander scenario with the given robot starts and noise-free sensors."""
    return ScenarioConfig(
        name="test",
        task="wander",
        arena_size=arena_size,
        n_robots=len(starts),
        starts=tuple(starts),
        sensors=sensors,
        radio=radio or RadioConfig(strength_noise=0.0),
        **kw,
    )


@pytest.fixture
def quiet():
    return quiet_scenario
