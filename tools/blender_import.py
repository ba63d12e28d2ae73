"""Import a Holdframe motion into Blender: one key per frame at the chart rate.

Run it with Blender (headless or not)::

    blender -b --factory-startup --python tools/blender_import.py -- IN [options]

IN is a timed-path JSON file (``holdframe retime … -o IN.json``): an object "Holdframe sprite"
gets one location key per frame (and a rotation key, for a rigid body) showing the retimed
motion; sheet px map to Blender metres by --scale (default 0.01 m per px) on the front (XZ)
plane, x right and y down → −Z, clockwise turns → +Y rotation. Or IN is a BVH file (``holdframe
retime capture.bvh -o IN.bvh``): Blender's own BVH importer makes the armature, one key per
frame at the file's rate.

Options: ``--fps F`` (the frame rate for a timed path that was not written with --fps; default
24), ``--scale S``, ``--save OUT.blend``, ``--dump OUT.json`` (every frame's evaluated location
and rotation, for tests). Frame k (at k / F s) is Blender frame 1 + k, as Blender's BVH importer
numbers them, at ``fps`` = round(F) with ``fps_base`` = round(F) / F, so the rate is exactly F.
"""

from __future__ import annotations

import argparse
import json
import sys

import bpy

CHART_FPS = 24.0


def _args() -> argparse.Namespace:
    argv = sys.argv[sys.argv.index("--") + 1 :] if "--" in sys.argv else []
    parser = argparse.ArgumentParser(prog="blender_import.py")
    parser.add_argument("input")
    parser.add_argument("--fps", type=float)
    parser.add_argument("--scale", type=float, default=0.01)
    parser.add_argument("--save")
    parser.add_argument("--dump")
    return parser.parse_args(argv)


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


def _frames(data: dict, fps: float | None) -> tuple[float, list[list[float]]]:
    """The frame rate and the retimed pose at each frame (k / fps from the start)."""
    motion = data.get("retimed") or data["original"]
    t, points = motion["t"], motion["points"]
    if "fps" in motion and fps in (None, motion["fps"]):
        return float(motion["fps"]), points
    fps = fps or CHART_FPS
    frames, k = [], 0
    while True:
        q = t[0] + k / fps
        frames.append([_interp(t, [p[i] for p in points], q) for i in range(len(points[0]))])
        if q >= t[-1] - 1e-9:
            return fps, frames
        k += 1


def import_timed_path(path: str, fps: float | None, scale: float):
    with open(path, encoding="utf-8") as fh:
        data = json.load(fh)
    rate, frames = _frames(data, fps)
    rigid = data.get("units", {}).get("pose") == "rigid-2d" and len(frames[0]) == 3
    angle_scale = float(data.get("rigid_body", {}).get("angle_scale", 30.0)) if rigid else 1.0
    scene = bpy.context.scene
    _set_rate(scene, rate)
    scene.frame_start, scene.frame_end = 1, len(frames)
    bpy.ops.mesh.primitive_uv_sphere_add(radius=12 * scale)
    obj = bpy.context.active_object
    obj.name = "Holdframe sprite"
    for k, pose in enumerate(frames):
        obj.location = (pose[0] * scale, 0.0, -pose[1] * scale)
        obj.keyframe_insert("location", frame=1 + k)
        if rigid:
            obj.rotation_euler = (0.0, pose[2] / angle_scale, 0.0)
            obj.keyframe_insert("rotation_euler", frame=1 + k)
    for curve in obj.animation_data.action.fcurves:
        points = curve.keyframe_points
        for i, key in enumerate(points):
            nxt = points[i + 1].co[1] if i + 1 < len(points) else None
            key.interpolation = "CONSTANT" if nxt == key.co[1] else "LINEAR"
    return obj


def import_bvh(path: str, scale: float):
    """Blender's own importer makes the armature, one key per frame from frame 1. Blender 3.4's
    importer opens files with mode 'rU', which Python 3.11 refuses, so its ``open`` is given
    plain 'r'. The rate is 1 / Frame Time, rounded to a whole rate when within 0.001 fps (BVH
    stores the frame time to 7 decimals: 1/24 s is 0.0416667)."""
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


def dump(obj, path: str) -> None:
    scene = bpy.context.scene
    rows = []
    for frame in range(scene.frame_start, scene.frame_end + 1):
        scene.frame_set(frame)
        rows.append(
            {
                "location": list(obj.matrix_world.translation),
                "rotation": list(obj.matrix_world.to_euler("XYZ")),
            }
        )
    out = {
        "fps": scene.render.fps / scene.render.fps_base,
        "frame_start": scene.frame_start,
        "frame_end": scene.frame_end,
        "object": obj.name,
        "type": obj.type,
        "frames": rows,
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
    print(f"holdframe: imported {args.input} as {obj.name!r}, {count} frames")


main()
