"""tools/blender_import.py refuses a rate or a file it cannot import in one line, before it needs
Blender (run here with plain Python, as Blender would run it: as ``__main__``). Before, a NaN end
time or ``--fps NaN`` looped forever."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

TOOL = Path(__file__).resolve().parents[2] / "tools" / "blender_import.py"
MOTION = {"t": [0.0, 0.5, 1.0], "points": [[0.0, 0.0], [10.0, 5.0], [20.0, 0.0]]}


def timed_path(tmp_path: Path, text_of_end: str = "1.0", **motion) -> Path:
    data = {"format": "holdframe.timed-path", "version": 1, "original": {**MOTION, **motion}}
    path = tmp_path / "in.json"
    path.write_text(json.dumps(data).replace("1.0]", f"{text_of_end}]", 1))
    return path


def run_tool(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, str(TOOL), "--", *args], capture_output=True, text=True, timeout=60
    )


@pytest.mark.parametrize(
    ("end", "options", "fragment"),
    [
        ("NaN", [], "NaN is not allowed"),
        ("Infinity", [], "Infinity is not allowed"),
        ("1e400", [], "out of range"),
        ("1.0", ["--fps", "nan"], "--fps"),
        ("1.0", ["--fps", "inf"], "--fps"),
        ("1.0", ["--fps", "0"], "--fps"),
        ("1.0", ["--fps", "-24"], "--fps"),
        ("1.0", ["--fps", "1e9"], "timeline"),
        ("1.0", ["--scale", "nan"], "--scale"),
    ],
)
def test_a_rate_or_time_it_cannot_import_is_one_line_and_exit_2(tmp_path, end, options, fragment):
    done = run_tool(str(timed_path(tmp_path, end)), *options)
    assert done.returncode == 2, done.stderr
    assert done.stderr.startswith("blender_import.py: error: ") and done.stderr.count("\n") == 1
    assert fragment in done.stderr and "Traceback" not in done.stderr


def test_a_valid_file_passes_every_check_and_goes_on_to_blender(tmp_path):
    done = run_tool(str(timed_path(tmp_path)), "--fps", "24")
    # plain Python has no bpy: the checks passed and the tool reached Blender's module
    assert "No module named 'bpy'" in done.stderr


def test_track_scene_frames_put_each_track_at_its_offset(tmp_path):
    """A scene imports as one object per visible track (captures apart), each track's pose at
    scene frame k its retimed pose at k / F less its offset, held outside its own time."""
    import importlib.util

    from holdframe.cli import main
    from holdframe.scene.file import scene_json
    from tests.scene.test_tracks import three_track_scene

    spec = importlib.util.spec_from_file_location("blender_import", TOOL)
    tool = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tool)
    scene = tmp_path / "scene.json"
    scene.write_text(json.dumps(scene_json(three_track_scene())))
    out = tmp_path / "out.json"
    assert main(["retime", str(scene), "-o", str(out), "--fps", "24"]) == 0
    data = json.loads(out.read_text())
    rate, tracks = tool.scene_frames(data, None)
    assert rate == 24 and [name for name, _, _ in tracks] == ["ball", "shadow"]  # walker: hidden
    starts = [t["offset"] + t["retimed"]["t"][0] for t in data["tracks"][:2]]
    start = min(starts)
    for (_name, obj, frames), track in zip(tracks, data["tracks"][:2], strict=True):
        t = np.asarray(obj["retimed"]["t"])
        xy = np.asarray(obj["retimed"]["points"])
        for k in (0, 5, len(frames) // 2, len(frames) - 1):
            local = np.clip(start + k / 24 - track["offset"], t[0], t[-1])
            expected = [np.interp(local, t, xy[:, 0]), np.interp(local, t, xy[:, 1])]
            np.testing.assert_allclose(frames[k][:2], expected, atol=1e-9)


def test_track_a_capture_left_out_of_the_import_is_named(tmp_path):
    """A scene's visible capture track is not imported (BVH is its way into Blender): the
    tool says so and how, where it used to leave it out without a word."""
    from dataclasses import replace

    from holdframe.scene.file import scene_json
    from tests.scene.test_tracks import three_track_scene

    scene = three_track_scene()
    shown = scene.with_track(replace(scene.tracks[2], visible=True))
    for each, said in ((scene, False), (shown, True)):
        path = tmp_path / "scene.json"
        path.write_text(json.dumps(scene_json(each)))
        done = run_tool(str(path))
        assert "No module named 'bpy'" in done.stderr  # every check passed
        note = "left out the capture track 'walker': import it as BVH"
        assert (note in done.stdout) is said, done.stdout
        if said:
            assert "--track walker -o capture.bvh" in done.stdout


@pytest.mark.parametrize(
    ("deform", "fragment"),
    [
        ({"angle": [0, 0, 0], "axis": [0, 0]}, "retimed.deform needs angle, axis and sx"),
        ({"angle": [0, 0, 0], "axis": [0, 0, 0], "sx": [1, 0, 1]}, "sx positive"),
    ],
)
def test_a_squash_and_orient_pose_it_cannot_import_is_one_line(tmp_path, deform, fragment):
    data = {
        "format": "holdframe.timed-path",
        "version": 1,
        "original": MOTION,
        "retimed": {**MOTION, "deform": deform},
    }
    path = tmp_path / "in.json"
    path.write_text(json.dumps(data))
    done = run_tool(str(path))
    assert done.returncode == 2 and fragment in done.stderr, done.stderr
    assert done.stderr.count("\n") == 1 and "Traceback" not in done.stderr
