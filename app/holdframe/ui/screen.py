"""The editor window's first size, fitted to the screen (no import but Qt's widgets: the start
window reads it before anything heavy is imported)."""

from __future__ import annotations

from PySide6.QtCore import QRect
from PySide6.QtWidgets import QApplication

#: The editor window's first size (pixels); the start window has the same. On a smaller
#: screen, the screen's room (`first_size`).
EDITOR_SIZE = (1400, 860)
#: Room left around a first window on a screen smaller than `EDITOR_SIZE` (px): the window's
#: frame and title.
SCREEN_MARGIN = (16, 48)


def first_size(room: QRect | None = None) -> tuple[int, int]:
    """The editor window's first size: `EDITOR_SIZE`, or what the screen has room for (its
    available geometry ``room``, by default the primary screen's, less `SCREEN_MARGIN`),
    whichever is smaller in each direction. On a 1366 × 768 laptop the editor opened wider
    and taller than the screen. (The offscreen platform's screen is no one's: its windows keep
    the editor's size.)"""
    if room is None:
        screen = QApplication.primaryScreen()
        if screen is None or QApplication.platformName() == "offscreen":
            return EDITOR_SIZE
        room = screen.availableGeometry()
    return (
        min(EDITOR_SIZE[0], room.width() - SCREEN_MARGIN[0]),
        min(EDITOR_SIZE[1], room.height() - SCREEN_MARGIN[1]),
    )
