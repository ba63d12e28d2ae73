"""The README's pictures of what each cartoon-timing control does: the editor's spacing chart
(a tick per frame along the path, the drawing above, the result below) of one motion at a few
values of one control, stacked and labelled. Run under Xvfb (or offscreen)::

    DISPLAY=:99 python tools/control_pictures.py docs/
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

CONTROLS = {
    # file name: (example or motion, control, values, caption)
    "control-exaggeration.png": (
        "stroke",
        "exaggeration",
        (0.0, 1.0, 2.0),
        "Exaggeration: longer holds (×frames) and deeper eases into and out of them",
    ),
    "control-accent.png": (
        "zigzag",
        "accent",
        (0.0, 1.0, 2.0),
        "Accent: the zig-zag drawn at an even pace lingers on its corners (dashed)",
    ),
    "control-ends.png": (
        "wave",
        "ends",
        ("continue", "rest", "loop"),
        "Ends: leave at the drawn pace, ease out of and into rest, or wrap around as a cycle",
    ),
    "control-ease.png": (
        "stroke",
        "ease",
        (0.0, 0.06, 0.2),
        "Ease (σe, seconds): the spacing smoothed within each move, no sudden change of pace",
    ),
}
#: The chart's size in the pictures, px.
CHART = (1000, 64)


def zigzag():
    """A zig-zag drawn at an even pace: 90° corners, no slowing at them."""
    from holdframe.core.trajectory import Trajectory
    from holdframe.motion import Motion

    corners = np.array([[120, 420], [300, 240], [480, 420], [660, 240], [840, 420]], float)
    seg = np.linalg.norm(np.diff(corners, axis=0), axis=1)
    s = np.r_[0, np.cumsum(seg)]
    t = np.arange(0, s[-1] / 400, 1 / 120)
    along = t * 400
    pts = np.c_[np.interp(along, s, corners[:, 0]), np.interp(along, s, corners[:, 1])]
    return Motion(Trajectory(t, pts))


def main(out: Path) -> None:
    from PySide6.QtCore import QRect, Qt
    from PySide6.QtGui import QColor, QFont, QImage, QPainter

    from holdframe.ui.app import make_application
    from holdframe.ui.main_window import MainWindow
    from holdframe.ui.timing_chart import TimingChart

    app = make_application()
    window = MainWindow(data_dir=out / ".pictures-data")
    window.resize(1400, 900)
    window.show()
    chart = TimingChart(window.doc)
    chart.resize(*CHART)
    app.processEvents()
    for name, (source, key, values, caption) in CONTROLS.items():
        if source == "zigzag":
            window.doc.new()
            window.doc.add_track(zigzag(), name="zig-zag")
        else:
            window.doc.undo_stack.setClean()  # (no "save changes?" between pictures)
            window.open_example(source)
        shots = []
        for value in values:
            window.doc.set_params(key, **{key: value})
            window.doc.wait_for_figures()
            app.processEvents()
            shots.append((value, chart.grab().toImage()))
        width = max(img.width() for _, img in shots)
        label = 150
        height = sum(img.height() for _, img in shots) + 30
        page = QImage(width + label, height, QImage.Format.Format_RGB32)
        page.fill(QColor("#ffffff"))
        painter = QPainter(page)
        font = QFont(window.font())
        font.setPointSizeF(10)
        painter.setFont(font)
        painter.drawText(QRect(6, 4, width + label, 22), Qt.AlignmentFlag.AlignLeft,
                         caption)  # fmt: skip
        y = 30
        for value, img in shots:
            text = f"{key} = {value:g}" if isinstance(value, float) else f"{key} = {value}"
            painter.drawText(QRect(6, y, label - 10, img.height()), Qt.AlignmentFlag.AlignVCenter,
                             text)  # fmt: skip
            painter.drawImage(label, y, img)
            y += img.height()
        painter.end()
        page.save(str(out / name))
        print(out / name)
    window.doc.undo_stack.setClean()
    window.close()


if __name__ == "__main__":
    main(Path(sys.argv[1] if len(sys.argv) > 1 else "docs"))
