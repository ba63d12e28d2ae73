"""Editor latency, offscreen: a control change to the finished redraw, drags, and playback.

    python benchmarks/ui_latency.py [--cases NAME,...] [--input FILE] [--repeats 22]
                                    [--seconds 10] [--drag-seconds 10] [--autosave] [--json]

Cases (rows keyed by case in ``--json``; ``--cases`` picks some, by name or shell pattern,
e.g. ``stroke-*``):

* ``stroke-N``: hand-drawn strokes that pause about every second (`strokes.paused_stroke`) of
  1,000, 5,000, 20,000, 50,000 and 100,000 input events; ``stroke-20000-sweep``: the same
  20,000-event stroke with σs set across its whole range (1 ms … 10 s, log-spaced);
  ``stroke-20000-compare-open``: with the Compare Methods window open;
* ``capture-1min``, ``capture-5min``, ``capture-10min``: motion captures of 7,200, 36,000 and
  72,000 frames (the CMU walk, 31 joints, 114 values a pose, played forwards and backwards);
* ``hold-weight-N``: a hold's weight dragged (direct timing; the filter does not re-run);
* ``scene-10x5000``: ten tracks of 5,000-event strokes, σs changed on one of them; and
  ``playback-scene-10x5000``: all ten played for ``--seconds``;
* ``view-scene-10x5000``, ``view-stroke-20000``: the canvas zoomed and panned as a hand does
  (bursts of wheel steps and pan moves 40 ms apart): a step → painted, and the fresh drawing
  once the view rests;
* ``drag-stroke-100000``: σs dragged on the 100,000-event stroke (a move every 16 ms, resting
  0.4 s every 1.5 s): the largest block of the GUI thread, and how long after the last move of
  each burst its result was drawn; ``drag-capture-1min-compare`` (``-autosave`` with
  ``--autosave``): the same on the one-minute capture with Compare Methods open;
* ``idle-event-loop``: the same block measure with nothing to do (this machine's own stalls);
* ``playback-5000``: the 5,000-event stroke played for ``--seconds``.

``--input FILE`` runs the rows on a motion of your own instead (any file the editor opens: a
timed path of any version, a scene, BVH): ``input`` (σs changes), ``input-sweep``,
``input-hold-weight`` (a path with holds), ``input-drag``, ``input-playback`` and ``input-view``.

A change is timed from setting the control until the result of the new value is shown and the
plots **and** the canvas have painted it, the event loop running as in the editor (a change
computed off the GUI thread counts until its result arrives and is painted). The baseline,
measured in the same run, is the filter alone (`pipeline.evaluate` of the track: the method,
its cartoon timing and the timing edits): ``ratio_to_filter`` shows what the views add. Each
row also gives the hold markers of the result (``holds``) and the GUI thread's own CPU time.
Figures that follow a moment later (off the GUI thread) are not part of a change; the GUI
thread's CPU time "until idle" counts everything a change costs it, what follows included (the
figures landing, the paints after), until the editor rests again.

A block is the longest gap between two ticks of a 1 ms timer while the event loop runs. On
Linux the block rows also give the host's steal time (``steal_ms``: CPU time of this virtual
machine given to another guest) and the largest block with no steal in it.
"""

from __future__ import annotations

import argparse
import fnmatch
import json
import os
import statistics
import sys
import tempfile
import threading
import time
from collections.abc import Callable
from pathlib import Path

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")
sys.path.insert(0, str(Path(__file__).resolve().parent))

import numpy as np
from PySide6.QtCore import QElapsedTimer, QEventLoop, QPoint, QTimer

from holdframe.core.limits import SIGMA_S_MAX, SIGMA_S_MIN
from holdframe.resources import asset
from holdframe.scene.pipeline import evaluate
from holdframe.sources.bvh import load_bvh
from holdframe.ui.app import make_application
from holdframe.ui.collector import QuietCollector
from holdframe.ui.document import Motion
from strokes import paused_stroke

#: Frames of the captures (120 Hz): one, five and ten minutes.
CAPTURES = {"capture-1min": 7_200, "capture-5min": 36_000, "capture-10min": 72_000}
STROKES = (1_000, 5_000, 20_000, 50_000, 100_000)
#: σs values of a control change (ms), alternating.
SIGMA_STEPS = (150, 190)


def stroke(n: int, seed: int = 0) -> Motion:
    return Motion(paused_stroke(n, seed))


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
    deadline = QElapsedTimer()
    deadline.start()
    while deadline.elapsed() < 120_000:
        app.processEvents()
        doc = window.doc
        busy = doc.scheduler.busy()
        if window.compare_window is not None and window.compare_window.isVisible():
            busy = busy or window.compare_window.busy
        if busy:
            clock.invalidate()
        elif not clock.isValid():
            clock.start()
        elif clock.elapsed() >= ms:
            return
        time.sleep(0.002)


class Shown:
    """Counts the results the document shows, and the paints of canvas and plots after each."""

    def __init__(self, window) -> None:
        self.window = window
        self.results = 0
        self.at: tuple[int, int] = (0, 0)
        window.doc.resultChanged.connect(self._result)

    def _result(self) -> None:
        self.results += 1
        self.at = (self.window.canvas.paint_count, self.window.panel.plots.paint_count)

    def painted(self) -> bool:
        """Whether canvas and plots have both painted since the last result was shown (plots
        scrolled out of view are not painted, nor waited for)."""
        w = self.window
        plots = w.panel.plots
        plots_done = plots.paint_count > self.at[1] or plots.viewport().visibleRegion().isEmpty()
        return w.canvas.paint_count > self.at[0] and plots_done


_WAKE = None


def wait(app) -> None:
    """Process events, sleeping until the next one arrives, as the editor's event loop does
    (a loop that spins would take the GIL from a change filtering off the GUI thread); a
    1 ms timer wakes it to look again."""
    global _WAKE
    if _WAKE is None:
        _WAKE = QTimer()
        _WAKE.setInterval(1)
        _WAKE.start()
    app.processEvents(QEventLoop.ProcessEventsFlag.WaitForMoreEvents)


def redrawn(app, window, shown: Shown, results_before: int, limit_ms: int = 60_000) -> None:
    """Run the event loop until a new result is shown, no change is still filtering, and the
    plots and the canvas have painted it, as the editor does.

    The plots are a graphics scene: a change to its items is processed in a queued call and
    then painted, so a synchronous ``repaint()`` right after the change would miss it.
    """
    clock = QElapsedTimer()
    clock.start()
    doc = window.doc
    while clock.elapsed() < limit_ms:
        if shown.results > results_before and not doc.filtering and shown.painted():
            return
        wait(app)


def filter_alone(doc) -> float:
    """The current track's pipeline (method, cartoon timing, timing edits) alone, ms."""
    track = doc.track
    start = time.perf_counter()
    evaluate(track, doc.chart_fps)
    return (time.perf_counter() - start) * 1e3


def _summary(doc, filter_ms: list[float], redraw_ms: list[float], cpu_ms: list[float]) -> dict:
    med = statistics.median(redraw_ms)
    base = statistics.median(filter_ms)
    return {
        "samples": len(doc.original),
        "dim": doc.original.dim,
        "holds": len(doc.holds),
        "filter_ms": round(base, 2),
        "redrawn_median_ms": round(med, 2),
        "redrawn_p95_ms": round(float(np.percentile(redraw_ms, 95)), 2),
        "ratio_to_filter": round(med / base, 2),
        # the GUI thread's own CPU time for the same span: what the editor spends, without
        # the time this shared machine gives to others
        "gui_cpu_median_ms": round(statistics.median(cpu_ms), 2),
    }


def sigma_latency(app, window, shown: Shown, values_ms: list[float]) -> dict:
    """σs set to each of ``values_ms`` in turn: median and 95th percentile of change →
    redrawn, and the filter alone for the same settings (ms)."""
    doc = window.doc
    filter_ms, redraw_ms, cpu_ms, all_cpu_ms = [], [], [], []
    for value in values_ms:
        if abs(window.panel.sigma_s.spin.value() - value) < 1e-9:
            continue  # shown already: setting it changes nothing, no result would come
        settle(app, window)
        before = shown.results
        start, cpu = time.perf_counter(), time.thread_time()
        window.panel.sigma_s.spin.setValue(value)
        redrawn(app, window, shown, before)
        redraw_ms.append((time.perf_counter() - start) * 1e3)
        cpu_ms.append((time.thread_time() - cpu) * 1e3)
        settle(app, window)
        # with what followed the change on the GUI thread (its figures landing, the paints
        # after it) until the editor was idle again
        all_cpu_ms.append((time.thread_time() - cpu) * 1e3)
        filter_ms.append(filter_alone(doc))
    row = _summary(doc, filter_ms, redraw_ms, cpu_ms)
    row["gui_cpu_until_idle_median_ms"] = round(statistics.median(all_cpu_ms), 2)
    return row


def control_latency(app, window, shown: Shown, repeats: int) -> dict:
    """σs alternating between `SIGMA_STEPS`; the first two changes, which fill the per-motion
    caches (one per σs value), are left out."""
    values = [SIGMA_STEPS[i % 2] for i in range(repeats + 2)]
    sigma_latency(app, window, shown, values[:2])
    return sigma_latency(app, window, shown, values[2:])


def sweep_latency(app, window, shown: Shown, repeats: int) -> dict:
    """σs across its whole range, log-spaced, up and down (each value met twice: the second
    time its distances are kept)."""
    up = np.geomspace(max(SIGMA_S_MIN * 1000, 1.0), SIGMA_S_MAX * 1000, max(repeats // 2, 4))
    values = [float(v) for v in np.r_[up, up[::-1]]]
    row = sigma_latency(app, window, shown, values)
    row["sigma_s_ms"] = [round(values[0], 1), round(max(values), 1)]
    return row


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
        wait(app)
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


def drag_block(
    app, window, shown: Shown, seconds: float, compare: bool = False, autosave: bool = False
) -> dict:
    """Largest GUI-thread block (ms) while σs is dragged, and how soon each burst's last value
    is drawn.

    σs moves every 16 ms, and every 1.5 s the drag rests for 0.4 s, as a hand does: long enough
    for the compare window (150 ms) and the figures (120 ms) to start their background work,
    which the next move supersedes. ``follow_ms`` is, per rest (and at the end of the drag),
    the time from the last move until the result of its value has been shown and painted; a
    rest that ends before it is drawn counts nothing. ``autosave``: the editor's
    autosave timer runs too, every second (else it is stopped).
    """
    doc = window.doc
    if compare:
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
    state = {"last": None, "value": None, "follow": []}

    def move() -> None:
        if clock.elapsed() % 1500 < 1100:  # else the hand rests
            value = float(next(values))
            window.panel.sigma_s.spin.setValue(value)
            # the value as the control rounds it, which the document is given
            state["last"], state["value"] = time.perf_counter(), window.panel.sigma_s.value()
        elif state["last"] is not None:
            shown_value = doc.settings["animation-bilateral"]["sigma_s"] * 1000
            drawn = not doc.filtering and shown.painted()
            if drawn and abs(shown_value - state["value"]) < 1e-6 * max(1.0, shown_value):
                state["follow"].append((time.perf_counter() - state["last"]) * 1e3)
                state["last"] = None

    step.timeout.connect(move)
    figures = blocks(app, seconds, step)
    if state["last"] is not None:  # the drag ended in a burst: its last value, drawn
        clock.restart()
        while clock.elapsed() < 30_000:
            shown_value = doc.settings["animation-bilateral"]["sigma_s"] * 1000
            same = abs(shown_value - state["value"]) < 1e-6 * max(1.0, shown_value)
            if not doc.filtering and shown.painted() and same:
                state["follow"].append((time.perf_counter() - state["last"]) * 1e3)
                break
            wait(app)
    window._autosave_timer.stop()
    if compare:
        window.compare_window.close()
    settle(app, window)
    follow = state["follow"]
    return {
        "seconds": seconds,
        "samples": len(doc.original),
        "holds": len(doc.holds),
        **figures,
        "follow_median_ms": round(statistics.median(follow), 1) if follow else None,
        "follow_max_ms": round(max(follow), 1) if follow else None,
        "autosaves": int(window._bench_autosaves),
    }


def hold_weight_latency(app, window, shown: Shown, repeats: int = 30) -> dict | None:
    """A hold-weight drag: the edited warp is applied, plots and canvas redraw (ms).

    The filter does not re-run: only the timing changed. Same budget as a σs change. None when
    the motion has no hold inside it.
    """
    settle(app, window)
    doc = window.doc
    inner = [h.source for h in doc.holds if doc.original.start < h.source < doc.original.end]
    if not inner or not doc.retimes:
        return None
    source = inner[len(inner) // 2]
    drag_ms = []
    for i in range(repeats):
        before = shown.results
        start = time.perf_counter()
        doc.set_hold_weight(source, 1.0 + 0.05 * (i % 20), merge="bench")
        redrawn(app, window, shown, before)
        drag_ms.append((time.perf_counter() - start) * 1e3)
        app.processEvents()
    return {
        "samples": len(doc.original),
        "holds": len(doc.holds),
        "redrawn_median_ms": round(statistics.median(drag_ms), 2),
        "redrawn_p95_ms": round(float(np.percentile(drag_ms, 95)), 2),
    }


def _wheel_at(canvas, point, notches: float):
    from PySide6.QtCore import QPoint, Qt
    from PySide6.QtGui import QWheelEvent

    return QWheelEvent(
        point,
        canvas.mapToGlobal(point),
        QPoint(0, 0),
        QPoint(0, round(120 * notches)),
        Qt.MouseButton.NoButton,
        Qt.KeyboardModifier.NoModifier,
        Qt.ScrollPhase.NoScrollPhase,
        False,
    )


def view_latency(app, window, bursts: int = 6, steps: int = 6) -> dict:
    """Zoom and pan the canvas as a hand does: bursts of wheel steps (and of pan moves, as a
    middle-button drag makes them: `MotionCanvas.pan_by`) 40 ms apart, each timed from the
    event to the canvas's paint, and the fresh drawing once the view rests: how long after
    the last step it is painted, its paint, and the largest block of the GUI thread meanwhile
    (its paths are stroked off it), ms."""
    from PySide6.QtCore import QPointF
    from PySide6.QtWidgets import QApplication

    settle(app, window)
    canvas = window.canvas
    step_ms, rest_ms, fresh_ms, block_ms = [], [], [], []
    point = QPointF(canvas.width() * 0.4, canvas.height() * 0.45)
    for burst in range(bursts):
        for i in range(steps):
            painted = canvas.paint_count
            start = time.perf_counter()
            if burst % 2 == 0:  # in on one burst, out on the next
                QApplication.sendEvent(
                    canvas, _wheel_at(canvas, point, 1 if burst % 4 == 0 else -1)
                )
            else:
                canvas.pan_by(6.0 if i % 2 else -6.0, 3.0)
            while canvas.paint_count == painted:
                wait(app)
            step_ms.append((time.perf_counter() - start) * 1e3)
            pause = QElapsedTimer()
            pause.start()
            while pause.elapsed() < 40:
                wait(app)
        drawn = canvas.base_draws
        rested = last = time.perf_counter()
        # the view rests: drawn afresh (a light one was, on every step)
        while canvas.moving_view and canvas.base_draws == drawn:
            wait(app)
            now = time.perf_counter()
            block_ms.append((now - last) * 1e3)
            last = now
        fresh_ms.append((time.perf_counter() - rested) * 1e3 if block_ms else 0.0)
        rest_ms.append(canvas.last_paint_ms)
        settle(app, window, 60)
    return {
        "samples": sum(len(t.motion.trajectory) for t in window.doc.tracks),
        "tracks": len(window.doc.tracks),
        "step_median_ms": round(statistics.median(step_ms), 2),
        "step_p95_ms": round(float(np.percentile(step_ms, 95)), 2),
        "rest_redraw_median_ms": round(statistics.median(rest_ms), 2),
        "fresh_after_rest_median_ms": round(statistics.median(fresh_ms), 1),
        "largest_block_at_rest_ms": round(max(block_ms, default=0.0), 1),
    }


def view_text(name: str, row: dict) -> str:
    return (
        f"{name}: {row['tracks']} track(s), {row['samples']:,} samples: a zoom or pan step → "
        f"painted {row['step_median_ms']:.1f} ms median ({row['step_p95_ms']:.1f} 95th pct); "
        f"drawn afresh {row['fresh_after_rest_median_ms']:.0f} ms after the last step (its "
        f"paint {row['rest_redraw_median_ms']:.1f} ms; largest GUI-thread block meanwhile "
        f"{row['largest_block_at_rest_ms']:.1f} ms)"
    )


def playback(app, window, seconds: float) -> dict:
    """Play the document for ``seconds``: frame intervals and drift from the wall clock."""
    settle(app, window)
    player = window.player
    player.set_loop(True)
    player.play()
    warm = QElapsedTimer()
    warm.start()
    while warm.elapsed() < 500:  # first paints after a new motion build the cached layers
        wait(app)
    player.frame_log = []
    clock = QElapsedTimer()
    clock.start()
    while clock.elapsed() < seconds * 1000:
        wait(app)
    player.pause()
    log = np.asarray(player.frame_log)
    player.frame_log = None
    stamps, heads = log[:, 0], log[:, 1]
    intervals = np.diff(stamps) * 1e3
    frame = 1000 / 60
    # how far each shown position is from where the wall clock says it should be (looping)
    start, end = window.doc.time_range()
    duration = end - start
    error = (heads - heads[0]) - (stamps - stamps[0])
    error = (error + duration / 2) % duration - duration / 2
    return {
        "seconds": seconds,
        "tracks": len(window.doc.shown_tracks()),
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


def open_motion(app, window, motion: Motion) -> None:
    window.doc.replace_with(_one_track(motion), None)
    settle(app, window)


def _one_track(motion: Motion):
    from holdframe.scene.model import Scene, Track

    return Scene((Track(name="bench", motion=motion),))


def open_scene(app, window, tracks: int, samples: int) -> None:
    """A scene of ``tracks`` strokes of ``samples`` events each (different strokes), the
    middle one current."""
    from holdframe.scene.model import Scene, Track

    scene = Scene(
        tuple(Track(name=f"stroke {i + 1}", motion=stroke(samples, i)) for i in range(tracks))
    )
    window.doc.replace_with(scene, None)
    window.doc.select_track(scene.tracks[tracks // 2].id)
    # the tracks list pushes the plots below the panel's fold; scrolled to them, so that
    # their paint is part of what is measured (plots out of view are not painted at all)
    bar = window.panel_scroll.verticalScrollBar()
    bar.setValue(window.panel.plots.mapTo(window.panel, QPoint(0, 0)).y())
    settle(app, window)


def control_text(name: str, row: dict) -> str:
    return (
        f"| {name} | {row['samples']:,} × {row['dim']} | {row['holds']} | {row['filter_ms']:.1f} "
        f"| {row['redrawn_median_ms']:.1f} | {row['redrawn_p95_ms']:.1f} "
        f"| {row['ratio_to_filter']:.1f}× | {row['gui_cpu_median_ms']:.1f} "
        f"| {row.get('gui_cpu_until_idle_median_ms', float('nan')):.1f} |"
    )


CONTROL_HEADER = (
    "| case | samples × D | holds | filter alone (ms) | control → redrawn (ms), median "
    "| 95th pct | × filter | GUI-thread CPU (ms), median | GUI-thread CPU until idle (ms), "
    "median |\n|---|---|---|---|---|---|---|---|---|"
)


def block_text(name: str, row: dict) -> str:
    follow = ""
    if row.get("follow_median_ms") is not None:
        follow = (
            f"; result drawn {row['follow_median_ms']:.0f} ms after the last move "
            f"(median; at most {row['follow_max_ms']:.0f})"
        )
    return (
        f"{name} for {row['seconds']:g} s: largest GUI-thread block "
        f"{row['largest_block_ms']:.1f} ms, 99th pct {row['p99_block_ms']:.1f} ms, "
        f"{row['blocks_over_50_ms']} over 50 ms{follow}{_steal_text(row)}"
    )


def playback_text(name: str, row: dict) -> str:
    return (
        f"{name}: {row['tracks']} track(s), {row['seconds']:g} s, {row['frames']} frames, "
        f"interval mean {row['interval_mean_ms']:.1f} ms, 95th pct "
        f"{row['interval_p95_ms']:.1f} ms, max {row['interval_max_ms']:.1f} ms, late (> 25 ms) "
        f"{row['late_frames']}, largest playhead error {row['largest_playhead_error_ms']:.2f} ms"
    )


def plan(args) -> list[tuple[str, Callable[[], tuple[str, dict | None]]]]:
    """The cases to run, in order: (name, run) with run() → (kind of row, row)."""
    app, window, shown = args.app, args.window, args.shown
    rep = args.repeats

    def control(make: Callable[[], None], sweep: bool = False, compare: bool = False):
        def run():
            make()
            if compare:
                window.show_compare()
            row = (sweep_latency if sweep else control_latency)(app, window, shown, rep)
            if compare:
                window.compare_window.close()
            return "control", row

        return run

    def weight(make):
        return lambda: (make(), ("weight", hold_weight_latency(app, window, shown)))[1]

    def drag(make, compare=False, autosave=False):
        def run():
            make()
            return "block", drag_block(app, window, shown, args.drag_seconds, compare, autosave)

        return run

    def play(make):
        return lambda: (make(), ("play", playback(app, window, args.seconds)))[1]

    def view(make):
        return lambda: (make(), ("view", view_latency(app, window)))[1]

    if args.input:

        def opened() -> None:
            window.doc.load(args.input)
            settle(app, window)

        return [
            ("input", control(opened)),
            ("input-sweep", control(opened, sweep=True)),
            ("input-hold-weight", weight(opened)),
            ("input-drag", drag(opened)),
            ("input-playback", play(opened)),
            ("input-view", view(opened)),
        ]
    cases: list[tuple[str, Callable]] = []
    for n in STROKES:
        cases.append((f"stroke-{n}", control(lambda n=n: open_motion(app, window, stroke(n)))))
    s20 = lambda: open_motion(app, window, stroke(20_000))  # noqa: E731
    cases.append(("stroke-20000-sweep", control(s20, sweep=True)))
    cases.append(("stroke-20000-compare-open", control(s20, compare=True)))
    for name, frames in CAPTURES.items():
        cases.append((name, control(lambda f=frames: open_motion(app, window, capture(f)))))
    for n in (1_000, 5_000, 20_000):
        cases.append((f"hold-weight-{n}", weight(lambda n=n: open_motion(app, window, stroke(n)))))
    scene = lambda: open_scene(app, window, 10, 5_000)  # noqa: E731
    cases.append(("scene-10x5000", control(scene)))
    cases.append(("playback-scene-10x5000", play(scene)))
    cases.append(("view-scene-10x5000", view(scene)))
    cases.append(("view-stroke-20000", view(s20)))
    cases.append(("idle-event-loop", lambda: ("block", idle_block(app, args.drag_seconds))))
    s100 = lambda: open_motion(app, window, stroke(100_000))  # noqa: E731
    cases.append(("drag-stroke-100000", drag(s100)))
    c1 = lambda: open_motion(app, window, capture(7_200))  # noqa: E731
    cases.append(("drag-capture-1min-compare", drag(c1, compare=True)))
    if args.autosave:
        cases.append(("drag-capture-1min-compare-autosave", drag(c1, True, True)))
    s5 = lambda: open_motion(app, window, stroke(5_000))  # noqa: E731
    cases.append(("playback-5000", play(s5)))
    return cases


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=10.0, help="playback time to measure")
    ap.add_argument("--drag-seconds", type=float, default=10.0, help="drag time to measure")
    ap.add_argument("--repeats", type=int, default=22, help="σs changes per case")
    ap.add_argument("--cases", default="", help="comma-separated case names or patterns")
    ap.add_argument("--input", type=Path, help="run the rows on this motion file instead")
    ap.add_argument("--json", action="store_true", help="print one JSON object instead")
    ap.add_argument(
        "--autosave",
        action="store_true",
        help="also drag with the autosave timer running (every 1 s)",
    )
    args = ap.parse_args()
    if args.input is not None and not args.input.is_file():
        ap.error(f"{args.input}: no such file")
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
    args.app, args.window, args.shown = app, window, Shown(window)
    out = sys.stdout if not args.json else open(os.devnull, "w")  # noqa: SIM115
    wanted = [c for c in args.cases.split(",") if c]
    rows: dict[str, dict | None] = {}
    header_done = False
    for name, run in plan(args):
        if wanted and not any(fnmatch.fnmatchcase(name, w) for w in wanted):
            continue
        kind, row = run()
        rows[name] = row
        if row is None:
            print(f"{name}: nothing to measure (no hold)", file=out, flush=True)
        elif kind in ("control", "weight"):
            if kind == "weight":
                row = {**row, "dim": 2, "filter_ms": float("nan"), "ratio_to_filter": 0.0}
                row.setdefault("gui_cpu_median_ms", float("nan"))
            if not header_done:
                print(CONTROL_HEADER, file=out)
                header_done = True
            print(control_text(name, row), file=out, flush=True)
        elif kind == "block":
            print(block_text(name, row), file=out, flush=True)
        elif kind == "view":
            print(view_text(name, row), file=out, flush=True)
        else:
            print(playback_text(name, row), file=out, flush=True)
    if args.json:
        print(json.dumps({"unit": "ms", "cases": rows}, indent=2))
    window.doc.undo_stack.setClean()
    window.close()


if __name__ == "__main__":
    main()
