"""Scenario ids for ``swarm_env.make`` and Gymnasium ids for the single-agent views.

PettingZoo ids (``swarm_env.make``): one per scenario that ``swarm_env/tasks/``
declares (``Wander-v0``, ``Foraging-v0``, ``Transport-v0``). Gymnasium ids
(``gymnasium.make``, registered on ``import swarm_env``):
``swarm_env/<Scenario>-SingleRobot-v0`` and ``swarm_env/<Scenario>-Swarm-v0``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import gymnasium

from swarm_env.config import ScenarioConfig
from swarm_env.errors import ConfigError
from swarm_env.tasks import SCENARIOS, check_task

PRESETS: dict[str, Callable[..., ScenarioConfig]] = {env_id: scenario.config for env_id, scenario in SCENARIOS.items()}
"""Every scenario's preset by PettingZoo id, as ``swarm_env/tasks/`` declares them."""
APIS = ("parallel", "aec")
GYM_VIEWS = {"SingleRobot": "swarm_env.gym_envs:SingleRobotEnv", "Swarm": "swarm_env.gym_envs:SwarmBatchEnv"}


def scenario_config(env_id: str, **overrides: Any) -> ScenarioConfig:
    """The validated config of a registered scenario with ``overrides`` applied."""
    if env_id not in PRESETS:
        raise ConfigError("id", env_id, f"one of {sorted(PRESETS)}")
    config = PRESETS[env_id](**overrides)
    check_task(config)
    return config


def make(env_id: str, render_mode: str | None = None, api: str = "parallel", **overrides: Any) -> Any:
    """A PettingZoo env for a registered scenario: ``parallel`` (default) or ``aec``."""
    from swarm_env.env import SwarmParallelEnv, aec_env

    if api not in APIS:
        raise ConfigError("api", api, f"one of {APIS}")
    config = scenario_config(env_id, **overrides)
    if api == "aec":
        return aec_env(config, render_mode=render_mode)
    return SwarmParallelEnv(config, render_mode=render_mode)


def make_gym_view(view: str, scenario: str, render_mode: str | None = None, **kwargs: Any) -> gymnasium.Env:
    """The Gymnasium entry point of every id: the ``view`` of ``scenario``, with ``learner``, ``teammates``
    and ``reward`` going to the view and every other keyword to the scenario's config. A module-level
    function named by string, so that specs serialise and envs pickle."""
    import importlib

    if view not in GYM_VIEWS:
        raise ConfigError("view", view, f"one of {sorted(GYM_VIEWS)}")
    module, name = GYM_VIEWS[view].split(":")
    view_args = {k: kwargs.pop(k) for k in ("learner", "teammates", "reward") if k in kwargs}
    cls = getattr(importlib.import_module(module), name)
    return cls(scenario_config(scenario, **kwargs), render_mode=render_mode, **view_args)


def gym_ids() -> list[str]:
    """Every Gymnasium id this package registers."""
    return [f"swarm_env/{env_id.removesuffix('-v0')}-{view}-v0" for env_id in PRESETS for view in GYM_VIEWS]


def register_gym_envs() -> None:
    """Register the single-agent views with Gymnasium (idempotent). ``max_episode_steps`` is the preset's
    ``max_time`` in steps, where the env truncates by itself; with a longer ``max_time`` override, pass a
    matching ``max_episode_steps`` to ``gymnasium.make`` too."""
    for env_id, preset in PRESETS.items():
        config = preset()
        for view in GYM_VIEWS:
            gym_id = f"swarm_env/{env_id.removesuffix('-v0')}-{view}-v0"
            if gym_id not in gymnasium.registry:
                gymnasium.register(
                    id=gym_id,
                    entry_point="swarm_env.registry:make_gym_view",
                    kwargs={"view": view, "scenario": env_id},
                    max_episode_steps=math.ceil(config.max_time / config.dt - 1e-9),
                )
