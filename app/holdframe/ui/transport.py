"""The transport bar under the canvas: play/pause, loop, speed, timeline and time readout."""

from __future__ import annotations

from PySide6.QtCore import Qt
from PySide6.QtWidgets import (
    QComboBox,
    QHBoxLayout,
    QLabel,
    QToolButton,
    QWidget,
)

from holdframe.core.trajectory import frame_count
from holdframe.ui.document import Document
from holdframe.ui.player import SPEEDS, Player
from holdframe.ui.timeline import JumpSlider

TIMELINE_STEPS = 10_000


class TransportBar(QWidget):
    """Controls of a `Player`, kept in step with the document's playhead."""

    def __init__(self, doc: Document, player: Player, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.doc = doc
        self.player = player
        layout = QHBoxLayout(self)
        layout.setContentsMargins(6, 2, 6, 2)
        self.play_button = QToolButton()
        self.play_button.setText("▶ Play")
        self.play_button.setToolTip("Play / pause (Space)")
        self.play_button.setToolButtonStyle(Qt.ToolButtonStyle.ToolButtonTextOnly)
        self.play_button.setMinimumWidth(84)
        self.play_button.clicked.connect(player.toggle)
        layout.addWidget(self.play_button)
        self.loop_button = QToolButton()
        self.loop_button.setText("⟲ Loop")
        self.loop_button.setCheckable(True)
        self.loop_button.setChecked(player.loop)
        self.loop_button.setToolTip("Loop playback (L)")
        self.loop_button.toggled.connect(player.set_loop)
        layout.addWidget(self.loop_button)
        self.speed_box = QComboBox()
        for s in SPEEDS:
            self.speed_box.addItem(f"{s:g}×", s)
        self.speed_box.setCurrentIndex(SPEEDS.index(1.0))
        self.speed_box.setToolTip("Playback speed")
        self.speed_box.currentIndexChanged.connect(
            lambda i: player.set_speed(self.speed_box.itemData(i))
        )
        layout.addWidget(self.speed_box)
        self.timeline = JumpSlider()  # a click on the groove jumps there
        self.timeline.setRange(0, TIMELINE_STEPS)
        self.timeline.setToolTip("Scrub (←/→ step a frame, Home/End)")
        self.timeline.valueChanged.connect(self._scrubbed)
        self.timeline.setFocusPolicy(Qt.FocusPolicy.NoFocus)
        layout.addWidget(self.timeline, 1)
        self.time_label = QLabel()
        self.time_label.setMinimumWidth(130)
        self.time_label.setAlignment(Qt.AlignmentFlag.AlignRight | Qt.AlignmentFlag.AlignVCenter)
        layout.addWidget(self.time_label)
        doc.playheadChanged.connect(self._show_time)
        doc.motionChanged.connect(lambda: self._show_time(doc.playhead))
        doc.timingChanged.connect(lambda: self._show_time(doc.playhead))
        doc.sceneChanged.connect(lambda: self._show_time(doc.playhead))
        doc.resultChanged.connect(lambda: self._show_time(doc.playhead))
        player.playingChanged.connect(self._show_playing)
        player.loopChanged.connect(self.loop_button.setChecked)
        player.speedChanged.connect(
            lambda speed: (
                self.speed_box.setCurrentIndex(SPEEDS.index(speed)) if speed in SPEEDS else None
            )
        )
        self._show_time(doc.playhead)

    def _scrubbed(self, value: int) -> None:
        start, end = self.doc.time_range()
        self.player.pause()
        self.doc.set_playhead(start + (end - start) * value / TIMELINE_STEPS)

    def _show_time(self, seconds: float) -> None:
        start, end = self.doc.time_range()
        fraction = (seconds - start) / (end - start) if end > start else 0.0
        self.timeline.blockSignals(True)
        self.timeline.setValue(round(fraction * TIMELINE_STEPS))
        self.timeline.blockSignals(False)
        fps = self.doc.chart_fps
        # the exports' last frame: the first at or after the end (it shows the end pose, as
        # the playhead at the end does)
        last = frame_count(start, end, fps) - 1 if end > start else 0
        frame = last if seconds >= end - 1e-9 else min(round((seconds - start) * fps), last)
        self.timeline.set_frames((end - start) * fps)
        # scene time, as the ruler, the Start column and a CSV's t_s give it; frames from the
        # scene's first, as the exports number them
        text = f"{seconds:5.2f} / {end:.2f} s  ·  f{frame} / {last}"
        self.time_label.setText(text)
        # never narrower than its text (a row squeezed by a wider panel beside it clipped the
        # first digit); the timeline gives up the width
        need = self.time_label.fontMetrics().horizontalAdvance(text) + 6
        if need > self.time_label.minimumWidth():
            self.time_label.setMinimumWidth(need)
        self.setEnabled(end > start)

    def _show_playing(self, playing: bool) -> None:
        self.play_button.setText("❚❚ Pause" if playing else "▶ Play")
