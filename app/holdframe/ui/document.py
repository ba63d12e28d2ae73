"""The editor's document: a thin Qt adapter over a scene of tracks (`holdframe.scene`).

The scene (immutable, no Qt) is the one source of truth; every edit makes a new scene and
pushes it as one generic undo step (`SetSceneCommand`: the scene before and after, merged while
one control is dragged). One track is *current*: the panel, the timing tools and most of the
canvas act on it, and the properties ``motion``, ``method``, ``settings``, ``timing``,
``result``, ``holds`` … are that track's. Results come from the pipeline
(`holdframe.scene.pipeline`), the same functions the command line and the API call; the
current track's method runs off the GUI thread when it would take longer than a frame, and
its figures are measured in the background. Views never run a filter; they listen to the
signals and read the state.
"""

from __future__ import annotations

import contextlib
import math
import os
from collections.abc import Iterator
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
from PySide6.QtCore import QObject, Signal
from PySide6.QtGui import QUndoCommand, QUndoStack

from holdframe.colours import lowest_free, own_indices
from holdframe.core.bilateral import FilterParams
from holdframe.core.cancel import Cancelled, stoppable
from holdframe.core.deform import Deformation, Pose
from holdframe.core.errors import HoldframeError
from holdframe.core.methods import (
    METHODS,
    MethodResult,
    filter_params,
    fresh_work,
    method,
)
from holdframe.core.metrics import (
    TimingFigures,
    TimingReference,
    extreme_times,
    timing_figures,
    timing_reference,
)
from holdframe.core.timed_path import TimedPath, parse_json_text, write_json_atomic
from holdframe.core.timing import (
    MAX_INSERTED_FRAMES,
    Hold,
    TimingEdits,
    apply_timing,
    find_holds,
    frames_in,
    inserted_at,
    rippled_pins,
    source_tolerance,
    with_hold_weight,
    with_inserted,
    with_pin,
    with_weight,
    without_pin,
)
from holdframe.core.trajectory import FloatArray, Trajectory, frame_times
from holdframe.motion import (  # noqa: F401  (Motion and the mocap helpers re-exported)
    RIGID,
    Motion,
    MotionKind,
    kind_named,
    mocap_column_label,
    mocap_forward_column,
)
from holdframe.scene.file import (
    read_scene,
    scene_from_json,
    track_from_timed_path,
)
from holdframe.scene.model import Look, Scene, Track, check_colour, check_name, check_offset
from holdframe.scene.pipeline import (
    TrackResult,
    apply_edits,
    edits_that_apply,
    evaluate,
    run_base,
    scene_export,
    track_deformation,
)
from holdframe.snapshot import ABF, SceneSnapshot, snapshot_json
from holdframe.ui.background import LatestJob
from holdframe.ui.scheduler import Scheduler
from holdframe.ui.theme import track_colour
from holdframe.workers import run_in_worker

#: Poses × dimensions above which even the quick figures are measured off the GUI thread
#: (a 114-value capture pose makes the "near an extreme pose" test a 114-D k-d tree query).
LIVE_FIGURES_MAX_VALUES = 30_000
#: Work (`methods.fresh_work`: samples × pose values × passes computed from scratch) above which
#: a change runs its method off the GUI thread, the last result staying shown until the new
#: one arrives: 10 passes on the one-minute capture took 0.5 s a change, the image bilateral
#: filter 0.15 s. A 20,000-sample sketch's second pass (40,000) still runs within the change.
LIVE_WORK_MAX_VALUES = 40_000
#: Samples above which every change runs its method off the GUI thread, even with nothing to
#: compute from scratch: its cartoon timing and the timing edits pass over every sample on
#: each change (≈ 35 ms at 20,000 samples, 190 ms at 100,000), which would block a drag.
LIVE_SAMPLES_MAX = 20_000
#: What a track is called when its kind gives it a name.
TRACK_NAMES = {"sketch": "stroke", "keyframes": "keys", "rigid": "body", "mocap": "capture"}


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
    """A copy of per-method settings (each method's a flat dict of numbers, strings and None)."""
    return {name: dict(values) for name, values in settings.items()}


@dataclass(frozen=True)
class HoldTable:
    """The holds a result shows as objects (`shown_holds`) and how many chart frames it rests
    in each: what the canvas, the plots and the timing panel list, found once per result."""

    holds: tuple[Hold, ...]
    frames: tuple[int, ...]


def hold_table(
    holds: tuple[Hold, ...], original: Trajectory, tolerance: float, fps: float
) -> HoldTable:
    """Every extreme inside the motion and the ends where they rest (the ends that do not
    rest are no objects to time), with their frames at the chart rate ``fps`` (as
    `timing.frames_in`, counted from the original's start). No Qt: runs off the GUI thread."""
    start, end = original.start, original.end
    shown = tuple(
        h for h in holds if h.length > 0 or start + tolerance < h.source < end - tolerance
    )
    if not shown:
        return HoldTable((), ())
    edges = np.array([(h.start, h.end) for h in shown], dtype=np.float64) - start
    first = np.ceil(edges[:, 0] * fps - 1e-9)
    last = np.floor(edges[:, 1] * fps + 1e-9)
    frames = np.maximum(0, last - first + 1).astype(int)
    return HoldTable(shown, tuple(frames.tolist()))


@dataclass(frozen=True)
class _Prepared:
    """A document's new contents, validated and computed, not yet shown."""

    scene: Scene
    results: dict[str, TrackResult]


class SetSceneCommand(QUndoCommand):
    """Replace the scene (and the current track): the one undo command of the editor.

    Commands with the same ``merge`` key within one interactive edit (`Document.edit_serial`)
    merge into one undo step: a drag of a control, a key or a track's offset is one step.
    """

    ID = 1001

    def __init__(
        self,
        doc: Document,
        scene: Scene,
        current: str | None,
        text: str,
        merge: str | None = None,
    ) -> None:
        super().__init__(text)
        self._doc = doc
        self._old = (doc.scene, doc.current_id)
        self._new = (scene, current)
        self._merge = (merge, doc.edit_serial) if merge else None

    def id(self) -> int:
        return self.ID if self._merge else -1

    def mergeWith(self, other: QUndoCommand) -> bool:
        if not isinstance(other, SetSceneCommand) or other._merge != self._merge:
            return False
        self._new = other._new
        return True

    def redo(self) -> None:
        self._doc._apply_scene(*self._new)

    def undo(self) -> None:
        self._doc._apply_scene(*self._old)


def _rippled(
    original: Trajectory,
    base: MethodResult,
    extremes: FloatArray,
    before: tuple[TimingEdits, float],
    after: tuple[TimingEdits, float],
) -> tuple[tuple[float, float], ...]:
    """The pins of ``after``'s edits moved with what the edits and chart rate ``after`` move
    against ``before`` (each (edits, chart fps)), on the method's result ``base`` of
    ``original`` (`core.timing.rippled_pins`)."""

    def shot(timing: TimingEdits, rate: float):
        unpinned = replace(timing, pins=())
        return apply_timing(
            original, base.grid_t, base.grid_warp, unpinned, extremes=extremes, fps=rate
        )

    moved = rippled_pins(after[0].pins, shot(*before), shot(*after))
    if before[1] == after[1]:
        return moved
    # at another chart rate, each pin on the new rate's nearest frame: a pin is a frame the
    # animator dragged, and between frames no frame would show its pose
    rate, start = after[1], original.start
    return tuple((start + round((t - start) * rate) / rate, source) for t, source in moved)


def _extent(spans) -> tuple[float, float]:
    """The earliest start and latest end of (track, (start, end)) spans, s; (0, 0) for none."""
    spans = list(spans)
    if not spans:
        return 0.0, 0.0
    return min(a for _, (a, _) in spans), max(b for _, (_, b) in spans)


def _chart_holds(table: HoldTable) -> list[tuple[float, int]]:
    """The holds of a `HoldTable` as the spacing chart labels them: (original time of the
    pose held, s; frames), the same frames the canvas and the timing panel give."""
    return [(h.source, n) for h, n in zip(table.holds, table.frames, strict=True)]


def _same_inputs(a: tuple, b: tuple) -> bool:
    """Whether two (objects …, number) keys name the same objects (by identity) and number."""
    return all(x is y for x, y in zip(a[:-1], b[:-1], strict=True)) and a[-1] == b[-1]


class Document(QObject):
    """The open scene, its current track's result and figures, the playhead and the file.

    Signals:
        sceneChanged: a track was added, removed, reordered, renamed, shown, hidden, locked,
            soloed or moved on the timeline (or the scene was replaced).
        currentTrackChanged: another track became the current one.
        trackResultChanged(str): the result of the track with that id was recomputed (any
            track; the current track's also emits resultChanged).
        motionChanged: the current track's motion was replaced (or there is none now).
        paramsChanged: its method or a parameter changed.
        timingChanged: its timing edits or the chart rate changed (resultChanged follows).
        resultChanged: its result was recomputed. Its figures follow: until then `figures`
            still holds the last result's (a new motion's are pending).
        filteringChanged(bool): a change's method started (True) or finished (False) running
            off the GUI thread (`filtering`); meanwhile the last result stays shown.
        figuresChanged: the figures were measured.
        playheadChanged(float): the playhead moved, seconds on the scene timeline.
        fileChanged: the file path or the modified state changed.
        replaced: another scene became the document (new, opened, restored), history and all.
    """

    sceneChanged = Signal()
    currentTrackChanged = Signal()
    trackResultChanged = Signal(str)
    motionChanged = Signal()
    paramsChanged = Signal()
    timingChanged = Signal()
    resultChanged = Signal()
    filteringChanged = Signal(bool)
    figuresChanged = Signal()
    playheadChanged = Signal(float)
    fileChanged = Signal()
    replaced = Signal()
    #: the current track's look changed (its sprite, orientation or squash and stretch)
    lookChanged = Signal()

    def __init__(self, parent: QObject | None = None) -> None:
        super().__init__(parent)
        self.undo_stack = QUndoStack(self)
        self.scene = Scene()
        #: the id of the current track (None without tracks)
        self.current_id: str | None = None
        #: every other track's result, by track id (the current track's is `result`)
        self._results: dict[str, TrackResult] = {}
        self.result: MethodResult | None = None
        #: the holds of the shown result after the timing edits (empty for other methods)
        self.holds: tuple[Hold, ...] = ()
        #: original times (s) of the current motion's extreme poses
        self.extremes: FloatArray = np.zeros(0)
        self._base_result: MethodResult | None = None  # the method's result before the edits
        self._colour_indices: dict[str, int] = {}  # track id → its place in the track palette
        self._base_holds_of: tuple[MethodResult, list[Hold]] | None = None  # `_base_holds`
        self._base_key: tuple | None = None
        #: the key (as `_base_key`) of the method run off the GUI thread, while it runs
        self._pending_key: tuple | None = None
        #: when work runs: the method off the GUI thread, figures, distances ahead (`ui.scheduler`)
        self.scheduler = Scheduler(self, self._measure_quick_figures, self.complete_figures)
        self._source_tolerance = 1e-6
        self.figures: TimingFigures | None = None
        self._figures_result: MethodResult | None = None
        self._figures_of: tuple[Trajectory, str] | None = None
        #: figures measured and shown since the document was made (tests: a drag's are once)
        self.figure_measurements = 0
        #: views' work on a result done with the method off the GUI thread (`add_result_view`)
        self._result_views: dict[str, Any] = {}
        #: what those jobs made, for the result they were made for: (result, {name: data})
        self._view_data: tuple[MethodResult, dict[str, Any]] | None = None
        self._hold_table: tuple[tuple, HoldTable] | None = None
        #: the timing edits last applied: (base result, edits, motion, chart rate), TrackResult
        self._edited: tuple[tuple, TrackResult] | None = None
        #: how often the timing edits were applied on the GUI thread (tests)
        self.edits_applied = 0
        #: the tracks' spans on the scene timeline with what they were found from (`_spans`)
        self._span_cache: tuple | None = None
        #: how often the spans were found (tests: once per scene or result, not per paint)
        self.span_computations = 0
        self._reference: TimingReference | None = None
        self.path: Path | None = None
        self._stamp: tuple[int, int] | None = None  # the file's as opened or saved here
        #: what the last file opened was read as beyond what it says (`SceneFile.renamed`)
        self.read_note: str | None = None
        #: the capture a BVH document was opened from (saving never writes over it)
        self.source_path: Path | None = None
        #: the version of the file opened (1 or 2; 0 for a capture, None for a new document)
        self.opened_version: int | None = None
        self.playhead = 0.0
        #: bumped when a drag or edit of a control ends, so the next change is its own undo step
        self.edit_serial = 0
        #: each track's deformation with what it was computed from (`deformation`)
        self._deforms: dict[str, tuple[tuple, Deformation]] = {}
        # (signal to signal: Qt drops the link when either side goes, a lambda would outlive it)
        self.undo_stack.cleanChanged.connect(self.fileChanged)

    @property
    def filter_job(self) -> LatestJob:
        """The current track's method running off the GUI thread (`Scheduler.method_job`)."""
        return self.scheduler.method_job

    @property
    def figures_job(self) -> LatestJob:
        return self.scheduler.figures_job

    @property
    def prepare_job(self) -> LatestJob:
        return self.scheduler.prepare_job

    # -- reading state -------------------------------------------------------------------------
    @property
    def track(self) -> Track | None:
        """The current track."""
        if self.current_id is None:
            return None
        for t in self.scene.tracks:
            if t.id == self.current_id:
                return t
        return None

    @property
    def tracks(self) -> tuple[Track, ...]:
        return self.scene.tracks

    @property
    def motion(self) -> Motion | None:
        track = self.track
        return track.motion if track else None

    @property
    def method(self) -> str:
        track = self.track
        return track.method if track else ABF

    @property
    def settings(self) -> dict[str, dict[str, Any]]:
        track = self.track
        return track.settings if track else default_settings()

    @property
    def timing(self) -> TimingEdits:
        track = self.track
        return track.timing if track else TimingEdits()

    @property
    def chart_fps(self) -> float:
        """Frames per second of ticks, onion skin, frame stepping and export."""
        return self.scene.chart_fps

    @property
    def units(self) -> dict[str, str]:
        track = self.track
        return dict(track.units) if track else {"time": "s", "space": "px"}

    @property
    def offset(self) -> float:
        """Where the current track starts on the scene timeline, seconds."""
        track = self.track
        return track.offset if track else 0.0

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
        """Start and end of what plays, seconds ((0, 0) without a motion): from the earliest
        start to the latest end of a shown track's result (a timing edit may lengthen a shot),
        offsets included; the range an export of the scene covers. Of every track when none
        is shown."""
        return self._spans()[2]

    def timeline_range(self) -> tuple[float, float]:
        """`time_range` of every track, shown or not (the scene timeline, where each track's
        bar is dragged), seconds."""
        return self._spans()[1]

    def track_span(self, track: Track) -> tuple[float, float]:
        """Where a track's shown result starts and ends on the scene timeline, seconds."""
        known = self._spans()[0].get(track.id)
        if known is not None and known[0] is track:
            return known[1]
        return self._span_of(track)  # a track not (or no longer) in the scene

    def _span_of(self, track: Track) -> tuple[float, float]:
        traj = track.motion.trajectory
        result = self.track_result(track.id)
        end = result.end if result is not None else traj.end
        return traj.start + track.offset, end + track.offset

    def _spans(
        self,
    ) -> tuple[
        dict[str, tuple[Track, tuple[float, float]]], tuple[float, float], tuple[float, float]
    ]:
        """Every track's span, and the time range of every track and of the shown ones, found
        once per scene and results (a timeline's paint and every playhead move ask for them,
        for every track)."""
        parts = (self.scene, self.result, *self._results.values())
        known = self._span_cache
        same = known is not None and len(known[0]) == len(parts)
        if not same or any(a is not b for a, b in zip(known[0], parts, strict=True)):
            self.span_computations += 1
            spans = {t.id: (t, self._span_of(t)) for t in self.scene.tracks}
            shown = [spans[t.id] for t in self.shown_tracks()] or list(spans.values())
            known = (parts, spans, _extent(spans.values()), _extent(shown))
            self._span_cache = known
        return known[1], known[2], known[3]

    def local_time(self, seconds: float | None = None) -> float:
        """Scene time ``seconds`` (default: the playhead) in the current track's own time."""
        return (self.playhead if seconds is None else seconds) - self.offset

    def set_local_playhead(self, seconds: float) -> None:
        """Move the playhead to the current track's own time ``seconds``."""
        self.set_playhead(seconds + self.offset)

    def local_frame(self, seconds: float | None = None) -> int:
        """The current track's chart frame (0 at its start) at scene time ``seconds`` (default:
        the playhead)."""
        o = self.original
        start = o.start if o is not None else 0.0
        return round((self.local_time(seconds) - start) * self.chart_fps)

    def track_result(self, track_id: str) -> MethodResult | None:
        """The result shown for any track (the current one's is `result`)."""
        if track_id == self.current_id:
            return self.result
        known = self._results.get(track_id)
        return known.result if known else None

    def deformation(self, track_id: str) -> Deformation | None:
        """A track's sprite rotation and squash and stretch on its shown result
        (`scene.pipeline.track_deformation`), kept until its result or its look changes; None
        without a result."""
        result = self.track_result(track_id)
        if result is None:
            return None
        track = self.scene.track(track_id)
        key = (id(result), track.look, self.chart_fps, id(track.motion))
        known = self._deforms.get(track_id)
        if known is None or known[0] != key:
            if len(self._deforms) > 4 * len(self.scene.tracks) + 8:
                self._deforms.clear()
            known = (key, track_deformation(track, result, self.chart_fps))
            self._deforms[track_id] = known
        return known[1]

    def pose(self, track_id: str, seconds: float | FloatArray) -> Pose | None:
        """A track's sprite rotation and deformation at its own output time(s) ``seconds``."""
        deformation = self.deformation(track_id)
        return deformation.at(seconds) if deformation is not None else None

    def results(self) -> dict[str, MethodResult | None]:
        """Every track's shown result by id."""
        return {t.id: self.track_result(t.id) for t in self.scene.tracks}

    def colour_index(self, track_id: str) -> int:
        """A track's place in the track palette (`ui.theme.track_colour`):
        given in stacking order when the document first sees a track without a colour of its
        own (`Track.colour`), the lowest one no track has, and kept through reorders, so a
        track keeps its colour."""
        known = self._colour_indices
        live = [t.id for t in self.scene.tracks if t.colour is None]
        for gone in [k for k in known if k not in live]:
            del known[gone]
        own = own_indices([t.colour for t in self.scene.tracks])
        for tid in live:
            if tid not in known:
                known[tid] = lowest_free(set(known.values()) | own)
        return known[track_id]

    def track_colour(self, track_id: str) -> str:
        """A track's colour, ``"#rrggbb"``: its own (`Track.colour`: read from its file, or
        chosen), else the palette's at its `colour_index`."""
        colour = self.scene.track(track_id).colour
        if colour is not None:
            return colour
        return track_colour(self.colour_index(track_id)).lower()

    def set_track_colour(self, track_id: str, colour: str) -> None:
        """Give a track a colour of its own, ``"#rrggbb"`` (one undo step)."""
        track = self.scene.track(track_id)
        colour = check_colour(colour)
        if colour != self.track_colour(track_id) or track.colour is None:
            self._push(self.scene.with_track(replace(track, colour=colour)), "Track Colour")

    def _coloured(self, scene: Scene) -> Scene:
        """``scene`` with every track's colour written into it (a save keeps the colours)."""
        for track in scene.tracks:
            if track.colour is None:
                scene = scene.with_track(replace(track, colour=self.track_colour(track.id)))
        return scene

    def shown_tracks(self) -> tuple[Track, ...]:
        """The tracks drawn and played (visible; only the soloed while any is)."""
        return self.scene.shown()

    # -- edits (all undoable) ------------------------------------------------------------------
    def _push(
        self, scene: Scene, text: str, merge: str | None = None, current: str | None = ...
    ) -> None:
        target = self.current_id if current is ... else current
        self.undo_stack.push(SetSceneCommand(self, scene, target, text, merge))

    @property
    def editable(self) -> bool:
        """Whether the current track may be edited: there is one, and it is not locked."""
        track = self.track
        return track is not None and not track.locked

    def _push_track(self, track: Track, text: str, merge: str | None = None) -> None:
        """Push the track changed (undoable); a locked track keeps what it has (its motion,
        method, settings, look, takes and timing: a lock protects the layer, as in an
        editor of layers)."""
        if self.scene.track(track.id).locked:
            return
        self._push(self.scene.with_track(track), text, merge)

    def set_motion(
        self,
        motion: Motion | None,
        text: str = "Record Motion",
        merge: str | None = None,
        keep_timing: bool | None = None,
    ) -> None:
        """Replace the current track's motion (undoable); ``merge`` names a control whose drag
        is one step. Without a track, the motion becomes a new track.

        The timing edits are cleared with it unless ``keep_timing`` (default: kept while one
        control is dragged, i.e. when ``merge`` is given). None removes the current track.
        """
        track = self.track
        if motion is None:
            if track is not None and not track.locked:
                self.remove_track(track.id, text)
            return
        if track is None:
            self.add_track(motion, text=text)
            return
        if track.locked:
            return
        keep = merge is not None if keep_timing is None else keep_timing
        changed = track.with_motion(motion, timing=track.timing if keep else TimingEdits())
        self._push_track(changed, text, merge)

    def clear_motion(self) -> None:
        """Remove the current track (its motion and takes); undoable. A locked one is refused
        (`HoldframeError`): a lock protects the layer."""
        if self.motion is not None:
            self.remove_track(self.current_id, "Clear Motion")

    def set_params(self, key: str, **changes: Any) -> None:
        """Change the animation bilateral filter's parameters (``sigma_s=0.2``)."""
        self.set_method_params(ABF, key, **changes)

    def set_method_params(self, name: str, key: str, **changes: Any) -> None:
        """Change parameters of method ``name``; ``key`` names the control (for undo merging)."""
        track = self.track
        if track is None:
            return
        changed = track.with_settings(name, **changes)
        if changed.settings != track.settings:
            # the undo step is named as the panel names the control ("Change Hold reach σs")
            labels = {p.key: p.label for p in method(name).params}
            self._push_track(changed, f"Change {labels.get(key, key)}", merge=f"settings:{key}")

    def set_look(self, look: Look, text: str = "Change Look", merge: str | None = None) -> None:
        """Give the current track ``look`` (undoable); ``merge`` names a control whose drag is
        one step."""
        track = self.track
        if track is not None and look != track.look:
            self._push_track(replace(track, look=look), text, merge)

    def change_look(self, key: str, **changes: Any) -> None:
        """Change fields of the current track's look (``squash=0.5``; `HoldframeError` for a
        bad value); ``key`` names the control (for undo merging)."""
        track = self.track
        if track is not None:
            self.set_look(replace(track.look, **changes), f"Change {key}", merge=f"look:{key}")

    def set_method(self, name: str) -> None:
        """Time the current track with method ``name`` (undoable)."""
        method(name)
        track = self.track
        if track is not None and name != track.method:
            self.seal_edits()
            self._push_track(replace(track, method=name), "Method")
            self.seal_edits()

    # -- tracks (undoable) ---------------------------------------------------------------------
    def add_track(
        self, motion: Motion, name: str | None = None, text: str = "Add Track", **fields: Any
    ) -> Track:
        """Add a track of ``motion`` on top of the others and make it current."""
        base = name or TRACK_NAMES.get(motion.kind, "track")
        track = Track(name=self.scene.unique_name(base), motion=motion, **fields)
        self._push(self.scene.adding(track), text, current=track.id)
        return track

    def duplicate_track(self, track_id: str) -> Track:
        """A copy of a track (its motion, settings and timing) just above it, made current, in
        a colour of its own (the palette's next), unlocked: a locked track's copy is the one to
        work on."""
        source = self.scene.track(track_id)
        copy = source.copy(self.scene.unique_name(f"{source.name} copy"))
        copy = replace(copy, colour=None, locked=False)
        at = self.scene.index(track_id) + 1
        self._push(self.scene.adding(copy, at), "Duplicate Track", current=copy.id)
        return copy

    def remove_track(self, track_id: str, text: str = "Delete Track") -> None:
        """Remove a track (undoable); a locked one is refused (`HoldframeError`), as a locked
        layer is in an editor of layers: it was deleted without a word."""
        locked = self.scene.track(track_id)
        if locked.locked:
            raise HoldframeError(f"{locked.name} is locked: unlock it to delete it")
        i = self.scene.index(track_id)
        scene = self.scene.removing(track_id)
        current = self.current_id
        if current == track_id:
            current = scene.tracks[min(i, len(scene.tracks) - 1)].id if scene.tracks else None
        self._push(scene, text, current=current)

    def rename_track(self, track_id: str, name: str) -> None:
        """Rename a track (`HoldframeError` for an empty or overlong name). A name another
        track has gets a number (``ball 2``), as a layer's does in Blender: each name picks one
        track (``--track``, the CSV's track column)."""
        track = self.scene.track(track_id)
        name = self.scene.unique_name(check_name(name), renaming=track_id)
        if name != track.name:
            self._push(self.scene.with_track(replace(track, name=name)), "Rename Track")

    def move_track(self, track_id: str, to: int) -> None:
        """Move a track to position ``to`` of the stacking order (0 is the bottom)."""
        if self.scene.index(track_id) != to:
            self._push(self.scene.moving(track_id, to), "Reorder Tracks")

    def set_track_flag(self, track_id: str, flag: str, value: bool) -> None:
        """Show or hide (``visible``), lock or unlock (``locked``), solo or unsolo (``solo``)."""
        if flag not in ("visible", "locked", "solo"):
            raise HoldframeError(f"unknown track flag {flag!r}")
        track = self.scene.track(track_id)
        if getattr(track, flag) != bool(value):
            words = {"visible": ("Show", "Hide"), "locked": ("Lock", "Unlock")}
            on, off = words.get(flag, ("Solo", "Unsolo"))
            text = f"{on if value else off} Track"
            self._push(self.scene.with_track(replace(track, **{flag: bool(value)})), text)

    def set_track_offset(self, track_id: str, offset: float, merge: str | None = None) -> None:
        """Where a track starts on the scene timeline, seconds; a drag (``merge``) is one step.
        A locked track stays where it is (as a locked layer does)."""
        track = self.scene.track(track_id)
        offset = check_offset(float(offset))
        if offset != track.offset and not track.locked:
            self._push(self.scene.with_track(replace(track, offset=offset)), "Move Track", merge)

    def copy_timing(self, source_id: str, target_ids: list[str]) -> dict[str, int]:
        """Give the tracks ``target_ids`` the method, settings and timing edits of another.

        An edit that names nothing of a target's own motion (a hold it does not have, a time
        past its end) is left out there, as a file could not keep it; returns, per target
        name, how many were left out (only those with any)."""
        source = self.scene.track(source_id)
        scene = self.scene
        left_out: dict[str, int] = {}
        for target_id in target_ids:
            target = scene.track(target_id)
            if target_id == source_id or target.locked:  # (a locked track keeps its own)
                continue
            changed = replace(
                target,
                method=source.method,
                settings=copy_settings(source.settings),
                timing=source.timing,
            )
            kept, dropped = edits_that_apply(changed, self.chart_fps)
            if dropped:
                left_out[target.name] = dropped
            scene = scene.with_track(replace(changed, timing=kept))
        if scene is not self.scene:
            self._push(scene, "Copy Timing")
        return left_out

    def set_background(self, background: dict[str, Any] | None, text: str = "Background") -> None:
        """The reference image traced over (`scene.model.check_background`), or None."""
        scene = replace(self.scene, background=background)
        if scene.background != self.scene.background:
            self._push(scene, text, merge="background" if text == "Background Opacity" else None)

    def select_track(self, track_id: str | None) -> None:
        """Make another track current (not an undo step of its own)."""
        if track_id == self.current_id:
            return
        if track_id is not None:
            self.scene.index(track_id)
        self._apply_scene(self.scene, track_id)

    # -- timing edits (undoable) ---------------------------------------------------------------
    @property
    def retimes(self) -> bool:
        """True when the shown method is a retiming (timing edits apply to it)."""
        return method(self.method).retimes

    def shown_captures_retimed(self) -> bool:
        """Whether every shown capture track is timed by a retiming method (its frames are its
        own poses, as a BVH holds them)."""
        return all(method(t.method).retimes for t in self.shown_tracks() if t.kind == "mocap")

    def set_timing(
        self,
        edits: TimingEdits,
        text: str = "Change Timing",
        merge: str | None = None,
        fps: float | None = None,
    ) -> None:
        """Replace the timing edits (and the chart rate with ``fps``), undoable. A pin the
        other edits leave past the shot's end (a lighter hold shortened it) is let go: no
        file may keep it (`core.timing.check_edits` refuses it)."""
        fps = self.chart_fps if fps is None else float(fps)
        track = self.track
        edits = self._pins_rippled(edits, fps)
        edits = self._pins_within_the_shot(edits, fps)
        if edits == self.timing and fps == self.chart_fps:
            return
        scene = replace(self.scene, chart_fps=fps)
        if fps != self.chart_fps:  # (the rate is the scene's: every track's pins move with it)
            for other in self.scene.tracks:
                if other.id == self.current_id:  # (its pins ripple with its own edits, below)
                    continue
                moved = self._others_pins_rippled(other, fps)
                if moved is not other.timing:
                    scene = scene.with_track(replace(other, timing=moved))
        if track is not None and edits != track.timing:
            if track.locked:  # (the chart rate is the scene's: it may change, and a locked
                if fps == self.chart_fps:  # track's pins move with its inserted holds)
                    return
                moved = self._others_pins_rippled(track, fps)
                if moved is not track.timing:
                    scene = scene.with_track(replace(track, timing=moved))
            else:
                scene = scene.with_track(replace(track, timing=edits))
        if fps != self.chart_fps:  # … and so do the pins of every take not shown now
            for other in scene.tracks:
                rippled = self._takes_rippled(other, fps)
                if rippled is not other:
                    scene = scene.with_track(rippled)
        self._push(scene, text, merge)

    def _takes_rippled(self, track: Track, fps: float) -> Track:
        """``track`` with the pins of its takes other than the active one moved along with
        their inserted holds and weights at the chart rate ``fps`` (each take's method result
        found for it): a take chosen again after a rate change pins what it pinned (its pins
        had stayed, and squeezed a weighted hold into a crawl)."""
        takes = list(track.takes)
        changed = False
        for i, take in enumerate(takes):
            edits = take.timing
            if i == track.active_take or not edits.pins or not (edits.inserted or edits.weights):
                continue
            shown = track.with_motion(take.motion, timing=edits)
            if not shown.retimes:
                continue
            traj = take.motion.trajectory
            try:
                base = run_base(shown)
                before, after = (edits, self.chart_fps), (edits, fps)
                moved = _rippled(traj, base, extreme_times(traj), before, after)
            except HoldframeError:  # (a take its method cannot time: its pins stay)
                continue
            if moved != edits.pins:
                takes[i] = replace(take, timing=replace(edits, pins=moved))
                changed = True
        return replace(track, takes=tuple(takes)) if changed else track

    def _pins_rippled(self, edits: TimingEdits, fps: float) -> TimingEdits:
        """``edits`` with its pins moved along with what its other edits (a hold's weight, an
        inserted hold, the chart rate) move, when the pins themselves are as they were
        (`core.timing.rippled_pins`)."""
        base, current = self._base_result, self.timing
        if not edits.pins or edits.pins != current.pins or base is None or self.original is None:
            return edits
        if replace(edits, pins=()) == replace(current, pins=()) and fps == self.chart_fps:
            return edits
        moved = _rippled(
            self.original, base, self.extremes, (current, self.chart_fps), (edits, fps)
        )
        return replace(edits, pins=moved)

    def _others_pins_rippled(self, track: Track, fps: float) -> TimingEdits:
        """``track``'s timing edits with its pins moved along with its inserted holds at the
        chart rate ``fps`` (as `_pins_rippled` moves the current track's)."""
        edits = track.timing
        if not edits.pins or not edits.inserted:
            return edits
        if track.id == self.current_id:  # (the current track's result is kept apart)
            base, extremes = self._base_result, self.extremes
        else:
            known = self._results.get(track.id)
            base, extremes = (None, None) if known is None else (known.base, known.extremes)
        if base is None or not method(base.name).retimes:
            return edits
        moved = _rippled(
            track.motion.trajectory, base, extremes, (edits, self.chart_fps), (edits, fps)
        )
        return replace(edits, pins=moved)

    def _pins_within_the_shot(self, edits: TimingEdits, fps: float) -> TimingEdits:
        """``edits`` without the pins past the end of the shot the other edits give."""
        base = self._base_result
        if not edits.pins or base is None or self.original is None:
            return edits
        unpinned = replace(edits, pins=())
        end = apply_timing(
            self.original, base.grid_t, base.grid_warp, unpinned, extremes=self.extremes, fps=fps
        ).end
        kept = tuple(p for p in edits.pins if p[0] <= end + 1e-9)
        return edits if len(kept) == len(edits.pins) else replace(edits, pins=kept)

    def set_chart_fps(self, fps: float) -> None:
        """Frames per second of the timing chart (undoable)."""
        self.set_timing(self.timing, f"Chart Rate {fps:g} fps", fps=fps)

    def _tolerance(self) -> float:
        """How far (s) two original times may be apart and name the same pose."""
        return self._source_tolerance

    def set_hold_weight(self, source: float, weight: float, merge: str | None = None) -> None:
        """Weight (0–3) of the hold at the extreme at original time ``source`` (s); an entry
        that named it another way (a time inside it, from a file) gives way."""
        base = self._base_result
        if base is None or self.original is None:
            edits = with_weight(self.timing, source, weight, self._tolerance())
        else:
            holds = self._base_holds(base)
            edits = with_hold_weight(
                self.timing, holds, base.grid_t, base.grid_warp, self._tolerance(), source, weight
            )
        self.set_timing(edits, "Change Hold Weight", merge)

    def _base_holds(self, base: MethodResult) -> list[Hold]:
        """The holds of the method's result ``base`` before the edits (what a weight names),
        found once per result: a weight's drag asks on every step."""
        known = self._base_holds_of
        if known is None or known[0] is not base:
            holds = find_holds(self.original, base.grid_t, base.grid_warp, self.extremes)
            known = (base, holds)
            self._base_holds_of = known
        return known[1]

    def hold_weight(self, source: float) -> float:
        """The weight the timing edits give the hold at the extreme at original time ``source``
        (1 when none), as the pipeline applied it (`core.timing.Hold.weight`)."""
        for hold in self.holds:
            if abs(hold.source - source) <= self._tolerance():
                return float(hold.weight)
        for s, w in self.timing.weights:  # (no result yet)
            if abs(s - source) <= self._tolerance():
                return float(w)
        return 1.0

    def insert_hold(self, source: float, frames: int) -> None:
        """Hold the pose at original time ``source`` (s) for ``frames`` frames; at the pose of
        a hold inserted before, that one holds them too (two at one pose lost a frame each)."""
        text = f"Insert Hold ×{frames}"
        (there,) = inserted_at(self.timing.inserted, [source], self._tolerance())
        if there is not None:
            self.set_inserted_frames(there, self.timing.inserted[there][1] + frames, text=text)
            return
        self.set_timing(with_inserted(self.timing, source, frames), text)

    def set_inserted_frames(
        self,
        index: int,
        frames: int,
        merge: str | None = None,
        text: str = "Change Inserted Hold",
    ) -> None:
        """Make inserted hold ``index`` last ``frames`` chart frames (1–`MAX_INSERTED_FRAMES`)."""
        frames = int(min(max(frames, 1), MAX_INSERTED_FRAMES))
        inserted = tuple(
            (s, frames if i == index else n) for i, (s, n) in enumerate(self.timing.inserted)
        )
        edits = replace(self.timing, inserted=inserted)
        self.set_timing(edits, text, merge)

    def remove_inserted(self, index: int) -> None:
        inserted = tuple(x for i, x in enumerate(self.timing.inserted) if i != index)
        self.set_timing(replace(self.timing, inserted=inserted), "Remove Inserted Hold")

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
        """Move the playhead (seconds on the scene timeline), kept within the scene."""
        start, end = self.time_range()
        seconds = float(min(max(seconds, start), end))
        if seconds != self.playhead:
            self.playhead = seconds
            self.playheadChanged.emit(seconds)

    # -- applying a scene (called by the undo command) -----------------------------------------
    def _apply_scene(self, scene: Scene, current: str | None) -> None:
        """Make ``scene`` the document's, with track ``current`` current; recompute what
        changed (the pipeline, per track) and tell the views."""
        old_scene, old_track, old_chart = self.scene, self.track, self.scene.chart_fps
        ids = [t.id for t in scene.tracks]
        if current not in ids:
            current = ids[-1] if ids else None
        switched = current != self.current_id
        keep = old_track is not None and old_track.id in ids and self._pending_key is None
        if switched and keep and self._base_result is not None and self.result is not None:
            self._results[old_track.id] = TrackResult(
                old_track,
                self._base_result,
                self.result,
                self.holds,
                self.extremes,
                old_chart,
            )
        self.scene = scene
        self.current_id = current
        self._update_others(scene, old_chart)
        track = self.track
        if switched:
            self._stop_filtering()
            self._enter_track(track)
            self.currentTrackChanged.emit()
            self.lookChanged.emit()
            self.timingChanged.emit()
            self.paramsChanged.emit()
            self.motionChanged.emit()
            self._refilter()
        elif track is None:
            if old_track is not None:
                self._enter_track(None)
                self.motionChanged.emit()
                self._refilter()
        elif old_track is not None and track is not old_track:
            new_motion = track.motion is not old_track.motion
            new_params = track.method != old_track.method or track.settings != old_track.settings
            new_timing = track.timing != old_track.timing or scene.chart_fps != old_chart
            if new_timing:
                self.timingChanged.emit()
            if new_motion:
                self._enter_track(track)
                self.motionChanged.emit()
            if new_params:
                self.paramsChanged.emit()
            if new_motion or new_params or new_timing:
                self._refilter()
            if track.look != old_track.look:
                self.lookChanged.emit()
        elif scene.chart_fps != old_chart:
            self.timingChanged.emit()
            self._refilter()
        if switched or _layout_changed(old_scene, scene, current):
            self.sceneChanged.emit()
        start, end = self.time_range()
        self.set_playhead(min(max(self.playhead, start), end))

    def _enter_track(self, track: Track | None) -> None:
        """The current track's per-motion state: its reference figures, extremes, tolerance,
        and what is known of its result (from the other tracks' results)."""
        motion = track.motion if track else None
        self._reference = timing_reference(motion.trajectory) if motion else None
        self.extremes = extreme_times(motion.trajectory) if motion else np.zeros(0)
        self._source_tolerance = source_tolerance(motion.trajectory) if motion else 1e-6
        self._base_key = None
        self._base_result = None
        known = self._results.pop(track.id, None) if track else None
        if known is not None and known.track.motion is motion:
            self._base_result = known.base
            self._base_key = (
                track.id,
                known.track.method,
                repr(known.track.settings[known.track.method]),
                id(motion.trajectory),
            )
            self.result, self.holds = known.result, known.holds

    def _update_others(self, scene: Scene, old_chart: float) -> None:
        """Recompute the result of every track but the current one whose track changed."""
        ids = {t.id for t in scene.tracks}
        for gone in [k for k in self._results if k not in ids]:
            del self._results[gone]
        for track in scene.tracks:
            if track.id == self.current_id:
                continue
            known = self._results.get(track.id)
            if known is not None and known.track is track and scene.chart_fps == old_chart:
                continue
            same_base = (
                known is not None
                and known.track.motion is track.motion
                and known.track.method == track.method
                and known.track.settings == track.settings
            )
            if same_base:
                self._results[track.id] = apply_edits(track, known.base, scene.chart_fps)
            else:
                self._results[track.id] = evaluate(track, scene.chart_fps)
            self.trackResultChanged.emit(track.id)

    @property
    def filtering(self) -> bool:
        """Whether the method of the last change is still running off the GUI thread (the
        result shown is then the one before it)."""
        return self._pending_key is not None

    def _method_key(self) -> tuple:
        track = self.track
        return (track.id, track.method, repr(track.values), id(track.motion.trajectory))

    def _refilter(self) -> None:
        self.scheduler.stop_figures(timers=False)
        if self.original is None:
            self._stop_filtering()
            self.result = None
            self._base_result = self._base_key = None
            self.figures = self._figures_result = self._figures_of = None
            self.scheduler.quick_timer.stop()
            self.holds = ()
            self.resultChanged.emit()
            return
        key = self._method_key()
        if self._base_key != key:  # a timing edit alone does not re-run the method
            if key == self._pending_key:
                return  # already running: its result shows the timing edits as they are then
            same_motion = self._base_key is not None and self._base_key[3] == key[3]
            # past the live samples every change runs off the GUI thread: its work is not
            # asked for (≈ 2 ms a step of a drag at 100,000 samples)
            heavy = len(self.original) > LIVE_SAMPLES_MAX or (
                fresh_work(self.method, self.original, dict(self.settings[self.method]))
                > LIVE_WORK_MAX_VALUES
            )
            if same_motion and heavy:
                self._filter_in_background(key)
                return
            self._filter_now(key)
        else:
            self._stop_filtering()  # back to what is shown (an undo): the run is not needed
        self._show_base_result()

    def _filter_in_background(self, key: tuple) -> None:
        """Run the track's method for ``key`` off the GUI thread; a newer change supersedes it."""
        track = self.track
        traj = track.motion.trajectory
        chart_fps = self.chart_fps
        started = self._pending_key is None
        self._pending_key = key

        tolerance = self._source_tolerance
        chart = self._chart_job(track, chart_fps)
        # what the views need of the result (markers, ticks, …), made with it: landing costs
        # the GUI thread only the drawing
        jobs = {name: prepare(self) for name, prepare in self._result_views.items()}

        def work(cancelled) -> tuple[MethodResult, TrackResult, HoldTable, Any, dict] | None:
            # the timing edits too (a pass over every sample): the GUI thread only shows it
            try:  # superseded, it stops between the filter's steps: the newer change starts sooner
                with stoppable(cancelled):
                    base = run_base(track)
            except Cancelled:
                return None
            if cancelled():
                return None
            evaluated = apply_edits(track, base, chart_fps)
            table = hold_table(evaluated.holds, traj, tolerance, chart_fps)
            views = {n: job(evaluated, table) for n, job in jobs.items() if job is not None}
            return base, evaluated, table, chart(evaluated.result, table), views

        def done(out: tuple[MethodResult, TrackResult, HoldTable, Any, dict[str, Any]]) -> None:
            result, evaluated, table, spacing, views = out
            if self._pending_key == key and self.original is traj:
                self._pending_key = None
                self._base_result, self._base_key = result, key
                self.filteringChanged.emit(False)
                # edited meanwhile (a timing edit, the chart rate): applied again here
                same = self.track is track and self.chart_fps == chart_fps
                if same:
                    shown = evaluated.result
                    self._hold_table = ((shown, chart_fps, traj), table)
                    self._chart = ((id(shown), chart_fps), spacing, shown)
                    self._view_data = (shown, views)
                self._show_base_result(evaluated if same else None)

        def failed(error: Exception) -> None:
            if self._pending_key == key:
                self._stop_filtering()
            raise error

        self.scheduler.run(work, done, failed)
        if started:
            self.filteringChanged.emit(True)

    def add_result_view(self, name: str, prepare: Any) -> None:
        """Let a view do its work on a result off the GUI thread, with the method that makes
        it: ``prepare(doc)`` is called on the GUI thread when such a run starts (to read what
        the work needs: the view's geometry, the timing edits) and returns ``job`` (or None),
        and ``job(evaluated, table)`` (`TrackResult`, `HoldTable`; no Qt widgets) runs in the
        background after the method. What it returns is `view_data(name)` once the result is
        shown. Changes computed on the GUI thread have none: the view does its work then."""
        self._result_views[name] = prepare

    def view_data(self, name: str) -> Any:
        """What view ``name``'s job made for the shown result (None: made for another, or
        none)."""
        known = self._view_data
        if known is None or known[0] is not self.result:
            return None
        return known[1].get(name)

    def hold_table(self) -> HoldTable:
        """The shown result's holds as objects and their frames (`hold_table`), found once per
        result (with a change run off the GUI thread: in the background, with the method)."""
        o = self.original
        if self.result is None or o is None:
            return HoldTable((), ())
        key = (self.result, self.chart_fps, o)
        known = self._hold_table
        if known is None or any(a is not b for a, b in zip(known[0], key, strict=True)):
            known = (key, hold_table(self.holds, o, self._source_tolerance, self.chart_fps))
            self._hold_table = known
        return known[1]

    def _chart_job(self, track: Track, chart_fps: float) -> Any:
        """The spacing chart of a result of ``track`` (`core.chart.spacing_chart`), as a
        function of the result to run off the GUI thread."""
        from holdframe.core.chart import spacing_chart

        o, extremes = track.motion.trajectory, self.extremes

        def chart(result: MethodResult, table: HoldTable) -> Any:
            end = result.end
            times = frame_times(o.start, end, chart_fps) if end > o.start else np.zeros(0)
            frames = frame_times(o.start, o.end, chart_fps)
            flags = [h.inserted for h in table.holds]
            return spacing_chart(o, result, frames, extremes, times, _chart_holds(table), flags)

        return chart

    def _stop_filtering(self) -> None:
        if self._pending_key is not None:
            self._pending_key = None
            self.scheduler.cancel_run()
            self.filteringChanged.emit(False)

    def finish_filtering(self) -> None:
        """Compute the last change's result now if it is still running off the GUI thread, so
        what is saved, exported or compared is the result of the settings shown."""
        if self._pending_key is not None:
            self._filter_now(self._pending_key)
            self._show_base_result()

    def _filter_now(self, key: tuple) -> None:
        """Run the track's method for ``key`` (the current settings) here, superseding any run
        off the GUI thread."""
        self._stop_filtering()
        self._base_result = run_base(self.track)
        self._base_key = key

    def _show_base_result(self, evaluated: TrackResult | None = None) -> None:
        """The method's result with the timing edits applied (``evaluated``, when they were
        applied already) becomes the shown result."""
        track, base = self.track, self._base_result
        key = (base, track.timing, track.motion, self.chart_fps)
        if evaluated is None:
            known = self._edited
            if known is not None and _same_inputs(known[0], key):
                # the same method result and edits (a drag back to a value shown last, an
                # undo of a look change): its timed result again, with this track
                was = known[1]
                evaluated = TrackResult(
                    track, base, was.result, was.holds, was.extremes, was.chart_fps
                )
            else:
                evaluated = apply_edits(track, base, self.chart_fps)
                self.edits_applied += 1
        self._edited = (key, evaluated)
        self.result, self.holds = evaluated.result, evaluated.holds
        if self.method == ABF:
            self.scheduler.prepare_ahead(self.original, self.params)
        kept = self._figures_of  # the last figures stay for the same motion and method
        if kept is None or kept[0] is not self.original or kept[1] != self.method:
            # a new motion's (or method's) figures show as "measuring…" until measured
            self.figures = pending_figures(self.original, self._reference)
            self._figures_of, self._figures_result = (self.original, self.method), None
        self.scheduler.figures_soon(heavy=self.figures_are_heavy())
        self.resultChanged.emit()
        self.trackResultChanged.emit(self.current_id)

    def _measure_quick_figures(self) -> None:
        """The shown result's figures, but for its distance from the path (a method that moves
        poses has that measured a moment later), measured off the GUI thread: at every size a
        change draws its frame first and its figures land when measured (the panel shows the
        last ones, greyed, until then); a newer change supersedes them."""
        if self.result is None or self.original is None:
            return
        retimes = method(self.method).retimes
        self._measure_in_background(measure_path=retimes, then_complete=not retimes)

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
        self.scheduler.quiet_timer.stop()
        if self.result is None or self.original is None:
            return
        measured = self._figures_result is self.result and self.figures is not None
        if measured and not figures_pending(self.figures):
            return
        self._measure_in_background()

    def _measure_in_background(
        self, measure_path: bool = True, then_complete: bool = False
    ) -> None:
        """The current result's figures (with ``measure_path``, its distance from the path too),
        measured off the GUI thread (superseded: dropped); ``then_complete`` measures the rest
        once the hand rests."""
        result, original, reference = self.result, self.original, self._reference
        on_path = method(self.method).retimes

        def measure() -> TimingFigures | None:
            try:  # in a worker process: a 114-D k-d tree query would take the GUI's GIL
                return run_in_worker(
                    timing_figures,
                    original,
                    result.motion,
                    result.source_t,
                    on_path=on_path,
                    reference=reference,
                    measure_path=measure_path,
                )
            except (HoldframeError, MemoryError):
                return None  # the figures stay "not measured"; the result itself is shown

        def done(figures: TimingFigures | None) -> None:
            if figures is not None and self.result is result:
                self.figures, self._figures_result = figures, result
                self.figure_measurements += 1
                self.figuresChanged.emit()
                if then_complete:
                    self.scheduler.measure_later()

        self.scheduler.measure(measure, done)

    def wait_for_figures(self, msecs: int = 30_000) -> None:
        """Block until a change filtering off the GUI thread and then the background figures
        have arrived (tests, benchmarks)."""
        scheduler = self.scheduler
        scheduler.wait_for(scheduler.method_job, msecs)
        while True:
            if scheduler.quick_timer.isActive():
                scheduler.quick_timer.stop()
                self._measure_quick_figures()
            elif scheduler.quiet_timer.isActive():
                self.complete_figures()
            scheduler.wait_for(scheduler.figures_job, msecs)
            # quick figures of a method that moves poses ask for the rest once they land
            if not (scheduler.quick_timer.isActive() or scheduler.quiet_timer.isActive()):
                break

    # -- files ---------------------------------------------------------------------------------
    def snapshot(self) -> SceneSnapshot:
        """What a save writes, taken cheaply (no encoding): the scene and the results are
        immutable and shared. Encode it anywhere, even in another process, with
        `snapshot_json`. A change still filtering off the GUI thread is finished first, so the
        result saved is that of the settings saved."""
        self.finish_filtering()
        return SceneSnapshot(self._coloured(self.scene), self.results(), self.path)

    def to_json(self, fps: float | None = None) -> dict[str, Any]:
        """The document as a timed-path object (version 2: every track with its result)."""
        return snapshot_json(self.snapshot(), fps)

    def load(self, path: str | Path) -> None:
        """Replace the document with a file's contents (a timed path of any version, or BVH).

        A transaction: the file is read, decoded and validated completely and every track's
        result computed before anything changes. On any failure it raises `HoldframeError`
        naming what is wrong, and the document, its path, its undo history and its modified
        state are exactly as they were.
        """
        path = Path(path)
        with _as_holdframe_error(path.name):
            read = read_scene(path)
            prepared = self._prepare(read.scene)
        if read.capture is not None:  # saving writes a timed path, never over the capture
            self._commit(prepared, None, source_path=path, version=0)
        else:
            self._commit(prepared, path, version=read.version)
        self.read_note = read.renamed_note()

    def replace_with(
        self, doc: TimedPath | Scene | dict, path: Path | None, modified: bool = False
    ) -> None:
        """Replace everything with ``doc`` (a scene, a version-1 `TimedPath` or a parsed file
        of any version); a fresh history; ``modified`` marks it unsaved.

        Validated and computed completely first: a `HoldframeError` leaves everything as it was.
        """
        name = path.name if path else "file"
        version = 2
        with _as_holdframe_error(name):
            if isinstance(doc, Scene):
                scene = doc
            elif isinstance(doc, TimedPath):
                stem = path.stem if path else "stroke"
                scene, version = Scene((track_from_timed_path(doc, name=stem),)), 1
            else:
                read = scene_from_json(doc, str(path) if path else "")
                scene, version = read.scene, read.version
            prepared = self._prepare(scene)
        self._commit(prepared, path, version=version)
        if modified:
            self.undo_stack.resetClean()  # unsaved until the next save, nothing to undo

    def open_text(self, text: str, name: str = "file") -> None:
        """Replace everything with a timed path's JSON text (an example, a restored autosave)."""
        with _as_holdframe_error(name):
            data = parse_json_text(text, name)
        self.replace_with(data, None)

    def _prepare(self, scene: Scene) -> _Prepared:
        """Every track's result, computed without touching this document; its timing edits
        checked as the command line checks them (a pin past the shot's end opened, was saved
        again, and the command line refused the file)."""
        from holdframe.scene.retime import about_track

        results = {}
        for i, track in enumerate(scene.tracks):
            with about_track(i, len(scene.tracks)):
                results[track.id] = evaluate(track, scene.chart_fps, strict=True)
        return _Prepared(scene, results)

    def _commit(
        self,
        prepared: _Prepared,
        path: Path | None,
        source_path: Path | None = None,
        version: int | None = None,
    ) -> None:
        """Make a prepared scene the document (nothing here can fail on the file's contents)."""
        scene = prepared.scene
        self._stop_filtering()
        self.scheduler.stop_figures()
        self.undo_stack.clear()
        # (clear() leaves a stack `resetClean` made never clean so: a restored autosave's
        # window marked every file it opened after it modified)
        self.undo_stack.setClean()
        self.path = path
        self._stamp = _disk_stamp(path)
        self.source_path = source_path
        self.opened_version = version
        self._results = dict(prepared.results)
        self.scene = scene
        self.current_id = scene.tracks[-1].id if scene.tracks else None
        track = self.track
        self.result, self.holds = None, ()
        self._enter_track(track)
        if track is not None:
            ready = prepared.results[track.id]
            self._figures_result = ready.result
            self._figures_of = (track.motion.trajectory, track.method)
            self.figures = timing_figures(
                track.motion.trajectory,
                ready.result.motion,
                ready.result.source_t,
                on_path=track.retimes,
                reference=self._reference,
                measure_path=track.retimes,
            )
        else:
            self.figures = self._figures_result = self._figures_of = None
        self.playhead = self.time_range()[0]
        self.sceneChanged.emit()
        self.currentTrackChanged.emit()
        self.timingChanged.emit()
        self.paramsChanged.emit()
        self.motionChanged.emit()
        self.lookChanged.emit()
        self.resultChanged.emit()
        for t in scene.tracks:
            self.trackResultChanged.emit(t.id)
        if self.result is not None and not self.retimes:
            self.scheduler.measure_later()
        self.playheadChanged.emit(self.playhead)
        self.fileChanged.emit()
        self.replaced.emit()

    def new(self) -> None:
        """An empty, untitled document with default settings."""
        self._commit(self._prepare(Scene()), None)

    def save(self, path: str | Path) -> None:
        """Write the document atomically to ``path`` (version 2) and mark it saved; never over
        a file it was read from or draws but its own (`check_export_target`): a save over the
        capture it was opened from replaced the capture with JSON."""
        self.check_export_target(path, "a save", keep_own=True)
        write_json_atomic(path, self.to_json())
        self.path = Path(path)
        self._stamp = _disk_stamp(self.path)
        self.opened_version = 2
        self.undo_stack.setClean()
        self.fileChanged.emit()

    def export(self, path: str | Path, fps: float | None, format: str | None = None) -> None:
        """Write every shown track's result in ``format`` (a name in `holdframe.io.FORMATS`;
        else the one ``path``'s suffix names), optionally at a fixed frame rate: one layer,
        element or animation per track, each at its offset."""
        from holdframe import io

        self.check_export_target(path)
        io.write(self.export_data(fps), path, format)

    def files_read(self) -> list[tuple[Path, str]]:
        """The files the document was read from or draws, each with what it is: its own file,
        the capture it was opened from, the background picture and the tracks' sprites (each
        as written, and beside the document's file, where the editor also looks for it)."""
        out: list[tuple[Path, str]] = []
        if self.path is not None:
            out.append((self.path, "this scene's own file"))
        if self.source_path is not None:
            out.append((self.source_path, "the capture this motion was opened from"))
        pictures = [(t.look.sprite, f"the sprite of {t.name!r}") for t in self.scene.tracks]
        if self.scene.background is not None:
            pictures.append((self.scene.background["path"], "the background picture"))
        for name, what in pictures:
            if name:
                out.append((Path(name), what))
                if self.path is not None:
                    out.append((self.path.parent / Path(name).name, what))
        return out

    def changed_on_disk(self) -> bool:
        """Whether the document's file was written by someone else (another window, another
        program) since it was opened or saved here: its time or size is not what they were."""
        return self.path is not None and _disk_stamp(self.path) != self._stamp

    def check_export_target(
        self, path: str | Path, writing: str = "an export", keep_own: bool = False
    ) -> None:
        """Refuse (`HoldframeError`) ``writing`` over a file the document was read from or
        draws (`files_read`; ``keep_own``: but its own file, which a save is for): it would be
        replaced (a scene by its shown tracks only, a capture by its retimed copy or by JSON),
        as no command of the CLI writes over its input."""
        for known, what in self.files_read():
            if keep_own and known == self.path:
                continue
            with contextlib.suppress(OSError):
                if os.path.samefile(path, known):
                    raise HoldframeError(
                        f"{Path(path).name} is {what}; {writing} there would replace it "
                        "(write to another file)"
                    )

    def export_data(self, fps: float | None = None) -> Any:
        """The shown tracks' results as a `holdframe.io.SceneExport` (of the settings shown: a
        change still filtering off the GUI thread is finished first)."""
        self.finish_filtering()
        if self.track is None or self.result is None:
            raise HoldframeError("there is no motion to export")
        # (every track's colour written in: the exports draw each track in the colour shown)
        return scene_export(self._coloured(self.scene), self.results(), fps)

    # -- path edits, performances and takes (issue 19) ------------------------------------------
    #: the capture speed changed (`capture_speed`)
    captureSpeedChanged = Signal(float)
    #: the take shown as a ghost beside the current one changed (`ghost`)
    ghostChanged = Signal()
    #: the capture speed the next record or performance is made at (`CAPTURE_SPEEDS`): its
    #: timestamps are scaled by it, so playback shows the result at 1×
    capture_speed: float = 1.0
    _ghost: tuple[str, Any, MethodResult] | None = None  # (track id, take, its result)

    def set_capture_speed(self, speed: float) -> None:
        """Record and perform at ``speed`` × real time (one of `CAPTURE_SPEEDS`)."""
        from holdframe.core.perform import check_speed

        speed = check_speed(speed)
        if speed != self.capture_speed:
            self.capture_speed = speed
            self.captureSpeedChanged.emit(speed)

    def _editable_track(self) -> Track:
        track = self.track
        if track is None:
            raise HoldframeError("there is no track to edit")
        if track.locked:
            raise HoldframeError(f"{track.name}: is locked (unlock it in the tracks panel)")
        return track

    def record_take(self, motion: Motion, new_track: bool = False) -> Track:
        """A stroke recorded on the canvas (its timestamps as the events gave them): scaled by
        the capture speed and kept as a take of the current track, made the active one — or
        of a new track (``new_track``, no track yet, or the current one locked). A track
        without takes keeps the motion it had as its first. One undo step.
        """
        from holdframe.scene.model import Take

        speed = self.capture_speed
        if speed != 1.0:
            traj = motion.trajectory
            scaled = Trajectory(traj.start + (traj.t - traj.start) * speed, traj.points)
            motion = replace(motion, trajectory=scaled)
        take = Take(motion, "record", _now(), speed)
        track = self.track
        if track is None or new_track or track.locked:
            text = "Record Motion" if track is None else "Record Track"
            return self.add_track(motion, text=text, takes=(take,), active_take=0)
        changed = track.with_take(take)  # (the motion it had stays a take)
        self._push_track(changed, "Record Motion")
        return changed

    def _set_path(
        self,
        traj: Trajectory,
        text: str,
        merge: str | None = None,
        base=None,
        last: bool = True,
    ) -> int:
        """The current track's path edited to ``traj``; returns how many timing edits it let
        go (``last``: the edit's last step; a drag's others keep them all)."""
        from holdframe.core.path_edit import edited_motion

        track = self._editable_track()
        motion = edited_motion(base if base is not None else track.motion, traj)
        # the timestamps are kept, so the timing edits (which name original times) stay — but
        # for an edit naming a hold or extreme the new path no longer has: it goes (a file
        # saved with it was refused by `holdframe retime`)
        changed = replace(track, motion=motion)
        dropped = 0
        if last and not track.timing.empty:
            kept, dropped = edits_that_apply(changed, self.chart_fps)
            changed = replace(changed, timing=kept)
        self._push_track(changed, text, merge)
        return dropped

    def smooth_path(self, radius: float) -> int:
        """Smooth the current track's path, ``radius`` sheet px (`core.path_edit.smooth_path`);
        returns how many timing edits it let go (they named what the path no longer has)."""
        from holdframe.core.path_edit import smooth_path

        track = self._editable_track()
        self.seal_edits()
        return self._set_path(smooth_path(track.motion.trajectory, radius), "Smooth Path")

    def drag_path(self, base: Motion, s0: float, delta, radius: float, last: bool = False) -> int:
        """Drag the point at arc length ``s0`` of ``base`` (the motion when the drag began) by
        ``delta`` sheet px with a falloff of ``radius`` px; a whole drag is one undo step, its
        ``last`` step letting go of the timing edits that name what the path no longer has
        (returns how many)."""
        from holdframe.core.path_edit import drag_point

        traj = drag_point(base.trajectory, s0, delta, radius)
        return self._set_path(traj, "Drag Path", merge="drag-path", base=base, last=last)

    def redraw_path(self, points, reach: float) -> int:
        """Redraw the stretch of the path between where the stroke ``points`` (sheet px)
        starts and ends (`core.path_edit.redraw_section`, within ``reach`` px of the path);
        returns how many timing edits it let go."""
        from holdframe.core.path_edit import redraw_section

        track = self._editable_track()
        self.seal_edits()
        return self._set_path(redraw_section(track.motion.trajectory, points, reach), "Redraw Path")

    def perform(self, take: Trajectory, pressure=None, emphasis: float = 0.0) -> float:
        """Give the current track the timing of ``take`` (a drag along its path, its
        timestamps as the events gave them), at the capture speed; kept as a new take.
        Returns the share of the path the take covered (it is stretched to all of it)."""
        from holdframe.core.perform import perform_track

        track = self._editable_track()
        performed, timing = perform_track(
            track, take, self.capture_speed, pressure, emphasis, when=_now()
        )
        self.seal_edits()
        self._push_track(performed, "Perform")
        return timing.cover

    def choose_take(self, index: int) -> None:
        """Make take ``index`` of the current track the active one (its motion the track's)."""
        track = self._editable_track()
        if not 0 <= index < len(track.takes):
            raise HoldframeError(f"no take {index + 1}: the track has {len(track.takes)}")
        if index != track.active_take:
            self._push_track(track.choosing_take(index), f"Choose Take {index + 1}")

    def delete_take(self, index: int) -> None:
        """Forget take ``index`` of the current track. The active take's place goes to the one
        before it (the first, for the first): the track shows a take it still has. The last
        take forgotten, the motion shown stays."""
        track = self._editable_track()
        takes = tuple(t for i, t in enumerate(track.takes) if i != index)
        active = track.active_take
        if active == index and takes:
            changed = replace(track, takes=takes, active_take=None).choosing_take(max(index - 1, 0))
        else:
            shifted = None if active is None or active == index else active - (active > index)
            changed = replace(track, takes=takes, active_take=shifted)
        self._push_track(changed, "Delete Take")

    def set_ghost_take(self, index: int | None) -> None:
        """Show take ``index`` of the current track as a ghost beside the active one (its
        result with the track's method and settings), or none."""
        track = self.track
        if index is None or track is None:
            self._ghost = None
        else:
            take = track.takes[index]
            ghost = replace(track.choosing_take(index), id=track.id)
            self._ghost = (track.id, take, evaluate(ghost, self.chart_fps).result)
        self.ghostChanged.emit()

    def ghost(self) -> tuple[int, MethodResult] | None:
        """The ghost take's index and its result, while it is still a take of the current
        track (and not the active one)."""
        track = self.track
        if self._ghost is None or track is None or self._ghost[0] != track.id:
            return None
        for i, take in enumerate(track.takes):
            if take is self._ghost[1] and i != track.active_take:
                return i, self._ghost[2]
        return None

    # -- the spacing chart ---------------------------------------------------------------------
    def spacing_chart(self):
        """The current track's spacing chart (`core.chart.spacing_chart`) at the chart rate,
        kept until its result or the chart rate changes; None without a result."""
        if self.result is None or self.original is None:
            return None
        key = (id(self.result), self.chart_fps)
        known = getattr(self, "_chart", None)
        if known is None or known[0] != key or known[2] is not self.result:
            chart = self._chart_job(self.track, self.chart_fps)(self.result, self.hold_table())
            known = (key, chart, self.result)
            self._chart = known
        return known[1]

    def key_places(self) -> FloatArray:
        """Where along the current path (0–1, by arc length) a keyframe track's keys are."""
        m = self.motion
        if m is None or not m.spec.keyed or m.key_times is None:
            return np.zeros(0)
        arc = m.trajectory.arc_length()
        total = float(arc[-1]) if arc[-1] > 0 else 1.0
        return np.interp(np.asarray(m.key_times, float), m.trajectory.t, arc) / total

    # -- frames --------------------------------------------------------------------------------
    def chart_times(self) -> FloatArray:
        """Frame times of the timing chart in the current track's own time (every
        1/``chart_fps`` s from its start), seconds."""
        o = self.original
        end = self.result.end if self.result is not None else o.end if o is not None else 0.0
        if o is None or end <= o.start:
            return np.zeros(0)
        return frame_times(o.start, end, self.chart_fps)

    def frame_of(self, seconds: float) -> int:
        """The chart frame nearest to scene time ``seconds`` (0 at the scene's start)."""
        return round((seconds - self.time_range()[0]) * self.chart_fps)

    def hold_frames(self, hold: Hold) -> int:
        """How many chart frames the shown result rests in ``hold``."""
        o = self.original
        return frames_in(hold, o.start if o is not None else 0.0, self.chart_fps)


def _now() -> str:
    """The local time, ISO 8601 to the second (when a take was made)."""
    from datetime import datetime

    return datetime.now().isoformat(timespec="seconds")


def _layout_changed(old: Scene, new: Scene, current: str | None) -> bool:
    """Whether anything but the current track's motion, method, settings and timing changed:
    the tracks, their order, names, switches, offsets and colours, another track, the
    background — or the current track's motion changed kind (the tracks list shows it)."""
    if [t.id for t in old.tracks] != [t.id for t in new.tracks]:
        return True
    if old.background != new.background or old.chart_fps != new.chart_fps:
        return True
    for a, b in zip(old.tracks, new.tracks, strict=True):
        if a is b:
            continue
        if a.id != current:
            return True
        if (a.name, a.offset, a.visible, a.locked, a.solo, a.colour, a.kind) != (
            b.name,
            b.offset,
            b.visible,
            b.locked,
            b.solo,
            b.colour,
            b.kind,
        ):
            return True
    return False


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


def _disk_stamp(path: Path | None) -> tuple[int, int] | None:
    """A file's modification time (ns) and size, or None (no file, or none there)."""
    if path is None:
        return None
    try:
        info = os.stat(path)
    except OSError:
        return None
    return info.st_mtime_ns, info.st_size
