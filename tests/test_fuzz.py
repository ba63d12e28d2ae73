"""The in-process fuzz: bad JSON, bad BVH and bad options through `cli.main` (issue 11); the
JSON and BVH grammars, odd calls of the Python API and every export format on extreme but valid
motions (issue 23).

Hypothesis generates inputs near the valid ones (a field replaced by an extreme or wrong value, a
BVH token replaced, an option given a strange number) and from the grammars (any JSON value in
any slot, token edits; BVH hierarchies of any shape). Every case must either succeed and write
a file that reads back, or fail with exit 2 and exactly one ``holdframe: error:`` line, no
traceback, and OUT untouched; an API call returns or raises `HoldframeError` with one line. The
cases are derandomized (the same ones every run) and a fixed budget of examples keeps the whole
file under a minute.
"""

import io
import json
import os
import re
import sys
import tempfile
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

import holdframe
from holdframe import io as hio
from holdframe.cli import main
from holdframe.core import limits
from holdframe.core.errors import HoldframeError
from holdframe.core.timed_path import load_timed_path
from holdframe.sources.bvh import load_bvh
from tests.exports import check_reads_back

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


def run_quietly(args: list[str]) -> tuple[int, str]:
    """Run the CLI in-process, its output dropped: (status, stderr)."""
    err = io.StringIO()
    with redirect_stderr(err), redirect_stdout(io.StringIO()):
        try:
            status = main(args)
        except SystemExit as exc:
            status = exc.code
    return status, err.getvalue()


def check(args, out: Path, kind: str) -> None:
    out.write_text(SENTINEL)
    status, message = run_quietly(args)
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


# -- issue 23: the grammar fuzz -----------------------------------------------------------------
#
# Texts built from the grammars themselves rather than near one valid file: any JSON value in
# any slot (and in extra keys), then edits of the text's tokens (one deleted, duplicated,
# swapped or replaced by a token of the grammar: a bracket, a quote, a number of odd syntax, a
# surrogate escape, a NUL, a BOM); BVH hierarchies of random shape, channels and frame counts,
# then line and word edits. The same promise as above: success and a file that reads back, or
# one line, exit 2 and OUT untouched.

GRAMMAR = settings(FUZZ, max_examples=500)

JSON_LEAVES = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(10**30), 10**30),
    st.floats(allow_nan=False, allow_infinity=False),
    st.text(max_size=8),
    EXTREMES,
)
JSON_VALUES = st.recursive(
    JSON_LEAVES,
    lambda inner: st.one_of(
        st.lists(inner, max_size=4), st.dictionaries(st.text(max_size=6), inner, max_size=4)
    ),
    max_leaves=12,
)
EXTRA_SLOTS = [
    ("timing",),
    ("timing", "chart_fps"),
    ("timing", "pins"),
    ("timing", "weights"),
    ("holdframe_editor",),
    ("keyframes", "keys"),
    ("rigid_body", "angle_scale"),
    ("junk",),
    ("retimed", "t"),
    ("retimed", "fps"),
    ("original", "pressure"),
]
JSON_TOKEN = re.compile(r'"(?:[^"\\]|\\.)*"|-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?|\s+|.', re.S)
GRAMMAR_TOKENS = st.sampled_from(
    [
        *("{", "}", "[", "]", ",", ":", '"', "\\", "-", "01", "1.", ".5", "1e", "+1", "-0"),
        *("1E400", "NaN", "-Infinity", "nul", "tru", '"\\ud800"', '"\\u0000"', '"\\x"'),
        *("\u00a0", "\ufeff", "\x00", "//", "/*", "'a'", "\n", '"a":1', "[]", "{}", '"t"'),
        *('"points"', "[" * 40),
    ]
)


def edit_tokens(draw, tokens: list[str], alphabet) -> list[str]:
    """Up to three edits of a token list: delete, duplicate, swap, replace, insert, cut."""
    for _ in range(draw(st.integers(0, 3))):
        if not tokens:
            break
        i = draw(st.integers(0, len(tokens) - 1))
        op = draw(st.sampled_from(["delete", "duplicate", "swap", "replace", "insert", "cut"]))
        if op == "delete":
            del tokens[i]
        elif op == "duplicate":
            tokens.insert(i, tokens[i])
        elif op == "swap":
            j = draw(st.integers(0, len(tokens) - 1))
            tokens[i], tokens[j] = tokens[j], tokens[i]
        elif op == "replace":
            tokens[i] = draw(alphabet)
        elif op == "insert":
            tokens.insert(i, draw(alphabet))
        else:
            del tokens[i:]
    return tokens


@st.composite
def grammar_json(draw):
    doc = base_doc()
    for _ in range(draw(st.integers(0, 3))):
        slot = draw(st.sampled_from(SLOTS + EXTRA_SLOTS))
        node = doc
        for key in slot[:-1]:  # an extra key's object, made where it is missing
            if isinstance(node, dict) and isinstance(key, str):
                node = node.setdefault(key, {})
        replaced(doc, slot, draw(JSON_VALUES))
    text = json.dumps(
        doc, ensure_ascii=draw(st.booleans()), indent=draw(st.sampled_from([None, 1]))
    )
    tokens = edit_tokens(draw, JSON_TOKEN.findall(text), GRAMMAR_TOKENS)
    text = "".join(tokens)
    return draw(st.sampled_from(["", "\ufeff", " \n"])) + text


BVH_NUMBER = st.one_of(
    st.sampled_from(["0", "1", "-1", "0.1", "1e-9", "1e6", "1e100", "-1e100", "1e-320"]),
    st.floats(-1e3, 1e3, allow_nan=False).map(repr),
)
CHANNEL_NAMES = ("Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation")
BVH_KEYWORDS = st.sampled_from(
    [
        *("HIERARCHY", "ROOT", "JOINT", "End", "Site", "OFFSET", "CHANNELS", "MOTION"),
        *("Frames:", "Frame", "Time:", "{", "}", "3", "6", "-1", "1e400", "nan", "Wrotation"),
    ]
)


@st.composite
def grammar_bvh(draw):
    lines: list[str] = ["HIERARCHY"]
    channels = 0

    def joint(depth: int, kind: str) -> None:
        nonlocal channels
        lines.append("End Site" if kind == "End Site" else f"{kind} j{len(lines)}")
        lines.append("{")
        lines.append("OFFSET " + " ".join(draw(BVH_NUMBER) for _ in range(3)))
        if kind != "End Site":
            low = 3 if kind == "ROOT" else 0
            chans = draw(
                st.lists(st.sampled_from(CHANNEL_NAMES), min_size=low, max_size=6, unique=True)
            )
            lines.append(f"CHANNELS {len(chans)} " + " ".join(chans))
            channels += len(chans)
            children = draw(st.integers(0, 2)) if depth < 4 else 0
            for _ in range(children):
                joint(depth + 1, "JOINT")
            if not children:
                joint(depth + 1, "End Site")
        lines.append("}")

    joint(0, "ROOT")
    frames = draw(st.integers(0, 6))
    frame_time = draw(st.sampled_from(["0.1", "0.008333333", "1e-9", "1e6", "0", "-0.1", "1e-10"]))
    lines += ["MOTION", f"Frames: {frames}", f"Frame Time: {frame_time}"]
    for _ in range(frames + draw(st.sampled_from([0, 0, 0, -1, 1]))):
        width = channels + draw(st.sampled_from([0, 0, 0, -1, 1]))
        lines.append(" ".join(draw(BVH_NUMBER) for _ in range(max(width, 0))))
    lines = edit_tokens(draw, lines, BVH_KEYWORDS)  # whole lines
    if lines and draw(st.booleans()):  # and a word of one line
        row = draw(st.integers(0, len(lines) - 1))
        words = edit_tokens(draw, lines[row].split(), BVH_KEYWORDS)
        lines[row] = " ".join(words)
    newline = draw(st.sampled_from(["\n", "\r\n", "\n\t"]))
    return newline.join(lines) + newline


@GRAMMAR
@given(text=grammar_json(), command=st.sampled_from(["retime", "retime", "compare"]))
def test_grammar_fuzzed_timed_path_files(text, command):
    with workdir() as folder:
        source = Path(folder) / "in.json"
        source.write_text(text, encoding="utf-8", errors="surrogatepass")
        out = Path(folder) / "out.json"
        check(
            [command, str(source), "-o", str(out)],
            out,
            "report" if command == "compare" else "json",
        )


@GRAMMAR
@given(text=grammar_bvh(), to_json=st.booleans())
def test_grammar_fuzzed_bvh_files(text, to_json):
    with workdir() as folder:
        source = Path(folder) / "in.bvh"
        source.write_text(text)
        out = Path(folder) / ("out.json" if to_json else "out.bvh")
        check(["retime", str(source), "-o", str(out)], out, "json" if to_json else "bvh")


# -- issue 23: odd calls of the Python API ------------------------------------------------------
#
# Every public function with arguments (one to three of them, or an unknown keyword) replaced by
# values of the wrong type or shape: it returns, or raises `HoldframeError` with one line, never
# another exception; and nothing is written but where a valid path asked for it.

ODD = st.one_of(
    EXTREMES,
    st.sampled_from(
        [
            float("nan"),
            float("inf"),
            b"x.json",
            "-",
            "x.json",
            "a\0b",
            3,
            -1,
            1 + 2j,
            object(),
            (0.1, 0.2),
            {"a": 1},
            range(3),
            np.float32(0.2),
            np.int64(2),
            np.array(0.5),
            np.array([]),
            np.zeros((3, 3)),
            np.ones((5, 2), dtype=bool),
            np.array(["1", "2"]),
            np.ma.masked_array([0.0, 1.0, 2.0], [0, 1, 0]),
            np.array(["2024-01-01", "2024-01-02"], dtype="datetime64[ms]"),
            np.array([1, 2], dtype="timedelta64[s]"),
            np.array([0.0, 1.0]) + 1j,
            np.arange(6.0).reshape(3, 2),
            [[0, 0], [1], [2, 2]],
            [[0, 0], [1, None], [2, 2]],
            [0, 10**400],
            "image-bilateral",
            "cosine",
        ]
    ),
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(-(10**30), 10**30),
    st.text(max_size=6),
)
API_T = np.linspace(0.0, 1.0, 40)
API_POINTS = np.c_[100 * API_T, 30 * np.sin(6 * API_T)]


def api_calls(folder: Path) -> dict:
    """name → (function, valid keyword arguments) for every public function of `holdframe`."""
    return {
        "retime": (holdframe.retime, {"t": API_T, "points": API_POINTS, "sigma_s": 0.1}),
        "run": (holdframe.run, {"name": "cartoon", "t": API_T, "points": API_POINTS}),
        "frame_times": (holdframe.frame_times, {"start": 0.0, "end": 1.0, "fps": 24.0}),
        "methods": (holdframe.methods, {}),
        "read": (holdframe.read, {"path": str(asset_wave()), "format": None}),
        "write": (
            holdframe.write,
            {"path": str(folder / "out.json"), "t": API_T, "points": API_POINTS, "fps": 12.0},
        ),
    }


def asset_wave():
    from holdframe.resources import asset

    return asset("examples/wave.json")


@settings(FUZZ, max_examples=1000)
@given(data=st.data())
def test_fuzzed_api_calls_raise_only_holdframe_error(data):
    with workdir() as folder:
        calls = api_calls(Path(folder))
        name = data.draw(st.sampled_from(sorted(calls)))
        fn, kwargs = calls[name]
        kwargs = dict(kwargs)
        for _ in range(data.draw(st.integers(1, 3))):
            key = data.draw(st.sampled_from([*kwargs, "bogus", "ease", "strength", "passes"]))
            kwargs[key] = data.draw(ODD)
        before = os.getcwd()
        os.chdir(folder)
        stdin, stdout = sys.stdin, sys.stdout
        sys.stdin = io.TextIOWrapper(io.BytesIO(b""))
        sys.stdout = io.TextIOWrapper(io.BytesIO())
        try:
            fn(**kwargs)
        except HoldframeError as exc:
            assert "\n" not in str(exc), (name, kwargs, str(exc))
        finally:
            sys.stdin, sys.stdout = stdin, stdout
            os.chdir(before)
        written = sorted(p.name for p in Path(folder).iterdir())
        allowed = {"out.json", os.path.basename(str(kwargs.get("path", "")))}
        assert set(written) <= allowed, (name, kwargs, written)


# -- issue 23: every format on extreme but valid motions -----------------------------------------
#
# Each format of the table, on motions at the edges of what a file may hold (coordinates at
# ±1e100, samples 1 ns apart, times near ±1e6 s, strange unit names, holds and still motions,
# 1-D, 3-D and 6-D poses, rigid bodies, captures), at a frame rate that keeps the frame count
# small: the output reads back in its own reader or parser, or the command is one line and
# OUT is untouched. A case a writer of io/ still fails is marked xfail with its reason.

SENTINEL_BYTES = SENTINEL.encode()
#: A known writer bug fails every run: shrinking its example would only cost time.
NO_SHRINK = (Phase.explicit, Phase.reuse, Phase.generate)


@st.composite
def extreme_motion(draw, category: str):
    """(timed-path JSON text, fps) of a valid motion at one edge of the limits."""
    count = draw(st.integers(2, 7))
    steps = draw(st.lists(st.floats(0.01, 1.0), min_size=count - 1, max_size=count - 1))
    t = np.r_[0.0, np.cumsum(steps)]
    dim = 2
    scale = 100.0
    units = {"time": "s", "space": "px"}
    extra: dict = {}
    if category == "huge coordinates":
        scale = draw(st.sampled_from([1e100, 9.9e99, 1e50, 1e15]))
    elif category == "nanosecond steps":
        t = np.arange(count) * limits.MIN_TIME_STEP * draw(st.sampled_from([1, 1, 3]))
    elif category == "far times":
        t = limits.MAX_TIME - draw(st.floats(0, 10)) - (t[-1] - t)  # ends just inside 1e6 s
        if draw(st.booleans()):
            t = -t[::-1]
    elif category == "odd units":
        units["space"] = draw(
            st.sampled_from(["\ud800", "σ", 'a"b', "x\ny", "</svg>", "*/", "%", "m" * 300, ""])
        )
    elif category == "dimensions":
        dim = draw(st.sampled_from([1, 3, 6]))
    elif category == "rigid body":
        dim = 3
        units["pose"] = "rigid-2d"
        extra["rigid_body"] = {"angle_scale": draw(st.sampled_from([1e-9, 0.5, 30.0, 1000.0]))}
    points = np.asarray(
        draw(
            st.lists(
                st.lists(st.floats(-1, 1), min_size=dim, max_size=dim),
                min_size=count,
                max_size=count,
            )
        )
    )
    if category == "still and held":
        points = (
            np.repeat(points[:1], count, axis=0)
            if draw(st.booleans())
            else np.repeat(points[: count // 2 + 1], 2, axis=0)[:count]
        )
    points = points * scale
    doc = {
        "format": "holdframe.timed-path",
        "version": 1,
        "units": units,
        "original": {"t": t.tolist(), "points": points.tolist()},
        **extra,
    }
    duration = float(t[-1] - t[0])
    frames = draw(st.integers(1, 40))
    fps = float(np.clip(frames / max(duration, 1e-9), limits.MIN_FPS, limits.MAX_FPS))
    return json.dumps(doc), fps


@st.composite
def extreme_capture(draw):
    frame_time = draw(st.sampled_from(["1e-9", "0.008333333333333333", "10", "0.1"]))
    value = st.sampled_from(["0", "1e100", "-1e100", "359.9", "-180", "1e-300", "12.5"])
    frames = draw(st.integers(2, 5))
    rows = "\n".join(" ".join(draw(value) for _ in range(9)) for _ in range(frames))
    text = BVH.split("MOTION")[0] + f"MOTION\nFrames: {frames}\nFrame Time: {frame_time}\n{rows}\n"
    duration = (frames - 1) * float(frame_time)
    fps = float(np.clip(draw(st.integers(1, 30)) / duration, limits.MIN_FPS, limits.MAX_FPS))
    return text, fps


CATEGORIES = [
    "huge coordinates",
    "nanosecond steps",
    "far times",
    "odd units",
    "dimensions",
    "rigid body",
    "still and held",
    "capture",
]
#: (format, category) → why that writer still fails it (io/ is another helper's; see report).
KNOWN_WRITER_BUGS: dict[tuple[str, str], str] = {}  # every writer holds (issue 21 fixed them)


def export_cases():
    for fmt in sorted(hio.FORMATS):
        for category in CATEGORIES:
            marks = []
            reason = KNOWN_WRITER_BUGS.get((fmt, category))
            if reason:
                marks.append(pytest.mark.xfail(strict=False, reason=reason))
            yield pytest.param(fmt, category, marks=marks, id=f"{fmt}-{category.replace(' ', '-')}")


def check_export(args: list[str], out: Path, fmt: str) -> None:
    out.write_bytes(SENTINEL_BYTES)
    status, message = run_quietly(args)
    assert "Traceback" not in message, message
    if status == 0:
        assert message == "", message
        check_reads_back(out, fmt)
        return
    assert status == 2, (args, status, message)
    assert message.startswith("holdframe: error: ") and message.count("\n") == 1, message
    assert out.read_bytes() == SENTINEL_BYTES, "OUT was touched"
    assert [p.name for p in out.parent.iterdir() if p.name.endswith(".tmp")] == []


@pytest.mark.parametrize(("fmt", "category"), list(export_cases()))
def test_every_format_on_extreme_valid_motions(fmt, category):
    examples = 2 if fmt in ("gif", "mp4") else 6  # a preview is a few hundred ms

    @settings(FUZZ, max_examples=examples, phases=NO_SHRINK)
    @given(case=extreme_capture() if category == "capture" else extreme_motion(category))
    def run(case):
        text, fps = case
        with workdir() as folder:
            source = Path(folder) / ("in.bvh" if category == "capture" else "in.json")
            source.write_text(text, encoding="utf-8", errors="surrogatepass")
            out = Path(folder) / f"out{hio.FORMATS[fmt].suffixes[0]}"
            check_export(
                ["retime", str(source), "-o", str(out), "--format", fmt, "--fps", repr(fps)],
                out,
                fmt,
            )

    run()
