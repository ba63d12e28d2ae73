"""Nothing per change grows faster than the samples: hold markers, ticks, the timing chart."""

from __future__ import annotations

import itertools

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from holdframe.core.trajectory import Trajectory
from holdframe.scene.pipeline import evaluate
from holdframe.ui.document import LIVE_SAMPLES_MAX, Motion
from holdframe.ui.timing_overlay import MARKER_SIZE, MAX_STACK, stack_markers
from holdframe.ui.track_timeline import LABEL_PX


def _stack_reference(xs: list[float], ys: list[float]) -> list[float]:
    """The stacking rule, checked against every marker placed before: a marker moves up by
    2.5 marker sizes while it overlaps one (at most once per marker before it, at most
    `MAX_STACK` times)."""
    placed: list[tuple[float, float]] = []
    for x, y in zip(xs, ys, strict=True):
        for _ in range(min(len(placed), MAX_STACK)):
            if not any(
                abs(px - x) < 2 * MARKER_SIZE and abs(py - y) < 2 * MARKER_SIZE for px, py in placed
            ):
                break
            y -= 2.5 * MARKER_SIZE
        placed.append((x, y))
    return [y for _x, y in placed]


# places on a coarse lattice (many markers at one place, as holds at one pose) and off it
_coordinate = st.one_of(
    st.integers(0, 6).map(lambda i: 10.0 * i),
    st.floats(-100.0, 200.0, allow_nan=False),
)


@given(st.lists(st.tuples(_coordinate, _coordinate), max_size=60))
def test_markers_stack_as_the_rule_says(points):
    xs = [x for x, _y in points]
    ys = [y for _x, y in points]
    assert stack_markers(xs, ys) == _stack_reference(xs, ys)


def test_markers_at_one_place_stack_into_one_column():
    ys = stack_markers([50.0] * 400, [300.0] * 400)
    assert ys == _stack_reference([50.0] * 400, [300.0] * 400)
    column = 300.0 - 2.5 * MARKER_SIZE * np.arange(MAX_STACK + 1)
    assert ys[: MAX_STACK + 1] == column.tolist()  # each one above the last, up to the cap


def test_the_timelines_hold_spans_cover_every_hold_once():
    from holdframe.core.timing import Hold
    from holdframe.ui.track_timeline import hold_spans

    holds = [Hold(0.5, 0.0, 1.0), Hold(1.2, 1.001, 1.5), Hold(4.0, 4.0, 4.0), Hold(7.0, 6.0, 9.0)]
    to_x = lambda t: np.asarray(t) * 10.0  # noqa: E731  10 px a second
    spans = hold_spans(holds, 2.0, to_x)
    # the first two meet on screen (0.1 px apart): one span; the one with no rest is not drawn
    assert spans == [(20.0, 35.0), (80.0, 110.0)]
    for h in holds:
        if h.length > 0:
            x0, x1 = to_x(h.start + 2.0), to_x(h.end + 2.0)
            assert any(a <= x0 and x1 <= b for a, b in spans)


def test_ruler_labels_never_touch(window):
    timeline = window.track_timeline
    for seconds in (5, 60, 600):
        window.doc.set_motion(stroke_of(seconds), "long")
        step = timeline.label_step()
        start, _end = timeline.axis()
        assert timeline.x_of(start + step) - timeline.x_of(start) >= LABEL_PX
    # a track started 100,000 s late: labels past the hour steps, each clear of the next (at
    # 3,600 s steps they ran into one smear)
    window.doc.set_track_offset(window.doc.current_id, 100_000.0)
    labels = timeline.ruler_labels()
    metrics = timeline.fontMetrics()
    assert len(labels) >= 2
    for (x0, text), (x1, _) in itertools.pairwise(labels):
        assert x0 + metrics.horizontalAdvance(text) < x1


def test_a_change_past_the_live_samples_runs_off_the_gui_thread(window, qtbot):
    doc = window.doc
    doc.set_motion(stroke_of(LIVE_SAMPLES_MAX / 120 + 10), "long")
    doc.wait_for_figures()
    before = doc.result
    window.panel.sigma_s.spin.setValue(210)
    assert doc.filtering and doc.result is before  # the change returned at once
    qtbot.waitUntil(lambda: not doc.filtering, timeout=30_000)
    expected = evaluate(doc.track, doc.chart_fps)
    np.testing.assert_array_equal(doc.result.grid_warp, expected.result.grid_warp)
    assert doc.holds == expected.holds


def stroke_of(seconds: float) -> Motion:
    """A 120 Hz stroke of ``seconds`` along a slow spiral, resting now and then."""
    t = np.arange(0.0, seconds, 1 / 120)
    u = np.cumsum(np.where(np.sin(t * 2.1) > 0.6, 0.0, 1.0)) / 120
    return Motion(Trajectory(t, np.c_[480 + 200 * np.cos(u), 320 + 200 * np.sin(u)]))


@given(
    st.lists(st.tuples(st.floats(0.0, 2.0), st.floats(0.0, 1.0)), max_size=30),
    st.lists(st.floats(-1.0, 100.0), min_size=1, max_size=20),
)
def test_the_onion_skin_finds_a_frames_hold_by_binary_search(runs, times):
    from holdframe.core.timing import Hold
    from holdframe.ui.timing_overlay import _hold_at

    holds, clock = [], 0.0
    for gap, length in runs:  # in time order, apart or touching
        clock += gap
        holds.append(Hold(clock, clock, clock + length))
        clock += length
    starts = [h.start for h in holds]
    for t in times + [h.end for h in holds] + starts:
        expected = next(
            (i for i, h in enumerate(holds) if h.start - 1e-9 <= t <= h.end + 1e-9), None
        )
        assert _hold_at(holds, starts, t) == expected
