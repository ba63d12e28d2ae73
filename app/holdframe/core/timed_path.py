"""The timed-path JSON format, version 1 (see README, "File format").

    {"format": "holdframe.timed-path", "version": 1, "units": {"time": "s", "space": "px"},
     "original": {"t": [...], "points": [[x, y], ...]},
     "retimed":  {"t": [...], "points": [...], "source_t": [...]},      # optional on input
     "filter":   {"method": "animation-bilateral", "sigma_s": 0.15, "sigma_v": 12.0,
                  "passes": 1, "strength": 1.0, "ease": 0.06}}          # optional on input

Readers ignore unknown keys (so later tools can add their own), refuse a newer version, and name
the field and index of anything wrong. Writers go through `write_text_atomic`, so a failed write
never leaves a half-written file or clobbers the old one.
"""

from __future__ import annotations

import contextlib
import gc
import itertools
import json
import math
import os
import stat
import sys
import tempfile
import time
from collections.abc import Iterator
from contextvars import ContextVar
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from holdframe.core.bilateral import FilterParams, RetimeResult
from holdframe.core.errors import HoldframeError
from holdframe.core.limits import MAX_FILE_BYTES, MAX_FPS, MAX_JSON_VALUES, MAX_VALUES, MIN_FPS
from holdframe.core.methods import METHODS, MethodResult, filter_params
from holdframe.core.trajectory import FloatArray, Trajectory, check_samples, frame_times

FORMAT_NAME = "holdframe.timed-path"
#: The version of a one-motion file (a track of a scene file holds the same keys).
FORMAT_VERSION = 1
#: The newest version this reader reads: version 2 is a scene of tracks (`holdframe.scene`);
#: this reader reads a version-2 file of one track as that track.
NEWEST_VERSION = 2
#: The keys a track of a version-2 file has besides the version-1 ones.
TRACK_KEYS = ("name", "offset", "visible", "locked", "solo", "colour")
#: Longest integer literal read (digits); longer ones are far beyond the float range anyway.
MAX_INT_DIGITS = 400
#: Largest finite double: integers beyond it cannot be a coordinate or a time.
_FLOAT_MAX = sys.float_info.max


@dataclass
class TimedPath:
    """The contents of a timed-path file.

    Attributes:
        original: the recorded or generated motion.
        filter: filter settings, if the file has them.
        retimed: the retimed motion stored in the file, if any.
        source_t: ``retimed.source_t``, seconds, if any.
        pressure: pen pressure per original sample (0..1), if recorded with a tablet.
        units: time and space units, e.g. ``{"time": "s", "space": "px"}``.
        extra: top-level keys this reader does not know, kept so a re-save does not drop them.
        other_filter: the ``filter`` block of another method than the animation bilateral
            filter (``method`` and its parameters, as written), else None.
    """

    original: Trajectory
    filter: FilterParams | None = None
    retimed: Trajectory | None = None
    source_t: FloatArray | None = None
    pressure: FloatArray | None = None
    units: dict[str, str] = field(default_factory=lambda: {"time": "s", "space": "px"})
    extra: dict[str, Any] = field(default_factory=dict)
    other_filter: dict[str, Any] | None = None


# -- reading ----------------------------------------------------------------------------------


def _reject_constant(name: str) -> float:
    raise HoldframeError(f"{name} is not allowed in a timed-path file (numbers must be finite)")


def _parse_int(text: str) -> int:
    digits = len(text.lstrip("-"))
    if digits > MAX_INT_DIGITS:
        raise HoldframeError(
            f"an integer of {digits:,} digits is far beyond the range of numbers "
            f"(at most {MAX_INT_DIGITS} digits are read)"
        )
    return int(text)


def parse_json_text(text: str, source: str = "input") -> Any:
    """Parse JSON text, turning syntax errors into one-line `HoldframeError`s.

    Texts up to `FAST_PARSE_MAX_CHARS` are parsed by orjson (3× faster: 13 against 40 ms on a
    50,000-sample file) when it reads them as the standard library would; anything else — a
    larger file (on a 10⁶-sample file orjson's objects take 40 % more memory, 376 against
    270 MiB), any error, a run of 19 or more digits (orjson reads integers beyond 64 bits as
    floats; a float's shortest form has at most 17 digits) — goes
    through the standard library's parser, so values and messages are the same either way.
    """
    # what the parse will allocate, bounded before it does: every value but the first in a list
    # or object follows a comma, and every list or object opens with a bracket
    values = text.count(",") + text.count("[") + text.count("{")
    if values > MAX_JSON_VALUES:
        raise HoldframeError(
            f"{source}: holds about {values:,} JSON values, more than a motion file may "
            f"({MAX_JSON_VALUES:,})"
        )
    collecting = gc.isenabled()
    gc.disable()  # parsing makes no cycles; a collection per 700 lists made it 7× slower
    try:
        fast = _orjson_parse(text)
        if fast is not _UNPARSED:
            return fast
        return json.loads(text, parse_constant=_reject_constant, parse_int=_parse_int)
    except HoldframeError as exc:
        raise HoldframeError(f"{source}: {exc}") from None
    except json.JSONDecodeError as exc:
        if not text.strip():
            raise HoldframeError(f"{source}: is empty (no timed path in it)") from None
        if text.lstrip()[:1] == "<":  # (an SVG renamed, or on stdin)
            raise HoldframeError(
                f"{source}: this is SVG or other XML, an export Holdframe writes, not reads; "
                "give a timed-path .json (or a .bvh)"
            ) from None
        raise HoldframeError(
            f"{source}: not valid JSON ({exc.msg} at line {exc.lineno}, column {exc.colno})"
        ) from None
    except RecursionError:
        raise HoldframeError(f"{source}: JSON is nested too deeply") from None
    finally:
        if collecting:
            gc.enable()


#: Longest text (characters) parsed by orjson; longer ones by the standard library (memory).
FAST_PARSE_MAX_CHARS = 16 * 2**20
_UNPARSED = object()
_DIGITS_TO_ZERO = str.maketrans("123456789", "000000000")


def _orjson_parse(text: str) -> Any:
    """orjson's parse of ``text`` where it equals the standard library's, else `_UNPARSED`."""
    if len(text) > FAST_PARSE_MAX_CHARS or "0" * 19 in text.translate(_DIGITS_TO_ZERO):
        return _UNPARSED
    import orjson  # on first need

    try:
        return orjson.loads(text)
    except orjson.JSONDecodeError:  # the standard library's parser names what is wrong
        return _UNPARSED


def read_text(path: str | Path) -> str:
    """Read a text file (``-`` is stdin), refusing files larger than `MAX_FILE_BYTES`."""
    if str(path) == "-":
        name = "stdin"
        if sys.stdin is None:
            raise HoldframeError("stdin: is closed; give IN as a file name")
        try:
            data = sys.stdin.buffer.read(MAX_FILE_BYTES + 1)
        except OSError as exc:
            raise HoldframeError(f"stdin: could not read ({exc.strerror or exc})") from None
        except ValueError:  # a closed stream
            raise HoldframeError("stdin: is closed; give IN as a file name") from None
    else:
        name = str(path)
        try:
            size = os.path.getsize(path)
            if size > MAX_FILE_BYTES:
                raise HoldframeError(
                    f"{name}: file is {size / 2**20:.0f} MiB, larger than any timed path "
                    f"(limit {MAX_FILE_BYTES // 2**20} MiB)"
                )
            with open(path, "rb") as fh:
                data = fh.read(MAX_FILE_BYTES + 1)
        except HoldframeError:
            raise
        except FileNotFoundError:
            raise HoldframeError(f"{name}: no such file") from None
        except IsADirectoryError:
            raise HoldframeError(f"{name}: is a folder, not a file") from None
        except PermissionError:
            raise HoldframeError(f"{name}: permission denied") from None
        except OSError as exc:
            raise HoldframeError(f"{name}: could not read ({exc.strerror or exc})") from None
        except ValueError:  # e.g. a NUL byte in the name
            raise HoldframeError(f"{name!r}: not a valid file name") from None
    if len(data) > MAX_FILE_BYTES:
        limit = MAX_FILE_BYTES // 2**20
        raise HoldframeError(f"{name}: input is larger than the {limit} MiB limit")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise HoldframeError(f"{name}: not UTF-8 text (byte {exc.start})") from None


def _require(obj: dict[str, Any], key: str, where: str) -> Any:
    if key not in obj:
        raise HoldframeError(f"{where}{key}: missing")
    return obj[key]


#: Lists of numbers already converted while `same_lists_read_once` is open, by identity.
_converted: ContextVar[dict[int, tuple[list, FloatArray]] | None] = ContextVar(
    "converted", default=None
)


@contextlib.contextmanager
def same_lists_read_once() -> Iterator[None]:
    """Within: a list of numbers is converted and checked once, however often it is read (a
    version-1 file is checked as itself, then as the track of the scene it upgrades to)."""
    token = _converted.set({})
    try:
        yield
    finally:
        _converted.reset(token)


def _fast_numbers(value: list, ndim: int) -> FloatArray | None:
    """``value`` as floats when it is plainly ``ndim``-D numbers (no bools); else None, and the
    caller's element-by-element check names what is wrong."""
    known = _converted.get()
    if known is not None:
        seen = known.get(id(value))
        if seen is not None and seen[0] is value and seen[1].ndim == ndim:
            return seen[1].copy()  # each reader gets its own, as without the memo
        arr = _plain_numbers(value, ndim)
        if arr is not None:
            known[id(value)] = (value, arr)  # the list is kept, so its id is not reused
        return arr
    return _plain_numbers(value, ndim)


def _plain_numbers(value: list, ndim: int) -> FloatArray | None:
    rows = _plain_rows(value, ndim)
    if rows is not None:
        return rows
    try:
        arr = np.array(value)
    except (ValueError, OverflowError):
        return None
    if arr.ndim != ndim or arr.dtype.kind not in "iuf" or arr.size == 0:
        return None
    flat = value if ndim == 1 else itertools.chain.from_iterable(value)
    if bool in set(map(type, flat)):
        return None
    return arr.astype(np.float64, copy=False)


def _plain_rows(value: list, ndim: int) -> FloatArray | None:
    """`_plain_numbers` of JSON's lists — of numbers, or of rows of as many numbers — read
    straight into an array (twice as fast as ``np.array`` discovering the shape); None for
    anything else, which ``np.array`` then sorts out."""
    if not value:
        return None
    if ndim == 1:
        width = 1
    else:
        if ndim != 2 or set(map(type, value)) != {list}:
            return None
        widths = set(map(len, value))
        if len(widths) != 1:
            return None
        (width,) = widths
    numbers = (lambda: value) if ndim == 1 else (lambda: itertools.chain.from_iterable(value))
    if width == 0 or not set(map(type, numbers())) <= {float, int}:
        return None  # (booleans are their own type)
    try:
        flat = np.fromiter(numbers(), np.float64, len(value) * width)
    except (OverflowError, ValueError, TypeError):
        return None
    return flat.reshape(-1, width) if ndim == 2 else flat


def _number_list(value: Any, where: str) -> FloatArray:
    if not isinstance(value, list):
        raise HoldframeError(f"{where}: must be a list of numbers")
    fast = _fast_numbers(value, 1)
    if fast is not None:
        return fast
    for i, v in enumerate(value):
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise HoldframeError(f"{where}[{i}]: must be a number, got {json.dumps(v)[:40]}")
        if isinstance(v, int) and not -_FLOAT_MAX <= v <= _FLOAT_MAX:
            raise HoldframeError(f"{where}[{i}]: {_short(v)} is beyond the range of numbers")
    return np.asarray(value, dtype=np.float64)


def _short(v: int) -> str:
    text = str(v)
    return text if len(text) <= 20 else f"{text[:8]}…({len(text)} digits)"


def _point_rows(value: Any, where: str) -> FloatArray:
    if not isinstance(value, list):
        raise HoldframeError(f"{where}: must be a list of points")
    if not value:
        return np.zeros((0, 1))
    fast = _fast_numbers(value, 2)
    if fast is not None and fast.shape[1] > 0:
        return fast
    dim = None
    for i, row in enumerate(value):
        if not isinstance(row, list) or not row:
            raise HoldframeError(f"{where}[{i}]: must be a non-empty list of numbers")
        if dim is None:
            dim = len(row)
        elif len(row) != dim:
            raise HoldframeError(
                f"{where}[{i}]: has {len(row)} coordinates but {where}[0] has {dim}"
            )
        for j, v in enumerate(row):
            if isinstance(v, bool) or not isinstance(v, int | float):
                raise HoldframeError(
                    f"{where}[{i}][{j}]: must be a number, got {json.dumps(v)[:40]}"
                )
            if isinstance(v, int) and not -_FLOAT_MAX <= v <= _FLOAT_MAX:
                raise HoldframeError(
                    f"{where}[{i}][{j}]: {_short(v)} is beyond the range of numbers"
                )
    return np.asarray(value, dtype=np.float64)


def check_value_count(count: int, what: str) -> None:
    """Refuse a motion file of more than `MAX_VALUES` numbers (the memory budget)."""
    if count > MAX_VALUES:
        raise HoldframeError(
            f"{what} would hold {count:,} numbers, more than a motion file may "
            f"({MAX_VALUES:,}); use fewer samples or a lower frame rate"
        )


def _count_numbers(obj: Any) -> int:
    """How many numbers the ``t``, ``points`` and ``source_t`` lists of ``obj`` hold (cheaply)."""
    if not isinstance(obj, dict):
        return 0
    count = 0
    for key in ("t", "source_t", "pressure"):
        if isinstance(obj.get(key), list):
            count += len(obj[key])
    points = obj.get("points")
    if isinstance(points, list) and points and isinstance(points[0], list):
        count += len(points) * len(points[0])
    return count


def _trajectory(obj: Any, name: str) -> tuple[Trajectory, dict[str, Any]]:
    if not isinstance(obj, dict):
        raise HoldframeError(f"{name}: must be an object with 't' and 'points'")
    t = _number_list(_require(obj, "t", name + "."), name + ".t")
    p = _point_rows(_require(obj, "points", name + "."), name + ".points")
    check_samples(t, p, name)
    return Trajectory(t, p, field=name), obj


def _filter_params(obj: Any) -> FilterParams | None:
    """The animation bilateral filter's settings; None for another known method's.

    A ``filter`` without ``ease`` was written before the ease existed: it means ease 0, the
    filter it was made with, so the file replays as it did. Likewise a ``filter`` without
    ``exaggeration``, ``accent`` or ``ends`` was written before cartoon timing: 0, 0 and
    "continue", the timing it was made with. Every Holdframe wrote ``sigma_s``, ``sigma_v``,
    ``passes`` and ``strength`` together: a block without one of them was written by hand
    (``{"sigma_s": 0.3}``), and what it leaves out has today's defaults.
    """
    if not isinstance(obj, dict):
        raise HoldframeError("filter: must be an object")
    method = obj.get("method", "animation-bilateral")
    if not isinstance(method, str):
        raise HoldframeError(
            f"filter.method: must be a method's name, got {json.dumps(method)[:60]}"
        )
    if method in METHODS and method != "animation-bilateral":
        return None
    if method != "animation-bilateral":
        raise HoldframeError(f"filter.method: unknown method {json.dumps(method)[:60]}")
    kwargs: dict[str, Any] = {}
    for key in ("sigma_s", "passes", "strength"):
        if key in obj:
            kwargs[key] = obj[key]
    written = all(key in obj for key in ("sigma_s", "sigma_v", "passes", "strength"))
    then = {"ease": 0.0, "exaggeration": 0.0, "accent": 0.0, "ends": "continue"}
    for key, before in then.items():
        if key in obj or written:
            kwargs[key] = obj.get(key, before)
    sigma_v = obj.get("sigma_v")
    if obj.get("sigma_v_auto") is True and sigma_v not in (None, "auto"):
        # (the automatic σv it had: a σv still, checked as the schema checks it)
        try:
            FilterParams(sigma_v=sigma_v)
        except HoldframeError as exc:
            raise HoldframeError(f"filter.{exc}") from None
    if obj.get("sigma_v_auto") is True or sigma_v in (None, "auto"):
        kwargs["sigma_v"] = None
    else:
        kwargs["sigma_v"] = sigma_v
    try:
        return FilterParams(**kwargs)
    except HoldframeError as exc:
        raise HoldframeError(f"filter.{exc}") from None


def check_pressure(pressure: FloatArray, where: str) -> None:
    """Refuse (one-line `HoldframeError`) pen pressure outside 0–1, naming the first value
    (``where[i]``): a file's and the API's alike."""
    bad = np.flatnonzero(~((pressure >= 0.0) & (pressure <= 1.0)))
    if bad.size:
        raise HoldframeError(
            f"{where}[{bad[0]}]: must be between 0 and 1, got {pressure[bad[0]]:g}"
        )


def whole_version(version: Any) -> Any:
    """A file's ``version`` as an int when it is a whole number written as a float (``1.0``,
    as some writers give it); anything else as it is, for the caller to check."""
    if isinstance(version, float) and version.is_integer():
        return int(version)
    return version


def timed_path_from_json(data: Any) -> TimedPath:
    """Validate parsed JSON ``data`` and build a `TimedPath`; errors name the field at fault."""
    if not isinstance(data, dict):
        raise HoldframeError("top level: must be a JSON object")
    if "format" not in data and "layers" in data and "v" in data:  # (known by its content:
        raise HoldframeError(  # renamed, or on stdin)
            "this is a Lottie animation, an export Holdframe writes, not reads; give a "
            "timed-path .json (or a .bvh)"
        )
    fmt = _require(data, "format", "")
    if fmt != FORMAT_NAME:
        raise HoldframeError(f"format: expected {FORMAT_NAME!r}, got {json.dumps(fmt)[:60]}")
    version = whole_version(_require(data, "version", ""))
    if isinstance(version, bool) or not isinstance(version, int):
        raise HoldframeError(f"version: must be a whole number, got {json.dumps(version)[:40]}")
    if version > NEWEST_VERSION:
        raise HoldframeError(
            f"version: file is version {version}, newer than this Holdframe reads "
            f"(up to {NEWEST_VERSION}); update Holdframe"
        )
    if version < 1:
        raise HoldframeError(f"version: must be 1 or more, got {version}")
    if version == 2:
        return timed_path_from_json(only_track(data))
    units = data.get("units", {"time": "s", "space": "px"})
    if not isinstance(units, dict) or not all(isinstance(v, str) for v in units.values()):
        raise HoldframeError("units: must be an object of unit names")
    if units.get("time", "s") != "s":
        raise HoldframeError(f"units.time: only seconds ('s') are supported, got {units['time']!r}")
    check_value_count(
        _count_numbers(data.get("original")) + _count_numbers(data.get("retimed")), "the file"
    )
    original, original_obj = _trajectory(_require(data, "original", ""), "original")
    doc = TimedPath(original=original, units=dict(units))
    if "pressure" in original_obj:
        pressure = _number_list(original_obj["pressure"], "original.pressure")
        if len(pressure) != len(original):
            raise HoldframeError(
                f"original.pressure: has {len(pressure)} values but original.t has {len(original)}"
            )
        check_pressure(pressure, "original.pressure")
        doc.pressure = pressure
    if "filter" in data:
        doc.filter = _filter_params(data["filter"])
        if doc.filter is None:  # another known method's settings
            doc.other_filter = dict(data["filter"])
    if "retimed" in data:
        retimed, obj = _trajectory(data["retimed"], "retimed")
        if retimed.dim != original.dim:
            raise HoldframeError(
                f"retimed.points: have {retimed.dim} coordinates but original has {original.dim}"
            )
        if "source_t" in obj:
            src = _number_list(obj["source_t"], "retimed.source_t")
            if len(src) != len(retimed):
                raise HoldframeError(
                    f"retimed.source_t: has {len(src)} times but retimed.t has {len(retimed)}"
                )
            bad = np.flatnonzero(~np.isfinite(src))
            if bad.size:
                raise HoldframeError(f"retimed.source_t[{bad[0]}]: must be finite")
            doc.source_t = src
        if "fps" in obj:  # (the fixed rate it was exported at: a rate, as the schema says)
            fps = obj["fps"]
            if (
                isinstance(fps, bool)
                or not isinstance(fps, int | float)
                or not (MIN_FPS <= fps <= MAX_FPS)
            ):
                raise HoldframeError(
                    f"retimed.fps: must be a frame rate from {MIN_FPS:g} to {MAX_FPS:g}, got "
                    f"{str(fps)[:40]!r}"
                )
        doc.retimed = retimed
    known = {"format", "version", "units", "original", "retimed", "filter"}
    doc.extra = {k: v for k, v in data.items() if k not in known}
    return doc


def only_track(data: dict[str, Any]) -> dict[str, Any]:
    """A version-2 file of exactly one track as the version-1 object of that track (the scene's
    chart rate goes into its ``timing``); `HoldframeError` for any other number of tracks."""
    tracks = data.get("tracks")
    if not isinstance(tracks, list) or not tracks:
        raise HoldframeError("tracks: must be a list of at least one track")
    if len(tracks) != 1:
        raise HoldframeError(
            f"tracks: this file is a scene of {len(tracks)} tracks; read it as a scene "
            "(holdframe.read_scene, or holdframe retime, which retimes every track)"
        )
    track = tracks[0]
    if not isinstance(track, dict):
        raise HoldframeError("tracks[0]: must be an object")
    body = {k: v for k, v in track.items() if k not in TRACK_KEYS}
    if "chart_fps" in data and isinstance(body.get("timing", {}), dict):
        body["timing"] = {**body.get("timing", {}), "chart_fps": data["chart_fps"]}
    return {"format": FORMAT_NAME, "version": FORMAT_VERSION, **body}


def load_timed_path(path: str | Path) -> TimedPath:
    """Read and validate a timed-path file (``-`` reads stdin)."""
    name = "stdin" if str(path) == "-" else str(path)
    return timed_path_from_json(parse_json_text(read_text(path), name))


# -- writing ----------------------------------------------------------------------------------


def filter_json(params: FilterParams, auto_sigma_v: bool = False) -> dict[str, Any]:
    """The ``filter`` object for ``params`` (σv must be resolved to a number)."""
    out: dict[str, Any] = {
        "method": "animation-bilateral",
        "sigma_s": float(params.sigma_s),
        "sigma_v": None if params.sigma_v is None else float(params.sigma_v),
        "passes": int(params.passes),
        "strength": float(params.strength),
        "ease": float(params.ease),
        "exaggeration": float(params.exaggeration),
        "accent": float(params.accent),
        "ends": str(params.ends),
    }
    if out["sigma_v"] is None:
        out["sigma_v"] = "auto"
    if auto_sigma_v:
        out["sigma_v_auto"] = True
    return out


def _filter_of(result: RetimeResult | MethodResult, auto_sigma_v: bool) -> dict[str, Any]:
    if isinstance(result, RetimeResult):
        return filter_json(result.params, auto_sigma_v)
    if result.name == "animation-bilateral":
        return filter_json(filter_params(result.params), auto_sigma_v)
    return {"method": result.name, **result.params}


def check_output_budget(
    original: Trajectory, retimed: bool = True, fps: float | None = None, pressure: bool = False
) -> None:
    """Refuse up front (`HoldframeError`) a timed-path output beyond the memory budget
    `MAX_VALUES`: ``original``, plus a retimed motion at its times or at ``fps``."""
    count = len(original) * (original.dim + 1) + (len(original) if pressure else 0)
    if retimed:
        if fps is None:
            frames = len(original)
        else:
            # checks the rate and the budget of the frames alone before counting them
            frames = len(frame_times(original.start, original.end, fps, original.dim + 2))
        count += frames * (original.dim + 2)
    check_value_count(count, "the output")


def timed_path_json(
    original: Trajectory,
    result: RetimeResult | MethodResult | None = None,
    *,
    fps: float | None = None,
    auto_sigma_v: bool = False,
    units: dict[str, str] | None = None,
    extra: dict[str, Any] | None = None,
    pressure: FloatArray | None = None,
    arrays: bool = False,
) -> dict[str, Any]:
    """Build the JSON object of a timed-path file.

    ``arrays=True`` keeps the times and points as numpy arrays (for `encode`, which writes them
    without a Python object per number: a third of the memory on large motions); otherwise they
    are lists, a plain JSON object.

    With ``result`` (the animation bilateral filter's, or any method's), ``retimed`` and
    ``filter`` are included; ``retimed.source_t`` only for methods that retime (the others move
    poses off the path, so no original time shows). ``fps`` samples ``retimed`` at exactly that
    many frames per second from the first to the last time instead of at the original times.
    """
    check_output_budget(original, result is not None, fps, pressure is not None)

    def listed(values: FloatArray) -> FloatArray | list:
        return np.asarray(values, dtype=np.float64) if arrays else values.tolist()

    data: dict[str, Any] = {
        "format": FORMAT_NAME,
        "version": FORMAT_VERSION,
        "units": dict(units or {"time": "s", "space": "px"}),
        "original": {"t": listed(original.t), "points": listed(original.points)},
    }
    if pressure is not None:
        data["original"]["pressure"] = listed(np.asarray(pressure, dtype=float))
    if result is not None:
        if fps is None:  # the result's own times (a timing edit may have moved its end)
            times, points, src = result.motion.t, result.motion.points, result.source_t
        else:
            end = float(result.grid_t[-1])  # the result's last time, not the original's
            times = frame_times(original.start, end, fps, original.dim + 2)
            points, src = result.at(times), result.warp(times)
        data["retimed"] = {"t": listed(times), "points": listed(points)}
        if src is not None:
            data["retimed"]["source_t"] = listed(np.asarray(src, dtype=float))
        if fps is not None:
            data["retimed"]["fps"] = float(fps)
        data["filter"] = _filter_of(result, auto_sigma_v)
    for key, value in (extra or {}).items():
        data.setdefault(key, value)
    return data


def dumps(data: dict[str, Any]) -> str:
    """Serialise a timed-path object as JSON text; refuses NaN and infinity (`HoldframeError`)."""
    return encode(data).decode("utf-8")


def encode(data: dict[str, Any]) -> bytes:
    """Serialise a timed-path object as UTF-8 JSON bytes, one line; refuses NaN and infinity.

    Numbers are written in their shortest form that reads back exactly (orjson's, like Python's
    ``repr``). See `encode_chunks`.
    """
    return b"".join(encode_chunks(data))


def encode_chunks(data: dict[str, Any]) -> Iterator[bytes]:
    """`encode`, as pieces of at most a few thousand numbers each (joined, the same bytes).

    Writing the pieces as they come keeps no second copy of a large file in memory, and short
    encoder calls (each holds the GIL) let the GUI thread run while another thread encodes an
    autosave. A non-finite number is a `HoldframeError` when it is reached.
    """
    try:
        yield from _chunks(data)
        yield b"\n"
    except ValueError as exc:
        raise HoldframeError(f"cannot write a number that is not finite ({exc})") from None
    except RecursionError:
        raise HoldframeError("cannot write values nested this deeply") from None


#: Elements of a list encoded per call of the encoder (see `encode_chunks`).
_ENCODE_SLICE = 2048


def _chunks(value: Any) -> Iterator[bytes]:
    if isinstance(value, np.ndarray):
        yield from _array_chunks(value)
    elif isinstance(value, dict) and len(value) > _ENCODE_SLICE:  # an extra key's big object
        members = iter(value.items())
        yield b"{"
        sep = b""
        while piece := list(itertools.islice(members, _ENCODE_SLICE)):
            yield sep + _members(piece)
            sep = b","
        yield b"}"
    elif isinstance(value, dict):
        yield b"{"
        for i, (k, v) in enumerate(value.items()):
            yield (b"," if i else b"") + _encode_leaf(str(k)) + b":"
            yield from _chunks(v)
        yield b"}"
    elif isinstance(value, list) and value:
        first = value[0]
        row = len(first) if isinstance(first, list) and first else 1
        step = max(1, _ENCODE_SLICE // row)  # rows of a table: a slice of ~2048 numbers
        yield b"["
        for i in range(0, len(value), step):
            yield (b"," if i else b"") + _elements(value[i : i + step])
        yield b"]"
    else:
        yield _encode_leaf(value)


def _members(items: list[tuple[Any, Any]]) -> bytes:
    """Some members of an object as JSON, comma-separated: one encoder call (see `_elements`),
    or member by member where a numpy array is inside."""
    plain = _plain(dict(items))
    if plain is not None:
        return plain[1:-1]
    return b",".join(_encode_leaf(str(k)) + b":" + b"".join(_chunks(v)) for k, v in items)


def _plain(value: Any) -> bytes | None:
    """``value`` by the standard library's C encoder (it refuses NaN itself), or None when
    it holds what that encoder cannot write (a numpy array)."""
    try:
        text = json.dumps(value, allow_nan=False, separators=(",", ":"), ensure_ascii=False)
    except TypeError:
        return None
    try:
        return text.encode("utf-8")
    except UnicodeEncodeError:  # a lone surrogate: escaped, so the file is UTF-8 and reads back
        return json.dumps(value, allow_nan=False, separators=(",", ":")).encode("ascii")


def _elements(items: list) -> bytes:
    """A slice of a list's elements as JSON, comma-separated, in one encoder call: numbers
    and rows of numbers by orjson, other plain values (an extra key's lists and objects) by the
    standard library's C encoder, which refuses NaN itself. No Python step per element, so a
    list of millions of empty lists costs what their text does."""
    try:
        kind = np.asarray(items).dtype.kind
    except (ValueError, OverflowError):  # ragged rows, integers beyond 64 bits
        kind = "O"
    if kind in "iuf":
        return _encode_leaf(items)[1:-1]
    plain = _plain(items)
    if plain is not None:
        return plain[1:-1]
    return b",".join(b"".join(_chunks(v)) for v in items)  # a numpy array inside


def _array_chunks(values: FloatArray) -> Iterator[bytes]:
    """A float array as JSON numbers (rows as lists), a slice at a time, refusing non-finite."""
    import orjson  # on first need

    if not np.isfinite(values).all():
        raise ValueError(f"{values[~np.isfinite(values)].flat[0]!r}")
    flat = np.ascontiguousarray(values, dtype=np.float64)
    step = max(1, _ENCODE_SLICE // max(int(np.prod(flat.shape[1:])), 1))
    yield b"["
    for i in range(0, len(flat), step):
        piece = orjson.dumps(flat[i : i + step], option=orjson.OPT_SERIALIZE_NUMPY)[1:-1]
        yield (b"," if i else b"") + piece
    yield b"]"


def _encode_leaf(value: Any) -> bytes:
    """One JSON value without dicts inside (numbers, strings, lists of them)."""
    import orjson  # on first need

    _check_finite(value)
    try:
        return orjson.dumps(value)
    except (orjson.JSONEncodeError, TypeError):  # integers beyond 64 bits, exotic types
        return json.dumps(value, allow_nan=False, separators=(",", ":")).encode("utf-8")


def _check_finite(value: Any) -> None:
    """orjson writes NaN and infinity as null; a timed path must never hold them."""
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ValueError(f"{value!r}")
    elif isinstance(value, list) and value:
        try:
            numbers = np.asarray(value, dtype=np.float64)
        except (TypeError, ValueError, OverflowError):
            for v in value:
                _check_finite(v)
            return
        if not np.isfinite(numbers).all():
            raise ValueError(f"{numbers[~np.isfinite(numbers)].flat[0]!r}")


def write_json_atomic(path: str | Path, data: dict[str, Any]) -> None:
    """`encode` ``data`` and write it with the promises of `write_text_atomic`.

    A file is written piece by piece as it is encoded (no whole copy in memory); past
    `MAX_FILE_BYTES` the write stops and the file is left as it was.
    """
    if str(path) == "-":
        _write_checked(path, encode(data))
        return
    written = 0
    with atomic_file(path) as tmp, open(tmp, "wb") as fh:
        for chunk in encode_chunks(data):
            written += len(chunk)
            if written > MAX_FILE_BYTES:
                raise _too_large(path, written, more=True)
            fh.write(chunk)


#: Temporaries are named ``.<OUT name, shortened>.<pid>.<random>.tmp`` next to OUT.
_TMP_NAME_CHARS = 80
#: A leftover temporary without a readable owner is removed once it is this old, seconds.
_STALE_SECONDS = 600.0


def refuse_folder_name(path: str | Path) -> None:
    """A `HoldframeError` for an output name ending in a slash: it names a folder, not a file
    (said as such, rather than as a suffix no format has)."""
    if str(path).endswith(("/", os.sep)) and str(path) != "/":
        raise HoldframeError(f"{path}: names a folder (it ends with /); give a file name")


def write_text_atomic(path: str | Path, text: str) -> None:
    """Write ``text`` to ``path`` atomically: a temporary file in the same folder, then rename.

    ``-`` writes to stdout; a closed pipe or a full device there is a `HoldframeError`, never a
    silent truncation. A symbolic link is written through (its target is replaced, the link
    stays); a FIFO, a device or a socket is refused, since replacing it would destroy it and
    writing into it could not be atomic. On any failure the temporary file is removed and
    ``path`` is left as it was (absent, or with its old contents). Leftover temporaries of
    earlier runs that were killed are removed. Output larger than the readers accept
    (`MAX_FILE_BYTES`) is refused, so every file written reads back.
    """
    _write_checked(path, text.encode("utf-8"))


def _write_checked(path: str | Path, data: bytes) -> None:
    """Write ``data`` atomically unless it is larger than Holdframe reads back."""
    if len(data) > MAX_FILE_BYTES:
        raise _too_large(path, len(data))
    write_bytes_atomic(path, data)


def _too_large(path: str | Path, size: int, more: bool = False) -> HoldframeError:
    return HoldframeError(
        f"{'stdout' if str(path) == '-' else path}: the output would be "
        f"{'more than ' if more else ''}{size / 2**20:,.0f} MiB, more than Holdframe reads back "
        f"({MAX_FILE_BYTES // 2**20} MiB)"
    )


def write_bytes_atomic(path: str | Path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically, with the promises of `write_text_atomic`."""
    if str(path) == "-":
        write_stdout(data)
        return
    with atomic_file(path) as tmp, open(tmp, "wb") as fh:
        fh.write(data)


@contextlib.contextmanager
def atomic_file(path: str | Path) -> Iterator[Path]:
    """A temporary file beside ``path`` for a writer (an encoder, ffmpeg) to fill.

    When the block ends without an error the temporary is synced to disk and renamed onto
    ``path`` (a symlink's target); on any error, or an interrupt, it is removed and ``path`` is
    left as it was. Special files are refused and leftovers of killed runs removed, as in
    `write_text_atomic`.
    """
    target = _regular_target(Path(path))
    remove_stale_temporaries(target)
    try:
        fd, tmp = tempfile.mkstemp(
            prefix=f".{target.name[:_TMP_NAME_CHARS]}.{os.getpid()}.",
            suffix=".tmp",
            dir=target.parent,
        )
    except PermissionError:
        raise HoldframeError(f"{path}: permission denied") from None
    except OSError as exc:
        raise HoldframeError(f"{path}: could not write ({exc.strerror or exc})") from None
    os.close(fd)
    try:
        os.chmod(tmp, _mode_for(target))
        yield Path(tmp)
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, target)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        if isinstance(exc, PermissionError):
            raise HoldframeError(f"{path}: permission denied") from None
        if isinstance(exc, OSError):
            raise HoldframeError(f"{path}: could not write ({exc.strerror or exc})") from None
        raise


def _regular_target(path: Path) -> Path:
    """The file a write to ``path`` replaces: a symlink's final target; refuses special files."""
    if "\0" in str(path):
        raise HoldframeError(f"{str(path)!r}: not a valid file name")
    real = Path(os.path.realpath(path)) if path.is_symlink() else path
    try:
        info: os.stat_result | None = os.stat(real)
    except FileNotFoundError:
        info = None  # a new file (or a dangling link: its target is created)
    except OSError as exc:
        raise HoldframeError(f"{path}: cannot write there ({exc.strerror or exc})") from None
    if info is not None:
        if stat.S_ISDIR(info.st_mode):
            raise HoldframeError(f"{path}: is a folder, not a file")
        if not stat.S_ISREG(info.st_mode):
            kind = (
                "a FIFO"
                if stat.S_ISFIFO(info.st_mode)
                else "a socket"
                if stat.S_ISSOCK(info.st_mode)
                else "a device"
            )
            raise HoldframeError(
                f"{path}: is {kind}, not a regular file; Holdframe only writes files "
                "(use -o - and redirect to write into it)"
            )
    folder = real.parent if str(real.parent) else Path(".")
    if not folder.is_dir():
        raise HoldframeError(f"{path}: folder {folder} does not exist")
    return real


def remove_stale_temporaries(target: Path) -> list[Path]:
    """Remove temporaries of earlier writes to ``target`` whose process is gone (a kill).

    A temporary names its writer's process id, so one of a write still running elsewhere is left
    alone; one without a readable id is removed once it is `_STALE_SECONDS` old. Returns the
    removed paths.
    """
    folder = target.parent if str(target.parent) else Path(".")
    prefix = f".{target.name[:_TMP_NAME_CHARS]}."
    removed: list[Path] = []
    try:
        names = [n for n in os.listdir(folder) if n.startswith(prefix) and n.endswith(".tmp")]
    except OSError:
        return removed
    for name in names:
        middle = name[len(prefix) : -len(".tmp")]
        pid_text = middle.split(".", 1)[0]
        leftover = folder / name
        if pid_text.isdigit() and "." in middle:
            pid = int(pid_text)
            if pid == os.getpid() or _alive(pid):
                continue
        else:
            try:
                if time.time() - leftover.stat().st_mtime < _STALE_SECONDS:
                    continue
            except OSError:
                continue
        with contextlib.suppress(OSError):
            leftover.unlink()
            removed.append(leftover)
    return removed


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError, OSError):
        return True
    return True


def write_stdout(data: bytes) -> None:
    """Write all of ``data`` to stdout and flush; a closed pipe, a full device or a closed stdout
    is a `HoldframeError` naming how much was written, never a silent truncation.

    A large write to a pipe can return early (only part written) when the reader goes away, so
    every return value is checked and the rest is written again until done or refused.
    """
    out = sys.stdout
    if out is None:
        raise HoldframeError("stdout: is closed; give -o a file name")
    written = 0
    try:
        out.flush()
        buffer = getattr(out, "buffer", None)
        if buffer is None:  # a text stream without bytes underneath (tests, IDEs)
            out.write(data.decode("utf-8"))
            out.flush()
            return
        view = memoryview(data)
        while written < len(data):
            count = buffer.write(view[written:])
            if not count:
                raise BrokenPipeError
            written += count
        buffer.flush()
    except BrokenPipeError:
        _silence_stdout()
        raise HoldframeError(
            f"stdout: the reader closed the pipe after {written:,} of {len(data):,} bytes"
        ) from None
    except OSError as exc:
        _silence_stdout()
        raise HoldframeError(
            f"stdout: could not write ({exc.strerror or exc}) after {written:,} of "
            f"{len(data):,} bytes"
        ) from None
    except ValueError:  # I/O on a closed file
        raise HoldframeError("stdout: is closed; give -o a file name") from None


def _silence_stdout() -> None:
    """After a failed write, point stdout at /dev/null so the exit flush does not fail again."""
    with contextlib.suppress(Exception):
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)


def _mode_for(target: Path) -> int:
    """Keep an existing file's permissions; a new file gets the usual ones (0666 less umask)."""
    try:
        return target.stat().st_mode & 0o7777
    except FileNotFoundError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask


def save_timed_path(path: str | Path, data: dict[str, Any]) -> None:
    """Serialise and atomically write a timed-path object."""
    write_json_atomic(path, data)
