"""Detection metrics of one episode, from the detector's events and the faults' ground truth.

Per robot: its fault (if any), when it was first in a suspicion (suspecting
or suspected: the two are mutual in the thesis's protocol), announced and
shut down, which device the swarm diagnosed, and when a powered healthy
robot first came within radio range of it after its onset (ground truth:
before that no exogenous detector can catch it); and, for a robot pushed
aside, when its push job ended and how far from the nearest wall it was
left. Per run: how many faults were detected, met and diagnosed
correctly, the latencies onset -> first suspicion -> announcement ->
shutdown, false announcements (a robot announced while it had no active
fault) per healthy robot-hour, and how many push jobs ended and how many
of them left their robot at a wall.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from typing import Any

from swarm_env.detection import Event

PUSHED_TO_WALL = 0.03
"""Metres between a pushed robot's edge and the nearest wall within which its push counts as having got it
there: a robot pushed against a wall rests with its edge a few millimetres from it."""
EXPECTED_DIAGNOSIS = {"gps": "gps", "compass": "compass", "motors": "motors", "radio": "radio", "power": "radio"}
"""The device a correct diagnosis names for each faulty device (a dead robot is, to its neighbours, a silent radio)."""


def _first(events: list[Event], kind: str, robot: int, after: float = -math.inf, either: bool = False) -> float:
    """When ``robot`` first met an event of ``kind`` (as its subject, or also as its observer)."""
    times = [
        e.time
        for e in events
        if e.kind == kind and (e.robot == robot or (either and e.by == robot)) and e.time >= after - 1e-9
    ]
    return min(times) if times else math.nan


def robot_detection(
    events: list[Event],
    faults: list[dict[str, Any]],
    n_robots: int,
    flat_at: Sequence[float] = (),
    met_at: Sequence[float] = (),
    push_gap: Sequence[float] = (),
) -> list[dict[str, Any]]:
    """One row per robot: fault truth and what the swarm concluded about it.

    A healthy robot whose battery ran flat (``flat_at[i]`` not NaN) has failed too, from that
    time: announcing it is a detection (of a ``power`` failure), not a false positive.
    ``met_at[i]`` is when a failed robot first had a powered healthy robot in radio range
    (``Simulator.met_at``; NaN: never, or not recorded). ``push_gap[i]`` is how far robot ``i``'s
    edge lay from the nearest wall when the job pushing it aside ended (``Simulator.push_gap``), and
    ``push_end_reason`` why that job ended (``recovery.END_REASONS``; empty when the mitigation gives
    none).
    """
    truth = {f["robot"]: f for f in faults}
    for robot, when in enumerate(flat_at):
        if robot not in truth and not math.isnan(when):
            truth[robot] = {"device": "power", "mode": "flat", "magnitude": 0.0, "onset_s": float(when), "active": True}
    rows = []
    for robot in range(n_robots):
        fault = truth.get(robot)
        onset = fault["onset_s"] if fault and fault["active"] else math.nan
        announced = _first(events, "announcement", robot)
        diagnoses = [e.device for e in events if e.kind == "diagnosis" and e.robot == robot]
        rows.append({
            "robot": robot,
            "fault_device": fault["device"] if fault else "",
            "fault_mode": fault["mode"] if fault else "",
            "fault_magnitude": fault["magnitude"] if fault else math.nan,
            "fault_onset_s": onset,
            "met_healthy_s": float(met_at[robot]) if fault and len(met_at) else math.nan,
            "first_suspicion_s": _first(events, "suspicion", robot, onset if fault else -math.inf, either=True),
            "announced_s": announced,
            "shutdown_s": _first(events, "shutdown", robot),
            "diagnosis": diagnoses[0] if diagnoses else "",
            "push_end_s": _first(events, "mitigation_end", robot),
            "push_end_reason": next((e.device for e in events if e.kind == "mitigation_end" and e.robot == robot), ""),
            "push_wall_gap_m": float(push_gap[robot]) if len(push_gap) else math.nan,
            "false_announcement": bool(not math.isnan(announced) and not (fault and announced >= onset - 1e-9)),
        })
    return rows


def run_detection(rows: list[dict[str, Any]], episode_time: float) -> dict[str, Any]:
    """Swarm-level detection metrics from :func:`robot_detection` rows."""
    faulty = [r for r in rows if not math.isnan(r["fault_onset_s"])]
    detected = [r for r in faulty if not math.isnan(r["announced_s"]) and not r["false_announcement"]]
    healthy_s = sum(
        min(episode_time, r["fault_onset_s"]) if not math.isnan(r["fault_onset_s"]) else episode_time for r in rows
    )
    false = sum(r["false_announcement"] for r in rows)
    healthy_hours = healthy_s / 3600.0
    correct = [r for r in detected if r["diagnosis"] == EXPECTED_DIAGNOSIS.get(r["fault_device"])]
    return {
        "faults_active": len(faulty),
        "faults_detected": len(detected),
        "faults_met": sum(not math.isnan(r["met_healthy_s"]) for r in faulty),
        "faults_shut_down": sum(not math.isnan(r["shutdown_s"]) for r in detected),
        "diagnoses_correct": len(correct),
        "pushes_ended": sum(not math.isnan(r["push_end_s"]) for r in rows),
        "pushes_to_wall": sum(r["push_wall_gap_m"] < PUSHED_TO_WALL for r in rows),
        "false_announcements": int(false),
        "healthy_robot_hours": healthy_hours,
        "false_per_robot_hour": false / healthy_hours if healthy_hours > 0 else math.nan,
        "suspicion_latency_s": [r["first_suspicion_s"] - r["fault_onset_s"] for r in detected],
        "announcement_latency_s": [r["announced_s"] - r["fault_onset_s"] for r in detected],
        "shutdown_latency_s": [r["shutdown_s"] - r["fault_onset_s"] for r in detected],
        "suspicion_to_shutdown_s": [r["shutdown_s"] - r["first_suspicion_s"] for r in detected],
    }


def events_json(events: list[Event]) -> str:
    """The event log as a JSON list, for the run row."""
    return json.dumps([e.row() for e in events])
