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

from holdframe.core.methods import METHODS, MethodSummary
from holdframe.core.metrics import timing_reference
from holdframe.scene.pipeline import compared_summary
from holdframe.sources.physics import COMMON, SCENES
from holdframe.ui import theme
from holdframe.ui.background import LatestJob
from holdframe.ui.document import Document
from holdframe.ui.panel import cache_axes, fast_curve, hold_edge_text, path_decimated
from holdframe.workers import run_in_worker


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
        # the given values belong to the given scene; another scene starts from its defaults
        self._values = dict(values or {})
        self._values_scene = scene
        self.scene_box.currentIndexChanged.connect(self._build)
        self.scene_box.setCurrentIndex(list(SCENES).index(scene) if scene in SCENES else 0)
        self._build()

    def _build(self) -> None:
        while self.form.rowCount():
            self.form.removeRow(0)
        self.spins = {}
        name = self.scene_box.currentData()
        spec = SCENES[name]
        values = self._values if name == self._values_scene else {}
        for p in spec.params + COMMON:
            spin = QDoubleSpinBox()
            spin.setRange(p.minimum, p.maximum)
            spin.setDecimals(2)
            spin.setSingleStep((p.maximum - p.minimum) / 100)
            spin.setValue(values.get(p.key, p.default))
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
    is open: shortly after the last change the methods run again off the GUI thread, one at a
    time, and each row and curve is updated as its method finishes (a newer change cancels the
    run in progress), so neither the editor nor this window waits for a capture to be compared.
    """

    def __init__(self, doc: Document, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.doc = doc
        self.setWindowTitle("Compare Methods — Holdframe")
        self.resize(900, 640)
        layout = QVBoxLayout(self)
        self.plot = pg.PlotWidget(background=theme.WHITE)
        self.plot.addLegend(offset=(10, 10))
        self.plot.showGrid(x=True, y=True, alpha=0.15)
        cache_axes(self.plot.getPlotItem())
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
        self.note.setStyleSheet(f"color: {theme.MUTED};")
        layout.addWidget(self.note)
        self.note.setText(
            "Each method runs with its settings from the panel. Time near extreme poses counts "
            "the share of time within 5 % of the path's size of a pose where the original "
            "starts, stops or turns. Speed at hold edges is the largest spacing of a frame "
            "(24 fps) next to a hold, as a share of the moving spacing; speed spikes are frames "
            "faster than twice the median speed of their ±0.25 s. Time runs backwards when a "
            "pose comes from an earlier original time than the pose before it (a retiming's "
            "warp; otherwise the nearest point of the original path)."
        )
        #: each method's latest result on the current motion: name → (result, figures)
        self.report: dict[str, MethodSummary] = {}  # by method name
        self._report_of = None  # the motion ``report`` was measured on
        self.job = LatestJob(self)
        self._curves: dict[str, pg.PlotDataItem] = {}
        self._original_curve: pg.PlotDataItem | None = None
        self._plot_key: tuple | None = None
        self._timer = QTimer(self)
        self._timer.setSingleShot(True)
        self._timer.setInterval(150)
        self._timer.timeout.connect(self.refresh)
        for signal in (doc.resultChanged, doc.motionChanged):
            signal.connect(self._schedule)

    @property
    def busy(self) -> bool:
        """Whether a comparison is waiting or running."""
        return self._timer.isActive() or self.job.busy

    def _schedule(self) -> None:
        if self.isVisible():
            self._timer.start()

    def showEvent(self, event) -> None:
        super().showEvent(event)
        self.refresh()

    def hideEvent(self, event) -> None:
        self._timer.stop()
        self.job.cancel()
        super().hideEvent(event)

    def refresh(self) -> None:
        """Show the original now and start comparing the methods in the background."""
        self._timer.stop()
        doc = self.doc
        traj = doc.original
        if traj is None:
            self.job.cancel()
            self.report = {}
            self.plot.clear()
            self._curves, self._original_curve, self._plot_key = {}, None, None
            self.table.clearContents()
            self.note.setText("No motion: draw, open or simulate one first.")
            return
        self._show_original(traj)
        for r, name in enumerate(METHODS, start=1):  # stale rows are marked until replaced
            item = self.table.item(r, 0)
            if item is None:
                self._set_row(r, name, [METHODS[name].label] + ["…"] * (len(FIGURE_COLUMNS) - 1))
            else:
                item.setToolTip("being measured again…")
        settings = {k: dict(v) for k, v in doc.settings.items()}
        if self._report_of is not traj:  # the results are copies: the motion is kept here
            self.report = {}
            self._report_of = traj
        reference = doc.reference
        columns = (0, 1) if self._path_like() else (self._column(),)
        track, chart_fps = doc.track, doc.chart_fps

        def run(report, cancelled):
            # in a worker process: comparing is Python work that would take the GIL from the
            # GUI thread for seconds on a capture (each method is one job; a newer change
            # cancels between methods); what comes back is only what is shown
            nonlocal reference
            if reference is None:
                reference = run_in_worker(timing_reference, traj)
            for name in METHODS:  # (the track's own method with its timing edits: as shown)
                report(
                    run_in_worker(
                        compared_summary,
                        track,
                        name,
                        columns,
                        settings.get(name),
                        reference,
                        chart_fps,
                    )
                )
                if cancelled():
                    return None
            return True

        def progress(summary: MethodSummary) -> None:
            self.report[summary.name] = summary
            self._show_method(summary)

        self.job.submit(run, on_progress=progress)

    def wait_until_done(self, msecs: int = 60_000) -> None:
        """Block until the comparison in progress has finished (tests, benchmarks)."""
        if self._timer.isActive():
            self.refresh()
        while self.job.busy:
            self.job.wait(msecs)
            QApplication.processEvents()

    # -- drawing -------------------------------------------------------------------------------
    def _column(self) -> int:
        traj = self.doc.original
        return self.doc.spec.value_column(traj)

    def _path_like(self) -> bool:
        return self.doc.spec.draws_path and self.doc.original.dim >= 2

    def _show_original(self, traj) -> None:
        doc = self.doc
        space = doc.units.get("space", "px")
        path_like = self._path_like()
        key = (path_like, doc.kind, space, id(traj))
        if key == self._plot_key:
            return
        self._plot_key = key
        self.plot.clear()
        self._curves = {}
        ref = doc.reference or timing_reference(traj)
        if path_like:
            self.plot.setLabel("left", f"y ({space})")
            self.plot.setLabel("bottom", f"x ({space})")
            self.plot.getViewBox().invertY(True)
            self.plot.setAspectLocked(True)
            self._original_curve = self.plot.plot(
                *path_decimated(traj.points[:, 0], traj.points[:, 1]),
                name="original path",
                pen=pg.mkPen(theme.PATH, width=4),
            )
        else:
            column = self._column()
            self.plot.getViewBox().invertY(False)
            self.plot.setAspectLocked(False)
            label = doc.spec.column_label(traj, column)
            self.plot.setLabel("left", label)
            self.plot.setLabel("bottom", "time (s)")
            self._original_curve = fast_curve(
                self.plot.plot(
                    traj.t,
                    traj.points[:, column],
                    name="original",
                    pen=pg.mkPen(theme.ORIGINAL, width=2),
                )
            )
        for name, spec in METHODS.items():
            curve = self.plot.plot(
                [], [], name=spec.label, pen=pg.mkPen(theme.method_colour(name), width=2)
            )
            # a path's x is not time: binning it by x would tear the path apart
            self._curves[name] = curve if path_like else fast_curve(curve)
        self._set_row(
            0,
            "original",
            [
                "Original motion",
                "0",
                f"{100 * ref.share_near_extremes:.0f}%",
                f"{ref.peak_speed:,.0f} {space}/s",
                hold_edge_text(ref.hold_edge_speed),
                f"{100 * ref.speed_spikes:.1f}%",
                "no",
            ],
        )

    def _show_method(self, summary: MethodSummary) -> None:
        name, f = summary.name, summary.figures
        space = self.doc.units.get("space", "px")
        columns = summary.columns
        if self._path_like() and 0 in columns and 1 in columns:
            # thousands of samples a pixel apart cost a 20,000-sample sketch ~15 ms a paint
            self._curves[name].setData(*path_decimated(columns[0], columns[1]))
        elif self._column() in columns:
            self._curves[name].setData(summary.t, columns[self._column()])
        r = list(METHODS).index(name) + 1
        self._set_row(
            r,
            name,
            [
                METHODS[name].label,
                f"{f.path_deviation:,.2f} {space}" if f.path_deviation > 1e-6 else "0",
                f"{100 * f.share_near_extremes_after:.0f}%",
                f"{f.peak_speed_after:,.0f} {space}/s",
                hold_edge_text(f.hold_edge_speed_after),
                f"{100 * f.speed_spikes_after:.1f}%",
                "yes" if f.runs_backwards else "no",
            ],
        )

    def _set_row(self, r: int, name: str, cells: list[str]) -> None:
        for c, text in enumerate(cells):
            item = QTableWidgetItem(text)
            if c:
                item.setTextAlignment(Qt.AlignmentFlag.AlignCenter)
            if name in METHODS and c == 0:
                item.setForeground(pg.mkColor(theme.method_colour(name)))
            self.table.setItem(r, c, item)

    def figures_table(self) -> list[list[str]]:
        """The table's text, row by row (for tests)."""
        return [
            [self.table.item(r, c).text() for c in range(self.table.columnCount())]
            for r in range(self.table.rowCount())
            if self.table.item(r, 0) is not None
        ]
