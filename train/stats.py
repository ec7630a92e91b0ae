"""The statistics the reports share: percentile bootstrap intervals and Cliff's delta.

Each bootstrap draws from a generator it is handed, seeded by its caller, so a report built twice from
the same results files gives the same intervals.
"""

from __future__ import annotations

import numpy as np

BOOTSTRAP = 2000
"""Resamples per interval."""


def bootstrap_ci(values: np.ndarray, rng: np.random.Generator, level: float = 0.95) -> tuple[float, float]:
    """The percentile bootstrap interval of the median."""
    values = np.asarray(values, dtype=float)
    medians = np.median(rng.choice(values, size=(BOOTSTRAP, len(values)), replace=True), axis=1)
    return _interval(medians, level)


def ratio_ci(slow: np.ndarray, fast: np.ndarray, rng: np.random.Generator, level: float = 0.95) -> tuple[float, float]:
    """The percentile bootstrap interval of ``mean(slow) / mean(fast)``, each side resampled on its own."""
    slow, fast = np.asarray(slow, dtype=float), np.asarray(fast, dtype=float)
    top = rng.choice(slow, size=(BOOTSTRAP, len(slow)), replace=True).mean(axis=1)
    bottom = rng.choice(fast, size=(BOOTSTRAP, len(fast)), replace=True).mean(axis=1)
    return _interval(top / bottom, level)


def cliffs_delta(first: np.ndarray, second: np.ndarray) -> float:
    """P(first > second) - P(first < second) over all pairs of values: from -1 (every first value is
    smaller) to 1 (every one is larger)."""
    diff = np.subtract.outer(np.asarray(first, dtype=float), np.asarray(second, dtype=float))
    return float((np.sign(diff)).mean())


def _interval(draws: np.ndarray, level: float) -> tuple[float, float]:
    tail = (1.0 - level) / 2.0
    low, high = np.quantile(draws, [tail, 1.0 - tail])
    return float(low), float(high)
