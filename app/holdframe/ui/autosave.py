"""One autosave per editor window, encoded and written off the GUI thread.

Each window owns ``autosave-<id>.json`` in the data folder and holds an exclusive lock on
``autosave-<id>.lock`` while it lives, so another window (or another Holdframe) never removes or
offers it. After a crash the operating system drops the lock; the next start finds the
autosave unlocked and offers it.

The GUI thread only takes a snapshot of the document (`Document.snapshot`: references to
immutable arrays and a copy of the small settings). A worker thread hands it to a worker
process (`holdframe.workers`), which encodes and writes it atomically: encoding is Python work,
and in a thread of the editor's own process it would take the GIL from the GUI thread for up
to a second on a long capture. A snapshot submitted while another is being written supersedes
any still waiting (only the newest is written).
"""

from __future__ import annotations

import contextlib
import os
import threading
import uuid
from collections.abc import Callable
from pathlib import Path
from typing import Any

from holdframe.core.errors import HoldframeError
from holdframe.core.timed_path import write_json_atomic
from holdframe.workers import run_in_worker

try:
    import fcntl
except ImportError:  # not on Windows: there every autosave counts as unlocked but our own
    fcntl = None  # type: ignore[assignment]

PREFIX = "autosave-"
#: The single autosave file of Holdframe before one per window (still offered after a crash).
LEGACY_NAME = "autosave.json"


def _try_lock(path: Path) -> int | None:
    """An open descriptor holding an exclusive lock on ``path``, or None if another holds it."""
    fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o600)
    if fcntl is None:
        return fd
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        os.close(fd)
        return None
    return fd


class Autosaver:
    """The autosave of one window: ``submit`` a snapshot, ``discard`` it, ``wait`` for the disk.

    ``encode(snapshot)`` turns a snapshot into the JSON object to write; it runs in a worker
    process when it and the snapshot can be pickled (a module-level function), else on the
    worker thread. ``on_error(message)`` is called on the worker thread when a write fails.
    """

    def __init__(
        self,
        folder: Path,
        encode: Callable[[Any], dict[str, Any]],
        on_error: Callable[[str], None] | None = None,
    ) -> None:
        self.folder = Path(folder)
        self.id = f"{os.getpid()}-{uuid.uuid4().hex[:8]}"
        self.path = self.folder / f"{PREFIX}{self.id}.json"
        self.lock_path = self.folder / f"{PREFIX}{self.id}.lock"
        self._encode = encode
        self._on_error = on_error
        self._lock_fd: int | None = None
        self._cond = threading.Condition()
        self._pending: Any = None
        self._want_file = False
        self._writing = False
        self._stopped = False
        self._thread: threading.Thread | None = None
        #: snapshots written (for tests and the status bar)
        self.writes = 0

    # -- the GUI thread's side ----------------------------------------------------------------
    def submit(self, snapshot: Any) -> None:
        """Write ``snapshot`` soon, off this thread; supersedes one not yet written."""
        self._ensure_lock()
        with self._cond:
            self._pending = snapshot
            self._want_file = True
            self._start()
            self._cond.notify_all()

    def discard(self) -> None:
        """Remove the autosave (now, or right after a write in progress ends)."""
        with self._cond:
            self._pending = None
            self._want_file = False
            if not self._writing:
                self._unlink()

    def wait(self, timeout: float = 30.0) -> bool:
        """Block until nothing is waiting or being written; False on timeout."""
        with self._cond:
            return self._cond.wait_for(
                lambda: self._pending is None and not self._writing, timeout=timeout
            )

    def close(self) -> None:
        """Remove the autosave and its lock, and stop the worker (the window closes)."""
        self.discard()
        with self._cond:
            self._stopped = True
            self._cond.notify_all()
        if self._thread is not None:
            self._thread.join(timeout=30.0)
        self.release_lock()
        with contextlib.suppress(OSError):
            self.lock_path.unlink()

    def release_lock(self) -> None:
        """Drop the lock (as a crash would): another window may now offer this autosave."""
        if self._lock_fd is not None:
            with contextlib.suppress(OSError):
                os.close(self._lock_fd)
            self._lock_fd = None

    # -- the worker ---------------------------------------------------------------------------
    def _start(self) -> None:
        if self._thread is None or not self._thread.is_alive():
            self._thread = threading.Thread(
                target=self._run, name=f"holdframe-autosave-{self.id}", daemon=True
            )
            self._thread.start()

    def _run(self) -> None:
        while True:
            with self._cond:
                self._cond.wait_for(lambda: self._pending is not None or self._stopped)
                if self._pending is None:
                    return
                snapshot, self._pending = self._pending, None
                self._writing = True
            error = self._write(snapshot)
            with self._cond:
                self._writing = False
                if not self._want_file:  # discarded while it was being written
                    self._unlink()
                self._cond.notify_all()
            if error and self._on_error is not None:
                self._on_error(error)

    def _write(self, snapshot: Any) -> str:
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
            run_in_worker(encode_and_write, self.path, self._encode, snapshot)
        except (HoldframeError, OSError, MemoryError) as exc:
            return str(exc)
        self.writes += 1
        return ""

    def _unlink(self) -> None:
        with contextlib.suppress(OSError):
            self.path.unlink()

    def _ensure_lock(self) -> None:
        if self._lock_fd is None:
            with contextlib.suppress(OSError):
                self.folder.mkdir(parents=True, exist_ok=True)
                self._lock_fd = _try_lock(self.lock_path)


def encode_and_write(path: Path, encode: Callable[[Any], dict[str, Any]], snapshot: Any) -> None:
    """Write ``encode(snapshot)`` to ``path`` atomically (in a worker process)."""
    write_json_atomic(path, encode(snapshot))


def orphaned_autosaves(folder: Path, own: Autosaver | None = None) -> list[Path]:
    """Autosaves in ``folder`` whose window is gone (their lock is free), newest first.

    Lock files left by windows that are gone without an autosave (one killed before its
    first write) are removed on the way."""
    found = []
    with contextlib.suppress(OSError):
        for lock in Path(folder).glob(f"{PREFIX}*.lock"):
            if (own is not None and lock == own.lock_path) or lock.with_suffix(".json").exists():
                continue
            fd = None
            with contextlib.suppress(OSError):
                fd = _try_lock(lock)
            if fd is not None:  # no window holds it
                os.close(fd)
                with contextlib.suppress(OSError):
                    lock.unlink()
        for path in Path(folder).glob(f"{PREFIX}*.json"):
            if own is not None and path == own.path:
                continue
            lock = path.with_suffix(".lock")
            fd = None
            with contextlib.suppress(OSError):
                fd = _try_lock(lock)
            if fd is None:
                continue  # a live window holds it
            os.close(fd)
            found.append(path)
        legacy = Path(folder) / LEGACY_NAME
        if legacy.is_file():
            found.append(legacy)

    def modified(p: Path) -> float:
        try:
            return p.stat().st_mtime
        except OSError:
            return 0.0

    return sorted(found, key=modified, reverse=True)


def remove_orphan(path: Path) -> None:
    """Remove an orphaned autosave and its lock file."""
    for p in (path, path.with_suffix(".lock")):
        with contextlib.suppress(OSError):
            p.unlink()
