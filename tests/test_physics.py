"""The physics' batch reads and writes, and the contact impulses behind the battery's load."""

from __future__ import annotations

import numpy as np
import pytest

import swarm_env
from swarm_env import compiled
from swarm_env.config import ScenarioConfig
from swarm_env.physics import batch_io
from swarm_env.simulator import Simulator


def test_the_compiled_motion_write_fills_the_buffer_as_numpy_does(monkeypatch):
    sim = Simulator(ScenarioConfig(n_robots=5, task="wander", starts=None, arena_size=1.0))
    sim.reset(0)
    world, rng = sim.world, np.random.default_rng(10)
    velocity, spin = rng.normal(0.0, 0.1, 5) + 1j * rng.normal(0.0, 0.1, 5), rng.normal(0.0, 1.0, 5)
    buffers = []
    for enabled in (True, False):
        monkeypatch.setattr(compiled, "ENABLED", enabled)
        world.table._motion[:] = np.nan
        world.table.write_motion(world.control_rows, velocity, spin)
        buffers.append(world.table._motion.copy())
    assert not np.isnan(buffers[1]).any() and np.array_equal(buffers[0], buffers[1])


def test_the_compiled_impulse_sums_equal_the_numpy_reference():
    rng = np.random.default_rng(0)
    tracked = rng.choice(np.arange(1000, 2000), 40, replace=False)
    order = np.argsort(tracked, kind="stable")
    ids = rng.choice(np.concatenate((tracked, [0, 5, 2500])), (300, 2))
    impulses = rng.normal(0.0, 0.01, (300, 2))
    args = (ids, impulses, tracked[order], order, 40)
    reference = batch_io.impulse_sums_numpy(*args)
    assert (reference > 0).sum() > 30
    assert np.array_equal(batch_io._impulse_sums_compiled(*args), reference)


def test_the_compiled_contact_loads_equal_the_impulse_sums_divided_as_numpy_divides(monkeypatch):
    """Robots driven into the walls, the cylinders and each other in the foraging arena: the load
    fractions the battery reads, from the one-call kernel and from the numpy path."""
    sim = Simulator(swarm_env.scenario_config("Foraging-v0", n_robots=12))
    sim.reset(0)
    world = sim.world
    touched = 0
    for _ in range(250):
        sim.step(np.ones((12, 2)))
        loads = []
        for enabled in (True, False):
            monkeypatch.setattr(compiled, "ENABLED", enabled)
            loads.append(world.contact_load(0.032, 0.25))
        assert np.array_equal(*loads)
        assert np.array_equal(loads[1], world.contact_force(0.032) / 0.25)
        touched = max(touched, int(np.count_nonzero(loads[0])))
    assert touched >= 4


def test_the_native_batch_calls_read_and_write_what_pymunks_public_functions_do(monkeypatch):
    """Two copies of one run, one through :class:`batch_io._SpaceCall`'s prebuilt C calls and one through
    ``pymunk.batch``'s public functions: the same body states, contacts and motion buffers, step by step."""
    if not batch_io._NATIVE:
        pytest.skip("this pymunk does not expose what the native calls need")
    runs = []
    for native in (True, False):
        monkeypatch.setattr(batch_io, "_NATIVE", native)
        sim = Simulator(swarm_env.scenario_config("Foraging-v0", n_robots=12))
        sim.reset(3)
        actions = np.random.default_rng(3).uniform(-1.0, 1.0, (12, 2))
        trace = []
        for _ in range(200):
            sim.step(actions)
            table = sim.world.table
            trace += [table.state.copy(), table.contact_impulses(), table._motion.copy()]
        runs.append(trace)
    assert all(a.tobytes() == b.tobytes() for a, b in zip(*runs, strict=True))
    assert max(np.count_nonzero(impulses) for impulses in runs[0][1::3]) >= 2
