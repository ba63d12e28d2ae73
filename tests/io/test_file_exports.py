"""CSV, frame list, GIF and MP4 previews decoded again, and BVH read by an independent reader
(bvhio): frame counts, rates and positions against the retimed motion."""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest
from PIL import Image

from holdframe.cli import main
from holdframe.resources import asset
from tests.io.conftest import FPS, RATES, expected_frame_count

CASES = ["sketch", "rigid", "keyframes"]
#: The previews at every rate on the sketch (a hold), the other motions at 24 fps.
PREVIEWS = [("sketch", fps) for fps in RATES] + [("rigid", FPS), ("keyframes", FPS)]
#: What README (Formats, mp4) says of an MP4's held frames: H.264 is lossy, so a held frame
#: of the retimed panel differs from the one before by at most this per channel (of 255) and
#: its sprite's centroid moves by at most MP4_HOLD_PX.
MP4_HOLD_LEVELS, MP4_HOLD_PX = 16, 0.1


@pytest.mark.parametrize("name", CASES)
def test_csv_has_a_row_per_frame_with_units_in_the_header(cases, exported, name):
    case = cases[name]
    with exported(name, ".csv").open(newline="") as fh:
        rows = list(csv.reader(fh))
    assert rows[0][0] == "track" and {row[0] for row in rows[1:]} == {case.source.stem}
    header, body = rows[0][1:], np.asarray([row[1:] for row in rows[1:]], dtype=float)
    expected = ["frame", "t_s", "x_px", "y_px"]
    if case.angle is not None:
        expected.append("angle_rad")
    assert header == [*expected, "source_t_s"]
    assert len(body) == len(case.t)
    np.testing.assert_array_equal(body[:, 0], np.arange(len(case.t)))
    np.testing.assert_allclose(np.diff(body[:, 1]), 1 / FPS, rtol=0, atol=1e-12)
    np.testing.assert_allclose(body[:, 2:4], case.xy, atol=1e-9)
    if case.angle is not None:
        np.testing.assert_allclose(body[:, 4], case.angle, atol=1e-9)
    holds = case.holds()
    np.testing.assert_array_equal(body[holds, 2:4], body[holds - 1, 2:4])


@pytest.mark.parametrize("name", CASES)
def test_frame_list_has_one_line_per_frame_at_the_chart_rate(cases, exported, name):
    case = cases[name]
    lines = exported(name, ".frames.txt").read_text().splitlines()
    assert lines[0].startswith("#") and "24 fps" in lines[0]
    values = np.asarray([line.split() for line in lines if not line.startswith("#")], float)
    assert len(values) == len(case.t)
    np.testing.assert_allclose(values[:, :2], case.xy, atol=1e-9)


def test_csv_at_another_rate_keeps_exact_frame_steps(cases, exported):
    t = json.loads(cases["sketch"].source.read_text())["original"]["t"]
    with exported("sketch", ".csv", "--fps", "30").open() as fh:
        body = np.asarray([row[1:] for row in list(csv.reader(fh))[1:]], dtype=float)
    assert len(body) == expected_frame_count(t[-1] - t[0], 30)
    np.testing.assert_allclose(np.diff(body[:, 1]), 1 / 30, rtol=0, atol=1e-12)
    assert body[-2, 1] < t[-1] <= body[-1, 1]


def _sprite_centres(frame: np.ndarray) -> np.ndarray:
    """Centroids (px) of the coloured sprite in the left and right halves of an RGB frame."""
    r, g, b = (frame[..., i].astype(np.int16) for i in range(3))
    coloured = (np.maximum(np.maximum(r, g), b) - np.minimum(np.minimum(r, g), b)) > 80
    half = frame.shape[1] // 2
    out = []
    for lo, hi in ((0, half), (half, frame.shape[1])):
        ys, xs = np.nonzero(coloured[:, lo:hi])
        assert xs.size > 50, "no sprite found"
        out.append([xs.mean(), ys.mean()])
    return np.asarray(out)


def _check_preview(case, frames: list[np.ndarray]) -> None:
    """Frame count, and both sprites' moves from frame 0 against the motions, in every frame."""
    assert len(frames) == len(case.t)
    centres = np.asarray([_sprite_centres(f) for f in frames])  # F × 2 panels × 2
    # frame 0: both motions start on the same pose, at the same place in their panels
    np.testing.assert_allclose(centres[0, 0], centres[0, 1], atol=0.5)
    moved = centres[:, 1] - centres[0, 1]
    np.testing.assert_allclose(moved, case.xy - case.xy[0], atol=1.0)
    # the left panel plays the original timing, so the two part somewhere
    assert np.abs(centres[:, 0] - centres[:, 1]).max() > 5


@pytest.mark.parametrize(("name", "fps"), PREVIEWS[:-1])
def test_gif_preview_decodes_with_exact_timing(motion, exported, name, fps):
    case = motion(name, fps)
    with Image.open(exported(name, ".gif", *case.options)) as gif:
        assert gif.n_frames == len(case.t)
        frames, delays = [], []
        for k in range(gif.n_frames):
            gif.seek(k)
            delays.append(gif.info["duration"])
            frames.append(np.asarray(gif.convert("RGB")))
    per_frame = 100 / fps  # centiseconds
    assert set(delays) <= {10 * math.floor(per_frame), 10 * math.ceil(per_frame)}
    # every frame ends within 5 ms (half a centisecond) of k/F s: the total is exact
    ends = np.cumsum(delays) / 1000
    np.testing.assert_allclose(ends, np.arange(1, len(delays) + 1) / fps, atol=0.005 + 1e-9)
    _check_preview(case, frames)
    # a second decoder (ffmpeg's) composes the same frames
    import imageio_ffmpeg

    reader = imageio_ffmpeg.read_frames(str(exported(name, ".gif", *case.options)))
    meta = next(reader)
    other = [
        np.frombuffer(b, np.uint8).reshape(meta["size"][1], meta["size"][0], 3) for b in reader
    ]
    assert len(other) == len(frames)
    for mine, theirs in zip(frames, other, strict=True):
        assert np.abs(mine.astype(int) - theirs.astype(int)).max() <= 2
    # GIF is lossless: the retimed panel of a held frame repeats the frame before exactly
    half = frames[0].shape[1] // 2 + 2
    for k in case.holds():
        np.testing.assert_array_equal(frames[k][:, half:], frames[k - 1][:, half:])


@pytest.mark.parametrize(("name", "fps"), PREVIEWS)
def test_mp4_preview_decodes_at_the_frame_rate(motion, exported, name, fps):
    import imageio_ffmpeg

    case = motion(name, fps)
    path = exported(name, ".mp4", *case.options)
    reader = imageio_ffmpeg.read_frames(str(path))
    meta = next(reader)
    assert meta["fps"] == fps
    w, h = meta["size"]
    frames = [np.frombuffer(b, np.uint8).reshape(h, w, 3) for b in reader]
    _check_preview(case, frames)
    # what the README says of held frames: close to, not exactly, the frame before
    half = w // 2 + 2
    for k in case.holds():
        step = np.abs(frames[k][:, half:].astype(int) - frames[k - 1][:, half:].astype(int))
        assert step.max() <= MP4_HOLD_LEVELS, f"frame {k}: {step.max()} levels"
        moved = _sprite_centres(frames[k])[1] - _sprite_centres(frames[k - 1])[1]
        assert np.hypot(*moved) <= MP4_HOLD_PX, f"frame {k}: the held sprite moves"


def test_bvh_export_reads_in_bvhio_at_exact_frames(tmp_path):
    import bvhio

    source = asset("examples/mocap/cmu_131_03_start_hop_stop.bvh")
    out, ref = tmp_path / "hop.bvh", tmp_path / "hop.json"
    assert main(["retime", str(source), "-o", str(out), "--fps", "24"]) == 0
    assert main(["retime", str(source), "-o", str(ref), "--fps", "24"]) == 0
    original = bvhio.readAsBvh(str(source))
    exported = bvhio.readAsBvh(str(out))
    duration = (original.FrameCount - 1) * original.FrameTime
    assert exported.FrameCount == expected_frame_count(duration)
    assert exported.FrameTime == pytest.approx(1 / 24, abs=1e-7)
    names = [(j.Name, j.Channels) for j, *_ in exported.Root.layout()]
    assert names == [(j.Name, j.Channels) for j, *_ in original.Root.layout()]
    # frame k shows the original capture at t'(k/24): compare the root's travel with the
    # original's, interpolated here at the warp the timed-path export records
    warp = np.asarray(json.loads(ref.read_text())["retimed"]["source_t"])
    assert len(warp) == exported.FrameCount
    times = np.arange(original.FrameCount) * original.FrameTime
    root = np.asarray([list(k.Position) for k in original.Root.Keyframes])
    expected = np.c_[[np.interp(warp, times, root[:, i]) for i in range(3)]].T
    got = np.asarray([list(k.Position) for k in exported.Root.Keyframes])
    np.testing.assert_allclose(got, expected, atol=1e-3)


def test_json_fps_frames_are_exactly_uniform(cases, tmp_path):
    out = tmp_path / "r.json"
    assert main(["retime", str(cases["sketch"].source), "-o", str(out), "--fps", "24"]) == 0
    data = json.loads(out.read_text())
    t = np.asarray(data["retimed"]["t"])
    end = data["original"]["t"][-1]
    np.testing.assert_allclose(np.diff(t), 1 / 24, rtol=0, atol=1e-12)
    assert t[-2] < end <= t[-1]
    # the last frame shows the end pose
    np.testing.assert_allclose(data["retimed"]["points"][-1], data["original"]["points"][-1])


def test_the_exports_draw_the_disc_at_the_look_s_size(tmp_path):
    """The editor draws the built-in disc at the look's size (a simulated ball's 48 px); every
    export drew it 24 px across whatever the size."""
    data = json.loads(asset("examples/stroke.json").read_text())
    data["look"] = {"size": 60}
    src = tmp_path / "big.json"
    src.write_text(json.dumps(data))
    svg, lottie, gif = (tmp_path / f"big{s}" for s in (".svg", ".lottie.json", ".gif"))
    for out in (svg, lottie, gif):
        assert main(["retime", str(src), "-o", str(out)]) == 0
    assert '<circle r="30"' in svg.read_text()
    (layer,) = [x for x in json.loads(lottie.read_text())["layers"] if x["ty"] == 4]
    body = layer["shapes"][0]["it"][0]
    assert body["ty"] == "el" and body["s"]["k"] == [60.0, 60.0]
    with Image.open(gif) as image:
        frame = np.asarray(image.convert("RGB"))
    r, g, b = (frame[..., i].astype(np.int16) for i in range(3))
    coloured = (np.maximum(np.maximum(r, g), b) - np.minimum(np.minimum(r, g), b)) > 80
    right = coloured[:, frame.shape[1] // 2 :]  # the result's disc (the notch-free preview)
    assert right.sum() == pytest.approx(math.pi * 30**2, rel=0.1)
