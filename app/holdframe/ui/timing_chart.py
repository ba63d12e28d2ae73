"""The spacing chart of the current track, as an animator draws one: the path as a line from its
start to its end, a tick per frame of the chart rate where that frame's pose is, for the drawing
(top) and the result (bottom), the extremes marked across both, each hold a diamond labelled
with its frames (×N), each key of a keyframe track a square. Ticks bunched near a mark are a
slow-in or a slow-out; evenly spread ticks an even move. It follows every control: the document
computes it (`Document.spacing_chart`), the chart only draws it.
"""

from __future__ import annotations

import bisect

import numpy as np
from PySide6.QtCore import QPointF, QRectF, QSize, Qt
from PySide6.QtGui import QPainter, QPaintEvent, QPen, QPixmap
from PySide6.QtWidgets import QSizePolicy, QWidget

from holdframe.ui import theme
from holdframe.ui.document import Document
from holdframe.ui.lines import LineSegments, distinct_pixels
from holdframe.ui.theme import qcolor
from holdframe.ui.timing_overlay import diamond_image

#: Left margin for the rows' names, and the other margins, px.
LABEL_WIDTH = 46
MARGIN = 8


class TimingChart(QWidget):
    """Two rows of frame ticks along the current track's path: drawn, and result."""

    def __init__(self, doc: Document, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.doc = doc
        self.setSizePolicy(QSizePolicy.Policy.Expanding, QSizePolicy.Policy.Fixed)
        self.setToolTip(
            "Spacing chart: a tick per frame where its pose lies along the path (drawn above, "
            "result below); bunched ticks ease, a diamond holds (×frames), dashed lines mark "
            "the extremes"
        )
        for signal in (doc.resultChanged, doc.motionChanged, doc.timingChanged):
            signal.connect(self.update)
        doc.currentTrackChanged.connect(self.update)
        #: the part a control change leaves as it is, with what it shows (`_drawn_layer`)
        self._drawn: tuple | None = None
        #: how often that part was drawn (tests: once per motion, not per change)
        self.drawn_layer_draws = 0

    def sizeHint(self) -> QSize:
        return QSize(400, 3 * self.fontMetrics().height() + 22)

    def minimumSizeHint(self) -> QSize:
        return QSize(160, self.sizeHint().height())

    def x_of(self, place: float) -> float:
        """Widget x of a place along the path (0–1)."""
        width = max(self.width() - LABEL_WIDTH - 2 * MARGIN, 1)
        return LABEL_WIDTH + MARGIN + place * width

    def rows(self) -> tuple[float, float]:
        """The two rows' y (drawn, result), px."""
        h = self.height()
        return h * 0.33, h * 0.78

    def paintEvent(self, event: QPaintEvent) -> None:
        painter = QPainter(self)
        chart = self.doc.spacing_chart()
        if chart is None:
            painter.fillRect(self.rect(), qcolor(theme.STRIP))
            painter.setPen(qcolor(theme.HINT))
            painter.drawText(self.rect(), Qt.AlignmentFlag.AlignCenter, "spacing chart")
            return
        painter.drawPixmap(0, 0, self._drawn_layer(chart))
        painter.setRenderHint(QPainter.RenderHint.Antialiasing)
        top, bottom = self.rows()
        half = 0.16 * self.height()
        self._row(painter, bottom, chart.result, theme.RESULT, half)
        self._keys(painter, top, half)

    def _drawn_layer(self, chart) -> QPixmap:
        """The strip, the extremes, both rows' lines and names and the drawing's row: what a
        control change leaves as it is, drawn once per motion, chart rate and size (a change
        draws only the result's row)."""
        doc = self.doc
        values = (self.width(), self.height(), self.devicePixelRatioF(), doc.chart_fps)
        known = self._drawn
        if known is not None and known[0] is doc.original and known[1] == values:
            return known[2]
        ratio = values[2]
        pixmap = QPixmap(max(1, round(self.width() * ratio)), max(1, round(self.height() * ratio)))
        pixmap.setDevicePixelRatio(ratio)
        painter = QPainter(pixmap)
        painter.fillRect(self.rect(), qcolor(theme.STRIP))
        painter.setRenderHint(QPainter.RenderHint.Antialiasing)
        top, bottom = self.rows()
        half = 0.16 * self.height()
        # the extremes, across both rows: one call
        xs = self.xs_of(chart.extremes)
        painter.setPen(QPen(qcolor(theme.HOLD), 1, Qt.PenStyle.DashLine))
        if len(xs):
            lines = np.c_[xs, np.full(len(xs), top - half), xs, np.full(len(xs), bottom + half)]
            LineSegments(lines).draw(painter)
        for y, name in ((top, "drawn"), (bottom, "result")):
            painter.setPen(QPen(qcolor(theme.RULE), 1))
            painter.drawLine(QPointF(self.x_of(0.0), y), QPointF(self.x_of(1.0), y))
            painter.setPen(qcolor(theme.MUTED))
            painter.drawText(
                QRectF(2, y - half, LABEL_WIDTH, 2 * half),
                Qt.AlignmentFlag.AlignVCenter | Qt.AlignmentFlag.AlignLeft,
                name,
            )
        self._row(painter, top, chart.original, theme.ORIGINAL, half)
        painter.end()
        self.drawn_layer_draws += 1
        self._drawn = (doc.original, values, pixmap)
        return pixmap

    def _row(self, painter: QPainter, y: float, row, colour: str, half: float) -> None:
        """A row's frame ticks at height ``y`` (px) and its holds."""
        xs = self.xs_of(row.positions)
        many = len(xs) > self.width()
        if many:  # minutes of motion: a tick per pixel column shows the same, unsmoothed
            xs = np.unique(np.round(xs))
        ticks = np.c_[xs, np.full(len(xs), y - half), xs, np.full(len(xs), y + half)]
        painter.setRenderHint(QPainter.RenderHint.Antialiasing, not many)
        painter.setPen(QPen(qcolor(colour), 1.5))
        LineSegments(ticks).draw(painter)
        painter.setRenderHint(QPainter.RenderHint.Antialiasing)
        self._holds(painter, row.holds, y - half - 1, row.inserted)

    def xs_of(self, places) -> np.ndarray:
        """`x_of` of many places (0–1) at once, widget px."""
        width = max(self.width() - LABEL_WIDTH - 2 * MARGIN, 1)
        return LABEL_WIDTH + MARGIN + np.asarray(places, dtype=np.float64) * width

    def _holds(
        self,
        painter: QPainter,
        holds: tuple[tuple[float, int], ...],
        y: float,
        inserted: tuple[bool, ...] = (),
    ) -> None:
        """Each hold a diamond at its place (a stamp; an inserted hold's purple, as on the
        canvas); its label (×frames) after it, else before it, where it runs into no other
        label nor diamond (at minutes of motion, holds crowd the chart; "×4" with a diamond in
        it read "◆×◆4"; diamonds at its own place are its own). The longer holds are labelled
        first: where labels would meet, the longest shows (the first did, and a ×13 after a
        Pull lost its label to a ×2)."""
        if not holds:
            return
        r = 4.0
        xs = self.xs_of([place for place, _frames in holds])
        ratio = painter.device().devicePixelRatioF()
        flags = np.asarray(inserted, dtype=bool) if inserted else np.zeros(len(xs), dtype=bool)
        top = y - r
        for kind, colour in ((False, theme.HOLD), (True, theme.INSERTED)):
            if not np.any(flags == kind):
                continue
            image = diamond_image(qcolor(colour), qcolor(theme.WHITE), r, 1, ratio)
            half = image.width() / image.devicePixelRatio() / 2
            mine = xs[flags == kind] * ratio
            pixel_xs = np.asarray(distinct_pixels(mine, np.zeros(len(mine)))[0]) / ratio - half
            for x in pixel_xs.tolist():
                painter.drawPixmap(QPointF(x, top - half), image)
        metrics = painter.fontMetrics()
        right_edge = self.width() - 1
        widths: dict[str, int] = {}  # (hundreds of holds, a few texts)
        places = xs.tolist()  # (in order along the path)
        starts: list[float] = []  # the labels placed, as sorted intervals [start, end) px
        ends: list[float] = []

        def free(left: float, right: float, own: int) -> bool:
            at = bisect.bisect_left(ends, left)
            if at < len(starts) and starts[at] < right:
                return False  # another label
            lo = bisect.bisect_left(places, left - r - 1)
            hi = bisect.bisect_right(places, right + r + 1)
            # no diamond there but its own (or another at its very place: drawn as one)
            x = places[own]
            return hi == lo or (abs(places[lo] - x) < 0.5 and abs(places[hi - 1] - x) < 0.5)

        hold_pen, inserted_pen = qcolor(theme.HOLD), qcolor(theme.INSERTED)
        for i in sorted(range(len(holds)), key=lambda k: (-holds[k][1], k)):
            x, text = places[i], f"×{holds[i][1]}"
            advance = widths.get(text)
            if advance is None:
                advance = widths[text] = metrics.horizontalAdvance(text)
            for left in (x + r + 1, x - r - 1 - advance):
                if left < 0 or left + advance > right_edge:
                    continue
                if free(left, left + advance + 2, i):
                    at = bisect.bisect_left(starts, left)
                    starts.insert(at, left)
                    ends.insert(at, left + advance + 2)
                    painter.setPen(inserted_pen if flags[i] else hold_pen)
                    painter.drawText(QPointF(left, y - r + 3), text)
                    break

    def _keys(self, painter: QPainter, top: float, half: float) -> None:
        keys = self.doc.key_places()
        if not len(keys):
            return
        painter.setPen(QPen(qcolor(theme.WHITE), 1))
        painter.setBrush(qcolor(theme.KEY))
        for place in keys:
            x = self.x_of(float(place))
            painter.drawRect(QRectF(x - 3.5, top + half - 3.5, 7, 7))
        painter.setBrush(Qt.BrushStyle.NoBrush)
