"""Scenes of tracks without Qt: the model, the one pipeline, the version-2 file and its upgrade
from version 1, and the command line retiming every track as it would be alone."""

import json
from dataclasses import replace

import jsonschema
import numpy as np
import pytest

from holdframe.cli import main
from holdframe.core.errors import HoldframeError
from holdframe.core.timed_path import load_timed_path, only_track, timed_path_from_json
from holdframe.core.timing import TimingEdits
from holdframe.motion import Motion
from holdframe.resources import asset
from holdframe.scene.file import UPGRADES, read_scene, scene_from_json, scene_json
from holdframe.scene.model import Scene, Track
from holdframe.scene.pipeline import evaluate
from holdframe.sources.bvh import load_bvh
from tests.test_reliability import assert_one_line_error, cli

SCHEMA = json.loads(asset("timed-path.schema.json").read_text())
STROKE = asset("examples/stroke.json")
WAVE = asset("examples/wave.json")
HOP = asset("examples/mocap/cmu_131_03_start_hop_stop.bvh")


def three_track_scene() -> Scene:
    """A stroke with a hold weight, a keyframe track offset by 0.5 s with the ease off, and a
    capture starting 1.25 s later, hidden and locked."""
    stroke = load_timed_path(STROKE).original
    keys = Motion.from_keys(np.array([[100.0, 300.0], [300.0, 100.0], [500.0, 300.0]]), 0.5)
    ball = Track(
        name="ball", motion=Motion(stroke, "sketch"), timing=TimingEdits(inserted=((0.8, 6),))
    )
    shadow = Track(name="shadow", motion=keys, offset=0.5).with_settings(
        "animation-bilateral", ease=0.0, sigma_s=0.2
    )
    walker = Track(
        name="walker",
        motion=Motion.from_bvh(load_bvh(HOP)),
        offset=1.25,
        visible=False,
        locked=True,
    )
    return Scene((ball, shadow, walker), chart_fps=30.0)


def test_track_scene_round_trips_through_the_version_2_file(tmp_path):
    scene = three_track_scene()
    results = {t.id: evaluate(t, scene.chart_fps).result for t in scene.tracks}
    data = scene_json(scene, results)
    jsonschema.validate(data, SCHEMA)
    assert data["version"] == 2 and [t["name"] for t in data["tracks"]] == [
        "ball",
        "shadow",
        "walker",
    ]
    again = scene_from_json(json.loads(json.dumps(data))).scene
    assert again.chart_fps == 30.0
    for a, b in zip(scene.tracks, again.tracks, strict=True):
        assert (a.name, a.offset, a.visible, a.locked, a.solo) == (
            b.name,
            b.offset,
            b.visible,
            b.locked,
            b.solo,
        )
        assert a.kind == b.kind and a.method == b.method and a.settings == b.settings
        assert a.timing == b.timing
        np.testing.assert_array_equal(a.motion.trajectory.t, b.motion.trajectory.t)
        np.testing.assert_allclose(a.motion.trajectory.points, b.motion.trajectory.points)
    # each track's result, recomputed from the file, is the one written
    for track, written in zip(again.tracks, data["tracks"], strict=True):
        src = evaluate(track, again.chart_fps).result.source_t
        np.testing.assert_allclose(written["retimed"]["source_t"], src, atol=1e-9)


def test_track_of_a_version_1_file_is_its_only_track_through_one_upgrade():
    data = json.loads(STROKE.read_text())
    assert data["version"] == 1 and 1 in UPGRADES
    upgraded = UPGRADES[1](data, str(STROKE))
    assert upgraded["version"] == 2 and len(upgraded["tracks"]) == 1
    read = read_scene(STROKE)
    assert read.version == 1 and len(read.scene.tracks) == 1
    track = read.scene.tracks[0]
    assert track.name == "stroke" and track.offset == 0.0 and track.visible
    doc = timed_path_from_json(data)
    np.testing.assert_array_equal(track.motion.trajectory.points, doc.original.points)
    data["filter"] = {"sigma_s": 0.3, "ease": 0.1}  # a file's filter settings become the track's
    track = scene_from_json(data).scene.tracks[0]
    assert (track.filter_params().sigma_s, track.filter_params().ease) == (0.3, 0.1)


def test_track_errors_name_the_track_and_field():
    scene = three_track_scene()
    data = scene_json(scene)
    data["tracks"][1]["original"]["t"][2] = data["tracks"][1]["original"]["t"][1]
    with pytest.raises(
        HoldframeError, match=r"^tracks\[1\]\.original\.t\[2\]: times must strictly"
    ):
        scene_from_json(data)
    data = scene_json(scene)
    data["tracks"][2]["offset"] = "soon"
    with pytest.raises(HoldframeError, match=r"^tracks\[2\]\.offset: must be a number"):
        scene_from_json(data)
    data = scene_json(scene)
    data["tracks"][1]["colour"] = "#12345g"
    with pytest.raises(HoldframeError, match=r'^tracks\[1\]\.colour: must be a colour "#rrggbb"'):
        scene_from_json(data)
    data = scene_json(scene)
    data["tracks"][0]["name"] = ""
    with pytest.raises(HoldframeError, match=r"^tracks\[0\]\.name: must not be empty"):
        scene_from_json(data)
    # a version-1 file's errors name its own fields, as before scenes
    v1 = json.loads(STROKE.read_text())
    v1["filter"] = {"sigma_s": -1}
    with pytest.raises(HoldframeError, match=r"^filter\.sigma_s"):
        scene_from_json(v1)


@pytest.mark.parametrize("command", ["retime", "holds"])
@pytest.mark.parametrize(
    ("timing", "message"),
    [
        ({"weights": [[0.25, 2.0]]}, r"timing\.weights\[0\]: 0\.25 s names no hold"),
        ({"pins": [[0.5, 99.0]]}, r"timing\.pins\[0\]: original time 99 s is outside"),
    ],
    ids=["weight naming nothing", "pin outside"],
)
def test_track_timing_edits_naming_nothing_are_refused_by_retime_and_holds(
    tmp_path, command, timing, message
):
    import re

    scene = three_track_scene()
    data = scene_json(scene)
    data["tracks"][1]["timing"] = timing  # the keyframe track's (its first key is at 0 s)
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(data))
    status, err = cli(command, path, "-o", tmp_path / "out.json")
    assert_one_line_error(status, err)
    # the error names the track as the file does, then the entry
    assert re.match(r"holdframe: error: tracks\[1\]\." + message, err), err
    assert not (tmp_path / "out.json").exists()
    # a one-motion file names the entry alone, as the file spells it
    one = json.loads(STROKE.read_text())
    one["timing"] = timing
    path.write_text(json.dumps(one))
    status, err = cli(command, path, "-o", tmp_path / "out.json")
    assert_one_line_error(status, err)
    assert re.match(r"holdframe: error: " + message, err), err


@pytest.mark.parametrize("command", ["retime", "holds", "compare"])
def test_track_named_as_another_reads_numbered_and_picks_by_it(tmp_path, command):
    scene = three_track_scene()
    data = scene_json(scene)
    data["tracks"][2]["name"] = "ball"  # as the first
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(data))
    # the second is read as "ball 2" (each name picks one track), and the command says so
    status, err = cli(command, path, "-o", tmp_path / "out.json", "--track", "ball 2")
    assert status == 0, err
    note = "holdframe: note: scene.json: tracks share a name: tracks[2] 'ball' reads as 'ball 2'"
    assert err == note + "\n"
    assert "ball 2" in (tmp_path / "out.json").read_text()  # what it wrote names its pick
    # a name only one has still picks it
    assert cli(command, path, "-o", tmp_path / "out.json", "--track", "shadow")[0] == 0


def test_track_each_retimed_by_the_cli_exactly_as_alone(tmp_path):
    scene = three_track_scene()
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(scene_json(scene)))
    out = tmp_path / "out.json"
    assert main(["retime", str(path), "-o", str(out), "--sigma-s", "0.25"]) == 0
    written = json.loads(out.read_text())
    jsonschema.validate(written, SCHEMA)
    assert written["version"] == 2 and len(written["tracks"]) == 3
    for i, track in enumerate(scene.tracks):
        alone = tmp_path / f"alone{i}.json"
        alone.write_text(json.dumps(scene_json(Scene((track,), scene.chart_fps), version=1)))
        single = tmp_path / f"single{i}.json"
        assert main(["retime", str(alone), "-o", str(single), "--sigma-s", "0.25"]) == 0
        one = json.loads(single.read_text())
        assert one["version"] == 1  # a one-motion file stays a one-motion file
        np.testing.assert_array_equal(
            written["tracks"][i]["retimed"]["source_t"], one["retimed"]["source_t"]
        )
        assert written["tracks"][i]["offset"] == track.offset


def test_track_column_in_the_csv_of_a_scene_and_a_clear_error_for_mixed_layouts(tmp_path):
    import csv

    scene = three_track_scene()  # the capture is hidden: two planar tracks are shown
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(scene_json(scene)))
    out = tmp_path / "out.csv"
    assert main(["retime", str(path), "-o", str(out)]) == 0
    rows = list(csv.reader(out.read_text().splitlines()))
    assert rows[0][:3] == ["track", "frame", "t_s"]
    names = [row[0] for row in rows[1:]]
    assert names[0] == "ball" and set(names) == {"ball", "shadow"}
    assert names.count("ball") == names.count("shadow")  # one row per scene frame each
    # every track shown, the capture too: its pose vector does not fit the planar columns
    shown = scene.with_track(replace(scene.tracks[2], visible=True))
    path.write_text(json.dumps(scene_json(shown)))
    out.unlink()
    status, err = cli("retime", path, "-o", out)
    # (the line named every one of the capture's 114 columns)
    assert_one_line_error(status, err, "'walker' has 114 pose columns (p0_bvh … p113_bvh)")
    assert "'ball' has x_px, y_px" in err and len(err) < 200, err
    assert not out.exists()
    # one track of it, by name
    assert main(["retime", str(path), "-o", str(out), "--track", "walker"]) == 0
    assert list(csv.reader(out.read_text().splitlines()))[1][0] == "walker"


@pytest.mark.parametrize("suffix", [".svg", ".lottie.json", ".css", ".gif"])
def test_track_a_2d_export_of_a_scene_with_a_capture_names_the_capture(tmp_path, suffix):
    """It said "this one has 114 coordinates", of a scene whose other tracks are 2-D."""
    scene = three_track_scene()
    shown = scene.with_track(replace(scene.tracks[2], visible=True))
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(scene_json(shown)))
    out = tmp_path / f"out{suffix}"
    status, err = cli("retime", path, "-o", out)
    assert_one_line_error(status, err, "track 'walker' has 114 coordinates per pose")
    assert not out.exists()


def test_track_shown_respects_visibility_and_solo():
    scene = three_track_scene()
    ball, shadow, walker = scene.tracks
    assert scene.shown() == (ball, shadow)
    solo = scene.with_track(replace(shadow, solo=True))
    assert [t.name for t in solo.shown()] == ["shadow"]
    assert scene.unique_name("ball") == "ball 2" and scene.unique_name("prop") == "prop"
    moved = scene.moving(walker.id, 0)
    assert [t.name for t in moved.tracks] == ["walker", "ball", "shadow"]


def test_track_colour_is_kept_by_both_file_versions_and_checked_by_the_schema(tmp_path):
    scene = three_track_scene()
    coloured = scene.with_track(replace(scene.tracks[1], colour="#ABCDEF"))
    data = json.loads(json.dumps(scene_json(coloured)))
    assert data["tracks"][1]["colour"] == "#abcdef"
    assert "colour" not in data["tracks"][0]  # (none of its own: the editor's palette gives one)
    jsonschema.validate(data, SCHEMA)
    back = scene_from_json(data).scene
    assert [t.colour for t in back.tracks] == [None, "#abcdef", None]
    bad = json.loads(json.dumps(data))
    bad["tracks"][1]["colour"] = "teal"
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(bad, SCHEMA)
    one = Scene((replace(scene.tracks[0], colour="#102030"),))
    v1 = json.loads(json.dumps(scene_json(one, version=1)))
    assert v1["colour"] == "#102030"
    assert scene_from_json(v1).scene.tracks[0].colour == "#102030"
    # the command line keeps it, and refuses a bad one in one line
    path, out = tmp_path / "scene.json", tmp_path / "out.json"
    path.write_text(json.dumps(data))
    assert main(["retime", str(path), "-o", str(out)]) == 0
    assert json.loads(out.read_text())["tracks"][1]["colour"] == "#abcdef"
    path.write_text(json.dumps(bad))
    assert_one_line_error(*cli("retime", str(path), "-o", str(tmp_path / "x.json")), "colour")


def test_track_validators_are_one_per_value():
    stroke = load_timed_path(STROKE).original
    for bad, message in (
        (dict(name=" "), "name: must not be empty"),
        (dict(name="a\nb"), "one line"),
        (dict(offset=float("nan")), "offset"),
        (dict(visible="yes"), "visible: must be true or false"),
        (dict(colour="red"), 'colour: must be a colour "#rrggbb"'),
        (dict(colour="#12345"), "colour: must be"),
        (dict(method="magic"), "unknown method"),
        (dict(method=["a"]), "must be a method name"),
        (dict(method={}), "must be a method name"),
    ):
        with pytest.raises(HoldframeError, match=message):
            Track(**{"name": "t", "motion": Motion(stroke), **bad})
    with pytest.raises(HoldframeError, match="chart_fps"):
        Scene(chart_fps=0.0)


# -- what opening and saving keeps (issue 23) ----------------------------------------------------


def _round_trip(data: dict) -> dict:
    """Open a file's object as a scene and write it again (what the editor saves)."""
    scene = scene_from_json(data).scene
    return only_track(scene_json(scene))


def test_track_keeps_its_space_unit_and_pose_layout_through_a_save():
    data = json.loads(WAVE.read_text())
    data["units"] = {"time": "s", "space": "cm"}
    assert _round_trip(data)["units"] == {"time": "s", "space": "cm"}
    hop = Scene((Track(name="hop", motion=Motion.from_bvh(load_bvh(HOP))),))
    capture = _round_trip(json.loads(json.dumps(scene_json(hop, version=1))))
    assert capture["units"] == {"time": "s", "space": "bvh", "pose": "bvh-joints"}


def test_track_keeps_another_kinds_key_it_does_not_use():
    data = json.loads(STROKE.read_text())
    data["keyframes"] = {"keys": [[0, 0], [100, 50]], "spacing": 0.5}
    data["rigid_body"] = {"scene": "bounce", "angle_scale": 30.0}
    saved = _round_trip(data)
    assert saved["rigid_body"] == data["rigid_body"]  # kept as it was, not dropped
    assert saved["keyframes"]["keys"] == [[0.0, 0.0], [100.0, 50.0]]


@pytest.mark.parametrize(
    ("scale", "ok"), [(0.0, True), (1000.0, True), (5000.0, False), (-1, False)]
)
def test_track_angle_scale_is_checked_alike_by_the_cli_and_the_editor(tmp_path, scale, ok):
    from holdframe.ui.document import Document  # the editor's model (no window needed)

    src = tmp_path / "tumble.json"
    assert main(["simulate", "tumble", "--no-retime", "-o", str(src)]) == 0
    data = json.loads(src.read_text())
    data["rigid_body"]["angle_scale"] = scale
    src.write_text(json.dumps(data))
    status, err = cli("retime", src, "-o", tmp_path / "t.svg")
    opened = True
    try:
        Document().load(src)
    except HoldframeError:
        opened = False
    assert (status == 0) == ok == opened, err


def test_track_names_a_file_shares_are_numbered_when_read(tmp_path):
    """A file whose tracks share a name (written by hand, or before renames were numbered)
    gave a CSV whose track column could not tell them apart; they read as "ball", "ball 2"."""
    import csv

    scene = three_track_scene()
    _ball, shadow, _walker = scene.tracks
    data = scene_json(scene.with_track(replace(shadow, name="ball")))
    path = tmp_path / "twins.json"
    path.write_text(json.dumps(data))
    read = read_scene(path).scene
    assert [t.name for t in read.tracks] == ["ball", "ball 2", "walker"]
    out = tmp_path / "twins.csv"
    assert main(["retime", str(path), "-o", str(out)]) == 0
    names = {row[0] for row in list(csv.reader(out.read_text().splitlines()))[1:]}
    assert names == {"ball", "ball 2"}
    assert main(["retime", str(path), "-o", str(tmp_path / "b2.csv"), "--track", "ball 2"]) == 0
    # a track the file itself names "ball 2" keeps that name: the second "ball" takes the next
    walker = read_scene(path).scene.tracks[2]
    data["tracks"][2]["name"] = "ball 2"
    path.write_text(json.dumps(data))
    names = [t.name for t in read_scene(path).scene.tracks]
    assert names == ["ball", "ball 3", "ball 2"], names
    assert read_scene(path).scene.named("ball 2").motion.kind == walker.motion.kind


@pytest.mark.parametrize("command", ["retime", "holds", "compare"])
def test_track_option_given_twice_is_refused(tmp_path, command):
    """The second --track silently replaced the first: one track was written, exit 0."""
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(scene_json(three_track_scene())))
    out = tmp_path / "out.json"
    status, err = cli(command, path, "-o", out, "--track", "ball", "--track", "shadow")
    assert_one_line_error(status, err, "--track: given twice")
    assert not out.exists()


def test_track_scene_api_writes_what_the_command_writes(tmp_path):
    """A script could retime a track's arrays but not a scene: `write_scene` writes what
    `holdframe retime SCENE -o OUT` writes, byte for byte, and `retime_scene` gives each
    track's result as it is alone."""
    import holdframe
    from holdframe.cli import main

    scene = three_track_scene()
    source = tmp_path / "scene.json"
    results = {t.id: evaluate(t, scene.chart_fps).result for t in scene.tracks}
    source.write_text(json.dumps(scene_json(scene, results)))
    for name in ("out.json", "out.svg", "out.csv"):
        by_command, by_script = tmp_path / f"cli-{name}", tmp_path / f"api-{name}"
        args = ["--track", "ball"] if name == "out.csv" else []
        assert main(["retime", str(source), "-o", str(by_command), "--fps", "24", *args]) == 0
        track = "ball" if args else None
        written = holdframe.write_scene(by_script, source, fps=24, track=track)
        assert written == name.split(".")[1]
        assert by_script.read_bytes() == by_command.read_bytes(), name
    # a Scene read and changed in the script: only the track changed retimes otherwise
    read = holdframe.read_scene(source)
    ball, shadow, walker = read.tracks
    slower = replace(
        read, tracks=(ball.with_settings("animation-bilateral", sigma_s=0.6), shadow, walker)
    )
    before, after = holdframe.retime_scene(read, fps=24), holdframe.retime_scene(slower, fps=24)
    assert list(after) == ["ball", "shadow", "walker"]
    assert not np.allclose(before["ball"].source_t, after["ball"].source_t)
    np.testing.assert_array_equal(before["shadow"].source_t, after["shadow"].source_t)
    # each as it is alone: the shadow's keys retimed by `retime` on its arrays
    alone = holdframe.retime(
        shadow.motion.trajectory.t, shadow.motion.trajectory.points, fps=24, ease=0.0, sigma_s=0.2
    )
    np.testing.assert_allclose(after["shadow"].source_t, alone.source_t, atol=1e-12)
    assert after["walker"].capture is not None  # the capture, played through its retiming
    # a BVH holds the capture track only: the script is told which it left out, as the
    # command's stderr tells (it dropped them silently)
    with pytest.warns(UserWarning, match="holds the capture track only; left out: ball, shadow"):
        holdframe.write_scene(
            tmp_path / "walker.bvh",
            replace(read, tracks=(ball, shadow, replace(walker, visible=True))),
        )
    # never over the scene it reads, in one line
    with pytest.raises(holdframe.HoldframeError, match="is the scene file; writing there"):
        holdframe.write_scene(source, source)
    with pytest.raises(holdframe.HoldframeError, match="no track named 'cat'"):
        holdframe.write_scene(tmp_path / "x.svg", read, track="cat")
    assert not (tmp_path / "x.svg").exists()
    # two tracks of one name: numbered as a file's are read (the first's result was lost)
    twins = replace(
        read, tracks=(ball, ball.copy().with_settings("animation-bilateral", sigma_s=0.6))
    )
    assert list(holdframe.retime_scene(twins)) == ["ball", "ball 2"]
    # what a file could not hold is refused in one line, before anything is written
    for bad, says in (
        (lambda: Scene(), "scene: has no track"),
        (lambda: replace(read, tracks=(ball, "walker")), r"tracks\[1\]: must be a Track"),
        (lambda: replace(read, tracks=(replace(ball, settings=None),)), "settings: must be"),
        (lambda: replace(read, tracks=(replace(ball, units={"space": 5}),)), "units: must be"),
    ):
        with pytest.raises(holdframe.HoldframeError, match=says):
            holdframe.write_scene(tmp_path / "bad.json", bad())
    assert not (tmp_path / "bad.json").exists()


def test_a_pin_that_runs_time_backwards_names_both_pins_with_their_track(tmp_path):
    """The message named tracks[0].timing.pins[1] but the other pin as timing.pins[0]."""
    scene = three_track_scene()
    ball = scene.tracks[0]
    pins = ((0.6, 1.0), (1.2, 0.5))  # (the later frame shows an earlier pose)
    scene = scene.with_track(replace(ball, timing=replace(ball.timing, pins=pins)))
    path = tmp_path / "backwards.json"
    path.write_text(json.dumps(scene_json(scene)))
    code, err = cli("retime", str(path), "-o", str(tmp_path / "out.json"))
    assert_one_line_error(code, err)
    assert "tracks[0].timing.pins[1]" in err and "than tracks[0].timing.pins[0] shows" in err
