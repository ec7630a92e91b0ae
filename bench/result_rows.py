"""The benchmarks' results file: one row per figure, tagged with the date, the machine and the commit."""

from __future__ import annotations

import csv
import datetime
import subprocess
from pathlib import Path
from typing import Any

from swarm_env.train.machine import machine

RESULTS = Path(__file__).with_name("results.csv")
COLUMNS = ("date", "machine", "commit", "benchmark", "side", "value", "unit", "ratio", "ratio_to", "repeats")
"""One figure a row: ``value`` in ``unit``; ``ratio`` is the median of the rounds' ratios of this side to
``ratio_to``, timed in the same rounds (empty where the figure has none)."""


def commit() -> str:
    """The checkout's commit, with ``+`` when the tree has uncommitted changes."""
    root = Path(__file__).resolve().parents[1]
    try:
        head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=root, capture_output=True, text=True,
                              check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=root,
                               capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return head + ("+" if dirty else "")


def append_rows(rows: list[dict[str, Any]], path: Path = RESULTS) -> None:
    """Append ``rows`` (each with some of ``COLUMNS``) to the results file, writing its header when new."""
    stamp = {"date": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d"), "machine": machine(),
             "commit": commit()}
    new = not path.is_file()
    with open(path, "a", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=COLUMNS, extrasaction="raise")
        if new:
            writer.writeheader()
        for row in rows:
            writer.writerow({**stamp, **row})
