"""Path edits keep the timing: smoothing leaves every timestamp, hold and end and moves no point
farther than its radius; a drag moves the grabbed point by the drag and fades out over its
radius; a redrawn section takes the stroke's shape and keeps its timing by arc length."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from holdframe.core.errors import HoldframeError
from holdframe.core.path_edit import (
    arc_lengths,
    closest_on_path,
    drag_point,
    edited_motion,
    hold_mask,
    redraw_section,
    smooth_path,
)
from holdframe.core.trajectory import Trajectory
from holdframe.motion import Motion


def wobbly(seed: int, n: int = 200, holds: int = 2) -> Trajectory:
    """A hand-drawn-like stroke: irregular times, jitter, and pauses kept as repeated poses."""
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.uniform(0.004, 0.02, n))
    t -= t[0]
    u = np.linspace(0, 1, n)
    xy = np.c_[50 + 500 * u, 300 + 120 * np.sin(3 * u * np.pi)] + rng.normal(0, 3.0, (n, 2))
    for k in rng.choice(np.arange(20, n - 20), holds, replace=False):
        xy[k : k + 6] = xy[k]  # a pause: six samples at one pose
    return Trajectory(t, xy)


def runs_of_holds(xy):
    still = np.hypot(*np.diff(xy, axis=0).T) <= 1e-9
    return np.flatnonzero(still)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 10_000), st.floats(2.0, 120.0))
def test_smooth_path_keeps_timestamps_holds_and_ends_and_moves_no_point_past_its_radius(
    seed, radius
):
    traj = wobbly(seed)
    out = smooth_path(traj, radius)
    assert np.array_equal(out.t, traj.t)  # every timestamp
    moved = np.hypot(*(out.points - traj.points).T)
    assert moved.max() <= radius + 1e-9
    assert np.array_equal(out.points[[0, -1]], traj.points[[0, -1]])  # both ends
    mask = hold_mask(traj.points)
    assert np.array_equal(out.points[mask], traj.points[mask])  # every hold where it was
    assert np.array_equal(runs_of_holds(out.points), runs_of_holds(traj.points))  # and as long


def test_smooth_path_removes_the_wobble():
    traj = wobbly(3, holds=0)
    out = smooth_path(traj, 40.0)

    def roughness(xy):  # the second differences: jitter
        return float(np.median(np.hypot(*np.diff(xy, 2, axis=0).T)))

    assert roughness(out.points) < 0.3 * roughness(traj.points)
    # the shape stays: a smooth arc of the same extent
    assert abs(np.ptp(out.points[:, 1]) - np.ptp(traj.points[:, 1])) < 40


def test_smooth_path_leaves_a_straight_line_straight():
    t = np.linspace(0, 1, 50)
    traj = Trajectory(t, np.c_[100 + 300 * t, 200 + 0 * t])
    out = smooth_path(traj, 30.0)
    assert np.allclose(out.points, traj.points, atol=1e-9)


def test_smooth_path_keeps_a_rigid_bodys_orientation():
    t = np.linspace(0, 1, 60)
    xy = np.c_[100 + 300 * t, 200 + 10 * np.sin(40 * t)]
    body = Motion.from_rigid(np.linspace(0, 3, 60), xy, t, {"angle_scale": 30.0})
    out = edited_motion(body, smooth_path(body.trajectory, 20.0))
    assert out.kind == "rigid"
    assert np.array_equal(out.rigid["angle"], body.rigid["angle"])
    assert np.array_equal(out.trajectory.points[:, 2], body.trajectory.points[:, 2])


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 10_000), st.floats(0.1, 0.9), st.floats(10, 200), st.floats(-80, 80))
def test_path_edit_drag_moves_the_grabbed_point_by_the_drag_and_nothing_past_its_radius(
    seed, where, radius, dy
):
    traj = wobbly(seed)
    s = arc_lengths(traj.points)
    s0 = where * s[-1]
    out = drag_point(traj, s0, (5.0, dy), radius)
    assert np.array_equal(out.t, traj.t)
    moved = out.points - traj.points
    far = np.abs(s - s0) >= radius
    assert np.all(moved[far] == 0)  # the rest of the path stays
    size = np.hypot(*moved.T)
    assert size.max() <= np.hypot(5.0, dy) + 1e-9
    # the sample nearest the grab moves almost the whole way, and the falloff is monotone
    i = int(np.argmin(np.abs(s - s0)))
    expect = (1 - ((s[i] - s0) / radius) ** 2) ** 2
    assert np.allclose(moved[i], expect * np.array([5.0, dy]))
    # a hold moves as one: it stays a hold
    assert np.array_equal(runs_of_holds(out.points), runs_of_holds(traj.points))


def test_redraw_replaces_the_stretch_with_the_strokes_shape_and_keeps_its_timing():
    t = np.linspace(0, 2, 201)
    xy = np.c_[100 + 400 * t / 2, 300 + 0 * t]  # a straight line, 200 px per second
    traj = Trajectory(t, xy)
    # a bump drawn over x = 200 … 400, starting and ending 3 px off the line
    bx = np.linspace(200, 400, 80)
    stroke = np.c_[bx, 303 - 80 * np.sin(np.pi * (bx - 200) / 200)]
    out = redraw_section(traj, stroke, reach=10.0)
    # every old timestamp is still there (corners of the stroke were added)
    assert set(traj.t.tolist()) <= set(out.t.tolist())
    outside = (traj.points[:, 0] < 199) | (traj.points[:, 0] > 401)
    kept = np.isin(out.t, traj.t[outside])
    assert np.array_equal(out.points[kept], traj.points[outside])
    # inside: the new shape (the bump's height), within a px of the stroke
    inside = (out.points[:, 0] > 205) & (out.points[:, 0] < 395)
    for p in out.points[inside]:
        assert closest_on_path(stroke, p)[1] < 3.5
    assert out.points[:, 1].min() < 300 - 75
    # timing by arc length: the stretch takes as long as before (1 s) and is crossed at
    # constant speed along its new shape, as the line was
    section = (out.t >= 0.5 - 1e-9) & (out.t <= 1.5 + 1e-9)
    arc = arc_lengths(out.points[section])
    frac_arc = arc / arc[-1]
    frac_t = (out.t[section] - out.t[section][0]) / np.ptp(out.t[section])
    assert np.max(np.abs(frac_arc - frac_t)) < 0.03


def test_redraw_works_drawn_backwards_and_keeps_a_hold_in_the_stretch():
    t = np.linspace(0, 2, 201)
    xy = np.c_[100 + 200 * t, 300 + 0 * t]
    xy[100:110] = xy[100]  # a pause in the middle of the stretch
    traj = Trajectory(t, xy)
    bx = np.linspace(400, 200, 50)  # drawn right to left
    stroke = np.c_[bx, 300 + 40 * np.sin(np.pi * (bx - 200) / 200)]
    out = redraw_section(traj, stroke, reach=5.0)
    held = np.isin(out.t, t[100:110])
    assert np.ptp(out.points[held], axis=0).max() == 0  # still one pose
    assert out.points[held][0, 1] > 330  # on the new shape (the bump's top)


@pytest.mark.parametrize(
    ("stroke", "message"),
    [
        (np.c_[np.linspace(200, 400, 10), np.full(10, 400.0)], "start the stroke on the path"),
        (np.c_[np.linspace(200, 400, 10), np.linspace(300, 500, 10)], "end the stroke"),
        (np.c_[np.full(10, 200.0), np.linspace(290, 310, 10)], "two different places"),
        (np.zeros((1, 2)), "two or more"),
    ],
)
def test_redraw_refuses_a_stroke_that_does_not_start_and_end_on_the_path(stroke, message):
    t = np.linspace(0, 2, 201)
    traj = Trajectory(t, np.c_[100 + 200 * t, 300 + 0 * t])
    with pytest.raises(HoldframeError, match=message):
        redraw_section(traj, stroke, reach=10.0)


@pytest.mark.parametrize("radius", [0.0, -5.0, float("nan"), 1e9, "10", True])
def test_path_edit_radius_out_of_range_is_one_line_error(radius):
    traj = wobbly(1)
    with pytest.raises(HoldframeError, match="radius"):
        smooth_path(traj, radius)


def test_path_edit_refuses_keyframes_with_a_pointer_to_their_keys():
    keys = Motion.from_keys(np.array([[0.0, 0.0], [100.0, 50.0], [200.0, 0.0]]))
    with pytest.raises(HoldframeError, match="Keyframe mode"):
        edited_motion(keys, smooth_path(keys.trajectory, 10.0))


def test_path_edit_keeps_a_strokes_pressure_at_new_samples():
    t = np.linspace(0, 2, 201)
    pressure = np.linspace(0.2, 0.9, 201)
    stroke = Motion(Trajectory(t, np.c_[100 + 200 * t, 300 + 0 * t]), pressure=pressure)
    bx = np.linspace(200, 400, 40)
    new = redraw_section(
        stroke.trajectory, np.c_[bx, 300 + 30 * np.sin(np.pi * (bx - 200) / 200)], 10.0
    )
    out = edited_motion(stroke, new)
    assert len(out.pressure) == len(out.trajectory)
    assert np.allclose(out.pressure, np.interp(out.trajectory.t, t, pressure))


def test_a_redraw_from_a_drawn_pause_keeps_the_pause_whole():
    """A corner of the stroke just past a pause got a time inside the pause (the time at an
    arc length was its first sample's): the pose left the pause and came back within it, and
    its hold shrank from ×11 to ×2."""
    t = np.r_[np.linspace(0, 1, 11), np.linspace(1.5, 2.5, 11)]
    x = np.r_[np.linspace(0, 100, 11), np.linspace(100, 200, 11)]
    traj = Trajectory(t, np.c_[x, np.zeros_like(x)])  # at x = 100 from 1.0 s to 1.5 s
    sx = np.linspace(100, 150, 11)
    out = redraw_section(traj, np.c_[sx, 20 * np.sin(np.pi * (sx - 100) / 50)], reach=24)
    during = (out.t >= 1.0) & (out.t <= 1.5)
    assert not np.any((out.t > 1.0) & (out.t < 1.5))  # nothing new inside the pause …
    np.testing.assert_array_equal(out.points[during], [[100.0, 0.0], [100.0, 0.0]])
    assert np.all(np.diff(out.points[out.t > 1.5, 0]) > 0)  # … and the redraw after it
    assert np.abs(out.points[:, 1]).max() > 15  # (the bump is there)
