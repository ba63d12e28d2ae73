"""Take the README's screenshots of the editor: the real window under Xvfb, driven with
xdotool (real X key presses, clicks and drags), taken with ImageMagick's ``import``.

    Xvfb :99 -screen 0 1920x1200x24 &
    DISPLAY=:99 python tools/screenshots.py docs/            # every shot
    DISPLAY=:99 python tools/screenshots.py docs/ editor-1024x700

Where a shot presses on something (a hold marker, a frame, a key's box), its place is found
by laying out the same window offscreen (this script run with ``--probe``): the layout is the
same code at the same size, and the window sits at the screen's top left (no window manager).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
STROKE = ROOT / "assets" / "examples" / "stroke.json"
HOP = ROOT / "assets" / "examples" / "mocap" / "cmu_131_03_start_hop_stop.bvh"


# -- what the offscreen probe reports ----------------------------------------------------------


def probe(what: str, width: int, height: int) -> dict:
    """Places (window px) in a window of ``width`` × ``height`` showing what ``what`` needs."""
    os.environ["QT_QPA_PLATFORM"] = "offscreen"
    from PySide6.QtCore import QPoint

    from holdframe.ui.app import make_application

    app = make_application()
    from holdframe.ui.main_window import MainWindow
    from holdframe.ui.timing_overlay import frame_handles

    window = MainWindow(data_dir=Path(tempfile.mkdtemp()))
    window.resize(width, height)
    window.show()
    if what == "keys":
        window.new_keyframes()
    else:  # (as the shots' editor opens it: an example opened as one is placed otherwise)
        window.open_file(STROKE, ask=False)
    for _ in range(20):
        app.processEvents()
    canvas = window.canvas

    def at(widget, x: float, y: float) -> list[int]:
        p = widget.mapTo(window, QPoint(round(x), round(y)))
        return [p.x(), p.y()]

    def centre(widget) -> list[int]:
        return at(widget, widget.width() / 2, widget.height() / 2)

    out: dict = {}
    if what in ("path", "perform", "takes"):  # issue 19: points along the stroke's path
        from holdframe.core.path_edit import arc_lengths, point_at

        xy = window.doc.original.points
        s_of = arc_lengths(xy)
        along = point_at(xy, s_of, s_of[-1] * __import__("numpy").linspace(0, 1, 60))
        out["along"] = [at(canvas, canvas.to_widget(*p).x(), canvas.to_widget(*p).y())
                        for p in along.tolist()]  # fmt: skip
    if what == "takes":
        from holdframe.core.trajectory import Trajectory

        window.path_tools.set_performing(True)
        window.doc.perform(Trajectory(range(60), along))  # a second take: the panel shows
        for _ in range(20):
            app.processEvents()
        panel = window.takes_panel
        rect = panel.table.visualItemRect(panel.table.item(0, 1))
        out["row0"] = at(panel.table.viewport(), rect.center().x(), rect.center().y())
        out["ghost"] = centre(panel.ghost_button)
    if what == "holds":
        longest = max(canvas.markers(), key=lambda m: m.frames)
        out["marker"] = at(canvas, longest.at.x(), longest.at.y())
    elif what == "retime":
        times, xy = frame_handles(canvas)
        warp = window.doc.result.warp(times)
        later = window.doc.original.at(warp[12] + 0.2)[0]
        target = canvas.to_widget(later[0], later[1])
        out["frame"] = at(canvas, *xy[12])
        out["to"] = at(canvas, target.x(), target.y())
    elif what == "keys":
        keys = [(150, 470), (330, 170), (560, 420), (790, 200)]
        out["keys"] = [at(canvas, canvas.to_widget(x, y).x(), canvas.to_widget(x, y).y())
                       for x, y in keys]  # fmt: skip
        panel = window.timing_panel
        out["key_index"] = centre(panel.key_index)
        out["key_hold"] = centre(panel.key_hold)
    return out


# -- driving the real window ---------------------------------------------------------------------


def xdotool(*args: object) -> str:
    return subprocess.run(
        ["xdotool", *map(str, args)], check=True, capture_output=True, text=True
    ).stdout


def settle(seconds: float = 0.4) -> None:
    time.sleep(seconds)


class Editor:
    """``holdframe`` with ``args``, its window ``width`` × ``height`` at the screen's top left."""

    def __init__(self, args: list[str], width: int, height: int) -> None:
        self.size = (width, height)
        env = {**os.environ, "HOLDFRAME_DATA_DIR": tempfile.mkdtemp(prefix="holdframe-shots-")}
        env.pop("QT_QPA_PLATFORM", None)
        self.process = subprocess.Popen(["holdframe", *args], env=env)
        self.started = time.monotonic()
        self.window = xdotool("search", "--sync", "--name", " — Holdframe$").split()[0]
        xdotool("windowsize", self.window, width, height)
        xdotool("windowmove", self.window, 0, 0)
        xdotool("windowfocus", self.window)
        settle(2.0)

    def keys(self, *keys: str) -> None:
        for k in keys:
            xdotool("key", k)  # to the focused window: real key events, not sent ones
            settle(0.1)
        settle()

    def type(self, text: str) -> None:
        xdotool("type", "--delay", 60, text)
        settle()

    def click(self, x: int, y: int) -> None:
        xdotool("mousemove", x, y)
        settle(0.1)
        xdotool("click", 1)
        settle()

    def drag(self, start: list[int], end: list[int], steps: int = 12) -> None:
        xdotool("mousemove", *start)
        settle(0.2)
        xdotool("mousedown", 1)
        for i in range(1, steps + 1):
            x = start[0] + (end[0] - start[0]) * i / steps
            y = start[1] + (end[1] - start[1]) * i / steps
            xdotool("mousemove", round(x), round(y))
            settle(0.05)
        xdotool("mouseup", 1)
        settle()

    def park_pointer(self) -> None:
        """The pointer off the window (no hover hint, no tooltip in the shot)."""
        xdotool("mousemove", self.size[0] + 50, self.size[1] + 50)
        settle(0.6)

    def shoot(self, path: Path) -> None:
        # the status bar's passing messages ("Opened …", 4 s) are gone
        settle(max(0.0, self.started + 5.0 - time.monotonic()))
        w, h = self.size
        crop = f"{w}x{h}+0+0"
        subprocess.run(["import", "-window", "root", "-crop", crop, str(path)], check=True)
        print(f"wrote {path}")

    def close(self) -> None:
        self.process.terminate()
        self.process.wait(timeout=10)


def at_frame(editor: Editor, frame: int) -> None:
    """At ``frame`` of the chart rate (Home, then → ``frame`` times)."""
    editor.keys("Home", *["Right"] * frame)


def probed(what: str, width: int, height: int) -> dict:
    out = subprocess.run(
        [sys.executable, __file__, "--probe", what, str(width), str(height)],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    return json.loads(out.strip().splitlines()[-1])


# -- the shots -----------------------------------------------------------------------------------


def first_start(out: Path, width: int, height: int, frame: int = 15) -> None:
    editor = Editor([], width, height)  # the example, playing
    editor.keys("space")  # pause
    at_frame(editor, frame)
    editor.park_pointer()
    editor.shoot(out)
    editor.close()


def diamond_near(editor: Editor, x: int, y: int, reach: int = 60) -> list[int]:
    """The hold diamond drawn in the window near (``x``, ``y``), found in its pixels: markers
    keep the stacking they had (a marker placed once starts where it was), so the window's
    may sit a row above the probe's fresh placement."""
    import numpy as np
    from PIL import Image

    shot = Path(tempfile.mkdtemp()) / "now.png"
    w, h = editor.size
    subprocess.run(["import", "-window", "root", "-crop", f"{w}x{h}+0+0", str(shot)], check=True)
    rgb = np.asarray(Image.open(shot).convert("RGB"), dtype=int)
    hold = np.array([0xC0, 0x39, 0x2B])
    top, left = max(y - reach, 0), max(x - 8, 0)
    near = np.abs(rgb[top : y + 10, left : x + 9] - hold).sum(axis=2) < 40
    rows = np.flatnonzero(near.sum(axis=1) >= 5)  # a diamond's rows (a leader is 1–2 px)
    return [x, int(top + rows.mean())] if len(rows) else [x, y]


def holds(out: Path) -> None:
    places = probed("holds", 1400, 860)
    editor = Editor([str(STROKE)], 1400, 860)
    marker = diamond_near(editor, *places["marker"])
    editor.drag(marker, [marker[0], marker[1] - 60])  # weight 1 → 2
    editor.keys("o")  # onion skin
    at_frame(editor, 44)
    editor.park_pointer()
    editor.shoot(out)
    editor.close()


def retime(out: Path) -> None:
    places = probed("retime", 1400, 860)
    editor = Editor([str(STROKE)], 1400, 860)
    editor.keys("r", "o")  # Retime mode, onion skin
    editor.drag(places["frame"], places["to"])
    editor.park_pointer()
    editor.shoot(out)
    editor.close()


def keys(out: Path) -> None:
    places = probed("keys", 1400, 860)
    editor = Editor([str(STROKE)], 1400, 860)
    editor.keys("ctrl+shift+k")  # File ▸ New Keyframe Animation
    for x, y in places["keys"]:
        editor.click(x, y)
    editor.click(*places["key_index"])
    editor.keys("ctrl+a")
    editor.type("2")
    editor.keys("Return")
    editor.click(*places["key_hold"])
    editor.keys("ctrl+a")
    editor.type("7")  # 7 frames at 24 fps
    editor.keys("Return", "Home")
    editor.park_pointer()
    editor.shoot(out)
    editor.close()


def mocap(out: Path) -> None:
    editor = Editor([str(HOP)], 1400, 860)
    at_frame(editor, 160)  # in the hop
    editor.park_pointer()
    editor.shoot(out)
    editor.close()


def path_mode(out: Path) -> None:
    """Path mode: a pull in progress, its falloff shown."""
    places = probed("path", 1400, 860)
    editor = Editor([str(STROKE)], 1400, 860)
    editor.keys("Home", "p")  # at the start, Path mode
    grab = places["along"][40]
    xdotool("mousemove", *grab)
    settle(0.2)
    xdotool("mousedown", 1)
    for i in range(1, 13):
        xdotool("mousemove", grab[0] + 3 * i, grab[1] - 5 * i)
        settle(0.05)
    settle(0.6)
    editor.shoot(out)
    xdotool("mouseup", 1)
    editor.close()


def perform(out: Path) -> None:
    """Perform: a take being dragged along the path (the ink, dashed)."""
    places = probed("perform", 1400, 860)
    editor = Editor([str(STROKE)], 1400, 860)
    editor.keys("Home", "shift+p")
    along = places["along"]
    xdotool("mousemove", along[0][0] + 3, along[0][1] + 3)
    settle(0.2)
    xdotool("mousedown", 1)
    for p in along[1:38]:
        xdotool("mousemove", p[0] + 3, p[1] + 3)
        settle(0.04)
    settle(0.6)
    editor.shoot(out)
    for p in along[38:]:
        xdotool("mousemove", p[0] + 3, p[1] + 3)
        settle(0.02)
    xdotool("mouseup", 1)
    editor.close()


def takes(out: Path) -> None:
    """The takes panel after a performance: the drawn take as a ghost beside the performed."""
    places = probed("takes", 1400, 860)
    editor = Editor([str(STROKE)], 1400, 860)
    editor.keys("Home", "shift+p")
    along = places["along"]
    xdotool("mousemove", along[0][0] + 3, along[0][1] + 3)
    xdotool("mousedown", 1)
    for i, p in enumerate(along[1:]):
        xdotool("mousemove", p[0] + 3, p[1] + 3)
        settle(0.09 if 20 < i < 30 else 0.03)  # slow through the middle
    xdotool("mouseup", 1)
    settle(1.0)
    editor.click(*places["row0"])
    editor.click(*places["ghost"])
    at_frame(editor, 30)
    editor.park_pointer()
    editor.shoot(out)
    editor.close()


def look(out: Path, frame: int = 34) -> None:
    """The cartoon look: a simulated bounce, oriented along its path and squashed, onion skin on,
    at the first bounce."""
    folder = Path(tempfile.mkdtemp(prefix="holdframe-look-"))
    ball, shown = folder / "ball.json", folder / "ball-look.json"
    subprocess.run(["holdframe", "simulate", "bounce", "-o", str(ball)], check=True)
    subprocess.run(
        ["holdframe", "retime", str(ball), "-o", str(shown), "--orient", "--squash", "1"],
        check=True,
    )
    editor = Editor([str(shown)], 1400, 860)
    editor.keys("o")  # onion skin
    at_frame(editor, frame)
    editor.park_pointer()
    editor.shoot(out)
    editor.close()


SHOTS = {
    "editor-1024x700": lambda d: first_start(d / "editor-1024x700.png", 1024, 700),
    "editor-1600x1000": lambda d: first_start(d / "editor-1600x1000.png", 1600, 1000),
    "screenshot": lambda d: first_start(d / "screenshot.png", 1400, 860),
    "ease": lambda d: first_start(d / "ease.png", 1600, 1000, frame=40),  # the figures too
    "timing-holds": lambda d: holds(d / "timing-holds.png"),
    "timing-retime": lambda d: retime(d / "timing-retime.png"),
    "timing-keys": lambda d: keys(d / "timing-keys.png"),
    "mocap": lambda d: mocap(d / "mocap.png"),
    "path-mode": lambda d: path_mode(d / "path-mode.png"),
    "perform": lambda d: perform(d / "perform.png"),
    "takes": lambda d: takes(d / "takes.png"),
    "look": lambda d: look(d / "look.png"),
}


def main(argv: list[str]) -> None:
    if argv[:1] == ["--probe"]:
        print(json.dumps(probe(argv[1], int(argv[2]), int(argv[3]))))
        os._exit(0)  # no teardown of the offscreen window needed
    if not argv or "DISPLAY" not in os.environ:
        sys.exit(__doc__)
    folder = Path(argv[0])
    for name in argv[1:] or list(SHOTS):
        SHOTS[name](folder)


if __name__ == "__main__":
    main(sys.argv[1:])
