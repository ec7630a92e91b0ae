"""PettingZoo adapters over the array API.

:class:`SwarmParallelEnv` is a ``pettingzoo.ParallelEnv`` whose agents are
``epuck_0 ... epuck_{N-1}``. It is a thin layer: each step turns the action
dict into an (N, 2) array, calls :meth:`Simulator.step`, and splits the
results back into dicts. :meth:`SwarmParallelEnv.step_array` skips the dicts.

``infos`` carry each robot's ground truth, kept apart from its observation:
true pose and distance, energy, its fault (device, mode, onset; ``None``
when healthy), whether the swarm has announced it faulty, and this step's
detection events that involve it (as subject or observer).

Robots that stop (shut down, halted as a relay, or battery flat) are terminated and leave
``agents`` on the next step, as PettingZoo expects; the task's completion
terminates everyone and ``max_time`` truncates everyone.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv
from pettingzoo.utils.conversions import parallel_to_aec_wrapper
from pettingzoo.utils.wrappers import OrderEnforcingWrapper

from swarm_env.config import ScenarioConfig
from swarm_env.errors import ActionError, ConfigError
from swarm_env.render import RENDER_MODES, RenderSlot
from swarm_env.robot import actuators
from swarm_env.simulator import Simulator


class SwarmParallelEnv(ParallelEnv):
    """A swarm of e-pucks as a PettingZoo ParallelEnv."""

    metadata: ClassVar[dict[str, Any]] = {
        "name": "swarm_env_v0",
        "render_modes": list(RENDER_MODES),
        "render_fps": 15,
        "is_parallelizable": True,
    }

    def __init__(self, config: ScenarioConfig, render_mode: str | None = None) -> None:
        self._render = RenderSlot(config, render_mode)
        self.config = config
        self.render_mode = render_mode
        self.metadata = {**self.metadata, "name": f"swarm_env_{config.name}_v0"}
        self.sim = Simulator(config)
        self.possible_agents = [f"epuck_{i}" for i in range(config.n_robots)]
        self.agents: list[str] = []
        self._index = {agent: i for i, agent in enumerate(self.possible_agents)}
        layout = self.sim.layout
        self._observation_space = layout.dict_space() if config.observation == "dict" else layout.box()
        self._action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        self._seed: int | None = None
        self._episodes = 0

    def observation_space(self, agent: str) -> spaces.Space:
        return self._observation_space

    def action_space(self, agent: str) -> spaces.Space:
        return self._action_space

    # -- array API ----------------------------------------------------------

    def reset_array(self, seed: int | None = None) -> np.ndarray:
        """Reset and return observations as an (N, D) array.

        ``seed=None`` after a seeded reset continues with ``seed + episodes so
        far``: later episodes differ from the first but stay reproducible.
        """
        if seed is None and self._seed is not None:
            seed = self._seed + self._episodes
        elif seed is not None:
            self._seed, self._episodes = seed, 0
        self._episodes += 1
        obs = self.sim.reset(seed)
        self.agents = list(self.possible_agents)
        return obs

    def step_array(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Step with an (N, 2) array; returns (obs, rewards, terminated, truncated) arrays over all robots."""
        return self.sim.step(actions)

    # -- PettingZoo API ---------------------------------------------------

    def reset(
        self, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, Any], dict[str, dict[str, Any]]]:
        obs = self.reset_array(seed)
        if self.render_mode == "human":
            self.render()
        return self._split_obs(obs), self._infos()

    def step(self, actions: dict[str, Any]) -> tuple[dict, dict, dict, dict, dict]:
        obs, rewards, terminated, truncated = self.sim.step(self._commands(actions))
        live = self.agents
        rows = slice(None) if len(live) == len(self.possible_agents) else [self._index[a] for a in live]
        obs_out = self._split_obs(obs, live)
        rewards_out = dict(zip(live, rewards[rows].tolist(), strict=True))
        term_out = dict(zip(live, terminated[rows].tolist(), strict=True))
        trunc_out = dict(zip(live, truncated[rows].tolist(), strict=True))
        infos = self._infos(live)
        self.agents = [a for a in live if not (term_out[a] or trunc_out[a])]
        if self.render_mode == "human":
            self.render()
        return obs_out, rewards_out, term_out, trunc_out, infos

    def check_action(self, agent: str, action: Any) -> np.ndarray:
        """One agent's action as a (2,) float array, or an :class:`ActionError` naming the agent: two real
        wheel commands in [-1, 1] (no scalar is broadcast)."""
        return actuators.check_wheels(f"actions[{agent!r}]", action)

    def _commands(self, actions: dict[str, Any]) -> np.ndarray:
        """The (N, 2) wheel commands of a PettingZoo action dict, or an :class:`ActionError` naming the agent:
        an action for each live agent and none for anyone else."""
        if not self.agents:
            raise ActionError("step", "with no live agents", "call reset(): every agent is done")
        if not isinstance(actions, dict):
            raise ActionError("actions", type(actions).__name__, "a dict from agent name to its (2,) action")
        commands = np.zeros((self.config.n_robots, 2))
        for agent in self.agents:
            if agent not in actions:
                raise ActionError("actions", sorted(actions), f"an action for every live agent; missing {agent!r}")
            commands[self._index[agent]] = self.check_action(agent, actions[agent])
        if len(actions) > len(self.agents):
            live = set(self.agents)
            for agent in actions:
                if agent not in live:
                    allowed = ("no action: the agent is done" if agent in self._index
                               else f"one of the live agents {self.agents[:3]}...")
                    raise ActionError("actions key", agent, allowed)
        return commands

    def _split_obs(self, obs: np.ndarray, agents: list[str] | None = None) -> dict[str, Any]:
        agents = self.agents if agents is None else agents
        if self.config.observation == "dict":
            layout = self.sim.layout
            return {a: layout.as_dict(obs[self._index[a]]) for a in agents}
        return {a: obs[self._index[a]] for a in agents}

    def _infos(self, agents: list[str] | None = None) -> dict[str, dict[str, Any]]:
        """Each agent's info dict: its fault (if any), detection state and events, and ground truth.

        Arrays are turned into Python scalars once per step (``tolist``), not
        once per agent and field, which was most of this method's cost; the
        simulator's arrays are read without copying them first.
        """
        agents = self.agents if agents is None else agents
        truth = self.sim.ground_truth(copy=False)
        task = self.sim.task.info()
        faults = {f["robot"]: f for f in truth["faults"]}
        involved: dict[int, list[dict[str, Any]]] = {}
        for event in self.sim.step_events:
            row = event.row()
            for robot in {row["robot"], row["by"]}:
                involved.setdefault(robot, []).append(row)
        detector = self.sim.detector
        announced = detector.announced.tolist() if detector is not None else [False] * len(self._index)
        distance, energy_used, powered = (truth[key].tolist() for key in ("distance", "energy_used", "powered"))
        dropped, relayed = truth["inbox_dropped"].tolist(), truth["inbox_relayed"].tolist()
        pose = list(truth["pose"])
        out = {}
        for agent in agents:
            i = self._index[agent]
            out[agent] = {
                "fault": faults.get(i),
                "announced_faulty": announced[i],
                "detection_events": list(involved.get(i, ())),
                "true_pose": pose[i],
                "true_distance": distance[i],
                "energy_used": energy_used[i],
                "powered": powered[i],
                "inbox_dropped": dropped[i],
                "inbox_relayed": relayed[i],
                "task": task,
            }
        return out

    def remove(self, agents: list[str]) -> None:
        """Shut robots down mid-episode; they terminate on the next step."""
        unknown = [a for a in agents if a not in self._index]
        if unknown:
            raise ConfigError("agents", unknown, f"names among {self.possible_agents[:3]}...")
        self.sim.shutdown([self._index[a] for a in agents])

    def render(self) -> np.ndarray | None:
        return self._render.draw(self.sim)

    def close(self) -> None:
        self._render.close()


class SwarmAECEnv(parallel_to_aec_wrapper):
    """The swarm as a PettingZoo AEC env (``parallel_to_aec``), each action checked as it is given, so
    that a bad one is refused at its own agent's turn rather than at the end of the cycle."""

    def step(self, action: Any) -> None:
        agent = self.agent_selection
        if not (self.terminations[agent] or self.truncations[agent]):
            action = self.env.check_action(agent, action)
        super().step(action)


def aec_env(config: ScenarioConfig, render_mode: str | None = None) -> OrderEnforcingWrapper:
    """The same swarm as a PettingZoo AEC env, order-enforced as ``parallel_to_aec`` gives it."""
    return OrderEnforcingWrapper(SwarmAECEnv(SwarmParallelEnv(config, render_mode=render_mode)))
