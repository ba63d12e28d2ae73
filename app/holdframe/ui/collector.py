"""Python's cycle collector, kept out of a drag.

A full collection walks every object the interpreter tracks. With the editor's widgets, plots
and a capture loaded that is about 90,000 objects, and one full collection stopped the GUI
thread for 77 ms in the middle of a σs drag (measured with `gc.callbacks`). The objects a
document brings live as long as it is open, so after a document opens they are collected once
and frozen (`gc.freeze`): later collections skip them and stay short (under 3 ms in the same
drag). A frozen object is still freed as soon as nothing refers to it; only a reference cycle
among frozen objects waits, until the next document opens and they are collected again.
"""

from __future__ import annotations

import gc

from PySide6.QtCore import QObject, QTimer


def settle() -> None:
    """Collect everything now (a full collection) and freeze what is left."""
    gc.unfreeze()
    gc.collect()
    gc.freeze()


class QuietCollector(QObject):
    """Settles the collector (`settle`) when the editor starts and right after a document opens:
    opening takes a moment anyway, a drag must not."""

    def __init__(self, doc, parent: QObject | None = None) -> None:
        super().__init__(parent)
        self._timer = QTimer(self)
        self._timer.setSingleShot(True)
        self._timer.setInterval(0)  # after the open has been shown
        self._timer.timeout.connect(settle)
        doc.motionChanged.connect(self._timer.start)
        self._timer.start()
