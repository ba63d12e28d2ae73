"""The Python API's arguments, checked in one place.

Every public function of `holdframe.api` passes its arguments through these before it does
anything, so an odd argument of any kind — a string for a number, bytes or a file descriptor
for a path, complex, masked or datetime arrays, an unknown keyword — is a one-line
`HoldframeError` naming it, never a TypeError from deep inside, and every value reaches the
core as the type the core's validators expect. The ranges themselves are the core's (one
validator per value, shared with the command line and the editor); this module only decides
what an argument *is*.
"""

from __future__ import annotations

import functools
import inspect
import numbers
import os
from collections.abc import Callable
from dataclasses import fields
from decimal import Decimal
from typing import Any, TypeVar

import numpy as np

from holdframe.core.errors import HoldframeError
from holdframe.core.trajectory import FloatArray

F = TypeVar("F", bound=Callable[..., Any])


def _show(value: object) -> str:
    """A short description of an argument for a message: its type and a clipped repr."""
    text = " ".join(repr(value).split())  # one line, whatever the repr of an array makes
    if len(text) > 40:
        text = text[:37] + "..."
    return f"{type(value).__name__} {text}"


def checked(fn: F) -> F:
    """Make a call that does not fit ``fn``'s signature (a missing argument, an unknown keyword,
    too many positional ones) a `HoldframeError` naming the function, like any other odd call."""
    signature = inspect.signature(fn)

    @functools.wraps(fn)
    def call(*args: Any, **kwargs: Any) -> Any:
        try:
            signature.bind(*args, **kwargs)
        except TypeError as exc:
            raise HoldframeError(f"holdframe.{fn.__name__}: {exc}") from None
        return fn(*args, **kwargs)

    return call  # type: ignore[return-value]


# -- scalars ------------------------------------------------------------------------------------


def _real(value: object) -> float | int | None:
    """``value`` as a Python int or float if it is a real number of any kind, else None."""
    if isinstance(value, bool | np.bool_):
        return None
    if isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind in "iuf":
        value = value.item()
    if isinstance(value, numbers.Integral):
        return int(value)
    if isinstance(value, numbers.Real | Decimal):
        return float(value)
    return None


def number(value: object, name: str, *, optional: bool = False) -> float | None:
    """A real number as a float (ints, numpy scalars, fractions and decimals too); None when
    ``optional``. The range is the core's to check."""
    if value is None and optional:
        return None
    real = _real(value)
    if real is None:
        kind = "a real number" if isinstance(value, complex | np.complexfloating) else "a number"
        raise HoldframeError(f"{name}: must be {kind}, got {_show(value)}")
    try:
        return float(real)
    except OverflowError:
        raise HoldframeError(f"{name}: {str(real)[:12]}… is beyond the range of numbers") from None


def frame_rate(value: object, name: str = "fps") -> float | None:
    """A frame rate (frames per second) in the core's range, or None: named as the call's
    argument (a scene's was blamed on its first track)."""
    from holdframe.core.limits import MAX_FPS, MIN_FPS

    rate = number(value, name, optional=True)
    if rate is not None and not MIN_FPS <= rate <= MAX_FPS:
        raise HoldframeError(
            f"{name}: must be a frame rate from {MIN_FPS:g} to {MAX_FPS:g} fps, got {rate:g}"
        )
    return rate


def whole(value: object, name: str) -> int:
    """A whole number as an int (numpy integers too, and a whole float such as 2.0, as the
    command line and a file's settings take it; 2.5 is not one)."""
    real = _real(value)
    if isinstance(real, float) and real.is_integer():
        real = int(real)
    if not isinstance(real, int):
        raise HoldframeError(f"{name}: must be a whole number, got {_show(value)}")
    return real


def text(value: object, name: str, *, optional: bool = False) -> str | None:
    """A name (a format, a method): a str; None when ``optional``."""
    if value is None and optional:
        return None
    if not isinstance(value, str):
        raise HoldframeError(f"{name}: must be a name (str), got {_show(value)}")
    return value


def path(value: object, name: str = "path") -> str:
    """A file name: str, bytes (decoded as the file system does) or any os.PathLike; ``"-"``
    is stdin or stdout. A file descriptor is refused: opening it would close it on the
    caller."""
    if isinstance(value, os.PathLike):
        value = os.fspath(value)
    if isinstance(value, bytes):
        value = os.fsdecode(value)
    if not isinstance(value, str):
        hint = " (a file descriptor is not taken: reading it would close it)"
        hint = hint if _real(value) is not None else ""
        raise HoldframeError(
            f"{name}: must be a file name (str, bytes or Path), got {_show(value)}{hint}"
        )
    if not value:
        raise HoldframeError(f"{name}: is empty")
    if "\0" in value:
        raise HoldframeError(f"{name}: {value!r} contains a NUL character")
    return value


# -- arrays -------------------------------------------------------------------------------------


def _array(values: object, name: str) -> np.ndarray:
    """``values`` as a numpy array of real numbers (or datetimes), refusing what would lose
    information on the way to float64: masked entries, complex numbers, text, booleans."""
    if isinstance(values, np.ma.MaskedArray):
        mask = np.ma.getmaskarray(values)
        if mask.any():
            where = "".join(f"[{i}]" for i in np.argwhere(mask)[0])
            raise HoldframeError(
                f"{name}{where}: is masked (a missing value); drop the masked samples first"
            )
        values = np.ma.getdata(values)
    try:
        arr = np.asarray(values)
    except (TypeError, ValueError, OverflowError):
        raise HoldframeError(f"{name}: must be numbers, all rows of one length") from None
    kind = arr.dtype.kind
    if kind in "iufmM":
        return arr
    if kind == "c":
        raise HoldframeError(
            f"{name}: must be real numbers, got complex ones (for points x + iy, pass "
            "np.c_[z.real, z.imag])"
        )
    if kind == "O":  # Python objects: big ints, decimals, fractions — or anything else
        flat = arr.ravel()
        out = np.empty(flat.shape, dtype=np.float64)
        for i, item in enumerate(flat):
            real = _real(item)
            if real is None:
                raise HoldframeError(f"{name}: must be numbers, got {_show(item)}")
            try:
                out[i] = real
            except OverflowError:
                raise HoldframeError(
                    f"{name}: {str(real)[:12]}… is beyond the range of numbers"
                ) from None
        return out.reshape(arr.shape)
    names = {"b": "booleans", "U": "text", "S": "bytes", "V": "records"}
    raise HoldframeError(f"{name}: must be numbers, got {names.get(kind, arr.dtype)}")


def times(values: object, name: str = "t") -> FloatArray:
    """Sample times as float seconds. ``timedelta64`` times are converted by their unit;
    ``datetime64`` times become seconds after the first one (NaT is refused)."""
    arr = _array(values, name)
    if arr.dtype.kind in "mM":
        bad = np.flatnonzero(np.isnat(arr.reshape(-1)))
        if bad.size:
            raise HoldframeError(f"{name}[{bad[0]}]: is NaT (not a time)")
        if arr.dtype.kind == "M":
            arr = arr - arr.reshape(-1)[0] if arr.size else arr.astype("m8[s]")
        return arr / np.timedelta64(1, "s")
    return arr.astype(np.float64)


def poses(values: object, name: str = "points") -> FloatArray:
    """Poses as float space units (any real dtype; not datetimes)."""
    arr = _array(values, name)
    if arr.dtype.kind in "mM":
        raise HoldframeError(f"{name}: must be numbers, got times ({arr.dtype})")
    return arr.astype(np.float64)


def pressure(values: object, count: int, name: str = "pressure") -> FloatArray:
    """Pen pressure, one value (0–1) per take sample (``count`` of them; a column of them
    too)."""
    arr = poses(values, name)
    if arr.ndim == 2 and arr.shape[1] == 1:
        arr = arr[:, 0]
    if arr.shape != (count,):
        raise HoldframeError(
            f"{name}: must be one value per take sample ({count}), got shape {arr.shape}"
        )
    from holdframe.core.timed_path import check_pressure

    check_pressure(arr, name)
    return arr


# -- the filter's and the methods' settings ----------------------------------------------------


def filter_options(options: dict[str, Any], explicit: tuple[str, ...]) -> dict[str, Any]:
    """The further `FilterParams` fields of ``**options``, their numbers as floats; an unknown
    key is a `HoldframeError` listing the known ones. ``explicit`` are the function's own
    filter arguments (not options)."""
    from holdframe.core.bilateral import FilterParams

    known = {f.name: f for f in fields(FilterParams) if f.name not in explicit}
    out = {}
    for key, value in options.items():
        if key not in known:
            names = ", ".join(sorted(known)) or "none"
            raise HoldframeError(f"{key}: unknown option (the filter's further options: {names})")
        default = known[key].default
        out[key] = number(value, key) if isinstance(default, float) else value
    return out


def method_params(params: dict[str, Any]) -> dict[str, Any]:
    """A method's parameters by key: numbers as Python floats or ints, names as str, None for
    automatic; anything else is a `HoldframeError` (the method checks keys and ranges)."""
    out = {}
    for key, value in params.items():
        if value is None or isinstance(value, str):
            out[key] = value
            continue
        real = _real(value)
        if real is None:
            raise HoldframeError(f"{key}: must be a number or a name, got {_show(value)}")
        if isinstance(real, int) and abs(real) > 1e308:
            raise HoldframeError(f"{key}: {str(real)[:12]}… is beyond the range of numbers")
        out[key] = real
    return out
