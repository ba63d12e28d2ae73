"""Motions as a hand and a mouse make them, for the cartoon-timing tests (not code under test).

A stroke is a sum of minimum-jerk submovements (Flash & Hogan 1985): each moves the hand by a
displacement d over T seconds along d · (10τ³ − 15τ⁴ + 6τ⁵), τ = (t − t₀)/T. Submovements that
overlap make one curved, unbroken stroke; apart, they leave the hand resting between them. The
events come at about 125 Hz with jittered intervals, and every event carries hand tremor
(Gaussian, 0.5 px by default). Times are seconds, positions pixels.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from holdframe.core.trajectory import Trajectory

EVENT_RATE = 125.0


@dataclass(frozen=True)
class Sub:
    """One submovement: starts at ``t0`` (s), lasts ``length`` (s), moves by ``dx``, ``dy`` px."""

    t0: float
    length: float
    dx: float
    dy: float


def minimum_jerk(tau: np.ndarray) -> np.ndarray:
    """Share of a minimum-jerk move done at normalised time ``tau`` (clipped to [0, 1])."""
    u = np.clip(tau, 0.0, 1.0)
    return u**3 * (10 - 15 * u + 6 * u * u)


def event_times(duration: float, rng: np.random.Generator, rate: float = EVENT_RATE):
    """Event timestamps from 0 to ``duration`` s: intervals of 1/rate ± 40 %, ends included."""
    steps = rng.uniform(0.6, 1.4, int(duration * rate * 1.6) + 8) / rate
    t = np.concatenate([[0.0], np.cumsum(steps)])
    t = t[t < duration - 0.3 / rate]
    return np.concatenate([t, [duration]])


def stroke(
    subs: list[Sub],
    *,
    seed: int = 0,
    tremor: float = 0.5,
    rest_before: float = 0.0,
    rest_after: float = 0.0,
    start: tuple[float, float] = (100.0, 300.0),
    rate: float = EVENT_RATE,
) -> Trajectory:
    """The hand's motion for ``subs``, with optional rests before the first and after the last."""
    rng = np.random.default_rng(seed)
    end = max(s.t0 + s.length for s in subs) + rest_after
    t = event_times(end + rest_before, rng, rate)
    x = np.full(len(t), start[0])
    y = np.full(len(t), start[1])
    for s in subs:
        share = minimum_jerk((t - rest_before - s.t0) / s.length)
        x = x + s.dx * share
        y = y + s.dy * share
    noise = rng.normal(0.0, tremor, (len(t), 2)) if tremor > 0 else 0.0
    return Trajectory(t, np.c_[x, y] + noise)


def flick(length: float = 0.15, distance: float = 330.0, seed: int = 0, **kw) -> Trajectory:
    """One quick minimum-jerk flick (the issue's 0.15 s flick covers ~330 px)."""
    kw.setdefault("rest_before", 0.03)
    kw.setdefault("rest_after", 0.03)
    return stroke([Sub(0.0, length, distance, -0.25 * distance)], seed=seed, **kw)


def move_pause_move(
    pause: float = 0.5, move: float = 0.6, distance: float = 400.0, seed: int = 0, **kw
) -> Trajectory:
    """A move, a rest of ``pause`` s, a move on at an angle: each move from rest to rest."""
    subs = [
        Sub(0.0, move, distance, 0.2 * distance),
        Sub(move + pause, move, 0.3 * distance, distance),
    ]
    return stroke(subs, seed=seed, **kw)


def curved_stroke(
    count: int = 5, seed: int = 0, overlap: float = 0.5, size: float = 300.0, **kw
) -> Trajectory:
    """``count`` overlapping submovements in random directions: one unbroken curved stroke."""
    rng = np.random.default_rng(seed + 1000)
    subs, t0 = [], 0.0
    for _ in range(count):
        length = float(rng.uniform(0.25, 0.6))
        angle = float(rng.uniform(0, 2 * np.pi))
        dist = float(rng.uniform(0.4, 1.0) * size)
        subs.append(Sub(t0, length, dist * np.cos(angle), dist * np.sin(angle)))
        t0 += length * (1 - overlap)
    return stroke(subs, seed=seed, **kw)


def polyline_at_speed(
    corners: np.ndarray, speed: float, seed: int = 0, tremor: float = 0.5, rate: float = EVENT_RATE
) -> Trajectory:
    """The polyline through ``corners`` (K × 2 px) drawn at a constant ``speed`` (px/s), corners
    taken without slowing (the zig-zag of the issue)."""
    rng = np.random.default_rng(seed)
    legs = np.linalg.norm(np.diff(corners, axis=0), axis=1)
    arc = np.concatenate([[0.0], np.cumsum(legs)])
    t = event_times(float(arc[-1]) / speed, rng, rate)
    s = np.clip(t * speed, 0, arc[-1])
    pts = np.c_[np.interp(s, arc, corners[:, 0]), np.interp(s, arc, corners[:, 1])]
    if tremor > 0:
        pts = pts + rng.normal(0.0, tremor, pts.shape)
    return Trajectory(t, pts)


def zig_zag(
    legs: int = 5,
    turn_deg: float = 90.0,
    leg_px: float = 200.0,
    speed: float = 800.0,
    seed: int = 0,
    **kw,
) -> Trajectory:
    """A zig-zag of ``legs`` straight legs, the direction turning by ``turn_deg`` at every
    corner, drawn at a constant ``speed``."""
    half = np.radians(turn_deg / 2)  # each leg's tilt from the mean direction
    pts = [np.zeros(2)]
    for k in range(legs):
        tilt = half if k % 2 == 0 else -half
        pts.append(pts[-1] + leg_px * np.array([np.cos(tilt), np.sin(tilt)]))
    return polyline_at_speed(np.array(pts) + np.array([100.0, 300.0]), speed, seed, **kw)


def loop(
    laps: float = 2.0, radius: float = 150.0, period: float = 1.2, seed: int = 0, **kw
) -> Trajectory:
    """A circle drawn ``laps`` times at an even pace, ending where (and as) it started."""
    rng = np.random.default_rng(seed)
    t = event_times(laps * period, rng, kw.pop("rate", EVENT_RATE))
    a = 2 * np.pi * t / period
    pts = np.c_[300 + radius * np.cos(a), 300 + radius * np.sin(a)]
    tremor = kw.pop("tremor", 0.5)
    if tremor > 0:
        pts = pts + rng.normal(0.0, tremor, pts.shape)
    return Trajectory(t, pts)


# -- what an animator reads off a timing chart --------------------------------------------------


def chart(at, start: float, end: float, fps: float = 24.0, phase: float = 0.0) -> np.ndarray:
    """Spacing (px moved) of each frame at ``fps`` from ``start`` (+ ``phase`` frames) to
    ``end``."""
    t = np.arange(start + phase / fps, end + 1e-9, 1 / fps)
    return np.linalg.norm(np.diff(at(t), axis=0), axis=1)


def typical(spacing: np.ndarray) -> float:
    """The typical moving spacing: the median of the frames moving over 5 % of the mean."""
    moving = spacing[spacing > 0.05 * spacing.mean()]
    return float(np.median(moving))


def pops(spacing: np.ndarray, drawn: np.ndarray | None = None, factor: float = 2.0) -> list[int]:
    """Frames that move more than ``factor`` × both neighbours (and more than 5 % of the typical
    spacing, so a frame creeping out of a hold is no pop), unless ``drawn`` (the original's chart
    at the same frames) pops there too."""
    floor = 0.05 * typical(spacing)
    inner = spacing[1:-1]
    out = []
    for i in np.flatnonzero(
        (inner > factor * spacing[:-2]) & (inner > factor * spacing[2:]) & (inner > floor)
    ):
        j = i + 1
        if drawn is not None:
            lo, hi = max(j - 1, 0), min(j + 2, len(drawn))
            d = drawn[lo:hi]
            if d.max() > factor * min(d[0], d[-1]):
                continue
        out.append(int(j))
    return out
