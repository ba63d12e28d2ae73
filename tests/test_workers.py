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
