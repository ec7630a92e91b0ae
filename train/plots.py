"""Figures of a sweep: completion times as box plots, beside the thesis's mean times.

One box per group of runs: per swarm size for the thesis's size sweeps
(Tables 4.1 and 6.1), per condition and size for the fault presets
(Tables 5.2, 7.1-7.4, 8.2). Over each box: our mean (a blue triangle) and
the thesis's mean (a red diamond); under it, how many of the group's runs
hit the time cap. Capped runs count at the cap in the box, as they do in the
tables' medians and means. The thesis gives means only, so a diamond far
outside a box is a disagreement worth reading about in docs/tasks.md or
docs/faults.md, not a plotting error.

A wander sweep, whose task never completes (the ``detection`` and
``diagnosis`` presets), is drawn as a detection figure instead: per condition,
the share of active faults announced, against lines at 95 % and 99 %,
and the spread of onset-to-shutdown latencies.

matplotlib is an optional extra (``pip install 'swarm-env[plots]'``);
:func:`completion_groups` and :func:`detection_groups` need only pandas, so
the data behind a figure can be checked without it. Figures are built with
matplotlib's ``Figure`` directly, not pyplot, so drawing one leaves the
caller's matplotlib backend and open figures alone.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from swarm_env.errors import ConfigError
from swarm_env.train.report import run_latencies, thesis_row, thesis_summary

FORMATS = (".png", ".svg", ".pdf")
"""File types a figure can be written as (matplotlib picks the format from the suffix)."""


@dataclass(frozen=True)
class Group:
    """One box: a label, our runs' completion times (capped runs at the cap), how many hit the cap,
    and the thesis's mean for the same condition and size (NaN where it has none)."""

    label: str
    times: np.ndarray
    capped: int
    thesis_mean: float


def completion_groups(
    runs: pd.DataFrame,
    table: str | None,
    conditions: dict[str, tuple[str, int]] | None,
    task: str,
) -> list[Group]:
    """The boxes of a figure: by swarm size, or by condition in the order of ``conditions``, then size.

    ``table`` names a thesis size-sweep table (``"4.1"``, ``"6.1"``): one box per swarm size of the
    healthy runs. Otherwise one box per condition and size, beside the thesis's mean where
    ``conditions`` maps the condition to its thesis condition and number of faulty robots
    (``swarm_env.train.presets.THESIS_CONDITIONS``; ``None`` for a sweep the thesis did not run, whose
    conditions then keep the order the runs list them in).
    """
    thesis = thesis_summary()
    groups = []
    if table is not None:
        means = thesis[(thesis["table"] == table) & (thesis["condition"] == "no_faults")].set_index("robots")
        for n, group in runs[runs["condition"] == "no_faults"].groupby("n_robots"):
            groups.append(_group(f"{int(n)}", group, float(means["sim_time_s"].get(n, np.nan))))
        return groups
    conditions = conditions or {}
    sizes = runs["n_robots"].nunique()
    order = {condition: k for k, condition in enumerate(dict.fromkeys([*conditions, *runs["condition"].unique()]))}
    for (_, condition, n), group in runs.assign(order=runs["condition"].map(order)).groupby(
        ["order", "condition", "n_robots"]
    ):
        reference = None
        if condition in conditions:
            thesis_condition, faulty = conditions[condition]
            reference = thesis_row(thesis, task, thesis_condition, int(n), faulty)
        label = condition.replace("_", " ") + (f"\n{int(n)} robots" if sizes > 1 else "")
        groups.append(_group(label, group, float(reference["sim_time_s"]) if reference is not None else np.nan))
    return groups


def _group(label: str, runs: pd.DataFrame, thesis_mean: float) -> Group:
    return Group(label, runs["time_s"].to_numpy(dtype=float), int((~runs["completed"]).sum()), thesis_mean)


def check_path(path: Path) -> Path:
    """Refuse a figure path matplotlib cannot write, before any work is done."""
    if path.suffix.lower() not in FORMATS:
        raise ConfigError("plot", str(path), f"a file ending in one of {', '.join(FORMATS)}")
    if not path.parent.is_dir():
        raise ConfigError("plot", str(path), "a file in an existing folder")
    return path


@dataclass(frozen=True)
class Detection:
    """One condition of a detection sweep: faults announced of those active, and each announced
    fault's latency from onset to shutdown, seconds."""

    label: str
    detected: int
    active: int
    latencies: list[float]


def detection_groups(runs: pd.DataFrame) -> list[Detection]:
    """One entry per condition with active faults, in the order the runs list them."""
    groups = []
    for condition, group in runs.groupby("condition", sort=False):
        active = int(group["faults_active"].sum())
        if active:
            groups.append(Detection(condition.replace("_", " "), int(group["faults_detected"].sum()), active,
                                    run_latencies(group["shutdown_latency_s"])))
    return groups


def new_figure(width: float) -> Any:
    """A matplotlib ``Figure`` (``Any``: matplotlib is optional), or a clear error without the [plots] extra."""
    try:
        from matplotlib.figure import Figure
    except ImportError as error:
        raise ImportError("plots need matplotlib: pip install 'swarm-env[plots]'") from error
    return Figure(figsize=(width, 4.5), layout="constrained")


def draw_detection(groups: list[Detection], title: str, path: Path) -> None:
    """Write a detection sweep's rates and latencies to ``path``."""
    check_path(path)
    figure = new_figure(max(8.0, 1.1 * len(groups) + 3.0))
    rates, delays = figure.subplots(1, 2)
    positions = np.arange(1, len(groups) + 1)
    labels = [g.label for g in groups]
    rates.bar(positions, [g.detected / g.active for g in groups], color="tab:blue")
    for x, g in zip(positions, groups, strict=True):
        rates.annotate(f"{g.detected}/{g.active}", (x, g.detected / g.active), xytext=(0, 3),
                       textcoords="offset points", ha="center", fontsize=7)
    for mark, style in ((0.95, "--"), (0.99, ":")):
        rates.axhline(mark, color="tab:red", linestyle=style, linewidth=1, label=f"{mark:.0%}")
    rates.set_ylim(0.0, 1.08)
    rates.set_xticks(positions, labels, fontsize=8, rotation=45, ha="right")
    rates.set_ylabel("faults announced / active")
    rates.legend(loc="lower right", fontsize=8)
    timed = [(x, g.latencies) for x, g in zip(positions, groups, strict=True) if g.latencies]
    if timed:
        delays.boxplot([t for _, t in timed], positions=[x for x, _ in timed], widths=0.6)
    delays.set_xticks(positions, labels, fontsize=8, rotation=45, ha="right")
    delays.set_xlim(0.5, len(groups) + 0.5)
    delays.set_ylabel("onset to shutdown, s")
    figure.suptitle(title)
    figure.savefig(path)


def draw(groups: list[Group], title: str, xlabel: str, path: Path) -> None:
    """Write the box plots of ``groups`` to ``path`` (PNG, SVG or PDF, from the suffix)."""
    check_path(path)
    figure = new_figure(max(6.0, 0.9 * len(groups) + 2.0))
    axes = figure.subplots()
    positions = np.arange(1, len(groups) + 1)
    axes.boxplot([g.times for g in groups], positions=positions, widths=0.6, showfliers=True)
    axes.plot(positions, [g.times.mean() for g in groups], "^", color="tab:blue", label="our mean")
    axes.plot(positions, [g.thesis_mean for g in groups], "D", color="tab:red", label="thesis mean")
    labels = [g.label + (f"\n{g.capped}/{len(g.times)} capped" if g.capped else "") for g in groups]
    axes.set_xticks(positions, labels, fontsize=8)
    axes.set_xlabel(xlabel)
    axes.set_ylabel("completion time, s")
    axes.set_title(title)
    axes.legend(loc="upper left", fontsize=8)
    figure.savefig(path)


def draw_latencies(latencies: dict[str, list[float]], title: str, path: Path) -> None:
    """Histograms of each condition's onset-to-shutdown latencies on log-spaced bins (they run from a
    fraction of a second, with a robot in range at onset, to minutes, before one comes by)."""
    check_path(path)
    figure = new_figure(8.0)
    axes = figure.subplots()
    values = [v for group in latencies.values() for v in group if v > 0]
    bins = np.logspace(np.log10(min(values)), np.log10(max(values)), 30) if values else 10
    for label, group in latencies.items():
        positive = [v for v in group if v > 0]
        if positive:
            axes.hist(positive, bins=bins, histtype="step", linewidth=1.5, label=f"{label} ({len(positive)})")
    axes.set_xscale("log")
    axes.set_xlabel("fault onset to shutdown, s")
    axes.set_ylabel("faults")
    axes.set_title(title)
    axes.legend(loc="upper right", fontsize=8)
    figure.savefig(path)
