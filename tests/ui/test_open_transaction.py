"""Opening a file is a transaction; every file Holdframe writes opens in the editor."""

import json

import numpy as np
import pytest
from PySide6.QtCore import Qt
from PySide6.QtWidgets import QMessageBox

from holdframe.cli import main
from holdframe.core import limits
from holdframe.core.methods import METHODS
from holdframe.core.timed_path import load_timed_path
from holdframe.resources import asset

STROKE = asset("examples/stroke.json")


def _state(window):
    doc = window.doc
    return (
        doc.path,
        doc.undo_stack.count(),
        doc.undo_stack.index(),
        doc.is_modified,
        doc.original,
        doc.method,
        json.dumps(doc.settings, sort_keys=True),
        window.windowTitle(),
    )


@pytest.fixture
def dialogs(monkeypatch):
    shown: list[str] = []
    monkeypatch.setattr(QMessageBox, "warning", lambda *a, **k: shown.append(a[2]))
    return shown


def _edited_document(window, tmp_path):
    """A saved document with one unsaved edit (so path, history and modified flag all matter)."""
    first = tmp_path / "first.json"
    assert main(["retime", str(STROKE), "-o", str(first)]) == 0
    assert window.open_file(first, ask=False)
    window.panel.sigma_s.spin.setValue(300)  # ms: an undoable, unsaved edit
    assert window.doc.is_modified and window.doc.undo_stack.count() == 1
    return first


def test_a_file_the_cli_writes_opens_and_ctrl_s_writes_a_readable_file(window, qtbot, tmp_path):
    s2 = tmp_path / "s2.json"
    assert main(["retime", str(STROKE), "-o", str(s2), "--sigma-s", "2"]) == 0
    assert window.open_file(s2, ask=False)
    assert window.doc.path == s2 and window.doc.params.sigma_s == 2
    assert window.panel.sigma_s.value() == 2000  # ms: the panel shows the file's value
    window.panel.passes.setValue(1)
    window.panel.sigma_s.spin.setValue(1900)
    qtbot.keyClick(window, Qt.Key.Key_S, Qt.KeyboardModifier.ControlModifier)
    assert not window.doc.is_modified
    saved = load_timed_path(s2)  # Holdframe reads back what it wrote
    assert len(saved.retimed) == len(saved.original) == len(saved.source_t)
    assert saved.filter.sigma_s == pytest.approx(1.9)


def test_a_refused_open_leaves_document_path_history_and_modified_flag(
    window, qtbot, tmp_path, dialogs
):
    first = _edited_document(window, tmp_path)
    before = _state(window)
    bad = tmp_path / "s20.json"
    data = json.loads(STROKE.read_text())
    data["filter"] = {"sigma_s": 20, "sigma_v": 1e-200}
    bad.write_text(json.dumps(data))
    assert not window.open_file(bad, ask=False)
    assert len(dialogs) == 1 and "filter.sigma_" in dialogs[0]
    assert _state(window) == before
    # Ctrl+S still writes the document where it belongs, and it reads back
    qtbot.keyClick(window, Qt.Key.Key_S, Qt.KeyboardModifier.ControlModifier)
    assert load_timed_path(first).filter.sigma_s == pytest.approx(0.3)
    assert json.loads(bad.read_text()) == data


def _rigid(extra):
    return {
        "format": "holdframe.timed-path",
        "version": 1,
        "units": {"time": "s", "space": "px", "pose": "rigid-2d"},
        "original": {"t": [0, 0.5, 1], "points": [[0, 0, 0], [10, 5, 3], [20, 0, 0]]},
        **extra,
    }


def _stroke(**extra):
    return {**json.loads(STROKE.read_text()), **extra}


DEEP_BVH = (
    "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\n"
    + "JOINT j\n{\nOFFSET 0 1 0\nCHANNELS 1 Xrotation\n" * 1000
    + "}\n" * 1001
    + "MOTION\nFrames: 2\nFrame Time: 0.1\n"
    + ("0 " * 1003 + "\n") * 2
)
FRAMES_1E400 = (
    "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\n}\n"
    "MOTION\nFrames: 1e400\nFrame Time: 0.1\n0 0 0\n1 1 1\n"
)

ESCAPES = {
    "5000-digit integer": (
        json.dumps(_stroke()).replace('"version": 1', '"version": 1, "n": 1' + "0" * 5000),
        "digits",
    ),
    "angle_scale abc": (json.dumps(_rigid({"rigid_body": {"angle_scale": "abc"}})), "angle_scale"),
    "angle of strings": (json.dumps(_rigid({"rigid_body": {"angle": ["a", "b", "c"]}})), "angle"),
    "scene segments of strings": (
        json.dumps(_rigid({"rigid_body": {"segments": [["a", "b", "c", "d"]]}})),
        "segments[0]",
    ),
    "scene params of strings": (
        json.dumps(_rigid({"rigid_body": {"params": {"speed": "fast"}}})),
        "params.speed",
    ),
    "keyframe spacing 1e308": (
        json.dumps(_stroke(keyframes={"keys": [[0, 0], [1, 1]], "spacing": 1e308})),
        "spacing",
    ),
    "editor settings x": (json.dumps(_stroke(holdframe_editor={"settings": "x"})), "settings"),
    "editor setting out of range": (
        json.dumps(_stroke(holdframe_editor={"settings": {"cartoon": {"amount": 1e9}}})),
        "cartoon.amount",
    ),
    "deep BVH in mocap": (json.dumps(_stroke(mocap={"bvh": DEEP_BVH})), "nested deeper"),
    "Frames 1e400 in mocap": (json.dumps(_stroke(mocap={"bvh": FRAMES_1E400})), "Frames"),
    # (opened, saved again, and refused by the command line)
    "pin past the shot": (json.dumps(_stroke(timing={"pins": [[99, 1]]})), "pins[0]"),
}


def test_each_bad_file_gets_the_dialog_and_changes_nothing(window, tmp_path, dialogs):
    _edited_document(window, tmp_path)
    before = _state(window)
    cases = [(name, text, fragment, "bad.json") for name, (text, fragment) in ESCAPES.items()]
    cases += [
        ("deep BVH", DEEP_BVH, "nested", "bad.bvh"),
        ("Frames", FRAMES_1E400, "Frames", "b.bvh"),
    ]
    for name, text, fragment, file_name in cases:
        dialogs.clear()
        bad = tmp_path / file_name
        bad.write_text(text)
        assert not window.open_file(bad, ask=False), name
        assert len(dialogs) == 1 and fragment in dialogs[0], (name, dialogs)
        assert "\n" not in dialogs[0], name
        assert _state(window) == before, name


def test_the_delayed_figures_of_a_far_outlier_are_measured(window, tmp_path, qtbot):
    path = tmp_path / "outlier.json"
    points = [[0.0, 0.0]] * 2000 + [[1e90, 1e90]]
    data = {
        "format": "holdframe.timed-path",
        "version": 1,
        "original": {"t": list(range(2001)), "points": points},
        "holdframe_editor": {"method": "cartoon"},
    }
    path.write_text(json.dumps(data))
    assert window.open_file(path, ask=False)
    window.doc.complete_figures()  # measured off the GUI thread
    window.doc.wait_for_figures()
    assert np.isfinite(window.doc.figures.path_deviation)


def test_the_panel_allows_exactly_the_ranges_of_files_and_cli(window):
    panel = window.panel
    for name, spec in METHODS.items():
        widgets = panel.controls[name].widgets
        for p in spec.params:
            if p.choices:
                continue
            w = widgets[p.key]
            spin = getattr(w, "spin", w)
            factor = getattr(w, "factor", 1.0)
            assert spin.minimum() / factor == pytest.approx(p.minimum), (name, p.key)
            assert spin.maximum() / factor == pytest.approx(p.maximum), (name, p.key)
    abf = METHODS["animation-bilateral"].params
    ranges = {p.key: (p.minimum, p.maximum) for p in abf}
    assert ranges["sigma_s"] == (limits.SIGMA_S_MIN, limits.SIGMA_S_MAX)
    assert ranges["sigma_v"] == (limits.SIGMA_V_MIN, limits.SIGMA_V_MAX)
    assert ranges["passes"] == (1, limits.MAX_PASSES)
    assert ranges["strength"] == (0.0, limits.MAX_STRENGTH)
    assert panel.passes.maximum() == limits.MAX_PASSES
    assert panel.sigma_v.spin.maximum() == limits.SIGMA_V_MAX
    assert panel.sigma_v.spin.minimum() == pytest.approx(limits.SIGMA_V_MIN)
    assert panel.sigma_s.spin.maximum() == limits.SIGMA_S_MAX * 1000
    assert panel.angle_scale.spin.maximum() == limits.ANGLE_SCALE_MAX


def test_what_the_cli_accepts_the_editor_opens(window, tmp_path, capsys):
    cases = [
        ("--sigma-s", limits.SIGMA_S_MAX, limits.SIGMA_S_MAX * 1.01),
        ("--sigma-v", limits.SIGMA_V_MIN, limits.SIGMA_V_MIN / 2),
        ("--passes", limits.MAX_PASSES, limits.MAX_PASSES + 1),
    ]
    for option, inside, outside in cases:
        out = tmp_path / "o.json"
        assert main(["retime", str(STROKE), "-o", str(out), option, f"{inside!r}"]) == 0
        assert window.open_file(out, ask=False), option
        with pytest.raises(SystemExit) as exc:
            main(["retime", str(STROKE), "-o", str(tmp_path / "x.json"), option, f"{outside!r}"])
        assert exc.value.code == 2
        assert "must be between" in capsys.readouterr().err
