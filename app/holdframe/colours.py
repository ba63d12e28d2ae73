"""Track colours, ``"#rrggbb"``: the palette a track without a colour of its own is given
(`scene.model.Track.colour`), for the editor and the exports alike (no Qt here)."""

from __future__ import annotations

import colorsys

#: Track colours in stacking order, for tracks without one of their own (`Track.colour`): the
#: tracks list's swatches, the timeline's bars, other tracks on the canvas, the exports.
TRACK_COLOURS = ("#16a085", "#b7950b", "#a04000", "#2c3e50", "#c2185b", "#5d6d7e", "#117a65")


def palette_colour(index: int) -> str:
    """The ``index``-th track colour, ``"#rrggbb"``: `TRACK_COLOURS`, then hues a golden angle
    apart (saturation 0.7, value 0.6), so no two tracks of a scene share one."""
    if index < len(TRACK_COLOURS):
        return TRACK_COLOURS[index]
    hue = (0.08 + (index - len(TRACK_COLOURS)) * 0.618034) % 1.0
    return "#" + "".join(f"{round(c * 255):02x}" for c in colorsys.hsv_to_rgb(hue, 0.7, 0.6))


def own_indices(own: list[str | None]) -> set[int]:
    """The palette places of the colours in ``own`` that are the palette's (None: none)."""
    palette = [c.lower() for c in TRACK_COLOURS]
    return {palette.index(c.lower()) for c in own if c is not None and c.lower() in palette}


def lowest_free(used: set[int]) -> int:
    """The lowest palette place not in ``used``: the one a track without a colour is given."""
    return next(i for i in range(len(used) + 1) if i not in used)


def scene_colours(own: list[str | None]) -> list[str]:
    """Each track's colour, in stacking order, from its own (``own``; None for none): a track
    without one gets the palette's lowest that no track has, as the editor gives them
    (`ui.document.Document.colour_index`), so no two tracks of a scene share one (an export
    of a file with some colours saved drew two tracks alike)."""
    used = own_indices(own)
    out = []
    for colour in own:
        if colour is None:
            index = lowest_free(used)
            used.add(index)
            colour = palette_colour(index)
        out.append(colour)
    return out
