"""Bulk reads and writes of pymunk bodies and contacts through ``pymunk.batch``.

``pymunk.batch`` is experimental, so it is used only here. It moves the
state of every body in one call, where a Python loop over bodies would
dominate the step at 1,000 robots. Its rows follow the space's own body order, which this
module maps to ours once, at set-up, from the body ids. Summing the contact
impulses per body runs as a compiled kernel equal bit for bit to its numpy
reference (``swarm_env/compiled.py``).

Each of ``pymunk.batch``'s space functions builds its C argument block
(``ffi.new``, the fields' enum value, the iterator's address) on every
call, which at a dozen robots costs more than the iteration itself. Where
pymunk exposes what those functions use (its cffi ``ffi`` and ``lib``, a
buffer's native arrays, the space's C pointer; pymunk 7.x does),
:class:`_SpaceCall` builds each block once and makes the same C call; it
reads and writes exactly what the public functions do (tested), and any
other pymunk gets the public functions.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numba
import numpy as np
import pymunk
import pymunk.batch as pb

from swarm_env import compiled

_STATE = pb.BodyFields.ANGLE | pb.BodyFields.POSITION | pb.BodyFields.VELOCITY | pb.BodyFields.ANGULAR_VELOCITY
_MOTION = pb.BodyFields.VELOCITY | pb.BodyFields.ANGULAR_VELOCITY
_IMPULSES = pb.ArbiterFields.BODY_A_ID | pb.ArbiterFields.BODY_B_ID | pb.ArbiterFields.TOTAL_IMPULSE
_DEPTHS = pb.ArbiterFields.CONTACT_COUNT | pb.ArbiterFields.DISTANCE_1 | pb.ArbiterFields.DISTANCE_2


_NATIVE = hasattr(pb, "ffi") and hasattr(pb, "lib") and hasattr(pb.Buffer(), "_float_arr")
"""Whether this pymunk exposes what :class:`_SpaceCall` needs (else the public functions run)."""
_GET_BODIES = (pb.get_space_bodies, "cpSpaceEachBody", "pmSpaceBodyGetIteratorFuncBatched")
_SET_BODIES = (pb.set_space_bodies, "cpSpaceEachBody", "pmSpaceBodySetIteratorFuncBatched")
_GET_ARBITERS = (pb.get_space_arbiters, "cpSpaceEachCachedArbiter", "pmSpaceArbiterIteratorFuncBatched")
"""Each public space function, with the native iteration and iterator it calls (pymunk/batch.py)."""

_Public = Callable[[pymunk.Space, Any, pb.Buffer], None]


class _SpaceCall:
    """One of ``pymunk.batch``'s space functions bound to a space, its fields and a buffer, with the C
    argument block built once (see the module's note). Calling it appends to the buffer, as the public
    function does (a write, ``set_space_bodies``, reads the buffer from its start)."""

    def __init__(
        self,
        space: pymunk.Space,
        fields: pb.BodyFields | pb.ArbiterFields,
        buffer: pb.Buffer,
        function: tuple[_Public, str, str],
    ) -> None:
        self._space, self._fields, self._buffer = space, fields, buffer
        self._public, each, iterator = function
        self._writes = function is _SET_BODIES
        if _NATIVE:
            self._each = getattr(pb.lib, each)
            self._iterator = pb.ffi.addressof(pb.lib, iterator)
            self._data = pb.ffi.new("pmBatchedData *")
            self._data.fields = fields.value
            self._data.floatArray = buffer._float_arr
            self._data.intArray = buffer._int_arr

    def __call__(self) -> None:
        if not _NATIVE:
            self._public(self._space, self._fields, self._buffer)
            return
        if self._writes:
            floats = self._buffer._float_arr
            filled = floats.num
            floats.num = 0
            self._each(self._space._space, self._iterator, self._data)
            floats.num = filled
            return
        self._each(self._space._space, self._iterator, self._data)


def _columns(layout: pb.Layout) -> dict[pb.BodyFields | pb.ArbiterFields, slice]:
    return {name: slice(start, start + width) for name, (start, width) in layout.fields.items()}


def rows_index(rows: np.ndarray) -> np.ndarray | slice:
    """``rows`` as a slice when they are consecutive or empty (much faster to index with), else as they are."""
    if not len(rows):
        return slice(0, 0)
    if np.array_equal(rows, np.arange(rows[0], rows[0] + len(rows))):
        return slice(int(rows[0]), int(rows[0]) + len(rows))
    return rows


class BodyTable:
    """All bodies of a space as numpy rows, in an order fixed at construction.

    ``rows[k]`` is the row in pymunk's iteration order of ``bodies[k]``. The
    space must not gain or lose bodies after the table is built.
    """

    def __init__(self, space: pymunk.Space, bodies: list[pymunk.Body]) -> None:
        self._space = space
        self._bodies = list(bodies)
        self._index_bodies()
        self._check_layouts()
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
        if self._angvel != self._vel.stop or self._motion_angvel != self._motion_vel.stop:
            raise RuntimeError("unexpected pymunk.batch body layout; this pymunk version is not supported")
        self._motion = np.zeros((self.n_space_bodies, motion_layout.float_stride))
        self._make_buffers()
        self.state = np.zeros((self.n_space_bodies, self._state_stride))

    def _index_bodies(self) -> None:
        """Map the tracked bodies to the space's rows and sort their ids (pymunk assigns new ids to
        unpickled bodies, so this runs again on restore)."""
        space, bodies = self._space, self._bodies
        ids_buffer = pb.Buffer()
        pb.get_space_bodies(space, pb.BodyFields.BODY_ID, ids_buffer)
        space_ids = np.frombuffer(ids_buffer.int_buf(), dtype=np.int64)
        row_of_id = {int(body_id): row for row, body_id in enumerate(space_ids)}
        self.rows = np.array([row_of_id[body.id] for body in bodies], dtype=np.intp)
        self.n_space_bodies = len(space_ids)
        tracked_ids = np.array([body.id for body in bodies], dtype=np.int64)
        self._tracked_of_sorted = np.argsort(tracked_ids, kind="stable")
        self._tracked_ids = tracked_ids[self._tracked_of_sorted]

    def _make_buffers(self) -> None:
        self._contact_buffer = pb.Buffer()
        self._read_buffer = pb.Buffer()
        self._write_buffer = pb.Buffer()
        self._write_buffer.set_float_buf(self._motion.reshape(-1))
        space = self._space
        self._get_arbiters = _SpaceCall(space, _IMPULSES, self._contact_buffer, _GET_ARBITERS)
        self._get_bodies = _SpaceCall(space, _STATE, self._read_buffer, _GET_BODIES)
        self._set_bodies = _SpaceCall(space, _MOTION, self._write_buffer, _SET_BODIES)

    _BUFFERS = ("_contact_buffer", "_read_buffer", "_write_buffer", "_get_arbiters", "_get_bodies", "_set_bodies")

    def __getstate__(self) -> dict[str, object]:
        """Pickle without the cffi buffers (pymunk pickles the space, its arbiters included)."""
        return {key: value for key, value in self.__dict__.items() if key not in self._BUFFERS}

    def __setstate__(self, state: dict[str, object]) -> None:
        self.__dict__.update(state)
        rows = self.rows
        self._index_bodies()
        if not np.array_equal(rows, self.rows):
            raise RuntimeError("the restored space iterates its bodies in another order; cannot restore the table")
        self._make_buffers()

    @staticmethod
    def _check_layouts() -> None:
        """The contact readers assume pymunk's packing: ids, then impulse / depths, two per record."""
        impulses = pb.get_arbiter_layout(_IMPULSES)
        depths = pb.get_arbiter_layout(_DEPTHS)
        if (impulses.int_stride, impulses.float_stride, depths.int_stride, depths.float_stride) != (2, 2, 1, 2):
            raise RuntimeError("unexpected pymunk.batch arbiter layout; this pymunk version is not supported")

    def read(self) -> None:
        """Refresh :attr:`state` (one row per space body) from the space."""
        self._read_buffer.clear()
        self._get_bodies()
        raw = np.frombuffer(self._read_buffer.float_buf())
        self.state = raw.reshape(self.n_space_bodies, self._state_stride).copy()

    def positions(self, rows: np.ndarray | slice) -> np.ndarray:
        return self.state[rows, self._pos]

    def angles(self, rows: np.ndarray | slice) -> np.ndarray:
        return self.state[rows, self._angle]

    def write_motion(self, rows: np.ndarray, velocity: np.ndarray, angular_velocity: np.ndarray) -> None:
        """Set the velocity (complex ``vx + i vy``) and angular velocity of the bodies at ``rows`` (an
        integer array); every other body keeps its own.

        The whole space is written in one call, so the other rows are filled
        from the last :meth:`read`, which must be current. The motion buffer
        is filled by a compiled kernel unless ``SWARM_ENV_COMPILED=0`` (both
        only copy values).
        """
        motion, state = self._motion, self.state
        start, state_start = self._motion_vel.start, self._vel.start
        if compiled.ENABLED:
            _fill_motion_compiled(motion, state, start, state_start, rows, velocity, angular_velocity)
        else:
            motion[:, start : start + 3] = state[:, state_start : state_start + 3]
            motion[rows, start] = velocity.real
            motion[rows, start + 1] = velocity.imag
            motion[rows, start + 2] = angular_velocity
        self._set_bodies()

    def _arbiters(self) -> tuple[np.ndarray, np.ndarray]:
        """The space's arbiters as flat arrays: the two body ids of each, then its total impulse (x, y)."""
        self._contact_buffer.clear()
        self._get_arbiters()
        return np.frombuffer(self._contact_buffer.int_buf(), dtype=np.int64), np.frombuffer(
            self._contact_buffer.float_buf()
        )

    def contact_impulses(self) -> np.ndarray:
        """Summed contact impulse magnitude on each tracked body over the last pymunk step, (n_tracked,)."""
        ids, impulses = self._arbiters()
        ids, impulses = ids.reshape(-1, 2), impulses.reshape(-1, 2)
        if compiled.ENABLED:
            return _impulse_sums_compiled(ids, impulses, self._tracked_ids, self._tracked_of_sorted, len(self.rows))
        return impulse_sums_numpy(ids, impulses, self._tracked_ids, self._tracked_of_sorted, len(self.rows))

    def contact_loads(self, n_first: int, dt: float, force: float) -> np.ndarray:
        """The first ``n_first`` tracked bodies' contact force over the last pymunk step of length ``dt``,
        as a fraction of ``force``: ``contact_impulses()[:n_first] / dt / force``, in one compiled call
        unless ``SWARM_ENV_COMPILED=0``."""
        if not compiled.ENABLED:
            return self.contact_impulses()[:n_first] / dt / force
        ids, impulses = self._arbiters()
        loads = np.empty(n_first)
        _contact_loads_into(ids, impulses, self._tracked_ids, self._tracked_of_sorted, len(self.rows), dt, force, loads)
        return loads

    def max_penetration(self) -> float:
        """Deepest overlap of any two shapes (or a shape and a wall) in the space, metres."""
        buffer = pb.Buffer()
        pb.get_space_arbiters(self._space, _DEPTHS, buffer)
        ints = np.frombuffer(buffer.int_buf(), dtype=np.int64)
        floats = np.frombuffer(buffer.float_buf()).reshape(-1, 2)
        if len(ints) == 0:
            return 0.0
        depth = np.where(np.arange(2)[None, :] < ints[:, None], -floats, 0.0)
        return float(depth.max())


@numba.njit(cache=True)
def _fill_motion_compiled(
    motion: np.ndarray,
    state: np.ndarray,
    start: int,
    state_start: int,
    rows: np.ndarray,
    velocity: np.ndarray,
    angular_velocity: np.ndarray,
) -> None:
    """:meth:`BodyTable.write_motion`'s buffer fill: every body's velocity and angular velocity from
    ``state``, then the commanded ones at ``rows``."""
    for body in range(motion.shape[0]):
        for column in range(3):
            motion[body, start + column] = state[body, state_start + column]
    for k in range(rows.shape[0]):
        motion[rows[k], start] = velocity[k].real
        motion[rows[k], start + 1] = velocity[k].imag
        motion[rows[k], start + 2] = angular_velocity[k]


def impulse_sums_numpy(
    ids: np.ndarray, impulses: np.ndarray, tracked_ids: np.ndarray, tracked_of_sorted: np.ndarray, n_tracked: int
) -> np.ndarray:
    """Each tracked body's summed impulse magnitude over the arbiters ``ids`` (M, 2) with ``impulses``
    (M, 2); ``tracked_ids`` is sorted and ``tracked_of_sorted`` maps it back to the tracked order."""
    impulse = np.hypot(impulses[:, 0], impulses[:, 1])
    where = np.minimum(np.searchsorted(tracked_ids, ids), len(tracked_ids) - 1)
    contact, side = np.nonzero(tracked_ids[where] == ids)
    body = tracked_of_sorted[where[contact, side]]
    return np.bincount(body, weights=impulse[contact], minlength=n_tracked)


@numba.njit(cache=True)
def _impulse_sums_compiled(
    ids: np.ndarray, impulses: np.ndarray, tracked_ids: np.ndarray, tracked_of_sorted: np.ndarray, n_tracked: int
) -> np.ndarray:
    """:func:`impulse_sums_numpy` as one loop over arbiters, adding in the same order."""
    out = np.zeros(n_tracked)
    last = tracked_ids.shape[0] - 1
    for contact in range(ids.shape[0]):
        impulse = np.hypot(impulses[contact, 0], impulses[contact, 1])
        for side in range(2):
            body_id = ids[contact, side]
            where = np.searchsorted(tracked_ids, body_id)
            if where > last:
                where = last
            if tracked_ids[where] == body_id:
                out[tracked_of_sorted[where]] += impulse
    return out


@numba.njit(cache=True)
def _contact_loads_into(
    ids: np.ndarray,
    impulses: np.ndarray,
    tracked_ids: np.ndarray,
    tracked_of_sorted: np.ndarray,
    n_tracked: int,
    dt: float,
    force: float,
    loads: np.ndarray,
) -> None:
    """:meth:`BodyTable.contact_loads` from the flat arbiter arrays, dividing as its numpy path does, into
    ``loads`` (the first tracked bodies'; given by the caller)."""
    pairs, totals = ids.reshape((-1, 2)), impulses.reshape((-1, 2))
    sums = _impulse_sums_compiled(pairs, totals, tracked_ids, tracked_of_sorted, n_tracked)
    for body in range(loads.shape[0]):
        loads[body] = sums[body] / dt / force
