"""Real Qt mouse events with chosen timestamps, sent to a widget."""

from __future__ import annotations

from PySide6.QtCore import QEvent, QPointF, Qt
from PySide6.QtGui import QMouseEvent
from PySide6.QtWidgets import QApplication, QWidget


def send_mouse(widget: QWidget, kind: QEvent.Type, pos: QPointF, timestamp_ms: int) -> None:
    buttons = (
        Qt.MouseButton.NoButton
        if kind == QEvent.Type.MouseButtonRelease
        else Qt.MouseButton.LeftButton
    )
    event = QMouseEvent(
        kind,
        pos,
        widget.mapToGlobal(pos),
        Qt.MouseButton.LeftButton if kind != QEvent.Type.MouseMove else Qt.MouseButton.NoButton,
        buttons,
        Qt.KeyboardModifier.NoModifier,
    )
    event.setTimestamp(timestamp_ms)
    QApplication.sendEvent(widget, event)


def draw_stroke(widget: QWidget, points: list[tuple[float, float]], times_ms: list[int]) -> None:
    """Press at the first point, move through the rest, release at the last (widget pixels)."""
    send_mouse(widget, QEvent.Type.MouseButtonPress, QPointF(*points[0]), times_ms[0])
    for p, t in zip(points[1:-1], times_ms[1:-1], strict=True):
        send_mouse(widget, QEvent.Type.MouseMove, QPointF(*p), t)
    send_mouse(widget, QEvent.Type.MouseButtonRelease, QPointF(*points[-1]), times_ms[-1])


def pen_device():
    from PySide6.QtGui import QInputDevice, QPointingDevice

    caps = QInputDevice.Capability.Position | QInputDevice.Capability.Pressure
    return QPointingDevice(
        "test pen",
        4242,
        QInputDevice.DeviceType.Stylus,
        QPointingDevice.PointerType.Pen,
        caps,
        1,
        2,
    )


def draw_pen_stroke(widget: QWidget, points, times_ms, pressures) -> None:
    """A tablet stroke: press, moves and release, each with its timestamp and pressure."""
    from PySide6.QtGui import QTabletEvent

    device = pen_device()
    kinds = (
        [QEvent.Type.TabletPress]
        + [QEvent.Type.TabletMove] * (len(points) - 2)
        + [QEvent.Type.TabletRelease]
    )
    for kind, p, t, pressure in zip(kinds, points, times_ms, pressures, strict=True):
        pos = QPointF(*p)
        button = Qt.MouseButton.LeftButton
        event = QTabletEvent(
            kind,
            device,
            pos,
            widget.mapToGlobal(pos),
            pressure,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            Qt.KeyboardModifier.NoModifier,
            button,
            button,
        )
        event.setTimestamp(t)
        QApplication.sendEvent(widget, event)
