"""The filter panel: the method and its controls, the original and result signals, and figures.

Plots (pyqtgraph), original on the left and result on the right on shared axes: each coordinate
against time and the speed, then the warp t'(t) against the identity. A playhead line in every
plot follows the player; clicking or dragging in a plot scrubs.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import QRectF, Qt, QTimer, Signal
from PySide6.QtWidgets import (
    QCheckBox,
    QComboBox,
    QDoubleSpinBox,
    QFormLayout,
    QFrame,
    QGraphicsItem,
    QGroupBox,
    QHBoxLayout,
    QLabel,
    QSizePolicy,
    QSlider,
    QSpinBox,
    QStackedWidget,
    QTextEdit,
    QVBoxLayout,
    QWidget,
)

from holdframe.core.limits import ANGLE_SCALE_MAX, SQUASH_MAX, SQUASH_MIN
from holdframe.core.methods import METHODS, method
from holdframe.core.params import Param
from holdframe.core.speed import retimed_speed_curve, speed_curve
from holdframe.core.trajectory import FloatArray, Trajectory
from holdframe.motion import RIGID
from holdframe.scene.model import MAX_SPRITE_SIZE, MIN_SPRITE_SIZE, Look
from holdframe.ui import theme
from holdframe.ui.document import ABF, Document
from holdframe.ui.lines import Curve
from holdframe.ui.number_boxes import wire_number_boxes

ORIGINAL_PEN = {"color": theme.ORIGINAL, "width": 2}
RETIMED_PEN = {"color": theme.RESULT, "width": 2}
IDENTITY_PEN = {"color": theme.PATH, "width": 1.5, "style": Qt.PenStyle.DashLine}
PLAYHEAD_PEN = {"color": theme.INK, "width": 1.5}
#: The result's figures while they are the last result's, shown until the new ones are measured.
STALE_FIGURE_COLOUR = theme.PATH
#: How long (ms) after a change the last result's figures turn grey if the new ones have not
#: arrived (quick figures arrive sooner, and would only flash grey).
STALE_FIGURES_GREY_MS = 60
#: The warp plot's least height, px: its flat parts (the holds) must be visible.
WARP_MIN_HEIGHT = 150
#: Each signal row's least height, px: its rotated axis label must fit beside it. When the panel
#: is shorter than its controls and plots, it scrolls (the main window puts it in a scroll area).
ROW_MIN_HEIGHT = 95
#: Points drawn per pixel of a plot's width (peak downsampling: each bin keeps its least and
#: greatest value, so nothing narrow is lost). pyqtgraph's default, 5, strokes 2.5× more
#: segments than a pixel can show; wide pens cost most of a redraw.
SAMPLES_PER_PIXEL = 1.0


#: Bins a long curve is reduced to before it is plotted (see `peak_decimated`) while its plot has
#: no width yet; then the panel's curves get one bin per pixel of it.
MIN_DISPLAY_BINS = 600


def peak_decimated(x: FloatArray, y: FloatArray, bins: int) -> tuple[FloatArray, FloatArray]:
    """Samples of the curve (``x`` increasing) that keep each of ``bins`` equal runs' least and
    greatest ``y``, in time order, and both ends: at most 2 · ``bins`` + 2 of them.

    Plotted, it looks the same as the whole curve at ``bins`` pixels wide, but pyqtgraph
    copies, measures and downsamples a tenth of the points on every change of a long motion.
    """
    x, y = np.asarray(x), np.asarray(y)
    n = len(x)
    if n <= 2 * bins + 2:
        return x, y
    size = n // bins
    used = size * bins
    runs = y[:used].reshape(bins, size)
    low, high = runs.argmin(axis=1), runs.argmax(axis=1)
    start = np.arange(bins) * size
    keep = np.empty(2 * bins + 2, dtype=np.intp)
    keep[1:-1:2] = start + np.minimum(low, high)
    keep[2:-1:2] = start + np.maximum(low, high)
    keep[0], keep[-1] = 0, n - 1
    if used < n:  # the last partial run: its extremes too
        tail = y[used:]
        extra = used + np.array([int(tail.argmin()), int(tail.argmax())])
        keep = np.concatenate([keep[:-1], np.sort(extra), keep[-1:]])
    return x[keep], y[keep]


def path_decimated(
    x: FloatArray, y: FloatArray, points: int = 2 * MIN_DISPLAY_BINS
) -> tuple[FloatArray, FloatArray]:
    """Samples of the path (``x``, ``y``) at least 1/``points`` of its extent apart along it
    (at most 4 · ``points`` of them), and both ends: a plot of the path looks the same, at a
    fraction of the points.

    For a path plotted in space (x is not time, so `peak_decimated` does not apply): the kept
    samples are real ones, spaced by arc length, so a rest collapses into one point and a
    dense stretch is thinned, while every stretch longer than the spacing keeps its samples.
    """
    x, y = np.asarray(x), np.asarray(y)
    if len(x) <= points:
        return x, y
    extent = float(np.hypot(np.ptp(x), np.ptp(y)))
    if not extent > 0:
        return x[[0, -1]], y[[0, -1]]
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))])
    # a path that winds over itself keeps at most 4 · points samples
    spacing = max(extent / points, float(arc[-1]) / (4 * points))
    cell = np.floor(arc / spacing)
    keep = np.flatnonzero(np.diff(cell, prepend=-1.0) > 0)
    keep = np.union1d(keep, [len(x) - 1])
    return x[keep], y[keep]


def fast_curve(curve: pg.PlotDataItem) -> pg.PlotDataItem:
    """Set ``curve`` to draw about `SAMPLES_PER_PIXEL` peak-preserving samples per pixel."""
    curve.setDownsampling(auto=True, method="peak")
    curve.opts["autoDownsampleFactor"] = SAMPLES_PER_PIXEL  # no setter in pyqtgraph 0.14
    curve.setSkipFiniteCheck(True)
    return curve


def shows(spin: QSpinBox | QDoubleSpinBox, value: float) -> bool:
    """Whether ``spin`` already shows ``value`` (at its decimals). A spin box repaints on every
    ``setValue``, even of the value it shows, and views show their values after each change."""
    if isinstance(spin, QDoubleSpinBox):
        return spin.value() == round(value, spin.decimals())
    return spin.value() == int(value)


class GridAxis(pg.AxisItem):
    """An axis whose bounds are measured once per layout, not on each of the scene's requests.

    With a grid an axis's bounds cover its linked view, and pyqtgraph maps that view's rect into
    the axis in Python every time (≈ 13 µs, thirty requests a change across the panel's axes).
    The bounds depend only on both items' geometry and the axis's style, so they are kept
    until one of those changes.
    """

    def __init__(self, orientation: str) -> None:
        super().__init__(orientation)
        self._bounds_of: tuple | None = None
        self._bounds = QRectF()
        # the labels name their units ("time (s)"): pyqtgraph's prefix made a half-second
        # motion's ticks 200 and 400 with "(x0.001)" after the label
        self.enableAutoSIPrefix(False)

    def boundingRect(self) -> QRectF:
        view = self.linkedView()
        key = (
            self.geometry(),
            None if view is None else view.geometry(),
            self.grid,
            self.style["tickLength"],
            self.style["hideOverlappingLabels"],
        )
        if key != self._bounds_of:
            self._bounds_of, self._bounds = key, super().boundingRect()
        return QRectF(self._bounds)


def grid_axes() -> dict[str, GridAxis]:
    """The axes `addPlot` takes for a plot with a grid (left and bottom)."""
    return {"left": GridAxis("left"), "bottom": GridAxis("bottom")}


def cache_axes(plot: pg.PlotItem) -> None:
    """Keep each axis of ``plot`` (ticks, labels and its grid lines) as a cached pixmap.

    With a grid, an axis covers its whole plot, so any curve update repainted every axis's text
    and lines (≈ 2 ms an axis, 60 % of a panel redraw); cached, it is re-rendered only when its
    range changes.
    """
    for name in ("left", "bottom", "top", "right"):
        plot.getAxis(name).setCacheMode(QGraphicsItem.CacheMode.DeviceCoordinateCache)


#: A row keeps its value range while its data stay inside and fill at least this share of it, so
#: a σs drag does not re-scale (and re-draw the axes of) a row on every step.
MIN_RANGE_FILL = 0.6
#: Margin of a fitted value range, as a share of the data's span on each side; a row fitted again
#: because its data outgrew the range gets `GROWN_MARGIN`, room for the drag to go on.
RANGE_MARGIN = 0.08
GROWN_MARGIN = 0.2


def stable_range(shown: tuple[float, float] | None, lo: float, hi: float) -> tuple[float, float]:
    """The value range to show for data spanning [``lo``, ``hi``].

    The range ``shown`` is kept while it holds the data and the data fill at least
    `MIN_RANGE_FILL` of it. Otherwise the data's range with `RANGE_MARGIN` on both sides, or
    `GROWN_MARGIN` when the data outgrew ``shown`` (they are likely to grow on).
    """
    if hi - lo < 1e-9:
        lo, hi = lo - 1.0, hi + 1.0
    margin = RANGE_MARGIN
    if shown is not None:
        a, b = shown
        if a <= lo and hi <= b:
            if hi - lo >= MIN_RANGE_FILL * (b - a):
                return shown
        else:
            margin = GROWN_MARGIN
    pad = margin * (hi - lo)
    return lo - pad, hi + pad


class FiguresView(QTextEdit):
    """The figures table: read-only rich text that can be selected and copied.

    A QLabel re-laid out the whole panel on every change (its size hint follows its text,
    ≈ 1.4 ms a σs step); here the height changes only when the number of lines does.
    """

    def __init__(self) -> None:
        super().__init__()
        self.setReadOnly(True)
        # never the keyboard's: Space and the arrows belong to the player
        self.setFocusPolicy(Qt.FocusPolicy.NoFocus)
        self.setFrameShape(QFrame.Shape.NoFrame)
        self.setHorizontalScrollBarPolicy(Qt.ScrollBarPolicy.ScrollBarAlwaysOff)
        self.setVerticalScrollBarPolicy(Qt.ScrollBarPolicy.ScrollBarAlwaysOff)
        self.viewport().setAutoFillBackground(False)
        self.setStyleSheet("QTextEdit { background: transparent; }")
        self.document().setDocumentMargin(2)
        self._html = ""

    def setText(self, html: str) -> None:
        if html == self._html:
            return
        self._html = html
        self.setHtml(html)
        self._fit_height()

    def text(self) -> str:
        """The shown text (plain)."""
        return self.toPlainText()

    def html(self) -> str:
        """The shown text as it was set (HTML)."""
        return self._html

    def resizeEvent(self, event) -> None:
        super().resizeEvent(event)
        self._fit_height()

    def _fit_height(self) -> None:
        doc = self.document()
        doc.setTextWidth(self.viewport().width())
        height = math.ceil(doc.size().height()) + 2 * self.frameWidth()
        if height != self.height():
            self.setFixedHeight(height)


class WrappedLabel(QLabel):
    """A word-wrapped label that keeps the height its lines need at its width: a form in a
    scroll area gave it the height of a wider one, cutting its lines through the middle."""

    def __init__(self, text: str) -> None:
        super().__init__(text)
        self.setWordWrap(True)

    def resizeEvent(self, event) -> None:
        super().resizeEvent(event)
        need = self.heightForWidth(self.width())
        if need > 0 and need != self.minimumHeight():
            self.setMinimumHeight(need)


class PlotGrid(pg.GraphicsLayoutWidget):
    """The panel's plots; counts its paints (benchmarks time a change until they are done)."""

    def __init__(self) -> None:
        super().__init__()
        self.paint_count = 0

    def paintEvent(self, event) -> None:
        self.paint_count += 1
        super().paintEvent(event)


#: A slider's least width beside its value box, px.
SLIDER_MIN_PX = 60


class SliderSpin(QWidget):
    """A slider and a spin box showing one value, in ``unit``; emits ``valueChanged`` live.

    With ``log=True`` the slider moves on a logarithmic scale (for ranges over decades).
    """

    valueChanged = Signal(float)
    #: a drag or a typed edit ended (one undo step per edit)
    editFinished = Signal()

    def __init__(
        self,
        minimum: float,
        maximum: float,
        step: float,
        decimals: int,
        unit: str,
        parent: QWidget | None = None,
        log: bool = False,
    ) -> None:
        super().__init__(parent)
        self._log = log and minimum > 0
        self._min, self._max = minimum, maximum
        self._steps = 1000 if self._log else max(1, round((maximum - minimum) / step))
        self.slider = QSlider(Qt.Orientation.Horizontal)
        self.slider.setRange(0, self._steps)
        self.slider.setPageStep(max(1, self._steps // 20))
        # never squeezed to its handle alone (in a narrow window it read as a check box)
        self.slider.setMinimumWidth(SLIDER_MIN_PX)
        self.spin = QDoubleSpinBox()
        self.spin.setRange(minimum, maximum)
        self.spin.setDecimals(decimals)
        self.spin.setSingleStep(step)
        self.spin.setSuffix(f" {unit}" if unit else "")
        self.spin.setKeyboardTracking(False)
        self.spin.setMinimumWidth(100)
        layout = QHBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.addWidget(self.slider, 1)
        layout.addWidget(self.spin)
        # a mouse drag's moves arrive faster than a change is redrawn (input events are not
        # compressed, so the canvas records every sample): the newest position is applied
        # once the queued moves have been read, not every one of them in turn
        self._dragged = QTimer(self)
        self._dragged.setSingleShot(True)
        self._dragged.setInterval(0)
        self._dragged.timeout.connect(self._apply_dragged)
        self.slider.valueChanged.connect(self._from_slider)
        self.spin.valueChanged.connect(self._from_spin)
        self.slider.sliderReleased.connect(self._release)
        self.spin.editingFinished.connect(self.editFinished)

    def _to_position(self, value: float) -> int:
        if self._log:
            u = math.log(max(value, self._min) / self._min) / math.log(self._max / self._min)
        else:
            u = (value - self._min) / (self._max - self._min)
        return round(min(max(u, 0.0), 1.0) * self._steps)

    def _to_value(self, position: int) -> float:
        u = position / self._steps
        if self._log:
            return self._min * (self._max / self._min) ** u
        return self._min + u * (self._max - self._min)

    def value(self) -> float:
        return self.spin.value()

    def set_value(self, value: float) -> None:
        """Show ``value`` without emitting ``valueChanged``.

        Nothing when it is already shown (`shows`): the panel shows all its values after each
        change, which repainted five spin boxes per σs step.
        """
        if shows(self.spin, value):
            return
        for w in (self.slider, self.spin):
            w.blockSignals(True)
        self.spin.setValue(value)
        self.slider.setValue(self._to_position(value))
        for w in (self.slider, self.spin):
            w.blockSignals(False)

    def setEnabled(self, enabled: bool) -> None:
        self.slider.setEnabled(enabled)
        self.spin.setEnabled(enabled)

    def _from_slider(self, position: int) -> None:
        self.spin.blockSignals(True)
        self.spin.setValue(self._to_value(position))
        self.spin.blockSignals(False)
        if self.slider.isSliderDown():
            self._dragged.start()
        else:  # a click, a key or a wheel step: at once
            self.valueChanged.emit(self.spin.value())

    def _apply_dragged(self) -> None:
        """Emit the value a slider drag moved to last (the event loop has read the queued
        moves)."""
        self.valueChanged.emit(self.spin.value())

    def _release(self) -> None:
        """The drag ends: its last value is applied before the edit is finished."""
        if self._dragged.isActive():
            self._dragged.stop()
            self._apply_dragged()
        self.editFinished.emit()

    def _from_spin(self, value: float) -> None:
        self.slider.blockSignals(True)
        self.slider.setValue(self._to_position(value))
        self.slider.blockSignals(False)
        self.valueChanged.emit(value)


class ScrubViewBox(pg.ViewBox):
    """A view box where a left click or drag moves the playhead instead of panning."""

    def __init__(self, on_scrub: Callable[[float], None]) -> None:
        super().__init__()
        self._on_scrub = on_scrub
        self.setMouseEnabled(x=False, y=False)

    def _scrub(self, ev) -> None:
        ev.accept()
        self._on_scrub(self.mapSceneToView(ev.scenePos()).x())

    def mouseClickEvent(self, ev) -> None:
        if ev.button() == Qt.MouseButton.LeftButton:
            self._scrub(ev)
        else:
            super().mouseClickEvent(ev)

    def mouseDragEvent(self, ev, axis=None) -> None:
        if ev.button() == Qt.MouseButton.LeftButton:
            self._scrub(ev)
        else:
            super().mouseDragEvent(ev, axis)


class MethodControls(QWidget):
    """One method's controls, built from its parameter specs; edits go to the document.

    Times in seconds are shown in milliseconds; space units are the document's.
    """

    def __init__(self, doc: Document, name: str, space: str = "px") -> None:
        super().__init__()
        self.doc = doc
        self.name = name
        self.spec = method(name)
        self.widgets: dict[str, Any] = {}
        self.auto_boxes: dict[str, QCheckBox] = {}
        form = QFormLayout(self)
        form.setContentsMargins(0, 0, 0, 0)
        form.setFieldGrowthPolicy(QFormLayout.FieldGrowthPolicy.AllNonFixedFieldsGrow)
        for p in self.spec.params:
            form.addRow(p.label, self._make(p, space))
        note = WrappedLabel(self.spec.description)
        note.setStyleSheet(f"color: {theme.MUTED};")
        form.addRow(note)

    def _make(self, p: Param, space: str) -> QWidget:
        if p.choices:
            box = QComboBox()
            # its own height, never squeezed by a short panel (the panel scrolls instead)
            box.setSizePolicy(QSizePolicy.Policy.Preferred, QSizePolicy.Policy.Fixed)
            for c in p.choices:
                box.addItem(c, c)
            box.setMinimumHeight(box.minimumSizeHint().height())
            box.currentIndexChanged.connect(
                lambda i, p=p, box=box: self.doc.set_method_params(
                    self.name, p.key, **{p.key: box.itemData(i)}
                )
            )
            self.widgets[p.key] = box
            return box
        if p.integer:
            spin = QSpinBox()
            spin.setRange(int(p.minimum), int(p.maximum))  # exactly what files and CLI allow
            spin.valueChanged.connect(
                lambda v, p=p: self.doc.set_method_params(self.name, p.key, **{p.key: int(v)})
            )
            self.widgets[p.key] = spin
            return spin
        seconds = p.unit == "s"
        factor = 1000.0 if seconds else 1.0
        unit = "ms" if seconds else (space if p.unit == "space" else p.unit)
        # the full range of the parameter (core.limits): any value a file holds can be shown
        control = SliderSpin(
            p.minimum * factor,
            p.maximum * factor,
            p.step * factor,
            0 if seconds else p.decimals,
            unit,
            log=p.unit == "space" or (seconds and p.minimum > 0 and p.maximum / p.minimum > 100),
        )
        control.valueChanged.connect(
            lambda v, p=p, f=factor: self.doc.set_method_params(self.name, p.key, **{p.key: v / f})
        )
        control.editFinished.connect(self.doc.seal_edits)
        control.factor = factor
        self.widgets[p.key] = control
        if not p.auto:
            return control
        auto = QCheckBox("auto")
        auto.setToolTip("from the data: the distance the motion covers in 75 ms (not tied to σs)")
        auto.toggled.connect(lambda on, p=p, c=control: self._auto_toggled(p, c, on))
        self.auto_boxes[p.key] = auto
        row = QWidget()
        layout = QHBoxLayout(row)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.addWidget(control, 1)
        layout.addWidget(auto)
        return row

    def _auto_toggled(self, p: Param, control: SliderSpin, on: bool) -> None:
        value = None if on else max(control.value() / control.factor, p.minimum)
        self.doc.set_method_params(self.name, p.key, **{p.key: value})

    def show_values(self, values: dict[str, Any], resolved: dict[str, Any] | None) -> None:
        """Show the document's values (``resolved`` holds automatic values as computed)."""
        for p in self.spec.params:
            w = self.widgets[p.key]
            value = values[p.key]
            w.blockSignals(True)
            if p.choices:
                w.setCurrentIndex(p.choices.index(value))
            elif p.integer and not shows(w, value):
                w.setValue(int(value))
            w.blockSignals(False)
            if isinstance(w, SliderSpin):
                auto = p.auto and value is None
                if p.key in self.auto_boxes:
                    box = self.auto_boxes[p.key]
                    box.blockSignals(True)
                    box.setChecked(auto)
                    box.blockSignals(False)
                w.setEnabled(not auto)
                shown = (resolved or {}).get(p.key) if auto else value
                # set only when it changes: a spin box's special text re-lays out the window
                special = "" if shown is not None else "auto"
                if w.spin.specialValueText() != special:
                    w.spin.setSpecialValueText(special)
                if shown is not None:
                    w.set_value(shown * w.factor)
                else:  # automatic, but nothing to derive it from: never a stale number
                    w.set_value(w.spin.minimum())


def hold_edge_text(share: float) -> str:
    """Speed at hold edges as shown: a percentage, or "no hold"."""
    return "no hold" if math.isnan(share) else f"{100 * share:.0f}%"


def result_curves(result, traj: Trajectory, columns: list[int]) -> dict[str, tuple]:
    """The result's curves the plots show, whole: each column's ("row i"), its speed
    ("speed") and its warp ("warp", a retiming's only). No Qt: runs off the GUI thread too."""
    motion = result.motion
    curves = {f"row {i}": (motion.t, motion.column(c)) for i, c in enumerate(columns)}
    if result.grid_warp is not None:
        curves["speed"] = retimed_speed_curve(traj, result.grid_t, result.grid_warp)
        curves["warp"] = (result.grid_t, result.grid_warp)
    else:
        curves["speed"] = speed_curve(result.grid)
    return curves


def reduced_curve(
    x: FloatArray, y: FloatArray, bins: int, shown: tuple[float, float] | None
) -> tuple[FloatArray, FloatArray]:
    """The part of a curve (``x`` increasing) in the ``shown`` time range (and the samples
    just outside), reduced to ``bins`` bins' least and greatest values (`peak_decimated`)."""
    x, y = np.asarray(x), np.asarray(y)
    if shown is not None and len(x) > 2 * bins + 2:
        x0, x1 = shown
        i0 = max(int(np.searchsorted(x, x0)) - 1, 0)
        i1 = min(int(np.searchsorted(x, x1, side="right")) + 1, len(x))
        x, y = x[i0:i1], y[i0:i1]
    return peak_decimated(x, y, bins)


def plot_columns(doc: Document, traj: Trajectory) -> list[tuple[str, int]]:
    """(axis label, pose column) of the coordinates to plot for the document's kind of motion."""
    return doc.spec.plot_columns(traj, doc.units.get("space", "px"))


class FilterPanel(QWidget):
    """Method controls, plots and figures for one document.

    Signals:
        entered: Enter was pressed in one of its number boxes (the value is taken); the window
            gives the keyboard back to the player then, so Space and ←/→ play and step.
    """

    entered = Signal()

    def __init__(self, doc: Document, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.doc = doc
        layout = QVBoxLayout(self)
        layout.setContentsMargins(6, 6, 6, 6)
        layout.addWidget(self._build_controls())
        layout.addWidget(self._build_look())
        self.plots = PlotGrid()
        self.plots.setBackground(theme.WHITE)
        self.plots.setMinimumHeight(360)
        layout.addWidget(self.plots, 1)
        self.figures = FiguresView()
        layout.addWidget(self.figures)
        self._rows: list[tuple[Curve, Curve]] = []
        #: each curve's whole data (it is plotted peak-decimated, `_decimate`)
        self._full: dict[Curve, tuple[FloatArray, FloatArray]] = {}
        #: the curves of each plot's view (reduced again when it is resized or moved)
        self._view_curves: dict[pg.ViewBox, list[Curve]] = {}
        self._row_plots: list[pg.PlotItem] = []
        self._columns: list[int] = []
        self._playheads: list[pg.InfiniteLine] = []
        self._layout_key: tuple | None = None
        self._titled: tuple | None = None
        self._shown_original: tuple | None = None
        self._shown_traj: Trajectory | None = None
        self._original_ranges: list = []
        self._fitted: dict | None = None  # per plot: (fitted range, its view range after fitting)
        #: whether the figures show grey (the last result's, while the new are measured)
        self._figures_grey = False
        self._grey_timer = QTimer(self)
        self._grey_timer.setSingleShot(True)
        self._grey_timer.setInterval(STALE_FIGURES_GREY_MS)
        self._grey_timer.timeout.connect(self._show_figures)
        # a parameter change is always followed by resultChanged: refresh shows the values then,
        # with automatic ones as resolved
        doc.resultChanged.connect(self.refresh)
        doc.add_result_view("panel", self._prepare_result_view)
        doc.motionChanged.connect(self._rebuild_controls_units)
        doc.playheadChanged.connect(self._move_playhead)
        # the plots are in the current track's own time: a new offset or track moves the line
        doc.sceneChanged.connect(lambda: self._move_playhead(doc.playhead))
        doc.currentTrackChanged.connect(lambda: self._move_playhead(doc.playhead))
        doc.figuresChanged.connect(self._show_figures)
        doc.lookChanged.connect(self._show_look)
        doc.motionChanged.connect(self._show_look)
        doc.sceneChanged.connect(self._show_look)  # (a track locked or unlocked)
        doc.currentTrackChanged.connect(self._show_look)
        self._show_params()
        self._show_look()
        self.refresh()
        wire_number_boxes(self, self.entered.emit)

    # -- controls ------------------------------------------------------------------------------
    def _build_controls(self) -> QWidget:
        box = QGroupBox("Method")
        self.controls_box = box
        outer = QVBoxLayout(box)
        self.method_box = QComboBox()
        self.method_box.setSizePolicy(QSizePolicy.Policy.Preferred, QSizePolicy.Policy.Fixed)
        for name, spec in METHODS.items():
            self.method_box.addItem(spec.label, name)
        self.method_box.setToolTip(
            "The animation bilateral filter, or a method it is compared with"
        )
        self.method_box.currentIndexChanged.connect(
            lambda i: self.doc.set_method(self.method_box.itemData(i))
        )
        outer.addWidget(self.method_box)
        self.pages = QStackedWidget()
        self.controls: dict[str, MethodControls] = {}
        for name in METHODS:
            page = MethodControls(self.doc, name)
            self.controls[name] = page
            self.pages.addWidget(page)
        outer.addWidget(self.pages)
        self.rigid_box = QGroupBox("Rigid body")
        rigid_form = QFormLayout(self.rigid_box)
        self.angle_scale = SliderSpin(0, ANGLE_SCALE_MAX, 1, 0, "px")
        self.angle_scale.setToolTip(
            "L: the pose distance counts a turn of θ radians like a move of θ · L pixels"
        )
        self.angle_scale.valueChanged.connect(self._angle_scale_changed)
        self.angle_scale.editFinished.connect(self.doc.seal_edits)
        rigid_form.addRow("Orientation scale L", self.angle_scale)
        self.rigid_box.setVisible(False)
        outer.addWidget(self.rigid_box)
        abf = self.controls[ABF].widgets
        # the animation bilateral filter's controls by name (menus, tests and shortcuts use them)
        self.sigma_s: SliderSpin = abf["sigma_s"]
        self.sigma_v: SliderSpin = abf["sigma_v"]
        self.sigma_v_auto: QCheckBox = self.controls[ABF].auto_boxes["sigma_v"]
        self.passes: QSpinBox = abf["passes"]
        self.strength: SliderSpin = abf["strength"]
        return box

    def _build_look(self) -> QWidget:
        """The current track's look: orientation along the path, squash and stretch, size."""
        box = QGroupBox("Look")
        form = QFormLayout(box)
        top = QHBoxLayout()
        self.orient = QCheckBox("Orient along path")
        self.orient.setToolTip(
            "The sprite's +x axis follows the direction of travel (kept through holds; a rigid "
            "body adds it to its own rotation)"
        )
        self.orient.toggled.connect(self._orient_toggled)
        top.addWidget(self.orient)
        top.addStretch(1)
        top.addWidget(QLabel("Size"))
        self.sprite_size = QDoubleSpinBox()
        self.sprite_size.setRange(MIN_SPRITE_SIZE, MAX_SPRITE_SIZE)
        self.sprite_size.setDecimals(0)
        self.sprite_size.setSuffix(" px")
        self.sprite_size.setKeyboardTracking(False)
        self.sprite_size.setToolTip("The sprite's larger side on the sheet (and in the exports)")
        self.sprite_size.valueChanged.connect(lambda v: self.doc.change_look("Size", size=v))
        self.sprite_size.editingFinished.connect(self.doc.seal_edits)
        top.addWidget(self.sprite_size)
        form.addRow(top)
        self.squash = SliderSpin(SQUASH_MIN, SQUASH_MAX, 0.05, 2, "")
        self.squash.setToolTip(
            "Squash and stretch: the sprite stretches along its travel with speed and squashes "
            "as it slows (a rigid body: on its contacts), keeping its area; 0 = none"
        )
        self.squash.valueChanged.connect(lambda v: self.doc.change_look("Squash", squash=v))
        self.squash.editFinished.connect(self.doc.seal_edits)
        form.addRow("Squash", self.squash)
        self.look_box = box
        return box

    def _orient_toggled(self, on: bool) -> None:
        self.doc.seal_edits()
        self.doc.change_look("Orient", orient=on)
        self.doc.seal_edits()

    def _show_look(self) -> None:
        """Show the current track's look, and whether its method, settings and look may be
        edited (after an edit, an undo, a lock or a change of track)."""
        track = self.doc.track
        editable = self.doc.editable
        self.look_box.setEnabled(editable and track.motion.spec.planar)
        # a locked track's method and settings are shown, not edited
        for part in (self.method_box, self.pages, self.rigid_box):
            part.setEnabled(editable or track is None)
        locked = track is not None and track.locked
        self.controls_box.setToolTip(
            "Locked: unlock the track in the tracks panel to edit it" if locked else ""
        )
        look = track.look if track is not None else Look()
        self.orient.blockSignals(True)
        self.orient.setChecked(look.orient)
        self.orient.blockSignals(False)
        self.squash.set_value(look.squash)
        if not shows(self.sprite_size, look.size):
            self.sprite_size.blockSignals(True)
            self.sprite_size.setValue(look.size)
            self.sprite_size.blockSignals(False)

    def _angle_scale_changed(self, value: float) -> None:
        m = self.doc.motion
        if m is not None and m.spec is RIGID and value != m.rigid["angle_scale"]:
            self.doc.set_motion(
                m.with_angle_scale(value), "Change Orientation Scale", merge="angle_scale"
            )

    def _rebuild_controls_units(self) -> None:
        m = self.doc.motion
        self.rigid_box.setVisible(m is not None and m.spec is RIGID)
        if m is not None and m.spec is RIGID:
            self.angle_scale.set_value(m.rigid["angle_scale"])
        space = self.doc.units.get("space", "px")
        for page in self.controls.values():
            for p in page.spec.params:
                w = page.widgets[p.key]
                suffix = f" {space}"
                # set only when it changes: a new suffix re-lays out the window
                if isinstance(w, SliderSpin) and p.unit == "space" and w.spin.suffix() != suffix:
                    w.spin.setSuffix(suffix)

    def _show_params(self) -> None:
        doc = self.doc
        index = list(METHODS).index(doc.method)
        self.method_box.blockSignals(True)
        self.method_box.setCurrentIndex(index)
        self.method_box.blockSignals(False)
        if self.pages.currentIndex() != index:
            self.pages.setCurrentIndex(index)
        resolved = doc.result.params if doc.result is not None else None
        for name, page in self.controls.items():
            page.show_values(doc.settings[name], resolved if name == doc.method else None)

    # -- plots ---------------------------------------------------------------------------------
    def _build_plots(self, labels: list[str], retimes: bool) -> None:
        self.plots.clear()
        self._titled = None
        self._shown_original = None
        self._fitted = None
        self._rows = []
        self._full = {}
        self._view_curves = {}
        self._row_plots = []
        self._playheads = []
        first: pg.PlotItem | None = None
        space = self.doc.units.get("space", "px")
        labels = [*labels, f"speed ({space}/s)"]
        for row, label in enumerate(labels):
            pair = []
            left_plot = None
            for col, pen in enumerate((ORIGINAL_PEN, RETIMED_PEN)):
                plot = self.plots.addPlot(
                    row=row,
                    col=col,
                    viewBox=ScrubViewBox(self.doc.set_local_playhead),
                    axisItems=grid_axes(),
                )
                plot.showGrid(x=True, y=True, alpha=0.15)
                cache_axes(plot)
                if col == 0:
                    plot.setLabel("left", label, **{"font-size": "8pt"})
                    left_plot = plot
                    self._row_plots.append(plot)
                else:
                    plot.setYLink(left_plot)
                if first is None:
                    first = plot
                else:
                    plot.setXLink(first)
                if row == len(labels) - 1:
                    plot.setLabel("bottom", "time (s)")
                pair.append(self._add_curve(plot, pen))
                self._add_playhead(plot)
            # the original's curve changes only with the motion, but every change of the
            # result repaints it (the warp plot spans both columns, so the repainted area
            # does too): kept as a pixmap, it is copied instead of stroked
            pair[0].setCacheMode(QGraphicsItem.CacheMode.DeviceCoordinateCache)
            self._rows.append((pair[0], pair[1]))
        layout = self.plots.ci.layout
        layout.setColumnStretchFactor(0, 1)  # equal widths, so x-linked axes show equal spans
        layout.setColumnStretchFactor(1, 1)
        warp = self.plots.addPlot(
            row=len(labels),
            col=0,
            colspan=2,
            viewBox=ScrubViewBox(self.doc.set_local_playhead),
            axisItems=grid_axes(),
        )
        warp.setLabel("left", "source t' (s)")
        warp.setLabel("bottom", "time t (s)")
        # tall enough to see the holds (its flat parts): as much as two other rows
        layout.setRowStretchFactor(len(labels), 2)
        for row in range(len(labels)):
            layout.setRowStretchFactor(row, 1)
        warp.setMinimumHeight(WARP_MIN_HEIGHT)
        self.plots.setMinimumHeight(len(labels) * ROW_MIN_HEIGHT + WARP_MIN_HEIGHT + 60)
        warp.showGrid(x=True, y=True, alpha=0.15)
        cache_axes(warp)
        # not x-linked: pyqtgraph links by pixel scale, and this plot is twice as wide
        self.identity_curve = warp.plot(pen=pg.mkPen(**IDENTITY_PEN))
        self.warp_curve = self._add_curve(warp, RETIMED_PEN)
        self._add_playhead(warp)
        self.warp_plot = warp

    def _add_curve(self, plot: pg.PlotItem, pen: dict) -> Curve:
        """A curve of ``plot``, handed its data already reduced to the plot's pixels.

        A light `lines.Curve`, not the `PlotDataItem` of ``plot.plot()``, whose own
        downsampling and bookkeeping cost ≈ 0.25 ms a curve on every change (and ≈ 0.3 ms more
        in `PlotCurveItem`'s); it is reduced again when the plot's width or shown range change.
        """
        curve = Curve(pg.mkPen(**pen))
        plot.addItem(curve)
        view = plot.getViewBox()
        if view not in self._view_curves:
            self._view_curves[view] = []
            view.sigResized.connect(lambda v: self._redecimate(v))
            view.sigXRangeChanged.connect(lambda v, _range: self._redecimate(v))
        self._view_curves[view].append(curve)
        return curve

    def _redecimate(self, view: pg.ViewBox) -> None:
        for curve in self._view_curves.get(view, ()):
            if curve in self._full:
                self._decimate(curve)

    def _add_playhead(self, plot: pg.PlotItem) -> None:
        line = pg.InfiniteLine(angle=90, movable=True, pen=pg.mkPen(**PLAYHEAD_PEN))
        line.sigDragged.connect(lambda ln: self.doc.set_local_playhead(ln.value()))
        plot.addItem(line, ignoreBounds=True)
        self._playheads.append(line)

    def refresh(self) -> None:
        """Redraw every curve and figure from the document's current result."""
        doc = self.doc
        traj, result = doc.original, doc.result
        if traj is None or result is None:
            self.plots.clear()
            self._rows, self._row_plots, self._playheads = [], [], []
            self._layout_key = None
            self.figures.setText("<i>No motion yet: draw one on the canvas.</i>")
            self._show_params()
            return
        columns = plot_columns(doc, traj)
        retimes = result.source_t is not None
        key = (tuple(columns), doc.units.get("space"))
        if key != self._layout_key:
            self._build_plots([label for label, _ in columns], retimes)
            self._layout_key = key
        self._columns = [c for _, c in columns]
        if self._layout_key != self._titled:  # titles re-lay out: once
            self._row_plots[0].setTitle("Original", color=theme.ORIGINAL)
            self.plots.getItem(0, 1).setTitle("Result", color=theme.RESULT)
            self._titled = self._layout_key
        # the result's curves, reduced for their views, made off the GUI thread with a result
        # that lands from there (`_prepare_result_view`)
        ready = doc.view_data("panel")
        if ready is not None and ready[0] != self._columns:
            ready = None
        curves = ready[1] if ready is not None else result_curves(result, traj, self._columns)
        reduced = ready[2] if ready is not None else {}

        def show(curve: Curve, x: FloatArray, y: FloatArray, name: str | None = None) -> None:
            self._show_curve(curve, x, y, reduced.get(name) if name else None)

        # the original's curves change only with the motion (not on every control change)
        new_original = self._shown_original != (id(traj), self._layout_key)
        for i, ((left, right), c) in enumerate(zip(self._rows[:-1], self._columns, strict=True)):
            if new_original:
                show(left, traj.t, traj.points[:, c])
            show(right, *curves[f"row {i}"], f"row {i}")
        speed_left, speed_right = self._rows[-1]
        # measured on a uniform grid and smoothed (raw input events make jagged steps)
        if new_original:
            self._fitted = None  # a new motion's ranges are fitted afresh
            show(speed_left, *speed_curve(traj))
            self._original_ranges = [self._data_range(left) for left, _ in self._rows]
            self._shown_original = (id(traj), self._layout_key)
            self._shown_traj = traj  # keeps id(traj) from being reused while shown
        show(speed_right, *curves["speed"], "speed")
        if new_original:  # the identity changes only with the motion
            self.identity_curve.setData([traj.start, traj.end], [traj.start, traj.end])
        if result.grid_warp is not None:
            show(self.warp_curve, *curves["warp"], "warp")
            title = (
                f"warp t'(t) <span style='color:{theme.RESULT}'>result</span> · "
                f"<span style='color:{theme.PATH}'>identity</span> · flat = hold"
            )
        else:  # a short title: a long one widens the layout past the panel
            show(self.warp_curve, np.zeros(0), np.zeros(0))
            title = "no warp: this method makes new poses"
        if self.warp_plot.titleLabel.text != title:
            self.warp_plot.setTitle(title, size="9pt")
        self._fit_ranges(traj.start, max(traj.end, result.end))  # a lengthened shot shows whole
        self._move_playhead(doc.playhead)
        self._show_params()
        # not greyed within the change (a text layout, ≈ 1.5 ms): a moment later, if the new
        # figures are not there by then
        self._show_figures(keep_grey=True)
        if not doc.figures_current:
            self._grey_timer.start()

    def _show_curve(
        self, curve: Curve, x: FloatArray, y: FloatArray, reduced: tuple | None = None
    ) -> None:
        """Plot ``(x, y)`` (``x`` increasing) on ``curve``, peak-decimated (`_decimate`; or
        ``reduced``: (`_reduction` it was made for, its points), when it still is the view's);
        the whole data stay readable through `curve_data`."""
        self._full[curve] = (np.asarray(x), np.asarray(y))
        if reduced is not None and reduced[0] == self._reduction(curve):
            curve.setData(*reduced[1])
        else:
            self._decimate(curve)

    def _reduction(self, curve: Curve) -> tuple[int, tuple[float, float] | None]:
        """How ``curve``'s view reduces a curve (`reduced_curve`): its bins and its shown time
        range (None: no view)."""
        view = curve.getViewBox()
        width = int(view.width()) if view is not None else 0
        bins = width if width > 0 else MIN_DISPLAY_BINS
        shown = tuple(view.viewRange()[0]) if view is not None else None
        return bins, shown

    def _decimate(self, curve: Curve) -> None:
        """Hand ``curve`` the part of its whole data in its plot's shown time range, reduced to
        each pixel's least and greatest value (`peak_decimated`), and the samples just outside."""
        curve.setData(*reduced_curve(*self._full[curve], *self._reduction(curve)))

    def _prepare_result_view(self, doc: Document):
        """The result's curves, reduced for their views, made off the GUI thread with a result
        that lands from there (`Document.add_result_view`): at 100,000 samples they took
        ≈ 13 ms of the GUI thread when it landed."""
        if not self._rows or doc.original is None:
            return None
        traj, columns = doc.original, list(self._columns)
        right = {f"row {i}": r for i, (_l, r) in enumerate(self._rows[:-1])}
        right["speed"], right["warp"] = self._rows[-1][1], self.warp_curve
        how = {name: self._reduction(curve) for name, curve in right.items()}

        def job(evaluated, _table):
            curves = result_curves(evaluated.result, traj, columns)
            reduced = {
                name: (how[name], reduced_curve(*xy, *how[name]))
                for name, xy in curves.items()
                if name in how
            }
            return columns, curves, reduced

        return job

    def _fit_ranges(self, start: float, end: float) -> None:
        """Time axis over the motion; each row's value axis over both of its curves.

        A row's value range follows its data with hysteresis (`stable_range`), and a range is
        set only when it changed or the user moved the view: setting one re-lays out every
        linked view and re-renders their axes (≈ 6 ms a change), which a σs drag would
        otherwise pay on every step.
        """
        fitted = self._fitted or {}
        targets = [(start, end)]
        for i, (known, (_, right)) in enumerate(
            zip(self._original_ranges, self._rows, strict=True)
        ):
            ranges = [r for r in (known, self._data_range(right)) if r is not None]
            lo = min(r[0] for r in ranges)
            hi = max(r[1] for r in ranges)
            # the range set last, unless the user has moved the view since
            kept = fitted.get(i)
            if kept is not None and kept[1] != self._plot_of(i).viewRange():
                kept = None
            targets.append(stable_range(kept[0] if kept else None, lo, hi))
        now: dict[int, tuple] = {}

        def fit(index: int, plot: pg.PlotItem, target: tuple, apply: Callable[[], None]) -> None:
            """Set one plot's range unless it was fitted to the same target and not moved."""
            if fitted.get(index) != (target, plot.viewRange()):
                apply()
            now[index] = (target, plot.viewRange())

        x0 = self._row_plots[0]  # the rows are x-linked to it
        fit(-1, x0, targets[0], lambda: x0.setXRange(start, end, padding=0.02))
        for i, (plot, (lo, hi)) in enumerate(zip(self._row_plots, targets[1:], strict=True)):
            fit(i, plot, (lo, hi), lambda p=plot, a=lo, b=hi: p.setYRange(a, b, padding=0))
        warp = self.warp_plot
        fit(
            -2,
            warp,
            targets[0],
            lambda: warp.setRange(xRange=(start, end), yRange=(start, end), padding=0.02),
        )
        # the rows' x ranges follow the first one's: read them after all were set
        self._fitted = {i: (t, self._plot_of(i).viewRange()) for i, (t, _) in now.items()}

    def _plot_of(self, index: int) -> pg.PlotItem:
        """The plot `_fit_ranges` keys by ``index``: a row, −1 the first row's x, −2 the warp."""
        return self.warp_plot if index == -2 else self._row_plots[max(index, 0)]

    def _data_range(self, curve: Curve) -> tuple[float, float] | None:
        """Smallest and largest value of a curve's whole data (None when empty)."""
        values = self._full[curve][1] if curve in self._full else None
        if values is None or not len(values):
            return None
        return float(np.min(values)), float(np.max(values))

    def _move_playhead(self, seconds: float) -> None:
        local = self.doc.local_time(seconds)  # the plots are in the current track's own time
        for line in self._playheads:
            line.blockSignals(True)
            line.setValue(local)
            line.blockSignals(False)

    def _show_figures(self, keep_grey: bool = False) -> None:
        """Show the document's figures; grey when they are the last result's and the new ones
        are measured in the background (``keep_grey``: as grey as they were)."""
        f = self.doc.figures
        if f is None:
            return
        doc = self.doc
        # every change's figures are measured in the background: the last ones, grey, until then
        grey = self._figures_grey if keep_grey else not doc.figures_current
        self._figures_grey = grey
        space = self.doc.units.get("space", "px")
        if self.doc.result.source_t is not None:
            off_path = ""
        else:
            measured = not math.isnan(f.path_deviation)
            distance = f"{f.path_deviation:,.1f} {space}" if measured else "measuring…"
            backwards = {True: "yes", False: "no", None: "…"}[f.runs_backwards]
            colour = STALE_FIGURE_COLOUR if grey else theme.HOLD
            off_path = (
                f"<tr><td>Largest distance from the path</td><td colspan='3'>"
                f"<b style='color:{colour}'>{distance}</b> · time runs backwards: "
                f"<b>{backwards}</b></td></tr>"
            )
        share = f.share_near_extremes_after
        share_after = "…" if math.isnan(share) else f"{100 * share:.0f}%"
        peak = f.peak_speed_after
        peak_after = "…" if math.isnan(peak) else f"{peak:,.0f}"
        pending = math.isnan(share)  # measured off the GUI thread, arriving shortly
        edge_after = "…" if pending else hold_edge_text(f.hold_edge_speed_after)
        spikes_after = "…" if pending else f"{100 * f.speed_spikes_after:.1f}%"
        after = STALE_FIGURE_COLOUR if grey else theme.RESULT
        self.figures.setText(
            "<table cellspacing='6'>"
            f"<tr><td>Duration</td><td><b>{f.duration:.2f} s</b></td>"
            f"<td>Samples</td><td><b>{f.samples:,}</b></td></tr>"
            f"<tr><td>Time near extreme poses</td><td colspan='3'>"
            f"<b>{100 * f.share_near_extremes_before:.0f}%</b> → "
            f"<b style='color:{after}'>{share_after}</b></td></tr>"
            f"<tr><td>Peak speed</td><td colspan='3'>"
            f"<b>{f.peak_speed_before:,.0f}</b> → "
            f"<b style='color:{after}'>{peak_after}</b> {space}/s</td></tr>"
            f"<tr><td>Speed at hold edges</td><td colspan='3'>"
            f"<b>{hold_edge_text(f.hold_edge_speed_before)}</b> → "
            f"<b style='color:{after}'>{edge_after}</b>"
            f" of the moving speed</td></tr>"
            f"<tr><td>Speed spikes</td><td colspan='3'>"
            f"<b>{100 * f.speed_spikes_before:.1f}%</b> → "
            f"<b style='color:{after}'>{spikes_after}</b> of frames</td></tr>"
            f"{off_path}</table>"
        )

    # -- for tests and benchmarks --------------------------------------------------------------
    def curve_data(self) -> dict[str, tuple[FloatArray, FloatArray]]:
        """The plotted data by name: 'original i', 'retimed i' (coordinates, speed last), 'warp'."""
        out: dict[str, tuple[FloatArray, FloatArray]] = {}
        for i, (left, right) in enumerate(self._rows):
            out[f"original {i}"] = self._full.get(left, (np.zeros(0), np.zeros(0)))
            out[f"retimed {i}"] = self._full.get(right, (np.zeros(0), np.zeros(0)))
        out["warp"] = self._full.get(self.warp_curve, (np.zeros(0), np.zeros(0)))
        return out

    def playhead_positions(self) -> list[float]:
        return [line.value() for line in self._playheads]
