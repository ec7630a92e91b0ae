"""The learned wander slot: the parameter-sharing VecEnv, masked PPO and SAC, training, the shipped model,
and the evaluation's numbers."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

pytest.importorskip("stable_baselines3")

from stable_baselines3.common.vec_env import VecCheckNan, VecMonitor
from typer.testing import CliRunner

from swarm_env.agents.learned import LearnedWander, WanderFeatures
from swarm_env.agents.wander import braitenberg, offset_for
from swarm_env.errors import ConfigError
from swarm_env.policy import MlpPolicy, load_policy
from swarm_env.registry import scenario_config
from swarm_env.train import evaluate
from swarm_env.train.cli import app
from swarm_env.train.episode import run_episode
from swarm_env.train.masked import MaskedPPO, MaskedReplayBuffer, MaskedRolloutBuffer
from swarm_env.train.training import TrainSpec, latest_checkpoint
from swarm_env.train.vec_env import MASK_REASONS, WanderVecEnv

SHIPPED = evaluate.SHIPPED_WANDER
TINY = """
[env]
scenario = "Foraging-v0"
arenas = 1
[ppo]
n_steps = 50
batch_size = 100
n_epochs = 1
[sac]
buffer_size = 5000
learning_starts = 200
batch_size = 64
"""


def _braitenberg_actions(features: np.ndarray) -> np.ndarray:
    return braitenberg(features[:, :8], offset_for(scenario_config("Foraging-v0").wander_speed))


def _rollout(env: WanderVecEnv, steps: int, actions=None) -> tuple[np.ndarray, np.ndarray, np.ndarray, list]:
    obs = [env.reset()]
    rewards, dones, infos = [], [], []
    rng = np.random.default_rng(1)
    for _ in range(steps):
        action = actions(obs[-1]) if actions else rng.uniform(-1, 1, (env.num_envs, 2))
        o, r, d, i = env.step(action)
        obs.append(o)
        rewards.append(r)
        dones.append(d)
        infos.append(i)
    return np.array(obs), np.array(rewards), np.array(dones), infos


def test_vec_env_same_seed_same_rollout_and_another_seed_differs():
    first = _rollout(WanderVecEnv(arenas=2, seed=5), 120)
    second = _rollout(WanderVecEnv(arenas=2, seed=5), 120)
    other = _rollout(WanderVecEnv(arenas=2, seed=6), 120)
    for a, b in zip(first[:3], second[:3], strict=True):
        np.testing.assert_array_equal(a, b)
    assert not np.array_equal(first[0], other[0])


def test_sb3_seed_resets_the_arenas_seeds():
    env = WanderVecEnv(arenas=2, seed=0)
    env.seed(9)
    seeded = env.reset()
    np.testing.assert_array_equal(seeded, WanderVecEnv(arenas=2, seed=9).reset())


def test_braitenberg_through_the_open_slot_is_the_scripted_run():
    """The slot's plumbing changes nothing: Braitenberg actions through the VecEnv give the scripted run."""
    env = WanderVecEnv(arenas=1, seed=3)
    seed = env._run_seed(0)
    obs = env.reset()
    steps = 0
    while env._runs[0] == 1:
        obs, _, _, _ = env.step(_braitenberg_actions(obs))
        steps += 1
    scripted = run_episode(scenario_config("Foraging-v0"), seed)
    assert steps == scripted.run["steps"]


def test_masked_robots_ignore_their_actions_and_say_why():
    """Actions given to robots outside the slot change nothing; their infos say so and why."""
    overrides = {"radio": {"range": 2.2}, "detector": {"recovery": "shutdown"},
                 "faults": [{"device": "motors", "mode": "both_stuck", "count": 2, "onset": "fixed",
                             "onset_time": 1.0}]}
    steps = 300
    base = WanderVecEnv(arenas=1, seed=2, **overrides)
    obs = base.reset()
    plain, noisy = [], []
    other = WanderVecEnv(arenas=1, seed=2, **overrides)
    other_obs = other.reset()
    rng = np.random.default_rng(0)
    reasons = set()
    for _ in range(steps):
        action = _braitenberg_actions(obs)
        acting = base._acting[0].copy()
        scrambled = action.copy()
        scrambled[~acting] = rng.uniform(-1, 1, (int((~acting).sum()), 2))
        obs, r, _, infos = base.step(action)
        other_obs, _r2, _, _ = other.step(scrambled)
        plain.append(obs)
        noisy.append(other_obs)
        for info, acted in zip(infos, acting, strict=True):
            assert info["acted"] == bool(acted)
            assert (info["masked"] is None) == bool(acted)
            if not acted:
                reasons.add(info["masked"])
                assert info["masked"] in MASK_REASONS
        assert np.all(r[~acting] == 0.0)
    np.testing.assert_array_equal(np.array(plain), np.array(noisy))
    assert {"task", "stopped"} <= reasons


def test_robot_leaving_the_slot_ends_its_episode_with_found():
    _obs, rewards, dones, infos = _rollout(WanderVecEnv(arenas=1, seed=4), 400, _braitenberg_actions)
    found = [(t, i) for t, step in enumerate(infos) for i, info in enumerate(step) if info["found"]]
    assert found, "no robot found an object in 400 steps"
    for t, i in found:
        assert dones[t, i]
        assert rewards[t, i] >= 1.0 - 0.02
        assert "episode" in infos[t][i] and infos[t][i]["terminal_observation"].shape == (18,)


def test_vec_env_refuses_bad_input():
    env = WanderVecEnv(arenas=1)
    env.reset()
    with pytest.raises(ConfigError, match=r"actions\.shape"):
        env.step(np.zeros((3, 2)))
    with pytest.raises(ConfigError, match="actions"):
        env.step(np.full((env.num_envs, 2), 2.0))
    with pytest.raises(ConfigError, match="arenas"):
        WanderVecEnv(arenas=0)
    with pytest.raises(ConfigError, match="scenario"):
        WanderVecEnv("Wander-v0")


def test_masked_rollout_buffer_yields_only_acted_samples():
    from gymnasium import spaces

    buffer = MaskedRolloutBuffer(4, spaces.Box(-1, 1, (1,)), spaces.Box(-1, 1, (2,)), n_envs=3)
    import torch

    acted = np.array([[1, 0, 1], [0, 0, 1], [1, 1, 0], [0, 1, 0]], dtype=bool)
    for step in range(4):
        buffer.pending = acted[step]
        obs = np.full((3, 1), 10 * step, dtype=np.float32) + np.arange(3, dtype=np.float32)[:, None]
        buffer.add(obs, np.zeros((3, 2)), np.zeros(3), np.zeros(3), torch.zeros(3), torch.zeros(3))
    buffer.compute_returns_and_advantage(torch.zeros(3), np.zeros(3))
    seen = np.concatenate([batch.observations.numpy().ravel() for batch in buffer.get(2)])
    expected = [10 * step + env for step in range(4) for env in range(3) if acted[step, env]]
    assert sorted(seen.tolist()) == sorted(expected)


def test_vec_env_passes_sb3_wrappers_and_a_short_learn():
    env = VecCheckNan(VecMonitor(WanderVecEnv(arenas=1, seed=0)), raise_exception=True)
    model = MaskedPPO("MlpPolicy", env, n_steps=32, batch_size=64, n_epochs=1, seed=0, device="cpu")
    model.learn(total_timesteps=640)
    assert model.num_timesteps >= 640
    assert model.rollout_buffer.acted.any() and not model.rollout_buffer.acted.all()


def test_masked_sac_learns_from_acted_transitions_only():
    from stable_baselines3 import SAC

    env = VecMonitor(WanderVecEnv(arenas=1, seed=0))
    model = SAC("MlpPolicy", env, buffer_size=2000, learning_starts=100, batch_size=32, seed=0, device="cpu",
                replay_buffer_class=MaskedReplayBuffer)
    model.learn(total_timesteps=600)
    buffer = model.replay_buffer
    stored = buffer.pos if not buffer.full else buffer.buffer_size
    assert buffer.acted[:stored].any() and not buffer.acted[:stored].all()


def test_same_seed_same_training():
    def trained() -> np.ndarray:
        env = WanderVecEnv(arenas=1, seed=1)
        model = MaskedPPO("MlpPolicy", env, n_steps=20, batch_size=50, n_epochs=1, seed=1, device="cpu")
        model.learn(total_timesteps=400)
        return model.policy.action_net.weight.detach().numpy().copy()

    np.testing.assert_array_equal(trained(), trained())


def test_train_command_end_to_end_and_resume(tmp_path):
    config = tmp_path / "tiny.toml"
    config.write_text(TINY)
    out = tmp_path / "run"
    args = ["train", "wander", "--steps", "2000", "--seed", "3", "--robots", "6", "--out", str(out),
            "--checkpoint-every", "1000", "--config", str(config)]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    for name in ("model.zip", "policy.npz", "card.json"):
        assert (out / name).is_file()
    assert any((out / "tb").rglob("events.out.tfevents.*"))
    card = json.loads((out / "card.json").read_text())
    assert card["timesteps"] >= 2000 and card["seed"] == 3 and card["robots"] == 6
    assert latest_checkpoint(out / "checkpoints").name == "model_1992_steps.zip"  # every 166 steps of 6 robots
    more = CliRunner().invoke(app, [*args[:3], "4000", *args[4:]])
    assert more.exit_code == 0, more.output
    resumed = json.loads((out / "card.json").read_text())
    assert resumed["timesteps"] >= 4000
    assert resumed["train_wall_s"] > card["train_wall_s"]
    policy = load_policy(out / "policy.npz")
    assert policy.n_inputs == 18


def test_train_refuses_bad_options(tmp_path):
    with pytest.raises(ConfigError, match="algo"):
        TrainSpec("wander", algo="dqn")
    with pytest.raises(ConfigError, match="slot"):
        TrainSpec("dance")
    result = CliRunner().invoke(app, ["train", "wander", "--steps", "0", "--out", str(tmp_path)])
    assert result.exit_code != 0 and "steps" in result.output


@pytest.mark.parametrize("shipped, outputs", [(SHIPPED, 2), (evaluate.SHIPPED_MITIGATION, 3)])
def test_shipped_model_acts_deterministically_and_matches_its_zip(shipped, outputs):
    policy = load_policy(shipped)
    features = np.random.default_rng(0).uniform(-1, 1, (50, policy.n_inputs)).astype(np.float32)
    first = policy(features)
    np.testing.assert_array_equal(first, policy(features))
    np.testing.assert_array_equal(first, load_policy(shipped).__call__(features))
    assert first.shape == (50, outputs) and np.abs(first).max() <= 1.0
    zipped = load_policy(shipped.with_suffix(".zip"))
    np.testing.assert_allclose(zipped(features), first, atol=1e-6)
    for path in (shipped, shipped.with_suffix(".zip")):
        assert path.stat().st_size <= 500_000


def test_shipped_model_in_the_wander_slot_is_reproducible():
    config = scenario_config("Foraging-v0", wander=str(SHIPPED), max_time=20.0)
    a, b = run_episode(config, 4), run_episode(config, 4)
    assert a.run["distance_per_robot_m"] == b.run["distance_per_robot_m"]
    assert a.run["distance_per_robot_m"] != run_episode(config.with_overrides(wander=None), 4).run[
        "distance_per_robot_m"]


class Forward:
    """A wander slot of one's own, named by path: every robot drives straight at 0.3."""

    def __init__(self, config) -> None:
        self.n_robots = config.n_robots

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        return np.full((len(obs), 2), 0.3, dtype=obs.dtype)


def test_wander_slot_names_a_policy_by_file_or_class(tmp_path):
    with pytest.raises(ConfigError, match="wander"):
        scenario_config("Foraging-v0", wander=str(tmp_path / "missing.npz"))
    with pytest.raises(ConfigError, match="wander"):
        scenario_config("Foraging-v0", wander="braitenberg")
    with pytest.raises(ConfigError, match="wander"):
        scenario_config("Foraging-v0", wander=f"{__name__}:Nowhere")
    config = scenario_config("Wander-v0", wander=f"{__name__}:Forward", max_time=5.0, n_robots=1,
                             starts=((0.75, 0.75, 0.0),))
    result = run_episode(config, 0)
    assert result.run["distance_per_robot_m"] == pytest.approx(0.3 * 0.13 * 5.0, rel=0.1)
    policy = MlpPolicy((np.zeros((2, 18), np.float32),), (np.full(2, 0.5, np.float32),), (), False)
    slot = LearnedWander(policy, config_layout(), 1.5)
    np.testing.assert_array_equal(slot(np.zeros((3, 31), np.float32)), np.full((3, 2), 0.5, np.float32))


def config_layout():
    from swarm_env.observation import ObservationLayout

    return ObservationLayout(scenario_config("Foraging-v0"))


def test_wander_features_scale_the_gps_to_the_arena():
    layout = config_layout()
    obs = np.zeros((2, layout.size), dtype=np.float32)
    obs[:, layout.slices["gps"]] = [[0.0, 1.5], [0.75, 0.75]]
    obs[:, layout.slices["ir"]] = 0.25
    features = WanderFeatures(layout, 1.5)(obs)
    np.testing.assert_allclose(features[:, 11:13], [[-1.0, 1.0], [0.0, 0.0]])
    np.testing.assert_array_equal(features[:, :8], 0.25)


def test_wander_features_are_the_wander_fields_in_order():
    """The one slice the features take holds exactly the WANDER_FIELDS' columns, in order."""
    from swarm_env.agents.learned import WANDER_FIELDS

    layout = config_layout()
    obs = np.random.default_rng(0).uniform(size=(3, layout.size)).astype(np.float32)
    expected = np.concatenate([obs[:, layout.slices[name]] for name in WANDER_FIELDS], axis=1)
    features = WanderFeatures(layout, 2.0)(obs)
    gps = layout.fields["gps"].start
    expected[:, gps : gps + 2] = expected[:, gps : gps + 2] * np.float32(1.0) - np.float32(1.0)
    np.testing.assert_array_equal(features, expected)


def test_evaluation_numbers_come_from_its_runs():
    """The comparison table's medians, ratio and effect size are those of the runs handed to it."""
    times = {"scripted-no_faults": [50.0, 60.0, 70.0], "learned_wander-no_faults": [40.0, 45.0, 80.0]}
    rows = [{"condition": c, "time_s": t, "distance_per_robot_m": t / 10, "energy_per_robot_j": t * 2,
             "completed": True} for c, ts in times.items() for t in ts]
    table = evaluate.compare("foraging", pd.DataFrame(rows))
    time_row = table[(table["condition"] == "no_faults") & (table["metric"] == "task time, s")].iloc[0]
    assert time_row["scripted median"] == 60.0 and time_row["learned median"] == 45.0
    assert time_row["learned / scripted"] == 0.75
    assert time_row["Cliff's delta"] == pytest.approx((3 - 6) / 9, abs=1e-3)
    assert time_row["thesis mean"] == 55.01
    assert evaluate.speedups("foraging", pd.DataFrame(rows)) == {"no_faults/wander": pytest.approx(0.25)}


def test_evaluate_command_on_one_seed(tmp_path):
    result = CliRunner().invoke(app, ["evaluate", "--seeds", "1", "--tasks", "foraging", "--out", str(tmp_path),
                                      "--no-gifs", "--workers", "1"])
    assert result.exit_code == 0, result.output
    runs = pd.concat([pd.read_parquet(p) for p in (tmp_path / "evaluate_foraging" / "runs").glob("*.parquet")])
    assert len(runs) == 4
    scripted = runs.loc[runs["condition"] == "scripted-no_faults", "time_s"].iloc[0]
    report = (tmp_path / "evaluate" / "evaluate.md").read_text()
    assert f"| no_faults | wander | task time, s | {round(scripted, 2)} |" in report
    assert (tmp_path / "evaluate" / "foraging_times.png").stat().st_size > 0


def test_an_evaluation_reports_only_its_own_runs(tmp_path, monkeypatch):
    """A run keyed by a policy at another path (the same evaluation from another clone) stays out."""
    from swarm_env.train.experiment import ResultStore

    (experiment,) = evaluate.experiments(SHIPPED, 1, ("foraging",))
    row = {"time_s": 50.0, "completed": True}

    def fake_run(experiment, out, **_):
        store = ResultStore(out / experiment.name)
        for task in experiment.tasks():
            store.write(task.key, {**row, "key": task.key, "condition": task.condition}, [])
        store.write("scripted-no_faults-n010-s0000-elsewhere", {**row, "key": "elsewhere",
                                                                 "condition": "scripted-no_faults"}, [])
        return store

    monkeypatch.setattr(evaluate, "run_experiment", fake_run)
    runs = evaluate.run(SHIPPED, 1, tmp_path, tasks=("foraging",))["foraging"]
    assert sorted(runs["key"]) == sorted(task.key for task in experiment.tasks())
    assert len(list((tmp_path / "evaluate_foraging" / "runs").glob("*.parquet"))) == len(runs) + 1


def test_policy_paths_must_exist_for_evaluation(tmp_path):
    with pytest.raises(ConfigError, match="wander"):
        evaluate.experiments(Path(tmp_path / "none.npz"), 2)


def test_a_saved_policy_runs_without_torch():
    """``swarm_env``, the slot and the shipped ``.npz`` need no torch (the [train] extra is optional)."""
    import subprocess
    import sys

    code = (
        "import importlib.abc, sys\n"
        "class Block(importlib.abc.MetaPathFinder):\n"
        "    def find_spec(self, name, path=None, target=None):\n"
        "        if name.split('.')[0] in ('torch', 'stable_baselines3'):\n"
        "            raise ImportError(name)\n"
        "sys.meta_path.insert(0, Block())\n"
        "import swarm_env, swarm_env.train.evaluate\n"
        "from swarm_env.registry import scenario_config\n"
        "from swarm_env.train.episode import run_episode\n"
        f"config = scenario_config('Foraging-v0', wander={str(SHIPPED)!r}, max_time=2.0)\n"
        "print(run_episode(config, 0).run['steps'], 'torch' in sys.modules)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=False)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["32", "False"]


def _constant_policy(wheels: tuple[float, float], release: float) -> MlpPolicy:
    """A mitigation policy that always returns the same action (zero weights, the action as biases)."""
    from swarm_env.recovery.learned import N_FEATURES

    bias = np.array([*wheels, release], dtype=np.float32)
    return MlpPolicy((np.zeros((3, N_FEATURES), np.float32),), (bias,), (), False)


def test_drill_rewards_sum_to_clearance_approach_and_time():
    from swarm_env.train.drill import FAULTY, MITIGATOR, MitigationReward, MitigationVecEnv

    env = MitigationVecEnv(arenas=2, seed=3)
    env.reset()
    w = MitigationReward()
    sims = list(env.sims)
    start = [(env._faulty_gap(s), env._distance(s)) for s in sims]
    total, steps = np.zeros(2), 0
    while True:
        _, r, d, infos = env.step(np.tile([0.6, 0.6, -1.0], (2, 1)))
        total += r
        steps += 1
        if d.any():
            break
    assert d.all() and not any(i["released"] for i in infos)
    assert steps * 0.064 == pytest.approx(60.0, abs=0.07)
    for k, sim in enumerate(sims):
        gap, reach = env._faulty_gap(sim), env._distance(sim)
        expected = w.progress * (start[k][0] - gap) + w.approach * (start[k][1] - reach) - w.time * steps
        assert total[k] == pytest.approx(expected, rel=1e-4, abs=1e-4)
        assert sim.shut_down[FAULTY] and not sim.shut_down[MITIGATOR]


def test_drill_release_needs_a_held_signal_and_is_seeded():
    from swarm_env.recovery.learned import MIN_JOB, RELEASE_STEPS
    from swarm_env.train.drill import MitigationVecEnv

    env = MitigationVecEnv(arenas=1, seed=1)
    first = env.reset()
    np.testing.assert_array_equal(first, MitigationVecEnv(arenas=1, seed=1).reset())
    assert not np.array_equal(first, MitigationVecEnv(arenas=1, seed=2).reset())
    release = np.array([[0.0, 0.0, 1.0]])
    steps, done = 0, np.zeros(1, dtype=bool)
    while not done[0] and steps < 400:
        _, _, done, infos = env.step(release)
        steps += 1
    first_allowed = int(np.ceil(MIN_JOB / env.config.dt - 1e-9)) + 1
    assert infos[0]["released"] and steps == max(RELEASE_STEPS, first_allowed)


def test_learned_mitigation_in_the_env_dynamics(tmp_path):
    """A policy file in detector.mitigation drives the mitigators of a real run, and its jobs end as the
    policy says: held release, or the timeout."""
    from swarm_env.recovery.learned import MIN_JOB, LearnedMitigation
    from swarm_env.simulator import Simulator

    path = tmp_path / "release.npz"
    _constant_policy((0.0, 0.0), 1.0).save(path)
    overrides = {"radio": {"range": 2.2}, "max_time": 30.0, "detector": {"recovery": "push", "mitigation": str(path)},
                 "faults": [{"device": "gps", "mode": "noise", "count": 3}]}
    config = scenario_config("Foraging-v0", **overrides)
    assert isinstance(Simulator(config)._new_mitigation(config.detector), LearnedMitigation)
    result = run_episode(config, 0)
    events = json.loads(result.run["events"])
    starts = [e for e in events if e["kind"] == "mitigation"]
    ends = [e for e in events if e["kind"] == "mitigation_end"]
    assert starts and ends
    assert {e["device"] for e in ends} == {"released"}
    for end in ends:
        begun = next(e for e in starts if e["robot"] == end["robot"] and e["by"] == end["by"])
        assert end["time"] - begun["time"] == pytest.approx(MIN_JOB, abs=0.2)
    stay = tmp_path / "stay.npz"
    _constant_policy((0.0, 0.0), -1.0).save(stay)
    config = scenario_config("Foraging-v0", **{**overrides, "max_time": 80.0,
                                               "detector": {"recovery": "push", "mitigation": str(stay)}})
    ends = [e for e in json.loads(run_episode(config, 0).run["events"]) if e["kind"] == "mitigation_end"]
    assert ends and {e["device"] for e in ends} == {"timeout"}


def test_mitigation_policy_files_are_checked():
    with pytest.raises(ConfigError, match=r"detector\.mitigation"):
        scenario_config("Transport-v0", detector={"recovery": "push", "mitigation": "missing.npz"})
    with pytest.raises(ConfigError, match=r"detector\.mitigation"):
        scenario_config("Transport-v0", detector={"recovery": "tandem", "mitigation": str(SHIPPED)})
    from swarm_env.recovery.learned import LearnedMitigation

    with pytest.raises(ConfigError, match="inputs"):
        LearnedMitigation(scenario_config("Transport-v0"), MlpPolicy(
            (np.zeros((3, 5), np.float32),), (np.zeros(3, np.float32),), (), False))


def test_diagnosis_observation_holds_what_robots_know():
    """The optional diagnosis field: suspicions held, announcement, and a mitigator's own estimate of the
    robot it pushes (not the true offset); off by default, leaving the observation as it was."""
    from swarm_env.simulator import Simulator

    plain = scenario_config("Foraging-v0", radio={"range": 2.2}, detector={"recovery": "push"},
                            faults=[{"device": "gps", "mode": "noise", "count": 3}])
    assert Simulator(plain).layout.size == 31
    config = plain.with_overrides(diagnosis_observation=True)
    sim = Simulator(config)
    diagnosis = sim.layout.slices["diagnosis"]
    assert sim.layout.size == 36 and "diagnosis" in sim.layout.dict_space().spaces
    obs = sim.reset(0)
    plain_sim = Simulator(plain)
    plain_obs = plain_sim.reset(0)
    np.testing.assert_array_equal(obs[:, :31], plain_obs)
    suspected = mitigated = 0
    rng = np.random.default_rng(0)
    for _ in range(400):
        obs, *_ = sim.step(rng.uniform(-0.3, 0.3, (10, 2)))
        assert all(sim.layout.box().contains(row) for row in obs)
        rows = obs[:, diagnosis]
        suspected += int((rows[:, 0] > 0).sum())
        jobs = sim.mitigation.robot[np.isin(sim.mitigation.robot, sim.mitigation.busy())]
        for robot, target in zip(jobs, sim.mitigation.target[np.isin(sim.mitigation.robot, jobs)], strict=True):
            if sim.powered[robot]:
                mitigated += 1
                assert rows[robot, 2] == 1.0
                assert rows[robot, 3] == pytest.approx(np.hypot(*(target - sim.gps[robot])), rel=1e-5)
        assert np.all(rows[~sim.powered] == 0.0)
    assert suspected > 0 and mitigated > 0


def _episode_returns(env, act, seeds) -> np.ndarray:
    totals = []
    for seed in seeds:
        obs, _ = env.reset(seed=seed)
        total, done = 0.0, False
        while not done:
            obs, reward, terminated, truncated, _ = env.step(act(obs))
            total += reward
            done = terminated or truncated
        totals.append(total)
    return np.array(totals)


def test_single_robot_view_is_learnable_with_plain_ppo():
    """The shaped reward gives a plain PPO a signal: a short run beats the random policy's return."""
    import gymnasium
    from stable_baselines3 import PPO

    env = gymnasium.make("swarm_env/Foraging-SingleRobot-v0", n_robots=2, max_time=20.0)
    model = PPO("MlpPolicy", env, seed=0, n_steps=512, batch_size=128, device="cpu")
    model.learn(6144)
    rng = np.random.default_rng(0)
    random = _episode_returns(env, lambda o: rng.uniform(-1, 1, 2).astype(np.float32), range(4))
    learned = _episode_returns(env, lambda o: model.predict(o, deterministic=True)[0], range(4))
    assert np.median(learned) > np.median(random) + 0.1


def test_single_robot_reward_adds_shaping_to_the_task_reward():
    import gymnasium

    shaped = gymnasium.make("swarm_env/Foraging-SingleRobot-v0", max_time=5.0)
    task = gymnasium.make("swarm_env/Foraging-SingleRobot-v0", max_time=5.0, reward="task")
    shaped.reset(seed=1)
    task.reset(seed=1)
    forward = np.array([1.0, 1.0], dtype=np.float32)
    gained = [shaped.step(forward)[1] - task.step(forward)[1] for _ in range(60)]
    assert sum(gained) > 0.1
    with pytest.raises(ConfigError, match="reward"):
        gymnasium.make("swarm_env/Foraging-SingleRobot-v0", reward="sparse")


def test_slot_parallel_env_observes_only_the_robots_in_the_slot():
    from swarm_env.train.slot_parallel import WanderSlotParallelEnv

    env = WanderSlotParallelEnv(seed=2, max_time=6.0)
    obs, _ = env.reset()
    again, _ = WanderSlotParallelEnv(seed=2, max_time=6.0).reset()
    assert obs.keys() == again.keys() and all((obs[a] == again[a]).all() for a in obs)
    steps, ended = 0, False
    while not ended:
        acting = set(obs)
        assert acting == {a for a, i in env._index.items() if env.slots.in_slot[0, i]}
        obs, rewards, terminations, truncations, _ = env.step({a: braitenberg(obs[a][None, :8])[0] for a in obs})
        steps += 1
        ended = all(truncations.values()) or all(terminations.values())
        if not ended:
            assert set(rewards) == acting and set(terminations) == set(env.possible_agents)
    assert steps == round(6.0 / 0.064) and set(obs) == set(env.possible_agents) and env.agents == []
    with pytest.raises(ConfigError, match="reset"):
        env.step({})
    env.reset()
    outside = next((a for a in env.possible_agents if not env.slots.in_slot[0, env._index[a]]), None)
    if outside is not None:
        with pytest.raises(ConfigError, match="actions"):
            env.step({outside: np.zeros(2, np.float32)})
