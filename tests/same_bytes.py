"""Whole files compared byte for byte, with a one-line message when they differ.

A plain ``assert a == b`` on two files' bytes makes pytest diff their representations when it
fails, which is quadratic: on a few megabytes of export it runs for many minutes, and the suite
hangs instead of failing.
"""

from __future__ import annotations

from pathlib import Path


def _data(value: bytes | Path) -> bytes:
    return value.read_bytes() if isinstance(value, Path) else value


def assert_same_bytes(got: bytes | Path, want: bytes | Path, what: object = "") -> None:
    """Fail (briefly) unless ``got`` and ``want`` (bytes, or files) are the same bytes."""
    a, b = _data(got), _data(want)
    if a == b:
        return
    at = next(
        (i for i, (x, y) in enumerate(zip(a, b, strict=False)) if x != y), min(len(a), len(b))
    )
    raise AssertionError(f"{what}: {len(a):,} vs {len(b):,} bytes, first difference at byte {at:,}")
