"""Speed over time for plotting: measured on a uniform grid and smoothed, not raw event steps.

Mouse and tablet events arrive at uneven, jittery intervals, so the speed of each segment between
two events jumps from sample to sample (a 1 ms gap after a 15 ms one doubles it). The plotted
speed is the motion's speed on a uniform grid, averaged over `SMOOTH_SECONDS`.

For a retiming x(t'(t)) the speed follows from the original's by the chain rule,
|dx/dt| = |x′(t')| · dt'/dt, so the result's curve costs O(M) however many dimensions a pose has
(the original's is computed once per motion and kept).
"""

from __future__ import annotations

import threading
import weakref

import numpy as np

from holdframe.core.peaks import uniform_filter_nearest
from holdframe.core.trajectory import FloatArray, Trajectory

#: Speed curves sample at most this many points per second …
RATE = 240.0
#: … and never more than this many per sample of the motion (plus a margin) …
PER_SAMPLE = 4
#: … nor more than this many in all: a curve is drawn a pixel per bin of a plot a few hundred
#: pixels wide, and a 3-minute motion's 43,000 points cost ≈ 0.7 ms more on every change. Up to
#: 68 s every 50 ms average still spans 12 points; at 3 minutes, 4.
MAX_POINTS = 16_384
#: Width of the moving average, seconds.
SMOOTH_SECONDS = 0.05

_lock = threading.Lock()
_kept: weakref.WeakValueDictionary = weakref.WeakValueDictionary()
_curves: dict[int, tuple[FloatArray, FloatArray]] = {}


def _grid(start: float, end: float, samples: int) -> FloatArray:
    count = min(int((end - start) * RATE) + 1, PER_SAMPLE * samples + 1024, MAX_POINTS)
    return np.linspace(start, end, max(count, 3))


def _smooth(times: FloatArray, values: FloatArray) -> FloatArray:
    step = (times[-1] - times[0]) / max(len(times) - 1, 1)
    size = max(1, min(round(SMOOTH_SECONDS / step) | 1, len(values)))
    # scipy.ndimage.uniform_filter1d(mode="nearest") bit for bit, without importing scipy
    return uniform_filter_nearest(values, size) if size > 1 else values


def speed_curve(traj: Trajectory) -> tuple[FloatArray, FloatArray]:
    """Times (s) and smoothed speed (space units per second) of ``traj``; kept per motion."""
    key = id(traj)
    with _lock:
        if _kept.get(key) is traj and key in _curves:
            return _curves[key]
    grid = _grid(traj.start, traj.end, len(traj))
    pts = traj.at(grid)
    diff = np.diff(pts, axis=0)
    raw = np.sqrt(np.einsum("ij,ij->i", diff, diff)) / np.diff(grid)
    mid = 0.5 * (grid[:-1] + grid[1:])
    curve = (mid, _smooth(mid, raw))
    with _lock:
        _kept[key] = traj
        _curves[key] = curve
        weakref.finalize(traj, _curves.pop, key, None)
    return curve


def retimed_speed_curve(
    original: Trajectory, grid_t: FloatArray, grid_warp: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Times (s) and smoothed speed of the retiming x(t'(t)) given by its warp on a grid."""
    t0, v0 = speed_curve(original)
    grid = _grid(float(grid_t[0]), float(grid_t[-1]), len(original))
    warp = np.interp(grid, grid_t, grid_warp)
    rate = np.diff(warp) / np.diff(grid)  # dt'/dt ≥ 0 between grid points
    mid = 0.5 * (grid[:-1] + grid[1:])
    source = 0.5 * (warp[:-1] + warp[1:])
    return mid, _smooth(mid, np.interp(source, t0, v0) * rate)
