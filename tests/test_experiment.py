"""The experiment runner: a killed sweep resumes with every row exactly once; the CLI runs."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pandas as pd
import pytest
from typer.testing import CliRunner

import swarm_env
from swarm_env.train.cli import app
from swarm_env.train.experiment import Experiment, ResultStore, run_experiment

SMALL = Experiment(
    name="small",
    scenario="Wander-v0",
    sizes=(2, 3),
    seeds=tuple(range(6)),
    conditions={"short": {"max_time": 3.0}, "shorter": {"max_time": 2.0}},
)

SCRIPT = textwrap.dedent(
    """
    import sys, time
    from swarm_env.train import experiment as ex
    from tests_small import SMALL
    def slow(task):
        time.sleep(0.3)
        return ex.run_task(task)
    ex.run_experiment(SMALL, sys.argv[1], workers=1, progress=False, runner=slow)
    """
)


def _keys(store: ResultStore) -> list[str]:
    return store.runs()["key"].tolist()


def test_killed_sweep_resumes_with_each_row_exactly_once(tmp_path: Path):
    (tmp_path / "tests_small.py").write_text(
        "from swarm_env.train.experiment import Experiment\n"
        f"SMALL = Experiment(name={SMALL.name!r}, scenario={SMALL.scenario!r}, sizes={SMALL.sizes!r}, "
        f"seeds={SMALL.seeds!r}, conditions={SMALL.conditions!r})\n"
    )
    out = tmp_path / "results"
    worker = subprocess.Popen(
        [sys.executable, "-c", SCRIPT, str(out)],
        cwd=tmp_path,
        env={**os.environ, "PYTHONPATH": str(tmp_path)},
    )
    runs = out / SMALL.name / "runs"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and len(list(runs.glob("*.parquet"))) < 4:
        time.sleep(0.05)
    worker.send_signal(signal.SIGKILL)
    worker.wait()
    interrupted = len(list(runs.glob("*.parquet")))
    total = len(list(SMALL.tasks()))
    assert 4 <= interrupted < total, "the kill must land mid-sweep"

    store = run_experiment(SMALL, out, workers=1, progress=False)
    keys = _keys(store)
    assert sorted(keys) == sorted(task.key for task in SMALL.tasks())
    assert len(keys) == len(set(keys)) == total
    robots = store.robots()
    assert len(robots) == sum(task.n_robots for task in SMALL.tasks())
    assert not robots.duplicated(["key", "robot"]).any()


def test_rerunning_a_finished_sweep_adds_nothing(tmp_path: Path):
    calls = []

    def counting(task):
        calls.append(task.key)
        from swarm_env.train.experiment import run_task

        return run_task(task)

    tiny = Experiment(name="tiny", scenario="Wander-v0", sizes=(2,), seeds=(0, 1), conditions={"c": {"max_time": 1}})
    run_experiment(tiny, tmp_path, workers=1, progress=False, runner=counting)
    run_experiment(tiny, tmp_path, workers=1, progress=False, runner=counting)
    assert len(calls) == 2
    assert len(ResultStore(tmp_path / "tiny").runs()) == 2


def test_every_sweep_logs_a_dated_machine_tagged_row(tmp_path: Path):
    import datetime

    from swarm_env.train.experiment import sweep_log
    from swarm_env.train.machine import machine

    tiny = Experiment(name="tiny", scenario="Wander-v0", sizes=(2,), seeds=(0, 1), conditions={"c": {"max_time": 1}})
    run_experiment(tiny, tmp_path, workers=1, progress=False)
    run_experiment(tiny, tmp_path, workers=1, progress=False)
    log = sweep_log(tmp_path / "tiny")
    assert list(log["runs_made"]) == [2, 0] and list(log["runs_on_disk"]) == [2, 2]
    assert (log["machine"] == machine()).all() and log["commit"].notna().all()
    today = datetime.datetime.now(datetime.UTC).date().isoformat()
    assert all(str(date).startswith(today) for date in log["date"])
    assert (log["wall_s"] >= 0).all()


def test_a_resume_refuses_runs_made_under_other_defaults(tmp_path: Path, monkeypatch):
    """A changed default leaves the keys alone; the stored config digest is what tells the runs apart."""
    import dataclasses

    from swarm_env.train import experiment as ex

    tiny = Experiment(name="tiny", scenario="Wander-v0", sizes=(2,), seeds=(0, 1), conditions={"c": {"max_time": 1}})
    store = run_experiment(tiny, tmp_path, workers=1, progress=False)
    assert store.runs()["config_digest"].nunique() == 1
    assert ex.stale_runs(tiny, store) == []

    original = ex.scenario_config

    def cheaper_cpu(*args, **kwargs):
        config = original(*args, **kwargs)
        return dataclasses.replace(config, energy=dataclasses.replace(config.energy, cpu_w=1.0))

    monkeypatch.setattr(ex, "scenario_config", cheaper_cpu)
    assert sorted(ex.stale_runs(tiny, store)) == sorted(task.key for task in tiny.tasks())
    with pytest.raises(swarm_env.ConfigError, match=r"out=.*2 .*made with other settings"):
        run_experiment(tiny, tmp_path, workers=1, progress=False)

    from swarm_env.train import presets

    monkeypatch.setitem(presets.PRESETS, "tiny", tiny)
    result = CliRunner().invoke(app, ["report", "tiny", "--out", str(tmp_path)])
    assert result.exit_code == 0, result.output
    assert "warning: 2 of them" in result.output


def test_a_field_added_later_leaves_the_stored_digests_alone_until_it_is_set():
    """Runs stored before ``detector.implementation``, ``detector.mitigation``, ``wander``,
    ``diagnosis_observation`` and ``wander_speed`` existed still resume."""
    import dataclasses
    import hashlib
    import json

    from swarm_env.registry import scenario_config
    from swarm_env.train.experiment import config_digest

    config = scenario_config("Transport-v0", detector={"recovery": "push"})
    before = dataclasses.asdict(config)
    del before["detector"]["implementation"], before["detector"]["mitigation"]
    del before["wander"], before["diagnosis_observation"], before["wander_speed"]
    assert config_digest(config) == hashlib.sha1(json.dumps(before, sort_keys=True).encode()).hexdigest()[:12]
    plugged = scenario_config("Transport-v0", detector={"recovery": "push", "mitigation": "test_plugins:BackAway"})
    assert config_digest(plugged) != config_digest(config)


def test_a_resume_refuses_runs_stored_without_a_digest(tmp_path: Path):
    tiny = Experiment(name="old", scenario="Wander-v0", sizes=(2,), seeds=(0,), conditions={"c": {"max_time": 1}})
    store = run_experiment(tiny, tmp_path, workers=1, progress=False)
    (path,) = (tmp_path / "old" / "runs").glob("*.parquet")
    pd.read_parquet(path).drop(columns="config_digest").to_parquet(path, index=False)
    from swarm_env.train.experiment import stale_runs

    assert stale_runs(tiny, store) == [path.stem]
    with pytest.raises(swarm_env.ConfigError, match="no config digest"):
        run_experiment(tiny, tmp_path, workers=1, progress=False)


def test_parallel_processes_give_the_same_rows_as_serial(tmp_path: Path):
    tiny = Experiment(name="par", scenario="Wander-v0", sizes=(2, 3), seeds=(0, 1), conditions={"c": {"max_time": 1}})
    serial = run_experiment(tiny, tmp_path / "a", workers=1, progress=False).runs()
    parallel = run_experiment(tiny, tmp_path / "b", workers=2, progress=False).runs()
    columns = ["key", "time_s", "distance_per_robot_m", "energy_per_robot_j"]
    pd.testing.assert_frame_equal(
        serial[columns].sort_values("key").reset_index(drop=True),
        parallel[columns].sort_values("key").reset_index(drop=True),
    )


def test_bad_experiment_values():
    with pytest.raises(swarm_env.ConfigError, match="sizes"):
        Experiment(name="x", scenario="Wander-v0", sizes=(), seeds=(0,))
    with pytest.raises(swarm_env.ConfigError, match="n_robots=0"):
        Experiment(name="x", scenario="Wander-v0", sizes=(0,), seeds=(0,))
    with pytest.raises(swarm_env.ConfigError, match="backend='spark'"):
        run_experiment(SMALL, Path("unused"), backend="spark")


def test_cli_run_prints_outcome_and_metrics(tmp_path: Path):
    gif = tmp_path / "run.gif"
    result = CliRunner().invoke(
        app, ["run", "foraging", "--robots", "3", "--seed", "1", "--max-time", "4", "--gif", str(gif)]
    )
    assert result.exit_code == 0, result.output
    assert "not completed (time cap)" in result.output
    assert "swarm" in result.output
    assert gif.stat().st_size > 1000


@pytest.mark.parametrize(("options", "detector"), [
    ([], None), (["--faults", "1"], ("shutdown", False)), (["--track-alone"], ("shutdown", True)),
    (["--faults", "1", "--recovery", "push", "--track-alone"], ("push", True)),
])
def test_cli_run_sets_the_detector_from_its_options(monkeypatch, options, detector):
    import swarm_env.train.episode

    seen = []
    real = swarm_env.train.episode.run_episode

    def spy(config, seed, **kwargs):
        seen.append(config)
        return real(config, seed, **kwargs)

    monkeypatch.setattr(swarm_env.train.episode, "run_episode", spy)
    result = CliRunner().invoke(app, ["run", "wander", "--robots", "4", "--max-time", "1", *options])
    assert result.exit_code == 0, result.output
    got = seen[0].detector
    assert (None if got is None else (got.recovery, got.track_alone)) == detector


def test_cli_rejects_unknown_scenario():
    result = CliRunner().invoke(app, ["run", "dance"])
    assert result.exit_code != 0
    assert "dance" in result.output


def test_cli_report_reads_an_unfinished_sweep_without_running_it(tmp_path: Path, monkeypatch):
    import dataclasses

    from swarm_env.train import presets

    monkeypatch.setitem(presets.PRESETS, "small", SMALL)
    half = dataclasses.replace(SMALL, seeds=SMALL.seeds[:3])
    run_experiment(half, tmp_path, workers=1, progress=False)
    result = CliRunner().invoke(app, ["report", "small", "--out", str(tmp_path)])
    assert result.exit_code == 0, result.output
    assert "12 of 24 runs on disk" in result.output
    assert len(ResultStore(tmp_path / "small").done()) == 12, "report must not run the missing tasks"
    missing = CliRunner().invoke(app, ["report", "small", "--out", str(tmp_path / "elsewhere")])
    assert missing.exit_code != 0 and "has no results for small" in missing.output
    assert "swarm-env experiment small" in " ".join(missing.output.replace("│", " ").split())


def test_every_preset_runs_seeds_from_zero_so_seeds_n_extends_it():
    from swarm_env.train.presets import PRESETS

    for name, preset in PRESETS.items():
        assert preset.seeds == tuple(range(len(preset.seeds))), name


def test_cli_seeds_extend_a_sweep_and_the_orderings_compare_the_reported_seeds(tmp_path: Path, monkeypatch):
    from swarm_env.train import presets
    from swarm_env.train.report import Ordering

    small = Experiment(name="small", scenario="Wander-v0", sizes=(2,), seeds=(0, 1),
                       conditions={"short": {"max_time": 2.0}, "shorter": {"max_time": 1.0}})
    monkeypatch.setitem(presets.PRESETS, "small", small)
    monkeypatch.setitem(presets.THESIS_CONDITIONS, "small", {"short": ("no_faults", 0), "shorter": ("no_faults", 0)})
    monkeypatch.setitem(presets.THESIS_ORDERINGS, "small", [
        Ordering("shorter runs are shorter", ("small", "shorter", 2), ("small", "short", 2)),
    ])
    extended = CliRunner().invoke(app, ["experiment", "small", "--out", str(tmp_path), "--seeds", "4",
                                        "--workers", "1"])
    assert extended.exit_code == 0, extended.output
    assert sorted(ResultStore(tmp_path / "small").runs()["seed"]) == [0, 0, 1, 1, 2, 2, 3, 3]
    assert "| 4 / 4 |" in extended.output
    preset_seeds = CliRunner().invoke(app, ["report", "small", "--out", str(tmp_path)])
    assert "4 of 4 runs on disk" in preset_seeds.output
    assert "| 2 / 2 |" in preset_seeds.output, "the orderings use the reported seeds, not all on disk"
    fewer = CliRunner().invoke(app, ["report", "small", "--out", str(tmp_path), "--seeds", "3"])
    assert "6 of 6 runs on disk" in fewer.output and "| 3 / 3 |" in fewer.output
    none = CliRunner().invoke(app, ["report", "small", "--out", str(tmp_path), "--seeds", "0"])
    assert none.exit_code != 0 and "seeds=0 is not allowed: at least 1" in none.output


def test_several_experiments_share_one_pool_and_give_the_rows_each_would_alone(tmp_path: Path):
    from swarm_env.train.experiment import run_experiments, sweep_log

    first = Experiment(name="first", scenario="Wander-v0", sizes=(2,), seeds=(0, 1), conditions={"c": {"max_time": 1}})
    second = Experiment(name="second", scenario="Wander-v0", sizes=(3,), seeds=(0,), conditions={"d": {"max_time": 2}})
    run_experiments([first, second], tmp_path / "shared", workers=2, progress=False)
    for experiment in (first, second):
        run_experiment(experiment, tmp_path / "alone", workers=1, progress=False)
        shared = ResultStore(tmp_path / "shared" / experiment.name).runs().sort_values("key")
        alone = ResultStore(tmp_path / "alone" / experiment.name).runs().sort_values("key")
        columns = [c for c in shared.columns if c != "wall_s"]
        pd.testing.assert_frame_equal(shared[columns].reset_index(drop=True), alone[columns].reset_index(drop=True))
        log = sweep_log(tmp_path / "shared" / experiment.name)
        assert list(log["runs_made"]) == [len(alone)] and list(log["pool"]) == ["first second"]
    run_experiments([first, second], tmp_path / "shared", workers=2, progress=False)
    assert list(sweep_log(tmp_path / "shared" / "first")["runs_made"]) == [2, 0], "a resume makes nothing new"


def test_experiments_that_share_a_config_and_seed_run_it_once_and_each_stores_it_under_its_own_names(
    tmp_path: Path,
):
    """Chapter 7's healthy baselines are chapter 6's swarms: in one pool such a run is made once, and the
    other experiment gets a copy of its rows (the same config and seed give the same run bit for bit)."""
    from swarm_env.train.experiment import run_experiments

    first = Experiment(name="first", scenario="Wander-v0", sizes=(2,), seeds=(0, 1), conditions={"c": {"max_time": 1}})
    second = Experiment(name="second", scenario="Wander-v0", sizes=(2, 3), seeds=(0,),
                        conditions={"same": {"max_time": 1}})
    run_experiments([first, second], tmp_path, workers=2, progress=False)
    made = ResultStore(tmp_path / "first").runs().set_index("seed")
    copied = ResultStore(tmp_path / "second").runs().set_index("n_robots")
    twin = copied.loc[2]
    assert twin["wall_s"] == made.loc[0, "wall_s"], "the twin was copied, not run again"
    assert (twin["experiment"], twin["condition"]) == ("second", "same") and twin["key"].startswith("same-n002-s0000")
    assert twin["time_s"] == made.loc[0, "time_s"] and twin["config_digest"] == made.loc[0, "config_digest"]
    assert copied.loc[3, "wall_s"] not in set(made["wall_s"])
    robots = ResultStore(tmp_path / "second").robots()
    assert set(robots["experiment"]) == {"second"} and set(robots["condition"]) == {"same"} and len(robots) == 5
