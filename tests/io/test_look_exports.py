"""Issue 20: the exports carry the cartoon look — a simulated bounce (``holdframe simulate
bounce``) exported with ``--squash 1 --orient`` and a two-colour picture (``--sprite``), played
in the real players: lottie-web (its SVG renderer's matrices) and rlottie (pixels), the SVG and
the CSS in Chromium (their matrices), the GIF and the MP4 decoded (pixels). At every frame the
sprite's map — its angle and its squash — is within 1° and 1 % of the editor's pose
(`scene.pipeline`, the function the canvas draws with).

The picture is a square, its left half green and its right half blue: its pixels' second
moments give the squash (P P ᵀ, P the map without its turn, since a square's own moments are
round) and the two halves' centroids the direction of its +x axis."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest
from PIL import Image

from holdframe.cli import main
from holdframe.core.deform import decompose, rotation
from holdframe.scene.file import read_scene
from holdframe.scene.pipeline import evaluate
from tests.io.conftest import PLAYERS

FPS = 24.0
SIDE = 40  # the picture's px
GREEN, BLUE = (0, 180, 0), (0, 0, 220)
OPTIONS = ["--squash", "1", "--orient", "--fps", f"{FPS:g}"]
LOTTIE_JS = PLAYERS / "node_modules" / "lottie-web" / "build" / "player" / "lottie_svg.min.js"
#: Within 1° and 1 %, as the issue asks.
DEGREES, SHARE = 1.0, 0.01


@pytest.fixture(scope="module")
def ball(tmp_path_factory):
    """The bounce, its picture, its reference poses (every frame's map, from the pipeline) and
    ``export(suffix, picture=True)``."""
    folder = tmp_path_factory.mktemp("look")
    source = folder / "ball.json"
    assert main(["simulate", "bounce", "--duration", "3", "-o", str(source)]) == 0
    picture = folder / "two.png"
    rgba = np.zeros((SIDE, SIDE, 4), np.uint8)
    rgba[:, : SIDE // 2] = (*GREEN, 255)
    rgba[:, SIDE // 2 :] = (*BLUE, 255)
    Image.fromarray(rgba, "RGBA").save(picture)
    made: dict = {}

    def export(suffix: str, with_picture: bool = True):
        key = (suffix, with_picture)
        if key not in made:
            out = folder / f"ball-{len(made)}{suffix}"
            extra = ["--sprite", str(picture)] if with_picture else []
            assert main(["retime", str(source), "-o", str(out), *OPTIONS, *extra]) == 0
            made[key] = out
        return made[key]

    reference = export(".json")
    track = read_scene(reference).scene.tracks[0]
    data = json.loads(reference.read_text())
    t = np.asarray(data["retimed"]["t"])
    shown = evaluate(track)
    pose = shown.deform(t)
    xy = shown.result.at(t)[:, :2]
    size = track.look.size
    return {
        "export": export,
        "t": t,
        "xy": xy,
        "matrix": pose.matrix(),
        "axis": pose.axis,
        "size": size,
        "pose": pose,
    }


def assert_maps_like(ball, drawn: np.ndarray, what: str) -> None:
    """Every frame's drawn map (F × 2 × 2) against the editor's: angle within 1°, sx within 1 %
    and the squash axis within 1° where the sprite is squashed (5 % or more)."""
    want = ball["matrix"]
    assert len(drawn) == len(want), f"{what}: {len(drawn)} frames"
    got = decompose(drawn, ball["axis"])
    ref = decompose(want, ball["axis"])
    turn = np.degrees(np.abs((got.angle - ref.angle + np.pi) % (2 * np.pi) - np.pi))
    assert turn.max() <= DEGREES, f"{what}: frame {turn.argmax()} turned {turn.max():.3f}° off"
    share = np.abs(got.sx / ref.sx - 1)
    assert share.max() <= SHARE, f"{what}: frame {share.argmax()} squashed {share.max():.2%} off"
    squashed = ref.sx > 1.05
    axis = np.degrees(np.abs((got.axis - ref.axis + np.pi / 2) % np.pi - np.pi / 2))[squashed]
    assert axis.max() <= DEGREES, f"{what}: a squash axis {axis.max():.3f}° off"
    # and the squash really is there, and turns: not a still picture that happens to match
    assert ref.sx.max() > 1.3 and np.ptp(np.unwrap(ref.angle)) > np.pi


def picture_map(rgb: np.ndarray, side: float) -> tuple[np.ndarray, np.ndarray]:
    """The centre (px) and the map (2 × 2) of the two-colour square drawn ``side`` px wide in
    an RGB image on white: coverage from the red channel, each half's from green and blue."""
    px = rgb.astype(np.float64)
    r, g, b = px[..., 0], px[..., 1], px[..., 2]
    alpha = np.clip(1 - r / 255, 0, 1)
    green = np.clip((g - r) / GREEN[1], 0, 1) * (alpha > 0.02)
    blue = np.clip((b - r) / BLUE[2], 0, 1) * (alpha > 0.02)
    ys, xs = np.mgrid[0 : rgb.shape[0], 0 : rgb.shape[1]] + 0.5
    both = green + blue
    assert both.sum() > 100, "no sprite drawn"

    def centroid(w):
        return np.array([(w * xs).sum(), (w * ys).sum()]) / w.sum()

    c = centroid(both)
    dx, dy = xs - c[0], ys - c[1]
    cov = np.array([[(both * dx * dx).sum(), (both * dx * dy).sum()],
                    [(both * dx * dy).sum(), (both * dy * dy).sum()]]) / both.sum()  # fmt: skip
    vals, vecs = np.linalg.eigh(cov * 12 / side**2)  # a square's own moments: side² / 12
    p = vecs @ np.diag(np.sqrt(vals)) @ vecs.T
    across = centroid(blue) - centroid(green)  # M · (side / 2, 0)
    unit = np.linalg.solve(p, across)
    angle = np.arctan2(unit[1], unit[0])
    return c, p @ rotation([angle])[0]


def _need(path):
    if not path.exists():
        missing = f"{path.name} is missing: run `npm ci` in tests/players (.ci/run does)"
        if os.environ.get("CI"):
            pytest.fail(missing)
        pytest.skip(missing)


# -- Lottie -----------------------------------------------------------------------------------


def test_squash_and_orient_lottie_keys_a_pose_layer_and_embeds_the_picture(ball):
    data = json.loads(ball["export"](".lottie.json").read_text())
    (asset,) = data["assets"]
    assert asset["p"].startswith("data:image/png;base64,") and asset["e"] == 1
    pose = next(layer for layer in data["layers"] if layer["nm"].endswith(" pose"))
    sprite = next(layer for layer in data["layers"] if layer.get("refId") == asset["id"])
    assert sprite["parent"] == pose["ind"] and pose["ty"] == 3 and sprite["ty"] == 2
    for layer in data["layers"]:
        assert next(iter(layer)) == "ddd" and layer["ddd"] == 0
    keys = [pose["ks"][k]["k"] for k in ("p", "r", "s")] + [sprite["ks"]["r"]["k"]]
    assert all(len(k) == len(ball["t"]) for k in keys)
    # a hold key exactly where the whole pose repeats the next frame's
    table = np.column_stack([[np.ravel(key["s"]) for key in k] for k in keys])
    repeats = np.all(table[1:] == table[:-1], axis=1)
    assert [keys[0][i].get("h") == 1 for i in range(len(repeats))] == repeats.tolist()


def test_squash_and_orient_play_in_lottie_web(page, ball):
    _need(LOTTIE_JS)
    path = ball["export"](".lottie.json")
    data = json.loads(path.read_text())
    sprite = next(layer for layer in data["layers"] if layer.get("refId"))
    page.set_content(f'<div id="c" style="width:{data["w"]}px;height:{data["h"]}px"></div>')
    page.add_script_tag(path=str(LOTTIE_JS))
    page.evaluate(
        """(data) => { window.anim = lottie.loadAnimation({container: document.getElementById('c'),
             renderer: 'svg', loop: false, autoplay: false, animationData: data}); }""",
        data,
    )
    got = page.evaluate(
        """([n, name]) => { const out = [];
             for (let k = 0; k < n; k++) { anim.goToAndStop(k, true);
               const el = anim.renderer.elements.find(e => e && e.data.nm === name);
               const m = el.layerElement.getCTM(); out.push([m.a, m.b, m.c, m.d, m.e, m.f]); }
             return out; }""",
        [len(ball["t"]), sprite["nm"]],
    )
    m = np.asarray(got)
    k = sprite["ks"]["s"]["k"][0] / 100  # the picture's own scale to its size on the sheet
    drawn = np.stack([np.c_[m[:, 0], m[:, 1]], np.c_[m[:, 2], m[:, 3]]], axis=2) / k
    assert_maps_like(ball, drawn, "lottie-web")


def test_squash_and_orient_draw_alike_in_rlottie(ball):
    rlottie = pytest.importorskip("rlottie_python")
    text = ball["export"](".lottie.json").read_text()
    anim = rlottie.LottieAnimation.from_data(text)
    data = json.loads(text)
    sheet = next(layer for layer in data["layers"] if layer["nm"] == "sheet")
    offset = np.asarray(sheet["ks"]["p"]["k"][:2], float)
    drawn, centres = [], []
    for k in range(len(ball["t"])):
        frame = np.asarray(anim.render_pillow_frame(frame_num=k).convert("RGBA"), float)
        a = frame[..., 3:4] / 255
        rgb = frame[..., :3] * a + 255 * (1 - a) if frame[..., :3].max() > 0 else frame[..., :3]
        c, m = picture_map(rgb, ball["size"])
        drawn.append(m)
        centres.append(c - offset)
    assert_maps_like(ball, np.asarray(drawn), "rlottie")
    np.testing.assert_allclose(centres, ball["xy"], atol=0.5)


# -- SVG and CSS in Chromium ------------------------------------------------------------------


def test_squash_and_orient_svg_plays_in_chromium(page, ball):
    svg = ball["export"](".svg").read_text().split("?>", 1)[1]
    assert "<image " in svg and "data:image/png;base64," in svg
    page.set_content(svg)
    got = page.evaluate(
        """(times) => { const svg = document.querySelector('svg'); svg.pauseAnimations();
             const body = document.getElementById('sprite-body');
             return times.map((t) => { svg.setCurrentTime(t);
               const m = svg.getScreenCTM().inverse().multiply(body.getScreenCTM());
               return [m.a, m.b, m.c, m.d, m.e, m.f]; }); }""",
        (ball["t"] - ball["t"][0]).tolist(),
    )
    m = np.asarray(got)
    drawn = np.stack([np.c_[m[:, 0], m[:, 1]], np.c_[m[:, 2], m[:, 3]]], axis=2)
    assert_maps_like(ball, drawn, "SVG in Chromium")
    np.testing.assert_allclose(m[:, 4:], ball["xy"], atol=0.05)


def test_squash_and_orient_css_plays_in_chromium(page, ball):
    """The CSS transform on an element the user supplies (here a 10 px square with its
    transform origin at its own origin, as the README says)."""
    css = ball["export"](".css").read_text()
    page.set_content(
        f"<html><head><style>{css}</style></head><body>"
        '<div id="s" class="holdframe-sprite" style="position:absolute;left:0;top:0;'
        'width:10px;height:10px;transform-origin:0 0"></div></body></html>'
    )
    page.evaluate("() => { window.a = document.getAnimations()[0]; window.a.pause(); }")
    got = page.evaluate(
        """(times) => times.map((t) => { window.a.currentTime = t;
             const tf = getComputedStyle(document.getElementById('s')).transform;
             return tf.slice(tf.indexOf('(') + 1, -1).split(',').map(Number); })""",
        ((ball["t"] - ball["t"][0]) * 1000).tolist(),
    )
    m = np.asarray(got)
    drawn = np.stack([np.c_[m[:, 0], m[:, 1]], np.c_[m[:, 2], m[:, 3]]], axis=2)
    assert_maps_like(ball, drawn, "CSS in Chromium")
    np.testing.assert_allclose(m[:, 4:], ball["xy"], atol=0.01)


# -- GIF and MP4 decoded ----------------------------------------------------------------------


def _panel(ball, frames: list[np.ndarray], what: str, within: float) -> None:
    """The retimed (right) panel's picture in every frame against the editor's pose."""
    from holdframe import io
    from holdframe.io.formats import preview_layout

    assert len(frames) == len(ball["t"])
    layout = preview_layout(io.SceneExport((_export(ball),), FPS))
    half = layout["width"]
    drawn, centres = [], []
    for frame in frames:
        c, m = picture_map(frame[:, half:], ball["size"])
        drawn.append(m)
        centres.append(c + np.array([layout["x0"], layout["y0"]]))
    assert_maps_like(ball, np.asarray(drawn), what)
    np.testing.assert_allclose(centres, ball["xy"], atol=within)


def _export(ball):
    from holdframe.scene.pipeline import track_export

    track = read_scene(ball["export"](".json")).scene.tracks[0]
    return track_export(track, evaluate(track).result, FPS)


def test_squash_and_orient_gif_decodes_deformed(ball):
    with Image.open(ball["export"](".gif")) as gif:
        frames = []
        for k in range(gif.n_frames):
            gif.seek(k)
            frames.append(np.asarray(gif.convert("RGB")))
    _panel(ball, frames, "GIF", within=0.3)


def test_squash_and_orient_mp4_decodes_deformed(ball):
    import imageio_ffmpeg

    reader = imageio_ffmpeg.read_frames(str(ball["export"](".mp4")))
    meta = next(reader)
    assert meta["fps"] == FPS
    w, h = meta["size"]
    frames = [np.frombuffer(b, np.uint8).reshape(h, w, 3) for b in reader]
    _panel(ball, frames, "MP4", within=0.5)


def test_squash_and_orient_the_built_in_disc_is_squashed_too(ball):
    """Without a picture the GIF's disc is an ellipse of the pose's squash (its area kept)."""
    with Image.open(ball["export"](".gif", with_picture=False)) as gif:
        k = int(np.argmax(ball["pose"].sx))
        gif.seek(k)
        frame = np.asarray(gif.convert("RGB")).astype(float)
    from holdframe import io
    from holdframe.io.formats import preview_layout

    half = preview_layout(io.SceneExport((_export(ball),), FPS))["width"]
    right = frame[:, half:]
    from scipy.ndimage import binary_closing

    # the orange disc (little blue), its white stripe along its +x axis closed over
    disc = binary_closing(right[..., 2] < 128, structure=np.ones((9, 9)))
    ys, xs = np.nonzero(disc)
    cov = np.cov(np.c_[xs, ys].T)
    stretch = np.sqrt(np.linalg.eigvalsh(cov))
    want = ball["pose"].sx[k]
    assert want > 1.3
    assert stretch[1] / stretch[0] == pytest.approx(want**2, rel=0.1)
    # its long axis is the pose's squash axis
    long = np.linalg.eigh(cov)[1][:, 1]
    axis = ball["pose"].axis[k]
    assert abs(abs(np.cos(axis) * long[0] + np.sin(axis) * long[1]) - 1) < 1e-2
