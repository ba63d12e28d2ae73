"""The timed-path file, version 2: a scene of tracks. Older versions are upgraded on reading.

    {"format": "holdframe.timed-path", "version": 2, "chart_fps": 24,
     "tracks": [{"name": "ball", "offset": 0.0, "visible": true, "locked": false, "solo": false,
                 "units": {...}, "original": {...}, "retimed": {...}, "filter": {...},
                 "timing": {...}, "keyframes" | "rigid_body" | "mocap": {...},
                 "holdframe_editor": {...}}, ...],
     "background": {"path": "ref.png", "opacity": 0.5}}

Each track holds exactly the keys of a version-1 file (but ``format`` and ``version``), so one
reader serves both: a version-1 file is upgraded to a one-track version-2 object by
`upgrade_1_to_2` (registered in `UPGRADES`, as OpenTimelineIO registers its schema upgrades), and
every track is then read by the version-1 reader (`core.timed_path.timed_path_from_json`) and
decoded by its kind (`holdframe.motion`). Errors name the field: ``tracks[2].original.t[3]: …``
(a version-1 file's errors name its own fields, without the ``tracks[0].``).

A version-1 reader (Holdframe before scenes) refuses a version-2 file with "file is version 2,
newer than this Holdframe reads"; `scene_json` of a one-track scene with `version=1` writes a
file it reads.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from holdframe.core.errors import HoldframeError
from holdframe.core.methods import METHODS, MethodResult, method
from holdframe.core.timed_path import (
    FORMAT_NAME,
    TRACK_KEYS,
    TimedPath,
    same_lists_read_once,
    timed_path_from_json,
    timed_path_json,
    whole_version,
)
from holdframe.core.timing import TIMING_KEY, TimingEdits, timing_from_json, timing_json
from holdframe.core.trajectory import CHART_FPS
from holdframe.motion import Motion, kind_extra, motion_from_timed_path
from holdframe.scene.model import (
    ABF,
    Look,
    Scene,
    Take,
    Track,
    check_chart_fps,
    check_colour,
    check_flag,
    check_name,
    check_offset,
    default_look,
    default_settings,
    names_apart,
)
from holdframe.scene.pipeline import EDITOR_KEY, track_json
from holdframe.sources.bvh import BVH

#: The version this Holdframe writes.
SCENE_VERSION = 2
#: A track's keys for its takes and its look (read by `track_from_timed_path`).
TAKES_KEY, ACTIVE_TAKE_KEY, LOOK_KEY = "takes", "active_take", "look"
#: Top-level keys of a version-2 file that are not kept as unknown extras.
SCENE_KEYS = ("format", "version", "chart_fps", "tracks", "background")

#: version → the function that upgrades a parsed file of that version to the next one.
UPGRADES: dict[int, Callable[[dict[str, Any], str], dict[str, Any]]] = {}


def upgrade_function_for(version: int):
    """Register the upgrade of a parsed file from ``version`` to ``version + 1``."""

    def register(fn: Callable[[dict[str, Any], str], dict[str, Any]]):
        UPGRADES[version] = fn
        return fn

    return register


@upgrade_function_for(1)
def upgrade_1_to_2(data: dict[str, Any], source: str = "") -> dict[str, Any]:
    """A version-1 file as a version-2 object of one track, named after the file (``source``)
    or its kind. The track keeps every key of the file; the chart rate moves to the scene."""
    track = {k: v for k, v in data.items() if k not in ("format", "version")}
    timing = data.get(TIMING_KEY)
    chart = timing.get("chart_fps", CHART_FPS) if isinstance(timing, dict) else CHART_FPS
    return {
        "format": FORMAT_NAME,
        "version": 2,
        "chart_fps": chart,
        "tracks": [{"name": _default_name(data, source), **track}],
        "_upgraded_from": 1,
    }


def _default_name(data: dict[str, Any], source: str) -> str:
    stem = Path(source).stem if source and source not in ("-", "stdin") else ""
    if stem.endswith(".lottie"):
        stem = stem[: -len(".lottie")]
    if stem:
        try:
            return check_name(stem)
        except HoldframeError:
            pass
    for key, label in (("mocap", "capture"), ("rigid_body", "body"), ("keyframes", "keys")):
        if key in data:
            return label
    return "stroke"


@dataclass(frozen=True)
class SceneFile:
    """A scene read from a file, and what the file was.

    Attributes:
        scene: the scene.
        version: the file's version before any upgrade (1 or 2); 0 for a BVH capture.
        capture: the parsed BVH when the file was one.
        renamed: the tracks read under another name than the file gives, as (index, the
            file's name, the name read): a name an earlier track has gets a number.
    """

    scene: Scene
    version: int
    capture: BVH | None = None
    renamed: tuple[tuple[int, str, str], ...] = ()

    def renamed_note(self) -> str | None:
        """What `renamed` says in one line, or None."""
        if not self.renamed:
            return None
        said = "; ".join(f"tracks[{i}] {old!r} reads as {new!r}" for i, old, new in self.renamed)
        return f"tracks share a name: {said}"


def scene_from_json(data: Any, source: str = "") -> SceneFile:
    """Validate a parsed timed-path file of any version and build its scene.

    Raises `HoldframeError` naming the field at fault (``tracks[1].filter.sigma_s: …``).
    """
    if not isinstance(data, dict):
        raise HoldframeError("top level: must be a JSON object")
    if data.get("format") != FORMAT_NAME or "version" not in data:
        timed_path_from_json(data)  # its message names what is missing or wrong
    version = whole_version(data["version"])
    if isinstance(version, bool) or not isinstance(version, int):
        raise HoldframeError(f"version: must be a whole number, got {str(version)[:40]!r}")
    if version > SCENE_VERSION:
        raise HoldframeError(
            f"version: file is version {version}, newer than this Holdframe reads "
            f"(up to {SCENE_VERSION}); update Holdframe"
        )
    if version < 1:
        raise HoldframeError(f"version: must be 1 or more, got {version}")
    read_as = version
    with same_lists_read_once():  # the upgraded file's lists are the same lists
        if version == 1:
            timed_path_from_json(data)  # the whole file checked as the version it is, first
        while version < SCENE_VERSION:
            data = UPGRADES[version](data, source)
            version += 1
        scene, renamed = _scene_v2(data, upgraded=read_as < 2)
        return SceneFile(scene, read_as, renamed=renamed)


def _scene_v2(
    data: dict[str, Any], upgraded: bool
) -> tuple[Scene, tuple[tuple[int, str, str], ...]]:
    where = "timing.chart_fps" if upgraded else "chart_fps"
    chart = check_chart_fps(data.get("chart_fps", CHART_FPS), where)
    tracks = data.get("tracks")
    if not isinstance(tracks, list):
        raise HoldframeError("tracks: must be a list of tracks")
    if not tracks:
        raise HoldframeError("tracks: a scene file holds at least one track")
    read = [
        track_from_json(obj, "" if upgraded else f"tracks[{i}].") for i, obj in enumerate(tracks)
    ]
    # a name an earlier track has gets a number, as the editor gives it, one no track of the
    # file has (a track named "ball 2" keeps its name): each name picks one track
    # (`--track`, a table's track column, a layer)
    out, renamed = names_apart(read)
    background = data.get("background")
    extra = {k: v for k, v in data.items() if k not in SCENE_KEYS and not k.startswith("_")}
    try:
        return Scene(tuple(out), chart, background, extra), tuple(renamed)
    except HoldframeError as exc:
        raise HoldframeError(str(exc)) from None


def track_from_json(obj: Any, where: str = "") -> Track:
    """Read one track (the version-1 keys plus name, offset, visible, locked, solo, colour)."""
    if not isinstance(obj, dict):
        raise HoldframeError(f"{where.rstrip('.') or 'track'}: must be an object")
    fields = {}
    try:
        fields["name"] = check_name(obj.get("name", "track"), f"{where}name")
        fields["offset"] = check_offset(obj.get("offset", 0.0), f"{where}offset")
        for flag, default in (("visible", True), ("locked", False), ("solo", False)):
            fields[flag] = check_flag(obj.get(flag, default), f"{where}{flag}")
        if obj.get("colour") is not None:
            fields["colour"] = check_colour(obj["colour"], f"{where}colour")  # (named here)
        v1 = {
            "format": FORMAT_NAME,
            "version": 1,
            **{k: v for k, v in obj.items() if k not in TRACK_KEYS},
        }
        doc = timed_path_from_json(v1)
        return track_from_timed_path(doc, **fields)
    except HoldframeError as exc:
        message = str(exc)
        if where and not message.startswith(where):
            message = where + message
        raise HoldframeError(message) from None


def track_from_timed_path(doc: TimedPath, name: str = "track", **fields: Any) -> Track:
    """A track from a version-1 timed path: its motion decoded by kind, its method and every
    method's settings (``filter`` and the editor's key), its timing edits."""
    motion = motion_from_timed_path(doc)
    settings, chosen = settings_from_timed_path(doc)
    edits, _chart = timing_from_json(doc.extra.get(TIMING_KEY))  # the scene holds the rate
    takes = takes_from_json(doc.extra.get(TAKES_KEY))
    active = doc.extra.get(ACTIVE_TAKE_KEY)
    if active is not None and (
        isinstance(active, bool) or not isinstance(active, int) or not 0 <= active < len(takes)
    ):
        raise HoldframeError(
            f"{ACTIVE_TAKE_KEY}: must be the index of one of its {len(takes)} takes"
        )
    look = look_from_json(doc.extra[LOOK_KEY]) if LOOK_KEY in doc.extra else None
    own = motion.spec.extra_key
    read = {TIMING_KEY, EDITOR_KEY, TAKES_KEY, ACTIVE_TAKE_KEY, LOOK_KEY, *((own,) if own else ())}
    extra = {k: v for k, v in doc.extra.items() if k not in read}
    return Track(
        name=name,
        motion=motion,
        method=chosen,
        settings=settings,
        timing=edits,
        units=dict(doc.units),
        takes=takes,
        active_take=active,
        look=look,
        extra=extra,
        **fields,
    )


def takes_from_json(value: Any) -> tuple[Take, ...]:
    """A track's ``takes``: each ``{"how", "when", "speed", "units", "original", kind key}``."""
    if value is None:
        return ()
    if not isinstance(value, list):
        raise HoldframeError(f"{TAKES_KEY}: must be a list of takes")
    out = []
    for i, obj in enumerate(value):
        where = f"{TAKES_KEY}[{i}]"
        if not isinstance(obj, dict):
            raise HoldframeError(f"{where}: must be an object")
        try:
            body = {k: v for k, v in obj.items() if k not in ("how", "when", "speed")}
            doc = timed_path_from_json({"format": FORMAT_NAME, "version": 1, **body})
            edits, _rate = timing_from_json(obj.get(TIMING_KEY))
            out.append(
                Take(
                    motion_from_timed_path(doc),
                    obj.get("how", "record"),
                    obj.get("when", ""),
                    obj.get("speed", 1.0),
                    edits,
                )
            )
        except HoldframeError as exc:
            raise HoldframeError(f"{where}.{exc}") from None
    return tuple(out)


def take_json(take: Take, arrays: bool = False) -> dict[str, Any]:
    """A take as the track's file holds it (its motion as a version-1 object's keys)."""
    motion = take.motion
    body = timed_path_json(
        motion.trajectory,
        units=motion.spec.units,
        extra=kind_extra(motion),
        pressure=motion.pressure,
        arrays=arrays,
    )
    body.pop("format")
    body.pop("version")
    if take.timing != TimingEdits():  # (its edits, once another take was chosen)
        body[TIMING_KEY] = timing_json(take.timing, CHART_FPS)
    return {"how": take.how, "when": take.when, "speed": take.speed, **body}


def look_from_json(value: Any) -> Look:
    """A track's ``look``: ``{"sprite", "anchor", "size", "orient", "squash"}`` (all optional)."""
    if value is None:
        return Look()
    if not isinstance(value, dict):
        raise HoldframeError(f"{LOOK_KEY}: must be an object")
    known = {"sprite", "anchor", "size", "orient", "squash"}
    fields = {k: v for k, v in value.items() if k in known}
    if "anchor" in fields and isinstance(fields["anchor"], list):
        fields["anchor"] = tuple(fields["anchor"])
    return Look(**fields)


def look_json(look: Look) -> dict[str, Any]:
    return {
        "sprite": look.sprite,
        "anchor": list(look.anchor),
        "size": look.size,
        "orient": look.orient,
        "squash": look.squash,
    }


def settings_from_timed_path(doc: TimedPath) -> tuple[dict[str, dict[str, Any]], str]:
    """Every method's settings and the track's method, from ``filter`` and the editor's key.

    The editor's key holds the other methods' settings; ``filter`` the settings of the method
    whose result ``retimed`` holds (for the animation bilateral filter, read by the timed-path
    reader). A method of a later version is ignored, like an unknown key.
    """
    settings = default_settings()
    chosen = ABF
    editor = doc.extra.get(EDITOR_KEY)
    if editor is not None:
        if not isinstance(editor, dict):
            raise HoldframeError(f"{EDITOR_KEY}: must be an object")
        stored = editor.get("settings", {})
        if stored is None:
            stored = {}
        if not isinstance(stored, dict):
            raise HoldframeError(f"{EDITOR_KEY}.settings: must be an object of methods")
        for name, values in stored.items():
            if name not in METHODS:
                continue
            if name == ABF and isinstance(values, dict) and "ease" not in values:
                values = {**values, "ease": 0.0}  # saved before the ease existed
            try:
                settings[name] = method(name).validate(values)
            except HoldframeError as exc:
                raise HoldframeError(f"{EDITOR_KEY}.settings.{exc}") from None
        picked = editor.get("method", ABF)
        if picked is not None and not isinstance(picked, str):
            raise HoldframeError(
                f"{EDITOR_KEY}.method: must be a method name (text), got {type(picked).__name__}"
            )
        if picked is not None and picked not in METHODS:
            raise HoldframeError(
                f"{EDITOR_KEY}.method: unknown method {str(picked)[:40]!r}; "
                f"choose from {', '.join(METHODS)}"
            )
        chosen = picked or ABF
    elif doc.other_filter is not None:  # a file another method made, without the editor's key
        name = doc.other_filter["method"]
        values = {k: v for k, v in doc.other_filter.items() if k != "method"}
        try:
            settings[name] = method(name).validate(values)
        except HoldframeError as exc:
            raise HoldframeError(f"filter.{exc}") from None
        chosen = name
    if doc.filter is not None:
        f = doc.filter
        settings[ABF] = method(ABF).validate(
            {
                "sigma_s": f.sigma_s,
                "sigma_v": f.sigma_v,
                "passes": f.passes,
                "strength": f.strength,
                "ease": f.ease,
                "exaggeration": f.exaggeration,
                "accent": f.accent,
                "ends": f.ends,
            }
        )
    return settings, chosen


def track_of_capture(bvh: BVH, name: str) -> Track:
    """A motion capture as a track with default settings."""
    return Track(name=name, motion=Motion.from_bvh(bvh))


def scene_json(
    scene: Scene,
    results: dict[str, MethodResult | None] | None = None,
    *,
    fps: float | None = None,
    version: int = SCENE_VERSION,
    arrays: bool = False,
) -> dict[str, Any]:
    """A scene as a timed-path object; ``results[track.id]`` is each track's result (its
    ``retimed``), absent or None for none.

    ``version=1`` writes a one-track scene as a version-1 file (refused for more tracks, or
    for a track whose offset, visibility or lock a version-1 file cannot hold).
    """
    results = results or {}
    if version == 1:
        if len(scene.tracks) != 1:
            raise HoldframeError(
                f"a version-1 file holds one track; this scene has {len(scene.tracks)}"
            )
        track = scene.tracks[0]
        data = track_json(track, results.get(track.id), fps, scene.chart_fps, arrays)
        data.update(track_keys(track, arrays))
        if track.colour is not None:
            data["colour"] = track.colour
        for key, value in scene.extra.items():
            data.setdefault(key, value)
        return data
    tracks = []
    for track in scene.tracks:
        body = track_json(track, results.get(track.id), fps, scene.chart_fps, arrays)
        body.pop("format")
        body.pop("version")
        body.update(track_keys(track, arrays))
        head = {
            "name": track.name,
            "offset": track.offset,
            "visible": track.visible,
            "locked": track.locked,
            "solo": track.solo,
        }
        if track.colour is not None:
            head["colour"] = track.colour
        tracks.append({**head, **body})
    data: dict[str, Any] = {
        "format": FORMAT_NAME,
        "version": SCENE_VERSION,
        "chart_fps": scene.chart_fps,
        "tracks": tracks,
    }
    if scene.background is not None:
        data["background"] = dict(scene.background)
    for key, value in scene.extra.items():
        data.setdefault(key, value)
    return data


def track_keys(track: Track, arrays: bool = False) -> dict[str, Any]:
    """A track's takes and look, as its file holds them (absent while they are defaults)."""
    out: dict[str, Any] = {}
    if track.takes:
        out[TAKES_KEY] = [take_json(t, arrays) for t in track.takes]
        out[ACTIVE_TAKE_KEY] = track.active_take
    if track.look != default_look(track.motion):
        out[LOOK_KEY] = look_json(track.look)
    return out


def read_scene(path: str | Path, explicit: str | None = None) -> SceneFile:
    """Read a scene from a timed-path file of any version or a BVH capture (``-``: stdin, by
    content), through the format table (`holdframe.io`)."""
    from holdframe import io
    from holdframe.core.timed_path import parse_json_text, read_text

    io.refuse_export(path, explicit)
    text = read_text(path)
    fmt = io.reader_for(path, text, explicit)
    source = "stdin" if str(path) == "-" else str(path)
    if fmt.name == "json":
        data = parse_json_text(text, source)
        try:
            return scene_from_json(data, source)
        except HoldframeError as exc:  # (a field's error: which file's, as every other says)
            name = Path(source).name if source != "stdin" else source
            if name in str(exc):
                raise
            raise HoldframeError(f"{name}: {exc}") from None
    data = fmt.read(text, source)
    if isinstance(data, BVH):
        stem = Path(source).stem if source != "stdin" else "capture"
        return SceneFile(Scene((track_of_capture(data, _safe_name(stem, "capture")),)), 0, data)
    if isinstance(data, TimedPath):
        track = track_from_timed_path(data, name=_default_name({}, source))
        return SceneFile(Scene((track,)), 1)
    raise HoldframeError(f"{source}: {fmt.label} is not a motion Holdframe can open")


def _safe_name(text: str, fallback: str) -> str:
    try:
        return check_name(text)
    except HoldframeError:
        return fallback
