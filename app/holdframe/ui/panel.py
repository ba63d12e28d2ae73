"""The filter panel: the filter's controls, the original and retimed signals, and figures.

Plots (pyqtgraph), original on the left and retimed on the right on shared axes: each coordinate
against time and the speed, then the warp t'(t) against the identity. A playhead line in every
plot follows the player; clicking or dragging in a plot scrubs.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import Qt, Signal
from PySide6.QtWidgets import (
    QCheckBox,
    QDoubleSpinBox,
    QFormLayout,
    QGroupBox,
    QHBoxLayout,
    QLabel,
    QSlider,
    QSpinBox,
    QVBoxLayout,
    QWidget,
)

from holdframe.core.trajectory import Trajectory
from holdframe.ui.document import Document

ORIGINAL_PEN = {"color": "#2f7fd0", "width": 2}
RETIMED_PEN = {"color": "#e8641b", "width": 2}
IDENTITY_PEN = {"color": "#9aa3ad", "width": 1.5, "style": Qt.PenStyle.DashLine}
PLAYHEAD_PEN = {"color": "#2b2b2b", "width": 1.5}


class SliderSpin(QWidget):
    """A slider and a spin box showing one value, in ``unit``; emits ``valueChanged`` live."""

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
    ) -> None:
        super().__init__(parent)
        self._scale = 10**decimals
        self.slider = QSlider(Qt.Orientation.Horizontal)
        self.slider.setRange(round(minimum * self._scale), round(maximum * self._scale))
        self.slider.setSingleStep(max(1, round(step * self._scale)))
        self.slider.setPageStep(max(1, round(step * self._scale * 10)))
        self.spin = QDoubleSpinBox()
        self.spin.setRange(minimum, maximum)
        self.spin.setDecimals(decimals)
        self.spin.setSingleStep(step)
        self.spin.setSuffix(f" {unit}" if unit else "")
        self.spin.setKeyboardTracking(False)
        self.spin.setMinimumWidth(96)
        layout = QHBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.addWidget(self.slider, 1)
        layout.addWidget(self.spin)
        self.slider.valueChanged.connect(self._from_slider)
        self.spin.valueChanged.connect(self._from_spin)
        self.slider.sliderReleased.connect(self.editFinished)
        self.spin.editingFinished.connect(self.editFinished)

    def value(self) -> float:
        return self.spin.value()

    def set_value(self, value: float) -> None:
        """Show ``value`` without emitting ``valueChanged``."""
        for w in (self.slider, self.spin):
            w.blockSignals(True)
        self.spin.setValue(value)
        self.slider.setValue(round(value * self._scale))
        for w in (self.slider, self.spin):
            w.blockSignals(False)

    def setEnabled(self, enabled: bool) -> None:
        self.slider.setEnabled(enabled)
        self.spin.setEnabled(enabled)

    def _from_slider(self, raw: int) -> None:
        value = raw / self._scale
        self.spin.blockSignals(True)
        self.spin.setValue(value)
        self.spin.blockSignals(False)
        self.valueChanged.emit(value)

    def _from_spin(self, value: float) -> None:
        self.slider.blockSignals(True)
        self.slider.setValue(round(value * self._scale))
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


def coordinate_names(traj: Trajectory, units: dict[str, str]) -> list[str]:
    """Axis labels of the coordinates to plot (at most three)."""
    space = units.get("space", "px")
    if traj.dim == 2:
        return [f"x ({space})", f"y ({space})"]
    if traj.dim == 3 and units.get("pose") == "rigid-2d":
        return [f"x ({space})", f"y ({space})", f"angle·L ({space})"]
    return [f"coordinate {i + 1}" for i in range(min(traj.dim, 2))]


class FilterPanel(QWidget):
    """Controls, plots and figures of the animation bilateral filter for one document."""

    def __init__(self, doc: Document, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.doc = doc
        layout = QVBoxLayout(self)
        layout.setContentsMargins(6, 6, 6, 6)
        layout.addWidget(self._build_controls())
        self.plots = pg.GraphicsLayoutWidget()
        self.plots.setBackground("w")
        self.plots.setMinimumHeight(360)
        layout.addWidget(self.plots, 1)
        self.figures = QLabel()
        self.figures.setTextFormat(Qt.TextFormat.RichText)
        self.figures.setTextInteractionFlags(Qt.TextInteractionFlag.TextSelectableByMouse)
        layout.addWidget(self.figures)
        self._rows: list[tuple[pg.PlotDataItem, pg.PlotDataItem]] = []
        self._playheads: list[pg.InfiniteLine] = []
        self._layout_key: tuple | None = None
        doc.paramsChanged.connect(self._show_params)
        doc.resultChanged.connect(self.refresh)
        doc.playheadChanged.connect(self._move_playhead)
        self._show_params()
        self.refresh()

    # -- controls ------------------------------------------------------------------------------
    def _build_controls(self) -> QWidget:
        box = QGroupBox("Animation bilateral filter")
        form = QFormLayout(box)
        form.setFieldGrowthPolicy(QFormLayout.FieldGrowthPolicy.AllNonFixedFieldsGrow)
        self.sigma_s = SliderSpin(10, 1500, 5, 0, "ms")
        self.sigma_s.setToolTip("σs: how far in time a hold reaches")
        form.addRow("Hold reach σs", self.sigma_s)
        self.sigma_v = SliderSpin(0.5, 1000, 0.5, 1, "px")
        self.sigma_v.setToolTip("σv: how close two poses must be to count as the same pose")
        self.sigma_v_auto = QCheckBox("auto")
        self.sigma_v_auto.setToolTip("σv = 0.5 · median speed · σs")
        row = QHBoxLayout()
        row.setContentsMargins(0, 0, 0, 0)
        row.addWidget(self.sigma_v, 1)
        row.addWidget(self.sigma_v_auto)
        holder = QWidget()
        holder.setLayout(row)
        form.addRow("Same pose σv", holder)
        self.passes = QSpinBox()
        self.passes.setRange(1, 10)
        self.passes.setToolTip("apply the filter again for a stronger effect")
        form.addRow("Passes", self.passes)
        self.strength = SliderSpin(0, 2, 0.05, 2, "")
        self.strength.setToolTip("0 leaves the timing alone, 1 is the full filter, 2 exaggerates")
        form.addRow("Strength", self.strength)
        self.sigma_s.valueChanged.connect(lambda ms: self.doc.set_params("σs", sigma_s=ms / 1000.0))
        self.sigma_v.valueChanged.connect(lambda px: self.doc.set_params("σv", sigma_v=px))
        for control in (self.sigma_s, self.sigma_v, self.strength):
            control.editFinished.connect(self.doc.seal_edits)
        self.sigma_v_auto.toggled.connect(self._auto_toggled)
        self.passes.valueChanged.connect(lambda n: self.doc.set_params("passes", passes=n))
        self.strength.valueChanged.connect(
            lambda a: self.doc.set_params("strength", strength=float(a))
        )
        return box

    def _auto_toggled(self, auto: bool) -> None:
        if auto:
            self.doc.set_params("σv", sigma_v=None)
        else:
            self.doc.set_params("σv", sigma_v=max(self.sigma_v.value(), 0.5))

    def _show_params(self) -> None:
        p = self.doc.params
        self.sigma_s.set_value(p.sigma_s * 1000.0)
        self.passes.blockSignals(True)
        self.passes.setValue(p.passes)
        self.passes.blockSignals(False)
        self.strength.set_value(p.strength)
        auto = p.sigma_v is None
        self.sigma_v_auto.blockSignals(True)
        self.sigma_v_auto.setChecked(auto)
        self.sigma_v_auto.blockSignals(False)
        self.sigma_v.setEnabled(not auto)
        if not auto:
            self.sigma_v.set_value(p.sigma_v)

    # -- plots ---------------------------------------------------------------------------------
    def _build_plots(self, names: list[str]) -> None:
        self.plots.clear()
        self._rows = []
        self._row_plots: list[pg.PlotItem] = []
        self._playheads = []
        first: pg.PlotItem | None = None
        labels = [*names, "speed (px/s)" if self.doc.units.get("space", "px") == "px" else "speed"]
        for row, label in enumerate(labels):
            pair = []
            left_plot = None
            for col, (title, pen) in enumerate(
                (("Original", ORIGINAL_PEN), ("Retimed", RETIMED_PEN))
            ):
                plot = self.plots.addPlot(
                    row=row, col=col, viewBox=ScrubViewBox(self.doc.set_playhead)
                )
                plot.showGrid(x=True, y=True, alpha=0.15)
                if row == 0:
                    plot.setTitle(title, color="#2f7fd0" if col == 0 else "#e8641b")
                if col == 0:
                    plot.setLabel("left", label)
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
                is_speed = row == len(labels) - 1
                curve = plot.plot(pen=pg.mkPen(**pen), stepMode="center" if is_speed else None)
                if not is_speed:  # peak downsampling keeps a long sketch cheap to redraw
                    curve.setDownsampling(auto=True, method="peak")
                curve.setSkipFiniteCheck(True)
                pair.append(curve)
                self._add_playhead(plot)
            self._rows.append((pair[0], pair[1]))
        warp = self.plots.addPlot(
            row=len(labels), col=0, colspan=2, viewBox=ScrubViewBox(self.doc.set_playhead)
        )
        warp.setLabel("left", "source t' (s)")
        warp.setLabel("bottom", "time t (s)")
        warp.showGrid(x=True, y=True, alpha=0.15)
        # not x-linked: pyqtgraph links by pixel scale, and this plot is twice as wide
        warp.setTitle(
            "warp t'(t): <span style='color:#e8641b'>retimed</span> vs "
            "<span style='color:#9aa3ad'>identity (dashed)</span>; flat = hold",
            size="9pt",
        )
        self.identity_curve = warp.plot(pen=pg.mkPen(**IDENTITY_PEN))
        self.warp_curve = warp.plot(pen=pg.mkPen(**RETIMED_PEN))
        self._add_playhead(warp)
        self.warp_plot = warp

    def _add_playhead(self, plot: pg.PlotItem) -> None:
        line = pg.InfiniteLine(angle=90, movable=True, pen=pg.mkPen(**PLAYHEAD_PEN))
        line.sigDragged.connect(lambda ln: self.doc.set_playhead(ln.value()))
        plot.addItem(line, ignoreBounds=True)
        self._playheads.append(line)

    def refresh(self) -> None:
        """Redraw every curve and figure from the document's current result."""
        doc = self.doc
        traj, result = doc.original, doc.result
        if traj is None or result is None:
            self.plots.clear()
            self._layout_key = None
            self.figures.setText("<i>No motion yet: draw one on the canvas.</i>")
            return
        names = coordinate_names(traj, doc.units)
        key = (tuple(names), doc.units.get("space"))
        if key != self._layout_key:
            self._build_plots(names)
            self._layout_key = key
        retimed = result.retimed
        for i, (left, right) in enumerate(self._rows[:-1]):
            left.setData(traj.t, traj.points[:, i])
            right.setData(retimed.t, retimed.points[:, i])
        speed_left, speed_right = self._rows[-1]
        # speed is constant along each segment between samples: drawn as steps
        speed_left.setData(traj.t, traj.segment_speeds())
        speed_right.setData(retimed.t, retimed.segment_speeds())
        self.identity_curve.setData([traj.start, traj.end], [traj.start, traj.end])
        self.warp_curve.setData(result.grid_t, result.grid_warp)
        self._fit_ranges(traj.start, traj.end)
        self._move_playhead(doc.playhead)
        if doc.params.sigma_v is None:
            self.sigma_v.set_value(result.params.sigma_v)
        self._show_figures()

    def _fit_ranges(self, start: float, end: float) -> None:
        """Time axis over the motion; each row's value axis over both of its curves."""
        self._row_plots[0].setXRange(start, end, padding=0.02)
        for plot, (left, right) in zip(self._row_plots, self._rows, strict=True):
            values = [c.getOriginalDataset()[1] for c in (left, right)]
            lo = min(float(np.min(v)) for v in values if v is not None and len(v))
            hi = max(float(np.max(v)) for v in values if v is not None and len(v))
            if hi - lo < 1e-9:
                lo, hi = lo - 1.0, hi + 1.0
            plot.setYRange(lo, hi, padding=0.08)
        self.warp_plot.setRange(xRange=(start, end), yRange=(start, end), padding=0.02)

    def _move_playhead(self, seconds: float) -> None:
        for line in self._playheads:
            line.blockSignals(True)
            line.setValue(seconds)
            line.blockSignals(False)

    def _show_figures(self) -> None:
        f = self.doc.figures
        if f is None:
            return
        space = self.doc.units.get("space", "px")
        self.figures.setText(
            "<table cellspacing='6'>"
            f"<tr><td>Duration</td><td><b>{f.duration:.2f} s</b></td>"
            f"<td>Samples</td><td><b>{f.samples:,}</b></td></tr>"
            f"<tr><td>Time near extreme poses</td><td colspan='3'>"
            f"<b>{100 * f.share_near_extremes_before:.0f}%</b> → "
            f"<b style='color:#e8641b'>{100 * f.share_near_extremes_after:.0f}%</b></td></tr>"
            f"<tr><td>Peak speed</td><td colspan='3'>"
            f"<b>{f.peak_speed_before:,.0f}</b> → "
            f"<b style='color:#e8641b'>{f.peak_speed_after:,.0f}</b> {space}/s</td></tr>"
            "</table>"
        )

    # -- for tests and benchmarks --------------------------------------------------------------
    def curve_data(self) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """The plotted data by name: 'original i', 'retimed i' (coordinates, speed last), 'warp'."""
        out: dict[str, tuple[np.ndarray, np.ndarray]] = {}
        for i, (left, right) in enumerate(self._rows):
            out[f"original {i}"] = left.getOriginalDataset()
            out[f"retimed {i}"] = right.getOriginalDataset()
        out["warp"] = self.warp_curve.getOriginalDataset()
        return out

    def playhead_positions(self) -> list[float]:
        return [line.value() for line in self._playheads]
