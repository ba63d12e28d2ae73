"""Motions for the benchmarks as a hand makes them: strokes that pause about every second.

A stroke is a chain of moves between points of the sheet (960 × 640 px), each the sum of two
overlapping minimum-jerk submovements (Flash & Hogan 1985: d · (10τ³ − 15τ⁴ + 6τ⁵)), so it
curves; between most moves the hand rests 0.15–0.45 s. The events come at about 120 Hz with
intervals jittered by ±40 % (a real mouse's), and every event carries 0.5 px of tremor. Such a
stroke has a hold about every second, where a benchmark curve (a Lissajous figure) has almost
none: the cost of everything drawn per hold shows.

    python benchmarks/strokes.py 20000 stroke.json    # write one as a timed path
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from holdframe.core.trajectory import Trajectory

RATE = 120.0
SHEET = (960.0, 640.0)
MARGIN = 60.0


def _minimum_jerk(tau: np.ndarray) -> np.ndarray:
    u = np.clip(tau, 0.0, 1.0)
    return u**3 * (10 - 15 * u + 6 * u * u)


def paused_stroke(n: int, seed: int = 0, rate: float = RATE) -> Trajectory:
    """A hand-drawn stroke of ``n`` input events (about ``rate`` Hz), pausing about every
    second; times in seconds, positions in sheet pixels."""
    rng = np.random.default_rng(seed)
    steps = rng.uniform(0.6, 1.4, n - 1) / rate
    t = np.r_[0.0, np.cumsum(steps)]
    duration = t[-1]
    low = np.array([MARGIN, MARGIN])
    high = np.array(SHEET) - MARGIN
    x = np.zeros((n, 2))
    at = rng.uniform(low, high)
    x[:] = at
    clock = 0.0
    while clock < duration:
        length = rng.uniform(0.45, 1.0)
        target = rng.uniform(low, high)
        bend = (at + target) / 2 + rng.normal(0.0, 90.0, 2)
        bend = np.clip(bend, low, high)
        # two overlapping submovements: to the bend, then on to the target
        for t0, span, d in (
            (clock, 0.6 * length, bend - at),
            (clock + 0.4 * length, 0.6 * length, target - bend),
        ):
            x += d * _minimum_jerk((t - t0) / span)[:, None]
        at = target
        clock += length
        if rng.random() < 0.85:  # most moves end in a rest
            clock += rng.uniform(0.15, 0.45)
    x += rng.normal(0.0, 0.5, x.shape)  # tremor
    return Trajectory(t, x)


def write_timed_path(traj: Trajectory, path: str) -> None:
    """Write ``traj`` as a version-1 timed path (the format `holdframe retime` reads)."""
    doc = {
        "format": "holdframe.timed-path",
        "version": 1,
        "units": {"time": "s", "space": "px"},
        "original": {"t": traj.t.tolist(), "points": traj.points.tolist()},
    }
    with open(path, "w", encoding="utf-8") as f:
        json.dump(doc, f)


def write_wandering_stroke(path: Path, n: int) -> None:
    """A timed path of ``n`` samples at 120 Hz: a wandering 2-D stroke, sums of sines (the
    command-line and I/O benchmarks' input)."""
    t = np.arange(n) / 120.0
    x = 300 * np.sin(0.7 * t) + 40 * np.sin(3.1 * t)
    y = 200 * np.cos(1.3 * t)
    doc = {
        "format": "holdframe.timed-path",
        "version": 1,
        "original": {"t": t.tolist(), "points": np.c_[x, y].tolist()},
    }
    path.write_text(json.dumps(doc))


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit("usage: python benchmarks/strokes.py SAMPLES OUT.json")
    write_timed_path(paused_stroke(int(sys.argv[1])), sys.argv[2])
