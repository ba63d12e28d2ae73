"""Figures that describe a motion's timing, measured the same way for every method.

All shares are shares of *time* (the motion is resampled uniformly before counting), so a dense
burst of input events does not count more than a sparse stretch.
"""

from __future__ import annotations

import itertools
import math
import weakref
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from holdframe.core.peaks import find_peaks, running_median_nearest, uniform_filter_nearest
from holdframe.core.trajectory import FloatArray, Trajectory

if TYPE_CHECKING:
    from scipy.spatial import cKDTree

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
    smooth = uniform_filter_nearest(speed, size)
    moving = smooth[smooth > 0.05 * smooth.mean()] if smooth.mean() > 0 else smooth
    typical = float(np.median(moving)) if moving.size else 0.0
    apart = max(1, int(0.15 * rate))
    minima = find_peaks(-smooth, prominence=max(0.3 * typical, 1e-12), distance=apart)
    idx = np.unique(np.r_[0, minima, _corners(pts, rate, typical, apart), len(grid) - 1])
    if len(idx) > 2:  # a corner right beside a speed minimum is the same extreme
        keep = np.r_[True, np.diff(idx) >= apart // 2]
        keep[-1] = True
        idx = idx[keep]
    return grid[idx]


def _corners(pts: FloatArray, rate: float, typical: float, apart: int) -> FloatArray:
    """Grid indices where the direction of motion turns sharply while moving."""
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
    peaks = find_peaks(turn, height=threshold, distance=apart)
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
    return float(np.mean(_within(NearestPoses(poses), pts, radius * (1 + 1e-12))))


#: `NearestPoses` measures up to this many (point, pose) distances at once by brute force;
#: beyond, it builds scipy's k-d tree.
BRUTE_PAIRS = 1 << 21


class NearestPoses:
    """Distances to the nearest of a few poses, as scipy's k-d tree answers `query` (with or
    without ``distance_upper_bound``), the same values: the squares summed in the order the
    tree sums them, the bound compared with them squared, as the tree compares it.

    For the few extreme poses of a motion, brute force in numpy — importing scipy.spatial took
    0.4 s of the editor's start, for the first figure of the example; a query of more than
    `BRUTE_PAIRS` distances goes to the k-d tree, built on first need.
    """

    def __init__(self, poses: FloatArray) -> None:
        self.poses = np.asarray(poses, dtype=np.float64)
        self._tree = None

    def query(self, points: FloatArray, distance_upper_bound: float = np.inf):
        """``(distances, None)``: each point's distance to its nearest pose; ∞ where that is
        not below ``distance_upper_bound``."""
        points = np.asarray(points, dtype=np.float64)
        if len(points) * len(self.poses) > BRUTE_PAIRS:
            if self._tree is None:
                self._tree = _kd_tree(self.poses)
            return self._tree.query(points, distance_upper_bound=distance_upper_bound)[0], None
        nearest = np.empty(len(points))
        rows = max(1, BRUTE_PAIRS // (8 * max(len(self.poses), 1)))
        for a in range(0, len(points), rows):
            nearest[a : a + rows] = self._squares(points[a : a + rows]).min(axis=1)
        out = np.sqrt(nearest)
        if np.isfinite(distance_upper_bound):  # the tree compares squares, strictly
            out[~(nearest < distance_upper_bound * distance_upper_bound)] = np.inf
        return out, None

    def _squares(self, block: FloatArray) -> FloatArray:
        """Squared distances of ``block``'s points to every pose, summed in the tree's order:
        four running sums over the coordinates 4i + 0 … 4i + 3, added up, then the rest."""
        dim = self.poses.shape[1]

        def square(j: int) -> FloatArray:
            diff = block[:, j, None] - self.poses[None, :, j]
            return diff * diff

        whole = dim - dim % 4
        if whole:
            sums = [square(j) for j in range(4)]
            for j in range(4, whole):
                sums[j % 4] += square(j)
            total = ((sums[0] + sums[1]) + sums[2]) + sums[3]
        else:
            total = np.zeros((len(block), len(self.poses)))
        for j in range(whole, dim):
            total += square(j)
        return total


def _kd_tree(points: FloatArray) -> cKDTree:
    """scipy's k-d tree of ``points`` (scipy.spatial imported on first need: a slow import)."""
    from scipy.spatial import cKDTree

    return cKDTree(points)


#: `_within` measures every this many samples exactly; the path between bounds the rest.
ANCHOR_EVERY = 16


def _within(tree: cKDTree, pts: FloatArray, radius: float) -> np.ndarray:
    """Whether each of ``pts`` — consecutive samples of a motion — lies within ``radius`` of a
    point of ``tree`` (strictly closer, as a k-d tree's bounded query counts it). Exact.

    Every `ANCHOR_EVERY`-th sample's nearest distance is measured; a sample's distance differs
    from an anchor's by at most the path length between them, so most samples are settled by
    the two anchors around them, and only those the bounds leave undecided are queried. A query
    bounded by ``radius`` costs as many leaves as lie near that radius, which grows with the
    number of points (extremes) in the tree; this way the count of such queries stays small.
    """
    count = len(pts)
    anchors = np.unique(np.r_[np.arange(0, count, ANCHOR_EVERY), count - 1])
    anchor_d, _ = tree.query(pts[anchors])
    arc = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))]
    after = np.minimum(np.searchsorted(anchors, np.arange(count)), len(anchors) - 1)
    before = np.maximum(after - 1, 0)
    lower = np.full(count, -np.inf)
    upper = np.full(count, np.inf)
    for side in (before, after):
        gap = np.abs(arc - arc[anchors[side]])
        lower = np.maximum(lower, anchor_d[side] - gap)
        upper = np.minimum(upper, anchor_d[side] + gap)
    margin = 1e-9 * (radius + np.abs(anchor_d[after]) + arc[-1])  # rounding of the bounds
    near = upper < radius - margin
    unsure = np.flatnonzero(~near & (lower < radius + margin))
    if unsure.size:
        found, _ = tree.query(pts[unsure], distance_upper_bound=radius)
        near[unsure] = np.isfinite(found)
    return near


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
    local = running_median_nearest(speed, 2 * half + 1)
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
#: Candidate pieces gathered at once by the ball queries (each a Python int in scipy's lists):
#: the rows queried together shrink or grow to keep near this many, so a point inside a
#: stretch the path passes thousands of times costs memory for its own candidates only.
CANDIDATE_BLOCK = 1 << 20
#: Points measured exactly in the first step of `max_distance_to_path` (the next ones double).
DEVIATION_BATCH = 32
#: `max_distance_to_path` is exact to this share of the path's size (1 µm on a 10 cm stroke,
#: 0.01 px on a 1,000 px one: the precision the editor shows): a point whose bound is within it
#: of the largest distance measured is not measured, where the path passes the same place so
#: often that proving it would cost the square of the samples.
DEVIATION_TOLERANCE = 1e-5
#: Up to this many dimensions (sketches, rigid bodies) k-d trees find near pieces in O(log N),
#: so `max_distance_to_path` tightens bounds with the nearest pieces; in more (captures) a k-d
#: tree query costs nearly O(N), and the hinted bound is the only one.
NEAR_DIMENSIONS = 3


class PathIndex:
    """A polyline (N × D vertices) prepared for exact distance queries (`distances`).

    1. Long segments are split (the polyline stays the same; at most `SPLIT_BUDGET` × N pieces,
       so one huge segment cannot explode the count); repeated pieces (a hold is many copies of
       one zero-length segment) are kept once.
    2. A k-d tree of the pieces' midpoints gives each point an upper bound: its distance to the
       piece with the nearest midpoint (and to the hinted segments, if given).
    3. The pieces are grouped by length (typical ones together, longer ones in groups 4× apart,
       `LENGTH_GROUPS` at most), with a k-d tree of midpoints per group (the one tree, when all
       are typical): a piece of group g with half-length ≤ h_g can only beat the bound b if its
       midpoint lies within b + h_g, so a ball query per group finds every candidate; each is
       measured exactly.

    Building costs O(N log N) time and O(N · D) memory (the pieces, at most 2N, and their
    midpoints' trees), once per path.
    """

    def __init__(self, path: FloatArray) -> None:
        self.path = np.asarray(path, dtype=np.float64)
        if len(self.path) < 2:
            return
        sa, sab = _split_segments(self.path)
        keep = _distinct_rows(sa, sab)
        self.sa, self.sab = sa[keep], sab[keep]
        del sa, sab
        mids = self.sa + self.sab / 2
        self.mids = _kd_tree(mids)
        half = np.linalg.norm(self.sab, axis=1) / 2
        top = float(half.max())
        self.groups: list[tuple[np.ndarray, float, cKDTree]] = []
        if top == 0.0:  # every piece a point: the nearest midpoint is the nearest piece
            return
        # group 0: pieces up to twice the typical length (all of them, on most paths); longer
        # ones 4× apart, so a few long pieces do not widen the search around every point
        base = max(2.0 * float(np.median(half)), top * 4.0 ** -(LENGTH_GROUPS - 1))
        with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
            group = np.ceil(np.log(np.maximum(half, base) / base) / np.log(4.0))
        group = np.clip(np.nan_to_num(group, nan=0.0), 0, LENGTH_GROUPS - 1).astype(int)
        groups = np.unique(group)
        if len(groups) == 1:
            self.groups.append((np.arange(len(mids)), top, self.mids))
            return
        for g in groups:
            members = np.flatnonzero(group == g)
            self.groups.append((members, float(half[members].max()), _kd_tree(mids[members])))

    def hint_bound(self, points: FloatArray, hint: np.ndarray) -> FloatArray:
        """Each point's distance to the segments ``hint[i] − 1 … hint[i] + 1`` of the path: an
        upper bound of its distance to the path, O(D) per point."""
        path = self.path
        if len(path) < 2:
            return np.linalg.norm(points - path[0], axis=1)
        a, ab = path[:-1], np.diff(path, axis=0)
        every = np.arange(len(points))
        bound = np.full(len(points), np.inf)
        for shift in (-1, 0, 1):
            j = np.clip(np.asarray(hint, dtype=np.int64) + shift, 0, len(a) - 1)
            bound = np.minimum(bound, _pair_distances(points, a, ab, every, j))
        return bound

    def near_bound(self, points: FloatArray, k: int) -> FloatArray:
        """Each point's distance to the ``k`` pieces with the nearest midpoints: an upper bound
        of its distance to the path (tight where passes of the path overlap), O(k log N)."""
        if len(self.path) < 2:
            return np.linalg.norm(points - self.path[0], axis=1)
        k = min(k, self.mids.n)
        out = np.empty(len(points))
        step = max(1, PAIR_BLOCK // k)  # rows at a time: k × rows pairs, a few MB
        for lo in range(0, len(points), step):
            rows = points[lo : lo + step]
            _, near = self.mids.query(rows, k=k)
            near = np.asarray(near).reshape(len(rows), k)
            every = np.arange(len(rows))
            out[lo : lo + step] = np.minimum.reduce(
                [_pair_distances(rows, self.sa, self.sab, every, near[:, i]) for i in range(k)]
            )
        return out

    def distances(self, points: FloatArray, hint: np.ndarray | None = None) -> FloatArray:
        """The exact smallest distance from each of ``points`` (M × D) to the polyline."""
        points = np.asarray(points, dtype=np.float64)
        if len(self.path) == 1 or len(points) == 0:
            return np.linalg.norm(points - self.path[0], axis=1)
        bound = np.full(len(points), np.inf) if hint is None else self.hint_bound(points, hint)
        sa, sab = self.sa, self.sab
        best = np.minimum(bound, self.near_bound(points, 1))
        for members, reach, tree in self.groups:  # every piece that could be closer
            radius = best * (1 + 1e-12) + reach * (1 + 1e-12) + 1e-300
            for rows, found in _ball_queries(tree, points, radius):
                sizes = np.fromiter(map(len, found), dtype=np.int64, count=len(found))
                total = int(sizes.sum())
                if not total:
                    continue
                pi = np.repeat(rows, sizes)
                flat = np.fromiter(itertools.chain.from_iterable(found), np.int64, total)
                del found
                si = members[flat]
                for c in range(0, len(pi), PAIR_BLOCK):
                    p_rows, s_rows = pi[c : c + PAIR_BLOCK], si[c : c + PAIR_BLOCK]
                    d = _pair_distances(points, sa, sab, p_rows, s_rows)
                    starts = np.flatnonzero(np.r_[True, p_rows[1:] != p_rows[:-1]])  # sorted
                    who = p_rows[starts]
                    best[who] = np.minimum(best[who], np.minimum.reduceat(d, starts))
        return best


def _distinct_rows(*columns: FloatArray) -> np.ndarray:
    """Indices of the first copy of every distinct row of ``columns`` side by side, in order:
    O(N · D + N log N) time, O(N) memory beyond the input (each row hashed to one number and
    the hashes sorted; only rows that share a hash are compared in full)."""
    rng = np.random.default_rng(0)
    hashed = sum(c @ rng.uniform(1.0, 2.0, c.shape[1]) for c in columns)
    order = np.argsort(hashed, kind="stable")  # copies of a row: equal hashes, in row order
    sorted_hash = hashed[order]
    starts = np.r_[True, sorted_hash[1:] != sorted_hash[:-1]]
    first = order[np.maximum.accumulate(np.where(starts, np.arange(len(order)), 0))]
    copy = np.zeros(len(order), dtype=bool)
    maybe = np.flatnonzero(~starts)
    for lo in range(0, len(maybe), PAIR_BLOCK):
        k = maybe[lo : lo + PAIR_BLOCK]
        same = np.ones(len(k), dtype=bool)
        for c in columns:
            same &= np.all(c[order[k]] == c[first[k]], axis=1)
        copy[k] = same
    return np.sort(order[~copy])


#: The index of the last path measured, kept while that motion lives: a comparison measures
#: every method against the same original.
_LAST_INDEX: tuple[weakref.ref, PathIndex] | None = None


def path_index(original: Trajectory) -> PathIndex:
    """The `PathIndex` of ``original``'s path, built once per motion."""
    global _LAST_INDEX
    kept = _LAST_INDEX
    if kept is not None and kept[0]() is original:
        return kept[1]
    index = PathIndex(original.points)
    _LAST_INDEX = (weakref.ref(original), index)
    return index


def _ball_queries(tree: cKDTree, points: FloatArray, radius: FloatArray):
    """``(rows, candidates per row)`` for consecutive rows of ``points``, as many rows at a time
    as keep the candidates near `CANDIDATE_BLOCK` (one row at the least)."""
    lo, step = 0, 64
    while lo < len(points):
        rows = np.arange(lo, min(lo + step, len(points)))
        found = tree.query_ball_point(points[rows], radius[rows], return_sorted=False)
        total = sum(map(len, found))
        yield rows, found
        lo += len(rows)
        grow = CANDIDATE_BLOCK / max(total, 1) * len(rows)
        step = int(min(max(grow, 1), 4 * len(rows), 65536))


def distance_to_path(
    points: FloatArray, path: FloatArray, hint: np.ndarray | None = None
) -> FloatArray:
    """Smallest distance from each of ``points`` (M × D) to the polyline ``path`` (N × D).

    Exact, and near-linear in M + N for paths as they come (drawn, simulated, captured),
    including paths of mostly zero-length segments and paths with a far outlier (see
    `PathIndex`). ``hint[i]`` names the segment point i came from (e.g. by its time): a tight
    first bound makes the search cheap. Memory is O(M + N) plus `CANDIDATE_BLOCK` candidates.
    """
    return PathIndex(path).distances(points, hint)


def max_distance_to_path(
    points: FloatArray,
    path: FloatArray,
    hint: np.ndarray,
    *,
    tolerance: float = DEVIATION_TOLERANCE,
    index: PathIndex | None = None,
) -> float:
    """The largest distance from any of ``points`` to the polyline ``path``:
    ``distance_to_path(points, path, hint).max()`` to within ``tolerance`` × the path's size
    (its bounding-box diagonal), measuring only the points that could be the farthest.

    Every point has an upper bound: its distance to the segments its ``hint`` names (O(D) per
    point). The points with the highest bounds are measured exactly (`DEVIATION_BATCH` first);
    the largest distance measured is a floor, and a point whose bound is at most the floor
    (plus the tolerance) cannot be farther. The bounds of the points left are tightened by
    their nearest pieces (8, 32, 128 and 512 of them, in up to `NEAR_DIMENSIONS` dimensions),
    each round dropping more, and the rest measured exactly in batches that double. The value
    returned is a distance measured exactly, never more than the tolerance below the true
    largest one (0 asks for the exact largest, which may cost O(M · overlap) on a stretch the
    path passes thousands of times). A pure retiming (every pose on its own segment) is
    settled by the first batch. Memory O(M + N).
    """
    points = np.asarray(points, dtype=np.float64)
    if len(points) == 0:
        return 0.0
    hint = np.asarray(hint)
    index = index or PathIndex(path)
    slack = tolerance * float(np.linalg.norm(np.ptp(index.path, axis=0)))
    bound = index.hint_bound(points, hint)
    tighten = [8, 32, 128, 512] if points.shape[1] <= NEAR_DIMENSIONS else []
    farthest, size = 0.0, DEVIATION_BATCH
    left = np.arange(len(points))
    while left.size:
        top = left[np.argsort(-bound[left], kind="stable")[:size]]
        bound[top] = index.distances(points[top], hint[top])  # exact: at most `farthest` now
        farthest = max(farthest, float(bound[top].max()))
        left = left[bound[left] > farthest + slack]
        if tighten and left.size:
            near = index.near_bound(points[left], tighten.pop(0))
            bound[left] = np.minimum(bound[left], near)
            left = left[bound[left] > farthest + slack]
        else:
            size *= 2
    return farthest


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
    len(result). Runs as a band: one vectorised step per segment offset, not per pose, over
    `PAIR_BLOCK` poses at a time: O(M · W · D) time for W segments in the window (at most
    1,025), O(N · D) memory.
    """
    a = original.points[:-1]
    ab = original.points[1:] - a
    denom = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300)
    seg_start, seg_end = original.t[:-1], original.t[1:]
    base = np.clip(np.searchsorted(seg_start, result.t, side="right") - 1, 0, len(a) - 1)
    reach = min(math.ceil(window / max(float(np.median(np.diff(original.t))), 1e-9)), 512)
    out = result.t.astype(float, copy=True)
    points = result.points
    for lo in range(0, len(out), PAIR_BLOCK):
        p, rows = points[lo : lo + PAIR_BLOCK], base[lo : lo + PAIR_BLOCK]
        best_d2 = np.full(len(p), np.inf)
        best_t = out[lo : lo + PAIR_BLOCK]
        for offset in range(-reach, reach + 1):
            j = rows + offset
            valid = (j >= 0) & (j < len(a))
            j = np.clip(j, 0, len(a) - 1)
            diff = p - a[j]
            along = np.einsum("ij,ij->i", diff, ab[j])
            u = np.clip(along / denom[j], 0.0, 1.0)
            # |diff − u·ab|², expanded: one temporary of the rows' size instead of four
            d2 = np.einsum("ij,ij->i", diff, diff) - 2 * u * along + u * u * denom[j]
            better = valid & (d2 < best_d2)
            best_d2[better] = d2[better]
            best_t[better] = seg_start[j[better]] + u[better] * (
                seg_end[j[better]] - seg_start[j[better]]
            )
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
        deviation = max_distance_to_path(
            result.points, original.points, hint, index=path_index(original)
        )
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
