"""Start the editor."""

from __future__ import annotations

import sys
from pathlib import Path

from PySide6.QtCore import QCoreApplication, Qt, QTimer
from PySide6.QtWidgets import QApplication


def make_application(argv: list[str] | None = None) -> QApplication:
    """The QApplication, with input-event compression off so no samples are merged away."""
    QCoreApplication.setAttribute(Qt.ApplicationAttribute.AA_CompressHighFrequencyEvents, False)
    QCoreApplication.setAttribute(Qt.ApplicationAttribute.AA_CompressTabletEvents, False)
    app = QApplication.instance() or QApplication(argv or [sys.argv[0]])
    app.setApplicationName("Holdframe")
    app.setOrganizationName("Holdframe")
    app.setApplicationDisplayName("Holdframe")
    return app


def run_editor(file: str | None = None) -> int:
    """Open the editor (on ``file`` if given) and run until it closes; returns the exit status."""
    app = make_application()
    from holdframe.ui.collector import QuietCollector
    from holdframe.ui.main_window import MainWindow

    window = MainWindow()
    QuietCollector(window.doc, window)  # full collections when a document opens, not in a drag
    window.show()
    QTimer.singleShot(0, lambda: window.start(Path(file) if file else None))
    return app.exec()
