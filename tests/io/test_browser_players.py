"""Lottie (lottie-web), SVG SMIL, CSS @keyframes and Web Animations exports played in headless
Chromium, and the SVG in Firefox ESR too: the sprite's position (and rotation) at every frame and
between frames against the retimed motion, at 12, 24 and 30 fps."""

from __future__ import annotations

import json
import os
import subprocess

import numpy as np
import pytest

from tests.io.conftest import (
    CASES,
    PLAYERS,
    RATES,
    assert_plays_like,
    degrees_of,
    half_frames,
)

ALL = [(name, fps) for name in CASES for fps in RATES]
LOTTIE_JS = PLAYERS / "node_modules" / "lottie-web" / "build" / "player" / "lottie_svg.min.js"
VALIDATOR = (
    PLAYERS
    / "node_modules"
    / "@lottie-animation-community"
    / "lottie-specs"
    / "bin"
    / "validate.js"
)

pytestmark = pytest.mark.browser
#: The SVG's frames in both browsers: within this of the pose (px), holds exactly still.
SVG_WITHIN = 0.05
#: Firefox's SMIL clock: seeks are rounded to whole milliseconds.
FIREFOX_CLOCK = 0.0005


def _ids(param) -> str:
    return f"{param[0]}-{param[1]:g}fps"


def _case(motion, exported, param, suffix):
    case = motion(*param)
    return case, exported(param[0], suffix, *case.options)


def _need(path):
    if not path.exists():
        missing = f"{path.name} is missing: run `npm ci` in tests/players (.ci/run does)"
        if os.environ.get("CI"):
            pytest.fail(missing)
        pytest.skip(missing)


def _matrices(page, count: int, js_frame: str) -> np.ndarray:
    """Evaluate ``js_frame`` (JS taking k, returning [a, b, c, d, e, f]) for k = 0 … count − 1."""
    got = page.evaluate(
        f"(n) => {{ const f = {js_frame}; const out = []; for (let k = 0; k < n; k++) "
        "out.push(f(k)); return out; }",
        count,
    )
    return np.asarray(got, dtype=float)


@pytest.mark.parametrize("param", ALL, ids=_ids)
def test_lottie_plays_in_lottie_web(page, motion, exported, param):
    _need(LOTTIE_JS)
    case, path = _case(motion, exported, param, ".lottie.json")
    data = json.loads(path.read_text())
    assert data["fr"] == case.fps and data["op"] == len(case.t)
    # holds are hold keys: the key before each held frame says "h": 1
    sprite = next(layer for layer in data["layers"] if layer["ty"] == 4)  # the one track
    keys = sprite["ks"]["p"]["k"]
    assert [k["t"] for k in keys] == list(range(len(case.t)))
    assert all(keys[k - 1].get("h") == 1 for k in case.holds())
    page.set_content(f'<div id="c" style="width:{data["w"]}px;height:{data["h"]}px"></div>')
    page.add_script_tag(path=str(LOTTIE_JS))
    page.evaluate(
        """(data) => { window.anim = lottie.loadAnimation({container: document.getElementById('c'),
             renderer: 'svg', loop: false, autoplay: false, animationData: data}); }""",
        data,
    )
    m = _matrices(
        page,
        2 * len(case.t) - 1,
        """(k) => { anim.goToAndStop(k / 2, true);
             const el = anim.renderer.elements.find(e => e && e.data.ty === 4);
             const p = el.finalTransform.mProp.p.v, r = el.finalTransform.mProp.r.v;
             const ctm = el.layerElement.getCTM();
             return [p[0], p[1], r * 180 / Math.PI, ctm.a, ctm.b, ctm.e, ctm.f]; }""",
    )
    assert_plays_like(case, m[:, :2], m[:, 2])
    # What is drawn: the layer's on-screen matrix is the same pose moved by the sheet's offset.
    sheet = next(layer for layer in data["layers"] if layer["nm"] == "sheet")
    offset = np.asarray(sheet["ks"]["p"]["k"][:2], dtype=float)
    np.testing.assert_allclose(m[::2, 5:7], case.xy + offset, atol=0.5)
    if case.angle is not None:
        drawn = [degrees_of(a, b) for a, b in m[::2, 3:5]]
        diff = (np.asarray(drawn) - np.degrees(case.angle) + 180) % 360 - 180
        assert np.abs(diff).max() < 0.05


@pytest.mark.parametrize("name", CASES)
def test_lottie_validates_against_the_community_schema(exported, name):
    _need(VALIDATOR)
    path = exported(name, ".lottie.json")
    run = subprocess.run(
        ["node", str(VALIDATOR), str(path)], capture_output=True, text=True, timeout=60
    )
    issues = json.loads(run.stdout)
    errors = [i for i in issues if i["type"] == "error"]
    assert run.returncode == 0 and not errors, errors[:3]


#: JS: the SVG's sprite at each of ``times`` (s): [x, y, degrees] in user units.
SVG_POSES = """(times) => { const svg = document.querySelector('svg'); svg.pauseAnimations();
  const body = document.getElementById('sprite-body');
  return times.map((t) => { svg.setCurrentTime(t);
    const m = svg.getScreenCTM().inverse().multiply(body.getScreenCTM());
    return [m.e, m.f, Math.atan2(m.b, m.a) * 180 / Math.PI]; }); }"""


def _svg(motion, exported, param):
    case, path = _case(motion, exported, param, ".svg")
    return case, path.read_text().split("?>", 1)[1]


@pytest.mark.parametrize("param", ALL, ids=_ids)
def test_svg_smil_plays_in_chromium(page, motion, exported, param):
    case, svg = _svg(motion, exported, param)
    page.set_content(svg)
    m = np.asarray(page.evaluate(SVG_POSES, half_frames(case).tolist()))
    assert_plays_like(case, m[:, :2], m[:, 2], within=SVG_WITHIN)


@pytest.mark.parametrize("param", ALL, ids=_ids)
def test_svg_smil_plays_in_firefox(firefox, motion, exported, param):
    """Firefox rounds the SVG's duration and every seek to whole milliseconds: the file's
    clock is chosen so each frame still shows its pose and holds stand exactly still."""
    case, svg = _svg(motion, exported, param)
    m = np.asarray(firefox.evaluate(SVG_POSES, half_frames(case).tolist(), content=svg))
    assert_plays_like(case, m[:, :2], m[:, 2], within=SVG_WITHIN, clock=FIREFOX_CLOCK)


def _css_page(page, html_head: str) -> None:
    page.set_content(
        f"<html><head>{html_head}</head><body>"
        '<div id="s" class="holdframe-sprite" style="position:absolute;left:0;top:0;'
        'width:10px;height:10px;transform-origin:0 0"></div></body></html>'
    )


def _computed_transforms(page, case, setup: str) -> np.ndarray:
    page.evaluate(f"() => {{ {setup}; window.a.pause(); }}")
    times = json.dumps((half_frames(case) * 1000).tolist())
    return _matrices(
        page,
        2 * len(case.t) - 1,
        f"""(k) => {{ window.a.currentTime = {times}[k];
             const tf = getComputedStyle(document.getElementById('s')).transform;
             const v = tf === 'none' ? [1, 0, 0, 1, 0, 0]
                 : tf.slice(tf.indexOf('(') + 1, -1).split(',').map(Number);
             return [v[4], v[5], Math.atan2(v[1], v[0]) * 180 / Math.PI]; }}""",
    )


@pytest.mark.parametrize("param", ALL, ids=_ids)
def test_css_keyframes_play_in_chromium(page, motion, exported, param):
    case = motion(*param)
    name = param[0]
    css = exported(name, ".css", *case.options).read_text()
    _css_page(page, f"<style>{css}</style>")
    m = _computed_transforms(page, case, "window.a = document.getAnimations()[0]")
    assert_plays_like(case, m[:, :2], m[:, 2])


@pytest.mark.parametrize("param", ALL, ids=_ids)
def test_waapi_module_plays_in_chromium(page, motion, exported, param):
    case = motion(*param)
    name = param[0]
    js = exported(name, ".js", *case.options).read_text()
    _css_page(page, "")
    page.add_script_tag(content=js + "\nwindow.hf = {animateHoldframe};\n", type="module")
    page.wait_for_function("() => window.hf !== undefined")
    m = _computed_transforms(
        page, case, "window.a = window.hf.animateHoldframe(document.getElementById('s'))"
    )
    assert_plays_like(case, m[:, :2], m[:, 2])


@pytest.mark.parametrize("param", ALL, ids=_ids)
def test_waapi_keyframe_list_plays_in_chromium(page, motion, exported, param):
    case = motion(*param)
    name = param[0]
    data = json.loads(exported(name, ".waapi.json", *case.options).read_text())
    _css_page(page, "")
    page.evaluate("(d) => { window.d = d; }", data)
    m = _computed_transforms(
        page,
        case,
        "window.a = document.getElementById('s').animate(window.d.keyframes, window.d.timing)",
    )
    assert_plays_like(case, m[:, :2], m[:, 2])
