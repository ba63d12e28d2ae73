"""The Python API for pipelines: ``import holdframe`` and call these with plain arrays.

Everything here is a thin, documented front of the core (numpy and scipy only, never Qt), so a
pipeline script pays no editor start-up.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from holdframe import api_args as args
from holdframe.core.errors import HoldframeError
from holdframe.core.trajectory import FloatArray, Trajectory
from holdframe.sources.bvh import BVH


@dataclass
class Capture(BVH):
    """A motion capture read from a BVH file, with its motion as arrays.

    It is the parsed capture itself (hierarchy ``joints``, ``frame_time`` and channel values
    ``frames``), so `retime`, `run` and `write` take it in place of ``(t, points)``; its
    properties are the arrays a pipeline wants, without internal imports.

    Attributes
    ----------
    t : ndarray, shape (F,)
        Frame times, seconds from 0 (frame k at k · ``frame_time``).
    poses : ndarray, shape (F, 3J)
        The pose vector the filter sees at each frame: the position of every joint but the
        root relative to the root, then the root's position, in the file's units.
    joint_names : tuple of str
        The J joints (End Sites included) in file order, the root first.
    frames : ndarray, shape (F, C)
        The channel values as in the file (rotations in degrees, positions in file units).
    frame_time : float
        Seconds between frames.

    Examples
    --------
    >>> import holdframe
    >>> from holdframe.resources import asset
    >>> walk = holdframe.read(asset("examples/mocap/cmu_131_01_start_walk_stop.bvh"))
    >>> walk.t.shape == (len(walk.frames),), walk.poses.shape[1] == 3 * len(walk.joint_names)
    (True, True)
    >>> walk.joint_positions().shape[1:]
    (38, 3)
    """

    def __init__(self, joints: Any, frame_time: Any, frames: Any) -> None:
        """Checked as a file is (one `HoldframeError` naming what is wrong: a capture built by
        hand gave TypeError and IndexError tracebacks from deep inside)."""
        from holdframe.sources.bvh import Joint

        if not (
            isinstance(joints, list | tuple)
            and joints
            and all(isinstance(j, Joint) for j in joints)
        ):
            raise HoldframeError(
                "capture.joints: must be the hierarchy's joints (as read from a BVH)"
            )
        ft = frame_time
        if isinstance(ft, bool) or not isinstance(ft, int | float | np.integer | np.floating):
            raise HoldframeError(f"capture.frame_time: must be a number of seconds, got {ft!r:.40}")
        if not (math.isfinite(ft) and ft > 0):
            raise HoldframeError(
                f"capture.frame_time: must be a positive number of seconds, got {ft!r:.40}"
            )
        try:
            table = np.asarray(frames, dtype=np.float64)
        except (TypeError, ValueError):
            raise HoldframeError(
                "capture.frames: must be a table of numbers (frames × channels)"
            ) from None
        channels = sum(len(j.channels) for j in joints)
        if table.ndim != 2 or len(table) < 1 or table.shape[1] != channels:
            raise HoldframeError(
                f"capture.frames: must be F frames × {channels} channels (its joints'), got "
                f"shape {tuple(table.shape)}"
            )
        bad = np.argwhere(~np.isfinite(table))
        if len(bad):
            raise HoldframeError(f"capture.frames[{bad[0][0]}][{bad[0][1]}]: must be finite")
        super().__init__(list(joints), float(ft), table)

    @property
    def t(self) -> FloatArray:
        """Frame times, seconds from 0, shape (F,)."""
        return self.times

    @cached_property
    def poses(self) -> FloatArray:
        """Pose vectors (F × 3J, file units): joints relative to the root, then the root."""
        from holdframe.sources.bvh import pose_vectors

        return pose_vectors(self)

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Every joint's name (End Sites included), in file order."""
        return tuple(joint.name for joint in self.joints)

    def joint_positions(self) -> FloatArray:
        """World position of every joint at every frame, shape (F, J, 3), file units."""
        from holdframe.sources.bvh import joint_positions

        return joint_positions(self)


def _capture(doc: Any) -> Any:
    """A parsed BVH as a `Capture`; any other document as it is."""
    if isinstance(doc, BVH) and not isinstance(doc, Capture):
        return Capture(doc.joints, doc.frame_time, doc.frames)
    return doc


def _motion(t: Any, points: Any) -> tuple[FloatArray, FloatArray, Capture | None]:
    """``(times, poses, capture)`` of a call's motion: arrays, or a `Capture` as ``t``."""
    if isinstance(t, BVH):
        if points is not None:
            raise HoldframeError("points: a capture brings its own poses; leave points out")
        capture = _capture(t)
        return capture.t, capture.poses, capture
    if points is None:
        kind = type(t).__name__
        arrays = {
            "Scene": "each track's .motion.trajectory.t and .points",
            "SceneFile": "each track's .motion.trajectory.t and .points",
            "Track": "its .motion.trajectory.t and .points",
            "Motion": "its .trajectory.t and .points",
            "TimedPath": "its .original.t and .original.points",
        }
        if kind in arrays:  # (a document: its arrays are the motion)
            raise HoldframeError(
                f"t: a {kind} is not a motion's arrays; give {arrays[kind]} (a scene is "
                "retimed whole by holdframe.retime_scene or holdframe.write_scene)"
            )
        raise HoldframeError("points: missing (give the poses, or a Capture as the first argument)")
    return args.times(t), args.poses(points), None


@dataclass(frozen=True)
class Retimed:
    """A retimed motion as arrays.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Output times, seconds (the input's times, or frames at ``fps``).
    points : ndarray, shape (N, D)
        The pose shown at each time, in the input's space units; every row is a pose of the
        original path.
    source_t : ndarray, shape (N,)
        t'(t): the original time (seconds) whose pose is shown at each time; non-decreasing.
    sigma_v : float
        The σv used, space units (resolved when it was automatic; NaN for a scene's track
        timed by a method without one).
    capture : Capture or None
        For a capture input: the capture played through the retiming (same hierarchy; frame
        i shows the original pose at ``source_t[i]``; ``frame_time`` 1/``fps`` with ``fps``),
        its channel values in ``frames``. None otherwise. (`write` of the input capture writes
        the same frames as BVH.)
    """

    t: FloatArray
    points: FloatArray
    source_t: FloatArray
    sigma_v: float
    capture: Capture | None = None


@args.checked
def retime(
    t: ArrayLike | Capture,
    points: ArrayLike | None = None,
    *,
    sigma_s: float = 0.15,
    sigma_v: float | None = None,
    passes: int = 1,
    strength: float = 1.0,
    fps: float | None = None,
    timing: dict[str, Any] | None = None,
    **options: Any,
) -> Retimed:
    """Re-time a motion with the animation bilateral filter (Kwon & Lee 2011).

    Parameters
    ----------
    t : array_like, shape (N,), or Capture
        Sample times in seconds, strictly increasing, N ≥ 2 (irregular spacing is fine);
        ``timedelta64`` times by their unit, ``datetime64`` times as seconds after the first.
        Or a `Capture` (from `read`), whose frame times and pose vectors are the motion.
    points : array_like, shape (N, D) or (N,)
        The pose at each time: (x, y) in pixels for a sketch, any pose vector otherwise.
        Real numbers only: complex, masked or text values are refused. Left out for a capture.
    sigma_s : float, optional
        How far in time a hold reaches, seconds (> 0).
    sigma_v : float or None, optional
        Which poses count as the same pose, space units (> 0); None chooses it from the data.
    passes : int, optional
        How many times the filter is applied (1–20); more passes hold more.
    strength : float, optional
        Blend α of the warp, t + α·(t' − t), 0–2.
    fps : float or None, optional
        Sample the result at exactly ``fps`` frames per second instead of at its own times.
    timing : dict or None, optional
        Timing edits, as a file's ``timing`` object: ``weights`` ([source time, weight] pairs
        naming holds as `holds` lists them), ``inserted`` ([source time, frames]), ``pins``
        ([output time, source time]), ``keep_duration`` and ``chart_fps``. A heavier hold
        lengthens the result: its times then run past ``t``'s end. An entry that names
        nothing is a `HoldframeError` naming it.
    **options
        Further `holdframe.core.bilateral.FilterParams` fields (e.g. ``ease`` in seconds).

    Returns
    -------
    Retimed
        Output times, poses and source times as numpy arrays (and, for a capture, the
        retimed capture).

    Raises
    ------
    holdframe.HoldframeError
        With a one-line message naming the bad argument or sample (any odd argument: a
        string for a number, an unknown keyword, a masked or complex array).

    Examples
    --------
    >>> import numpy as np, holdframe
    >>> t = np.linspace(0.0, 2.0, 241)
    >>> x = np.c_[100 * np.sin(np.pi * t), np.zeros_like(t)]
    >>> out = holdframe.retime(t, x, sigma_s=0.2)
    >>> bool(np.all(np.diff(out.source_t) >= 0)), out.points.shape
    (True, (241, 2))
    """
    t, points, capture = _motion(t, points)
    sigma_s, sigma_v, passes, strength, fps, options = _filter_args(
        sigma_s, sigma_v, passes, strength, fps, options
    )
    from holdframe.scene.pipeline import evaluate

    traj = Trajectory(t, points, field="input")
    settings = dict(sigma_s=sigma_s, sigma_v=sigma_v, passes=passes, strength=strength, **options)
    track, chart_fps = _timed(_track(traj, settings, capture), timing)
    return _retimed(traj, capture, evaluate(track, chart_fps, strict=True).result, fps)


def _retimed(traj: Trajectory, capture: Any, result: Any, fps: float | None) -> Retimed:
    """A motion's result (``traj``, or the BVH ``capture`` it is the pose vectors of) as
    arrays, at its own times or at ``fps`` frames a second."""
    if fps is None:
        times, source_t = result.motion.t, result.source_t
    else:
        times = frame_times(float(result.motion.t[0]), float(result.motion.t[-1]), fps)
        source_t = result.warp(times)
    retimed = None
    if capture is not None:
        from holdframe.sources.bvh import through_warp

        retimed = through_warp(capture, result, fps)
    sigma_v = result.params.get("sigma_v")
    return Retimed(
        times,
        traj.at(source_t),
        source_t,
        float("nan") if sigma_v is None else float(sigma_v),
        retimed,
    )


def _track(traj: Trajectory, settings: dict[str, Any], capture: Any = None):
    """The track of a motion given as arrays (or a capture), with the animation bilateral
    filter's ``settings`` (validated like the panel's and the command line's): what the one
    pipeline (`holdframe.scene.pipeline.evaluate`) takes."""
    from holdframe.motion import Motion
    from holdframe.scene.model import Track

    motion = Motion.from_bvh(capture) if capture is not None else Motion(traj, "sketch")
    track = Track(name="motion", motion=motion)
    return track.with_settings("animation-bilateral", **settings)


def _timed(track, timing: object):
    """``track`` with the timing edits ``timing`` (a file's ``timing`` object, or None) and
    the chart rate they count frames in."""
    from dataclasses import replace

    from holdframe.core.timing import timing_from_json
    from holdframe.core.trajectory import CHART_FPS

    if timing is None:
        return track, CHART_FPS
    if not isinstance(timing, dict):
        raise HoldframeError(
            f"timing: must be a dict as a file's 'timing' (weights, inserted, pins), got "
            f"{type(timing).__name__}"
        )
    # (a file's unknown keys are kept for other tools; a script's are typos: "wieghts")
    known = ("chart_fps", "weights", "inserted", "pins", "keep_duration")
    unknown = [k for k in timing if k not in known]
    if unknown:
        raise HoldframeError(
            f"timing: unknown key {str(unknown[0])[:40]!r} (known: {', '.join(known)})"
        )
    edits, chart_fps = timing_from_json(timing)
    return replace(track, timing=edits), chart_fps


def _filter_args(
    sigma_s: object,
    sigma_v: object,
    passes: object,
    strength: object,
    fps: object,
    options: dict[str, Any],
) -> tuple[float, float | None, int, float, float | None, dict[str, Any]]:
    """The filter's arguments of `retime` and `write`, each as the type the core checks."""
    return (
        args.number(sigma_s, "sigma_s"),
        # (an array compared with "auto" has no single truth value: compared only as text)
        args.number(
            None if isinstance(sigma_v, str) and sigma_v == "auto" else sigma_v,
            "sigma_v",
            optional=True,
        ),
        args.whole(passes, "passes"),
        args.number(strength, "strength"),
        args.frame_rate(fps),
        args.filter_options(options, ("sigma_s", "sigma_v", "passes", "strength")),
    )


@args.checked
def frame_times(start: float, end: float, fps: float) -> FloatArray:
    """Frame times (seconds) every 1/``fps`` from ``start``; the last is the first ≥ ``end``
    (at least two frames)."""
    start, end = args.number(start, "start"), args.number(end, "end")
    fps = args.number(fps, "fps")
    from holdframe.core.trajectory import frame_times as exact_frame_times

    return exact_frame_times(start, end, fps)


@args.checked
def methods() -> dict[str, str]:
    """The method registry: name → one-line description of every method `run` accepts.

    Examples
    --------
    >>> import holdframe
    >>> sorted(holdframe.methods())[:2]
    ['animation-bilateral', 'cartoon']
    """
    from holdframe.core.methods import METHODS

    return {name: spec.description for name, spec in METHODS.items()}


@args.checked
def run(
    name: str, t: ArrayLike | Capture, points: ArrayLike | None = None, **params: Any
) -> tuple[FloatArray, FloatArray]:
    """Run one method of the registry (see `methods`) and return its output poses.

    Parameters
    ----------
    name : str
        A method's name, e.g. ``"image-bilateral"`` or ``"keyframe-ease"``.
    t, points : array_like, or a Capture and no points
        As for `retime`.
    **params
        The method's parameters by key (seconds for times, space units for distances);
        missing ones take their defaults.

    Returns
    -------
    (t, points) : tuple of ndarray
        The input times and the method's pose at each, shape (N,) and (N, D).

    Examples
    --------
    >>> import numpy as np, holdframe
    >>> t = np.linspace(0.0, 1.0, 121)
    >>> _, p = holdframe.run("cartoon", t, np.c_[t * 100, t * 0], amount=1.0)
    >>> p.shape
    (121, 2)
    """
    name = args.text(name, "name")
    t, points, _ = _motion(t, points)
    params = args.method_params(params)
    from holdframe.core.methods import run_method

    traj = Trajectory(t, points, field="input")
    result = run_method(name, traj, params)
    return np.asarray(result.motion.t), np.asarray(result.motion.points)


@args.checked
def read(path: str | bytes | Path, format: str | None = None) -> Any:
    """Read a motion file through the format table (`holdframe.io`).

    Parameters
    ----------
    path : str, bytes or Path
        A timed-path JSON file or a BVH capture (``"-"`` reads stdin, by content). A file
        descriptor is refused (reading it would close it).
    format : str or None, optional
        A format name of the table (``"json"``, ``"bvh"``) instead of the suffix.

    Returns
    -------
    TimedPath or Capture
        A timed path: ``.original.t`` (s) and ``.original.points`` as arrays, ``.retimed``,
        ``.filter`` and the extra keys; a capture: a `Capture` (the parsed hierarchy and
        frames, with ``.t``, ``.poses`` and ``.joint_positions()`` as arrays).

    Examples
    --------
    >>> import holdframe
    >>> from holdframe.resources import asset
    >>> doc = holdframe.read(asset("examples/wave.json"))
    >>> doc.original.points.shape[1]
    2
    """
    path, format = args.path(path), args.text(format, "format", optional=True)
    from holdframe import io

    doc = _capture(io.read(path, format))
    if isinstance(doc, Capture) and path != "-":
        doc.read_from = path  # (`write` never writes over it)
    return doc


@args.checked
def holds(
    t: ArrayLike | Capture,
    points: ArrayLike | None = None,
    *,
    sigma_s: float = 0.15,
    sigma_v: float | None = None,
    passes: int = 1,
    strength: float = 1.0,
    chart_fps: float = 24.0,
    timing: dict[str, Any] | None = None,
    **options: Any,
) -> list[dict[str, Any]]:
    """The extreme poses and holds of a motion's retiming, in output order.

    A pipeline weights holds by naming them: a ``timing.weights`` entry names a hold by its
    ``source`` time, or any time from ``source_start`` to ``source_end``.

    Parameters
    ----------
    t, points : array_like, or a Capture
        As for `retime` (seconds; space units).
    sigma_s, sigma_v, passes, strength, **options
        The filter's settings, as for `retime`.
    chart_fps : float, optional
        Frames per second of the timing chart that ``frames`` counts in.
    timing : dict or None, optional
        Timing edits, as for `retime`: the holds listed are those after them (each entry's
        ``weight`` the one they give it).

    Returns
    -------
    list of dict
        One per extreme and hold: ``kind`` (``"hold"``: the result rests there; ``"extreme"``:
        it passes the pose without resting), ``source``, ``source_start``, ``source_end``
        (original times, s), ``start``, ``end`` (output times, s), ``frames``, ``weight`` and
        ``inserted`` (a hold an inserted-hold edit made: no weight names it).

    Examples
    --------
    >>> import numpy as np, holdframe
    >>> t = np.linspace(0.0, 2.0, 241)
    >>> found = holdframe.holds(t, np.c_[100 * np.sin(np.pi * t), 0 * t], sigma_s=0.2)
    >>> sorted({h["kind"] for h in found}) <= ["extreme", "hold"], found[0]["source"]
    (True, 0.0)
    """
    t, points, capture = _motion(t, points)
    sigma_s, sigma_v, passes, strength, _fps, options = _filter_args(
        sigma_s, sigma_v, passes, strength, None, options
    )
    chart_fps = args.number(chart_fps, "chart_fps")
    from holdframe.scene.model import check_chart_fps
    from holdframe.scene.pipeline import holds as track_holds

    traj = Trajectory(t, points, field="input")
    settings = dict(sigma_s=sigma_s, sigma_v=sigma_v, passes=passes, strength=strength, **options)
    track, rate = _timed(_track(traj, settings, capture), timing)
    if isinstance(timing, dict) and "chart_fps" in timing:  # (the rate the edits are timed on)
        if chart_fps != 24.0 and float(chart_fps) != rate:
            raise HoldframeError(
                f"chart_fps: {chart_fps:g} differs from the timing's chart_fps ({rate:g})"
            )
        chart_fps = rate
    return track_holds(track, check_chart_fps(chart_fps))


@args.checked
def read_scene(path: str | Path) -> Any:
    """Read a scene of tracks from a timed-path file of any version or a BVH capture.

    Parameters
    ----------
    path : str or Path
        The file (``"-"`` reads stdin, by content).

    Returns
    -------
    holdframe.scene.model.Scene
        ``.tracks`` (each with ``.name``, ``.offset`` in seconds, ``.motion.trajectory.t`` and
        ``.points``, ``.settings``, ``.timing``) and ``.chart_fps``. A version-1 file is one track.

    Examples
    --------
    >>> import holdframe
    >>> from holdframe.resources import asset
    >>> scene = holdframe.read_scene(asset("examples/wave.json"))
    >>> [t.name for t in scene.tracks]
    ['wave']
    """
    from holdframe.scene.file import read_scene as read

    return read(args.path(path)).scene


def _scene_of(scene: Any) -> tuple[Any, str | None, int, str]:
    """A `Scene`, or the scene file ``scene`` names read: the scene, the file's name (None
    for a Scene given), the version to write it as and the format of a name without a suffix
    (`holdframe retime`'s: version 1 for one track read from a version-1 file, else 2; BVH
    for a BVH read, else JSON)."""
    from dataclasses import replace

    from holdframe.scene.model import Scene, names_apart

    if isinstance(scene, Scene):
        if not scene.tracks:
            raise HoldframeError("scene: has no track (a scene file holds at least one)")
        # two of one name are numbered, as a file's are read (one was lost in the results)
        tracks, _renamed = names_apart(scene.tracks)
        return replace(scene, tracks=tracks), None, 2, "json"
    if not isinstance(scene, str | bytes | os.PathLike):
        raise HoldframeError(
            f"scene: must be a Scene (holdframe.read_scene) or a scene file's name, got "
            f"{type(scene).__name__}"
        )
    from holdframe.scene.file import read_scene as read

    name = args.path(scene, "scene")
    found = read(name)
    from holdframe.scene.retime import written_version

    version = written_version(found.version, len(found.scene.tracks))
    return found.scene, name, version, "bvh" if found.capture is not None else "json"


@args.checked
def retime_scene(scene: Any, *, fps: float | None = None) -> dict[str, Retimed]:
    """Retime every track of a scene, each with its own method, settings and timing edits,
    exactly as it would be alone (and as `holdframe retime SCENE` does).

    Parameters
    ----------
    scene : Scene, str or Path
        A scene as `read_scene` gives it (its tracks may be changed with
        ``dataclasses.replace`` or ``Track.with_settings``), or a scene file's name.
    fps : float or None, optional
        Sample every result at exactly ``fps`` frames per second instead of at its own times.

    Returns
    -------
    dict of str to Retimed
        Each track's result by its name, in the scene's order (a name an earlier track has
        is numbered, ``ball 2``, as a file's are read). ``t`` is on the track's own clock
        (seconds): add the track's ``offset`` for the scene's.

    Examples
    --------
    >>> import holdframe
    >>> from holdframe.resources import asset
    >>> out = holdframe.retime_scene(asset("examples/wave.json"), fps=24)
    >>> list(out), round(float(out["wave"].t[1]), 4)
    (['wave'], 0.0417)
    """
    from holdframe.scene.retime import retime_scene as retime_all

    fps = args.frame_rate(fps)
    found = _scene_of(scene)[0]
    results = retime_all(found, fps)
    return {
        track.name: _retimed(track.motion.trajectory, track.motion.bvh, results[track.id], fps)
        for track in found.tracks
    }


@args.checked
def write_scene(
    path: str | bytes | Path,
    scene: Any,
    *,
    format: str | None = None,
    fps: float | None = None,
    track: str | None = None,
) -> str:
    """Retime every track of a scene and write it, atomically: what
    ``holdframe retime SCENE -o PATH`` writes, byte for byte.

    Parameters
    ----------
    path : str or Path
        The output file; its suffix picks the format, as for `write` (a timed path of every
        track, or an export of the shown tracks: one layer, element or object per track).
    scene : Scene, str or Path
        As for `retime_scene`. A scene file is never written over (nor any picture a track
        draws). A Scene is written as version 2 (a file of version 1, given by its name, as
        `holdframe retime` writes it: version 1 while it has one track).
    format : str or None, optional
        A format name instead of the suffix.
    fps : float or None, optional
        Frames per second of the frame exports and of ``retimed`` in a timed path.
    track : str or None, optional
        Export this track alone (by name).

    Returns
    -------
    str
        The name of the format written.

    Examples
    --------
    >>> import holdframe, tempfile, os
    >>> from holdframe.resources import asset
    >>> out = os.path.join(tempfile.mkdtemp(), "wave.svg")
    >>> holdframe.write_scene(out, asset("examples/wave.json"), fps=24)
    'svg'
    """
    from holdframe import io
    from holdframe.cli import refuse_overwriting_inputs
    from holdframe.scene.retime import retime_and_write

    path, format = args.path(path), args.text(format, "format", optional=True)
    fps = args.frame_rate(fps)
    track = args.text(track, "track", optional=True)
    found, name, version, default = _scene_of(scene)
    if name is not None:
        refuse_overwriting_inputs([name], path, what="the scene file")
    fmt = io.writer_for(path, format, default=default)
    export = retime_and_write(found, path, fmt, fps, track, version)
    if export is not None:  # (a BVH holds the capture track only: said, as the command says)
        from holdframe.io.formats import left_out

        note = left_out(fmt.name, export)
        if note:
            import warnings

            warnings.warn(f"{path} holds {note}", UserWarning, stacklevel=2)
    return fmt.name


@args.checked
def write(
    path: str | bytes | Path,
    t: ArrayLike | Capture,
    points: ArrayLike | None = None,
    *,
    format: str | None = None,
    fps: float | None = None,
    sigma_s: float = 0.15,
    sigma_v: float | None = None,
    passes: int = 1,
    strength: float = 1.0,
    timing: dict[str, Any] | None = None,
    **options: Any,
) -> str:
    """Retime a motion and write it in any format of the table, atomically.

    Parameters
    ----------
    path : str or Path
        The output file; its suffix picks the format (``.json`` timed path, ``.lottie.json``,
        ``.svg``, ``.css``, ``.js``, ``.csv``, ``.frames.txt``, ``.gif``, ``.mp4``, ``.bvh``
        for a capture), or ``"-"`` for stdout; str, bytes or Path.
    t, points : array_like, or a Capture and no points
        As for `retime` (seconds; space units).
    format : str or None, optional
        A format name (see ``holdframe.io.FORMATS``) instead of the suffix.
    fps : float or None, optional
        Frames per second of the frame exports and of ``retimed`` in a timed path.
    sigma_s, sigma_v, passes, strength, timing, **options
        The filter's settings and timing edits, as for `retime`.

    Returns
    -------
    str
        The name of the format written.

    Examples
    --------
    >>> import numpy as np, holdframe, tempfile, os
    >>> t = np.linspace(0.0, 1.0, 121)
    >>> out = os.path.join(tempfile.mkdtemp(), "dot.svg")
    >>> holdframe.write(out, t, np.c_[200 * t, 50 * np.sin(6 * t)], fps=24)
    'svg'
    """
    path, format = args.path(path), args.text(format, "format", optional=True)
    read_from = getattr(t, "read_from", None) if isinstance(t, Capture) else None
    if read_from is not None:  # (the retimed capture replaced the one read, as no command does)
        from holdframe.cli import refuse_overwriting_inputs

        refuse_overwriting_inputs([read_from], path, what="the capture this one was read from")
    t, points, capture = _motion(t, points)
    sigma_s, sigma_v, passes, strength, fps, options = _filter_args(
        sigma_s, sigma_v, passes, strength, fps, options
    )
    from holdframe import io
    from holdframe.scene.pipeline import evaluate, track_export

    traj = Trajectory(t, points, field="input")
    settings = dict(sigma_s=sigma_s, sigma_v=sigma_v, passes=passes, strength=strength, **options)
    track, chart_fps = _timed(_track(traj, settings, capture), timing)
    export = track_export(track, evaluate(track, chart_fps, strict=True).result, fps, chart_fps)
    return io.write(export, path, format).name


@args.checked
def batch(
    inputs: str | Path | list[str | Path],
    outdir: str | Path,
    *,
    format: str | None = None,
    fps: float | None = None,
    sigma_s: float | None = None,
    sigma_v: float | str | None = None,
    passes: int | None = None,
    strength: float | None = None,
    ease: float | None = None,
    exaggeration: float | None = None,
    accent: float | None = None,
    ends: str | None = None,
    jobs: int | None = None,
    scheduler: str | None = None,
    force: bool = False,
    progress: bool = False,
    summary: str | Path | None = None,
) -> Any:
    """Retime many motion files into a folder, each exactly as ``holdframe retime`` would.

    Parameters
    ----------
    inputs : str, Path or list of them
        Motion files and folders (searched recursively for ``.json`` and ``.bvh`` files).
    outdir : str or Path
        The output folder (made if missing); subfolders of an input folder are kept.
    format : str or None, optional
        Write every output in this format (default: a BVH stays BVH, a timed path JSON).
    fps : float or None, optional
        Sample each retimed motion at exactly this many frames per second.
    sigma_s, sigma_v, passes, strength, ease, exaggeration, accent, ends : optional
        The filter's settings, as ``holdframe retime`` takes them; None keeps each file's own
        (else the defaults); ``sigma_v="auto"`` chooses σv automatically.
    jobs : int or None, optional
        Local worker processes (default: the CPU count; 1 runs in this process).
    scheduler : str or None, optional
        ``"tcp://HOST:PORT"`` of a Dask scheduler to run on instead (the ``dask`` extra).
    force : bool, optional
        Retime every file, even when its output is newer than it (default: keep those).
    progress : bool, optional
        Show a progress bar on stderr.
    summary : str, Path or None, optional
        Where to write the JSON summary (default ``OUTDIR/holdframe-batch.json``).

    Returns
    -------
    holdframe.batch.BatchSummary
        ``.files``: per file ``input``, ``output``, ``status`` (``"retimed"``, ``"kept"``,
        ``"failed"``), ``seconds``, ``error`` and ``figures``; ``.failed``; ``.counts``.
        A file that fails does not raise: it is in ``.failed`` with its one-line error.

    Examples
    --------
    >>> import holdframe, tempfile
    >>> from holdframe.resources import asset
    >>> out = tempfile.mkdtemp()
    >>> run = holdframe.batch([asset("examples/stroke.json")], out, fps=24, jobs=1)
    >>> run.counts
    {'retimed': 1, 'kept': 0, 'failed': 0}
    """
    import importlib
    import os

    from holdframe.core.errors import HoldframeError

    # the module (``holdframe.batch`` is this function until the module is imported)
    batching = importlib.import_module("holdframe.batch")

    if batching.in_starting_worker():
        # a script without ``if __name__ == "__main__":`` runs again in each worker process
        # as it starts (Python's multiprocessing imports it there): its call does nothing
        # there, so the workers start and the script's own run goes on (it failed every file)
        return batching.BatchSummary([], str(outdir), [], 0, None, 0.0)
    if isinstance(inputs, str | bytes | os.PathLike):
        inputs = [inputs]
    if not isinstance(inputs, list | tuple):
        raise HoldframeError(
            f"inputs: must be a file or folder name, or a list of them, got {inputs!r:.40}"
        )
    inputs = [args.path(name, f"inputs[{i}]") for i, name in enumerate(inputs)]
    outdir = args.path(outdir, "outdir")
    if summary is not None:
        summary = args.path(summary, "summary")
    for name, value in (("force", force), ("progress", progress)):
        if not isinstance(value, bool):
            raise HoldframeError(f"{name}: must be True or False, got {value!r:.40}")
    if isinstance(jobs, bool) or not (jobs is None or (isinstance(jobs, int) and jobs >= 1)):
        raise HoldframeError(f"jobs: must be a whole number ≥ 1, got {jobs!r:.40}")
    if scheduler is not None and not isinstance(scheduler, str):
        raise HoldframeError(f"scheduler: must be a tcp://HOST:PORT address, got {scheduler!r:.30}")
    batching.check_scheduler(scheduler)
    options = batching.retime_options(
        format, fps, sigma_s, sigma_v, passes, strength, ease, exaggeration, accent, ends
    )
    batching.check_options(options)
    batching.check_rate(format, fps)
    if os.path.exists(outdir) and not os.path.isdir(outdir):
        raise HoldframeError(f"{outdir}: is not a folder")
    jobs_list = batching.plan(inputs, outdir, format)
    summary = summary or os.path.join(outdir, batching.SUMMARY_NAME)
    batching.refuse_summary_over_files(summary, jobs_list)  # (it replaced an input)
    os.makedirs(outdir, exist_ok=True)
    bar = batching.Progress(len(jobs_list)) if progress else None
    result = batching.run(
        jobs_list,
        options,
        workers=jobs or os.cpu_count() or 1,
        scheduler=scheduler,
        force=force,
        on_result=bar.update if bar else None,
        outdir=str(outdir),
        on_interrupted=lambda done: batching.write_summary(done, summary),
        made_with=batching.last_options(outdir, summary),
    )
    batching.write_summary(result, summary)
    return result


# -- performance timing (issue 19) ----------------------------------------------------------------


@dataclass(frozen=True)
class Performed:
    """A motion timed by a performance, as arrays.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Output times, seconds: the take's (scaled by the capture speed), from the motion's
        start, with one more wherever the motion passes one of its own samples (or frames
        at ``fps``).
    points : ndarray, shape (N, D)
        The pose at each time: every one an original pose, on the motion's path.
    source_t : ndarray, shape (N,)
        The original time (seconds) whose pose is shown at each time; non-decreasing.
    capture : Capture or None
        For a capture: the capture played with the performance's timing (same hierarchy and
        frame rate). None otherwise.
    """

    t: FloatArray
    points: FloatArray
    source_t: FloatArray
    capture: Capture | None = None


@args.checked
def perform(
    t: ArrayLike | Capture,
    points: ArrayLike | None = None,
    *,
    take_t: ArrayLike,
    take_points: ArrayLike,
    speed: float = 1.0,
    pressure: ArrayLike | None = None,
    emphasis: float = 0.0,
    fps: float | None = None,
) -> Performed:
    """Time a motion by acting it out (performance timing, Terra & Metoyer 2004).

    The take — a timed path dragged roughly along the motion's path — gives the motion its
    timing: its progress along the path (projected, never backwards; where it rests, a hold)
    becomes the motion's, and every pose stays an original pose on the path.

    Parameters
    ----------
    t, points : array_like, or a Capture and no points
        The motion, as for `retime` (seconds; space units). Its path is its first two
        coordinates, or a capture's root in the ground plane (x, z).
    take_t : array_like, shape (M,)
        The take's times, seconds, strictly increasing.
    take_points : array_like, shape (M, 2)
        The take's (x, y) points, in the motion's space units, drawn roughly along its path
        from its start to its end.
    speed : float, optional
        The capture speed the take was made at (0.25, 0.5, 1, 2 or 4): a take dragged at
        0.25 of real time plays four times faster.
    pressure : array_like or None, optional
        Pen pressure per take sample (0–1), for ``emphasis``.
    emphasis : float, optional
        Pauses lengthened by up to this many times where the pen pressed harder (0: off).
    fps : float or None, optional
        Sample the result at exactly ``fps`` frames per second.

    Returns
    -------
    Performed
        Output times, poses and source times (and, for a capture, the performed capture).

    Raises
    ------
    holdframe.HoldframeError
        With a one-line message: a take not drawn along the path, a speed not offered, any
        odd argument.

    Examples
    --------
    >>> import numpy as np, holdframe
    >>> t = np.linspace(0.0, 1.0, 101)
    >>> path = np.c_[100 + 300 * t, 200 + 0 * t]
    >>> take_t = np.linspace(0.0, 2.0, 201)
    >>> take = np.c_[100 + 300 * np.minimum(take_t, 1.0), 202 + 0 * take_t]  # then it rests
    >>> out = holdframe.perform(t, path, take_t=take_t, take_points=take)
    >>> float(out.t[-1]), bool(np.allclose(out.points[:, 1], 200.0))
    (2.0, True)
    """
    t, points, capture = _motion(t, points)
    take = Trajectory(args.times(take_t, "take_t"), args.poses(take_points, "take_points"))
    speed = args.number(speed, "speed")
    emphasis = args.number(emphasis, "emphasis")
    fps = args.frame_rate(fps)
    if pressure is not None:
        pressure = args.pressure(pressure, len(take.t))
    from holdframe.core.perform import performance, performed_motion, with_corners
    from holdframe.motion import Motion

    traj = Trajectory(t, points, field="input")
    motion = Motion.from_bvh(capture) if capture is not None else Motion(traj, "sketch")
    perf = performance(motion, take, speed, pressure, emphasis)
    performed = None
    if capture is not None:
        performed = _capture(performed_motion(motion, perf).bvh)
        times = performed.t
    else:
        times, source = with_corners(perf, traj.t)
    if fps is not None:
        from holdframe.core.trajectory import frame_times as exact_frame_times

        times = exact_frame_times(float(times[0]), float(times[-1]), fps)
    source = perf.warp(times) if capture is not None or fps is not None else source
    return Performed(np.asarray(times, dtype=float), traj.at(source), source, performed)
