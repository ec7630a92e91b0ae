"""The pair query: its compiled cell list against the numpy references."""

from __future__ import annotations

import numpy as np
import pytest

from swarm_env import neighbours


def _reference_neighbours(centres: np.ndarray, radius: float, dense: bool) -> tuple:
    """Pairs and ``around`` from the numpy references: the distance matrix or the KD-tree."""
    near = neighbours.Neighbours.__new__(neighbours.Neighbours)
    near.n_bodies, near.centres = len(centres), centres
    near.points = centres[:, 0] + 1j * centres[:, 1]
    near._tree, near._matrix = None, None
    return near._pairs_dense(radius) if dense else near._pairs_tree(radius)


@pytest.mark.parametrize("n", [1, 2, 20, 64, 65, 400])
def test_the_compiled_pair_query_equals_both_numpy_references(n):
    rng = np.random.default_rng(n)
    centres = rng.uniform(0.0, np.sqrt(n * 0.225), size=(n, 2))
    centres[n // 2 :] = np.round(centres[n // 2 :], 1)
    near = neighbours.Neighbours(centres, 0.4)
    assert neighbours.USE_KERNELS
    for dense in (True, False):
        reference = _reference_neighbours(centres, 0.4, dense)
        assert all(np.array_equal(a, b) for a, b in zip((near.src, near.dst, near.dist), reference, strict=True))
    if n > 1:
        bodies = np.array([0, n - 1])
        matrix = np.abs(near.points[None, :] - near.points[:, None])
        np.fill_diagonal(matrix, np.inf)
        expected = np.nonzero(matrix[bodies] <= 1.0)
        if n <= neighbours.DENSE_LIMIT:
            assert all(np.array_equal(a, b) for a, b in zip(near.around(bodies, 1.0), expected, strict=True))


def test_the_compiled_complex_centres_equal_numpys_signed_zeros_and_all():
    rng = np.random.default_rng(15)
    centres = rng.normal(size=(20_000, 2)) * 10.0 ** rng.integers(-300, 300, (20_000, 2))
    centres[:16] = [[x, y] for x in (0.0, -0.0, 1.0, -1.0) for y in (0.0, -0.0, 2.0, -2.0)]
    centres[16:19] = [[np.inf, 1.0], [1.0, -np.inf], [-np.inf, -0.0]]
    points = np.empty(len(centres), dtype=complex)
    neighbours._points_into(centres, points)
    assert points.tobytes() == (centres[:, 0] + 1j * centres[:, 1]).tobytes()


def test_pair_buffers_grow_when_full_and_are_overwritten_by_the_next_query():
    rng = np.random.default_rng(3)
    crowded, spread = rng.uniform(0.0, 0.3, size=(40, 2)), rng.uniform(0.0, 6.0, size=(40, 2))
    fresh = [neighbours.Neighbours(centres, 0.4) for centres in (crowded, spread)]
    buffers = neighbours.PairBuffers(40)
    buffers._grow(5)
    assert len(fresh[0].src) > 5
    for centres, expected in zip((crowded, spread), fresh, strict=True):
        near = neighbours.Neighbours(centres, 0.4, buffers)
        assert all(np.array_equal(a, b) for a, b in zip((near.src, near.dst, near.dist, near.points),
                                                        (expected.src, expected.dst, expected.dist, expected.points),
                                                        strict=True))
    assert len(buffers.src) >= 2 * len(fresh[0].src) and np.shares_memory(near.src, buffers.src)
    with pytest.raises(ValueError, match="centres: 3 bodies, but the buffers hold 40"):
        neighbours.Neighbours(crowded[:3], 0.4, buffers)


def test_the_compiled_pair_query_handles_a_spread_out_swarm():
    centres = np.array([[0.0, 0.0], [0.3, 0.0], [5000.0, 0.0], [5000.0, 0.2]])
    near = neighbours.Neighbours(centres, 0.4)
    assert list(zip(near.src.tolist(), near.dst.tolist(), strict=True)) == [(0, 1), (1, 0), (2, 3), (3, 2)]
