"""The editor's number boxes (spin boxes) and the keyboard: Enter takes the value and gives the
keys back to the player; Ctrl+Z and Ctrl+Shift+Z undo and redo the document's edits.

A spin box's line edit claims Ctrl+Z for its own text. Once its value is taken that text has
nothing worth undoing, and the document's history is what the user means: so the claim is
refused while the box shows its value, and kept while a value is being typed.
"""

from __future__ import annotations

from collections.abc import Callable

from PySide6.QtCore import QEvent, QObject
from PySide6.QtGui import QKeyEvent, QKeySequence
from PySide6.QtWidgets import QAbstractSpinBox, QDoubleSpinBox, QLineEdit, QSpinBox, QWidget

UNDO_KEYS = (QKeySequence.StandardKey.Undo, QKeySequence.StandardKey.Redo)


def shows_its_value(spin: QAbstractSpinBox) -> bool:
    """Whether ``spin``'s text is its value as the box writes it (nothing is being typed)."""
    if not isinstance(spin, QSpinBox | QDoubleSpinBox):
        return True
    if spin.specialValueText() and spin.value() == spin.minimum():
        return spin.text() == spin.specialValueText()
    return spin.text() == spin.prefix() + spin.textFromValue(spin.value()) + spin.suffix()


class _UndoReachesTheDocument(QObject):
    """Refuses a number box's claim on the undo and redo keys while it shows its value.

    It watches the spin box itself: the keys go to the box, which hands the shortcut
    request straight to its line edit (past any filter of the line edit's).
    """

    def eventFilter(self, watched: QObject, event: QEvent) -> bool:
        if (
            event.type() == QEvent.Type.ShortcutOverride
            and isinstance(event, QKeyEvent)
            and isinstance(watched, QAbstractSpinBox)
            and any(event.matches(k) for k in UNDO_KEYS)
            and shows_its_value(watched)
        ):
            event.ignore()  # not the box's: the window's Undo / Redo action runs
            return True
        return False


def wire_number_boxes(root: QWidget, entered: Callable[[], object]) -> None:
    """Give every number box under ``root`` the editor's keys: Enter in one calls ``entered``
    (after the box has taken the value), and the undo and redo keys reach the document unless
    a value is being typed."""
    keys = _UndoReachesTheDocument(root)
    for spin in root.findChildren(QAbstractSpinBox):
        edit = spin.findChild(QLineEdit)
        if edit is not None:
            edit.returnPressed.connect(entered)
        spin.installEventFilter(keys)
