"""Figures that describe a motion's timing, measured the same way for every method.

All shares are shares of *time* (the motion is resampled uniformly before counting), so a dense
burst of input events does not count more than a sparse stretch.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.ndimage import uniform_filter1d
from scipy.signal import find_peaks

from holdframe.core.trajectory import FloatArray, Trajectory

#: Samples per second used to measure shares of time.
MEASURE_RATE = 240.0
#: A pose is "near" an extreme pose within this share of the path's bounding-box diagonal.
NEAR_FRACTION = 0.05


def _measure_grid(traj: Trajectory) -> FloatArray:
    count = max(int(traj.duration * MEASURE_RATE) + 1, 2)
    return np.linspace(traj.start, traj.end, count)


def extreme_poses(traj: Trajectory) -> FloatArray:
    """The extreme poses of a motion, shape (K, D); see `extreme_times`."""
    return traj.at(extreme_times(traj))


def extreme_times(traj: Trajectory) -> FloatArray:
    """Times (seconds) of the extreme poses: where the motion starts, stops, turns or rests.

    These are the first and last pose and the clear minima of speed (smoothed over 0.1 s):
    reversals, sharp turns and pauses, the poses slow-in and slow-out should hold. A minimum
    counts when it is deeper than 0.3 of the median moving speed and lies at least 0.15 s
    from the next one, so the jitter of hand-drawn input does not make every sample an extreme.
    """
    grid = _measure_grid(traj)
    pts = traj.at(grid)
    speed = np.linalg.norm(np.gradient(pts, grid, axis=0), axis=1)
    smooth = uniform_filter1d(speed, size=max(3, int(0.1 * MEASURE_RATE)), mode="nearest")
    moving = smooth[smooth > 0.05 * smooth.mean()] if smooth.mean() > 0 else smooth
    typical = float(np.median(moving)) if moving.size else 0.0
    minima, _ = find_peaks(
        -smooth, prominence=max(0.3 * typical, 1e-12), distance=max(1, int(0.15 * MEASURE_RATE))
    )
    idx = np.unique(np.r_[0, minima, len(grid) - 1])
    return grid[idx]


def near_radius(traj: Trajectory) -> float:
    """Distance (space units) within which a pose counts as near an extreme pose."""
    diag = float(np.linalg.norm(np.ptp(traj.points, axis=0)))
    return NEAR_FRACTION * diag if diag > 0 else 1.0


def share_near(traj: Trajectory, poses: FloatArray, radius: float) -> float:
    """Share of time (0..1) that ``traj`` spends within ``radius`` of any of ``poses``."""
    pts = traj.at(_measure_grid(traj))
    d2 = ((pts[:, None, :] - poses[None, :, :]) ** 2).sum(-1).min(axis=1)
    return float(np.mean(d2 <= radius * radius))


def peak_speed(traj: Trajectory) -> float:
    """Largest speed, space units per second, measured on the uniform grid."""
    grid = _measure_grid(traj)
    pts = traj.at(grid)
    return float((np.linalg.norm(np.diff(pts, axis=0), axis=1) / np.diff(grid)).max())


def distance_to_path(points: FloatArray, path: FloatArray, chunk: int = 256) -> FloatArray:
    """Smallest distance from each of ``points`` (M × D) to the polyline ``path`` (N × D)."""
    a = path[:-1]
    ab = path[1:] - a
    denom = np.maximum((ab * ab).sum(-1), 1e-300)
    out = np.empty(len(points))
    for s in range(0, len(points), chunk):
        p = points[s : s + chunk, None, :]
        u = np.clip(((p - a) * ab).sum(-1) / denom, 0.0, 1.0)[..., None]
        out[s : s + chunk] = np.sqrt(((p - (a + u * ab)) ** 2).sum(-1)).min(axis=1)
    return out


def path_times(result: Trajectory, original: Trajectory, window: float = 0.5) -> FloatArray:
    """For each pose of ``result``, the time of the nearest point of ``original``'s path.

    The search is limited to ±``window`` seconds around the pose's own time, so a path that
    crosses itself does not make the match jump to the other pass. Seconds, shape len(result).
    """
    a = original.points[:-1]
    ab = original.points[1:] - a
    denom = np.maximum((ab * ab).sum(-1), 1e-300)
    seg_start, seg_end = original.t[:-1], original.t[1:]
    out = np.empty(len(result))
    chunk = 256
    for s in range(0, len(result), chunk):
        tq = result.t[s : s + chunk]
        lo = np.searchsorted(seg_end, tq[0] - window)
        hi = max(np.searchsorted(seg_start, tq[-1] + window, side="right"), lo + 1)
        p = result.points[s : s + chunk, None, :]
        u = np.clip(((p - a[lo:hi]) * ab[lo:hi]).sum(-1) / denom[lo:hi], 0.0, 1.0)
        d2 = ((p - (a[lo:hi] + u[..., None] * ab[lo:hi])) ** 2).sum(-1)
        seg_t = seg_start[lo:hi] + u * (seg_end[lo:hi] - seg_start[lo:hi])
        d2 = np.where(np.abs(seg_t - tq[:, None]) <= window, d2, np.inf)
        best = np.argmin(d2, axis=1)
        out[s : s + chunk] = seg_t[np.arange(len(tq)), best]
    return out


@dataclass(frozen=True)
class TimingFigures:
    """Timing figures of one result against its original (space units, seconds)."""

    duration: float
    samples: int
    share_near_extremes_before: float
    share_near_extremes_after: float
    peak_speed_before: float
    peak_speed_after: float
    path_deviation: float
    runs_backwards: bool


@dataclass(frozen=True)
class TimingReference:
    """What the figures compare against, measured once per original motion."""

    poses: FloatArray
    radius: float
    share_near_extremes: float
    peak_speed: float


def timing_reference(original: Trajectory) -> TimingReference:
    """Extreme poses, the "near" radius, and the original's own share and peak speed."""
    poses = extreme_poses(original)
    radius = near_radius(original)
    return TimingReference(poses, radius, share_near(original, poses, radius), peak_speed(original))


def timing_figures(
    original: Trajectory,
    result: Trajectory,
    source_t: FloatArray | None = None,
    *,
    on_path: bool = False,
    reference: TimingReference | None = None,
) -> TimingFigures:
    """Measure ``result`` against ``original``: holds, peak speed, distance from the path.

    Time runs backwards when the source time of some pose comes before that of the pose before
    it: ``source_t`` for a retiming method, otherwise the time of the nearest point on the
    original path (`path_times`), with a tolerance of one sample interval.

    ``on_path=True`` states that every result pose is an original pose (a pure retiming), which
    skips the O(N²) distance measurement and reports 0. ``reference`` (from `timing_reference`)
    saves re-measuring the original for every result.
    """
    ref = reference or timing_reference(original)
    deviation = 0.0 if on_path else float(distance_to_path(result.points, original.points).max())
    if source_t is not None:
        backwards = bool(np.any(np.diff(source_t) < 0))
    else:
        tolerance = float(np.median(np.diff(original.t)))
        backwards = bool(np.any(np.diff(path_times(result, original)) < -tolerance))
    return TimingFigures(
        duration=result.duration,
        samples=len(result),
        share_near_extremes_before=ref.share_near_extremes,
        share_near_extremes_after=share_near(result, ref.poses, ref.radius),
        peak_speed_before=ref.peak_speed,
        peak_speed_after=peak_speed(result),
        path_deviation=deviation,
        runs_backwards=backwards,
    )
