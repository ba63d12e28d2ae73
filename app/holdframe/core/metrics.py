"""Figures that describe a motion's timing, measured the same way for every method.

All shares are shares of *time* (the motion is resampled uniformly before counting), so a dense
burst of input events does not count more than a sparse stretch.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
from scipy.ndimage import median_filter, uniform_filter1d
from scipy.spatial import cKDTree

from holdframe.core.trajectory import FloatArray, Trajectory

#: Samples per second used to measure shares of time.
MEASURE_RATE = 240.0
#: A corner: the direction of motion turns by more than this many degrees …
CORNER_DEGREES = 60.0
#: … between the displacement over this many seconds before a moment and after it.
CORNER_SECONDS = 0.06
#: A pose is "near" an extreme pose within this share of the path's bounding-box diagonal.
NEAR_FRACTION = 0.05
#: Frames per second of the animator's timing chart (the figures that look at single frames).
CHART_RATE = 24.0
#: A chart frame rests when it moves less than this share of the typical moving spacing; a hold
#: is at least `HOLD_FRAMES` resting frames in a row.
REST_SPACING = 0.01
HOLD_FRAMES = 2
#: Speed spikes: frames (at `SPIKE_RATE` per second) faster than `SPIKE_FACTOR` × the median
#: speed of the frames within ±`SPIKE_WINDOW` seconds.
SPIKE_RATE = 120.0
SPIKE_WINDOW = 0.25
SPIKE_FACTOR = 2.0


def _measure_grid(traj: Trajectory) -> FloatArray:
    """`MEASURE_RATE` per second, but never more than a few points per sample of the motion."""
    count = min(int(traj.duration * MEASURE_RATE) + 1, 8 * len(traj) + 4096)
    return np.linspace(traj.start, traj.end, max(count, 2))


def extreme_poses(traj: Trajectory) -> FloatArray:
    """The extreme poses of a motion, shape (K, D); see `extreme_times`."""
    return traj.at(extreme_times(traj))


def extreme_times(traj: Trajectory) -> FloatArray:
    """Times (seconds) of the extreme poses: where the motion starts, stops, turns or rests.

    These are the first and last pose, the clear minima of speed (smoothed over 0.1 s) —
    reversals, stops and pauses — and the corners: where the direction of motion turns by more
    than `CORNER_DEGREES` within ±`CORNER_SECONDS` (a zig-zag drawn at an even pace has corners
    but no dip in speed). A minimum counts when it is deeper than 0.3 of the median moving speed,
    and minima and corners lie at least 0.15 s apart, so the jitter of hand-drawn input does not
    make every sample an extreme. Computed once per motion.
    """
    known = traj.__dict__.get("_extreme_times")
    if known is None:
        known = _extreme_times(traj)
        known.flags.writeable = False
        object.__setattr__(traj, "_extreme_times", known)
    return known.copy()


def _extreme_times(traj: Trajectory) -> FloatArray:
    grid = _measure_grid(traj)
    pts = traj.at(grid)
    speed = np.linalg.norm(np.gradient(pts, grid, axis=0), axis=1)
    rate = (len(grid) - 1) / traj.duration
    size = min(max(3, int(0.1 * rate)), len(grid))
    smooth = uniform_filter1d(speed, size=size, mode="nearest")
    moving = smooth[smooth > 0.05 * smooth.mean()] if smooth.mean() > 0 else smooth
    typical = float(np.median(moving)) if moving.size else 0.0
    from scipy.signal import find_peaks  # here: importing scipy.signal takes ~1 s

    apart = max(1, int(0.15 * rate))
    minima, _ = find_peaks(-smooth, prominence=max(0.3 * typical, 1e-12), distance=apart)
    idx = np.unique(np.r_[0, minima, _corners(pts, rate, typical, apart), len(grid) - 1])
    if len(idx) > 2:  # a corner right beside a speed minimum is the same extreme
        keep = np.r_[True, np.diff(idx) >= apart // 2]
        keep[-1] = True
        idx = idx[keep]
    return grid[idx]


def _corners(pts: FloatArray, rate: float, typical: float, apart: int) -> FloatArray:
    """Grid indices where the direction of motion turns sharply while moving."""
    from scipy.signal import find_peaks

    reach = max(1, int(CORNER_SECONDS * rate))
    if len(pts) <= 2 * reach + 2 or typical <= 0:
        return np.zeros(0, dtype=int)
    before = pts[reach:-reach] - pts[: -2 * reach]  # displacement over the last CORNER_SECONDS
    after = pts[2 * reach :] - pts[reach:-reach]  # … and over the next
    nb = np.linalg.norm(before, axis=1)
    na = np.linalg.norm(after, axis=1)
    moving = np.minimum(nb, na) > 0.25 * typical * CORNER_SECONDS
    cos = np.einsum("ij,ij->i", before, after) / np.maximum(nb * na, 1e-300)
    turn = np.where(moving, 1.0 - cos, 0.0)  # 0 straight on, 2 straight back
    threshold = 1.0 - math.cos(math.radians(CORNER_DEGREES))
    peaks, _ = find_peaks(turn, height=threshold, distance=apart)
    return peaks + reach


def near_radius(traj: Trajectory) -> float:
    """Distance (space units) within which a pose counts as near an extreme pose."""
    diag = float(np.linalg.norm(np.ptp(traj.points, axis=0)))
    return NEAR_FRACTION * diag if diag > 0 else 1.0


def _sampled(traj: Trajectory) -> tuple[FloatArray, FloatArray]:
    grid = _measure_grid(traj)
    return grid, traj.at(grid)


def share_near(
    traj: Trajectory,
    poses: FloatArray,
    radius: float,
    sampled: tuple[FloatArray, FloatArray] | None = None,
) -> float:
    """Share of time (0..1) that ``traj`` spends within ``radius`` of any of ``poses``."""
    _, pts = sampled or _sampled(traj)
    distance, _ = cKDTree(poses).query(pts, distance_upper_bound=radius * (1 + 1e-12))
    return float(np.mean(np.isfinite(distance)))


def peak_speed(traj: Trajectory, sampled: tuple[FloatArray, FloatArray] | None = None) -> float:
    """Largest speed, space units per second, measured on the uniform grid."""
    grid, pts = sampled or _sampled(traj)
    return float((np.linalg.norm(np.diff(pts, axis=0), axis=1) / np.diff(grid)).max())


def _typical(spacing: FloatArray) -> float:
    """Median of the values above 5 % of their mean (the typical moving value); 0 if none."""
    mean = float(spacing.mean()) if spacing.size else 0.0
    moving = spacing[spacing > 0.05 * mean]
    return float(np.median(moving)) if mean > 0 and moving.size else 0.0


def _rest_runs(mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    edges = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    return np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)


def hold_edge_speed(traj: Trajectory) -> float:
    """Speed at hold edges: the largest spacing of a frame next to a hold, as a share of the
    typical moving spacing (1.0: the motion stops dead at full speed; an eased stop is a few %).

    Frames are those of the timing chart (`CHART_RATE`); a hold is `HOLD_FRAMES` or more frames
    in a row that move less than `REST_SPACING` of the typical spacing. The frames are laid at
    four phases (0, ¼, ½, ¾ of a frame) and the worst is reported, so where the hold falls
    between two frames does not decide the figure. NaN when the motion has no hold.
    """
    # never more frames than the other measures use (very long motions get longer frames)
    frame = max(1.0 / CHART_RATE, traj.duration / (8 * len(traj) + 4096))
    phases = [
        np.arange(traj.start + p * frame, traj.end + 1e-9, frame) for p in (0, 0.25, 0.5, 0.75)
    ]
    poses = np.split(traj.at(np.concatenate(phases)), np.cumsum([len(t) for t in phases])[:-1])
    worst = math.nan
    for t, pts in zip(phases, poses, strict=True):
        if len(t) < HOLD_FRAMES + 2:
            continue
        spacing = np.linalg.norm(np.diff(pts, axis=0), axis=1)
        typical = _typical(spacing)
        if typical <= 0:
            continue
        starts, stops = _rest_runs(spacing <= REST_SPACING * typical)
        for a, b in zip(starts.tolist(), stops.tolist(), strict=True):
            if b - a < HOLD_FRAMES:
                continue
            for edge in (a - 1, b):
                if 0 <= edge < len(spacing):
                    share = float(spacing[edge]) / typical
                    worst = share if math.isnan(worst) else max(worst, share)
    return worst


def speed_spikes(traj: Trajectory) -> float:
    """Share of frames (0..1) faster than twice the median speed of their surrounding ±0.25 s
    (the frames there are: near an end the window is cut at the end).

    Frames at `SPIKE_RATE` per second (fewer for very long motions, like the other measures);
    a frame must also move more than `REST_SPACING` of the typical speed to count, so rounding
    noise in a hold is not a spike.
    """
    count = max(min(int(traj.duration * SPIKE_RATE) + 1, 8 * len(traj) + 4096), 3)
    t = np.linspace(traj.start, traj.end, count)
    speed = np.linalg.norm(np.diff(traj.at(t), axis=0), axis=1) / np.diff(t)
    rate = (count - 1) / traj.duration
    half = min(max(1, round(SPIKE_WINDOW * rate)), len(speed))
    local = median_filter(speed, size=2 * half + 1, mode="nearest")
    # near the ends the window holds only the frames there are: padding it with the first
    # (last) frame's speed counted a start from rest as ±0.25 s of rest, so every frame of the
    # ease out of it looked like a spike
    for i in range(min(half, len(speed))):
        local[i] = np.median(speed[: i + half + 1])
        local[-1 - i] = np.median(speed[max(len(speed) - 1 - i - half, 0) :])
    floor = REST_SPACING * _typical(speed)
    return float(np.mean((speed > SPIKE_FACTOR * local) & (speed > floor)))


#: Long segments are split so that there are at most this many pieces per segment in all.
SPLIT_BUDGET = 2
#: Segments are grouped by length, each group 4× shorter than the one before, down to this many
#: groups (the last one holds every shorter segment, also the zero-length ones).
LENGTH_GROUPS = 12
#: Pairs (point, segment) measured at once; bounds the temporaries to a few tens of MB.
PAIR_BLOCK = 1 << 16


def distance_to_path(
    points: FloatArray, path: FloatArray, hint: np.ndarray | None = None
) -> FloatArray:
    """Smallest distance from each of ``points`` (M × D) to the polyline ``path`` (N × D).

    Exact, and near-linear in M + N for paths as they come (drawn, simulated, captured),
    including paths of mostly zero-length segments and paths with a far outlier:

    1. Long segments are split (the polyline stays the same; at most `SPLIT_BUDGET` × N pieces,
       so one huge segment cannot explode the count).
    2. An upper bound per point: the distance to the pieces at its nearest piece ends (k-d
       trees), and to the segments ``hint[i] − 1 … hint[i] + 1`` of ``path`` if given (the
       segment a pose came from, e.g. by its time: a tight bound makes step 3 cheap).
    3. The pieces are grouped by length (typical ones together, longer ones in groups 4× apart,
       `LENGTH_GROUPS` at most). A piece of group g with
       half-length ≤ h_g can only beat the bound b if its midpoint lies within b + h_g, so a ball
       query per group finds every candidate; each is measured exactly.
    """
    points = np.asarray(points, dtype=np.float64)
    path = np.asarray(path, dtype=np.float64)
    if len(path) == 1 or len(points) == 0:
        return np.linalg.norm(points - path[0], axis=1)
    bound = np.full(len(points), np.inf)
    if hint is not None:
        a, ab = path[:-1], np.diff(path, axis=0)
        every = np.arange(len(points))
        for shift in (-1, 0, 1):
            j = np.clip(np.asarray(hint, dtype=np.int64) + shift, 0, len(a) - 1)
            bound = np.minimum(bound, _pair_distances(points, a, ab, every, j))
    sa, sab = _split_segments(path)
    # repeated pieces (a hold is many copies of one zero-length segment) are measured once
    _, keep = np.unique(np.hstack([sa, sab]), axis=0, return_index=True)
    keep.sort()
    sa, sab = sa[keep], sab[keep]
    # 2. upper bound from the nearest piece start (and the nearest piece end)
    every = np.arange(len(points))
    _, near_start = cKDTree(sa).query(points, k=1)
    _, near_end = cKDTree(sa + sab).query(points, k=1)
    best = np.minimum.reduce(
        [
            bound,
            _pair_distances(points, sa, sab, every, np.asarray(near_start).reshape(-1)),
            _pair_distances(points, sa, sab, every, np.asarray(near_end).reshape(-1)),
        ]
    )
    # 3. every piece that could be closer, group by group
    half = np.linalg.norm(sab, axis=1) / 2
    top = float(half.max())
    if top == 0.0:
        return best
    # group 0: pieces up to twice the typical length (all of them, on most paths); longer ones
    # 4× apart, so a few long pieces do not widen the search around every point
    base = max(2.0 * float(np.median(half)), top * 4.0 ** -(LENGTH_GROUPS - 1))
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        group = np.ceil(np.log(np.maximum(half, base) / base) / np.log(4.0))
    group = np.clip(np.nan_to_num(group, nan=0.0), 0, LENGTH_GROUPS - 1).astype(int)
    mids = sa + sab / 2
    for g in np.unique(group):
        members = np.flatnonzero(group == g)
        reach = float(half[members].max())
        tree = cKDTree(mids[members])
        radius = best * (1 + 1e-12) + reach * (1 + 1e-12) + 1e-300
        for lo in range(0, len(points), 4096):
            rows = np.arange(lo, min(lo + 4096, len(points)))
            found = tree.query_ball_point(points[rows], radius[rows], return_sorted=False)
            sizes = np.fromiter(map(len, found), dtype=np.int64, count=len(found))
            if not sizes.sum():
                continue
            pi = np.repeat(rows, sizes)
            flat = np.fromiter(itertools.chain.from_iterable(found), np.int64, int(sizes.sum()))
            si = members[flat]
            for c in range(0, len(pi), PAIR_BLOCK):
                p_rows, s_rows = pi[c : c + PAIR_BLOCK], si[c : c + PAIR_BLOCK]
                d = _pair_distances(points, sa, sab, p_rows, s_rows)
                starts = np.flatnonzero(np.r_[True, p_rows[1:] != p_rows[:-1]])  # rows sorted
                who = p_rows[starts]
                best[who] = np.minimum(best[who], np.minimum.reduceat(d, starts))
    return best


def _split_segments(path: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The polyline's segments as pieces a + u·ab, long ones split (`SPLIT_BUDGET` · N at most)."""
    a, b = path[:-1], path[1:]
    ab = b - a
    length = np.linalg.norm(ab, axis=1)
    finite = length[np.isfinite(length)]
    total = float(finite.sum()) if finite.size else 0.0
    cap = max(
        2.0 * float(np.median(finite)) if finite.size else 0.0, total / (SPLIT_BUDGET * len(a))
    )
    if not cap > 0:
        return a, ab
    pieces = np.clip(np.ceil(np.minimum(length / cap, SPLIT_BUDGET * len(a))), 1, None)
    pieces = pieces.astype(np.int64)
    seg = np.repeat(np.arange(len(a)), pieces)
    start = np.concatenate([[0], np.cumsum(pieces)[:-1]])
    u0 = (np.arange(len(seg)) - np.repeat(start, pieces)) / np.repeat(pieces, pieces)
    step = 1.0 / np.repeat(pieces, pieces)
    return a[seg] + u0[:, None] * ab[seg], step[:, None] * ab[seg]


def _pair_distances(
    points: FloatArray, sa: FloatArray, sab: FloatArray, p_rows: np.ndarray, s_rows: np.ndarray
) -> FloatArray:
    """Distance from points[p_rows[i]] to piece s_rows[i] (a + u·ab, u ∈ [0, 1])."""
    p = points[p_rows]
    a = sa[s_rows]
    ab = sab[s_rows]
    denom = np.einsum("ij,ij->i", ab, ab)
    with np.errstate(invalid="ignore", divide="ignore"):
        u = np.einsum("ij,ij->i", p - a, ab) / denom
    u = np.clip(np.nan_to_num(u, nan=0.0, posinf=1.0, neginf=0.0), 0.0, 1.0)
    diff = p - (a + u[:, None] * ab)
    return np.sqrt(np.einsum("ij,ij->i", diff, diff))


def path_times(result: Trajectory, original: Trajectory, window: float = 0.25) -> FloatArray:
    """For each pose of ``result``, the time of the nearest point of ``original``'s path.

    The search is limited to segments within about ±``window`` seconds of the pose's own time, so
    a path that crosses itself does not make the match jump to the other pass. Seconds, shape
    len(result). Runs as a band: one vectorised step per segment offset, not per pose.
    """
    a = original.points[:-1]
    ab = original.points[1:] - a
    denom = np.maximum((ab * ab).sum(-1), 1e-300)
    seg_start, seg_end = original.t[:-1], original.t[1:]
    base = np.clip(np.searchsorted(seg_start, result.t, side="right") - 1, 0, len(a) - 1)
    reach = min(math.ceil(window / max(float(np.median(np.diff(original.t))), 1e-9)), 512)
    best_d2 = np.full(len(result), np.inf)
    best_t = result.t.astype(float, copy=True)
    p = result.points
    for offset in range(-reach, reach + 1):
        j = base + offset
        valid = (j >= 0) & (j < len(a))
        j = np.clip(j, 0, len(a) - 1)
        u = np.clip(((p - a[j]) * ab[j]).sum(-1) / denom[j], 0.0, 1.0)
        d2 = ((p - (a[j] + u[:, None] * ab[j])) ** 2).sum(-1)
        seg_t = seg_start[j] + u * (seg_end[j] - seg_start[j])
        better = valid & (d2 < best_d2)
        best_d2 = np.where(better, d2, best_d2)
        best_t = np.where(better, seg_t, best_t)
    return best_t


@dataclass(frozen=True)
class TimingFigures:
    """Timing figures of one result against its original (space units, seconds)."""

    duration: float
    samples: int
    share_near_extremes_before: float
    share_near_extremes_after: float
    peak_speed_before: float
    peak_speed_after: float
    path_deviation: float  # NaN: not measured yet
    runs_backwards: bool | None  # None: not measured yet
    hold_edge_speed_before: float  # share of the typical moving spacing; NaN: no hold
    hold_edge_speed_after: float
    speed_spikes_before: float  # share of frames
    speed_spikes_after: float


@dataclass(frozen=True)
class TimingReference:
    """What the figures compare against, measured once per original motion."""

    poses: FloatArray
    radius: float
    share_near_extremes: float
    peak_speed: float
    hold_edge_speed: float
    speed_spikes: float


def timing_reference(original: Trajectory) -> TimingReference:
    """Extreme poses, the "near" radius, and the original's own figures."""
    poses = extreme_poses(original)
    radius = near_radius(original)
    return TimingReference(
        poses,
        radius,
        share_near(original, poses, radius),
        peak_speed(original),
        hold_edge_speed(original),
        speed_spikes(original),
    )


def timing_figures(
    original: Trajectory,
    result: Trajectory,
    source_t: FloatArray | None = None,
    *,
    on_path: bool = False,
    reference: TimingReference | None = None,
    measure_path: bool = True,
) -> TimingFigures:
    """Measure ``result`` against ``original``: holds, speeds, spikes, distance from the path.

    Time runs backwards when the source time of some pose comes before that of the pose before
    it: ``source_t`` for a retiming method, otherwise the time of the nearest point on the
    original path (`path_times`), with a tolerance of one sample interval.

    ``on_path=True`` states that every result pose is an original pose (a pure retiming), which
    skips the distance measurement and reports 0. ``measure_path=False`` skips the distance and
    the backwards test of a method that moves poses (they are NaN and None then: "not measured
    yet", for live previews). ``reference`` (from `timing_reference`) saves re-measuring the
    original for every result.
    """
    ref = reference or timing_reference(original)
    sampled = _sampled(result)
    backwards: bool | None
    if on_path:
        deviation = 0.0
    elif measure_path:
        # hint: the segment each pose's own time (or source time) falls in
        times = result.t if source_t is None else source_t
        hint = np.searchsorted(original.t, times, side="right") - 1
        deviation = float(distance_to_path(result.points, original.points, hint).max())
    else:
        deviation = math.nan
    if source_t is not None:
        backwards = bool(np.any(np.diff(source_t) < 0))
    elif not measure_path:
        backwards = None
    else:
        tolerance = float(np.median(np.diff(original.t)))
        backwards = bool(np.any(np.diff(path_times(result, original)) < -tolerance))
    return TimingFigures(
        duration=result.duration,
        samples=len(result),
        share_near_extremes_before=ref.share_near_extremes,
        share_near_extremes_after=share_near(result, ref.poses, ref.radius, sampled),
        peak_speed_before=ref.peak_speed,
        peak_speed_after=peak_speed(result, sampled),
        path_deviation=deviation,
        runs_backwards=backwards,
        hold_edge_speed_before=ref.hold_edge_speed,
        hold_edge_speed_after=hold_edge_speed(result),
        speed_spikes_before=ref.speed_spikes,
        speed_spikes_after=speed_spikes(result),
    )
