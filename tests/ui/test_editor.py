"""The editor, driven offscreen with real Qt events (pytest-qt)."""

import json
import time

import jsonschema
import numpy as np
import pytest
from PySide6.QtCore import QPointF, Qt
from PySide6.QtGui import QColor
from PySide6.QtWidgets import QMessageBox

from holdframe.core.bilateral import FilterParams, retime
from holdframe.core.timed_path import load_timed_path, only_track
from holdframe.resources import asset

from .events import draw_pen_stroke, draw_stroke, send_mouse

SCHEMA = json.loads(asset("timed-path.schema.json").read_text())


def zigzag(n=60, start_ms=1_000_000, step_ms=8):
    xs = np.linspace(100, 500, n)
    ys = 200 + 80 * np.sin(np.linspace(0, 3 * np.pi, n))
    times = [start_ms + i * step_ms + (3 if i % 3 == 0 else 0) for i in range(n)]
    return list(zip(xs.tolist(), ys.tolist(), strict=True)), times


def test_a_stroke_of_real_mouse_events_is_recorded_with_their_timestamps(window):
    canvas = window.canvas
    points, times = zigzag()
    draw_stroke(canvas, points, times)
    traj = window.doc.original
    assert traj is not None and len(traj) == len(points)
    np.testing.assert_allclose(traj.t, (np.array(times) - times[0]) / 1000.0)
    expected = [canvas.to_scene(QPointF(*p)) for p in points]
    np.testing.assert_allclose(traj.points, [[p.x(), p.y()] for p in expected], atol=1e-9)
    assert window.doc.result is not None  # retimed at once
    assert window.doc.undo_stack.undoText() == "Record Motion"


def test_a_tablet_pen_stroke_keeps_its_pressure_and_timestamps(window, tmp_path):
    points = [(100 + 8 * i, 300 - 3 * i) for i in range(30)]
    times = [50_000 + 5 * i for i in range(30)]
    pressures = [0.2 + 0.02 * i for i in range(30)]
    draw_pen_stroke(window.canvas, points, times, pressures)
    motion = window.doc.motion
    assert motion is not None and len(motion.trajectory) == 30
    np.testing.assert_allclose(motion.trajectory.t, (np.array(times) - times[0]) / 1000)
    np.testing.assert_allclose(motion.pressure, pressures)
    path = tmp_path / "pen.json"
    window.save_to(path)
    assert only_track(json.loads(path.read_text()))["original"]["pressure"] == pytest.approx(
        pressures
    )


def test_the_stroke_draws_itself_while_it_is_recorded(window):
    from PySide6.QtCore import QEvent

    canvas = window.canvas
    send_mouse(canvas, QEvent.Type.MouseButtonPress, QPointF(100, 200), 1000)
    for i in range(1, 20):
        send_mouse(canvas, QEvent.Type.MouseMove, QPointF(100 + 10 * i, 200), 1000 + 8 * i)
    assert canvas.is_recording
    image = canvas.grab().toImage()
    ink = QColor(image.pixel(150, 200))
    assert ink.red() < 90 and ink.green() < 90 and ink.blue() < 90  # dark ink under the stroke
    send_mouse(canvas, QEvent.Type.MouseButtonRelease, QPointF(300, 200), 1200)
    assert not canvas.is_recording and window.doc.original is not None


def test_a_pause_while_dragging_becomes_a_hold(window):
    points = [(100 + 10 * i, 300) for i in range(20)]
    times = [5000 + 10 * i for i in range(10)] + [5000 + 10 * i + 600 for i in range(10, 20)]
    draw_stroke(window.canvas, points, times)
    traj = window.doc.original
    rest = traj.at(0.09)[0]
    for t in (0.2, 0.4, 0.6):  # inside the 0.6 s pause the pose stays where the pointer rested
        np.testing.assert_allclose(traj.at(t)[0], rest)


def test_a_click_without_movement_records_nothing(window):
    draw_stroke(window.canvas, [(50, 50), (50, 50)], [100, 100])
    assert window.doc.original is None
    assert window.doc.undo_stack.count() == 0


def test_moving_a_control_refilters_and_the_plots_show_what_the_core_computes(window):
    window.open_example("wave")
    panel = window.panel
    panel.sigma_s.spin.setValue(300)  # ms
    assert window.doc.params.sigma_s == pytest.approx(0.3)
    expected = retime(window.doc.original, FilterParams(sigma_s=0.3))
    data = panel.curve_data()
    np.testing.assert_allclose(data["retimed 0"][1], expected.retimed.points[:, 0])
    np.testing.assert_allclose(data["retimed 1"][1], expected.retimed.points[:, 1])
    np.testing.assert_allclose(data["warp"][1], expected.grid_warp)
    np.testing.assert_allclose(data["original 0"][1], window.doc.original.points[:, 0])
    # σv: leaving auto takes the typed value
    panel.sigma_v_auto.setChecked(False)
    panel.sigma_v.spin.setValue(12.5)
    assert window.doc.params.sigma_v == 12.5
    panel.passes.setValue(2)
    panel.strength.spin.setValue(0.5)
    expected = retime(window.doc.original, FilterParams(0.3, 12.5, 2, 0.5))
    np.testing.assert_allclose(panel.curve_data()["retimed 0"][1], expected.retimed.points[:, 0])
    assert "→" in panel.figures.text()


def test_the_ease_control_refilters_live_in_milliseconds(window, qtbot):
    window.open_example("stroke")  # the first-start example: it pauses halfway
    panel = window.panel
    ease = panel.controls["animation-bilateral"].widgets["ease"]
    assert ease.spin.suffix() == " ms" and ease.value() == pytest.approx(60)
    assert window.doc.params.ease == pytest.approx(0.06)
    eased = window.doc.figures.hold_edge_speed_after
    assert eased < 0.25
    assert "Speed at hold edges" in panel.figures.text()
    # dragging the slider to 0 ms: the stop snaps again, and plots and figures follow at once
    ease.slider.setValue(0)
    assert window.doc.params.ease == 0.0
    expected = retime(window.doc.original, FilterParams(ease=0.0))
    np.testing.assert_allclose(panel.curve_data()["warp"][1], expected.grid_warp)
    qtbot.waitUntil(lambda: window.doc.figures_current, timeout=30_000)  # right after the frame
    # (the figures follow; with the cartoon timing on the stop no longer snaps at ease 0: the
    # exaggeration's eases stay — issue 17)
    assert window.doc.figures.hold_edge_speed_after != eased
    ease.editFinished.emit()  # the drag ends: the next change is its own undo step
    ease.spin.setValue(120)
    assert window.doc.params.ease == pytest.approx(0.12)
    expected = retime(window.doc.original, FilterParams(ease=0.12))
    np.testing.assert_allclose(panel.curve_data()["warp"][1], expected.grid_warp)
    window.doc.undo_stack.undo()
    assert window.doc.params.ease == 0.0


def test_playheads_follow_the_document_and_clicking_a_plot_scrubs(window, qtbot):
    window.open_example("wave")
    window.doc.set_playhead(1.25)
    assert all(p == pytest.approx(1.25) for p in window.panel.playhead_positions())
    plot = window.panel._row_plots[0]
    vb = plot.getViewBox()
    (_, _), (y_low, y_high) = vb.viewRange()
    scene_pos = vb.mapViewToScene(QPointF(2.5, (y_low + y_high) / 2))
    view = window.panel.plots
    widget_pos = view.mapFromScene(scene_pos)
    qtbot.mouseClick(view.viewport(), Qt.MouseButton.LeftButton, pos=widget_pos)
    assert window.doc.playhead == pytest.approx(2.5, abs=0.05)


def test_sprites_are_drawn_where_the_core_says(window):
    window.open_example("wave")
    doc = window.doc
    for tau in (0.4, 1.0, 2.7):
        doc.set_playhead(tau)
        original, retimed = window.canvas.sprite_poses()
        np.testing.assert_allclose(original, doc.original.at(tau)[0])
        core = retime(doc.original, doc.params)
        np.testing.assert_allclose(retimed, core.retimed_at(tau)[0])
        image = window.canvas.grab().toImage()
        centre = window.canvas.to_widget(*retimed)
        colour = QColor(image.pixel(round(centre.x()), round(centre.y())))
        sprite_yellow = QColor("#ffcf4d")
        assert abs(colour.red() - sprite_yellow.red()) < 40
        assert abs(colour.green() - sprite_yellow.green()) < 40
        assert colour.blue() < 140


def test_player_keeps_real_time(window, qtbot):
    window.open_example("wave")
    player = window.player
    player.set_loop(False)
    window.doc.set_playhead(0.0)
    player.set_speed(2.0)
    player.frame_log = []
    player.play()
    qtbot.waitUntil(lambda: len(player.frame_log) >= 3, timeout=30_000)
    time.sleep(0.3)  # the event loop stalls: no timer ticks, frames are late
    stalled = len(player.frame_log)
    qtbot.waitUntil(lambda: len(player.frame_log) >= stalled + 3, timeout=30_000)
    player.pause()
    log = np.asarray(player.frame_log)
    wall, shown = log[:, 0], log[:, 1]
    assert np.diff(wall).max() > 0.25  # the stall is in the log
    # every frame shows where 2× the wall clock says, the one after the stall included
    np.testing.assert_allclose(shown - shown[0], 2 * (wall - wall[0]), atol=0.005)
    assert window.doc.playhead == pytest.approx(shown[-1])
    assert shown[-1] - shown[0] > 2 * 0.3  # the stall's 0.3 s of wall clock at 2×, shown
    # (from a known place: on a loaded machine the frames above may have run near the end,
    # past which a position is held at the end)
    window.doc.set_playhead(1.0)
    player._restart_clock()
    assert player.position_at(0.5) == pytest.approx(2.0)


def test_player_loops_and_stops_at_the_end(window):
    window.open_example("wave")
    player = window.player
    window.doc.set_playhead(0.0)
    player._restart_clock()
    end = window.doc.original.end
    player.set_loop(True)
    assert player.position_at(end + 0.5) == pytest.approx(0.5)
    player.set_loop(False)
    assert player.position_at(end + 0.5) == end


def test_keyboard_space_plays_arrows_step_home_end(window, qtbot):
    window.open_example("wave")
    window.doc.set_playhead(1.0)
    qtbot.keyClick(window, Qt.Key.Key_Right)
    assert window.doc.playhead == pytest.approx(1.0 + 1 / 24)
    qtbot.keyClick(window, Qt.Key.Key_Left)
    qtbot.keyClick(window, Qt.Key.Key_Left)
    assert window.doc.playhead == pytest.approx(1.0 - 1 / 24)
    qtbot.keyClick(window, Qt.Key.Key_End)
    assert window.doc.playhead == window.doc.original.end
    qtbot.keyClick(window, Qt.Key.Key_Home)
    assert window.doc.playhead == 0.0
    qtbot.keyClick(window, Qt.Key.Key_Space)
    assert window.player.is_playing
    qtbot.keyClick(window, Qt.Key.Key_Space)
    assert not window.player.is_playing


def test_save_and_open_round_trip(window, tmp_path):
    points, times = zigzag()
    draw_stroke(window.canvas, points, times)
    window.panel.sigma_s.spin.setValue(220)
    recorded = window.doc.original
    path = tmp_path / "stroke.json"
    assert window.save_to(path)
    assert not window.doc.is_modified
    jsonschema.validate(json.loads(path.read_text()), SCHEMA)
    window.new_document()
    assert window.doc.original is None
    assert window.open_file(path)
    np.testing.assert_array_equal(window.doc.original.t, recorded.t)
    np.testing.assert_array_equal(window.doc.original.points, recorded.points)
    assert window.doc.params.sigma_s == pytest.approx(0.22)
    assert window.recent_files()[0] == path.resolve()


def test_export_at_a_fixed_frame_rate_validates(window, tmp_path):
    window.open_example("bounce")
    out = tmp_path / "export.json"
    assert window.export_to(out, 30.0)
    data = json.loads(out.read_text())
    jsonschema.validate(data, SCHEMA)
    np.testing.assert_allclose(np.diff(data["retimed"]["t"]), 1 / 30, atol=1e-9)
    expected = retime(window.doc.original, window.doc.params)
    np.testing.assert_allclose(data["retimed"]["points"], expected.retimed_at(data["retimed"]["t"]))


def test_undo_and_redo_cover_recording_parameters_and_clearing(window):
    points, times = zigzag()
    draw_stroke(window.canvas, points, times)
    recorded = window.doc.original
    window.panel.sigma_s.spin.setValue(400)
    window.panel.sigma_s.spin.setValue(450)  # one edit: merges into one step
    window.doc.seal_edits()
    window.panel.passes.setValue(3)
    window.doc.clear_motion()
    assert window.doc.original is None
    stack = window.doc.undo_stack
    stack.undo()
    assert window.doc.original is recorded
    stack.undo()
    assert window.doc.params.passes == 1
    stack.undo()
    assert window.doc.params.sigma_s == pytest.approx(0.15)
    assert window.panel.sigma_s.value() == pytest.approx(150)
    stack.undo()
    assert window.doc.original is None
    stack.redo()
    stack.redo()
    assert window.doc.params.sigma_s == pytest.approx(0.45)
    np.testing.assert_allclose(
        window.panel.curve_data()["retimed 0"][1],
        retime(recorded, FilterParams(sigma_s=0.45)).retimed.points[:, 0],
    )


def test_bad_file_shows_a_dialog_and_leaves_the_document(window, tmp_path, monkeypatch):
    window.open_example("wave")
    before = window.doc.original
    shown = []
    monkeypatch.setattr(QMessageBox, "warning", lambda *a: shown.append(a[2]))
    bad = tmp_path / "bad.json"
    bad.write_text(
        '{"format": "holdframe.timed-path", "version": 1, "original": '
        '{"t": [0, 0.5, 0.5], "points": [[0, 0], [1, 1], [2, 2]]}}'
    )
    assert not window.open_file(bad)
    assert window.doc.original is before
    assert len(shown) == 1 and "original.t[2]" in shown[0]


def test_autosave_and_recovery_after_a_crash(window, qtbot, tmp_path, monkeypatch):
    from holdframe.ui.main_window import MainWindow

    points, times = zigzag()
    draw_stroke(window.canvas, points, times)
    window.panel.passes.setValue(2)
    window.autosave_now()
    assert window.autosaver.wait()
    assert window.autosave_path.is_file()
    recorded = window.doc.original
    # the "crashed" window is gone without closing (the OS drops its lock); a new one starts
    window.autosaver.release_lock()
    monkeypatch.setattr(QMessageBox, "question", lambda *a, **k: QMessageBox.StandardButton.Yes)
    crashed = window.autosave_path
    fresh = MainWindow(data_dir=window.data_dir)
    try:
        assert fresh.offer_recovery()
        np.testing.assert_array_equal(fresh.doc.original.points, recorded.points)
        assert fresh.doc.params.passes == 2
        assert fresh.doc.is_modified
        # the restored work is on disk under the new window's name before the old autosave
        # goes: a second crash straight after the restore loses nothing (it lost it all)
        assert fresh.autosave_path.is_file() and not crashed.exists()
        again = load_timed_path(fresh.autosave_path)
        np.testing.assert_array_equal(again.original.points, recorded.points)
    finally:
        fresh.doc.undo_stack.setClean()
        fresh.close()


def test_saving_removes_the_autosave(window, tmp_path):
    points, times = zigzag()
    draw_stroke(window.canvas, points, times)
    window.autosave_now()
    assert window.autosaver.wait()
    assert window.autosave_path.is_file()
    window.save_to(tmp_path / "x.json")
    assert window.autosaver.wait()
    assert not window.autosave_path.exists()


def test_closing_with_unsaved_work_asks_first(window, questions_cancelled):
    points, times = zigzag()
    draw_stroke(window.canvas, points, times)
    assert not window.close()
    assert [title for title, _ in questions_cancelled] == ["Unsaved changes"]
    assert window.isVisible()


def test_failed_save_keeps_the_old_file(window, tmp_path, monkeypatch):
    path = tmp_path / "keep.json"
    path.write_text("precious")
    window.open_example("wave")
    shown = []
    monkeypatch.setattr(QMessageBox, "warning", lambda *a: shown.append(a[2]))
    monkeypatch.setattr(
        "holdframe.core.timed_path.os.replace",
        lambda *a: (_ for _ in ()).throw(OSError(28, "No space left on device")),
    )
    assert not window.save_to(path)
    assert path.read_text() == "precious"
    assert shown and "could not write" in shown[0]


def test_sprite_png_can_be_loaded_and_bad_sprite_is_refused(window, tmp_path, monkeypatch):
    from PySide6.QtGui import QImage

    png = tmp_path / "dot.png"
    image = QImage(20, 10, QImage.Format.Format_ARGB32)
    image.fill(QColor("red"))
    image.save(str(png))
    shown = []
    monkeypatch.setattr(QMessageBox, "warning", lambda *a: shown.append(a[2]))
    assert not window.load_sprite(png)  # no track to give it to
    assert "no track" in shown.pop()
    draw_stroke(window.canvas, *zigzag())
    assert window.load_sprite(png)
    assert window.doc.track.look.sprite == str(png.resolve())  # saved with the track's look
    assert window.canvas.sprite.width == pytest.approx(2 * window.canvas.sprite.height)
    junk = tmp_path / "junk.png"
    junk.write_text("not a picture")
    assert not window.load_sprite(junk)
    assert shown
    assert window.doc.track.look.sprite == str(png.resolve())
    window.doc.undo_stack.undo()  # loading a sprite is one undo step
    assert window.doc.track.look.sprite is None


def test_dropping_a_json_file_opens_it(window, tmp_path):
    from PySide6.QtCore import QMimeData, QUrl
    from PySide6.QtGui import QDropEvent

    mime = QMimeData()
    mime.setUrls([QUrl.fromLocalFile(str(asset("examples/bounce.json")))])
    event = QDropEvent(
        QPointF(10, 10),
        Qt.DropAction.CopyAction,
        mime,
        Qt.MouseButton.LeftButton,
        Qt.KeyboardModifier.NoModifier,
    )
    window.dropEvent(event)
    expected = load_timed_path(asset("examples/bounce.json")).original
    np.testing.assert_array_equal(window.doc.original.points, expected.points)


def test_first_start_shows_the_example_retimed_and_playing(window, qtbot):
    window.start(None)
    assert window.doc.original is not None and window.doc.result is not None
    assert "Example" in window.windowTitle()
    assert window.player.is_playing
    qtbot.waitUntil(lambda: window.doc.playhead > 0.1, timeout=30_000)
    window.player.pause()


def test_start_on_a_file_opens_it_and_a_bad_one_explains(window, tmp_path, monkeypatch):
    window.start(asset("examples/bounce.json"))
    assert len(window.doc.original) == len(load_timed_path(asset("examples/bounce.json")).original)
    shown = []
    monkeypatch.setattr(QMessageBox, "warning", lambda *a: shown.append(a[2]))
    window.start(tmp_path / "missing.json")
    assert shown and "no such file" in shown[0]
    assert window.doc.original is None


def test_a_one_dimensional_motion_opens_and_plays(window, tmp_path):
    path = tmp_path / "one.json"
    t = np.linspace(0, 2, 241)
    path.write_text(
        json.dumps(
            {
                "format": "holdframe.timed-path",
                "version": 1,
                "original": {"t": t.tolist(), "points": [[v] for v in np.sin(3 * t)]},
            }
        )
    )
    assert window.open_file(path)
    window.doc.set_playhead(1.0)
    assert not window.canvas.grab().toImage().isNull()
    assert window.panel.curve_data()["retimed 0"][1].shape == (241,)
