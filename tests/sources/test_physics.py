import numpy as np
import pytest

from holdframe.core.bilateral import FilterParams, retime
from holdframe.core.errors import HoldframeError
from holdframe.sources.physics import SCENES, SHEET_HEIGHT, simulate


def test_bounce_ball_falls_under_gravity_and_bounces_off_the_floor():
    sim = simulate("bounce", {"duration": 3.0})
    y = sim.xy[:, 1]  # sheet pixels, y down
    assert len(sim.t) == 361 and sim.t[-1] == pytest.approx(3.0)
    vy = np.diff(y) / np.diff(sim.t)
    # speeding downwards while in the air, then moving up again after each bounce
    assert np.any(np.diff(vy) > 0) and np.any(vy < -100)
    floor = SHEET_HEIGHT - 20 - 4 - 24  # floor line, its radius, the ball's radius
    assert y.max() == pytest.approx(floor, abs=3.0)
    assert sim.xy[-1, 0] > sim.xy[0, 0] + 200  # thrown across


def test_bounciness_changes_the_motion():
    lively = simulate("bounce", {"bounciness": 0.95, "duration": 6.0})
    dead = simulate("bounce", {"bounciness": 0.0, "duration": 6.0})
    floor = lively.xy[:, 1].max() - 2
    touches = np.sum(np.diff((lively.xy[:, 1] > floor).astype(int)) == 1)
    assert touches >= 2  # a lively ball comes back to the floor again and again
    assert np.ptp(dead.xy[-120:, 1]) < 2.0  # a dead ball stays on the floor


def test_tumbling_box_turns_and_goes_down_the_steps():
    sim = simulate("tumble")
    assert abs(sim.angle[-1] - sim.angle[0]) > np.pi
    assert sim.xy[-1, 1] > sim.xy[0, 1] + 100  # lower on screen
    assert sim.xy[-1, 0] > sim.xy[0, 0] + 100


def test_filter_runs_on_position_and_scaled_orientation():
    sim = simulate("tumble")
    assert sim.trajectory(0.0).dim == 3
    plain = retime(sim.trajectory(0.0), FilterParams(0.15, 10.0)).source_t
    turning = retime(sim.trajectory(100.0), FilterParams(0.15, 10.0)).source_t
    assert np.max(np.abs(plain - turning)) > 1e-3  # orientation counts when L > 0
    np.testing.assert_allclose(sim.trajectory(25.0).points[:, 2], 25.0 * sim.angle)


@pytest.mark.parametrize(
    ("name", "values", "message"),
    [
        ("bounce", {"bounciness": 2}, "bounciness: must be between 0 and 1"),
        ("bounce", {"duration": -1}, "duration"),
        ("bounce", {"speed": float("nan")}, "speed"),
        ("tumble", {"angle": 5}, "unknown parameter 'angle'"),
        ("volcano", {}, "unknown scene"),
    ],
)
def test_nonsense_scene_parameters_are_refused(name, values, message):
    with pytest.raises(HoldframeError, match=message):
        simulate(name, values)


def test_every_scene_runs():
    for name in SCENES:
        sim = simulate(name, {"duration": 1.0})
        assert np.all(np.isfinite(sim.xy)) and len(sim.t) == 121
