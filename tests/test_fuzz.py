"""The in-process fuzz of issue 11: bad JSON, bad BVH and bad options through `cli.main`.

Hypothesis generates inputs near the valid ones (a field replaced by an extreme or wrong value, a
BVH token replaced, an option given a strange number). Every case must either succeed and write
a file that reads back, or fail with exit 2 and exactly one ``holdframe: error:`` line, no
traceback, and OUT untouched. A fixed budget of examples keeps it to seconds.
"""

import io
import json
import tempfile
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from holdframe.cli import main
from holdframe.core.errors import HoldframeError
from holdframe.core.timed_path import load_timed_path
from holdframe.sources.bvh import load_bvh

SENTINEL = "the old contents\n"
FUZZ = settings(
    max_examples=800,
    deadline=None,
    derandomize=True,  # the same cases on every run: a failure reproduces
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)

EXTREMES = st.sampled_from(
    [
        0,
        -1,
        1e308,
        -1e308,
        1e-320,
        5e-324,
        1e-154,
        6e307,
        2**64,
        10**308,
        10**400,
        1e16,
        0.5,
        True,
        None,
        "abc",
        "",
        "auto",
        [],
        {},
        [1, 2],
        [[1]],
        "1e400",
    ]
)
VALUES = st.one_of(
    EXTREMES,
    st.floats(allow_nan=False, allow_infinity=False),
    st.integers(min_value=-(10**320), max_value=10**320),
    st.text(max_size=5),
)


def base_doc():
    t = [0.0, 0.1, 0.25, 0.3, 0.5, 0.8, 0.81, 1.0]
    points = [[0, 0], [10, 2], [20, 8], [21, 8], [30, 20], [50, 25], [50.5, 25], [60, 30]]
    return {
        "format": "holdframe.timed-path",
        "version": 1,
        "units": {"time": "s", "space": "px"},
        "original": {"t": t, "points": points},
        "filter": {"method": "animation-bilateral", "sigma_s": 0.1, "sigma_v": 5.0},
    }


# where a replacement goes: a path of keys/indices into the base document
SLOTS = [
    ("format",),
    ("version",),
    ("units",),
    ("units", "time"),
    ("original",),
    ("original", "t"),
    ("original", "t", 0),
    ("original", "t", 3),
    ("original", "t", 7),
    ("original", "points"),
    ("original", "points", 2),
    ("original", "points", 2, 0),
    ("original", "points", 7, 1),
    ("filter",),
    ("filter", "method"),
    ("filter", "sigma_s"),
    ("filter", "sigma_v"),
    ("filter", "passes"),
    ("filter", "strength"),
    ("retimed",),
    ("keyframes",),
    ("rigid_body",),
    ("mocap",),
]


def replaced(doc, slot, value):
    """``doc`` with the value at ``slot`` replaced (nothing, where an earlier one removed it)."""
    node = doc
    for depth, key in enumerate(slot):
        fits = (isinstance(node, dict) and isinstance(key, str)) or (
            isinstance(node, list) and isinstance(key, int) and key < len(node)
        )
        if not fits:
            return doc  # an earlier replacement removed this place
        if depth == len(slot) - 1:
            node[key] = value
            return doc
        node = node[key]
    return doc


TIMES = st.lists(
    st.one_of(
        st.floats(-1e13, 1e13, allow_nan=False),
        st.sampled_from([0.0, 1e-320, 1.0, 1.0000000000000002, 1e12, 1e-9]),
    ),
    min_size=2,
    max_size=12,
)


@st.composite
def bad_json(draw):
    doc = base_doc()
    for _ in range(draw(st.integers(1, 3))):
        replaced(doc, draw(st.sampled_from(SLOTS)), draw(VALUES))
    if draw(st.booleans()):
        times = sorted(set(draw(TIMES)))
        doc["original"] = {"t": times, "points": [[i % 3, 0] for i in range(len(times))]}
    text = json.dumps(doc)
    if draw(st.integers(0, 9)) == 0:  # a raw literal JSON cannot carry as a value
        text = text.replace('"sigma_s": 0.1', '"sigma_s": ' + draw(LITERALS), 1)
    return text


LITERALS = st.sampled_from(
    ["1" + "0" * 5000, "1e400", "-1e400", "NaN", "Infinity", "1" + "0" * 350, "0e0", "[[[[[]]]]]"]
)

BVH = """HIERARCHY
ROOT hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT knee
  {
    OFFSET 0 -10 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 -10 0
    }
  }
}
MOTION
Frames: 4
Frame Time: 0.1
0 10 0 0 0 0 0 0 0
1 10 0 5 0 0 10 0 0
2 10 1 10 0 0 20 0 0
3 10 1 10 0 0 20 0 0
"""
BVH_WORDS = BVH.split()
BVH_REPLACEMENTS = st.one_of(
    st.sampled_from(
        ["1e400", "-1e400", "nan", "1e-320", "0", "-1", "{", "}", "JOINT", "End", "x", "7", "1e9"]
    ),
    st.floats(allow_nan=False).map(repr),
    st.integers(-(10**30), 10**30).map(str),
)


@st.composite
def bad_bvh(draw):
    words = BVH.split("\n")
    for _ in range(draw(st.integers(1, 3))):
        row = draw(st.integers(0, len(words) - 1))
        parts = words[row].split()
        if not parts:
            continue
        parts[draw(st.integers(0, len(parts) - 1))] = draw(BVH_REPLACEMENTS)
        words[row] = " ".join(parts)
    if draw(st.integers(0, 9)) == 0:
        depth = draw(st.sampled_from([300, 1000]))
        nest = "JOINT j\n{\nOFFSET 0 1 0\nCHANNELS 1 Xrotation\n" * depth + "}\n" * depth
        words.insert(9, nest)
    return "\n".join(words) + "\n"


NUMBER_TEXT = st.one_of(
    st.sampled_from(
        ["0", "-1", "1e308", "6e307", "1e-200", "1e-400", "nan", "inf", "1e400", "abc", "", "3e7"]
    ),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(-(10**30), 10**30).map(str),
    st.just("1" + "0" * 5000),
)
OPTIONS = st.lists(
    st.tuples(
        st.sampled_from(["--sigma-s", "--sigma-v", "--passes", "--strength", "--fps"]), NUMBER_TEXT
    ),
    max_size=3,
)


def check(args, out: Path, kind: str) -> None:
    out.write_text(SENTINEL)
    err = io.StringIO()
    with redirect_stderr(err), redirect_stdout(io.StringIO()):
        try:
            status = main(args)
        except SystemExit as exc:
            status = exc.code
    message = err.getvalue()
    assert "Traceback" not in message, message
    if status == 0:
        assert message == "", message
        try:  # it reads back
            if kind == "report":
                assert json.loads(out.read_text())["format"] == "holdframe.comparison"
            elif kind == "bvh":
                load_bvh(out)
            else:
                load_timed_path(out)
        except HoldframeError as exc:
            raise AssertionError(f"{args}: wrote a file Holdframe refuses: {exc}") from None
        return
    assert status == 2, (args, status, message)
    assert message.startswith("holdframe: error: ") and message.count("\n") == 1, message
    assert out.read_text() == SENTINEL, "OUT was touched"
    assert sorted(p.name for p in out.parent.iterdir() if p.name.endswith(".tmp")) == []


def workdir():
    return tempfile.TemporaryDirectory(prefix="holdframe-fuzz-")


@FUZZ
@given(text=bad_json(), command=st.sampled_from(["retime", "retime", "compare"]))
def test_fuzzed_timed_path_files(text, command):
    with workdir() as folder:
        source = Path(folder) / "in.json"
        source.write_text(text)
        out = Path(folder) / "out.json"
        kind = "report" if command == "compare" else "json"
        check([command, str(source), "-o", str(out)], out, kind)


@FUZZ
@given(text=bad_bvh(), to_json=st.booleans())
def test_fuzzed_bvh_files(text, to_json):
    with workdir() as folder:
        source = Path(folder) / "in.bvh"
        source.write_text(text)
        out = Path(folder) / ("out.json" if to_json else "out.bvh")
        check(["retime", str(source), "-o", str(out)], out, "json" if to_json else "bvh")


@FUZZ
@given(options=OPTIONS, bvh=st.booleans())
def test_fuzzed_options(options, bvh):
    with workdir() as folder:
        source = Path(folder) / ("in.bvh" if bvh else "in.json")
        source.write_text(BVH if bvh else json.dumps(base_doc()))
        out = Path(folder) / ("out.bvh" if bvh else "out.json")
        args = ["retime", str(source), "-o", str(out)]
        for name, value in options:
            args += [name, value]
        check(args, out, "bvh" if bvh else "json")
