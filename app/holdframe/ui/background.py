"""Work over a frame, off the GUI thread: one latest job at a time, superseded jobs dropped.

`LatestJob` runs a function on a Qt thread pool of its own (one thread). Submitting while a
job runs does not queue another: the newest request waits and replaces any older waiting one
(coalescing), and
the running job is asked to stop (its ``cancelled()`` turns true, which long jobs check between
steps). Only the newest job's results reach the GUI thread, through queued signals.
"""

from __future__ import annotations

import contextlib
import threading
from collections.abc import Callable
from typing import Any

from PySide6.QtCore import QObject, QRunnable, QThreadPool, Signal


class _Runnable(QRunnable):
    def __init__(self, owner: LatestJob, serial: int, fn: Callable, stop: threading.Event):
        super().__init__()
        self.setAutoDelete(True)
        self._owner, self._serial, self._fn, self._stop = owner, serial, fn, stop

    def run(self) -> None:
        serial, stop = self._serial, self._stop

        def report(value: Any) -> None:
            if not stop.is_set():
                with contextlib.suppress(RuntimeError):  # the owner was deleted meanwhile
                    self._owner._progress.emit(serial, value)

        try:
            value = self._fn(report, stop.is_set)
            error = None
        except Exception as exc:  # handed to the GUI thread, never lost
            value, error = None, exc
        with contextlib.suppress(RuntimeError):
            self._owner._done.emit(serial, value, error)


class LatestJob(QObject):
    """Runs the latest submitted job off the GUI thread.

    A job is ``fn(report, cancelled)``: ``report(value)`` hands a partial result to
    ``on_progress`` on the GUI thread; ``cancelled()`` is true once a newer job was submitted.
    Its return value goes to ``on_done`` (on the GUI thread), unless it was superseded.

    Signals:
        idle: no job is running or waiting.
    """

    idle = Signal()
    _progress = Signal(int, object)
    _done = Signal(int, object, object)

    def __init__(self, parent: QObject | None = None) -> None:
        super().__init__(parent)
        self._serial = 0
        self._running: int | None = None
        self._stop = threading.Event()
        self._waiting: tuple | None = None
        self._handlers: dict[int, tuple] = {}
        # its own thread: a long job elsewhere (a comparison) never delays this one
        self._pool = QThreadPool(self)
        self._pool.setMaxThreadCount(1)
        self._progress.connect(self._on_progress)
        self._done.connect(self._on_done)

    @property
    def busy(self) -> bool:
        return self._running is not None or self._waiting is not None

    def submit(
        self,
        fn: Callable[[Callable[[Any], None], Callable[[], bool]], Any],
        on_done: Callable[[Any], None] | None = None,
        on_progress: Callable[[Any], None] | None = None,
        on_error: Callable[[Exception], None] | None = None,
    ) -> None:
        """Run ``fn`` as soon as the running job (if any) has stopped; older waiting jobs drop."""
        self._serial += 1
        job = (self._serial, fn, on_done, on_progress, on_error)
        if self._running is None:
            self._start(job)
        else:
            self._stop.set()
            self._waiting = job

    def cancel(self) -> None:
        """Drop the waiting job and ask the running one to stop; no result will arrive."""
        self._serial += 1
        self._waiting = None
        self._stop.set()

    def wait(self, msecs: int = 30_000) -> bool:
        """Block until the running job has ended (tests, benchmarks). True when it has."""
        return self._pool.waitForDone(msecs)

    def _start(self, job: tuple) -> None:
        serial, fn, on_done, on_progress, on_error = job
        self._stop = threading.Event()
        self._running = serial
        self._handlers[serial] = (on_done, on_progress, on_error)
        self._pool.start(_Runnable(self, serial, fn, self._stop))

    def _current(self, serial: int) -> bool:
        return serial == self._serial

    def _on_progress(self, serial: int, value: Any) -> None:
        handlers = self._handlers.get(serial)
        if handlers and handlers[1] is not None and self._current(serial):
            handlers[1](value)

    def _on_done(self, serial: int, value: Any, error: Exception | None) -> None:
        on_done, _, on_error = self._handlers.pop(serial, (None, None, None))
        if serial == self._running:
            self._running = None
        if self._current(serial):
            if error is not None:
                if on_error is None:
                    raise error
                on_error(error)
            elif on_done is not None:
                on_done(value)
        if self._waiting is not None and self._running is None:
            job, self._waiting = self._waiting, None
            self._start(job)
        if not self.busy:
            self.idle.emit()
