"""A motion sampled in time: strictly increasing times (seconds) and one pose per time.

A pose is a point in D ≥ 1 dimensions: (x, y) in pixels for a sketch, a pose vector for motion
capture, position and scaled orientation for a rigid body. Between samples the motion is the
piecewise-linear interpolant, so "the path" is the polyline through the samples.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from holdframe.core.errors import HoldframeError
from holdframe.core.limits import (
    MAX_COORDINATE,
    MAX_FPS,
    MAX_FRAMES,
    MAX_TIME,
    MAX_VALUES,
    MIN_FPS,
    MIN_TIME_STEP,
)

FloatArray = NDArray[np.float64]
#: Frames per second of the animator's timing chart: frame stepping and the exports' default rate.
CHART_FPS = 24.0


def _as_times(times: ArrayLike, field: str) -> FloatArray:
    try:
        t = np.asarray(times, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise HoldframeError(f"{field}: times must be numbers ({exc})") from None
    if t.ndim != 1:
        raise HoldframeError(f"{field}: times must be a flat list, got shape {t.shape}")
    return t


def _as_points(points: ArrayLike, field: str) -> FloatArray:
    try:
        p = np.asarray(points, dtype=np.float64)
    except (TypeError, ValueError):
        raise HoldframeError(
            f"{field}: points must be rows of numbers, all of one length"
        ) from None
    if p.ndim == 1:
        p = p[:, None]
    if p.ndim != 2 or p.shape[1] < 1:
        raise HoldframeError(f"{field}: points must be an N × D table, got shape {p.shape}")
    return p


def check_samples(t: FloatArray, p: FloatArray, field: str = "trajectory") -> None:
    """Raise `HoldframeError` naming the first bad sample of times ``t`` and points ``p``."""
    if len(t) < 2:
        raise HoldframeError(f"{field}.t: needs at least two samples, got {len(t)}")
    if len(p) != len(t):
        raise HoldframeError(f"{field}.points: has {len(p)} rows but {field}.t has {len(t)} times")
    bad_t = np.flatnonzero(~np.isfinite(t))
    if bad_t.size:
        raise HoldframeError(f"{field}.t[{bad_t[0]}]: must be finite, got {t[bad_t[0]]}")
    bad_p = np.argwhere(~np.isfinite(p))
    if bad_p.size:
        i, j = bad_p[0]
        raise HoldframeError(f"{field}.points[{i}][{j}]: must be finite, got {p[i, j]}")
    big_t = np.flatnonzero(np.abs(t) > MAX_TIME)
    if big_t.size:
        i = big_t[0]
        raise HoldframeError(f"{field}.t[{i}]: {t[i]:g} s is out of range (at most {MAX_TIME:g})")
    # (a few ulps over: a pose interpolated between two at the limit, a·(1 − u) + b·u, may round
    # past it, and every file Holdframe writes must read back)
    big_p = np.argwhere(np.abs(p) > MAX_COORDINATE * (1.0 + 1e-12))
    if big_p.size:
        i, j = big_p[0]
        raise HoldframeError(
            f"{field}.points[{i}][{j}]: {p[i, j]:g} is out of range (at most {MAX_COORDINATE:g})"
        )
    steps = np.diff(t)
    bad_step = np.flatnonzero(steps <= 0)
    if bad_step.size:
        i = bad_step[0] + 1
        kind = "repeats" if steps[i - 1] == 0 else "goes back from"
        raise HoldframeError(
            f"{field}.t[{i}]: times must strictly increase, but {t[i]:g} {kind} {t[i - 1]:g}"
        )
    tiny = np.flatnonzero(steps < MIN_TIME_STEP)
    if tiny.size:
        i = tiny[0] + 1
        raise HoldframeError(
            f"{field}.t[{i}]: {t[i]:.17g} is only {steps[i - 1]:.3g} s after {t[i - 1]:.17g} "
            f"(samples must be at least {MIN_TIME_STEP:g} s apart)"
        )


@dataclass(frozen=True)
class Trajectory:
    """Sample times ``t`` (seconds, shape N) and poses ``points`` (shape N × D).

    Construction validates the data: at least two samples, finite values, strictly increasing
    times. The arrays are made read-only so a trajectory can be shared between views safely.
    """

    t: FloatArray
    points: FloatArray

    def __init__(self, t: ArrayLike, points: ArrayLike, *, field: str = "trajectory") -> None:
        times = _as_times(t, field + ".t")
        pts = _as_points(points, field + ".points")
        check_samples(times, pts, field)
        times = times.copy()
        pts = np.ascontiguousarray(pts, dtype=np.float64).copy()
        times.flags.writeable = False
        pts.flags.writeable = False
        object.__setattr__(self, "t", times)
        object.__setattr__(self, "points", pts)

    # -- basic facts ---------------------------------------------------------------------------
    def __len__(self) -> int:
        return len(self.t)

    @property
    def dim(self) -> int:
        """Number of pose dimensions D."""
        return self.points.shape[1]

    def column(self, j: int) -> FloatArray:
        """Coordinate ``j`` of every pose, shape N."""
        return self.points[:, j]

    @property
    def start(self) -> float:
        return float(self.t[0])

    @property
    def end(self) -> float:
        return float(self.t[-1])

    @property
    def duration(self) -> float:
        """End time minus start time, seconds."""
        return float(self.t[-1] - self.t[0])

    # -- evaluation ----------------------------------------------------------------------------
    def at(self, times: ArrayLike) -> FloatArray:
        """Poses at arbitrary ``times`` (seconds) on the piecewise-linear path, shape (M, D).

        Times outside [start, end] are clamped to the first or last pose.
        """
        q = np.atleast_1d(np.asarray(times, dtype=np.float64))
        idx = np.searchsorted(self.t, q, side="right") - 1
        idx = np.clip(idx, 0, len(self.t) - 2)
        t0 = self.t[idx]
        span = self.t[idx + 1] - t0
        u = np.clip((q - t0) / span, 0.0, 1.0)[:, None]
        # a·(1 − u) + b·u, in place (same values as the plain expression, a third of the time)
        out = self.points.take(idx, axis=0)
        out *= 1.0 - u
        b = self.points.take(idx + 1, axis=0)
        b *= u
        out += b
        return out

    def resampled(self, rate: float) -> Trajectory:
        """The motion at exactly ``rate`` samples per second (`frame_times`), showing both ends."""
        times = frame_times(self.start, self.end, rate)
        return Trajectory(times, self.at(times))

    def segment_lengths(self) -> FloatArray:
        """Length of each polyline segment, space units, shape N − 1 (computed once)."""
        lengths = self.__dict__.get("_lengths")
        if lengths is None:
            lengths = np.linalg.norm(np.diff(self.points, axis=0), axis=1)
            lengths.flags.writeable = False
            object.__setattr__(self, "_lengths", lengths)
        return lengths.copy()

    def median_interval(self) -> float:
        """The median time between samples, seconds (computed once)."""
        step = self.__dict__.get("_median_interval")
        if step is None:
            step = float(np.median(np.diff(self.t)))
            object.__setattr__(self, "_median_interval", step)
        return step

    def arc_length(self) -> FloatArray:
        """Cumulative path length at each sample, space units, starting at 0."""
        return np.concatenate([[0.0], np.cumsum(self.segment_lengths())])

    def length(self) -> float:
        """Total path length, space units."""
        return float(self.segment_lengths().sum())

    def segment_speeds(self) -> FloatArray:
        """Speed along each segment between samples, space units per second, shape N − 1."""
        return self.segment_lengths() / np.diff(self.t)

    def speed(self) -> FloatArray:
        """Speed at each sample, space units per second (central differences, one-sided at ends)."""
        seg = self.segment_speeds()
        out = np.empty(len(self.t))
        out[0] = seg[0]
        out[-1] = seg[-1]
        out[1:-1] = 0.5 * (seg[:-1] + seg[1:])
        return out


class ResampledTrajectory(Trajectory):
    """``source`` shown at ``source_times``, one pose per time ``t``: a retiming x(t'(t)).

    The poses are computed when first needed, and one coordinate can be read without the
    others: a live view of a 114-value capture pose plots two coordinates on every change and
    never needs the other 112 (the figures, measured off the GUI thread, read them all).
    Valid by construction: poses of a valid trajectory at increasing times ``t``.
    """

    def __init__(self, t: FloatArray, source: Trajectory, source_times: FloatArray) -> None:
        times = np.asarray(t, dtype=np.float64)
        times.flags.writeable = False
        object.__setattr__(self, "t", times)
        object.__setattr__(self, "_source", source)
        object.__setattr__(self, "_source_times", np.asarray(source_times, dtype=np.float64))

    @property
    def points(self) -> FloatArray:  # type: ignore[override]
        pts = self.__dict__.get("_points")
        if pts is None:
            pts = self._source.at(self._source_times)
            pts.flags.writeable = False
            object.__setattr__(self, "_points", pts)
        return pts

    @property
    def dim(self) -> int:
        return self._source.dim

    def __reduce__(self):
        # what it is, not what it has computed: handed to a worker process, the cached poses
        # would double what is copied (holding the interpreter lock while it is)
        return (ResampledTrajectory, (self.t, self._source, self._source_times))

    def column(self, j: int) -> FloatArray:
        """Coordinate ``j`` (the same values as ``points[:, j]``, without the others)."""
        pts = self.__dict__.get("_points")
        if pts is not None:
            return pts[:, j]
        idx, u = self._interpolation()
        values = self._source.points[:, j]
        return values[idx] * (1.0 - u) + values[idx + 1] * u

    def _interpolation(self) -> tuple[np.ndarray, FloatArray]:
        """Each pose's segment of the source and its share along it (found once)."""
        found = self.__dict__.get("_found")
        if found is None:
            src, q = self._source, self._source_times
            idx = np.clip(np.searchsorted(src.t, q, side="right") - 1, 0, len(src.t) - 2)
            t0 = src.t[idx]
            u = np.clip((q - t0) / (src.t[idx + 1] - t0), 0.0, 1.0)
            found = (idx, u)
            object.__setattr__(self, "_found", found)
        return found


def frame_count(start: float, end: float, fps: float) -> int:
    """How many frames `frame_times` gives from ``start`` to ``end`` (s) at ``fps``: up to the
    first at or after ``end`` (1 ns of slack), at least two (a motion is two samples or more,
    and a player needs a duration: one frame made the web exports divide 0 by 0)."""
    return max(int(np.ceil((end - start) * fps - 1e-9 * fps)) + 1, 2)


def frame_times(start: float, end: float, fps: float, values_per_frame: int = 1) -> FloatArray:
    """Frame times at exactly ``fps`` frames per second from ``start`` (seconds).

    Frame k is at ``start + k / fps``: every frame is exactly 1/fps after the one before, and the
    last frame is the first at or after ``end`` (a motion evaluated there shows its end pose,
    since evaluation clamps to the last pose). A duration that is a whole number of frames (to
    within 1 ns) ends exactly at ``end``. There are always at least two frames: a motion
    shorter than one frame (two samples 1 ns apart) gets its first and its last pose, 1/fps
    apart. This is the one source of frame times for ``--fps``,
    BVH and every export. Refused up front (`HoldframeError`) when the frames ×
    ``values_per_frame`` numbers they lead to would exceed the memory budget `MAX_VALUES`,
    ``fps`` lies outside `MIN_FPS` … `MAX_FPS`, ``start`` and ``end`` are not times within
    ±`MAX_TIME` in order, or the last frame would lie beyond `MAX_TIME`.
    """
    if not np.isfinite(fps) or fps <= 0:
        raise HoldframeError(f"frame rate must be a positive number, got {fps}")
    if not MIN_FPS <= fps <= MAX_FPS:
        raise HoldframeError(
            f"frame rate must be between {MIN_FPS:g} and {MAX_FPS:g} fps, got {fps:g}"
        )
    for name, value in (("start", start), ("end", end)):
        if not (np.isfinite(value) and abs(value) <= MAX_TIME):
            raise HoldframeError(
                f"frame times: {name} must be a time within ±{MAX_TIME:g} s, got {value}"
            )
    if end < start:
        raise HoldframeError(f"frame times: end {end:g} s is before start {start:g} s")
    frames = (end - start) * fps
    if frames > MAX_FRAMES or (frames + 2) * values_per_frame > MAX_VALUES:
        raise HoldframeError(
            f"{fps:g} frames per second over {end - start:g} s would be {frames:,.0f} frames "
            f"of {values_per_frame} numbers, more than the {MAX_VALUES:,} numbers a motion "
            "file may hold; choose a lower frame rate"
        )
    count = frame_count(start, end, fps)
    last = start + (count - 1) / fps
    if last > MAX_TIME:  # the frame that shows the end pose would be a time no file may hold
        raise HoldframeError(
            f"{fps:g} frames per second from {start:g} s put the last frame at {last:g} s, "
            f"beyond the {MAX_TIME:g} s a time may reach; choose a higher frame rate"
        )
    return start + np.arange(count) / fps


def from_events(times: ArrayLike, points: ArrayLike, *, hold_gap: float = 0.1) -> Trajectory:
    """A trajectory from raw input events (times in seconds, positions in pixels).

    Input devices report nothing while the pointer rests, so a pause shows up as a long gap
    between two events. A gap longer than ``hold_gap`` seconds becomes a hold: the resting pose
    is repeated just before the next event, so the pause stays a pause instead of turning into a
    slow glide. Events that share a timestamp keep the last position. Times are shifted so the
    motion starts at 0.
    """
    t = _as_times(times, "events")
    p = _as_points(points, "events")
    if len(t) != len(p):
        raise HoldframeError(f"events: {len(t)} times but {len(p)} positions")
    if len(t) == 0:
        raise HoldframeError("events: no samples were recorded")
    order = np.argsort(t, kind="stable")
    t, p = t[order], p[order]
    last_of_time = np.append(np.diff(t) > 0, True)
    t, p = t[last_of_time], p[last_of_time]
    steps = np.diff(t)
    typical = float(np.median(steps)) if steps.size else 0.0
    typical = min(max(typical, 1e-3), hold_gap / 2)
    gaps = np.flatnonzero(steps > hold_gap)
    if gaps.size:
        t = np.insert(t, gaps + 1, t[gaps + 1] - typical)
        p = np.insert(p, gaps + 1, p[gaps], axis=0)
    return Trajectory(t - t[0], p, field="events")
