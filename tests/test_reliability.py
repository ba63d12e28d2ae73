"""Issue 11: every failure the fuzz found is one line and exit 2; streams, links, devices,
temporaries and numbers written so they read back."""

import errno
import io
import json
import os
import signal
import subprocess
import sys
import textwrap
from contextlib import redirect_stderr
from pathlib import Path

import numpy as np
import pytest

from holdframe.cli import main
from holdframe.core import limits
from holdframe.core.timed_path import load_timed_path, remove_stale_temporaries
from holdframe.resources import asset
from holdframe.sources.bvh import load_bvh
from tests.same_bytes import assert_same_bytes

STROKE = asset("examples/stroke.json")
HOP = asset("examples/mocap/cmu_131_03_start_hop_stop.bvh")
SENTINEL = "the old contents\n"


def cli(*args):
    """Run the CLI in-process: (status, stderr)."""
    err = io.StringIO()
    with redirect_stderr(err):
        try:
            status = main([str(a) for a in args])
        except SystemExit as exc:
            status = exc.code
    return status, err.getvalue()


def assert_one_line_error(status, err, fragment=""):
    assert status == 2, err
    assert err.startswith("holdframe: error: ") and err.count("\n") == 1, err
    assert "Traceback" not in err and fragment in err, err


def doc(t, points, **extra):
    return {"format": "holdframe.timed-path", "version": 1, "original": {"t": t, "points": points}}


def stroke_with(**extra):
    return json.dumps({**json.loads(STROKE.read_text()), **extra})


BIG_INT = "1" + "0" * 400
DEEP_BVH = (
    "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\n"
    + "JOINT j\n{\nOFFSET 0 1 0\nCHANNELS 1 Xrotation\n" * 1000
    + "}\n" * 1001
    + "MOTION\nFrames: 2\nFrame Time: 0.1\n"
    + ("0 " * 1003 + "\n") * 2
)
SMALL_BVH = (
    "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\n}\n"
    "MOTION\nFrames: 3\nFrame Time: 0.1\n0 0 0\n1 1 1\n2 0 0\n"
)
ULP = (1.0 + np.arange(40) * np.spacing(1.0)).tolist()

# name: (subcommand args after IN, input text, input suffix, fragment of the message)
CATEGORIES = {
    "huge sigma_s option": (["--sigma-s", "6e307"], None, ".json", "--sigma-s"),
    "tiny sigma_v option": (["--sigma-v", "1e-200"], None, ".json", "--sigma-v"),
    "huge sigma_s in the file": ([], stroke_with(filter={"sigma_s": 1e308}), ".json", "sigma_s"),
    "tiny sigma_v in the file": ([], stroke_with(filter={"sigma_v": 1e-154}), ".json", "sigma_v"),
    "integer beyond float range in t": (
        [],
        json.dumps(doc([0, 1], [[0, 0], [1, 1]])).replace("[0, 1]", f"[0, {BIG_INT}]", 1),
        ".json",
        "beyond the range",
    ),
    "integer beyond float range in points": (
        [],
        json.dumps(doc([0, 1], [[0, 0], [2, 1]])).replace("[2, 1]", f"[{BIG_INT}, 1]"),
        ".json",
        "beyond the range",
    ),
    "5000-digit integer literal": (
        [],
        json.dumps(doc([0, 1], [[0, 0], [2, 1]])).replace("[2, 1]", f"[1{'0' * 5000}, 1]"),
        ".json",
        "digits",
    ),
    "time span 1e-320": ([], json.dumps(doc([0, 1e-320], [[0, 0], [1, 1]])), ".json", "apart"),
    "ulp-spaced times": (
        [],
        json.dumps(doc(ULP, [[i % 3, 0] for i in range(40)])),
        ".json",
        "apart",
    ),
    "deep BVH hierarchy": ([], DEEP_BVH, ".bvh", "nested deeper"),
    "Frames: 1e400": ([], SMALL_BVH.replace("Frames: 3", "Frames: 1e400"), ".bvh", "Frames"),
    "CHANNELS 1e400": ([], SMALL_BVH.replace("CHANNELS 3", "CHANNELS 1e400"), ".bvh", "channel"),
    "Frame Time below a nanosecond": (
        [],
        SMALL_BVH.replace("Frame Time: 0.1", "Frame Time: 1e-12"),
        ".bvh",
        "Frame Time",
    ),
    "fps over the memory budget": (["--fps", "1e6"], None, ".json", "numbers"),
    "fps above the highest": (["--fps", "1e300"], None, ".json", "--fps"),
    # the CLI reads a file's extra keys with the editor's validators (one per value), so a file
    # it writes is one the editor opens
    "keyframe spacing 1e308": (
        [],
        stroke_with(keyframes={"keys": [[0, 0], [1, 1]], "spacing": 1e308}),
        ".json",
        "keyframes: spacing",
    ),
}


@pytest.mark.parametrize("name", list(CATEGORIES))
def test_each_failure_category_is_one_line_and_leaves_out_untouched(tmp_path, name):
    options, text, suffix, fragment = CATEGORIES[name]
    source = STROKE
    if text is not None:
        source = tmp_path / f"in{suffix}"
        source.write_text(text)
    out = tmp_path / f"out{suffix}"
    out.write_text(SENTINEL)
    status, err = cli("retime", source, "-o", out, *options)
    assert_one_line_error(status, err, fragment)
    assert out.read_text() == SENTINEL
    expected = {"out" + suffix} | ({source.name} if source.parent == tmp_path else set())
    assert {p.name for p in tmp_path.iterdir()} == expected  # no temporaries left


@pytest.mark.parametrize(
    "points",
    [
        [[0.0, 0.0]] * 3000 + [[1e90, 1e90]],  # one far outlier ("Unable to allocate 728 TiB")
        [[0.0, 0.0]] * 1500 + [[5.0, 5.0]] * 1500 + [[9.0, 0.0]],  # mostly zero-length segments
    ],
    ids=["far-outlier", "zero-length"],
)
def test_compare_on_degenerate_paths_is_measured(tmp_path, points):
    source = tmp_path / "in.json"
    source.write_text(json.dumps(doc(list(range(len(points))), points)))
    out = tmp_path / "report.json"
    status, err = cli("compare", source, "-o", out)
    assert status == 0 and err == "", err
    report = json.loads(out.read_text())
    for figures in (m["figures"] for m in report["methods"].values()):
        assert np.isfinite(figures["path_deviation"])


# -- writing: errors of every kind, links, devices, IN = OUT ----------------------------------


def test_an_out_name_too_long_for_the_filesystem_is_one_line(tmp_path):
    status, err = cli("retime", STROKE, "-o", tmp_path / ("x" * 300 + ".json"))
    assert_one_line_error(status, err, "too long")
    assert list(tmp_path.iterdir()) == []


def test_a_long_out_name_still_gets_its_temporary(tmp_path):
    out = tmp_path / ("x" * 250 + ".json")  # 255 bytes: fine, but not with a suffix on top
    assert cli("retime", STROKE, "-o", out) == (0, "")
    load_timed_path(out)


@pytest.mark.parametrize(
    ("where", "code"),
    [("mkstemp", errno.ENOSPC), ("mkstemp", errno.EROFS), ("replace", errno.EROFS)],
)
def test_any_os_error_on_write_is_one_line(tmp_path, monkeypatch, where, code):
    out = tmp_path / "o.json"
    out.write_text(SENTINEL)

    def failing(*args, **kwargs):
        raise OSError(code, os.strerror(code))

    target = "tempfile.mkstemp" if where == "mkstemp" else "os.replace"
    monkeypatch.setattr(f"holdframe.core.timed_path.{target}", failing)
    status, err = cli("retime", STROKE, "-o", out)
    assert_one_line_error(status, err, os.strerror(code))
    assert out.read_text() == SENTINEL
    assert [p.name for p in tmp_path.iterdir()] == ["o.json"]


def test_a_symlink_is_written_through_and_stays_a_link(tmp_path):
    target = tmp_path / "real.json"
    target.write_text(SENTINEL)
    link = tmp_path / "link.json"
    link.symlink_to(target)
    assert cli("retime", STROKE, "-o", link) == (0, "")
    assert link.is_symlink() and load_timed_path(target).retimed is not None


def test_a_fifo_or_a_device_is_refused_and_left_alone(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    status, err = cli("retime", STROKE, "-o", fifo)
    assert_one_line_error(status, err, "FIFO")
    assert fifo.is_fifo()
    status, err = cli("retime", STROKE, "-o", "/dev/null")
    assert_one_line_error(status, err, "device")
    assert Path("/dev/null").is_char_device()


def test_bvh_in_equal_to_out_keeps_the_capture(tmp_path):
    capture = tmp_path / "hop.bvh"
    capture.write_bytes(HOP.read_bytes())
    link = tmp_path / "same.bvh"
    link.symlink_to(capture)
    for out in (capture, link):
        for options in ([], ["--format", "json"], ["--format", "csv"]):
            status, err = cli("retime", capture, "-o", out, *options)
            assert_one_line_error(status, err, "replace the input")
    assert_same_bytes(capture, HOP, capture)
    json_out = tmp_path / "hop.json"
    assert cli("retime", capture, "-o", json_out) == (0, "")


# -- temporaries: SIGTERM, and leftovers of a kill ----------------------------------------------


def test_sigterm_during_a_write_removes_the_temporary(tmp_path):
    out = tmp_path / "o.json"
    out.write_text(SENTINEL)
    script = textwrap.dedent(
        f"""
        import os, signal, sys
        import holdframe.core.timed_path as tp
        real_fsync = os.fsync
        def fsync(fd):  # the signal arrives while the temporary is being written
            os.kill(os.getpid(), signal.SIGTERM)
            real_fsync(fd)
        tp.os.fsync = fsync
        from holdframe.cli import main
        sys.exit(main(["retime", {str(STROKE)!r}, "-o", {str(out)!r}]))
        """
    )
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert proc.returncode == 128 + signal.SIGTERM, proc.stderr
    assert proc.stderr == "holdframe: terminated\n"
    assert out.read_text() == SENTINEL
    assert [p.name for p in tmp_path.iterdir()] == ["o.json"]


def test_leftovers_of_a_killed_run_are_removed_by_the_next_write(tmp_path):
    out = tmp_path / "o.json"
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    leftover = tmp_path / f".o.json.{dead.pid}.abcd1234.tmp"
    leftover.write_text("half a file")
    running = tmp_path / f".o.json.{os.getppid()}.efgh5678.tmp"  # a live writer's: kept
    running.write_text("being written")
    old_style = tmp_path / ".o.json.k2j3h4.tmp"  # an earlier version's, an hour old
    old_style.write_text("half")
    os.utime(old_style, (0, 0))
    assert cli("retime", STROKE, "-o", out) == (0, "")
    assert not leftover.exists() and not old_style.exists() and running.exists()
    assert remove_stale_temporaries(out) == []


def test_sigkill_during_a_write_leaves_a_temporary_the_next_run_removes(tmp_path):
    out = tmp_path / "o.json"
    script = textwrap.dedent(
        f"""
        import os, signal, sys
        import holdframe.core.timed_path as tp
        def fsync(fd):
            os.kill(os.getpid(), signal.SIGKILL)
        tp.os.fsync = fsync
        from holdframe.cli import main
        main(["retime", {str(STROKE)!r}, "-o", {str(out)!r}])
        """
    )
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True)
    assert proc.returncode == -signal.SIGKILL
    assert [p.name.endswith(".tmp") for p in tmp_path.iterdir()] == [True]
    assert cli("retime", STROKE, "-o", out) == (0, "")
    assert [p.name for p in tmp_path.iterdir()] == ["o.json"]


# -- streams ----------------------------------------------------------------------------------


def shell(command, **kwargs):
    exe = Path(sys.executable).with_name("holdframe")
    env = dict(os.environ, HF=str(exe), IN=str(STROKE))
    return subprocess.run(
        ["bash", "-c", command], capture_output=True, text=True, env=env, timeout=120, **kwargs
    )


@pytest.fixture(scope="module")
def big_input(tmp_path_factory):
    path = tmp_path_factory.mktemp("big") / "big.json"
    t = np.arange(40_000) / 120.0
    path.write_text(json.dumps(doc(t.tolist(), np.c_[np.sin(t), np.cos(t)].tolist())))
    return path


def test_a_reader_that_stops_early_is_an_error_not_a_silent_truncation(big_input):
    proc = shell(
        f'"$HF" retime {big_input} -o - | head -c 100 >/dev/null; echo "${{PIPESTATUS[0]}}"'
    )
    assert proc.stdout.strip() == "2"
    assert proc.stderr.count("\n") == 1 and "closed the pipe after" in proc.stderr
    assert "Traceback" not in proc.stderr and "Exception ignored" not in proc.stderr


@pytest.mark.parametrize(
    ("redirect", "fragment"),
    [
        ("| true", "closed the pipe"),
        ("> /dev/full", "No space left"),
        (">&-", "stdout: is closed"),
    ],
)
def test_stdout_failures_are_one_line_and_non_zero(redirect, fragment):
    proc = shell(f'"$HF" retime "$IN" -o - {redirect}; echo "status ${{PIPESTATUS[0]}}"')
    assert "status 2" in proc.stdout
    assert proc.stderr.count("\n") == 1 and fragment in proc.stderr, proc.stderr


@pytest.mark.parametrize("asked", ["--help", "--version", "retime --help"])
def test_help_and_version_that_cannot_be_written_are_an_error(asked):
    proc = shell(f'"$HF" {asked} > /dev/full; echo "status $?"')
    assert "status 2" in proc.stdout
    assert proc.stderr.count("\n") == 1 and "No space left" in proc.stderr, proc.stderr
    assert "Traceback" not in proc.stderr and "Exception ignored" not in proc.stderr


def test_closed_stdin_and_closed_or_full_stderr_give_status_2(tmp_path):
    out = tmp_path / "o.json"
    proc = shell(f'"$HF" retime - -o {out} <&-; echo "status $?"')
    assert "status 2" in proc.stdout and "stdin: is closed" in proc.stderr
    for redirect in ("2>&-", "2>/dev/full"):
        proc = shell(f'"$HF" retime "$IN" -o {out} --sigma-s 99 {redirect}; echo "status $?"')
        assert "status 2" in proc.stdout
    assert not out.exists()


# -- numbers that read back; limits that scale with what can be written -------------------------


@pytest.mark.parametrize("fps", [240_000.0, 3e7, 23.976])
def test_bvh_frame_time_reads_back_exactly(tmp_path, fps):
    capture = tmp_path / "short.bvh"
    capture.write_text(SMALL_BVH.replace("Frame Time: 0.1", "Frame Time: 0.000001"))
    out = tmp_path / "o.bvh"
    assert cli("retime", capture, "-o", out, "--fps", repr(fps)) == (0, "")
    assert load_bvh(out).frame_time == 1.0 / fps


def test_the_limits_let_every_written_file_read_back():
    worst = "-2.2250738585072014e-308,"  # the longest number text, with its separator
    assert len(worst) + 3 <= limits.BYTES_PER_VALUE  # and the brackets of a 1-D row
    assert limits.MAX_FILE_BYTES >= limits.BYTES_PER_VALUE * limits.MAX_VALUES
    assert limits.MAX_FRAMES * 4 >= 10**6 * 4  # a 10^6-frame 2-D retiming fits the budget


def test_a_million_sample_output_reads_back(tmp_path):
    source = tmp_path / "line.json"
    source.write_text(json.dumps(doc([0.0, 1.0, 2.0], [[0.0], [5.0], [5.5]])))
    out = tmp_path / "million.json"
    status, err = cli("retime", source, "-o", out, "--fps", "499999.5", "--sigma-s", "0.2")
    assert status == 0, err
    assert len(load_timed_path(out).retimed) == 1_000_000


@pytest.mark.parametrize("value", [[], {}, [1], {"a": 1}])
@pytest.mark.parametrize("version", [1, 2])
def test_an_editor_method_that_is_not_text_is_one_line(tmp_path, capsys, value, version):
    """``holdframe_editor.method: []`` raised TypeError (unhashable) with a traceback."""
    from holdframe.cli import main

    data = json.loads(asset("examples/stroke.json").read_text())
    data["holdframe_editor"] = {"method": value}
    if version == 2:
        track = {k: v for k, v in data.items() if k not in ("format", "version")}
        data = {"format": data["format"], "version": 2, "tracks": [{"name": "a", **track}]}
    source, out = tmp_path / "m.json", tmp_path / "o.json"
    source.write_text(json.dumps(data))
    with pytest.raises(SystemExit) as exit_:
        main(["retime", str(source), "-o", str(out)])
    err = capsys.readouterr().err
    assert exit_.value.code == 2 and err.count("\n") == 1 and not out.exists()
    assert "holdframe_editor.method: must be a method name (text)" in err


def test_messages_that_name_what_is_wrong(tmp_path, capsys, monkeypatch):
    """`-o x.json/` said no format is written as '.json'; a CSV Holdframe wrote, or an empty
    stdin, said "not valid JSON (Expecting value …)"."""
    import io as stdio

    from holdframe.cli import main

    exports = {"s.csv": "a CSV table", "s.svg": "an SVG", "s.lottie.json": "a Lottie"}
    for name in exports:
        assert main(["retime", str(STROKE), "-o", str(tmp_path / name)]) == 0
    cases = [
        (["retime", str(STROKE), "-o", str(tmp_path / "x.json") + "/"], "names a folder"),
        (["retime", "-", "-o", str(tmp_path / "z.json")], "stdin: is empty"),
        (["compare", str(STROKE), "-o", str(tmp_path / "r.json") + "/"], "names a folder"),
        (["holds", str(STROKE), "-o", str(tmp_path / "h.jsonl") + "/"], "names a folder"),
    ]
    for name, what in exports.items():  # (they said "not valid JSON", "format: missing")
        argv = ["retime", str(tmp_path / name), "-o", str(tmp_path / "y.json")]
        cases.append((argv, f"{what}"))
        cases.append((argv, "is an export Holdframe writes, not reads"))
        cases.append((["holds", str(tmp_path / name)], "is an export Holdframe writes"))
    for argv, fragment in cases:
        monkeypatch.setattr("sys.stdin", stdio.TextIOWrapper(stdio.BytesIO(b"")))
        capsys.readouterr()
        with pytest.raises(SystemExit) as exit_:
            main(argv)
        err = capsys.readouterr().err
        assert exit_.value.code == 2 and err.count("\n") == 1 and fragment in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(exports)
    # by their content too: renamed, or on stdin
    for name, what in (("s.lottie.json", "a Lottie animation"), ("s.svg", "SVG or other XML")):
        monkeypatch.setattr("sys.stdin", stdio.TextIOWrapper(stdio.BytesIO(
            (tmp_path / name).read_bytes())))  # fmt: skip
        capsys.readouterr()
        with pytest.raises(SystemExit):
            main(["retime", "-", "-o", str(tmp_path / "w.json")])
        err = capsys.readouterr().err
        assert what in err and "an export Holdframe writes, not reads" in err, err
        assert err.count("\n") == 1
