"""Single-agent Gymnasium views of a swarm.

* :class:`SingleRobotEnv`: one learning robot among scripted teammates.
  Observation and action are that robot's; the teammates act through a
  policy over the swarm's observations (Braitenberg wander by default).
  In foraging and transport its reward is, by default, the task's plus the
  wander slot's shaping (``swarm_env.rewards``: new floor covered, IR
  contact), so that a learner gets a signal before its first delivery.
* :class:`SwarmBatchEnv`: the whole swarm as one agent with a batched
  (N, 2) action and (N, D) observation; the reward is the swarm's mean.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from swarm_env import plugins
from swarm_env.config import ScenarioConfig
from swarm_env.errors import ConfigError
from swarm_env.render import RENDER_MODES, RenderSlot
from swarm_env.rewards import WanderCoverage, WanderReward
from swarm_env.robot import actuators
from swarm_env.simulator import Simulator, check_seed

Policy = Callable[[np.ndarray], np.ndarray]
REWARDS = ("task", "shaped")


def _teammate_policy(name: str | Policy, config: ScenarioConfig) -> Policy:
    if callable(name):
        return name
    if name == "braitenberg":
        from swarm_env.agents.wander import BraitenbergWander

        return BraitenbergWander()
    if name == "idle":
        return lambda obs: np.zeros((len(obs), 2))
    if isinstance(name, str) and name.endswith(plugins.POLICY_FILES):
        from swarm_env.agents.learned import wander_slot

        return wander_slot(config.with_overrides(wander=name))
    raise ConfigError(
        "teammates", name, "'braitenberg', 'idle', a trained wander policy's .npz or .zip, or a callable "
        "obs (N, D) -> actions (N, 2)",
    )


class _SwarmGymEnv(gym.Env):
    metadata: ClassVar[dict[str, Any]] = {"render_modes": list(RENDER_MODES), "render_fps": 15}

    def __init__(self, config: ScenarioConfig, render_mode: str | None = None) -> None:
        self._render = RenderSlot(config, render_mode)
        self.config = config
        self.render_mode = render_mode
        self.sim = Simulator(config)

    def _info(self) -> dict[str, Any]:
        truth = self.sim.ground_truth()
        return {"true_pose": truth["pose"], "true_distance": truth["distance"], "task": self.sim.task.info()}

    def render(self) -> np.ndarray | None:
        return self._render.draw(self.sim)

    def close(self) -> None:
        self._render.close()


class SingleRobotEnv(_SwarmGymEnv):
    """Robot ``learner`` learns; the others follow ``teammates``."""

    def __init__(
        self,
        config: ScenarioConfig,
        learner: int = 0,
        teammates: str | Policy = "braitenberg",
        render_mode: str | None = None,
        reward: str | None = None,
    ) -> None:
        super().__init__(config, render_mode)
        if not (isinstance(learner, int) and 0 <= learner < config.n_robots):
            raise ConfigError("learner", learner, f"a robot index in [0, {config.n_robots - 1}]")
        reward = reward or ("task" if config.task == "wander" else "shaped")
        if reward not in REWARDS:
            raise ConfigError("reward", reward, f"None (shaped for foraging and transport) or one of {REWARDS}")
        self.shaping = WanderCoverage(WanderReward(), 1, config.arena_size) if reward == "shaped" else None
        self.learner = learner
        self.teammates = _teammate_policy(teammates, config)
        self.observation_space = self.sim.layout.box()
        self.action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        self._obs = np.zeros((config.n_robots, self.sim.layout.size), dtype=np.float32)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict]:
        super().reset(seed=check_seed(seed))
        self._obs = self.sim.reset(int(self.np_random.integers(2**63)) if seed is None else seed)
        if self.shaping is not None:
            self.shaping.enter(np.ones(1, dtype=bool), self.sim.world.robot_pos[[self.learner]])
        return self._obs[self.learner], self._info()

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        actions = np.asarray(self.teammates(self._obs), dtype=float)
        actions[self.learner] = actuators.check_wheels("action", action)
        self._obs, rewards, terminated, truncated = self.sim.step(actions)
        i = self.learner
        reward = float(rewards[i])
        if self.shaping is not None:
            moving = np.array([bool(self.sim.powered[i])])
            reward += float(self.shaping.step(moving, np.zeros(1, dtype=bool), self.sim.world.robot_pos[[i]],
                                              self.sim.ir[[i]])[0])
        return self._obs[i], reward, bool(terminated[i]), bool(truncated[i]), self._info()


class SwarmBatchEnv(_SwarmGymEnv):
    """Every robot at once: action (N, 2), observation (N, D), mean reward."""

    def __init__(self, config: ScenarioConfig, render_mode: str | None = None) -> None:
        super().__init__(config, render_mode)
        layout = self.sim.layout
        n = config.n_robots
        self.observation_space = spaces.Box(
            np.tile(layout.low, (n, 1)), np.tile(layout.high, (n, 1)), dtype=np.float32
        )
        self.action_space = spaces.Box(-1.0, 1.0, shape=(n, 2), dtype=np.float32)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict]:
        super().reset(seed=check_seed(seed))
        obs = self.sim.reset(int(self.np_random.integers(2**63)) if seed is None else seed)
        return obs, self._info()

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        obs, rewards, _, truncated = self.sim.step(action)
        return obs, float(rewards.mean()), bool(self.sim.task.completed), bool(truncated.all()), self._info()
