"""The animator's spacing chart of a motion: where along its path each frame of the chart rate
shows the pose, for the drawing and for the result.

A timing chart draws a move as a line from key to key with a tick per in-between, spaced as
the drawings are: ticks bunched near a key are a slow-in or a slow-out, evenly spread ticks an
even move, one tick standing for many frames a hold. Here the line is the whole path, measured
by its arc length (0 at the start, 1 at the end), so the drawing's row and the result's row line
up pose for pose and their spacing can be compared at a glance. No Qt.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from holdframe.core.trajectory import FloatArray, Trajectory

#: Frames whose poses lie within this share of the path's length of the frame before rest there.
REST_SHARE = 1e-4


@dataclass(frozen=True)
class ChartRow:
    """One row of the chart.

    Attributes:
        positions: each chart frame's place along the path, 0 (start) to 1 (end).
        holds: (place, frames) of every run of two or more frames resting on one place.
        inserted: per hold, whether it is a hold an animator inserted (empty: none is).
    """

    positions: FloatArray
    holds: tuple[tuple[float, int], ...]
    inserted: tuple[bool, ...] = ()


@dataclass(frozen=True)
class SpacingChart:
    """The drawing's row, the result's row and the extremes' places along the path (0–1)."""

    original: ChartRow
    result: ChartRow
    extremes: FloatArray


def _row(positions: FloatArray) -> ChartRow:
    still = np.abs(np.diff(positions)) <= REST_SHARE
    # runs of still steps: a run of n steps is n + 1 frames resting at its first place
    edges = np.diff(np.r_[0, still.astype(np.int8), 0])
    first, after = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    places, frames = positions[first].tolist(), (after - first + 1).tolist()
    return ChartRow(positions, tuple(zip(places, frames, strict=True)))


def spacing_chart(
    original: Trajectory,
    result,
    frames: FloatArray,
    extremes: FloatArray,
    result_frames: FloatArray | None = None,
    result_holds: Sequence[tuple[float, int]] | None = None,
    result_inserted: Sequence[bool] | None = None,
) -> SpacingChart:
    """The chart of ``original`` (sampled at chart frame times ``frames``, s) and of ``result``
    (a method's result, at ``result_frames``, its own frame times: a timing edit may lengthen
    the shot; default ``frames``). ``extremes``: original times (s) of the extreme poses.
    ``result_holds``: the result's holds as (original time of the pose held, s; frames), as
    the editor counts them everywhere else; without them the result's rests are found on its
    frames as the drawing's are (a frame eased to within `REST_SHARE` of a hold counts then).
    ``result_inserted``: per result hold, whether it was inserted (`ChartRow.inserted`).

    A retiming's frames are placed by the original time they show; a method that moves poses
    off the path is measured along its own path instead."""
    arc = original.arc_length()
    total = float(arc[-1]) if len(arc) and arc[-1] > 0 else 1.0

    def place(times: FloatArray) -> FloatArray:
        return np.interp(times, original.t, arc) / total

    result_frames = frames if result_frames is None else result_frames
    warp = result.warp(result_frames) if result is not None else None
    if warp is not None:
        shown = place(warp)
    elif result is not None:
        poses = np.asarray(result.at(result_frames), dtype=np.float64)
        steps = np.linalg.norm(np.diff(poses, axis=0), axis=1)
        own = np.r_[0.0, np.cumsum(steps)]
        shown = own / (own[-1] if own[-1] > 0 else 1.0)
    else:
        shown = np.zeros(0)
    row = _row(shown)
    if result_holds is not None and warp is not None:
        flags = [False] * len(result_holds) if result_inserted is None else result_inserted
        kept = [(t, n, f) for (t, n), f in zip(result_holds, flags, strict=True) if n >= 2]
        at = place(np.array([t for t, _, _ in kept], dtype=np.float64)).tolist()
        holds = tuple(zip(at, (n for _, n, _ in kept), strict=True))
        inserted = tuple(f for _, _, f in kept) if any(f for _, _, f in kept) else ()
        row = ChartRow(row.positions, holds, inserted)
    return SpacingChart(_row(place(frames)), row, place(np.asarray(extremes, float)))
