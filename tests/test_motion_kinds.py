"""Decoding the editor's extra keys (keyframes, rigid_body, mocap) outside the UI: any bad value
is a one-line `HoldframeError` naming its key, never another exception (hypothesis, like the
core keys' fuzz in test_fuzz.py)."""

import copy

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from holdframe.core.errors import HoldframeError
from holdframe.core.timed_path import timed_path_from_json
from holdframe.motion import KINDS, Motion, kind_extra, motion_from_timed_path
from holdframe.resources import asset

FUZZ = settings(
    max_examples=300,
    deadline=None,
    derandomize=True,  # the same cases on every run: a failure reproduces
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)

T = [0.0, 0.1, 0.25, 0.3, 0.5]
# a valid rigid body, keyframes and capture, each field of which the fuzz replaces
BASE = {
    "keyframes": {
        "keys": [[0, 0], [100, 20], [200, 0]],
        "spacing": 0.5,
        "times": [0.0, 0.5, 1.2],
        "holds": [0.0, 0.2, 0.0],
    },
    "rigid_body": {
        "scene": "bounce",
        "params": {"gravity": 900.0},
        "segments": [[0, 400, 600, 400]],
        "angle_scale": 30.0,
        "angle": [0.0, 0.1, 0.2, 0.3, 0.4],
    },
    "mocap": {"bvh": asset("examples/mocap/cmu_131_03_start_hop_stop.bvh").read_text()},
}

EXTREMES = st.sampled_from(
    [
        *(0, -1, 1e308, -1e308, 1e-320, 2**64, 10**400, 0.5, True, None, "abc", "", [], {}),
        *([1, 2], [[1]], [[1, 2, 3]], [True, 1], {"a": 1}, [0.0, 1e307, -1e307], "HIERARCHY"),
    ]
)
VALUES = st.recursive(
    st.one_of(EXTREMES, st.floats(allow_nan=False), st.integers(), st.text(max_size=4)),
    lambda inner: st.lists(inner, max_size=5) | st.dictionaries(st.text(max_size=3), inner),
    max_leaves=8,
)
SLOTS = [
    ("keyframes",),
    ("keyframes", "keys"),
    ("keyframes", "keys", 1),
    ("keyframes", "keys", 1, 0),
    ("keyframes", "spacing"),
    ("keyframes", "times"),
    ("keyframes", "times", 2),
    ("keyframes", "holds"),
    ("keyframes", "holds", 1),
    ("rigid_body",),
    ("rigid_body", "scene"),
    ("rigid_body", "params"),
    ("rigid_body", "params", "gravity"),
    ("rigid_body", "segments"),
    ("rigid_body", "segments", 0),
    ("rigid_body", "segments", 0, 2),
    ("rigid_body", "angle_scale"),
    ("rigid_body", "angle"),
    ("rigid_body", "angle", 3),
    ("mocap",),
    ("mocap", "bvh"),
]


def _document(key: str, slot: tuple, value) -> dict:
    """A timed path with the valid ``BASE[key]``, its ``slot`` replaced by ``value``."""
    root = {key: copy.deepcopy(BASE[key])}
    node = root
    for k in slot[:-1]:
        node = node[k]
    node[slot[-1]] = value
    rigid = key == "rigid_body"
    points = [[10.0 * i, 5.0 * i, 3.0 * i] if rigid else [10.0 * i, 5.0 * i] for i in range(5)]
    return {
        "format": "holdframe.timed-path",
        "version": 1,
        "units": {"time": "s", "space": "px", **({"pose": "rigid-2d"} if rigid else {})},
        "original": {"t": T, "points": points},
        key: root[key],
    }


@FUZZ
@given(slot=st.sampled_from(SLOTS), value=VALUES)
def test_a_bad_value_in_an_extra_key_is_a_one_line_error_naming_it(slot, value):
    key = slot[0]
    doc = timed_path_from_json(_document(key, slot, value))
    try:
        motion = motion_from_timed_path(doc)
    except HoldframeError as exc:
        message = str(exc)
        assert message and "\n" not in message, message
        # named by its key (a capture's own errors name the line of mocap.bvh)
        assert message.startswith(key), message
        return
    assert isinstance(motion, Motion)
    assert motion.kind in KINDS
    if motion.kind != "sketch":  # what it decoded encodes again
        assert set(kind_extra(motion)) == {KINDS[motion.kind].extra_key}


def test_the_valid_extra_keys_decode_into_their_kinds():
    expected = {"keyframes": "keyframes", "rigid_body": "rigid", "mocap": "mocap"}
    for key, kind in expected.items():
        data = _document(key, (key,), copy.deepcopy(BASE[key]))
        motion = motion_from_timed_path(timed_path_from_json(data))
        assert motion.kind == kind
    rigid = motion_from_timed_path(
        timed_path_from_json(_document("rigid_body", ("rigid_body",), BASE["rigid_body"]))
    )
    np.testing.assert_array_equal(rigid.rigid["angle"], [0.0, 0.1, 0.2, 0.3, 0.4])
