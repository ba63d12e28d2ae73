"""A document's saved contents at one moment, and its encoding: no Qt, safe on any thread or
in a worker process (the autosave encodes and writes there, off the editor's GIL)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from holdframe.core.errors import HoldframeError
from holdframe.core.methods import MethodResult
from holdframe.scene.file import scene_json
from holdframe.scene.model import ABF, Scene
from holdframe.scene.pipeline import EDITOR_KEY

__all__ = ["ABF", "AUTOSAVE_KEY", "EDITOR_KEY", "SceneSnapshot", "autosave_json", "snapshot_json"]

#: The extra key an autosave adds: the file the document belonged to.
AUTOSAVE_KEY = "holdframe_autosave"


@dataclass(frozen=True)
class SceneSnapshot:
    """A document's saved contents at one moment (see `Document.snapshot`): the scene, each
    track's shown result by track id, and the file it belongs to."""

    scene: Scene
    results: dict[str, MethodResult | None] = field(default_factory=dict)
    path: Path | None = None


def snapshot_json(snap: SceneSnapshot, fps: float | None = None) -> dict[str, Any]:
    """A snapshot as a version-2 timed-path object (a pure function: safe on any thread)."""
    if not snap.scene.tracks:
        raise HoldframeError("there is no motion to save")
    return scene_json(snap.scene, snap.results, fps=fps)


def autosave_json(item: tuple) -> dict[str, Any]:
    """The autosave object of ``(snapshot, path of its file or None[, the names of the
    autosaves it is a copy of])``: a restored autosave's copy names the one it was restored
    from, so that one is never offered again once this one is restored or discarded."""
    snapshot, path, *rest = item
    info: dict[str, Any] = {"path": path}
    if rest and rest[0]:
        info["copies_of"] = list(rest[0])
    return {**snapshot_json(snapshot), AUTOSAVE_KEY: info}
