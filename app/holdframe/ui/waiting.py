"""Work the user waits for (an export), run off the GUI thread so the window keeps painting.

`wait_for` runs a function on a thread of its own and, while it runs, the event loop: the
window repaints and a dialog past `SHOW_AFTER_MS` says what is being done and for how long. The
dialog is modal, so nothing can be edited meanwhile (the function reads a snapshot, but the
user would not expect edits to land in a file being written).
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from typing import Any, TypeVar

from PySide6.QtCore import QCoreApplication, QEvent, QEventLoop, QObject, Qt, QTimer
from PySide6.QtGui import QCloseEvent
from PySide6.QtWidgets import QProgressDialog, QWidget

T = TypeVar("T")

#: The dialog shows only for work that lasts longer than this (ms): no flash for a quick one.
SHOW_AFTER_MS = 400
#: How often the loop looks whether the work has finished, and the dialog's time is updated (ms).
POLL_MS = 30


class WaitDialog(QProgressDialog):
    """A busy bar that stays until the work is done: Esc and a window manager's close do not
    take it away (the work would go on, unseen, and the window be open to edits meanwhile)."""

    def reject(self) -> None:
        pass

    def closeEvent(self, event: QCloseEvent) -> None:
        event.ignore()


#: The user's input, held from the window while the work runs (the dialog is modal only once
#: it shows: before, a key could start a second export, or a close quit mid-write).
_INPUT = {
    QEvent.Type.MouseButtonPress,
    QEvent.Type.MouseButtonRelease,
    QEvent.Type.MouseButtonDblClick,
    QEvent.Type.KeyPress,
    QEvent.Type.KeyRelease,
    QEvent.Type.ShortcutOverride,
    QEvent.Type.Shortcut,
    QEvent.Type.Wheel,
    QEvent.Type.Drop,
}


class _HoldInput(QObject):
    """Swallows the user's input to everything but ``dialog``, and a close of ``window`` (an
    application event filter)."""

    def __init__(self, dialog: QWidget, window: QWidget) -> None:
        super().__init__(dialog)
        self.dialog, self.window = dialog, window

    def eventFilter(self, obj: QObject, event: QEvent) -> bool:
        if event.type() == QEvent.Type.Close:
            if obj is not self.window:
                return False
            event.ignore()  # (a close that is not ignored closes, delivered or not)
            return True
        if event.type() not in _INPUT:
            return False
        inside = isinstance(obj, QWidget) and (obj is self.dialog or self.dialog.isAncestorOf(obj))
        return not inside


def wait_for(parent: QWidget, label: str, fn: Callable[[], T]) -> T:
    """``fn()`` run off the GUI thread while the event loop runs and, past `SHOW_AFTER_MS`, a
    modal dialog says ``label`` and the seconds so far. Returns its value, or raises what it
    raised (on the GUI thread)."""
    outcome: dict[str, Any] = {}

    def run() -> None:
        try:
            outcome["value"] = fn()
        except BaseException as exc:  # handed back to the GUI thread, never lost
            outcome["error"] = exc

    worker = threading.Thread(target=run, name="holdframe-wait", daemon=True)
    dialog = WaitDialog(label, "", 0, 0, parent)
    dialog.setWindowTitle("Holdframe")
    dialog.setCancelButton(None)  # (a file half-written is never kept, but is not cancelled)
    dialog.setWindowModality(Qt.WindowModality.ApplicationModal)
    dialog.setMinimumDuration(SHOW_AFTER_MS)
    dialog.setAutoClose(False)
    dialog.setAutoReset(False)
    loop = QEventLoop()
    held = _HoldInput(dialog, parent.window())
    app = QCoreApplication.instance()
    app.installEventFilter(held)
    started = time.perf_counter()

    def poll() -> None:
        if not worker.is_alive():
            loop.quit()
            return
        dialog.setLabelText(f"{label} ({time.perf_counter() - started:.0f} s)")

    timer = QTimer()
    timer.setInterval(POLL_MS)
    timer.timeout.connect(poll)
    worker.start()
    timer.start()
    dialog.setValue(0)  # (starts the dialog's clock for its minimum duration)
    try:
        if worker.is_alive():
            loop.exec()
        worker.join()
    finally:
        app.removeEventFilter(held)
        timer.stop()
        shown = dialog.isVisible()
        dialog.reset()  # (stops its own timer: else it showed itself later, after quick work)
        dialog.hide()
        dialog.deleteLater()
        if shown:  # the window takes the keyboard back (its shortcuts were the dialog's)
            parent.window().activateWindow()
    if "error" in outcome:
        raise outcome["error"]
    return outcome["value"]
