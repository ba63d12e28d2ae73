"""The per-motion cache of the filter's first pass: same results, computed once."""

from __future__ import annotations

import gc

import numpy as np
import pytest

from holdframe.core import bilateral, pair_cache
from holdframe.core.bilateral import FilterParams, grid_step, retime, uniform_grid
from holdframe.core.methods import run_method
from holdframe.core.trajectory import Trajectory


def motion(dim: int, n: int = 900, seed: int = 0) -> Trajectory:
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.uniform(0.004, 0.012, n))
    return Trajectory(t, np.cumsum(rng.normal(size=(n, dim)), axis=0))


def uncached_offsets(traj: Trajectory, sigma_s: float, sigma_v: float) -> np.ndarray:
    grid = uniform_grid(traj, grid_step(traj, sigma_s))
    h = float(grid[1] - grid[0])
    return bilateral._bilateral_offsets(traj.at(grid), h, sigma_s, sigma_v)


@pytest.mark.parametrize("dim", [1, 2, 3, 6, 114])
def test_cached_first_pass_matches_the_direct_kernel(dim):
    """The cached kernel sums the same weights in another order (matrix–vector products), kept
    as float32 (`pair_cache.RANGE_ROW_DTYPE`): offsets within 1 µs of the float64 kernel's."""
    traj = motion(dim)
    # σs small, then larger (the table grows), then small again (a prefix of it)
    for sigma_s in (0.12, 0.3, 0.15):
        grid = uniform_grid(traj, grid_step(traj, sigma_s))
        h = float(grid[1] - grid[0])
        cached = pair_cache.grid_distances(traj, grid)
        got = bilateral._bilateral_offsets(cached.poses, h, sigma_s, 2.5, cached)
        np.testing.assert_allclose(got, uncached_offsets(traj, sigma_s, 2.5), rtol=0, atol=1e-6)
        poses = traj.at(grid)
        np.testing.assert_array_equal(
            bilateral.bilateral_values(poses, poses, h, sigma_s, 2.5, cached),
            bilateral.bilateral_values(poses, poses, h, sigma_s, 2.5),
        )


def test_a_control_change_reuses_the_distances(monkeypatch):
    traj = motion(114)
    first = retime(traj, FilterParams(0.2, 3.0, ease=0.0))
    grid = first.grid_t
    cached = pair_cache.grid_distances(traj, grid)
    tables = cached.tables(1)
    eased = pair_cache.grid_distances(traj, grid, "point-gated")
    computed = []
    for module in (bilateral, pair_cache):
        monkeypatch.setattr(
            module, "offset_squared_distances", lambda *a, **k: computed.append(1) or 0.0
        )
    for sigma_v, strength, sigma_s in ((1.0, 1.0, 0.2), (7.0, 0.5, 0.2), (2.0, 1.5, 0.18)):
        retime(traj, FilterParams(sigma_s, sigma_v, 1, strength, 0.0))
    assert computed == []  # no pose distance was computed again
    assert cached.tables(1)[0] is tables[0]
    assert eased is not cached  # the eased filter's point-reflected distances are kept apart


@pytest.mark.parametrize("ease", [0.0, 0.08])
def test_passes_strength_and_ease_match_the_filter_without_the_cache(monkeypatch, ease):
    traj = motion(4, seed=2)
    params = FilterParams(0.25, 1.5, 3, 1.4, ease)
    cached = retime(traj, params)

    def uncached(t, g, kind="mirror", poses_at=None):
        return pair_cache.PairDistances(g, (poses_at or t.at)(g), kind)

    monkeypatch.setattr(bilateral, "grid_distances", uncached)
    monkeypatch.setattr(pair_cache.PairDistances, "fits", lambda self, half: False)
    direct = retime(traj, params)
    # within a microsecond (the cached range weights are float32), a ten-thousandth of a unit
    np.testing.assert_allclose(cached.grid_warp, direct.grid_warp, rtol=0, atol=1e-6)
    np.testing.assert_allclose(cached.retimed.points, direct.retimed.points, rtol=0, atol=1e-4)
    a = run_method("image-bilateral", traj, {"sigma_s": 0.2, "sigma_v": 2.0})
    b = run_method("image-bilateral", motion(4, seed=2), {"sigma_s": 0.2, "sigma_v": 2.0})
    np.testing.assert_array_equal(a.motion.points, b.motion.points)


def test_a_sigma_s_change_computes_no_range_weight_again(monkeypatch):
    """σs changes only the temporal taps: the range weights of the pairs are kept per σv."""
    traj = motion(114, n=600)
    retime(traj, FilterParams(0.3, 4.0, ease=0.05))  # fills the rows up to σs = 0.3 s
    m = len(pair_cache.grid_distances(traj, retime(traj, FilterParams(0.3, 4.0)).grid_t).poses)
    sizes = []
    real = np.exp
    monkeypatch.setattr(np, "exp", lambda x, *a, **k: sizes.append(np.size(x)) or real(x, *a, **k))
    for sigma_s in (0.2, 0.25, 0.15):
        retime(traj, FilterParams(sigma_s, 4.0, ease=0.05))
    assert sizes and max(sizes) < m  # only the taps (one per offset) and the ease's kernel
    sizes.clear()
    retime(traj, FilterParams(0.2, 5.0, ease=0.05))  # a new σv: the weights are recomputed
    assert max(sizes) >= m


def test_entries_go_with_their_motion():
    traj = motion(2, seed=5)
    retime(traj, FilterParams(0.2))
    key = id(traj)
    assert key in pair_cache._by_motion
    del traj
    gc.collect()
    assert key not in pair_cache._by_motion


@pytest.mark.parametrize("ease", [0.0, 0.06])
def test_distances_prepared_ahead_serve_a_larger_sigma_s_unchanged(monkeypatch, ease):
    traj = motion(114, seed=4)
    retime(traj, FilterParams(0.15, 3.0, ease=ease))
    bilateral.prepare_pairs(traj, FilterParams(0.15, 3.0, ease=ease), 0.3)
    computed = []
    real = pair_cache.offset_squared_distances

    def counted(*args, **kwargs):
        computed.append(1)
        return real(*args, **kwargs)

    monkeypatch.setattr(pair_cache, "offset_squared_distances", counted)
    for sigma_s in (0.2, 0.25, 0.3):  # a drag upwards: every offset was computed ahead
        prepared = retime(traj, FilterParams(sigma_s, 3.0, ease=ease))
        assert computed == []
        fresh = retime(Trajectory(traj.t, traj.points), FilterParams(sigma_s, 3.0, ease=ease))
        computed.clear()  # the fresh motion's own distances
        np.testing.assert_allclose(prepared.grid_warp, fresh.grid_warp, rtol=0, atol=1e-12)


def test_tables_grown_by_two_threads_at_once_are_the_tables_grown_by_one():
    import threading

    traj = motion(114, seed=5)
    grid = uniform_grid(traj, grid_step(traj, 0.2))
    alone = pair_cache.PairDistances(grid, traj.at(grid)).tables(60)
    shared = pair_cache.PairDistances(grid, traj.at(grid))
    start = threading.Barrier(3)
    got: list = []

    def grow(half: int) -> None:
        start.wait()
        got.append(shared.tables(half))

    threads = [threading.Thread(target=grow, args=(h,)) for h in (35, 60, 48)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(shared.tables(60)) == 60  # each offset once, in order
    for table, expected in zip(shared.tables(60), alone, strict=True):
        np.testing.assert_array_equal(table, expected)
    assert sorted(len(tables) for tables in got) == [35, 48, 60]


# -- a long reach takes a coarser grid -----------------------------------------------------------


def sampled(rate: float, seconds: float) -> Trajectory:
    t = np.arange(int(rate * seconds)) / rate
    return Trajectory(t, np.c_[300 * np.sin(t), 200 * np.sin(0.7 * t) ** 3])


@pytest.mark.parametrize("rate", [60.0, 120.0, 240.0])
def test_a_long_reach_spans_at_most_max_kernel_offsets_on_a_grid_coarser_by_powers_of_two(rate):
    traj = sampled(rate, 40.0)
    interval = 1.0 / rate
    for sigma_s in (0.05, 0.2, 0.5, 1.0, 2.5, 6.0, 10.0):
        h = grid_step(traj, sigma_s)
        offsets = bilateral._half_window(h, sigma_s)
        assert offsets <= bilateral.MAX_KERNEL_OFFSETS
        if 3 * sigma_s <= bilateral.MAX_KERNEL_OFFSETS * interval:  # as before: the input's
            assert h == pytest.approx(min(interval, sigma_s / 12), rel=1e-12)
        else:  # the coarsest it needs, in powers of two of the input's interval
            doublings = np.log2(h / interval)
            assert doublings == pytest.approx(round(doublings), abs=1e-9)
            assert offsets > bilateral.MAX_KERNEL_OFFSETS // 2
            assert sigma_s / h >= 42  # still 42 taps or more per σs


def test_the_coarser_grid_keeps_the_warp_of_the_fine_one(monkeypatch):
    """σs = 1.5 s on a 120 Hz capture-like motion: 4× coarser grid, nearly the same timing."""
    from tests.core.test_ease import capture

    traj = capture("cmu_131_01_start_walk_stop.bvh")
    coarse_step = grid_step(traj, 1.5)
    coarse = retime(traj, FilterParams(1.5))
    monkeypatch.setattr(bilateral, "MAX_KERNEL_OFFSETS", 1 << 30)
    fine = retime(traj, FilterParams(1.5))
    # the kernel's grid (the shaping stage then runs both on its own 120 Hz grid)
    assert coarse_step > 3 * grid_step(traj, 1.5)
    gap = np.abs(coarse.source_t - fine.source_t)
    moved = np.abs(fine.source_t - traj.t).max()  # how far the filter moves time at all
    assert np.median(gap) < 0.01 and gap.max() < 0.1 * moved  # (a quarter of a 24 fps frame)


# -- distances of many dimensions from matrix products ---------------------------------------------


@pytest.mark.parametrize("dim", [8, 31, 115])
def test_the_matrix_product_distances_are_the_differences_distances(dim):
    """‖a‖² + ‖b‖² − 2a·b (`distance_band`, D ≥ `GRAM_MIN_DIM`) against ‖a − b‖² computed
    from the differences in float64, on a walk far from the origin with a hold (a pose
    repeated): within 10⁻¹² of the largest distance, never negative."""
    rng = np.random.default_rng(dim)
    poses = np.cumsum(rng.normal(size=(300, dim)), axis=0) + rng.uniform(-500, 500, dim)
    poses[100:140] = poses[100]  # a hold: the same pose again and again
    half = 50
    padded = pair_cache.pad_for("point")(poses, half)
    band = pair_cache.distance_band(padded, half, -half, len(poses), 1, half)
    for k in range(1, half + 1):
        diff = padded[k:] - padded[:-k]
        direct = np.einsum("ij,ij->i", diff, diff)[: len(poses) + half]
        np.testing.assert_allclose(band[k - 1], direct, rtol=0, atol=1e-12 * direct.max())
    assert band.min() >= 0.0


def test_the_kernel_of_many_dimensions_matches_the_differences_kernel(monkeypatch):
    """The retime of a 114-D capture with distances from matrix products, against the same
    retime with every distance from the differences (`GRAM_MIN_DIM` out of reach): the
    warp within 10⁻⁹ s, the poses within 10⁻⁶."""
    traj = motion(114, n=700, seed=8)
    params = [FilterParams(0.2, 3.0, ease=0.0), FilterParams(0.2, 3.0), FilterParams(0.3, 3.0, 2)]
    fast = [retime(traj, p) for p in params]
    fast_uncached = bilateral._bilateral_offsets(traj.points, 0.01, 0.2, 3.0)
    monkeypatch.setattr(pair_cache, "GRAM_MIN_DIM", 10**6)
    monkeypatch.setattr(bilateral, "GRAM_MIN_DIM", 10**6)
    slow_traj = Trajectory(traj.t, traj.points)  # nothing kept from the first runs
    for p, got in zip(params, fast, strict=True):
        want = retime(slow_traj, p)
        np.testing.assert_allclose(got.grid_warp, want.grid_warp, rtol=0, atol=1e-9)
        np.testing.assert_allclose(got.retimed.points, want.retimed.points, rtol=0, atol=1e-6)
    slow_uncached = bilateral._bilateral_offsets(traj.points, 0.01, 0.2, 3.0)
    np.testing.assert_allclose(fast_uncached, slow_uncached, rtol=0, atol=1e-12)


def test_tables_of_many_dimensions_grow_a_tile_of_offsets_at_a_time(monkeypatch):
    """A band computes whole tiles of offsets, so the tables keep them all: growing by one
    offset afterwards computes nothing, and the tables asked for are those asked for."""
    traj = motion(114, seed=6)
    grid = uniform_grid(traj, grid_step(traj, 0.2))
    cached = pair_cache.PairDistances(grid, traj.at(grid))
    assert len(cached.tables(5)) == 5
    assert cached.has(pair_cache.TILE_OFFSETS)
    computed = []
    monkeypatch.setattr(pair_cache, "distance_band", lambda *a: computed.append(1))
    assert len(cached.tables(6)) == 6 and computed == []
    fresh = pair_cache.PairDistances(grid, traj.at(grid))
    monkeypatch.undo()
    for got, want in zip(cached.tables(30), fresh.tables(30), strict=True):
        np.testing.assert_array_equal(got, want)
