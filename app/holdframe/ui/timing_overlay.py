"""What the canvas draws and picks for direct timing: hold markers, frame handles, pins, onion skin.

Holds are drawn as diamonds *above* the pose they rest at (offset by `MARKER_OFFSET`, joined to
the pose by a short leader), so the sprite never hides them, each labelled with its length in
chart frames ("×18"). Dragging a marker up or down sets the hold's weight (an inserted hold's
marker: its length in frames). In Retime mode each
frame tick of the result is a handle: dragging it along the path pins that frame to a pose.
All positions here are widget pixels unless named otherwise; times are seconds.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol

import numpy as np
from PySide6.QtCore import QPointF, QRectF, Qt
from PySide6.QtGui import (
    QColor,
    QFont,
    QFontMetrics,
    QFontMetricsF,
    QImage,
    QPainter,
    QPen,
    QPixmap,
    QPolygonF,
)

from holdframe.core.timing import Hold, inserted_at, rests
from holdframe.core.trajectory import FloatArray, Trajectory
from holdframe.ui import theme
from holdframe.ui.lines import LineSegments
from holdframe.ui.theme import qcolor

if TYPE_CHECKING:
    from holdframe.scene.model import Track
    from holdframe.ui.document import Document
    from holdframe.ui.sprite import Sprite


class CanvasView(Protocol):
    """What the overlay reads of the canvas it draws on and picks in (`canvas.MotionCanvas`).

    Named here, so that this module needs nothing of the canvas's: the canvas uses the
    overlay, never the other way round.
    """

    doc: Document
    onion_every: int
    onion_count: int
    show_original_sprite: bool

    @property
    def draws_path(self) -> bool: ...

    def to_widget(self, x: float, y: float) -> QPointF: ...

    def sheet_rect(self) -> QRectF: ...

    def paper_rect(self) -> QRectF: ...

    def scale(self) -> float: ...

    def font(self) -> QFont: ...

    def label_room(self) -> LabelRoom: ...

    def sprite_of(self, track: Track) -> Sprite: ...

    def sprite_size(self, track: Track) -> float: ...

    def sprite_matrix(self, track: Track, local: float) -> FloatArray | None: ...


#: How far (widget px) above its pose a hold marker sits.
MARKER_OFFSET = 42.0
#: Half the width of a hold marker's diamond (widget px).
MARKER_SIZE = 7.0
#: The most times a hold marker moves up out of the way of the markers placed before it.
MAX_STACK = 8
#: Hold weight gained per widget pixel of upward drag (60 px = one step of weight).
WEIGHT_PER_PX = 1.0 / 60.0
#: Widget pixels of vertical drag per frame of an inserted hold.
PX_PER_FRAME = 6.0
#: A press in Record mode must move at least this far (widget px) to record a motion.
MIN_STROKE_PX = 4.0
#: How close (widget px) a press must be to a frame handle or marker to pick it.
HANDLE_RADIUS = 9.0

HOLD_COLOUR = qcolor(theme.HOLD)
INSERTED_COLOUR = qcolor(theme.INSERTED)
PIN_COLOUR = qcolor(theme.PIN)
HANDLE_COLOUR = qcolor(theme.RESULT)
WHITE = qcolor(theme.WHITE)
INK_COLOUR = qcolor(theme.INK)


@dataclass(frozen=True)
class HoldMarker:
    """One hold of the shown result as the canvas draws it.

    Attributes:
        hold: the hold (output times, original time of its pose).
        anchor: the held pose, widget px.
        at: the marker's centre, widget px.
        frames: chart frames the result rests there.
        inserted: index into ``doc.timing.inserted`` for an inserted hold, else None.
    """

    hold: Hold
    anchor: QPointF
    at: QPointF
    frames: int
    inserted: int | None


def shown_holds(doc) -> list[Hold]:
    """The holds shown as objects: every extreme inside the motion, the ends when they rest."""
    return list(doc.hold_table().holds)


@dataclass(frozen=True)
class MarkerPlace:
    """Where the canvas's sheet sits when its markers are placed: the sheet's top left corner
    (widget px), its scale (widget px per sheet px) and the paper's top (widget px)."""

    left: float
    top: float
    scale: float
    paper_top: float


def marker_place(canvas: CanvasView) -> MarkerPlace:
    sheet = canvas.sheet_rect()
    return MarkerPlace(sheet.left(), sheet.top(), canvas.scale(), canvas.paper_rect().top())


#: A box on the canvas: left, top, right, bottom (widget px).
Box = tuple[float, float, float, float]


@dataclass(frozen=True)
class LabelRoom:
    """Where hold labels may go: within ``width`` × ``height`` (the canvas, widget px) and
    outside the ``avoid`` boxes (its legend lines), so that a label is never cut at an edge
    nor printed over the legend."""

    width: float
    height: float
    avoid: tuple[Box, ...] = ()


def hold_markers(canvas: CanvasView) -> list[HoldMarker]:
    """The markers of the document's holds (`shown_holds`), at the poses they rest at.

    O(holds) for holds at distinct places (`stack_markers`), O(holds · log inserted) for
    finding the inserted ones.
    """
    doc = canvas.doc
    if doc.original is None or not canvas.draws_path:
        return []
    table = doc.hold_table()
    return place_markers(
        table, doc.original, marker_place(canvas), doc.timing.inserted, doc._tolerance()
    )


def place_markers(
    table, original: Trajectory, place: MarkerPlace, inserted, tolerance: float
) -> list[HoldMarker]:
    """`hold_markers` of a `document.HoldTable` on ``original`` with the sheet at ``place``
    and the timing edits' ``inserted`` holds (needs no widget: runs off the GUI thread too)."""
    holds = table.holds
    if not holds:
        return []
    poses = original.at(np.array([h.source for h in holds]))
    ax = place.left + poses[:, 0] * place.scale
    ay = place.top + poses[:, 1] * place.scale
    above = ay - MARKER_OFFSET > place.paper_top + MARKER_SIZE
    xs = ax.tolist()
    placed = stack_markers(xs, np.where(above, ay - MARKER_OFFSET, ay + MARKER_OFFSET).tolist())
    anchors = [QPointF(x, y) for x, y in zip(xs, ay.tolist(), strict=True)]
    # (only an inserted hold is one of the inserts: a hold at the same pose is its own)
    found = inserted_at(inserted, [h.source for h in holds], tolerance)
    found = [i if h.inserted else None for h, i in zip(holds, found, strict=True)]
    return [
        HoldMarker(hold, anchor, QPointF(x, y), frames, i)
        for hold, anchor, x, y, frames, i in zip(
            holds, anchors, xs, placed, table.frames, found, strict=True
        )
    ]


def stack_markers(xs: list[float], ys: list[float]) -> list[float]:
    """Where markers preferred at (``xs``, ``ys``) (widget px) go, in order: a marker that
    would overlap one placed before it (closer than two marker sizes in both x and y) moves
    up by 2.5 marker sizes until it does not (at most once per marker placed before it, and at
    most `MAX_STACK` times: where more crowd together than that, a pile of them could not be
    read anyway), so markers of poses at one place stack upwards. Returns their y (widget px).

    The placed markers are kept in a grid of two marker sizes, so a test looks at the 3 × 3
    cells around a place; a marker preferred where an earlier one was starts above where
    that one went (every place between is taken). Linear in the markers unless many stack
    at places near but not equal to each other.
    """
    cell = 2 * MARKER_SIZE
    step = 2.5 * MARKER_SIZE
    grid: dict[tuple[int, int], list[tuple[float, float]]] = {}
    last: dict[tuple[float, float], tuple[float, int]] = {}  # preferred place → (y, moves)

    def overlaps(x: float, y: float) -> bool:
        cx, cy = math.floor(x / cell), math.floor(y / cell)
        get = grid.get
        for gx in (cx - 1, cx, cx + 1):
            for gy in (cy - 1, cy, cy + 1):
                near = get((gx, gy))
                if near:
                    for px, py in near:
                        if -cell < px - x < cell and -cell < py - y < cell:
                            return True
        return False

    out = []
    for placed_before, (x, y0) in enumerate(zip(xs, ys, strict=True)):
        y, moves = y0, 0
        known = last.get((x, y0))
        if known is not None:  # every place from here to where that one went is taken
            y, moves = (known[0] - step, known[1] + 1) if known[1] < MAX_STACK else known
        most = min(placed_before, MAX_STACK)
        while moves < most and overlaps(x, y):
            y -= step
            moves += 1
        last[(x, y0)] = (y, moves)
        grid.setdefault((math.floor(x / cell), math.floor(y / cell)), []).append((x, y))
        out.append(y)
    return out


#: What each kind of hold marker is, as the canvas's legend names it.
SOLID_LEGEND = "hold (×frames)"
HOLLOW_LEGEND = "extreme, no rest"
INSERTED_LEGEND = "inserted hold"


def marker_explanation(doc, marker: HoldMarker) -> str:
    """What ``marker`` is, a line break, and what dragging it does: its tooltip (the status
    bar shows it on one line)."""
    frames = marker.frames
    seconds = frames / doc.chart_fps
    track = doc.track
    # (a locked track's diamonds are only selected: the hint offered a drag that did nothing)
    locked = f"{track.name} is locked: unlock it to change its timing." if track.locked else ""
    if marker.inserted is not None:
        return (
            f"Inserted hold (purple): the pose shows for ×{frames} frames ({seconds:.2f} s).\n"
            + (locked or "Drag up or down for more or fewer frames; right-click removes it.")
        )
    if not rests(frames):  # (drawn hollow: a pose on one frame rests no more than any)
        return "Hollow diamond: an extreme pose the result passes without resting.\n" + (
            locked or "Drag it up (a weight above 1) to give it a hold."
        )
    weight = doc.hold_weight(marker.hold.source)
    return f"Solid diamond: a hold, the pose shows for ×{frames} frames ({seconds:.2f} s).\n" + (
        locked or f"Drag up or down to change its weight (now {weight:.1f}; 0 removes the hold)."
    )


#: The marker legend drawn once per kinds shown, font and pixel ratio (`draw_marker_legend`).
_legend_stamps: dict[tuple, tuple[QPixmap, float]] = {}


def draw_marker_legend(painter: QPainter, markers: list[HoldMarker], at: QPointF) -> None:
    """A line naming the kinds of diamond shown, from ``at`` (the text's baseline, widget px).

    Drawn once per kinds shown, font and pixel ratio and copied after: every paint of the
    canvas (each frame of a playback) shows it."""
    inserted = any(m.inserted is not None for m in markers)
    ratio = painter.device().devicePixelRatioF()
    key = (inserted, painter.font().key(), ratio)
    known = _legend_stamps.get(key)
    if known is None:
        metrics = QFontMetricsF(painter.font())
        # (its steps in whole px, as the line is drawn)
        above, height, width = _legend_size(metrics, painter.fontMetrics(), inserted)
        stamp = QPixmap(math.ceil(width * ratio), math.ceil(height * ratio))
        stamp.setDevicePixelRatio(ratio)
        stamp.fill(Qt.GlobalColor.transparent)
        on = QPainter(stamp)
        on.setRenderHints(painter.renderHints())
        on.setFont(painter.font())
        _draw_legend_line(on, inserted, QPointF(0, above))
        on.end()
        if len(_legend_stamps) > 16:
            _legend_stamps.clear()
        known = _legend_stamps[key] = (stamp, above)
    painter.drawPixmap(QPointF(at.x(), at.y() - known[1]), known[0])


def marker_legend_box(font: QFont, inserted: bool, at: QPointF) -> Box:
    """The box `draw_marker_legend` draws in with ``font`` from ``at`` (widget px), naming
    inserted holds too with ``inserted``."""
    above, height, width = _legend_size(QFontMetricsF(font), QFontMetrics(font), inserted)
    return (at.x(), at.y() - above, at.x() + width, at.y() - above + height)


def _legend_size(
    metrics: QFontMetricsF, steps: QFontMetrics, inserted: bool
) -> tuple[float, float, float]:
    """The markers' legend line's height above its baseline, whole height and width (px)."""
    above = max(metrics.ascent(), MARKER_SIZE + 6) + 2
    height = above + max(metrics.descent(), 4.0) + 2
    width = sum(_legend_step(steps, text) for _, _, text in _legend_entries(inserted))
    return above, height, width


def _legend_entries(inserted: bool) -> list[tuple[QColor, bool, str]]:
    """The legend's diamonds: (colour, solid, what it names), the inserted kind when shown."""
    entries = [(HOLD_COLOUR, True, SOLID_LEGEND), (HOLD_COLOUR, False, HOLLOW_LEGEND)]
    if inserted:
        entries.append((INSERTED_COLOUR, True, INSERTED_LEGEND))
    return entries


def _legend_step(metrics: QFontMetrics, text: str) -> float:
    """How far (px) a legend entry naming ``text`` reaches, with the gap after it."""
    return 2 * MARKER_SIZE + 4 + metrics.horizontalAdvance(text) + 16


def _draw_legend_line(painter: QPainter, inserted: bool, at: QPointF) -> None:
    metrics = painter.fontMetrics()
    x, y = at.x(), at.y()
    for colour, solid, text in _legend_entries(inserted):
        centre = QPointF(x + MARKER_SIZE, y - 4)
        painter.setPen(QPen(colour, 2))
        painter.setBrush(colour if solid else WHITE)
        painter.drawPolygon(_diamond(centre, MARKER_SIZE - 1.5))
        painter.setPen(qcolor(theme.MUTED))
        painter.drawText(QPointF(x + 2 * MARKER_SIZE + 4, y), text)
        x += _legend_step(metrics, text)
    painter.setBrush(Qt.BrushStyle.NoBrush)


def marker_at(markers: list[HoldMarker], pos: QPointF) -> HoldMarker | None:
    """The marker under ``pos`` (widget px), if any."""
    best, best_d = None, HANDLE_RADIUS
    for m in markers:
        d = float(np.hypot(m.at.x() - pos.x(), m.at.y() - pos.y()))
        if d <= best_d:
            best, best_d = m, d
    return best


def frame_handles(canvas: CanvasView) -> tuple[FloatArray, FloatArray]:
    """Output times of the result's chart frames and their poses (N × 2, widget px)."""
    doc = canvas.doc
    frames = doc.chart_times()
    if doc.result is None or doc.original is None or not len(frames):
        return np.zeros(0), np.zeros((0, 2))
    warp = doc.result.warp(frames)
    if warp is None:
        return np.zeros(0), np.zeros((0, 2))
    poses = doc.original.at(warp)[:, :2]
    r, s = canvas.sheet_rect(), canvas.scale()
    return frames, np.c_[r.left() + poses[:, 0] * s, r.top() + poses[:, 1] * s]


def handle_at(canvas: CanvasView, pos: QPointF) -> float | None:
    """Output time of the frame handle under ``pos``; in a hold, the one nearest the playhead."""
    times, xy = frame_handles(canvas)
    if not len(times):
        return None
    d = np.hypot(xy[:, 0] - pos.x(), xy[:, 1] - pos.y())
    near = np.flatnonzero(d <= HANDLE_RADIUS)
    if not near.size:
        return None
    pinned = [i for i in near if any(abs(times[i] - t) < 1e-6 for t, _ in canvas.doc.timing.pins)]
    pool = np.asarray(pinned) if pinned else near
    return float(times[pool[np.argmin(np.abs(times[pool] - canvas.doc.local_time()))]])


def project_on_path(
    original: Trajectory,
    point: FloatArray,
    lo: float,
    hi: float,
    near: float | None = None,
    slack: float = 0.0,
) -> float:
    """The original time (s, within [lo, hi]) of the path's point nearest ``point`` (sheet px).

    Exact on the drawn polyline: every segment between samples in the window is tried. With
    ``near`` (s), of the stretches of path passing within ``slack`` px of the nearest distance
    the one closest in time to ``near`` wins (its nearest point), so a drag follows the
    stretch of path it is on where the path crosses or doubles back on itself.
    """
    t = original.t
    inside = t[(t > lo) & (t < hi)]
    ts = np.concatenate([[lo], inside, [hi]])
    pts = original.at(ts)[:, :2]
    if len(ts) < 2 or hi <= lo:
        return float(lo)
    a, b = pts[:-1], pts[1:]
    ab = b - a
    denom = np.maximum((ab * ab).sum(1), 1e-300)
    u = np.clip(((point - a) * ab).sum(1) / denom, 0.0, 1.0)
    d = np.linalg.norm(a + u[:, None] * ab - point, axis=1)
    times = ts[:-1] + u * (ts[1:] - ts[:-1])
    if near is None:
        return float(times[int(np.argmin(d))])
    # one candidate per stretch of path passing the pointer: the local minima of distance
    padded = np.r_[np.inf, d, np.inf]
    minima = np.flatnonzero((d <= padded[:-2]) & (d <= padded[2:]) & (d <= d.min() + slack))
    return float(times[minima[np.argmin(np.abs(times[minima] - near))]])


def _diamond(c: QPointF, r: float) -> QPolygonF:
    return QPolygonF(
        [QPointF(c.x(), c.y() - r), QPointF(c.x() + r, c.y()), QPointF(c.x(), c.y() + r),
         QPointF(c.x() - r, c.y())]
    )  # fmt: skip


def draw_hold_markers(
    painter: QPainter, canvas: CanvasView, markers: list[HoldMarker], selected: float | None
) -> None:
    """Diamonds above the held poses with their length in frames and weight.

    Each diamond is a stamp drawn once per look (`diamond_image`): hundreds of holds are
    redrawn on every change, and stroking as many antialiased polygons costs ten times as
    much. The selected one is drawn over the others, larger.
    """
    doc = canvas.doc
    paint_markers(
        painter,
        markers,
        selected,
        doc._tolerance(),
        marker_font(canvas.font()),
        diamond_image,
        label_image,
        canvas.label_room(),
    )


def marker_font(base: QFont) -> QFont:
    """The font of the markers' labels: the canvas's, smaller and bold."""
    font = QFont(base)
    font.setPointSizeF(max(font.pointSizeF() * 0.85, 7.0))
    font.setBold(True)
    return font


def paint_markers(
    painter: QPainter,
    markers: list[HoldMarker],
    selected: float | None,
    tolerance: float,
    font: QFont,
    stamp,
    label_of,
    room: LabelRoom,
) -> None:
    """`draw_hold_markers` with what it reads given (each hold's weight is its own,
    `core.timing.Hold.weight`): ``stamp(fill, outline, radius, pen, ratio)`` and
    ``label_of(text, colour, font, ratio)`` the images drawn (pixmaps on the GUI thread,
    images off it). A label goes right of its diamond, else left of it, and only where it
    fits in ``room``: never cut at the canvas's edges nor over its legend; a diamond off the
    canvas has no label."""
    painter.setFont(font)
    metrics = QFontMetricsF(font)
    ratio = painter.device().devicePixelRatioF()
    # the selected marker (drawn last, over the others, larger): one of them, where several
    # rest at the selected pose (two holds inserted there: the other is drawn as it is)
    chosen: HoldMarker | None = None
    if selected is not None:
        for m in markers:
            if abs(m.hold.source - selected) <= tolerance:
                chosen = m
    # (hundreds of markers are drawn on every change: each look's stamp is found once)
    looks: dict[tuple[bool, bool], tuple[QPixmap | QImage, float]] = {}
    for m in markers:
        if m is chosen:
            continue
        key = (m.inserted is not None, rests(m.frames))
        look = looks.get(key)
        if look is None:
            colour = INSERTED_COLOUR if key[0] else HOLD_COLOUR
            solid = key[0] or key[1]
            look = _centred(
                stamp(colour if solid else WHITE, WHITE if solid else colour, MARKER_SIZE, 2, ratio)
            )
            looks[key] = look
        image, half = look
        draw_at(painter, image, m.at.x() - half, m.at.y() - half)
    if chosen is not None:
        colour = INSERTED_COLOUR if chosen.inserted is not None else HOLD_COLOUR
        solid = rests(chosen.frames) or chosen.inserted is not None
        image = stamp(
            colour if solid else WHITE, INK_COLOUR if solid else colour, MARKER_SIZE + 2, 2, ratio
        )
        draw_centred(painter, image, chosen.at)
    placed, legend = _Placed(), _Placed()
    for box in room.avoid:
        placed.add(*box)
        legend.add(*box)
    r = MARKER_SIZE + 1
    for m in markers:  # (no label over another hold's diamond: its own sits beside it)
        x, y = m.at.x(), m.at.y()
        placed.add(x - r, y - r, x + r, y + r)
    # the selected hold's label first, then the longest: where two would meet, those show
    # (an inserted ×12 beside a ×15 printed "×12×15" over the other's diamond)
    order = sorted(markers, key=lambda m: (m is not chosen, -m.frames))
    height = metrics.height()
    widths: dict[str, float] = {}
    for m in order:
        # (a hold weighted keeps its label, "×0  w0.0" too: else it looked like any extreme;
        # an extreme on one frame rests no more than any pose, and is hollow: no "×1")
        if not rests(m.frames) and m.inserted is None and m is not chosen and m.hold.weight == 1.0:
            continue
        colour = INSERTED_COLOUR if m.inserted is not None else HOLD_COLOUR
        label = f"×{m.frames}"
        if m.inserted is None and m.hold.weight != 1.0:
            label += f"  w{m.hold.weight:.1f}"
        width = widths.get(label)
        if width is None:
            width = widths[label] = metrics.horizontalAdvance(label) + 3  # (text and halo)
        x = m.at.x()
        if not (0.0 <= x <= room.width and 0.0 <= m.at.y() <= room.height):
            continue  # (its diamond is off the canvas: a label alone would name nothing)
        # beside its diamond, moved down (up) onto the canvas by its top (bottom) edge: a
        # diamond just under the top edge showed whole with its label gone
        top = min(max(m.at.y() - 10, 0.0), room.height - height)
        after, before = x + MARKER_SIZE + 2, x - MARKER_SIZE - 2 - width
        inside = top >= 0.0
        sides = [s for s in (after, before) if inside and s >= 0.0 and s + width <= room.width]
        # after it, else before it
        left = next((s for s in sides if placed.free(s, top, s + width, top + height)), None)
        if left is None:
            if m is not chosen:
                continue
            # (the selected one's label shows, wherever it lands: on the canvas and off the
            # legend if it can)
            clear = [s for s in sides if legend.free(s, top, s + width, top + height)]
            fallback = min(max(after, 0.0), max(room.width - width, 0.0))
            left = clear[0] if clear else sides[0] if sides else fallback
        placed.add(left, top, left + width, top + height)
        draw_at(painter, label_of(label, colour, font, ratio), left, top)
    painter.setBrush(Qt.BrushStyle.NoBrush)


class _Placed:
    """Boxes placed so far (left, top, right, bottom, px), in a grid of `_CELL` px cells:
    whether a new one would overlap any costs a look at the few in its cells (hundreds of
    holds are labelled on every change)."""

    _CELL = 48.0

    def __init__(self) -> None:
        self.cells: dict[tuple[int, int], list[tuple[float, float, float, float]]] = {}

    def _keys(self, left: float, top: float, right: float, bottom: float) -> list[tuple[int, int]]:
        c = self._CELL
        i0, i1, j0, j1 = int(left // c), int(right // c), int(top // c), int(bottom // c)
        if i0 == i1 and j0 == j1:  # (most boxes are smaller than a cell)
            return [(i0, j0)]
        return [(i, j) for i in range(i0, i1 + 1) for j in range(j0, j1 + 1)]

    def free(self, left: float, top: float, right: float, bottom: float) -> bool:
        """Whether the box overlaps none placed (an area in common; touching edges do not)."""
        for key in self._keys(left, top, right, bottom):
            for a, b, c, d in self.cells.get(key, ()):
                if a < right and left < c and b < bottom and top < d:
                    return False
        return True

    def add(self, left: float, top: float, right: float, bottom: float) -> None:
        box = (left, top, right, bottom)
        for key in self._keys(left, top, right, bottom):
            self.cells.setdefault(key, []).append(box)


#: `marker_stamps` made so far, by pixel ratio (read off the GUI thread, never changed there).
_stamp_images: dict[float, dict[tuple, QImage]] = {}


def marker_stamps(ratio: float) -> dict[tuple, QImage]:
    """Every diamond `paint_markers` draws at pixel ratio ``ratio``, as images (made on the GUI
    thread, drawn off it), by the arguments of `diamond_image`."""
    known = _stamp_images.get(ratio)
    if known is not None:
        return known
    out: dict[tuple, QImage] = {}
    for colour in (HOLD_COLOUR, INSERTED_COLOUR):
        for fill, outline, radius in (
            (colour, WHITE, MARKER_SIZE),
            (WHITE, colour, MARKER_SIZE),
            (colour, INK_COLOUR, MARKER_SIZE + 2),
            (WHITE, colour, MARKER_SIZE + 2),
        ):
            key = (fill.rgba(), outline.rgba(), radius, 2, ratio)
            out[key] = diamond_image(fill, outline, radius, 2, ratio).toImage()
    _stamp_images[ratio] = out  # whole before any job reads it
    return out


def render_marker_layers(
    width: int,
    height: int,
    ratio: float,
    ticks: tuple[LineSegments, QPen, bool] | None,
    markers: list[HoldMarker],
    selected: float | None,
    tolerance: float,
    font: QFont,
    stamps: dict[tuple, QImage],
    avoid: tuple[Box, ...] = (),
    label_of=None,
) -> tuple[QImage, QImage]:
    """The result's ticks (with their pen, antialiased or not) and the markers' leaders drawn
    on one transparent image of ``width`` × ``height`` widget px, the markers on another
    (their labels outside the ``avoid`` boxes, `LabelRoom`):
    what the canvas draws of a result under and over its sprites. Made off the GUI thread
    (images only, no pixmap: ``label_of`` None) with a result that lands from there: at
    100,000 samples drawing 4,600 markers took 35 ms of the GUI thread; on the GUI thread
    (``label_of``: `label_image`) for the frames of a playback."""

    def stamp(fill, outline, radius, pen, r):
        return stamps[(fill.rgba(), outline.rgba(), radius, pen, r)]

    layers = []
    for _ in range(2):
        image = QImage(
            max(1, round(width * ratio)),
            max(1, round(height * ratio)),
            QImage.Format.Format_ARGB32_Premultiplied,
        )
        image.setDevicePixelRatio(ratio)
        image.fill(0)
        layers.append(image)
    painter = QPainter(layers[0])
    painter.setRenderHint(QPainter.RenderHint.Antialiasing)
    if ticks is not None:
        segments, pen, smooth = ticks
        painter.setRenderHint(QPainter.RenderHint.Antialiasing, smooth)
        painter.setPen(pen)
        segments.draw(painter)
        painter.setRenderHint(QPainter.RenderHint.Antialiasing)
    draw_hold_leaders(painter, markers)
    painter.end()
    painter = QPainter(layers[1])
    painter.setRenderHint(QPainter.RenderHint.Antialiasing)
    labels = _worker_label if label_of is None else label_of
    room = LabelRoom(width, height, avoid)
    paint_markers(painter, markers, selected, tolerance, font, stamp, labels, room)
    painter.end()
    return layers[0], layers[1]


#: Labels drawn off the GUI thread (by the one thread that runs a change's method), as images.
_worker_labels: dict[tuple, QImage] = {}


def _worker_label(text: str, colour: QColor, font: QFont, ratio: float) -> QImage:
    key = (text, colour.rgba(), font.key(), ratio)
    image = _worker_labels.get(key)
    if image is None:
        if len(_worker_labels) > 512:
            _worker_labels.clear()
        image = QImage(
            round(92 * ratio), round(20 * ratio), QImage.Format.Format_ARGB32_Premultiplied
        )
        image.setDevicePixelRatio(ratio)
        image.fill(0)
        _paint_label(image, text, colour, font)
        _worker_labels[key] = image
    return image


def _paint_label(device, text: str, colour: QColor, font: QFont) -> None:
    """A hold's label, in ``colour`` with a white halo that keeps it readable on ink."""
    p = QPainter(device)
    p.setRenderHint(QPainter.RenderHint.Antialiasing)
    p.setFont(font)
    box = QRectF(1, 1, 90, 18)
    p.setPen(WHITE)
    for dx, dy in ((-1, 0), (1, 0), (0, -1), (0, 1)):
        p.drawText(box.translated(dx, dy), Qt.AlignmentFlag.AlignVCenter, text)
    p.setPen(colour)
    p.drawText(box, Qt.AlignmentFlag.AlignVCenter, text)
    p.end()


def draw_at(painter: QPainter, image, x: float, y: float) -> None:
    """Draw a pixmap or an image with its top left corner at (x, y) px."""
    if isinstance(image, QImage):
        painter.drawImage(QPointF(x, y), image)
    else:
        painter.drawPixmap(QPointF(x, y), image)


#: Diamonds drawn so far, by look and pixel ratio.
_diamond_images: dict[tuple, QPixmap] = {}


def diamond_image(
    fill: QColor, outline: QColor, radius: float, pen: float, ratio: float
) -> QPixmap:
    """A diamond of half-width ``radius`` (px) filled with ``fill`` and outlined ``pen`` px
    wide, on a transparent square of `stamp_size` px; drawn once, then reused."""
    key = (fill.rgba(), outline.rgba(), radius, pen, ratio)
    image = _diamond_images.get(key)
    if image is None:
        side = stamp_size(radius, pen)
        image = QPixmap(round(side * ratio), round(side * ratio))
        image.setDevicePixelRatio(ratio)
        image.fill(Qt.GlobalColor.transparent)
        p = QPainter(image)
        p.setRenderHint(QPainter.RenderHint.Antialiasing)
        p.setPen(QPen(outline, pen))
        p.setBrush(fill)
        p.drawPolygon(_diamond(QPointF(side / 2, side / 2), radius))
        p.end()
        _diamond_images[key] = image
    return image


def stamp_size(radius: float, pen: float) -> int:
    """The side (px) of a stamp holding a shape of half-width ``radius`` outlined ``pen`` px
    wide."""
    return 2 * int(np.ceil(radius + pen)) + 2


def draw_centred(painter: QPainter, image: QPixmap | QImage, at: QPointF) -> None:
    """Draw ``image`` (a stamp) centred on ``at`` (px)."""
    image, half = _centred(image)
    draw_at(painter, image, at.x() - half, at.y() - half)


def _centred(image: QPixmap | QImage) -> tuple[QPixmap | QImage, float]:
    """A stamp and half its width (px): how far left and up of a centre it is drawn."""
    return image, image.width() / image.devicePixelRatio() / 2


#: Hold labels drawn so far, by text, colour, font and pixel ratio (a drag repaints them often).
_label_images: dict[tuple, QPixmap] = {}


def label_image(text: str, colour: QColor, font: QFont, ratio: float) -> QPixmap:
    """A hold's label, in ``colour`` with a white halo that keeps it readable on ink; drawn
    once (five text draws each) and then reused."""
    key = (text, colour.rgba(), font.key(), ratio)
    image = _label_images.get(key)
    if image is None:
        if len(_label_images) > 512:
            _label_images.clear()
        image = QPixmap(round(92 * ratio), round(20 * ratio))
        image.setDevicePixelRatio(ratio)
        image.fill(Qt.GlobalColor.transparent)
        _paint_label(image, text, colour, font)
        _label_images[key] = image
    return image


def draw_hold_leaders(painter: QPainter, markers: list[HoldMarker]) -> None:
    """Dashed leaders from each held pose to its marker (drawn under the sprites), one
    painter call per colour."""
    for inserted, colour in ((False, HOLD_COLOUR), (True, INSERTED_COLOUR)):
        ends = [
            (m.anchor.x(), m.anchor.y(), m.at.x(), m.at.y())
            for m in markers
            if (m.inserted is not None) == inserted
        ]
        if ends:
            painter.setPen(QPen(colour, 1.5, Qt.PenStyle.DashLine))
            LineSegments(np.asarray(ends, dtype=np.float64)).draw(painter)


def draw_frame_handles(painter: QPainter, canvas: CanvasView, retime_mode: bool) -> None:
    """Pinned frames as green squares; in Retime mode every frame as a small round handle."""
    doc = canvas.doc
    if not retime_mode and not doc.timing.pins:
        return
    times, xy = frame_handles(canvas)
    if not len(times):
        return
    if retime_mode:
        painter.setPen(QPen(HANDLE_COLOUR, 1.5))
        painter.setBrush(WHITE)
        for x, y in xy:
            painter.drawEllipse(QPointF(x, y), 3.5, 3.5)
    painter.setPen(QPen(WHITE, 1.5))
    painter.setBrush(PIN_COLOUR)
    for out_t, _source in doc.timing.pins:
        i = int(np.argmin(np.abs(times - out_t)))
        painter.drawRect(QRectF(xy[i, 0] - 5, xy[i, 1] - 5, 10, 10))
    painter.setBrush(Qt.BrushStyle.NoBrush)


def onion_frames(canvas: CanvasView) -> list[tuple[str, float, float, int]]:
    """The onion skin's ghosts: (which, output time, opacity, frames held) per ghost.

    Every ``onion_every``-th chart frame, ``onion_count`` before and after the playhead, of the
    original and of the result, fading with distance. Result frames inside one hold are one
    ghost with the hold's length in frames (the original never holds: 1).
    """
    doc = canvas.doc
    frames = doc.chart_times()
    if not len(frames) or doc.result is None:
        return []
    every, count = max(1, canvas.onion_every), max(0, canvas.onion_count)
    now = doc.local_frame()
    out: list[tuple[str, float, float, int]] = []
    seen_holds: set[int] = set()
    starts = [h.start for h in doc.holds]
    for j in range(1, count + 1):
        opacity = 0.45 * (1.0 - (j - 1) / count)
        for k in (now - j * every, now + j * every):
            if not 0 <= k < len(frames):
                continue
            t = float(frames[k])
            out.append(("original", t, opacity, 1))
            hold = _hold_at(doc.holds, starts, t)
            if hold is None:
                out.append(("result", t, opacity, 1))
            elif hold not in seen_holds:
                seen_holds.add(hold)
                out.append(("result", t, opacity, max(1, doc.hold_frames(doc.holds[hold]))))
    return out


def _hold_at(holds, starts: list[float], t: float) -> int | None:
    """The index of the first of ``holds`` (in time order, ``starts`` their output starts)
    whose run takes in output time ``t`` (s, within 1 ns), or None: a binary search."""
    i = bisect.bisect_right(starts, t + 1e-9)
    # holds do not overlap, but one resting no time may share its time with its neighbour
    first = i
    while first > 0 and holds[first - 1].end + 1e-9 >= t:
        first -= 1
    for k in range(first, i):
        if holds[k].start - 1e-9 <= t <= holds[k].end + 1e-9:
            return k
    return None


def draw_onion_skin(painter: QPainter, canvas: CanvasView, colours: dict[str, QColor]) -> None:
    """Ghost sprites of the frames `onion_frames` names, the result's turned and squashed as
    their frames are; a held ghost is labelled "×N"."""
    doc = canvas.doc
    track = doc.track
    sprite = canvas.sprite_of(track)
    size = canvas.sprite_size(track) * 0.8
    for which, t, opacity, held in onion_frames(canvas):
        matrix = None
        if which == "original":
            if not canvas.show_original_sprite:
                continue
            pose = doc.original.at(t)[0]
        else:
            pose = doc.result.at(t)[0]
            matrix = canvas.sprite_matrix(track, t)
        centre = canvas.to_widget(pose[0], pose[1])
        painter.setOpacity(opacity)
        painter.setPen(QPen(colours[which], 2.0))
        painter.drawEllipse(centre, size * 0.5, size * 0.5)
        sprite.draw(painter, centre, size, 0.0, matrix, track.look.anchor)
        if held > 1:
            painter.setOpacity(min(1.0, opacity + 0.4))
            painter.setPen(colours[which])
            painter.drawText(QPointF(centre.x() + size * 0.5, centre.y() + size * 0.5), f"×{held}")
    painter.setOpacity(1.0)
