"""Direct timing: hold weights, inserted holds and pinned frames on top of a warp.

The filter makes a warp t'(t): output time t (seconds) → the original time whose pose is shown.
An animator then times it by hand, pose by pose. Every edit here is one *output-time remap*
h (new output time → old output time), and the edited warp is t''(t) = t'(h(t)):

* a **hold** is a run of output time in which the result rests near an extreme pose (its speed
  along the path stays under `HOLD_SPEED_FRACTION` of the original's typical moving speed);
* a **hold weight** w stretches that run: its new length is L₀ + w·(L − L₀), where L is the
  filter's length and L₀ the time the same stretch of path takes at the typical speed (so
  0 = no hold, 1 = as the filter makes it, 3 = exaggerated);
* an **inserted hold** of N frames shows one picked pose for exactly N frames of the chart rate;
* a **pin** makes the frame at output time tₚ show the pose at original time sₚ.

The moving time between holds is scaled uniformly to keep the duration, every hold start keeps
its phase against the frame grid (so an untouched hold keeps its length in frames), and h is a
monotone cubic (`scipy.interpolate.PchipInterpolator`) through the knots that these rules give.
Because h and t' are non-decreasing and h fixes both ends, t'' never runs backwards, keeps the
first and last pose, and shows only original poses (every pose stays on the path).
"""

from __future__ import annotations

import math
import weakref
from dataclasses import asdict, dataclass, field

import numpy as np

from holdframe.core.errors import HoldframeError
from holdframe.core.limits import MIN_CHART_FPS
from holdframe.core.trajectory import CHART_FPS, FloatArray, Trajectory

#: A result rests where its speed along the path is below this share of the typical speed.
HOLD_SPEED_FRACTION = 0.1
#: Hold weights a user may set: 0 = no hold, 1 = as the filter makes it, 3 = exaggerated.
MIN_HOLD_WEIGHT = 0.0
MAX_HOLD_WEIGHT = 3.0
#: An extreme the filter passes without resting gets a hold of this many chart frames per unit
#: of weight above 1 (so weight 3 holds it for 8 frames); at or below 1 it stays a passing pose.
EXTREME_HOLD_FRAMES = 4
#: Most frames one inserted hold may last.
MAX_INSERTED_FRAMES = 10_000
#: Holds never take more than this share of the duration; the rest is left for moving.
MAX_HOLD_SHARE = 0.9
#: Knots of the remap closer than this share of the duration are one knot (a steeper slope
#: than that is a jump to the eye anyway, and it keeps the cubic's slopes finite).
KNOT_GAP = 1e-7
#: Chart rates (frames per second) the editor offers; any positive rate works in the core.
CHART_RATES = (12.0, 24.0, 25.0, 30.0, 60.0)


@dataclass(frozen=True)
class Hold:
    """A hold of a retimed motion.

    Attributes:
        source: original time (s) of the extreme pose the hold rests at.
        start, end: output times (s) of the run in which the result rests there; equal when the
            result passes the extreme without resting.
    """

    source: float
    start: float
    end: float

    @property
    def length(self) -> float:
        """Seconds."""
        return self.end - self.start


@dataclass(frozen=True)
class TimingEdits:
    """The animator's edits, all in seconds; part of the document and of the file format.

    Attributes:
        weights: (original time of an extreme pose, hold weight) pairs. An extreme is matched by
            its original time, which depends only on the drawn motion, so weights survive any
            change of the filter's controls.
        inserted: (original time of the held pose, frames at the chart rate) pairs.
        pins: (output time of a frame, original time whose pose it shows) pairs.
    """

    weights: tuple[tuple[float, float], ...] = ()
    inserted: tuple[tuple[float, int], ...] = ()
    pins: tuple[tuple[float, float], ...] = field(default=())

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


#: Per-motion arc lengths and typical speeds, kept for the last few motions: every timing edit
#: and every control change asks for them again.
_FACTS: dict[int, tuple[weakref.ref, FloatArray, float]] = {}
_FACTS_KEPT = 4


def _facts(original: Trajectory) -> tuple[FloatArray, float]:
    kept = _FACTS.get(id(original))
    if kept is not None and kept[0]() is original:
        return kept[1], kept[2]
    steps = np.linalg.norm(np.diff(original.points, axis=0), axis=1)
    arc = np.concatenate([[0.0], np.cumsum(steps)])
    speed = steps / np.diff(original.t)
    mean = arc[-1] / original.duration
    moving = speed[speed > 0.05 * mean] if mean > 0 else speed[:0]
    typical = float(np.median(moving)) if moving.size else 0.0
    while len(_FACTS) >= _FACTS_KEPT:
        _FACTS.pop(next(iter(_FACTS)))
    _FACTS[id(original)] = (weakref.ref(original), arc, typical)
    return arc, typical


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


def find_holds(
    original: Trajectory, grid_t: FloatArray, warp: FloatArray, extremes: FloatArray
) -> list[Hold]:
    """The holds of the motion x(warp(t)) at the extreme poses at original times ``extremes``.

    ``grid_t`` and ``warp`` are the warp on a grid of output times (s). Each extreme gets the run
    of output time around the moment it is shown in which the result moves slower than
    `HOLD_SPEED_FRACTION` × the original's typical speed. Extremes that share a run share one
    hold (the first one names it).
    """
    sources = np.asarray(extremes, dtype=np.float64)
    if not len(sources):
        return []
    arc = np.interp(warp, original.t, _arc(original))
    speed = np.abs(np.diff(arc)) / np.diff(grid_t)
    slow = speed < HOLD_SPEED_FRACTION * typical_speed(original)
    # runs of equal `slow`: each step's run, and each run's first and last step
    change = np.r_[True, slow[1:] != slow[:-1]]
    run_of = np.cumsum(change) - 1
    run_first = np.flatnonzero(change)
    run_last = np.r_[run_first[1:], len(slow)] - 1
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
    """How far (s) two original times may be apart and name the same extreme: half a sample."""
    return 0.5 * float(np.median(np.diff(original.t)))


def weight_of(hold: Hold, weights: tuple[tuple[float, float], ...], tolerance: float) -> float:
    """The weight set for ``hold`` (matched by the original time of its extreme), else 1."""
    for source, weight in weights:
        if abs(source - hold.source) <= tolerance:
            return float(weight)
    return 1.0


@dataclass(frozen=True)
class _Stretch:
    """A stretch of output time before the edits, and its length after them (seconds)."""

    old_start: float
    old_end: float
    new_length: float
    source: float | None  # the held pose's original time; None for a moving stretch
    phase: float | None  # a held stretch starts on this time's phase of the frame grid

    @property
    def held(self) -> bool:
        return self.source is not None


@dataclass(frozen=True)
class TimedWarp:
    """A warp after the timing edits, on a grid of output times (s).

    Attributes:
        grid_t: output times, strictly increasing; they include every knot of the remap.
        warp: the original time shown at each of them, non-decreasing.
        holds: the holds after the edits, in output time, each with the original time of the pose
            it rests at; inserted holds are included.
    """

    grid_t: FloatArray
    warp: FloatArray
    holds: tuple[Hold, ...]

    def at(self, times) -> FloatArray:
        """The edited warp at output times ``times`` (s)."""
        return np.interp(np.asarray(times, dtype=np.float64), self.grid_t, self.warp)


def frames_in(hold: Hold, start: float, fps: float) -> int:
    """How many frames of the chart rate ``fps`` (counted from ``start``) fall in ``hold``."""
    first = math.ceil((hold.start - start) * fps - 1e-9)
    last = math.floor((hold.end - start) * fps + 1e-9)
    return max(0, last - first + 1)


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
    ``fps`` is the chart rate that inserted holds count frames in. See the module docstring.
    """
    if not (isinstance(fps, int | float) and math.isfinite(fps) and fps > 0):
        raise HoldframeError(
            f"chart rate: must be a positive number of frames per second, got {fps!r}"
        )
    grid_t = np.asarray(grid_t, dtype=np.float64)
    warp = np.asarray(warp, dtype=np.float64)
    base_holds = find_holds(original, grid_t, warp, extremes)
    if edits.empty:
        return TimedWarp(grid_t, warp, tuple(base_holds))
    start, end = float(grid_t[0]), float(grid_t[-1])
    stretches = _stretches(original, base_holds, edits, grid_t, warp, 1.0 / fps)
    xs, ys, holds = _knots(stretches, start, end, 1.0 / fps)
    xs, ys = _add_pins(xs, ys, edits.pins, grid_t, warp)
    from scipy.interpolate import PchipInterpolator  # on first need: a slow import

    with np.errstate(over="ignore", divide="ignore"):  # denormal slopes: pchip's slope is 0 then
        remap = PchipInterpolator(np.asarray(xs), np.asarray(ys))
    out_t = np.union1d(grid_t, xs)
    old_t = np.maximum.accumulate(np.clip(remap(out_t), start, end))  # absorbs rounding only
    new_warp = np.interp(old_t, grid_t, warp)
    new_warp[0], new_warp[-1] = warp[0], warp[-1]
    # extremes still passed without a rest keep a zero-length hold, where the remap moved them
    tolerance = source_tolerance(original)
    for hold in base_holds:
        if hold.length <= 0 and all(abs(h.source - hold.source) > tolerance for h in holds):
            at = float(np.interp(hold.start, old_t, out_t))
            holds.append(Hold(hold.source, at, at))
    holds.sort(key=lambda h: (h.start, h.end))
    return TimedWarp(out_t, new_warp, tuple(holds))


def _stretches(
    original: Trajectory,
    base_holds: list[Hold],
    edits: TimingEdits,
    grid_t: FloatArray,
    warp: FloatArray,
    frame: float,
) -> list[_Stretch]:
    """Held and moving stretches of output time, in order, with their lengths after the edits."""
    start, end = float(grid_t[0]), float(grid_t[-1])
    tolerance = source_tolerance(original)
    speed = typical_speed(original)
    arc = _arc(original)
    held: list[list] = []  # [old_start, old_end, new_length, source, phase]
    for hold in base_holds:
        weight = weight_of(hold, edits.weights, tolerance)
        if hold.length <= 0:
            if weight > 1.0:  # exaggerate a passing extreme: hold it, on the frame grid
                length = (weight - 1.0) * EXTREME_HOLD_FRAMES * frame
                held.append([hold.start, hold.start, length, hold.source, start])
            continue
        shown = np.interp([hold.start, hold.end], grid_t, warp)
        covered = float(abs(np.diff(np.interp(shown, original.t, arc))[0]))
        rest = min(covered / speed, hold.length) if speed > 0 else 0.0
        new_length = rest + weight * (hold.length - rest)
        # never collapse a stretch of path into an instant (that would be a jump)
        new_length = max(new_length, min(hold.length, 0.25 * frame))
        held.append([hold.start, hold.end, new_length, hold.source, hold.start])
    for source, frames in edits.inserted:
        source = float(np.clip(source, original.start, original.end))
        at = _output_time_of(source, grid_t, warp)
        held.append([at, at, (frames - 1) * frame, source, start])
    held.sort(key=lambda h: (h[0], h[1]))
    merged: list[list] = []
    for h in held:  # an inserted hold inside a hold adds to it
        if merged and h[0] < merged[-1][1]:
            merged[-1][1] = max(merged[-1][1], h[1])
            merged[-1][2] += h[2]
        else:
            merged.append(h)
    duration = end - start
    held_new = sum(h[2] for h in merged)
    if held_new > MAX_HOLD_SHARE * duration:
        for h in merged:
            h[2] *= MAX_HOLD_SHARE * duration / held_new
        held_new = MAX_HOLD_SHARE * duration
    moving_old = duration - sum(h[1] - h[0] for h in merged)
    factor = (duration - held_new) / moving_old if moving_old > 0 else 0.0
    out: list[_Stretch] = []
    cursor = start
    for old_a, old_b, new_length, source, phase in merged:
        if old_a > cursor:
            out.append(_Stretch(cursor, old_a, (old_a - cursor) * factor, None, None))
        out.append(_Stretch(old_a, old_b, new_length, source, phase))
        cursor = old_b
    if end > cursor:
        out.append(_Stretch(cursor, end, (end - cursor) * factor, None, None))
    return out


def _knots(
    stretches: list[_Stretch], start: float, end: float, frame: float
) -> tuple[list[float], list[float], list[Hold]]:
    """Knots (new output time, old output time) of the remap, and the holds after it.

    A held stretch starts on its phase of the frame grid (the nearest such time), the moving
    stretch after it giving or taking the difference, so an untouched hold keeps its frames.
    """
    gap = KNOT_GAP * (end - start)
    lengths = [s.new_length for s in stretches]
    starts: list[float] = []
    x = start
    for i, s in enumerate(stretches):
        if s.held and s.phase is not None and i > 0 and not stretches[i - 1].held:
            snapped = s.phase + round((x - s.phase) / frame) * frame
            shift = snapped - x
            before = starts[i - 1]
            after_ok = i + 1 < len(stretches) and not stretches[i + 1].held
            if after_ok and snapped > before and lengths[i + 1] - shift > 0:
                lengths[i - 1] += shift
                lengths[i + 1] -= shift
                x = snapped
        starts.append(x)
        x += lengths[i]
    xs, ys = [start], [start]
    holds: list[Hold] = []
    for s, a, length in zip(stretches, starts, lengths, strict=True):
        b = min(a + length, end)
        if s.held:
            _knot(xs, ys, a, s.old_start, gap)
            holds.append(Hold(float(s.source), a, b))
        _knot(xs, ys, b, s.old_end, gap)
    if xs[-1] < end - gap:
        xs.append(end)
        ys.append(end)
    xs[-1], ys[-1] = end, end
    return xs, ys, holds


def _knot(xs: list[float], ys: list[float], x: float, y: float, gap: float) -> None:
    """Add a knot, keeping new times apart by ``gap`` and old times weakly increasing."""
    y = max(y, ys[-1])
    if x > xs[-1] + gap:
        xs.append(x)
        ys.append(y)
    elif len(xs) > 1:  # the same new time: the later old time wins
        ys[-1] = y


def _add_pins(
    xs: list[float],
    ys: list[float],
    pins: tuple[tuple[float, float], ...],
    grid_t: FloatArray,
    warp: FloatArray,
) -> tuple[list[float], list[float]]:
    """Add a knot per pin; knots that would make the remap run backwards give way to the pin.

    Later pins win over earlier ones they contradict. Pins at or beyond the ends are ignored
    (the ends are always pinned to the first and last pose).
    """
    start, end = xs[0], xs[-1]
    gap = KNOT_GAP * (end - start)
    knots = list(zip(xs, ys, [False] * len(xs), strict=True))
    for out_t, source in pins:
        if not start + gap < out_t < end - gap:
            continue
        y = _output_time_of(float(np.clip(source, warp[0], warp[-1])), grid_t, warp)
        kept = [
            (x, yy, pin)
            for x, yy, pin in knots
            if x in (start, end) or (x < out_t - gap and yy <= y) or (x > out_t + gap and yy >= y)
        ]
        knots = sorted([*kept, (out_t, y, True)])
    return [k[0] for k in knots], [k[1] for k in knots]


# -- results and files ------------------------------------------------------------------------

#: The top-level key of a timed-path file that holds the timing edits (additive, version 1).
TIMING_KEY = "timing"
#: Largest chart rate a file may ask for, frames per second.
MAX_CHART_RATE = 1000.0


def timed_result(result, edits: TimingEdits, *, extremes: FloatArray, fps: float):
    """``result`` (a retiming: `MethodResult` or `bilateral.RetimeResult`) with ``edits`` applied.

    Returns ``(MethodResult, holds)``: the result whose warp (on its grid, seconds), motion and
    ``source_t`` are the edited ones, and the holds after the edits. Parameters are kept.
    """
    from holdframe.core.bilateral import RetimeResult
    from holdframe.core.methods import MethodResult

    original = result.original
    if isinstance(result, RetimeResult):
        params = asdict(result.params)  # every filter setting, the ease included
        result = MethodResult(
            "animation-bilateral",
            original,
            result.retimed,
            result.source_t,
            result.grid_t,
            result.grid_warp,
            params=params,
        )
    if result.grid_warp is None:
        raise HoldframeError(f"{result.name}: timing edits need a retiming method")
    timed = apply_timing(
        original, result.grid_t, result.grid_warp, edits, extremes=extremes, fps=fps
    )
    if edits.empty:
        return result, timed.holds
    source_t = timed.at(original.t)
    motion = Trajectory(original.t, original.at(source_t), field="result")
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
    edits = TimingEdits(tuple(weights), tuple(inserted), tuple(pins))
    return edits, fps


def timing_json(edits: TimingEdits, chart_fps: float) -> dict:
    """The ``timing`` object of a timed-path file (see `timing_from_json`)."""
    return {
        "chart_fps": float(chart_fps),
        "weights": [[float(s), float(w)] for s, w in edits.weights],
        "inserted": [[float(s), int(n)] for s, n in edits.inserted],
        "pins": [[float(t), float(s)] for t, s in edits.pins],
    }


def with_weight(edits: TimingEdits, source: float, weight: float, tolerance: float) -> TimingEdits:
    """``edits`` with the hold at original time ``source`` (± ``tolerance`` s) set to ``weight``."""
    weight = float(min(max(weight, MIN_HOLD_WEIGHT), MAX_HOLD_WEIGHT))
    kept = tuple((s, w) for s, w in edits.weights if abs(s - source) > tolerance)
    return TimingEdits((*kept, (float(source), weight)), edits.inserted, edits.pins)


def with_pin(edits: TimingEdits, out_t: float, source: float, tolerance: float) -> TimingEdits:
    """``edits`` with the frame at output time ``out_t`` pinned to original time ``source``."""
    kept = tuple((t, s) for t, s in edits.pins if abs(t - out_t) > tolerance)
    pins = tuple(sorted((*kept, (float(out_t), float(source)))))
    return TimingEdits(edits.weights, edits.inserted, pins)


def without_pin(edits: TimingEdits, out_t: float, tolerance: float) -> TimingEdits:
    """``edits`` without the pin at output time ``out_t`` (± ``tolerance`` s)."""
    pins = tuple((t, s) for t, s in edits.pins if abs(t - out_t) > tolerance)
    return TimingEdits(edits.weights, edits.inserted, pins)


def with_inserted(edits: TimingEdits, source: float, frames: int) -> TimingEdits:
    """``edits`` with a hold of ``frames`` frames inserted at original time ``source``."""
    inserted = (*edits.inserted, (float(source), int(frames)))
    return TimingEdits(edits.weights, inserted, edits.pins)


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
