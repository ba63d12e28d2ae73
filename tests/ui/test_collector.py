"""The cycle collector is settled when a document opens, so a drag meets only short collections."""

from __future__ import annotations

import gc
import weakref

import pytest

from holdframe.ui.collector import QuietCollector


class Node:
    """An object in a reference cycle: only the cycle collector frees it."""

    def __init__(self) -> None:
        self.me = self


@pytest.fixture
def collector(window):
    made = QuietCollector(window.doc, window)
    yield made
    gc.unfreeze()  # the other tests run with the interpreter's defaults


def test_opening_a_document_collects_the_last_ones_cycles_and_freezes_the_rest(
    window, qtbot, collector
):
    qtbot.waitUntil(lambda: gc.get_freeze_count() > 0, timeout=30_000)  # settled at start
    gc.disable()  # no automatic collection may free it: only the settle after the open
    try:
        garbage = Node()
        gone = weakref.ref(garbage)
        del garbage
        window.open_example("stroke")
        assert gone() is not None  # the open itself does not collect
        qtbot.waitUntil(lambda: gone() is None, timeout=30_000)
    finally:
        gc.enable()
    assert gc.get_freeze_count() > 10_000  # the editor's objects: not scanned again


def test_a_collection_after_the_settle_skips_the_documents_objects(window, qtbot, collector):
    window.open_example("wave")
    qtbot.waitUntil(lambda: not collector._timer.isActive(), timeout=30_000)  # settled
    assert gc.get_freeze_count() > 10_000
    # what a collection scans (now and then, in a drag too): the objects in its generations
    scanned = gc.get_objects()
    doc, scene = window.doc, window.doc.scene
    assert not any(o is doc or o is scene for o in scanned)  # frozen: never scanned again
    gc.unfreeze()
    everything = gc.get_objects()
    assert any(o is scene for o in everything)
    assert len(scanned) < len(everything) / 3
