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
