"""Issue 23, cost: reading a file whose extra key holds millions of values, and `compare` on long
motions and captures, are bounded. The tests count work (values parsed, Python calls, pairs
measured, bytes allocated) rather than time it, so they hold on any machine."""

from __future__ import annotations

import json
import sys
import tracemalloc

import numpy as np
import pytest
from scipy.spatial import cKDTree

from holdframe.core import limits, metrics
from holdframe.core.methods import run_method
from holdframe.core.timed_path import encode, load_timed_path, parse_json_text
from holdframe.core.trajectory import Trajectory
from holdframe.resources import asset
from holdframe.sources.bvh import load_bvh, pose_vectors
from tests.core.test_bounded_cost import brute_force
from tests.test_reliability import assert_one_line_error, cli

STROKE = asset("examples/stroke.json")
WALK = asset("examples/mocap/cmu_131_01_start_walk_stop.bvh")


def with_extra_key(path, junk: str):
    text = STROKE.read_text().rstrip().removesuffix("}") + f', "junk": {junk}}}'
    path.write_text(text)
    return path


# -- reading and writing an unknown key --------------------------------------------------------


def test_a_file_past_the_value_budget_is_refused_before_it_is_parsed(tmp_path):
    empties = limits.MAX_JSON_VALUES // 2 + 1  # each "[]," is a bracket and a comma
    text = with_extra_key(tmp_path / "in.json", "[" + ",".join(["[]"] * empties) + "]")
    source = text.read_text()
    tracemalloc.start()
    with pytest.raises(Exception, match="JSON values"):
        parse_json_text(source)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert peak < 2**20  # the parse would have made 8 million lists (over 500 MB)
    out = tmp_path / "out.json"
    status, err = cli("retime", text, "-o", out)
    assert_one_line_error(status, err, "JSON values")
    assert not out.exists()


def python_calls(fn):
    """How many Python-level calls (functions and generator steps) ``fn()`` makes."""
    count = 0

    def profile(frame, event, arg):
        nonlocal count
        if event == "call":
            count += 1

    sys.setprofile(profile)
    try:
        fn()
    finally:
        sys.setprofile(None)
    return count


@pytest.mark.parametrize("junk", ["[]", "{}", "0.5", '"ab"', '{"k": [1, "x", null]}'])
def test_an_unknown_key_of_many_values_reads_and_writes_without_a_step_per_value(tmp_path, junk):
    count = 200_000
    path = with_extra_key(tmp_path / "in.json", "[" + ",".join([junk] * count) + "]")
    doc = load_timed_path(path)
    assert len(doc.extra["junk"]) == count
    from holdframe.core.timed_path import timed_path_json

    data = timed_path_json(doc.original, extra=doc.extra)
    calls = python_calls(lambda: encode(data))
    assert calls < count / 20, calls  # before: several per element
    assert json.loads(encode(data))["junk"] == doc.extra["junk"]


def test_a_big_unknown_object_is_written_in_slices_and_reads_back(tmp_path):
    members = ",".join(f'"k{i}": {{"v": [{i}, "{i}"]}}' for i in range(100_000))
    doc = load_timed_path(with_extra_key(tmp_path / "in.json", "{" + members + "}"))
    from holdframe.core.timed_path import timed_path_json

    data = timed_path_json(doc.original, extra=doc.extra)
    assert python_calls(lambda: encode(data)) < 10_000
    assert json.loads(encode(data))["junk"] == doc.extra["junk"]


def test_non_finite_numbers_in_an_extra_key_are_still_refused_on_write():
    from holdframe.core.errors import HoldframeError

    for junk in (
        [{"a": float("nan")}],
        [1.0, float("inf")],
        {f"k{i}": [float("nan")] for i in range(3000)},
    ):
        with pytest.raises(HoldframeError, match="not finite"):
            encode({"junk": junk})


# -- the distance from the path, and compare ----------------------------------------------------


def wave(n):
    """Back and forth along one line for n samples at 120 Hz: every stretch passed n/250 times."""
    rng = np.random.default_rng(0)
    t = np.arange(n) / 120
    return Trajectory(t, np.c_[300 * np.sin(3 * t) + rng.normal(0, 0.3, n), rng.normal(0, 0.3, n)])


def deviation_work(traj, name, monkeypatch):
    """(pairs measured, deviation) of the timing figures of method ``name`` on ``traj``."""
    result = run_method(name, traj)
    pairs = 0
    measure = metrics._pair_distances

    def counted(points, sa, sab, p_rows, s_rows):
        nonlocal pairs
        pairs += len(p_rows)
        return measure(points, sa, sab, p_rows, s_rows)

    monkeypatch.setattr(metrics, "_pair_distances", counted)
    figures = metrics.timing_figures(traj, result.motion, result.source_t)
    monkeypatch.setattr(metrics, "_pair_distances", measure)
    return pairs, figures.path_deviation


@pytest.mark.parametrize("name", ["image-bilateral", "cartoon", "animation-bilateral"])
def test_the_path_deviation_costs_pairs_in_proportion_to_the_samples(monkeypatch, name):
    for n in (10_000, 30_000):
        pairs, _ = deviation_work(wave(n), name, monkeypatch)
        # a bounded number of (pose, piece) pairs per pose, however often the path passes the
        # same stretch (before: every pose against every pass, ~n/125 pieces each)
        assert pairs < 100 * n, (n, pairs)


@pytest.mark.parametrize("seed", range(8))
def test_the_largest_distance_is_the_brute_force_largest_within_the_tolerance(seed):
    rng = np.random.default_rng(seed)
    n, d = int(rng.integers(3, 400)), int(rng.choice([1, 2, 3, 5]))
    steps = rng.normal(size=(n, d)) * rng.choice([0, 1, 10], size=(n, 1))
    if seed % 2:  # back and forth over the same stretch
        block = steps[: max(n // 8, 2)]
        steps = np.concatenate([block * sign for sign in [1, -1] * 8])[:n]
    path = np.cumsum(steps, axis=0)
    points = path[rng.integers(0, n, 300)] + rng.normal(size=(300, d)) * rng.choice([0, 0.01, 1])
    hint = rng.integers(0, n - 1, 300)
    exact = brute_force(points, path).max()
    got = metrics.max_distance_to_path(points, path, hint)
    size = np.linalg.norm(np.ptp(path, axis=0))
    assert exact - metrics.DEVIATION_TOLERANCE * size - 1e-12 <= got <= exact * (1 + 1e-9) + 1e-12
    assert metrics.max_distance_to_path(points, path, hint, tolerance=0.0) == pytest.approx(
        exact, rel=1e-9, abs=1e-12
    )


def capture(frames):
    """The CMU walk's pose vectors (114 numbers a frame) repeated to ``frames`` frames."""
    bvh = load_bvh(WALK)
    poses = pose_vectors(bvh)
    tiled = np.tile(poses, (-(-frames // len(poses)), 1))[:frames]
    return Trajectory(np.arange(frames) * bvh.frame_time, tiled)


def test_compare_figures_of_a_capture_take_memory_in_proportion_to_it():
    traj = capture(6000)
    result = run_method("cartoon", traj)  # moves poses: the distance and path times measured
    tracemalloc.start()
    metrics.timing_figures(traj, result.motion, result.source_t)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    # before: the ball queries' candidate lists of 4,096 poses at a time against every piece
    assert peak < 40 * traj.points.nbytes, peak / traj.points.nbytes


class CountingTree:
    """A k-d tree that counts the points it is asked about with a distance bound."""

    def __init__(self, points):
        self.tree, self.bounded = cKDTree(points), 0

    def query(self, x, *args, **kwargs):
        if "distance_upper_bound" in kwargs:
            self.bounded += len(x)
        return self.tree.query(x, *args, **kwargs)


@pytest.mark.parametrize("seed", range(4))
def test_share_near_is_the_bounded_query_s_answer_with_few_bounded_queries(seed):
    rng = np.random.default_rng(seed)
    heading = np.cumsum(rng.normal(0, 0.2, 20_000))
    pts = np.cumsum(np.c_[np.cos(heading), np.sin(heading)], axis=0)
    poses = pts[rng.integers(0, len(pts), 300)] + rng.normal(size=(300, 2))
    radius = float(rng.uniform(1, 30))
    expected = np.isfinite(cKDTree(poses).query(pts, distance_upper_bound=radius)[0])
    tree = CountingTree(poses)
    np.testing.assert_array_equal(metrics._within(tree, pts, radius), expected)
    assert tree.bounded < len(pts) / 4
