"""The battery model: idle and moving power, and a battery that runs flat."""

from __future__ import annotations

import numpy as np
import pytest

from swarm_env.config import EnergyConfig
from swarm_env.simulator import Simulator


def test_idle_and_wandering_power_match_table_8_1(quiet):
    sim = Simulator(quiet([(0.4, 0.4, 0.0), (1.0, 1.0, 0.0)]))
    sim.reset(seed=0)
    sim.step(np.array([[0.0, 0.0], [0.5, 0.5]]))
    idle, moving = sim.power
    capacity = EnergyConfig().capacity_wh
    assert capacity / idle == pytest.approx(3.67, abs=0.01)
    assert capacity / moving == pytest.approx(3.16, abs=0.01)


def test_pushing_a_wall_draws_more_power(quiet):
    sim = Simulator(quiet([(1.5 - 0.0376, 0.75, 0.0), (0.5, 0.75, np.pi)]))
    sim.reset(seed=0)
    for _ in range(10):
        sim.step(np.ones((2, 2)))
    assert sim.power[0] > sim.power[1] + 0.5


def test_battery_runs_flat_and_robot_stops(quiet):
    tiny = EnergyConfig(capacity_wh=0.002)
    sim = Simulator(quiet([(0.4, 0.75, 0.0), (1.0, 0.75, 0.0)], energy=tiny))
    sim.reset(seed=0)
    terminated = np.zeros(2, dtype=bool)
    for _ in range(200):
        _, _, terminated, _ = sim.step(np.full((2, 2), 0.5))
        if terminated.all():
            break
    assert terminated.all()
    assert (sim.battery == 0.0).all()
    assert sim.energy_used == pytest.approx(np.full(2, 0.002 * 3600))
    for _ in range(5):
        sim.step(np.full((2, 2), 0.5))
    pos = sim.world.robot_pos.copy()
    sent = sim.radio.sent.copy()
    for _ in range(20):
        sim.step(np.full((2, 2), 0.5))
    assert np.allclose(sim.world.robot_pos, pos, atol=1e-6), "a flat robot must not drive"
    assert np.array_equal(sim.radio.sent, sent), "a flat robot must not transmit"


@pytest.mark.parametrize("hold, pushed", [(0.2, True), (1.0, False)])
def test_a_robot_with_a_flat_battery_yields_to_its_unpowered_hold(quiet, hold, pushed):
    """A flat robot's motors lose their hold, as a shut-down robot's do: with the default detent
    (robot.unpowered_hold = 0.2) a healthy robot pushes it at nearly full speed; braking with its
    full motor force, it is barely moved."""
    from swarm_env.config import RobotConfig

    sim = Simulator(quiet([(0.6, 0.75, 0.0), (0.5, 0.75, 0.0)], robot=RobotConfig(unpowered_hold=hold)))
    sim.reset(seed=0)
    sim.battery[0] = 0.5
    start = sim.world.robot_pos[0].copy()
    for _ in range(80):
        sim.step(np.array([[0.0, 0.0], [1.0, 1.0]]))
    assert not np.isnan(sim.flat_at[0]) and np.isnan(sim.flat_at[1])
    assert bool(sim.world.robot_pos[0, 0] - start[0] > 0.45) == pushed
