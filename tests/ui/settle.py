"""Waiting on the thing, not on a clock: the editor's pending work done and its posted events
(paints, layouts, queued results) delivered, however fast or slow the machine."""

from __future__ import annotations

from PySide6.QtWidgets import QApplication

from holdframe.ui.document import Document


def deliver_events() -> None:
    """Deliver every event posted so far (and those that delivering them posts)."""
    app = QApplication.instance()
    for _ in range(5):
        app.processEvents()


def settle(doc: Document) -> None:
    """Block until ``doc``'s filter runs and figures have arrived and nothing it posted waits
    to be delivered."""
    doc.wait_for_figures()
    scheduler = doc.scheduler
    scheduler.wait_for(scheduler.prepare_job)
    deliver_events()
