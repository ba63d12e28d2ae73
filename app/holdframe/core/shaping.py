"""Cartoon timing on top of the bilateral warp: clear holds, deep eases, accents, snappy moves.

The bilateral filter (`core.bilateral`) makes a warp t'(t) that lingers where poses cluster.
This stage shapes it the way an animator times a shot, without ever leaving the drawn path.
Speeds are measured along the path with a resting hand's tremor left out (`Source`).

1. **Holds and moves.** The output rests (a *hold*) where it moves slower than `HOLD_SPEED` of
   its typical speed, or shows nothing but a drawn rest, for at least `MIN_HOLD`; everything
   between holds is a *move*.
2. **Time.** Holds grow by `HOLD_GAIN` · exaggeration of what the filter made of them (an
   exact drawn rest — a key held so many frames, a recorded pause — keeps its length), the
   time taken from the moves beside them, fast stretches first (`_budget`): a long move is
   never played more than `MAX_MOVE_SQUEEZE` times faster than drawn and asks back the drawn
   time the filter took from it (up to `KEEP_MOVE`: its eases' room), and a short one (a
   flick, drawn moving for at most `SHORT_MOVE` s) keeps its drawn time and is played at its
   drawn rate where it moves (`_as_drawn`): squeezed, or unevenly, a flick's one fast frame
   pops.
3. **Spacing.** Within each long move the spacing is smoothed (σe; `_smooth_spacing`): no speed
   spikes. Then it is capped: near a hold by V · 2^(d/`HALVING_TIME` − n), d the time to the
   hold, so the spacing halves every frame (24 fps) into a hold and doubles out of it and the
   frame touching it moves about 1.44 · 2⁻ⁿ of V (n = `EASE_HALVINGS` · exaggeration; V a share
   of the typical speed, `EASE_PACE`; a move too short for that halves faster, up to
   `MAX_EASE_STEEPNESS` halvings a frame); at an end that rests the same way from its first
   frame's pace. What the caps take goes back to the move's fast stretches nearby
   (`_capped`), each move covering its path in its time again, exactly.
4. **Accents** (`_accent`, last): where the original turns sharply the output lingers 1/m(θ)
   times longer (`accent_factor`), the rest of the move (not its eases) a little faster.

Every step moves only *where along the drawn path* the output is at each time, and keeps each
segment's start and end, so the result is again a non-decreasing warp of the original: every
pose stays on the path (P1), the ends stay put (P2) and time never runs backwards (P3).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from holdframe.core.cancel import checkpoint
from holdframe.core.padding import point_pad
from holdframe.core.trajectory import FloatArray

#: An ease halves the spacing every this many seconds (one frame at 24 fps).
HALVING_TIME = 1 / 24
#: A long move's ease into a hold starts from this share of the typical speed (its own pace if
#: slower).
EASE_PACE = 0.6
#: Halvings of an ease into a hold at exaggeration 1 (the frame touching the hold then moves
#: about 1.44 · 2⁻⁴ ≈ 9 % of the typical spacing).
EASE_HALVINGS = 4.5
#: Where the motion starts from or comes to rest, it eases from its pace over its first (last)
#: END_REACH seconds down to END_SHARE of the typical speed (the first and last frame then move
#: about 1.44 · 15 % ≈ 22 % of the typical spacing); an end already that slow is left alone.
END_SHARE = 0.15
END_REACH = 1 / 24
#: A first (last) frame drawn moving at most this share of the typical speed already rests.
END_DRAWN_REST = 0.25
#: An ease takes at most this share of its move on each side (shorter moves, shallower eases).
EASE_SHARE = 0.5
#: … halving up to this many times a frame (2^1.1 ≈ 2.1) where it would not fit otherwise, or
#: where its caps would leave less room than `EASE_ROOM` times what its speeds need …
MAX_EASE_STEEPNESS = 1.1
EASE_ROOM = 1.25
#: … but is at least this many halvings deep (a short move then eases from a faster pace).
MIN_HALVINGS = 1.0
#: A source step this much slower than its typical one is an exact rest (no motion at all).
EXACT_REST = 1e-6
#: Holds grow by this share of their length per unit of exaggeration.
HOLD_GAIN = 0.25
#: The output holds where it moves slower than this share of its typical moving speed …
HOLD_SPEED = 0.03
#: … for at least this long, seconds.
MIN_HOLD = 1 / 24
#: A move never plays more than this many times faster than drawn (where it moves) …
MAX_MOVE_SQUEEZE = 1.25
#: … and a move drawn moving for at most SHORT_MOVE seconds (a flick) plays at its drawn rate: its
#: frames keep their drawn shape (squeezed into fewer frames, or unevenly, a flick pops). From
#: LONG_MOVE seconds on the filter times a move freely; between, the two blend.
SHORT_MOVE = 0.25
LONG_MOVE = 0.5
#: With exaggeration, a move asks back the drawn time the filter took from it, up to this many
#: seconds (the room its eases need), giving it up only where its holds need it.
KEEP_MOVE = 0.6
#: Hand tremor is smoothed out of the speeds with a Gaussian of this width, seconds.
TREMOR_SIGMA = 0.015
#: The hand clearly moves from this share of its typical speed on (see `Source.arc`).
CLEAR_MOTION = 0.2
#: The pose displacement over this many seconds before and after a moment gives its turn angle.
TURN_WINDOW = 0.04
#: At accent 1 a reversal is capped to 1 − ACCENT_DEPTH of the cruising speed (`accent_factor`).
ACCENT_DEPTH = 0.6
#: Newton steps for a move's speed scale before the moves still short are solved exactly.
NEWTON_STEPS = 12
#: At most this many steps (Newton's, or bisections of log c) fit a move's clamped rates.
CLAMP_STEPS = 130
#: What a move's caps take goes to its fast stretches: fast over this many seconds (σ), …
PACE_SIGMA = 0.1
#: … near what took it: the share falls by e every this many seconds away.
BORROW_REACH = 0.25
#: A move's cruising speed, which its eases slow from: this quantile of its speeds.
CRUISE_QUANTILE = 0.9
#: How quickly the accent deepens past `ACCENT_FROM_DEGREES` (an exponent below 1: quickly).
ACCENT_CURVE = 0.35
#: Turns gentler than this many degrees get no accent (a hand never draws quite straight).
ACCENT_FROM_DEGREES = 30.0
#: Ends: "rest" (from rest, to rest), "continue" (at the drawn speed), "loop" (cyclic).
ENDS = ("rest", "continue", "loop")

IntArray = NDArray[np.intp]


@dataclass(frozen=True)
class Source:
    """What the shaping stage needs of the original motion, at the uniform times ``t`` (s).

    Attributes:
        t: source times, seconds (uniform).
        arc_t, arc: path length (space units) at the original's own sample times ``arc_t``:
            each sample step's length where the hand clearly moves (`CLEAR_MOTION`), the calm
            path's where it rests, strictly increasing by a hair so that its inverse is
            one-valued through a rest.
        calm: arc length of the path with hand tremor smoothed out (`TREMOR_SIGMA`): a resting
            hand's jitter adds almost nothing to it. Only tells holds from moves.
        turn: `turn_profile` (0 … 1).
        busy: seconds of source time, from the first, in which the source moves (its calm
            speed above `HOLD_SPEED` of its typical speed): how long a stretch of it was drawn
            moving.
        still: seconds of source time, from the first, in which the source does not move at
            all (an exact rest: a key held, a recorded pause): held as drawn.
    """

    t: FloatArray
    arc_t: FloatArray
    arc: FloatArray
    calm: FloatArray
    turn: FloatArray
    busy: FloatArray
    still: FloatArray

    def cycles(self) -> Source:
        """Three cycles of a looping motion: the one before, this one, the one after."""
        period = float(self.t[-1] - self.t[0])

        def three(v: FloatArray, step: float) -> FloatArray:
            return np.r_[v[:-1] - step, v[:-1], v + step]

        def span(v: FloatArray) -> float:
            return float(v[-1] - v[0])

        return Source(
            three(self.t, period),
            three(self.arc_t, period),
            three(self.arc, span(self.arc)),
            three(self.calm, span(self.calm)),
            np.r_[self.turn[:-1], self.turn[:-1], self.turn],
            three(self.busy, span(self.busy)),
            three(self.still, span(self.still)),
        )


def source_facts(
    t: FloatArray, poses: FloatArray, sample_t: FloatArray, samples: FloatArray
) -> Source:
    """`Source` of a motion: its poses ``poses`` (M × D) at the uniform times ``t`` (s), and
    its own samples ``samples`` at times ``sample_t``."""
    h = float(t[1] - t[0])

    def arc_of(times: FloatArray, p: FloatArray) -> tuple[FloatArray, FloatArray]:
        steps = np.linalg.norm(np.diff(p, axis=0), axis=1)
        arc = np.concatenate([[0.0], np.cumsum(steps)])
        duration = float(times[-1] - times[0])
        arc += (1e-9 * max(float(arc[-1]), 1e-300) / duration) * (times - times[0])
        return arc, steps

    _, steps = arc_of(t, poses)
    smooth = smooth_rows(poses, TREMOR_SIGMA / h)
    calm, calm_steps = arc_of(t, smooth)
    # the path length the spacing is measured in: where the hand clearly moves, the samples'
    # own (exact for the polyline, sharp at an abrupt stop); where it barely moves, the calm
    # path's (a resting hand's tremor walks a long way in no time and shows as nothing on a
    # chart); between, a blend
    _, sample_steps = arc_of(sample_t, samples)
    calm_steps_at = np.diff(np.interp(sample_t, t, calm))
    calm_rate = calm_steps_at / np.diff(sample_t)
    typical = typical_speed(calm_steps / h)
    # (a motion that never moves: nothing clearly moves in it)
    clear = (
        np.clip(calm_rate / (CLEAR_MOTION * typical), 0.0, 1.0) if typical > 0 else 0.0 * calm_rate
    )
    blend = clear * sample_steps + (1.0 - clear) * calm_steps_at
    arc = np.concatenate([[0.0], np.cumsum(blend)])
    duration = float(sample_t[-1] - sample_t[0])
    arc += (1e-9 * max(float(arc[-1]), 1e-300) / duration) * (sample_t - sample_t[0])
    turn = turn_profile(t, smooth, typical_speed(steps / h))
    # moving: neither the calm path nor the path itself (an exact rest, sharp at its edges)
    # slower than HOLD_SPEED of its typical speed
    moving = (calm_steps > HOLD_SPEED * typical_speed(calm_steps)) & (
        steps > HOLD_SPEED * typical_speed(steps)
    )
    busy = np.concatenate([[0.0], np.cumsum(np.where(moving, h, 0.0))])
    exact = steps <= EXACT_REST * typical_speed(steps)
    still = np.concatenate([[0.0], np.cumsum(np.where(exact, h, 0.0))])
    for v in (arc, calm, turn, busy, still):
        v.flags.writeable = False
    return Source(t, sample_t, arc, calm, turn, busy, still)


def smooth_rows(values: FloatArray, sigma: float) -> FloatArray:
    """``values`` (M × D) smoothed along the rows by three box passes of variance σ² (in rows),
    continued past both ends by point reflection (so motion at an end is not slowed there)."""
    # (a kernel wider than the motion is no wider than the motion: nothing beyond it to mix)
    sigma = min(sigma, float(len(values)))
    width = round(math.sqrt(4.0 * sigma * sigma + 1.0)) | 1  # odd: centred, nothing shifts
    if width < 2 or len(values) < 2:
        return values
    pad = 3 * width
    out = point_pad(values, pad)
    for _ in range(3):
        total = np.concatenate([np.zeros((1, values.shape[1])), np.cumsum(out, axis=0)])
        lo = np.arange(len(out)) - (width - 1) // 2
        lo = np.clip(lo, 0, len(out))
        hi = np.clip(lo + width, 0, len(out))
        out = (total[hi] - total[lo]) / np.maximum(hi - lo, 1)[:, None]
    return out[pad : pad + len(values)]


@dataclass(frozen=True)
class Shape:
    """What the shaping stage is asked for.

    Attributes:
        sigma_e: width of the slope smoothing, seconds (0: none).
        exaggeration: 0 (none: no eases, holds as the filter makes them) … 2 (strong).
        accent: strength of the slow-down at turns (0: none, 1: the default depth).
        ends: one of `ENDS`.
    """

    sigma_e: float
    exaggeration: float
    accent: float
    ends: str

    @property
    def idle(self) -> bool:
        """True when the stage changes nothing."""
        return (
            self.sigma_e <= 0
            and self.exaggeration <= 0
            and self.accent <= 0
            and (self.ends != "rest")
        )


def runs(mask: NDArray[np.bool_]) -> tuple[IntArray, IntArray]:
    """Start and stop (exclusive) indices of the runs of True in ``mask``."""
    edges = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    return np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)


def typical_speed(speed: FloatArray) -> float:
    """Median of the speeds above 5 % of their mean (the typical moving speed); 0 if none."""
    mean = float(speed.mean()) if speed.size else 0.0
    moving = speed[speed > 0.05 * mean]
    return float(np.median(moving)) if mean > 0 and moving.size else 0.0


def segment_quantile(values: FloatArray, label: IntArray, q: float) -> FloatArray:
    """Per label (0 … max), the ``q`` quantile (0 … 1, lower value) of its (finite) ``values``."""
    count = int(label.max()) + 1 if len(label) else 0
    if not len(label):
        return np.zeros(count)
    # one sort of label + the value scaled into [0, 1): ten times quicker than a lexsort, and
    # values closer than 1e-13 of their range (which may come in either order) are all but equal
    low, span = float(values.min()), float(np.ptp(values))
    scaled = (values - low) / (span * (1 + 1e-9)) if span > 0 else np.zeros(len(values))
    order = np.argsort(label + scaled)
    sizes = np.bincount(label, minlength=count)
    first = np.concatenate([[0], np.cumsum(sizes)[:-1]])
    pick = first + np.floor(q * np.maximum(sizes - 1, 0)).astype(np.intp)
    out = values[order][np.minimum(pick, len(values) - 1)]
    return np.where(sizes > 0, out, 0.0)


def segment_smooth(values: FloatArray, segment: IntArray, sigma: float) -> FloatArray:
    """``values`` smoothed by a near-Gaussian of ``sigma`` samples without mixing segments.

    ``segment`` labels each value (equal labels in one contiguous run); the kernel is three box
    passes of the same variance, each cut at its run's ends and renormalised there, so a value
    next to a run's end is averaged over its own run only.
    """
    sigma = min(sigma, float(len(values)))
    width = round(math.sqrt(4.0 * sigma * sigma + 1.0))  # three boxes of this width
    if width < 2:
        return values.astype(np.float64, copy=True)
    n = len(values)
    idx = np.arange(n)
    change = np.flatnonzero(np.diff(segment) != 0) + 1
    begins = np.concatenate(([0], change))
    ends = np.concatenate((change, [n]))
    first = np.repeat(begins, ends - begins)
    last = np.repeat(ends - 1, ends - begins)
    lo_off, hi_off = (width - 1) // 2, width // 2
    lo = np.maximum(idx - lo_off, first)
    hi = np.minimum(idx + hi_off, last)
    count = (hi - lo + 1).astype(np.float64)
    top = hi + 1
    out = values.astype(np.float64, copy=True)
    total = np.zeros(n + 1)
    for _ in range(3):
        np.cumsum(out, out=total[1:])
        np.subtract(total.take(top), total.take(lo), out=out)
        out /= count
    return out


def turn_profile(grid: FloatArray, poses: FloatArray, speed_scale: float) -> FloatArray:
    """sin(θ/2) of the turn at each of the uniform ``grid``'s times (0 straight on, 1 back),
    weighted by how clearly the motion moves there (0 … 1).

    θ is the angle between the displacement over the last `TURN_WINDOW` seconds and over the
    next; a displacement shorter than ¼ of ``speed_scale`` · `TURN_WINDOW` (a pose that barely
    moves: its direction is tremor) fades the turn out.
    """
    m = len(grid)
    h = float(grid[1] - grid[0]) if m > 1 else 1.0
    reach = max(1, round(TURN_WINDOW / h))
    out = np.zeros(m)
    if m <= 2 * reach + 1 or speed_scale <= 0:
        return out
    before = poses[reach:-reach] - poses[: -2 * reach]
    after = poses[2 * reach :] - poses[reach:-reach]
    nb = np.linalg.norm(before, axis=1)
    na = np.linalg.norm(after, axis=1)
    cos = np.einsum("ij,ij->i", before, after) / np.maximum(nb * na, 1e-300)
    half_angle = np.sqrt(np.clip(0.5 * (1.0 - cos), 0.0, 1.0))  # sin(θ/2)
    floor = 0.25 * speed_scale * TURN_WINDOW
    moving = np.clip(np.minimum(nb, na) / floor - 1.0, 0.0, 1.0)
    out[reach:-reach] = half_angle * moving
    return out


def accent_factor(turn: FloatArray, accent: float) -> FloatArray:
    """The cap on speed at turns, as a share of cruising speed: 1 − accent · depth · g(θ), where
    g rises from 0 at `ACCENT_FROM_DEGREES` to 1 straight back (``turn`` is sin(θ/2)); at the
    default accent a 60° turn is capped near 0.46, 90° 0.36, a reversal 0.25."""
    low = math.sin(math.radians(ACCENT_FROM_DEGREES) / 2)
    sharp = np.clip((turn - low) / (1.0 - low), 0.0, 1.0) ** ACCENT_CURVE
    return np.clip(1.0 - accent * ACCENT_DEPTH * sharp, 0.05, 1.0)


def _holds(resting: NDArray[np.bool_], h: float) -> tuple[IntArray, IntArray]:
    """Runs of ``resting`` intervals (start, stop) that last at least `MIN_HOLD` s."""
    starts, stops = runs(resting)
    keep = (stops - starts) * h >= MIN_HOLD - 1e-12
    return starts[keep], stops[keep]


def _labels(n: int, starts: IntArray, stops: IntArray) -> tuple[IntArray, NDArray[np.bool_]]:
    """Per interval: the index of its segment (moves and holds in order, as `_bounds` lists
    them), and whether it is held."""
    bounds = _bounds(n, starts, stops)
    sizes = np.diff(bounds)
    label = np.repeat(np.arange(len(sizes)), sizes)
    held = np.repeat(_is_hold(bounds, starts), sizes)
    return label, held


def _is_hold(bounds: IntArray, starts: IntArray) -> NDArray[np.bool_]:
    """Per segment of ``bounds`` (`_bounds`): whether it is a hold (begins at a hold's start)."""
    if not len(starts):
        return np.zeros(len(bounds) - 1, dtype=bool)
    at = np.minimum(np.searchsorted(starts, bounds[:-1]), len(starts) - 1)
    return starts[at] == bounds[:-1]


def _bounds(n: int, starts: IntArray, stops: IntArray) -> IntArray:
    """Grid indices where segments (moves and holds) begin and end, first 0 and last ``n``."""
    return np.unique(np.concatenate(([0], starts, stops, [n]))).astype(np.intp)


def _smooth_spacing(
    arc: FloatArray,
    label: IntArray,
    held: NDArray[np.bool_],
    short: FloatArray,
    sigma: float,
) -> FloatArray:
    """The output arc length ``arc`` with the spacing of each move smoothed (σ in grid steps;
    within the move only, which keeps its path and time): speed spikes and the filter's abrupt
    changes of pace go. A short move (``short`` → 1) keeps its drawn spacing: smoothed, a
    flick's slow start and end would leak into its rests."""
    inc = np.diff(arc)
    want = np.bincount(label, weights=inc)

    def smoothed(width: float) -> FloatArray:
        out = segment_smooth(inc, label, width)
        have = np.bincount(label, weights=out)
        return out * np.divide(want, have, out=np.ones_like(want), where=have > 0)[label]

    weight = np.where(held, 0.0, 1.0 - short[label])
    if not np.any(weight > 0):
        return arc
    new = inc + weight * (smoothed(sigma) - inc)
    out = np.empty_like(arc)
    out[0] = arc[0]
    np.cumsum(new, out=out[1:])
    out[1:] += arc[0]
    return out


def _segment_lengths(
    length: FloatArray, floor: FloatArray, want: FloatArray, total: float
) -> FloatArray:
    """New lengths (s) of consecutive segments that add up to ``total``: each as close to
    ``want`` as the others allow, never below ``floor`` (unless even the floors do not fit:
    then the floors scaled down alike).

    Segments above their floor give up time in proportion to what they have above it.
    """
    new = np.maximum(want, floor)
    over = float(new.sum()) - total
    if over <= 0:
        # (only when every segment wants less than it has): the rest goes to all alike
        return new * (total / float(new.sum())) if new.sum() > 0 else length
    spare = new - floor
    room = float(spare.sum())
    if room >= over:
        return new - spare * (over / room)
    return floor * (total / float(floor.sum())) if floor.sum() > 0 else length


def _budget(
    grid: FloatArray,
    warp: FloatArray,
    starts: IntArray,
    stops: IntArray,
    gain: float,
    src: Source,
    speed: FloatArray,
) -> tuple[FloatArray, IntArray, IntArray]:
    """The time of every hold and move, rebalanced: the new warp on ``grid`` and the new holds'
    start and stop grid indices (``speed``: the path length the warp shows each grid step).

    Holds grow by ``gain`` × their length and are never shorter than the drawn time they show;
    a short move (a flick) never plays faster than drawn. The ends stay put.
    """
    m = len(grid) - 1
    h = float(grid[1] - grid[0])
    # segment boundaries (grid indices): alternating moves and holds
    bounds = _bounds(m, starts, stops)
    held = _is_hold(bounds, starts)
    t = grid[bounds]
    length = np.diff(t)
    drawn = np.diff(warp[bounds])
    busy = np.diff(np.interp(warp[bounds], src.t, src.busy))
    short = np.where(held, 0.0, _shortness(busy))
    fastest = _fastest(short)
    # a hold grows by `gain`, but not where it shows an exact rest (a key held for so many
    # frames, a recorded pause): the animator's own timing
    exact = np.diff(np.interp(warp[bounds], src.t, src.still))
    grown = length + gain * np.maximum(length - exact, 0.0)
    # a short move keeps its drawn time, rests and all (its holds cannot push it about)
    least = short * drawn + (1.0 - short) * busy / fastest
    # … and with exaggeration a move wants back the drawn time the filter took from it, up to
    # KEEP_MOVE s, so that it has the room for its eases; it gives that up (down to `least`)
    # only where the holds need it
    keep = np.minimum(drawn, KEEP_MOVE) if gain > 0 else 0.0
    want = np.where(held, grown, np.maximum(length, np.maximum(least, keep)))
    floor = np.where(held, np.minimum(drawn, want), least)
    new = _segment_lengths(length, floor, want, float(t[-1] - t[0]))
    # new boundaries on grid points: a hold then ends exactly where it ends (between grid
    # points the remapped warp is interpolated, which would blur a drawn restart into it)
    moved = np.round(np.concatenate(([0.0], np.cumsum(new))) / h).astype(np.intp)
    moved[-1] = m
    moved = np.minimum(np.maximum.accumulate(moved), m)
    index_of = {int(b): i for i, b in enumerate(bounds)}
    new_starts = moved[[index_of[int(x)] for x in starts]]
    new_stops = moved[[index_of[int(x)] for x in stops]]
    if np.array_equal(moved, bounds):
        return warp, new_starts, new_stops
    # where each old grid point lands (in new grid steps): holds stretch evenly; a move gives
    # (or takes) its time in its fast parts, so its slow ones — soft extremes — keep theirs
    label = np.repeat(np.arange(len(bounds) - 1), np.diff(bounds))
    weight = np.where(
        held[label], 0.0, speed / np.maximum(segment_max(speed, label), 1e-300)[label]
    )
    steps = _steps_to_fit(weight, label, np.diff(moved).astype(np.float64))
    landing = np.concatenate([[0.0], np.cumsum(steps)])
    # exact at the boundaries, and inside its bounds: a segment squeezed to nothing lands all
    # its points on one, and the grid point there shows its last (where the motion goes on),
    # whatever the rounding in its steps
    landing[:-1] = np.clip(landing[:-1], moved[:-1][label], moved[1:][label])
    landing[bounds] = moved
    landing = np.maximum.accumulate(landing)
    last = np.clip(np.searchsorted(landing, np.arange(m + 1), side="right") - 1, 0, m - 1)
    span = landing[last + 1] - landing[last]
    frac = np.divide(np.arange(m + 1) - landing[last], span, out=np.zeros(m + 1), where=span > 0)
    old_index = last + np.clip(frac, 0.0, 1.0)
    old_index[[0, -1]] = 0, m  # the ends stay put
    return _at_index(warp, old_index), new_starts, new_stops


def _at_index(values: FloatArray, index: FloatArray) -> FloatArray:
    """``values`` linearly interpolated at the fractional ``index`` (0 … len − 1): what
    ``np.interp(index, np.arange(len(values)), values)`` gives, to the last bit, without its
    search."""
    last = len(values) - 1
    whole = np.minimum(index.astype(np.intp), max(last - 1, 0))
    step = np.diff(values) if last > 0 else np.zeros(1)
    out = step[whole] * (index - whole) + values[whole]
    out[index >= last] = values[last]  # (the last value itself, not the last step added)
    return out


def segment_max(values: FloatArray, label: IntArray) -> FloatArray:
    """Per label (0 … max), the largest of its ``values`` (0 for none)."""
    out = np.zeros(int(label.max()) + 1 if len(label) else 0)
    np.maximum.at(out, label, values)
    return out


def _still_open(
    keep: NDArray[np.bool_], active: IntArray, sub: IntArray, *rows: NDArray
) -> tuple[NDArray, ...]:
    """The labels of ``active`` that ``keep`` marks (a solver's moves not solved yet), the
    labels ``sub`` of their rows renumbered among them, and each array of ``rows`` (one value
    per row) cut to their rows."""
    renumber = np.cumsum(keep) - 1
    row_keep = keep[sub]
    return (active[keep], renumber[sub[row_keep]], *(r[row_keep] for r in rows))


def _steps_to_fit(weight: FloatArray, label: IntArray, lengths: FloatArray) -> FloatArray:
    """New durations (in grid steps) of unit intervals, 1 / (1 + κ · weight) with κ per label
    such that each label's durations add up to ``lengths``: a label of zero weights (a hold)
    stretches evenly; otherwise the heavy intervals give or take the most.
    """
    count = len(lengths)
    have = np.bincount(label, minlength=count).astype(np.float64)
    heavy = np.bincount(label, weights=weight, minlength=count) > 0
    even = lengths / np.maximum(have, 1.0)
    out = even[label].copy()
    if not np.any(heavy & (np.abs(lengths - have) > 1e-9)):
        return out
    top = segment_max(weight, label)
    # κ in (−1/top, ∞): Σ 1/(1 + κ w) falls and is convex in κ, so Newton's steps from below
    # the root rise to it; a step past the bracket (from above) is halved back into it
    lo = np.where(top > 0, -1.0 / np.maximum(top, 1e-300) * (1 - 1e-9), 0.0)
    hi = np.full(count, 1e9)
    kappa = np.zeros(count)
    rows = heavy[label]
    # only the labels not yet solved are worked on (a solved one left in would be bisected
    # away from its root: its error 0 counts as "too short")
    active, sub, w = _still_open(heavy, np.arange(count), label, weight)
    for _ in range(40):
        k = kappa[active]
        denom = 1.0 + k[sub] * w
        got = np.bincount(sub, weights=1.0 / denom, minlength=len(active))
        slope = -np.bincount(sub, weights=w / (denom * denom), minlength=len(active))
        error = got - lengths[active]
        done = np.abs(error) <= 1e-12 * np.maximum(lengths[active], 1.0)
        longer = error > 0
        a_lo = np.where(longer, np.maximum(lo[active], k), lo[active])
        a_hi = np.where(longer, hi[active], np.minimum(hi[active], k))
        lo[active], hi[active] = a_lo, a_hi
        step = np.divide(error, slope, out=np.zeros(len(active)), where=slope < 0)
        nxt = k - step
        outside = (nxt <= a_lo) | (nxt >= a_hi)
        nxt = np.where(outside, 0.5 * (a_lo + np.minimum(a_hi, a_lo + 1e6)), nxt)
        kappa[active] = np.where(done, k, nxt)
        if np.all(done):
            break
        if np.any(done):
            active, sub, w = _still_open(~done, active, sub, w)
    fitted = 1.0 / (1.0 + kappa[label] * weight)
    total = np.bincount(label, weights=fitted, minlength=count)
    fitted *= np.divide(lengths, total, out=np.ones(count), where=total > 0)[label]
    return np.where(rows, fitted, out)


def _as_drawn(
    warp: FloatArray,
    h: float,
    label: IntArray,
    held: NDArray[np.bool_],
    short: FloatArray,
    src: Source,
) -> FloatArray:
    """Short moves played as drawn: where the source moves, the warp's slope kept within
    [short, 1/short] of 1 (exactly 1 for a flick), each move's rests taking up the difference.

    A flick squeezed into fewer frames, or unevenly, pops; played at its drawn rate its frames
    keep their drawn shape, and the time the filter gave it goes into its rests.
    """
    per = short[label]
    inc = np.diff(warp)
    busy = np.diff(np.interp(warp, src.t, src.busy))
    # (an interval that shows no source time at all is a rest, whatever the rounding left in it)
    moving = (busy > 0.05 * inc) & (inc > 1e-6 * h) & ~held
    lo = np.where(moving, per * h, 0.0)
    hi = np.where(moving, _fastest(per) * h, np.inf)
    outside = (inc > hi) | (inc < lo)
    if not np.any(outside):
        return warp
    want = np.bincount(label, weights=inc)
    new = inc.copy()
    # only the moves with a slope out of bounds are solved; those with only an upper bound by
    # the quicker concave solver
    count = len(want)
    bad = np.bincount(label, weights=outside, minlength=count) > 0
    floor = np.bincount(label, weights=lo, minlength=count) > 0
    for subset, solve in ((bad & ~floor, "capped"), (bad & floor, "clamped")):
        rows = subset[label] & ~held
        if not np.any(rows):
            continue
        sub = np.searchsorted(np.flatnonzero(subset), label[rows])
        target = want[subset]
        # a rest showing no source time takes a share too (else which of several such rests
        # takes up the difference would hang on rounding)
        give = np.where(moving[rows], inc[rows], np.maximum(inc[rows], 1e-6 * h))
        if solve == "capped":
            c = _solve_scale(give, hi[rows], sub, target)
            got = np.minimum(give * c[sub], hi[rows])
            total = np.bincount(sub, weights=got, minlength=len(target))
            got *= np.divide(target, total, out=np.ones_like(target), where=total > 0)[sub]
            new[rows] = got
        else:
            new[rows] = _clamped(give, lo[rows], hi[rows], sub, target)
    out = np.empty_like(warp)
    out[0] = warp[0]
    np.cumsum(new, out=out[1:])
    out[1:] += warp[0]
    return out


def _clamped(
    values: FloatArray, lo: FloatArray, hi: FloatArray, label: IntArray, want: FloatArray
) -> FloatArray:
    """clip(c · values, lo, hi) with c per label such that each label sums to ``want`` (as
    near as its bounds allow).

    The sum is piecewise linear and non-decreasing in c, so Newton's steps land on the root
    once they are on its piece; a step out of the bracket known so far (or off a flat piece)
    bisects it instead, on log c. Only the labels not yet solved are worked on.
    """
    count = len(want)
    log_lo = np.full(count, -60.0)
    log_hi = np.full(count, 60.0)
    log_c = np.zeros(count)
    # a label its bounds keep from its sum takes the nearest bound everywhere
    top = np.bincount(label, weights=np.where(values > 0, hi, lo), minlength=count)
    bottom = np.bincount(label, weights=lo, minlength=count)
    log_c[want >= top] = 60.0
    log_c[want <= bottom] = -60.0
    open_ = (want < top) & (want > bottom)
    # the labels not solved yet and their rows' values (cut as labels are solved)
    active, sub, v, v_lo, v_hi = _still_open(open_, np.arange(count), label, values, lo, hi)
    for _ in range(CLAMP_STEPS if len(active) else 0):
        c = np.exp2(log_c[active])
        scaled = v * c[sub]
        free = (scaled > v_lo) & (scaled < v_hi)
        got = np.bincount(sub, weights=np.clip(scaled, v_lo, v_hi), minlength=len(active))
        slope = np.bincount(sub, weights=np.where(free, v, 0.0), minlength=len(active))
        gap = want[active] - got
        done = np.abs(gap) <= 1e-11 * np.maximum(np.abs(want[active]), 1e-300)
        up = gap > 0
        a_lo = np.where(up, log_c[active], log_lo[active])
        a_hi = np.where(up, log_hi[active], log_c[active])
        log_lo[active], log_hi[active] = a_lo, a_hi
        with np.errstate(divide="ignore", invalid="ignore"):
            newton = np.log2(np.maximum(c + gap / slope, 1e-300))
        inside = (slope > 0) & (newton > a_lo) & (newton < a_hi)
        nxt = np.where(inside, newton, 0.5 * (a_lo + a_hi))
        done |= a_hi - a_lo <= 1e-15 * np.maximum(np.abs(a_lo), 1.0)
        log_c[active] = np.where(done, log_c[active], nxt)
        if np.all(done):
            break
        if np.any(done):
            active, sub, v, v_lo, v_hi = _still_open(~done, active, sub, v, v_lo, v_hi)
    out = np.clip(values * np.exp2(log_c)[label], lo, hi)
    total = np.bincount(label, weights=out, minlength=count)
    return out * np.divide(want, total, out=np.ones(count), where=total > 0)[label]


def _move_shortness(warp: FloatArray, starts: IntArray, stops: IntArray, src: Source) -> FloatArray:
    """`_shortness` of every segment (0 for holds) of the warp ``warp``."""
    m = len(warp) - 1
    bounds = _bounds(m, starts, stops)
    held = _is_hold(bounds, starts)
    busy = np.diff(np.interp(warp[bounds], src.t, src.busy))
    return np.where(held, 0.0, _shortness(busy))


def _fastest(short: FloatArray) -> FloatArray:
    """How many times faster than drawn a move may play where it moves: 1 for a flick, up to
    `MAX_MOVE_SQUEEZE` for a long move."""
    return np.minimum(MAX_MOVE_SQUEEZE, 1.0 / np.maximum(short, 1e-12))


def _shortness(drawn: FloatArray) -> FloatArray:
    """1 for a move drawn in at most `SHORT_MOVE` s, 0 from `LONG_MOVE` s on, linear between."""
    return np.clip((LONG_MOVE - drawn) / (LONG_MOVE - SHORT_MOVE), 0.0, 1.0)


def segment_cumsum(
    values: FloatArray, label: IntArray, first: IntArray, sizes: IntArray
) -> FloatArray:
    """Running sums of ``values`` (N, or N × K columns) within each label (sorted ``label``;
    each label's ``first`` index and its ``sizes``), each from 0 at its label's start: no
    label's sums carry another's rounding (a running total over all of them would lose a small
    label after a huge one).

    Labels are summed in groups of similar size, each group as rows of one padded array, so
    the padding is less than the values and the cost O(N) per group.
    """
    out = np.empty(values.shape)
    if not len(values):
        return out
    place = np.arange(len(values)) - first[label]
    width_class = np.ceil(np.log2(np.maximum(sizes, 1))).astype(np.intp)
    row_class = width_class[label]
    for cls in np.flatnonzero(np.bincount(row_class)):
        rows = np.flatnonzero(row_class == cls)
        members = np.flatnonzero((width_class == cls) & (sizes > 0))
        row_of = np.empty(len(sizes), dtype=np.intp)
        row_of[members] = np.arange(len(members))
        grid = np.zeros((len(members), 1 << int(cls), *values.shape[1:]))
        r, c = row_of[label[rows]], place[rows]
        grid[r, c] = values[rows]
        np.cumsum(grid, axis=1, out=grid)
        out[rows] = grid[r, c]
    return out


def _solve_scale(
    speed: FloatArray,
    cap: FloatArray,
    label: IntArray,
    want: FloatArray,
    gain: FloatArray | None = None,
) -> FloatArray:
    """Per label the least κ ≥ 0 with Σ min(speed + κ · gain, cap) = want, returned as the
    factor c = 1 + κ when ``gain`` is ``speed`` (the default); else κ itself. κ = 0 where the
    sum already reaches ``want``; the κ that caps every term where even that falls short.

    Newton from below: the sum is concave and piecewise linear in κ, so the iterates rise to
    the root and stop on it, usually within a few steps; the labels still short after
    `NEWTON_STEPS` (a root past many bends) are solved exactly (`_solve_exactly`).
    """
    uniform = gain is None
    gain = speed if gain is None else gain
    count = len(want)
    k = np.zeros(count)
    # the labels still short, and their rows' values (each step works on those only, cut as
    # labels are solved rather than gathered again each step)
    active = np.arange(count)
    sub, s, g, c = label, speed, gain, cap
    for _ in range(NEWTON_STEPS):
        value = s + k[active][sub] * g
        free = value < c
        got = np.bincount(sub, weights=np.where(free, value, c), minlength=len(active))
        slope = np.bincount(sub, weights=np.where(free, g, 0.0), minlength=len(active))
        gap = want[active] - got
        short = (gap > 1e-12 * np.maximum(want[active], 1e-300)) & (slope > 0)
        if not np.any(short):
            break
        step = np.divide(gap, slope, out=np.zeros(len(active)), where=short)
        k[active] += np.maximum(step, 0.0)
        if not np.all(short):
            active, sub, s, g, c = _still_open(short, active, sub, s, g, c)
    else:
        k[active] = _solve_exactly(s, c, sub, want[active], g)
    return 1.0 + k if uniform else k


def _solve_exactly(
    speed: FloatArray,
    cap: FloatArray,
    label: IntArray,
    want: FloatArray,
    gain: FloatArray | None = None,
) -> FloatArray:
    """`_solve_scale` exactly, in one sort: the sum is piecewise linear and concave in κ,
    bending where a term reaches its cap, so it is evaluated at those bends (in order, per
    label) and solved on the piece that crosses ``want``.
    """
    uniform = gain is None
    gain = speed if gain is None else gain
    count = len(want)
    start = np.bincount(label, weights=np.minimum(speed, cap), minlength=count)
    # a term at or above its cap from the start stays there
    over = speed >= cap
    speed, gain = np.where(over, cap, speed), np.where(over, 0.0, gain)
    with np.errstate(divide="ignore", invalid="ignore"):
        bend = np.where(gain > 0, (cap - speed) / gain, np.where(speed < cap, np.inf, 0.0))
    bend = np.maximum(np.nan_to_num(bend, nan=np.inf, posinf=np.inf), 0.0)
    order = np.lexsort((bend, label))
    lab, k = label[order], bend[order]
    finite = np.isfinite(k)
    c = np.where(finite, cap[order], 0.0)
    s, g = speed[order], gain[order]
    first = np.searchsorted(lab, np.arange(count))
    sizes = np.bincount(lab, minlength=count)

    # sums within each label, up to and including each bend
    capped_sum, speed_so_far, gain_so_far = segment_cumsum(np.c_[c, s, g], lab, first, sizes).T
    total_s = np.bincount(lab, weights=s, minlength=count)
    total_g = np.bincount(lab, weights=g, minlength=count)
    speed_rest = total_s[lab] - speed_so_far
    gain_rest = total_g[lab] - gain_so_far
    with np.errstate(invalid="ignore"):
        at_bend = np.where(finite, capped_sum + speed_rest + k * gain_rest, np.inf)
    short = at_bend < want[lab]
    crossing = np.bincount(lab, weights=short, minlength=count).astype(np.intp)  # first ≥ want
    # the piece before the crossing bend: the terms before it capped, the rest still growing
    before = first + crossing - 1
    has_before = crossing > 0
    pick = np.clip(before, 0, max(len(lab) - 1, 0))
    base_c = np.where(has_before, capped_sum[pick] if len(lab) else 0.0, 0.0)
    base_s = np.where(has_before, speed_rest[pick] if len(lab) else 0.0, total_s)
    base_g = np.where(has_before, gain_rest[pick] if len(lab) else 0.0, total_g)
    bend_before = np.where(has_before, k[pick] if len(lab) else 0.0, 0.0)
    # (no growth left on that piece: every term that can grow is capped at its bend)
    kappa = np.divide(want - base_c - base_s, base_g, out=bend_before.copy(), where=base_g > 0)
    reaches = crossing < sizes  # else every term caps below want: κ where the last one does
    last_bend = np.where(sizes > 0, k[np.clip(first + sizes - 1, 0, max(len(k) - 1, 0))], 0.0)
    kappa = np.where(reaches, kappa, np.where(np.isfinite(last_bend), last_bend, 0.0))
    kappa = np.where(start >= want, 0.0, np.maximum(kappa, 0.0))
    return 1.0 + kappa if uniform else kappa


def shape_warp(grid: FloatArray, warp: FloatArray, src: Source, shape: Shape) -> FloatArray:
    """Shape the warp ``warp`` (source times on the uniform output ``grid``, seconds) of the
    motion ``src`` describes; see the module docstring. The ends of ``warp`` are kept."""
    m = len(grid) - 1
    if m < 2 or shape.idle:
        return warp
    checkpoint()
    h = float(grid[1] - grid[0])
    calm = np.diff(np.interp(warp, src.t, src.calm)) / h
    drawn_inc = np.diff(np.interp(warp, src.arc_t, src.arc))  # path length per grid step
    raw = drawn_inc / h
    typical = typical_speed(calm)
    if typical <= 0:
        return warp
    # at rest: the calm path or the path itself (an exact rest: sharp edges) slower than
    # HOLD_SPEED of its typical speed, or showing nothing but a drawn rest
    busy = np.diff(np.interp(warp, src.t, src.busy))
    resting = (
        (calm <= HOLD_SPEED * typical)
        | (raw <= HOLD_SPEED * typical_speed(raw))
        | (busy <= 0.02 * np.diff(warp))
    )
    starts, stops = _holds(resting, h)
    label, held = _labels(m, starts, stops)
    gain = HOLD_GAIN * shape.exaggeration
    warp, starts, stops = _budget(grid, warp, starts, stops, gain, src, drawn_inc)
    checkpoint()  # (between the stages: a superseded change stops sooner)
    keep = stops > starts  # (a hold squeezed to nothing is gone)
    starts, stops = starts[keep], stops[keep]
    label, held = _labels(m, starts, stops)
    short = _move_shortness(warp, starts, stops, src)
    warp = _as_drawn(warp, h, label, held, short, src)
    checkpoint()
    drawn_arc = np.interp(warp, src.arc_t, src.arc)
    arc = drawn_arc
    if shape.sigma_e > 0:
        arc = _smooth_spacing(arc, label, held, short, shape.sigma_e / h)
    speed = np.diff(arc) / h
    inc = np.diff(arc)
    want = np.bincount(label, weights=inc)
    new_arc, new_inc = arc, inc
    shown = np.interp(arc, src.arc, src.arc_t)
    caps = _caps(grid, shown, speed, starts, stops, label, held, short, src.t, None, shape)
    checkpoint()
    if caps is not None:
        cap, eased = caps
        turning = np.interp(0.5 * (shown[:-1] + shown[1:]), src.t, src.turn)
        new_inc = _capped(inc, cap * h, label, held, want, h, turning, eased * h)
        new_arc = np.empty_like(arc)
        new_arc[0] = arc[0]
        np.cumsum(new_inc, out=new_arc[1:])
        new_arc[1:] += arc[0]
    if arc is drawn_arc and new_inc is inc and shape.accent <= 0:
        return warp
    out = np.interp(new_arc, src.arc, src.arc_t)
    inside = np.zeros(len(held) + 1, dtype=bool)  # grid points of holds
    inside[:-1] |= held
    inside[1:] |= held
    out[inside] = warp[inside]  # (the same up to rounding)
    out = np.maximum.accumulate(out)
    checkpoint()
    if shape.accent > 0:
        # last, in time: where the original turns, wherever the eases and smoothing put it (the
        # eased frames keep their time; the accents' comes from the rest of each move)
        fixed = np.zeros(m, dtype=bool) if caps is None else new_inc < inc * (1 - 1e-6)
        out = _accent(out, label, held, short, src, shape.accent, fixed)
    return out


def _capped(
    inc: FloatArray,
    limit: FloatArray,
    label: IntArray,
    held: NDArray[np.bool_],
    want: FloatArray,
    step: float,
    turning: FloatArray | None = None,
    eased: FloatArray | None = None,
) -> FloatArray:
    """Arc increments ``inc`` kept under ``limit`` (per interval) outside holds, each move then
    scaled up until it covers its arc ``want`` again (exactly). ``turning`` (0 … 1 per
    interval): how much each turns (`turn_profile`); turns get none of the arc back.
    ``eased``: the part of ``limit`` the eases make (their arc is given back near them)."""
    limit = np.where(held, np.inf, limit)
    room = np.bincount(label, weights=np.where(inc > 0, np.minimum(limit, 1e300), 0.0))
    # a move too short for its caps keeps the shape of its caps (scaled to cover its path)
    tight = room < want * (1 + 1e-9)
    if np.any(tight):
        boost = np.divide(want, room, out=np.ones_like(want), where=room > 0) * 1.000001
        limit = np.where(tight[label], limit * boost[label], limit)
    # the arc the caps took goes to each move's fast stretches (its in-betweens), so its slow
    # ones — the soft extremes it favours — keep their time; "fast" over a tenth of a second,
    # not frame by frame (a lone fast frame between two capped ones would grow into a pop)
    pace = segment_smooth(inc, label, PACE_SIGMA / step)
    gain = inc * pace / np.maximum(segment_max(pace, label), 1e-300)[label]
    if turning is not None:  # and not to its turns, which are extremes too
        gain *= 1.0 - np.clip(turning, 0.0, 1.0)
    # … and what an ease took mostly to the stretch beside it: an ease at one end of a long
    # move borrows from the frames after it, not from the far end of the move (an accent's
    # from anywhere: beside the corner it would only speed the corner's own frame up)
    if eased is not None and np.any(inc > eased):
        gain *= np.exp(-_distance_to(inc > eased, step) / BORROW_REACH)
    gain = np.maximum(gain, 1e-12 * inc)  # (every moving interval may still take a little)
    k = _solve_scale(inc, limit, label, want, gain)
    out = np.minimum(inc + k[label] * gain, limit)
    out[held] = inc[held]
    total = np.bincount(label, weights=out)
    out *= np.divide(want, total, out=np.ones_like(want), where=total > 0)[label]
    return out


def _accent(
    warp: FloatArray,
    label: IntArray,
    held: NDArray[np.bool_],
    short: FloatArray,
    src: Source,
    accent: float,
    fixed: NDArray[np.bool_],
) -> FloatArray:
    """The warp with every sharp turn slowed to `accent_factor` of its pace: each output
    interval lasts 1/factor times longer where it shows a turn (the factor looked up at the
    original times it shows, so the accent sits on the corner), and each move then plays its
    straighter stretches a little faster to keep its time. Holds and short moves as they were.
    """
    mids = 0.5 * (warp[:-1] + warp[1:])
    factor = accent_factor(np.interp(mids, src.t, src.turn), accent)
    factor = np.where(held | (short[label] >= 1.0), 1.0, factor)
    if not np.any(factor < 1.0):
        return warp
    m = len(warp) - 1
    count = int(label.max()) + 1
    steps = 1.0 / factor
    free = ~fixed & ~held & (factor >= 1.0)  # what gives the accents their time
    extra = np.bincount(label, weights=steps - 1.0, minlength=count)
    room = np.bincount(label, weights=free.astype(np.float64), minlength=count)
    # each free interval of a move gives an equal share, at most half its own time
    give = np.minimum(np.divide(extra, room, out=np.zeros(count), where=room > 0), 0.5)
    steps = np.where(free, 1.0 - give[label], steps)
    length = np.bincount(label, minlength=count).astype(np.float64)
    steps *= (length / np.bincount(label, weights=steps, minlength=count))[label]
    landing = np.concatenate([[0.0], np.cumsum(steps)])
    ends = np.flatnonzero(np.diff(np.concatenate((label, [-1]))) != 0) + 1  # a segment's end
    landing[ends] = ends  # exact at the boundaries
    old_index = np.interp(np.arange(m + 1), landing, np.arange(m + 1, dtype=np.float64))
    return _at_index(warp, old_index)


def _distance_to(mask: NDArray[np.bool_], step: float) -> FloatArray:
    """Seconds from each interval to the nearest one ``mask`` marks (inf if none)."""
    n = len(mask)
    idx = np.arange(n, dtype=np.float64)
    before = np.where(mask, idx, -np.inf)
    before = np.maximum.accumulate(before)
    after = np.where(mask, idx, np.inf)
    after = np.minimum.accumulate(after[::-1])[::-1]
    return np.minimum(idx - before, after - idx) * step


def _caps(
    grid: FloatArray,
    warp: FloatArray,
    speed: FloatArray,
    starts: IntArray,
    stops: IntArray,
    label: IntArray,
    held: NDArray[np.bool_],
    short: FloatArray,
    src_t: FloatArray,
    turn: FloatArray | None,
    shape: Shape,
) -> tuple[FloatArray, FloatArray] | None:
    """The speed cap of every interval (space units per second; inf: none), and the part of
    it the eases into holds and ends make (without the accents); None if there is none."""
    m = len(speed)
    h = float(grid[1] - grid[0])
    cap = np.full(m, np.inf)
    any_cap = False
    mid = (np.arange(m) + 0.5) * h  # interval midpoints, seconds from the start
    own = segment_quantile(speed, label, CRUISE_QUANTILE)  # each move's own pace
    typical = typical_speed(speed[~held]) if np.any(~held) else 0.0
    # halvings that fit in EASE_SHARE of each move
    zone = EASE_SHARE * np.bincount(label, minlength=len(own)) * h / HALVING_TIME
    halvings = EASE_HALVINGS * shape.exaggeration
    if halvings > 0 and len(starts):
        # a long move eases from the typical pace of the whole motion (from its own if
        # slower), so that the frame touching a hold moves the same small share of the
        # typical spacing after a fast move as after a slow one; a short move from its own
        # pace (a flick would otherwise be flattened into an even tween)
        pace = own * short + np.minimum(own, EASE_PACE * typical) * (1.0 - short)
        left = np.full(m + 1, -np.inf)
        left[stops] = stops * h
        right = np.full(m + 1, np.inf)
        right[starts] = starts * h
        since = mid - np.maximum.accumulate(left)[:m]
        until = np.minimum.accumulate(right[::-1])[::-1][:m] - mid
        dist = np.minimum(since, until)
        # (a short move — a flick — is played as drawn, its own slow start and end included)
        dist = np.where(short[label] >= 1.0, np.inf, dist)
        depth = halvings * (1.0 - short)
        want = np.bincount(
            label, weights=np.where(np.isfinite(dist), speed, 0.0), minlength=len(own)
        )
        cap = np.minimum(cap, _ease_cap(dist, label, pace, own, zone, depth, want))
        any_cap = True
    if shape.ends == "rest":
        reach = max(1, round(END_REACH / h))
        for first, dist in ((0, mid), (m - 1, mid[-1] + 0.5 * h - mid)):
            if held[first]:
                continue  # the motion already rests there
            k = label[first]
            inside = label == k
            near = speed[:reach] if first == 0 else speed[-reach:]
            pace = float(near.max())
            if float(near.mean()) <= END_DRAWN_REST * typical or pace <= 0:
                continue  # the drawing already starts (ends) from rest
            # (a short move — a flick — is played as drawn: it starts and ends as drawn too)
            depth = min(math.log2(pace / (END_SHARE * typical)), float(zone[k]))
            depth *= 1.0 - float(short[k])
            if depth <= 0:
                continue
            power = np.minimum(dist / HALVING_TIME - depth, 60.0)
            cap = np.where(inside, np.minimum(cap, pace * np.exp2(power)), cap)
            any_cap = True
    return (cap, cap) if any_cap else None


def _ease_cap(
    dist: FloatArray,
    label: IntArray,
    pace: FloatArray,
    own: FloatArray,
    zone: FloatArray,
    halvings: FloatArray,
    want: FloatArray,
) -> FloatArray:
    """pace · 2^(s · d/`HALVING_TIME` − n) for intervals ``dist`` seconds from a hold.

    n is ``halvings`` (per move); s (halvings a frame) is 1, or up to `MAX_EASE_STEEPNESS`
    where a move is too short for its ease: where the ease would not reach the move's ``own``
    pace within its ``zone`` (frames), or where the caps would leave less room than the
    move's speeds ``want`` (summed per move) — then the in-betweens would have to be pushed
    up and the ease with them. Past that the ease is shallower, never below `MIN_HALVINGS`,
    and a move that cannot fit even those eases from a faster pace.
    """
    climb = np.log2(np.maximum(own / np.maximum(pace, 1e-300), 1.0))
    fits = np.clip((halvings + climb) / np.maximum(zone, 1e-300), 1.0, MAX_EASE_STEEPNESS)
    near = np.isfinite(dist)

    def cap(steep: FloatArray, label: IntArray, dist: FloatArray) -> FloatArray:
        room = steep * zone - climb
        depth = np.minimum(halvings, np.maximum(room, MIN_HALVINGS))
        start = pace * np.exp2(np.maximum(MIN_HALVINGS - room, 0.0))
        power = np.minimum(steep[label] * dist / HALVING_TIME - depth[label], 60.0)
        return start[label] * np.exp2(power)

    steep = fits
    # the intervals near a hold of the moves still to be checked: a move with room enough
    # keeps its steepness, so each round looks at the moves short of room in the last only
    rows = np.flatnonzero(near)
    for candidate in np.linspace(1.0, MAX_EASE_STEEPNESS, 6)[1:]:
        sub = label[rows]
        room = np.bincount(sub, weights=cap(steep, sub, dist[rows]), minlength=len(want))
        short_of_room = np.zeros(len(want), dtype=bool)
        short_of_room[sub] = True  # (checked this round)
        short_of_room &= room < want * EASE_ROOM
        if not np.any(short_of_room):
            break
        steep = np.where(short_of_room, np.maximum(steep, candidate), steep)
        rows = rows[short_of_room[sub]]
    out = np.full(len(dist), np.inf)
    out[near] = cap(steep, label[near], dist[near])
    return out
