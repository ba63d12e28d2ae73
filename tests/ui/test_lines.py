"""The panel's light items draw and bound what pyqtgraph's own did."""

from __future__ import annotations

import numpy as np
import pyqtgraph as pg
import pytest
from PySide6.QtCore import Qt
from PySide6.QtGui import QColor, QImage, QPainter, QPen
from PySide6.QtWidgets import QApplication

from holdframe.ui.lines import STROKE_PIECE, Curve, LineSegments, Polyline


def rendered(qtbot, make_item, x, y) -> np.ndarray:
    plot = pg.PlotWidget(background="w")
    qtbot.addWidget(plot)
    plot.resize(420, 260)
    item = make_item()
    item.setData(x, y)
    plot.addItem(item)
    plot.setRange(xRange=(0, 10), yRange=(-1.5, 1.5), padding=0)
    plot.show()
    qtbot.waitExposed(plot)
    image = plot.grab().toImage().convertToFormat(QImage.Format.Format_RGB32)
    return np.frombuffer(image.constBits(), np.uint8).reshape(image.height(), -1).copy()


@pytest.mark.parametrize("width", [2, 3])  # the panel's pens (pyqtgraph joins thinner ones)
def test_a_curve_draws_the_pixels_of_pyqtgraphs_curve(qtbot, width):
    x = np.linspace(0, 10, 700)
    y = np.sin(3 * x) + 0.2 * np.cos(17 * x)
    pen = pg.mkPen(color="#e8641b", width=width)
    ours = rendered(qtbot, lambda: Curve(pen), x, y)
    theirs = rendered(qtbot, lambda: pg.PlotCurveItem(pen=pen), x, y)
    assert (ours != 255).any()  # something was drawn
    np.testing.assert_array_equal(ours, theirs)


def test_a_curve_reports_its_data_and_bounds(qtbot):
    curve = Curve(pg.mkPen(width=2))
    assert curve.dataBounds(0) == (None, None) and curve.boundingRect().isNull()
    curve.setData([1.0, 2.0, 4.0], [5.0, -1.0, 3.0])
    assert curve.dataBounds(0) == (1.0, 4.0) and curve.dataBounds(1) == (-1.0, 5.0)
    x, y = curve.getData()
    np.testing.assert_array_equal(x, [1.0, 2.0, 4.0])
    np.testing.assert_array_equal(y, [5.0, -1.0, 3.0])
    rect = curve.boundingRect()  # no view yet: the data's own extent
    assert (rect.left(), rect.right(), rect.top(), rect.bottom()) == (1.0, 4.0, -1.0, 5.0)


def test_line_segments_join_consecutive_points():
    lines = LineSegments.polyline(np.array([0.0, 1.0, 3.0]), np.array([0.0, 2.0, 2.0]))
    np.testing.assert_array_equal(lines.segments, [[0, 0, 1, 2], [1, 2, 3, 2]])
    assert LineSegments.polyline(np.zeros(1), np.zeros(1)).count == 0


def test_a_grid_axis_keeps_the_bounds_pyqtgraph_measures_through_layout_changes(qtbot):
    from holdframe.ui.panel import grid_axes

    widget = pg.GraphicsLayoutWidget()
    qtbot.addWidget(widget)
    plot = widget.addPlot(axisItems=grid_axes())
    plot.showGrid(x=True, y=True, alpha=0.15)
    widget.resize(400, 300)
    widget.show()
    qtbot.waitExposed(widget)

    def same() -> bool:
        return all(
            plot.getAxis(name).boundingRect() == pg.AxisItem.boundingRect(plot.getAxis(name))
            for name in ("left", "bottom")
        )

    assert same()
    widget.resize(640, 220)  # the view and the axes move and grow
    qtbot.waitUntil(lambda: plot.getViewBox().width() > 500, timeout=30_000)
    assert same()
    plot.showGrid(x=False, y=False)  # without a grid the bounds are the axis's own
    assert same()
    plot.setLabel("left", "a label")  # the layout makes room
    QApplication.processEvents()
    assert same()


def _stroked(draw, ratio: float = 1.0, opacity: float = 1.0) -> np.ndarray:
    image = QImage(
        round(300 * ratio), round(200 * ratio), QImage.Format.Format_ARGB32_Premultiplied
    )
    image.setDevicePixelRatio(ratio)
    image.fill(QColor("white"))
    painter = QPainter(image)
    painter.setRenderHint(QPainter.RenderHint.Antialiasing)
    painter.setOpacity(opacity)
    draw(painter)
    painter.end()
    return np.frombuffer(image.constBits(), np.uint8).reshape(image.height(), -1).copy()


@pytest.mark.parametrize(
    ("alpha", "opacity", "ratio"),
    [(1.0, 1.0, 1.0), (0.45, 1.0, 1.0), (1.0, 0.25, 1.0), (0.45, 1.0, 2.0)],
)
def test_a_polyline_in_pieces_has_the_pixels_of_one_path(qtbot, alpha, opacity, ratio):
    # a loop that crosses itself, long enough for several pieces: drawn translucent, the
    # pieces must not darken where they meet or where the line crosses itself (one path
    # does not)
    u = np.linspace(0, 6 * np.pi, 7 * STROKE_PIECE)
    x, y = 150 + 110 * np.sin(u), 100 + 80 * np.sin(2.3 * u)
    colour = QColor(200, 50, 50)
    colour.setAlphaF(alpha)
    pen = QPen(
        colour, 3.0, Qt.PenStyle.SolidLine, Qt.PenCapStyle.RoundCap, Qt.PenJoinStyle.BevelJoin
    )
    line = Polyline(x, y)
    assert len(line.pieces) == 7

    def whole(painter):
        painter.setPen(pen)
        painter.drawPath(pg.arrayToQPath(x, y))

    ours = _stroked(lambda p: line.draw(p, pen), ratio, opacity).astype(int)
    theirs = _stroked(whole, ratio, opacity).astype(int)
    assert (theirs != 255).sum() > 1000  # the line is there
    # where two pieces meet, their antialiased ends cover an edge pixel twice (a few pixels a
    # joint, up to 50 levels for an opaque pen); anything a piece drawn on top of another
    # would darken (a translucent pen's joints and crossings) is hundreds of pixels
    differ = np.abs(ours - theirs) > 24
    assert differ.sum() <= 0.01 * (theirs != 255).sum()
    assert np.abs(ours - theirs).mean() < 0.5


@pytest.mark.parametrize("inserted", [False, True])
def test_the_marker_legend_copied_has_the_pixels_it_has_drawn(qtbot, inserted):
    from PySide6.QtCore import QPointF

    from holdframe.ui.timing_overlay import _draw_legend_line, draw_marker_legend

    class Marker:  # what the legend reads of a marker
        def __init__(self, index):
            self.inserted = index

    markers = [Marker(None), Marker(0 if inserted else None)]

    def legend(draw):
        return _stroked(lambda p: (p.setFont(QApplication.font()), draw(p)))

    copied = legend(lambda p: draw_marker_legend(p, markers, QPointF(12, 40)))
    drawn = legend(lambda p: _draw_legend_line(p, inserted, QPointF(12, 40)))
    assert (drawn != 255).sum() > 200  # the line is there
    assert np.abs(copied.astype(int) - drawn.astype(int)).max() <= 2
    again = legend(lambda p: draw_marker_legend(p, markers, QPointF(12, 40)))  # (copied)
    np.testing.assert_array_equal(again, copied)
