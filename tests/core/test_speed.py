"""The plotted speed curves (`core/speed.py`): smoothed speed on a uniform grid, and a
retiming's speed from the original's by the chain rule."""

import numpy as np

from holdframe.core.speed import MAX_POINTS, SMOOTH_SECONDS, retimed_speed_curve, speed_curve
from holdframe.core.trajectory import Trajectory


def test_a_steady_move_recorded_at_jittery_times_plots_its_speed():
    rng = np.random.default_rng(3)
    t = np.cumsum(rng.uniform(0.002, 0.03, 400))  # mouse events: 2–30 ms apart
    v = 250.0  # px/s along a diagonal
    traj = Trajectory(t, np.c_[v * t * 0.6, v * t * 0.8])
    times, speed = speed_curve(traj)
    inner = (times > t[0] + SMOOTH_SECONDS) & (times < t[-1] - SMOOTH_SECONDS)
    np.testing.assert_allclose(speed[inner], v, rtol=1e-6)


def test_a_retiming_has_the_speed_of_its_warp_by_the_chain_rule():
    t = np.linspace(0.0, 4.0, 961)
    radius = 100.0  # a circle at 1 rad/s: speed 100 px/s
    traj = Trajectory(t, np.c_[radius * np.cos(t), radius * np.sin(t)])
    grid = np.linspace(0.0, 4.0, 2001)
    warp = grid**2 / 4.0  # t'(t) = t²/T: dt'/dt = t/2
    times, speed = retimed_speed_curve(traj, grid, warp)
    inner = (times > 0.2) & (times < 3.8)
    np.testing.assert_allclose(speed[inner], radius * times[inner] / 2.0, rtol=0.02)


def test_a_long_motion_plots_a_bounded_number_of_points_over_its_whole_time():
    t = np.arange(0.0, 600.0, 1 / 120)  # ten minutes at 120 Hz
    traj = Trajectory(t, np.c_[np.sin(t), np.cos(t)])
    times, speed = speed_curve(traj)
    assert len(times) <= MAX_POINTS
    step = (t[-1] - t[0]) / len(times)
    assert times[0] - t[0] < step and t[-1] - times[-1] < step  # both ends
    np.testing.assert_allclose(speed[10:-10], 1.0, rtol=1e-3)  # 1 unit/s on the unit circle
