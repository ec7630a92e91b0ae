"""Completion-time box plots: the boxes hold the right runs beside the right thesis means, and the CLI
writes the figure (or refuses a path it cannot write)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from swarm_env.errors import ConfigError
from swarm_env.train.cli import app
from swarm_env.train.experiment import Experiment
from swarm_env.train.plots import Group, check_path, completion_groups, detection_groups, draw, draw_detection
from swarm_env.train.presets import THESIS_CONDITIONS


def _runs(rows: list[tuple[str, int, float, bool]]) -> pd.DataFrame:
    return pd.DataFrame(rows, columns=["condition", "n_robots", "time_s", "completed"])


def test_size_sweep_boxes_follow_the_sizes_beside_the_thesis_means():
    runs = _runs([
        ("no_faults", 10, 60.0, True), ("no_faults", 1, 300.0, True), ("no_faults", 10, 600.0, False),
        ("no_faults", 1, 400.0, True), ("other", 10, 1.0, True),
    ])
    groups = completion_groups(runs, "4.1", None, "foraging")
    assert [g.label for g in groups] == ["1", "10"]
    assert [g.thesis_mean for g in groups] == [344.95, 55.01]
    assert [sorted(g.times) for g in groups] == [[300.0, 400.0], [60.0, 600.0]]
    assert [g.capped for g in groups] == [0, 1]


def test_fault_boxes_follow_the_presets_conditions_with_their_own_thesis_means():
    runs = _runs([
        ("gps4_pushed_aside", 12, 1500.0, True), ("no_faults", 12, 1000.0, True),
        ("gps4_shut_down", 12, 2000.0, True), ("no_faults", 8, 1200.0, True),
    ])
    groups = completion_groups(runs, None, THESIS_CONDITIONS["chapter7"], "transport")
    assert [g.label for g in groups] == [
        "no faults\n8 robots", "no faults\n12 robots", "gps4 shut down\n12 robots", "gps4 pushed aside\n12 robots",
    ]
    # Table 6.1 (8 and 12 healthy robots), Tables 7.1 and 7.3 (12 robots, 4 shut down or pushed aside).
    assert [g.thesis_mean for g in groups] == [1241.92, 1174.24, 2002.30, 1299.15]


def test_a_figure_is_written_and_bad_paths_are_refused(tmp_path: Path):
    path = tmp_path / "times.png"
    draw([Group("4", np.array([1.0, 2.0, 3.0]), 1, 2.5), Group("6", np.array([2.0, 2.5]), 0, np.nan)],
         "title", "robots", path)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with pytest.raises(ConfigError, match=r"plot.*ending in one of \.png"):
        check_path(tmp_path / "times.txt")
    with pytest.raises(ConfigError, match=r"plot.*existing folder"):
        check_path(tmp_path / "missing" / "times.png")


def test_cli_report_writes_the_plot_of_a_stored_sweep(tmp_path: Path, monkeypatch):
    from swarm_env.train import presets
    from swarm_env.train.experiment import run_experiment

    tiny = Experiment(name="tiny_forage", scenario="Foraging-v0", sizes=(1, 2), seeds=(0, 1),
                      conditions={"no_faults": {"max_time": 3.0}})
    monkeypatch.setitem(presets.PRESETS, "tiny_forage", tiny)
    monkeypatch.setitem(presets.THESIS_TABLES, "tiny_forage", "4.1")
    run_experiment(tiny, tmp_path, workers=1, progress=False)
    path = tmp_path / "times.svg"
    result = CliRunner().invoke(app, ["report", "tiny_forage", "--out", str(tmp_path), "--plot", str(path)])
    assert result.exit_code == 0, result.output
    assert "box plots of 2 groups" in result.output
    assert path.read_text().lstrip().startswith("<?xml") and "2/2 capped" in path.read_text()
    bad = CliRunner().invoke(app, ["report", "tiny_forage", "--out", str(tmp_path), "--plot", str(tmp_path / "x.gif")])
    assert bad.exit_code != 0 and "plot" in bad.output


def test_a_sweep_the_thesis_did_not_run_gets_boxes_without_thesis_means():
    runs = _runs([("bias_0.3", 10, 50.0, True), ("bias_0.1", 10, 70.0, True), ("bias_0.3", 10, 60.0, True)])
    groups = completion_groups(runs, None, None, "foraging")
    assert [g.label for g in groups] == ["bias 0.3", "bias 0.1"]
    assert all(np.isnan(g.thesis_mean) for g in groups)


def test_detection_conditions_with_active_faults_get_their_rates_and_latencies(tmp_path: Path):
    runs = pd.DataFrame({
        "condition": ["healthy", "gps_bias_0.3", "gps_bias_0.3", "gps_bias_0.05"],
        "faults_active": [0, 1, 1, 1],
        "faults_detected": [0, 1, 1, 0],
        "shutdown_latency_s": [[], [0.4], [0.6, None], []],
    })
    groups = detection_groups(runs)
    assert [(g.label, g.detected, g.active, g.latencies) for g in groups] == [
        ("gps bias 0.3", 2, 2, [0.4, 0.6]), ("gps bias 0.05", 0, 1, []),
    ]
    path = tmp_path / "detection.pdf"
    draw_detection(groups, "title", path)
    assert path.read_bytes()[:5] == b"%PDF-"


def test_cli_refuses_to_plot_a_sweep_with_neither_times_nor_faults(tmp_path: Path, monkeypatch):
    from swarm_env.train import presets
    from swarm_env.train.experiment import run_experiment

    roam = Experiment(name="roam", scenario="Wander-v0", sizes=(2,), seeds=(0,),
                      conditions={"short": {"max_time": 1.0}})
    monkeypatch.setitem(presets.PRESETS, "roam", roam)
    run_experiment(roam, tmp_path, workers=1, progress=False)
    result = CliRunner().invoke(app, ["report", "roam", "--out", str(tmp_path), "--plot", str(tmp_path / "r.png")])
    assert result.exit_code != 0 and "never complete" in " ".join(result.output.replace("│", " ").split())
    assert not (tmp_path / "r.png").exists()
