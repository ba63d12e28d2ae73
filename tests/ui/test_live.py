"""Live at every size: cached kernels, figures and comparisons off the GUI thread."""

from __future__ import annotations

import threading

import numpy as np
import pytest

from holdframe.core.methods import METHODS, compare
from holdframe.resources import asset
from holdframe.sources.bvh import load_bvh
from holdframe.ui.document import Motion
from holdframe.ui.panel import STALE_FIGURE_COLOUR
from tests.ui.settle import deliver_events, settle

WALK = asset("examples/mocap/cmu_131_01_start_walk_stop.bvh")


@pytest.fixture(scope="module")
def long_capture() -> Motion:
    """The CMU walk played forwards and backwards: 3,000 frames of 31 joints at 120 Hz."""
    walk = load_bvh(WALK)
    frames = np.concatenate([walk.frames, walk.frames[::-1]] * 2)[:3000]
    return Motion.from_bvh(walk.with_frames(frames))


def test_capture_figures_follow_off_the_gui_thread_and_match_the_core(window, qtbot, long_capture):
    doc = window.doc
    doc.set_motion(long_capture, "capture")
    doc.wait_for_figures()
    before, shown = doc.figures, window.panel.figures.html()
    window.panel.sigma_s.spin.setValue(210)
    # right after the change the last result's figures stay while the new are measured …
    assert not doc.figures_current and doc.figures is before
    assert window.panel.figures.html() == shown  # the change lays out no text
    # … turning grey a moment later …
    qtbot.waitUntil(lambda: STALE_FIGURE_COLOUR in window.panel.figures.html(), timeout=30_000)
    # … and arrives a moment later, equal to the core's measurement
    qtbot.waitUntil(lambda: doc.figures_current, timeout=30_000)
    assert STALE_FIGURE_COLOUR not in window.panel.figures.html()
    expected = compare(doc.original, doc.settings)["animation-bilateral"][1]
    assert doc.figures.share_near_extremes_after == pytest.approx(
        expected.share_near_extremes_after
    )
    assert doc.figures.peak_speed_after == pytest.approx(expected.peak_speed_after)
    assert f"{100 * expected.share_near_extremes_after:.0f}%" in window.panel.figures.text()


def test_a_change_is_redrawn_before_its_figures_are_measured(window, qtbot):
    window.open_example("stroke")
    doc = window.doc
    doc.wait_for_figures()
    measured = []
    doc.figuresChanged.connect(lambda: measured.append(doc.figures))
    for value in (165, 185, 205, 225):  # a drag: four steps within one frame
        window.panel.sigma_s.spin.setValue(value)
        # the plots already show the new result; its figures are not measured in the change
        np.testing.assert_allclose(window.panel.curve_data()["warp"][1], doc.result.grid_warp)
        assert not doc.figures_current
    qtbot.waitUntil(lambda: doc.figures_current, timeout=30_000)
    assert len(measured) == 1  # the drag's steps were measured once, the last one's
    expected = compare(doc.original, doc.settings)["animation-bilateral"][1]
    assert doc.figures.share_near_extremes_after == pytest.approx(
        expected.share_near_extremes_after
    )
    assert doc.figures.peak_speed_after == pytest.approx(expected.peak_speed_after)
    assert f"{expected.peak_speed_after:,.0f}" in window.panel.figures.text()


def test_a_superseded_figure_measurement_never_shows(window, qtbot, long_capture):
    doc = window.doc
    doc.set_motion(long_capture, "capture")
    doc.wait_for_figures()
    window.panel.sigma_s.spin.setValue(300)
    doc.complete_figures()  # a measurement starts for σs = 300 ms …
    window.panel.sigma_s.spin.setValue(120)  # … and is superseded at once
    shown = []
    doc.figuresChanged.connect(lambda: shown.append(doc.result.params["sigma_s"]))
    doc.wait_for_figures()
    assert shown == [pytest.approx(0.12)]


def test_compare_window_runs_off_the_gui_thread_and_fills_in_incrementally(
    window, qtbot, long_capture
):
    doc = window.doc
    doc.set_motion(long_capture, "capture")
    window.show_compare()
    compare_window = window.compare_window
    # the methods are still running: the window is up with the original row and placeholders
    assert compare_window.busy
    table = compare_window.figures_table()
    assert table[0][0] == "Original motion"
    assert any("…" in row for row in table[1:])
    seen = []
    compare_window.job._progress.connect(lambda _serial, summary: seen.append(summary.name))
    compare_window.wait_until_done()
    assert seen == list(METHODS)  # one row at a time
    report = compare(doc.original, doc.settings)
    table = compare_window.figures_table()
    for row, (name, (_, figures)) in zip(table[1:], report.items(), strict=True):
        assert row[0] == METHODS[name].label
        assert row[2] == f"{100 * figures.share_near_extremes_after:.0f}%", name


def test_compare_window_measures_each_method_in_a_worker_process(window, qtbot, monkeypatch):
    """In a thread of the editor, comparing took the GUI thread's GIL for seconds on a capture."""
    from holdframe.ui import dialogs

    sent, real = [], dialogs.run_in_worker

    def spy(fn, *args, **kwargs):
        sent.append((fn, args[1] if len(args) > 1 else None))
        return real(fn, *args, **kwargs)

    monkeypatch.setattr(dialogs, "run_in_worker", spy)
    window.open_example("wave")
    window.show_compare()
    window.compare_window.wait_until_done()
    assert [name for fn, name in sent if fn is dialogs.compared_summary] == list(METHODS)
    assert dialogs.compared_summary.__module__ == "holdframe.scene.pipeline"  # picklable by name
    window.compare_window.close()


def test_a_capture_comparison_hands_back_only_what_it_shows(
    window, qtbot, monkeypatch, long_capture
):
    """A capture's whole result is tens of MB: unpickling it held the GUI process's GIL."""
    import pickle

    from holdframe.ui import dialogs

    returned, real = [], dialogs.run_in_worker

    def spy(fn, *args, **kwargs):
        value = real(fn, *args, **kwargs)
        returned.append(len(pickle.dumps(value, protocol=pickle.HIGHEST_PROTOCOL)))
        return value

    monkeypatch.setattr(dialogs, "run_in_worker", spy)
    window.doc.set_motion(long_capture, "capture")
    window.show_compare()
    window.compare_window.wait_until_done()
    capture = len(pickle.dumps(long_capture.trajectory, protocol=pickle.HIGHEST_PROTOCOL))
    assert len(returned) >= len(METHODS)
    assert max(returned) < capture / 20  # one plotted column and the figures
    shown = window.compare_window.report["animation-bilateral"]
    column = window.doc.spec.value_column(window.doc.original)
    np.testing.assert_array_equal(shown.columns[column], window.doc.result.motion.column(column))
    window.compare_window.close()


def test_compare_window_measures_the_track_s_own_method_with_its_timing_edits(
    window, qtbot, tmp_path
):
    """With a hold weighted, the filter's row left the edits out: it read other figures than
    the panel below it and `holdframe compare` of the saved file."""
    import json

    from holdframe.cli import main

    window.open_example("stroke")
    doc = window.doc
    hold = next(h for h in doc.holds if h.length > 0 and h.start > 0)
    doc.set_hold_weight(hold.source, 2.5)
    assert not doc.timing.empty
    window.show_compare()
    compare_window = window.compare_window
    compare_window.wait_until_done()
    row = compare_window.figures_table()[list(METHODS).index(doc.track.method) + 1]
    path = tmp_path / "weighted.json"
    assert window.save_to(path)
    report = tmp_path / "report.json"
    assert main(["compare", str(path), "-o", str(report)]) == 0
    cli = json.loads(report.read_text())["methods"][doc.track.method]["figures"]
    assert row[2] == f"{100 * cli['share_near_extremes_after']:.0f}%"
    doc.wait_for_figures()  # (the panel's are measured off the GUI thread too)
    assert row[2] == f"{100 * doc.figures.share_near_extremes_after:.0f}%"  # as the panel's
    compare_window.close()


def test_compare_window_keeps_only_the_newest_settings(window, qtbot):
    window.open_example("wave")
    window.show_compare()
    compare_window = window.compare_window
    for amount in (1.5, 2.0, 2.5, 3.0):
        window.doc.set_method_params("cartoon", "amount", amount=amount)
        compare_window.refresh()
    compare_window.wait_until_done()
    assert compare_window.report["cartoon"].params["amount"] == 3.0
    expected = compare(window.doc.original, window.doc.settings)["cartoon"][1]
    row = compare_window.figures_table()[list(METHODS).index("cartoon") + 1]
    assert row[1] == f"{expected.path_deviation:,.2f} px"
    compare_window.close()


def _shown_y(panel, row: int) -> tuple[float, float]:
    y0, y1 = panel._row_plots[row].viewRange()[1]
    return y0, y1


def test_a_control_change_refits_only_the_ranges_that_changed(window, qtbot, monkeypatch):
    """Setting a range re-lays out the linked plots: skipped when it would not change."""
    import pyqtgraph as pg

    window.open_example("wave")
    panel = window.panel
    panel.sigma_s.spin.setValue(150)
    calls = []
    real = pg.ViewBox.setRange

    def spy(vb, *args, **kwargs):
        calls.append(vb)
        return real(vb, *args, **kwargs)

    monkeypatch.setattr(pg.ViewBox, "setRange", spy)
    panel.sigma_s.spin.setValue(190)
    # the coordinates of a retiming stay within the original's: their rows keep their range
    coordinate_views = [plot.getViewBox() for plot in panel._row_plots[:-1]]
    assert not any(vb in calls for vb in coordinate_views)
    # every row still shows all of both of its curves, the speed row the new result's peak too
    data = panel.curve_data()
    for row in range(len(panel._row_plots)):
        lo, hi = _shown_y(panel, row)
        for name in (f"original {row}", f"retimed {row}"):
            values = data[name][1]
            assert lo < values.min() and values.max() < hi, name
    # a range the user moved is fitted again by the next change
    panel._row_plots[0].setYRange(-5000.0, -4000.0, padding=0)
    panel.sigma_s.spin.setValue(150)
    lo, hi = _shown_y(panel, 0)
    assert lo < data["original 0"][1].min() and data["original 0"][1].max() < hi


def test_a_value_range_is_kept_while_the_data_fit_it_and_grows_with_room():
    from holdframe.ui.panel import GROWN_MARGIN, RANGE_MARGIN, stable_range

    fresh = stable_range(None, 0.0, 100.0)
    assert fresh == pytest.approx((-100 * RANGE_MARGIN, 100 + 100 * RANGE_MARGIN))
    assert stable_range(fresh, 0.0, 90.0) == fresh  # inside and filling it: kept
    grown = stable_range(fresh, 0.0, 120.0)  # outgrown: refitted with room to grow on
    assert grown == pytest.approx((-120 * GROWN_MARGIN, 120 + 120 * GROWN_MARGIN))
    assert stable_range(grown, 0.0, 125.0) == grown
    shrunk = stable_range(grown, 0.0, 40.0)  # fills less than MIN_RANGE_FILL: refitted tight
    assert shrunk == pytest.approx((-40 * RANGE_MARGIN, 40 + 40 * RANGE_MARGIN))
    assert stable_range(None, 5.0, 5.0) == pytest.approx(
        (4.0 - 2 * RANGE_MARGIN, 6.0 + 2 * RANGE_MARGIN)
    )


def test_a_sigma_s_drag_back_and_forth_sets_no_range_after_the_first_steps(
    window, qtbot, monkeypatch
):
    """Every range change re-rendered the linked rows' axes (≈ 6 ms a σs step)."""
    import pyqtgraph as pg

    window.open_example("stroke")
    panel = window.panel
    for value in (120, 300, 120):  # the range settles to what the drag covers
        panel.sigma_s.spin.setValue(value)
    calls = []
    real = pg.ViewBox.setRange
    monkeypatch.setattr(
        pg.ViewBox, "setRange", lambda vb, *a, **k: calls.append(vb) or real(vb, *a, **k)
    )
    for value in (150, 200, 250, 300, 250, 200, 150, 120):
        panel.sigma_s.spin.setValue(value)
    assert calls == []
    data = panel.curve_data()  # and the speed row still shows the whole of both curves
    lo, hi = _shown_y(panel, len(panel._row_plots) - 1)
    speeds = len(panel._row_plots) - 1
    for name in (f"original {speeds}", f"retimed {speeds}"):
        assert lo < data[name][1].min() and data[name][1].max() < hi


def test_a_control_change_paints_the_canvas_once(window, qtbot):
    window.open_example("wave")
    settle(window.doc)
    canvas = window.canvas
    before = canvas.paint_count
    window.panel.sigma_s.spin.setValue(230)
    settle(window.doc)  # the change, its figures and every paint they asked for
    assert canvas.paint_count == before + 1


def test_peak_decimation_keeps_every_runs_extremes_in_time_order():
    from holdframe.ui.panel import peak_decimated

    rng = np.random.default_rng(3)
    x = np.cumsum(rng.uniform(0.001, 0.01, 20_003))
    y = np.cumsum(rng.normal(size=x.size))
    y[12_345] = 1e6  # a one-sample spike survives
    dx, dy = peak_decimated(x, y, 500)
    assert len(dx) <= 2 * 500 + 4 and np.all(np.diff(dx) > 0)
    assert dy.max() == 1e6 and dy.min() == y.min()
    assert (dx[0], dx[-1]) == (x[0], x[-1])
    assert set(dx) <= set(x)  # real samples, not made-up points
    short = np.arange(10.0)
    np.testing.assert_array_equal(peak_decimated(short, short, 500)[0], short)  # short: whole


def test_a_long_result_is_plotted_decimated_but_read_back_whole(window, qtbot):
    from holdframe.core.trajectory import Trajectory
    from holdframe.motion import Motion

    t = np.arange(20_000) / 120.0
    points = np.c_[400 + 300 * np.sin(t), 300 + 200 * np.cos(3 * t)]
    window.doc.set_motion(Motion(Trajectory(t, points)), "long")
    panel = window.panel
    right = panel._rows[0][1]
    shown_x, shown_y = right.getData()
    assert len(shown_x) < 5_000  # what pyqtgraph copies and measures on every change
    whole_x, whole_y = panel.curve_data()["retimed 0"]
    assert len(whole_x) == 20_000
    np.testing.assert_array_equal(whole_y, window.doc.result.motion.column(0))
    assert shown_y.max() == whole_y.max() and shown_y.min() == whole_y.min()
    # what is drawn runs to both ends (pyqtgraph's own downsampling dropped the tail)
    speed_x, _ = panel._rows[-1][1].getData()
    whole_speed_x, _ = panel.curve_data()[f"retimed {len(panel._rows) - 1}"]
    assert (speed_x[0], speed_x[-1]) == (whole_speed_x[0], whole_speed_x[-1])


def test_a_wider_plot_is_handed_more_of_a_long_curve(window, qtbot):
    from holdframe.core.trajectory import Trajectory
    from holdframe.motion import Motion

    t = np.arange(20_000) / 120.0
    window.doc.set_motion(Motion(Trajectory(t, np.c_[400 + 300 * np.sin(t), 300 + t])), "long")
    panel = window.panel
    right = panel._rows[0][1]
    view = right.getViewBox()
    narrow = len(right.getData()[0])
    assert narrow <= 2 * view.width() + 4  # about two samples a pixel: least and greatest
    window.resize(window.width() + 600, window.height())
    qtbot.waitUntil(lambda: view.width() > 0 and len(right.getData()[0]) > narrow, timeout=30_000)
    assert len(right.getData()[0]) <= 2 * view.width() + 4


def test_path_decimation_keeps_the_path_and_its_ends():
    from holdframe.ui.panel import path_decimated

    u = np.linspace(0, 2 * np.pi, 20_000)
    x, y = 400 + 300 * np.cos(3 * u), 300 + 200 * np.sin(2 * u)
    x[5_000:6_000], y[5_000:6_000] = x[5_000], y[5_000]  # a rest: many samples, one place
    dx, dy = path_decimated(x, y, 1_200)
    assert len(dx) <= 4 * 1_200 + 1 and (dx[0], dy[0], dx[-1], dy[-1]) == (x[0], y[0], x[-1], y[-1])
    # every original sample lies within a hair of the decimated polyline's vertices
    extent = np.hypot(np.ptp(x), np.ptp(y))
    sx, sy = x[::50, None], y[::50, None]
    nearest = np.min(np.hypot(sx - dx[None, :], sy - dy[None, :]), axis=1)
    length = np.sum(np.hypot(np.diff(x), np.diff(y)))
    assert nearest.max() < 2 * max(extent / 1_200, length / 4_800)


def layout_requests(qtbot, widget, texts) -> int:
    """Layout requests that reach ``widget``'s parent while it is given each of ``texts``."""
    from PySide6.QtCore import QEvent, QObject
    from PySide6.QtWidgets import QApplication

    requests = []

    class Spy(QObject):
        def eventFilter(self, obj, event):
            if event.type() == QEvent.Type.LayoutRequest and obj is widget.parentWidget():
                requests.append(obj)
            return False

    spy = Spy()
    QApplication.instance().installEventFilter(spy)
    for text in texts:
        widget.setText(text)
        deliver_events()
    QApplication.instance().removeEventFilter(spy)
    return len(requests)


def test_new_figures_lay_out_nothing_again(window, qtbot):
    """The figures label re-laid out the panel on every σs step: its size followed its text."""
    window.open_example("stroke")
    settle(window.doc)
    figures = window.panel.figures
    figures.setText(figures._html + " ")  # sized to its lines once
    deliver_events()
    # what a σs drag does to it, step by step: new figures, as many lines
    steps = [figures._html.replace("Duration", "Duration" + " " * n) for n in range(1, 5)]
    assert layout_requests(qtbot, figures, steps) == 0
    assert "Time near extreme poses" in figures.text()


def test_the_figures_grow_to_show_every_line(window, qtbot):
    window.open_example("stroke")
    figures = window.panel.figures
    short = figures.height()
    window.doc.set_method("cartoon")  # adds the distance-from-the-path line
    window.doc.wait_for_figures()
    qtbot.waitUntil(lambda: "Largest distance from the path" in figures.text(), timeout=30_000)
    assert figures.height() > short
    assert figures.height() >= figures.document().size().height()


def test_a_new_hold_length_lays_out_nothing_again(window, qtbot):
    """The hold's length was a label whose size followed its text: each σs step that changed
    it re-laid out the whole main window."""
    window.open_example("wave")
    settle(window.doc)
    steps = [f"{n} frames (0.{n}2 s at 24 fps)" for n in (3, 12, 140, 7)]
    assert layout_requests(qtbot, window.timing_panel.length, steps) == 0


def test_a_sigma_s_drag_upwards_finds_the_distances_computed_ahead(
    window, qtbot, long_capture, monkeypatch
):
    from holdframe.core import pair_cache

    doc = window.doc
    doc.set_motion(long_capture, "capture")
    qtbot.waitUntil(lambda: not doc.prepare_job.busy, timeout=20_000)
    computed = []
    real = pair_cache.offset_squared_distances

    def counted(*args, **kwargs):
        if threading.current_thread() is threading.main_thread():  # not the preparing ahead
            computed.append(1)
        return real(*args, **kwargs)

    monkeypatch.setattr(pair_cache, "offset_squared_distances", counted)
    start = doc.params.sigma_s
    for step in range(1, 6):  # up to twice the reach the capture opened with
        window.panel.sigma_s.spin.setValue(1000 * start * (1 + step / 5))
        assert computed == []  # no offset computed in a change on the GUI thread
    assert doc.params.sigma_s == pytest.approx(2 * start)


def test_a_slider_drag_applies_the_newest_position_once_per_pass_of_the_event_loop(window, qtbot):
    from PySide6.QtCore import QPoint, QPointF, Qt
    from PySide6.QtGui import QMouseEvent
    from PySide6.QtWidgets import QApplication, QStyle, QStyleOptionSlider

    window.open_example("stroke")
    doc = window.doc
    slider = window.panel.sigma_s.slider
    option = QStyleOptionSlider()
    slider.initStyleOption(option)
    handle = slider.style().subControlRect(
        QStyle.ComplexControl.CC_Slider, option, QStyle.SubControl.SC_SliderHandle, slider
    )
    refilters = []
    doc.resultChanged.connect(lambda: refilters.append(doc.params.sigma_s))

    def send(kind, x: int, buttons) -> None:
        at = QPointF(QPoint(x, handle.center().y()))
        event = QMouseEvent(
            kind, at, slider.mapToGlobal(at), Qt.MouseButton.LeftButton, buttons,
            Qt.KeyboardModifier.NoModifier,
        )  # fmt: skip
        QApplication.sendEvent(slider, event)

    x = handle.center().x()
    send(QMouseEvent.Type.MouseButtonPress, x, Qt.MouseButton.LeftButton)
    for dx in (10, 20, 30, 40, 50):  # five moves queued before the editor gets to run
        send(QMouseEvent.Type.MouseMove, x + dx, Qt.MouseButton.LeftButton)
    assert refilters == []
    shown = window.panel.sigma_s.value()  # the spin box follows the hand at once
    assert shown > 1000 * doc.params.sigma_s
    qtbot.waitUntil(lambda: len(refilters) == 1, timeout=30_000)
    assert refilters == [pytest.approx(shown / 1000)]  # the newest one, once
    send(QMouseEvent.Type.MouseMove, x + 60, Qt.MouseButton.LeftButton)
    send(QMouseEvent.Type.MouseButtonRelease, x + 60, Qt.MouseButton.NoButton)
    # released before the event loop ran: the last position is applied on release
    assert len(refilters) == 2
    assert doc.params.sigma_s == pytest.approx(window.panel.sigma_s.value() / 1000)
    assert doc.params.sigma_s > refilters[0]


def test_result_ticks_point_across_the_path_from_directions_found_once_per_motion(
    window, qtbot, monkeypatch
):
    from holdframe.ui import canvas as canvas_module

    window.open_example("stroke")
    canvas, doc = window.canvas, window.doc
    looked = []
    real = canvas_module.path_directions

    def counted(pose_at, times):
        looked.append(len(times))
        return real(pose_at, times)

    monkeypatch.setattr(canvas_module, "path_directions", counted)
    for value in (170, 230):
        window.panel.sigma_s.spin.setValue(value)
        canvas.repaint()
    samples = len(doc.original)
    assert looked.count(samples) <= 1  # the original's own directions, once
    assert sum(n for n in looked if n != samples) < len(doc.chart_times())  # cusps only
    source = doc.result.warp(doc.chart_times())
    poses, kept = canvas._on_original(source)
    np.testing.assert_array_equal(poses, doc.original.at(source)[:, :2])  # Trajectory.at's own
    direct = real(doc.original.at, source)
    cosine = np.abs(np.sum(kept * direct, axis=1))
    np.testing.assert_allclose(np.linalg.norm(kept, axis=1), 1.0)
    # where a frame crawls (under 2 px a frame: the eases' last frames, the holds) the path's
    # direction is the hand's tremor (0.5 px), which the two sample at different places
    step = np.linalg.norm(np.diff(poses, axis=0), axis=1)
    moving = np.r_[step[0], np.minimum(step[:-1], step[1:]), step[-1]] >= 2.0
    assert np.median(cosine) > 0.999 and np.mean(cosine[moving] > 0.98) > 0.9


def test_the_result_ticks_are_painted_where_they_are_found(window, qtbot):
    window.open_example("stroke")
    canvas = window.canvas
    canvas.repaint()
    ticks = canvas._retimed_ticks
    assert ticks is not None and ticks.count == len(window.doc.chart_times())
    on = canvas.grab().toImage()
    canvas.set_view_option("show_retimed_ticks", False)
    off = canvas.grab().toImage()
    mids = 0.5 * (ticks.segments[:, :2] + ticks.segments[:, 2:])
    changed = [
        on.pixel(round(x), round(y)) != off.pixel(round(x), round(y))
        for x, y in mids
        if 0 <= x < canvas.width() and 0 <= y < canvas.height()
    ]
    assert len(changed) > 20 and np.mean(changed) > 0.9  # a few hide under a sprite or marker
