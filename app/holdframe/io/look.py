"""What the writers draw of a track's look: its picture and its pose (rotation, squash and
stretch) per frame, in each format's own terms. No Qt.

A layer's pose (`holdframe.io.Layer.pose`, from `core.deform`) maps the picture's own px to
sheet px as R(axis) · diag(sx, sy) · R(angle − axis), about its anchor at the position:

- Lottie: a null layer ``NAME pose`` (position, rotation = axis, scale = sx, sy) with the sprite
  layer ``NAME`` as its child (rotation = angle − axis); a picture is an image asset embedded
  as a PNG data URI (an SVG is rasterised: every renderer reads PNG).
- SVG: nested groups, one ``animateTransform`` each (translate; rotate axis; scale; rotate
  angle − axis); a picture is an ``<image>`` embedded as a data URI.
- CSS and Web Animations: ``translate(…) rotate(axis) scale(sx, sy) rotate(angle − axis)``.
- GIF and MP4: the picture or the built-in disc drawn through the map (`io.raster`).
"""

from __future__ import annotations

import base64
from dataclasses import dataclass
from typing import Any

import numpy as np

#: The built-in disc's diameter (px) in the exports of a track without a look (`disc_size`).
DISC_SIZE = 24.0
#: Pixels of an embedded PNG per px of the sprite on the sheet (sharp when zoomed twice).
EMBED_SCALE = 2.0


@dataclass(frozen=True)
class SpriteSpec:
    """A layer's picture as the writers place it.

    Attributes:
        picture: the `io.picture.Picture`, or None for the built-in disc.
        width, height: its size on the sheet, px (the disc's: `DISC_SIZE`).
        anchor: the point on the path, as fractions of width and height from its top left.
    """

    picture: Any
    width: float
    height: float
    anchor: tuple[float, float]

    @property
    def offset(self) -> tuple[float, float]:
        """The picture's top left relative to its anchor, px."""
        return -self.anchor[0] * self.width, -self.anchor[1] * self.height

    def png_data_uri(self) -> str:
        """The picture as a PNG data URI (an SVG rasterised at `EMBED_SCALE` × its size)."""
        picture = self.picture
        if picture.kind == "png":
            return picture.data_uri()
        import io as _io

        from PIL import Image

        w = max(1, round(self.width * EMBED_SCALE))
        h = max(1, round(self.height * EMBED_SCALE))
        rgba = picture.rgba(w, h).copy()
        alpha = rgba[..., 3:4]
        rgba[..., :3] = np.where(alpha > 0, rgba[..., :3] / np.maximum(alpha, 1e-12), 0.0)
        image = Image.fromarray(np.round(rgba * 255).astype(np.uint8), "RGBA")
        buf = _io.BytesIO()
        image.save(buf, format="PNG")
        return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode("ascii")

    def embedded_size(self) -> tuple[int, int]:
        """The embedded PNG's pixels (what a Lottie image asset says it is)."""
        if self.picture.kind == "png":
            return round(self.picture.width), round(self.picture.height)
        return max(1, round(self.width * EMBED_SCALE)), max(1, round(self.height * EMBED_SCALE))


def disc_size(export: Any) -> float:
    """The built-in disc's diameter for a track (px): its look's size, as the editor draws it,
    else `DISC_SIZE`."""
    look = getattr(export, "look", None)
    return float(look.size) if look is not None else DISC_SIZE


def sprite_spec(layer: Any) -> SpriteSpec:
    """The picture a layer's track is drawn with (its look's sprite at its size; a picture that
    cannot be read is a one-line `HoldframeError` naming it)."""
    look = getattr(layer.export, "look", None)
    if look is None or look.sprite is None:
        size = disc_size(layer.export)
        return SpriteSpec(None, size, size, (0.5, 0.5))
    from holdframe.io.picture import read_picture

    picture = read_picture(look.sprite)
    w, h = picture.fitted(look.size)
    return SpriteSpec(picture, w, h, tuple(look.anchor))


def draws_look(layer: Any) -> bool:
    """Whether a layer needs the look's writing (a pose that turns or squashes, or a picture)."""
    look = getattr(layer.export, "look", None)
    return layer.pose is not None or (look is not None and look.sprite is not None)


def pose_columns(layer: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Per frame: the squash axis (degrees), sx, sy and the rest of the turn, angle − axis
    (degrees); a layer without a pose: its rigid body's angle (or none) and no squash."""
    n = len(layer.xy)
    pose = layer.pose
    if pose is None:
        angle = np.zeros(n) if layer.angle is None else np.asarray(layer.angle, dtype=float)
        return np.zeros(n), np.ones(n), np.ones(n), np.degrees(angle)
    return (
        np.degrees(pose.axis),
        np.asarray(pose.sx, dtype=float),
        np.asarray(pose.sy, dtype=float),
        np.degrees(pose.angle - pose.axis),
    )


def matrices(layer: Any) -> np.ndarray:
    """The sprite's map per frame (F × 2 × 2): its pose's, else its rigid body's turn."""
    from holdframe.core.deform import rotation

    if layer.pose is not None:
        return layer.pose.matrix()
    angle = np.zeros(len(layer.xy)) if layer.angle is None else layer.angle
    return rotation(angle)


def css_transform(x: str, y: str, axis: str, sx: str, sy: str, inner: str) -> str:
    """The CSS transform of one frame (numbers already written)."""
    return f"translate({x}px, {y}px) rotate({axis}deg) scale({sx}, {sy}) rotate({inner}deg)"
