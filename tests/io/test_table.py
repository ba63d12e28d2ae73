"""The format table: choice by suffix (longest first), by --format and by content on stdin;
the CLI writes every format; bad requests are one-line errors that leave OUT alone."""

from __future__ import annotations

import io as _io
import json
import sys

import pytest

from holdframe import io
from holdframe.cli import main
from holdframe.resources import asset
from tests.test_cli import run

STROKE = asset("examples/stroke.json")
HOP = asset("examples/mocap/cmu_131_03_start_hop_stop.bvh")


@pytest.mark.parametrize(
    ("name", "fmt"),
    [
        ("a.json", "json"),
        ("A.LOTTIE.JSON", "lottie"),
        ("a.lottie", "dotlottie"),
        ("b.waapi.json", "waapi-json"),
        ("c.svg", "svg"),
        ("c.css", "css"),
        ("c.js", "waapi"),
        ("d.csv", "csv"),
        ("d.frames.txt", "frames"),
        ("e.gif", "gif"),
        ("e.mp4", "mp4"),
        ("f.bvh", "bvh"),
    ],
)
def test_suffix_chooses_the_format_longest_match_first(name, fmt):
    assert io.format_for_path(name).name == fmt


def test_every_format_has_a_filter_and_a_suggested_name():
    for fmt in io.FORMATS.values():
        assert fmt.file_filter.startswith(fmt.label) and "*" + fmt.suffixes[0] in fmt.file_filter
        assert fmt.suggested_name("walk-retimed") == "walk-retimed" + fmt.suffixes[0]
    assert "*.bvh" in io.open_filter() and "*.json" in io.open_filter()


def test_stdin_is_read_by_content():
    assert io.reader_for("-", HOP.read_text()).name == "bvh"
    assert io.reader_for("-", STROKE.read_text()).name == "json"


class Cli:
    """The `holdframe` command run in this process: status, stdout and stderr."""

    def __init__(self, capsys, monkeypatch):
        self.capsys, self.monkeypatch = capsys, monkeypatch

    def __call__(self, *args, stdin: str | None = None) -> tuple[int, str, str]:
        if stdin is not None:
            stream = _io.TextIOWrapper(_io.BytesIO(stdin.encode()), encoding="utf-8")
            self.monkeypatch.setattr(sys, "stdin", stream)
        try:
            code = main([str(a) for a in args])
        except SystemExit as exc:
            code = exc.code
        out = self.capsys.readouterr()
        return code, out.out, out.err


@pytest.fixture
def cli(capsys, monkeypatch):
    return Cli(capsys, monkeypatch)


def test_the_installed_command_writes_by_suffix(tmp_path):
    out = tmp_path / "stroke.svg"
    proc = run("retime", STROKE, "-o", out)
    assert proc.returncode == 0, proc.stderr
    assert out.read_bytes().startswith(b"<?xml")


@pytest.mark.parametrize(
    ("suffix", "starts"),
    [
        (".lottie.json", b'{"v":'),
        (".lottie", b"PK\x03\x04"),
        (".gif", b"GIF89a"),
        (".css", b"/*"),
        (".js", b"// "),
    ],
)
def test_retime_writes_each_suffix(cli, tmp_path, suffix, starts):
    out = tmp_path / f"stroke{suffix}"
    assert cli("retime", STROKE, "-o", out)[0] == 0
    assert out.read_bytes().startswith(starts)


def test_format_option_overrides_the_suffix_and_stdout_works(cli):
    code, out, err = cli("retime", STROKE, "-o", "-", "--format", "lottie")
    assert code == 0, err
    assert json.loads(out)["fr"] == 24
    code, out, err = cli("retime", "-", "-o", "-", "--format", "csv", stdin=HOP.read_text())
    assert code == 0, err
    assert out.startswith("track,frame,t_s,p0_bvh,")


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("--format", "flash"), "unknown format 'flash' (one of: json, bvh, lottie"),
        ((), "this export needs a 2-D motion"),
    ],
)
def test_bad_export_requests_are_one_line_errors_and_write_nothing(cli, tmp_path, args, message):
    out = tmp_path / "hop.svg"
    code, _, err = cli("retime", HOP, "-o", out, *args)
    assert code == 2
    assert err.count("\n") == 1 and message in err, err
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_a_bad_angle_scale_is_a_one_line_error(cli, tmp_path):
    src = tmp_path / "tumble.json"
    assert cli("simulate", "tumble", "--no-retime", "-o", src)[0] == 0
    data = json.loads(src.read_text())
    data["rigid_body"]["angle_scale"] = "abc"
    src.write_text(json.dumps(data))
    code, _, err = cli("retime", src, "-o", tmp_path / "t.svg")
    assert code == 2
    assert err == (
        "holdframe: error: tumble.json: rigid_body.angle_scale: must be a number from 0 to 1000 "
        "px, got 'abc'\n"
    )
    assert not (tmp_path / "t.svg").exists()


def test_bvh_to_json_still_writes_a_timed_path(cli, tmp_path):
    out = tmp_path / "hop.json"
    assert cli("retime", HOP, "-o", out, "--fps", "30")[0] == 0
    data = json.loads(out.read_text())
    assert data["units"]["pose"] == "bvh-joints" and data["retimed"]["fps"] == 30


def test_a_gif_goes_to_stdout_too():
    import subprocess

    proc = subprocess.run(
        [sys.executable, "-m", "holdframe", "retime", str(STROKE), "-o", "-", "--format", "gif"],
        capture_output=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    from PIL import Image

    with Image.open(_io.BytesIO(proc.stdout)) as gif:
        assert gif.format == "GIF" and gif.n_frames > 10
