"""``holdframe retime --sprite IMAGE --orient --squash A``: every track's look, set from the
command line (in-process for the error cases, once through the installed command), saved with
each track, and the file's ``retimed.deform`` is the pipeline's pose at its times."""

from __future__ import annotations

import json
import shutil
import subprocess

import jsonschema
import numpy as np
import pytest

from holdframe.cli import main
from holdframe.resources import asset
from holdframe.scene.file import read_scene
from holdframe.scene.pipeline import evaluate

SCHEMA = json.loads(asset("timed-path.schema.json").read_text())


def run(*args) -> int:
    return main([str(a) for a in args])


@pytest.mark.parametrize(
    ("options", "message"),
    [
        (["--squash", "2"], "argument --squash: must be a number from 0 to 1, got 2"),
        (["--squash", "nan"], "argument --squash: must be a number from 0 to 1"),
        (["--squash", "lots"], "argument --squash: must be a number, got 'lots'"),
        (["--sprite", "missing.png"], "argument --sprite: missing.png: cannot read the picture"),
        (["--sprite", "{readme}"], "not a PNG or SVG picture"),
        (["--orient", "yes"], "unrecognized arguments: yes"),
    ],
)
def test_bad_squash_and_orient_options_are_one_line(tmp_path, capsys, options, message):
    out = tmp_path / "out.json"
    options = [o.replace("{readme}", str(asset("timed-path.schema.json"))) for o in options]
    with pytest.raises(SystemExit) as exc:
        run("retime", asset("examples/stroke.json"), "-o", out, *options)
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith("holdframe: error: ") and message in err, err
    assert err.count("\n") == 1 and not out.exists()


def test_squash_and_orient_options_set_every_tracks_look(tmp_path):
    scene_file = tmp_path / "two.json"
    assert run("retime", asset("examples/stroke.json"), "-o", tmp_path / "a.json") == 0
    one = json.loads((tmp_path / "a.json").read_text())
    body = {k: v for k, v in one.items() if k not in ("format", "version")}
    scene_file.write_text(
        json.dumps(
            {
                "format": "holdframe.timed-path",
                "version": 2,
                "tracks": [{"name": "a", **body}, {"name": "b", **body, "offset": 0.5}],
            }
        )
    )
    sprite = asset("sprites/blob.svg")
    out = tmp_path / "out.json"
    options = ["--sprite", sprite, "--orient", "--squash", "0.7", "--fps", "24"]
    assert run("retime", scene_file, "-o", out, *options) == 0
    data = json.loads(out.read_text())
    jsonschema.Draft202012Validator(SCHEMA).validate(data)
    scene = read_scene(out).scene
    for track, written in zip(scene.tracks, data["tracks"], strict=True):
        look = track.look
        assert (look.sprite, look.orient, look.squash) == (str(sprite), True, 0.7)
        # the file's pose is the pipeline's at the written times
        t = np.asarray(written["retimed"]["t"])
        pose = evaluate(track).deform(t)
        deform = written["retimed"]["deform"]
        np.testing.assert_allclose(deform["angle"], pose.angle, atol=1e-9)
        np.testing.assert_allclose(deform["sx"], pose.sx, rtol=1e-9)
        assert max(deform["sx"]) > 1.05 and min(deform["sx"]) < 1.0


def test_squash_option_through_the_installed_command(tmp_path):
    exe = shutil.which("holdframe")
    if exe is None:
        pytest.skip("the holdframe command is not installed")
    out = tmp_path / "ball.json"
    done = subprocess.run(
        [exe, "retime", str(asset("examples/bounce.json")), "-o", str(out), "--squash", "0.5"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    data = json.loads(out.read_text())
    assert data["look"]["squash"] == 0.5 and not data["look"]["orient"]
    assert len(data["retimed"]["deform"]["sx"]) == len(data["retimed"]["t"])
