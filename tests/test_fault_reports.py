"""Fault presets, the fault CLI options, and the detection reports."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

import swarm_env
from swarm_env.errors import ConfigError
from swarm_env.train.cli import app, fault_spec
from swarm_env.train.experiment import Experiment, run_experiment
from swarm_env.train.presets import PRESETS, THESIS_CONDITIONS
from swarm_env.train.report import compare_faults, confusion, detection_table


def test_fault_presets_are_valid_and_sized_as_the_thesis():
    chapter5 = PRESETS["chapter5"]
    sizes = {(t.condition, t.n_robots) for t in chapter5.tasks()}
    assert sizes == {("no_faults", 7), ("no_faults", 10), ("faulty_not_shut_down", 10), ("shut_down", 10),
                     ("pushed_aside", 10)}
    assert len(PRESETS["detection"].seeds) >= 100
    for name, conditions in THESIS_CONDITIONS.items():
        assert set(conditions) == set(PRESETS[name].conditions)


def test_every_thesis_ordering_compares_runs_its_presets_make():
    from swarm_env.train.presets import THESIS_ORDERINGS

    for orderings in THESIS_ORDERINGS.values():
        for ordering in orderings:
            for experiment, condition, n in (ordering.faster, ordering.slower):
                assert (condition, n) in {(t.condition, t.n_robots) for t in PRESETS[experiment].tasks()}
    witness = PRESETS["chapter7_witness"].conditions
    assert {c["detector"]["confirmation"] for c in witness.values()} == {"witness"}
    assert {c["detector"]["recovery"] for c in witness.values()} == {"push"}, "chapter 7's shutdown has no detector"
    bridged = PRESETS["chapter8_witness"].conditions
    assert {(c["detector"]["confirmation"], c["detector"]["recovery"]) for c in bridged.values()} == {
        ("witness", "bridge")
    }
    assert {o.slower[0] for o in THESIS_ORDERINGS["chapter8_witness"]} == {"chapter7", "chapter8_witness"}
    for name, recoveries in (("chapter7_no_track", {"push"}), ("chapter8_no_track", {"bridge"})):
        untracked = PRESETS[name].conditions.values()
        assert {(c["detector"]["track_check"], c["detector"]["recovery"]) for c in untracked} == {
            (False, recovery) for recovery in recoveries
        }
    assert {o.slower[0] for o in THESIS_ORDERINGS["chapter8_no_track"]} == {"chapter7", "chapter8_no_track"}
    for name, recoveries in (("chapter5_track_alone", {"none", "shutdown", "push"}),
                             ("chapter7_track_alone", {"push"}), ("chapter8_track_alone", {"bridge"})):
        alone = PRESETS[name].conditions.values()
        assert {(c["detector"]["track_alone"], c["detector"]["recovery"]) for c in alone} == {
            (True, recovery) for recovery in recoveries
        }
    assert {o.slower[0] for o in THESIS_ORDERINGS["chapter8_track_alone"]} == {"chapter7", "chapter8_track_alone"}
    assert set(PRESETS["detection_track_alone"].conditions) == {
        "healthy_track_alone", "gps_noise_1_track_alone", "radio_forge_1_track_alone"
    }
    for name, setting, value in (("chapter5_zone_clear", "push_clearance", 0.3),
                                 ("chapter7_zone_clear", "push_clearance", 0.3),
                                 ("chapter5_one_push", "push_retries", 0), ("chapter7_one_push", "push_retries", 0)):
        pushed = PRESETS[name].conditions.values()
        assert {(c["detector"]["recovery"], c["detector"][setting]) for c in pushed} == {("push", value)}
        assert {(o.faster[0], o.slower[0]) for o in THESIS_ORDERINGS[name]} == {(name, name.split("_")[0])}
    braked = PRESETS["chapter5_braked"].conditions
    assert {(c["detector"]["recovery"], c["robot"]["unpowered_hold"]) for c in braked.values()} == {
        ("shutdown", 1.0), ("push", 1.0)
    }
    assert [(o.faster, o.slower) for o in THESIS_ORDERINGS["chapter5_braked"]] == [
        (("chapter5", "no_faults", 10), ("chapter5_braked", "shut_down_braked", 10)),
        (("chapter5_braked", "pushed_aside_braked", 10), ("chapter5_braked", "shut_down_braked", 10)),
    ], "the healthy baseline stays the default's"
    for name, count in (("chapter5_removed", 1), ("chapter7_removed", 2)):
        removed = PRESETS[name].conditions.values()
        assert len(removed) == count and {c["detector"]["recovery"] for c in removed} == {"remove"}
    assert {o.slower for o in THESIS_ORDERINGS["chapter7_removed"]} >= {
        ("chapter7", "gps4_shut_down", 12), ("chapter7", "gps6_pushed_aside", 12)
    }, "removal is compared with the default's own shutdown and pushed-aside runs"
    tandem = PRESETS["chapter7_tandem"].conditions
    holds = {(name, c["detector"]["recovery"], c.get("robot", {}).get("unpowered_hold")) for name, c in tandem.items()}
    assert holds == {
        ("gps4_tandem", "tandem", None), ("gps6_tandem", "tandem", None),
        ("gps4_tandem_braked", "tandem", 1.0), ("gps6_tandem_braked", "tandem", 1.0),
    }
    assert ("chapter7_braked", "gps6_shut_down_braked", 12) in {o.slower for o in THESIS_ORDERINGS["chapter7_tandem"]}


def test_the_chapter_presets_run_the_thesis_setting():
    """Every chapter condition has the thesis's ideal GPS and constant power; every detector the thesis's
    confirmation rule; chapter 7's shutdown baseline no detector, its faults switched off at onset; and
    each library choice that differs is a variant."""
    from swarm_env.train.presets import THESIS_ORDERINGS, THESIS_POWER_W

    for name in ("chapter4", "chapter5", "chapter6", "chapter7", "chapter8"):
        for condition, overrides in PRESETS[name].conditions.items():
            config = swarm_env.scenario_config(PRESETS[name].scenario, n_robots=10, **overrides)
            assert config.sensors.gps_sigma == 0.0, (name, condition)
            energy = config.energy
            assert energy.cpu_w + energy.radio_w == pytest.approx(THESIS_POWER_W), (name, condition)
            assert energy.motor_w_per_wheel == energy.load_w == 0.0
            assert config.radio.range == 0.4, (name, condition)
            if config.detector is not None:
                assert config.detector.confirmation == "clearing", (name, condition)
    for condition in ("gps4_shut_down", "gps6_shut_down"):
        overrides = PRESETS["chapter7"].conditions[condition]
        assert "detector" not in overrides
        assert {spec["shutdown_at_onset"] for spec in overrides["faults"]} == {True}
    detected = PRESETS["chapter7_detected"].conditions
    assert {(c["detector"]["recovery"], c["faults"][0].get("shutdown_at_onset", False)) for c in detected.values()} \
        == {("shutdown", False)}
    assert {o.slower for o in THESIS_ORDERINGS["chapter7_detected"]} == {
        ("chapter7_detected", f"gps{k}_shut_down_detected", 12) for k in (4, 6)
    }
    assert {c["robot"]["stopped_hold"] for c in PRESETS["chapter7_detent"].conditions.values()} == {0.2}
    assert {c["detector"]["confirmation"] for c in PRESETS["chapter7_relayed"].conditions.values()} == {"relayed"}
    assert {c["radio"]["range"] for c in PRESETS["chapter5_arena_radio"].conditions.values()} == {2.2}


def test_condition_sizes_must_name_conditions():
    with pytest.raises(ConfigError, match="condition_sizes"):
        Experiment("x", "Wander-v0", sizes=(2,), seeds=(0,), condition_sizes={"nope": (3,)})


def test_fault_sweep_reports_detection(tmp_path: Path):
    experiment = Experiment(
        "faulty", "Foraging-v0", sizes=(10,), seeds=(0, 1),
        conditions={"shut_down": {"radio": {"range": 2.2}, "faults": [{"device": "gps", "count": 3}],
                                  "detector": {}, "max_time": 30.0}},
    )
    store = run_experiment(experiment, tmp_path, workers=1, progress=False)
    runs = store.runs()
    table = detection_table(runs)
    assert table.loc[0, "detected"] == "6/6"
    assert table.loc[0, "false"] == 0
    assert table.loc[0, "onset->shutdown s"] != "-"
    compared = compare_faults(runs, {"shut_down": ("shut_down", 3)}, "foraging")
    assert compared.loc[0, "thesis time s"] == pytest.approx(175.34)
    assert compared.loc[0, "relayed packets/run"] == 0.0, "shutdown leaves no relay"
    assert compared.loc[0, "partners via relay"] == "-", "the forager keeps no relay counter"
    robots = store.robots()
    assert set(robots.loc[robots["fault_device"] == "gps", "diagnosis"]) == {"gps"}


def test_detection_tables_leave_out_conditions_without_a_detector(tmp_path: Path):
    """Faults switched off at onset have no detector to miss them: only the watched condition is tabled."""
    from swarm_env.train.sweep_tables import sweep_tables

    faults = [{"device": "gps", "count": 1, "onset_time": 1.0}]
    experiment = Experiment(
        "mixed", "Wander-v0", sizes=(4,), seeds=(0,),
        conditions={"at_onset": {"faults": [{**faults[0], "shutdown_at_onset": True}], "max_time": 5.0},
                    "watched": {"radio": {"range": 2.2}, "faults": faults, "detector": {}, "max_time": 5.0}},
    )
    store = run_experiment(experiment, tmp_path, workers=1, progress=False)
    tables = dict(sweep_tables("mixed", experiment, store, tmp_path).tables)
    assert list(tables["detection"]["condition"]) == ["watched"]
    assert "at_onset" not in set(tables.get("faults not announced", pd.DataFrame({"condition": []}))["condition"])
    assert set(store.runs()["condition"]) == {"at_onset", "watched"}


def test_confusion_matrix_and_macro_f1():
    robots = pd.DataFrame({
        "fault_device": ["gps", "gps", "compass", "compass", "motors", "motors", ""],
        "fault_onset_s": [0.0, 0.0, 1.0, 1.0, 2.0, 2.0, float("nan")],
        "diagnosis": ["gps", "gps", "compass", "motors", "motors", "", ""],
    })
    matrix, macro_f1 = confusion(robots)
    assert matrix.loc["compass", "motors"] == 1
    assert matrix.loc["motors", "missed"] == 1
    assert matrix.loc["gps", "gps"] == 2
    # F1: gps 1, compass 2/3, motors 0.5 (precision 1/2, recall 1/2).
    assert macro_f1 == pytest.approx((1 + 2 / 3 + 0.5) / 3)


def test_fault_spec_from_cli_options():
    assert fault_spec(3, "gps", "0") == {"device": "gps", "mode": "noise", "count": 3, "onset": "fixed",
                                         "onset_time": 0.0}
    assert fault_spec(1, "compass:stuck", "uniform:20")["onset"] == "uniform"
    with pytest.raises(ConfigError, match="--fault-type"):
        fault_spec(1, "laser", "0")
    with pytest.raises(ConfigError, match="--onset"):
        fault_spec(1, "gps", "soon")


def test_cli_run_with_faults_prints_detection_events():
    result = CliRunner().invoke(
        app, ["run", "foraging", "--faults", "3", "--radio-range", "2.2", "--max-time", "20", "--seed", "1"]
    )
    assert result.exit_code == 0, result.output
    assert "announcement" in result.output
    assert "faults: 3/3 detected, 3 shut down" in result.output
    assert "push jobs" not in result.output and "pushed to" not in result.output, "shut down, not pushed"
    pushed = CliRunner().invoke(app, ["run", "foraging", "--faults", "3", "--radio-range", "2.2", "--max-time", "20",
                                      "--seed", "3", "--recovery", "push"])
    assert "push jobs ended: 3; 2 left their robot within 0.03 m of a wall" in pushed.output, pushed.output
    assert pushed.output.count("m from a wall") == 3
    ends = ("the mitigator reached the wall", "it stalled", "it timed out")
    assert sum(pushed.output.count(f"(push job ended: {end})") for end in ends) == 3, pushed.output
    bad = CliRunner().invoke(app, ["run", "foraging", "--faults", "3", "--recovery", "teleport"])
    assert bad.exit_code != 0
    assert "detector.recovery" in bad.output


def test_announcing_a_robot_whose_battery_ran_flat_is_a_detection():
    from swarm_env.detection import Event
    from swarm_env.train.detection import robot_detection, run_detection

    events = [Event(10.0, "silence", 2, 1), Event(10.0, "announcement", 2, 1), Event(10.0, "diagnosis", 2, 1, "radio")]
    flat = [float("nan"), float("nan"), 9.0, float("nan")]
    rows = robot_detection(events, [], 4, flat)
    assert rows[2]["fault_device"] == "power" and not rows[2]["false_announcement"]
    assert run_detection(rows, 20.0)["diagnoses_correct"] == 1
    assert robot_detection(events, [], 4)[2]["false_announcement"], "without the flat battery it is a false one"


def _times(condition: str, times: list[float]) -> pd.DataFrame:
    return pd.DataFrame({"condition": condition, "n_robots": 12, "time_s": times})


def _orderings_of(chapter: str, stored: dict[str, pd.DataFrame]) -> pd.DataFrame:
    """The orderings table of one chapter's thesis claims over hand-made stored runs."""
    from swarm_env.train.presets import THESIS_ORDERINGS
    from swarm_env.train.report import orderings

    return orderings(THESIS_ORDERINGS[chapter], lambda e: stored.get(e, pd.DataFrame()),
                     THESIS_CONDITIONS, "transport")


@pytest.mark.parametrize(
    ("slow_times", "holds"),
    [([2000.0 + 10 * i for i in range(10)], "yes"), ([500.0 + 10 * i for i in range(10)], "no"),
     ([1010.0 + 30 * i for i in range(10)], "not significant")],
)
def test_thesis_orderings_are_tested_not_just_compared(slow_times, holds):
    table = _orderings_of("chapter7", {
        "chapter7": pd.concat([_times("no_faults", [1000.0 + 30 * i for i in range(10)]),
                               _times("gps4_shut_down", slow_times)]),
    })
    assert len(table) == 1, "claims whose runs are not on disk are left out"
    row = table.iloc[0]
    assert row["thesis ratio"] == pytest.approx(2002.30 / 1174.24, abs=0.01)
    assert row["runs"] == "10 / 10"
    assert row["holds"] == holds


def test_each_ordering_carries_its_interval_and_effect_size_from_its_runs():
    fast, slow = [1000.0, 1100.0, 1200.0], [2000.0, 2200.0, 2400.0]
    table = _orderings_of("chapter7", {"chapter7": pd.concat([_times("no_faults", fast),
                                                              _times("gps4_shut_down", slow)])})
    row = table.iloc[0]
    assert row["our mean ratio"] == 2.0
    assert row["Cliff's delta"] == 1.0, "every slow run is slower than every fast one"
    low, high = (float(x) for x in row["95 % CI"].split("-"))
    assert 2000.0 / 1200.0 - 0.01 <= low <= 2.0 <= high <= 2400.0 / 1000.0 + 0.01
    assert _orderings_of("chapter7", {"chapter7": pd.concat([_times("no_faults", fast),
                                                             _times("gps4_shut_down", slow)])}).equals(table)
    mixed = _orderings_of("chapter7", {"chapter7": pd.concat([_times("no_faults", fast),
                                                              _times("gps4_shut_down", [900.0, 1150.0, 1300.0])])})
    assert mixed.iloc[0]["Cliff's delta"] == round((-3 + 1 + 3) / 9, 2), "pairs: 900 loses 3, 1150 wins 2 of 3"


def test_unannounced_faults_are_listed_with_why_they_escaped():
    from swarm_env.detection import Event
    from swarm_env.train.detection import events_json, robot_detection, run_detection
    from swarm_env.train.report import misses

    nan = float("nan")
    faults = [{"robot": r, "device": "gps", "mode": "noise", "magnitude": 1.0, "onset_s": 10.0, "active": True}
              for r in (0, 1, 2)]
    events = [Event(11.0, "suspicion", 1, 3), Event(12.0, "suspicion", 2, 3), Event(20.0, "announcement", 2, 3),
              Event(13.0, "suspicion", 1, 2), Event(14.0, "suspicion", 1, 3)]
    rows = robot_detection(events, faults, 4, met_at=[nan, 11.0, 12.0, nan])
    run = {"key": "k", "time_s": 100.0, **run_detection(rows, 100.0), "events": events_json(events)}
    assert (run["faults_active"], run["faults_met"], run["faults_detected"]) == (3, 2, 1)
    robots = pd.DataFrame([{"key": "k", "condition": "c", "seed": 0, **r} for r in rows])
    table = misses(robots, pd.DataFrame([run]))
    assert table["robot"].tolist() == [0, 1]
    assert table["why missed"].tolist() == ["never met a healthy robot", "in a suspicion, not confirmed"]
    assert table["run left s"].tolist() == [90.0, 90.0]
    assert table["healthy accusers"].tolist() == [0, 1], "robot 3 counts once; faulty robot 2 not at all"
    assert misses(robots[robots["robot"] == 2], pd.DataFrame([run])).empty, "robot 2 was announced"
    unrecorded = misses(robots.drop(columns="met_healthy_s"), pd.DataFrame([run]).drop(columns="faults_met"))
    assert unrecorded["why missed"].tolist() == [
        "not suspected (meetings not recorded)", "in a suspicion, not confirmed"
    ]
    assert misses(robots, pd.DataFrame([run]).drop(columns="events"))["healthy accusers"].tolist() == ["-", "-"]


def test_the_detection_table_counts_the_push_jobs_that_left_their_robot_at_a_wall():
    from swarm_env.detection import Event
    from swarm_env.train.detection import robot_detection, run_detection

    nan = float("nan")
    faults = [{"robot": r, "device": "gps", "mode": "noise", "magnitude": 1.0, "onset_s": 0.0, "active": True}
              for r in (0, 1, 2)]
    events = [Event(5.0, "mitigation", r, 3) for r in (0, 1, 2)] + [
        Event(20.0, "mitigation_end", 0, 3), Event(30.0, "mitigation_end", 1, 4)
    ]
    rows = robot_detection(events, faults, 5, push_gap=[0.01, 0.4, nan, nan, nan])
    assert [r["push_end_s"] for r in rows[:2]] == [20.0, 30.0] and np.isnan(rows[2]["push_end_s"])
    run = run_detection(rows, 100.0)
    assert (run["pushes_ended"], run["pushes_to_wall"]) == (2, 1), "robot 2's push never ended"
    old = {k: v for k, v in run.items() if not k.startswith("pushes")}
    table = detection_table(pd.DataFrame([{"condition": "c", **run}, {"condition": "d", **old}]))
    assert table["pushes ended at a wall"].tolist() == ["1/2", "-"], "runs stored before the count have none"


@pytest.mark.parametrize(("bridge_times", "holds"), [([1005.0 + 30 * i for i in range(10)], "yes"),
                                                     ([3000.0 + 30 * i for i in range(10)], "no")])
def test_a_similar_claim_holds_only_without_a_difference(bridge_times, holds):
    """Thesis 8.3: the bridge about as fast as pushing aside, tested two-sided."""
    table = _orderings_of("chapter8", {
        "chapter7": _times("gps6_pushed_aside", [1000.0 + 30 * i for i in range(10)]),
        "chapter8": _times("gps6_relay_bridge", bridge_times),
    })
    row = table.set_index("thesis ordering").loc["the bridge is about as fast as pushing aside, 6 faults (8.3)"]
    assert row["test"] == "two-sided (similar)"
    assert row["holds"] == holds


def test_report_prints_the_confusion_matrix_only_for_sweeps_with_compass_or_motor_faults(tmp_path: Path, monkeypatch):
    from swarm_env.train import presets

    def sweep(name: str, device: str, mode: str) -> str:
        experiment = Experiment(name, "Wander-v0", sizes=(4,), seeds=(0,), conditions={"c": {
            "radio": {"range": 2.2}, "faults": [{"device": device, "mode": mode, "count": 1}],
            "detector": {}, "max_time": 2.0}})
        run_experiment(experiment, tmp_path, workers=1, progress=False)
        monkeypatch.setitem(presets.PRESETS, name, experiment)
        result = CliRunner().invoke(app, ["report", name, "--out", str(tmp_path)])
        assert result.exit_code == 0, result.output
        return result.output

    assert "macro-F1" in sweep("compass_sweep", "compass", "stuck")
    assert "macro-F1" not in sweep("gps_sweep", "gps", "noise")


def test_cli_fault_options_are_checked_even_without_faults():
    for option, value in (("--fault-type", "gps:wobble"), ("--onset", "soon"), ("--fault-type", "laser")):
        result = CliRunner().invoke(app, ["run", "foraging", option, value, "--max-time", "1"])
        assert result.exit_code != 0 and option in result.output, result.output


def test_cli_runs_a_large_swarm_at_random_starts_and_sets_any_field():
    refused = CliRunner().invoke(app, ["run", "foraging", "--robots", "50", "--max-time", "1"])
    assert refused.exit_code != 0 and "--starts random" in refused.output
    result = CliRunner().invoke(app, ["run", "foraging", "--robots", "50", "--starts", "random", "--max-time", "2",
                                      "--set", "radio.range=0.5", "--set", "detector.recovery=push"])
    assert result.exit_code == 0, result.output
    assert "foraging, 50 robots" in result.output and "faults: 0/0 detected" in result.output
    for setting, field in (("radio.rnge=1", "radio key"), ("radio.range=far", "radio.range"),
                           ("a.b.c=1", "--set"), ("max_time", "--set")):
        bad = CliRunner().invoke(app, ["run", "foraging", "--set", setting])
        assert bad.exit_code != 0 and field in bad.output, bad.output


def test_set_values_are_read_as_toml_or_else_as_strings():
    from swarm_env.train.overrides import merge, parse_sets

    sets = parse_sets(["radio.range=0.4", "detector.recovery=push", "max_time=60", "sensors.enabled=['gps']",
                       "faults=[{device = 'gps', count = 2}]"])
    assert sets == {"radio": {"range": 0.4}, "detector": {"recovery": "push"}, "max_time": 60,
                    "sensors": {"enabled": ["gps"]}, "faults": [{"device": "gps", "count": 2}]}
    assert merge({"radio": {"loss": 0.1}, "n_robots": 5}, sets)["radio"] == {"loss": 0.1, "range": 0.4}
    with pytest.raises(ConfigError, match="not both"):
        parse_sets(["radio=5", "radio.range=0.4"])


def test_cli_prints_its_version_and_keeps_bracketed_words_in_help():
    import swarm_env

    assert CliRunner().invoke(app, ["--version"]).output.strip() == f"swarm-env {swarm_env.__version__}"
    assert "plots extra" in " ".join(CliRunner().invoke(app, ["report", "--help"]).output.split())


def test_the_thesis_s_regressions_are_fitted_to_the_completed_runs():
    from swarm_env.train.report import REGRESSION_PAIRS, regressions

    rng = np.random.default_rng(0)
    time = np.array([300.0, 420.0, 510.0, 640.0, 700.0, 900.0])
    runs = pd.DataFrame({"condition": "no_faults", "n_robots": 10, "completed": True, "time_s": time,
                         "distance_per_robot_m": 0.05 * time + 2.0,
                         "energy_per_robot_j": 1.1 * time + rng.normal(0.0, 40.0, len(time))})
    capped = runs.iloc[:1].assign(completed=False, time_s=7200.0, distance_per_robot_m=1.0)
    table = regressions(pd.concat([runs, capped]), "4.4", (("no_faults", 10), ("shut_down", 10)))
    assert len(table) == 2 * len(REGRESSION_PAIRS)
    line = table.iloc[0]
    assert (line["runs"], line["slope"], line["intercept"], line["R^2"]) == (6, 0.05, 2.0, 1.0), \
        "the capped run is left out, and an exact line is found exactly"
    noisy = table.iloc[1]
    r = np.corrcoef(time, runs["energy_per_robot_j"])[0, 1]
    assert noisy["R^2"] == pytest.approx(r**2, abs=1e-3) and noisy["R^2"] < 1.0
    assert table[table["condition"] == "shut_down"]["R^2"].isna().all(), "no runs: no line"


def test_latencies_skip_runs_whose_rows_have_none():
    """A chapter mixes runs with a detector and healthy runs without one (chapter 7's baselines are chapter
    6's swarms): the latter's rows have no latency column, so the concatenated rows hold NaN there."""
    from swarm_env.train.report import run_latencies

    detected = pd.DataFrame({"shutdown_latency_s": [np.array([0.2, np.nan, 1.5]), np.array([])]})
    rows = pd.concat([detected, pd.DataFrame({"time_s": [3.0]})], ignore_index=True)
    assert run_latencies(rows["shutdown_latency_s"]) == [0.2, 1.5]
