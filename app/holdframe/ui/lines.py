"""Line segments drawn in one painter call (the canvas's frame ticks and the panel's curves),
and wide polylines stroked in pieces (the canvas's paths).

Both are redrawn on every change of the result. pyqtgraph's buffer of Qt lines
(``PrimitiveArray``) is filled straight from a numpy array and drawn by one
``QPainter.drawLines``; building a ``QPainterPath`` of the same segments costs more than
drawing them. ``PrimitiveArray`` is internal to pyqtgraph: without it the segments are drawn
as a painter path, with the same pixels.
"""

from __future__ import annotations

from math import ceil

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import QLineF, QPointF, QRectF
from PySide6.QtGui import QColor, QImage, QPainter, QPainterPath, QPen, QTransform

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


#: Points per stroked piece of a `Polyline`. Qt strokes a wide antialiased path in a time that
#: grows faster than its points: a hand's 5,000-point stroke, which crosses itself, took
#: 45–65 ms as one path and 12 ms in pieces of 64 (about as fast as pieces of 32 or 256).
STROKE_PIECE = 64


class Polyline:
    """A wide polyline through (``x[i]``, ``y[i]``) (the painter's coordinates), stroked as
    pieces of `STROKE_PIECE` points that share their end points.

    Pieces drawn one by one would overlap where they meet, which shows with a translucent pen
    or painter opacity: those are stroked opaque on a layer of their own, and the layer is
    drawn at the pen's alpha and the painter's opacity, as one path would be.
    """

    def __init__(self, x: FloatArray, y: FloatArray) -> None:
        x, y = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
        self.count = len(x)
        self.pieces: list[QPainterPath] = []
        for start in range(0, max(self.count - 1, 1), STROKE_PIECE):
            stop = min(start + STROKE_PIECE + 1, self.count)
            if stop - start >= 1:
                self.pieces.append(pg.arrayToQPath(x[start:stop], y[start:stop]))
        self.bounds = (
            QRectF(QPointF(float(x.min()), float(y.min())), QPointF(float(x.max()), float(y.max())))
            if self.count
            else QRectF()
        )

    def draw(self, painter: QPainter, pen: QPen) -> None:
        """Stroke the polyline with ``pen`` at the painter's opacity."""
        if not self.pieces:
            return
        alpha = pen.color().alphaF() * painter.opacity()
        if len(self.pieces) == 1 or alpha >= 1.0:
            painter.setPen(pen)
            for piece in self.pieces:
                painter.drawPath(piece)
            return
        draw_layer(painter, self.layer(painter, pen), pen.color().alphaF())

    def layer(self, painter: QPainter, pen: QPen) -> tuple[QImage, QPointF] | None:
        """The polyline stroked with ``pen`` made opaque, on a transparent image just large
        enough for it on ``painter``'s device, and where that image goes (device-independent
        px, untransformed); None when none of it is on the device. `draw_layer` draws it."""
        device = painter.device()
        ratio = device.devicePixelRatioF()
        size = (device.width() / ratio, device.height() / ratio)
        return self.layer_for(pen, size, ratio, painter.transform(), painter.renderHints())

    def layer_for(
        self,
        pen: QPen,
        size: tuple[float, float],
        ratio: float,
        transform: QTransform | None = None,
        hints: QPainter.RenderHint = QPainter.RenderHint.Antialiasing,
    ) -> tuple[QImage, QPointF] | None:
        """`layer` for a device of ``size`` (device-independent px) at pixel ratio ``ratio``,
        drawn through ``transform``: needs no painter (runs off the GUI thread too)."""
        if not self.pieces:
            return None
        transform = QTransform() if transform is None else transform
        reach = pen.widthF() + 2.0
        area = transform.mapRect(self.bounds).adjusted(-reach, -reach, reach, reach)
        area = area.intersected(QRectF(0, 0, *size))
        if area.isEmpty():
            return None
        left, top = float(np.floor(area.left())), float(np.floor(area.top()))
        image = QImage(
            ceil((area.right() - left) * ratio) + 1,
            ceil((area.bottom() - top) * ratio) + 1,
            QImage.Format.Format_ARGB32_Premultiplied,
        )
        image.setDevicePixelRatio(ratio)
        image.fill(0)
        opaque = QPen(pen)
        colour = QColor(pen.color())
        colour.setAlphaF(1.0)
        opaque.setColor(colour)
        on_layer = QPainter(image)
        on_layer.setRenderHints(hints)
        on_layer.setTransform(transform * QTransform.fromTranslate(-left, -top))
        on_layer.setPen(opaque)
        for piece in self.pieces:
            on_layer.drawPath(piece)
        on_layer.end()
        return image, QPointF(left, top)


def draw_layer(painter: QPainter, layer: tuple[QImage, QPointF] | None, alpha: float) -> None:
    """Draw a `Polyline.layer` at ``alpha`` times the painter's opacity."""
    if layer is None:
        return
    painter.save()
    painter.resetTransform()
    painter.setOpacity(painter.opacity() * alpha)
    painter.drawImage(layer[1], layer[0])
    painter.restore()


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
