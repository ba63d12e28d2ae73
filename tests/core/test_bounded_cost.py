"""Bounded cost of the figures (issue 11): exact distances, near-linear time, bounded memory."""

import tracemalloc

import numpy as np
import pytest

from holdframe.core import metrics
from holdframe.core.metrics import distance_to_path

#: Near-linear: at most this many point–segment distances per point and path vertex (all
#: pairs, quadratic, would be thousands).
PAIRS_PER_SAMPLE = 25


@pytest.fixture
def pairs(monkeypatch):
    """The number of point–segment distances measured (the search's work, on any machine)."""
    counted = [0]
    real = metrics._pair_distances

    def counting(points, sa, sab, p_rows, s_rows):
        counted[0] += len(p_rows)
        return real(points, sa, sab, p_rows, s_rows)

    monkeypatch.setattr(metrics, "_pair_distances", counting)
    return counted


def brute_force(points, path):
    a, ab = path[:-1], np.diff(path, axis=0)
    denom = np.maximum((ab * ab).sum(1), 1e-300)
    out = np.empty(len(points))
    for i, p in enumerate(points):
        u = np.clip(((p - a) * ab).sum(1) / denom, 0, 1)
        out[i] = np.sqrt(((p - (a + u[:, None] * ab)) ** 2).sum(1)).min()
    return out


@pytest.mark.parametrize("seed", range(6))
def test_distance_to_path_is_exact_on_mixed_paths(seed):
    rng = np.random.default_rng(seed)
    n, d = int(rng.integers(2, 300)), int(rng.integers(1, 6))
    steps = rng.normal(size=(n, d)) * rng.choice([0, 1, 10, 1e4], size=(n, 1))
    path = np.cumsum(steps, axis=0)
    points = path[rng.integers(0, n, 150)] + rng.normal(size=(150, d)) * rng.choice([0.01, 1, 100])
    np.testing.assert_allclose(
        distance_to_path(points, path), brute_force(points, path), rtol=1e-9, atol=1e-9
    )


@pytest.mark.parametrize(
    "path",
    [
        np.array([[0.0, 0.0]] * 20_000 + [[1e90, 1e90]]),  # one far outlier after a long hold
        np.repeat(np.array([[0.0, 0.0], [5.0, 5.0], [9.0, 1.0]]), 7000, axis=0),  # all holds
    ],
    ids=["far-outlier", "zero-length-segments"],
)
def test_degenerate_paths_cost_little_memory_and_time(path, pairs):
    points = path + np.array([0.5, -0.5])
    tracemalloc.start()
    got = distance_to_path(points, path)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert pairs[0] <= PAIRS_PER_SAMPLE * (len(points) + len(path)) and peak < 200 * 2**20
    sample = np.random.default_rng(0).integers(0, len(points), 50)
    np.testing.assert_allclose(got[sample], brute_force(points[sample], path), rtol=1e-9)


def test_distance_to_path_on_1e5_samples_is_near_linear(pairs):
    # a long wandering stroke at 120 Hz (14 minutes), and a result that leaves it by a few px
    rng = np.random.default_rng(2)
    heading = np.cumsum(rng.normal(0, 0.05, 100_000))
    path = np.cumsum(np.c_[np.cos(heading), np.sin(heading)] * 2.0, axis=0)
    moved = path + rng.normal(size=path.shape) * 3
    got = distance_to_path(moved, path)
    assert pairs[0] <= PAIRS_PER_SAMPLE * (len(moved) + len(path))
    sample = np.random.default_rng(0).integers(0, len(moved), 30)
    np.testing.assert_allclose(got[sample], brute_force(moved[sample], path), rtol=1e-9)


def test_distance_to_path_in_50_dimensions(pairs):
    walk = np.cumsum(np.random.default_rng(0).normal(size=(20_000, 50)), axis=0)
    moved = walk + np.random.default_rng(1).normal(size=walk.shape) * 0.3
    got = distance_to_path(moved, walk)
    assert pairs[0] <= PAIRS_PER_SAMPLE * (len(moved) + len(walk))
    sample = np.random.default_rng(0).integers(0, len(moved), 20)
    np.testing.assert_allclose(got[sample], brute_force(moved[sample], walk), rtol=1e-9)
