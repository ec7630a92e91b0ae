"""Ten Braitenberg wanderers for ten simulated minutes break no invariant and never stick to a wall."""

from __future__ import annotations

import numpy as np
import pytest

import swarm_env
from swarm_env.agents import wander as wander_agent
from swarm_env.agents.wander import BraitenbergWander
from swarm_env.env import SwarmParallelEnv
from swarm_env.robot import epuck


def test_ten_minute_wander_keeps_invariants():
    env = swarm_env.make("Wander-v0", n_robots=10)
    obs = env.reset_array(seed=5)
    sim = env.sim
    policy = BraitenbergWander()
    size = env.config.arena_size
    radius = env.config.robot.radius
    steps = round(600.0 / env.config.dt)
    wall_contact = np.zeros(10)
    longest_contact = np.zeros(10)
    deepest = 0.0
    for _ in range(steps):
        obs, _, _, _ = env.step_array(policy(obs))
        pos = sim.world.robot_pos
        assert np.isfinite(obs).all() and np.isfinite(pos).all()
        assert ((pos >= 0.0) & (pos <= size)).all(), "a robot left the arena"
        gap = np.minimum(pos, size - pos).min(axis=1) - radius
        wall_contact = np.where(gap < 0.005, wall_contact + env.config.dt, 0.0)
        longest_contact = np.maximum(longest_contact, wall_contact)
        deepest = max(deepest, sim.world.max_penetration())
    assert deepest < 0.005, f"bodies overlapped by {deepest * 1000:.1f} mm"
    assert longest_contact.max() < 10.0, f"a robot stayed against a wall for {longest_contact.max():.1f} s"
    assert (sim.distance > 20.0).all(), "a robot barely moved in ten minutes"
    assert sim.time >= 600.0 - 1e-9


def test_full_speed_collisions_overlap_under_5mm(quiet):
    starts = [(0.4, 0.75, 0.0), (1.1, 0.75, np.pi), (0.75, 0.4, np.pi / 2), (0.75, 1.1, -np.pi / 2)]
    env = SwarmParallelEnv(quiet(starts))
    env.reset_array(seed=0)
    deepest = 0.0
    for _ in range(200):
        env.step_array(np.ones((4, 2)))
        deepest = max(deepest, env.sim.world.max_penetration())
    assert deepest < 0.005


def test_a_wanderer_with_nothing_in_sight_drives_at_the_scenario_s_wander_speed():
    """Eq. A.1's offset unless the scenario sets ``wander_speed``: the foragers' 0.10 m/s of Tables B.1-B.12."""
    from swarm_env.agents.base import Knowledge
    from swarm_env.robot import epuck

    foraging, transport = (swarm_env.scenario_config(name) for name in ("Foraging-v0", "Transport-v0"))
    assert (foraging.wander_speed, transport.wander_speed) == (0.10, None)
    for config, speed in ((foraging, 0.10), (transport, 0.5 * epuck.MAX_SPEED)):
        knowledge = Knowledge.from_config(config)
        policy = BraitenbergWander.of(knowledge)
        command = policy(np.zeros((1, knowledge.layout.size), dtype=np.float32))
        assert command[0] * epuck.MAX_SPEED == pytest.approx([speed, speed], rel=1e-6)


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
@pytest.mark.parametrize("n", [1, 2, 12, 1000])
def test_the_compiled_braitenberg_wander_equals_the_numpy_reference(dtype, n):
    rng = np.random.default_rng(n)
    ir = (rng.random((n, epuck.N_IR)) * (rng.random((n, 1)) < 0.7)).astype(dtype)
    ir[::3, 0] = 1.0
    command = wander_agent.braitenberg(ir)
    assert command.dtype == dtype
    assert command.tobytes() == wander_agent.braitenberg_numpy(ir).tobytes()
