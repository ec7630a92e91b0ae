"""A sweep's results as tables and plots: what ``swarm-env report`` prints and ``swarm-env reproduce`` writes.

Every number comes from the sweep's results files (``ResultStore``) and the thesis's tables
(``train/data``): our tables beside the thesis's, the detection tables, the diagnosis matrices and the
thesis's orderings, each with a caption.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

from swarm_env.errors import ConfigError
from swarm_env.registry import scenario_config
from swarm_env.tasks import SCENARIOS
from swarm_env.train.experiment import Experiment, ResultStore, stale_runs, stored_runs, sweep_log
from swarm_env.train.presets import THESIS_CONDITIONS, THESIS_ORDERINGS, THESIS_REGRESSIONS, THESIS_TABLES
from swarm_env.train.report import (
    compare,
    compare_faults,
    confusion,
    detection_table,
    diagnosis_by_condition,
    misses,
    orderings,
    regressions,
)


@dataclass
class SweepTables:
    """A sweep's runs on disk (of the ``expected`` its preset defines), the stale ones, its captioned
    tables, its thesis orderings (``None`` when the thesis states none for it) and lines of notes."""

    runs: pd.DataFrame
    expected: int
    stale: list[str] = field(default_factory=list)
    tables: list[tuple[str, pd.DataFrame]] = field(default_factory=list)
    orderings: pd.DataFrame | None = None
    notes: list[str] = field(default_factory=list)


def of_seeds(runs: pd.DataFrame, preset: Experiment) -> pd.DataFrame:
    """The runs of ``preset``'s seeds: an ordering compares the same seeds on both sides, however many
    another experiment has on disk."""
    return runs[runs["seed"].isin(preset.seeds)] if len(runs) else runs


def _watched(runs: pd.DataFrame, preset: Experiment) -> pd.DataFrame:
    """The runs of the conditions with a detector: the detection tables leave out the others (chapter 7's
    shutdown baseline switches its faulty robots off at onset, with nothing to detect them)."""
    if not len(runs):
        return runs
    watched = [condition for condition, overrides in preset.conditions.items()
               if scenario_config(preset.scenario, n_robots=preset.sizes_of(condition)[0], **overrides).detector]
    return runs[runs["condition"].isin(watched)]


def sweep_tables(name: str, preset: Experiment, store: ResultStore, out: Path) -> SweepTables:
    """The tables of ``preset``'s runs found in ``store``; other experiments' runs for the thesis's
    orderings are read from ``out``."""
    runs = store.runs()
    keys = {task.key for task in preset.tasks()}
    runs = runs[runs["key"].isin(keys)] if len(runs) else runs
    result = SweepTables(runs, len(keys))
    if not len(runs):
        return result
    result.stale = stale_runs(preset, store)
    task = SCENARIOS[preset.scenario].task
    if name in THESIS_TABLES:
        result.tables.append((f"ours beside the thesis's Table {THESIS_TABLES[name]}",
                              compare(runs, THESIS_TABLES[name])))
    if name in THESIS_CONDITIONS:
        result.tables.append(("ours beside the thesis's, by condition",
                              compare_faults(runs, THESIS_CONDITIONS[name], task)))
    if name in THESIS_REGRESSIONS:
        figure, groups = THESIS_REGRESSIONS[name]
        result.tables.append((f"lines fitted as in the thesis's Figure {figure} (per robot, completed runs)",
                              regressions(runs, figure, groups)))
    watched = _watched(runs, preset)
    if "faults_active" in watched and len(watched):
        result.tables.append(("detection", detection_table(watched)))
        robots = store.robots()
        robots = robots[robots["key"].isin(set(watched["key"]))]
        missed = misses(robots, watched)
        if len(missed):
            result.tables.append(("faults not announced", missed))
        if robots["fault_device"].isin(("compass", "motors")).any():
            matrix, macro_f1 = confusion(robots)
            result.tables.append(("true device against diagnosis", matrix.reset_index()))
            result.notes.append(f"macro-F1 over gps / compass / motors: {macro_f1:.3f}")
        if robots["fault_device"].isin(("gps", "compass", "motors")).any():
            result.tables.append(("diagnoses by condition", diagnosis_by_condition(robots).reset_index()))
    if name in THESIS_ORDERINGS:
        @functools.cache
        def runs_of(experiment: str) -> pd.DataFrame:
            """An experiment's runs of the preset's seeds, read once however many sides name it."""
            return of_seeds(stored_runs(out, experiment), preset)

        table = orderings(THESIS_ORDERINGS[name], runs_of, THESIS_CONDITIONS, task)
        if len(table):
            result.orderings = table
    result.notes.append(f"wall time of the runs: {runs['wall_s'].sum():.0f} s of compute")
    log = sweep_log(store.folder)
    if len(log):
        last = log.iloc[-1]
        pool = last.get("pool", "")
        shared = f", in one pool with {pool}" if isinstance(pool, str) and " " in pool else ""
        result.notes.append(f"made in {len(log)} sweep(s), the last on {last['date']} on {last['machine']}, "
                            f"commit {last['commit']}: {last['runs_made']} runs in {last['wall_s']:g} s{shared}")
    return result


def plot_sweep(name: str, preset: Experiment, runs: pd.DataFrame, path: Path) -> str:
    """Completion-time box plots of a sweep's runs, one box per size (size sweeps) or condition, beside
    the thesis's means; for a wander sweep, whose task never completes, its detection rates and
    latencies instead. Returns what was drawn, in words."""
    from swarm_env.train.plots import completion_groups, detection_groups, draw, draw_detection

    if preset.scenario == "Wander-v0":
        groups = detection_groups(runs) if "faults_active" in runs else []
        if not groups:
            raise ConfigError("plot", str(path), f"a sweep with something to plot: {name}'s wander runs never "
                              "complete and have no faults, so there is neither a time nor a detection")
        false, hours = int(runs["false_announcements"].sum()), float(runs["healthy_robot_hours"].sum())
        draw_detection(groups, f"{name}: faults announced, and how fast ({false} false announcements in "
                       f"{hours:.0f} healthy robot-hours)", path)
        return f"detection plot of {len(groups)} conditions: {path}"
    table = THESIS_TABLES.get(name)
    groups = completion_groups(runs, table, THESIS_CONDITIONS.get(name), SCENARIOS[preset.scenario].task)
    where = f" (Table {table})" if table else ""
    draw(groups, f"{name}: completion time, ours beside the thesis's means{where}",
         "robots" if table else "condition", path)
    return f"box plots of {len(groups)} groups: {path}"
