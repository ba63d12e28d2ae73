"""The editor as a new user tries it (issue 23), each step driven by real mouse and key events."""

from __future__ import annotations

import pytest
from PySide6.QtCore import Qt
from PySide6.QtWidgets import QApplication

CTRL = Qt.KeyboardModifier.ControlModifier
CTRL_SHIFT = Qt.KeyboardModifier.ControlModifier | Qt.KeyboardModifier.ShiftModifier


def focused(window):
    return QApplication.focusWidget() or window


# -- undo after a typed value ----------------------------------------------------------------


def number_box(window, which: str):
    """(the box, a function reading the document's value it edits, a value to type)."""
    doc = window.doc
    if which == "weight":
        source = window.timing_panel.selected_source()
        assert source is not None and window.timing_panel.weight.isEnabled()
        return window.timing_panel.weight, lambda: doc.hold_weight(source), ("2.5", 2.5)
    if which == "sigma_s":
        return window.panel.sigma_s.spin, lambda: doc.params.sigma_s, ("200", 0.2)
    ease = window.panel.controls["animation-bilateral"].widgets["ease"].spin
    return ease, lambda: doc.params.ease, ("120", 0.12)


def type_value(qtbot, spin, text: str) -> None:
    qtbot.mouseClick(spin, Qt.MouseButton.LeftButton)
    spin.selectAll()
    qtbot.keyClicks(spin, text)


@pytest.mark.parametrize("which", ["weight", "sigma_s", "ease"])
def test_ctrl_z_undoes_a_value_typed_and_entered(window, qtbot, which):
    window.open_example("stroke")
    spin, value, (text, typed) = number_box(window, which)
    before = value()
    type_value(qtbot, spin, text)
    qtbot.keyClick(spin, Qt.Key.Key_Return)
    assert value() == pytest.approx(typed)
    qtbot.keyClick(focused(window), Qt.Key.Key_Z, CTRL)
    assert value() == pytest.approx(before)
    shown = 1 if which == "weight" else 1000  # σs and ease are shown in ms
    assert spin.value() == pytest.approx(before * shown)
    qtbot.keyClick(focused(window), Qt.Key.Key_Z, CTRL_SHIFT)
    assert value() == pytest.approx(typed)


def test_ctrl_z_in_the_weight_box_after_tab_undoes_the_document(window, qtbot):
    window.open_example("stroke")
    spin, value, (text, typed) = number_box(window, "weight")
    before = value()
    type_value(qtbot, spin, text)
    qtbot.keyClick(spin, Qt.Key.Key_Tab)  # the value is taken; the keys go to the next box
    assert value() == pytest.approx(typed)
    assert focused(window) is not window.canvas
    qtbot.keyClick(focused(window), Qt.Key.Key_Z, CTRL)
    assert value() == pytest.approx(before)


def test_ctrl_z_while_typing_undoes_the_typing_not_the_document(window, qtbot):
    window.open_example("stroke")
    spin, _value, (text, _typed) = number_box(window, "weight")
    steps = window.doc.undo_stack.count()
    type_value(qtbot, spin, text)
    qtbot.keyClick(spin, Qt.Key.Key_Z, CTRL)
    assert window.doc.undo_stack.count() == steps  # nothing was taken, nothing undone
    assert spin.lineEdit().text() != text
