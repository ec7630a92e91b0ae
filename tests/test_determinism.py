"""Same seed, same trajectory bit for bit; different seeds differ; copies of one pickled snapshot agree."""

from __future__ import annotations

import pickle

import numpy as np

import swarm_env
from swarm_env.agents.wander import BraitenbergWander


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


def _run(env, policy: BraitenbergWander, obs: np.ndarray, steps: int) -> np.ndarray:
    frames = []
    for _ in range(steps):
        obs, _, _, _ = env.step_array(policy(obs))
        frames.append(obs)
    return np.stack(frames)


def test_a_pickled_env_restores_and_its_copies_run_alike():
    """An env mid-episode pickles (the pymunk space with its contact cache, the generator, the radio);
    two copies restored from one snapshot then follow the same trajectory bit for bit."""
    env = swarm_env.make("Foraging-v0", n_robots=10, radio={"loss": 0.05, "strength_noise": 0.1})
    policy = BraitenbergWander()
    obs = env.reset_array(seed=3)
    obs = _run(env, policy, obs, 300)[-1]
    blob = pickle.dumps((env, obs))
    (a, obs_a), (b, obs_b) = pickle.loads(blob), pickle.loads(blob)
    assert np.array_equal(obs_a, obs) and a.sim.time == env.sim.time
    assert np.array_equal(a.sim.world.robot_pos, env.sim.world.robot_pos)
    assert _run(a, policy, obs_a, 500).tobytes() == _run(b, policy, obs_b, 500).tobytes()


def _transport_poses(detector: dict | None, steps: int) -> np.ndarray:
    from swarm_env.agents.base import Knowledge
    from swarm_env.registry import scenario_config
    from swarm_env.simulator import Simulator
    from swarm_env.train.episode import controller_for

    config = scenario_config("Transport-v0", n_robots=12, detector=detector)
    sim = Simulator(config)
    obs = sim.reset(3)
    controller = controller_for(config.task)
    controller.reset(Knowledge.from_config(config), sim.rng)
    poses = []
    for _ in range(steps):
        command = controller.act(obs, sim.radio.inbox)
        obs, _, _, _ = sim.step(command.wheels, command.payload)
        poses.append(sim.world.robot_pos.copy())
    assert not sim.events, "a healthy swarm gives the detector nothing to act on"
    return np.stack(poses)


def test_the_detector_only_watches_a_healthy_swarm():
    """Chapter 7's healthy 12 robots (detector on) are the baseline of its orderings in place of chapter 6's
    (detector off), so the two must be the same runs: the detector draws no random numbers and, with no
    fault, changes nothing."""
    watched = _transport_poses({}, 2500)
    assert watched.tobytes() == _transport_poses(None, 2500).tobytes()
