"""The paper's full scope in the editor: keyframes, rigid bodies, motion capture, comparison."""

import json
import math

import jsonschema
import numpy as np
import pytest
from PySide6.QtCore import QPoint, Qt
from PySide6.QtGui import QAction
from PySide6.QtWidgets import QApplication, QMessageBox

from holdframe.core.methods import METHODS, compare, run_method
from holdframe.core.timed_path import only_track
from holdframe.resources import asset
from holdframe.sources.bvh import frames_at, joint_positions, load_bvh
from holdframe.sources.keyframes import keyframe_trajectory
from holdframe.sources.physics import simulate

SCHEMA = json.loads(asset("timed-path.schema.json").read_text())
WALK = asset("examples/mocap/cmu_131_01_start_walk_stop.bvh")


def click(qtbot, canvas, x, y):
    qtbot.mouseClick(canvas, Qt.MouseButton.LeftButton, pos=canvas.to_widget(x, y).toPoint())


# -- keyframes --------------------------------------------------------------------------------


def test_keyframe_mode_places_moves_and_deletes_keys(window, qtbot):
    canvas = window.canvas
    qtbot.keyClick(window, Qt.Key.Key_K)
    assert canvas.keyframe_mode
    for x, y in [(100, 400), (300, 200), (500, 400)]:
        click(qtbot, canvas, x, y)
    motion = window.doc.motion
    assert motion.kind == "keyframes" and len(motion.keys) == 3
    expected = keyframe_trajectory([[100, 400], [300, 200], [500, 400]], 0.5)
    np.testing.assert_allclose(window.doc.original.points, expected.points, atol=0.6)
    # drag key 2 to a new place
    start = canvas.to_widget(300, 200).toPoint()
    end = canvas.to_widget(320, 150).toPoint()
    qtbot.mousePress(canvas, Qt.MouseButton.LeftButton, pos=start)
    qtbot.mouseMove(canvas, end)
    qtbot.mouseRelease(canvas, Qt.MouseButton.LeftButton, pos=end)
    np.testing.assert_allclose(window.doc.motion.keys[1], [320, 150], atol=1.0)
    assert window.doc.undo_stack.undoText() == "Move Keyframe"
    # delete the selected key (the one just dragged)
    qtbot.keyClick(window, Qt.Key.Key_Delete)
    np.testing.assert_allclose(window.doc.motion.keys, [[100, 400], [500, 400]], atol=1.0)
    window.doc.undo_stack.undo()
    assert len(window.doc.motion.keys) == 3


def test_a_key_clicked_or_wiggled_back_leaves_the_canvas_as_it_was(window, qtbot):
    canvas = window.canvas
    qtbot.keyClick(window, Qt.Key.Key_K)
    for x, y in [(100, 400), (300, 200), (500, 400), (700, 250)]:
        click(qtbot, canvas, x, y)
    key = canvas.to_widget(300, 200).toPoint()
    click(qtbot, canvas, 300, 200)  # selects key 2
    assert canvas.selected_key == 1
    QApplication.processEvents()
    before, steps = canvas.grab().toImage(), window.doc.undo_stack.count()
    # a press (painted as a drag: the result hidden) and a release where it was: the canvas
    # paints again, with the result
    qtbot.mousePress(canvas, Qt.MouseButton.LeftButton, pos=key)
    QApplication.processEvents()
    painted = canvas.paint_count
    qtbot.mouseRelease(canvas, Qt.MouseButton.LeftButton, pos=key)
    QApplication.processEvents()
    assert canvas.paint_count > painted
    assert canvas.grab().toImage() == before
    # pressed, moved 2 px and back: no edit, and nothing of the drag left on the canvas
    qtbot.mousePress(canvas, Qt.MouseButton.LeftButton, pos=key)
    qtbot.mouseMove(canvas, key + QPoint(2, 0))
    qtbot.mouseMove(canvas, key)
    qtbot.mouseRelease(canvas, Qt.MouseButton.LeftButton, pos=key)
    QApplication.processEvents()
    assert window.doc.undo_stack.count() == steps
    assert canvas.grab().toImage() == before
    # a click a pixel off the key's centre (a hand's jitter) moves it not at all: the redo
    # an undo left stays
    window.doc.undo_stack.undo()
    keys = window.doc.motion.keys.copy()
    qtbot.mousePress(canvas, Qt.MouseButton.LeftButton, pos=key + QPoint(1, 1))
    qtbot.mouseRelease(canvas, Qt.MouseButton.LeftButton, pos=key + QPoint(1, 1))
    np.testing.assert_array_equal(window.doc.motion.keys, keys)
    assert window.doc.undo_stack.canRedo()


def test_keyframes_are_retimed_and_save_and_load(window, tmp_path):
    window.canvas.set_keyframe_mode(True)
    for x, y in [(100, 400), (300, 200), (500, 400), (700, 250)]:
        window.canvas.add_key(x, y)
    result = window.doc.result
    assert result.source_t is not None
    assert np.all(np.diff(result.source_t) >= 0)
    path = tmp_path / "keys.json"
    assert window.save_to(path)
    data = json.loads(path.read_text())
    jsonschema.validate(data, SCHEMA)
    data = only_track(data)
    assert data["keyframes"]["keys"] == [[100, 400], [300, 200], [500, 400], [700, 250]]
    window.new_document()
    assert window.open_file(path)
    assert window.doc.kind == "keyframes"
    np.testing.assert_allclose(window.doc.motion.keys[3], [700, 250])
    assert window.canvas.keyframe_mode


# -- rigid bodies -----------------------------------------------------------------------------


def test_simulating_a_scene_gives_a_rigid_motion_whose_sprite_turns(window):
    assert window.simulate("tumble", {"speed": 380, "duration": 3})
    doc = window.doc
    assert doc.kind == "rigid" and doc.original.dim == 3
    sim = simulate("tumble", {"speed": 380, "duration": 3})
    np.testing.assert_allclose(doc.original.points[:, :2], sim.xy)
    doc.set_playhead(2.0)
    original_angle, retimed_angle = window.canvas.sprite_angles()
    assert original_angle == pytest.approx(np.degrees(np.interp(2.0, sim.t, sim.angle)))
    src = doc.result.warp(2.0)[0]
    assert retimed_angle == pytest.approx(np.degrees(np.interp(src, sim.t, sim.angle)))


def test_orientation_scale_changes_what_counts_as_the_same_pose(window):
    window.simulate("tumble", {})
    before = window.doc.result.source_t.copy()
    window.panel.angle_scale.spin.setValue(150)
    assert window.doc.motion.rigid["angle_scale"] == 150
    np.testing.assert_allclose(
        window.doc.original.points[:, 2], 150 * window.doc.motion.rigid["angle"]
    )
    assert np.max(np.abs(window.doc.result.source_t - before)) > 1e-3
    window.doc.undo_stack.undo()
    assert window.doc.motion.rigid["angle_scale"] == 30


def test_bad_scene_parameters_get_a_dialog_and_change_nothing(window, monkeypatch):
    shown = []
    monkeypatch.setattr(QMessageBox, "warning", lambda *a: shown.append(a[2]))
    assert not window.simulate("bounce", {"bounciness": 5})
    assert window.doc.motion is None
    assert shown and "bounciness" in shown[0]


def test_rigid_body_export_keeps_orientation(window, tmp_path):
    window.simulate("bounce", {})
    out = tmp_path / "bounce.json"
    assert window.export_to(out, 24)
    data = json.loads(out.read_text())
    jsonschema.validate(data, SCHEMA)
    assert data["units"]["pose"] == "rigid-2d" and len(data["retimed"]["points"][0]) == 3
    assert data["rigid_body"]["scene"] == "bounce"


# -- motion capture ---------------------------------------------------------------------------


def test_opening_a_capture_shows_two_figures_playing_original_and_result(window):
    assert window.open_file(WALK)
    doc = window.doc
    assert doc.kind == "mocap" and len(doc.original) == 994
    bvh = load_bvh(WALK)
    doc.set_playhead(3.0)
    canvas = window.canvas
    left = canvas.skeleton_points(doc.original.at(3.0)[0], 0)
    right = canvas.skeleton_points(doc.result.at(3.0)[0], 1)
    assert left.shape == right.shape == (len(bvh.joints), 2)
    assert left[:, 0].max() < canvas.sheet_rect().center().x() < right[:, 0].min()
    # the result figure shows the original pose at t'(3.0); between two frames the view blends
    # joint positions and the BVH export blends joint angles, which differ by a hair at 120 Hz
    src = doc.result.warp(3.0)[0]
    expected = joint_positions(bvh, frames_at(bvh, [src]))[0]
    from holdframe.ui.canvas import skeleton_positions

    shown = skeleton_positions(doc.result.at(3.0)[0])[0]
    np.testing.assert_allclose(shown, expected, atol=0.01)
    image = canvas.grab().toImage()
    assert not image.isNull()


def test_capture_exports_as_bvh_with_the_same_hierarchy(window, tmp_path):
    window.open_file(WALK)
    out = tmp_path / "walk-retimed.bvh"
    assert window.export_to(out, None)
    retimed = load_bvh(out)
    original = load_bvh(WALK)
    assert [j.name for j in retimed.joints] == [j.name for j in original.joints]
    assert retimed.frames.shape == original.frames.shape


def test_broken_capture_gets_a_dialog_and_keeps_the_document(window, tmp_path, monkeypatch):
    window.open_example("wave")
    before = window.doc.original
    shown = []
    monkeypatch.setattr(QMessageBox, "warning", lambda *a: shown.append(a[2]))
    bad = tmp_path / "bad.bvh"
    bad.write_text(WALK.read_text().replace("Frame Time: .0083333", "Frame Time: 0"))
    assert not window.open_file(bad)
    assert window.doc.original is before
    assert "Frame Time must be between" in shown[0]


def test_capture_saves_as_a_timed_path_and_reopens(window, tmp_path):
    window.open_file(WALK)
    path = tmp_path / "walk.json"
    assert window.save_to(path)
    window.new_document()
    assert window.open_file(path)
    assert window.doc.kind == "mocap"
    assert len(window.doc.motion.bvh.joints) == len(load_bvh(WALK).joints)


# -- methods and comparison -------------------------------------------------------------------


@pytest.mark.parametrize("name", sorted(METHODS))
def test_each_method_can_be_chosen_and_runs_live(window, name):
    window.open_example("wave")
    index = window.panel.method_box.findData(name)
    window.panel.method_box.setCurrentIndex(index)
    assert window.doc.method == name
    assert window.panel.pages.currentWidget() is window.panel.controls[name]
    expected = run_method(name, window.doc.original, window.doc.settings[name])
    np.testing.assert_allclose(
        window.panel.curve_data()["retimed 0"][1], expected.motion.points[:, 0]
    )
    pose = window.canvas.sprite_poses()[1]
    np.testing.assert_allclose(pose, expected.at(window.doc.playhead)[0])


def test_method_controls_change_their_method(window, qtbot):
    window.open_example("wave")
    window.doc.set_method("cartoon")
    amount = window.panel.controls["cartoon"].widgets["amount"]
    amount.spin.setValue(2.5)
    assert window.doc.settings["cartoon"]["amount"] == 2.5
    expected = run_method("cartoon", window.doc.original, {"sigma": 0.1, "amount": 2.5})
    np.testing.assert_allclose(window.doc.result.motion.points, expected.motion.points)
    # the distance from the path is measured once the control rests, and then shown
    window.doc.wait_for_figures()  # however long the worker takes: no clock in the test
    assert window.doc.figures_current and not math.isnan(window.doc.figures.path_deviation)
    full = compare(window.doc.original, window.doc.settings)["cartoon"][1]
    assert window.doc.figures.path_deviation == pytest.approx(full.path_deviation)
    assert f"{full.path_deviation:,.1f}" in window.panel.figures.text()
    curve = window.panel.controls["keyframe-ease"].widgets["curve"]
    window.doc.set_method("keyframe-ease")
    curve.setCurrentIndex(curve.findData("cubic"))
    assert window.doc.settings["keyframe-ease"]["curve"] == "cubic"
    window.doc.undo_stack.undo()
    assert window.doc.settings["keyframe-ease"]["curve"] == "cosine"


def test_comparison_view_shows_every_method_measured_alike(window, qtbot):
    window.open_example("bounce")
    window.show_compare()
    window.compare_window.wait_until_done()
    table = window.compare_window.figures_table()
    assert [row[0] for row in table] == ["Original motion"] + [m.label for m in METHODS.values()]
    report = compare(window.doc.original, window.doc.settings)
    for row, (name, (_, figures)) in zip(table[1:], report.items(), strict=True):
        assert row[2] == f"{100 * figures.share_near_extremes_after:.0f}%", name
        assert row[4] == "no hold"  # a bouncing ball never rests
        assert row[5] == f"{100 * figures.speed_spikes_after:.1f}%", name
        assert row[6] == ("yes" if figures.runs_backwards else "no")
    by_name = dict(zip(METHODS, table[1:], strict=True))
    assert by_name["animation-bilateral"][1] == "0"
    assert by_name["cartoon"][1] != "0"
    # it follows the document
    window.doc.set_method_params("cartoon", "amount", amount=3.0)
    window.compare_window.wait_until_done()  # its refresh, however long it takes: no clock
    assert window.compare_window.report["cartoon"].params["amount"] == 3.0
    window.compare_window.close()


def test_side_view_projects_the_capture_differently(window):
    window.open_file(WALK)
    pose = window.doc.original.at(2.0)[0]
    front = window.canvas.skeleton_points(pose, 0)
    window.canvas.set_view_option("side_view", True)
    side = window.canvas.skeleton_points(pose, 0)
    assert not np.allclose(front[:, 0], side[:, 0])


def test_menus_offer_every_kind_of_motion_and_the_comparison(window):
    texts = {a.text() for a in window.findChildren(QAction)}
    for wanted in (
        "New &Keyframe Animation",
        "Si&mulate Rigid Body…",
        "&Compare Methods…",
        "Motion Capture Si&de View",
        "&Keyframe Mode",
        "&Delete Keyframe",
    ):
        assert wanted in texts
