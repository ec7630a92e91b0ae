"""The controllers' wander slot filled by a trained policy (``swarm_env.policy``, numpy only).

The policy sees :class:`WanderFeatures`, not the whole observation: what the
wander slot needs to search (IR, ground, GPS scaled by the arena, compass,
camera), in the same units in a 1.5 m or a 5 m arena, so a policy trained in
one arena can drive in the other.
"""

from __future__ import annotations

import numpy as np

from swarm_env import plugins
from swarm_env.agents.base import Policy
from swarm_env.config import ScenarioConfig
from swarm_env.observation import ObservationLayout
from swarm_env.policy import MlpPolicy, load_policy

WANDER_FIELDS = ("ir", "ground", "gps", "compass", "camera")
"""The observation fields the wander slot's policy reads, in order."""


class WanderFeatures:
    """The wander slot's input, (N, 18) float32, from observations (N, D): the ``WANDER_FIELDS`` columns,
    with the GPS mapped so that the arena's walls sit at -1 and 1.

    The fields lead the observation side by side, in
    :class:`~swarm_env.observation.ObservationLayout`'s order, so one slice
    takes them all; it is found once, here, because the VecEnvs call this
    every step.
    """

    def __init__(self, layout: ObservationLayout, arena_size: float) -> None:
        self.columns = slice(0, sum(layout.fields[name].size for name in WANDER_FIELDS))
        gps = layout.fields["gps"].start
        self.gps = slice(gps, gps + 2)
        self.scale = np.float32(2.0 / arena_size)

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        features = obs[:, self.columns].astype(np.float32)
        gps = features[:, self.gps]
        gps *= self.scale
        gps -= np.float32(1.0)
        return features


def wander_bounds(layout: ObservationLayout) -> tuple[np.ndarray, np.ndarray]:
    """The range of every column of :func:`wander_features` (the GPS reads one arena beyond each wall)."""
    low = np.concatenate([layout.fields[name].low for name in WANDER_FIELDS]).astype(np.float32)
    high = np.concatenate([layout.fields[name].high for name in WANDER_FIELDS]).astype(np.float32)
    gps = layout.fields["ir"].size + layout.fields["ground"].size
    low[gps : gps + 2], high[gps : gps + 2] = -3.0, 3.0
    return low, high


class LearnedWander:
    """The wander slot filled by a trained policy: observations (N, D) to wheel commands (N, 2)."""

    def __init__(self, policy: MlpPolicy, layout: ObservationLayout, arena_size: float) -> None:
        self.policy = policy
        self.features = WanderFeatures(layout, arena_size)

    def __call__(self, observations: np.ndarray) -> np.ndarray:
        return self.policy(self.features(np.asarray(observations)))


def wander_slot(config: ScenarioConfig) -> Policy | None:
    """The policy ``config.wander`` names (``None``: the controllers' own Braitenberg wander)."""
    name = config.wander
    if name is None:
        return None
    if name.endswith(plugins.POLICY_FILES):
        return LearnedWander(load_policy(name), ObservationLayout(config), config.arena_size)
    return plugins.resolve(name, "wander", plugins.POLICY)(config)
