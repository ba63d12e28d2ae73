"""The editor's document: the one source of truth that every view observes.

It holds the original motion, the selected method and every method's settings, the current
result, the playhead and the file it belongs to. Every edit goes through the undo stack. Views
never run a filter; they listen to the signals and read the state.
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from PySide6.QtCore import QObject, QTimer, Signal
from PySide6.QtGui import QUndoCommand, QUndoStack

from holdframe.core.bilateral import FilterParams, prepare_pairs
from holdframe.core.errors import HoldframeError
from holdframe.core.limits import SIGMA_S_MAX
from holdframe.core.methods import (
    METHODS,
    MethodResult,
    filter_params,
    fresh_work,
    method,
    run_method,
)
from holdframe.core.metrics import (
    TimingFigures,
    TimingReference,
    extreme_times,
    timing_figures,
    timing_reference,
)
from holdframe.core.timed_path import (
    TimedPath,
    read_text,
    write_json_atomic,
)
from holdframe.core.timing import (
    MAX_INSERTED_FRAMES,
    TIMING_KEY,
    Hold,
    TimingEdits,
    frames_in,
    source_tolerance,
    timed_result,
    timing_from_json,
    with_inserted,
    with_pin,
    with_weight,
    without_pin,
)
from holdframe.core.trajectory import CHART_FPS, FloatArray, Trajectory, frame_times
from holdframe.motion import (  # noqa: F401  (Motion and the mocap helpers re-exported)
    RIGID,
    Motion,
    MotionKind,
    kind_extra,
    kind_keys,
    kind_named,
    mocap_column_label,
    mocap_forward_column,
    motion_from_timed_path,
)
from holdframe.snapshot import ABF, EDITOR_KEY, DocumentSnapshot, extra_json, snapshot_json
from holdframe.sources.bvh import BVH
from holdframe.ui.background import LatestJob
from holdframe.workers import run_in_worker

#: Quiet time (ms) after the last change before a method that moves poses is measured.
FIGURES_DELAY_MS = 120
#: Time (ms) after a change before its quick figures are measured: the curves and the canvas are
#: redrawn first, within the frame, and the figures follow; a drag measures them at most this
#: often (the last change's figures always are).
QUICK_FIGURES_DELAY_MS = 30
#: The filter's kept pair distances are computed ahead, off the GUI thread, for σs up to this
#: multiple of the current σs: a σs drag upwards then finds them ready instead of computing
#: each new offset in the drag (≈ 1 ms an offset on a 114-value capture, 60–160 ms a step).
#: They are prepared again once σs passes `PREPARE_AGAIN` × the σs prepared for (in jumps,
#: not on every step of the drag).
PREPARE_AHEAD = 2.0
PREPARE_AGAIN = 0.75
#: Poses × dimensions above which even the quick figures are measured off the GUI thread
#: (a 114-value capture pose makes the "near an extreme pose" test a 114-D k-d tree query).
LIVE_FIGURES_MAX_VALUES = 30_000
#: Work (`methods.fresh_work`: samples × pose values × passes computed from scratch) above which
#: a change runs its method off the GUI thread, the last result staying shown until the new
#: one arrives: 10 passes on the one-minute capture took 0.5 s a change, the image bilateral
#: filter 0.15 s. A 20,000-sample sketch's second pass (40,000) still runs within the change.
LIVE_WORK_MAX_VALUES = 40_000


@dataclass(frozen=True)
class _Opened:
    """A document's new contents, decoded, validated and computed, not yet shown."""

    motion: Motion | None
    method: str
    settings: dict[str, dict[str, Any]]
    result: MethodResult | None
    figures: TimingFigures | None
    reference: TimingReference | None
    timing: TimingEdits = field(default_factory=TimingEdits)
    chart_fps: float = CHART_FPS
    base_result: MethodResult | None = None  # the method's result before the timing edits
    holds: tuple[Hold, ...] = ()
    extremes: FloatArray = field(default_factory=lambda: np.zeros(0))


def _units_for(motion: Motion | None, current: dict[str, str]) -> dict[str, str]:
    """The units a document of ``motion`` writes (``current`` without a motion)."""
    return current if motion is None else motion.spec.units


@contextlib.contextmanager
def _as_holdframe_error(name: str) -> Iterator[None]:
    """Failures of reading a file that are not `HoldframeError` (memory, deep nesting, an
    operating-system error) become one: the editor shows them in its dialog like any other."""
    try:
        yield
    except HoldframeError:
        raise
    except MemoryError:
        raise HoldframeError(f"{name}: too large to open (out of memory)") from None
    except RecursionError:
        raise HoldframeError(f"{name}: nested too deeply") from None
    except OSError as exc:
        raise HoldframeError(f"{name}: could not read ({exc.strerror or exc})") from None


def default_settings() -> dict[str, dict[str, Any]]:
    return {name: spec.defaults() for name, spec in METHODS.items()}


def copy_settings(settings: dict[str, dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """A copy of per-method settings (each method's a flat dict of numbers, strings and None,
    as its parameters validate them): what undo keeps, without ``copy.deepcopy``'s bookkeeping
    per value on every step of a drag."""
    return {name: dict(values) for name, values in settings.items()}


class SetMotionCommand(QUndoCommand):
    """Replace the original motion (recording, clearing, keyframe edits, simulating).

    Commands with the same ``merge`` key in one interactive edit merge into one undo step.
    """

    ID = 1002

    def __init__(
        self,
        doc: Document,
        motion: Motion | None,
        text: str,
        merge: str | None = None,
        keep_timing: bool = False,
    ) -> None:
        super().__init__(text)
        self._doc = doc
        self._new = motion
        self._old = doc.motion
        self._old_timing = doc.timing
        # a new motion starts with no timing edits (they name poses of the old one)
        self._new_timing = doc.timing if keep_timing else TimingEdits()
        self._merge = (merge, doc.edit_serial) if merge else None

    def id(self) -> int:
        return self.ID if self._merge else -1

    def mergeWith(self, other: QUndoCommand) -> bool:
        if not isinstance(other, SetMotionCommand) or other._merge != self._merge:
            return False
        self._new = other._new
        return True

    def redo(self) -> None:
        self._doc.timing = self._new_timing
        self._doc._apply_motion(self._new)

    def undo(self) -> None:
        self._doc.timing = self._old_timing
        self._doc._apply_motion(self._old)


class SetTimingCommand(QUndoCommand):
    """Change the timing edits or the chart rate. Changes with one ``merge`` key merge."""

    ID = 1003

    def __init__(
        self, doc: Document, edits: TimingEdits, fps: float, text: str, merge: str | None
    ) -> None:
        super().__init__(text)
        self._doc = doc
        self._old = (doc.timing, doc.chart_fps)
        self._new = (edits, float(fps))
        self._merge = (merge, doc.edit_serial) if merge else None

    def id(self) -> int:
        return self.ID if self._merge else -1

    def mergeWith(self, other: QUndoCommand) -> bool:
        if not isinstance(other, SetTimingCommand) or other._merge != self._merge:
            return False
        self._new = other._new
        return True

    def redo(self) -> None:
        self._doc._apply_timing(*self._new)

    def undo(self) -> None:
        self._doc._apply_timing(*self._old)


class SetSettingsCommand(QUndoCommand):
    """Change the method or its parameters. Changes of one control in one drag merge."""

    ID = 1001

    def __init__(self, doc: Document, method_name: str, settings: dict, key: str) -> None:
        super().__init__(f"Change {key}")
        self._doc = doc
        self._old = (doc.method, copy_settings(doc.settings))
        self._new = (method_name, settings)
        self._key = (key, doc.edit_serial)

    def id(self) -> int:
        return self.ID

    def mergeWith(self, other: QUndoCommand) -> bool:
        if not isinstance(other, SetSettingsCommand) or other._key != self._key:
            return False
        self._new = other._new
        return True

    def redo(self) -> None:
        self._doc._apply_settings(*self._new)

    def undo(self) -> None:
        self._doc._apply_settings(*self._old)


class Document(QObject):
    """The open motion, the methods' settings and result, the playhead and the file.

    Signals:
        motionChanged: the original motion was replaced (or cleared).
        paramsChanged: the method or a parameter changed.
        timingChanged: the timing edits or the chart rate changed (resultChanged follows).
        resultChanged: the result was recomputed. Its figures follow: until then `figures`
            still holds the last result's (a new motion's are pending).
        filteringChanged(bool): a change's method started (True) or finished (False) running
            off the GUI thread (`filtering`); meanwhile the last result stays shown.
        figuresChanged: the figures were measured (the quick ones `QUICK_FIGURES_DELAY_MS`
            after a change; a method that moves poses off the path, or a motion too large to
            measure within a frame, is measured off the GUI thread shortly after the last
            change, not during a drag).
        playheadChanged(float): the playhead moved, seconds.
        fileChanged: the file path or the modified state changed.
    """

    motionChanged = Signal()
    paramsChanged = Signal()
    timingChanged = Signal()
    resultChanged = Signal()
    filteringChanged = Signal(bool)
    figuresChanged = Signal()
    playheadChanged = Signal(float)
    fileChanged = Signal()

    def __init__(self, parent: QObject | None = None) -> None:
        super().__init__(parent)
        self.undo_stack = QUndoStack(self)
        self.motion: Motion | None = None
        self.method = ABF
        self.settings = default_settings()
        self.result: MethodResult | None = None
        #: the animator's hold weights, inserted holds and pinned frames (retiming methods)
        self.timing = TimingEdits()
        #: frames per second of ticks, onion skin, frame stepping and export
        self.chart_fps = float(CHART_FPS)
        #: the holds of the shown result after the timing edits (empty for other methods)
        self.holds: tuple[Hold, ...] = ()
        #: original times (s) of the motion's extreme poses
        self.extremes: FloatArray = np.zeros(0)
        self._base_result: MethodResult | None = None  # the method's result before the edits
        self._base_key: tuple | None = None
        #: the key (as `_base_key`) of the method run off the GUI thread, while it runs
        self._pending_key: tuple | None = None
        self.filter_job = LatestJob(self)
        self._source_tolerance = 1e-6
        self.figures: TimingFigures | None = None
        #: what `figures` measure: the result, and the motion and method (whose last figures
        #: are shown for a moment while the next result's are measured)
        self._figures_result: MethodResult | None = None
        self._figures_of: tuple[Trajectory, str] | None = None
        self._reference: TimingReference | None = None
        self.path: Path | None = None
        #: the capture a BVH document was opened from (saving never writes over it)
        self.source_path: Path | None = None
        self.extra: dict[str, Any] = {}
        self.units: dict[str, str] = {"time": "s", "space": "px"}
        self.playhead = 0.0
        #: bumped when a drag or edit of a control ends, so the next change is its own undo step
        self.edit_serial = 0
        self.undo_stack.cleanChanged.connect(lambda _clean: self.fileChanged.emit())
        self._figures_timer = QTimer(self)
        self._figures_timer.setSingleShot(True)
        self._figures_timer.setInterval(FIGURES_DELAY_MS)
        self._figures_timer.timeout.connect(self.complete_figures)
        self._quick_figures_timer = QTimer(self)
        self._quick_figures_timer.setSingleShot(True)
        self._quick_figures_timer.setInterval(QUICK_FIGURES_DELAY_MS)
        self._quick_figures_timer.timeout.connect(self._measure_quick_figures)
        self.figures_job = LatestJob(self)
        self.prepare_job = LatestJob(self)
        self._prepared: tuple[Trajectory, bool, float] | None = None

    # -- reading state -------------------------------------------------------------------------
    @property
    def original(self) -> Trajectory | None:
        return self.motion.trajectory if self.motion else None

    @property
    def reference(self) -> TimingReference | None:
        """The original motion's own figures (extreme poses, share near them, peak speed)."""
        return self._reference

    @property
    def kind(self) -> str | None:
        """The name of the motion's kind (`Motion.kind`), None without a motion."""
        return self.motion.kind if self.motion else None

    @property
    def spec(self) -> MotionKind:
        """The motion's kind (`holdframe.motion.KINDS`); a sketch's without a motion."""
        return kind_named(self.kind)

    @property
    def params(self) -> FilterParams:
        """The animation bilateral filter's settings."""
        return filter_params(self.settings[ABF])

    @property
    def is_modified(self) -> bool:
        return not self.undo_stack.isClean()

    @property
    def title(self) -> str:
        return self.path.name if self.path else "Untitled"

    def time_range(self) -> tuple[float, float]:
        """Start and end of the motion, seconds ((0, 0) without a motion)."""
        if self.original is None:
            return 0.0, 0.0
        return self.original.start, self.original.end

    # -- edits (all undoable) ------------------------------------------------------------------
    def set_motion(
        self,
        motion: Motion | None,
        text: str = "Record Motion",
        merge: str | None = None,
        keep_timing: bool | None = None,
    ) -> None:
        """Replace the motion (undoable); ``merge`` names a control whose drag is one step.

        The timing edits are cleared with it unless ``keep_timing`` (default: kept while one
        control is dragged, i.e. when ``merge`` is given).
        """
        keep = merge is not None if keep_timing is None else keep_timing
        self.undo_stack.push(SetMotionCommand(self, motion, text, merge, keep))

    def clear_motion(self) -> None:
        if self.motion is not None:
            self.set_motion(None, "Clear Motion")

    def set_params(self, key: str, **changes: Any) -> None:
        """Change the animation bilateral filter's parameters (``sigma_s=0.2``)."""
        self.set_method_params(ABF, key, **changes)

    def set_method_params(self, name: str, key: str, **changes: Any) -> None:
        """Change parameters of method ``name``; ``key`` names the control (for undo merging)."""
        new = copy_settings(self.settings)
        new[name] = method(name).validate({**self.settings[name], **changes})
        if new != self.settings:
            self.undo_stack.push(SetSettingsCommand(self, self.method, new, key))

    def set_method(self, name: str) -> None:
        """Show method ``name``'s result (undoable)."""
        method(name)
        if name != self.method:
            self.seal_edits()
            self.undo_stack.push(
                SetSettingsCommand(self, name, copy_settings(self.settings), "Method")
            )
            self.seal_edits()

    # -- timing edits (undoable) ---------------------------------------------------------------
    @property
    def retimes(self) -> bool:
        """True when the shown method is a retiming (timing edits apply to it)."""
        return method(self.method).retimes

    def set_timing(
        self,
        edits: TimingEdits,
        text: str = "Change Timing",
        merge: str | None = None,
        fps: float | None = None,
    ) -> None:
        """Replace the timing edits (and the chart rate with ``fps``), undoable."""
        fps = self.chart_fps if fps is None else float(fps)
        if edits != self.timing or fps != self.chart_fps:
            self.undo_stack.push(SetTimingCommand(self, edits, fps, text, merge))

    def set_chart_fps(self, fps: float) -> None:
        """Frames per second of the timing chart (undoable)."""
        self.set_timing(self.timing, f"Chart Rate {fps:g} fps", fps=fps)

    def _tolerance(self) -> float:
        """How far (s) two original times may be apart and name the same pose."""
        return self._source_tolerance

    def set_hold_weight(self, source: float, weight: float, merge: str | None = None) -> None:
        """Weight (0–3) of the hold at the extreme at original time ``source`` (s)."""
        edits = with_weight(self.timing, source, weight, self._tolerance())
        self.set_timing(edits, "Change Hold Weight", merge)

    def hold_weight(self, source: float) -> float:
        """The weight set for the extreme at original time ``source`` (1 when none is set)."""
        for s, w in self.timing.weights:
            if abs(s - source) <= self._tolerance():
                return float(w)
        return 1.0

    def insert_hold(self, source: float, frames: int) -> None:
        """Hold the pose at original time ``source`` (s) for ``frames`` frames."""
        self.set_timing(with_inserted(self.timing, source, frames), f"Insert Hold ×{frames}")

    def set_inserted_frames(self, index: int, frames: int, merge: str | None = None) -> None:
        """Make inserted hold ``index`` last ``frames`` chart frames (1–`MAX_INSERTED_FRAMES`)."""
        frames = int(min(max(frames, 1), MAX_INSERTED_FRAMES))
        inserted = tuple(
            (s, frames if i == index else n) for i, (s, n) in enumerate(self.timing.inserted)
        )
        edits = TimingEdits(self.timing.weights, inserted, self.timing.pins)
        self.set_timing(edits, "Change Inserted Hold", merge)

    def remove_inserted(self, index: int) -> None:
        inserted = tuple(x for i, x in enumerate(self.timing.inserted) if i != index)
        edits = TimingEdits(self.timing.weights, inserted, self.timing.pins)
        self.set_timing(edits, "Remove Inserted Hold")

    def pin_frame(self, out_t: float, source: float, merge: str | None = None) -> None:
        """Make the frame at output time ``out_t`` show the pose at original time ``source``."""
        tolerance = 0.25 / self.chart_fps
        self.set_timing(with_pin(self.timing, out_t, source, tolerance), "Drag Frame", merge)

    def unpin_frame(self, out_t: float) -> bool:
        """Remove the pin of the frame at ``out_t``; False when it has none."""
        edits = without_pin(self.timing, out_t, 0.25 / self.chart_fps)
        if edits == self.timing:
            return False
        self.set_timing(edits, "Remove Pin")
        return True

    def clear_timing(self) -> None:
        self.set_timing(TimingEdits(), "Reset Timing")

    def set_key_timing(
        self, index: int, time: float | None = None, hold: float | None = None
    ) -> None:
        """Key ``index``'s time and/or hold (s) in a keyframe motion; one drag is one step."""
        m = self.motion
        if m is None or not m.spec.keyed or not 0 <= index < len(m.keys):
            return
        motion = m.with_key_timing(index, time, hold)
        if not (
            np.array_equal(motion.key_times, m.key_times)
            and np.array_equal(motion.key_holds, m.key_holds)
        ):
            what = "Key Time" if time is not None else "Key Hold"
            self.set_motion(motion, what, merge=f"key-{what}-{index}")

    def seal_edits(self) -> None:
        """End the current interactive change: the next parameter change starts a new undo step."""
        self.edit_serial += 1

    def set_playhead(self, seconds: float) -> None:
        start, end = self.time_range()
        seconds = float(min(max(seconds, start), end))
        if seconds != self.playhead:
            self.playhead = seconds
            self.playheadChanged.emit(seconds)

    # -- applying (called by undo commands) ----------------------------------------------------
    def _apply_motion(self, motion: Motion | None) -> None:
        self.motion = motion
        self._reference = timing_reference(motion.trajectory) if motion else None
        self.extremes = extreme_times(motion.trajectory) if motion else np.zeros(0)
        self._source_tolerance = source_tolerance(motion.trajectory) if motion else 1e-6
        self._base_key = None
        self.units = _units_for(motion, self.units)
        self.motionChanged.emit()
        self._refilter()
        start, end = self.time_range()
        self.set_playhead(min(max(self.playhead, start), end))

    def _apply_timing(self, edits: TimingEdits, fps: float) -> None:
        self.timing = edits
        self.chart_fps = float(fps)
        self.timingChanged.emit()
        self._refilter()

    def _apply_settings(self, method_name: str, settings: dict) -> None:
        self.method = method_name
        self.settings = copy_settings(settings)
        self.paramsChanged.emit()
        self._refilter()

    @property
    def filtering(self) -> bool:
        """Whether the method of the last change is still running off the GUI thread (the
        result shown is then the one before it)."""
        return self._pending_key is not None

    def _method_key(self) -> tuple:
        return (self.method, repr(self.settings[self.method]), id(self.original))

    def _refilter(self) -> None:
        self.figures_job.cancel()
        if self.original is None:
            self._stop_filtering()
            self.result = None
            self.figures = self._figures_result = self._figures_of = None
            self._quick_figures_timer.stop()
            self.holds = ()
            self.resultChanged.emit()
            return
        key = self._method_key()
        if self._base_key != key:  # a timing edit alone does not re-run the method
            if key == self._pending_key:
                return  # already running: its result shows the timing edits as they are then
            same_motion = self._base_key is not None and self._base_key[2] == key[2]
            values = dict(self.settings[self.method])
            work = fresh_work(self.method, self.original, values)
            if same_motion and work > LIVE_WORK_MAX_VALUES:
                self._filter_in_background(key, values)
                return
            self._filter_now(key)
        else:
            self._stop_filtering()  # back to what is shown (an undo): the run is not needed
        self._show_base_result()

    def _filter_in_background(self, key: tuple, values: dict[str, Any]) -> None:
        """Run the method for ``key`` off the GUI thread; a newer change supersedes it."""
        name, traj = self.method, self.original
        started = self._pending_key is None
        self._pending_key = key

        def done(result: MethodResult) -> None:
            if self._pending_key == key and self.original is traj:
                self._pending_key = None
                self._base_result, self._base_key = result, key
                self.filteringChanged.emit(False)
                self._show_base_result()

        def failed(error: Exception) -> None:
            if self._pending_key == key:
                self._stop_filtering()
            raise error

        self.filter_job.submit(
            lambda _report, _cancelled: run_method(name, traj, values), done, on_error=failed
        )
        if started:
            self.filteringChanged.emit(True)

    def _stop_filtering(self) -> None:
        if self._pending_key is not None:
            self._pending_key = None
            self.filter_job.cancel()
            self.filteringChanged.emit(False)

    def finish_filtering(self) -> None:
        """Compute the last change's result now if it is still running off the GUI thread, so
        what is saved, exported or compared is the result of the settings shown."""
        if self._pending_key is not None:
            self._filter_now(self._pending_key)
            self._show_base_result()

    def _filter_now(self, key: tuple) -> None:
        """Run the method for ``key`` (the current settings) here, superseding any run off the
        GUI thread."""
        self._stop_filtering()
        self._base_result = run_method(self.method, self.original, self.settings[self.method])
        self._base_key = key

    def _show_base_result(self) -> None:
        """The method's result with the timing edits applied becomes the shown result."""
        result = self._base_result
        retimes = method(self.method).retimes
        self.holds = ()
        if retimes:
            result, holds = timed_result(
                result, self.timing, extremes=self.extremes, fps=self.chart_fps
            )
            self.holds = tuple(holds)
        self.result = result
        if self.method == ABF:
            self._prepare_ahead()
        kept = self._figures_of  # the last figures stay for the same motion and method
        if kept is None or kept[0] is not self.original or kept[1] != self.method:
            # a new motion's (or method's) figures show as "measuring…" until measured
            self.figures = pending_figures(self.original, self._reference)
            self._figures_of, self._figures_result = (self.original, self.method), None
        if self.figures_are_heavy():
            self._figures_timer.start()  # restarted: measured when the hand rests
        elif not self._quick_figures_timer.isActive():
            self._quick_figures_timer.start()  # not restarted: they follow a drag
        self.resultChanged.emit()

    def _prepare_ahead(self) -> None:
        """Compute the filter's pair distances for σs up to `PREPARE_AHEAD` × the current one,
        in the background (once per motion, ease on or off, and reach)."""
        traj, params = self.original, self.params
        target = min(SIGMA_S_MAX, PREPARE_AHEAD * params.sigma_s)
        known = self._prepared
        same = known is not None and known[0] is traj and known[1] == (params.ease > 0)
        if same and params.sigma_s <= PREPARE_AGAIN * known[2]:
            return
        self._prepared = (traj, params.ease > 0, target)
        self.prepare_job.submit(
            lambda _report, _cancelled: prepare_pairs(traj, params, target),
            on_error=lambda _error: None,  # only a head start: the change computes what it needs
        )

    def _measure_quick_figures(self) -> None:
        """The shown result's figures, but for its distance from the path (a method that moves
        poses has that measured off the GUI thread, a moment later)."""
        if self.result is None or self.original is None:
            return
        retimes = method(self.method).retimes
        self.figures = timing_figures(
            self.original,
            self.result.motion,
            self.result.source_t,
            on_path=retimes,
            reference=self._reference,
            measure_path=retimes,
        )
        self._figures_result = self.result
        self.figuresChanged.emit()
        if not retimes:
            self._figures_timer.start()

    @property
    def figures_current(self) -> bool:
        """Whether `figures` measure the shown result (else they are the last result's, or
        pending, until this one's are measured)."""
        return self.result is not None and self._figures_result is self.result

    def figures_are_heavy(self) -> bool:
        """Whether measuring the figures would take more than a frame (large or high-D motions)."""
        o = self.original
        return o is not None and len(o) * o.dim > LIVE_FIGURES_MAX_VALUES

    def complete_figures(self) -> None:
        """Measure the shown result's distance from the path and whether it runs backwards."""
        self._figures_timer.stop()
        if self.result is None or self.original is None:
            return
        measured = self._figures_result is self.result and self.figures is not None
        if measured and not figures_pending(self.figures):
            return
        self._measure_in_background()

    def _measure_in_background(self) -> None:
        """Every figure of the current result, measured off the GUI thread (superseded: dropped)."""
        result, original, reference = self.result, self.original, self._reference
        on_path = method(self.method).retimes

        def measure(_report, _cancelled) -> TimingFigures | None:
            try:  # in a worker process: a 114-D k-d tree query would take the GUI's GIL
                return run_in_worker(
                    timing_figures,
                    original,
                    result.motion,
                    result.source_t,
                    on_path=on_path,
                    reference=reference,
                )
            except (HoldframeError, MemoryError):
                return None  # the figures stay "not measured"; the result itself is shown

        def done(figures: TimingFigures | None) -> None:
            if figures is not None and self.result is result:
                self.figures, self._figures_result = figures, result
                self.figuresChanged.emit()

        self.figures_job.submit(measure, done)

    def wait_for_figures(self, msecs: int = 30_000) -> None:
        """Block until a change filtering off the GUI thread and then the background figures
        have arrived (tests, benchmarks)."""
        from PySide6.QtCore import QCoreApplication

        while self.filter_job.busy:
            self.filter_job.wait(msecs)
            QCoreApplication.processEvents()
        if self._quick_figures_timer.isActive():
            self._quick_figures_timer.stop()
            self._measure_quick_figures()
        if self._figures_timer.isActive():
            self.complete_figures()
        while self.figures_job.busy:
            self.figures_job.wait(msecs)
            QCoreApplication.processEvents()

    # -- files ---------------------------------------------------------------------------------
    def snapshot(self) -> DocumentSnapshot:
        """What a save writes, taken cheaply (no encoding): the motion, result and arrays are
        immutable and shared; settings and the extra keys are copied. Encode it anywhere, even
        on another thread, with `snapshot_json`. A change still filtering off the GUI thread
        is finished first, so the result saved is that of the settings saved."""
        self.finish_filtering()
        return DocumentSnapshot(
            motion=self.motion,
            method=self.method,
            settings=copy_settings(self.settings),
            result=self.result,
            units=dict(self.units),
            extra=dict(self.extra),
            path=self.path,
            timing=self.timing,
            chart_fps=self.chart_fps,
            extremes=self.extremes,
        )

    def to_json(self, fps: float | None = None, result: str | None = None) -> dict[str, Any]:
        """The document as a timed-path object.

        ``retimed`` and ``filter`` hold the animation bilateral filter's result for a save, or
        the shown method's (``result="shown"``) for an export.
        """
        return snapshot_json(self.snapshot(), fps, result)

    def load(self, path: str | Path) -> None:
        """Replace the document with a file's contents (timed-path JSON or BVH).

        A transaction: the file is read, decoded and validated completely and its result
        computed before anything changes. On any failure it raises `HoldframeError` naming
        what is wrong, and the document, its path, its undo history and its modified state
        are exactly as they were.
        """
        from holdframe import io

        path = Path(path)
        with _as_holdframe_error(path.name):
            text = read_text(path)
            fmt = io.reader_for(path, text)  # by suffix, else by content (the format table)
            data = fmt.read(text, str(path))
            if isinstance(data, BVH):
                # saving writes a timed path, never over the capture: no path, only a source
                opened = self._prepare(Motion.from_bvh(data), ABF, default_settings())
                self._commit(opened, None, {}, source_path=path)
                return
            if not isinstance(data, TimedPath):
                raise HoldframeError(f"{path.name}: {fmt.label} cannot be opened in the editor")
            doc = data
            opened = self._prepare_timed_path(doc)
        self._commit(opened, path, dict(doc.extra))

    def replace_with(self, doc: TimedPath, path: Path | None, modified: bool = False) -> None:
        """Replace everything with ``doc`` (a fresh history); ``modified`` marks it unsaved.

        Validated and computed completely first: a `HoldframeError` leaves everything as it was.
        """
        with _as_holdframe_error(path.name if path else "file"):
            opened = self._prepare_timed_path(doc)
        self._commit(opened, path, dict(doc.extra))
        if modified:
            self.undo_stack.resetClean()  # unsaved until the next save, nothing to undo

    def _prepare_timed_path(self, doc: TimedPath) -> _Opened:
        """Decode a timed path's motion, method and every method's settings, and run it."""
        motion = motion_from_timed_path(doc)
        settings = default_settings()
        if doc.filter is not None:
            f = doc.filter
            settings[ABF] = method(ABF).validate(
                {
                    "sigma_s": f.sigma_s,
                    "sigma_v": f.sigma_v,
                    "passes": f.passes,
                    "strength": f.strength,
                    "ease": f.ease,
                }
            )
        method_name = ABF
        if EDITOR_KEY in doc.extra:
            editor = doc.extra[EDITOR_KEY]
            if not isinstance(editor, dict):
                raise HoldframeError(f"{EDITOR_KEY}: must be an object")
            stored = editor.get("settings", {})
            if stored is None:
                stored = {}
            if not isinstance(stored, dict):
                raise HoldframeError(f"{EDITOR_KEY}.settings: must be an object of methods")
            for name, values in stored.items():
                if name not in METHODS:
                    continue  # a method of a later version: ignored, like unknown keys
                if name == ABF and isinstance(values, dict) and "ease" not in values:
                    values = {**values, "ease": settings[ABF].get("ease", 0.0)}  # saved before
                try:
                    settings[name] = method(name).validate(values)
                except HoldframeError as exc:
                    raise HoldframeError(f"{EDITOR_KEY}.settings.{exc}") from None
            chosen = editor.get("method", ABF)
            if chosen is not None and chosen not in METHODS:
                raise HoldframeError(
                    f"{EDITOR_KEY}.method: unknown method {str(chosen)[:40]!r}; "
                    f"choose from {', '.join(METHODS)}"
                )
            method_name = chosen or ABF
        timing = timing_from_json(doc.extra.get(TIMING_KEY))
        return self._prepare(motion, method_name, settings, timing)

    def _prepare(
        self,
        motion: Motion | None,
        method_name: str,
        settings: dict,
        timing: tuple[TimingEdits, float] | None = None,
    ) -> _Opened:
        """Everything a new document shows, computed without touching this one."""
        edits, chart_fps = timing or (TimingEdits(), CHART_FPS)
        if motion is None:
            return _Opened(None, method_name, settings, None, None, None, edits, chart_fps)
        reference = timing_reference(motion.trajectory)
        extremes = extreme_times(motion.trajectory)
        base = run_method(method_name, motion.trajectory, settings[method_name])
        result, holds = base, ()
        retimes = method(method_name).retimes
        if retimes:
            result, holds = timed_result(base, edits, extremes=extremes, fps=chart_fps)
        figures = timing_figures(
            motion.trajectory,
            result.motion,
            result.source_t,
            on_path=retimes,
            reference=reference,
            measure_path=retimes,
        )
        return _Opened(
            motion,
            method_name,
            settings,
            result,
            figures,
            reference,
            edits,
            chart_fps,
            base,
            tuple(holds),
            extremes,
        )

    def _commit(
        self,
        opened: _Opened,
        path: Path | None,
        extra: dict[str, Any],
        source_path: Path | None = None,
    ) -> None:
        """Make ``opened`` the document (nothing here can fail on the file's contents)."""
        self._stop_filtering()
        self._figures_timer.stop()
        self._quick_figures_timer.stop()
        self.figures_job.cancel()
        self.undo_stack.clear()
        self.timing, self.chart_fps = opened.timing, float(opened.chart_fps)
        self._base_result, self.holds = opened.base_result, opened.holds
        self.extremes = opened.extremes
        motion = opened.motion
        self._source_tolerance = source_tolerance(motion.trajectory) if motion else 1e-6
        self._base_key = (
            (opened.method, repr(opened.settings[opened.method]), id(motion.trajectory))
            if motion
            else None
        )
        self.timingChanged.emit()
        self.path = path
        self.source_path = source_path
        self.extra = extra
        self.method = opened.method
        self.settings = opened.settings
        self.motion = opened.motion
        self._reference = opened.reference
        self.result = opened.result
        self.figures = opened.figures
        self._figures_result = opened.result
        self._figures_of = (opened.motion.trajectory, opened.method) if opened.motion else None
        # a new document starts in sheet pixels, not in the previous document's units
        self.units = _units_for(opened.motion, {"time": "s", "space": "px"})
        self.playhead = opened.motion.trajectory.start if opened.motion else 0.0
        self.paramsChanged.emit()
        self.motionChanged.emit()
        self.resultChanged.emit()
        if opened.result is not None and not method(opened.method).retimes:
            self._figures_timer.start()
        self.playheadChanged.emit(self.playhead)
        self.fileChanged.emit()

    def _replace(self, motion: Motion | None, method_name, settings, path: Path | None) -> None:
        self._commit(
            self._prepare(motion, method_name or ABF, settings or default_settings()), path, {}
        )

    def new(self) -> None:
        """An empty, untitled document with default settings."""
        self._replace(None, ABF, default_settings(), None)

    def save(self, path: str | Path) -> None:
        """Write the document atomically to ``path`` and mark it saved."""
        write_json_atomic(path, self.to_json())
        self.path = Path(path)
        self.undo_stack.setClean()
        self.fileChanged.emit()

    def export(self, path: str | Path, fps: float | None, format: str | None = None) -> None:
        """Write the shown result in ``format`` (a name in `holdframe.io.FORMATS`; else the one
        ``path``'s suffix names), optionally at a fixed frame rate."""
        from holdframe import io

        io.write(self.export_data(fps), path, format)

    def export_data(self, fps: float | None = None) -> Any:
        """The shown result as a `holdframe.io.Export` (of the settings shown: a change still
        filtering off the GUI thread is finished first)."""
        from holdframe import io

        self.finish_filtering()
        m = self.motion
        if self.original is None or self.result is None or m is None:
            raise HoldframeError("there is no motion to export")
        rigid = m.spec is RIGID
        return io.Export(
            original=self.original,
            result=self.result,
            fps=fps,
            units=dict(self.units),
            extra=extra_json(self.snapshot()),
            pressure=m.pressure,
            auto_sigma_v=self.settings[self.result.name].get("sigma_v", 0) is None,
            angle_scale=float(m.rigid.get("angle_scale", 0.0)) if rigid else None,
            angle=np.asarray(m.rigid["angle"], dtype=float) if rigid else None,
            bvh=m.bvh,
        )

    # -- frames --------------------------------------------------------------------------------
    def chart_times(self) -> FloatArray:
        """Frame times of the timing chart (every 1/``chart_fps`` s from the start), seconds."""
        start, end = self.time_range()
        if end <= start:
            return np.zeros(0)
        return frame_times(start, end, self.chart_fps)

    def frame_of(self, seconds: float) -> int:
        """The chart frame nearest to ``seconds`` (0 at the start)."""
        return round((seconds - self.time_range()[0]) * self.chart_fps)

    def hold_frames(self, hold: Hold) -> int:
        """How many chart frames the shown result rests in ``hold``."""
        return frames_in(hold, self.time_range()[0], self.chart_fps)


def figures_pending(f: TimingFigures) -> bool:
    """Whether some of the figures are still to be measured."""
    return math.isnan(f.share_near_extremes_after) or math.isnan(f.path_deviation)


def pending_figures(original: Trajectory, reference: TimingReference) -> TimingFigures:
    """The original's figures, with the result's still to be measured (NaN and None)."""
    return TimingFigures(
        duration=original.duration,
        samples=len(original),
        share_near_extremes_before=reference.share_near_extremes,
        share_near_extremes_after=math.nan,
        peak_speed_before=reference.peak_speed,
        peak_speed_after=math.nan,
        path_deviation=math.nan,
        runs_backwards=None,
        hold_edge_speed_before=reference.hold_edge_speed,
        hold_edge_speed_after=math.nan,
        speed_spikes_before=reference.speed_spikes,
        speed_spikes_after=math.nan,
    )
