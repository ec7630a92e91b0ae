"""Rendering works headless in both modes."""

from __future__ import annotations

import numpy as np

import swarm_env


def test_rgb_array_draws_arena_objects_and_robots():
    env = swarm_env.make("Foraging-v0", n_robots=4, render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (600, 600, 3) and frame.dtype == np.uint8
    red = (frame[..., 0] > 180) & (frame[..., 1] < 60) & (frame[..., 2] < 60)
    assert red.sum() > 6 * 100, "six red cylinders should be drawn"
    strip = frame[560, 300]
    assert tuple(strip) == (196, 164, 120), "destination strip along the bottom"
    env.close()


def test_human_mode_runs_headless():
    env = swarm_env.make("Transport-v0", n_robots=4, render_mode="human")
    env.reset(seed=0)
    env.step({a: np.zeros(2, dtype=np.float32) for a in env.agents})
    assert env.render() is None
    env.close()
