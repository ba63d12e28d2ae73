"""Start-up and file speed of `holdframe retime`, against the floor of a Python start.

    python benchmarks/io.py [--quick] [--json]

Each case runs the installed command as a fresh process (what a pipeline pays per call) several
times and keeps the median wall time. The floor is `python -c "import numpy, json, argparse"`
measured in the same run: nothing Holdframe does can start faster, and on a shared machine the
ratio to it is the figure to compare across runs. Peak memory is the child's maximum resident
set size (Linux `ru_maxrss`), beside the size of the file it wrote.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from strokes import write_wandering_stroke

FLOOR = [sys.executable, "-c", "import numpy, json, argparse"]


def holdframe() -> list[str]:
    exe = shutil.which("holdframe")
    return [exe] if exe else [sys.executable, "-m", "holdframe"]


def run(cmd: list[str], repeat: int) -> tuple[float, float]:
    """Median wall time (s) over ``repeat`` runs, and the largest child peak RSS (MiB)."""
    times = []
    peak = 0.0
    for _ in range(repeat):
        before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
        start = time.perf_counter()
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        times.append(time.perf_counter() - start)
        peak = max(peak, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss, before)
    return statistics.median(times), peak / 1024.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats, no 10^6 case")
    parser.add_argument("--json", action="store_true", help="print the figures as one JSON object")
    args = parser.parse_args()
    repeat = 3 if args.quick else 7
    sizes = [10, 50_000] if args.quick else [10, 50_000, 1_000_000]
    rows = {}
    floor, _ = run(FLOOR, repeat)
    with tempfile.TemporaryDirectory() as tmp:
        for n in sizes:
            src = Path(tmp, f"in{n}.json")
            out = Path(tmp, f"out{n}.json")
            write_wandering_stroke(src, n)
            reps = 1 if n >= 1_000_000 else repeat
            # the peak of a big case must not be the floor's or a small case's: measure it alone
            cmd = [*holdframe(), "retime", str(src), "-o", str(out)]
            if n >= 1_000_000:
                code = (
                    "import resource,subprocess,sys;subprocess.run(sys.argv[1:],check=True);"
                    "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)"
                )
                start = time.perf_counter()
                rss = subprocess.run(
                    [sys.executable, "-c", code, *cmd], check=True, capture_output=True, text=True
                ).stdout
                wall, peak = time.perf_counter() - start, int(rss) / 1024.0
            else:
                wall, peak = run(cmd, reps)
            size = os.path.getsize(out) / 2**20
            rows[n] = {"wall_s": wall, "x_floor": wall / floor, "peak_mib": peak, "out_mib": size}
    if args.json:
        print(json.dumps({"floor_s": floor, "rows": {str(k): v for k, v in rows.items()}}))
        return
    print(f"floor (python + numpy start): {floor * 1000:.0f} ms")
    print(
        "| samples | retime wall (s) | × floor | peak memory (MiB) | output (MiB) | peak / output |"
    )
    print("|---|---|---|---|---|---|")
    for n, r in rows.items():
        # start-up dominates a small run's memory: the ratio means something for big files only
        ratio = f"{r['peak_mib'] / r['out_mib']:.1f}×" if r["out_mib"] >= 10 else "—"
        print(
            f"| {n:,} | {r['wall_s']:.2f} | {r['x_floor']:.1f}× | {r['peak_mib']:.0f} | "
            f"{r['out_mib']:.1f} | {ratio} |"
        )


if __name__ == "__main__":
    main()
