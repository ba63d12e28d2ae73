"""Reading a timed path fast (orjson) gives what the standard library's parser gives: the same
values of the same types, and the same one-line errors."""

from __future__ import annotations

import json
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from holdframe.core.errors import HoldframeError
from holdframe.core.timed_path import (
    _UNPARSED,
    FAST_PARSE_MAX_CHARS,
    _fast_numbers,
    _orjson_parse,
    parse_json_text,
)

json_values = st.recursive(
    st.none()
    | st.booleans()
    | st.integers(-(2**70), 2**70)  # beyond 64 bits too: orjson would read those as floats
    | st.floats(allow_nan=False, allow_infinity=False)
    | st.text(max_size=8),
    lambda inner: st.lists(inner, max_size=6) | st.dictionaries(st.text(max_size=4), inner),
    max_leaves=40,
)


def same(a, b) -> bool:
    """Equal values of equal types, all the way down (1 and 1.0 and True differ)."""
    if type(a) is not type(b):
        return False
    if isinstance(a, dict):
        return list(a) == list(b) and all(same(a[k], b[k]) for k in a)
    if isinstance(a, list):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, float):
        return a == b and math.copysign(1, a) == math.copysign(1, b)
    return a == b


@settings(max_examples=300, deadline=None)
@given(json_values)
def test_parse_is_the_standard_librarys(value):
    text = json.dumps(value)
    assert same(parse_json_text(text), json.loads(text))


def test_the_fast_parser_is_used_and_steps_aside_for_long_integers():
    assert _orjson_parse('{"t": [0.0, 0.5]}') == {"t": [0.0, 0.5]}
    assert _orjson_parse('{"version": 100000000000000000000000}') is _UNPARSED
    assert _orjson_parse("-9223372036854775809") is _UNPARSED  # below int64: a float to orjson
    assert parse_json_text("-9223372036854775809") == -9223372036854775809
    assert parse_json_text('{"version": 100000000000000000000000}') == {"version": 10**23}
    assert _orjson_parse(" " * (FAST_PARSE_MAX_CHARS + 1) + "1") is _UNPARSED


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ('{"t": [0, NaN]}', "NaN is not allowed"),
        ('{"t": [1e400]}', None),  # read as infinity, refused later by the number checks
        ('{"t": [0, 1', "not valid JSON"),
        ('{"a": "\\ud800"}', None),
        ("[" * 100_000 + "]" * 100_000, "nested too deeply"),
    ],
)
def test_what_orjson_refuses_is_read_or_refused_as_before(text, expected):
    if expected is None:
        assert same(parse_json_text(text), json.loads(text))
    else:
        with pytest.raises(HoldframeError, match=expected):
            parse_json_text(text)


def test_booleans_in_number_lists_are_still_found():
    assert _fast_numbers([0.0, True, 2.0], 1) is None
    assert _fast_numbers([[0.0, 1.0], [False, 2.0]], 2) is None
    assert _fast_numbers([[0.0, 1.0], [3, 2.0]], 2).tolist() == [[0.0, 1.0], [3.0, 2.0]]


def test_rows_read_straight_equal_what_numpy_reads():
    rows = [[0.5, 1], [2, -3.25], [10**20, 0.0]]
    assert _fast_numbers(rows, 2).tolist() == [[0.5, 1.0], [2.0, -3.25], [1e20, 0.0]]
    assert _fast_numbers([(0.5, 1.0), (2.0, 3.0)], 2).tolist() == [[0.5, 1.0], [2.0, 3.0]]
    assert _fast_numbers([[0.5, 1.0], [2.0]], 2) is None  # ragged: the caller names the row
    assert _fast_numbers([[0.5, "1"], [2.0, 3.0]], 2) is None
    assert _fast_numbers([1.0, 10**400], 1) is None  # beyond floats: named by the caller


def test_a_version_1_file_converts_each_list_once(monkeypatch):
    """A version-1 file is checked as itself and as the scene it upgrades to, reading each
    list of numbers once; the scene is the same as read without the memo."""
    from holdframe.core import timed_path
    from holdframe.scene.file import scene_from_json

    doc = {
        "format": "holdframe.timed-path",
        "version": 1,
        "original": {"t": [0.0, 0.5, 1.0], "points": [[0.0, 0.0], [1.0, 2.0], [3.0, 1.0]]},
    }
    calls = []
    plain = timed_path._plain_numbers
    monkeypatch.setattr(
        timed_path, "_plain_numbers", lambda v, n: calls.append(id(v)) or plain(v, n)
    )
    scene = scene_from_json(doc).scene
    assert sorted(calls) == sorted({id(doc["original"]["t"]), id(doc["original"]["points"])})
    assert scene.tracks[0].motion.trajectory.points.tolist() == doc["original"]["points"]
