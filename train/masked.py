"""PPO and SAC that learn only from the samples whose action was used.

In a behaviour-slot VecEnv (:mod:`swarm_env.train.vec_env`) every robot is a sub-env,
but at any step some robots are not in the slot: the state machine, the
mitigation slot or a shutdown drives them, and the action the policy gave
them was thrown away. Their steps carry ``infos[i]["acted"] = False``.
SB3 still steps every sub-env, so these classes keep a flag beside each
stored sample and leave the unused ones out of every update:

* :class:`MaskedRolloutBuffer` (PPO) draws its minibatches from the samples
  that acted; :class:`MaskedPPO` records the flags as each step's infos come
  in, and skips an update whose rollout holds none.
* :class:`MaskedReplayBuffer` (SAC) samples only stored transitions that
  acted; SB3 hands it each step's infos itself.

A sample without the flag counts as acted, so both behave as SB3's own
classes on any other env.
"""

from __future__ import annotations

from collections.abc import Generator
from typing import Any

import numpy as np
from stable_baselines3 import PPO
from stable_baselines3.common.buffers import ReplayBuffer, RolloutBuffer
from stable_baselines3.common.type_aliases import ReplayBufferSamples, RolloutBufferSamples
from stable_baselines3.common.vec_env import VecNormalize


def acted_flags(infos: list[dict[str, Any]]) -> np.ndarray:
    """Whether each sub-env's action was used this step (``True`` where its info does not say)."""
    return np.array([info.get("acted", True) for info in infos], dtype=bool)


class MaskedRolloutBuffer(RolloutBuffer):
    """A rollout buffer whose minibatches hold only the samples that acted."""

    def reset(self) -> None:
        super().reset()
        self.acted = np.ones((self.buffer_size, self.n_envs), dtype=bool)
        self.pending: np.ndarray | None = None
        """The flags of the sample :meth:`add` stores next (set from that step's infos)."""

    def add(self, *args: Any, **kwargs: Any) -> None:
        if self.pending is not None:
            self.acted[self.pos] = self.pending
            self.pending = None
        super().add(*args, **kwargs)

    def get(self, batch_size: int | None = None) -> Generator[RolloutBufferSamples, None, None]:
        assert self.full, "the rollout is not complete"
        acted = np.flatnonzero(self.swap_and_flatten(self.acted).ravel())
        indices = acted[np.random.permutation(len(acted))]
        if not self.generator_ready:
            for name in ("observations", "actions", "values", "log_probs", "advantages", "returns"):
                self.__dict__[name] = self.swap_and_flatten(self.__dict__[name])
            self.generator_ready = True
        batch_size = batch_size or len(indices)
        for start in range(0, len(indices), batch_size):
            yield self._get_samples(indices[start : start + batch_size])


class MaskedPPO(PPO):
    """PPO over a :class:`MaskedRolloutBuffer`: unused actions produce no gradient."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("rollout_buffer_class", MaskedRolloutBuffer)
        super().__init__(*args, **kwargs)

    def _update_info_buffer(self, infos: list[dict[str, Any]], dones: np.ndarray | None = None) -> None:
        super()._update_info_buffer(infos, dones)
        if isinstance(self.rollout_buffer, MaskedRolloutBuffer):
            self.rollout_buffer.pending = acted_flags(infos)

    def train(self) -> None:
        buffer = self.rollout_buffer
        if isinstance(buffer, MaskedRolloutBuffer) and not buffer.acted.any():
            self.logger.record("train/skipped_rollouts", 1)
            return
        super().train()


class MaskedReplayBuffer(ReplayBuffer):
    """A replay buffer that samples only transitions whose action was used."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        if self.optimize_memory_usage:
            raise ValueError("MaskedReplayBuffer keeps next observations apart: optimize_memory_usage=False")
        self.acted = np.zeros((self.buffer_size, self.n_envs), dtype=bool)

    def add(
        self,
        obs: np.ndarray,
        next_obs: np.ndarray,
        action: np.ndarray,
        reward: np.ndarray,
        done: np.ndarray,
        infos: list[dict[str, Any]],
    ) -> None:
        self.acted[self.pos] = acted_flags(infos)
        super().add(obs, next_obs, action, reward, done, infos)

    def sample(self, batch_size: int, env: VecNormalize | None = None) -> ReplayBufferSamples:
        stored = self.buffer_size if self.full else self.pos
        valid = np.flatnonzero(self.acted[:stored].ravel())
        if not len(valid):
            raise RuntimeError("no stored transition acted yet: raise learning_starts")
        pick = valid[np.random.randint(0, len(valid), size=batch_size)]
        rows, envs = np.divmod(pick, self.n_envs)
        data = (
            self._normalize_obs(self.observations[rows, envs, :], env),
            self.actions[rows, envs, :],
            self._normalize_obs(self.next_observations[rows, envs, :], env),
            (self.dones[rows, envs] * (1 - self.timeouts[rows, envs])).reshape(-1, 1),
            self._normalize_reward(self.rewards[rows, envs].reshape(-1, 1), env),
        )
        return ReplayBufferSamples(*tuple(map(self.to_torch, data)))
