"""Sprites drawn into the GIF and MP4 previews' frames (RGB arrays), turned and squashed by their
pose: the built-in disc (with a stripe along its +x axis when it turns) or a picture. No Qt.

Every sprite is drawn through its linear map M (`core.deform.Pose.matrix`, 2 × 2: the picture's
own px to sheet px) about its anchor at the pose: each frame pixel's centre p is taken back to
the picture, q = M⁻¹ (p − c), and covered as the picture is there, so the drawn shape's centroid
and second moments are the map's to a fraction of a pixel.
"""

from __future__ import annotations

import math

import numpy as np

#: Half the stripe's width, as a share of the disc's radius (the rigid body's, and a turning
#: disc's, line along its +x axis).
STRIPE = 1 / 6


def _box(
    img: np.ndarray, cx: float, cy: float, matrix: np.ndarray, half: tuple[float, float]
) -> tuple[int, int, int, int]:
    """The pixel box (x0, y0, x1, y1) holding the box ±half (picture px) mapped by ``matrix``
    about (cx, cy), with a pixel of margin, clipped to the image."""
    hx, hy = half
    corners = matrix @ np.array([[-hx, hx, hx, -hx], [-hy, -hy, hy, hy]])
    h, w = img.shape[:2]
    x0 = max(math.floor(cx + corners[0].min()) - 1, 0)
    x1 = min(math.ceil(cx + corners[0].max()) + 2, w)
    y0 = max(math.floor(cy + corners[1].min()) - 1, 0)
    y1 = min(math.ceil(cy + corners[1].max()) + 2, h)
    return x0, y0, x1, y1


def _local(
    x0: int, y0: int, x1: int, y1: int, cx: float, cy: float, inverse: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Each pixel centre of the box in the picture's own coordinates (about its anchor)."""
    xs = np.arange(x0, x1) + 0.5 - cx
    ys = np.arange(y0, y1)[:, None] + 0.5 - cy
    return inverse[0, 0] * xs + inverse[0, 1] * ys, inverse[1, 0] * xs + inverse[1, 1] * ys


def draw_disc(
    img: np.ndarray,
    cx: float,
    cy: float,
    radius: float,
    colour: np.ndarray,
    matrix: np.ndarray | None = None,
    stripe: bool = False,
) -> None:
    """An anti-aliased disc of ``radius`` px at (cx, cy) in ``img`` (H × W × 3, uint8), mapped
    by ``matrix`` (an ellipse when squashed), with a white stripe along its +x axis when
    ``stripe`` (a body that turns). Coverage is the distance to the edge in frame px."""
    m = np.eye(2) if matrix is None else np.asarray(matrix, dtype=np.float64)
    inverse = np.linalg.inv(m)
    x0, y0, x1, y1 = _box(img, cx, cy, m, (radius, radius))
    if x1 <= x0 or y1 <= y0:
        return
    qx, qy = _local(x0, y0, x1, y1, cx, cy, inverse)
    r = np.hypot(qx, qy)
    # |∇p r| = |M⁻ᵀ q̂|: the picture's distance per frame px, so the edge is ½ px wide
    ux, uy = qx / np.maximum(r, 1e-12), qy / np.maximum(r, 1e-12)
    grad = np.hypot(
        inverse[0, 0] * ux + inverse[1, 0] * uy, inverse[0, 1] * ux + inverse[1, 1] * uy
    )
    cover = np.clip((radius - r) / np.maximum(grad, 1e-12) + 0.5, 0.0, 1.0)
    if stripe:
        across_grad = math.hypot(inverse[1, 0], inverse[1, 1])
        cover = cover * np.clip((np.abs(qy) - radius * STRIPE) / across_grad + 0.5, 0.0, 1.0)
    patch = img[y0:y1, x0:x1].astype(np.float64)
    patch += (np.asarray(colour, dtype=np.float64) - patch) * cover[..., None]
    img[y0:y1, x0:x1] = np.round(patch).astype(np.uint8)


def draw_picture(
    img: np.ndarray,
    cx: float,
    cy: float,
    pixels: np.ndarray,
    size: tuple[float, float],
    anchor: tuple[float, float],
    matrix: np.ndarray | None = None,
) -> None:
    """A picture (``pixels``: premultiplied RGBA floats, h × w × 4) of ``size`` (width, height,
    frame px) with its ``anchor`` (fractions from its top left) at (cx, cy), mapped by
    ``matrix``, composited over ``img`` (bilinear samples of the picture)."""
    m = np.eye(2) if matrix is None else np.asarray(matrix, dtype=np.float64)
    inverse = np.linalg.inv(m)
    w, h = size
    ax, ay = anchor[0] * w, anchor[1] * h
    reach = (max(ax, w - ax), max(ay, h - ay))
    x0, y0, x1, y1 = _box(img, cx, cy, m, reach)
    if x1 <= x0 or y1 <= y0:
        return
    qx, qy = _local(x0, y0, x1, y1, cx, cy, inverse)
    ph, pw = pixels.shape[:2]
    # picture px: the sample at the picture's pixel centres, half a pixel in
    u = (qx + ax) * (pw / w) - 0.5
    v = (qy + ay) * (ph / h) - 0.5
    inside = (u > -1.0) & (u < pw) & (v > -1.0) & (v < ph)
    i0 = np.floor(u).astype(int)
    j0 = np.floor(v).astype(int)
    fu, fv = (u - i0)[..., None], (v - j0)[..., None]
    padded = np.pad(pixels, ((1, 1), (1, 1), (0, 0)))  # transparent around it

    def at(j: np.ndarray, i: np.ndarray) -> np.ndarray:
        return padded[np.clip(j + 1, 0, ph + 1), np.clip(i + 1, 0, pw + 1)]

    sample = (
        at(j0, i0) * (1 - fu) * (1 - fv)
        + at(j0, i0 + 1) * fu * (1 - fv)
        + at(j0 + 1, i0) * (1 - fu) * fv
        + at(j0 + 1, i0 + 1) * fu * fv
    )
    sample[~inside] = 0.0
    patch = img[y0:y1, x0:x1].astype(np.float64) / 255.0
    patch = sample[..., :3] + patch * (1.0 - sample[..., 3:4])
    img[y0:y1, x0:x1] = np.round(np.clip(patch, 0.0, 1.0) * 255.0).astype(np.uint8)
