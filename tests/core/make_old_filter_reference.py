"""Write tests/core/data/old_filter.npz: the filter's warps before the ease stage existed.

Run once, at the commit before issue 7 (the output is checked in); a test compares today's
filter with ease 0 against it. Each case is an example motion and a parameter set; σv is
automatic only at σs = 0.15 s, where the old and the new automatic rule agree.
"""

from pathlib import Path

import numpy as np

from holdframe.core.bilateral import FilterParams, retime
from holdframe.core.timed_path import load_timed_path

ROOT = Path(__file__).resolve().parents[2]
CASES = {
    "stroke_auto": ("stroke", dict(sigma_s=0.15)),
    "stroke_explicit": ("stroke", dict(sigma_s=0.3, sigma_v=20.0, passes=2, strength=0.8)),
    "wave_explicit": ("wave", dict(sigma_s=0.2, sigma_v=40.0)),
    "bounce_strong": ("bounce", dict(sigma_s=0.5, sigma_v=30.0, strength=1.6)),
}


def main() -> None:
    out = {}
    for key, (example, kwargs) in CASES.items():
        traj = load_timed_path(ROOT / "assets" / "examples" / f"{example}.json").original
        out[key] = retime(traj, FilterParams(**kwargs)).source_t
    np.savez_compressed(Path(__file__).parent / "data" / "old_filter.npz", **out)


if __name__ == "__main__":
    main()
