"""The cartoon look: orientation along the path, and squash and stretch. No Qt.

A sprite placed on a motion has, beyond its position, a rotation and a deformation. Both are
computed here from the *shown* (retimed) motion, so holds and eases show in them:

- **Orientation.** The sprite's +x axis follows the direction of travel: the direction of the
  velocity smoothed over a few chart frames (a Gaussian of `SMOOTH_FRAMES` frames, symmetric,
  so it does not lag on a curve). Where the motion rests (its smoothed speed under
  `REST_SHARE` of its typical speed) the last direction is kept: no spinning at rest. Where the
  direction jumps (a reversal: out of a rest, or through one too short to stop in), the sprite
  turns the short way over `TURN_FRAMES` frames of *moving* time, so even that turn never
  happens at rest. A rigid body keeps its own rotation and, with orientation on, adds the
  path's.
- **Squash and stretch.** The sprite scales by ``sx`` along an axis (the direction of travel)
  and ``sy = 1 / sx`` across it, so its area is kept. ``log sx`` grows with speed (the distance
  travelled per frame relative to the sprite's size) and falls with deceleration (the spacing
  shrinking from frame to frame), both saturating, scaled by the look's squash amount (0–1).
  It is 0 — the sprite round — wherever the motion has been still for longer than the
  smoothing's reach (3 σ). A simulated rigid body with recorded contacts squashes against each
  contact's normal for a few frames instead of squashing with deceleration (its decelerations
  are its contacts).

Several squashes along different axes add as traceless symmetric log-matrices
``λ (cos 2φ, sin 2φ)`` (an area-keeping deformation), so the result is always one axis and one
``sx`` with ``sx · sy = 1``.

Everything is computed once on a fine uniform grid (`GRID_SUBSTEPS` samples a chart frame) and
interpolated at any time, so the editor (at the playhead) and every writer (at its frames) read
the same function. Times are seconds, lengths sheet px, angles radians clockwise on the y-down
sheet (as the canvas draws them).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
from numpy.typing import ArrayLike

from holdframe.core.errors import HoldframeError
from holdframe.core.limits import SQUASH_MAX, SQUASH_MIN
from holdframe.core.trajectory import FloatArray

#: σ of the velocity's smoothing, chart frames: direction and speed are measured over a few
#: frames (3 σ either side), not from one frame's step.
SMOOTH_FRAMES = 1.0
#: How long a turn after a reversal takes, chart frames of moving time.
TURN_FRAMES = 3.0
#: A jump of the direction between neighbouring samples larger than this (radians) is a
#: reversal, and is turned over `TURN_FRAMES` rather than shown at once.
TURN_JUMP = math.radians(30.0)
#: The motion rests where its smoothed speed is under this share of its typical speed (the
#: 95th percentile): the direction is kept there.
REST_SHARE = 0.05
#: Samples of the fine grid per chart frame, and the most samples it may have (a longer
#: motion's grid is coarser).
GRID_SUBSTEPS = 8
MAX_GRID_SAMPLES = 200_000
#: The strongest stretch at squash 1: ``sx`` up to 1.5 (and ``sy`` down to 1/1.5).
MAX_STRETCH = 1.5
#: Speed at which the stretch reaches tanh(1) ≈ 76 % of its most: the sprite's size per
#: chart frame.
SPEED_REF = 1.0
#: Deceleration at which the squash reaches 76 % of its most: the spacing shrinking by a quarter
#: of the sprite's size per frame, per frame.
DECEL_REF = 0.25
#: Contact impulse (the body's change of velocity along the normal) at which a contact's squash
#: reaches 76 % of its most: half the sprite's size per frame.
CONTACT_REF = 0.5
#: σ of a contact's squash, chart frames (it lasts 3 σ either side of the contact).
CONTACT_FRAMES = 1.0
#: Gaussians are cut at this many σ, so a still motion is exactly round beyond their reach.
TRUNCATE = 3.0
#: A stretch (log sx) smaller than this is none: a hold whose poses differ by rounding is
#: exactly round, as exports make such a hold exactly still (`io.HOLD_TOLERANCE`).
MIN_STRETCH = 1e-6


class Shown(Protocol):
    """What the deformation reads of a result (`core.methods.MethodResult`)."""

    @property
    def start(self) -> float: ...

    @property
    def end(self) -> float: ...

    def at(self, times: ArrayLike) -> FloatArray: ...

    def warp(self, times: ArrayLike) -> FloatArray | None: ...


@dataclass(frozen=True)
class Pose:
    """A sprite's rotation and deformation at some times (arrays of one length).

    Its linear map (`matrix`) is ``R(axis) · diag(sx, sy) · R(angle − axis)``: the picture is
    turned by ``angle``, then scaled by ``sx`` along ``axis`` and ``sy`` across it.

    Attributes:
        angle: the picture's rotation, radians clockwise on the sheet (continuous: no wraps).
        axis: the direction ``sx`` applies along, radians (the direction of travel unless a
            contact squashes along its normal; continuous).
        sx: scale along ``axis``; ``sy``: across it. ``sx · sy = 1``.
    """

    angle: FloatArray
    axis: FloatArray
    sx: FloatArray
    sy: FloatArray

    def __len__(self) -> int:
        return len(self.angle)

    def matrix(self) -> FloatArray:
        """The linear map (N × 2 × 2) taking the picture's own coordinates (px from its anchor,
        y down) to the sheet's."""
        return rotation(self.axis) @ _diag(self.sx, self.sy) @ rotation(self.angle - self.axis)


def rotation(angle: ArrayLike) -> FloatArray:
    """Rotation matrices (N × 2 × 2) by ``angle`` radians, clockwise on a y-down sheet."""
    a = np.atleast_1d(np.asarray(angle, dtype=np.float64))
    c, s = np.cos(a), np.sin(a)
    return np.stack([np.stack([c, -s], axis=-1), np.stack([s, c], axis=-1)], axis=-2)


def _diag(sx: FloatArray, sy: FloatArray) -> FloatArray:
    out = np.zeros((len(sx), 2, 2))
    out[:, 0, 0], out[:, 1, 1] = sx, sy
    return out


def decompose(matrix: ArrayLike, axis_near: ArrayLike) -> Pose:
    """The `Pose` of area-keeping maps ``matrix`` (N × 2 × 2; what a player measured), its axis
    chosen nearest ``axis_near`` (radians): the inverse of `Pose.matrix` for tests and readers
    of exported files."""
    m = np.asarray(matrix, dtype=np.float64).reshape(-1, 2, 2)
    near = np.broadcast_to(np.asarray(axis_near, dtype=np.float64), (len(m),))
    # polar decomposition m = P · R(angle): P symmetric positive with det 1
    u, s, vt = np.linalg.svd(m)
    rot = u @ vt
    angle = np.arctan2(rot[:, 1, 0], rot[:, 0, 0])
    p = m @ np.transpose(rot, (0, 2, 1))
    log_l = np.log(np.maximum(s[:, 0], 1e-300))
    phi = 0.5 * np.arctan2(p[:, 0, 1] + p[:, 1, 0], p[:, 0, 0] - p[:, 1, 1])
    axis, lam = _nearest_axis(phi, log_l, near)
    return Pose(angle, axis, np.exp(lam), np.exp(-lam))


@dataclass(frozen=True)
class Deformation:
    """A track's rotation and deformation over its shown motion, readable at any time.

    Attributes:
        t: the fine grid's times (s, the track's own output time).
        travel: the direction of travel on it (radians, held through rests, continuous).
        axis: the squash axis on it (radians, continuous).
        stretch: ``log sx`` on it (0: round).
        orient: whether the picture's +x axis turns with the direction of travel.
        own_angle: a rigid body's own rotation at any output times (radians), or None.
    """

    t: FloatArray
    travel: FloatArray
    axis: FloatArray
    stretch: FloatArray
    orient: bool = False
    own_angle: Callable[[FloatArray], FloatArray] | None = None

    @property
    def identity(self) -> bool:
        """Whether the picture never turns or deforms (every pose's map is the identity)."""
        return not self.orient and self.own_angle is None and not np.any(self.stretch)

    @property
    def deforms(self) -> bool:
        """Whether the picture is ever squashed or stretched."""
        return bool(np.any(self.stretch))

    def at(self, times: ArrayLike) -> Pose:
        """The pose at output ``times`` (s; held at the first and last pose outside them)."""
        t = np.atleast_1d(np.asarray(times, dtype=np.float64))
        travel = np.interp(t, self.t, self.travel)
        lam = np.interp(t, self.t, self.stretch)
        axis = np.interp(t, self.t, self.axis)
        angle = travel if self.orient else np.zeros(len(t))
        if self.own_angle is not None:
            angle = angle + np.asarray(self.own_angle(t), dtype=np.float64)
        return Pose(angle, axis, np.exp(lam), np.exp(-lam))


def still(start: float = 0.0, end: float = 1.0) -> Deformation:
    """A deformation that never turns nor deforms."""
    t = np.array([start, max(end, start)], dtype=np.float64)
    z = np.zeros(2)
    return Deformation(t, z, z.copy(), z.copy())


def check_squash(value: object, where: str = "squash") -> float:
    """A squash and stretch amount: a number from `SQUASH_MIN` to `SQUASH_MAX`."""
    if (
        isinstance(value, bool)
        or not isinstance(value, int | float)
        or not (math.isfinite(value) and SQUASH_MIN <= value <= SQUASH_MAX)
    ):
        raise HoldframeError(f"{where}: must be a number from {SQUASH_MIN:g} to {SQUASH_MAX:g}")
    return float(value)


def check_contacts(value: Any, where: str = "rigid_body.contacts") -> FloatArray:
    """Contacts ``[[t, nx, ny, impulse], …]`` as a K × 4 array: finite times (s), a unit-ish
    normal (sheet axes, pointing from the surface to the body), an impulse ≥ 0 (px/s)."""
    if not isinstance(value, list | tuple | np.ndarray):
        raise HoldframeError(f"{where}: must be a list of [t, nx, ny, impulse]")
    rows = []
    for i, row in enumerate(value):
        if (
            not isinstance(row, list | tuple | np.ndarray)
            or len(row) != 4
            or not all(
                not isinstance(v, bool) and isinstance(v, int | float | np.floating) for v in row
            )
        ):
            raise HoldframeError(f"{where}[{i}]: must be 4 numbers [t, nx, ny, impulse]")
        t, nx, ny, j = (float(v) for v in row)
        if not all(math.isfinite(v) and abs(v) <= 1e12 for v in (t, nx, ny, j)):
            raise HoldframeError(f"{where}[{i}]: must be finite numbers")
        if j < 0 or math.hypot(nx, ny) < 1e-9:
            raise HoldframeError(f"{where}[{i}]: needs a normal and an impulse of at least 0")
        rows.append((t, nx, ny, j))
    return np.asarray(rows, dtype=np.float64).reshape(-1, 4)


def deformation(
    shown: Shown,
    *,
    fps: float,
    size: float,
    orient: bool = False,
    squash: float = 0.0,
    own_angle: Callable[[FloatArray], FloatArray] | None = None,
    contacts: ArrayLike | None = None,
) -> Deformation:
    """The rotation and deformation of a sprite of ``size`` px on the shown motion ``shown``.

    Args:
        shown: the shown result: ``at(times)`` (poses, the first two coordinates x, y in px),
            ``warp(times)`` (the original time shown, or None), ``start``/``end`` (s).
        fps: the chart rate (frames per second) the "few frames" of smoothing are counted in.
        size: the sprite's larger side, px (speeds are measured in sizes per frame).
        orient: whether the picture's +x axis follows the direction of travel.
        squash: squash and stretch amount, 0 (none) to 1.
        own_angle: a rigid body's own rotation at output times (radians), kept and added to.
        contacts: a rigid body's contacts ``[[t, nx, ny, impulse], …]`` (t the *original* time,
            the normal from the surface to the body, the impulse per unit mass in px/s), or
            None (the body squashes with deceleration, as a sketch does).
    """
    squash = check_squash(squash)
    if not (math.isfinite(fps) and fps > 0 and math.isfinite(size) and size > 0):
        raise HoldframeError("deformation: the chart rate and the sprite size must be positive")
    start, end = float(shown.start), float(shown.end)
    if not orient and squash == 0.0:
        out = still(start, end)
        return Deformation(out.t, out.travel, out.axis, out.stretch, False, own_angle)
    t, h = _grid(start, end, fps)
    poses = np.asarray(shown.at(t), dtype=np.float64)
    if poses.ndim != 2 or poses.shape[1] < 2 or len(t) < 3:
        out = still(start, end)
        return Deformation(out.t, out.travel, out.axis, out.stretch, orient, own_angle)
    xy = poses[:, :2]
    sigma = SMOOTH_FRAMES / fps / h  # samples
    from scipy.ndimage import gaussian_filter1d  # on first need: a slow import

    v = gaussian_filter1d(np.gradient(xy, h, axis=0), sigma, axis=0, mode="nearest",
                          truncate=TRUNCATE)  # fmt: skip
    speed = np.hypot(v[:, 0], v[:, 1])
    moving = speed > max(REST_SHARE * float(np.percentile(speed, 95)), 1e-12)
    travel = _travel(v, moving, h * fps)
    lam_vec = np.zeros((len(t), 2))
    if squash > 0:
        most = squash * math.log(MAX_STRETCH)
        per_frame = speed / fps / size  # sizes per frame
        stretch = np.tanh(per_frame / SPEED_REF)
        if contacts is None:
            slowing = np.maximum(-np.gradient(speed, h), 0.0) / fps**2 / size
            stretch = stretch - np.tanh(slowing / DECEL_REF)
        lam = most * np.clip(stretch, -1.0, 1.0)
        lam_vec += lam[:, None] * np.c_[np.cos(2 * travel), np.sin(2 * travel)]
        if contacts is not None:
            lam_vec += _contact_squash(shown, check_contacts(contacts), t, fps, size, most)
        magnitude = np.hypot(lam_vec[:, 0], lam_vec[:, 1])
        over = magnitude > most
        lam_vec[over] *= (most / magnitude[over])[:, None]
    magnitude = np.hypot(lam_vec[:, 0], lam_vec[:, 1])
    phi = 0.5 * np.arctan2(lam_vec[:, 1], lam_vec[:, 0])
    axis, lam = _nearest_axis(phi, magnitude, travel)
    round_ = magnitude < MIN_STRETCH
    axis[round_], lam[round_] = travel[round_], 0.0
    return Deformation(t, travel, axis, lam, orient, own_angle)


def _grid(start: float, end: float, fps: float) -> tuple[FloatArray, float]:
    """A uniform grid over [start, end] (s) of `GRID_SUBSTEPS` samples a frame (at most
    `MAX_GRID_SAMPLES`), and its step (s)."""
    span = max(end - start, 0.0)
    n = min(max(math.ceil(span * fps * GRID_SUBSTEPS) + 1, 3), MAX_GRID_SAMPLES)
    t = np.linspace(start, start + span, n)
    return t, (span / (n - 1) if span > 0 else 1.0 / (fps * GRID_SUBSTEPS))


def _travel(v: FloatArray, moving: FloatArray, frames_per_sample: float) -> FloatArray:
    """The direction of travel (radians, continuous): the smoothed velocity's where moving,
    the last one kept through rests (the first one before the motion starts), and each jump of
    more than `TURN_JUMP` turned the short way over `TURN_FRAMES` frames of moving time."""
    n = len(v)
    if not moving.any():
        return np.zeros(n)
    raw = np.arctan2(v[:, 1], v[:, 0])
    idx = np.where(moving, np.arange(n), -1)
    np.maximum.accumulate(idx, out=idx)
    first = int(np.argmax(moving))
    idx[idx < 0] = first
    held = raw[idx]
    step = np.diff(held)
    step = (step + np.pi) % (2 * np.pi) - np.pi  # each step the short way
    jumps = np.flatnonzero(np.abs(step) > TURN_JUMP)
    smooth_steps = step.copy()
    smooth_steps[jumps] = 0.0
    out = held[0] + np.r_[0.0, np.cumsum(smooth_steps)]
    if len(jumps):
        moved = np.cumsum(moving) * frames_per_sample  # moving time, frames
        for j in jumps:  # the turn's remaining part fades out over TURN_FRAMES of moving
            u = (moved[j + 1 :] - moved[j + 1]) / TURN_FRAMES
            fade = np.where(u < 1.0, 1.0 - _smoothstep(np.clip(u, 0.0, 1.0)), 0.0)
            out[j + 1 :] += step[j] * (1.0 - fade)
    return out


def _smoothstep(u: FloatArray) -> FloatArray:
    return u * u * (3.0 - 2.0 * u)


def _nearest_axis(
    phi: FloatArray, lam: FloatArray, near: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """The same deformations as (``phi``, ``lam``) — stretch ``e^lam`` along ``phi`` — with each
    axis the one of ``phi + k·90°`` nearest ``near`` (``lam`` negated for odd k)."""
    k = np.round((near - phi) / (np.pi / 2))
    axis = phi + k * (np.pi / 2)
    lam = np.where(k % 2 == 0, lam, -lam)
    return axis, lam


def _contact_squash(
    shown: Shown, contacts: FloatArray, t: FloatArray, fps: float, size: float, most: float
) -> FloatArray:
    """The contacts' squashes on grid ``t`` as log-matrix vectors (N × 2): each a Gaussian
    pulse of `CONTACT_FRAMES` around the output time that first shows its original time,
    squashing along its normal."""
    out = np.zeros((len(t), 2))
    if not len(contacts):
        return out
    warp = shown.warp(t)
    source = t if warp is None else np.asarray(warp, dtype=np.float64)
    reach = TRUNCATE * CONTACT_FRAMES / fps
    for tc, nx, ny, impulse in contacts:
        if not (source[0] <= tc <= source[-1]) or impulse <= 0:
            continue
        k = int(np.searchsorted(source, tc, side="left"))
        if k == 0:
            when = t[0]
        else:  # between the grid samples around it
            a, b = source[k - 1], source[k]
            when = t[k - 1] + (t[k] - t[k - 1]) * ((tc - a) / (b - a) if b > a else 1.0)
        near = np.abs(t - when) <= reach
        if not near.any():
            continue
        amount = most * math.tanh(impulse / fps / size / CONTACT_REF)
        pulse = np.exp(-0.5 * ((t[near] - when) * fps / CONTACT_FRAMES) ** 2)
        phi = math.atan2(ny, nx)
        out[near] -= (amount * pulse)[:, None] * np.array([math.cos(2 * phi), math.sin(2 * phi)])
    return out
