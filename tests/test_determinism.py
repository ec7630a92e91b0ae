"""Same seed, same trajectory bit for bit; different seeds differ."""

from __future__ import annotations

import numpy as np

import swarm_env
from agents.wander import BraitenbergWander


def _trajectory(seed: int, steps: int) -> np.ndarray:
    env = swarm_env.make("Foraging-v0", n_robots=10, radio={"loss": 0.05, "strength_noise": 0.1})
    obs = env.reset_array(seed=seed)
    policy = BraitenbergWander()
    frames = [obs]
    for _ in range(steps):
        obs, _, _, _ = env.step_array(policy(obs))
        frames.append(obs)
    return np.stack(frames)


def test_same_seed_is_bit_identical_over_5000_steps():
    a = _trajectory(7, 5000)
    b = _trajectory(7, 5000)
    assert a.tobytes() == b.tobytes()


def test_different_seeds_differ():
    a = _trajectory(7, 50)
    b = _trajectory(8, 50)
    assert not np.array_equal(a, b)
