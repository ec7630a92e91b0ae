"""Scenarios: one module per task (layout, preset config, task logic), found by discovery.

Every module of this package that defines a module-level ``SCENARIO``
(a :class:`~swarm_env.tasks.base.Scenario`) is a scenario: ``swarm_env.make``,
``gymnasium.make``, the experiment runner and ``swarm-env run`` read this
registry, so adding a scenario is adding one file here.
"""

from __future__ import annotations

import importlib
import pkgutil

from swarm_env.config import ScenarioConfig
from swarm_env.errors import ConfigError
from swarm_env.tasks.base import Scenario, Task


def discover() -> dict[str, Scenario]:
    """Every ``SCENARIO`` declared by a module of this package, by id (an id declared twice is refused)."""
    found: dict[str, Scenario] = {}
    for module in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
        scenario = getattr(importlib.import_module(f"{__name__}.{module.name}"), "SCENARIO", None)
        if isinstance(scenario, Scenario):
            if scenario.id in found:
                raise ConfigError("SCENARIO.id", scenario.id, f"an id no other module declares ({module.name})")
            found[scenario.id] = scenario
    return found


SCENARIOS: dict[str, Scenario] = discover()
"""Every scenario, by PettingZoo id."""


def for_task(task: str) -> Scenario:
    """The scenario that runs ``config.task == task``."""
    for scenario in SCENARIOS.values():
        if scenario.task == task:
            return scenario
    raise ConfigError("task", task, f"one of {sorted({s.task for s in SCENARIOS.values()})}")


def check_task(config: ScenarioConfig) -> Scenario:
    """Refuse a config whose task is unknown or lacks a zone its task reads by name; return its scenario."""
    scenario = for_task(config.task)
    names = tuple(zone.name for zone in config.zones)
    for needed in scenario.zones:
        if needed not in names:
            raise ConfigError("zones", names, f"zones including {needed!r}, which the {config.task} task uses")
    return scenario


def make_task(config: ScenarioConfig) -> Task:
    """The task object for ``config.task``."""
    return check_task(config).task_class()
