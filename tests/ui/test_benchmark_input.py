"""`benchmarks/ui_latency.py --input FILE --json` measures the motion of the given file."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

BENCHMARKS = Path(__file__).resolve().parents[2] / "benchmarks"
ARGS = ["--cases", "input", "--repeats", "2", "--json"]


def test_the_latency_benchmark_runs_its_rows_on_a_given_file(tmp_path):
    sys.path.insert(0, str(BENCHMARKS))
    try:
        from strokes import paused_stroke, write_timed_path
    finally:
        sys.path.remove(str(BENCHMARKS))
    path = tmp_path / "mine.json"
    write_timed_path(paused_stroke(600, seed=3), str(path))
    run = subprocess.run(
        [sys.executable, str(BENCHMARKS / "ui_latency.py"), "--input", str(path), *ARGS],
        capture_output=True,
        text=True,
        timeout=240,
        env={**os.environ, "QT_QPA_PLATFORM": "offscreen"},
    )
    assert run.returncode == 0, run.stderr[-2000:]
    rows = json.loads(run.stdout)["cases"]
    assert list(rows) == ["input"]
    row = rows["input"]
    assert row["samples"] == 600 and row["dim"] == 2  # the file's motion, not a built-in one
    assert row["redrawn_median_ms"] > 0 and row["filter_ms"] > 0


def test_the_latency_benchmark_names_a_missing_input_file(tmp_path):
    missing = tmp_path / "nothing.json"
    run = subprocess.run(
        [sys.executable, str(BENCHMARKS / "ui_latency.py"), "--input", str(missing)],
        capture_output=True,
        text=True,
        timeout=120,
        env={**os.environ, "QT_QPA_PLATFORM": "offscreen"},
    )
    assert run.returncode == 2 and f"{missing}: no such file" in run.stderr
