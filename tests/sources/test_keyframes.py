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
