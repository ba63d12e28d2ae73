"""The editor as a new user tries it (issue 23), each step driven by real mouse and key events."""

from __future__ import annotations

import itertools
import re
import shutil

import numpy as np
import pyqtgraph as pg
import pytest
from PySide6.QtCore import QEvent, QMimeData, QPoint, QPointF, QRect, Qt, QUrl
from PySide6.QtGui import QColor, QDragEnterEvent, QDragMoveEvent, QDropEvent, QHelpEvent
from PySide6.QtWidgets import (
    QAbstractButton,
    QAbstractScrollArea,
    QAbstractSpinBox,
    QApplication,
    QComboBox,
    QLabel,
    QLineEdit,
    QMessageBox,
    QSlider,
    QTextEdit,
    QToolTip,
    QWidget,
)

from holdframe.resources import asset
from holdframe.ui import theme
from tests.ui.settle import settle

from .test_editor import draw_stroke, zigzag

CTRL = Qt.KeyboardModifier.ControlModifier
CTRL_SHIFT = Qt.KeyboardModifier.ControlModifier | Qt.KeyboardModifier.ShiftModifier


def focused(window):
    return QApplication.focusWidget() or window


# -- undo after a typed value ----------------------------------------------------------------


def number_box(window, which: str):
    """(the box, a function reading the document's value it edits, a value to type)."""
    doc = window.doc
    if which == "weight":
        source = window.timing_panel.selected_source()
        assert source is not None and window.timing_panel.weight.isEnabled()
        return window.timing_panel.weight, lambda: doc.hold_weight(source), ("2.5", 2.5)
    if which == "sigma_s":
        return window.panel.sigma_s.spin, lambda: doc.params.sigma_s, ("200", 0.2)
    ease = window.panel.controls["animation-bilateral"].widgets["ease"].spin
    return ease, lambda: doc.params.ease, ("120", 0.12)


def type_value(qtbot, spin, text: str) -> None:
    qtbot.mouseClick(spin, Qt.MouseButton.LeftButton)
    spin.selectAll()
    qtbot.keyClicks(spin, text)


@pytest.mark.parametrize("which", ["weight", "sigma_s", "ease"])
def test_ctrl_z_undoes_a_value_typed_and_entered(window, qtbot, which):
    window.open_example("stroke")
    spin, value, (text, typed) = number_box(window, which)
    before = value()
    type_value(qtbot, spin, text)
    qtbot.keyClick(spin, Qt.Key.Key_Return)
    assert value() == pytest.approx(typed)
    if which != "weight":  # the step is named as the panel names the control
        label = {"sigma_s": "Hold reach σs", "ease": "Ease"}[which]
        assert window.doc.undo_stack.undoText() == f"Change {label}"
    qtbot.keyClick(focused(window), Qt.Key.Key_Z, CTRL)
    assert value() == pytest.approx(before)
    shown = 1 if which == "weight" else 1000  # σs and ease are shown in ms
    assert spin.value() == pytest.approx(before * shown)
    qtbot.keyClick(focused(window), Qt.Key.Key_Z, CTRL_SHIFT)
    assert value() == pytest.approx(typed)


def test_ctrl_z_in_the_weight_box_after_tab_undoes_the_document(window, qtbot):
    window.open_example("stroke")
    spin, value, (text, typed) = number_box(window, "weight")
    before = value()
    type_value(qtbot, spin, text)
    qtbot.keyClick(spin, Qt.Key.Key_Tab)  # the value is taken; the keys go to the next box
    assert value() == pytest.approx(typed)
    assert focused(window) is not window.canvas
    qtbot.keyClick(focused(window), Qt.Key.Key_Z, CTRL)
    assert value() == pytest.approx(before)


def test_ctrl_z_while_typing_undoes_the_typing_not_the_document(window, qtbot):
    window.open_example("stroke")
    spin, _value, (text, _typed) = number_box(window, "weight")
    steps = window.doc.undo_stack.count()
    type_value(qtbot, spin, text)
    qtbot.keyClick(spin, Qt.Key.Key_Z, CTRL)
    assert window.doc.undo_stack.count() == steps  # nothing was taken, nothing undone
    assert spin.lineEdit().text() != text


# -- the window at 1024 × 700 and 1600 × 1000 ------------------------------------------------

WALK = asset("examples/mocap/cmu_131_01_start_walk_stop.bvh")
SIZES = [(1024, 700), (1600, 1000)]
CONTROLS = (QAbstractSpinBox, QAbstractButton, QComboBox, QSlider, QLineEdit, QLabel)


def show_kind(window, qtbot, kind: str) -> None:
    if kind == "sketch":
        window.open_example("stroke")
    elif kind == "keyframes":
        window.new_keyframes()
        for x, y in ((200, 400), (480, 200), (760, 420)):
            window.canvas.add_key(x, y)
        assert window.timing_panel.keys_box.isVisible()
    elif kind == "rigid":
        assert window.simulate("tumble", {})
    else:
        assert window.open_file(WALK)
    settle(window.doc)  # every change's figures land from off the GUI thread, re-laid out


def window_rect(widget, window) -> QRect:
    return QRect(widget.mapTo(window, QPoint(0, 0)), widget.size())


def cut_off(window) -> list[str]:
    """The visible controls and plots of ``window`` that are not shown whole: partly outside
    an ancestor (except below a scroll area's fold: it scrolls) or narrower than they need."""
    found = []
    shown = [
        w
        for w in window.findChildren(QWidget)
        if isinstance(w, (*CONTROLS, pg.GraphicsView, QTextEdit)) and w.isVisibleTo(window)
    ]
    for w in shown:
        if isinstance(w, QLineEdit) and isinstance(w.parentWidget(), QAbstractSpinBox):
            continue  # a spin box's own line: the spin box is checked
        rect = window_rect(w, window)
        name = f"{type(w).__name__} {getattr(w, 'text', lambda: '')()!r}"
        if isinstance(w, QAbstractSpinBox):  # its text fits beside its arrows
            edit = w.lineEdit()
            if edit.fontMetrics().horizontalAdvance(w.text()) > edit.width() - 2:
                found.append(f"{name}: its text is wider than its box")
        elif isinstance(w, QComboBox | QAbstractButton | QSlider):
            least = w.minimumSizeHint()
            if w.width() < least.width() or w.height() < least.height():
                found.append(f"{name}: {w.size().toTuple()} < {least.toTuple()}")
            if isinstance(w, QComboBox):  # its choice shows whole beside its arrow
                text = w.fontMetrics().horizontalAdvance(w.currentText())
                if text > w.width() - 24:
                    found.append(f"QComboBox {w.currentText()!r}: cut off")
        a = w.parentWidget()
        while a is not None and a is not window:
            outer = window_rect(a, window)
            scrolls = isinstance(a.parentWidget(), QAbstractScrollArea) and (
                a is a.parentWidget().viewport()
            )
            if scrolls:  # only up and down, and then with a scroll bar
                inside = outer.left() <= rect.left() and rect.right() <= outer.right()
                area = a.parentWidget()
                if rect.bottom() > outer.bottom() and not area.verticalScrollBar().isVisible():
                    found.append(f"{name}: below {type(area).__name__} without a scroll bar")
            else:
                inside = outer.contains(rect)
            if not inside:
                found.append(f"{name}: {rect.getRect()} outside {type(a).__name__}")
                break
            if scrolls:
                rect = rect.intersected(outer)  # what the scroll area shows of it
                if rect.isEmpty():
                    break  # all of it below the fold: scrolled to
            a = a.parentWidget()
    for label in window.findChildren(QLabel):
        if not (label.wordWrap() and label.isVisibleTo(window)):
            continue
        if label.height() < label.heightForWidth(label.width()):
            found.append(f"QLabel {label.text()[:30]!r}: its lines are cut through")
    clock = window.transport.time_label
    if clock.isVisibleTo(window) and (
        clock.fontMetrics().horizontalAdvance(clock.text()) > clock.contentsRect().width()
    ):
        found.append(f"the player's time {clock.text()!r} is cut off")
    length = window.timing_panel.length
    if length.isVisibleTo(window):
        text_width = length.fontMetrics().horizontalAdvance(length.text())
        if text_width > length.contentsRect().width() - 4:
            found.append(f"the hold's length {length.text()!r} is cut off")
    return found


@pytest.mark.parametrize("size", SIZES, ids=lambda s: f"{s[0]}x{s[1]}")
@pytest.mark.parametrize("kind", ["sketch", "keyframes", "rigid", "mocap"])
def test_nothing_is_cut_off(window, qtbot, kind, size):
    show_kind(window, qtbot, kind)
    window.resize(*size)
    qtbot.waitUntil(lambda: window.size().toTuple() == size, timeout=30_000)
    QApplication.processEvents()
    assert cut_off(window) == []
    # the canvas keeps a useful size, and the plots show their Result column
    assert window.canvas.width() >= 480 and window.canvas.height() >= 300
    result = window.panel.plots.getItem(0, 1)
    assert result.sceneBoundingRect().right() <= window.panel.plots.viewport().width() + 1


def test_nothing_is_cut_off_with_the_takes_open(window, qtbot):
    from holdframe.ui.screen import EDITOR_SIZE

    window.resize(*EDITOR_SIZE)
    window.open_example("stroke")
    settle(window.doc)
    window.takes_action.setChecked(True)  # (it opens by itself at a second take)
    for _ in range(5):  # (the dock's and then the scroll area's layout)
        QApplication.processEvents()
    assert cut_off(window) == []


def test_no_slider_is_squeezed_to_its_handle_in_the_narrowest_window(window, qtbot):
    from holdframe.ui.panel import SLIDER_MIN_PX

    window.open_example("stroke")
    window.resize(600, 500)  # (the window keeps its least size)
    QApplication.processEvents()
    sliders = [s for s in window.panel.findChildren(QSlider) if s.isVisibleTo(window)]
    assert sliders
    assert min(s.width() for s in sliders) >= SLIDER_MIN_PX


def test_the_panel_is_never_squeezed_past_its_controls(window, qtbot):
    window.open_example("stroke")
    window.resize(1024, 700)
    splitter = window.centralWidget()
    splitter.setSizes([2000, 10])  # the user drags the handle all the way right
    QApplication.processEvents()
    assert cut_off(window) == []
    splitter.setSizes([10, 2000])
    QApplication.processEvents()
    assert cut_off(window) == []
    assert window.canvas.width() >= 480


@pytest.mark.parametrize("size", SIZES, ids=lambda s: f"{s[0]}x{s[1]}")
def test_the_paper_fills_the_canvas(window, qtbot, size):
    window.open_example("stroke")
    window.resize(*size)
    QApplication.processEvents()
    image = window.canvas.grab().toImage()
    w, h = image.width(), image.height()
    paper = QColor(theme.PAPER).rgb()
    edges = [(x, y) for x in (1, w // 2, w - 2) for y in (1, h - 2)]
    edges += [(1, h // 2), (w - 2, h // 2)]
    assert [image.pixelColor(x, y).name() for x, y in edges if image.pixel(x, y) != paper] == []


# -- keyframes land under the click ----------------------------------------------------------


@pytest.mark.parametrize("start", ["empty", "example"])
def test_each_key_lands_exactly_under_its_click(window, qtbot, start):
    if start == "example":
        window.open_example("stroke")
    else:
        window.new_document()
    canvas = window.canvas
    qtbot.keyClick(canvas, Qt.Key.Key_K)
    assert canvas.keyframe_mode
    QApplication.processEvents()  # a user's next click comes after the window is laid out
    clicks = [QPoint(140, 300), QPoint(300, 120), QPoint(420, 330), QPoint(250, 260)]
    for n, click in enumerate(clicks, start=1):
        qtbot.mouseClick(canvas, Qt.MouseButton.LeftButton, pos=click)
        QApplication.processEvents()
        keys = canvas.keys()
        assert len(keys) == n
        for key, placed in zip(keys, clicks[:n], strict=True):
            shown = canvas.to_widget(*key)
            assert abs(shown.x() - placed.x()) <= 1 and abs(shown.y() - placed.y()) <= 1
    assert window.timing_panel.keys_box.isVisible()


# -- what the title and the hold's length say ------------------------------------------------


def title(window) -> str:
    """The window's title as the window manager shows it ("[*]" becomes "*" when modified)."""
    return window.windowTitle().replace("[*]", "*" if window.isWindowModified() else "")


def record(window) -> None:
    points, times = zigzag()
    draw_stroke(window.canvas, points, times)


def test_recording_over_the_example_makes_an_untitled_document(window, qtbot):
    window.open_example("stroke")
    assert title(window) == "Example: stroke — Holdframe"
    window.panel.sigma_s.spin.setValue(200)  # an edit of the example is still the example
    assert title(window) == "Example: stroke* — Holdframe"
    record(window)
    assert window.canvas.recorded
    assert title(window) == "Untitled* — Holdframe"
    qtbot.keyClick(window.canvas, Qt.Key.Key_Z, CTRL)  # the example's motion is back
    assert title(window) == "Example: stroke* — Holdframe"
    assert window.simulate("bounce", {})
    assert title(window) == "Untitled* — Holdframe"


def crash_and_restore(window, second, monkeypatch) -> str:
    """The first window's autosave restored in the second; what the restore question said."""
    window.autosave_now()
    assert window.autosaver.wait() and window.autosave_path.is_file()
    window.autosaver.release_lock()  # the first window's process dies: the OS drops its lock
    yes = QMessageBox.StandardButton.Yes
    said: list[str] = []
    monkeypatch.setattr(QMessageBox, "question", lambda *a, **k: said.append(a[2]) or yes)
    assert second.offer_recovery()
    return said[0]


def test_a_restored_autosave_says_so(window, second, monkeypatch, request):
    window.open_example("stroke")
    record(window)
    asked = crash_and_restore(window, second, monkeypatch)
    assert "the unsaved work on an untitled document from " in asked
    assert title(second) == "Restored autosave* — Holdframe"
    assert second.display_name() == "Restored autosave"
    asked = request.getfixturevalue("questions_cancelled")  # (after the restore's own)
    assert not second.maybe_save()
    assert [text for _, text in asked] == ["Save the changes to the restored autosave?"]


def test_a_restored_autosave_of_a_saved_file_names_the_file(window, second, monkeypatch, tmp_path):
    record(window)
    assert window.save_to(tmp_path / "hop.json")
    window.panel.sigma_s.spin.setValue(250)
    asked = crash_and_restore(window, second, monkeypatch)
    # (the question named nothing: which work, from when)
    assert re.search(r"Restore the unsaved work on hop\.json from \d\d:\d\d\?", asked), asked
    assert title(second) == "hop.json* — Holdframe"
    assert second.doc.params.sigma_s == pytest.approx(0.25)


@pytest.mark.parametrize("fps", [24, 12, 30])
def test_a_holds_seconds_are_its_frames_at_the_chart_rate(window, qtbot, fps):
    window.open_example("stroke")
    window.doc.set_chart_fps(fps)
    QApplication.processEvents()
    canvas = window.canvas
    held = [m for m in canvas.markers() if m.frames > 1]
    assert held
    for marker in held:
        qtbot.mouseClick(canvas, Qt.MouseButton.LeftButton, pos=marker.at.toPoint())
        text = window.timing_panel.length.text()
        match = re.fullmatch(r"(\d+) frames = (\d+\.\d\d) s", text)
        assert match, text
        frames, seconds = int(match[1]), float(match[2])
        assert frames == marker.frames  # the diamond's ×N
        assert seconds == pytest.approx(frames / fps, abs=0.005)


# -- a dropped file is copied, never moved ---------------------------------------------------


def drag_a_file(window, path, actions, modifiers) -> list[tuple]:
    """Drag ``path`` onto the canvas and drop it, as a file manager does: enter, move, drop
    (a drop reaches only the widget that took the drag when it entered). For each event:
    (the action proposed, whether it was accepted, the action the source is told)."""
    data = QMimeData()
    data.setUrls([QUrl.fromLocalFile(str(path))])
    pos = window.canvas.mapTo(window, QPoint(100, 100))
    button = Qt.MouseButton.LeftButton
    events = [
        QDragEnterEvent(pos, actions, data, button, modifiers),
        QDragMoveEvent(pos + QPoint(5, 5), actions, data, button, modifiers),
        QDropEvent(QPointF(pos + QPoint(5, 5)), actions, data, button, modifiers),
    ]
    told = []
    for event in events:
        proposed = event.proposedAction()
        QApplication.sendEvent(window, event)
        told.append((proposed, event.isAccepted(), event.dropAction()))
    return told


def test_a_dropped_file_is_taken_as_a_copy(window, tmp_path):
    path = tmp_path / "wave.json"
    shutil.copy(asset("examples/wave.json"), path)
    both = Qt.DropAction.CopyAction | Qt.DropAction.MoveAction
    shift = Qt.KeyboardModifier.ShiftModifier  # the drag source proposes a move
    move, copy = Qt.DropAction.MoveAction, Qt.DropAction.CopyAction
    assert drag_a_file(window, path, both, shift) == [(move, True, copy)] * 3
    assert window.doc.path == path and path.is_file()


def test_a_drag_that_can_only_move_the_file_is_refused(window, tmp_path):
    path = tmp_path / "wave.json"
    shutil.copy(asset("examples/wave.json"), path)
    move = Qt.DropAction.MoveAction
    told = drag_a_file(window, path, move, Qt.KeyboardModifier.NoModifier)
    assert [accepted for _, accepted, _ in told[:2]] == [False, False]
    assert window.doc.path is None and path.is_file()


# -- the diamonds explain themselves ----------------------------------------------------------


def markers_by_kind(window):
    markers = window.canvas.markers()
    hollow = next(m for m in markers if m.frames == 0 and m.inserted is None)
    solid = next(m for m in markers if m.frames > 1 and m.inserted is None)
    return hollow, solid


def test_hovering_a_diamond_says_what_it_is_in_the_status_bar(window, qtbot):
    window.open_example("stroke")
    window.player.pause()
    window.doc.wait_for_figures()  # (what lands off the GUI thread has landed: no message
    QApplication.processEvents()  # of its own comes between the hover and the reading)
    canvas, bar = window.canvas, window.statusBar()
    hollow, solid = markers_by_kind(window)

    def hover(marker, says: str) -> str:
        # (from elsewhere first: a move to where the pointer already is, left there by an
        # earlier test's window of the same size, is no event; and offscreen, under a loaded
        # machine, a stray Leave from an earlier window's tooltip can clear the bar: hovered
        # again, it says it)
        for _ in range(3):
            qtbot.mouseMove(canvas, QPoint(2, canvas.height() - 2))
            qtbot.mouseMove(canvas, marker.at.toPoint())
            if bar.currentMessage().startswith(says):
                break
        return bar.currentMessage()

    message = hover(hollow, "Hollow diamond: an extreme pose the result passes")
    assert message.startswith("Hollow diamond: an extreme pose the result passes")
    assert "Drag it up" in message
    message = hover(solid, "Solid diamond")
    assert message.startswith(f"Solid diamond: a hold, the pose shows for ×{solid.frames} frames")
    # its hold weighted meanwhile (a drag of it, the Weight box): what it says follows
    doc = window.doc
    doc.set_hold_weight(solid.hold.source, 2.0)
    QApplication.processEvents()
    grown = next(m for m in canvas.markers() if m.hold.source == solid.hold.source)
    assert grown.frames > solid.frames
    assert (grown.at - solid.at).manhattanLength() < 3  # (still under the cursor)
    assert f"×{grown.frames} frames" in bar.currentMessage()
    assert "now 2.0" in bar.currentMessage()
    qtbot.mouseMove(canvas, QPoint(canvas.width() - 5, canvas.height() - 5))  # off the markers
    assert bar.currentMessage() == ""


def test_a_diamonds_tooltip_says_what_it_is(window, qtbot):
    window.open_example("stroke")
    window.player.pause()
    QApplication.processEvents()
    canvas = window.canvas
    hollow, solid = markers_by_kind(window)
    for marker, start in ((hollow, "Hollow diamond"), (solid, "Solid diamond")):
        pos = marker.at.toPoint()
        QApplication.sendEvent(
            canvas, QHelpEvent(QEvent.Type.ToolTip, pos, canvas.mapToGlobal(pos))
        )
        assert QToolTip.isVisible() and QToolTip.text().startswith(start)
    QToolTip.hideText()


def test_the_legend_draws_a_solid_and_a_hollow_diamond(window, qtbot):
    window.open_example("stroke")
    window.player.pause()
    window.doc.set_playhead(0.0)
    QApplication.processEvents()
    image = window.canvas.grab().toImage()
    hold, white = QColor(theme.HOLD), QColor(theme.WHITE)

    def near(c: QColor, target: QColor) -> bool:
        return max(abs(c.red() - target.red()), abs(c.green() - target.green()),
                   abs(c.blue() - target.blue())) < 40  # fmt: skip

    y = 36  # the legend's second line: diamonds centred 4 px above its baseline at 40
    row = [image.pixelColor(x, y) for x in range(0, 320)]
    red = [x for x, c in enumerate(row) if near(c, hold)]
    assert red, "no diamond in the legend"
    runs = np.split(np.array(red), np.flatnonzero(np.diff(red) > 1) + 1)
    solid = [r for r in runs if len(r) >= 6]  # a filled diamond: one run across
    hollow = [
        (a, b)
        for a, b in itertools.pairwise(runs)
        if 3 <= b[0] - a[-1] <= 12 and all(near(row[x], white) for x in range(a[-1] + 2, b[0] - 1))
    ]
    assert solid and hollow
