"""Issue 23 (API) and issue 21 (captures as arrays): every odd argument of the Python API is one
`HoldframeError`, nothing is lost or misread on the way in, and a BVH reads as arrays."""

import os
from fractions import Fraction

import numpy as np
import pytest

import holdframe
from holdframe import HoldframeError
from holdframe.resources import asset

WALK = asset("examples/mocap/cmu_131_01_start_walk_stop.bvh")
WAVE = asset("examples/wave.json")


def sketch(n=120):
    t = np.linspace(0.0, 2.0, n)
    return t, np.c_[150 * np.sin(np.pi * t), 40 * np.cos(2 * np.pi * t)]


# -- paths --------------------------------------------------------------------------------------


def test_a_bytes_path_writes_the_file_it_names(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    t, pts = sketch()
    assert holdframe.write(b"x.json", t, pts) == "json"
    assert os.listdir(tmp_path) == ["x.json"]
    assert holdframe.read(b"x.json").original.points.shape == pts.shape


@pytest.mark.parametrize("path", [None, 3.5, ["a.json"], object(), ""])
def test_write_to_something_that_is_not_a_file_name_writes_nothing(tmp_path, monkeypatch, path):
    monkeypatch.chdir(tmp_path)
    t, pts = sketch()
    with pytest.raises(HoldframeError, match="path"):
        holdframe.write(path, t, pts)
    assert os.listdir(tmp_path) == []  # before: a file named "None", "3.5", "['a.json']"


def test_read_refuses_a_file_descriptor_and_leaves_it_open():
    fd = os.open(WAVE, os.O_RDONLY)
    try:
        with pytest.raises(HoldframeError, match="file descriptor"):
            holdframe.read(fd)
        os.fstat(fd)  # still the caller's: raises OSError if it was closed
        assert os.read(fd, 1) == b"{"  # and not read from either
    finally:
        os.close(fd)


# -- arrays -------------------------------------------------------------------------------------


def test_complex_input_is_refused_not_cut_to_its_real_part():
    t, pts = sketch()
    z = pts[:, 0] + 1j * pts[:, 1]
    with pytest.raises(HoldframeError, match=r"points: must be real numbers.*z\.real"):
        holdframe.retime(t, z)
    with pytest.raises(HoldframeError, match="t: must be real numbers"):
        holdframe.retime(t + 0j, pts)


@pytest.mark.parametrize(
    ("unit", "per_step"), [("s", 1), ("ms", 20), ("us", 20_000), ("ns", 20_000_000)]
)
def test_datetime64_times_are_seconds_after_the_first(unit, per_step):
    _, pts = sketch()
    steps = np.arange(len(pts))
    stamps = np.datetime64("2024-05-01T12:00:00", unit) + (steps * per_step).astype(f"m8[{unit}]")
    seconds = steps * per_step / {"s": 1, "ms": 1e3, "us": 1e6, "ns": 1e9}[unit]
    out = holdframe.retime(stamps, pts)  # before: milliseconds read as seconds
    np.testing.assert_allclose(out.t, seconds, rtol=1e-12, atol=0)
    delta = holdframe.retime(stamps - stamps[0], pts)  # timedelta64: by its unit
    np.testing.assert_allclose(delta.t, seconds, rtol=1e-12, atol=0)


def test_not_a_time_is_refused_by_index():
    stamps = np.array(["2024-01-01", "NaT", "2024-01-03"], dtype="datetime64[ms]")
    with pytest.raises(HoldframeError, match=r"t\[1\]: is NaT"):
        holdframe.retime(stamps, [[0.0], [1.0], [2.0]])


def test_masked_samples_are_refused_by_index_and_an_unmasked_array_is_its_data():
    t, pts = sketch()
    mask = np.zeros(pts.shape, bool)
    mask[7, 1] = True
    with pytest.raises(HoldframeError, match=r"points\[7\]\[1\]: is masked"):
        holdframe.retime(t, np.ma.masked_array(pts, mask))
    with pytest.raises(HoldframeError, match=r"t\[3\]: is masked"):
        holdframe.retime(np.ma.masked_array(t, np.arange(len(t)) == 3), pts)
    plain = holdframe.retime(t, pts)
    unmasked = holdframe.retime(np.ma.masked_array(t), np.ma.masked_array(pts, ~mask & False))
    np.testing.assert_array_equal(unmasked.source_t, plain.source_t)


@pytest.mark.parametrize(
    ("points", "fragment"),
    [
        (np.array([["1", "2"]] * 3), "text"),
        (np.ones((3, 2), bool), "booleans"),
        ([[0, 1], [1, 10**400], [2, 3]], "beyond the range"),
        ([[0, 1], [1, None], [2, 3]], "NoneType"),
        ([[0, 1], [1], [2, 3]], "one length"),
    ],
)
def test_points_that_are_not_numbers_are_refused(points, fragment):
    with pytest.raises(HoldframeError, match=fragment):
        holdframe.retime([0.0, 1.0, 2.0], points)


def test_exact_numbers_of_any_kind_are_taken_as_numbers():
    t, pts = sketch()
    out = holdframe.retime(t, pts, sigma_s=Fraction(1, 5), fps=np.int64(24), passes=np.int32(1))
    same = holdframe.retime(t, pts, sigma_s=0.2, fps=24.0, passes=1)
    np.testing.assert_array_equal(out.t, same.t)
    np.testing.assert_array_equal(out.source_t, same.source_t)
    # a whole float, as `--passes 2.0` and a file's settings take it (the API refused it)
    two = holdframe.retime(t, pts, passes=2.0)
    np.testing.assert_array_equal(two.source_t, holdframe.retime(t, pts, passes=2).source_t)


@pytest.mark.parametrize("sigma_v", [np.full(5, 5.0), np.array([])])
def test_an_array_for_sigma_v_is_named_not_a_numpy_error(sigma_v):
    """``sigma_v=np.full(121, 5.0)`` raised numpy's "truth value of an array is ambiguous"."""
    t, pts = sketch()
    with pytest.raises(HoldframeError, match="sigma_v: must be a number"):
        holdframe.retime(t, pts, sigma_v=sigma_v)


# -- the calls the issue found raising TypeError, AttributeError or ValueError --------------------


@pytest.mark.parametrize(
    ("call", "fragment"),
    [
        (lambda t, p: holdframe.write("x.json", t, p, format=5), "format"),
        (lambda t, p: holdframe.read(WAVE, format=5), "format"),
        (lambda t, p: holdframe.retime(t, p, fps="24"), "fps"),
        (lambda t, p: holdframe.write("x.csv", t, p, fps="24"), "fps"),
        (lambda t, p: holdframe.frame_times(0, 1, "24"), "fps"),
        (lambda t, p: holdframe.retime(t, p, bogus=1), "bogus"),
        (lambda t, p: holdframe.write("x.json", t, p, bogus=1), "bogus"),
        (lambda t, p: holdframe.run("cartoon", t, p, bogus=1), "bogus"),
        (lambda t, p: holdframe.read(WAVE, bogus=1), "bogus"),
        (lambda t, p: holdframe.methods(1), "methods"),
        (lambda t, p: holdframe.run(["cartoon"], t, p), "name"),
        (lambda t, p: holdframe.run("keyframe-ease", t, p, curve=np.array([1, 2])), "curve"),
        (lambda t, p: holdframe.retime(t, p, ease=10**400), "ease"),
        (lambda t, p: holdframe.retime(t, p, passes=2.5), "passes: must be a whole number"),
        (lambda t, p: holdframe.retime(t), "points"),
        (lambda t, p: holdframe.write("x.json", t, p, "json"), "holdframe.write"),
        (lambda t, p: holdframe.write(), "holdframe.write"),
        (lambda t, p: holdframe.batch([WAVE], "out", "json"), "holdframe.batch"),
        (lambda t, p: holdframe.batch([WAVE], "out", foo=1), "holdframe.batch"),
        (lambda t, p: holdframe.batch(5, "out"), "inputs"),
        (lambda t, p: holdframe.batch([None], "out"), r"inputs\[0\]"),
        (lambda t, p: holdframe.batch([WAVE], None), "outdir"),
        (lambda t, p: holdframe.batch([WAVE], 7), "outdir"),
        (lambda t, p: holdframe.batch([WAVE], "out", summary=5), "summary"),
        (lambda t, p: holdframe.batch([WAVE], "out", force="no"), "force"),
        (lambda t, p: holdframe.batch([WAVE], "out", ends="sideways"), "ends"),
        (lambda t, p: holdframe.batch([WAVE], "out", accent=-1), "accent"),
    ],
)
def test_odd_calls_raise_holdframe_error_naming_the_argument(tmp_path, monkeypatch, call, fragment):
    monkeypatch.chdir(tmp_path)
    t, pts = sketch()
    with pytest.raises(HoldframeError, match=fragment) as caught:
        call(t, pts)
    assert "\n" not in str(caught.value)
    assert os.listdir(tmp_path) == []


# -- captures as arrays (issue 21) ------------------------------------------------------------


@pytest.fixture(scope="module")
def walk():
    return holdframe.read(WALK)


def test_a_bvh_reads_as_a_capture_of_arrays(walk):
    assert isinstance(walk, holdframe.Capture)
    frames = len(walk.frames)
    np.testing.assert_array_equal(walk.t, np.arange(frames) * walk.frame_time)
    joints = walk.joint_positions()
    assert joints.shape == (frames, len(walk.joint_names), 3)
    assert walk.joint_names[0] == walk.joints[0].name
    # the root's world position is its offset plus its position channels
    root = walk.joints[0]
    cols = [root.first_channel + root.channels.index(c) for c in ("Xposition", "Yposition")]
    np.testing.assert_allclose(joints[:, 0, :2], walk.frames[:, cols] + root.offset[:2])
    # a pose vector: the other joints relative to the root, then the root
    relative = (joints[:, 1:] - joints[:, :1]).reshape(frames, -1)
    np.testing.assert_allclose(walk.poses, np.c_[relative, joints[:, 0]])


def test_retime_takes_a_capture_and_gives_its_retimed_frames(walk, tmp_path):
    out = holdframe.retime(walk, sigma_s=0.2, fps=30)
    same = holdframe.retime(walk.t, walk.poses, sigma_s=0.2, fps=30)
    np.testing.assert_array_equal(out.source_t, same.source_t)
    assert isinstance(out.capture, holdframe.Capture)
    assert out.capture.frame_time == pytest.approx(1 / 30)
    assert len(out.capture.frames) == len(out.t)
    # the retimed capture's poses are the retimed pose vectors
    # its poses are the retimed pose vectors (up to interpolating Euler angles between frames)
    scale = np.ptp(out.points, axis=0).max()
    np.testing.assert_allclose(out.capture.poses, out.points, rtol=0, atol=0.02 * scale)
    assert holdframe.write(tmp_path / "walk.bvh", walk, sigma_s=0.2, fps=30) == "bvh"
    back = holdframe.read(tmp_path / "walk.bvh")
    np.testing.assert_allclose(back.frames, out.capture.frames, atol=1e-9)
    with pytest.raises(HoldframeError, match="points"):
        holdframe.retime(walk, walk.poses)
