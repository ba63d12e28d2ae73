"""Work that must not share the editor's interpreter lock, run in worker processes (no Qt).

Python threads take turns holding the GIL. A thread that encodes a 30 MB autosave or compares
every method in Python code makes the GUI thread wait up to the switch interval (5 ms) at every
hand-over, hundreds of times a change: a σs drag on a capture stalled for up to a second while
an autosave was written. `run_in_worker` runs such a function in another interpreter; the
calling background thread only waits for its result (without holding the GIL).

The processes are spawned (not forked: forking a process that runs Qt threads is unsafe) on
first need and kept for the next job. When the arguments cannot be pickled (a kind registered
at run time, a test's local function) or no process can be started, the function runs in the
calling thread as before.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import pickle
import threading
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from typing import Any, TypeVar

#: Worker processes: an autosave and a comparison can run at the same time.
WORKERS = 2
#: How much lower the workers' scheduling priority is than the editor's (Unix niceness, 0–19).
#: On a machine with as many busy workers as cores, a worker at the editor's priority takes
#: half the GUI thread's CPU time, and a change that takes 15 ms takes 30–60 ms; at this
#: niceness the scheduler gives the editor what it asks for first, and the workers the rest.
WORKER_NICENESS = 15

T = TypeVar("T")

_lock = threading.Lock()
_pool: ProcessPoolExecutor | None = None
_unavailable = False


def _get_pool() -> ProcessPoolExecutor | None:
    global _pool, _unavailable
    with _lock:
        if _pool is None and not _unavailable:
            try:
                spawn = multiprocessing.get_context("spawn")
                _pool = ProcessPoolExecutor(
                    WORKERS, mp_context=spawn, initializer=_start_worker, initargs=(os.getpid(),)
                )
            except (OSError, ValueError, ImportError):
                _unavailable = True  # e.g. no semaphores in a sandbox: run in the thread
        return _pool


#: Broken pools (a worker died) after which jobs stay in the calling thread: a worker that cannot
#: start at all (say, a main module it cannot import) would otherwise be spawned for every job.
MAX_BROKEN_POOLS = 2
_broken = 0


def _drop(pool: ProcessPoolExecutor) -> None:
    """Forget a broken pool (a worker was killed); the next job starts a new one."""
    global _pool, _broken, _unavailable
    with _lock:
        if _pool is pool:
            _pool = None
            _broken += 1
            _unavailable = _broken >= MAX_BROKEN_POOLS
    pool.shutdown(wait=False, cancel_futures=True)


#: How often (seconds) a worker checks that the editor that started it is still running.
PARENT_CHECK_SECONDS = 1.0


def _start_worker(editor: int) -> None:
    """Run in each worker as it starts: yield the CPU to the editor (`WORKER_NICENESS`), and
    end with the editor, whose process id is ``editor``.

    A worker whose editor was killed (or ended without shutting the pool down) would otherwise
    finish its job and then wait forever to hand back the result, holding its memory. The
    editor passes its id: a worker that starts only after its editor has died (importing takes
    a second) would read its new parent's id instead and wait for that one.
    """
    if hasattr(os, "nice"):  # Unix; elsewhere the workers keep the default priority
        with contextlib.suppress(OSError):  # not allowed here: keep the default
            os.nice(WORKER_NICENESS)

    def end_with_the_editor() -> None:
        while os.getppid() == editor:
            time.sleep(PARENT_CHECK_SECONDS)
        os._exit(0)

    threading.Thread(target=end_with_the_editor, name="end with the editor", daemon=True).start()


def _call(payload: bytes) -> Any:
    fn, args, kwargs = pickle.loads(payload)
    return fn(*args, **kwargs)


def run_in_worker(fn: Callable[..., T], *args: Any, **kwargs: Any) -> T:
    """``fn(*args, **kwargs)`` in a worker process; blocks the calling thread until it returns.

    Exceptions raised by ``fn`` are raised here. Call it from a background thread, never from
    the GUI thread. Falls back to calling ``fn`` here when it or its arguments cannot be pickled,
    or when no worker process can run.
    """
    try:
        payload = pickle.dumps((fn, args, kwargs), protocol=pickle.HIGHEST_PROTOCOL)
    except (pickle.PicklingError, AttributeError, TypeError):
        return fn(*args, **kwargs)
    pool = _get_pool()
    if pool is None:
        return fn(*args, **kwargs)
    try:
        future = pool.submit(_call, payload)
    except (BrokenProcessPool, RuntimeError):  # broken, or shut down at exit
        _drop(pool)
        return fn(*args, **kwargs)
    try:
        return future.result()
    except BrokenProcessPool:
        _drop(pool)
        return fn(*args, **kwargs)


def shutdown() -> None:
    """Stop the worker processes (they are started again on the next job)."""
    global _pool
    with _lock:
        pool, _pool = _pool, None
    if pool is not None:
        pool.shutdown(wait=True, cancel_futures=True)
