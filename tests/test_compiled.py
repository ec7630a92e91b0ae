"""The compiled kernels equal their numpy references bit for bit, so trajectories do not depend on them."""

from __future__ import annotations

import functools

import numba
import numpy as np
import pytest

import swarm_env
from swarm_env import compiled
from swarm_env.agents import forager, perception, transporter
from swarm_env.agents.base import Knowledge
from swarm_env.errors import ConfigError
from swarm_env.simulator import Simulator
from swarm_env.train.episode import controller_for


@numba.njit
def _products(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    out = np.empty_like(a)
    for i in range(a.shape[0]):
        out[i] = compiled.cmul(a[i], b[i])
    return out


def test_the_compiled_complex_multiply_rounds_as_numpy_does():
    rng = np.random.default_rng(0)
    a = rng.normal(size=10_000) + 1j * rng.normal(size=10_000)
    b = rng.normal(size=10_000) + 1j * rng.normal(size=10_000)
    assert np.array_equal(_products(a, b), a * b)


@numba.njit
def _absolutes(z: np.ndarray) -> np.ndarray:
    out = np.empty(z.shape[0])
    for i in range(z.shape[0]):
        out[i] = compiled.cabs(z[i].real, z[i].imag)
    return out


def test_the_compiled_complex_absolute_value_rounds_as_numpy_does():
    assert compiled.ABS_FORM != "other", "numpy's complex abs takes a form no kernel matches on this machine"
    rng = np.random.default_rng(1)
    z = rng.normal(size=10_000) * 10.0 ** rng.integers(-3, 3, 10_000) + 1j * rng.normal(size=10_000)
    z[:3] = [0.0, 3.0, 2.0j]
    assert np.array_equal(_absolutes(z), np.abs(z))


def test_the_libm_probe_holds_over_a_larger_sample():
    """Where the probe lets kernels take ``sin``, ``cos``, ``atan2``, ``asin`` and ``exp``, numpy agrees with
    them on 100,000 fresh arguments too, and the phasor kernel gives numpy's ``exp(1j * angle)``; where it
    does not, the sample shows a difference as well."""
    rng = np.random.default_rng(7)
    x, y = np.concatenate((rng.uniform(-50.0, 50.0, 100_000), [0.0, -0.0])), rng.uniform(-20.0, 20.0, 100_002)
    kernel = np.empty((5, len(x)))
    compiled._libm_math_into(x, y, kernel)
    functions_agree = kernel.tobytes() == compiled.numpy_math(x, y).tobytes()
    assert functions_agree == compiled.LIBM_MATH
    if functions_agree:
        units = np.empty(len(x), dtype=np.complex128)
        compiled._phasors_into(x, units)
        assert units.tobytes() == np.exp(1j * x).tobytes()


@pytest.mark.parametrize("libm", [True, False])
def test_phasors_equal_numpys_complex_exponential_bit_for_bit(monkeypatch, libm):
    """``compiled.phasors`` gives ``np.exp(1j * angle)``'s bits, signed zeros included, through its kernel
    (where the probe allows it) and through numpy."""
    if libm and not compiled.LIBM_MATH:
        pytest.skip("numpy's maths is not libm's on this machine")
    monkeypatch.setattr(compiled, "LIBM_MATH", libm)
    angle = np.concatenate((np.random.default_rng(3).uniform(-10.0, 10.0, 100_000), [0.0, -0.0, np.pi, -np.pi]))
    assert compiled.phasors(angle).tobytes() == np.exp(1j * angle).tobytes()


@pytest.mark.parametrize("one_kernel", [True, False])
@pytest.mark.parametrize("module", ["forager", "transporter"])
def test_the_compiled_controllers_take_one_kernel_exactly_where_the_probe_lets_them(monkeypatch, module, one_kernel):
    """``act`` runs the one-kernel step when ``compiled.LIBM_MATH`` holds and the split one otherwise."""
    controller = forager.Forager() if module == "forager" else transporter.PairTransporter()
    kernels = forager.kernels if module == "forager" else transporter.kernels
    config = swarm_env.scenario_config("Foraging-v0" if module == "forager" else "Transport-v0", n_robots=4)
    sim = Simulator(config)
    obs = sim.reset(0)
    controller.reset(Knowledge.from_config(config), sim.rng)
    monkeypatch.setattr(compiled, "LIBM_MATH", one_kernel)
    for name in ("act", "decide"):
        monkeypatch.setattr(kernels, name, functools.partial(_refuse, name))
    with pytest.raises(_Taken) as taken:
        controller.act(obs, sim.radio.inbox)
    assert taken.value.args == ("act" if one_kernel else "decide",)


class _Taken(Exception):
    """Raised by a stand-in kernel with its name, to see which kernel a step calls first."""


def _refuse(name: str, *args: object) -> None:
    raise _Taken(name)


def test_the_compiled_finite_check_finds_the_same_first_bad_entry(monkeypatch):
    rng = np.random.default_rng(11)
    found = set()
    for trial in range(200):
        values = rng.normal(size=(int(rng.integers(0, 15)), int(rng.integers(1, 7))))
        for _ in range(trial % 3):
            if values.size:
                values[rng.integers(values.shape[0]), rng.integers(values.shape[1])] = rng.choice([np.nan, np.inf])
        answers = []
        for enabled in (True, False):
            monkeypatch.setattr(compiled, "ENABLED", enabled)
            answers.append(compiled.first_non_finite(values))
            answers.append(compiled.first_non_finite(values.T))
        assert answers[:2] == answers[2:]
        found.add(answers[0])
    assert -1 in found and len(found) > 10


def _trajectory(config, seed: int, steps: int) -> tuple[list[np.ndarray], list]:
    sim = Simulator(config)
    obs = sim.reset(seed)
    controller = controller_for(config.task)
    controller.reset(Knowledge.from_config(config), sim.rng)
    out = []
    for _ in range(steps):
        command = controller.act(obs, sim.radio.inbox)
        obs, *_ = sim.step(command.wheels, command.payload)
        out.append(np.concatenate((obs.ravel(), sim.world.robot_pos.ravel())))
    return out, list(sim.events)


NOISY = {"gps_sigma": 0.02}


FAULTY = [{"device": "gps", "mode": "bias", "magnitude": 0.3, "count": 2, "onset": "fixed", "onset_time": 5.0},
          {"device": "radio", "mode": "mute", "count": 1, "onset": "fixed", "onset_time": 8.0}]


MOVING_FAULTS = [{"device": "compass", "mode": "bias", "count": 1, "onset": "fixed", "onset_time": 5.0},
                 {"device": "motors", "mode": "gain", "count": 1, "onset": "fixed", "onset_time": 5.0}]


@pytest.mark.parametrize(("scenario", "overrides", "found"), [
    ("Foraging-v0", {}, set()),
    ("Transport-v0", {}, set()),
    ("Foraging-v0", {"sensors": NOISY, "radio": {"range": 2.2, "loss": 0.05, "strength_noise": 0.1},
                     "faults": FAULTY, "detector": {"recovery": "push"}}, {"gps", "radio"}),
    ("Wander-v0", {"radio": {"range": 2.2}, "faults": MOVING_FAULTS, "detector": {}}, {"compass", "motors"}),
])
def test_trajectories_are_the_same_with_and_without_the_compiled_kernels(monkeypatch, scenario, overrides, found):
    config = swarm_env.scenario_config(scenario, **overrides)
    fast, fast_events = _trajectory(config, 3, 600)
    monkeypatch.setattr(compiled, "ENABLED", False)
    reference, reference_events = _trajectory(config, 3, 600)
    assert all(np.array_equal(a, b) for a, b in zip(fast, reference, strict=True))
    assert fast_events == reference_events
    announced = {e.device for e in reference_events if e.kind == "diagnosis"}
    assert announced == found, "the detector named the failed devices"


@pytest.mark.parametrize("value", ["yes", "", "2"])
def test_a_bad_switch_value_is_refused_by_name(monkeypatch, value):
    monkeypatch.setenv("SWARM_ENV_COMPILED", value)
    with pytest.raises(ConfigError, match="SWARM_ENV_COMPILED"):
        compiled._enabled()


def test_the_compiled_remainder_equals_numpys_for_turns_and_headings():
    rng = np.random.default_rng(5)
    turns = np.concatenate((rng.uniform(-20.0, 20.0, 20000), np.arange(-6, 7) * np.pi, [0.0, -0.0, 1e-300, -1e-300]))
    reference = np.remainder(turns + np.pi, 2.0 * np.pi)
    ours = np.array([compiled.remainder(t + np.pi, 2.0 * np.pi) for t in turns])
    assert ours.tobytes() == reference.tobytes()


def test_the_compiled_heading_error_equals_the_numpy_one():
    rng = np.random.default_rng(14)
    heading = np.concatenate((rng.uniform(-np.pi, np.pi, 20_000), [np.pi, -np.pi, 0.0, 0.0]))
    desired = np.concatenate((rng.uniform(-np.pi, np.pi, 20_000), [-np.pi, np.pi, np.pi, -0.0]))
    error = np.empty_like(heading)
    perception.heading_error_into(heading, desired, error)
    assert error.tobytes() == perception.heading_error(heading, desired).tobytes()
