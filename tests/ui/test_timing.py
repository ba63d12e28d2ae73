"""Direct timing in the editor (issue 8), driven offscreen with real Qt mouse events."""

import json

import jsonschema
import numpy as np
import pytest
from PySide6.QtCore import QEvent, QPointF, Qt

from holdframe.core.timed_path import only_track
from holdframe.core.timing import frames_in
from holdframe.core.trajectory import frame_times
from holdframe.resources import asset
from holdframe.ui.timing_overlay import WEIGHT_PER_PX, frame_handles, hold_markers

from .events import draw_stroke, send_mouse

SCHEMA = json.loads(asset("timed-path.schema.json").read_text())


def two_pause_stroke(window):
    """Draw left to right with two pauses of 0.5 s (at x = 250 and x = 450 widget px)."""
    points, times = [], []
    t = 10_000
    x = 100.0
    for rests_at in (250.0, 450.0, 650.0):
        while x < rests_at:
            points.append((x, 300.0 + 0.05 * x))
            times.append(t)
            x += 6.0
            t += 12
        if rests_at < 650:
            for _ in range(25):  # the pointer rests: the same place, time goes on
                points.append((x, 300.0 + 0.05 * x))
                times.append(t)
                t += 20
    draw_stroke(window.canvas, points, times)
    assert window.doc.original is not None


def press_move_release(canvas, start: QPointF, path: list[QPointF], t0=500_000):
    send_mouse(canvas, QEvent.Type.MouseButtonPress, start, t0)
    for i, p in enumerate(path):
        send_mouse(canvas, QEvent.Type.MouseMove, p, t0 + 16 * (i + 1))
    send_mouse(canvas, QEvent.Type.MouseButtonRelease, path[-1], t0 + 16 * (len(path) + 1))


def held_frames(doc):
    """{original time of the held pose: frames at the chart rate} of the shown result."""
    return {round(h.source, 3): frames_in(h, 0.0, doc.chart_fps) for h in doc.holds}


def inner_holds(doc):
    return sorted(
        (h for h in doc.holds if h.length > 0 and 0.1 < h.source < doc.original.end - 0.1),
        key=lambda h: h.source,
    )


def test_dragging_a_hold_marker_up_lengthens_that_hold_only(window):
    two_pause_stroke(window)
    doc, canvas = window.doc, window.canvas
    first, second = inner_holds(doc)
    before = held_frames(doc)
    assert before[round(first.source, 3)] >= 8 and before[round(second.source, 3)] >= 8
    marker = next(m for m in hold_markers(canvas) if m.hold.source == first.source)
    steps = [QPointF(marker.at.x(), marker.at.y() - 10 * i) for i in range(1, 7)]  # 60 px up
    press_move_release(canvas, marker.at, steps)
    assert doc.hold_weight(first.source) == pytest.approx(1 + 60 * WEIGHT_PER_PX)
    after = held_frames(doc)
    assert after[round(first.source, 3)] >= before[round(first.source, 3)] + 4
    assert after[round(second.source, 3)] == before[round(second.source, 3)]
    assert doc.original is not None and doc.undo_stack.undoText() == "Change Hold Weight"
    # the result still shows only poses of the path, never runs backwards, keeps its ends
    t = np.linspace(0, doc.result.end, 2000)  # (the shot grows with the hold: issue 17)
    warp = doc.result.warp(t)
    assert np.all(np.diff(warp) >= 0) and warp[0] == 0 and warp[-1] == doc.original.end
    # the drag is one undo step; undo and redo
    doc.undo_stack.undo()
    assert held_frames(doc) == before and doc.hold_weight(first.source) == 1.0
    doc.undo_stack.redo()
    assert held_frames(doc) == after
    # the marker moved nothing else: no stroke was recorded over the motion
    assert doc.undo_stack.count() == 2


def test_the_inspector_weight_box_sets_the_selected_hold(window, qtbot):
    two_pause_stroke(window)
    doc, panel = window.doc, window.timing_panel
    first, second = inner_holds(doc)
    marker = next(m for m in hold_markers(window.canvas) if m.hold.source == second.source)
    qtbot.mouseClick(window.canvas, Qt.MouseButton.LeftButton, pos=marker.at.toPoint())
    assert panel.selected_source() == second.source
    before = held_frames(doc)
    panel.weight.setValue(0.0)  # no hold
    after = held_frames(doc)
    # weight 0 removes the hold (issue 17); the extreme stays, passed without resting (a
    # hollow diamond, listed: a higher weight brings the hold back)
    assert after[round(second.source, 3)] == 0
    assert after[round(first.source, 3)] == before[round(first.source, 3)]
    assert panel.selected_source() == second.source
    assert panel.length.text().startswith("no rest at weight 0")
    # the whole text fits the field, shown from its start (with the Takes panel open it
    # showed "st at weight 0: a higher weight holds it again")
    field = panel.length
    assert field.fontMetrics().horizontalAdvance(field.text()) + 8 <= field.minimumWidth()
    assert field.cursorPosition() == 0
    hollow = [m for m in hold_markers(window.canvas) if m.hold.source == second.source]
    assert len(hollow) == 1 and hollow[0].frames == 0
    panel.weight.setValue(1.0)  # and back
    assert held_frames(doc)[round(second.source, 3)] == before[round(second.source, 3)]
    panel.weight.setValue(2.0)
    # a new document has no hold: its greyed box shows no weight of the one before
    doc.undo_stack.setClean()
    window.new_keyframes()
    assert not panel.weight.isEnabled() and panel.weight.value() == 1.0


def test_insert_hold_is_refused_on_a_capture_and_ends_with_its_document(window, qtbot):
    """Armed on a capture the pick waited (nothing said, Esc did not end it) and put a hold
    on the next track or document clicked."""
    panel, canvas = window.timing_panel, window.canvas
    window.open_capture_example("hop")
    qtbot.mouseClick(panel.insert_button, Qt.MouseButton.LeftButton)
    assert canvas.insert_frames is None and not panel.insert_button.isChecked()
    assert window.statusBar().currentMessage().startswith("Insert Hold: this track has no path")
    # armed on a stroke, a new document ends it; Esc does too, wherever the keyboard is
    window.doc.undo_stack.setClean()
    window.open_example("wave")
    qtbot.mouseClick(panel.insert_button, Qt.MouseButton.LeftButton)
    assert canvas.insert_frames is not None
    window.open_example("stroke")
    assert canvas.insert_frames is None and not panel.insert_button.isChecked()
    qtbot.mouseClick(panel.insert_button, Qt.MouseButton.LeftButton)
    window.tracks_panel.table.setFocus()
    qtbot.keyClick(window.tracks_panel.table, Qt.Key.Key_Escape)
    assert canvas.insert_frames is None and window.doc.timing.empty


def test_insert_hold_at_a_picked_pose_lasts_the_asked_frames(window, qtbot):
    window.open_example("wave")
    doc, canvas, panel = window.doc, window.canvas, window.timing_panel
    source = 1.0  # a moving pose, no extreme near
    pose = doc.original.at(source)[0]
    panel.insert_frames.setValue(18)
    qtbot.mouseClick(panel.insert_button, Qt.MouseButton.LeftButton)
    assert canvas.insert_frames == 18
    count = doc.undo_stack.count()
    qtbot.mouseClick(canvas, Qt.MouseButton.LeftButton, pos=canvas.to_widget(*pose).toPoint())
    assert canvas.insert_frames is None and doc.undo_stack.count() == count + 1
    assert doc.motion is not None and len(doc.timing.inserted) == 1
    picked, frames = doc.timing.inserted[0]
    # the wave passes this pose every 2 s: the hold is at the clicked pose, on one of them
    assert frames == 18 and np.linalg.norm(doc.original.at(picked)[0] - pose) < 2.0
    # 18 chart frames show the picked pose, the next ones move on
    chart = doc.chart_times()
    shown = doc.result.warp(chart)
    on_pose = np.flatnonzero(np.abs(shown - picked) < 1e-9)
    assert len(on_pose) == 18 and np.all(np.diff(on_pose) == 1)
    hold = next(h for h in doc.holds if abs(h.source - picked) < 1e-6)
    assert doc.hold_frames(hold) == 18
    marker = next(m for m in hold_markers(canvas) if m.inserted == 0)
    assert marker.frames == 18
    doc.undo_stack.undo()
    assert not doc.timing.inserted
    assert not np.any(np.abs(doc.result.warp(chart) - picked) < 1e-9)
    doc.undo_stack.redo()
    assert len(np.flatnonzero(np.abs(doc.result.warp(chart) - picked) < 1e-9)) == 18


def test_a_dragged_frame_shows_the_pose_it_was_dragged_to(window, qtbot):
    window.open_example("wave")
    doc, canvas = window.doc, window.canvas
    qtbot.keyClick(window, Qt.Key.Key_R)
    assert canvas.retime_mode and window.retime_action.isChecked()
    times, xy = frame_handles(canvas)
    k = 30  # frame 30 at 24 fps (1.25 s)
    target_source = float(doc.result.warp(times[k])[0]) + 0.3  # a later pose of the path
    target = doc.original.at(target_source)[0]
    end = canvas.to_widget(*target)
    start = QPointF(*xy[k])
    path = [start + (end - start) * (i / 8) for i in range(1, 9)]
    count = doc.undo_stack.count()
    press_move_release(canvas, start, path)
    assert doc.undo_stack.count() == count + 1 and doc.undo_stack.undoText() == "Drag Frame"
    assert len(doc.timing.pins) == 1 and doc.timing.pins[0][0] == pytest.approx(times[k])
    shown = doc.result.at(times[k])[0]
    np.testing.assert_allclose(shown, target, atol=1.0 / canvas.scale())  # within a widget px
    assert doc.playhead == pytest.approx(times[k])
    # the frames around it stay on the path and run forwards
    warp = doc.result.warp(times)
    assert np.all(np.diff(warp) >= 0)
    np.testing.assert_allclose(doc.result.at(times), doc.original.at(warp))
    # nothing was recorded: the motion is the example's
    assert doc.original.duration == pytest.approx(4.0)
    doc.undo_stack.undo()
    assert not doc.timing.pins
    doc.undo_stack.redo()
    assert len(doc.timing.pins) == 1
    # a pin survives a change of σs
    window.panel.sigma_s.spin.setValue(300)
    np.testing.assert_allclose(doc.result.at(times[k])[0], target, atol=1.0 / canvas.scale())
    # right-click removes it
    pinned = QPointF(*frame_handles(canvas)[1][k])
    qtbot.mouseClick(canvas, Qt.MouseButton.RightButton, pos=pinned.toPoint())
    assert not doc.timing.pins


def test_a_pin_cannot_make_time_run_backwards(window):
    window.open_example("wave")
    doc, canvas = window.doc, window.canvas
    canvas.set_retime_mode(True)
    times, xy = frame_handles(canvas)
    doc.pin_frame(float(times[40]), 2.0)
    times, xy = frame_handles(canvas)
    # drag frame 20 (before the pin) towards a pose after the pin's: it stops at the pin's pose
    late = canvas.to_widget(*doc.original.at(3.0)[0])
    press_move_release(canvas, QPointF(*xy[20]), [late])
    pins = dict(doc.timing.pins)
    assert pins[float(times[20])] <= 2.0 + 1e-9
    assert np.all(np.diff(doc.result.warp(times)) >= 0)


def test_a_small_slip_in_record_mode_records_nothing(window):
    window.open_example("stroke")
    doc, canvas = window.doc, window.canvas
    before = doc.original
    count = doc.undo_stack.count()
    window.statusBar().clearMessage()
    draw_stroke(canvas, [(300, 300), (301, 301), (302, 301)], [1000, 1040, 1100])  # 2 px
    assert doc.original is before and doc.undo_stack.count() == count
    assert "Recorded" not in window.statusBar().currentMessage()
    # keyframe and retime modes never record a stroke
    for mode in (canvas.set_retime_mode, canvas.set_keyframe_mode):
        mode(True)
        draw_stroke(canvas, [(200, 200), (260, 300), (400, 320)], [2000, 2100, 2200])
        assert doc.motion is None or doc.motion.kind != "sketch" or doc.original is before
        mode(False)
    canvas.set_keyframe_mode(False)
    window.doc.undo_stack.setClean()


def test_timing_edits_survive_save_and_reopen(window, tmp_path):
    two_pause_stroke(window)
    doc = window.doc
    first, _second = inner_holds(doc)
    doc.set_hold_weight(first.source, 2.5)
    doc.insert_hold(0.2, 6)
    doc.pin_frame(1.5, 1.2)
    doc.set_chart_fps(30.0)
    edits, shown = doc.timing, doc.result.warp(doc.chart_times())
    path = tmp_path / "timed.json"
    assert window.save_to(path)
    data = json.loads(path.read_text())
    jsonschema.validate(data, SCHEMA)
    assert data["chart_fps"] == 30.0
    data = only_track(data)
    # (the pin moved with its frames when the chart rate shortened the inserted hold before it)
    pinned = edits.pins[0][0]
    assert 1.4 < pinned < 1.5
    assert data["timing"]["chart_fps"] == 30.0 and data["timing"]["pins"] == [[pinned, 1.2]]
    np.testing.assert_allclose(
        np.interp(pinned, data["retimed"]["t"], data["retimed"]["source_t"]), 1.2, atol=0.05
    )
    window.new_document()
    assert doc.timing.empty and doc.chart_fps == 24.0
    assert window.open_file(path, ask=False)
    assert doc.timing == edits and doc.chart_fps == 30.0
    np.testing.assert_allclose(doc.result.warp(doc.chart_times()), shown)
    assert window.timing_panel.chart_rate.currentText() == "30 fps"


def test_a_bad_timing_key_is_refused_with_its_name(window, tmp_path, monkeypatch):
    data = json.loads(asset("examples/wave.json").read_text())
    data["timing"] = {"weights": [[0.5, 7]]}
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(data))
    shown = []
    monkeypatch.setattr(window, "show_error", lambda title, message: shown.append(message))
    assert not window.open_file(path, ask=False)
    assert shown and shown[0].startswith("bad.json: timing.weights[0][1]")  # (the file named)


def test_chart_rate_drives_ticks_stepping_and_the_timeline(window, qtbot):
    window.open_example("wave")
    doc, panel = window.doc, window.timing_panel
    panel.chart_rate.setCurrentIndex(panel.chart_rate.findData(12.0))
    panel.chart_rate.activated.emit(panel.chart_rate.currentIndex())
    assert doc.chart_fps == 12.0 and doc.undo_stack.undoText() == "Chart Rate 12 fps"
    assert len(doc.chart_times()) == 4 * 12 + 1
    doc.set_playhead(1.0)
    qtbot.keyClick(window, Qt.Key.Key_Right)
    assert doc.playhead == pytest.approx(1.0 + 1 / 12)
    assert "f13" in window.transport.time_label.text()
    window.player.set_stepping(2)  # on twos: a new drawing every 2 frames of 12 fps
    assert window.player.shown_position(1.3) == pytest.approx(8 / 6 - 1 / 6)
    doc.undo_stack.undo()
    assert doc.chart_fps == 24.0


def test_clicking_the_timeline_groove_jumps_there(window, qtbot):
    window.open_example("wave")
    doc, timeline = window.doc, window.transport.timeline
    doc.set_playhead(0.0)
    x = next(x for x in range(timeline.width()) if timeline.value_at(x) >= 0.75 * 10_000)
    qtbot.mouseClick(
        timeline, Qt.MouseButton.LeftButton, pos=QPointF(x, timeline.height() / 2).toPoint()
    )
    assert doc.playhead == pytest.approx(3.0, abs=0.05)  # not one page step
    assert f"f{round(doc.playhead * 24)} / 96" in window.transport.time_label.text()


def test_onion_skin_shows_a_hold_as_one_labelled_ghost(window, qtbot):
    from holdframe.ui.timing_overlay import onion_frames

    two_pause_stroke(window)
    doc, canvas, panel = window.doc, window.canvas, window.timing_panel
    first, _second = inner_holds(doc)
    doc.set_playhead(first.start - 2 / 24)  # two frames before the hold begins
    off = canvas.grab().toImage()
    qtbot.keyClick(window, Qt.Key.Key_O)
    assert panel.onion.isChecked() and canvas.onion_skin
    panel.onion_every.setValue(1)
    panel.onion_count.setValue(12)
    ghosts = onion_frames(canvas)
    result = [g for g in ghosts if g[0] == "result"]
    in_hold = [g for g in result if first.start - 1e-9 <= g[1] <= first.end + 1e-9]
    assert len(in_hold) == 1 and in_hold[0][3] == doc.hold_frames(first) >= 8
    now = doc.frame_of(doc.playhead)
    chart = doc.chart_times()
    expected = [chart[k] for k in range(now - 12, now + 13) if k != now and 0 <= k < len(chart)]
    assert sorted(g[1] for g in ghosts if g[0] == "original") == pytest.approx(expected)
    opacities = [g[2] for g in result if g[1] < doc.playhead]
    assert opacities == sorted(opacities, reverse=True)  # fading with distance
    on = canvas.grab().toImage()
    # the ghost two frames after the playhead is drawn where the result's pose is
    t = doc.playhead + 3 / 24
    pose = canvas.to_widget(*doc.result.at(t)[0])
    x, y = round(pose.x()), round(pose.y())
    assert on.pixel(x, y) != off.pixel(x, y)


def test_the_warp_plot_marks_each_hold_where_the_warp_rests(window):
    two_pause_stroke(window)
    doc = window.doc
    first, second = inner_holds(doc)
    x, y = window.hold_plot_markers.data()
    for hold in (first, second):
        i = int(np.argmin(np.abs(x - 0.5 * (hold.start + hold.end))))
        assert x[i] == pytest.approx(0.5 * (hold.start + hold.end))
        assert y[i] == pytest.approx(doc.result.warp(x[i])[0])  # on the warp curve
        lo, hi = doc.result.warp([hold.start, hold.end])
        assert lo <= y[i] <= hi
    doc.set_hold_weight(first.source, 3.0)
    x2, _ = window.hold_plot_markers.data()
    assert not np.allclose(np.sort(x2), np.sort(x))  # the markers follow the edit


def test_the_hold_markers_are_painted_where_their_holds_are(window, qtbot):
    two_pause_stroke(window)
    first, _second = inner_holds(window.doc)
    window.doc.set_hold_weight(first.source, 0.0)  # an extreme passed without resting
    panel = window.panel
    qtbot.waitUntil(lambda: panel.plots.paint_count > 0, timeout=30_000)
    image = panel.plots.grab().toImage()
    x, y = window.hold_plot_markers.data()
    assert len(x) >= 2
    view = panel.warp_plot.getViewBox()

    def pixel(data_x: float, data_y: float, dx: int = 0):
        at = panel.plots.mapFromScene(view.mapViewToScene(QPointF(data_x, data_y)))
        return image.pixelColor(at.x() + dx, at.y())

    def is_marker(colour) -> bool:  # the diamonds' fill, #c0392b (the curve is #e8641b)
        rgb = (colour.red(), colour.green(), colour.blue())
        return sum(abs(a - b) for a, b in zip(rgb, (0xC0, 0x39, 0x2B), strict=True)) < 40

    _x, _y, kinds = window.hold_plot_markers.marked()
    assert {"hold", "extreme"} <= set(kinds)
    for mx, my, kind in zip(x, y, kinds, strict=True):
        if kind == "hold":
            assert is_marker(pixel(mx, my)), pixel(mx, my).name()
        else:  # an extreme passed without resting: hollow, as on the canvas (it was solid)
            assert kind == "extreme" and pixel(mx, my).lightness() > 200, pixel(mx, my).name()
            assert any(is_marker(pixel(mx, my, dx)) for dx in range(-5, -2))  # its outline
        assert not is_marker(pixel(mx, my, dx=-12))  # past its 11 px: the curve or the grid


def test_keyframe_times_drag_on_the_strip_type_a_hold_save_and_reopen(window, qtbot, tmp_path):
    canvas, doc, panel = window.canvas, window.doc, window.timing_panel
    canvas.set_keyframe_mode(True)
    for x, y in [(100, 400), (300, 200), (500, 400)]:
        qtbot.mouseClick(canvas, Qt.MouseButton.LeftButton, pos=canvas.to_widget(x, y).toPoint())
    m = doc.motion
    np.testing.assert_allclose(m.key_times, [0.0, 0.5, 1.0])  # even spacing to start with
    assert panel.keys_box.isVisible()
    strip = panel.key_strip
    start = QPointF(strip.x_of(0.5), strip.height() / 2)
    end = QPointF(strip.x_of(0.8), strip.height() / 2)
    press_move_release(strip, start, [start + (end - start) * (i / 4) for i in range(1, 5)])
    m = doc.motion
    assert m.key_times[1] == pytest.approx(0.8, abs=0.02)
    assert doc.undo_stack.undoText() == "Key Time"
    np.testing.assert_allclose(doc.original.at(m.key_times[1])[0], m.keys[1], atol=1e-9)
    # a key cannot pass its neighbour
    start = QPointF(strip.x_of(m.key_times[1]), strip.height() / 2)
    press_move_release(strip, start, [QPointF(strip.x_of(1.4), strip.height() / 2)])
    assert doc.motion.key_times[1] < doc.motion.key_times[2]
    doc.undo_stack.undo()
    # type a hold of 12 frames for key 2: the key shows on its own frame and 11 more
    panel.key_index.setValue(2)
    panel.key_hold.setValue(12)
    m = doc.motion
    assert m.key_holds[1] == pytest.approx(11 / 24)
    t = m.key_times[1]
    held = doc.original.at(t + np.arange(12) / 24)
    np.testing.assert_allclose(held, [m.keys[1]] * 12)
    assert panel.key_hold.value() == 12  # and it reads back as typed
    path = tmp_path / "keys.json"
    assert window.save_to(path)
    stored = only_track(json.loads(path.read_text()))["keyframes"]
    assert stored["times"][1] == pytest.approx(t) and stored["holds"][1] == pytest.approx(11 / 24)
    window.new_document()
    assert window.open_file(path, ask=False)
    np.testing.assert_allclose(doc.motion.key_times, m.key_times)
    np.testing.assert_allclose(doc.motion.key_holds, m.key_holds)
    doc.undo_stack.setClean()


def test_one_key_is_picked_on_the_canvas_the_strip_and_the_box(window, qtbot):
    canvas, panel = window.canvas, window.timing_panel
    canvas.set_keyframe_mode(True)
    for x, y in [(100, 400), (300, 200), (500, 400), (700, 250)]:
        qtbot.mouseClick(canvas, Qt.MouseButton.LeftButton, pos=canvas.to_widget(x, y).toPoint())
    assert canvas.selected_key == 3 and panel.key_index.value() == 4  # the key just placed
    # picked on the canvas: the box shows it
    qtbot.mouseClick(canvas, Qt.MouseButton.LeftButton, pos=canvas.to_widget(300, 200).toPoint())
    assert canvas.selected_key == 1 and panel.key_index.value() == 2
    # picked on the strip: the canvas's Delete removes that one
    strip = panel.key_strip
    at = QPointF(strip.x_of(float(window.doc.motion.key_times[2])), strip.height() / 2)
    press_move_release(strip, at, [at])
    assert panel.key_index.value() == 3 and canvas.selected_key == 2
    kept = window.doc.motion.keys[[0, 1, 3]].copy()
    assert canvas.delete_selected_key()
    np.testing.assert_allclose(window.doc.motion.keys, kept)
    assert panel.key_index.value() == canvas.selected_key + 1


def test_keyframe_files_with_only_a_spacing_still_open(window, tmp_path):
    data = {
        "format": "holdframe.timed-path",
        "version": 1,
        "original": {"t": [0, 1], "points": [[0, 0], [1, 1]]},
        "keyframes": {"keys": [[100, 100], [300, 200], [500, 100]], "spacing": 0.75},
    }
    path = tmp_path / "old.json"
    path.write_text(json.dumps(data))
    assert window.open_file(path, ask=False)
    np.testing.assert_allclose(window.doc.motion.key_times, [0.0, 0.75, 1.5])
    np.testing.assert_allclose(window.doc.motion.key_holds, 0.0)


def test_projection_onto_the_path_follows_the_stretch_being_dragged():
    from holdframe.core.trajectory import Trajectory
    from holdframe.ui.timing_overlay import project_on_path

    t = np.linspace(0, 2, 201)  # out along y = 0, back along y = 2
    x = np.where(t < 1, 100 * t, 100 * (2 - t))
    path = Trajectory(t, np.c_[x, np.where(t < 1, 0.0, 2.0)])
    point = np.array([50.0, 1.2])  # nearer the way back
    assert project_on_path(path, point, 0, 2) == pytest.approx(1.5, abs=1e-9)
    assert project_on_path(path, point, 0, 2, near=0.4, slack=5) == pytest.approx(0.5, abs=1e-9)
    assert project_on_path(path, point, 0, 2, near=1.7, slack=5) == pytest.approx(1.5, abs=1e-9)
    assert project_on_path(path, point, 0, 0.3) == pytest.approx(0.3)  # held in its window


def test_delete_removes_the_selected_pin_in_retime_mode(window, qtbot):
    window.open_example("wave")
    doc, canvas = window.doc, window.canvas
    canvas.set_retime_mode(True)
    times, xy = frame_handles(canvas)
    doc.set_playhead(times[50])  # where the path overlaps itself, the frame nearest the playhead
    start = QPointF(*xy[50])
    press_move_release(canvas, start, [start + QPointF(6, 0), start + QPointF(12, 0)])
    assert len(doc.timing.pins) == 1 and canvas.selected_pin == pytest.approx(times[50])
    qtbot.keyClick(window, Qt.Key.Key_Delete)
    assert not doc.timing.pins
    doc.undo_stack.undo()
    assert len(doc.timing.pins) == 1


def test_stepped_playback_shows_whole_drawings_of_the_chart(window, qtbot):
    window.open_example("wave")
    doc, player = window.doc, window.player
    index = window.timing_panel.stepping.findData(2)
    window.timing_panel.stepping.setCurrentIndex(index)  # on twos at 24 fps
    assert player.stepping == 2
    # every clock position shows a whole drawing: one every 2/24 s (no clock in the test)
    clock = np.linspace(0.0, doc.time_range()[1], 997)
    frames = np.asarray([player.shown_position(tau) for tau in clock]) * 12
    assert np.allclose(frames, np.round(frames), atol=1e-6)
    assert len(set(np.round(frames).tolist())) >= 20  # and it moves on, drawing by drawing
    # and playing shows them: however long the machine takes to get there
    shown = []
    doc.playheadChanged.connect(shown.append)
    doc.set_playhead(0.0)
    player.play()
    qtbot.waitUntil(lambda: len(shown) >= 3, timeout=60_000)
    player.pause()
    played = np.asarray(shown) * 12
    assert np.allclose(played, np.round(played), atol=1e-6)


def test_a_pen_press_on_a_hold_marker_records_no_stroke(window):
    from .events import draw_pen_stroke

    two_pause_stroke(window)
    doc, canvas = window.doc, window.canvas
    before, count = doc.original, doc.undo_stack.count()
    first, _ = inner_holds(doc)
    marker = next(m for m in hold_markers(canvas) if m.hold.source == first.source)
    x, y = marker.at.x(), marker.at.y()
    points = [(x, y - 10 * i) for i in range(8)]
    draw_pen_stroke(canvas, points, [9000 + 15 * i for i in range(8)], [0.5] * 8)
    assert doc.original is before and doc.undo_stack.count() == count


def test_dragging_an_inserted_holds_marker_sets_its_frames(window):
    from holdframe.ui.timing_overlay import PX_PER_FRAME

    window.open_example("wave")
    doc, canvas = window.doc, window.canvas
    doc.insert_hold(1.0, 6)
    marker = next(m for m in hold_markers(canvas) if m.inserted == 0)
    assert marker.frames == 6
    up = [QPointF(marker.at.x(), marker.at.y() - PX_PER_FRAME * i) for i in range(1, 5)]
    press_move_release(canvas, marker.at, up)
    assert doc.timing.inserted[0][1] == 10 and doc.undo_stack.undoText() == "Change Inserted Hold"
    hold = next(h for h in doc.holds if abs(h.source - doc.timing.inserted[0][0]) < 1e-6)
    assert doc.hold_frames(hold) == 10
    doc.undo_stack.undo()
    assert doc.timing.inserted[0][1] == 6


def test_export_writes_the_edited_timing_at_the_chart_rate(window, tmp_path):
    window.open_example("wave")
    doc = window.doc
    doc.set_chart_fps(12.0)
    doc.insert_hold(1.0, 9)
    doc.pin_frame(3.0, 3.4)
    path = tmp_path / "export.json"
    assert window.export_to(path, doc.chart_fps)
    data = json.loads(path.read_text())
    jsonschema.validate(data, SCHEMA)
    t = np.asarray(data["retimed"]["t"])
    # the frames of the result, which the inserted hold made longer (issue 17)
    np.testing.assert_allclose(t, frame_times(0.0, doc.result.end, doc.chart_fps))
    src = np.asarray(data["retimed"]["source_t"])
    np.testing.assert_allclose(src, doc.result.warp(t))
    assert np.sum(np.abs(src - doc.timing.inserted[0][0]) < 1e-9) == 9  # the inserted hold
    assert src[36] == pytest.approx(3.4)  # frame 36 at 12 fps is the pinned 3.0 s
    assert data["timing"]["inserted"] == [[doc.timing.inserted[0][0], 9]]


def test_the_cursor_shows_a_marker_can_be_dragged(window, qtbot):
    two_pause_stroke(window)
    canvas = window.canvas
    marker = hold_markers(canvas)[0]
    qtbot.mouseMove(canvas, marker.at.toPoint())
    assert canvas.cursor().shape() == Qt.CursorShape.SizeVerCursor
    qtbot.mouseMove(canvas, (marker.at + QPointF(0, 200)).toPoint())
    assert canvas.cursor().shape() == Qt.CursorShape.CrossCursor


def test_holds_and_pins_are_for_retimings_the_chart_for_every_method(window):
    window.open_example("wave")
    panel = window.timing_panel
    window.doc.set_method("cartoon")
    assert not window.doc.holds and not hold_markers(window.canvas)
    assert not panel.hold_group.isEnabled() and not panel.pins_group.isEnabled()
    assert panel.chart_group.isEnabled() and panel.onion_group.isEnabled()
    window.doc.set_method("keyframe-ease")  # a retiming: its holds are objects too
    assert window.doc.holds and panel.hold_group.isEnabled()


def test_a_holds_length_reads_as_words():
    from holdframe.ui.timing_panel import length_text

    assert length_text(12, 24.0, False) == "12 frames = 0.50 s"
    # (a pose on one frame rests no more than an in-between: a hollow diamond, no rest)
    assert length_text(1, 24.0, False) == "no rest: a weight above 1 holds it"
    assert length_text(1, 24.0, True) == "1 frame = 0.04 s (inserted)"
    assert length_text(2, 24.0, False) == "2 frames = 0.08 s"
    assert length_text(6, 24.0, True) == "6 frames = 0.25 s (inserted)"
    assert length_text(0, 24.0, False) == "no rest: a weight above 1 holds it"
    assert length_text(0, 24.0, False, 0.0).startswith("no rest at weight 0:")


def test_a_weight_naming_a_hold_by_a_time_inside_it_shows_and_edits_as_that_holds(
    window, qtbot, tmp_path
):
    """A file may name a hold by any time inside it (issue 17): the pipeline weighted it, but
    the editor looked only near the extreme, showed weight 1 (box and label), and a drag then
    added a second entry for the same hold."""
    from holdframe.scene.file import read_scene
    from holdframe.scene.pipeline import holds as holds_of

    track = read_scene(asset("examples/stroke.json")).scene.tracks[0]
    holds = [h for h in holds_of(track) if h["kind"] == "hold"]
    hold = max(holds, key=lambda h: h["source_end"] - h["source_start"])
    inside = hold["source_start"] + 0.9 * (hold["source_end"] - hold["source_start"])
    assert abs(inside - hold["source"]) > 0.05  # not within 50 ms of its extreme
    data = json.loads(asset("examples/stroke.json").read_text())
    data["timing"] = {"weights": [[inside, 2.0]]}
    path = tmp_path / "weighted.json"
    path.write_text(json.dumps(data))
    assert window.open_file(path, ask=False)
    doc = window.doc
    assert doc.hold_weight(hold["source"]) == 2.0
    marker = next(m for m in hold_markers(window.canvas) if m.hold.source == hold["source"])
    qtbot.mouseClick(window.canvas, Qt.MouseButton.LeftButton, pos=marker.at.toPoint())
    assert window.timing_panel.weight.value() == 2.0
    window.timing_panel.weight.setValue(3.0)
    assert doc.timing.weights == ((hold["source"], 3.0),)  # the file's entry gave way
    assert doc.hold_weight(hold["source"]) == 3.0


def test_a_pin_near_the_end_of_a_shortened_shot_moves_back_with_its_frames(window, tmp_path):
    """A pin made on the time a heavier hold added stayed when the hold was lightened again,
    past the shot's end: the editor saved it and `holdframe retime` refused the file. It moves
    back with the frames around it now (and one still past the end would be let go)."""
    from holdframe.cli import main

    window.open_example("stroke")
    doc = window.doc
    hold = max((h for h in doc.holds if h.length > 0), key=lambda h: h.length)
    short_end = doc.result.motion.end
    doc.set_hold_weight(hold.source, 3.0)
    long_end = doc.result.motion.end
    assert long_end > short_end + 0.3
    out_t = long_end - 0.2
    doc.pin_frame(out_t, float(doc.result.warp([out_t])[0]) - 0.02)
    assert len(doc.timing.pins) == 1
    pin = doc.timing.pins[0]
    doc.set_hold_weight(hold.source, 1.0)  # the shot shrinks back: the pin with its frames
    (moved,) = doc.timing.pins
    assert moved[1] == pin[1] and moved[0] < doc.result.motion.end
    assert moved[0] == pytest.approx(pin[0] - (long_end - short_end), abs=1.5 / doc.chart_fps)
    path = tmp_path / "saved.json"
    assert window.save_to(path)
    assert main(["retime", str(path), "-o", str(tmp_path / "out.json")]) == 0
    doc.undo_stack.undo()  # and undo brings the pin back with the heavier hold
    assert doc.timing.pins == (pin,)


def test_a_locked_tracks_frame_drag_says_why_it_makes_no_pin(window, qtbot):
    """In Retime mode a locked track's handle drag jumped the playhead and did nothing, with
    no word (Path mode says it refuses)."""
    window.open_example("wave")
    doc, canvas = window.doc, window.canvas
    doc.set_track_flag(doc.current_id, "locked", True)
    qtbot.keyClick(window, Qt.Key.Key_R)
    _times, xy = frame_handles(canvas)
    start = QPointF(*xy[30])
    press_move_release(canvas, start, [start + QPointF(12, 0)])
    assert doc.timing.pins == ()
    assert "locked" in window.statusBar().currentMessage()


def test_a_pin_after_a_hold_moves_with_the_frames_when_the_hold_changes(window):
    """A pin stayed at its output time when a hold before it was weighted: the frames between
    were squeezed to reach the pose it asked for (a 121 px jump, the next hold gone). It
    ripples with them now, as on a dope sheet; undo puts it back."""
    two_pause_stroke(window)
    doc = window.doc
    first, second = inner_holds(doc)
    after_second = second.end + 0.2  # a frame in the last move, pinned a little later in it
    shows = float(doc.result.warp([after_second])[0])
    doc.pin_frame(after_second, shows + 0.02)
    pinned = doc.timing.pins[0]
    before = held_frames(doc)

    def largest_step() -> float:
        frames = np.arange(0.0, doc.result.motion.t[-1], 1 / doc.chart_fps)
        poses = doc.original.at(doc.result.warp(frames))
        return float(np.linalg.norm(np.diff(poses, axis=0), axis=1).max())

    step = largest_step()
    doc.set_hold_weight(first.source, 2.0)
    moved = doc.timing.pins[0]
    added = held_frames(doc)[round(first.source, 3)] - before[round(first.source, 3)]
    assert added >= 4
    assert moved[1] == pinned[1]  # the same pose …
    assert moved[0] == pytest.approx(pinned[0] + added / doc.chart_fps, abs=1.5 / doc.chart_fps)
    assert doc.result.warp([moved[0]])[0] == pytest.approx(moved[1], abs=1e-6)  # … shown there
    assert held_frames(doc)[round(second.source, 3)] == before[round(second.source, 3)]
    assert largest_step() <= 1.1 * step  # no frame jumps to reach the pin
    doc.undo_stack.undo()
    assert doc.timing.pins == (pinned,)


def test_a_chart_rate_change_ripples_every_tracks_pins(window, qtbot):
    """The chart rate is the scene's, but only the current track's pins moved with its
    inserted holds: another track's pin stayed, squeezing its frames and cutting its hold."""
    two_pause_stroke(window)
    doc = window.doc
    _first, second = inner_holds(doc)
    doc.insert_hold(0.15, 12)
    after_second = second.end + 0.2
    doc.pin_frame(after_second, float(doc.result.warp([after_second])[0]) + 0.02)
    other = doc.track
    pinned = other.timing.pins[0]
    held = held_frames(doc)[round(second.source, 3)]
    doc.add_track(doc.motion, text="Second Track")  # another track current
    assert doc.current_id != other.id
    doc.set_chart_fps(12.0)  # the inserted hold: 12 frames at 12 fps, 0.5 s longer
    moved = doc.scene.track(other.id).timing.pins[0]
    assert moved[1] == pinned[1]
    assert moved[0] == pytest.approx(pinned[0] + 0.5, abs=1.5 / 12)
    doc.select_track(other.id)
    assert held_frames(doc)[round(second.source, 3)] == pytest.approx(held / 2, abs=1)
    doc.undo_stack.undo()
    assert doc.scene.track(other.id).timing.pins == (pinned,)
    # … and a locked current track's, as when another is current (they stayed)
    doc.select_track(other.id)
    assert doc.current_id == other.id
    doc.set_track_flag(other.id, "locked", True)
    doc.set_chart_fps(12.0)
    moved = doc.scene.track(other.id).timing.pins[0]
    assert moved[0] == pytest.approx(pinned[0] + 0.5, abs=1.5 / 12)


def test_a_hold_weighted_to_zero_keeps_its_label_when_another_is_selected(window, qtbot):
    """A hold set to weight 0 lost its "×0  w0.0" once another hold was selected: it then
    looked like any extreme passed without resting, with no sign it had been zeroed."""
    from PySide6.QtGui import QImage, QPainter

    from holdframe.ui import timing_overlay

    window.open_example("stroke")
    doc, canvas = window.doc, window.canvas
    holds = [h for h in doc.holds if h.length > 0]
    zeroed, other = holds[1], holds[0]
    doc.set_hold_weight(zeroed.source, 0.0)
    canvas.selected_hold = other.source
    drawn = []
    real = timing_overlay.label_image

    def label(text, *args):
        drawn.append(text)
        return real(text, *args)

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(timing_overlay, "label_image", label)
        image = QImage(canvas.size(), QImage.Format.Format_ARGB32_Premultiplied)
        painter = QPainter(image)
        timing_overlay.draw_hold_markers(painter, canvas, canvas.markers(), canvas.selected_hold)
        painter.end()
    assert any(text.endswith("w0.0") for text in drawn), drawn


def test_canvas_hold_labels_never_overlap_a_label_or_another_diamond(qapp):
    """An inserted ×12 beside a ×15 printed "×12×15" over the other's diamond: labels are
    placed longest first, and one that would cover another label or diamond is left out."""
    from PySide6.QtCore import QPointF
    from PySide6.QtGui import QFont, QImage, QPainter

    from holdframe.core.timing import Hold
    from holdframe.ui import timing_overlay as overlay

    def marker(x: float, y: float, frames: int, source: float):
        at = QPointF(x, y)
        return overlay.HoldMarker(Hold(source, source, source + 0.5), at, at, frames, None)

    drawn: list[str] = []

    def label_of(text, colour, font, ratio):
        drawn.append(text)
        return overlay.label_image(text, colour, font, ratio)

    def labels(markers) -> list[str]:
        drawn.clear()
        image = QImage(600, 200, QImage.Format.Format_ARGB32_Premultiplied)
        painter = QPainter(image)
        overlay.paint_markers(
            painter,
            markers,
            None,
            0.01,
            QFont(),
            overlay.diamond_image,
            label_of,
            overlay.LabelRoom(600, 200),
        )
        painter.end()
        return sorted(drawn)

    # the ×3's label would run over the ×15's diamond 22 px right of it: it goes before its
    # own diamond, where nothing is
    assert labels([marker(100, 100, 3, 1.0), marker(122, 100, 15, 2.0)]) == ["×15", "×3"]
    # … unless a diamond is there too: then it is left out (the ×2 before it goes before)
    crowded = [marker(78, 100, 2, 0.5), marker(100, 100, 3, 1.0), marker(122, 100, 15, 2.0)]
    assert labels(crowded) == ["×15", "×2"]
    # two labels that would meet (markers one above the other): the longer one takes the
    # place after its diamond, the other goes before its own; at the canvas's right edge,
    # where only "before" is left, only the longer shows
    assert labels([marker(100, 100, 4, 1.0), marker(100, 106, 9, 2.0)]) == ["×4", "×9"]
    assert labels([marker(590, 100, 4, 1.0), marker(590, 106, 9, 2.0)]) == ["×9"]
    # apart, every label shows
    assert labels([marker(100, 100, 4, 1.0), marker(300, 100, 9, 2.0)]) == ["×4", "×9"]


def _painted_labels(markers, room, selected=None):
    """The labels `paint_markers` draws of ``markers`` in ``room``, with their top left."""
    from PySide6.QtGui import QFont, QImage, QPainter

    from holdframe.ui import timing_overlay as overlay

    drawn: list[tuple[str, float, float]] = []
    real = overlay.draw_at

    def label_of(text, colour, font, ratio):
        image = overlay.label_image(text, colour, font, ratio)
        labels_made.add(image.cacheKey())
        return image

    def draw_at(painter, image, x, y):
        if image.cacheKey() in labels_made:
            drawn.append((names[image.cacheKey()], x, y))
        return real(painter, image, x, y)

    labels_made: set[int] = set()
    names: dict[int, str] = {}

    def named(text, colour, font, ratio):
        image = label_of(text, colour, font, ratio)
        names[image.cacheKey()] = text
        return image

    image = QImage(int(room.width), int(room.height), QImage.Format.Format_ARGB32_Premultiplied)
    image.fill(0)
    painter = QPainter(image)
    overlay.draw_at = draw_at
    try:
        overlay.paint_markers(
            painter, markers, selected, 0.01, QFont(), overlay.diamond_image, named, room
        )
    finally:
        overlay.draw_at = real
        painter.end()
    return drawn, image


def _marker(x: float, y: float, frames: int, source: float, inserted=None):
    from holdframe.core.timing import Hold
    from holdframe.ui import timing_overlay as overlay

    at = QPointF(x, y)
    return overlay.HoldMarker(Hold(source, source, source + 0.5), at, at, frames, inserted)


def test_canvas_hold_labels_are_never_cut_at_an_edge_nor_drawn_without_their_diamond(qapp):
    """Zoomed in, a label was drawn half off the canvas's left, right or top edge, and a
    label showed with its diamond off the canvas."""
    from holdframe.ui.timing_overlay import LabelRoom

    room = LabelRoom(300, 200)
    # by the left edge: only after its diamond (before it would start off the canvas)
    drawn, _ = _painted_labels([_marker(8, 100, 15, 1.0)], room)
    assert [(t, x >= 0) for t, x, _y in drawn] == [("×15", True)]
    # right of the right edge, below the bottom or above the top: off the canvas, no label
    for x, y in ((310, 100), (100, 205), (100, -4)):
        drawn, _ = _painted_labels([_marker(x, y, 15, 1.0)], room)
        assert drawn == [], (x, y)
    # by the top (bottom) edge: moved down (up) onto the canvas, beside its diamond (it was
    # left out, the diamond whole)
    drawn, _ = _painted_labels([_marker(100, 4, 15, 1.0)], room)
    assert [(t, y) for t, _x, y in drawn] == [("×15", 0.0)]
    drawn, _ = _painted_labels([_marker(100, 197, 15, 1.0)], room)
    assert len(drawn) == 1 and drawn[0][2] < 197 and drawn[0][2] + 12 <= room.height
    # every label drawn lies inside the canvas
    many = [_marker(x, y, 3 + i, float(i)) for i, (x, y) in enumerate(
        (a, b) for a in (4, 60, 150, 296) for b in (12, 60, 190)
    )]  # fmt: skip
    drawn, _ = _painted_labels(many, room)
    assert drawn
    assert all(x >= 0 and x + 20 <= room.width and 0 <= y <= room.height for _t, x, y in drawn)


def test_canvas_hold_labels_keep_off_the_legend(qapp):
    """A label landed over the canvas's legend ("×5" over "hold (×frames)"): the legend's
    boxes are kept free, the label goes before its diamond or is left out."""
    from holdframe.ui.timing_overlay import LabelRoom

    legend = (110.0, 85.0, 260.0, 105.0)
    drawn, _ = _painted_labels([_marker(100, 100, 5, 1.0)], LabelRoom(300, 200, (legend,)))
    assert len(drawn) == 1 and drawn[0][1] < 100  # before its diamond
    wide = (40.0, 85.0, 260.0, 105.0)  # no room on either side
    drawn, _ = _painted_labels([_marker(100, 100, 5, 1.0)], LabelRoom(300, 200, (wide,)))
    assert drawn == []


def test_selecting_one_of_two_holds_inserted_at_one_pose_keeps_the_other_drawn(qapp):
    """Two holds inserted at the same pose stack; selecting either one hid the other's
    diamond (only a label and its leader were left of it)."""
    from holdframe.ui.timing_overlay import INSERTED_COLOUR, LabelRoom

    lower, upper = _marker(100, 150, 11, 2.0, inserted=0), _marker(100, 115, 11, 2.0, 1)
    _, image = _painted_labels([lower, upper], LabelRoom(300, 200), selected=2.0)

    def purple_at(y: int) -> int:
        return sum(
            1
            for dx in range(-4, 5)
            for dy in range(-4, 5)
            if image.pixelColor(100 + dx, y + dy).rgb() == INSERTED_COLOUR.rgb()
        )

    assert purple_at(150) > 10 and purple_at(115) > 10


def test_a_take_chosen_again_after_a_chart_rate_change_pins_what_it_pinned(window):
    """Edits on a take (a weight, an inserted hold, a pin), another take drawn, the chart rate
    changed, the first take chosen again: its pin had stayed where it was at the old rate and
    squeezed the weighted hold into a crawl (×6 w2.0 where the same edits read ×12)."""
    two_pause_stroke(window)
    doc = window.doc
    first, _second = inner_holds(doc)
    doc.set_hold_weight(first.source, 2.0)
    doc.insert_hold(0.2, 6)
    out_t = 0.5 * (first.end + doc.result.end)
    source = float(doc.result.warp([out_t])[0])
    doc.pin_frame(out_t, source)
    take_motion = doc.motion
    # the same edits at 12 fps, the take kept active: what the take must give back
    doc.set_chart_fps(12.0)
    expected_pins, expected = doc.timing.pins, held_frames(doc)
    doc.undo_stack.undo()
    assert doc.chart_fps == 24.0
    doc.record_take(take_motion)  # another take (the same path: only the timing differs)
    assert not doc.timing.pins
    doc.set_chart_fps(12.0)
    doc.choose_take(0)
    assert len(doc.timing.pins) == len(expected_pins) == 1
    assert doc.timing.pins[0] == pytest.approx(expected_pins[0])
    assert held_frames(doc) == expected


def test_a_pin_moved_by_a_chart_rate_change_lands_on_a_frame_showing_its_pose(window):
    """A pin at frame 64 of 24 fps, behind an inserted hold, went to 3.125 s at 12 fps: frame
    37.5, so no frame showed the pose the animator dragged there."""
    two_pause_stroke(window)
    doc = window.doc
    doc.insert_hold(0.2, 12)
    frames = doc.chart_times()
    out_t = float(frames[(len(frames) * 2 // 3) // 2 * 2])  # (on a frame of 12 fps too)
    source = float(doc.result.warp([out_t])[0]) - 0.05
    doc.pin_frame(out_t, source)
    for rate in (12.0, 30.0, 24.0):
        doc.set_chart_fps(rate)
        ((t, pinned),) = doc.timing.pins
        at = (t - doc.original.start) * rate
        assert at == pytest.approx(round(at), abs=1e-9), rate
        assert float(doc.result.warp([t])[0]) == pytest.approx(pinned, abs=1e-6)


def test_a_locked_tracks_diamond_says_it_is_locked_and_a_drag_leaves_its_weight(window):
    """On a locked track the diamond's hint offered a drag ("Drag up or down to change its
    weight") that did nothing, and the drag said nothing either."""
    from holdframe.ui.timing_overlay import marker_explanation

    two_pause_stroke(window)
    doc, canvas = window.doc, window.canvas
    first, _second = inner_holds(doc)
    doc.set_track_flag(doc.track.id, "locked", True)
    marker = next(m for m in hold_markers(canvas) if m.hold.source == first.source)
    hint = marker_explanation(doc, marker)
    assert "locked" in hint and "Drag" not in hint
    steps = [QPointF(marker.at.x(), marker.at.y() - 10 * i) for i in range(1, 7)]  # 60 px up
    press_move_release(canvas, marker.at, steps)
    assert doc.hold_weight(first.source) == 1.0
    assert "locked: unlock it to change its timing" in window.statusBar().currentMessage()


def test_the_transport_counts_the_frames_the_exports_have(window):
    """A 5.94 s shot at 12 fps read "f0 / 71" (72 frames) where its GIF, MP4 and Lottie have
    73: the last frame is the first at or after the end, and shows the end pose."""
    from holdframe.core.trajectory import frame_times

    window.open_example("stroke")
    doc = window.doc
    for rate in (24.0, 12.0):
        doc.set_chart_fps(rate)
        start, end = doc.time_range()
        assert (end - start) * rate % 1 > 0.01  # (not a whole number of frames)
        count = len(frame_times(start, end, rate))
        doc.set_playhead(end)
        assert window.transport.time_label.text().endswith(f"f{count - 1} / {count - 1}")
        doc.set_playhead(start)
        assert window.transport.time_label.text().endswith(f"f0 / {count - 1}")


def test_inserting_again_at_an_inserted_holds_pose_adds_its_frames(window):
    """A second Insert Hold at the pose of one made a second hold there (×6 and ×2 for ×7 and
    ×3); it now adds its frames to the first, one undo step."""
    two_pause_stroke(window)
    doc = window.doc
    doc.insert_hold(0.3, 7)
    doc.insert_hold(0.3, 3)
    assert doc.timing.inserted == ((0.3, 10),)
    (held,) = [h for h in doc.holds if h.inserted]
    assert frames_in(held, 0.0, doc.chart_fps) == 10
    doc.undo_stack.undo()
    assert doc.timing.inserted == ((0.3, 7),)


def test_a_one_frame_extreme_has_no_label_and_the_selected_label_keeps_off_the_legend(qapp):
    """A hollow diamond read "×1" after an insert at the end pose; a just-inserted (selected)
    hold's label was printed over the legend."""
    from holdframe.ui.timing_overlay import LabelRoom

    drawn, _ = _painted_labels([_marker(100, 100, 1, 1.0)], LabelRoom(300, 200))
    assert drawn == []
    legend = (108.0, 85.0, 200.0, 105.0)  # just after the diamond: the label goes before it
    drawn, _ = _painted_labels(
        [_marker(100, 100, 7, 1.0, inserted=0)], LabelRoom(300, 200, (legend,)), selected=1.0
    )
    assert len(drawn) == 1 and drawn[0][1] < 100


def test_the_takes_panel_opening_never_widens_the_window(window):
    """At 1024 × 700 a second take opened the Takes panel docked beside the others and the
    window grew to 1,280 px, past a screen that size: it opens over the window's right edge
    where it does not fit, docked where it does."""
    from PySide6.QtCore import QRect
    from PySide6.QtWidgets import QApplication

    window.resize(1024, 700)
    QApplication.processEvents()
    two_pause_stroke(window)
    window.doc.record_take(window.doc.motion)  # the track's second take: the panel opens
    QApplication.processEvents()
    dock = window.takes_dock
    assert dock.isVisible() and dock.isFloating() and window.width() == 1024
    assert QRect(window.geometry()).contains(dock.geometry())
    # where it fits (View ▸ Takes), docked beside the panels as before
    dock.hide()
    dock.setFloating(False)
    window.resize(1400, 700)
    QApplication.processEvents()
    window.takes_action.trigger()
    QApplication.processEvents()
    assert dock.isVisible() and not dock.isFloating() and window.width() == 1400
