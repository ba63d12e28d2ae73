"""Path mode, Perform, capture speed and takes in the editor, driven by real mouse and pen events
on the canvas (issue 19): each edit keeps the timing, is one undo step and is filtered live."""

import json

import numpy as np
import pytest
from PySide6.QtCore import QEvent, QPointF, Qt
from PySide6.QtWidgets import QApplication

from holdframe.core.path_edit import arc_lengths, closest_on_path, point_at
from holdframe.resources import asset
from tests.ui.events import draw_pen_stroke, draw_stroke, send_mouse

SCHEMA = json.loads(asset("timed-path.schema.json").read_text())


def widget_at(canvas, xy) -> tuple[float, float]:
    p = canvas.to_widget(float(xy[0]), float(xy[1]))
    return p.x(), p.y()


def straight_track(window, y: float = 300.0):
    """A stroke drawn with real mouse events: left to right at constant speed, 1.2 s."""
    canvas = window.canvas
    xs = np.linspace(150, 750, 121)
    pts = [widget_at(canvas, (x, y)) for x in xs]
    draw_stroke(canvas, pts, [20_000 + 10 * i for i in range(len(pts))])
    return window.doc


def take_along(canvas, path_xy, fractions, times_ms, off=2.5):
    """Widget points of a rough take at arc ``fractions`` of the path, ``off`` px off it."""
    s_of = arc_lengths(path_xy)
    pts = point_at(path_xy, s_of, np.asarray(fractions) * s_of[-1]) + off
    return [widget_at(canvas, p) for p in pts], [int(t) for t in times_ms]


def test_path_edit_pull_moves_the_path_with_its_falloff_and_keeps_the_timing(window, qtbot):
    doc = window.doc
    window.open_example("wave")
    before = doc.motion
    traj = before.trajectory
    qtbot.keyClick(window.canvas, Qt.Key.Key_P)  # Edit ▸ Path Mode
    assert window.path_tools.path_mode and window.path_action.isChecked()
    window.path_bar.radius.setValue(80)
    canvas = window.canvas
    i = len(traj) // 2
    start = widget_at(canvas, traj.points[i])
    scale = canvas.scale()
    send_mouse(canvas, QEvent.Type.MouseButtonPress, QPointF(*start), 1000)
    results = []
    for k in range(1, 11):
        send_mouse(canvas, QEvent.Type.MouseMove, QPointF(start[0], start[1] - 4 * k), 1000 + k)
        results.append(doc.result)
    send_mouse(canvas, QEvent.Type.MouseButtonRelease, QPointF(start[0], start[1] - 40), 1020)
    after = doc.motion.trajectory
    assert np.array_equal(after.t, traj.t)  # every timestamp
    moved = after.points - traj.points
    s = arc_lengths(traj.points)
    s0, _ = closest_on_path(traj.points, traj.points[i])
    assert moved[i, 1] == pytest.approx(-40 / scale, abs=0.5 / scale)
    assert np.all(moved[np.abs(s - s0) >= 80] == 0)  # beyond the falloff, nothing
    assert len({id(r) for r in results}) == 10  # the filter ran live on every move
    assert doc.result.original is doc.motion.trajectory
    # (a pull, a redraw or a smoothing said nothing when it worked)
    assert window.statusBar().currentMessage().startswith("Pulled the path")
    # the whole drag is one undo step
    doc.undo_stack.undo()
    assert doc.motion is before
    # a click without a move pulls nothing: no undo step, nothing unsaved, nothing said
    count = doc.undo_stack.count()
    window.statusBar().clearMessage()
    send_mouse(canvas, QEvent.Type.MouseButtonPress, QPointF(*start), 2000)
    send_mouse(canvas, QEvent.Type.MouseButtonRelease, QPointF(*start), 2001)
    assert doc.motion is before and doc.undo_stack.count() == count
    assert window.statusBar().currentMessage() == ""


def test_a_path_edit_lets_go_of_timing_edits_that_name_what_it_removed(window, qtbot, tmp_path):
    """A weight on an extreme the smoothing took away was kept: the editor saved a file that
    `holdframe retime` refused (names no hold or extreme). It is let go, said so, and undone."""
    from holdframe.cli import main

    doc = window.doc
    window.open_example("stroke")
    corner = next(h for h in doc.holds if h.length == 0 and h.source > 0.1)  # a passing turn
    held = next(h for h in doc.holds if h.length > 0)
    doc.set_hold_weight(corner.source, 2.0)
    doc.set_hold_weight(held.source, 1.5)
    window.path_bar.radius.setValue(40)
    qtbot.mouseClick(window.path_bar.smooth_button, Qt.MouseButton.LeftButton)
    assert [w for w, _ in doc.timing.weights] == [held.source]  # the turn's weight let go
    said = window.statusBar().currentMessage()
    assert "1 timing edit naming a hold or pose the path no longer has: let go" in said
    path = tmp_path / "smoothed.json"
    assert window.save_to(path)
    assert main(["retime", str(path), "-o", str(tmp_path / "out.json")]) == 0
    doc.undo_stack.undo()
    assert len(doc.timing.weights) == 2


def test_pull_draws_its_handle_where_the_pointer_holds_the_path(window, qtbot):
    """Mid-drag the handle and its ring stayed ~50 px back along the path (found on the pulled
    path at the arc length pressed on the old one) until the release."""
    from PySide6.QtGui import QColor

    from holdframe.ui import theme

    doc = window.doc
    window.open_example("wave")
    traj = doc.motion.trajectory
    qtbot.keyClick(window.canvas, Qt.Key.Key_P)
    window.path_bar.radius.setValue(80)
    canvas = window.canvas
    start = widget_at(canvas, traj.points[len(traj) // 2])
    send_mouse(canvas, QEvent.Type.MouseButtonPress, QPointF(*start), 1000)
    for k in range(1, 11):  # sideways, well off the path
        send_mouse(
            canvas, QEvent.Type.MouseMove, QPointF(start[0] + 7 * k, start[1] - 7 * k), 1000 + k
        )
    window.path_tools.overlay.repaint()
    image = window.path_tools.overlay.grab().toImage()
    ratio = image.devicePixelRatio()
    held = QPointF(start[0] + 70, start[1] - 70)
    dot = image.pixelColor(round(held.x() * ratio), round(held.y() * ratio))
    key = QColor(theme.KEY)
    assert (
        abs(dot.red() - key.red()) + abs(dot.green() - key.green()) + abs(dot.blue() - key.blue())
        < 60
    )
    send_mouse(canvas, QEvent.Type.MouseButtonRelease, held, 1020)


def test_smooth_path_button_keeps_timestamps_and_moves_no_point_past_the_radius(window, qtbot):
    doc = window.doc
    window.open_example("stroke")
    traj = doc.motion.trajectory
    window.path_bar.radius.setValue(25)
    qtbot.mouseClick(window.path_bar.smooth_button, Qt.MouseButton.LeftButton)
    out = doc.motion.trajectory
    assert window.statusBar().currentMessage().startswith("Smoothed the path within 25 px")
    assert np.array_equal(out.t, traj.t)
    assert np.hypot(*(out.points - traj.points).T).max() <= 25 + 1e-9
    assert not np.array_equal(out.points, traj.points)
    # the example edited is still the example (it became "Untitled"); a stroke over it is not
    assert window.display_name() == "Example: stroke"
    assert doc.undo_stack.undoText() == "Smooth Path"
    doc.undo_stack.undo()
    assert doc.motion.trajectory is traj
    draw_stroke(window.canvas, [(200 + 5 * i, 300.0) for i in range(40)], list(range(0, 400, 10)))
    assert window.display_name() == "Untitled"


def test_redraw_a_section_with_real_mouse_events(window, qtbot):
    doc = straight_track(window)
    traj = doc.motion.trajectory
    tools = window.path_tools
    tools.set_path_mode(True)
    qtbot.mouseClick(window.path_bar.tool_buttons["redraw"], Qt.MouseButton.LeftButton)
    assert tools.tool == "redraw"
    canvas = window.canvas
    xs = np.linspace(300, 600, 40)
    bump = [widget_at(canvas, (x, 303 - 90 * np.sin(np.pi * (x - 300) / 300))) for x in xs]
    draw_stroke(canvas, bump, [40_000 + 15 * i for i in range(len(bump))])
    out = doc.motion.trajectory
    assert set(traj.t.tolist()) <= set(out.t.tolist())  # every timestamp kept
    assert out.points[:, 1].min() < 300 - 80  # the stretch took the bump's shape
    assert out.duration == traj.duration
    outside = (traj.points[:, 0] < 295) | (traj.points[:, 0] > 605)
    kept = np.isin(out.t, traj.t[outside])
    assert np.array_equal(out.points[kept], traj.points[outside])
    assert doc.undo_stack.undoText() == "Redraw Path"
    assert window.statusBar().currentMessage().startswith("Redrew a stretch of the path")


def test_redraw_that_misses_the_path_says_so_and_changes_nothing(window, qtbot):
    doc = straight_track(window)
    before = doc.motion
    window.path_tools.set_path_mode(True)
    window.path_tools.set_tool("redraw")
    canvas = window.canvas
    pts = [widget_at(canvas, (x, 450)) for x in np.linspace(300, 600, 20)]
    draw_stroke(canvas, pts, [50_000 + 15 * i for i in range(20)])
    assert doc.motion is before
    # in the px on screen the README gives (it said 38.5 px: sheet px at this zoom)
    said = window.statusBar().currentMessage()
    away = round((450 - 300) * canvas.scale())
    assert said == (
        "Redraw: start the stroke on the path (within 24 px of it on screen; it was "
        f"{away} px away)"
    )


def test_perform_of_part_of_the_path_says_it_was_stretched(window, qtbot):
    """A take that stopped two thirds of the way was stretched over the whole path without a
    word (the status bar said only how long it was)."""
    doc = straight_track(window)
    path = doc.motion.trajectory
    window.path_tools.set_performing(True)
    times = np.arange(0, 1001, 10)
    pts, stamps = take_along(window.canvas, path.points, times / 1000 * 0.64, 70_000 + times)
    draw_stroke(window.canvas, pts, stamps)
    said = window.statusBar().currentMessage()
    assert said.startswith("Performed: a take of 1.00 s; it covered 6")  # (64 % of the path)
    assert said.endswith("% of the path, stretched to all of it")
    window.path_tools.set_performing(True)
    pts, stamps = take_along(window.canvas, path.points, times / 1000, 80_000 + times)
    draw_stroke(window.canvas, pts, stamps)
    assert "covered" not in window.statusBar().currentMessage()  # the whole path: as drawn


def test_perform_with_real_mouse_events_times_the_track_and_keeps_a_take(window, qtbot):
    doc = straight_track(window)
    path = doc.motion.trajectory
    assert len(doc.track.takes) == 1  # the recording is the first take
    qtbot.keyClick(window.canvas, Qt.Key.Key_P, Qt.KeyboardModifier.ShiftModifier)  # Perform…
    assert window.path_tools.performing
    canvas = window.canvas
    # fast to a third, a pause of 0.5 s, then slowly to the end: 2.0 s in all
    times = np.arange(0, 2001, 10)
    frac = np.interp(times, [0, 400, 900, 2000], [0, 1 / 3, 1 / 3, 1])
    pts, stamps = take_along(canvas, path.points, frac, 60_000 + times)
    draw_stroke(canvas, pts, stamps)
    assert not window.path_tools.performing  # one take per Perform
    track = doc.track
    assert [t.how for t in track.takes] == ["record", "perform"] and track.active_take == 1
    out = track.motion.trajectory
    assert out.duration == pytest.approx(2.0, abs=1e-6)
    assert max(closest_on_path(path.points, p)[1] for p in out.points) <= 1e-6
    resting = (out.t >= 0.42) & (out.t <= 0.88)
    assert np.ptp(out.points[resting], axis=0).max() == 0  # the pause is a hold
    assert doc.result.original is out  # and the filter retimed the performed motion
    assert window.takes_dock.isVisible()  # the second take shows the takes panel
    # … with the new take selected: Delete right after a bad take deleted an older one
    assert window.takes_panel.table.currentRow() == 1
    window.takes_action.trigger()  # closed by hand, it stays closed through other edits
    doc.rename_track(doc.current_id, "retaken")
    window.panel.sigma_s.spin.setValue(250)
    doc.wait_for_figures()
    assert not window.takes_dock.isVisible()
    doc.duplicate_track(doc.current_id)  # a duplicate brings its takes: no take was given
    assert len(doc.track.takes) == 2 and not window.takes_dock.isVisible()
    doc.undo_stack.undo()
    for _ in range(3):
        doc.undo_stack.undo()
    assert doc.motion.trajectory is path and len(doc.track.takes) == 1
    doc.undo_stack.redo()  # the second take back: an undo and a redo leave the panel as it is
    assert len(doc.track.takes) == 2 and not window.takes_dock.isVisible()


@pytest.mark.parametrize(("label", "speed"), [("¼×", 0.25), ("2×", 2.0)])
def test_capture_speed_scales_a_recording_and_a_performance(window, qtbot, label, speed):
    window.path_bar.speed.setCurrentText(label)
    assert window.doc.capture_speed == speed
    doc = straight_track(window)
    take = doc.track.takes[-1]
    assert take.speed == speed
    assert doc.motion.trajectory.duration == pytest.approx(1.2 * speed)
    window.path_tools.set_performing(True)
    times = np.arange(0, 1001, 10)
    pts, stamps = take_along(window.canvas, doc.motion.trajectory.points, times / 1000, times)
    draw_stroke(window.canvas, pts, stamps)
    assert doc.motion.trajectory.duration == pytest.approx(1.0 * speed)
    assert doc.track.takes[-1].speed == speed


def test_perform_with_pressure_holds_lengthens_a_pressed_pause(window, qtbot):
    doc = straight_track(window)
    path = doc.motion.trajectory.points
    qtbot.mouseClick(window.path_bar.emphasis, Qt.MouseButton.LeftButton)
    assert window.path_tools.emphasis > 0
    window.path_tools.set_performing(True)
    times = np.arange(0, 1501, 10)
    frac = np.interp(times, [0, 500, 1000, 1500], [0, 0.5, 0.5, 1])
    pts, stamps = take_along(window.canvas, path, frac, 70_000 + times)
    pressure = np.where((times > 500) & (times < 1000), 0.95, 0.3)
    # a pen at rest reports its pressure without moving: the pause is a run of one position
    draw_pen_stroke(window.canvas, pts, stamps, pressure.tolist())
    out = doc.motion.trajectory
    assert out.duration > 1.5 + 0.3  # the pressed pause grew


def test_retake_panel_lists_uses_and_ghosts_takes(window, qtbot):
    least = window.takes_panel.table.minimumWidth()  # (before any take)
    doc = straight_track(window, 250.0)
    straight_track(window, 350.0)  # a second stroke: a retake of the same track
    track = doc.track
    assert len(doc.tracks) == 1 and len(track.takes) == 2 and track.active_take == 1
    panel = window.takes_panel
    assert panel.table.rowCount() == 2
    assert panel.table.item(1, 0).text() == "▶"
    assert panel.table.item(0, 1).text() == "1 drawn"
    assert panel.table.item(0, 2).text() == f"{track.takes[0].duration:.2f}"
    # shown in its dock, no column is cut: each as wide as its widest text
    assert window.takes_dock.isVisible()
    QApplication.processEvents()
    metrics = panel.table.fontMetrics()
    for column in range(panel.table.columnCount()):
        widest = max(
            metrics.horizontalAdvance(panel.table.item(r, column).text()) for r in range(2)
        )
        assert panel.table.columnWidth(column) >= widest, column
    assert panel.table.viewport().width() >= panel.table.horizontalHeader().length()
    # … and as wide as before its takes came (a panel that grew moved the canvas under the hand)
    assert panel.table.minimumWidth() == least
    # double-click the first: it becomes the track's motion (one undo step)
    rect = panel.table.visualItemRect(panel.table.item(0, 1))
    qtbot.mouseClick(panel.table.viewport(), Qt.MouseButton.LeftButton, pos=rect.center())
    qtbot.mouseDClick(panel.table.viewport(), Qt.MouseButton.LeftButton, pos=rect.center())
    assert doc.track.active_take == 0 and doc.motion is track.takes[0].motion
    assert doc.result.original is doc.motion.trajectory
    assert panel.table.item(0, 0).text() == "▶"
    # ghost the other: it plays beside the active one on the canvas
    panel.table.setCurrentCell(1, 1)
    qtbot.mouseClick(panel.ghost_button, Qt.MouseButton.LeftButton)
    index, result = doc.ghost()
    assert index == 1
    doc.set_playhead(0.6)
    QApplication.processEvents()
    pose = result.at(0.6)[0]
    assert pose[1] == pytest.approx(350.0, abs=1.0)  # the second stroke's path
    image = window.path_tools.overlay.grab().toImage()
    x, y = widget_at(window.canvas, pose)
    ring = window.canvas.sprite.size * 0.58 * min(max(window.canvas.scale(), 0.6), 1.6)
    found = any(
        image.pixelColor(int(x + dx), int(y)).red() > 80
        and image.pixelColor(int(x + dx), int(y)).alpha() > 0
        for dx in np.arange(ring - 3, ring + 4)
    )
    assert found, "the ghost's ring is drawn where the other take is"
    window.undo_action.trigger()  # Ctrl+Z: the choice undone
    assert doc.track.active_take == 1
    # … and nothing still says it was made: the status bar says what was undone, the take
    # made active again is the one selected
    assert window.statusBar().currentMessage() == "Undid: Choose Take 1"
    assert panel.table.currentRow() == 1
    window.redo_action.trigger()
    assert window.statusBar().currentMessage() == "Redid: Choose Take 1"
    assert panel.table.currentRow() == 0


def test_a_locked_tracks_take_double_clicked_is_refused_in_the_status_bar(window, qtbot):
    """It opened a modal warning box (no_dialogs fails the test if one opens)."""
    doc = straight_track(window, 250.0)
    straight_track(window, 350.0)
    doc.set_track_flag(doc.current_id, "locked", True)
    panel = window.takes_panel
    rect = panel.table.visualItemRect(panel.table.item(0, 1))
    qtbot.mouseClick(panel.table.viewport(), Qt.MouseButton.LeftButton, pos=rect.center())
    qtbot.mouseDClick(panel.table.viewport(), Qt.MouseButton.LeftButton, pos=rect.center())
    assert doc.track.active_take == 1
    assert "is locked" in window.statusBar().currentMessage()


def test_deleting_the_active_take_shows_the_one_before_it(window, qtbot):
    doc = straight_track(window, 250.0)
    straight_track(window, 350.0)  # a retake: take 2 active
    first, second = doc.track.takes
    panel = window.takes_panel
    panel.table.setCurrentCell(1, 1)
    qtbot.mouseClick(panel.delete_button, Qt.MouseButton.LeftButton)
    track = doc.track
    assert track.takes == (first,) and track.active_take == 0
    assert doc.motion is first.motion  # what plays is a take the track still has
    assert panel.table.item(0, 0).text() == "▶"
    doc.undo_stack.undo()
    assert doc.track.takes == (first, second) and doc.motion is second.motion


def test_retake_of_an_opened_motion_keeps_the_motion_it_had(window, qtbot):
    window.open_example("wave")
    doc = window.doc
    before = doc.motion
    assert doc.track.takes == ()
    straight_track(window)
    track = doc.track
    assert len(track.takes) == 2 and track.takes[0].motion is before
    assert track.active_take == 1 and track.motion is track.takes[1].motion
    window.takes_panel.use(0)
    assert doc.motion is before


def test_retake_takes_are_saved_and_opened_again(window, qtbot, tmp_path):
    import jsonschema

    doc = straight_track(window)
    window.path_tools.set_performing(True)
    times = np.arange(0, 1001, 10)
    pts, stamps = take_along(window.canvas, doc.motion.trajectory.points, times / 1000, times)
    draw_stroke(window.canvas, pts, stamps)
    path = tmp_path / "takes.json"
    assert window.save_to(path)
    data = json.loads(path.read_text())
    jsonschema.validate(data, SCHEMA)
    saved = data["tracks"][0]
    assert [t["how"] for t in saved["takes"]] == ["record", "perform"]
    assert saved["active_take"] == 1
    window.doc.load(path)
    track = window.doc.track
    assert len(track.takes) == 2 and track.active_take == 1
    assert track.takes[1].motion.trajectory.duration == pytest.approx(1.0)
    assert window.takes_panel.table.rowCount() == 2


def test_retake_keeps_the_path_fixes_and_timing_edits_of_the_take_left(window, qtbot, tmp_path):
    """Choosing another take and then this one again gave back the take as first drawn: a
    pull and a hold weight made on it were gone (only undo had them)."""
    import jsonschema

    doc = straight_track(window)
    first = doc.motion
    doc.smooth_path(40.0)  # a path fix on take 1 …
    doc.insert_hold(0.6, 12)  # … and a timing edit
    fixed, edits = doc.motion, doc.timing
    assert fixed is not first and edits.inserted
    straight_track(window, y=420.0)  # take 2
    assert doc.track.active_take == 1 and doc.timing.inserted == ()
    window.takes_panel.use(0)
    assert doc.motion is fixed and doc.timing == edits
    assert window.statusBar().currentMessage().startswith("Using take 1")
    window.takes_panel.use(1)
    path = tmp_path / "takes.json"
    assert window.save_to(path)
    jsonschema.validate(json.loads(path.read_text()), SCHEMA)
    doc.load(path)
    window.takes_panel.use(0)
    np.testing.assert_array_equal(doc.motion.trajectory.points, fixed.trajectory.points)
    assert doc.timing == edits
    doc.undo_stack.undo()  # one step: back on take 2, as it was
    assert doc.track.active_take == 1 and doc.timing.inserted == ()


def test_perform_ends_with_esc_anywhere_and_with_a_new_document(window, qtbot):
    """Esc did not end Perform once the tracks list had the keyboard, and File ▸ New Keyframe
    Animation left Perform waiting: it ate every click meant for a key."""
    from PySide6.QtCore import QPoint

    doc = straight_track(window)
    tools = window.path_tools
    tools.set_performing(True)
    table = window.tracks_panel.table
    table.setFocus()
    qtbot.keyClick(table, Qt.Key.Key_Escape)
    assert not tools.performing
    tools.set_performing(True)
    doc.undo_stack.setClean()  # (no question before the new document)
    window.new_keyframes()
    assert not tools.performing and not tools.path_mode
    qtbot.mouseClick(window.canvas, Qt.MouseButton.LeftButton, pos=QPoint(200, 200))
    assert len(window.canvas.pending_keys) == 1  # the click placed a key


def test_path_edit_refuses_a_locked_track_and_keyframes(window, qtbot):
    doc = straight_track(window)
    doc.set_track_flag(doc.current_id, "locked", True)
    before = doc.motion
    qtbot.mouseClick(window.path_bar.smooth_button, Qt.MouseButton.LeftButton)
    assert doc.motion is before
    assert "locked" in window.statusBar().currentMessage()
    doc.undo_stack.setClean()  # no "save the changes?" before the new document
    window.new_keyframes()
    for x in (200, 400, 600):
        qtbot.mouseClick(
            window.canvas, Qt.MouseButton.LeftButton, pos=window.canvas.to_widget(x, 300).toPoint()
        )
    keys = window.doc.motion
    assert keys.kind == "keyframes"
    qtbot.mouseClick(window.path_bar.smooth_button, Qt.MouseButton.LeftButton)
    assert window.doc.motion is keys
    assert "Keyframe mode" in window.statusBar().currentMessage()


def test_perform_on_keyframes_times_the_keys(window, qtbot):
    window.new_keyframes()
    canvas = window.canvas
    for x in (200, 450, 700):
        qtbot.mouseClick(canvas, Qt.MouseButton.LeftButton, pos=canvas.to_widget(x, 300).toPoint())
    doc = window.doc
    path = doc.motion.trajectory.points
    window.path_tools.set_performing(True)
    assert not canvas.keyframe_mode
    times = np.arange(0, 2001, 10)
    frac = np.interp(times, [0, 1500, 2000], [0, 0.5, 1])
    pts, stamps = take_along(canvas, path, frac, 90_000 + times)
    draw_stroke(canvas, pts, stamps)
    m = doc.motion
    assert m.kind == "keyframes"
    assert m.key_times[1] == pytest.approx(1.5, abs=0.05)
    assert m.key_times[2] == pytest.approx(2.0, abs=0.05)
    # the takes: the keys as placed, then the performance
    table = window.takes_panel.table
    assert [table.item(row, 1).text() for row in range(table.rowCount())] == [
        "1 keyed",
        "2 performed",
    ]


def test_perform_a_capture_along_its_root_seen_from_above(window, qtbot):
    window.open_capture_example("walk")
    doc = window.doc
    # a capture's figures are measured in a worker process: each is waited for, so none is
    # left running for the tests after this one
    doc.wait_for_figures()
    bvh = doc.motion.bvh
    tools = window.path_tools
    qtbot.keyClick(window.canvas, Qt.Key.Key_P, Qt.KeyboardModifier.ShiftModifier)
    assert tools.performing
    root, corner, k = tools._root_map()  # where the root path is drawn over the figures
    sheet = (root - corner) * k
    times = np.arange(0, 2501, 10)
    pts, stamps = take_along(window.canvas, sheet, times / 2500, 5_000 + times)
    draw_stroke(window.canvas, pts, stamps)
    m = doc.motion
    assert m.kind == "mocap" and m.bvh.frame_time == bvh.frame_time
    assert 2.5 <= m.trajectory.duration <= 2.5 + bvh.frame_time + 1e-9
    assert [t.how for t in doc.track.takes] == ["record", "perform"]
    doc.wait_for_figures()


def test_path_edit_mode_and_the_canvas_modes_exclude_each_other(window, qtbot):
    window.open_example("stroke")
    tools = window.path_tools
    tools.set_path_mode(True)
    assert "Path mode" in window.mode_label.text()
    qtbot.keyClick(window.canvas, Qt.Key.Key_R)  # Retime mode
    assert window.canvas.retime_mode and not tools.path_mode
    qtbot.keyClick(window.canvas, Qt.Key.Key_P)
    assert tools.path_mode and not window.canvas.retime_mode
    window.takes_action.trigger()
    assert window.takes_dock.isVisible()
    # Esc leaves Perform, then Path mode
    qtbot.keyClick(window.canvas, Qt.Key.Key_P, Qt.KeyboardModifier.ShiftModifier)
    assert tools.performing and not tools.path_mode
    window.canvas.setFocus()
    qtbot.keyClick(window.canvas, Qt.Key.Key_Escape)
    assert not tools.performing
    tools.set_path_mode(True)
    qtbot.keyClick(window.canvas, Qt.Key.Key_Escape)
    assert not tools.path_mode


def test_a_performance_over_timing_edits_says_they_stay_with_the_take_before(window, qtbot):
    """Perform dropped the weight, inserted hold and pin from view without a word (they are
    kept on the take before it)."""
    doc = straight_track(window)
    path = doc.motion.trajectory
    doc.insert_hold(float(path.t[len(path.t) // 2]), 6)
    assert not doc.timing.empty
    window.path_tools.set_performing(True)
    times = np.arange(0, 1001, 10)
    pts, stamps = take_along(window.canvas, path.points, times / 1000, 90_000 + times)
    draw_stroke(window.canvas, pts, stamps)
    assert doc.timing.empty
    said = window.statusBar().currentMessage()
    assert said.startswith("Performed: a take of 1.00 s")
    assert said.endswith("the timing edits stay with the take before it (Takes)")
