"""Worker processes for work that must not hold the editor's GIL (holdframe.workers)."""

import os

import pytest

from holdframe.workers import run_in_worker


def test_a_job_runs_in_another_process_and_returns_its_value():
    assert run_in_worker(os.getpid) != os.getpid()
    assert run_in_worker(divmod, 17, 5) == (3, 2)


@pytest.mark.skipif(not hasattr(os, "nice"), reason="Unix niceness")
def test_workers_run_at_a_lower_priority_than_the_editor():
    from holdframe.workers import WORKER_NICENESS

    editor = os.nice(0)  # adds nothing: reads this process's niceness
    assert run_in_worker(os.nice, 0) == min(19, editor + WORKER_NICENESS)
    assert os.nice(0) == editor  # the editor's own priority is untouched


def test_a_jobs_exception_is_raised_in_the_caller():
    with pytest.raises(ValueError, match="invalid literal"):
        run_in_worker(int, "seven")


def test_a_job_that_cannot_be_pickled_runs_in_the_calling_thread():
    here = os.getpid()
    assert run_in_worker(lambda: os.getpid()) == here


def exit_unless_in(pid: int) -> str:
    """Kills a worker process; returns in the process ``pid``."""
    if os.getpid() != pid:
        os._exit(3)
    return "ran in the caller"


def test_a_worker_that_dies_falls_back_to_the_calling_thread(monkeypatch):
    from holdframe import workers

    monkeypatch.setattr(workers, "_broken", 0)  # restored after: other tests keep their pool
    monkeypatch.setattr(workers, "_unavailable", False)
    assert run_in_worker(exit_unless_in, os.getpid()) == "ran in the caller"
    assert workers._broken == 1
    assert run_in_worker(os.getpid) != os.getpid()  # a new pool serves the next job


ORPHANING_EDITOR = """
import multiprocessing
import os
import threading
import time

from holdframe.workers import run_in_worker


def slow_and_large():
    time.sleep(1.0)
    return b"x" * 50_000_000  # more than a pipe holds: handing it back waits for a reader


if __name__ == "__main__":
    run_in_worker(os.getpid)
    threading.Thread(target=run_in_worker, args=(slow_and_large,), daemon=True).start()
    deadline = time.monotonic() + 30  # wait for the pool's workers, however slow the machine
    while not multiprocessing.active_children() and time.monotonic() < deadline:
        time.sleep(0.01)
    print(" ".join(str(p.pid) for p in multiprocessing.active_children()), flush=True)
    os._exit(0)  # as a killed editor would: the pool is never shut down, the job still runs
"""


#: An editor that dies right after its first job is handed to a new worker, before the worker
#: has even started (the worker then has another parent from its first moment).
EDITOR_GONE_AT_ONCE = """
import multiprocessing
import os

from holdframe import workers

if __name__ == "__main__":
    workers._get_pool().submit(os.getpid)
    print(" ".join(str(p.pid) for p in multiprocessing.active_children()), flush=True)
    os._exit(0)
"""


def _running(pid: int) -> bool:
    """Whether process ``pid`` exists and is not a zombie waiting to be reaped."""
    try:
        with open(f"/proc/{pid}/stat") as stat:
            return stat.read().rsplit(")", 1)[1].split()[0] != "Z"
    except FileNotFoundError:
        return False


def _workers_left_running(editor_script: str, tmp_path, wait_seconds: float) -> list[int]:
    """Run ``editor_script`` (it prints its workers' ids and ends without stopping them), wait
    up to ``wait_seconds`` for those workers to end, and return the ids of any still running."""
    import subprocess
    import sys
    import time

    script = tmp_path / "editor.py"
    script.write_text(editor_script)
    done = subprocess.run(
        [sys.executable, str(script)], capture_output=True, text=True, timeout=30, check=True
    )
    workers = [int(pid) for pid in done.stdout.split()]
    assert workers
    deadline = time.monotonic() + wait_seconds
    while any(map(_running, workers)) and time.monotonic() < deadline:
        time.sleep(0.1)
    return [pid for pid in workers if _running(pid)]


@pytest.mark.skipif(not os.path.isdir("/proc"), reason="reads /proc")
def test_workers_end_when_their_editor_ends_without_stopping_them(tmp_path):
    from holdframe.workers import PARENT_CHECK_SECONDS

    wait = 1.0 + 3 * PARENT_CHECK_SECONDS + 5
    assert not _workers_left_running(ORPHANING_EDITOR, tmp_path, wait)


@pytest.mark.skipif(not os.path.isdir("/proc"), reason="reads /proc")
def test_a_worker_started_after_its_editor_died_ends_too(tmp_path):
    from holdframe.workers import PARENT_CHECK_SECONDS

    wait = 3 * PARENT_CHECK_SECONDS + 10  # a worker imports for ≈ 1 s
    assert not _workers_left_running(EDITOR_GONE_AT_ONCE, tmp_path, wait)
