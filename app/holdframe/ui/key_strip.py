"""A timeline strip of the keyframes' times: drag a key left or right to retime it.

Each key is a tick at its time (its hold a bar after it), numbered like the keys on the canvas;
the selected key is orange. Dragging moves the key in time, clamped between its neighbours; the
first key stays at 0 s. Every change goes to the document as one undoable step per drag.
"""

from __future__ import annotations

import numpy as np
from PySide6.QtCore import QPointF, QRectF, Qt, Signal
from PySide6.QtGui import QMouseEvent, QPainter, QPen
from PySide6.QtWidgets import QSizePolicy, QWidget

from holdframe.ui import theme
from holdframe.ui.document import Document
from holdframe.ui.theme import qcolor

KEY_COLOUR = qcolor(theme.KEY)
SELECTED_COLOUR = qcolor(theme.RESULT)


class KeyStrip(QWidget):
    """Keys of ``doc``'s keyframe motion along a time axis (widget px ↔ seconds)."""

    keySelected = Signal(int)

    def __init__(self, doc: Document, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.doc = doc
        self.selected: int | None = None
        self._drag: int | None = None
        self.setMinimumHeight(28)
        self.setSizePolicy(QSizePolicy.Policy.Expanding, QSizePolicy.Policy.Fixed)
        self.setToolTip("Drag a key to change its time; its hold is the bar after it")
        doc.motionChanged.connect(self.update)
        doc.playheadChanged.connect(self.update)

    def _timing(self):
        m = self.doc.motion
        if m is None or not m.spec.keyed or m.key_times is None:
            return None
        return m.key_times, m.key_holds

    def _span(self) -> float:
        timing = self._timing()
        if timing is None:
            return 1.0
        t, h = timing
        return max(float(t[-1] + h[-1]) * 1.25, 0.5)  # room to drag the last key later

    def x_of(self, seconds: float) -> float:
        return 10 + (self.width() - 20) * seconds / self._span()

    def time_at(self, x: float) -> float:
        return (x - 10) / max(self.width() - 20, 1) * self._span()

    def key_at(self, x: float) -> int | None:
        timing = self._timing()
        if timing is None:
            return None
        d = np.abs(np.array([self.x_of(t) for t in timing[0]]) - x)
        i = int(np.argmin(d))
        return i if d[i] <= 8 else None

    def paintEvent(self, _event) -> None:
        painter = QPainter(self)
        painter.setRenderHint(QPainter.RenderHint.Antialiasing)
        painter.fillRect(self.rect(), qcolor(theme.STRIP))
        mid = self.height() / 2
        painter.setPen(QPen(qcolor(theme.RULE), 1))
        painter.drawLine(QPointF(10, mid), QPointF(self.width() - 10, mid))
        timing = self._timing()
        if timing is None:
            painter.setPen(qcolor(theme.HINT))
            painter.drawText(self.rect(), Qt.AlignmentFlag.AlignCenter, "key times (keyframes)")
            return
        px = self.x_of(self.doc.local_time())
        painter.setPen(QPen(qcolor(theme.INK), 1.5))
        painter.drawLine(QPointF(px, 2), QPointF(px, self.height() - 2))
        for i, (t, h) in enumerate(zip(*timing, strict=True)):
            colour = SELECTED_COLOUR if i == self.selected else KEY_COLOUR
            x = self.x_of(t)
            if h > 0:
                painter.fillRect(QRectF(x, mid - 3, self.x_of(t + h) - x, 6), colour.lighter(150))
            painter.setPen(Qt.PenStyle.NoPen)
            painter.setBrush(colour)
            painter.drawEllipse(QPointF(x, mid), 7, 7)
            painter.setPen(qcolor(theme.WHITE))
            painter.drawText(
                QRectF(x - 7, mid - 7, 14, 14), Qt.AlignmentFlag.AlignCenter, str(i + 1)
            )

    def mousePressEvent(self, event: QMouseEvent) -> None:
        hit = self.key_at(event.position().x())
        if hit is None:
            return super().mousePressEvent(event)
        self.selected = hit
        self.keySelected.emit(hit)
        self._drag = hit if hit > 0 else None  # the first key stays at 0 s
        self.doc.seal_edits()
        self.update()
        event.accept()
        return None

    def mouseMoveEvent(self, event: QMouseEvent) -> None:
        if self._drag is None:
            return super().mouseMoveEvent(event)
        self.doc.set_key_timing(self._drag, time=self.time_at(event.position().x()))
        event.accept()
        return None

    def mouseReleaseEvent(self, event: QMouseEvent) -> None:
        if self._drag is not None:
            self._drag = None
            self.doc.seal_edits()
            event.accept()
            return None
        return super().mouseReleaseEvent(event)
