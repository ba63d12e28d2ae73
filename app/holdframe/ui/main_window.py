"""The editor's main window: canvas, filter panel, player and the tracks around one document."""

from __future__ import annotations

import contextlib
import json
import os
import weakref
from collections.abc import Iterator
from dataclasses import replace
from datetime import datetime
from pathlib import Path

import numpy as np
from PySide6.QtCore import QEvent, QObject, QSize, QStandardPaths, Qt, QTimer, Signal
from PySide6.QtGui import (
    QAction,
    QActionGroup,
    QCloseEvent,
    QDragEnterEvent,
    QDragMoveEvent,
    QDropEvent,
    QKeySequence,
    QShortcut,
)
from PySide6.QtWidgets import (
    QAbstractSlider,
    QAbstractSpinBox,
    QApplication,
    QCheckBox,
    QComboBox,
    QDialog,
    QDialogButtonBox,
    QDockWidget,
    QDoubleSpinBox,
    QFileDialog,
    QGraphicsView,
    QHBoxLayout,
    QLabel,
    QMainWindow,
    QMessageBox,
    QScrollArea,
    QSplitter,
    QVBoxLayout,
    QWidget,
)

from holdframe import io
from holdframe.core.errors import HoldframeError
from holdframe.core.timed_path import (
    load_timed_path,
    parse_json_text,
    read_text,
    write_text_atomic,
)
from holdframe.io.formats import left_out
from holdframe.motion import RIGID, kind_named
from holdframe.resources import asset
from holdframe.snapshot import AUTOSAVE_KEY, autosave_json
from holdframe.sources.physics import rigid_body_info, simulate
from holdframe.ui import theme
from holdframe.ui.autosave import Autosaver, orphaned_autosaves, remove_orphan
from holdframe.ui.canvas import MotionCanvas
from holdframe.ui.dialogs import CompareWindow, SimulateDialog
from holdframe.ui.document import Document, Motion
from holdframe.ui.hold_plots import HoldPlotMarkers
from holdframe.ui.panel import FilterPanel
from holdframe.ui.path_tools import PathToolBar, PathTools
from holdframe.ui.player import SPEEDS, Player
from holdframe.ui.screen import first_size
from holdframe.ui.sprite import Sprite, sprite_file_filter
from holdframe.ui.takes_panel import TakesPanel
from holdframe.ui.timing_chart import TimingChart
from holdframe.ui.timing_panel import STEPPING, TimingPanel
from holdframe.ui.track_timeline import ROW as TIMELINE_ROW
from holdframe.ui.track_timeline import RULER as TIMELINE_RULER
from holdframe.ui.track_timeline import TrackTimeline
from holdframe.ui.tracks_panel import TracksPanel
from holdframe.ui.transport import TransportBar
from holdframe.ui.waiting import wait_for

JSON_FILTER = "Timed paths (*.json);;All files (*)"
AUTOSAVE_SECONDS = 5
MAX_RECENT = 8
#: The tracks box grows to show this many tracks whole (list rows and timeline bars), taking
#: at most this share of the right column from the filter panel (`MainWindow._fit_tracks_box`).
TRACKS_BOX_ROWS = 5
TRACKS_BOX_SHARE = 0.45


@contextlib.contextmanager
def busy_cursor() -> Iterator[None]:
    """Show the wait cursor while something slow (reading a capture, comparing) runs."""
    QApplication.setOverrideCursor(Qt.CursorShape.WaitCursor)
    try:
        yield
    finally:
        QApplication.restoreOverrideCursor()


def default_data_dir() -> Path:
    """Where autosaves and the recent-files list live (``HOLDFRAME_DATA_DIR`` overrides)."""
    override = os.environ.get("HOLDFRAME_DATA_DIR")
    if override:
        return Path(override)
    location = QStandardPaths.writableLocation(QStandardPaths.StandardLocation.AppDataLocation)
    return Path(location or Path.home() / ".holdframe")


def export_target(path: str, chosen: io.Format, formats: list[io.Format]) -> tuple[str, io.Format]:
    """The file and format an export typed as ``path`` with ``chosen`` picked goes to: a
    suffix naming one of ``formats`` picks that one (as on the command line: ``x.gif`` is a
    GIF); a name without one, or with another, gets ``chosen``'s suffix added."""
    named = io.format_for_path(path)
    if named is not None and named in formats:
        return path, named
    return path + chosen.suffixes[0], chosen


def export_formats(kinds: str | list[str] | None, poses_kept: bool = True) -> list[io.Format]:
    """The formats File ▸ Export offers for motions of ``kinds`` (`holdframe.motion.KINDS`
    names, the shown tracks'; one name; None without a motion), from `holdframe.io`: those
    every one fits (BVH: one capture, which it writes, naming the rest left out; not offered
    when its method makes new poses, ``poses_kept`` False, which a BVH cannot hold), a table
    only for tracks of one layout."""
    named = [kind_named(k) for k in ([kinds] if kinds is None or isinstance(kinds, str) else kinds)]
    named = named or [kind_named(None)]
    layouts = {k.planar for k in named}

    def offered(needs: str) -> bool:
        if needs == "mocap":
            return poses_kept and sum(k.fits(needs) for k in named) == 1
        return all(k.fits(needs) for k in named)

    return [f for f in io.writable(offered) if not (f.one_layout and len(layouts) > 1)]


class ExportDialog(QDialog):
    """Ask for the export's format (from the format table) and whether to sample it at a
    fixed frame rate."""

    def __init__(
        self, parent: QWidget | None = None, formats: list[io.Format] | None = None
    ) -> None:
        super().__init__(parent)
        self.setWindowTitle("Export")
        self.formats = list(formats if formats is not None else io.writable())
        layout = QVBoxLayout(self)
        self.format = QComboBox()
        for fmt in self.formats:
            self.format.addItem(fmt.file_filter, fmt.name)
        format_row = QHBoxLayout()
        format_row.addWidget(QLabel("Format"))
        format_row.addWidget(self.format, 1)
        layout.addLayout(format_row)
        row = QHBoxLayout()
        self.fixed = QCheckBox("Sample the retimed motion at a fixed frame rate")
        self.fixed.setChecked(True)
        self.fps = QDoubleSpinBox()
        self.fps.setRange(1, 240)
        self.fps.setDecimals(2)
        self.fps.setValue(24)
        self.fps.setSuffix(" fps")
        self.fixed.toggled.connect(self.fps.setEnabled)
        row.addWidget(self.fixed)
        row.addWidget(self.fps)
        layout.addLayout(row)
        buttons = QDialogButtonBox(
            QDialogButtonBox.StandardButton.Ok | QDialogButtonBox.StandardButton.Cancel
        )
        buttons.accepted.connect(self.accept)
        buttons.rejected.connect(self.reject)
        layout.addWidget(buttons)
        # a format that keeps the motion's own times (a capture's BVH its 120 Hz) does so by
        # default; the frame formats sample at the rate (a BVH export came out at 24 fps)
        self.format.currentIndexChanged.connect(self._rate_for_format)
        self._rate_for_format()

    def _rate_for_format(self) -> None:
        self.fixed.setChecked(not self.chosen_format().keeps_times)  # (toggled: the rate box)

    def frame_rate(self) -> float | None:
        return self.fps.value() if self.fixed.isChecked() else None

    def chosen_format(self) -> io.Format:
        return io.format_named(self.format.currentData())


class PanelScroll(QScrollArea):
    """The filter panel's scroll area: as narrow as the panel's least width and its scroll bar,
    never narrower (it scrolls up and down, never sideways, so nothing of it is cut off).

    The wheel scrolls it, also over its sliders, number boxes and lists: those take the wheel
    only once they have the keyboard (clicked or tabbed to). A wheel meant to scroll the panel
    otherwise changed the settings it passed over (Ease to 0, Accent to 0), silently.
    """

    def setWidget(self, widget: QWidget) -> None:
        super().setWidget(widget)
        self._wheel_guard = _WheelToScroll(self)
        for control in widget.findChildren(QWidget):
            if isinstance(control, QAbstractSlider | QAbstractSpinBox | QComboBox):
                control.installEventFilter(self._wheel_guard)
                if control.focusPolicy() == Qt.FocusPolicy.WheelFocus:
                    control.setFocusPolicy(Qt.FocusPolicy.StrongFocus)
            elif isinstance(control, QGraphicsView):  # the plots: they never zoom by the wheel
                control.viewport().installEventFilter(self._wheel_guard)

    def minimumSizeHint(self) -> QSize:
        hint = super().minimumSizeHint()
        inner = self.widget()
        if inner is None:
            return hint
        bar = self.verticalScrollBar().sizeHint().width()
        width = inner.minimumSizeHint().width() + bar + 2 * self.frameWidth()
        return QSize(max(width, hint.width()), hint.height())


class _WheelToScroll(QObject):
    """Hands the wheel over an unfocused control to its scroll area (`PanelScroll`)."""

    def __init__(self, scroll: QScrollArea) -> None:
        super().__init__(scroll)
        self.scroll = scroll

    def eventFilter(self, obj: QObject, event: QEvent) -> bool:
        plot = isinstance(obj.parent(), QGraphicsView)  # (a plot's viewport: always handed on)
        if (
            event.type() == QEvent.Type.Wheel
            and isinstance(obj, QWidget)
            and (plot or not obj.hasFocus())
        ):
            QApplication.sendEvent(self.scroll.verticalScrollBar(), event)
            return True
        return False


#: What the window calls a crash's autosave restored and not saved since.
RESTORED_NAME = "Restored autosave"


def _recovery_names(path: object, autosave: Path) -> str:
    """What a crash's autosave holds, as its restore question names it: "on FILE" (or "on an
    untitled document") "from HH:MM" (its last autosave, with the date when not today)."""
    what = f"on {Path(path).name}" if isinstance(path, str) and path else "on an untitled document"
    try:
        when = datetime.fromtimestamp(autosave.stat().st_mtime)
    except OSError:
        return what
    day = "" if when.date() == datetime.now().date() else f" on {when:%d %b %Y}"
    return f"{what} from {when:%H:%M}{day}"


def _the(name: str) -> str:
    """A document's name as a question reads it: "the restored autosave", a file's as it is."""
    return "the restored autosave" if name == RESTORED_NAME else name


class MainWindow(QMainWindow):
    """Holdframe's window. ``data_dir`` holds the autosaves and the recent-files list.

    Each window has its own autosave (`autosave.Autosaver`), written off the GUI thread.
    """

    #: an autosave failed (emitted from the autosave thread; shown in the status bar)
    autosaveFailed = Signal(str)

    def __init__(self, data_dir: Path | None = None, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.data_dir = Path(data_dir) if data_dir else default_data_dir()
        self.autosaver = Autosaver(self.data_dir, autosave_json, self.autosaveFailed.emit)
        self.autosaveFailed.connect(
            lambda message: self.statusBar().showMessage(f"Autosave failed: {message}", 6000)
        )
        self.doc = Document(self)
        self.doc.filteringChanged.connect(self._show_filtering)
        self.player = Player(self.doc, self)
        self.canvas = MotionCanvas(self.doc)
        self.panel = FilterPanel(self.doc)
        self.transport = TransportBar(self.doc, self.player)
        self.timing_panel = TimingPanel(self.doc, self.canvas, self.player)
        self.hold_plot_markers = HoldPlotMarkers(self.doc, self.panel)
        self.tracks_panel = TracksPanel(self.doc)
        self.track_timeline = TrackTimeline(self.doc)
        self.timing_chart = TimingChart(self.doc)
        self.tracks_panel.addRequested.connect(self.arm_new_track)
        self.tracks_panel.message.connect(self.say)
        #: the example shown ("Example: stroke"), named while its motion is the one shown
        self.example_name: str | None = None
        self._example_motion: Motion | None = None
        #: the document is a crash's autosave, restored and not saved since
        self.restored = False
        #: the autosaves this window's autosave is a copy of (`offer_recovery`)
        self._copies_of: tuple[str, ...] = ()
        #: per kind of motion, the format it was last exported to (the Export dialog's choice)
        self._last_export: dict[str, str] = {}
        #: the fixed frame rate of the last export at one (frames per second)
        self._last_export_fps: float | None = None
        self._undo_said: str | None = None  # the "Undid: …" shown, until the next edit
        self.compare_window: CompareWindow | None = None

        left = QWidget()
        left_layout = QVBoxLayout(left)
        left_layout.setContentsMargins(0, 0, 0, 0)
        left_layout.addWidget(self.canvas, 1)
        left_layout.addWidget(self.transport)
        left_layout.addWidget(self.timing_panel)  # under the canvas: it keeps its width
        splitter = QSplitter(Qt.Orientation.Horizontal)
        splitter.addWidget(left)
        # the panel scrolls when the window is too short for its controls and readable plots
        self.panel_scroll = PanelScroll()
        self.panel_scroll.setWidgetResizable(True)
        self.panel_scroll.setFrameShape(QScrollArea.Shape.NoFrame)
        self.panel_scroll.setHorizontalScrollBarPolicy(Qt.ScrollBarPolicy.ScrollBarAlwaysOff)
        self.panel_scroll.setWidget(self.panel)
        # the tracks, as layers with their bars on the scene timeline, above the filter panel
        # (which acts on the current track); the canvas keeps its size as tracks come and go
        self.tracks_box = QWidget()
        tracks_layout = QVBoxLayout(self.tracks_box)
        tracks_layout.setContentsMargins(4, 4, 4, 0)
        tracks_layout.setSpacing(2)
        tracks_layout.addWidget(self.tracks_panel, 3)
        tracks_layout.addWidget(self.track_timeline, 2)
        tracks_layout.addWidget(self.timing_chart)
        right = QSplitter(Qt.Orientation.Vertical)
        right.addWidget(self.tracks_box)
        right.addWidget(self.panel_scroll)
        right.setChildrenCollapsible(False)
        right.setStretchFactor(0, 1)
        right.setStretchFactor(1, 4)
        right.setSizes([230, 630])
        self.right_splitter = right
        self.doc.sceneChanged.connect(lambda: QTimer.singleShot(0, self._fit_tracks_box))
        splitter.addWidget(right)
        splitter.setChildrenCollapsible(False)  # neither side is ever squeezed past its least
        splitter.setStretchFactor(0, 3)
        splitter.setStretchFactor(1, 2)
        splitter.setSizes([760, 560])
        self.setCentralWidget(splitter)
        self.mode_label = QLabel()
        self.mode_label.setToolTip("The canvas mode (Edit ▸ Keyframe Mode / Retime Mode)")
        self.statusBar().addPermanentWidget(self.mode_label)
        self.setAcceptDrops(True)
        self.resize(*first_size())
        self._build_path_tools()

        self._build_menus()
        # Enter in a number box: the keyboard goes back to the canvas (Space plays, ←/→ step)
        for controls in (self.panel, self.timing_panel):
            controls.entered.connect(lambda: self.canvas.setFocus(Qt.FocusReason.OtherFocusReason))
        self.doc.fileChanged.connect(self._update_title)
        self.doc.undo_stack.indexChanged.connect(self._edited)
        self.canvas.recordingChanged.connect(self._recording_changed)
        self.canvas.keyframeModeChanged.connect(self._show_mode)
        self.canvas.pendingKeysChanged.connect(self._update_title)
        self.canvas.retimeModeChanged.connect(self._show_mode)
        self._show_mode()
        self._autosave_pending = False
        self._autosave_timer = QTimer(self)
        self._autosave_timer.setInterval(AUTOSAVE_SECONDS * 1000)
        self._autosave_timer.timeout.connect(self.autosave_now)
        self._autosave_timer.start()
        self._update_title()
        # the keys start with the player (Space plays, ←/→ step), not in the first number box
        self.canvas.setFocus(Qt.FocusReason.OtherFocusReason)

    # -- menus ---------------------------------------------------------------------------------
    def say(self, text: str) -> None:
        """What an edit of a panel or tool did, or why it was refused, in the status bar."""
        self.statusBar().showMessage(text, 6000)

    def _said_undo(self, done: str, text: str) -> None:
        """Say in the status bar what Undo or Redo did: a message about the edit itself
        ("Using take 2") would otherwise stay up, saying the opposite."""
        if text:
            self._undo_said = f"{done}: {text}"
            self.statusBar().showMessage(self._undo_said, 4000)

    def _unsay_undo(self) -> None:
        """An edit after an undo: "Undid: …" no longer says what was done last (an edit that
        says nothing of itself, Reset Timing, left it up)."""
        said = self._undo_said
        if said is not None and self.statusBar().currentMessage() == said:
            self.statusBar().clearMessage()
        self._undo_said = None

    def _action(self, menu, text: str, slot, shortcut=None, checkable=False, checked=False):
        action = QAction(text, self)
        if shortcut is not None:
            action.setShortcut(QKeySequence(shortcut))
        if checkable:
            action.setCheckable(True)
            action.setChecked(checked)
            action.toggled.connect(slot)
        else:
            action.triggered.connect(slot)
        menu.addAction(action)
        self.addAction(action)  # shortcuts work even with menus hidden
        return action

    def _build_menus(self) -> None:
        bar = self.menuBar()
        file_menu = bar.addMenu("&File")
        self._action(file_menu, "&New", self.new_document, QKeySequence.StandardKey.New)
        self._action(file_menu, "&Open…", self.open_dialog, QKeySequence.StandardKey.Open)
        self.recent_menu = file_menu.addMenu("Open &Recent")
        examples = file_menu.addMenu("Open &Example")
        for name in ("stroke", "wave", "bounce"):
            examples.addAction(name, lambda name=name: self.open_example(name))
        examples.addAction("motion capture: walk", lambda: self.open_capture_example("walk"))
        examples.addAction("motion capture: hop", lambda: self.open_capture_example("hop"))
        file_menu.addSeparator()
        self._action(file_menu, "New &Keyframe Animation", self.new_keyframes, "Ctrl+Shift+K")
        self._action(file_menu, "Si&mulate Rigid Body…", self.simulate_dialog, "Ctrl+Shift+M")
        file_menu.addSeparator()
        self._action(file_menu, "&Save", self.save, QKeySequence.StandardKey.Save)
        self._action(file_menu, "Save &As…", self.save_as_dialog, QKeySequence.StandardKey.SaveAs)
        self._action(file_menu, "&Export…", self.export_dialog, "Ctrl+E")
        file_menu.addSeparator()
        self._action(file_menu, "Load S&prite…", self.load_sprite_dialog)
        self._action(file_menu, "B&uilt-in Sprite", self.builtin_sprite)
        self._action(file_menu, "Load &Background…", self.load_background_dialog)
        clear = self._action(file_menu, "Clear Bac&kground", lambda: self.doc.set_background(None))
        self.clear_background_action = clear

        def show_clear() -> None:  # only with a background to clear
            clear.setEnabled(self.doc.scene.background is not None)

        self.doc.sceneChanged.connect(show_clear)
        show_clear()
        file_menu.addSeparator()
        self._action(file_menu, "&Quit", self.close, QKeySequence.StandardKey.Quit)
        self._refresh_recent_menu()

        edit = bar.addMenu("&Edit")
        undo = self.doc.undo_stack.createUndoAction(self, "&Undo")
        undo.setShortcut(QKeySequence.StandardKey.Undo)
        redo = self.doc.undo_stack.createRedoAction(self, "&Redo")
        # the README's Ctrl+Shift+Z and Ctrl+Y on every platform, and the platform's own
        redo_keys = [QKeySequence("Ctrl+Shift+Z"), QKeySequence("Ctrl+Y")]
        platform = QKeySequence.keyBindings(QKeySequence.StandardKey.Redo)
        redo.setShortcuts(redo_keys + [k for k in platform if k not in redo_keys])
        edit.addAction(undo)
        edit.addAction(redo)
        self.addAction(undo)
        self.addAction(redo)
        self.undo_action, self.redo_action = undo, redo
        # (after the stack's own slot: what was undone is now the redo text, and back)
        stack = self.doc.undo_stack
        stack.indexChanged.connect(self._unsay_undo)  # (before Undo says what it did)
        undo.triggered.connect(lambda: self._said_undo("Undid", stack.redoText()))
        redo.triggered.connect(lambda: self._said_undo("Redid", stack.undoText()))
        edit.addSeparator()
        self._action(edit, "&Clear Motion", self.clear_motion, "Ctrl+Backspace")
        edit.addSeparator()
        self.keyframe_action = self._action(
            edit, "&Keyframe Mode", self.canvas.set_keyframe_mode, "K", True, False
        )
        self.canvas.keyframeModeChanged.connect(self.keyframe_action.setChecked)
        self.retime_action = self._action(
            edit, "&Retime Mode", self.canvas.set_retime_mode, "R", True, False
        )
        self.retime_action.setToolTip("Drag the result's frames along the path to pin them")
        self.canvas.retimeModeChanged.connect(self.retime_action.setChecked)
        self._action(edit, "&Delete Keyframe", self.canvas.delete_selected, "Delete")
        edit.addSeparator()
        self._action(edit, "Reset &Timing", self.doc.clear_timing)
        self.mode_bar = self.addToolBar("Mode")
        self.mode_bar.setObjectName("mode")
        self.mode_bar.addAction(self.keyframe_action)
        self.mode_bar.addAction(self.retime_action)
        self._build_path_menu(edit)

        track = bar.addMenu("&Track")
        self._action(track, "&Add Track (record it)", self.arm_new_track, "Ctrl+Shift+N")
        self._action(track, "&Duplicate Track", self.tracks_panel.duplicate, "Ctrl+D")
        self._action(track, "De&lete Track", self.tracks_panel.delete, "Ctrl+Shift+Delete")
        self._action(track, "&Rename Track…", self.tracks_panel.rename_current, "F2")
        self._action(track, "Move Track &Up", lambda: self.tracks_panel.move(+1), "Ctrl+]")
        self._action(track, "Move Track Do&wn", lambda: self.tracks_panel.move(-1), "Ctrl+[")
        self._action(track, "&Copy Timing to…", self.tracks_panel.copy_timing_dialog)
        self._action(track, "Track C&olour…", self.tracks_panel.choose_colour)
        track.addSeparator()
        self._action(track, "&Previous Track", lambda: self.select_neighbour(-1), "Ctrl+Up")
        self._action(track, "&Next Track", lambda: self.select_neighbour(+1), "Ctrl+Down")

        view = bar.addMenu("&View")
        c = self.canvas
        zoom_in = self._action(view, "Zoom &In", lambda: c.zoom_at(1.25))
        # Ctrl++ needs Shift on most keyboards: Ctrl+= (the same key) zooms in too
        zoom_in.setShortcuts(
            [QKeySequence(QKeySequence.StandardKey.ZoomIn), QKeySequence("Ctrl+=")]
        )
        self._action(view, "Zoom &Out", lambda: c.zoom_at(0.8), QKeySequence.StandardKey.ZoomOut)
        self._action(view, "&Fit", c.fit, "Ctrl+0")
        self._action(view, "T&racks", self.tracks_box.setVisible, "Ctrl+Shift+T", True, True)
        self.takes_action = self._action(
            view, "Ta&kes", self.show_takes, "Ctrl+Shift+R", True, False
        )
        self.takes_dock.visibilityChanged.connect(self.takes_action.setChecked)
        view.addSeparator()
        self._action(view, "Show &Path", self._set_view("show_path"), None, True, c.show_path)
        self._action(
            view,
            "Show &Original Frames",
            self._set_view("show_original_ticks"),
            None,
            True,
            c.show_original_ticks,
        )
        self._action(
            view,
            "Show &Result Frames",
            self._set_view("show_retimed_ticks"),
            None,
            True,
            c.show_retimed_ticks,
        )
        self._action(
            view,
            "Show Original &Sprite",
            self._set_view("show_original_sprite"),
            None,
            True,
            c.show_original_sprite,
        )
        self._action(
            view, "Motion Capture Si&de View", self._set_view("side_view"), None, True, False
        )
        self.onion_action = self._action(
            view, "O&nion Skin", self.timing_panel.onion.setChecked, "O", True, False
        )
        self.timing_panel.onion.toggled.connect(self.onion_action.setChecked)
        self._action(view, "&Timing Inspector", self.timing_panel.setVisible, "Ctrl+T", True, True)
        view.addSeparator()
        self._action(view, "&Compare Methods…", self.show_compare, "Ctrl+M")

        play = bar.addMenu("&Playback")
        self._action(play, "&Play / Pause", self.player.toggle, "Space")
        self.loop_action = self._action(play, "&Loop", self._set_loop, "L", True, self.player.loop)
        play.addSeparator()
        self._action(play, "Previous &Frame", lambda: self.player.step(-1), "Left")
        self._action(play, "&Next Frame", lambda: self.player.step(1), "Right")
        self._action(play, "Go to &Start", self.player.to_start, "Home")
        self._action(play, "Go to &End", self.player.to_end, "End")
        stepping_menu = play.addMenu("S&tepping")
        stepping_group = QActionGroup(self)
        for i, (label, _frames) in enumerate(STEPPING):
            act = QAction(label, self, checkable=True, checked=i == 0)
            act.triggered.connect(
                lambda _=False, i=i: self.timing_panel.stepping.setCurrentIndex(i)
            )
            self.timing_panel.stepping.currentIndexChanged.connect(
                lambda j, act=act, i=i: act.setChecked(i == j)
            )
            stepping_group.addAction(act)
            stepping_menu.addAction(act)
        speed_menu = play.addMenu("&Speed")
        group = QActionGroup(self)
        self.speed_actions: dict[float, QAction] = {}
        for s in SPEEDS:
            act = QAction(f"{s:g}×", self, checkable=True, checked=s == 1.0)
            act.triggered.connect(lambda _=False, s=s: self._set_speed(s))
            group.addAction(act)
            speed_menu.addAction(act)
            self.speed_actions[s] = act
        # the player is the one source: the menu follows changes made on the transport bar
        self.player.loopChanged.connect(self.loop_action.setChecked)
        self.player.speedChanged.connect(self._speed_changed)

        help_menu = bar.addMenu("&Help")
        self._action(
            help_menu, "&Quick Start", self.show_quick_start, QKeySequence.StandardKey.HelpContents
        )
        self._action(help_menu, "&About Holdframe", self.show_about)

    def _set_view(self, attribute: str):
        return lambda on: self.canvas.set_view_option(attribute, on)

    def _set_loop(self, on: bool) -> None:
        self.player.set_loop(on)
        self.transport.loop_button.setChecked(on)

    def _set_speed(self, speed: float) -> None:
        self.transport.speed_box.setCurrentIndex(SPEEDS.index(speed))

    def _speed_changed(self, speed: float) -> None:
        act = self.speed_actions.get(speed)
        if act is not None:
            act.setChecked(True)

    def _show_mode(self, *_args) -> None:
        if self.path_tools.performing:
            self.mode_label.setText(f"<b style='color:{theme.RESULT}'>Perform</b>")
        elif self.path_tools.path_mode:
            self.mode_label.setText(f"<b style='color:{theme.KEY}'>Path mode</b>")
        elif self.canvas.retime_mode:
            self.mode_label.setText(f"<b style='color:{theme.RESULT}'>Retime mode</b>")
        elif self.canvas.keyframe_mode:
            self.mode_label.setText(f"<b style='color:{theme.KEY}'>Keyframe mode</b>")
        else:
            self.mode_label.setText("Record mode")

    # -- path mode, perform and takes (issue 19) ------------------------------------------------
    def _build_path_tools(self) -> None:
        """Path mode and Perform on the canvas, their bar, and the takes panel (a dock)."""
        self.path_tools = PathTools(self.canvas)
        self.path_bar = PathToolBar(self.path_tools)
        bar = self.addToolBar("Path")
        bar.setObjectName("path")
        bar.addWidget(self.path_bar)
        self.path_tools.message.connect(self.say)
        # Esc ends Perform and Path mode wherever the keyboard is (the tracks list, the
        # Takes panel), not only on the canvas
        escape = QShortcut(QKeySequence(Qt.Key.Key_Escape), self)
        escape.setContext(Qt.ShortcutContext.WindowShortcut)
        escape.setEnabled(False)

        def on_escape() -> None:  # (and an Insert Hold pick armed: it did not end)
            if self.canvas.insert_frames is not None:
                self.canvas.cancel_insert_pick()
            else:
                self.path_tools.escape()

        escape.activated.connect(on_escape)
        for changed in (
            self.path_tools.pathModeChanged,
            self.path_tools.performingChanged,
            self.canvas.insertPickChanged,
        ):
            changed.connect(
                lambda _on: escape.setEnabled(
                    self.path_tools.active or self.canvas.insert_frames is not None
                )
            )
        self.path_escape = escape
        self.path_tools.pathModeChanged.connect(self._show_mode)
        self.path_tools.performingChanged.connect(self._show_mode)
        self.takes_panel = TakesPanel(self.doc)
        self.takes_panel.message.connect(self.say)
        self.takes_dock = QDockWidget("Takes", self)
        self.takes_dock.setObjectName("takes")
        self.takes_dock.setWidget(self.takes_panel)
        self.addDockWidget(Qt.DockWidgetArea.RightDockWidgetArea, self.takes_dock)
        self.takes_dock.hide()
        # the first retake shows the panel: there is now something to choose between
        self._takes_seen: dict[str, int] = {}  # takes per track at the last edit or open
        self._edits_seen: weakref.WeakSet = weakref.WeakSet()  # the undo commands met so far
        self.doc.undo_stack.indexChanged.connect(self._maybe_show_takes)
        self.doc.fileChanged.connect(self._count_takes)

    def _build_path_menu(self, edit) -> None:
        edit.addSeparator()
        self.path_action = self._action(
            edit, "&Path Mode", self.path_tools.set_path_mode, "P", True, False
        )
        self.path_action.setToolTip("Pull, redraw or smooth the drawn path; its timing stays")
        self.path_tools.pathModeChanged.connect(self.path_action.setChecked)
        self.perform_action = self._action(
            edit, "Per&form…", lambda: self.path_tools.set_performing(True), "Shift+P"
        )
        self.perform_action.setToolTip(
            "Drag roughly along the path: its timing becomes the motion's"
        )
        self._action(edit, "S&mooth Path", self.path_tools.smooth)
        self.mode_bar.addAction(self.path_action)

    def _maybe_show_takes(self, index: int) -> None:
        """Show the takes panel when an edit has just given the current track its second take
        (not on every edit of a track that has two, nor on an undo or a redo: a panel closed
        by hand stays closed)."""
        track = self.doc.track
        before = self._takes_seen
        self._count_takes()
        stack = self.doc.undo_stack
        command = stack.command(index - 1) if index > 0 else None
        new = command is not None and index == stack.count() and command not in self._edits_seen
        if command is not None:
            self._edits_seen.add(command)
        if track is None or not new:
            return
        count = len(track.takes)
        # (a track that arrives with its takes — a duplicate — was given no take by the edit)
        if track.id in before and before[track.id] < 2 <= count and not self.takes_dock.isVisible():
            self.show_takes(True)

    def show_takes(self, visible: bool = True) -> None:
        """Show (hide) the Takes panel: beside the window's panels where it fits, else over
        the window's right edge (docked, it made a 1024 px window 1,280 px wide, past a
        screen that size)."""
        dock = self.takes_dock
        if visible and not dock.isVisible() and not dock.isFloating():
            need = self.centralWidget().minimumSizeHint().width() + dock.minimumSizeHint().width()
            if need > self.width():
                dock.setFloating(True)
                size = dock.sizeHint().expandedTo(dock.minimumSizeHint())
                frame = self.geometry()
                dock.setGeometry(
                    frame.right() - size.width() - 8,
                    frame.top() + 60,
                    size.width(),
                    min(size.height(), max(frame.height() - 120, dock.minimumSizeHint().height())),
                )
        dock.setVisible(visible)

    def _count_takes(self) -> None:
        self._takes_seen = {t.id: len(t.takes) for t in self.doc.tracks}

    def _fit_tracks_box(self) -> None:
        """Grow the tracks box (above the filter panel, which scrolls) until the list shows
        every track and the timeline a full row for each, up to `TRACKS_BOX_ROWS` tracks and
        `TRACKS_BOX_SHARE` of the column: at four tracks the list showed three and the bars
        were too thin for their names. It never shrinks what the user gave it."""
        right = self.right_splitter
        rows = min(len(self.doc.tracks), TRACKS_BOX_ROWS)
        if not rows or not self.isVisible():
            return
        table = self.tracks_panel.table
        row_px = table.verticalHeader().defaultSectionSize()
        header = table.horizontalHeader().height()
        # the timeline never takes more than a full row per track: what the box has past that
        # is the list's (with a background's row it showed 4½ of 5 tracks beside spare bars)
        timeline = self.track_timeline
        full = TIMELINE_RULER + TIMELINE_ROW * len(self.doc.tracks) + 4
        timeline.setMaximumHeight(max(full, timeline.minimumSizeHint().height()))
        for _ in range(4):  # (the box's layout shares what it gains between list and timeline)
            need = max(header + rows * row_px + 2 * table.frameWidth() + 4 - table.height(), 0)
            need += max(TIMELINE_RULER + TIMELINE_ROW * rows + 4 - self.track_timeline.height(), 0)
            top, bottom = right.sizes()
            grow = min(need, round(TRACKS_BOX_SHARE * (top + bottom)) - top)
            if grow <= 0:
                return
            right.setSizes([top + grow, bottom - grow])
            self.tracks_box.layout().activate()

    # -- title and state -----------------------------------------------------------------------
    def display_name(self) -> str:
        """What the window calls the document: its file; else its example while the example's
        motion is shown (not once a new one is recorded over it); else its capture; else a
        restored autosave; else "Untitled"."""
        doc = self.doc
        if doc.path is not None:
            return doc.title
        if self.example_name and self._shows_example(doc.motion):
            return self.example_name
        if doc.source_path is not None and not self.example_name:  # (an example's is no name)
            return f"{doc.source_path.name} (capture)"
        return RESTORED_NAME if self.restored else doc.title

    def _shows_example(self, motion) -> bool:
        """Whether ``motion`` is the example's, or its path edited (a pull, a redraw or a
        smoothing keeps every timestamp; a recording, a performance or a simulation does not)."""
        example = self._example_motion
        if motion is example:
            return True
        if motion is None or example is None or motion.kind != example.kind:
            return False
        return np.array_equal(motion.trajectory.t, example.trajectory.t)

    def _set_example(self, name: str | None) -> None:
        """Name the document after an example (None: it is no example's)."""
        self.example_name = name
        self._example_motion = self.doc.motion if name else None
        self.restored = False
        self._update_title()

    def _update_title(self) -> None:
        self.setWindowTitle(f"{self.display_name()}[*] — Holdframe")
        # (as `maybe_save` asks: edits that leave no motion are nothing to save)
        unsaved = self.doc.is_modified and self.doc.original is not None
        self.setWindowModified(unsaved or bool(self.canvas.pending_keys))

    def _edited(self, _index: int) -> None:
        self._autosave_pending = True
        self._update_title()

    def _recording_changed(self, recording: bool) -> None:
        if recording:
            self.player.pause()
        else:
            o = self.doc.original
            if o is not None and self.canvas.recorded:
                self.statusBar().showMessage(
                    f"Recorded {len(o):,} samples over {o.duration:.2f} s", 4000
                )

    def start(self, file: Path | None = None) -> None:
        """What the editor does once its window is up.

        A crash's autosave is offered first; else ``file`` is opened; else the example stroke is
        shown already retimed and playing, so a newcomer sees slow-in and slow-out at once.
        """
        if self.offer_recovery():
            return
        if file is not None:
            if not self.open_file(file, ask=False):
                self.doc.new()
            return
        self.open_example("stroke")
        self.player.play()

    # -- documents -----------------------------------------------------------------------------
    def maybe_save(self) -> bool:
        """Ask about unsaved changes; True when it is fine to replace or close the document."""
        if self.canvas.pending_keys and not (
            self.doc.is_modified and self.doc.original is not None
        ):
            # (one key is no motion yet: nothing to save, but a key placed is work)
            answer = QMessageBox.question(
                self,
                "Unsaved key",
                "Discard the key you placed? A keyframe animation needs a second key.",
                QMessageBox.StandardButton.Discard | QMessageBox.StandardButton.Cancel,
                QMessageBox.StandardButton.Cancel,
            )
            return answer == QMessageBox.StandardButton.Discard
        if not self.doc.is_modified or self.doc.original is None:
            return True
        answer = QMessageBox.question(
            self,
            "Unsaved changes",
            f"Save the changes to {_the(self.display_name())}?"
            + (
                " (The one key placed is not kept: it needs a second.)"
                if self.canvas.pending_keys
                else ""
            ),
            QMessageBox.StandardButton.Save
            | QMessageBox.StandardButton.Discard
            | QMessageBox.StandardButton.Cancel,
            QMessageBox.StandardButton.Save,
        )
        if answer == QMessageBox.StandardButton.Save:
            return self.save()
        return answer == QMessageBox.StandardButton.Discard

    def new_document(self) -> None:
        if self.maybe_save():
            self.player.pause()
            self.doc.new()
            self._set_example(None)
            self.remove_autosave()

    def open_dialog(self) -> None:
        if not self.maybe_save():
            return
        path, _ = QFileDialog.getOpenFileName(self, "Open Motion", "", io.open_filter())
        if path:
            self.open_file(path, ask=False)

    def open_file(self, path: str | Path, ask: bool = True) -> bool:
        """Open ``path``; a file that cannot be read leaves the document as it was."""
        if ask and not self.maybe_save():
            return False
        try:
            self.player.pause()
            with busy_cursor():
                self.doc.load(path)  # a transaction: on failure nothing has changed
        except HoldframeError as exc:
            message, name = str(exc), Path(path).name
            if name not in message:  # (a field's error: which file's)
                message = f"{name}: {message}"
            self.show_error("Cannot open file", message)
            return False
        self.canvas.set_keyframe_mode(self.doc.spec.keyed)
        self.canvas.fit_if_outside()  # (a path drawn past the sheet's edge is framed)
        self._set_example(None)
        self.add_recent(Path(path))
        self.remove_autosave()
        note = self.doc.read_note
        self.statusBar().showMessage(f"Opened {path}" + (f" ({note})" if note else ""), 8000)
        return True

    def open_capture_example(self, which: str) -> None:
        names = {"walk": "cmu_131_01_start_walk_stop.bvh", "hop": "cmu_131_03_start_hop_stop.bvh"}
        if self.maybe_save() and self.open_file(asset(f"examples/mocap/{names[which]}"), False):
            self._set_example(f"Example: {which} (CMU mocap)")

    def new_keyframes(self) -> None:
        """An empty document in keyframe mode."""
        if self.maybe_save():
            self.player.pause()
            self.doc.new()
            self._set_example(None)
            self.canvas.set_keyframe_mode(True)

    def simulate_dialog(self) -> None:
        m = self.doc.motion
        scene, values = "bounce", {}
        if m is not None and m.spec is RIGID:
            scene, values = m.rigid.get("scene", "bounce"), dict(m.rigid.get("params", {}))
        dialog = SimulateDialog(self, scene, values)
        if dialog.exec() == QDialog.DialogCode.Accepted:
            self.simulate(dialog.scene(), dialog.values())

    def simulate(self, scene: str, values: dict[str, float]) -> bool:
        """Run a physics scene and make its body's motion the document's (undoable)."""
        try:
            sim = simulate(scene, values)
        except HoldframeError as exc:
            self.show_error("Cannot simulate", str(exc))
            return False
        self.canvas.set_keyframe_mode(False)
        info = rigid_body_info(sim)
        body = Motion.from_rigid(sim.angle, sim.xy, sim.t, info)
        track = self.doc.track
        if track is not None and track.motion.spec is RIGID and not track.locked:
            self.doc.set_motion(body, f"Simulate {scene}")  # simulated again: the same track
        else:
            self.doc.add_track(body, name=scene, text=f"Simulate {scene}")
        self.doc.set_playhead(self.doc.track.start)
        self.statusBar().showMessage(
            f"Simulated {scene}: {len(sim.t):,} frames over {sim.t[-1]:.2f} s", 4000
        )
        return True

    def show_compare(self) -> None:
        if self.compare_window is None:
            self.compare_window = CompareWindow(self.doc, self)
        self.compare_window.show()
        self.compare_window.raise_()

    def open_example(self, name: str = "stroke") -> None:
        if not self.maybe_save():
            return
        doc = load_timed_path(asset(f"examples/{name}.json"))
        self.player.pause()
        self.doc.replace_with(doc, None)
        self._set_example(f"Example: {name}")

    #: The status bar's message while a change's method runs off the GUI thread.
    FILTERING_MESSAGE = "Filtering… the result follows"

    def _show_filtering(self, running: bool) -> None:
        bar = self.statusBar()
        if running:
            bar.showMessage(self.FILTERING_MESSAGE)
        elif bar.currentMessage() == self.FILTERING_MESSAGE:
            bar.clearMessage()

    def save(self) -> bool:
        if self.doc.path is None:
            return self.save_as_dialog()
        return self.save_to(self.doc.path)

    def save_as_dialog(self) -> bool:
        if self.doc.original is None:
            self.show_error("Nothing to save", self._nothing_yet())
            return False
        # its file; else beside the capture it was opened from (never over it: .json)
        source = self.doc.source_path
        beside = source.with_suffix(".json") if source is not None else None
        if self.example_name:  # (an example's capture is in the install folder: not there)
            beside = Path.home() / beside.name if beside is not None else None
        suggested = str(self.doc.path or beside or Path.home() / "motion.json")
        path, _ = QFileDialog.getSaveFileName(
            self, "Save Timed Path", suggested, JSON_FILTER, options=self.OWN_REPLACE_QUESTION
        )
        if not path:
            return False
        try:  # (refused before the question: "replace it?" for a file that cannot be)
            self.doc.check_export_target(path, "a save", keep_own=True)
        except HoldframeError as exc:
            self.show_error("Cannot save", str(exc))
            return False
        return self._may_replace(path, "Save") and self.save_to(path)

    #: The file dialogs leave the "replace?" question to Holdframe, which first refuses a
    #: file that must not be written over (Qt asked first, then the refusal came)
    OWN_REPLACE_QUESTION = QFileDialog.Option.DontConfirmOverwrite

    def _may_replace(self, path: str | Path, title: str) -> bool:
        """Whether ``path`` may be written: it does not exist, or the user says to replace it."""
        if not Path(path).exists():
            return True
        answer = QMessageBox.question(self, title, f"{Path(path).name} already exists. Replace it?")
        return answer == QMessageBox.StandardButton.Yes

    def save_to(self, path: str | Path) -> bool:
        if self.doc.path is not None and Path(path) == self.doc.path and self.doc.changed_on_disk():
            answer = QMessageBox.question(
                self,
                "File changed",
                f"{self.doc.path.name} was changed by another window or program since it was "
                "opened here. Save over it (its changes are lost)?",
                QMessageBox.StandardButton.Save | QMessageBox.StandardButton.Cancel,
                QMessageBox.StandardButton.Cancel,
            )
            if answer != QMessageBox.StandardButton.Save:
                return False
        try:
            self.doc.save(path)
        except (HoldframeError, ValueError) as exc:
            self.show_error("Cannot save", str(exc))
            return False
        self._set_example(None)
        self.add_recent(Path(path))
        self.remove_autosave()
        self.statusBar().showMessage(f"Saved {path}", 4000)
        return True

    def clear_motion(self) -> None:
        """Edit ▸ Clear Motion: the current track goes, with its takes (said, and undoable); a
        locked one is refused in the status bar."""
        track = self.doc.track
        if track is None:
            return
        try:
            self.doc.clear_motion()
        except HoldframeError as exc:
            self.say(str(exc))
            return
        self.say(f"Cleared {track.name}: the track and its takes (Ctrl+Z brings them back)")

    def _nothing_yet(self) -> str:
        """Why there is no motion to save or export yet, and what makes one."""
        if self.canvas.pending_keys:  # (one key placed: a keyframe animation needs two)
            return "Place a second key: a keyframe animation needs at least two."
        return "Draw or open a motion first."

    def export_dialog(self) -> None:
        if self.doc.original is None:
            self.show_error("Nothing to export", self._nothing_yet())
            return
        shown = self.doc.shown_tracks()
        kept = self.doc.shown_captures_retimed()
        formats = export_formats([t.motion.kind for t in shown], kept)
        dialog = ExportDialog(self, formats)
        # the format last exported for this kind of motion, else the kind's own
        default = self._last_export.get(self.doc.kind, self.doc.spec.default_export)
        dialog.format.setCurrentIndex(max(dialog.format.findData(default), 0))
        # the fixed rate last exported at, else the chart's (the box stayed ticked, the rate
        # typed went back to the chart's)
        dialog.fps.setValue(self._last_export_fps or self.doc.chart_fps)
        if dialog.exec() != QDialog.DialogCode.Accepted:
            return
        fmt = dialog.chosen_format()
        self._last_export[self.doc.kind] = fmt.name
        if dialog.frame_rate() is not None:
            self._last_export_fps = dialog.frame_rate()
        # next to the document's file, or the capture it was opened from (an example's is in
        # the install folder: the home folder instead, as Save suggests)
        origin = self.doc.path or self.doc.source_path
        base = origin.with_suffix("") if origin else Path.home() / "motion"
        if self.example_name and origin is not None and self.doc.path is None:
            base = Path.home() / base.name
        others = [f for f in formats if f is not fmt]
        path, chosen_filter = QFileDialog.getSaveFileName(
            self,
            "Export",
            fmt.suggested_name(f"{base}-retimed"),
            io.file_filters([fmt, *others]),
            options=self.OWN_REPLACE_QUESTION,
        )
        if not path:
            return
        chosen = next((f for f in formats if f.file_filter == chosen_filter), fmt)
        typed = io.format_for_path(path)
        if typed is not None and typed.write is not None and typed not in formats:
            blocking = [t for t in shown if typed not in export_formats(t.motion.kind)]
            captures = [t for t in shown if t.motion.kind == "mocap"]
            apart = self.doc.scene.not_shown("mocap")
            if typed.name == "bvh" and len(captures) > 1:
                why = (
                    f"which holds one capture, and {len(captures)} are shown (hide all but "
                    "one to export it)"
                )
            elif typed.name == "bvh" and not captures and apart:
                (track, hidden), *_ = apart
                advice = "show it" if hidden == "hidden" else "solo it too"
                why = (
                    f"which holds a capture track, and the capture track {track.name!r} is "
                    f"{hidden} ({advice} to export it)"
                )
            elif typed.name == "bvh" and captures and not kept:
                why = (
                    "which holds the capture's own poses, and its method makes new ones "
                    "(time it with a retiming method to export a BVH)"
                )
            elif len(shown) > 1 and blocking:  # (a scene: which track, and how to leave it out)
                why = (
                    f"which track {blocking[0].name!r} cannot be written in (hide it to leave it "
                    "out)"
                )
            elif len(shown) > 1:
                why = "which holds tracks of one layout only (hide the others to leave them out)"
            else:
                why = "which this motion cannot be written in"
            self.show_error(
                "Cannot export", f"{Path(path).name} names the {typed.label} format, {why}."
            )
            return
        named, fmt = export_target(path, chosen, formats)
        try:  # (refused before the question: "replace it?" for a file that cannot be)
            self.doc.check_export_target(named)
        except HoldframeError as exc:
            self.show_error("Cannot export", str(exc))
            return
        if self._may_replace(named, "Export"):
            self.export_to(named, dialog.frame_rate(), fmt.name)

    def export_to(self, path: str | Path, fps: float | None, format: str | None = None) -> bool:
        """Export the shown tracks to ``path``; the file is written off the GUI thread (a
        GIF or MP4 of a long scene takes seconds), the window painting meanwhile."""
        try:
            self.doc.check_export_target(path)
            data = self.doc.export_data(fps)
            wait_for(self, f"Exporting {Path(path).name}…", lambda: io.write(data, path, format))
        except (HoldframeError, ValueError) as exc:
            self.show_error("Cannot export", str(exc))
            return False
        rate = f" at {fps:g} fps" if fps else ""
        name = io.writer_for(str(path), format).name
        note = left_out(name, data)
        missing = f" ({note})" if note else ""
        self.statusBar().showMessage(f"Exported {path}{rate}{missing}", 8000 if note else 4000)
        return True

    def load_sprite_dialog(self) -> None:
        path, _ = QFileDialog.getOpenFileName(self, "Load Sprite", "", sprite_file_filter())
        if path:
            self.load_sprite(path)

    def load_sprite(self, path: str | Path) -> bool:
        """Make a PNG or SVG picture the current track's sprite (undoable; saved with the
        track's look); an unreadable picture, or no track, is a dialog and changes nothing."""
        track = self.doc.track
        if track is None:
            self.show_error("Cannot load sprite", "There is no track: draw or open a motion first.")
            return False
        try:
            Sprite(path)
        except HoldframeError as exc:
            self.show_error("Cannot load sprite", str(exc))
            return False
        look = replace(track.look, sprite=str(Path(path).resolve()))
        self.doc.set_look(look, "Load Sprite")
        self.statusBar().showMessage(f"{track.name}: sprite {Path(path).name}", 4000)
        return True

    def builtin_sprite(self) -> None:
        """Give the current track the built-in sprite again (undoable)."""
        track = self.doc.track
        if track is not None and track.look.sprite is not None:
            self.doc.set_look(replace(track.look, sprite=None), "Built-in Sprite")

    # -- tracks --------------------------------------------------------------------------------
    def arm_new_track(self) -> None:
        """The next stroke drawn (or keys placed, in Keyframe mode) becomes a new track."""
        self.canvas.record_new_track = True
        self.canvas.set_retime_mode(False)
        self.statusBar().showMessage(
            "New track: draw its stroke on the canvas (in Keyframe mode, click its keys)", 6000
        )

    def select_neighbour(self, step: int) -> None:
        """Make the track ``step`` rows down (+) or up (−) the tracks panel current."""
        rows = self.tracks_panel.rows()
        if not rows or self.doc.current_id is None:
            return
        row = self.tracks_panel.row_of(self.doc.current_id)
        self.doc.select_track(rows[min(max(row + step, 0), len(rows) - 1)].id)

    def load_background_dialog(self) -> None:
        path, _ = QFileDialog.getOpenFileName(
            self, "Load Background", "", "Images (*.png *.jpg *.jpeg *.bmp *.gif *.webp)"
        )
        if path:
            self.load_background(path)

    def load_background(self, path: str | Path, opacity: float = 0.5) -> bool:
        """Trace over the image at ``path`` (saved with the scene; undoable)."""
        from PySide6.QtGui import QImage

        if QImage(str(path)).isNull():
            self.show_error("Cannot load background", f"{Path(path).name}: not an image Qt reads")
            return False
        self.doc.set_background({"path": str(Path(path).resolve()), "opacity": opacity})
        return True

    def show_error(self, title: str, message: str) -> None:
        QMessageBox.warning(self, title, message)

    # -- recent files --------------------------------------------------------------------------
    def recent_files(self) -> list[Path]:
        try:
            items = json.loads((self.data_dir / "recent.json").read_text())
            return [Path(p) for p in items if isinstance(p, str)][:MAX_RECENT]
        except (OSError, ValueError):
            return []

    def add_recent(self, path: Path) -> None:
        path = path.resolve()
        items = [path, *(p for p in self.recent_files() if p != path)][:MAX_RECENT]
        try:
            self.data_dir.mkdir(parents=True, exist_ok=True)
            write_text_atomic(self.data_dir / "recent.json", json.dumps([str(p) for p in items]))
        except (OSError, HoldframeError):
            pass  # a missing recent list is not worth an error dialog
        self._refresh_recent_menu()

    def _refresh_recent_menu(self) -> None:
        self.recent_menu.clear()
        files = self.recent_files()
        for path in files:
            act = self.recent_menu.addAction(path.name)
            act.setToolTip(str(path))
            act.triggered.connect(lambda _=False, p=path: self.open_file(p))
        self.recent_menu.setEnabled(bool(files))

    # -- autosave ------------------------------------------------------------------------------
    @property
    def autosave_path(self) -> Path:
        """This window's autosave file (no other window writes or removes it)."""
        return self.autosaver.path

    def autosave_now(self) -> None:
        """Autosave if there are unsaved changes since the last one.

        Only a snapshot is taken here (cheap); encoding and the atomic write run on the
        autosave thread, and a newer snapshot supersedes one still waiting.
        """
        if not self._autosave_pending or self.doc.filtering:
            return  # (while a change filters off the GUI thread: at the next tick, not waiting)
        self._autosave_pending = False
        if not self.doc.is_modified or self.doc.original is None or self.canvas.is_recording:
            if not self.doc.is_modified:
                self.remove_autosave()
            return
        self._submit_autosave()

    def _submit_autosave(self) -> None:
        """Hand the document to the autosave thread (its file's path, and what it copies)."""
        path = str(self.doc.path) if self.doc.path else None
        self.autosaver.submit((self.doc.snapshot(), path, self._copies_of))

    def remove_autosave(self) -> None:
        self._autosave_pending = False
        self._copies_of = ()  # (saved, new or opened: no longer a restored copy)
        self.autosaver.discard()

    def has_recovery(self) -> bool:
        """Whether an autosave survived a crash (`offer_recovery` would offer it)."""
        return bool(orphaned_autosaves(self.data_dir, own=self.autosaver))

    def offer_recovery(self) -> bool:
        """If an autosave survived a crash (its window is gone), offer to restore it.

        True when restored. Autosaves of windows still open are never offered or removed.
        """
        orphans = orphaned_autosaves(self.data_dir, own=self.autosaver)
        if not orphans:
            return False
        newest = orphans[0]
        failed: HoldframeError | None = None
        try:
            restored = parse_json_text(read_text(newest), newest.name)
        except HoldframeError as exc:
            restored, failed = None, exc
        info = restored.pop(AUTOSAVE_KEY, {}) if isinstance(restored, dict) else {}
        info = info if isinstance(info, dict) else {}
        answer = QMessageBox.question(
            self,
            "Restore unsaved work?",
            "Holdframe did not close normally last time. Restore the unsaved work "
            f"{_recovery_names(info.get('path'), newest)}?\n\nDiscard deletes it for good.",
            QMessageBox.StandardButton.Yes | QMessageBox.StandardButton.Discard,
            QMessageBox.StandardButton.Yes,
        )
        # the autosaves it is a copy of (it was restored from them, and a crash came before
        # they were removed): they go with it, never offered again
        named = info.get("copies_of", [])
        copies = [o for o in orphans[1:] if isinstance(named, list) and o.name in named]
        if answer != QMessageBox.StandardButton.Yes:
            for gone in (newest, *copies):
                remove_orphan(gone)
            return False
        path = info.get("path")
        try:
            if failed is None:
                self.doc.replace_with(
                    restored, Path(path) if isinstance(path, str) else None, modified=True
                )
        except HoldframeError as exc:
            failed = exc
        if failed is not None:
            self.show_error("Cannot restore", str(failed))
            return False
        self.canvas.set_keyframe_mode(self.doc.spec.keyed)  # (as opening the file would)
        self._set_example(None)
        self.restored = True
        self._update_title()
        # this window autosaves the restored work under its own name; the old autosave goes
        # only once that is on disk (a crash in between would otherwise lose the work)
        self._copies_of = (newest.name, *(c.name for c in copies))
        self._submit_autosave()
        if self.autosaver.wait() and self.autosave_path.is_file():
            for gone in (newest, *copies):
                remove_orphan(gone)
        else:  # (kept, and offered again after a crash; a later autosave retries)
            self._autosave_pending = True
        return True

    # -- window events -------------------------------------------------------------------------
    def closeEvent(self, event: QCloseEvent) -> None:
        if self.maybe_save():
            self.player.pause()
            self._autosave_timer.stop()
            self.autosaver.close()  # only this window's autosave
            self.doc.figures_job.cancel()
            if self.compare_window is not None:
                self.compare_window.job.cancel()
            event.accept()
        else:
            event.ignore()

    @staticmethod
    def _accept_as_copy(event: QDropEvent) -> str | None:
        """Take a dragged local file as a copy, never as a move (a file manager deletes a
        file it moved); the file's path, or None when the drag is refused."""
        urls = event.mimeData().urls()
        if not urls or not urls[0].isLocalFile():
            event.ignore()
            return None
        for action in (Qt.DropAction.CopyAction, Qt.DropAction.LinkAction):
            if event.possibleActions() & action:
                event.setDropAction(action)
                event.accept()
                return urls[0].toLocalFile()
        event.ignore()  # only a move is offered: the file stays where it is
        return None

    def dragEnterEvent(self, event: QDragEnterEvent) -> None:
        self._accept_as_copy(event)

    def dragMoveEvent(self, event: QDragMoveEvent) -> None:
        self._accept_as_copy(event)

    def dropEvent(self, event: QDropEvent) -> None:
        path = self._accept_as_copy(event)
        if path is not None:
            self.open_file(path)

    # -- help ----------------------------------------------------------------------------------
    def show_quick_start(self) -> None:
        QMessageBox.information(
            self,
            "Quick start",
            "<p><b>Draw:</b> press and drag on the canvas; release to finish. "
            "Pause while dragging to make a hold.</p>"
            "<p><b>Tune:</b> move the filter controls on the right; the plots and the canvas "
            "follow. Orange is the retimed motion, blue the original.</p>"
            "<p><b>Watch:</b> Space plays and pauses, ←/→ step a frame, Home/End jump.</p>"
            "<p><b>Keep:</b> Ctrl+S saves, Ctrl+E exports the retimed motion (JSON, BVH, "
            "Lottie, SVG, CSS, CSV, GIF, MP4…).</p>",
        )

    def show_about(self) -> None:
        from holdframe import __version__

        QMessageBox.about(
            self,
            "About Holdframe",
            f"<p><b>Holdframe {__version__}</b></p><p>Slow-in and slow-out for sketched motion "
            "with the animation bilateral filter of Kwon &amp; Lee (Graphical Models, 2011).</p>",
        )
