"""The takes panel (View ▸ Takes): the current track's recordings and performances (issue 19).

Each row is a take: how it was made (drawn or performed), how long it lasts, the capture speed
it was made at and when. The active one (the track's motion) is marked; double-click a row or
press *Use* to make it active, *Ghost* to play it beside the active one (a dashed ring on the
canvas, at the same playhead), *Delete* to forget it. Every change is an undoable edit of the
document; the panel only shows what the document holds.
"""

from __future__ import annotations

from PySide6.QtCore import Qt, Signal
from PySide6.QtGui import QFont
from PySide6.QtWidgets import (
    QAbstractItemView,
    QHBoxLayout,
    QHeaderView,
    QLabel,
    QPushButton,
    QTableWidget,
    QTableWidgetItem,
    QVBoxLayout,
    QWidget,
)

from holdframe.core.errors import HoldframeError
from holdframe.ui.document import Document
from holdframe.ui.path_tools import SPEED_LABELS

HEADERS = ("", "Take", "Length (s)", "Speed", "When")
ACTIVE, NAME, LENGTH, SPEED, WHEN = range(5)
HOW_LABELS = {"perform": "performed"}
#: The widest a row usually gets, column by column: the panel is made as wide.
WIDEST_ROW = ("▶", "99 performed", "9999.99", "0.25×", "00:00:00")


def take_label(take) -> str:
    """How a take was made: performed, or as its kind of motion is (drawn, keyed, …)."""
    if take.how == "record":
        return take.motion.spec.made
    return HOW_LABELS.get(take.how, take.how)


class TakesPanel(QWidget):
    """The current track's takes, to pick the active one and compare two."""

    #: what a take's edit did, for the status bar
    message = Signal(str)

    def __init__(self, doc: Document, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.doc = doc
        layout = QVBoxLayout(self)
        layout.setContentsMargins(4, 4, 4, 4)
        self.title = QLabel()
        layout.addWidget(self.title)
        self.table = QTableWidget(0, len(HEADERS), self)
        self.table.setHorizontalHeaderLabels(HEADERS)
        self.table.verticalHeader().hide()
        self.table.setSelectionBehavior(QAbstractItemView.SelectionBehavior.SelectRows)
        self.table.setSelectionMode(QAbstractItemView.SelectionMode.SingleSelection)
        self.table.setEditTriggers(QAbstractItemView.EditTrigger.NoEditTriggers)
        header = self.table.horizontalHeader()
        for column in (ACTIVE, LENGTH, SPEED):
            header.setSectionResizeMode(column, QHeaderView.ResizeMode.ResizeToContents)
        header.setSectionResizeMode(NAME, QHeaderView.ResizeMode.ResizeToContents)
        header.setSectionResizeMode(WHEN, QHeaderView.ResizeMode.ResizeToContents)
        self.table.setHorizontalScrollBarPolicy(Qt.ScrollBarPolicy.ScrollBarAlwaysOff)
        self.table.cellDoubleClicked.connect(lambda row, _col: self.use(row))
        self.table.currentCellChanged.connect(lambda *_: self._update_buttons())
        layout.addWidget(self.table, 1)
        buttons = QHBoxLayout()
        self.use_button = QPushButton("Use")
        self.use_button.setToolTip("Make the selected take the track's motion")
        self.use_button.clicked.connect(lambda: self.use(self.table.currentRow()))
        self.ghost_button = QPushButton("Ghost")
        self.ghost_button.setCheckable(True)
        self.ghost_button.setToolTip(
            "Play the selected take beside the active one (a dashed ring on the canvas)"
        )
        self.ghost_button.clicked.connect(self._ghost_clicked)
        self.delete_button = QPushButton("Delete")
        self.delete_button.setToolTip(
            "Forget the selected take (the active one: the take before it is shown)"
        )
        self.delete_button.clicked.connect(lambda: self.delete(self.table.currentRow()))
        for b in (self.use_button, self.ghost_button, self.delete_button):
            buttons.addWidget(b)
        buttons.addStretch(1)
        layout.addLayout(buttons)
        self._fit_columns()
        #: (track id, active take) as last shown
        self._shown_active: tuple[object, int | None] | None = None
        doc.undo_stack.indexChanged.connect(lambda _i: self.refresh())
        doc.currentTrackChanged.connect(self.refresh)
        doc.sceneChanged.connect(self.refresh)
        doc.ghostChanged.connect(self.refresh)
        self.refresh()

    def refresh(self) -> None:
        """Show the current track's takes (the newest at the bottom)."""
        track = self.doc.track
        takes = track.takes if track is not None else ()
        self.title.setText(
            f"Takes of {track.name}: {len(takes)}" if track is not None else "No track"
        )
        ghost = self.doc.ghost()
        keep = self.table.currentRow()
        self.table.setRowCount(len(takes))
        bold = QFont(self.font())
        bold.setBold(True)
        for row, take in enumerate(takes):
            active = track.active_take == row
            marker = "▶" if active else ("◌" if ghost is not None and ghost[0] == row else "")
            cells = (
                marker,
                f"{row + 1} {take_label(take)}",
                f"{take.duration:.2f}",
                SPEED_LABELS.get(take.speed, f"{take.speed:g}×"),
                take.when[11:19] if len(take.when) >= 19 else (take.when or "—"),
            )
            for column, text in enumerate(cells):
                item = self.table.item(row, column)
                if item is None:
                    item = QTableWidgetItem()
                    item.setFlags(Qt.ItemFlag.ItemIsEnabled | Qt.ItemFlag.ItemIsSelectable)
                    self.table.setItem(row, column, item)
                item.setText(text)
                item.setFont(bold if active else self.font())
                item.setToolTip(take.when.replace("T", " ") if column == WHEN else "")
        if takes:
            row = keep if 0 <= keep < len(takes) else len(takes) - 1
            # a take made active elsewhere (undo, redo, a new take) is the one selected: the
            # highlight stayed on the take the undo had just left
            shown = (track.id, track.active_take)
            if shown != self._shown_active and track.active_take is not None:
                row = track.active_take
            self._shown_active = shown
            self.table.setCurrentCell(row, NAME)
        self.ghost_button.setChecked(ghost is not None)
        self._update_buttons()

    def _fit_columns(self) -> None:
        """The panel at least as wide as its columns with their widest usual contents
        (`WIDEST_ROW`), so no column is cut (the time a take was made read "08:…"); found
        once: a panel that grew with its takes moved the canvas, and the keys on it, under
        the hand."""
        self.table.setRowCount(1)
        for column, text in enumerate(WIDEST_ROW):
            self.table.setItem(0, column, QTableWidgetItem(text))
        self.table.resizeColumnsToContents()
        length = self.table.horizontalHeader().length()
        scroll = self.table.verticalScrollBar().sizeHint().width()
        self.table.setMinimumWidth(length + 2 * self.table.frameWidth() + scroll)
        self.table.setRowCount(0)

    def _update_buttons(self) -> None:
        track = self.doc.track
        row = self.table.currentRow()
        has = track is not None and 0 <= row < len(track.takes)
        editable = has and not track.locked
        self.use_button.setEnabled(editable and row != track.active_take)
        self.ghost_button.setEnabled(has and (row != track.active_take or bool(self.doc.ghost())))
        self.delete_button.setEnabled(editable)

    def use(self, row: int) -> None:
        """Make take ``row`` the active one."""
        track = self.doc.track
        if track is not None and row == track.active_take:
            return
        if self._try(lambda: self.doc.choose_take(row)):
            self.message.emit(f"Using take {row + 1}, with what was done on it (Ctrl+Z undoes)")

    def delete(self, row: int) -> None:
        track = self.doc.track
        exists = track is not None and 0 <= row < len(track.takes)
        if exists and self._try(lambda: self.doc.delete_take(row)):
            self.message.emit(f"Deleted take {row + 1} (Ctrl+Z brings it back)")

    def ghost(self, row: int | None) -> None:
        """Play take ``row`` beside the active one (None: no ghost)."""
        self._try(lambda: self.doc.set_ghost_take(row))

    def _ghost_clicked(self, on: bool) -> None:
        self.ghost(self.table.currentRow() if on else None)

    def _try(self, edit) -> bool:
        """Run ``edit``; a refusal (a locked track's take double-clicked) goes to the status
        bar, as every refusal of a locked track does (it was a modal box)."""
        try:
            edit()
        except HoldframeError as exc:
            self.message.emit(str(exc))
            return False
        return True
