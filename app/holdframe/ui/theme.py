"""The editor's palette: every colour a view paints is named here, once.

Colours are hex strings, which pyqtgraph, Qt style sheets and rich text take as they are;
`qcolor` makes a `QColor` for a painter. A view never writes a colour of its own, so the
original is the same blue and the result the same orange on the canvas, the plots, the
figures and the comparison window.
"""

from __future__ import annotations

from PySide6.QtGui import QColor

from holdframe.colours import TRACK_COLOURS as _TRACK_COLOURS
from holdframe.colours import palette_colour

# -- the two motions ------------------------------------------------------------------------------
#: The motion as drawn: its frame ticks, its sprite's ring, its plots.
ORIGINAL = "#2f7fd0"
#: The retimed motion (the result): its ticks, its sprite, its plots, the selected key.
RESULT = "#e8641b"

# -- timing -----------------------------------------------------------------------------------
#: A hold the filter makes (diamonds on the canvas and the plots).
HOLD = "#c0392b"
#: A hold the animator inserted.
INSERTED = "#8e44ad"
#: A frame pinned in Retime mode.
PIN = "#1e8449"
#: Keyframes (canvas, keyframe strip, the mode's name in the status bar).
KEY = "#6a3fb5"

# -- the sheet and its text -------------------------------------------------------------------
#: The canvas's paper.
PAPER = "#fbfaf6"
#: The drawn path, the identity line of the warp plot and the last result's (grey) figures.
PATH = "#9aa3ad"
#: Text and lines that must read on paper: labels, the playhead.
INK = "#2b2b2b"
#: Secondary text: a method's note, the canvas's legend and captions.
MUTED = "#6b7178"
#: Hints on an empty canvas or strip.
HINT = "#7a8088"
#: Thin rules: the keyframe strip's axis.
RULE = "#b9bec4"
#: The keyframe strip's background.
STRIP = "#f1f2f4"
#: A capture's ground line.
GROUND = "#c9ccd0"
#: A physics scene's floor, walls and steps.
SCENERY = "#b8aa92"
#: A pendulum's rod and pivot.
ROD = "#5b5f66"
#: Outlines and halos that keep markers and labels apart from what is under them; the plots'
#: background.
WHITE = "#ffffff"

#: The other tracks' colours on the canvas and the timeline, in stacking order (the current
#: track is drawn in the original's and the result's colours): `holdframe.colours`' palette.
TRACK_COLOURS = _TRACK_COLOURS


def track_colour(index: int) -> str:
    """The ``index``-th track colour, ``"#rrggbb"`` (`holdframe.colours.palette_colour`)."""
    return palette_colour(index)


#: Another take played beside the active one (the takes panel's Ghost), as a dashed ring.
GHOST = "#7d3c98"

#: Each method's colour in the comparison window.
METHOD_COLOURS = {
    "animation-bilateral": RESULT,
    "image-bilateral": INSERTED,
    "keyframe-ease": "#27ae60",
    "cartoon": HOLD,
}


def method_colour(name: str) -> str:
    """A method's colour in the comparison window: its own, else the next spare track colour
    (a method added to the registry needs no colour to be shown)."""
    if name in METHOD_COLOURS:
        return METHOD_COLOURS[name]
    from holdframe.core.methods import METHODS

    spare = [n for n in METHODS if n not in METHOD_COLOURS]
    return TRACK_COLOURS[spare.index(name) % len(TRACK_COLOURS)] if name in spare else INK


def qcolor(colour: str) -> QColor:
    """``colour`` (a name of this module's palette, e.g. `ORIGINAL`) as a `QColor`."""
    return QColor(colour)
