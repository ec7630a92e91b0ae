"""The bench tools: the step breakdown nests and leaves the simulator as it found it, rounds pair their
ratios, fingerprints repeat, and the controller comparison runs both steps."""

from __future__ import annotations

import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))

import bench_step
import fingerprint
import numpy as np
import pytest
import step_breakdown

from swarm_env import compiled
from swarm_env.agents import forager


def test_breakdown_shares_nest_and_timers_are_removed():
    originals = [getattr(owner, name) for owner, name, _ in step_breakdown.STAGES]
    step_time, shares = step_breakdown.breakdown(12, steps=20, repeats=1)
    assert step_time > 0.0
    assert all(0.0 < shares[label] < 1.0 for label in shares if "camera" not in label)
    top_level = sum(share for label, share in shares.items() if not label.startswith(" "))
    assert top_level <= 1.0
    sensing = [share for label, share in shares.items() if label.startswith(" ")]
    assert sum(sensing) <= shares["sense"]
    assert [getattr(owner, name) for owner, name, _ in step_breakdown.STAGES] == originals


def test_rounds_take_the_median_of_each_rounds_ratio(monkeypatch):
    """A load that doubles between rounds moves both sides' medians but not the paired ratio."""

    scripted = iter([1.0, 3.0, 2.0, 6.0, 4.0, 12.0, 1.0, 3.5, 2.0, 5.0])
    monkeypatch.setattr(bench_step, "per_step", lambda side, steps: next(scripted))
    medians, ratios = bench_step.rounds([lambda: None, lambda: None], steps=1, repeats=5)
    assert medians == [2.0, 5.0]
    assert ratios == [1.0, 3.0]


def test_the_step_comparison_never_runs_into_truncation():
    """The array and dict sides share one swarm; past ``max_time`` every agent would be truncated and the
    dicts would go unbuilt, flattering them."""
    steps = (1 + 2 * bench_step.REPEATS) * bench_step.steps_per_round(12)
    config = bench_step.scenario(12)
    assert steps * config.dt < config.max_time


def test_a_fingerprint_repeats_for_a_case_and_changes_with_its_trajectory():
    first = fingerprint.fingerprint("wander_noisy", steps=30)
    assert first == fingerprint.fingerprint("wander_noisy", steps=30)
    assert first[2] == 30 and len(first[0]) == 16
    assert fingerprint.fingerprint("wander_noisy", steps=31)[0] != first[0]


def test_bare_bodies_copy_every_body_and_wall_without_joints():
    from swarm_env.env import SwarmParallelEnv

    env = SwarmParallelEnv(bench_step.scenario(12))
    env.reset(seed=0)
    ours = env.sim.world.space
    bare = bench_step.bare_bodies_space(ours)
    assert len(bare.constraints) == 0 and len(ours.constraints) == 24
    assert len(bare.shapes) == len(ours.shapes) == 16
    assert sorted(tuple(b.position) for b in bare.bodies) == sorted(map(tuple, env.sim.world.robot_pos.tolist()))


def test_the_controller_comparison_runs_both_steps_and_restores_the_switch(monkeypatch):
    calls = {"numpy": 0, "kernels": 0}
    act = forager.Forager.act

    def counted(self, obs, inbox):
        calls["kernels" if compiled.ENABLED else "numpy"] += 1
        return act(self, obs, inbox)

    monkeypatch.setattr(forager.Forager, "act", counted)
    before = compiled.ENABLED
    reference, kernels, ratio = bench_step.controller_saving("Foraging-v0", 4, repeats=1)
    assert before == compiled.ENABLED
    assert calls == {"numpy": 250, "kernels": 450}
    assert min(reference, kernels, ratio) > 0


def test_the_fault_cases_are_timed_after_every_onset():
    """``make bench`` times the fault cases once every fault has begun: each onset is due by then."""
    for case in ("transport12_shutdown", "transport12_bridge"):
        faults = fingerprint.CASES[case][4]["faults"]
        assert all(f["onset"] in ("fixed", "uniform") and f["onset_time"] <= bench_step.FAULTS_BEGUN_BY for f in faults)
    total, alone, over_raw = bench_step.fault_case_rtf("transport12_bridge", steps=3, repeats=1)
    assert 0.0 < total < alone
    assert over_raw > 1.0, "the control step holds the pymunk step and more"


def test_the_false_announcement_bench_counts_healthy_robot_hours():
    import false_announcements

    run = false_announcements.one_run(11, "realistic", 0, 3.0)
    assert run["robot_hours"] == pytest.approx(11 * math.ceil(3.0 / 0.064) * 0.064 / 3600, rel=1e-9)
    assert run["devices"] == [] and run["robots"] == []
    cell = false_announcements.cell(11, "default", 11 * 5.0 / 3600, 3.0, workers=1)
    assert cell["runs"] == 2 and cell["robot_hours"] >= 11 * 5.0 / 3600 and cell["rate"] == 0.0


def test_the_forager_push_bench_follows_every_object_from_its_first_push_to_the_strip():
    import forager_pushes

    run = forager_pushes.follow(7, 0)
    first, delivered = run["first_push"], run["delivered"]
    assert len(first) == len(delivered) == 6
    assert not np.isnan(first).any() and (delivered > first).all(), "each object is pushed before it arrives"
    assert run["pushes"] >= 1.0 and run["approaching"] > 0.0


def test_result_rows_are_dated_machine_tagged_and_append(tmp_path):
    import csv
    import datetime

    import result_rows

    path = tmp_path / "results.csv"
    result_rows.append_rows([{"benchmark": "step", "side": "array API, 12 robots", "value": 1.5, "unit": "x"}], path)
    result_rows.append_rows([{"benchmark": "step", "side": "raw pymunk", "value": 2.0, "ratio": 0.5,
                              "ratio_to": "array API"}], path)
    rows = list(csv.DictReader(path.open()))
    assert tuple(rows[0]) == result_rows.COLUMNS
    assert [row["side"] for row in rows] == ["array API, 12 robots", "raw pymunk"]
    assert rows[0]["date"] == datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d")
    assert rows[0]["machine"] and rows[0]["commit"]
    assert rows[1]["ratio"] == "0.5" and rows[1]["ratio_to"] == "array API"
    with pytest.raises(ValueError):
        result_rows.append_rows([{"benchmark": "step", "speed": 1.0}], path)
