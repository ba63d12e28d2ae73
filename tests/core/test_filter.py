"""The animation bilateral filter: properties P1–P7 of DESIGN.md §1 and worked cases."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from holdframe.core.bilateral import MAX_EASE, FilterParams, auto_sigma_v, retime
from holdframe.core.errors import HoldframeError
from holdframe.core.trajectory import Trajectory

from .helpers import distance_to_polyline, share_near_extremes

RATE = 120.0


def sinusoid(amplitude=100.0, period=2.0, duration=4.0, rate=RATE):
    t = np.arange(0, duration + 1e-9, 1 / rate)
    x = amplitude * np.sin(2 * np.pi * t / period)
    return Trajectory(t, np.c_[x, np.zeros_like(x)])


def corner(speed=100.0, leg=1.0, rate=RATE):
    """An L-shaped path at constant speed: right for `leg` seconds, then up."""
    t = np.arange(0, 2 * leg + 1e-9, 1 / rate)
    first = t <= leg
    x = np.where(first, speed * t, speed * leg)
    y = np.where(first, 0.0, speed * (t - leg))
    return Trajectory(t, np.c_[x, y])


# -- hypothesis strategies --------------------------------------------------------------------


@st.composite
def random_paths(draw, min_samples=8, max_samples=160):
    """Random 2-D paths with irregular, strictly increasing times."""
    n = draw(st.integers(min_samples, max_samples))
    seed = draw(st.integers(0, 2**31 - 1))
    rng = np.random.default_rng(seed)
    steps = rng.uniform(0.002, 0.05, n - 1)
    t = np.concatenate([[0.0], np.cumsum(steps)]) + draw(st.floats(-100, 100))
    scale = draw(st.floats(0.1, 500))
    walk = np.cumsum(rng.normal(0, 1, (n, 2)) * rng.uniform(0, 2, (n, 1)), axis=0) * scale
    return Trajectory(t, walk)


params_strategy = st.builds(
    FilterParams,
    sigma_s=st.floats(0.01, 1.0),
    sigma_v=st.one_of(st.none(), st.floats(0.01, 1000)),
    passes=st.integers(1, 3),
    strength=st.floats(0.0, 2.0),
    ease=st.one_of(st.just(0.0), st.floats(0.0, MAX_EASE)),
)


# -- P1: on the path --------------------------------------------------------------------------


@settings(max_examples=60, deadline=None)
@given(random_paths(), params_strategy)
def test_p1_every_retimed_sample_lies_on_the_original_polyline(traj, params):
    result = retime(traj, params)
    scale = max(np.ptp(traj.points), 1.0)
    dist = distance_to_polyline(result.retimed.points, traj.points)
    assert dist.max() <= 1e-9 * scale


def test_p1_retimed_points_are_the_original_poses_at_the_source_times():
    traj = corner()
    result = retime(traj, FilterParams(sigma_s=0.2))
    np.testing.assert_allclose(result.retimed.points, traj.at(result.source_t))


# -- P2, P3: ends fixed, never backwards ------------------------------------------------------


@settings(max_examples=80, deadline=None)
@given(random_paths(), params_strategy)
def test_p2_p3_ends_fixed_and_warp_non_decreasing(traj, params):
    result = retime(traj, params)
    assert result.source_t[0] == traj.start
    assert result.source_t[-1] == traj.end
    assert np.all(np.diff(result.source_t) >= 0)
    assert np.all(np.diff(result.grid_warp) >= 0)
    np.testing.assert_array_equal(result.retimed.points[[0, -1]], traj.points[[0, -1]])


def figure_eight(rate=RATE, duration=4.0):
    t = np.arange(0, duration + 1e-9, 1 / rate)
    a = 2 * np.pi * t / duration * 2
    return Trajectory(t, np.c_[200 * np.sin(a), 100 * np.sin(2 * a)])


def test_p3_figure_eight_with_large_sigma_s_would_run_backwards_but_does_not():
    traj = figure_eight()
    result = retime(traj, FilterParams(sigma_s=0.5))
    assert np.all(np.diff(result.source_t) >= 0)


def test_p2_ends_are_not_dragged_inward_near_the_ends():
    # A motion that lingers at its start: a plain renormalised filter would pull t' forward at
    # the start; with reflection t'(start) is exactly start and stays close to it just after.
    traj = sinusoid()
    result = retime(traj, FilterParams(sigma_s=0.2, sigma_v=20))
    assert result.source_t[0] == 0.0
    assert result.source_t[-1] == traj.end


# -- P4: identity where nothing should happen -------------------------------------------------


@settings(max_examples=40, deadline=None)
@given(random_paths(), st.floats(0.01, 1.0), st.floats(0.0, MAX_EASE))
def test_p4_strength_zero_is_the_identity(traj, sigma_s, ease):
    result = retime(traj, FilterParams(sigma_s=sigma_s, strength=0.0, ease=ease))
    np.testing.assert_allclose(result.source_t, traj.t, rtol=0, atol=1e-9)
    np.testing.assert_allclose(result.retimed.points, traj.points, atol=1e-9)


def test_p4_constant_speed_straight_line_is_unchanged_in_the_interior():
    t = np.arange(0, 3 + 1e-9, 1 / RATE)
    traj = Trajectory(t, np.c_[50 * t + 10, -20 * t])
    sigma_s = 0.2
    plain = {"ease": 0.0, "exaggeration": 0.0, "accent": 0.0}
    result = retime(traj, FilterParams(sigma_s=sigma_s, sigma_v=5.0, **plain))
    interior = (t > 3 * sigma_s) & (t < t[-1] - 3 * sigma_s)
    np.testing.assert_allclose(result.source_t[interior], t[interior], atol=1e-9)


@pytest.mark.parametrize("ease", [0.03, 0.06, MAX_EASE])
def test_p4_with_ease_a_constant_speed_line_is_unchanged_everywhere(ease):
    # point-reflected ends: the line runs on through its ends, so with ends "continue" not even
    # the ends are held (resting ends, the default, start and stop it: test_cartoon_timing)
    t = np.arange(0, 3 + 1e-9, 1 / RATE)
    traj = Trajectory(t, np.c_[50 * t + 10, -20 * t])
    result = retime(traj, FilterParams(sigma_s=0.2, sigma_v=5.0, ease=ease, ends="continue"))
    np.testing.assert_allclose(result.source_t, t, atol=1e-9)


@settings(max_examples=40, deadline=None)
@given(random_paths(), st.floats(0.01, 0.5))
def test_p4_huge_sigma_v_is_the_identity(traj, sigma_s):
    plain = {"ease": 0.0, "exaggeration": 0.0, "accent": 0.0}
    result = retime(traj, FilterParams(sigma_s=sigma_s, sigma_v=1e12, **plain))
    np.testing.assert_allclose(result.source_t, traj.t, atol=1e-9 * max(1.0, traj.duration))


@pytest.mark.parametrize("ease", [0.03, 0.06])
def test_p4_with_ease_huge_sigma_v_leaves_evenly_spaced_motion_alone(ease):
    # σv → ∞ makes the bilateral stage the identity; the ease then only smooths the spacing,
    # which on a circle at constant speed is already smooth: nothing changes, ends included
    # (ends "continue"; the gentle curve is no turn to accent)
    t = np.arange(0, 2 + 1e-9, 1 / RATE)
    traj = Trajectory(t, np.c_[100 * np.cos(3 * t), 100 * np.sin(3 * t)])
    result = retime(traj, FilterParams(sigma_s=0.2, sigma_v=1e12, ease=ease, ends="continue"))
    np.testing.assert_allclose(result.source_t, t, atol=1e-7)


# -- P5: a filter on motion, not on coordinates -----------------------------------------------


@settings(max_examples=40, deadline=None)
@given(
    random_paths(),
    st.floats(0.02, 0.5),
    st.floats(0.0, 2 * np.pi),
    st.floats(-1000, 1000),
    st.floats(0.1, 10),
)
def test_p5_rigid_motions_and_scaled_sigma_v_leave_the_warp_unchanged(
    traj, sigma_s, angle, shift, k
):
    sigma_v = float(np.ptp(traj.points)) * 0.1 + 1e-3
    base = retime(traj, FilterParams(sigma_s=sigma_s, sigma_v=sigma_v)).source_t
    rot = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    moved = Trajectory(traj.t, traj.points @ rot.T + shift)
    tol = 1e-6 * max(1.0, traj.duration)
    np.testing.assert_allclose(
        retime(moved, FilterParams(sigma_s=sigma_s, sigma_v=sigma_v)).source_t, base, atol=tol
    )
    scaled = Trajectory(traj.t, traj.points * k)
    np.testing.assert_allclose(
        retime(scaled, FilterParams(sigma_s=sigma_s, sigma_v=sigma_v * k)).source_t,
        base,
        atol=tol,
    )


@pytest.mark.parametrize("seed", [19, 94, 165, 716, 839, 996])
def test_p5_holds_where_rounding_once_flipped_a_decision(seed):
    # random walks on which a 1e-16 change of the poses once changed the warp by up to 0.06 s:
    # a rest showing no source time, a hold squeezed to nothing, a solver stopped early
    rng = np.random.default_rng(seed)
    n = int(rng.integers(8, 160))
    t = np.concatenate([[0.0], np.cumsum(rng.uniform(0.002, 0.05, n - 1))])
    scale = rng.uniform(0.1, 500)
    walk = np.cumsum(rng.normal(0, 1, (n, 2)) * rng.uniform(0, 2, (n, 1)), axis=0) * scale
    sigma_s, angle = rng.uniform(0.02, 0.5), rng.uniform(0, 6.28)
    shift, k = rng.uniform(-1000, 1000), rng.uniform(0.1, 10)
    sigma_v = float(np.ptp(walk)) * 0.1 + 1e-3
    base = retime(Trajectory(t, walk), FilterParams(sigma_s, sigma_v)).source_t
    rot = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    moved = retime(Trajectory(t, walk @ rot.T + shift), FilterParams(sigma_s, sigma_v)).source_t
    scaled = retime(Trajectory(t, walk * k), FilterParams(sigma_s, sigma_v * k)).source_t
    np.testing.assert_allclose(moved, base, atol=1e-6)
    np.testing.assert_allclose(scaled, base, atol=1e-6)


def test_p5_automatic_sigma_v_scales_with_space():
    traj = figure_eight()
    scaled = Trajectory(traj.t, traj.points * 3)
    assert auto_sigma_v(scaled, 0.2) == pytest.approx(3 * auto_sigma_v(traj, 0.2))
    np.testing.assert_allclose(
        retime(scaled, FilterParams(0.2)).source_t,
        retime(traj, FilterParams(0.2)).source_t,
        atol=1e-9,
    )


# -- P6: the hold grows -----------------------------------------------------------------------


@pytest.mark.parametrize(("ease", "gain"), [(0.0, 0.1), (0.06, 0.08)])
def test_p6_sinusoid_spends_more_time_near_its_extremes(ease, gain):
    # the ease smooths the spacing, so it gives back a little of the hold (default: 0.06 s)
    amplitude = 100.0
    traj = sinusoid(amplitude)
    before = share_near_extremes(traj.points[:, 0], amplitude)
    result = retime(traj, FilterParams(sigma_s=0.2, sigma_v=0.2 * amplitude, ease=ease))
    after = share_near_extremes(result.retimed.points[:, 0], amplitude)
    assert before == pytest.approx(0.29, abs=0.02)  # the geometry of a sine: 2·acos(0.9)/π
    assert after > before + gain


def test_p6_more_passes_and_more_strength_hold_longer():
    amplitude = 100.0
    traj = sinusoid(amplitude)
    shares = [
        share_near_extremes(
            retime(traj, FilterParams(0.2, 20.0, passes, strength)).retimed.points[:, 0], amplitude
        )
        for passes, strength in [(1, 0.5), (1, 1.0), (3, 1.0)]
    ]
    assert shares[0] < shares[1] < shares[2]


@pytest.mark.parametrize(("ease", "factor"), [(0.0, 0.8), (0.06, 0.9)])
def test_p6_corner_of_a_constant_speed_path_slows_down(ease, factor):
    traj = corner(speed=100.0)
    result = retime(traj, FilterParams(sigma_s=0.2, ease=ease))
    at_corner = np.argmin(np.abs(traj.t - 1.0))
    speed_before = traj.speed()[at_corner]
    speed_after = result.retimed.speed()[at_corner]
    assert speed_before == pytest.approx(100.0)
    assert speed_after < factor * speed_before
    # and the legs away from the corner and the ends are traversed faster to keep the duration
    mid_leg = np.argmin(np.abs(traj.t - 0.5))
    assert result.retimed.speed()[mid_leg] > speed_before


def test_pause_mid_stroke_becomes_a_longer_hold():
    # move right for 1 s, rest for 0.5 s, move right again for 1 s
    t = np.arange(0, 2.5 + 1e-9, 1 / RATE)
    x = np.where(t < 1, 100 * t, np.where(t < 1.5, 100.0, 100 + 100 * (t - 1.5)))
    traj = Trajectory(t, np.c_[x, np.zeros_like(x)])
    result = retime(traj, FilterParams(sigma_s=0.2, sigma_v=10))
    near_rest = lambda pts: np.mean(np.abs(pts[:, 0] - 100) < 3)  # noqa: E731
    assert near_rest(result.retimed.points) > near_rest(traj.points) + 0.03
    # everything before the hold shows a pose before it; nothing runs backwards
    assert np.all(np.diff(result.retimed.points[:, 0]) >= -1e-9)


# -- P7: irregular timestamps -----------------------------------------------------------------


def smooth_motion(t):
    return np.c_[150 * np.sin(2.1 * t) + 30 * np.cos(5 * t), 80 * np.sin(3.3 * t + 0.4)]


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_p7_irregular_timestamps_match_a_uniform_sampling(seed):
    rng = np.random.default_rng(seed)
    duration = 4.0
    uniform_t = np.arange(0, duration + 1e-9, 1 / RATE)
    irregular = np.cumsum(rng.uniform(0.002, 0.016, 2000))
    irregular = np.concatenate([[0.0], irregular[irregular < duration], [duration]])
    params = FilterParams(sigma_s=0.2, sigma_v=25.0)
    uni = retime(Trajectory(uniform_t, smooth_motion(uniform_t)), params)
    irr = retime(Trajectory(irregular, smooth_motion(irregular)), params)
    probe = np.linspace(0, duration, 500)
    assert np.max(np.abs(uni.warp(probe) - irr.warp(probe))) < 0.01  # seconds, vs σs = 0.2


# -- parameters -------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"sigma_s": 0}, "sigma_s"),
        ({"sigma_s": -1}, "sigma_s"),
        ({"sigma_s": float("nan")}, "sigma_s"),
        ({"sigma_v": 0.0}, "sigma_v"),
        ({"sigma_v": float("inf")}, "sigma_v"),
        ({"passes": 0}, "passes"),
        ({"passes": 1.5}, "passes"),
        ({"strength": -0.1}, "strength"),
        ({"strength": 3}, "strength"),
        ({"ease": -0.01}, "ease"),
        ({"ease": MAX_EASE + 0.01}, "ease"),
        ({"ease": float("nan")}, "ease"),
        ({"ease": "0.1"}, "ease"),
    ],
)
def test_nonsense_parameters_are_refused_by_name(kwargs, message):
    with pytest.raises(HoldframeError, match=message):
        FilterParams(**kwargs)


def test_auto_sigma_v_follows_the_documented_rule():
    # constant speed 50 px/s: the distance covered in 75 ms, whatever σs
    t = np.arange(0, 2 + 1e-9, 0.01)
    traj = Trajectory(t, np.c_[50 * t, 0 * t])
    for sigma_s in (0.05, 0.15, 0.2, 0.8):
        assert auto_sigma_v(traj, sigma_s) == pytest.approx(3.75)
    result = retime(traj, FilterParams(sigma_s=0.2))
    assert result.params.sigma_v == pytest.approx(3.75)


def test_high_dimensional_poses_are_filtered():
    rng = np.random.default_rng(3)
    t = np.arange(0, 2, 1 / RATE)
    poses = np.cumsum(rng.normal(0, 1, (len(t), 93)), axis=0)
    result = retime(Trajectory(t, poses), FilterParams(sigma_s=0.1))
    assert result.retimed.dim == 93
    assert np.all(np.diff(result.source_t) >= 0)
    assert distance_to_polyline(result.retimed.points[::10], poses).max() < 1e-9
