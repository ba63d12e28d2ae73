"""Motion capture in BVH: read, forward kinematics, retime, write back.

A BVH file has a HIERARCHY of joints (offsets in the parent's frame, a list of channels each) and
MOTION: one line of channel values per frame at a fixed frame time. Channels may come in any
order per joint; rotations are Euler angles in degrees, applied in the order listed
(v_parent = R_first · R_second · R_third · v_local).

For the filter, a frame's pose is the joints' positions relative to the root, followed by the
root's own position (so both the body's shape and its travel count in "the same pose"). Retiming
keeps the hierarchy and the frame rate; output frame i shows the original pose at t'(t_i).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from holdframe.core.bilateral import FilterParams, RetimeResult, retime
from holdframe.core.errors import HoldframeError
from holdframe.core.limits import (
    MAX_BVH_DEPTH,
    MAX_COORDINATE,
    MAX_TIME,
    MAX_VALUES,
    MIN_TIME_STEP,
)
from holdframe.core.timed_path import read_text
from holdframe.core.trajectory import FloatArray, Trajectory, frame_times

POSITION_CHANNELS = ("Xposition", "Yposition", "Zposition")
ROTATION_CHANNELS = ("Xrotation", "Yrotation", "Zrotation")
_NUMBER = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$")


@dataclass
class Joint:
    """One joint (or End Site) of the hierarchy; offsets in the parent's units."""

    name: str
    parent: int  # index into the joint list, −1 for the root
    offset: FloatArray
    channels: list[str] = field(default_factory=list)
    first_channel: int = 0  # index of this joint's first value in a frame line
    end_site: bool = False


@dataclass
class BVH:
    """A parsed BVH file: the hierarchy, the frame time (seconds) and the frames (F × C)."""

    joints: list[Joint]
    frame_time: float
    frames: FloatArray

    @property
    def channel_count(self) -> int:
        return sum(len(j.channels) for j in self.joints)

    @property
    def times(self) -> FloatArray:
        return np.arange(len(self.frames)) * self.frame_time

    @property
    def duration(self) -> float:
        return (len(self.frames) - 1) * self.frame_time

    def with_frames(self, frames: FloatArray) -> BVH:
        return replace(self, frames=np.asarray(frames, dtype=np.float64))


# -- reading ----------------------------------------------------------------------------------


class _Tokens:
    def __init__(self, text: str, source: str) -> None:
        self.lines = text.splitlines()
        self.source = source
        self.row = 0
        self.words: list[str] = []

    def next_line(self) -> list[str]:
        while self.row < len(self.lines):
            words = self.lines[self.row].split()
            self.row += 1
            if words:
                return words
        raise HoldframeError(f"{self.source}: the file ends inside the HIERARCHY")

    def error(self, message: str) -> HoldframeError:
        return HoldframeError(f"{self.source}: line {self.row}: {message}")


def _number(word: str, tokens: _Tokens, what: str) -> float:
    if not _NUMBER.match(word):
        raise tokens.error(f"{what} must be a number, got {word!r}")
    return float(word)


def _count(word: str, tokens: _Tokens, what: str, most: int) -> int:
    """A whole number 0 … ``most`` (a channel or frame count)."""
    value = _number(word, tokens, what)
    if not (0 <= value <= most and value == int(value)):
        raise tokens.error(f"{what} must be a whole number from 0 to {most:,}, got {word[:20]!r}")
    return int(value)


def _parse_joint(
    tokens: _Tokens, joints: list[Joint], name: str, parent: int, end: bool, depth: int = 0
) -> None:
    if depth > MAX_BVH_DEPTH:
        raise tokens.error(f"the hierarchy is nested deeper than {MAX_BVH_DEPTH} joints")
    if tokens.next_line() != ["{"]:
        raise tokens.error(f"expected '{{' after joint {name!r}")
    joint = Joint(name=name, parent=parent, offset=np.zeros(3), end_site=end)
    index = len(joints)
    joints.append(joint)
    seen_offset = False
    while True:
        words = tokens.next_line()
        key = words[0].upper()
        if key == "}":
            if not seen_offset:
                raise tokens.error(f"joint {name!r} has no OFFSET")
            return
        if key == "OFFSET":
            if len(words) != 4:
                raise tokens.error(f"OFFSET of {name!r} needs 3 numbers")
            joint.offset = np.array([_number(w, tokens, "OFFSET") for w in words[1:]])
            seen_offset = True
        elif key == "CHANNELS" and not end:
            if len(words) < 2:
                raise tokens.error("CHANNELS needs a count")
            count = _count(words[1], tokens, "channel count", 6)
            names = words[2:]
            if len(names) != count:
                raise tokens.error(f"CHANNELS says {count} but lists {len(names)}")
            for c in names:
                if c not in POSITION_CHANNELS + ROTATION_CHANNELS:
                    raise tokens.error(f"unknown channel {c!r}")
            joint.channels = names
        elif key == "JOINT" and not end:
            if len(words) < 2:
                raise tokens.error("JOINT needs a name")
            _parse_joint(tokens, joints, " ".join(words[1:]), index, False, depth + 1)
        elif key == "END" and not end:
            _parse_joint(tokens, joints, f"{name}_end", index, True, depth + 1)
        else:
            raise tokens.error(f"unexpected {' '.join(words)[:40]!r} in joint {name!r}")


def parse_bvh(text: str, source: str = "input") -> BVH:
    """Parse BVH text. Errors name the line and what is wrong."""
    tokens = _Tokens(text, source)
    first = tokens.next_line() if tokens.lines else []
    if [w.upper() for w in first] != ["HIERARCHY"]:
        raise HoldframeError(f"{source}: not a BVH file (it must start with HIERARCHY)")
    words = tokens.next_line()
    if words[0].upper() != "ROOT" or len(words) < 2:
        raise tokens.error("expected ROOT <name>")
    joints: list[Joint] = []
    _parse_joint(tokens, joints, " ".join(words[1:]), -1, False)
    channel = 0
    for joint in joints:
        joint.first_channel = channel
        channel += len(joint.channels)
    if channel == 0:
        raise HoldframeError(f"{source}: the hierarchy has no channels")

    def header(label: str) -> str:
        while tokens.row < len(tokens.lines):
            line = tokens.lines[tokens.row].strip()
            tokens.row += 1
            if line:
                if not line.lower().startswith(label.lower()):
                    raise tokens.error(f"expected {label!r}, got {line[:40]!r}")
                return line[len(label) :].strip()
        raise HoldframeError(f"{source}: the file ends before {label!r}")

    header("MOTION")
    frames_text = header("Frames:")
    most_frames = MAX_VALUES // max(channel, 3 * len(joints))
    count = _count(frames_text, tokens, "Frames", most_frames) if frames_text else -1
    frame_time = _number(header("Frame Time:"), tokens, "Frame Time")
    if not MIN_TIME_STEP <= frame_time <= MAX_TIME:
        raise tokens.error(
            f"Frame Time must be between {MIN_TIME_STEP:g} and {MAX_TIME:g} s, got {frame_time:g}"
        )
    if (len(tokens.lines) - tokens.row) > most_frames:
        raise HoldframeError(
            f"{source}: more than {most_frames:,} frames of {channel} channels "
            f"({MAX_VALUES:,} numbers at most)"
        )
    if frame_time * (max(count, len(tokens.lines) - tokens.row) - 1) > MAX_TIME:
        raise HoldframeError(f"{source}: the capture is longer than {MAX_TIME:g} s")
    rows = []
    for row in range(tokens.row, len(tokens.lines)):
        words = tokens.lines[row].split()
        if not words:
            continue
        if len(words) != channel:
            raise HoldframeError(
                f"{source}: line {row + 1}: frame {len(rows)} has {len(words)} values, "
                f"the hierarchy has {channel} channels"
            )
        try:
            values = [float(w) for w in words]
        except ValueError:
            bad = next(w for w in words if not _NUMBER.match(w))
            raise HoldframeError(
                f"{source}: line {row + 1}: frame {len(rows)}: {bad!r} is not a number"
            ) from None
        rows.append(values)
    frames = np.asarray(rows, dtype=np.float64).reshape(-1, channel)
    if count >= 0 and len(frames) != count:
        raise HoldframeError(f"{source}: Frames says {count} but the file has {len(frames)}")
    if len(frames) < 2:
        raise HoldframeError(f"{source}: needs at least two frames, got {len(frames)}")
    if not np.all(np.isfinite(frames)):
        f, c = np.argwhere(~np.isfinite(frames))[0]
        raise HoldframeError(f"{source}: frame {f}, channel {c}: must be finite")
    # (named at the file's frame and channel; a value blended of two at the limit, as a
    # retimed capture writes it, may pass it by its last bit)
    too_big = np.abs(frames) > MAX_COORDINATE * (1 + 1e-9)
    if np.any(too_big):
        f, c = np.argwhere(too_big)[0]
        raise HoldframeError(
            f"{source}: frame {f}, channel {c}: {frames[f, c]:g} is out of range "
            f"(at most {MAX_COORDINATE:g})"
        )
    return BVH(joints, frame_time, frames)


def load_bvh(path: str | Path) -> BVH:
    name = "stdin" if str(path) == "-" else str(path)
    return parse_bvh(read_text(path), name)


# -- forward kinematics -----------------------------------------------------------------------


def _axis_rotation(axis: str, degrees: FloatArray) -> FloatArray:
    """Rotation matrices (F × 3 × 3) about axis 'X', 'Y' or 'Z'."""
    a = np.radians(degrees)
    c, s = np.cos(a), np.sin(a)
    one, zero = np.ones_like(a), np.zeros_like(a)
    if axis == "X":
        rows = [[one, zero, zero], [zero, c, -s], [zero, s, c]]
    elif axis == "Y":
        rows = [[c, zero, s], [zero, one, zero], [-s, zero, c]]
    else:
        rows = [[c, -s, zero], [s, c, zero], [zero, zero, one]]
    return np.moveaxis(np.array(rows), [0, 1], [-2, -1])


def joint_positions(bvh: BVH, frames: FloatArray | None = None) -> FloatArray:
    """World positions of every joint and End Site, shape (F × J × 3), in the file's units."""
    values = bvh.frames if frames is None else np.asarray(frames, dtype=np.float64)
    count = len(values)
    rotations = np.empty((len(bvh.joints), count, 3, 3))
    positions = np.empty((count, len(bvh.joints), 3))
    for j, joint in enumerate(bvh.joints):
        local = np.broadcast_to(np.eye(3), (count, 3, 3)).copy()
        translation = np.broadcast_to(joint.offset, (count, 3)).copy()
        for k, name in enumerate(joint.channels):
            column = values[:, joint.first_channel + k]
            if name in ROTATION_CHANNELS:
                local = local @ _axis_rotation(name[0], column)
            else:
                translation[:, "XYZ".index(name[0])] += column
        if joint.parent < 0:
            rotations[j] = local
            positions[:, j] = translation
        else:
            parent_rot = rotations[joint.parent]
            positions[:, j] = positions[:, joint.parent] + np.einsum(
                "fij,fj->fi", parent_rot, translation
            )
            rotations[j] = parent_rot @ local
    return positions


def pose_vectors(bvh: BVH, frames: FloatArray | None = None) -> FloatArray:
    """Per frame: joint positions relative to the root, then the root's position (F × 3J)."""
    positions = joint_positions(bvh, frames)
    root = positions[:, :1, :]
    relative = (positions[:, 1:, :] - root).reshape(len(positions), -1)
    return np.concatenate([relative, root[:, 0, :]], axis=1)


def bvh_trajectory(bvh: BVH) -> Trajectory:
    """The capture as a trajectory of pose vectors at its frame times."""
    return Trajectory(bvh.times, pose_vectors(bvh), field="motion")


# -- retiming and writing ---------------------------------------------------------------------


def _rotation_columns(bvh: BVH) -> np.ndarray:
    cols = [
        j.first_channel + k
        for j in bvh.joints
        for k, c in enumerate(j.channels)
        if c in ROTATION_CHANNELS
    ]
    return np.asarray(cols, dtype=int)


def frames_at(bvh: BVH, source_times: FloatArray) -> FloatArray:
    """Channel values at arbitrary source times (seconds), between frames interpolated.

    Angles are unwrapped along time first, so a joint turning through ±180° does not spin the
    long way round between two frames. At 120 Hz neighbouring frames differ by a few degrees,
    where interpolating the Euler angles stays within a hair of the rotation between them.
    """
    values = bvh.frames.copy()
    rot = _rotation_columns(bvh)
    if rot.size:
        values[:, rot] = np.degrees(np.unwrap(np.radians(values[:, rot]), axis=0))
    times = bvh.times
    q = np.clip(np.asarray(source_times, dtype=np.float64), times[0], times[-1])
    idx = np.clip(np.searchsorted(times, q, side="right") - 1, 0, len(times) - 2)
    u = ((q - times[idx]) / bvh.frame_time)[:, None]
    out = values[idx] * (1 - u) + values[idx + 1] * u
    if rot.size:  # back into (−180°, 180°] like the input
        out[:, rot] = (out[:, rot] + 180.0) % 360.0 - 180.0
    return out


def through_warp(bvh: BVH, result, fps: float | None = None) -> BVH:
    """The capture played through a retiming ``result`` (anything with ``source_t`` and
    ``warp(times)``): same hierarchy; frame i is the original pose at t'(t_i). ``fps`` resamples
    to exactly that many frames per second; otherwise the frame rate stays. The frames cover the
    result's own duration: timing edits that lengthen the shot (a heavier hold) lengthen the
    capture, whose frames are then the result's at the capture's rate (a BVH's frames are
    evenly spaced; the result's own samples are not)."""
    motion = getattr(result, "motion", None) or getattr(result, "retimed", None)
    duration = float(motion.t[-1] - motion.t[0]) if motion is not None else bvh.duration
    if fps is None:
        if len(result.source_t) == len(bvh.frames) and abs(duration - bvh.duration) <= 1e-9:
            return bvh.with_frames(frames_at(bvh, result.source_t))
        fps = 1.0 / bvh.frame_time
    times = frame_times(0.0, duration, fps, max(bvh.channel_count, 3 * len(bvh.joints)))
    return replace(bvh.with_frames(frames_at(bvh, result.warp(times))), frame_time=1.0 / fps)


def retime_bvh(bvh: BVH, params: FilterParams) -> tuple[BVH, RetimeResult]:
    """Retime a capture: same hierarchy and frame rate, frame i = original pose at t'(t_i)."""
    result = retime(bvh_trajectory(bvh), params)
    return through_warp(bvh, result), result


def _exact(value: float) -> str:
    """The shortest text that reads back as exactly ``value``."""
    text = repr(float(value))
    return "0" if text in ("0.0", "-0.0") else text


def bvh_text(bvh: BVH) -> str:
    """The BVH file text of ``bvh``."""
    out = ["HIERARCHY"]
    children: dict[int, list[int]] = {}
    for i, j in enumerate(bvh.joints):
        children.setdefault(j.parent, []).append(i)

    def emit(i: int, depth: int) -> None:
        j = bvh.joints[i]
        pad = "\t" * depth
        if j.end_site:
            out.append(f"{pad}End Site")
        else:
            out.append(f"{pad}{'ROOT' if j.parent < 0 else 'JOINT'} {j.name}")
        out.append(f"{pad}{{")
        out.append(f"{pad}\tOFFSET " + " ".join(_exact(v) for v in j.offset))
        if not j.end_site:
            out.append(f"{pad}\tCHANNELS {len(j.channels)} " + " ".join(j.channels))
        for c in children.get(i, []):
            emit(c, depth + 1)
        out.append(f"{pad}}}")

    emit(0, 0)
    out.append("MOTION")
    out.append(f"Frames: {len(bvh.frames)}")
    out.append(f"Frame Time: {float(bvh.frame_time)!r}")  # every digit: it reads back exactly
    for row in bvh.frames:
        out.append(" ".join(map(_exact, row)))  # every digit: each value reads back exactly
    return "\n".join(out) + "\n"
