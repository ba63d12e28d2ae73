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

Beyond the paper (unless ease, exaggeration and accent are all 0: then this is the paper's
filter exactly as Holdframe first had it, `FilterParams.plain`):

* The ends are point-reflected (the motion continues through its first and last pose), not
  mirrored: a mirror makes every start and end look like a reversal and holds it, however fast
  the motion moves there (a looping wave stutters at its seam). t'(start) = start still holds.
  With ``ends="loop"`` the motion continues into its next cycle instead (`padding.loop_pad`),
  and the result is shifted in output time so that it starts on the first pose.
* The pose distance also counts the path between the two poses, PATH_GATE · |S(t) − S(s)| with S
  the arc length: a later pass through the same pose (a loop, a return, the next cycle) is not
  the same moment, so a long σs reaches further instead of mixing cycles.
* The warp is shaped as an animator times a shot (`core.shaping`): holds kept and exaggerated,
  eases into and out of them, accents at turns, ends from rest, no pops.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field, replace
from functools import partial

import numpy as np
from numpy.typing import ArrayLike

from holdframe.core.cancel import checkpoint
from holdframe.core.errors import HoldframeError
from holdframe.core.limits import (
    ACCENT_DEFAULT,
    ACCENT_MAX,
    ACCENT_MIN,
    DEFAULT_EASE,
    ENDS_CHOICES,
    ENDS_DEFAULT,
    EXAGGERATION_DEFAULT,
    EXAGGERATION_MAX,
    EXAGGERATION_MIN,
    MAX_EASE,
    MAX_PASSES,
    MAX_STRENGTH,
    SIGMA_S_MAX,
    SIGMA_S_MIN,
    SIGMA_V_MAX,
    SIGMA_V_MIN,
)
from holdframe.core.padding import mirror_pad, pad_for
from holdframe.core.pair_cache import (
    BAND_VALUES,
    GRAM_MIN_DIM,
    PairDistances,
    distance_band,
    grid_distances,
    kept_distances,
    motion_facts,
    offset_squared_distances,
    pose_columns,
)
from holdframe.core.shaping import Shape, Source, shape_warp, source_facts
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
#: Weight of the path length between two poses in their distance (beyond the paper's filter).
PATH_GATE = 0.25
#: Accents at turns are made for motions of at most this many dimensions (paths in space).
ACCENT_MAX_DIM = 3
#: The shaping stage runs on a grid at least this fine, seconds (an ease halves every frame).
SHAPE_STEP = 1 / 120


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
        ease: σe, seconds (0 … `MAX_EASE`): how far the speed of a move is smoothed
            (`core.shaping`: its slope dt'/dt, so a drawn flick keeps its snap), which removes
            speed spikes and pops.
        exaggeration: how much cartoon timing (`EXAGGERATION_MIN` … `EXAGGERATION_MAX`):
            scales the depth of the eases into and out of holds and the length of the holds
            together; 0 adds none.
        accent: how much a sharp turn is slowed at its corner (`ACCENT_MIN` … `ACCENT_MAX`;
            0: not at all).
        ends: "rest" (the motion starts from rest and comes to rest), "continue" (keeps the
            drawn speed at its ends) or "loop" (a cycle: the last frame flows into the first).

    With ease, exaggeration and accent all 0 (and ends not "loop") this is the paper's filter
    exactly as Holdframe first had it (mirrored ends; `plain`).
    """

    sigma_s: float = 0.15
    sigma_v: float | None = None
    passes: int = 1
    strength: float = 1.0
    ease: float = DEFAULT_EASE
    exaggeration: float = EXAGGERATION_DEFAULT
    accent: float = ACCENT_DEFAULT
    ends: str = ENDS_DEFAULT

    @property
    def plain(self) -> bool:
        """True for the paper's filter: no ease, exaggeration or accent, ends not "loop"."""
        return (
            self.ease == 0 and self.exaggeration == 0 and self.accent == 0 and self.ends != "loop"
        )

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
        check_number("exaggeration", self.exaggeration, EXAGGERATION_MIN, EXAGGERATION_MAX)
        check_number("accent", self.accent, ACCENT_MIN, ACCENT_MAX)
        if not (isinstance(self.ends, str) and self.ends in ENDS_CHOICES):
            raise HoldframeError(
                f"ends: must be one of {', '.join(ENDS_CHOICES)}, got {self.ends!r}"
            )


def check_number(name: str, value: object, low: float, high: float) -> None:
    """Raise `HoldframeError` unless ``value`` is a number within [low, high]."""
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating):
        raise HoldframeError(f"{name}: must be a number, got {value!r}")
    if not (math.isfinite(value) and low <= value <= high):
        raise HoldframeError(f"{name}: must be between {low:g} and {high:g}, got {value!r}")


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
    def start(self) -> float:
        """First output time, seconds."""
        return float(self.grid_t[0])

    @property
    def end(self) -> float:
        """Last output time, seconds (the filter keeps the original's; a timing edit that
        lengthens the shot moves it)."""
        return float(self.grid_t[-1])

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
    padded = mirror_pad(poses, half)
    if dim >= GRAM_MIN_DIM:
        # the distances of a block's pairs as one band of matrix products (`distance_band`)
        block = max(1024, BAND_VALUES // half)
        buffer = np.empty(block + half)
        for a in range(0, m, block):
            n = min(a + block, m) - a
            band = distance_band(padded, half, a - half, a + n, 1, half)
            for k in range(1, half + 1):
                # w[j] is the weight of the pair (a−k+j, a+j), j = 0 .. n+k−1, as above
                w = buffer[: n + k]
                np.multiply(band[k - 1, half - k :], inv_two_var, out=w)
                np.exp(w, out=w)
                w *= taps[k - 1]
                yield a, n, k, w[k:], w[:n]
        return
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
    padded = mirror_pad(values, max(half, 1))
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


def _padded_offsets(
    poses: FloatArray,
    h: float,
    sigma_s: float,
    sigma_v: float,
    distances: PairDistances | None = None,
    *,
    padding: str = "point",
) -> FloatArray:
    """`_bilateral_offsets` with the poses continued past both ends by ``padding`` ("point":
    point reflection, "loop": the next cycle; see `core.padding`) instead of mirrored.

    ``distances``: the cached pair distances of these poses, padded the same way (same values).
    """
    half = _half_window(h, sigma_s)
    if half < 1:
        return np.zeros(len(poses))
    if distances is not None and distances.fits(half):
        return _bilateral_offsets(poses, h, sigma_s, sigma_v, distances)
    padded = pad_for(padding)(poses, half)
    return _bilateral_offsets(padded, h, sigma_s, sigma_v)[half : half + len(poses)]


def _gated_poses(traj: Trajectory, loop: bool = False) -> Callable[[FloatArray], FloatArray]:
    """Poses at given times with one more coordinate, `PATH_GATE` · arc length (space units).

    The distance of two poses then grows with the path travelled between them, so a later pass
    through the same place is not taken for the same moment. With ``loop`` a time past either
    end shows the pose of the next (or previous) cycle, moved by the end-to-end displacement,
    as `padding.loop_pad` continues a motion.
    """
    arc = traj.arc_length()
    start, period = traj.start, traj.duration
    drift = np.r_[traj.points[-1] - traj.points[0], PATH_GATE * arc[-1]]

    def poses(times: FloatArray) -> FloatArray:
        times = np.asarray(times, dtype=np.float64)
        if not loop:
            return np.column_stack([traj.at(times), PATH_GATE * np.interp(times, traj.t, arc)])
        cycle = np.floor((times - start) / period)
        local = times - cycle * period
        out = np.column_stack([traj.at(local), PATH_GATE * np.interp(local, traj.t, arc)])
        return out + cycle[:, None] * drift

    return poses


def kernel_kind(params: FilterParams) -> str:
    """How the filter's kernel continues the motion past its ends, as `core.pair_cache` names it:
    "mirror" (the paper's filter: ease, exaggeration and accent all 0), "loop-gated" (ends
    "loop") or "point-gated" (otherwise)."""
    if params.ends == "loop":
        return "loop-gated"
    return "mirror" if params.plain else "point-gated"


def _periodic_interp(x: FloatArray, grid: FloatArray, values: FloatArray) -> FloatArray:
    """``values`` on ``grid`` (values − grid periodic over the grid's span) at any times ``x``."""
    start, period = float(grid[0]), float(grid[-1] - grid[0])
    cycle = np.floor((x - start) / period)
    return np.interp(x - cycle * period, grid, values) + cycle * period


def _monotone_loop(warp: FloatArray) -> FloatArray:
    """``warp`` made non-decreasing without clipping or pinning its ends (a cycle's warp)."""
    if np.any(np.diff(warp) < 0):
        from scipy.optimize import isotonic_regression  # on first need: a slow import

        return isotonic_regression(warp).x
    return warp


def _pin_loop(grid: FloatArray, warp: FloatArray) -> FloatArray:
    """A cycle's warp shifted in output time so that it shows the start at the start.

    ``warp`` − ``grid`` is periodic; the result is the same timing begun at the output time φ
    where the warp shows the first pose, so it still flows seamlessly from its last frame into
    its first.
    """
    start, end = float(grid[0]), float(grid[-1])
    period = end - start
    # φ: the output time (within a cycle of the start) at which the warp shows `start`
    wide = np.r_[grid[:-1] - period, grid]
    values = np.r_[warp[:-1] - period, warp]
    lo = int(np.searchsorted(values, start, side="left"))
    lo = min(max(lo, 1), len(values) - 1)
    w0, w1 = values[lo - 1], values[lo]
    u = (start - w0) / (w1 - w0) if w1 > w0 else 0.0
    phi = wide[lo - 1] + u * (wide[lo] - wide[lo - 1]) - start
    out = _periodic_interp(grid + phi, grid, warp)
    out = np.clip(np.maximum.accumulate(out), start, end)
    out[0], out[-1] = start, end
    return out


def shaping_facts(traj: Trajectory, grid: FloatArray) -> Source:
    """`shaping.Source` of ``traj`` at the times of the uniform ``grid``, kept per motion and
    grid (`pair_cache.motion_facts`)."""
    key = ("shaping", len(grid), float(grid[0]), float(grid[-1]))
    return motion_facts(traj, key, lambda: source_facts(grid, traj.at(grid), traj.t, traj.points))


def _shape(traj: Trajectory, grid: FloatArray, warp: FloatArray, params: FilterParams):
    """The shaping stage (`core.shaping`) on the bilateral warp: (grid, warp) it returns.

    The stage runs on a grid no coarser than `SHAPE_STEP`; for "loop" ends on three cycles of
    the motion (each end's moves and holds continue into the next cycle), of which the middle
    one is kept.
    """
    h = float(grid[1] - grid[0])
    loop = params.ends == "loop"
    # never more grid points per input sample than the kernel's own grid may have
    step = max(SHAPE_STEP, traj.duration / (MAX_GRID_PER_SAMPLE * len(traj) + 1024))
    if h > step * (1 + 1e-9):
        fine = uniform_grid(traj, step)
        warp = _periodic_interp(fine, grid, warp) if loop else np.interp(fine, grid, warp)
        grid = fine
    src = shaping_facts(traj, grid)
    # turns are turns of a path in space: of a sketch, keyframes or a rigid body, not of a
    # capture's pose vector (it changes direction with every step of every limb)
    accent = params.accent if traj.dim <= ACCENT_MAX_DIM else 0.0
    shape = Shape(params.ease, params.exaggeration, accent, params.ends)
    if not loop:
        return grid, shape_warp(grid, warp, src, shape)
    m = len(grid)
    period = traj.duration
    three = np.r_[grid[:-1] - period, grid[:-1], grid + period]
    warp3 = np.r_[warp[:-1] - period, warp[:-1], warp + period]
    shaped = shape_warp(three, warp3, src.cycles(), replace(shape, ends="continue"))
    return grid, shaped[m - 1 : 2 * m - 1]


def prepare_pairs(traj: Trajectory, params: FilterParams, sigma_s: float) -> None:
    """Compute ahead what `retime` keeps for ``traj`` (`core.pair_cache`), for any σs up to
    ``sigma_s`` (seconds) with ``params``' kernel, so a later change of σs finds it computed.

    Meant for a background thread: it is safe from any thread, and its work is numpy arithmetic
    that mostly runs without the GIL. Does nothing when the distances would not be kept.
    """
    sigma_s = float(sigma_s)
    grid = uniform_grid(traj, grid_step(traj, sigma_s))
    h = float(grid[1] - grid[0])
    kind = kernel_kind(params)
    poses_at = traj.at if kind == "mirror" else _gated_poses(traj, kind == "loop-gated")
    cached = grid_distances(traj, grid, kind, poses_at)
    half = _half_window(h, sigma_s)
    if half >= 1 and cached.fits(half):
        cached.tables(half)


def pairs_kept(traj: Trajectory, params: FilterParams) -> bool:
    """Whether `retime` would find its first pass's pair distances kept (`core.pair_cache`),
    so that it computes no pose distance (computes nothing itself)."""
    grid = uniform_grid(traj, grid_step(traj, params.sigma_s))
    h = float(grid[1] - grid[0])
    half = _half_window(h, params.sigma_s)
    kept = kept_distances(traj, grid, kernel_kind(params))
    return half < 1 or (kept is not None and kept.fits(half) and kept.has(half))


def retime(traj: Trajectory, params: FilterParams | None = None) -> RetimeResult:
    """Re-time ``traj`` with the animation bilateral filter.

    Each pass filters the motion produced by the previous one; the warps compose, so the result is
    always x(t'(t)) of the original motion. Unless the parameters ask for the paper's filter
    (`FilterParams.plain`), the passes use point-reflected (or, for "loop" ends, cyclic) ends and
    path-gated pose distances, and the composed warp is shaped (`core.shaping`: holds, eases,
    accents, ends). Strength then blends the warp with the identity.
    """
    params = params or FilterParams()
    sigma_v = params.sigma_v if params.sigma_v is not None else auto_sigma_v(traj, params.sigma_s)
    grid = uniform_grid(traj, grid_step(traj, params.sigma_s))
    h = float(grid[1] - grid[0])
    kind = kernel_kind(params)
    loop = kind == "loop-gated"
    poses_at = traj.at if kind == "mirror" else _gated_poses(traj, loop)
    if kind == "mirror":
        offsets_of = _bilateral_offsets
    else:
        offsets_of = partial(_padded_offsets, padding="loop" if loop else "point")
    warp = grid.copy()
    # the first pass's poses and pair distances are kept per motion (core.pair_cache)
    cached = grid_distances(traj, grid, kind, poses_at)
    current = cached.poses
    for n in range(params.passes):
        checkpoint()  # (a superseded change stops here, or between the shaping's stages)
        first = cached if n == 0 else None
        offsets = offsets_of(current, h, params.sigma_s, sigma_v, first)
        if loop:
            step_warp = _monotone_loop(grid + offsets)
            warp = step_warp if n == 0 else _periodic_interp(step_warp, grid, warp)
        else:
            step_warp = monotone_warp(grid + offsets, traj.start, traj.end)
            # t'_total(t) = t'_prev(t'_this(t)); the first pass's t'_prev is the identity
            warp = step_warp if n == 0 else np.interp(step_warp, grid, warp)
        if n + 1 < params.passes:
            current = poses_at(warp)
    if kind != "mirror":
        checkpoint()
        grid, warp = _shape(traj, grid, warp, params)
        warp = _pin_loop(grid, warp) if loop else monotone_warp(warp, traj.start, traj.end)
    if params.strength != 1.0:
        warp = monotone_warp(grid + params.strength * (warp - grid), traj.start, traj.end)
    source_t = np.interp(traj.t, grid, warp)
    retimed = ResampledTrajectory(traj.t, traj, source_t)  # poses computed when first read
    used = replace(params, sigma_v=float(sigma_v))
    return RetimeResult(traj, retimed, source_t, grid, warp, used)
