"""A track's sprite picture for the writers: a PNG or SVG file read once, no Qt.

The web exports embed its bytes (Lottie: an image asset as a data URI; SVG: an ``<image>``);
the GIF and MP4 previews draw it rasterised (Pillow for PNG, resvg for SVG), mapped by the
sprite's pose at each frame (`core.deform.Pose`).
"""

from __future__ import annotations

import base64
import io as _io
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from holdframe.core.errors import HoldframeError

#: Largest picture file read, bytes (a sprite, not a photograph).
MAX_PICTURE_BYTES = 32 * 2**20
#: Largest side of a picture's pixels (natural or rasterised), px.
MAX_PICTURE_SIDE = 4096


@dataclass(frozen=True, eq=False)
class Picture:
    """A PNG or SVG picture.

    Attributes:
        path: the file it was read from.
        kind: ``"png"`` or ``"svg"``.
        data: the file's bytes.
        width, height: its natural size, px.
    """

    path: str
    kind: str
    data: bytes
    width: float
    height: float
    _rasters: dict = field(default_factory=dict, repr=False)

    @property
    def mime(self) -> str:
        return "image/png" if self.kind == "png" else "image/svg+xml"

    def data_uri(self) -> str:
        """The picture as a ``data:`` URI (base64)."""
        return f"data:{self.mime};base64," + base64.b64encode(self.data).decode("ascii")

    def fitted(self, size: float) -> tuple[float, float]:
        """Width and height (px) with the larger side ``size``, the picture's proportions."""
        k = size / max(self.width, self.height)
        return self.width * k, self.height * k

    def rgba(self, width: int, height: int) -> np.ndarray:
        """The picture at ``width`` × ``height`` px as premultiplied RGBA floats 0–1
        (H × W × 4), kept per size."""
        key = (width, height)
        known = self._rasters.get(key)
        if known is not None:
            return known
        from PIL import Image

        if self.kind == "svg":
            png = _render_svg(self.data, width, height, self.path)
            image = Image.open(_io.BytesIO(png)).convert("RGBA")
            if image.size != (width, height):
                image = image.resize((width, height), Image.Resampling.LANCZOS)
        else:
            image = Image.open(_io.BytesIO(self.data)).convert("RGBA")
            image = image.resize((width, height), Image.Resampling.LANCZOS)
        pixels = np.asarray(image, dtype=np.float64) / 255.0
        pixels[..., :3] *= pixels[..., 3:4]
        if len(self._rasters) >= 4:
            self._rasters.clear()
        self._rasters[key] = pixels
        return pixels


def _render_svg(data: bytes, width: int | None, height: int | None, where: str) -> bytes:
    import resvg_py

    try:
        return bytes(
            resvg_py.svg_to_bytes(svg_string=data.decode("utf-8"), width=width, height=height)
        )
    except (ValueError, UnicodeDecodeError) as exc:
        raise HoldframeError(f"{where}: not a readable SVG picture ({exc})") from None


_PICTURES: dict[tuple[str, float, int], Picture] = {}


def read_picture(path: str | Path) -> Picture:
    """Read a PNG or SVG picture (`HoldframeError` naming the file when it is missing, too
    large, or not a picture either reader understands)."""
    p = Path(path)
    try:
        stat = p.stat()
    except OSError as exc:
        raise HoldframeError(f"{p}: cannot read the picture ({exc.strerror or exc})") from None
    key = (str(p.resolve()), stat.st_mtime, stat.st_size)
    known = _PICTURES.get(key)
    if known is not None:
        return known
    if not p.is_file():
        raise HoldframeError(f"{p}: not a picture file")
    if stat.st_size > MAX_PICTURE_BYTES:
        raise HoldframeError(f"{p}: {stat.st_size} bytes, a sprite may have at most 32 MiB")
    data = p.read_bytes()
    if data.startswith(b"\x89PNG\r\n\x1a\n"):
        kind = "png"
        from PIL import Image, UnidentifiedImageError

        try:
            with Image.open(_io.BytesIO(data)) as image:
                image.verify()
            with Image.open(_io.BytesIO(data)) as image:
                width, height = image.size
        except (UnidentifiedImageError, OSError, SyntaxError, ValueError) as exc:
            raise HoldframeError(f"{p}: not a readable PNG picture ({exc})") from None
    elif b"<svg" in data[:4096]:
        kind = "svg"
        from PIL import Image

        png = _render_svg(data, None, None, str(p))
        with Image.open(_io.BytesIO(png)) as image:
            width, height = image.size
    else:
        raise HoldframeError(f"{p}: not a PNG or SVG picture")
    if not (0 < width <= MAX_PICTURE_SIDE and 0 < height <= MAX_PICTURE_SIDE):
        raise HoldframeError(
            f"{p}: {width} × {height} px; a sprite's sides are 1 to {MAX_PICTURE_SIDE} px"
        )
    picture = Picture(str(p), kind, data, float(width), float(height))
    if len(_PICTURES) > 16:
        _PICTURES.clear()
    _PICTURES[key] = picture
    return picture
