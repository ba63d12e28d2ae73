"""Edit a drawn path and keep its timing: smooth it, drag a point with a soft falloff, redraw
a section. No Qt.

A path edit moves poses, never times: every sample keeps its timestamp, so the motion still
takes as long, passes its extremes at the same moments and rests where it rested. The edits
work on the first two pose coordinates (x, y, space units: sheet px for a stroke); a rigid
body's orientation column is kept as it was.

* `smooth_path` — a Gaussian along the arc length, reaching ``radius``: the ends and every
  hold stay where they are (the smoothing fades in over ``radius`` of arc away from them), no
  point moves farther than ``radius``.
* `drag_point` — the point at arc length ``s0`` moves by ``delta``; the path around it follows
  with the falloff (1 − u²)², u = arc distance / ``radius`` (measured along the path, so a
  stretch of the path that passes close by but is elsewhere in the motion stays put).
* `redraw_section` — a stroke drawn from near the path to near the path replaces the stretch
  between the two places it starts and ends; that stretch keeps its timing by arc length (a
  sample a third of the way along it is a third of the way along the new shape), and the
  stroke's own corners become samples at the times their arc length falls at.

A *hold* is a run of samples at one pose (the pause a recording keeps as a repeated pose,
`core.trajectory.from_events`): each edit moves a hold's samples together, so it stays a hold.

`edited_motion` puts an edited trajectory back into its motion (a stroke keeps its pressure,
a rigid body its orientation); keyframes and captures are edited by their own tools.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from holdframe.core.errors import HoldframeError
from holdframe.core.limits import MAX_PATH_RADIUS, MIN_PATH_RADIUS, MIN_TIME_STEP
from holdframe.core.trajectory import FloatArray, Trajectory

#: Two poses closer than this (space units) are one pose: a hold.
HOLD_EPS = 1e-9
#: Most arc-length grid points a smoothing evaluates (the grid coarsens past it).
MAX_SMOOTH_GRID = 50_000
#: Inserted samples keep at least this far (s) from the existing ones.
INSERT_GAP = 1e-4


def check_radius(radius: object, what: str = "radius") -> float:
    """A radius in space units: `MIN_PATH_RADIUS` … `MAX_PATH_RADIUS`."""
    if isinstance(radius, bool) or not isinstance(radius, int | float | np.floating):
        raise HoldframeError(f"{what}: must be a number of px, got {radius!r}")
    value = float(radius)
    if not (math.isfinite(value) and MIN_PATH_RADIUS <= value <= MAX_PATH_RADIUS):
        raise HoldframeError(
            f"{what}: must be from {MIN_PATH_RADIUS:g} to {MAX_PATH_RADIUS:g} px, got {value:g}"
        )
    return value


class OffPath(HoldframeError):
    """A redraw's stroke that starts (or ends) farther from the path than it may.

    Attributes:
        which: ``"start"`` or ``"end"``.
        distance, reach: how far it is from the path, and how far it may be (sheet px).
    """

    def __init__(self, which: str, distance: float, reach: float) -> None:
        self.which, self.distance, self.reach = which, float(distance), float(reach)
        super().__init__(
            f"redraw: {which} the stroke on the path (within {reach:.3g} px of it; it was "
            f"{distance:.3g} px away)"
        )


def _planar(traj: Trajectory) -> FloatArray:
    if traj.dim < 2:
        raise HoldframeError("path edits need a path of two coordinates (x, y)")
    return traj.points[:, :2]


def arc_lengths(xy: FloatArray) -> FloatArray:
    """Cumulative length (space units) of the polyline ``xy`` at each of its points."""
    return np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(xy, axis=0).T))])


def hold_mask(xy: FloatArray) -> np.ndarray:
    """Whether each sample is part of a hold (the same pose as a neighbour)."""
    still = np.hypot(*np.diff(xy, axis=0).T) <= HOLD_EPS
    mask = np.zeros(len(xy), dtype=bool)
    mask[:-1] |= still
    mask[1:] |= still
    return mask


def point_at(xy: FloatArray, s_of: FloatArray, s: ArrayLike) -> FloatArray:
    """Points (M × 2) at arc lengths ``s`` along the polyline ``xy`` (arc lengths ``s_of``)."""
    q = np.atleast_1d(np.asarray(s, dtype=float))
    moving = np.r_[True, np.diff(s_of) > 0]  # a hold's repeated poses are one point
    keep_s, keep_xy = s_of[moving], xy[moving]
    if len(keep_s) < 2:
        return np.repeat(xy[:1], len(q), axis=0)
    return np.c_[np.interp(q, keep_s, keep_xy[:, 0]), np.interp(q, keep_s, keep_xy[:, 1])]


def closest_on_path(xy: FloatArray, point: ArrayLike) -> tuple[float, float]:
    """The arc length (space units) of the point of the polyline ``xy`` nearest ``point``, and
    its distance."""
    p = np.asarray(point, dtype=float)[:2]
    a, b = xy[:-1], xy[1:]
    d = b - a
    span = np.einsum("ij,ij->i", d, d)
    u = np.where(span > 0, np.einsum("ij,ij->i", p - a, d) / np.where(span > 0, span, 1), 0.0)
    u = np.clip(u, 0.0, 1.0)
    foot = a + u[:, None] * d
    dist = np.hypot(*(foot - p).T)
    i = int(np.argmin(dist))
    s = arc_lengths(xy)
    return float(s[i] + u[i] * math.sqrt(span[i])), float(dist[i])


def _with_xy(traj: Trajectory, xy: FloatArray) -> Trajectory:
    points = np.array(traj.points, dtype=float)
    points[:, :2] = xy
    return Trajectory(traj.t, points, field="path")


def smooth_path(traj: Trajectory, radius: float) -> Trajectory:
    """The path smoothed along its arc length by a Gaussian reaching ``radius`` (σ = radius/3,
    space units); every timestamp, both ends and every hold unchanged; no point moves farther
    than ``radius``."""
    radius = check_radius(radius)
    xy = _planar(traj)
    s = arc_lengths(xy)
    length = float(s[-1])
    if length <= HOLD_EPS:
        return traj
    count = min(max(math.ceil(length / (radius / 6.0)) + 1, 9), MAX_SMOOTH_GRID)
    grid = np.linspace(0.0, length, count)
    step = grid[1] - grid[0]
    on_grid = point_at(xy, s, grid)
    sigma = radius / 3.0 / step
    pad = min(math.ceil(3.0 * sigma) + 1, count - 1)
    # an odd reflection at each end: a straight end stays straight, the end is not pulled in
    head = 2 * on_grid[0] - on_grid[1 : pad + 1][::-1]
    tail = 2 * on_grid[-1] - on_grid[-pad - 1 : -1][::-1]
    padded = np.vstack([head, on_grid, tail])
    from scipy.ndimage import gaussian_filter1d  # on first need: a slow import

    smooth = gaussian_filter1d(padded, sigma, axis=0, mode="nearest", truncate=3.0)
    smooth = smooth[pad : pad + count]
    target = np.c_[np.interp(s, grid, smooth[:, 0]), np.interp(s, grid, smooth[:, 1])]
    # the ends and the holds stay put; the smoothing fades in over `radius` of arc from them
    pins = np.r_[0.0, length, s[hold_mask(xy)]]
    pins.sort()
    j = np.clip(np.searchsorted(pins, s), 1, len(pins) - 1)
    near = np.minimum(np.abs(s - pins[j - 1]), np.abs(pins[j] - s))
    u = np.clip(near / radius, 0.0, 1.0)
    weight = u * u * (3.0 - 2.0 * u)
    move = (target - xy) * weight[:, None]
    size = np.hypot(*move.T)
    too_far = size > radius
    move[too_far] *= (radius / size[too_far])[:, None]
    return _with_xy(traj, xy + move)


def falloff(distance: ArrayLike, radius: float) -> FloatArray:
    """The soft falloff of a drag: (1 − u²)² for u = distance / ``radius`` < 1, else 0."""
    u = np.asarray(distance, dtype=float) / radius
    return np.where(u < 1.0, (1.0 - u * u) ** 2, 0.0)


def drag_point(traj: Trajectory, s0: float, delta: ArrayLike, radius: float) -> Trajectory:
    """The path with its point at arc length ``s0`` moved by ``delta`` (dx, dy) and the path
    within ``radius`` of arc around it following with `falloff`; timestamps unchanged."""
    radius = check_radius(radius)
    xy = _planar(traj)
    d = np.asarray(delta, dtype=float).reshape(-1)[:2]
    if not np.all(np.isfinite(d)):
        raise HoldframeError("drag: the distance moved must be finite")
    s = arc_lengths(xy)
    weight = falloff(np.abs(s - float(s0)), radius)
    return _with_xy(traj, xy + weight[:, None] * d)


def redraw_section(traj: Trajectory, stroke: ArrayLike, reach: float) -> Trajectory:
    """The path with the stretch between where ``stroke`` (M × 2, drawn either way) starts and
    ends replaced by the stroke's shape; both ends of the stroke must lie within ``reach``
    (space units) of the path. The stretch keeps its timing by arc length: a sample at a
    fraction f of it goes to the fraction f of the new shape (joined to the path at both ends),
    and the stroke's corners become samples at the times of their fractions."""
    reach = check_radius(reach, "reach")
    xy = _planar(traj)
    pts = np.asarray(stroke, dtype=float)
    if pts.ndim != 2 or pts.shape[1] < 2 or len(pts) < 2 or not np.all(np.isfinite(pts)):
        raise HoldframeError("redraw: the stroke must be two or more finite (x, y) points")
    pts = pts[:, :2]
    pts = pts[np.r_[True, np.hypot(*np.diff(pts, axis=0).T) > HOLD_EPS]]
    if len(pts) < 2:
        raise HoldframeError("redraw: the stroke does not move")
    s = arc_lengths(xy)
    sa, da = closest_on_path(xy, pts[0])
    sb, db = closest_on_path(xy, pts[-1])
    if da > reach or db > reach:
        which = "start" if da > reach else "end"
        raise OffPath(which, da if which == "start" else db, reach)
    if sa > sb:
        pts, sa, sb = pts[::-1], sb, sa
    if sb - sa <= max(1e-6 * s[-1], HOLD_EPS):
        raise HoldframeError("redraw: start and end the stroke at two different places on the path")
    # the new shape, bent to meet the path exactly where the stroke starts and ends
    g = arc_lengths(pts)
    g = g / g[-1]
    ends = point_at(xy, s, [sa, sb])
    shape = pts + (1 - g)[:, None] * (ends[0] - pts[0]) + g[:, None] * (ends[1] - pts[-1])

    def on_shape(fraction: FloatArray) -> FloatArray:
        return np.c_[np.interp(fraction, g, shape[:, 0]), np.interp(fraction, g, shape[:, 1])]

    inside = (s >= sa) & (s <= sb)
    new_xy = xy.copy()
    new_xy[inside] = on_shape((s[inside] - sa) / (sb - sa))
    # the time at each arc length: past a drawn pause's arc length, from the time it stops
    # resting (from the time it starts, a corner just past the pause got a time inside it,
    # and the pose left the pause and came back within it); at it, the time it starts
    moves = np.diff(s) > 0
    first, last = np.r_[True, moves], np.r_[moves, True]
    ends_of_runs = first | last
    arcs = np.r_[sa, sa + g[1:-1] * (sb - sa), sb]
    time_at = np.interp(arcs, s[ends_of_runs], traj.t[ends_of_runs])
    on_a_run = np.isin(arcs, s[first])  # exactly at a sample's arc length: its first time
    time_at[on_a_run] = np.interp(arcs[on_a_run], s[first], traj.t[first])
    shape_at = np.vstack([shape[:1], shape[1:-1], shape[-1:]])
    far = np.min(np.abs(time_at[:, None] - traj.t[None, :]), axis=1) >= INSERT_GAP
    new_t = time_at[far]
    new_t = new_t[np.r_[True, np.diff(new_t) >= INSERT_GAP]] if len(new_t) else new_t
    keep = np.isin(time_at, new_t)
    times = np.r_[traj.t, time_at[keep]]
    order = np.argsort(times, kind="stable")
    rest = traj.at(time_at[keep])  # the other pose columns (an orientation) at the new times
    rest[:, :2] = shape_at[keep]
    points = np.array(traj.points, dtype=float)
    points[:, :2] = new_xy
    all_points = np.vstack([points, rest])[order]
    all_times = times[order]
    good = np.r_[True, np.diff(all_times) >= MIN_TIME_STEP]
    return Trajectory(all_times[good], all_points[good], field="path")


def edited_motion(motion, traj: Trajectory):
    """``motion`` with its path edited to ``traj`` (the same times, or more: a redraw adds
    samples): a stroke keeps its pressure (interpolated at new samples), a rigid body its
    orientation and scene. Keyframes and captures are refused: their keys and joints are
    edited by their own tools."""
    from holdframe.motion import Motion

    old = motion.trajectory
    if motion.kind == "sketch":
        pressure = None
        if motion.pressure is not None:
            pressure = np.interp(traj.t, old.t, np.asarray(motion.pressure, dtype=float))
        return Motion(traj, "sketch", pressure=pressure)
    if motion.kind == "rigid":
        angle = np.interp(traj.t, old.t, np.asarray(motion.rigid["angle"], dtype=float))
        info = {k: v for k, v in motion.rigid.items() if k != "angle"}
        return Motion.from_rigid(angle, traj.points[:, :2], traj.t, info)
    label = motion.spec.label
    tool = "their keys (Keyframe mode)" if motion.spec.keyed else "another tool"
    raise HoldframeError(
        f"path edits work on strokes and rigid bodies; a {label} track is edited by {tool}"
    )
