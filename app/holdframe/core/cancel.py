"""Stopping long core work early when its result is no longer wanted (no Qt).

A caller that may lose interest (the editor, when a newer change supersedes one filtering in
the background) runs the work inside ``stoppable(cancelled)``; the work calls `checkpoint()`
between its steps, which raises `Cancelled` once ``cancelled()`` is true. Work run outside
`stoppable` never stops: `checkpoint()` costs one attribute lookup there.

The check is per thread, so work on other threads (the GUI's own, another worker's) is not
affected.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager


class Cancelled(Exception):
    """The work was stopped at a `checkpoint` because its result is no longer wanted."""


_local = threading.local()


@contextmanager
def stoppable(cancelled: Callable[[], bool]) -> Iterator[None]:
    """Within this block `checkpoint()` raises `Cancelled` once ``cancelled()`` is true."""
    before = getattr(_local, "cancelled", None)
    _local.cancelled = cancelled
    try:
        yield
    finally:
        _local.cancelled = before


def checkpoint() -> None:
    """Raise `Cancelled` if the work of this thread is no longer wanted (see `stoppable`)."""
    cancelled = getattr(_local, "cancelled", None)
    if cancelled is not None and cancelled():
        raise Cancelled
