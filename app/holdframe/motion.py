"""What a motion is: the original trajectory, what it was made from, and its kind.

A `Motion` is the editor's original motion (a drawn sketch, in-betweened keyframes, a simulated
rigid body or a motion capture). Everything that differs between those kinds lives in one
`MotionKind` object per kind, in the registry `KINDS`: its label, the timed path's ``units``, the
extra top-level key it is saved under and how that key is encoded and decoded, which pose
columns the plots show, how the canvas draws it and which exports fit it. A new kind is one
`MotionKind` passed to `register_kind` (plus its tests).

`motion_from_timed_path` decodes a timed path into a motion; a bad value in any extra key is a
one-line `HoldframeError` naming the key.

No Qt here: the editor imports this module, never the other way round.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from holdframe.core.errors import HoldframeError
from holdframe.core.timed_path import TimedPath
from holdframe.core.trajectory import FloatArray, Trajectory
from holdframe.sources.bvh import BVH, bvh_text, bvh_trajectory, parse_bvh
from holdframe.sources.keyframes import (
    DEFAULT_SPACING,
    MIN_SPACING,
    check_keys,
    check_timing,
    default_times,
    keyframe_trajectory,
)


@dataclass(frozen=True)
class Motion:
    """An original motion and what it was made from.

    Attributes:
        trajectory: the motion the methods work on.
        kind: the name of its `MotionKind` in `KINDS`: 'sketch' (drawn), 'keyframes',
            'rigid' (physics) or 'mocap'.
        pressure: pen pressure per sample (sketches drawn with a tablet).
        keys, spacing: the keyframes (K × 2, sheet px) and the seconds between new keys.
        key_times, key_holds: each key's time and how long it is held (s), for keyframes.
        rigid: for a simulated body, {'scene', 'params', 'angle_scale', 'angle' (radians)}.
        bvh: for motion capture, the parsed capture.
        data: what a kind without fields of its own here was made from (its decoded extra key;
            see `MotionKind`), so that a new kind needs nothing but its `MotionKind`.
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
    data: dict[str, Any] = field(default_factory=dict)

    @property
    def spec(self) -> MotionKind:
        """This motion's kind (`KINDS[kind]`)."""
        return kind_named(self.kind)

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

        A time is clamped between its neighbours (and their holds). A hold pushes every later
        key by what it adds (a shorter one pulls them back by what it takes), so the moves after
        it keep their timing and the curve through the held key its shape; the shot grows with
        the hold. Raises `HoldframeError` for a timing the keys cannot have (longer than
        `MAX_SPACING` per key).
        """
        times, holds = self.key_times.copy(), self.key_holds.copy()
        if hold is not None:
            new_hold = max(0.0, float(hold))
            if index + 1 < len(times):  # the later keys move with the hold's end
                times[index + 1 :] += new_hold - holds[index]
            holds[index] = new_hold
        if time is not None and index > 0:
            lo = times[index - 1] + holds[index - 1] + MIN_SPACING
            hi = times[index + 1] - holds[index] - MIN_SPACING if index + 1 < len(times) else None
            times[index] = max(float(time), lo) if hi is None else min(max(float(time), lo), hi)
        motion = Motion.from_keys(self.keys, self.spacing, times, holds)
        assert motion is not None
        return motion

    @staticmethod
    def from_rigid(angle: FloatArray, xy: FloatArray, t: FloatArray, info: dict) -> Motion:
        """A simulated body's motion: positions ``xy`` (N × 2, px) and ``angle`` (radians) at
        ``t`` (s); poses are (x, y, angle · L) with L = ``info["angle_scale"]`` px."""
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
        """A motion capture's motion (its pose vector: every channel, root position last)."""
        return Motion(bvh_trajectory(bvh), "mocap", bvh=bvh)


# -- kinds -------------------------------------------------------------------------------------

#: (axis label, pose column) pairs: what the plots show of a motion.
PlotColumns = list[tuple[str, int]]


def _xy_columns(traj: Trajectory, space: str) -> PlotColumns:
    if traj.dim == 1:
        return [("value", 0)]
    return [(f"x ({space})", 0), (f"y ({space})", 1)]


@dataclass(frozen=True)
class MotionKind:
    """One kind of motion: everything the document, the views and the exports ask of it.

    Attributes:
        name: the `Motion.kind` string, e.g. ``"rigid"``.
        label: what the editor calls it, e.g. ``"rigid body"``.
        unit_values: the timed path's ``units`` object (``time``, ``space``, ``pose``).
        pose_layout: how a pose vector is laid out: ``"xy"`` (x, y px), ``"xy-angle"`` (x, y,
            angle · L px) or ``"bvh-joints"`` (every capture channel, root position last).
        extra_key: the timed path's extra top-level key holding what the motion was made from
            (``"keyframes"``, ``"rigid_body"``, ``"mocap"``), or None.
        encode: ``encode(motion)`` is the JSON value of ``extra_key``.
        decode: ``decode(doc, value)`` is the motion of a timed path whose ``extra_key`` holds
            ``value`` (not None), or None if it is not this kind after all; a bad value raises
            a one-line `HoldframeError` naming the key.
        priority: kinds with an extra key are tried lowest first when a file has several.
        draws_skeleton: whether the canvas draws it as a stick figure (else as a path on the
            sheet with a sprite, when its poses have two coordinates or more).
        turns: whether the canvas's sprite turns with the body's angle (and the canvas draws
            the body's scene: its segments and pivot).
        made: how a motion of this kind is made, as a list of takes says it ("drawn",
            "keyed", "simulated", "captured").
        keyed: whether it is made of keys the canvas and the key strip edit.
        exports_bvh: whether it can be written as BVH (File ▸ Export's default then).
        plot: ``plot(traj, space)`` is the (axis label, pose column) pairs the panel plots.
        value_column: ``value_column(traj)`` is the column plotted against time when the
            motion is not drawn as a path.
        column_label: ``column_label(traj, column)`` names that column.
    """

    name: str
    label: str
    made: str = "drawn"
    unit_values: tuple[tuple[str, str], ...] = (("time", "s"), ("space", "px"))
    pose_layout: str = "xy"
    extra_key: str | None = None
    encode: Callable[[Motion], Any] | None = None
    decode: Callable[[TimedPath, Any], Motion | None] | None = None
    priority: int = 100
    draws_skeleton: bool = False
    turns: bool = False
    keyed: bool = False
    exports_bvh: bool = False
    plot: Callable[[Trajectory, str], PlotColumns] = _xy_columns
    value_column: Callable[[Trajectory], int] = lambda traj: 0
    column_label: Callable[[Trajectory, int], str] = lambda traj, column: "value"

    @property
    def units(self) -> dict[str, str]:
        """The ``units`` object a document of this kind writes (a fresh dict)."""
        return dict(self.unit_values)

    @property
    def draws_path(self) -> bool:
        """Whether the canvas draws its poses as a path on the sheet (given 2-D poses)."""
        return not self.draws_skeleton

    @property
    def planar(self) -> bool:
        """Whether its poses are planar (x, y[, angle · L]): the 2-D exports fit it."""
        return self.pose_layout in ("xy", "xy-angle")

    @property
    def default_export(self) -> str:
        """The format File ▸ Export offers first."""
        return "bvh" if self.exports_bvh else "json"

    def fits(self, needs: str) -> bool:
        """Whether a writer needing ``needs`` (``"any"``, ``"planar"``, ``"mocap"``; see
        `holdframe.io.Format.needs`) can write this kind."""
        return {"mocap": self.exports_bvh, "planar": self.planar}.get(needs, True)

    def plot_columns(self, traj: Trajectory, space: str = "px") -> PlotColumns:
        """(axis label, pose column) of the coordinates to plot, labelled in ``space`` units."""
        return self.plot(traj, space)


#: Every kind by name, in the order they were registered.
KINDS: dict[str, MotionKind] = {}


def register_kind(kind: MotionKind) -> MotionKind:
    """Add (or replace) a kind in `KINDS`; returns it."""
    KINDS[kind.name] = kind
    return kind


def unregister_kind(name: str) -> None:
    """Remove a kind from `KINDS` (tests adding a throwaway one clean up with this)."""
    KINDS.pop(name, None)


def kind_named(name: str | None) -> MotionKind:
    """The kind called ``name``; `SKETCH` for None (no motion yet)."""
    if name is None:
        return SKETCH
    try:
        return KINDS[name]
    except KeyError:
        raise HoldframeError(f"unknown kind of motion {name!r}") from None


def kind_keys() -> tuple[str, ...]:
    """The extra top-level keys some kind is saved under."""
    return tuple(k.extra_key for k in KINDS.values() if k.extra_key)


def kind_extra(motion: Motion | None) -> dict[str, Any]:
    """The extra top-level key (a one-item dict, or empty) that saves ``motion``'s kind."""
    if motion is None:
        return {}
    spec = motion.spec
    if spec.extra_key is None or spec.encode is None:
        return {}
    return {spec.extra_key: spec.encode(motion)}


def motion_from_timed_path(doc: TimedPath) -> Motion:
    """Rebuild a document's motion, with its keyframes, rigid body or capture if it has them.

    Every extra key the editor reads is validated by its kind; errors name the field
    (`HoldframeError`). A file with none of them is a sketch.
    """
    kinds = sorted(
        (k for k in KINDS.values() if k.extra_key and k.decode), key=lambda k: k.priority
    )
    for spec in kinds:
        value = doc.extra.get(spec.extra_key)
        if value is not None:
            motion = spec.decode(doc, value)
            if motion is not None:
                return motion
    return Motion(doc.original, "sketch", pressure=doc.pressure)


# -- keyframes ---------------------------------------------------------------------------------


def _encode_keyframes(m: Motion) -> dict[str, Any]:
    return {
        "keys": m.keys.tolist(),
        "spacing": m.spacing,
        "times": np.asarray(m.key_times).tolist(),
        "holds": np.asarray(m.key_holds).tolist(),
    }


def _decode_keyframes(doc: TimedPath, keys: Any) -> Motion | None:
    """The keyframes' motion (None with fewer than two keys: the file's path is a sketch)."""
    if not isinstance(keys, dict) or "keys" not in keys:
        raise HoldframeError("keyframes: must be an object with 'keys' and 'spacing'")
    spacing = keys.get("spacing", DEFAULT_SPACING)
    if isinstance(spacing, bool) or not isinstance(spacing, int | float):
        raise HoldframeError(f"keyframes.spacing: must be a number of seconds, got {spacing!r}")
    if not isinstance(keys["keys"], list) or not all(
        isinstance(row, list)
        and all(isinstance(v, int | float) and not isinstance(v, bool) for v in row)
        for row in keys["keys"]
    ):
        raise HoldframeError("keyframes.keys: must be rows of numbers")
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
    except OverflowError:
        raise HoldframeError("keyframes: a number is beyond the range of numbers") from None
    except (HoldframeError, TypeError, ValueError) as exc:
        message = str(exc)
        prefix = "" if message.startswith("keyframes") else "keyframes: "
        raise HoldframeError(f"{prefix}{message}") from None
    if k.shape[1] != 2:
        raise HoldframeError(f"keyframes.keys: must be (x, y) rows, got {k.shape[1]} columns")
    return Motion.from_keys(k, float(spacing), times, holds)


# -- rigid body --------------------------------------------------------------------------------


def _encode_rigid(m: Motion) -> dict[str, Any]:
    info = {k: v for k, v in m.rigid.items() if k != "angle"}
    return {**info, "angle": np.asarray(m.rigid["angle"]).tolist()}


def _decode_rigid(doc: TimedPath, rigid: Any) -> Motion | None:
    """A simulated body's motion from ``rigid_body`` (validated: scene, L, angles); None
    unless the poses are (x, y, angle · L) (``units.pose == "rigid-2d"``)."""
    from holdframe.core.limits import ANGLE_SCALE_MAX

    if not isinstance(rigid, dict):  # (whatever the poses: the schema's rule)
        raise HoldframeError("rigid_body: must be an object")
    if doc.units.get("pose") != "rigid-2d" or doc.original.dim != 3:
        return None
    scale = rigid.get("angle_scale", 30.0)
    if (
        isinstance(scale, bool)
        or not isinstance(scale, int | float)
        or not (0.0 <= scale <= ANGLE_SCALE_MAX)
    ):
        raise HoldframeError(
            f"rigid_body.angle_scale: must be a number from 0 to {ANGLE_SCALE_MAX:g} px, "
            f"got {str(scale)[:40]!r}"
        )
    scale = float(scale)
    for key, kind in (("scene", str), ("params", dict), ("segments", list)):
        if key in rigid and not isinstance(rigid[key], kind):
            raise HoldframeError(f"rigid_body.{key}: must be a {kind.__name__}")

    def number(v: Any) -> bool:
        return (
            isinstance(v, int | float)
            and not isinstance(v, bool)
            and math.isfinite(v if isinstance(v, float) else 0.0)
            and abs(v) <= 1e100
        )

    for key, value in (rigid.get("params") or {}).items():
        if not number(value):
            raise HoldframeError(f"rigid_body.params.{key}: must be a number")
    for i, seg in enumerate(rigid.get("segments") or []):
        if not (isinstance(seg, list) and len(seg) == 4 and all(number(v) for v in seg)):
            raise HoldframeError(f"rigid_body.segments[{i}]: must be 4 numbers (x0, y0, x1, y1)")
    if "size" in rigid and not (number(rigid["size"]) and 0 < rigid["size"] <= 1e6):
        raise HoldframeError("rigid_body.size: must be the body's size, a positive number (px)")
    if "contacts" in rigid:  # the physics engine's contacts (`core.deform` squashes on them)
        from holdframe.core.deform import check_contacts

        check_contacts(rigid["contacts"])
    angle = rigid.get("angle")
    if angle is not None:
        if not isinstance(angle, list) or len(angle) != len(doc.original):
            raise HoldframeError(
                f"rigid_body.angle: must be a list of {len(doc.original)} angles (radians)"
            )
        for i, v in enumerate(angle):
            if isinstance(v, bool) or not isinstance(v, int | float):
                raise HoldframeError(
                    f"rigid_body.angle[{i}]: must be a number, got {str(v)[:40]!r}"
                )
            if not ((isinstance(v, int) and abs(v) <= 1e6) or isinstance(v, float)):
                raise HoldframeError(f"rigid_body.angle[{i}]: is out of range")
        a = np.asarray(angle, dtype=float)
        if not np.all(np.isfinite(a)) or np.abs(a).max() > 1e6:
            raise HoldframeError("rigid_body.angle: angles must be finite radians (at most 1e6)")
    else:
        a = doc.original.points[:, 2] / scale if scale > 0 else np.zeros(len(doc.original))
    info = {k: v for k, v in rigid.items() if k != "angle"}
    info["angle_scale"] = scale
    return Motion.from_rigid(a, doc.original.points[:, :2], doc.original.t, info)


def _rigid_columns(traj: Trajectory, space: str) -> PlotColumns:
    # height and turn; the speed row covers the horizontal travel
    return [(f"y ({space})", 1), (f"θ·L ({space})", 2)]


# -- motion capture ----------------------------------------------------------------------------


def mocap_forward_column(traj: Trajectory) -> int:
    """The pose column of the root's horizontal coordinate (x or z) that travels farthest.

    A capture's pose vector ends with the root position (x, height y, z; BVH is y-up), and a walk
    may go along either horizontal axis (the CMU walk goes along z).
    """
    d = traj.dim
    x, z = d - 3, d - 1
    span = np.ptp(traj.points[:, [x, z]], axis=0)
    return x if span[0] >= span[1] else z


def mocap_column_label(traj: Trajectory, column: int) -> str:
    """'root x', 'root height' or 'root z' for the root's columns of a capture pose."""
    names = {traj.dim - 3: "root x", traj.dim - 2: "root height", traj.dim - 1: "root z"}
    return names.get(column, f"pose value {column}")


def _mocap_columns(traj: Trajectory, space: str) -> PlotColumns:
    # the direction the root travels, and its height
    forward = mocap_forward_column(traj)
    return [
        (f"{mocap_column_label(traj, forward)} ({space})", forward),
        (f"height ({space})", traj.dim - 2),  # short: the label fits beside its row
    ]


def _decode_mocap(doc: TimedPath, mocap: Any) -> Motion:
    if not isinstance(mocap, dict) or not isinstance(mocap.get("bvh"), str):
        raise HoldframeError("mocap: must be an object with the capture's text in 'bvh'")
    return Motion.from_bvh(parse_bvh(mocap["bvh"], "mocap.bvh"))


# -- the registry ------------------------------------------------------------------------------

SKETCH = register_kind(MotionKind(name="sketch", label="sketch"))
KEYFRAMES = register_kind(
    MotionKind(
        name="keyframes",
        label="keyframes",
        made="keyed",
        extra_key="keyframes",
        encode=_encode_keyframes,
        decode=_decode_keyframes,
        priority=10,
        keyed=True,
    )
)
RIGID = register_kind(
    MotionKind(
        name="rigid",
        label="rigid body",
        made="simulated",
        unit_values=(("time", "s"), ("space", "px"), ("pose", "rigid-2d")),
        pose_layout="xy-angle",
        extra_key="rigid_body",
        encode=_encode_rigid,
        decode=_decode_rigid,
        priority=20,
        turns=True,
        plot=_rigid_columns,
    )
)
MOCAP = register_kind(
    MotionKind(
        name="mocap",
        label="motion capture",
        made="captured",
        unit_values=(("time", "s"), ("space", "bvh"), ("pose", "bvh-joints")),
        pose_layout="bvh-joints",
        extra_key="mocap",
        encode=lambda m: {"bvh": bvh_text(m.bvh)},
        decode=_decode_mocap,
        priority=0,
        draws_skeleton=True,
        exports_bvh=True,
        plot=_mocap_columns,
        value_column=mocap_forward_column,
        column_label=mocap_column_label,
    )
)
