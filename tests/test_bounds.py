"""Issue 23: tiny but positive rates and times are refused in one line, and every fixed-rate
sampling has at least two frames (so what `--fps` writes reads back)."""

import json

import numpy as np
import pytest

from holdframe import io
from holdframe.core import limits
from holdframe.core.errors import HoldframeError
from holdframe.core.metrics import extreme_times
from holdframe.core.timed_path import load_timed_path
from holdframe.core.timing import CHART_RATES, MAX_CHART_RATE, timing_from_json
from holdframe.core.trajectory import frame_times
from holdframe.resources import asset
from tests.exports import check_reads_back
from tests.test_reliability import assert_one_line_error, cli

STROKE = asset("examples/stroke.json")


def stroke_with_chart_rate(tmp_path, fps):
    """The stroke example with every extreme weighted 3 and a hold inserted, at chart rate fps."""
    data = json.loads(STROKE.read_text())
    extremes = extreme_times(load_timed_path(STROKE).original)
    data["timing"] = {
        "chart_fps": fps,
        "weights": [[float(s), 3.0] for s in extremes],
        "inserted": [[float(extremes[1]), 3]],
    }
    path = tmp_path / "in.json"
    path.write_text(json.dumps(data))
    return path


# -- 1. tiny chart rates -------------------------------------------------------------------------


@pytest.mark.parametrize("fps", [5e-324, 1e-320, 1e-300, limits.MIN_CHART_FPS / 2])
def test_a_tiny_chart_rate_is_one_line_and_writes_nothing(tmp_path, fps):
    out = tmp_path / "out.json"
    status, err = cli("retime", stroke_with_chart_rate(tmp_path, fps), "-o", out)
    assert_one_line_error(status, err, "timing.chart_fps")
    assert not out.exists()


def test_the_lowest_chart_rate_is_accepted_and_its_result_reads_back(tmp_path):
    out = tmp_path / "out.json"
    path = stroke_with_chart_rate(tmp_path, limits.MIN_CHART_FPS)
    data = json.loads(path.read_text())
    data["timing"] = {"chart_fps": limits.MIN_CHART_FPS, "pins": [[1.0, 1.1]]}
    path.write_text(json.dumps(data))
    status, err = cli("retime", path, "-o", out)
    assert status == 0, err
    back = load_timed_path(out)
    assert np.isfinite(back.retimed.points).all() and np.isfinite(back.source_t).all()
    # held frames of a day each: the shot would outlast any time a motion may have
    status, err = cli("retime", stroke_with_chart_rate(tmp_path, limits.MIN_CHART_FPS), "-o", out)
    assert_one_line_error(status, err, "choose a higher chart rate")


def test_the_chart_rates_the_panel_offers_and_the_schema_are_within_the_limits():
    assert all(limits.MIN_CHART_FPS <= fps <= MAX_CHART_RATE for fps in CHART_RATES)
    schema = json.loads(asset("timed-path.schema.json").read_text())
    chart = schema["$defs"]["track"]["properties"]["timing"]["properties"]["chart_fps"]
    assert (chart["minimum"], chart["maximum"]) == (limits.MIN_CHART_FPS, MAX_CHART_RATE)
    scene = schema["allOf"][1]["then"]["properties"]["chart_fps"]  # a scene's, version 2
    assert (scene["minimum"], scene["maximum"]) == (limits.MIN_CHART_FPS, MAX_CHART_RATE)
    with pytest.raises(HoldframeError, match=r"timing\.chart_fps"):
        timing_from_json({"chart_fps": 5e-324})


@pytest.mark.parametrize(
    ("start", "end", "fps", "fragment"),
    [
        (float("nan"), 1.0, 24.0, "start"),
        (0.0, float("nan"), 24.0, "end"),
        (0.0, float("inf"), 24.0, "end"),
        (2.0 * limits.MAX_TIME, 3.0 * limits.MAX_TIME, 24.0, "start"),
        (1.0, 0.0, 24.0, "before"),
        (0.5, limits.MAX_TIME, limits.MIN_FPS, "last frame"),
        (0.0, 1.0, 5e-324, "frame rate"),
    ],
)
def test_frame_times_refuses_what_would_not_be_finite_times(start, end, fps, fragment):
    with pytest.raises(HoldframeError, match=fragment) as caught:
        frame_times(start, end, fps)
    assert "\n" not in str(caught.value)


def test_frame_times_at_the_edges_of_the_limits_are_finite_and_in_range():
    for start, end, fps in [
        (-limits.MAX_TIME, limits.MAX_TIME, limits.MIN_FPS),
        (limits.MAX_TIME - 1.0, limits.MAX_TIME, 1.0),
    ]:
        times = frame_times(start, end, fps)
        assert np.isfinite(times).all() and np.abs(times).max() <= limits.MAX_TIME
        assert times[0] == start and times[-1] >= end


# -- 2. every fixed-rate sampling has at least two frames ----------------------------------------

NS_BVH = (
    "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\n}\n"
    "MOTION\nFrames: 2\nFrame Time: 1e-9\n0 0 0\n1 2 3\n"
)


@pytest.mark.parametrize(
    ("start", "end", "fps"),
    [
        (0.0, limits.MIN_TIME_STEP, 24.0),
        (0.0, limits.MIN_TIME_STEP, limits.MAX_FPS),
        (-5.0, -5.0 + limits.MIN_TIME_STEP, limits.MIN_FPS),
        (0.0, 0.0, 24.0),
    ],
)
def test_frame_times_gives_at_least_two_frames_the_last_at_or_after_the_end(start, end, fps):
    times = frame_times(start, end, fps)
    assert len(times) == 2 and times[0] == start and times[-1] >= end
    assert times[1] - times[0] == pytest.approx(1.0 / fps)


@pytest.fixture(scope="module")
def nanosecond_inputs(tmp_path_factory):
    folder = tmp_path_factory.mktemp("ns")
    sketch = folder / "ns.json"
    sketch.write_text(
        json.dumps(
            {
                "format": "holdframe.timed-path",
                "version": 1,
                "original": {"t": [0.0, 1e-9], "points": [[0.0, 0.0], [10.0, 5.0]]},
            }
        )
    )
    capture = folder / "ns.bvh"
    capture.write_text(NS_BVH)
    return {"sketch": sketch, "capture": capture}


@pytest.mark.parametrize("fmt", sorted(io.FORMATS))
@pytest.mark.parametrize("kind", ["sketch", "capture"])
def test_every_writer_at_24_fps_on_a_nanosecond_motion_reads_back(
    nanosecond_inputs, tmp_path, kind, fmt
):
    out = tmp_path / f"out{io.FORMATS[fmt].suffixes[0]}"
    status, err = cli("retime", nanosecond_inputs[kind], "-o", out, "--format", fmt, "--fps", "24")
    if status == 0:
        check_reads_back(out, fmt)
    else:  # a format this motion has no place in (BVH of a sketch, a 2-D export of a capture)
        assert_one_line_error(status, err)
        assert not out.exists()


def test_a_pose_interpolated_between_two_at_the_limit_reads_back():
    """a·(1 − u) + b·u of two poses at 1e100 rounds to 1.0000000000000002e100: the retimed file
    of such a capture was refused when read again ("1e+100 is out of range")."""
    from holdframe.core.limits import MAX_COORDINATE
    from holdframe.core.trajectory import Trajectory

    edge = Trajectory([0.0, 1.0], [[MAX_COORDINATE, 0.0], [MAX_COORDINATE, 0.0]])
    between = edge.at(np.linspace(0.0, 1.0, 101))
    Trajectory(np.linspace(0.0, 1.0, 101), between)  # accepted as it is written
