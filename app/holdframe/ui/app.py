"""Start the editor: a window on screen at once, the editor in its place once it is built.

The editor's window needs pyqtgraph, numpy, scipy's filters and all of its views imported, and
its first motion (the example, a file or a restored autosave) loaded: 1–2 s. Nothing would be
on screen meanwhile. So `Startup` first shows a plain window of the editor's title, size and
background (`StartWindow`, which needs nothing but Qt's widgets) and paints it; only then, from
a zero timer, does it import and build the editor window, give it its first motion while it is
still hidden, and show it in the start window's place — so the first thing the editor shows is
the editor with its motion, never an empty editor that fills in.

Then the modules the core imports only on first need (`WARM_MODULES`) are imported on a
background thread, so the first timing edit does not freeze the window while scipy loads.
"""

from __future__ import annotations

import contextlib
import importlib
import sys
import threading
from pathlib import Path

from PySide6.QtCore import QCoreApplication, QEvent, QObject, Qt, QTimer, Signal
from PySide6.QtGui import QCloseEvent, QPainter, QPaintEvent
from PySide6.QtWidgets import QApplication, QWidget

from holdframe.ui.screen import first_size

#: Modules the core imports on first need, each slow to import (0.2–0.5 s after the editor's
#: own): a timing edit's interpolation, a warp's monotone fix, the figures' nearest points, the
#: cartoon method's filter. Imported in the background once the editor has painted.
WARM_MODULES = ("scipy.interpolate", "scipy.optimize", "scipy.spatial", "scipy.ndimage")

TITLE = "Holdframe"


def warm_imports(modules: tuple[str, ...] = WARM_MODULES) -> threading.Thread:
    """Import ``modules`` on a background thread (started; join it to wait)."""

    def run() -> None:
        for name in modules:
            with contextlib.suppress(ImportError):  # (then the first need says what is missing)
                importlib.import_module(name)

    thread = threading.Thread(target=run, name="holdframe-imports", daemon=True)
    thread.start()
    return thread


def make_application(argv: list[str] | None = None) -> QApplication:
    """The QApplication, with input-event compression off so no samples are merged away."""
    QCoreApplication.setAttribute(Qt.ApplicationAttribute.AA_CompressHighFrequencyEvents, False)
    QCoreApplication.setAttribute(Qt.ApplicationAttribute.AA_CompressTabletEvents, False)
    app = QApplication.instance() or QApplication(argv or [sys.argv[0]])
    app.setApplicationName("Holdframe")
    app.setOrganizationName("Holdframe")
    app.setApplicationDisplayName("Holdframe")
    return app


class StartWindow(QWidget):
    """The window shown while the editor starts: the editor's title, size and background."""

    #: the window has painted for the first time
    painted = Signal()
    #: the user closed it before the editor was up
    closed = Signal()

    def __init__(self) -> None:
        super().__init__()
        self.setWindowTitle(TITLE)
        self.resize(*first_size())
        self._painted = False

    def paintEvent(self, event: QPaintEvent) -> None:
        painter = QPainter(self)
        painter.fillRect(event.rect(), self.palette().window())
        painter.end()
        if not self._painted:
            self._painted = True
            self.painted.emit()

    def closeEvent(self, event: QCloseEvent) -> None:
        self.closed.emit()
        super().closeEvent(event)


class _FirstPaint(QObject):
    """Calls ``then`` once, after the first paint of any widget of ``window``."""

    def __init__(self, window: QWidget, then) -> None:
        super().__init__(window)
        self.window, self.then = window, then
        QApplication.instance().installEventFilter(self)

    def eventFilter(self, obj: QObject, event: QEvent) -> bool:
        if (
            event.type() == QEvent.Type.Paint
            and isinstance(obj, QWidget)
            and obj.window() is self.window
        ):
            QApplication.instance().removeEventFilter(self)
            QTimer.singleShot(0, self.then)  # after this paint has been flushed
        return False


class Startup(QObject):
    """The editor's start: `StartWindow` first, then the editor window built and shown in its
    place with its first motion (`MainWindow.start`: a restored autosave, ``file`` or the
    example). ``data_dir``: the editor's (tests give a temporary one).

    Attributes:
        start_window: the window shown first (None once replaced).
        window: the editor window, None until built.
    """

    #: the editor window is shown, with its first motion
    ready = Signal()

    def __init__(self, file: str | Path | None = None, data_dir: Path | None = None) -> None:
        super().__init__()
        self.file = Path(file) if file else None
        self.data_dir = data_dir
        self.start_window: StartWindow | None = StartWindow()
        self.window = None
        #: the background import of `WARM_MODULES`, once the editor has painted
        self.warming: threading.Thread | None = None
        self._cancelled = False
        #: a crash's autosave is offered once the editor has painted
        self._recovering = False
        self.start_window.painted.connect(lambda: QTimer.singleShot(0, self._build))
        self.start_window.closed.connect(self._cancel)

    def show(self) -> None:
        """Show the start window; the rest follows from the event loop."""
        self.start_window.show()

    def _cancel(self) -> None:
        if self.window is None:
            self._cancelled = True

    def _build(self) -> None:
        if self._cancelled or self.window is not None:
            return
        from holdframe.ui.collector import QuietCollector
        from holdframe.ui.main_window import MainWindow

        shown = self.start_window
        window = MainWindow(data_dir=self.data_dir)
        QuietCollector(window.doc, window)  # full collections when a document opens, not in a drag
        self.window = window
        window.move(shown.pos())
        window.resize(shown.size())
        window.setWindowState(shown.windowState())
        window.layout().activate()  # its views at their sizes before the first motion arrives
        # a crash's work to offer: asked over the editor once it is on screen (the question
        # stood over the start window, the editor not yet painted behind it)
        self._recovering = window.has_recovery()
        try:
            if not self._recovering:
                window.start(self.file)  # its first motion, before it is on screen
        finally:  # (and should that fail, the editor still replaces the start window)
            if self._cancelled:  # closed meanwhile (a dialog of the start may take a while)
                window.doc.undo_stack.setClean()
                window.close()
            else:
                _FirstPaint(window, self._replace)
                window.show()
                window.activateWindow()

    def _replace(self) -> None:
        """The editor has painted in the start window's place: the start window goes."""
        shown, self.start_window = self.start_window, None
        if shown is not None:
            shown.closed.disconnect(self._cancel)
            shown.close()
            shown.deleteLater()
        if self._recovering:
            window = self.window
            QTimer.singleShot(0, lambda: self._start_after_paint(window))
            return
        self.warming = warm_imports()
        self.ready.emit()

    def _start_after_paint(self, window) -> None:
        """The editor's start (the question about a crash's work first) over the painted editor."""
        try:
            window.start(self.file)
        finally:
            self.warming = warm_imports()
            self.ready.emit()


def run_editor(file: str | None = None) -> int:
    """Open the editor (on ``file`` if given) and run until it closes; returns the exit status."""
    app = make_application()
    startup = Startup(file)
    startup.show()
    return app.exec()
