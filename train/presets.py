"""The thesis's sweeps (chapters 4 and 6), 10 runs per swarm size."""

from __future__ import annotations

from train.experiment import Experiment

SEEDS = tuple(range(10))

PRESETS: dict[str, Experiment] = {
    "chapter4": Experiment(
        name="chapter4",
        scenario="Foraging-v0",
        sizes=(1, 6, 7, 10, 14, 15, 16, 20),
        seeds=SEEDS,
    ),
    "chapter6": Experiment(
        name="chapter6",
        scenario="Transport-v0",
        sizes=(4, 6, 8, 10, 12, 14, 16, 20),
        seeds=SEEDS,
        conditions={"no_faults": {"max_time": 7200.0}},
    ),
}
"""Chapter 4: foraging in the 1.5 m arena (Tables 4.1-4.2). Chapter 6: pairwise
transport in the 5 m arena (Tables 6.1-6.2), capped at 2 h because the thesis's
4-robot runs took 4,314 s on average."""

THESIS_TABLES = {"chapter4": "4.1", "chapter6": "6.1"}
"""The thesis's per-robot mean table for each preset."""
