"""A new retiming method is one `Method` in the registry: the command line, the comparison, the
panel and the comparison window take it with no other change (CONTRIBUTING.md's recipe)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from holdframe.cli import main
from holdframe.core.methods import METHODS, Method, _from_warp, uniform_grid
from holdframe.core.params import Param
from holdframe.resources import asset


def _linger(traj, values):
    """Linger at the start: t' = start + (t − start)^p / duration^(p−1), a pure retiming."""
    grid = uniform_grid(traj, traj.duration / 400)
    u = (grid - traj.start) / traj.duration
    warp = traj.start + traj.duration * u ** values["power"]
    return _from_warp("linger", traj, grid, warp, dict(values))


@pytest.fixture
def linger():
    spec = Method(
        "linger",
        "Linger at the start",
        "A test method: slow at the start, fast at the end.",
        (Param("power", "Power", "", 2.0, 1.0, 4.0, 0.1, 1),),
        retimes=True,
        run=_linger,
    )
    METHODS[spec.name] = spec
    yield spec
    del METHODS[spec.name]


def test_a_registered_method_runs_from_the_command_line(linger, tmp_path):
    out = tmp_path / "o.json"
    stroke = asset("examples/stroke.json")
    assert main(["retime", str(stroke), "-o", str(out), "--method", "linger"]) == 0
    data = json.loads(out.read_text())
    assert data["filter"] == {"method": "linger", "power": 2.0}
    t = np.asarray(data["retimed"]["t"])
    src = np.asarray(data["retimed"]["source_t"])
    expected = t[0] + (t[-1] - t[0]) * ((t - t[0]) / (t[-1] - t[0])) ** 2
    np.testing.assert_allclose(src, expected, atol=2e-3)
    report = tmp_path / "r.json"
    assert main(["compare", str(stroke), "-o", str(report), "--set", "linger.power=3"]) == 0
    assert json.loads(report.read_text())["methods"]["linger"]["params"]["power"] == 3.0


def test_a_registered_method_is_offered_by_the_panel_and_compared(linger, qtbot, tmp_path):
    from holdframe.ui.main_window import MainWindow

    window = MainWindow(data_dir=tmp_path / "data")
    qtbot.addWidget(window)
    window.open_example("wave")
    box = window.panel.method_box
    assert box.findData("linger") >= 0
    box.setCurrentIndex(box.findData("linger"))
    assert window.doc.method == "linger" and window.doc.result.name == "linger"
    window.panel.controls["linger"].widgets["power"].spin.setValue(3.0)
    assert window.doc.settings["linger"]["power"] == 3.0
    # the comparison window draws it in a colour of its own (its workers import the registry
    # as the source defines it, so a method added at run time, as here, is compared in-process
    # by `holdframe compare` above)
    from holdframe.ui import theme

    colour = theme.method_colour("linger")
    assert colour not in theme.METHOD_COLOURS.values() and colour.startswith("#")
    window.doc.wait_for_figures()  # nothing left to run once the method is unregistered
    window.doc.undo_stack.setClean()
    window.close()
