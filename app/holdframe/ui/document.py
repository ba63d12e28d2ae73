"""The editor's document: the one source of truth that every view observes.

It holds the original motion, the filter parameters and the current filter result, the playhead
and the file it belongs to. Every edit goes through the undo stack. Views never run the filter;
they listen to the signals and read the state.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
from PySide6.QtCore import QObject, Signal
from PySide6.QtGui import QUndoCommand, QUndoStack

from holdframe.core.bilateral import FilterParams, RetimeResult, retime
from holdframe.core.metrics import (
    TimingFigures,
    TimingReference,
    timing_figures,
    timing_reference,
)
from holdframe.core.timed_path import (
    TimedPath,
    dumps,
    load_timed_path,
    timed_path_json,
    write_text_atomic,
)
from holdframe.core.trajectory import FloatArray, Trajectory

#: Frames per second of the animator's timing chart and of frame stepping.
CHART_FPS = 24.0


class Motion:
    """An original motion with what was recorded alongside it (pen pressure)."""

    def __init__(self, trajectory: Trajectory, pressure: FloatArray | None = None) -> None:
        self.trajectory = trajectory
        self.pressure = pressure


class SetMotionCommand(QUndoCommand):
    """Replace the original motion (recording, clearing, generating)."""

    def __init__(self, doc: Document, motion: Motion | None, text: str) -> None:
        super().__init__(text)
        self._doc = doc
        self._new = motion
        self._old = doc.motion

    def redo(self) -> None:
        self._doc._apply_motion(self._new)

    def undo(self) -> None:
        self._doc._apply_motion(self._old)


class SetParamsCommand(QUndoCommand):
    """Change filter parameters. Consecutive changes of the same control merge into one step."""

    ID = 1001

    def __init__(self, doc: Document, new: FilterParams, key: str) -> None:
        super().__init__(f"Change {key}")
        self._doc = doc
        self._old = doc.params
        self._new = new
        self._key = (key, doc.edit_serial)

    def id(self) -> int:
        return self.ID

    def mergeWith(self, other: QUndoCommand) -> bool:
        if not isinstance(other, SetParamsCommand) or other._key != self._key:
            return False
        self._new = other._new
        return True

    def redo(self) -> None:
        self._doc._apply_params(self._new)

    def undo(self) -> None:
        self._doc._apply_params(self._old)


class Document(QObject):
    """The open motion, its filter settings and result, the playhead and the file.

    Signals:
        motionChanged: the original motion was replaced (or cleared).
        paramsChanged: a filter parameter changed.
        resultChanged: the filter result (and figures) were recomputed.
        playheadChanged(float): the playhead moved, seconds.
        fileChanged: the file path or the modified state changed.
    """

    motionChanged = Signal()
    paramsChanged = Signal()
    resultChanged = Signal()
    playheadChanged = Signal(float)
    fileChanged = Signal()

    def __init__(self, parent: QObject | None = None) -> None:
        super().__init__(parent)
        self.undo_stack = QUndoStack(self)
        self.motion: Motion | None = None
        self.params = FilterParams()
        self.result: RetimeResult | None = None
        self.figures: TimingFigures | None = None
        self._reference: TimingReference | None = None
        self.path: Path | None = None
        self.extra: dict[str, Any] = {}
        self.units: dict[str, str] = {"time": "s", "space": "px"}
        self.playhead = 0.0
        #: bumped when a drag or edit of a control ends, so the next change is its own undo step
        self.edit_serial = 0
        self.undo_stack.cleanChanged.connect(lambda _clean: self.fileChanged.emit())

    # -- reading state -------------------------------------------------------------------------
    @property
    def original(self) -> Trajectory | None:
        return self.motion.trajectory if self.motion else None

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
    def set_motion(self, motion: Motion | None, text: str = "Record Motion") -> None:
        self.undo_stack.push(SetMotionCommand(self, motion, text))

    def clear_motion(self) -> None:
        if self.motion is not None:
            self.set_motion(None, "Clear Motion")

    def set_params(self, key: str, **changes: Any) -> None:
        """Change filter parameters by field name (``sigma_s=0.2``); ``key`` names the control."""
        new = replace(self.params, **changes)
        if new != self.params:
            self.undo_stack.push(SetParamsCommand(self, new, key))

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
        self.motionChanged.emit()
        self._refilter()
        start, end = self.time_range()
        self.set_playhead(min(max(self.playhead, start), end))

    def _apply_params(self, params: FilterParams) -> None:
        self.params = params
        self.paramsChanged.emit()
        self._refilter()

    def _refilter(self) -> None:
        if self.original is None:
            self.result = None
            self.figures = None
        else:
            self.result = retime(self.original, self.params)
            self.figures = timing_figures(
                self.original,
                self.result.retimed,
                self.result.source_t,
                on_path=True,
                reference=self._reference,
            )
        self.resultChanged.emit()

    # -- files ---------------------------------------------------------------------------------
    def to_json(self, fps: float | None = None) -> dict[str, Any]:
        """The document as a timed-path object (with ``retimed`` and ``filter``)."""
        if self.original is None:
            raise ValueError("there is no motion to save")
        return timed_path_json(
            self.original,
            self.result,
            fps=fps,
            auto_sigma_v=self.params.sigma_v is None,
            units=self.units,
            extra=self.extra,
            pressure=self.motion.pressure if self.motion else None,
        )

    def load(self, path: str | Path) -> None:
        """Replace the document with a file's contents. Raises `HoldframeError`, unchanged then."""
        doc = load_timed_path(path)
        self.replace_with(doc, Path(path))

    def replace_with(self, doc: TimedPath, path: Path | None, modified: bool = False) -> None:
        """Replace everything with ``doc`` (a fresh history); ``modified`` marks it unsaved."""
        self.undo_stack.clear()
        self.path = path
        self.extra = dict(doc.extra)
        self.units = dict(doc.units)
        self.params = doc.filter or FilterParams()
        self.paramsChanged.emit()
        self.playhead = doc.original.start
        self._apply_motion(Motion(doc.original, doc.pressure))
        self.playheadChanged.emit(self.playhead)
        if modified:
            self.undo_stack.resetClean()  # unsaved until the next save, nothing to undo
        self.fileChanged.emit()

    def new(self) -> None:
        """An empty, untitled document with default parameters."""
        self.undo_stack.clear()
        self.path = None
        self.extra = {}
        self.units = {"time": "s", "space": "px"}
        self.params = FilterParams()
        self.paramsChanged.emit()
        self.playhead = 0.0
        self._apply_motion(None)
        self.fileChanged.emit()

    def save(self, path: str | Path) -> None:
        """Write the document atomically to ``path`` and mark it saved."""
        write_text_atomic(path, dumps(self.to_json()))
        self.path = Path(path)
        self.undo_stack.setClean()
        self.fileChanged.emit()

    def export(self, path: str | Path, fps: float | None) -> None:
        """Write the retimed motion, optionally at a fixed frame rate; the document is unchanged."""
        write_text_atomic(path, dumps(self.to_json(fps)))

    # -- frames --------------------------------------------------------------------------------
    def chart_times(self) -> FloatArray:
        """Frame times of the timing chart (every 1/24 s from the start), seconds."""
        start, end = self.time_range()
        if end <= start:
            return np.zeros(0)
        return start + np.arange(int((end - start) * CHART_FPS + 1e-9) + 1) / CHART_FPS
