"""Real Qt mouse events with chosen timestamps, sent to a widget."""

from __future__ import annotations

from PySide6.QtCore import QEvent, QPoint, QPointF, Qt
from PySide6.QtGui import QMouseEvent, QWheelEvent
from PySide6.QtWidgets import QApplication, QWidget


def send_mouse(
    widget: QWidget,
    kind: QEvent.Type,
    pos: QPointF,
    timestamp_ms: int,
    button: Qt.MouseButton | None = None,
    buttons: Qt.MouseButton | None = None,
) -> None:
    """A mouse event of ``kind`` at ``pos``: by default the left button's (pressed, moved
    with it held, released); ``button`` (the one that changed) and ``buttons`` (those held)
    for any other."""
    if buttons is None:
        buttons = (
            Qt.MouseButton.NoButton
            if kind == QEvent.Type.MouseButtonRelease
            else Qt.MouseButton.LeftButton
        )
    if button is None:
        button = (
            Qt.MouseButton.LeftButton if kind != QEvent.Type.MouseMove else Qt.MouseButton.NoButton
        )
    event = QMouseEvent(
        kind, pos, widget.mapToGlobal(pos), button, buttons, Qt.KeyboardModifier.NoModifier
    )
    event.setTimestamp(timestamp_ms)
    QApplication.sendEvent(widget, event)


def wheel_event(widget: QWidget, pos: QPointF, delta: int) -> QWheelEvent:
    """A wheel turn of ``delta`` eighths of a degree (120 a notch) at ``pos`` over ``widget``."""
    return QWheelEvent(
        pos,
        widget.mapToGlobal(pos),
        QPoint(0, 0),
        QPoint(0, delta),
        Qt.MouseButton.NoButton,
        Qt.KeyboardModifier.NoModifier,
        Qt.ScrollPhase.NoScrollPhase,
        False,
    )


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
