"""Dialogs and windows beside the main window: simulate a scene, compare the methods."""

from __future__ import annotations

import pyqtgraph as pg
from PySide6.QtCore import Qt, QTimer
from PySide6.QtWidgets import (
    QApplication,
    QComboBox,
    QDialog,
    QDialogButtonBox,
    QDoubleSpinBox,
    QFormLayout,
    QHeaderView,
    QLabel,
    QTableWidget,
    QTableWidgetItem,
    QVBoxLayout,
    QWidget,
)

from holdframe.core.methods import METHODS, compare
from holdframe.sources.physics import COMMON, SCENES
from holdframe.ui.document import Document
from holdframe.ui.panel import hold_edge_text

METHOD_COLOURS = {
    "animation-bilateral": "#e8641b",
    "image-bilateral": "#8e44ad",
    "keyframe-ease": "#27ae60",
    "cartoon": "#c0392b",
}


class SimulateDialog(QDialog):
    """Pick a physics scene and its parameters (throw speed, bounciness, …)."""

    def __init__(
        self,
        parent: QWidget | None = None,
        scene: str = "bounce",
        values: dict[str, float] | None = None,
    ) -> None:
        super().__init__(parent)
        self.setWindowTitle("Simulate a Rigid Body")
        self.setMinimumWidth(380)
        layout = QVBoxLayout(self)
        self.scene_box = QComboBox()
        for name, spec in SCENES.items():
            self.scene_box.addItem(f"{name} — {spec.description}", name)
        layout.addWidget(self.scene_box)
        self.form_holder = QWidget()
        self.form = QFormLayout(self.form_holder)
        layout.addWidget(self.form_holder)
        buttons = QDialogButtonBox(
            QDialogButtonBox.StandardButton.Ok | QDialogButtonBox.StandardButton.Cancel
        )
        buttons.button(QDialogButtonBox.StandardButton.Ok).setText("Simulate")
        buttons.accepted.connect(self.accept)
        buttons.rejected.connect(self.reject)
        layout.addWidget(buttons)
        self.spins: dict[str, QDoubleSpinBox] = {}
        self._values = dict(values or {})
        self.scene_box.currentIndexChanged.connect(self._build)
        self.scene_box.setCurrentIndex(list(SCENES).index(scene) if scene in SCENES else 0)
        self._build()

    def _build(self) -> None:
        while self.form.rowCount():
            self.form.removeRow(0)
        self.spins = {}
        spec = SCENES[self.scene_box.currentData()]
        for p in spec.params + COMMON:
            spin = QDoubleSpinBox()
            spin.setRange(p.minimum, p.maximum)
            spin.setDecimals(2)
            spin.setSingleStep((p.maximum - p.minimum) / 100)
            spin.setValue(self._values.get(p.key, p.default))
            if p.unit:
                spin.setSuffix(f" {p.unit}")
            self.spins[p.key] = spin
            self.form.addRow(p.label, spin)

    def scene(self) -> str:
        return self.scene_box.currentData()

    def values(self) -> dict[str, float]:
        return {key: spin.value() for key, spin in self.spins.items()}


FIGURE_COLUMNS = (
    ("Method", None),
    ("Largest distance\nfrom the path", "path_deviation"),
    ("Time near\nextremes", "share_near_extremes_after"),
    ("Peak speed", "peak_speed_after"),
    ("Speed at\nhold edges", "hold_edge_speed_after"),
    ("Speed\nspikes", "speed_spikes_after"),
    ("Time runs\nbackwards", "runs_backwards"),
)


class CompareWindow(QDialog):
    """Every method's result on the document's motion, with figures measured the same way.

    Each method runs with its settings from the panel. The window follows the document while it
    is open (recomputed shortly after the last change, so dragging a control stays smooth).
    """

    def __init__(self, doc: Document, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.doc = doc
        self.setWindowTitle("Compare Methods — Holdframe")
        self.resize(900, 640)
        layout = QVBoxLayout(self)
        self.plot = pg.PlotWidget(background="w")
        self.plot.addLegend(offset=(10, 10))
        self.plot.showGrid(x=True, y=True, alpha=0.15)
        layout.addWidget(self.plot, 1)
        self.table = QTableWidget(len(METHODS) + 1, len(FIGURE_COLUMNS))
        self.table.setHorizontalHeaderLabels([c for c, _ in FIGURE_COLUMNS])
        self.table.verticalHeader().setVisible(False)
        self.table.horizontalHeader().setSectionResizeMode(QHeaderView.ResizeMode.Stretch)
        self.table.setEditTriggers(QTableWidget.EditTrigger.NoEditTriggers)
        self.table.setMinimumHeight(190)
        layout.addWidget(self.table)
        self.note = QLabel()
        self.note.setWordWrap(True)
        self.note.setStyleSheet("color: #6b7178;")
        layout.addWidget(self.note)
        self.report: dict = {}
        self._timer = QTimer(self)
        self._timer.setSingleShot(True)
        self._timer.setInterval(150)
        self._timer.timeout.connect(self.refresh)
        for signal in (doc.resultChanged, doc.motionChanged):
            signal.connect(self._schedule)

    def _schedule(self) -> None:
        if self.isVisible():
            self._timer.start()

    def showEvent(self, event) -> None:
        super().showEvent(event)
        self.refresh()

    def refresh(self) -> None:
        doc = self.doc
        self.plot.clear()
        if doc.original is None:
            self.report = {}
            self.table.clearContents()
            self.note.setText("No motion: draw, open or simulate one first.")
            return
        traj = doc.original
        QApplication.setOverrideCursor(Qt.CursorShape.WaitCursor)
        try:
            self.report = compare(traj, doc.settings)
        finally:
            QApplication.restoreOverrideCursor()
        ref = next(iter(self.report.values()))[1]
        space = doc.units.get("space", "px")
        path_like = doc.kind != "mocap" and traj.dim >= 2
        if path_like:
            self.plot.setLabel("left", f"y ({space})")
            self.plot.setLabel("bottom", f"x ({space})")
            self.plot.getViewBox().invertY(True)
            self.plot.setAspectLocked(True)
            self.plot.plot(
                traj.points[:, 0],
                traj.points[:, 1],
                name="original path",
                pen=pg.mkPen("#9aa3ad", width=4),
            )
        else:
            column = traj.dim - 2 if doc.kind == "mocap" else 0
            self.plot.getViewBox().invertY(False)
            self.plot.setAspectLocked(False)
            self.plot.setLabel("left", "root height" if doc.kind == "mocap" else "value")
            self.plot.setLabel("bottom", "time (s)")
            self.plot.plot(
                traj.t, traj.points[:, column], name="original", pen=pg.mkPen("#2f7fd0", width=2)
            )
        rows = [("original", None, ref)]
        for name, (result, figures) in self.report.items():
            pen = pg.mkPen(METHOD_COLOURS[name], width=2)
            label = METHODS[name].label
            if path_like:
                self.plot.plot(
                    result.motion.points[:, 0], result.motion.points[:, 1], name=label, pen=pen
                )
            else:
                self.plot.plot(
                    result.motion.t, result.motion.points[:, column], name=label, pen=pen
                )
            rows.append((name, result, figures))
        for r, (name, _, f) in enumerate(rows):
            if name == "original":
                cells = [
                    "Original motion",
                    "0",
                    f"{100 * f.share_near_extremes_before:.0f}%",
                    f"{f.peak_speed_before:,.0f} {space}/s",
                    hold_edge_text(f.hold_edge_speed_before),
                    f"{100 * f.speed_spikes_before:.1f}%",
                    "no",
                ]
            else:
                cells = [
                    METHODS[name].label,
                    f"{f.path_deviation:,.2f} {space}" if f.path_deviation > 1e-6 else "0",
                    f"{100 * f.share_near_extremes_after:.0f}%",
                    f"{f.peak_speed_after:,.0f} {space}/s",
                    hold_edge_text(f.hold_edge_speed_after),
                    f"{100 * f.speed_spikes_after:.1f}%",
                    "yes" if f.runs_backwards else "no",
                ]
            for c, text in enumerate(cells):
                item = QTableWidgetItem(text)
                if c:
                    item.setTextAlignment(Qt.AlignmentFlag.AlignCenter)
                if name in METHOD_COLOURS and c == 0:
                    item.setForeground(pg.mkColor(METHOD_COLOURS[name]))
                self.table.setItem(r, c, item)
        self.note.setText(
            "Each method runs with its settings from the panel. Time near extreme poses counts "
            "the share of time within 5 % of the path's size of a pose where the original "
            "starts, stops or turns. Speed at hold edges is the largest spacing of a frame "
            "(24 fps) next to a hold, as a share of the moving spacing; speed spikes are frames "
            "faster than twice the median speed of their ±0.25 s. Time runs backwards when a "
            "pose comes from an earlier original time than the pose before it (a retiming's "
            "warp; otherwise the nearest point of the original path)."
        )

    def figures_table(self) -> list[list[str]]:
        """The table's text, row by row (for tests)."""
        return [
            [self.table.item(r, c).text() for c in range(self.table.columnCount())]
            for r in range(self.table.rowCount())
            if self.table.item(r, 0) is not None
        ]
