"""A parameter-sharing SB3 VecEnv over the wander slot of the thesis's controllers.

Every robot of ``arenas`` independent arenas is one sub-env, and one policy
drives them all: sub-env ``a * n_robots + i`` is robot ``i`` of arena ``a``.
Each arena runs the scenario's scripted controller (the forager or the pair
transporter, thesis 3.2.2 and 6.2) with its wander slot left open: a robot
the state machine has in its wander state takes its wheels from the
policy's action, and every other robot does what the thesis's controller
(or the mitigation slot, or a shutdown) makes it do.

Masking: a robot outside the slot neither acts (its action is ignored) nor
learns (its step has ``infos[i]["acted"] = False``, which
:mod:`swarm_env.train.masked` leaves out of every update). ``infos[i]["masked"]``
says why: ``"task"`` (the state machine has it), ``"mitigating"`` (the
mitigation slot drives it) or ``"stopped"`` (shut down, halted as a relay
or flat).

Episodes: a robot's time in the slot is one episode, so ``dones[i]`` is
set on the step it leaves the slot (``infos[i]["found"]`` when the task
took it over, the search's success). When an arena's run ends (its task
done, or ``max_time``: then ``TimeLimit.truncated``), its robots are done
and the arena starts its next run (``infos[i]["run_end"]`` says why the run
ended: ``"task"``, ``"max_time"``, or ``"stopped"`` when no robot can move).
The reward is :mod:`swarm_env.rewards`.

Seeding: arena ``a`` of a VecEnv seeded with ``s`` (``seed=`` or SB3's
``env.seed``) starts its runs from seeds drawn by
``SeedSequence([s, a, run])``; the simulators' generators make the rest,
so the same seed and actions give the same rollouts, bit for bit.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from stable_baselines3.common.vec_env.base_vec_env import VecEnvObs, VecEnvStepReturn

from swarm_env.agents.base import Command, Controller, Knowledge
from swarm_env.agents.learned import WanderFeatures, wander_bounds
from swarm_env.config import PUSHING_RECOVERIES, ScenarioConfig
from swarm_env.errors import ConfigError
from swarm_env.registry import scenario_config
from swarm_env.rewards import WanderCoverage, WanderReward
from swarm_env.simulator import Simulator
from swarm_env.train.episode import controller_for
from swarm_env.train.vec_base import ArrayVecEnv, check_actions

MASK_REASONS = ("task", "mitigating", "stopped")
_REASONS = (None, *MASK_REASONS)


class _OpenSlot:
    """The wander slot left to the VecEnv: zero wheels, which it overwrites with the policy's action (in the
    observations' float type, as Braitenberg's, so the state machine's commands round as in a scripted run)."""

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        return np.zeros((len(obs), 2), dtype=obs.dtype)


class WanderVecEnv(ArrayVecEnv):
    """Every robot of ``arenas`` copies of a scenario as one sub-env of the wander slot's policy.

    ``scenario`` is a registered id (``Foraging-v0`` or ``Transport-v0``),
    ``overrides`` any config override (``n_robots=10``, faults...).
    """

    def __init__(
        self,
        scenario: str = "Foraging-v0",
        arenas: int = 1,
        seed: int = 0,
        reward: WanderReward | None = None,
        **overrides: Any,
    ) -> None:
        if not (isinstance(arenas, int) and arenas >= 1):
            raise ConfigError("arenas", arenas, "an integer >= 1")
        if not (isinstance(seed, int) and seed >= 0):
            raise ConfigError("seed", seed, "an integer >= 0")
        self.config: ScenarioConfig = scenario_config(scenario, **overrides)
        if self.config.task == "wander":
            raise ConfigError("scenario", scenario, "a task scenario (Foraging-v0 or Transport-v0): wander is all slot")
        self.n_robots = self.config.n_robots
        self.arenas = arenas
        self.reward = reward or WanderReward()
        self.sims = [Simulator(self.config) for _ in range(arenas)]
        self.controllers: list[Controller] = [controller_for(self.config.task, _OpenSlot()) for _ in range(arenas)]
        self.coverage = [WanderCoverage(self.reward, self.n_robots, self.config.arena_size) for _ in range(arenas)]
        self._knowledge = Knowledge.from_config(self.config)
        low, high = wander_bounds(self._knowledge.layout)
        self._wander_features = WanderFeatures(self._knowledge.layout, self.config.arena_size)
        super().__init__(
            arenas * self.n_robots,
            spaces.Box(low, high, dtype=np.float32),
            spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32),
        )
        self._base_seed = seed
        self._runs = np.zeros(arenas, dtype=np.int64)
        self._commands: list[Command] = [Command(np.zeros((self.n_robots, 2)), np.zeros(0))] * arenas
        self._acting = np.zeros((arenas, self.n_robots), dtype=bool)
        self._reason = np.zeros((arenas, self.n_robots), dtype=np.int8)
        """Why each robot is masked, as an index into ``_REASONS``."""
        self._features = np.zeros((arenas, self.n_robots, low.size), dtype=np.float32)
        self._return = np.zeros(self.num_envs)
        self._length = np.zeros(self.num_envs, dtype=np.int64)
        self._actions = np.zeros((self.num_envs, 2))

    @property
    def in_slot(self) -> np.ndarray:
        """Which robots of each arena (arenas, n_robots) the policy drives on the next step."""
        return self._acting.copy()

    @property
    def runs(self) -> np.ndarray:
        """How many runs each arena has started (a run that ends starts the next at once)."""
        return self._runs.copy()

    # -- episodes ---------------------------------------------------------

    def _run_seed(self, arena: int) -> int:
        sequence = np.random.SeedSequence([self._base_seed, arena, int(self._runs[arena])])
        return int(sequence.generate_state(1, dtype=np.uint64)[0] >> np.uint64(1))

    def _start(self, arena: int) -> None:
        """Start the arena's next run and plan its first step."""
        sim = self.sims[arena]
        obs = sim.reset(self._run_seed(arena))
        self._runs[arena] += 1
        self.controllers[arena].reset(self._knowledge, sim.rng)
        self._acting[arena] = False
        self._plan(arena, obs)

    def _plan(self, arena: int, obs: np.ndarray) -> None:
        """Run the controller on this step's observations: its commands for the next step, and who of the
        robots the policy drives then (robots entering the slot start a new coverage memory)."""
        sim, controller = self.sims[arena], self.controllers[arena]
        self._commands[arena] = controller.act(obs, sim.radio.inbox)
        moving = sim.powered & ~sim.halted
        mitigating = np.zeros(self.n_robots, dtype=bool)
        if self.config.detector is not None and sim.recovery in PUSHING_RECOVERIES:
            mitigating[sim.mitigation.busy()] = True
        acting = controller.wandering() & moving & ~mitigating
        entering = acting & ~self._acting[arena]
        if entering.any():
            self.coverage[arena].enter(entering, sim.world.robot_pos)
        self._acting[arena] = acting
        reason = self._reason[arena]
        np.logical_not(acting, out=reason, casting="unsafe")
        reason[mitigating] = 2
        reason[~moving] = 3
        self._features[arena] = self._wander_features(obs)

    # -- VecEnv -----------------------------------------------------------

    def reset(self) -> VecEnvObs:
        if self._seeds[0] is not None:
            self._base_seed = int(self._seeds[0])
            self._runs[:] = 0
        for arena in range(self.arenas):
            self._start(arena)
        self._reset_seeds()
        self._return[:] = 0.0
        self._length[:] = 0
        return self._features.reshape(self.num_envs, -1).copy()

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = check_actions(actions, self.num_envs, 2)

    def step_wait(self) -> VecEnvStepReturn:
        n = self.n_robots
        rewards = np.zeros(self.num_envs, dtype=np.float32)
        dones = np.zeros(self.num_envs, dtype=bool)
        infos: list[dict[str, Any]] = []
        for arena in range(self.arenas):
            rows = slice(arena * n, (arena + 1) * n)
            r, d, i = self._step_arena(arena, self._actions[rows])
            rewards[rows], dones[rows] = r, d
            infos.extend(i)
        return self._features.reshape(self.num_envs, -1).copy(), rewards, dones, infos

    def _step_arena(self, arena: int, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, list[dict[str, Any]]]:
        sim, controller = self.sims[arena], self.controllers[arena]
        acted = self._acting[arena].copy()
        reasons = self._reason[arena].copy()
        command = self._commands[arena]
        wheels = command.wheels
        wheels[acted] = actions[acted]
        obs, _, _, truncated = sim.step(wheels, command.payload)
        over = bool(sim.task.completed or truncated.all() or not (sim.powered & ~sim.halted).any())
        timed_out = bool(truncated.all() and not sim.task.completed)
        if over:
            found = np.zeros(self.n_robots, dtype=bool)
            features = self._wander_features(obs)
        else:
            self._plan(arena, obs)
            found = acted & ~controller.wandering() & sim.powered & ~sim.halted
        reward = self.coverage[arena].step(acted, found, sim.world.robot_pos, sim.ir)
        left = acted & ~self._acting[arena] if not over else np.ones(self.n_robots, dtype=bool)
        terminal = features if over else self._features[arena]
        base = arena * self.n_robots
        self._return[base : base + self.n_robots] += reward
        self._length[base : base + self.n_robots] += acted
        acted_list = acted.tolist()
        infos: list[dict[str, Any]] = [
            {"acted": a, "masked": _REASONS[m], "found": f}
            for a, m, f in zip(acted_list, reasons.tolist(), found.tolist(), strict=True)
        ]
        if over:
            run_end = "max_time" if timed_out else ("task" if sim.task.completed else "stopped")
            for info in infos:
                info["run_end"] = run_end
        for i in np.flatnonzero(left).tolist():
            info = infos[i]
            info["terminal_observation"] = terminal[i].copy()
            info["TimeLimit.truncated"] = timed_out and acted_list[i]
            j = base + i
            if acted_list[i]:
                info["episode"] = {"r": float(self._return[j]), "l": int(self._length[j]), "t": sim.time}
            self._return[j] = 0.0
            self._length[j] = 0
        if over:
            self._start(arena)
        return reward, left, infos
