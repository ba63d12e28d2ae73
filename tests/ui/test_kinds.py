"""A new kind of motion needs only its `MotionKind`: the document saves, opens and plots it."""

import json

import numpy as np
import pytest
from PySide6.QtWidgets import QMessageBox

from holdframe.core.errors import HoldframeError
from holdframe.core.timed_path import only_track
from holdframe.core.trajectory import Trajectory
from holdframe.motion import (
    KINDS,
    MOCAP,
    RIGID,
    SKETCH,
    Motion,
    MotionKind,
    register_kind,
    unregister_kind,
)
from holdframe.ui.main_window import export_formats
from holdframe.ui.panel import plot_columns


def _decode_pulse(doc, value):
    if not isinstance(value, dict) or not isinstance(value.get("label"), str):
        raise HoldframeError("pulse.label: must be text")
    return Motion(doc.original, "pulse", data={"label": value["label"]})


@pytest.fixture
def pulse():
    kind = register_kind(
        MotionKind(
            name="pulse",
            label="pulse",
            unit_values=(("time", "s"), ("space", "px"), ("pose", "pulse-2d")),
            extra_key="pulse",
            encode=lambda m: {"label": m.data["label"]},
            decode=_decode_pulse,
            priority=5,
            plot=lambda traj, space: [(f"pulse ({space})", 1)],
        )
    )
    yield kind
    unregister_kind("pulse")
    assert "pulse" not in KINDS


def _motion() -> Motion:
    t = np.linspace(0.0, 1.0, 11)
    points = np.c_[100 + 200 * t, 50 + 30 * np.sin(6 * t)]
    return Motion(Trajectory(t, points), "pulse", data={"label": "beat"})


def test_a_registered_kind_saves_and_opens_through_the_document(window, pulse, tmp_path):
    motion = _motion()
    window.doc.set_motion(motion, "Pulse")
    assert window.doc.spec is pulse
    path = tmp_path / "pulse.json"
    window.doc.save(path)
    data = only_track(json.loads(path.read_text()))
    assert data["pulse"] == {"label": "beat"}  # its extra key, encoded by the kind
    assert data["units"] == {"time": "s", "space": "px", "pose": "pulse-2d"}
    for key in ("keyframes", "rigid_body", "mocap"):
        assert key not in data

    window.doc.new()
    assert window.open_file(path, ask=False)
    opened = window.doc.motion
    assert opened.kind == "pulse" and opened.data == {"label": "beat"}
    np.testing.assert_allclose(opened.trajectory.points, motion.trajectory.points, rtol=1e-12)
    assert plot_columns(window.doc, window.doc.original) == [("pulse (px)", 1)]
    assert window.canvas.draws_path  # a path on the sheet, like a sketch
    # the planar exports fit it; BVH (a capture's) does not
    names = [f.name for f in export_formats("pulse")]
    assert "svg" in names and "bvh" not in names


def test_a_bad_value_in_a_new_kinds_key_is_the_one_line_dialog(
    window, pulse, tmp_path, monkeypatch
):
    window.doc.set_motion(_motion(), "Pulse")
    good = tmp_path / "pulse.json"
    window.doc.save(good)
    bad = tmp_path / "bad.json"
    data = json.loads(good.read_text())
    data["tracks"][0]["pulse"] = {"label": 5}
    bad.write_text(json.dumps(data))
    shown: list[str] = []
    monkeypatch.setattr(QMessageBox, "warning", lambda *a, **k: shown.append(a[2]))
    before = window.doc.motion
    assert not window.open_file(bad, ask=False)
    assert shown == ["bad.json: tracks[0].pulse.label: must be text"]
    assert window.doc.motion is before and window.doc.path == good


def test_the_built_in_kinds_answer_what_the_views_ask():
    assert SKETCH.units == {"time": "s", "space": "px"}
    assert RIGID.units == {"time": "s", "space": "px", "pose": "rigid-2d"}
    assert MOCAP.units == {"time": "s", "space": "bvh", "pose": "bvh-joints"}
    assert MOCAP.draws_skeleton and not MOCAP.draws_path and MOCAP.default_export == "bvh"
    assert RIGID.turns and RIGID.draws_path and RIGID.default_export == "json"
    assert not MOCAP.fits("planar") and MOCAP.fits("mocap") and not SKETCH.fits("mocap")
    traj = Trajectory([0.0, 1.0], [[0.0, 5.0, 2.0], [1.0, 7.0, 4.0]])
    assert RIGID.plot_columns(traj, "px") == [("y (px)", 1), ("θ·L (px)", 2)]


def test_open_and_drop_choose_the_reader_from_the_format_table(window, tmp_path):
    from PySide6.QtCore import QMimeData, QPointF, Qt, QUrl
    from PySide6.QtGui import QDropEvent

    from holdframe import io
    from holdframe.core.timed_path import load_timed_path, parse_json_text, timed_path_from_json
    from holdframe.resources import asset

    def read_wrapped(text: str, source: str):
        header, _, body = text.partition("\n")
        if header != "WRAPPED":
            raise HoldframeError(f"{source}: not a wrapped file")
        return timed_path_from_json(parse_json_text(body, source))

    stroke = asset("examples/bounce.json")
    wrapped = tmp_path / "bounce.wrapped"
    wrapped.write_text("WRAPPED\n" + stroke.read_text())
    io.register(io.Format("wrapped", "Wrapped timed paths", (".wrapped",), read=read_wrapped))
    try:
        assert window.open_file(wrapped, ask=False)  # File ▸ Open's path
        expected = load_timed_path(stroke).original.points
        np.testing.assert_array_equal(window.doc.original.points, expected)
        window.doc.new()
        mime = QMimeData()
        mime.setUrls([QUrl.fromLocalFile(str(wrapped))])
        event = QDropEvent(
            QPointF(10, 10),
            Qt.DropAction.CopyAction,
            mime,
            Qt.MouseButton.LeftButton,
            Qt.KeyboardModifier.NoModifier,
        )
        window.dropEvent(event)
        np.testing.assert_array_equal(window.doc.original.points, expected)
    finally:
        io.unregister("wrapped")
