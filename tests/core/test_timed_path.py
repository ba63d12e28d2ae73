import json

import jsonschema
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from holdframe.core.bilateral import MAX_EASE, FilterParams, retime
from holdframe.core.errors import HoldframeError
from holdframe.core.timed_path import (
    load_timed_path,
    save_timed_path,
    timed_path_from_json,
    timed_path_json,
    write_text_atomic,
)
from holdframe.core.trajectory import Trajectory
from holdframe.resources import asset

SCHEMA = json.loads(asset("timed-path.schema.json").read_text())


def validate(data):
    jsonschema.Draft202012Validator(SCHEMA).validate(data)


def small():
    return Trajectory([0.0, 0.1, 0.25, 0.4], [[0, 0], [10, 5], [20, 5], [30, 0]])


def minimal(**overrides):
    data = {
        "format": "holdframe.timed-path",
        "version": 1,
        "original": {"t": [0.0, 0.5, 1.0], "points": [[0, 0], [1, 1], [2, 0]]},
    }
    data.update(overrides)
    return data


def test_round_trip_keeps_times_points_and_filter(tmp_path):
    traj = small()
    result = retime(traj, FilterParams(sigma_s=0.1, sigma_v=4.0, passes=2, strength=0.7))
    data = timed_path_json(traj, result)
    validate(data)
    path = tmp_path / "a.json"
    save_timed_path(path, data)
    doc = load_timed_path(path)
    np.testing.assert_array_equal(doc.original.t, traj.t)
    np.testing.assert_array_equal(doc.original.points, traj.points)
    np.testing.assert_array_equal(doc.retimed.points, result.retimed.points)
    np.testing.assert_array_equal(doc.source_t, result.source_t)
    assert doc.filter == FilterParams(sigma_s=0.1, sigma_v=4.0, passes=2, strength=0.7)


def test_ease_round_trips_and_a_filter_without_it_means_ease_zero():
    traj = small()
    result = retime(traj, FilterParams(sigma_s=0.1, sigma_v=4.0, ease=0.2))
    data = timed_path_json(traj, result)
    validate(data)
    assert data["filter"]["ease"] == 0.2
    assert timed_path_from_json(data).filter.ease == 0.2
    del data["filter"]["ease"]  # as written before the ease existed
    assert timed_path_from_json(data).filter.ease == 0.0


@pytest.mark.parametrize("value", [-1, 0.51, "0.1", None, True])
def test_bad_ease_in_a_file_is_named(value):
    with pytest.raises(HoldframeError, match=r"^filter\.ease"):
        timed_path_from_json(minimal(filter={"sigma_s": 0.1, "ease": value}))


def test_schema_states_the_ease_range_the_core_uses():
    ease = SCHEMA["$defs"]["track"]["properties"]["filter"]["properties"]["ease"]
    assert (ease["minimum"], ease["maximum"]) == (0, MAX_EASE)


def test_auto_sigma_v_round_trips_as_auto():
    traj = small()
    result = retime(traj, FilterParams(sigma_s=0.1))
    data = timed_path_json(traj, result, auto_sigma_v=True)
    validate(data)
    assert data["filter"]["sigma_v"] == result.params.sigma_v
    assert timed_path_from_json(data).filter.sigma_v is None


def test_fps_samples_retimed_at_exact_frames():
    traj = Trajectory([0.0, 0.3, 1.0], [[0, 0], [1, 0], [1, 1]])
    result = retime(traj, FilterParams(sigma_s=0.1))
    data = timed_path_json(traj, result, fps=24)
    validate(data)
    t = np.array(data["retimed"]["t"])
    assert len(t) == 25
    np.testing.assert_allclose(t, np.arange(25) / 24)
    np.testing.assert_allclose(data["retimed"]["points"], traj.at(data["retimed"]["source_t"]))


def test_unknown_keys_are_ignored_and_kept():
    doc = timed_path_from_json(
        minimal(
            sprite="ball.png", original={"t": [0, 1], "points": [[0], [1]], "pressure": [0.2, 0.3]}
        )
    )
    assert doc.extra == {"sprite": "ball.png"}
    assert doc.original.dim == 1


@pytest.mark.parametrize(
    ("data", "message"),
    [
        ([1, 2], "top level: must be a JSON object"),
        (minimal(format="other"), "format: expected"),
        (minimal(version=3), "version: file is version 3, newer"),
        (minimal(version=2), "tracks: must be a list"),
        (minimal(version="1"), "version: must be a whole number"),
        ({"format": "holdframe.timed-path", "version": 1}, "original: missing"),
        (minimal(original={"t": [0, 1]}), "original.points: missing"),
        (minimal(original={"t": [0], "points": [[0, 0]]}), "original.t: needs at least two"),
        (minimal(original={"t": [0, 1, 1], "points": [[0]] * 3}), r"original.t\[2\]: .*repeats"),
        (minimal(original={"t": [0, 2, 1], "points": [[0]] * 3}), r"original.t\[2\]: .*goes back"),
        (minimal(original={"t": [0, "x"], "points": [[0], [1]]}), r"t\[1\]: must be a num"),
        (minimal(original={"t": [0, 1], "points": [[0, 0], [1]]}), r"original.points\[1\]: has 1"),
        (minimal(original={"t": [0, 1], "points": [[0, 0], [1, None]]}), r"points\[1\]\[1\]"),
        (minimal(original={"t": [0, 1e999], "points": [[0], [1]]}), r"t\[1\]: must be fin"),
        (minimal(filter={"sigma_s": -1}), "filter.sigma_s"),
        (minimal(filter={"sigma_s": 0.1, "passes": 0}), "filter.passes"),
        (minimal(filter={"method": "magic"}), "filter.method"),
    ],
)
def test_bad_documents_name_the_field(data, message):
    with pytest.raises(HoldframeError, match=message):
        timed_path_from_json(data)


def test_nan_in_the_text_is_refused(tmp_path):
    path = tmp_path / "nan.json"
    path.write_text(
        '{"format": "holdframe.timed-path", "version": 1, "original": '
        '{"t": [0, NaN], "points": [[0], [1]]}}'
    )
    with pytest.raises(HoldframeError, match="NaN is not allowed"):
        load_timed_path(path)


def test_malformed_json_is_reported_with_its_position(tmp_path):
    path = tmp_path / "bad.json"
    path.write_text('{"format": ')
    with pytest.raises(HoldframeError, match=r"not valid JSON .*line 1"):
        load_timed_path(path)


def test_huge_files_are_refused_before_reading(tmp_path, monkeypatch):
    import holdframe.core.timed_path as tp

    monkeypatch.setattr(tp, "MAX_FILE_BYTES", 1000)
    path = tmp_path / "big.json"
    path.write_text(" " * 2000)
    with pytest.raises(HoldframeError, match="larger than any timed path"):
        load_timed_path(path)


def test_atomic_write_leaves_the_old_file_when_writing_fails(tmp_path, monkeypatch):
    path = tmp_path / "out.json"
    path.write_text("old contents")

    def broken_replace(src, dst):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr("holdframe.core.timed_path.os.replace", broken_replace)
    with pytest.raises(HoldframeError, match="could not write"):
        write_text_atomic(path, "new contents")
    assert path.read_text() == "old contents"
    assert [p.name for p in tmp_path.iterdir()] == ["out.json"]


def test_examples_shipped_are_valid_timed_paths():
    for name in ("wave", "bounce", "stroke"):
        path = asset(f"examples/{name}.json")
        validate(json.loads(path.read_text()))
        assert len(load_timed_path(path).original) > 100


def test_stroke_example_has_irregular_timestamps():
    steps = np.diff(load_timed_path(asset("examples/stroke.json")).original.t)
    assert steps.std() / steps.mean() > 0.2


json_values = st.recursive(
    st.none()
    | st.booleans()
    | st.integers(-10, 10)
    | st.floats(allow_nan=False)
    | st.text(max_size=5),
    lambda children: (
        st.lists(children, max_size=4)
        | st.dictionaries(st.sampled_from(["t", "points", "source_t", "x"]), children, max_size=3)
    ),
    max_leaves=12,
)


@settings(max_examples=300, deadline=None)
@given(
    original=json_values,
    retimed=json_values,
    filt=json_values,
    version=st.sampled_from([1, 2, 0, "1", None]),
)
def test_any_json_either_reads_or_gets_a_named_error(original, retimed, filt, version):
    data = {
        "format": "holdframe.timed-path",
        "version": version,
        "original": original,
        "retimed": retimed,
        "filter": filt,
    }
    try:
        doc = timed_path_from_json(data)
    except HoldframeError as exc:
        assert str(exc) and "\n" not in str(exc)
    else:
        assert len(doc.original) >= 2


@pytest.mark.parametrize("value", [[], {}, 3, None])
def test_a_filter_method_that_is_not_a_name_is_named(value):
    # found by the fuzz at 800 examples: a list here was a TypeError traceback
    with pytest.raises(HoldframeError, match=r"^filter\.method: must be a method's name"):
        timed_path_from_json(minimal(filter={"method": value, "sigma_s": 0.1}))
