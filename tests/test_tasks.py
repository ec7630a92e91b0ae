"""The thesis tasks with their scripted controllers: completion, time cap, and the two-robot rule."""

from __future__ import annotations

import numpy as np
import pytest

import swarm_env
from agents import messages
from agents.base import Knowledge
from agents.forager import ALIGN, APPROACH, PUSH, Forager
from swarm_env.simulator import Simulator
from train.episode import run_episode


@pytest.mark.parametrize("seed", range(5))
def test_ten_foragers_complete(seed):
    result = run_episode(swarm_env.scenario_config("Foraging-v0", n_robots=10), seed)
    assert result.run["completed"], result.run
    assert result.run["objects_delivered"] == 6
    assert len(result.run["delivery_times_s"]) == 6


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(5, 20))
def test_ten_foragers_complete_more_seeds(seed):
    assert run_episode(swarm_env.scenario_config("Foraging-v0", n_robots=10), seed).run["completed"]


def test_time_cap_is_reported_as_not_completed():
    result = run_episode(swarm_env.scenario_config("Foraging-v0", n_robots=2, max_time=5.0), 0)
    assert not result.run["completed"]
    assert result.run["outcome"] == "not completed (time cap)"
    assert result.run["time_s"] == pytest.approx(5.0, abs=0.07)


def test_metrics_rows_are_consistent():
    result = run_episode(swarm_env.scenario_config("Foraging-v0", n_robots=4, max_time=20.0), 1)
    run, robots = result.run, result.robots
    assert len(robots) == 4
    assert run["distance_swarm_m"] == pytest.approx(sum(r["distance_m"] for r in robots))
    assert run["energy_swarm_j"] == pytest.approx(sum(r["energy_j"] for r in robots))
    assert run["power_per_robot_w"] == pytest.approx(run["energy_per_robot_j"] / run["time_s"])
    assert all(r["gps_distance_m"] > 0 for r in robots)


def test_foragers_claim_the_object_they_work_on():
    config = swarm_env.scenario_config("Foraging-v0", n_robots=10)
    sim = Simulator(config)
    obs = sim.reset(0)
    forager = Forager()
    forager.reset(Knowledge.from_config(config), sim.rng)
    claims = 0
    for _ in range(400):
        command = forager.act(obs, sim.radio.inbox)
        busy = np.isin(forager.state, (APPROACH, ALIGN, PUSH))
        assert (command.payload[busy, messages.KIND] == messages.CLAIM).all()
        assert (command.payload[~busy, messages.KIND] == messages.NONE).all()
        claims += busy.sum()
        obs, *_ = sim.step(command.wheels, command.payload)
    assert claims > 0


def _push_container(n_pushers: int) -> float:
    """Distance (m) a transport container slides from 1 s to 5 s with n robots pushing it at full power.

    The first second is left out: a robot driving into the container nudges it a few millimetres on impact.
    """
    container = (2.5, 2.5)
    offsets = [0.0] if n_pushers == 1 else [-0.04, 0.04]
    starts = [(container[0] - 0.078, container[1] + dy, 0.0) for dy in offsets]
    config = swarm_env.scenario_config(
        "Transport-v0", n_robots=n_pushers, starts=tuple(starts), objects={"positions": (container,)}
    )
    sim = Simulator(config)
    sim.reset(0)
    for _ in range(round(1.0 / config.dt)):
        sim.step(np.ones((n_pushers, 2)))
    settled = sim.world.object_pos[0].copy()
    for _ in range(round(4.0 / config.dt)):
        sim.step(np.ones((n_pushers, 2)))
    return float(np.linalg.norm(sim.world.object_pos[0] - settled))


def test_a_container_needs_two_robots():
    assert _push_container(1) < 0.002, "one robot must not be able to slide a container"
    assert _push_container(2) > 0.2, "two robots must move it"


def test_controllers_refuse_a_too_small_payload():
    config = swarm_env.scenario_config("Foraging-v0", n_robots=2, radio={"payload_size": 4})
    with pytest.raises(swarm_env.ConfigError, match=r"radio\.payload_size=4"):
        run_episode(config, 0)


def test_twelve_transporters_complete():
    result = run_episode(swarm_env.scenario_config("Transport-v0", n_robots=12), 2)
    assert result.run["completed"], result.run
    assert result.run["objects_delivered"] == 8


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(10))
def test_twelve_transporters_complete_every_seed(seed):
    """Issue 3's criterion: 12 robots complete in every one of 10 seeds (592-3,155 s)."""
    assert run_episode(swarm_env.scenario_config("Transport-v0", n_robots=12), seed).run["completed"]
