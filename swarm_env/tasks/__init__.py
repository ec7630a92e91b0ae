"""Scenarios: one module per thesis task (layout, preset config, task logic)."""

from __future__ import annotations

from swarm_env.config import ScenarioConfig
from swarm_env.tasks.base import Task
from swarm_env.tasks.foraging import ForagingTask
from swarm_env.tasks.transport import TransportTask
from swarm_env.tasks.wander import WanderTask


def make_task(config: ScenarioConfig) -> Task:
    """The task object for ``config.task``."""
    tasks: dict[str, type] = {"wander": WanderTask, "foraging": ForagingTask, "transport": TransportTask}
    return tasks[config.task]()
