"""The array API: one swarm, stepped with an (N, 2) array of wheel commands.

This is the simulator beneath the PettingZoo and Gymnasium adapters, and
what training and experiments should call directly (the PettingZoo dicts
cost extra per agent per step; ``make bench`` prints how much). State is a
struct of arrays over robots; one step runs, in order
(docs/architecture.md):

actions -> mitigation -> motor faults -> actuators -> physics -> battery
-> fault onsets -> sensors (with their faults) -> radio -> detector
-> recovery -> task -> observations

Every random draw comes from the generator seeded by :meth:`reset`, in a
fixed order, so a seed fixes the whole trajectory bit for bit.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from swarm_env import compiled, observation, odometry, plugins, radio
from swarm_env.config import PUSHING_RECOVERIES, SENSOR_NAMES, DetectorConfig, ScenarioConfig
from swarm_env.detection import Detector, Event
from swarm_env.errors import ActionError, ConfigError
from swarm_env.faults import FaultInjector
from swarm_env.neighbours import Neighbours, PairBuffers
from swarm_env.physics.world import World
from swarm_env.physics.zones import ZoneMap
from swarm_env.radio import GPS, Radio
from swarm_env.recovery import Mitigation
from swarm_env.recovery.assignment import choose_mitigator
from swarm_env.robot import actuators, battery, camera, epuck, ground, navigation, proximity, sensing
from swarm_env.tasks import make_task
from swarm_env.views import SwarmView, TaskView

_PLACEMENT_TRIES = 10_000
_NO_ROBOTS = np.zeros(0, dtype=np.intp)


def _check_payload(payload: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    values = actuators.real_array("payload", payload, shape, "radio.payload_size floats per robot")
    bad = compiled.first_non_finite(values)
    if bad >= 0:
        robot, slot = divmod(bad, shape[1])
        raise ActionError(f"payload[{robot}, {slot}]", float(values[robot, slot]), "a finite number")
    return values


def check_seed(seed: object) -> int | None:
    """``None`` or a seed for ``numpy.random.default_rng``: an integer >= 0 (bools refused)."""
    if seed is None or (isinstance(seed, int | np.integer) and not isinstance(seed, bool) and seed >= 0):
        return seed
    raise ActionError("seed", seed, "None or an integer >= 0")


class Simulator:
    """A swarm of e-pucks in one arena, with its radio, its task, its faults and its detector.

    ``detector`` and ``mitigation`` replace the exogenous detector (built
    when ``config.detector`` is set) and the scripted push-aside.
    """

    def __init__(
        self,
        config: ScenarioConfig,
        detector: Detector | None = None,
        mitigation: Mitigation | None = None,
    ) -> None:
        self.config = config
        self.n_robots = config.n_robots
        self.swarm_view = SwarmView(self)
        """What the detector and the mitigation read of this swarm (``views``)."""
        self.task_view = TaskView(self)
        """What the task reads."""
        self.layout = observation.ObservationLayout(config)
        self.zones = ZoneMap(config.zones, epuck.FLOOR_REFLECTANCE)
        self.task = make_task(config)
        objects = config.objects
        self._object_positions = np.array(objects.positions if objects else [], dtype=float).reshape(-1, 2)
        n_objects = len(self._object_positions)
        self._radius = np.concatenate(
            (np.full(self.n_robots, config.robot.radius), np.full(n_objects, objects.radius if objects else 0.0))
        )
        red = objects is not None and objects.colour == "red"
        self._red = self.n_robots + np.arange(n_objects) if red else np.zeros(0, dtype=np.intp)
        self._has_collar = objects is not None and objects.collar
        self._largest_radius = float(self._radius.max())
        self._ir_reach = proximity.REACH + self._largest_radius
        self._query_radius = max(config.radio.range, self._ir_reach)
        self._motion = np.empty(self.n_robots), np.empty(self.n_robots)
        """The speed and turn rate each step's wheel commands give, filled in place (``actuators.body_motion``)."""
        self._pair_buffers = PairBuffers(self.n_robots + n_objects)
        self._camera_buffers = camera.SightBuffers(self.n_robots + n_objects, len(self._red))
        self._gps_bounds = observation.gps_bounds(config.arena_size)
        self._far = observation.max_distance(config.arena_size)
        self.rng = np.random.default_rng()
        self.world: World | None = None
        self.faults = FaultInjector(config.faults, self.n_robots)
        if detector is None and config.detector is not None:
            detector = self._new_detector(config.detector)
        self.detector = detector
        self.recovery = config.detector.recovery if config.detector is not None else "shutdown"
        if self.recovery == "tandem" and mitigation is not None and not hasattr(mitigation, "assist"):
            raise ConfigError(
                "mitigation", type(mitigation).__name__,
                "one with an assist(view, helper, mitigator) method, for tandem",
            )
        self._mitigation = mitigation
        self._enabled = {name: config.sensors.has(name) for name in SENSOR_NAMES}
        """Which sensors are on, looked up once: the step asks about ten times."""
        self._all_fields_on = all(self._enabled.values()) and self.layout.summary_k > 0
        """Whether every observation field is filled from its sensor (and the radio field holds packets):
        one call then builds the observations (``observation.flat_with_summary``)."""
        self._body_sensors_on = self._enabled["proximity"] and self._enabled["ground"]
        """With the kernels on, one call then reads IR, ground, GPS and compass (``robot/sensing.py``),
        unless a proximity fault is active (its draws come between the IR and ground readings'); GPS and
        compass faults apply after it, as after the devices read one by one."""

    def _new_detector(self, detector: DetectorConfig) -> Detector:
        """The config's detector, ``implementation`` or else the thesis's, built from the scenario config
        (a built-in detector is built exactly as one of one's own is)."""
        path = detector.implementation or plugins.BUILT_IN_DETECTOR
        return plugins.resolve(path, "detector.implementation", plugins.DETECTOR)(self.config)

    def _new_mitigation(self, detector: DetectorConfig) -> Mitigation:
        """A fresh mitigation for an episode, built from the scenario config as the detector is: the class
        ``detector.mitigation`` names, the learned mitigation for a trained policy's file, or the thesis's
        push-aside."""
        name = detector.mitigation
        if name is None:
            path = plugins.BUILT_IN_MITIGATION
        else:
            path = plugins.LEARNED_MITIGATION if name.endswith(plugins.POLICY_FILES) else name
        return plugins.resolve(path, "detector.mitigation", plugins.MITIGATION)(self.config)

    # -- episode ----------------------------------------------------------

    def reset(self, seed: int | None = None) -> np.ndarray:
        """Start an episode; returns the first observations (N, D)."""
        self.rng = np.random.default_rng(check_seed(seed))
        cfg = self.config
        n = self.n_robots
        starts = self._start_poses()
        self.world = World(cfg.arena_size, cfg.robot, starts, cfg.objects, self._object_positions)
        self.time = 0.0
        self.steps = 0
        self.commands = np.zeros((n, 2))
        self.wheels = np.zeros((n, 2))
        self.shut_down = np.zeros(n, dtype=bool)
        self.halted = np.zeros(n, dtype=bool)
        self.recovered = np.zeros(n, dtype=bool)
        self.events: list[Event] = []
        self.step_events: list[Event] = []
        self.energy_capacity = cfg.energy.capacity_wh * battery.JOULES_PER_WH
        self.battery = np.full(n, self.energy_capacity)
        self.energy_used = np.zeros(n)
        self.cells = battery.Cells(self.battery, self.energy_used)
        self.flat_at = np.full(n, np.nan)
        self.failed = np.zeros(n, dtype=bool)
        self.met_at = np.full(n, np.nan)
        self.push_gap = np.full(n, np.nan)
        """Ground truth for the push-aside metrics: how far each pushed robot's edge lay from the nearest
        wall when its push job ended (NaN: never pushed, or still being pushed)."""
        self._pushing: dict[int, int] = {}
        """Each mitigator at work, and the robot it deals with."""
        self._push_ends: list[Event] = []
        self._unmet = False
        self.power = np.zeros(n)
        self.distance = np.zeros(n)
        self.gps_distance = np.zeros(n)
        self.travelled = odometry.Travelled(self.distance, self.gps_distance)
        self.leds = np.zeros((n, epuck.N_LEDS), dtype=bool)
        self.payload = np.zeros((n, cfg.radio.payload_size))
        self.ir_gain = 1.0 + cfg.sensors.ir_gain_spread * self.rng.standard_normal((n, epuck.N_IR))
        self.radio = Radio(cfg.radio, n)
        self._starting = np.zeros(0, dtype=np.intp)
        if self.faults.any:
            self.faults.reset(self.rng)
            self._start_faults(0.0)
        if self.detector is not None:
            self.detector.reset(n)
        if cfg.detector is not None:
            self.mitigation = self._mitigation or self._new_mitigation(cfg.detector)
        self._update_powered()
        self._sense()
        self._diagnose()
        self.task.reset(self.task_view)
        return self.observe()

    def _start_poses(self) -> np.ndarray:
        cfg = self.config
        if cfg.starts is not None:
            return np.array(cfg.starts[: self.n_robots], dtype=float)
        return self._random_poses()

    def _random_poses(self) -> np.ndarray:
        """Non-overlapping random poses (set-up only, so a Python loop is fine)."""
        cfg = self.config
        r = cfg.robot.radius
        gap = 0.01
        objects = len(self._object_positions)
        centres = np.empty((objects + self.n_robots, 2))
        centres[:objects] = self._object_positions
        clearance = np.full(objects + self.n_robots, 2 * r + gap)
        """How near a new robot's centre may come to each placed body's: the two radii and the gap."""
        clearance[:objects] = r + self._radius[-1] + gap if objects else 0.0
        taken = objects
        poses = np.empty((self.n_robots, 3))
        tries = max(_PLACEMENT_TRIES, 50 * self.n_robots)
        for _ in range(tries):
            x, y = self.rng.uniform(r + gap, cfg.arena_size - r - gap, size=2)
            if (np.hypot(centres[:taken, 0] - x, centres[:taken, 1] - y) >= clearance[:taken]).all():
                robot = taken - objects
                poses[robot] = x, y, self.rng.uniform(-math.pi, math.pi)
                centres[taken] = x, y
                taken += 1
                if robot + 1 == self.n_robots:
                    return poses
        raise ConfigError(
            "n_robots", self.n_robots,
            f"a swarm that random placement fits: {taken - objects} robots placed in {tries} tries in this "
            f"{cfg.arena_size} m arena (use fewer robots, a larger arena or a start layout)",
        )

    # -- stepping ---------------------------------------------------------

    def _radio_on(self, powered: np.ndarray) -> np.ndarray:
        """Who of ``powered`` has a radio to send and receive with (the array itself when every robot has)."""
        return powered if self._enabled["radio"] else np.zeros_like(powered)

    def _update_powered(self) -> None:
        self.powered = (self.battery > 0.0) & ~self.shut_down

    def step(
        self, actions: np.ndarray, payload: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Advance one control step.

        ``payload`` (N, radio.payload_size), if given, replaces what each
        robot puts in the payload slot of the packet it broadcasts this step
        (a controller's messages); otherwise the last payload is sent again.

        Returns ``(observations (N, D), rewards (N,), terminated (N,),
        truncated (N,))``. A robot is terminated when it is no longer
        powered, or when the task completes; all are truncated at
        ``max_time``.
        """
        cfg = self.config
        if self.world is None:
            raise ActionError("step", "before reset()", "call reset() first")
        if self.time >= cfg.max_time - 1e-9:
            raise ActionError("step", f"at t={self.time:g} s", f"call reset(): the episode reached max_time "
                              f"{cfg.max_time:g} s")
        if payload is not None:
            self.payload = _check_payload(payload, self.payload.shape)
        powered = self.powered
        moving = powered & ~self.halted
        self.commands = actuators.moving_commands(actions, self.n_robots, moving)
        if self.detector is not None and self.recovery in PUSHING_RECOVERIES:
            robots, wheels = self.mitigation.act(self.swarm_view)
            self.commands[robots] = actuators.check_commands(wheels, len(robots))
            if self._pushing:
                self._note_push_ends()
        self.wheels = self.faults.commands(self.commands, self.rng)
        speed, turn_rate = actuators.body_motion(self.wheels, cfg.robot.max_speed, cfg.robot.axle, self._motion)
        before = self.world.robot_pos.copy()
        self.world.drive(speed, turn_rate)
        self.world.step(cfg.dt, cfg.substeps)
        self.time = (self.steps + 1) * cfg.dt
        self.steps += 1
        gps_before = self.gps
        self._drain_battery(powered)
        if self.faults.any:
            self._start_faults(self.time)
        self._update_powered()
        self._sense()
        odometry.advance(odometry.Fixes(before, gps_before), odometry.Fixes(self.world.robot_pos, self.gps),
                         self.powered, self.travelled)
        self._diagnose()
        rewards = self.task.step(self.task_view)
        terminated = ~self.powered | self.halted | self.task.completed
        truncated = (np.ones if self.time >= cfg.max_time - 1e-9 else np.zeros)(self.n_robots, dtype=bool)
        return self.observe(), rewards, terminated, truncated

    def _drain_battery(self, powered: np.ndarray) -> None:
        """Spend this step's energy; a robot whose battery runs flat loses its motors' hold (World.release)."""
        cfg = self.config
        load = self.world.contact_load(cfg.dt / cfg.substeps, cfg.robot.motor_force)
        radio_on = self._radio_on(powered)
        self.power = battery.drain(cfg.energy, battery.Draw(powered, radio_on, self.wheels, load), cfg.dt, self.cells)
        empty = self.battery <= 0.0
        if not np.count_nonzero(empty):
            return
        flat = np.flatnonzero(empty & np.isnan(self.flat_at))
        if len(flat):
            self.flat_at[flat] = self.time
            self.world.release(flat, self.config.robot.unpowered_hold)
            self._fail(flat)

    def _fail(self, robots: np.ndarray) -> None:
        """Mark robots as failed (a fault began, or the battery ran flat), for the meeting record."""
        self.failed[robots] = True
        self._update_unmet()

    def _update_unmet(self) -> None:
        """Whether any failed robot still awaits its first meeting (skips the check when none does)."""
        self._unmet = bool(np.isnan(self.met_at[self.failed]).any())

    def _note_meetings(self, near: Neighbours) -> None:
        """Ground truth for the detection metrics: when each failed robot first had a powered,
        healthy robot within radio range (true distance). An exogenous detector cannot catch a
        robot before that, so a miss with no meeting is not the detector's."""
        n = self.n_robots
        healthy = self._radio_on(self.powered) & ~self.failed
        waiting = self.failed & np.isnan(self.met_at)
        pair = np.flatnonzero(near.dist <= self.config.radio.range)
        src, dst = near.src[pair], near.dst[pair]
        robots = (src < n) & (dst < n)
        src, dst = src[robots], dst[robots]
        self.met_at[src[waiting[src] & healthy[dst]]] = self.time
        self._update_unmet()

    @property
    def pushes(self) -> dict[int, int]:
        """Each mitigator now pushing a robot aside, and that robot (a copy: for drawing and reports)."""
        return dict(self._pushing)

    def shutdown(self, robots: np.ndarray | list[int]) -> None:
        """Switch robots off for the rest of the episode: no motion, no radio.

        A robot that will be pushed aside has its motors switched off (``robot.unpowered_hold``), so that
        one robot can push it; any other holds its wheels at zero speed (``robot.stopped_hold``).
        """
        robots = np.asarray(robots, dtype=int)
        self.shut_down[robots] = True
        robot = self.config.robot
        hold = robot.unpowered_hold if self.recovery in PUSHING_RECOVERIES else robot.stopped_hold
        self.world.release(robots, hold)
        self._update_powered()

    # -- faults, detection and recovery ---------------------------------------

    def _start_faults(self, time: float) -> None:
        """Switch on faults whose onset has come; a failing transmitter changes the radio once, at onset."""
        self._starting = self.faults.update(time, self.battery, self.rng)
        if len(self._starting):
            self._fail(self.faults.robot[self._starting])
            ending = self._starting[self.faults.shutdown_at_onset[self._starting]]
            if len(ending):
                self.shutdown(self.faults.robot[ending])
            self.radio.sending &= self.faults.sending
            self.radio.extra_loss = self.faults.extra_loss.copy()

    def _diagnose(self) -> None:
        """Run the detector on this step's packets, then recover from what it announced."""
        self.step_events = []
        if self.detector is None:
            return
        announced = self.detector.announced
        pending = np.flatnonzero(announced & ~self.recovered) if np.count_nonzero(announced) else _NO_ROBOTS
        events, self._push_ends = self._push_ends, []
        if len(pending):
            events += self._recover(pending)
        events += self.detector.step(self.swarm_view, self._content)
        self.step_events = events
        self.events += events

    def _recover(self, pending: np.ndarray) -> list[Event]:
        """Act on earlier announcements: a faulty robot stops once it hears the swarm after its announcement."""
        detector = self.detector
        if self.recovery == "none":
            self.recovered[pending] = True
            return []
        inbox = self.radio.inbox
        heard = (inbox.valid[pending] & ~detector.announced[inbox.origin[pending]]).any(axis=1)
        told = pending[heard | ~self.powered[pending]]
        events = []
        for robot in told:
            self.recovered[robot] = True
            events.append(Event(self.time, "shutdown", int(robot), int(detector.announcer[robot]), self.recovery))
            if self.recovery == "bridge":
                self.halted[robot] = True
                self.radio.relay[robot] = True
                self.radio.sending[robot] = False
                self.world.release(np.array([robot]), self.config.robot.stopped_hold)
                continue
            self.shutdown([robot])
            if self.recovery == "remove":
                self.world.remove(np.array([robot]))
            if self.recovery in PUSHING_RECOVERIES:
                mitigator = self._mitigator(int(robot))
                if mitigator >= 0:
                    self.mitigation.assign(self.swarm_view, mitigator, int(robot))
                    self._pushing[mitigator] = int(robot)
                    events.append(Event(self.time, "mitigation", int(robot), mitigator))
                    if self.recovery == "tandem":
                        events += self._add_helper(int(robot), mitigator)
        return events

    def _note_push_ends(self) -> None:
        """Log the jobs the mitigation slot let go of this step (done, or its mitigator stopped): a
        ``mitigation_end`` event, with the reason the slot gives (``recovery.END_REASONS``), and where
        the pushed robot then lay (:attr:`push_gap`)."""
        busy = set(self.mitigation.busy().tolist())
        for mitigator in [m for m in self._pushing if m not in busy]:
            faulty = self._pushing.pop(mitigator)
            x, y = self.world.robot_pos[faulty]
            size = self.config.arena_size
            self.push_gap[faulty] = min(x, y, size - x, size - y) - self.config.robot.radius
            reason = getattr(self.mitigation, "ended_by", {}).get(mitigator, "")
            self._push_ends.append(Event(self.time, "mitigation_end", faulty, mitigator, reason))

    def _add_helper(self, faulty: int, mitigator: int) -> list[Event]:
        """Under ``tandem``, a second free robot in radio range of the faulty one pushes the mitigator from
        behind (``PushAside.assist``): a ``push_helper`` event, or none when no robot is free."""
        helper = self._mitigator(faulty)
        if helper < 0:
            return []
        self.mitigation.assist(self.swarm_view, helper, mitigator)
        return [Event(self.time, "push_helper", faulty, helper)]

    def _mitigator(self, faulty: int) -> int:
        """``recovery.assignment.choose_mitigator`` among the robots that can still move, are not announced
        and have no job (-1: none)."""
        free = self.powered & ~self.halted & ~self.detector.announced
        free[self.mitigation.busy()] = False
        return choose_mitigator(faulty, free, self.detector.announcer, self.world.robot_pos, self.config.radio.range)

    # -- sensing ----------------------------------------------------------

    def _sense(self) -> None:
        cfg = self.config
        sensors, enabled = cfg.sensors, self._enabled
        world = self.world
        n = self.n_robots
        pos, heading, facing = world.robot_pos, world.robot_angle, world.robot_facing
        near = Neighbours(np.concatenate((pos, world.object_pos)), self._query_radius, self._pair_buffers)
        position = near.points[:n]
        collars = world.object_pos if self._has_collar else np.zeros((0, 2))
        collar_radius = cfg.objects.radius + cfg.objects.collar_width if self._has_collar else 0.0
        together = compiled.ENABLED and self._body_sensors_on and not self.faults.alters("proximity")
        if together:
            self.ir, self.ground, self.gps, self.compass, self._content = sensing.read(
                proximity.Surroundings(position, facing, cfg.arena_size, near, self._ir_reach, self._radius), pos,
                heading, self.ir_gain, self.zones, collars, collar_radius, sensors, self._gps_bounds, self.commands,
                self.payload, self.rng,
            )
            if self.faults.any:
                self._navigation_faults()
                self._content = self._packet_content()
        else:
            self._read_devices(position, facing, near, collars, collar_radius)
        if enabled["camera"]:
            self.camera = camera.sense(
                camera.Scene(n, heading, near, self._radius, self._red), sensors.camera_range,
                sensors.camera_half_fov, self._largest_radius, self._camera_buffers,
            )
        else:
            self.camera = np.zeros((n, 3))
        if self._unmet:
            self._note_meetings(near)
        radio_on = self._radio_on(self.powered)
        if not together:
            self._content = self._packet_content()
        self.radio.step(self.steps, self._content, radio_on, near, self.rng)

    def _read_devices(
        self, position: np.ndarray, facing: np.ndarray, near: Neighbours, collars: np.ndarray, collar_radius: float
    ) -> None:
        """IR, ground, GPS and compass read device by device, each with its faults."""
        cfg = self.config
        sensors, enabled = cfg.sensors, self._enabled
        world = self.world
        n = self.n_robots
        if enabled["proximity"]:
            around = proximity.Surroundings(position, facing, cfg.arena_size, near, self._ir_reach, self._radius)
            readings = proximity.sense(around, self.ir_gain, sensors.ir_noise, self.rng)
            self.ir = self.faults.ir(readings, self.rng)
        else:
            self.ir = np.zeros((n, epuck.N_IR))
        if enabled["ground"]:
            self.ground = ground.sense(
                position, facing, self.zones, collars, collar_radius, sensors.ground_noise, self.rng
            )
        else:
            self.ground = np.zeros((n, epuck.N_GROUND))
        self.gps, self.compass = navigation.read(
            world.robot_pos, world.robot_angle, sensors.gps_sigma, sensors.compass_sigma, self.rng, self._gps_bounds
        )
        if self.faults.any:
            self._navigation_faults()

    def _navigation_faults(self) -> None:
        """The GPS and compass faults on this step's readings (frozen devices keep their onset's)."""
        low, high = self._gps_bounds
        self.gps = self.faults.gps(self.gps, self.rng).clip(low, high)
        self.compass = self.faults.compass(self.compass, self.rng)

    def _packet_content(self) -> np.ndarray:
        """What each robot broadcasts: its GPS (a forger's lie), compass, commanded wheels, IR, payload."""
        gps = self.faults.broadcast_gps(self.gps, self.rng) if self.faults.any else self.gps
        return radio.pack(gps, self.compass, self.commands, self.ir, self.payload)

    def observe(self) -> np.ndarray:
        """The current flat observations, (N, D) float32; zeros for unpowered robots."""
        sensed = self._sensed()
        if self.layout.size == self.layout.base_size:
            return sensed
        return np.concatenate((sensed, self._diagnosis()), axis=1)

    def _diagnosis(self) -> np.ndarray:
        """The ``diagnosis`` field (``observation.DIAGNOSIS_FIELDS``) from what each robot holds itself: the
        detector's standing suspicions by observer and its announcements, and each mitigator's estimate of
        the robot it deals with (where the mitigation keeps ``robot`` and ``target`` arrays, as the built-in
        ones do). Zeros for unpowered robots."""
        n = self.n_robots
        out = np.zeros((n, len(observation.DIAGNOSIS_FIELDS)), dtype=np.float32)
        detector = self.detector
        if detector is None:
            return out
        pairs = getattr(detector, "pairs", None)
        if pairs is not None and len(pairs):
            out[:, 0] = np.bincount(pairs[:, 0], minlength=n)
        out[:, 1] = detector.announced
        if self.recovery in PUSHING_RECOVERIES:
            robots, targets = getattr(self.mitigation, "robot", None), getattr(self.mitigation, "target", None)
            if robots is not None and targets is not None and len(robots):
                working = np.isin(robots, self.mitigation.busy())
                robots, targets = robots[working], targets[working]
                offset = targets - self.gps[robots]
                out[robots, 2] = 1.0
                out[robots, 3] = np.hypot(offset[:, 0], offset[:, 1])
                bearing = np.arctan2(offset[:, 1], offset[:, 0]) - self.compass[robots]
                out[robots, 4] = navigation.wrap_angle(bearing) / np.pi
        return out * self.powered[:, None]

    def _sensed(self) -> np.ndarray:
        """The fields the sensors fill, (N, ``layout.base_size``) float32."""
        layout = self.layout
        enabled = self._enabled
        n = self.n_robots
        pointing = compiled.phasors(self.compass) if enabled["compass"] else np.zeros(n, dtype=complex)
        inbox = self.radio.inbox
        heard = (inbox.valid, inbox.hops, inbox.d_signal, inbox.content[:, :, GPS])
        if self._all_fields_on:
            readings = (self.ir, self.ground, self.gps, pointing, self.camera)
            return observation.flat_with_summary(
                layout, readings, self.battery, self.energy_capacity, self._far, heard, self.powered
            )
        charge = self.battery / self.energy_capacity if enabled["battery"] else np.zeros(n)
        if enabled["radio"] and layout.summary_k:
            summary = observation.radio_summary(layout.summary_k, self._far, self.gps, heard)
        else:
            summary = np.zeros((n, layout.fields["radio"].size))
        gps = self.gps if enabled["gps"] else np.zeros((n, 2))
        readings = (self.ir, self.ground, gps, pointing, self.camera)
        return observation.flat(layout, readings, charge, summary, self.powered)

    def ground_truth(self, copy: bool = True) -> dict[str, Any]:
        """True state, kept apart from what robots sense: arrays over robots.

        ``copy=False`` hands out the simulator's own arrays (the pose is
        always new), for a caller that only reads them before the next step.
        """
        world = self.world
        take = np.copy if copy else np.asarray
        pose = np.empty((self.n_robots, 3))
        pose[:, :2] = world.robot_pos
        pose[:, 2] = world.robot_angle
        return {
            "pose": pose,
            "distance": take(self.distance),
            "gps_distance": take(self.gps_distance),
            "energy_used": take(self.energy_used),
            "flat_at": take(self.flat_at),
            "met_at": take(self.met_at),
            "push_gap": take(self.push_gap),
            "battery": take(self.battery),
            "powered": take(self.powered),
            "halted": take(self.halted),
            "inbox_dropped": take(self.radio.dropped),
            "inbox_relayed": take(self.radio.relayed),
            "faults": self.faults.truth() if self.faults.any else [],
        }
