import numpy as np
import pytest

from holdframe.core.errors import HoldframeError
from holdframe.sources.keyframes import catmull_rom, keyframe_trajectory


def test_spline_passes_through_every_key_at_its_time():
    keys = [[0, 0], [100, 0], [100, 100], [0, 100], [50, 50]]
    traj = keyframe_trajectory(keys, spacing=0.4)
    assert traj.duration == pytest.approx(1.6)
    np.testing.assert_allclose(traj.at([0, 0.4, 0.8, 1.2, 1.6]), keys, atol=1e-9)


def test_even_timing_means_uniform_parameter_speed_on_a_straight_line():
    traj = keyframe_trajectory([[0, 0], [100, 0], [200, 0], [300, 0]], spacing=1.0)
    inner = (traj.t > 1.0) & (traj.t < 2.0)
    np.testing.assert_allclose(traj.speed()[inner], 100.0, rtol=1e-6)


def test_catmull_rom_is_smooth_across_keys():
    keys = np.array([[0, 0], [1, 2], [3, 1], [4, 4]], dtype=float)
    eps = 1e-6
    for u in (1.0, 2.0):
        left = (catmull_rom(keys, [u]) - catmull_rom(keys, [u - eps])) / eps
        right = (catmull_rom(keys, [u + eps]) - catmull_rom(keys, [u])) / eps
        np.testing.assert_allclose(left, right, atol=1e-4)


@pytest.mark.parametrize(
    ("keys", "spacing", "message"),
    [
        ([[0, 0]], 0.5, "at least two"),
        ([[0, 0], [np.nan, 1]], 0.5, "finite"),
        ([[0, 0], [1, 1]], 0.0, "spacing"),
    ],
)
def test_bad_keys_are_refused(keys, spacing, message):
    with pytest.raises(HoldframeError, match=message):
        keyframe_trajectory(keys, spacing)


def test_each_key_has_its_own_time_and_can_be_held():
    keys = [[0, 0], [100, 0], [100, 100], [0, 100]]
    times, holds = [0.0, 0.3, 1.5, 2.0], [0.0, 0.4, 0.0, 0.0]
    traj = keyframe_trajectory(keys, times=times, holds=holds)
    assert traj.duration == pytest.approx(2.0)
    np.testing.assert_allclose(traj.at([0.0, 0.3, 1.5, 2.0]), keys, atol=1e-9)
    # key 2 is held from 0.3 s to 0.7 s, then the motion moves on
    np.testing.assert_allclose(traj.at(np.linspace(0.3, 0.7, 9)), [[100, 0]] * 9, atol=1e-9)
    assert np.linalg.norm(traj.at(0.8)[0] - [100, 0]) > 1.0
    # times alone, no holds: the same as even spacing when the times are even
    even = keyframe_trajectory(keys, spacing=0.5)
    same = keyframe_trajectory(keys, times=[0, 0.5, 1.0, 1.5])
    np.testing.assert_allclose(same.at(even.t), even.points, atol=1e-9)


@pytest.mark.parametrize(
    ("times", "holds", "message"),
    [
        ([0, 1], None, "has 2 times for 3 keys"),
        ([0.1, 1, 2], None, r"keyframes.times\[0\]: the first key is at 0 s"),
        ([0, 1, 1], None, r"keyframes.times\[2\]: must come at least"),
        ([0, 1, 2], [0, 1.5, 0], r"keyframes.times\[2\]: must come at least"),
        ([0, 1, 2], [0, -1, 0], r"keyframes.holds\[1\]: must be 0 or more"),
        ([0, np.inf, 2], None, "finite"),
    ],
)
def test_bad_key_times_are_refused(times, holds, message):
    with pytest.raises(HoldframeError, match=message):
        keyframe_trajectory([[0, 0], [1, 1], [2, 0]], times=times, holds=holds)


def test_a_key_hold_pushes_every_later_key_by_what_it_adds_and_keeps_the_curve():
    from holdframe.motion import Motion
    from holdframe.sources.keyframes import hold_frames, hold_seconds

    keys = np.array([[0, 0], [100, 0], [100, 100], [0, 100], [50, 50]], dtype=float)
    motion = Motion.from_keys(keys, 0.5)
    held = motion.with_key_timing(1, None, hold_seconds(20, 24.0))  # 20 frames: 19/24 s
    added = 19 / 24
    np.testing.assert_allclose(held.key_times[2:], motion.key_times[2:] + added)
    assert held.trajectory.duration == pytest.approx(motion.trajectory.duration + added)
    # the moves keep their timing: each later move lasts as long as before
    np.testing.assert_allclose(np.diff(held.key_times[2:]), np.diff(motion.key_times[2:]))
    # the curve through the held key keeps its shape: the same path, point for point
    before = motion.trajectory.at(np.linspace(0.5, 1.0, 50))
    after = held.trajectory.at(np.linspace(0.5, 1.0, 50) + added)
    np.testing.assert_allclose(after, before, atol=1e-9)
    # a hold typed as N frames shows the key on N frames; shortening it pulls the keys back
    frames = np.arange(0.0, held.trajectory.end + 1e-9, 1 / 24)
    at_key = np.all(np.abs(held.trajectory.at(frames) - keys[1]) < 1e-9, axis=1)
    assert at_key.sum() == 20 == hold_frames(held.key_holds[1], 24.0)
    back = held.with_key_timing(1, None, 0.0)
    np.testing.assert_allclose(back.key_times, motion.key_times)
    assert hold_seconds(0, 24.0) == 0.0 and hold_frames(0.0, 24.0) == 0


def _off_polyline(points: np.ndarray, curve: np.ndarray) -> float:
    """The largest distance (px) from ``curve``'s points to the polyline through ``points``."""
    a, b = points[:-1], points[1:]
    ab = b - a
    worst = 0.0
    for p in curve:
        t = np.clip(((p - a) * ab).sum(axis=1) / np.maximum((ab * ab).sum(axis=1), 1e-12), 0, 1)
        worst = max(worst, float(np.min(np.linalg.norm(p - (a + t[:, None] * ab), axis=1))))
    return worst


@pytest.mark.parametrize("third", [1.208, 1.6, 1.698])
def test_moving_a_key_in_time_keeps_the_path(third):
    """A change of timing changes the timing only: with a key moved to 10 ms before the next,
    the in-between is still the spline, not a chord (it was 6.7 px off it)."""
    keys = np.array([[100.0, 100.0], [300.0, 200.0], [500.0, 100.0], [700.0, 300.0]])
    traj = keyframe_trajectory(keys, times=[0.0, 0.5, third, 1.708])
    curve = catmull_rom(keys, np.linspace(0.0, 3.0, 601))
    assert _off_polyline(traj.points, curve) < 0.25
