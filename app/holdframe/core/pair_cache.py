"""What the animation bilateral filter can keep per motion while its controls move.

The first pass of the filter runs on the original motion sampled on a uniform grid. Neither
those poses nor the squared distances ‖x_i − x_{i+k}‖² between grid points k apart depend on σv
or on the strength, and σs changes only how many offsets k are used (the grid step changes only
below σs = 12 · the input's sample interval). So they are computed once per (motion, grid) and
kept: a control change then costs one exponential per pair instead of a D-dimensional distance
(for a 31-joint capture, D = 114). The values are computed exactly as the uncached kernel
computes them, so cached and uncached results are identical.

Entries follow the trajectory's lifetime (a weak reference) and the cache holds a few grids per
motion; a grid whose distance table would exceed `MAX_CACHED_PAIRS` values is not cached.
"""

from __future__ import annotations

import threading
import weakref
from collections.abc import Callable

import numpy as np
from numpy.lib.stride_tricks import as_strided

from holdframe.core.padding import pad_for
from holdframe.core.trajectory import FloatArray, Trajectory

#: How each kind of kept distances continues the poses past the ends (`core.padding`).
KIND_PADDING = {"mirror": "mirror", "point-gated": "point", "loop-gated": "loop"}


def pose_columns(padded: FloatArray) -> list[FloatArray] | None:
    """Few dimensions: one contiguous array per coordinate (no D-wide temporaries); many: None."""
    dim = padded.shape[1]
    return [np.ascontiguousarray(padded[:, j]) for j in range(dim)] if dim <= 4 else None


def offset_squared_distances(
    padded: FloatArray, columns: list[FloatArray] | None, lo: int, k: int, n: int
) -> FloatArray:
    """Squared pose distances of the pairs k rows apart: ‖x[lo+k+j] − x[lo+j]‖², j < n + k.

    ``padded`` holds the (mirrored) poses, ``columns`` its `pose_columns`. The one formula of
    the kernel, cached or not, so both give bit-identical weights.
    """
    if columns is not None:
        # (0 + d₀²) + d₁² + …, as a sum from zero adds them, without the zeros and temporaries
        w = np.subtract(columns[0][lo + k : lo + 2 * k + n], columns[0][lo : lo + k + n])
        np.multiply(w, w, out=w)
        diff = np.empty(n + k)
        for col in columns[1:]:
            np.subtract(col[lo + k : lo + 2 * k + n], col[lo : lo + k + n], out=diff)
            np.multiply(diff, diff, out=diff)
            w += diff
        return w
    diff = padded[lo + k : lo + 2 * k + n] - padded[lo : lo + k + n]
    return np.einsum("ij,ij->i", diff, diff)


#: From this many pose dimensions on (a capture's 114), pair distances come from matrix
#: products (`distance_band`); below it from the differences themselves.
GRAM_MIN_DIM = 8
#: Rows × offsets of one tile of `distance_band`. Small: a tile is one matrix product that
#: BLAS runs on one thread (larger ones it splits over threads, which stalls when the other core
#: is busy), and a band's tiles compute (rows + offsets) / offsets times the pairs it needs.
TILE_ROWS = 8
TILE_OFFSETS = 72
#: Rows of a band that share one reference pose (and its temporaries); a multiple of
#: `TILE_ROWS`.
SLAB_ROWS = 1024
#: Grid points × offsets of a band computed at a time by the uncached kernel.
BAND_VALUES = 1 << 20


def distance_band(
    padded: FloatArray, pad: int, lo: int, hi: int, k_lo: int, k_hi: int
) -> FloatArray:
    """Squared pose distances ‖x[r + k] − x[r]‖² for offsets k ∈ [k_lo, k_hi] and rows
    r ∈ [lo, hi), shape (k_hi − k_lo + 1, hi − lo): one contiguous row per offset (space
    units²).

    ``padded`` holds the poses continued past both ends, row r of the motion at ``pad + r``,
    with ``pad`` ≥ ``k_hi``; every pair asked for lies within it. Computed as
    ‖a‖² + ‖b‖² − 2 a·b (clipped at 0), the dot products by matrix products (BLAS) over tiles
    of `TILE_ROWS` rows × `TILE_OFFSETS` offsets: at D = 114 several times faster than
    subtracting the poses. The poses are first moved by one of them every `SLAB_ROWS` rows, so
    the rounding error is that of the motion's local extent (≈ 10⁻¹⁵ of its square), not of
    its distance from the origin. Every tile and slab has the same shape, rows and offsets
    whoever asks (aligned to the motion's row 0 and offset 1), so a pair's distance has the
    same bits in every caller, cached or not.
    """
    dim = padded.shape[1]
    k0 = 1 + ((k_lo - 1) // TILE_OFFSETS) * TILE_OFFSETS
    k1 = k0 - 1 + -(-(k_hi - k0 + 1) // TILE_OFFSETS) * TILE_OFFSETS
    out = np.empty((k_hi - k_lo + 1, hi - lo))
    width = TILE_ROWS + TILE_OFFSETS - 1
    for start in range((lo // SLAB_ROWS) * SLAB_ROWS, hi, SLAB_ROWS):
        r0 = max(start, (lo // TILE_ROWS) * TILE_ROWS)
        r1 = min(start + SLAB_ROWS, -(-hi // TILE_ROWS) * TILE_ROWS)
        # the slab's rows and those its pairs reach, less a pose every caller has (the slab's
        # first, or the motion's first for a slab of padding); zero where the padding ends
        # (pairs no one asked for)
        first, last = pad + r0, pad + r1 + k1
        rows = np.zeros((last - first, dim))
        inside = slice(max(first, 0), min(last, len(padded)))
        rows[inside.start - first : inside.stop - first] = padded[inside]
        rows[inside.start - first : inside.stop - first] -= padded[pad + max(start, 0)]
        norms = np.einsum("ij,ij->i", rows, rows)
        tiles = (r1 - r0) // TILE_ROWS
        step, item = rows.strides
        a = as_strided(rows, (tiles, TILE_ROWS, dim), (TILE_ROWS * step, step, item))
        near = norms[: r1 - r0].reshape(tiles, TILE_ROWS, 1)
        # the part of `out` this slab fills
        o0, o1 = max(r0, lo), min(r1, hi)
        for k in range(k0, k1 + 1, TILE_OFFSETS):
            c0, c1 = max(k, k_lo), min(k + TILE_OFFSETS - 1, k_hi)
            if c0 > c1:
                continue
            b = as_strided(rows[k:], (tiles, width, dim), (TILE_ROWS * step, step, item))
            dots = np.matmul(a, b.transpose(0, 2, 1))  # (tiles, rows, rows + offsets − 1)
            g = dots.strides
            band = as_strided(dots, (tiles, TILE_ROWS, TILE_OFFSETS), (g[0], g[1] + g[2], g[2]))
            far = as_strided(norms[k:], (tiles, TILE_ROWS, TILE_OFFSETS), (TILE_ROWS * 8, 8, 8))
            d2 = near + far
            d2 -= 2.0 * band
            np.maximum(d2, 0.0, out=d2)
            # offsets × rows, while the slab's tiles are still in the cache
            d2 = d2.transpose(2, 0, 1).reshape(TILE_OFFSETS, -1)
            out[c0 - k_lo : c1 - k_lo + 1, o0 - lo : o1 - lo] = d2[
                c0 - k : c1 - k + 1, o0 - r0 : o1 - r0
            ]
    return out


#: Largest distance table kept for one grid, in values (float64: 8 bytes each; 64 MiB).
MAX_CACHED_PAIRS = 8_000_000
#: Offsets the range-weight rows are grown to ahead of need (a σs drag grows them step by step).
MAX_HALF_ROWS = 1024
#: Number type of the kept range-weight rows (`PairDistances.range_sums`).
RANGE_ROW_DTYPE = np.float32
#: Grids kept per motion (σs below 12 × the sample interval changes the grid).
GRIDS_PER_MOTION = 2


class PairDistances:
    """Squared pose distances on one uniform grid, for offsets k = 1 … K (grown on demand).

    The table for offset k has length M + k; element j is ‖x_j − x_{j−k}‖² (space units²),
    the poses mirrored about both ends as the filter does. So ``[k:]`` holds the pairs
    (i, i + k) and ``[:M]`` the pairs (i − k, i) for i = 0 … M − 1.
    """

    def __init__(self, grid: FloatArray, poses: FloatArray, kind: str = "mirror") -> None:
        poses.flags.writeable = False
        self.grid = grid
        self.poses = poses
        #: how the poses continue past both ends (`KIND_PADDING`): "mirror" (`mirror_pad`),
        #: "point-gated" (`point_pad`, the cartoon filter's point reflection) or "loop-gated"
        #: (`loop_pad`, the next cycle)
        self.kind = kind
        self._tables: list[FloatArray] = []
        self._speeds: FloatArray | None = None
        #: `bilateral.auto_sigma_v` of the motion, once computed on this grid
        self.auto_sigma_v: float | None = None
        # range weights for one σv: (σv, sums, differences, rows filled) — see `range_sums`
        self._range: tuple[float, FloatArray, FloatArray, int] | None = None
        self._lock = threading.Lock()

    def speeds(self) -> FloatArray:
        """Speed between neighbouring grid points, space units per second, shape M − 1."""
        if self._speeds is None:
            diff = np.diff(self.poses, axis=0)
            self._speeds = np.linalg.norm(diff, axis=1) / np.diff(self.grid)
            self._speeds.flags.writeable = False
        return self._speeds

    @property
    def size(self) -> int:
        """Values held, all offsets together."""
        return sum(len(t) for t in self._tables)

    def has(self, half: int) -> bool:
        """Whether the tables for offsets up to ``half`` are computed."""
        with self._lock:
            return len(self._tables) >= half

    def fits(self, half: int) -> bool:
        """Whether offsets up to ``half`` stay within `MAX_CACHED_PAIRS`."""
        m = len(self.poses)
        return half * m + half * (half + 1) // 2 <= MAX_CACHED_PAIRS

    def tables(self, half: int) -> list[FloatArray]:
        """The tables for k = 1 … ``half`` (computing the missing ones).

        Safe from any thread. The missing tables are computed without holding the lock (a
        background thread preparing tables ahead never makes the GUI thread wait for it); each
        is the same whichever thread computes it, and the first to finish keeps its own.
        """
        with self._lock:
            have = len(self._tables)
            if have >= half:
                return self._tables[:half]
        grown = self._compute(have, half)
        with self._lock:
            for k, table in enumerate(grown, start=have + 1):
                if k == len(self._tables) + 1:
                    self._tables.append(table)
            return self._tables[:half]

    def range_sums(self, half: int, sigma_v: float) -> tuple[FloatArray, FloatArray] | None:
        """The range weights r = exp(−d² / 2σv²) of both taps of every offset, combined.

        Returns ``(sums, diffs)``, each of shape (``half``, M): row k − 1 holds
        r(i, i + k) + r(i, i − k) and k · (r(i, i + k) − r(i, i − k)) for i = 0 … M − 1. The
        kernel's temporal taps then apply as one matrix–vector product each, so a σs change
        costs no exponential at all (the rows are kept for the last σv and grown on demand).
        None when both would exceed `MAX_CACHED_PAIRS` values.

        The rows are float32 (`RANGE_ROW_DTYPE`): each is computed in float64 and rounded once,
        a relative error below 10⁻⁷. A product reads every row on every change, and at half the
        bytes the rows of a 20,000-sample sketch (11 instead of 22 MB) are read in 0.75 instead
        of 2 ms once other work has pushed them out of the cache; the offsets they give differ
        from the float64 kernel's by well under a microsecond.
        """
        m = len(self.poses)
        if 2 * half * m > MAX_CACHED_PAIRS:
            return None
        tables = self.tables(half)
        with self._lock:
            known = self._range
            # new buffers for a new σv, never the old ones overwritten: another thread may
            # still be reading rows returned before
            if known is None or known[0] != sigma_v or known[1].shape[0] < half:
                rows = min(max(half, 2 * (known[1].shape[0] if known else 0)), MAX_HALF_ROWS)
                rows = max(rows, half)
                if 2 * rows * m > MAX_CACHED_PAIRS:
                    rows = half
                sums = np.empty((rows, m), RANGE_ROW_DTYPE)
                diffs = np.empty((rows, m), RANGE_ROW_DTYPE)
                filled = 0
                if known is not None and known[0] == sigma_v:
                    filled = known[3]
                    sums[:filled], diffs[:filled] = known[1][:filled], known[2][:filled]
                known = (sigma_v, sums, diffs, filled)
            sigma_v, sums, diffs, filled = known
            if filled < half:
                inv_two_var = -0.5 / (sigma_v * sigma_v)
                w, difference = np.empty(m + half), np.empty(m)
                for k in range(filled + 1, half + 1):
                    r = w[: m + k]
                    np.multiply(tables[k - 1], inv_two_var, out=r)
                    np.exp(r, out=r)
                    np.add(r[k:], r[:m], out=sums[k - 1])
                    np.subtract(r[k:], r[:m], out=difference)
                    difference *= k  # in float64, then rounded once
                    diffs[k - 1] = difference
                filled = half
            self._range = (sigma_v, sums, diffs, filled)
            return sums[:half], diffs[:half]

    def _compute(self, have: int, half: int) -> list[FloatArray]:
        """The tables for k = ``have`` + 1 … ``half`` — for poses of many dimensions up to the
        end of `TILE_OFFSETS` (a band computes whole tiles of offsets; a σs drag that grows
        the tables a few offsets at a time then finds the next ones computed)."""
        m = len(self.poses)
        gram = self.poses.shape[1] >= GRAM_MIN_DIM
        whole = -(-half // TILE_OFFSETS) * TILE_OFFSETS
        if gram and self.fits(whole):
            half = whole
        padded = pad_for(KIND_PADDING[self.kind])(self.poses, half)
        grown = []
        if gram:
            # as many offsets a call as keep the band near BAND_VALUES (each call prepares
            # the poses again)
            step = max(1, BAND_VALUES // ((m + half) * TILE_OFFSETS)) * TILE_OFFSETS
            for k_lo in range(have + 1, half + 1, step):
                k_hi = min(k_lo + step - 1, half)
                band = distance_band(padded, half, -half, m, k_lo, k_hi)
                band.flags.writeable = False
                # pairs (r, r + k) for r = −k … M − 1: the table's element r + k
                grown += [band[k - k_lo, half - k :] for k in range(k_lo, k_hi + 1)]
            return grown
        columns = pose_columns(padded)
        for k in range(have + 1, half + 1):
            # the same arithmetic as the uncached kernel (one block of all M points)
            w = offset_squared_distances(padded, columns, half - k, k, m)
            w.flags.writeable = False
            grown.append(w)
        return grown


_lock = threading.Lock()
_by_motion: dict[int, tuple[weakref.ref, list[tuple[tuple, PairDistances]]]] = {}


def _forget(key: int) -> None:
    with _lock:
        _by_motion.pop(key, None)


def _grid_key(grid: FloatArray, kind: str) -> tuple:
    """What names a uniform grid (and padding) among a motion's kept entries."""
    return (len(grid), float(grid[0]), float(grid[-1]), kind)


def kept_distances(
    traj: Trajectory, grid: FloatArray, kind: str = "mirror"
) -> PairDistances | None:
    """The distances `grid_distances` keeps for ``traj`` on ``grid``, if any (computing none)."""
    key = _grid_key(grid, kind)
    with _lock:
        entry = _by_motion.get(id(traj))
        if entry is None or entry[0]() is not traj:
            return None
        return next((found for known, found in entry[1] if known == key), None)


def grid_distances(
    traj: Trajectory,
    grid: FloatArray,
    kind: str = "mirror",
    poses_at: Callable[[FloatArray], FloatArray] | None = None,
) -> PairDistances:
    """The cached poses and distances of ``traj`` on the uniform ``grid`` (seconds).

    ``kind`` names the padding (see `PairDistances.kind`); ``poses_at`` computes the poses at
    given times (default ``traj.at``; the eased filter adds its path-gate coordinate).
    """
    key = _grid_key(grid, kind)
    with _lock:
        ident = id(traj)
        entry = _by_motion.get(ident)
        if entry is None or entry[0]() is not traj:
            entry = (weakref.ref(traj, lambda _ref: _forget(ident)), [])
            _by_motion[ident] = entry
        grids = entry[1]
        for i, (known, found) in enumerate(grids):
            if known == key:
                grids.insert(0, grids.pop(i))
                return found
    found = PairDistances(np.array(grid), (poses_at or traj.at)(grid), kind)
    with _lock:
        grids.insert(0, (key, found))
        del grids[GRIDS_PER_MOTION:]
    return found


#: Facts derived from a motion on some grid (`motion_facts`), for the last few motions.
_facts: dict[int, tuple[weakref.ref, dict[tuple, object]]] = {}
#: Facts kept per motion (a few grids' worth).
FACTS_PER_MOTION = 4


def motion_facts(traj: Trajectory, key: tuple, compute: Callable[[], object]) -> object:
    """``compute()``'s value for ``traj`` and ``key``, computed once while ``traj`` lives.

    For what a control change never alters (e.g. the shaping stage's de-trembled arc length on
    a grid); safe from any thread (two threads may both compute it; the values are the same).
    """
    ident = id(traj)
    with _lock:
        entry = _facts.get(ident)
        if entry is not None and entry[0]() is traj and key in entry[1]:
            return entry[1][key]
    value = compute()
    with _lock:
        entry = _facts.get(ident)
        if entry is None or entry[0]() is not traj:
            entry = (weakref.ref(traj, lambda _ref: _forget_facts(ident)), {})
            _facts[ident] = entry
        kept = entry[1]
        kept[key] = value
        while len(kept) > FACTS_PER_MOTION:
            kept.pop(next(iter(kept)))
    return value


def _forget_facts(key: int) -> None:
    with _lock:
        _facts.pop(key, None)
