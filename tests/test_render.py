"""Rendering works headless in both modes."""

from __future__ import annotations

import numpy as np

import swarm_env


def test_rgb_array_draws_arena_objects_and_robots():
    env = swarm_env.make("Foraging-v0", n_robots=4, render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (600, 790, 3) and frame.dtype == np.uint8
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


def test_frames_tell_the_fault_story():
    from swarm_env.render import GPS_MARK, STATES, Renderer, robot_states
    from swarm_env.simulator import Simulator

    config = swarm_env.scenario_config("Foraging-v0", faults=[{"device": "gps", "robots": (2, 5, 7)}],
                                       radio={"range": 2.2}, detector={"recovery": "shutdown"})
    sim = Simulator(config)
    sim.reset(3)
    names = list(STATES)
    faulty = [2, 5, 7]
    assert [names[k] for k in robot_states(sim)[faulty]] == ["faulty, not announced"] * 3
    assert set(robot_states(sim)[[0, 1, 3]]) == {names.index("healthy")}
    while not (~sim.powered[faulty]).all():
        sim.step(np.zeros((10, 2)))
    assert [names[k] for k in robot_states(sim)[faulty]] == ["shut down or flat"] * 3
    renderer = Renderer(config, human=False)
    frame = renderer.draw(sim)
    renderer.close()
    arena, panel = frame[:, :600], frame[:, 600:]
    assert (arena == GPS_MARK).all(axis=2).sum() > 20, "the faulty GPS readings are marked"
    assert (arena == STATES["shut down or flat"]).all(axis=2).sum() > 3 * 100, "three grey robots"
    for colour in STATES.values():
        assert (panel == colour).all(axis=2).any(), f"the legend shows {colour}"
    assert (panel < 100).all(axis=2).sum() > 500, "the panel's text and scale bar"
