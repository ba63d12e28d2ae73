"""Editor latency, offscreen: a control change to the finished redraw, and playback frame times.

    python benchmarks/ui_latency.py [--seconds 10]

For sketches of 1,000, 5,000 and 20,000 samples (120 Hz), moves the σs slider and times until the
filter has re-run and the plots and the canvas have repainted (`repaint()` paints synchronously).
The baseline, measured in the same run, is the filter call alone: the ratio shows what the views
add. A hold-weight drag (direct timing) is timed the same way, within the same budget. Then plays
the 5,000-sample sketch for the given seconds and reports frame intervals (mean, 95th
percentile, frames later than 1.5 × the 60 Hz frame time) and how far the playhead drifted from
the wall clock.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from pathlib import Path

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")

import numpy as np
from PySide6.QtCore import QElapsedTimer

from holdframe.core.bilateral import retime
from holdframe.core.trajectory import Trajectory
from holdframe.ui.app import make_application
from holdframe.ui.document import Motion


def sketch(n: int) -> Trajectory:
    t = np.arange(n) / 120.0
    u = t / t[-1] * 2 * np.pi
    x = 480 + 380 * np.sin(3 * u) * np.cos(u)
    y = 320 + 240 * np.sin(2 * u)
    return Trajectory(t, np.c_[x, y])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=10.0, help="playback time to measure")
    args = ap.parse_args()
    app = make_application()
    from holdframe.ui.main_window import MainWindow

    window = MainWindow(data_dir=Path(tempfile.mkdtemp(prefix="holdframe-bench-")))
    window.resize(1400, 860)
    window.show()
    app.processEvents()

    print("| samples | filter alone (ms) | control → redrawn (ms), median | 95th pct | × filter |")
    print("|---|---|---|---|---|")
    for n in (1_000, 5_000, 20_000):
        traj = sketch(n)
        window.doc.set_motion(Motion(traj), "bench")
        app.processEvents()
        filter_ms, redraw_ms = [], []
        for i in range(30):
            value = 150 + (i % 2) * 40  # σs alternating 150 / 190 ms
            start = time.perf_counter()
            retime(traj, window.doc.params)
            filter_ms.append((time.perf_counter() - start) * 1e3)
            start = time.perf_counter()
            window.panel.sigma_s.spin.setValue(value)
            window.panel.plots.repaint()
            window.canvas.repaint()
            redraw_ms.append((time.perf_counter() - start) * 1e3)
        med = statistics.median(redraw_ms)
        p95 = float(np.percentile(redraw_ms, 95))
        base = statistics.median(filter_ms)
        print(f"| {n:,} | {base:.1f} | {med:.1f} | {p95:.1f} | {med / base:.1f}× |", flush=True)

    # a hold-weight drag: the marker moves, the edited warp is applied, plots and canvas redraw
    # (the filter does not re-run: only the timing changed). Same budget as a σs change.
    print("\n| samples | hold-weight drag → redrawn (ms), median | 95th pct |")
    print("|---|---|---|")
    for n in (1_000, 5_000, 20_000):
        window.doc.set_motion(Motion(sketch(n)), "bench")
        app.processEvents()
        doc = window.doc
        inner = [h.source for h in doc.holds if doc.original.start < h.source < doc.original.end]
        source = inner[len(inner) // 2]
        drag_ms = []
        for i in range(30):
            start = time.perf_counter()
            doc.set_hold_weight(source, 1.0 + 0.05 * (i % 20), merge="bench")
            window.panel.plots.repaint()
            window.canvas.repaint()
            drag_ms.append((time.perf_counter() - start) * 1e3)
        med = statistics.median(drag_ms)
        p95 = float(np.percentile(drag_ms, 95))
        print(f"| {n:,} | {med:.1f} | {p95:.1f} |", flush=True)

    window.doc.set_motion(Motion(sketch(5_000)), "bench")
    player = window.player
    player.set_loop(True)
    player.play()
    warm = QElapsedTimer()
    warm.start()
    while warm.elapsed() < 500:  # first paints after a new motion build the cached layers
        app.processEvents()
    player.frame_log = []
    clock = QElapsedTimer()
    clock.start()
    while clock.elapsed() < args.seconds * 1000:
        app.processEvents()
    player.pause()
    log = np.asarray(player.frame_log)
    stamps, heads = log[:, 0], log[:, 1]
    intervals = np.diff(stamps) * 1e3
    frame = 1000 / 60
    late = int(np.sum(intervals > 1.5 * frame))
    if os.environ.get("HOLDFRAME_BENCH_DEBUG"):
        is_late = intervals > 1.5 * frame
        offsets = stamps[1:] - stamps[0]
        for at, dt in zip(offsets[is_late], intervals[is_late], strict=True):
            print(f"late frame at {at:.2f} s: {dt:.1f} ms")
    # how far each shown position is from where the wall clock says it should be (looping)
    duration = window.doc.original.duration
    error = (heads - heads[0]) - (stamps - stamps[0])
    error = (error + duration / 2) % duration - duration / 2
    drift = float(np.max(np.abs(error))) * 1e3
    if os.environ.get("HOLDFRAME_BENCH_DEBUG"):
        worst = int(np.argmax(np.abs(error)))
        print("worst error at frame", worst, "of", len(error), error[max(worst - 3, 0) : worst + 3])
    print(
        f"\nplayback, 5,000 samples, {args.seconds:g} s: {len(stamps)} frames, interval mean "
        f"{intervals.mean():.1f} ms, 95th pct {np.percentile(intervals, 95):.1f} ms, "
        f"max {intervals.max():.1f} ms, late (> {1.5 * frame:.0f} ms) {late}, "
        f"largest playhead error vs the wall clock {drift:.2f} ms"
    )
    window.doc.undo_stack.setClean()
    window.close()


if __name__ == "__main__":
    main()
