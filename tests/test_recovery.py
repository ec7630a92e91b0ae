"""Recovery after an announcement: shutdown, push aside, relay bridge."""

from __future__ import annotations

import json
from types import SimpleNamespace

import numpy as np
import pytest

from swarm_env.errors import ConfigError
from swarm_env.physics.zones import ZoneMap
from swarm_env.recovery import END_REASONS, PushAside, push_aside
from swarm_env.registry import scenario_config
from swarm_env.robot import epuck
from swarm_env.simulator import Simulator
from swarm_env.train.episode import run_episode

# Robots 0 and 2 are 0.6 m apart, out of each other's 0.4 m range; 1 and 3 sit between them.
BRIDGE_STARTS = ((0.5, 0.5, 0.0), (0.8, 0.5, 0.0), (1.1, 0.5, 0.0), (0.8, 0.75, 0.0))


def _bridge_config(recovery="bridge", **overrides):
    return scenario_config(
        "Wander-v0", n_robots=4, starts=BRIDGE_STARTS, detector={"recovery": recovery},
        faults=[{"device": "gps", "mode": "bias", "magnitude": 1.0, "robots": (1,)}], **overrides,
    )


def _bridge_sim(**overrides):
    config = _bridge_config(**overrides)
    sim = Simulator(config)
    sim.reset(0)
    return sim


def _relayed_from_0_at_2(sim):
    inbox = sim.radio.inbox
    mine = inbox.valid[2] & (inbox.origin[2] == 0)
    return mine.any() and bool((inbox.sender[2][mine] == 1).all() and (inbox.hops[2][mine] == 1).all())


def test_relay_bridge_carries_packets_beyond_range_until_its_battery_is_empty():
    sim = _bridge_sim()
    assert not _relayed_from_0_at_2(sim)
    for _ in range(20):
        sim.step(np.zeros((4, 2)))
    assert sim.detector.announced.tolist() == [False, True, False, False]
    assert sim.halted[1] and sim.powered[1] and not sim.shut_down[1]
    assert _relayed_from_0_at_2(sim)
    relayed = sim.ground_truth()["inbox_relayed"]
    assert relayed[0] > 0 and relayed[2] > 0 and relayed[1] == 0, "0 and 2 hear each other only through 1"
    assert 1 not in sim.radio.inbox.origin[sim.radio.inbox.valid], "the bridge relays but sends nothing of its own"
    position = sim.world.robot_pos[1].copy()
    for _ in range(20):
        sim.step(np.array([[0.0, 0.0], [1.0, 1.0], [0.0, 0.0], [0.0, 0.0]]))
    assert np.allclose(sim.world.robot_pos[1], position, atol=1e-3), "a bridge ignores wheel commands"


def test_the_run_row_counts_packets_that_came_through_the_bridge():
    bridged = run_episode(_bridge_config(max_time=5.0), 0).run
    assert bridged["relayed_packets"] > 0
    shut_down = run_episode(_bridge_config("shutdown", max_time=5.0), 0).run
    assert shut_down["relayed_packets"] == 0


def test_a_flat_bridge_stops_relaying():
    sim = _bridge_sim(energy={"capacity_wh": 0.0005})
    for _ in range(40):
        sim.step(np.zeros((4, 2)))
    assert not sim.powered[1]
    assert not _relayed_from_0_at_2(sim)


def test_push_aside_moves_faulty_robots_to_the_walls():
    gaps = {}
    for recovery in ("shutdown", "push"):
        config = scenario_config(
            "Foraging-v0", faults=[{"device": "gps", "count": 3}], detector={"recovery": recovery},
            radio={"range": 2.2}, max_time=60.0,
        )
        gaps[recovery] = np.median([gap for seed in (0, 2, 4) for gap in _final_wall_gaps(config, seed)])
    assert gaps["push"] < 0.06
    assert gaps["shutdown"] > 2 * gaps["push"]


@pytest.mark.parametrize("faulty_at", [(2.5, 1.8), (1.7, 2.4)])
@pytest.mark.parametrize("error", [-0.03, -0.02, 0.02, 0.03])
def test_a_push_from_an_estimate_a_few_centimetres_off_still_gets_its_robot_to_the_wall(faulty_at, error):
    """The mitigator's estimate is off sideways by about what the signal-strength distance gives; a push
    steered on the push line as well as on its front IR sensors slid off the robot within a metre and drove on
    to the wall alone."""
    config = scenario_config(
        "Transport-v0", n_robots=2, faults=(), detector={"recovery": "push"},
        starts=((*faulty_at, 0.0), (faulty_at[0] - 0.3, faulty_at[1] + 0.05, 0.0)),
    )
    sim = Simulator(config)
    sim.reset(0)
    sim.shutdown([0])
    push = PushAside(config)
    push.assign(sim.swarm_view, 1, 0)
    estimate = sim.world.robot_pos[0] + (0.0, error)
    push.target[0] = push.felt[0] = estimate
    push.direction[0], push.wall[0] = push.push_towards(estimate)
    while len(push.busy()):
        robots, commands = push.act(sim.swarm_view)
        wheels = np.zeros((2, 2))
        wheels[robots] = commands
        sim.step(wheels)
    x, y = sim.world.robot_pos[0]
    gap = min(x, y, config.arena_size - x, config.arena_size - y) - config.robot.radius
    assert push.ended_by == {1: "wall"} and gap < 0.03


def test_removal_lifts_announced_robots_out_of_the_arena_and_out_of_everyone_s_way():
    config = scenario_config(
        "Foraging-v0", faults=[{"device": "gps", "count": 3}], detector={"recovery": "remove"},
        radio={"range": 2.2}, max_time=20.0,
    )
    sim = Simulator(config)
    sim.reset(0)
    while not sim.shut_down.any():
        sim.step(np.zeros((config.n_robots, 2)))
    first = np.flatnonzero(sim.shut_down)
    distance = sim.distance[first].copy()
    for _ in range(200):
        sim.step(np.ones((config.n_robots, 2)))
    assert set(np.flatnonzero(sim.shut_down)) == set(sim.faults.robot), "all three are caught"
    removed = np.flatnonzero(sim.shut_down)
    pos, size = sim.world.robot_pos, config.arena_size
    inside = (pos > 0.0).all(axis=1) & (pos < size).all(axis=1)
    assert not inside[removed].any() and inside[~sim.shut_down].all()
    assert (pos[removed, 1] < -0.4).all(), "parked beyond the reach of every sensor inside the walls"
    gaps = np.hypot(*(pos[removed][:, None, :] - pos[removed][None, :, :]).transpose(2, 0, 1))
    assert gaps[~np.eye(len(removed), dtype=bool)].min() > 2 * config.robot.radius, "each has its own spot"
    assert np.array_equal(sim.distance[first], distance), "the lift is not travel"
    events = [e for e in sim.events if e.kind == "shutdown"]
    assert {e.device for e in events} == {"remove"} and not any(e.kind == "mitigation" for e in sim.events)


def test_a_removed_robot_is_no_obstacle():
    # Robot 1 sits in robot 0's path, braked with the full motor force (shoved, it slows robot 0 to
    # under 0.6 of its speed); once removed, robot 0 drives through where it stood at full speed.
    config = scenario_config(
        "Wander-v0", n_robots=3, starts=((0.3, 0.75, 0.0), (0.5, 0.75, 0.0), (0.5, 1.2, 0.0)),
        faults=[{"device": "gps", "mode": "bias", "magnitude": 1.0, "robots": (1,)}],
        detector={"recovery": "remove"}, radio={"range": 2.2}, robot={"unpowered_hold": 1.0},
    )
    sim = Simulator(config)
    sim.reset(0)
    while not sim.shut_down[1]:
        sim.step(np.zeros((3, 2)))
    for _ in range(100):
        sim.step(np.array([[1.0, 1.0], [0.0, 0.0], [0.0, 0.0]]))
    free_run = 0.3 + 100 * config.dt * config.robot.max_speed
    assert sim.world.robot_pos[0, 0] > free_run - 0.01, "robot 0 drove on at full speed"
    assert sim.world.max_penetration() < 0.005


def _braked_push(recovery):
    """Robot 1, braked with the full motor force, is announced at once; robot 0 pushes it towards the bottom
    wall and, in tandem, robot 2 pushes robot 0 (robot 3 is too far away to be chosen)."""
    config = scenario_config(
        "Wander-v0", n_robots=4, starts=((0.75, 0.45, 0.0), (0.75, 0.75, 0.0), (0.5, 0.75, 0.0), (1.3, 1.3, 0.0)),
        faults=[{"device": "gps", "mode": "bias", "magnitude": 1.0, "robots": (1,)}],
        detector={"recovery": recovery}, radio={"range": 2.2}, robot={"unpowered_hold": 1.0},
    )
    sim = Simulator(config)
    sim.reset(0)
    ended, nearest = None, np.inf
    for _ in range(round(40.0 / config.dt)):
        sim.step(np.zeros((4, 2)))
        if ended is None and any(e.kind == "mitigation_end" for e in sim.step_events):
            ended = sim.time
        nearest = min(nearest, float(np.hypot(*(sim.world.robot_pos[2] - sim.world.robot_pos[0]))))
    return sim, ended, nearest


def test_a_helper_pushing_the_mitigator_from_behind_moves_a_braked_robot_faster():
    alone, alone_end, _ = _braked_push("push")
    tandem, tandem_end, nearest = _braked_push("tandem")
    helpers = [(e.robot, e.by) for e in tandem.events if e.kind == "push_helper"]
    assert helpers == [(1, 2)] and not any(e.kind == "push_helper" for e in alone.events)
    assert [(e.robot, e.by) for e in tandem.events if e.kind == "mitigation"] == [(1, 0)]
    assert nearest < 2 * tandem.config.robot.radius + 0.005, "the helper touched the mitigator"
    for sim in (alone, tandem):
        assert [e.device for e in sim.events if e.kind == "mitigation_end"] == ["wall"]
        y = sim.world.robot_pos[1, 1]
        assert 1.5 - y - sim.config.robot.radius < 0.02, "both pushes reach the wall"
        assert not len(sim.mitigation.busy()), "helper and mitigator are let go"
        assert sim.world.max_penetration() < 0.005
    assert tandem_end < 0.85 * alone_end


def test_tandem_needs_a_mitigation_that_takes_helpers():
    config = scenario_config("Wander-v0", n_robots=4, detector={"recovery": "tandem"})

    class Alone:
        def assign(self, view, mitigator, faulty):
            pass

    with pytest.raises(ConfigError, match="mitigation"):
        Simulator(config, mitigation=Alone())


def test_each_push_job_s_end_is_logged_with_where_it_left_its_robot():
    config = scenario_config(
        "Foraging-v0", faults=[{"device": "gps", "count": 3}], detector={"recovery": "push"},
        radio={"range": 2.2}, max_time=60.0,
    )
    result = run_episode(config, 0)
    events = json.loads(result.run["events"])
    starts = {(e["robot"], e["by"]): e["time"] for e in events if e["kind"] == "mitigation"}
    ends = {(e["robot"], e["by"]): e["time"] for e in events if e["kind"] == "mitigation_end"}
    assert len(starts) == 3 and set(ends) == set(starts), "every job that began ended, with the same two robots"
    assert all(ends[job] > starts[job] for job in starts)
    pushed = {row["robot"]: row for row in result.robots if not np.isnan(row["push_end_s"])}
    assert {robot for robot, _ in starts} == set(pushed)
    reasons = {(e["robot"], e["by"]): e["device"] for e in events if e["kind"] == "mitigation_end"}
    assert set(reasons.values()) <= set(END_REASONS)
    assert all(pushed[robot]["push_end_reason"] == reason for (robot, _), reason in reasons.items())
    assert result.run["pushes_ended"] == 3
    assert result.run["pushes_to_wall"] == sum(row["push_wall_gap_m"] < 0.03 for row in pushed.values())
    assert all(-0.005 <= row["push_wall_gap_m"] < 0.75 for row in pushed.values()), "at most pymunk's overlap"
    # Replay the run to the first job's end: the job lets go at the start of the next step, and the gap is
    # the pushed robot's true one then.
    from swarm_env.agents.base import Knowledge
    from swarm_env.train.episode import controller_for

    sim = Simulator(config)
    obs = sim.reset(0)
    controller = controller_for(config.task)
    controller.reset(Knowledge.from_config(config), sim.rng)
    first_end = min(ends.values())
    robot = next(job[0] for job, t in ends.items() if t == first_end)
    while sim.time < first_end - 1e-9:
        command = controller.act(obs, sim.radio.inbox)
        obs, *_ = sim.step(command.wheels, command.payload)
    x, y = sim.world.robot_pos[robot]
    gap = min(x, y, config.arena_size - x, config.arena_size - y) - config.robot.radius
    assert np.isnan(sim.push_gap[robot])
    command = controller.act(obs, sim.radio.inbox)
    sim.step(command.wheels, command.payload)
    assert sim.push_gap[robot] == gap
    assert result.robots[robot]["push_wall_gap_m"] == gap


def _transport_push_aside(clearance):
    config = scenario_config("Transport-v0", detector={"recovery": "push", "push_clearance": clearance})
    return config, PushAside(config)


def test_push_aside_without_clearance_pushes_straight_at_the_nearest_wall():
    _, push = _transport_push_aside(0.0)
    for estimate, wall in (((4.6, 1.0), (1.0, 0.0)), ((0.3, 2.0), (-1.0, 0.0)), ((2.0, 4.8), (0.0, 1.0))):
        direction, normal = push.push_towards(np.array(estimate))
        assert direction.tolist() == list(wall) and normal.tolist() == list(wall)


def test_push_aside_keeps_the_pushed_robot_clear_of_the_task_zones():
    config, push = _transport_push_aside(0.3)
    zones = ZoneMap(config.zones, 0.5)
    r = config.robot.radius
    for estimate in ((4.6, 1.0), (4.9, 0.4), (3.9, 4.7), (4.5, 2.5)):
        estimate = np.array(estimate)
        direction, normal = push.push_towards(estimate)
        assert direction @ normal >= 0.5 - 1e-9, "a push reaches its wall within 60 degrees of the normal"
        # Where the pushed robot comes to rest: on the push line, one radius off the wall.
        gap = (config.arena_size - estimate @ normal if normal.sum() > 0 else -(estimate @ normal)) - r
        rest = estimate + direction * gap / (direction @ normal)
        assert zones.distance(rest[None, :]).min() >= 0.3 - 0.01
    direction, normal = push.push_towards(np.array((4.5, 2.5)))
    assert direction.tolist() == [1.0, 0.0], "a wall spot already clear is pushed at straight"


@pytest.mark.parametrize(("clearance", "wall"), [(0.3, "south"), (0.0, "east")])
def test_a_robot_caught_beside_the_loading_circle_is_pushed_clear_of_it(clearance, wall):
    # Robot 1 sits just east of the loading circle: the east wall beside it is 0.21 m from the circle.
    config = scenario_config(
        "Transport-v0", n_robots=3, starts=((4.55, 0.95, 0.0), (4.8, 0.75, 0.0), (4.65, 1.1, 0.0)),
        faults=[{"device": "gps", "mode": "bias", "magnitude": 1.0, "robots": (1,)}],
        detector={"recovery": "push", "push_clearance": clearance},
    )
    sim = Simulator(config)
    sim.reset(0)
    while sim.time < 60.0:
        sim.step(np.zeros((3, 2)))
    assert sim.shut_down.tolist() == [False, True, False]
    x, y = sim.world.robot_pos[1]
    r = config.robot.radius
    at_wall = {"south": y - r, "east": config.arena_size - x - r}[wall]
    assert at_wall < 0.04, f"robot 1 rests at ({x:.3f}, {y:.3f}), not at the {wall} wall"
    clear = ZoneMap(config.zones, 0.5).distance(sim.world.robot_pos[1:2]).min()
    assert (clear >= 0.3) == (clearance > 0), f"robot 1 rests {clear:.3f} m from the loading circle"


def _pushing(retries, felt_ago, gps=(1.0, 0.75), ir_front=0.0):
    """A push-aside job in its push phase on a 1.5 m arena: mitigator 0 pushes east from ``gps``, last
    touched its robot (felt at (1.3, 0.75)) ``felt_ago`` seconds ago, its ps0 reading ``ir_front``; and
    the fake view its ``act`` reads."""
    push = PushAside(scenario_config("Wander-v0", detector={"recovery": "push", "push_retries": retries}))
    now = 10.0
    push.robot, push.target = np.array([0]), np.array([[1.1, 0.75]])
    push.direction, push.wall = np.array([[1.0, 0.0]]), np.array([[1.0, 0.0]])
    push.phase, push.since, push.started = np.array([push_aside.PUSH]), np.array([now]), np.array([now - 5.0])
    push.best = np.array([0.4])
    push.felt, push.felt_at, push.touched = np.array([[1.3, 0.75]]), np.array([now - felt_ago]), np.array([True])
    push.tries = np.array([retries])
    ir = np.zeros((1, 8))
    ir[0, 0] = ir_front
    inbox = SimpleNamespace(valid=np.zeros((1, 4), dtype=bool), content=np.zeros((1, 4, 20)))
    view = SimpleNamespace(time=now, gps=np.array([gps]), compass=np.array([0.0]), ir=ir, camera=np.zeros((1, 3)),
                           inbox=inbox, powered=np.array([True]), halted=np.array([False]))
    return push, view


def test_each_push_job_says_why_it_ended():
    at_wall = (1.5 - 3 * 0.0375, 0.75)
    push, sim = _pushing(retries=0, felt_ago=0.5, gps=at_wall, ir_front=0.5)
    push.act(sim)
    assert push.ended_by == {0: "wall"}
    push, sim = _pushing(retries=0, felt_ago=0.5)
    push.since[:] = sim.time - 4.5
    push.act(sim)
    assert push.ended_by == {0: "stall"}, "no progress towards the wall for 4 s"
    push, sim = _pushing(retries=0, felt_ago=0.5)
    push.started[:] = sim.time - push.timeout - 1.0
    push.act(sim)
    assert push.ended_by == {0: "timeout"}
    push, sim = _pushing(retries=0, felt_ago=0.5)
    sim.powered[0] = False
    push.act(sim)
    assert push.ended_by == {0: "stopped"} and not len(push.busy())
    push, sim = _pushing(retries=0, felt_ago=0.5)
    push.act(sim)
    assert push.ended_by == {} and push.phase.tolist() == [push_aside.PUSH], "a push under way has no end yet"


def test_a_push_that_lost_its_robot_starts_again_from_where_it_last_felt_it():
    push, sim = _pushing(retries=2, felt_ago=push_aside.LOST_AFTER + 0.1)
    push.act(sim)
    assert push.phase.tolist() == [push_aside.APPROACH] and push.tries.tolist() == [1]
    assert push.target.tolist() == [[1.3, 0.75]] and push.started.tolist() == [10.0]
    direction, wall = push.push_towards(np.array([1.3, 0.75]))
    assert push.direction.tolist() == [direction.tolist()] and push.wall.tolist() == [wall.tolist()]
    for retries, felt_ago in ((0, push_aside.LOST_AFTER + 0.1), (2, push_aside.LOST_AFTER - 0.1)):
        push, sim = _pushing(retries=retries, felt_ago=felt_ago)
        push.act(sim)
        assert push.phase.tolist() == [push_aside.PUSH], "no retries left, or the robot was felt just now"


def test_a_push_that_reaches_the_wall_alone_starts_again_but_one_with_its_robot_ends():
    at_wall = (1.5 - 3 * 0.0375, 0.75)
    push, sim = _pushing(retries=1, felt_ago=0.5, gps=at_wall)
    push.act(sim)
    assert push.phase.tolist() == [push_aside.APPROACH] and push.tries.tolist() == [0]
    push, sim = _pushing(retries=1, felt_ago=0.5, gps=at_wall, ir_front=0.5)
    push.act(sim)
    assert push.phase.tolist() == [push_aside.BACK_OFF], "the robot is in front of it at the wall: done"
    assert push.felt == pytest.approx(
        np.array([[at_wall[0] + 0.075 * np.cos(epuck.IR_BEARING[0]), 0.75 + 0.075 * np.sin(epuck.IR_BEARING[0])]])
    ), "felt two radii out along ps0"
    push, sim = _pushing(retries=1, felt_ago=0.5, gps=at_wall, ir_front=0.5)
    sim.camera[0] = (1.0, 0.1, 0.9)
    push.act(sim)
    assert push.phase.tolist() == [push_aside.APPROACH], "what it touches under a close red blob is an object"
    push, sim = _pushing(retries=1, felt_ago=0.5, gps=at_wall, ir_front=0.5)
    sim.inbox.valid[0, 2] = True
    sim.inbox.content[0, 2, :2] = (at_wall[0] + 0.07, 0.77)
    push.act(sim)
    assert push.phase.tolist() == [push_aside.APPROACH], "what it touches where a packet puts its sender is that robot"


def test_zone_distance_is_zero_inside_and_the_gap_to_the_edge_outside():
    zones = ZoneMap(scenario_config("Foraging-v0").zones + scenario_config("Transport-v0").zones, 0.5)
    strip, loading = zones.zones[0], zones.zones[1]
    points = np.array([strip.center, (strip.center[0], strip.center[1] + 0.5), loading.center,
                       (loading.center[0] - 1.0, loading.center[1])])
    distance = zones.distance(points)
    assert distance[0, 0] == 0.0 and distance[2, 1] == 0.0
    assert np.isclose(distance[1, 0], 0.5 - strip.size[1] / 2)
    assert np.isclose(distance[3, 1], 1.0 - loading.radius)


def test_zone_containment_is_the_same_for_an_arena_of_one_shape_and_of_both():
    """``contains`` skips the shape an arena lacks; each zone's column must not depend on its company."""
    strips, circles = scenario_config("Foraging-v0").zones, scenario_config("Transport-v0").zones
    both = ZoneMap(strips + circles, 0.5)
    points = np.random.default_rng(1).uniform(0.0, 5.0, size=(400, 2))
    mixed = both.contains(points)
    assert mixed.any(axis=0).all() and not mixed.all(axis=0).any(), "every zone holds some points, not all"
    assert np.array_equal(ZoneMap(strips, 0.5).contains(points), mixed[:, : len(strips)])
    assert np.array_equal(ZoneMap(circles, 0.5).contains(points), mixed[:, len(strips) :])


def _final_wall_gaps(config, seed):
    from swarm_env.agents.base import Knowledge
    from swarm_env.train.episode import controller_for

    sim = Simulator(config)
    obs = sim.reset(seed)
    controller = controller_for(config.task)
    controller.reset(Knowledge.from_config(config), sim.rng)
    while sim.time < 40.0:
        command = controller.act(obs, sim.radio.inbox)
        obs, *_ = sim.step(command.wheels, command.payload)
    faulty = [f["robot"] for f in sim.faults.truth()]
    x, y = sim.world.robot_pos[faulty].T
    size = config.arena_size
    return list(np.minimum(np.minimum(x, size - x), np.minimum(y, size - y)) - config.robot.radius)


def test_without_shutdown_faulty_robots_keep_moving():
    config = scenario_config(
        "Foraging-v0", faults=[{"device": "gps", "count": 3}], detector={"recovery": "none"},
        radio={"range": 2.2}, max_time=30.0,
    )
    result = run_episode(config, 0)
    faulty = [r for r in result.robots if r["fault_device"]]
    assert result.run["faults_detected"] == 3
    assert all(r["shutdown_s"] != r["shutdown_s"] for r in faulty)
    assert all(r["distance_m"] > 0.5 for r in faulty)


def _held_with(sim, robot):
    """The force with which ``robot``'s stopped wheels resist a push, as a fraction of the motor force."""
    pivot, _ = sim.world._drive_joints[robot]
    return pivot.max_force / sim.config.robot.motor_force


@pytest.mark.parametrize("recovery, hold", [("shutdown", "stopped_hold"), ("bridge", "stopped_hold"),
                                            ("push", "unpowered_hold")])
def test_a_stopped_robot_brakes_and_one_to_be_pushed_is_switched_off(recovery, hold):
    """A robot shut down or bridging holds its wheels at zero with the full motor force, as a Webots e-puck
    does; one that a mitigator will push has its motors switched off, so one robot can move it."""
    sim = _bridge_sim(recovery=recovery, robot={"stopped_hold": 0.9, "unpowered_hold": 0.3})
    while not (sim.shut_down[1] or sim.halted[1]):
        sim.step(np.zeros((4, 2)))
    assert _held_with(sim, 1) == pytest.approx(getattr(sim.config.robot, hold))
    assert _held_with(sim, 0) == pytest.approx(1.0), "a working robot keeps its full motor force"


def test_a_fault_that_shuts_its_robot_down_at_onset_needs_no_detector():
    """Chapter 7's shutdown baseline: the faulty robot is switched off when its fault begins, braked, with no
    detector and no announcement."""
    config = scenario_config(
        "Wander-v0", n_robots=4, starts=BRIDGE_STARTS,
        faults=[{"device": "gps", "mode": "noise", "robots": (1,), "onset_time": 1.0, "shutdown_at_onset": True}],
    )
    sim = Simulator(config)
    sim.reset(0)
    while sim.time < 1.0 - 1e-9:
        assert not sim.shut_down.any()
        sim.step(np.ones((4, 2)))
    sim.step(np.ones((4, 2)))
    assert sim.shut_down.tolist() == [False, True, False, False] and not sim.powered[1]
    assert sim.detector is None and sim.events == []
    assert _held_with(sim, 1) == pytest.approx(config.robot.stopped_hold)
    with pytest.raises(ConfigError, match=r"faults\[gps\]\.shutdown_at_onset"):
        scenario_config("Wander-v0", faults=[{"device": "gps", "count": 1, "shutdown_at_onset": 1}])


def test_the_announcer_takes_the_job_when_free_else_the_nearest_free_robot_in_range():
    from swarm_env.recovery.assignment import choose_mitigator

    positions = np.array([[1.0, 1.0], [1.3, 1.0], [1.1, 1.0], [3.0, 3.0]])
    announcer = np.array([3, -1, -1, -1])
    free = np.array([False, True, True, True])
    assert choose_mitigator(0, free, announcer, positions, radio_range=0.4) == 3, "the announcer, though far"
    free[3] = False
    assert choose_mitigator(0, free, announcer, positions, radio_range=0.4) == 2, "else the nearest free robot"
    free[2] = False
    assert choose_mitigator(0, free, announcer, positions, radio_range=0.4) == 1
    assert choose_mitigator(0, free, announcer, positions, radio_range=0.25) == -1, "none free within range"
