"""Issue 23: a file with a tiny but positive chart rate is refused by the editor's open in one
dialog, and the document stays as it was."""

import pytest
from PySide6.QtWidgets import QMessageBox

from tests.test_bounds import stroke_with_chart_rate


@pytest.mark.parametrize("fps", [5e-324, 1e-320])
def test_a_tiny_chart_rate_is_one_dialog_on_open(window, tmp_path, monkeypatch, fps):
    shown: list[str] = []
    monkeypatch.setattr(QMessageBox, "warning", lambda *a, **k: shown.append(a[2]))
    before = (window.doc.path, window.doc.original, window.doc.chart_fps)
    assert not window.open_file(stroke_with_chart_rate(tmp_path, fps), ask=False)
    assert len(shown) == 1 and "timing.chart_fps" in shown[0] and "\n" not in shown[0]
    assert (window.doc.path, window.doc.original, window.doc.chart_fps) == before
