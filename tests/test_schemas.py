"""Every file Holdframe writes validates against its JSON Schema, and the schemas are not vacuous.

The timed-path schema (``assets/timed-path.schema.json``) describes the editor's extra keys as
well as the core ones; the comparison report has its own (``assets/comparison.schema.json``).
Files are written the way a user makes them: the ``holdframe`` command line (in-process) and the
editor's document model (`holdframe.ui.document.Document`, offscreen) saving real documents. A
wrong value in any extra key must fail the schema, and the program's own reader must refuse it
too, so the schema says what the code does.
"""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any

import jsonschema
import numpy as np
import pytest

from holdframe.cli import main
from holdframe.core.errors import HoldframeError
from holdframe.core.limits import (
    ANGLE_SCALE_MAX,
    MAX_COORDINATE,
    MAX_EASE,
    MAX_FPS,
    MAX_PASSES,
    MAX_STRENGTH,
    MIN_FPS,
    SIGMA_S_MAX,
    SIGMA_S_MIN,
    SIGMA_V_MAX,
    SIGMA_V_MIN,
)
from holdframe.core.methods import METHODS
from holdframe.resources import asset

TIMED = json.loads(asset("timed-path.schema.json").read_text())
COMPARISON = json.loads(asset("comparison.schema.json").read_text())
CAPTURE = asset("examples/mocap/cmu_131_01_start_walk_stop.bvh")
Validator = jsonschema.Draft202012Validator


def valid(data: Any, schema: dict = TIMED) -> None:
    Validator(schema).validate(data)


def holdframe(*args: Any) -> None:
    """Run the command line in-process; it must succeed."""
    assert main([str(a) for a in args]) == 0


def read(path: Path) -> dict:
    """A written file (validated whole) as the version-1 object of its motion: a scene's one
    track (the editor saves version 2), or a version-1 file as it is."""
    from holdframe.core.timed_path import only_track

    data = json.loads(path.read_text())
    if data.get("format") != "holdframe.timed-path":
        return data  # a comparison report
    valid(data)
    return only_track(data) if data.get("version") == 2 else data


def test_both_schemas_are_valid_draft_2020_12_schemas():
    Validator.check_schema(TIMED)
    Validator.check_schema(COMPARISON)


def test_the_schema_ranges_are_the_limits_the_code_enforces():
    props = TIMED["$defs"]["track"]["properties"]
    rigid = props["rigid_body"]["properties"]
    assert rigid["angle_scale"]["maximum"] == ANGLE_SCALE_MAX
    assert rigid["params"]["additionalProperties"]["maximum"] == MAX_COORDINATE
    keys = props["keyframes"]["properties"]
    assert keys["keys"]["items"]["items"]["maximum"] == MAX_COORDINATE
    fps = props["retimed"]["allOf"][1]["properties"]["fps"]
    assert (fps["minimum"], fps["maximum"]) == (MIN_FPS, MAX_FPS)
    f = props["filter"]["properties"]
    assert (f["sigma_s"]["minimum"], f["sigma_s"]["maximum"]) == (SIGMA_S_MIN, SIGMA_S_MAX)
    assert f["sigma_v"]["oneOf"][0]["minimum"] == SIGMA_V_MIN
    assert f["sigma_v"]["oneOf"][0]["maximum"] == SIGMA_V_MAX
    assert f["passes"]["maximum"] == MAX_PASSES
    assert f["strength"]["maximum"] == MAX_STRENGTH
    assert f["ease"]["maximum"] == MAX_EASE
    from holdframe.core import limits

    assert (f["exaggeration"]["minimum"], f["exaggeration"]["maximum"]) == (
        limits.EXAGGERATION_MIN,
        limits.EXAGGERATION_MAX,
    )
    assert (f["accent"]["minimum"], f["accent"]["maximum"]) == (
        limits.ACCENT_MIN,
        limits.ACCENT_MAX,
    )
    assert f["ends"]["enum"] == list(limits.ENDS_CHOICES)
    # every method's settings (editor) and parameters (report): the ranges of its controls
    for name, spec in METHODS.items():
        for schema in (TIMED["$defs"][f"settings-{name}"], COMPARISON["$defs"][f"params-{name}"]):
            for p in spec.params:
                described = schema["properties"][p.key]
                if p.choices:
                    assert described["enum"] == list(p.choices)
                    continue
                number = described.get("oneOf", [described])[0]
                assert number["type"] == ("integer" if p.integer else "number")
                assert (number["minimum"], number["maximum"]) == (p.minimum, p.maximum), p.key
    assert set(props["holdframe_editor"]["properties"]["method"]["enum"]) == {
        *METHODS,
        None,
    }


# -- the command line ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def cli_files(tmp_path_factory) -> dict[str, Path]:
    """The files the command line writes: retimed sketch (at its times and at 24 fps), a
    simulated rigid body, a capture converted to a timed path, and two comparison reports."""
    d = tmp_path_factory.mktemp("cli")
    out = {name: d / f"{name}.json" for name in ("sketch", "fps", "rigid", "capture")}
    holdframe("retime", asset("examples/stroke.json"), "-o", out["sketch"], "--sigma-s", "0.2")
    holdframe("retime", asset("examples/wave.json"), "-o", out["fps"], "--fps", "24")
    holdframe("simulate", "bounce", "--duration", "2", "-o", out["rigid"])
    holdframe("retime", CAPTURE, "-o", out["capture"])
    out["compare-sketch"] = d / "compare-sketch.json"
    holdframe("compare", asset("examples/stroke.json"), "-o", out["compare-sketch"])
    out["compare-capture"] = d / "compare-capture.json"
    holdframe("compare", CAPTURE, "-o", out["compare-capture"], "--set", "cartoon.amount=2")
    return out


@pytest.mark.parametrize("name", ["sketch", "fps", "rigid", "capture"])
def test_the_cli_retime_outputs_validate(cli_files, name):
    data = read(cli_files[name])
    valid(data)
    if name == "fps":
        assert data["retimed"]["fps"] == 24.0
    if name == "rigid":
        assert data["units"]["pose"] == "rigid-2d"
        assert data["rigid_body"]["scene"] == "bounce" and data["rigid_body"]["segments"]
    if name == "capture":
        assert data["units"] == {"time": "s", "space": "bvh", "pose": "bvh-joints"}


@pytest.mark.parametrize("name", ["compare-sketch", "compare-capture"])
def test_the_compare_reports_validate(cli_files, name):
    data = read(cli_files[name])
    valid(data, COMPARISON)
    assert data["format"] == "holdframe.comparison"
    assert set(data["methods"]) == set(METHODS)
    if name == "compare-capture":
        assert data["methods"]["cartoon"]["params"]["amount"] == 2.0
    # the stroke has holds: the hold-edge figures are numbers there; null is allowed elsewhere
    if name == "compare-sketch":
        assert isinstance(
            data["methods"]["animation-bilateral"]["figures"]["hold_edge_speed_after"], float
        )


def test_a_figure_that_does_not_apply_is_null_and_validates(cli_files):
    data = read(cli_files["compare-sketch"])
    data["methods"]["cartoon"]["figures"]["hold_edge_speed_before"] = None
    valid(data, COMPARISON)


BAD_REPORTS = [
    ("format", "holdframe.timed-path"),
    ("samples", "421"),
    ("methods", []),
    ("methods.cartoon", "x"),
    ("methods.cartoon.figures.runs_backwards", "no"),
    ("methods.cartoon.figures.path_deviation", None),
    ("methods.cartoon.figures.share_near_extremes_after", 1.5),
    ("methods.animation-bilateral.params.sigma_v", "auto"),
    ("methods.animation-bilateral.params.passes", 1.5),
    ("methods.keyframe-ease.params.curve", "linear"),
    ("methods.keyframe-ease.params.keys", "0 1"),
    ("methods.image-bilateral.params.sigma_s", -1),
    ("methods.cartoon.label", 3),
]


@pytest.mark.parametrize(("where", "value"), BAD_REPORTS)
def test_the_comparison_schema_rejects_a_wrong_value(cli_files, where, value):
    data = read(cli_files["compare-sketch"])
    with pytest.raises(jsonschema.ValidationError):
        valid(set_at(data, where, value), COMPARISON)


def test_the_comparison_schema_rejects_a_missing_method_or_figure(cli_files):
    data = read(cli_files["compare-sketch"])
    del data["methods"]["keyframe-ease"]
    with pytest.raises(jsonschema.ValidationError):
        valid(data, COMPARISON)
    data = read(cli_files["compare-sketch"])
    del data["methods"]["cartoon"]["figures"]["speed_spikes_after"]
    with pytest.raises(jsonschema.ValidationError):
        valid(data, COMPARISON)


# -- the editor ---------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def editor_files(qapp, cli_files, tmp_path_factory) -> dict[str, Path]:
    """Documents the editor saves: keyframes with per-key timing, a rigid body opened from
    `holdframe simulate`, a capture opened from BVH, a sketch drawn with pressure, and a sketch
    with timing edits, another method shown and its settings changed."""
    from holdframe.core.timed_path import load_timed_path
    from holdframe.ui.document import Document, Motion

    d = tmp_path_factory.mktemp("editor")
    out: dict[str, Path] = {}
    docs: list[Document] = []

    doc = Document()
    docs.append(doc)
    keys = np.array([[100.0, 400.0], [300.0, 150.0], [520.0, 380.0]])
    doc.set_motion(Motion.from_keys(keys, 0.4, np.array([0.0, 0.5, 1.4]), np.array([0, 0.3, 0])))
    out["keyframes"] = d / "keyframes.json"
    doc.save(out["keyframes"])

    doc = Document()
    docs.append(doc)
    doc.load(cli_files["rigid"])
    out["rigid"] = d / "rigid.json"
    doc.save(out["rigid"])

    doc = Document()
    docs.append(doc)
    doc.load(CAPTURE)
    out["capture"] = d / "capture.json"
    doc.save(out["capture"])

    doc = Document()
    docs.append(doc)
    stroke = load_timed_path(asset("examples/stroke.json")).original
    pressure = np.linspace(0.2, 0.9, len(stroke))
    doc.set_motion(Motion(stroke, "sketch", pressure=pressure))
    out["pressure"] = d / "pressure.json"
    doc.save(out["pressure"])

    doc = Document()
    docs.append(doc)
    doc.replace_with(load_timed_path(asset("examples/stroke.json")), None)
    doc.set_chart_fps(30.0)
    doc.set_hold_weight(float(doc.extremes[1]), 2.5)
    doc.insert_hold(0.2, 6)
    doc.pin_frame(1.5, 1.2)
    doc.set_method_params("cartoon", "amount", amount=2.5)
    doc.set_method("keyframe-ease")
    out["timing"] = d / "timing.json"
    doc.save(out["timing"])
    out["export-keyframe-ease"] = d / "export-keyframe-ease.json"
    doc.export(out["export-keyframe-ease"], 24.0)  # File > Export: the shown method's result
    doc.set_method("cartoon")
    out["export-cartoon"] = d / "export-cartoon.json"
    doc.export(out["export-cartoon"], None)
    for doc in docs:  # no clean-state signal from a document being torn down at exit
        doc.undo_stack.clear()
    return out


def test_the_editor_saves_a_keyframe_document_that_validates(editor_files):
    data = read(editor_files["keyframes"])
    valid(data)
    assert data["keyframes"]["keys"] == [[100.0, 400.0], [300.0, 150.0], [520.0, 380.0]]
    assert data["keyframes"]["times"] == [0.0, 0.5, 1.4]
    assert data["keyframes"]["holds"] == [0.0, 0.3, 0.0]
    assert data["keyframes"]["spacing"] == 0.4


def test_the_editor_saves_a_rigid_body_document_that_validates(editor_files):
    data = read(editor_files["rigid"])
    valid(data)
    rigid = data["rigid_body"]
    assert data["units"]["pose"] == "rigid-2d"
    assert len(rigid["angle"]) == len(data["original"]["t"])
    assert rigid["scene"] == "bounce" and rigid["angle_scale"] == 30.0
    assert rigid["params"]["duration"] == 2.0


def test_the_editor_saves_a_capture_document_that_validates(editor_files):
    data = read(editor_files["capture"])
    valid(data)
    assert data["mocap"]["bvh"].startswith("HIERARCHY")
    assert data["units"]["pose"] == "bvh-joints"


def test_the_editor_saves_pressure_and_its_settings_that_validate(editor_files):
    data = read(editor_files["pressure"])
    valid(data)
    assert data["original"]["pressure"][0] == pytest.approx(0.2)
    editor = data["holdframe_editor"]
    assert editor["method"] == "animation-bilateral"
    assert set(editor["settings"]) == set(METHODS) - {"animation-bilateral"}


def test_the_editor_saves_timing_edits_that_validate(editor_files):
    data = read(editor_files["timing"])
    valid(data)
    assert data["timing"]["chart_fps"] == 30.0
    assert data["timing"]["pins"] == [[1.5, 1.2]]
    assert data["timing"]["inserted"] == [[0.2, 6]]
    assert [w for _, w in data["timing"]["weights"]] == [2.5]
    assert data["holdframe_editor"]["method"] == "keyframe-ease"
    assert data["holdframe_editor"]["settings"]["cartoon"]["amount"] == 2.5


@pytest.mark.parametrize("name", ["keyframe-ease", "cartoon"])
def test_the_editor_exports_another_methods_result_that_validates(editor_files, name):
    data = read(editor_files[f"export-{name}"])
    valid(data)
    assert data["filter"]["method"] == name
    assert ("source_t" in data["retimed"]) == METHODS[name].retimes


# A wrong value in each extra key: (file, where, value, whether the program's reader checks it).
BAD_VALUES = [
    ("pressure", "original.pressure", "abc", True),
    ("pressure", "original.pressure.3", "0.5", True),
    ("pressure", "original.pressure.3", 7.0, True),
    ("pressure", "original.pressure.3", -0.5, True),
    ("pressure", "units.pose", 3, True),
    ("pressure", "units.extra", 1.0, True),
    ("pressure", "holdframe_editor", [], True),
    ("pressure", "holdframe_editor.method", 7, True),
    ("pressure", "holdframe_editor.method", "smooth", True),
    ("pressure", "holdframe_editor.settings", "cartoon", True),
    ("pressure", "holdframe_editor.settings.cartoon.amount", "much", True),
    ("pressure", "holdframe_editor.settings.cartoon.amount", 9.0, True),
    ("pressure", "holdframe_editor.settings.cartoon.width", 1.0, True),
    ("pressure", "holdframe_editor.settings.keyframe-ease.curve", "linear", True),
    ("pressure", "holdframe_editor.settings.image-bilateral.sigma_v", "auto", True),
    ("pressure", "filter.ease", "0.06", True),
    ("pressure", "filter.ease", 0.9, True),
    ("pressure", "filter.sigma_v_auto", "yes", False),
    ("keyframes", "keyframes", [[0, 0], [1, 1]], True),
    ("keyframes", "keyframes.keys", "abc", True),
    ("keyframes", "keyframes.keys.1", [300.0, "150"], True),
    ("keyframes", "keyframes.keys.1", [300.0, 150.0, 7.0], True),
    ("keyframes", "keyframes.spacing", "0.4", True),
    ("keyframes", "keyframes.spacing", 0.001, True),
    ("keyframes", "keyframes.times", "0 0.5 1.4", True),
    ("keyframes", "keyframes.times.0", 0.1, True),
    ("keyframes", "keyframes.holds", {"1": 0.3}, True),
    ("keyframes", "keyframes.holds.1", -0.3, True),
    ("rigid", "rigid_body", "bounce", True),
    ("pressure", "rigid_body", 5, True),  # (a sketch's: the value is checked whatever the poses)
    ("rigid", "rigid_body.scene", 3, True),
    ("rigid", "rigid_body.params", [1, 2], True),
    ("rigid", "rigid_body.params.speed", "fast", True),
    ("rigid", "rigid_body.angle_scale", "abc", True),
    ("rigid", "rigid_body.angle_scale", 5000.0, True),
    ("rigid", "rigid_body.angle", "0", True),
    ("rigid", "rigid_body.angle.4", "0.1", True),
    ("rigid", "rigid_body.angle.4", 1e7, True),
    ("rigid", "rigid_body.segments", "floor", True),
    ("rigid", "rigid_body.segments.0", [0, 20, 960], True),
    ("capture", "mocap", "HIERARCHY", True),
    ("capture", "mocap.bvh", 5, True),
    ("timing", "timing.chart_fps", "30", True),
    ("timing", "timing.pins.0", [1.5, "1.2"], True),
    ("timing", "timing.inserted.0", [0.2, 2.5], True),
    # (the reader took these, or the schema did: the two disagreed)
    ("pressure", "filter.sigma_v", -1.0, True),
    ("pressure", "filter.sigma_v", 0, True),
    ("pressure", "retimed.fps", 0, True),
    ("pressure", "retimed.fps", "x", True),
    ("pressure", "filter.method", "nope", True),
    ("pressure", "colour", "red", True),
    ("pressure", "colour", "#12345g", True),
]


def set_at(data: dict, where: str, value: Any) -> dict:
    """A copy of ``data`` with the value at dotted path ``where`` (list indices as numbers)."""
    data = copy.deepcopy(data)
    *parents, last = where.split(".")
    node: Any = data
    for part in parents:
        node = node[int(part)] if isinstance(node, list) else node[part]
    if isinstance(node, list):
        node[int(last)] = value
    else:
        node[last] = value
    return data


@pytest.mark.parametrize(("name", "where", "value", "checked"), BAD_VALUES)
def test_the_schema_and_the_editor_reject_a_wrong_value_in_an_extra_key(
    editor_files, tmp_path, name, where, value, checked
):
    from holdframe.ui.document import Document

    good = read(editor_files[name])
    bad = set_at(good, where, value)
    assert bad != good
    with pytest.raises(jsonschema.ValidationError):
        valid(bad)
    if checked:  # the editor refuses it with the one-line error its dialog shows
        path = tmp_path / "bad.json"
        path.write_text(json.dumps(bad))
        with pytest.raises(HoldframeError) as caught:
            Document().load(path)
        assert "\n" not in str(caught.value)


def test_a_missing_required_extra_key_is_rejected(editor_files):
    data = read(editor_files["keyframes"])
    del data["keyframes"]["keys"]
    with pytest.raises(jsonschema.ValidationError):
        valid(data)
    data = read(editor_files["capture"])
    del data["mocap"]["bvh"]
    with pytest.raises(jsonschema.ValidationError):
        valid(data)


def test_unknown_keys_stay_allowed(editor_files):
    data = read(editor_files["rigid"])
    data["made_by"] = {"tool": "a later Holdframe"}
    data["rigid_body"]["colour"] = "red"
    data["holdframe_editor"]["settings"]["a-later-method"] = {"anything": True}
    data["holdframe_editor"]["zoom"] = 2
    valid(data)


@pytest.mark.parametrize("value", ["24", 0, -24.0, 1e9, None])
def test_the_schema_rejects_a_wrong_frame_rate_of_a_fixed_rate_export(cli_files, value):
    data = set_at(read(cli_files["fps"]), "retimed.fps", value)
    with pytest.raises(jsonschema.ValidationError):
        valid(data)
