"""Direct timing: hold weights, inserted holds and pinned frames on top of a warp.

The filter makes a warp t'(t): output time t (seconds) → the original time whose pose is shown.
An animator then times it by hand, pose by pose. The hold edits are one *output-time remap*
h (new output time → old output time), the pins a second one g on top, and the edited warp is
t''(t) = t'(h(g(t))):

* a **hold** is a run of output time in which the result rests near an extreme pose (its speed
  along the path — the path with hand tremor smoothed out — stays under `HOLD_SPEED_FRACTION`
  of the original's typical moving speed);
* a **hold weight** w scales that run: weight 2 holds it twice as long, weight 0 removes it —
  the motion then passes through the pose without stopping, its speed going evenly from the
  pace it arrives at to the pace it leaves at (no hitch); a weight between keeps that share of
  the time the hold and its eases take (0.5: about half), blending the two. An
  extreme the result passes without resting is held for (w − 1) · `EXTREME_HOLD_FRAMES`
  frames when w > 1;
* an **inserted hold** of N frames shows one picked pose on exactly N frames of the chart rate;
* a **pin** makes the frame at output time tₚ show the pose at original time sₚ.

Timing edits change the shot's length by the time they add or take (rounded to whole chart
frames, so every hold after an edit keeps its frames), and every move keeps its spacing
(P13). With ``keep_duration`` the moves give or take that time instead, each played evenly
faster or slower. Because h and g and t' are non-decreasing and fix both ends of their ranges,
t'' never runs backwards, keeps the first and last pose, and shows only original poses.

Edits name what they change by original times, which depend only on the drawn motion: a
weight names the hold whose shown original times contain it (or the nearest extreme within
`NAME_TOLERANCE`). `check_edits` says, in one line, which entry names nothing.
"""

from __future__ import annotations

import bisect
import itertools
import math
import weakref
from dataclasses import asdict, dataclass, field, replace

import numpy as np
from numpy.typing import NDArray

from holdframe.core.errors import HoldframeError
from holdframe.core.limits import MAX_TIME, MIN_CHART_FPS
from holdframe.core.trajectory import CHART_FPS, FloatArray, Trajectory

#: A result rests where its speed along the path is below this share of the typical speed.
HOLD_SPEED_FRACTION = 0.05
#: A rest shown on at least this many chart frames is a hold (a solid diamond, "hold" in
#: `hold_list`); on fewer — a pose on one frame, as every in-between is — the result passes
#: its extreme (hollow, "extreme"), as the spacing chart counts (runs of two or more frames).
HOLD_MIN_FRAMES = 2


def rests(frames: int) -> bool:
    """Whether a hold of ``frames`` chart frames shows as a hold (`HOLD_MIN_FRAMES`)."""
    return frames >= HOLD_MIN_FRAMES


#: Hold weights a user may set: 0 = no hold, 1 = as the filter makes it, 3 = three times as long.
MIN_HOLD_WEIGHT = 0.0
MAX_HOLD_WEIGHT = 3.0
#: An extreme the filter passes without resting gets a hold of this many chart frames per unit
#: of weight above 1 (so weight 3 holds it for 8 frames); at or below 1 it stays a passing pose.
EXTREME_HOLD_FRAMES = 4
#: Most frames one inserted hold may last.
MAX_INSERTED_FRAMES = 10_000
#: With ``keep_duration``, the moves are never played more than this many times faster.
MAX_KEEP_SQUEEZE = 1.25
#: Knots of the pin remap closer than this share of the duration are one knot.
KNOT_GAP = 1e-7
#: Chart rates (frames per second) the editor offers; any positive rate works in the core.
CHART_RATES = (12.0, 24.0, 25.0, 30.0, 60.0)
#: A weight names the nearest extreme within this many seconds when no hold contains its time.
NAME_TOLERANCE = 0.05
#: A hold removed by weight < 1 takes its slow-in and slow-out with it: the stretch of output
#: time before and after it that moves slower than this share of the nearby pace …
PASS_PACE = 0.7
#: … but at most this many seconds on each side (and never past halfway to the next hold).
PASS_REACH = 0.3
#: Hand tremor is smoothed out of the speeds that find holds with a Gaussian of this width (s).
TREMOR_SIGMA = 0.015


@dataclass(frozen=True)
class Hold:
    """A hold of a retimed motion.

    Attributes:
        source: original time (s) of the extreme pose the hold rests at.
        start, end: output times (s) of the run in which the result rests there; equal when the
            result passes the extreme without resting.
        weight: the weight the timing edits give it (1: none; see `weight_targets`).
        inserted: whether a timing edit inserted it (``TimingEdits.inserted``): no weight
            names it (its pose may be passed elsewhere without a hold).
    """

    source: float
    start: float
    end: float
    weight: float = 1.0
    inserted: bool = False

    @property
    def length(self) -> float:
        """Seconds."""
        return self.end - self.start


@dataclass(frozen=True)
class TimingEdits:
    """The animator's edits, all in seconds; part of the document and of the file format.

    Attributes:
        weights: (original time naming a hold or extreme, hold weight) pairs. A hold is named by
            any original time it shows (or its extreme's, within `NAME_TOLERANCE`), which
            depends only on the drawn motion, so weights survive any change of the filter's
            controls.
        inserted: (original time of the held pose, frames at the chart rate) pairs.
        pins: (output time of a frame, original time whose pose it shows) pairs.
        keep_duration: the shot keeps its length: the moves give the time the holds take (and
            take the time they give). Off, the shot grows and shrinks with its holds.
    """

    weights: tuple[tuple[float, float], ...] = ()
    inserted: tuple[tuple[float, int], ...] = ()
    pins: tuple[tuple[float, float], ...] = field(default=())
    keep_duration: bool = False

    def __post_init__(self) -> None:
        for source, weight in self.weights:
            _check_finite("timing.weights", source)
            if not MIN_HOLD_WEIGHT <= weight <= MAX_HOLD_WEIGHT:
                raise HoldframeError(
                    f"timing.weights: a hold weight must be between {MIN_HOLD_WEIGHT:g} and "
                    f"{MAX_HOLD_WEIGHT:g}, got {weight!r}"
                )
        for source, frames in self.inserted:
            _check_finite("timing.inserted", source)
            if isinstance(frames, bool) or not isinstance(frames, int | np.integer):
                raise HoldframeError(
                    f"timing.inserted: frames must be a whole number, got {frames!r}"
                )
            if not 1 <= frames <= MAX_INSERTED_FRAMES:
                raise HoldframeError(
                    f"timing.inserted: frames must be between 1 and {MAX_INSERTED_FRAMES}, "
                    f"got {frames}"
                )
        for out_t, source in self.pins:
            _check_finite("timing.pins", out_t)
            _check_finite("timing.pins", source)
        if not isinstance(self.keep_duration, bool | np.bool_):
            raise HoldframeError(
                f"timing.keep_duration: must be true or false, got {self.keep_duration!r}"
            )

    @property
    def empty(self) -> bool:
        """True when the edits change nothing."""
        neutral = all(w == 1.0 for _, w in self.weights)
        return neutral and not self.inserted and not self.pins


def _check_finite(where: str, value: object) -> None:
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating):
        raise HoldframeError(f"{where}: times must be numbers, got {value!r}")
    if not math.isfinite(value):
        raise HoldframeError(f"{where}: times must be finite, got {value!r}")


def typical_speed(original: Trajectory) -> float:
    """Median speed (space units per second) of ``original`` while it moves; 0 if it never does."""
    return _facts(original)[1]


def _arc(original: Trajectory) -> FloatArray:
    """Arc length (space units) of ``original`` at each of its samples."""
    return _facts(original)[0]


def _calm(original: Trajectory) -> tuple[FloatArray, FloatArray, float]:
    """Times, arc length of the path with hand tremor smoothed out (`TREMOR_SIGMA`) on a
    uniform grid, and the typical moving speed along it."""
    return _facts(original)[2]


#: Per-motion arc lengths and typical speeds, kept for the last few motions: every timing edit
#: and every control change asks for them again.
_FACTS: dict[int, tuple[weakref.ref, tuple]] = {}
_FACTS_KEPT = 4


def _facts(original: Trajectory) -> tuple:
    kept = _FACTS.get(id(original))
    if kept is not None and kept[0]() is original:
        return kept[1]
    steps = np.linalg.norm(np.diff(original.points, axis=0), axis=1)
    arc = np.concatenate([[0.0], np.cumsum(steps)])
    speed = steps / np.diff(original.t)
    mean = arc[-1] / original.duration
    moving = speed[speed > 0.05 * mean] if mean > 0 else speed[:0]
    typical = float(np.median(moving)) if moving.size else 0.0
    calm = _calm_arc(original)
    while len(_FACTS) >= _FACTS_KEPT:
        _FACTS.pop(next(iter(_FACTS)))
    facts = (arc, typical, calm)
    _FACTS[id(original)] = (weakref.ref(original), facts)
    return facts


def _calm_arc(original: Trajectory) -> tuple[FloatArray, FloatArray, float]:
    from holdframe.core.shaping import smooth_rows

    step = max(
        min(float(np.median(np.diff(original.t))), 1 / 120),
        original.duration / (8 * len(original) + 1024),
    )
    count = max(math.ceil(original.duration / step - 1e-9), 1) + 1
    t = np.linspace(original.start, original.end, count)
    h = float(t[1] - t[0])
    calm_steps = np.linalg.norm(
        np.diff(smooth_rows(original.at(t), TREMOR_SIGMA / h), axis=0), axis=1
    )
    calm = np.concatenate([[0.0], np.cumsum(calm_steps)])
    speed = calm_steps / h
    mean = float(speed.mean()) if speed.size else 0.0
    moving = speed[speed > 0.05 * mean] if mean > 0 else speed[:0]
    typical = float(np.median(moving)) if moving.size else 0.0
    return t, calm, typical


def _output_times_of(sources: FloatArray, grid_t: FloatArray, warp: FloatArray) -> FloatArray:
    """Output times at which ``warp`` shows original times ``sources`` (the middle of a rest)."""
    lo = np.searchsorted(warp, sources, side="left")
    hi = np.searchsorted(warp, sources, side="right")
    last = len(warp) - 1
    lo_c, hi_c = np.minimum(lo, last), np.clip(hi - 1, 0, last)
    rest = 0.5 * (grid_t[lo_c] + grid_t[hi_c])  # the warp rests exactly at the source
    prev = np.maximum(lo - 1, 0)
    w0, w1 = warp[prev], warp[lo_c]
    with np.errstate(divide="ignore", invalid="ignore"):
        u = np.where(w1 > w0, (sources - w0) / (w1 - w0), 0.0)
    between = grid_t[prev] + u * (grid_t[lo_c] - grid_t[prev])
    out = np.where(hi > lo, rest, np.where(lo == 0, grid_t[0], between))
    return np.where(lo >= len(warp), grid_t[-1], out)


def _output_time_of(source: float, grid_t: FloatArray, warp: FloatArray) -> float:
    """An output time at which ``warp`` shows original time ``source`` (the middle of a rest)."""
    return float(_output_times_of(np.array([source]), grid_t, warp)[0])


def _speeds(original: Trajectory, grid_t: FloatArray, warp: FloatArray) -> FloatArray:
    """Speed (space units per second) of x(warp(t)) between grid points, along the calm path."""
    t, calm, _ = _calm(original)
    return np.abs(np.diff(np.interp(warp, t, calm))) / np.diff(grid_t)


def _resting(original: Trajectory, grid_t: FloatArray, warp: FloatArray) -> NDArray[np.bool_]:
    """Between grid points, whether x(warp(t)) rests: slower than `HOLD_SPEED_FRACTION` of the
    typical speed along the calm path, or along the path itself. (The calm path alone blurs
    the moves beside a drawn pause into its ends: a hold ended while the pose was still,
    a frame or two shorter than the pause it shows.)"""
    arc, typical, (_, _, calm_typical) = _facts(original)
    slow = _speeds(original, grid_t, warp) < HOLD_SPEED_FRACTION * calm_typical
    raw = np.abs(np.diff(np.interp(warp, original.t, arc))) / np.diff(grid_t)
    return slow | (raw < HOLD_SPEED_FRACTION * typical)


def find_holds(
    original: Trajectory, grid_t: FloatArray, warp: FloatArray, extremes: FloatArray
) -> list[Hold]:
    """The holds of the motion x(warp(t)) at the extreme poses at original times ``extremes``.

    ``grid_t`` and ``warp`` are the warp on a grid of output times (s). Each extreme gets the run
    of output time around the moment it is shown in which the result moves slower than
    `HOLD_SPEED_FRACTION` × the original's typical speed (both along the path with hand tremor
    smoothed out, so a resting hand's jitter is no motion). Extremes that share a run share one
    hold (the first one names it).
    """
    sources = np.asarray(extremes, dtype=np.float64)
    if not len(sources):
        return []
    slow = _resting(original, grid_t, warp)
    # runs of equal `slow`: each step's run, and each run's first and last step
    change = np.concatenate(([True], slow[1:] != slow[:-1]))
    run_of = np.cumsum(change) - 1
    run_first = np.flatnonzero(change)
    run_last = np.concatenate((run_first[1:], [len(slow)])) - 1
    at = _output_times_of(sources, grid_t, warp)
    seg = np.clip(np.searchsorted(grid_t, at, side="right") - 1, 0, len(slow) - 1)
    # passing through: a hold of length zero unless the step next to it rests
    before = (seg > 0) & slow[np.maximum(seg - 1, 0)]
    after = (seg + 1 < len(slow)) & slow[np.minimum(seg + 1, len(slow) - 1)]
    step = np.where(slow[seg], seg, np.where(before, seg - 1, np.where(after, seg + 1, -1)))
    holds: list[Hold] = []
    for source, t_at, s in zip(sources, at, step, strict=True):
        if s < 0:
            holds.append(Hold(float(source), float(t_at), float(t_at)))
            continue
        run = run_of[s]
        start, end = float(grid_t[run_first[run]]), float(grid_t[run_last[run] + 1])
        if holds and holds[-1].start == start and holds[-1].end == end:
            continue
        holds.append(Hold(float(source), start, end))
    return _disjoint(holds)


def _disjoint(holds: list[Hold]) -> list[Hold]:
    """Sorted by start, overlapping runs merged (the first names the merged hold)."""
    out: list[Hold] = []
    for hold in sorted(holds, key=lambda h: (h.start, h.end)):
        if out and hold.start < out[-1].end:
            last = out[-1]
            out[-1] = Hold(last.source, last.start, max(last.end, hold.end))
        else:
            out.append(hold)
    return out


def source_tolerance(original: Trajectory) -> float:
    """How far (s) two original times may be apart and be one edit's: half a sample."""
    return 0.5 * float(np.median(np.diff(original.t)))


def _shown(hold: Hold, grid_t: FloatArray | None, warp: FloatArray | None) -> tuple[float, float]:
    """The original times (s) a hold shows: from its start to its end (its extreme's alone when
    no warp is given or the hold has no length)."""
    if grid_t is None or warp is None or hold.length <= 0:
        return hold.source, hold.source
    a, b = np.interp([hold.start, hold.end], grid_t, warp)
    return float(min(a, hold.source)), float(max(b, hold.source))


def names(hold: Hold, source: float, grid_t=None, warp=None) -> bool:
    """Whether original time ``source`` (s) names ``hold``: it is one the hold shows, or within
    `NAME_TOLERANCE` of its extreme."""
    lo, hi = _shown(hold, grid_t, warp)
    return lo - 1e-9 <= source <= hi + 1e-9 or abs(source - hold.source) <= NAME_TOLERANCE


def _named(holds: list[Hold], source: float, grid_t=None, warp=None) -> int | None:
    """Index of the hold ``source`` names (the nearest by its extreme if several), or None."""
    best, gap = None, math.inf
    for i, hold in enumerate(holds):
        if names(hold, source, grid_t, warp):
            distance = abs(source - hold.source)
            if distance < gap:
                best, gap = i, distance
    return best


def weight_targets(
    holds: list[Hold],
    weights: tuple[tuple[float, float], ...],
    grid_t: FloatArray,
    warp: FloatArray,
    tolerance: float,
) -> list[int | None]:
    """For each weight entry, the index in ``holds`` (found in the warp ``warp`` on output
    times ``grid_t``) of the hold it names: the one that shows its time (`names`), else the
    extreme within ``tolerance`` s of it; None when it names none."""
    out: list[int | None] = []
    for source, _weight in weights:
        i = _named(holds, float(source), grid_t, warp)
        if i is None:
            near = [abs(h.source - source) for h in holds]
            if near and min(near) <= tolerance:
                i = int(np.argmin(near))
        out.append(i)
    return out


def with_hold_weight(
    edits: TimingEdits,
    holds: list[Hold],
    grid_t: FloatArray,
    warp: FloatArray,
    tolerance: float,
    source: float,
    weight: float,
) -> TimingEdits:
    """``edits`` with the hold at the extreme at original time ``source`` weighted ``weight``:
    every entry that names that hold (``holds`` as for `weight_targets`) gives way to one at
    its extreme, so a file never keeps two entries for one hold."""
    target = next((i for i, h in enumerate(holds) if abs(h.source - source) <= tolerance), None)
    edits = with_weight(edits, source, weight, tolerance)
    if target is None:
        return edits
    named = weight_targets(holds, edits.weights[:-1], grid_t, warp, tolerance)
    kept = tuple(e for e, i in zip(edits.weights[:-1], named, strict=True) if i != target)
    return replace(edits, weights=(*kept, edits.weights[-1]))


@dataclass(frozen=True)
class TimedWarp:
    """A warp after the timing edits, on a grid of output times (s).

    Attributes:
        grid_t: output times, strictly increasing, from the start to the shot's new end; they
            include every knot of the remaps.
        warp: the original time shown at each of them, non-decreasing.
        holds: the holds after the edits, in output time, each with the original time of the pose
            it rests at; inserted holds are included.
    """

    grid_t: FloatArray
    warp: FloatArray
    holds: tuple[Hold, ...]

    @property
    def end(self) -> float:
        """The shot's last output time, seconds."""
        return float(self.grid_t[-1])

    def at(self, times) -> FloatArray:
        """The edited warp at output times ``times`` (s)."""
        return np.interp(np.asarray(times, dtype=np.float64), self.grid_t, self.warp)


def frames_in(hold: Hold, start: float, fps: float) -> int:
    """How many frames of the chart rate ``fps`` (counted from ``start``) fall in ``hold``."""
    first = math.ceil((hold.start - start) * fps - 1e-9)
    last = math.floor((hold.end - start) * fps + 1e-9)
    return max(0, last - first + 1)


def _check_fps(fps: object) -> None:
    if not (isinstance(fps, int | float) and math.isfinite(fps) and fps > 0):
        raise HoldframeError(
            f"chart rate: must be a positive number of frames per second, got {fps!r}"
        )


@dataclass
class _Piece:
    """One stretch of old output time [old_a, old_b] and how it plays after the edits: for new
    times 0 … length after its start, the old times ``old_at`` (seconds; None: evenly)."""

    old_a: float
    old_b: float
    length: float
    old_at: tuple[FloatArray, FloatArray] | None = None  # (new offsets, old times) knots
    hold: Hold | None = None  # the hold it plays (None for a move)
    gone: bool = False  # a hold removed (weight 0)
    snap: bool = False  # an added hold: starts on a frame (the moves around give or take)


def apply_timing(
    original: Trajectory,
    grid_t: FloatArray,
    warp: FloatArray,
    edits: TimingEdits,
    *,
    extremes: FloatArray,
    fps: float = CHART_FPS,
) -> TimedWarp:
    """Apply ``edits`` to the warp ``warp`` (on output times ``grid_t``) of ``original``.

    ``extremes`` are the original times of its extreme poses (`core.metrics.extreme_times`);
    ``fps`` is the chart rate that inserted holds count frames in, and the unit the time an edit
    adds is rounded to. See the module docstring. Entries that name nothing are left out here
    (`check_edits` names them).
    """
    _check_fps(fps)
    grid_t = np.asarray(grid_t, dtype=np.float64)
    warp = np.asarray(warp, dtype=np.float64)
    base_holds = find_holds(original, grid_t, warp, extremes)
    if edits.empty:
        return TimedWarp(grid_t, warp, tuple(base_holds))
    frame = 1.0 / fps
    pieces = _pieces(original, grid_t, warp, base_holds, edits, frame)
    if edits.keep_duration:
        _keep_duration(pieces, float(grid_t[-1] - grid_t[0]))
    _snap(pieces, float(grid_t[0]), frame, base_holds)
    new_x, old_y = _remap(pieces, float(grid_t[0]))
    if not abs(new_x[-1]) <= MAX_TIME:  # whole frames of a very slow chart rate add up
        raise HoldframeError(
            f"timing: the edits make the shot end at {new_x[-1]:.4g} s, past the latest time a "
            f"motion may have ({MAX_TIME:g} s); at {fps:g} frames per second each held frame "
            "lasts that long: choose a higher chart rate"
        )
    out_t, new_warp = _resample(grid_t, warp, new_x, old_y)
    holds = _holds_after(pieces, new_x, old_y, grid_t[0])
    holds += _unedited(base_holds, pieces, new_x, old_y)
    if edits.pins:
        out_t, new_warp, holds = _pin(out_t, new_warp, holds, edits.pins)
    new_warp[0], new_warp[-1] = warp[0], warp[-1]
    holds += _passed(base_holds, holds, out_t, new_warp)
    if edits.weights:  # each hold with the weight the edits give it
        tolerance = source_tolerance(original)
        by_source = {
            base_holds[i].source: w
            for i, w in _weight_for(base_holds, edits, grid_t, warp, tolerance).items()
        }
        holds = [
            h if h.inserted else replace(h, weight=by_source.get(h.source, 1.0)) for h in holds
        ]
    return TimedWarp(out_t, new_warp, tuple(sorted(holds, key=lambda h: (h.start, h.end))))


def _passed(base: list[Hold], holds: list[Hold], out_t: FloatArray, warp: FloatArray) -> list[Hold]:
    """An extreme whose hold the edits removed (weight 0, squeezed out) as a hold of no length
    where the edited warp passes its pose (s): it is still an extreme, one a weight above 1
    gives a hold again, so it stays listed (and on the canvas, hollow)."""
    listed = {h.source for h in holds}
    gone = [h.source for h in base if h.source not in listed]
    if not gone:
        return []
    at = np.interp(gone, *_rising(warp, out_t))
    return [Hold(source, float(t), float(t)) for source, t in zip(gone, at.tolist(), strict=True)]


def _weight_for(
    holds: list[Hold], edits: TimingEdits, grid_t: FloatArray, warp: FloatArray, tolerance: float
) -> dict[int, float]:
    """Index in ``holds`` → the weight the edits give it (the last entry naming it wins)."""
    targets = weight_targets(holds, edits.weights, grid_t, warp, tolerance)
    return {i: float(w) for i, (_s, w) in zip(targets, edits.weights, strict=True) if i is not None}


def _pieces(
    original: Trajectory,
    grid_t: FloatArray,
    warp: FloatArray,
    base_holds: list[Hold],
    edits: TimingEdits,
    frame: float,
) -> list[_Piece]:
    """The old output time cut into moves and (edited) holds, in order, with inserts."""
    start, end = float(grid_t[0]), float(grid_t[-1])
    tolerance = source_tolerance(original)
    speed = _speeds(original, grid_t, warp)
    weight_for = _weight_for(base_holds, edits, grid_t, warp, tolerance)
    edited: list[_Piece] = []
    for i, hold in enumerate(base_holds):
        weight = weight_for.get(i, 1.0)
        if weight == 1.0:
            continue
        if (hold.length < frame and weight > 1.0) or hold.length <= 0:
            if weight > 1.0:  # exaggerate a passing extreme: hold it, in whole frames
                length = round((weight - 1.0) * EXTREME_HOLD_FRAMES) * frame
                at = _output_time_of(hold.source, grid_t, warp)
                held = Hold(hold.source, at, at)
                edited.append(_Piece(at, at, length, None, held, snap=True))
            continue
        if weight > 1.0:
            extra = round((weight - 1.0) * hold.length / frame) * frame
            edited.append(_Piece(hold.start, hold.end, hold.length + extra, None, hold))
        else:
            edited.append(_pass_through(hold, weight, grid_t, warp, speed, base_holds, frame))
    # inserts at one pose are one hold of all their frames (apart, each lost a frame: the
    # pose's own frame was counted in both)
    groups: list[tuple[float, int]] = []
    for source, frames in edits.inserted:
        source = float(np.clip(source, original.start, original.end))
        near = next((k for k, (s, _n) in enumerate(groups) if abs(s - source) <= tolerance), None)
        if near is None:
            groups.append((source, int(frames)))
        else:
            groups[near] = (groups[near][0], groups[near][1] + int(frames))
    for source, frames in groups:
        at = _output_time_of(source, grid_t, warp)
        held = Hold(source, at, at, inserted=True)
        edited.append(_Piece(at, at, (frames - 1) * frame, None, held, snap=True))
    edited.sort(key=lambda p: (p.old_a, p.old_b))
    out: list[_Piece] = []
    cursor = start
    for piece in edited:
        if piece.old_a < cursor - 1e-12:
            # an insert inside a hold (or a passing extreme's hold there): it adds to it
            host = next((p for p in reversed(out) if p.hold is not None), None)
            if host is not None and piece.old_a == piece.old_b:
                host.length += piece.length
                continue
            piece.old_a = cursor  # (overlapping pass-through reaches: the later gives way)
            if piece.old_b < piece.old_a:
                piece.old_b = piece.old_a
        if piece.old_a > cursor:
            out.append(_Piece(cursor, piece.old_a, piece.old_a - cursor))
        out.append(piece)
        cursor = piece.old_b
    if end > cursor:
        out.append(_Piece(cursor, end, end - cursor))
    return out


def _pass_through(
    hold: Hold,
    weight: float,
    grid_t: FloatArray,
    warp: FloatArray,
    speed: FloatArray,
    holds: list[Hold],
    frame: float,
) -> _Piece:
    """A hold of weight < 1: the hold and its slow-in and slow-out, [p, q], played in less time
    — at weight 0 at a speed that goes evenly from the pace it arrives at to the pace it leaves
    at (so nothing stops and nothing jumps), in between a blend of that and the timing as it
    was (blended so that the speed still meets its neighbours' at both ends)."""
    start, end = float(grid_t[0]), float(grid_t[-1])
    index = holds.index(hold)
    prev_end = holds[index - 1].end if index > 0 else start
    next_start = holds[index + 1].start if index + 1 < len(holds) else end
    lo_limit = hold.start - min(PASS_REACH, 0.5 * (hold.start - prev_end))
    hi_limit = hold.end + min(PASS_REACH, 0.5 * (next_start - hold.end))
    mids = 0.5 * (grid_t[:-1] + grid_t[1:])
    near = speed[(mids >= lo_limit - PASS_REACH) & (mids <= hi_limit + PASS_REACH)]
    pace = float(near.max()) if near.size else 0.0
    fast = speed >= PASS_PACE * pace
    i0 = int(np.searchsorted(grid_t, hold.start, side="right")) - 1
    i1 = int(np.searchsorted(grid_t, hold.end, side="left"))
    a = i0
    while a > 0 and grid_t[a] > lo_limit and not fast[a - 1]:
        a -= 1
    b = i1
    while b < len(grid_t) - 1 and grid_t[b] < hi_limit and not fast[b]:
        b += 1
    p, q = float(grid_t[a]), float(grid_t[b])
    old = grid_t[a : b + 1]
    arc = np.concatenate([[0.0], np.cumsum(speed[a:b] * np.diff(old))])
    v_in = float(speed[a - 1]) if a > 0 else float(speed[a])
    v_out = float(speed[b]) if b < len(speed) else float(speed[b - 1])
    if v_in <= 0 and v_out <= 0:
        v_in = v_out = max(pace, 1e-300)
    elif v_in <= 0:
        v_in = v_out
    elif v_out <= 0:
        v_out = v_in
    total = float(arc[-1])
    d_old = q - p
    d_pass = 2.0 * total / (v_in + v_out) if total > 0 else 0.0
    d_pass = min(d_pass, d_old)
    # time of each old grid point when the path [p, q] is run at a speed going evenly from
    # v_in to v_out in d_pass seconds: s(u) = v_in u + (v_out − v_in) u² / (2 d_pass)
    if d_pass > 0:
        k = (v_out - v_in) / (2.0 * d_pass)
        if abs(k) < 1e-12 * max(v_in, v_out) / max(d_pass, 1e-300):
            u_pass = arc / v_in
        else:
            u_pass = (-v_in + np.sqrt(np.maximum(v_in * v_in + 4.0 * k * arc, 0.0))) / (2.0 * k)
        u_pass = np.clip(u_pass, 0.0, d_pass)
    else:
        u_pass = np.zeros_like(arc)
    # the weight scales the time: d_pass + w · (d_old − d_pass), rounded to whole frames (0.9
    # holds 15 frames for about 14; a harmonic blend of the two lengths gave 5)
    length = d_pass if d_pass <= 0 or weight <= 0 else d_pass + weight * (d_old - d_pass)
    length = max(d_old - round((d_old - length) / frame) * frame, 0.0)
    identity = old - p
    if length <= 0:
        offsets = np.zeros_like(old)
    else:
        # a blend of the pass and the timing as it was, its share the one whose harmonic mean
        # of their lengths is ``length``: the speed then meets its neighbours' at both ends
        share = 1.0
        if 0 < d_pass < d_old:
            share = (1.0 / d_pass - 1.0 / length) / (1.0 / d_pass - 1.0 / d_old)
        share = min(max(share, 0.0), 1.0) if weight > 0 else 0.0
        scale_pass = length / d_pass if d_pass > 0 else 0.0
        offsets = (1.0 - share) * u_pass * scale_pass + share * identity * (length / d_old)
    offsets = np.maximum.accumulate(offsets)
    gone = weight <= 0
    kept = None if gone else hold
    return _Piece(p, q, length, (offsets, old), kept, gone)


def _keep_duration(pieces: list[_Piece], duration: float) -> None:
    """Scale the moves' lengths so that all the pieces add up to ``duration`` again.

    The moves are played evenly faster (or slower), never more than `MAX_KEEP_SQUEEZE` times
    faster (squeezed further, a move's fast frame pops): when the holds ask for more, they get
    proportionally less of what they asked.
    """
    edited = [p for p in pieces if p.hold is not None or p.gone]
    moves = [p for p in pieces if p.hold is None and not p.gone]
    moving_old = sum(p.old_b - p.old_a for p in moves)
    if not moves or moving_old <= 0:
        return
    asked = sum(p.length for p in edited)
    had = sum(p.old_b - p.old_a for p in edited)
    room = duration - moving_old / MAX_KEEP_SQUEEZE  # the most the holds may take
    if asked > room and asked > had:
        share = max(room - had, 0.0) / (asked - had)
        for p in edited:
            p.length = (p.old_b - p.old_a) + share * (p.length - (p.old_b - p.old_a))
        asked = sum(p.length for p in edited)
    factor = (duration - asked) / moving_old
    for p in moves:
        p.length = (p.old_b - p.old_a) * factor


def _snap(pieces: list[_Piece], start: float, frame: float, holds: list[Hold]) -> None:
    """Start every added hold on a frame of the chart (counted from ``start``), so it lasts its
    frames exactly: the move before it plays a fraction of a frame longer, the move after it as
    much shorter, and everything else keeps its frames — the stretch of a piece that holds
    ``holds`` (the unedited ones, inside it) gives or takes that fraction only between its
    last hold and the insert (its first hold and the insert, after it): stretched evenly, the
    whole piece moved every hold before the insert off its frames (×12 became ×13). It starts
    on the next frame, or on the one before where a hold just after it leaves the move no
    room to give the fraction up (an insert a moment before a hold lasted a frame less)."""
    x = start
    for i, piece in enumerate(pieces):
        before = pieces[i - 1] if i > 0 else None
        if piece.snap and before is not None and before.hold is None and not before.gone:
            after = pieces[i + 1] if i + 1 < len(pieces) else None
            later = math.ceil((x - start) / frame - 1e-9) * frame + start - x
            if after is None:
                # at the end: the move before it plays the fraction shorter (or else longer),
                # the shot with it; shorter first, so that a hold it follows at once keeps its
                # frames
                shifts: tuple[float, ...] = (later - frame, later) if later > 1e-12 else ()
            elif after.hold is None and not after.gone:
                shifts = (later, later - frame) if later > 1e-12 else (later,)
            else:
                shifts = ()
            for shift in shifts:
                moved = [(before, _given(before, shift, holds, at_end=True))]
                if after is not None:
                    moved.append((after, _given(after, -shift, holds, at_end=False)))
                if all(knots is not None for _, knots in moved):  # (both, or neither)
                    for move, knots in moved:
                        move.old_at, move.length = knots, float(knots[0][-1])
                    x += shift
                    break
        x += piece.length


def _given(
    piece: _Piece, delta: float, holds: list[Hold], at_end: bool
) -> tuple[FloatArray, FloatArray] | None:
    """The knots (new offsets, old times) of the move ``piece`` lengthened by ``delta`` s (or
    shortened, < 0) in its free stretch at its end (``at_end``) or its start: the part after
    its last hold of ``holds`` (before its first; the whole move when it holds none), the
    rest playing as it did. None where that stretch is too short for it."""
    if piece.old_b - piece.old_a <= 0 or piece.length <= 0:
        return None
    offsets, olds = piece.old_at or (
        np.array([0.0, piece.length]),
        np.array([piece.old_a, piece.old_b]),
    )
    # the hold edges inside it: the stretch is beyond the last (first) of them, so that every
    # hold keeps its frames; one of a hold the insert lands in is its edge facing the insert
    # (an extreme passed without resting has no frames to keep)
    edges = [t for h in holds if h.end > h.start for t in (h.start, h.end)]
    inside = [t for t in edges if piece.old_a < t < piece.old_b]
    if at_end:
        cut = max(inside) if inside else piece.old_a
    else:
        cut = min(inside) if inside else piece.old_b
    at = float(np.interp(cut, olds, offsets))
    if not np.any(np.abs(olds - cut) <= 1e-12):  # the cut as a knot of its own
        k = int(np.searchsorted(olds, cut))
        offsets, olds = np.insert(offsets, k, at), np.insert(olds, k, cut)
    if at_end:
        span = float(offsets[-1]) - at
        if span <= 0 or span + delta <= 0:
            return None
        scaled = at + (offsets - at) * ((span + delta) / span)
        return np.where(offsets > at, scaled, offsets), olds
    if at <= 0 or at + delta <= 0:
        return None
    return np.where(offsets <= at, offsets * ((at + delta) / at), offsets + delta), olds


def _remap(pieces: list[_Piece], start: float) -> tuple[FloatArray, FloatArray]:
    """Knots (new output time, old output time) of the piecewise-linear remap h."""
    xs: list[FloatArray] = [np.array([start])]
    ys: list[FloatArray] = [np.array([start])]
    x = start
    for piece in pieces:
        if piece.old_at is not None:
            offsets, old = piece.old_at
            xs.append(x + offsets[1:])
            ys.append(old[1:])
        else:
            xs.append(np.array([x + piece.length]))
            ys.append(np.array([piece.old_b]))
        x += piece.length
        xs[-1][-1] = x
    new_x = np.concatenate(xs)
    old_y = np.maximum.accumulate(np.concatenate(ys))
    return new_x, old_y


def _resample(
    grid_t: FloatArray, warp: FloatArray, new_x: FloatArray, old_y: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """The edited warp t'(h(t)) on new output times: the knots of h and the images of the old
    grid's points (strictly increasing)."""
    # each old grid point's new time: where h first reaches it (a flat piece, an insert, holds
    # one old time for a while: it maps to the piece's start)
    keep = np.r_[True, np.diff(old_y) > 0]
    x_of = np.interp(grid_t, old_y[keep], new_x[keep])
    times = np.union1d(new_x, x_of)
    step = (times[-1] - times[0]) * KNOT_GAP
    times = times[np.r_[True, np.diff(times) > step]]
    times[-1] = new_x[-1]
    old = np.interp(times, new_x, old_y)
    return times, np.maximum.accumulate(np.interp(old, grid_t, warp))


def _holds_after(
    pieces: list[_Piece], new_x: FloatArray, old_y: FloatArray, start: float
) -> list[Hold]:
    """Every hold in new output time: the edited ones where their pieces now lie, the others
    where the remap moved them; removed ones are gone."""
    holds: list[Hold] = []
    x = float(start)
    for piece in pieces:
        if piece.hold is not None:
            a, b = x, x + piece.length
            if piece.old_at is not None:  # the hold within its slow-in and slow-out
                offsets, old = piece.old_at
                a, b = x + np.interp([piece.hold.start, piece.hold.end], old, offsets)
            holds.append(replace(piece.hold, start=float(a), end=float(b)))
        x += piece.length
    return holds


def _unedited(base: list[Hold], pieces: list[_Piece], new_x, old_y) -> list[Hold]:
    """The holds no piece edits, moved to where the remap puts them. A hold an insert lands
    inside keeps its own frames: the pose rests for both, the inserted frames the insert's
    (`_holds_after`), the rest this hold's (else it grew by the insert: ×7 became ×18)."""
    edited = [p.hold for p in pieces if p.hold is not None]
    out = []
    for hold in base:
        # (a hold inserted at its very pose leaves it listed: both rest there)
        if any(e is hold or (e.source == hold.source and not e.inserted) for e in edited):
            continue
        if any(p.gone and p.old_a <= hold.start and hold.end <= p.old_b for p in pieces):
            continue
        a, b = _new_times_of(np.array([hold.start, hold.end]), new_x, old_y)
        # (an insert at its last instant plays after it: the remap shows its end before that)
        inserted = sum(
            p.length
            for p in pieces
            if p.snap and p.hold is not None and p.hold.inserted
            and hold.start <= p.old_a < hold.end
        )  # fmt: skip
        out.append(Hold(hold.source, float(a), float(max(a, b - inserted))))
    return out


def _new_times_of(old: FloatArray, new_x: FloatArray, old_y: FloatArray) -> FloatArray:
    """New output times whose old time is ``old`` (the first one, through a flat piece)."""
    idx = np.searchsorted(old_y, old, side="left")
    idx = np.clip(idx, 1, len(old_y) - 1)
    y0, y1 = old_y[idx - 1], old_y[idx]
    x0, x1 = new_x[idx - 1], new_x[idx]
    with np.errstate(divide="ignore", invalid="ignore"):
        u = np.where(y1 > y0, (old - y0) / (y1 - y0), 1.0)
    return x0 + np.clip(u, 0.0, 1.0) * (x1 - x0)


def _pin(
    times: FloatArray,
    warp: FloatArray,
    holds: list[Hold],
    pins: tuple[tuple[float, float], ...],
) -> tuple[FloatArray, FloatArray, list[Hold]]:
    """The pins applied as a second remap g (new output time → output time before the pins):
    a monotone cubic through (tₚ, the time that shows sₚ) for every pin, the ends fixed."""
    start, end = float(times[0]), float(times[-1])
    gap = KNOT_GAP * (end - start)
    inside = [(float(t), float(src)) for t, src in pins if start + gap < t < end - gap]
    if not inside:
        return times, warp, holds
    sources = np.clip(np.array([src for _, src in inside]), warp[0], warp[-1])
    shows = _output_times_of(sources, times, warp)
    # the holds' edges stay where they are (so every hold keeps its frames) unless a pin
    # contradicts them: they go in first, as pins of themselves, and later pins win
    edges = [t for h in holds for t in (h.start, h.end) if start + gap < t < end - gap]
    xs, ys = resolve_pins(
        [*edges, *(t for t, _ in inside)], [*edges, *shows.tolist()], start, end, gap
    )
    from scipy.interpolate import PchipInterpolator  # on first need: a slow import

    with np.errstate(over="ignore", divide="ignore"):  # denormal slopes: pchip's slope is 0 then
        remap = PchipInterpolator(np.asarray(xs), np.asarray(ys))
    out_t = np.union1d(times, xs)
    old_t = np.maximum.accumulate(np.clip(remap(out_t), start, end))
    new_warp = np.interp(old_t, times, warp)
    # holds where the pins moved them
    back = np.r_[True, np.diff(old_t) > 0]
    moved = [
        replace(
            h,
            **dict(
                zip(
                    ("start", "end"),
                    np.interp([h.start, h.end], old_t[back], out_t[back]).tolist(),
                    strict=True,
                )
            ),
        )
        for h in holds
    ]
    return out_t, np.maximum.accumulate(new_warp), moved


def resolve_pins(
    out_times: list[float], shown: list[float], start: float, end: float, gap: float
) -> tuple[list[float], list[float]]:
    """Knots (x: a pin's output time, y: the output time that shows its pose) with the ends
    (start, start) and (end, end), every knot kept making y rise with x: a pin that contradicts
    earlier ones (y falling where x rises) removes them — later pins win.

    O(n log n) for n pins: the kept knots stay sorted and monotone in both, so the knots a new
    pin contradicts are one contiguous run beside where it goes (found by bisection), and each
    knot is removed at most once. Pins within ``gap`` of a kept knot replace it.
    """
    xs = [start, end]
    ys = [start, end]
    for x, y in zip(out_times, shown, strict=True):
        y = min(max(y, start), end)
        i = bisect.bisect_left(xs, x - gap)  # first knot at or after x (within gap)
        j = bisect.bisect_right(xs, x + gap)  # first knot after x
        # knots left of x must show earlier, knots right of x later: the contradicting ones
        # are the end of the left side (y' > y) and the start of the right side (y' < y)
        lo = bisect.bisect_right(ys, y, 1, i)  # left knots with y' <= y stay (ends excepted)
        hi = bisect.bisect_left(ys, y, j, len(ys) - 1)  # right knots with y' >= y stay
        del xs[lo:hi]
        del ys[lo:hi]
        xs.insert(lo, x)
        ys.insert(lo, y)
    return xs, ys


# -- results and files ------------------------------------------------------------------------

#: The top-level key of a timed-path file that holds the timing edits (additive, version 1).
TIMING_KEY = "timing"
#: Largest chart rate a file may ask for, frames per second.
MAX_CHART_RATE = 1000.0


def _as_method_result(result):
    """``result`` as a `methods.MethodResult` (a `bilateral.RetimeResult` is converted)."""
    from holdframe.core.bilateral import RetimeResult
    from holdframe.core.methods import MethodResult

    if isinstance(result, RetimeResult):
        params = asdict(result.params)  # every filter setting, the ease included
        return MethodResult(
            "animation-bilateral",
            result.original,
            result.retimed,
            result.source_t,
            result.grid_t,
            result.grid_warp,
            params=params,
        )
    if result.grid_warp is None:
        raise HoldframeError(f"{result.name}: timing edits need a retiming method")
    return result


def timed_result(result, edits: TimingEdits, *, extremes: FloatArray, fps: float):
    """``result`` (a retiming: `MethodResult` or `bilateral.RetimeResult`) with ``edits`` applied.

    Returns ``(MethodResult, holds)``: the result whose warp (on its grid, seconds), motion and
    ``source_t`` are the edited ones, and the holds after the edits. Parameters are kept. The
    result's own times run from the start to its ``end``, which an edit may have moved (the
    shot grows with its holds): its motion is sampled at the edited times of the original's
    samples and at every edge of an edited hold.
    """
    result = _as_method_result(result)
    original = result.original
    timed = apply_timing(
        original, result.grid_t, result.grid_warp, edits, extremes=extremes, fps=fps
    )
    if edits.empty:
        return result, timed.holds
    from holdframe.core.methods import MethodResult

    times = _sample_times(original, result, timed)
    source_t = timed.at(times)
    motion = Trajectory(times, original.at(source_t), field="result")
    out = MethodResult(
        result.name,
        original,
        motion,
        source_t,
        timed.grid_t,
        timed.warp,
        params=result.params,
    )
    return out, timed.holds


def _sample_times(original: Trajectory, result, timed: TimedWarp) -> FloatArray:
    """Output times for an edited result's motion: where the edited warp shows what the result
    showed at the original's sample times, and the edges of every hold (strictly increasing)."""
    shown = np.interp(original.t, result.grid_t, result.grid_warp)
    times = np.interp(shown, *_rising(timed.warp, timed.grid_t))
    edges = [t for h in timed.holds for t in (h.start, h.end)]
    times = np.union1d(times, np.clip(edges, timed.grid_t[0], timed.grid_t[-1]))
    times = np.union1d(times, timed.grid_t[[0, -1]])
    from holdframe.core.limits import MIN_TIME_STEP

    times = times[np.r_[True, np.diff(times) >= MIN_TIME_STEP]]
    times[-1] = timed.grid_t[-1]  # (the end itself, not a sample a hair before it)
    return times


def _rising(values: FloatArray, at: FloatArray) -> tuple[FloatArray, FloatArray]:
    """(values, at) with repeated values dropped (the first kept): an inverse to interpolate."""
    keep = np.r_[True, np.diff(values) > 0]
    return values[keep], at[keep]


def check_edits(
    original: Trajectory,
    grid_t: FloatArray,
    warp: FloatArray,
    edits: TimingEdits,
    *,
    extremes: FloatArray,
    fps: float = CHART_FPS,
) -> None:
    """Raise a one-line `HoldframeError` naming the first edit entry that names nothing.

    A weight must name a hold or extreme of the warp ``warp`` (on output times ``grid_t``; see
    `names`); an inserted hold's time must lie within the motion; a pin's output time within
    the shot (its ends are the first and last pose anyway) and its original time within the
    motion. ``extremes``: `core.metrics.extreme_times` of ``original``.
    """
    holds = find_holds(original, np.asarray(grid_t, float), np.asarray(warp, float), extremes)
    tolerance = source_tolerance(original)
    start, end = original.start, original.end
    targets = weight_targets(holds, edits.weights, grid_t, warp, tolerance)
    for i, ((source, _weight), named) in enumerate(zip(edits.weights, targets, strict=True)):
        if named is None:
            target = min(max(float(source), start), end)  # (1e308 is nearest the end)
            nearest = min(holds, key=lambda h: abs(h.source - target), default=None)
            near = f" (the nearest extreme is at {nearest.source:.3f} s)" if nearest else ""
            raise HoldframeError(
                f"timing.weights[{i}]: {source:g} s names no hold or extreme of the motion{near}"
            )
    for i, (source, _frames) in enumerate(edits.inserted):
        if not start <= source <= end:
            raise HoldframeError(
                f"timing.inserted[{i}]: {source:g} s is outside the motion ({start:g}–{end:g} s)"
            )
    for i, (out_t, source) in enumerate(edits.pins):
        if not start <= source <= end:
            raise HoldframeError(
                f"timing.pins[{i}]: original time {source:g} s is outside the motion "
                f"({start:g}–{end:g} s)"
            )
        if i == 0:  # pins are made on the shot the other edits give (holds lengthen it)
            unpinned = replace(edits, pins=())
            shot_end = float(
                apply_timing(original, grid_t, warp, unpinned, extremes=extremes, fps=fps).end
            )
        if not start <= out_t <= shot_end + 1e-9:
            raise HoldframeError(
                f"timing.pins[{i}]: output time {out_t:g} s is outside the shot "
                f"({start:g}–{shot_end:g} s)"
            )
    # pins in output order show the motion in its own order: else time would run backwards
    order = sorted(range(len(edits.pins)), key=lambda k: edits.pins[k][0])
    for a, b in itertools.pairwise(order):
        if edits.pins[b][1] < edits.pins[a][1]:
            (ta, sa), (tb, sb) = edits.pins[a], edits.pins[b]
            raise HoldframeError(
                f"timing.pins[{b}]: at output time {tb:g} s it shows original time {sb:g} s, "
                f"earlier than timing.pins[{a}] shows at {ta:g} s ({sa:g} s): time would run "
                "backwards"
            )


def holds_report(
    result,
    *,
    extremes: FloatArray,
    edits: TimingEdits | None = None,
    fps: float = CHART_FPS,
) -> list[dict]:
    """The extremes and holds of ``result`` (a retiming) after ``edits``, in output order.

    One dict each: ``kind`` ("hold": the result rests there; "extreme": it passes the extreme
    pose without resting), ``source`` (original time of the extreme, s: what a weight names),
    ``source_start`` and ``source_end`` (the original times the hold shows — any of them names
    it), ``start`` and ``end`` (output times, s), ``frames`` (chart frames at ``fps`` in it,
    counted from the start), ``weight`` (the weight ``edits`` give it, 1 when none) and
    ``inserted`` (a hold an inserted-hold edit made: no weight names it). For a
    pipeline that weights holds by name (`holdframe.holds` / ``holdframe holds``).
    """
    _check_fps(fps)
    result = _as_method_result(result)
    edits = edits or TimingEdits()
    timed = apply_timing(
        result.original, result.grid_t, result.grid_warp, edits, extremes=extremes, fps=fps
    )
    start = float(timed.grid_t[0])
    out = []
    for hold in timed.holds:
        lo, hi = _shown(hold, timed.grid_t, timed.warp)
        frames = frames_in(hold, start, fps) if hold.length > 0 else 0
        out.append(
            {
                "kind": "hold" if rests(frames) or hold.inserted else "extreme",
                "source": float(hold.source),
                "source_start": lo,
                "source_end": hi,
                "start": float(hold.start),
                "end": float(hold.end),
                "frames": frames,
                "weight": hold.weight,
                "inserted": hold.inserted,
            }
        )
    return out


def _pairs(value: object, where: str) -> list[tuple[object, object]]:
    if not isinstance(value, list):
        raise HoldframeError(f"{where}: must be a list of [time, value] pairs")
    out = []
    for i, item in enumerate(value):
        if not (isinstance(item, list) and len(item) == 2):
            raise HoldframeError(f"{where}[{i}]: must be a [time, value] pair")
        out.append((item[0], item[1]))
    return out


def _number(value: object, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise HoldframeError(f"{where}: must be a number, got {str(value)[:40]!r}")
    if not math.isfinite(value):
        raise HoldframeError(f"{where}: must be finite")
    return float(value)


def timing_from_json(obj: object) -> tuple[TimingEdits, float]:
    """Read a file's ``timing`` object: ``(edits, chart rate in frames per second)``.

    ``None`` (no key) gives no edits at the default chart rate. Anything wrong raises a one-line
    `HoldframeError` naming the field and index, e.g. ``timing.weights[2][1]: …``.
    """
    if obj is None:
        return TimingEdits(), CHART_FPS
    if not isinstance(obj, dict):
        raise HoldframeError("timing: must be an object")
    fps = obj.get("chart_fps", CHART_FPS)
    fps = _number(fps, "timing.chart_fps")
    if not MIN_CHART_FPS <= fps <= MAX_CHART_RATE:
        raise HoldframeError(
            f"timing.chart_fps: must be between {MIN_CHART_FPS:g} and {MAX_CHART_RATE:g} "
            f"frames per second, got {fps:g}"
        )
    weights = []
    for i, (source, weight) in enumerate(_pairs(obj.get("weights", []), "timing.weights")):
        where = f"timing.weights[{i}]"
        s, w = _number(source, f"{where}[0]"), _number(weight, f"{where}[1]")
        if not MIN_HOLD_WEIGHT <= w <= MAX_HOLD_WEIGHT:
            raise HoldframeError(
                f"{where}[1]: a hold weight must be between {MIN_HOLD_WEIGHT:g} and "
                f"{MAX_HOLD_WEIGHT:g}, got {w:g}"
            )
        weights.append((s, w))
    inserted = []
    for i, (source, frames) in enumerate(_pairs(obj.get("inserted", []), "timing.inserted")):
        where = f"timing.inserted[{i}]"
        s = _number(source, f"{where}[0]")
        if isinstance(frames, bool) or not isinstance(frames, int):
            raise HoldframeError(f"{where}[1]: frames must be a whole number, got {frames!r}")
        if not 1 <= frames <= MAX_INSERTED_FRAMES:
            raise HoldframeError(
                f"{where}[1]: frames must be between 1 and {MAX_INSERTED_FRAMES}, got {frames}"
            )
        inserted.append((s, frames))
    pins = []
    for i, (out_t, source) in enumerate(_pairs(obj.get("pins", []), "timing.pins")):
        where = f"timing.pins[{i}]"
        pins.append((_number(out_t, f"{where}[0]"), _number(source, f"{where}[1]")))
    keep = obj.get("keep_duration", False)
    if not isinstance(keep, bool):
        raise HoldframeError(f"timing.keep_duration: must be true or false, got {str(keep)[:40]!r}")
    edits = TimingEdits(tuple(weights), tuple(inserted), tuple(pins), keep_duration=keep)
    return edits, fps


def timing_json(edits: TimingEdits, chart_fps: float) -> dict:
    """The ``timing`` object of a timed-path file (see `timing_from_json`)."""
    return {
        "chart_fps": float(chart_fps),
        "weights": [[float(s), float(w)] for s, w in edits.weights],
        "inserted": [[float(s), int(n)] for s, n in edits.inserted],
        "pins": [[float(t), float(s)] for t, s in edits.pins],
        "keep_duration": bool(edits.keep_duration),
    }


def with_weight(edits: TimingEdits, source: float, weight: float, tolerance: float) -> TimingEdits:
    """``edits`` with the hold at original time ``source`` (± ``tolerance`` s) set to ``weight``."""
    weight = float(min(max(weight, MIN_HOLD_WEIGHT), MAX_HOLD_WEIGHT))
    kept = tuple((s, w) for s, w in edits.weights if abs(s - source) > tolerance)
    return replace(edits, weights=(*kept, (float(source), weight)))


def rippled_pins(
    pins: tuple[tuple[float, float], ...], before: TimedWarp, after: TimedWarp
) -> tuple[tuple[float, float], ...]:
    """``pins`` moved with what another edit moved, as a dope sheet ripples: each pin's output
    time goes where the shot ``before`` the edit showed at it is in the shot ``after`` it (both
    without the pins; at the same share of a hold where it rests), so a pin after a hold made
    heavier or lighter moves with the frames after it. (A pin kept at its time asked for the
    pose it was moved from: the frames between it and the hold were squeezed to reach it.)"""

    def stretch(shot: TimedWarp, source: float) -> tuple[float, float]:
        """The output times (s) at which ``shot`` starts and stops showing ``source``."""
        t, warp = shot.grid_t, shot.warp
        i = int(np.searchsorted(warp, source, side="left"))
        j = int(np.searchsorted(warp, source, side="right"))
        first = float(t[min(i, len(t) - 1)])
        if 0 < i < len(t) and warp[i] > source:  # between two grid points
            first = float(np.interp(source, warp[i - 1 : i + 1], t[i - 1 : i + 1]))
        last = float(t[max(j - 1, 0)]) if j > i else first
        return first, last

    moved = []
    for out_t, source in pins:
        shown = float(before.at([out_t])[0])
        lo, hi = stretch(before, shown)
        share = (out_t - lo) / (hi - lo) if hi > lo else 0.0
        new_lo, new_hi = stretch(after, shown)
        moved.append((new_lo + min(max(share, 0.0), 1.0) * (new_hi - new_lo), source))
    return tuple(moved)


def with_pin(edits: TimingEdits, out_t: float, source: float, tolerance: float) -> TimingEdits:
    """``edits`` with the frame at output time ``out_t`` pinned to original time ``source``."""
    kept = tuple((t, s) for t, s in edits.pins if abs(t - out_t) > tolerance)
    pins = tuple(sorted((*kept, (float(out_t), float(source)))))
    return replace(edits, pins=pins)


def without_pin(edits: TimingEdits, out_t: float, tolerance: float) -> TimingEdits:
    """``edits`` without the pin at output time ``out_t`` (± ``tolerance`` s)."""
    pins = tuple((t, s) for t, s in edits.pins if abs(t - out_t) > tolerance)
    return replace(edits, pins=pins)


def with_inserted(edits: TimingEdits, source: float, frames: int) -> TimingEdits:
    """``edits`` with a hold of ``frames`` frames inserted at original time ``source``."""
    return replace(edits, inserted=(*edits.inserted, (float(source), int(frames))))


def pin_bounds(edits: TimingEdits, out_t: float, start: float, end: float) -> tuple[float, float]:
    """Original times (s) a pin at ``out_t`` may show without time running backwards.

    Between the sources of the nearest pins before and after ``out_t`` (the motion's ``start``
    and ``end`` when there are none).
    """
    lo, hi = start, end
    for t, s in edits.pins:
        if t < out_t - 1e-9:
            lo = max(lo, s)
        elif t > out_t + 1e-9:
            hi = min(hi, s)
    return lo, max(lo, hi)


def inserted_at(
    inserted: list[tuple[float, int]], sources: list[float], tolerance: float
) -> list[int | None]:
    """For each original time of ``sources`` (s), the index of the last inserted hold within
    ``tolerance`` of it, or None."""
    if not inserted:
        return [None] * len(sources)
    at = np.array([source for source, _n in inserted])
    order = np.argsort(at, kind="stable")
    sorted_at = at[order]
    lo = np.searchsorted(sorted_at, np.asarray(sources) - tolerance, side="left")
    hi = np.searchsorted(sorted_at, np.asarray(sources) + tolerance, side="right")
    out: list[int | None] = []
    for source, a, b in zip(sources, lo, hi, strict=True):
        near = [int(i) for i in order[a:b] if abs(at[i] - source) <= tolerance]
        out.append(max(near) if near else None)
    return out
