import os

import pytest

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")


@pytest.fixture(scope="session")
def qapp_cls():
    from PySide6.QtWidgets import QApplication

    from holdframe.ui.app import make_application

    make_application()
    return QApplication


@pytest.fixture
def no_dialogs(monkeypatch):
    """Dialogs must never block a test: one opened unexpectedly fails it loudly."""
    from PySide6.QtWidgets import QMessageBox

    def unexpected(*args, **kwargs):
        raise AssertionError(f"unexpected dialog: {args[1:3]}")

    monkeypatch.setattr(QMessageBox, "question", unexpected)
    monkeypatch.setattr(QMessageBox, "warning", unexpected)


@pytest.fixture
def questions_cancelled(monkeypatch) -> list[tuple[str, str]]:
    """Every question dialog asked from now on, as (title, text), each answered Cancel."""
    from PySide6.QtWidgets import QMessageBox

    asked: list[tuple[str, str]] = []

    def cancel(*args, **kwargs):
        asked.append((args[1], args[2]))
        return QMessageBox.StandardButton.Cancel

    monkeypatch.setattr(QMessageBox, "question", cancel)
    return asked


@pytest.fixture
def window(qtbot, tmp_path, no_dialogs):
    from holdframe.ui.main_window import MainWindow

    w = MainWindow(data_dir=tmp_path / "data")
    w.show()
    qtbot.waitExposed(w)
    yield w
    w.doc.undo_stack.setClean()  # no close prompt at teardown
    w.canvas.pending_keys.clear()
    w.close()
    w.deleteLater()


@pytest.fixture
def second(qtbot, window):
    """Another editor window sharing ``window``'s data folder (autosaves, recent files)."""
    from holdframe.ui.main_window import MainWindow

    w = MainWindow(data_dir=window.data_dir)
    w.show()
    qtbot.waitExposed(w)
    yield w
    w.doc.undo_stack.setClean()
    w.close()
    w.deleteLater()
