"""The formats in Holdframe's table: timed-path JSON and BVH (the existing reader and writer),
and the exports — Lottie, SVG (SMIL), CSS @keyframes, Web Animations, CSV, a frame list, GIF and
MP4 previews.

Every frame export samples the motion at `Export.frame_times` (exactly 1/F apart; F = the
export's frame rate, else the timing chart's 24 fps), with holds made exactly still.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
from collections.abc import Sequence
from dataclasses import replace
from typing import Any

import numpy as np

from holdframe.colours import scene_colours
from holdframe.core.errors import HoldframeError
from holdframe.core.trajectory import FloatArray
from holdframe.io import (
    Export,
    Format,
    Layer,
    SceneExport,
    as_scene,
    atomic_file,
    layers,
    register,
    write_bytes_atomic,
)
from holdframe.io.look import disc_size, draws_look

#: Margin (px) around the motion's bounding box in the web exports and previews.
MARGIN = 40.0
#: The sprite's diameter (px) in the exports that draw one.
SPRITE_SIZE = 24.0
RETIMED_RGB = (0.93, 0.45, 0.13)
#: Largest side (px) of a GIF or MP4 preview frame (both panels side by side): an H.264 frame
#: of 8192 px is what common decoders take, and a frame stays 200 MB of RGB at the most.
MAX_PREVIEW_SIDE = 8192
#: Highest frame rate of an MP4: H.264 players (and ffmpeg's demuxer) lose the rate above it.
MAX_MP4_FPS = 1000.0
#: Highest frame rate of a GIF: its delays are whole centiseconds, and browsers show a frame of
#: 1 cs or less for 10 cs (Chromium, Firefox), so above 50 fps a GIF stutters and drags.
MAX_GIF_FPS = 50.0
ORIGINAL_RGB = (0.22, 0.46, 0.80)


def hex_rgb(colour: str) -> tuple[float, float, float]:
    """``"#rrggbb"`` as red, green and blue, 0 … 1."""
    return tuple(int(colour[i : i + 2], 16) / 255 for i in (1, 3, 5))  # type: ignore[return-value]


def layer_rgb(tracks: Sequence[Any], index: int) -> tuple[float, float, float]:
    """The result sprite's colour of track ``index`` of ``tracks`` (each a `Layer` or an
    `Export`), as the editor draws it: a lone track in the result's colour; in a scene of
    several, each in its track's colour (`Export.colour`; else `colours.scene_colours`)."""
    if len(tracks) == 1:
        return RETIMED_RGB
    exports = [getattr(t, "export", t) for t in tracks]
    return hex_rgb(scene_colours([e.colour for e in exports])[index])


def slugs(names: list[str]) -> list[str]:
    """An id-safe, unique form of each track's name (``"ball 2"`` → ``"ball-2"``): the name in
    lower case with what an id cannot hold turned into ``-`` (``track`` when nothing is left,
    ``t-`` before a leading digit). Names that come out alike ("Ball" and "ball") keep it for
    the first of them; the others get ``-2``, ``-3`` … skipping every form another name has,
    so no track's id is the one its own name would give another ("ball" never takes
    "ball 2"'s ``ball-2``)."""
    import re

    def form(name: str) -> str:
        # letters of any script stay ("猫", "kätzchen"): an SVG id and a CSS class may hold them
        kept = "".join(c if _id_char(c) else "-" for c in name)
        base = re.sub(r"-+", "-", kept).strip("-").lower() or "track"
        return "t-" + base if base[0].isdigit() else base

    forms = [form(name) for name in names]
    reserved, out = set(forms), []
    taken: set[str] = set()
    for base in forms:
        ident, n = base, 2
        while ident in taken or (ident != base and ident in reserved):
            ident, n = f"{base}-{n}", n + 1
        taken.add(ident)
        out.append(ident)
    return out


def _id_char(c: str) -> bool:
    """Whether ``c`` may stand in an id made from a name: ASCII letters, digits, "_" and "-",
    and letters from U+00C0 on (XML's names and CSS's identifiers both take them)."""
    return (c.isascii() and (c.isalnum() or c in "_-")) or (ord(c) >= 0xC0 and c.isalpha())


def comment_text(name: str) -> str:
    """A track's name as it may stand in a comment line of a CSS or frame-list file: as
    typed, but a lone surrogate (not UTF-8) and a CSS comment's end written ``\\uXXXX``."""
    out = "".join(f"\\u{ord(c):04x}" if 0xD800 <= ord(c) <= 0xDFFF else c for c in name)
    return out.replace("*/", "*\\u002f")


def _text_writer(fn):
    """A writer from ``fn(export) -> str``: the text is written atomically."""

    def write(export: Export | SceneExport, path: str) -> None:
        from holdframe.core.timed_path import write_text_atomic

        write_text_atomic(path, fn(export))

    write.__doc__ = fn.__doc__
    return write


def _num(value: float, places: int = 6) -> str:
    """``value`` in plain decimals; a non-finite one is a `HoldframeError`, never ``nan``."""
    if not math.isfinite(value):
        raise HoldframeError(f"export: a value to write is not a finite number ({value})")
    text = f"{value:.{places}f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "", "-") else text


def _json(data: Any, **options: Any) -> str:
    """JSON text of ``data``; NaN or infinity is a `HoldframeError` (never JSON's ``NaN``)."""
    try:
        return json.dumps(data, allow_nan=False, **options)
    except ValueError:
        raise HoldframeError("export: a value to write is not a finite number") from None


def _finite(table: Any, what: str) -> None:
    if not np.all(np.isfinite(np.asarray(table, dtype=np.float64))):
        raise HoldframeError(f"{what} export: a value to write is not a finite number")


def _fractions(times: FloatArray, what: str) -> tuple[float, FloatArray]:
    """The duration (s) of frames ``times`` (from 0) and each frame's share of it (0–1), for
    the exports that place keyframes by fraction (CSS, Web Animations). A motion of one frame
    (shorter than a frame at the export's rate) has no fractions: a `HoldframeError`."""
    dur = float(times[-1])
    if not (math.isfinite(dur) and dur > 0) or len(times) < 2:
        raise HoldframeError(
            f"{what} export needs at least two frames; the motion lasts {dur:g} s, less than "
            "one frame at this rate (choose a higher --fps)"
        )
    fractions = np.asarray(times, dtype=np.float64) / dur
    _finite(fractions, what)
    return dur, fractions


def unit_text(unit: str) -> str:
    """A unit name as it may stand in a CSV header or a comment line: characters that are not
    printable text there (lone surrogates, controls, spaces, commas, quotes, ``#``) written as
    ``\\uXXXX``, so the file is valid UTF-8 whose header splits into its columns."""
    out = []
    for c in str(unit):
        code = ord(c)
        bad = 0xD800 <= code <= 0xDFFF or not c.isprintable() or c.isspace() or c in ',"#\\'
        out.append(f"\\u{code:04x}" if bad else c)
    return "".join(out)


# -- timed-path JSON and BVH: the existing functions ------------------------------------------


def _read_json(text: str, source: str):
    from holdframe.core.timed_path import parse_json_text, timed_path_from_json

    return timed_path_from_json(parse_json_text(text, source))


def _write_json(export: Export | SceneExport, path: str) -> None:
    from holdframe.core.timed_path import save_timed_path, timed_path_json

    scene = as_scene(export)
    if scene.single is None:  # a scene: the version-2 file of its tracks
        if scene.document is None:
            raise HoldframeError("a timed path of several tracks needs the scene (save it)")
        save_timed_path(path, scene.document)
        return
    export = scene.single
    data = timed_path_json(
        export.original,
        export.result,
        fps=export.fps,
        auto_sigma_v=export.auto_sigma_v,
        units=export.units,
        extra=export.extra,
        pressure=export.pressure,
        arrays=True,
    )
    save_timed_path(path, data)


def _read_bvh(text: str, source: str):
    from holdframe.sources.bvh import parse_bvh

    return parse_bvh(text, source)


def left_out(format_name: str, export: Export | SceneExport) -> str | None:
    """What a file of format ``format_name`` leaves out of ``export``, for the command line
    and the editor to say (a BVH holds its capture track only), or None."""
    if format_name != "bvh":
        return None
    names = [e.name for e in as_scene(export).tracks if e.bvh is None]
    return f"the capture track only; left out: {', '.join(names)}" if names else None


def _write_bvh(export: Export | SceneExport, path: str) -> None:
    from holdframe.core.timed_path import write_text_atomic
    from holdframe.sources.bvh import bvh_text, through_warp

    scene = as_scene(export)
    captures = [e for e in scene.tracks if e.bvh is not None]
    if not captures:
        raise HoldframeError(
            "only motion capture can be exported as BVH, and this has no capture track"
        )
    if len(captures) > 1:
        names = ", ".join(e.name for e in captures)
        raise HoldframeError(
            f"a BVH holds one capture and this scene has {len(captures)} ({names}); "
            "export one (holdframe retime --track NAME)"
        )
    export = captures[0]
    if export.result is None:
        raise HoldframeError("only motion capture can be exported as BVH")
    if export.result.source_t is None:
        raise HoldframeError(
            "this method makes new poses; BVH export needs a retiming method "
            "(animation bilateral filter or keyframe ease)"
        )
    write_text_atomic(path, bvh_text(through_warp(export.bvh, export.result, export.fps)))


# -- geometry shared by the web exports and previews ------------------------------------------


def _bounds(export: Export | SceneExport) -> tuple[float, float, float, float]:
    """x0, y0, width, height (px) of a box holding every track's motions with `MARGIN` around
    (more for a disc larger than that: it is never cut at the edge)."""
    scene = as_scene(export)
    pts = np.vstack(
        [e.original.points[:, :2] for e in scene.tracks] + [layer.xy for layer in layers(scene)]
    )
    margin = max(MARGIN, *(disc_size(e) / 2 + 8.0 for e in scene.tracks))
    lo = np.floor(pts.min(axis=0) - margin)
    hi = np.ceil(pts.max(axis=0) + margin)
    return float(lo[0]), float(lo[1]), float(hi[0] - lo[0]), float(hi[1] - lo[1])


# -- Lottie -----------------------------------------------------------------------------------

#: The notch of the Lottie sprite (px, in the sprite's frame: x along its angle): a slot from
#: the centre towards the rim, wholly inside the disc so that the hole is the same under any
#: fill rule and path direction a renderer applies.
#: (For a disc of `SPRITE_SIZE` px; a disc of another size scales them.)
NOTCH_X = (SPRITE_SIZE / 24, SPRITE_SIZE * 9 / 24)
NOTCH_HALF_WIDTH = SPRITE_SIZE / 12


def lottie_sprite_paths(size: float = SPRITE_SIZE) -> list[dict[str, Any]]:
    """The sprite's two paths: a disc of ``size`` px drawn clockwise (``"d": 1``) and the
    notch drawn the other way (``"d": 3``), so the fill (non-zero or even-odd) leaves the notch
    empty in lottie-web, rlottie and ThorVG alike (rlottie filled it when the rectangle's
    direction was left to the renderer)."""
    d, k = size, size / SPRITE_SIZE
    (a, b), half = (NOTCH_X[0] * k, NOTCH_X[1] * k), NOTCH_HALF_WIDTH * k
    return [
        {"ty": "el", "nm": "body", "d": 1, "p": {"a": 0, "k": [0, 0]}, "s": {"a": 0, "k": [d, d]}},
        {
            "ty": "rc",
            "nm": "notch",
            "d": 3,
            "p": {"a": 0, "k": [(a + b) / 2, 0]},
            "s": {"a": 0, "k": [b - a, 2 * half]},
            "r": {"a": 0, "k": 0},
        },
    ]


def _lottie_fill_and_transform(rgb: tuple[float, float, float] = RETIMED_RGB) -> list[dict]:
    return [
        {
            "ty": "fl",
            "nm": "fill",
            "c": {"a": 0, "k": [*rgb, 1]},
            "o": {"a": 0, "k": 100},
            "r": 2,  # even-odd: the notch is a hole whatever the paths' directions
        },
        {
            "ty": "tr",
            "a": {"a": 0, "k": [0, 0]},
            "p": {"a": 0, "k": [0, 0]},
            "s": {"a": 0, "k": [100, 100]},
            "r": {"a": 0, "k": 0},
            "o": {"a": 0, "k": 100},
        },
    ]


def _lottie_keys(values: list[list[float]], holds: np.ndarray) -> list[dict[str, Any]]:
    """Keyframes, one per frame: a hold key where the next frame repeats the pose, linear
    easing (explicit ``i``/``o``, no spatial tangents) elsewhere."""
    n = len(values)
    out = []
    for k, v in enumerate(values):
        key: dict[str, Any] = {"t": k, "s": v}
        if k < n - 1:
            if holds[k]:
                key["h"] = 1
            else:
                key["o"] = {"x": [0.0], "y": [0.0]}
                key["i"] = {"x": [1.0], "y": [1.0]}
        out.append(key)
    return out


def _lottie_sprite_layer(
    layer: Layer, index: int, n: int, rgb: tuple[float, float, float]
) -> dict[str, Any]:
    """A track's sprite (a disc of colour ``rgb``): a shape layer (parented to the sheet) named
    after the track, one position key (and rotation key, for a rigid body) per frame."""
    xy, angle = layer.xy, layer.angle
    holds = np.r_[np.all(xy[1:] == xy[:-1], axis=1), False]
    if angle is not None:
        holds &= np.r_[angle[1:] == angle[:-1], False]
    ks: dict[str, Any] = {
        "a": {"a": 0, "k": [0, 0]},
        "p": {
            "a": 1,
            "k": _lottie_keys([[round(float(a), 6), round(float(b), 6)] for a, b in xy], holds),
        },
        "s": {"a": 0, "k": [100, 100]},
        "o": {"a": 0, "k": 100},
        "r": {"a": 0, "k": 0},
    }
    if angle is not None:
        degrees = [[round(math.degrees(float(a)), 6)] for a in angle]
        ks["r"] = {"a": 1, "k": _lottie_keys(degrees, holds)}
    shapes = [
        {
            "ty": "gr",
            "nm": "sprite",
            "it": [*lottie_sprite_paths(disc_size(layer.export)), *_lottie_fill_and_transform(rgb)],
        }
    ]
    return {
        "ddd": 0,
        "ty": 4,
        "nm": layer.name,
        "ind": index + 2,
        "parent": 1,
        "ip": 0,
        "op": n,
        "st": 0,
        "ks": ks,
        "shapes": shapes,
    }


#: Lottie ``ind`` of the null layer carrying track i's pose: past every sprite's (i + 2).
POSE_LAYER_IND = 100_000


def _lottie_look_layers(
    layer: Layer, index: int, n: int, rgb: tuple[float, float, float]
) -> tuple[list[dict[str, Any]], dict[str, Any] | None]:
    """A track whose look turns or squashes its sprite, or draws a picture (`io.look`): the null
    layer ``NAME pose`` (parented to the sheet: position, rotation = the squash axis, scale =
    sx, sy) and the sprite ``NAME`` as its child (rotation = the rest of the turn) — a shape
    layer with the disc, or an image layer of the picture (an embedded PNG asset, its anchor
    at the origin, scaled to its size). Hold keys where the whole pose repeats. Returns the
    layers (the sprite first: it draws) and the asset, if any."""
    from holdframe.io.look import pose_columns, sprite_spec

    axis, sx, sy, inner = pose_columns(layer)
    xy = layer.xy
    table = np.column_stack([xy, axis, sx, sy, inner])
    holds = np.r_[np.all(table[1:] == table[:-1], axis=1), False]
    pose_ind = POSE_LAYER_IND + index

    def keyed(rows: list[list[float]]) -> dict[str, Any]:
        return {"a": 1, "k": _lottie_keys(rows, holds)}

    pose = {
        "ddd": 0,
        "ty": 3,
        "nm": f"{layer.name} pose",
        "ind": pose_ind,
        "parent": 1,
        "ip": 0,
        "op": n,
        "st": 0,
        "ks": {
            "a": {"a": 0, "k": [0, 0]},
            "p": keyed([[round(float(a), 6), round(float(b), 6)] for a, b in xy]),
            "r": keyed([[round(float(v), 6)] for v in axis]),
            "s": keyed(
                [
                    [round(100 * float(a), 6), round(100 * float(b), 6)]
                    for a, b in zip(sx, sy, strict=True)
                ]
            ),
            "o": {"a": 0, "k": 100},
        },
    }
    spec = sprite_spec(layer)
    ks: dict[str, Any] = {
        "a": {"a": 0, "k": [0, 0]},
        "p": {"a": 0, "k": [0, 0]},
        "s": {"a": 0, "k": [100, 100]},
        "r": keyed([[round(float(v), 6)] for v in inner]),
        "o": {"a": 0, "k": 100},
    }
    sprite: dict[str, Any] = {
        "ddd": 0,
        "ty": 4 if spec.picture is None else 2,
        "nm": layer.name,
        "ind": index + 2,
        "parent": pose_ind,
        "ip": 0,
        "op": n,
        "st": 0,
        "ks": ks,
    }
    asset = None
    if spec.picture is None:
        sprite["shapes"] = [
            {
                "ty": "gr",
                "nm": "sprite",
                "it": [*lottie_sprite_paths(spec.width), *_lottie_fill_and_transform(rgb)],
            }
        ]
    else:
        pw, ph = spec.embedded_size()
        uri = spec.png_data_uri()
        asset = {"id": f"sprite-{index}", "w": pw, "h": ph, "u": "", "p": uri, "e": 1}
        sprite["refId"] = asset["id"]
        ks["a"] = {"a": 0, "k": [spec.anchor[0] * pw, spec.anchor[1] * ph]}
        ks["s"] = {"a": 0, "k": [100 * spec.width / pw, 100 * spec.height / ph]}
    return [sprite, pose], asset


def lottie_json(export: Export | SceneExport) -> dict[str, Any]:
    """A Lottie animation: a null layer "sheet" placing the sheet's origin, and one sprite per
    track (a shape layer named after it, parented to the sheet; the top track first, as Lottie
    draws its first layer on top) with one position key (and rotation key, for a rigid body) per
    frame at the export's rate, each at its track's offset on the scene timeline; a frame the
    next one repeats is a hold key. Positions are the retimed poses in sheet px.

    Written for every renderer, not only lottie-web: ``"ddd": 0`` explicit and first in each
    layer (rlottie reads a layer's keys in order and ignored rotation keys without it), hold
    keys where the pose holds, linear ``i``/``o`` easing on every other key and no spatial
    tangents (``to``/``ti``) at all, rather than null ones."""
    scene = as_scene(export)
    tracks = layers(scene)
    x0, y0, w, h = _bounds(scene)
    n = len(tracks[0].times)
    sprites, assets = [], []
    for i, layer in enumerate(tracks):
        rgb = layer_rgb(tracks, i)
        if draws_look(layer):
            made, asset = _lottie_look_layers(layer, i, n, rgb)
            sprites.append(made)
            assets += [asset] if asset else []
        else:
            sprites.append([_lottie_sprite_layer(layer, i, n, rgb)])
    still = {"a": {"a": 0, "k": [0, 0]}, "s": {"a": 0, "k": [100, 100]}, "o": {"a": 0, "k": 100}}
    return {
        "v": "5.7.0",
        "ddd": 0,
        "nm": "Holdframe retimed motion",
        "fr": scene.rate,
        "ip": 0,
        "op": n,
        "w": int(w),
        "h": int(h),
        "assets": assets,
        "layers": [
            *(one for track in reversed(sprites) for one in track),
            {
                "ddd": 0,
                "ty": 3,
                "nm": "sheet",
                "ind": 1,
                "ip": 0,
                "op": n,
                "st": 0,
                "ks": {**still, "p": {"a": 0, "k": [-x0, -y0]}, "r": {"a": 0, "k": 0}},
            },
        ],
    }


def _lottie(export: Export | SceneExport) -> str:
    return _json(lottie_json(export), separators=(",", ":")) + "\n"


#: The animation's id inside a dotLottie container.
DOTLOTTIE_ID = "holdframe"


def dotlottie_bytes(export: Export | SceneExport) -> bytes:
    """A dotLottie 2.0 container (``.lottie``): a zip of ``manifest.json`` (version "2", one
    animation) and ``a/holdframe.json``, the `lottie_json` animation (2.0 keeps animations in
    ``a/``; dotlottie-web silently refuses a version-2 manifest with 1.0's ``animations/``).
    Deterministic: fixed entry dates, so the same motion gives the same bytes."""
    import io as _io
    import zipfile

    from holdframe import __version__

    manifest = {
        "version": "2",
        "generator": f"Holdframe {__version__}",
        "animations": [{"id": DOTLOTTIE_ID}],
    }
    entries = {
        "manifest.json": _json(manifest, indent=1),
        f"a/{DOTLOTTIE_ID}.json": _lottie(export),
    }
    buf = _io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
        for name, text in entries.items():
            info = zipfile.ZipInfo(name, date_time=(2024, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            zf.writestr(info, text.encode("utf-8"))
    return buf.getvalue()


def _write_dotlottie(export: Export | SceneExport, path: str) -> None:
    """The dotLottie container of `dotlottie_bytes`, written atomically."""
    write_bytes_atomic(path, dotlottie_bytes(export))


# -- SVG with SMIL ----------------------------------------------------------------------------


#: Half the time (s) each frame's pose is held still around its frame time in the SVG: a
#: player that rounds the seek time to whole milliseconds (Firefox) is within 0.5 ms of it.
SMIL_PLATEAU = 0.001


def smil_timing(times: FloatArray, rate: float) -> tuple[float, FloatArray, np.ndarray]:
    """The SVG's clock: ``(dur, key_times, frame_of_key)``.

    ``dur`` (s) is a whole number of milliseconds (a player that rounds it to whole ms, as
    Firefox does, keeps it exactly), at least the last frame's time plus the plateau. Frame k's
    pose is held over [k/F − h, k/F + h], h = min(`SMIL_PLATEAU`, ¼/F), and moves linearly from
    one plateau to the next, so a seek rounded to the millisecond still shows frame k exactly
    (for F up to 500 fps), the middle between two frames is still the middle pose, and a held
    pose stands exactly still. ``key_times`` are the keys' times in s (divide by ``dur`` for
    SMIL's ``keyTimes``); ``frame_of_key`` the frame whose pose each key shows.
    """
    times = np.asarray(times, dtype=np.float64)
    half = min(SMIL_PLATEAU, 0.25 / rate)
    dur = math.ceil((float(times[-1]) + half) * 1000.0 - 1e-6) / 1000.0
    n = len(times)
    starts = np.maximum(times - half, 0.0)
    ends = np.minimum(times + half, dur)
    starts[0], ends[-1] = 0.0, dur
    key_times = np.column_stack([starts, ends]).ravel()
    frame_of_key = np.repeat(np.arange(n), 2)
    if not (np.all(np.isfinite(key_times)) and math.isfinite(dur) and dur > 0):
        raise HoldframeError("SVG export: the frame times are not finite numbers")
    return dur, key_times, frame_of_key


def _svg(export: Export | SceneExport) -> str:
    """SVG whose sprites move by SMIL ``<animateTransform type="translate">`` (``calcMode=
    "linear"``, each frame's pose held over a plateau around its time, `smil_timing`; rigid
    bodies add an ``<animateTransform type="rotate">`` on the same keys): one ``<g>`` per track,
    its ``data-track`` the track's name (``id="sprite"`` for one track, ``sprite-NAME`` for
    several), all on one clock. Not ``<animateMotion>``: it places the sprite by distance along
    the path in single precision, so in Firefox a hold drifted by 10⁻⁵ px; a translate
    interpolates the values themselves. User units are sheet px; the viewBox starts at the box's
    corner."""
    from xml.sax.saxutils import quoteattr

    scene = as_scene(export)
    tracks = layers(scene)
    x0, y0, w, h = _bounds(scene)
    times = tracks[0].times
    dur, key_s, frame = smil_timing(times, scene.rate)
    places = 9 + max(0, math.ceil(math.log10(dur)))  # keys within 1 ns of their times
    key_times = ";".join(_num(t, places) for t in np.minimum(key_s / dur, 1.0))
    idents = slugs([layer.name for layer in tracks])
    groups = []
    for index, layer in enumerate(tracks):
        xy, angle = layer.xy, layer.angle
        r = disc_size(layer.export) / 2
        values = ";".join(f"{_num(xy[k, 0])},{_num(xy[k, 1])}" for k in frame)
        fill = "#" + "".join(f"{round(c * 255):02x}" for c in layer_rgb(tracks, index))
        rotate = ""
        if angle is not None:
            degs = ";".join(_num(math.degrees(angle[k])) for k in frame)
            rotate = (
                '\n      <animateTransform attributeName="transform" type="rotate"'
                f' dur="{_num(dur, 3)}s" calcMode="linear" keyTimes="{key_times}"'
                f' values="{degs}" fill="freeze"/>'
            )
        ident = "sprite" if len(tracks) == 1 else f"sprite-{idents[index]}"
        disc = (
            f'      <circle r="{_num(r)}" fill="{fill}"/>\n'
            f'      <rect x="0" y="{_num(-r / 6)}" width="{_num(r)}" height="{_num(r / 3)}" '
            'fill="#fff"/>\n'
        )
        if draws_look(layer):
            body = _svg_look(layer, ident, disc, dur, key_times, frame)
        else:
            body = f'    <g id="{ident}-body">{rotate}\n{disc}    </g>\n'
        groups.append(
            f'  <g id="{ident}" data-track={quoteattr(layer.name)}>\n'
            '    <animateTransform attributeName="transform" type="translate"'
            f' dur="{_num(dur, 3)}s" calcMode="linear" keyTimes="{key_times}" values="{values}"'
            ' fill="freeze"/>\n'
            f"{body}"
            "  </g>\n"
        )
    return (
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{_num(w)}" height="{_num(h)}" '
        f'viewBox="{_num(x0)} {_num(y0)} {_num(w)} {_num(h)}">\n'
        f"  <title>Holdframe retimed motion, {scene.rate:g} fps, {len(times)} frames</title>\n"
        + "".join(groups)
        + "</svg>\n"
    )


def _svg_look(
    layer: Layer, ident: str, disc: str, dur: float, key_times: str, frame: np.ndarray
) -> str:
    """A track's sprite turned and squashed by its pose (`io.look`): groups ``ident-axis``
    (rotate: the squash axis), ``ident-squash`` (scale sx, sy) and ``ident-body`` (rotate: the
    rest of the turn), each with its own ``animateTransform`` on the translate's keys; the
    picture an ``<image>`` (a data URI) with its anchor at the origin, else the disc."""
    from holdframe.io.look import pose_columns, sprite_spec

    axis, sx, sy, inner = pose_columns(layer)
    spec = sprite_spec(layer)

    def animate(kind: str, values: str) -> str:
        return (
            f'<animateTransform attributeName="transform" type="{kind}"'
            f' dur="{_num(dur, 3)}s" calcMode="linear" keyTimes="{key_times}"'
            f' values="{values}" fill="freeze"/>'
        )

    rotate_axis = animate("rotate", ";".join(_num(axis[k]) for k in frame))
    scale = animate("scale", ";".join(f"{_num(sx[k], 7)} {_num(sy[k], 7)}" for k in frame))
    rotate_rest = animate("rotate", ";".join(_num(inner[k]) for k in frame))
    if spec.picture is None:
        picture = disc
    else:
        ox, oy = spec.offset
        picture = (
            f'      <image x="{_num(ox)}" y="{_num(oy)}" width="{_num(spec.width)}" '
            f'height="{_num(spec.height)}" preserveAspectRatio="none" '
            f'href="{spec.picture.data_uri()}"/>\n'
        )
    return (
        f'    <g id="{ident}-axis">{rotate_axis}\n'
        f'    <g id="{ident}-squash">{scale}\n'
        f'    <g id="{ident}-body">{rotate_rest}\n'
        f"{picture}"
        "    </g></g></g>\n"
    )


# -- CSS @keyframes and Web Animations ---------------------------------------------------------


def _transforms(layer: Layer) -> list[str]:
    """Each frame's CSS transform: the position, then (a look that turns or squashes the
    sprite) its squash axis, squash and the rest of its turn (`io.look`), else a rigid body's
    rotation."""
    out = []
    if layer.pose is not None:
        from holdframe.io.look import css_transform, pose_columns

        axis, sx, sy, inner = pose_columns(layer)
        for k, (a, b) in enumerate(layer.xy):
            out.append(
                css_transform(
                    _num(a),
                    _num(b),
                    _num(axis[k]),
                    _num(sx[k], 7),
                    _num(sy[k], 7),
                    _num(inner[k]),
                )
            )
        return out
    for k, (a, b) in enumerate(layer.xy):
        tf = f"translate({_num(a)}px, {_num(b)}px)"
        if layer.angle is not None:
            tf += f" rotate({_num(math.degrees(layer.angle[k]))}deg)"
        out.append(tf)
    return out


def _web_names(tracks: list[Layer]) -> list[str]:
    """Each track's name in the CSS and Web Animations exports: ``motion`` alone (the names a
    one-track file always had), else ``motion-NAME``."""
    if len(tracks) == 1:
        return ["motion"]
    return [f"motion-{ident}" for ident in slugs([layer.name for layer in tracks])]


def _css(export: Export | SceneExport) -> str:
    """A CSS snippet: per track, ``@keyframes holdframe-motion`` (``holdframe-motion-NAME`` for
    each of several tracks) with one keyframe per frame of the scene, and a rule playing it with
    ``linear`` timing (CSS's default ``ease`` would distort the timing) on ``.holdframe-sprite``
    (``.holdframe-sprite-NAME``). All share one clock: a track's frames before it starts and
    after it ends hold its first and last pose. The transform is the pose in sheet px; put the
    element's centre at its origin."""
    scene = as_scene(export)
    tracks = layers(scene)
    dur, share = _fractions(tracks[0].times, "CSS")
    lines = [
        f"/* Holdframe retimed motion: {len(share)} frames at {scene.rate:g} fps; "
        "transform = the pose in sheet px (centre the element on its origin). */",
    ]
    for layer, name in zip(tracks, _web_names(tracks), strict=True):
        rule = "sprite" + name.removeprefix("motion")
        if len(tracks) > 1:
            lines.append(f"/* track: {comment_text(layer.name)} */")
        lines.append(f"@keyframes holdframe-{name} {{")
        lines += [
            f"  {_num(100 * u, 7)}% {{ transform: {tf}; }}"
            for u, tf in zip(share, _transforms(layer), strict=True)
        ]
        lines += [
            "}",
            f".holdframe-{rule} {{",
            f"  animation: holdframe-{name} {_num(dur * 1000, 6)}ms linear 0s 1 normal both;",
            "}",
        ]
    return "\n".join(lines) + "\n"


def waapi_keyframes(export: Export | SceneExport) -> dict[str, Any]:
    """``{"keyframes": [{"offset", "transform"}, …], "timing": {…}}`` for
    ``element.animate(keyframes, timing)`` (duration in ms, linear easing), of the first track;
    with several tracks also ``"tracks": [{"name", "keyframes", "timing"}, …]``, one animation
    each, on one clock."""
    scene = as_scene(export)
    tracks = layers(scene)
    dur, share = _fractions(tracks[0].times, "Web Animations")
    timing = {"duration": dur * 1000, "easing": "linear", "fill": "both", "iterations": 1}

    def keyframes(layer: Layer) -> list[dict[str, Any]]:
        return [
            {"offset": round(float(u), 12), "transform": tf}
            for u, tf in zip(share, _transforms(layer), strict=True)
        ]

    out: dict[str, Any] = {"keyframes": keyframes(tracks[0]), "timing": timing}
    if len(tracks) > 1:
        out["tracks"] = [
            {"name": layer.name, "keyframes": keyframes(layer), "timing": timing}
            for layer in tracks
        ]
    out["fps"] = scene.rate
    return out


def _waapi_json(export: Export | SceneExport) -> str:
    return _json(waapi_keyframes(export), indent=1) + "\n"


def _waapi_js(export: Export | SceneExport) -> str:
    data = waapi_keyframes(export)
    head = (
        f"// Holdframe retimed motion: {len(data['keyframes'])} frames at {data['fps']:g} fps.\n"
        "// animateHoldframe(element) plays it with the Web Animations API; the transform is\n"
        "// the pose in sheet px (centre the element on its origin).\n"
    )
    if "tracks" not in data:
        return (
            head
            + f"export const keyframes = {_json(data['keyframes'])};\n"
            + f"export const timing = {_json(data['timing'])};\n"
            + "export function animateHoldframe(element) {\n"
            + "  return element.animate(keyframes, timing);\n"
            + "}\n"
        )
    return (
        head.replace(
            "animateHoldframe(element) plays it",
            "animateHoldframe(elements) plays every track (elements[name])",
        )
        + f"export const tracks = {_json(data['tracks'])};\n"
        + "export const keyframes = tracks[0].keyframes;\n"
        + "export const timing = tracks[0].timing;\n"
        + "export function animateHoldframe(elements) {\n"
        + "  return tracks.map((t) => elements[t.name].animate(t.keyframes, t.timing));\n"
        + "}\n"
    )


# -- CSV and the frame list --------------------------------------------------------------------


def _track_table(
    export: Export, grid: FloatArray, space: str, with_angle: bool = False
) -> tuple[list[str], np.ndarray]:
    """One track's columns at scene frame times ``grid`` (its own: less its offset);
    ``with_angle``: an ``angle_rad`` column even for a sprite that does not turn (0)."""
    result = export._require_result("CSV")
    local = grid - export.offset
    warp = result.warp(local)
    if export.original.dim == 2 or export.rigid:
        _, xy, angle = export.planar("retimed", local)
        names = [f"x_{space}", f"y_{space}"]
        if angle is None and with_angle:  # a table with a rigid body: a sprite that never turns
            angle = np.zeros(len(xy))
        poses = xy if angle is None else np.c_[xy, angle]
        if angle is not None:
            names.append("angle_rad")
    else:
        from holdframe.io import snap_holds

        poses = snap_holds(np.asarray(result.at(local), dtype=np.float64))
        names = [f"p{i}_{space}" for i in range(export.original.dim)]
    table = np.c_[np.arange(len(grid)), grid, poses]
    if warp is not None:
        names.append("source_t_s")
        table = np.c_[table, warp]
    return ["frame", "t_s", *names], table


def _listed(header: list[str]) -> str:
    """A table's pose columns in a few words: ``x_px, y_px``, or ``114 pose columns (p0_px …
    p113_px)``."""
    pose_columns = [c for c in header[2:] if c != "source_t_s"]
    if len(pose_columns) <= 4:
        return ", ".join(pose_columns)
    return f"{len(pose_columns)} pose columns ({pose_columns[0]} … {pose_columns[-1]})"


def _columns(export: Export | SceneExport) -> tuple[list[str], list[tuple[str, np.ndarray]]]:
    """The frame tables' header and, per track, its name and rows (frame, scene time, pose…,
    source time). Every track of one table has the same columns."""
    scene = as_scene(export)
    single = scene.single
    grid = scene.frame_times() if single is None else single.frame_times() + single.offset
    header: list[str] | None = None
    out = []
    turns = any(t.rigid for t in scene.tracks)
    tables = []
    for track in scene.tracks:
        space = unit_text(track.units.get("space", "px"))  # (each its own: a header names it)
        tables.append((track, *_track_table(track, grid, space, with_angle=turns)))
    # a track of a method that makes new poses has no source time: its cells are left empty
    # where another's are filled (such a scene was refused, naming two equal layouts)
    if any(c[-1] == "source_t_s" for _, c, _ in tables):
        tables = [
            (t, c, table)
            if c[-1] == "source_t_s"
            else (t, [*c, "source_t_s"], np.c_[table, np.full(len(table), np.nan)])
            for t, c, table in tables
        ]
    for track, cols, table in tables:
        if header is None:
            header = cols
        elif cols != header:
            raise HoldframeError(
                f"a table holds tracks of one layout; {track.name!r} has "
                f"{_listed(cols)} and {scene.tracks[0].name!r} has {_listed(header)} "
                "(leave one out, or export them apart)"
            )
        _finite(table[:, :-1] if cols[-1] == "source_t_s" else table, "CSV")
        out.append((track.name, table))
    return header or [], out


def _csv(export: Export | SceneExport) -> str:
    """CSV: ``track,frame,t_s,x_px,y_px[,angle_rad],source_t_s`` — per track, one row per frame
    of the scene at the export's rate (t_s the scene time; the track's own time is
    ``t_s − offset``); the header names each column's unit."""
    cols, tracks = _columns(export)
    rows = [",".join(["track", *cols])]
    for name, table in tracks:
        cell = _csv_cell(name)
        for row in table:
            values = [repr(float(v)) if v == v else "" for v in row[1:]]  # (NaN: no value)
            rows.append(",".join([cell, str(int(row[0])), *values]))
    return "\n".join(rows) + "\n"


def _csv_cell(text: str) -> str:
    """A CSV field: quoted when it holds a comma, a quote or a line break (RFC 4180)."""
    text = unit_text(text) if any(0xD800 <= ord(c) <= 0xDFFF for c in text) else text
    if any(c in text for c in ',"\n\r'):
        return '"' + text.replace('"', '""') + '"'
    return text


def _frames(export: Export | SceneExport) -> str:
    """A plain frame list: a comment header, then per track (a ``# track:`` line before each
    of several) one line per frame: the pose's coordinates (space units; angle in radians for
    a rigid body), separated by spaces."""
    scene = as_scene(export)
    cols, tracks = _columns(scene)
    names = [c for c in cols[2:] if c != "source_t_s"]
    first = tracks[0][1]
    start = first[0, 1] if len(first) else scene.start
    head = [
        f"# holdframe frame list: {len(first)} frames at {scene.rate:g} fps "
        f"(frame k at {_num(float(start))} + k/{scene.rate:g} s)",
        "# " + " ".join(names),
    ]
    lines: list[str] = []
    for name, table in tracks:
        if len(tracks) > 1:
            lines.append(f"# track: {comment_text(name)}")
        lines += [" ".join(repr(float(v)) for v in row[2 : 2 + len(names)]) for row in table]
    return "\n".join(head + lines) + "\n"


# -- GIF and MP4 previews ----------------------------------------------------------------------


def gif_delays(count: int, fps: float) -> list[int]:
    """Per-frame GIF delays in whole centiseconds whose running sum stays within half a
    centisecond of k/fps (24 fps: 4, 4, 5, 4, 4, 5, …), so the total duration is exact."""
    ends = np.round(np.arange(1, count + 1) * 100.0 / fps).astype(int)
    return np.diff(np.r_[0, ends]).tolist()


def preview_layout(export: Export | SceneExport) -> dict[str, Any]:
    """Where the previews draw: each motion in its own panel of ``width`` × ``height`` px
    (original left, retimed right); sheet point (x, y) is at pixel (x − x0 + panel·width, y − y0).
    """
    x0, y0, w, h = _bounds(export)
    if (
        not (math.isfinite(w) and math.isfinite(h))
        or 2 * w > MAX_PREVIEW_SIDE
        or h > MAX_PREVIEW_SIDE
    ):
        raise HoldframeError(
            f"the preview would be {2 * w:.3g} × {h:.3g} px, larger than {MAX_PREVIEW_SIDE} px a "
            "side (the motion spans more sheet px than a video frame holds); export .json, .csv "
            "or a web format instead"
        )
    w, h = int(w) + int(w) % 2, int(h) + int(h) % 2
    return {"x0": x0, "y0": y0, "width": w, "height": h, "radius": SPRITE_SIZE / 2}


def preview_frames(export: Export | SceneExport):
    """The preview's frames as RGB arrays (H × 2W × 3, uint8), one per frame: every track's
    original on the left, its result on the right (of several tracks, each in its track's
    colour on both sides), each sprite an
    anti-aliased disc (coverage from the exact distance to its centre, so its centroid is the
    pose to a fraction of a pixel), a rigid body's with a white stripe along its angle."""
    scene = as_scene(export)
    layout = preview_layout(scene)
    w, h = layout["width"], layout["height"]
    # (panel, layer, colour, disc radius): originals first, so results are drawn over them
    sprites = []
    originals = layers(scene, "original")
    for index, layer in enumerate(originals):
        # a lone track's original in the original's blue; of several, each in its track's
        # colour on both sides (four blue discs told no layer from another)
        rgb = ORIGINAL_RGB if len(originals) == 1 else layer_rgb(originals, index)
        colour = np.asarray([round(c * 255) for c in rgb], float)
        sprites.append((0, layer, colour, disc_size(layer.export) / 2))
    results = layers(scene, "retimed")
    for index, layer in enumerate(results):
        rgb = layer_rgb(results, index)
        colour = np.asarray([round(c * 255) for c in rgb], float)
        sprites.append((1, layer, colour, disc_size(layer.export) / 2))
    background = np.full((h, 2 * w, 3), 255, dtype=np.uint8)
    background[:, w - 1 : w + 1] = 200
    count = len(sprites[0][1].xy)
    bits = max(count - 1, 1).bit_length()
    for k in range(count):
        img = background.copy()
        # the frame number in grey bits at the bottom left: every frame differs from the last,
        # so encoders keep held frames as frames of their own
        for bit in range(bits):
            if (k >> bit) & 1:
                img[h - 6 : h - 3, 4 + 4 * bit : 7 + 4 * bit] = 160
        for panel, layer, colour, r in sprites:
            poses, angles = layer.xy, layer.angle
            cx = poses[k, 0] - layout["x0"] + panel * w
            cy = poses[k, 1] - layout["y0"]
            size = math.ceil(r) + 2
            if draws_look(layer):  # turned and squashed by its pose, or a picture
                _draw_look(img, layer, k, cx, cy, colour, r)
                continue
            x_lo, y_lo = max(int(cx) - size, 0), max(int(cy) - size, 0)
            x_hi, y_hi = min(int(cx) + size + 1, 2 * w), min(int(cy) + size + 1, h)
            # pixel (i, j) covers [i, i + 1) × [j, j + 1): its centre is at (i + ½, j + ½)
            xs = np.arange(x_lo, x_hi) + 0.5 - cx
            ys = np.arange(y_lo, y_hi)[:, None] + 0.5 - cy
            cover = np.clip(r + 0.5 - np.hypot(xs, ys), 0.0, 1.0)
            if angles is not None:  # a stripe through the centre, so the centroid stays put
                a = angles[k]
                across = np.abs(-xs * math.sin(a) + ys * math.cos(a))
                cover = cover * np.clip(across - r / 6 + 0.5, 0.0, 1.0)
            patch = img[y_lo:y_hi, x_lo:x_hi].astype(np.float64)
            patch += (colour - patch) * cover[..., None]
            img[y_lo:y_hi, x_lo:x_hi] = np.round(patch).astype(np.uint8)
        yield img


def _draw_look(
    img: np.ndarray, layer: Layer, k: int, cx: float, cy: float, colour: Any, r: float
) -> None:
    """Frame k of a layer drawn through its map (`io.look.matrices`, `io.raster`): its picture,
    else the disc (with a stripe along its +x axis when it turns)."""
    from holdframe.io.look import matrices, sprite_spec
    from holdframe.io.raster import draw_disc, draw_picture

    spec = sprite_spec(layer)
    m = matrices(layer)[k]
    if spec.picture is None:
        turns = layer.angle is not None or (layer.pose is not None and layer.export.look.orient)
        draw_disc(img, cx, cy, r, colour, m, stripe=turns)
        return
    size = (max(1, math.ceil(spec.width)), max(1, math.ceil(spec.height)))
    draw_picture(img, cx, cy, spec.picture.rgba(*size), (spec.width, spec.height), spec.anchor, m)


def _gif_palette(export: Export | SceneExport | None = None) -> Any:
    """A fixed palette: white, the greys, and each sprite colour blended with white in 32 steps
    (the anti-aliased edges), so frames map to it quickly and every frame shares it. A track
    drawn with a picture has its colours too: the palette is then made from a few of the
    preview's own frames (the greys and white kept exact)."""
    from PIL import Image

    colours = [(255, 255, 255), (200, 200, 200), (160, 160, 160)]
    pictured = export is not None and any(
        e.look is not None and e.look.sprite is not None for e in as_scene(export).tracks
    )
    if pictured:
        step = max(1, len(layers(export)[0].times) // 12)
        pick = [f for k, f in enumerate(preview_frames(export)) if k % step == 0][:12]
        mosaic = Image.fromarray(np.concatenate(pick, axis=0))
        adaptive = mosaic.quantize(256 - len(colours), method=Image.Quantize.MEDIANCUT)
        found = adaptive.getpalette()[: 3 * (256 - len(colours))]
        colours += [tuple(found[i : i + 3]) for i in range(0, len(found), 3)]
    else:
        sprites = [ORIGINAL_RGB, RETIMED_RGB]
        if export is not None:  # (each colour once, whichever tracks share it)
            tracks = as_scene(export).tracks
            sprites = sorted({ORIGINAL_RGB, *(layer_rgb(tracks, i) for i in range(len(tracks)))})
        steps = max(4, min(32, (256 - len(colours)) // len(sprites) + 1))
        for rgb in sprites:
            full = np.asarray([round(c * 255) for c in rgb], dtype=float)
            for u in np.linspace(0.0, 1.0, steps)[1:]:
                colours.append(tuple(round(v) for v in 255 + (full - 255) * u))
    flat = [v for c in colours for v in c]
    palette = Image.new("P", (1, 1))
    palette.putpalette(flat + flat[:3] * (256 - len(colours)))
    return palette


def _gif_frame_blocks(image: Any, palette_rgb: bytes) -> tuple[bytes, bytes | None]:
    """One P-mode image as GIF blocks: its LZW-coded image data (from the image descriptor's
    packed byte on: local table flag, LZW code size, sub-blocks) encoded by Pillow, and its
    colour table when it is not ``palette_rgb``."""
    import io as _io

    buf = _io.BytesIO()
    image.save(buf, format="GIF", optimize=False, interlace=False)
    data = buf.getvalue()
    packed = data[10]
    pos = 13
    table = None
    if packed & 0x80:
        size = 3 << ((packed & 7) + 1)
        table = data[pos : pos + size]
        pos += size
    while data[pos] == 0x21:  # extensions: label, then sub-blocks up to a zero length
        pos += 2
        while data[pos]:
            pos += data[pos] + 1
        pos += 1
    if data[pos] != 0x2C:
        raise HoldframeError("GIF export: the encoder wrote an unexpected block")
    local = data[pos + 9]
    if local & 0x80:  # already a local table
        size = 3 << ((local & 7) + 1)
        table = data[pos + 10 : pos + 10 + size]
        body = data[pos + 10 + size : -1]
    else:
        body = data[pos + 10 : -1]  # LZW code size and sub-blocks, without the trailer
    return body, (None if table == palette_rgb else table)


def refuse_rate(format_name: str, rate: float) -> None:
    """A `HoldframeError` for a frame rate (fps) the format cannot play: a GIF above
    `MAX_GIF_FPS`, an MP4 above `MAX_MP4_FPS` (checked by the writers, and up front by a
    batch given --fps, rather than failing every file)."""
    if format_name == "gif" and rate > MAX_GIF_FPS:
        raise HoldframeError(
            f"a GIF plays at most {MAX_GIF_FPS:g} frames per second, not {rate:g} (browsers "
            f"show shorter frames for a tenth of a second); give --fps {MAX_GIF_FPS:g} or "
            "less, or write an MP4"
        )
    if format_name == "mp4" and rate > MAX_MP4_FPS:  # players and ffmpeg's demuxer lose it
        raise HoldframeError(
            f"an MP4 plays at most {MAX_MP4_FPS:g} frames per second, not {rate:g}; "
            f"give --fps {MAX_MP4_FPS:g} or less (or write a frame list)"
        )


def _write_gif(export: Export | SceneExport, path: str) -> None:
    """An animated GIF of both motions side by side, looping, delays as `gif_delays`.

    Streamed: each frame is drawn, mapped to the fixed palette, cut to the box that changed
    since the frame before ("do not dispose", as every player composes them) and written to
    the file before the next is drawn, so memory stays that of a few frames however long the
    motion (Pillow's own multi-frame writer keeps every frame until the end)."""
    refuse_rate("gif", as_scene(export).rate)
    if path == "-":  # stdout: the file in memory (not its frames), then checked writes
        import io as _io

        from holdframe.core.timed_path import write_stdout

        buf = _io.BytesIO()
        _gif_stream(export, buf)
        write_stdout(buf.getvalue())
        return
    layout = preview_layout(export)  # refuses an oversized preview before the file is made
    with atomic_file(path) as tmp, open(tmp, "wb") as fh:
        _gif_stream(export, fh, layout)


def _gif_stream(
    export: Export | SceneExport, fh: Any, layout: dict[str, Any] | None = None
) -> None:
    """Write the GIF of `_write_gif` to the binary file ``fh``, a frame at a time."""
    import struct

    from PIL import Image

    layout = layout or preview_layout(export)
    width, height = 2 * layout["width"], layout["height"]
    palette = _gif_palette(export)
    table = bytes(palette.getpalette()[: 3 * 256])
    table += bytes(768 - len(table))
    delays = gif_delays(len(layers(export)[0].times), as_scene(export).rate)
    fh.write(b"GIF89a" + struct.pack("<HHBBB", width, height, 0xF7, 0, 0) + table)
    fh.write(b"\x21\xff\x0bNETSCAPE2.0\x03\x01\x00\x00\x00")  # loop for ever
    previous = None
    for k, frame in enumerate(preview_frames(export)):
        indexed = np.asarray(
            Image.fromarray(frame).quantize(palette=palette, dither=Image.Dither.NONE)
        )
        if previous is None:
            x0, y0, x1, y1 = 0, 0, width, height
        else:
            ys, xs = np.nonzero(indexed != previous)
            if xs.size:
                x0, y0, x1, y1 = xs.min(), ys.min(), xs.max() + 1, ys.max() + 1
            else:
                x0, y0, x1, y1 = 0, 0, 1, 1
        previous = indexed
        crop = Image.fromarray(np.ascontiguousarray(indexed[y0:y1, x0:x1]), mode="P")
        crop.putpalette(table)
        body, own_table = _gif_frame_blocks(crop, table)
        # graphic control: disposal 1 (keep), the delay in centiseconds
        fh.write(b"\x21\xf9\x04" + struct.pack("<BHBB", 1 << 2, delays[k], 0, 0))
        flags = 0 if own_table is None else 0x80 | (len(own_table).bit_length() - 3)
        fh.write(b"\x2c" + struct.pack("<HHHHB", x0, y0, x1 - x0, y1 - y0, flags))
        fh.write((own_table or b"") + body)
    fh.write(b"\x3b")


def _write_mp4(export: Export | SceneExport, path: str) -> None:
    """An H.264 MP4 (yuv420p) of both motions side by side at exactly the export's rate,
    streamed to imageio-ffmpeg's own ffmpeg frame by frame. H.264 is lossy: a held frame is
    not an exact repeat of the one before (see README, Formats; the GIF's are).

    ffmpeg runs with its messages captured: a failure (a full disk while it writes the file's
    index, say) is one line, never ffmpeg's own lines or a truncated file."""
    import subprocess
    import tempfile
    from fractions import Fraction

    import imageio_ffmpeg

    if path == "-":
        raise HoldframeError("an MP4 cannot be written to stdout; name a file")
    refuse_rate("mp4", export.rate)
    layout = preview_layout(export)
    width, height = 2 * layout["width"], layout["height"]
    rate = Fraction(export.rate).limit_denominator(1_000_000)
    with atomic_file(path) as tmp, tempfile.TemporaryFile() as log:
        cmd = [
            imageio_ffmpeg.get_ffmpeg_exe(),
            "-nostdin", "-y", "-loglevel", "error",
            "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", f"{width}x{height}",
            "-r", f"{rate.numerator}/{rate.denominator}", "-i", "-",
            "-an", "-c:v", "libx264", "-pix_fmt", "yuv420p", "-crf", "18",
            "-f", "mp4", str(tmp),
        ]  # fmt: skip
        proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, stderr=log)
        broken = None
        try:
            for frame in preview_frames(export):
                proc.stdin.write(np.ascontiguousarray(frame).tobytes())
            proc.stdin.close()
        except (BrokenPipeError, OSError) as exc:  # ffmpeg stopped: its log says why
            broken = exc
        except BaseException:
            proc.kill()
            proc.wait()
            raise
        code = proc.wait()
        if code != 0 or broken is not None:
            log.seek(0)
            text = log.read().decode("utf-8", "replace") or str(broken or f"status {code}")
            raise _ffmpeg_error(path, tmp, RuntimeError(text))


def _ffmpeg_error(path: str, tmp: Any, exc: BaseException) -> HoldframeError:
    """One line for an encoder that failed: the disk (full, read-only) when that is why, else
    ffmpeg's own last line."""
    import errno
    import shutil

    text = str(exc)
    with contextlib.suppress(OSError):
        if shutil.disk_usage(os.path.dirname(os.path.abspath(tmp))).free < 1 << 20:
            return HoldframeError(f"{path}: could not write ({os.strerror(errno.ENOSPC)})")
    if "No space left" in text or getattr(exc, "errno", None) == errno.ENOSPC:
        return HoldframeError(f"{path}: could not write ({os.strerror(errno.ENOSPC)})")
    lines = [line.strip() for line in text.splitlines() if line.strip()]
    detail = next((line for line in reversed(lines) if "rror" in line), lines[-1] if lines else "")
    return HoldframeError(f"{path}: ffmpeg could not encode the preview ({detail[:200]})")


# -- the table ---------------------------------------------------------------------------------


def _is_bvh(text: str) -> bool:
    return text.lstrip()[:9].upper() == "HIERARCHY"


def _is_json(text: str) -> bool:
    return text.lstrip()[:1] == "{"


def register_all() -> None:
    """Fill `holdframe.io.FORMATS` with the built-in formats, in file-dialog order."""
    text = _text_writer
    for fmt in (
        Format(
            "json", "Timed paths", (".json",), _write_json, _read_json, _is_json, keeps_times=True
        ),
        Format(
            "bvh",
            "Motion capture (BVH)",
            (".bvh",),
            _write_bvh,
            _read_bvh,
            _is_bvh,
            "mocap",
            keeps_times=True,
        ),
        Format("lottie", "Lottie animation", (".lottie.json",), text(_lottie), needs="planar"),
        Format("dotlottie", "dotLottie animation", (".lottie",), _write_dotlottie, needs="planar"),
        Format("svg", "SVG with SMIL animation", (".svg",), text(_svg), needs="planar"),
        Format("css", "CSS @keyframes", (".css",), text(_css), needs="planar"),
        Format("waapi", "Web Animations (JavaScript)", (".js",), text(_waapi_js), needs="planar"),
        Format(
            "waapi-json",
            "Web Animations keyframes (JSON)",
            (".waapi.json",),
            text(_waapi_json),
            needs="planar",
        ),
        Format("csv", "CSV table", (".csv",), text(_csv), one_layout=True),
        Format("frames", "Frame list", (".frames.txt",), text(_frames), one_layout=True),
        Format("gif", "GIF preview", (".gif",), _write_gif, needs="planar"),
        Format("mp4", "MP4 preview", (".mp4",), _write_mp4, needs="planar"),
    ):
        register(replace(fmt, scenes=True))  # every built-in writer writes every track
