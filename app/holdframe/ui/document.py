"""The editor's document: the one source of truth that every view observes.

It holds the original motion, the selected method and every method's settings, the current
result, the playhead and the file it belongs to. Every edit goes through the undo stack. Views
never run a filter; they listen to the signals and read the state.
"""

from __future__ import annotations

import contextlib
import copy
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from PySide6.QtCore import QObject, QTimer, Signal
from PySide6.QtGui import QUndoCommand, QUndoStack

from holdframe.core.bilateral import FilterParams
from holdframe.core.errors import HoldframeError
from holdframe.core.methods import METHODS, MethodResult, method, run_method
from holdframe.core.metrics import (
    TimingFigures,
    TimingReference,
    extreme_times,
    timing_figures,
    timing_reference,
)
from holdframe.core.timed_path import (
    TimedPath,
    dumps,
    load_timed_path,
    read_text,
    timed_path_json,
    write_text_atomic,
)
from holdframe.core.timing import (
    DEFAULT_CHART_RATE,
    MAX_INSERTED_FRAMES,
    TIMING_KEY,
    Hold,
    TimingEdits,
    frames_in,
    source_tolerance,
    timed_result,
    timing_from_json,
    timing_json,
    with_inserted,
    with_pin,
    with_weight,
    without_pin,
)
from holdframe.core.trajectory import FloatArray, Trajectory
from holdframe.sources.bvh import BVH, bvh_text, bvh_trajectory, parse_bvh, through_warp
from holdframe.sources.keyframes import (
    DEFAULT_SPACING,
    MIN_SPACING,
    check_keys,
    check_timing,
    default_times,
    keyframe_trajectory,
)

#: Default frames per second of the animator's timing chart (the document's ``chart_fps``).
CHART_FPS = DEFAULT_CHART_RATE
ABF = "animation-bilateral"
#: Quiet time (ms) after the last change before a method that moves poses is measured.
FIGURES_DELAY_MS = 120
EDITOR_KEY = "holdframe_editor"


@dataclass(frozen=True)
class Motion:
    """An original motion and what it was made from.

    Attributes:
        trajectory: the motion the methods work on.
        kind: 'sketch' (drawn), 'keyframes', 'rigid' (physics) or 'mocap'.
        pressure: pen pressure per sample (sketches drawn with a tablet).
        keys, spacing: the keyframes (K × 2, sheet px) and the seconds between new keys.
        key_times, key_holds: each key's time and how long it is held (s), for keyframes.
        rigid: for a simulated body, {'scene', 'params', 'angle_scale', 'angle' (radians)}.
        bvh: for motion capture, the parsed capture.
    """

    trajectory: Trajectory
    kind: str = "sketch"
    pressure: FloatArray | None = None
    keys: FloatArray | None = None
    spacing: float = DEFAULT_SPACING
    key_times: FloatArray | None = None
    key_holds: FloatArray | None = None
    rigid: dict[str, Any] = field(default_factory=dict)
    bvh: BVH | None = None

    @staticmethod
    def from_keys(
        keys: FloatArray,
        spacing: float = DEFAULT_SPACING,
        times: FloatArray | None = None,
        holds: FloatArray | None = None,
    ) -> Motion | None:
        """The in-betweened motion of ``keys`` (None with fewer than two keys).

        Key i at ``times[i]`` s held ``holds[i]`` s (default: every ``spacing`` s, no holds).
        """
        k = np.asarray(keys, dtype=np.float64).reshape(-1, 2)
        if len(k) < 2:
            return None
        t = default_times(len(k), spacing) if times is None else np.asarray(times, dtype=float)
        h = np.zeros(len(k)) if holds is None else np.asarray(holds, dtype=float)
        traj = keyframe_trajectory(k, spacing, times=t, holds=h)
        return Motion(traj, "keyframes", keys=k, spacing=spacing, key_times=t, key_holds=h)

    def with_key_timing(self, index: int, time: float | None, hold: float | None) -> Motion:
        """This keyframe motion with key ``index`` at ``time`` s and/or held ``hold`` s.

        A time is clamped between its neighbours (and their holds); a hold that reaches the
        next key pushes it and the keys after it later. Raises `HoldframeError` for a timing
        the keys cannot have (longer than `MAX_SPACING` per key).
        """
        times, holds = self.key_times.copy(), self.key_holds.copy()
        if hold is not None:
            holds[index] = max(0.0, float(hold))
            if index + 1 < len(times):  # a longer hold pushes the later keys later
                need = times[index] + holds[index] + MIN_SPACING - times[index + 1]
                times[index + 1 :] += max(0.0, need)
        if time is not None and index > 0:
            lo = times[index - 1] + holds[index - 1] + MIN_SPACING
            hi = times[index + 1] - holds[index] - MIN_SPACING if index + 1 < len(times) else None
            times[index] = max(float(time), lo) if hi is None else min(max(float(time), lo), hi)
        motion = Motion.from_keys(self.keys, self.spacing, times, holds)
        assert motion is not None
        return motion

    @staticmethod
    def from_rigid(angle: FloatArray, xy: FloatArray, t: FloatArray, info: dict) -> Motion:
        scale = float(info.get("angle_scale", 30.0))
        traj = Trajectory(t, np.c_[xy, np.asarray(angle) * scale], field="simulation")
        rigid = {**info, "angle": np.asarray(angle), "angle_scale": scale}
        return Motion(traj, "rigid", rigid=rigid)

    def with_angle_scale(self, scale: float) -> Motion:
        """The same rigid-body motion with orientation scaled by ``scale`` px."""
        xy = self.trajectory.points[:, :2]
        return Motion.from_rigid(
            self.rigid["angle"], xy, self.trajectory.t, {**self.rigid, "angle_scale": scale}
        )

    @staticmethod
    def from_bvh(bvh: BVH) -> Motion:
        return Motion(bvh_trajectory(bvh), "mocap", bvh=bvh)


def default_settings() -> dict[str, dict[str, Any]]:
    return {name: spec.defaults() for name, spec in METHODS.items()}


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
        self._old = (doc.method, copy.deepcopy(doc.settings))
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
        resultChanged: the result (and its quick figures) were recomputed.
        figuresChanged: the figures were completed (a method that moves poses off the path is
            measured against the path shortly after the last change, not during a drag).
        playheadChanged(float): the playhead moved, seconds.
        fileChanged: the file path or the modified state changed.
    """

    motionChanged = Signal()
    paramsChanged = Signal()
    timingChanged = Signal()
    resultChanged = Signal()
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
        self._source_tolerance = 1e-6
        self.figures: TimingFigures | None = None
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

    # -- reading state -------------------------------------------------------------------------
    @property
    def original(self) -> Trajectory | None:
        return self.motion.trajectory if self.motion else None

    @property
    def kind(self) -> str | None:
        return self.motion.kind if self.motion else None

    @property
    def params(self) -> FilterParams:
        """The animation bilateral filter's settings."""
        p = self.settings[ABF]
        return FilterParams(p["sigma_s"], p["sigma_v"], p["passes"], p["strength"])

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
        new = copy.deepcopy(self.settings)
        new[name] = method(name).validate({**self.settings[name], **changes})
        if new != self.settings:
            self.undo_stack.push(SetSettingsCommand(self, self.method, new, key))

    def set_method(self, name: str) -> None:
        """Show method ``name``'s result (undoable)."""
        method(name)
        if name != self.method:
            self.seal_edits()
            self.undo_stack.push(
                SetSettingsCommand(self, name, copy.deepcopy(self.settings), "Method")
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
        if m is None or m.kind != "keyframes" or not 0 <= index < len(m.keys):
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
        if motion is not None and motion.kind == "rigid":
            self.units = {"time": "s", "space": "px", "pose": "rigid-2d"}
        elif motion is not None and motion.kind == "mocap":
            self.units = {"time": "s", "space": "bvh", "pose": "bvh-joints"}
        elif motion is not None:
            self.units = {"time": "s", "space": "px"}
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
        self.settings = copy.deepcopy(settings)
        self.paramsChanged.emit()
        self._refilter()

    def _refilter(self) -> None:
        if self.original is None:
            self.result = None
            self.figures = None
            self.holds = ()
        else:
            key = (self.method, repr(self.settings[self.method]), id(self.original))
            if self._base_key != key:  # a timing edit alone does not re-run the method
                self._base_result = run_method(
                    self.method, self.original, self.settings[self.method]
                )
                self._base_key = key
            result = self._base_result
            retimes = method(self.method).retimes
            self.holds = ()
            if retimes:
                result, holds = timed_result(
                    result, self.timing, extremes=self.extremes, fps=self.chart_fps
                )
                self.holds = tuple(holds)
            self.result = result
            self.figures = timing_figures(
                self.original,
                self.result.motion,
                self.result.source_t,
                on_path=retimes,
                reference=self._reference,
                measure_path=retimes,
            )
            if not retimes:
                self._figures_timer.start()
        self.resultChanged.emit()

    def complete_figures(self) -> None:
        """Measure the shown result's distance from the path and whether it runs backwards."""
        self._figures_timer.stop()
        if self.result is None or self.original is None:
            return
        if self.figures is not None and not math.isnan(self.figures.path_deviation):
            return
        self.figures = timing_figures(
            self.original, self.result.motion, self.result.source_t, reference=self._reference
        )
        self.figuresChanged.emit()

    # -- files ---------------------------------------------------------------------------------
    def _extra_json(self) -> dict[str, Any]:
        extra = {
            k: v
            for k, v in self.extra.items()
            if k not in ("keyframes", "rigid_body", "mocap", EDITOR_KEY, TIMING_KEY)
        }
        if not self.timing.empty or self.chart_fps != CHART_FPS:
            extra[TIMING_KEY] = timing_json(self.timing, self.chart_fps)
        m = self.motion
        if m is not None and m.kind == "keyframes":
            extra["keyframes"] = {
                "keys": m.keys.tolist(),
                "spacing": m.spacing,
                "times": np.asarray(m.key_times).tolist(),
                "holds": np.asarray(m.key_holds).tolist(),
            }
        if m is not None and m.kind == "rigid":
            info = {k: v for k, v in m.rigid.items() if k != "angle"}
            extra["rigid_body"] = {**info, "angle": np.asarray(m.rigid["angle"]).tolist()}
        if m is not None and m.kind == "mocap":
            extra["mocap"] = {"bvh": bvh_text(m.bvh)}
        others = {k: v for k, v in self.settings.items() if k != ABF}
        extra[EDITOR_KEY] = {"method": self.method, "settings": others}
        return extra

    def to_json(self, fps: float | None = None, result: str | None = None) -> dict[str, Any]:
        """The document as a timed-path object.

        ``retimed`` and ``filter`` hold the animation bilateral filter's result for a save, or
        the shown method's (``result="shown"``) for an export.
        """
        if self.original is None:
            raise HoldframeError("there is no motion to save")
        if result == "shown" or self.method == ABF:
            shown = self.result
        else:
            shown, _ = timed_result(
                run_method(ABF, self.original, self.settings[ABF]),
                self.timing,
                extremes=self.extremes,
                fps=self.chart_fps,
            )
        return timed_path_json(
            self.original,
            shown,
            fps=fps,
            auto_sigma_v=self.settings[shown.name].get("sigma_v", 0) is None,
            units=self.units,
            extra=self._extra_json(),
            pressure=self.motion.pressure if self.motion else None,
        )

    def load(self, path: str | Path) -> None:
        """Replace the document with a file's contents (timed-path JSON or BVH).

        Raises `HoldframeError` naming what is wrong; the document is unchanged then.
        """
        path = Path(path)
        if path.suffix.lower() == ".bvh":
            bvh = parse_bvh(read_text(path), str(path))
            self._replace(Motion.from_bvh(bvh), None, {}, path)
            self.path = None  # saving writes a timed path, never over the capture
            self.source_path = path
            self.fileChanged.emit()
            return
        self.replace_with(load_timed_path(path), path)

    def replace_with(self, doc: TimedPath, path: Path | None, modified: bool = False) -> None:
        """Replace everything with ``doc`` (a fresh history); ``modified`` marks it unsaved."""
        motion = motion_from_timed_path(doc)
        settings = default_settings()
        if doc.filter is not None:
            f = doc.filter
            settings[ABF] = {
                "sigma_s": f.sigma_s,
                "sigma_v": f.sigma_v,
                "passes": f.passes,
                "strength": f.strength,
            }
        timing, chart_fps = timing_from_json(doc.extra.get(TIMING_KEY))
        editor = doc.extra.get(EDITOR_KEY, {})
        method_name = ABF
        if isinstance(editor, dict):
            for name, values in (editor.get("settings") or {}).items():
                if name in METHODS and isinstance(values, dict):
                    # a bad stored setting falls back to the default
                    with contextlib.suppress(HoldframeError):
                        settings[name] = method(name).validate(values)
            if editor.get("method") in METHODS:
                method_name = editor["method"]
        self._replace(motion, method_name, settings, path, (timing, chart_fps))
        self.extra = dict(doc.extra)
        if modified:
            self.undo_stack.resetClean()  # unsaved until the next save, nothing to undo

    def _replace(
        self,
        motion: Motion | None,
        method_name,
        settings,
        path: Path | None,
        timing: tuple[TimingEdits, float] | None = None,
    ) -> None:
        self.undo_stack.clear()
        self.timing, self.chart_fps = timing or (TimingEdits(), float(CHART_FPS))
        self.timingChanged.emit()
        self.path = path
        self.source_path = None
        self.extra = {}
        self.method = method_name or ABF
        self.settings = settings or default_settings()
        self.paramsChanged.emit()
        self.playhead = motion.trajectory.start if motion else 0.0
        self._apply_motion(motion)
        self.playheadChanged.emit(self.playhead)
        self.fileChanged.emit()

    def new(self) -> None:
        """An empty, untitled document with default settings."""
        self._replace(None, ABF, default_settings(), None)

    def save(self, path: str | Path) -> None:
        """Write the document atomically to ``path`` and mark it saved."""
        write_text_atomic(path, dumps(self.to_json()))
        self.path = Path(path)
        self.undo_stack.setClean()
        self.fileChanged.emit()

    def export(self, path: str | Path, fps: float | None) -> None:
        """Write the shown result, optionally at a fixed frame rate; a .bvh path writes BVH."""
        if str(path).lower().endswith(".bvh"):
            if self.motion is None or self.motion.kind != "mocap" or self.result is None:
                raise HoldframeError("only motion capture can be exported as BVH")
            if self.result.source_t is None:
                raise HoldframeError(
                    f"{method(self.method).label} makes new poses; BVH export needs a retiming "
                    "method (animation bilateral filter or keyframe ease)"
                )
            write_text_atomic(path, bvh_text(through_warp(self.motion.bvh, self.result, fps)))
            return
        write_text_atomic(path, dumps(self.to_json(fps, result="shown")))

    # -- frames --------------------------------------------------------------------------------
    def chart_times(self) -> FloatArray:
        """Frame times of the timing chart (every 1/``chart_fps`` s from the start), seconds."""
        start, end = self.time_range()
        if end <= start:
            return np.zeros(0)
        fps = self.chart_fps
        return start + np.arange(int((end - start) * fps + 1e-9) + 1) / fps

    def frame_of(self, seconds: float) -> int:
        """The chart frame nearest to ``seconds`` (0 at the start)."""
        return round((seconds - self.time_range()[0]) * self.chart_fps)

    def hold_frames(self, hold: Hold) -> int:
        """How many chart frames the shown result rests in ``hold``."""
        return frames_in(hold, self.time_range()[0], self.chart_fps)


def motion_from_timed_path(doc: TimedPath) -> Motion:
    """Rebuild a document's motion, with its keyframes, rigid body or capture if it has them."""
    extra = doc.extra
    if isinstance(extra.get("mocap"), dict) and isinstance(extra["mocap"].get("bvh"), str):
        return Motion.from_bvh(parse_bvh(extra["mocap"]["bvh"], "mocap.bvh"))
    keys = extra.get("keyframes")
    if isinstance(keys, dict) and "keys" in keys:
        spacing = keys.get("spacing", DEFAULT_SPACING)
        try:
            k = check_keys(keys["keys"], float(spacing))
            times = keys.get("times")  # files before per-key times have only the spacing
            holds = keys.get("holds")
            if times is not None or holds is not None:
                times, holds = check_timing(
                    default_times(len(k), float(spacing)) if times is None else times,
                    holds,
                    len(k),
                )
        except (HoldframeError, TypeError, ValueError) as exc:
            message = str(exc)
            prefix = "" if message.startswith("keyframes") else "keyframes: "
            raise HoldframeError(f"{prefix}{message}") from None
        motion = Motion.from_keys(k, float(spacing), times, holds)
        if motion is not None:
            return motion
    rigid = extra.get("rigid_body")
    if doc.units.get("pose") == "rigid-2d" and doc.original.dim == 3 and isinstance(rigid, dict):
        scale = float(rigid.get("angle_scale", 30.0) or 0.0)
        angle = rigid.get("angle")
        if isinstance(angle, list) and len(angle) == len(doc.original):
            angle = np.asarray(angle, dtype=float)
        else:
            angle = doc.original.points[:, 2] / scale if scale > 0 else np.zeros(len(doc.original))
        info = {k: v for k, v in rigid.items() if k != "angle"}
        return Motion.from_rigid(angle, doc.original.points[:, :2], doc.original.t, info)
    return Motion(doc.original, "sketch", pressure=doc.pressure)
