"""Issue 23: tiny but positive rates and times are refused in one line, and every fixed-rate
sampling has at least two frames (so what `--fps` writes reads back)."""

import json

import numpy as np
import pytest

from holdframe.core import limits
from holdframe.core.errors import HoldframeError
from holdframe.core.metrics import extreme_times
from holdframe.core.timed_path import load_timed_path
from holdframe.core.timing import CHART_RATES, MAX_CHART_RATE, timing_from_json
from holdframe.core.trajectory import frame_times
from holdframe.resources import asset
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
    status, err = cli("retime", stroke_with_chart_rate(tmp_path, limits.MIN_CHART_FPS), "-o", out)
    assert status == 0, err
    back = load_timed_path(out)
    assert np.isfinite(back.retimed.points).all() and np.isfinite(back.source_t).all()


def test_the_chart_rates_the_panel_offers_and_the_schema_are_within_the_limits():
    assert all(limits.MIN_CHART_FPS <= fps <= MAX_CHART_RATE for fps in CHART_RATES)
    schema = json.loads(asset("timed-path.schema.json").read_text())
    chart = schema["properties"]["timing"]["properties"]["chart_fps"]
    assert (chart["minimum"], chart["maximum"]) == (limits.MIN_CHART_FPS, MAX_CHART_RATE)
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
