"""Speed of the animation bilateral filter.

    python benchmarks/filter.py [--quick]

N samples at 120 Hz, σs = 0.2 s (W = 145 taps), D = 2 (a sketch) and D = 93 (a 31-joint pose).
For each size: milliseconds per call of the paper's filter (ease, exaggeration and accent 0)
and of the default filter (everything on: point-reflected ends, path-gated distances, the
cartoon shaping stage — holds, eases, accents, resting ends), nanoseconds per
(sample, neighbour) pair of the plain filter, peak extra memory of the default filter
(tracemalloc, which sees numpy's buffers), and the plain filter's speed-up over a per-sample
Python loop of Eq. (2) measured in this same run (on the sizes where that loop finishes in
reasonable time). The machine is shared and noisy, so the loop, not the wall clock, is the figure
to compare across runs.
"""

from __future__ import annotations

import argparse
import math
import tracemalloc
from dataclasses import replace

import numpy as np

from holdframe.core.bilateral import FilterParams, retime
from holdframe.core.trajectory import Trajectory
from measure import best_of

RATE = 120.0
SIGMA_S = 0.2
#: The paper's filter as Holdframe first had it.
PLAIN = {"ease": 0.0, "exaggeration": 0.0, "accent": 0.0}


def motion(n: int, dim: int, seed: int = 0) -> Trajectory:
    rng = np.random.default_rng(seed)
    t = np.arange(n) / RATE
    if dim == 2:
        pts = np.c_[300 * np.sin(0.7 * t) + 40 * np.sin(3.1 * t), 200 * np.cos(1.3 * t)]
    else:
        phase = rng.uniform(0, 2 * np.pi, dim)
        freq = rng.uniform(0.3, 3.0, dim)
        pts = 10 * np.sin(np.outer(t, freq) + phase)
    return Trajectory(t, pts)


def python_loop_warp(traj: Trajectory, sigma_s: float, sigma_v: float) -> list[float]:
    """Eq. (2) written as the textbook double loop (uniform samples, mirrored ends)."""
    t = traj.t.tolist()
    x = traj.points.tolist()
    n = len(t)
    h = t[1] - t[0]
    half = math.ceil(3 * sigma_s / h - 1e-9)
    out = []
    for i in range(n):
        num = den = 0.0
        for k in range(-half, half + 1):
            j = i + k
            m = -j if j < 0 else (2 * (n - 1) - j if j >= n else j)
            d2 = sum((a - b) ** 2 for a, b in zip(x[i], x[m], strict=True))
            w = math.exp(-0.5 * (k * h / sigma_s) ** 2 - 0.5 * d2 / sigma_v**2)
            num += w * (t[i] + k * h)
            den += w
        out.append(num / den)
    return out


def peak_memory(fn) -> int:
    tracemalloc.start()
    fn()
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return peak


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="skip N = 10⁶")
    args = ap.parse_args()
    sizes = [1_000, 10_000, 100_000] + ([] if args.quick else [1_000_000])
    sketch = motion(5_000, 2)
    eased = FilterParams(SIGMA_S, sigma_v=25.0)  # the defaults: everything on
    plain = replace(eased, **PLAIN)
    no_shaping = replace(eased, ease=1e-9, exaggeration=0.0, accent=0.0, ends="continue")
    ms = best_of(lambda: retime(sketch, eased), 20) * 1e3
    ms_plain = best_of(lambda: retime(sketch, plain), 20) * 1e3
    ms_kernel = best_of(lambda: retime(sketch, no_shaping), 20) * 1e3
    print(
        f"5,000-sample 2-D sketch: {ms:.2f} ms per call with everything on (target ≤ 8 ms), "
        f"{ms / ms_plain:.2f}× the paper's filter in this run ({ms_plain:.2f} ms); the cartoon "
        f"kernel with the shaping stage idle {ms_kernel:.2f} ms, so the stage takes "
        f"≈ {ms - ms_kernel:.2f} ms\n"
    )
    half = math.ceil(3 * SIGMA_S * RATE - 1e-9)
    width = 2 * half + 1
    print(f"σs = {SIGMA_S} s at {RATE:g} Hz: W = {width} taps\n")
    print(
        "| D | N | ms / call, paper's | ms / call, default | ns / pair | peak extra memory | "
        "input size | vs Python loop |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for dim in (2, 93):
        for n in sizes:
            traj = motion(n, dim)
            eased = FilterParams(SIGMA_S, sigma_v=25.0 if dim == 2 else 20.0)
            params = replace(eased, **PLAIN)
            repeats = 5 if n <= 10_000 else (3 if n <= 100_000 else 1)
            retime(traj, params)  # warm-up
            seconds = best_of(lambda traj=traj, params=params: retime(traj, params), repeats)
            with_ease = best_of(lambda traj=traj, eased=eased: retime(traj, eased), repeats)
            peak = peak_memory(lambda traj=traj, eased=eased: retime(traj, eased))
            pairs = n * width
            loop = ""
            if n <= (10_000 if dim == 2 else 1_000):
                ref = best_of(
                    lambda traj=traj, params=params: python_loop_warp(
                        traj, params.sigma_s, params.sigma_v
                    ),
                    1,
                )
                loop = f"{ref / seconds:,.0f}× faster"
            print(
                f"| {dim} | {n:,} | {seconds * 1e3:,.1f} | {with_ease * 1e3:,.1f} | "
                f"{seconds / pairs * 1e9:.1f} | "
                f"{peak / 2**20:,.1f} MiB | {traj.points.nbytes / 2**20:,.1f} MiB | {loop} |",
                flush=True,
            )


if __name__ == "__main__":
    main()
