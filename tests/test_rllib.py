"""RLlib trains the wander slot through PettingZoo (the [rllib] extra, which `make test` installs; under CI a
missing Ray fails here instead of skipping)."""

from __future__ import annotations

import os

import pytest

try:
    import ray
except ImportError:
    if os.environ.get("CI"):
        raise
    pytest.skip("Ray RLlib is not installed: pip install -e '.[rllib]'", allow_module_level=True)


def test_one_rllib_ppo_iteration_on_the_wander_slot():
    from swarm_env.train.rllib_wander import train

    try:
        history = train(1, seed=0, train_batch=400, max_time=8.0)
    finally:
        ray.shutdown()
    assert len(history) == 1
    assert history[0]["env_steps"] >= 400
    assert history[0]["return_mean"] == history[0]["return_mean"]
