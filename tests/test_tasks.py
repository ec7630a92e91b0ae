"""The thesis tasks with their scripted controllers: completion, time cap, and the two-robot rule."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np
import pytest

import swarm_env
from swarm_env import compiled, radio
from swarm_env.agents import forager, forager_rules, messages, transporter, transporter_rules
from swarm_env.agents.base import Knowledge
from swarm_env.agents.forager import ALIGN, APPROACH, PUSH, Forager
from swarm_env.agents.perception import Senses
from swarm_env.config import ScenarioConfig
from swarm_env.simulator import Simulator
from swarm_env.tasks import foraging, transport
from swarm_env.train.episode import run_episode


@pytest.mark.parametrize("seed", range(5))
def test_ten_foragers_complete(seed):
    result = run_episode(swarm_env.scenario_config("Foraging-v0", n_robots=10), seed)
    assert result.run["completed"], result.run
    assert result.run["objects_delivered"] == 6
    assert len(result.run["delivery_times_s"]) == 6


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(5, 20))
def test_ten_foragers_complete_more_seeds(seed):
    assert run_episode(swarm_env.scenario_config("Foraging-v0", n_robots=10), seed).run["completed"]


def test_time_cap_is_reported_as_not_completed():
    result = run_episode(swarm_env.scenario_config("Foraging-v0", n_robots=2, max_time=5.0), 0)
    assert not result.run["completed"]
    assert result.run["outcome"] == "not completed (time cap)"
    assert result.run["time_s"] == pytest.approx(5.0, abs=0.07)


def test_metrics_rows_are_consistent():
    result = run_episode(swarm_env.scenario_config("Foraging-v0", n_robots=4, max_time=20.0), 1)
    run, robots = result.run, result.robots
    assert len(robots) == 4
    assert run["distance_swarm_m"] == pytest.approx(sum(r["distance_m"] for r in robots))
    assert run["energy_swarm_j"] == pytest.approx(sum(r["energy_j"] for r in robots))
    assert run["power_per_robot_w"] == pytest.approx(run["energy_per_robot_j"] / run["time_s"])
    assert all(r["gps_distance_m"] > 0 for r in robots)


def test_foragers_claim_the_object_they_work_on():
    config = swarm_env.scenario_config("Foraging-v0", n_robots=10)
    sim = Simulator(config)
    obs = sim.reset(0)
    forager = Forager()
    forager.reset(Knowledge.from_config(config), sim.rng)
    claims = 0
    for _ in range(400):
        command = forager.act(obs, sim.radio.inbox)
        busy = np.isin(forager.state, (APPROACH, ALIGN, PUSH))
        assert (command.payload[busy, messages.KIND] == messages.CLAIM).all()
        assert (command.payload[~busy, messages.KIND] == messages.NONE).all()
        claims += busy.sum()
        obs, *_ = sim.step(command.wheels, command.payload)
    assert claims > 0


def _push_container(n_pushers: int) -> float:
    """Distance (m) a transport container slides from 1 s to 5 s with n robots pushing it at full power.

    The first second is left out: a robot driving into the container nudges it a few millimetres on impact.
    """
    container = (2.5, 2.5)
    offsets = [0.0] if n_pushers == 1 else [-0.04, 0.04]
    starts = [(container[0] - 0.078, container[1] + dy, 0.0) for dy in offsets]
    config = swarm_env.scenario_config(
        "Transport-v0", n_robots=n_pushers, starts=tuple(starts), objects={"positions": (container,)}
    )
    sim = Simulator(config)
    sim.reset(0)
    for _ in range(round(1.0 / config.dt)):
        sim.step(np.ones((n_pushers, 2)))
    settled = sim.world.object_pos[0].copy()
    for _ in range(round(4.0 / config.dt)):
        sim.step(np.ones((n_pushers, 2)))
    return float(np.linalg.norm(sim.world.object_pos[0] - settled))


def test_a_container_needs_two_robots():
    assert _push_container(1) < 0.002, "one robot must not be able to slide a container"
    assert _push_container(2) > 0.2, "two robots must move it"


def test_controllers_refuse_a_too_small_payload():
    config = swarm_env.scenario_config("Foraging-v0", n_robots=2, radio={"payload_size": 4})
    with pytest.raises(swarm_env.ConfigError, match=r"radio\.payload_size=4"):
        run_episode(config, 0)


def test_twelve_transporters_complete():
    result = run_episode(swarm_env.scenario_config("Transport-v0", n_robots=12), 2)
    assert result.run["completed"], result.run
    assert result.run["objects_delivered"] == 8


def _transporters(n_robots: int) -> tuple:
    """Fresh scripted transporters on the transport preset: the controller, its simulator, and the first
    observation."""
    config = swarm_env.scenario_config("Transport-v0", n_robots=n_robots)
    sim = Simulator(config)
    obs = sim.reset(0)
    controller = transporter.PairTransporter()
    controller.reset(Knowledge.from_config(config), sim.rng)
    return controller, sim, obs


def _pushing_pair(phase: int, target: tuple[float, float], lane: float) -> tuple:
    """Robot 0 (finder) and robot 1 (partner) pushing a container at ``target`` in ``lane``, the packets
    each last heard from the other, and what they sense at the start of an episode."""
    pair, _, obs = _transporters(2)
    pair.state[:] = transporter.PUSH
    pair.peer[:], pair.side[:], pair.lane[:] = [1, 0], [-1.0, 1.0], lane
    pair.phase[:] = phase
    pair.target[:] = target
    peer_msg = messages.empty_payload(2, pair.k.payload_size)
    peer_msg[:, messages.KIND] = messages.PARTNER, messages.HELP
    peer_msg[:, messages.PEER] = 0, 1
    peer_msg[:, messages.LANE] = lane
    return pair, peer_msg, np.ones(2, dtype=bool), Senses.read(obs, pair.k)


def _nothing_heard(n_robots: int, payload_size: int) -> messages.Heard:
    """An inbox with one empty slot per robot."""
    return messages.Heard(
        valid=np.zeros((n_robots, 1), dtype=bool), origin=np.full((n_robots, 1), -1),
        hops=np.zeros((n_robots, 1), dtype=int), payload=messages.empty_payload(n_robots, payload_size)[:, None],
        gps=np.zeros((n_robots, 1, 2)), ir=np.zeros((n_robots, 1, 8)),
    )


@pytest.mark.parametrize("hops", [0, 1])
def test_a_wanderer_answers_a_help_request_and_counts_it_if_a_relay_brought_it(hops):
    pair, _, obs = _transporters(2)
    payload = messages.empty_payload(2, pair.k.payload_size)[:, None, :]
    payload[1, 0, [messages.KIND, messages.X, messages.Y, messages.PEER]] = messages.HELP, 2.5, 2.5, -1
    heard = messages.Heard(
        valid=np.array([[False], [True]]), origin=np.array([[-1], [0]]), hops=np.array([[0], [hops]]),
        payload=payload, gps=np.zeros((2, 1, 2)), ir=np.zeros((2, 1, 8)),
    )
    senses = Senses.read(obs, pair.k)
    pair._wanderers(senses, heard, senses.blob_position(pair.k.object_radius))
    assert pair.state[1] == transporter.JOIN and pair.peer[1] == 0
    assert pair.stats() == {"relayed_help_answered": hops}


def test_a_robot_whose_peer_no_longer_pairs_with_it_lets_go():
    """A partner that gave up, or took another job, keeps talking, so silence never frees its finder: a
    finder waiting for it opens its slot to another partner, and a pusher whose peer names someone else, or
    has stopped asking, gives up."""
    pair, peer_msg, heard, _ = _pushing_pair(transporter.TO_LOADING, (3.0, 2.5), 0.0)
    pair.state[:] = transporter.WAIT, transporter.JOIN
    peer_msg[1, messages.PEER] = -1
    pair._pairs(peer_msg, heard)
    assert list(pair.state) == [transporter.WAIT, transporter.JOIN] and list(pair.peer) == [1, 0], (
        "a partner joining a finder that has not yet taken it stays"
    )
    peer_msg[0, messages.KIND] = 0.0
    pair._pairs(peer_msg, heard)
    assert pair.state[0] == transporter.WAIT and pair.peer[0] == -1, "the deserted finder waits for another"
    pair.state[:], pair.peer[:] = transporter.PUSH, [1, 0]
    peer_msg[0, messages.KIND], peer_msg[1, messages.PEER] = messages.PARTNER, 5
    pair._pairs(peer_msg, heard)
    assert pair.state[0] == transporter.PUSH and pair.peer[0] == 1
    assert pair.state[1] == transporter.WANDER and pair.peer[1] == -1, "the finder pairs with robot 5 now"


@pytest.mark.parametrize(("waited", "gives_up"), [(transporter.APPROACH_TIMEOUT - 1.0, False),
                                                 (transporter.APPROACH_TIMEOUT + 0.1, True)])
def test_a_finder_that_cannot_reach_its_container_gives_up_and_avoids_it(waited, gives_up):
    pair, _, obs = _transporters(2)
    pair.state[0], pair.target[0], pair.clock[0] = transporter.APPROACH, (4.0, 4.0), waited
    pair._finders(Senses.read(obs, pair.k), _nothing_heard(2, pair.k.payload_size))
    assert (pair.state[0] == transporter.WANDER) == gives_up
    assert (tuple(pair.avoid[0]) == (4.0, 4.0)) == gives_up


def test_a_stalled_pair_moves_to_the_next_lane_together():
    first = 0.0
    pair, peer_msg, heard, _ = _pushing_pair(transporter.TO_COLLECTION, (4.25, 3.0), first)
    pair.best_distance[:] = 0.0
    pair.stalled[:] = transporter.REROUTE_AFTER
    pair._pairs(peer_msg, heard)
    lanes = list(transporter.LANES)
    assert pair.lane[0] == lanes[(lanes.index(first) + 1) % len(lanes)], "the stalled finder changes lane"
    assert pair.lane[1] == first and pair.stalled[0] == 0.0
    peer_msg[1, messages.LANE] = pair.lane[0]
    pair._pairs(peer_msg, heard)
    assert pair.lane[1] == pair.lane[0], "the partner follows the lane its finder broadcasts"
    assert pair.stalled[1] == 0.0


def test_a_pair_stalled_away_from_the_circles_detours_to_either_side_in_turn_and_its_partner_follows():
    """Two touching containers need twice a pair's force: a pair stalled on its way to the loading circle
    turns its push line off the goal, first to one side and, stalled again, to the other (6.2, step 7)."""
    pair, peer_msg, heard, _ = _pushing_pair(transporter.TO_LOADING, (3.0, 2.5), 0.0)
    pair.best_distance[:] = 0.0
    pair.stalled[:] = transporter.REROUTE_AFTER
    pair._pairs(peer_msg, heard)
    assert pair.line_offset[0] == -transporter.DETOUR_ANGLE and pair.lane[0] == 0.0, "a detour, not a lane"
    assert pair.stalled[0] == 0.0 and pair.line_offset[1] == 0.0
    peer_msg[1, messages.DETOUR] = pair.line_offset[0]
    pair._pairs(peer_msg, heard)
    assert pair.line_offset[1] == pair.line_offset[0], "the partner follows the detour its finder broadcasts"
    pair.time += transporter.DETOUR_TIME + 0.1
    peer_msg[1, messages.DETOUR] = 0.0
    pair._pairs(peer_msg, heard)
    assert list(pair.line_offset) == [0.0, 0.0], "the detour ends after DETOUR_TIME"
    pair.best_distance[:] = 0.0
    pair.stalled[:] = transporter.REROUTE_AFTER
    pair._pairs(peer_msg, heard)
    assert pair.line_offset[0] == transporter.DETOUR_ANGLE, "the next detour goes to the other side"


def test_a_pair_stalled_near_the_loading_circle_changes_lane_instead_of_detouring():
    pair, peer_msg, heard, _ = _pushing_pair(transporter.TO_LOADING, (4.25, 1.4), 0.0)
    pair.best_distance[:] = 0.0
    pair.stalled[:] = transporter.REROUTE_AFTER
    pair._pairs(peer_msg, heard)
    assert pair.line_offset[0] == 0.0 and pair.lane[0] != 0.0


def test_a_regrouping_pair_on_a_detour_turns_its_push_line_off_the_goal():
    pair, _, _, _ = _pushing_pair(transporter.TO_LOADING, (3.0, 2.5), 0.0)
    goal = pair._goal_points()[0, transporter.TO_LOADING]
    straight = np.arctan2(goal[1] - 2.5, goal[0] - 3.0)
    pair.state[:] = transporter.REGROUP
    pair.line_angle[:] = straight
    pair.line_offset[:] = transporter.DETOUR_ANGLE
    pair._slots()
    assert pair.line_angle == pytest.approx([straight + transporter.DETOUR_ANGLE] * 2)


def test_a_finder_that_cannot_reach_its_slot_gives_up_on_that_container():
    finder, sim, obs = _transporters(1)
    finder.state[:], finder.target[:] = transporter.ALIGN, (2.5, 2.5)
    finder.clock[:] = transporter.ALIGN_TIMEOUT - 0.01
    senses, heard = Senses.read(obs, finder.k), messages.Heard.read(sim.radio.inbox)
    finder._finders(senses, heard)
    assert finder.state[0] == transporter.ALIGN
    finder.clock[:] = transporter.ALIGN_TIMEOUT + 0.01
    finder._finders(senses, heard)
    assert finder.state[0] == transporter.WANDER
    assert list(finder.avoid[0]) == [2.5, 2.5] and finder.avoid_until[0] > finder.time


def test_a_pair_that_touches_something_but_never_sees_its_container_gives_up():
    """Pushers that lost their container and push each other must not carry a phantom for ever."""
    pair, peer_msg, heard, senses = _pushing_pair(transporter.TO_LOADING, (2.5, 2.5), 0.0)
    unseen, touching = np.zeros(2, dtype=bool), np.ones(2, dtype=bool)

    def step(times: int) -> None:
        for _ in range(times):
            pair._update_target(senses, unseen, touching, senses.gps, peer_msg, heard)
            pair._pairs(peer_msg, heard)

    step(int(transporter.CARRY_UNSEEN / pair.k.dt))
    assert (pair.state == transporter.PUSH).all(), "still within the limit"
    step(2)
    assert (pair.state == transporter.WANDER).all()


def test_a_finder_takes_a_container_found_inside_the_loading_circle_straight_to_collection():
    """Robot 0 sees a container 0.3 m inside the loading circle, robot 1 one in the middle of the arena."""
    finder, sim, obs = _transporters(2)
    loading_x, loading_y = finder.goals[transporter.TO_LOADING]
    seen_at = np.array([(loading_x, loading_y + 0.3), (2.5, 2.5)])
    senses = dataclasses.replace(Senses.read(obs, finder.k), blob_seen=np.ones(2, dtype=bool))
    finder._wanderers(senses, messages.Heard.read(sim.radio.inbox), seen_at)
    assert list(finder.state) == [transporter.APPROACH] * 2
    assert list(finder.phase) == [transporter.TO_COLLECTION, transporter.TO_LOADING]


@pytest.mark.parametrize(("at", "loaded"), [((3.83, 1.03), False), ((4.1, 1.1), True)])
def test_a_pair_turns_for_collection_only_inside_the_true_loading_circle(at, loaded):
    """A pair's goal point is shifted sideways by its lane, but the loading circle is not: (3.83, 1.03) is
    0.36 m from the goal point of lane -0.2 and 0.505 m from the circle's centre, outside its 0.5 m radius."""
    pair, peer_msg, heard, _ = _pushing_pair(transporter.TO_LOADING, at, -0.2)
    pair._pairs(peer_msg, heard)
    expected = transporter.TO_COLLECTION if loaded else transporter.TO_LOADING
    assert list(pair.phase) == [expected, expected]


def test_a_partner_takes_its_finders_phase_from_the_broadcast_goal():
    """A finder that takes a container found near the collection circle straight there must not get a
    partner that pushes it towards the loading circle."""
    pair, peer_msg, heard, _ = _pushing_pair(transporter.TO_COLLECTION, (4.3, 3.5), 0.0)
    pair.phase[1] = transporter.TO_LOADING
    peer_msg[1, [messages.TX, messages.TY]] = pair._goal_points()[0, transporter.TO_COLLECTION]
    pair._pairs(peer_msg, heard)
    assert list(pair.phase) == [transporter.TO_COLLECTION, transporter.TO_COLLECTION]


def test_a_pair_sweeps_its_push_line_round_at_full_speed_and_inside_the_loading_circle():
    """From a push line 135 degrees off its goal the pair pushes at full push speed while the line turns
    LINE_TURN_RATE, a turn whose radius at that speed stays inside the loading circle (at half the rate it
    carried a container into the east wall; slowing down instead packed containers at the circle's edge)."""
    pair, _, _, senses = _pushing_pair(transporter.TO_COLLECTION, (4.25, 1.0), 0.0)
    goal = pair._goal_points()[0, transporter.TO_COLLECTION]
    start_angle = np.arctan2(goal[1] - 1.0, goal[0] - 4.25) - 3 * np.pi / 4
    pair.line_angle[:] = start_angle
    slot, line, _ = pair._slots()
    pair.line_angle[:] = start_angle
    in_slot = dataclasses.replace(senses, gps=slot, heading=np.arctan2(line[:, 1], line[:, 0]))
    peer = messages.Packet(
        payload=messages.empty_payload(2, pair.k.payload_size), gps=slot[::-1], ir=senses.ir,
        heard=np.ones(2, dtype=bool),
    )
    command = pair._command(np.zeros((2, pair.k.layout.size)), in_slot, peer)
    assert command.wheels.mean(axis=1) == pytest.approx([transporter.PUSH_SPEED] * 2, abs=1e-6)
    assert pair.line_angle - start_angle == pytest.approx([transporter.LINE_TURN_RATE * pair.k.dt] * 2)
    max_speed = swarm_env.scenario_config("Transport-v0", n_robots=2).robot.max_speed
    sweep_radius = transporter.PUSH_SPEED * max_speed / transporter.LINE_TURN_RATE
    assert sweep_radius < pair.loading_radius - 0.1


def test_a_regrouping_pair_keeps_its_push_line_and_a_forming_one_aims_at_the_goal():
    """A regroup in the middle of the sweep at the loading circle must resume the sweep, not point the
    line straight at the collection circle (which carried a never-loaded container there)."""
    pair, _, _, _ = _pushing_pair(transporter.TO_COLLECTION, (4.0, 1.0), 0.0)
    goal = pair._goal_points()[0, transporter.TO_COLLECTION]
    aligned_angle = np.arctan2(goal[1] - 1.0, goal[0] - 4.0)
    pair.state[:] = transporter.REGROUP
    pair.line_angle[:] = aligned_angle - 2.0
    pair._slots()
    assert pair.line_angle == pytest.approx([aligned_angle - 2.0] * 2)
    pair.state[:] = transporter.JOIN
    pair._slots()
    assert pair.line_angle == pytest.approx([aligned_angle] * 2)


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(10))
def test_twelve_transporters_complete_every_seed(seed):
    """12 robots complete in every one of 10 seeds within the 2 h cap of the transport presets (more than the
    task's default 1 h cap, see docs/tasks.md)."""
    config = swarm_env.scenario_config("Transport-v0", n_robots=12, max_time=7200.0)
    assert run_episode(config, seed).run["completed"]


def _scattered_bookkeeping(monkeypatch, scenario: str, task_class: type, arena: float, seed: int, steps: int):
    """Step a kernel task and a numpy twin over objects scattered afresh across the arena each step, so
    they enter the zones in every order; asserts the rewards and completion agree and yields both tasks
    after each step."""
    sim = Simulator(swarm_env.scenario_config(scenario))
    sim.reset(0)
    rng = np.random.default_rng(seed)
    tasks = [task_class(), task_class()]
    for task in tasks:
        task.reset(sim.task_view)
    for step in range(steps):
        sim.world.object_pos = rng.uniform(0.0, arena, sim.world.object_pos.shape)
        sim.time = step * 0.064
        rewards = []
        for task, enabled in zip(tasks, (True, False), strict=True):
            monkeypatch.setattr(compiled, "ENABLED", enabled)
            rewards.append(task.step(sim.task_view))
        assert np.array_equal(*rewards)
        assert np.array_equal(tasks[0].delivery_time, tasks[1].delivery_time, equal_nan=True)
        assert tasks[0].completed == tasks[1].completed
        yield tasks


def test_the_compiled_transport_bookkeeping_equals_the_numpy_reference(monkeypatch):
    """Containers scattered afresh each step: the same loads, collections, times and rewards both ways."""
    partial = False
    for fast, reference in _scattered_bookkeeping(monkeypatch, "Transport-v0", transport.TransportTask, 5.0, 5, 400):
        assert np.array_equal(fast.loaded, reference.loaded)
        assert np.array_equal(fast.collected, reference.collected)
        partial |= reference.loaded.sum() > reference.collected.sum() > 0
    assert partial and reference.completed


def test_the_compiled_foraging_bookkeeping_equals_the_numpy_reference(monkeypatch):
    """Cylinders scattered afresh each step: the same deliveries, times, rewards and completion both ways."""
    for fast, reference in _scattered_bookkeeping(monkeypatch, "Foraging-v0", foraging.ForagingTask, 1.5, 13, 300):
        assert np.array_equal(fast.delivered, reference.delivered)
        assert reference.completed == bool(reference.delivered.all())
    assert reference.completed


_TRANSPORTER_MEMORY = (
    "state", "clock", "unseen", "peer_silent", "target", "last_gps", "sees", "pair_blind", "pair_unseen", "phase",
    "peer", "side", "ready", "lag", "line_angle", "lane", "best_distance", "stalled", "avoid", "avoid_until",
    "time", "relayed_answers",
)


_FORAGER_MEMORY = ("state", "target", "clock", "unseen", "detour", "best_depth", "stalled")


def _differences(a: object, b: object, memory: tuple[str, ...]) -> list[str]:
    """The memory fields in which two controllers differ, bit for bit."""
    return [name for name in memory if np.asarray(getattr(a, name)).tobytes() != np.asarray(getattr(b, name)).tobytes()]


def _lock_step(monkeypatch, config: ScenarioConfig, seed: int, steps: int, make: Callable, memory: tuple) -> list:
    """Step one run with a controller from ``make`` on each compiled path (the one-kernel step, where
    ``compiled.LIBM_MATH`` lets this machine take it, and the split one) while another reads the same
    observations and inboxes on numpy; asserts that commands, payloads and memories match at every step
    and returns the first compiled controller's memories, step by step."""
    sim = Simulator(config)
    obs = sim.reset(seed)
    one_kernel = (True, False) if compiled.LIBM_MATH else (False,)
    fast = {path: make() for path in one_kernel}
    reference = make()
    for controller in (*fast.values(), reference):
        controller.reset(Knowledge.from_config(config), sim.rng)
    history = []
    for step in range(steps):
        monkeypatch.setattr(compiled, "ENABLED", False)
        expected = reference.act(obs, sim.radio.inbox)
        monkeypatch.setattr(compiled, "ENABLED", True)
        for path, controller in fast.items():
            monkeypatch.setattr(compiled, "LIBM_MATH", path)
            command = controller.act(obs, sim.radio.inbox)
            assert command.wheels.tobytes() == expected.wheels.tobytes(), (step, path)
            assert command.payload.tobytes() == expected.payload.tobytes(), (step, path)
            assert _differences(controller, reference, memory) == [], (step, path)
        history.append({name: np.copy(getattr(fast[one_kernel[0]], name)) for name in memory})
        obs, *_ = sim.step(expected.wheels, expected.payload)
        if sim.task.completed:
            break
    return history


def test_the_compiled_transporter_equals_the_numpy_reference_step_by_step(monkeypatch):
    """The kernels and numpy match on a run with relay bridges, which takes robots through every state of
    the pair protocol."""
    faults = [{"device": "gps", "mode": "noise", "onset": "uniform", "onset_time": 60.0, "count": 6}]
    config = swarm_env.scenario_config("Transport-v0", n_robots=12, faults=faults, detector={"recovery": "bridge"})
    history = _lock_step(monkeypatch, config, 11, 3300, transporter.PairTransporter, _TRANSPORTER_MEMORY)
    visited = set(np.concatenate([memory["state"] for memory in history]).tolist())
    assert visited == set(range(len(transporter_rules.STATE_NAMES)))


def test_the_compiled_forager_equals_the_numpy_reference_step_by_step(monkeypatch):
    """The kernels and numpy match on a foraging run with faulty robots pushed aside, to completion, through
    every state and the stall watch's detours."""
    faults = [{"device": "gps", "mode": "noise", "count": 3, "onset": "fixed", "onset_time": 0.0}]
    config = swarm_env.scenario_config(
        "Foraging-v0", n_robots=10, radio={"range": 2.2}, faults=faults, detector={"recovery": "push"}
    )
    history = _lock_step(monkeypatch, config, 3, 3000, forager.Forager, _FORAGER_MEMORY)
    visited = set(np.concatenate([memory["state"] for memory in history]).tolist())
    assert visited == set(range(len(forager_rules.STATE_NAMES)))
    assert any(np.count_nonzero(memory["detour"]) for memory in history), "a blocked push turned its line"


@pytest.mark.parametrize("hops", [0, 1])
def test_the_compiled_transporter_answers_a_help_request_as_the_numpy_reference_does(monkeypatch, hops):
    """Robot 1 hears robot 0's help request (through a relay when ``hops`` is 1) and joins it, on both
    paths alike, counting the relayed answer."""
    config = swarm_env.scenario_config("Transport-v0", n_robots=2)
    sim = Simulator(config)
    obs = sim.reset(0)
    inbox = radio.Inbox(2, 1, radio.content_width(config.radio.payload_size))
    inbox.valid[1, 0] = True
    inbox.header[1, 0, [radio.TX, radio.RX, radio.ORIGIN, radio.HOPS]] = (1 - hops, 1, 0, hops)
    columns = radio.PAYLOAD_START + np.array([messages.KIND, messages.X, messages.Y, messages.PEER])
    inbox.content[1, 0, columns] = messages.HELP, 2.5, 2.5, -1
    controllers = []
    for enabled in (True, False):
        monkeypatch.setattr(compiled, "ENABLED", enabled)
        controller = transporter.PairTransporter()
        controller.reset(Knowledge.from_config(config), sim.rng)
        controller.act(obs, inbox)
        assert controller.state[1] == transporter.JOIN and controller.peer[1] == 0
        assert controller.stats() == {"relayed_help_answered": hops}
        controllers.append(controller)
    assert _differences(*controllers, _TRANSPORTER_MEMORY) == []


@pytest.mark.parametrize(("state", "kind", "says"), [
    (transporter.WAIT, 0.0, 0.0), (transporter.PUSH, messages.PARTNER, 5.0), (transporter.PUSH, messages.PARTNER, 0.0),
])
def test_the_compiled_transporter_lets_a_deserter_go_as_the_numpy_reference_does(monkeypatch, state, kind, says):
    """Robot 0, a finder paired with robot 1, hears robot 1 say ``kind`` about robot ``says``: a wanderer's
    empty packet frees a waiting finder's slot, a partner naming another robot makes a pusher give up, and
    one naming robot 0 keeps the pair; both paths alike."""
    config = swarm_env.scenario_config("Transport-v0", n_robots=2)
    sim = Simulator(config)
    obs = sim.reset(0)
    inbox = radio.Inbox(2, 1, radio.content_width(config.radio.payload_size))
    inbox.valid[0, 0] = True
    inbox.header[0, 0, [radio.TX, radio.RX, radio.ORIGIN, radio.HOPS]] = (1, 0, 1, 0)
    columns = radio.PAYLOAD_START + np.array([messages.KIND, messages.X, messages.Y, messages.PEER])
    inbox.content[0, 0, columns] = kind, 2.5, 2.5, says
    controllers = []
    for enabled in (True, False):
        monkeypatch.setattr(compiled, "ENABLED", enabled)
        controller = transporter.PairTransporter()
        controller.reset(Knowledge.from_config(config), sim.rng)
        controller.state[0], controller.peer[0], controller.side[0] = state, 1, -1.0
        controller.target[0] = 2.5, 2.5
        controller.act(obs, inbox)
        kept = says == 0.0 and kind == messages.PARTNER
        assert (controller.peer[0] == 1) == kept
        assert (controller.state[0] == transporter.WANDER) == (state != transporter.WAIT and not kept)
        controllers.append(controller)
    assert _differences(*controllers, _TRANSPORTER_MEMORY) == []
