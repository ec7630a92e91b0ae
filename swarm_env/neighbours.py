"""Who is near whom: one pair query per step, shared by every layer.

The radio and the IR rays both need the bodies near each robot. One query
over all body centres, at the larger of the two ranges, gives every
candidate pair; each layer keeps the pairs within its own range. Pairs are
stored in both directions, sorted by source and, within a source, by
destination, so "all neighbours of these sources" is a vectorised ragged
expansion, and the reversed pairs (``dst -> src``) come out grouped by
receiver.

The query runs as a compiled cell-list kernel (see ``swarm_env/compiled.py``): the
bodies are binned into square cells at least ``radius`` wide, and each one
is checked against the bodies of its own and the eight adjacent cells. Its
numpy reference is a full distance matrix up to ``DENSE_LIMIT`` bodies
(every thesis scenario; cheaper than building a tree) and a
``cKDTree.query_pairs`` beyond. All three give the same pairs in the same
order, with the same distances bit for bit (tested).

The camera looks farther (1 m by default) but only at the few red objects:
:meth:`Neighbours.around` gives the bodies near each of them.
"""

from __future__ import annotations

import numba
import numpy as np
from scipy.spatial import cKDTree

from swarm_env import compiled

DENSE_LIMIT = 64
"""Up to this many bodies a distance matrix serves the numpy reference and :meth:`Neighbours.around`."""
MAX_CELLS_PER_SIDE = 1024
"""The cell list widens its cells beyond the query radius when the bodies spread over more than this
many radii, which bounds its memory (wider cells only add candidates)."""
USE_KERNELS = compiled.ENABLED and compiled.ABS_FORM != "other"
"""Whether the kernels run: they need numpy's complex absolute value in a form they can match."""


def ragged_members(counts: np.ndarray, groups: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Expand each entry of ``groups`` into every member of that group, vectorised.

    Groups are stored contiguously, group ``g`` holding ``counts[g]`` items.
    Returns ``(owner, member)``: ``member`` indexes the stored items and
    ``owner`` says which entry of ``groups`` it belongs to.
    """
    starts = np.cumsum(counts) - counts
    sizes = counts[groups]
    owner = np.repeat(np.arange(len(groups)), sizes)
    offset = np.arange(len(owner)) - np.repeat(np.cumsum(sizes) - sizes, sizes)
    return owner, starts[groups][owner] + offset


class PairBuffers:
    """The arrays the compiled pair query fills, kept by a simulator from step to step for its fixed
    number of bodies, since numba boxes each array a kernel returns through a Python call. A :class:`Neighbours`
    built on them holds views that the next query overwrites."""

    def __init__(self, n_bodies: int) -> None:
        self.points = np.empty(n_bodies, dtype=np.complex128)
        self._grow(16 * n_bodies)

    def _grow(self, capacity: int) -> None:
        self.src = np.empty(capacity, dtype=np.intp)
        self.dst = np.empty(capacity, dtype=np.intp)
        self.dist = np.empty(capacity)

    def query(self, centres: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Fill ``points`` and the pairs within ``radius`` (:func:`_pairs_into`; grown and run again when
        they do not fit); returns views of the pairs."""
        if len(centres) != len(self.points):
            raise ValueError(f"centres: {len(centres)} bodies, but the buffers hold {len(self.points)}")
        _points_into(centres, self.points)
        x, y = centres[:, 0], centres[:, 1]
        m = _pairs_into(x, y, radius, self.src, self.dst, self.dist)
        if m < 0:
            self._grow(-2 * m)
            m = _pairs_into(x, y, radius, self.src, self.dst, self.dist)
        return self.src[:m], self.dst[:m], self.dist[:m]


class Neighbours:
    """Directed pairs ``src -> dst`` of bodies closer than ``radius``, grouped by ``src`` in ascending order,
    with their distances ``dist``, and the centres as complex numbers ``x + iy`` (``points``).

    With the kernels, ``buffers`` (for as many bodies as ``centres``) receive the points and pairs instead
    of new arrays, and stay valid only until their next query."""

    def __init__(self, centres: np.ndarray, radius: float, buffers: PairBuffers | None = None) -> None:
        self.n_bodies = len(centres)
        self.centres = centres
        self._tree: cKDTree | None = None
        self._matrix: np.ndarray | None = None
        if USE_KERNELS:
            buffers = PairBuffers(self.n_bodies) if buffers is None else buffers
            self.src, self.dst, self.dist = buffers.query(centres, radius)
            self.points = buffers.points
        else:
            self.points = centres[:, 0] + 1j * centres[:, 1]
            pairs = self._pairs_dense if self.n_bodies <= DENSE_LIMIT else self._pairs_tree
            self.src, self.dst, self.dist = pairs(radius)

    def _pairs_dense(self, radius: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Reference pair query: the full distance matrix (also kept for :meth:`around`)."""
        matrix = self._distance_matrix()
        src, dst = np.nonzero(matrix <= radius)
        return src, dst, matrix[src, dst]

    def _pairs_tree(self, radius: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Reference pair query for large swarms: a KD-tree, sorted by source, then destination."""
        self._tree = cKDTree(self.centres)
        pairs = self._tree.query_pairs(radius, output_type="ndarray")
        both = np.concatenate((pairs, pairs[:, ::-1]))
        both = both[np.argsort(both[:, 0] * self.n_bodies + both[:, 1])]
        src, dst = both[:, 0], both[:, 1]
        return src, dst, np.abs(self.points[dst] - self.points[src])

    def _distance_matrix(self) -> np.ndarray:
        """``matrix[i, j] = |centre j - centre i|``, with ``inf`` on the diagonal."""
        if self._matrix is None:
            self._matrix = np.abs(self.points[None, :] - self.points[:, None])
            np.fill_diagonal(self._matrix, np.inf)
        return self._matrix

    def around(self, bodies: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray]:
        """Every other body within ``radius`` of each of ``bodies``: ``(k, other)``, grouped by ``k``
        (in ascending ``other`` up to ``DENSE_LIMIT`` bodies)."""
        if self.n_bodies <= DENSE_LIMIT:
            if USE_KERNELS:
                return around_compiled(self.centres[:, 0], self.centres[:, 1], bodies, radius)
            k, other = np.nonzero(self._distance_matrix()[bodies] <= radius)
            return k, other
        if self._tree is None:
            self._tree = cKDTree(self.centres)
        found = self._tree.query_ball_point(self.centres[bodies], radius)
        counts = np.array([len(f) for f in found], dtype=np.intp)
        others = np.concatenate(found).astype(np.intp) if counts.sum() else np.zeros(0, dtype=np.intp)
        k = np.repeat(np.arange(len(bodies)), counts)
        keep = others != bodies[k]
        return k[keep], others[keep]


@numba.njit(cache=True)
def _points_into(centres: np.ndarray, points: np.ndarray) -> None:
    """``centres[:, 0] + 1j * centres[:, 1]`` into ``points``, as numpy rounds it, signed zeros included:
    ``1j * y`` is ``(0 * y - 0) + (0 + y) i`` (each product exact, so fused or not), then ``x`` (as
    ``x + 0i``) is added."""
    for i in range(centres.shape[0]):
        x, y = centres[i, 0], centres[i, 1]
        points[i] = complex(x + (0.0 * y - 0.0), 0.0 + (0.0 + y))


@numba.njit(cache=True)
def _pairs_into(
    x: np.ndarray, y: np.ndarray, radius: float, src: np.ndarray, dst: np.ndarray, dist: np.ndarray
) -> int:
    """The pair query as a cell list: directed pairs within ``radius``, sorted by source then destination,
    with their distances (:func:`compiled.cabs`, as the references' complex ``abs``), into ``src``,
    ``dst`` and ``dist``. Returns how many pairs there are, or minus that number when they do not all
    fit (the arrays then hold the first ones).

    A squared-distance test with a margin far above its rounding error skips the candidates that are
    clearly out of range before the exact distance is taken."""
    n = x.shape[0]
    if n == 0:
        return 0
    x0, y0 = x.min(), y.min()
    span = max(x.max() - x0, y.max() - y0)
    size = max(radius * (1.0 + 1e-9), span / MAX_CELLS_PER_SIDE, 1e-12)
    cell_x = ((x - x0) / size).astype(np.intp)
    cell_y = ((y - y0) / size).astype(np.intp)
    columns, rows = cell_x.max() + 1, cell_y.max() + 1
    cell = cell_x * rows + cell_y
    first = np.zeros(columns * rows + 1, dtype=np.intp)
    for i in range(n):
        first[cell[i] + 1] += 1
    first = np.cumsum(first)
    filled = first[:-1].copy()
    members = np.empty(n, dtype=np.intp)
    for i in range(n):
        members[filled[cell[i]]] = i
        filled[cell[i]] += 1
    reach = (radius * (1.0 + 1e-9)) ** 2
    capacity = src.shape[0]
    found, found_dist = np.empty(n, dtype=np.intp), np.empty(n)
    m = 0
    for i in range(n):
        k = 0
        xi, yi = x[i], y[i]
        for cx in range(max(cell_x[i] - 1, 0), min(cell_x[i] + 2, columns)):
            for cy in range(max(cell_y[i] - 1, 0), min(cell_y[i] + 2, rows)):
                c = cx * rows + cy
                for member in range(first[c], first[c + 1]):
                    j = members[member]
                    dx, dy = x[j] - xi, y[j] - yi
                    if j != i and dx * dx + dy * dy <= reach:
                        d = compiled.cabs(dx, dy)
                        if d <= radius:
                            b = k - 1
                            while b >= 0 and found[b] > j:
                                found[b + 1], found_dist[b + 1] = found[b], found_dist[b]
                                b -= 1
                            found[b + 1], found_dist[b + 1] = j, d
                            k += 1
        for a in range(k):
            if m < capacity:
                src[m], dst[m], dist[m] = i, found[a], found_dist[a]
            m += 1
    return m if m <= capacity else -m


@numba.njit(cache=True)
def around_compiled(x: np.ndarray, y: np.ndarray, bodies: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """:meth:`Neighbours.around` for small swarms: each body's row of the distance matrix, in order."""
    n = x.shape[0]
    k_out, other_out = np.empty(len(bodies) * n, dtype=np.intp), np.empty(len(bodies) * n, dtype=np.intp)
    m = around_into(x, y, bodies, radius, k_out, other_out)
    return k_out[:m].copy(), other_out[:m].copy()


@numba.njit(cache=True)
def around_into(
    x: np.ndarray, y: np.ndarray, bodies: np.ndarray, radius: float, k_out: np.ndarray, other_out: np.ndarray
) -> int:
    """:func:`around_compiled` into ``k_out`` and ``other_out`` (room for ``len(bodies) * len(x)``
    entries); returns how many it wrote."""
    n = x.shape[0]
    m = 0
    for k in range(len(bodies)):
        b = bodies[k]
        for j in range(n):
            if j != b and compiled.cabs(x[j] - x[b], y[j] - y[b]) <= radius:
                k_out[m], other_out[m] = k, j
                m += 1
    return m
