"""Our results beside the thesis's tables.

For each swarm size: how many runs completed, the median and IQR of the
completion time, the mean completion time next to the thesis's mean, and
distance, energy and power per robot next to the thesis's.
"""

from __future__ import annotations

from importlib import resources

import pandas as pd


def thesis_summary() -> pd.DataFrame:
    """The thesis's chapter mean tables (summary.csv of the thesis data)."""
    with resources.files("train").joinpath("data/thesis_summary.csv").open() as f:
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


def markdown(frame: pd.DataFrame) -> str:
    """A frame as a Markdown table (no extra dependency)."""
    header = "| " + " | ".join(frame.columns) + " |"
    rule = "| " + " | ".join("---" for _ in frame.columns) + " |"
    body = ["| " + " | ".join(str(v) for v in row) + " |" for row in frame.itertuples(index=False)]
    return "\n".join([header, rule, *body])
