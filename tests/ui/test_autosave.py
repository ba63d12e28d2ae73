"""One autosave per window, written off the GUI thread (issues 10 and 11)."""

import json
import threading

import pytest
from PySide6.QtWidgets import QMessageBox

from holdframe.core.timed_path import load_timed_path
from holdframe.resources import asset
from holdframe.ui.autosave import orphaned_autosaves

from .test_editor import draw_stroke, zigzag

WALK = asset("examples/mocap/cmu_131_01_start_walk_stop.bvh")


def edit(window):
    points, times = zigzag()
    draw_stroke(window.canvas, points, times)
    window.autosave_now()
    assert window.autosaver.wait()
    assert window.autosave_path.is_file()


def test_two_windows_keep_two_autosaves_and_closing_one_keeps_the_other(window, second):
    edit(window)
    edit(second)
    assert window.autosave_path != second.autosave_path
    second.doc.undo_stack.setClean()
    second.close()  # closing the second window removes only its own autosave
    assert window.autosave_path.is_file() and not second.autosave_path.exists()
    assert load_timed_path(window.autosave_path).original is not None


def test_only_the_autosave_of_a_crashed_window_is_offered(window, second, monkeypatch, qtbot):
    edit(window)
    asked = []
    monkeypatch.setattr(
        QMessageBox, "question", lambda *a, **k: asked.append(a) or QMessageBox.StandardButton.No
    )
    assert orphaned_autosaves(window.data_dir, own=second.autosaver) == []
    assert not second.offer_recovery() and asked == []  # the first window is alive: not offered
    assert window.autosave_path.is_file()
    window.autosaver.release_lock()  # the first window's process dies: the OS drops its lock
    assert orphaned_autosaves(window.data_dir, own=second.autosaver) == [window.autosave_path]


def test_a_lock_left_without_an_autosave_is_swept(window):
    """A window killed after taking its lock but before its first autosave left the lock file
    in the data folder for ever."""
    stale = window.data_dir / "autosave-99999-deadbeef.lock"
    stale.parent.mkdir(parents=True, exist_ok=True)
    stale.write_text("")
    edit(window)  # (the live window's own lock stays)
    assert orphaned_autosaves(window.data_dir, own=window.autosaver) == []
    assert not stale.exists() and window.autosaver.lock_path.exists()


def test_a_copy_restored_and_then_crashed_is_not_offered_twice(window, monkeypatch):
    """Killed between writing the restored work under its own name and removing the autosave
    it came from, the editor left two copies: after the next restore (or Discard) the older
    was offered again, for work already restored and then discarded."""
    from holdframe.ui import main_window as mw
    from holdframe.ui.main_window import MainWindow

    edit(window)
    first = window.autosave_path
    window.autosaver.release_lock()  # the first editor crashes
    monkeypatch.setattr(QMessageBox, "question", lambda *a, **k: QMessageBox.StandardButton.Yes)
    keep = mw.remove_orphan
    monkeypatch.setattr(mw, "remove_orphan", lambda path: None)  # it crashes before removing
    second = MainWindow(data_dir=window.data_dir)
    try:
        assert second.offer_recovery()
        assert first.is_file() and second.autosave_path.is_file()  # two copies of one work
    finally:
        second.autosaver.release_lock()  # … and the second crashes too
        second.doc.undo_stack.setClean()
    monkeypatch.setattr(mw, "remove_orphan", keep)
    monkeypatch.setattr(QMessageBox, "question", lambda *a, **k: QMessageBox.StandardButton.Discard)
    third = MainWindow(data_dir=window.data_dir)
    try:
        assert not third.offer_recovery()  # the newest copy discarded …
        assert orphaned_autosaves(window.data_dir, own=third.autosaver) == []  # … with its
    finally:  # copy: nothing is offered again
        third.close()
        second.close()


def test_a_restored_keyframe_animation_is_in_keyframe_mode(window, qtbot, monkeypatch):
    """Opening a keyframe file turns Keyframe mode on; restoring one left the canvas recording,
    so a drag drew a stroke over the keys."""
    from PySide6.QtCore import QPoint, Qt

    from holdframe.ui.main_window import MainWindow

    window.new_keyframes()
    for x in (150, 300, 450):
        qtbot.mouseClick(window.canvas, Qt.MouseButton.LeftButton, pos=QPoint(x, 250))
    window.autosave_now()
    assert window.autosaver.wait() and window.autosave_path.is_file()
    window.autosaver.release_lock()
    monkeypatch.setattr(QMessageBox, "question", lambda *a, **k: QMessageBox.StandardButton.Yes)
    fresh = MainWindow(data_dir=window.data_dir)
    try:
        assert fresh.offer_recovery()
        assert len(fresh.doc.motion.keys) == 3 and fresh.canvas.keyframe_mode
    finally:
        fresh.doc.undo_stack.setClean()
        fresh.close()


def encode_with_pid(item):
    """The autosave object and the id of the process that encoded it (picklable: module-level)."""
    import os

    from holdframe.snapshot import autosave_json

    return {**autosave_json(item), "encoded_by": os.getpid()}


def test_autosave_encodes_and_writes_in_another_process(window):
    """Encoding in a thread of the editor's process took the GIL from the GUI for up to 1 s."""
    import os

    window.autosaver._encode = encode_with_pid
    edit(window)
    written = json.loads(window.autosave_path.read_text())
    assert written["encoded_by"] != os.getpid()
    assert threading.current_thread() is threading.main_thread()


def test_superseded_snapshots_are_coalesced(window, monkeypatch):
    from holdframe.ui import autosave

    edit(window)
    gate, started, written = threading.Event(), threading.Event(), []
    real = autosave.run_in_worker

    def slow_write(fn, path, encode, item):  # the first write is still running while edits go on
        started.set()
        gate.wait(10)
        written.append(item[0].scene.tracks[0].settings["animation-bilateral"]["sigma_s"])
        real(fn, path, encode, item)

    def autosave_at(value):
        window.panel.sigma_s.spin.setValue(value)
        window.doc.seal_edits()
        window.autosave_now()

    monkeypatch.setattr(autosave, "run_in_worker", slow_write)
    autosave_at(300)
    assert started.wait(10)  # the writer holds the first snapshot (no race with the next ones)
    for value in range(320, 700, 20):  # 19 more edits, each autosaved at once
        autosave_at(value)
    gate.set()
    assert window.autosaver.wait()
    assert written == [pytest.approx(0.3), pytest.approx(0.68)]  # the rest was superseded
    assert load_timed_path(window.autosave_path).filter.sigma_s == pytest.approx(0.68)


def test_the_autosave_is_never_half_written(window):
    edit(window)
    seen_bad, stop = [], threading.Event()

    def reader():  # reads the autosave while it is rewritten: always a whole file
        while not stop.is_set():
            try:
                json.loads(window.autosave_path.read_text())
            except FileNotFoundError:
                pass
            except ValueError as exc:
                seen_bad.append(exc)

    thread = threading.Thread(target=reader)
    thread.start()
    for value in range(300, 500, 20):
        window.panel.sigma_s.spin.setValue(value)
        window.doc.seal_edits()
        window.autosave_now()
        assert window.autosaver.wait()
    stop.set()
    thread.join()
    assert seen_bad == []


def test_an_autosave_of_the_walk_is_encoded_and_written_off_the_gui_thread(window, monkeypatch):
    from holdframe.ui import autosave

    assert window.open_file(WALK, ask=False)
    window.panel.sigma_s.spin.setValue(250)  # unsaved: an autosave is due
    window.doc.wait_for_figures()  # (while the change filters, the autosave waits its turn)
    gate, threads = threading.Event(), []
    real = autosave.run_in_worker

    def held_back(fn, path, encode, item):  # the encoding and writing, held until released
        threads.append(threading.current_thread())
        assert gate.wait(30)
        real(fn, path, encode, item)

    monkeypatch.setattr(autosave, "run_in_worker", held_back)
    window.autosave_now()  # returns while the whole write is still held back
    assert not window.autosaver.wait(0.0)
    gate.set()
    assert window.autosaver.wait()
    assert threads and threads[0] is not threading.main_thread()
    assert load_timed_path(window.autosave_path).original is not None


def test_a_file_opened_after_a_restored_autosave_is_not_marked_modified(
    window, monkeypatch, tmp_path
):
    """After restoring an autosave every file that window opened had "*" in its title and
    asked to be saved on closing, with nothing to undo."""
    from holdframe.ui.main_window import MainWindow

    edit(window)
    saved = tmp_path / "clean.json"
    window.doc.undo_stack.setClean()
    assert window.save_to(saved)
    edit(window)  # unsaved work, then the window's process dies
    window.autosaver.release_lock()
    monkeypatch.setattr(QMessageBox, "question", lambda *a, **k: QMessageBox.StandardButton.Yes)
    fresh = MainWindow(data_dir=window.data_dir)
    try:
        assert fresh.offer_recovery() and fresh.doc.is_modified  # the restored work is unsaved
        assert fresh.open_file(saved, ask=False)  # (as after Discard in the question)
        assert not fresh.doc.is_modified and not fresh.isWindowModified()
    finally:
        fresh.doc.undo_stack.setClean()
        fresh.close()
