"""Each retiming method on a 5,000-sample 2-D sketch, as the editor runs it live.

    python benchmarks/methods.py

Milliseconds per call (best of 20) and the ratio to the animation bilateral filter measured in
the same run; the live target is one 60 Hz frame (16.7 ms) for the method and its figures.
"""

from __future__ import annotations

import numpy as np

from holdframe.core.methods import METHODS, run_method
from holdframe.core.metrics import timing_figures, timing_reference
from holdframe.core.trajectory import Trajectory
from measure import best_of


def sketch(n: int = 5_000) -> Trajectory:
    t = np.arange(n) / 120.0
    u = t / t[-1] * 2 * np.pi
    return Trajectory(t, np.c_[480 + 380 * np.sin(3 * u) * np.cos(u), 320 + 240 * np.sin(2 * u)])


def best(fn, repeats: int = 20) -> float:
    """`measure.best_of` after one call that fills the caches, seconds."""
    fn()
    return best_of(fn, repeats)


def main() -> None:
    traj = sketch()
    reference = timing_reference(traj)
    rows = []
    for name, spec in METHODS.items():
        run_ms = best(lambda name=name: run_method(name, traj)) * 1e3
        result = run_method(name, traj)
        figures_ms = (
            best(
                lambda result=result, spec=spec: timing_figures(
                    traj,
                    result.motion,
                    result.source_t,
                    on_path=spec.retimes,
                    reference=reference,
                    measure_path=spec.retimes,
                )
            )
            * 1e3
        )
        path_ms = (
            best(
                lambda result=result: timing_figures(
                    traj, result.motion, result.source_t, reference=reference
                ),
                5,
            )
            * 1e3
        )
        rows.append((spec.label, run_ms, figures_ms, path_ms if not spec.retimes else None))
    base = rows[0][1]
    print(
        "| method (5,000 samples) | ms / call | × animation bilateral | + live figures (ms) "
        "| distance from path + backwards test, after a drag (ms) |"
    )
    print("|---|---|---|---|---|")
    for label, run_ms, figures_ms, path_ms in rows:
        after = "— (0 by construction)" if path_ms is None else f"{path_ms:.0f}"
        print(f"| {label} | {run_ms:.1f} | {run_ms / base:.2f}× | {figures_ms:.1f} | {after} |")


if __name__ == "__main__":
    main()
