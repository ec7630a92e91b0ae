"""The fault model, detector and mitigation of docs/plugins.md run as written, each under 30 lines."""

from __future__ import annotations

import re
import sys
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from swarm_env.registry import scenario_config
from swarm_env.simulator import Simulator
from swarm_env.train.cli import app

DOC = Path(__file__).resolve().parents[1] / "docs" / "plugins.md"
STARTS = ((0.3, 0.3, 0.0), (0.45, 0.3, 0.0), (0.6, 0.3, 0.0), (0.3, 0.5, 0.0), (0.6, 0.5, 0.0), (0.45, 0.6, 0.0))


def _blocks() -> list[str]:
    return re.findall(r"```python\n(.*?)```", DOC.read_text(), flags=re.S)


@pytest.fixture
def parts(tmp_path, monkeypatch):
    """The doc's code blocks, in order, as the module ``doc_parts``."""
    (tmp_path / "doc_parts.py").write_text("\n".join(_blocks()))
    monkeypatch.syspath_prepend(str(tmp_path))
    yield "doc_parts"
    sys.modules.pop("doc_parts", None)


def test_each_example_is_under_30_lines():
    blocks = _blocks()
    assert len(blocks) == 3
    assert all(len(block.strip().splitlines()) < 30 for block in blocks)


def test_the_doc_s_parts_detect_push_and_strike(parts):
    faults = [{"device": "gps", "mode": "bias", "robots": (1,), "onset_time": 1.0},
              {"device": "proximity", "mode": f"{parts}:StuckLeftIR", "robots": (4,), "onset_time": 1.0}]
    config = scenario_config("Wander-v0", n_robots=len(STARTS), starts=STARTS, faults=faults, detector={
        "implementation": f"{parts}:JumpDetector", "recovery": "push", "mitigation": f"{parts}:DriveAt"})
    sim = Simulator(config)
    sim.reset(0)
    for _ in range(200):
        sim.step(np.zeros((sim.n_robots, 2)))
    kinds = {(event.kind, event.robot) for event in sim.events}
    assert ("announcement", 1) in kinds and ("shutdown", 1) in kinds
    assert ("mitigation", 1) in kinds and ("mitigation_end", 1) in kinds, "DriveAt took a job and let it go"
    start = next(e.time for e in sim.events if e.kind == "mitigation")
    end = next(e.time for e in sim.events if e.kind == "mitigation_end")
    assert end - start == pytest.approx(5.0, abs=2 * config.dt)
    assert np.all(sim.ir[4, 5:] == 1.0), "StuckLeftIR holds robot 4's left sensors"
    assert not any(event.robot != 1 for event in sim.events if event.kind == "announcement")


def test_the_doc_s_command_line_runs(parts):
    command = ("run wander --robots 6 --radio-range 2.2 --max-time 20 --faults 1 --fault-type gps:bias --onset 5 "
               f"--detector {parts}:JumpDetector --recovery push --mitigation {parts}:DriveAt")
    result = CliRunner().invoke(app, command.split())
    assert result.exit_code == 0, result.output
    assert "faults: 1/1 detected" in result.output
