"""The player: moves the document's playhead in real time.

The position is computed from elapsed time (`QElapsedTimer`), never by counting timer ticks, so
playback keeps real time even when a frame is late.
"""

from __future__ import annotations

import math
import time

from PySide6.QtCore import QElapsedTimer, QObject, Qt, QTimer, Signal

from holdframe.ui.document import Document

SPEEDS = (0.25, 0.5, 1.0, 1.5, 2.0)


class Player(QObject):
    """Play/pause, loop and speed over a document's playhead.

    Signals:
        playingChanged(bool): playback started or stopped.
        loopChanged(bool): looping was switched on or off (from any control).
        speedChanged(float): the playback rate changed (from any control).
    """

    playingChanged = Signal(bool)
    loopChanged = Signal(bool)
    speedChanged = Signal(float)

    def __init__(self, doc: Document, parent: QObject | None = None) -> None:
        super().__init__(parent)
        self.doc = doc
        self.loop = True
        self.speed = 1.0
        #: 0 plays continuously; n > 0 shows a new drawing every n frames of the chart rate
        self.stepping = 0
        self._clock = QElapsedTimer()
        self._anchor_time = 0.0  # playhead (s) when the clock was last started
        self._last_tau = 0.0  # the clock's position at the last frame (before stepping)
        self._timer = QTimer(self)
        self._timer.setTimerType(Qt.TimerType.PreciseTimer)
        self._timer.setInterval(16)  # about 60 frames per second
        self._timer.timeout.connect(self._tick)
        #: when set to a list, (wall-clock time, playhead) in seconds is appended per frame
        self.frame_log: list[tuple[float, float]] | None = None
        doc.motionChanged.connect(self._motion_changed)

    @property
    def is_playing(self) -> bool:
        return self._timer.isActive()

    def play(self) -> None:
        start, end = self.doc.time_range()
        if end <= start:
            return
        if self.doc.playhead >= end:
            self.doc.set_playhead(start)
        self._restart_clock()
        self._timer.start()
        self.playingChanged.emit(True)

    def pause(self) -> None:
        if self._timer.isActive():
            self._timer.stop()
            self.playingChanged.emit(False)

    def toggle(self) -> None:
        self.pause() if self.is_playing else self.play()

    def set_speed(self, speed: float) -> None:
        """Playback rate, 0.25× to 2×; the playhead does not jump."""
        speed = min(max(float(speed), 0.25), 2.0)
        changed = speed != self.speed
        self.speed = speed
        self._restart_clock()
        if changed:
            self.speedChanged.emit(speed)

    def set_loop(self, loop: bool) -> None:
        if bool(loop) != self.loop:
            self.loop = bool(loop)
            self.loopChanged.emit(self.loop)

    def step(self, frames: int) -> None:
        """Pause and move by whole frames of the timing chart (1/``doc.chart_fps`` s)."""
        self.pause()
        start, _ = self.doc.time_range()
        fps = self.doc.chart_fps
        frame = round((self.doc.playhead - start) * fps) + frames
        self.doc.set_playhead(start + frame / fps)

    def set_stepping(self, frames: int) -> None:
        """Play continuously (0, "on ones" at the screen's rate) or hold each drawing for
        ``frames`` frames of the chart rate (1 = every chart frame, 2 = "on twos", 3, 4)."""
        self.stepping = max(0, int(frames))

    def shown_position(self, tau: float) -> float:
        """The playhead (s) shown at clock position ``tau``: stepped to the chart when asked."""
        if self.stepping <= 0:
            return tau
        start, end = self.doc.time_range()
        step = self.stepping / self.doc.chart_fps
        return min(start + math.floor((tau - start) / step + 1e-9) * step, end)

    def to_start(self) -> None:
        self.doc.set_playhead(self.doc.time_range()[0])
        self._restart_clock()

    def to_end(self) -> None:
        self.pause()
        self.doc.set_playhead(self.doc.time_range()[1])

    def position_at(self, elapsed: float) -> float:
        """Where the playhead is ``elapsed`` seconds of wall-clock time after the clock started."""
        start, end = self.doc.time_range()
        tau = self._anchor_time + elapsed * self.speed
        if tau > end:
            if not self.loop or end <= start:
                return end
            tau = start + (tau - start) % (end - start)
        return tau

    def _restart_clock(self) -> None:
        self._anchor_time = self.doc.playhead
        self._last_tau = self._anchor_time
        self._clock.start()

    def _tick(self) -> None:
        elapsed = self._clock.nsecsElapsed() / 1e9
        if self.frame_log is not None:  # when this frame's position was taken
            self.frame_log.append((time.perf_counter(), self.position_at(elapsed)))
        _, end = self.doc.time_range()
        tau = self.position_at(elapsed)
        if not self.loop and tau >= end:
            self.doc.set_playhead(end)
            self.pause()
        else:
            if tau < self._last_tau:  # wrapped around: re-anchor to keep numbers small
                self._anchor_time = tau
                self._clock.start()
            self._last_tau = tau
            self.doc.set_playhead(self.shown_position(tau))

    def _motion_changed(self) -> None:
        if self.doc.original is None:
            self.pause()
