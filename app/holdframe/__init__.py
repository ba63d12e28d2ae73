"""Holdframe: slow-in and slow-out for sketched motion with the animation bilateral filter.

The pipeline API (numpy arrays in, numpy arrays out; never Qt):

* `retime` — the animation bilateral filter on (t, points);
* `run` and `methods` — every method of the registry (the filter and the ones it is compared
  with);
* `frame_times` — exact frame times at a frame rate;
* `read` and `write` — any file format of the table (`holdframe.io`): timed paths, BVH, Lottie,
  SVG, CSS, WAAPI, CSV, frame lists, GIF and MP4;
* `read_scene`, `retime_scene` and `write_scene` — a scene of tracks read, each track retimed
  with its own settings and edits, and written as `holdframe retime SCENE -o OUT` writes it;
* `perform` — time a motion by acting it out: a rough take along its path gives it its timing
  (`Performed`);
* `Capture` — a BVH capture as `read` gives it, with its frame times, pose vectors and joint
  positions as arrays; `retime`, `run` and `write` take one in place of ``(t, points)``;
* `HoldframeError` — the one error type, with a one-line message naming what is wrong.

They are imported on first use, so ``import holdframe`` (and the command line) stays fast.
"""

from __future__ import annotations

from typing import Any

__version__ = "0.1.0"

_API = {
    "retime": "holdframe.api",
    "run": "holdframe.api",
    "methods": "holdframe.api",
    "frame_times": "holdframe.api",
    "Retimed": "holdframe.api",
    "Capture": "holdframe.api",
    "read": "holdframe.api",
    "read_scene": "holdframe.api",
    "retime_scene": "holdframe.api",
    "write_scene": "holdframe.api",
    "holds": "holdframe.api",
    "write": "holdframe.api",
    "batch": "holdframe.api",
    "perform": "holdframe.api",
    "Performed": "holdframe.api",
    "HoldframeError": "holdframe.core.errors",
}
__all__ = ["__version__", *_API]


def __dir__() -> list[str]:
    """The public API too (loaded on first use): tab completion and help() show it."""
    return sorted({*globals(), *_API})


def __getattr__(name: str) -> Any:
    if name in _API:
        import importlib

        return getattr(importlib.import_module(_API[name]), name)
    raise AttributeError(f"module 'holdframe' has no attribute {name!r}")
