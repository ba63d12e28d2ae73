"""The comparison methods: each does what the paper says it does, measured the same way."""

import numpy as np
import pytest

from holdframe.core.errors import HoldframeError
from holdframe.core.methods import METHODS, compare, ease_curve, run_method
from holdframe.core.metrics import path_times
from holdframe.core.trajectory import Trajectory

from .helpers import distance_to_polyline


def wave(amplitude=100.0):
    t = np.arange(0, 4 + 1e-9, 1 / 120)
    return Trajectory(t, np.c_[amplitude * np.sin(np.pi * t), 30 * np.sin(2 * np.pi * t)])


def start_stop():
    """Rest, move right at constant speed, rest: the case anticipation is made for."""
    t = np.arange(0, 3 + 1e-9, 1 / 120)
    x = np.clip((t - 1.0) * 200, 0, 200)
    return Trajectory(t, np.c_[x, np.zeros_like(x)])


@pytest.mark.parametrize("name", sorted(METHODS))
def test_every_method_keeps_duration_and_sample_times(name):
    traj = wave()
    result = run_method(name, traj)
    np.testing.assert_array_equal(result.motion.t, traj.t)
    np.testing.assert_allclose(result.at(traj.t), result.motion.points, atol=1e-9)


@pytest.mark.parametrize("name", ["animation-bilateral", "keyframe-ease"])
def test_retiming_methods_stay_on_the_path_and_never_run_backwards(name):
    traj = wave()
    result = run_method(name, traj)
    assert distance_to_polyline(result.motion.points, traj.points).max() < 1e-9
    assert np.all(np.diff(result.source_t) >= 0)
    assert result.source_t[0] == traj.start and result.source_t[-1] == traj.end


def test_image_bilateral_filter_moves_poses_off_the_path():
    traj = wave()
    result = run_method("image-bilateral", traj, {"sigma_s": 0.2, "sigma_v": 20.0})
    assert distance_to_polyline(result.motion.points, traj.points).max() > 2.0


def test_cartoon_filter_anticipates_a_start_by_moving_backwards():
    traj = start_stop()
    result = run_method("cartoon", traj, {"sigma": 0.1, "amount": 1.0})
    x = result.motion.points[:, 0]
    before_start = (traj.t > 0.7) & (traj.t < 1.0)
    assert x[before_start].min() < -1.0  # pulls back before moving off: anticipation
    after_stop = (traj.t > 2.0) & (traj.t < 2.3)
    assert x[after_stop].max() > 201.0  # overshoots the stop: follow-through


def test_keyframe_ease_slows_into_every_extreme_pose():
    traj = wave()
    result = run_method("keyframe-ease", traj, {"curve": "cubic"})
    keys = np.array(result.params["keys"])
    assert len(keys) >= 4
    # right at an interior key the eased warp is flat: speed ~ 0 there
    inner = keys[1:-1]
    eps = 0.004
    moved = np.linalg.norm(result.at(inner + eps) - result.at(inner - eps), axis=1) / (2 * eps)
    original = np.linalg.norm(traj.at(inner + 0.2) - traj.at(inner - 0.2), axis=1) / 0.4
    assert np.all(moved < 0.2 * original)


def test_ease_curves_are_monotone_ease_in_out():
    u = np.linspace(0, 1, 101)
    for curve in ("cosine", "cubic"):
        e = ease_curve(u, curve)
        assert e[0] == 0 and e[-1] == pytest.approx(1)
        assert np.all(np.diff(e) >= 0)
        assert e[5] < 0.05 and e[95] > 0.95  # slow at both ends
        assert e[50] == pytest.approx(0.5, abs=1e-3)


def test_compare_measures_every_method_alike():
    traj = wave()
    report = compare(traj)
    assert set(report) == set(METHODS)
    before = {f.share_near_extremes_before for _, f in report.values()}
    assert len(before) == 1  # one reference for all
    abf = report["animation-bilateral"][1]
    ibf = report["image-bilateral"][1]
    cartoon = report["cartoon"][1]
    assert abf.path_deviation < 1e-9 and not abf.runs_backwards
    assert abf.share_near_extremes_after > abf.share_near_extremes_before
    assert ibf.path_deviation > 1.0
    assert cartoon.path_deviation > 1.0


def test_path_times_follow_a_self_crossing_path_without_jumping():
    t = np.arange(0, 4 + 1e-9, 1 / 60)
    a = 2 * np.pi * t / 4
    traj = Trajectory(t, np.c_[100 * np.sin(a), 50 * np.sin(2 * a)])
    src = path_times(traj, traj)
    np.testing.assert_allclose(src, t, atol=1e-6)


@pytest.mark.parametrize(
    ("name", "values", "message"),
    [
        ("animation-bilateral", {"sigma_s": -1}, "sigma_s"),
        ("image-bilateral", {"sigma_v": 0}, "sigma_v"),
        ("keyframe-ease", {"curve": "wobbly"}, "curve"),
        ("cartoon", {"amount": 99}, "amount"),
        ("cartoon", {"colour": 1}, "unknown parameter"),
        ("nonsense", {}, "unknown method"),
    ],
)
def test_bad_method_parameters_are_named(name, values, message):
    with pytest.raises(HoldframeError, match=message):
        run_method(name, wave(), values)


@pytest.mark.parametrize(
    "t", [[0.0, 1e-9], [0.0, 1e6], [0.0, 0.5, 1.0, 1.0 + 1e-9]], ids=["1ns", "11days", "crowded"]
)
def test_every_method_copes_with_extreme_durations_in_bounded_memory(t):
    rng = np.random.default_rng(1)
    traj = Trajectory(t, rng.normal(0, 100, (len(t), 2)))
    report = compare(traj)
    for result, figures in report.values():
        assert len(result.grid) < 20_000  # grids are bounded by the samples, not the duration
        assert np.all(np.isfinite(result.motion.points))
        assert np.isfinite(figures.share_near_extremes_after)


def test_fresh_work_counts_what_no_kept_distance_saves():
    from holdframe.core.bilateral import FilterParams, retime
    from holdframe.core.methods import fresh_work

    t = np.arange(600) / 120.0
    traj = Trajectory(t, np.c_[np.sin(3 * t), np.cos(2 * t), t])
    size = len(traj) * traj.dim
    assert fresh_work("animation-bilateral", traj, {"sigma_s": 0.2}) == size  # nothing kept yet
    retime(traj, FilterParams(0.2))  # keeps the first pass's distances
    assert fresh_work("animation-bilateral", traj, {"sigma_s": 0.2}) == 0
    assert fresh_work("animation-bilateral", traj, {"sigma_s": 0.15}) == 0  # fewer offsets
    assert fresh_work("animation-bilateral", traj, {"sigma_s": 0.2, "passes": 3}) == 2 * size
    assert fresh_work("animation-bilateral", traj, {"sigma_s": 0.4}) == size  # more offsets
    assert fresh_work("cartoon", traj) == fresh_work("image-bilateral", traj) == size
