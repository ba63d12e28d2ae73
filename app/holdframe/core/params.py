"""Parameters a user can set (a method's or a scene's): their ranges and one validator."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from holdframe.core.errors import HoldframeError


@dataclass(frozen=True)
class Param:
    """One control: a number in [minimum, maximum], or one of ``choices``.

    ``unit`` is a unit name ("s", "px/s", …), "" for none, or "space" for the motion's own space
    unit. ``auto`` allows None ("automatic", e.g. σv from the data).
    """

    key: str
    label: str
    unit: str
    default: Any
    minimum: float = 0.0
    maximum: float = 1.0
    step: float = 0.01
    decimals: int = 2
    integer: bool = False
    auto: bool = False
    choices: tuple[str, ...] = ()


def validate_params(
    owner: str, params: tuple[Param, ...], values: dict[str, Any]
) -> dict[str, Any]:
    """``values`` with defaults filled in; unknown keys and out-of-range values refused.

    Errors name ``owner.key`` and what is wrong, in one line.
    """
    if not isinstance(values, dict):
        raise HoldframeError(f"{owner}: settings must be an object, got {_repr(values)}")
    known = {p.key for p in params}
    unknown = {str(k) for k in values} - known
    if unknown:
        raise HoldframeError(f"{owner}: unknown parameter {sorted(unknown)[0]!r}")
    out = {p.key: p.default for p in params}
    for p in params:
        if p.key not in values:
            continue
        v = values[p.key]
        if p.choices:
            if v not in p.choices:
                raise HoldframeError(
                    f"{owner}.{p.key}: must be one of {list(p.choices)}, got {_repr(v)}"
                )
        elif v is None and p.auto:
            pass
        else:
            if isinstance(v, bool) or not isinstance(v, int | float):
                raise HoldframeError(f"{owner}.{p.key}: must be a number, got {_repr(v)}")
            if isinstance(v, int) and abs(v) > 1e308:
                raise HoldframeError(f"{owner}.{p.key}: {str(v)[:12]}… is out of range")
            if not math.isfinite(v):
                raise HoldframeError(f"{owner}.{p.key}: must be a finite number, got {v!r}")
            if p.integer and v != int(v):
                raise HoldframeError(f"{owner}.{p.key}: must be a whole number")
            if not p.minimum <= v <= p.maximum:
                unit = f" {p.unit}" if p.unit not in ("", "space") else ""
                raise HoldframeError(
                    f"{owner}.{p.key}: must be between {p.minimum:g} and {p.maximum:g}{unit}, "
                    f"got {_shown(v, p.minimum, p.maximum)}"
                )
            v = int(v) if p.integer else float(v)
        out[p.key] = v
    return out


def _repr(value: Any) -> str:
    """A short one-line representation of a bad value for an error message."""
    text = repr(value).replace("\n", " ")
    return text if len(text) <= 40 else text[:37] + "…"


def _shown(value: float, low: float, high: float) -> str:
    """``value`` as short as it reads, but with the digits that put it outside [low, high]
    (0.5000001 read "got 0.5" against a maximum of 0.5)."""
    text = f"{value:g}"
    if low <= float(text) <= high:
        text = repr(float(value))
    return text
