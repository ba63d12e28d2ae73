"""Motions the export tests play back: a sketch with a hold, a tumbling rigid body (rotation) and
a keyframe animation, each retimed by the CLI at 12, 24 and 30 fps; and the real players
(headless Chromium and Firefox, one of each per session)."""

from __future__ import annotations

import json
import math
import os
import select
import subprocess
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from holdframe.cli import main
from holdframe.core.trajectory import from_events
from holdframe.sources.keyframes import keyframe_trajectory

FPS = 24.0
#: The rates every player is checked at.
RATES = (12.0, 24.0, 30.0)
CASES = ("sketch", "rigid", "keyframes")
PLAYERS = Path(__file__).resolve().parents[1] / "players"
CHROMIUM = "/usr/bin/chromium"
FIREFOX = "/usr/bin/firefox-esr"
CHROMIUM_ARGS = [
    "--no-sandbox",
    "--headless",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]


@dataclass
class Case:
    """One motion: its input file and the retimed motion at every 1/F s frame (the reference
    the exports are compared with), as the timed-path JSON the CLI writes with --fps F."""

    name: str
    source: Path
    t: np.ndarray  # frame times, s, from the motion's start
    xy: np.ndarray  # F × 2, px
    angle: np.ndarray | None  # radians, rigid body only
    fps: float = FPS

    @property
    def options(self) -> tuple[str, ...]:
        """The CLI options that export this case's frame rate."""
        return ("--fps", f"{self.fps:g}")

    def holds(self) -> np.ndarray:
        """Indices k ≥ 1 of frames that repeat frame k − 1 (to 1e-6 px and rad)."""
        same = np.all(np.abs(np.diff(self.xy, axis=0)) <= 1e-6, axis=1)
        if self.angle is not None:
            same &= np.abs(np.diff(self.angle)) <= 1e-6
        return np.flatnonzero(same) + 1


def write_timed_path(path: Path, t, points, **extra) -> Path:
    data = {
        "format": "holdframe.timed-path",
        "version": 1,
        "units": {"time": "s", "space": "px"},
        "original": {"t": list(map(float, t)), "points": np.asarray(points).tolist()},
        **extra,
    }
    path.write_text(json.dumps(data))
    return path


def _make_sources(folder: Path) -> dict[str, Path]:
    # A sketch: right for 0.6 s, a 0.5 s pause (a hold), then down and left.
    t1 = np.linspace(0.0, 0.6, 37)
    t2 = np.linspace(1.1, 1.7, 37)
    xs = np.r_[100 + 400 * (t1 / 0.6) ** 2, 500 - 200 * ((t2 - 1.1) / 0.6)]
    ys = np.r_[150 + 30 * np.sin(t1 * 5), 150 + 30 * np.sin(3.0) + 250 * ((t2 - 1.1) / 0.6)]
    sketch = from_events(np.r_[t1, t2], np.c_[xs, ys])
    paths = {
        "sketch": write_timed_path(folder / "sketch.json", sketch.t, sketch.points),
    }
    keys = np.array([[80, 300], [300, 120], [520, 320], [400, 420], [150, 380]], float)
    kf = keyframe_trajectory(keys, 0.5)
    paths["keyframes"] = write_timed_path(
        folder / "keyframes.json",
        kf.t,
        kf.points,
        keyframes={"keys": keys.tolist(), "spacing": 0.5},
    )
    rigid = folder / "tumble.json"
    assert main(["simulate", "tumble", "--no-retime", "-o", str(rigid)]) == 0
    paths["rigid"] = rigid
    return paths


@pytest.fixture(scope="session")
def sources(tmp_path_factory) -> dict[str, Path]:
    return _make_sources(tmp_path_factory.mktemp("motions"))


@pytest.fixture(scope="session")
def motion(sources, tmp_path_factory):
    """``motion(name, fps)``: the `Case` of that motion retimed at ``fps`` (cached)."""
    folder = tmp_path_factory.mktemp("references")
    made: dict[tuple[str, float], Case] = {}

    def case(name: str, fps: float = FPS) -> Case:
        if (name, fps) not in made:
            ref = folder / f"{name}-{fps:g}.json"
            assert main(["retime", str(sources[name]), "-o", str(ref), "--fps", f"{fps:g}"]) == 0
            data = json.loads(ref.read_text())
            t = np.asarray(data["retimed"]["t"])
            p = np.asarray(data["retimed"]["points"])
            angle = None
            if data["units"].get("pose") == "rigid-2d":
                angle = p[:, 2] / data["rigid_body"]["angle_scale"]
            made[name, fps] = Case(name, sources[name], t - t[0], p[:, :2], angle, fps)
        return made[name, fps]

    return case


@pytest.fixture(scope="session")
def cases(motion) -> dict[str, Case]:
    """The three motions at 24 fps."""
    return {name: motion(name) for name in CASES}


@pytest.fixture(scope="session")
def exported(sources, tmp_path_factory):
    """``exported(case_name, suffix_or_format, *options)``: the path of that motion exported by
    the CLI with those options (cached per session)."""
    folder = tmp_path_factory.mktemp("exports")
    made: dict[tuple[str, str], Path] = {}

    def export(name: str, suffix: str, *options: str) -> Path:
        key = (name, suffix + "".join(options))
        if key not in made:
            out = folder / f"{name}-{len(made)}{suffix}"
            argv = ["retime", str(sources[name]), "-o", str(out), *options]
            assert main(argv) == 0
            made[key] = out
        return made[key]

    return export


def expected_frame_count(duration: float, fps: float = FPS) -> int:
    """Frames 0, 1/F, … up to the first at or after the end (computed here, independently)."""
    k = 0
    while k / fps < duration - 1e-9:
        k += 1
    return k + 1


@pytest.fixture(scope="session")
def browser():
    """Headless Chromium driven by playwright; skips only when chromium is not installed."""
    if not Path(CHROMIUM).exists():
        missing = f"chromium is not installed ({CHROMIUM}); .ci/run installs it with apt-get"
        if os.environ.get("CI"):
            pytest.fail(missing + ", so on CI it must be there")
        pytest.skip(missing)
    from playwright.sync_api import sync_playwright

    with sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS, headless=True)
        yield b
        b.close()


def _absent(what: str) -> None:
    """Skip (fail on CI, which installs every player) because ``what`` is missing."""
    if os.environ.get("CI"):
        pytest.fail(what + ", so on CI it must be there")
    pytest.skip(what)


class Firefox:
    """Debian's firefox-esr driven by puppeteer-core over WebDriver BiDi (tests/players/
    firefox.mjs): one browser and page per session, requests as JSON lines."""

    def __init__(self) -> None:
        script = PLAYERS / "firefox.mjs"
        self.proc = subprocess.Popen(
            ["node", str(script), FIREFOX],
            cwd=PLAYERS,
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
        )
        self.version = self._reply(120.0)["ready"]

    def _reply(self, timeout: float) -> dict:
        ready, _, _ = select.select([self.proc.stdout], [], [], timeout)
        line = self.proc.stdout.readline() if ready else ""
        if not line:
            self.close()
            raise RuntimeError(f"firefox-esr did not answer within {timeout:g} s")
        return json.loads(line)

    def evaluate(self, fn: str, arg=None, content: str | None = None, script=None):
        """``fn(arg)`` (JS source) evaluated in the page, after setting its content and adding
        the script file, when given."""
        request = {"content": content, "script": str(script) if script else None}
        self.proc.stdin.write(json.dumps({**request, "fn": fn, "arg": arg}) + "\n")
        self.proc.stdin.flush()
        reply = self._reply(120.0)
        if "error" in reply:
            raise AssertionError("in firefox-esr: " + reply["error"])
        return reply["ok"]

    def close(self) -> None:
        if self.proc.poll() is None:
            self.proc.stdin.close()
            try:
                self.proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()


@pytest.fixture(scope="session")
def firefox():
    """One firefox-esr for the session; skips only when firefox-esr or puppeteer-core is absent."""
    if not Path(FIREFOX).exists():
        _absent(f"firefox-esr is not installed ({FIREFOX}); .ci/run installs it with apt-get")
    if not (PLAYERS / "node_modules" / "puppeteer-core").exists():
        _absent("puppeteer-core is missing: run `npm ci` in tests/players (.ci/run does)")
    fx = Firefox()
    yield fx
    fx.close()


@pytest.fixture
def page(browser):
    p = browser.new_page()
    yield p
    p.close()


def half_frames(case: Case) -> np.ndarray:
    """Times (s) of every frame and of the middle between frames: 0, ½/F, 1/F, …"""
    return np.arange(2 * len(case.t) - 1) / (2 * case.fps)


def assert_plays_like(
    case: Case, xy, angle_deg=None, within: float = 0.5, clock: float = 0.0
) -> None:
    """Player positions ``xy`` (px) at `half_frames`: at every frame within ``within`` px of
    the retimed motion and hold frames exactly still; between two frames, within 0.5 px of their
    midpoint (linear timing, not an ease) plus the distance the motion covers there in
    ``clock`` s (a player that rounds the seek to its clock's resolution); rotation within
    0.05° at every frame."""
    both = np.asarray(xy, dtype=float)
    assert len(both) == 2 * len(case.xy) - 1, f"{case.name}: {len(both)} samples"
    xy, mid = both[::2], both[1::2]
    err = np.linalg.norm(xy - case.xy, axis=1)
    assert err.max() <= within, f"{case.name}: frame {err.argmax()} is {err.max():.4f} px off"
    mid_err = np.linalg.norm(mid - (case.xy[1:] + case.xy[:-1]) / 2, axis=1)
    speed = np.linalg.norm(np.diff(case.xy, axis=0), axis=1) * case.fps  # px/s, frame to frame
    # 2 × speed: the segment between two frames' poses is run in less than 1/F (see smil_timing)
    late = mid_err - 0.5 - 2 * speed * clock
    k = late.argmax()
    assert late[k] <= 0, f"{case.name}: between frames {k} and {k + 1}: {mid_err[k]:.3f} px off"
    holds = case.holds()
    if case.name == "sketch":
        assert len(holds) >= 5, "the sketch must hold for several frames"
    moved = np.linalg.norm(xy[holds] - xy[holds - 1], axis=1)
    assert np.all(moved == 0), f"{case.name}: a hold frame moves by {moved.max():g} px"
    if case.angle is not None:
        assert angle_deg is not None, "a rigid body's export must turn the sprite"
        diff = (np.asarray(angle_deg)[::2] - np.degrees(case.angle) + 180) % 360 - 180
        assert np.abs(diff).max() <= 0.05
        assert np.ptp(np.degrees(case.angle)) > 30, "the tumble must turn"


def degrees_of(a: float, b: float) -> float:
    return math.degrees(math.atan2(b, a))
