"""The wander slot as a PettingZoo ParallelEnv: one arena, one agent per robot, present while in the slot.

Multi-agent libraries that read PettingZoo (RLlib through
``ParallelPettingZooEnv``, say) get the same task as SB3 does from
:class:`swarm_env.train.vec_env.WanderVecEnv`, which this wraps with one arena: the
thesis's controller runs every robot, and the policy drives those in the
wander state. Each step's observations hold only the robots the policy
drives next, so a robot outside the slot neither acts nor yields a sample;
its time out of the slot folds into the transition it started before it
left. Rewards go to the robots that acted. ``terminations`` and
``truncations`` list every agent, all ``False`` until the arena's run ends
(its task done: terminated; ``max_time``: truncated), when every agent gets
its last observation.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from swarm_env.errors import ActionError
from swarm_env.robot.actuators import check_wheels
from swarm_env.train.vec_env import WanderVecEnv


class WanderSlotParallelEnv(ParallelEnv):
    """The wander slot of one arena of ``scenario`` (any config ``overrides``) as a ParallelEnv."""

    metadata: ClassVar[dict[str, Any]] = {"name": "swarm_env_wander_slot_v0", "render_modes": []}

    def __init__(self, scenario: str = "Foraging-v0", seed: int = 0, **overrides: Any) -> None:
        self.slots = WanderVecEnv(scenario, arenas=1, seed=seed, **overrides)
        self.possible_agents = [f"epuck_{i}" for i in range(self.slots.n_robots)]
        self.agents: list[str] = []
        self._index = {agent: i for i, agent in enumerate(self.possible_agents)}

    def observation_space(self, agent: str) -> spaces.Space:
        return self.slots.observation_space

    def action_space(self, agent: str) -> spaces.Space:
        return self.slots.action_space

    def _in_slot(self, features: np.ndarray) -> dict[str, np.ndarray]:
        acting = self.slots.in_slot[0]
        return {agent: features[i] for agent, i in self._index.items() if acting[i]}

    def reset(self, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[dict, dict]:
        if seed is not None:
            self.slots.seed(seed)
        features = self.slots.reset()
        self.agents = list(self.possible_agents)
        obs = self._in_slot(features)
        return obs, {agent: {} for agent in obs}

    def step(self, actions: dict[str, Any]) -> tuple[dict, dict, dict, dict, dict]:
        if not self.agents:
            raise ActionError("step", "after the run ended", "call reset() first")
        acting = self.slots.in_slot[0]
        wheels = np.zeros((len(self.possible_agents), 2), dtype=np.float32)
        for agent, action in actions.items():
            if agent not in self._index or not acting[self._index[agent]]:
                raise ActionError("actions key", agent, "actions only for the agents observed last step")
            wheels[self._index[agent]] = check_wheels(f"actions[{agent!r}]", action)
        runs = int(self.slots.runs[0])
        features, rewards, _, infos = self.slots.step(wheels)
        over = int(self.slots.runs[0]) != runs
        reward = {agent: float(rewards[i]) for agent, i in self._index.items() if acting[i]}
        if over:
            timed_out = infos[0]["run_end"] == "max_time"
            obs = {agent: infos[i]["terminal_observation"] for agent, i in self._index.items()}
            reward = {agent: reward.get(agent, 0.0) for agent in obs}
            terminations = {agent: not timed_out for agent in self.agents}
            truncations = {agent: timed_out for agent in self.agents}
            self.agents = []
        else:
            obs = self._in_slot(features)
            terminations = {agent: False for agent in self.agents}
            truncations = dict(terminations)
        return obs, reward, terminations, truncations, {agent: {} for agent in obs}
