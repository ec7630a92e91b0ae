"""Push-aside drills: an SB3 VecEnv in which each sub-env is one mitigator's job.

Each of ``arenas`` copies of the scenario's arena (the 5 m transport arena by
default, its zones and containers in place) holds two robots: a shut-down
robot, braked with the scenario's ``robot.unpowered_hold``, at a random spot
clear of the containers, and its mitigator at a random bearing within radio
range of it. The mitigator starts from the estimate the mitigation slot gets
(``swarm_env.views.SwarmView.locate``) and drives from the policy's
action (:mod:`swarm_env.recovery.learned`: two wheels and a release); a
drill ends when it releases or at the job's timeout, and the arena sets up
the next one.

The reward (docs/learning.md, "The mitigation reward") pays for getting the
faulty robot out of the way and charges for the time the mitigator is
kept off its task: ``progress`` per metre the faulty robot's true gap to its
nearest wall shrinks, ``-time`` per step. Summed over a job it is
``progress * (gap at start - gap at release) - time * steps``, plus an
``approach`` term, paid per metre the mitigator closes on the faulty robot
(a potential: over a job it sums to the distance closed, and it teaches an
untrained policy to get there before it can learn to push). The weights
price a metre of clearance at 640 s of the mitigator's time (10 against
0.001 per 0.064 s step): a stopped robot in the arena's interior costs the
swarm detours for the rest of a task that runs for many minutes, while a
job takes tens of seconds.

Seeding as in :mod:`swarm_env.train.vec_env`: drill ``k`` of arena ``a`` of a VecEnv
seeded ``s`` comes from ``SeedSequence([s, a, k])``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from gymnasium import spaces
from stable_baselines3.common.vec_env.base_vec_env import VecEnvObs, VecEnvStepReturn

from swarm_env.config import ScenarioConfig, check_non_negative
from swarm_env.errors import ConfigError
from swarm_env.recovery.learned import N_ACTIONS, N_FEATURES, TIMEOUT, held_release, mitigation_features, nearest_wall
from swarm_env.registry import scenario_config
from swarm_env.simulator import Simulator
from swarm_env.train.vec_base import ArrayVecEnv, check_actions

FAULTY, MITIGATOR = 0, 1
_PLACEMENT_TRIES = 1000


@dataclass(frozen=True)
class MitigationReward:
    """The weights of the drill's reward."""

    progress: float = 10.0
    time: float = 0.001
    approach: float = 1.0

    def __post_init__(self) -> None:
        for name in ("progress", "time", "approach"):
            check_non_negative(f"reward.{name}", getattr(self, name))


class MitigationVecEnv(ArrayVecEnv):
    """``arenas`` push-aside drills side by side, one sub-env each."""

    def __init__(
        self, scenario: str = "Transport-v0", arenas: int = 16, seed: int = 0,
        reward: MitigationReward | None = None, **overrides: Any,
    ) -> None:
        if not (isinstance(arenas, int) and arenas >= 1):
            raise ConfigError("arenas", arenas, "an integer >= 1")
        if not (isinstance(seed, int) and seed >= 0):
            raise ConfigError("seed", seed, "an integer >= 0")
        base = scenario_config(scenario, **overrides)
        self.config: ScenarioConfig = base.with_overrides(n_robots=2, starts=None, faults=(), detector=None)
        self.reward = reward or MitigationReward()
        self.arenas = arenas
        self._base_seed = seed
        self._drills = np.zeros(arenas, dtype=np.int64)
        self.sims: list[Simulator] = [Simulator(self.config) for _ in range(arenas)]
        self._target = np.zeros((arenas, 2))
        self._started = np.zeros(arenas)
        self._gap = np.zeros(arenas)
        self._reach = np.zeros(arenas)
        self._releasing = np.zeros(arenas, dtype=np.int64)
        self._return = np.zeros(arenas)
        self._length = np.zeros(arenas, dtype=np.int64)
        self._features = np.zeros((arenas, N_FEATURES), dtype=np.float32)
        self._actions = np.zeros((arenas, N_ACTIONS))
        low = np.full(N_FEATURES, -np.inf, dtype=np.float32)
        super().__init__(arenas, spaces.Box(low, -low, dtype=np.float32),
                         spaces.Box(-1.0, 1.0, shape=(N_ACTIONS,), dtype=np.float32))

    # -- drills -----------------------------------------------------------

    def _drill_rng(self, arena: int) -> np.random.Generator:
        return np.random.default_rng(np.random.SeedSequence([self._base_seed, arena, int(self._drills[arena])]))

    def _starts(self, rng: np.random.Generator) -> tuple[tuple[float, float, float], ...]:
        """A faulty robot clear of the containers, and a mitigator within radio range of it."""
        cfg = self.config
        r = cfg.robot.radius
        size = cfg.arena_size
        objects = np.array(cfg.objects.positions if cfg.objects else [], dtype=float).reshape(-1, 2)
        clear = (cfg.objects.radius if cfg.objects else 0.0) + r + 0.02
        for _ in range(_PLACEMENT_TRIES):
            faulty = rng.uniform(r + 0.02, size - r - 0.02, size=2)
            bearing = rng.uniform(-np.pi, np.pi)
            reach = rng.uniform(2 * r + 0.02, cfg.radio.range)
            mitigator = faulty + reach * np.array([np.cos(bearing), np.sin(bearing)])
            inside = (mitigator > r + 0.02).all() and (mitigator < size - r - 0.02).all()
            spots = np.vstack((faulty, mitigator))
            free = not len(objects) or (np.hypot(*(spots[:, None] - objects[None]).transpose(2, 0, 1)) > clear).all()
            if inside and free:
                headings = rng.uniform(-np.pi, np.pi, size=2)
                return ((*faulty, headings[0]), (*mitigator, headings[1]))
        raise RuntimeError(f"no drill layout found in {_PLACEMENT_TRIES} tries")

    def _start(self, arena: int) -> None:
        rng = self._drill_rng(arena)
        starts = self._starts(rng)
        sim = Simulator(self.config.with_overrides(starts=starts))
        self.sims[arena] = sim
        sim.reset(int(rng.integers(2**62)))
        sim.shutdown([FAULTY])
        self._drills[arena] += 1
        self._target[arena] = sim.swarm_view.locate(MITIGATOR, FAULTY)
        self._started[arena] = sim.time
        self._gap[arena] = self._faulty_gap(sim)
        self._reach[arena] = self._distance(sim)
        self._releasing[arena] = 0
        self._features[arena] = self._observe(arena)

    def _distance(self, sim: Simulator) -> float:
        """How far the mitigator's edge is from the faulty robot's (true positions)."""
        offset = sim.world.robot_pos[MITIGATOR] - sim.world.robot_pos[FAULTY]
        return max(0.0, float(np.hypot(*offset)) - 2 * self.config.robot.radius)

    def _faulty_gap(self, sim: Simulator) -> float:
        gap, _ = nearest_wall(sim.world.robot_pos[[FAULTY]], self.config.arena_size, self.config.robot.radius)
        return float(gap[0])

    def _observe(self, arena: int) -> np.ndarray:
        sim = self.sims[arena]
        rows = [MITIGATOR]
        return mitigation_features(
            sim.ir[rows], sim.gps[rows], sim.compass[rows], self._target[[arena]],
            np.array([sim.time - self._started[arena]]), self.config.arena_size, self.config.robot.radius,
        )[0]

    # -- VecEnv -----------------------------------------------------------

    def reset(self) -> VecEnvObs:
        if self._seeds[0] is not None:
            self._base_seed = int(self._seeds[0])
            self._drills[:] = 0
        for arena in range(self.arenas):
            self._start(arena)
        self._reset_seeds()
        self._return[:] = 0.0
        self._length[:] = 0
        return self._features.copy()

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = check_actions(actions, self.num_envs, N_ACTIONS)

    def step_wait(self) -> VecEnvStepReturn:
        rewards = np.zeros(self.num_envs, dtype=np.float32)
        dones = np.zeros(self.num_envs, dtype=bool)
        infos: list[dict[str, Any]] = []
        w = self.reward
        elapsed = np.array([sim.time for sim in self.sims]) - self._started
        self._releasing, releases = held_release(self._releasing, self._actions[:, 2], elapsed)
        for arena, sim in enumerate(self.sims):
            action = self._actions[arena]
            released = bool(releases[arena])
            info: dict[str, Any] = {"acted": True, "masked": None}
            if not released:
                wheels = np.zeros((2, 2))
                wheels[MITIGATOR] = action[:2]
                sim.step(wheels)
            gap, reach = self._faulty_gap(sim), self._distance(sim)
            reward = (w.progress * (self._gap[arena] - gap) + w.approach * (self._reach[arena] - reach)
                      - (0.0 if released else w.time))
            self._gap[arena], self._reach[arena] = gap, reach
            self._return[arena] += reward
            self._length[arena] += 1
            rewards[arena] = reward
            timed_out = sim.time - self._started[arena] >= TIMEOUT
            if released or timed_out:
                dones[arena] = True
                info["terminal_observation"] = self._observe(arena)
                info["episode"] = {"r": float(self._return[arena]), "l": int(self._length[arena]), "t": sim.time}
                info["released"] = bool(released)
                info["faulty_gap"] = gap
                self._return[arena], self._length[arena] = 0.0, 0
                self._start(arena)
            else:
                self._features[arena] = self._observe(arena)
            infos.append(info)
        return self._features.copy(), rewards, dones, infos
