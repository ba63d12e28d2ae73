"""When the editor's work runs: the document decides *what* to compute, the scheduler *when* and
*where*.

* The current track's method runs off the GUI thread when it would take longer than a frame
  (`run`): one latest job, a newer change superseding the one running.
* Its figures are measured a moment after a change (`figures_soon`): the quick ones on the GUI
  thread `QUICK_FIGURES_DELAY_MS` after the first change of a drag (a drag measures them at
  most that often), the heavy ones off the GUI thread once the hand rests for
  `FIGURES_DELAY_MS` (`measure`).
* The filter's pair distances are computed ahead in the background (`prepare_ahead`), so a σs
  drag upwards finds them ready.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from PySide6.QtCore import QCoreApplication, QObject, QTimer

from holdframe.core.bilateral import FilterParams, prepare_pairs
from holdframe.core.limits import SIGMA_S_MAX
from holdframe.core.trajectory import Trajectory
from holdframe.ui.background import LatestJob

#: Quiet time (ms) after the last change before a method that moves poses is measured.
FIGURES_DELAY_MS = 120
#: Time (ms) after a change before its quick figures are measured: the curves and the canvas are
#: redrawn first, within the frame, and the figures follow; a drag measures them at most this
#: often (the last change's figures always are).
QUICK_FIGURES_DELAY_MS = 30
#: The filter's kept pair distances are computed ahead, off the GUI thread, for σs up to this
#: multiple of the current σs: a σs drag upwards then finds them ready instead of computing
#: each new offset in the drag (≈ 1 ms an offset on a 114-value capture, 60–160 ms a step).
#: They are prepared again once σs passes `PREPARE_AGAIN` × the σs prepared for (in jumps,
#: not on every step of the drag).
PREPARE_AHEAD = 2.0
PREPARE_AGAIN = 0.75


class Scheduler(QObject):
    """The document's background jobs and timers.

    ``quick`` is called (on the GUI thread) when the quick figures are due, ``quiet`` when the
    hand has rested long enough to measure the heavy ones.
    """

    def __init__(self, parent: QObject, quick: Callable[[], None], quiet: Callable[[], None]):
        super().__init__(parent)
        #: the current track's method, off the GUI thread
        self.method_job = LatestJob(self)
        #: figures measured off the GUI thread
        self.figures_job = LatestJob(self)
        #: the filter's pair distances, computed ahead
        self.prepare_job = LatestJob(self)
        self.quick_timer = QTimer(self)
        self.quick_timer.setSingleShot(True)
        self.quick_timer.setInterval(QUICK_FIGURES_DELAY_MS)
        self.quick_timer.timeout.connect(quick)
        self.quiet_timer = QTimer(self)
        self.quiet_timer.setSingleShot(True)
        self.quiet_timer.setInterval(FIGURES_DELAY_MS)
        self.quiet_timer.timeout.connect(quiet)
        self._prepared: tuple[Trajectory, bool, float] | None = None

    # -- the method --------------------------------------------------------------------------
    def run(
        self,
        fn: Callable[[Callable[[], bool]], Any],
        done: Callable[[Any], None],
        failed: Callable[[Exception], None],
    ) -> None:
        """Run ``fn(cancelled)`` off the GUI thread; ``done(result)`` follows on it unless
        superseded (``cancelled()`` turns true then: a long job may stop between its steps)."""
        self.method_job.submit(lambda _report, cancelled: fn(cancelled), done, on_error=failed)

    def cancel_run(self) -> None:
        self.method_job.cancel()

    # -- figures -----------------------------------------------------------------------------
    def figures_soon(self, heavy: bool) -> None:
        """Measure the figures a moment from now: ``heavy`` ones once the hand rests (the
        timer restarts with every change), quick ones at most every `QUICK_FIGURES_DELAY_MS`
        (the timer does not restart, so they follow a drag)."""
        if heavy:
            self.quiet_timer.start()
        elif not self.quick_timer.isActive():
            self.quick_timer.start()

    def measure_later(self) -> None:
        """Measure the heavy figures once the hand rests."""
        self.quiet_timer.start()

    def measure(self, fn: Callable[[], Any], done: Callable[[Any], None]) -> None:
        """Measure ``fn()`` off the GUI thread; ``done(figures)`` follows unless superseded."""
        self.figures_job.submit(lambda _report, _cancelled: fn(), done)

    def stop_figures(self, timers: bool = True) -> None:
        """Drop the figures being measured (and, with ``timers``, those still due)."""
        if timers:
            self.quick_timer.stop()
            self.quiet_timer.stop()
        self.figures_job.cancel()

    # -- ahead of time -----------------------------------------------------------------------
    def prepare_ahead(self, traj: Trajectory, params: FilterParams) -> None:
        """Compute the filter's pair distances for σs up to `PREPARE_AHEAD` × the current one,
        in the background (once per motion, ease on or off, and reach)."""
        target = min(SIGMA_S_MAX, PREPARE_AHEAD * params.sigma_s)
        known = self._prepared
        same = known is not None and known[0] is traj and known[1] == (params.ease > 0)
        if same and params.sigma_s <= PREPARE_AGAIN * known[2]:
            return
        self._prepared = (traj, params.ease > 0, target)
        self.prepare_job.submit(
            lambda _report, _cancelled: prepare_pairs(traj, params, target),
            on_error=lambda _error: None,  # only a head start: the change computes what it needs
        )

    # -- waiting (tests, benchmarks) ---------------------------------------------------------
    def busy(self) -> bool:
        """Whether any job runs or any figures are due."""
        return (
            self.method_job.busy
            or self.figures_job.busy
            or self.prepare_job.busy
            or self.quick_timer.isActive()
            or self.quiet_timer.isActive()
        )

    def wait_for(self, job: LatestJob, msecs: int = 30_000) -> None:
        """Block until ``job`` is idle, handing its results to the GUI thread."""
        while job.busy:
            job.wait(msecs)
            QCoreApplication.processEvents()
