"""Who is near whom: one pair query per step, shared by every layer.

The radio and the IR rays both need the bodies near each robot. One query
over all body centres, at the larger of the two ranges, gives every
candidate pair; each layer keeps the pairs within its own range. Pairs are
stored in both directions and sorted by source, so "all neighbours of these
sources" is a vectorised ragged expansion, and the reversed pairs
(``dst -> src``) come out grouped by receiver.

The query is a ``cKDTree.query_pairs`` for large swarms. Up to
``DENSE_LIMIT`` bodies (every thesis scenario) a full distance matrix is
cheaper than building a tree, and gives the same pairs (tested), so it is
used there instead. Within one source's group the order of the pairs
differs between the two, but each is deterministic.

The camera looks farther (1 m by default) but only at the few red objects:
:meth:`Neighbours.around` gives the bodies near each of them.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

DENSE_LIMIT = 64
RADIX_LIMIT = np.iinfo(np.uint16).max + 1
"""Up to this many bodies the pairs are sorted by source as 16-bit keys, which numpy's stable
argsort sorts by radix (3x faster at 1,000 robots; the order is the same)."""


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
        self.points = centres[:, 0] + 1j * centres[:, 1]
        """Centres as complex numbers ``x + iy``."""
        self._tree: cKDTree | None = None
        self._matrix: np.ndarray | None = None
        if self.n_bodies <= DENSE_LIMIT:
            matrix = np.abs(self.points[None, :] - self.points[:, None])
            np.fill_diagonal(matrix, np.inf)
            self.src, self.dst = np.nonzero(matrix <= radius)
            self.dist = matrix[self.src, self.dst]
            self._matrix = matrix
        else:
            self._tree = cKDTree(centres)
            pairs = self._tree.query_pairs(radius, output_type="ndarray")
            both = np.concatenate((pairs, pairs[:, ::-1]))
            source = both[:, 0].astype(np.uint16) if self.n_bodies <= RADIX_LIMIT else both[:, 0]
            both = both[np.argsort(source, kind="stable")]
            self.src = both[:, 0]
            self.dst = both[:, 1]
            self.dist = np.abs(self.points[self.dst] - self.points[self.src])
        self.counts = np.bincount(self.src, minlength=self.n_bodies)
        self.starts = np.cumsum(self.counts) - self.counts

    def around(self, bodies: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray]:
        """Every other body within ``radius`` of each of ``bodies``: ``(k, other)``, grouped by ``k``."""
        if self._matrix is not None:
            k, other = np.nonzero(self._matrix[bodies] <= radius)
            return k, other
        if self._tree is None:
            self._tree = cKDTree(self.centres)
        found = self._tree.query_ball_point(self.centres[bodies], radius)
        counts = np.array([len(f) for f in found], dtype=np.intp)
        others = np.concatenate(found).astype(np.intp) if counts.sum() else np.zeros(0, dtype=np.intp)
        k = np.repeat(np.arange(len(bodies)), counts)
        keep = others != bodies[k]
        return k[keep], others[keep]
