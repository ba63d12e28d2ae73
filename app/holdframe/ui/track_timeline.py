"""The scene timeline: one bar per track from where it starts to where it ends, a tick per chart
frame, the holds of each track's result, and the playhead.

Drag a bar sideways to move its track on the scene timeline (its start offset; one drag is one
undo step), click a bar to make its track current, click or drag on the ruler to scrub. The
axis stays put while a bar is dragged, so the bar follows the hand.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
from PySide6.QtCore import QPointF, QRectF, QSize, Qt
from PySide6.QtGui import QColor, QMouseEvent, QPainter, QPaintEvent, QPen, QPixmap
from PySide6.QtWidgets import QSizePolicy, QWidget

from holdframe.core.trajectory import FloatArray
from holdframe.ui import theme
from holdframe.ui.document import Document
from holdframe.ui.lines import LineSegments
from holdframe.ui.theme import qcolor

#: Height of the ruler (frame ticks and seconds) and of one track's row, px …
RULER = 18
ROW = 16
#: … rows narrowing to this when there are more tracks than fit (every bar stays in view).
MIN_ROW = 6
#: Rows the timeline keeps room for however the window squeezes it.
MIN_ROWS = 3
#: Margin left and right of the time axis, px.
MARGIN = 8
#: Room a ruler label ("120 s") is given, px, and the steps (s) the labels may come at.
LABEL_PX = 40
LABEL_STEPS = (1, 2, 5, 10, 15, 30, 60, 120, 300, 600, 1800, 3600)


class TrackTimeline(QWidget):
    """Every track's extent on the scene timeline, draggable to stagger or overlap them."""

    def __init__(self, doc: Document, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.doc = doc
        self._drag: tuple[str, float, float] | None = None  # (track id, press x, offset then)
        self._frozen: tuple[float, float] | None = None  # the axis while a bar is dragged
        self._scrubbing = False
        #: everything drawn but the playhead, with what it shows (`_still_layer`)
        self._still: tuple | None = None
        #: the current track's hold stretches, with the result and geometry they are for
        self._holds: tuple | None = None
        #: how often it was drawn (tests: not on every frame of a playback)
        self.still_draws = 0
        self.setSizePolicy(QSizePolicy.Policy.Expanding, QSizePolicy.Policy.Preferred)
        self.setMouseTracking(True)
        for signal in (doc.sceneChanged, doc.resultChanged, doc.timingChanged):
            signal.connect(self.update)
        doc.trackResultChanged.connect(lambda _id: self.update())
        doc.playheadChanged.connect(lambda _t: self.update())

    def sizeHint(self) -> QSize:
        # constant: a track added must not resize the canvas under the hand
        return QSize(400, RULER + ROW * 5 + 4)

    def minimumSizeHint(self) -> QSize:
        return QSize(120, RULER + ROW * MIN_ROWS + 4)

    def row_height(self) -> float:
        """Each track's row, px: `ROW`, or less when the tracks would not all fit."""
        count = max(len(self.doc.tracks), 1)
        return min(ROW, max(MIN_ROW, (self.height() - RULER - 4) / count))

    # -- geometry ----------------------------------------------------------------------------
    def axis(self) -> tuple[float, float]:
        """The seconds shown, start and end (the scene's, frozen during a drag)."""
        if self._frozen is not None:
            return self._frozen
        start, end = self.doc.timeline_range()
        return (start, end if end > start else start + 1.0)

    def x_of(self, seconds: float) -> float:
        start, end = self.axis()
        return MARGIN + (seconds - start) / (end - start) * max(self.width() - 2 * MARGIN, 1)

    def xs_of(self, seconds: FloatArray) -> FloatArray:
        """`x_of` of many times (s) at once, widget px."""
        start, end = self.axis()
        width = max(self.width() - 2 * MARGIN, 1)
        return MARGIN + (np.asarray(seconds, dtype=np.float64) - start) / (end - start) * width

    def label_step(self) -> int:
        """Seconds between the ruler's labels: every second, or fewer when they would touch
        (a label is given `LABEL_PX`)."""
        start, end = self.axis()
        px_per_second = max(self.width() - 2 * MARGIN, 1) / (end - start)
        # (room for the longest label: "1000000 s" is wider than LABEL_PX)
        longest = f"{math.ceil(max(abs(start), abs(end)))} s"
        room = max(LABEL_PX, self.fontMetrics().horizontalAdvance(longest) + 8)
        # past an hour, hours at 1, 2, 5 × a power of ten
        steps = itertools.chain(
            LABEL_STEPS,
            (LABEL_STEPS[-1] * m * 10**e for e in itertools.count() for m in (2, 5, 10)),
        )
        return next(s for s in steps if s * px_per_second >= room)

    def ruler_labels(self) -> list[tuple[float, str]]:
        """The ruler's second labels and where each starts (widget px): beside its tick, or
        ending at the right edge where it would run past it."""
        start, end = self.axis()
        step = self.label_step()
        metrics = self.fontMetrics()
        out = []
        for seconds in range(math.ceil(start / step) * step, math.floor(end) + 1, step):
            text = f"{seconds} s"
            room = self.width() - 2 - metrics.horizontalAdvance(text)
            out.append((min(self.x_of(seconds) + 2, room), text))
        return out

    def time_at(self, x: float) -> float:
        start, end = self.axis()
        return start + (x - MARGIN) / max(self.width() - 2 * MARGIN, 1) * (end - start)

    def rows(self) -> list:
        """Tracks by row: the top of the stack first, as in the tracks panel."""
        return list(reversed(self.doc.tracks))

    def bar_rect(self, row: int) -> QRectF:
        start, end = self.doc.track_span(self.rows()[row])
        x0, x1 = self.x_of(start), self.x_of(end)
        height = self.row_height()
        gap = min(4.0, height / 4)  # between rows
        return QRectF(x0, RULER + row * height + gap / 2, max(x1 - x0, 3.0), height - gap)

    def track_at(self, pos: QPointF) -> str | None:
        for row in range(len(self.rows())):
            if self.bar_rect(row).adjusted(-3, -1, 3, 1).contains(pos):
                return self.rows()[row].id
        return None

    # -- input -------------------------------------------------------------------------------
    def mousePressEvent(self, event: QMouseEvent) -> None:
        if event.button() != Qt.MouseButton.LeftButton:
            return super().mousePressEvent(event)
        pos = event.position()
        if pos.y() < RULER:
            self._scrubbing = True
            self.doc.set_playhead(self.time_at(pos.x()))
        else:
            track_id = self.track_at(pos)
            if track_id is not None:
                self.doc.select_track(track_id)
                track = self.doc.scene.track(track_id)
                if not track.locked:  # (a locked track is selected, not moved)
                    self.doc.seal_edits()
                    self._frozen = self.axis()
                    self._drag = (track_id, pos.x(), track.offset)
                    self.setCursor(Qt.CursorShape.ClosedHandCursor)
        event.accept()

    def mouseMoveEvent(self, event: QMouseEvent) -> None:
        pos = event.position()
        if self._scrubbing:
            self.doc.set_playhead(self.time_at(pos.x()))
        elif self._drag is not None:
            track_id, x0, offset0 = self._drag
            start, end = self.axis()
            seconds = (pos.x() - x0) / max(self.width() - 2 * MARGIN, 1) * (end - start)
            fps = self.doc.chart_fps  # offsets snap to whole chart frames
            offset = offset0 + round(seconds * fps) / fps
            self.doc.set_track_offset(track_id, offset, merge=f"offset-{track_id}")
        else:
            over = self.track_at(pos) if pos.y() >= RULER else None
            self.setCursor(Qt.CursorShape.OpenHandCursor if over else Qt.CursorShape.ArrowCursor)
            self.setToolTip(self.bar_tip(over) if over is not None else "")
        event.accept()

    def bar_tip(self, track_id: str) -> str:
        """What a track's bar is (its tooltip: the bars are too thin for names with many
        tracks): its name, where it starts and ends on the scene timeline, and what a drag
        does."""
        track = self.doc.scene.track(track_id)
        start, end = self.doc.track_span(track)
        does = "locked: it stays where it is" if track.locked else "drag it to move it in time"
        return f"{track.name}: {start:.3f} s to {end:.3f} s — {does}"

    def mouseReleaseEvent(self, event: QMouseEvent) -> None:
        if self._drag is not None:
            self.doc.seal_edits()
        self._drag, self._frozen, self._scrubbing = None, None, False
        self.setCursor(Qt.CursorShape.ArrowCursor)
        self.update()
        event.accept()

    # -- painting ----------------------------------------------------------------------------
    def paintEvent(self, event: QPaintEvent) -> None:
        painter = QPainter(self)
        painter.drawPixmap(0, 0, self._still_layer())
        colour = qcolor(theme.HOLD)
        for rect in self._hold_rects():
            painter.fillRect(rect, colour)
        # the current track's name over its hold stretches (they ran over the name)
        rows = self.rows()
        row = next((i for i, t in enumerate(rows) if t.id == self.doc.current_id), None)
        if row is not None:
            track = rows[row]
            shown = {t.id for t in self.doc.shown_tracks()}
            self._draw_name(painter, row, track, self._bar_fill(track.id, shown))
        x = self.x_of(self.doc.playhead)
        painter.setPen(QPen(qcolor(theme.INK), 1.5))
        painter.drawLine(QPointF(x, 0), QPointF(x, self.height()))

    def _geometry(self) -> tuple:
        """What places everything on the timeline: its size, pixel ratio, axis and every
        track's span."""
        doc = self.doc
        return (
            self.width(),
            self.height(),
            self.devicePixelRatioF(),
            self.axis(),
            tuple(doc.track_span(t) for t in doc.tracks),
        )

    def _still_layer(self) -> QPixmap:
        """The ruler and the bars, drawn once per what they show: a playback moves only the
        playhead (redrawing it all cost 3 ms a frame with ten tracks), and a control change
        only the current track's holds (`_hold_rects`), drawn over it."""
        doc = self.doc
        shown = {t.id for t in doc.shown_tracks()}
        bars = tuple(
            (t.id, t.name, t.locked, t.visible, t.id in shown, doc.track_colour(t.id))
            for t in doc.tracks
        )
        values = (self._geometry(), doc.chart_fps, doc.current_id, bars, self.font().key())
        known = self._still
        if known is not None and known[0] == values:
            return known[1]
        ratio = self.devicePixelRatioF()
        pixmap = QPixmap(max(1, round(self.width() * ratio)), max(1, round(self.height() * ratio)))
        pixmap.setDevicePixelRatio(ratio)
        painter = QPainter(pixmap)
        painter.setFont(self.font())  # (the one its labels are measured in)
        self._draw_still(painter)
        painter.end()
        self.still_draws += 1
        self._still = (values, pixmap)
        return pixmap

    def _hold_rects(self) -> list[QRectF]:
        """The current track's holds as darker stretches along the bottom of its bar, kept
        per result and geometry."""
        doc = self.doc
        values = (self._geometry(), doc.current_id)
        known = self._holds
        if known is not None and known[0] is doc.result and known[1] == values:
            return known[2]
        rects: list[QRectF] = []
        rows = self.rows()
        row = next((i for i, t in enumerate(rows) if t.id == doc.current_id), None)
        if row is not None:
            bottom = self.bar_rect(row).bottom()
            spans = hold_spans(doc.holds, rows[row].offset, self.xs_of)
            rects = [QRectF(x0, bottom - 3, x1 - x0, 3) for x0, x1 in spans]
        self._holds = (doc.result, values, rects)
        return rects

    def _draw_still(self, painter: QPainter) -> None:
        painter.fillRect(self.rect(), qcolor(theme.STRIP))
        start, end = self.axis()
        fps = self.doc.chart_fps
        # a tick per chart frame (every 5th taller), thinned when they would touch
        frames = math.floor((end - start) * fps + 1e-9)
        per_px = frames / max(self.width() - 2 * MARGIN, 1)
        every = 1 if per_px < 0.25 else 5 if per_px < 1.25 else 10 if per_px < 2.5 else 30
        k = np.arange(0, frames + 1, every)
        xs = self.xs_of(start + k / fps)
        tall = (k % (5 * every)) == 0
        segments = np.c_[xs, np.where(tall, 4.0, 9.0), xs, np.full(len(xs), RULER - 2.0)]
        painter.setPen(QPen(qcolor(theme.RULE), 1))
        LineSegments(segments).draw(painter)
        painter.setPen(qcolor(theme.MUTED))
        for x, text in self.ruler_labels():
            painter.drawText(QPointF(x, 10), text)
        current = self.doc.current_id
        shown = {t.id for t in self.doc.shown_tracks()}
        for row, track in enumerate(self.rows()):
            rect = self.bar_rect(row)
            # in its swatch's colour; pale when hidden (or not soloed); the current one outlined
            fill = self._bar_fill(track.id, shown)
            painter.fillRect(rect, fill)
            if track.id == current:  # ink outside, white inside: seen on any colour
                painter.setPen(QPen(qcolor(theme.INK), 1.5))
                painter.drawRect(rect.adjusted(-1.0, -1.0, 1.0, 1.0))
                painter.setPen(QPen(qcolor(theme.WHITE), 1.0))
                painter.drawRect(rect.adjusted(0.5, 0.5, -0.5, -0.5))
            if track.id != current:  # (the current one's over its holds, in `paintEvent`)
                self._draw_name(painter, row, track, fill)

    def _bar_fill(self, track_id: str, shown: set[str]) -> QColor:
        """A bar's colour: its track's, pale when the track is not ``shown``."""
        fill = qcolor(self.doc.track_colour(track_id))
        return fill if track_id in shown else pale(fill)

    def _draw_name(self, painter: QPainter, row: int, track, fill: QColor) -> None:
        """Write ``track``'s name on its bar ``row`` (filled ``fill``), if the bar is tall
        enough for it (the tracks panel beside names it)."""
        rect = self.bar_rect(row)
        if rect.height() < painter.fontMetrics().height() - 4:
            return
        painter.setPen(qcolor(bar_text_colour(fill, track.visible)))
        label = track.name + (" (locked)" if track.locked else "")
        painter.drawText(rect.adjusted(4, 0, 0, 0), Qt.AlignmentFlag.AlignVCenter, label)


def pale(colour: QColor, share: float = 0.35) -> QColor:
    """``colour`` mixed with white, ``share`` of it left: the same hue, paler (`QColor.lighter`
    scales the value and turned a strong brown into the result's orange)."""
    return QColor.fromRgbF(*(1.0 - share * (1.0 - c) for c in colour.getRgbF()[:3]))


def bar_text_colour(fill: QColor, visible: bool) -> str:
    """A bar's name in ink on a light bar, white on a dark one (hinted when hidden)."""
    dark = 0.299 * fill.redF() + 0.587 * fill.greenF() + 0.114 * fill.blueF() < 0.55
    if not visible:
        return theme.HINT
    return theme.WHITE if dark else theme.INK


def hold_spans(holds, offset: float, xs_of) -> list[tuple[float, float]]:
    """The stretches (x0, x1, widget px) the holds of a result (its own times, s) cover on a
    timeline where its track starts at ``offset`` (s), ``xs_of`` mapping times to x: each hold
    at least 1.5 px wide, holds that meet (within half a pixel) or overlap on screen
    joined into one (at minutes of
    motion a pixel holds several). Linear in the holds."""
    held = [(h.start, h.end) for h in holds if h.length > 0]
    if not held:
        return []
    times = np.asarray(held, dtype=np.float64) + offset
    x0, x1 = xs_of(times[:, 0]), xs_of(times[:, 1])
    x1 = np.maximum(x1, x0 + 1.5)
    reach = np.maximum.accumulate(x1)  # holds come in time order; a long one may cover others
    first = np.r_[True, x0[1:] > reach[:-1] + 0.5]  # within half a pixel: one
    starts = np.flatnonzero(first)
    ends = np.r_[starts[1:], len(x0)] - 1
    return [(float(x0[a]), float(reach[b])) for a, b in zip(starts, ends, strict=True)]
