"""`holdframe perform`, `holdframe.perform` and the takes in the file (issue 19).

A path is drawn as a hand draws (irregular timestamps, jitter, a pause); the take is dragged
roughly along it, 2–3 px off, with its own speeds and a pause of its own. The command line runs
in-process for the many error cases, and once through the installed command.
"""

import json

import jsonschema
import numpy as np
import pytest

import holdframe
from holdframe.cli import main
from holdframe.core.errors import HoldframeError
from holdframe.core.path_edit import arc_lengths, closest_on_path, point_at
from holdframe.core.timed_path import timed_path_json, write_json_atomic
from holdframe.core.trajectory import Trajectory
from holdframe.resources import asset
from tests.same_bytes import assert_same_bytes
from tests.test_cli import run

SCHEMA = json.loads(asset("timed-path.schema.json").read_text())


def drawn(seed: int = 0) -> Trajectory:
    rng = np.random.default_rng(seed)
    n = 240
    t = np.cumsum(rng.uniform(0.006, 0.014, n))
    u = np.linspace(0, 1, n)
    xy = np.c_[120 + 600 * u, 320 + 110 * np.sin(2.5 * np.pi * u)] + rng.normal(0, 0.8, (n, 2))
    xy[150:156] = xy[150]  # the drawing's own pause
    return Trajectory(t - t[0], xy)


def rough_take(path: Trajectory, seed: int = 1):
    """A take 2–3 px off the path: slow, then fast, resting from 1.0 s to 1.6 s."""
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.uniform(0.008, 0.012, 300))
    t -= t[0]
    s_of = arc_lengths(path.points)
    length = s_of[-1]
    progress = np.interp(t, [0.0, 1.0, 1.6, t[-1]], [0.0, 0.3 * length, 0.3 * length, length])
    angle = rng.uniform(0, 2 * np.pi, len(t))
    pts = (
        point_at(path.points, s_of, progress)
        + rng.uniform(2, 3, (len(t), 1)) * np.c_[np.cos(angle), np.sin(angle)]
    )
    rest = (t >= 1.0) & (t <= 1.6)
    pts[rest] = pts[np.flatnonzero(rest)[0]]
    return Trajectory(t, pts), progress


@pytest.fixture
def files(tmp_path):
    path = drawn()
    take, progress = rough_take(path)
    write_json_atomic(tmp_path / "path.json", timed_path_json(path))
    write_json_atomic(tmp_path / "take.json", timed_path_json(take))
    return tmp_path, path, take, progress


def holdframe_cli(*args) -> int:
    return main([str(a) for a in args])


def test_perform_cli_times_a_drawn_path_by_a_rough_take(files):
    tmp, path, take, progress = files
    out = tmp / "performed.json"
    assert (
        holdframe_cli("perform", tmp / "path.json", "--timing", tmp / "take.json", "-o", out) == 0
    )
    data = json.loads(out.read_text())
    jsonschema.validate(data, SCHEMA)
    assert data["version"] == 1  # a one-motion input gives a one-motion file
    t = np.array(data["original"]["t"])
    pts = np.array(data["original"]["points"])
    # on the drawn path, as long as the take, following its progress, holding its pause
    assert max(closest_on_path(path.points, p)[1] for p in pts) <= 1e-6
    assert t[-1] - t[0] == pytest.approx(take.duration, abs=1e-9)
    at = np.array([closest_on_path(path.points, p)[0] for p in pts])
    known = np.interp(t, take.t, progress)
    assert np.median(np.abs(at - known)) <= 0.02 * arc_lengths(path.points)[-1]
    resting = (t >= 1.0 + 0.02) & (t <= 1.6 - 0.02)
    assert np.ptp(pts[resting], axis=0).max() == 0
    # the retake: the drawn motion kept as the first take, the performance the active one
    assert [k["how"] for k in data["takes"]] == ["record", "perform"]
    assert data["active_take"] == 1
    assert np.array_equal(data["takes"][0]["original"]["t"], path.t)
    assert data["takes"][1]["speed"] == 1.0 and data["takes"][1]["when"]
    # and its result, retimed by the filter, stays on the path too
    retimed = np.array(data["retimed"]["points"])
    assert max(closest_on_path(path.points, p)[1] for p in retimed[::5]) <= 1e-6


@pytest.mark.parametrize("speed", [0.25, 4.0])
def test_perform_cli_capture_speed_scales_the_take(files, speed):
    tmp, _path, take, _progress = files
    out = tmp / "fast.json"
    assert (
        holdframe_cli(
            "perform", tmp / "path.json", "--timing", tmp / "take.json", "-o", out,
            "--speed", speed,
        )
        == 0
    )  # fmt: skip
    data = json.loads(out.read_text())
    assert data["original"]["t"][-1] == pytest.approx(take.duration * speed)
    assert data["takes"][-1]["speed"] == speed


def test_perform_cli_writes_another_format_and_fixed_frames(files):
    tmp, _path, take, _progress = files
    out = tmp / "performed.csv"
    args = ("perform", tmp / "path.json", "--timing", tmp / "take.json", "-o", out)
    assert holdframe_cli(*args, "--fps", 24) == 0
    rows = out.read_text().strip().splitlines()
    assert len(rows) - 1 == int(np.ceil(take.duration * 24 - 1e-9)) + 1


def test_perform_cli_one_track_of_a_scene_by_name(files):
    tmp, _path, _take, _progress = files
    scene = tmp / "scene.json"
    assert (
        holdframe_cli("perform", tmp / "path.json", "--timing", tmp / "take.json", "-o", scene) == 0
    )
    # a two-track scene: perform the second by name, the first stays as it was
    from holdframe.scene.file import read_scene, scene_json
    from holdframe.scene.model import Scene

    first = read_scene(scene).scene.tracks[0]
    two = Scene((first, first.copy("second")))
    (tmp / "two.json").write_text(json.dumps(scene_json(two, arrays=False)))
    out = tmp / "out.json"
    args = ("perform", tmp / "two.json", "--timing", tmp / "take.json", "-o", out)
    assert holdframe_cli(*args, "--track", "second") == 0
    data = json.loads(out.read_text())
    jsonschema.validate(data, SCHEMA)
    assert len(data["tracks"][0]["takes"]) == 2 and len(data["tracks"][1]["takes"]) == 3


def test_perform_cli_a_capture_by_its_root(tmp_path):
    from holdframe.motion import Motion
    from holdframe.sources.bvh import load_bvh, parse_bvh

    bvh_path = asset("examples/mocap/cmu_131_01_start_walk_stop.bvh")
    capture = Motion.from_bvh(load_bvh(bvh_path))
    d = capture.trajectory.dim
    root = capture.trajectory.points[:, [d - 3, d - 1]]
    s_of = arc_lengths(root)
    t = np.linspace(0, 2.0, 200)
    take = point_at(root, s_of, s_of[-1] * t / 2.0) + 0.5
    write_json_atomic(tmp_path / "take.json", timed_path_json(Trajectory(t, take)))
    out = tmp_path / "walk.bvh"
    assert holdframe_cli("perform", bvh_path, "--timing", tmp_path / "take.json", "-o", out) == 0
    performed = parse_bvh(out.read_text())
    assert performed.frame_time == pytest.approx(load_bvh(bvh_path).frame_time)
    assert performed.duration == pytest.approx(2.0, abs=performed.frame_time)


def bad_take(tmp, points):
    path = tmp / "bad-take.json"
    t = np.linspace(0, 1, len(points))
    write_json_atomic(path, timed_path_json(Trajectory(t, np.asarray(points, dtype=float))))
    return path


@pytest.mark.parametrize(
    ("make_args", "message"),
    [
        (lambda tmp: ("--timing", bad_take(tmp, [[0, 5000], [5, 5000], [9, 5000]])),
         "not drawn along the path"),
        (lambda tmp: ("--timing", bad_take(tmp, [[120, 320], [121, 321], [120, 320]])),
         "does not move along the path"),
        (lambda tmp: ("--timing", tmp / "take.json", "--speed", "3"), "speed: must be one of"),
        (lambda tmp: ("--timing", tmp / "take.json", "--speed", "fast"), "must be a number"),
        (lambda tmp: ("--timing", tmp / "take.json", "--emphasis", "9"), "between 0 and 3"),
        (lambda tmp: ("--timing", tmp / "take.json", "--track", "ghost"), "no track named"),
        (lambda tmp: ("--timing", tmp / "missing.json"), "missing.json"),
        (lambda tmp: ("--timing", asset("examples/mocap/cmu_131_01_start_walk_stop.bvh")),
         "must be a timed path"),
        (lambda tmp: (), "--timing"),
    ],
)  # fmt: skip
def test_perform_cli_refuses_bad_input_in_one_line_and_writes_nothing(
    files, capsys, make_args, message
):
    tmp, *_ = files
    out = tmp / "never.json"
    with pytest.raises(SystemExit) as exited:
        holdframe_cli("perform", tmp / "path.json", *make_args(tmp), "-o", out)
    assert exited.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith("holdframe: error: ") and err.count("\n") == 1
    assert message in err
    assert not out.exists()


def test_perform_cli_never_writes_over_its_take(files, capsys):
    tmp, *_ = files
    before = (tmp / "take.json").read_bytes()
    with pytest.raises(SystemExit):
        holdframe_cli(
            "perform", tmp / "path.json", "--timing", tmp / "take.json", "-o", tmp / "take.json"
        )
    assert "would replace the input" in capsys.readouterr().err
    assert_same_bytes(tmp / "take.json", before, "take.json")


def test_perform_through_the_installed_command(files):
    tmp, _path, take, _progress = files
    out = tmp / "installed.json"
    proc = run("perform", tmp / "path.json", "--timing", tmp / "take.json", "-o", out)
    assert proc.returncode == 0, proc.stderr
    data = json.loads(out.read_text())
    assert data["original"]["t"][-1] == pytest.approx(take.duration)
    proc = run("perform", tmp / "path.json", "--timing", tmp / "nope.json", "-o", out)
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1


def test_perform_api_on_arrays_and_a_capture(files):
    _tmp, path, take, _progress = files
    out = holdframe.perform(path.t, path.points, take_t=take.t, take_points=take.points)
    assert out.t[-1] == pytest.approx(take.duration)
    assert np.all(np.diff(out.source_t) >= 0)
    assert np.allclose(out.points, path.at(out.source_t))
    assert max(closest_on_path(path.points, p)[1] for p in out.points) <= 1e-6
    framed = holdframe.perform(
        path.t, path.points, take_t=take.t, take_points=take.points, fps=24, speed=0.5
    )
    assert np.allclose(np.diff(framed.t), 1 / 24) and framed.t[-1] >= take.duration * 0.5
    walk = holdframe.read(asset("examples/mocap/cmu_131_01_start_walk_stop.bvh"))
    d = walk.poses.shape[1]
    root = walk.poses[:, [d - 3, d - 1]]
    s_of = arc_lengths(root)
    tt = np.linspace(0, 3, 100)
    moved = holdframe.perform(
        walk, take_t=tt, take_points=point_at(root, s_of, s_of[-1] * tt / 3) + 0.4
    )
    assert isinstance(moved.capture, holdframe.Capture)
    assert moved.capture.frame_time == walk.frame_time
    # pen pressure, one value per take sample (as a column too): a pressed rest lasts longer
    pressed = np.where(np.abs(take.t - take.t[len(take.t) // 2]) < 0.2, 1.0, 0.2)
    for given in (pressed, pressed[:, None]):
        emphasised = holdframe.perform(
            path.t, path.points, take_t=take.t, take_points=take.points, pressure=given,
            emphasis=1.0,
        )  # fmt: skip
        assert np.all(np.diff(emphasised.source_t) >= 0)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"take_t": [0, 1], "take_points": [[0, 0]]},
        {"take_t": [0, 1], "take_points": [[0, 0], [1, 1]], "speed": "1"},
        {"take_t": [0, 1], "take_points": [[0, 0], [1, 1]], "wobble": 2},
        {"take_points": [[0, 0], [1, 1]]},
        {"take_t": [0, 1], "take_points": [[0, 0], [1, 1]], "pressure": [0.5]},
        {"take_t": [0, 1], "take_points": [[0, 0], [1, 1]], "pressure": [0.5, 7.0]},
        {"take_t": [0, 1], "take_points": [[0, 0], [1, 1]], "pressure": [[0.5, 1], [1, 1]]},
    ],
)
def test_perform_api_odd_arguments_are_one_line_errors(files, kwargs):
    _tmp, path, *_ = files
    with pytest.raises(HoldframeError) as caught:
        holdframe.perform(path.t, path.points, **kwargs)
    assert "\n" not in str(caught.value)


# -- takes in the file: the schema and the reader refuse the same wrong values ----------------


@pytest.fixture
def with_takes(files):
    tmp, *_ = files
    out = tmp / "performed.json"
    assert (
        holdframe_cli("perform", tmp / "path.json", "--timing", tmp / "take.json", "-o", out) == 0
    )
    return json.loads(out.read_text())


@pytest.mark.parametrize(
    ("where", "value"),
    [
        ("takes", {"0": {}}),
        ("takes.1", "perform"),
        ("takes.1.how", "draw"),
        ("takes.1.when", 20240101),
        ("takes.1.speed", 3),
        ("takes.1.speed", "1"),
        ("takes.1.original", {"t": [0, 1]}),
        ("takes.1.original.t", "0 1 2"),
        ("takes.1.units.time", "ms"),
        ("active_take", "1"),
        ("active_take", -1),
        ("active_take", 1.5),
    ],
)
def test_retake_schema_and_reader_refuse_a_wrong_value(with_takes, tmp_path, where, value):
    from holdframe.scene.file import scene_from_json
    from tests.test_schemas import set_at

    bad = set_at(with_takes, where, value)
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(bad, SCHEMA)
    with pytest.raises(HoldframeError) as caught:
        scene_from_json(bad)
    assert "\n" not in str(caught.value)


def test_retake_reader_refuses_an_active_take_beyond_the_takes(with_takes):
    from holdframe.scene.file import scene_from_json

    bad = dict(with_takes, active_take=5)
    with pytest.raises(HoldframeError, match="active_take"):
        scene_from_json(bad)


def test_perform_says_when_it_drops_the_tracks_timing_edits(tmp_path, capsys):
    """A track's hold weights and inserted holds vanished with no word (they name the old
    timing's poses, so they cannot carry over)."""
    import json

    from holdframe.cli import main
    from holdframe.resources import asset

    data = json.loads(asset("examples/stroke.json").read_text())
    data["timing"] = {"inserted": [[0.9, 6]]}
    path = tmp_path / "edited.json"
    path.write_text(json.dumps(data))
    take = tmp_path / "take.json"
    original = data["original"]
    json.dump(
        {"format": data["format"], "version": 1,
         "original": {"t": [2 * t for t in original["t"]], "points": original["points"]}},
        take.open("w"),
    )  # fmt: skip
    out = tmp_path / "out.json"
    capsys.readouterr()
    assert main(["perform", str(path), "--timing", str(take), "-o", str(out)]) == 0
    err = capsys.readouterr().err
    assert "timing edits were dropped" in err and len(err.splitlines()) == 1
