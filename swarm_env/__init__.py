"""swarm_env: a fault-tolerant e-puck swarm simulator behind PettingZoo and Gymnasium.

``swarm_env.make("Foraging-v0", n_robots=10)`` returns a PettingZoo
ParallelEnv; ``gymnasium.make("swarm_env/Foraging-SingleRobot-v0")`` a
single-agent view. See docs/architecture.md.
"""

from __future__ import annotations

from swarm_env import kernel_cache as kernel_cache  # first: numba's cache stamps for every kernel below
from swarm_env.config import ScenarioConfig
from swarm_env.errors import ConfigError
from swarm_env.registry import PRESETS, gym_ids, make, register_gym_envs, scenario_config
from swarm_env.simulator import Simulator

__all__ = ["PRESETS", "ConfigError", "ScenarioConfig", "Simulator", "gym_ids", "make", "scenario_config"]
__version__ = "0.1.0"

register_gym_envs()
