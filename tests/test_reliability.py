"""Eq. 2.3's k-out-of-N reliability, and the fault injector's exponential onsets that it models."""

from __future__ import annotations

from math import comb

import numpy as np
import pytest

from swarm_env.train.reliability import THESIS_EXAMPLE, k_out_of_n, simulated_survival


def test_eq_2_3_at_its_edges_and_at_the_thesis_s_example():
    t = np.array([0.0, 400.0, 1200.0])
    assert k_out_of_n(1, 1, t, 800.0) == pytest.approx(np.exp(-t / 800.0))
    assert k_out_of_n(3, 3, t, 800.0) == pytest.approx(np.exp(-3 * t / 800.0)), "all must survive"
    assert k_out_of_n(0, 5, t, 800.0) == pytest.approx(1.0), "none needed: always up"
    p = np.exp(-600.0 / 800.0)
    expected = sum(comb(20, i) * p**i * (1 - p) ** (20 - i) for i in range(10, 21))
    assert k_out_of_n(10, 20, np.array([600.0]), 800.0)[0] == pytest.approx(expected)
    curve = k_out_of_n(THESIS_EXAMPLE["k"], THESIS_EXAMPLE["n"], np.linspace(0, 1800, 50), THESIS_EXAMPLE["mtbf"])
    assert np.all(np.diff(curve) <= 1e-12) and curve[0] == pytest.approx(1.0) and curve[-1] < 0.05


def test_the_injector_s_exponential_onsets_follow_eq_2_3():
    t = np.linspace(0.0, 1800.0, 19)
    episodes = 4000
    simulated = simulated_survival(10, 20, t, 800.0, episodes=episodes, seed=3)
    model = k_out_of_n(10, 20, t, 800.0)
    sigma = np.sqrt(model * (1.0 - model) / episodes)
    assert np.all(np.abs(simulated - model) <= 4.0 * sigma + 1e-9)
    assert np.array_equal(simulated, simulated_survival(10, 20, t, 800.0, episodes=episodes, seed=3))
