"""The installed `holdframe` command, run as a user would run it."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import jsonschema
import numpy as np
import pytest

from holdframe.core.bilateral import FilterParams, retime
from holdframe.core.limits import MAX_FILE_BYTES
from holdframe.core.timed_path import load_timed_path
from holdframe.resources import asset

SCHEMA = json.loads(asset("timed-path.schema.json").read_text())


def holdframe_command() -> list[str]:
    exe = shutil.which("holdframe") or str(Path(sys.executable).with_name("holdframe"))
    assert Path(exe).exists(), "the holdframe console script is not installed"
    return [exe]


def run(*args, stdin=None, cwd=None):
    env = dict(os.environ, QT_QPA_PLATFORM="offscreen")
    return subprocess.run(
        [*holdframe_command(), *map(str, args)],
        input=stdin,
        capture_output=True,
        text=True,
        cwd=cwd,
        env=env,
        timeout=120,
    )


def test_retime_an_example_writes_a_valid_retimed_file(tmp_path):
    out = tmp_path / "wave-retimed.json"
    proc = run("retime", asset("examples/wave.json"), "-o", out, "--sigma-s", "0.2")
    assert proc.returncode == 0, proc.stderr
    data = json.loads(out.read_text())
    jsonschema.validate(data, SCHEMA)
    assert data["filter"]["sigma_s"] == 0.2
    assert data["filter"]["sigma_v_auto"] is True
    src = np.array(data["retimed"]["source_t"])
    assert np.all(np.diff(src) >= 0)
    assert src[0] == data["original"]["t"][0] and src[-1] == data["original"]["t"][-1]
    assert data["retimed"]["t"] == data["original"]["t"]


def test_retime_options_reach_the_filter(tmp_path):
    out = tmp_path / "o.json"
    proc = run(
        "retime",
        asset("examples/stroke.json"),
        "-o",
        out,
        "--sigma-v",
        "7.5",
        "--passes",
        "2",
        "--strength",
        "0.5",
        "--sigma-s",
        "0.1",
        "--ease",
        "0.12",
        "--exaggeration",
        "1.5",
        "--accent",
        "0.25",
        "--ends",
        "loop",
    )
    assert proc.returncode == 0, proc.stderr
    assert json.loads(out.read_text())["filter"] == {
        "method": "animation-bilateral",
        "sigma_s": 0.1,
        "sigma_v": 7.5,
        "passes": 2,
        "strength": 0.5,
        "ease": 0.12,
        "exaggeration": 1.5,
        "accent": 0.25,
        "ends": "loop",
    }


def test_a_filter_written_before_cartoon_timing_replays_as_it_was_made(tmp_path):
    """A ``filter`` without exaggeration, accent and ends means 0, 0 and "continue"."""
    made = tmp_path / "made.json"
    options = ["--exaggeration", "0", "--accent", "0", "--ends", "continue"]
    assert run("retime", asset("examples/stroke.json"), "-o", made, *options).returncode == 0
    data = json.loads(made.read_text())
    for key in ("exaggeration", "accent", "ends"):
        del data["filter"][key]
    old = tmp_path / "old.json"
    old.write_text(json.dumps(data))
    again = tmp_path / "again.json"
    assert run("retime", old, "-o", again).returncode == 0
    replayed = json.loads(again.read_text())
    assert replayed["filter"]["exaggeration"] == 0 and replayed["filter"]["ends"] == "continue"
    assert replayed["retimed"]["source_t"] == data["retimed"]["source_t"]


def test_ease_defaults_on_and_a_file_without_it_replays_without_it(tmp_path):
    fresh = tmp_path / "fresh.json"
    assert run("retime", asset("examples/stroke.json"), "-o", fresh).returncode == 0
    data = json.loads(fresh.read_text())
    assert data["filter"]["ease"] == 0.06
    jsonschema.validate(data, SCHEMA)
    # a file written before the ease existed: its filter has no "ease", so it means ease 0
    old = tmp_path / "old.json"
    del data["filter"]["ease"]
    data["filter"]["sigma_v_auto"] = False
    data["filter"]["sigma_v"] = 20.0
    old.write_text(json.dumps(data))
    again = tmp_path / "again.json"
    assert run("retime", old, "-o", again).returncode == 0
    replay = json.loads(again.read_text())
    assert replay["filter"]["ease"] == 0.0
    doc = load_timed_path(asset("examples/stroke.json"))
    plain = retime(doc.original, FilterParams(0.15, 20.0, ease=0.0))
    np.testing.assert_allclose(replay["retimed"]["source_t"], plain.source_t, atol=1e-12)


def test_a_hand_written_filter_block_gets_todays_defaults_for_what_it_leaves_out(tmp_path):
    """``{"sigma_s": 0.3}`` was read as a file of an old Holdframe: no ease, no cartoon timing."""
    from holdframe.cli import main

    data = json.loads(asset("examples/stroke.json").read_text())
    data["filter"] = {"sigma_s": 0.3}
    given = tmp_path / "given.json"
    given.write_text(json.dumps(data))
    out = tmp_path / "out.json"
    assert main(["retime", str(given), "-o", str(out)]) == 0
    written = json.loads(out.read_text())["filter"]
    defaults = FilterParams()
    assert written["sigma_s"] == 0.3
    assert written["ease"] == defaults.ease > 0
    assert written["exaggeration"] == defaults.exaggeration > 0
    assert written["ends"] == defaults.ends == "rest"


@pytest.mark.parametrize("value", ["0.6", "soon"])
def test_bad_ease_is_refused_in_one_line(tmp_path, value):
    out = tmp_path / "o.json"
    proc = run("retime", asset("examples/stroke.json"), "-o", out, f"--ease={value}")
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "--ease" in proc.stderr
    assert not out.exists()


def test_retime_fps_gives_exact_frames(tmp_path):
    out = tmp_path / "o.json"
    assert run("retime", asset("examples/bounce.json"), "-o", out, "--fps", "24").returncode == 0
    t = np.array(json.loads(out.read_text())["retimed"]["t"])
    np.testing.assert_allclose(np.diff(t), 1 / 24, atol=1e-12)
    assert t[0] == 0.0 and t[-1] == pytest.approx(3.0)


def test_stdin_to_stdout():
    text = asset("examples/wave.json").read_text()
    proc = run("retime", "-", "-o", "-", stdin=text)
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    jsonschema.validate(data, SCHEMA)


def test_python_dash_m_is_the_same_command(tmp_path):
    out = tmp_path / "o.json"
    proc = subprocess.run(
        [sys.executable, "-m", "holdframe", "retime", asset("examples/wave.json"), "-o", out],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    assert "retimed" in json.loads(out.read_text())


BAD_INPUTS = {
    "not-json": ("{oops", "not valid JSON"),
    "wrong-format": ('{"format": "x", "version": 1}', "format: expected"),
    "newer": ('{"format": "holdframe.timed-path", "version": 9}', "version: file is version 9"),
    "missing": ('{"format": "holdframe.timed-path", "version": 1}', "original: missing"),
    "nan": (
        '{"format":"holdframe.timed-path","version":1,"original":{"t":[0,NaN],"points":[[0],[1]]}}',
        "NaN",
    ),
    "infinite": (
        '{"format":"holdframe.timed-path","version":1,"original":{"t":[0,1],'
        '"points":[[0],[1e400]]}}',
        r"original.points[1][0]: must be finite",
    ),
    "one-sample": (
        '{"format":"holdframe.timed-path","version":1,"original":{"t":[0],"points":[[0,0]]}}',
        "at least two samples",
    ),
    "repeated": (
        '{"format":"holdframe.timed-path","version":1,"original":{"t":[0,1,1],'
        '"points":[[0],[1],[2]]}}',
        "original.t[2]",
    ),
    "decreasing": (
        '{"format":"holdframe.timed-path","version":1,"original":{"t":[0,2,1],'
        '"points":[[0],[1],[2]]}}',
        "original.t[2]",
    ),
    "ragged": (
        '{"format":"holdframe.timed-path","version":1,"original":{"t":[0,1],"points":[[0,1],[1]]}}',
        "original.points[1]",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD_INPUTS))
def test_bad_input_is_one_line_exit_2_and_output_untouched(tmp_path, case):
    text, fragment = BAD_INPUTS[case]
    src = tmp_path / "in.json"
    src.write_text(text)
    out = tmp_path / "out.json"
    out.write_text("precious")
    proc = run("retime", src, "-o", out)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert lines[0].startswith("holdframe: error: ")
    assert fragment in lines[0]
    assert "Traceback" not in proc.stderr
    assert out.read_text() == "precious"


@pytest.mark.parametrize(
    ("option", "value"),
    [
        ("--sigma-s", "0"),
        ("--sigma-s", "-1"),
        ("--sigma-v", "nan"),
        ("--passes", "0"),
        ("--strength", "5"),
        ("--fps", "0"),
    ],
)
def test_nonsense_parameters_are_refused_and_nothing_is_created(tmp_path, option, value):
    out = tmp_path / "never.json"
    proc = run("retime", asset("examples/wave.json"), "-o", out, option, value)
    assert proc.returncode == 2
    assert proc.stderr.startswith("holdframe: error: ") and option in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1
    assert not out.exists()


def test_missing_input_file_and_missing_output_folder(tmp_path):
    proc = run("retime", tmp_path / "nope.json", "-o", tmp_path / "o.json")
    assert proc.returncode == 2 and "no such file" in proc.stderr
    proc = run("retime", asset("examples/wave.json"), "-o", tmp_path / "no" / "o.json")
    assert proc.returncode == 2 and "does not exist" in proc.stderr


def test_file_far_larger_than_any_sketch_is_refused(tmp_path):
    big = tmp_path / "big.json"
    with open(big, "wb") as fh:
        fh.truncate(MAX_FILE_BYTES + 1)
    out = tmp_path / "o.json"
    proc = run("retime", big, "-o", out)
    assert proc.returncode == 2 and "larger than any timed path" in proc.stderr
    assert not out.exists()


def test_help_lists_retime():
    proc = run("--help")
    assert proc.returncode == 0 and "retime" in proc.stdout


# -- simulate, compare, motion capture --------------------------------------------------------

WALK = asset("examples/mocap/cmu_131_01_start_walk_stop.bvh")


def test_simulate_list_names_every_scene():
    proc = run("simulate", "--list")
    assert proc.returncode == 0
    for name in ("bounce", "tumble", "pendulum"):
        assert name in proc.stdout


def test_simulate_bounce_writes_a_retimed_rigid_body_motion(tmp_path):
    out = tmp_path / "bounce.json"
    proc = run(
        "simulate",
        "bounce",
        "-o",
        out,
        "--speed",
        "800",
        "--bounciness",
        "0.7",
        "--angle-scale",
        "40",
        "--sigma-s",
        "0.2",
    )
    assert proc.returncode == 0, proc.stderr
    data = json.loads(out.read_text())
    jsonschema.validate(data, SCHEMA)
    assert data["units"]["pose"] == "rigid-2d"
    assert data["rigid_body"]["scene"] == "bounce"
    assert data["rigid_body"]["params"]["bounciness"] == 0.7
    assert data["rigid_body"]["angle_scale"] == 40
    assert len(data["original"]["points"][0]) == 3
    assert data["filter"]["sigma_s"] == 0.2
    assert np.all(np.diff(data["retimed"]["source_t"]) >= 0)


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (["simulate", "bounce", "--bounciness", "7"], "bounciness: must be between 0 and 1"),
        (["simulate", "tumble", "--angle", "10"], "has no option --angle"),
        (["simulate", "volcano"], "unknown scene 'volcano'"),
        (["simulate", "bounce", "--duration", "nan"], "--duration"),
        (["simulate"], "name a SCENE"),
    ],
)
def test_simulate_nonsense_is_one_line_and_writes_nothing(tmp_path, args, fragment):
    out = tmp_path / "sim.json"
    proc = run(*args, "-o", out)
    assert proc.returncode == 2
    assert proc.stderr.startswith("holdframe: error: ") and fragment in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1
    assert not out.exists()


def test_compare_writes_every_method_with_the_same_figures(tmp_path):
    out = tmp_path / "report.json"
    proc = run(
        "compare",
        asset("examples/wave.json"),
        "-o",
        out,
        "--set",
        "cartoon.amount=2",
        "--set",
        "keyframe-ease.curve=cubic",
    )
    assert proc.returncode == 0, proc.stderr
    report = json.loads(out.read_text())
    methods = report["methods"]
    assert set(methods) == {"animation-bilateral", "image-bilateral", "keyframe-ease", "cartoon"}
    for entry in methods.values():
        assert set(entry["figures"]) == {
            "path_deviation",
            "share_near_extremes_before",
            "share_near_extremes_after",
            "peak_speed_before",
            "peak_speed_after",
            "runs_backwards",
            "hold_edge_speed_before",
            "hold_edge_speed_after",
            "speed_spikes_before",
            "speed_spikes_after",
        }
    assert methods["cartoon"]["params"]["amount"] == 2
    assert methods["keyframe-ease"]["params"]["curve"] == "cubic"
    assert methods["animation-bilateral"]["figures"]["path_deviation"] < 1e-9
    assert methods["image-bilateral"]["figures"]["path_deviation"] > 1


def test_compare_reports_the_eased_hold_and_the_dead_stop_without_ease(tmp_path):
    reports = {}
    for ease in ("0.06", "0"):
        out = tmp_path / f"report-{ease}.json"
        proc = run(
            "compare",
            asset("examples/stroke.json"),
            "-o",
            out,
            "--set",
            f"animation-bilateral.ease={ease}",
            # no accents (their speed contrast on a hand-drawn curve counts as spikes), and the
            # paper's filter needs the cartoon timing off too (issue 17)
            "--set",
            "animation-bilateral.accent=0",
            *(["--set", "animation-bilateral.exaggeration=0"] if ease == "0" else []),
        )
        assert proc.returncode == 0, proc.stderr
        reports[ease] = json.loads(out.read_text())["methods"]["animation-bilateral"]["figures"]
    eased, plain = reports["0.06"], reports["0"]
    assert eased["hold_edge_speed_before"] > 1  # the stroke pauses mid-arc, at full speed
    assert eased["hold_edge_speed_after"] < 0.25
    assert plain["hold_edge_speed_after"] > 1
    assert eased["speed_spikes_after"] < plain["speed_spikes_after"]
    out = tmp_path / "wave.json"
    assert run("compare", asset("examples/wave.json"), "-o", out).returncode == 0
    figures = json.loads(out.read_text())["methods"]["animation-bilateral"]["figures"]
    assert figures["hold_edge_speed_before"] is None  # no hold: null, not NaN


def test_compare_bad_setting_is_refused(tmp_path):
    out = tmp_path / "r.json"
    proc = run("compare", asset("examples/wave.json"), "-o", out, "--set", "cartoon.colour=2")
    assert proc.returncode == 2 and "no parameter 'colour'" in proc.stderr
    assert not out.exists()


@pytest.mark.parametrize("bad", ['{"tracks": 5}', "[1, 2]"], ids=["a field", "top level"])
def test_a_file_of_the_wrong_shape_is_named_in_its_error(tmp_path, capsys, bad):
    """Every error of a file's shape names the file, as its other errors do (`perform`'s
    PATH and TAKE gave the same nameless line)."""
    from holdframe.cli import main

    wrong = tmp_path / "wrong.json"
    wrong.write_text(bad)
    stroke = str(asset("examples/stroke.json"))
    for argv in (
        ["retime", str(wrong), "-o", str(tmp_path / "a.json")],
        ["perform", stroke, "--timing", str(wrong), "-o", str(tmp_path / "b.json")],
        ["perform", str(wrong), "--timing", stroke, "-o", str(tmp_path / "c.json")],
    ):
        with pytest.raises(SystemExit) as stop:
            main(argv)
        assert stop.value.code == 2
        (line,) = capsys.readouterr().err.strip().splitlines()
        assert line.startswith("holdframe: error: wrong.json: "), line
    assert not list(tmp_path.glob("[abc].json"))


def test_compare_refuses_a_report_named_as_another_format(tmp_path, capsys):
    """The report is JSON: `-o report.csv` wrote JSON into a .csv file, silently."""
    from holdframe.cli import main

    out = tmp_path / "report.csv"
    with pytest.raises(SystemExit) as stop:
        main(["compare", str(asset("examples/wave.json")), "-o", str(out)])
    assert stop.value.code == 2 and not out.exists()
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert "report.csv" in line and ".json" in line


def test_retime_bvh_writes_bvh_with_the_same_hierarchy_and_rate(tmp_path):
    out = tmp_path / "walk-retimed.bvh"
    proc = run("retime", WALK, "-o", out, "--sigma-s", "0.2")
    assert proc.returncode == 0, proc.stderr
    from holdframe.sources.bvh import load_bvh

    before, after = load_bvh(WALK), load_bvh(out)
    assert [j.name for j in after.joints] == [j.name for j in before.joints]
    assert after.frame_time == pytest.approx(before.frame_time)
    assert after.frames.shape == before.frames.shape
    np.testing.assert_allclose(after.frames[0], before.frames[0], atol=1e-5)
    np.testing.assert_allclose(after.frames[-1], before.frames[-1], atol=1e-4)


def test_retime_bvh_from_stdin_to_stdout():
    proc = run("retime", "-", "-o", "-", stdin=WALK.read_text())
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith("HIERARCHY") and "Frames: 994" in proc.stdout


@pytest.mark.parametrize(
    ("edit", "fragment"),
    [
        (lambda t: t.replace("Frame Time: .0083333", "Frame Time: 0"), "Frame Time must be"),
        (lambda t: t.replace("ROOT Hips", "ROOT"), "expected ROOT"),
        (lambda t: t.rstrip("\n") + " 1.0\n", "values, the hierarchy has 96 channels"),
        (lambda t: t.replace("JOINT LeftKnee", "JOIN LeftKnee"), "unexpected 'JOIN LeftKnee'"),
    ],
)
def test_broken_bvh_is_one_line_and_keeps_the_output(tmp_path, edit, fragment):
    src = tmp_path / "broken.bvh"
    src.write_text(edit(WALK.read_text()))
    out = tmp_path / "out.bvh"
    out.write_text("precious")
    proc = run("retime", src, "-o", out)
    assert proc.returncode == 2
    assert len(proc.stderr.strip().splitlines()) == 1 and fragment in proc.stderr
    assert out.read_text() == "precious"


def test_retime_applies_a_files_timing_edits_and_names_a_bad_one(tmp_path):
    data = json.loads(asset("examples/stroke.json").read_text())
    t = data["original"]["t"]
    pin = [21 / 12, t[0] + 0.1 * (t[-1] - t[0])]  # frame 21 at 12 fps: an early pose
    data["timing"] = {"chart_fps": 12, "pins": [pin], "inserted": [[t[-1] * 0.8, 6]]}
    source = tmp_path / "timed.json"
    source.write_text(json.dumps(data))
    out = tmp_path / "out.json"
    proc = run("retime", source, "-o", out, "--fps", "12")
    assert proc.returncode == 0, proc.stderr
    written = json.loads(out.read_text())
    jsonschema.validate(written, SCHEMA)
    assert written["timing"]["pins"] == [pin] and written["timing"]["chart_fps"] == 12
    assert written["retimed"]["t"][21] == pytest.approx(pin[0])
    assert written["retimed"]["source_t"][21] == pytest.approx(pin[1], abs=1e-9)
    assert np.all(np.diff(written["retimed"]["source_t"]) >= 0)
    data["timing"]["pins"] = [[1.0, "late"]]
    source.write_text(json.dumps(data))
    out.unlink()
    proc = run("retime", source, "-o", out)
    assert proc.returncode == 2
    assert proc.stderr.strip().count("\n") == 0 and "timing.pins[0][1]" in proc.stderr
    assert not out.exists()


@pytest.mark.parametrize(
    ("argv", "opened"),
    [([], None), (["scene.json"], "scene.json"), (["edit"], None), (["edit", "a.json"], "a.json")],
)
def test_the_editor_starts_without_building_the_parser(monkeypatch, argv, opened):
    """`holdframe [FILE]` opens the editor at once: the full parser (which imports the filter
    and every format) is not built; anything more goes through it, with its usual errors."""
    import holdframe.cli as cli
    import holdframe.ui.app as ui_app

    seen = []
    monkeypatch.setattr(ui_app, "run_editor", lambda file=None: seen.append(file) or 0)
    monkeypatch.setattr(cli, "build_parser", lambda: pytest.fail("the parser was built"))
    assert cli.main(argv) == 0
    assert seen == [opened]


def test_more_than_a_file_for_the_editor_is_the_parsers_one_line_error(capsys):
    from holdframe.cli import main

    with pytest.raises(SystemExit) as exit_:
        main(["a.json", "b.json"])
    assert exit_.value.code == 2
    assert capsys.readouterr().err.strip() == "holdframe: error: unrecognized arguments: b.json"


@pytest.mark.parametrize(
    "example", ["examples/stroke.json", "examples/mocap/cmu_131_01_start_walk_stop.bvh"]
)
def test_a_retime_without_edits_is_the_pipelines_result(example):
    """`holdframe retime` skips the extremes and holds a track without timing edits does not
    use; what it writes is still the pipeline's result, array for array."""
    from holdframe.scene.file import read_scene
    from holdframe.scene.pipeline import evaluate
    from holdframe.scene.retime import track_result as _result

    track = read_scene(asset(example)).scene.tracks[0]
    assert track.timing.empty
    got, want = _result(track, 24.0), evaluate(track, 24.0, strict=True).result
    for name in ("grid_t", "grid_warp", "source_t"):
        np.testing.assert_array_equal(getattr(got, name), getattr(want, name))
    np.testing.assert_array_equal(got.motion.points, want.motion.points)


@pytest.mark.parametrize("name", ["out.svgg", "out.xyz", "take.final"])
def test_an_output_suffix_that_names_no_format_is_refused(tmp_path, capsys, name):
    """A typo in OUT's suffix wrote a timed-path JSON under the name meant for another format."""
    from holdframe.cli import main

    out = tmp_path / name
    with pytest.raises(SystemExit) as exit_:
        main(["retime", str(asset("examples/stroke.json")), "-o", str(out)])
    assert exit_.value.code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and out.suffix in err and "--format" in err, err
    assert not out.exists()
    # --format names it; a name without a suffix is the input's own format
    stroke = str(asset("examples/stroke.json"))
    assert main(["retime", stroke, "-o", str(out), "--format", "svg"]) == 0
    assert out.read_text().lstrip().startswith("<")
    plain = tmp_path / "plain"
    assert main(["retime", str(asset("examples/stroke.json")), "-o", str(plain)]) == 0
    assert json.loads(plain.read_text())["retimed"]


def test_simulate_writes_the_format_its_output_names(tmp_path, capsys):
    """`simulate -o ball.svg` wrote a timed-path JSON named .svg."""
    from holdframe.cli import main

    svg = tmp_path / "ball.svg"
    assert main(["simulate", "bounce", "--duration", "1", "-o", str(svg)]) == 0
    assert "<animateMotion" in svg.read_text() or "<animate" in svg.read_text()
    typo = tmp_path / "ball.jsn"
    with pytest.raises(SystemExit) as exit_:
        main(["simulate", "bounce", "--duration", "1", "-o", str(typo)])
    assert exit_.value.code == 2 and "'.jsn'" in capsys.readouterr().err
    assert not typo.exists()


def test_a_mistyped_command_is_named_not_opened_in_the_editor(capsys):
    """`holdframe retme IN -o OUT` said "unrecognized arguments: IN -o OUT" (it took retme for
    the editor's file); `holdframe nope` started the editor on a file that is not there."""
    from holdframe.cli import main

    for argv, said in (
        (["retme", "s.json", "-o", "x.json"], "unknown command 'retme'"),
        (["nope"], "'nope' is no command and no file"),
    ):
        with pytest.raises(SystemExit) as exit_:
            main(argv)
        err = capsys.readouterr().err
        assert exit_.value.code == 2 and said in err and "retime" in err, err
        assert len(err.strip().splitlines()) == 1


def test_the_editor_without_a_display_is_one_line_not_an_abort(tmp_path):
    """Without DISPLAY (an ssh session, a container) Qt printed six lines and aborted (134)."""
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    env.pop("QT_QPA_PLATFORM", None)
    proc = subprocess.run(
        [*holdframe_command(), str(asset("examples/stroke.json"))],
        capture_output=True, text=True, env=env, timeout=60,
    )  # fmt: skip
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.strip().splitlines() == [proc.stderr.strip()] and "display" in proc.stderr
    # a DISPLAY with no X server behind it (a stale ssh -X session) is one line too
    stale = {**env, "DISPLAY": ":987"}
    proc = subprocess.run(
        [*holdframe_command(), str(asset("examples/stroke.json"))],
        capture_output=True, text=True, env=stale, timeout=60,
    )  # fmt: skip
    assert proc.returncode == 2 and "no X server at DISPLAY=:987" in proc.stderr, proc.stderr


def test_holds_marks_an_inserted_hold_which_no_weight_names(tmp_path, capsys):
    """`holds` listed an inserted hold like any other, but a weight naming its source time is
    refused: a pipeline could not tell which entries it may weight."""
    from holdframe.cli import main

    data = json.loads(asset("examples/stroke.json").read_text())
    data["timing"] = {"inserted": [[0.9, 6]]}
    path = tmp_path / "inserted.json"
    path.write_text(json.dumps(data))
    capsys.readouterr()
    assert main(["holds", str(path)]) == 0
    rows = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    inserted = [r for r in rows if r["inserted"]]
    assert [r["source"] for r in inserted] == [0.9] and inserted[0]["frames"] >= 5
    assert all(r["inserted"] is False for r in rows if r is not inserted[0])


@pytest.mark.parametrize("passes", [1, 20])
def test_holds_calls_a_rest_of_fewer_than_two_frames_an_extreme(tmp_path, capsys, passes):
    """`holds` listed "hold" with 0 frames (the example's end) and the editor drew a solid ×1
    diamond at 20 passes: a pose shown on one frame, as every in-between is, holds nothing.
    A hold rests two frames or more, as the spacing chart counts; fewer passes its extreme."""
    from holdframe.cli import main

    capsys.readouterr()
    stroke = str(asset("examples/stroke.json"))
    assert main(["holds", stroke, "--passes", str(passes)]) == 0
    rows = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert {r["kind"] for r in rows} == {"hold", "extreme"}
    for row in rows:
        assert (row["kind"] == "hold") == (row["frames"] >= 2), row


def test_holds_of_a_method_that_makes_new_poses_says_why_there_are_none(tmp_path, capsys):
    from holdframe.cli import main

    made = tmp_path / "cartoon.json"
    assert main(["retime", str(asset("examples/stroke.json")), "--method", "cartoon",
                 "-o", str(made)]) == 0  # fmt: skip
    capsys.readouterr()
    assert main(["holds", str(made)]) == 0
    out = capsys.readouterr()
    assert out.out == "" and "cartoon method" in out.err and len(out.err.splitlines()) == 1


def test_holds_writes_its_json_lines_only_to_a_file_named_for_them(tmp_path, capsys):
    """`holds -o h.svg` wrote JSON Lines into an .svg file, exit 0."""
    from holdframe.cli import main

    for name in ("h.svg", "h.csv"):
        with pytest.raises(SystemExit) as exit_:
            main(["holds", str(asset("examples/stroke.json")), "-o", str(tmp_path / name)])
        assert exit_.value.code == 2 and not (tmp_path / name).exists()
        err = capsys.readouterr().err
        assert len(err.splitlines()) == 1 and "JSON Lines; name it .jsonl" in err
    assert main(["holds", str(asset("examples/stroke.json")), "-o", str(tmp_path / "h.jsonl")]) == 0
    lines = (tmp_path / "h.jsonl").read_text().splitlines()
    assert lines and all(json.loads(line)["kind"] in ("hold", "extreme") for line in lines)


def test_compare_measures_the_files_own_settings_and_timing_edits(tmp_path):
    """`compare` ran the filter at its defaults and without the file's timing edits, so its
    figures were not those of the file's result (`retime`, and batch's summary)."""
    from holdframe.cli import main

    data = json.loads(asset("examples/stroke.json").read_text())
    data["filter"] = {"sigma_s": 0.4, "sigma_v": "auto", "passes": 2, "strength": 1.0}
    settings = tmp_path / "settings.json"
    settings.write_text(json.dumps(data))
    report = tmp_path / "report.json"
    assert main(["compare", str(settings), "-o", str(report)]) == 0
    params = json.loads(report.read_text())["methods"]["animation-bilateral"]["params"]
    assert (params["sigma_s"], params["passes"]) == (0.4, 2)
    # with a heavier hold the filter's row measures more time near the extremes
    del data["filter"]
    plain, weighted = tmp_path / "plain.json", tmp_path / "weighted.json"
    plain.write_text(json.dumps(data))
    holds = [json.loads(line) for line in run("holds", plain).stdout.splitlines()]
    hold = max((h for h in holds if h["kind"] == "hold"), key=lambda h: h["end"] - h["start"])
    data["timing"] = {"weights": [[hold["source"], 3.0]]}
    weighted.write_text(json.dumps(data))
    near = []
    for path in (plain, weighted):
        assert main(["compare", str(path), "-o", str(report)]) == 0
        figures = json.loads(report.read_text())["methods"]["animation-bilateral"]["figures"]
        near.append(figures["share_near_extremes_after"])
    assert near[1] > near[0] + 0.02


def test_a_version_written_as_a_float_reads_and_a_far_weight_names_the_nearest_extreme(
    tmp_path, capsys
):
    """`"version": 1.0` (a writer's float) was refused; a weight at 1e308 s said the nearest
    extreme was the first (at 0 s), not the last."""
    from holdframe.cli import main

    data = json.loads(asset("examples/stroke.json").read_text())
    data["version"] = 1.0
    path = tmp_path / "float.json"
    path.write_text(json.dumps(data))
    assert main(["retime", str(path), "-o", str(tmp_path / "out.json")]) == 0
    data["timing"] = {"weights": [[1e308, 2.0]]}
    path.write_text(json.dumps(data))
    with pytest.raises(SystemExit):
        main(["retime", str(path), "-o", str(tmp_path / "far.json")])
    end = data["original"]["t"][-1]
    assert f"the nearest extreme is at {end:.3f} s" in capsys.readouterr().err


def test_holds_of_a_scene_say_where_each_track_starts(tmp_path, capsys):
    """`holds` gave each track's times in its own time with nothing saying where it starts, so
    they did not line up with a scene export (the CSV is in scene time)."""
    from holdframe.cli import main

    stroke = json.loads(asset("examples/stroke.json").read_text())
    body = {k: v for k, v in stroke.items() if k not in ("format", "version")}
    scene = {"format": stroke["format"], "version": 2,
             "tracks": [{**body, "name": "a"}, {**body, "name": "b", "offset": 0.5}]}  # fmt: skip
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(scene))
    capsys.readouterr()
    assert main(["holds", str(path)]) == 0
    rows = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert {r["track"]: r["offset"] for r in rows} == {"a": 0.0, "b": 0.5}
    a = [r["start"] for r in rows if r["track"] == "a"]
    b = [r["start"] for r in rows if r["track"] == "b"]
    assert a == b  # each in its own time: the offset places it


def test_simulate_without_retiming_into_an_export_says_what_to_do(tmp_path, capsys):
    from holdframe.cli import main

    out = tmp_path / "raw.svg"
    with pytest.raises(SystemExit) as exit_:
        main(["simulate", "bounce", "--duration", "1", "--no-retime", "-o", str(out)])
    err = capsys.readouterr().err
    assert exit_.value.code == 2 and "leave --no-retime out" in err and not out.exists()


def test_a_file_another_method_made_is_retimed_with_that_method(tmp_path):
    """A file `retime --method cartoon` wrote, read without the editor's key, was retimed with
    the animation bilateral filter: its filter block's method and settings were dropped."""
    from holdframe.cli import main

    made = tmp_path / "cartoon.json"
    assert main(["retime", str(asset("examples/stroke.json")), "--method", "cartoon",
                 "-o", str(made)]) == 0  # fmt: skip
    data = json.loads(made.read_text())
    data.pop("holdframe_editor", None)
    data["filter"]["amount"] = 1.5
    bare = tmp_path / "bare.json"
    bare.write_text(json.dumps(data))
    again = tmp_path / "again.json"
    assert main(["retime", str(bare), "-o", str(again)]) == 0
    written = json.loads(again.read_text())["filter"]
    assert written["method"] == "cartoon" and written["amount"] == 1.5


def test_a_bvh_of_a_scene_says_which_tracks_it_leaves_out(tmp_path, capsys):
    """A BVH holds the capture track only: the other tracks are named on stderr (they were
    left out silently)."""
    from holdframe.cli import main
    from holdframe.scene.file import read_scene, scene_json
    from holdframe.scene.model import Scene

    capture = read_scene(asset("examples/mocap/cmu_131_03_start_hop_stop.bvh")).scene.tracks[0]
    stroke = read_scene(asset("examples/stroke.json")).scene.tracks[0]
    source = tmp_path / "mixed.json"
    source.write_text(json.dumps(scene_json(Scene((capture, stroke)))))
    out = tmp_path / "mixed.bvh"
    assert main(["retime", str(source), "-o", str(out)]) == 0
    assert out.read_text().startswith("HIERARCHY")
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert "note" in line and f"left out: {stroke.name}" in line


@pytest.mark.parametrize("switch", ["visible", "solo"])
def test_a_bvh_of_a_scene_whose_capture_is_hidden_names_it(tmp_path, capsys, switch):
    """The scene's capture hidden (or another track soloed): the BVH export said "this has no
    capture track"; now it names the capture and how to write it, before any work."""
    from dataclasses import replace

    from holdframe.cli import main
    from holdframe.scene.file import read_scene, scene_json
    from holdframe.scene.model import Scene

    capture = read_scene(asset("examples/mocap/cmu_131_03_start_hop_stop.bvh")).scene.tracks[0]
    stroke = read_scene(asset("examples/stroke.json")).scene.tracks[0]
    if switch == "visible":
        capture = replace(capture, visible=False)
    else:
        stroke = replace(stroke, solo=True)
    source = tmp_path / "mixed.json"
    source.write_text(json.dumps(scene_json(Scene((capture, stroke)))))
    out = tmp_path / "mixed.bvh"
    with pytest.raises(SystemExit) as exit_:
        main(["retime", str(source), "-o", str(out)])
    assert exit_.value.code == 2 and not out.exists()
    err = capsys.readouterr().err
    why, advice = ("hidden", "show it") if switch == "visible" else ("not soloed", "solo it")
    assert f"the capture track {capture.name!r} is {why}: {advice}" in err and "--track" in err
    assert main(["retime", str(source), "-o", str(out), "--track", capture.name]) == 0
    assert out.read_text().startswith("HIERARCHY")
