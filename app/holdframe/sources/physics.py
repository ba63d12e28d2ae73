"""Rigid-body scenes simulated with a real 2-D physics engine (pymunk / Chipmunk2D).

Each scene records one body's position and rotation at `RECORD_RATE` frames per second as a
motion in sheet pixels (y down, like the canvas). The pose is (x, y, angle · L): the rotation in
radians scaled by a length L in pixels, so that the filter's pose distance weighs a turn of the
body like a move of a point on its rim (L = the body's size is a good start).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from holdframe.core.errors import HoldframeError
from holdframe.core.limits import ANGLE_SCALE_MAX
from holdframe.core.params import Param, validate_params
from holdframe.core.trajectory import FloatArray, Trajectory

if TYPE_CHECKING:  # the engine is imported when a scene runs, not for --help
    import pymunk

SHEET_WIDTH = 960.0
SHEET_HEIGHT = 640.0
RECORD_RATE = 120.0
SUBSTEPS = 4
GRAVITY = 900.0  # px/s², pymunk's y axis points up
#: A contact whose impulse (the body's change of velocity along the normal) is under this,
#: px/s, is not recorded: it squashes nothing visibly (a ball settling, a box's corner grazing).
MIN_CONTACT_IMPULSE = 10.0
#: The most contacts one simulation records (the first ones).
MAX_CONTACTS = 10_000


COMMON = (
    Param("duration", "Duration", "s", 4.0, 0.5, 30.0),
    Param("angle_scale", "Orientation scale L", "px", 30.0, 0.0, ANGLE_SCALE_MAX),
)


@dataclass(frozen=True)
class Scene:
    name: str
    description: str
    params: tuple[Param, ...]
    build: Callable[[pymunk.Space, dict[str, float]], pymunk.Body]
    #: the body's size, px: a ball's diameter, a box's side (its sprite's size)
    size: float = 48.0

    def validate(self, values: dict[str, Any]) -> dict[str, float]:
        """The scene's parameters (its own and `COMMON`), defaults filled in, ranges checked."""
        return validate_params(self.name, self.params + COMMON, values)


def _walls(space: pymunk.Space, elasticity: float, friction: float) -> None:
    import pymunk

    w, h = SHEET_WIDTH, SHEET_HEIGHT
    for a, b in (((0, 20), (w, 20)), ((0, 0), (0, h * 3)), ((w, 0), (w, h * 3))):
        seg = pymunk.Segment(space.static_body, a, b, 4)
        seg.elasticity = elasticity
        seg.friction = friction
        space.add(seg)


def _bounce(space: pymunk.Space, p: dict[str, float]) -> pymunk.Body:
    import pymunk

    _walls(space, 1.0, 0.6)
    radius = 24.0
    body = pymunk.Body(1.0, pymunk.moment_for_circle(1.0, 0, radius))
    body.position = (80.0, 420.0)
    a = math.radians(p["angle"])
    body.velocity = (p["speed"] * math.cos(a), p["speed"] * math.sin(a))
    body.angular_velocity = -p["spin"]
    shape = pymunk.Circle(body, radius)
    shape.elasticity = p["bounciness"]
    shape.friction = 0.6
    space.add(body, shape)
    return body


def _tumble(space: pymunk.Space, p: dict[str, float]) -> pymunk.Body:
    import pymunk

    _walls(space, 0.3, 0.8)
    steps, width, rise = 7, 100.0, 70.0
    top = 20 + steps * rise
    for i in range(steps):  # a staircase falling to the right
        x0, y = 40 + i * width, top - i * rise
        for a, b in (((x0, y), (x0 + width, y)), ((x0 + width, y), (x0 + width, y - rise))):
            seg = pymunk.Segment(space.static_body, a, b, 3)
            seg.elasticity = p["bounciness"]
            seg.friction = 0.8
            space.add(seg)
    size = 44.0
    body = pymunk.Body(1.0, pymunk.moment_for_box(1.0, (size, size)))
    body.position = (150.0, top + size / 2 + 2)
    body.velocity = (p["speed"], 0.0)
    body.angular_velocity = -p["spin"]
    shape = pymunk.Poly.create_box(body, (size, size))
    shape.elasticity = p["bounciness"]
    shape.friction = 0.8
    space.add(body, shape)
    return body


#: The pendulum's pivot (pymunk coordinates, y up) and rod length, px: the pivot sits at the
#: sheet's centre and the whole circle a swing can reach stays on the sheet.
PENDULUM_PIVOT = (SHEET_WIDTH / 2, SHEET_HEIGHT / 2)
PENDULUM_LENGTH = 240.0


def _pendulum(space: pymunk.Space, p: dict[str, float]) -> pymunk.Body:
    import pymunk

    pivot = PENDULUM_PIVOT
    length = PENDULUM_LENGTH
    a = math.radians(p["angle"])
    body = pymunk.Body(1.0, pymunk.moment_for_box(1.0, (40, 40)))
    body.position = (pivot[0] + length * math.sin(a), pivot[1] - length * math.cos(a))
    shape = pymunk.Poly.create_box(body, (40, 40))
    # a pivot (not a pin) holds the body rigidly at the rod's end: it turns as it swings
    joint = pymunk.PivotJoint(space.static_body, body, pivot)
    space.add(body, shape, joint)
    body.velocity = (p["speed"] * math.cos(a), p["speed"] * math.sin(a))
    return body


SCENES: dict[str, Scene] = {
    s.name: s
    for s in (
        Scene(
            "bounce",
            "a ball thrown across the floor, bouncing off it and the walls",
            (
                Param("speed", "Throw speed", "px/s", 650.0, 0.0, 5000.0),
                Param("angle", "Throw angle", "°", 35.0, -90.0, 90.0),
                Param("bounciness", "Bounciness", "", 0.8, 0.0, 1.0),
                Param("spin", "Spin", "rad/s", 2.0, -50.0, 50.0),
            ),
            _bounce,
            48.0,
        ),
        Scene(
            "tumble",
            "a box pushed off the top of a staircase, tumbling down the steps",
            (
                Param("speed", "Push speed", "px/s", 380.0, 0.0, 3000.0),
                Param("bounciness", "Bounciness", "", 0.3, 0.0, 1.0),
                Param("spin", "Spin", "rad/s", 1.0, -50.0, 50.0),
            ),
            _tumble,
            44.0,
        ),
        Scene(
            "pendulum",
            "a box swinging on a rod: slow at the top of each swing, fast through the bottom",
            (
                Param("angle", "Start angle", "°", 70.0, -170.0, 170.0),
                Param("speed", "Start speed", "px/s", 0.0, -3000.0, 3000.0),
            ),
            _pendulum,
            40.0,
        ),
    )
}


def scene(name: str) -> Scene:
    try:
        return SCENES[name]
    except KeyError:
        raise HoldframeError(f"unknown scene {name!r}; choose from {', '.join(SCENES)}") from None


@dataclass(frozen=True)
class Simulation:
    """A recorded body: times (s), positions (sheet px, y down) and angles (radians, clockwise)."""

    scene: str
    params: dict[str, float]
    t: FloatArray
    xy: FloatArray
    angle: FloatArray
    #: the scene's fixed geometry as segments (x1, y1, x2, y2) in sheet pixels, for drawing
    segments: tuple[tuple[float, float, float, float], ...] = ()
    #: where a rod holds the body (sheet pixels), for drawing the pivot and the rod
    pivot: tuple[float, float] | None = None
    #: each time the body started touching something: (t s, nx, ny, impulse px/s) — the
    #: normal (sheet axes, y down) points from the surface to the body, the impulse is the
    #: body's change of velocity along it (the impulse per unit mass)
    contacts: tuple[tuple[float, float, float, float], ...] = ()

    def trajectory(self, angle_scale: float | None = None) -> Trajectory:
        """The motion as poses (x, y, angle · L), L in px (default: the scene's setting)."""
        scale = self.params["angle_scale"] if angle_scale is None else angle_scale
        return Trajectory(self.t, np.c_[self.xy, self.angle * scale], field="simulation")


def simulate(name: str, values: dict[str, Any] | None = None) -> Simulation:
    """Run scene ``name`` with parameter ``values`` and record its body."""
    import pymunk

    spec = scene(name)
    p = spec.validate(values or {})
    space = pymunk.Space()
    space.gravity = (0.0, -GRAVITY)
    body = spec.build(space, p)
    frames = round(p["duration"] * RECORD_RATE) + 1
    xy = np.empty((frames, 2))
    angle = np.empty(frames)
    dt = 1.0 / (RECORD_RATE * SUBSTEPS)
    clock = [0.0]
    contacts: list[tuple[float, float, float, float]] = []

    def touched(arbiter: pymunk.Arbiter, _space: pymunk.Space, _data: Any) -> None:
        """Record a contact of the body when it begins (its first step's impulse)."""
        a, b = (shape.body for shape in arbiter.shapes)
        if body not in (a, b) or not arbiter.is_first_contact or len(contacts) >= MAX_CONTACTS:
            return
        impulse = arbiter.total_impulse.length / body.mass
        if impulse < MIN_CONTACT_IMPULSE:
            return
        n = arbiter.normal if body is b else -arbiter.normal  # from the surface to the body
        contacts.append((round(clock[0], 9), float(n.x), -float(n.y), float(impulse)))

    space.on_collision(post_solve=touched)
    for i in range(frames):
        if i:
            for _ in range(SUBSTEPS):
                space.step(dt)
                clock[0] += dt
        x, y = body.position
        xy[i] = (x, SHEET_HEIGHT - y)  # sheet pixels are y-down
        angle[i] = -body.angle  # and so clockwise on screen is positive
    if not np.all(np.isfinite(xy)):
        raise HoldframeError(f"{name}: the simulation blew up; try gentler parameters")
    segments = tuple(
        (s.a.x, SHEET_HEIGHT - s.a.y, s.b.x, SHEET_HEIGHT - s.b.y)
        for s in space.shapes
        if isinstance(s, pymunk.Segment) and s.body is space.static_body
    )
    times = np.arange(frames) / RECORD_RATE
    pivots = [
        (float(c.anchor_a.x), SHEET_HEIGHT - float(c.anchor_a.y))
        for c in space.constraints
        if isinstance(c, pymunk.PivotJoint) and c.a is space.static_body
    ]
    pivot = pivots[0] if pivots else None
    return Simulation(name, p, times, xy, np.unwrap(angle), segments, pivot, tuple(contacts))


def rigid_body_info(sim: Simulation) -> dict[str, Any]:
    """The ``rigid_body`` entry saved with a simulated motion (readers may ignore it)."""
    return {
        "scene": sim.scene,
        "params": sim.params,
        "angle_scale": sim.params["angle_scale"],
        "segments": [list(seg) for seg in sim.segments],
        "size": SCENES[sim.scene].size,
        **({"pivot": list(sim.pivot)} if sim.pivot is not None else {}),
        "contacts": [[c[0], round(c[1], 6), round(c[2], 6), round(c[3], 3)] for c in sim.contacts],
    }
