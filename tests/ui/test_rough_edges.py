"""The rough edges a new user hits (issue 10), each driven the way the user meets it."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from PySide6.QtCore import QPointF, Qt
from PySide6.QtGui import QColor
from PySide6.QtWidgets import QApplication, QDialog, QFileDialog

from holdframe.core.methods import METHODS, run_method
from holdframe.core.trajectory import Trajectory
from holdframe.resources import asset
from holdframe.sources.physics import SCENES, SHEET_HEIGHT, SHEET_WIDTH, simulate
from holdframe.ui import theme
from holdframe.ui.dialogs import SimulateDialog
from holdframe.ui.document import Motion

WALK = asset("examples/mocap/cmu_131_01_start_walk_stop.bvh")


# -- panel layout ------------------------------------------------------------------------------


@pytest.mark.parametrize("name", list(METHODS))
def test_plots_fit_the_panel_with_every_method(window, name):
    window.open_example("stroke")
    window.doc.set_method(name)
    QApplication.processEvents()
    plots = window.panel.plots
    width = plots.viewport().width()
    assert plots.ci.boundingRect().width() <= width + 1, "the plots are wider than the panel"
    # the Result column shows the whole motion: its right edge is inside the panel
    result = plots.getItem(0, 1)
    assert result.sceneBoundingRect().right() <= width + 1
    assert result.getViewBox().viewRange()[0][1] >= window.doc.original.end


def plot_rows(window):
    plots = window.panel.plots
    rows = [plots.getItem(r, 0) for r in range(len(window.panel._rows))]
    return [p.sceneBoundingRect() for p in rows], window.panel.warp_plot.sceneBoundingRect()


@pytest.mark.parametrize("kind", ["sketch", "rigid", "mocap"])
def test_plot_rows_do_not_overlap_and_the_warp_is_tall_enough_to_see_holds(window, kind):
    if kind == "sketch":
        window.open_example("stroke")
    elif kind == "rigid":
        assert window.simulate("tumble", {})
    else:
        assert window.open_file(WALK)
    QApplication.processEvents()
    rows, warp = plot_rows(window)
    assert len(rows) <= 3  # two coordinates and the speed
    for upper, lower in itertools.pairwise(rows):
        assert upper.bottom() <= lower.top() + 0.5
        assert upper.height() >= 60
    for plot in window.panel._row_plots:  # each row's (rotated) label fits beside its plot
        label = plot.getAxis("left").label
        assert label.boundingRect().width() <= plot.sceneBoundingRect().height() + 1
    assert warp.height() >= 150
    assert warp.height() >= max(r.height() for r in rows)


def test_capture_plots_the_direction_the_walk_goes(window):
    assert window.open_file(WALK)
    traj = window.doc.original
    root = traj.points[:, -3:]
    assert np.ptp(root[:, 2]) > 2 * np.ptp(root[:, 0])  # the CMU walk goes along z
    labels = [p.getAxis("left").labelText for p in window.panel._row_plots]
    assert labels[0].startswith("root z")
    assert labels[1].startswith("height")
    data = window.panel.curve_data()
    np.testing.assert_allclose(data["original 0"][1], root[:, 2])
    np.testing.assert_allclose(data["original 1"][1], root[:, 1])


def test_side_view_draws_the_figure_at_the_size_of_the_body(window):
    assert window.open_file(WALK)
    canvas = window.canvas
    canvas.set_view_option("side_view", True)
    sheet = canvas.sheet_rect()
    for t in (0.5, 4.0, 7.5):
        pose = window.doc.original.at(t)[0]
        pts = canvas.skeleton_points(pose, 0)
        assert np.ptp(pts[:, 1]) > 0.5 * sheet.height()  # not a 90-px figure
        centre = pts[:, 0].mean()
        assert sheet.left() + 0.1 * sheet.width() < centre < sheet.left() + 0.4 * sheet.width()


def test_speed_plots_of_mouse_input_are_smooth_not_raw_steps(window, qtbot):
    from tests.ui.events import draw_stroke

    # a straight stroke at an even 400 px/s, sampled every 8 ms, stamped with ±3 ms of jitter
    rng = np.random.default_rng(3)
    true = 1000 + 8 * np.arange(200)
    times = np.maximum.accumulate(true + rng.integers(-3, 4, 200))
    times = times + np.arange(200) * 1e-3  # strictly increasing
    xs = 100 + 0.4 * (true - true[0])
    canvas = window.canvas
    points = [(canvas.to_widget(x, 300).x(), canvas.to_widget(x, 300).y()) for x in xs]
    draw_stroke(canvas, points, [int(t) for t in times])
    traj = window.doc.original
    raw = traj.segment_speeds()
    assert raw.std() / raw.mean() > 0.3  # the events themselves are jagged
    t, speed = window.panel.curve_data()["original 2"]
    inner = (t > traj.start + 0.1) & (t < traj.end - 0.1)
    assert speed[inner].std() / speed[inner].mean() < 0.1
    assert np.median(speed[inner]) == pytest.approx(400, rel=0.05)  # sheet px/s


# -- dialogs and scenes ------------------------------------------------------------------------


def test_simulate_dialog_starts_each_scene_from_its_own_defaults(window, qtbot):
    window.simulate("bounce", {"speed": 650, "bounciness": 0.8})
    m = window.doc.motion
    dialog = SimulateDialog(window, m.rigid["scene"], m.rigid["params"])
    qtbot.addWidget(dialog)
    assert dialog.spins["speed"].value() == 650  # the open scene keeps its values
    for name in ("tumble", "pendulum"):
        dialog.scene_box.setCurrentIndex(dialog.scene_box.findData(name))
        for p in SCENES[name].params:
            assert dialog.spins[p.key].value() == pytest.approx(p.default), (name, p.key)
    dialog.scene_box.setCurrentIndex(dialog.scene_box.findData("bounce"))
    assert dialog.spins["speed"].value() == 650


def test_pendulum_stays_on_the_sheet_and_draws_its_rod_and_pivot(window):
    for values in ({}, {"angle": 170, "speed": 3000}, {"angle": -90, "speed": -3000}):
        sim = simulate("pendulum", {**values, "duration": 6})
        margin = 25  # the box is 40 px across
        assert sim.xy[:, 0].min() > margin and sim.xy[:, 0].max() < SHEET_WIDTH - margin
        assert sim.xy[:, 1].min() > 40 + margin  # below the legend
        assert sim.xy[:, 1].max() < SHEET_HEIGHT - margin
    assert window.simulate("pendulum", {})
    pivot = window.doc.motion.rigid["pivot"]
    canvas = window.canvas
    window.doc.set_playhead(0.0)
    image = canvas.grab().toImage()
    ratio = image.devicePixelRatio()
    hub = canvas.to_widget(*pivot)
    body = canvas.to_widget(*window.doc.result.at(0.0)[0][:2])
    mid = QPointF((hub.x() + body.x()) / 2, (hub.y() + body.y()) / 2)

    def colour(p: QPointF) -> QColor:
        return image.pixelColor(round(p.x() * ratio), round(p.y() * ratio))

    paper = QColor(theme.PAPER)
    assert colour(mid) != paper, "no rod between the pivot and the body"
    ring = QPointF(hub.x() + 6, hub.y())
    assert colour(ring) != paper, "no pivot"


# -- keyboard, menus, stale values -------------------------------------------------------------


def test_after_enter_in_a_spin_box_space_and_arrows_go_to_the_player(window, qtbot):
    window.open_example("wave")
    spin = window.panel.sigma_s.spin
    qtbot.mouseClick(spin, Qt.MouseButton.LeftButton)
    spin.selectAll()
    qtbot.keyClicks(spin, "200")
    qtbot.keyClick(spin, Qt.Key.Key_Return)
    assert window.doc.params.sigma_s == pytest.approx(0.2)
    focus = QApplication.focusWidget()
    window.doc.set_playhead(1.0)
    qtbot.keyClick(focus, Qt.Key.Key_Right)
    assert window.doc.playhead == pytest.approx(1.0 + 1 / 24)
    qtbot.keyClick(QApplication.focusWidget(), Qt.Key.Key_Space)
    assert window.player.is_playing
    assert spin.text() == "200 ms"
    assert window.doc.params.sigma_s == pytest.approx(0.2)
    window.player.pause()


def test_a_click_on_the_figures_or_the_hold_length_keeps_the_keys_for_the_player(window, qtbot):
    window.open_example("wave")
    for field in (window.panel.figures.viewport(), window.timing_panel.length):
        qtbot.mouseClick(field, Qt.MouseButton.LeftButton)
        focus = QApplication.focusWidget() or window
        window.doc.set_playhead(1.0)
        qtbot.keyClick(focus, Qt.Key.Key_Right)
        assert window.doc.playhead == pytest.approx(1.0 + 1 / 24)
        qtbot.keyClick(QApplication.focusWidget() or window, Qt.Key.Key_Space)
        assert window.player.is_playing
        window.player.pause()


def test_loop_and_speed_on_the_transport_reach_the_playback_menu(window, qtbot):
    window.open_example("wave")
    transport = window.transport
    assert window.loop_action.isChecked()
    qtbot.mouseClick(transport.loop_button, Qt.MouseButton.LeftButton)
    assert not window.player.loop
    assert not window.loop_action.isChecked()
    transport.speed_box.setCurrentIndex(transport.speed_box.findData(2.0))
    assert window.player.speed == 2.0
    assert window.speed_actions[2.0].isChecked()
    assert not window.speed_actions[1.0].isChecked()
    window.speed_actions[0.5].trigger()  # and the menu reaches the transport
    assert transport.speed_box.currentData() == 0.5
    window.loop_action.trigger()
    assert transport.loop_button.isChecked() and window.player.loop


def test_no_stale_sigma_v_or_units_after_switching_documents(window):
    assert window.open_file(WALK)
    sigma_v = window.panel.sigma_v
    assert sigma_v.spin.suffix() == " bvh"
    captured = sigma_v.spin.text()
    window.new_keyframes()
    assert sigma_v.spin.suffix() == " px"
    assert sigma_v.spin.text() == "auto"
    assert sigma_v.spin.text() != captured
    window.open_example("stroke")
    shown = sigma_v.spin.text()
    window.new_document()
    assert window.doc.units["space"] == "px"
    assert sigma_v.spin.text() == "auto" != shown


def test_keyframe_ease_eases_into_every_corner_of_a_zigzag(window):
    rng = np.random.default_rng(0)
    t = np.sort(np.r_[0.0, rng.uniform(0, 2.16, 300), 2.16])
    corners = np.array([[100, 100], [250, 400], [400, 100], [550, 400], [700, 100], [850, 400]])
    legs = np.linalg.norm(np.diff(corners, axis=0), axis=1)
    at = np.r_[0, np.cumsum(legs)]
    s = t / 2.16 * at[-1]  # an even pace: the speed never dips at a corner
    traj = Trajectory(t, np.c_[np.interp(s, at, corners[:, 0]), np.interp(s, at, corners[:, 1])])
    window.doc.set_motion(Motion(traj), "zigzag")
    window.doc.set_method("keyframe-ease")
    keys = np.asarray(window.doc.result.params["keys"])
    for corner in at / at[-1] * 2.16:
        assert np.min(np.abs(keys - corner)) < 0.03, corner
    # each leg is eased on its own: slow into every corner, not one segment over 2.16 s
    result = run_method("keyframe-ease", traj, {})
    for corner in at[1:-1] / at[-1] * 2.16:
        near = result.warp([corner - 0.02, corner + 0.02])
        assert near[1] - near[0] < 0.01


# -- files -------------------------------------------------------------------------------------


def test_quitting_after_opening_an_example_asks_nothing_and_names_it_when_edited(window, request):
    window.start()  # the first start: the example stroke, playing
    window.open_example("wave")
    assert window.close()  # nothing was changed: no question (else no_dialogs fails it)
    window.show()
    window.open_example("wave")
    window.panel.sigma_s.spin.setValue(250)
    asked = request.getfixturevalue("questions_cancelled")
    assert not window.close()
    assert [text for _, text in asked] == ["Save the changes to Example: wave?"]


def test_bvh_export_suggests_a_name_next_to_the_capture(window, tmp_path, monkeypatch):
    capture = tmp_path / "takes" / "walk.bvh"
    capture.parent.mkdir()
    capture.write_text(WALK.read_text())
    assert window.open_file(capture)
    suggested = []

    def save_name(parent, caption, name, *args, **options):
        suggested.append(name)
        return "", ""

    monkeypatch.setattr(QFileDialog, "getSaveFileName", save_name)
    monkeypatch.setattr(QDialog, "exec", lambda self: QDialog.DialogCode.Accepted)
    window.export_dialog()
    assert suggested == [str(tmp_path / "takes" / "walk-retimed.bvh")]


def test_hold_labels_on_the_warp_plot_never_overlap_and_keep_the_longest(window):
    # 60 moves of 0.25 s with a 0.25 s rest after each: dozens of short holds on one plot
    rate, steps = 120.0, 60
    t = np.arange(int(rate * 0.5 * steps)) / rate
    phase = np.minimum((t % 0.5) / 0.25, 1.0)  # moving, then resting
    x = 100 + 12 * (np.floor(t / 0.5) + phase)
    window.doc.set_motion(Motion(Trajectory(t, np.c_[x, 300 + 0 * x])), "many holds")
    QApplication.processEvents()
    markers, doc = window.hold_plot_markers, window.doc
    holds = [h for h in doc.holds if doc.hold_frames(h) >= 2]
    assert len(holds) > 30
    seconds_per_px = window.panel.warp_plot.getViewBox().viewPixelSize()[0]
    shown = sorted(label.pos().x() for label in markers.labels if label.isVisible())
    assert 3 <= len(shown) < len(holds)  # some left out, not all
    assert np.all(np.diff(shown) / seconds_per_px >= 30 - 1e-6)
    longest = max(holds, key=doc.hold_frames)
    assert any(abs(x - 0.5 * (longest.start + longest.end)) < 1e-9 for x in shown)


def test_export_to_a_name_of_a_format_the_motion_cannot_take_is_refused(
    window, tmp_path, monkeypatch
):
    """Typing stroke.bvh for a stroke wrote stroke.bvh.svg without a word (the command line
    refuses a BVH of a stroke)."""
    from PySide6.QtWidgets import QDialog, QFileDialog, QMessageBox

    window.open_example("stroke")
    typed = tmp_path / "stroke.bvh"
    monkeypatch.setattr(QFileDialog, "getSaveFileName", lambda *a, **k: (str(typed), ""))
    monkeypatch.setattr(QDialog, "exec", lambda self: QDialog.DialogCode.Accepted)
    said = []
    monkeypatch.setattr(QMessageBox, "warning", lambda *a, **k: said.append(a[1:3]))
    window.export_dialog()
    assert said and "BVH" in said[0][1]
    assert list(tmp_path.iterdir()) == []  # nothing written


def test_the_wheel_scrolls_the_filter_panel_over_its_controls_until_one_is_clicked(window):
    """A wheel over the filter panel scrolls it, also where it passes over a slider or a number
    box: those change only once they have the keyboard (it set Ease and Accent to 0, silently)."""
    from PySide6.QtCore import QPointF
    from PySide6.QtWidgets import QApplication

    from tests.ui.events import wheel_event

    window.open_example("stroke")
    window.resize(1000, 560)  # short: the panel scrolls
    QApplication.processEvents()
    scroll = window.panel_scroll
    bar = scroll.verticalScrollBar()
    assert bar.maximum() > 0
    slider = window.panel.sigma_s.slider
    spin = window.panel.sigma_s.spin
    settings = dict(window.doc.settings["animation-bilateral"])
    for control in (slider, spin):
        before = bar.value()
        centre = QPointF(control.width() / 2, control.height() / 2)
        QApplication.sendEvent(control, wheel_event(control, centre, -120))
        assert bar.value() > before  # scrolled down
        bar.setValue(0)
    assert window.doc.settings["animation-bilateral"] == settings
    assert window.doc.undo_stack.count() == 0 or not window.doc.undo_stack.canUndo()
    # over the plots too (they never zoom by the wheel: it did nothing there)
    # (under real input a plot's view box took the wheel after the first step: the panel
    # stopped scrolling under the mouse; the plots never see it now)
    plots = window.panel.plots
    viewport = plots.viewport()
    box = window.panel.warp_plot.getViewBox()
    seen = []
    box.wheelEvent = lambda event, axis=None: seen.append(event)
    centre = plots.mapFromScene(box.mapToScene(box.boundingRect().center()))
    QApplication.sendEvent(viewport, wheel_event(viewport, QPointF(centre), -120))
    assert bar.value() > 0 and not seen
    bar.setValue(0)
    spin.setFocus()  # clicked or tabbed to: now it is the spin box's
    QApplication.processEvents()
    QApplication.sendEvent(spin, wheel_event(spin, QPointF(5, 5), 120))
    assert window.doc.settings["animation-bilateral"]["sigma_s"] > settings["sigma_s"]


def test_plot_time_axes_read_seconds_on_a_short_motion(window):
    """On a half-second keyframe motion the speed and warp plots read "time (s) (x0.001)" with
    ticks 200 and 400 (pyqtgraph's own unit prefix); the labels name their units."""
    from PySide6.QtWidgets import QApplication

    window.new_keyframes()
    window.canvas.add_key(100, 100)
    window.canvas.add_key(300, 200)
    QApplication.processEvents()
    plots = [*window.panel._row_plots, window.panel.warp_plot]
    for plot in plots:
        for side in ("bottom", "left"):
            axis = plot.getAxis(side)
            assert axis.autoSIPrefixScale == 1.0 and "(x" not in axis.labelString(), side
