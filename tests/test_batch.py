"""`holdframe batch` and `holdframe.batch`: every file retimed exactly as `holdframe retime`
retimes it, locally and on a real Dask scheduler with workers on 127.0.0.1; failures named one
per line while the rest complete; resumable; a JSON summary."""

from __future__ import annotations

import json
import os
import shutil
import sys
from pathlib import Path

import pytest

import holdframe
from holdframe.cli import main
from holdframe.resources import asset
from tests.io.conftest import _absent
from tests.same_bytes import assert_same_bytes
from tests.test_cli import run

MOCAP = sorted(Path(asset("examples/mocap")).glob("*.bvh"))
STROKE = Path(asset("examples/stroke.json"))


def _call(capsys, *args) -> tuple[int, str, str]:
    try:
        code = main([str(a) for a in args])
    except SystemExit as exc:
        code = exc.code
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.fixture
def library(tmp_path) -> Path:
    """A folder like a capture library: two BVH clips, a sketch in a subfolder, a hidden file."""
    root = tmp_path / "library"
    (root / "sketches").mkdir(parents=True)
    for clip in MOCAP:
        shutil.copy(clip, root / clip.name)
    shutil.copy(STROKE, root / "sketches" / "stroke.json")
    (root / ".hidden.json").write_text("not a motion")
    (root / "notes.txt").write_text("not a motion either")
    return root


def _expected(library: Path, out: Path) -> dict[str, str]:
    """Output (relative to OUTDIR) → input, for the library fixture."""
    return {
        **{clip.name: str(library / clip.name) for clip in MOCAP},
        "sketches/stroke.json": str(library / "sketches" / "stroke.json"),
    }


SUMMARY = "holdframe-batch.json"


def _summary(out: Path, name: str = SUMMARY) -> dict:
    return json.loads((out / name).read_text())


def _assert_like_retime(library, out, tmp_path, *options) -> None:
    """Each output is byte for byte what `holdframe retime IN -o X OPTIONS` writes."""
    for rel, source in _expected(library, out).items():
        ref = tmp_path / "ref" / rel
        ref.parent.mkdir(parents=True, exist_ok=True)
        assert main(["retime", source, "-o", str(ref), *options]) == 0
        assert_same_bytes(out / rel, ref, rel)


def test_batch_retimes_each_file_exactly_as_retime_does(library, tmp_path, capsys):
    out = tmp_path / "out"
    code, _, err = _call(capsys, "batch", library, "-o", out, "--fps", "30", "--sigma-s", "0.2",
                         "--jobs", "2")  # fmt: skip
    assert code == 0, err
    assert err == ""  # no progress bar when stderr is not a terminal, no failures
    _assert_like_retime(library, out, tmp_path, "--fps", "30", "--sigma-s", "0.2")
    written = {p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file()}
    # (and the options its outputs are made with: a rerun with others retimes them)
    assert written == {*_expected(library, out), "holdframe-batch.json", ".holdframe-batch-options"}
    summary = _summary(out)
    assert summary["counts"] == {"retimed": 3, "kept": 0, "failed": 0}
    assert summary["workers"] == 2 and summary["scheduler"] is None
    for entry in summary["files"]:
        assert entry["status"] == "retimed" and entry["error"] is None
        assert entry["seconds"] > 0
        figures = entry["figures"]
        assert figures["bytes"] == Path(entry["output"]).stat().st_size
        if entry["output"].endswith(".json"):
            retimed = json.loads(Path(entry["output"]).read_text())["retimed"]
            assert figures["frames"] == len(retimed["t"])
            assert figures["samples"] == len(json.loads(STROKE.read_text())["original"]["t"])
            assert 0 <= figures["share_near_extremes_after"] <= 1
        else:
            lines = Path(entry["output"]).read_text().splitlines()
            frames = next(int(x.split(":")[1]) for x in lines if x.startswith("Frames:"))
            assert figures["frames"] == frames


def test_a_failing_file_is_one_line_and_the_rest_complete(library, tmp_path, capsys):
    (library / "sketches" / "broken.json").write_text('{"format": "holdframe.timed-path"}')
    (library / "truncated.bvh").write_text("HIERARCHY\nROOT hips\n")
    out = tmp_path / "out"
    code, _, err = _call(capsys, "batch", library, "-o", out, "--jobs", "2")
    assert code == 1
    lines = err.splitlines()
    assert len(lines) == 2, err
    assert any(f"{library / 'sketches' / 'broken.json'}: " in line for line in lines)
    assert any(f"{library / 'truncated.bvh'}: " in line for line in lines)
    assert all(line.startswith("holdframe: failed: ") for line in lines)
    for line in lines:  # each names its file once ("…/broken.json: broken.json: format: …")
        name = line.removeprefix("holdframe: failed: ").split(": ")[0]
        assert line.count(name) == 1 and line.count(Path(name).name) == 1, line
    summary = _summary(out)
    assert summary["counts"] == {"retimed": 3, "kept": 0, "failed": 2}
    failed = {Path(f["input"]).name: f for f in summary["files"] if f["status"] == "failed"}
    assert set(failed) == {"broken.json", "truncated.bvh"}
    assert all(f["error"].startswith(f"holdframe: error: {f['input']}: ") for f in failed.values())
    assert not (out / "sketches" / "broken.json").exists()  # nothing half-written
    _assert_like_retime(library, out, tmp_path)


def test_a_rerun_keeps_newer_outputs_and_redoes_changed_inputs(library, tmp_path, capsys):
    out = tmp_path / "out"
    assert _call(capsys, "batch", library, "-o", out, "--jobs", "1")[0] == 0
    stamps = {p: p.stat().st_mtime_ns for p in out.rglob("*.bvh")}
    assert _call(capsys, "batch", library, "-o", out, "--jobs", "1")[0] == 0
    assert _summary(out)["counts"] == {"retimed": 0, "kept": 3, "failed": 0}
    assert {p: p.stat().st_mtime_ns for p in out.rglob("*.bvh")} == stamps
    # an input edited after its output was written is retimed again
    changed = library / MOCAP[0].name
    later = (out / MOCAP[0].name).stat().st_mtime_ns + 10**9
    os.utime(changed, ns=(later, later))
    assert _call(capsys, "batch", library, "-o", out, "--jobs", "1")[0] == 0
    summary = _summary(out)
    assert summary["counts"] == {"retimed": 1, "kept": 2, "failed": 0}
    redone = [f for f in summary["files"] if f["status"] == "retimed"]
    assert [f["input"] for f in redone] == [str(changed)]
    assert _call(capsys, "batch", library, "-o", out, "--jobs", "1", "--force")[0] == 0
    assert _summary(out)["counts"]["retimed"] == 3


def test_a_rerun_with_other_options_retimes_every_file(library, tmp_path, capsys):
    """A rerun with --sigma-s 0.5 kept every output made at the default and wrote the new
    options into the summary: a pipeline shipped stale results without a word."""
    out = tmp_path / "out"
    assert _call(capsys, "batch", library, "-o", out, "--jobs", "1")[0] == 0
    before = {p: p.read_bytes() for p in out.rglob("*.bvh")}
    code, _, err = _call(capsys, "batch", library, "-o", out, "--jobs", "1", "--sigma-s", "0.5")
    assert code == 0
    assert "the last run into" in err and "had other options (none): every file is retimed" in err
    summary = _summary(out)
    assert summary["counts"] == {"retimed": 3, "kept": 0, "failed": 0}
    assert summary["options"] == ["--sigma-s", "0.5"]
    assert {p: p.read_bytes() for p in out.rglob("*.bvh")} != before
    # the same options again: kept, without a note
    code, _, err = _call(capsys, "batch", library, "-o", out, "--jobs", "1", "--sigma-s", "0.5")
    assert code == 0 and err == "" and _summary(out)["counts"]["kept"] == 3
    # the API likewise
    assert holdframe.batch([library], out, jobs=1).counts["retimed"] == 3
    # whatever --summary names: the outputs' options are known in OUTDIR itself
    elsewhere = tmp_path / "run.json"
    code, _, err = _call(capsys, "batch", library, "-o", out, "--jobs", "1", "--sigma-s", "0.3",
                         "--summary", elsewhere)  # fmt: skip
    assert code == 0 and "every file is retimed" in err
    assert json.loads(elsewhere.read_text())["counts"]["retimed"] == 3
    code, _, err = _call(capsys, "batch", library, "-o", out, "--jobs", "1")
    assert code == 0 and "every file is retimed" in err
    assert _summary(out)["counts"]["retimed"] == 3
    # fps=12 through the API and --fps 12 on the command line are the same option
    assert holdframe.batch([library], out, jobs=1, fps=12).counts["retimed"] == 3
    code, _, err = _call(capsys, "batch", library, "-o", out, "--jobs", "1", "--fps", "12")
    assert code == 0 and err == "" and _summary(out)["counts"]["kept"] == 3
    # a run in which a file failed (a rate too high for its length) leaves its outputs of
    # mixed options: the next run retimes every file, never "keeps" the one that failed
    code, _, _ = _call(capsys, "batch", library, "-o", out, "--jobs", "1", "--fps", "600000")
    assert code == 1
    code, _, err = _call(capsys, "batch", library, "-o", out, "--jobs", "1", "--fps", "600000")
    assert "did not finish every file: every file is retimed" in err
    assert _summary(out)["counts"]["kept"] == 0


def test_files_and_a_format_and_a_summary_elsewhere(tmp_path, capsys):
    out, summary = tmp_path / "svgs", tmp_path / "run.json"
    code, _, err = _call(capsys, "batch", STROKE, "-o", out, "--format", "svg", "--jobs", "1",
                         "--summary", summary)  # fmt: skip
    assert code == 0, err
    assert sorted(p.name for p in out.iterdir()) == [".holdframe-batch-options", "stroke.svg"]
    data = json.loads(summary.read_text())
    assert data["options"] == ["--format", "svg"]
    assert data["files"][0]["figures"]["samples"] == len(
        json.loads(STROKE.read_text())["original"]["t"]
    )


def test_progress_bar_on_request(library, tmp_path, capsys):
    code, _, err = _call(capsys, "batch", library, "-o", tmp_path / "o", "--jobs", "1",
                         "--progress")  # fmt: skip
    assert code == 0
    assert err.count("\r[") == 3 and "3/3 files" in err and err.endswith("\n")


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("missing-folder",), "missing-folder: no such file or folder"),
        (("EMPTY",), "no motion files (.json, .bvh) found"),
        (("STROKE", "STROKE2"), "would both be written to"),
        (("STROKE", "--format", "gif", "--fps", "60"), "a GIF plays at most 50 frames"),
        (("STROKE", "--fps", "0"), "argument --fps: must be between"),
        (("STROKE", "--format", "flash"), "unknown format 'flash'"),
        (("STROKE", "--scheduler", "bogus://x"), "--scheduler"),
    ],
)
def test_bad_requests_are_one_line_errors(tmp_path, capsys, args, message):
    (tmp_path / "empty").mkdir()
    (tmp_path / "two").mkdir()
    shutil.copy(STROKE, tmp_path / "two" / "stroke.json")
    names = {
        "EMPTY": tmp_path / "empty",
        "STROKE": STROKE,
        "STROKE2": tmp_path / "two" / "stroke.json",
    }
    code, _, err = _call(capsys, "batch", *[names.get(a, a) for a in args], "-o", tmp_path / "o")
    assert code == 2
    assert err.count("\n") == 1 and err.startswith("holdframe: error: ") and message in err, err


def test_no_output_replaces_an_input(library, capsys):
    before = {p: p.read_bytes() for p in library.rglob("*") if p.is_file()}
    for outdir in (library, library / "sketches"):
        code, _, err = _call(capsys, "batch", library / "sketches", library, "-o", outdir)
        assert code == 2 and err.count("\n") == 1 and "is an input" in err, err
    assert {p: p.read_bytes() for p in library.rglob("*") if p.is_file()} == before


def test_outdir_must_be_a_folder(tmp_path, capsys):
    file = tmp_path / "out"
    file.write_text("keep me")
    code, _, err = _call(capsys, "batch", STROKE, "-o", file)
    assert code == 2 and "is not a folder" in err and file.read_text() == "keep me"


def test_the_api_runs_a_batch_like_the_command(library, tmp_path):
    out = tmp_path / "api"
    result = holdframe.batch(library, out, fps=24, jobs=1)
    assert result.counts == {"retimed": 3, "kept": 0, "failed": 0}
    assert [f.status for f in result.files] == ["retimed"] * 3
    _assert_like_retime(library, out, tmp_path, "--fps", "24")
    assert holdframe.batch([library], out, fps=24, jobs=1).counts["kept"] == 3
    for bad in ({"fps": -1}, {"jobs": 0}, {"sigma_s": "wide"}, {"format": "flash"}):
        with pytest.raises(holdframe.HoldframeError) as info:
            holdframe.batch(library, tmp_path / "bad", **bad)
        assert "\n" not in str(info.value)
    with pytest.raises(holdframe.HoldframeError, match=r"^fps: must be between"):
        holdframe.batch(library, tmp_path / "bad", fps=0)
    # the cartoon timing's settings, as the command takes them
    cartoon = tmp_path / "cartoon"
    options = {"exaggeration": 0.5, "accent": 0.0, "ends": "continue"}
    assert holdframe.batch(library, cartoon, jobs=1, **options).counts["retimed"] == 3
    flags = ["--exaggeration", "0.5", "--accent", "0.0", "--ends", "continue"]
    _assert_like_retime(library, cartoon, tmp_path, *flags)


def test_the_installed_command_exits_1_when_a_file_fails(library, tmp_path):
    (library / "bad.json").write_text("{")
    proc = run("batch", library, "-o", tmp_path / "out", "--jobs", "2")
    assert proc.returncode == 1
    assert proc.stderr.startswith("holdframe: failed: ") and proc.stderr.count("\n") == 1
    assert "bad.json" in proc.stderr


@pytest.fixture(scope="module")
def dask_cluster():
    """A real Dask scheduler and two single-threaded worker processes on 127.0.0.1."""
    try:
        import distributed
    except ImportError as exc:
        _absent(f"dask's distributed is not installed ({exc}); it is in the test extra")
    cluster = distributed.LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address=None,
        worker_dashboard_address=None,
    )
    yield cluster
    cluster.close()


def test_batch_on_a_dask_cluster_equals_the_local_run(dask_cluster, library, tmp_path, capsys):
    (library / "bad.json").write_text("[]")
    local, remote = tmp_path / "local", tmp_path / "dask"
    options = ("--fps", "24", "--ease", "0.1")
    assert _call(capsys, "batch", library, "-o", local, *options, "--jobs", "2")[0] == 1
    code, _, err = _call(capsys, "batch", library, "-o", remote, *options,
                         "--scheduler", dask_cluster.scheduler_address)  # fmt: skip
    assert code == 1 and err.count("\n") == 1 and "bad.json" in err
    files = sorted(
        p.relative_to(local) for p in local.rglob("*") if p.name != "holdframe-batch.json"
    )
    assert files == sorted(
        p.relative_to(remote) for p in remote.rglob("*") if p.name != "holdframe-batch.json"
    )
    for rel in files:
        if (local / rel).is_file():
            assert_same_bytes(local / rel, remote / rel, rel)
    a, b = _summary(local), _summary(remote)
    assert b["scheduler"] == dask_cluster.scheduler_address and b["workers"] == 2
    assert a["counts"] == b["counts"] == {"retimed": 3, "kept": 0, "failed": 1}
    for x, y in zip(a["files"], b["files"], strict=True):
        assert (x["status"], x["error"], x["figures"]) == (y["status"], y["error"], y["figures"])
    # the API on the cluster too
    again = holdframe.batch(library, tmp_path / "api", fps=24, ease=0.1,
                            scheduler=dask_cluster.scheduler_address)  # fmt: skip
    assert again.counts == b["counts"]


def test_relative_paths_reach_dask_workers_in_another_folder(
    dask_cluster, library, tmp_path, capsys, monkeypatch
):
    """The workers run in the folder the cluster was started from; relative paths given here
    named files there (every file "no such file")."""
    monkeypatch.chdir(tmp_path)  # (the workers stay where they were started)
    code, _, err = _call(capsys, "batch", "library", "-o", "out",
                         "--scheduler", dask_cluster.scheduler_address)  # fmt: skip
    assert code == 0, err
    summary = _summary(tmp_path / "out")
    assert summary["counts"]["retimed"] == 3
    assert {f["input"] for f in summary["files"]} == {
        os.path.join("library", name) for name in (*(c.name for c in MOCAP), "sketches/stroke.json")
    }


@pytest.mark.parametrize("onto", ["an input", "an output"])
def test_the_summary_never_replaces_an_input_or_an_output(library, tmp_path, capsys, onto):
    source = library / "sketches" / "stroke.json"
    before = source.read_bytes()
    out = tmp_path / "out"
    summary = source if onto == "an input" else out / "sketches" / "stroke.json"
    code, _, err = _call(capsys, "batch", library, "-o", out, "--summary", summary)
    assert code == 2 and err.count("\n") == 1 and onto in err, err
    assert source.read_bytes() == before
    assert not out.exists()  # refused before any work
    # … nor from a script: the API's batch wrote the summary over the stroke
    import holdframe

    with pytest.raises(holdframe.HoldframeError, match=f"summary .*: is {onto} of the batch"):
        holdframe.batch([library], out, jobs=1, summary=summary)
    assert source.read_bytes() == before and not out.exists()


def test_a_worker_thread_captures_only_its_own_errors():
    """On a Dask worker with several threads, each file's one-line error is its own."""
    import threading

    from holdframe.batch import retime_file

    results = {}

    def work(name: str, text: str) -> None:
        path = Path(os.environ.get("TMPDIR", "/tmp")) / f"hf-thread-{os.getpid()}-{name}.json"
        path.write_text(text)
        try:
            results[name] = retime_file(str(path), str(path) + ".out.svg")
        finally:
            path.unlink()

    threads = [
        threading.Thread(target=work, args=(f"t{i}", "{" if i % 2 else "[]")) for i in range(6)
    ]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(results) == 6
    for name, result in results.items():
        odd = int(name[1:]) % 2
        assert result["status"] == "failed" and result["error"].count("holdframe: error:") == 1
        # "{" is not JSON; "[]" is JSON but not an object: each thread got its own message
        assert ("must be a JSON object" in result["error"]) != bool(odd), result["error"]
    assert sys.stderr is not None


@pytest.mark.parametrize("address", ["bogus", "http://127.0.0.1:8786", "tcp://", "tcp://a b:1"])
def test_a_scheduler_that_is_no_address_is_a_one_line_error(library, tmp_path, capsys, address):
    code, _, err = _call(capsys, "batch", library, "-o", tmp_path / "out", "--scheduler", address)
    assert code == 2 and err.count("\n") == 1, err
    assert err.startswith("holdframe: error: --scheduler") and "not an address" in err, err
    assert not (tmp_path / "out").exists()


def test_a_scene_of_tracks_gets_its_figures_per_track(tmp_path, capsys):
    """A version-2 scene's summary entry had its size and nothing else."""
    stroke = json.loads(STROKE.read_text())
    body = {k: v for k, v in stroke.items() if k not in ("format", "version")}
    scene = {
        "format": stroke["format"],
        "version": 2,
        "tracks": [
            {**body, "name": "ball"},
            {**body, "name": "shadow", "offset": 0.5},
            {**body, "name": "late", "offset": 1.0},
        ],
    }
    folder = tmp_path / "in"
    folder.mkdir()
    (folder / "scene.json").write_text(json.dumps(scene))
    out = tmp_path / "out"
    # (a summary kept among the inputs is not taken for a motion the next run)
    summary = folder / "last-run.json"
    assert _call(capsys, "batch", folder, "-o", out, "--summary", summary)[0] == 0
    assert _call(capsys, "batch", folder, "-o", tmp_path / "again", "--force")[0] == 0
    (entry,) = json.loads(summary.read_text())["files"]
    figures = entry["figures"]
    assert [t["name"] for t in figures["tracks"]] == ["ball", "shadow", "late"]
    assert figures["samples"] == 3 * len(stroke["original"]["t"])
    span = stroke["original"]["t"][-1] - stroke["original"]["t"][0] + 1.0  # the last starts at 1
    assert figures["duration"] == pytest.approx(span)
    for track in figures["tracks"]:
        assert track["frames"] > 0
        assert track["share_near_extremes_after"] > track["share_near_extremes_before"]


def _long_strokes(folder: Path, count: int) -> None:
    """``count`` 30 s strokes: a GIF of each takes seconds to write."""
    import numpy as np

    folder.mkdir()
    t = np.arange(0.0, 30.0, 1 / 120)
    xy = np.c_[400 + 300 * np.cos(t), 300 + 200 * np.sin(1.3 * t)]
    original = {"t": t.tolist(), "points": xy.tolist()}
    doc = {"format": "holdframe.timed-path", "version": 1, "original": original}
    for k in range(count):
        (folder / f"s{k}.json").write_text(json.dumps(doc))


def _interrupted_batch(src: Path, out: Path, *extra: str):
    """Run ``holdframe batch`` to GIFs, send it SIGINT once its first output is there, and
    return (exit status, stderr, what OUT holds then)."""
    import signal
    import subprocess
    import time

    from tests.test_cli import holdframe_command

    cmd = [*holdframe_command(), "batch", str(src), "-o", str(out), "--format", "gif", *extra]

    def as_from_a_terminal() -> None:  # (a test runner's worker may ignore SIGINT: its
        signal.signal(signal.SIGINT, signal.SIG_DFL)  # children would inherit that)

    proc = subprocess.Popen(
        cmd,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=as_from_a_terminal,
    )
    try:
        while not list(out.glob("*.gif")) and proc.poll() is None:
            time.sleep(0.05)
        proc.send_signal(signal.SIGINT)
        _out, err = proc.communicate(timeout=120)
    finally:
        proc.kill()
    # (what OUT holds but its summary, which says what the run did, and the file that says
    # the run did not finish)
    kept = [p.name for p in out.iterdir() if p.name not in (SUMMARY, ".holdframe-batch-options")]
    made = json.loads((out / ".holdframe-batch-options").read_text())
    assert made["options"] is None  # (the next run retimes every file)
    return proc.returncode, err, sorted(kept)


def test_batch_interrupted_on_a_cluster_leaves_nothing_being_written(dask_cluster, tmp_path):
    """On a Dask cluster the command exited at once and the files being written appeared
    seconds later; now nothing queued starts and it waits for those being written."""
    src, out = tmp_path / "in", tmp_path / "out"
    _long_strokes(src, 6)
    status, err, left = _interrupted_batch(src, out, "--scheduler", dask_cluster.scheduler_address)
    assert status == 130, err
    assert not [name for name in left if name.endswith(".tmp")], left  # none still being made
    assert len(left) < 6  # the queued never started


def test_batch_interrupted_stops_at_once_and_keeps_only_finished_files(tmp_path):
    """Ctrl+C (here SIGINT to the command alone, as a parent process may send it) let the
    files already queued to the workers run on for half a minute; now the files being made
    stop and clean up, nothing queued starts, and every output left is whole."""
    from PIL import Image

    src, out = tmp_path / "in", tmp_path / "out"
    _long_strokes(src, 5)
    status, err, left = _interrupted_batch(src, out, "--jobs", "2")
    assert status == 130, err
    assert "Traceback" not in err, err
    assert not [name for name in left if not name.endswith(".gif")], left  # no temporaries
    assert 1 <= len(left) <= 2  # the first, and one finishing with it; the queued never ran
    for gif in (out / name for name in left):
        with Image.open(gif) as image:
            assert image.n_frames == 721  # (every frame up to the end at 24 fps)
    # the summary is this run's, interrupted (a run before's stayed, as if it were this one's)
    summary = _summary(out)
    assert summary["interrupted"] is True
    done = [f for f in summary["files"] if f["status"] == "retimed"]
    assert len(done) == len(left) and summary["counts"]["failed"] == 5 - len(left)
    assert all(f["error"] == "holdframe: interrupted" for f in summary["files"] if f not in done)


def test_batch_from_a_script_without_a_main_guard_still_retimes(tmp_path, library):
    """A script calling holdframe.batch(jobs=2) at its top level failed every file: each
    starting worker imports the script, whose call then tried to start workers of its own."""
    import subprocess

    script = tmp_path / "noguard.py"
    script.write_text(
        "import holdframe\n"
        f"run = holdframe.batch([{str(library)!r}], {str(tmp_path / 'out')!r}, jobs=2)\n"
        "print(run.counts)\n"
    )
    proc = subprocess.run(
        [sys.executable, str(script)], capture_output=True, text=True, cwd=tmp_path, timeout=300
    )
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr, proc.stderr
    counts = proc.stdout.strip().splitlines()[-1]  # the script's own run (workers print {…0…})
    assert "'failed': 0" in counts and "'retimed': 0" not in counts, proc.stdout


def test_a_failing_file_s_line_holds_its_error_only(tmp_path, capsys):
    """A file whose run printed a note before failing gave "failed: a.json: holdframe: note:
    … holdframe: error: …" (the notes and the error run together)."""
    import json as _json

    from holdframe.scene.file import scene_json
    from tests.scene.test_tracks import three_track_scene

    src = tmp_path / "in"
    src.mkdir()
    scene = three_track_scene()
    data = scene_json(scene)
    data["tracks"][1]["name"] = "ball"  # a note: read as "ball 2"
    data["tracks"][2]["visible"] = False  # and no capture shown: BVH fails
    (src / "a.json").write_text(_json.dumps(data))
    code, _, err = _call(capsys, "batch", src, "-o", tmp_path / "out", "--format", "bvh")
    assert code == 1
    (line,) = err.splitlines()
    assert line.startswith(f"holdframe: failed: {src / 'a.json'}: ") and "note" not in line, line
