"""The benchmarks' results file: one row per figure, tagged with the date, the machine and the commit."""

from __future__ import annotations

import csv
import datetime
from pathlib import Path
from typing import Any

from swarm_env.train.machine import commit, machine

RESULTS = Path(__file__).with_name("results.csv")
COLUMNS = ("date", "machine", "commit", "benchmark", "side", "value", "unit", "ratio", "ratio_to", "repeats")
"""One figure a row: ``value`` in ``unit``; ``ratio`` is the median of the rounds' ratios of this side to
``ratio_to``, timed in the same rounds (empty where the figure has none)."""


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
