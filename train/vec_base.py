"""What the slot VecEnvs share: one object holds every sub-env, so SB3's per-env calls go to it."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices

from swarm_env.errors import ActionError, ConfigError
from swarm_env.robot.actuators import real_array


class ArrayVecEnv(VecEnv):
    """A VecEnv whose sub-envs are rows of arrays rather than env objects (no rendering)."""

    render_mode = None

    def close(self) -> None:
        return None

    def seed(self, seed: int | None = None) -> Sequence[int | None]:
        """Seed the next ``reset`` (SB3's ``env.seed``; each VecEnv's docstring says how the seed is used)."""
        if seed is not None and not (isinstance(seed, int | np.integer) and seed >= 0):
            raise ConfigError("seed", seed, "None or an integer >= 0")
        return super().seed(seed)

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        return [getattr(self, attr_name)] * len(list(self._get_indices(indices)))

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        setattr(self, attr_name, value)

    def env_method(self, method_name: str, *method_args: Any, indices: VecEnvIndices = None, **kwargs: Any) -> list:
        method = getattr(self, method_name)
        return [method(*method_args, **kwargs) for _ in self._get_indices(indices)]

    def env_is_wrapped(self, wrapper_class: type, indices: VecEnvIndices = None) -> list[bool]:
        return [False] * len(list(self._get_indices(indices)))


def check_actions(actions: np.ndarray, num_envs: int, width: int) -> np.ndarray:
    """The actions as floats, or an ActionError naming the dtype, the shape or the sub-envs whose values
    lie outside [-1, 1]."""
    actions = real_array("actions", actions, (num_envs, width), "one action per sub-env")
    bad = ~(np.abs(actions) <= 1.0)
    if bad.any():
        rows = np.flatnonzero(bad.any(axis=1))
        raise ActionError(f"actions[{int(rows[0])}]", actions[rows[0]].tolist(),
                          f"finite values in [-1, 1] ({len(rows)} sub-envs out of range)")
    return actions
