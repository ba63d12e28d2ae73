"""Regenerate the example motions in assets/examples/ (run from the repository root).

    python tools/make_examples.py

wave.json      a sprite bobbing left and right, uniform 120 Hz: the sinusoid of the paper's idea.
bounce.json    a ball bouncing across the screen (a parabola per hop), uniform 120 Hz.
stroke.json    a hand-drawn looping stroke with irregular event timestamps (as a mouse reports them,
               whole milliseconds with jitter) and a pause midway.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from holdframe.core.timed_path import save_timed_path, timed_path_json
from holdframe.core.trajectory import Trajectory, from_events

OUT = Path(__file__).resolve().parent.parent / "assets" / "examples"


def wave() -> Trajectory:
    t = np.arange(0, 4.0 + 1e-9, 1 / 120)
    x = 400 + 250 * np.sin(2 * np.pi * t / 2.0)
    y = 300 + 60 * np.sin(2 * np.pi * t / 1.0)
    return Trajectory(np.round(t, 6), np.c_[x, y])


def bounce() -> Trajectory:
    t = np.arange(0, 3.0 + 1e-9, 1 / 120)
    hop = 0.75
    phase = (t % hop) / hop
    height = 220 * (1 - (2 * phase - 1) ** 2) * (0.8 ** np.floor(t / hop))
    x = 80 + 200 * t
    y = 500 - height
    return Trajectory(np.round(t, 6), np.c_[x, y])


def stroke() -> Trajectory:
    rng = np.random.default_rng(7)
    steps = np.clip(rng.normal(0.008, 0.003, 420), 0.002, 0.02)
    t = np.cumsum(steps)
    t = t - t[0]
    u = t / t[-1]
    # ease of a real hand: quick through the middle of each arc, slower near the turns
    angle = 2 * np.pi * 1.5 * (u - np.sin(6 * np.pi * u) / (6 * np.pi))
    x = 420 + 260 * np.cos(angle) * (0.7 + 0.3 * u)
    y = 320 + 170 * np.sin(2 * angle) * 0.8
    x += rng.normal(0, 0.4, len(t))
    y += rng.normal(0, 0.4, len(t))
    # a 0.4 s pause halfway: the mouse reports nothing while it rests
    half = len(t) // 2
    t[half:] += 0.4
    ms = np.round(t * 1000) / 1000
    return from_events(ms, np.round(np.c_[x, y], 2))


def main() -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    for name, make in (("wave", wave), ("bounce", bounce), ("stroke", stroke)):
        save_timed_path(OUT / f"{name}.json", timed_path_json(make()))
        print(f"wrote {OUT / f'{name}.json'}")


if __name__ == "__main__":
    main()
