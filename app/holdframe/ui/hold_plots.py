"""Hold markers on the panel's plots: on the warp (where it is flat) and on the result's rows.

Each hold of the shown result is a diamond at the middle of its output-time run, at the original
time shown there (warp plot) or at the held pose's coordinate (result plots), labelled with its
length in chart frames. The panel rebuilds its plots when the kind of motion changes, so the
markers are re-attached after every refresh.
"""

from __future__ import annotations

import bisect

import numpy as np
import pyqtgraph as pg
import shiboken6
from PySide6.QtCore import QPointF, Qt
from PySide6.QtGui import QPainter, QPixmap, QPolygonF

from holdframe.core.timing import rests
from holdframe.ui import theme
from holdframe.ui.document import Document
from holdframe.ui.lines import DataItem, distinct_pixels

#: How each kind of marker is drawn (pen, fill), as on the canvas: a hold solid, an extreme
#: passed without resting hollow, an inserted hold in its own colour.
STYLES = {
    "hold": (pg.mkPen(theme.WHITE, width=1), pg.mkBrush(theme.HOLD)),
    "extreme": (pg.mkPen(theme.HOLD, width=1.5), pg.mkBrush(theme.WHITE)),
    "inserted": (pg.mkPen(theme.WHITE, width=1), pg.mkBrush(theme.INSERTED)),
}
#: A marker's height and width (device pixels).
MARKER_PX = 11
#: Room a hold's label ("×18") takes along the warp plot's time axis, device pixels: of labels
#: closer than this the longer hold's is shown (dozens of short holds made an unreadable row).
LABEL_ROOM_PX = 30


class Diamonds(DataItem):
    """Diamonds of `MARKER_PX` pixels at data points: what the hold markers need of pyqtgraph's
    `ScatterPlotItem`, which keeps and re-measures a record per spot on every ``setData``
    (≈ 1 ms a change over the rows of a capture with dozens of holds).

    The diamond is drawn once as a pixmap and copied to each point.
    """

    def __init__(self, style: str = "hold") -> None:
        super().__init__()
        self._pixmap: QPixmap | None = None
        self.style = style

    def margin_px(self) -> float:
        return MARKER_PX  # a whole marker on each side: its half and the antialiased pen

    def _marker(self, ratio: float) -> QPixmap:
        if self._pixmap is None or self._pixmap.devicePixelRatio() != ratio:
            side = MARKER_PX + 2
            pixmap = QPixmap(round(side * ratio), round(side * ratio))
            pixmap.setDevicePixelRatio(ratio)
            pixmap.fill(Qt.GlobalColor.transparent)
            painter = QPainter(pixmap)
            painter.setRenderHint(QPainter.RenderHint.Antialiasing)
            pen, brush = STYLES[self.style]
            painter.setPen(pen)
            painter.setBrush(brush)
            c, h = side / 2, MARKER_PX / 2  # pyqtgraph's "d": 0.8 as wide as high
            painter.drawPolygon(
                QPolygonF(
                    [
                        QPointF(c, c - h),
                        QPointF(c - 0.8 * h, c),
                        QPointF(c, c + h),
                        QPointF(c + 0.8 * h, c),
                    ]
                )
            )
            painter.end()
            self._pixmap = pixmap
        return self._pixmap

    def paint(self, painter: QPainter, *args) -> None:
        if not len(self._x):
            return
        t = painter.transform()  # data → the view's pixels
        x = t.m11() * self._x + t.m21() * self._y + t.dx()
        y = t.m12() * self._x + t.m22() * self._y + t.dy()
        ratio = painter.device().devicePixelRatioF() if painter.device() else 1.0
        pixmap = self._marker(ratio)
        half = (MARKER_PX + 2) / 2
        painter.save()
        painter.resetTransform()
        for px, py in zip(*distinct_pixels(x * ratio, y * ratio), strict=True):
            painter.drawPixmap(QPointF(px / ratio - half, py / ratio - half), pixmap)
        painter.restore()


class HoldPlotMarkers:
    """Keeps one scatter of hold markers in the warp plot and in each result row of ``panel``."""

    def __init__(self, doc: Document, panel) -> None:
        self.doc = doc
        self.panel = panel
        self.items: dict[tuple[int, str], Diamonds] = {}
        self.labels: list[pg.TextItem] = []
        doc.resultChanged.connect(self.refresh)
        self.refresh()

    def _markers_of(self, plot, style: str) -> Diamonds:
        item = self.items.get((id(plot), style))
        if item is None or not shiboken6.isValid(item) or item.scene() is not plot.scene():
            item = Diamonds(style)
            plot.addItem(item, ignoreBounds=True)
            self.items[(id(plot), style)] = item
        return item

    def _set_markers(self, plot, x: np.ndarray, y: np.ndarray, kinds: np.ndarray) -> None:
        """Show the markers at (``x``, ``y``) on ``plot``, each drawn as its kind says."""
        for style in STYLES:
            at = kinds == style
            self._markers_of(plot, style).setData(x[at], y[at])

    def refresh(self) -> None:
        doc, panel = self.doc, self.panel
        # a rebuilt panel (another kind of motion) has deleted its old plots' items
        self.labels = [t for t in self.labels if shiboken6.isValid(t) and t.scene() is not None]
        if doc.original is None or doc.result is None or not getattr(panel, "_rows", None):
            for label in self.labels:
                label.hide()
            return
        table = doc.hold_table()
        holds = table.holds
        mid = np.array([0.5 * (h.start + h.end) for h in holds])
        # on the warp curve itself (a hold's warp creeps near its extreme's time)
        source = doc.result.warp(mid) if len(mid) else np.zeros(0)
        kinds = np.array(
            [
                "inserted" if h.inserted else "hold" if rests(frames) else "extreme"
                for h, frames in zip(holds, table.frames, strict=True)
            ],
            dtype=object,
        )
        self._set_markers(panel.warp_plot, mid, source, kinds)
        shown = self._apart(
            [
                (f"×{frames}", x, y, frames)
                for frames, x, y in zip(table.frames, mid.tolist(), source.tolist(), strict=True)
                if frames >= 2
            ]
        )
        # labels are kept and reused: making and removing items costs more than the drawing
        while len(self.labels) < len(shown):
            text = pg.TextItem("", color=theme.HOLD, anchor=(0, 1))
            panel.warp_plot.addItem(text, ignoreBounds=True)
            self.labels.append(text)
        # a label keeps its text where it can (setting a text lays it out again): a change that
        # adds or drops one hold would otherwise shift every caption to another label
        free: dict[str, list[pg.TextItem]] = {}
        for label in self.labels:
            free.setdefault(label.toPlainText(), []).append(label)
        unplaced = []
        for caption, x, y, _frames in shown:
            same = free.get(caption)
            if same:
                label = same.pop()
                label.setPos(x, y)
                label.show()
            else:
                unplaced.append((caption, x, y))
        rest = [label for labels in free.values() for label in labels]
        for label, (caption, x, y) in zip(rest, unplaced, strict=False):
            label.setText(caption)
            label.setPos(x, y)
            label.show()
        for label in rest[len(unplaced) :]:
            label.hide()
        poses = doc.original.at(source) if len(source) else np.zeros((0, doc.original.dim))
        for row, column in enumerate(panel._columns):
            plot = panel.plots.getItem(row, 1)
            if plot is None:
                continue
            values = poses[:, column] if len(poses) else np.zeros(0)
            self._set_markers(plot, mid, values, kinds)

    def _apart(self, labels: list[tuple[str, float, float, int]]) -> list:
        """Of ``labels`` (caption, output time, source time, frames), those at least
        `LABEL_ROOM_PX` apart on the warp plot, the longer holds first; in time order.
        O(holds · log holds)."""
        seconds_per_px = self.panel.warp_plot.getViewBox().viewPixelSize()[0]
        if not seconds_per_px > 0 or len(labels) < 2:
            return labels
        room = LABEL_ROOM_PX * seconds_per_px
        kept: list[tuple[str, float, float, int]] = []
        at: list[float] = []  # the kept labels' times, sorted: a label looks at two neighbours
        for label in sorted(labels, key=lambda one: -one[3]):
            i = bisect.bisect_left(at, label[1])
            if (i == 0 or label[1] - at[i - 1] >= room) and (
                i == len(at) or at[i] - label[1] >= room
            ):
                at.insert(i, label[1])
                kept.append(label)
        return sorted(kept, key=lambda one: one[1])

    def data(self) -> tuple[np.ndarray, np.ndarray]:
        """The warp plot's markers (output time, original time) in time order, for tests."""
        x, y, _kinds = self.marked()
        return x, y

    def marked(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The warp plot's markers and the kind each is drawn as (`STYLES`), in time order."""
        parts = [
            (*item.getData(), np.full(len(item.getData()[0]), style, dtype=object))
            for style in STYLES
            if (item := self.items.get((id(self.panel.warp_plot), style))) is not None
        ]
        if not parts:
            return np.zeros(0), np.zeros(0), np.zeros(0, dtype=object)
        x, y, kinds = (np.concatenate(column) for column in zip(*parts, strict=True))
        order = np.argsort(x, kind="stable")
        return x[order], y[order], kinds[order]
