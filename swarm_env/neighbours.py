"""Who is near whom: one KD-tree pair query per step, shared by every layer.

The radio, the IR rays and the camera all need the bodies near each robot.
One ``cKDTree.query_pairs`` over all body centres at the largest of their
ranges gives every candidate pair; each layer then keeps the pairs within
its own range. Pairs are stored in both directions and sorted by source, so
"all neighbours of these sources" is a vectorised ragged expansion.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree


class Neighbours:
    """Directed pairs ``src -> dst`` of bodies closer than ``radius``, sorted by ``src``."""

    def __init__(self, centres: np.ndarray, radius: float) -> None:
        self.n_bodies = len(centres)
        pairs = cKDTree(centres).query_pairs(radius, output_type="ndarray")
        src = np.concatenate((pairs[:, 0], pairs[:, 1]))
        dst = np.concatenate((pairs[:, 1], pairs[:, 0]))
        order = np.argsort(src, kind="stable")
        self.src = src[order]
        self.dst = dst[order]
        self.delta = centres[self.dst] - centres[self.src]
        self.dist = np.hypot(self.delta[:, 0], self.delta[:, 1])
        self.counts = np.bincount(self.src, minlength=self.n_bodies)
        self.starts = np.concatenate(([0], np.cumsum(self.counts)[:-1]))

    def expand(self, sources: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """For each entry ``k`` of ``sources``, every pair leaving ``sources[k]``.

        Returns ``(k, pair)`` arrays of equal length: ``pair`` indexes
        ``src``/``dst``/``dist`` and ``k`` says which source entry it came from.
        """
        counts = self.counts[sources]
        total = int(counts.sum())
        owner = np.repeat(np.arange(len(sources)), counts)
        offset = np.arange(total) - np.repeat(np.cumsum(counts) - counts, counts)
        return owner, self.starts[sources][owner] + offset
