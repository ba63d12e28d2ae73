"""Direct timing (core.timing): hold weights, inserted holds and pins keep the filter's promises."""

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from holdframe.core.bilateral import FilterParams, retime
from holdframe.core.errors import HoldframeError
from holdframe.core.metrics import extreme_times
from holdframe.core.timing import TimingEdits, apply_timing, find_holds, frames_in
from holdframe.core.trajectory import Trajectory

from .helpers import distance_to_polyline

FPS = 24.0


def back_and_forth(duration=3.0, period=1.5, amplitude=200.0, rate=240.0):
    """x = A sin(2πt/P): four extremes inside, each a slow turn the filter holds."""
    t = np.linspace(0.0, duration, int(duration * rate) + 1)
    return Trajectory(t, np.c_[amplitude * np.sin(2 * np.pi * t / period), 0.3 * t])


def line(duration=2.0, speed=300.0, rate=240.0):
    t = np.linspace(0.0, duration, int(duration * rate) + 1)
    return Trajectory(t, np.c_[speed * t, 0.5 * speed * t])


def frames(traj):
    return np.arange(0.0, traj.end + 1e-9, 1.0 / FPS)


def retimed(traj):
    # without the ease the filter's holds on soft turns are clearer (3 frames, not 1)
    result = retime(traj, FilterParams(sigma_s=0.15, ease=0.0))
    return result.grid_t, result.grid_warp, extreme_times(traj)


def counts(holds, start=0.0):
    return [frames_in(h, start, FPS) for h in holds]


def test_no_edits_is_the_filter():
    traj = back_and_forth()
    grid, warp, extremes = retimed(traj)
    out = apply_timing(traj, grid, warp, TimingEdits(), extremes=extremes, fps=FPS)
    np.testing.assert_array_equal(out.warp, warp)


def test_lengthening_one_hold_keeps_the_others():
    traj = back_and_forth()
    grid, warp, extremes = retimed(traj)
    before = find_holds(traj, grid, warp, extremes)
    inner = [h for h in before if h.length > 0]
    assert len(inner) == 4 and all(frames_in(h, 0.0, FPS) >= 2 for h in inner)
    target = inner[1]
    edits = TimingEdits(weights=((target.source, 3.0),))
    after = apply_timing(traj, grid, warp, edits, extremes=extremes, fps=FPS).holds
    by_source = {round(h.source, 6): frames_in(h, 0.0, FPS) for h in after}
    for hold in inner:
        n_before = frames_in(hold, 0.0, FPS)
        n_after = by_source[round(hold.source, 6)]
        if hold is target:
            assert n_after >= 2 * n_before
        else:
            assert n_after == n_before


def test_weight_zero_shortens_the_hold_and_weights_order_the_lengths():
    traj = back_and_forth()
    grid, warp, extremes = retimed(traj)
    target = next(h for h in find_holds(traj, grid, warp, extremes) if h.length > 0)
    lengths = []
    for weight in (0.0, 0.5, 1.0, 2.0, 3.0):
        edits = TimingEdits(weights=((target.source, weight),))
        holds = apply_timing(traj, grid, warp, edits, extremes=extremes, fps=FPS).holds
        # weight 0 removes the hold (issue 17): it is no longer listed
        kept = [h.length for h in holds if abs(h.source - target.source) < 1e-9]
        lengths.append(kept[0] if kept else 0.0)
    assert lengths == sorted(lengths) and lengths[0] < 0.5 * lengths[2] < lengths[4] / 2


@pytest.mark.parametrize("n", [1, 5, 12])
def test_inserted_hold_lasts_the_asked_frames(n):
    traj = line()
    grid, warp, extremes = retimed(traj)
    source = 0.8
    edits = TimingEdits(inserted=((source, n),))
    out = apply_timing(traj, grid, warp, edits, extremes=extremes, fps=FPS)
    shown = traj.at(out.at(frames(traj)))
    held = np.all(np.abs(shown - traj.at([source])[0]) < 1e-9, axis=1)
    assert held.sum() == n
    run = np.flatnonzero(held)
    assert np.all(np.diff(run) == 1)  # consecutive frames


def test_pinned_frame_shows_its_pose_and_survives_a_new_sigma_s():
    traj = back_and_forth()
    edits = TimingEdits(pins=((1.0, 0.62),))
    for sigma_s in (0.1, 0.3):
        result = retime(traj, FilterParams(sigma_s=sigma_s))
        extremes = extreme_times(traj)
        out = apply_timing(traj, result.grid_t, result.grid_warp, edits, extremes=extremes)
        assert out.at([1.0])[0] == pytest.approx(0.62, abs=1e-9)
        assert np.all(np.diff(out.warp) >= 0)


def test_bad_edits_are_named():
    with pytest.raises(HoldframeError, match="hold weight must be between 0 and 3"):
        TimingEdits(weights=((0.5, 4.0),))
    with pytest.raises(HoldframeError, match=r"timing\.inserted: frames"):
        TimingEdits(inserted=((0.5, 0),))
    with pytest.raises(HoldframeError, match=r"timing\.pins: times must be finite"):
        TimingEdits(pins=((float("nan"), 0.2),))


@st.composite
def edits_for(draw, duration):
    times = st.floats(0.0, duration, allow_nan=False)
    weights = draw(st.lists(st.tuples(times, st.floats(0.0, 3.0)), max_size=4))
    inserted = draw(st.lists(st.tuples(times, st.integers(1, 30)), max_size=3))
    pins = draw(st.lists(st.tuples(times, times), max_size=4))
    return TimingEdits(tuple(weights), tuple(inserted), tuple(pins))


@settings(max_examples=100, deadline=None)
@given(data=st.data(), kind=st.sampled_from(["turns", "line"]), sigma_s=st.floats(0.05, 0.4))
def test_any_edits_stay_on_the_path_monotone_with_ends_kept(data, kind, sigma_s):
    traj = back_and_forth() if kind == "turns" else line()
    result = retime(traj, FilterParams(sigma_s=sigma_s))
    edits = data.draw(edits_for(traj.duration))
    # weights on the real extremes too, so they take effect
    extremes = extreme_times(traj)
    picked = data.draw(st.lists(st.sampled_from(list(extremes)), max_size=3))
    edits = TimingEdits(
        edits.weights + tuple((e, data.draw(st.floats(0.0, 3.0))) for e in picked),
        edits.inserted,
        edits.pins,
    )
    out = apply_timing(traj, result.grid_t, result.grid_warp, edits, extremes=extremes)
    assert np.all(np.diff(out.grid_t) > 0)
    assert np.all(np.diff(out.warp) >= 0)
    assert out.warp[0] == traj.start and out.warp[-1] == traj.end
    # the shot grows (or shrinks) with its holds (issue 17); it starts where it did
    assert out.grid_t[0] == traj.start and out.grid_t[-1] > traj.start
    poses = traj.at(out.at(np.linspace(traj.start, out.end, 997)))
    assert distance_to_polyline(poses, traj.points).max() <= 1e-6


# -- the file format ---------------------------------------------------------------------------


def test_timing_json_round_trips_and_the_schema_describes_it():
    import json

    import jsonschema

    from holdframe.core.timing import timing_from_json, timing_json
    from holdframe.resources import asset

    edits = TimingEdits(
        weights=((0.75, 2.5),), inserted=((1.1, 18),), pins=((0.5, 0.4),), keep_duration=True
    )
    obj = json.loads(json.dumps(timing_json(edits, 30.0)))
    assert obj == {
        "chart_fps": 30.0,
        "weights": [[0.75, 2.5]],
        "inserted": [[1.1, 18]],
        "pins": [[0.5, 0.4]],
        "keep_duration": True,
    }
    assert timing_from_json(obj) == (edits, 30.0)
    assert timing_from_json(None) == (TimingEdits(), 24.0)
    schema = json.loads(asset("timed-path.schema.json").read_text())
    doc = {"format": "holdframe.timed-path", "version": 1, "timing": obj}
    doc["original"] = {"t": [0, 1], "points": [[0, 0], [1, 1]]}
    jsonschema.Draft202012Validator(schema).validate(doc)
    bad = {**doc, "timing": {**obj, "weights": [[0.75, 4]]}}
    with pytest.raises(jsonschema.ValidationError):  # keep_duration is true or false
        jsonschema.Draft202012Validator(schema).validate(
            {**doc, "timing": {**obj, "keep_duration": "yes"}}
        )
    with pytest.raises(HoldframeError, match="keep_duration"):
        timing_from_json({**obj, "keep_duration": "yes"})
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.Draft202012Validator(schema).validate(bad)


@pytest.mark.parametrize(
    ("obj", "message"),
    [
        ([], "timing: must be an object"),
        ({"chart_fps": 0}, "timing.chart_fps: must be between"),
        ({"chart_fps": "24"}, "timing.chart_fps: must be a number"),
        ({"weights": {}}, "timing.weights: must be a list"),
        ({"weights": [[1.0]]}, "timing.weights[0]: must be a [time, value] pair"),
        ({"weights": [[1.0, 1], [2.0, 3.5]]}, "timing.weights[1][1]: a hold weight must be"),
        ({"inserted": [[1.0, 2.5]]}, "timing.inserted[0][1]: frames must be a whole number"),
        ({"inserted": [[1.0, 0]]}, "timing.inserted[0][1]: frames must be between 1"),
        ({"pins": [[1.0, None]]}, "timing.pins[0][1]: must be a number"),
        ({"pins": [[1e400, 1.0]]}, "timing.pins[0][0]: must be finite"),
    ],
)
def test_bad_timing_objects_get_a_named_one_line_error(obj, message):
    from holdframe.core.timing import timing_from_json

    with pytest.raises(HoldframeError) as info:
        timing_from_json(obj)
    assert str(info.value).startswith(message)
    assert "\n" not in str(info.value)


def test_timed_result_replaces_warp_motion_and_source_times():
    from holdframe.core.timing import timed_result

    traj = back_and_forth()
    result = retime(traj, FilterParams(sigma_s=0.15))
    extremes = extreme_times(traj)
    pin = (1.0, 0.2)
    out, _ = timed_result(result, TimingEdits(pins=(pin,)), extremes=extremes, fps=FPS)
    assert out.warp([pin[0]])[0] == pytest.approx(pin[1], abs=1e-9)
    np.testing.assert_allclose(out.motion.points, traj.at(out.source_t))
    assert np.all(np.diff(out.source_t) >= 0)
    assert out.params["sigma_s"] == 0.15
    same, _ = timed_result(result, TimingEdits(), extremes=extremes, fps=FPS)
    np.testing.assert_array_equal(same.grid_warp, result.grid_warp)


def test_a_passing_extreme_weighted_above_one_gets_a_hold_and_others_stay_listed():
    from holdframe.core.timing import EXTREME_HOLD_FRAMES

    traj = line(duration=2.0)
    t = traj.t
    # a sharp turn at 1 s that the filter passes: the path doubles back at full speed
    pts = np.c_[300 * np.where(t < 1, t, 2 - t), 10 * t]
    traj = Trajectory(t, pts)
    grid, warp, extremes = retimed(traj)
    base = find_holds(traj, grid, warp, extremes)
    turn = min(base, key=lambda h: abs(h.source - 1.0))
    # (the reversal rests a few frames now that tremor-free speeds find holds: issue 17)
    assert frames_in(turn, 0.0, FPS) <= EXTREME_HOLD_FRAMES
    edits = TimingEdits(weights=((turn.source, 3.0),))
    out = apply_timing(traj, grid, warp, edits, extremes=extremes, fps=FPS)
    held = min(out.holds, key=lambda h: abs(h.source - turn.source))
    assert frames_in(held, 0.0, FPS) >= 2 * EXTREME_HOLD_FRAMES + 1
    np.testing.assert_allclose(out.at([held.start, held.end]), turn.source, atol=0.01)
    assert len(out.holds) == len(base)  # the ends are still listed


def zigzag_with_pauses(move=0.2, pause=0.5, rate=120.0):
    """Straight moves of ``move`` s at an even speed between drawn pauses of ``pause`` s (the
    mouse still: the same point at every event), three of each."""
    corners = np.array([[0.0, 0.0], [300.0, 200.0], [600.0, 0.0], [900.0, 200.0]])
    t, pts, clock = [0.0], [corners[0]], 0.0
    for a, b in itertools.pairwise(corners):
        steps = round(move * rate)
        for k in range(1, steps + 1):
            t.append(clock + k / rate)
            pts.append(a + (b - a) * k / steps)
        clock += move
        for k in range(1, round(pause * rate) + 1):
            t.append(clock + k / rate)
            pts.append(b)
        clock += pause
    return Trajectory(np.array(t), np.array(pts)), pause


def test_a_hold_lasts_the_whole_drawn_pause_it_shows():
    """A hold ended while its pose was still: the tremor-smoothed path blurred the moves into
    the pause's ends, so each of a drawn pause's holds came out a frame or two shorter than
    the pause (×12 for ×13 drawn on the chart). The path itself rests there: the hold is it."""
    traj, pause = zigzag_with_pauses()
    result = retime(traj, FilterParams())
    holds = find_holds(traj, result.grid_t, result.grid_warp, extreme_times(traj))
    paused = [h for h in holds if h.source > 0.1]  # (the last pause is the end's hold)
    assert len(paused) == 3
    for hold in paused:
        # (within the shaping grid's step, 1/120 s: where the warp reaches the pause)
        assert hold.length >= pause - 1 / 120 - 1e-9, (hold.source, hold.length)
        # every frame it counts shows the pause's pose, still
        start, end = np.interp([hold.start, hold.end], result.grid_t, result.grid_warp)
        shown = traj.at(np.linspace(start, end, 50))
        assert np.ptp(shown, axis=0).max() < 1e-9


@pytest.mark.parametrize("source", [1.05, 1.6, 2.35])
def test_an_inserted_hold_leaves_every_other_hold_its_frames(source):
    """Inserting a hold moved the holds before it, and those after it, off their frames (a
    ×12 became ×13): the move before the insert was stretched evenly, holds and all, to start
    the insert on a frame. Now only the stretch next to the insert gives or takes that
    fraction: the holds before keep their times, those after move by whole frames."""
    traj = back_and_forth()
    grid, warp, extremes = retimed(traj)
    base = [h for h in find_holds(traj, grid, warp, extremes) if h.length > 0]
    edits = TimingEdits(inserted=((source, 6),))
    out = apply_timing(traj, grid, warp, edits, extremes=extremes, fps=FPS)
    after = {round(h.source, 9): h for h in out.holds if not h.inserted}
    insert_at = next(h for h in out.holds if h.inserted).start
    assert abs(insert_at * FPS - round(insert_at * FPS)) < 1e-6  # on a frame
    for hold in base:
        moved = after[round(hold.source, 9)]
        assert frames_in(moved, 0.0, FPS) == frames_in(hold, 0.0, FPS), hold
        shift = (moved.start - hold.start) * FPS
        if hold.end <= insert_at:
            assert abs(shift) < 1e-6, hold
        else:
            assert abs(shift - round(shift)) < 1e-6 and round(shift) == 5, (hold, shift)


@pytest.mark.parametrize("sources", [(0.6, 2.35), (0.6, 1.5, 2.3), (0.95, 1.3)])
def test_several_inserted_holds_each_last_their_frames(sources):
    """A second inserted hold showed 11 of its 12 frames: the move between two inserts could
    give the first's fraction of a frame but not take the second's, which then started off
    a frame. Each inserted pose now shows on exactly its frames, the other holds keep theirs."""
    traj = back_and_forth()
    grid, warp, extremes = retimed(traj)
    base = {
        round(h.source, 9): frames_in(h, 0.0, FPS)
        for h in find_holds(traj, grid, warp, extremes)
        if h.length > 0
    }
    edits = TimingEdits(inserted=tuple((s, 12) for s in sources))
    out = apply_timing(traj, grid, warp, edits, extremes=extremes, fps=FPS)
    shown = traj.at(out.at(np.arange(0.0, out.grid_t[-1] + 1e-9, 1.0 / FPS)))
    for source in sources:
        held = np.all(np.abs(shown - traj.at([source])[0]) < 1e-9, axis=1)
        assert held.sum() == 12, (source, held.sum())
    after = {round(h.source, 9): frames_in(h, 0.0, FPS) for h in out.holds if not h.inserted}
    assert {k: after[k] for k in base} == base


def _paused_track(rest_after: float = 0.4):
    """A stroke of short moves with a rest of 0.3 s after each, and one at its end."""
    from holdframe.motion import Motion
    from holdframe.scene.model import Track

    from .hand_model import Sub, stroke

    subs, t0 = [], 0.0
    for i in range(8):
        subs.append(Sub(t0, 0.3, 120.0 * (-1) ** i, 40.0))
        t0 += 0.6
    return Track("paused", Motion(stroke(subs, seed=3, rest_after=rest_after)))


@pytest.mark.parametrize("frames", [3, 12])
def test_an_inserted_hold_lasts_its_frames_and_every_other_hold_keeps_its_own(frames):
    """Inserted anywhere, a hold shows its pose for exactly its frames, and every other hold
    keeps its frames. Inserted inside a hold's rest, that hold took the inserted frames too
    (×7 became ×18); a moment before a hold, the insert lasted a frame less (×11 for 12); at
    the end pose, the end's hold took them, or the insert lasted a frame less."""
    from dataclasses import replace

    from holdframe.core.timing import source_tolerance, with_inserted
    from holdframe.scene.pipeline import evaluate

    track = _paused_track()
    fps = 24.0
    o = track.motion.trajectory
    rests = {h.source: frames_in(h, o.start, fps) for h in evaluate(track, fps).holds}
    assert sum(n >= 2 for n in rests.values()) >= 8
    tolerance = source_tolerance(o)
    for at in np.r_[np.linspace(o.start, o.end, 97), o.end]:
        edited = replace(track, timing=with_inserted(track.timing, float(at), frames))
        holds = evaluate(edited, fps).holds
        (inserted,) = [h for h in holds if h.inserted]
        assert frames_in(inserted, o.start, fps) == frames, at
        for h in holds:
            if not h.inserted and rests.get(h.source, 0) >= 2:
                assert frames_in(h, o.start, fps) == rests[h.source], (at, h.source)
        # the held pose rests there for the insert's frames at least
        assert abs(inserted.source - at) <= tolerance


def test_holds_inserted_at_one_pose_are_one_hold_of_all_their_frames():
    """A file's ×7 and ×3 inserted at one pose read ×6 and ×2, neither on a frame: the pose's
    own frame was counted in both."""
    from dataclasses import replace

    from holdframe.core.timing import TimingEdits
    from holdframe.scene.pipeline import evaluate

    track = _paused_track()
    o = track.motion.trajectory
    fps = 30.0
    for at in (1.0, float(o.end)):
        for inserted in (((at, 7), (at, 3)), ((at, 3), (at + 1e-9, 7))):
            holds = evaluate(replace(track, timing=TimingEdits(inserted=inserted)), fps).holds
            (held,) = [h for h in holds if h.inserted]
            assert frames_in(held, o.start, fps) == 10, (at, inserted)
            first = (held.start - o.start) * fps
            assert first == pytest.approx(round(first), abs=1e-6)
