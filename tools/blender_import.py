"""Import a Holdframe motion into Blender: one key per frame at the chart rate.

Run it with Blender (headless or not)::

    blender -b --factory-startup --python tools/blender_import.py -- IN [options]

IN is a timed-path JSON file (``holdframe retime … -o IN.json``): an object "Holdframe sprite"
gets one location key per frame (and a rotation key, for a rigid body) showing the retimed
motion; sheet px map to Blender metres by --scale (default 0.01 m per px) on the front (XZ)
plane, x right and y down → −Z, clockwise turns → +Y rotation. When a track's look turns or
squashes its sprite (``--orient``, ``--squash``: the file's ``retimed.deform``), its object is
an empty keyed with the location, the squash axis (rotation) and the squash (scale sx along its
local X, 1 / sx along Z), and a sphere ("NAME body") its child keyed with the rest of the turn
(angle − axis): their product is Holdframe's map R(axis) · diag(sx, 1/sx) · R(angle − axis).
A track whose look has a PNG sprite is a textured plane showing it (alpha kept) at its size,
its anchor on the path; an SVG sprite is the disc (Blender reads no SVG pictures).
A scene (version 2) makes one
object per visible track, named after it, each at its offset on the one timeline (held at its
first and last pose outside it); a capture track is left out (export it as BVH with
``holdframe retime IN --track NAME -o capture.bvh``). Or IN is a BVH file (``holdframe
retime capture.bvh -o IN.bvh``): Blender's own BVH importer makes the armature, one key per
frame at the file's rate.

Options: ``--fps F`` (the frame rate for a timed path that was not written with --fps; default
24), ``--scale S``, ``--save OUT.blend``, ``--dump OUT.json`` (every frame's evaluated location
and rotation, for tests). Frame k (at k / F s) is Blender frame 1 + k, as Blender's BVH importer
numbers them, at ``fps`` = round(F) with ``fps_base`` = round(F) / F, so the rate is exactly F.

Bad input (a rate or scale that is not a positive finite number, a file that is not a timed path,
NaN or infinite numbers, more frames than Blender's timeline holds) is one line on stderr,
``blender_import.py: error: …``, and exit status 2, before Blender's scene is touched.
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import shlex
import sys

CHART_FPS = 24.0
#: Blender's last timeline frame (MAXFRAME): the most keys one import can make.
MAX_FRAMES = 1_048_574


def fail(message: str) -> None:
    """One line on stderr and exit status 2 (Blender's scene untouched)."""
    print(f"blender_import.py: error: {message}", file=sys.stderr)
    sys.exit(2)


def _args() -> argparse.Namespace:
    argv = sys.argv[sys.argv.index("--") + 1 :] if "--" in sys.argv else []
    parser = argparse.ArgumentParser(prog="blender_import.py")
    parser.add_argument("input")
    parser.add_argument("--fps", type=float)
    parser.add_argument("--scale", type=float, default=0.01)
    parser.add_argument("--save")
    parser.add_argument("--dump")
    args = parser.parse_args(argv)
    for name in ("fps", "scale"):
        value = getattr(args, name)
        if value is not None and not (math.isfinite(value) and value > 0):
            fail(f"--{name}: must be a positive finite number, got {value}")
    return args


def _set_rate(scene, fps: float) -> None:
    whole = max(round(fps), 1)
    scene.render.fps = whole
    scene.render.fps_base = whole / fps


def _interp(t: list[float], values: list[float], q: float) -> float:
    """Piecewise-linear value at time q (clamped to the ends)."""
    if q <= t[0]:
        return values[0]
    if q >= t[-1]:
        return values[-1]
    lo, hi = 0, len(t) - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if t[mid] <= q:
            lo = mid
        else:
            hi = mid
    u = (q - t[lo]) / (t[hi] - t[lo])
    return values[lo] * (1 - u) + values[hi] * u


def _finite(text: str) -> float:
    value = float(text)
    if not math.isfinite(value):
        raise ValueError(f"{text} is out of range (numbers must be finite)")
    return value


def _not_a_number(name: str) -> float:
    raise ValueError(f"{name} is not allowed (numbers must be finite)")


def load_timed_path(path: str) -> dict:
    """The file's JSON, refusing NaN, infinity and numbers beyond float range (one line)."""
    try:
        with open(path, encoding="utf-8") as fh:
            return json.load(fh, parse_float=_finite, parse_constant=_not_a_number)
    except OSError as exc:
        fail(f"{path}: {exc.strerror or exc}")
    except json.JSONDecodeError as exc:
        fail(f"{path}: not JSON ({exc.msg}, line {exc.lineno})")
    except ValueError as exc:  # the hooks above, or text that is not UTF-8
        fail(f"{path}: {exc}")


def _is_number(value: object) -> bool:
    """A finite int or float (a JSON integer may be beyond float range)."""
    return isinstance(value, int | float) and not isinstance(value, bool) and -1e308 < value < 1e308


def _tracks(data: object) -> list[tuple[str, float, dict]]:
    """(name, offset s, the track's version-1 object) of each planar track to import: the file
    itself for version 1, the visible tracks but captures for version 2."""
    if not isinstance(data, dict):
        fail("not a Holdframe timed path")
    if data.get("version") != 2:
        return [("Holdframe sprite", 0.0, data)]
    tracks = data.get("tracks")
    if not isinstance(tracks, list) or not tracks:
        fail("a version-2 timed path needs a list of tracks")
    out = []
    for i, track in enumerate(tracks):
        if not isinstance(track, dict):
            fail(f"tracks[{i}]: must be an object")
        if track.get("visible", True) is False or "mocap" in track:
            continue
        name, offset = track.get("name", f"track {i + 1}"), track.get("offset", 0.0)
        if not isinstance(name, str) or not name:
            fail(f"tracks[{i}].name: must be text")
        if not _is_number(offset):
            fail(f"tracks[{i}].offset: must be a finite number of seconds")
        out.append((name, float(offset), track))
    if not out:
        fail("the scene has no visible track to import (captures import as BVH)")
    return out


def left_out_captures(data: object) -> list[str]:
    """The names of a version-2 scene's visible capture tracks, which import as BVH instead."""
    if not isinstance(data, dict) or data.get("version") != 2:
        return []
    tracks = data.get("tracks") if isinstance(data.get("tracks"), list) else []
    return [
        str(t.get("name", f"track {i + 1}"))
        for i, t in enumerate(tracks)
        if isinstance(t, dict) and "mocap" in t and t.get("visible", True) is not False
    ]


def _motion(data: object) -> tuple[list[float], list[list[float]], float | None]:
    """The times (s), poses and written frame rate of the file's retimed (else original)
    motion; anything else is one line."""
    motion = data.get("retimed") or data.get("original") if isinstance(data, dict) else None
    if not isinstance(motion, dict):
        fail("not a Holdframe timed path (no retimed or original motion)")
    t, points = motion.get("t"), motion.get("points")
    if not (isinstance(t, list) and isinstance(points, list) and len(t) == len(points) >= 2):
        fail("the motion needs t and points, one row per time, at least two")
    if not all(_is_number(v) for v in t):
        fail("the motion's times must be finite numbers")
    if not all(b > a for a, b in itertools.pairwise(t)):
        fail("the motion's times must increase")
    width = len(points[0]) if isinstance(points[0], list) else 0
    if width < 2 or not all(isinstance(p, list) and len(p) == width for p in points):
        fail("the motion's points must be rows of one length, at least (x, y)")
    if not all(_is_number(v) for p in points for v in p):
        fail("the motion's points must be finite numbers")
    fps = motion.get("fps")
    if fps is not None and not (isinstance(fps, int | float) and fps > 0):
        fail(f"the motion's fps must be a positive number, got {fps!r}")
    deform = _deform(data, len(points))
    if deform is not None:  # the sprite's (angle, axis, sx) after the pose's own columns
        points = [[*p, *d] for p, d in zip(points, deform, strict=True)]
    return t, points, fps


def _pose_at(data: dict, t: list[float], points: list[list[float]]):
    """A function of time q (s) giving the pose shown then, as Holdframe gives it: the
    original's pose at the original time the warp shows (``retimed.source_t``), so between
    two stored samples the pose stays on the drawn path (a line between them cut it, 3.7 px
    on the example stroke); without a warp, the samples' own line. Columns past the pose's
    (the sprite's deform) are interpolated as stored."""
    columns = [[p[i] for p in points] for i in range(len(points[0]))]
    retimed, original = data.get("retimed"), data.get("original")
    source = retimed.get("source_t") if isinstance(retimed, dict) else None
    drawn_t = original.get("t") if isinstance(original, dict) else None
    drawn = original.get("points") if isinstance(original, dict) else None
    usable = (
        isinstance(source, list)
        and len(source) == len(t)
        and all(_is_number(v) for v in source)
        and isinstance(drawn_t, list)
        and isinstance(drawn, list)
        and len(drawn_t) == len(drawn) >= 2
        and all(isinstance(p, list) and p for p in drawn)
    )
    width = len(drawn[0]) if usable else 0
    usable = usable and width <= len(columns) and all(len(p) == width for p in drawn)
    if not usable:
        return lambda q: [_interp(t, column, q) for column in columns]
    pose = [[p[i] for p in drawn] for i in range(width)]
    rest = columns[width:]

    def at(q: float) -> list[float]:
        shown = _interp(t, source, q)
        return [_interp(drawn_t, c, shown) for c in pose] + [_interp(t, c, q) for c in rest]

    return at


def _deform(data: dict, count: int) -> list[list[float]] | None:
    """The retimed motion's ``deform`` rows (angle, axis, sx) per time, or None."""
    retimed = data.get("retimed")
    deform = retimed.get("deform") if isinstance(retimed, dict) else None
    if deform is None:
        return None
    columns = [deform.get(k) if isinstance(deform, dict) else None for k in ("angle", "axis", "sx")]
    if not all(isinstance(c, list) and len(c) == count for c in columns):
        fail("retimed.deform needs angle, axis and sx, one value per retimed time")
    if not all(_is_number(v) for c in columns for v in c) or min(columns[2]) <= 0:
        fail("retimed.deform: angles must be finite numbers and sx positive")
    return [list(row) for row in zip(*columns, strict=True)]


def _frames(data: dict, fps: float | None) -> tuple[float, list[list[float]]]:
    """The frame rate and the retimed pose at each frame (k / fps from the start)."""
    t, points, written = _motion(data)
    if written is not None and fps in (None, written):
        return float(written), points
    fps = fps or CHART_FPS
    # frames k / fps up to the first at or after the end (to within 1 ns); at least two, as
    # holdframe's frame_times makes them
    count = max(math.ceil((t[-1] - t[0]) * fps - 1e-9 * fps) + 1, 2)
    if count > MAX_FRAMES:
        fail(
            f"{fps:g} fps over {t[-1] - t[0]:g} s is {count:,} frames, more than Blender's "
            f"timeline holds ({MAX_FRAMES:,}); choose a lower --fps"
        )
    at = _pose_at(data, t, points)
    return fps, [at(t[0] + k / fps) for k in range(count)]


def scene_frames(data: dict, fps: float | None) -> tuple[float, list[tuple[str, dict, list]]]:
    """The frame rate and, per track to import, (name, its object, its pose at each scene frame
    k / rate from the scene's start: at the frame time less its offset, held outside it)."""
    tracks = _tracks(data)
    if len(tracks) == 1 and tracks[0][1] == 0.0:
        rate, frames = _frames(tracks[0][2], fps)
        return rate, [(tracks[0][0], tracks[0][2], frames)]
    motions = [(name, offset, obj, _motion(obj)) for name, offset, obj in tracks]
    written = {m[3][2] for m in motions}
    rate = fps or (written.pop() if len(written) == 1 and None not in written else CHART_FPS)
    start = min(offset + m[0][0] for _, offset, _, m in motions)
    end = max(offset + m[0][-1] for _, offset, _, m in motions)
    count = max(math.ceil((end - start) * rate - 1e-9 * rate) + 1, 2)
    if count > MAX_FRAMES:
        fail(f"{rate:g} fps over {end - start:g} s is {count:,} frames, more than Blender holds")
    out = []
    for name, offset, obj, (t, points, _) in motions:
        at = _pose_at(obj, t, points)
        out.append((name, obj, [at(start + k / rate - offset) for k in range(count)]))
    return float(rate), out


def import_timed_path(path: str, fps: float | None, scale: float):
    """One object per track (its location, and rotation for a rigid body, keyed per frame);
    returns the objects."""
    import bpy

    rate, tracks = scene_frames(load_timed_path(path), fps)
    scene = bpy.context.scene
    _set_rate(scene, rate)
    scene.frame_start, scene.frame_end = 1, len(tracks[0][2])
    return [_import_track(name, data, frames, scale, path) for name, data, frames in tracks]


def _import_track(name: str, data: dict, frames: list, scale: float, source: str):
    import bpy

    deformed = bool((data.get("retimed") or {}).get("deform"))  # checked by _motion
    width = len(frames[0]) - (3 if deformed else 0)
    rigid = data.get("units", {}).get("pose") == "rigid-2d" and width == 3
    angle_scale = float(data.get("rigid_body", {}).get("angle_scale", 30.0)) if rigid else 1.0
    angle_scale = angle_scale or 1.0
    look = data.get("look") or {}
    size = float(look.get("size", 24.0))
    picture = _sprite_file(name, look, source)
    if picture is None:
        bpy.ops.mesh.primitive_uv_sphere_add(radius=size / 2 * scale)
        body = obj = bpy.context.active_object
    else:
        anchor = look.get("anchor") or (0.5, 0.5)
        body = obj = _textured_plane(name, picture, size, anchor, scale)
    if deformed:  # the squash on an empty, the rest of the turn on the sphere, its child
        bpy.ops.object.empty_add(type="PLAIN_AXES")
        obj = bpy.context.active_object
        body.parent = obj
        body.name = f"{name} body"
    obj.name = name
    for k, pose in enumerate(frames):
        obj.location = (pose[0] * scale, 0.0, -pose[1] * scale)
        obj.keyframe_insert("location", frame=1 + k)
        if deformed:
            angle, axis, sx = pose[width:]
            obj.rotation_euler = (0.0, axis, 0.0)
            obj.scale = (sx, 1.0, 1.0 / sx)
            obj.keyframe_insert("rotation_euler", frame=1 + k)
            obj.keyframe_insert("scale", frame=1 + k)
            body.rotation_euler = (0.0, angle - axis, 0.0)
            body.keyframe_insert("rotation_euler", frame=1 + k)
        elif rigid:
            obj.rotation_euler = (0.0, pose[2] / angle_scale, 0.0)
            obj.keyframe_insert("rotation_euler", frame=1 + k)
    for keyed in {obj, body}:
        if keyed.animation_data is None:
            continue
        for curve in keyed.animation_data.action.fcurves:
            points = curve.keyframe_points
            for i, key in enumerate(points):
                nxt = points[i + 1].co[1] if i + 1 < len(points) else None
                key.interpolation = "CONSTANT" if nxt == key.co[1] else "LINEAR"
    return obj


def _sprite_file(name: str, look: dict, source: str) -> str | None:
    """The track's sprite as a PNG file Blender can texture a plane with (a relative name is
    looked up beside ``source``, then in the working folder), or None for the disc (an SVG or
    a picture that is gone: said in one line)."""
    import os

    sprite = look.get("sprite")
    if not isinstance(sprite, str) or not sprite:
        return None
    candidates = [sprite] if os.path.isabs(sprite) else [
        os.path.join(os.path.dirname(os.path.abspath(source)), sprite),
        os.path.abspath(sprite),
    ]  # fmt: skip
    for candidate in candidates:
        try:
            with open(candidate, "rb") as fh:
                head = fh.read(8)
        except OSError:
            continue
        if head == b"\x89PNG\r\n\x1a\n":
            return candidate
        print(f"holdframe: {name}: {sprite} is not a PNG; Blender draws it as the disc")
        return None
    print(f"holdframe: {name}: cannot read the sprite {sprite}; Blender draws it as the disc")
    return None


def _textured_plane(name: str, picture: str, size: float, anchor, scale: float):
    """A plane on the front (XZ) plane showing the PNG ``picture`` (its alpha kept), its larger
    side ``size`` sheet px, the ``anchor`` (fractions of width and height from its top left) at
    the object's origin, as Holdframe places the sprite on the path."""
    import bpy

    image = bpy.data.images.load(picture, check_existing=True)
    w_px, h_px = image.size
    k = size / max(w_px, h_px, 1)
    w, h = w_px * k * scale, h_px * k * scale
    ax, ay = float(anchor[0]), float(anchor[1])
    corners = [(0.0, 1.0), (1.0, 1.0), (1.0, 0.0), (0.0, 0.0)]  # (u, v from the top)
    verts = [((u - ax) * w, 0.0, -(v - ay) * h) for u, v in corners]
    mesh = bpy.data.meshes.new(f"{name} sprite")
    mesh.from_pydata(verts, [], [(0, 1, 2, 3)])
    uv = mesh.uv_layers.new(name="UVMap")
    for loop in mesh.loops:
        u, v = corners[loop.vertex_index]
        uv.data[loop.index].uv = (u, 1.0 - v)
    material = bpy.data.materials.new(f"{name} sprite")
    material.use_nodes = True
    material.blend_method = "BLEND"
    nodes = material.node_tree.nodes
    shader = nodes.get("Principled BSDF")
    texture = nodes.new("ShaderNodeTexImage")
    texture.image = image
    links = material.node_tree.links
    links.new(texture.outputs["Color"], shader.inputs["Base Color"])
    links.new(texture.outputs["Alpha"], shader.inputs["Alpha"])
    mesh.materials.append(material)
    obj = bpy.data.objects.new(name, mesh)
    bpy.context.collection.objects.link(obj)
    bpy.context.view_layer.objects.active = obj
    return obj


def import_bvh(path: str, scale: float):
    """Blender's own importer makes the armature, one key per frame from frame 1. Blender 3.4's
    importer opens files with mode 'rU', which Python 3.11 refuses, so its ``open`` is given
    plain 'r'. The rate is 1 / Frame Time, rounded to a whole rate when within 0.001 fps (BVH
    stores the frame time to 7 decimals: 1/24 s is 0.0416667)."""
    import bpy
    from io_anim_bvh import import_bvh as importer

    real_open = open

    def open_text(file, mode="r", *args, **kwargs):
        return real_open(file, mode.replace("U", ""), *args, **kwargs)

    importer.open = open_text
    frames, frame_time = 0, 1 / CHART_FPS
    with open(path, encoding="utf-8") as fh:
        for line in fh:
            if line.strip().startswith("Frames:"):
                frames = int(line.split(":")[1])
            elif line.strip().startswith("Frame Time:"):
                frame_time = float(line.split(":")[1])
                break
    rate = 1.0 / frame_time
    if abs(rate - round(rate)) < 1e-3:
        rate = float(round(rate))
    bpy.ops.import_anim.bvh(
        filepath=path,
        global_scale=scale,
        frame_start=0,
        update_scene_fps=False,
        update_scene_duration=False,
    )
    scene = bpy.context.scene
    _set_rate(scene, rate)
    scene.frame_start, scene.frame_end = 1, frames
    return bpy.context.active_object


def _evaluated(obj) -> list[dict]:
    import bpy

    scene = bpy.context.scene
    rows = []
    shape = obj.children[0] if obj.type == "EMPTY" and obj.children else obj
    for frame in range(scene.frame_start, scene.frame_end + 1):
        scene.frame_set(frame)
        m = shape.matrix_world
        rows.append(
            {
                "location": list(obj.matrix_world.translation),
                "rotation": list(obj.matrix_world.to_euler("XYZ")),
                # the sprite's map on the XZ plane (sheet axes: x, −z), for tests
                "xz": [[m[0][0], m[0][2]], [m[2][0], m[2][2]]],
            }
        )
        if shape.type == "MESH" and len(shape.data.vertices) == 4:  # a sprite's plane
            rows[-1]["corners"] = [list(m @ v.co) for v in shape.data.vertices]
            texture = next(
                n for n in shape.active_material.node_tree.nodes if n.type == "TEX_IMAGE"
            )
            rows[-1]["image"] = [texture.image.filepath, *texture.image.size]
    return rows


def dump(objects, path: str) -> None:
    """Every frame's evaluated location and rotation: of the first object at the top level
    (``object``, ``frames``), and of each in ``objects``."""
    import bpy

    objects = objects if isinstance(objects, list) else [objects]
    obj = objects[0]
    scene = bpy.context.scene
    rows = _evaluated(obj)
    out = {
        "fps": scene.render.fps / scene.render.fps_base,
        "frame_start": scene.frame_start,
        "frame_end": scene.frame_end,
        "object": obj.name,
        "type": obj.type,
        "frames": rows,
        "objects": [
            {"object": o.name, "frames": rows if o is obj else _evaluated(o)} for o in objects
        ],
    }
    if obj.type == "ARMATURE":
        out["bones"] = [b.name for b in obj.pose.bones]
        root = obj.pose.bones[0]
        out["root_head"] = []
        for frame in range(scene.frame_start, scene.frame_end + 1):
            scene.frame_set(frame)
            out["root_head"].append(list(obj.matrix_world @ root.head))
    with open(path, "w", encoding="utf-8") as fh:
        json.dump(out, fh)


def main() -> None:
    args = _args()
    if not args.input.lower().endswith(".bvh"):
        data = load_timed_path(args.input)
        scene_frames(data, args.fps)  # every check, before the scene
        for name in left_out_captures(data):
            print(
                f"holdframe: left out the capture track {name!r}: import it as BVH "
                f"(holdframe retime IN --track {shlex.quote(name)} -o capture.bvh)"
            )
    import bpy  # Blender's own module: the checks above run in any Python

    bpy.ops.wm.read_factory_settings(use_empty=True)
    if args.input.lower().endswith(".bvh"):
        obj = import_bvh(args.input, args.scale)
    else:
        obj = import_timed_path(args.input, args.fps, args.scale)
    if args.dump:
        dump(obj, args.dump)
    if args.save:
        bpy.ops.wm.save_as_mainfile(filepath=args.save)
    count = bpy.context.scene.frame_end - bpy.context.scene.frame_start + 1
    names = ", ".join(repr(o.name) for o in (obj if isinstance(obj, list) else [obj]))
    print(f"holdframe: imported {args.input} as {names}, {count} frames")


if __name__ == "__main__":  # Blender runs a --python script as __main__
    main()
