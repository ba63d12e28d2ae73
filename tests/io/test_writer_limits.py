"""Writers at the edges of what a file may hold (issue 23): odd unit names, coordinates near the
allowed limit, motions shorter than a frame, a full disk, very long previews. Each either writes
a file its reader, player or validator takes, or fails with one line and writes nothing."""

from __future__ import annotations

import csv
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import holdframe
from holdframe.cli import main
from tests.io.conftest import write_timed_path

TEXT_EXPORTS = [".svg", ".css", ".js", ".waapi.json", ".lottie.json", ".csv", ".frames.txt"]


def _call(capsys, *args) -> tuple[int, str]:
    try:
        code = main([str(a) for a in args])
    except SystemExit as exc:
        code = exc.code
    return code, capsys.readouterr().err


def _raw_timed_path(path: Path, text_units: str, t, points) -> Path:
    """A timed path whose units object is written as raw JSON text (escapes kept as written)."""
    body = json.dumps({"t": list(t), "points": np.asarray(points).tolist()})
    path.write_text(
        '{"format": "holdframe.timed-path", "version": 1, "units": ' + text_units
        + ', "original": ' + body + "}"
    )  # fmt: skip
    return path


STROKE_T = np.linspace(0.0, 1.0, 61)
STROKE_P = np.c_[100 + 300 * STROKE_T, 100 + 80 * np.sin(5 * STROKE_T)]
#: Within the allowed magnitude (1e100), and far beyond any video frame.
FAR = STROKE_P * (9e99 / np.abs(STROKE_P).max())


@pytest.mark.parametrize(
    "space", ['"\\ud800"', '"a,b c"', '"m\\u0000"', '"µm"', '"x\\"y"', '"\\n#"']
)
def test_odd_space_units_give_valid_csv_and_frame_lists(tmp_path, capsys, space):
    src = _raw_timed_path(tmp_path / "odd.json", '{"time": "s", "space": ' + space + "}",
                          STROKE_T, STROKE_P)  # fmt: skip
    for suffix in (".csv", ".frames.txt"):
        out = tmp_path / f"odd{suffix}"
        code, err = _call(capsys, "retime", src, "-o", out, "--fps", "24")
        assert code == 0, err
        text = out.read_bytes().decode("utf-8")  # valid UTF-8, whatever the unit
        if suffix == ".csv":
            rows = list(csv.reader(text.splitlines()))
            assert len(rows[0]) == len(rows[1]) == 6  # track, frame, t, x, y, source_t
            assert rows[0][3].startswith("x_")
        else:
            comments = [line for line in text.splitlines() if line.startswith("#")]
            assert len(comments) == 2 and len(comments[1].split()) == 3  # "#", x_…, y_…
    if space == '"µm"':
        assert "x_µm" in (tmp_path / "odd.csv").read_text(encoding="utf-8")


@pytest.mark.parametrize("suffix", [".gif", ".mp4"])
def test_coordinates_near_the_limit_are_a_one_line_error_for_previews(tmp_path, capsys, suffix):
    src = write_timed_path(tmp_path / "far.json", STROKE_T, FAR)
    out = tmp_path / f"far{suffix}"
    code, err = _call(capsys, "retime", src, "-o", out)
    assert code == 2 and err.count("\n") == 1
    assert "the preview would be" in err and "px a side" in err, err
    assert not out.exists() and sorted(p.name for p in tmp_path.iterdir()) == ["far.json"]
    with pytest.raises(holdframe.HoldframeError, match="the preview would be"):
        holdframe.write(tmp_path / f"api{suffix}", STROKE_T, -FAR)
    assert not (tmp_path / f"api{suffix}").exists()


@pytest.mark.parametrize("suffix", TEXT_EXPORTS)
def test_coordinates_near_the_limit_write_finite_text_or_one_line(tmp_path, capsys, suffix):
    src = write_timed_path(tmp_path / "far.json", STROKE_T, FAR)
    out = tmp_path / f"far{suffix}"
    code, err = _call(capsys, "retime", src, "-o", out)
    if code == 0:
        _assert_finite_text(out)
    else:
        assert code == 2 and err.count("\n") == 1 and not out.exists()


def _assert_finite_text(path: Path) -> None:
    text = path.read_text()
    assert not re.search(r"(?i)\bnan\b|\binf(inity)?\b", text), path.name
    if path.name.endswith(".json"):
        json.loads(text, parse_constant=lambda name: pytest.fail(f"{name} in {path.name}"))


def _tiny(tmp_path: Path, kind: str) -> Path:
    if kind == "bvh":
        path = tmp_path / "tiny.bvh"
        path.write_text(
            "HIERARCHY\nROOT hips\n{\n  OFFSET 0 0 0\n  CHANNELS 3 Xposition Yposition Zposition\n"
            "  End Site\n  {\n    OFFSET 0 1 0\n  }\n}\nMOTION\nFrames: 2\nFrame Time: 1e-9\n"
            "0 0 0\n1 2 3\n"
        )
        return path
    return write_timed_path(tmp_path / "tiny.json", [0.0, 1e-9], [[0.0, 0.0], [5.0, 3.0]])


@pytest.mark.parametrize(
    ("kind", "suffix"),
    [("json", suffix) for suffix in TEXT_EXPORTS] + [("json", ".json"), ("bvh", ".csv")],
)
def test_a_motion_shorter_than_a_frame_never_writes_nan(tmp_path, capsys, kind, suffix):
    src = _tiny(tmp_path, kind)
    out = tmp_path / f"out{suffix}"
    code, err = _call(capsys, "retime", src, "-o", out, "--fps", "24")
    if code == 0:
        _assert_finite_text(out)
        if suffix == ".json":  # its own reader takes it back
            holdframe.read(out)
    else:
        assert code == 2 and err.count("\n") == 1, err
        assert not out.exists()


@pytest.fixture
def full_disk(tmp_path):
    """A 16 KiB tmpfs, so a write fails with ENOSPC (root only; skips elsewhere)."""
    folder = tmp_path / "small"
    folder.mkdir()
    if os.geteuid() != 0:
        pytest.skip("mounting a small tmpfs needs root")
    made = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", "size=16k", "tmpfs", str(folder)], capture_output=True
    )
    if made.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {made.stderr.decode().strip()}")
    yield folder
    subprocess.run(["umount", str(folder)], check=False)


@pytest.mark.parametrize("suffix", [".mp4", ".gif"])
def test_a_preview_onto_a_full_disk_is_one_line_about_the_disk(full_disk, tmp_path, capsys, suffix):
    t = np.linspace(0, 4, 481)
    src = write_timed_path(tmp_path / "long.json", t, np.c_[200 * t, 300 * np.sin(10 * t)])
    out = full_disk / f"long{suffix}"
    code, err = _call(capsys, "retime", src, "-o", out)
    assert code == 2
    assert err.count("\n") == 1 and "No space left on device" in err, err
    assert list(full_disk.iterdir()) == []  # no temporary left behind


def _peak_rss_mib(tmp_path: Path, seconds: float) -> float:
    """Peak memory (MiB) of a process that writes a GIF of a ``seconds``-long motion at 50 fps."""
    n = int(seconds * 120) + 1
    t = np.linspace(0, seconds, n)
    src = write_timed_path(tmp_path / f"m{seconds:g}.json", t,
                           np.c_[200 + 150 * np.sin(t), 150 + 100 * np.cos(1.7 * t)])  # fmt: skip
    code = (
        "import resource, sys\n"
        "from holdframe.cli import main\n"
        f"assert main(['retime', {str(src)!r}, '-o', {str(src) + '.gif'!r}, '--fps', '50']) == 0\n"
        "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return int(proc.stdout.split()[-1]) / 1024


def test_gif_memory_does_not_grow_with_the_number_of_frames(tmp_path):
    short = _peak_rss_mib(tmp_path, 5.0)  # 251 frames
    long = _peak_rss_mib(tmp_path, 20.0)  # 1001 frames of ≈ 460 × 380 px: 750 more frames
    # frames kept until the end would cost ≥ 0.17 MiB each (one byte a pixel): ≥ 125 MiB more
    assert long - short < 40, (short, long)


def test_a_gif_above_50_fps_is_refused_and_at_50_every_delay_is_2_cs(tmp_path, capsys):
    """GIF delays are whole centiseconds and browsers show a frame of 1 cs for 10 cs: a 60 fps
    GIF (delays 2, 2, 1, …) stuttered and ran slow in Chromium and Firefox."""
    from PIL import Image

    source = write_timed_path(tmp_path / "in.json", STROKE_T, STROKE_P)
    fast = tmp_path / "fast.gif"
    code, err = _call(capsys, "retime", source, "-o", fast, "--fps", "60")
    assert code == 2 and "50 frames per second" in err and len(err.splitlines()) == 1
    assert not fast.exists()
    ok = tmp_path / "ok.gif"
    assert _call(capsys, "retime", source, "-o", ok, "--fps", "50")[0] == 0
    with Image.open(ok) as im:
        delays = []
        for k in range(im.n_frames):
            im.seek(k)
            delays.append(im.info["duration"])
    assert set(delays) == {20}, delays


def test_a_motion_that_is_not_planar_is_pointed_at_formats_it_can_be_written_in(tmp_path, capsys):
    """A 1-D motion's SVG refusal suggested .bvh, which only a capture can be written as."""
    t = np.linspace(0.0, 1.0, 61)
    source = write_timed_path(tmp_path / "one.json", t, np.c_[np.sin(3 * t)])
    code, err = _call(capsys, "retime", source, "-o", tmp_path / "one.svg")
    assert code == 2 and ".json or .csv" in err and ".bvh" not in err, err
    assert _call(capsys, "retime", source, "-o", tmp_path / "one.csv")[0] == 0


def test_a_files_chart_rate_is_its_frame_exports_rate(tmp_path, capsys):
    """A file timed on a 30 fps chart was exported at 24 fps without --fps, though the chart
    rate is the export's default rate."""
    source = write_timed_path(tmp_path / "c.json", STROKE_T, STROKE_P)
    data = json.loads(source.read_text())
    data["timing"] = {"chart_fps": 30}
    source.write_text(json.dumps(data))
    out = tmp_path / "c.csv"
    assert _call(capsys, "retime", source, "-o", out)[0] == 0
    with out.open() as fh:
        times = [float(row["t_s"]) for row in csv.DictReader(fh)]
    assert np.diff(times) == pytest.approx(1 / 30)
