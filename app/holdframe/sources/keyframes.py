"""Keyframe animation: poses placed by hand, in-betweened by a Catmull-Rom spline at even timing.

Key i is shown at time i · spacing. Between keys the spline's parameter advances uniformly with
time: the flat, even in-betweening that slow-in and slow-out are meant to fix.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from holdframe.core.errors import HoldframeError
from holdframe.core.limits import MAX_COORDINATE, MAX_VALUES
from holdframe.core.trajectory import FloatArray, Trajectory

SAMPLE_RATE = 120.0
DEFAULT_SPACING = 0.5
MIN_SPACING = 0.01
MAX_SPACING = 60.0


def check_keys(keys: ArrayLike, spacing: float) -> FloatArray:
    """Keys as a (K × D) array: at least two, finite; ``spacing`` within 0.01–60 s."""
    try:
        k = np.asarray(keys, dtype=np.float64)
    except (TypeError, ValueError, OverflowError):
        raise HoldframeError("keyframes: must be rows of numbers") from None
    if k.ndim != 2 or len(k) < 2 or k.shape[1] < 1:
        raise HoldframeError("keyframes: need at least two keys of one dimension")
    if not np.all(np.isfinite(k)):
        raise HoldframeError("keyframes: coordinates must be finite")
    if np.abs(k).max() > MAX_COORDINATE:
        raise HoldframeError(f"keyframes: coordinates must be at most {MAX_COORDINATE:g}")
    if isinstance(spacing, bool) or not isinstance(spacing, int | float | np.floating):
        raise HoldframeError(f"keyframes: spacing must be a number of seconds, got {spacing!r}")
    if not (np.isfinite(spacing) and MIN_SPACING <= spacing <= MAX_SPACING):
        raise HoldframeError(
            f"keyframes: spacing must be between {MIN_SPACING:g} and {MAX_SPACING:g} s, "
            f"got {spacing:g}"
        )
    samples = (len(k) - 1) * spacing * SAMPLE_RATE
    if samples * (k.shape[1] + 1) > MAX_VALUES:
        raise HoldframeError(
            f"keyframes: {len(k):,} keys {spacing:g} s apart are {samples:,.0f} samples, "
            f"more than a motion may hold"
        )
    return k


def catmull_rom(keys: ArrayLike, u: ArrayLike) -> FloatArray:
    """The uniform Catmull-Rom spline through ``keys`` at parameters ``u`` in [0, K − 1].

    The curve passes through every key (at u = i); the ends repeat the first and last key.
    """
    k = np.asarray(keys, dtype=np.float64)
    padded = np.vstack([k[:1], k, k[-1:]])
    q = np.clip(np.asarray(u, dtype=np.float64), 0, len(k) - 1)
    i = np.minimum(q.astype(int), len(k) - 2)
    s = (q - i)[:, None]
    p0, p1, p2, p3 = padded[i], padded[i + 1], padded[i + 2], padded[i + 3]
    return 0.5 * (
        2 * p1
        + (p2 - p0) * s
        + (2 * p0 - 5 * p1 + 4 * p2 - p3) * s**2
        + (3 * p1 - p0 - 3 * p2 + p3) * s**3
    )


def keyframe_trajectory(
    keys: ArrayLike, spacing: float = DEFAULT_SPACING, rate: float = SAMPLE_RATE
) -> Trajectory:
    """The in-betweened motion: key i at i · spacing seconds, sampled at ``rate`` per second."""
    k = check_keys(keys, spacing)
    duration = (len(k) - 1) * spacing
    count = max(round(duration * rate), 1) + 1
    t = np.linspace(0.0, duration, count)
    return Trajectory(t, catmull_rom(k, t / spacing), field="keyframes")
