"""Real input → pixels: a mouse drag of the σs slider on a real X server, timed to the screen.

    python benchmarks/x_input.py [--samples 20000 | --input FILE | --capture FRAMES]
                                 [--moves 40] [--display :91] [--json]

Starts Xvfb (on ``--display``, or the first free one from :90; never :77), runs the editor in
a process of its own on it (the xcb platform, as a user runs it), and drives the mouse with
XTest (python-xlib, the ``bench`` extra): presses on the σs slider's handle and moves it.
The pixels are read back from the X server (XGetImage) of a piece of the canvas and of the
spacing chart's result row every millisecond or so, so what is timed is what a user sees:
event delivery, the editor's work, its paints and the flush to the server.

Two rows:

* ``step``: one move of the pressed slider at a time, the hand then resting; from the move
  (XTest request synced) to the *last* change of the watched pixels before they stay still
  for 300 ms (the finished redraw), and how many times the pixels changed on the way there
  (``paints_per_move``: 1 when every view is drawn in one paint);
* ``drag``: moves every 8 ms (a 120 Hz mouse) for ``--moves`` moves, then rest; how long after
  the last move the pixels settle, how many changes were drawn during the drag.

The baseline, measured in the same run in the editor's process, is the same change made
offscreen-style: ``offscreen_ms``, the control set in code and run until redrawn (the figure
of `ui_latency.py`), reported by the editor process itself.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
#: How long (s) the watched pixels must stay unchanged for a redraw to count as finished.
SETTLE_S = 0.3
#: The editor process's line saying where things are on the screen.
READY = "x_input ready:"


# -- the editor's side -------------------------------------------------------------------------
def child(args) -> None:
    """Run the editor on the display, open the motion, report where things are, then serve."""
    sys.path.insert(0, str(HERE))
    from PySide6.QtCore import QEvent, QObject, QPoint
    from PySide6.QtTest import QTest
    from PySide6.QtWidgets import QStyle, QStyleOptionSlider

    import ui_latency as U
    from holdframe.ui.app import make_application
    from holdframe.ui.main_window import MainWindow

    app = make_application()
    window = MainWindow(data_dir=Path(tempfile.mkdtemp(prefix="holdframe-xinput-")))
    window.move(0, 0)
    window.resize(1400, 860)
    window.show()
    QTest.qWaitForWindowExposed(window, 10_000)
    motion = _motion(args)
    if isinstance(motion, Path):
        window.doc.load(motion)
    else:
        U.open_motion(app, window, motion)
    shown = U.Shown(window)
    U.settle(app, window, 300)
    # the same change made in code, as ui_latency.py times it (warm both σs values first)
    offscreen = U.sigma_latency(app, window, shown, [150, 190, 150, 190, 150, 190, 150])
    spin = window.panel.sigma_s
    spin.spin.setValue(150)
    U.settle(app, window, 300)
    slider = spin.slider
    option = QStyleOptionSlider()
    slider.initStyleOption(option)
    handle = slider.style().subControlRect(
        QStyle.ComplexControl.CC_Slider, option, QStyle.SubControl.SC_SliderHandle, slider
    )
    centre = slider.mapToGlobal(handle.center())
    canvas = window.canvas
    c0 = canvas.mapToGlobal(QPoint(0, 0))
    chart = window.timing_chart
    _top, bottom = chart.rows()
    g0 = chart.mapToGlobal(QPoint(0, round(bottom - 0.16 * chart.height())))
    report = {
        "handle": [centre.x(), centre.y()],
        "px_per_step": slider.width() / max(slider.maximum() - slider.minimum(), 1),
        "canvas": [c0.x(), c0.y(), canvas.width(), canvas.height()],
        "chart": [g0.x(), g0.y(), chart.width(), max(4, round(0.32 * chart.height()))],
        "plots": [*_global(window.panel.plots)],
        "samples": len(window.doc.original),
        "holds": len(window.doc.holds),
        "offscreen": offscreen,
        "platform": app.platformName(),
    }
    trace = os.environ.get("X_INPUT_TRACE")
    if trace:  # when each stage of a move happens here (perf_counter: the probe's clock too)
        log = open(trace, "w")  # noqa: SIM115

        def mark(what: str):
            return lambda *_a: print(f"{time.perf_counter():.6f} {what}", file=log, flush=True)

        class Moves(QObject):
            def eventFilter(self, obj, event):
                if event.type() == QEvent.Type.MouseMove:
                    mark("mouse-move")()
                return False

        moves = Moves()
        slider.installEventFilter(moves)
        slider.valueChanged.connect(mark("slider-value"))
        spin.valueChanged.connect(mark("value-applied"))
        window.doc.resultChanged.connect(mark("result"))
        paint = type(canvas).paintEvent

        def painted(self, event):
            paint(self, event)
            mark("canvas-painted")()

        type(canvas).paintEvent = painted
    print(READY, json.dumps(report), flush=True)
    # the probe ends us by closing stdin
    import threading

    def wait_stdin() -> None:
        sys.stdin.read()
        os._exit(0)  # a benchmark's window: nothing to save

    threading.Thread(target=wait_stdin, daemon=True).start()
    app.exec()


def _global(widget) -> tuple[int, int, int, int]:
    """A widget's rectangle on the screen (x, y, width, height), px."""
    from PySide6.QtCore import QPoint

    at = widget.mapToGlobal(QPoint(0, 0))
    return at.x(), at.y(), widget.width(), widget.height()


def _ready(editor: subprocess.Popen) -> dict:
    """What the editor process reports once it shows the motion (other lines are skipped)."""
    for line in editor.stdout:
        if line.startswith(READY):
            return json.loads(line[len(READY) :])
    raise SystemExit(f"x_input: the editor ended (exit {editor.wait()}) before it was ready")


def _motion(args):
    sys.path.insert(0, str(HERE))
    import ui_latency as U

    if args.input is not None:
        return args.input
    if args.capture:
        return U.capture(args.capture)
    return U.stroke(args.samples)


# -- the probe's side --------------------------------------------------------------------------
class Screen:
    """The X server: fake input (XTest) and pixels read back (XGetImage)."""

    def __init__(self, name: str) -> None:
        from Xlib import X, display
        from Xlib.ext import xtest

        self.X, self.xtest = X, xtest
        self.display = display.Display(name)
        self.root = self.display.screen().root

    def move(self, x: int, y: int) -> float:
        self.xtest.fake_input(self.display, self.X.MotionNotify, x=int(x), y=int(y))
        self.display.sync()
        return time.perf_counter()

    def button(self, down: bool) -> None:
        kind = self.X.ButtonPress if down else self.X.ButtonRelease
        self.xtest.fake_input(self.display, kind, 1)
        self.display.sync()

    def pixels(self, regions: list[list[int]]) -> bytes:
        return b"".join(
            self.root.get_image(x, y, w, h, self.X.ZPixmap, 0xFFFFFFFF).data
            for x, y, w, h in regions
        )


def watch(screen: Screen, regions, since: bytes, until: float) -> tuple[list[float], bytes]:
    """Read the pixels until they have not changed for `SETTLE_S` (or ``until``, perf_counter
    s): the times they changed, and what they show at the end."""
    changes: list[float] = []
    last, still_since = since, time.perf_counter()
    while True:
        now_pixels = screen.pixels(regions)
        now = time.perf_counter()
        if now_pixels != last:
            changes.append(now)
            last, still_since = now_pixels, now
        elif now - still_since >= SETTLE_S or now > until:
            return changes, last
        time.sleep(0.0005)


def probe(screen: Screen, where: dict, moves: int) -> dict:
    regions = _regions(where)
    x, y = where["handle"]
    step_px = max(2, round(3 * where["px_per_step"]))
    screen.move(x, y)
    time.sleep(0.3)
    screen.button(True)
    time.sleep(0.3)
    base = screen.pixels(regions)
    _, base = watch(screen, regions, base, time.perf_counter() + 5)
    # single moves, resting between them
    step_ms, paints = [], []
    pos = x
    name = os.environ.get("X_INPUT_TRACE")
    trace = open(name + ".probe", "w") if name else None  # noqa: SIM115
    for i in range(10):
        pos += step_px if i % 2 == 0 else -step_px
        start = screen.move(pos, y)
        changes, base = watch(screen, regions, base, start + 3)
        if trace:
            print(f"{start:.6f} probe-move", *(f"{c:.6f}" for c in changes), file=trace)
        if changes:
            step_ms.append((changes[-1] - start) * 1e3)
            paints.append(len(changes))
    # a drag: a move every 8 ms (120 Hz), back and forth
    follow_ms, drawn = [], []
    for _burst in range(3):
        start = time.perf_counter()
        seen: list[float] = []
        last_move = start
        for k in range(moves):
            pos += step_px if (k // 10) % 2 == 0 else -step_px
            last_move = screen.move(pos, y)
            now_pixels = screen.pixels(regions)
            if now_pixels != base:
                seen.append(time.perf_counter())
                base = now_pixels
            wait = start + (k + 1) * 0.008 - time.perf_counter()
            if wait > 0:
                time.sleep(wait)
        changes, base = watch(screen, regions, base, last_move + 3)
        if changes:
            follow_ms.append((changes[-1] - last_move) * 1e3)
        drawn.append(len(seen) + len(changes))
        time.sleep(0.3)
    screen.button(False)
    return {
        "step": {
            "input_to_pixels_median_ms": _round(statistics.median(step_ms)) if step_ms else None,
            "input_to_pixels_p95_ms": _round(_pct(step_ms, 95)) if step_ms else None,
            "paints_per_move_median": statistics.median(paints) if paints else None,
            "moves": len(step_ms),
        },
        "drag": {
            "moves_per_burst": moves,
            "move_interval_ms": 8,
            "settled_after_last_move_median_ms": _round(statistics.median(follow_ms))
            if follow_ms
            else None,
            "redraws_per_burst_median": statistics.median(drawn) if drawn else None,
        },
    }


def _regions(where: dict) -> list[list[int]]:
    """A piece of the canvas (its middle, 360 × 260 px), the chart's result row and the
    plots' result column (its upper half): a capture's canvas shows one pose, unchanged by
    σs, and no chart."""
    cx, cy, cw, ch = where["canvas"]
    w, h = min(360, cw), min(260, ch)
    canvas = [cx + (cw - w) // 2, cy + (ch - h) // 2, w, h]
    gx, gy, gw, gh = where["chart"]
    px, py, pw, ph = where["plots"]
    plots = [px + pw // 2, py, max(8, pw // 2 - 4), max(8, min(ph // 2, 200))]
    return [canvas, [gx + 50, gy, max(8, gw - 60), gh], plots]


def _pct(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, round(q / 100 * (len(ordered) - 1)))]


def _round(v: float) -> float:
    return round(v, 1)


def free_display() -> str:
    for n in range(90, 200):
        if n == 77:
            continue
        if not Path(f"/tmp/.X11-unix/X{n}").exists() and not Path(f"/tmp/.X{n}-lock").exists():
            return f":{n}"
    raise SystemExit("x_input: no free X display number")


@contextlib.contextmanager
def xvfb(name: str | None):
    """The display ``name`` if it answers, else an Xvfb started on it (or on a free one)."""
    from Xlib import display as xdisplay
    from Xlib.error import DisplayError

    if name is not None:
        with contextlib.suppress(DisplayError):
            xdisplay.Display(name).close()
            yield name
            return
    name = name or free_display()
    server = subprocess.Popen(
        ["Xvfb", name, "-screen", "0", "1600x1000x24", "-nolisten", "tcp"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        deadline = time.time() + 10
        while True:
            try:
                xdisplay.Display(name).close()
                break
            except DisplayError:
                if time.time() > deadline:
                    raise
                time.sleep(0.1)
        yield name
    finally:
        server.terminate()
        server.wait(5)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=20_000, help="events of the paused stroke")
    ap.add_argument("--capture", type=int, default=0, help="frames of the looped CMU walk")
    ap.add_argument("--input", type=Path, help="a motion file of your own instead")
    ap.add_argument("--moves", type=int, default=40, help="moves per drag burst")
    ap.add_argument("--display", help="X display to use (default: Xvfb on a free one)")
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        child(args)
        return
    if args.input is not None and not args.input.is_file():
        ap.error(f"{args.input}: no such file")
    with xvfb(args.display) as name:
        env = {**os.environ, "DISPLAY": name, "QT_QPA_PLATFORM": "xcb"}
        cmd = [sys.executable, __file__, "--child", "--samples", str(args.samples)]
        if args.capture:
            cmd += ["--capture", str(args.capture)]
        if args.input is not None:
            cmd += ["--input", str(args.input)]
        editor = subprocess.Popen(
            cmd,
            env=env,
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,  # Qt's warnings; and no pipe of ours outlives us
            text=True,
        )
        try:
            where = _ready(editor)
            row = probe(Screen(name), where, args.moves)
        finally:
            with contextlib.suppress(OSError):
                editor.stdin.close()
            try:
                editor.wait(10)
            except subprocess.TimeoutExpired:
                editor.kill()
                editor.wait()
    offscreen = where["offscreen"]
    row = {
        "samples": where["samples"],
        "holds": where["holds"],
        "platform": where["platform"],
        "offscreen_ms": offscreen["redrawn_median_ms"],
        "filter_ms": offscreen["filter_ms"],
        **row,
    }
    step = row["step"]["input_to_pixels_median_ms"]
    row["real_to_offscreen"] = round(step / row["offscreen_ms"], 2) if step else None
    if args.json:
        print(json.dumps(row, indent=2))
    else:
        s, d = row["step"], row["drag"]
        print(
            f"{row['samples']:,} samples, {row['holds']} holds: σs slider move → pixels "
            f"{s['input_to_pixels_median_ms']} ms median (p95 {s['input_to_pixels_p95_ms']}), "
            f"{s['paints_per_move_median']} paint(s) a move; the same change in code "
            f"{row['offscreen_ms']} ms ({row['real_to_offscreen']}×); filter alone "
            f"{row['filter_ms']} ms. Drag at 120 Hz: settled "
            f"{d['settled_after_last_move_median_ms']} ms after the last move, "
            f"{d['redraws_per_burst_median']} redraws per "
            f"{d['moves_per_burst']} moves"
        )


if __name__ == "__main__":
    main()
