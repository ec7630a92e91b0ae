"""Every registered id passes PettingZoo's and Gymnasium's own API checks."""

from __future__ import annotations

import warnings
from pathlib import Path

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from pettingzoo.test import api_test, parallel_api_test, parallel_seed_test

import swarm_env

IDS = sorted(swarm_env.PRESETS)


@pytest.mark.parametrize("env_id", IDS)
def test_parallel_api(env_id):
    parallel_api_test(swarm_env.make(env_id, n_robots=4), num_cycles=100)


@pytest.mark.parametrize("env_id", IDS)
def test_parallel_seed(env_id):
    parallel_seed_test(lambda: swarm_env.make(env_id, n_robots=4), num_cycles=100)


@pytest.mark.parametrize("env_id", IDS)
def test_aec_api(env_id):
    api_test(swarm_env.make(env_id, n_robots=4, api="aec"), num_cycles=50)


@pytest.mark.parametrize("env_id", IDS)
def test_dict_observations(env_id):
    parallel_api_test(swarm_env.make(env_id, n_robots=3, observation="dict"), num_cycles=30)


@pytest.mark.parametrize("gym_id", swarm_env.gym_ids())
def test_gymnasium_check_env(gym_id):
    env = gymnasium.make(gym_id, n_robots=4)
    with warnings.catch_warnings():
        warnings.simplefilter("error", UserWarning)
        check_env(env.unwrapped, skip_render_check=True)


def test_gym_ids_registered():
    assert set(swarm_env.gym_ids()) <= set(gymnasium.registry)
    assert len(swarm_env.gym_ids()) == 2 * len(IDS)


def test_array_api_matches_dict_api():
    env_a = swarm_env.make("Foraging-v0", n_robots=5)
    env_b = swarm_env.make("Foraging-v0", n_robots=5)
    obs_a = env_a.reset_array(seed=3)
    obs_b, _ = env_b.reset(seed=3)
    actions = np.linspace(-1, 1, 10).reshape(5, 2)
    for _ in range(20):
        obs_a, rew_a, _, _ = env_a.step_array(actions)
        obs_b, rew_b, _, _, _ = env_b.step({f"epuck_{i}": actions[i] for i in range(5)})
    assert all(np.array_equal(obs_a[i], obs_b[f"epuck_{i}"]) for i in range(5))
    assert all(rew_a[i] == rew_b[f"epuck_{i}"] for i in range(5))


def test_removed_robot_stops_and_leaves_agents():
    env = swarm_env.make("Wander-v0", n_robots=4)
    env.reset(seed=0)
    env.remove(["epuck_2"])
    actions = {a: np.ones(2) for a in env.agents}
    obs, _, term, _, infos = env.step(actions)
    assert term["epuck_2"] and not term["epuck_1"]
    assert not infos["epuck_2"]["powered"]
    assert not obs["epuck_2"].any()
    assert "epuck_2" not in env.agents and len(env.agents) == 3
    pose = infos["epuck_2"]["true_pose"].copy()
    for _ in range(10):
        env.step({a: np.ones(2) for a in env.agents})
    assert np.allclose(env.sim.ground_truth()["pose"][2, :2], pose[:2], atol=1e-3)


def test_infos_carry_ground_truth_apart_from_sensing():
    env = swarm_env.make("Wander-v0", n_robots=3, sensors={"gps_sigma": 0.05})
    obs, infos = env.reset(seed=1)
    gps = obs["epuck_0"][11:13]
    truth = infos["epuck_0"]["true_pose"][:2]
    assert 0 < np.linalg.norm(gps - truth) < 0.3
    assert infos["epuck_0"]["true_distance"] == 0.0


def test_ground_truth_copies_unless_told_not_to():
    env = swarm_env.make("Wander-v0", n_robots=3)
    env.reset(seed=0)
    for _ in range(5):
        env.step({a: np.full(2, 0.5) for a in env.agents})
    sim = env.sim
    copied, shared = sim.ground_truth(), sim.ground_truth(copy=False)
    assert copied.keys() == shared.keys()
    for key, value in copied.items():
        if key != "faults":
            assert np.array_equal(value, shared[key], equal_nan=True), key
    assert shared["distance"] is sim.distance and copied["distance"] is not sim.distance
    copied["distance"][:] = -1.0
    assert (sim.distance > 0).all()


def test_missing_action_is_an_error():
    env = swarm_env.make("Wander-v0", n_robots=3)
    env.reset(seed=0)
    with pytest.raises(swarm_env.ConfigError, match="epuck_1"):
        env.step({"epuck_0": np.zeros(2), "epuck_2": np.zeros(2)})


def test_the_readme_quick_start_runs_as_written():
    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    start = readme.index("## Use")
    code = readme[readme.index("```python", start) + len("```python"):readme.index("```", readme.index("```python",
                                                                                                 start) + 9)]
    namespace: dict = {}
    exec(compile(code, "README.md", "exec"), namespace)
    assert namespace["obs"].shape == (10, namespace["env"].sim.layout.size)


def test_gymnasium_specs_serialise_envs_pickle_and_episodes_have_a_step_limit():
    import pickle

    from gymnasium.envs.registration import EnvSpec

    env = gymnasium.make("swarm_env/Foraging-SingleRobot-v0")
    assert env.spec.max_episode_steps == 9375
    assert EnvSpec.from_json(env.spec.to_json()) == env.spec
    env.reset(seed=0)
    twin = pickle.loads(pickle.dumps(env))
    action = np.full(2, 0.5, dtype=np.float32)
    assert env.step(action)[0].tobytes() == twin.step(action)[0].tobytes()
    named = gymnasium.make("swarm_env:swarm_env/Transport-Swarm-v0", n_robots=4)
    assert named.spec.max_episode_steps == 56250 and named.unwrapped.config.n_robots == 4
