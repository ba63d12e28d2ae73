"""Issue 20: orientation along the path and squash and stretch (`core.deform`), from the shown
motion. Every expectation here is geometry of the test's own motion (its velocity, its rests,
the contact normals the physics engine reports), never a value the code under test produced."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from holdframe.cli import main
from holdframe.core.deform import (
    CONTACT_FRAMES,
    SMOOTH_FRAMES,
    TRUNCATE,
    TURN_FRAMES,
    decompose,
    deformation,
    rotation,
)
from holdframe.core.errors import HoldframeError
from holdframe.core.timing import TimingEdits
from holdframe.core.trajectory import Trajectory
from holdframe.scene.file import read_scene
from holdframe.scene.model import Look
from holdframe.scene.pipeline import evaluate

FPS = 24.0
#: How far (s) a rest's squash can still reach into it: the velocity's smoothing (3 σ) and the
#: speed's derivative beside it.
REACH = (TRUNCATE * SMOOTH_FRAMES + 1) / FPS


class Shown:
    """A motion shown as it is (a trajectory with no warp): the deformation's input."""

    def __init__(self, t, xy) -> None:
        self.traj = Trajectory(np.asarray(t, float), np.asarray(xy, float))

    start = property(lambda self: self.traj.start)
    end = property(lambda self: self.traj.end)

    def at(self, times):
        return self.traj.at(times)

    def warp(self, times):
        return None


def sampled(f, duration: float, rate: float = 240.0) -> Shown:
    t = np.arange(0.0, duration + 1e-9, 1 / rate)
    return Shown(t, np.array([f(x) for x in t]))


def velocity(shown: Shown, t: np.ndarray, dt: float = 1e-4) -> np.ndarray:
    return (shown.at(t + dt) - shown.at(t - dt))[:, :2] / (2 * dt)


def back_and_forth(hold: float = 0.5) -> Shown:
    """Right 300 px with a cosine ease, rest ``hold`` s, back left the same way."""

    def x(t: float) -> tuple[float, float]:
        if t < 1.0:
            return 100 + 150 * (1 - math.cos(math.pi * t)), 200.0
        if t < 1.0 + hold:
            return 400.0, 200.0
        u = min(t - 1.0 - hold, 1.0)
        return 400 - 150 * (1 - math.cos(math.pi * u)), 200.0

    return sampled(x, 2.0 + hold + 0.5)


def wrapped(a: np.ndarray) -> np.ndarray:
    return (a + np.pi) % (2 * np.pi) - np.pi


# -- squash and stretch --------------------------------------------------------------------


@settings(max_examples=40, deadline=None, derandomize=True)
@given(
    st.lists(st.tuples(st.floats(-400, 400), st.floats(-400, 400)), min_size=3, max_size=12),
    st.floats(0.05, 1.0),
    st.floats(4.0, 200.0),
    st.booleans(),
)
def test_squash_keeps_the_area_of_any_motion(points, amount, size, orient):
    t = np.linspace(0.0, 0.2 * len(points), len(points))
    shown = Shown(t, points)
    pose = deformation(shown, fps=FPS, size=size, orient=orient, squash=amount).at(
        np.linspace(-0.5, t[-1] + 0.5, 400)
    )
    np.testing.assert_allclose(pose.sx * pose.sy, 1.0, rtol=1e-12)
    np.testing.assert_allclose(np.linalg.det(pose.matrix()), 1.0, rtol=1e-9)
    assert np.all(np.isfinite(pose.angle)) and np.all(np.isfinite(pose.axis))
    # the strongest stretch the amount allows, never more
    assert np.all(np.log(pose.sx) <= amount * math.log(1.5) + 1e-12)


def test_squash_is_round_at_rest_and_stretches_with_speed():
    shown = back_and_forth(hold=0.8)
    d = deformation(shown, fps=FPS, size=30.0, squash=1.0)
    t = np.linspace(0.0, shown.end, 2000)
    pose = d.at(t)
    speed = np.linalg.norm(velocity(shown, t), axis=1)
    still = speed < 1e-6
    # still for longer than the smoothing reaches, on either side: exactly round
    settled = np.array([still[np.abs(t - x) <= REACH].all() for x in t])
    assert settled.sum() > 300
    assert np.all(pose.sx[settled] == 1.0) and np.all(pose.sy[settled] == 1.0)
    # at full speed the sprite is stretched along its travel, more than when slower
    fast = speed > 0.9 * speed.max()
    assert np.all(pose.sx[fast] > 1.15)
    along = np.abs(np.cos(pose.axis[fast]))  # travel is along x
    assert np.all(along > 0.999)


def test_squash_flattens_the_sprite_as_it_slows_into_a_rest():
    shown = back_and_forth(hold=0.8)
    d = deformation(shown, fps=FPS, size=30.0, squash=1.0)
    t = np.linspace(0.6, 1.0, 400)  # the ease into the rest
    pose = d.at(t)
    speed = np.linalg.norm(velocity(shown, t), axis=1)
    slowing = np.r_[np.diff(speed) < 0, False] & (speed < 0.3 * speed.max()) & (speed > 0)
    assert slowing.sum() > 30
    assert np.all(pose.sx[slowing] < 1.0)  # squashed along the travel
    # and off again: the same ease without the squash amount is not deformed at all
    none = deformation(shown, fps=FPS, size=30.0, squash=0.0).at(t)
    assert np.all(none.sx == 1.0)


def test_squash_follows_the_retimed_motion_not_the_drawn_one():
    """Holds and eases show in the deformation: a hold the animator makes longer is round for
    longer, while the drawn motion there is still moving."""
    scene = read_scene(_example("stroke.json")).scene
    track = replace(scene.tracks[0], look=Look(squash=1.0))
    result = evaluate(track)
    holds = result.holds
    assert holds, "the example has holds"
    longest = max(holds, key=lambda h: h.end - h.start)
    edited = replace(track, timing=TimingEdits(weights=((longest.source, 3.0),)))
    longer = evaluate(edited)
    grown = max(longer.holds, key=lambda h: h.end - h.start)
    assert grown.end - grown.start > longest.end - longest.start + 0.2
    inside = np.linspace(grown.start + REACH, grown.end - REACH, 50)
    pose = longer.deform(inside)
    assert np.all(pose.sx == 1.0)
    # the drawn motion at those times moves, and its own squash there is not round
    drawn = track.motion.trajectory
    mine = deformation(Shown(drawn.t, drawn.points), fps=FPS, size=24.0, squash=1.0)
    assert np.any(mine.at(inside).sx != 1.0)


# -- orientation along the path -----------------------------------------------------------


def test_orient_aligns_with_the_velocity_along_a_curve():
    def circle(t: float) -> tuple[float, float]:
        a = 2 * math.pi * t / 3.0
        return 400 + 150 * math.cos(a), 300 + 150 * math.sin(a)

    shown = sampled(circle, 3.0)
    d = deformation(shown, fps=FPS, size=24.0, orient=True)
    t = np.linspace(0.3, 2.7, 300)
    v = velocity(shown, t)
    travel = np.arctan2(v[:, 1], v[:, 0])
    error = np.degrees(np.abs(wrapped(d.at(t).angle - travel)))
    assert error.max() < 1.0

    # a wavy path with speed changes too
    def wave(t: float) -> tuple[float, float]:
        return 100 + 200 * t + 30 * math.sin(5 * t), 300 + 80 * math.sin(3 * t)

    shown = sampled(wave, 3.0)
    d = deformation(shown, fps=FPS, size=24.0, orient=True)
    v = velocity(shown, t)
    error = np.degrees(np.abs(wrapped(d.at(t).angle - np.arctan2(v[:, 1], v[:, 0]))))
    assert error.max() < 3.0


def test_orient_never_spins_in_a_hold_and_turns_after_it():
    shown = back_and_forth(hold=0.5)
    d = deformation(shown, fps=FPS, size=24.0, orient=True)
    t = np.linspace(0.0, shown.end, 3000)
    angle = d.at(t).angle
    speed = np.linalg.norm(velocity(shown, t), axis=1)
    rest = (t > 1.001) & (t < 1.499)
    assert np.all(speed[rest] < 1e-6)
    # through the hold: one angle, the last direction of travel (rightwards)
    assert np.ptp(angle[rest]) == 0.0
    assert abs(wrapped(angle[rest][0])) < 1e-6
    # every still moment anywhere keeps its angle
    still = speed < 1e-6
    assert np.all(np.diff(angle)[still[1:] & still[:-1]] == 0)
    # after the hold it turns around (leftwards), continuously, within a few frames of moving
    after = (t > 1.5) & (t < 1.5 + 0.5)
    steps = np.abs(np.diff(angle[after]))
    assert steps.max() < math.radians(15)
    turned = t[after][np.abs(np.abs(angle[after]) - math.pi) < 1e-3]
    assert len(turned) and turned[0] < 1.5 + (TURN_FRAMES + 4) / FPS
    assert abs(wrapped(angle[-1] - math.pi)) < 1e-6


def test_orient_turns_with_the_body_added_to_its_own_rotation():
    """A rigid body keeps its own rotation; with orientation on it adds the path's."""
    scene, _body = _bounce_scene()
    track = scene.tracks[0]
    own = evaluate(track)
    t = np.linspace(own.result.start, own.result.end, 200)
    warp = own.result.warp(t)
    body_angle = np.interp(warp, track.motion.trajectory.t, track.motion.rigid["angle"])
    np.testing.assert_allclose(own.deform(t).angle, body_angle)
    oriented = evaluate(replace(track, look=Look(orient=True)))
    added = oriented.deform(t).angle - body_angle
    v = np.gradient(oriented.result.at(t)[:, :2], t, axis=0)
    moving = np.linalg.norm(v, axis=1) > 200
    error = np.degrees(np.abs(wrapped(added[moving] - np.arctan2(v[moving, 1], v[moving, 0]))))
    assert np.median(error) < 2.0


# -- contacts on a bounce -----------------------------------------------------------------


def test_squash_on_the_contacts_of_a_bounce_against_their_normal():
    scene, data = _bounce_scene()
    contacts = data["rigid_body"]["contacts"]
    assert len(contacts) >= 2
    floor = [c for c in contacts if abs(c[2]) > 0.99]
    assert floor and all(c[2] < 0 for c in floor)  # the floor pushes up (y is down)
    wall = [c for c in contacts if abs(c[1]) > 0.99]
    assert wall and all(c[1] < 0 for c in wall)  # the right-hand wall pushes left
    y = np.asarray(data["original"]["points"])[:, 1]
    t = np.asarray(data["original"]["t"])
    for c in floor:  # the ball is at the floor when it touches it
        assert np.interp(c[0], t, y) > y.max() - 3.0
    track = replace(scene.tracks[0], look=Look(squash=1.0, size=48.0))
    result = evaluate(track)
    for tc, nx, ny, _impulse in contacts:
        # the output time that shows the contact's original time
        k = np.searchsorted(result.result.grid_warp, tc)
        when = result.result.grid_t[k]
        pose = result.deform([when])
        # the deformation on the sheet, without the body's own turn: P = M · R(angle)⁻¹
        p = pose.matrix()[0] @ rotation(-pose.angle)[0]
        n = np.array([nx, ny])
        along = n @ p @ n  # how much of its size the sprite keeps along the normal
        across = np.array([-ny, nx]) @ p @ np.array([-ny, nx])
        assert along < 0.9 and across > 1.1, (tc, along, across)
        # round again a few frames later (the body in the air or rolling)
    last = contacts[-1][0]
    k = np.searchsorted(result.result.grid_warp, last)
    later = result.result.grid_t[k] + (TRUNCATE * CONTACT_FRAMES + 1) / FPS
    same = deformation(result.result, fps=FPS, size=48.0, squash=1.0, contacts=[])
    np.testing.assert_allclose(result.deform([later]).sx, same.at([later]).sx, rtol=1e-9)


def test_squash_contacts_in_a_file_are_checked():
    _scene, data = _bounce_scene()
    for bad, message in (
        ("nope", "rigid_body.contacts: must be a list"),
        ([[0.1, 0, -1]], r"rigid_body.contacts\[0\]: must be 4 numbers"),
        ([[0.1, 0, 0, 5]], r"rigid_body.contacts\[0\]: needs a normal"),
        ([[0.1, 0, -1, -5]], r"rigid_body.contacts\[0\]: needs a normal and an impulse"),
        ([[float("nan"), 0, -1, 5]], r"rigid_body.contacts\[0\]: must be finite"),
    ):
        broken = json.loads(json.dumps(data))
        broken["rigid_body"]["contacts"] = bad
        with pytest.raises(HoldframeError, match=message):
            from holdframe.scene.file import scene_from_json

            scene_from_json(broken, "ball.json")


def test_squash_and_orient_values_are_checked():
    shown = back_and_forth()
    for value in (-0.1, 1.5, float("nan"), True):
        with pytest.raises(HoldframeError, match="squash: must be a number from 0 to 1"):
            deformation(shown, fps=FPS, size=24, squash=value)
        with pytest.raises(HoldframeError, match=r"look\.squash"):
            Look(squash=value)
    with pytest.raises(HoldframeError, match=r"look\.orient"):
        Look(orient="yes")


def test_squash_pose_matrix_decomposes_back():
    rng = np.random.default_rng(3)
    angle = rng.uniform(-10, 10, 50)
    axis = rng.uniform(-3, 3, 50)
    lam = rng.uniform(-0.4, 0.4, 50)
    from holdframe.core.deform import Pose

    pose = Pose(angle, axis, np.exp(lam), np.exp(-lam))
    back = decompose(pose.matrix(), axis)
    np.testing.assert_allclose(np.linalg.det(pose.matrix()), 1.0)
    np.testing.assert_allclose(back.matrix(), pose.matrix(), atol=1e-12)
    np.testing.assert_allclose(back.sx, pose.sx, rtol=1e-9)
    np.testing.assert_allclose(wrapped(back.angle - angle), 0, atol=1e-9)
    np.testing.assert_allclose(rotation([0.5])[0] @ [1, 0], [math.cos(0.5), math.sin(0.5)])


# -- helpers ------------------------------------------------------------------------------


def _example(name: str):
    from holdframe.resources import asset

    return asset(f"examples/{name}")


_BOUNCE: dict = {}


def _bounce_scene():
    """``holdframe simulate bounce`` (in-process), read back: the scene and the file's data."""
    if not _BOUNCE:
        import tempfile
        from pathlib import Path

        path = Path(tempfile.mkdtemp()) / "ball.json"
        assert main(["simulate", "bounce", "--duration", "4", "-o", str(path)]) == 0
        _BOUNCE["data"] = json.loads(path.read_text())
        _BOUNCE["scene"] = read_scene(path).scene
    return _BOUNCE["scene"], _BOUNCE["data"]
