"""Issue 7: the ease (P8), smooth spacing (P9), a σs that reaches further, ease 0 = old filter.

(Issue 17's cartoon timing — exaggeration, accents, ends — is tested in test_cartoon_timing.py;
"the paper's filter" here is `PLAIN`: ease, exaggeration and accent all 0.)"""

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from holdframe.core.bilateral import DEFAULT_EASE, FilterParams, retime
from holdframe.core.metrics import share_near, timing_reference
from holdframe.core.timed_path import load_timed_path
from holdframe.core.trajectory import Trajectory
from holdframe.sources.bvh import bvh_trajectory, parse_bvh
from holdframe.sources.keyframes import keyframe_trajectory
from holdframe.sources.physics import simulate

from .helpers import distance_to_polyline, frame_spacing, spike_share
from .make_old_filter_reference import CASES

EXAMPLES = Path(__file__).resolve().parents[2] / "assets" / "examples"
RATE = 120.0
#: How far time near extremes may dip (a share of the duration) as σs grows.
NEAR_TOLERANCE = 0.025
#: The paper's filter as Holdframe first had it (mirrored ends, plain pose distance).
PLAIN = {"ease": 0.0, "exaggeration": 0.0, "accent": 0.0}


def move_pause_move(speed=600.0, leg=1.0, rest=0.8, rate=RATE):
    """Constant speed to the right, an abrupt stop, a rest, and constant speed back."""
    t = np.arange(0, 2 * leg + rest + 1e-9, 1 / rate)
    far = speed * leg
    x = np.where(t < leg, speed * t, np.where(t < leg + rest, far, far - speed * (t - leg - rest)))
    return Trajectory(t, np.c_[x, 0.3 * x])


def hold_duration(at, rest_pose, start, end, step=1e-3):
    """Seconds during which the motion ``at`` shows exactly (≤ 1e-6) the resting pose."""
    t = np.arange(start, end, step)
    at_rest = np.linalg.norm(at(t) - rest_pose, axis=1) <= 1e-6
    return float(at_rest.sum() * step)


def example(name):
    return load_timed_path(EXAMPLES / f"{name}.json").original


def capture(name):
    path = EXAMPLES / "mocap" / name
    return bvh_trajectory(parse_bvh(path.read_text(), str(path)))


# -- P8: ease into and out of a drawn hold ----------------------------------------------------


@pytest.mark.parametrize("phase", [0.0, 1 / 3, 2 / 3])
def test_move_pause_move_eases_into_and_out_of_the_hold(phase):
    traj = move_pause_move()
    result = retime(traj)  # default settings: ease on
    assert result.params.ease == DEFAULT_EASE > 0
    spacing = frame_spacing(result.retimed_at, traj.start, traj.end, phase=phase)
    typical = 600.0 * np.hypot(1, 0.3) / 24  # the drawn spacing while moving
    resting = spacing <= 1e-6
    hold = np.flatnonzero(resting)
    first, last = hold[0], hold[-1]
    assert np.all(resting[first : last + 1])  # one hold
    before = spacing[first - 4 : first]  # the frame before the 3 frames, and the 3 frames
    after = spacing[last + 1 : last + 5]
    assert np.all(np.diff(before) < 0), before  # each of the 3 frames moves less than the last
    assert np.all(np.diff(after) > 0), after
    assert spacing[first - 1] <= 0.25 * typical
    assert spacing[last + 1] <= 0.25 * typical
    moving = spacing[spacing > 1e-6]
    assert spacing[first - 1] <= 0.25 * np.median(moving)
    assert spacing[last + 1] <= 0.25 * np.median(moving)


def test_move_pause_move_keeps_the_drawn_hold_the_path_and_the_ends():
    traj = move_pause_move()
    result = retime(traj)
    rest_pose = traj.at([1.4])[0]
    drawn = hold_duration(traj.at, rest_pose, traj.start, traj.end)
    assert drawn == pytest.approx(0.8, abs=0.01)
    assert hold_duration(result.retimed_at, rest_pose, traj.start, traj.end) >= drawn - 1e-3
    dense = np.linspace(traj.start, traj.end, 5000)
    assert distance_to_polyline(result.retimed_at(dense), traj.points).max() <= 1e-6
    assert result.source_t[0] == traj.start and result.source_t[-1] == traj.end
    assert np.all(np.diff(result.grid_warp) >= 0)
    assert np.all(np.diff(result.source_t) >= 0)


def test_without_ease_the_same_motion_stops_dead():
    # the contrast the ease removes: the plain filter arrives at full speed (issue 7)
    traj = move_pause_move()
    result = retime(traj, FilterParams(**PLAIN))
    worst = 0.0
    for phase in (0.0, 1 / 3, 2 / 3):
        spacing = frame_spacing(result.retimed_at, traj.start, traj.end, phase=phase)
        first = np.flatnonzero(spacing <= 1e-6)[0]
        worst = max(worst, spacing[first - 1] / (600.0 * np.hypot(1, 0.3) / 24))
    assert worst > 0.5


@settings(max_examples=25, deadline=None)
@given(
    speed=st.floats(50, 3000),
    leg=st.floats(0.3, 1.5),
    rest=st.floats(0.1, 1.2),
    sigma_s=st.floats(0.03, 0.5),
    ease_share=st.floats(0.05, 1.0),
    strength=st.floats(0.5, 1.0),
)
def test_a_drawn_hold_is_never_shorter_than_drawn(speed, leg, rest, sigma_s, ease_share, strength):
    # the guarantee holds while the move next to the hold lasts at least 7 σe (README)
    ease = ease_share * leg / 7
    traj = move_pause_move(speed, leg, rest)
    result = retime(traj, FilterParams(sigma_s=sigma_s, ease=ease, strength=strength))
    rest_pose = traj.at([leg + rest / 2])[0]
    drawn = hold_duration(traj.at, rest_pose, traj.start, traj.end)
    assert hold_duration(result.retimed_at, rest_pose, traj.start, traj.end) >= drawn - 1e-3
    assert np.all(np.diff(result.source_t) >= 0)


# -- P9: smooth spacing on capture data -------------------------------------------------------


@pytest.mark.parametrize(
    "name", ["cmu_131_01_start_walk_stop.bvh", "cmu_131_03_start_hop_stop.bvh"]
)
def test_capture_retimed_with_defaults_has_no_speed_spikes_and_holds_longer(name):
    traj = capture(name)
    result = retime(traj)
    frames = np.linspace(traj.start, traj.end, int(traj.duration * RATE) + 1)
    assert spike_share(frames, traj.at(frames)) <= 0.01  # the capture itself is smooth
    assert spike_share(frames, result.retimed_at(frames)) <= 0.01
    plain = retime(traj, FilterParams(**PLAIN))
    assert spike_share(frames, plain.retimed_at(frames)) > 0.03  # what the ease fixes
    ref = timing_reference(traj)
    assert share_near(result.retimed, ref.poses, ref.radius) > ref.share_near_extremes


@pytest.mark.parametrize("kind", ["sketch", "keyframes", "rigid body", "motion capture"])
def test_every_kind_of_motion_is_eased_on_its_path_without_new_spikes(kind):
    if kind == "sketch":
        traj = example("stroke")
    elif kind == "keyframes":
        keys = np.array([[100, 100], [300, 120], [320, 300], [150, 320], [400, 400]], float)
        traj = keyframe_trajectory(keys, 0.5)
    elif kind == "rigid body":
        traj = simulate("tumble", {}).trajectory()
    else:
        traj = capture("cmu_131_03_start_hop_stop.bvh")
    # (no accents on the sketch: a hand-drawn curve turns often, and slowing each turn while its
    # legs speed up is speed contrast this ±0.25 s measure counts as spikes — issue 17's
    # accents are tested in test_cartoon_timing)
    result = retime(traj, FilterParams(accent=0.0) if kind == "sketch" else None)
    assert result.params.ease > 0
    assert np.all(np.diff(result.grid_warp) >= 0)
    assert result.source_t[0] == traj.start and result.source_t[-1] == traj.end
    sample = np.linspace(traj.start, traj.end, 400 if traj.dim <= 3 else 40)  # bounded memory
    scale = max(float(np.ptp(traj.points)), 1.0)
    assert distance_to_polyline(result.retimed_at(sample), traj.points).max() <= 1e-9 * scale
    frames = np.linspace(traj.start, traj.end, int(traj.duration * RATE) + 1)
    before = spike_share(frames, traj.at(frames))
    assert spike_share(frames, result.retimed_at(frames)) <= max(before, 0.01)


# -- σs reaches further ----------------------------------------------------------------------


def zig_zag(rate=RATE):
    """A hand-drawn zig-zag: five strokes, each slowing into its corner."""
    t = np.arange(0, 4 + 1e-9, 1 / rate)
    leg = 0.5
    k = np.floor(t / leg)
    u = t / leg - k
    s = k + u - 0.7 * np.sin(2 * np.pi * u) / (2 * np.pi)
    x = 60 * s
    y = np.where(k % 2 == 0, 200 * (s - k), 200 * (1 - (s - k)))
    return Trajectory(t, np.c_[x, y])


@pytest.mark.parametrize(
    "name",
    ["wave", "stroke", "bounce", "zig-zag", "move-pause-move", "cmu_131_01_start_walk_stop.bvh"],
)
def test_time_near_extremes_does_not_fall_as_sigma_s_grows(name):
    if name == "zig-zag":
        traj = zig_zag()
    elif name == "move-pause-move":
        traj = move_pause_move()
    else:
        traj = capture(name) if name.endswith(".bvh") else example(name)
    ref = timing_reference(traj)
    shares = [
        share_near(retime(traj, FilterParams(sigma_s)).retimed, ref.poses, ref.radius)
        for sigma_s in (0.05, 0.1, 0.2, 0.4, 0.8, 1.0)
    ]
    # never falls by more than NEAR_TOLERANCE (issue 17: the cartoon stage's holds and moves
    # shift by a frame here and there as σs moves their edges)
    assert np.all(np.diff(shares) >= -NEAR_TOLERANCE), shares
    assert shares[-1] > ref.share_near_extremes


# -- ease 0 is the filter as it was -----------------------------------------------------------


@pytest.mark.parametrize("case", sorted(CASES))
def test_ease_zero_reproduces_the_filter_before_the_ease(case):
    reference = np.load(Path(__file__).parent / "data" / "old_filter.npz")[case]
    name, kwargs = CASES[case]
    result = retime(example(name), FilterParams(**kwargs, **PLAIN))
    # within a microsecond: the kept range weights are float32 (pair_cache.RANGE_ROW_DTYPE)
    np.testing.assert_allclose(result.source_t, reference, rtol=0, atol=1e-6)


def test_the_wave_still_loops_seamlessly():
    # the wave ends where and as it starts: as a loop (and at its drawn speed, "continue") its
    # ends keep their spacing; resting ends start and stop it (issue 17), and the paper's
    # mirrored ends held both (first frame 7 px, not 36)
    traj = example("wave")
    drawn = frame_spacing(traj.at, traj.start, traj.end)
    for params, seamless in (
        (FilterParams(ends="loop"), True),
        (FilterParams(ends="continue"), True),
        (FilterParams(), False),
        (FilterParams(**PLAIN), False),
    ):
        spacing = frame_spacing(retime(traj, params).retimed_at, 0, traj.end)
        ends = spacing[[0, 1, -2, -1]] / drawn[[0, 1, -2, -1]]
        assert np.all(np.abs(ends - 1) < 0.1) == seamless, (params, ends)


def test_the_first_start_example_eases_into_its_hold_at_least_as_gently_as_issue_7s_ease():
    """Issue 17's bar: the README's figures for the first-start example stay at least as good
    as with issue 7's ease, whose speed at the hold's edges was 11.8 % (measured then, with
    `hold_edge_speed`). Its moves of 0.43 and 0.46 s between two holds had to squeeze their
    eases: the frame touching the hold moved 17 % of the typical spacing."""
    from holdframe.core.metrics import hold_edge_speed

    traj = example("stroke")
    result = retime(traj)
    assert hold_edge_speed(result.retimed) <= 0.118
    ref = timing_reference(traj)
    assert share_near(result.retimed, ref.poses, ref.radius) > ref.share_near_extremes + 0.1
