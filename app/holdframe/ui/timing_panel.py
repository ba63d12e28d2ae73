"""The Timing inspector: chart rate, the selected hold's weight and length, Insert Hold, pins,
playback stepping and onion skin. Every edit goes to the document (undoable); it only shows."""

from __future__ import annotations

from PySide6.QtCore import QSignalBlocker, QSize, Qt, Signal
from PySide6.QtGui import QResizeEvent
from PySide6.QtWidgets import (
    QCheckBox,
    QComboBox,
    QDoubleSpinBox,
    QGroupBox,
    QHBoxLayout,
    QLabel,
    QLayout,
    QLineEdit,
    QPushButton,
    QSizePolicy,
    QSpinBox,
    QVBoxLayout,
    QWidget,
)

from holdframe.core.errors import HoldframeError
from holdframe.core.timing import (
    CHART_RATES,
    MAX_HOLD_WEIGHT,
    MAX_INSERTED_FRAMES,
    MIN_HOLD_WEIGHT,
    TimingEdits,
    rests,
)
from holdframe.sources.keyframes import hold_frames, hold_seconds
from holdframe.ui.canvas import MotionCanvas
from holdframe.ui.document import Document
from holdframe.ui.key_strip import KeyStrip
from holdframe.ui.number_boxes import wire_number_boxes
from holdframe.ui.panel import shows
from holdframe.ui.player import Player

#: Playback choices: (label, frames each drawing is held; 0 = continuous).
STEPPING = (
    ("Play continuously", 0),
    ("Play on ones", 1),
    ("Play on twos", 2),
    ("Play on threes", 3),
)


#: How the groups are laid out under the canvas, widest first: the first whose rows fit the
#: width is used (two rows in a wide window, three at 1024 px, one group a row at the least).
ARRANGEMENTS: tuple[tuple[tuple[str, ...], ...], ...] = (
    (("chart", "frames", "onion"), ("hold", "insert")),
    (("chart", "frames"), ("onion", "insert"), ("hold",)),
    (("chart",), ("frames",), ("onion",), ("insert",), ("hold",)),
)
#: The longest text the hold's Length shows: its field is made wide enough for it.
LONGEST_LENGTH_TEXT = "10000 frames = 9999.99 s (inserted)"


def length_text(frames: int, fps: float, inserted: bool, weight: float = 1.0) -> str:
    """A hold's length as the Hold row shows it: its frames and the time they are on screen
    (``frames`` / ``fps`` seconds: 12 frames at 24 fps are half a second), or that the result
    passes the extreme without resting (at its ``weight``: what brings a hold back)."""
    if not rests(frames) and not inserted:  # a hollow diamond (one frame holds nothing)
        if weight < 1.0:  # a hold weighted away
            return f"no rest at weight {weight:g}: raise it to hold"
        return "no rest: a weight above 1 holds it"
    text = f"{frames} frame{'s' if frames != 1 else ''} = {frames / fps:.2f} s"
    return f"{text} (inserted)" if inserted else text


class _Row(QHBoxLayout):
    """A group's controls on one line: ``addRow(label, widget)`` puts a label before it."""

    def __init__(self, parent: QWidget) -> None:
        super().__init__(parent)
        self.setContentsMargins(6, 2, 6, 2)

    def addRow(self, label, widget: QWidget | None = None) -> None:
        if widget is None:
            self.addWidget(label)
            return
        if label:
            self.addWidget(QLabel(label))
        self.addWidget(widget)


class TimingPanel(QWidget):
    """Direct timing controls for one document, its canvas and its player.

    Signals:
        entered: Enter was pressed in one of its number boxes (the value is taken); the window
            gives the keyboard back to the player then, as for the filter panel's.
    """

    entered = Signal()

    def __init__(
        self, doc: Document, canvas: MotionCanvas, player: Player, parent: QWidget | None = None
    ) -> None:
        super().__init__(parent)
        self.doc, self.canvas, self.player = doc, canvas, player
        layout = QVBoxLayout(self)  # compact groups under the canvas, in rows that fit
        layout.setContentsMargins(4, 0, 4, 2)
        layout.setSpacing(4)
        # the rows follow the width (`_arrange`): the least width is one group's, not a row's
        layout.setSizeConstraint(QLayout.SizeConstraint.SetNoConstraint)
        self._rows_box = QVBoxLayout()
        self._rows_box.setSpacing(4)
        layout.addLayout(self._rows_box)

        chart = QGroupBox("Chart")
        form = _Row(chart)
        self.chart_rate = QComboBox()
        for fps in CHART_RATES:
            self.chart_rate.addItem(f"{fps:g} fps", fps)
        self.chart_rate.setToolTip(
            "Frames per second of ticks, onion skin, stepping and export; inserted holds last "
            "their frames at this rate"
        )
        self.chart_rate.activated.connect(lambda i: doc.set_chart_fps(self.chart_rate.itemData(i)))
        form.addRow("", self.chart_rate)
        self.stepping = QComboBox()
        for label, frames in STEPPING:
            self.stepping.addItem(label, frames)
        self.stepping.setToolTip(
            "Continuously at the screen's rate, or stepped: a new drawing every 1, 2 or 3 "
            "frames of the chart rate"
        )
        self.stepping.currentIndexChanged.connect(
            lambda i: player.set_stepping(self.stepping.itemData(i))
        )
        form.addRow("", self.stepping)
        form.addStretch(1)  # a group wider than its controls keeps them together
        self.chart_group = chart

        hold = QGroupBox("Hold")
        form = _Row(hold)
        self.hold_box = QComboBox()
        # as wide as its longest item ("at 12.34 s (×18)") whenever the items change
        self.hold_box.setSizeAdjustPolicy(QComboBox.SizeAdjustPolicy.AdjustToContents)
        self.hold_box.setSizePolicy(QSizePolicy.Policy.Minimum, QSizePolicy.Policy.Fixed)
        #: the hold box's items as (text, original time of the hold's pose, s), as last shown
        self._shown_items: list[tuple[str, float]] = []
        self.hold_box.setToolTip("The holds of the result; click a marker on the canvas to pick")
        self.hold_box.currentIndexChanged.connect(self._hold_picked)
        form.addRow("Hold", self.hold_box)
        self.weight = QDoubleSpinBox()
        self.weight.setRange(MIN_HOLD_WEIGHT, MAX_HOLD_WEIGHT)
        self.weight.setSingleStep(0.1)
        self.weight.setDecimals(2)
        self.weight.setKeyboardTracking(False)
        self.weight.setToolTip("0 = no hold, 1 = as the filter makes it, 3 = exaggerated")
        self.weight.valueChanged.connect(self._weight_changed)
        self.weight.editingFinished.connect(doc.seal_edits)
        form.addRow("Weight", self.weight)
        # a read-only line, not a label: a label's size follows its text, and a new length on
        # every σs step re-laid out the whole main window
        self.length = QLineEdit()
        self.length.setReadOnly(True)
        self.length.setFrame(False)
        self.length.setFocusPolicy(Qt.FocusPolicy.NoFocus)
        self.length.setStyleSheet("QLineEdit { background: transparent; }")
        self.length.setToolTip(
            "How many chart frames the result shows the held pose, and for how long"
        )
        widest = self.length.fontMetrics().horizontalAdvance(LONGEST_LENGTH_TEXT)
        self.length.setMinimumWidth(widest + 8)
        form.addRow("Length", self.length)
        self.hold_group = hold

        insert = QGroupBox("New hold")
        form = _Row(insert)
        self.insert_frames = QSpinBox()
        self.insert_frames.setRange(1, MAX_INSERTED_FRAMES)
        self.insert_frames.setValue(12)
        self.insert_frames.setSuffix(" frames")
        self.insert_button = QPushButton("Insert Hold…")
        self.insert_button.setToolTip("Then click the point of the path to hold")
        self.insert_button.setCheckable(True)
        self.insert_button.clicked.connect(self._insert_clicked)
        canvas.insertPickChanged.connect(self.insert_button.setChecked)
        form.addRow("", self.insert_frames)
        form.addRow("", self.insert_button)
        form.addStretch(1)
        self.insert_group = insert

        pins = QGroupBox("Frames")
        form = _Row(pins)
        self.pins_label = QLabel()
        form.addRow("", self.pins_label)
        buttons = QWidget()
        h = QHBoxLayout(buttons)
        h.setContentsMargins(0, 0, 0, 0)
        self.clear_pins = QPushButton("Clear Pins")
        self.clear_pins.clicked.connect(self._clear_pins)
        self.reset = QPushButton("Reset Timing")
        self.reset.setToolTip("Drop every hold weight, inserted hold and pin")
        self.reset.clicked.connect(doc.clear_timing)
        h.addWidget(self.clear_pins)
        h.addWidget(self.reset)
        form.addRow(buttons)
        form.addStretch(1)  # a group wider than its controls keeps them together
        self.pins_group = pins

        onion = QGroupBox("Onion skin")
        form = _Row(onion)
        self.onion = QCheckBox("Show")
        self.onion.toggled.connect(self._onion_changed)
        form.addRow(self.onion)
        self.onion_every = QSpinBox()
        self.onion_every.setRange(1, 24)
        self.onion_every.setValue(canvas.onion_every)
        self.onion_every.setPrefix("every ")
        self.onion_every.setSuffix(" fr")
        self.onion_every.valueChanged.connect(self._onion_changed)
        form.addRow("", self.onion_every)
        self.onion_count = QSpinBox()
        self.onion_count.setRange(1, 12)
        self.onion_count.setValue(canvas.onion_count)
        self.onion_count.setSuffix(" ghosts")
        self.onion_count.valueChanged.connect(self._onion_changed)
        form.addRow("", self.onion_count)
        form.addStretch(1)  # a group wider than its controls keeps them together
        self.onion_group = onion

        keys = QGroupBox("Keyframe timing")
        form = _Row(keys)
        self.key_index = QSpinBox()
        self.key_index.setPrefix("key ")
        self.key_index.setMinimum(1)
        self.key_index.valueChanged.connect(self._key_picked)
        form.addRow("", self.key_index)
        self.key_time = QDoubleSpinBox()
        self.key_time.setRange(0.0, 3600.0)
        self.key_time.setDecimals(3)
        self.key_time.setSingleStep(1 / 24)
        self.key_time.setSuffix(" s")
        self.key_time.setKeyboardTracking(False)
        self.key_time.valueChanged.connect(lambda v: self._set_key(time=v))
        self.key_time.editingFinished.connect(doc.seal_edits)
        form.addRow("at", self.key_time)
        self.key_hold = QSpinBox()
        self.key_hold.setRange(0, MAX_INSERTED_FRAMES)
        self.key_hold.setSuffix(" frames")
        self.key_hold.setToolTip("Hold this key for this many chart frames (0: no hold)")
        self.key_hold.setKeyboardTracking(False)
        self.key_hold.valueChanged.connect(
            lambda n: self._set_key(hold=hold_seconds(n, doc.chart_fps))
        )
        self.key_hold.editingFinished.connect(doc.seal_edits)
        form.addRow("hold", self.key_hold)
        self.key_strip = KeyStrip(doc)
        self.key_strip.keySelected.connect(lambda i: self.key_index.setValue(i + 1))
        # one key is picked, whether on the canvas, on the strip or in the box
        canvas.keySelected.connect(lambda i: self.key_index.setValue(i + 1))
        form.addWidget(self.key_strip, 1)
        self.keys_box = keys
        layout.addWidget(keys)
        #: the groups' rows as last arranged (`_arrange`)
        self._arrangement: list[list[QGroupBox]] = []
        self._arrange(10**6)

        doc.motionChanged.connect(self._show_keys)
        # shown as Keyframe mode starts, not at the first key: the canvas is re-fitted to the
        # room left before a key is placed, so no key moves from under its click
        canvas.keyframeModeChanged.connect(self._show_keys)
        doc.resultChanged.connect(self.refresh)
        doc.timingChanged.connect(self.refresh)
        doc.sceneChanged.connect(self.refresh)  # (a track locked or unlocked)
        canvas.holdSelected.connect(self.select_hold)
        wire_number_boxes(self, self.entered.emit)
        self.refresh()
        self._show_keys()

    # -- layout --------------------------------------------------------------------------------
    def groups(self) -> dict[str, QGroupBox]:
        """The groups `ARRANGEMENTS` names (the keyframe timing, when shown, is under them)."""
        return {
            "chart": self.chart_group,
            "frames": self.pins_group,
            "onion": self.onion_group,
            "hold": self.hold_group,
            "insert": self.insert_group,
        }

    def _row_width(self, row: tuple[str, ...]) -> int:
        """The least width (px) of one row of groups."""
        groups = self.groups()
        widths = [groups[name].minimumSizeHint().width() for name in row]
        return sum(widths) + self._rows_box.spacing() * (len(row) - 1)

    def _arrange(self, width: int) -> None:
        """Lay the groups out in the first of `ARRANGEMENTS` whose rows all fit ``width`` px."""
        margins = self.layout().contentsMargins()
        room = width - margins.left() - margins.right()
        chosen = next(
            (a for a in ARRANGEMENTS if all(self._row_width(row) <= room for row in a)),
            ARRANGEMENTS[-1],
        )
        groups = self.groups()
        rows = [[groups[name] for name in row] for row in chosen]
        if rows == self._arrangement:
            return
        spacing = self._rows_box.spacing()
        self._arrangement = rows
        while self._rows_box.count():
            row = self._rows_box.takeAt(0).layout()
            while row is not None and row.count():
                row.takeAt(0)
        for groups in rows:
            row = QHBoxLayout()
            row.setSpacing(spacing)
            for group in groups:
                row.addWidget(group, 1)
            self._rows_box.addLayout(row)

    def minimumSizeHint(self) -> QSize:
        hint = super().minimumSizeHint()
        margins = self.layout().contentsMargins()
        widest = max(self._row_width(row) for row in ARRANGEMENTS[-1])
        return QSize(widest + margins.left() + margins.right(), hint.height())

    def resizeEvent(self, event: QResizeEvent) -> None:
        self._arrange(event.size().width())
        super().resizeEvent(event)

    # -- showing -------------------------------------------------------------------------------
    def refresh(self) -> None:
        doc = self.doc
        # holds and pins edit a retiming of a track that is not locked; the chart and the
        # onion skin work for every method (and a locked track)
        has_motion = doc.original is not None
        for box in (self.hold_group, self.pins_group, self.insert_group):
            box.setEnabled(has_motion and doc.retimes and doc.editable)
        for box in (self.chart_group, self.onion_group):
            box.setEnabled(has_motion)
        self.keys_box.setEnabled(doc.editable or doc.track is None)
        index = self.chart_rate.findData(doc.chart_fps)
        if index < 0:  # a file's own rate
            self.chart_rate.addItem(f"{doc.chart_fps:g} fps", doc.chart_fps)
            index = self.chart_rate.count() - 1
        self.chart_rate.blockSignals(True)
        self.chart_rate.setCurrentIndex(index)
        self.chart_rate.blockSignals(False)
        self.hold_box.blockSignals(True)
        table = doc.hold_table()
        items = [
            (f"at {h.source:.2f} s (×{frames})", h.source)
            for h, frames in zip(table.holds, table.frames, strict=True)
        ]
        if len(items) != self.hold_box.count():  # else edited in place: no re-layout per change
            self.hold_box.clear()
            for text, source in items:
                self.hold_box.addItem(text, source)
        elif items != self._shown_items:  # a capture has dozens of holds: not each asked again
            for i, (text, source) in enumerate(items):
                if self.hold_box.itemText(i) != text or self.hold_box.itemData(i) != source:
                    self.hold_box.setItemText(i, text)
                    self.hold_box.setItemData(i, source)
        self._shown_items = items
        selected = self.canvas.selected_hold
        pick = self._index_of(selected) if selected is not None else -1
        if pick < 0 and self.hold_box.count():
            pick = 0
        self.hold_box.setCurrentIndex(pick)
        self.hold_box.blockSignals(False)
        self._show_hold()
        self.pins_label.setText(f"{len(doc.timing.pins)} pinned")
        self.clear_pins.setEnabled(bool(doc.timing.pins))
        self.reset.setEnabled(not doc.timing.empty)

    def _index_of(self, source: float) -> int:
        tol = self.doc._tolerance()
        for i, (_, shown) in enumerate(self._shown_items):  # what the hold box holds
            if abs(shown - source) <= tol:
                return i
        return -1

    def select_hold(self, source: float) -> None:
        """Show the hold at the extreme at original time ``source`` (s)."""
        self.canvas.selected_hold = source
        i = self._index_of(source)
        if i >= 0:
            self.hold_box.blockSignals(True)
            self.hold_box.setCurrentIndex(i)
            self.hold_box.blockSignals(False)
        self._show_hold()

    def selected_source(self) -> float | None:
        i = self.hold_box.currentIndex()
        return None if i < 0 else float(self.hold_box.itemData(i))

    def _hold(self):
        source = self.selected_source()
        if source is None:
            return None
        tol = self.doc._tolerance()
        return next((h for h in self.doc.holds if abs(h.source - source) <= tol), None)

    def _is_inserted(self, source: float) -> bool:
        tol = self.doc._tolerance()
        return any(abs(s - source) <= tol for s, _ in self.doc.timing.inserted)

    def _show_hold(self) -> None:
        hold = self._hold()
        self.weight.blockSignals(True)
        if hold is None:  # (no other document's weight left in the greyed box)
            self.weight.setEnabled(False)
            if not shows(self.weight, 1.0):
                self.weight.setValue(1.0)
            self.length.setText("—")
        else:
            inserted = self._is_inserted(hold.source)
            self.weight.setEnabled(not inserted)
            weight = self.doc.hold_weight(hold.source)
            if not shows(self.weight, weight):
                self.weight.setValue(weight)
            frames = self.doc.hold_frames(hold)
            text = length_text(frames, self.doc.chart_fps, inserted, weight)
            if self.length.text() != text:
                self.length.setText(text)
                # its start shown when the row is narrow (a line edit shows its end)
                self.length.setCursorPosition(0)
        self.weight.blockSignals(False)

    def _show_keys(self) -> None:
        m = self.doc.motion
        keyframes = m is not None and m.spec.keyed and m.key_times is not None
        self.keys_box.setVisible(keyframes or self.canvas.keyframe_mode)
        for w in (self.key_index, self.key_time, self.key_hold):
            w.setEnabled(keyframes)
        if not keyframes:  # (no other track's values left in the greyed boxes)
            for w in (self.key_index, self.key_time, self.key_hold):
                with QSignalBlocker(w):
                    w.setValue(w.minimum())
            self.key_strip.update()
            return
        for w in (self.key_index, self.key_time, self.key_hold):
            w.blockSignals(True)
        self.key_index.setMaximum(len(m.keys))
        i = self.key_index.value() - 1
        self.key_time.setValue(float(m.key_times[i]))
        self.key_time.setEnabled(i > 0)
        self.key_hold.setValue(hold_frames(float(m.key_holds[i]), self.doc.chart_fps))
        for w in (self.key_index, self.key_time, self.key_hold):
            w.blockSignals(False)
        self.key_strip.selected = i
        self.key_strip.update()

    def _set_key(self, time: float | None = None, hold: float | None = None) -> None:
        try:
            self.doc.set_key_timing(self.key_index.value() - 1, time=time, hold=hold)
        except HoldframeError as exc:  # too long: say so, keep the keys as they are
            self.key_hold.setToolTip(str(exc))
        self._show_keys()

    def _key_picked(self, value: int) -> None:
        m = self.doc.motion
        keyed = m is not None and m.spec.keyed and 0 <= value - 1 < len(m.keys)
        if keyed and self.canvas.selected_key != value - 1:
            self.canvas.selected_key = value - 1
            self.canvas.update()
        self._show_keys()

    # -- editing -------------------------------------------------------------------------------
    def _hold_picked(self, _index: int) -> None:
        source = self.selected_source()
        self.canvas.selected_hold = source
        self.canvas.update()
        self._show_hold()

    def _weight_changed(self, value: float) -> None:
        source = self.selected_source()
        if source is not None:
            self.doc.set_hold_weight(source, value, merge="weight-box")

    def _insert_clicked(self, on: bool) -> None:
        if on:
            self.canvas.begin_insert_pick(self.insert_frames.value())
        else:
            self.canvas._end_insert_pick()
        self.canvas.update()

    def _clear_pins(self) -> None:
        t = self.doc.timing
        self.doc.set_timing(TimingEdits(t.weights, t.inserted, ()), "Clear Pins")

    def _onion_changed(self, *_args) -> None:
        self.canvas.onion_skin = self.onion.isChecked()
        self.canvas.onion_every = self.onion_every.value()
        self.canvas.onion_count = self.onion_count.value()
        self.canvas.update()
        self.onion_every.setEnabled(self.onion.isChecked())
        self.onion_count.setEnabled(self.onion.isChecked())
