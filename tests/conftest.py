"""Shared test set-up: Qt runs offscreen so GUI tests need no screen."""

import os

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")
