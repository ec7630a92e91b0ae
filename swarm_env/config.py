"""Typed, validated scenario configuration.

A scenario is a tree of frozen dataclasses. Every value is checked when the
dataclass is built; a bad value raises :class:`~swarm_env.errors.ConfigError`
naming the field, the value and what is allowed. Nothing is clamped.

Units are SI throughout: metres, seconds, kilograms, newtons, watts, radians
(the layout tables of the thesis use degrees; the presets convert them).
"""

from __future__ import annotations

import dataclasses
import math
import os
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from swarm_env import plugins
from swarm_env.errors import ConfigError
from swarm_env.faults import FaultSpec, check_faults
from swarm_env.robot import epuck
from swarm_env.settings import ADDED_LATER

SENSOR_NAMES: tuple[str, ...] = ("proximity", "ground", "gps", "compass", "camera", "battery", "radio")
OBSERVATION_FORMATS: tuple[str, ...] = ("box", "dict")
RECOVERIES: tuple[str, ...] = ("none", "shutdown", "push", "tandem", "bridge", "remove")
PUSHING_RECOVERIES: tuple[str, ...] = ("push", "tandem")
"""The recoveries in which healthy robots push a shut-down robot aside (the mitigation slot drives them)."""
CONFIRMATIONS: tuple[str, ...] = ("witness", "clearing", "relayed")
MAX_STRENGTH_NOISE = 1.0
"""The largest ``radio.strength_noise``: a log-normal sigma of 1 already scales a strength by e per sigma."""
WALL_RADIUS = 0.01
"""Metres: half the thickness of the arena's walls (pymunk segments of this radius)."""
MAX_SUBSTEP_TRAVEL = 0.25 * min(epuck.BODY_RADIUS, 2 * WALL_RADIUS)
"""Metres a robot may drive at top speed in one physics substep: a quarter of the smaller of an e-puck's
radius and the wall's thickness, so that no robot tunnels through a wall or another robot between two
collision checks, and the contact solver keeps overlaps under 1 cm in crowds pushing at full force."""
MAX_DURATION = 1e6
"""The longest time setting, seconds (11.6 days): steps are counted in 32-bit integers."""
MAX_ARENA = 100.0
"""The largest arena side, metres (the thesis's are 1.5 m and 5 m)."""
PLACEABLE_FRACTION = 0.3
"""At most this fraction of the floor may be robot: random placement (``starts=None``) then finds
non-overlapping poses at once, and swarms are already crowded far below it."""


def _check_path(name: str, value: object, members: tuple[str, ...]) -> None:
    if not isinstance(value, str) or not plugins.is_path(value):
        raise ConfigError(name, value, "None or a 'module:Class' import path")
    plugins.resolve(value, name, members)


def _check_policy(name: str, value: object) -> None:
    """A behaviour slot's policy: a saved policy file, or a 'module:Class' with a ``__call__``."""
    allowed = "None, a 'module:Class' import path, or the path of an existing .npz or .zip policy"
    if not isinstance(value, str):
        raise ConfigError(name, value, allowed)
    if value.endswith(plugins.POLICY_FILES):
        if not os.path.isfile(value):
            raise ConfigError(name, value, f"{allowed} (no such file)")
    elif plugins.is_path(value):
        plugins.resolve(value, name, plugins.POLICY)
    else:
        raise ConfigError(name, value, allowed)


LARGEST_INT = 2**31 - 1
"""The largest integer setting: counts and streaks are kept in 32-bit arrays, and no integer may leave
the range the kernels' 64-bit floats and integers hold exactly."""


def is_real(value: object) -> bool:
    """Whether ``value`` is a finite real number (an int or a float, not a bool, and no int beyond
    :data:`LARGEST_INT`)."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        return False
    return abs(value) <= LARGEST_INT if isinstance(value, int) else math.isfinite(value)


def check_positive(name: str, value: float) -> None:
    """Refuse anything but a finite number > 0, naming ``name``."""
    if not (is_real(value) and value > 0):
        raise ConfigError(name, value, "a finite number > 0")


def check_non_negative(name: str, value: float) -> None:
    """Refuse anything but a finite number >= 0, naming ``name``."""
    if not (is_real(value) and value >= 0):
        raise ConfigError(name, value, "a finite number >= 0")


def check_duration(name: str, value: float) -> None:
    """Refuse anything but a time in (0, :data:`MAX_DURATION`] seconds, naming ``name``."""
    if not (is_real(value) and 0 < value <= MAX_DURATION):
        raise ConfigError(name, value, f"a time in (0, {MAX_DURATION:g}] s")


def _check_probability(name: str, value: float) -> None:
    if not (is_real(value) and 0.0 <= value < 1.0):
        raise ConfigError(name, value, "a probability in [0, 1)")


def _check_bool(name: str, value: object) -> None:
    if not isinstance(value, bool):
        raise ConfigError(name, value, "True or False")


def _check_point(name: str, value: object, size: int = 2) -> tuple[float, ...]:
    """``value`` as a tuple of ``size`` finite reals, or a ConfigError naming ``name``."""
    if isinstance(value, str | bytes) or not hasattr(value, "__len__") or len(value) != size:
        raise ConfigError(name, value, f"a sequence of {size} finite numbers")
    if not all(is_real(v) or (isinstance(v, np.floating | np.integer) and math.isfinite(v)) for v in value):
        raise ConfigError(name, value, f"a sequence of {size} finite numbers")
    return tuple(float(v) for v in value)


def _check_names(name: str, value: object) -> tuple[Any, ...]:
    """A list or tuple as a tuple (a bare string or a number is refused, not split or wrapped)."""
    if not isinstance(value, list | tuple):
        raise ConfigError(name, value, "a list or tuple")
    return tuple(value)


def build(name: str, cls: type, fields: dict[str, Any]) -> Any:
    """``cls(**fields)`` for a config dataclass, refusing an unknown or a missing field by name first (a
    bare ``TypeError`` would not say which)."""
    known = {f.name: f for f in dataclasses.fields(cls)}
    for key in fields:
        if key not in known:
            raise ConfigError(f"{name} key", key, f"one of {sorted(known)}")
    for key, spec in known.items():
        required = spec.default is dataclasses.MISSING and spec.default_factory is dataclasses.MISSING
        if required and key not in fields:
            raise ConfigError(f"{name}.{key}", "missing", f"a value: {cls.__name__} needs {key}")
    return cls(**fields)


def section(name: str, value: object, cls: type) -> Any:
    """A nested config section given as ``cls`` or as the plain dict of its fields, or a ConfigError."""
    if isinstance(value, cls):
        return value
    if isinstance(value, dict):
        return build(name, cls, value)
    raise ConfigError(name, value, f"a {cls.__name__} or a dict of its fields")


def _check_int(name: str, value: int, low: int, high: int = LARGEST_INT) -> None:
    if not (isinstance(value, int) and not isinstance(value, bool) and low <= value <= high):
        bound = f"an integer >= {low}" if high == LARGEST_INT else f"an integer in [{low}, {high}]"
        raise ConfigError(name, value, bound)


ROBOT_RANGES: dict[str, tuple[float, float]] = {
    "radius": (0.0, 0.5), "mass": (0.0, 100.0), "max_speed": (0.0, 2.0), "axle": (0.0, 1.0),
    "motor_force": (0.0, 1000.0),
}
"""What a differential-drive robot in these arenas may be, far around the e-puck's 37.5 mm, 150 g, 0.13 m/s
and 0.25 N: beyond it, pymunk's solver and the sensor models leave the ranges they are built for."""
MAX_MOTOR_ACCELERATION = 35.0
"""The most the motors may accelerate a robot, m/s^2 (``motor_force / mass``; the e-puck's is 1.7): past it,
robots in a crowd pushing at full force overlap by 1 cm or more, however small the step."""
ROBOT_UNITS = {"radius": "m", "mass": "kg", "max_speed": "m/s", "axle": "m", "motor_force": "N"}


@dataclass(frozen=True)
class RobotConfig:
    """Physical e-puck parameters (thesis 3.2.1, Tables 3.1-3.2).

    Two fractions of the motor force say how hard a stopped robot's wheels
    resist being pushed. ``stopped_hold`` is for a robot shut down or
    bridging with its motors still powered and held at zero speed, as a
    Webots e-puck whose controller sets its wheel speeds to zero: 1.0, full
    braking. ``unpowered_hold`` is for motors without power, a flat battery
    or a robot switched off to be pushed aside: 0.2, the detent torque of
    unpowered stepper motors. One e-puck moves another that brakes with its
    full force by a few centimetres a second, yet the thesis's mitigators
    push faulty robots to the side (5.4, 7.4); a pushed robot's motors are
    therefore switched off, which the thesis does not describe.
    """

    radius: float = epuck.BODY_RADIUS
    mass: float = epuck.MASS
    max_speed: float = epuck.MAX_SPEED
    axle: float = epuck.AXLE
    motor_force: float = epuck.MOTOR_FORCE
    unpowered_hold: float = 0.2
    stopped_hold: float = 1.0

    def __post_init__(self) -> None:
        for name, (low, high) in ROBOT_RANGES.items():
            value = getattr(self, name)
            if not (is_real(value) and low < value <= high):
                raise ConfigError(f"robot.{name}", value, f"a number in ({low:g}, {high:g}] ({ROBOT_UNITS[name]})")
        if self.axle > 2 * self.radius:
            raise ConfigError("robot.axle", self.axle, f"at most the body's diameter {2 * self.radius:g} m")
        if self.motor_force > MAX_MOTOR_ACCELERATION * self.mass:
            raise ConfigError(
                "robot.motor_force", self.motor_force,
                f"at most {MAX_MOTOR_ACCELERATION * self.mass:g} N for a {self.mass:g} kg robot: motors that "
                f"accelerate it beyond {MAX_MOTOR_ACCELERATION:g} m/s^2 push robots 1 cm or more into each other",
            )
        for name in ("unpowered_hold", "stopped_hold"):
            value = getattr(self, name)
            if not (is_real(value) and 0.0 <= value <= 1.0):
                raise ConfigError(f"robot.{name}", value, "a fraction of the motor force in [0, 1]")


@dataclass(frozen=True)
class SensorConfig:
    """Which sensors a robot has and how noisy they are.

    ``enabled`` lists the sensors whose readings enter the observation; a
    disabled sensor reads zeros there (its slot stays so that spaces keep
    their shape).
    """

    enabled: tuple[str, ...] = SENSOR_NAMES
    ir_noise: float = epuck.IR_RELATIVE_NOISE
    ir_gain_spread: float = epuck.IR_GAIN_SPREAD
    ground_noise: float = 0.01
    gps_sigma: float = 0.005
    compass_sigma: float = 0.005
    camera_range: float = 1.0
    camera_half_fov: float = math.radians(30.0)

    def __post_init__(self) -> None:
        object.__setattr__(self, "enabled", _check_names("sensors.enabled", self.enabled))
        for name in self.enabled:
            if name not in SENSOR_NAMES:
                raise ConfigError("sensors.enabled", name, f"one of {SENSOR_NAMES}")
        for name in ("ir_noise", "ir_gain_spread", "ground_noise", "gps_sigma", "compass_sigma"):
            check_non_negative(f"sensors.{name}", getattr(self, name))
        check_positive("sensors.camera_range", self.camera_range)
        if not (is_real(self.camera_half_fov) and 0 < self.camera_half_fov < math.pi / 2):
            raise ConfigError("sensors.camera_half_fov", self.camera_half_fov, "an angle in (0, pi/2) radians")

    def has(self, sensor: str) -> bool:
        """Whether ``sensor`` is enabled."""
        return sensor in self.enabled


@dataclass(frozen=True)
class RadioConfig:
    """Short-range broadcast radio (thesis 5.2, 6.1).

    Received strength is ``reference_strength / r**2`` times a log-normal
    factor ``exp(strength_noise * n)``, ``n ~ N(0, 1)``: a relative noise of
    about ``strength_noise`` that can never make the strength negative. It
    is at most :data:`MAX_STRENGTH_NOISE`, a factor of e per sigma; far
    larger factors overflow or vanish in floating point.
    """

    range: float = 0.4
    strength_noise: float = 0.02
    reference_strength: float = 1.0
    loss: float = 0.0
    inbox_capacity: int = 16
    hop_limit: int = 3
    relays: tuple[int, ...] = ()
    summary_k: int = 4
    payload_size: int = 16

    def __post_init__(self) -> None:
        check_positive("radio.range", self.range)
        check_non_negative("radio.strength_noise", self.strength_noise)
        if self.strength_noise > MAX_STRENGTH_NOISE:
            raise ConfigError("radio.strength_noise", self.strength_noise,
                              f"a log-normal sigma in [0, {MAX_STRENGTH_NOISE:g}]")
        check_positive("radio.reference_strength", self.reference_strength)
        _check_probability("radio.loss", self.loss)
        _check_int("radio.inbox_capacity", self.inbox_capacity, 1)
        _check_int("radio.hop_limit", self.hop_limit, 0)
        _check_int("radio.summary_k", self.summary_k, 0)
        _check_int("radio.payload_size", self.payload_size, 0)
        object.__setattr__(self, "relays", _check_names("radio.relays", self.relays))


@dataclass(frozen=True)
class EnergyConfig:
    """Battery and power draw (thesis 8.1.2, Table 8.1).

    The defaults are set from the thesis's battery lives: a robot with motors
    off and radio on lasts 3.67 h on 5 Wh (1.36 W: CPU + sensors + radio), a
    wandering robot (both wheels at half speed) 3.16 h (1.58 W).
    ``load_w`` brings a robot pushing at its motor force limit at full speed
    to about the 3.5 W "heavy load" figure.
    """

    capacity_wh: float = 5.0
    cpu_w: float = 1.16
    radio_w: float = 0.2
    motor_w_per_wheel: float = 0.22
    load_w: float = 1.7

    def __post_init__(self) -> None:
        check_positive("energy.capacity_wh", self.capacity_wh)
        for name in ("cpu_w", "radio_w", "motor_w_per_wheel", "load_w"):
            check_non_negative(f"energy.{name}", getattr(self, name))


@dataclass(frozen=True)
class DetectorConfig:
    """The exogenous fault detector and what the swarm does with its verdicts (thesis 5.2, 7.4, 9.2).

    Distance check (eq. 5.1-5.2): a receiver's GPS distance to a sender and
    its signal-strength distance agree when their difference is at most
    ``max(tolerance, (1 - contrast) * larger)`` (the floor keeps GPS and
    strength noise at close range from looking like a fault); ``suspicion_streak``
    disagreements in a row make the pair suspicious. Trust (a run of
    agreements) counts only while it is at most ``memory`` seconds old. A
    suspicion and its evidence are stored until agreements clear it, or
    until ``suspicion_memory`` seconds pass without a new disagreement: the
    thesis keeps a suspect's values until a third robot resolves them (5.2),
    and in the 5 m arena that third robot may come by minutes later.
    ``confirmations`` third robots must confirm before the suspect is
    announced. ``confirmation`` says what a third robot C must show when A
    suspects B: ``witness`` needs A and C to trust each other and C to
    doubt B too; ``relayed`` (the default) is ``witness`` plus hearsay:
    robots that trust each other pass on who doubts whom (the thesis's
    broadcast suspicion reports, 5.2), so two accusers of B that never meet
    each other can still convict it, once the report of one reaches the
    other through robots in between. In the sparse 5 m arena it caught
    more faults than ``witness`` without the track check (below; with it
    the two gave the same runs), and neither rule announced a healthy
    robot.
    ``clearing`` needs only the trust, which clears A and so convicts B, as
    the thesis words it (5.2, 9.2). It confirms sooner where robots meet
    rarely, but a robot with a biased GPS can be cleared by a neighbour
    across its offset and so convict a healthy one, and a suspicion that
    noise raised between two healthy robots becomes an announcement as soon
    as either meets a third (docs/faults.md, "Known limits", has the measured rates).

    Track check: a broadcast position that moves from one packet to the
    next by more than the robot can drive in between (its top speed) plus
    ``jump_tolerance`` metres is impossible for a working GPS; a sender
    whose broadcasts do so ``jump_streak`` times in a row has an
    implausible track, and each robot that hears it then holds that
    evidence for ``suspicion_memory`` seconds. With ``track_check`` (the
    default), a robot A that suspects B and holds such evidence against B
    is confirmed by a third robot's trust alone, as ``clearing`` confirms:
    the evidence is against B only, so the two are no longer symmetric.
    It speeds up the thesis's 1 m GPS noise (every fix a new point in the
    disc) where a second accuser comes by late or never; a biased,
    drifting or frozen GPS, or a forged position, moves plausibly and is
    left to the distance checks. ``jump_tolerance`` must lie well above
    the healthy GPS noise (a healthy fix moves by about ``1.4 *
    sensors.gps_sigma`` between steps). ``track_alone`` (not in the thesis,
    off by default) lets that evidence convict by itself: A announces B as
    soon as it suspects B and holds the evidence, asking no third robot.
    B's broadcasts betray B whatever A's own health, since every listener
    hears the same stream. So a fault whose only accuser meets no robot it
    trusts before the run ends is still caught, where the thesis's protocol
    cannot catch it.

    Motion checks (9.2), on each sender's broadcast stream over ``window``
    seconds, when the commanded displacement is at least ``min_displacement``
    and no IR reading in the window exceeded ``obstacle_ir``: the compass
    check compares the heading of the GPS displacement with the compass
    (``heading_tolerance`` rad), the motor check compares the distance the
    GPS moved with the one the wheel commands predict (relative error
    ``motor_tolerance``) and the turn the compass measured with the one the
    commands predict (``turn_tolerance`` rad, or ``motor_tolerance`` of it).
    Failing for ``motion_streak`` seconds in a row convicts the sender.

    Silence: a robot that nobody hears for ``silence`` seconds, while its
    nearest listener when last heard must still be in range of it (the
    distance it read then, plus its own move since by its GPS but at most
    its top-speed drive, which it assumes if its last check of the robot
    failed, plus the silent robot's top-speed drive), has a faulty radio,
    and is announced.

    ``recovery``: ``none`` (announce only), ``shutdown``, ``push`` (shut down,
    then a healthy robot pushes it to a wall), ``tandem`` (as ``push``, with
    a second healthy robot pushing the first from behind: not in the thesis;
    one e-puck barely moves another that brakes with the same motor force,
    two in a row move it at their own speed), ``bridge`` (the
    faulty robot stops moving and relays packets while its battery lasts)
    or ``remove`` (shut down and lifted out of the arena at once, as an
    experimenter would: not in the thesis, but the most any push aside can
    gain, with no robot taken off its task and nothing left in the way).
    ``push_clearance``: the wall spot a faulty robot is pushed to must lie at
    least this far (m) from every task zone, so that it does not sit where
    the task's objects go. The default, 0, is the thesis's nearest wall
    (5.4), whatever lies there; the ``*_zone_clear`` presets use 0.3 m,
    room for a container and a pushing robot (0.1 m and 0.075 m across)
    between the pushed robot and a zone's edge.
    ``push_retries``: how many times a push that loses its robot (its front
    IR sensors stop touching it, or it reaches the wall without it) starts
    again from where it last felt the robot. The default, 2, is our reading
    of the thesis, whose pushes all reach the side (5.4.1, 7.4) though it
    does not say how; with 0 (the ``*_one_push`` presets) a job ends at the
    first stall or arrival, robot or no robot.

    ``implementation``: a detector of one's own, ``"module:Class"``, built as
    ``Class(scenario_config)`` in place of the thesis's; it must have the
    members of ``detection.Detector``. ``mitigation``: a push-aside
    behaviour of one's own for ``push`` or ``tandem``, built as
    ``Class(scenario_config)`` each episode, with the members of
    ``recovery.Mitigation`` (and ``assist`` for ``tandem``), or, for
    ``push``, the file of a policy trained by ``swarm-env train mitigation``
    (``swarm_env.recovery.learned``). Both are named by path so that a
    config stays plain data (``swarm_env/plugins.py``).
    """

    contrast: float = 0.8
    tolerance: float = 0.1
    suspicion_streak: int = 3
    memory: float = 0.5
    suspicion_memory: float = 3600.0
    confirmations: int = 1
    confirmation: str = "relayed"
    window: float = 2.0
    min_displacement: float = 0.1
    heading_tolerance: float = 0.7
    motor_tolerance: float = 0.4
    turn_tolerance: float = 0.5
    motion_streak: float = 1.5
    obstacle_ir: float = 0.2
    silence: float = 1.0
    recovery: str = "shutdown"
    push_clearance: float = 0.0
    push_retries: int = 2
    track_check: bool = True
    track_alone: bool = False
    jump_tolerance: float = 0.3
    jump_streak: int = 3
    implementation: str | None = field(default=None, metadata=ADDED_LATER)
    mitigation: str | None = field(default=None, metadata=ADDED_LATER)

    def __post_init__(self) -> None:
        if not (is_real(self.contrast) and 0.0 < self.contrast < 1.0):
            raise ConfigError("detector.contrast", self.contrast, "a fraction in (0, 1)")
        for name in ("tolerance", "min_displacement", "heading_tolerance", "motor_tolerance", "turn_tolerance",
                     "jump_tolerance"):
            check_positive(f"detector.{name}", getattr(self, name))
        for name in ("memory", "suspicion_memory", "window", "motion_streak", "silence"):
            check_duration(f"detector.{name}", getattr(self, name))
        check_non_negative("detector.obstacle_ir", self.obstacle_ir)
        check_non_negative("detector.push_clearance", self.push_clearance)
        _check_int("detector.push_retries", self.push_retries, 0)
        _check_int("detector.suspicion_streak", self.suspicion_streak, 1)
        _check_int("detector.confirmations", self.confirmations, 1)
        _check_int("detector.jump_streak", self.jump_streak, 1)
        _check_bool("detector.track_check", self.track_check)
        _check_bool("detector.track_alone", self.track_alone)
        if self.track_alone and not self.track_check:
            raise ConfigError("detector.track_alone", self.track_alone, "False while detector.track_check is False")
        if self.recovery not in RECOVERIES:
            raise ConfigError("detector.recovery", self.recovery, f"one of {RECOVERIES}")
        if self.confirmation not in CONFIRMATIONS:
            raise ConfigError("detector.confirmation", self.confirmation, f"one of {CONFIRMATIONS}")
        self._check_plugins()

    def _check_plugins(self) -> None:
        """Refuse a detector or mitigation path that does not import as a class with the slot's members,
        and a mitigation for a recovery that pushes nobody."""
        if self.implementation is not None:
            _check_path("detector.implementation", self.implementation, plugins.DETECTOR)
        if self.mitigation is None:
            return
        if self.recovery not in PUSHING_RECOVERIES:
            raise ConfigError("detector.mitigation", self.mitigation, f"None while recovery is {self.recovery!r}")
        if isinstance(self.mitigation, str) and self.mitigation.endswith(plugins.POLICY_FILES):
            if self.recovery == "tandem":
                raise ConfigError("detector.mitigation", self.mitigation, "a module:Class with assist, for tandem")
            if not os.path.isfile(self.mitigation):
                raise ConfigError("detector.mitigation", self.mitigation, "an existing .npz or .zip policy file")
            return
        members = (*plugins.MITIGATION, "assist") if self.recovery == "tandem" else plugins.MITIGATION
        _check_path("detector.mitigation", self.mitigation, members)


@dataclass(frozen=True)
class ZoneConfig:
    """A static floor zone: a rectangle (``size`` = width, height) or a circle (``radius``)."""

    name: str
    shape: Literal["rect", "circle"]
    center: tuple[float, float]
    size: tuple[float, float] = (0.0, 0.0)
    radius: float = 0.0
    reflectance: float = 0.5
    colour: tuple[int, int, int] = (150, 200, 150)

    def __post_init__(self) -> None:
        if not isinstance(self.name, str):
            raise ConfigError("zones[].name", self.name, "a string")
        if self.shape not in ("rect", "circle"):
            raise ConfigError(f"zones[{self.name}].shape", self.shape, "'rect' or 'circle'")
        object.__setattr__(self, "center", _check_point(f"zones[{self.name}].center", self.center))
        object.__setattr__(self, "size", _check_point(f"zones[{self.name}].size", self.size))
        if self.shape == "rect":
            for i, side in enumerate(self.size):
                check_positive(f"zones[{self.name}].size[{i}]", side)
        else:
            check_positive(f"zones[{self.name}].radius", self.radius)
        if not (is_real(self.reflectance) and 0.0 <= self.reflectance <= 1.0):
            raise ConfigError(f"zones[{self.name}].reflectance", self.reflectance, "a number in [0, 1]")
        colour = self.colour
        if not (isinstance(colour, list | tuple) and len(colour) == 3
                and all(isinstance(c, int) and not isinstance(c, bool) and 0 <= c <= 255 for c in colour)):
            raise ConfigError(f"zones[{self.name}].colour", colour, "three integers in [0, 255] (RGB)")
        object.__setattr__(self, "colour", tuple(colour))


@dataclass(frozen=True)
class ObjectConfig:
    """Movable cylinders: foraging objects or transport containers.

    ``floor_friction`` is the Coulomb coefficient against the floor; with
    ``mass`` it sets the force needed to slide the cylinder (mu * m * g).
    ``collar`` draws a black ring of ``collar_width`` around the base that the
    ground sensors see (thesis 6.1).
    """

    positions: tuple[tuple[float, float], ...]
    radius: float = 0.05
    mass: float = 0.05
    floor_friction: float = 0.3
    contact_friction: float = 0.5
    colour: Literal["red", "blue", "green"] = "red"
    collar: bool = False
    collar_width: float = 0.03

    def __post_init__(self) -> None:
        positions = _check_names("objects.positions", self.positions)
        object.__setattr__(
            self, "positions", tuple(_check_point(f"objects.positions[{i}]", p) for i, p in enumerate(positions))
        )
        _check_bool("objects.collar", self.collar)
        for name in ("radius", "mass", "collar_width"):
            check_positive(f"objects.{name}", getattr(self, name))
        for name in ("floor_friction", "contact_friction"):
            check_non_negative(f"objects.{name}", getattr(self, name))
        if self.colour not in ("red", "blue", "green"):
            raise ConfigError("objects.colour", self.colour, "'red', 'blue' or 'green'")


@dataclass(frozen=True)
class ScenarioConfig:
    """Everything that defines one scenario.

    ``starts`` is a layout of ``(x, y, heading)`` rows, of which the first
    ``n_robots`` are used; ``None`` places robots at random (from the env's
    seeded generator) without overlap.

    ``wander`` fills the scripted controllers' wander slot: ``None`` for the
    thesis's Braitenberg wander (A.4), the path of a policy saved by
    ``swarm-env train wander`` (``.npz``, or SB3's ``.zip`` with the
    ``[train]`` extra), or ``"module:Class"``, a class built as
    ``Class(scenario_config)`` whose instances map observations (N, D) to
    wheel commands (N, 2) (``swarm_env.agents.base.Policy``).

    ``wander_speed`` (m/s) is the Braitenberg wander's speed with nothing in
    sight, its offset; ``None`` is eq. A.1's 500 e-puck speed units (half
    the top speed, 0.065 m/s). The foraging scenario sets 0.10 m/s, its
    robots' distance over time in Tables B.1-B.12. It may not exceed
    ``robot.max_speed``: a foraging config that lowers the top speed below
    0.10 m/s sets ``wander_speed`` too.

    ``diagnosis_observation`` adds the observation's ``diagnosis`` field
    (docs/spaces.md): what each robot itself knows of the fault protocol,
    never ground truth.
    """

    name: str = "wander"
    task: str = "wander"
    arena_size: float = 1.5
    n_robots: int = 10
    starts: tuple[tuple[float, float, float], ...] | None = None
    zones: tuple[ZoneConfig, ...] = ()
    objects: ObjectConfig | None = None
    robot: RobotConfig = field(default_factory=RobotConfig)
    sensors: SensorConfig = field(default_factory=SensorConfig)
    radio: RadioConfig = field(default_factory=RadioConfig)
    energy: EnergyConfig = field(default_factory=EnergyConfig)
    dt: float = 0.064
    substeps: int = 2
    max_time: float = 600.0
    observation: str = "box"
    faults: tuple[FaultSpec, ...] = ()
    detector: DetectorConfig | None = None
    wander: str | None = field(default=None, metadata=ADDED_LATER)
    diagnosis_observation: bool = field(default=False, metadata=ADDED_LATER)
    wander_speed: float | None = field(default=None, metadata=ADDED_LATER)

    def __post_init__(self) -> None:
        if not isinstance(self.name, str):
            raise ConfigError("name", self.name, "a string")
        if not isinstance(self.task, str):
            raise ConfigError("task", self.task, "a task name (a scenario's, swarm_env/tasks/)")
        if not (is_real(self.arena_size) and 0.0 < self.arena_size <= MAX_ARENA):
            raise ConfigError("arena_size", self.arena_size, f"a side in (0, {MAX_ARENA:g}] m")
        _check_int("n_robots", self.n_robots, 1)
        check_duration("dt", self.dt)
        _check_int("substeps", self.substeps, 1, 1000)
        check_duration("max_time", self.max_time)
        if self.max_time < self.dt:
            raise ConfigError("max_time", self.max_time, f"at least one step: >= dt={self.dt:g} s")
        if self.max_time / self.dt > LARGEST_INT:
            raise ConfigError("max_time", self.max_time, f"at most {LARGEST_INT} steps of dt={self.dt:g} s")
        if self.observation not in OBSERVATION_FORMATS:
            raise ConfigError("observation", self.observation, f"one of {OBSERVATION_FORMATS}")
        self._check_sections()
        self._check_substep_travel()
        self._check_fits()
        self._check_starts()
        self._check_objects()
        for relay in self.radio.relays:
            _check_int("radio.relays[]", relay, 0, self.n_robots - 1)
        check_faults(self.faults, self.n_robots)
        if self.wander is not None:
            _check_policy("wander", self.wander)
        if self.wander_speed is not None and not (
            is_real(self.wander_speed) and 0.0 < self.wander_speed <= self.robot.max_speed
        ):
            raise ConfigError("wander_speed", self.wander_speed,
                              f"None or a speed in (0, {self.robot.max_speed:g}] m/s (robot.max_speed)")
        _check_bool("diagnosis_observation", self.diagnosis_observation)

    def _check_sections(self) -> None:
        """Build the nested sections given as plain dicts (the documented override form), and refuse any
        other type by name."""
        for name, cls in (("robot", RobotConfig), ("sensors", SensorConfig), ("radio", RadioConfig),
                          ("energy", EnergyConfig)):
            object.__setattr__(self, name, section(name, getattr(self, name), cls))
        if self.objects is not None:
            object.__setattr__(self, "objects", section("objects", self.objects, ObjectConfig))
        if self.detector is not None:
            object.__setattr__(self, "detector", section("detector", self.detector, DetectorConfig))
        zones = _check_names("zones", self.zones)
        object.__setattr__(self, "zones", tuple(section(f"zones[{i}]", z, ZoneConfig) for i, z in enumerate(zones)))
        faults = _check_names("faults", self.faults)
        object.__setattr__(self, "faults", tuple(section(f"faults[{i}]", f, FaultSpec) for i, f in enumerate(faults)))

    def _check_substep_travel(self) -> None:
        """Refuse a step the physics cannot resolve: a robot at top speed must drive at most
        :data:`MAX_SUBSTEP_TRAVEL` per substep (``robot.max_speed * dt / substeps``)."""
        travel = self.robot.max_speed * self.dt / self.substeps
        if travel > MAX_SUBSTEP_TRAVEL:
            needed = math.ceil(self.robot.max_speed * self.dt / MAX_SUBSTEP_TRAVEL)
            raise ConfigError(
                "dt, substeps, robot.max_speed", (self.dt, self.substeps, self.robot.max_speed),
                f"at most {MAX_SUBSTEP_TRAVEL:g} m of travel per substep (robot.max_speed * dt / substeps = "
                f"{travel:.4g} m): raise substeps to at least {needed}, or lower dt or robot.max_speed",
            )

    def _check_fits(self) -> None:
        """Refuse swarms that cannot be placed: at most :data:`PLACEABLE_FRACTION` of the floor may be robot."""
        footprint = self.n_robots * math.pi * self.robot.radius**2
        if footprint > PLACEABLE_FRACTION * self.arena_size**2:
            most = int(PLACEABLE_FRACTION * self.arena_size**2 / (math.pi * self.robot.radius**2))
            raise ConfigError("n_robots", self.n_robots, f"at most {most} robots fit a {self.arena_size} m arena")

    def _check_inside(self, name: str, x: float, y: float, margin: float) -> None:
        if not (margin <= x <= self.arena_size - margin and margin <= y <= self.arena_size - margin):
            raise ConfigError(
                name, (x, y), f"a point at least {margin} m inside the [0, {self.arena_size}] m arena"
            )

    def _check_starts(self) -> None:
        """Start rows of (x, y, heading) inside the walls, and no two of the used ones overlapping."""
        if self.starts is None:
            return
        rows = _check_names("starts", self.starts)
        starts = tuple(_check_point(f"starts[{i}]", row, 3) for i, row in enumerate(rows))
        object.__setattr__(self, "starts", starts)
        if len(starts) < self.n_robots:
            raise ConfigError(
                "n_robots",
                self.n_robots,
                f"at most {len(starts)} robots for this start layout (starts=None, or --starts random on the command "
                "line, places more at random)",
            )
        for i, (x, y, _) in enumerate(starts[: self.n_robots]):
            self._check_inside(f"starts[{i}]", x, y, self.robot.radius)
        used = np.array(starts[: self.n_robots])
        gaps = np.hypot(*(used[:, None, :2] - used[None, :, :2]).transpose(2, 0, 1))
        overlapping = np.argwhere(np.tril(gaps < 2 * self.robot.radius, -1))
        if len(overlapping):
            later, earlier = overlapping[0]
            raise ConfigError(
                f"starts[{later}]", starts[later],
                f"a start at least {2 * self.robot.radius:g} m (a robot's diameter) from starts[{earlier}]",
            )

    def _check_objects(self) -> None:
        if self.objects is None:
            return
        for i, (x, y) in enumerate(self.objects.positions):
            self._check_inside(f"objects.positions[{i}]", x, y, self.objects.radius)

    def with_overrides(self, **overrides: Any) -> ScenarioConfig:
        """Return a copy with top-level fields replaced.

        A nested section (``robot``, ``sensors``, ``radio``, ``energy``,
        ``objects``) may be given as a dataclass or as a dict of its fields.
        """
        names = {f.name for f in dataclasses.fields(self)}
        changes: dict[str, Any] = {}
        for key, value in overrides.items():
            if key not in names:
                raise ConfigError("config key", key, f"one of {sorted(names)}")
            current = getattr(self, key)
            if key == "detector" and current is None and isinstance(value, dict):
                current = DetectorConfig()
            if isinstance(value, dict) and dataclasses.is_dataclass(current):
                section_names = {f.name for f in dataclasses.fields(current)}
                for sub in value:
                    if sub not in section_names:
                        raise ConfigError(f"{key} key", sub, f"one of {sorted(section_names)}")
                value = dataclasses.replace(current, **value)
            changes[key] = value
        return dataclasses.replace(self, **changes)
