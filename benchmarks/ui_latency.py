"""Editor latency, offscreen: a control change to the finished redraw, and playback frame times.

    python benchmarks/ui_latency.py [--seconds 10] [--drag-seconds 10] [--json]

Cases (rows keyed by case in ``--json``):

* sketches of 1,000, 5,000 and 20,000 samples (120 Hz), and the 20,000-sample sketch with the
  Compare Methods window open;
* motion captures of 1,000 and 7,200 frames (the CMU walk, 31 joints, 114 values a pose, played
  forwards and backwards; 7,200 frames is one minute at 120 Hz).

Each moves the σs control and times until the filter has re-run and the plots and the canvas
have repainted (the event loop runs until both have painted). The baseline, measured in the
same run, is the filter call alone: the ratio shows what the views add. Figures that follow a
moment later (off the GUI thread) are not part of a change.

Then a drag: σs moved every 16 ms for ``--drag-seconds`` on the 7,200-frame capture with the
compare window open, resting 0.4 s every 1.5 s, while the event loop runs; reports the largest
block of the GUI thread (the longest gap between two 1 ms timer ticks). The same measure of an
idle event loop, in the same run, shows how much of that is the machine's own stalls (row
``idle-event-loop``). On Linux these rows also give the host's steal time during them
(``steal_ms``: CPU time of this virtual machine given to another guest, all CPUs) and the
largest block with no steal in it (``largest_block_without_steal_ms``): the editor's own.
``--autosave`` adds the same drag with the autosave timer running every second (row
``drag-capture-7200-compare-autosave``). A hold-weight drag (direct timing) is timed like a
σs change, within the same budget (rows ``hold-weight-N``). Then plays the 5,000-sample
sketch for ``--seconds`` and reports frame intervals (mean, 95th percentile, frames later
than 1.5 × the 60 Hz frame time) and how far the playhead drifted from the wall clock.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
import threading
import time
from pathlib import Path

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")

import numpy as np
from PySide6.QtCore import QElapsedTimer, QTimer

from holdframe.core.methods import run_method
from holdframe.core.trajectory import Trajectory
from holdframe.resources import asset
from holdframe.sources.bvh import load_bvh
from holdframe.ui.app import make_application
from holdframe.ui.collector import QuietCollector
from holdframe.ui.document import Motion


def sketch(n: int) -> Trajectory:
    t = np.arange(n) / 120.0
    u = t / t[-1] * 2 * np.pi
    x = 480 + 380 * np.sin(3 * u) * np.cos(u)
    y = 320 + 240 * np.sin(2 * u)
    return Trajectory(t, np.c_[x, y])


def capture(frames: int) -> Motion:
    """The CMU walk played forwards and backwards until it has ``frames`` frames."""
    walk = load_bvh(asset("examples/mocap/cmu_131_01_start_walk_stop.bvh"))
    reps = frames // (2 * len(walk.frames)) + 1
    looped = np.concatenate([walk.frames, walk.frames[::-1]] * reps)[:frames]
    return Motion.from_bvh(walk.with_frames(looped))


def settle(app, window, ms: int = 30) -> None:
    """Let background work finish (figures, the comparison, a change filtering off the GUI
    thread, the distances prepared ahead) so it does not overlap a change.

    And ``ms`` more of the event loop after it: the paint of what arrived last is a posted
    update request, which would otherwise land in (and be timed with) the next change.
    """
    clock = QElapsedTimer()
    while True:
        app.processEvents()
        doc = window.doc
        busy = doc.figures_job.busy or doc.scheduler.quiet_timer.isActive()
        # a change filtering off the GUI thread, and the pair distances prepared ahead
        busy = busy or doc.filter_job.busy or doc.prepare_job.busy
        if window.compare_window is not None and window.compare_window.isVisible():
            busy = busy or window.compare_window.busy
        if busy:
            clock.invalidate()
        elif not clock.isValid():
            clock.start()
        elif clock.elapsed() >= ms:
            return
        time.sleep(0.002)


def repaint(app, window) -> None:
    """Run the event loop until the plots and the canvas have painted the change, as the editor
    does.

    The plots are a graphics scene: a change to its items is processed in a queued call and
    then painted, so a synchronous ``repaint()`` right after the change would miss it (an
    earlier version of this benchmark did, and left the plots' painting out of the figure).
    """
    canvas, plots = window.canvas.paint_count, window.panel.plots.paint_count
    clock = QElapsedTimer()
    clock.start()
    while clock.elapsed() < 2000 and (
        window.canvas.paint_count == canvas or window.panel.plots.paint_count == plots
    ):
        app.processEvents()


def control_latency(app, window, motion: Motion, repeats: int, with_compare: bool) -> dict:
    """Median and 95th percentile of σs change → redrawn, and the filter alone (ms)."""
    window.doc.set_motion(motion, "bench")
    if with_compare:
        window.show_compare()
    settle(app, window)
    filter_ms, redraw_ms, cpu_ms = [], [], []
    for i in range(repeats):
        value = 150 + (i % 2) * 40  # σs alternating 150 / 190 ms
        settings = dict(window.doc.settings["animation-bilateral"], sigma_s=value / 1000)
        start = time.perf_counter()
        run_method("animation-bilateral", motion.trajectory, settings)
        filter_ms.append((time.perf_counter() - start) * 1e3)
        start, cpu = time.perf_counter(), time.thread_time()
        window.panel.sigma_s.spin.setValue(value)
        repaint(app, window)
        redraw_ms.append((time.perf_counter() - start) * 1e3)
        cpu_ms.append((time.thread_time() - cpu) * 1e3)
        settle(app, window)
    if with_compare:
        window.compare_window.close()
    # the first two changes fill the per-motion caches (one per σs value)
    filter_ms, redraw_ms, cpu_ms = filter_ms[2:], redraw_ms[2:], cpu_ms[2:]
    med = statistics.median(redraw_ms)
    base = statistics.median(filter_ms)
    return {
        "samples": len(motion.trajectory),
        "dim": motion.trajectory.dim,
        "filter_ms": round(base, 2),
        "redrawn_median_ms": round(med, 2),
        "redrawn_p95_ms": round(float(np.percentile(redraw_ms, 95)), 2),
        "ratio_to_filter": round(med / base, 2),
        # the GUI thread's own CPU time for the same span: what the editor spends, without
        # the time this shared machine gives to others
        "gui_cpu_median_ms": round(statistics.median(cpu_ms), 2),
    }


class StealSampler:
    """The host's steal time (Linux ``/proc/stat``, all CPUs) sampled every 5 ms in a thread.

    On a virtual machine the host sometimes runs another guest on our CPU: the editor's thread
    stops for that long without having done anything. A block of the GUI thread with steal in
    it is (partly) the machine's; one without is the editor's own. Elsewhere it measures nothing.
    """

    #: /proc/stat counts in these units (USER_HZ), seconds
    TICK = 1.0 / (os.sysconf("SC_CLK_TCK") if hasattr(os, "sysconf") else 100)

    def __init__(self) -> None:
        self.samples: list[tuple[float, int]] = []
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    @staticmethod
    def _steal() -> int | None:
        try:
            with open("/proc/stat") as f:
                return int(f.readline().split()[8])
        except (OSError, IndexError, ValueError):
            return None

    def _run(self) -> None:
        while not self._stop.wait(0.005):
            value = self._steal()
            if value is None:
                return
            self.samples.append((time.perf_counter(), value))

    def __enter__(self) -> StealSampler:
        self._thread.start()
        return self

    def __exit__(self, *_exc) -> None:
        self._stop.set()
        self._thread.join()

    @property
    def available(self) -> bool:
        return len(self.samples) > 1

    def steal_ms(self, start: float, end: float) -> float:
        """Steal counted between ``start`` and ``end`` (perf_counter seconds), ms, all CPUs."""
        inside = [v for t, v in self.samples if start - 0.006 <= t <= end + 0.006]
        return (max(inside) - min(inside)) * self.TICK * 1e3 if len(inside) > 1 else 0.0


def _ticks(app, seconds: float, during: QTimer | None = None) -> list[float]:
    """Times (perf_counter seconds) of the ticks of a 1 ms timer while the event loop runs for
    ``seconds`` (with the timer ``during`` running)."""
    ticks: list[float] = []
    heartbeat = QTimer()
    heartbeat.setInterval(1)
    heartbeat.timeout.connect(lambda: ticks.append(time.perf_counter()))
    heartbeat.start()
    if during is not None:
        during.start()
    clock = QElapsedTimer()
    clock.start()
    while clock.elapsed() < seconds * 1000:
        app.processEvents()
    if during is not None:
        during.stop()
    heartbeat.stop()
    return ticks


def _block_figures(gaps: np.ndarray, ticks: list[float], steal: StealSampler) -> dict:
    """The largest gap, the 99th percentile and the gaps over 50 ms (ms); with the host's steal
    time sampled: the steal during the run and the largest gap with none in it."""
    figures = {
        "largest_block_ms": round(float(gaps.max()), 1),
        "p99_block_ms": round(float(np.percentile(gaps, 99)), 1),
        "blocks_over_50_ms": int(np.sum(gaps > 50)),
    }
    if steal.available:
        figures["steal_ms"] = round(steal.steal_ms(ticks[0], ticks[-1]), 1)
        own = next(
            (gaps[i] for i in np.argsort(gaps)[::-1] if not steal.steal_ms(ticks[i], ticks[i + 1])),
            0.0,
        )
        figures["largest_block_without_steal_ms"] = round(float(own), 1)
    return figures


def blocks(app, seconds: float, during: QTimer | None = None) -> dict:
    """`_block_figures` of the event loop run for ``seconds`` (with ``during`` running)."""
    with StealSampler() as steal:
        ticks = _ticks(app, seconds, during)
    return _block_figures(np.diff(ticks) * 1e3, ticks, steal)


def idle_block(app, seconds: float) -> dict:
    """The same measure with nothing to do: how long this machine stalls an idle event loop."""
    return {"seconds": seconds, **blocks(app, seconds)}


def drag_block(app, window, motion: Motion, seconds: float, autosave: bool) -> dict:
    """Largest GUI-thread block (ms) while σs is dragged with the compare window open.

    σs moves every 16 ms, and every 1.5 s the drag rests for 0.4 s, as a hand does: long enough
    for the compare window (150 ms) and the figures (120 ms) to start their background work,
    which the next move supersedes. ``autosave``: the editor's autosave timer runs too, every
    second (else it is stopped).
    """
    window.doc.set_motion(motion, "bench")
    window.show_compare()
    settle(app, window)
    window._bench_autosaves = 0
    if autosave:
        window._autosave_timer.setInterval(1000)
        window._autosave_timer.start()
    else:
        window._autosave_timer.stop()
    step = QTimer()
    step.setInterval(16)
    values = iter(np.tile(np.r_[np.linspace(120, 300, 40), np.linspace(300, 120, 40)], 1000))
    clock = QElapsedTimer()
    clock.start()

    def move() -> None:
        if clock.elapsed() % 1500 < 1100:  # else the hand rests
            window.panel.sigma_s.spin.setValue(float(next(values)))

    step.timeout.connect(move)
    figures = blocks(app, seconds, step)
    window._autosave_timer.stop()
    window.compare_window.close()
    settle(app, window)
    return {
        "seconds": seconds,
        "samples": len(motion.trajectory),
        **figures,
        "autosaves": int(window._bench_autosaves),
    }


def hold_weight_latency(app, window, n: int) -> dict:
    """A hold-weight drag: the edited warp is applied, plots and canvas redraw (ms).

    The filter does not re-run: only the timing changed. Same budget as a σs change.
    """
    window.doc.set_motion(Motion(sketch(n)), "bench")
    settle(app, window)
    doc = window.doc
    inner = [h.source for h in doc.holds if doc.original.start < h.source < doc.original.end]
    source = inner[len(inner) // 2]
    drag_ms = []
    for i in range(30):
        start = time.perf_counter()
        doc.set_hold_weight(source, 1.0 + 0.05 * (i % 20), merge="bench")
        repaint(app, window)
        drag_ms.append((time.perf_counter() - start) * 1e3)
        app.processEvents()
    return {
        "samples": n,
        "redrawn_median_ms": round(statistics.median(drag_ms), 2),
        "redrawn_p95_ms": round(float(np.percentile(drag_ms, 95)), 2),
    }


def playback(app, window, seconds: float) -> dict:
    window.doc.set_motion(Motion(sketch(5_000)), "bench")
    settle(app, window)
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
    while clock.elapsed() < seconds * 1000:
        app.processEvents()
    player.pause()
    log = np.asarray(player.frame_log)
    stamps, heads = log[:, 0], log[:, 1]
    intervals = np.diff(stamps) * 1e3
    frame = 1000 / 60
    # how far each shown position is from where the wall clock says it should be (looping)
    duration = window.doc.original.duration
    error = (heads - heads[0]) - (stamps - stamps[0])
    error = (error + duration / 2) % duration - duration / 2
    return {
        "seconds": seconds,
        "frames": len(stamps),
        "interval_mean_ms": round(float(intervals.mean()), 1),
        "interval_p95_ms": round(float(np.percentile(intervals, 95)), 1),
        "interval_max_ms": round(float(intervals.max()), 1),
        "late_frames": int(np.sum(intervals > 1.5 * frame)),
        "largest_playhead_error_ms": round(float(np.max(np.abs(error))) * 1e3, 2),
    }


def _steal_text(row: dict) -> str:
    if "steal_ms" not in row:
        return ""
    return (
        f"; the host stole {row['steal_ms']:.0f} ms of CPU meanwhile, the largest block "
        f"without steal in it {row['largest_block_without_steal_ms']:.1f} ms"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=10.0, help="playback time to measure")
    ap.add_argument("--drag-seconds", type=float, default=10.0, help="drag time to measure")
    ap.add_argument("--repeats", type=int, default=22, help="σs changes per case")
    ap.add_argument("--json", action="store_true", help="print one JSON object instead")
    ap.add_argument(
        "--autosave",
        action="store_true",
        help="also drag with the autosave timer running (every 1 s)",
    )
    args = ap.parse_args()
    app = make_application()
    from holdframe.ui.main_window import MainWindow

    window = MainWindow(data_dir=Path(tempfile.mkdtemp(prefix="holdframe-bench-")))
    QuietCollector(window.doc, window)  # as `holdframe` does
    window.resize(1400, 860)
    window.show()
    app.processEvents()
    window._bench_autosaves = 0
    save_now = window.autosave_now

    def counted_autosave() -> None:
        window._bench_autosaves += 1
        save_now()

    window._autosave_timer.timeout.disconnect()
    window._autosave_timer.timeout.connect(counted_autosave)
    out = sys.stdout if not args.json else open(os.devnull, "w")  # noqa: SIM115
    cases = {
        "sketch-1000": (Motion(sketch(1_000)), False),
        "sketch-5000": (Motion(sketch(5_000)), False),
        "sketch-20000": (Motion(sketch(20_000)), False),
        "sketch-20000-compare-open": (Motion(sketch(20_000)), True),
        "capture-1000": (capture(1_000), False),
        "capture-7200": (capture(7_200), False),
    }
    rows = {}
    print(
        "| case | samples × D | filter alone (ms) | control → redrawn (ms), median | 95th pct "
        "| × filter | GUI-thread CPU (ms), median |",
        file=out,
    )
    print("|---|---|---|---|---|---|---|", file=out)
    for name, (motion, with_compare) in cases.items():
        row = control_latency(app, window, motion, args.repeats, with_compare)
        rows[name] = row
        print(
            f"| {name} | {row['samples']:,} × {row['dim']} | {row['filter_ms']:.1f} "
            f"| {row['redrawn_median_ms']:.1f} | {row['redrawn_p95_ms']:.1f} "
            f"| {row['ratio_to_filter']:.1f}× | {row['gui_cpu_median_ms']:.1f} |",
            file=out,
            flush=True,
        )
    print("\n| samples | hold-weight drag → redrawn (ms), median | 95th pct |", file=out)
    print("|---|---|---|", file=out)
    for n in (1_000, 5_000, 20_000):
        row = hold_weight_latency(app, window, n)
        rows[f"hold-weight-{n}"] = row
        print(
            f"| {n:,} | {row['redrawn_median_ms']:.1f} | {row['redrawn_p95_ms']:.1f} |",
            file=out,
            flush=True,
        )
    idle = idle_block(app, args.drag_seconds)
    rows["idle-event-loop"] = idle
    print(
        f"\nidle event loop for {idle['seconds']:g} s (this machine's own stalls): largest block "
        f"{idle['largest_block_ms']:.1f} ms, 99th pct {idle['p99_block_ms']:.1f} ms, "
        f"{idle['blocks_over_50_ms']} over 50 ms{_steal_text(idle)}",
        file=out,
        flush=True,
    )
    for autosave in (False, True) if args.autosave else (False,):
        drag = drag_block(app, window, cases["capture-7200"][0], args.drag_seconds, autosave)
        key = "drag-capture-7200-compare" + ("-autosave" if autosave else "")
        rows[key] = drag
        saving = f", autosave every 1 s ({drag['autosaves']} ticks)" if autosave else ""
        print(
            f"\ndrag σs for {drag['seconds']:g} s on the 7,200-frame capture, compare window "
            f"open{saving}: largest GUI-thread block {drag['largest_block_ms']:.1f} ms, "
            f"99th pct {drag['p99_block_ms']:.1f} ms, {drag['blocks_over_50_ms']} over 50 ms"
            f"{_steal_text(drag)}",
            file=out,
            flush=True,
        )
    play = playback(app, window, args.seconds)
    rows["playback-5000"] = play
    print(
        f"\nplayback, 5,000 samples, {play['seconds']:g} s: {play['frames']} frames, interval "
        f"mean {play['interval_mean_ms']:.1f} ms, 95th pct {play['interval_p95_ms']:.1f} ms, "
        f"max {play['interval_max_ms']:.1f} ms, late (> 25 ms) {play['late_frames']}, "
        f"largest playhead error vs the wall clock {play['largest_playhead_error_ms']:.2f} ms",
        file=out,
    )
    if args.json:
        print(json.dumps({"unit": "ms", "cases": rows}, indent=2))
    window.doc.undo_stack.setClean()
    window.close()


if __name__ == "__main__":
    main()
