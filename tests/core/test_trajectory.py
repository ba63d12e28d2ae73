import numpy as np
import pytest

from holdframe.core.errors import HoldframeError
from holdframe.core.trajectory import Trajectory, frame_times, from_events


def test_at_interpolates_linearly_and_clamps():
    traj = Trajectory([0.0, 1.0, 3.0], [[0, 0], [10, 0], [10, 20]])
    got = traj.at([0.5, 2.0, -1.0, 9.0])
    np.testing.assert_allclose(got, [[5, 0], [10, 10], [0, 0], [10, 20]])


def test_one_dimensional_points_become_a_column():
    traj = Trajectory([0, 1], [3.0, 5.0])
    assert traj.dim == 1
    np.testing.assert_allclose(traj.at(0.25), [[3.5]])


def test_length_arc_length_and_speed():
    traj = Trajectory([0, 1, 2], [[0, 0], [3, 4], [3, 10]])
    assert traj.length() == pytest.approx(11.0)
    np.testing.assert_allclose(traj.arc_length(), [0, 5, 11])
    np.testing.assert_allclose(traj.speed(), [5, 5.5, 6])


def test_resampled_hits_exact_rate_and_both_ends():
    traj = Trajectory([0.0, 0.013, 1.0], [[0, 0], [1, 1], [2, 0]])
    r = traj.resampled(10)
    assert len(r) == 11
    assert r.t[0] == 0.0 and r.t[-1] == 1.0
    np.testing.assert_allclose(np.diff(r.t), 0.1)


def test_frame_times_are_exactly_uniform_and_end_at_or_after_the_end():
    # 1.03 s at 10 fps: frames 0, 0.1, …, 1.1; the last is the first at or after the end.
    t = frame_times(0.0, 1.03, 10)
    assert len(t) == 12
    assert t[-1] == pytest.approx(1.1) and t[-2] < 1.03 <= t[-1]
    np.testing.assert_allclose(np.diff(t), 0.1, rtol=0, atol=1e-12)


def test_frame_times_of_a_whole_number_of_frames_end_on_the_end():
    t = frame_times(0.5, 2.5, 24)
    assert len(t) == 49
    assert t[-1] == pytest.approx(2.5, abs=1e-12)
    np.testing.assert_allclose(np.diff(t), 1 / 24, rtol=0, atol=1e-12)


def test_a_stroke_at_24_fps_has_no_short_last_frame():
    # The example: the old sampling appended the end as a 0.019 s last frame.
    t = frame_times(0.0, 1.0 + 0.022, 24)
    np.testing.assert_allclose(np.diff(t), 1 / 24, rtol=0, atol=1e-12)
    assert t[-1] >= 1.022 > t[-2]


@pytest.mark.parametrize(
    ("t", "p", "message"),
    [
        ([0.0], [[0, 0]], "at least two samples"),
        ([0.0, 1.0, 1.0], [[0, 0]] * 3, r"t\[2\]: times must strictly increase.*repeats"),
        ([0.0, 2.0, 1.0], [[0, 0]] * 3, r"t\[2\]: times must strictly increase.*goes back"),
        ([0.0, np.nan], [[0, 0]] * 2, r"t\[1\]: must be finite"),
        ([0.0, 1.0], [[0, 0], [np.inf, 0]], r"points\[1\]\[0\]: must be finite"),
        ([0.0, 1.0], [[0, 0]], "has 1 rows"),
        ([0.0, 1.0], [[0, 0], [1e300, 0]], r"points\[1\]\[0\]: 1e\+300 is out of range"),
        ([0.0, 1e300], [[0, 0], [1, 0]], r"t\[1\]: 1e\+300 s is out of range"),
    ],
)
def test_bad_samples_name_the_field_and_index(t, p, message):
    with pytest.raises(HoldframeError, match=message):
        Trajectory(t, p)


def test_trajectory_arrays_are_read_only():
    traj = Trajectory([0, 1], [[0, 0], [1, 1]])
    with pytest.raises(ValueError):
        traj.points[0, 0] = 5


def test_from_events_turns_a_pause_into_a_hold():
    # events every 10 ms, then the pointer rests for 0.5 s and moves on
    t = [0.00, 0.01, 0.02, 0.52, 0.53]
    p = [[0, 0], [1, 0], [2, 0], [3, 0], [4, 0]]
    traj = from_events(t, p)
    # a hold sample at the resting pose, one typical interval before movement resumes
    assert len(traj) == 6
    np.testing.assert_allclose(traj.at(0.3), [[2, 0]])
    np.testing.assert_allclose(traj.at(0.50), [[2, 0]])
    assert traj.at(0.515)[0, 0] > 2


def test_from_events_keeps_the_last_of_events_sharing_a_timestamp_and_starts_at_zero():
    traj = from_events([5.0, 5.01, 5.01, 5.02], [[0, 0], [1, 0], [2, 0], [3, 0]])
    np.testing.assert_allclose(traj.t, [0.0, 0.01, 0.02])
    np.testing.assert_allclose(traj.points[:, 0], [0, 2, 3])


def test_a_retimed_motions_columns_are_its_poses_whichever_is_read_first():
    from holdframe.core.trajectory import ResampledTrajectory

    rng = np.random.default_rng(3)
    source = Trajectory(np.cumsum(rng.uniform(0.005, 0.02, 300)), rng.normal(size=(300, 3)))
    times = np.sort(rng.uniform(source.start - 0.1, source.end + 0.1, 500))
    output = np.linspace(0.0, 5.0, 500)
    columns_first = ResampledTrajectory(output, source, times)
    cols = [columns_first.column(j) for j in range(3)] + [columns_first.column(1)]
    expected = source.at(times)
    for j in range(3):
        np.testing.assert_allclose(cols[j], expected[:, j], rtol=0, atol=1e-12)
    np.testing.assert_array_equal(cols[3], cols[1])  # read again: the same values
    np.testing.assert_allclose(columns_first.points, expected, rtol=0, atol=1e-12)
    assert columns_first.median_interval() == pytest.approx(np.median(np.diff(output)))


def test_a_retimed_motion_is_pickled_without_its_computed_poses():
    import pickle

    from holdframe.core.trajectory import ResampledTrajectory

    rng = np.random.default_rng(8)
    source = Trajectory(np.cumsum(rng.uniform(0.005, 0.02, 2000)), rng.normal(size=(2000, 60)))
    times = np.sort(rng.uniform(source.start, source.end, 2000))
    retimed = ResampledTrajectory(np.linspace(0.0, 9.0, 2000), source, times)
    before = len(pickle.dumps(retimed))
    expected = retimed.points.copy()  # computed and kept
    sent = pickle.dumps(retimed)
    assert len(sent) < 1.05 * before  # the kept poses are not sent
    back = pickle.loads(sent)
    np.testing.assert_array_equal(back.points, expected)
    np.testing.assert_array_equal(back.t, retimed.t)
