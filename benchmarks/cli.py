"""`holdframe retime` end to end against a plain vectorised numpy Eq. (2) on the same data.

    python benchmarks/cli.py [--samples N] [--sigma-s S] [--repeat R] [--json]

Both run as fresh processes on the same timed-path file (by default 50,000 samples at 120 Hz,
the wandering stroke of benchmarks/io.py, σs = 1 s), alternating, R times each; the figure is
the ratio of the median wall times (target ≤ 0.6). The baseline is what anyone would write
first: start Python, import numpy, read the file with the standard library's json, Eq. (2)
vectorised over the samples with a loop over the offsets (mirrored ends, both taps' distances
computed as they come, σv as Holdframe's automatic one), write t' with json. Holdframe does
more (its own σv, point-reflected and path-gated ends, the shaping stage, a file that keeps
the original, validation of every number) and must still be quicker. The stages of one
in-process retime (imports, read, filter, write) are printed beside it. Holdframe's modules
are byte-compiled first, as an installed package's are.
"""

from __future__ import annotations

import argparse
import compileall
import json
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import holdframe
from strokes import write_wandering_stroke

BASELINE = r"""
import json, math, sys
import numpy as np

source, target, sigma_s = sys.argv[1], sys.argv[2], float(sys.argv[3])
with open(source) as fh:
    doc = json.load(fh)
t = np.array(doc["original"]["t"], dtype=float)
x = np.array(doc["original"]["points"], dtype=float)
n, h = len(t), (t[-1] - t[0]) / (len(t) - 1)
half = math.ceil(3 * sigma_s / h - 1e-9)
speed = np.linalg.norm(np.diff(x, axis=0), axis=1) / np.diff(t)
sigma_v = 0.075 * float(np.median(speed[speed > 0.05 * speed.mean()]))
padded = np.concatenate([x[half:0:-1], x, x[-2 : -half - 2 : -1]])
num, den = np.zeros(n), np.ones(n)
for k in range(1, half + 1):
    g = math.exp(-0.5 * (k * h / sigma_s) ** 2)
    ahead = padded[half + k : half + k + n] - x
    behind = padded[half - k : half - k + n] - x
    wa = g * np.exp(-0.5 * np.einsum("ij,ij->i", ahead, ahead) / sigma_v**2)
    wb = g * np.exp(-0.5 * np.einsum("ij,ij->i", behind, behind) / sigma_v**2)
    num += k * h * (wa - wb)
    den += wa + wb
source_t = np.maximum.accumulate(np.clip(t + num / den, t[0], t[-1]))
with open(target, "w") as fh:
    json.dump({"t": t.tolist(), "source_t": source_t.tolist()}, fh)
"""

STAGES = r"""
import sys, time
start = time.perf_counter()
from holdframe.cli import main
import holdframe.scene.file, holdframe.scene.pipeline, holdframe.core.timed_path
imported = time.perf_counter()
from holdframe.scene.file import read_scene, scene_json
from holdframe.core.timed_path import write_json_atomic
from holdframe.cli import build_parser, _apply_options, _result
args = build_parser().parse_args(["retime", sys.argv[1], "-o", sys.argv[2],
                                  "--sigma-s", sys.argv[3]])
scene = read_scene(sys.argv[1]).scene
read = time.perf_counter()
track = _apply_options(scene.tracks[0], args)
result = _result(track, scene.chart_fps)
filtered = time.perf_counter()
from dataclasses import replace
scene = replace(scene, tracks=(track,))
write_json_atomic(sys.argv[2], scene_json(scene, {track.id: result}, version=1, arrays=True))
written = time.perf_counter()
print(imported - start, read - imported, filtered - read, written - filtered)
"""


def holdframe_command() -> list[str]:
    exe = shutil.which("holdframe")
    return [exe] if exe else [sys.executable, "-m", "holdframe"]


def wall(cmd: list[str]) -> float:
    start = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=50_000)
    parser.add_argument("--sigma-s", type=float, default=1.0)
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--json", action="store_true", help="print the figures as JSON")
    args = parser.parse_args()
    sigma = repr(args.sigma_s)
    # bytecode as an installed package has it (pip compiles it; PYTHONDONTWRITEBYTECODE, set
    # on this project's machines, would otherwise make every run compile every module)
    compileall.compile_dir(Path(holdframe.__file__).parent, quiet=1)
    with tempfile.TemporaryDirectory() as tmp:
        src, out, ref = Path(tmp, "in.json"), Path(tmp, "out.json"), Path(tmp, "ref.json")
        write_wandering_stroke(src, args.samples)
        baseline_cmd = [sys.executable, "-c", BASELINE, str(src), str(ref), sigma]
        retime_cmd = [*holdframe_command(), "retime", str(src), "-o", str(out), "--sigma-s", sigma]
        wall(baseline_cmd), wall(retime_cmd)  # warm the file cache and the bytecode
        base, ours = [], []
        for _ in range(args.repeat):
            base.append(wall(baseline_cmd))
            ours.append(wall(retime_cmd))
        stages = [
            [float(v) for v in subprocess.run(
                [sys.executable, "-c", STAGES, str(src), str(out), sigma],
                check=True, capture_output=True, text=True,
            ).stdout.split()]
            for _ in range(3)
        ]  # fmt: skip
    stage = [statistics.median(s[i] for s in stages) for i in range(4)]
    figures = {
        "samples": args.samples,
        "sigma_s": args.sigma_s,
        "baseline_s": statistics.median(base),
        "retime_s": statistics.median(ours),
        "ratio": statistics.median(ours) / statistics.median(base),
        "pair_ratios": [o / b for o, b in zip(ours, base, strict=True)],
        "stages_s": dict(zip(["imports", "read", "filter", "write"], stage, strict=True)),
    }
    if args.json:
        print(json.dumps(figures))
        return
    print(
        f"{args.samples:,} samples, σs = {args.sigma_s:g} s, median of {args.repeat} runs each:\n"
        f"  plain numpy Eq. (2), end to end: {figures['baseline_s'] * 1e3:,.0f} ms\n"
        f"  holdframe retime, end to end:    {figures['retime_s'] * 1e3:,.0f} ms\n"
        f"  ratio {figures['ratio']:.2f}× (target ≤ 0.6×; run by run "
        f"{min(figures['pair_ratios']):.2f}–{max(figures['pair_ratios']):.2f}×)\n"
        "  in-process stages of holdframe retime (ms): "
        + ", ".join(f"{k} {v * 1e3:.0f}" for k, v in figures["stages_s"].items())
    )


if __name__ == "__main__":
    main()
