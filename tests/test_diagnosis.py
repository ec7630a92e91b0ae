"""The exogenous detector: it catches and names faulty devices, and leaves healthy robots alone."""

from __future__ import annotations

import numpy as np
import pytest

import swarm_env
from swarm_env import compiled
from swarm_env.config import RadioConfig
from swarm_env.detection import Event
from swarm_env.registry import scenario_config
from swarm_env.simulator import Simulator
from swarm_env.train.episode import run_episode
from swarm_env.train.presets import NOISY

ARENA_RADIO = {"range": 2.2}


def _run(faults, seed, max_time=60.0, scenario="Wander-v0", **overrides):
    overrides.setdefault("radio", ARENA_RADIO)
    overrides.setdefault("detector", {})
    config = scenario_config(scenario, faults=faults, max_time=max_time, **overrides)
    return run_episode(config, seed)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_thesis_gps_faults_are_detected_and_shut_down_in_foraging(seed):
    result = _run([{"device": "gps", "count": 3}], seed, max_time=600.0, scenario="Foraging-v0")
    run = result.run
    assert run["faults_detected"] == run["faults_shut_down"] == 3
    assert run["false_announcements"] == 0
    assert run["diagnoses_correct"] == 3
    assert max(run["shutdown_latency_s"]) < 2.0
    faulty = [r for r in result.robots if r["fault_device"]]
    assert all(r["gps_distance_m"] > 3 * r["distance_m"] for r in faulty), "the GPS-distance artefact (Table C.1)"


def test_a_noisy_healthy_swarm_announces_nobody():
    run = _run([], 0, max_time=120.0, **NOISY, detector={}).run
    assert run["false_announcements"] == 0
    assert run["healthy_robot_hours"] == pytest.approx(10 * 120 / 3600)


def test_small_gps_bias_is_caught_under_noise():
    run = _run([{"device": "gps", "mode": "bias", "magnitude": 0.3, "count": 1}], 3, **NOISY, detector={}).run
    assert run["faults_detected"] == 1
    assert run["diagnoses_correct"] == 1


def test_forged_position_is_caught_and_told_apart_from_a_gps_fault():
    result = _run([{"device": "radio", "mode": "forge", "magnitude": 1.0, "robots": (4,)}], 0)
    row = result.robots[4]
    assert result.run["faults_detected"] == 1
    assert row["diagnosis"] == "radio"
    assert result.run["false_announcements"] == 0


def test_a_muted_robot_is_noticed():
    result = _run([{"device": "radio", "mode": "mute", "onset_time": 5.0, "robots": (2,)}], 1)
    kinds = {event["kind"] for event in __import__("json").loads(result.run["events"]) if event["robot"] == 2}
    assert "silence" in kinds
    assert result.robots[2]["diagnosis"] == "radio"
    assert result.run["false_announcements"] == 0


@pytest.mark.parametrize(
    ("device", "mode"),
    [("compass", "bias"), ("compass", "stuck"), ("motors", "both_stuck"), ("motors", "left_stuck"), ("motors", "gain")],
)
def test_compass_and_motor_faults_are_diagnosed(device, mode):
    result = _run([{"device": device, "mode": mode, "onset_time": 3.0, "robots": (5,)}], 0, max_time=120.0)
    assert result.run["faults_detected"] == 1
    assert result.robots[5]["diagnosis"] == device
    assert result.run["false_announcements"] == 0


def test_detector_off_means_no_events_and_no_shutdown():
    config = scenario_config("Wander-v0", faults=[{"device": "gps", "count": 3}], radio=ARENA_RADIO, max_time=20.0)
    result = run_episode(config, 0)
    assert "events" not in result.run or result.run["events"] == "[]"
    assert all(r["shutdown_s"] != r["shutdown_s"] for r in result.robots)


class CountingDetector:
    """A stand-in detector that announces robot 0 at step 5."""

    def reset(self, n_robots):
        self.announced = np.zeros(n_robots, dtype=bool)
        self.announcer = np.full(n_robots, -1)
        self.calls = 0

    def step(self, view, content):
        self.calls += 1
        if view.steps == 5:
            self.announced[0] = True
            self.announcer[0] = 1
            return [Event(view.time, "announcement", 0, 1)]
        return []


def test_the_detector_can_be_replaced():
    detector = CountingDetector()
    sim = Simulator(scenario_config("Wander-v0", detector={}), detector=detector)
    sim.reset(0)
    for _ in range(10):
        sim.step(np.zeros((sim.n_robots, 2)))
    assert detector.calls == 11
    assert sim.shut_down[0] and not sim.shut_down[1:].any()
    assert [e.kind for e in sim.events] == ["announcement", "shutdown"]


def test_faults_and_detection_are_deterministic():
    config = scenario_config(
        "Foraging-v0", faults=[{"device": "gps", "count": 3, "onset": "uniform", "onset_time": 20.0}],
        detector={"recovery": "push"}, radio=ARENA_RADIO, max_time=40.0,
    )
    first, second = run_episode(config, 7), run_episode(config, 7)
    assert first.run["events"] == second.run["events"]
    assert [r["distance_m"] for r in first.robots] == [r["distance_m"] for r in second.robots]


class _HandFedRig:
    """An exogenous detector fed hand-made direct packets among ``len(true_pos)`` robots (no simulator)."""

    DT = 0.064

    def __init__(self, true_pos: np.ndarray, **detector) -> None:
        from swarm_env.config import DetectorConfig, ScenarioConfig
        from swarm_env.detection import ExogenousDetector
        from swarm_env.radio import Inbox, content_width

        config = ScenarioConfig(dt=self.DT, detector=DetectorConfig(**detector))
        self.radio = config.radio
        self.detector = ExogenousDetector(config)
        self.n = len(true_pos)
        self.detector.reset(self.n)
        self.width = content_width(self.radio.payload_size)
        self.inbox = Inbox(self.n, self.radio.inbox_capacity, self.width)
        self.true_pos = true_pos
        self.events = []

    def step(self, t: int, pairs: list[tuple[int, int]], gps: np.ndarray, content: np.ndarray | None = None,
             sent: np.ndarray | None = None) -> None:
        """Deliver one packet per (receiver, sender) pair at the true distance's strength, then run the detector;
        the packets carry ``sent`` as the senders' positions where given (a forgery), else their ``gps``."""
        from types import SimpleNamespace

        from swarm_env.radio import GPS, HOPS, ORIGIN, RX, SEQ, STRENGTH, TX

        pairs = sorted(pairs)
        header = np.zeros((len(pairs), 5), dtype=np.int64)
        body = np.zeros((len(pairs), self.inbox.body.shape[-1]))
        slot = np.zeros(len(pairs), dtype=np.intp)
        for row, (rx, tx) in enumerate(pairs):
            header[row, [TX, RX, ORIGIN, SEQ, HOPS]] = tx, rx, tx, t, 0
            body[row, STRENGTH] = self.radio.reference_strength / np.sum((self.true_pos[rx] - self.true_pos[tx]) ** 2)
            body[row, 1 + GPS.start : 1 + GPS.stop] = (gps if sent is None else sent)[tx]
            slot[row] = sum(1 for other, _ in pairs[:row] if other == rx)
        self.inbox.fill(header, body, slot, self.radio.reference_strength)
        view = SimpleNamespace(steps=t, time=t * self.DT, inbox=self.inbox, gps=gps,
                               powered=np.ones(self.n, dtype=bool))
        self.events += self.detector.step(view, np.zeros((self.n, self.width)) if content is None else content)


@pytest.mark.parametrize("suspicion_memory, announced", [(3600.0, True), (0.5, False)])
def test_a_stored_suspicion_is_confirmed_by_a_witness_met_later(suspicion_memory, announced):
    """A meets faulty B, parts; C meets B, parts; then A meets C alone: B is announced (thesis 5.2)."""
    rig = _HandFedRig(np.array([[0.0, 0.0], [0.3, 0.0], [0.0, 0.3]]), suspicion_memory=suspicion_memory)
    gps = rig.true_pos + np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 0.0]])
    phases = [(range(0, 10), [(0, 1), (1, 0)]), (range(10, 100), []), (range(100, 110), [(1, 2), (2, 1)]),
              (range(110, 200), []), (range(200, 240), [(0, 2), (2, 0)])]
    for steps, pairs in phases:
        for t in steps:
            rig.step(t, pairs, gps)
    detector, events = rig.detector, rig.events
    assert bool(detector.announced[1]) is announced
    assert not detector.announced[[0, 2]].any(), "the healthy robots are never announced"
    if announced:
        assert [e.kind for e in events if e.kind in ("confirmation", "diagnosis")] == ["confirmation", "diagnosis"]
        assert next(e.time for e in events if e.kind == "announcement") >= 200 * rig.DT


def test_a_gps_fault_nobody_can_confirm_is_not_blamed_on_the_compass():
    """B's 1 m GPS noise scatters the heading of its GPS displacement; A and C (out of each other's range)
    both hear it but cannot confirm. The compass and motor checks must not judge a suspected sender (9.2)."""
    from swarm_env.radio import GPS, HEADING, WHEELS

    rig = _HandFedRig(np.array([[0.0, 0.0], [0.3, 0.0], [0.6, 0.0]]))
    rng = np.random.default_rng(0)
    for t in range(400):
        gps = rig.true_pos + np.array([[0.0, 0.0], rng.normal(0.0, 1.0, 2), [0.0, 0.0]])
        content = np.zeros((3, rig.width))
        content[:, GPS] = gps
        content[1, HEADING] = 0.0
        content[1, WHEELS] = 1.0
        rig.step(t, [(0, 1), (1, 0), (1, 2), (2, 1)], gps, content)
    events = rig.events
    assert {(e.kind, e.robot) for e in events if e.kind == "suspicion"} >= {("suspicion", 1)}
    assert not [e for e in events if e.kind == "diagnosis"], "no third robot could confirm, so nothing is diagnosed"
    assert not rig.detector.announced.any()


@pytest.mark.parametrize("confirmation, announced", [("witness", False), ("clearing", True)])
def test_clearing_convicts_without_a_witness_who_met_the_suspect(confirmation, announced):
    """A meets faulty B and parts; later A meets C, who never heard B. Only the thesis's looser rule
    (A cleared by its passing check with C, so B is faulty) announces B."""
    rig = _HandFedRig(np.array([[0.0, 0.0], [0.3, 0.0], [0.0, 0.3]]), confirmation=confirmation)
    gps = rig.true_pos + np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 0.0]])
    for steps, pairs in [(range(0, 10), [(0, 1), (1, 0)]), (range(10, 100), []), (range(100, 140), [(0, 2), (2, 0)])]:
        for t in steps:
            rig.step(t, pairs, gps)
    assert bool(rig.detector.announced[1]) is announced
    assert not rig.detector.announced[[0, 2]].any()


def _jumping_suspect_then_witness(rig: _HandFedRig) -> None:
    """A (0) hears B (1) for 10 steps while B's broadcast position jumps 2 m every step; 90 silent steps;
    then A hears C (2), who never heard B, for 40 steps."""
    jumps = [np.array([[0.0, 0.0], [(-1.0) ** t, 0.0], [0.0, 0.0]]) for t in range(2)]
    for steps, pairs in [(range(0, 10), [(0, 1), (1, 0)]), (range(10, 100), []), (range(100, 140), [(0, 2), (2, 0)])]:
        for t in steps:
            rig.step(t, pairs, rig.true_pos + jumps[t % 2])


@pytest.mark.parametrize("kernels", [True, False])
@pytest.mark.parametrize("track_check, announced", [(True, True), (False, False)])
def test_an_implausible_track_lets_a_trusted_third_robot_confirm(monkeypatch, kernels, track_check, announced):
    """A meets B, whose broadcast position jumps 2 m every step (the thesis's GPS noise does this), and
    parts; later A meets C, who never heard B. The jumps are evidence against B alone, so with the track
    check A's trust in C confirms it; without, A's doubt waits for a second accuser. The kernels and the
    numpy references agree."""
    from swarm_env import compiled
    from swarm_env.detection.tables import NEVER

    monkeypatch.setattr(compiled, "ENABLED", kernels)
    rig = _HandFedRig(np.array([[0.0, 0.0], [0.3, 0.0], [0.0, 0.3]]), track_check=track_check)
    _jumping_suspect_then_witness(rig)
    detector = rig.detector
    assert bool(detector.announced[1]) is announced
    assert not detector.announced[[0, 2]].any()
    if track_check:
        assert detector.jumped[0, 1] == 9, "A heard B's implausible track until they parted"
        assert (detector.jumped[:, [0, 2]] == NEVER).all(), "the healthy robots' tracks are plausible"
        witness = next(e for e in rig.events if e.kind == "confirmation")
        assert (witness.robot, witness.by, witness.time) == (1, 2, 103 * rig.DT), "three steps of trust in C"
        assert next(e.device for e in rig.events if e.kind == "diagnosis") == "gps"


@pytest.mark.parametrize("kernels", [True, False])
@pytest.mark.parametrize("track_alone, jump, announced", [(True, 2.0, True), (False, 2.0, False), (True, 0.0, False)])
def test_track_alone_convicts_without_a_third_robot(monkeypatch, kernels, track_alone, jump, announced):
    """A hears B for 10 steps and nobody else ever. B's broadcast is 1 m off its true position, and jumps
    ``jump`` m every step: with ``track_alone`` the jumps convict B with no third robot, and A is its own
    witness; a steady offset (a plausible track) still waits for a second accuser, and so does a jumping B
    under the thesis's protocol."""
    from swarm_env import compiled

    monkeypatch.setattr(compiled, "ENABLED", kernels)
    rig = _HandFedRig(np.array([[0.0, 0.0], [0.3, 0.0]]), track_alone=track_alone)
    for t in range(40):
        offset = 1.0 + (jump if t % 2 else 0.0)
        rig.step(t, [(0, 1), (1, 0)] if t < 10 else [], rig.true_pos + np.array([[0.0, 0.0], [offset, 0.0]]))
    assert bool(rig.detector.announced[1]) is announced
    assert not rig.detector.announced[0], "the healthy robot is never announced"
    if announced:
        confirmation = next(e for e in rig.events if e.kind == "confirmation")
        assert (confirmation.robot, confirmation.by) == (1, 0), "A confirms on its own evidence"
        assert confirmation.time <= 10 * rig.DT, "while A still hears B"
        assert next(e.device for e in rig.events if e.kind == "diagnosis") == "gps"


@pytest.mark.parametrize("kernels", [True, False])
@pytest.mark.parametrize("jump, device", [(2.0, "gps"), (0.0, "radio")])
def test_a_jumping_broadcast_is_blamed_on_navigation_even_when_its_sender_checks_well(monkeypatch, kernels, jump,
                                                                                    device):
    """B reads its true position, so its own checks of A pass, but broadcasts one 1 m off (a forgery) that
    also jumps ``jump`` m every other step. A steady forgery is diagnosed ``radio``; a jumping one ``gps``:
    a 1 m noisy fix agrees with a neighbour three times in a row now and then, so a sender's passing checks
    do not clear its navigation while its track jumps. C, who trusts A and hears B too, is the witness."""
    from swarm_env import compiled

    monkeypatch.setattr(compiled, "ENABLED", kernels)
    rig = _HandFedRig(np.array([[0.0, 0.0], [0.3, 0.0], [0.0, 0.3]]))
    gps = rig.true_pos
    for t in range(60):
        sent = gps + np.array([[0.0, 0.0], [1.0 + (jump if t % 2 else 0.0), 0.0], [0.0, 0.0]])
        heard = [(0, 1), (1, 0)] if t < 20 else [(0, 1), (1, 0), (0, 2), (2, 0), (1, 2), (2, 1)]
        rig.step(t, heard, gps, sent=sent)
    assert rig.detector.announced.tolist() == [False, True, False]
    assert [e.device for e in rig.events if e.kind == "diagnosis"] == [device]


@pytest.mark.parametrize("kernels", [True, False])
@pytest.mark.parametrize(
    "gap, gps_error, shove, announced",
    [(0.2, 0.0, 0.0, True), (0.2, 0.5, 0.0, False), (0.11, 0.5, 0.0, True), (0.2, 0.0, 0.15, False),
     (0.11, 0.0, 0.13, True), (0.3, 0.0, 0.0, False)],
)
def test_a_robot_that_falls_silent_beside_its_listener_is_noticed(monkeypatch, kernels, gap, gps_error, shove,
                                                                  announced):
    """A hears B ``gap`` m away for 10 steps, then B sends nothing (it still hears A). A, whose GPS shows
    it still, knows B cannot have left its 0.4 m range in the 16 silent steps (B drives 0.13 m in them):
    B's radio is announced faulty when the 16th silent step ends. An A whose GPS reads ``gps_error`` m
    off, so that its checks of B failed, cannot trust its GPS to say it stood still, and assumes it drove
    away at top speed, as the check did for every listener before (which noticed B only within 0.127 m).
    An A that its GPS shows moving ``shove`` m may have left, though from 0.11 m not even at top speed (its
    GPS margin must not count beyond that); from 0.3 m away A cannot tell. The kernels and the numpy
    references agree."""
    from swarm_env import compiled

    monkeypatch.setattr(compiled, "ENABLED", kernels)
    rig = _HandFedRig(np.array([[0.0, 0.0], [gap, 0.0]]))
    gps = rig.true_pos + np.array([[0.0, gps_error], [0.0, 0.0]])
    for t in range(10):
        rig.step(t, [(0, 1), (1, 0)], gps)
    for t in range(10, 40):
        gps[0, 0] = -shove * min(1.0, (t - 9) / 16)
        rig.step(t, [(1, 0)], gps)
    assert rig.detector.announced.tolist() == [False, announced]
    if announced:
        silence = next(e for e in rig.events if e.kind == "silence")
        assert (silence.robot, silence.by, silence.time) == (1, 0, 25 * rig.DT), "16 steps after B was last heard"
        assert [e.device for e in rig.events if e.kind == "diagnosis"] == ["radio"]


@pytest.mark.parametrize("tolerance, streak, announced", [(0.3, 3, True), (2.1, 3, False), (0.3, 10, False)])
def test_the_track_check_needs_its_streak_of_moves_beyond_its_tolerance(tolerance, streak, announced):
    """B's broadcast jumps 2 m between steps for the 10 steps A hears it: a tolerance above the jump, or a
    streak longer than A heard, leaves B's track plausible, and A's doubt then waits for a second accuser."""
    rig = _HandFedRig(np.array([[0.0, 0.0], [0.3, 0.0], [0.0, 0.3]]), jump_tolerance=tolerance, jump_streak=streak)
    _jumping_suspect_then_witness(rig)
    assert bool(rig.detector.announced[1]) is announced
    assert not rig.detector.announced[[0, 2]].any()


def test_a_gap_in_hearing_widens_what_the_track_check_allows():
    """B moves its broadcast 0.35 m while A does not hear it for 20 steps: over one step that would be a
    jump beyond the 0.3 m tolerance, but B may have driven 20 * 8.3 mm in between, so its run stays 0."""
    rig = _HandFedRig(np.array([[0.0, 0.0], [0.3, 0.0]]))
    gps = rig.true_pos.copy()
    rig.step(0, [(0, 1)], gps)
    for t in range(1, 21):
        rig.step(t, [], gps)
    gps[1, 0] += 0.35
    rig.step(21, [(0, 1)], gps)
    assert rig.detector.jump_run[1] == 0
    gps[1, 0] -= 0.35
    rig.step(22, [(0, 1)], gps)
    assert rig.detector.jump_run[1] == 1, "the same move in one step is implausible"


def _meet(rig: _HandFedRig, start: int, pairs: list[tuple[int, int]], gps: np.ndarray, steps: int = 10) -> int:
    """``steps`` steps in which each listed pair hears each other, then 90 steps of silence; the next step."""
    both_ways = pairs + [(tx, rx) for rx, tx in pairs]
    for t in range(start, start + steps):
        rig.step(t, both_ways, gps)
    for t in range(start + steps, start + steps + 90):
        rig.step(t, [], gps)
    return start + steps + 90


_SQUARE = np.array([[0.0, 0.0], [0.3, 0.0], [0.0, 0.3], [0.3, 0.3]])
"""A (0), faulty B (1), C (2) and D (3), each within radio range of the others."""


@pytest.mark.parametrize("confirmation, announced", [("witness", False), ("relayed", True)])
def test_relayed_reports_join_accusers_that_never_meet(confirmation, announced):
    """A doubts B and parts; A meets C, C meets D; then D doubts B. A and D never meet and C never heard
    B, so only hearsay (A's doubt passed on by C) convicts B."""
    rig = _HandFedRig(_SQUARE, confirmation=confirmation)
    gps = rig.true_pos + np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 0.0], [0.0, 0.0]])
    t = 0
    for pairs in ([(0, 1)], [(0, 2)], [(2, 3)], [(3, 1)]):
        t = _meet(rig, t, pairs, gps)
    assert bool(rig.detector.announced[1]) is announced
    assert not rig.detector.announced[[0, 2, 3]].any()
    if announced:
        confirmation_event = next(e for e in rig.events if e.kind == "confirmation")
        assert (confirmation_event.robot, confirmation_event.by) == (1, 0), "A's doubt, relayed by C"
        assert rig.detector.announcer[1] == 3


@pytest.mark.parametrize("cleared, announced", [(False, True), (True, False)])
def test_a_relayed_report_is_dropped_when_its_accuser_no_longer_doubts(cleared, announced):
    """B's GPS glitches while A hears it, so A doubts B, and C takes the report. If A then hears B agree
    again and tells C so, C drops the report, and D's doubt during a second glitch stands alone."""
    rig = _HandFedRig(_SQUARE, confirmation="relayed")
    glitch = rig.true_pos + np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 0.0], [0.0, 0.0]])
    t = _meet(rig, 0, [(0, 1)], glitch)
    t = _meet(rig, t, [(0, 2)], glitch)
    if cleared:
        t = _meet(rig, t, [(0, 1)], rig.true_pos)
        t = _meet(rig, t, [(0, 2)], rig.true_pos)
    t = _meet(rig, t, [(2, 3)], rig.true_pos)
    _meet(rig, t, [(3, 1)], glitch)
    assert bool(rig.detector.announced[1]) is announced


@pytest.mark.slow
@pytest.mark.parametrize("track_alone, announced", [(False, False), (True, True)])
def test_track_alone_catches_a_chapter7_fault_the_thesis_protocol_leaves_in_suspicion(track_alone, announced):
    """Chapter 7's 6 faults, detected and shut down, seed 19: robot 11's GPS fails at 589.5 s. Under the
    thesis's protocol a healthy robot that meets it suspects it, but the suspicion is never confirmed
    before the run ends. Its track jumps, so with ``track_alone`` the first robot to meet it announces it
    within a second of that meeting. The shutdown conditions run the same on every CPU seen so far
    (``bench.fingerprint``)."""
    from swarm_env.train.presets import PRESETS

    overrides = PRESETS["chapter7_detected"].conditions["gps6_shut_down_detected"]
    detector = {**overrides["detector"], "track_alone": track_alone}
    config = scenario_config("Transport-v0", n_robots=12, **{**overrides, "detector": detector})
    result = run_episode(config, 19)
    robot = next(row for row in result.robots if row["robot"] == 11)
    assert robot["fault_device"] == "gps" and 589.0 < robot["fault_onset_s"] < 590.0
    assert not np.isnan(robot["first_suspicion_s"]), "a healthy robot that met it suspected it"
    assert (not np.isnan(robot["announced_s"])) is announced
    if announced:
        assert robot["announced_s"] - robot["met_healthy_s"] < 1.0
    assert result.run["false_announcements"] == 0


@pytest.mark.parametrize("gap, announced", [(0.14, True), (0.2, True), (0.3, False)])
def test_a_robot_that_falls_silent_beside_a_still_listener_is_announced_for_its_radio(gap, announced):
    """Robot 0's battery dies at 2 s, ``gap`` metres (centre to centre) from robot 1, and both stand still
    on an ideal GPS, with the e-puck's 0.4 m radio. A second of silence later robot 1 must still hear it
    unless robot 0 drove out of range in that second, so the silence check announces its radio. That
    needs robot 1's own move taken from its GPS (none here): had robot 1 been assumed to drive away at
    full speed too, robot 0 could have left its range at either distance. At 0.3 m robot 0 could have
    left it by driving alone, so nothing is announced."""
    starts = ((1.0, 1.0, 0.0), (1.0 + gap, 1.0, 0.0))
    config = scenario_config(
        "Wander-v0", n_robots=2, starts=starts, radio={"range": 0.4}, sensors={"gps_sigma": 0.0},
        faults=[{"device": "power", "mode": "death", "onset_time": 2.0, "robots": (0,)}],
        detector={"recovery": "none"},
    )
    sim = Simulator(config)
    sim.reset(0)
    for _ in range(round(5.0 / config.dt)):
        sim.step(np.zeros((2, 2)))
    found = [event for event in sim.events if event.kind == "diagnosis" and event.robot == 0]
    assert bool(found) is announced
    if announced:
        assert found[0].device == "radio" and found[0].by == 1
        assert 2.0 < found[0].time < 3.2
    assert not any(event.kind == "announcement" and event.robot == 1 for event in sim.events)

def _foragers(config, seed, patch=None):
    """Run the thesis's foragers on ``config``; ``patch(detector)`` alters the detector before the run."""
    from swarm_env.agents.base import Knowledge
    from swarm_env.train.episode import controller_for

    sim = Simulator(config)
    if patch is not None:
        patch(sim.detector)
    controller = controller_for(config.task)
    obs = sim.reset(seed)
    controller.reset(Knowledge.from_config(config), sim.rng)
    while True:
        command = controller.act(obs, sim.radio.inbox)
        obs, _, terminated, truncated = sim.step(command.wheels, command.payload)
        if truncated.all() or terminated.all():
            return sim


@pytest.mark.parametrize("contact_seen, announced", [(True, []), (False, [(2, "motors")])])
def test_a_healthy_robot_shoved_from_its_blind_side_is_not_convicted(contact_seen, announced):
    """50 foragers in the 1.5 m arena: robot 9 shoves robot 2 for 2 s from where robot 2's IR sensors do not
    look, so robot 2 moves faster than its wheels drive it. The motion checks skip a window in which the
    signal strength put a robot in contact with another; without that, robot 2 was convicted of a motor fault.
    The foragers wander at eq. A.1's speed, slower than the scenario's, at which this seed brings the shove about."""
    config = scenario_config("Foraging-v0", n_robots=50, starts=None, max_time=25.0, detector={"recovery": "shutdown"},
                             wander_speed=None)
    patch = None if contact_seen else (lambda detector: setattr(detector, "contact_reach", 0.0))
    sim = _foragers(config, 72, patch)
    assert [(e.robot, e.device) for e in sim.events if e.kind == "diagnosis"] == announced


@pytest.mark.parametrize("jitter_seen, device", [(True, "gps"), (False, "motors")])
def test_a_gps_fault_near_the_detectability_floor_is_named_gps(jitter_seen, device):
    """A 0.1 m GPS noise fault passes the distance checks but fails the motion checks, which need a working
    navigation device (9.2); the jitter of its broadcast track names the GPS rather than the motors."""
    config = scenario_config("Wander-v0", radio=ARENA_RADIO, detector={}, max_time=12.0,
                             faults=[{"device": "gps", "mode": "noise", "magnitude": 0.1, "count": 1,
                                      "onset": "uniform", "onset_time": 20.0}])
    patch = None if jitter_seen else (lambda detector: setattr(detector, "jitter_bound", np.inf))
    sim = _foragers(config, 6, patch)
    assert [(e.robot, e.device) for e in sim.events if e.kind == "diagnosis"] == [(4, device)]


def test_the_compiled_motion_window_equals_the_numpy_reference():
    """Random totals with exact and signed zeros: the same difference rows and complex values, bit for bit."""
    from swarm_env.detection import tables
    from swarm_env.detection.motion import window_into

    rng = np.random.default_rng(8)
    history = rng.normal(0.0, 1.0, (12, len(tables.TOTALS), 500))
    history[:, :, :50] = 0.0
    history[3, :, 50:100] = -0.0
    history[7, :, 100:150] = history[2, :, 100:150]
    for newest, oldest in ((7, 2), (3, 7), (2, 3), (0, 11)):
        delta = history[newest] - history[oldest]
        moved = delta[tables.GPS_X] + 1j * delta[tables.GPS_Y]
        predicted = delta[tables.PREDICTED_X] + 1j * delta[tables.PREDICTED_Y]
        reference = (delta, moved, predicted, moved * np.conj(predicted))
        got = (np.full_like(delta, np.nan), *(np.full_like(moved, np.nan) for _ in range(3)))
        window_into(history, newest, oldest, got)
        for a, b in zip(got, reference, strict=True):
            assert a.tobytes() == b.tobytes()


def _hearsay_state(detector) -> tuple[np.ndarray, ...]:
    return (detector.report_by.copy(), detector.report_step.copy(), detector.rumoured.copy(),
            detector.pairs.copy(), detector.announced.copy())


def _track_state(detector) -> tuple[np.ndarray, ...]:
    return (detector.last_sent.copy(), detector.heard_step.copy(), detector.jump_run.copy(),
            detector.jumped.copy(), detector.announced.copy())


def _detector_trace(config, seed: int, steps: int, state=_hearsay_state) -> tuple[list[tuple[np.ndarray, ...]], list]:
    """``state(detector)`` after every step of a run with random wheel speeds (new ones every 50 steps), and
    the run's events."""
    sim = Simulator(config)
    sim.reset(seed)
    out = []
    for step in range(steps):
        if step % 50 == 0:
            actions = np.random.default_rng(seed + step).uniform(0.2, 1.0, (config.n_robots, 2))
        sim.step(actions)
        out.append(state(sim.detector))
    return out, list(sim.events)


@pytest.mark.parametrize(("rule", "confirmations"), [("relayed", 1), ("relayed", 2), ("witness", 1), ("clearing", 1)])
def test_the_compiled_hearsay_and_confirmation_equal_the_numpy_ones(monkeypatch, rule, confirmations):
    """GPS biases near the tolerance with the 0.4 m radio: suspicions stand for a while (briefly under the
    clearing rule), waiting for a second accuser, and their reports travel between robots that trust each
    other. Every step's report tables, suspicion pairs and announcements, and every event, match."""
    faults = [{"device": "gps", "mode": "bias", "magnitude": 0.15, "count": 3, "onset": "uniform",
               "onset_time": 20.0},
              {"device": "radio", "mode": "forge", "magnitude": 1.0, "count": 1, "onset": "fixed", "onset_time": 5.0}]
    detector = {"confirmation": rule, "confirmations": confirmations}
    config = swarm_env.scenario_config("Wander-v0", n_robots=12, faults=faults, detector=detector)
    fast, fast_events = _detector_trace(config, 0, 1500)
    monkeypatch.setattr(compiled, "ENABLED", False)
    reference, reference_events = _detector_trace(config, 0, 1500)
    assert sum(len(state[3]) > 0 for state in reference) > (5 if rule == "clearing" else 100), "suspicions stood"
    assert any(e.kind == "confirmation" for e in reference_events)
    assert any(e.device == "radio" for e in reference_events), "the forger was caught"
    if rule == "relayed":
        assert sum(int((a[1] != b[1]).sum()) for a, b in zip(reference[1:], reference[:-1], strict=True)) > 100
    for got, expected in zip(fast, reference, strict=True):
        assert all(np.array_equal(a, b) for a, b in zip(got, expected, strict=True))
    assert fast_events == reference_events


def test_the_compiled_direct_packet_filter_equals_the_numpy_one(monkeypatch):
    """Relayed copies (three relays) and packets from and to announced robots left out, in order, with the
    same fields as the numpy filter gives."""
    from swarm_env.config import DetectorConfig
    from swarm_env.detection import ExogenousDetector

    config = swarm_env.scenario_config("Foraging-v0", n_robots=12).with_overrides(
        radio=RadioConfig(relays=(0, 4, 8))
    )
    sim = Simulator(config)
    sim.reset(6)
    detector = ExogenousDetector(config.with_overrides(detector=DetectorConfig()))
    detector.reset(12)
    actions = np.random.default_rng(6).uniform(-1.0, 1.0, (12, 2))
    dropped = 0
    for step in range(40):
        sim.step(actions)
        detector.announced[:] = False
        detector.announced[[step % 12, (5 * step) % 12]] = True
        found = []
        for enabled in (True, False):
            monkeypatch.setattr(compiled, "ENABLED", enabled)
            found.append(detector._direct_packets(sim.radio.inbox))
        assert all(a.tobytes() == b.tobytes() and a.dtype == b.dtype for a, b in zip(*found, strict=True))
        dropped += len(sim.radio.inbox.packet_header) - len(found[0].rx)
    assert sim.radio.inbox.relayed_any and dropped > 100


@pytest.mark.parametrize("track_alone", [False, True])
def test_the_compiled_track_check_equals_the_numpy_one(monkeypatch, track_alone):
    """The thesis's 1 m GPS noise on three of 12 wanderers, with the 0.4 m radio: every step's track state
    (last broadcast heard, its step, the runs of implausible moves, the evidence each robot holds) and
    every event match; only the faulty robots' tracks are ever implausible. With ``track_alone`` some
    accuser convicts on its own evidence."""
    from swarm_env.detection.tables import NEVER

    faults = [{"device": "gps", "mode": "noise", "count": 3, "onset": "uniform", "onset_time": 20.0}]
    config = swarm_env.scenario_config("Wander-v0", n_robots=12, faults=faults, detector={"track_alone": track_alone})
    fast, fast_events = _detector_trace(config, 0, 1200, _track_state)
    monkeypatch.setattr(compiled, "ENABLED", False)
    reference, reference_events = _detector_trace(config, 0, 1200, _track_state)
    drawn = Simulator(config)
    drawn.reset(0)
    faulty = drawn.faults.robot
    jumped = reference[-1][3]
    healthy = np.setdiff1d(np.arange(12), faulty)
    assert (jumped[:, faulty] > NEVER).any(), "some robot heard a faulty track"
    assert (jumped[:, healthy] == NEVER).all(), "no healthy robot's track was implausible"
    announcers = {e.robot: e.by for e in reference_events if e.kind == "announcement"}
    alone = [e for e in reference_events if e.kind == "confirmation" and e.by == announcers[e.robot]]
    assert bool(alone) is track_alone
    assert set(announcers) <= set(faulty.tolist())
    for got, expected in zip(fast, reference, strict=True):
        assert all(np.array_equal(a, b) for a, b in zip(got, expected, strict=True))
    assert fast_events == reference_events
