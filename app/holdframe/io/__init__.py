"""Holdframe's file formats: one table of readers and writers, shared by the CLI and the editor.

Each `Format` has a name, the file-name suffixes it is chosen by (longest match first), a
reader and/or a writer, the Qt file-dialog filter string and a suggested file name. The CLI's
``holdframe retime IN -o OUT`` (and ``--format NAME``) and the editor's File ▸ Open and
File ▸ Export look formats up here, so a format registered with `register` appears in both.

Writers take an `Export`: the original motion, a method's result (anything with ``at(times)``,
``warp(times)`` and ``source_t``), the frame rate and what the motion was made from. Every
fixed-rate writer samples at `Export.frame_times`, i.e. `holdframe.core.trajectory.frame_times`.

No Qt here: the editor imports this package, never the other way round.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from holdframe.core.errors import HoldframeError
from holdframe.core.timed_path import (  # noqa: F401 (the writers)
    atomic_file,
    refuse_folder_name,
    write_bytes_atomic,
)
from holdframe.core.trajectory import CHART_FPS, FloatArray, Trajectory, frame_times

#: Two frames whose poses differ by at most this (space units) are one held pose in exports.
HOLD_TOLERANCE = 1e-6


@dataclass(frozen=True)
class Export:
    """Everything a writer may write.

    Attributes:
        original: the motion before retiming (times in seconds, poses in space units).
        result: the shown method's result (``at(times)``, ``warp(times)``, ``source_t``,
            ``motion``, ``name``), or None to write the original motion only.
        fps: frames per second asked for, or None (timed-path JSON and BVH then keep the
            original times; the frame exports use ``chart_fps``).
        chart_fps: the document's chart rate, frames per second: the frame exports' rate when
            ``fps`` is None.
        units: the timed path's ``units`` object.
        extra: the timed path's extra top-level keys (keyframes, rigid_body, …).
        pressure: pen pressure per original sample, 0–1, if any.
        auto_sigma_v: whether σv was chosen automatically (recorded in ``filter``).
        angle_scale: for a rigid body (``units.pose == "rigid-2d"``), L in px per radian: the
            third pose coordinate is angle · L.
        bvh: for motion capture, the parsed capture (the BVH writer needs it).
        angle: for a rigid body, its angle (radians) at each original sample, if known; else
            the angle is the third coordinate / ``angle_scale``.
        name: the track's name (layer and element names in the exports).
        offset: where the track starts on the scene timeline, seconds.
        look: the track's look (`scene.model.Look`: sprite file, anchor, size, orient,
            squash), or None for the built-in disc at `formats.SPRITE_SIZE`.
        deformation: the sprite's rotation and squash and stretch on ``result``
            (`core.deform.Deformation`, from `scene.pipeline.track_deformation`), or None.
        colour: the track's colour, ``"#rrggbb"`` (its sprite's in a scene of several
            tracks; `formats.layer_rgb`), or None for the palette's the editor gives it.
    """

    original: Trajectory
    result: Any = None
    fps: float | None = None
    units: dict[str, str] = field(default_factory=lambda: {"time": "s", "space": "px"})
    extra: dict[str, Any] = field(default_factory=dict)
    pressure: FloatArray | None = None
    auto_sigma_v: bool = False
    angle_scale: float | None = None
    bvh: Any = None
    angle: FloatArray | None = None
    name: str = "sprite"
    offset: float = 0.0
    look: Any = None
    deformation: Any = None
    chart_fps: float = CHART_FPS
    colour: str | None = None

    @property
    def rate(self) -> float:
        """The frame rate of the frame exports, frames per second."""
        return float(self.fps) if self.fps is not None else float(self.chart_fps)

    @property
    def end(self) -> float:
        """When the shown motion ends, in its own time (s): the result's end (a timing edit may
        lengthen the shot), else the original's."""
        end = getattr(self.result, "end", None)
        return float(end) if end is not None else self.original.end

    def frame_times(self) -> FloatArray:
        """Frame times (seconds) at `rate` from the motion's start: exactly 1/rate apart, the
        last the first at or after the end."""
        return frame_times(self.original.start, self.end, self.rate)

    def _require_result(self, what: str) -> Any:
        if self.result is None:
            raise HoldframeError(f"{what} export needs a retimed motion")
        return self.result

    @property
    def rigid(self) -> bool:
        """Whether the motion is a rigid body: poses (x, y, angle · L)."""
        return self.original.dim == 3 and (self.angle_scale is not None or self.angle is not None)

    def pose(self, at: FloatArray | None = None) -> Any:
        """The retimed sprite's rotation and deformation (`core.deform.Pose`) at its own frame
        times, or at its own times ``at`` (held outside them); None when it neither turns
        (beyond a rigid body's own angle, which `planar` gives) nor deforms. Values within
        `HOLD_TOLERANCE` of the frame before repeat it exactly, as `planar`'s poses do."""
        d = self.deformation
        if d is None or not (d.orient or d.deforms):
            return None
        from holdframe.core.deform import Pose

        times = self.frame_times() if at is None else np.asarray(at, dtype=np.float64)
        pose = d.at(times)
        lam = np.log(pose.sx)
        table = snap_holds(np.column_stack([pose.angle, pose.axis, lam]))
        return Pose(table[:, 0], table[:, 1], np.exp(table[:, 2]), np.exp(-table[:, 2]))

    def planar(
        self, which: str = "retimed", at: FloatArray | None = None
    ) -> tuple[FloatArray, FloatArray, FloatArray | None]:
        """Frame times (s, from 0), positions (F × 2, px) and angles (radians, clockwise on a
        y-down sheet; None unless a rigid body) of the ``"retimed"`` or ``"original"`` motion,
        at its own frame times or at its own times ``at`` (held at its first and last pose
        outside them: a track of a scene before it starts and after it ends).

        Consecutive frames within `HOLD_TOLERANCE` of each other are made exactly equal, so a
        hold is exactly still in every player.
        """
        dim = self.original.dim
        if dim != 2 and not self.rigid:
            other = ".json, .csv or .bvh" if self.bvh is not None else ".json or .csv"
            raise HoldframeError(
                f"this export needs a 2-D motion (x, y) or a rigid body; this one has {dim} "
                f"coordinates per pose (write {other} instead)"
            )
        times = self.frame_times() if at is None else np.asarray(at, dtype=np.float64)
        if which == "original":
            poses, source = self.original.at(times), times
        else:
            result = self._require_result("this")
            poses, source = np.asarray(result.at(times), dtype=np.float64), result.warp(times)
        columns = [poses[:, 0], poses[:, 1]]
        if self.rigid:
            if self.angle is not None and source is not None:
                # the body's own angle at the original time shown (exact whatever L is)
                columns.append(np.interp(source, self.original.t, self.angle))
            elif self.angle_scale:
                columns.append(poses[:, 2] / self.angle_scale)
            else:
                columns.append(np.zeros(len(times)))
        snapped = snap_holds(np.column_stack(columns))
        angles = snapped[:, 2] if self.rigid else None
        return times - times[0], snapped[:, :2], angles


@dataclass(frozen=True)
class SceneExport:
    """Several tracks for one file (each an `Export` with its name and its offset on the scene
    timeline), sampled on one frame grid: frame k at the scene's start + k / rate.

    Attributes:
        tracks: the tracks, bottom of the stack first.
        fps: frames per second asked for, or None (the chart rate, ``chart_fps``).
        document: the whole scene as a timed-path object (version 2), for the JSON writer.
        chart_fps: the scene's chart rate, frames per second.
    """

    tracks: tuple[Export, ...]
    fps: float | None = None
    document: dict[str, Any] | None = None
    chart_fps: float = CHART_FPS

    def __post_init__(self) -> None:
        object.__setattr__(self, "tracks", tuple(self.tracks))
        if not self.tracks:
            raise HoldframeError("there is no track to export (every track is hidden?)")

    @property
    def rate(self) -> float:
        return float(self.fps) if self.fps is not None else float(self.chart_fps)

    @property
    def start(self) -> float:
        """The scene's start, seconds: the earliest track start (offsets included)."""
        return min(e.original.start + e.offset for e in self.tracks)

    @property
    def end(self) -> float:
        """The scene's end, seconds: the latest track end (offsets included)."""
        return max(e.end + e.offset for e in self.tracks)

    def frame_times(self) -> FloatArray:
        """Scene frame times (s): exactly 1/rate apart from `start`, the last at or after
        `end`."""
        dim = max(e.original.dim for e in self.tracks) + 2
        return frame_times(self.start, self.end, self.rate, dim * len(self.tracks))

    @property
    def single(self) -> Export | None:
        """The one track's export, when there is one track."""
        return self.tracks[0] if len(self.tracks) == 1 else None


def as_scene(export: Export | SceneExport) -> SceneExport:
    """A scene export of ``export`` (one track, at its own frame rate) or ``export`` itself."""
    if isinstance(export, SceneExport):
        return export
    return SceneExport((export,), export.fps)


@dataclass(frozen=True)
class Layer:
    """One track of an export on the scene's frame grid (see `layers`).

    Attributes:
        export: the track's export.
        times: frame times from the scene's start, seconds.
        xy: the shown pose per frame (F × 2, sheet px), holds exact.
        angle: the rigid body's angle per frame (radians, clockwise), or None.
        pose: the sprite's rotation and squash and stretch per frame (`Export.pose`: the
            angle includes a rigid body's own), or None when its look neither turns nor
            deforms it.
    """

    export: Export
    times: FloatArray
    xy: FloatArray
    angle: FloatArray | None
    pose: Any = None

    @property
    def name(self) -> str:
        return self.export.name


def layers(export: Export | SceneExport, which: str = "retimed") -> list[Layer]:
    """Every track of ``export`` sampled at the scene's frames (each at the frame time less
    its offset, held before it starts and after it ends): what the frame exports write."""
    scene = as_scene(export)
    if len(scene.tracks) > 1:
        for track in scene.tracks:
            if track.original.dim != 2 and not track.rigid:
                raise HoldframeError(
                    "this export needs 2-D motions (x, y) or rigid bodies; track "
                    f"{track.name!r} has {track.original.dim} coordinates per pose (leave it "
                    'out: hide it, or "visible": false in the file; or write .json or .bvh)'
                )
    grid = scene.frame_times()
    out = []
    for track in scene.tracks:
        _, xy, angle = track.planar(which, grid - track.offset)
        pose = track.pose(grid - track.offset) if which == "retimed" else None
        out.append(Layer(track, grid - grid[0], xy, angle, pose))
    return out


def snap_holds(poses: FloatArray, tolerance: float = HOLD_TOLERANCE) -> FloatArray:
    """Copy of ``poses`` (F × D) where each frame within ``tolerance`` (every coordinate) of the
    frame before repeats it exactly."""
    out = np.array(poses, dtype=np.float64, copy=True)
    for k in range(1, len(out)):
        if np.all(np.abs(out[k] - out[k - 1]) <= tolerance):
            out[k] = out[k - 1]
    return out


def rigid_angle_scale(units: dict[str, str], extra: dict[str, Any], dim: int) -> float | None:
    """L (px per radian) of a rigid body's timed path (``units.pose == "rigid-2d"``, 3-D poses),
    from ``rigid_body.angle_scale``; None for any other motion. A bad value is a one-line
    `HoldframeError` naming the key."""
    if units.get("pose") != "rigid-2d" or dim != 3:
        return None
    rigid = extra.get("rigid_body", {})
    if not isinstance(rigid, dict):
        raise HoldframeError("rigid_body: must be an object")
    value = rigid.get("angle_scale", 30.0)
    if (
        isinstance(value, bool)
        or not isinstance(value, int | float)
        or not (math.isfinite(value) and value > 0)
    ):
        raise HoldframeError(
            f"rigid_body.angle_scale: must be a positive number (px), got {value!r:.40}"
        )
    return float(value)


def export_of(
    doc: Any,
    result: Any,
    fps: float | None = None,
    auto_sigma_v: bool = False,
) -> Export:
    """The `Export` of a timed path ``doc`` (`TimedPath`) and a retiming ``result``."""
    return Export(
        original=doc.original,
        result=result,
        fps=fps,
        units=dict(doc.units),
        extra=dict(doc.extra),
        pressure=doc.pressure,
        auto_sigma_v=auto_sigma_v,
        angle_scale=rigid_angle_scale(doc.units, doc.extra, doc.original.dim),
    )


Reader = Callable[[str, str], Any]
Writer = Callable[[Export, str], None]


@dataclass(frozen=True)
class Format:
    """One file format.

    Attributes:
        name: the ``--format`` name, e.g. ``"lottie"``.
        label: what the file dialog calls it, e.g. ``"Lottie animation"``.
        suffixes: file-name endings it is chosen by, lower case with the dot, the first the
            suggested one (``(".lottie.json",)``).
        write: ``write(export, path)`` writes the file atomically (``-`` is stdout), or None.
        read: ``read(text, source_name)`` returns a `TimedPath` or a `BVH`, or None.
        sniff: ``sniff(text)`` is True when stdin text is in this format (readers only).
        needs: what the writer needs, for the editor to offer it: ``"any"``, ``"planar"``
            (2-D or rigid body) or ``"mocap"``.
        scenes: whether ``write`` takes a `SceneExport` of several tracks (the built-in
            writers); a writer without it is given one track's `Export` (`Format.save`).
        keeps_times: whether, without a fixed frame rate, the file keeps the motion's own
            times (timed-path JSON; BVH its capture's rate): the editor's Export then leaves
            its fixed rate off by default.
        one_layout: whether every track of a scene must have the same pose columns (a table:
            CSV, the frame list), so a scene of a capture and a 2-D track is not offered it.
    """

    name: str
    label: str
    suffixes: tuple[str, ...]
    write: Writer | None = None
    read: Reader | None = None
    sniff: Callable[[str], bool] | None = None
    needs: str = "any"
    scenes: bool = False
    keeps_times: bool = False
    one_layout: bool = False

    def save(self, export: Export | SceneExport, path: str | Path) -> None:
        """Write ``export`` (one track, or several) with this format's writer: a writer of
        scenes gets them all; any other gets the one track, and a scene of several is a
        one-line `HoldframeError` naming them."""
        if self.write is None:
            raise HoldframeError(f"format {self.name!r} cannot be written")
        if self.scenes:
            self.write(as_scene(export), str(path))
            return
        scene = as_scene(export)
        if scene.single is None:
            names = ", ".join(e.name for e in scene.tracks)
            raise HoldframeError(
                f"{self.label} holds one track and this scene shows {len(scene.tracks)} "
                f"({names}); export one (holdframe retime --track NAME, or solo it)"
            )
        self.write(scene.single, str(path))

    @property
    def file_filter(self) -> str:
        """The Qt file-dialog filter, e.g. ``"Lottie animation (*.lottie.json)"``."""
        return f"{self.label} ({' '.join('*' + s for s in self.suffixes)})"

    def suggested_name(self, stem: str | Path) -> str:
        """``stem`` with this format's first suffix, e.g. ``motion-retimed.svg``."""
        return f"{stem}{self.suffixes[0]}"


#: The table, in the order the file dialogs list them.
FORMATS: dict[str, Format] = {}


def register(fmt: Format) -> Format:
    """Add (or replace) a format in the table; returns it."""
    FORMATS[fmt.name] = fmt
    return fmt


def unregister(name: str) -> None:
    """Remove a format from the table (tests adding a fake one clean up with this)."""
    FORMATS.pop(name, None)


def format_named(name: str) -> Format:
    """The format called ``name``; a `HoldframeError` listing the names otherwise."""
    key = name.strip().lower()
    if key in FORMATS:
        return FORMATS[key]
    names = ", ".join(FORMATS)
    raise HoldframeError(f"unknown format {name!r} (one of: {names})")


def format_for_path(path: str | Path, default: str | None = None) -> Format | None:
    """The format whose suffix ends ``path`` (longest suffix first), else ``default``'s."""
    name = str(path).lower()
    best: tuple[int, Format] | None = None
    for fmt in FORMATS.values():
        for suffix in fmt.suffixes:
            if name.endswith(suffix) and (best is None or len(suffix) > best[0]):
                best = (len(suffix), fmt)
    if best is not None:
        return best[1]
    return FORMATS.get(default) if default else None


def writer_for(path: str | Path, explicit: str | None = None, default: str = "json") -> Format:
    """The format to write ``path`` in: ``explicit`` (``--format``), else by suffix, else
    ``default`` (for standard output, ``-``, and a name without a suffix). Raises
    `HoldframeError` if that format cannot be written, or if the suffix names none: a typo such
    as ``x.svgg`` would otherwise write another format than the one meant."""
    refuse_folder_name(path)
    if not explicit and str(path) not in ("", "-") and format_for_path(path) is None:
        suffix = Path(str(path)).suffix
        if suffix:
            known = " ".join(s for f in FORMATS.values() if f.write for s in f.suffixes[:1])
            raise HoldframeError(
                f"{path}: no format is written as {suffix!r} (one of {known}, or --format NAME)"
            )
    fmt = format_named(explicit) if explicit else format_for_path(path, default)
    if fmt is None or fmt.write is None:
        raise HoldframeError(f"format {fmt.name if fmt else path!r} cannot be written")
    return fmt


def refuse_export(path: str | Path, explicit: str | None = None) -> None:
    """A `HoldframeError` for a file whose name says it is one of the exports Holdframe only
    writes (``x.svg``, ``x.lottie.json``, ``x.csv``…), before it is read: read as a timed
    path, such a file got "not valid JSON" or "format: missing"."""
    fmt = None if explicit or str(path) == "-" else format_for_path(path)
    if fmt is not None and fmt.read is None:
        raise HoldframeError(
            f"{path}: {_article(fmt.label)} {fmt.label} is an export Holdframe writes, not "
            "reads; give a timed-path .json (or a .bvh)"
        )


def _article(label: str) -> str:
    return "an" if label[:1].upper() in "AEIOU" or label.startswith(("MP4", "SVG")) else "a"


def reader_for(path: str | Path, text: str, explicit: str | None = None) -> Format:
    """The format to read ``path`` (text ``text``) as: ``explicit``, else by suffix, else by
    content (stdin or an unknown suffix), else timed-path JSON."""
    if explicit:
        fmt = format_named(explicit)
    else:
        fmt = None if str(path) == "-" else format_for_path(path)
        if fmt is None or fmt.read is None:
            fmt = next(
                (f for f in FORMATS.values() if f.read and f.sniff and f.sniff(text)),
                FORMATS["json"],
            )
    if fmt.read is None:
        raise HoldframeError(f"format {fmt.name!r} cannot be read")
    return fmt


def read(path: str | Path, explicit: str | None = None) -> Any:
    """Read a motion file (``-`` is stdin): a `TimedPath` or a `BVH`."""
    from holdframe.core.timed_path import read_text

    refuse_export(path, explicit)
    text = read_text(path)
    fmt = reader_for(path, text, explicit)
    return fmt.read(text, "stdin" if str(path) == "-" else str(path))


def write(export: Export | SceneExport, path: str | Path, explicit: str | None = None) -> Format:
    """Write ``export`` (one track, or a `SceneExport` of several) to ``path`` in
    ``explicit``'s format or the one its suffix names."""
    fmt = writer_for(path, explicit)
    fmt.save(export, path)
    return fmt


def writable(needs_ok: Callable[[str], bool] | None = None) -> list[Format]:
    """Formats that can be written (and, with ``needs_ok``, whose ``needs`` it accepts)."""
    return [f for f in FORMATS.values() if f.write and (needs_ok is None or needs_ok(f.needs))]


def file_filters(formats: list[Format], all_files: bool = True) -> str:
    """A Qt file-dialog filter string listing ``formats`` (then "All files")."""
    parts = [f.file_filter for f in formats]
    if all_files:
        parts.append("All files (*)")
    return ";;".join(parts)


def open_filter() -> str:
    """The File ▸ Open filter: every readable format together, then each on its own."""
    readable = [f for f in FORMATS.values() if f.read]
    patterns = " ".join("*" + s for f in readable for s in f.suffixes)
    return ";;".join([f"Motions ({patterns})", *(f.file_filter for f in readable), "All files (*)"])


from holdframe.io import formats as _formats  # noqa: E402  (fills the table)

_formats.register_all()
