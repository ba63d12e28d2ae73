"""First paint first: the editor puts a window on screen before it imports its views and loads
its first motion, and then shows the editor with that motion in the window's place."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest
import shiboken6

from holdframe.ui.app import TITLE, WARM_MODULES, Startup, StartWindow
from holdframe.ui.screen import EDITOR_SIZE


@pytest.fixture
def startup(qtbot, tmp_path, no_dialogs):
    made: list[Startup] = []

    def make(file=None) -> Startup:
        made.append(Startup(file, data_dir=tmp_path / "data"))
        return made[-1]

    yield make
    for s in made:
        if s.window is not None:
            s.window.doc.undo_stack.setClean()
            s.window.close()
            s.window.deleteLater()
        if s.start_window is not None:
            s.start_window.close()


def test_the_window_paints_before_the_example_loads_and_the_example_arrives(qtbot, startup):
    s = startup()
    seen = []
    s.start_window.painted.connect(lambda: seen.append(s.window))  # the editor not built yet
    with qtbot.waitSignal(s.ready, timeout=30_000):
        s.show()
        shown = s.start_window
        assert shown.isVisible() and shown.windowTitle() == TITLE
        assert (shown.width(), shown.height()) == EDITOR_SIZE
        assert s.window is None  # nothing heavy before the event loop paints the window
    assert seen == [None]  # it painted before the editor (and its example) existed
    window = s.window
    assert window.isVisible()
    assert window.example_name == "Example: stroke"
    assert window.doc.original is not None and window.doc.result is not None
    assert window.player.is_playing
    assert s.start_window is None and not shiboken6.isValid(shown)  # replaced, and gone
    assert (window.width(), window.height()) == EDITOR_SIZE  # in the start window's place


def test_a_file_given_is_the_first_motion_shown(qtbot, startup, tmp_path):
    path = tmp_path / "mine.json"
    doc = {
        "format": "holdframe.timed-path",
        "version": 1,
        "original": {"t": [0.0, 0.5, 1.0, 1.5], "points": [[0, 0], [40, 10], [80, 0], [90, 30]]},
    }
    path.write_text(json.dumps(doc))
    s = startup(path)
    with qtbot.waitSignal(s.ready, timeout=30_000):
        s.show()
    assert s.window.doc.path == path
    assert s.window.doc.original.points.tolist() == doc["original"]["points"]
    assert s.window.example_name is None


def test_closing_the_start_window_ends_the_start(qtbot, startup):
    s = startup()
    s.show()
    qtbot.waitExposed(s.start_window)
    s.start_window.close()
    qtbot.wait(200)  # the zero timer that would build the editor has run
    assert s.window is None


def test_the_start_window_paints_the_editor_background(qtbot):
    w = StartWindow()
    qtbot.addWidget(w)
    w.show()
    qtbot.waitExposed(w)
    image = w.grab().toImage()
    colour = w.palette().window().color()
    for x, y in ((5, 5), (w.width() // 2, w.height() // 2), (w.width() - 5, w.height() - 5)):
        assert image.pixelColor(x, y) == colour


LAUNCH = r"""
import os, sys, tempfile, json
from PySide6.QtCore import QEvent, QObject
from PySide6.QtWidgets import QApplication, QWidget
from holdframe.ui import app as start

application = start.make_application()
HEAVY = ("pyqtgraph", "scipy", "holdframe.ui.main_window", "holdframe.core.bilateral")
report = {}

class FirstPaint(QObject):
    def eventFilter(self, obj, event):
        if event.type() == QEvent.Type.Paint and isinstance(obj, QWidget) and not report:
            report["imported"] = [m for m in HEAVY if m in sys.modules]
        return False

watch = FirstPaint()
application.installEventFilter(watch)
built = start.Startup.__init__

def noted(self, *args, **kwargs):
    built(self, *args, **kwargs)
    def ready():
        report["example"] = self.window.example_name
        self.warming.join(120)
        report["warmed"] = [m for m in start.WARM_MODULES if m in sys.modules]
        print(json.dumps(report), flush=True)
        os._exit(0)
    self.ready.connect(ready)

start.Startup.__init__ = noted
from holdframe.cli import main
main([])
"""


def test_the_holdframe_command_paints_before_any_heavy_import(tmp_path):
    """The `holdframe` command (no arguments) in a fresh process: when its first window
    paints, neither pyqtgraph, scipy, the editor's window nor the filter is imported yet; then
    the editor shows the example, and the modules the core imports on first need follow in
    the background."""
    env = dict(os.environ, QT_QPA_PLATFORM="offscreen", HOLDFRAME_DATA_DIR=str(tmp_path))
    done = subprocess.run(
        [sys.executable, "-c", LAUNCH], env=env, capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr[-2000:]
    report = json.loads(done.stdout.strip().splitlines()[-1])
    assert report == {"imported": [], "example": "Example: stroke", "warmed": list(WARM_MODULES)}


def test_every_module_imported_on_first_need_is_warmed():
    """Each scipy module the package imports inside a function (a slow import on first need)
    is one `WARM_MODULES` imports in the background."""
    import ast
    from pathlib import Path

    import holdframe

    lazy = set()
    for path in Path(holdframe.__file__).parent.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                for inner in ast.walk(node):
                    if isinstance(inner, ast.ImportFrom) and (inner.module or "").startswith(
                        "scipy"
                    ):
                        lazy.add(inner.module)
                    elif isinstance(inner, ast.Import):
                        lazy |= {a.name for a in inner.names if a.name.startswith("scipy")}
    assert lazy and lazy <= set(WARM_MODULES), lazy - set(WARM_MODULES)


def test_the_editor_replaces_the_start_window_even_if_its_start_fails(qtbot, startup, monkeypatch):
    from holdframe.ui.main_window import MainWindow

    def broken(self, file=None):
        raise RuntimeError("the first motion could not be made")

    monkeypatch.setattr(MainWindow, "start", broken)
    s = startup()
    errors = []
    monkeypatch.setattr(sys, "excepthook", lambda *exc: errors.append(exc[1]))
    with qtbot.waitSignal(s.ready, timeout=30_000):
        s.show()
    assert s.window.isVisible() and s.start_window is None
    assert [str(e) for e in errors] == ["the first motion could not be made"]


def test_the_first_window_fits_a_small_screen():
    """On a screen smaller than the editor's size, the first window takes what the screen has
    room for (a 1366 × 768 laptop showed a window wider and taller than it)."""
    from PySide6.QtCore import QRect

    from holdframe.ui.screen import SCREEN_MARGIN, first_size

    assert first_size(QRect(0, 0, 2560, 1440)) == EDITOR_SIZE
    width, height = first_size(QRect(0, 0, 1366, 740))  # a laptop less its panel
    assert (width, height) == (1366 - SCREEN_MARGIN[0], 740 - SCREEN_MARGIN[1])
    assert width < EDITOR_SIZE[0] and height < EDITOR_SIZE[1]


def test_a_crash_s_work_is_offered_over_the_painted_editor(qtbot, startup, tmp_path, monkeypatch):
    """The restore question stood over the start window, the editor not painted behind it:
    it is asked once the editor is on screen in the start window's place, and the start
    goes on from the answer (Discard: the example, as on any first start)."""
    from PySide6.QtWidgets import QMessageBox

    from holdframe.resources import asset
    from holdframe.ui.autosave import PREFIX

    data = tmp_path / "data"
    data.mkdir()
    (data / f"{PREFIX}crashed.json").write_text(asset("examples/wave.json").read_text())
    s = startup()
    seen = []

    def answer(*args, **kwargs):
        window = s.window
        # (the start window goes once the editor has painted in its place)
        seen.append((args[1], s.start_window is None, window.isVisible()))
        return QMessageBox.StandardButton.Discard

    monkeypatch.setattr(QMessageBox, "question", answer)
    with qtbot.waitSignal(s.ready, timeout=30_000):
        s.show()
    assert seen == [("Restore unsaved work?", True, True)]
    assert s.window.example_name == "Example: stroke"
    assert not (data / f"{PREFIX}crashed.json").exists()
