"""The format table: choice by suffix (longest first), by --format and by content on stdin;
the CLI writes every format; bad requests are one-line errors that leave OUT alone."""

from __future__ import annotations

import json

import pytest

from holdframe import io
from holdframe.resources import asset
from tests.test_cli import run

STROKE = asset("examples/stroke.json")
HOP = asset("examples/mocap/cmu_131_03_start_hop_stop.bvh")


@pytest.mark.parametrize(
    ("name", "fmt"),
    [
        ("a.json", "json"),
        ("A.LOTTIE.JSON", "lottie"),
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


@pytest.mark.parametrize(
    ("suffix", "starts"),
    [(".svg", b"<?xml"), (".lottie.json", b'{"v":'), (".gif", b"GIF89a"), (".css", b"/*")],
)
def test_the_installed_command_writes_each_suffix(tmp_path, suffix, starts):
    out = tmp_path / f"stroke{suffix}"
    proc = run("retime", STROKE, "-o", out)
    assert proc.returncode == 0, proc.stderr
    assert out.read_bytes().startswith(starts)


def test_format_option_overrides_the_suffix_and_stdout_works(tmp_path):
    proc = run("retime", STROKE, "-o", "-", "--format", "lottie")
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["fr"] == 24
    proc = run("retime", "-", "-o", "-", "--format", "csv", stdin=HOP.read_text())
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith("frame,t_s,p0_bvh,")


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("--format", "flash"), "unknown format 'flash' (one of: json, bvh, lottie"),
        ((), "this export needs a 2-D motion"),
    ],
)
def test_bad_export_requests_are_one_line_errors_and_write_nothing(tmp_path, args, message):
    out = tmp_path / "hop.svg"
    proc = run("retime", HOP, "-o", out, *args)
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and message in proc.stderr, proc.stderr
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_a_bad_angle_scale_is_a_one_line_error(tmp_path):
    src = tmp_path / "tumble.json"
    assert run("simulate", "tumble", "--no-retime", "-o", src).returncode == 0
    data = json.loads(src.read_text())
    data["rigid_body"]["angle_scale"] = "abc"
    src.write_text(json.dumps(data))
    proc = run("retime", src, "-o", tmp_path / "t.svg")
    assert proc.returncode == 2
    assert proc.stderr == (
        "holdframe: error: rigid_body.angle_scale: must be a positive number (px), got 'abc'\n"
    )


def test_bvh_to_json_still_writes_a_timed_path(tmp_path):
    out = tmp_path / "hop.json"
    assert run("retime", HOP, "-o", out, "--fps", "30").returncode == 0
    assert json.loads(out.read_text())["units"]["pose"] == "bvh-joints"
