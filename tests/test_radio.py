"""Radio: strength inverts to distance, and loss, delay, range, relaying and the inbox behave as configured."""

from __future__ import annotations

import numpy as np
import pytest

import swarm_env
from swarm_env import compiled
from swarm_env.config import RadioConfig
from swarm_env.radio import GPS, HOPS
from swarm_env.simulator import Simulator


def _sim(quiet, xs, **radio):
    starts = [(x, 0.75, 0.0) for x in xs]
    sim = Simulator(quiet(starts, arena_size=3.0, radio=RadioConfig(**{"strength_noise": 0.0, **radio})))
    sim.reset(seed=0)
    return sim


def _heard(sim, receiver: int, origin: int) -> np.ndarray:
    inbox = sim.radio.inbox
    return inbox.valid[receiver] & (inbox.origin[receiver] == origin)


def test_strength_inverts_to_distance_exactly_without_noise(quiet):
    sim = _sim(quiet, [0.5, 0.8])
    sim.step(np.zeros((2, 2)))
    slot = np.flatnonzero(_heard(sim, 1, 0))[0]
    assert sim.radio.inbox.d_signal[1, slot] == pytest.approx(0.3, rel=1e-12)


def test_strength_noise_gives_distance_error_of_half_its_size(quiet):
    noise = 0.2
    sim = _sim(quiet, [0.5, 0.8], strength_noise=noise)
    errors = []
    for _ in range(500):
        sim.step(np.zeros((2, 2)))
        slot = np.flatnonzero(_heard(sim, 1, 0))[0]
        errors.append(np.log(sim.radio.inbox.d_signal[1, slot] / 0.3))
    errors = np.array(errors)
    assert abs(errors.mean()) < 4 * (noise / 2) / np.sqrt(len(errors))
    assert errors.std() == pytest.approx(noise / 2, rel=0.15)


def test_range_is_a_hard_cutoff(quiet):
    sim = _sim(quiet, [0.5, 0.89, 1.30], range=0.4)
    sim.step(np.zeros((3, 2)))
    assert _heard(sim, 1, 0).any() and _heard(sim, 0, 1).any()
    assert not _heard(sim, 2, 0).any()
    assert not _heard(sim, 0, 2).any()


def test_loss_rate_matches_configuration(quiet):
    loss = 0.3
    sim = _sim(quiet, [0.5, 0.7], loss=loss)
    steps = 2000
    for _ in range(steps):
        sim.step(np.zeros((2, 2)))
    rate = sim.radio.delivered.sum() / (2 * steps)
    assert rate == pytest.approx(1 - loss, abs=4 * np.sqrt(loss * (1 - loss) / (2 * steps)))


def test_one_step_delay(quiet):
    sim = _sim(quiet, [0.5, 0.7])
    assert not sim.radio.inbox.valid.any(), "nothing may arrive before the first step"
    sent_gps = sim.gps[0].copy()
    sim.step(np.array([[1.0, 1.0], [0.0, 0.0]]))
    slot = np.flatnonzero(_heard(sim, 1, 0))[0]
    assert sim.radio.inbox.seq[1, slot] == sim.steps - 1
    assert np.array_equal(sim.radio.inbox.content[1, slot, GPS], sent_gps)
    assert not np.array_equal(sim.gps[0], sent_gps)


def test_relay_extends_reach_by_one_hop_per_step(quiet):
    xs = [0.5, 0.85, 1.2]
    sim = _sim(quiet, xs, relays=(1,))
    for _ in range(3):
        sim.step(np.zeros((3, 2)))
    heard = _heard(sim, 2, 0)
    assert heard.any(), "robot 2 should hear robot 0 through the relay"
    slot = np.flatnonzero(heard)[0]
    assert sim.radio.inbox.hops[2, slot] == 1
    assert sim.radio.inbox.sender[2, slot] == 1
    assert sim.radio.inbox.seq[2, slot] == sim.steps - 2
    silent = _sim(quiet, xs)
    for _ in range(3):
        silent.step(np.zeros((3, 2)))
    assert not _heard(silent, 2, 0).any()


def test_packets_accepted_through_a_relay_are_counted_per_receiver(quiet):
    sim = _sim(quiet, [0.5, 0.85, 1.2], relays=(1,))
    through_relay = np.zeros(3, dtype=int)
    for _ in range(10):
        sim.step(np.zeros((3, 2)))
        inbox = sim.radio.inbox
        through_relay += (inbox.valid & (inbox.hops > 0)).sum(axis=1)
    assert through_relay[0] > 0 and through_relay[2] > 0 and through_relay[1] == 0
    assert sim.radio.relayed.tolist() == through_relay.tolist()
    direct = _sim(quiet, [0.5, 0.85, 1.2])
    for _ in range(10):
        direct.step(np.zeros((3, 2)))
    assert not direct.radio.relayed.any()


def test_hop_limit_stops_relaying(quiet):
    xs = [0.5, 0.85, 1.2, 1.55]
    sim = _sim(quiet, xs, relays=(1, 2), hop_limit=1)
    for _ in range(5):
        sim.step(np.zeros((4, 2)))
    assert _heard(sim, 2, 0).any()
    assert not _heard(sim, 3, 0).any(), "two relay hops exceed hop_limit=1"
    deeper = _sim(quiet, xs, relays=(1, 2), hop_limit=2)
    for _ in range(5):
        deeper.step(np.zeros((4, 2)))
    assert _heard(deeper, 3, 0).any()


def test_duplicates_are_suppressed(quiet):
    # Two relays both reach robot 3: it must accept each of robot 0's packets once.
    starts = [(0.5, 0.75, 0.0), (0.85, 0.70, 0.0), (0.85, 0.80, 0.0), (1.2, 0.75, 0.0)]
    sim = Simulator(quiet(starts, arena_size=3.0, radio=RadioConfig(strength_noise=0.0, relays=(1, 2))))
    sim.reset(seed=0)
    seen = []
    for _ in range(20):
        sim.step(np.zeros((4, 2)))
        heard = _heard(sim, 3, 0)
        assert heard.sum() <= 1
        seen.extend(sim.radio.inbox.seq[3, heard].tolist())
    assert len(seen) == len(set(seen)) > 10


def test_inbox_keeps_capacity_and_counts_drops(quiet):
    sim = _sim(quiet, [0.5, 0.58, 0.66, 0.74, 0.82, 0.9], inbox_capacity=3)
    for _ in range(10):
        sim.step(np.zeros((6, 2)))
    assert (sim.radio.inbox.valid.sum(axis=1) == 3).all()
    assert (sim.radio.dropped == 10 * 2).all()
    assert (sim.radio.delivered == 10 * 3).all()


def test_silenced_robot_neither_sends_nor_receives(quiet):
    sim = _sim(quiet, [0.5, 0.7, 0.9])
    sim.shutdown([1])
    sim.step(np.zeros((3, 2)))
    sim.step(np.zeros((3, 2)))
    assert not _heard(sim, 0, 1).any()
    assert not sim.radio.inbox.valid[1].any()
    assert _heard(sim, 0, 2).any()


def test_the_detector_checks_only_packets_heard_from_their_origin(quiet):
    """With a relay, the inbox says it may hold relayed copies, and the detector's packets leave them out
    (their strength says nothing about the origin's distance); without one it says none is relayed."""
    from swarm_env.config import DetectorConfig
    from swarm_env.detection import ExogenousDetector

    xs = [0.5, 0.85, 1.2]
    for relays in ((1,), ()):
        sim = _sim(quiet, xs, relays=relays)
        detector = ExogenousDetector(sim.config.with_overrides(detector=DetectorConfig()))
        detector.reset(3)
        for _ in range(4):
            sim.step(np.zeros((3, 2)))
        inbox = sim.radio.inbox
        packets = detector._direct_packets(inbox)
        assert inbox.relayed_any == bool(relays)
        assert (inbox.packet_header[:, HOPS] > 0).any() == bool(relays)
        assert len(packets.rx) == np.count_nonzero(inbox.packet_header[:, HOPS] == 0)
        assert not ((packets.rx == 2) & (packets.tx == 0)).any()


def _radio_trace(config, steps: int, packet_rows: int | None = None) -> list[np.ndarray]:
    sim = Simulator(config)
    sim.reset(1)
    if packet_rows is not None:
        sim.radio._sent_rows.grow(packet_rows)
        sim.radio._kept_rows.grow(packet_rows)
    actions = np.random.default_rng(1).uniform(-1.0, 1.0, (config.n_robots, 2))
    out = []
    for step in range(steps):
        if step == steps // 2:
            sim.shut_down[:5] = True
            sim._update_powered()
            sim.radio.sending[5:8] = False
        sim.step(actions)
        inbox = sim.radio.inbox
        out += [inbox.valid.copy(), inbox.header.copy(), inbox.body.copy(), inbox.d_signal.copy(),
                inbox.packet_header.copy(), inbox.packet_slot.copy(), inbox.packet_d_signal.copy(),
                sim.radio.dropped.copy(),
                sim.radio.delivered.copy(), sim.radio.last_seen.copy(), sim.radio.sent.copy(),
                sim.radio.relayed.copy()]
    return out


@pytest.mark.parametrize("relays", [(), tuple(range(0, 30, 3))])
def test_the_compiled_broadcast_relay_and_delivery_fill_inboxes_as_the_numpy_reference_does(monkeypatch, relays):
    """A crowded swarm with a 3-packet inbox (so packets are dropped), loss, and robots that stop
    listening, or only stop sending, half-way; with relays, up to two hops, so that copies of one
    packet reach a robot by several paths and at several ages; the strength noise in a kernel (where the
    libm probe allows it) and in numpy."""
    radio_config = {"inbox_capacity": 3, "loss": 0.1, "strength_noise": 0.1, "relays": relays, "hop_limit": 2}
    config = swarm_env.scenario_config("Wander-v0", n_robots=30, starts=None, radio=radio_config)
    fast = _radio_trace(config, 40)
    grown = _radio_trace(config, 40, packet_rows=1)
    monkeypatch.setattr(compiled, "LIBM_MATH", False)
    numpy_noise = _radio_trace(config, 40)
    monkeypatch.setattr(compiled, "ENABLED", False)
    reference = _radio_trace(config, 40)
    assert reference[-5].sum() > 0, "packets were dropped"
    assert (reference[-1].sum() > 0) == bool(relays), "relayed copies were accepted"
    for trace in (fast, grown, numpy_noise):
        assert all(np.array_equal(a, b) for a, b in zip(trace, reference, strict=True))
