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


class Neighbours:
    """Directed pairs ``src -> dst`` of bodies closer than ``radius``, grouped by ``src`` in ascending order."""

    def __init__(self, centres: np.ndarray, radius: float) -> None:
        self.n_bodies = len(centres)
        self.centres = centres
        self.points = _points_compiled(centres) if USE_KERNELS else centres[:, 0] + 1j * centres[:, 1]
        """Centres as complex numbers ``x + iy``."""
        self._tree: cKDTree | None = None
        self._matrix: np.ndarray | None = None
        if USE_KERNELS:
            self.src, self.dst, self.dist = _pairs_compiled(centres[:, 0], centres[:, 1], radius)
        elif self.n_bodies <= DENSE_LIMIT:
            self.src, self.dst, self.dist = self._pairs_dense(radius)
        else:
            self.src, self.dst, self.dist = self._pairs_tree(radius)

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
def _points_compiled(centres: np.ndarray) -> np.ndarray:
    """``centres[:, 0] + 1j * centres[:, 1]`` as numpy rounds it, signed zeros included: ``1j * y`` is
    ``(0 * y - 0) + (0 + y) i`` (each product exact, so fused or not), then ``x`` (as ``x + 0i``) is added."""
    points = np.empty(centres.shape[0], dtype=np.complex128)
    for i in range(centres.shape[0]):
        x, y = centres[i, 0], centres[i, 1]
        points[i] = complex(x + (0.0 * y - 0.0), 0.0 + (0.0 + y))
    return points


@numba.njit(cache=True)
def _pairs_compiled(x: np.ndarray, y: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The pair query as a cell list: directed pairs within ``radius``, sorted by source then destination,
    with their distances (:func:`compiled.cabs`, as the references' complex ``abs``).

    A squared-distance test with a margin far above its rounding error skips the candidates that are
    clearly out of range before the exact distance is taken."""
    n = x.shape[0]
    if n == 0:
        return np.empty(0, dtype=np.intp), np.empty(0, dtype=np.intp), np.empty(0)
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
    capacity = 16 * n
    src, dst, dist = np.empty(capacity, dtype=np.intp), np.empty(capacity, dtype=np.intp), np.empty(capacity)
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
        if m + k > capacity:
            capacity = 2 * (m + k)
            src, dst, dist = _grown(src, m, capacity), _grown(dst, m, capacity), _grown(dist, m, capacity)
        for a in range(k):
            src[m], dst[m], dist[m] = i, found[a], found_dist[a]
            m += 1
    return src[:m].copy(), dst[:m].copy(), dist[:m].copy()


@numba.njit(cache=True)
def _grown(values: np.ndarray, used: int, capacity: int) -> np.ndarray:
    out = np.empty(capacity, dtype=values.dtype)
    out[:used] = values[:used]
    return out


@numba.njit(cache=True)
def around_compiled(x: np.ndarray, y: np.ndarray, bodies: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """:meth:`Neighbours.around` for small swarms: each body's row of the distance matrix, in order."""
    n = x.shape[0]
    k_out, other_out = np.empty(len(bodies) * n, dtype=np.intp), np.empty(len(bodies) * n, dtype=np.intp)
    m = 0
    for k in range(len(bodies)):
        b = bodies[k]
        for j in range(n):
            if j != b and compiled.cabs(x[j] - x[b], y[j] - y[b]) <= radius:
                k_out[m], other_out[m] = k, j
                m += 1
    return k_out[:m].copy(), other_out[:m].copy()
