"""Issue 23, habits: CI lints and checks the formatting before the tests, pre-commit runs the
same checks, and the tree passes them."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def ruff() -> list[str]:
    exe = shutil.which("ruff", path=str(Path(sys.executable).parent)) or shutil.which("ruff")
    if exe is None:
        pytest.skip("ruff is not installed (it comes with the test extra)")
    return [exe]


def test_ci_runs_ruff_check_and_format_before_the_tests():
    lines = [line.strip() for line in (ROOT / ".ci" / "run").read_text().splitlines()]
    tests = next(i for i, line in enumerate(lines) if "pytest" in line and not line.startswith("#"))
    assert "ruff check ." in lines[:tests]
    assert "ruff format --check ." in lines[:tests]


def test_pre_commit_runs_the_same_checks():
    config = (ROOT / ".pre-commit-config.yaml").read_text()
    assert "entry: ruff check" in config and "entry: ruff format --check" in config


@pytest.mark.parametrize("command", [["check", "."], ["format", "--check", "."]])
def test_the_tree_passes_ruff(command):
    done = subprocess.run([*ruff(), *command], cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-2000:]
