"""The observation's radio summary and assembly: the compiled kernels against the numpy references."""

from __future__ import annotations

import numpy as np
import pytest

from swarm_env import compiled, observation
from swarm_env.config import RadioConfig, ScenarioConfig


@pytest.mark.parametrize("k", [0, 1, 4, 20])
def test_the_compiled_radio_summary_equals_the_numpy_reference(k):
    rng = np.random.default_rng(k)
    n, capacity = 30, 16
    valid = rng.random((n, capacity)) < 0.6
    valid[0] = False
    hops = rng.integers(0, 3, (n, capacity)) * (rng.random((n, capacity)) < 0.3)
    d_signal = rng.uniform(0.0, 0.5, (n, capacity))
    d_signal[1, :8] = 0.25
    valid[1, :8], hops[1, :8] = True, 0
    d_signal[2, [3, 9]], valid[2, [3, 9]], hops[2, [3, 9]] = np.inf, [True, False], 0
    gps, sender_gps = rng.uniform(0, 5, (n, 2)), rng.uniform(0, 5, (n, capacity, 2))
    args = (k, 0.45, gps, (valid, hops, d_signal, sender_gps))
    reference = observation.radio_summary_numpy(*args)
    assert reference.shape == (n, 3 * k)
    assert np.array_equal(observation._radio_summary_compiled(*args), reference)


def test_the_compiled_observation_assembly_equals_the_numpy_reference():
    layout = observation.ObservationLayout(ScenarioConfig(n_robots=3, radio=RadioConfig(summary_k=2)))
    rng = np.random.default_rng(3)
    n = 40
    readings = (
        rng.random((n, 8)), rng.random((n, 3)), rng.uniform(-1.5, 3.0, (n, 2)),
        np.exp(1j * rng.uniform(-np.pi, np.pi, n)), rng.uniform(-1.0, 1.0, (n, 3)),
    )
    args = (readings, rng.random(n), rng.random((n, 6)), rng.random(n) < 0.7)
    reference = observation.flat_numpy(layout, *args)
    assert reference.dtype == np.float32 and np.signbit(reference[~args[-1]]).any()
    assert np.array_equal(observation.flat(layout, *args).view(np.uint32), reference.view(np.uint32))


def test_the_one_call_observations_equal_the_summary_and_assembly_called_in_turn(monkeypatch):
    layout = observation.ObservationLayout(ScenarioConfig(n_robots=3, radio=RadioConfig(summary_k=3)))
    rng = np.random.default_rng(12)
    n, capacity = 30, 16
    valid = rng.random((n, capacity)) < 0.6
    hops = rng.integers(0, 3, (n, capacity)) * (rng.random((n, capacity)) < 0.3)
    inbox = (valid, hops, rng.uniform(0.0, 0.5, (n, capacity)), rng.uniform(0, 5, (n, capacity, 2)))
    gps, powered = rng.uniform(-1.5, 3.0, (n, 2)), rng.random(n) < 0.7
    camera_, battery_ = rng.uniform(-1.0, 1.0, (n, 3)), rng.uniform(0.0, 18_000.0, n)
    readings = (rng.random((n, 8)), rng.random((n, 3)), gps, np.exp(1j * rng.uniform(-np.pi, np.pi, n)), camera_)
    summary = observation.radio_summary_numpy(3, 0.45, gps, inbox)
    reference = observation.flat_numpy(layout, readings, battery_ / 18_000.0, summary, powered)
    for enabled in (True, False):
        monkeypatch.setattr(compiled, "ENABLED", enabled)
        obs = observation.flat_with_summary(layout, readings, battery_, 18_000.0, 0.45, inbox, powered)
        assert np.array_equal(obs.view(np.uint32), reference.view(np.uint32))
    assert (reference[:, -9:] > 0).any()
