"""The canvas: record a motion by dragging or by keyframes, and watch it played.

Coordinates: motions live in *sheet pixels* of a fixed sheet (`SHEET_WIDTH` × `SHEET_HEIGHT`,
y down, as on screen); the sheet is scaled uniformly to fit the widget, centred, then zoomed and
panned by the view (wheel, middle drag, View ▸ Fit), and the paper fills the whole widget
around it. Motion capture is drawn as two stick figures side by side, projected from the front
or the side.

Every shown track is drawn: the current one with its frame ticks, hold markers and both sprites
(original and result), the others with their path and their result's sprite, in their own
colour, at the playhead less their offset. A reference image (File ▸ Load Background…) lies
under everything.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np
from PySide6.QtCore import QEvent, QLineF, QPointF, QRectF, Qt, QTimer, Signal
from PySide6.QtGui import (
    QColor,
    QCursor,
    QFont,
    QFontMetrics,
    QFontMetricsF,
    QHelpEvent,
    QImage,
    QMouseEvent,
    QPainter,
    QPaintEvent,
    QPen,
    QPixmap,
    QStatusTipEvent,
    QTabletEvent,
    QTransform,
    QUndoCommand,
    QWheelEvent,
)
from PySide6.QtWidgets import QApplication, QSizePolicy, QToolTip, QWidget

from holdframe.core.errors import HoldframeError
from holdframe.core.trajectory import FloatArray, Trajectory, frame_times, from_events
from holdframe.ui import theme
from holdframe.ui.background import LatestJob
from holdframe.ui.document import Document, Motion
from holdframe.ui.lines import LineSegments, Polyline, draw_layer
from holdframe.ui.sprite import Sprite
from holdframe.ui.theme import qcolor
from holdframe.ui.timing_overlay import (
    MIN_STROKE_PX,
    PX_PER_FRAME,
    WEIGHT_PER_PX,
    HoldMarker,
    LabelRoom,
    MarkerPlace,
    draw_frame_handles,
    draw_hold_leaders,
    draw_hold_markers,
    draw_marker_legend,
    draw_onion_skin,
    handle_at,
    hold_markers,
    label_image,
    marker_at,
    marker_explanation,
    marker_font,
    marker_legend_box,
    marker_place,
    marker_stamps,
    place_markers,
    project_on_path,
    render_marker_layers,
)

SHEET_WIDTH = 960.0
SHEET_HEIGHT = 640.0
#: How close (widget px) a click must be to a keyframe to pick it up.
PICK_RADIUS = 12.0

ORIGINAL_COLOUR = qcolor(theme.ORIGINAL)
RETIMED_COLOUR = qcolor(theme.RESULT)
PATH_COLOUR = qcolor(theme.PATH)
INK_COLOUR = qcolor(theme.INK)
PAPER_COLOUR = qcolor(theme.PAPER)
#: Whether another track's sprite that neither turns nor deforms is copied as one stamp (its
#: ring, picture and name drawn once) rather than drawn afresh each frame.
STAMP_OTHERS = True
#: Opacity of the current track's path when it is hidden (or another track is soloed).
HIDDEN_OPACITY = 0.25
#: how long the view rests before it is drawn afresh (ms): a zoom or pan shows the last
#: drawing moved and scaled until then (`MotionCanvas._view_changed`)
VIEW_REST_MS = 150
#: how often the paths are stroked again while the view keeps moving (ms): a long pan shows
#: what it brings into view
VIEW_REFRESH_MS = 400
#: a canvas whose last fresh paint took longer than this (ms) is shown moved and scaled
#: while its view moves; a quicker one is drawn afresh on every step
VIEW_FRESH_MS = 10.0
#: Above this many frame ticks the result's ticks are drawn without antialiasing.
MANY_TICKS = 1200
#: A pendulum's rod and pivot.
ROD_COLOUR = qcolor(theme.ROD)
#: Zoom limits of the view (1 = the sheet fits the widget).
MIN_ZOOM, MAX_ZOOM = 0.1, 40.0
#: Room the legend's two lines take at the top of the canvas, px: View ▸ Fit leaves it.
LEGEND_ROOM = 48.0
#: Room around a sprite's ring on its pixmap, px: the ring's half width is its radius and this.
RING_MARGIN = 3.0
#: Widest a track's name is drawn beside its sprite, px (`shown_name`).
NAME_MAX_PX = 160.0
#: Another capture track's inset (`MotionCanvas.capture_insets`): this share of the sheet's
#: height, at most INSET_MAX_PX px, INSET_ASPECT times as wide, INSET_GAP px from the edges.
INSET_HEIGHT = 0.3
INSET_MAX_PX = 200.0
INSET_ASPECT = 0.75
INSET_GAP = 10.0
#: Zoom factor per wheel notch (120 units of angle delta).
ZOOM_STEP = 1.15
KEY_COLOUR = qcolor(theme.KEY)
# Qt's raster engine strokes round joins and caps of wide antialiased pens 20–40× slower than
# bevel joins and flat caps, which at these widths look the same.
PATH_PEN = (Qt.PenStyle.SolidLine, Qt.PenCapStyle.RoundCap, Qt.PenJoinStyle.BevelJoin)
TICK_PEN = (Qt.PenStyle.SolidLine, Qt.PenCapStyle.FlatCap, Qt.PenJoinStyle.BevelJoin)


class Recorder:
    """Collects one stroke's input events: timestamps (seconds), positions (px) and pressure."""

    def __init__(self) -> None:
        self.times: list[float] = []
        self.points: list[tuple[float, float]] = []
        self.pressure: list[float] = []
        self.tablet = False

    def add(self, timestamp_ms: int, pos: QPointF, pressure: float = 1.0) -> None:
        self.times.append(timestamp_ms / 1000.0)
        self.points.append((pos.x(), pos.y()))
        self.pressure.append(pressure)

    def motion(self, min_distance: float = 0.0) -> Motion | None:
        """The recorded motion, or None for a click or a slip of under ``min_distance`` px."""
        if len(set(self.times)) < 2:
            return None
        pts = np.asarray(self.points)
        if float(np.max(np.hypot(*(pts - pts[0]).T))) < min_distance:
            return None
        data = np.c_[np.asarray(self.points), np.asarray(self.pressure)]
        traj = from_events(self.times, data)
        path = Trajectory(traj.t, traj.points[:, :2])
        pressure = traj.points[:, 2] if self.tablet else None
        return Motion(path, "sketch", pressure=pressure)


def skeleton_positions(poses: FloatArray) -> FloatArray:
    """Joint positions (M × J × 3) from motion-capture pose vectors (root-relative + root)."""
    poses = np.atleast_2d(poses)
    root = poses[:, -3:]
    relative = poses[:, :-3].reshape(len(poses), -1, 3)
    return np.concatenate([root[:, None, :], relative + root[:, None, :]], axis=1)


def skeleton_box(poses: FloatArray, projection: tuple[int, int]) -> tuple[FloatArray, FloatArray]:
    """(low corner, high corner) of a capture's joints over every 4th frame, seen along
    ``projection`` (the across and up axes), across relative to the root (`skeleton_layout`)."""
    h, v = projection
    joints = skeleton_positions(poses[::4])
    flat = joints[..., [h, v]]
    flat[..., 0] -= joints[:, :1, h]
    flat = flat.reshape(-1, 2)
    return flat.min(axis=0), flat.max(axis=0)


def fit_skeleton(
    pose: FloatArray,
    projection: tuple[int, int],
    box: tuple[FloatArray, FloatArray],
    area: QRectF,
) -> FloatArray:
    """Widget positions (J × 2) of one pose's joints in ``area`` (widget px): the figure
    root-relative across, scaled so ``box`` (`skeleton_box`) fits, centred across and standing
    on the area's bottom."""
    low, high = box
    h, v = projection
    joints = skeleton_positions(pose)[0][:, [h, v]]
    joints[:, 0] -= joints[0, 0]  # root-relative across, as in the box
    span = np.maximum(high - low, 1e-9)
    s = min(area.width() / span[0], area.height() / span[1])
    left = area.left() + (area.width() - span[0] * s) / 2
    x = left + (joints[:, 0] - low[0]) * s
    y = area.bottom() - (joints[:, 1] - low[1]) * s
    return np.c_[x, y]


def path_directions(pose_at: Callable[[FloatArray], FloatArray], times: FloatArray) -> FloatArray:
    """Unit direction (N × 2) of the path through ``pose_at`` at ``times`` (seconds).

    Where the motion does not move (a hold) the look-around widens until it finds the path's
    direction; a motion that never moves points along x.
    """
    poses = pose_at(times)[:, :2]
    tangent = np.zeros_like(poses)
    for delta in (0.01, 0.05, 0.2, 1.0):
        missing = np.linalg.norm(tangent, axis=1) < 1e-9
        if not missing.any():
            break
        t = times[missing]
        tangent[missing] = pose_at(t + delta)[:, :2] - pose_at(t - delta)[:, :2]
    norm = np.linalg.norm(tangent, axis=1, keepdims=True)
    return np.where(norm > 1e-9, tangent / np.maximum(norm, 1e-12), [1.0, 0.0])


def ticks_across(
    poses: FloatArray, tangent: FloatArray, side: float, place: MarkerPlace
) -> LineSegments:
    """Frame ticks across the path at ``poses`` (N × D, sheet px), perpendicular to the unit
    directions ``tangent`` (N × 2), with the sheet at ``place``; ``side`` (±1) picks the side."""
    if len(poses) == 0:
        return LineSegments(np.zeros((0, 4)))
    normal = np.c_[-tangent[:, 1], tangent[:, 0]] * side
    s = place.scale
    centre = np.c_[place.left + poses[:, 0] * s, place.top + poses[:, 1] * s]
    return LineSegments(np.hstack([centre + normal * 2.0, centre + normal * 9.0]))


def on_original(
    traj: Trajectory, samples: Trajectory | None, times: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """The original's poses (N × 2, sheet px) and unit directions (`path_directions`) at
    ``times`` (seconds).

    Both are interpolated between the samples' own (``samples``: positions and directions at
    the original's samples, found once per motion; None for fewer than two): a change redraws
    thousands of ticks on the original path, and only their times change. They are read from
    one trajectory of both (`Trajectory.at`: one lookup, the original's own poses).
    """
    if samples is None:
        return traj.at(times)[:, :2], path_directions(traj.at, times)
    rows = samples.at(times)
    poses, tangent = rows[:, :2], rows[:, 2:]
    norm = np.linalg.norm(tangent, axis=1, keepdims=True)
    turning = norm[:, 0] < 0.1  # between samples that point apart (a cusp): look there
    if turning.any():
        tangent[turning] = path_directions(traj.at, times[turning])
        norm[turning] = 1.0
    return poses, tangent / norm


def result_ticks(
    result, original: Trajectory, samples: Trajectory | None, fps: float, place: MarkerPlace
) -> LineSegments:
    """A result's frame ticks at the chart rate ``fps``, with the sheet at ``place``: a
    retiming's at the original poses of its source times (no widget: runs off the GUI thread
    too)."""
    end = result.end
    frames = frame_times(original.start, end, fps) if end > original.start else np.zeros(0)
    warp = result.warp(frames)
    if warp is not None:
        return ticks_across(*on_original(original, samples, warp), +1.0, place)
    return ticks_across(result.at(frames), path_directions(result.at, frames), +1.0, place)


def shown_ticks(ticks: LineSegments) -> LineSegments:
    """Ticks as drawn: past `MANY_TICKS`, the frames of a hold (one tick drawn over and over,
    frame after frame) once, to half a pixel. Linear: a sort of the rows took 11 ms at
    100,000 samples, and without antialiasing a tick drawn twice paints the same pixels."""
    if ticks.count <= MANY_TICKS:
        return ticks
    rows = np.round(ticks.segments * 2) / 2
    new = np.r_[True, np.any(rows[1:] != rows[:-1], axis=1)]
    return LineSegments(rows[new])


#: The first legend line's swatches: what each colour on the canvas is.
LEGEND_SWATCHES = (("original", ORIGINAL_COLOUR), ("result", RETIMED_COLOUR))


def _legend_line(paper: QRectF, line: int) -> QPointF:
    """Where legend line ``line`` (0: the colours and ticks, 1: the markers) starts: its
    text's baseline at the paper's top left (widget px)."""
    return QPointF(paper.left() + 12, paper.top() + 20 + 20 * line)


def _swatch_step(metrics: QFontMetrics, label: str) -> float:
    """How far (px) a legend swatch naming ``label`` reaches, with the gap after it."""
    return 15 + metrics.horizontalAdvance(label) + 18


def _current_path_pen() -> QPen:
    """The current track's path on the base layer."""
    return QPen(PATH_COLOUR, 3.0, *PATH_PEN)


def _many(ticks: LineSegments) -> bool:
    """Whether ticks are so many they are drawn without antialiasing: thousands of them
    (minutes of motion) are redrawn on every change; without it they cost a third, and at
    that density they overlap anyway."""
    return ticks.count > MANY_TICKS


def _same_objects(a: tuple, b: tuple) -> bool:
    """Whether two tuples hold the very same objects, in order (compared by identity)."""
    return len(a) == len(b) and all(x is y for x, y in zip(a, b, strict=True))


#: Where another track's name goes beside its ring, in the order tried: right and above, left
#: and above, right and below, left and below (x and y signs).
NAME_CORNERS = ((1, -1), (-1, -1), (1, 1), (-1, 1))


def shown_name(name: str, metrics: QFontMetricsF) -> str:
    """A track's name as drawn beside its sprite: cut with "…" past `NAME_MAX_PX` (a long name
    ran across the canvas; the tracks list shows it whole)."""
    return metrics.elidedText(name, Qt.TextElideMode.ElideRight, NAME_MAX_PX)


def name_box(
    centre: QPointF, half: float, width: float, metrics: QFontMetricsF, corner: int
) -> QRectF:
    """The box (widget px) of a name ``width`` px wide at ``corner`` (`NAME_CORNERS`) of a ring
    of radius ``half`` around ``centre``, in the font ``metrics`` measure."""
    sx, sy = NAME_CORNERS[corner]
    x = centre.x() + half + 2 if sx > 0 else centre.x() - half - 2 - width
    baseline = centre.y() - half if sy < 0 else centre.y() + half + metrics.ascent()
    top = baseline - metrics.ascent()
    return QRectF(x, top, width, metrics.ascent() + metrics.descent())


def place_name(
    centre: QPointF,
    half: float,
    width: float,
    metrics: QFontMetricsF,
    taken: list[QRectF],
    view: QRectF,
) -> int:
    """The first corner (`NAME_CORNERS`) where a name is inside ``view`` and covers nothing
    ``taken`` (sprites, names placed before); else the first inside ``view``; else the first."""
    boxes = [name_box(centre, half, width, metrics, c) for c in range(len(NAME_CORNERS))]
    inside = [c for c, box in enumerate(boxes) if view.contains(box)]
    for c in inside:
        if not any(boxes[c].intersects(t) for t in taken):
            return c
    return inside[0] if inside else 0


class _PendingKeysCommand(QUndoCommand):
    """The keys placed that are no motion yet (a first key) set to ``keys``: undone, they are
    what they were (undo went from two keys straight to none)."""

    def __init__(self, canvas: MotionCanvas, keys: list[tuple[float, float]], text: str) -> None:
        super().__init__(text)
        self._canvas = canvas
        self._old, self._new = list(canvas.pending_keys), keys

    def redo(self) -> None:
        self._canvas._set_pending(self._new)
        self._canvas.invalidate()

    def undo(self) -> None:
        self._canvas._set_pending(self._old)
        self._canvas.invalidate()


class MotionCanvas(QWidget):
    """Draw-to-record canvas, keyframe editor and the player's stage.

    Press, drag and release records one motion from the input events' own timestamps
    (`QInputEvent.timestamp()`); a tablet pen works too and its pressure is kept. In keyframe
    mode a click adds a key, dragging moves one, Delete removes the selected one. While the
    player runs, one sprite follows the original motion and another the result.
    """

    recordingChanged = Signal(bool)
    keyframeModeChanged = Signal(bool)
    retimeModeChanged = Signal(bool)
    #: a hold marker was picked: the original time (s) of its pose
    holdSelected = Signal(float)
    #: the key picked on the canvas (index), which the Keyframe timing group shows
    keySelected = Signal(int)
    #: the point picked for Insert Hold was used (or the pick was cancelled)
    insertPickChanged = Signal(bool)
    #: keys placed that are no motion yet (`pending_keys`) came or went
    pendingKeysChanged = Signal()

    def __init__(self, doc: Document, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.doc = doc
        #: the built-in sprite, and each loaded picture by its file name (None: unreadable)
        self.builtin_sprite = Sprite()
        self._sprites: dict[str, Sprite | None] = {}
        self.show_path = True
        self.show_original_ticks = True
        self.show_retimed_ticks = True
        self.show_original_sprite = True
        self.side_view = False  # motion capture: project onto (z, y) instead of (x, y)
        self.keyframe_mode = False
        #: Retime mode: the result's frame ticks are handles that pin frames to poses
        self.retime_mode = False
        self.onion_skin = False
        self.onion_every = 2  # chart frames between ghosts
        self.onion_count = 3  # ghosts on each side of the playhead
        self.selected_hold: float | None = None  # original time of the selected hold's pose
        self.selected_pin: float | None = None  # output time of the selected pinned frame
        #: frames of a hold to insert at the next point picked on the path (None: not picking)
        self.insert_frames: int | None = None
        self._weight_drag: tuple[float, float, float] | None = None  # (source, press y, weight)
        self._frames_drag: tuple[int, float, int] | None = None  # (inserted index, y, frames)
        self._frame_drag: tuple[float, float, float] | None = None  # (frame time, lo, hi)
        self._base_fps: float | None = None
        #: whether the last press in Record mode recorded a motion (a click or slip does not)
        self.recorded = False
        self.pending_keys: list[tuple[float, float]] = []  # a first key, before there is a motion
        self.selected_key: int | None = None
        self._drag_keys: FloatArray | None = None  # keys while one is being dragged
        self._key_press: tuple[QPointF, bool] | None = None  # `_past_a_click`
        self._recorder: Recorder | None = None
        #: the stroke being recorded, drawn so far: [view, layer, points stroked on it]
        self._ink: list | None = None
        self._status_tip = ""  # the hovered marker's explanation, as last said
        self._skeleton_box: tuple[FloatArray, FloatArray] | None = None
        #: other capture tracks' `_capture_box`es: (projection, motion, box)
        self._capture_boxes: dict[str, tuple] = {}
        self.setMinimumSize(480, 320)
        self.setSizePolicy(QSizePolicy.Policy.Expanding, QSizePolicy.Policy.Expanding)
        self.setAttribute(Qt.WidgetAttribute.WA_OpaquePaintEvent)
        self.setFocusPolicy(Qt.FocusPolicy.ClickFocus)
        self.setCursor(Qt.CursorShape.CrossCursor)
        self.setMouseTracking(True)  # the cursor shows what a press on a marker or frame does
        self._base: QPixmap | None = None
        #: the base layer without its legend, and the sheet rectangle it was drawn for
        self._content: tuple[QPixmap, QRectF] | None = None
        #: while the view moves (`_view_changed`): the last drawing (the base layer and the
        #: result's ticks, markers and handles), the sheet rectangle it was drawn for and its
        #: markers, shown moved and scaled to the new view until the view rests
        self._preview: tuple[QPixmap, QRectF, list] | None = None
        #: how long the last paint that stroked the paths took (ms), and above what a moving
        #: view is shown moved and scaled rather than drawn afresh on every step
        self.fresh_paint_ms = 0.0
        self.preview_after_ms = VIEW_FRESH_MS
        #: the result's layers the last paint drew, with the sheet and result they were for
        self._painted_layers: tuple | None = None
        #: where the sheet was when the stroke being recorded began (the view holds still
        #: while a stroke is recorded: each point is where the hand was on the sheet)
        self._recording_sheet: QRectF | None = None
        self._view_rest = QTimer(self)
        self._view_rest.setSingleShot(True)
        self._view_rest.setInterval(VIEW_REST_MS)
        self._view_rest.timeout.connect(self._stroke_at_rest)
        #: while the view keeps moving, its paths are stroked again this often
        self._view_refresh = QTimer(self)
        self._view_refresh.setSingleShot(True)
        self._view_refresh.setInterval(VIEW_REFRESH_MS)
        self._view_refresh.timeout.connect(self._stroke_at_rest)
        self._stroke_job = LatestJob(self)
        #: how often the base layer was drawn (tests: not on every step of a zoom or pan), and
        #: how often a path was stroked for it (not again for an edit that leaves it as it is)
        self.base_draws = self.path_strokes = 0
        #: of those, how many were stroked off the GUI thread (a view at rest)
        self.strokes_landed = 0
        #: the base layer with the other tracks' sprites on it, and what it shows (`_under_layer`)
        self._under: tuple[tuple, float, QPixmap] | None = None
        self._last_playhead: float | None = None
        #: how often the other tracks' sprites were drawn (tests: not again for a change of
        #: the current track alone)
        self.other_sprite_draws = 0
        #: each other track's ring, picture and name as one pixmap (`_other_stamp`)
        self._other_stamps: dict[str, tuple] = {}
        #: the result's layers made here (`_layers`): what they show, and the two images
        self._own_layers: tuple[tuple, tuple, tuple[QImage, QImage]] | None = None
        self._painted: object | None = None  # the result painted last
        #: how often those layers were made here (tests: once per result, not per frame)
        self.layer_builds = 0
        self._retimed_ticks: LineSegments | None = None
        self._markers: list[HoldMarker] | None = None
        self._sheet: tuple[tuple[int, int], QRectF] | None = None  # `sheet_rect`, per size
        #: the original's position and unit direction at each of its samples (`_on_original`)
        self._samples: tuple[Trajectory, Trajectory] | None = None
        #: the sprites' rings, rendered once per colour, radius and pixel ratio (`_ring`)
        self._rings: dict[tuple, QPixmap] = {}
        #: paint events handled so far (tests and benchmarks: a change is painted once), and
        #: how long the last one took (ms; benchmarks)
        self.paint_count = 0
        self.last_paint_ms = 0.0
        #: the view: zoom about the widget's centre and pan (widget px) on top of the fit
        self.zoom = 1.0
        self.pan = QPointF(0.0, 0.0)
        self._panning: QPointF | None = None  # where a middle-button drag last was
        #: the next stroke recorded becomes a new track (the tracks panel's Add)
        self.record_new_track = False
        #: the reference image, loaded once per file name
        self._background: tuple[str, QImage | None] | None = None
        #: each path the base layer draws, stroked on a layer of its own, by track id: with the
        #: trajectory and the view and pen it was stroked for (`_draw_path`). A scene edit
        #: (an offset, a name, a track shown) then draws the base layer again in a few ms.
        self._path_layers: dict[str, tuple[object, tuple, tuple[QImage, QPointF] | None]] = {}
        doc.motionChanged.connect(self._motion_changed)
        doc.sceneChanged.connect(self.invalidate)
        doc.trackResultChanged.connect(self._track_result_changed)
        doc.resultChanged.connect(self._result_changed)
        doc.playheadChanged.connect(self.update)
        doc.lookChanged.connect(self.update)
        doc.replaced.connect(self._drop_pending_keys)
        doc.replaced.connect(self._frame_new_document)
        doc.replaced.connect(self.cancel_insert_pick)
        doc.currentTrackChanged.connect(self.cancel_insert_pick)
        doc.add_result_view("canvas", self._prepare_result_view)

    # -- geometry ------------------------------------------------------------------------------
    def sheet_rect(self) -> QRectF:
        """Where the sheet sits in the widget, widget pixels (found once per widget size: a
        change's paint asks for it two dozen times)."""
        if self._recording_sheet is not None:
            return QRectF(self._recording_sheet)
        size = (self.width(), self.height(), self.zoom, self.pan.x(), self.pan.y())
        if self._sheet is None or self._sheet[0] != size:
            margin = 8.0
            avail_w = max(size[0] - 2 * margin, 1.0)
            avail_h = max(size[1] - 2 * margin, 1.0)
            scale = min(avail_w / SHEET_WIDTH, avail_h / SHEET_HEIGHT) * self.zoom
            w, h = SHEET_WIDTH * scale, SHEET_HEIGHT * scale
            left = (size[0] - w) / 2 + self.pan.x()
            top = (size[1] - h) / 2 + self.pan.y()
            self._sheet = (size, QRectF(left, top, w, h))
        return QRectF(self._sheet[1])  # a copy: a caller may adjust it

    # -- the view: zoom and pan ----------------------------------------------------------------
    def zoom_at(self, factor: float, pos: QPointF | None = None) -> None:
        """Zoom by ``factor`` keeping the sheet point under ``pos`` (widget px; default the
        centre) where it is."""
        if self._recorder is not None:
            return  # (the view holds still while a stroke is recorded)
        self._begin_view_change()
        pos = QPointF(self.width() / 2, self.height() / 2) if pos is None else QPointF(pos)
        anchor = self.to_scene(pos)
        self.zoom = float(min(max(self.zoom * factor, MIN_ZOOM), MAX_ZOOM))
        self._sheet = None
        moved = self.to_widget(anchor.x(), anchor.y())
        self.pan += pos - moved
        self._view_changed()

    def pan_by(self, dx: float, dy: float) -> None:
        """Move the view by (dx, dy) widget px."""
        if self._recorder is not None:
            return
        self._begin_view_change()
        self.pan += QPointF(dx, dy)
        self._view_changed()

    def _path_boxes(self) -> list[tuple[FloatArray, FloatArray]]:
        """Each shown track's path's bounding box (lowest and highest corner, sheet px)."""
        boxes = []
        for track in self.doc.shown_tracks():
            traj = track.motion.trajectory
            if track.motion.spec.draws_path and traj.dim >= 2 and len(traj):
                boxes.append((traj.points[:, :2].min(axis=0), traj.points[:, :2].max(axis=0)))
        return boxes

    def _frame_new_document(self) -> None:
        """A new or opened document is framed: a view moved for the one before left the
        canvas blank (a capture, which has no path to fit to, was off screen)."""
        if self.zoom != 1.0 or self.pan != QPointF(0.0, 0.0):
            self.fit()
        else:
            self.fit_if_outside()

    def fit_if_outside(self) -> None:
        """`fit` when a shown track's path runs outside the view (a file just opened), else
        leave the view as it is."""
        view = QRectF(self.rect())
        for low, high in self._path_boxes():
            corners = (self.to_widget(*map(float, low)), self.to_widget(*map(float, high)))
            if not all(view.contains(c) for c in corners):
                self.fit()
                return

    def fit(self) -> None:
        """Frame every shown track's path (View ▸ Fit); the whole sheet without any."""
        if self._recorder is not None:
            return
        self._begin_view_change()
        self.zoom, self.pan = 1.0, QPointF(0.0, 0.0)
        self._sheet = None
        boxes = self._path_boxes()
        if boxes:
            low = np.min([b[0] for b in boxes], axis=0) - 30.0
            high = np.max([b[1] for b in boxes], axis=0) + 30.0
            span = np.maximum(high - low, 1.0)
            # room on the right for the other tracks' names beside their sprites (widget px)
            metrics = QFontMetricsF(self._name_font())
            room = max(
                (metrics.horizontalAdvance(t.name) + 8 for t in self.other_tracks()), default=0.0
            )
            room = min(room, self.width() / 4)
            # … and at the top for the legend's two lines, which the paths and their markers
            # covered after a fit in a small window
            skeleton = self.doc.motion is not None and self.doc.motion.spec.draws_skeleton
            top = 0.0 if skeleton else LEGEND_ROOM
            fit = min(
                (self.width() - 16 - room) / (span[0] * self.scale()),
                (self.height() - 16 - top) / (span[1] * self.scale()),
            )
            self.zoom = float(min(max(fit, MIN_ZOOM), MAX_ZOOM))
            self._sheet = None
            centre = (low + high) / 2
            at = self.to_widget(float(centre[0]), float(centre[1]))
            middle = QPointF((self.width() - room) / 2, (self.height() + top) / 2)
            self.pan = middle - at
        self._view_changed()

    def _begin_view_change(self) -> None:
        """Before the view moves: keep the last drawing to show moved and scaled while it
        moves, when stroking its paths again takes longer than a frame (tens of ms for 20,000
        points), that is when the last fresh paint took longer than `preview_after_ms` (a few
        short strokes are drawn afresh on every step instead)."""
        heavy = self.fresh_paint_ms > self.preview_after_ms
        if heavy and self._preview is None and self._content is not None:
            self._preview = self._last_drawing()
            if self._preview is not None:
                self._view_refresh.start()

    def _last_drawing(self) -> tuple[QPixmap, QRectF, list] | None:
        """The base layer (without its legend) with the current track's ticks, leaders, hold
        markers and frame handles on it, as the last paint drew them, and its sheet."""
        content, sheet = self._content
        if sheet != self.sheet_rect():
            return None
        pixmap = QPixmap(content)
        doc = self.doc
        markers: list = []
        drawn = doc.result is not None and self.draws_path and self.current_shown()
        if drawn and self._drag_keys is None and not doc.motion.spec.draws_skeleton:
            painter = QPainter(pixmap)
            painter.setRenderHint(QPainter.RenderHint.Antialiasing)
            markers = self.markers()
            known = self._painted_layers
            if known is not None and known[1] == sheet and known[2] is doc.result:
                painter.drawImage(QPointF(0, 0), known[0][0])
                painter.drawImage(QPointF(0, 0), known[0][1])
            else:
                self._draw_result_ticks(painter)
                draw_hold_leaders(painter, markers)
                draw_hold_markers(painter, self, markers, self.selected_hold)
            draw_frame_handles(painter, self, self.retime_mode)
            painter.end()
        return pixmap, sheet, markers

    def _view_changed(self) -> None:
        preview = self._preview
        self._sheet = None
        self.invalidate()
        if preview is not None:
            self._preview = preview
            self._view_rest.start()

    @property
    def moving_view(self) -> bool:
        """Whether the canvas shows its last drawing moved and scaled (the view moves)."""
        return self._preview is not None

    def settle_view(self) -> None:
        """Draw the view afresh now (it is shown moved and scaled while it moves, and drawn
        afresh when it rests and its paths are stroked)."""
        self._view_rest.stop()
        self._view_refresh.stop()
        self._stroke_job.cancel()
        if self._preview is not None:
            self._preview = None
            self.update()

    def wheelEvent(self, event: QWheelEvent) -> None:
        notches = event.angleDelta().y() / 120.0
        if notches:
            self.zoom_at(ZOOM_STEP**notches, event.position())
        event.accept()

    def paper_rect(self) -> QRectF:
        """The paper the canvas shows, widget pixels: all of the widget (the sheet's scale
        fits the sheet in it; the paper goes on to the edges, and a motion may too)."""
        return QRectF(self.rect())

    def scale(self) -> float:
        return self.sheet_rect().width() / SHEET_WIDTH

    def to_scene(self, pos: QPointF) -> QPointF:
        """Widget pixels to sheet pixels."""
        r = self.sheet_rect()
        s = self.scale()
        return QPointF((pos.x() - r.left()) / s, (pos.y() - r.top()) / s)

    def to_widget(self, x: float, y: float) -> QPointF:
        """Sheet pixels to widget pixels."""
        r = self.sheet_rect()
        s = self.scale()
        return QPointF(r.left() + x * s, r.top() + y * s)

    @property
    def is_recording(self) -> bool:
        return self._recorder is not None

    @property
    def draws_path(self) -> bool:
        """True when the motion is a path on the sheet (sketch, keyframes, rigid body)."""
        m = self.doc.motion
        return m is not None and m.spec.draws_path and m.trajectory.dim >= 2

    # -- keyframes -----------------------------------------------------------------------------
    def set_retime_mode(self, on: bool) -> None:
        """Retime mode: drag the result's frames along the path; nothing is recorded."""
        on = bool(on)
        if on and self.keyframe_mode:
            self.set_keyframe_mode(False)
        changed = on != self.retime_mode
        self.retime_mode = on
        self.selected_pin = None
        self.setCursor(Qt.CursorShape.OpenHandCursor if on else Qt.CursorShape.CrossCursor)
        if changed:
            self.retimeModeChanged.emit(on)
        self.update()

    def begin_insert_pick(self, frames: int) -> None:
        """The next click on the path inserts a hold of ``frames`` chart frames there. A track
        with no path drawn (a capture) is refused in the status bar: armed, the pick waited and
        put the hold on the next track or document clicked."""
        if self.doc.original is None or not self.draws_path:
            self._show_status_tip(
                "Insert Hold: this track has no path drawn on the canvas to pick a pose on"
            )
            self.insertPickChanged.emit(False)
            return
        self.insert_frames = int(frames)
        self.setCursor(Qt.CursorShape.PointingHandCursor)
        self.insertPickChanged.emit(True)

    def cancel_insert_pick(self) -> None:
        """A pick armed for the track or document before ends (it was carried over)."""
        if self.insert_frames is not None:
            self._end_insert_pick()
            self.update()

    def _end_insert_pick(self) -> None:
        self.insert_frames = None
        self.setCursor(
            Qt.CursorShape.OpenHandCursor if self.retime_mode else Qt.CursorShape.CrossCursor
        )
        self.insertPickChanged.emit(False)

    def set_keyframe_mode(self, on: bool) -> None:
        if on and self.retime_mode:
            self.set_retime_mode(False)
        self.keyframe_mode = bool(on)
        self.selected_key = None
        self._set_pending([])
        self.setCursor(Qt.CursorShape.PointingHandCursor if on else Qt.CursorShape.CrossCursor)
        self.keyframeModeChanged.emit(self.keyframe_mode)
        self.invalidate()

    def _track_keys(self) -> bool:
        """Whether the keys shown are the current keyframe track's: no first key of a new
        track placed, no new track armed (`arm_new_track`)."""
        m = self.doc.motion
        own = not self.pending_keys and not self.record_new_track
        return own and m is not None and m.spec.keyed

    def keys(self) -> FloatArray:
        """The keyframes shown: being dragged, of the motion, or the first one placed (K × 2)."""
        if self._drag_keys is not None:
            return self._drag_keys
        if self._track_keys():
            return self.doc.motion.keys
        return np.asarray(self.pending_keys, dtype=float).reshape(-1, 2)

    def _key_at(self, pos: QPointF) -> int | None:
        keys = self.keys()
        if not len(keys):
            return None
        widget = np.array([[self.to_widget(*k).x(), self.to_widget(*k).y()] for k in keys])
        d = np.hypot(widget[:, 0] - pos.x(), widget[:, 1] - pos.y())
        i = int(np.argmin(d))
        return i if d[i] <= PICK_RADIUS else None

    def key_timing(self) -> tuple[FloatArray, FloatArray]:
        """Per-key times and holds (s) of the keyframe motion (even spacing before there is one:
        a new track's keys are timed afresh, not as the track shown)."""
        m = self.doc.motion
        if self._track_keys() and m.key_times is not None:
            return m.key_times, m.key_holds
        count = len(self.keys())
        return np.arange(count) * self._spacing(), np.zeros(count)

    def _commit_keys(
        self,
        keys: FloatArray,
        text: str,
        times: FloatArray | None = None,
        holds: FloatArray | None = None,
    ) -> None:
        if times is None:  # keys kept or one appended: the others keep their times
            old_t, old_h = self.key_timing()
            n = len(keys)
            if n <= len(old_t):
                times, holds = old_t[:n], old_h[:n]
            else:
                last = old_t[-1] + old_h[-1] if len(old_t) else -self._spacing()
                extra = last + self._spacing() * np.arange(1, n - len(old_t) + 1)
                times = np.r_[old_t, extra]
                holds = np.r_[old_h, np.zeros(n - len(old_h))]
        motion = Motion.from_keys(keys, self._spacing(), times, holds)
        stack = self.doc.undo_stack
        if motion is None:  # a lone key: undoable as any key edit, though it is no motion yet
            # (a new track's first: never the current track's last, `delete_selected_key`)
            stack.push(_PendingKeysCommand(self, [tuple(k) for k in keys], text))
            self.invalidate()
            return
        # (one step with the lone key it replaces; without one, as it is: a key's drag merges)
        pending = bool(self.pending_keys)
        if pending:
            stack.beginMacro(text)
            stack.push(_PendingKeysCommand(self, [], text))
        track = self.doc.track
        if track is None or not track.motion.spec.keyed or track.locked or self.record_new_track:
            self.record_new_track = False
            self.doc.add_track(motion, text=text)  # keys of their own: a new track
        else:
            self.doc.set_motion(motion, text, keep_timing=False)
        if pending:
            stack.endMacro()

    def _drop_pending_keys(self) -> None:
        """Keys placed for the document before it was replaced are not its own."""
        if self.pending_keys:
            self.selected_key = None
            self._set_pending([])
            self.invalidate()

    def _set_pending(self, keys: list[tuple[float, float]]) -> None:
        had = bool(self.pending_keys)
        self.pending_keys = keys
        if had != bool(keys):
            self.pendingKeysChanged.emit()

    def _spacing(self) -> float:
        own = self._track_keys() and not self._locked_keys()
        return self.doc.motion.spacing if own else 0.5

    def _locked_keys(self) -> bool:
        """Whether the keys shown are a locked track's (they are not edited: a new key starts
        a track of its own)."""
        return self._track_keys() and self.doc.track.locked

    def _refuse_locked_keys(self) -> bool:
        """Say so in the status bar and return True when the keys shown are a locked track's."""
        if not self._locked_keys():
            return False
        self._show_status_tip(f"{self.doc.track.name} is locked: unlock it to edit its keys")
        return True

    def add_key(self, x: float, y: float) -> None:
        """Append a keyframe at sheet position (x, y); over a locked keyframe track, the first
        key of a new one (its keys were copied into it)."""
        fresh = self._locked_keys()
        keys = np.vstack([np.zeros((0, 2)) if fresh else self.keys(), [[x, y]]])
        self.selected_key = len(keys) - 1
        if fresh:  # (a new track's first key: at 0 s, held for no frame)
            self._commit_keys(keys, "Add Keyframe", np.zeros(1), np.zeros(1))
        else:
            self._commit_keys(keys, "Add Keyframe")
        self.keySelected.emit(self.selected_key)

    def move_key(self, index: int, x: float, y: float) -> None:
        if self._refuse_locked_keys():
            return
        keys = self.keys().copy()
        keys[index] = (x, y)
        self._commit_keys(keys, "Move Keyframe")

    def delete_selected_key(self) -> bool:
        """Remove the selected keyframe; False when none is selected."""
        keys = self.keys()
        if self.selected_key is None or not 0 <= self.selected_key < len(keys):
            return False
        if self._refuse_locked_keys():
            return True
        if len(keys) <= 2 and not self.pending_keys and self.doc.motion is not None:
            # (down to one key the track went, name, start and settings, and a new key made
            # another track)
            self._show_status_tip(
                "A keyframe animation needs two keys: move this one, or Edit ▸ Clear Motion "
                "removes the track"
            )
            return True
        times, holds = self.key_timing()
        index = self.selected_key
        keys = np.delete(keys, index, axis=0)
        times, holds = np.delete(times, index), np.delete(holds, index)
        if len(times):
            times = times - times[0]  # the first key stays at 0 s
        self.selected_key = min(index, len(keys) - 1) if len(keys) else None
        self._commit_keys(keys, "Delete Keyframe", times, holds)
        if self.selected_key is not None:
            self.keySelected.emit(self.selected_key)
        return True

    # -- input ---------------------------------------------------------------------------------
    def _begin(self) -> None:
        self._panning = None  # (a pan under way ends: the view holds still while recording)
        self._recording_sheet = self.sheet_rect()
        self._recorder = Recorder()
        self._ink = None
        self.recordingChanged.emit(True)

    def _finish(self) -> None:
        recorder, self._recorder = self._recorder, None
        self._recording_sheet, self._sheet = None, None
        self.recorded = False
        if recorder is not None:
            motion = recorder.motion(MIN_STROKE_PX / max(self.scale(), 1e-9))
            self.recorded = motion is not None
            if motion is not None:  # a take of the track, at the capture speed (issue 19)
                self.doc.record_take(motion, new_track=self.record_new_track)
                self.record_new_track = False
        self.recordingChanged.emit(False)
        self.update()

    def delete_selected(self) -> bool:
        """Delete the selected pin (Retime mode) or keyframe; False when nothing is selected."""
        if self.retime_mode and self.selected_pin is not None:
            removed = self.doc.unpin_frame(self.selected_pin)
            self.selected_pin = None
            self.update()
            return removed
        return self.delete_selected_key()

    def _timing_press(self, event: QMouseEvent) -> bool:
        """Presses on hold markers, frame handles and Insert Hold picks; True when handled."""
        pos = event.position()
        doc = self.doc
        if doc.original is None or not self.draws_path:
            return False
        if event.button() == Qt.MouseButton.RightButton:
            marker = marker_at(self.markers(), pos)
            if marker is not None and marker.inserted is not None:
                doc.remove_inserted(marker.inserted)
                return True
            if self.retime_mode:
                out_t = handle_at(self, pos)
                if out_t is not None:
                    doc.unpin_frame(out_t)
                return True
            return False
        if event.button() != Qt.MouseButton.LeftButton:
            return False
        if self.insert_frames is not None:
            p = self.to_scene(pos)
            source = project_on_path(
                doc.original, np.array([p.x(), p.y()]), doc.original.start, doc.original.end
            )
            frames = self.insert_frames
            self._end_insert_pick()
            doc.insert_hold(source, frames)
            self.selected_hold = source
            self.holdSelected.emit(source)
            return True
        marker = marker_at(self.markers(), pos)
        if marker is not None:
            self.selected_hold = marker.hold.source
            self.holdSelected.emit(marker.hold.source)
            if not doc.editable:  # (selected, never dragged: the document refuses it anyway)
                self._show_status_tip(f"{doc.track.name} is locked: unlock it to change its timing")
            elif marker.inserted is not None:  # an inserted hold: the drag sets its frames
                doc.seal_edits()
                frames = doc.timing.inserted[marker.inserted][1]
                self._frames_drag = (marker.inserted, pos.y(), frames)
            elif doc.retimes:
                doc.seal_edits()
                w = doc.hold_weight(marker.hold.source)
                self._weight_drag = (marker.hold.source, pos.y(), w)
            self.update()
            return True
        if self.retime_mode:
            out_t = handle_at(self, pos)
            if out_t is not None and not doc.editable:  # (the document refuses it anyway)
                doc.set_local_playhead(out_t)
                self._show_status_tip(f"{doc.track.name} is locked: unlock it to pin its frames")
                return True
            if out_t is not None:
                from holdframe.core.timing import pin_bounds

                lo, hi = pin_bounds(doc.timing, out_t, doc.original.start, doc.original.end)
                doc.seal_edits()
                self._frame_drag = (out_t, lo, hi)
                self.selected_pin = out_t
                doc.set_local_playhead(out_t)
                self.setCursor(Qt.CursorShape.ClosedHandCursor)
            return True  # Retime mode never records
        return False

    def _timing_move(self, event: QMouseEvent) -> bool:
        pos = event.position()
        if self._weight_drag is not None:
            source, y0, w0 = self._weight_drag
            self.doc.set_hold_weight(source, w0 + (y0 - pos.y()) * WEIGHT_PER_PX, "hold-weight")
            return True
        if self._frames_drag is not None:
            index, y0, n0 = self._frames_drag
            frames = n0 + round((y0 - pos.y()) / PX_PER_FRAME)
            self.doc.set_inserted_frames(index, frames, "inserted-frames")
            return True
        if self._frame_drag is not None:
            out_t, lo, hi = self._frame_drag
            p = self.to_scene(pos)
            shown = float(self.doc.result.warp(out_t)[0])  # follow the stretch it is on
            slack = 12.0 / max(self.scale(), 1e-9)
            source = project_on_path(
                self.doc.original, np.array([p.x(), p.y()]), lo, hi, shown, slack
            )
            self.doc.pin_frame(out_t, source, "drag-frame")
            self.doc.set_local_playhead(out_t)
            return True
        return False

    def _timing_release(self) -> bool:
        if self._weight_drag is None and self._frame_drag is None and self._frames_drag is None:
            return False
        self._weight_drag = self._frame_drag = self._frames_drag = None
        self.doc.seal_edits()
        if self.retime_mode:
            self.setCursor(Qt.CursorShape.OpenHandCursor)
        return True

    def mousePressEvent(self, event: QMouseEvent) -> None:
        if event.button() == Qt.MouseButton.MiddleButton:
            if self._recorder is not None:  # (the view holds still while a stroke records)
                event.accept()
                return None
            self._panning = event.position()
            self.setCursor(Qt.CursorShape.ClosedHandCursor)
            event.accept()
            return None
        if self._timing_press(event):
            event.accept()
            return None
        if event.button() != Qt.MouseButton.LeftButton:
            return super().mousePressEvent(event)
        event.accept()
        if self.retime_mode:
            if self.doc.original is not None and not self.draws_path:  # (it said nothing)
                self._show_status_tip("Retime mode: this track has no path drawn on the canvas")
            return None
        if self.keyframe_mode:
            hit = self._key_at(event.position())
            if hit is None:
                p = self.to_scene(event.position())
                self.add_key(p.x(), p.y())
            else:
                self.selected_key = hit
                self.keySelected.emit(hit)
                # (a locked track's key is picked, not dragged: a drag copied the track)
                if not self._refuse_locked_keys():
                    self._drag_keys = self.keys().copy()
                    self._key_press = (event.position(), False)  # (where, moved past a click)
                self.update()
            return None
        self._begin()
        self._recorder.add(event.timestamp(), self.to_scene(event.position()))
        self.update()
        return None

    def _past_a_click(self, pos: QPointF) -> bool:
        """Whether the pointer pressed on a key has moved farther than a click's jitter
        (`QApplication.startDragDistance`) since the press, ever: else the key stays put."""
        if self._key_press is None:
            return True
        start, moved = self._key_press
        if not moved and (pos - start).manhattanLength() >= QApplication.startDragDistance():
            moved = True
            self._key_press = (start, True)
        return moved

    def marker_tip(self, pos: QPointF) -> str:
        """What the hold marker under ``pos`` (widget px) is and does; "" when there is none."""
        if self.doc.original is None or not self.draws_path:
            return ""
        marker = marker_at(self.markers(), pos)
        return "" if marker is None else marker_explanation(self.doc, marker)

    def _show_status_tip(self, tip: str) -> None:
        """Say ``tip`` in the window's status bar (Qt's status tips), once per marker hovered."""
        if tip != self._status_tip:
            self._status_tip = tip
            QApplication.sendEvent(self, QStatusTipEvent(tip.replace("\n", " ")))

    def event(self, event: QEvent) -> bool:
        if event.type() == QEvent.Type.ToolTip and isinstance(event, QHelpEvent):
            tip = self.marker_tip(QPointF(event.pos()))
            if tip:
                QToolTip.showText(event.globalPos(), tip, self)
            else:
                QToolTip.hideText()
                event.ignore()
            return True
        return super().event(event)

    def leaveEvent(self, event: QEvent) -> None:
        self._show_status_tip("")
        super().leaveEvent(event)

    def _hover(self, pos: QPointF) -> None:
        """The cursor says what a press would do: drag a hold marker or a frame handle; the
        status bar says what a hovered marker is."""
        if self.doc.original is None or not self.draws_path or self.insert_frames is not None:
            return
        self._show_status_tip(self.marker_tip(pos))
        if marker_at(self.markers(), pos) is not None:
            shape = Qt.CursorShape.SizeVerCursor
        elif self.retime_mode:
            on_handle = handle_at(self, pos) is not None
            shape = Qt.CursorShape.OpenHandCursor if on_handle else Qt.CursorShape.ArrowCursor
        elif self.keyframe_mode:
            shape = Qt.CursorShape.PointingHandCursor
        else:
            shape = Qt.CursorShape.CrossCursor
        if self.cursor().shape() != shape:
            self.setCursor(shape)

    def mouseMoveEvent(self, event: QMouseEvent) -> None:
        if self._recorder is not None and event.buttons() & Qt.MouseButton.LeftButton:
            self._recorder.add(event.timestamp(), self.to_scene(event.position()))
            self.update()
            event.accept()
            return None
        if self._panning is not None:
            delta = event.position() - self._panning
            self._panning = event.position()
            self.pan_by(delta.x(), delta.y())
            event.accept()
            return None
        if self._timing_move(event):
            event.accept()
            return None
        if event.buttons() == Qt.MouseButton.NoButton and self._recorder is None:
            self._hover(event.position())
            return super().mouseMoveEvent(event)
        if self.keyframe_mode and self._drag_keys is not None and self.selected_key is not None:
            if not self._past_a_click(event.position()):
                event.accept()  # (a hand's jitter in a click moves no key)
                return None
            p = self.to_scene(event.position())
            self._drag_keys[self.selected_key] = (p.x(), p.y())
            self.invalidate()
            event.accept()
            return None
        if self._recorder is None:
            return super().mouseMoveEvent(event)
        self._recorder.add(event.timestamp(), self.to_scene(event.position()))
        self.update()
        event.accept()
        return None

    def mouseReleaseEvent(self, event: QMouseEvent) -> None:
        if event.button() == Qt.MouseButton.MiddleButton and self._panning is not None:
            self._panning = None
            self.setCursor(Qt.CursorShape.CrossCursor)
            event.accept()
            return None
        if self._timing_release():
            event.accept()
            return None
        if event.button() != Qt.MouseButton.LeftButton:
            return super().mouseReleaseEvent(event)
        if self.keyframe_mode:
            dragged = self._drag_keys is not None
            if dragged and self.selected_key is not None and self._past_a_click(event.position()):
                keys, self._drag_keys = self._drag_keys, None
                p = self.to_scene(event.position())
                keys[self.selected_key] = (p.x(), p.y())
                if not np.array_equal(keys, self.keys()):
                    self._commit_keys(keys, "Move Keyframe")
            self._drag_keys = self._key_press = None
            if dragged:  # (a click, or a drag back to where it began: drawn as it was)
                self.invalidate()
            event.accept()
            return None
        if self._recorder is None:
            return super().mouseReleaseEvent(event)
        self._recorder.add(event.timestamp(), self.to_scene(event.position()))
        self._finish()
        event.accept()
        return None

    def tabletEvent(self, event: QTabletEvent) -> None:
        if self.keyframe_mode or self.retime_mode or self.insert_frames is not None:
            event.ignore()  # the pen then arrives as mouse events
            return
        kind = event.type()
        pos = self.to_scene(event.position())
        grabs_marker = kind == QEvent.Type.TabletPress and (
            self.draws_path and marker_at(self.markers(), event.position()) is not None
        )
        if grabs_marker or self._weight_drag is not None or self._frames_drag is not None:
            event.ignore()  # a hold marker: the pen drags it as a mouse would
            return
        if kind == QEvent.Type.TabletPress:
            self._begin()
            self._recorder.tablet = True
            self._recorder.add(event.timestamp(), pos, event.pressure())
        elif kind == QEvent.Type.TabletMove and self._recorder is not None:
            self._recorder.add(event.timestamp(), pos, event.pressure())
        elif kind == QEvent.Type.TabletRelease and self._recorder is not None:
            self._recorder.add(event.timestamp(), pos, event.pressure())
            self._finish()
        else:
            event.ignore()
            return
        self.update()
        event.accept()  # no synthesized mouse events follow

    # -- caching -------------------------------------------------------------------------------
    def invalidate(self) -> None:
        """Forget the cached drawing (after a new motion, a resize or a view toggle)."""
        self._base = self._content = self._preview = None
        self._retimed_ticks = self._markers = None
        self.update()

    def set_view_option(self, name: str, on: bool) -> None:
        """Turn a view option on or off (show_path, show_*_ticks, show_original_sprite, …)."""
        setattr(self, name, bool(on))
        self._skeleton_box = None  # the projection may have changed
        self.invalidate()

    def _motion_changed(self) -> None:
        self._skeleton_box = None
        self.invalidate()

    def _result_changed(self) -> None:
        # the path and the original's ticks stay as they are
        self._retimed_ticks = self._markers = None
        self.update()
        if self._status_tip:  # a marker is hovered: say what it is now (a drag changed it)
            pos = QPointF(self.mapFromGlobal(QCursor.pos()))
            self._show_status_tip(self.marker_tip(pos))

    def resizeEvent(self, event) -> None:
        self._base = self._content = self._preview = None
        self._retimed_ticks = self._markers = None
        super().resizeEvent(event)

    def markers(self) -> list[HoldMarker]:
        """The hold markers (`hold_markers`), kept until the result, the view or the size
        changes: every paint and every hover over the canvas asks for them."""
        if self._markers is None:
            data = self._view_data()
            self._markers = data[1] if data is not None else hold_markers(self)
        return self._markers

    # -- painting helpers ----------------------------------------------------------------------
    def _polyline(self, points: FloatArray) -> Polyline:
        """The polyline through ``points`` (N × ≥2, sheet px), in widget px."""
        r = self.sheet_rect()
        s = self.scale()
        return Polyline(r.left() + points[:, 0] * s, r.top() + points[:, 1] * s)

    def _ticks(self, poses: FloatArray, tangent: FloatArray, side: float) -> LineSegments:
        """Frame ticks across the path at ``poses`` (N × D, sheet px), perpendicular to the unit
        directions ``tangent`` (N × 2); ``side`` (±1) picks the side."""
        return ticks_across(poses, tangent, side, marker_place(self))

    def _result_ticks(self) -> LineSegments:
        doc = self.doc
        samples, fps = self._tick_samples(), doc.chart_fps
        return result_ticks(doc.result, doc.original, samples, fps, marker_place(self))

    def _tick_samples(self) -> Trajectory | None:
        """The original's positions and unit directions at its samples, as one trajectory
        (None for a motion of fewer than two samples), found once per motion."""
        traj = self.doc.original
        if len(traj) < 2:
            return None
        known = self._samples
        if known is None or known[0] is not traj:
            table = np.hstack([traj.points[:, :2], path_directions(traj.at, traj.t)])
            known = (traj, Trajectory(traj.t, table, field="tick samples"))
            self._samples = known
        return known[1]

    def _on_original(self, times: FloatArray) -> tuple[FloatArray, FloatArray]:
        """The original's poses (N × 2, sheet px) and unit directions (`path_directions`) at
        ``times`` (seconds) (`on_original`)."""
        return on_original(self.doc.original, self._tick_samples(), times)

    def _prepare_result_view(self, doc: Document):
        """The markers and the result's ticks of a result computed off the GUI thread, made
        there with it (`Document.add_result_view`): at 100,000 samples placing 4,600 markers
        and finding the ticks took 60 ms of the GUI thread when the result landed."""
        if doc.original is None or not self.draws_path or self.width() <= 0:
            return None
        place = marker_place(self)
        original, samples = doc.original, self._tick_samples()
        inserted, tolerance = doc.timing.inserted, doc._tolerance()
        with_ticks, fps = self.show_retimed_ticks, doc.chart_fps
        ratio = self.devicePixelRatioF()
        layers_key = self._layers_key()
        font = marker_font(self.font())
        stamps = marker_stamps(ratio)
        width, height = self.width(), self.height()
        avoid = self.label_room().avoid

        def job(evaluated, table):
            markers = place_markers(table, original, place, inserted, tolerance)
            ticks = None
            if with_ticks:
                found = result_ticks(evaluated.result, original, samples, fps, place)
                ticks = shown_ticks(found)
            pen = QPen(RETIMED_COLOUR, 2.0, *TICK_PEN)
            drawn = None if ticks is None else (ticks, pen, not _many(ticks))
            selected = layers_key[0]
            under, over = render_marker_layers(
                width, height, ratio, drawn, markers, selected, tolerance, font, stamps, avoid
            )
            return place, markers, ticks, (layers_key, under, over)

        return job

    def _layers_key(self) -> tuple:
        """What the result's layers made off the GUI thread show besides the result: the
        selected hold, the ticks shown or not, the size and pixel ratio."""
        return (
            self.selected_hold,
            self.show_retimed_ticks,
            self.width(),
            self.height(),
            self.devicePixelRatioF(),
        )

    def _shown_result_ticks(self) -> LineSegments:
        """The result's ticks as drawn (`shown_ticks`), kept until the result or the view
        changes (made off the GUI thread with a result that lands from there)."""
        if self._retimed_ticks is None:
            data = self._view_data()
            ready = data[2] if data is not None else None
            self._retimed_ticks = ready if ready is not None else shown_ticks(self._result_ticks())
        return self._retimed_ticks

    def _layers(self) -> tuple[QImage, QImage] | None:
        """The result's ticks and leaders (under the sprites) and markers (over them) on two
        images, while they show what the canvas would draw: made off the GUI thread with a
        result that lands from there, else here at the second paint of a result (the first,
        a change's, draws them straight: each is drawn once) and kept for the paints that
        follow (playback, hovering). None: drawn straight onto the canvas."""
        if self.retime_mode or self._drag_keys is not None:
            return None
        key = self._layers_key()
        data = self._view_data()
        if data is not None and data[3][0] == key:
            return data[3][1], data[3][2]
        markers = self.markers()
        ticks = self._shown_result_ticks() if self.show_retimed_ticks else None
        parts = (self.doc.result, markers, ticks)
        known = self._own_layers
        if known is not None and _same_objects(known[0], parts) and known[1] == key:
            return known[2]
        if self._painted is not self.doc.result:
            self._painted = self.doc.result
            return None
        doc = self.doc
        drawn = (
            None
            if ticks is None
            else (ticks, QPen(RETIMED_COLOUR, 2.0, *TICK_PEN), not _many(ticks))
        )
        layers = render_marker_layers(
            self.width(),
            self.height(),
            self.devicePixelRatioF(),
            drawn,
            markers,
            self.selected_hold,
            doc._tolerance(),
            marker_font(self.font()),
            marker_stamps(self.devicePixelRatioF()),
            self.label_room().avoid,
            label_of=label_image,
        )
        self.layer_builds += 1
        self._own_layers = (parts, key, layers)
        return layers

    def _view_data(self) -> tuple | None:
        """What `_prepare_result_view` made for the shown result, if the sheet is where it was
        then (else None: found here)."""
        data = self.doc.view_data("canvas")
        if data is None or not self.draws_path or data[0] != marker_place(self):
            return None
        return data

    def _base_layer(self) -> QPixmap:
        """Paper, path, the original's timing ticks, keys and legend, cached per motion.

        Stroking a wide antialiased path of thousands of points is the slowest thing the canvas
        draws (≈ 10 ms for 5,000 points), so it is done once per motion, not per frame.
        """
        if self._base is not None and self._base_fps == self.doc.chart_fps:
            return self._base
        self._base_fps = self.doc.chart_fps
        self.base_draws += 1
        ratio = self.devicePixelRatioF()
        pixmap = QPixmap(round(self.width() * ratio), round(self.height() * ratio))
        pixmap.setDevicePixelRatio(ratio)
        painter = QPainter(pixmap)
        painter.setRenderHint(QPainter.RenderHint.Antialiasing)
        # paper to every edge: the sheet only fixes the scale, it is not a page on a grey desk
        painter.fillRect(self.rect(), PAPER_COLOUR)
        paper = self.paper_rect()
        doc = self.doc
        self._draw_background(painter)
        ids = {t.id for t in doc.tracks}
        for gone in [k for k in self._path_layers if k not in ids]:
            del self._path_layers[gone]
        self._draw_other_paths(painter)
        if self.keyframe_mode and self._drag_keys is not None and len(self._drag_keys) >= 2:
            from holdframe.sources.keyframes import keyframe_trajectory

            times, holds = self.key_timing()
            preview = keyframe_trajectory(self._drag_keys, self._spacing(), 60, times, holds)
            self._polyline(preview.points).draw(painter, QPen(PATH_COLOUR, 3.0, *PATH_PEN))
        elif doc.motion is None:
            if not self.pending_keys:
                self._draw_hint(painter, paper)
        elif not self.draws_path and not doc.motion.spec.draws_skeleton:
            self._draw_hint(painter, paper, "This motion has one coordinate: see its plots.")
        elif self.draws_path:
            traj = doc.original
            if doc.motion.spec.turns:  # a rigid body: its scene
                self._draw_scene(painter, doc.motion.rigid.get("segments") or [])
            if not self.current_shown():  # hidden (or another soloed): a faint path only
                painter.setOpacity(HIDDEN_OPACITY)
            if self.show_path:
                self._draw_path(painter, doc.current_id, traj, _current_path_pen())
            if self.show_original_ticks and self.current_shown():
                painter.setPen(QPen(ORIGINAL_COLOUR, 2.0, *TICK_PEN))
                ticks = self._ticks(*self._on_original(doc.chart_times()), -1.0)
                ticks.draw(painter)
            painter.setOpacity(1.0)
        if self.keyframe_mode or (doc.motion is not None and doc.motion.spec.keyed):
            self._draw_keys(painter)
        self._content = (QPixmap(pixmap), self.sheet_rect())
        if doc.motion is not None:
            self._draw_legend(painter, paper)
        elif self.keyframe_mode:
            self._draw_caption(
                painter,
                "Keyframe mode: click to add keys, drag to move, Delete removes the selected key",
                paper,
            )
        painter.end()
        self._base = pixmap
        return pixmap

    def paintEvent(self, event: QPaintEvent) -> None:
        self.paint_count += 1
        start, strokes = time.perf_counter(), self.path_strokes
        painter = QPainter(self)
        self._paint(painter)
        painter.end()
        self.last_paint_ms = (time.perf_counter() - start) * 1e3
        if self.path_strokes > strokes:  # (its paths stroked: a new view or motion)
            self.fresh_paint_ms = self.last_paint_ms

    def _paint(self, painter: QPainter) -> None:
        recording = self._recorder is not None and len(self._recorder.points) > 1
        if self._preview is not None and not recording:
            self._paint_preview(painter)
            return
        under = self._under_layer()
        painter.drawPixmap(0, 0, under if under is not None else self._base_layer())
        painter.setRenderHint(QPainter.RenderHint.Antialiasing)
        if recording:  # over everything at rest (a reference image, the other tracks)
            painter.drawImage(QPointF(0, 0), self._recording_ink())
            self._draw_caption(painter, "Recording… release to finish", self.paper_rect())
            return
        doc = self.doc
        if under is None:  # the playhead moves (playback, a scrub): drawn afresh each frame
            self._draw_other_sprites(painter, avoid=False)
        if doc.motion is None or doc.result is None or self._drag_keys is not None:
            return
        if not self.current_shown():  # (its faint path is on the base layer)
            self._draw_captions(painter)
            return
        if doc.motion.spec.draws_skeleton:
            self._draw_skeletons(painter)
            return
        if not self.draws_path:
            return
        layers = self._layers()
        self._painted_layers = (layers, self.sheet_rect(), doc.result) if layers else None
        if layers is not None:
            painter.drawImage(QPointF(0, 0), layers[0])
        else:
            self._draw_result_ticks(painter)
        if self.onion_skin:
            draw_onion_skin(painter, self, {"original": ORIGINAL_COLOUR, "result": RETIMED_COLOUR})
        markers = self.markers()
        if markers:  # under the legend: what the diamonds are
            paper = self.paper_rect()
            painter.setFont(self._legend_font())
            draw_marker_legend(painter, markers, _legend_line(paper, 1))
        if layers is None:
            draw_hold_leaders(painter, markers)
        self._draw_sprites(painter)
        # above the sprites, so a hold is visible when the playhead rests in it
        draw_frame_handles(painter, self, self.retime_mode)
        if layers is not None:
            painter.drawImage(QPointF(0, 0), layers[1])
        else:
            draw_hold_markers(painter, self, markers, self.selected_hold)
        self._draw_captions(painter)

    def _draw_result_ticks(self, painter: QPainter) -> None:
        """The current track's result ticks, straight onto ``painter`` (when shown)."""
        if not self.show_retimed_ticks:
            return
        ticks = self._shown_result_ticks()
        painter.setRenderHint(QPainter.RenderHint.Antialiasing, not _many(ticks))
        painter.setPen(QPen(RETIMED_COLOUR, 2.0, *TICK_PEN))
        ticks.draw(painter)
        painter.setRenderHint(QPainter.RenderHint.Antialiasing)

    def _draw_captions(self, painter: QPainter) -> None:
        """The caption at the bottom: why the current track is not drawn, or the mode."""
        doc = self.doc
        text = None
        if doc.track is not None and not self.current_shown():
            why = "hidden (tick Show)" if not doc.track.visible else "not soloed (another is)"
            text = f"{doc.track.name} is {why}"
        elif self.insert_frames is not None:
            text = f"Insert Hold: click the path where the {self.insert_frames}-frame hold goes"
        elif self.retime_mode:
            text = "Retime mode: drag a frame along the path; right-click or Delete unpins"
        if text is not None:
            paper = self.paper_rect()
            self._draw_caption(painter, text, paper.adjusted(0, paper.height() - 34, 0, 0))

    def _paint_preview(self, painter: QPainter) -> None:
        """The last drawing, moved and scaled from the sheet it was drawn for to the current
        one, with the legend and the sprites where they are now."""
        content, was, markers = self._preview
        now = self.sheet_rect()
        k = now.width() / max(was.width(), 1e-9)
        painter.fillRect(self.rect(), PAPER_COLOUR)
        painter.save()
        painter.translate(now.left() - was.left() * k, now.top() - was.top() * k)
        painter.scale(k, k)
        painter.setRenderHint(QPainter.RenderHint.SmoothPixmapTransform)
        painter.drawPixmap(0, 0, content)
        painter.restore()
        painter.setRenderHint(QPainter.RenderHint.Antialiasing)
        doc = self.doc
        if doc.motion is None:
            return
        paper = self.paper_rect()
        self._draw_legend(painter, paper)
        if markers:
            painter.setFont(self._legend_font())
            draw_marker_legend(painter, markers, _legend_line(paper, 1))
        self._draw_other_sprites(painter)
        if doc.result is not None and self.current_shown() and self.draws_path:
            self._draw_sprites(painter)
        self._draw_captions(painter)

    def _recording_ink(self) -> QImage:
        """The stroke being recorded, on a layer of its own that each paint adds only the new
        points to: stroked whole, a minute's recording took longer than a frame a move."""
        points = self._recorder.points
        ratio = self.devicePixelRatioF()
        view = (self.width(), self.height(), ratio, self.zoom, self.pan.x(), self.pan.y())
        if self._ink is None or self._ink[0] != view:
            layer = QImage(
                round(self.width() * ratio),
                round(self.height() * ratio),
                QImage.Format.Format_ARGB32_Premultiplied,
            )
            layer.setDevicePixelRatio(ratio)
            layer.fill(0)
            self._ink = [view, layer, 0]
        layer, stroked = self._ink[1], self._ink[2]
        if len(points) > stroked:
            painter = QPainter(layer)
            painter.setRenderHint(QPainter.RenderHint.Antialiasing)
            new = np.asarray(points[max(stroked - 1, 0) :])  # from the last point stroked
            self._polyline(new).draw(painter, QPen(INK_COLOUR, 3.0, *PATH_PEN))
            painter.end()
            self._ink[2] = len(points)
        return layer

    # -- the other tracks and the background ---------------------------------------------------
    def current_shown(self) -> bool:
        """Whether the current track is drawn and played (shown; soloed when any track is):
        else the canvas draws only its path, faint, to edit it by."""
        track = self.doc.track
        return track is None or any(t.id == track.id for t in self.doc.shown_tracks())

    def other_captures(self) -> list:
        """The shown capture tracks but the current one, bottom of the stack first: each drawn
        as a figure in an inset of its own (`capture_insets`), not on the sheet's pixels."""
        current = self.doc.current_id
        return [
            t for t in self.doc.shown_tracks() if t.id != current and t.motion.spec.draws_skeleton
        ]

    def capture_insets(self) -> list[tuple[object, QRectF]]:
        """Each other capture track and its inset (widget px): along the sheet's bottom edge
        from the right, `INSET_HEIGHT` of the sheet high (at most `INSET_MAX_PX`)."""
        sheet = self.sheet_rect()
        height = min(sheet.height() * INSET_HEIGHT, INSET_MAX_PX)
        width = height * INSET_ASPECT
        out = []
        right = sheet.right() - INSET_GAP
        for track in reversed(self.other_captures()):
            box = QRectF(right - width, sheet.bottom() - INSET_GAP - height, width, height)
            out.append((track, box))
            right = box.left() - INSET_GAP
        return out

    def _capture_box(self, track) -> tuple[FloatArray, FloatArray]:
        """`skeleton_layout` of another capture track, kept per motion and projection."""
        traj, projection = track.motion.trajectory, self._projection()
        known = self._capture_boxes.get(track.id)
        if known is None or known[0] != projection or known[1] is not traj:
            known = (projection, traj, skeleton_box(traj.points, projection))
            self._capture_boxes[track.id] = known
        return known[2]

    def _draw_other_captures(self, painter: QPainter, font: QFont) -> None:
        """Every other capture track's result figure at the playhead in its inset, in its
        colour and named: a scene's captures are seen whichever track is current."""
        doc = self.doc
        projection = self._projection()
        metrics = QFontMetricsF(font)
        for track, box in self.capture_insets():
            result = doc.track_result(track.id)
            if result is None:
                continue
            colour = self.track_colour(track.id)
            painter.setPen(QPen(colour, 1.0))
            paper = QColor(PAPER_COLOUR)
            paper.setAlphaF(0.6)  # (what it covers still shows through)
            painter.setBrush(paper)
            painter.drawRoundedRect(box, 4.0, 4.0)
            painter.setBrush(Qt.BrushStyle.NoBrush)
            pose = result.at(self.other_local_time(track))[0]
            inner = box.adjusted(6.0, metrics.height() + 4.0, -6.0, -6.0)
            xy = fit_skeleton(pose, projection, self._capture_box(track), inner).tolist()
            parents = [j.parent for j in track.motion.bvh.joints]
            painter.setPen(QPen(colour, 2.0, *TICK_PEN))
            painter.drawLines([QLineF(*xy[p], *xy[j]) for j, p in enumerate(parents) if p >= 0])
            painter.setPen(colour)
            name = metrics.elidedText(track.name, Qt.TextElideMode.ElideRight, box.width() - 10)
            painter.drawText(QPointF(box.left() + 5, box.top() + 2 + metrics.ascent()), name)

    def other_tracks(self) -> list:
        """The shown tracks but the current one, bottom of the stack first, that draw as a path
        on the sheet."""
        current = self.doc.current_id
        return [
            t
            for t in self.doc.shown_tracks()
            if t.id != current and t.motion.spec.draws_path and t.motion.trajectory.dim >= 2
        ]

    def track_colour(self, track_id: str) -> QColor:
        """A track's own colour (the current track's are the original's blue and the result's
        orange; the others keep theirs: `Document.track_colour`)."""
        return qcolor(self.doc.track_colour(track_id))

    def _track_result_changed(self, track_id: str) -> None:
        if track_id != self.doc.current_id:
            self.invalidate()

    def _draw_other_paths(self, painter: QPainter) -> None:
        for track_id, traj, pen in self._other_path_pens():
            self._draw_path(painter, track_id, traj, pen)

    def _other_path_pens(self) -> list[tuple[str, Trajectory, QPen]]:
        """The other tracks' paths the base layer draws: (track id, trajectory, pen)."""
        if not self.show_path:
            return []
        out = []
        for track in self.other_tracks():
            colour = QColor(self.track_colour(track.id))
            colour.setAlphaF(0.45)
            out.append((track.id, track.motion.trajectory, QPen(colour, 2.0, *PATH_PEN)))
        return out

    def _path_pens(self) -> list[tuple[str, Trajectory, QPen]]:
        """Every path the base layer draws (the other tracks', then the current one's)."""
        doc = self.doc
        out = self._other_path_pens()
        drawn = doc.motion is not None and self.draws_path and self.show_path
        if drawn and not (self.keyframe_mode and self._drag_keys is not None):
            out.append((doc.current_id, doc.original, _current_path_pen()))
        return out

    def _path_view(self, pen: QPen) -> tuple:
        """What a path's layer depends on besides its trajectory: the view and the pen."""
        return (
            self.sheet_rect(),
            self.width(),
            self.height(),
            self.devicePixelRatioF(),
            pen.color().rgb(),
            pen.widthF(),
        )

    def _kept_path(self, track_id: str, traj: Trajectory, view: tuple) -> tuple | None:
        """The layer kept for a track's path when it was stroked for ``traj`` and ``view``."""
        known = self._path_layers.get(track_id)
        return known if known is not None and known[0] is traj and known[1] == view else None

    def _draw_path(self, painter: QPainter, track_id: str, traj: Trajectory, pen: QPen) -> None:
        """A track's path, stroked with ``pen`` on a layer kept per track, trajectory, view and
        pen (its alpha, and the painter's opacity, are the layer's opacity)."""
        view = self._path_view(pen)
        known = self._kept_path(track_id, traj, view)
        if known is None:
            self.path_strokes += 1
            known = (traj, view, self._polyline(traj.points).layer(painter, pen))
            self._path_layers[track_id] = known
        draw_layer(painter, known[2], pen.color().alphaF())

    def _stroke_at_rest(self) -> None:
        """The view rests (or has moved for `VIEW_REFRESH_MS`): the paths it needs are stroked
        off the GUI thread (tens of ms each on long motions); when they have landed the view
        is drawn afresh, or, still moving, drawn afresh where it was to move on from."""
        if self._preview is None:
            return
        wanted = []
        for track_id, traj, pen in self._path_pens():
            view = self._path_view(pen)
            if self._kept_path(track_id, traj, view) is None:
                wanted.append((track_id, traj, view, pen))
        if not wanted:
            self.settle_view()
            return
        sheet, scale = self.sheet_rect(), self.scale()
        size, ratio = (float(self.width()), float(self.height())), self.devicePixelRatioF()
        where = (self.zoom, QPointF(self.pan), self.width(), self.height())

        def stroke(_report, cancelled) -> tuple | None:
            out = []
            for track_id, traj, view, pen in wanted:
                if cancelled():
                    return None
                points = traj.points
                line = Polyline(
                    sheet.left() + points[:, 0] * scale, sheet.top() + points[:, 1] * scale
                )
                out.append((track_id, traj, view, line.layer_for(pen, size, ratio)))
            return where, out

        self._stroke_job.submit(stroke, self._strokes_landed)

    def _strokes_landed(self, landed: tuple | None) -> None:
        if landed is None:
            return
        where, layers = landed
        for track_id, traj, view, layer in layers:
            self.path_strokes += 1
            self.strokes_landed += 1
            self._path_layers[track_id] = (traj, view, layer)
        if self._preview is None:
            return
        if not self._view_rest.isActive():  # at rest: drawn afresh (or stroked again first)
            self._stroke_at_rest()
        elif where[2:] == (self.width(), self.height()):
            self._preview_from(where[0], where[1])
            self._view_refresh.start()

    def _preview_from(self, zoom: float, pan: QPointF) -> None:
        """While the view moves on: draw it afresh where it was at zoom ``zoom`` and pan
        ``pan`` (its paths have just been stroked there), to show moved and scaled from now."""
        moving_to = (self.zoom, QPointF(self.pan))
        preview = self._preview
        self.zoom, self.pan = zoom, QPointF(pan)
        self._sheet = None
        self.invalidate()
        self._base_layer()
        fresh = self._last_drawing()
        self.zoom, self.pan = moving_to
        self._sheet = None
        self.invalidate()
        self._preview = fresh or preview

    def other_sprite(self, track) -> tuple[FloatArray, float] | None:
        """Where another track's result sprite is at the playhead (its own time: the playhead
        less its offset, held at its first and last pose outside it), and its angle (degrees
        clockwise: `Document.pose`)."""
        result = self.doc.track_result(track.id)
        if result is None:
            return None
        local = self.other_local_time(track)
        pose = result.at(local)[0]
        shape = self.doc.pose(track.id, local)
        return pose, float(np.degrees(shape.angle[0])) if shape is not None else 0.0

    def other_local_time(self, track) -> float:
        """Another track's own time at the playhead (held at its first and last pose), s."""
        result = self.doc.track_result(track.id)
        traj = track.motion.trajectory
        end = result.end if result is not None else traj.end
        return float(np.clip(self.doc.playhead - track.offset, traj.start, end))

    def _under_layer(self) -> QPixmap | None:
        """The base layer with the other tracks' sprites at the playhead drawn on it, kept while
        the playhead, the view and the other tracks' results stay (a change of the current
        track redraws only its own drawing); None while the playhead moves from paint to paint
        (playback, a scrub), when they are drawn straight onto the canvas instead."""
        base = self._base_layer()
        others = self.other_tracks() + self.other_captures()
        if not others:
            return base
        playhead = self.doc.playhead
        still, self._last_playhead = playhead == self._last_playhead, playhead
        parts = (base, *others, *(self.doc.track_result(t.id) for t in others))
        known = self._under
        if known is not None and known[1] == playhead and _same_objects(known[0], parts):
            return known[2]
        if not still:
            self._under = None
            return None
        pixmap = QPixmap(base)
        painter = QPainter(pixmap)
        painter.setRenderHint(QPainter.RenderHint.Antialiasing)
        self._draw_other_sprites(painter)
        painter.end()
        self._under = (parts, playhead, pixmap)
        return pixmap

    def _draw_other_sprites(self, painter: QPainter, avoid: bool = True) -> None:
        """The other tracks' rings, pictures and names at the playhead; ``avoid``: each name
        where it covers no sprite or other name (else, while the playhead moves, only inside
        the canvas: names that hopped from side to side as sprites passed, at a cost a frame)."""
        others, captures = self.other_tracks(), self.other_captures()
        if not (others or captures):
            return
        self.other_sprite_draws += 1
        font = self._name_font()
        painter.save()  # (the names' font is theirs: the legend drawn after keeps its own)
        try:
            painter.setFont(font)
            self._draw_other_sprites_with(painter, others, font, avoid)
            if captures:
                self._draw_other_captures(painter, font)
        finally:
            painter.restore()

    def _name_font(self) -> QFont:
        """The other tracks' names beside their sprites."""
        font = QFont(self.font())
        font.setPointSizeF(max(font.pointSizeF() * 0.85, 7.0))
        return font

    def _draw_other_sprites_with(
        self, painter: QPainter, others, font: QFont, avoid: bool = True
    ) -> None:
        doc = self.doc
        # what every track's sprite reads of the view, found once a paint
        sheet, scale = self.sheet_rect(), self.scale()
        look_of = (font.key(), self.devicePixelRatioF())
        metrics = QFontMetricsF(font)
        sprites = []  # (track, centre, size, angle, matrix)
        for track in others:
            result = doc.track_result(track.id)
            if result is None:
                continue
            # as `other_sprite` and `sprite_matrix`, with one lookup of each a frame
            traj = track.motion.trajectory
            local = min(max(doc.playhead - track.offset, traj.start), result.end)
            pose = result.at(local)[0]
            deformation = doc.deformation(track.id)
            angle, matrix = 0.0, None
            if deformation is not None:
                shape = deformation.at(local)
                angle = float(np.degrees(shape.angle[0]))
                if not deformation.identity:
                    matrix = shape.matrix()[0]
            size = self.sprite_size(track, scale)
            centre = QPointF(sheet.left() + pose[0] * scale, sheet.top() + pose[1] * scale)
            sprites.append((track, centre, size, angle, matrix))
        # each name beside its ring where it covers no sprite and no name placed before it,
        # inside the canvas (right and above first; cut at the edge, "stroke 3" read "stroke")
        taken: list[QRectF] = []
        if avoid:
            centres = [(c, s) for _, c, s, _, _ in sprites]
            own = self.sprite_size(doc.track, scale) if doc.track is not None else 0.0
            for pose in self.sprite_poses() or ():
                centres.append((self.to_widget(float(pose[0]), float(pose[1])), own))
            taken = [QRectF(c.x() - s, c.y() - s, 2 * s, 2 * s) for c, s in centres]
        view = QRectF(self.rect())
        for track, centre, size, angle, matrix in sprites:
            half = size * 0.58 + RING_MARGIN  # (the ring's half width, as `_ring` draws it)
            width = metrics.horizontalAdvance(shown_name(track.name, metrics))
            corner = place_name(centre, half, width, metrics, taken, view)
            if avoid:
                taken.append(name_box(centre, half, width, metrics, corner))
            if STAMP_OTHERS and matrix is None and angle == 0.0:  # ring, picture, name: one copy
                stamp, at = self._other_stamp(track, size, font, look_of, corner)
                painter.drawPixmap(centre + at, stamp)
                continue
            colour = self.track_colour(track.id)
            self._draw_other(painter, track, centre, size, colour, angle, matrix, corner)

    def _draw_other(
        self,
        painter: QPainter,
        track,
        centre: QPointF,
        size: float,
        colour,
        angle,
        matrix,
        corner: int = 0,
    ) -> None:
        """Another track's ring, picture and name at ``centre`` (widget px); the name at
        ``corner`` of the ring (`NAME_CORNERS`)."""
        half = self._draw_ring(painter, centre, colour, size * 0.58, matrix)
        self.sprite_of(track).draw(painter, centre, size, angle, matrix, track.look.anchor)
        painter.setPen(colour)
        metrics = QFontMetricsF(painter.font())
        name = shown_name(track.name, metrics)
        box = name_box(centre, half, metrics.horizontalAdvance(name), metrics, corner)
        painter.drawText(QPointF(box.left(), box.top() + metrics.ascent()), name)

    def _other_stamp(self, track, size: float, font: QFont, look_of: tuple, corner: int = 0):
        """Another track's ring, picture and name drawn once on a pixmap (while it neither
        turns nor deforms), and where its corner is from the sprite's centre (px): a playback
        frame copies it instead of drawing the three (≈ 0.3 ms a track a frame). Kept per
        track, colour, size, font and pixel ratio (``look_of``)."""
        colour = self.track_colour(track.id)
        known = self._other_stamps.get(track.id)
        look = (colour.rgba(), size, look_of, corner)
        if known is not None and known[0] is track and known[1] == look:
            return known[2], known[3]
        ratio = look_of[1]
        half = self._ring(colour, size * 0.58).width() / ratio / 2
        metrics = QFontMetricsF(font)
        width = metrics.horizontalAdvance(shown_name(track.name, metrics))
        text = name_box(QPointF(0, 0), half, width, metrics, corner)
        bounds = QRectF(-half - 2, -half - 2, 2 * half + 4, 2 * half + 4)
        bounds = bounds.united(QRectF(-size, -size, 2 * size, 2 * size))  # any anchor
        bounds = bounds.united(text.adjusted(-2, -2, 2, 2))
        bounds = QRectF(bounds.toAlignedRect())
        pixmap = QPixmap(round(bounds.width() * ratio), round(bounds.height() * ratio))
        pixmap.setDevicePixelRatio(ratio)
        pixmap.fill(Qt.GlobalColor.transparent)
        painter = QPainter(pixmap)
        painter.setRenderHint(QPainter.RenderHint.Antialiasing)
        painter.setFont(font)
        self._draw_other(painter, track, -bounds.topLeft(), size, colour, 0.0, None, corner)
        painter.end()
        if len(self._other_stamps) > 64:
            self._other_stamps.clear()
        self._other_stamps[track.id] = (
            track,
            look,
            pixmap,
            bounds.topLeft(),
        )
        return pixmap, bounds.topLeft()

    def background_image(self) -> QImage | None:
        """The scene's reference image (None without one, or when its file cannot be read)."""
        background = self.doc.scene.background
        if background is None:
            return None
        path = background["path"]
        if self._background is None or self._background[0] != path:
            image = QImage(path)
            if image.isNull() and self.doc.path is not None:  # next to the scene's file
                from pathlib import Path

                image = QImage(str(self.doc.path.parent / Path(path).name))
            self._background = (path, None if image.isNull() else image)
        return self._background[1]

    def _draw_background(self, painter: QPainter) -> None:
        image = self.background_image()
        if image is None:
            return
        b = self.doc.scene.background
        top_left = self.to_widget(b["x"], b["y"])
        s = self.scale() * b["scale"]
        painter.save()
        painter.setOpacity(b["opacity"])
        painter.drawImage(
            QRectF(top_left.x(), top_left.y(), image.width() * s, image.height() * s), image
        )
        painter.restore()

    # -- sprites -------------------------------------------------------------------------------
    @property
    def sprite(self) -> Sprite:
        """The current track's picture (`sprite_of`)."""
        track = self.doc.track
        return self.sprite_of(track) if track is not None else self.builtin_sprite

    def sprite_of(self, track) -> Sprite:
        """A track's picture: its look's file (found as named, else beside the scene's file),
        or the built-in sprite without one or when it cannot be read."""
        name = track.look.sprite
        if name is None:
            return self.builtin_sprite
        if name not in self._sprites:
            from pathlib import Path

            picture = None
            candidates = [Path(name)]
            if self.doc.path is not None:
                candidates.append(self.doc.path.parent / Path(name).name)
            for path in candidates:
                if path.is_file():
                    try:
                        picture = Sprite(path, track.look.size)
                        break
                    except HoldframeError:
                        continue
            if len(self._sprites) >= 32:
                self._sprites.clear()
            self._sprites[name] = picture
        return self._sprites[name] or self.builtin_sprite

    def sprite_size(self, track, scale: float | None = None) -> float:
        """How long a track's picture is drawn, widget px: its look's size on the sheet
        (``scale``: the view's, when the caller has it already)."""
        return max(track.look.size * (self.scale() if scale is None else scale), 4.0)

    def sprite_matrix(self, track, local: float) -> FloatArray | None:
        """The linear map of a track's result sprite at its own time ``local`` (s), or None when
        it neither turns nor deforms (`Document.pose`)."""
        deformation = self.doc.deformation(track.id)
        if deformation is None or deformation.identity:
            return None
        return deformation.at(local).matrix()[0]

    def sprite_poses(self) -> tuple[FloatArray, FloatArray] | None:
        """Where the two sprites are at the playhead: (original, result) poses."""
        doc = self.doc
        if doc.original is None or doc.result is None:
            return None
        tau = doc.local_time()
        return doc.original.at(tau)[0], doc.result.at(tau)[0]

    def sprite_angles(self) -> tuple[float, float]:
        """Rotation of the two sprites at the playhead, degrees clockwise: the original's its
        rigid body's own angle, the result's its pose's (`Document.pose`: the body's angle,
        and the direction of travel when its look orients it)."""
        doc = self.doc
        m = doc.motion
        if m is None or doc.result is None:
            return 0.0, 0.0
        tau = doc.local_time()
        original = 0.0
        if m.spec.turns:
            original = float(np.degrees(np.interp(tau, m.trajectory.t, m.rigid["angle"])))
        pose = doc.pose(doc.current_id, tau)
        return original, float(np.degrees(pose.angle[0])) if pose is not None else 0.0

    def _draw_sprites(self, painter: QPainter) -> None:
        poses = self.sprite_poses()
        if poses is None:
            return
        angles = self.sprite_angles()
        track = self.doc.track
        sprite = self.sprite_of(track)
        size = self.sprite_size(track)
        anchor = track.look.anchor
        matrix = self.sprite_matrix(track, self.doc.local_time())
        m = self.doc.motion
        pivot = m.rigid.get("pivot") if m is not None and m.spec.turns else None
        if pivot is not None and len(pivot) == 2:  # a pendulum: its rod and pivot
            hub = self.to_widget(float(pivot[0]), float(pivot[1]))
            for pose, colour, opacity in (
                (poses[0], ORIGINAL_COLOUR, 0.45),
                (poses[1], ROD_COLOUR, 1.0),
            ):
                if colour is ORIGINAL_COLOUR and not self.show_original_sprite:
                    continue
                painter.setOpacity(opacity)
                painter.setPen(QPen(colour, 3.0))
                painter.drawLine(hub, self.to_widget(pose[0], pose[1]))
            painter.setOpacity(1.0)
            painter.setPen(QPen(ROD_COLOUR, 2.0))
            painter.setBrush(PAPER_COLOUR)
            painter.drawEllipse(hub, 6.0, 6.0)
            painter.setBrush(Qt.BrushStyle.NoBrush)
        for pose, angle, colour, opacity, shape in (
            (poses[0], angles[0], ORIGINAL_COLOUR, 0.55, None),
            (poses[1], angles[1], RETIMED_COLOUR, 1.0, matrix),
        ):
            if colour is ORIGINAL_COLOUR and not self.show_original_sprite:
                continue
            centre = self.to_widget(pose[0], pose[1])
            painter.setOpacity(opacity)
            self._draw_ring(painter, centre, colour, size * 0.58, shape)
            sprite.draw(painter, centre, size, angle, shape, anchor)
            painter.setOpacity(1.0)

    def _draw_ring(
        self,
        painter: QPainter,
        centre: QPointF,
        colour: QColor,
        radius: float,
        matrix: FloatArray | None = None,
    ) -> float:
        """The ring around a sprite (squashed with it by ``matrix``); its half width, px."""
        ring = self._ring(colour, radius)
        half = ring.width() / ring.devicePixelRatio() / 2
        if matrix is None:
            painter.drawPixmap(QPointF(centre.x() - half, centre.y() - half), ring)
            return half
        painter.save()
        painter.translate(centre)
        m = matrix
        painter.setTransform(QTransform(m[0, 0], m[1, 0], m[0, 1], m[1, 1], 0, 0), True)
        painter.setRenderHint(QPainter.RenderHint.SmoothPixmapTransform)
        painter.drawPixmap(QPointF(-half, -half), ring)
        painter.restore()
        return half

    def _ring(self, colour: QColor, radius: float) -> QPixmap:
        """The 3-px antialiased ring around a sprite, ``radius`` px, as a pixmap: stroking it
        cost ≈ 0.2 ms a sprite on every paint (each playback frame, each change)."""
        ratio = self.devicePixelRatioF()
        key = (colour.rgba(), round(radius, 2), ratio)
        ring = self._rings.get(key)
        if ring is None:
            side = 2 * (radius + RING_MARGIN)
            ring = QPixmap(round(side * ratio), round(side * ratio))
            ring.setDevicePixelRatio(ratio)
            ring.fill(Qt.GlobalColor.transparent)
            painter = QPainter(ring)
            painter.setRenderHint(QPainter.RenderHint.Antialiasing)
            painter.setPen(QPen(colour, 3.0))
            painter.drawEllipse(QPointF(side / 2, side / 2), radius, radius)
            painter.end()
            if len(self._rings) >= 8:  # sizes change with the window: keep a few
                self._rings.clear()
            self._rings[key] = ring
        return ring

    # -- motion capture ------------------------------------------------------------------------
    def _projection(self) -> tuple[int, int]:
        return (2, 1) if self.side_view else (0, 1)

    def skeleton_layout(self) -> tuple[FloatArray, FloatArray]:
        """(low corner, high corner) of the capture's projected joints over all frames.

        Horizontally relative to the root: the figure stays in its half and is drawn at the size
        of the body, not of the distance it walks (a walk along the view's axis would otherwise
        shrink it to a few pixels at one side); the plots show the root's travel.
        """
        if self._skeleton_box is None:
            self._skeleton_box = skeleton_box(self.doc.original.points, self._projection())
        return self._skeleton_box

    def skeleton_points(self, pose: FloatArray, half: int) -> FloatArray:
        """Widget positions (J × 2) of one pose's joints in the left (0) or right (1) half."""
        sheet = self.sheet_rect()
        box_w, box_h = sheet.width() / 2 - 30, sheet.height() - 90
        left = sheet.left() + half * sheet.width() / 2 + 15
        area = QRectF(left, sheet.bottom() - 40 - box_h, box_w, box_h)
        return fit_skeleton(pose, self._projection(), self.skeleton_layout(), area)

    def _draw_skeletons(self, painter: QPainter) -> None:
        doc = self.doc
        bvh = doc.motion.bvh
        parents = [j.parent for j in bvh.joints]
        sheet = self.sheet_rect()
        tau = doc.local_time()
        for half, pose, colour, label in (
            (0, doc.original.at(tau)[0], ORIGINAL_COLOUR, "original"),
            (1, doc.result.at(tau)[0], RETIMED_COLOUR, "result"),
        ):
            pts = self.skeleton_points(pose, half)
            painter.setPen(QPen(qcolor(theme.GROUND), 2))
            ground = sheet.bottom() - 38
            x0 = sheet.left() + half * sheet.width() / 2 + 10
            painter.drawLine(QPointF(x0, ground), QPointF(x0 + sheet.width() / 2 - 20, ground))
            # one call for all bones (one per bone cost ~1 ms a paint for two skeletons), with
            # flat ends and a round dot on every joint: the same shape as round-capped bones,
            # at a third of their cost
            xy = pts.tolist()  # Python floats: building the lines from numpy scalars is slower
            painter.setPen(QPen(colour, 3.0, *TICK_PEN))
            painter.drawLines([QLineF(*xy[p], *xy[j]) for j, p in enumerate(parents) if p >= 0])
            painter.setPen(QPen(colour, 3.0, *PATH_PEN))
            painter.drawPoints([QPointF(x, y) for x, y in xy])
            painter.setPen(INK_COLOUR)
            painter.drawText(QPointF(x0 + 6, sheet.top() + 20), label)
        view = "side" if self.side_view else "front"
        painter.setPen(qcolor(theme.MUTED))
        painter.drawText(
            QPointF(sheet.left() + 12, sheet.bottom() - 12),
            f"motion capture, {view} view (View ▸ Motion Capture Side View)",
        )

    # -- decorations ---------------------------------------------------------------------------
    def _draw_scene(self, painter: QPainter, segments: list) -> None:
        """The fixed geometry of a physics scene (floor, walls, steps)."""
        painter.save()
        painter.setClipRect(self.sheet_rect())
        painter.setPen(QPen(qcolor(theme.SCENERY), 4.0, *PATH_PEN))
        for seg in segments:
            if len(seg) == 4:
                painter.drawLine(self.to_widget(seg[0], seg[1]), self.to_widget(seg[2], seg[3]))
        painter.restore()

    def _draw_keys(self, painter: QPainter) -> None:
        keys = self.keys()
        font = QFont(self.font())
        font.setPointSizeF(max(font.pointSizeF() * 0.85, 7.0))
        painter.setFont(font)
        for i, k in enumerate(keys):
            c = self.to_widget(*k)
            selected = i == self.selected_key
            painter.setPen(QPen(qcolor(theme.WHITE), 2))
            painter.setBrush(KEY_COLOUR if not selected else RETIMED_COLOUR)
            painter.drawEllipse(c, 7.5, 7.5)
            painter.setPen(qcolor(theme.WHITE))
            painter.drawText(
                QRectF(c.x() - 8, c.y() - 8, 16, 16), Qt.AlignmentFlag.AlignCenter, str(i + 1)
            )
        painter.setBrush(Qt.BrushStyle.NoBrush)

    def _legend_font(self) -> QFont:
        """The legend's font (both its lines)."""
        font = QFont(self.font())
        font.setPointSizeF(max(font.pointSizeF(), 9.0))
        return font

    def _draw_legend(self, painter: QPainter, paper: QRectF) -> None:
        painter.setFont(self._legend_font())
        at = _legend_line(paper, 0)
        x, y = at.x(), at.y()
        if self.doc.motion is not None and self.doc.motion.spec.draws_skeleton:
            return
        for label, colour in LEGEND_SWATCHES:
            painter.setPen(Qt.PenStyle.NoPen)
            painter.setBrush(colour)
            painter.drawEllipse(QPointF(x + 5, y - 4), 5, 5)
            painter.setPen(INK_COLOUR)
            painter.drawText(QPointF(x + 15, y), label)
            x += _swatch_step(painter.fontMetrics(), label)
        painter.setBrush(Qt.BrushStyle.NoBrush)
        painter.setPen(qcolor(theme.MUTED))
        painter.drawText(QPointF(x, y), self._ticks_legend())

    def _ticks_legend(self) -> str:
        return f"ticks: one per frame at {self.doc.chart_fps:g} fps"

    def label_room(self) -> LabelRoom:
        """Where hold labels may go: on the canvas, off its two legend lines (`_draw_legend`
        and the markers' `draw_marker_legend`)."""
        paper = self.paper_rect()
        font = self._legend_font()
        metrics = QFontMetrics(font)
        at = _legend_line(paper, 0)
        width = sum(_swatch_step(metrics, label) for label, _ in LEGEND_SWATCHES)
        width += metrics.horizontalAdvance(self._ticks_legend())
        first = (at.x(), at.y() - metrics.ascent(), at.x() + width, at.y() + metrics.descent())
        inserted = bool(self.doc.timing.inserted)
        second = marker_legend_box(font, inserted, _legend_line(paper, 1))
        return LabelRoom(self.width(), self.height(), (first, second))

    def _draw_hint(self, painter: QPainter, paper: QRectF, text: str | None = None) -> None:
        if text is None:
            text = (
                "Click to place keyframes; drag a key to move it."
                if self.keyframe_mode
                else "Press and drag to draw a motion.\nPause while dragging to make a hold."
            )
        painter.setPen(qcolor(theme.HINT))
        font = QFont(self.font())
        font.setPointSizeF(font.pointSizeF() * 1.4)
        painter.setFont(font)
        painter.drawText(paper, Qt.AlignmentFlag.AlignCenter, text)

    def _draw_caption(self, painter: QPainter, text: str, paper: QRectF) -> None:
        painter.setPen(qcolor(theme.HINT))
        painter.drawText(
            paper.adjusted(12, 8, -12, -8),
            Qt.AlignmentFlag.AlignTop | Qt.AlignmentFlag.AlignLeft,
            text,
        )
