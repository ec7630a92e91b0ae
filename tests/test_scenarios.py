"""Scenarios are found, not listed: a new file in ``swarm_env/tasks/`` is a scenario of ``swarm_env.make``,
``gymnasium.make`` and ``swarm-env run`` with no other edit."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from swarm_env.errors import ConfigError
from swarm_env.tasks import SCENARIOS, for_task
from swarm_env.train.episode import controller_for

ROOT = Path(__file__).resolve().parents[1]
TOY = '''"""A toy scenario: three robots wander a 1 m arena for 5 s."""

from swarm_env.config import ScenarioConfig
from swarm_env.tasks.base import Scenario
from swarm_env.tasks.wander import WanderTask


def config(**overrides):
    base = ScenarioConfig(name="toy", task="toy_patrol", arena_size=1.0, n_robots=3, max_time=5.0)
    return base.with_overrides(**overrides)


SCENARIO = Scenario(id="ToyPatrol-v0", task="toy_patrol", config=config, task_class=WanderTask)
'''
USE = """
import gymnasium, numpy as np, swarm_env
env = swarm_env.make("ToyPatrol-v0")
env.reset(seed=0)
env.step({agent: np.zeros(2) for agent in env.agents})
view = gymnasium.make("swarm_env/ToyPatrol-SingleRobot-v0")
view.reset(seed=0)
view.step(np.zeros(2, dtype=np.float32))
print("made", env.sim.n_robots, view.spec.max_episode_steps)
"""


def test_the_thesis_scenarios_are_found_with_their_controllers():
    assert sorted(SCENARIOS) == ["Foraging-v0", "Transport-v0", "Wander-v0"]
    assert [SCENARIOS[i].name for i in sorted(SCENARIOS)] == ["foraging", "transport", "wander"]
    assert type(controller_for("transport")).__name__ == "PairTransporter"
    assert type(controller_for("wander")).__name__ == "WanderController"
    with pytest.raises(ConfigError, match="task='dance'"):
        for_task("dance")


def test_a_new_file_in_tasks_is_a_scenario_everywhere(tmp_path: Path) -> None:
    """In a copy of the package laid out as a wheel installs it (``agents`` and ``train`` inside)."""
    ignore = shutil.ignore_patterns("__pycache__", "models")
    shutil.copytree(ROOT / "swarm_env", tmp_path / "swarm_env", ignore=ignore)
    for subpackage in ("agents", "train"):
        shutil.copytree(ROOT / subpackage, tmp_path / "swarm_env" / subpackage, ignore=ignore)
    (tmp_path / "swarm_env" / "tasks" / "toy_patrol.py").write_text(TOY)
    env = {**os.environ, "PYTHONPATH": str(tmp_path), "SWARM_ENV_COMPILED": "0", "SDL_VIDEODRIVER": "dummy"}
    made = subprocess.run([sys.executable, "-c", USE], cwd=tmp_path, env=env, capture_output=True, text=True)
    assert made.returncode == 0, made.stderr
    assert made.stdout.split() == ["made", "3", "79"]
    run = subprocess.run([sys.executable, "-m", "swarm_env.train.cli", "run", "toypatrol", "--max-time", "1"],
                         cwd=tmp_path, env=env, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert "toypatrol, 3 robots, seed 0" in run.stdout
