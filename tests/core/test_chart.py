"""The spacing chart: a tick per chart frame where its pose lies along the path, holds as runs
of frames on one place, the drawing's row and the result's row on one scale."""

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from holdframe.core.bilateral import FilterParams, retime
from holdframe.core.chart import REST_SHARE, _row, spacing_chart
from holdframe.core.metrics import extreme_times
from holdframe.core.trajectory import Trajectory, frame_times


def paused_line(pause: float = 0.5) -> Trajectory:
    """A straight line at an even pace, 0 → 100 px in 1 s, resting ``pause`` s half way."""
    t = np.r_[np.linspace(0, 0.5, 61), np.linspace(0.5 + pause, 1 + pause, 61)[0:]]
    t[61] += 1e-3  # the rest is a sample at each end of it
    x = np.r_[np.linspace(0, 50, 61), np.linspace(50, 100, 61)]
    return Trajectory(t, np.c_[x, np.zeros_like(x)])


def test_the_drawn_row_spaces_ticks_by_distance_and_shows_the_pause_as_a_hold():
    traj = paused_line()
    frames = frame_times(traj.start, traj.end, 24.0)
    result = retime(traj, FilterParams(sigma_s=0.15))
    chart = spacing_chart(traj, result, frames, extreme_times(traj))
    row = chart.original
    assert row.positions[0] == 0.0 and row.positions[-1] == 1.0
    assert np.all(np.diff(row.positions) >= -1e-12)  # along the path, never back
    # while it moves, evenly: 100 px a second is 1/24 of the half-path a frame
    moving = np.diff(row.positions)[:10]
    np.testing.assert_allclose(moving, 0.5 / 12, rtol=1e-6)
    place, frames_held = max(row.holds, key=lambda h: h[1])
    assert abs(place - 0.5) < 1e-6 and abs(frames_held - 13) <= 1  # 0.5 s at 24 fps
    assert np.any(np.abs(chart.extremes - 0.5) < 0.02)  # the pause is an extreme


def test_the_result_row_is_placed_by_the_original_time_each_frame_shows():
    traj = paused_line()
    frames = frame_times(traj.start, traj.end, 24.0)
    result = retime(traj, FilterParams(sigma_s=0.2))
    chart = spacing_chart(traj, result, frames, extreme_times(traj))
    shown = np.interp(result.warp(frames), traj.t, traj.arc_length()) / traj.length()
    np.testing.assert_allclose(chart.result.positions, shown, atol=1e-12)
    # the result slows into its hold: the frame next to it moves less than the drawing's
    drawn_step = np.diff(chart.original.positions)
    result_step = np.diff(chart.result.positions)
    assert result_step[result_step > 1e-6].min() < drawn_step[drawn_step > 1e-6].min()


@given(st.lists(st.sampled_from([0.0, 0.00005, 0.2, 0.5]), min_size=0, max_size=40))
def test_a_rows_holds_are_its_runs_of_resting_frames(steps):
    """Every run of frames within `REST_SHARE` of the one before, as the plain rule finds it."""
    positions = np.cumsum(np.r_[0.0, steps])
    want, k = [], 0
    while k < len(steps):  # the plain rule: walk the frames
        j = k
        while j < len(steps) and abs(positions[j + 1] - positions[j]) <= REST_SHARE:
            j += 1
        if j > k:
            want.append((positions[k], j - k + 1))
            k = j
        else:
            k += 1
    assert _row(positions).holds == tuple(want)
