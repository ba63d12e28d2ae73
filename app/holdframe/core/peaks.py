"""Peaks, running means and medians of 1-D signals in numpy, equal to scipy's to the last bit.

`core.metrics` finds a motion's extremes with these on every retime. scipy's
`scipy.signal.find_peaks` and `scipy.ndimage.uniform_filter1d` compute the same values, but
importing `scipy.signal` (which pulls in `scipy.stats`) took about 1 s of a command-line retime,
more than the filter itself; these need no import beyond numpy. The tests compare both to scipy
on random signals, plateaus and ties included.
"""

from __future__ import annotations

import math

import numpy as np

from holdframe.core.trajectory import FloatArray


def uniform_filter_nearest(x: FloatArray, size: int) -> FloatArray:
    """The running mean of ``x`` over ``size`` samples, the ends continued by their first and
    last value: `scipy.ndimage.uniform_filter1d(x, size, mode="nearest")`, bit for bit (the
    same running sum in the same order)."""
    x = np.asarray(x, dtype=np.float64)
    n = len(x)
    before = size // 2
    after = size - before - 1
    ext = np.concatenate([np.full(before, x[0]), x, np.full(after, x[-1])])
    steps = np.empty(n)
    steps[0] = np.add.accumulate(ext[:size])[-1]  # accumulate: left to right, as scipy sums
    np.subtract(ext[size : size + n - 1], ext[: n - 1], out=steps[1:])
    return np.add.accumulate(steps) / size


#: `running_median_nearest` sorts at most this many window values itself; beyond, scipy's
#: median filter (in C) is faster than importing it is slow.
MEDIAN_VALUES = 1 << 21


def running_median_nearest(x: FloatArray, size: int) -> FloatArray:
    """The median of ``x`` over an odd ``size`` of samples around each, the ends continued by
    their first and last value: `scipy.ndimage.median_filter(x, size, mode="nearest")`, the
    same values (a median of an odd count is one of them, whoever finds it). Long signals go
    to scipy's filter itself."""
    x = np.asarray(x, dtype=np.float64)
    if size % 2 != 1:
        raise ValueError("size must be odd")
    if len(x) * size > MEDIAN_VALUES:
        from scipy.ndimage import median_filter  # on first need: a slow import

        return median_filter(x, size=size, mode="nearest")
    half = size // 2
    ext = np.concatenate([np.full(half, x[0]), x, np.full(half, x[-1])])
    windows = np.lib.stride_tricks.sliding_window_view(ext, size)
    return np.partition(windows, half, axis=1)[:, half]


def local_maxima(x: FloatArray) -> np.ndarray:
    """Indices of the local maxima of ``x``: a sample (or the middle of a run of equal samples,
    rounded down) higher than both neighbours; never the first or last sample."""
    n = len(x)
    if n < 3:
        return np.zeros(0, dtype=np.intp)
    change = np.flatnonzero(x[1:] != x[:-1]) + 1
    starts = np.r_[0, change]
    ends = np.r_[change - 1, n - 1]
    inside = (starts >= 1) & (ends <= n - 2)
    s, e = starts[inside], ends[inside]
    peak = (x[s - 1] < x[s]) & (x[e + 1] < x[e])
    return ((s[peak] + e[peak]) // 2).astype(np.intp)


def select_by_distance(peaks: np.ndarray, priority: FloatArray, distance: float) -> np.ndarray:
    """Which ``peaks`` to keep so that none lies within ``distance`` samples of a kept peak of
    higher priority (the highest first; scipy's order, ties included)."""
    apart = math.ceil(distance)
    keep = np.ones(len(peaks), dtype=bool)
    where = peaks.tolist()
    kept = keep.tolist()
    size = len(where)
    for j in np.argsort(priority)[::-1].tolist():
        if not kept[j]:
            continue
        k = j - 1
        while k >= 0 and where[j] - where[k] < apart:
            kept[k] = False
            k -= 1
        k = j + 1
        while k < size and where[k] - where[j] < apart:
            kept[k] = False
            k += 1
    keep[:] = kept
    return keep


def _pyramid(values: FloatArray, fill: float, op: np.ufunc) -> list[FloatArray]:
    """``values`` padded with ``fill`` to a power of two, then ``op`` of pairs, level by level:
    level j, element i covers the samples [i·2^j, (i + 1)·2^j)."""
    size = 1 << max(1, (len(values) - 1).bit_length())
    base = np.full(size, fill)
    base[: len(values)] = values
    levels = [base]
    while len(levels[-1]) > 1:
        below = levels[-1]
        levels.append(op(below[0::2], below[1::2]))
    return levels


def _last_above(highest: list[FloatArray], before: np.ndarray, value: FloatArray) -> np.ndarray:
    """For each i, the last index j < ``before[i]`` whose sample exceeds ``value[i]``, or −1,
    from the pyramid of maxima ``highest``: every query walks up and down the pyramid in
    O(log N), all queries together."""
    pos = before.copy()
    node = np.full(len(pos), -1)
    level = np.full(len(pos), -1)
    found = np.zeros(len(pos), dtype=bool)
    for j, maxima in enumerate(highest[:-1]):
        # the aligned block of 2^j samples that ends at pos, where pos has bit j set
        here = (((pos >> j) & 1) == 1) & ~found
        block = (pos >> j) - 1
        hit = here & (maxima[np.where(here, block, 0)] > value)
        node[hit], level[hit] = block[hit], j
        found |= hit
        pos = np.where(here & ~hit, pos - (1 << j), pos)
    for j in range(len(highest) - 2, 0, -1):  # down into each block found: its last sample above
        down = level == j
        if down.any():
            right = 2 * node[down] + 1
            node[down] = np.where(highest[j - 1][right] > value[down], right, right - 1)
            level[down] = j - 1
    return np.where(found, node, -1)


def _range_min(lowest: list[FloatArray], lo: np.ndarray, hi: np.ndarray) -> FloatArray:
    """The least sample in [lo[i], hi[i]) for each i (hi > lo), from the pyramid of minima."""
    out = np.full(len(lo), np.inf)
    lo, hi = lo.copy(), hi.copy()
    for minima in lowest:
        open_ = lo < hi
        if not open_.any():
            break
        left = open_ & ((lo & 1) == 1)
        out[left] = np.minimum(out[left], minima[lo[left]])
        lo = np.where(left, lo + 1, lo)
        right = open_ & ((hi & 1) == 1) & (lo < hi)
        out[right] = np.minimum(out[right], minima[hi[right] - 1])
        hi = np.where(right, hi - 1, hi)
        lo, hi = lo >> 1, hi >> 1
    return out


def prominences(x: FloatArray, peaks: np.ndarray) -> FloatArray:
    """How far each peak rises above the higher of its two bases: the least values on either
    side before the signal climbs above the peak (scipy's `peak_prominences` without a window),
    in O((N + peaks) log N)."""
    if peaks.size == 0:
        return np.zeros(0)
    n = len(x)
    top = x[peaks]
    stops = np.where(np.isnan(x), np.inf, x)  # a NaN ends a base's reach as a higher sample
    left_stop = _last_above(_pyramid(stops, -np.inf, np.maximum), peaks, top)
    right_stop = _last_above(_pyramid(stops[::-1], -np.inf, np.maximum), n - 1 - peaks, top)
    lowest = _pyramid(x, np.inf, np.minimum)
    left = _range_min(lowest, left_stop + 1, peaks + 1)
    right = _range_min(lowest, peaks, np.where(right_stop < 0, n, n - 1 - right_stop))
    return top - np.maximum(left, right)


def find_peaks(
    x: FloatArray,
    *,
    height: float | None = None,
    distance: float | None = None,
    prominence: float | None = None,
) -> np.ndarray:
    """Indices of the peaks of ``x`` at least ``height`` high, at least ``distance`` samples
    apart (the higher kept) and at least ``prominence`` prominent, applied in that order:
    `scipy.signal.find_peaks` with these scalar minimums, the same indices."""
    x = np.asarray(x, dtype=np.float64)
    peaks = local_maxima(x)
    if height is not None:
        peaks = peaks[x[peaks] >= height]
    if distance is not None:
        if distance < 1:
            raise ValueError("distance must be at least 1")
        peaks = peaks[select_by_distance(peaks, x[peaks], distance)]
    if prominence is not None:
        peaks = peaks[prominences(x, peaks) >= prominence]
    return peaks
