"""The editor with several tracks, driven by real mouse and key events: the tracks panel, the
scene timeline, every track on the canvas, zoom and pan, the background, undo of every track
edit, and saving and opening scenes."""

import itertools
import json

import numpy as np
import pytest
from PySide6.QtCore import QPoint, QPointF, QRect, QRectF, Qt
from PySide6.QtGui import QColor, QIcon, QImage, QPainter
from PySide6.QtWidgets import QApplication, QDialog

from holdframe.core.timed_path import load_timed_path
from holdframe.resources import asset
from holdframe.scene.model import MAX_NAME_CHARS
from holdframe.ui import theme
from holdframe.ui.canvas import LEGEND_ROOM, PAPER_COLOUR
from holdframe.ui.tracks_panel import LOCK, NAME, SHOW, SOLO, START, CopyTimingDialog
from tests.ui.events import draw_stroke, send_mouse, wheel_event

SCHEMA = json.loads(asset("timed-path.schema.json").read_text())


def stroke(window, y: float, t0: int = 10_000) -> None:
    """Draw a left-to-right stroke at widget height ``y`` with real mouse events."""
    xs = np.linspace(120, 520, 60)
    draw_stroke(
        window.canvas, [(x, y + 20 * np.sin(x / 60)) for x in xs], [t0 + 12 * i for i in range(60)]
    )


def click_cell(qtbot, table, row: int, column: int, double: bool = False) -> None:
    rect = table.visualItemRect(table.item(row, column))
    if column in (SHOW, LOCK, SOLO):  # the check box sits at the cell's left
        pos = QPoint(rect.left() + 10, rect.center().y())
    else:
        pos = rect.center()
    viewport = table.viewport()
    qtbot.mouseClick(viewport, Qt.MouseButton.LeftButton, pos=pos)
    if double:  # a double-click is a click and then the double-click event (as a mouse sends)
        qtbot.mouseDClick(viewport, Qt.MouseButton.LeftButton, pos=pos)


def editor_of(table):
    """The line edit the table opened on its cell (a child of its viewport)."""
    from PySide6.QtWidgets import QLineEdit

    editors = [e for e in table.viewport().findChildren(QLineEdit) if e.isVisible()]
    assert len(editors) == 1, editors
    return editors[0]


def three_tracks(window, qtbot):
    """The example stroke, then two tracks added with the panel's Add and a stroke each."""
    window.open_example("stroke")
    panel = window.tracks_panel
    for y, t0 in ((180.0, 50_000), (330.0, 90_000)):
        qtbot.mouseClick(panel.add_button, Qt.MouseButton.LeftButton)
        assert window.canvas.record_new_track
        stroke(window, y, t0)
    return window.doc


def test_track_added_by_recording_a_new_stroke(window, qtbot):
    doc = three_tracks(window, qtbot)
    assert [t.name for t in doc.tracks] == ["stroke", "stroke 2", "stroke 3"]
    assert doc.current_id == doc.tracks[-1].id  # the new track is current
    assert window.tracks_panel.table.rowCount() == 3
    # the panel shows the top of the stack first
    assert window.tracks_panel.table.item(0, NAME).text() == "stroke 3"
    # a stroke without Add replaces the current track's motion (one track stays one track)
    before = doc.track.motion
    stroke(window, 260.0, 130_000)
    assert len(doc.tracks) == 3 and doc.track.motion is not before
    for _ in range(3):  # undo the replacement and both additions
        doc.undo_stack.undo()
    assert [t.name for t in doc.tracks] == ["stroke"]


def test_track_panel_edits_are_each_one_undo_step(window, qtbot):
    doc = three_tracks(window, qtbot)
    table = window.tracks_panel.table
    states = [doc.scene]

    def step(action):
        action()
        QApplication.processEvents()
        assert doc.scene is not states[-1]
        states.append(doc.scene)

    step(lambda: click_cell(qtbot, table, 1, SHOW))  # hide "stroke 2"
    assert not doc.scene.named("stroke 2").visible
    step(lambda: click_cell(qtbot, table, 2, LOCK))  # lock "stroke"
    assert doc.scene.named("stroke").locked
    step(lambda: click_cell(qtbot, table, 0, SOLO))  # solo "stroke 3"
    assert [t.name for t in doc.shown_tracks()] == ["stroke 3"]

    def rename():
        click_cell(qtbot, table, 0, NAME, double=True)
        editor = editor_of(table)
        editor.selectAll()
        qtbot.keyClicks(editor, "ball")
        qtbot.keyClick(editor, Qt.Key.Key_Return)
        QApplication.processEvents()  # the delegate commits on the next turn of the loop

    step(rename)
    assert doc.track.name == "ball"

    def move_up():  # select "stroke" (bottom row) and move it up one place
        click_cell(qtbot, table, 2, NAME)
        qtbot.mouseClick(window.tracks_panel.up_button, Qt.MouseButton.LeftButton)

    step(move_up)
    assert [t.name for t in doc.tracks] == ["stroke 2", "stroke", "ball"]
    step(lambda: qtbot.mouseClick(window.tracks_panel.duplicate_button, Qt.MouseButton.LeftButton))
    assert [t.name for t in doc.tracks] == ["stroke 2", "stroke", "stroke copy", "ball"]
    assert doc.track.name == "stroke copy" and doc.track.motion is doc.scene.named("stroke").motion
    step(lambda: qtbot.mouseClick(window.tracks_panel.delete_button, Qt.MouseButton.LeftButton))
    assert [t.name for t in doc.tracks] == ["stroke 2", "stroke", "ball"]
    # Ctrl+Z walks back through every one of them
    window.canvas.setFocus()
    for expected in reversed(states[:-1]):
        qtbot.keyClick(window.canvas, Qt.Key.Key_Z, Qt.KeyboardModifier.ControlModifier)
        assert [(t.name, t.visible, t.locked, t.solo) for t in doc.tracks] == [
            (t.name, t.visible, t.locked, t.solo) for t in expected.tracks
        ]


@pytest.mark.parametrize("where", ["table", "canvas"])
def test_track_f2_renames_the_current_track(window, qtbot, where):
    doc = three_tracks(window, qtbot)
    table = window.tracks_panel.table
    if where == "table":
        click_cell(qtbot, table, 1, NAME)
    target = table if where == "table" else window.canvas
    target.setFocus()
    qtbot.keyClick(target, Qt.Key.Key_F2)  # (one shortcut owns it: two made it ambiguous)
    editor = editor_of(table)
    editor.selectAll()
    qtbot.keyClicks(editor, "shadow")
    qtbot.keyClick(editor, Qt.Key.Key_Return)
    QApplication.processEvents()
    assert doc.track.name == "shadow"


def type_name(qtbot, table, row: int, text: str) -> None:
    """Rename the track in ``row`` as a user does: click it, F2, type, Return."""
    click_cell(qtbot, table, row, NAME)
    qtbot.keyClick(table, Qt.Key.Key_F2)
    editor = editor_of(table)
    editor.selectAll()
    qtbot.keyClicks(editor, text)
    qtbot.keyClick(editor, Qt.Key.Key_Return)
    QApplication.processEvents()  # the delegate commits on the next turn of the loop


def test_track_renamed_to_a_name_another_has_gets_a_number(window, qtbot):
    """Two tracks of one name could not be told apart (``--track`` refused the name, the CSV's
    track column repeated it): a taken name gets a number, as a Blender object's does."""
    doc = three_tracks(window, qtbot)
    table = window.tracks_panel.table
    type_name(qtbot, table, 0, "stroke 2")  # the top track, "stroke 3"
    assert [t.name for t in doc.tracks] == ["stroke", "stroke 2", "stroke 3"]
    assert table.item(0, NAME).text() == "stroke 3"  # (its own name is no other's)
    doc.rename_track(doc.tracks[2].id, "stroke")
    assert doc.tracks[2].name == "stroke 3"
    doc.rename_track(doc.tracks[1].id, "stroke")
    assert [t.name for t in doc.tracks] == ["stroke", "stroke 2", "stroke 3"]
    doc.rename_track(doc.tracks[2].id, "x" * MAX_NAME_CHARS)
    doc.rename_track(doc.tracks[1].id, "x" * MAX_NAME_CHARS)
    assert doc.tracks[1].name == "x" * (MAX_NAME_CHARS - 2) + " 2"
    doc.undo_stack.undo()
    assert doc.tracks[1].name == "stroke 2"


def test_track_names_a_file_shares_are_numbered_on_open(window, tmp_path):
    doc = window.doc
    window.open_example("stroke")
    doc.duplicate_track(doc.current_id)
    path = tmp_path / "twins.json"
    assert window.save_to(path)
    data = json.loads(path.read_text())
    data["tracks"][1]["name"] = data["tracks"][0]["name"]  # as a hand-edited file may have
    path.write_text(json.dumps(data))
    assert window.open_file(path, ask=False)
    assert [t.name for t in doc.tracks] == ["stroke", "stroke 2"]
    assert "tracks[1] 'stroke' reads as 'stroke 2'" in window.statusBar().currentMessage()


def test_track_box_grows_to_show_every_track_whole(window, qtbot):
    """At four tracks the list showed three rows and the timeline's bars were too thin for
    their names; the box above the filter panel now grows for them (up to five)."""
    from holdframe.ui.track_timeline import ROW

    window.resize(1215, 745)
    doc = three_tracks(window, qtbot)
    doc.duplicate_track(doc.current_id)
    qtbot.wait(50)  # (the box is fitted once the scene's change is through)
    assert window.tracks_panel.table.verticalScrollBar().maximum() == 0  # every row shows
    assert window.track_timeline.row_height() == ROW
    assert window.right_splitter.sizes()[1] > 300  # the filter panel keeps most of the column


def test_track_box_with_a_background_still_shows_five_tracks_whole(window, qtbot, tmp_path):
    """With a background's opacity row under the list, five tracks showed 4½ rows while the
    timeline beside it had room to spare: the timeline takes a full row per track, no more."""
    from holdframe.scene.model import Scene, Track

    image = QImage(40, 30, QImage.Format.Format_RGB32)
    image.fill(QColor("#cde"))
    image.save(str(tmp_path / "bg.png"))
    window.resize(1400, 860)
    qtbot.wait(20)
    doc = window.doc
    stroke = load_timed_path(asset("examples/stroke.json")).original
    from holdframe.motion import Motion

    doc.replace_with(
        Scene(tuple(Track(name=f"s{i}", motion=Motion(stroke)) for i in range(5))), None
    )
    assert window.load_background(tmp_path / "bg.png")
    qtbot.wait(50)
    table = window.tracks_panel.table
    assert table.verticalScrollBar().maximum() == 0  # every row shows
    rows = table.viewport().height() / table.verticalHeader().defaultSectionSize()
    assert rows >= 5


def test_track_switch_clicked_keeps_the_current_row_highlighted(window, qtbot):
    """A click in a Solo or Show cell (beside its box) highlighted that row, while the panel,
    the timeline and the canvas went on acting on the current track."""
    from holdframe.ui.tracks_panel import SOLO

    doc = three_tracks(window, qtbot)
    table = window.tracks_panel.table
    current = doc.current_id
    rect = table.visualItemRect(table.item(2, SOLO))  # beside its box, not on it
    qtbot.mouseClick(
        table.viewport(), Qt.MouseButton.LeftButton, pos=QPoint(rect.right() - 2, rect.center().y())
    )
    qtbot.wait(20)
    assert doc.current_id == current
    assert table.currentRow() == window.tracks_panel.row_of(current)


def test_track_empty_name_is_refused_in_one_plain_line(window, qtbot, monkeypatch):
    from PySide6.QtWidgets import QMessageBox

    doc = three_tracks(window, qtbot)
    shown = []
    monkeypatch.setattr(QMessageBox, "warning", lambda *a: shown.append(a[2]))
    table = window.tracks_panel.table
    type_name(qtbot, table, 0, "   ")
    assert shown == ["name: must not be empty"]  # (it said "name: name: …")
    assert doc.tracks[2].name == "stroke 3" and table.item(0, NAME).text() == "stroke 3"


def test_track_offset_typed_and_dragged_on_the_timeline(window, qtbot):
    doc = three_tracks(window, qtbot)
    table = window.tracks_panel.table
    click_cell(qtbot, table, 1, START, double=True)
    editor = editor_of(table)
    editor.selectAll()
    qtbot.keyClicks(editor, "0.5")
    qtbot.keyClick(editor, Qt.Key.Key_Return)
    QApplication.processEvents()  # the delegate commits on the next turn of the loop
    assert doc.scene.named("stroke 2").offset == pytest.approx(0.5)
    # drag the bottom track's bar 60 px to the right on the scene timeline: one undo step
    timeline = window.track_timeline
    timeline.resize(600, 100)
    row = [t.name for t in timeline.rows()].index("stroke")
    bar = timeline.bar_rect(row)
    start = bar.center().toPoint()
    count = doc.undo_stack.count()
    qtbot.mousePress(timeline, Qt.MouseButton.LeftButton, pos=start)
    axis = timeline.axis()
    for dx in range(10, 70, 10):
        qtbot.mouseMove(timeline, start + QPoint(dx, 0))
    qtbot.mouseRelease(timeline, Qt.MouseButton.LeftButton, pos=start + QPoint(60, 0))
    seconds = 60 / (timeline.width() - 16) * (axis[1] - axis[0])
    moved = doc.scene.named("stroke").offset
    assert moved == pytest.approx(seconds, abs=1 / doc.chart_fps)
    assert doc.undo_stack.count() == count + 1
    assert doc.current_id == doc.scene.named("stroke").id  # the dragged track is current
    # the scene timeline grows to hold it; the player plays it at its offset
    assert doc.time_range()[1] == pytest.approx(doc.track.motion.trajectory.end + moved)
    doc.undo_stack.undo()
    assert doc.scene.named("stroke").offset == 0.0
    # a locked track is selected by its bar but not moved (a locked layer stays put)
    locked = doc.scene.named("stroke")
    doc.set_track_flag(locked.id, "locked", True)
    count = doc.undo_stack.count()
    qtbot.mousePress(timeline, Qt.MouseButton.LeftButton, pos=start)
    for dx in range(10, 70, 10):
        qtbot.mouseMove(timeline, start + QPoint(dx, 0))
    qtbot.mouseRelease(timeline, Qt.MouseButton.LeftButton, pos=start + QPoint(60, 0))
    assert doc.scene.named("stroke").offset == 0.0 and doc.undo_stack.count() == count
    doc.set_track_offset(locked.id, 1.0)  # nor another way
    assert doc.scene.named("stroke").offset == 0.0


def test_track_every_bar_is_in_view_and_draggable_at_the_editor_size(window, qtbot):
    from holdframe.ui.screen import EDITOR_SIZE

    doc = three_tracks(window, qtbot)
    qtbot.mouseClick(window.tracks_panel.add_button, Qt.MouseButton.LeftButton)
    stroke(window, 400.0, 130_000)
    window.resize(*EDITOR_SIZE)
    QApplication.processEvents()
    timeline = window.track_timeline
    rows = timeline.rows()
    assert len(rows) == 4
    bars = [timeline.bar_rect(row) for row in range(len(rows))]
    assert all(bar.bottom() <= timeline.height() and bar.height() >= 2 for bar in bars)
    assert all(a.bottom() <= b.top() for a, b in itertools.pairwise(bars))
    # the last row's bar takes a drag like any
    name = rows[-1].name
    start = bars[-1].center().toPoint()
    qtbot.mousePress(timeline, Qt.MouseButton.LeftButton, pos=start)
    for dx in range(10, 50, 10):
        qtbot.mouseMove(timeline, start + QPoint(dx, 0))
    qtbot.mouseRelease(timeline, Qt.MouseButton.LeftButton, pos=start + QPoint(40, 0))
    assert doc.scene.named(name).offset > 0


def test_track_bars_too_thin_for_names_say_them_when_hovered(window, qtbot):
    doc = three_tracks(window, qtbot)
    for _ in range(3):  # six tracks in a short timeline: bars too thin for their names
        doc.duplicate_track(doc.tracks[0].id)
    doc.set_track_offset(doc.tracks[1].id, 0.5)
    qtbot.wait(50)  # (the tracks box has grown for them, as far as it grows)
    timeline = window.track_timeline
    timeline.resize(600, 60)
    assert timeline.row_height() < timeline.fontMetrics().height() - 4
    row = [t.id for t in timeline.rows()].index(doc.tracks[1].id)
    qtbot.mouseMove(timeline, timeline.bar_rect(row).center().toPoint())
    track = doc.tracks[1]
    start, end = doc.track_span(track)
    assert timeline.toolTip().startswith(f"{track.name}: 0.500 s to {end:.3f} s")
    assert start == pytest.approx(0.5)
    qtbot.mouseMove(timeline, QPoint(300, 3))  # the ruler: no bar
    assert timeline.toolTip() == ""


def test_track_timeline_labels_stay_inside_it(window):
    timeline = window.track_timeline
    window.doc.undo_stack.setClean()
    window.new_document()  # an empty timeline: 0 … 1 s
    for motion in (None, "stroke"):
        if motion:
            window.open_example(motion)
        labels = timeline.ruler_labels()
        assert labels
        metrics = timeline.fontMetrics()
        assert all(x + metrics.horizontalAdvance(t) <= timeline.width() for x, t in labels)


def test_track_current_bar_name_is_written_over_its_holds(window, qtbot, monkeypatch):
    """The current track's hold stretches were drawn over its bar's name, cutting its
    letters' feet off: the name is written over them."""
    from PySide6.QtGui import QColor

    from holdframe.ui import theme

    window.open_example("stroke")
    window.doc.rename_track(window.doc.current_id, "jumpy gig")  # (letters with feet)
    timeline = window.track_timeline
    bar = timeline.bar_rect(0)
    assert bar.height() >= timeline.fontMetrics().height() - 4  # (tall enough for its name)
    under = QRectF(bar.left(), bar.bottom() - 3, bar.width(), 3)  # a hold under all of it
    monkeypatch.setattr(timeline, "_hold_rects", lambda: [under])
    timeline.update()
    image = timeline.grab().toImage()
    hold = QColor(theme.HOLD)
    name = QRectF(
        bar.left() + 4, under.top(), timeline.fontMetrics().horizontalAdvance("stroke"), 3
    )
    ratio = image.devicePixelRatio()
    letters = sum(  # (pixel rows inside the stretch: its bottom row is the bar's outline)
        abs(image.pixelColor(int(x * ratio), int(y * ratio)).lightness() - hold.lightness()) > 60
        for x in range(int(name.left()), int(name.right()))
        for y in range(int(name.top()), int(name.bottom()))
    )
    assert letters > 0, "the name's letters show over the hold stretch"


def test_track_every_shown_track_is_drawn_at_its_time(window, qtbot):
    doc = three_tracks(window, qtbot)
    canvas = window.canvas
    other = doc.tracks[0]  # not current: drawn in its own colour at the playhead less its offset
    doc.set_track_offset(other.id, 0.4)
    doc.set_playhead(1.0)
    QApplication.processEvents()
    pose, _angle = canvas.other_sprite(doc.scene.track(other.id))
    result = doc.track_result(other.id)
    np.testing.assert_allclose(pose, result.at(0.6)[0])
    image = canvas.grab().toImage()
    at = canvas.to_widget(*pose)
    ring = canvas.sprite_size(doc.scene.track(other.id)) * 0.58
    colour = canvas.track_colour(other.id)
    assert any(
        _near(image.pixelColor(round(at.x() + dx), round(at.y())), colour)
        for dx in np.arange(ring - 3, ring + 3, 0.5)
    )
    # hidden, it is not drawn
    doc.set_track_flag(other.id, "visible", False)
    assert doc.scene.track(other.id) not in canvas.other_tracks()


def _coloured_pixels(image: QImage, colour: QColor, box: QRectF) -> int:
    ratio = image.devicePixelRatio()
    return sum(
        _near(image.pixelColor(round(x * ratio), round(y * ratio)), colour, 40)
        for x in np.arange(max(box.left(), 0), min(box.right(), image.width() / ratio - 1), 1.0)
        for y in np.arange(max(box.top(), 0), box.bottom(), 1.0)
    )


def _renamed_columns(canvas, track_id: str, before: str, after: str) -> np.ndarray:
    """Where a track's name is drawn: the x (widget px) of every pixel of the canvas that
    changes when the track named ``before`` is renamed ``after``."""
    shots = []
    for name in (before, after):
        canvas.doc.rename_track(track_id, name)
        QApplication.processEvents()
        shots.append(canvas.grab().toImage())
    a, b = (
        np.frombuffer(img.constBits(), np.uint8).reshape(img.height(), img.width(), 4)
        for img in shots
    )
    _ys, xs = np.nonzero(np.any(a != b, axis=2))
    return xs / shots[0].devicePixelRatio()


def test_track_names_at_the_canvas_edge_go_left_of_their_sprite(window, qtbot):
    """Another track's name is never cut at the canvas's right edge (cut, "stroke 3" read
    "stroke", another track's name): there it goes left of its sprite. Where the name is
    drawn: the pixels that change when it is renamed."""
    doc = three_tracks(window, qtbot)
    canvas = window.canvas
    other_id = doc.tracks[0].id
    doc.set_playhead(0.0)
    for near_edge in (False, True):
        other = doc.scene.track(other_id)
        pose, _angle = canvas.other_sprite(other)
        at = canvas.to_widget(*pose)
        goal = canvas.width() - 14 if near_edge else canvas.width() / 2
        canvas.pan_by(goal - at.x(), 0)
        canvas.settle_view()
        at = canvas.to_widget(*pose)
        xs = _renamed_columns(canvas, other_id, "i", "WWWWWW")
        assert len(xs) > 50
        ring = canvas.sprite_size(other) * 0.58
        if near_edge:  # left of the sprite, all of it in the canvas
            assert xs.max() < at.x() - ring and xs.min() > 0
        else:
            assert xs.min() > at.x() + ring


def test_track_long_name_is_cut_beside_its_sprite(window, qtbot):
    """A 116-character name ran across the whole canvas, over other tracks' drawings."""
    from holdframe.ui.canvas import NAME_MAX_PX

    doc = three_tracks(window, qtbot)
    canvas = window.canvas
    other_id = doc.tracks[0].id
    doc.set_playhead(0.0)
    pose, _angle = canvas.other_sprite(doc.scene.track(other_id))
    at = canvas.to_widget(*pose)
    canvas.pan_by(canvas.width() / 3 - at.x(), 0)
    canvas.settle_view()
    xs = _renamed_columns(canvas, other_id, "i", "W" * 116)
    assert len(xs) > 50
    assert xs.max() - xs.min() <= NAME_MAX_PX + 12


def test_track_hold_labels_at_the_canvas_edge_go_left_of_their_diamond():
    from holdframe.core.timing import Hold
    from holdframe.ui.timing_overlay import (
        HOLD_COLOUR,
        MARKER_SIZE,
        HoldMarker,
        LabelRoom,
        diamond_image,
        label_image,
        marker_font,
        paint_markers,
    )

    font = marker_font(QApplication.font())
    for x in (100.0, 295.0):  # in the middle, and by the right edge of a 300 px canvas
        image = QImage(300, 60, QImage.Format.Format_ARGB32_Premultiplied)
        image.fill(QColor("white"))
        hold = Hold(start=1.0, end=1.5, source=1.0)
        marker = HoldMarker(hold, QPointF(x, 50), QPointF(x, 30), 12, None)
        painter = QPainter(image)
        room = LabelRoom(300, 60)
        paint_markers(painter, [marker], None, 1e-6, font, diamond_image, label_image, room)
        painter.end()
        box = QRectF(0, 18, 0, 12)
        right = _coloured_pixels(image, HOLD_COLOUR, box.adjusted(x + MARKER_SIZE + 2, 0, 300, 0))
        left = _coloured_pixels(image, HOLD_COLOUR, box.adjusted(0, 0, x - MARKER_SIZE - 1, 0))
        assert (left > 10 and right < 3) if x > 200 else (right > 10 and left < 3)


def test_track_other_paths_follow_the_canvas_size(window, qtbot):
    doc = three_tracks(window, qtbot)
    canvas = window.canvas
    other = doc.scene.track(doc.tracks[0].id)
    assert other in canvas.other_tracks()
    canvas.grab()  # (drawn once at the first size: kept for the paints after)
    window.resize(window.width() + 300, window.height() + 200)
    QApplication.processEvents()
    image = canvas.grab().toImage()
    ratio = image.devicePixelRatio()
    paper = QColor(PAPER_COLOUR)
    points = other.motion.trajectory.points[5:-5:7]
    on_path = 0
    for x, y in points:
        at = canvas.to_widget(float(x), float(y))
        pixel = image.pixelColor(round(at.x() * ratio), round(at.y() * ratio))
        on_path += not _near(pixel, paper, tolerance=12)
    assert on_path >= 0.8 * len(points)


def _share_on_paths(canvas, image, tracks) -> float:
    """Of points along the tracks' paths inside the canvas, the share drawn (not paper)."""
    ratio = image.devicePixelRatio()
    paper = QColor(PAPER_COLOUR)
    seen = drawn = 0
    for track in tracks:
        for x, y in track.motion.trajectory.points[5:-5:5]:
            at = canvas.to_widget(float(x), float(y))
            if not (4 <= at.x() < canvas.width() - 4 and 4 <= at.y() < canvas.height() - 4):
                continue
            seen += 1
            drawn += not _near(
                image.pixelColor(round(at.x() * ratio), round(at.y() * ratio)), paper, 12
            )
    assert seen >= 20
    return drawn / seen


def _count_near(image, colour, tolerance=40) -> int:
    """How many pixels of ``image`` are within ``tolerance`` (summed over R, G, B) of
    ``colour``."""
    rgb = image.convertToFormat(QImage.Format.Format_RGB32)
    pixels = np.frombuffer(rgb.constBits(), np.uint8).reshape(rgb.height(), -1, 4)[..., :3]
    target = np.array(QColor(colour).getRgb()[:3])[::-1]  # (stored B, G, R)
    return int((np.abs(pixels.astype(int) - target).sum(axis=2) < tolerance).sum())


def test_track_canvas_zoom_moves_the_drawing_at_once_and_draws_it_afresh_at_rest(window, qtbot):
    from holdframe.ui.canvas import RETIMED_COLOUR
    from holdframe.ui.timing_overlay import HOLD_COLOUR

    doc = three_tracks(window, qtbot)
    doc.select_track(doc.tracks[0].id)  # the example: its holds have markers
    canvas = window.canvas
    canvas.preview_after_ms = -1.0  # as for paths that take longer than a frame to stroke
    canvas.repaint()
    canvas.repaint()  # (a result's ticks and markers go on their layers at its second paint)
    drawn = canvas.base_draws
    settled = canvas.grab().toImage()
    point = QPointF(300, 200)
    for _ in range(4):  # a burst of wheel steps, each painted, with no rest between them
        QApplication.sendEvent(canvas, wheel_event(canvas, point, 120))
        canvas.repaint()
    assert canvas.zoom == pytest.approx(1.15**4)
    # stroking every path again takes longer than a frame on long motions: not per step
    assert canvas.base_draws == drawn
    tracks = [doc.scene.track(t.id) for t in doc.tracks]
    moving = canvas.grab().toImage()
    assert _share_on_paths(canvas, moving, tracks) >= 0.8  # each path where the new view has it
    # and the current track's result ticks and hold markers move with it (scaled up)
    for colour in (RETIMED_COLOUR, HOLD_COLOUR):
        assert _count_near(moving, colour) >= 0.5 * _count_near(settled, colour) > 0, colour
    landed = canvas.strokes_landed
    qtbot.waitUntil(lambda: canvas.base_draws == drawn + 1)  # at rest: drawn afresh, once
    assert canvas.strokes_landed == landed + 3  # its three paths stroked off the GUI thread
    assert _share_on_paths(canvas, canvas.grab().toImage(), tracks) >= 0.8
    assert canvas.base_draws == drawn + 1
    # a pan moves it the same way, and an edit while the view moves draws it afresh at once
    canvas.pan_by(40, 25)
    canvas.repaint()
    assert canvas.base_draws == drawn + 1
    assert _share_on_paths(canvas, canvas.grab().toImage(), tracks) >= 0.8
    doc.set_track_flag(doc.tracks[0].id, "visible", False)
    canvas.repaint()
    assert canvas.base_draws == drawn + 2


def test_track_canvas_long_pan_shows_what_it_brings_into_view(window, qtbot):
    doc = three_tracks(window, qtbot)
    canvas = window.canvas
    canvas.preview_after_ms = -1.0
    for _ in range(3):  # zoomed in on the left: most of the paths are off to the right
        canvas.zoom_at(1.6, QPointF(60, canvas.height() / 2))
    canvas.settle_view()
    canvas.repaint()
    # a pan that never rests (however slow this machine is): only the refresh draws afresh
    canvas._view_rest.setInterval(10**7)
    landed = canvas.strokes_landed
    canvas.pan_by(-6, 0)
    first = canvas._preview[1]
    for _ in range(40):
        canvas.pan_by(-6, 0)
    qtbot.waitUntil(lambda: canvas.strokes_landed > landed, timeout=20_000)
    assert canvas.moving_view
    assert canvas._preview[1] != first  # drawn afresh where the pan had got to
    for _ in range(3):
        canvas.pan_by(-6, 0)
    tracks = [doc.scene.track(t.id) for t in doc.tracks]
    assert _share_on_paths(canvas, canvas.grab().toImage(), tracks) >= 0.8
    canvas.settle_view()


def test_track_canvas_quick_to_draw_is_drawn_afresh_on_every_zoom_step(window, qtbot):
    three_tracks(window, qtbot)
    canvas = window.canvas
    canvas.preview_after_ms = 1e9  # as for paths drawn afresh in well under a frame
    canvas.repaint()
    drawn = canvas.base_draws
    for step in range(1, 4):
        QApplication.sendEvent(canvas, wheel_event(canvas, QPointF(300, 200), 120))
        canvas.repaint()
        assert canvas.base_draws == drawn + step


def test_track_view_holds_still_while_a_stroke_is_recorded(window, qtbot):
    from PySide6.QtCore import QEvent

    window.open_example("stroke")
    canvas = window.canvas
    canvas.record_new_track = True
    zoom, pan = canvas.zoom, QPointF(canvas.pan)
    points = [QPointF(150 + 4 * i, 300 + 40 * np.sin(i / 8)) for i in range(80)]
    send_mouse(canvas, QEvent.Type.MouseButtonPress, points[0], 1_000)
    for i, p in enumerate(points[1:40], start=1):
        send_mouse(canvas, QEvent.Type.MouseMove, p, 1_000 + 10 * i)
    # a wheel notch, a pan and a new window size mid-stroke leave the sheet where it was
    QApplication.sendEvent(canvas, wheel_event(canvas, points[39], 240))
    canvas.pan_by(50, 30)
    window.resize(window.width() - 120, window.height() - 80)
    QApplication.processEvents()
    assert (canvas.zoom, canvas.pan) == (zoom, pan)
    for i, p in enumerate(points[40:-1], start=40):
        send_mouse(canvas, QEvent.Type.MouseMove, p, 1_000 + 10 * i)
    send_mouse(canvas, QEvent.Type.MouseButtonRelease, points[-1], 1_000 + 10 * len(points))
    recorded = window.doc.track.motion.trajectory.points
    steps = np.hypot(*np.diff(recorded, axis=0).T)
    drawn = np.hypot(*np.diff([(p.x(), p.y()) for p in points], axis=0).T) / canvas.scale()
    assert steps.max() <= 1.5 * drawn.max()  # no jump the hand did not make


def test_track_edits_that_leave_the_paths_as_they_are_stroke_no_path_again(window, qtbot):
    doc = three_tracks(window, qtbot)
    canvas = window.canvas
    canvas.repaint()
    strokes, drawn = canvas.path_strokes, canvas.base_draws
    assert strokes >= 3
    other = doc.tracks[0].id
    doc.set_track_offset(other, 0.3)  # in time only: the paths stay
    canvas.repaint()
    doc.set_track_flag(other, "visible", False)
    canvas.repaint()
    doc.set_track_flag(other, "visible", True)
    canvas.repaint()
    assert canvas.base_draws > drawn  # (the scene changed: the base layer was drawn again)
    assert canvas.path_strokes == strokes
    assert _share_on_paths(canvas, canvas.grab().toImage(), [doc.scene.track(other)]) >= 0.8
    canvas.settle_view()
    canvas.zoom_at(1.3)
    canvas.settle_view()
    canvas.repaint()
    assert canvas.path_strokes == strokes + 3  # a new view strokes each path once


@pytest.mark.parametrize("middle_first", [False, True])
def test_track_recording_keeps_every_move_with_the_middle_button_down(window, qtbot, middle_first):
    from PySide6.QtCore import QEvent

    doc = three_tracks(window, qtbot)
    canvas = window.canvas
    canvas.record_new_track = True
    left, middle = Qt.MouseButton.LeftButton, Qt.MouseButton.MiddleButton
    both = left | middle
    move, press, release = (
        QEvent.Type.MouseMove,
        QEvent.Type.MouseButtonPress,
        QEvent.Type.MouseButtonRelease,
    )
    points = [QPointF(150 + 5 * i, 260.0) for i in range(20)]  # right, then down, then right
    points += [QPointF(245.0, 260 + 5 * i) for i in range(1, 21)]
    points += [QPointF(245 + 5 * i, 360.0) for i in range(1, 21)]
    t = iter(range(1_000, 10_000, 10))
    if middle_first:  # a pan under way when the stroke begins
        send_mouse(canvas, press, points[0], next(t), middle, middle)
        send_mouse(
            canvas, move, points[0] + QPointF(3, 0), next(t), Qt.MouseButton.NoButton, middle
        )
    send_mouse(canvas, press, points[0], next(t), left, both if middle_first else left)
    for i, p in enumerate(points[1:-1], start=1):
        if i == 20 and not middle_first:
            send_mouse(canvas, press, p, next(t), middle, both)  # the middle button, mid-stroke
        held = both if (middle_first or 20 <= i < 40) else left
        send_mouse(canvas, move, p, next(t), Qt.MouseButton.NoButton, held)
        if i == 40 and not middle_first:
            send_mouse(canvas, release, p, next(t), middle, left)
        if i == 30:  # the other tracks and the paper stay under the ink while it records
            others = [doc.scene.track(x.id) for x in doc.tracks]
            assert _share_on_paths(canvas, canvas.grab().toImage(), others) >= 0.6
    send_mouse(
        canvas,
        release,
        points[-1],
        next(t),
        left,
        middle if middle_first else Qt.MouseButton.NoButton,
    )
    recorded = doc.track.motion.trajectory.points
    assert len(recorded) >= len(points) - 2  # every move kept
    steps = np.hypot(*np.diff(recorded, axis=0).T)
    assert steps.max() <= 1.5 * 5 / canvas.scale()  # no jump the hand did not make


def test_track_a_recording_shows_the_whole_stroke_so_far_on_every_move(window, qtbot):
    from PySide6.QtCore import QEvent

    window.open_example("stroke")
    canvas = window.canvas
    canvas.record_new_track = True
    xs = np.linspace(100, 600, 240)
    points = [QPointF(x, 300 + 80 * np.sin(x / 45)) for x in xs]
    send_mouse(canvas, QEvent.Type.MouseButtonPress, points[0], 1_000)
    paper = QColor(PAPER_COLOUR)
    for i, p in enumerate(points[1:], start=1):
        send_mouse(canvas, QEvent.Type.MouseMove, p, 1_000 + 8 * i)
        if i % 60 == 0:  # the stroke so far, from its first point to the newest
            image = canvas.grab().toImage()
            ratio = image.devicePixelRatio()
            for q in (points[2], points[i // 2], points[i - 1]):
                pixel = image.pixelColor(round(q.x() * ratio), round(q.y() * ratio))
                assert not _near(pixel, paper, 12), (i, q)
    send_mouse(canvas, QEvent.Type.MouseButtonRelease, points[-1], 1_000 + 8 * len(points))
    assert len(window.doc.tracks) == 2


def _near(pixel, colour, tolerance=60) -> bool:
    from PySide6.QtGui import QColor

    colour = QColor(colour)
    return (
        sum(abs(a - b) for a, b in zip(pixel.getRgb()[:3], colour.getRgb()[:3], strict=True))
        < tolerance
    )


def test_track_names_leave_the_legend_its_font(window, qtbot):
    from dataclasses import replace

    from holdframe.core.trajectory import Trajectory

    window.open_example("stroke")
    canvas, doc = window.canvas, window.doc
    paper = canvas.paper_rect()
    strip = QRect(round(paper.left()), round(paper.top()) + 26, 420, 22)  # the diamonds' line

    def legend() -> QImage:
        QApplication.processEvents()
        return canvas.grab(strip).toImage()

    alone = legend()
    traj = doc.original
    below = Trajectory(traj.t, traj.points + np.array([0.0, 250.0]))  # far from the legend
    doc.add_track(replace(doc.motion, trajectory=below), name="shadow")
    doc.select_track(doc.tracks[0].id)  # the example current again, "shadow" another track
    assert [t.name for t in canvas.other_tracks()] == ["shadow"]
    assert legend() == alone
    for t in (0.5, 0.6, 0.7):  # played: the other sprites are drawn straight on the canvas
        doc.set_playhead(t)  # (and painted at once: the first paint at a new playhead)
        assert canvas.grab(strip).toImage() == alone


def test_track_before_zero_the_clock_reads_scene_time_as_the_ruler(window, qtbot):
    """With a track starting at −0.5 s the clock read 1.50 s where the ruler and the Start
    column said 1 s: it counted from the scene's first frame."""
    doc = three_tracks(window, qtbot)
    doc.set_track_offset(doc.tracks[0].id, -0.5)
    timeline = window.track_timeline
    timeline.resize(600, 100)
    x = round(float(timeline.x_of(1.0)))
    qtbot.mouseClick(timeline, Qt.MouseButton.LeftButton, pos=QPoint(x, 6))  # on the ruler
    assert doc.playhead == pytest.approx(1.0, abs=0.02)
    text = window.transport.time_label.text()
    assert text.lstrip().startswith(f"{doc.playhead:.2f} / ")
    assert f"f{round((doc.playhead + 0.5) * doc.chart_fps)} /" in text  # frames from the first


def test_track_soloed_plays_and_exports_the_same_range(window, qtbot, tmp_path):
    doc = three_tracks(window, qtbot)
    short = doc.scene.named("stroke 3")
    doc.set_track_offset(short.id, 0.25)
    all_range = doc.time_range()
    click_cell(qtbot, window.tracks_panel.table, 0, SOLO)  # "stroke 3" alone
    assert [t.name for t in doc.shown_tracks()] == ["stroke 3"]
    span = doc.track_span(doc.scene.named("stroke 3"))
    assert doc.time_range() == pytest.approx(span) and span != pytest.approx(all_range)
    assert f"/ {span[1]:.2f} s" in window.transport.time_label.text()  # (scene time)
    # what an export of the scene covers: the same range
    export = doc.export_data()
    assert (export.start, export.end) == pytest.approx(span, abs=1e-9)
    # the scene timeline still shows (and lets one drag) every track
    assert window.track_timeline.axis() == pytest.approx(all_range)


def test_track_copy_timing_to_others(window, qtbot, monkeypatch):
    doc = three_tracks(window, qtbot)
    source = doc.track
    doc.set_params("sigma", sigma_s=0.3)
    doc.set_hold_weight(float(doc.extremes[1]), 2.0)
    monkeypatch.setattr(CopyTimingDialog, "exec", lambda self: QDialog.DialogCode.Accepted)
    qtbot.mouseClick(window.tracks_panel.copy_button, Qt.MouseButton.LeftButton)
    for track in doc.tracks:
        assert track.settings == doc.scene.track(source.id).settings
    # "stroke 2" was drawn as "stroke 3" was, lower down: the weight names its extreme too
    assert doc.scene.named("stroke 2").timing == doc.scene.track(source.id).timing
    doc.undo_stack.undo()
    assert doc.tracks[0].settings["animation-bilateral"]["sigma_s"] != 0.3


def test_track_locked_is_not_recorded_over(window, qtbot):
    window.open_example("stroke")
    doc = window.doc
    doc.set_track_flag(doc.current_id, "locked", True)
    locked = doc.track
    stroke(window, 250.0)
    assert doc.scene.track(locked.id).motion is locked.motion  # kept; the stroke is a new track
    assert len(doc.tracks) == 2


def test_track_locked_is_not_deleted_or_cleared(window, qtbot):
    """Edit ▸ Clear Motion and the panel's Delete removed a locked track, and its takes,
    without a word: both are refused in the status bar; an unlocked one goes, said so."""
    doc = three_tracks(window, qtbot)
    table = window.tracks_panel.table
    click_cell(qtbot, table, 1, NAME)  # "stroke 2" current
    click_cell(qtbot, table, 1, LOCK)
    names = [t.name for t in doc.tracks]
    window.canvas.setFocus()
    qtbot.keyClick(window.canvas, Qt.Key.Key_Backspace, Qt.KeyboardModifier.ControlModifier)
    assert [t.name for t in doc.tracks] == names
    assert window.statusBar().currentMessage() == "stroke 2 is locked: unlock it to delete it"
    qtbot.mouseClick(window.tracks_panel.delete_button, Qt.MouseButton.LeftButton)
    assert [t.name for t in doc.tracks] == names
    click_cell(qtbot, table, 1, LOCK)  # unlocked: it goes, and the status bar says what went
    window.canvas.setFocus()
    qtbot.keyClick(window.canvas, Qt.Key.Key_Backspace, Qt.KeyboardModifier.ControlModifier)
    assert "stroke 2" not in [t.name for t in doc.tracks]
    assert window.statusBar().currentMessage().startswith("Cleared stroke 2: the track and its")


def test_track_locked_keeps_its_settings_and_timing(window, qtbot):
    doc = three_tracks(window, qtbot)
    table = window.tracks_panel.table
    click_cell(qtbot, table, 1, NAME)  # "stroke 2" current
    click_cell(qtbot, table, 1, LOCK)
    locked = doc.track
    assert locked.locked and locked.name == "stroke 2"
    panel, timing = window.panel, window.timing_panel
    # its controls show its values but take no edit; the chart rate (the scene's) still does
    assert not panel.pages.isEnabled() and not panel.method_box.isEnabled()
    assert not timing.hold_group.isEnabled() and not timing.insert_group.isEnabled()
    assert timing.chart_group.isEnabled()
    # and the document refuses edits made another way (a script, a shortcut)
    doc.set_params("sigma", sigma_s=0.4)
    doc.set_hold_weight(float(doc.extremes[1]), 2.0)
    source = doc.scene.named("stroke")
    doc.copy_timing(source.id, [locked.id])
    assert doc.scene.track(locked.id) == locked
    # unlocked, it is edited again
    click_cell(qtbot, table, 1, LOCK)
    assert panel.pages.isEnabled() and timing.hold_group.isEnabled()
    doc.set_params("sigma", sigma_s=0.4)
    assert doc.track.settings["animation-bilateral"]["sigma_s"] == 0.4


def test_timing_edits_are_disabled_on_an_empty_document(window, qtbot):
    window.open_example("stroke")
    timing = window.timing_panel
    assert timing.insert_group.isEnabled() and timing.pins_group.isEnabled()
    window.doc.undo_stack.setClean()  # (no prompt to save the example)
    window.new_document()
    assert window.doc.original is None
    assert not timing.insert_group.isEnabled() and not timing.pins_group.isEnabled()
    assert not timing.hold_group.isEnabled()


def test_track_canvas_zooms_pans_and_fits(window, qtbot):
    window.open_example("stroke")
    canvas = window.canvas
    point = QPointF(300, 200)
    under = canvas.to_scene(point)
    QApplication.sendEvent(canvas, wheel_event(canvas, point, 240))  # two notches
    assert canvas.zoom == pytest.approx(1.15**2)
    after = canvas.to_scene(point)
    assert (after.x(), after.y()) == pytest.approx((under.x(), under.y()), abs=1e-6)
    # a middle-button drag pans by the drag
    before = canvas.to_widget(400, 300)
    qtbot.mousePress(canvas, Qt.MouseButton.MiddleButton, pos=QPoint(200, 200))
    qtbot.mouseMove(canvas, QPoint(260, 230))
    qtbot.mouseRelease(canvas, Qt.MouseButton.MiddleButton, pos=QPoint(260, 230))
    moved = canvas.to_widget(400, 300)
    assert (moved.x() - before.x(), moved.y() - before.y()) == pytest.approx((60, 30), abs=1.5)
    assert window.doc.undo_stack.count() == 0  # viewing is not an edit, and nothing was drawn
    canvas.fit()  # the stroke fills the view
    points = window.doc.original.points
    corners = [
        canvas.to_widget(*points[:, :2].min(axis=0)),
        canvas.to_widget(*points[:, :2].max(axis=0)),
    ]
    for c in corners:
        assert 0 <= c.x() <= canvas.width() and 0 <= c.y() <= canvas.height()
    span = corners[1] - corners[0]
    assert max(span.x() / canvas.width(), span.y() / canvas.height()) > 0.7
    # the keys zoom in and out: Ctrl+= (no Shift needed), Ctrl++ and Ctrl+-
    canvas.setFocus()
    for key, modifiers, factor in (
        (Qt.Key.Key_Equal, Qt.KeyboardModifier.ControlModifier, 1.25),
        (Qt.Key.Key_Plus, Qt.KeyboardModifier.ControlModifier, 1.25),
        (Qt.Key.Key_Minus, Qt.KeyboardModifier.ControlModifier, 0.8),
    ):
        zoom = canvas.zoom
        qtbot.keyClick(canvas, key, modifiers)
        assert canvas.zoom == pytest.approx(zoom * factor), key
    # a document opened next is framed: a capture (no path to fit) was off screen, blank
    qtbot.mousePress(canvas, Qt.MouseButton.MiddleButton, pos=QPoint(200, 200))
    qtbot.mouseMove(canvas, QPoint(900, 700))
    qtbot.mouseRelease(canvas, Qt.MouseButton.MiddleButton, pos=QPoint(900, 700))
    window.doc.undo_stack.setClean()
    window.open_example("wave")
    points = window.doc.original.points
    for corner in (points[:, :2].min(axis=0), points[:, :2].max(axis=0)):
        at = canvas.to_widget(*corner)
        assert 0 <= at.x() <= canvas.width() and 0 <= at.y() <= canvas.height()


def test_track_fit_leaves_room_for_the_other_tracks_names(window, qtbot):
    from PySide6.QtGui import QFontMetricsF

    doc = three_tracks(window, qtbot)
    doc.rename_track(doc.tracks[0].id, "a rather long track name")
    canvas = window.canvas
    canvas.fit()
    metrics = QFontMetricsF(canvas._name_font())
    for track in canvas.other_tracks():
        x = float(track.motion.trajectory.points[:, 0].max())
        right = canvas.to_widget(x, 0.0).x() + 0.58 * canvas.sprite_size(track)
        assert right + metrics.horizontalAdvance(track.name) <= canvas.width(), track.name


def test_a_file_whose_paths_run_past_the_sheet_opens_framed(window, qtbot, tmp_path):
    data = json.loads(asset("examples/stroke.json").read_text())
    points = data["original"]["points"]
    data["original"]["points"] = [[x * 1.6 + 400.0, y] for x, y in points]  # past the right
    path = tmp_path / "wide.json"
    path.write_text(json.dumps(data))
    canvas = window.canvas
    assert window.open_file(path, ask=False)
    QApplication.processEvents()
    view = canvas.rect()
    for x, y in window.doc.original.points[::10]:
        at = canvas.to_widget(float(x), float(y))
        assert view.contains(at.toPoint()), (x, y)


def test_track_background_is_drawn_saved_and_undone(window, qtbot, tmp_path):
    image = QImage(200, 100, QImage.Format.Format_RGB32)
    image.fill(Qt.GlobalColor.red)
    path = tmp_path / "layout.png"
    image.save(str(path))
    window.open_example("stroke")
    assert not window.clear_background_action.isEnabled()  # nothing to clear yet
    assert window.load_background(path, opacity=1.0)
    assert window.clear_background_action.isEnabled()
    canvas = window.canvas
    QApplication.processEvents()
    grabbed = canvas.grab().toImage()
    inside = canvas.to_widget(10, 10)
    assert _near(grabbed.pixelColor(round(inside.x()), round(inside.y())), Qt.GlobalColor.red)
    window.tracks_panel.opacity.setValue(30)
    assert window.doc.scene.background["opacity"] == pytest.approx(0.3)
    assert window.tracks_panel.opacity_value.text() == "30 %"
    # the opacity control does not widen the window past the smallest size it promises
    assert window.minimumSizeHint().width() <= 1024
    saved = tmp_path / "scene.json"
    assert window.save_to(saved)
    data = json.loads(saved.read_text())
    assert (
        data["background"]["path"] == str(path.resolve()) and data["background"]["opacity"] == 0.3
    )
    window.doc.undo_stack.undo()
    window.doc.undo_stack.undo()
    assert window.doc.scene.background is None
    assert not window.clear_background_action.isEnabled()


def test_track_scene_of_three_saves_and_opens(window, qtbot, tmp_path):
    doc = three_tracks(window, qtbot)
    doc.set_track_offset(doc.tracks[1].id, 0.25)
    doc.rename_track(doc.tracks[2].id, "ball")
    doc.set_track_flag(doc.tracks[0].id, "locked", True)
    path = tmp_path / "scene.json"
    assert window.save_to(path)
    import jsonschema

    data = json.loads(path.read_text())
    jsonschema.validate(data, SCHEMA)
    assert data["version"] == 2 and [t["name"] for t in data["tracks"]] == [
        "stroke",
        "stroke 2",
        "ball",
    ]
    saved = [(t.name, t.offset, t.locked, t.motion.trajectory) for t in doc.tracks]
    window.new_document()
    assert window.open_file(path, ask=False)
    assert not doc.is_modified
    for (name, offset, locked, traj), track in zip(saved, doc.tracks, strict=True):
        assert (track.name, track.offset, track.locked) == (name, offset, locked)
        np.testing.assert_array_equal(track.motion.trajectory.points, traj.points)
    for track in doc.tracks:  # each track's saved result is the one the pipeline gives it
        written = next(t for t in data["tracks"] if t["name"] == track.name)
        np.testing.assert_allclose(
            written["retimed"]["source_t"], doc.track_result(track.id).source_t, atol=1e-9
        )


def test_track_colours_survive_reorder_save_and_reopen_and_one_is_chosen(
    window, qtbot, tmp_path, monkeypatch
):
    from PySide6.QtWidgets import QColorDialog

    doc = three_tracks(window, qtbot)
    panel = window.tracks_panel
    bottom = doc.tracks[0].id
    doc.move_track(bottom, 2)  # to the top of the stack: it keeps its colour
    before = {t.name: doc.track_colour(t.id) for t in doc.tracks}
    assert len(set(before.values())) == 3  # each its own
    # the chosen colour: Track ▸ Track Colour… (the dialog answers teal), one undo step
    doc.select_track(doc.tracks[1].id)
    monkeypatch.setattr(QColorDialog, "getColor", lambda *a, **k: QColor("#008080"))
    action = next(
        a
        for m in window.menuBar().actions()
        if m.menu()
        for a in m.menu().actions()
        if a.text().replace("&", "") == "Track Colour…"
    )
    action.trigger()
    chosen = doc.tracks[1]
    assert doc.track_colour(chosen.id) == "#008080"
    QApplication.processEvents()
    row = panel.row_of(chosen.id)
    # its swatch, also in its selected row (the selection tinted it)
    swatch = panel.table.item(row, NAME).data(Qt.ItemDataRole.DecorationRole)
    for mode in (QIcon.Mode.Normal, QIcon.Mode.Selected):
        image = swatch.pixmap(12, 12, mode).toImage()
        assert image.pixelColor(6, 6) == QColor("#008080"), mode
    doc.undo_stack.undo()
    assert doc.track_colour(chosen.id) == before[chosen.name]
    doc.undo_stack.redo()
    before[chosen.name] = "#008080"
    path = tmp_path / "coloured.json"
    assert window.save_to(path)
    import jsonschema

    data = json.loads(path.read_text())
    jsonschema.validate(data, SCHEMA)
    assert {t["name"]: t["colour"] for t in data["tracks"]} == before
    window.new_document()
    assert window.open_file(path, ask=False)
    assert {t.name: doc.track_colour(t.id) for t in doc.tracks} == before
    # a duplicate gets a colour of its own
    copy = doc.duplicate_track(doc.tracks[0].id)
    assert doc.track_colour(copy.id) not in before.values()
    assert window.canvas.track_colour(copy.id) == QColor(doc.track_colour(copy.id))


def test_track_colours_the_editor_gave_are_in_its_exports(window, qtbot, tmp_path):
    """A JSON export keeps every colour shown (reopened, the tracks look the same after a
    reorder), and an SVG export draws each track's sprite in it."""
    doc = three_tracks(window, qtbot)
    doc.move_track(doc.tracks[0].id, 2)  # the palette's colours no longer in stacking order
    shown = {t.name: doc.track_colour(t.id) for t in doc.tracks}
    assert all(t.colour is None for t in doc.tracks)  # given by the editor, not chosen
    assert window.export_to(tmp_path / "out.json", None, "json")
    data = json.loads((tmp_path / "out.json").read_text())
    assert {t["name"]: t["colour"] for t in data["tracks"]} == shown
    assert window.open_file(tmp_path / "out.json", ask=False)
    assert {t.name: doc.track_colour(t.id) for t in doc.tracks} == shown
    assert window.export_to(tmp_path / "out.svg", None, "svg")
    svg = (tmp_path / "out.svg").read_text()
    for name, colour in shown.items():
        element = svg.split(f'data-track="{name}"', 1)[1]
        assert element.split('<circle r="12" fill="', 1)[1].startswith(colour), name


def test_track_colour_of_a_file_refused_names_the_file_and_field(window, tmp_path, monkeypatch):
    data = json.loads(asset("examples/stroke.json").read_text())
    data["colour"] = 5
    path = tmp_path / "bad colour.json"
    path.write_text(json.dumps(data))
    shown = []
    monkeypatch.setattr(window, "show_error", lambda title, message: shown.append(message))
    assert not window.open_file(path, ask=False)
    assert shown == ['bad colour.json: colour: must be a colour "#rrggbb", got 5']


def test_track_colours_never_repeat_in_a_scene_of_many_tracks(window, qtbot):
    doc = three_tracks(window, qtbot)
    for _ in range(12):
        doc.duplicate_track(doc.tracks[-1].id)
    colours = [doc.track_colour(t.id) for t in doc.tracks]
    assert len(colours) == 15 and len(set(colours)) == 15
    # and the current track's bar on the timeline is in its own colour (outlined)
    doc.set_track_colour(doc.track.id, "#ff0000")
    timeline = window.track_timeline
    timeline.resize(600, 400)
    image = timeline.grab().toImage()
    row = [t.id for t in timeline.rows()].index(doc.track.id)
    bar = timeline.bar_rect(row)
    ratio = image.devicePixelRatio()
    along = np.linspace(bar.left() + 4, bar.right() - 4, 40)
    pixels = [image.pixelColor(round(x * ratio), round(bar.center().y() * ratio)) for x in along]
    assert sum(_near(p, QColor("#ff0000"), 12) for p in pixels) >= 10
    # every bar in its swatch's colour (the tracks list's), names readable on it
    for row, track in enumerate(timeline.rows()):
        bar = timeline.bar_rect(row)
        pixel = image.pixelColor(round((bar.left() + 2) * ratio), round(bar.top() + 2) * ratio)
        assert _near(pixel, QColor(doc.track_colour(track.id)), 12), track.name
    # a hidden track's bar: its colour mixed with white, the same hue (a brown one turned
    # the result's orange, a teal one aqua)
    doc.set_track_colour(doc.tracks[0].id, "#a04000")
    doc.set_track_flag(doc.tracks[0].id, "visible", False)
    image = timeline.grab().toImage()
    row = [t.id for t in timeline.rows()].index(doc.tracks[0].id)
    bar = timeline.bar_rect(row)
    pixel = image.pixelColor(round((bar.left() + 2) * ratio), round(bar.top() + 2) * ratio)
    brown = QColor("#a04000")
    assert abs(pixel.hslHueF() - brown.hslHueF()) < 0.02 and pixel.lightness() > 160
    assert pixel.hslSaturationF() < 0.8 * brown.hslSaturationF()


def test_track_version_1_file_opens_as_one_track_and_is_upgraded_only_when_saved(window, tmp_path):
    path = tmp_path / "wave.json"
    path.write_bytes(asset("examples/wave.json").read_bytes())
    before = path.read_bytes()
    assert window.open_file(path, ask=False)
    doc = window.doc
    assert len(doc.tracks) == 1 and doc.track.name == "wave" and doc.opened_version == 1
    assert not doc.is_modified
    window.autosave_now()
    assert path.read_bytes() == before and not window.autosave_path.exists()
    doc.set_params("sigma", sigma_s=0.2)
    assert window.save()
    data = json.loads(path.read_text())
    assert data["version"] == 2 and data["tracks"][0]["name"] == "wave"
    assert load_timed_path(path).filter.sigma_s == 0.2  # the one-motion reader reads it too


def test_track_colours_come_from_the_theme(window, qtbot):
    doc = three_tracks(window, qtbot)
    colours = {window.canvas.track_colour(t.id).name() for t in doc.tracks}
    assert colours <= set(theme.TRACK_COLOURS) and len(colours) == 3


def test_track_copy_timing_leaves_out_edits_that_name_nothing_there(
    window, qtbot, monkeypatch, tmp_path
):
    """Copy Timing gave a hold weight to a track with no hold there, and the saved scene was
    then refused by `holdframe retime` (the weight names nothing of that track's motion)."""
    from holdframe.cli import main

    window.open_example("stroke")
    doc = window.doc
    source = doc.track
    hold = max((h for h in doc.holds if h.length > 0), key=lambda h: h.length)
    doc.set_hold_weight(hold.source, 2.0)
    qtbot.mouseClick(window.tracks_panel.add_button, Qt.MouseButton.LeftButton)
    stroke(window, 250.0)  # a second track: a short straight stroke of its own
    other = doc.track
    assert other.id != source.id
    doc.select_track(source.id)
    monkeypatch.setattr(CopyTimingDialog, "exec", lambda self: QDialog.DialogCode.Accepted)
    qtbot.mouseClick(window.tracks_panel.copy_button, Qt.MouseButton.LeftButton)
    copied = doc.scene.track(other.id)
    assert copied.settings == doc.scene.track(source.id).settings
    assert copied.timing.weights == ()  # the weight named nothing there
    assert "left out" in window.statusBar().currentMessage()
    path, out = tmp_path / "scene.json", tmp_path / "out.json"
    assert window.save_to(path)
    assert main(["retime", str(path), "-o", str(out)]) == 0


def _result_coloured_pixels(canvas) -> int:
    """Pixels of the result's colour (its ticks and sprite) on the canvas as painted."""
    image = canvas.grab().toImage().convertToFormat(QImage.Format.Format_RGB32)
    pixels = np.frombuffer(image.constBits(), np.uint8).reshape(image.height(), -1, 4)
    rgb = pixels[:, : image.width(), 2::-1].astype(int)
    want = np.array(QColor(theme.RESULT).getRgb()[:3])
    return int(np.sum(np.abs(rgb - want).sum(axis=2) < 30))


def test_track_hidden_or_not_soloed_is_not_drawn_while_current(window, qtbot):
    """The current track stayed drawn in full (ticks, sprites, diamonds) while hidden, or while
    another track was soloed, though the timeline and the player left it out."""
    doc = three_tracks(window, qtbot)
    table = window.tracks_panel.table
    click_cell(qtbot, table, 2, NAME)  # "stroke", the example, current
    assert doc.track.name == "stroke"
    shown = _result_coloured_pixels(window.canvas)
    assert shown > 200
    click_cell(qtbot, table, 2, SHOW)  # hide it
    assert not doc.track.visible
    assert _result_coloured_pixels(window.canvas) < 0.15 * shown  # (the legend keeps its swatch)
    click_cell(qtbot, table, 2, SHOW)  # shown again
    assert _result_coloured_pixels(window.canvas) > 0.9 * shown
    click_cell(qtbot, table, 0, SOLO)  # another soloed
    assert doc.track.name == "stroke"
    assert _result_coloured_pixels(window.canvas) < 0.15 * shown  # (the legend keeps its swatch)


def test_track_offset_moves_the_plots_playhead_with_it(window, qtbot):
    """After a track's start was dragged, the plots' playhead stayed at the old local time
    (and out of sight) until the playhead moved."""
    doc = three_tracks(window, qtbot)
    doc.set_playhead(0.9)
    track = doc.track
    doc.set_track_offset(track.id, 0.25)
    lines = window.panel._playheads
    assert lines and all(line.value() == pytest.approx(0.9 - 0.25) for line in lines), [
        line.value() for line in lines
    ]


def test_track_of_strokes_shows_no_keys_of_another_track(window, qtbot):
    """The greyed Keyframe timing boxes kept the keys track's "key 2 at 0.714 s, hold 6
    frames" after a stroke track was made current."""
    window.open_example("stroke")
    doc, canvas, panel = window.doc, window.canvas, window.timing_panel
    stroke_id = doc.current_id
    qtbot.mouseClick(window.tracks_panel.add_button, Qt.MouseButton.LeftButton)
    canvas.set_keyframe_mode(True)
    for x, y in [(100, 400), (300, 200), (500, 400)]:
        qtbot.mouseClick(canvas, Qt.MouseButton.LeftButton, pos=canvas.to_widget(x, y).toPoint())
    assert doc.motion.spec.keyed and doc.current_id != stroke_id
    panel.key_index.setValue(2)
    panel.key_hold.setValue(6)
    assert panel.key_time.value() > 0
    doc.select_track(stroke_id)
    assert not panel.key_time.isEnabled()
    assert (panel.key_index.value(), panel.key_time.value(), panel.key_hold.value()) == (
        panel.key_index.minimum(),
        panel.key_time.minimum(),
        panel.key_hold.minimum(),
    )


def test_track_keeps_its_colour_when_the_stack_changes(window, qtbot):
    """Colours followed the stacking order, so reordering or duplicating one track repainted
    the others (a sprite no longer recognisable by its colour)."""
    doc = three_tracks(window, qtbot)
    canvas = window.canvas
    before = {t.id: canvas.track_colour(t.id).name() for t in doc.tracks}
    assert len(set(before.values())) == 3
    doc.move_track(doc.tracks[0].id, 2)  # the bottom track to the top
    assert {t.id: canvas.track_colour(t.id).name() for t in doc.tracks} == before
    doc.select_track(doc.scene.named("stroke 2").id)
    qtbot.keyClick(window, Qt.Key.Key_D, Qt.KeyboardModifier.ControlModifier)  # Duplicate
    assert len(doc.tracks) == 4
    after = {t.id: canvas.track_colour(t.id).name() for t in doc.tracks}
    assert {k: after[k] for k in before} == before
    (new,) = set(after) - set(before)
    assert after[new] not in before.values()


def test_track_not_soloed_has_a_pale_bar_as_a_hidden_one(window, qtbot):
    """While another track was soloed, a track's bar kept its full colour, though it is
    neither shown, played nor exported (a hidden track's bar is pale)."""
    doc = three_tracks(window, qtbot)
    timeline = window.track_timeline
    timeline.resize(600, 160)
    names = [t.name for t in timeline.rows()]
    row = names.index("stroke 2")

    def lightness() -> float:
        image = timeline.grab().toImage()
        centre = timeline.bar_rect(row).center().toPoint()
        ratio = image.devicePixelRatio()
        return image.pixelColor(round(centre.x() * ratio), round(centre.y() * ratio)).lightnessF()

    doc.select_track(doc.scene.named("stroke").id)
    full = lightness()
    click_cell(
        qtbot,
        window.tracks_panel.table,
        [t.name for t in window.tracks_panel.rows()].index("stroke 3"),
        SOLO,
    )
    assert not any(t.name == "stroke 2" for t in doc.shown_tracks())
    assert lightness() > full + 0.03


def test_track_fit_leaves_room_for_the_legend(window, qtbot, tmp_path):
    """After View ▸ Fit in a small window the paths and their hold markers stay below the
    legend's two lines (they covered them)."""
    data = json.loads(asset("examples/stroke.json").read_text())
    points = data["original"]["points"]
    data["original"]["points"] = [[y, x] for x, y in points]  # on end: taller than wide
    path = tmp_path / "tall.json"
    path.write_text(json.dumps(data))
    assert window.open_file(path, ask=False)
    window.resize(960, 700)
    QApplication.processEvents()
    canvas = window.canvas
    canvas.fit()
    canvas.settle_view()
    QApplication.processEvents()
    top = float(window.doc.original.points[:, 1].min())
    assert canvas.to_widget(0.0, top).y() >= LEGEND_ROOM
    markers = canvas.markers()
    assert markers and min(m.at.y() for m in markers) - 6 >= 0  # inside the canvas
    legend = QRectF(0, 0, canvas.width() / 2, LEGEND_ROOM - 4)
    assert not any(legend.contains(m.at) for m in markers)


def test_track_names_go_where_they_cover_no_sprite_and_no_other_name():
    """A name is placed beside its ring where it covers no sprite and no name placed before it,
    inside the canvas ("stroke" read "strok" under another track's sprite)."""
    from PySide6.QtGui import QFont, QFontMetricsF

    from holdframe.ui.canvas import name_box, place_name

    metrics = QFontMetricsF(QFont())
    view = QRectF(0, 0, 400, 300)
    centre, half, width = QPointF(200, 150), 10.0, 60.0
    assert place_name(centre, half, width, metrics, [], view) == 0  # right and above
    right_up = name_box(centre, half, width, metrics, 0)
    sprite = QRectF(right_up.center() - QPointF(8, 8), right_up.center() + QPointF(8, 8))
    corner = place_name(centre, half, width, metrics, [sprite], view)
    assert corner == 1 and not name_box(centre, half, width, metrics, 1).intersects(sprite)
    # every corner taken: the first inside the canvas, and at the top edge one below
    boxes = [name_box(centre, half, width, metrics, c) for c in range(4)]
    assert place_name(centre, half, width, metrics, boxes, view) == 0
    top = QPointF(200, 12)
    assert place_name(top, half, width, metrics, [], view) == 2  # above would be cut


def test_track_capture_not_current_is_drawn_in_an_inset(window, qtbot, tmp_path):
    """A capture is drawn in a view of its own, so with a 2-D track current it was not drawn
    at all; now its figure shows in an inset of the sheet, in its colour, moving with the
    playhead, and goes when it is hidden."""
    from dataclasses import replace

    from holdframe.scene.file import scene_json
    from tests.scene.test_tracks import three_track_scene

    scene = three_track_scene()
    walker = replace(scene.tracks[2], visible=True, locked=False)
    path = tmp_path / "mixed.json"
    path.write_text(json.dumps(scene_json(scene.with_track(walker))))
    assert window.open_file(path, ask=False)
    doc, canvas = window.doc, window.canvas
    doc.select_track(doc.scene.named("ball").id)
    QApplication.processEvents()
    ((track, box),) = canvas.capture_insets()
    assert track.name == "walker" and canvas.rect().contains(box.toRect())
    colour = canvas.track_colour(track.id)

    def inset(at: float) -> QImage:
        doc.set_playhead(at)
        QApplication.processEvents()
        ratio = canvas.devicePixelRatioF()
        return canvas.grab().toImage().copy(QRect(*(round(v * ratio) for v in box.getRect())))

    early, late = inset(1.5), inset(4.0)
    assert _count_near(early, colour) > 100  # the figure, in its track's colour
    a = np.frombuffer(early.constBits(), np.uint8)
    b = np.frombuffer(late.constBits(), np.uint8)
    assert np.count_nonzero(a != b) > 100  # it walks with the playhead
    doc.set_track_flag(track.id, "visible", False)
    QApplication.processEvents()
    assert canvas.capture_insets() == []
    assert _count_near(inset(4.0), colour) < 10


def test_track_a_stroke_recorded_over_a_capture_is_a_stroke_in_px(window, qtbot, tmp_path):
    """A stroke recorded over a capture track (a retake of it) kept the capture's units
    (space "bvh") and the tracks list still called it a capture; choosing the capture's take
    again brings its own units back."""
    from dataclasses import replace

    from holdframe.scene.file import scene_json
    from holdframe.ui.tracks_panel import KIND
    from tests.scene.test_tracks import three_track_scene

    scene = three_track_scene()
    walker = replace(scene.tracks[2], visible=True, locked=False)
    path = tmp_path / "mixed.json"
    path.write_text(json.dumps(scene_json(scene.with_track(walker))))
    assert window.open_file(path, ask=False)
    doc, table = window.doc, window.tracks_panel.table
    doc.select_track(doc.scene.named("walker").id)
    assert doc.track.units["space"] == "bvh"
    stroke(window, 250.0)
    QApplication.processEvents()
    track = doc.scene.named("walker")
    assert track.kind == "sketch" and track.units["space"] == "px"
    row = window.tracks_panel.row_of(track.id)
    assert table.item(row, KIND).text() == "stroke"
    doc.choose_take(0)
    QApplication.processEvents()
    track = doc.scene.named("walker")
    assert track.kind == "mocap" and track.units["space"] == "bvh"
    assert table.item(row, KIND).text() == "capture"


def test_track_duplicate_and_an_edit_after_an_undo_say_so(window, qtbot):
    """Duplicate Track said nothing, and an edit that says nothing of itself (Reset Timing)
    after an undo left "Undid: …" up, as if the undo were the last thing done."""
    doc = three_tracks(window, qtbot)
    bar = window.statusBar()
    name = doc.track.name
    window.tracks_panel.duplicate_button.click()
    assert bar.currentMessage() == f"Duplicated {name} as {name} copy"
    window.undo_action.trigger()
    assert bar.currentMessage() == "Undid: Duplicate Track"
    doc.set_params("sigma_s", sigma_s=0.3)  # an edit that writes nothing in the status bar
    assert bar.currentMessage() == ""
