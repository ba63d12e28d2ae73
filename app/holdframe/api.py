"""The Python API for pipelines: ``import holdframe`` and call these with plain arrays.

Everything here is a thin, documented front of the core (numpy and scipy only, never Qt), so a
pipeline script pays no editor start-up.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from holdframe.core.trajectory import FloatArray, Trajectory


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
        The σv used, space units (resolved when it was automatic).
    """

    t: FloatArray
    points: FloatArray
    source_t: FloatArray
    sigma_v: float


def retime(
    t: ArrayLike,
    points: ArrayLike,
    *,
    sigma_s: float = 0.15,
    sigma_v: float | None = None,
    passes: int = 1,
    strength: float = 1.0,
    fps: float | None = None,
    **options: Any,
) -> Retimed:
    """Re-time a motion with the animation bilateral filter (Kwon & Lee 2011).

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times in seconds, strictly increasing, N ≥ 2 (irregular spacing is fine).
    points : array_like, shape (N, D) or (N,)
        The pose at each time: (x, y) in pixels for a sketch, any pose vector otherwise.
    sigma_s : float, optional
        How far in time a hold reaches, seconds (> 0).
    sigma_v : float or None, optional
        Which poses count as the same pose, space units (> 0); None chooses it from the data.
    passes : int, optional
        How many times the filter is applied (1–20); more passes hold more.
    strength : float, optional
        Blend α of the warp, t + α·(t' − t), 0–2.
    fps : float or None, optional
        Sample the result at exactly ``fps`` frames per second instead of at ``t``.
    **options
        Further `holdframe.core.bilateral.FilterParams` fields (e.g. ``ease`` in seconds).

    Returns
    -------
    Retimed
        Output times, poses and source times as numpy arrays.

    Raises
    ------
    holdframe.HoldframeError
        With a one-line message naming the bad argument or sample.

    Examples
    --------
    >>> import numpy as np, holdframe
    >>> t = np.linspace(0.0, 2.0, 241)
    >>> x = np.c_[100 * np.sin(np.pi * t), np.zeros_like(t)]
    >>> out = holdframe.retime(t, x, sigma_s=0.2)
    >>> bool(np.all(np.diff(out.source_t) >= 0)), out.points.shape
    (True, (241, 2))
    """
    from holdframe.core.bilateral import FilterParams
    from holdframe.core.bilateral import retime as run_filter

    traj = Trajectory(t, points, field="input")
    result = run_filter(traj, FilterParams(sigma_s, sigma_v, passes, strength, **options))
    if fps is None:
        times, source_t = traj.t, result.source_t
    else:
        times = frame_times(traj.start, traj.end, fps)
        source_t = result.warp(times)
    return Retimed(times, traj.at(source_t), source_t, float(result.params.sigma_v))


def frame_times(start: float, end: float, fps: float) -> FloatArray:
    """Frame times (seconds) every 1/``fps`` from ``start``; the last is the first ≥ ``end``."""
    from holdframe.core.trajectory import frame_times as exact_frame_times

    return exact_frame_times(start, end, fps)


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


def run(name: str, t: ArrayLike, points: ArrayLike, **params: Any) -> tuple[FloatArray, FloatArray]:
    """Run one method of the registry (see `methods`) and return its output poses.

    Parameters
    ----------
    name : str
        A method's name, e.g. ``"image-bilateral"`` or ``"keyframe-ease"``.
    t, points : array_like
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
    from holdframe.core.methods import run_method

    traj = Trajectory(t, points, field="input")
    result = run_method(name, traj, params)
    return np.asarray(result.motion.t), np.asarray(result.motion.points)


def read(path: str | Path, format: str | None = None) -> Any:
    """Read a motion file through the format table (`holdframe.io`).

    Parameters
    ----------
    path : str or Path
        A timed-path JSON file or a BVH capture (``"-"`` reads stdin, by content).
    format : str or None, optional
        A format name of the table (``"json"``, ``"bvh"``) instead of the suffix.

    Returns
    -------
    TimedPath or BVH
        A timed path: ``.original.t`` (s) and ``.original.points`` as arrays, ``.retimed``,
        ``.filter`` and the extra keys; a capture: the parsed hierarchy and frames.

    Examples
    --------
    >>> import holdframe
    >>> from holdframe.resources import asset
    >>> doc = holdframe.read(asset("examples/wave.json"))
    >>> doc.original.points.shape[1]
    2
    """
    from holdframe import io

    return io.read(path, format)


def write(
    path: str | Path,
    t: ArrayLike,
    points: ArrayLike,
    *,
    format: str | None = None,
    fps: float | None = None,
    sigma_s: float = 0.15,
    sigma_v: float | None = None,
    passes: int = 1,
    strength: float = 1.0,
    **options: Any,
) -> str:
    """Retime a motion and write it in any format of the table, atomically.

    Parameters
    ----------
    path : str or Path
        The output file; its suffix picks the format (``.json`` timed path, ``.lottie.json``,
        ``.svg``, ``.css``, ``.js``, ``.csv``, ``.frames.txt``, ``.gif``, ``.mp4``), or ``"-"``
        for stdout.
    t, points : array_like
        As for `retime` (seconds; space units).
    format : str or None, optional
        A format name (see ``holdframe.io.FORMATS``) instead of the suffix.
    fps : float or None, optional
        Frames per second of the frame exports and of ``retimed`` in a timed path.
    sigma_s, sigma_v, passes, strength, **options
        The filter's settings, as for `retime`.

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
    from holdframe import io
    from holdframe.core.bilateral import FilterParams
    from holdframe.core.bilateral import retime as run_filter

    traj = Trajectory(t, points, field="input")
    params = FilterParams(sigma_s, sigma_v, passes, strength, **options)
    result = run_filter(traj, params)
    export = io.Export(traj, result, fps, auto_sigma_v=sigma_v is None)
    return io.write(export, path, format).name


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
    sigma_s, sigma_v, passes, strength, ease : optional
        The filter's settings; None keeps each file's own (else the defaults);
        ``sigma_v="auto"`` chooses σv automatically.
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

    if isinstance(inputs, str | Path):
        inputs = [inputs]
    if isinstance(jobs, bool) or not (jobs is None or (isinstance(jobs, int) and jobs >= 1)):
        raise HoldframeError(f"jobs: must be a whole number ≥ 1, got {jobs!r:.40}")
    if scheduler is not None and not isinstance(scheduler, str):
        raise HoldframeError(f"scheduler: must be a tcp://HOST:PORT address, got {scheduler!r:.30}")
    options = batching.retime_options(format, fps, sigma_s, sigma_v, passes, strength, ease)
    batching.check_options(options)
    if os.path.exists(outdir) and not os.path.isdir(outdir):
        raise HoldframeError(f"{outdir}: is not a folder")
    jobs_list = batching.plan(inputs, outdir, format)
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
    )
    batching.write_summary(result, summary or os.path.join(outdir, batching.SUMMARY_NAME))
    return result
