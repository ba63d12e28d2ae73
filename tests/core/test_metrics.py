import math

import numpy as np
import pytest

from holdframe.core.bilateral import FilterParams, retime
from holdframe.core.metrics import (
    distance_to_path,
    extreme_poses,
    hold_edge_speed,
    peak_speed,
    share_near,
    speed_spikes,
    timing_figures,
)
from holdframe.core.trajectory import Trajectory


def sine(amplitude=100.0):
    t = np.arange(0, 4 + 1e-9, 1 / 120)
    return Trajectory(t, np.c_[amplitude * np.sin(np.pi * t), np.zeros_like(t)])


def test_extreme_poses_of_a_sinusoid_are_its_peaks_and_ends():
    poses = extreme_poses(sine())
    # in order: the start, peak, trough, peak, trough, the end
    np.testing.assert_allclose(poses[:, 0], [0, 100, -100, 100, -100, 0], atol=0.1)


def test_share_near_counts_time_not_samples():
    # dense samples in the first half, sparse in the second: half the *time* is near x = 0
    t = np.r_[np.linspace(0, 1, 1000), np.linspace(1.01, 2, 10)]
    x = np.where(t <= 1, 0.0, 50.0)
    traj = Trajectory(t, np.c_[x, 0 * x])
    assert share_near(traj, np.array([[0.0, 0.0]]), 1.0) == pytest.approx(0.5, abs=0.02)


def test_peak_speed_and_distance_to_path():
    traj = Trajectory([0, 1, 2], [[0, 0], [10, 0], [10, 30]])
    assert peak_speed(traj) == pytest.approx(30.0)
    d = distance_to_path(np.array([[5.0, 3.0], [12.0, 15.0]]), traj.points)
    np.testing.assert_allclose(d, [3.0, 2.0])


def test_figures_show_the_hold_and_no_deviation_for_the_bilateral_filter():
    traj = sine()
    result = retime(traj, FilterParams(0.2, 20.0))
    figures = timing_figures(traj, result.retimed, result.source_t)
    assert figures.share_near_extremes_after > figures.share_near_extremes_before + 0.08
    assert figures.path_deviation < 1e-9
    assert not figures.runs_backwards
    assert figures.peak_speed_after > figures.peak_speed_before


def test_jittery_hand_drawn_speed_does_not_make_every_sample_extreme():
    rng = np.random.default_rng(4)
    t = np.cumsum(rng.uniform(0.004, 0.016, 400))
    x = 300 * np.sin(1.5 * t) + rng.normal(0, 1.0, len(t))
    y = 100 * np.cos(0.7 * t) + rng.normal(0, 1.0, len(t))
    poses = extreme_poses(Trajectory(t - t[0], np.c_[x, y]))
    # ~2.6 s of motion: the ends plus a couple of turns, not hundreds of jitter minima
    assert 2 <= len(poses) <= 6


def test_a_pause_is_an_extreme_pose():
    t = np.arange(0, 3, 1 / 120)
    x = np.where(t < 1, 100 * t, np.where(t < 2, 100.0, 100 + 100 * (t - 2)))
    poses = extreme_poses(Trajectory(t, np.c_[x, 0 * x]))
    assert np.any(np.abs(poses[:, 0] - 100) < 1) and len(poses) == 3


def stop_and_go(ease_in: bool):
    """Right at 240 px/s for 1 s, rest 1 s, right again; optionally slowing in over 0.4 s."""
    t = np.arange(0, 3 + 1e-9, 1 / 240)
    x = np.where(t < 1, 240 * t, np.where(t < 2, 240.0, 240 + 240 * (t - 2)))
    if ease_in:  # spend 0.6 s on the last 72 px before the rest: speed falls to 0 quadratically
        u = np.clip((t - 0.4) / 0.6, 0, 1)
        x = np.where((t > 0.4) & (t < 1), 96 + 144 * (1 - (1 - u) ** 3), x)
        x = np.where(t <= 0.4, 240 * t, x)
    return Trajectory(t, np.c_[x, 0 * x])


def test_hold_edge_speed_of_a_dead_stop_is_the_full_speed():
    assert hold_edge_speed(stop_and_go(False)) == pytest.approx(1.0, abs=0.01)


def test_hold_edge_speed_of_an_eased_stop_is_small_but_the_dead_start_still_counts():
    # eased into the hold, but it leaves at full speed: the worst edge is the exit
    assert hold_edge_speed(stop_and_go(True)) == pytest.approx(1.0, abs=0.01)
    mirrored = stop_and_go(True)
    half = mirrored.t <= 1.5
    first_half = Trajectory(mirrored.t[half], mirrored.points[half])
    assert hold_edge_speed(first_half) < 0.05


def test_hold_edge_speed_is_nan_without_a_hold():
    assert math.isnan(hold_edge_speed(sine()))


def test_speed_spikes_count_isolated_bursts_only():
    t = np.arange(0, 4 + 1e-9, 1 / 120)
    smooth = Trajectory(t, np.c_[100 * t + 20 * np.sin(3 * t), 0 * t])
    assert speed_spikes(smooth) == 0.0
    x = 100 * t
    x[240:] += 15.0  # one frame jumps 15 px: 18× its neighbours' 0.83 px
    jumpy = Trajectory(t, np.c_[x, 0 * x])
    assert speed_spikes(jumpy) == pytest.approx(1 / 480, abs=1 / 480)
    assert speed_spikes(jumpy) > 0


def test_figures_report_the_new_measures_before_and_after():
    traj = stop_and_go(False)
    result = retime(traj)
    figures = timing_figures(traj, result.retimed, result.source_t, on_path=True)
    assert figures.hold_edge_speed_before == pytest.approx(1.0, abs=0.01)
    assert figures.hold_edge_speed_after < 0.25
    assert figures.speed_spikes_before == 0.0
    assert figures.speed_spikes_after <= 0.01


@pytest.mark.parametrize("dim", [1, 2, 3, 5, 8, 31, 114])
def test_nearest_poses_answer_as_the_k_d_tree_does(dim):
    """`NearestPoses` (brute force, so the editor's first figure needs no scipy.spatial) gives
    scipy's k-d tree's distances bit for bit, bounded or not, ties at the bound included; and
    share_near is the same number either way."""
    from scipy.spatial import cKDTree

    from holdframe.core.metrics import NearestPoses, _within

    rng = np.random.default_rng(dim)
    poses = rng.normal(size=(int(rng.integers(1, 150)), dim)) * 40 + 300
    pts = rng.normal(size=(2000, dim)) * 40 + 300
    tree, brute = cKDTree(poses), NearestPoses(poses)
    plain = tree.query(pts)[0]
    np.testing.assert_array_equal(brute.query(pts)[0], plain)
    for radius in (float(np.median(plain)), float(plain[7]), 1e-9):  # plain[7]: a tie
        np.testing.assert_array_equal(
            brute.query(pts, distance_upper_bound=radius)[0],
            tree.query(pts, distance_upper_bound=radius)[0],
        )
        np.testing.assert_array_equal(_within(brute, pts, radius), _within(tree, pts, radius))


def test_nearest_poses_hand_a_large_query_to_the_k_d_tree(monkeypatch):
    from scipy.spatial import cKDTree

    from holdframe.core import metrics

    rng = np.random.default_rng(3)
    poses, pts = rng.normal(size=(40, 3)), rng.normal(size=(500, 3))
    monkeypatch.setattr(metrics, "BRUTE_PAIRS", 100)
    nearest = metrics.NearestPoses(poses)
    np.testing.assert_array_equal(nearest.query(pts)[0], cKDTree(poses).query(pts)[0])
    assert nearest._tree is not None


@pytest.mark.parametrize("move", [0.3, 0.43])
def test_the_spike_share_counts_a_textbook_ease_in_a_short_move_between_holds(move):
    """Why the first-start example's spike share cannot fall back to issue 7's 3.2 % while its
    0.43 and 0.46 s moves ease into holds at both ends, halving every frame (issue 17): the
    ±0.25 s window around such a move's middle is mostly ease and hold, so its median is far
    below the middle's speed. A move of 0.6 s or more has none."""
    rate = 1000.0

    def eased(length: float) -> Trajectory:
        t = np.arange(0.0, 1.0 + length + 1e-9, 1.0 / rate)
        d = np.minimum(t - 0.5, 0.5 + length - t)  # seconds from the nearer of two 0.5 s holds
        speed = np.where(d > 0, np.exp2(np.minimum(24.0 * d, 4.5)), 0.0)  # halving a frame
        x = np.concatenate([[0.0], np.cumsum(speed[:-1] / rate)])
        return Trajectory(t, np.c_[x, np.zeros_like(x)])

    assert speed_spikes(eased(move)) > 0.1
    assert speed_spikes(eased(0.6)) == 0.0
