"""Line segments drawn in one painter call: the canvas's frame ticks and the panel's curves.

Both are redrawn on every change of the result. pyqtgraph's buffer of Qt lines
(``PrimitiveArray``) is filled straight from a numpy array and drawn by one
``QPainter.drawLines``; building a ``QPainterPath`` of the same segments costs more than
drawing them. ``PrimitiveArray`` is internal to pyqtgraph: without it the segments are drawn
as a painter path, with the same pixels.
"""

from __future__ import annotations

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import QLineF, QRectF
from PySide6.QtGui import QPainter, QPainterPath, QPen

from holdframe.core.trajectory import FloatArray

try:  # pyqtgraph's buffer of Qt lines (its own curves draw wide pens from it)
    from pyqtgraph.Qt.internals import PrimitiveArray
except ImportError:  # another pyqtgraph: painter paths, as before
    PrimitiveArray = None


class LineSegments:
    """Segments ``segments`` (N × 4: x0, y0, x1, y1, in the painter's coordinates), drawn in
    one call."""

    def __init__(self, segments: FloatArray) -> None:
        self.segments = segments
        self.count = len(segments)
        self._path: QPainterPath | None = None
        if PrimitiveArray is None:
            ends = segments.reshape(-1, 2)
            self._path = pg.arrayToQPath(ends[:, 0], ends[:, 1], connect="pairs")
        else:
            self._lines = PrimitiveArray(QLineF, 4)
            self._lines.resize(self.count)
            if self.count:
                self._lines.ndarray()[:] = segments

    @classmethod
    def polyline(cls, x: FloatArray, y: FloatArray) -> LineSegments:
        """The segments joining consecutive points (``x[i]``, ``y[i]``)."""
        if len(x) < 2:
            return cls(np.zeros((0, 4)))
        return cls(np.column_stack([x[:-1], y[:-1], x[1:], y[1:]]))

    def draw(self, painter: QPainter) -> None:
        if self._path is not None:
            painter.drawPath(self._path)
        elif self.count:
            painter.drawLines(*self._lines.drawargs())


class DataItem(pg.GraphicsObject):
    """A plot item drawn at data points (x, y), data units, whose bounds — the points' extent
    and `margin_px` device pixels around it — are measured once per data and per view scale.

    The scene asks for an item's bounds a dozen times a change; pyqtgraph's own items measure
    them in Python each time.
    """

    def __init__(self) -> None:
        super().__init__()
        self._x = self._y = np.zeros(0)
        self._extent: tuple[tuple[float, float], tuple[float, float]] | None = None
        self._bounds: QRectF | None = None

    def setData(self, x, y) -> None:
        """Show the points (``x``, ``y``), data units (both of one length)."""
        self.prepareGeometryChange()
        self._x = np.asarray(x, dtype=np.float64)
        self._y = np.asarray(y, dtype=np.float64)
        self._extent = (
            (
                (float(self._x.min()), float(self._x.max())),
                (float(self._y.min()), float(self._y.max())),
            )
            if len(self._x)
            else None
        )
        self._bounds = None
        self._data_changed()
        self.update()

    def _data_changed(self) -> None:
        """What a subclass derives from new data."""

    def getData(self) -> tuple[FloatArray, FloatArray]:
        return self._x, self._y

    def margin_px(self) -> float:
        """How far (device px) the drawing reaches past the points."""
        return 0.0

    def viewTransformChanged(self) -> None:
        self.prepareGeometryChange()  # the margin in data units is another length
        self._bounds = None
        super().viewTransformChanged()

    def boundingRect(self) -> QRectF:
        if self._bounds is None:
            self._bounds = self._measure()
        return self._bounds

    def _measure(self) -> QRectF:
        if self._extent is None:
            return QRectF()
        (x0, x1), (y0, y1) = self._extent
        margin = self.margin_px()
        margin_x = (self.pixelWidth() or 0.0) * margin
        margin_y = (self.pixelHeight() or 0.0) * margin
        return QRectF(x0 - margin_x, y0 - margin_y, x1 - x0 + 2 * margin_x, y1 - y0 + 2 * margin_y)


class Curve(DataItem):
    """A plot's polyline through (x, y) in data units, with a cosmetic pen: what the panel's
    curves need of pyqtgraph's `PlotCurveItem`.

    That item re-measures its data, re-checks its options and pads its bounds in Python on
    every change and paint (≈ 0.3 ms a curve per change, and four are redrawn on every change).
    This one measures its bounds once per data and per view scale (`DataItem`) and draws its
    segments in one call; like `PlotCurveItem` with a solid pen over 1 px and no antialiasing,
    it draws each segment as a line of its own.
    """

    def __init__(self, pen: QPen) -> None:
        super().__init__()
        self._pen = QPen(pen)
        self._pen.setCosmetic(True)
        self._lines = LineSegments(np.zeros((0, 4)))

    def _data_changed(self) -> None:
        self._lines = LineSegments.polyline(self._x, self._y)
        self.informViewBoundsChanged()

    def dataBounds(self, ax: int, frac: float = 1.0, orthoRange=None) -> tuple:
        """Least and greatest value along axis ``ax`` (0: x, 1: y), for the view's auto-range."""
        if self._extent is None:
            return None, None
        return self._extent[ax]

    def margin_px(self) -> float:
        return self._pen.widthF() * 0.7072  # half the pen's diagonal, as pyqtgraph pads

    def pixelPadding(self) -> float:
        """How far (px) the pen reaches past the data, for the view's auto-range."""
        return self.margin_px()

    def paint(self, painter: QPainter, *args) -> None:
        if self._lines.count:
            painter.setRenderHint(QPainter.RenderHint.Antialiasing, False)
            painter.setPen(self._pen)
            self._lines.draw(painter)


def distinct_pixels(x: FloatArray, y: FloatArray) -> tuple[list[float], list[float]]:
    """Of points (x, y) (device px) in order, the first of each run on one pixel: a stamp
    copied there again paints nothing new (Qt copies a pixmap to whole pixels), and at
    minutes of motion thousands of holds crowd a plot a thousand pixels wide. Linear."""
    x, y = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
    if len(x) < 2:
        return x.tolist(), y.tolist()
    px, py = np.round(x), np.round(y)
    new = np.r_[True, (px[1:] != px[:-1]) | (py[1:] != py[:-1])]
    return x[new].tolist(), y[new].tolist()
