"""A detector and a mitigation of one's own, named in the config by import path, through every entry point."""

from __future__ import annotations

import pickle

import numpy as np
import pytest
from typer.testing import CliRunner

import swarm_env
from swarm_env.detection import Event
from swarm_env.errors import ConfigError
from swarm_env.registry import scenario_config
from swarm_env.simulator import Simulator
from swarm_env.train.cli import app

STARTS = ((0.3, 0.3, 0.0), (0.45, 0.3, 0.0), (0.6, 0.3, 0.0), (0.3, 0.5, 0.0), (0.6, 0.5, 0.0))
ORACLE = f"{__name__}:Oracle"
BACK_AWAY = f"{__name__}:BackAway"
DELAY = 0.5


class Oracle:
    """Announces each faulty robot ``DELAY`` s after its onset, read from the ground truth: a bound on what
    any detector can do, and the simplest detector the slot takes."""

    def __init__(self, config):
        self.config = config

    def reset(self, n_robots):
        self.announced = np.zeros(n_robots, dtype=bool)
        self.announcer = np.full(n_robots, -1)

    def step(self, view, content):
        faults = view.ground_truth()["faults"]
        due = [f["robot"] for f in faults if f["active"] and view.time >= f["onset_s"] + DELAY]
        new = [robot for robot in due if not self.announced[robot]]
        self.announced[new] = True
        return [Event(view.time, "announcement", robot) for robot in new]


class BackAway:
    """A mitigation that has its mitigator reverse for ten steps, then lets go."""

    def __init__(self, config):
        self.jobs = {}

    def assign(self, view, mitigator, faulty):
        self.jobs[mitigator] = 10

    def act(self, view):
        robots = np.array(sorted(self.jobs), dtype=np.intp)
        self.jobs = {robot: left - 1 for robot, left in self.jobs.items() if left > 1}
        return robots, np.full((len(robots), 2), -0.5)

    def busy(self):
        return np.array(sorted(self.jobs), dtype=np.intp)


class NoStep:
    def __init__(self, config):
        """Never built: the class has no step."""

    def reset(self, n_robots):
        """Never called."""


def _config(**detector):
    faults = [{"device": "gps", "robots": (1,), "onset_time": 1.0}]
    return scenario_config("Wander-v0", n_robots=len(STARTS), starts=STARTS, faults=faults, detector=detector)


def _run(config, steps):
    sim = Simulator(config)
    sim.reset(0)
    for _ in range(steps):
        sim.step(np.zeros((sim.n_robots, 2)))
    return sim


def test_a_detector_named_by_path_replaces_the_thesis_one():
    sim = _run(_config(implementation=ORACLE), 40)
    assert isinstance(sim.detector, Oracle)
    kinds = [(event.kind, event.robot) for event in sim.events]
    assert kinds[:2] == [("announcement", 1), ("shutdown", 1)]
    first = sim.events[0].time
    assert 1.0 + DELAY <= first < 1.0 + DELAY + sim.config.dt + 1e-9
    assert sim.shut_down.tolist() == [False, True, False, False, False]


def test_a_mitigation_named_by_path_drives_the_mitigator_and_is_new_each_episode():
    config = _config(implementation=ORACLE, recovery="push", mitigation=BACK_AWAY)
    sim = Simulator(config)
    sim.reset(0)
    first = sim.mitigation
    reversing = []
    for _ in range(40):
        sim.step(np.zeros((sim.n_robots, 2)))
        reversing.append(sim.commands[:, 0] < 0)
    assert isinstance(first, BackAway)
    mitigation = [event for event in sim.events if event.kind == "mitigation"]
    assert [event.robot for event in mitigation] == [1]
    mitigator = mitigation[0].by
    assert sum(step[mitigator] for step in reversing) == 10
    assert not any(step[[r for r in range(5) if r != mitigator]].any() for step in reversing)
    sim.reset(0)
    assert sim.mitigation is not first


def test_make_and_the_cli_take_the_paths():
    env = swarm_env.make("Wander-v0", n_robots=4, detector={"implementation": ORACLE})
    env.reset(seed=0)
    assert isinstance(env.sim.detector, Oracle)
    result = CliRunner().invoke(app, ["run", "wander", "--robots", "4", "--max-time", "3", "--faults", "1",
                                      "--detector", ORACLE])
    assert result.exit_code == 0, result.output
    assert "faults: 1/1 detected, 1 shut down" in result.output


def test_a_config_with_the_paths_stays_plain_data():
    config = _config(implementation=ORACLE, recovery="push", mitigation=BACK_AWAY)
    assert pickle.loads(pickle.dumps(config)) == config
    assert config.detector.implementation == ORACLE


@pytest.mark.parametrize(
    ("detector", "field", "allowed"),
    [
        ({"implementation": "oracle"}, "detector.implementation", "import path"),
        ({"implementation": f"{__name__}:NoStep"}, "detector.implementation", "has no step"),
        ({"implementation": "no_such_module:Detector"}, "detector.implementation", "importable"),
        ({"implementation": f"{__name__}:DELAY"}, "detector.implementation", "this is a float"),
        ({"mitigation": BACK_AWAY}, "detector.mitigation", "None while recovery is 'shutdown'"),
        ({"mitigation": BACK_AWAY, "recovery": "tandem"}, "detector.mitigation", "has no assist"),
    ],
)
def test_a_bad_path_names_the_field(detector, field, allowed):
    with pytest.raises(ConfigError) as error:
        _config(**detector)
    assert error.value.field == field
    assert allowed in error.value.allowed
