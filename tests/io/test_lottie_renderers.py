"""The Lottie export drawn alike by every renderer people play Lottie with: rlottie (Telegram's
renderer), ThorVG (through thorvg-python, and as dotlottie-web's WebAssembly in Chromium) and
lottie-web's canvas renderer, measured frame by frame from their pixels (tests/io/pixels.py):
the sprite where the retimed motion puts it, turned by the body's angle, its notch open, holds
exactly still — at 12, 24 and 30 fps. (lottie-web's SVG renderer, which reports its transforms,
is in test_browser_players.py.) Also the file's compatibility rules, which the community schema
does not check."""

from __future__ import annotations

import importlib
import io as _io
import json
import zipfile

import numpy as np
import pytest

from tests.io.conftest import CASES, PLAYERS, RATES, _absent
from tests.io.pixels import CROP_JS, assert_draws_sprites, disc_size, sprite, sprite_of_crop
from tests.same_bytes import assert_same_bytes

LOTTIE_CANVAS_JS = PLAYERS / "node_modules" / "lottie-web" / "build" / "player"
LOTTIE_CANVAS_JS = LOTTIE_CANVAS_JS / "lottie_canvas.min.js"
DOTLOTTIE = PLAYERS / "node_modules" / "@lottiefiles" / "dotlottie-web" / "dist"
ORIGIN = "http://players.holdframe.test"
#: Chromium's 2-D canvas (Skia) resolves an edge's coverage to about ⅛ px: lottie-web's canvas
#: renderer is measured within 0.2 px and, from the notch 5 px off the centre, 2.5°
#: (its transforms themselves are exact, as its SVG renderer's test shows).
SKIA_WITHIN, SKIA_TURNED_WITHIN = 0.2, 2.5

ALL = [(name, fps) for name in CASES for fps in RATES]


def _ids(param) -> str:
    return f"{param[0]}-{param[1]:g}fps"


def _lottie(exported, motion, name, fps, suffix=".lottie.json"):
    case = motion(name, fps)
    return case, exported(name, suffix, *case.options)


def _sheet_offset(data: dict) -> np.ndarray:
    sheet = next(layer for layer in data["layers"] if layer["nm"] == "sheet")
    return np.asarray(sheet["ks"]["p"]["k"][:2], dtype=float)


def _walk(node, path="$"):
    """Every (path, value) in a JSON tree."""
    yield path, node
    if isinstance(node, dict):
        for key, value in node.items():
            yield from _walk(value, f"{path}.{key}")
    elif isinstance(node, list):
        for i, value in enumerate(node):
            yield from _walk(value, f"{path}[{i}]")


@pytest.mark.parametrize("name", CASES)
def test_lottie_follows_the_renderers_compatibility_rules(cases, exported, name):
    data = json.loads(exported(name, ".lottie.json").read_text())
    assert data["ddd"] == 0
    for layer in data["layers"]:
        # rlottie reads a layer's keys in order: ddd must come before the transform
        assert next(iter(layer)) == "ddd" and layer["ddd"] == 0
    nulls = [path for path, value in _walk(data) if value is None]
    assert not nulls, nulls[:3]
    sprite_layer = next(layer for layer in data["layers"] if layer["ty"] == 4)  # the one track
    for prop in ("p", "r"):
        keys = sprite_layer["ks"][prop]["k"]
        if not isinstance(keys, list) or not isinstance(keys[0], dict):
            continue  # not animated
        for key in keys[:-1]:
            # a hold key, or linear easing with both handles; never spatial tangents
            assert key.get("h") == 1 or ("i" in key and "o" in key), key
            assert "to" not in key and "ti" not in key
    held = cases[name].holds()
    keys = sprite_layer["ks"]["p"]["k"]
    assert all(keys[k - 1].get("h") == 1 for k in held)
    paths = sprite_layer["shapes"][0]["it"]
    body, notch = paths[0], paths[1]
    assert (body["ty"], notch["ty"]) == ("el", "rc")
    assert {body["d"], notch["d"]} == {1, 3}, "the notch must run against the disc"


def test_dotlottie_is_a_deterministic_zip_of_a_manifest_and_the_animation(tmp_path):
    from holdframe.cli import main

    src = tmp_path / "t.json"
    assert main(["simulate", "tumble", "--no-retime", "-o", str(src)]) == 0
    a, b = tmp_path / "a.lottie", tmp_path / "b.lottie"
    assert main(["retime", str(src), "-o", str(a)]) == 0
    assert main(["retime", str(src), "-o", str(b), "--format", "dotlottie"]) == 0
    assert_same_bytes(a, b, a)
    with zipfile.ZipFile(a) as zf:
        assert zf.testzip() is None
        assert zf.namelist() == ["manifest.json", "a/holdframe.json"]
        manifest = json.loads(zf.read("manifest.json"))
        assert manifest["animations"] == [{"id": "holdframe"}]
        assert manifest["generator"].startswith("Holdframe")
        sprite = json.loads(zf.read("a/holdframe.json"))["layers"][0]
        assert sprite["ty"] == 4 and sprite["nm"]  # the track's sprite, named after it


@pytest.fixture(scope="module")
def rlottie():
    return _module("rlottie_python")


@pytest.mark.parametrize("param", ALL, ids=_ids)
def test_lottie_draws_alike_in_rlottie(rlottie, motion, exported, param):
    case, path = _lottie(exported, motion, *param)
    text = path.read_text()
    anim = rlottie.LottieAnimation.from_data(text)
    data = json.loads(text)
    assert anim.lottie_animation_get_framerate() == case.fps
    drawn = []
    for k in range(len(case.xy)):
        rgba = np.asarray(anim.render_pillow_frame(frame_num=k))
        drawn.append(sprite(rgba[..., 3], size=disc_size(data)))
    assert_draws_sprites(case, drawn, _sheet_offset(data), size=disc_size(data))


@pytest.fixture(scope="module")
def thorvg():
    tvg = _module("thorvg_python")
    engine = tvg.Engine()
    yield tvg, engine
    engine.term()


@pytest.mark.parametrize("param", ALL, ids=_ids)
def test_lottie_draws_alike_in_thorvg(thorvg, motion, exported, param):
    tvg, engine = thorvg
    case, path = _lottie(exported, motion, *param)
    text = path.read_text()
    data = json.loads(text)
    canvas = tvg.SwCanvas(engine)
    canvas.set_target(data["w"], data["h"])
    anim = tvg.LottieAnimation(engine)
    picture = anim.get_picture()
    assert picture.load_data(text.encode(), "lottie", None, True) == tvg.Result.SUCCESS
    canvas.add(picture)
    assert anim.get_total_frame()[1] == len(case.xy)
    drawn = []
    for k in range(len(case.xy)):
        anim.set_frame(k)
        canvas.update()
        canvas.draw(True)
        canvas.sync()
        drawn.append(sprite(np.asarray(canvas.get_pillow())[..., 3], size=disc_size(data)))
    canvas.destroy()
    assert_draws_sprites(case, drawn, _sheet_offset(data), size=disc_size(data))


def _need(path):
    if not path.exists():
        _absent(f"{path.name} is missing: run `npm ci` in tests/players (.ci/run does)")


def _module(name: str):
    """An installed player module; absent: skip (fail on CI, whose test extra installs it)."""
    try:
        return importlib.import_module(name)
    except ImportError as exc:
        _absent(f"{name} is not installed ({exc}); it is in the test extra")


def _serve_players(page) -> None:
    """dotlottie-web (its module and its WebAssembly) served to the page from tests/players."""

    def fulfil(route):
        name = route.request.url.removeprefix(ORIGIN + "/")
        file = DOTLOTTIE / name
        kind = "application/wasm" if name.endswith(".wasm") else "text/javascript"
        if name == "index.html":
            route.fulfill(status=200, content_type="text/html", body="<!doctype html><body>")
        elif file.is_file() and file.parent == DOTLOTTIE:
            route.fulfill(status=200, content_type=kind, body=file.read_bytes())
        else:
            route.fulfill(status=404, body="")

    page.route(ORIGIN + "/**", fulfil)
    page.goto(ORIGIN + "/index.html")


@pytest.fixture(scope="module")
def players_page(browser):
    """One page for this module's browser renderers: lottie-web's canvas player loaded, and
    dotlottie-web's module and WebAssembly served from tests/players and started once."""
    _need(LOTTIE_CANVAS_JS)
    _need(DOTLOTTIE / "dotlottie-player.wasm")
    page = browser.new_page()
    _serve_players(page)
    page.add_script_tag(path=str(LOTTIE_CANVAS_JS))
    page.evaluate(
        f"""async () => {{ const {{DotLottie}} = await import('{ORIGIN}/index.js');
          DotLottie.setWasmUrl('{ORIGIN}/dotlottie-player.wasm');
          window.DotLottie = DotLottie; }}"""
    )
    yield page
    page.close()


def _fresh_canvas(page, w: int, h: int) -> None:
    page.evaluate(
        """([w, h]) => { document.body.replaceChildren();
          const canvas = Object.assign(document.createElement('canvas'), {id: 'c', width: w,
            height: h});
          document.body.appendChild(canvas); }""",
        [w, h],
    )


@pytest.mark.browser
@pytest.mark.parametrize("param", ALL, ids=_ids)
def test_lottie_draws_alike_in_lottie_web_canvas(players_page, motion, exported, param):
    case, path = _lottie(exported, motion, *param)
    data = json.loads(path.read_text())
    _fresh_canvas(players_page, data["w"], data["h"])
    crops = players_page.evaluate(
        f"""(data) => {{
          const canvas = document.getElementById('c');
          const ctx = canvas.getContext('2d', {{willReadFrequently: true}});
          const anim = lottie.loadAnimation({{renderer: 'canvas', loop: false, autoplay: false,
            animationData: data, rendererSettings: {{context: ctx, clearCanvas: true}}}});
          const crop = {CROP_JS}, out = [];
          for (let k = 0; k < {len(case.xy)}; k++) {{
            anim.goToAndStop(k, true);
            out.push(crop(canvas));
          }}
          anim.destroy();
          return out; }}""",
        data,
    )
    size = disc_size(data)
    drawn = [sprite_of_crop(c, size=size) for c in crops]
    assert_draws_sprites(
        case, drawn, _sheet_offset(data), SKIA_WITHIN, SKIA_TURNED_WITHIN, size=size
    )


@pytest.mark.browser
@pytest.mark.parametrize(
    ("param", "suffix"),
    # every motion and rate in the container; the bare JSON (the same animation) once each
    [(p, ".lottie") for p in ALL] + [((name, 24.0), ".lottie.json") for name in CASES],
    ids=lambda v: _ids(v) if isinstance(v, tuple) else v,
)
def test_lottie_draws_alike_in_dotlottie_web(players_page, motion, exported, param, suffix):
    case, path = _lottie(exported, motion, *param, suffix=suffix)
    raw = path.read_bytes()
    if suffix == ".lottie":
        with zipfile.ZipFile(_io.BytesIO(raw)) as zf:
            manifest = json.loads(zf.read("manifest.json"))
            data = json.loads(zf.read(f"a/{manifest['animations'][0]['id']}.json"))
        assert manifest["version"] == "2"
        # the container holds exactly the Lottie export (validated against the schema)
        assert data == json.loads(_lottie(exported, motion, *param)[1].read_text())
    else:
        data = json.loads(raw)
    _fresh_canvas(players_page, data["w"], data["h"])
    crops = players_page.evaluate(
        f"""async ([bytes, w, h, n, binary]) => {{
          const canvas = document.getElementById('c');
          const src = binary ? new Uint8Array(bytes).buffer : new TextDecoder().decode(
              new Uint8Array(bytes));
          const player = new window.DotLottie({{canvas, data: src, autoplay: false, loop: false,
            useFrameInterpolation: false,
            renderConfig: {{devicePixelRatio: 1, autoResize: false, freezeOnOffscreen: false}}}});
          const loaded = await Promise.race([
            new Promise((ok) => player.addEventListener('load', () => ok(true))),
            new Promise((ok) => player.addEventListener('loadError', () => ok(false))),
            new Promise((ok) => setTimeout(() => ok(player.isLoaded), 20000))]);
          if (!loaded) return [-1];  // dotlottie-web refuses some files without an event
          const crop = {CROP_JS}, out = [player.totalFrames];
          for (let k = 0; k < n; k++) {{
            player.setFrame(k);
            out.push(crop(canvas));
          }}
          player.destroy();
          return out; }}""",
        [list(raw), data["w"], data["h"], len(case.xy), suffix == ".lottie"],
    )
    total, crops = crops[0], crops[1:]
    assert total != -1, "dotlottie-web did not load the file"
    assert total == len(case.xy)
    drawn = [sprite_of_crop(c, size=disc_size(data)) for c in crops]
    assert_draws_sprites(case, drawn, _sheet_offset(data), size=disc_size(data))
