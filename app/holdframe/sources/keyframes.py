"""Keyframe animation: poses placed by hand, in-betweened by a Catmull-Rom spline at even timing.

Key i is shown at its own time tᵢ (seconds; by default i · spacing, as older files store it),
and may be *held* for hᵢ seconds: it is shown from tᵢ to tᵢ + hᵢ, then the motion moves on to
reach key i + 1 at tᵢ₊₁. Between keys the spline's parameter advances uniformly with time: the
flat, even in-betweening that slow-in and slow-out are meant to fix.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from holdframe.core.errors import HoldframeError
from holdframe.core.limits import MAX_COORDINATE, MAX_VALUES, MIN_TIME_STEP
from holdframe.core.trajectory import FloatArray, Trajectory

SAMPLE_RATE = 120.0
#: Each in-between (key to key) has at least this many samples, however short in time.
SEGMENT_SAMPLES = 24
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


def hold_seconds(frames: int, fps: float) -> float:
    """How long (s) a key held on ``frames`` frames of a chart at ``fps`` is held: the key is
    shown on its own frame and ``frames`` − 1 more (0 frames: not held)."""
    return max(int(frames) - 1, 0) / float(fps) if frames > 0 else 0.0


def hold_frames(seconds: float, fps: float) -> int:
    """The frames a key held ``seconds`` s shows on at ``fps`` (the inverse of `hold_seconds`)."""
    return 0 if seconds <= 0 else round(float(seconds) * float(fps)) + 1


def default_times(count: int, spacing: float = DEFAULT_SPACING) -> FloatArray:
    """Key times (s) of ``count`` evenly spaced keys: 0, spacing, 2 · spacing, …"""
    return np.arange(count, dtype=np.float64) * spacing


def check_timing(
    times: ArrayLike, holds: ArrayLike | None, count: int
) -> tuple[FloatArray, FloatArray]:
    """Per-key times and holds (s) checked: one each per key, the first time 0, times strictly
    increasing by at least `MIN_SPACING` after each key's hold, all finite, holds ≥ 0."""
    try:
        t = np.asarray(times, dtype=np.float64).reshape(-1)
        h = np.zeros(count) if holds is None else np.asarray(holds, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        raise HoldframeError("keyframes.times: must be a list of numbers") from None
    if len(t) != count:
        raise HoldframeError(f"keyframes.times: has {len(t)} times for {count} keys")
    if len(h) != count:
        raise HoldframeError(f"keyframes.holds: has {len(h)} holds for {count} keys")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(h))):
        raise HoldframeError("keyframes.times: times and holds must be finite")
    if t[0] != 0:
        raise HoldframeError(f"keyframes.times[0]: the first key is at 0 s, got {t[0]:g}")
    if np.any(h < 0):
        raise HoldframeError(f"keyframes.holds[{int(np.argmax(h < 0))}]: must be 0 or more")
    gaps = np.diff(t) - h[:-1]
    if np.any(gaps < MIN_SPACING - 1e-12):
        i = int(np.argmax(gaps < MIN_SPACING - 1e-12)) + 1
        raise HoldframeError(
            f"keyframes.times[{i}]: must come at least {MIN_SPACING:g} s after key {i - 1} "
            "and its hold"
        )
    if t[-1] + h[-1] > MAX_SPACING * max(count - 1, 1):
        raise HoldframeError(f"keyframes.times: at most {MAX_SPACING:g} s per key")
    return t, h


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
    keys: ArrayLike,
    spacing: float = DEFAULT_SPACING,
    rate: float = SAMPLE_RATE,
    times: ArrayLike | None = None,
    holds: ArrayLike | None = None,
) -> Trajectory:
    """The in-betweened motion, sampled at ``rate`` per second.

    Key i at ``times[i]`` seconds (default i · spacing), held ``holds[i]`` seconds (default 0).
    """
    k = check_keys(keys, spacing)
    if times is None and holds is None:
        t_keys, h_keys = default_times(len(k), spacing), np.zeros(len(k))
    else:
        t_keys, h_keys = check_timing(
            default_times(len(k), spacing) if times is None else times, holds, len(k)
        )
    # the parameter u(t): i at the key's time, i until its hold ends, then linear to i + 1
    knots_t = np.empty(2 * len(k))
    knots_t[0::2], knots_t[1::2] = t_keys, t_keys + h_keys
    knots_u = np.repeat(np.arange(len(k), dtype=np.float64), 2)
    duration = float(knots_t[-1])
    count = max(round(duration * rate), 1) + 1
    # … and every in-between at least SEGMENT_SAMPLES samples, however short in time: sampled
    # at the rate alone, a key moved close to the next one turned its curve into a chord (a
    # change of timing changed the path)
    moves = [
        np.linspace(a, b, SEGMENT_SAMPLES + 1)
        for a, b in zip(knots_t[1:-1:2], knots_t[2::2], strict=True)
        if b > a
    ]
    t = np.union1d(np.linspace(0.0, duration, count), np.concatenate([knots_t, *moves]))
    # a key time a rounding error away from a grid time is that time (samples must be apart)
    t = t[np.r_[True, np.diff(t) >= MIN_TIME_STEP]]
    t[-1] = duration
    u = np.interp(t, knots_t, knots_u)
    return Trajectory(t, catmull_rom(k, u), field="keyframes")
