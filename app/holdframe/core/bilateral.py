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
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import isotonic_regression

from holdframe.core.errors import HoldframeError
from holdframe.core.limits import (
    MAX_PASSES,
    MAX_STRENGTH,
    SIGMA_S_MAX,
    SIGMA_S_MIN,
    SIGMA_V_MAX,
    SIGMA_V_MIN,
)
from holdframe.core.pair_cache import PairDistances, grid_distances
from holdframe.core.trajectory import FloatArray, ResampledTrajectory, Trajectory

#: Grid points × dimensions processed together; bounds the temporaries (and keeps them in cache).
BLOCK_ELEMENTS = 1 << 16
#: The internal grid never has more than this many points per input sample (plus a margin).
MAX_GRID_PER_SAMPLE = 8
# MAX_PASSES and MAX_STRENGTH are defined in core.limits and still importable from here.
#: Upper bound of taps on each side; σs much longer than the motion gains nothing past this.
MAX_HALF_WINDOW = 4096


@dataclass(frozen=True)
class FilterParams:
    """What the user sets.

    Attributes:
        sigma_s: temporal reach of a hold, seconds (`SIGMA_S_MIN` … `SIGMA_S_MAX`).
        sigma_v: which poses count as "the same pose", space units (`SIGMA_V_MIN` …
            `SIGMA_V_MAX`), or None for automatic (0.5 · median speed · σs, see `auto_sigma_v`).
        passes: how many times the filter is applied (≥ 1); more passes, stronger holds.
        strength: blend α of the warp, t + α·(t' − t); 0 is the identity, 1 the full filter,
            up to 2 to exaggerate (the result is kept monotone).
    """

    sigma_s: float = 0.15
    sigma_v: float | None = None
    passes: int = 1
    strength: float = 1.0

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
    least 12 taps per σs), but never more than a few grid points per input sample.
    """
    steps = np.diff(traj.t)
    h = min(float(np.median(steps)), sigma_s / 12.0)
    floor = traj.duration / (MAX_GRID_PER_SAMPLE * len(traj) + 1024)
    return max(h, floor)


def uniform_grid(traj: Trajectory, h: float) -> FloatArray:
    """Uniform times from start to end with step close to ``h``, ends included exactly."""
    count = max(math.ceil(traj.duration / h - 1e-9), 1) + 1
    grid = np.linspace(traj.start, traj.end, count)
    grid[-1] = traj.end
    return grid


def auto_sigma_v(traj: Trajectory, sigma_s: float) -> float:
    """The data-derived σv: 0.5 · typical speed · σs, space units.

    The typical speed is the median over the time the motion moves (on a uniform grid, so a dense
    cluster of input events does not count more than a sparse one; holds are left out, so a
    motion that rests a lot still gets a σv that suits its movement). A motion that never moves
    gets 1.0 (the value then does not matter). The value is kept within
    `SIGMA_V_MIN` … `SIGMA_V_MAX`.
    """
    grid = uniform_grid(traj, grid_step(traj, sigma_s))
    speed = grid_distances(traj, grid).speeds()  # kept per motion and grid
    mean = traj.length() / traj.duration
    if mean <= 0.0:
        return 1.0
    moving = speed[speed > 0.05 * mean]
    typical = float(np.median(moving)) if moving.size else mean
    # kept within the σv range (so it is a value a file and the panel can hold)
    return min(max(0.5 * typical * sigma_s, SIGMA_V_MIN), SIGMA_V_MAX)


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
    half = min(math.ceil(3.0 * sigma_s / h - 1e-9), MAX_HALF_WINDOW)
    if half < 1:
        return
    taps = np.exp(-0.5 * (np.arange(1, half + 1) * h / sigma_s) ** 2)
    inv_two_var = -0.5 / (sigma_v * sigma_v)
    if distances is not None and distances.fits(half):
        for k, table in enumerate(distances.tables(half), start=1):
            w = table * inv_two_var
            np.exp(w, out=w)
            w *= taps[k - 1]
            yield 0, m, k, w[k:], w[:m]
        return
    padded = _mirror_pad(poses, half)
    # Few dimensions: one contiguous array per coordinate (no D-wide temporaries). Many: rows.
    columns = [np.ascontiguousarray(padded[:, j]) for j in range(dim)] if dim <= 4 else None
    block = max(1024, BLOCK_ELEMENTS // dim)
    for a in range(0, m, block):
        n = min(a + block, m) - a
        for k in range(1, half + 1):
            # w[j] is the weight of the pair (a−k+j, a+j), j = 0 .. n+k−1 (padded: + half)
            lo = a + half - k
            if columns is not None:
                w = np.zeros(n + k)
                for col in columns:
                    diff = col[lo + k : lo + 2 * k + n] - col[lo : lo + k + n]
                    w += diff * diff
            else:
                diff = padded[lo + k : lo + 2 * k + n] - padded[lo : lo + k + n]
                w = np.einsum("ij,ij->i", diff, diff)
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
    num = np.zeros(m)
    den = np.ones(m)  # the k = 0 tap has weight 1
    for a, n, k, forward, backward in _bilateral_weights(poses, h, sigma_s, sigma_v, distances):
        den[a : a + n] += forward
        den[a : a + n] += backward
        num[a : a + n] += k * (forward - backward)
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
    half = min(math.ceil(3.0 * sigma_s / h - 1e-9), MAX_HALF_WINDOW)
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
        out = np.clip(isotonic_regression(out).x, start, end)
    out[0] = start
    out[-1] = end
    return out


def retime(traj: Trajectory, params: FilterParams | None = None) -> RetimeResult:
    """Re-time ``traj`` with the animation bilateral filter.

    Each pass filters the motion produced by the previous one; the warps compose, so the result is
    always x(t'(t)) of the original motion. Strength blends the composed warp with the identity.
    """
    params = params or FilterParams()
    sigma_v = params.sigma_v if params.sigma_v is not None else auto_sigma_v(traj, params.sigma_s)
    grid = uniform_grid(traj, grid_step(traj, params.sigma_s))
    h = float(grid[1] - grid[0])
    warp = grid.copy()
    cached = grid_distances(traj, grid)  # the first pass's poses and pair distances, per motion
    current = cached.poses
    for done in range(1, params.passes + 1):
        first = cached if done == 1 else None
        offsets = _bilateral_offsets(current, h, params.sigma_s, sigma_v, first)
        step_warp = monotone_warp(grid + offsets, traj.start, traj.end)
        warp = np.interp(step_warp, grid, warp)  # t'_total(t) = t'_prev(t'_this(t))
        if done < params.passes:
            current = traj.at(warp)
    if params.strength != 1.0:
        warp = monotone_warp(grid + params.strength * (warp - grid), traj.start, traj.end)
    source_t = np.interp(traj.t, grid, warp)
    retimed = ResampledTrajectory(traj.t, traj, source_t)  # poses computed when first read
    used = replace(params, sigma_v=float(sigma_v))
    return RetimeResult(traj, retimed, source_t, grid, warp, used)
