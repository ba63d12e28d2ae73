"""Where the shipped assets (sprites, examples, the JSON Schema) are.

An installed wheel carries them inside the package (``holdframe/assets``); an editable install or
a source checkout uses the repository's top-level ``assets/`` folder.
"""

from __future__ import annotations

from pathlib import Path

_HERE = Path(__file__).resolve().parent


def assets_dir() -> Path:
    """The folder holding the shipped assets."""
    for candidate in (_HERE / "assets", _HERE.parent.parent / "assets"):
        if (candidate / "timed-path.schema.json").is_file():
            return candidate
    raise FileNotFoundError("Holdframe's assets folder is missing; reinstall Holdframe")


def asset(name: str) -> Path:
    """Path of one shipped asset, e.g. ``asset("examples/wave.json")``."""
    return assets_dir() / name
