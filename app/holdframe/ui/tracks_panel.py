"""The tracks panel: the scene's tracks as layers, top of the stack first.

Each row shows whether the track is shown, locked and soloed (click the boxes), its name
(double-click or F2 to rename), its kind and where it starts on the scene timeline (type
seconds, or drag the track's bar on the timeline). The buttons add a track (the next stroke
recorded on the canvas becomes it), duplicate, delete and reorder the current one, and copy its
timing to others. Every change goes to the document as an undoable edit; the panel only shows
what the document holds.
"""

from __future__ import annotations

from PySide6.QtCore import QSignalBlocker, Qt, QTimer, Signal
from PySide6.QtGui import QColor, QIcon, QPixmap
from PySide6.QtWidgets import (
    QAbstractItemView,
    QColorDialog,
    QDialog,
    QDialogButtonBox,
    QHBoxLayout,
    QHeaderView,
    QLabel,
    QListWidget,
    QListWidgetItem,
    QMessageBox,
    QSlider,
    QTableWidget,
    QTableWidgetItem,
    QToolButton,
    QVBoxLayout,
    QWidget,
)

from holdframe.core.errors import HoldframeError
from holdframe.scene.model import Track
from holdframe.ui.document import Document

#: Table columns, left to right.
SHOW, LOCK, SOLO, NAME, KIND, START = range(6)
HEADERS = ("Show", "Lock", "Solo", "Name", "Kind", "Start (s)")
KIND_LABELS = {"sketch": "stroke", "keyframes": "keys", "rigid": "rigid body", "mocap": "capture"}
#: A name cell's role holding its swatch's colour, ``"#rrggbb"``.
SWATCH_ROLE = Qt.ItemDataRole.UserRole + 1
#: The swatch's side, px.
SWATCH_PX = 12
_swatches: dict[str, QIcon] = {}


def swatch_icon(colour: str) -> QIcon:
    """A track's swatch: a square of its colour, the same in a selected row (a colour given as
    the decoration was tinted by the selection, so the current track's swatch did not match its
    bar)."""
    icon = _swatches.get(colour)
    if icon is None:
        pixmap = QPixmap(SWATCH_PX, SWATCH_PX)
        pixmap.fill(QColor(colour))
        icon = QIcon()
        for mode in (QIcon.Mode.Normal, QIcon.Mode.Selected, QIcon.Mode.Active):
            icon.addPixmap(pixmap, mode)
        _swatches[colour] = icon
    return icon


class TracksPanel(QWidget):
    """The scene's tracks, for choosing, showing, locking, soloing, renaming, reordering and
    timing them.

    Signals:
        addRequested: the user asked for a new track (the window arms the canvas to record it).
    """

    addRequested = Signal()
    #: what an edit did or why it was refused, for the status bar
    message = Signal(str)

    def __init__(self, doc: Document, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.doc = doc
        self.table = QTableWidget(0, len(HEADERS), self)
        self.table.setHorizontalHeaderLabels(HEADERS)
        self.table.verticalHeader().hide()
        self.table.setSelectionBehavior(QAbstractItemView.SelectionBehavior.SelectRows)
        self.table.setSelectionMode(QAbstractItemView.SelectionMode.SingleSelection)
        self.table.setEditTriggers(
            QAbstractItemView.EditTrigger.DoubleClicked
            | QAbstractItemView.EditTrigger.EditKeyPressed
        )
        header = self.table.horizontalHeader()
        for column in (SHOW, LOCK, SOLO, KIND, START):
            header.setSectionResizeMode(column, QHeaderView.ResizeMode.ResizeToContents)
        header.setSectionResizeMode(NAME, QHeaderView.ResizeMode.Stretch)
        header.setMinimumSectionSize(24)
        rows = self.table.verticalHeader()
        rows.setSectionResizeMode(QHeaderView.ResizeMode.Fixed)
        rows.setMinimumSectionSize(self.fontMetrics().height() + 4)
        rows.setDefaultSectionSize(self.fontMetrics().height() + 8)
        header_height = self.table.horizontalHeader().sizeHint().height()
        self.table.setMinimumHeight(header_height + 3 * rows.defaultSectionSize() + 4)
        self.table.itemChanged.connect(self._item_changed)
        self.table.currentCellChanged.connect(self._current_changed)

        def button(text: str, tip: str) -> QToolButton:
            b = QToolButton(self)
            b.setText(text)
            b.setToolTip(tip)
            return b

        self.add_button = button(
            "Add", "Add a track: the next stroke you draw (or keys you place) becomes it"
        )
        self.duplicate_button = button("Duplicate", "Duplicate the track (Ctrl+D)")
        self.delete_button = button("Delete", "Delete the track (undoable)")
        self.up_button = button("▲", "Move the track up the stack: drawn over the ones below")
        self.down_button = button("▼", "Move the track down the stack")
        self.copy_button = button(
            "Copy Timing…", "Give other tracks this track's method, settings and timing edits"
        )
        self.add_button.clicked.connect(self.addRequested.emit)
        self.duplicate_button.clicked.connect(self.duplicate)
        self.delete_button.clicked.connect(self.delete)
        self.up_button.clicked.connect(lambda: self.move(+1))
        self.down_button.clicked.connect(lambda: self.move(-1))
        self.copy_button.clicked.connect(self.copy_timing_dialog)
        buttons = QHBoxLayout()
        buttons.setContentsMargins(0, 0, 0, 0)
        for b in (
            self.add_button,
            self.duplicate_button,
            self.delete_button,
            self.up_button,
            self.down_button,
            self.copy_button,
        ):
            buttons.addWidget(b)
        buttons.addStretch(1)
        # the background's opacity on a row of its own: beside the buttons it widened the
        # window past 1024 px, and its value is shown as a number too
        background = QHBoxLayout()
        background.setContentsMargins(0, 0, 0, 0)
        self.opacity_label = QLabel("Background opacity", self)
        self.opacity = QSlider(Qt.Orientation.Horizontal, self)
        self.opacity.setRange(0, 100)
        self.opacity.setToolTip("The reference image's opacity (File ▸ Load Background…)")
        self.opacity.valueChanged.connect(self._opacity_changed)
        self.opacity.sliderReleased.connect(doc.seal_edits)
        self.opacity_value = QLabel("", self)
        self.opacity_value.setMinimumWidth(self.fontMetrics().horizontalAdvance("100 %") + 4)
        background.addWidget(self.opacity_label)
        background.addWidget(self.opacity, 1)
        background.addWidget(self.opacity_value)
        self.background_row = QWidget(self)
        self.background_row.setLayout(background)
        layout = QVBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.addWidget(self.table)
        layout.addLayout(buttons)
        layout.addWidget(self.background_row)
        doc.sceneChanged.connect(self.refresh)
        doc.currentTrackChanged.connect(self.refresh)
        self.refresh()

    # -- showing ---------------------------------------------------------------------------------
    def rows(self) -> list[Track]:
        """The tracks as the rows show them: the top of the stack first."""
        return list(reversed(self.doc.scene.tracks))

    def row_of(self, track_id: str) -> int:
        return next(i for i, t in enumerate(self.rows()) if t.id == track_id)

    def refresh(self) -> None:
        """Show the document's tracks (nothing is sent back to the document meanwhile). Items
        are updated in place, so an edit or a double-click in progress is not cut short."""
        rows = self.rows()
        with QSignalBlocker(self.table):
            if self.table.rowCount() != len(rows):
                self.table.setRowCount(len(rows))
            for r, track in enumerate(rows):
                for column, on in ((SHOW, track.visible), (LOCK, track.locked), (SOLO, track.solo)):
                    item = self._item(r, column, editable=False, checkable=True)
                    state = Qt.CheckState.Checked if on else Qt.CheckState.Unchecked
                    if item.checkState() != state:
                        item.setCheckState(state)
                name = self._text(r, NAME, track.name, editable=True)
                name.setData(Qt.ItemDataRole.UserRole, track.id)
                colour = self.doc.track_colour(track.id)
                if name.data(SWATCH_ROLE) != colour:  # its swatch
                    name.setData(SWATCH_ROLE, colour)
                    name.setData(Qt.ItemDataRole.DecorationRole, swatch_icon(colour))
                self._text(r, KIND, KIND_LABELS.get(track.kind, track.kind), editable=False)
                self._text(r, START, f"{track.offset:.3f}", editable=True)
            if self.doc.current_id is not None and rows:
                row = self.row_of(self.doc.current_id)
                if self.table.currentRow() != row:
                    self.table.setCurrentCell(row, NAME)
        has = self.doc.track is not None
        for b in (self.duplicate_button, self.delete_button, self.copy_button):
            b.setEnabled(has)
        self.copy_button.setEnabled(has and len(rows) > 1)
        index = self.doc.scene.index(self.doc.current_id) if has else 0
        self.up_button.setEnabled(has and index < len(rows) - 1)
        self.down_button.setEnabled(has and index > 0)
        background = self.doc.scene.background
        self.background_row.setVisible(background is not None)
        for w in (self.opacity, self.opacity_label):  # (tests and the status tips ask these)
            w.setVisible(background is not None)
        if background is not None:
            with QSignalBlocker(self.opacity):
                self.opacity.setValue(round(background["opacity"] * 100))
            self.opacity_value.setText(f"{round(background['opacity'] * 100)} %")

    def _opacity_changed(self, value: int) -> None:
        background = self.doc.scene.background
        if background is not None:
            self.doc.set_background({**background, "opacity": value / 100}, "Background Opacity")

    def _item(self, row: int, column: int, editable: bool, checkable: bool = False):
        item = self.table.item(row, column)
        if item is None:
            item = QTableWidgetItem()
            flags = Qt.ItemFlag.ItemIsEnabled | Qt.ItemFlag.ItemIsSelectable
            if editable:
                flags |= Qt.ItemFlag.ItemIsEditable
            if checkable:
                flags |= Qt.ItemFlag.ItemIsUserCheckable
                item.setCheckState(Qt.CheckState.Unchecked)  # a box is shown only once set
                item.setToolTip(HEADERS[column])
            item.setFlags(flags)
            self.table.setItem(row, column, item)
        return item

    def _text(self, row: int, column: int, text: str, editable: bool) -> QTableWidgetItem:
        item = self._item(row, column, editable)
        if item.text() != text:
            item.setText(text)
        return item

    # -- editing ---------------------------------------------------------------------------------
    def _track_at(self, row: int) -> Track | None:
        rows = self.rows()
        return rows[row] if 0 <= row < len(rows) else None

    def _current_changed(self, row: int, column: int, _old_row: int, _old_column: int) -> None:
        if column in (SHOW, LOCK, SOLO):
            # a switch flipped: the current track stays current, and so does its highlight
            # (a click beside a box highlighted another row than the one the panel acts on)
            QTimer.singleShot(0, self.refresh)
            return
        track = self._track_at(row)
        if track is not None and track.id != self.doc.current_id:
            self.doc.select_track(track.id)

    def _item_changed(self, item: QTableWidgetItem) -> None:
        track = self._track_at(item.row())
        if track is None:
            return
        column = item.column()
        try:
            if column in (SHOW, LOCK, SOLO):
                flag = {SHOW: "visible", LOCK: "locked", SOLO: "solo"}[column]
                self.doc.set_track_flag(track.id, flag, item.checkState() == Qt.CheckState.Checked)
            elif column == NAME:
                self.doc.rename_track(track.id, item.text())
            elif column == START:
                self.doc.set_track_offset(track.id, float(item.text()))
        except (HoldframeError, ValueError) as exc:
            message = str(exc) if isinstance(exc, HoldframeError) else "must be a number"
            # (named by the column, not by the validator's own word: "name: name: …")
            message = message.split(": ", 1)[1] if ": " in message[:20] else message
            what = HEADERS[column].lower()
            QMessageBox.warning(self, "Cannot change the track", f"{what}: {message}")
        self.refresh()

    def rename_current(self) -> None:
        if self.doc.current_id is not None:
            item = self.table.item(self.row_of(self.doc.current_id), NAME)
            self.table.editItem(item)

    def choose_colour(self) -> None:
        """Track ▸ Track Colour…: pick the current track's colour."""
        track_id = self.doc.current_id
        if track_id is None:
            return
        chosen = QColorDialog.getColor(
            QColor(self.doc.track_colour(track_id)), self, "Track Colour"
        )
        if chosen.isValid():
            self.doc.set_track_colour(track_id, chosen.name())

    def duplicate(self) -> None:
        track = self.doc.track
        if track is not None:
            copy = self.doc.duplicate_track(track.id)
            self.message.emit(f"Duplicated {track.name} as {copy.name}")

    def delete(self) -> None:
        track = self.doc.track
        if track is None:
            return
        try:
            self.doc.remove_track(track.id)
        except HoldframeError as exc:
            self.message.emit(str(exc))
            return
        self.message.emit(f"Deleted {track.name} (Ctrl+Z brings it back)")

    def move(self, step: int) -> None:
        """Move the current track ``step`` places up (+) or down (−) the stack."""
        if self.doc.current_id is None:
            return
        index = self.doc.scene.index(self.doc.current_id)
        to = min(max(index + step, 0), len(self.doc.scene.tracks) - 1)
        self.doc.move_track(self.doc.current_id, to)

    def copy_timing_dialog(self) -> None:
        """Ask which tracks get the current track's timing, and give it to them."""
        source = self.doc.track
        if source is None:
            return
        dialog = CopyTimingDialog(self, source, [t for t in self.rows() if t.id != source.id])
        if dialog.exec() == QDialog.DialogCode.Accepted and dialog.chosen():
            left_out = self.doc.copy_timing(source.id, dialog.chosen())
            window = self.window()
            if left_out and hasattr(window, "statusBar"):
                parts = ", ".join(f"{n} on {name}" for name, n in left_out.items())
                window.statusBar().showMessage(
                    f"Copy Timing: edits that name nothing of the other motion were left out "
                    f"({parts})",
                    8000,
                )


class CopyTimingDialog(QDialog):
    """Tick the tracks that get ``source``'s method, settings and timing edits."""

    def __init__(self, parent: QWidget, source: Track, others: list[Track]) -> None:
        super().__init__(parent)
        self.setWindowTitle(f"Copy the timing of {source.name}")
        about = QLabel(
            f"The ticked tracks get {source.name}'s method, its settings and its timing edits "
            "(hold weights, inserted holds, pins); an edit that names nothing of a track's own "
            "motion is left out there. A locked track keeps its own.",
            self,
        )
        about.setWordWrap(True)
        self.list = QListWidget(self)
        for track in others:
            item = QListWidgetItem(f"{track.name} (locked)" if track.locked else track.name)
            item.setData(Qt.ItemDataRole.UserRole, track.id)
            if track.locked:
                item.setFlags(item.flags() & ~Qt.ItemFlag.ItemIsEnabled)
                item.setCheckState(Qt.CheckState.Unchecked)
            else:
                item.setFlags(item.flags() | Qt.ItemFlag.ItemIsUserCheckable)
                item.setCheckState(Qt.CheckState.Checked)
            self.list.addItem(item)
        box = QDialogButtonBox(
            QDialogButtonBox.StandardButton.Ok | QDialogButtonBox.StandardButton.Cancel, self
        )
        box.accepted.connect(self.accept)
        box.rejected.connect(self.reject)
        layout = QVBoxLayout(self)
        layout.addWidget(about)
        layout.addWidget(self.list)
        layout.addWidget(box)

    def chosen(self) -> list[str]:
        """The ids of the ticked tracks."""
        out = []
        for i in range(self.list.count()):
            item = self.list.item(i)
            if item.checkState() == Qt.CheckState.Checked:
                out.append(item.data(Qt.ItemDataRole.UserRole))
        return out
