"""Files per second of `holdframe batch` on 1 and 2 workers, against a plain loop of
`holdframe retime` (one process per file, as a shell loop runs it) measured in the same run.

    python benchmarks/batch.py [--files N] [--loop-files M] [--json]

The library is the two CMU clips of assets/examples/mocap repeated to N files (200 by
default), retimed to 24 fps BVH. The loop runs M of them (all by default) and its rate is
files per second too, so the ratios compare like with like. On a shared machine the ratios,
not the rates, are the figures to compare across runs.
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CLIPS = sorted((ROOT / "assets" / "examples" / "mocap").glob("*.bvh"))


def holdframe() -> list[str]:
    exe = shutil.which("holdframe")
    return [exe] if exe else [sys.executable, "-m", "holdframe"]


def make_library(folder: Path, count: int) -> list[Path]:
    folder.mkdir(parents=True)
    files = []
    for i in range(count):
        clip = CLIPS[i % len(CLIPS)]
        target = folder / f"{i:04d}-{clip.name}"
        shutil.copy(clip, target)
        files.append(target)
    return files


def loop(files: list[Path], out: Path) -> float:
    """Seconds for `holdframe retime IN -o OUT --fps 24` once per file, one after another."""
    out.mkdir()
    start = time.perf_counter()
    for f in files:
        subprocess.run([*holdframe(), "retime", str(f), "-o", str(out / f.name), "--fps", "24"],
                       check=True)  # fmt: skip
    return time.perf_counter() - start


def batch(library: Path, out: Path, jobs: int) -> float:
    """Seconds for one `holdframe batch` of the whole library on ``jobs`` local workers."""
    start = time.perf_counter()
    subprocess.run(
        [*holdframe(), "batch", str(library), "-o", str(out), "--fps", "24", "--jobs", str(jobs)],
        check=True,
    )
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--files", type=int, default=200)
    parser.add_argument("--loop-files", type=int, default=None)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        files = make_library(root / "library", args.files)
        looped = files[: args.loop_files or len(files)]
        rows = {"loop of holdframe retime": len(looped) / loop(looped, root / "loop")}
        for jobs in (1, 2):
            seconds = batch(root / "library", root / f"batch-{jobs}", jobs)
            rows[f"holdframe batch --jobs {jobs}"] = len(files) / seconds
    base = rows["loop of holdframe retime"]
    if args.json:
        print(json.dumps({"files": args.files, "files_per_second": rows}, indent=1))
        return
    print(f"{args.files} BVH files (two CMU clips repeated), retimed to 24 fps")
    print("| run | files / s | vs the loop |")
    print("|---|---|---|")
    for name, rate in rows.items():
        print(f"| {name} | {rate:.1f} | {rate / base:.2f}× |")


if __name__ == "__main__":
    main()
