"""The package's import graph has no loop and no upward import, and plug-ins see views, not the simulator."""

from __future__ import annotations

import importlib.util
import typing
from pathlib import Path

import numpy as np
import pytest

from swarm_env.registry import scenario_config
from swarm_env.simulator import Simulator
from swarm_env.views import SwarmView, TaskView

SCRIPT = Path(__file__).resolve().parents[1] / ".ci" / "import_graph.py"


def _graph_module():
    spec = importlib.util.spec_from_file_location("import_graph", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_import_graph_has_no_loop_and_no_upward_import():
    graph = _graph_module()
    edges = graph.graph()
    assert {"swarm_env.simulator", "swarm_env.agents.forager", "swarm_env.train.cli"} <= set(edges)
    assert "swarm_env.views" in edges["swarm_env.simulator"]
    assert graph.loops(edges) == []
    assert graph.upward(edges) == []


def test_the_graph_checks_catch_a_loop_and_an_upward_import():
    graph = _graph_module()
    edges = {"swarm_env.simulator": {"swarm_env.detection"}, "swarm_env.detection": {"swarm_env.simulator"},
             "swarm_env.errors": set()}
    assert graph.loops(edges) == [["swarm_env.detection", "swarm_env.simulator"]]
    assert graph.upward(edges) == [("swarm_env.detection", "swarm_env.simulator")]


def test_a_function_level_import_counts(tmp_path, monkeypatch):
    graph = _graph_module()
    package = tmp_path / "swarm_env"
    package.mkdir()
    (package / "__init__.py").write_text("")
    (package / "errors.py").write_text("def late():\n    from swarm_env import simulator\n")
    (package / "simulator.py").write_text("from swarm_env.errors import late\n")
    monkeypatch.setattr(graph, "ROOT", tmp_path)
    monkeypatch.setattr(graph, "PACKAGES", ("swarm_env",))
    edges = graph.graph()
    assert edges["swarm_env.errors"] == {"swarm_env.simulator"}
    assert graph.upward(edges) == [("swarm_env.errors", "swarm_env.simulator")]


class _Recorder:
    """A detector and a mitigation that record what they are handed."""

    seen: typing.ClassVar[list[object]] = []

    def __init__(self, config):
        self.jobs: list[int] = []

    def reset(self, n_robots):
        self.announced = np.zeros(n_robots, dtype=bool)
        self.announcer = np.full(n_robots, -1)

    def step(self, view, content):
        _Recorder.seen.append(view)
        if view.steps == 3:
            self.announced[1] = True
            self.announcer[1] = 0
        return []

    def assign(self, view, mitigator, faulty):
        _Recorder.seen.append(view)
        self.jobs.append(mitigator)

    def act(self, view):
        _Recorder.seen.append(view)
        return np.array(self.jobs, dtype=np.intp), np.zeros((len(self.jobs), 2))

    def busy(self):
        return np.array(self.jobs, dtype=np.intp)


def test_plug_ins_and_tasks_get_read_only_views_not_the_simulator(monkeypatch):
    _Recorder.seen = []
    path = f"{__name__}:_Recorder"
    starts = ((0.3, 0.3, 0.0), (0.45, 0.3, 0.0), (0.6, 0.3, 0.0), (0.3, 0.5, 0.0))
    config = scenario_config("Wander-v0", n_robots=4, starts=starts,
                             detector={"implementation": path, "recovery": "push", "mitigation": path})
    sim = Simulator(config)
    handed = []
    task_step = sim.task.step
    monkeypatch.setattr(sim.task, "step", lambda view: handed.append(view) or task_step(view))
    sim.reset(0)
    for _ in range(20):
        sim.step(np.zeros((4, 2)))
    assert "mitigation" in [event.kind for event in sim.events], "the mitigation was assigned a job"
    assert _Recorder.seen and all(type(view) is SwarmView for view in _Recorder.seen)
    assert handed and all(type(view) is TaskView for view in handed)
    view = handed[0]
    assert not isinstance(view, Simulator)
    for hidden in ("world", "config", "faults", "detector", "step", "shutdown"):
        assert not hasattr(view, hidden), hidden
    with pytest.raises(AttributeError):
        view.time = 0.0
    np.testing.assert_array_equal(view.gps, sim.gps)
    assert view.time == sim.time and view.steps == sim.steps


def test_the_built_in_detector_and_push_aside_are_built_as_plug_ins_are():
    """Naming the thesis's detector and push-aside by path, as a part of one's own is named, runs the
    same episode, bit for bit, as leaving the slots empty."""
    from swarm_env import plugins
    from swarm_env.detection import ExogenousDetector
    from swarm_env.recovery import PushAside

    def run(**named):
        config = scenario_config("Foraging-v0", faults=[{"device": "gps", "count": 2}], max_time=40.0,
                                 radio={"range": 2.2}, detector={"recovery": "push", **named})
        sim = Simulator(config)
        sim.reset(3)
        for _ in range(500):
            sim.step(np.zeros((sim.n_robots, 2)))
        return sim

    default = run()
    named = run(implementation=plugins.BUILT_IN_DETECTOR, mitigation=plugins.BUILT_IN_MITIGATION)
    assert type(default.detector) is type(named.detector) is ExogenousDetector
    assert type(default.mitigation) is type(named.mitigation) is PushAside
    assert [e.row() for e in default.events] == [e.row() for e in named.events]
    assert "mitigation" in [e.kind for e in default.events]
    assert default.world.robot_pos.tobytes() == named.world.robot_pos.tobytes()


def test_a_user_s_own_train_and_agents_do_not_shadow_the_package(tmp_path):
    """The controllers and the tools install as ``swarm_env.agents`` and ``swarm_env.train``, so a user's
    ``train.py``, ``train/`` or ``agents/`` in the working folder leaves ``swarm-env`` working."""
    import subprocess
    import sys

    for folder in ("train", "agents"):
        (tmp_path / folder).mkdir()
        (tmp_path / folder / "__init__.py").write_text("raise SystemExit('shadowed')\n")
    (tmp_path / "train.py").write_text("raise SystemExit('shadowed')\n")
    result = subprocess.run([sys.executable, "-m", "swarm_env.train.cli", "--version"], cwd=tmp_path,
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert "swarm-env" in result.stdout
    data = ("from swarm_env.train.report import thesis_summary; from swarm_env.tasks.layouts import robot_starts; "
            "print(len(thesis_summary()) > 0)")
    result = subprocess.run([sys.executable, "-c", data], cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0 and result.stdout.strip() == "True", result.stderr
