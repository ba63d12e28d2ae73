"""A whole scene retimed and written: what `holdframe retime SCENE -o OUT` does, written once.

The command line and the API (`holdframe.write_scene`, `holdframe.retime_scene`) call these, so
a scene file retimed by a script is the same, byte for byte, as one retimed by the command. No
Qt here.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from typing import Any

from holdframe.core.errors import HoldframeError
from holdframe.core.methods import MethodResult
from holdframe.scene.model import Scene, Track


def check_budget(track: Track, fps: float | None) -> None:
    """Refuse up front an output beyond the memory budget (`core.limits.MAX_VALUES`)."""
    from holdframe.core.timed_path import check_output_budget
    from holdframe.core.trajectory import frame_times

    motion = track.motion
    if motion.bvh is not None and fps is not None:
        bvh = motion.bvh
        frame_times(0.0, bvh.duration, fps, max(bvh.channel_count, 3 * len(bvh.joints)))
    elif motion.bvh is None:
        check_output_budget(motion.trajectory, True, fps)


@contextlib.contextmanager
def about_track(index: int, count: int) -> Iterator[None]:
    """An error about a track of a scene of several names it as the file does
    (``tracks[1].timing.weights[0]: …``); a one-track file's as they are."""
    try:
        yield
    except HoldframeError as exc:
        if count < 2:
            raise
        text = str(exc)
        joiner = "." if text.startswith("timing.") else ": "
        # (a field named again inside the message is the same track's too)
        text = text.replace(" timing.", f" tracks[{index}].timing.")
        raise HoldframeError(f"tracks[{index}]{joiner}{text}") from exc


def track_result(track: Track, chart_fps: float) -> MethodResult:
    """The track's result (`scene.pipeline.evaluate`, its edits checked strictly). Without
    timing edits that is its method's result as it is: `evaluate` would find the motion's
    extremes and holds (50 ms on 50,000 samples) only to leave it unchanged."""
    from holdframe.scene.pipeline import evaluate, run_base

    if track.timing.empty:
        return run_base(track)
    return evaluate(track, chart_fps, strict=True).result


def retime_scene(scene: Scene, fps: float | None = None) -> dict[str, MethodResult]:
    """Every track's result (by track id), each exactly as it would be alone; every track's
    edits and output size (at ``fps`` frames a second, or its own times) checked before any
    work, an error about a track naming it."""
    from holdframe.scene.pipeline import edits_allowed

    count = len(scene.tracks)
    for index, track in enumerate(scene.tracks):
        with about_track(index, count):
            edits_allowed(track)
            check_budget(track, fps)
    results = {}
    for index, track in enumerate(scene.tracks):
        with about_track(index, count):
            results[track.id] = track_result(track, scene.chart_fps)
    return results


def write_retimed(
    scene: Scene,
    results: dict[str, MethodResult],
    output: str,
    format: Any,
    fps: float | None = None,
    track: str | None = None,
    version: int = 2,
) -> Any:
    """Write the retimed ``scene`` (``results`` as `retime_scene` gives them) to ``output``
    in the `holdframe.io` ``format``: a timed path of every track (of ``version`` 1 for one
    track read from a version-1 file), or an export of its shown tracks (only the one named
    ``track``, if given). Written atomically: a failure leaves ``output`` as it was. Returns
    the export written (None for a timed path), whose `left_out` the caller may note."""
    if format.name == "json":
        from holdframe.core.timed_path import write_json_atomic
        from holdframe.scene.file import scene_json

        data = scene_json(scene, results, fps=fps, version=version, arrays=True)
        write_json_atomic(output, data)
        return None
    from holdframe.scene.pipeline import scene_export

    chosen = [scene.named(track)] if track else None
    export = scene_export(scene, results, fps, chosen)
    format.save(export, output)
    return export


def _refuse_hidden_capture(scene: Scene) -> None:
    """A BVH of the shown tracks when the scene's only captures are hidden or not soloed: an
    error naming them (the writer's own would say the scene has no capture track)."""
    if any(t.kind == "mocap" for t in scene.shown()):
        return
    apart = scene.not_shown("mocap")
    if apart:
        (track, why), *_ = apart
        advice = "show it" if why == "hidden" else "solo it too"
        raise HoldframeError(
            f"a BVH holds a capture track, and the capture track {track.name!r} is {why}: "
            f"{advice}, or name it as the track to write (--track {track.name!r})"
        )


def written_version(read_version: int, tracks: int) -> int:
    """The timed-path version a retimed scene is written as: 1 for one track read from a
    version-1 file (its readers keep reading it), else 2."""
    return 1 if read_version < 2 and tracks == 1 else 2


def retime_and_write(
    scene: Scene,
    output: str,
    format: Any,
    fps: float | None = None,
    track: str | None = None,
    version: int = 2,
) -> Any:
    """`retime_scene` then `write_retimed`, what `holdframe retime` and
    `holdframe.write_scene` do after reading: no picture a track draws is written over, and
    ``track`` is named before any work. Returns what `write_retimed` returns."""
    from holdframe.cli import refuse_overwriting_inputs

    # a track's picture (--sprite, or the file's look) is read by the writer: never written over
    sprites = sorted({t.look.sprite for t in scene.tracks if t.look is not None and t.look.sprite})
    refuse_overwriting_inputs(sprites, output, what="a track's sprite")
    if track:
        scene.named(track)  # before any work
    elif format.name == "bvh":
        _refuse_hidden_capture(scene)
    results = retime_scene(scene, fps)
    return write_retimed(scene, results, output, format, fps, track, version)
