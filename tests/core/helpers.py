"""Independent geometry used by the tests to check the filter (not the code under test)."""

from __future__ import annotations

import numpy as np


def distance_to_polyline(points: np.ndarray, polyline: np.ndarray) -> np.ndarray:
    """Smallest Euclidean distance from each of ``points`` (M × D) to the polyline (N × D)."""
    a = polyline[:-1][None, :, :]
    b = polyline[1:][None, :, :]
    p = points[:, None, :]
    ab = b - a
    denom = np.maximum((ab * ab).sum(-1), 1e-300)
    u = np.clip(((p - a) * ab).sum(-1) / denom, 0.0, 1.0)[..., None]
    closest = a + u * ab
    return np.sqrt(((p - closest) ** 2).sum(-1)).min(axis=1)


def share_near_extremes(values: np.ndarray, amplitude: float, centre: float = 0.0) -> float:
    """Share of samples whose value is within 10 % of the amplitude from ±amplitude."""
    return float(np.mean(np.abs(values - centre) > 0.9 * amplitude))


def spike_share(times: np.ndarray, poses: np.ndarray, window: float = 0.25) -> float:
    """Share of frames faster than twice the median speed of the frames within ±window seconds
    (cut at the ends of the motion).

    ``times`` must be uniform. Frames that barely move (under 1 % of the median moving speed)
    never count, so rounding noise inside a hold is not a spike.
    """
    speed = np.linalg.norm(np.diff(poses, axis=0), axis=1) / np.diff(times)
    half = round(window / (times[1] - times[0]))
    # the frames within ±window that exist (near an end the window is cut at the end)
    local = np.array([np.median(speed[max(i - half, 0) : i + half + 1]) for i in range(len(speed))])
    moving = speed[speed > 0.05 * speed.mean()]
    floor = 0.01 * np.median(moving)
    return float(np.mean((speed > 2 * local) & (speed > floor)))


def frame_spacing(at, start: float, end: float, fps: float = 24.0, phase: float = 0.0):
    """Distance moved in each frame (fps, frames starting ``phase`` frames after ``start``)."""
    t = np.arange(start + phase / fps, end + 1e-9, 1 / fps)
    return np.linalg.norm(np.diff(at(t), axis=0), axis=1)
