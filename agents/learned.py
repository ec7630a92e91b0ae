"""The controllers' wander slot filled by a trained policy (``swarm_env.policy``, numpy only).

The policy sees :func:`wander_features`, not the whole observation: what the
wander slot needs to search (IR, ground, GPS scaled by the arena, compass,
camera), in the same units in a 1.5 m or a 5 m arena, so a policy trained in
one arena can drive in the other.
"""

from __future__ import annotations

import numpy as np

from agents.base import Policy
from swarm_env import plugins
from swarm_env.config import ScenarioConfig
from swarm_env.observation import ObservationLayout
from swarm_env.policy import MlpPolicy, load_policy

WANDER_FIELDS = ("ir", "ground", "gps", "compass", "camera")
"""The observation fields the wander slot's policy reads, in order."""


def wander_features(obs: np.ndarray, layout: ObservationLayout, arena_size: float) -> np.ndarray:
    """The wander slot's input, (N, 18) float32: the ``WANDER_FIELDS`` columns of ``obs`` (N, D), with the
    GPS mapped so that the arena's walls sit at -1 and 1."""
    columns = [obs[:, layout.slices[name]] for name in WANDER_FIELDS]
    features = np.concatenate(columns, axis=1).astype(np.float32)
    gps = layout.fields["ir"].size + layout.fields["ground"].size
    features[:, gps : gps + 2] = features[:, gps : gps + 2] * np.float32(2.0 / arena_size) - np.float32(1.0)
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
        self.layout = layout
        self.arena_size = arena_size

    def __call__(self, observations: np.ndarray) -> np.ndarray:
        return self.policy(wander_features(np.asarray(observations), self.layout, self.arena_size))


def wander_slot(config: ScenarioConfig) -> Policy | None:
    """The policy ``config.wander`` names (``None``: the controllers' own Braitenberg wander)."""
    name = config.wander
    if name is None:
        return None
    if name.endswith(plugins.POLICY_FILES):
        return LearnedWander(load_policy(name), ObservationLayout(config), config.arena_size)
    return plugins.resolve(name, "wander", plugins.POLICY)(config)
