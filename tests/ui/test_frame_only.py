"""Per control change the GUI thread does only what the frame needs: figures off it and
coalesced, other tracks' drawing and the timeline's spans reused, a result computed off the GUI
thread landing with what its views draw."""

from __future__ import annotations

import itertools
import threading

import numpy as np
import pytest
from PySide6.QtGui import QImage

from holdframe.core.metrics import timing_figures
from holdframe.core.trajectory import Trajectory
from holdframe.scene.model import Scene, Track
from holdframe.scene.pipeline import evaluate
from holdframe.ui import document as document_module
from holdframe.ui.canvas import shown_ticks
from holdframe.ui.document import LIVE_SAMPLES_MAX, Motion, hold_table
from holdframe.ui.panel import reduced_curve
from holdframe.ui.timing_overlay import hold_markers
from holdframe.ui.track_timeline import TrackTimeline, hold_spans
from tests.ui.settle import deliver_events, settle
from tests.ui.test_live_scaling import stroke_of


def test_a_small_changes_figures_are_measured_off_the_gui_thread_and_the_latest_wins(
    window, qtbot, monkeypatch
):
    window.open_example("stroke")
    doc = window.doc
    settle(doc)
    threads: list[threading.Thread] = []
    real = document_module.timing_figures

    def spy(*args, **kwargs):  # a local function: run_in_worker runs it in its calling thread
        threads.append(threading.current_thread())
        return real(*args, **kwargs)

    monkeypatch.setattr(document_module, "timing_figures", spy)
    measured = doc.figure_measurements
    for value in (160, 200, 240, 280):  # a drag
        window.panel.sigma_s.spin.setValue(value)
        assert not doc.figures_current  # the change itself measured nothing
    settle(doc)
    assert threads and threading.main_thread() not in threads
    assert doc.figure_measurements == measured + 1  # one measurement landed: the last change's
    assert doc.figures_current and doc.result.params["sigma_s"] == pytest.approx(0.28)
    expected = timing_figures(doc.original, doc.result.motion, doc.result.source_t, on_path=True)
    assert doc.figures.peak_speed_after == pytest.approx(expected.peak_speed_after)
    assert doc.figures.share_near_extremes_after == pytest.approx(
        expected.share_near_extremes_after
    )


def _sigma_changes(window, view) -> None:
    """Three σs changes, each settled and ``view`` painted after it."""
    for value in (160, 200, 240):
        window.panel.sigma_s.spin.setValue(value)
        settle(window.doc)
        view.repaint()


def _scene_of(window, tracks: int = 4) -> None:
    t = np.arange(0.0, 4.0, 1 / 120)
    scene = Scene(
        tuple(
            Track(
                name=f"t{i}",
                motion=Motion(
                    Trajectory(
                        t, np.c_[100 + 150 * i + 60 * np.cos(t * (1 + i)), 300 + 80 * np.sin(t)]
                    )
                ),
            )
            for i in range(tracks)
        )
    )
    window.doc.replace_with(scene, None)
    window.doc.select_track(scene.tracks[1].id)
    settle(window.doc)


def test_other_tracks_sprites_are_drawn_once_while_only_the_current_track_changes(window, qtbot):
    _scene_of(window)
    doc, canvas = window.doc, window.canvas
    doc.set_playhead(doc.time_range()[0] + 1.0)
    for _ in range(2):  # a paint at the new playhead, and one more that keeps its drawing
        canvas.repaint()
    drawn = canvas.other_sprite_draws
    _sigma_changes(window, canvas)
    assert canvas.other_sprite_draws == drawn  # the current track's changes: reused
    other = doc.scene.tracks[0]
    doc.set_track_offset(other.id, 0.5)  # another track changed: drawn again
    settle(doc)
    canvas.repaint()
    assert canvas.other_sprite_draws == drawn + 1


def test_the_other_tracks_reused_drawing_is_what_drawing_afresh_paints(window, qtbot):
    _scene_of(window)
    doc, canvas = window.doc, window.canvas
    doc.set_playhead(doc.time_range()[0] + 1.5)
    canvas.repaint()
    fresh = canvas.grab().toImage()  # the playhead just moved: drawn straight on the canvas
    canvas.repaint()
    kept = canvas.grab().toImage()  # from the kept layer
    assert canvas._under is not None
    assert kept == fresh


def test_other_tracks_stamps_paint_what_drawing_them_paints(window, qtbot, monkeypatch):
    from holdframe.ui import canvas as canvas_module

    _scene_of(window)
    doc, canvas = window.doc, window.canvas
    doc.set_playhead(doc.time_range()[0] + 1.2)
    canvas.repaint()
    stamped = canvas.grab().toImage().convertToFormat(QImage.Format.Format_RGB32)
    assert canvas._other_stamps  # copied as stamps
    monkeypatch.setattr(canvas_module, "STAMP_OTHERS", False)
    canvas._under = None
    doc.set_playhead(doc.time_range()[0] + 1.2 + 1e-9)  # the same frame, drawn afresh
    canvas.repaint()
    drawn = canvas.grab().toImage().convertToFormat(QImage.Format.Format_RGB32)
    a = np.frombuffer(stamped.constBits(), np.uint8).astype(int)
    b = np.frombuffer(drawn.constBits(), np.uint8).astype(int)
    # a stamp is copied to whole pixels: edges at most half a pixel from where they were drawn
    assert np.mean(np.abs(a - b) > 40) < 0.003


def test_the_timelines_spans_are_found_once_per_scene_change_not_per_paint(window, qtbot):
    _scene_of(window, tracks=6)
    doc = window.doc
    timeline = window.findChild(TrackTimeline)
    found = doc.span_computations
    for _ in range(5):
        doc.time_range()
        for track in doc.tracks:
            doc.track_span(track)
        timeline.repaint()
    assert doc.span_computations == found
    window.panel.sigma_s.spin.setValue(230)
    settle(doc)
    spans = [doc.track_span(t) for t in doc.tracks]
    assert doc.span_computations == found + 1
    for track, span in zip(doc.tracks, spans, strict=True):  # and they are the tracks' own
        result = doc.track_result(track.id)
        traj = track.motion.trajectory
        assert span == (traj.start + track.offset, result.end + track.offset)


def test_hold_table_frames_are_those_the_document_counts(window):
    window.open_example("stroke")
    doc = window.doc
    settle(doc)
    table = hold_table(doc.holds, doc.original, doc._tolerance(), doc.chart_fps)
    assert table.holds
    assert list(table.frames) == [doc.hold_frames(h) for h in table.holds]


def test_a_result_from_off_the_gui_thread_lands_with_its_markers_and_ticks_made_there(
    window, qtbot
):
    doc, canvas = window.doc, window.canvas
    doc.set_motion(stroke_of(LIVE_SAMPLES_MAX / 120 + 10))
    settle(doc)
    canvas.repaint()
    window.panel.sigma_s.spin.setValue(230)
    assert doc.filtering
    qtbot.waitUntil(lambda: not doc.filtering, timeout=30_000)
    deliver_events()
    data = doc.view_data("canvas")
    assert data is not None  # made off the GUI thread, with the result
    canvas.repaint()
    assert canvas._markers is data[1]  # shown as made, not placed again here
    # and they are what the canvas would place and draw itself
    expected = evaluate(doc.track, doc.chart_fps)
    assert doc.holds == expected.holds
    own = hold_markers(canvas)
    assert [(m.at.x(), m.at.y(), m.frames) for m in own] == [
        (m.at.x(), m.at.y(), m.frames) for m in data[1]
    ]
    assert canvas._layers() is not None  # drawn from the images made with them
    # the plots' curves too: whole as the result's, reduced as the panel reduces them itself
    assert doc.view_data("panel") is not None
    panel = window.panel
    whole = panel.curve_data()
    np.testing.assert_array_equal(whole["retimed 0"][1], doc.result.motion.column(0))
    np.testing.assert_array_equal(whole["warp"][1], doc.result.grid_warp)
    right = panel._rows[0][1]
    shown_x, shown_y = right.getData()
    reduced_x, reduced_y = reduced_curve(*whole["retimed 0"], *panel._reduction(right))
    np.testing.assert_array_equal(shown_x, reduced_x)
    np.testing.assert_array_equal(shown_y, reduced_y)
    np.testing.assert_array_equal(shown_ticks(canvas._result_ticks()).segments, data[2].segments)
    layered = canvas.grab().toImage().convertToFormat(QImage.Format.Format_RGB32)
    doc._view_data = None  # drawn here instead
    canvas._markers = canvas._retimed_ticks = None
    canvas.repaint()
    drawn = canvas.grab().toImage().convertToFormat(QImage.Format.Format_RGB32)
    a = np.frombuffer(layered.constBits(), np.uint8).astype(int)
    b = np.frombuffer(drawn.constBits(), np.uint8).astype(int)
    # the same picture but where antialiased edges meet in another order
    assert np.mean(np.abs(a - b) > 40) < 0.002


def test_stamps_on_one_pixel_are_copied_once_and_every_pixel_keeps_one():
    from holdframe.ui.lines import distinct_pixels

    rng = np.random.default_rng(3)
    x = np.sort(rng.uniform(0, 50, 400))  # holds crowding a short stretch, in time order
    y = np.where(rng.random(400) < 0.5, 10.2, 20.7)
    kept_x, kept_y = distinct_pixels(x, y)
    assert len(kept_x) < len(x)
    # every pixel a stamp landed on still gets one, and none twice in a row
    assert {(round(a), round(b)) for a, b in zip(x, y, strict=True)} == {
        (round(a), round(b)) for a, b in zip(kept_x, kept_y, strict=True)
    }
    pixels = [(round(a), round(b)) for a, b in zip(kept_x, kept_y, strict=True)]
    assert all(p != q for p, q in itertools.pairwise(pixels))


def test_frames_of_a_playback_reuse_the_results_drawing(window, qtbot):
    """The canvas's result layers, the timeline's bars and ruler: made once, not per frame."""
    _scene_of(window)
    doc, canvas = window.doc, window.canvas
    timeline = window.findChild(TrackTimeline)
    start = doc.time_range()[0]
    for _ in range(2):  # a result's first paint draws straight, the second makes its layers
        canvas.repaint()
        timeline.repaint()
    builds, still = canvas.layer_builds, timeline.still_draws
    assert builds >= 1
    for i in range(1, 6):  # five frames of a playback
        doc.set_playhead(start + 0.1 * i)
        canvas.repaint()
        timeline.repaint()
    assert canvas.layer_builds == builds  # copied, not made again
    assert timeline.still_draws == still
    assert canvas._own_layers is not None and canvas._own_layers[0][0] is doc.result
    window.panel.sigma_s.spin.setValue(230)  # a new result: made again once painted twice
    settle(doc)
    for _ in range(3):
        canvas.repaint()
    assert canvas.layer_builds == builds + 1


def test_a_change_redraws_only_the_timelines_holds(window, qtbot):
    """A control change moves the current track's holds on the timeline; its ruler and bars
    are kept."""
    window.open_example("stroke")
    doc = window.doc
    settle(doc)
    timeline = window.findChild(TrackTimeline)
    timeline.resize(600, 80)
    timeline.repaint()
    drawn = timeline.still_draws
    strip = [timeline._hold_rects()]
    for value in (60, 400):
        window.panel.sigma_s.spin.setValue(value)
        settle(doc)
        timeline.repaint()
        strip.append(timeline._hold_rects())
    assert timeline.still_draws == drawn
    # the strip is the new result's: its holds where hold_spans puts them, painted dark
    bar = timeline.bar_rect(0)
    spans = [(r.left(), r.right()) for r in strip[-1]]
    expected = hold_spans(doc.holds, doc.track.offset, timeline.xs_of)
    assert np.allclose(spans, expected)
    assert spans != [(r.left(), r.right()) for r in strip[1]]
    image = timeline.grab().toImage()
    x0, x1 = spans[0]
    middle = QImage.pixelColor(image, round((x0 + x1) / 2), round(bar.bottom() - 1.5))
    beside = QImage.pixelColor(image, round(x0 - 3), round(bar.bottom() - 1.5))
    assert middle.lightness() < beside.lightness() - 20
    doc.rename_track(doc.current_id, "renamed")  # what a bar shows: drawn again
    timeline.repaint()
    assert timeline.still_draws == drawn + 1


def test_a_change_redraws_only_the_spacing_charts_result_row(window, qtbot):
    from holdframe.ui.timing_chart import TimingChart

    window.open_example("stroke")
    doc = window.doc
    settle(doc)
    chart = window.findChild(TimingChart)
    chart.repaint()
    drawn = chart.drawn_layer_draws
    _sigma_changes(window, chart)
    assert chart.drawn_layer_draws == drawn
    doc.set_chart_fps(12)  # the drawing's row has other frames now: drawn again
    settle(doc)
    chart.repaint()
    assert chart.drawn_layer_draws == drawn + 1
