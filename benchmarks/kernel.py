"""The bilateral kernel on capture poses against a compiled kernel, in nanoseconds per pair.

    python benchmarks/kernel.py [--samples N] [--dim D] [--repeat R] [--json]

A capture-like motion (N grid points, by default 7,200: one minute at 120 Hz; D = 114, 38
joints × 3, plus the path-gate coordinate the cartoon filter adds when --gated) at σs = 0.2 s:
W = 145 taps, each (sample, tap) a pair. Holdframe's kernel is timed two ways, each on a fresh
motion (nothing kept from a previous call):

* as a retime meets it: the pair distances computed and kept (`core.pair_cache`), the range
  weights computed from them, then the sums (`_bilateral_offsets` with a new `PairDistances`);
* without the cache (`_bilateral_offsets` alone: more passes, or a grid too large to keep).

The compiled kernel is Eq. (2) in C (mirrored ends, each pair distance computed once for both
its taps, four offsets' distances summed together so the loads and multiply-adds overlap — a
third faster than one at a time — the exponentials in a vectorisable loop), built here with
``cc -O3 -march=native -ffast-math`` and called through ctypes. Its offsets are checked against
the numpy kernel's. The figure is the ratio of best-of-R times measured in the same run
(target ≤ 2×).
"""

from __future__ import annotations

import argparse
import ctypes
import json
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from holdframe.core import bilateral
from holdframe.core.padding import mirror_pad
from holdframe.core.pair_cache import PairDistances
from measure import best_of

RATE = 120.0
SIGMA_S = 0.2
SIGMA_V = 20.0
FLAGS = ["-O3", "-march=native", "-ffast-math"]

C_KERNEL = r"""
#include <math.h>
#include <stdlib.h>

/* offsets[i] = h · Σ_k k·w / Σ_k w over k = −half … half, poses mirrored by `half` rows. */
void bilateral_offsets(const double *padded, long m, long dim, long half, const double *taps,
                       double inv_two_var, double h, double *num, double *den, double *out) {
    double *w = malloc(sizeof(double) * (half + 4));
    for (long i = 0; i < m; i++) { num[i] = 0.0; den[i] = 1.0; }
    for (long a = 0; a < m + half; a++) {          /* the pairs (a, a + k), padded rows */
        const double *pa = padded + a * dim;
        long kmax = half;
        if (a + kmax > m + 2 * half - 1) kmax = m + 2 * half - 1 - a;
        long k = 1;
        for (; k + 3 <= kmax; k += 4) {            /* four offsets at once: four sums in flight */
            const double *p0 = pa + k * dim, *p1 = p0 + dim, *p2 = p1 + dim, *p3 = p2 + dim;
            double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
            for (long j = 0; j < dim; j++) {
                double x = pa[j];
                double d0 = p0[j] - x, d1 = p1[j] - x, d2 = p2[j] - x, d3 = p3[j] - x;
                s0 += d0 * d0; s1 += d1 * d1; s2 += d2 * d2; s3 += d3 * d3;
            }
            w[k] = s0 * inv_two_var; w[k + 1] = s1 * inv_two_var;
            w[k + 2] = s2 * inv_two_var; w[k + 3] = s3 * inv_two_var;
        }
        for (; k <= kmax; k++) {
            const double *pb = pa + k * dim;
            double d2 = 0.0;
            for (long j = 0; j < dim; j++) { double d = pb[j] - pa[j]; d2 += d * d; }
            w[k] = d2 * inv_two_var;
        }
        for (long k = 1; k <= kmax; k++) w[k] = taps[k - 1] * exp(w[k]);
        long ahead = a - half;                     /* centre a sees a + k ahead */
        if (ahead >= 0 && ahead < m) {
            double sn = 0.0, sd = 0.0;
            for (long k = 1; k <= kmax; k++) { sn += k * w[k]; sd += w[k]; }
            num[ahead] += sn; den[ahead] += sd;
        }
        long lo = 1, hi = kmax;                    /* centre a + k sees a behind */
        if (half - a > lo) lo = half - a;
        if (m + half - 1 - a < hi) hi = m + half - 1 - a;
        double *nb = num + (a - half), *db = den + (a - half);
        for (long k = lo; k <= hi; k++) { nb[k] -= k * w[k]; db[k] += w[k]; }
    }
    for (long i = 0; i < m; i++) out[i] = num[i] / den[i] * h;
    free(w);
}
"""


def compiled_kernel(workdir: Path):
    """The C kernel as a Python function of (poses, h, σs, σv), or None without a compiler."""
    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        return None
    source, library = workdir / "kernel.c", workdir / "kernel.so"
    source.write_text(C_KERNEL)
    subprocess.run([cc, *FLAGS, "-shared", "-fPIC", "-o", str(library), str(source), "-lm"],
                   check=True)  # fmt: skip
    lib = ctypes.CDLL(str(library))
    double_p = ctypes.POINTER(ctypes.c_double)

    def offsets(poses: np.ndarray, h: float, sigma_s: float, sigma_v: float) -> np.ndarray:
        m, dim = poses.shape
        half = bilateral._half_window(h, sigma_s)
        taps = bilateral._temporal_taps(half, h, sigma_s)
        padded = np.ascontiguousarray(mirror_pad(poses, half))
        num, den, out = np.empty(m), np.empty(m), np.empty(m)
        lib.bilateral_offsets(
            padded.ctypes.data_as(double_p), ctypes.c_long(m), ctypes.c_long(dim),
            ctypes.c_long(half), taps.ctypes.data_as(double_p),
            ctypes.c_double(-0.5 / sigma_v**2), ctypes.c_double(h),
            num.ctypes.data_as(double_p), den.ctypes.data_as(double_p),
            out.ctypes.data_as(double_p),
        )  # fmt: skip
        return out

    return offsets


def capture_poses(n: int, dim: int, seed: int = 0) -> np.ndarray:
    """Joint-like coordinates (cm): each a few slow sines, the whole figure walking along."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) / RATE
    phase = rng.uniform(0, 2 * np.pi, dim)
    freq = rng.uniform(0.3, 3.0, dim)
    walk = np.where(np.arange(dim) % 3 == 0, 120.0 * t[:, None], 0.0)
    return 10 * np.sin(np.outer(t, freq) + phase) + walk + rng.uniform(-50, 150, dim)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=7_200)
    parser.add_argument("--dim", type=int, default=114)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--json", action="store_true", help="print the figures as JSON")
    args = parser.parse_args()
    poses = capture_poses(args.samples, args.dim)
    grid = np.arange(args.samples) / RATE
    h = 1 / RATE
    half = bilateral._half_window(h, SIGMA_S)
    pairs = args.samples * (2 * half + 1)

    def kept() -> np.ndarray:
        fresh = PairDistances(grid, poses.view())  # a view: nothing kept from the last call
        return bilateral._bilateral_offsets(fresh.poses, h, SIGMA_S, SIGMA_V, fresh)

    def uncached() -> np.ndarray:
        return bilateral._bilateral_offsets(poses, h, SIGMA_S, SIGMA_V)

    with tempfile.TemporaryDirectory() as tmp:
        compiled = compiled_kernel(Path(tmp))
        if compiled is None:
            raise SystemExit("no C compiler (cc) found: the compiled baseline cannot be built")
        reference = compiled(poses, h, SIGMA_S, SIGMA_V)
        agree = max(
            float(np.abs(kept() - reference).max()), float(np.abs(uncached() - reference).max())
        )
        times = {"compiled": [], "kept": [], "uncached": []}
        for _ in range(args.repeat):  # alternating, so a busy moment of the host hits all three
            times["compiled"].append(best_of(lambda: compiled(poses, h, SIGMA_S, SIGMA_V), 1))
            times["kept"].append(best_of(kept, 1))
            times["uncached"].append(best_of(uncached, 1))
    ns = {k: min(v) / pairs * 1e9 for k, v in times.items()}
    figures = {
        "samples": args.samples,
        "dim": args.dim,
        "taps": 2 * half + 1,
        "ns_per_pair": ns,
        "ratio_kept": ns["kept"] / ns["compiled"],
        "ratio_uncached": ns["uncached"] / ns["compiled"],
        "max_offset_difference_s": agree * h,
    }
    if args.json:
        print(json.dumps(figures))
        return
    print(
        f"{args.samples:,} grid points × D = {args.dim}, σs = {SIGMA_S} s at {RATE:g} Hz "
        f"(W = {2 * half + 1} taps), best of {args.repeat}:\n"
        f"  compiled C ({' '.join(FLAGS)}): {ns['compiled']:.1f} ns / pair\n"
        f"  Holdframe, distances kept (a retime): {ns['kept']:.1f} ns / pair, "
        f"{figures['ratio_kept']:.2f}× compiled (target ≤ 2×)\n"
        f"  Holdframe, no cache: {ns['uncached']:.1f} ns / pair, "
        f"{figures['ratio_uncached']:.2f}× compiled\n"
        f"  largest difference of the offsets from the compiled kernel's: "
        f"{figures['max_offset_difference_s']:.1e} s"
    )


if __name__ == "__main__":
    main()
