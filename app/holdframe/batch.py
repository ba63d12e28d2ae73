"""Retime a library of motion files: ``holdframe batch IN... -o OUTDIR`` and `holdframe.batch`.

Each file is retimed exactly as ``holdframe retime IN -o OUT [options]`` would retime it: the
worker calls `holdframe.cli.main` with that command line, in its own process, and keeps the
one-line error of a file that fails while the others go on. The work runs in the calling
process (one job), on a local pool of processes (``jobs``), or on a Dask cluster
(``scheduler="tcp://HOST:PORT"``, the ``dask`` extra). A file whose output is newer than it is
kept (the run can be resumed after an interruption), unless ``force``.

No Qt here.
"""

from __future__ import annotations

import contextlib
import io
import math
import os
import sys
import threading
import time
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from holdframe.core.errors import HoldframeError

#: The summary's file name in OUTDIR (skipped when OUTDIR's folders are inputs again).
SUMMARY_NAME = "holdframe-batch.json"
#: Statuses of a file in the summary.
RETIMED, KEPT, FAILED = "retimed", "kept", "failed"


@dataclass(frozen=True)
class Job:
    """One file to retime: its input and output paths."""

    source: str
    output: str


@dataclass
class FileResult:
    """What became of one file.

    Attributes:
        input, output: the paths.
        status: ``"retimed"``, ``"kept"`` (its output was newer) or ``"failed"``.
        seconds: wall time of its retiming, s (0 when kept).
        error: the one-line error of a failed file (``holdframe: error: …``), else None.
        figures: for a retimed file: ``samples`` and ``duration`` (s) of the input,
            ``bytes`` of the output and, where the output reads back (timed path, BVH),
            ``frames`` and, for a timed path, the timing figures of the retimed motion
            (``share_near_extremes_before``/``after``, ``peak_speed_before``/``after``,
            ``hold_edge_speed_before``/``after``, ``speed_spikes_before``/``after``).
    """

    input: str
    output: str
    status: str
    seconds: float = 0.0
    error: str | None = None
    figures: dict[str, Any] = field(default_factory=dict)


@dataclass
class BatchSummary:
    """The run: every file's `FileResult` in input order, and totals."""

    files: list[FileResult]
    outdir: str
    options: list[str]
    workers: int
    scheduler: str | None
    seconds: float
    #: whether the run was interrupted (Ctrl+C, SIGTERM): the files not done are failed,
    #: "holdframe: interrupted"
    interrupted: bool = False

    @property
    def counts(self) -> dict[str, int]:
        out = {RETIMED: 0, KEPT: 0, FAILED: 0}
        for f in self.files:
            out[f.status] += 1
        return out

    @property
    def failed(self) -> list[FileResult]:
        return [f for f in self.files if f.status == FAILED]

    def as_json(self) -> dict[str, Any]:
        """The JSON summary (``holdframe.batch-summary``, version 1)."""
        return {
            "format": "holdframe.batch-summary",
            "version": 1,
            "outdir": self.outdir,
            "options": self.options,
            "workers": self.workers,
            "scheduler": self.scheduler,
            "seconds": self.seconds,
            "interrupted": self.interrupted,
            "counts": self.counts,
            "files": [asdict(f) for f in self.files],
        }


# -- planning -----------------------------------------------------------------------------------


def _readable(path: Path) -> bool:
    from holdframe import io as formats

    fmt = formats.format_for_path(path)
    return fmt is not None and fmt.read is not None


def expand(inputs: Iterable[str | os.PathLike[str]], outdir: str | Path) -> list[tuple[Path, Path]]:
    """Input files as ``(file, relative output stem)``: files as given (stem = their name),
    folders searched recursively for files a reader takes (``.json``, ``.bvh``; sorted; stem =
    the path under the folder), skipping OUTDIR and hidden files; a file named twice is taken
    once. A missing input is a `HoldframeError`."""
    out_root = Path(outdir).resolve()
    found: list[tuple[Path, Path]] = []
    taken: set[Path] = set()

    def take(file: Path, rel: Path) -> None:
        if file.resolve() not in taken:
            taken.add(file.resolve())
            found.append((file, rel))

    for item in inputs:
        path = Path(item)
        if path.is_dir():
            # OUTDIR inside the folder: its files are outputs of an earlier run, not inputs
            skip_out = out_root != path.resolve() and out_root.is_relative_to(path.resolve())
            for file in sorted(path.rglob("*")):
                rel = file.relative_to(path)
                if any(part.startswith(".") for part in rel.parts) or not file.is_file():
                    continue
                resolved = file.resolve()
                if (skip_out and resolved.is_relative_to(out_root)) or file.name == SUMMARY_NAME:
                    continue
                if _readable(file) and not _is_summary(file):
                    take(file, rel)
        elif path.exists():
            take(path, Path(path.name))
        else:
            raise HoldframeError(f"{item}: no such file or folder")
    return found


def _is_summary(file: Path) -> bool:
    """Whether ``file`` is a batch summary (an earlier run's ``--summary`` in a folder of
    inputs: not a motion to retime)."""
    if file.suffix.lower() != ".json":
        return False
    try:
        with open(file, "rb") as fh:
            return b'"holdframe.batch-summary"' in fh.read(256)
    except OSError:
        return False


def _stem(rel: Path) -> Path:
    """``rel`` without the suffix its reader chose it by (``walk.bvh`` → ``walk``)."""
    from holdframe import io as formats

    fmt = formats.format_for_path(rel)
    name = rel.name
    if fmt is not None:
        for suffix in fmt.suffixes:
            if name.lower().endswith(suffix):
                return rel.with_name(name[: -len(suffix)])
    return rel.with_suffix("")


def plan(
    inputs: Iterable[str | os.PathLike[str]], outdir: str | Path, format: str | None = None
) -> list[Job]:
    """The jobs: each input file and its output in ``outdir`` (subfolders kept), named by
    ``format``'s suffix, else the input's own (a BVH stays BVH, a timed path JSON), as
    ``holdframe retime`` chooses. Two inputs that would write one output are a
    `HoldframeError` naming both; so is finding no input file."""
    from holdframe import io as formats

    if format is not None:
        fmt = formats.writer_for("", format)
    jobs: list[Job] = []
    seen: dict[Path, Path] = {}
    root = Path(outdir)
    found = expand(inputs, outdir)
    sources = {source.resolve() for source, _ in found}
    for source, rel in found:
        if format is None:
            fmt = formats.format_for_path(source)
            fmt = fmt if fmt is not None and fmt.write is not None else formats.FORMATS["json"]
        output = root / fmt.suggested_name(_stem(rel))
        if output in seen:
            raise HoldframeError(
                f"{seen[output]} and {source} would both be written to {output} (give one "
                "folder holding both, whose subfolders are kept apart, or run each into an "
                "OUTDIR of its own)"
            )
        if output.resolve() in sources:
            raise HoldframeError(
                f"{output}: is an input; OUTDIR must not be where the inputs are "
                "(an output would replace a capture or motion)"
            )
        seen[output] = source
        jobs.append(Job(str(source), str(output)))
    if not jobs:
        raise HoldframeError("no motion files (.json, .bvh) found in the inputs")
    return jobs


def check_rate(format: str | None, fps: float | None) -> None:
    """Refuse up front a fixed rate ``fps`` the output ``format`` cannot play (a GIF above 50
    fps), which would fail every file with the same error."""
    if format is not None and fps is not None:
        from holdframe.io.formats import refuse_rate

        refuse_rate(format, float(fps))


#: The file in OUTDIR that says which options its outputs were made with (whatever --summary
#: named: a rerun with a summary elsewhere kept outputs made with other options).
MADE_WITH_NAME = ".holdframe-batch-options"


def last_options(outdir: str | Path, summary_path: str | Path | None = None) -> list[str] | None:
    """The options the outputs in ``outdir`` were made with: from its `MADE_WITH_NAME` file,
    else the summary at ``summary_path`` of the run that wrote them; None when neither says."""
    import json

    for path in (Path(outdir) / MADE_WITH_NAME, summary_path):
        if path is None:
            continue
        try:
            with open(path, encoding="utf-8") as f:
                data = json.load(f)
        except (OSError, ValueError):
            continue
        if not isinstance(data, dict) or data.get("format") not in (
            "holdframe.batch-summary",
            "holdframe.batch-options",
        ):
            continue
        options = data.get("options")
        if data.get("format") == "holdframe.batch-options" and options is None:
            return list(UNFINISHED)  # (a run that did not finish: no options tell its outputs)
        if isinstance(options, list) and all(isinstance(o, str) for o in options):
            return options
    return None


#: What `last_options` gives for OUTDIR after a run that did not finish every file (failed,
#: interrupted): options no run has, so the next one retimes every file.
UNFINISHED = ("(a run that did not finish)",)


def record_options(outdir: str | Path, options: Sequence[str] | None) -> None:
    """Write which options the outputs in ``outdir`` are made with (`MADE_WITH_NAME`); None:
    a run is writing them, or one failed or was stopped (its outputs are of mixed options)."""
    import json

    from holdframe.core.timed_path import write_text_atomic

    made = None if options is None else list(options)
    data = {"format": "holdframe.batch-options", "version": 1, "options": made}
    with contextlib.suppress(OSError):  # (a read-only OUTDIR already failed every file)
        write_text_atomic(Path(outdir) / MADE_WITH_NAME, json.dumps(data) + "\n")


def is_current(job: Job) -> bool:
    """Whether ``job``'s output exists and is newer than its input (the run is resumed)."""
    try:
        return os.stat(job.output).st_mtime_ns > os.stat(job.source).st_mtime_ns
    except OSError:
        return False


# -- one file -----------------------------------------------------------------------------------


class _ThreadStderr(io.TextIOBase):
    """sys.stderr that sends each thread's writes to that thread's capture, if it has one (a
    Dask worker runs several files at once in threads of one process)."""

    def __init__(self, real: Any) -> None:
        self.real = real
        self.local = threading.local()

    def write(self, text: str) -> int:
        target = getattr(self.local, "buffer", None)
        return (target or self.real).write(text)

    def flush(self) -> None:
        target = getattr(self.local, "buffer", None)
        (target or self.real).flush()


_install_lock = threading.Lock()


@contextlib.contextmanager
def _captured_stderr():
    with _install_lock:
        if not isinstance(sys.stderr, _ThreadStderr):
            sys.stderr = _ThreadStderr(sys.stderr)
    proxy = sys.stderr
    buffer = io.StringIO()
    proxy.local.buffer = buffer
    try:
        yield buffer
    finally:
        proxy.local.buffer = None


def retime_file(source: str, output: str, options: Sequence[str] = ()) -> dict[str, Any]:
    """Retime one file as ``holdframe retime SOURCE -o OUTPUT OPTIONS…`` does (in this process)
    and measure it: a `FileResult` as a dict. Never raises for a bad file: its one-line error
    is the result."""
    from holdframe.cli import main

    start = time.perf_counter()
    with _captured_stderr() as err:
        try:
            code = main(["retime", source, "-o", output, *options])
        except SystemExit as exc:
            code = exc.code if isinstance(exc.code, int) else 2
        except Exception as exc:  # a bug, not the file's fault: still one line, still one file
            code = 2
            err.write(f"holdframe: error: {type(exc).__name__}: {exc}\n")
    seconds = time.perf_counter() - start
    # what went wrong, without the notes a run prints beside it (tracks renamed, left out)
    said = [line for line in err.getvalue().splitlines() if not line.startswith("holdframe: note:")]
    message = " ".join(" ".join(said).split())
    # a reader names the file by its name alone: the summary and the failure line give the
    # path (two folders' files of one name are told apart, and the name is not said twice)
    named = f"holdframe: error: {os.path.basename(source)}: "
    if message.startswith(named) and os.path.basename(source) != source:
        message = f"holdframe: error: {source}: " + message.removeprefix(named)
    if code != 0:
        message = message or f"holdframe: error: retime exited with status {code}"
        return asdict(FileResult(source, output, FAILED, seconds, message))
    return asdict(FileResult(source, output, RETIMED, seconds, None, _figures(source, output)))


def _figures(source: str, output: str) -> dict[str, Any]:
    """A retimed file's figures (see `FileResult`); what cannot be measured is left out. A
    scene of several tracks gets them per track too (``tracks``: each with its ``name``),
    with the samples summed and the scene's span (offsets included) as its duration."""
    from holdframe import io as formats
    from holdframe.core.timed_path import TimedPath
    from holdframe.sources.bvh import BVH

    figures: dict[str, Any] = {}
    with contextlib.suppress(OSError):
        figures["bytes"] = os.path.getsize(output)
    scene = _scene_tracks(output)
    if scene is not None:
        tracks = [{"name": name, **_timed_figures(doc)} for name, _offset, doc in scene]
        starts = [offset + doc.original.start for _name, offset, doc in scene]
        ends = [offset + doc.original.end for _name, offset, doc in scene]
        figures.update(
            samples=sum(len(doc.original) for _name, _offset, doc in scene),
            duration=float(max(ends) - min(starts)),  # the scene's span, offsets included
            tracks=tracks,
        )
        return figures
    try:
        doc = formats.read(source)
        if isinstance(doc, BVH):
            figures.update(samples=len(doc.frames), duration=float(doc.duration))
        else:
            figures.update(samples=len(doc.original), duration=float(doc.original.duration))
        back = formats.read(output) if _readable(Path(output)) else None
    except HoldframeError:
        return figures
    if isinstance(back, BVH):
        figures["frames"] = len(back.frames)
    elif isinstance(back, TimedPath):
        figures.update(_timed_figures(back))
    return figures


def _scene_tracks(output: str) -> list[tuple[str, float, Any]] | None:
    """Each track of a written scene of several tracks as (name, offset s, `TimedPath`); None
    for any other file (a one-motion file, an export, an unreadable one)."""
    from holdframe.core.timed_path import (
        only_track,
        parse_json_text,
        read_text,
        timed_path_from_json,
    )

    if not output.endswith(".json") or not _readable(Path(output)):
        return None
    try:  # (a one-motion file is read once, by the caller: only a scene's head says "tracks")
        with open(output, "rb") as fh:
            if b'"tracks"' not in fh.read(512):
                return None
    except OSError:
        return None
    try:
        data = parse_json_text(read_text(output), output)
        tracks = data.get("tracks") if isinstance(data, dict) else None
        if not isinstance(tracks, list) or len(tracks) < 2:
            return None
        return [
            (
                str(t.get("name", "")),
                float(t.get("offset", 0.0)),
                timed_path_from_json(only_track({**data, "tracks": [t]})),
            )
            for t in tracks
        ]
    except (HoldframeError, AttributeError, TypeError, ValueError):
        return None


def _timed_figures(back) -> dict[str, Any]:
    """The timing figures of a retimed `TimedPath` (none when it has no result)."""
    figures: dict[str, Any] = {"samples": len(back.original), "duration": back.original.duration}
    if back.retimed is None:
        return figures
    from holdframe.core.metrics import timing_figures

    figures["frames"] = len(back.retimed)
    if back.original.dim == back.retimed.dim:
        measured = timing_figures(back.original, back.retimed, back.source_t, on_path=True)
        for key in (
            "share_near_extremes_before",
            "share_near_extremes_after",
            "peak_speed_before",
            "peak_speed_after",
            "hold_edge_speed_before",
            "hold_edge_speed_after",
            "speed_spikes_before",
            "speed_spikes_after",
        ):
            value = float(getattr(measured, key))
            figures[key] = value if math.isfinite(value) else None
    return figures


#: In a pool worker: whether the run was interrupted (`_stop`), and whether a file is being
#: retimed now (an interruption between files must not raise out of the pool's own loop).
_stopping = False
_in_job = False


def _start_pool_worker() -> None:
    """A pool worker's start: Ctrl+C (or the run's own SIGINT, `_run_pool`) stops the file
    being retimed, which cleans up as the command does, and every file queued after it."""
    import signal

    signal.signal(signal.SIGINT, _stop)


def _stop(_signum, _frame) -> None:
    global _stopping
    first, _stopping = not _stopping, True
    if first and _in_job:
        raise KeyboardInterrupt


def _interrupted(job: Job) -> dict[str, Any]:
    """The result of a file queued before the run was interrupted: not started."""
    return asdict(FileResult(job.source, job.output, FAILED, 0.0, "holdframe: interrupted"))


def _retime_job(job: Job, options: Sequence[str]) -> dict[str, Any]:
    global _in_job
    if _stopping:
        return _interrupted(job)
    _in_job = True
    try:
        return retime_file(job.source, job.output, options)
    finally:
        _in_job = False


# -- the run ------------------------------------------------------------------------------------


class Progress:
    """A one-line progress bar on a text stream: ``[####....] 12/200 files, 1 failed, 3.4/s``."""

    def __init__(self, total: int, stream: Any = None, width: int = 30) -> None:
        self.total, self.stream, self.width = total, stream or sys.stderr, width
        self.done = self.failed = 0
        self.start = time.perf_counter()

    def update(self, result: FileResult) -> None:
        self.done += 1
        self.failed += result.status == FAILED
        filled = round(self.width * self.done / max(self.total, 1))
        rate = self.done / max(time.perf_counter() - self.start, 1e-9)
        line = (
            f"\r[{'#' * filled}{'.' * (self.width - filled)}] {self.done}/{self.total} files"
            f"{f', {self.failed} failed' if self.failed else ''}, {rate:.1f}/s"
        )
        with contextlib.suppress(Exception):
            self.stream.write(line)
            if self.done == self.total:
                self.stream.write("\n")
            self.stream.flush()


def retime_options(
    format: str | None = None,
    fps: float | None = None,
    sigma_s: float | None = None,
    sigma_v: float | str | None = None,
    passes: int | None = None,
    strength: float | None = None,
    ease: float | None = None,
    exaggeration: float | None = None,
    accent: float | None = None,
    ends: str | None = None,
) -> list[str]:
    """The ``holdframe retime`` options of these settings (None: the file's or the default;
    ``sigma_v="auto"``: automatic). Numbers are written with all their digits."""
    out: list[str] = []
    if format is not None:
        out += ["--format", str(format)]
    if ends is not None:
        out += ["--ends", str(ends)]
    for flag, value in (
        ("--fps", fps),
        ("--sigma-s", sigma_s),
        ("--passes", passes),
        ("--strength", strength),
        ("--ease", ease),
        ("--exaggeration", exaggeration),
        ("--accent", accent),
    ):
        if value is not None:  # (fps=12 and 12.0 are one option: a rerun keeps its files)
            number = isinstance(value, int | float) and not isinstance(value, bool)
            text = repr(float(value)) if number and flag != "--passes" else str(value)
            out += [flag, text]
    if sigma_v is not None:
        out += ["--sigma-v", sigma_v if isinstance(sigma_v, str) else repr(float(sigma_v))]
    return out


def run(
    jobs: Sequence[Job],
    options: Sequence[str] = (),
    *,
    workers: int = 1,
    scheduler: str | None = None,
    force: bool = False,
    on_result: Callable[[FileResult], None] | None = None,
    outdir: str = "",
    on_interrupted: Callable[[BatchSummary], None] | None = None,
    made_with: Sequence[str] | None = None,
) -> BatchSummary:
    """Retime ``jobs`` with the ``holdframe retime`` ``options``: in this process (one worker),
    on ``workers`` local processes, or on the Dask cluster at ``scheduler``. ``on_result`` is
    called as each file finishes (kept ones first); ``on_interrupted`` with the summary of what
    was done when the run is interrupted (then the interruption goes on up). ``made_with``:
    the options the outputs already there were made with (`last_options`); when they are
    not ``options``, no output is kept (a rerun with new settings wrote nothing new)."""
    start = time.perf_counter()
    results: dict[int, FileResult] = {}
    todo: list[int] = []
    if made_with is not None and list(made_with) != list(options):
        force = True
    if outdir and (force or made_with is None):
        record_options(outdir, None)  # (until every file is done with these options)
    for i, job in enumerate(jobs):
        if not force and is_current(job):
            results[i] = FileResult(job.source, job.output, KEPT)
            if on_result:
                on_result(results[i])
        else:
            todo.append(i)
    for job in jobs:
        Path(job.output).parent.mkdir(parents=True, exist_ok=True)

    def finish(i: int, raw: dict[str, Any]) -> None:
        results[i] = FileResult(**raw)
        if on_result:
            on_result(results[i])

    began_ns = time.time_ns()

    def unfinished(job: Job) -> FileResult:
        """A file with no result when the run was interrupted: retimed if its output was
        written in this run (whole: it is written atomically), else not done."""
        with contextlib.suppress(OSError):
            if os.stat(job.output).st_mtime_ns >= began_ns:
                return FileResult(job.source, job.output, RETIMED)
        return FileResult(**_interrupted(job))

    def summary(interrupted: bool = False) -> BatchSummary:
        files = [results[i] if i in results else unfinished(jobs[i]) for i in range(len(jobs))]
        seconds = time.perf_counter() - start
        return BatchSummary(files, outdir, list(options), workers, scheduler, seconds, interrupted)

    try:
        if scheduler is not None:
            workers = _run_dask(scheduler, jobs, todo, options, finish)
        elif workers <= 1 or len(todo) <= 1:
            for i in todo:
                finish(i, _retime_job(jobs[i], options))
        else:
            _run_pool(workers, jobs, todo, options, finish)
    except BaseException as exc:
        # interrupted (Ctrl+C; SIGTERM, the command's `Terminated`): the summary says what this
        # run did (the last run's stayed, as if it were this one's)
        if on_interrupted is not None and not isinstance(exc, Exception):
            with contextlib.suppress(Exception):
                on_interrupted(summary(interrupted=True))
        raise
    done = summary()
    if outdir:  # every file made with ``options``; else the next run redoes them all
        record_options(outdir, None if done.failed else options)
    return done


def in_starting_worker() -> bool:
    """Whether this process is a worker still starting (importing the caller's script)."""
    import multiprocessing

    return bool(getattr(multiprocessing.current_process(), "_inheriting", False))


def _run_pool(workers, jobs, todo, options, finish) -> None:
    import multiprocessing

    # forkserver: workers start from a clean process (no threads or open files of the caller)
    method = "forkserver" if "forkserver" in multiprocessing.get_all_start_methods() else "spawn"
    ctx = multiprocessing.get_context(method)
    with ProcessPoolExecutor(
        max_workers=workers, mp_context=ctx, initializer=_start_pool_worker
    ) as pool:
        pending: dict[Future, int] = {pool.submit(_retime_job, jobs[i], options): i for i in todo}
        try:
            while pending:
                done, _ = wait(pending, return_when=FIRST_COMPLETED)
                for fut in done:
                    i = pending.pop(fut)
                    finish(i, _result_of(fut, jobs[i]))
        except BaseException:
            # interrupted (Ctrl+C, SIGTERM): nothing queued starts, and the files being
            # retimed stop and clean up, so the run ends at once (queued files ran on for
            # half a minute) and every output there is was finished before it
            for fut in pending:
                fut.cancel()
            _interrupt_workers(pool)
            raise


def _interrupt_workers(pool: ProcessPoolExecutor) -> None:
    """Send each of the pool's worker processes SIGINT (`_stop`)."""
    import signal

    for process in list(getattr(pool, "_processes", {}).values()):
        with contextlib.suppress(OSError, ValueError, AttributeError):
            os.kill(process.pid, signal.SIGINT)


def _result_of(fut: Future, job: Job) -> dict[str, Any]:
    try:
        return fut.result()
    except Exception as exc:  # the worker process died (out of memory, killed)
        message = f"holdframe: error: {job.source}: the worker stopped ({type(exc).__name__})"
        return asdict(FileResult(job.source, job.output, FAILED, 0.0, message))


def check_scheduler(scheduler: str | None) -> None:
    """Refuse (`HoldframeError`) a ``--scheduler`` that is no scheduler's address, before any
    folder is made for the run (None: no scheduler)."""
    import re

    address = r"(tcp|tls|inproc|ucx|ws|wss)://[^\s/:]+(:\d+)?/?"
    if scheduler is not None and not re.fullmatch(address, scheduler):
        raise HoldframeError(f"--scheduler {scheduler!r}: not an address (give tcp://HOST:PORT)")


def _dask_client(scheduler: str):
    try:
        from distributed import Client
    except ImportError:
        raise HoldframeError(
            "--scheduler needs Dask's distributed scheduler: pip install 'holdframe[dask]'"
        ) from None
    check_scheduler(scheduler)
    try:
        return Client(scheduler, timeout=10, set_as_default=False)
    except (OSError, TimeoutError) as exc:
        raise HoldframeError(f"--scheduler {scheduler}: cannot connect ({exc})") from None
    except (MemoryError, ValueError):  # what answered is not a Dask scheduler (its reply
        # was read as a message of absurd size or shape); the half-made client, collected
        # later, would print a traceback of its own: it is told to go quietly
        _quiet_client_teardown()
        raise HoldframeError(
            f"--scheduler {scheduler}: cannot connect (what answered there is not a Dask scheduler)"
        ) from None


def _quiet_client_teardown() -> None:
    """Drop the "Exception ignored in Client.__del__" report of a client that never
    connected (its teardown times out); any other unraisable report is printed as before."""
    import sys

    before = sys.unraisablehook

    def hook(info) -> None:
        where = getattr(info.object, "__qualname__", "")
        if where != "Client.__del__":
            before(info)

    sys.unraisablehook = hook


def _absolute(job: Job) -> Job:
    """``job`` with absolute paths (resolved against this process's folder)."""
    return Job(os.path.abspath(job.source), os.path.abspath(job.output))


def _run_dask(scheduler, jobs, todo, options, finish) -> int:
    """Run the files on the cluster; returns its number of workers."""
    from distributed import as_completed

    with _dask_client(scheduler) as client:
        workers = len(client.scheduler_info(n_workers=-1).get("workers", {}))
        # a worker runs in a folder of its own: it is given the paths whole (results name the
        # files as they were given)
        whole = {i: _absolute(jobs[i]) for i in todo}
        stop = f"holdframe-stop-{os.getpid()}-{time.time_ns()}"
        futures = {
            client.submit(_dask_job, whole[i], list(options), stop, pure=False): i for i in todo
        }
        try:
            for fut in as_completed(list(futures), loop=client.loop):
                i = futures[fut]
                try:
                    raw = fut.result()
                    raw["input"], raw["output"] = jobs[i].source, jobs[i].output
                    if raw.get("error"):
                        raw["error"] = raw["error"].replace(whole[i].source, jobs[i].source)
                except Exception as exc:
                    message = f"holdframe: error: {jobs[i].source}: the worker failed ({exc})"
                    raw = asdict(FileResult(jobs[i].source, jobs[i].output, FAILED, 0.0, message))
                finish(i, raw)
        except BaseException:
            _stop_cluster_run(client, stop, list(futures))
            raise
    return workers


def _dask_job(job: Job, options: Sequence[str], stop: str) -> dict[str, Any]:
    """`_retime_job` on a Dask worker: not started once the run is stopped (``stop``, the
    name of its `distributed.Event`)."""
    from distributed import Event

    return _interrupted(job) if Event(stop).is_set() else _retime_job(job, options)


def _stop_cluster_run(client, stop: str, futures: list) -> None:
    """An interrupted run on a cluster: no file not yet started starts, and the command waits
    for the files being written (a worker cannot be stopped half-way), so none appears after
    it has exited. A second Ctrl+C leaves them to the cluster."""
    from distributed import Event

    with contextlib.suppress(Exception):
        Event(stop, client=client).set()
        left = [f for f in futures if not f.done()]
        if left:
            sys.stderr.write(
                "holdframe: interrupted: waiting for the files the cluster is writing "
                "(Ctrl+C again leaves them)\n"
            )
            sys.stderr.flush()
            client.gather(left, errors="skip")


def refuse_summary_over_files(summary: str, jobs: Sequence[Job], name: str = "summary") -> None:
    """Refuse (`HoldframeError`) a summary path that is one of the batch's inputs or outputs
    (a motion, or a result the next run would keep as current), by name or by file (a link,
    a hard link). ``name``: what the message calls the path (the CLI's ``--summary``)."""
    from holdframe.cli import refuse_overwriting_inputs

    if summary == "-":
        return
    where = os.path.realpath(summary)
    for job in jobs:
        for path, what in ((job.source, "an input"), (job.output, "an output")):
            if os.path.realpath(path) == where:
                raise HoldframeError(
                    f"{name} {summary}: is {what} of the batch ({path}); writing the "
                    "summary there would replace it"
                )
    refuse_overwriting_inputs([j.source for j in jobs], summary, what="an input of the batch")


def write_summary(summary: BatchSummary, path: str | Path) -> None:
    """Write the JSON summary atomically (``-``: stdout)."""
    import json

    from holdframe.core.timed_path import write_text_atomic

    write_text_atomic(path, json.dumps(summary.as_json(), indent=1, allow_nan=False) + "\n")


def check_options(options: Sequence[str]) -> None:
    """Refuse bad ``holdframe retime`` options up front (a `HoldframeError` with the CLI's
    message, the option named as the API's keyword: ``fps: must be …``), rather than failing
    every file with the same error."""
    import re

    from holdframe.cli import PROG, build_parser

    with _captured_stderr() as err:
        try:
            build_parser().parse_args(["retime", "-", "-o", "-", *options])
        except SystemExit:
            message = " ".join(err.getvalue().split()).removeprefix(f"{PROG}: error: ")
            message = re.sub(
                r"argument --([a-z-]+)", lambda m: m.group(1).replace("-", "_"), message
            )
            raise HoldframeError(message or "bad options") from None


class _CallableModule(type(sys)):
    """``holdframe.batch(...)`` is the API function (`holdframe.api.batch`) even once this
    module is imported, which makes ``holdframe.batch`` the module."""

    def __call__(self, *args: Any, **kwargs: Any) -> BatchSummary:
        from holdframe.api import batch

        return batch(*args, **kwargs)


sys.modules[__name__].__class__ = _CallableModule
