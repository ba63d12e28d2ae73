import numpy as np
import pytest

from holdframe.core.bilateral import FilterParams
from holdframe.core.errors import HoldframeError
from holdframe.resources import asset
from holdframe.sources.bvh import (
    bvh_text,
    bvh_trajectory,
    frames_at,
    joint_positions,
    load_bvh,
    parse_bvh,
    retime_bvh,
)

WALK = asset("examples/mocap/cmu_131_01_start_walk_stop.bvh")

TINY = """HIERARCHY
ROOT root
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Yrotation Xrotation Zrotation
  JOINT arm
  {
    OFFSET 10 0 0
    CHANNELS 3 Xrotation Zrotation Yrotation
    End Site
    {
      OFFSET 0 5 0
    }
  }
}
MOTION
Frames: 3
Frame Time: .5
0 0 0 0 0 0 0 0 0
1 2 3 90 0 0 0 0 0
0 0 0 0 0 0 0 90 0
"""


def test_real_capture_reads_with_its_hierarchy_and_frame_time():
    bvh = load_bvh(WALK)
    names = [j.name for j in bvh.joints if not j.end_site]
    assert len(names) == 31 and names[0] == "Hips"
    assert sum(j.end_site for j in bvh.joints) == 7
    assert bvh.frames.shape == (994, bvh.channel_count)
    assert bvh.frame_time == pytest.approx(1 / 120, rel=1e-4)


def test_forward_kinematics_of_a_tiny_rig_by_hand():
    bvh = parse_bvh(TINY)
    pos = joint_positions(bvh)
    # frame 0: arm at (10, 0, 0), its end 5 up
    np.testing.assert_allclose(pos[0], [[0, 0, 0], [10, 0, 0], [10, 5, 0]], atol=1e-12)
    # frame 1: root moved by (1, 2, 3) and turned 90° about Y: +x becomes −z
    np.testing.assert_allclose(pos[1], [[1, 2, 3], [1, 2, -7], [1, 7, -7]], atol=1e-12)
    # frame 2: the arm turned 90° about its own Z (after X, before Y): the end points along −x
    np.testing.assert_allclose(pos[2], [[0, 0, 0], [10, 0, 0], [5, 0, 0]], atol=1e-12)


def test_write_then_read_gives_the_same_motion():
    bvh = load_bvh(WALK)
    again = parse_bvh(bvh_text(bvh))
    assert [j.name for j in again.joints] == [j.name for j in bvh.joints]
    assert [j.channels for j in again.joints] == [j.channels for j in bvh.joints]
    np.testing.assert_allclose(again.frames, bvh.frames, atol=1e-6)
    np.testing.assert_allclose(joint_positions(again), joint_positions(bvh), atol=1e-4)


def test_retimed_capture_keeps_hierarchy_rate_and_shows_original_poses():
    bvh = load_bvh(WALK)
    out, result = retime_bvh(bvh, FilterParams(sigma_s=0.2))
    assert out.frames.shape == bvh.frames.shape and out.frame_time == bvh.frame_time
    assert np.all(np.diff(result.source_t) >= 0)
    assert result.source_t[-1] == pytest.approx(bvh.duration)
    # each output frame is the original pose at t'(t): compare joint positions
    expected = joint_positions(bvh, frames_at(bvh, result.source_t))
    np.testing.assert_allclose(joint_positions(out), expected, atol=1e-9)
    # where t' lands on a frame, the pose is that original frame
    on_frame = np.flatnonzero(
        np.isclose(
            result.source_t / bvh.frame_time,
            np.round(result.source_t / bvh.frame_time),
            rtol=0,
            atol=1e-9,
        )
    )
    assert len(on_frame) >= 2
    idx = np.round(result.source_t[on_frame] / bvh.frame_time).astype(int)
    np.testing.assert_allclose(joint_positions(out)[on_frame], joint_positions(bvh)[idx], atol=1e-6)


def test_the_walk_capture_holds_its_start_and_stop_longer():
    bvh = load_bvh(WALK)
    motion = bvh_trajectory(bvh)
    out, _ = retime_bvh(bvh, FilterParams(sigma_s=0.25))
    speed_before = np.linalg.norm(np.diff(motion.points, axis=0), axis=1)
    retimed = bvh_trajectory(out)
    speed_after = np.linalg.norm(np.diff(retimed.points, axis=0), axis=1)
    slow = np.quantile(speed_before, 0.2)
    assert np.mean(speed_after < slow) > np.mean(speed_before < slow)


def test_angles_are_unwrapped_before_interpolating():
    bvh = parse_bvh(
        TINY.replace("0 0 0 0 0 0 0 90 0", "0 0 0 179 0 0 0 0 0")
        .replace("1 2 3 90 0 0 0 0 0", "0 0 0 -179 0 0 0 0 0")
        .replace("Frames: 3", "Frames: 3")
    )
    # frame 0: 0°, frame 1: −179°, frame 2: 179° — halfway between 1 and 2 is ±180°, not 0°
    halfway = frames_at(bvh, [0.75])[0, 3]
    assert abs(abs(halfway) - 180) < 1e-9


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("hello", "not a BVH file"),
        (TINY.replace("ROOT root", "BONE root"), "expected ROOT"),
        (TINY.replace("  OFFSET 10 0 0\n", "  OFFSET 10 zero 0\n"), "OFFSET must be a number"),
        (TINY.replace("CHANNELS 3 Xrotation", "CHANNELS 2 Xrotation"), "CHANNELS says 2"),
        (TINY.replace("Zrotation Yrotation\n", "Zrotation Wrotation\n"), "unknown channel"),
        (TINY.split("MOTION")[0], "ends before 'MOTION'"),
        (TINY.replace("0 0 0 0 0 0 0 90 0", "0 0 0 0 0 0 0 90"), "has 8 values"),
        (TINY.replace("Frame Time: .5", "Frame Time: 0"), "Frame Time must be between"),
        (TINY.replace("Frames: 3", "Frames: 4"), "Frames says 4"),
        (TINY.replace("1 2 3 90", "1 2 x 90"), "'x' is not a number"),
        (TINY.replace("}\n}\nMOTION", "}\nMOTION"), "line"),
        # (it was named at the pose vector's index, motion.points[1][6], without the file)
        (
            TINY.replace("1 2 3 90", "1 2 1e300 90"),
            r"broken.bvh: frame \d+, channel 2: 1e\+300 is out",
        ),
    ],
)
def test_broken_bvh_gets_a_clear_error(text, message):
    with pytest.raises(HoldframeError, match=message):
        parse_bvh(text, "broken.bvh")


@pytest.mark.parametrize("fps", [None, 30.0])
def test_a_capture_lengthened_by_a_heavier_hold_is_written_whole_as_bvh(tmp_path, fps):
    """A weight that lengthens the shot made a BVH of the capture's frame count with the
    result's uneven samples written as even frames (the hold one frame long), or with --fps a
    file that stopped short of the last pose."""
    import json

    from holdframe.cli import main
    from holdframe.sources.bvh import load_bvh

    walk = asset("examples/mocap/cmu_131_01_start_walk_stop.bvh")
    first = tmp_path / "walk.json"
    assert main(["retime", str(walk), "-o", str(first)]) == 0
    data = json.loads(first.read_text())
    extremes = [h for h in _holds(first) if 1.0 < h["start"] < 7.0]
    data["timing"] = {"weights": [[extremes[0]["source"], 3.0]]}  # held where it only passed
    weighted = tmp_path / "weighted.json"
    weighted.write_text(json.dumps(data))
    hold = max(_holds(weighted), key=lambda h: h["end"] - h["start"])
    assert hold["end"] - hold["start"] > 0.2
    out, csv = tmp_path / "out.bvh", tmp_path / "out.json"
    rate = ["--fps", str(fps)] if fps else []
    assert main(["retime", str(weighted), "-o", str(out), *rate]) == 0
    assert main(["retime", str(weighted), "-o", str(csv)]) == 0
    result = json.loads(csv.read_text())["retimed"]
    duration = result["t"][-1] - result["t"][0]
    original = load_bvh(walk)
    written = load_bvh(out)
    step = 1.0 / fps if fps else original.frame_time
    assert duration > original.duration + 0.2  # the heavier hold lengthened the shot
    assert written.frame_time == pytest.approx(step)
    assert written.duration >= duration - 1e-9 and written.duration < duration + step
    np.testing.assert_allclose(written.frames[-1], original.frames[-1], atol=1e-6)
    still = np.all(np.abs(np.diff(written.frames, axis=0)) < 1e-9, axis=1)
    longest = max((len(r) for r in np.split(still, np.flatnonzero(~still)) if len(r)), default=0)
    assert longest * step >= hold["end"] - hold["start"] - 2 * step  # the hold, held


def _holds(path):
    from holdframe.scene.file import read_scene
    from holdframe.scene.pipeline import holds

    return holds(read_scene(path).scene.tracks[0])
