"""How the editor's modules hang together: no import circles, one palette."""

from __future__ import annotations

import ast
import io
import re
import tokenize
from pathlib import Path

from PySide6.QtGui import QColor

import holdframe.ui
from holdframe.ui import theme

UI = Path(holdframe.ui.__file__).parent
HEX = re.compile(r"#[0-9a-fA-F]{3,8}\b")


def ui_imports(folder: Path = UI) -> dict[str, set[str]]:
    """Each module of ``folder`` (the package `holdframe.ui`) and the modules of the same
    package it imports anywhere: at the top, inside a function or under TYPE_CHECKING."""
    modules = {p.stem for p in folder.glob("*.py")}
    graph: dict[str, set[str]] = {}
    for path in folder.glob("*.py"):
        edges = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module:
                if node.module == "holdframe.ui":
                    edges |= {a.name for a in node.names if a.name in modules}
                elif node.module.startswith("holdframe.ui."):
                    edges.add(node.module.split(".")[2])
            elif isinstance(node, ast.Import):
                for alias in node.names:
                    if alias.name.startswith("holdframe.ui."):
                        edges.add(alias.name.split(".")[2])
        graph[path.stem] = edges - {path.stem}
    return graph


def import_cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Every module that can reach itself, with the path back (depth-first)."""
    cycles = []
    for start in sorted(graph):
        stack = [(start, [start])]
        seen = set()
        while stack:
            node, path = stack.pop()
            for nxt in sorted(graph.get(node, ())):
                if nxt == start:
                    cycles.append([*path, start])
                elif nxt not in seen:
                    seen.add(nxt)
                    stack.append((nxt, [*path, nxt]))
    return cycles


def colour_literals(folder: Path = UI) -> list[str]:
    """String literals in ``folder``'s modules, other than `theme`, that name a colour: a hex
    colour anywhere in them, or all of them a Qt colour name ("white")."""
    names = {n.lower() for n in QColor.colorNames()}
    found = []
    for path in sorted(folder.glob("*.py")):
        if path.name == "theme.py":
            continue
        tokens = tokenize.generate_tokens(io.StringIO(path.read_text()).readline)
        for tok in tokens:
            if tok.type != tokenize.STRING:
                continue
            text = ast.literal_eval(tok.string) if not tok.string.startswith("f") else tok.string
            if not isinstance(text, str):
                continue
            if HEX.search(text) or text.strip().lower() in names:
                found.append(f"{path.name}:{tok.start[0]}: {tok.string}")
    return found


def test_the_ui_modules_import_each_other_without_a_circle():
    graph = ui_imports()
    assert "timing_overlay" in graph["canvas"]  # the canvas uses the overlay…
    assert "canvas" not in graph["timing_overlay"]  # …and the overlay never the canvas
    assert import_cycles(graph) == []


def test_the_palette_is_written_once_in_theme():
    assert colour_literals() == []


def test_every_view_reads_the_theme():
    graph = ui_imports()
    for view in ("canvas", "panel", "timing_overlay", "hold_plots", "key_strip", "dialogs"):
        assert "theme" in graph[view], f"{view} paints colours without the theme"


def test_the_colours_a_user_tells_apart_are_distinct():
    roles = [
        theme.ORIGINAL,
        theme.RESULT,
        theme.HOLD,
        theme.INSERTED,
        theme.PIN,
        theme.KEY,
        theme.PAPER,
        theme.PATH,
    ]
    assert len({QColor(c).rgb() for c in roles}) == len(roles)
    assert all(QColor(c).isValid() for c in [*roles, *theme.METHOD_COLOURS.values()])
