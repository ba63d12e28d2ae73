"""Shared test set-up: Qt runs offscreen so GUI tests need no screen, and every property test
draws the same examples on every run (hypothesis derandomized, no example database), so a
failure reproduces and a pass means the same thing on every machine."""

import os

from hypothesis import settings

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")

settings.register_profile("holdframe", derandomize=True, database=None, deadline=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "holdframe"))
