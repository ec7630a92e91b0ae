"""Bulk reads and writes of pymunk bodies and contacts through ``pymunk.batch``.

``pymunk.batch`` is experimental, so it is used only here. It moves the
state of every body in one call (45-50x faster than a Python loop at 1,000
robots, DESIGN.md). Its rows follow the space's own body order, which this
module maps to ours once, at set-up, from the body ids.
"""

from __future__ import annotations

import numpy as np
import pymunk
import pymunk.batch as pb

_STATE = pb.BodyFields.ANGLE | pb.BodyFields.POSITION | pb.BodyFields.VELOCITY | pb.BodyFields.ANGULAR_VELOCITY
_MOTION = pb.BodyFields.VELOCITY | pb.BodyFields.ANGULAR_VELOCITY
_CONTACTS = (
    pb.ArbiterFields.BODY_A_ID
    | pb.ArbiterFields.BODY_B_ID
    | pb.ArbiterFields.TOTAL_IMPULSE
    | pb.ArbiterFields.CONTACT_COUNT
    | pb.ArbiterFields.DISTANCE_1
    | pb.ArbiterFields.DISTANCE_2
)


def _columns(layout: pb.Layout) -> dict[pb.BodyFields | pb.ArbiterFields, slice]:
    return {name: slice(start, start + width) for name, (start, width) in layout.fields.items()}


class BodyTable:
    """All bodies of a space as numpy rows, in an order fixed at construction.

    ``rows[k]`` is the row in pymunk's iteration order of ``bodies[k]``. The
    space must not gain or lose bodies after the table is built.
    """

    def __init__(self, space: pymunk.Space, bodies: list[pymunk.Body]) -> None:
        self._space = space
        ids_buffer = pb.Buffer()
        pb.get_space_bodies(space, pb.BodyFields.BODY_ID, ids_buffer)
        space_ids = np.frombuffer(ids_buffer.int_buf(), dtype=np.int64)
        row_of_id = {int(body_id): row for row, body_id in enumerate(space_ids)}
        self.rows = np.array([row_of_id[body.id] for body in bodies], dtype=np.intp)
        self.n_space_bodies = len(space_ids)
        self._sorted_ids = np.sort(space_ids)
        self._row_of_sorted = np.argsort(space_ids, kind="stable")
        state_layout = pb.get_body_layout(_STATE)
        self._state_stride = state_layout.float_stride
        cols = _columns(state_layout)
        self._angle = cols[pb.BodyFields.ANGLE].start
        self._pos = cols[pb.BodyFields.POSITION]
        self._vel = cols[pb.BodyFields.VELOCITY]
        self._angvel = cols[pb.BodyFields.ANGULAR_VELOCITY].start
        motion_layout = pb.get_body_layout(_MOTION)
        motion_cols = _columns(motion_layout)
        self._motion_vel = motion_cols[pb.BodyFields.VELOCITY]
        self._motion_angvel = motion_cols[pb.BodyFields.ANGULAR_VELOCITY].start
        self._motion = np.zeros((self.n_space_bodies, motion_layout.float_stride))
        contact_layout = pb.get_arbiter_layout(_CONTACTS)
        contact_cols = _columns(contact_layout)
        self._contact_float_stride = contact_layout.float_stride
        self._contact_int_stride = contact_layout.int_stride
        self._id_a = contact_cols[pb.ArbiterFields.BODY_A_ID].start
        self._id_b = contact_cols[pb.ArbiterFields.BODY_B_ID].start
        self._count = contact_cols[pb.ArbiterFields.CONTACT_COUNT].start
        self._impulse = contact_cols[pb.ArbiterFields.TOTAL_IMPULSE]
        self._dist1 = contact_cols[pb.ArbiterFields.DISTANCE_1].start
        self._dist2 = contact_cols[pb.ArbiterFields.DISTANCE_2].start
        self._read_buffer = pb.Buffer()
        self._write_buffer = pb.Buffer()
        self._write_buffer.set_float_buf(self._motion.reshape(-1))
        self.state = np.zeros((self.n_space_bodies, self._state_stride))

    def read(self) -> None:
        """Refresh :attr:`state` (one row per space body) from the space."""
        self._read_buffer.clear()
        pb.get_space_bodies(self._space, _STATE, self._read_buffer)
        raw = np.frombuffer(self._read_buffer.float_buf())
        self.state = raw.reshape(self.n_space_bodies, self._state_stride).copy()

    def positions(self, rows: np.ndarray) -> np.ndarray:
        return self.state[rows, self._pos]

    def angles(self, rows: np.ndarray) -> np.ndarray:
        return self.state[rows, self._angle]

    def velocities(self, rows: np.ndarray) -> np.ndarray:
        return self.state[rows, self._vel]

    def angular_velocities(self, rows: np.ndarray) -> np.ndarray:
        return self.state[rows, self._angvel]

    def write_motion(self, rows: np.ndarray, velocity: np.ndarray, angular_velocity: np.ndarray) -> None:
        """Set the velocity of the bodies at ``rows``; every other body keeps its own.

        The whole space is written in one call, so the other rows are filled
        from the last :meth:`read`, which must be current.
        """
        motion = self._motion
        motion[:, self._motion_vel] = self.state[:, self._vel]
        motion[:, self._motion_angvel] = self.state[:, self._angvel]
        motion[rows, self._motion_vel] = velocity
        motion[rows, self._motion_angvel] = angular_velocity
        pb.set_space_bodies(self._space, _MOTION, self._write_buffer)

    def contacts(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Current contacts as (row_a, row_b, impulse magnitude, deepest penetration).

        Rows of -1 stand for a static body (walls). Penetration is positive
        when shapes overlap, in metres.
        """
        buffer = pb.Buffer()
        pb.get_space_arbiters(self._space, _CONTACTS, buffer)
        ints = np.frombuffer(buffer.int_buf(), dtype=np.int64).reshape(-1, self._contact_int_stride)
        floats = np.frombuffer(buffer.float_buf()).reshape(-1, self._contact_float_stride)
        rows_a = self._rows_of_ids(ints[:, self._id_a])
        rows_b = self._rows_of_ids(ints[:, self._id_b])
        impulse = np.hypot(floats[:, self._impulse.start], floats[:, self._impulse.start + 1])
        count = ints[:, self._count]
        depth1 = np.where(count >= 1, -floats[:, self._dist1], 0.0)
        depth2 = np.where(count >= 2, -floats[:, self._dist2], 0.0)
        return rows_a, rows_b, impulse, np.maximum(depth1, depth2)

    def _rows_of_ids(self, ids: np.ndarray) -> np.ndarray:
        where = np.searchsorted(self._sorted_ids, ids)
        where = np.minimum(where, len(self._sorted_ids) - 1)
        found = self._sorted_ids[where] == ids
        return np.where(found, self._row_of_sorted[where], -1)
