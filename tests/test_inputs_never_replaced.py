"""Issue 23, data loss: no input file is ever replaced by an output, whatever the path, link or
stream; a JSON written from a capture keeps the capture."""

import json
import os
import subprocess
import sys

import pytest

from holdframe.cli import main
from holdframe.resources import asset
from holdframe.scene.file import read_scene
from holdframe.sources.bvh import load_bvh
from tests.same_bytes import assert_same_bytes
from tests.test_reliability import assert_one_line_error, cli

STROKE = asset("examples/stroke.json")
WAVE = asset("examples/wave.json")
HOP = asset("examples/mocap/cmu_131_03_start_hop_stop.bvh")


def _copy(source, target):
    target.write_bytes(source.read_bytes())
    return target


@pytest.mark.parametrize("source", [STROKE, HOP], ids=["timed path", "capture"])
@pytest.mark.parametrize("how", ["same name", "symlink", "hard link"])
@pytest.mark.parametrize("fmt", [None, "json", "bvh", "csv", "svg"])
def test_retime_never_writes_over_its_input(tmp_path, source, how, fmt):
    original = _copy(source, tmp_path / source.name)
    out = original
    if how == "symlink":
        out = tmp_path / ("link" + source.suffix)
        out.symlink_to(original)
    elif how == "hard link":
        out = tmp_path / ("hard" + source.suffix)
        os.link(original, out)
    before = original.read_bytes()
    status, err = cli("retime", original, "-o", out, *(["--format", fmt] if fmt else []))
    assert_one_line_error(status, err, "replace the input")
    assert_same_bytes(original, before, original)


@pytest.mark.parametrize("given", ["option", "file"])
def test_retime_never_writes_over_a_tracks_sprite(tmp_path, given):
    from PySide6.QtGui import QImage

    sprite = tmp_path / "ball.png"
    image = QImage(8, 8, QImage.Format.Format_ARGB32)
    image.fill(0xFFFF0000)
    assert image.save(str(sprite))
    before = sprite.read_bytes()
    source = _copy(STROKE, tmp_path / "in.json")
    if given == "file":  # the sprite the file's look names
        with_sprite = tmp_path / "with-sprite.json"
        assert main(["retime", str(source), "-o", str(with_sprite), "--sprite", str(sprite)]) == 0
        args = ["retime", with_sprite, "-o", sprite]
    else:
        args = ["retime", source, "-o", sprite, "--sprite", sprite]
    args += ["--format", "json"]  # (else ".png" names no format: refused before the sprite)
    status, err = cli(*args)
    assert_one_line_error(status, err, "a track's sprite")
    assert_same_bytes(sprite, before, sprite)


def test_a_symlink_given_as_input_is_seen_as_its_target(tmp_path):
    original = _copy(HOP, tmp_path / "hop.bvh")
    link = tmp_path / "link.json"  # named like a timed path, pointing at the capture
    link.symlink_to(original)
    status, err = cli("retime", link, "-o", original, "--format", "json")
    assert_one_line_error(status, err, "replace the input")
    assert_same_bytes(original, HOP, original)


@pytest.mark.parametrize("source", [STROKE, HOP], ids=["timed path", "capture"])
def test_stdin_redirected_from_the_output_is_refused(tmp_path, source):
    original = _copy(source, tmp_path / source.name)
    before = original.read_bytes()
    with open(original, "rb") as stdin:
        proc = subprocess.run(
            [sys.executable, "-m", "holdframe", "retime", "-", "-o", str(original)],
            stdin=stdin,
            capture_output=True,
            text=True,
            timeout=120,
        )
    assert_one_line_error(proc.returncode, proc.stderr, "standard input")
    assert_same_bytes(original, before, original)


@pytest.mark.parametrize("source", [WAVE, HOP], ids=["timed path", "capture"])
def test_compare_never_writes_its_report_over_the_motion(tmp_path, source):
    original = _copy(source, tmp_path / source.name)
    before = original.read_bytes()
    status, err = cli("compare", original, "-o", original)
    assert_one_line_error(status, err, "replace the input")
    assert_same_bytes(original, before, original)


def test_a_json_written_from_a_capture_keeps_the_capture(tmp_path):
    out = tmp_path / "hop.json"
    assert main(["retime", str(HOP), "-o", str(out), "--sigma-s", "0.2"]) == 0
    data = json.loads(out.read_text())
    assert data["units"]["pose"] == "bvh-joints"
    assert "mocap" in data and "HIERARCHY" in data["mocap"]["bvh"]
    # and it reads back as the same capture, hierarchy and all, retimed again from the JSON
    track = read_scene(out).scene.tracks[0]
    assert track.kind == "mocap"
    hop = load_bvh(HOP)
    assert [j.name for j in track.motion.bvh.joints] == [j.name for j in hop.joints]
    again = tmp_path / "again.bvh"
    assert main(["retime", str(out), "-o", str(again)]) == 0
    assert [j.name for j in load_bvh(again).joints] == [j.name for j in hop.joints]
