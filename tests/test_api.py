"""`import holdframe`: the pipeline API on plain arrays."""

import doctest
import subprocess
import sys

import numpy as np
import pytest

import holdframe
import holdframe.api
from holdframe.core.bilateral import FilterParams
from holdframe.core.bilateral import retime as core_retime
from holdframe.core.trajectory import Trajectory

from .core.helpers import distance_to_polyline


def sketch():
    t = np.sort(np.r_[0.0, np.random.default_rng(3).uniform(0, 2, 300), 2.0])
    return t, np.c_[150 * np.sin(np.pi * t), 40 * np.cos(2 * np.pi * t)]


def test_retime_returns_arrays_on_the_path_with_the_filters_warp():
    t, pts = sketch()
    out = holdframe.retime(t, pts, sigma_s=0.2)
    assert isinstance(out.points, np.ndarray) and out.points.shape == pts.shape
    np.testing.assert_array_equal(out.t, t)
    assert np.all(np.diff(out.source_t) >= 0)
    assert out.source_t[0] == t[0] and out.source_t[-1] == t[-1]
    assert distance_to_polyline(out.points, pts).max() < 1e-6
    direct = core_retime(Trajectory(t, pts), FilterParams(sigma_s=0.2))
    np.testing.assert_allclose(out.source_t, direct.source_t)
    assert out.sigma_v == pytest.approx(direct.params.sigma_v)


def test_retime_at_a_frame_rate():
    t, pts = sketch()
    out = holdframe.retime(t, pts, fps=24)
    assert np.allclose(np.diff(out.t)[:-1], 1 / 24)
    assert out.t[0] == 0.0 and out.t[-1] >= 2.0 - 1e-9


def test_bad_arguments_raise_the_named_error():
    t, pts = sketch()
    with pytest.raises(holdframe.HoldframeError, match="sigma_s"):
        holdframe.retime(t, pts, sigma_s=-1)
    with pytest.raises(holdframe.HoldframeError, match="unknown method"):
        holdframe.run("nope", t, pts)


def test_run_and_methods_cover_the_registry():
    t, pts = sketch()
    names = holdframe.methods()
    assert {"animation-bilateral", "image-bilateral", "keyframe-ease", "cartoon"} <= set(names)
    _, moved = holdframe.run("image-bilateral", t, pts, sigma_s=0.2)
    assert distance_to_polyline(moved, pts).max() > 0.1  # Eq. (1) leaves the path


def test_docstring_examples_run():
    failures, tried = doctest.testmod(holdframe.api)
    assert tried >= 6 and failures == 0


def test_write_then_read_round_trips_a_timed_path_and_writes_exports(tmp_path):
    t, pts = sketch()
    assert holdframe.write(tmp_path / "s.json", t, pts, sigma_s=0.2) == "json"
    doc = holdframe.read(tmp_path / "s.json")
    np.testing.assert_allclose(doc.original.points, pts)
    expected = holdframe.retime(t, pts, sigma_s=0.2)
    np.testing.assert_allclose(doc.retimed.points, expected.points, atol=1e-9)
    assert holdframe.write(tmp_path / "s.csv", t, pts, fps=24) == "csv"
    rows = (tmp_path / "s.csv").read_text().splitlines()
    assert len(rows) == 1 + len(holdframe.frame_times(t[0], t[-1], 24))
    with pytest.raises(holdframe.HoldframeError):
        holdframe.write(tmp_path / "s.nope", t, pts, format="nope")
    assert not (tmp_path / "s.nope").exists()


def test_import_holdframe_loads_no_scipy_or_qt():
    code = (
        "import sys, holdframe; "
        "print(sorted(m for m in sys.modules if m.split('.')[0] in ('scipy', 'PySide6', 'numpy')))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_the_api_shows_its_functions_and_takes_auto_for_sigma_v():
    """dir(holdframe) listed none of the functions (tab completion showed nothing), and
    sigma_v="auto", as files and the CLI take it, was refused."""
    import numpy as np

    import holdframe

    assert {"retime", "holds", "write", "batch", "HoldframeError"} <= set(dir(holdframe))
    t = np.linspace(0.0, 1.0, 121)
    points = np.c_[200 * t, 50 * np.sin(6 * t)]
    auto = holdframe.retime(t, points, sigma_v="auto")
    none = holdframe.retime(t, points, sigma_v=None)
    np.testing.assert_array_equal(auto.source_t, none.source_t)


def test_the_api_applies_timing_edits_as_a_file_does():
    """retime, holds and write took no timing edits: a pipeline had to write JSON and run the
    CLI to weight the holds `holds` lists."""
    import json
    import tempfile
    from pathlib import Path

    import numpy as np
    import pytest

    import holdframe
    from holdframe.resources import asset

    data = json.loads(asset("examples/stroke.json").read_text())
    t, points = np.array(data["original"]["t"]), np.array(data["original"]["points"])
    listed = holdframe.holds(t, points)
    hold = max((h for h in listed if h["kind"] == "hold"), key=lambda h: h["end"] - h["start"])
    timing = {"weights": [[hold["source"], 3.0]]}
    plain = holdframe.retime(t, points)
    heavier = holdframe.retime(t, points, timing=timing)
    assert heavier.t[-1] > plain.t[-1] + 0.2  # the heavier hold lengthened the result
    # as the command line gives it for the same file
    data["timing"] = timing
    folder = Path(tempfile.mkdtemp())
    (folder / "in.json").write_text(json.dumps(data))
    from holdframe.cli import main

    assert main(["retime", str(folder / "in.json"), "-o", str(folder / "o.json")]) == 0
    written = json.loads((folder / "o.json").read_text())["retimed"]
    np.testing.assert_allclose(heavier.t, written["t"])
    np.testing.assert_allclose(heavier.source_t, written["source_t"])
    after = holdframe.holds(t, points, timing=timing)
    assert any(h["weight"] == 3.0 and h["source"] == hold["source"] for h in after)
    # the chart rate the edits are timed on counts the frames, as in a file
    at30 = holdframe.holds(t, points, timing={**timing, "chart_fps": 30})
    data["timing"] = {**timing, "chart_fps": 30}
    (folder / "in30.json").write_text(json.dumps(data))
    from holdframe.scene.file import read_scene
    from holdframe.scene.pipeline import holds as track_holds

    scene = read_scene(folder / "in30.json").scene
    assert at30 == track_holds(scene.tracks[0], scene.chart_fps)
    assert holdframe.write(folder / "o.svg", t, points, timing=timing, fps=24) == "svg"
    with pytest.raises(holdframe.HoldframeError, match=r"^timing\.weights\[0\]: 99 s names no"):
        holdframe.retime(t, points, timing={"weights": [[99.0, 2.0]]})
    with pytest.raises(holdframe.HoldframeError, match=r"^timing: must be a dict"):
        holdframe.retime(t, points, timing=[[1.0, 2.0]])


def test_a_typo_in_the_api_s_timing_edits_is_refused():
    """{"wieghts": …} gave the unedited shot, and "Keep_duration" was dropped, silently."""
    import numpy as np
    import pytest

    import holdframe

    t = np.linspace(0.0, 2.0, 241)
    points = np.c_[100 * np.sin(np.pi * t), 20 * t]
    for typo in ({"wieghts": [[0.5, 2.0]]}, {"weights": [[0.5, 2.0]], "Keep_duration": True}):
        with pytest.raises(holdframe.HoldframeError, match="timing: unknown key"):
            holdframe.retime(t, points, timing=typo)
    holdframe.retime(t, points, timing={"weights": [[0.5, 2.0]], "keep_duration": True})


def test_a_motion_that_never_moves_gives_no_numpy_warning():
    """It printed "RuntimeWarning: divide by zero" (an exception under -W error)."""
    import warnings

    import numpy as np

    import holdframe

    t = np.linspace(0.0, 2.0, 200)
    still = np.full((200, 2), 5.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        out = holdframe.retime(t, still)
        holdframe.holds(t, still)
    assert np.all(out.points == 5.0)


def test_a_capture_built_by_hand_is_checked_as_a_file_is():
    """holdframe.Capture with frames as a list, too few channels or a frame time in text gave
    TypeError and IndexError tracebacks from inside the BVH code."""
    import numpy as np
    import pytest

    import holdframe
    from holdframe.resources import asset

    walk = holdframe.read(asset("examples/mocap/cmu_131_01_start_walk_stop.bvh"))
    listed = holdframe.Capture(walk.joints, walk.frame_time, walk.frames.tolist())
    np.testing.assert_array_equal(holdframe.retime(listed).points, holdframe.retime(walk).points)
    assert listed.poses.shape == walk.poses.shape  # (its properties worked on arrays only)
    nan = walk.frames.copy()
    nan[3, 5] = np.nan
    for args, message in (
        ((walk.joints, walk.frame_time, walk.frames[:, :90]), "96 channels"),
        ((walk.joints, "0.01", walk.frames), "frame_time: must be a number"),
        ((walk.joints, 0.0, walk.frames), "frame_time: must be a positive number"),
        ((walk.joints, walk.frame_time, nan), r"capture.frames\[3\]\[5\]: must be finite"),
        (([], 0.0, np.zeros((0, 0))), "capture.joints"),
    ):
        with pytest.raises(holdframe.HoldframeError, match=message):
            holdframe.Capture(*args)


def test_a_document_given_for_a_motion_names_its_arrays():
    """A scene, a track or a timed path given to retime said "points: missing"."""
    import pytest

    import holdframe
    from holdframe.resources import asset

    scene = holdframe.read_scene(asset("examples/stroke.json"))
    doc = holdframe.read(asset("examples/stroke.json"))
    for given, says in ((scene, "a Scene"), (scene.tracks[0], "a Track"), (doc, "a TimedPath")):
        with pytest.raises(holdframe.HoldframeError, match=f"t: {says} is not a motion's arrays"):
            holdframe.retime(given)
    out = holdframe.retime(doc.original.t, doc.original.points)  # as the message says
    assert len(out.t) > 0


def test_write_never_replaces_the_capture_it_was_given(tmp_path):
    """`write("cap.bvh", read("cap.bvh"))` replaced the capture with its retimed copy, which
    `holdframe retime cap.bvh -o cap.bvh` refuses."""
    import shutil

    import pytest

    from holdframe.resources import asset

    capture = tmp_path / "cap.bvh"
    shutil.copy(asset("examples/mocap/cmu_131_03_start_hop_stop.bvh"), capture)
    raw = capture.read_bytes()
    walk = holdframe.read(capture)
    with pytest.raises(holdframe.HoldframeError, match="is the capture this one was read from"):
        holdframe.write(capture, walk)
    assert capture.read_bytes() == raw
    assert holdframe.write(tmp_path / "retimed.bvh", walk) == "bvh"


def test_a_frame_rate_and_a_value_just_out_of_range_are_named_as_given(tmp_path):
    """fps=0 for a scene was blamed on its first track ("tracks[0]: frame rate …"); a value
    just past a limit read as the limit ("must be between 0 and 0.5 s, got 0.5")."""
    import pytest

    from holdframe.resources import asset

    with pytest.raises(holdframe.HoldframeError, match=r"^fps: must be a frame rate from"):
        holdframe.write_scene(tmp_path / "w.svg", asset("examples/wave.json"), fps=0)
    t, pts = sketch()
    with pytest.raises(holdframe.HoldframeError, match=r"got 0\.5000001$"):
        holdframe.retime(t, pts, ease=0.5000001)
    assert not (tmp_path / "w.svg").exists()
