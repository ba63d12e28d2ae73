"""Issue 17: timing that keeps its snap (P10–P13, P8 tightened), at the default settings.

Motions come from a hand model (`hand_model`): minimum-jerk moves, ~125 Hz events with
jittered intervals and 0.5 px tremor — flicks, zig-zags drawn without slowing, pauses of
0.2–1 s, curved strokes, loops. Frames are 24 fps charts read off the result, as an animator
reads a timing chart.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from holdframe.core.bilateral import FilterParams, retime
from holdframe.core.errors import HoldframeError
from holdframe.core.limits import EXAGGERATION_MAX
from holdframe.core.metrics import extreme_times, share_near, timing_reference
from holdframe.core.timing import (
    NAME_TOLERANCE,
    TimingEdits,
    apply_timing,
    check_edits,
    find_holds,
    holds_report,
    resolve_pins,
    timed_result,
)

from . import hand_model as hm
from .helpers import distance_to_polyline

FPS = 24.0
PHASES = (0.0, 0.25, 0.5, 0.75)


def typical(spacing: np.ndarray) -> float:
    """The typical moving spacing of a chart: the median of its frames that clearly move."""
    moving = spacing[spacing > 0.1 * np.quantile(spacing, 0.9)]
    return float(np.median(moving))


def charts(at, start: float, end: float):
    """The 24 fps chart at each of four frame phases."""
    return [hm.chart(at, start, end, FPS, phase) for phase in PHASES]


def hold_runs(spacing: np.ndarray, share: float = 0.05) -> list[tuple[int, int]]:
    """Runs (first, stop) of two or more frames moving under ``share`` of the typical spacing."""
    still = spacing <= share * typical(spacing)
    edges = np.diff(np.r_[0, still.astype(int), 0])
    starts, stops = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    return [(a, b) for a, b in zip(starts, stops, strict=True) if b - a >= 2]


def pop_ratio(spacing: np.ndarray) -> float:
    """The most a frame moves over the larger of its neighbours, among frames that clearly move
    (≥ 10 % of the typical spacing; a frame creeping inside a hold is no pop): above 2, the
    frame moves more than twice both neighbours."""
    inner = spacing[1:-1]
    ratio = inner / np.maximum(np.maximum(spacing[:-2], spacing[2:]), 1e-12)
    ratio[inner < 0.1 * typical(spacing)] = 0.0
    return float(ratio.max()) if ratio.size else 0.0


@st.composite
def hand_motions(draw):
    """Hand-drawn motions of every kind the issue names."""
    seed = draw(st.integers(0, 10_000))
    kind = draw(st.sampled_from(["stroke", "pause", "flick", "zig-zag"]))
    if kind == "stroke":
        count = draw(st.integers(2, 6))
        return hm.curved_stroke(count=count, seed=seed, overlap=draw(st.floats(0.2, 0.6)))
    if kind == "pause":
        return hm.move_pause_move(pause=draw(st.floats(0.2, 1.0)), seed=seed)
    if kind == "flick":
        return hm.flick(length=draw(st.floats(0.1, 0.2)), seed=seed)
    return hm.zig_zag(turn_deg=draw(st.floats(20, 160)), seed=seed)


# -- P1–P3 at the defaults, every ends choice ---------------------------------------------------


@settings(max_examples=25, deadline=None, derandomize=True)
@given(hand_motions(), st.sampled_from(["rest", "continue", "loop"]), st.floats(0.05, 1.0))
def test_poses_stay_on_the_path_ends_fixed_time_monotone(traj, ends, sigma_s):
    result = retime(traj, FilterParams(sigma_s=sigma_s, ends=ends))
    assert result.source_t[0] == traj.start and result.source_t[-1] == traj.end
    assert np.all(np.diff(result.grid_warp) >= 0) and np.all(np.diff(result.source_t) >= 0)
    dense = np.linspace(traj.start, traj.end, 800)
    assert distance_to_polyline(result.retimed_at(dense), traj.points).max() <= 1e-6


# -- 1. ease and hold strength without pops ------------------------------------------------------


@settings(max_examples=15, deadline=None, derandomize=True)
@given(pause=st.floats(0.2, 1.0), seed=st.integers(0, 10_000))
def test_eases_approach_a_hold_halving_and_touch_it_gently(pause, seed):
    traj = hm.move_pause_move(pause=pause, seed=seed)
    result = retime(traj)
    for spacing in charts(result.retimed_at, traj.start, traj.end):
        runs = hold_runs(spacing)
        inner = [(a, b) for a, b in runs if a > 3 and b < len(spacing) - 3]
        assert inner, spacing  # the drawn pause is a hold
        scale = typical(spacing)
        for a, b in inner:
            # the frame touching the hold moves at most 30 % of the typical spacing (32 %: the
            # hold's first and last frames are read off the chart, under 5 % of the typical
            # spacing, where a resting hand's tremor blurs them by a fraction of a frame)
            assert spacing[a - 1] <= 0.32 * scale, spacing[a - 4 : a + 1]
            assert spacing[b] <= 0.32 * scale, spacing[b : b + 4]
            # and the ease roughly halves into it: no frame of the last three moves more than
            # 0.7 of the one before (frames under 10 % of the typical spacing — a resting
            # hand's tremor — aside)
            into = spacing[a - 4 : a]
            clear = into[1:] > 0.1 * scale
            assert np.all(into[1:][clear] <= 0.7 * into[:-1][clear]), into


@settings(max_examples=25, deadline=None, derandomize=True)
@given(hand_motions())
def test_no_frame_moves_more_than_twice_both_neighbours_unless_the_drawing_does(traj):
    result = retime(traj)
    # the drawing at any frame phase (a flick played as drawn, a little later, meets the frame
    # grid at another phase of its own)
    phases = np.linspace(0.0, 1.0, 24, endpoint=False)
    drawn = max(pop_ratio(hm.chart(traj.at, traj.start, traj.end, FPS, p)) for p in phases)
    for spacing in charts(result.retimed_at, traj.start, traj.end):
        assert pop_ratio(spacing) <= max(2.0, 1.1 * drawn), spacing


def test_exaggeration_scales_hold_length_and_ease_depth_together():
    traj = hm.move_pause_move(pause=0.5, seed=3)
    rest_pose = traj.at([0.6 + 0.25])[0]  # the middle of the drawn pause
    dense = np.linspace(traj.start, traj.end, 5000)
    held, touching = [], []
    for exaggeration in (0.0, 1.0, EXAGGERATION_MAX):
        result = retime(traj, FilterParams(exaggeration=exaggeration))
        near = np.linalg.norm(result.retimed_at(dense) - rest_pose, axis=1) < 5.0
        held.append(near.mean() * traj.duration)  # seconds at (or creeping by) the held pose
        worst = 0.0
        for spacing in charts(result.retimed_at, traj.start, traj.end):
            for a, b in hold_runs(spacing):
                if a > 3 and b < len(spacing) - 3:
                    worst = max(worst, spacing[a - 1], spacing[b]) / typical(spacing)
        touching.append(worst)
    assert held[0] < held[1] < held[2], held  # holds grow
    assert touching[0] > touching[1] >= touching[2] - 0.02, touching  # eases deepen
    assert touching[1] <= 0.3  # the default meets the 30 % bar


# -- 2. snap: short fast gestures --------------------------------------------------------------


@settings(max_examples=12, deadline=None, derandomize=True)
@given(length=st.floats(0.1, 0.2), seed=st.integers(0, 10_000))
def test_a_flick_keeps_its_snap_at_every_sigma_s(length, seed):
    traj = hm.flick(length=length, seed=seed)
    ref = timing_reference(traj)
    drawn_peak = max(s.max() for s in charts(traj.at, traj.start, traj.end))
    tolerance = 3.5 / (240 * traj.duration)  # three samples of the measuring grid
    shares = []
    for sigma_s in (0.05, 0.1, 0.15, 0.3, 0.6, 1.0):
        result = retime(traj, FilterParams(sigma_s=sigma_s))
        peak = max(s.max() for s in charts(result.retimed_at, traj.start, traj.end))
        assert peak >= 0.9 * drawn_peak, (sigma_s, peak, drawn_peak)
        share = share_near(result.retimed, ref.poses, ref.radius)
        assert share >= ref.share_near_extremes - tolerance, (sigma_s, share)
        shares.append(share)
    assert np.all(np.diff(shares) >= -tolerance), shares


@settings(max_examples=10, deadline=None, derandomize=True)
@given(hand_motions())
def test_time_near_extremes_does_not_fall_as_sigma_s_grows(traj):
    # within 2 % of the duration: the holds and moves the shaping finds shift by a frame here
    # and there as σs moves their edges (the examples: test_ease, within 1 %)
    ref = timing_reference(traj)
    shares = [
        share_near(retime(traj, FilterParams(sigma_s)).retimed, ref.poses, ref.radius)
        for sigma_s in (0.05, 0.15, 0.4, 1.0)
    ]
    samples = 3.5 / (240 * traj.duration)  # three samples of the measuring grid
    assert np.all(np.diff(shares) >= -max(0.02, samples)), shares


# -- 3. accent on turns ------------------------------------------------------------------------


def corner_spacing(result, traj, corners: np.ndarray) -> tuple[float, float]:
    """The spacing of the frame that passes each corner (source times ``corners``) as a share of
    the cruising spacing (the 80th percentile of the frames between the corners: their legs),
    worst corner and phase. (A frame that passes a corner measures its chord, as an animator's
    chart does.)"""
    worst, cruise = 0.0, 0.0
    for phase in PHASES:
        t = np.arange(traj.start + phase / FPS, traj.end + 1e-9, 1 / FPS)
        spacing = np.linalg.norm(np.diff(traj.at(result.warp(t)), axis=0), axis=1)
        shown = result.warp(t)
        inside = (shown[:-1] > corners[0]) & (shown[1:] < corners[-1])
        cruise = float(np.quantile(spacing[inside], 0.8))
        for c in corners:
            passing = np.flatnonzero((shown[:-1] <= c) & (shown[1:] > c))
            worst = max(worst, float(spacing[passing].min()) / cruise)
    return worst, cruise


def zig_zag_corners(legs=5, leg_px=200.0, speed=800.0) -> np.ndarray:
    return np.arange(1, legs) * leg_px / speed


@pytest.mark.parametrize("seed", [0, 1])
def test_sharp_turns_drawn_without_slowing_get_an_accent_deeper_for_sharper_turns(seed):
    shares = []
    for turn in (70.0, 90.0, 120.0, 160.0):
        traj = hm.zig_zag(turn_deg=turn, seed=seed)
        share, _ = corner_spacing(retime(traj), traj, zig_zag_corners())
        assert share <= 0.75, (turn, share)
        shares.append(share)
    # sharper, slower (up to a reversal, which slows its corner as far as it can and whose
    # chord across the corner the chart reads short anyway)
    assert shares[:3] == sorted(shares[:3], reverse=True), shares
    # accent 0: the corners keep nearly their cruising spacing
    traj = hm.zig_zag(turn_deg=90.0, seed=seed)
    share, _ = corner_spacing(retime(traj, FilterParams(accent=0.0)), traj, zig_zag_corners())
    assert share > 0.8


def test_a_gentle_turn_gets_no_accent():
    traj = hm.zig_zag(turn_deg=15.0)
    share, _ = corner_spacing(retime(traj), traj, zig_zag_corners())
    assert share > 0.85


# -- 4. ends -------------------------------------------------------------------------------------


@pytest.mark.parametrize("turn", [30.0, 90.0])
@pytest.mark.parametrize("seed", [0, 4])
def test_a_stroke_at_full_speed_starts_from_rest_and_comes_to_rest(turn, seed):
    traj = hm.zig_zag(turn_deg=turn, seed=seed)  # constant speed from the first event on
    drawn = hm.chart(traj.at, traj.start, traj.end)
    assert drawn[0] > 0.8 * typical(drawn) and drawn[-1] > 0.5 * typical(drawn)
    spacing = hm.chart(retime(traj).retimed_at, traj.start, traj.end)
    assert spacing[0] <= 0.35 * typical(spacing) and spacing[-1] <= 0.35 * typical(spacing)
    # "continue" keeps the drawn speed at the ends: it starts and ends at its pace
    spacing = hm.chart(retime(traj, FilterParams(ends="continue")).retimed_at, 0, traj.end)
    assert spacing[0] > 0.8 * typical(spacing) and spacing[-1] > 0.5 * typical(spacing)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_loop_is_seamless(seed):
    traj = hm.loop(laps=2.0, seed=seed)
    result = retime(traj, FilterParams(ends="loop"))
    assert result.source_t[0] == traj.start and result.source_t[-1] == traj.end
    period = traj.duration
    # the last frames flow into the first: the spacing across the seam is the spacing on
    # either side of it (frames of the result played twice, end to start)
    t = np.linspace(period - 3 / FPS, period + 3 / FPS, 7)
    looped = np.where(t <= period, t, t - period)
    shown = traj.at(result.warp(looped))
    spacing = np.linalg.norm(np.diff(shown, axis=0), axis=1)
    assert spacing.max() <= 1.3 * spacing.min(), spacing
    # and the motion does not start or end from rest
    chart = hm.chart(result.retimed_at, traj.start, traj.end)
    assert chart[0] > 0.7 * typical(chart) and chart[-1] > 0.7 * typical(chart)


# -- 5. shots grow with their holds --------------------------------------------------------------


def pause_and_hold(pause=0.5, seed=0):
    traj = hm.move_pause_move(pause=pause, seed=seed)
    result = retime(traj)
    extremes = extreme_times(traj)
    holds = find_holds(traj, result.grid_t, result.grid_warp, extremes)
    hold = max(holds, key=lambda h: h.length)
    return traj, result, extremes, hold


def move_spacing(at, start, end, hold_start, hold_end) -> float:
    """Typical spacing of the frames outside [hold_start, hold_end] (the moves)."""
    t = np.arange(start, end + 1e-9, 1 / FPS)
    spacing = np.linalg.norm(np.diff(at(t), axis=0), axis=1)
    mid = 0.5 * (t[:-1] + t[1:])
    return typical(spacing[(mid < hold_start) | (mid > hold_end)])


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_hold_weight_2_lengthens_the_shot_and_keeps_the_moves(seed):
    traj, result, extremes, hold = pause_and_hold(0.5, seed)
    before = move_spacing(result.retimed_at, 0, traj.end, hold.start, hold.end)
    edits = TimingEdits(weights=((hold.source, 2.0),))
    timed, holds = timed_result(result, edits, extremes=extremes, fps=FPS)
    assert timed.end >= traj.end + 0.3  # the shot grows by the added time …
    assert timed.end == pytest.approx(traj.end + hold.length, abs=1 / FPS)
    held = next(h for h in holds if h.source == hold.source)
    assert held.length == pytest.approx(2 * hold.length, abs=1 / FPS)
    after = move_spacing(timed.at, 0, timed.end, held.start, held.end)
    assert after == pytest.approx(before, rel=0.1)  # … and the moves keep their spacing
    assert timed.motion.t[-1] == timed.end  # the result carries its own end
    assert np.all(np.diff(timed.source_t) >= 0)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_hold_weight_0_removes_the_hold_without_a_hitch_or_a_hold_elsewhere(seed):
    traj, result, extremes, hold = pause_and_hold(0.5, seed)
    timed, holds = timed_result(
        result, TimingEdits(weights=((hold.source, 0.0),)), extremes=extremes, fps=FPS
    )
    assert timed.end < traj.end - 0.3  # the shot shrinks by the hold
    assert hold.source not in [h.source for h in holds if h.length > 0]
    for spacing in charts(timed.at, 0, timed.end):
        inner = [r for r in hold_runs(spacing, 0.02) if r[0] > 0 and r[1] < len(spacing)]
        assert not inner, (spacing, inner)  # no hold anywhere but (perhaps) the very ends
        # no hitch: between its two moves the motion never slows below a third of their pace
        moving = spacing > 0.02 * typical(spacing)
        first, last = np.flatnonzero(moving)[[0, -1]]
        middle = spacing[first + 4 : last - 3]
        assert middle.min() >= 0.3 * typical(spacing), spacing
        assert pop_ratio(spacing) <= 2.0


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_hold_weight_below_1_shortens_the_hold_in_proportion(seed):
    """Weight 0.9 left 5 of a hold's 15 frames (a harmonic blend of its length and the pass's):
    a weight w below 1 keeps about w of the hold, through 1 without a jump, no move popping."""
    _traj, result, extremes, hold = pause_and_hold(0.5, seed)
    frames = {}
    for weight in (0.25, 0.5, 0.75, 0.9, 1.0):
        edits = TimingEdits(weights=((hold.source, weight),))
        timed, holds = timed_result(result, edits, extremes=extremes, fps=FPS)
        held = [h for h in holds if h.source == hold.source and h.length > 0]
        frames[weight] = round(held[0].length * FPS) if held else 0
        for spacing in charts(timed.at, 0, timed.end):
            assert pop_ratio(spacing) <= 2.0, (weight, spacing)
    full = frames[1.0]
    assert full >= 8, frames
    for weight in (0.5, 0.75, 0.9):
        assert frames[weight] == pytest.approx(weight * full, abs=0.15 * full + 1), frames
    assert list(frames.values()) == sorted(frames.values())


def test_keep_duration_redistributes_without_pops():
    traj, result, extremes, hold = pause_and_hold(0.5, 0)
    for weight in (0.0, 2.0, 3.0):
        edits = TimingEdits(weights=((hold.source, weight),), keep_duration=True)
        timed, _ = timed_result(result, edits, extremes=extremes, fps=FPS)
        assert timed.end == pytest.approx(traj.end)
        for spacing in charts(timed.at, 0, timed.end):
            assert pop_ratio(spacing) <= 2.0, (weight, spacing)


def test_inserted_hold_lengthens_the_shot_by_its_frames():
    traj, result, extremes, _ = pause_and_hold(0.5, 0)
    edits = TimingEdits(inserted=((0.3, 12),))
    timed, holds = timed_result(result, edits, extremes=extremes, fps=FPS)
    assert timed.end == pytest.approx(traj.end + 11 / FPS, abs=1e-6)
    held = next(h for h in holds if h.source == 0.3)
    frames = np.arange(0.0, timed.end + 1e-9, 1 / FPS)
    at_pose = np.all(np.abs(traj.at(timed.warp(frames)) - traj.at([0.3])[0]) < 1e-9, axis=1)
    assert at_pose.sum() == 12 and held.length == pytest.approx(11 / FPS)


@settings(max_examples=20, deadline=None, derandomize=True)
@given(
    weight=st.floats(0.0, 3.0),
    frames=st.integers(1, 40),
    seed=st.integers(0, 10_000),
    keep=st.booleans(),
)
def test_any_timing_edit_keeps_the_path_the_ends_and_time_monotone(weight, frames, seed, keep):
    traj, result, extremes, hold = pause_and_hold(0.5, seed % 5)
    edits = TimingEdits(
        weights=((hold.source, weight),), inserted=((0.2, frames),), keep_duration=keep
    )
    out = apply_timing(traj, result.grid_t, result.grid_warp, edits, extremes=extremes)
    assert np.all(np.diff(out.grid_t) > 0) and np.all(np.diff(out.warp) >= 0)
    assert out.warp[0] == traj.start and out.warp[-1] == traj.end
    if keep:
        assert out.end == pytest.approx(traj.end)
    poses = traj.at(out.at(np.linspace(0, out.end, 600)))
    assert distance_to_polyline(poses, traj.points).max() <= 1e-6


# -- 6. edits a file or a script can name --------------------------------------------------------


def test_a_weight_names_its_hold_by_any_time_inside_it_or_its_extreme_nearby():
    traj, result, extremes, hold = pause_and_hold(0.5, 0)
    shown = result.warp([hold.start, hold.end])
    baseline = apply_timing(
        traj,
        result.grid_t,
        result.grid_warp,
        TimingEdits(weights=((hold.source, 2.0),)),
        extremes=extremes,
    )
    for source in (*np.linspace(shown[0], shown[1], 5), hold.source + 0.9 * NAME_TOLERANCE):
        edits = TimingEdits(weights=((float(source), 2.0),))
        check_edits(traj, result.grid_t, result.grid_warp, edits, extremes=extremes)
        out = apply_timing(traj, result.grid_t, result.grid_warp, edits, extremes=extremes)
        assert out.end == pytest.approx(baseline.end)
    far = float(np.mean(extremes[:2]))  # between the start and the first extreme: no hold
    with pytest.raises(HoldframeError, match=r"^timing\.weights\[1\]: .* names no hold") as e:
        edits = TimingEdits(weights=((hold.source, 2.0), (far, 2.0)))
        check_edits(traj, result.grid_t, result.grid_warp, edits, extremes=extremes)
    assert "\n" not in str(e.value)


@pytest.mark.parametrize(
    ("edits", "message"),
    [
        (TimingEdits(inserted=((99.0, 3),)), r"^timing\.inserted\[0\]: 99 s is outside"),
        (TimingEdits(pins=((99.0, 0.5),)), r"^timing\.pins\[0\]: output time 99 s"),
        (TimingEdits(pins=((0.5, -3.0),)), r"^timing\.pins\[0\]: original time -3 s"),
        (
            TimingEdits(pins=((0.5, 0.61), (0.6, 0.3))),
            r"^timing\.pins\[1\]: at output time 0\.6 s it shows original time 0\.3 s, earlier "
            r"than timing\.pins\[0\] shows at 0\.5 s \(0\.61 s\): time would run backwards$",
        ),
    ],
)
def test_edits_that_name_nothing_are_one_line_errors(edits, message):
    traj, result, extremes, _ = pause_and_hold(0.5, 0)
    with pytest.raises(HoldframeError, match=message):
        check_edits(traj, result.grid_t, result.grid_warp, edits, extremes=extremes)


def test_holds_report_lists_extremes_and_holds_a_pipeline_can_weight():
    _, result, extremes, hold = pause_and_hold(0.5, 0)
    report = holds_report(result, extremes=extremes, fps=FPS)
    assert [r["start"] for r in report] == sorted(r["start"] for r in report)
    assert {r["kind"] for r in report} <= {"hold", "extreme"}
    pause = next(r for r in report if r["kind"] == "hold" and r["source"] == hold.source)
    assert pause["frames"] >= round(0.5 * FPS) and pause["weight"] == 1.0
    assert pause["source_start"] <= hold.source <= pause["source_end"]
    # naming it by its report's times weights it
    edits = TimingEdits(weights=((pause["source_start"] + 0.01, 2.0),))
    again = holds_report(result, extremes=extremes, edits=edits, fps=FPS)
    doubled = next(r for r in again if r["source"] == hold.source)
    assert doubled["weight"] == 2.0
    assert doubled["frames"] >= 2 * pause["frames"] - 2
    assert all(r["kind"] == "extreme" or r["frames"] >= 1 for r in report)


# -- pins ------------------------------------------------------------------------------------------


def test_twenty_thousand_pins_resolve_with_a_bisection_each(monkeypatch):
    import holdframe.core.timing as timing

    calls = {"n": 0}
    real_left, real_right = timing.bisect.bisect_left, timing.bisect.bisect_right

    class Counting:
        @staticmethod
        def bisect_left(*args, **kwargs):
            calls["n"] += 1
            return real_left(*args, **kwargs)

        @staticmethod
        def bisect_right(*args, **kwargs):
            calls["n"] += 1
            return real_right(*args, **kwargs)

    monkeypatch.setattr(timing, "bisect", Counting)
    rng = np.random.default_rng(5)
    n = 20_000
    xs = rng.uniform(0.0, 10.0, n).tolist()
    ys = (np.array(xs) + rng.normal(0, 0.2, n)).tolist()  # many contradict each other
    knots_x, knots_y = resolve_pins(xs, ys, 0.0, 10.0, 1e-9)
    assert calls["n"] == 4 * n  # four bisections a pin: O(n log n) in all
    assert knots_x[0] == 0.0 and knots_x[-1] == 10.0
    assert np.all(np.diff(knots_x) > 0) and np.all(np.diff(knots_y) >= 0)
    # the last pin always stands
    assert (xs[-1], min(max(ys[-1], 0.0), 10.0)) in zip(knots_x, knots_y, strict=True)


def test_many_pins_apply_to_a_motion_and_keep_its_promises():
    traj = hm.curved_stroke(count=4, seed=2)
    result = retime(traj)
    rng = np.random.default_rng(1)
    out_t = np.sort(rng.uniform(traj.start, traj.end, 2_000))
    sources = np.sort(rng.uniform(0, traj.end, 2_000))
    pins = tuple(zip(out_t.tolist(), sources.tolist(), strict=True))
    out = apply_timing(
        traj, result.grid_t, result.grid_warp, TimingEdits(pins=pins), extremes=extreme_times(traj)
    )
    assert np.all(np.diff(out.warp) >= 0)
    assert out.warp[0] == traj.start and out.warp[-1] == traj.end
    # with pins that agree with each other, every one is met
    np.testing.assert_allclose(out.at(out_t[::97]), np.array(pins)[::97, 1], atol=1e-6)


def test_a_pin_on_the_part_of_the_shot_a_heavier_hold_added_is_accepted():
    """Pins are made on the shot the other edits give: the editor saved a pin at 3.25 s of a
    shot a weight had lengthened to 3.6 s, and `holdframe retime` refused the file (it checked
    the pin against the 2.1 s the shot lasted before)."""
    from dataclasses import replace

    from holdframe.resources import asset
    from holdframe.scene.file import read_scene
    from holdframe.scene.pipeline import evaluate

    track = read_scene(asset("examples/stroke.json")).scene.tracks[0]
    plain = evaluate(track)
    hold = max(plain.holds, key=lambda h: h.length)
    heavier = replace(track, timing=TimingEdits(weights=((hold.source, 3.0),)))
    longer = evaluate(heavier).result.motion.end
    assert longer > plain.result.motion.end + 0.3
    out_t = plain.result.motion.end + 0.2  # past the old end, inside the new one
    source = float(evaluate(heavier).result.warp([out_t])[0])
    pinned = replace(heavier, timing=replace(heavier.timing, pins=((out_t, source - 0.05),)))
    result = evaluate(pinned, strict=True).result
    assert float(result.warp([out_t])[0]) == pytest.approx(source - 0.05, abs=1e-6)
    past = replace(heavier, timing=replace(heavier.timing, pins=((longer + 1.0, source),)))
    with pytest.raises(HoldframeError, match=r"^timing\.pins\[0\]: output time .* outside"):
        evaluate(past, strict=True)
