"""Sprites drawn by the canvas: the shipped default or a PNG/SVG the user loads."""

from __future__ import annotations

from pathlib import Path

from PySide6.QtCore import QPointF, QRectF
from PySide6.QtGui import QImage, QPainter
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
        self._raster_image: QImage | None = None
        self._raster_key: tuple | None = None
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
        """The SVG rendered at ``w`` × ``h`` px (device pixels: × ``ratio``), kept per size."""
        key = (round(w, 1), round(h, 1), ratio)
        if self._raster_key != key:
            size = (max(1, round(w * ratio)), max(1, round(h * ratio)))
            image = QImage(*size, QImage.Format.Format_ARGB32_Premultiplied)
            image.fill(0)
            p = QPainter(image)
            p.setRenderHint(QPainter.RenderHint.Antialiasing)
            self._svg.render(p, QRectF(0, 0, image.width(), image.height()))
            p.end()
            image.setDevicePixelRatio(ratio)
            self._raster_image, self._raster_key = image, key
        return self._raster_image

    def draw(
        self, painter: QPainter, centre: QPointF, size: float | None = None, angle_deg: float = 0.0
    ) -> None:
        """Draw centred on ``centre`` (widget pixels), ``size`` px long, turned clockwise."""
        painter.save()
        painter.translate(centre)
        if angle_deg:
            painter.rotate(angle_deg)
        k = (size or self.size) / self.size
        w, h = self.width * k, self.height * k
        target = QRectF(-w / 2, -h / 2, w, h)
        if self._svg is not None:
            # rendering the SVG on every paint cost ~0.2 ms a sprite: it is rasterised once
            # per size and pixel ratio
            painter.setRenderHint(QPainter.RenderHint.SmoothPixmapTransform)
            painter.drawImage(target, self._raster(w, h, painter.device().devicePixelRatioF()))
        elif self._image is not None:
            painter.setRenderHint(QPainter.RenderHint.SmoothPixmapTransform)
            painter.drawImage(target, self._image)
        painter.restore()


def sprite_file_filter() -> str:
    return "Pictures (*.png *.svg);;All files (*)"
