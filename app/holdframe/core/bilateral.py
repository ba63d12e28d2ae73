"""The animation bilateral filter (Kwon & Lee 2011): a bilateral filter over *time*.

For every time t the filter averages the neighbouring times s, each weighted by how close it is
in time, Gσs(t − s), and by how close its pose is, Gσv(‖x(t) − x(s)‖):

    t'(t) = Σ_s Gσs(t − s) Gσv(‖x(t) − x(s)‖) s  /  Σ_s Gσs(t − s) Gσv(‖x(t) − x(s)‖)
    x̃(t)  = x(t'(t))

Where the motion lingers, many neighbours share the pose, so t' is pulled toward those moments:
the retimed motion slows in, holds and slows out, and every pose it shows is an original pose.

Implementation notes:

* The sum runs on a uniform time grid (step h) laid over the piecewise-linear motion. The sum is
  then a quadrature of the integral form of Eq. (2), so irregular input timestamps give the same
  warp as a uniform sampling of the same motion (property P7).
* The poses are mirrored at both ends (times keep running linearly). At the first and last time
  the neighbourhood is then symmetric, so t'(start) = start and t'(end) = end (P2); with σv → ∞
  the filter is an ordinary Gaussian average of a linear function, the identity (P4).
* Eq. (2) can run backwards (large σs, paths that revisit a pose). The warp is clipped to
  [start, end] and projected onto non-decreasing functions by isotonic regression (P3).
* Work is O(N·W·D) with W = 2K + 1 taps, K = ⌈3σs/h⌉. The pose distance for offset k is shared
  by the +k and −k taps, and memory stays O(N·D): rows are processed in blocks.

Beyond the paper, with ``ease`` > 0 (the default; ``ease`` = 0 is the paper's filter exactly as
Holdframe had it before):

* The ends are point-reflected (the motion continues through its first and last pose), not
  mirrored: a mirror makes every start and end look like a reversal and holds it, however fast
  the motion moves there (a looping wave stutters at its seam). t'(start) = start still holds.
* The pose distance also counts the path between the two poses, PATH_GATE · |S(t) − S(s)| with S
  the arc length: a later pass through the same pose (a loop, a return, the next cycle) is not
  the same moment, so a long σs reaches further instead of mixing cycles.
* The spacing is eased into and out of every hold (`ease_warp`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from holdframe.core.errors import HoldframeError
from holdframe.core.limits import (
    DEFAULT_EASE,
    MAX_EASE,
    MAX_PASSES,
    MAX_STRENGTH,
    SIGMA_S_MAX,
    SIGMA_S_MIN,
    SIGMA_V_MAX,
    SIGMA_V_MIN,
)
from holdframe.core.pair_cache import (
    PairDistances,
    grid_distances,
    kept_distances,
    offset_squared_distances,
    pose_columns,
)
from holdframe.core.trajectory import FloatArray, ResampledTrajectory, Trajectory

#: Grid points × dimensions processed together; bounds the temporaries (and keeps them in cache).
BLOCK_ELEMENTS = 1 << 16
#: The internal grid never has more than this many points per input sample (plus a margin).
MAX_GRID_PER_SAMPLE = 8
# MAX_PASSES, MAX_STRENGTH, MAX_EASE and DEFAULT_EASE are defined in core.limits (and still
# importable from here).
#: Upper bound of taps on each side; σs much longer than the motion gains nothing past this.
MAX_HALF_WINDOW = 4096
#: A reach 3σs longer than this many input samples coarsens the grid (by a power of two, see
#: `grid_step`), so the kernel spans at most this many grid points on each side.
MAX_KERNEL_OFFSETS = 256
#: Automatic σv is the distance the motion covers at its typical moving speed in this time (s).
SIGMA_V_TIME = 0.075
#: Weight of the path length between two poses in their distance (with ease on).
PATH_GATE = 0.25
#: The ease kernel is a Gaussian cut at this many σe (the hold it protects erodes exactly that far).
EASE_TRUNCATE = 2.5
#: A pose rests while it moves slower than this share of the typical moving speed.
REST_FRACTION = 1e-3
#: Shortest drawn pause the ease keeps as a hold, seconds (one frame at 24 fps).
MIN_HOLD = 1 / 24
#: A move next to a hold is played at most this many times faster to make room for the ease.
MAX_SQUEEZE = 4.0


@dataclass(frozen=True)
class FilterParams:
    """What the user sets.

    Attributes:
        sigma_s: temporal reach of a hold, seconds (`SIGMA_S_MIN` … `SIGMA_S_MAX`).
        sigma_v: which poses count as "the same pose", space units (`SIGMA_V_MIN` …
            `SIGMA_V_MAX`), or None for automatic (typical moving speed · 75 ms, see
            `auto_sigma_v`).
        passes: how many times the filter is applied (≥ 1); more passes, stronger holds.
        strength: blend α of the warp, t + α·(t' − t); 0 is the identity, 1 the full filter,
            up to 2 to exaggerate (the result is kept monotone).
        ease: σe, seconds (0 … `MAX_EASE`): how long the motion takes to slow into a hold and
            speed out of it (`ease_warp`). 0 is the paper's filter as Holdframe had it before.
    """

    sigma_s: float = 0.15
    sigma_v: float | None = None
    passes: int = 1
    strength: float = 1.0
    ease: float = DEFAULT_EASE

    def __post_init__(self) -> None:
        check_positive("sigma_s", self.sigma_s)
        check_range("sigma_s", self.sigma_s, SIGMA_S_MIN, SIGMA_S_MAX, " s")
        if self.sigma_v is not None:
            check_positive("sigma_v", self.sigma_v)
            check_range("sigma_v", self.sigma_v, SIGMA_V_MIN, SIGMA_V_MAX)
        if isinstance(self.passes, bool) or not isinstance(self.passes, int | np.integer):
            raise HoldframeError(f"passes: must be a whole number, got {self.passes!r}")
        if not 1 <= self.passes <= MAX_PASSES:
            raise HoldframeError(f"passes: must be between 1 and {MAX_PASSES}, got {self.passes}")
        strength = self.strength
        if isinstance(strength, bool) or not isinstance(strength, int | float | np.floating):
            raise HoldframeError(f"strength: must be a number, got {strength!r}")
        if not 0.0 <= strength <= MAX_STRENGTH:  # (NaN fails this too)
            raise HoldframeError(
                f"strength: must be between 0 and {MAX_STRENGTH:g}, got {self.strength!r}"
            )
        ease = self.ease
        if isinstance(ease, bool) or not isinstance(ease, int | float | np.floating):
            raise HoldframeError(f"ease: must be a number of seconds, got {ease!r}")
        if not (math.isfinite(ease) and 0.0 <= ease <= MAX_EASE):
            raise HoldframeError(f"ease: must be between 0 and {MAX_EASE:g} s, got {ease!r}")


def check_positive(name: str, value: object) -> None:
    """Raise `HoldframeError` unless ``value`` is a finite number > 0."""
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating):
        raise HoldframeError(f"{name}: must be a number, got {value!r}")
    if isinstance(value, int) and abs(value) > 1e308:
        raise HoldframeError(f"{name}: {str(value)[:12]}… is beyond the range of numbers")
    if not math.isfinite(value) or value <= 0:
        raise HoldframeError(f"{name}: must be a positive finite number, got {value!r}")


def check_range(name: str, value: float, low: float, high: float, unit: str = "") -> None:
    """Raise `HoldframeError` unless ``low <= value <= high`` (the message names the range)."""
    if not low <= value <= high:
        raise HoldframeError(f"{name}: must be between {low:g} and {high:g}{unit}, got {value:g}")


@dataclass(frozen=True)
class RetimeResult:
    """The filter's output.

    Attributes:
        original: the input motion.
        retimed: the retimed motion at the original sample times: points x(t'(t)).
        source_t: t'(t) at the original sample times, seconds.
        grid_t, grid_warp: the warp on the internal uniform grid, seconds (finer than needed for
            plotting; `warp` interpolates it).
        params: the parameters used, with ``sigma_v`` resolved to the number used.
    """

    original: Trajectory
    retimed: Trajectory
    source_t: FloatArray
    grid_t: FloatArray
    grid_warp: FloatArray
    params: FilterParams = field(default_factory=FilterParams)

    def warp(self, times: ArrayLike) -> FloatArray:
        """t'(t) at arbitrary times (seconds): the original time whose pose is shown at t."""
        q = np.atleast_1d(np.asarray(times, dtype=np.float64))
        return np.interp(q, self.grid_t, self.grid_warp)

    def retimed_at(self, times: ArrayLike) -> FloatArray:
        """Retimed poses x(t'(t)) at arbitrary times, shape (M, D)."""
        return self.original.at(self.warp(times))

    at = retimed_at  # the interface every method's result shares (see core.methods)

    @property
    def motion(self) -> Trajectory:
        """The retimed motion at the original sample times."""
        return self.retimed


def grid_step(traj: Trajectory, sigma_s: float) -> float:
    """Step h (seconds) of the internal grid for ``traj`` and temporal reach ``sigma_s``.

    Fine enough to resolve both the input samples (the median interval) and the kernel (at
    least 12 taps per σs), but never more than a few grid points per input sample. A long reach
    takes a coarser grid: the step doubles until the kernel's 3σs spans at most
    `MAX_KERNEL_OFFSETS` steps (still 42 or more taps per σs). The cost of a change grows with
    the offsets, and a σs of seconds on a 120 Hz capture would span thousands (4 s a change at
    σs = 4 s on a one-minute capture, 24 s at 10 s); in powers of two, a σs drag changes the
    grid only at a few steps, and the kept distances of each grid serve the rest.
    """
    h = min(traj.median_interval(), sigma_s / 12.0)
    coarsest_needed = 3.0 * sigma_s / MAX_KERNEL_OFFSETS
    if coarsest_needed > h:
        h *= 2.0 ** math.ceil(math.log2(coarsest_needed / h) - 1e-9)
    floor = traj.duration / (MAX_GRID_PER_SAMPLE * len(traj) + 1024)
    return max(h, floor)


def uniform_grid(traj: Trajectory, h: float) -> FloatArray:
    """Uniform times from start to end with step close to ``h``, ends included exactly."""
    count = max(math.ceil(traj.duration / h - 1e-9), 1) + 1
    grid = np.linspace(traj.start, traj.end, count)
    grid[-1] = traj.end
    return grid


def auto_sigma_v(traj: Trajectory, sigma_s: float) -> float:
    """The data-derived σv: typical moving speed · `SIGMA_V_TIME` (75 ms), space units.

    σv is a pose scale: how far apart two poses may be and still count as the same pose. It does
    not depend on σs, so a longer σs reaches further without also blurring which poses are alike
    (with σv ∝ σs, as before, a growing σs made every pose look alike and weakened the holds).
    At the default σs = 0.15 s it equals the former rule, 0.5 · typical speed · σs.

    The typical speed is the median over the time the motion moves (on a uniform grid, so a dense
    cluster of input events does not count more than a sparse one; holds are left out, so a
    motion that rests a lot still gets a σv that suits its movement). A motion that never moves
    gets 1.0 (the value then does not matter). ``sigma_s`` is not used (kept for callers). The
    value is kept within `SIGMA_V_MIN` … `SIGMA_V_MAX`.
    """
    grid = uniform_grid(traj, grid_step(traj, 2 * SIGMA_V_TIME))
    cached = grid_distances(traj, grid)  # kept per motion and grid, and so is the value
    if cached.auto_sigma_v is None:
        speed = cached.speeds()
        mean = traj.length() / traj.duration
        if mean <= 0.0:
            cached.auto_sigma_v = 1.0
        else:
            moving = speed[speed > 0.05 * mean]
            typical = float(np.median(moving)) if moving.size else mean
            # kept within the σv range (so it is a value a file and the panel can hold)
            cached.auto_sigma_v = min(max(typical * SIGMA_V_TIME, SIGMA_V_MIN), SIGMA_V_MAX)
    return cached.auto_sigma_v


def _half_window(h: float, sigma_s: float) -> int:
    """Offsets k the kernel reaches on a grid of step ``h``: 3σs, at most `MAX_HALF_WINDOW`."""
    return min(math.ceil(3.0 * sigma_s / h - 1e-9), MAX_HALF_WINDOW)


def _temporal_taps(half: int, h: float, sigma_s: float) -> FloatArray:
    """Gσs(k·h) for k = 1 … ``half`` (the k = 0 tap is 1)."""
    return np.exp(-0.5 * (np.arange(1, half + 1) * h / sigma_s) ** 2)


def _bilateral_weights(
    poses: FloatArray,
    h: float,
    sigma_s: float,
    sigma_v: float,
    distances: PairDistances | None = None,
) -> Iterator[tuple[int, int, int, FloatArray, FloatArray]]:
    """The bilateral weights on a uniform grid, block by block, offset by offset.

    ``poses`` is the motion on the grid, shape (M, D), mirrored at both ends. For each block of
    grid points [a, a + n) and each offset k = 1 … K, yields ``(a, n, k, forward, backward)``:
    forward[j] = w(a+j, a+j+k) and backward[j] = w(a+j, a+j−k), with
    w(i, j) = Gσs((i − j)·h) · Gσv(‖x_i − x_j‖). The k = 0 weight is 1. The pose distance of a
    pair is computed once and serves both of its taps.

    ``distances`` (`pair_cache.PairDistances` of these same poses) supplies the squared
    distances instead of computing them: then all M points form one block, and only the
    exponentials are left per pair (same values either way).
    """
    m, dim = poses.shape
    half = _half_window(h, sigma_s)
    if half < 1:
        return
    taps = _temporal_taps(half, h, sigma_s)
    inv_two_var = -0.5 / (sigma_v * sigma_v)
    if distances is not None and distances.fits(half):
        # one buffer for every offset (the caller uses each yield before asking for the next):
        # the same operations as below, without allocating M + k values per offset
        buffer = np.empty(m + half)
        for k, table in enumerate(distances.tables(half), start=1):
            w = buffer[: m + k]
            np.multiply(table, inv_two_var, out=w)
            np.exp(w, out=w)
            w *= taps[k - 1]
            yield 0, m, k, w[k:], w[:m]
        return
    padded = _mirror_pad(poses, half)
    columns = pose_columns(padded)
    block = max(1024, BLOCK_ELEMENTS // dim)
    for a in range(0, m, block):
        n = min(a + block, m) - a
        for k in range(1, half + 1):
            # w[j] is the weight of the pair (a−k+j, a+j), j = 0 .. n+k−1 (padded: + half)
            w = offset_squared_distances(padded, columns, a + half - k, k, n)
            w *= inv_two_var
            np.exp(w, out=w)
            w *= taps[k - 1]
            yield a, n, k, w[k:], w[:n]


def _bilateral_offsets(
    poses: FloatArray,
    h: float,
    sigma_s: float,
    sigma_v: float,
    distances: PairDistances | None = None,
) -> FloatArray:
    """Eq. (2) on a uniform grid: the weighted mean time offset (seconds) at every grid point.

    Returns Σ_k w_k·k·h / Σ_k w_k for each point (the times run on linearly past both ends).
    ``distances`` optionally holds the poses' cached pair distances (see `_bilateral_weights`).
    """
    m = len(poses)
    half = _half_window(h, sigma_s)
    combined = (
        distances.range_sums(half, sigma_v)
        if distances is not None and half >= 1 and distances.fits(half)
        else None
    )
    if combined is not None:
        # the same sums as below, ordered as two matrix–vector products over the offsets; einsum,
        # not BLAS: BLAS splits them over threads, and with a worker process busy on the other
        # core one product took 10–20 ms instead of 0.3
        sums, diffs = combined
        taps = _temporal_taps(half, h, sigma_s).astype(sums.dtype)
        num = np.einsum("k,km->m", taps, diffs).astype(np.float64)
        return num / (1.0 + np.einsum("k,km->m", taps, sums)) * h
    num = np.zeros(m)
    den = np.ones(m)  # the k = 0 tap has weight 1
    scratch = np.empty(m)
    for a, n, k, forward, backward in _bilateral_weights(poses, h, sigma_s, sigma_v, distances):
        den[a : a + n] += forward
        den[a : a + n] += backward
        diff = np.subtract(forward, backward, out=scratch[:n])
        diff *= k  # k · (forward − backward), as one expression would, without temporaries
        num[a : a + n] += diff
    return num / den * h


def bilateral_values(
    poses: FloatArray,
    values: FloatArray,
    h: float,
    sigma_s: float,
    sigma_v: float,
    distances: PairDistances | None = None,
) -> FloatArray:
    """Eq. (1), the image bilateral filter, on a uniform grid: averaged ``values`` (M × V).

    Weighted by the same kernel as the animation filter (time and pose distance), but averaging
    the values themselves, mirrored at both ends like the poses. With ``values = poses`` this is
    the image bilateral filter applied to a motion: it slows at extremes too, but the averaged
    poses leave the drawn path. ``distances``: the poses' cached pair distances, if any.
    """
    m = len(poses)
    half = _half_window(h, sigma_s)
    padded = _mirror_pad(values, max(half, 1))
    offset = max(half, 1)
    num = values.astype(np.float64, copy=True)
    den = np.ones(m)
    for a, n, k, forward, backward in _bilateral_weights(poses, h, sigma_s, sigma_v, distances):
        rows = slice(a, a + n)
        den[rows] += forward
        den[rows] += backward
        num[rows] += forward[:, None] * padded[offset + a + k : offset + a + k + n]
        num[rows] += backward[:, None] * padded[offset + a - k : offset + a - k + n]
    return num / den[:, None]


def _mirror_pad(poses: FloatArray, half: int) -> FloatArray:
    """Mirror ``poses`` about both ends as often as needed to add ``half`` rows on each side."""
    m = len(poses)
    if m == 1:
        return np.repeat(poses, 2 * half + 1, axis=0)
    period = 2 * (m - 1)
    idx = np.arange(-half, m + half) % period
    idx = np.where(idx >= m, period - idx, idx)
    return poses[idx]


def monotone_warp(warp: FloatArray, start: float, end: float) -> FloatArray:
    """Clip ``warp`` to [start, end] and make it non-decreasing, ends pinned exactly.

    Clipping first matters: isotonic regression pools neighbouring values, and after the clip no
    pool can pull the first value below ``start`` or the last above ``end``.
    """
    out = np.clip(warp, start, end)
    if np.any(np.diff(out) < 0):
        # pooled means can round a hair past the bounds; clipping again keeps the order
        from scipy.optimize import isotonic_regression  # on first need: a slow import

        out = np.clip(isotonic_regression(out).x, start, end)
    out[0] = start
    out[-1] = end
    return out


def _point_pad(values: FloatArray, half: int) -> FloatArray:
    """``values`` (M × D) continued ``half`` rows past both ends by point reflection.

    Row −k is 2·v₀ − v_k and row M−1+k is 2·v_end − v_{M−1−k}: the motion runs on through its
    first and last pose (repeated, with the drift that implies, for very short motions).
    """
    m = len(values)
    if m == 1:
        return np.repeat(values, 2 * half + 1, axis=0)
    out = np.empty((m + 2 * half, values.shape[1]))
    out[half : half + m] = values
    if half == 0:
        return out
    period = 2 * (m - 1)
    q, r = np.divmod(np.r_[np.arange(-half, 0), np.arange(m, m + half)], period)
    first, last = values[0], values[-1]
    inside = (r <= m - 1)[:, None]
    base = np.where(
        inside, values[np.minimum(r, m - 1)], 2 * last - values[np.clip(period - r, 0, m - 1)]
    )
    rows = base + (2 * q)[:, None] * (last - first)
    out[:half] = rows[:half]
    out[half + m :] = rows[half:]
    return out


def _point_offsets(
    poses: FloatArray,
    h: float,
    sigma_s: float,
    sigma_v: float,
    distances: PairDistances | None = None,
) -> FloatArray:
    """`_bilateral_offsets` with the poses point-reflected at both ends instead of mirrored.

    ``distances``: the cached pair distances of these poses, point-reflected (same values).
    """
    half = _half_window(h, sigma_s)
    if half < 1:
        return np.zeros(len(poses))
    if distances is not None and distances.fits(half):
        return _bilateral_offsets(poses, h, sigma_s, sigma_v, distances)
    padded = _point_pad(poses, half)
    return _bilateral_offsets(padded, h, sigma_s, sigma_v)[half : half + len(poses)]


def _gated_poses(traj: Trajectory) -> Callable[[FloatArray], FloatArray]:
    """Poses at given times with one more coordinate, `PATH_GATE` · arc length (space units).

    The distance of two poses then grows with the path travelled between them, so a later pass
    through the same place is not taken for the same moment.
    """
    arc = traj.arc_length()

    def poses(times: FloatArray) -> FloatArray:
        return np.column_stack([traj.at(times), PATH_GATE * np.interp(times, traj.t, arc)])

    return poses


def _runs(mask: NDArray[np.bool_]) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """Start and stop (exclusive) indices of the runs of True in ``mask``."""
    edges = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    return np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)


def _make_room_for_holds(
    spacing: FloatArray,
    traj: Trajectory,
    arc: FloatArray,
    grid: FloatArray,
    warp: FloatArray,
    reach: float,
) -> FloatArray:
    """The output arc length ``spacing`` (on ``grid``) with every drawn hold widened by what the
    ease will take from it, so that after easing each hold lasts at least as long as drawn.

    A hold is a run of the grid where the output rests (slower than `REST_FRACTION` of its typical
    moving speed) on a pose where the original rested for at least `MIN_HOLD`. The ease kernel
    eats exactly ``reach`` seconds into each side of a hold that borders motion, so each such
    side is first widened by ``reach`` (and by what the hold lacks of its drawn length, should the
    filter have shortened it): after easing the hold lasts as long as the filter made it, and
    never less than drawn. The time comes from the neighbouring moves, which are played
    proportionally faster (at most `MAX_SQUEEZE` times), so their own timing — slow parts and
    all — keeps its shape.
    """
    m = len(grid)
    duration = traj.duration
    speed = np.diff(spacing) / np.diff(grid)
    mean = float(arc[-1]) / duration
    moving = speed[speed > 0.05 * mean]
    typical = float(np.median(moving)) if moving.size else mean
    starts, stops = _runs(speed <= REST_FRACTION * typical)
    step = float(grid[1] - grid[0])
    tol = REST_FRACTION * typical * step
    holds = []  # [first grid index, last grid index, room wanted before, room wanted after]
    for i0, i1 in zip(starts.tolist(), stops.tolist(), strict=True):
        level = np.interp(warp[[i0, i1]], traj.t, arc)
        j0 = int(np.searchsorted(arc, level[0] - tol, "left"))
        j1 = int(np.searchsorted(arc, level[1] + tol, "right")) - 1
        drawn = float(traj.t[j1] - traj.t[j0]) if j1 > j0 else 0.0
        sides = (i0 > 0) + (i1 < m - 1)
        if drawn < MIN_HOLD or sides == 0:
            continue
        # one grid step more: the kernel works on grid points, the widened edges fall between
        room = reach + step + max(0.0, drawn - (grid[i1] - grid[i0])) / sides
        holds.append([i0, i1, room if i0 > 0 else 0.0, room if i1 < m - 1 else 0.0])
    if not holds:
        return spacing
    # each move between two holds (or a hold and an end) gives up at most 1 − 1/MAX_SQUEEZE
    for k in range(len(holds) + 1):
        lo = grid[holds[k - 1][1]] if k > 0 else grid[0]
        hi = grid[holds[k][0]] if k < len(holds) else grid[-1]
        give = (holds[k - 1][3] if k > 0 else 0.0) + (holds[k][2] if k < len(holds) else 0.0)
        limit = (hi - lo) * (1.0 - 1.0 / MAX_SQUEEZE)
        if give > limit:
            scale = limit / give
            if k > 0:
                holds[k - 1][3] *= scale
            if k < len(holds):
                holds[k][2] *= scale
    new_t, old_t = [grid[0]], [grid[0]]
    for i0, i1, before, after in holds:
        for new, old in ((grid[i0] - before, grid[i0]), (grid[i1] + after, grid[i1])):
            if old_t[-1] < old < grid[-1]:
                new_t.append(new)
                old_t.append(old)
    new_t.append(grid[-1])
    old_t.append(grid[-1])
    return np.interp(np.interp(grid, new_t, old_t), grid, spacing)


def _smooth_point_reflected(values: FloatArray, sigma: float, radius: int) -> FloatArray:
    """Gaussian of ``sigma`` samples cut at ``radius``, values point-reflected at both ends.

    A straight line stays exactly a straight line, and the first and last values are kept.
    """
    taps = np.exp(-0.5 * (np.arange(-radius, radius + 1) / sigma) ** 2)
    taps /= taps.sum()
    padded = _point_pad(values[:, None], radius)[:, 0]
    if radius > 64:
        from scipy.signal import oaconvolve  # on first need: a slow import

        return oaconvolve(padded, taps, mode="valid")
    return np.convolve(padded, taps, mode="valid")


def ease_warp(traj: Trajectory, grid: FloatArray, warp: FloatArray, sigma_e: float) -> FloatArray:
    """Ease the warp ``warp`` (t' on the uniform ``grid``) into and out of every hold.

    The spacing of the retimed motion is its arc length as a function of output time,
    s(t) = S(t'(t)) with S the original's arc length: non-decreasing, flat where it holds. It is
    smoothed by a Gaussian of width ``sigma_e`` seconds (cut at `EASE_TRUNCATE` σe, point-reflected
    at both ends so the first and last pose stay put), and mapped back to original times through
    S: t''(t) = S⁻¹(s̃(t)). The result is again a warp of the original, so every pose stays on the
    path and time never runs backwards; a stop that was abrupt now slows in over a few frames,
    and isolated speed spikes (from noise in the pose distances or plateaus of the monotone
    projection) are smoothed away. Before smoothing, each drawn hold is widened by what the
    smoothing will take from it (`_make_room_for_holds`), so no hold ends up shorter than drawn.
    """
    arc = traj.arc_length()
    total = float(arc[-1])
    m = len(grid)
    if sigma_e <= 0 or m < 3 or not total > 0:
        return warp
    h = (grid[-1] - grid[0]) / (m - 1)
    radius = int(EASE_TRUNCATE * sigma_e / h + 0.5)
    if radius < 1:
        return warp
    # arc length that creeps by a hair while resting: strictly increasing, so S⁻¹ is one-valued
    # and walks through a rest at the pace the warp gave it
    arc_up = arc + (1e-9 * total / traj.duration) * (traj.t - traj.start)
    spacing = np.interp(warp, traj.t, arc_up)
    spacing = _make_room_for_holds(spacing, traj, arc, grid, warp, radius * h)
    smooth = _smooth_point_reflected(spacing, sigma_e / h, radius)
    smooth = np.clip(np.maximum.accumulate(smooth), arc_up[0], arc_up[-1])
    return monotone_warp(np.interp(smooth, arc_up, traj.t), traj.start, traj.end)


def prepare_pairs(traj: Trajectory, params: FilterParams, sigma_s: float) -> None:
    """Compute ahead what `retime` keeps for ``traj`` (`core.pair_cache`), for any σs up to
    ``sigma_s`` (seconds) with ``params``' ease, so a later change of σs finds it computed.

    Meant for a background thread: it is safe from any thread, and its work is numpy arithmetic
    that mostly runs without the GIL. Does nothing when the distances would not be kept.
    """
    sigma_s = float(sigma_s)
    grid = uniform_grid(traj, grid_step(traj, sigma_s))
    h = float(grid[1] - grid[0])
    eased = params.ease > 0
    kind = "point-gated" if eased else "mirror"
    cached = grid_distances(traj, grid, kind, _gated_poses(traj) if eased else traj.at)
    half = _half_window(h, sigma_s)
    if half >= 1 and cached.fits(half):
        cached.tables(half)


def pairs_kept(traj: Trajectory, params: FilterParams) -> bool:
    """Whether `retime` would find its first pass's pair distances kept (`core.pair_cache`),
    so that it computes no pose distance (computes nothing itself)."""
    grid = uniform_grid(traj, grid_step(traj, params.sigma_s))
    h = float(grid[1] - grid[0])
    half = _half_window(h, params.sigma_s)
    kept = kept_distances(traj, grid, "point-gated" if params.ease > 0 else "mirror")
    return half < 1 or (kept is not None and kept.fits(half) and kept.has(half))


def retime(traj: Trajectory, params: FilterParams | None = None) -> RetimeResult:
    """Re-time ``traj`` with the animation bilateral filter.

    Each pass filters the motion produced by the previous one; the warps compose, so the result is
    always x(t'(t)) of the original motion. With ``ease`` > 0 the passes use point-reflected ends
    and path-gated pose distances, and the composed warp is eased (`ease_warp`). Strength then
    blends the warp with the identity.
    """
    params = params or FilterParams()
    sigma_v = params.sigma_v if params.sigma_v is not None else auto_sigma_v(traj, params.sigma_s)
    grid = uniform_grid(traj, grid_step(traj, params.sigma_s))
    h = float(grid[1] - grid[0])
    eased = params.ease > 0
    poses_at = _gated_poses(traj) if eased else traj.at
    offsets_of = _point_offsets if eased else _bilateral_offsets
    warp = grid.copy()
    # the first pass's poses and pair distances are kept per motion (core.pair_cache)
    kind = "point-gated" if eased else "mirror"
    cached = grid_distances(traj, grid, kind, poses_at)
    current = cached.poses
    for n in range(params.passes):
        first = cached if n == 0 else None
        offsets = offsets_of(current, h, params.sigma_s, sigma_v, first)
        step_warp = monotone_warp(grid + offsets, traj.start, traj.end)
        # t'_total(t) = t'_prev(t'_this(t)); the first pass's t'_prev is the identity
        warp = step_warp if n == 0 else np.interp(step_warp, grid, warp)
        if n + 1 < params.passes:
            current = poses_at(warp)
    if eased:
        warp = ease_warp(traj, grid, warp, params.ease)
    if params.strength != 1.0:
        warp = monotone_warp(grid + params.strength * (warp - grid), traj.start, traj.end)
    source_t = np.interp(traj.t, grid, warp)
    retimed = ResampledTrajectory(traj.t, traj, source_t)  # poses computed when first read
    used = replace(params, sigma_v=float(sigma_v))
    return RetimeResult(traj, retimed, source_t, grid, warp, used)
