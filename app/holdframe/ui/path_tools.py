"""Path mode and Perform on the canvas (issue 19): fix a drawn path, act out its timing.

* **Path mode** (Edit ▸ Path Mode, P): *Pull* — press on the path and drag: the point moves
  with the pointer and the path around it follows with a soft falloff whose radius is shown (a
  ring, and the stretch it reaches drawn thicker); *Redraw* — draw over a stretch of the path,
  starting and ending near it: the new shape replaces that stretch, its timing kept by arc
  length; *Smooth* (the bar's button) smooths the whole path with the radius. Holds, the ends
  and every timestamp stay (`core.path_edit`).
* **Perform** (Edit ▸ Perform…, Shift+P): the next drag, roughly along the path from its start
  to its end, gives the track its timing (`core.perform`); pause to hold. It is kept as a take.
  A capture is performed along its root's path seen from above, drawn over the stick figures
  while Perform waits.

`PathTools` takes the canvas's left-button mouse and pen events while one of them is on (an
event filter: the canvas itself is not changed), and draws over it on a transparent overlay:
the radius, the ink of a redraw or a take, and the ghost of another take beside the active one
(the takes panel's Ghost). Every edit goes to the document as one undoable step; a drag is
filtered live. `PathToolBar` holds the tool, the radius, Smooth, Perform, the capture speed and
pressure emphasis.
"""

from __future__ import annotations

import numpy as np
from PySide6.QtCore import QEvent, QObject, QPointF, Qt, Signal
from PySide6.QtGui import QColor, QFont, QMouseEvent, QPainter, QPen, QTabletEvent
from PySide6.QtWidgets import (
    QButtonGroup,
    QCheckBox,
    QComboBox,
    QHBoxLayout,
    QLabel,
    QPushButton,
    QSpinBox,
    QToolButton,
    QWidget,
)

from holdframe.core.errors import HoldframeError
from holdframe.core.limits import MAX_PATH_RADIUS
from holdframe.core.path_edit import OffPath, arc_lengths, closest_on_path, falloff
from holdframe.core.trajectory import from_events
from holdframe.scene.model import CAPTURE_SPEEDS
from holdframe.ui import theme
from holdframe.ui.theme import qcolor

PULL, REDRAW = "pull", "redraw"
#: The radius a Path mode starts with, sheet px.
DEFAULT_RADIUS = 60
#: How close (widget px) a press must be to the path to pull it, and a redraw to start and end.
PICK_PX = 14.0
REDRAW_REACH_PX = 24.0
#: How much pressure emphasis the bar's check box asks for (`core.perform`).
EMPHASIS = 1.0
SPEED_LABELS = {0.25: "¼×", 0.5: "½×", 1.0: "1×", 2.0: "2×", 4.0: "4×"}


class _Ink:
    """One drag's events: timestamps (s), sheet positions (px) and pen pressure."""

    def __init__(self) -> None:
        self.times: list[float] = []
        self.points: list[tuple[float, float]] = []
        self.pressure: list[float] = []
        self.pen = False

    def add(self, timestamp_ms: int, pos: QPointF, pressure: float = 1.0) -> None:
        self.times.append(timestamp_ms / 1000.0)
        self.points.append((pos.x(), pos.y()))
        self.pressure.append(pressure)


class _Overlay(QWidget):
    """A transparent layer over the canvas that the tools draw on (mouse events pass through)."""

    def __init__(self, tools: PathTools) -> None:
        super().__init__(tools.canvas)
        self.tools = tools
        self.setAttribute(Qt.WidgetAttribute.WA_TransparentForMouseEvents)
        self.setAttribute(Qt.WidgetAttribute.WA_NoSystemBackground)
        self.setGeometry(tools.canvas.rect())
        self.show()

    def paintEvent(self, _event) -> None:
        painter = QPainter(self)
        painter.setRenderHint(QPainter.RenderHint.Antialiasing)
        self.tools.paint(painter)
        painter.end()


#: A take covering less of the path than this share is said to be stretched over all of it.
TAKE_COVER_SAID = 0.95


class PathTools(QObject):
    """Path mode and Perform for one canvas (see the module).

    Signals:
        pathModeChanged(bool): Path mode was turned on or off.
        performingChanged(bool): the canvas waits for (or stopped waiting for) a take.
        message(str): something to say in the status bar (an edit that could not be made).
    """

    pathModeChanged = Signal(bool)
    performingChanged = Signal(bool)
    toolChanged = Signal(str)
    message = Signal(str)

    def __init__(self, canvas) -> None:
        super().__init__(canvas)
        self.canvas = canvas
        self.doc = canvas.doc
        self.path_mode = False
        self.performing = False
        self.tool = PULL
        self.radius = float(DEFAULT_RADIUS)
        self.emphasis = 0.0
        self._drag: tuple | None = None  # (motion at the press, s0, press point)
        self._ink: _Ink | None = None
        self._hover: QPointF | None = None
        self.overlay = _Overlay(self)
        canvas.installEventFilter(self)
        canvas.keyframeModeChanged.connect(lambda on: on and self.leave())
        canvas.retimeModeChanged.connect(lambda on: on and self.leave())
        self.doc.replaced.connect(self.leave)  # (a new or opened document ends them)
        # the overlay is repainted with the canvas (it lies over it); only what the canvas
        # does not draw asks for a paint of its own (each repaints the canvas under it too)
        self.doc.ghostChanged.connect(self.overlay.update)

    # -- modes ---------------------------------------------------------------------------------
    def set_path_mode(self, on: bool) -> None:
        on = bool(on)
        if on:
            self.set_performing(False)
            self.canvas.set_keyframe_mode(False)
            self.canvas.set_retime_mode(False)
        if on != self.path_mode:
            self.path_mode = on
            self._drag = self._ink = None
            self.canvas.setCursor(Qt.CursorShape.CrossCursor)
            self.pathModeChanged.emit(on)
        self.overlay.update()

    def set_tool(self, tool: str) -> None:
        if tool not in (PULL, REDRAW):
            raise HoldframeError(f"unknown path tool {tool!r}")
        self.tool = tool
        self.toolChanged.emit(tool)
        self.overlay.update()

    def set_radius(self, radius: float) -> None:
        """The pull's falloff and the smoothing's reach, sheet px."""
        self.radius = float(min(max(radius, 1.0), MAX_PATH_RADIUS))
        self.overlay.update()

    def set_performing(self, on: bool) -> None:
        """Wait for a take: the next drag on the canvas performs the current track."""
        on = bool(on)
        if on:
            if self.doc.track is None:
                self.message.emit("Perform: draw or open a motion first")
                on = False
            elif not (self._has_path() or self._root_map() is not None):
                self.message.emit("Perform: this track has no path to act along")
                on = False
        if on and self.path_mode:
            self.set_path_mode(False)
        if on:
            self.canvas.set_keyframe_mode(False)
            self.canvas.set_retime_mode(False)
        if on != self.performing:
            self.performing = on
            self._ink = None
            self.performingChanged.emit(on)
        self.overlay.update()

    def leave(self) -> None:
        """End Path mode and Perform (another mode, or another document)."""
        self.set_performing(False)
        self.set_path_mode(False)

    def escape(self) -> None:
        """Esc: drop the stroke or take in progress, else end Perform, else Path mode."""
        if self._ink is not None or self._drag is not None:
            self._ink = self._drag = None
        elif self.performing:
            self.set_performing(False)
        else:
            self.set_path_mode(False)
        self.overlay.update()

    def smooth(self) -> None:
        """Smooth the current track's path with the radius (one undo step)."""
        dropped = []
        if self._try(lambda: dropped.append(self.doc.smooth_path(self.radius))):
            self.message.emit(
                f"Smoothed the path within {self.radius:g} px: its timing stays"
                + _let_go(dropped[0])
            )

    @property
    def active(self) -> bool:
        return self.path_mode or self.performing

    def _has_path(self) -> bool:
        m = self.doc.motion
        return m is not None and m.spec.draws_path and m.trajectory.dim >= 2

    def _try(self, edit) -> bool:
        try:
            edit()
        except HoldframeError as exc:
            self.message.emit(str(exc))
            return False
        return True

    def _sheet(self, pos: QPointF) -> QPointF:
        return self.canvas.to_scene(pos)

    def _root_map(self) -> tuple[np.ndarray, np.ndarray, float] | None:
        """For a capture: its root's ground path (x, z, seen from above) laid over the sheet,
        as (root path, low corner, sheet px per capture unit); None for other kinds."""
        m = self.doc.motion
        if m is None or not m.spec.draws_skeleton:
            return None
        d = m.trajectory.dim
        root = m.trajectory.points[:, [d - 3, d - 1]]
        low, high = root.min(axis=0), root.max(axis=0)
        span = float(np.max(high - low))
        if span <= 0:
            return None
        from holdframe.ui.canvas import SHEET_HEIGHT, SHEET_WIDTH

        k = 0.8 * min(SHEET_WIDTH, SHEET_HEIGHT) / span
        centre = (low + high) / 2
        corner = centre - np.array([SHEET_WIDTH, SHEET_HEIGHT]) / 2 / k
        return root, corner, k

    def _path_xy(self):
        m = self.doc.motion
        return m.trajectory.points[:, :2] if self._has_path() else None

    # -- events --------------------------------------------------------------------------------
    def eventFilter(self, watched: QObject, event: QEvent) -> bool:
        kind = event.type()
        if kind == QEvent.Type.Resize:
            self.overlay.setGeometry(self.canvas.rect())
            return False
        if not self.active:
            return False
        if kind == QEvent.Type.KeyPress and event.key() == Qt.Key.Key_Escape:
            self.escape()
            return True
        if isinstance(event, QTabletEvent):
            return self._tablet(event)
        if not isinstance(event, QMouseEvent):
            return False
        if kind == QEvent.Type.MouseButtonPress:
            if event.button() != Qt.MouseButton.LeftButton:
                return False  # the middle button still pans
            self._press(event.position(), event.timestamp())
            return True
        if kind == QEvent.Type.MouseMove:
            if self.canvas._panning is not None:
                return False
            self._move(event.position(), event.timestamp())
            return True
        if kind == QEvent.Type.MouseButtonRelease and event.button() == Qt.MouseButton.LeftButton:
            self._release(event.position(), event.timestamp())
            return True
        return False

    def _tablet(self, event: QTabletEvent) -> bool:
        kind, pos = event.type(), event.position()
        if kind == QEvent.Type.TabletPress:
            self._press(pos, event.timestamp(), event.pressure(), pen=True)
        elif kind == QEvent.Type.TabletMove:
            self._move(pos, event.timestamp(), event.pressure())
        elif kind == QEvent.Type.TabletRelease:
            self._release(pos, event.timestamp(), event.pressure())
        else:
            return False
        event.accept()  # no mouse events follow
        return True

    def _press(self, pos: QPointF, stamp: int, pressure: float = 1.0, pen: bool = False) -> None:
        if self.performing or (self.path_mode and self.tool == REDRAW):
            if self.path_mode and self._path_xy() is None:
                self.message.emit("Path mode: this track has no path drawn on the canvas")
                return
            self._ink = _Ink()
            self._ink.pen = pen
            self._ink.add(stamp, self._sheet(pos), pressure)
        elif self.path_mode:
            xy = self._path_xy()
            if xy is None:
                self.message.emit("Path mode: this track has no path drawn on the canvas")
                return
            p = self._sheet(pos)
            s0, dist = closest_on_path(xy, (p.x(), p.y()))
            if dist * self.canvas.scale() > PICK_PX:
                self.message.emit("Pull: press on the path and drag it")
                return
            self.doc.seal_edits()
            self._drag = (self.doc.motion, s0, p)
        self.overlay.update()

    def _move(self, pos: QPointF, stamp: int, pressure: float = 1.0) -> None:
        self._hover = QPointF(pos)
        if self._ink is not None:
            self._ink.add(stamp, self._sheet(pos), pressure)
        elif self._drag is not None and self._pull(pos) is None:
            self._drag = None
        self.overlay.update()

    def _pull(self, pos: QPointF, last: bool = False) -> int | None:
        """Pull the point pressed to ``pos`` (widget px): how many timing edits the pull let
        go (``last``: its release, which lets them go), or None when refused or, on release,
        when the press never moved (a click pulls nothing)."""
        base, s0, start = self._drag
        p = self._sheet(pos)
        delta = (p.x() - start.x(), p.y() - start.y())
        if last and self.doc.motion is base and delta == (0.0, 0.0):
            return None
        dropped: list[int] = []
        pulled = self._try(
            lambda: dropped.append(self.doc.drag_path(base, s0, delta, self.radius, last))
        )
        return dropped[0] if pulled else None

    def _release(self, pos: QPointF, stamp: int, pressure: float = 1.0) -> None:
        ink, self._ink = self._ink, None
        if self._drag is not None:
            base = self._drag[0]
            self._hover = QPointF(pos)
            dropped = self._pull(pos, last=True)
            self._drag = None
            self.doc.seal_edits()
            if self.doc.motion is not base:
                said = _let_go(dropped) if dropped is not None else " (Ctrl+Z undoes)"
                self.message.emit("Pulled the path: its timing stays" + said)
        elif ink is not None:
            ink.add(stamp, self._sheet(pos), pressure)
            if self.performing:
                self._perform(ink)
            else:
                self._redraw(np.asarray(ink.points))
        self.overlay.update()

    def _redraw(self, points: np.ndarray) -> None:
        scale = max(self.canvas.scale(), 1e-9)
        try:
            dropped = self.doc.redraw_path(points, REDRAW_REACH_PX / scale)
        except OffPath as exc:  # (said in the px on screen the hand measures by)
            self.message.emit(
                f"Redraw: {exc.which} the stroke on the path (within {REDRAW_REACH_PX:g} px of "
                f"it on screen; it was {exc.distance * scale:.0f} px away)"
            )
            return
        except HoldframeError as exc:
            self.message.emit(str(exc))
            return
        self.message.emit("Redrew a stretch of the path: its timing stays" + _let_go(dropped))

    def _perform(self, ink: _Ink) -> None:
        if len(set(ink.times)) < 2:
            self.message.emit("Perform: drag along the path (a click is not a take)")
            return
        points = np.asarray(ink.points)
        laid = self._root_map()
        if laid is not None and not self._has_path():  # a capture: back into its units
            points = points / laid[2] + laid[1]
        data = np.c_[points, np.asarray(ink.pressure)]
        events = from_events(ink.times, data)  # a pause is kept as a repeated pose: a hold
        take = type(events)(events.t, events.points[:, :2])
        pressure = events.points[:, 2] if ink.pen else None
        emphasis = self.emphasis if ink.pen else 0.0
        covered: list[float] = []
        edited = not self.doc.timing.empty  # (the edits of the take shown stay with it)
        if self._try(lambda: covered.append(self.doc.perform(take, pressure, emphasis))):
            self.set_performing(False)
            said = f"Performed: a take of {take.duration * self.doc.capture_speed:.2f} s"
            if covered[0] < TAKE_COVER_SAID:  # (said: the take was stretched to the whole path)
                said += f"; it covered {100 * covered[0]:.0f} % of the path, stretched to all of it"
            if edited and self.doc.timing.empty:
                said += "; the timing edits stay with the take before it (Takes)"
            self.message.emit(said)

    # -- drawing -------------------------------------------------------------------------------
    def paint(self, painter: QPainter) -> None:
        """Draw the tools over the canvas (widget px)."""
        canvas = self.canvas
        self._paint_ghost(painter)
        if self.performing:
            self._paint_root(painter)
        if self.path_mode and self.tool == PULL:
            self._paint_pull(painter)
        if self._ink is not None and len(self._ink.points) > 1:
            colour = qcolor(theme.RESULT if self.performing else theme.INK)
            painter.setPen(
                QPen(
                    colour, 2.5, Qt.PenStyle.DashLine if self.performing else Qt.PenStyle.SolidLine
                )
            )
            pts = np.asarray(self._ink.points)
            painter.drawPolyline([canvas.to_widget(x, y) for x, y in pts.tolist()])
        text = self.caption()
        if text:
            painter.setPen(qcolor(theme.HINT))
            rect = canvas.paper_rect().adjusted(12, 0, -12, -8)
            painter.drawText(rect, Qt.AlignmentFlag.AlignBottom | Qt.AlignmentFlag.AlignLeft, text)

    def caption(self) -> str:
        """What the canvas says about the tool on (empty when none is)."""
        speed = SPEED_LABELS.get(self.doc.capture_speed, "")
        if self.performing:
            return (
                f"Perform at {speed}: drag roughly along the path from its start to its end; "
                "pause to hold (Esc cancels)"
            )
        if not self.path_mode:
            return ""
        if self.tool == PULL:
            return (
                f"Path mode · Pull: drag the path (falloff {self.radius:g} px); Smooth in the bar"
            )
        return "Path mode · Redraw: draw over a stretch, from the path to the path"

    def _paint_root(self, painter: QPainter) -> None:
        """A capture's root path from above, over the stick figures, to act along."""
        laid = self._root_map()
        if laid is None or self._has_path():
            return
        root, corner, k = laid
        sheet = (root - corner) * k
        colour = QColor(qcolor(theme.PATH))
        painter.setPen(QPen(colour, 4.0, Qt.PenStyle.SolidLine, Qt.PenCapStyle.RoundCap))
        painter.drawPolyline([self.canvas.to_widget(x, y) for x, y in sheet[::2].tolist()])
        painter.setBrush(qcolor(theme.ORIGINAL))
        painter.drawEllipse(self.canvas.to_widget(*sheet[0]), 6.0, 6.0)
        painter.setBrush(Qt.BrushStyle.NoBrush)
        painter.setPen(qcolor(theme.MUTED))
        start = self.canvas.to_widget(*sheet[0])
        painter.drawText(QPointF(start.x() + 9, start.y() - 9), "root path from above: start")

    def _paint_pull(self, painter: QPainter) -> None:
        canvas = self.canvas
        xy = self._path_xy()
        if xy is None:
            return
        s = arc_lengths(xy)
        if self._drag is not None:
            base, s0, _start = self._drag
            # s0 is an arc length of the path the drag began on: the pulled stretch and the
            # point held are found there, and drawn where they are now (they stayed behind,
            # found on the pulled path, until the release)
            before = base.trajectory.points[:, :2]
            if len(before) == len(xy):
                s = arc_lengths(before)
        elif self._hover is not None:
            p = self._sheet(self._hover)
            s0, dist = closest_on_path(xy, (p.x(), p.y()))
            if dist * canvas.scale() > 4 * PICK_PX:
                return
        else:
            return
        reach = falloff(np.abs(s - s0), self.radius) > 0
        colour = QColor(qcolor(theme.KEY))
        colour.setAlphaF(0.55)
        painter.setPen(QPen(colour, 6.0, Qt.PenStyle.SolidLine, Qt.PenCapStyle.RoundCap))
        if reach.sum() >= 2:
            painter.drawPolyline([canvas.to_widget(x, y) for x, y in xy[reach].tolist()])
        centre = canvas.to_widget(
            float(np.interp(s0, s, xy[:, 0])), float(np.interp(s0, s, xy[:, 1]))
        )
        r = self.radius * canvas.scale()
        painter.setPen(QPen(qcolor(theme.KEY), 1.5, Qt.PenStyle.DashLine))
        painter.drawEllipse(centre, r, r)
        painter.setBrush(qcolor(theme.KEY))
        painter.drawEllipse(centre, 4.0, 4.0)
        painter.setBrush(Qt.BrushStyle.NoBrush)

    def _paint_ghost(self, painter: QPainter) -> None:
        ghost = self.doc.ghost()
        if ghost is None or not self._has_path():
            return
        index, result = ghost
        track = self.doc.track
        take = track.takes[index]
        traj = take.motion.trajectory
        local = float(np.clip(self.doc.local_time(), traj.start, traj.end))
        pose = result.at(local)[0]
        centre = self.canvas.to_widget(pose[0], pose[1])
        colour = QColor(qcolor(theme.GHOST))
        colour.setAlphaF(0.8)
        painter.setPen(QPen(colour, 3.0, Qt.PenStyle.DashLine))
        radius = self.canvas.sprite.size * 0.58 * min(max(self.canvas.scale(), 0.6), 1.6)
        painter.drawEllipse(centre, radius, radius)
        font = QFont(self.canvas.font())
        font.setPointSizeF(max(font.pointSizeF() * 0.85, 7.0))
        painter.setFont(font)
        painter.drawText(QPointF(centre.x() + radius + 3, centre.y() + radius), f"take {index + 1}")


class PathToolBar(QWidget):
    """The Path mode's tools, Perform and the capture speed, in one row."""

    def __init__(self, tools: PathTools, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.tools = tools
        doc = tools.doc
        row = QHBoxLayout(self)
        row.setContentsMargins(4, 0, 4, 0)
        self.path_button = QToolButton()
        self.path_button.setText("Path")
        self.path_button.setCheckable(True)
        self.path_button.setToolTip("Path mode (P): pull, redraw or smooth the drawn path")
        self.path_button.toggled.connect(tools.set_path_mode)
        tools.pathModeChanged.connect(self.path_button.setChecked)
        row.addWidget(self.path_button)
        self.group = QButtonGroup(self)
        self.tool_buttons: dict[str, QToolButton] = {}
        for tool, label, tip in (
            (PULL, "Pull", "Drag a point of the path; the path around it follows"),
            (REDRAW, "Redraw", "Draw over a stretch of the path, from the path to the path"),
        ):
            b = QToolButton()
            b.setText(label)
            b.setCheckable(True)
            b.setChecked(tool == tools.tool)
            b.setToolTip(tip)
            b.clicked.connect(lambda _=False, tool=tool: self._pick(tool))
            self.group.addButton(b)
            self.tool_buttons[tool] = b
            row.addWidget(b)
        row.addWidget(QLabel("radius"))
        self.radius = QSpinBox()
        self.radius.setRange(1, int(MAX_PATH_RADIUS))
        self.radius.setSuffix(" px")
        self.radius.setValue(int(tools.radius))
        self.radius.setToolTip("The pull's falloff and the smoothing's reach, sheet px")
        self.radius.valueChanged.connect(tools.set_radius)
        row.addWidget(self.radius)
        self.smooth_button = QPushButton("Smooth")
        self.smooth_button.setToolTip("Smooth the whole path with the radius (holds and ends stay)")
        self.smooth_button.clicked.connect(tools.smooth)
        row.addWidget(self.smooth_button)
        row.addSpacing(12)
        self.perform_button = QPushButton("Perform")
        self.perform_button.setCheckable(True)
        self.perform_button.setToolTip(
            "Perform (Shift+P): then drag roughly along the path; its timing becomes the "
            "motion's, kept as a take"
        )
        self.perform_button.toggled.connect(tools.set_performing)
        tools.performingChanged.connect(self.perform_button.setChecked)
        row.addWidget(self.perform_button)
        row.addWidget(QLabel("capture"))
        self.speed = QComboBox()
        for value in CAPTURE_SPEEDS:
            self.speed.addItem(SPEED_LABELS[value], value)
        self.speed.setCurrentIndex(CAPTURE_SPEEDS.index(doc.capture_speed))
        self.speed.setToolTip(
            "Record and perform at this speed: at ¼× a slow drag makes a motion four times "
            "faster (played at 1×)"
        )
        self.speed.currentIndexChanged.connect(
            lambda i: doc.set_capture_speed(self.speed.itemData(i))
        )
        doc.captureSpeedChanged.connect(
            lambda v: self.speed.setCurrentIndex(CAPTURE_SPEEDS.index(v))
        )
        row.addWidget(self.speed)
        self.emphasis = QCheckBox("Pressure holds")
        self.emphasis.setToolTip("A pen pressed harder while it pauses makes the hold longer")
        self.emphasis.toggled.connect(
            lambda on: setattr(tools, "emphasis", EMPHASIS if on else 0.0)
        )
        row.addWidget(self.emphasis)
        row.addStretch(1)

    def _pick(self, tool: str) -> None:
        self.tools.set_tool(tool)
        if not self.tools.path_mode:
            self.tools.set_path_mode(True)


def _let_go(dropped: int) -> str:
    """How a path edit's status message ends: what it did to the timing edits, and the undo."""
    if not dropped:
        return " (Ctrl+Z undoes)"
    edits = "timing edit" if dropped == 1 else "timing edits"
    return (
        f", but for {dropped} {edits} naming a hold or pose the path no longer has: let go "
        "(Ctrl+Z undoes)"
    )
