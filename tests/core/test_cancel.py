"""Stopping a retime early (`core.cancel`): a superseded change stops between the filter's
steps, and only the work of the thread that asked."""

from __future__ import annotations

import threading

import numpy as np
import pytest

from holdframe.core.bilateral import FilterParams, retime
from holdframe.core.cancel import Cancelled, checkpoint, stoppable
from holdframe.core.trajectory import Trajectory


def _stroke() -> Trajectory:
    """A move, a pause and a move: every shaping stage has work to do."""
    t = np.linspace(0.0, 3.0, 361)
    x = np.interp(t, [0.0, 1.0, 2.0, 3.0], [0.0, 300.0, 300.0, 600.0])
    return Trajectory(t, np.c_[x, 40.0 * np.sin(3.0 * t)])


def test_a_retime_asks_whether_it_is_still_wanted_between_its_steps():
    asked = []

    def cancelled() -> bool:
        asked.append(True)
        return False

    traj = _stroke()
    with stoppable(cancelled):
        kept = retime(traj, FilterParams(0.15, passes=2))
    # two passes of the kernel, then the shaping's stages
    assert len(asked) >= 6
    np.testing.assert_array_equal(
        kept.source_t, retime(traj, FilterParams(0.15, passes=2)).source_t
    )


@pytest.mark.parametrize("after", [0, 1, 3, 5])
def test_a_retime_no_longer_wanted_stops_at_the_next_step(after):
    asked = []

    def cancelled() -> bool:
        asked.append(True)
        return len(asked) > after

    with stoppable(cancelled), pytest.raises(Cancelled):
        retime(_stroke(), FilterParams(0.15, passes=2))
    assert len(asked) == after + 1  # it stopped at the first step that was told


def test_only_the_thread_that_asked_stops():
    results = []
    with stoppable(lambda: True):
        with pytest.raises(Cancelled):
            checkpoint()
        worker = threading.Thread(target=lambda: results.append(retime(_stroke())))
        worker.start()
        worker.join()
    assert len(results) == 1
    checkpoint()  # outside the block nothing stops
