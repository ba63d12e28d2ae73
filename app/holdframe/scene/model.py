"""A scene of tracks: several objects on one timeline. No Qt.

A `Track` is the unit of work: one object's motion (any kind: a sketch, keyframes, a rigid
body, a capture), the method that times it and every method's settings, the animator's timing
edits, where it starts on the scene's timeline and whether it is shown, locked or soloed. A
`Scene` holds tracks in their stacking order (the first is drawn first, under the others) and
the chart rate they are timed on.

Both are immutable: an edit makes a new scene (`Scene.with_track`, `dataclasses.replace`), so an
undo step is the scene before and the scene after, and a scene handed to another thread or
process never changes under it. Every value is checked by one validator here (`check_name`,
`check_offset`, `check_chart_fps`, `Track.__post_init__`), which the file reader, the command line,
the API and the editor all reach through these classes.
"""

from __future__ import annotations

import math
import re
import uuid
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Any

from holdframe.core.errors import HoldframeError
from holdframe.core.limits import MAX_TIME, MIN_CHART_FPS, SQUASH_MAX, SQUASH_MIN
from holdframe.core.methods import METHODS, filter_params, method
from holdframe.core.timing import MAX_CHART_RATE, TimingEdits
from holdframe.core.trajectory import CHART_FPS
from holdframe.motion import Motion

#: The method a new track is timed with.
ABF = "animation-bilateral"
#: Longest track name, characters.
MAX_NAME_CHARS = 200
#: Most tracks one scene may hold (each is a whole motion; the file budget bounds them too).
MAX_TRACKS = 1000
#: Slowest chart rate, frames per second (the one bound `core.timing.timing_from_json` reads).
MIN_CHART_RATE = MIN_CHART_FPS


def default_settings() -> dict[str, dict[str, Any]]:
    """Every method's default settings, by method name."""
    return {name: spec.defaults() for name, spec in METHODS.items()}


def check_name(value: object, where: str = "name") -> str:
    """A track name: a non-empty line of text of at most `MAX_NAME_CHARS` characters."""
    if not isinstance(value, str):
        raise HoldframeError(f"{where}: must be text, got {_short(value)}")
    text = value.strip()
    if not text:
        raise HoldframeError(f"{where}: must not be empty")
    if len(text) > MAX_NAME_CHARS:
        raise HoldframeError(f"{where}: is {len(text)} characters, at most {MAX_NAME_CHARS}")
    if any(ord(c) < 32 for c in text) or any(0xD800 <= ord(c) <= 0xDFFF for c in text):
        raise HoldframeError(f"{where}: must be one line of printable text")
    return text


def check_offset(value: object, where: str = "offset") -> float:
    """A start offset on the scene timeline, seconds: finite, within ±`MAX_TIME`."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise HoldframeError(f"{where}: must be a number of seconds, got {_short(value)}")
    if not (math.isfinite(value) and abs(value) <= MAX_TIME):
        raise HoldframeError(f"{where}: must be between {-MAX_TIME:g} and {MAX_TIME:g} s")
    return float(value)


def check_chart_fps(value: object, where: str = "chart_fps") -> float:
    """A chart rate, frames per second: `MIN_CHART_RATE` … `MAX_CHART_RATE`."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise HoldframeError(f"{where}: must be a number of frames per second")
    if not (math.isfinite(value) and MIN_CHART_RATE <= value <= MAX_CHART_RATE):
        raise HoldframeError(
            f"{where}: must be between {MIN_CHART_RATE:g} and {MAX_CHART_RATE:g} frames per "
            f"second, got {value:g}"
        )
    return float(value)


def check_colour(value: object, where: str = "colour") -> str:
    """A track's colour: ``"#rrggbb"`` (hexadecimal), returned in lower case."""
    if not (isinstance(value, str) and re.fullmatch(r"#[0-9a-fA-F]{6}", value)):
        raise HoldframeError(f'{where}: must be a colour "#rrggbb", got {_short(value)}')
    return value.lower()


def check_flag(value: object, where: str) -> bool:
    if not isinstance(value, bool):
        raise HoldframeError(f"{where}: must be true or false, got {_short(value)}")
    return value


def check_settings(values: object, where: str = "settings") -> dict[str, dict[str, Any]]:
    """Every method's settings (defaults filled in), each checked by its method's validator."""
    if not isinstance(values, dict):
        raise HoldframeError(f"{where}: must be an object of methods")
    out = default_settings()
    for name, settings in values.items():
        if name not in METHODS:
            raise HoldframeError(f"{where}: unknown method {_short(name)}")
        try:
            out[name] = method(name).validate(settings)
        except HoldframeError as exc:
            raise HoldframeError(f"{where}.{exc}") from None
    return out


#: How a take was made: drawn on the canvas, or acted out along the track's path.
TAKE_KINDS = ("record", "perform")
#: Capture speeds a take may be recorded at (a drag at ½× real time has speed 0.5).
CAPTURE_SPEEDS = (0.25, 0.5, 1.0, 2.0, 4.0)
#: Most takes one track keeps.
MAX_TAKES = 100
#: A sprite's size range, sheet px.
MIN_SPRITE_SIZE, MAX_SPRITE_SIZE = 2.0, 2000.0


@dataclass(frozen=True, eq=False)
class Take:
    """One recording or performance of a track: the motion it gave the track.

    Attributes:
        motion: the motion (of the track's kind) this take made.
        how: ``"record"`` (drawn) or ``"perform"`` (acted out along the path), `TAKE_KINDS`.
        when: when it was made, ISO 8601 local time ("" when unknown).
        speed: the capture speed it was made at (`CAPTURE_SPEEDS`): its timestamps were
            scaled by it, so the motion plays at 1×.
        timing: the timing edits the track had on this take when another was chosen (its
            motion then as the track had it too, path fixes and all): choosing it again
            brings both back.
    """

    motion: Motion
    how: str = "record"
    when: str = ""
    speed: float = 1.0
    timing: TimingEdits = field(default_factory=TimingEdits)

    def __post_init__(self) -> None:
        if not isinstance(self.motion, Motion):
            raise HoldframeError("take: its motion must be a Motion")
        if self.how not in TAKE_KINDS:
            raise HoldframeError(f"how: must be one of {list(TAKE_KINDS)}, got {_short(self.how)}")
        if not isinstance(self.when, str) or len(self.when) > 64:
            raise HoldframeError("when: must be a date and time (ISO 8601 text)")
        if not isinstance(self.timing, TimingEdits):
            raise HoldframeError("take: its timing must be TimingEdits")
        if isinstance(self.speed, bool) or self.speed not in CAPTURE_SPEEDS:
            raise HoldframeError(
                f"speed: must be one of {', '.join(f'{v:g}' for v in CAPTURE_SPEEDS)}, got "
                f"{_short(self.speed)}"
            )

    @property
    def duration(self) -> float:
        """Seconds."""
        return self.motion.trajectory.duration


@dataclass(frozen=True)
class Look:
    """How a track's object looks: its picture, and how it turns and deforms with its motion.

    Attributes:
        sprite: a PNG or SVG file drawn for the object, or None for the built-in disc.
        anchor: the point of the picture placed on the path, as fractions (0–1) of its width
            and height from its top left.
        size: the picture's larger side, sheet px.
        orient: whether its +x axis follows the direction of travel.
        squash: squash and stretch amount, 0 (none) to 1.
    """

    sprite: str | None = None
    anchor: tuple[float, float] = (0.5, 0.5)
    size: float = 24.0
    orient: bool = False
    squash: float = 0.0

    def __post_init__(self) -> None:
        if self.sprite is not None and (
            not isinstance(self.sprite, str) or not self.sprite or "\0" in self.sprite
        ):
            raise HoldframeError("look.sprite: must be an image's file name, or null")
        anchor = self.anchor
        if (
            not isinstance(anchor, tuple | list)
            or len(anchor) != 2
            or not all(_finite(v) and 0.0 <= v <= 1.0 for v in anchor)
        ):
            raise HoldframeError("look.anchor: must be two fractions from 0 to 1")
        object.__setattr__(self, "anchor", (float(anchor[0]), float(anchor[1])))
        if not (_finite(self.size) and MIN_SPRITE_SIZE <= self.size <= MAX_SPRITE_SIZE):
            raise HoldframeError(
                f"look.size: must be from {MIN_SPRITE_SIZE:g} to {MAX_SPRITE_SIZE:g} px"
            )
        check_flag(self.orient, "look.orient")
        if not (_finite(self.squash) and SQUASH_MIN <= self.squash <= SQUASH_MAX):
            raise HoldframeError(f"look.squash: must be from {SQUASH_MIN:g} to {SQUASH_MAX:g}")
        object.__setattr__(self, "size", float(self.size))
        object.__setattr__(self, "squash", float(self.squash))


def default_look(motion: Motion) -> Look:
    """A track's look unless it has its own: the built-in sprite, at a simulated body's size
    (``rigid_body.size``)."""
    size = motion.rigid.get("size") if motion.spec.turns else None
    if isinstance(size, int | float) and not isinstance(size, bool) and math.isfinite(size):
        return Look(size=float(min(max(size, MIN_SPRITE_SIZE), MAX_SPRITE_SIZE)))
    return Look()


def _finite(value: object) -> bool:
    return not isinstance(value, bool) and isinstance(value, int | float) and math.isfinite(value)


def new_track_id() -> str:
    """A fresh identity for a track (stable through edits, renames and reordering)."""
    return uuid.uuid4().hex[:12]


@dataclass(frozen=True, eq=False)
class Track:
    """One object's motion and how it is timed.

    Attributes:
        name: what the tracks panel, the exports' layers and the CLI call it.
        motion: the original motion and what it was made from (`holdframe.motion.Motion`).
        method: the name of the method that times it (`core.methods.METHODS`).
        settings: every method's settings by name (switching methods keeps each one's).
        timing: the animator's hold weights, inserted holds and pins (`core.timing`).
        offset: where the track starts on the scene timeline, seconds (its motion's own
            times are shifted by this much; negative starts it before the scene's zero).
        visible: whether it is drawn, played and exported.
        locked: whether the canvas may edit it.
        solo: whether it is soloed (while any track is, only soloed tracks are shown).
        colour: its colour on the canvas and the scene timeline, ``"#rrggbb"`` (None: the
            editor gives it one of its palette's, and saves it).
        units: the timed path's ``units`` (the kind's, and e.g. ``space: "cm"`` kept as given).
        takes: every recording and performance kept with the track (`Take`), oldest first.
        active_take: which of them ``motion`` is (an index into ``takes``), or None.
        look: the object's picture, orientation and squash and stretch (`Look`; default: the
            built-in sprite, at a simulated body's own size, `default_look`).
        extra: the track's keys that Holdframe does not read, kept through every save.
        id: identity within the editor (not meaningful across files).

    Tracks compare by identity (an edit makes a new one), never by their arrays.
    """

    name: str
    motion: Motion
    method: str = ABF
    settings: dict[str, dict[str, Any]] = field(default_factory=default_settings)
    timing: TimingEdits = field(default_factory=TimingEdits)
    offset: float = 0.0
    visible: bool = True
    locked: bool = False
    solo: bool = False
    colour: str | None = None
    units: dict[str, str] = field(default_factory=dict)
    takes: tuple[Take, ...] = ()
    active_take: int | None = None
    look: Look | None = None
    extra: dict[str, Any] = field(default_factory=dict)
    id: str = field(default_factory=new_track_id, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "name", check_name(self.name))
        object.__setattr__(self, "offset", check_offset(self.offset))
        method(self.method)
        for flag in ("visible", "locked", "solo"):
            check_flag(getattr(self, flag), flag)
        if self.colour is not None:
            object.__setattr__(self, "colour", check_colour(self.colour))
        if not isinstance(self.motion, Motion):
            raise HoldframeError("motion: must be a Motion")
        if not isinstance(self.timing, TimingEdits):
            raise HoldframeError("timing: must be TimingEdits")
        # (a script's `replace(track, settings=None)` failed later, deep in the pipeline)
        if not isinstance(self.settings, dict) or any(
            not isinstance(self.settings.get(name), dict) for name in METHODS
        ):
            object.__setattr__(self, "settings", check_settings(self.settings))
        object.__setattr__(self, "takes", tuple(self.takes))
        if len(self.takes) > MAX_TAKES:
            raise HoldframeError(f"takes: {len(self.takes)} takes, at most {MAX_TAKES}")
        if not all(isinstance(t, Take) for t in self.takes):
            raise HoldframeError("takes: must be Takes")
        if self.active_take is not None and not (
            isinstance(self.active_take, int)
            and not isinstance(self.active_take, bool)
            and 0 <= self.active_take < len(self.takes)
        ):
            raise HoldframeError(
                f"active_take: must be the index of one of its {len(self.takes)} takes"
            )
        if self.look is None:
            object.__setattr__(self, "look", default_look(self.motion))
        if not isinstance(self.look, Look):
            raise HoldframeError("look: must be a Look")
        if not isinstance(self.units, dict) or not all(
            isinstance(k, str) and isinstance(v, str) for k, v in self.units.items()
        ):
            raise HoldframeError("units: must be an object of unit names (text)")
        units = {**self.motion.spec.units, **(self.units or {})}
        # the kind decides the pose layout; the space unit is the file's own ("cm", "px"…)
        for key, value in self.motion.spec.units.items():
            if key != "space":
                units[key] = value
        object.__setattr__(self, "units", units)

    @property
    def kind(self) -> str:
        """The motion's kind name ('sketch', 'keyframes', 'rigid', 'mocap')."""
        return self.motion.kind

    @property
    def values(self) -> dict[str, Any]:
        """The settings of the track's own method."""
        return self.settings[self.method]

    @property
    def retimes(self) -> bool:
        """Whether its method is a pure retiming (the timing edits apply to it)."""
        return method(self.method).retimes

    @property
    def start(self) -> float:
        """Where its motion starts on the scene timeline, seconds."""
        return self.motion.trajectory.start + self.offset

    def with_settings(self, name: str, **changes: Any) -> Track:
        """This track with method ``name``'s settings changed (validated)."""
        settings = {k: dict(v) for k, v in self.settings.items()}
        settings[name] = method(name).validate({**self.settings[name], **changes})
        return replace(self, settings=settings)

    def filter_params(self):
        """The animation bilateral filter's settings (`core.bilateral.FilterParams`)."""
        return filter_params(self.settings[ABF])

    def kept_takes(self) -> tuple[Take, ...]:
        """The takes, the active one holding the track's motion and timing edits as they are
        now (a path pulled, a hold weighted since it was made), so that choosing it again
        after another brings them back."""
        i = self.active_take
        if i is None or not 0 <= i < len(self.takes):
            return self.takes
        now = replace(self.takes[i], motion=self.motion, timing=self.timing)
        return (*self.takes[:i], now, *self.takes[i + 1 :])

    def with_take(self, take: Take) -> Track:
        """This track with ``take`` kept (the oldest dropped past `MAX_TAKES`) and made the
        active one: its motion and timing edits become the take's (the edits of the take left,
        which name poses of its motion, stay with it: `kept_takes`). A track without takes
        first keeps the motion it had as its first take: a retake never loses it, and
        choosing that take again undoes the retake."""
        kept = self.kept_takes() or (Take(self.motion, "record", "", 1.0, self.timing),)
        takes = (*kept, take)[-MAX_TAKES:]
        return self.with_motion(
            take.motion, takes=takes, active_take=len(takes) - 1, timing=take.timing
        )

    def choosing_take(self, index: int) -> Track:
        """This track with take ``index`` active: its motion and timing edits the take's, as
        the track last had them on it (`kept_takes`)."""
        takes = self.kept_takes()
        take = takes[index]
        return self.with_motion(take.motion, takes=takes, active_take=index, timing=take.timing)

    def with_motion(self, motion: Motion, **changes: Any) -> Track:
        """This track with ``motion`` (and ``changes`` of other fields). Its units stay when
        the motion is of the same kind; a motion of another kind (a stroke recorded over a
        capture) brings its kind's units (a capture's "bvh" space is not a stroke's px)."""
        if motion.kind != self.motion.kind:
            changes.setdefault("units", motion.spec.units)
        return replace(self, motion=motion, **changes)

    def copy(self, name: str | None = None) -> Track:
        """A copy with a new identity (a duplicate), optionally renamed."""
        return replace(self, name=name or self.name, id=new_track_id())


@dataclass(frozen=True)
class Scene:
    """Tracks on one timeline, in stacking order (the first drawn first), timed at one chart
    rate.

    Attributes:
        tracks: the tracks.
        chart_fps: frames per second of the timing chart: ticks, onion skin, frame stepping,
            hold lengths and the exports' default rate.
        background: the reference image traced over, or None: ``{"path": str, "opacity":
            0–1}`` (and where it sits: ``"x"``, ``"y"``, ``"scale"`` in sheet px).
        extra: top-level keys Holdframe does not read, kept through every save.
    """

    tracks: tuple[Track, ...] = ()
    chart_fps: float = CHART_FPS
    background: dict[str, Any] | None = None
    extra: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "tracks", tuple(self.tracks))
        for i, track in enumerate(self.tracks):
            if not isinstance(track, Track):
                raise HoldframeError(f"tracks[{i}]: must be a Track, got {type(track).__name__}")
        object.__setattr__(self, "chart_fps", check_chart_fps(self.chart_fps))
        if len(self.tracks) > MAX_TRACKS:
            raise HoldframeError(f"tracks: {len(self.tracks)} tracks, at most {MAX_TRACKS}")
        ids = [t.id for t in self.tracks]
        if len(set(ids)) != len(ids):
            raise HoldframeError("tracks: two tracks share one identity")
        if self.background is not None:
            object.__setattr__(self, "background", check_background(self.background))

    def __len__(self) -> int:
        return len(self.tracks)

    def index(self, track_id: str) -> int:
        """The position of the track with ``track_id``; `HoldframeError` if there is none."""
        for i, t in enumerate(self.tracks):
            if t.id == track_id:
                return i
        raise HoldframeError(f"no track with id {track_id!r}")

    def track(self, track_id: str) -> Track:
        return self.tracks[self.index(track_id)]

    def named(self, name: str) -> Track:
        """The track called ``name`` (a name two tracks share names neither: an error)."""
        found = [t for t in self.tracks if t.name == name]
        if not found:
            raise HoldframeError(f"no track named {name!r}")
        if len(found) > 1:
            where = ", ".join(f"tracks[{self.index(t.id)}]" for t in found)
            raise HoldframeError(
                f"{len(found)} tracks are named {name!r} ({where}): rename one to pick it"
            )
        return found[0]

    def with_track(self, track: Track) -> Scene:
        """This scene with the track of ``track.id`` replaced by ``track``."""
        i = self.index(track.id)
        return replace(self, tracks=(*self.tracks[:i], track, *self.tracks[i + 1 :]))

    def adding(self, track: Track, at: int | None = None) -> Scene:
        """This scene with ``track`` inserted at ``at`` (default: on top, last)."""
        at = len(self.tracks) if at is None else max(0, min(at, len(self.tracks)))
        return replace(self, tracks=(*self.tracks[:at], track, *self.tracks[at:]))

    def removing(self, track_id: str) -> Scene:
        i = self.index(track_id)
        return replace(self, tracks=(*self.tracks[:i], *self.tracks[i + 1 :]))

    def moving(self, track_id: str, to: int) -> Scene:
        """This scene with the track moved to position ``to`` (clamped)."""
        i = self.index(track_id)
        rest = [*self.tracks[:i], *self.tracks[i + 1 :]]
        to = max(0, min(to, len(rest)))
        return replace(self, tracks=(*rest[:to], self.tracks[i], *rest[to:]))

    def shown(self) -> tuple[Track, ...]:
        """The tracks drawn, played and exported: the visible ones, and while any visible track
        is soloed, only the soloed ones."""
        visible = [t for t in self.tracks if t.visible]
        solo = [t for t in visible if t.solo]
        return tuple(solo or visible)

    def not_shown(self, kind: str) -> list[tuple[Track, str]]:
        """The tracks of motion ``kind`` that are not `shown`, each with why: "hidden", or
        "not soloed" (another track is)."""
        shown = self.shown()
        return [
            (t, "hidden" if not t.visible else "not soloed")
            for t in self.tracks
            if t.kind == kind and t not in shown
        ]

    def unique_name(self, base: str, renaming: str | None = None) -> str:
        """``base``, or ``base 2``, ``base 3`` … whichever no track has yet (but the one of id
        ``renaming``, which is to take it). A taken ``ball 2`` numbers on: ``ball 3``."""
        return free_name(base, {t.name for t in self.tracks if t.id != renaming})

    def time_range(self) -> tuple[float, float]:
        """Start and end of the scene timeline (s): from the earliest track start to the latest
        end of a motion (offsets included), or (0, 0) without tracks."""
        if not self.tracks:
            return 0.0, 0.0
        starts = [t.start for t in self.tracks]
        ends = [t.motion.trajectory.end + t.offset for t in self.tracks]
        return min(starts), max(ends)


def names_apart(
    tracks: Sequence[Track],
) -> tuple[tuple[Track, ...], tuple[tuple[int, str, str], ...]]:
    """``tracks`` with each name that an earlier track has numbered (``ball 2``, skipping
    every name they have), and the (index, old name, new name) of each renamed: each name
    then picks one track (``--track``, a table's track column, a layer)."""
    out: list[Track] = []
    renamed = []
    taken = {t.name for t in tracks}
    seen: set[str] = set()
    for i, track in enumerate(tracks):
        if track.name in seen:
            name = free_name(track.name, taken)
            taken.add(name)
            renamed.append((i, track.name, name))
            track = replace(track, name=name)
        seen.add(track.name)
        out.append(track)
    return tuple(out), tuple(renamed)


def free_name(base: str, names: set[str]) -> str:
    """``base``, or ``base 2``, ``base 3`` … whichever ``names`` does not hold (a taken
    ``ball 2`` numbers on: ``ball 3``), at most `MAX_NAME_CHARS` long."""
    if base not in names:
        return base
    numbered = re.fullmatch(r"(.*\S) \d+", base)
    base = numbered.group(1) if numbered else base
    n = 2
    while (name := f"{base[: MAX_NAME_CHARS - len(str(n)) - 1]} {n}") in names:
        n += 1
    return name


def check_background(value: object) -> dict[str, Any]:
    """A background (reference image): ``path`` (text), ``opacity`` 0–1, and optionally where
    it sits, ``x``/``y`` (sheet px) and ``scale`` (sheet px per image pixel, > 0)."""
    if not isinstance(value, dict):
        raise HoldframeError("background: must be an object with 'path'")
    path = value.get("path")
    if not isinstance(path, str) or not path or "\0" in path:
        raise HoldframeError("background.path: must be the image's file name")
    out: dict[str, Any] = {"path": path}
    opacity = value.get("opacity", 0.5)
    if isinstance(opacity, bool) or not isinstance(opacity, int | float):
        raise HoldframeError("background.opacity: must be a number from 0 to 1")
    if not (math.isfinite(opacity) and 0.0 <= opacity <= 1.0):
        raise HoldframeError(f"background.opacity: must be from 0 to 1, got {opacity:g}")
    out["opacity"] = float(opacity)
    for key, default in (("x", 0.0), ("y", 0.0), ("scale", 1.0)):
        v = value.get(key, default)
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
            raise HoldframeError(f"background.{key}: must be a finite number")
        if abs(v) > 1e9 or (key == "scale" and v <= 0):
            raise HoldframeError(f"background.{key}: is out of range")
        out[key] = float(v)
    return out


def _short(value: object) -> str:
    text = repr(value).replace("\n", " ")
    return text if len(text) <= 40 else text[:37] + "…"
