"""The Lottie sprite measured from a renderer's pixels: where its disc is, which way its notch
points and whether the notch is a hole (for players that give only pixels: rlottie, ThorVG,
lottie-web's canvas renderer, dotlottie-web).

The sprite (holdframe.io.formats.lottie_sprite_paths) is a disc of radius r with a slot from
near the centre towards the rim, wholly inside the disc, along the body's angle. Measured from
coverage (alpha) only, so the colour and the background do not matter.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from holdframe.io.formats import NOTCH_HALF_WIDTH, NOTCH_X, SPRITE_SIZE

#: The notch's area, px².
NOTCH_AREA = (NOTCH_X[1] - NOTCH_X[0]) * 2 * NOTCH_HALF_WIDTH


@dataclass(frozen=True)
class Sprite:
    """One frame's sprite: centre (px, image coordinates: pixel (i, j) covers [i, i + 1) ×
    [j, j + 1)), notch direction (degrees, clockwise on the y-down image), disc area with the
    notch filled in and the notch's own area (px²)."""

    x: float
    y: float
    angle: float
    area: float
    hole: float


def sprite(
    alpha: np.ndarray,
    origin: tuple[float, float] = (0, 0),
    scale: float = 1.0,
    size: float = SPRITE_SIZE,
) -> Sprite:
    """Measure the sprite, a disc ``size`` px across, in an H × W coverage image (0–1 or 0–255)
    whose top-left pixel is at ``origin`` (a crop of a larger image), drawn ``scale`` image px
    per animation px (the result is in animation px)."""
    radius = size / 2 * scale
    a = np.asarray(alpha, dtype=np.float64)
    a = a / 255.0 if a.max() > 1.0 else a
    ys, xs = np.nonzero(a > 0.02)
    assert xs.size > 20, "no sprite drawn"
    lo_x, hi_x = max(xs.min() - 2, 0), xs.max() + 3
    lo_y, hi_y = max(ys.min() - 2, 0), ys.max() + 3
    assert hi_x - lo_x < 4 * radius and hi_y - lo_y < 4 * radius, "more than one sprite drawn"
    a = a[lo_y:hi_y, lo_x:hi_x]
    gy, gx = np.mgrid[lo_y:hi_y, lo_x:hi_x] + 0.5
    weight = a.sum()
    cx, cy = (a * gx).sum() / weight, (a * gy).sum() / weight
    for _ in range(3):  # the disc's centre: coverage with the interior (and its notch) filled in
        interior = np.hypot(gx - cx, gy - cy) < radius - 1.5
        full = np.where(interior, 1.0, a)
        area = full.sum()
        cx, cy = (full * gx).sum() / area, (full * gy).sum() / area
    hole = np.where(interior, 1.0 - a, 0.0)
    hole_area = hole.sum()
    angle = float("nan")
    if hole_area > scale**2:
        hx, hy = (hole * gx).sum() / hole_area, (hole * gy).sum() / hole_area
        angle = float(np.degrees(np.arctan2(hy - cy, hx - cx)))
    ox, oy = origin
    return Sprite(
        (float(cx) + ox) / scale,
        (float(cy) + oy) / scale,
        angle,
        float(area) / scale**2,
        float(hole_area) / scale**2,
    )


#: JS: ``crop(canvas)`` → ``[x0, y0, w, h, alpha…]``, the coverage around what is drawn: found
#: on an eighth-size copy, then read from the canvas there only (so a frame crosses from the
#: browser as a few thousand numbers, and a large canvas is not read whole).
CROP_JS = """(canvas) => {
  const f = 8, sw = Math.ceil(canvas.width / f), sh = Math.ceil(canvas.height / f);
  const small = Object.assign(document.createElement('canvas'), {width: sw, height: sh});
  const sctx = small.getContext('2d', {willReadFrequently: true});
  sctx.drawImage(canvas, 0, 0, sw, sh);
  const d = sctx.getImageData(0, 0, sw, sh).data;
  let x0 = sw, y0 = sh, x1 = -1, y1 = -1;
  for (let y = 0; y < sh; y++) for (let x = 0; x < sw; x++) if (d[4 * (y * sw + x) + 3] > 0) {
    x0 = Math.min(x0, x); x1 = Math.max(x1, x); y0 = Math.min(y0, y); y1 = Math.max(y1, y);
  }
  if (x1 < 0) return [0, 0, 0, 0];
  x0 = Math.max((x0 - 1) * f, 0); y0 = Math.max((y0 - 1) * f, 0);
  x1 = Math.min((x1 + 2) * f, canvas.width); y1 = Math.min((y1 + 2) * f, canvas.height);
  const w = x1 - x0, h = y1 - y0;
  const px = canvas.getContext('2d').getImageData(x0, y0, w, h).data, out = [x0, y0, w, h];
  for (let i = 3; i < px.length; i += 4) out.push(px[i]);
  return out;
}"""


def sprite_of_crop(values, scale: float = 1.0, size: float = SPRITE_SIZE) -> Sprite:
    """`sprite` of one `CROP_JS` result, drawn at ``scale``."""
    x0, y0, w, h = (int(v) for v in values[:4])
    assert w * h > 0, "nothing drawn"
    alpha = np.asarray(values[4:], dtype=np.float64).reshape(h, w) / 255.0
    return sprite(alpha, (x0, y0), scale, size)


def disc_size(data: dict) -> float:
    """The diameter (px) of the disc of a one-track Lottie animation's sprite."""
    for layer in data["layers"]:
        for group in layer.get("shapes", ()):
            for item in group.get("it", ()):
                if item["ty"] == "el":
                    return float(item["s"]["k"][0])
    raise AssertionError("no disc in the animation")


def assert_draws_sprites(
    case,
    drawn: list[Sprite],
    offset,
    within: float = 0.1,
    turned_within: float = 0.5,
    size: float = SPRITE_SIZE,
) -> None:
    """Every frame's sprite (``drawn[k]``, image px; the sheet's point p is at image p +
    ``offset``) where the retimed motion puts it (``within`` px), a disc of the right size with
    its notch open (a hole of the notch's area), turned by the body's angle (``turned_within``
    degrees) for a rigid body and by none otherwise; hold frames drawn exactly alike.

    The defaults suit renderers with exact-area anti-aliasing (rlottie, ThorVG); the notch's
    centroid is 5 px from the centre, so 0.5° is 0.04 px of it."""
    assert len(drawn) == len(case.xy), f"{case.name}: {len(drawn)} frames drawn"
    xy = np.asarray([[s.x, s.y] for s in drawn]) - np.asarray(offset, dtype=float)
    err = np.linalg.norm(xy - case.xy, axis=1)
    assert err.max() <= within, f"{case.name}: frame {err.argmax()} is drawn {err.max():.3f} px off"
    areas = np.asarray([s.area for s in drawn])
    holes = np.asarray([s.hole for s in drawn])
    scale = size / SPRITE_SIZE  # (the notch scales with the disc)
    np.testing.assert_allclose(areas, np.pi * (size / 2) ** 2, rtol=0.02, err_msg="disc size")
    notch = NOTCH_AREA * scale**2
    np.testing.assert_allclose(holes, notch, atol=0.1 * notch, err_msg="notch filled")
    angles = np.asarray([s.angle for s in drawn])
    expected = np.zeros(len(drawn)) if case.angle is None else np.degrees(case.angle)
    diff = (angles - expected + 180) % 360 - 180
    k = np.abs(diff).argmax()
    assert abs(diff[k]) <= turned_within, f"{case.name}: frame {k} is turned {diff[k]:.2f}° off"
    holds = case.holds()
    moved = np.linalg.norm(xy[holds] - xy[holds - 1], axis=1)
    assert np.all(moved == 0), f"{case.name}: a hold frame moves by {moved.max():g} px"
