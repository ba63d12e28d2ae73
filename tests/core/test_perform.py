"""Performance timing: a rough take dragged along a track's path gives the motion its timing.

The takes are made here from a known progress along the path (with its own speeds and a pause),
drawn 2–3 px off the path with a wandering offset and irregular timestamps, as a hand would. The
performed motion must stay on the path, follow that known progress, last as long as the take and
hold where the take paused — for a stroke, a rigid body, a capture's root and keyframes.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from holdframe.core.errors import HoldframeError
from holdframe.core.path_edit import arc_lengths, closest_on_path, point_at
from holdframe.core.perform import perform, performance
from holdframe.core.trajectory import Trajectory
from holdframe.motion import Motion
from holdframe.resources import asset
from holdframe.sources.bvh import load_bvh


def drawn_path(seed: int, shape: str) -> Trajectory:
    rng = np.random.default_rng(seed)
    n = 300
    u = np.linspace(0, 1, n)
    if shape == "wave":
        xy = np.c_[80 + 600 * u, 300 + 100 * np.sin(2 * np.pi * u * rng.uniform(1, 3))]
    elif shape == "back-and-forth":  # doubles back over itself
        xy = np.c_[400 + 250 * np.sin(3 * np.pi * u), 300 + 40 * u]
    else:  # a loop that crosses itself
        a = 2 * np.pi * u * 1.3
        xy = np.c_[400 + 200 * np.sin(a), 300 + 120 * np.sin(2 * a)]
    t = np.cumsum(rng.uniform(0.005, 0.02, n))
    return Trajectory(t - t[0], xy)


def rough_take(path_xy, seed: int, pause: tuple[float, float], off: float = 1.0):
    """(take, known progress, pause interval): a take along ``path_xy`` with its own speeds
    (slow start, fast middle), a pause between the given fractions of its duration, drawn 2–3 px
    (× ``off``) off the path, with irregular timestamps."""
    rng = np.random.default_rng(seed)
    s_of = arc_lengths(path_xy)
    length = s_of[-1]
    m = 400
    t = np.cumsum(rng.uniform(0.004, 0.016, m))
    t -= t[0]
    frac = t / t[-1]
    a, b = pause
    moving = np.where(frac < a, frac, np.where(frac < b, a, frac - (b - a))) / (1 - (b - a))
    progress = length * moving**1.6  # slow then fast
    on = point_at(path_xy, s_of, progress)
    angle = np.cumsum(rng.normal(0, 0.3, m))
    offset = off * rng.uniform(2, 3, m)[:, None] * np.c_[np.cos(angle), np.sin(angle)]
    pts = on + offset
    still = (frac >= a) & (frac < b)
    first = np.flatnonzero(still)[0]
    pts[still] = pts[first]  # a mouse at rest reports one position
    return Trajectory(t, pts), progress, (t[first], t[still][-1])


def check_performance(path_xy, performed_xy, perf_t, take, progress, rest, frame=0.0):
    length = arc_lengths(path_xy)[-1]
    # on the path
    off = max(closest_on_path(path_xy, p)[1] for p in performed_xy)
    assert off <= 1e-6
    # as long as the take (a capture: to its next whole frame)
    assert take.duration - 1e-9 <= perf_t[-1] - perf_t[0] <= take.duration + frame + 1e-9
    # follows the take's progress along the path
    at = np.array([closest_on_path(path_xy, p)[0] for p in performed_xy])
    known = np.interp(perf_t - perf_t[0], take.t - take.t[0], progress)
    assert np.median(np.abs(at - known)) <= 0.02 * length
    # holds where the take paused
    inside = (perf_t - perf_t[0] >= rest[0]) & (perf_t - perf_t[0] <= rest[1])
    assert inside.sum() >= 2
    assert np.ptp(performed_xy[inside], axis=0).max() == 0


@settings(max_examples=25, deadline=None)
@given(
    st.integers(0, 10_000),
    st.sampled_from(["wave", "back-and-forth", "loop"]),
    st.floats(0.2, 0.6),
    st.floats(0.1, 0.25),
)
def test_perform_a_stroke_stays_on_its_path_and_follows_the_take(seed, shape, start, length):
    path = drawn_path(seed, shape)
    take, progress, rest = rough_take(path.points, seed + 1, (start, start + length))
    out = perform(Motion(path), take)
    traj = out.trajectory
    assert out.kind == "sketch"
    check_performance(path.points, traj.points, traj.t, take, progress, rest)
    # between its samples too: its polyline passes through every corner of the path
    mid = traj.at(0.5 * (traj.t[:-1] + traj.t[1:]))
    assert max(closest_on_path(path.points, p)[1] for p in mid) <= 1e-6


@settings(max_examples=10, deadline=None)
@given(st.integers(0, 10_000), st.floats(0.2, 0.6))
def test_perform_a_rigid_body_keeps_its_orientation_on_its_poses(seed, start):
    path = drawn_path(seed, "wave")
    angle = np.linspace(0, 4, len(path))
    body = Motion.from_rigid(angle, path.points, path.t, {"angle_scale": 30.0, "scene": "x"})
    take, progress, rest = rough_take(path.points, seed, (start, start + 0.15))
    out = perform(body, take)
    assert out.kind == "rigid" and out.rigid["scene"] == "x"
    traj = out.trajectory
    check_performance(path.points, traj.points[:, :2], traj.t, take, progress, rest)
    # every pose is an original pose: (x, y, angle · L) on the body's own polyline in 3-D
    full = max(closest_on_path_nd(body.trajectory.points, p) for p in traj.points)
    assert full <= 1e-6


def test_perform_a_rigid_body_moves_its_contacts_to_where_the_take_reaches_them():
    """The contacts kept the simulation's clock: performed slower, the body squashed in mid-air
    at the old times and barely on the floor."""
    path = drawn_path(3, "wave")
    angle = np.zeros(len(path))
    contacts = [[float(path.t[40]), 0.0, 1.0, 5.0], [float(path.t[-30]), 0.0, 1.0, 3.0]]
    body = Motion.from_rigid(
        angle, path.points, path.t, {"angle_scale": 30.0, "contacts": contacts}
    )
    # a take twice as slow as drawn, along the whole path
    slow = Trajectory(path.t[0] + 2 * (path.t - path.t[0]), path.points + 1.5)
    out = perform(body, slow)
    moved = out.rigid["contacts"]
    assert len(moved) == 2
    for (t_old, *rest), (t_new, *kept) in zip(contacts, moved, strict=True):
        assert kept == rest
        # at its new time the performed body is where the simulated one touched
        at_new = out.trajectory.at([t_new])[0, :2]
        assert np.linalg.norm(at_new - path.at([t_old])[0]) <= 2.0
        assert t_new > t_old + 0.3  # (later: the take is slower)


def closest_on_path_nd(poly, p):
    a, b = poly[:-1], poly[1:]
    d = b - a
    span = np.maximum(np.sum(d * d, axis=1), 1e-300)
    u = np.clip(np.sum((p - a) * d, axis=1) / span, 0, 1)
    return float(np.min(np.linalg.norm(a + u[:, None] * d - p, axis=1)))


def test_perform_a_capture_by_its_root_path():
    bvh = load_bvh(asset("examples/mocap/cmu_131_01_start_walk_stop.bvh"))
    capture = Motion.from_bvh(bvh)
    d = capture.trajectory.dim
    root = capture.trajectory.points[:, [d - 3, d - 1]]  # the ground plane, top view
    moving = np.r_[True, np.hypot(*np.diff(root, axis=0).T) > 0]
    # the walk's root travels 80 cm: the take is drawn 0.5–0.75 cm off it (as 2–3 px off a
    # 320-px stroke)
    take, progress, rest = rough_take(root[moving], 5, (0.4, 0.55), off=0.25)
    out = perform(capture, take)
    assert out.kind == "mocap"
    assert out.bvh.frame_time == bvh.frame_time  # the capture's own frame rate
    assert [j.name for j in out.bvh.joints] == [j.name for j in bvh.joints]
    traj = out.trajectory
    check_performance(
        root, traj.points[:, [d - 3, d - 1]], traj.t, take, progress, rest, bvh.frame_time
    )


def test_perform_keyframes_times_each_key_when_the_take_reaches_it_and_holds_a_pause():
    keys = np.array([[100.0, 300.0], [300.0, 150.0], [500.0, 300.0], [700.0, 150.0]])
    motion = Motion.from_keys(keys, 0.5)
    path = motion.trajectory.points
    s_of = arc_lengths(path)
    key_s = np.interp(motion.key_times, motion.trajectory.t, s_of)
    # reach key 1 at 0.3 s, rest there 0.5 s, reach key 2 at 1.4 s and the last at 1.7 s
    t = np.arange(0, 1.7001, 0.01)
    prog = np.interp(t, [0, 0.3, 0.8, 1.4, 1.7], [0, key_s[1], key_s[1], key_s[2], key_s[3]])
    pts = point_at(path, s_of, prog) + 2.5
    pts[(t >= 0.3) & (t <= 0.8)] = pts[np.argmax(t >= 0.3)]
    out = perform(motion, Trajectory(t, pts))
    assert out.kind == "keyframes" and np.array_equal(out.keys, keys)
    assert out.key_times[1] == pytest.approx(0.3, abs=0.03)
    assert out.key_holds[1] == pytest.approx(0.5, abs=0.05)
    assert out.key_times[2] == pytest.approx(1.4, abs=0.03)
    assert out.key_times[3] == pytest.approx(1.7, abs=0.03)
    assert out.key_holds[2] == 0 and out.key_holds[0] == 0


@pytest.mark.parametrize("speed", [0.25, 0.5, 1.0, 2.0, 4.0])
def test_perform_at_a_capture_speed_scales_the_takes_time(speed):
    path = drawn_path(2, "wave")
    take, _progress, _rest = rough_take(path.points, 3, (0.4, 0.5))
    out = perform(Motion(path), take, speed=speed)
    assert out.trajectory.duration == pytest.approx(take.duration * speed)


def test_perform_with_pressure_emphasis_lengthens_the_pressed_pause_only():
    path = drawn_path(4, "wave")
    take, _progress, rest = rough_take(path.points, 4, (0.4, 0.55))
    pressure = np.full(len(take), 0.3)
    inside = (take.t >= rest[0]) & (take.t <= rest[1])
    pressure[inside] = 0.9
    plain = performance(Motion(path), take)
    pressed = performance(Motion(path), take, pressure=pressure, emphasis=2.0)
    pause = rest[1] - rest[0]
    added = pressed.duration - plain.duration
    assert pause < added < 2.0 * pause + 0.05  # the pause grew; nothing else did
    moving = np.diff(pressed.progress) > 0
    assert np.allclose(np.diff(pressed.t)[moving], np.diff(plain.t)[moving])


@pytest.mark.parametrize(
    ("take", "message"),
    [
        (Trajectory([0, 1, 2], [[0, 5000], [10, 5000], [20, 5000]]), "not drawn along the path"),
        (Trajectory([0, 1, 2], [[80, 300], [80, 300.5], [80, 300]]), "does not move along"),
        (Trajectory([0, 1], [[0.0], [1.0]]), "must be"),
    ],
)
def test_perform_refuses_a_take_that_is_not_along_the_path(take, message):
    path = drawn_path(1, "wave")
    with pytest.raises(HoldframeError, match=message):
        perform(Motion(path), take)


@pytest.mark.parametrize("speed", [0.3, 0, -1, True, "1"])
def test_perform_refuses_a_capture_speed_that_is_not_offered(speed):
    path = drawn_path(1, "wave")
    with pytest.raises(HoldframeError, match="speed"):
        perform(Motion(path), path, speed=speed)
