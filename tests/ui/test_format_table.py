"""One table of formats for the CLI and the editor: a fake format added to it shows in both."""

from __future__ import annotations

import numpy as np
import pytest
from PySide6.QtWidgets import QDialog, QFileDialog, QMessageBox

from holdframe import io
from holdframe.cli import main
from holdframe.core.timed_path import write_text_atomic
from holdframe.resources import asset
from holdframe.ui import main_window
from holdframe.ui.main_window import ExportDialog, export_formats


def _write_fake(export: io.Export, path: str) -> None:
    times = export.planar()[0]
    write_text_atomic(path, f"FAKE {len(times)} frames at {export.rate:g} fps\n")


@pytest.fixture
def fake_format():
    fmt = io.register(io.Format("fake", "Fake frames", (".fake.txt",), _write_fake, needs="planar"))
    yield fmt
    io.unregister("fake")


def test_a_fake_format_reaches_the_cli(fake_format, tmp_path, capsys):
    stroke = str(asset("examples/stroke.json"))
    assert main(["retime", stroke, "-o", str(tmp_path / "a.fake.txt")]) == 0
    assert (tmp_path / "a.fake.txt").read_text().startswith("FAKE ")
    assert main(["retime", stroke, "-o", str(tmp_path / "b.out"), "--format", "fake"]) == 0
    assert (tmp_path / "b.out").read_text().endswith("at 24 fps\n")
    with pytest.raises(SystemExit):
        main(["retime", "--help"])
    assert "fake" in capsys.readouterr().out


def test_a_fake_format_reaches_file_export(fake_format, window, tmp_path, monkeypatch):
    window.doc.load(asset("examples/stroke.json"))
    assert fake_format in export_formats(window.doc.kind)
    seen = {}

    def exec_dialog(dialog: ExportDialog) -> int:
        seen["items"] = [dialog.format.itemText(i) for i in range(dialog.format.count())]
        dialog.format.setCurrentIndex(dialog.format.findData("fake"))
        dialog.fps.setValue(12)
        return QDialog.DialogCode.Accepted

    def save_name(parent, caption, suggested, filters, **options):
        seen["suggested"], seen["filters"] = suggested, filters
        return str(tmp_path / "out.fake.txt"), filters.split(";;")[0]

    monkeypatch.setattr(ExportDialog, "exec", exec_dialog)
    monkeypatch.setattr(QFileDialog, "getSaveFileName", save_name)
    window.export_dialog()
    assert "Fake frames (*.fake.txt)" in seen["items"]
    assert seen["filters"].split(";;")[0] == "Fake frames (*.fake.txt)"
    assert seen["suggested"].endswith("stroke-retimed.fake.txt")
    assert (tmp_path / "out.fake.txt").read_text().endswith("at 12 fps\n")


def test_the_export_dialog_offers_the_format_last_exported(window, tmp_path, monkeypatch):
    window.doc.load(asset("examples/stroke.json"))
    offered = []

    rates = []

    def exec_dialog(dialog: ExportDialog) -> int:
        offered.append(dialog.format.currentData())
        rates.append(dialog.fps.value())
        dialog.format.setCurrentIndex(dialog.format.findData("svg"))
        dialog.fps.setValue(30.0)  # a fixed rate typed
        return QDialog.DialogCode.Accepted

    monkeypatch.setattr(ExportDialog, "exec", exec_dialog)
    monkeypatch.setattr(
        QFileDialog, "getSaveFileName", lambda *a, **k: (str(tmp_path / "out.svg"), a[3])
    )
    window.export_dialog()
    # (the second over the first: the editor asks, as the file dialog is told not to)
    monkeypatch.setattr(QMessageBox, "question", lambda *a, **k: QMessageBox.StandardButton.Yes)
    window.export_dialog()
    assert offered[0] == window.doc.spec.default_export != "svg"
    assert offered[1] == "svg"  # the choice is remembered
    assert rates == [24.0, 30.0]  # and so is the fixed rate (it went back to the chart's)
    assert (tmp_path / "out.svg").read_text().startswith("<?xml")


def test_export_offers_the_formats_that_fit_the_motion(window):
    window.doc.load(asset("examples/stroke.json"))
    names = [f.name for f in export_formats(window.doc.kind)]
    assert {"lottie", "svg", "css", "waapi", "csv", "gif", "mp4"} <= set(names)
    assert "bvh" not in names
    window.doc.load(asset("examples/mocap/cmu_131_03_start_hop_stop.bvh"))
    names = [f.name for f in export_formats(window.doc.kind)]
    assert "bvh" in names and "svg" not in names and "csv" in names


def test_editor_export_by_suffix_writes_each_format(window, tmp_path):
    window.doc.load(asset("examples/stroke.json"))
    for suffix, starts in ((".svg", "<?xml"), (".lottie.json", '{"v":'), (".csv", "track,frame,")):
        out = tmp_path / f"x{suffix}"
        assert window.export_to(out, 24)
        assert out.read_text().startswith(starts)
    assert main_window.io is io


def test_editor_export_writes_off_the_gui_thread_while_the_window_paints(
    window, tmp_path, monkeypatch
):
    """A GIF export (seconds for a long scene) is written on a thread of its own while the
    event loop runs: a timer of the window fires during the write, and the file is written."""
    import threading

    from PySide6.QtCore import QTimer

    window.doc.load(asset("examples/stroke.json"))
    real_write = io.write
    ticked = threading.Event()
    seen = {}

    def write(data, path, format=None):
        seen["thread"] = threading.current_thread()
        seen["ticked"] = ticked.wait(10.0)  # set by the GUI thread's timer, if its loop runs
        return real_write(data, path, format)

    monkeypatch.setattr(io, "write", write)
    timer = QTimer()
    timer.setInterval(5)
    timer.timeout.connect(ticked.set)
    timer.start()
    out = tmp_path / "x.gif"
    assert window.export_to(out, 12)
    timer.stop()
    assert seen["thread"] is not threading.main_thread() and seen["ticked"]
    assert out.read_bytes()[:6] == b"GIF89a"

    # a writer's error is the editor's one-line dialog, as before (raised on the GUI thread)
    def refuse(data, path, format=None):
        raise ValueError("the disc is full")

    shown = []
    monkeypatch.setattr(io, "write", refuse)
    monkeypatch.setattr(window, "show_error", lambda *message: shown.append(message))
    assert not window.export_to(tmp_path / "y.gif", 12)
    assert shown == [("Cannot export", "the disc is full")]


def test_a_method_that_makes_new_poses_exports_to_the_web_formats(window, tmp_path):
    window.doc.load(asset("examples/wave.json"))
    window.doc.set_method("cartoon")
    assert window.doc.result.source_t is None
    out = tmp_path / "wave.csv"
    assert window.export_to(out, 30)
    header, first = out.read_text().splitlines()[:2]
    assert header == "track,frame,t_s,x_px,y_px" and first.startswith("wave,0,0.0,")
    assert window.export_to(tmp_path / "wave.svg", None)


def test_track_a_one_track_format_refuses_a_scene_and_takes_a_named_track(fake_format, tmp_path):
    """A writer registered without ``scenes`` gets one track's Export, as it always did: a scene
    showing several is a one-line error naming them, and --track picks one."""
    import json

    from holdframe.scene.file import scene_json
    from tests.scene.test_tracks import three_track_scene
    from tests.test_reliability import assert_one_line_error, cli

    path = tmp_path / "scene.json"
    path.write_text(json.dumps(scene_json(three_track_scene())))
    out = tmp_path / "s.fake.txt"
    status, err = cli("retime", path, "-o", out)
    assert_one_line_error(status, err, "ball, shadow")
    assert not out.exists()
    assert main(["retime", str(path), "-o", str(out), "--track", "shadow"]) == 0
    assert out.read_text().startswith("FAKE ")


def test_an_export_name_decides_its_format_or_gets_the_chosen_suffix():
    """File ▸ Export with SVG picked wrote SVG text into "noext" and into "wrong.gif"."""
    from holdframe import io
    from holdframe.ui.main_window import export_formats, export_target

    formats = export_formats("sketch")
    svg, gif = io.FORMATS["svg"], io.FORMATS["gif"]
    assert export_target("/x/noext", svg, formats) == ("/x/noext.svg", svg)
    assert export_target("/x/wrong.gif", svg, formats) == ("/x/wrong.gif", gif)  # as the CLI
    assert export_target("/x/take.final", svg, formats) == ("/x/take.final.svg", svg)
    assert export_target("/x/a.lottie.json", svg, formats)[1] is io.FORMATS["lottie"]
    bvh = io.FORMATS["bvh"]
    assert bvh not in formats  # a sketch cannot be a BVH: the name gets the chosen suffix
    assert export_target("/x/a.bvh", svg, formats) == ("/x/a.bvh.svg", svg)


def test_the_export_dialog_stays_until_the_export_is_written(window, tmp_path, monkeypatch):
    """Esc and a close do not take the export's dialog away while the file is written (it went,
    and the window took edits that the file being written did not have)."""
    import threading

    from PySide6.QtCore import QEvent, Qt, QTimer
    from PySide6.QtGui import QCloseEvent, QKeyEvent
    from PySide6.QtWidgets import QApplication

    from holdframe.ui.waiting import WaitDialog

    window.doc.load(asset("examples/stroke.json"))
    real_write = io.write
    tried = threading.Event()
    seen = []

    def write(data, path, format=None):
        tried.wait(30.0)
        return real_write(data, path, format)

    def try_to_dismiss() -> None:
        dialogs = [d for d in window.findChildren(WaitDialog) if d.isVisible()]
        if not dialogs:
            return  # not shown yet: it shows after a moment
        dialog = dialogs[0]
        QApplication.sendEvent(
            dialog,
            QKeyEvent(QEvent.Type.KeyPress, Qt.Key.Key_Escape, Qt.KeyboardModifier.NoModifier),
        )
        QApplication.sendEvent(dialog, QCloseEvent())
        QApplication.processEvents()
        seen.append(dialog.isVisible() and QApplication.activeModalWidget() is dialog)
        poke.stop()
        tried.set()

    monkeypatch.setattr(io, "write", write)
    poke = QTimer()
    poke.setInterval(20)
    poke.timeout.connect(try_to_dismiss)
    poke.start()
    assert window.export_to(tmp_path / "x.svg", None)
    assert seen == [True]
    assert not [d for d in window.findChildren(WaitDialog) if d.isVisible()]  # gone once written


def test_an_export_leaves_no_dialog_behind(window, tmp_path, qtbot, monkeypatch):
    """Once an export is written its dialog is gone for good, whether it showed or not: the
    window's shortcuts work again (a dialog left behind kept them from the window)."""
    import time

    from PySide6.QtCore import Qt
    from PySide6.QtWidgets import QApplication

    from holdframe.ui.waiting import SHOW_AFTER_MS, WaitDialog

    window.doc.load(asset("examples/stroke.json"))
    real_write = io.write

    def slow(data, path, format=None):
        time.sleep(SHOW_AFTER_MS / 1000 + 0.3)  # (long enough for the dialog to show)
        return real_write(data, path, format)

    for write in (real_write, slow):
        monkeypatch.setattr(io, "write", write)
        assert window.export_to(tmp_path / "x.svg", None)
        qtbot.wait(SHOW_AFTER_MS + 200)
        assert not [d for d in window.findChildren(WaitDialog) if d.isVisible()]
        assert QApplication.activeModalWidget() is None
        tracks = len(window.doc.tracks)
        qtbot.keyClick(window, Qt.Key.Key_D, Qt.KeyboardModifier.ControlModifier)  # Duplicate
        assert len(window.doc.tracks) == tracks + 1


def test_the_window_takes_no_input_while_an_export_is_written(window, tmp_path, monkeypatch):
    """Before its dialog shows, too: a shortcut pressed while the file is written does
    nothing (it could start a second export, or quit mid-write)."""
    import threading

    from PySide6.QtCore import QEvent, Qt, QTimer
    from PySide6.QtGui import QKeyEvent
    from PySide6.QtWidgets import QApplication

    window.doc.load(asset("examples/stroke.json"))
    real_write = io.write
    pressed = threading.Event()

    def write(data, path, format=None):
        pressed.wait(30.0)
        return real_write(data, path, format)

    def press() -> None:
        for kind in (QEvent.Type.KeyPress, QEvent.Type.KeyRelease):
            event = QKeyEvent(kind, Qt.Key.Key_D, Qt.KeyboardModifier.ControlModifier)
            QApplication.sendEvent(window.canvas, event)
        window.close()  # File ▸ Quit, or the window manager's close
        pressed.set()

    monkeypatch.setattr(io, "write", write)
    QTimer.singleShot(30, press)
    tracks = len(window.doc.tracks)
    assert window.export_to(tmp_path / "x.svg", None)
    assert pressed.is_set() and len(window.doc.tracks) == tracks
    assert window.isVisible()  # not closed mid-write


def test_a_capture_exported_to_bvh_keeps_its_frame_rate(window, tmp_path, monkeypatch):
    """The Export dialog leaves the fixed rate off for a format that keeps the motion's own
    times (BVH, timed-path JSON) and on for the frame formats: a capture's BVH export came out
    at 24 fps, not its 120."""
    from holdframe.sources.bvh import load_bvh

    source = asset("examples/mocap/cmu_131_03_start_hop_stop.bvh")
    window.doc.load(source)
    fixed = {}

    def exec_dialog(dialog: ExportDialog) -> int:
        for name in ("csv", "bvh"):  # the defaults, whatever was chosen before
            dialog.format.setCurrentIndex(dialog.format.findData(name))
            fixed[name] = dialog.fixed.isChecked()
        return QDialog.DialogCode.Accepted

    monkeypatch.setattr(ExportDialog, "exec", exec_dialog)
    monkeypatch.setattr(
        QFileDialog, "getSaveFileName", lambda *a, **k: (str(tmp_path / "hop.bvh"), a[3])
    )
    window.export_dialog()
    assert fixed == {"csv": True, "bvh": False}
    out, original = load_bvh(tmp_path / "hop.bvh"), load_bvh(source)
    assert out.frame_time == pytest.approx(original.frame_time)
    assert len(out.frames) == len(original.frames)


def test_saving_a_capture_suggests_a_timed_path_beside_it(window, tmp_path, monkeypatch):
    """Save of a document opened from a BVH suggests NAME.json beside the capture (it suggested
    ~/motion.json), never the capture itself."""
    import shutil

    capture = tmp_path / "hop.bvh"
    shutil.copy(asset("examples/mocap/cmu_131_03_start_hop_stop.bvh"), capture)
    window.doc.load(capture)
    suggested = []

    def save_name(parent, caption, name, filters, **options):
        suggested.append(name)
        return "", ""

    monkeypatch.setattr(QFileDialog, "getSaveFileName", save_name)
    assert not window.save_as_dialog()
    assert suggested == [str(tmp_path / "hop.json")]


def test_an_example_capture_with_a_track_added_saves_at_home(window, monkeypatch, tmp_path):
    """A track added to the hop example named the window after the install folder's BVH,
    and Save suggested writing into the install folder."""
    from pathlib import Path

    window.open_capture_example("hop")
    assert window.display_name() == "Example: hop (CMU mocap)"
    from holdframe.core.timed_path import load_timed_path
    from holdframe.motion import Motion

    stroke = Motion(load_timed_path(asset("examples/stroke.json")).original)
    window.doc.add_track(stroke, text="Add")  # another track, current
    assert window.display_name() == "Untitled"  # (a scene of the user's own now)
    suggested = []
    monkeypatch.setattr(
        QFileDialog, "getSaveFileName", lambda *a, **k: suggested.append(a[2]) or ("", "")
    )
    window.save_as_dialog()
    assert suggested == [str(Path.home() / "cmu_131_03_start_hop_stop.json")]


def test_export_with_one_key_placed_says_to_place_a_second(window, monkeypatch, qtbot):
    """One key in Keyframe mode is no motion yet: Export says what makes one (it said "Draw or
    open a motion first" beside the key)."""
    from PySide6.QtCore import QPoint, Qt

    window.new_keyframes()
    qtbot.mouseClick(window.canvas, Qt.MouseButton.LeftButton, pos=QPoint(200, 200))
    assert len(window.canvas.pending_keys) == 1
    shown = []
    monkeypatch.setattr(window, "show_error", lambda *message: shown.append(message))
    window.export_dialog()
    assert shown == [
        ("Nothing to export", "Place a second key: a keyframe animation needs at least two.")
    ]


def test_one_key_placed_is_unsaved_work(window, questions_cancelled, qtbot):
    """One key placed is no motion yet, but it is the user's work: the title shows it unsaved,
    and closing asks before the key is lost (it closed without asking)."""
    from PySide6.QtCore import QPoint, Qt

    window.new_keyframes()
    assert not window.isWindowModified()
    qtbot.mouseClick(window.canvas, Qt.MouseButton.LeftButton, pos=QPoint(200, 200))
    assert window.isWindowModified()
    assert not window.close()
    assert [title for title, _ in questions_cancelled] == ["Unsaved key"]
    assert len(window.canvas.pending_keys) == 1
    window.canvas.delete_selected_key()
    assert not window.canvas.pending_keys and not window.isWindowModified()
    assert window.close()


def test_a_locked_keyframe_tracks_keys_are_not_edited_or_copied(window, qtbot):
    """Delete on a locked keyframe track made a phantom lone key; a click over it made a new
    track of copies of its keys and the click; with Add armed, a first key over an unlocked
    keyframe track removed that track."""
    from PySide6.QtCore import QPoint, QPointF, Qt

    window.new_keyframes()
    canvas, doc = window.canvas, window.doc
    for at in (QPoint(200, 200), QPoint(420, 260)):
        qtbot.mouseClick(canvas, Qt.MouseButton.LeftButton, pos=at)
    doc.set_key_timing(1, hold=0.25)  # (a held key: a new track took its hold)
    keyed = doc.track
    doc.set_track_flag(keyed.id, "locked", True)
    canvas.selected_key = 1
    assert canvas.delete_selected_key()
    assert doc.scene.track(keyed.id).motion is keyed.motion and not canvas.pending_keys
    assert window.statusBar().currentMessage() == "keys is locked: unlock it to edit its keys"
    qtbot.mouseClick(canvas, Qt.MouseButton.LeftButton, pos=QPoint(300, 400))
    assert len(canvas.pending_keys) == 1 and len(doc.tracks) == 1  # a new track's first key
    qtbot.mouseClick(canvas, Qt.MouseButton.LeftButton, pos=QPoint(500, 420))
    assert len(doc.tracks) == 2 and len(doc.track.motion.keys) == 2  # its own two keys only
    # … timed afresh: not at the locked track's key times and holds
    np.testing.assert_allclose(doc.track.motion.key_times, [0.0, 0.5])
    np.testing.assert_array_equal(doc.track.motion.key_holds, [0.0, 0.0])
    # a locked key dragged is refused, not copied into a new track
    doc.select_track(keyed.id)
    at = canvas.to_widget(*keyed.motion.keys[1])
    qtbot.mousePress(canvas, Qt.MouseButton.LeftButton, pos=at.toPoint())
    qtbot.mouseMove(canvas, (at + QPointF(0, 60)).toPoint())
    qtbot.mouseRelease(canvas, Qt.MouseButton.LeftButton, pos=(at + QPointF(0, 60)).toPoint())
    assert len(doc.tracks) == 2 and doc.scene.track(keyed.id).motion is keyed.motion
    assert window.statusBar().currentMessage() == "keys is locked: unlock it to edit its keys"
    # Add armed over an unlocked keyframe track: its first key leaves that track as it is
    doc.select_track(doc.tracks[-1].id)
    unlocked = doc.track
    window.arm_new_track()
    qtbot.mouseClick(canvas, Qt.MouseButton.LeftButton, pos=QPoint(250, 480))
    assert doc.scene.track(unlocked.id).motion is unlocked.motion and len(doc.tracks) == 2
    assert len(canvas.pending_keys) == 1


def test_a_lone_key_is_undone_and_redone_as_any_key_edit(window, qtbot):
    """Undo went from two keys straight to none: the first key placed, no motion yet, is a
    step of its own, and the second key's step brings it back when undone."""
    from PySide6.QtCore import QPoint, Qt

    window.new_keyframes()
    canvas = window.canvas
    qtbot.mouseClick(canvas, Qt.MouseButton.LeftButton, pos=QPoint(200, 200))
    first = canvas.keys().copy()
    qtbot.mouseClick(canvas, Qt.MouseButton.LeftButton, pos=QPoint(420, 260))
    assert window.doc.motion is not None and len(canvas.keys()) == 2
    window.undo_action.trigger()  # the second key: the first is shown again, as placed
    assert window.doc.motion is None and len(canvas.pending_keys) == 1
    np.testing.assert_array_equal(canvas.keys(), first)
    assert window.isWindowModified()  # (a key placed is unsaved work)
    window.undo_action.trigger()  # the first key
    assert len(canvas.keys()) == 0 and not window.isWindowModified()
    window.redo_action.trigger()
    np.testing.assert_array_equal(canvas.keys(), first)
    window.redo_action.trigger()
    assert window.doc.motion is not None and len(canvas.keys()) == 2 and not canvas.pending_keys
    # deleting down to one key is refused (the track went, with its name, start and settings,
    # and the next key made another track)
    track = window.doc.track
    canvas.selected_key = 1
    assert canvas.delete_selected_key()
    assert window.doc.track is track and len(canvas.keys()) == 2 and not canvas.pending_keys
    assert window.statusBar().currentMessage().startswith("A keyframe animation needs two keys")


def test_a_key_placed_goes_with_the_document_it_was_placed_in(window, qtbot, monkeypatch):
    """Discarding a lone key for a new document leaves no key on the new one."""
    from PySide6.QtCore import QPoint, Qt
    from PySide6.QtWidgets import QMessageBox

    window.new_keyframes()
    qtbot.mouseClick(window.canvas, Qt.MouseButton.LeftButton, pos=QPoint(200, 200))
    monkeypatch.setattr(QMessageBox, "question", lambda *a: QMessageBox.StandardButton.Discard)
    window.open_example("wave")
    assert not window.canvas.pending_keys and not window.isWindowModified()
    assert len(window.canvas.keys()) == 0


def test_an_export_never_replaces_the_files_the_document_was_read_from(window, tmp_path):
    """Export onto the open scene's own file wrote only its shown tracks over it, and a BVH
    export onto the capture it was opened from replaced the capture: both are refused, and
    the files are left as they were."""
    import shutil

    from holdframe.resources import asset

    scene = tmp_path / "scene.json"
    window.open_example("stroke")
    assert window.save_to(scene)
    before = scene.read_bytes()
    shown = []
    window.show_error = lambda *message: shown.append(message)
    assert not window.export_to(str(scene), None, "json")
    assert scene.read_bytes() == before
    assert "scene.json is this scene's own file" in shown[-1][1]
    capture = tmp_path / "walk.bvh"
    shutil.copy(asset("examples/mocap/cmu_131_01_start_walk_stop.bvh"), capture)
    raw = capture.read_bytes()
    assert window.open_file(capture, ask=False)
    assert not window.export_to(str(capture), None, "bvh")
    assert capture.read_bytes() == raw
    assert "the capture this motion was opened from" in shown[-1][1]
    other = tmp_path / "walk-retimed.bvh"
    assert window.export_to(str(other), None, "bvh") and other.is_file()
    # nor does a save: File ▸ Save typed over the capture wrote JSON into walk.bvh
    assert not window.save_to(capture)
    assert capture.read_bytes() == raw
    assert "walk.bvh is the capture this motion was opened from; a save" in shown[-1][1]
    assert window.save_to(tmp_path / "walk.json")


def test_the_dialogs_refuse_a_file_read_here_before_asking_to_replace_it(
    window, tmp_path, monkeypatch
):
    """Qt's file dialog asked "replace it?" for the open scene's own file, and then the
    export was refused: the refusal comes first, with no question; an ordinary existing file
    is asked about once, by the editor, the dialog told not to ask."""
    from PySide6.QtWidgets import QDialog, QFileDialog, QMessageBox

    scene = tmp_path / "scene.json"
    window.open_example("stroke")
    assert window.save_to(scene)
    before = scene.read_bytes()
    options = []

    def save_name(parent, caption, name, filters, **k):
        options.append(k.get("options"))
        return str(target), filters.split(";;")[0]

    monkeypatch.setattr(QFileDialog, "getSaveFileName", save_name)
    monkeypatch.setattr(ExportDialog, "exec", lambda self: QDialog.DialogCode.Accepted)
    asked, shown = [], []
    monkeypatch.setattr(
        QMessageBox, "question", lambda *a, **k: asked.append(a[2]) or QMessageBox.StandardButton.No
    )
    window.show_error = lambda *message: shown.append(message)
    target = scene
    window.export_dialog()
    assert asked == [] and "scene.json is this scene's own file" in shown[-1][1]
    assert scene.read_bytes() == before
    assert all(o & QFileDialog.Option.DontConfirmOverwrite for o in options)
    # an ordinary file that exists: asked once, kept on No
    target = tmp_path / "other.json"
    target.write_text("{}")
    window.export_dialog()
    assert asked == ["other.json already exists. Replace it?"]
    assert target.read_text() == "{}"
    window.save_as_dialog()
    assert len(asked) == 2 and target.read_text() == "{}"
    monkeypatch.setattr(QMessageBox, "question", lambda *a, **k: QMessageBox.StandardButton.Yes)
    assert window.save_as_dialog() and target.read_text() != "{}"


def test_saving_over_a_file_changed_since_it_was_opened_asks(window, tmp_path, monkeypatch):
    """Another window's save of the same file was overwritten without a word."""
    import os

    from PySide6.QtWidgets import QMessageBox

    path = tmp_path / "shared.json"
    window.open_example("stroke")
    assert window.save_to(path)
    window.doc.set_track_flag(window.doc.current_id, "solo", True)
    theirs = path.read_bytes() + b"\n"  # another program's save since
    path.write_bytes(theirs)
    os.utime(path, ns=(1, 1))
    asked = []
    monkeypatch.setattr(
        QMessageBox,
        "question",
        lambda *a, **k: asked.append(a[1]) or QMessageBox.StandardButton.Cancel,
    )
    assert not window.save()
    assert asked == ["File changed"] and path.read_bytes() == theirs
    assert window.isWindowModified()
    monkeypatch.setattr(QMessageBox, "question", lambda *a, **k: QMessageBox.StandardButton.Save)
    assert window.save() and path.read_bytes() != theirs
    monkeypatch.setattr(QMessageBox, "question", lambda *a, **k: pytest.fail("asked again"))
    window.doc.set_track_flag(window.doc.current_id, "solo", False)
    assert window.save()  # its own save since: not asked again


def test_export_offers_what_every_shown_track_can_be_written_in(window, tmp_path, monkeypatch):
    """A scene of a capture and 2-D tracks was offered CSV, the frame list and the 2-D formats
    (by its current track's kind), and each then failed."""
    import json
    from dataclasses import replace

    from holdframe.scene.file import scene_json
    from tests.scene.test_tracks import three_track_scene

    scene = three_track_scene()
    walker = replace(scene.tracks[2], visible=True)
    path = tmp_path / "mixed.json"
    path.write_text(json.dumps(scene_json(scene.with_track(walker))))
    assert window.open_file(path, ask=False)
    window.doc.select_track(window.doc.scene.named("ball").id)
    kinds = [t.motion.kind for t in window.doc.shown_tracks()]
    assert sorted(f.name for f in export_formats(kinds)) == ["bvh", "json"]
    assert "csv" in [f.name for f in export_formats(["sketch", "keyframes"])]
    assert "bvh" not in [f.name for f in export_formats(["sketch", "keyframes"])]
    # a name typed for a format the capture cannot take names the capture (it said "this
    # motion", of a scene whose current track is 2-D)
    shown = []
    window.show_error = lambda *message: shown.append(message)
    monkeypatch.setattr(ExportDialog, "exec", lambda dialog: QDialog.DialogCode.Accepted)
    monkeypatch.setattr(
        QFileDialog, "getSaveFileName", lambda *a, **k: (str(tmp_path / "m.svg"), a[3])
    )
    window.export_dialog()
    assert "which track 'walker' cannot be written in (hide it" in shown[-1][1]
    assert not (tmp_path / "m.svg").exists()
    # every format offered writes the scene
    for fmt in export_formats(kinds):
        out = tmp_path / f"out{fmt.suffixes[0]}"
        assert window.export_to(str(out), None, fmt.name) and out.is_file()


def test_export_of_an_example_suggests_the_home_folder(window, monkeypatch):
    """Export of the hop example suggested writing into the install's assets folder."""
    from pathlib import Path

    window.open_capture_example("hop")
    suggested = []
    monkeypatch.setattr(ExportDialog, "exec", lambda dialog: QDialog.DialogCode.Accepted)
    monkeypatch.setattr(
        QFileDialog, "getSaveFileName", lambda *a, **k: suggested.append(a[2]) or ("", "")
    )
    window.export_dialog()
    assert Path(suggested[0]).parent == Path.home()
    assert Path(suggested[0]).name.startswith("cmu_131_03_start_hop_stop-retimed")


def test_bvh_is_offered_only_for_one_capture_timed_by_a_retiming(window, tmp_path, monkeypatch):
    """BVH was offered for two shown captures, or a capture on a method that makes new poses
    (the cartoon filter), and the writer then refused it; a name typed ``.bvh`` says why."""
    from holdframe.scene.model import Scene

    window.open_capture_example("hop")
    doc = window.doc
    capture = doc.track
    assert "bvh" in [f.name for f in doc_formats(window)]
    doc.set_method("cartoon")
    assert "bvh" not in [f.name for f in doc_formats(window)]
    refused = typed_export(window, tmp_path, monkeypatch, "c.bvh")
    assert "its method makes new ones" in refused and not (tmp_path / "c.bvh").exists()
    two = Scene((capture, capture.copy("hop 2")))
    doc.replace_with(two, None)
    assert "bvh" not in [f.name for f in doc_formats(window)]
    refused = typed_export(window, tmp_path, monkeypatch, "two.bvh")
    assert "holds one capture, and 2 are shown" in refused
    assert not (tmp_path / "two.bvh").exists()
    doc.set_track_flag(doc.scene.tracks[1].id, "visible", False)
    assert "bvh" in [f.name for f in doc_formats(window)]
    # the capture hidden beside a stroke: a typed .bvh names it (it said "which this motion
    # cannot be written in")
    from dataclasses import replace

    from holdframe.scene.file import read_scene

    stroke = read_scene(asset("examples/stroke.json")).scene.tracks[0]
    hidden = replace(capture, visible=False, method="animation-bilateral")
    doc.replace_with(Scene((hidden, stroke)), None)
    doc.select_track(hidden.id)
    refused = typed_export(window, tmp_path, monkeypatch, "hidden.bvh")
    assert f"the capture track {hidden.name!r} is hidden (show it" in refused


def doc_formats(window) -> list:
    """What File ▸ Export offers for the window's shown tracks."""
    offered = []

    def capture(dialog):
        offered.extend(dialog.formats)
        return QDialog.DialogCode.Rejected

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(ExportDialog, "exec", capture)
        window.export_dialog()
    return offered


def typed_export(window, tmp_path, monkeypatch, name: str) -> str:
    """The error File ▸ Export shows for a file name typed as ``name``."""
    shown = []
    monkeypatch.setattr(window, "show_error", lambda *message: shown.append(message))
    monkeypatch.setattr(ExportDialog, "exec", lambda dialog: QDialog.DialogCode.Accepted)
    monkeypatch.setattr(
        QFileDialog, "getSaveFileName", lambda *a, **k: (str(tmp_path / name), a[3])
    )
    window.export_dialog()
    return shown[-1][1]
