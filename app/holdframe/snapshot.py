"""A document's saved contents at one moment, and its encoding: no Qt, safe on any thread or
in a worker process (the autosave encodes and writes there, off the editor's GIL)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from holdframe.core.errors import HoldframeError
from holdframe.core.methods import MethodResult, run_method
from holdframe.core.timed_path import timed_path_json
from holdframe.core.timing import TIMING_KEY, TimingEdits, timed_result, timing_json
from holdframe.core.trajectory import CHART_FPS, FloatArray
from holdframe.motion import Motion, kind_extra, kind_keys

ABF = "animation-bilateral"
#: The extra key holding the editor's state: the shown method and the other methods' settings.
EDITOR_KEY = "holdframe_editor"
#: The extra key an autosave adds: the file the document belonged to.
AUTOSAVE_KEY = "holdframe_autosave"


@dataclass(frozen=True)
class DocumentSnapshot:
    """A document's saved contents at one moment (see `Document.snapshot`)."""

    motion: Motion | None
    method: str
    settings: dict[str, dict[str, Any]]
    result: MethodResult | None
    units: dict[str, str]
    extra: dict[str, Any]
    path: Path | None
    timing: TimingEdits = field(default_factory=TimingEdits)
    chart_fps: float = CHART_FPS
    extremes: FloatArray = field(default_factory=lambda: np.zeros(0))


def extra_json(snap: DocumentSnapshot) -> dict[str, Any]:
    """The extra keys a save writes: the file's own, the timing edits, the kind's, the editor's."""
    extra = {k: v for k, v in snap.extra.items() if k not in (*kind_keys(), EDITOR_KEY, TIMING_KEY)}
    if not snap.timing.empty or snap.chart_fps != CHART_FPS:
        extra[TIMING_KEY] = timing_json(snap.timing, snap.chart_fps)
    extra.update(kind_extra(snap.motion))
    others = {k: v for k, v in snap.settings.items() if k != ABF}
    extra[EDITOR_KEY] = {"method": snap.method, "settings": others}
    return extra


def snapshot_json(
    snap: DocumentSnapshot, fps: float | None = None, result: str | None = None
) -> dict[str, Any]:
    """A snapshot as a timed-path object (a pure function: safe on any thread).

    ``retimed`` and ``filter`` hold the animation bilateral filter's result for a save, or
    the shown method's (``result="shown"``) for an export.
    """
    if snap.motion is None or snap.result is None:
        raise HoldframeError("there is no motion to save")
    original = snap.motion.trajectory
    if result == "shown" or snap.method == ABF:
        shown = snap.result
    else:  # a save keeps the filter's result, with the animator's timing
        shown, _ = timed_result(
            run_method(ABF, original, snap.settings[ABF]),
            snap.timing,
            extremes=snap.extremes,
            fps=snap.chart_fps,
        )
    return timed_path_json(
        original,
        shown,
        fps=fps,
        auto_sigma_v=snap.settings[shown.name].get("sigma_v", 0) is None,
        units=snap.units,
        extra=extra_json(snap),
        pressure=snap.motion.pressure,
    )


def autosave_json(item: tuple[DocumentSnapshot, str | None]) -> dict[str, Any]:
    """The autosave object of ``(snapshot, path of its file or None)``."""
    snapshot, path = item
    return {**snapshot_json(snapshot), AUTOSAVE_KEY: {"path": path}}
