"""Our results beside the thesis's tables.

For each swarm size (and, for the fault presets, each condition): how many
runs completed, the median and IQR of the completion time, the mean
completion time next to the thesis's mean, and distance, energy and power
per robot next to the thesis's. For the detector: detection rates, false
announcements per healthy robot-hour, latency spreads, and the confusion
matrix of diagnosed against true devices. For the thesis's orderings (a
condition that took longer than another in its tables), our ratio of mean
times beside the thesis's, and a one-sided Mann-Whitney test of whether our
runs of the slower condition take longer: with transport times spread over
a factor of three within a condition, ten runs each cannot tell small
differences apart. Where the thesis found two conditions about as fast as
each other, the test is two-sided and the claim holds when it finds no
difference (which, with ten runs, is weak evidence of sameness).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from importlib import resources
from typing import NamedTuple

import numpy as np
import pandas as pd
from scipy.stats import mannwhitneyu

from swarm_env.train.stats import cliffs_delta, ratio_ci

Side = tuple[str, str, int]
"""One side of an ordering: (experiment, condition, swarm size)."""
SIGNIFICANCE = 0.05


class Ordering(NamedTuple):
    """A thesis claim about two conditions: ``slower`` takes longer than ``faster``, or, when
    ``similar``, the two take about as long."""

    claim: str
    faster: Side
    slower: Side
    similar: bool = False


def thesis_summary() -> pd.DataFrame:
    """The thesis's chapter mean tables (summary.csv of the thesis data)."""
    with resources.files("swarm_env.train").joinpath("data/thesis_summary.csv").open() as f:
        return pd.read_csv(f)


def _iqr(values: pd.Series) -> str:
    q1, q3 = values.quantile([0.25, 0.75])
    return f"{q1:.1f}-{q3:.1f}"


def compare(runs: pd.DataFrame, table: str, condition: str = "no_faults") -> pd.DataFrame:
    """One row per swarm size: our figures and the thesis's (per-robot table ``table``)."""
    ours = runs[runs["condition"] == condition]
    thesis = thesis_summary()
    thesis = thesis[(thesis["table"] == table) & (thesis["condition"] == condition)].set_index("robots")
    rows = []
    for n, group in ours.groupby("n_robots"):
        done = group[group["completed"]]
        row = {
            "robots": int(n),
            "completed": f"{len(done)}/{len(group)}",
            "time median s": round(float(group["time_s"].median()), 1),
            "time IQR s": _iqr(group["time_s"]),
            "time mean s": round(float(group["time_s"].mean()), 1),
            "thesis time s": thesis["sim_time_s"].get(n, float("nan")),
            "distance/robot m": round(float(group["distance_per_robot_m"].mean()), 2),
            "GPS distance/robot m": round(float(group["gps_distance_per_robot_m"].mean()), 2),
            "thesis distance m": thesis["distance_m"].get(n, float("nan")),
            "energy/robot J": round(float(group["energy_per_robot_j"].mean()), 1),
            "thesis energy J": thesis["energy_j"].get(n, float("nan")),
            "power/robot W": round(float(group["power_per_robot_w"].mean()), 2),
        }
        rows.append(row)
    return pd.DataFrame(rows)


REGRESSION_PAIRS = (("time_s", "distance_per_robot_m"), ("time_s", "energy_per_robot_j"),
                    ("distance_per_robot_m", "energy_per_robot_j"))
"""The thesis's three panels per row of figures 4.4, 5.4, 6.7 and 7.3: time against distance, time against
energy, distance against energy (per robot, over the completed runs)."""


def regressions(runs: pd.DataFrame, figure: str, groups: tuple[tuple[str, int], ...]) -> pd.DataFrame:
    """Least-squares lines through the completed runs of each (condition, size) group, one row per panel of
    the thesis's ``figure``: slope, intercept and R^2 (1 - residual over total sum of squares)."""
    rows = []
    for condition, n in groups:
        done = runs[(runs["condition"] == condition) & (runs["n_robots"] == n) & runs["completed"]]
        for x_name, y_name in REGRESSION_PAIRS:
            x, y = done[x_name].to_numpy(dtype=float), done[y_name].to_numpy(dtype=float)
            row = {"figure": figure, "condition": condition, "robots": n, "x": x_name, "y": y_name,
                   "runs": len(x), "slope": np.nan, "intercept": np.nan, "R^2": np.nan}
            if len(x) >= 3 and np.ptp(x) > 0:
                slope, intercept = np.polyfit(x, y, 1)
                residual = float(((y - (slope * x + intercept)) ** 2).sum())
                total = float(((y - y.mean()) ** 2).sum())
                row.update(slope=round(float(slope), 4), intercept=round(float(intercept), 2),
                           **{"R^2": round(1.0 - residual / total, 3) if total > 0 else np.nan})
            rows.append(row)
    return pd.DataFrame(rows)


def markdown(frame: pd.DataFrame) -> str:
    """A frame as a Markdown table (no extra dependency)."""
    header = "| " + " | ".join(frame.columns) + " |"
    rule = "| " + " | ".join("---" for _ in frame.columns) + " |"
    body = ["| " + " | ".join(str(v) for v in row) + " |" for row in frame.itertuples(index=False)]
    return "\n".join([header, rule, *body])


def thesis_row(thesis: pd.DataFrame, task: str, condition: str, robots: int, faulty: int) -> pd.Series | None:
    match = thesis[
        (thesis["task"] == task)
        & (thesis["condition"] == condition)
        & (thesis["robots"] == robots)
        & (thesis["faulty_robots"] == faulty)
        & (thesis["scope"] == "per_robot")
    ]
    return match.iloc[0] if len(match) else None


def run_latencies(series: pd.Series) -> list[float]:
    """All runs' latencies, without the missing ones (a stage that never came: no shutdown, say, or a run
    with no detector, whose row has no latencies at all)."""
    values = [v for run in series if isinstance(run, list | np.ndarray) for v in run if v is not None]
    return [float(v) for v in values if not np.isnan(v)]


def _spread(values: list[float]) -> str:
    """min / median / p95 / max of latencies, seconds."""
    if not values:
        return "-"
    q = np.quantile(values, [0.0, 0.5, 0.95, 1.0])
    return " / ".join(f"{v:.2f}" for v in q)


def compare_faults(runs: pd.DataFrame, conditions: dict[str, tuple[str, int]], task: str) -> pd.DataFrame:
    """One row per (condition, swarm size): task metrics beside the thesis's, and detection figures."""
    thesis = thesis_summary()
    rows = []
    for (condition, n), group in runs.groupby(["condition", "n_robots"], sort=False):
        thesis_condition, faulty = conditions[condition]
        reference = thesis_row(thesis, task, thesis_condition, int(n), faulty)
        has_detector = "faults_active" in group
        rows.append({
            "condition": condition,
            "robots": int(n),
            "completed": f"{int(group['completed'].sum())}/{len(group)}",
            "time median s": round(float(group["time_s"].median()), 1),
            "time IQR s": _iqr(group["time_s"]),
            "time mean s": round(float(group["time_s"].mean()), 1),
            "thesis time s": reference["sim_time_s"] if reference is not None else float("nan"),
            "distance/robot m": round(float(group["distance_per_robot_m"].mean()), 2),
            "GPS distance/robot m": round(float(group["gps_distance_per_robot_m"].mean()), 2),
            "thesis distance m": reference["distance_m"] if reference is not None else float("nan"),
            "energy/robot J": round(float(group["energy_per_robot_j"].mean()), 1),
            "thesis energy J": reference["energy_j"] if reference is not None else float("nan"),
            "detected": f"{int(group['faults_detected'].sum())}/{int(group['faults_active'].sum())}"
            if has_detector else "-",
            "false": int(group["false_announcements"].sum()) if has_detector else 0,
            "relayed packets/run": _per_run(group, "relayed_packets"),
            "partners via relay": _total(group, "relayed_help_answered"),
        })
    return pd.DataFrame(rows)


def _recorded(group: pd.DataFrame, column: str) -> bool:
    """Whether every run of the group has ``column`` (runs stored before it existed do not)."""
    return column in group and not group[column].isna().any()


def _per_run(group: pd.DataFrame, column: str) -> float | str:
    return round(float(group[column].mean()), 1) if _recorded(group, column) else "-"


def _total(group: pd.DataFrame, column: str) -> int | str:
    return int(group[column].sum()) if _recorded(group, column) else "-"


def _met(group: pd.DataFrame) -> str:
    """How many active faults had a healthy robot in radio range ('-' for runs stored before it was recorded)."""
    if not _recorded(group, "faults_met"):
        return "-"
    return f"{int(group['faults_met'].sum())}/{int(group['faults_active'].sum())}"


def detection_table(runs: pd.DataFrame) -> pd.DataFrame:
    """Per condition: detection rate, false announcements per healthy robot-hour, latency spreads, and how
    many of the push jobs that ended left their robot at a wall."""
    rows = []
    for condition, group in runs.groupby("condition", sort=False):
        active = int(group["faults_active"].sum())
        detected = int(group["faults_detected"].sum())
        hours = float(group["healthy_robot_hours"].sum())
        false = int(group["false_announcements"].sum())
        rows.append({
            "condition": condition,
            "runs": len(group),
            "detected": f"{detected}/{active}",
            "rate": round(detected / active, 3) if active else float("nan"),
            "met a healthy robot": _met(group),
            "diagnosed right": int(group["diagnoses_correct"].sum()),
            "false": false,
            "healthy robot-h": round(hours, 1),
            "false per robot-h": round(false / hours, 4) if hours else float("nan"),
            "onset->suspicion s (min/med/p95/max)": _spread(run_latencies(group["suspicion_latency_s"])),
            "onset->shutdown s": _spread(run_latencies(group["shutdown_latency_s"])),
            "suspicion->shutdown s": _spread(run_latencies(group["suspicion_to_shutdown_s"])),
            "pushes ended at a wall": f"{_total(group, 'pushes_to_wall')}/{_total(group, 'pushes_ended')}"
            if _recorded(group, "pushes_ended") else "-",
        })
    return pd.DataFrame(rows)


def _why_missed(suspicion_s: float, met_s: float, meetings_recorded: bool) -> str:
    if not pd.isna(suspicion_s):
        return "in a suspicion, not confirmed"
    if not meetings_recorded:
        return "not suspected (meetings not recorded)"
    return "never met a healthy robot" if pd.isna(met_s) else "met, never suspected"


def _healthy_accusers(robots: pd.DataFrame, runs: pd.DataFrame, missed: pd.DataFrame) -> list[int | str]:
    """For each missed fault, how many distinct robots, healthy at the time, suspected it after its
    onset (from the run's event log; '-' where none was stored). A suspicion needs a second accuser
    whose doubt reaches the first (by meeting, or under the relayed rule through robots that trust
    both), so one accuser alone cannot convict."""
    if "events" not in runs:
        return ["-"] * len(missed)
    logs = runs.set_index("key")["events"]
    onsets = robots.groupby("key")[["robot", "fault_onset_s"]].apply(
        lambda group: dict(zip(group["robot"], group["fault_onset_s"], strict=True))
    )
    counts: list[int | str] = []
    for key, robot, onset in zip(missed["key"], missed["robot"], missed["fault_onset_s"], strict=True):
        log = logs.get(key)
        if not isinstance(log, str):
            counts.append("-")
            continue
        fault_at = onsets[key]
        accusers = {
            e["by"] for e in json.loads(log)
            if e["kind"] == "suspicion" and e["robot"] == robot and e["time"] >= onset
            and not fault_at.get(e["by"], float("nan")) <= e["time"]
        }
        counts.append(len(accusers))
    return counts


def misses(robots: pd.DataFrame, runs: pd.DataFrame) -> pd.DataFrame:
    """Every active fault the swarm did not announce, with why it may have escaped: whether a healthy
    robot ever came within radio range after onset, whether anyone suspected it (and how many healthy
    robots did), and how long the run went on after its onset."""
    active = robots[robots["fault_onset_s"].notna() & robots["announced_s"].isna()]
    if not len(active):
        return pd.DataFrame()
    by_key = runs.set_index("key")
    end = active["key"].map(by_key["time_s"])
    recorded = (
        active["key"].map(by_key["faults_met"].notna()) if "faults_met" in by_key
        else pd.Series(False, index=active.index)
    )
    met = active["met_healthy_s"] if "met_healthy_s" in active else pd.Series(float("nan"), index=active.index)
    reason = [_why_missed(*row) for row in zip(active["first_suspicion_s"], met, recorded, strict=True)]
    return pd.DataFrame({
        "condition": active["condition"].to_numpy(),
        "seed": active["seed"].to_numpy(),
        "robot": active["robot"].to_numpy(),
        "fault": (active["fault_device"] + ":" + active["fault_mode"]).to_numpy(),
        "onset s": active["fault_onset_s"].round(1).to_numpy(),
        "run left s": (end - active["fault_onset_s"]).round(1).to_numpy(),
        "met healthy s": met.round(1).to_numpy(),
        "first suspicion s": active["first_suspicion_s"].round(1).to_numpy(),
        "healthy accusers": _healthy_accusers(robots, runs, active),
        "why missed": reason,
    })


def confusion(
    robots: pd.DataFrame, devices: tuple[str, ...] = ("gps", "compass", "motors")
) -> tuple[pd.DataFrame, float]:
    """Confusion matrix of true faulty device against diagnosis (``missed``: not detected), and macro-F1."""
    faulty = robots[robots["fault_device"].isin(devices) & robots["fault_onset_s"].notna()]
    diagnosis = faulty["diagnosis"].where(faulty["diagnosis"] != "", "missed")
    columns = [*devices, "radio", "missed"]
    matrix = pd.crosstab(faulty["fault_device"], diagnosis).reindex(index=list(devices), columns=columns, fill_value=0)
    scores = []
    for device in devices:
        tp = matrix.loc[device, device]
        precision = tp / matrix[device].sum() if matrix[device].sum() else 0.0
        recall = tp / matrix.loc[device].sum() if matrix.loc[device].sum() else 0.0
        scores.append(2 * precision * recall / (precision + recall) if precision + recall else 0.0)
    return matrix.rename_axis(index="true device", columns="diagnosis"), float(np.mean(scores))


def diagnosis_by_condition(
    robots: pd.DataFrame, devices: tuple[str, ...] = ("gps", "compass", "motors")
) -> pd.DataFrame:
    """Per condition and true device, how many active faults each diagnosis named (``missed``: not
    detected): the confusion matrix split by the fault's size, for faults near the detectability floor."""
    faulty = robots[robots["fault_device"].isin(devices) & robots["fault_onset_s"].notna()]
    diagnosis = faulty["diagnosis"].where(faulty["diagnosis"] != "", "missed")
    columns = [*devices, "radio", "missed"]
    matrix = pd.crosstab([faulty["condition"], faulty["fault_device"]], diagnosis)
    return matrix.reindex(columns=columns, fill_value=0).rename_axis(columns="diagnosis")


def orderings(
    claims: list[Ordering],
    runs_of: Callable[[str], pd.DataFrame],
    thesis_conditions: dict[str, dict[str, tuple[str, int]]],
    task: str,
) -> pd.DataFrame:
    """One row per thesis ordering: mean-time ratios slower / faster, ours and the thesis's, a percentile
    bootstrap 95 % interval of ours (seeded, so a report rebuilt from the same runs gives the same one),
    our median ratio, Cliff's delta of the slower side's times against the faster's (the effect size),
    and a Mann-Whitney p.

    ``runs_of(experiment)`` gives an experiment's runs (an empty frame when none are on disk). A
    "slower" claim holds when our ratio is above 1 with a one-sided p < ``SIGNIFICANCE``; a "similar"
    claim holds when the two-sided p is at least ``SIGNIFICANCE``.
    """
    thesis = thesis_summary()
    rows = []
    for claim, faster, slower, similar in claims:
        times, references = [], []
        for experiment, condition, n in (faster, slower):
            runs = runs_of(experiment)
            if len(runs):
                runs = runs[(runs["condition"] == condition) & (runs["n_robots"] == n)]
            times.append(runs["time_s"].to_numpy(dtype=float) if len(runs) else np.zeros(0))
            thesis_condition, faulty = thesis_conditions[experiment][condition]
            reference = thesis_row(thesis, task, thesis_condition, n, faulty)
            references.append(float(reference["sim_time_s"]) if reference is not None else float("nan"))
        fast, slow = times
        if not (len(fast) and len(slow)):
            continue
        ratio = slow.mean() / fast.mean()
        low, high = ratio_ci(slow, fast, np.random.default_rng(0))
        if similar:
            p = float(mannwhitneyu(slow, fast, alternative="two-sided").pvalue)
            verdict = "yes" if p >= SIGNIFICANCE else "no"
        else:
            p = float(mannwhitneyu(slow, fast, alternative="greater").pvalue)
            verdict = "yes" if ratio > 1.0 and p < SIGNIFICANCE else ("no" if ratio <= 1.0 else "not significant")
        rows.append({
            "thesis ordering": claim,
            "runs": f"{len(fast)} / {len(slow)}",
            "thesis ratio": round(references[1] / references[0], 2),
            "our mean ratio": round(float(ratio), 2),
            "95 % CI": f"{low:.2f}-{high:.2f}",
            "our median ratio": round(float(np.median(slow) / np.median(fast)), 2),
            "Cliff's delta": round(cliffs_delta(slow, fast), 2),
            "test": "two-sided (similar)" if similar else "one-sided (slower)",
            "p": round(p, 3),
            "holds": verdict,
        })
    return pd.DataFrame(rows)
