"""The canvas: record a motion by dragging, see its path, its timing chart and the sprites.

Coordinates: motions live in *scene pixels* of a fixed sheet (`SHEET_WIDTH` × `SHEET_HEIGHT`,
y down, as on screen); the sheet is scaled uniformly to fit the widget.
"""

from __future__ import annotations

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import QEvent, QPointF, QRectF, Qt, Signal
from PySide6.QtGui import (
    QColor,
    QFont,
    QMouseEvent,
    QPainter,
    QPainterPath,
    QPaintEvent,
    QPen,
    QPixmap,
    QTabletEvent,
)
from PySide6.QtWidgets import QSizePolicy, QWidget

from holdframe.core.trajectory import FloatArray, Trajectory, from_events
from holdframe.ui.document import Document, Motion
from holdframe.ui.sprite import Sprite

SHEET_WIDTH = 960.0
SHEET_HEIGHT = 640.0

ORIGINAL_COLOUR = QColor("#2f7fd0")
RETIMED_COLOUR = QColor("#e8641b")
PATH_COLOUR = QColor("#9aa3ad")
INK_COLOUR = QColor("#2b2b2b")
PAPER_COLOUR = QColor("#fbfaf6")
# Qt's raster engine strokes round joins and caps of wide antialiased pens 20–40× slower than
# bevel joins and flat caps, which at these widths look the same.
PATH_PEN = (Qt.PenStyle.SolidLine, Qt.PenCapStyle.RoundCap, Qt.PenJoinStyle.BevelJoin)
TICK_PEN = (Qt.PenStyle.SolidLine, Qt.PenCapStyle.FlatCap, Qt.PenJoinStyle.BevelJoin)


class Recorder:
    """Collects one stroke's input events: timestamps (seconds), positions (px) and pressure."""

    def __init__(self) -> None:
        self.times: list[float] = []
        self.points: list[tuple[float, float]] = []
        self.pressure: list[float] = []
        self.tablet = False

    def add(self, timestamp_ms: int, pos: QPointF, pressure: float = 1.0) -> None:
        self.times.append(timestamp_ms / 1000.0)
        self.points.append((pos.x(), pos.y()))
        self.pressure.append(pressure)

    def motion(self) -> Motion | None:
        """The recorded motion, or None for a click without movement."""
        if len(set(self.times)) < 2:
            return None
        data = np.c_[np.asarray(self.points), np.asarray(self.pressure)]
        traj = from_events(self.times, data)
        path = Trajectory(traj.t, traj.points[:, :2])
        pressure = traj.points[:, 2] if self.tablet else None
        return Motion(path, pressure)


class MotionCanvas(QWidget):
    """Draw-to-record canvas and the player's stage.

    Press, drag and release records one motion from the input events' own timestamps
    (`QInputEvent.timestamp()`); a tablet pen works too and its pressure is kept. While the
    player runs, one sprite follows the original motion and another the retimed one.
    """

    recordingChanged = Signal(bool)

    def __init__(self, doc: Document, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.doc = doc
        self.sprite = Sprite()
        self.show_path = True
        self.show_original_ticks = True
        self.show_retimed_ticks = True
        self.show_original_sprite = True
        self._recorder: Recorder | None = None
        self.setMinimumSize(480, 320)
        self.setSizePolicy(QSizePolicy.Policy.Expanding, QSizePolicy.Policy.Expanding)
        self.setMouseTracking(False)
        self.setAttribute(Qt.WidgetAttribute.WA_OpaquePaintEvent)
        self.setCursor(Qt.CursorShape.CrossCursor)
        self._base: QPixmap | None = None
        self._retimed_ticks: QPainterPath | None = None
        doc.motionChanged.connect(self.invalidate)
        doc.resultChanged.connect(self._result_changed)
        doc.playheadChanged.connect(self.update)

    # -- geometry ------------------------------------------------------------------------------
    def sheet_rect(self) -> QRectF:
        """Where the sheet sits in the widget, widget pixels."""
        margin = 8.0
        avail_w = max(self.width() - 2 * margin, 1.0)
        avail_h = max(self.height() - 2 * margin, 1.0)
        scale = min(avail_w / SHEET_WIDTH, avail_h / SHEET_HEIGHT)
        w, h = SHEET_WIDTH * scale, SHEET_HEIGHT * scale
        return QRectF((self.width() - w) / 2, (self.height() - h) / 2, w, h)

    def scale(self) -> float:
        return self.sheet_rect().width() / SHEET_WIDTH

    def to_scene(self, pos: QPointF) -> QPointF:
        """Widget pixels to sheet pixels."""
        r = self.sheet_rect()
        s = self.scale()
        return QPointF((pos.x() - r.left()) / s, (pos.y() - r.top()) / s)

    def to_widget(self, x: float, y: float) -> QPointF:
        """Sheet pixels to widget pixels."""
        r = self.sheet_rect()
        s = self.scale()
        return QPointF(r.left() + x * s, r.top() + y * s)

    @property
    def is_recording(self) -> bool:
        return self._recorder is not None

    # -- recording -----------------------------------------------------------------------------
    def _begin(self) -> None:
        self._recorder = Recorder()
        self.recordingChanged.emit(True)

    def _finish(self) -> None:
        recorder, self._recorder = self._recorder, None
        if recorder is not None:
            motion = recorder.motion()
            if motion is not None:
                self.doc.set_motion(motion, "Record Motion")
        self.recordingChanged.emit(False)
        self.update()

    def mousePressEvent(self, event: QMouseEvent) -> None:
        if event.button() != Qt.MouseButton.LeftButton:
            return super().mousePressEvent(event)
        self._begin()
        self._recorder.add(event.timestamp(), self.to_scene(event.position()))
        self.update()
        event.accept()
        return None

    def mouseMoveEvent(self, event: QMouseEvent) -> None:
        if self._recorder is None:
            return super().mouseMoveEvent(event)
        self._recorder.add(event.timestamp(), self.to_scene(event.position()))
        self.update()
        event.accept()
        return None

    def mouseReleaseEvent(self, event: QMouseEvent) -> None:
        if self._recorder is None or event.button() != Qt.MouseButton.LeftButton:
            return super().mouseReleaseEvent(event)
        self._recorder.add(event.timestamp(), self.to_scene(event.position()))
        self._finish()
        event.accept()
        return None

    def tabletEvent(self, event: QTabletEvent) -> None:
        kind = event.type()
        pos = self.to_scene(event.position())
        if kind == QEvent.Type.TabletPress:
            self._begin()
            self._recorder.tablet = True
            self._recorder.add(event.timestamp(), pos, event.pressure())
        elif kind == QEvent.Type.TabletMove and self._recorder is not None:
            self._recorder.add(event.timestamp(), pos, event.pressure())
        elif kind == QEvent.Type.TabletRelease and self._recorder is not None:
            self._recorder.add(event.timestamp(), pos, event.pressure())
            self._finish()
        else:
            event.ignore()
            return
        self.update()
        event.accept()  # no synthesized mouse events follow

    # -- painting ------------------------------------------------------------------------------
    def _polyline(self, points: FloatArray) -> QPainterPath:
        if len(points) == 0:
            return QPainterPath()
        r = self.sheet_rect()
        s = self.scale()
        return pg.arrayToQPath(r.left() + points[:, 0] * s, r.top() + points[:, 1] * s)

    def _tick_path(self, source_times: FloatArray, side: float) -> QPainterPath:
        """Frame ticks across the path at the original poses of ``source_times`` (seconds).

        ``side`` (+1/−1) puts them on one side of the path. Each tick is perpendicular to the
        drawn path where its pose lies (not to the spacing of frames, which vanishes in a hold).
        """
        traj = self.doc.original
        if traj is None or len(source_times) == 0:
            return QPainterPath()
        poses = traj.at(source_times)
        tangent = np.zeros_like(poses)
        for delta in (0.01, 0.05, 0.2):  # widen the look-around where the motion rests
            missing = np.linalg.norm(tangent, axis=1) < 1e-9
            if not missing.any():
                break
            src = source_times[missing]
            tangent[missing] = traj.at(src + delta) - traj.at(src - delta)
        norm = np.linalg.norm(tangent, axis=1, keepdims=True)
        tangent = np.where(norm > 1e-9, tangent / np.maximum(norm, 1e-12), [1.0, 0.0])
        normal = np.c_[-tangent[:, 1], tangent[:, 0]] * side
        r = self.sheet_rect()
        s = self.scale()
        centre = np.c_[r.left() + poses[:, 0] * s, r.top() + poses[:, 1] * s]
        inner = centre + normal * 2.0
        outer = centre + normal * 9.0
        ends = np.empty((2 * len(poses), 2))
        ends[0::2] = inner
        ends[1::2] = outer
        return pg.arrayToQPath(ends[:, 0], ends[:, 1], connect="pairs")

    def invalidate(self) -> None:
        """Forget the cached drawing (after a new motion, a resize or a view toggle)."""
        self._base = None
        self._retimed_ticks = None
        self.update()

    def _result_changed(self) -> None:
        self._retimed_ticks = None  # the path and the original's ticks stay as they are
        self.update()

    def resizeEvent(self, event) -> None:
        self._base = None
        self._retimed_ticks = None
        super().resizeEvent(event)

    def _base_layer(self) -> QPixmap:
        """Paper, path, the original's timing ticks and legend, cached until the motion changes.

        Stroking a wide antialiased path of thousands of points is the slowest thing the canvas
        draws (≈ 20 ms for 5,000 points), so it is done once per motion, not per frame.
        """
        if self._base is not None:
            return self._base
        ratio = self.devicePixelRatioF()
        pixmap = QPixmap(round(self.width() * ratio), round(self.height() * ratio))
        pixmap.setDevicePixelRatio(ratio)
        painter = QPainter(pixmap)
        painter.setRenderHint(QPainter.RenderHint.Antialiasing)
        painter.fillRect(self.rect(), QColor("#d9dcdf"))
        sheet = self.sheet_rect()
        painter.fillRect(sheet, PAPER_COLOUR)
        painter.setPen(QPen(QColor("#b9bec4"), 1))
        painter.drawRect(sheet)
        traj = self.doc.original
        if traj is None or traj.dim != 2:
            self._draw_hint(painter, sheet, traj is not None)
        else:
            if self.show_path:
                painter.setPen(QPen(PATH_COLOUR, 3.0, *PATH_PEN))
                painter.drawPath(self._polyline(traj.points))
            if self.show_original_ticks:
                painter.setPen(QPen(ORIGINAL_COLOUR, 2.0, *TICK_PEN))
                painter.drawPath(self._tick_path(self.doc.chart_times(), -1.0))
            self._draw_legend(painter, sheet)
        painter.end()
        self._base = pixmap
        return pixmap

    def paintEvent(self, event: QPaintEvent) -> None:
        painter = QPainter(self)
        painter.drawPixmap(0, 0, self._base_layer())
        painter.setRenderHint(QPainter.RenderHint.Antialiasing)
        if self._recorder is not None and len(self._recorder.points) > 1:
            painter.fillRect(self.sheet_rect(), PAPER_COLOUR)
            painter.setPen(QPen(INK_COLOUR, 3.0, *PATH_PEN))
            painter.drawPath(self._polyline(np.asarray(self._recorder.points)))
            self._draw_caption(painter, "Recording… release to finish", self.sheet_rect())
            return
        doc = self.doc
        if doc.original is None or doc.original.dim != 2 or doc.result is None:
            return
        if self.show_retimed_ticks:
            if self._retimed_ticks is None:
                self._retimed_ticks = self._tick_path(doc.result.warp(doc.chart_times()), +1.0)
            painter.setPen(QPen(RETIMED_COLOUR, 2.0, *TICK_PEN))
            painter.drawPath(self._retimed_ticks)
        self._draw_sprites(painter)

    def sprite_poses(self) -> tuple[FloatArray, FloatArray] | None:
        """Where the two sprites are at the playhead, sheet pixels: (original, retimed)."""
        doc = self.doc
        if doc.original is None or doc.result is None:
            return None
        tau = doc.playhead
        return doc.original.at(tau)[0], doc.result.retimed_at(tau)[0]

    def _draw_sprites(self, painter: QPainter) -> None:
        poses = self.sprite_poses()
        if poses is None:
            return
        ghost, shown = poses
        size = self.sprite.size * min(max(self.scale(), 0.6), 1.6)
        for pose, colour, opacity in (
            (ghost, ORIGINAL_COLOUR, 0.55),
            (shown, RETIMED_COLOUR, 1.0),
        ):
            if colour is ORIGINAL_COLOUR and not self.show_original_sprite:
                continue
            centre = self.to_widget(pose[0], pose[1])
            painter.setOpacity(opacity)
            painter.setPen(QPen(colour, 3.0))
            painter.setBrush(Qt.BrushStyle.NoBrush)
            painter.drawEllipse(centre, size * 0.58, size * 0.58)
            self.sprite.draw(painter, centre, size)
            painter.setOpacity(1.0)

    def _draw_legend(self, painter: QPainter, sheet: QRectF) -> None:
        font = QFont(self.font())
        font.setPointSizeF(max(font.pointSizeF(), 9.0))
        painter.setFont(font)
        x = sheet.left() + 12
        y = sheet.top() + 20
        for label, colour in (("original", ORIGINAL_COLOUR), ("retimed", RETIMED_COLOUR)):
            painter.setPen(Qt.PenStyle.NoPen)
            painter.setBrush(colour)
            painter.drawEllipse(QPointF(x + 5, y - 4), 5, 5)
            painter.setPen(INK_COLOUR)
            painter.drawText(QPointF(x + 15, y), label)
            x += 15 + painter.fontMetrics().horizontalAdvance(label) + 18
        painter.setPen(QColor("#6b7178"))
        painter.drawText(QPointF(x, y), "ticks: one per frame at 24 fps")

    def _draw_hint(self, painter: QPainter, sheet: QRectF, unsupported: bool) -> None:
        text = (
            "This motion is not a 2-D path; see the plots on the right."
            if unsupported
            else "Press and drag to draw a motion.\nPause while dragging to make a hold."
        )
        painter.setPen(QColor("#7a8088"))
        font = QFont(self.font())
        font.setPointSizeF(font.pointSizeF() * 1.4)
        painter.setFont(font)
        painter.drawText(sheet, Qt.AlignmentFlag.AlignCenter, text)

    def _draw_caption(self, painter: QPainter, text: str, sheet: QRectF) -> None:
        painter.setPen(QColor("#7a8088"))
        painter.drawText(
            sheet.adjusted(12, 8, -12, -8),
            Qt.AlignmentFlag.AlignTop | Qt.AlignmentFlag.AlignLeft,
            text,
        )
