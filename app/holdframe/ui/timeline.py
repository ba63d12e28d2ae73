"""The transport's timeline: a slider whose groove jumps to the clicked time, with a tick per
frame of the chart (every 5th, 10th … when they would touch)."""

from __future__ import annotations

import math

from PySide6.QtCore import QPointF, QRect, Qt
from PySide6.QtGui import QMouseEvent, QPainter, QPaintEvent, QPen
from PySide6.QtWidgets import QSlider, QStyle, QStyleOptionSlider

from holdframe.ui import theme
from holdframe.ui.theme import qcolor


class JumpSlider(QSlider):
    """A horizontal slider: a click on the groove moves the handle there (not a page step),
    and dragging on from there scrubs."""

    def __init__(self, parent=None) -> None:
        super().__init__(Qt.Orientation.Horizontal, parent)
        #: chart frames over the slider's range (0: no ticks)
        self.frames = 0

    def set_frames(self, frames: float) -> None:
        """Show a tick per chart frame: the range lasts ``frames`` frames (a shot need not
        last a whole number of them: a tick per frame within it, each at its own time)."""
        if frames != self.frames:
            self.frames = max(float(frames), 0.0)
            self.update()

    def _groove_and_handle(self) -> tuple[QRect, QRect]:
        """The style's groove and handle rectangles of this slider (widget px)."""
        option = QStyleOptionSlider()
        self.initStyleOption(option)
        style = self.style()
        control = QStyle.ComplexControl.CC_Slider
        return (
            style.subControlRect(control, option, QStyle.SubControl.SC_SliderGroove, self),
            style.subControlRect(control, option, QStyle.SubControl.SC_SliderHandle, self),
        )

    def tick_positions(self) -> tuple[list[float], int]:
        """The widget x of each tick drawn, and how many frames apart they are."""
        if self.frames <= 0:
            return [], 0
        groove, handle = self._groove_and_handle()
        left = groove.x() + handle.width() / 2
        span = max(groove.width() - handle.width(), 1)
        every = next(e for e in (1, 2, 5, 10, 25, 50, 100, 250, 1000) if span / self.frames * e >= 3
                     or e == 1000)  # fmt: skip
        last = math.floor(self.frames + 1e-9)
        return [left + span * k / self.frames for k in range(0, last + 1, every)], every

    def paintEvent(self, event: QPaintEvent) -> None:
        super().paintEvent(event)
        xs, every = self.tick_positions()
        if not xs:
            return
        painter = QPainter(self)
        painter.setPen(QPen(qcolor(theme.RULE), 1))
        bottom = self.height() - 1
        for i, x in enumerate(xs):
            tall = (i * every) % (5 * every) == 0
            painter.drawLine(QPointF(x, bottom - (5 if tall else 2)), QPointF(x, bottom))

    def value_at(self, x: float) -> int:
        """The slider value under widget x (px)."""
        groove, handle = self._groove_and_handle()
        span = max(groove.width() - handle.width(), 1)
        pos = round(x - groove.x() - handle.width() / 2)
        return QStyle.sliderValueFromPosition(
            self.minimum(), self.maximum(), min(max(pos, 0), span), span
        )

    def mousePressEvent(self, event: QMouseEvent) -> None:
        if event.button() == Qt.MouseButton.LeftButton:
            option = QStyleOptionSlider()
            self.initStyleOption(option)
            hit = self.style().hitTestComplexControl(
                QStyle.ComplexControl.CC_Slider, option, event.position().toPoint(), self
            )
            if hit != QStyle.SubControl.SC_SliderHandle:
                self.setValue(self.value_at(event.position().x()))
        super().mousePressEvent(event)
