"""Start layouts of the thesis (Tables A.1-A.3), shipped as ``data/layout.csv``.

Webots headings are degrees from -Z; the forward vector of a Webots
rotation by ``a`` about +Y is ``(-sin a, -cos a)`` in (X, Z), which in
swarm_env's frame (x = X, y = Z) is the heading ``atan2(-cos a, -sin a)``.
Transport robots have no heading column: they all face north (a = 0).
"""

from __future__ import annotations

import csv
import math
from functools import cache
from importlib import resources


@cache
def _rows() -> tuple[dict[str, str], ...]:
    text = resources.files("swarm_env.tasks").joinpath("data/layout.csv").read_text()
    return tuple(csv.DictReader(text.splitlines()))


def heading_from_webots(degrees_from_minus_z: float) -> float:
    """swarm_env heading (radians) of a Webots orientation in degrees from -Z."""
    a = math.radians(degrees_from_minus_z)
    return math.atan2(-math.cos(a), -math.sin(a))


def robot_starts(layout: str) -> tuple[tuple[float, float, float], ...]:
    """``(x, y, heading)`` of every robot of ``layout``, in robot-index order."""
    rows = sorted((r for r in _rows() if r["layout"] == layout and r["kind"] == "robot"), key=lambda r: int(r["index"]))
    if not rows:
        raise KeyError(f"no robots in layout {layout!r}")
    return tuple(
        (float(r["x_m"]), float(r["z_m"]), heading_from_webots(float(r["heading_deg_from_minus_z"] or 0.0)))
        for r in rows
    )


def object_positions(layout: str, kind: str) -> tuple[tuple[float, float], ...]:
    """``(x, y)`` of every object of ``kind`` (e.g. ``"container"``) in ``layout``."""
    rows = sorted((r for r in _rows() if r["layout"] == layout and r["kind"] == kind), key=lambda r: int(r["index"]))
    return tuple((float(r["x_m"]), float(r["z_m"])) for r in rows)
