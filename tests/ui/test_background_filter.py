"""A change whose method would take longer than a frame runs off the GUI thread (issue 10)."""

from __future__ import annotations

import json
import threading

import numpy as np
import pytest

from holdframe.core.cancel import Cancelled
from holdframe.core.methods import fresh_work, run_method
from holdframe.core.timed_path import only_track
from holdframe.resources import asset
from holdframe.sources.bvh import load_bvh
from holdframe.ui.document import LIVE_WORK_MAX_VALUES, Motion
from tests.ui.settle import settle

WALK = asset("examples/mocap/cmu_131_01_start_walk_stop.bvh")


@pytest.fixture
def walk(window):
    """The editor with the 1,000-frame CMU walk open (114 values a pose)."""
    window.doc.set_motion(Motion.from_bvh(load_bvh(WALK)), "walk")
    window.doc.wait_for_figures()
    return window


def settings_with(doc, **changes):
    return {**doc.settings["animation-bilateral"], **changes}


def test_more_passes_on_a_capture_filter_off_the_gui_thread_and_then_show(walk, qtbot):
    doc, panel = walk.doc, walk.panel
    before = doc.result
    assert fresh_work("animation-bilateral", doc.original, settings_with(doc, passes=4)) > (
        LIVE_WORK_MAX_VALUES
    )
    shown = []
    doc.resultChanged.connect(lambda: shown.append(doc.result))
    panel.passes.setValue(4)  # the Passes control, as a user sets it
    # the change returned at once: the last result stays shown while the method runs
    assert doc.filtering and doc.result is before and shown == []
    assert walk.statusBar().currentMessage() == walk.FILTERING_MESSAGE
    qtbot.waitUntil(lambda: not doc.filtering, timeout=20_000)
    assert len(shown) == 1 and doc.result.params["passes"] == 4
    expected = run_method("animation-bilateral", doc.original, settings_with(doc))
    np.testing.assert_array_equal(doc.result.grid_warp, expected.grid_warp)
    assert walk.statusBar().currentMessage() == ""


def test_a_newer_change_supersedes_one_still_filtering(walk, qtbot):
    doc, panel = walk.doc, walk.panel
    shown = []
    doc.resultChanged.connect(lambda: shown.append(doc.result.params["passes"]))
    for passes in (3, 5, 6):
        panel.passes.setValue(passes)
    qtbot.waitUntil(lambda: not doc.filtering, timeout=30_000)
    settle(doc)  # anything superseded would have arrived by now
    assert shown == [6]  # the runs overtaken (running or waiting) never showed


def test_undo_while_filtering_returns_to_the_shown_result(walk, qtbot):
    doc, panel = walk.doc, walk.panel
    before = doc.result
    panel.passes.setValue(4)
    assert doc.filtering
    doc.undo_stack.undo()
    assert not doc.filtering and doc.result.params["passes"] == 1
    settle(doc)
    assert doc.result.params["passes"] == 1  # the run that was under way never shows
    np.testing.assert_array_equal(doc.result.grid_warp, before.grid_warp)


def test_saving_while_filtering_saves_the_result_of_the_settings_saved(walk, qtbot, tmp_path):
    doc, panel = walk.doc, walk.panel
    panel.passes.setValue(4)
    assert doc.filtering
    path = tmp_path / "walk.json"
    assert walk.save_to(path)
    assert not doc.filtering and doc.result.params["passes"] == 4
    saved = only_track(json.loads(path.read_text()))  # the one track of the scene
    expected = run_method("animation-bilateral", doc.original, settings_with(doc))
    assert saved["filter"]["passes"] == 4
    np.testing.assert_allclose(saved["retimed"]["source_t"], expected.source_t, rtol=0, atol=1e-9)


def test_a_kept_sigma_s_change_and_a_small_motion_stay_within_the_change(window):
    window.open_example("stroke")  # small: every method runs within the change
    doc = window.doc
    window.panel.passes.setValue(5)
    assert not doc.filtering and doc.result.params["passes"] == 5
    doc.set_method("image-bilateral")
    assert not doc.filtering and doc.result.name == "image-bilateral"


def test_a_run_under_way_never_shows_on_another_document_or_method(walk, qtbot):
    doc, panel = walk.doc, walk.panel
    panel.passes.setValue(4)
    assert doc.filtering
    doc.set_method("cartoon")  # another method (itself heavy on a capture: in the background)
    qtbot.waitUntil(lambda: not doc.filtering, timeout=20_000)
    settle(doc)
    assert doc.result.name == "cartoon"
    doc.set_method("animation-bilateral")
    panel.passes.setValue(6)
    assert doc.filtering
    doc.undo_stack.setClean()  # (no "save the changes?" prompt)
    walk.open_example("stroke")  # a new document while the capture's run is under way
    assert not doc.filtering
    stroke = doc.result
    settle(doc)
    assert doc.result is stroke and doc.result.original is doc.original


def test_a_change_superseded_while_filtering_stops_inside_its_method(walk, qtbot, monkeypatch):
    import holdframe.ui.document as document

    doc, panel = walk.doc, walk.panel
    real = document.run_base
    entered, superseded = threading.Event(), threading.Event()
    stopped = []

    def run_base(track):
        if track.values["passes"] == 3:
            entered.set()
            superseded.wait(30)  # held until the newer change has come
        try:
            return real(track)
        except Cancelled:
            stopped.append(track.values["passes"])
            raise

    monkeypatch.setattr(document, "run_base", run_base)
    shown = []
    doc.resultChanged.connect(lambda: shown.append(doc.result.params["passes"]))
    panel.passes.setValue(3)
    qtbot.waitUntil(entered.is_set, timeout=30_000)  # its method has started
    panel.passes.setValue(5)
    superseded.set()
    qtbot.waitUntil(lambda: not doc.filtering, timeout=30_000)
    settle(doc)
    assert stopped == [3]  # stopped at its filter's first step, not run to its end
    assert shown == [5]


def test_returning_to_the_shown_value_while_filtering_shows_its_result_again_at_once(walk):
    doc, panel = walk.doc, walk.panel
    shown, applied = doc.result, doc.edits_applied
    panel.passes.setValue(4)  # filters in the background …
    assert doc.filtering
    panel.passes.setValue(1)  # … and the hand comes back to the value shown
    assert not doc.filtering
    # nothing to compute: the result shown is that of the method's result and edits kept
    assert doc.edits_applied == applied
    np.testing.assert_array_equal(doc.result.source_t, shown.source_t)
    assert doc.result is shown and doc.track.values["passes"] == 1
