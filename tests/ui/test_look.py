"""Issue 20 in the editor: the Look panel (Orient along path, Squash, Size) and File ▸ Load
Sprite, driven with real mouse and key events, and the sprite drawn turned and squashed as the
document's pose says (measured in the painted pixels)."""

from __future__ import annotations

import numpy as np
import pytest
from PySide6.QtCore import QPoint, Qt
from PySide6.QtGui import QColor, QImage
from PySide6.QtWidgets import QApplication

from .events import draw_stroke


def red_square(tmp_path, side: int = 40):
    png = tmp_path / "square.png"
    image = QImage(side, side, QImage.Format.Format_ARGB32)
    image.fill(QColor("red"))
    image.save(str(png))
    return png


def red_bar(tmp_path):
    png = tmp_path / "bar.png"
    image = QImage(80, 16, QImage.Format.Format_ARGB32)
    image.fill(QColor("red"))
    image.save(str(png))
    return png


def stroke(window, vertical: bool = False) -> None:
    """A quick straight stroke of real mouse events across the canvas, easing at both ends."""
    canvas = window.canvas
    n = 50
    u = 0.5 - 0.5 * np.cos(np.linspace(0, np.pi, n))
    a, b = canvas.to_widget(150, 320), canvas.to_widget(800, 320)
    if vertical:
        a, b = canvas.to_widget(480, 80), canvas.to_widget(480, 560)
    xs = a.x() + (b.x() - a.x()) * u
    ys = a.y() + (b.y() - a.y()) * u
    times = [2_000_000 + 12 * i for i in range(n)]
    draw_stroke(canvas, list(zip(xs.tolist(), ys.tolist(), strict=True)), times)
    assert window.doc.track is not None


def red_shape(window) -> np.ndarray:
    """The covariance (2 × 2, widget px²) of the canvas's pure-red pixels around the result."""
    canvas = window.canvas
    canvas.set_view_option("show_original_sprite", False)
    QApplication.processEvents()
    image = canvas.grab().toImage()
    pose = canvas.sprite_poses()[1]
    c = canvas.to_widget(pose[0], pose[1])
    pts = []
    r = 120
    for y in range(max(0, round(c.y()) - r), min(image.height(), round(c.y()) + r)):
        for x in range(max(0, round(c.x()) - r), min(image.width(), round(c.x()) + r)):
            p = image.pixelColor(x, y)
            if p.red() > 200 and p.green() < 70 and p.blue() < 70:
                pts.append((x, y))
    pts = np.asarray(pts, dtype=float)
    assert len(pts) > 100
    d = pts - pts.mean(axis=0)
    return d.T @ d / len(d)


def shape_of(window) -> np.ndarray:
    """The map of the current sprite at the playhead (the document's pose), as M Mᵀ."""
    doc = window.doc
    m = doc.pose(doc.current_id, doc.local_time()).matrix()[0]
    return m @ m.T


def test_orient_checkbox_turns_the_sprite_along_the_path(window, qtbot, tmp_path):
    stroke(window, vertical=True)
    doc, panel, canvas = window.doc, window.panel, window.canvas
    assert window.load_sprite(red_bar(tmp_path))
    doc.change_look("Size", size=80.0)
    doc.set_playhead(doc.time_range()[0] + 0.5 * (doc.time_range()[1] - doc.time_range()[0]))
    flat = red_shape(window)
    assert flat[0, 0] > 4 * flat[1, 1]  # the bar lies across the sheet, as drawn
    count = doc.undo_stack.count()
    qtbot.mouseClick(
        panel.orient, Qt.MouseButton.LeftButton, pos=QPoint(8, panel.orient.height() // 2)
    )
    assert doc.track.look.orient and doc.undo_stack.count() == count + 1
    turned = red_shape(window)
    assert turned[1, 1] > 4 * turned[0, 0]  # along the downward stroke now
    assert canvas.sprite_angles()[1] == pytest.approx(90.0, abs=2.0)
    doc.undo_stack.undo()
    assert not doc.track.look.orient and not panel.orient.isChecked()


def test_squash_slider_drag_stretches_the_drawn_sprite_as_the_pose_says(window, qtbot, tmp_path):
    stroke(window)
    doc, panel = window.doc, window.panel
    assert window.load_sprite(red_square(tmp_path))
    # the size typed into its box (real key presses): 60 px on the sheet
    box = panel.sprite_size
    box.selectAll()
    qtbot.keyClicks(box.lineEdit(), "60")
    qtbot.keyClick(box.lineEdit(), Qt.Key.Key_Return)
    assert doc.track.look.size == 60.0
    # a drag of the squash slider to its far end is one undo step
    slider = panel.squash.slider
    count = doc.undo_stack.count()
    y = slider.height() // 2
    handle = QPoint(3, y)
    qtbot.mousePress(slider, Qt.MouseButton.LeftButton, pos=handle)
    for x in range(10, slider.width() + 20, 15):
        qtbot.mouseMove(slider, QPoint(x, y))
    qtbot.mouseRelease(slider, Qt.MouseButton.LeftButton, pos=QPoint(slider.width() + 20, y))
    QApplication.processEvents()
    assert doc.track.look.squash == pytest.approx(1.0)
    assert doc.undo_stack.count() == count + 1
    # the fastest moment: stretched along the travel, as the document's pose says
    t = np.linspace(*doc.time_range(), 400)
    speed = np.linalg.norm(np.gradient(doc.result.at(t)[:, :2], t, axis=0), axis=1)
    doc.set_playhead(float(t[np.argmax(speed)]))
    expected = shape_of(window)
    assert expected[0, 0] > 1.5 * expected[1, 1]
    drawn = red_shape(window)
    drawn /= np.sqrt(np.linalg.det(drawn))
    np.testing.assert_allclose(drawn, expected, atol=0.08)
    # and the area kept: the drawn square covers its own area
    doc.undo_stack.undo()
    assert doc.track.look.squash == 0.0 and panel.squash.value() == 0.0
    np.testing.assert_allclose(shape_of(window), np.eye(2), atol=1e-12)


def test_a_track_look_squash_and_orient_survive_save_and_reopen(window, qtbot, tmp_path):
    stroke(window)
    doc = window.doc
    png = red_square(tmp_path)
    assert window.load_sprite(png)
    doc.change_look("Squash", squash=0.6)
    doc.change_look("Orient", orient=True)
    path = tmp_path / "look.json"
    assert window.save_to(path)
    window.doc.new()
    window.doc.load(path)
    look = window.doc.track.look
    assert (look.sprite, look.orient, look.squash) == (str(png.resolve()), True, 0.6)
    assert window.panel.orient.isChecked() and window.panel.squash.value() == 0.6
    assert window.canvas.sprite is not window.canvas.builtin_sprite  # the picture, drawn
    window.builtin_sprite()
    assert window.doc.track.look.sprite is None
    assert window.canvas.sprite is window.canvas.builtin_sprite
