"""How a motion continues past its first and last pose, for the filters' kernels.

A kernel centred near an end reaches past it; these helpers add ``half`` rows on each side of a
table of values (poses, M × D) so that every tap finds a value. Three continuations:

* `mirror_pad`: the motion reflected in time about each end (the paper's filter as Holdframe
  first had it): every end looks like a reversal.
* `point_pad`: point reflection about each end pose, so the motion runs on through its ends.
* `loop_pad`: the motion repeated, each repeat translated by the end-to-end displacement, so a
  cyclic motion (a loop) continues into its next cycle, and a coordinate that only grows (the
  path length) keeps growing.

Used by `core.bilateral` and `core.pair_cache` (which share one definition, so cached and
uncached kernels see the same values).
"""

from __future__ import annotations

import numpy as np

from holdframe.core.trajectory import FloatArray

#: The names of the continuations, as `pad_for` takes them.
PADDINGS = ("mirror", "point", "loop")


def mirror_pad(poses: FloatArray, half: int) -> FloatArray:
    """Mirror ``poses`` about both ends as often as needed to add ``half`` rows on each side."""
    m = len(poses)
    if m == 1:
        return np.repeat(poses, 2 * half + 1, axis=0)
    period = 2 * (m - 1)
    idx = np.arange(-half, m + half) % period
    idx = np.where(idx >= m, period - idx, idx)
    return poses[idx]


def point_pad(values: FloatArray, half: int) -> FloatArray:
    """``values`` (M × D) continued ``half`` rows past both ends by point reflection.

    Row −k is 2·v₀ − v_k and row M−1+k is 2·v_end − v_{M−1−k}: the motion runs on through its
    first and last pose (repeated, with the drift that implies, for very short motions).
    """
    m = len(values)
    if m == 1:
        return np.repeat(values, 2 * half + 1, axis=0)
    out = np.empty((m + 2 * half, values.shape[1]))
    out[half : half + m] = values
    if half == 0:
        return out
    period = 2 * (m - 1)
    q, r = np.divmod(np.r_[np.arange(-half, 0), np.arange(m, m + half)], period)
    first, last = values[0], values[-1]
    inside = (r <= m - 1)[:, None]
    base = np.where(
        inside, values[np.minimum(r, m - 1)], 2 * last - values[np.clip(period - r, 0, m - 1)]
    )
    rows = base + (2 * q)[:, None] * (last - first)
    out[:half] = rows[:half]
    out[half + m :] = rows[half:]
    return out


def loop_pad(values: FloatArray, half: int) -> FloatArray:
    """``values`` (M × D, the first and last row the same moment of a cycle) continued ``half``
    rows past both ends by repeating the cycle.

    Row M−1+k is v_k + (v_end − v₀) and row −k is v_{M−1−k} − (v_end − v₀): each repeat is
    translated by the end-to-end displacement, which is zero for a closed loop in space and the
    total path length for the path-length coordinate.
    """
    m = len(values)
    if m == 1:
        return np.repeat(values, 2 * half + 1, axis=0)
    period = m - 1
    q, r = np.divmod(np.arange(-half, m + half), period)
    return values[r] + q[:, None] * (values[-1] - values[0])


def pad_for(kind: str):
    """The padding function named ``kind`` (one of `PADDINGS`)."""
    return {"mirror": mirror_pad, "point": point_pad, "loop": loop_pad}[kind]
