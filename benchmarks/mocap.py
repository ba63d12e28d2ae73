"""End-to-end retiming of a one-minute motion capture: read BVH, filter, write BVH.

    python benchmarks/mocap.py

The capture is the CMU walk (31 joints, 120 Hz) played forwards and backwards until it lasts one
minute (7,200 frames). Times each stage, best of 3; the baseline measured in the same run is
reading the file alone, so the figures are ratios to plain I/O on this machine.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np

from holdframe.core.bilateral import FilterParams, retime
from holdframe.core.timed_path import read_text, write_text_atomic
from holdframe.resources import asset
from holdframe.sources.bvh import bvh_text, bvh_trajectory, frames_at, load_bvh, parse_bvh


def one_minute_capture(folder: Path) -> Path:
    walk = load_bvh(asset("examples/mocap/cmu_131_01_start_walk_stop.bvh"))
    frames = walk.frames
    looped = np.concatenate([frames, frames[::-1]] * 4)[:7200]
    path = folder / "one-minute.bvh"
    path.write_text(bvh_text(walk.with_frames(looped)))
    return path


def best(fn, repeats: int = 3) -> tuple[float, object]:
    times, out = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - start)
    return min(times), out


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        src = one_minute_capture(folder)
        dst = folder / "retimed.bvh"
        read_s, text = best(lambda: read_text(src))
        parse_s, bvh = best(lambda: parse_bvh(text))
        joints = sum(not j.end_site for j in bvh.joints)
        fk_s, motion = best(lambda: bvh_trajectory(bvh))
        params = FilterParams(sigma_s=0.2)
        filter_s, result = best(lambda: retime(motion, params))
        frames_s, frames = best(lambda: frames_at(bvh, result.source_t))
        write_s, _ = best(lambda: write_text_atomic(dst, bvh_text(bvh.with_frames(frames))))

        def end_to_end() -> None:
            b = load_bvh(src)
            r = retime(bvh_trajectory(b), params)
            write_text_atomic(dst, bvh_text(b.with_frames(frames_at(b, r.source_t))))

        total_s, _ = best(end_to_end)
    print(
        f"{len(bvh.frames):,} frames at {1 / bvh.frame_time:.0f} Hz, {joints} joints, "
        f"pose dimension {motion.dim}, σs = 0.2 s\n"
    )
    print("| stage | ms | × reading the file |")
    print("|---|---|---|")
    for name, seconds in (
        ("read file", read_s),
        ("parse BVH", parse_s),
        ("forward kinematics", fk_s),
        ("animation bilateral filter", filter_s),
        ("frames at t'(t)", frames_s),
        ("format + atomic write", write_s),
        ("**end to end**", total_s),
    ):
        print(f"| {name} | {seconds * 1e3:,.0f} | {seconds / read_s:,.1f}× |")
    print(f"\nend to end: {total_s:.2f} s (target < 1 s)")


if __name__ == "__main__":
    main()
