"""The pipeline: what turns a track into its result, written once.

    evaluate(track) = apply_edits(track, run_base(track))

`run_base` runs the track's method on its motion; `apply_edits` applies the animator's timing
edits to a retiming (hold weights, inserted holds, pins). The command line, the API and the
editor all call these, so a track's result is the same wherever it is computed. The editor calls
the two steps apart: a timing edit does not re-run the method, and a slow method runs off the
GUI thread.

`track_deformation` is the sprite's rotation and squash and stretch on a track's shown result
(its look, `core.deform`): the canvas, the onion skin and every writer read it, from here.

`track_export` and `track_json` turn a track and its result into what the writers take: an
`holdframe.io.Export`, or a version-1 timed-path object (the keys each track of a version-2 file
has). No Qt here.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from holdframe.colours import palette_colour, scene_colours
from holdframe.core.deform import Deformation, Pose, deformation
from holdframe.core.errors import HoldframeError
from holdframe.core.methods import MethodResult, method, run_method
from holdframe.core.metrics import extreme_times
from holdframe.core.timing import (
    TIMING_KEY,
    Hold,
    TimingEdits,
    check_edits,
    holds_report,
    timed_result,
    timing_json,
)
from holdframe.core.trajectory import CHART_FPS, FloatArray
from holdframe.motion import RIGID, kind_extra
from holdframe.scene.model import ABF, Track

#: The extra key holding the editor's per-track state: the track's method and the other
#: methods' settings.
EDITOR_KEY = "holdframe_editor"


@dataclass(frozen=True)
class TrackResult:
    """A track's result.

    Attributes:
        track: the track it is the result of.
        base: its method's result before the timing edits.
        result: the result shown, played and exported (the timing edits applied to a
            retiming; ``base`` itself otherwise).
        holds: the holds of ``result`` (output times, seconds; empty unless a retiming).
        extremes: original times (s) of the motion's extreme poses.
        chart_fps: the chart rate the edits were applied at (inserted holds count its frames).
    """

    track: Track
    base: MethodResult
    result: MethodResult
    holds: tuple[Hold, ...]
    extremes: FloatArray
    chart_fps: float = CHART_FPS

    @cached_property
    def deformation(self) -> Deformation:
        """The sprite's rotation and squash and stretch on ``result`` (`track_deformation`)."""
        return track_deformation(self.track, self.result, self.chart_fps)

    def deform(self, times: ArrayLike) -> Pose:
        """The sprite's rotation and deformation at output ``times`` (the track's own time, s)."""
        return self.deformation.at(times)


def rigid_angle(track: Track, result: MethodResult, times: ArrayLike) -> FloatArray:
    """A rigid body's own rotation (radians, clockwise) in ``result`` at output ``times``: its
    angle at the original time shown (a retiming), else the method's filtered angle."""
    motion = track.motion
    t = np.atleast_1d(np.asarray(times, dtype=np.float64))
    angle = np.asarray(motion.rigid["angle"], dtype=np.float64)
    warp = result.warp(t)
    if warp is not None:
        return np.interp(warp, motion.trajectory.t, angle)
    scale = float(motion.rigid.get("angle_scale", 0.0))
    if scale > 0:  # a method that filters the scaled angle itself
        return np.asarray(result.at(t), dtype=np.float64)[:, 2] / scale
    return np.interp(t, motion.trajectory.t, angle)


def track_deformation(track: Track, result: MethodResult, chart_fps: float = CHART_FPS):
    """The rotation and squash and stretch of a track's sprite on its shown ``result``, by its
    look (`scene.model.Look`: orient, squash, size), counted in frames of ``chart_fps``; a
    rigid body keeps its own rotation and squashes on its recorded contacts. The one place
    this is computed: the editor draws it and every writer writes it."""
    look = track.look
    motion = track.motion
    rigid = motion.spec.turns and "angle" in motion.rigid
    own = (lambda t: rigid_angle(track, result, t)) if rigid else None
    if not motion.spec.planar or motion.trajectory.dim < 2:
        return deformation(result, fps=chart_fps, size=look.size)
    contacts = motion.rigid.get("contacts") if rigid else None
    return deformation(
        result,
        fps=chart_fps,
        size=look.size,
        orient=look.orient,
        squash=look.squash,
        own_angle=own,
        contacts=contacts,
    )


def run_base(track: Track) -> MethodResult:
    """Run the track's method on its motion with its settings."""
    return run_method(track.method, track.motion.trajectory, track.values)


def apply_edits(
    track: Track, base: MethodResult, chart_fps: float = CHART_FPS, strict: bool = False
) -> TrackResult:
    """The track's result from its method's result ``base``: the timing edits applied when the
    method is a retiming (other methods make new poses; edits do not apply to them).

    ``strict``: an edit entry that names no hold, extreme or time of the motion is a one-line
    `HoldframeError` naming it (a file's or a script's edits; the editor's name what they
    were made on).
    """
    extremes = extreme_times(track.motion.trajectory)
    if not method(base.name).retimes:
        return TrackResult(track, base, base, (), extremes, chart_fps)
    if strict:
        _check_edits(track, base, extremes, chart_fps)
    result, holds = timed_result(base, track.timing, extremes=extremes, fps=chart_fps)
    return TrackResult(track, base, result, tuple(holds), extremes, chart_fps)


def evaluate(track: Track, chart_fps: float = CHART_FPS, strict: bool = False) -> TrackResult:
    """The track's result: its method, then its timing edits (``strict``: see `apply_edits`)."""
    return apply_edits(track, run_base(track), chart_fps, strict)


def with_edits(track: Track, base: MethodResult, reference, chart_fps: float = CHART_FPS):
    """A comparison's row of the track's own method, from its result ``base``: the result its
    timing edits give (the one shown and exported) and its figures, measured against the
    original's ``reference`` (`core.metrics.TimingReference`)."""
    from holdframe.core.metrics import timing_figures

    traj = track.motion.trajectory
    edited = base if track.timing.empty else apply_edits(track, base, chart_fps).result
    return edited, timing_figures(traj, edited.motion, edited.source_t, reference=reference)


def compared_summary(
    track: Track,
    name: str,
    columns: tuple[int, ...],
    settings: dict[str, Any] | None,
    reference,
    chart_fps: float = CHART_FPS,
):
    """Method ``name``'s row of a comparison of ``track`` (``settings``: that method's) as a
    `core.methods.MethodSummary`; the track's own method's with its timing edits (`with_edits`),
    as the command line's `compare` measures it."""
    from holdframe.core.methods import compare_one, summary_of

    result, figures = compare_one(track.motion.trajectory, name, settings, reference)
    if name == track.method and not track.timing.empty:
        result, figures = with_edits(track, result, reference, chart_fps)
    return summary_of(name, result, figures, columns)


def holds(track: Track, chart_fps: float = CHART_FPS, strict: bool = True) -> list[dict[str, Any]]:
    """The extremes and holds of the track's result, in output order, each a dict: ``kind``
    ("hold" or "extreme"), ``source`` (the original time a weight names, s),
    ``source_start``/``source_end``, ``start``/``end`` (output times, s), ``frames`` (at the
    chart rate) and ``weight`` (`core.timing.holds_report`). Empty for a method that makes new
    poses. ``strict``: its timing edits are checked as `evaluate` checks them."""
    base = run_base(track)
    if not method(base.name).retimes:
        return []
    extremes = extreme_times(track.motion.trajectory)
    if strict:
        _check_edits(track, base, extremes, chart_fps)
    return holds_report(base, extremes=extremes, edits=track.timing, fps=chart_fps)


def edits_that_apply(track: Track, chart_fps: float = CHART_FPS) -> tuple[TimingEdits, int]:
    """The track's timing edits without those that name nothing of its own motion (`check_edits`
    would refuse them: edits copied from another track), and how many were left out."""
    edits = track.timing
    if edits.empty:
        return edits, 0
    base = run_base(track)
    kept = replace(edits, weights=(), inserted=(), pins=())
    if not method(base.name).retimes:
        return kept, len(edits.weights) + len(edits.inserted) + len(edits.pins)
    extremes = extreme_times(track.motion.trajectory)
    dropped = 0
    for field_name in ("weights", "inserted", "pins"):
        for entry in getattr(edits, field_name):
            trial = replace(kept, **{field_name: (*getattr(kept, field_name), entry)})
            try:
                _check_edits(replace(track, timing=trial), base, extremes, chart_fps)
            except HoldframeError:
                dropped += 1
                continue
            kept = trial
    return kept, dropped


def _check_edits(track: Track, base: MethodResult, extremes, chart_fps: float) -> None:
    """Refuse (one-line `HoldframeError`) a timing edit of ``track`` that names no hold,
    extreme or time of its motion (`core.timing.check_edits`)."""
    if not track.timing.empty:
        traj = track.motion.trajectory
        check_edits(
            traj, base.grid_t, base.grid_warp, track.timing, extremes=extremes, fps=chart_fps
        )


def edits_allowed(track: Track) -> None:
    """Refuse (`HoldframeError`) timing edits on a track whose method makes new poses."""
    if not track.timing.empty and not track.retimes:
        raise HoldframeError(
            f"{track.name}: timing edits need a retiming method, not {track.method!r}"
        )


def track_extra(track: Track, chart_fps: float = CHART_FPS) -> dict[str, Any]:
    """The extra top-level keys a track's timed path holds: its own unknown keys, the timing
    edits, its kind's key (keyframes, rigid_body, mocap) and the editor's state."""
    own = kind_extra(track.motion)
    # another kind's key that the file also held stays as it was (it is not this track's kind)
    extra = {k: v for k, v in track.extra.items() if k not in (*own, EDITOR_KEY, TIMING_KEY)}
    if not track.timing.empty or chart_fps != CHART_FPS:
        extra[TIMING_KEY] = timing_json(track.timing, chart_fps)
    extra.update(own)
    others = {k: dict(v) for k, v in track.settings.items() if k != ABF}
    editor = {"method": track.method, "settings": others}
    if track.method != ABF:
        editor["settings"][ABF] = dict(track.settings[ABF])
    extra[EDITOR_KEY] = editor
    return extra


def track_export(
    track: Track,
    result: MethodResult | None,
    fps: float | None = None,
    chart_fps: float = CHART_FPS,
):
    """The `holdframe.io.Export` of a track and its result (``fps``: the export's frame rate)."""
    from holdframe import io

    motion = track.motion
    rigid = motion.spec is RIGID
    auto = track.settings[result.name].get("sigma_v", 0) is None if result is not None else False
    return io.Export(
        original=motion.trajectory,
        result=result,
        fps=fps,
        units=dict(track.units),
        extra=track_extra(track, chart_fps),
        pressure=motion.pressure,
        auto_sigma_v=auto,
        angle_scale=float(motion.rigid.get("angle_scale", 0.0)) if rigid else None,
        angle=np.asarray(motion.rigid["angle"], dtype=float) if rigid else None,
        bvh=motion.bvh,
        name=track.name,
        offset=track.offset,
        look=track.look,
        deformation=track_deformation(track, result, chart_fps) if result is not None else None,
        chart_fps=chart_fps,
        colour=track.colour,
    )


def scene_export(
    scene,
    results: dict[str, MethodResult | None],
    fps: float | None = None,
    tracks: list[Track] | None = None,
):
    """The `holdframe.io.SceneExport` of a scene's shown tracks (or ``tracks``): each track's
    export with its name and offset, and the version-2 document of them for the JSON writer.
    ``results[track.id]`` is each track's result."""
    from dataclasses import replace

    from holdframe import io
    from holdframe.scene.file import scene_json

    chosen = list(scene.shown() if tracks is None else tracks)
    if not chosen:
        raise HoldframeError("there is no track to export: every track is hidden")
    # a track without a colour of its own is drawn in the palette's lowest no track has, as
    # the editor first gives it (`scene_colours`)
    colours = dict(
        zip(
            (t.id for t in scene.tracks),
            scene_colours([t.colour for t in scene.tracks]),
            strict=True,
        )
    )
    chosen = [
        t if t.colour else replace(t, colour=colours.get(t.id) or palette_colour(i))
        for i, t in enumerate(chosen)
    ]
    exports = [track_export(t, results.get(t.id), fps, scene.chart_fps) for t in chosen]
    part = replace(scene, tracks=tuple(chosen))
    document = scene_json(part, results, fps=fps, arrays=True) if len(chosen) > 1 else None
    return io.SceneExport(tuple(exports), fps, document, scene.chart_fps)


def track_json(
    track: Track,
    result: MethodResult | None,
    fps: float | None = None,
    chart_fps: float = CHART_FPS,
    arrays: bool = False,
) -> dict[str, Any]:
    """A track as a version-1 timed-path object: ``original``, ``retimed`` (its result),
    ``filter``, ``units`` and the extra keys (`track_extra`)."""
    from holdframe.core.timed_path import timed_path_json

    data = timed_path_json(
        track.motion.trajectory,
        result,
        fps=fps,
        auto_sigma_v=track.settings[result.name].get("sigma_v", 0) is None if result else False,
        units=track.units,
        extra=track_extra(track, chart_fps),
        pressure=track.motion.pressure,
        arrays=arrays,
    )
    look = track.look
    if result is not None and (look.orient or look.squash > 0) and track.motion.spec.planar:
        data["retimed"][DEFORM_KEY] = deform_json(
            track_deformation(track, result, chart_fps), data["retimed"]["t"], arrays
        )
    return data


#: The key of ``retimed`` holding the sprite's rotation and squash and stretch at its times
#: (written when the track's look orients or squashes it; readers may ignore it).
DEFORM_KEY = "deform"


def deform_json(deformation: Deformation, times: ArrayLike, arrays: bool = False) -> dict:
    """The sprite's pose at ``times`` (s) as written in ``retimed.deform``: ``angle`` (its
    rotation, radians clockwise, a rigid body's own included), ``axis`` (the direction its
    ``sx`` scales along, radians) and ``sx`` (sy = 1 / sx), one value per time."""
    pose = deformation.at(np.asarray(times, dtype=np.float64))
    columns = {"angle": pose.angle, "axis": pose.axis, "sx": pose.sx}
    return {k: (np.asarray(v) if arrays else np.asarray(v).tolist()) for k, v in columns.items()}
