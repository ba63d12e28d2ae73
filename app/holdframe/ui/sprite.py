"""Sprites drawn by the canvas: the shipped default or a PNG/SVG the user loads.

A sprite is drawn with its anchor (a fraction of its width and height from its top left) on
the pose, turned and squashed by the linear map of its track's pose there (`core.deform.Pose`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PySide6.QtCore import QPointF, QRectF
from PySide6.QtGui import QImage, QPainter, QTransform
from PySide6.QtSvg import QSvgRenderer

from holdframe.core.errors import HoldframeError
from holdframe.resources import asset


class Sprite:
    """A picture drawn centred on a pose, scaled to ``size`` pixels along its longer side."""

    def __init__(self, path: str | Path | None = None, size: float = 56.0) -> None:
        self.path = Path(path) if path else asset("sprites/blob.svg")
        self.size = size
        self._svg: QSvgRenderer | None = None
        self._image: QImage | None = None
        self._rasters: dict[tuple, QImage] = {}
        if self.path.suffix.lower() == ".svg":
            renderer = QSvgRenderer(str(self.path))
            if not renderer.isValid():
                raise HoldframeError(f"{self.path}: not a readable SVG picture")
            self._svg = renderer
            natural = renderer.defaultSize()
        else:
            image = QImage(str(self.path))
            if image.isNull():
                raise HoldframeError(f"{self.path}: not a readable PNG or SVG picture")
            self._image = image
            natural = image.size()
        w, h = max(natural.width(), 1), max(natural.height(), 1)
        scale = size / max(w, h)
        self.width, self.height = w * scale, h * scale

    def _raster(self, w: float, h: float, ratio: float) -> QImage:
        """The SVG rendered at ``w`` × ``h`` px (device pixels: × ``ratio``), kept per size (a
        few: the original's and the result's sprites, the onion skin's, are drawn each paint)."""
        key = (round(w, 1), round(h, 1), ratio)
        image = self._rasters.get(key)
        if image is None:
            size = (max(1, round(w * ratio)), max(1, round(h * ratio)))
            image = QImage(*size, QImage.Format.Format_ARGB32_Premultiplied)
            image.fill(0)
            p = QPainter(image)
            p.setRenderHint(QPainter.RenderHint.Antialiasing)
            self._svg.render(p, QRectF(0, 0, image.width(), image.height()))
            p.end()
            image.setDevicePixelRatio(ratio)
            if len(self._rasters) >= 6:
                self._rasters.clear()
            self._rasters[key] = image
        return image

    def draw(
        self,
        painter: QPainter,
        centre: QPointF,
        size: float | None = None,
        angle_deg: float = 0.0,
        matrix: np.ndarray | None = None,
        anchor: tuple[float, float] = (0.5, 0.5),
    ) -> None:
        """Draw with ``anchor`` on ``centre`` (widget pixels), ``size`` px long, turned
        clockwise by ``angle_deg`` — or mapped by ``matrix`` (2 × 2, the picture's own axes to
        the sheet's: `core.deform.Pose.matrix`) instead."""
        painter.save()
        painter.translate(centre)
        if matrix is not None:
            m = np.asarray(matrix, dtype=float)
            painter.setTransform(QTransform(m[0, 0], m[1, 0], m[0, 1], m[1, 1], 0, 0), True)
        elif angle_deg:
            painter.rotate(angle_deg)
        k = (size or self.size) / self.size
        w, h = self.width * k, self.height * k
        target = QRectF(-w * anchor[0], -h * anchor[1], w, h)
        if self._svg is not None:
            # rendering the SVG on every paint cost ~0.2 ms a sprite: it is rasterised once
            # per size and pixel ratio (and finer when it is stretched)
            painter.setRenderHint(QPainter.RenderHint.SmoothPixmapTransform)
            ratio = painter.device().devicePixelRatioF()
            if matrix is not None:
                ratio *= 1.5
            painter.drawImage(target, self._raster(w, h, ratio))
        elif self._image is not None:
            painter.setRenderHint(QPainter.RenderHint.SmoothPixmapTransform)
            painter.drawImage(target, self._image)
        painter.restore()


def sprite_file_filter() -> str:
    return "Pictures (*.png *.svg);;All files (*)"
