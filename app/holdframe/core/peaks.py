"""Peaks and running means of 1-D signals in numpy alone, equal to scipy's to the last bit.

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

#: Peaks × offsets looked at together while finding how far each peak's bases reach.
SEARCH_ELEMENTS = 1 << 18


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


def _base_minimum(x: FloatArray, peaks: np.ndarray, step: int) -> FloatArray:
    """For each peak, the least value from it (included) in direction ``step`` (−1 or +1) up to
    the first sample that is not ≤ the peak's value, or the end of ``x``."""
    n = len(x)
    top = x[peaks]
    low = top.copy()
    pending = np.arange(len(peaks))
    start = peaks.copy()  # the next sample to look at is start + step
    width = 64
    while pending.size:
        width = min(width, n)
        rows = max(1, SEARCH_ELEMENTS // width)
        still = []
        for a in range(0, pending.size, rows):
            group = pending[a : a + rows]
            idx = start[group, None] + step * np.arange(1, width + 1)
            outside = (idx < 0) | (idx >= n)
            values = x[np.clip(idx, 0, n - 1)]
            stop = outside | ~(values <= top[group, None])
            stopped = stop.any(axis=1)
            first = np.where(stopped, stop.argmax(axis=1), width)
            before = np.arange(width) < first[:, None]
            low[group] = np.minimum(low[group], np.where(before, values, np.inf).min(axis=1))
            start[group] += step * width
            still.append(group[~stopped])
        pending = np.concatenate(still) if still else pending[:0]
        width *= 4
    return low


def prominences(x: FloatArray, peaks: np.ndarray) -> FloatArray:
    """How far each peak rises above the higher of its two bases: the least values on either
    side before the signal climbs above the peak (scipy's `peak_prominences` without a window)."""
    if peaks.size == 0:
        return np.zeros(0)
    left = _base_minimum(x, peaks, -1)
    right = _base_minimum(x, peaks, 1)
    return x[peaks] - np.maximum(left, right)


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
