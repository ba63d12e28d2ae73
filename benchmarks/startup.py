"""Editor start-up: launch → first painted window, against a minimal PySide6 window.

    python benchmarks/startup.py [--repeat R] [--offscreen] [--json]

Each run is a fresh process started from here; the time is from just before the process is
spawned to the first paint event of one of its windows (a global event filter notes it; both
processes run the same filter). The editor is started as the ``holdframe`` command starts it
(`holdframe.cli.main([])`, the first-start example included), with empty data and
configuration directories (no autosave to restore, no recent files). It also reports when the
editor window itself is shown with its example (`ui.app.Startup.ready`). The baseline is the
least a PySide6 program can do: import QtWidgets, show a QWidget, paint it.

On Xvfb (started here on a free display from :91 up) when it is installed, else with Qt's
offscreen platform. Holdframe's modules are byte-compiled first, as an installed package's
are. Runs alternate between the two programs; the figure is the ratio of the medians (target
≤ 3×).
"""

from __future__ import annotations

import argparse
import compileall
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import holdframe

FILTER = r"""
import os, sys, time
from PySide6.QtCore import QEvent, QObject
from PySide6.QtWidgets import QApplication, QWidget

class FirstPaint(QObject):
    then = None

    def eventFilter(self, obj, event):
        if event.type() == QEvent.Type.Paint and isinstance(obj, QWidget):
            print("painted", time.monotonic(), flush=True)
            QApplication.instance().removeEventFilter(self)
            if self.then is not None:
                from PySide6.QtCore import QTimer
                QTimer.singleShot(0, self.then)
        return False
"""

MINIMAL = (
    FILTER
    + r"""
app = QApplication(sys.argv[:1])
watch = FirstPaint()
watch.then = lambda: os._exit(0)
app.installEventFilter(watch)
window = QWidget()
window.setWindowTitle("minimal")
window.resize(1400, 860)
window.show()
app.exec()
"""
)

EDITOR = (
    FILTER
    + r"""
from holdframe.ui import app as start
application = start.make_application()
watch = FirstPaint()
application.installEventFilter(watch)
if hasattr(start, "Startup"):
    built = start.Startup.__init__

    def noted(self, *args, **kwargs):
        built(self, *args, **kwargs)
        def ready():
            print("ready", time.monotonic(), self.window.example_name, flush=True)
            os._exit(0)
        self.ready.connect(ready)

    start.Startup.__init__ = noted
else:  # an older Holdframe (a run to compare with): no more than its first paint
    watch.then = lambda: os._exit(0)
from holdframe.cli import main
main([])
"""
)


def free_display() -> int:
    for n in range(91, 200):
        taken = Path(f"/tmp/.X11-unix/X{n}").exists() or Path(f"/tmp/.X{n}-lock").exists()
        if n != 77 and not taken:
            return n
    raise SystemExit("no free X display number")


def launch(code: str, env: dict[str, str]) -> dict[str, float]:
    """Seconds from spawning ``code`` to each line it prints ("painted", "ready")."""
    start = time.monotonic()
    proc = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120
    )
    marks: dict[str, float] = {}
    for line in proc.stdout.splitlines():
        word, stamp, *_ = line.split()
        marks.setdefault(word, float(stamp) - start)
    if "painted" not in marks:
        raise SystemExit(f"no paint seen:\n{proc.stdout}\n{proc.stderr[-2000:]}")
    return marks


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--offscreen", action="store_true", help="Qt's offscreen platform")
    parser.add_argument("--json", action="store_true", help="print the figures as JSON")
    args = parser.parse_args()
    compileall.compile_dir(Path(holdframe.__file__).parent, quiet=1)
    xvfb = None
    with tempfile.TemporaryDirectory() as home:
        env = dict(os.environ, HOME=home, XDG_CONFIG_HOME=home, XDG_DATA_HOME=home)
        env["HOLDFRAME_DATA_DIR"] = str(Path(home, "data"))
        if not args.offscreen and shutil.which("Xvfb"):
            display = free_display()
            xvfb = subprocess.Popen(
                ["Xvfb", f":{display}", "-screen", "0", "1600x1000x24", "-nolisten", "tcp"],
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
            )
            for _ in range(100):
                if Path(f"/tmp/.X11-unix/X{display}").exists():
                    break
                time.sleep(0.05)
            env.update(DISPLAY=f":{display}", QT_QPA_PLATFORM="xcb")
            platform = f"Xvfb :{display}"
        else:
            env["QT_QPA_PLATFORM"] = "offscreen"
            platform = "offscreen"
        try:
            launch(MINIMAL, env), launch(EDITOR, env)  # warm the file cache
            minimal, editor, ready = [], [], []
            for _ in range(args.repeat):
                minimal.append(launch(MINIMAL, env)["painted"])
                marks = launch(EDITOR, env)
                editor.append(marks["painted"])
                ready.append(marks.get("ready", float("nan")))
        finally:
            if xvfb is not None:
                xvfb.terminate()
                xvfb.wait()
    figures = {
        "platform": platform,
        "minimal_s": statistics.median(minimal),
        "editor_first_paint_s": statistics.median(editor),
        "editor_ready_s": statistics.median(ready),
    }
    figures["ratio"] = figures["editor_first_paint_s"] / figures["minimal_s"]
    figures["ready_ratio"] = figures["editor_ready_s"] / figures["minimal_s"]
    if args.json:
        print(json.dumps(figures))
        return
    print(
        f"launch → first painted window ({platform}, median of {args.repeat}):\n"
        f"  minimal PySide6 window: {figures['minimal_s'] * 1e3:.0f} ms\n"
        f"  Holdframe editor:       {figures['editor_first_paint_s'] * 1e3:.0f} ms, "
        f"{figures['ratio']:.2f}× (target ≤ 3×)\n"
        f"  the editor window with its example: {figures['editor_ready_s'] * 1e3:.0f} ms, "
        f"{figures['ready_ratio']:.2f}×"
    )


if __name__ == "__main__":
    main()
