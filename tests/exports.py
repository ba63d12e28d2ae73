"""Does an exported file read back? One check per format of `holdframe.io.FORMATS`: its own
reader where Holdframe has one (timed-path JSON, BVH), else the format's own parser (strict JSON,
XML, CSV, the GIF and MP4 decoders) and no non-finite number anywhere in the text."""

from __future__ import annotations

import csv
import json
import math
import re
import xml.etree.ElementTree as ET
from pathlib import Path

from holdframe import io

#: A non-finite number as Python, JavaScript, CSS or SVG would spell it.
NON_FINITE = re.compile(r"(?<![A-Za-z_])(nan|NaN|inf|Infinity|-inf)(?![A-Za-z_])")


def _strict_json(text: str):
    def refuse(name: str):
        raise AssertionError(f"{name} in JSON")

    return json.loads(text, parse_constant=refuse)


def _finite_text(text: str) -> None:
    found = NON_FINITE.search(text)
    assert found is None, f"non-finite number {found.group(0)!r} in {text[:200]!r}"


def check_reads_back(path: Path, fmt: str) -> None:
    """Raise AssertionError unless ``path``, written as format ``fmt``, reads back whole."""
    if fmt in ("json", "bvh"):
        doc = io.read(path, fmt)
        if fmt == "json" and doc.retimed is not None:
            assert len(doc.retimed) >= 2
        return
    if fmt in ("gif", "mp4"):
        if fmt == "gif":
            from PIL import Image

            with Image.open(path) as image:
                assert image.n_frames >= 1
                image.seek(image.n_frames - 1)
        else:
            import imageio_ffmpeg

            reader = imageio_ffmpeg.read_frames(str(path))
            meta = next(reader)
            assert meta["fps"] > 0 and sum(1 for _ in reader) >= 1
        return
    if fmt == "dotlottie":  # a zip: its manifest names the animation inside, which is Lottie
        import zipfile

        with zipfile.ZipFile(path) as archive:
            manifest = _strict_json(archive.read("manifest.json").decode("utf-8"))
            first = manifest["animations"][0]["id"]
            data = _strict_json(archive.read(f"a/{first}.json").decode("utf-8"))
        assert isinstance(data, dict) and data.get("layers")
        return
    text = path.read_text(encoding="utf-8")
    if fmt in ("lottie", "waapi-json"):
        data = _strict_json(text)
        assert isinstance(data, dict)
    elif fmt == "svg":
        ET.fromstring(text.encode("utf-8"))
        _finite_text(text)
    elif fmt == "waapi":
        found = re.search(r"export const keyframes = (.*);\n", text)
        assert found is not None
        _strict_json(found.group(1))
        _finite_text(text)
    elif fmt == "css":
        _finite_text(text)
        assert "@keyframes" in text and text.count("{") == text.count("}")
    elif fmt == "csv":
        rows = list(csv.reader(text.splitlines()))
        assert len(rows) >= 3, "a header and at least two frames"
        assert all(len(row) == len(rows[0]) for row in rows)
        assert rows[0][0] == "track" and all(row[0] for row in rows[1:])
        assert all(math.isfinite(float(v)) for row in rows[1:] for v in row[1:])
    elif fmt == "frames":
        lines = [line for line in text.splitlines() if not line.startswith("#")]
        assert len(lines) >= 2
        assert all(math.isfinite(float(v)) for line in lines for v in line.split())
    else:
        raise AssertionError(f"no read-back check for format {fmt!r}: add one here")
