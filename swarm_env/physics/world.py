"""The pymunk world: a walled square arena, movable cylinders and e-puck bodies.

Robots are driven as in pymunk's "tank" example: each e-puck body is tied
to a kinematic control body by a pivot joint (linear) and a gear joint
(angular), both velocity constraints (``max_bias = 0``) whose ``max_force``
is the motor's traction limit. Setting the control body's velocity is then a
wheel command that the body follows only as far as its motors can push, so a
robot against a wall or a heavy container stalls instead of sinking into it
(overwriting body velocities instead lets bodies overlap by 1-3 cm).

Cylinders are slowed by the floor the same way: a pivot and a gear joint to
the static body with ``max_force = mu * m * g`` act as Coulomb friction.
"""

from __future__ import annotations

import numpy as np
import pymunk

from swarm_env import compiled
from swarm_env.config import WALL_RADIUS, ObjectConfig, RobotConfig
from swarm_env.physics.batch_io import BodyTable, rows_index

GRAVITY = 9.81
COLLISION_SLOP = 1e-3
"""Metres. pymunk's default 0.1 lets robots pass through walls."""
PARK_DEPTH = 0.5
"""Metres below the arena's bottom edge where removed robots are parked (:meth:`World.remove`)."""
PARK_SPACING = 0.1
"""Metres between parked robots' centres: more than an e-puck's 75 mm diameter."""


class World:
    """One arena's bodies, read and written as arrays over robots and objects."""

    def __init__(
        self,
        arena_size: float,
        robot: RobotConfig,
        robot_poses: np.ndarray,
        objects: ObjectConfig | None,
        object_positions: np.ndarray,
    ) -> None:
        self.arena_size = float(arena_size)
        self.robot = robot
        self.n_robots = len(robot_poses)
        self.n_objects = len(object_positions)
        self.object_radius = objects.radius if objects is not None else 0.0
        self.space = pymunk.Space()
        self.space.collision_slop = COLLISION_SLOP
        self.space.iterations = 10
        self._add_walls()
        robot_bodies, control_bodies = self._add_robots(robot_poses)
        object_bodies = self._add_objects(objects, object_positions)
        self.table = BodyTable(self.space, robot_bodies + control_bodies + object_bodies)
        self.robot_rows = rows_index(self.table.rows[: self.n_robots])
        self.control_rows = self.table.rows[self.n_robots : 2 * self.n_robots]
        self.object_rows = rows_index(self.table.rows[2 * self.n_robots :])
        self._read()

    def _add_walls(self) -> None:
        size, r = self.arena_size, WALL_RADIUS
        lo, hi = -r, size + r
        corners = [(lo, lo), (hi, lo), (hi, hi), (lo, hi)]
        for a, b in zip(corners, corners[1:] + corners[:1], strict=True):
            wall = pymunk.Segment(self.space.static_body, a, b, r)
            wall.friction = 0.5
            self.space.add(wall)

    def _add_robots(self, poses: np.ndarray) -> tuple[list[pymunk.Body], list[pymunk.Body]]:
        spec = self.robot
        moment = pymunk.moment_for_circle(spec.mass, 0.0, spec.radius)
        torque = spec.motor_force * spec.axle / 2.0
        bodies, controls = [], []
        self._drive_joints: list[tuple[pymunk.PivotJoint, pymunk.GearJoint]] = []
        self._robot_shapes: list[pymunk.Circle] = []
        for x, y, heading in poses:
            body = pymunk.Body(spec.mass, moment)
            body.position = (float(x), float(y))
            body.angle = float(heading)
            shape = pymunk.Circle(body, spec.radius)
            shape.friction = 0.5
            self._robot_shapes.append(shape)
            control = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
            control.position = body.position
            control.angle = body.angle
            self.space.add(body, shape)
            bodies.append(body)
            controls.append(control)
        for body, control in zip(bodies, controls, strict=True):
            pivot = pymunk.PivotJoint(control, body, (0, 0), (0, 0))
            pivot.max_bias = 0.0
            pivot.max_force = spec.motor_force
            gear = pymunk.GearJoint(control, body, 0.0, 1.0)
            gear.max_bias = 0.0
            gear.max_force = torque
            self.space.add(control, pivot, gear)
            self._drive_joints.append((pivot, gear))
        self._control_bodies = controls
        return bodies, controls

    def _add_objects(self, objects: ObjectConfig | None, positions: np.ndarray) -> list[pymunk.Body]:
        if objects is None:
            return []
        moment = pymunk.moment_for_circle(objects.mass, 0.0, objects.radius)
        floor_force = objects.floor_friction * objects.mass * GRAVITY
        bodies = []
        for x, y in positions:
            body = pymunk.Body(objects.mass, moment)
            body.position = (float(x), float(y))
            shape = pymunk.Circle(body, objects.radius)
            shape.friction = objects.contact_friction
            slide = pymunk.PivotJoint(self.space.static_body, body, (0, 0), (0, 0))
            slide.max_bias = 0.0
            slide.max_force = floor_force
            spin = pymunk.GearJoint(self.space.static_body, body, 0.0, 1.0)
            spin.max_bias = 0.0
            spin.max_force = floor_force * objects.radius * 2.0 / 3.0
            self.space.add(body, shape, slide, spin)
            bodies.append(body)
        return bodies

    @property
    def robot_facing(self) -> np.ndarray:
        """``exp(i * heading)`` of each robot, complex (N,): computed once per physics step, since both
        the drive and the sensors need it."""
        if self._facing is None:
            self._facing = compiled.phasors(self.robot_angle)
        return self._facing

    def _read(self) -> None:
        """Read every body from the space: the robots' positions (N, 2) and headings (N,), the objects'
        positions (M, 2), as views of the table's new rows."""
        table = self.table
        table.read()
        self.robot_pos = table.positions(self.robot_rows)
        self.robot_angle = table.angles(self.robot_rows)
        self.object_pos = table.positions(self.object_rows)
        self._facing: np.ndarray | None = None

    def drive(self, speed: np.ndarray, turn_rate: np.ndarray) -> None:
        """Command every robot's forward speed (m/s) and turn rate (rad/s, positive to the right)."""
        velocity = speed * self.robot_facing
        self.table.write_motion(self.control_rows, velocity, turn_rate)

    def release(self, robots: np.ndarray, hold_fraction: float) -> None:
        """Stop robots' motors for good: they no longer drive, and resist pushing with ``hold_fraction``
        of the motor force (``robot.stopped_hold`` or ``robot.unpowered_hold``).

        Called on the rare steps when robots shut down, so a loop is fine.
        """
        for robot in np.atleast_1d(robots):
            pivot, gear = self._drive_joints[int(robot)]
            hold = hold_fraction * self.robot.motor_force
            pivot.max_force = hold
            gear.max_force = hold * self.robot.axle / 2.0

    def remove(self, robots: np.ndarray) -> None:
        """Lift robots out of the arena: each is parked at its own spot beyond the bottom wall, at rest,
        and touches nothing from then on (its shape collides with no other).

        The spots lie ``PARK_DEPTH`` below the floor's edge, ``PARK_SPACING`` apart in rows, beyond the
        reach of every sensor inside the walls (the IR rays and the camera's sightlines stop at the walls).
        Called on the rare steps when robots are removed, so a loop is fine.
        """
        per_row = max(1, int(self.arena_size / PARK_SPACING) - 1)
        for robot in np.atleast_1d(robots):
            robot = int(robot)
            row, column = divmod(robot, per_row)
            spot = ((column + 1) * PARK_SPACING, -PARK_DEPTH - row * PARK_SPACING)
            shape = self._robot_shapes[robot]
            shape.filter = pymunk.ShapeFilter(categories=0, mask=0)
            for body in (shape.body, self._control_bodies[robot]):
                body.position = spot
                body.velocity = (0.0, 0.0)
                body.angular_velocity = 0.0
        self._read()

    def step(self, dt: float, substeps: int) -> None:
        """Advance the physics by ``dt`` seconds in ``substeps`` pymunk steps, then read the bodies."""
        sub_dt = dt / substeps
        for _ in range(substeps):
            self.space.step(sub_dt)
        self._read()

    def contact_force(self, dt: float) -> np.ndarray:
        """Total contact force on each robot over the last pymunk step of length ``dt``, newtons."""
        return self.table.contact_impulses()[: self.n_robots] / dt

    def contact_load(self, dt: float, force: float) -> np.ndarray:
        """:meth:`contact_force` as a fraction of ``force`` (the motors' limit), in one call."""
        return self.table.contact_loads(self.n_robots, dt, force)

    def max_penetration(self) -> float:
        """Deepest overlap between any two shapes (or a shape and a wall), metres."""
        return self.table.max_penetration()
