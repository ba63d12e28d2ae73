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
