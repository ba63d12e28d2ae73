"""Every export of a scene of three tracks carries every track, each at its own timing on the
scene timeline (its offset included), played in its real player: Lottie in lottie-web, SVG, CSS
and Web Animations in Chromium, GIF and MP4 decoded, CSV read back, within 0.5 px."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from holdframe.cli import main
from holdframe.core.timed_path import load_timed_path
from holdframe.core.timing import TimingEdits
from holdframe.io.formats import SPRITE_SIZE
from holdframe.motion import Motion
from holdframe.resources import asset
from holdframe.scene.file import read_scene, scene_json
from holdframe.scene.model import Scene, Track
from tests.io.conftest import PLAYERS

FPS = 24.0
OFFSETS = {"ball": 0.0, "keys": 0.5, "body": 0.25}
#: Each track's sprite colour: its own (ball, body), else the track palette's lowest that no
#: track has, as the editor gives it (keys: the palette's first)
COLOURS = {"ball": "#c2185b", "keys": "#16a085", "body": "#8e44ad"}
LOTTIE_JS = PLAYERS / "node_modules" / "lottie-web" / "build" / "player" / "lottie_svg.min.js"


def _rgb(colour: str) -> tuple[float, float, float]:
    return tuple(int(colour[i : i + 2], 16) / 255 for i in (1, 3, 5))


@pytest.fixture(scope="module")
def scene_files(tmp_path_factory):
    """The scene (a stroke with an inserted hold, keyframes 0.5 s later, a tumbling body 0.25 s
    later), its retimed scene at 24 fps (the reference) and a function exporting it."""
    d = tmp_path_factory.mktemp("scene")
    stroke = load_timed_path(asset("examples/stroke.json")).original
    keys = Motion.from_keys(np.array([[120.0, 560.0], [420.0, 470.0], [820.0, 580.0]]), 0.6)
    body_file = d / "tumble.json"
    assert main(["simulate", "tumble", "--no-retime", "-o", str(body_file)]) == 0
    body = read_scene(body_file).scene.tracks[0].motion
    tracks = (
        Track(
            name="ball",
            motion=Motion(stroke),
            timing=TimingEdits(inserted=((1.3, 5),)),
            colour=COLOURS["ball"],
        ),
        Track(name="keys", motion=keys, offset=OFFSETS["keys"]),  # (the palette's second)
        Track(name="body", motion=body, offset=OFFSETS["body"], colour=COLOURS["body"]),
    )
    source = d / "scene.json"
    source.write_text(json.dumps(scene_json(Scene(tracks))))
    reference = d / "reference.json"
    assert main(["retime", str(source), "-o", str(reference), "--fps", f"{FPS:g}"]) == 0

    def export(suffix: str) -> str:
        out = d / f"scene{suffix}"
        if not out.exists():
            assert main(["retime", str(source), "-o", str(out), "--fps", f"{FPS:g}"]) == 0
        return out

    return json.loads(reference.read_text()), export


def expected(reference: dict) -> tuple[np.ndarray, dict[str, tuple[np.ndarray, np.ndarray]]]:
    """Scene frame times from 0 and, per track, its pose (F × 2) and angle (radians or None)
    at each: its retimed motion at the frame time less its offset, held outside it."""
    tracks = reference["tracks"]
    start = min(t["offset"] + t["retimed"]["t"][0] for t in tracks)
    end = max(t["offset"] + t["retimed"]["t"][-1] for t in tracks)
    count = int(np.ceil((end - start) * FPS - 1e-9 * FPS)) + 1
    grid = start + np.arange(count) / FPS
    out = {}
    for t in tracks:
        times = np.asarray(t["retimed"]["t"])
        pts = np.asarray(t["retimed"]["points"])
        local = np.clip(grid - t["offset"], times[0], times[-1])
        xy = np.c_[np.interp(local, times, pts[:, 0]), np.interp(local, times, pts[:, 1])]
        angle = None
        if t.get("units", {}).get("pose") == "rigid-2d":
            rigid = t["rigid_body"]
            source = np.interp(local, times, np.asarray(t["retimed"]["source_t"]))
            angle = np.interp(source, np.asarray(t["original"]["t"]), np.asarray(rigid["angle"]))
        out[t["name"]] = (xy, angle)
    return grid - grid[0], out


def assert_tracks(got: dict[str, np.ndarray], want: dict, within: float = 0.5, angles=None):
    for name, (xy, angle) in want.items():
        err = np.linalg.norm(got[name] - xy, axis=1)
        assert err.max() <= within, f"{name}: frame {err.argmax()} is {err.max():.3f} px off"
        if angle is not None and angles is not None:
            diff = (angles[name] - np.degrees(angle) + 180) % 360 - 180
            assert np.abs(diff).max() <= 0.05, f"{name}: turned {np.abs(diff).max():.3f}° off"


@pytest.mark.browser
def test_track_lottie_has_a_layer_per_track_each_at_its_timing(page, scene_files):
    reference, export = scene_files
    data = json.loads(export(".lottie.json").read_text())
    times, want = expected(reference)
    names = [layer["nm"] for layer in data["layers"] if layer["ty"] == 4]
    assert names == ["body", "keys", "ball"]  # the top of the stack first, as Lottie draws
    assert data["op"] == len(times)
    if not LOTTIE_JS.exists():
        pytest.skip("lottie-web is missing: run `npm ci` in tests/players")
    page.set_content(f'<div id="c" style="width:{data["w"]}px;height:{data["h"]}px"></div>')
    page.add_script_tag(path=str(LOTTIE_JS))
    page.evaluate(
        """(data) => { window.anim = lottie.loadAnimation({container: document.getElementById('c'),
             renderer: 'svg', loop: false, autoplay: false, animationData: data}); }""",
        data,
    )
    got = page.evaluate(
        """(n) => { const out = {};
             for (let k = 0; k < n; k++) { anim.goToAndStop(k, true);
               for (const el of anim.renderer.elements) { if (!el || el.data.ty !== 4) continue;
                 const p = el.finalTransform.mProp.p.v, r = el.finalTransform.mProp.r.v;
                 (out[el.data.nm] = out[el.data.nm] || []).push([p[0], p[1], r * 180 / Math.PI]);
               } }
             return out; }""",
        len(times),
    )
    got = {k: np.asarray(v) for k, v in got.items()}
    assert_tracks({k: v[:, :2] for k, v in got.items()}, want, angles={"body": got["body"][:, 2]})


@pytest.mark.browser
def test_track_svg_has_an_element_per_track_each_at_its_timing(page, scene_files):
    reference, export = scene_files
    svg = export(".svg").read_text().split("?>", 1)[1]
    times, want = expected(reference)
    page.set_content(svg)
    got = page.evaluate(
        """(times) => { const svg = document.querySelector('svg'); svg.pauseAnimations();
             const out = {};
             for (const g of document.querySelectorAll('g[data-track]')) {
               const body = document.getElementById(g.id + '-body');
               out[g.dataset.track] = times.map((t) => { svg.setCurrentTime(t);
                 const m = svg.getScreenCTM().inverse().multiply(body.getScreenCTM());
                 return [m.e, m.f, Math.atan2(m.b, m.a) * 180 / Math.PI]; }); }
             return out; }""",
        times.tolist(),
    )
    got = {k: np.asarray(v) for k, v in got.items()}
    assert set(got) == set(want)
    assert_tracks({k: v[:, :2] for k, v in got.items()}, want, angles={"body": got["body"][:, 2]})


def test_track_exports_draw_each_track_in_its_colour(page, scene_files):
    """Each track in its own colour, or the palette's the editor gives it: in the SVG as Chromium
    draws it and in the Lottie layers' fills (the timed-path JSON keeps the file's own)."""
    reference, export = scene_files
    own = {t["name"]: t.get("colour") for t in reference["tracks"]}
    assert own == {**COLOURS, "keys": None}
    page.set_content(export(".svg").read_text().split("?>", 1)[1])
    fills = page.evaluate(
        """() => Object.fromEntries([...document.querySelectorAll('g[data-track]')].map((g) =>
             [g.dataset.track,
               getComputedStyle(document.querySelector('#' + g.id + '-body circle')).fill]))"""
    )
    rgb = {
        n: "rgb({}, {}, {})".format(*(int(c[i : i + 2], 16) for i in (1, 3, 5)))
        for n, c in COLOURS.items()
    }
    assert fills == rgb
    lottie = json.loads(export(".lottie.json").read_text())
    sprites = {layer["nm"]: layer for layer in lottie["layers"] if layer["nm"] in COLOURS}

    def fill(node):
        if isinstance(node, dict):
            if node.get("ty") == "fl":
                return node["c"]["k"][:3]
            node = list(node.values())
        for child in node if isinstance(node, list) else []:
            found = fill(child)
            if found is not None:
                return found
        return None

    for name, colour in COLOURS.items():
        assert fill(sprites[name]) == pytest.approx(_rgb(colour), abs=1e-6), name


def _elements_page(page, names: list[str], head: str = "") -> None:
    divs = "".join(
        f'<div id="{n}" class="holdframe-sprite-{n}" style="position:absolute;left:0;top:0;'
        'width:10px;height:10px;transform-origin:0 0"></div>'
        for n in names
    )
    page.set_content(f"<html><head>{head}</head><body>{divs}</body></html>")


READ_TRANSFORMS = """(args) => { const [names, times] = args; const out = {};
  for (const n of names) { const el = document.getElementById(n);
    const a = el.getAnimations()[0]; a.pause();
    out[n] = times.map((t) => { a.currentTime = t * 1000;
      const tf = getComputedStyle(el).transform;
      const v = tf === 'none' ? [1, 0, 0, 1, 0, 0]
        : tf.slice(tf.indexOf('(') + 1, -1).split(',').map(Number);
      return [v[4], v[5], Math.atan2(v[1], v[0]) * 180 / Math.PI]; }); }
  return out; }"""


@pytest.mark.browser
def test_track_css_has_an_animation_per_track_each_at_its_timing(page, scene_files):
    reference, export = scene_files
    css = export(".css").read_text()
    times, want = expected(reference)
    names = list(want)
    _elements_page(page, names, f"<style>{css}</style>")
    got = page.evaluate(READ_TRANSFORMS, [names, times.tolist()])
    got = {k: np.asarray(v) for k, v in got.items()}
    assert_tracks({k: v[:, :2] for k, v in got.items()}, want, angles={"body": got["body"][:, 2]})


@pytest.mark.browser
def test_track_web_animations_module_plays_every_track(page, scene_files):
    reference, export = scene_files
    js = export(".js").read_text()
    times, want = expected(reference)
    names = list(want)
    _elements_page(page, names)
    page.add_script_tag(content=js + "\nwindow.hf = {animateHoldframe};\n", type="module")
    page.wait_for_function("() => window.hf !== undefined")
    page.evaluate(
        "(names) => { const els = {}; for (const n of names) els[n] = document.getElementById(n);"
        " window.hf.animateHoldframe(els); }",
        names,
    )
    got = page.evaluate(READ_TRANSFORMS, [names, times.tolist()])
    got = {k: np.asarray(v) for k, v in got.items()}
    assert_tracks({k: v[:, :2] for k, v in got.items()}, want, angles={"body": got["body"][:, 2]})
    data = json.loads(export(".waapi.json").read_text())
    assert [t["name"] for t in data["tracks"]] == ["ball", "keys", "body"]


def test_track_csv_has_a_track_column_at_scene_time(scene_files):
    reference, export = scene_files
    times, want = expected(reference)
    with export(".csv").open(newline="") as fh:
        rows = list(csv.reader(fh))
    assert rows[0][:5] == ["track", "frame", "t_s", "x_px", "y_px"]
    for name, (xy, _angle) in want.items():
        body = np.asarray([row[1:5] for row in rows[1:] if row[0] == name], dtype=float)
        np.testing.assert_allclose(body[:, 1] - body[0, 1], times, atol=1e-9)
        np.testing.assert_allclose(body[:, 2:4], xy, atol=1e-6)


def _centre(
    frame: np.ndarray, colour, tolerance: float, near: np.ndarray | None, core: float = 0.02
) -> tuple:
    """Centroid (px, pixel centres at +½) and weight of the right panel's pixels of one track's
    colour (how much of it a pixel holds, along the line from white to it), within two sprite
    sizes of ``near`` (panel px) when given: other tracks' faint edges stay out."""
    rgb = np.asarray([round(c * 255) for c in colour], float)
    panel = frame[:, frame.shape[1] // 2 :].astype(float)
    direction = rgb - 255.0
    share = ((panel - 255.0) @ direction) / (direction @ direction)
    off_line = np.linalg.norm(panel - 255.0 - share[..., None] * direction, axis=-1)
    share = np.where((off_line < tolerance) & (share > core), np.clip(share, 0, 1), 0.0)
    if near is not None:
        reach = SPRITE_SIZE  # the disc and its edge (radius ½ of it); others are farther
        ys, xs = np.mgrid[0 : share.shape[0], 0 : share.shape[1]]
        share = np.where((np.abs(xs - near[0]) < reach) & (np.abs(ys - near[1]) < reach), share, 0)
    ys, xs = np.nonzero(share)
    w = share[ys, xs]
    return np.asarray([(xs + 0.5) @ w / w.sum(), (ys + 0.5) @ w / w.sum()]), w.sum()


@pytest.mark.parametrize("suffix", [".gif", ".mp4"])
def test_track_previews_draw_every_track_at_its_timing(scene_files, suffix):
    import imageio_ffmpeg

    reference, export = scene_files
    times, want = expected(reference)
    reader = imageio_ffmpeg.read_frames(str(export(suffix)))
    meta = next(reader)
    frames = [
        np.frombuffer(b, np.uint8).reshape(meta["size"][1], meta["size"][0], 3) for b in reader
    ]
    assert len(frames) == len(times)
    tolerance = 12.0 if suffix == ".gif" else 40.0
    area = np.pi * (SPRITE_SIZE / 2) ** 2
    for name, (xy, _angle) in want.items():
        measured = []  # (frame, centre) where the track's sprite stands clear of the others
        for k, frame in enumerate(frames):
            others = [v[0][k] for n, v in want.items() if n != name]
            if any(np.linalg.norm(xy[k] - o) < 2 * SPRITE_SIZE + 4 for o in others):
                continue  # overlapping sprites: not measured on this frame
            if measured:  # where the motion says it is, from the first frame measured
                near = measured[0][1] + xy[k] - xy[measured[0][0]]
            else:  # the disc's own core first (other tracks' faint edges are far from it)
                near = _centre(frame, _rgb(COLOURS[name]), tolerance, None, core=0.6)[0]
            centre, weight = _centre(frame, _rgb(COLOURS[name]), tolerance, near)
            assert weight > 0.5 * area * (0.8 if name == "body" else 1.0), (name, k, weight)
            measured.append((k, centre))
        assert len(measured) > len(frames) / 3, f"{name}: too few frames clear of the others"
        k0, c0 = measured[0]
        got = np.asarray([c for _, c in measured]) - c0
        ref = np.asarray([xy[k] for k, _ in measured]) - xy[k0]
        err = np.linalg.norm(got - ref, axis=1)
        assert err.max() <= 0.5, f"{name}: frame {measured[err.argmax()][0]} {err.max():.3f} px"


@pytest.mark.browser
def test_track_names_of_any_script_keep_their_letters_in_ids_and_classes(page, tmp_path):
    """ "猫" and "犬" became sprite-track and sprite-track-2, "Kätzchen" sprite-k-tzchen, and
    the CSS comments wrote spaces as \\u0020; the ids and classes work in Chromium."""
    stroke = load_timed_path(asset("examples/stroke.json")).original
    names = ["猫", "Kätzchen ➜ é"]
    scene = Scene(
        tuple(Track(name=n, motion=Motion(stroke), offset=i * 0.2) for i, n in enumerate(names))
    )
    source = tmp_path / "cats.json"
    source.write_text(json.dumps(scene_json(scene)))
    svg, css = tmp_path / "cats.svg", tmp_path / "cats.css"
    for out in (svg, css):
        assert main(["retime", str(source), "-o", str(out)]) == 0
    text = css.read_text()
    assert "/* track: Kätzchen ➜ é */" in text
    assert ".holdframe-sprite-猫 {" in text and ".holdframe-sprite-kätzchen-é {" in text
    page.set_content(f"<html><body>{svg.read_text().split('?>', 1)[1]}</body></html>")
    found = page.evaluate(
        """() => [document.getElementById('sprite-猫') !== null,
                  document.getElementById('sprite-kätzchen-é').dataset.track]"""
    )
    assert found == [True, "Kätzchen ➜ é"]
    _elements_page(page, [], f"<style>{text}</style>")
    page.evaluate(
        """() => { for (const c of ['holdframe-sprite-猫', 'holdframe-sprite-kätzchen-é']) {
                     const d = document.createElement('div'); d.className = c;
                     document.body.appendChild(d); } }"""
    )
    playing = page.evaluate(
        "() => [...document.querySelectorAll('div')].map((d) => d.getAnimations().length)"
    )
    assert playing == [1, 1]


def test_track_ids_never_take_the_form_another_tracks_name_gives(tmp_path):
    """Tracks "Ball", "ball", "ball-2" and "ball 2": "ball" took ``sprite-ball-2``, the id
    "ball-2"'s name gives, so a style written for one layer moved another. The first of names
    alike keeps the form; the others are numbered past every track's own form."""
    import re

    stroke = load_timed_path(asset("examples/stroke.json")).original
    names = ["Ball", "ball", "ball-2", "ball 2", "***"]
    scene = Scene(tuple(Track(name=n, motion=Motion(stroke)) for n in names))
    source = tmp_path / "balls.json"
    source.write_text(json.dumps(scene_json(scene)))
    svg, css = tmp_path / "balls.svg", tmp_path / "balls.css"
    for out in (svg, css):
        assert main(["retime", str(source), "-o", str(out)]) == 0
    ids = dict(re.findall(r'id="sprite-([^"]+)" data-track="([^"]+)"', svg.read_text()))
    assert ids["ball"] == "Ball" and ids["ball-2"] == "ball-2" and ids["track"] == "***"
    assert ids["ball-2-2"] == "ball 2"  # (the second name whose form is "ball-2")
    (own,) = [i for i, n in ids.items() if n == "ball"]
    assert own not in ("ball", "ball-2", "ball-2-2", "track") and own.startswith("ball-")
    rules = re.findall(r"\.holdframe-sprite-([^ ]+) \{", css.read_text())
    assert sorted(rules) == sorted(ids)


def test_track_table_of_a_retimed_and_a_moved_track_leaves_the_source_time_empty(tmp_path):
    """A track of a method that makes new poses (no source time) beside a retimed one: the
    CSV and the frame list were refused naming two equal layouts ("x_px, y_px and x_px,
    y_px"). The moved track's source time cells are empty; the frame list has none."""
    import dataclasses

    import holdframe
    from holdframe.resources import asset

    scene = holdframe.read_scene(asset("examples/stroke.json"))
    stroke = scene.tracks[0]
    moved = dataclasses.replace(stroke.copy("moved"), method="cartoon")
    mixed = dataclasses.replace(scene, tracks=(stroke, moved))
    holdframe.write_scene(tmp_path / "m.csv", mixed, fps=24)
    with (tmp_path / "m.csv").open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert {r["track"] for r in rows} == {"stroke", "moved"}
    assert all(r["source_t_s"] == "" for r in rows if r["track"] == "moved")
    assert all(float(r["source_t_s"]) >= 0 for r in rows if r["track"] == "stroke")
    holdframe.write_scene(tmp_path / "m.frames.txt", mixed, fps=24)
    lines = (tmp_path / "m.frames.txt").read_text().splitlines()
    assert "# x_px y_px" in lines and "# track: moved" in lines


def test_track_colours_of_a_file_with_some_saved_stay_apart_in_every_export(tmp_path):
    """A file with only some track colours saved drew two tracks in one colour in its SVG,
    GIF and MP4 (the palette's at their places, taken or not); they get the colours the
    editor gives them: the palette's lowest no track has."""
    import dataclasses
    import re

    import holdframe
    from holdframe.colours import TRACK_COLOURS
    from holdframe.resources import asset

    scene = holdframe.read_scene(asset("examples/stroke.json"))
    stroke = dataclasses.replace(scene.tracks[0], colour=None)
    keys = dataclasses.replace(stroke.copy("keys"), colour=TRACK_COLOURS[0])
    third = dataclasses.replace(stroke.copy("third"), colour=None)
    three = dataclasses.replace(scene, tracks=(stroke, keys, third))
    holdframe.write_scene(tmp_path / "three.svg", three, fps=24)
    fills = re.findall(r'fill="(#[0-9a-f]{6})"', (tmp_path / "three.svg").read_text())
    assert fills[:3] == [TRACK_COLOURS[1], TRACK_COLOURS[0], TRACK_COLOURS[2]]


def test_track_preview_originals_are_each_in_their_tracks_colour():
    """The preview's left panel drew every track's original in the same blue: no layer could be
    told from another. Of several tracks each original is in its track's colour, as its result;
    a lone track keeps the original's blue."""
    from holdframe.io.formats import ORIGINAL_RGB, preview_frames
    from holdframe.scene.pipeline import scene_export
    from holdframe.scene.retime import retime_scene

    stroke = load_timed_path(asset("examples/stroke.json")).original
    ball = Track(name="ball", motion=Motion(stroke), colour=COLOURS["ball"])
    moved = Motion(type(stroke)(stroke.t, stroke.points + np.array([0.0, 150.0])))
    keys = Track(name="keys", motion=moved, colour=COLOURS["keys"])

    def left_panel(scene: Scene) -> np.ndarray:
        export = scene_export(scene, retime_scene(scene, 24.0), 24.0)
        frame = next(iter(preview_frames(export)))
        return frame[:, : frame.shape[1] // 2].astype(float)

    def pixels_of(panel: np.ndarray, rgb) -> int:
        full = np.asarray([round(c * 255) for c in rgb], float)
        return int(np.count_nonzero(np.linalg.norm(panel - full, axis=-1) < 8))

    area = np.pi * (SPRITE_SIZE / 2) ** 2
    both = left_panel(Scene((ball, keys)))
    for name in ("ball", "keys"):
        assert pixels_of(both, _rgb(COLOURS[name])) > 0.5 * area, name
    assert pixels_of(both, ORIGINAL_RGB) == 0
    assert pixels_of(left_panel(Scene((ball,))), ORIGINAL_RGB) > 0.5 * area
