"""tools/blender_import.py run in Blender itself (headless): one key per frame at the chart rate,
positions against the retimed motion. Marked `blender`: `pytest -m blender` runs these."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from holdframe.cli import main
from holdframe.resources import asset
from tests.io.conftest import FPS, expected_frame_count

pytestmark = pytest.mark.blender
TOOL = Path(__file__).resolve().parents[2] / "tools" / "blender_import.py"
SCALE = 0.01  # m per px, the tool's default


def _blender(path: Path, tmp_path: Path) -> dict:
    exe = shutil.which("blender")
    if exe is None:
        if os.environ.get("CI"):
            pytest.fail("blender is not installed (.ci/run installs it)")
        pytest.skip("blender is not installed (Debian: apt-get install blender)")
    dump = tmp_path / f"{path.stem}-blender.json"
    run = subprocess.run(
        [
            exe,
            "-b",
            "--factory-startup",
            "--python",
            str(TOOL),
            "--",
            str(path),
            "--dump",
            str(dump),
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert run.returncode == 0 and dump.exists(), run.stdout[-2000:] + run.stderr[-2000:]
    return json.loads(dump.read_text())


@pytest.mark.parametrize("name", ["sketch", "rigid", "keyframes"])
def test_timed_path_imports_with_a_key_per_frame(cases, tmp_path, name):
    case = cases[name]
    path = tmp_path / f"{name}.json"
    assert main(["retime", str(case.source), "-o", str(path), "--fps", "24"]) == 0
    got = _blender(path, tmp_path)
    assert got["fps"] == FPS and got["frame_start"] == 1
    assert got["frame_end"] == len(case.t)
    loc = np.asarray([f["location"] for f in got["frames"]])
    xy = np.c_[loc[:, 0], -loc[:, 2]] / SCALE
    angle = np.degrees([f["rotation"][1] for f in got["frames"]])
    err = np.linalg.norm(xy - case.xy, axis=1)
    assert err.max() <= 0.5, f"frame {err.argmax()} is {err.max():.3f} px off"
    holds = case.holds()
    np.testing.assert_array_equal(xy[holds], xy[holds - 1])
    if case.angle is not None:
        diff = (angle - np.degrees(case.angle) + 180) % 360 - 180
        assert np.abs(diff).max() <= 0.05


def test_bvh_imports_as_an_armature_at_its_frame_rate(tmp_path):
    import bvhio

    source = asset("examples/mocap/cmu_131_03_start_hop_stop.bvh")
    out, ref = tmp_path / "hop.bvh", tmp_path / "hop.json"
    assert main(["retime", str(source), "-o", str(out), "--fps", "24"]) == 0
    assert main(["retime", str(source), "-o", str(ref), "--fps", "24"]) == 0
    got = _blender(out, tmp_path)
    original = bvhio.readAsBvh(str(source))
    duration = (original.FrameCount - 1) * original.FrameTime
    assert got["type"] == "ARMATURE" and got["bones"][0] == original.Root.Name
    assert got["fps"] == FPS and got["frame_start"] == 1
    assert got["frame_end"] == expected_frame_count(duration)
    warp = np.asarray(json.loads(ref.read_text())["retimed"]["source_t"])
    times = np.arange(original.FrameCount) * original.FrameTime
    root = np.asarray([list(k.Position) for k in original.Root.Keyframes])
    expected = np.c_[[np.interp(warp, times, root[:, i]) for i in range(3)]].T
    # BVH is Y-up; Blender is Z-up: (x, y, z) → (x, −z, y), scaled
    head = np.asarray(got["root_head"]) / SCALE
    np.testing.assert_allclose(np.c_[head[:, 0], head[:, 2], -head[:, 1]], expected, atol=0.05)


def test_squash_and_orient_import_as_scale_and_rotation_keys(cases, tmp_path):
    """The sprite's map in Blender (an empty's squash, its child's turn) is the file's pose
    R(axis) · diag(sx, 1/sx) · R(angle − axis) at every frame, within 1° and 1 %."""
    from holdframe.core.deform import Pose

    path = tmp_path / "squash.json"
    options = ["--fps", "24", "--orient", "--squash", "1"]
    assert main(["retime", str(cases["sketch"].source), "-o", str(path), *options]) == 0
    deform = json.loads(path.read_text())["retimed"]["deform"]
    sx = np.asarray(deform["sx"])
    want = Pose(np.asarray(deform["angle"]), np.asarray(deform["axis"]), sx, 1 / sx).matrix()
    got = _blender(path, tmp_path)
    flip = np.diag([1.0, -1.0])  # sheet (x, y down) is Blender's (x, −z)
    drawn = np.asarray([flip @ np.asarray(f["xz"]) @ flip for f in got["frames"]])
    np.testing.assert_allclose(drawn, want, atol=0.01)


@pytest.mark.parametrize("deform", [[], ["--orient", "--squash", "1"]], ids=["plain", "squashed"])
def test_a_png_sprite_imports_as_a_textured_plane_placed_as_holdframe_places_it(
    cases, tmp_path, deform
):
    """The plane shows the picture at its size, its anchor on the path, through the file's pose
    (R(axis) · diag(sx, 1/sx) · R(angle − axis)) at every frame."""
    from PIL import Image

    from holdframe.core.deform import Pose

    picture = tmp_path / "ship.png"
    Image.new("RGBA", (40, 20), (200, 40, 40, 255)).save(picture)
    path = tmp_path / "sprite.json"
    options = ["--fps", "24", "--sprite", str(picture), *deform]
    assert main(["retime", str(cases["sketch"].source), "-o", str(path), *options]) == 0
    data = json.loads(path.read_text())
    data["look"]["anchor"], data["look"]["size"] = [0.25, 0.75], 30.0
    path.write_text(json.dumps(data))
    got = _blender(path, tmp_path)
    frames = got["frames"]
    assert frames[0]["image"] == [str(picture), 40, 20]
    w, h = 30.0, 15.0  # the larger side at the look's size, the picture's proportions
    local = np.array([[-0.25 * w, 0.25 * h], [0.75 * w, 0.25 * h], [0.75 * w, -0.75 * h],
                      [-0.25 * w, -0.75 * h]])  # fmt: skip
    if deform:
        d = data["retimed"]["deform"]
        sx = np.asarray(d["sx"])
        maps = Pose(np.asarray(d["angle"]), np.asarray(d["axis"]), sx, 1 / sx).matrix()
    else:
        maps = np.broadcast_to(np.eye(2), (len(frames), 2, 2))
    want = cases["sketch"].xy[:, None, :] + np.einsum("kij,cj->kci", maps, local)
    corners = np.asarray([f["corners"] for f in frames])  # Blender metres on the XZ plane
    drawn = np.stack([corners[..., 0], -corners[..., 2]], axis=-1) / SCALE
    np.testing.assert_allclose(drawn, want, atol=0.05)


def test_a_timed_path_written_at_its_own_times_imports_on_the_drawn_path(tmp_path):
    """Without --fps the script drew a line between two stored retimed samples: 3.7 px off the
    path holdframe shows on the example stroke; it takes the pose the stored warp shows there
    (on the path; the file holds the warp at its own samples only: within ~1 px of the frames
    holdframe writes at --fps, which are exact)."""
    import csv

    path, table = tmp_path / "own.json", tmp_path / "own.csv"
    assert main(["retime", str(asset("examples/stroke.json")), "-o", str(path)]) == 0
    assert (
        main(["retime", str(asset("examples/stroke.json")), "-o", str(table), "--fps", "24"]) == 0
    )
    with table.open(newline="") as fh:
        want = np.asarray([[float(r["x_px"]), float(r["y_px"])] for r in csv.DictReader(fh)])
    got = _blender(path, tmp_path)
    loc = np.asarray([f["location"] for f in got["frames"]])
    xy = np.c_[loc[:, 0], -loc[:, 2]] / SCALE
    assert len(xy) == len(want)
    err = np.linalg.norm(xy - want, axis=1)
    assert err.max() <= 1.5, f"frame {err.argmax()} is {err.max():.3f} px off"
