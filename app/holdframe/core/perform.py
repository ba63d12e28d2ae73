"""Performance timing (after Terra & Metoyer 2004): act the timing out along the path. No Qt.

A *take* is a timed path (times in seconds, (x, y) points) dragged roughly along a motion's
path. Its progress along the path becomes the motion's timing:

1. Each take sample is projected onto the path: the arc length of the nearest point, chosen for
   all samples at once so that progress never runs backwards (a dynamic programme over arc
   positions minimising the summed squared distances; a path that doubles back or crosses
   itself is followed in its own order), then refined onto the path between grid points.
   Samples where the take rests get the same progress: a pause is a hold.
2. The progress is stretched so the take's first sample is the path's start and its last the
   path's end (the performance plays the whole motion).
3. Arc length becomes an original time τ (the time the motion passed that point), and the
   performed motion at take time t shows the original pose at τ(t): every pose is an original
   pose, exactly on the path, and the motion lasts as long as the take.

The path is the motion's first two pose coordinates: (x, y) of a stroke, of in-betweened
keyframes and of a rigid body; a capture's root in the ground plane (root x and z, top view).
Where the path does not move (an original hold, a rigid body turning on the spot, a capture's
root standing while the body moves) the performance passes in no time: it is timed by travel.

How each kind is represented after a performance (`performed_motion`):

* a stroke: its own path sampled at the take's times (poses x(τ(t)), pressure p(τ(t)));
* a rigid body: the same, its orientation with it (angle(τ(t))), its scene kept;
* a capture: the capture played through the warp, as `sources.bvh.through_warp` does: the same
  hierarchy and frame rate, frame i the original pose at τ(i · frame time);
* keyframes: still keyframes, each key at the moment the take reaches it and held as long as
  the take rests at it (the in-betweening between keys stays even, so a pause away from every
  key is not kept: keys are timed, not frames); their path is unchanged and they stay editable.

The capture speed (`scene.model.CAPTURE_SPEEDS`) scales the take's timestamps: a drag at ¼×
real time plays four times faster. With pen pressure and an ``emphasis``, every pause is
lengthened where the pen pressed harder than it did on the rest of the take (the shot grows by
the added time; the moves keep their spacing).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from holdframe.core.errors import HoldframeError
from holdframe.core.limits import MAX_EMPHASIS, MIN_TIME_STEP
from holdframe.core.path_edit import HOLD_EPS, arc_lengths, point_at
from holdframe.core.trajectory import FloatArray, Trajectory

#: The projection's work bound: take samples × arc positions of the dynamic programme.
MAX_PROJECTION_CELLS = 4_000_000
#: Arc positions of the projection's grid (fewer for a long take, by the bound above).
MAX_GRID, MIN_GRID = 4000, 200
#: A take whose median distance from the path exceeds this share of the path's length is not
#: "along the path".
MAX_TAKE_DISTANCE = 0.25
#: A take must cover at least this share of the path (it is then stretched to all of it).
MIN_TAKE_COVER = 0.25
#: An original sample that would come this close (s) to a take sample is left out.
CORNER_GAP = 1e-6
#: A take pause shorter than this (s) is not a hold a keyframe keeps.
MIN_KEY_HOLD = 0.04
#: A pause within this share of the path's length of a key is that key's hold.
KEY_REACH = 0.03


@dataclass(frozen=True)
class Performance:
    """A performance's timing.

    Attributes:
        t: output times, seconds (the take's, scaled by the capture speed, from the motion's
            start).
        source_t: τ(t): the original time whose pose is shown at each output time.
        progress: the arc length along the path (space units) at each output time.
        length: the path's length, space units.
        cover: the share of the path the take covered as drawn (0 … 1), before it was
            stretched to all of it.
    """

    t: FloatArray
    source_t: FloatArray
    progress: FloatArray
    length: float
    cover: float = 1.0

    @property
    def duration(self) -> float:
        return float(self.t[-1] - self.t[0])

    def warp(self, times: ArrayLike) -> FloatArray:
        """τ at arbitrary output times (seconds)."""
        return np.interp(np.atleast_1d(np.asarray(times, dtype=float)), self.t, self.source_t)


def path_columns(motion) -> tuple[int, int]:
    """The pose columns a take is drawn against: (x, y), or a capture's root (x, z)."""
    d = motion.trajectory.dim
    if motion.spec.draws_skeleton:
        return d - 3, d - 1
    if d < 2:
        raise HoldframeError("perform: the motion needs a path of two coordinates (x, y)")
    return 0, 1


def check_speed(speed: object) -> float:
    from holdframe.scene.model import CAPTURE_SPEEDS

    if isinstance(speed, bool) or not isinstance(speed, int | float) or speed not in CAPTURE_SPEEDS:
        raise HoldframeError(
            f"speed: must be one of {', '.join(f'{v:g}' for v in CAPTURE_SPEEDS)}, got {speed!r}"
        )
    return float(speed)


def project_progress(path: FloatArray, take: FloatArray) -> FloatArray:
    """The arc length (space units) along the polyline ``path`` (N × 2) of each take point
    (M × 2): nearest in summed squared distance under progress that never decreases."""
    s_of = arc_lengths(path)
    length = float(s_of[-1])
    m = len(take)
    count = int(
        min(MAX_GRID, max(MIN_GRID, 2 * len(path)), max(MIN_GRID, MAX_PROJECTION_CELLS // m))
    )
    grid = np.linspace(0.0, length, count)
    q = point_at(path, s_of, grid)
    cost = np.sum((q - take[0]) ** 2, axis=1)
    back = np.empty((m, count), dtype=np.int32)
    index = np.arange(count, dtype=np.int32)
    for k in range(1, m):
        best = np.minimum.accumulate(cost)
        back[k] = np.maximum.accumulate(np.where(cost <= best, index, 0))
        cost = best + np.sum((q - take[k]) ** 2, axis=1)
    chosen = np.empty(m, dtype=np.int64)
    chosen[-1] = int(np.argmin(cost))
    for k in range(m - 1, 0, -1):
        chosen[k - 1] = back[k, chosen[k]]
    # refined: the nearest point on the grid's two segments around the chosen position
    best_s = grid[chosen].copy()
    best_d = np.sum((q[chosen] - take) ** 2, axis=1)
    for lo in (chosen - 1, chosen):
        ok = (lo >= 0) & (lo + 1 < count)
        a, b = q[np.clip(lo, 0, count - 2)], q[np.clip(lo + 1, 1, count - 1)]
        d = b - a
        span = np.maximum(np.sum(d * d, axis=1), 1e-300)
        u = np.clip(np.sum((take - a) * d, axis=1) / span, 0.0, 1.0)
        foot = a + u[:, None] * d
        dist = np.sum((foot - take) ** 2, axis=1)
        better = ok & (dist < best_d)
        s = grid[np.clip(lo, 0, count - 2)] + u * (grid[1] - grid[0])
        best_s[better], best_d[better] = s[better], dist[better]
    progress = np.maximum.accumulate(best_s)
    # where the take rests its progress rests (a pause is a hold, not a slow creep)
    still = np.r_[False, np.hypot(*np.diff(take, axis=0).T) <= HOLD_EPS]
    for k in np.flatnonzero(still):
        progress[k] = progress[k - 1]
    return progress


def source_times(path: FloatArray, times: FloatArray, progress: FloatArray) -> FloatArray:
    """The original time at which the motion (``path`` at ``times``) passes each arc length
    of ``progress``; where the path rests, the time it leaves."""
    s_of = arc_lengths(path)
    seg = np.diff(s_of)
    moving = np.flatnonzero(seg > 0)
    if not len(moving):
        return np.full(len(progress), times[0])
    starts = s_of[moving]
    j = np.clip(np.searchsorted(starts, progress, side="right") - 1, 0, len(moving) - 1)
    i = moving[j]
    u = np.clip((progress - s_of[i]) / seg[i], 0.0, 1.0)
    return times[i] + u * (times[i + 1] - times[i])


def performance(
    motion,
    take: Trajectory,
    speed: float = 1.0,
    pressure: ArrayLike | None = None,
    emphasis: float = 0.0,
) -> Performance:
    """The timing a take gives ``motion`` (a `holdframe.motion.Motion` of any kind).

    ``take``: times (s) and points whose first two columns are drawn against the path (see
    `path_columns`); ``speed``: the capture speed it was made at; ``pressure`` (one per take
    sample, 0–1) with ``emphasis`` (0–`MAX_EMPHASIS`): pauses lengthened by up to
    ``emphasis`` × their length where the pen pressed harder than its median.
    """
    speed = check_speed(speed)
    emphasis = _check_emphasis(emphasis)
    if take.dim < 2:
        raise HoldframeError("timing take: its points must be (x, y)")
    traj = motion.trajectory
    cols = path_columns(motion)
    path = traj.points[:, cols]
    length = float(arc_lengths(path)[-1])
    if length <= HOLD_EPS:
        raise HoldframeError(
            "perform: the motion's path does not move; there is nothing to act out"
        )
    drawn = take.points[:, :2]
    # the rough take's distance from the path: a take drawn elsewhere is a mistake, said so
    from holdframe.core.path_edit import closest_on_path

    sample = drawn[:: max(1, len(drawn) // 200)]
    median = float(np.median([closest_on_path(path, p)[1] for p in sample]))
    if median > MAX_TAKE_DISTANCE * length:
        raise HoldframeError(
            f"timing take: is not drawn along the path (it runs {median:,.0f} units from it "
            f"on the whole, on a path {length:,.0f} long); drag along the path"
        )
    progress = project_progress(path, drawn)
    low, high = float(progress[0]), float(progress[-1])
    if high - low < MIN_TAKE_COVER * length:
        share = 100 * (high - low) / length
        raise HoldframeError(
            f"timing take: does not move along the path (it covers {share:.0f} % of it); drag "
            "it from the path's start to its end"
        )
    progress = np.clip((progress - low) / (high - low) * length, 0.0, length)
    progress[0], progress[-1] = 0.0, length
    t = (take.t - take.t[0]) * speed
    if emphasis > 0 and pressure is not None:
        t = _emphasised(t, progress, np.asarray(pressure, dtype=float), emphasis)
    t = traj.start + t
    steps = np.diff(t)
    if np.any(steps < MIN_TIME_STEP):
        raise HoldframeError("timing take: its samples are too close in time at this capture speed")
    tau = source_times(path, traj.t, progress)
    tau = np.maximum.accumulate(np.clip(tau, traj.start, traj.end))
    tau[0], tau[-1] = traj.start, traj.end
    return Performance(t, tau, progress, length, min((high - low) / length, 1.0))


def _check_emphasis(value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise HoldframeError(f"emphasis: must be a number from 0 to {MAX_EMPHASIS:g}")
    value = float(value)
    if not (math.isfinite(value) and 0.0 <= value <= MAX_EMPHASIS):
        raise HoldframeError(f"emphasis: must be from 0 to {MAX_EMPHASIS:g}, got {value:g}")
    return value


def _emphasised(
    t: FloatArray, progress: FloatArray, pressure: FloatArray, emphasis: float
) -> FloatArray:
    """Times ``t`` with each pause (progress resting) lengthened by emphasis × (pressure above
    the take's median, as a share of what is left to full pressure) × its length."""
    if len(pressure) != len(t) or not np.all(np.isfinite(pressure)):
        raise HoldframeError("timing take: pressure must be one finite value per sample")
    base = float(np.median(pressure))
    extra = emphasis * np.clip((pressure - base) / max(1.0 - base, 1e-6), 0.0, 1.0)
    steps = np.diff(t)
    resting = np.diff(progress) <= 0
    press = 0.5 * (extra[:-1] + extra[1:])
    longer = np.where(resting, steps * (1.0 + press), steps)
    return np.r_[0.0, np.cumsum(longer)]


def performed_motion(motion, perf: Performance):
    """``motion`` played with a performance's timing, in its own kind (see the module)."""
    from holdframe.motion import Motion

    traj = motion.trajectory
    if motion.kind == "keyframes":
        return _performed_keys(motion, perf)
    if motion.spec.draws_skeleton and motion.bvh is not None:
        from holdframe.sources.bvh import frames_at

        bvh = motion.bvh
        times = np.arange(0.0, perf.duration + 1e-12, bvh.frame_time)
        if times[-1] < perf.duration - 1e-9:
            times = np.r_[times, times[-1] + bvh.frame_time]
        source = perf.warp(times + perf.t[0])
        return Motion.from_bvh(bvh.with_frames(frames_at(bvh, source - traj.start)))
    t, tau = with_corners(perf, traj.t)
    performed = Trajectory(t, traj.at(tau), field="performance")
    if motion.kind == "rigid":
        angle = np.interp(tau, traj.t, np.asarray(motion.rigid["angle"], dtype=float))
        info = {k: v for k, v in motion.rigid.items() if k != "angle"}
        if "contacts" in info:  # on the performed clock (the squash fired at the old times)
            info["contacts"] = contacts_at(info["contacts"], t, tau)
        return Motion.from_rigid(angle, performed.points[:, :2], t, info)
    pressure = None
    if motion.pressure is not None:
        pressure = np.interp(tau, traj.t, np.asarray(motion.pressure, dtype=float))
    return Motion(performed, motion.kind, pressure=pressure, data=dict(motion.data))


def contacts_at(contacts, t: FloatArray, tau: FloatArray) -> list[list[float]]:
    """A rigid body's contacts ``[[t, nx, ny, impulse], …]`` (t its original time, s) at the
    times ``t`` a performance shows their poses (``tau``: the original time shown at each,
    non-decreasing): each at the first moment the performance reaches it; those it never
    reaches are left out."""
    rows = np.asarray(contacts, dtype=float).reshape(-1, 4)
    out = []
    for tc, nx, ny, impulse in rows.tolist():
        if not tau[0] <= tc <= tau[-1]:
            continue
        i = int(np.searchsorted(tau, tc, side="left"))
        if i == 0 or tau[i] == tc:
            at = float(t[i])
        else:  # between two samples: the moment on the straight stretch between them
            at = float(t[i - 1] + (tc - tau[i - 1]) / (tau[i] - tau[i - 1]) * (t[i] - t[i - 1]))
        out.append([at, nx, ny, impulse])
    return out


def with_corners(perf: Performance, original_t: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The performance's (output time, source time) pairs with one more at every original
    sample it passes between two of its own: the performed motion's polyline then runs through
    every corner of the original path (between its own samples it would cut them)."""
    tau = perf.source_t
    inner = original_t[(original_t > tau[0]) & (original_t < tau[-1])]
    k = np.clip(np.searchsorted(tau, inner, side="right") - 1, 0, len(tau) - 2)
    span = tau[k + 1] - tau[k]
    passing = span > 0
    inner, k, span = inner[passing], k[passing], span[passing]
    out = perf.t[k] + (inner - tau[k]) / span * (perf.t[k + 1] - perf.t[k])
    if not len(out):
        return perf.t, tau
    # a corner as close to a take sample as `CORNER_GAP` moves that sample onto it (two times so
    # close cannot both be samples, and the polyline must still pass the corner); of corners
    # closer together than that, the first is kept
    tau = tau.copy()
    j = np.clip(np.searchsorted(perf.t, out), 1, len(perf.t) - 1)
    before, after = np.abs(out - perf.t[j - 1]), np.abs(perf.t[j] - out)
    near = np.minimum(before, after)
    apart = np.diff(np.r_[-np.inf, out]) > CORNER_GAP
    nearest = np.where(before <= after, j - 1, j)
    # the first and last samples keep their poses (the ends' poses are fixed)
    snap = (near <= CORNER_GAP) & apart & (nearest > 0) & (nearest < len(tau) - 1)
    nearest, inner_snap = nearest[snap], inner[snap]
    # keep time running forwards: a sample moves only between its neighbours' source times
    lo = tau[np.maximum(nearest - 1, 0)]
    hi = tau[np.minimum(nearest + 1, len(tau) - 1)]
    tau[nearest] = np.clip(inner_snap, lo, hi)
    keep = (near > CORNER_GAP) & apart
    t = np.r_[perf.t, out[keep]]
    order = np.argsort(t, kind="stable")
    return t[order], np.r_[tau, inner[keep]][order]


def _performed_keys(motion, perf: Performance):
    """Keyframes timed by a performance: key i at the first moment the take reaches it, held
    while the take rests there."""
    from holdframe.motion import Motion
    from holdframe.sources.keyframes import MAX_SPACING, MIN_SPACING

    traj = motion.trajectory
    path = traj.points[:, :2]
    key_t = np.asarray(motion.key_times, dtype=float)
    # each key's arc length on the in-betweened path (it is there at its time)
    key_s = np.interp(key_t, traj.t, arc_lengths(path))
    out_t = perf.t - perf.t[0]
    progress = perf.progress
    # arrival: the moment the take's progress first reaches the key
    after = np.clip(np.searchsorted(progress, key_s, side="left"), 1, len(progress) - 1)
    p0, p1 = progress[after - 1], progress[after]
    u = np.where(p1 > p0, (key_s - p0) / np.where(p1 > p0, p1 - p0, 1.0), 1.0)
    times = out_t[after - 1] + np.clip(u, 0.0, 1.0) * (out_t[after] - out_t[after - 1])
    holds = np.zeros(len(key_t))
    # a pause of the take near a key is that key's hold (from when the pause starts)
    rests = np.diff(progress) <= 0
    edges = np.flatnonzero(np.diff(np.r_[0, rests.astype(int), 0]))
    for a, b in zip(edges[::2], edges[1::2], strict=True):
        if out_t[b] - out_t[a] < MIN_KEY_HOLD:
            continue
        j = int(np.argmin(np.abs(key_s - progress[a])))
        if abs(key_s[j] - progress[a]) <= KEY_REACH * perf.length:
            times[j] = min(times[j], out_t[a])
            holds[j] += out_t[b] - out_t[a]
    times[0] = 0.0
    for i in range(1, len(times)):  # each key after the one before and its hold
        times[i] = max(times[i], times[i - 1] + holds[i - 1] + MIN_SPACING)
    total = times[-1] + holds[-1]
    cap = MAX_SPACING * max(len(times) - 1, 1)
    if total > cap:
        raise HoldframeError(f"perform: keyframes may take at most {MAX_SPACING:g} s per key")
    performed = Motion.from_keys(motion.keys, motion.spacing, times, holds)
    assert performed is not None
    return performed


def perform(
    motion,
    take: Trajectory,
    speed: float = 1.0,
    pressure: ArrayLike | None = None,
    emphasis: float = 0.0,
):
    """``motion`` (any kind) timed by ``take``: `performance` then `performed_motion`."""
    return performed_motion(motion, performance(motion, take, speed, pressure, emphasis))


def perform_track(
    track,
    take: Trajectory,
    speed: float = 1.0,
    pressure: ArrayLike | None = None,
    emphasis: float = 0.0,
    when: str = "",
):
    """``track`` (a `holdframe.scene.model.Track`) performed by ``take``: the performed motion
    kept as a new take (``how="perform"``) and made the active one; and the `Performance` it
    made (how much of the path the take covered: `Performance.cover`). A track without takes
    first keeps the motion it had as its first take (`Track.with_take`), so the performance
    can be undone by choosing it again."""
    from holdframe.scene.model import Take

    timing = performance(track.motion, take, speed, pressure, emphasis)
    motion = performed_motion(track.motion, timing)
    return track.with_take(Take(motion, "perform", when, check_speed(speed))), timing
