"""The animation bilateral filter and the methods it is compared with, behind one interface.

    animation-bilateral  Eq. (2)–(3): a bilateral filter over time; every pose stays on the path.
    image-bilateral      Eq. (1) on the poses: slows at extremes too, but moves poses off the path.
    keyframe-ease        find the extreme poses, ease every segment between them (cosine or
                         cubic Bézier ease-in-out), as keyframe systems and time-warping do.
    cartoon              the cartoon animation filter (Wang et al. 2006), x − A·σ²·(x ⊛ G″σ):
                         anticipation and follow-through, which change the path.

Each method takes a trajectory and a dict of parameters and returns a `MethodResult`, which can
be evaluated at any time (for the player) and measured with the same figures.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from holdframe.core.bilateral import (
    DEFAULT_EASE,
    MAX_EASE,
    MAX_PASSES,
    MAX_STRENGTH,
    FilterParams,
    auto_sigma_v,
    bilateral_values,
    grid_step,
    pairs_kept,
    retime,
    uniform_grid,
)
from holdframe.core.errors import HoldframeError
from holdframe.core.limits import (
    ACCENT_DEFAULT,
    ACCENT_MAX,
    ACCENT_MIN,
    ENDS_CHOICES,
    ENDS_DEFAULT,
    EXAGGERATION_DEFAULT,
    EXAGGERATION_MAX,
    EXAGGERATION_MIN,
    SIGMA_S_MAX,
    SIGMA_S_MIN,
    SIGMA_V_MAX,
    SIGMA_V_MIN,
)
from holdframe.core.pair_cache import grid_distances
from holdframe.core.params import Param, validate_params
from holdframe.core.trajectory import FloatArray, ResampledTrajectory, Trajectory

if TYPE_CHECKING:
    from holdframe.core.metrics import TimingFigures, TimingReference


@dataclass(frozen=True)
class Method:
    """One retiming method: its name and labels, its parameters (the panel builds its controls
    and the CLI its options from them), whether it is a pure retiming, and how it runs.

    Attributes:
        run: ``run(traj, values) -> MethodResult`` with ``values`` validated (every parameter
            present); see `_from_warp` (a retiming) and `_from_poses` (new poses).
    """

    name: str
    label: str
    description: str
    params: tuple[Param, ...]
    retimes: bool  # True when every output pose is an original pose (a pure retiming)
    run: Callable[[Trajectory, dict[str, Any]], MethodResult] | None = field(
        default=None, compare=False, repr=False
    )

    def defaults(self) -> dict[str, Any]:
        return {p.key: p.default for p in self.params}

    def validate(self, values: dict[str, Any]) -> dict[str, Any]:
        """Defaults filled in, unknown keys refused, each value checked against its range."""
        return validate_params(self.name, self.params, values)


SIGMA_S = Param("sigma_s", "Hold reach σs", "s", 0.15, SIGMA_S_MIN, SIGMA_S_MAX, 0.005, 3)
SIGMA_V = Param(
    "sigma_v", "Same pose σv", "space", None, SIGMA_V_MIN, SIGMA_V_MAX, 0.5, 4, auto=True
)
EASE = Param("ease", "Ease", "s", DEFAULT_EASE, 0.0, MAX_EASE, 0.005, 3)
#: Cartoon timing (`core.shaping`): how strong, accents on turns, and how the motion ends.
EXAGGERATION = Param(
    "exaggeration",
    "Exaggeration",
    "",
    EXAGGERATION_DEFAULT,
    EXAGGERATION_MIN,
    EXAGGERATION_MAX,
    0.05,
    2,
)
ACCENT = Param("accent", "Accent on turns", "", ACCENT_DEFAULT, ACCENT_MIN, ACCENT_MAX, 0.05, 2)
ENDS = Param("ends", "Ends", "", ENDS_DEFAULT, choices=ENDS_CHOICES)

# -- the methods' runners (each is its Method's ``run``) ------------------------------------


def _run_animation_bilateral(traj: Trajectory, p: dict[str, Any]) -> MethodResult:
    result = retime(traj, filter_params(p))
    used = {**p, "sigma_v": result.params.sigma_v}
    return MethodResult(
        "animation-bilateral",
        traj,
        result.retimed,
        result.source_t,
        result.grid_t,
        result.grid_warp,
        params=used,
    )


def _run_image_bilateral(traj: Trajectory, p: dict[str, Any]) -> MethodResult:
    sigma_s = p["sigma_s"]
    sigma_v = p["sigma_v"] if p["sigma_v"] is not None else auto_sigma_v(traj, sigma_s)
    grid = uniform_grid(traj, grid_step(traj, sigma_s))
    cached = grid_distances(traj, grid)  # poses and pair distances kept per motion
    h = float(grid[1] - grid[0])
    out = bilateral_values(cached.poses, cached.poses, h, sigma_s, sigma_v, cached)
    return _from_poses("image-bilateral", traj, grid, out, {**p, "sigma_v": sigma_v})


def _run_keyframe_ease(traj: Trajectory, p: dict[str, Any]) -> MethodResult:
    from holdframe.core.metrics import extreme_times

    keys = extreme_times(traj)
    grid = uniform_grid(traj, grid_step(traj, 12 / 120))  # at least 120 per second
    seg = np.clip(np.searchsorted(keys, grid, side="right") - 1, 0, len(keys) - 2)
    a, b = keys[seg], keys[seg + 1]
    eased = a + (b - a) * ease_curve((grid - a) / np.maximum(b - a, 1e-12), p["curve"])
    warp = grid + p["strength"] * (eased - grid)
    warp[0], warp[-1] = traj.start, traj.end
    params = {**p, "keys": keys.tolist()}
    return _from_warp("keyframe-ease", traj, grid, np.maximum.accumulate(warp), params)


def _run_cartoon(traj: Trajectory, p: dict[str, Any]) -> MethodResult:
    from scipy.ndimage import gaussian_filter1d

    sigma, amount = p["sigma"], p["amount"]
    grid = uniform_grid(traj, grid_step(traj, sigma))
    h = float(grid[1] - grid[0])
    poses = traj.at(grid)
    # σ²·(x ⊛ G″σ) is dimensionless in time, so A means the same at any frame rate. A kernel far
    # longer than the motion is cut at the motion's length (it is flat there anyway).
    width = sigma / h
    truncate = min(4.0, max(len(grid) / width, 1e-3))
    second = (
        gaussian_filter1d(poses, width, axis=0, order=2, mode="nearest", truncate=truncate) / h**2
    )
    return _from_poses("cartoon", traj, grid, poses - amount * sigma**2 * second, p)


METHODS: dict[str, Method] = {
    m.name: m
    for m in (
        Method(
            "animation-bilateral",
            "Animation bilateral filter",
            "Kwon & Lee 2011: re-times the motion; every pose stays on the drawn path.",
            (
                SIGMA_S,
                SIGMA_V,
                Param("passes", "Passes", "", 1, 1, MAX_PASSES, 1, 0, integer=True),
                Param("strength", "Strength", "", 1.0, 0.0, MAX_STRENGTH, 0.05, 2),
                EASE,
                EXAGGERATION,
                ACCENT,
                ENDS,
            ),
            retimes=True,
            run=_run_animation_bilateral,
        ),
        Method(
            "image-bilateral",
            "Image bilateral filter (Eq. 1)",
            "Averages the poses themselves: slows at extremes, but poses leave the path.",
            (SIGMA_S, SIGMA_V),
            retimes=False,
            run=_run_image_bilateral,
        ),
        Method(
            "keyframe-ease",
            "Keyframe ease",
            "Finds the extreme poses and eases in and out of each one with a timing curve.",
            (
                Param("curve", "Timing curve", "", "cosine", choices=("cosine", "cubic")),
                Param("strength", "Strength", "", 1.0, 0.0, 1.0, 0.05, 2),
            ),
            retimes=True,
            run=_run_keyframe_ease,
        ),
        Method(
            "cartoon",
            "Cartoon animation filter",
            "Wang et al. 2006: x − A·(x ⊛ LoG) adds anticipation and follow-through.",
            (
                Param("sigma", "Kernel width σ", "s", 0.1, 0.01, 1.0, 0.005, 3),
                Param("amount", "Amount A", "", 1.0, 0.0, 5.0, 0.05, 2),
            ),
            retimes=False,
            run=_run_cartoon,
        ),
    )
}


def method(name: str) -> Method:
    """The method named ``name``; `HoldframeError` for any other value (a list, a number…)."""
    if not isinstance(name, str):
        raise HoldframeError(f"method: must be a method name (text), got {type(name).__name__}")
    try:
        return METHODS[name]
    except KeyError:
        raise HoldframeError(f"unknown method {name!r}; choose from {', '.join(METHODS)}") from None


@dataclass(frozen=True)
class MethodResult:
    """One method's output on one motion.

    Attributes:
        name: the method's name.
        original: the input motion.
        motion: the output at the original sample times.
        source_t: for retiming methods, t'(t) at the original times, else None.
        grid_t: the fine uniform grid (seconds) the method ran on.
        grid_warp: for retiming methods, t' on that grid; the output is then x(t') of the
            original, so no poses are stored for it.
        grid_motion: for methods that make new poses, the output on that grid.
        params: the parameters used (automatic values resolved).
    """

    name: str
    original: Trajectory
    motion: Trajectory
    source_t: FloatArray | None
    grid_t: FloatArray
    grid_warp: FloatArray | None = None
    grid_motion: Trajectory | None = None
    params: dict[str, Any] = field(default_factory=dict)

    @property
    def start(self) -> float:
        """First output time, seconds."""
        return float(self.grid_t[0])

    @property
    def end(self) -> float:
        """Last output time, seconds: the original's for a method, later or earlier once a
        timing edit has lengthened or shortened the shot (`core.timing`)."""
        return float(self.grid_t[-1])

    @property
    def grid(self) -> Trajectory:
        """The output on the method's grid (derived from the warp for a retiming)."""
        if self.grid_motion is not None:
            return self.grid_motion
        return Trajectory(self.grid_t, self.original.at(self.grid_warp), field="result")

    def at(self, times: ArrayLike) -> FloatArray:
        """Output poses at any times (seconds), shape (M, D)."""
        warp = self.warp(times)
        if warp is not None:
            return self.original.at(warp)
        return self.grid_motion.at(times)

    def warp(self, times: ArrayLike) -> FloatArray | None:
        """t'(t) at any times for a retiming method, else None."""
        if self.grid_warp is None:
            return None
        return np.interp(np.atleast_1d(np.asarray(times, dtype=float)), self.grid_t, self.grid_warp)


def _from_warp(
    name: str, traj: Trajectory, grid: FloatArray, warp: FloatArray, params
) -> MethodResult:
    source_t = np.interp(traj.t, grid, warp)
    motion = ResampledTrajectory(traj.t, traj, source_t)  # poses computed when first read
    return MethodResult(name, traj, motion, source_t, grid, warp, params=params)


def _from_poses(name: str, traj: Trajectory, grid: FloatArray, poses: FloatArray, params):
    on_grid = Trajectory(grid, poses, field="result")
    motion = Trajectory(traj.t, on_grid.at(traj.t), field="result")
    return MethodResult(name, traj, motion, None, grid, grid_motion=on_grid, params=params)


def ease_curve(u: FloatArray, curve: str) -> FloatArray:
    """An ease-in-out timing curve on [0, 1]: 'cosine' or 'cubic' (Bézier 0.42, 0, 0.58, 1)."""
    u = np.clip(u, 0.0, 1.0)
    if curve == "cosine":
        return 0.5 - 0.5 * np.cos(np.pi * u)
    # cubic Bézier with control points (0.42, 0) and (0.58, 1), as CSS "ease-in-out": solve
    # x(s) = u for s on a dense table (x is monotone), then evaluate y(s)
    s = np.linspace(0.0, 1.0, 2049)
    x = 3 * (1 - s) ** 2 * s * 0.42 + 3 * (1 - s) * s**2 * 0.58 + s**3
    y = 3 * (1 - s) * s**2 + s**3
    return np.interp(u, x, y)


def filter_params(values: dict[str, Any]) -> FilterParams:
    """The animation bilateral filter's `FilterParams` from its validated settings."""
    return FilterParams(
        values["sigma_s"],
        values["sigma_v"],
        values["passes"],
        values["strength"],
        values["ease"],
        values["exaggeration"],
        values["accent"],
        values["ends"],
    )


def fresh_work(name: str, traj: Trajectory, values: dict[str, Any] | None = None) -> int:
    """How much `run_method` would compute from scratch: samples × pose values × passes that
    find nothing kept per motion (`core.pair_cache`). A measure of its time for the editor,
    which runs larger work off the GUI thread.

    The animation bilateral filter's first pass costs nothing here when its pair distances are
    kept (a σs or σv change); each further pass re-measures every pair. The other methods
    count one pass over the motion.
    """
    p = method(name).validate(values or {})
    size = len(traj) * traj.dim
    if name == "animation-bilateral":
        params = filter_params(p)
        return size * (p["passes"] - 1 + (0 if pairs_kept(traj, params) else 1))
    return size


def run_method(name: str, traj: Trajectory, values: dict[str, Any] | None = None) -> MethodResult:
    """Run method ``name`` on ``traj`` with parameter ``values`` (defaults for missing ones)."""
    spec = method(name)
    return spec.run(traj, spec.validate(values or {}))


def compare(
    traj: Trajectory,
    settings: dict[str, dict[str, Any]] | None = None,
    reference: TimingReference | None = None,
) -> dict[str, tuple[MethodResult, TimingFigures]]:
    """Every method on one motion with ``settings[name]`` (defaults otherwise), measured alike
    (``reference``: the original's figures, measured here when not given).

    Distances from the path are measured for every method, the pure retimings included.
    """
    return {name: pair for name, *pair in compare_each(traj, settings, reference)}


def compare_one(
    traj: Trajectory,
    name: str,
    settings: dict[str, Any] | None = None,
    reference: TimingReference | None = None,
) -> tuple[MethodResult, TimingFigures]:
    """Run method ``name`` on ``traj`` and measure its result (``reference``: the original's
    figures, measured here when not given)."""
    from holdframe.core.metrics import timing_figures, timing_reference

    reference = reference or timing_reference(traj)
    result = run_method(name, traj, settings)
    return result, timing_figures(traj, result.motion, result.source_t, reference=reference)


@dataclass(frozen=True)
class MethodSummary:
    """One method's result as a comparison shows it, small enough to hand between processes.

    Attributes:
        name: the method's name.
        params: the parameters used (automatic values resolved).
        t: the output's sample times, seconds.
        columns: the shown coordinates of the output at those times, by pose column.
        figures: the result's timing figures.
    """

    name: str
    params: dict[str, Any]
    t: FloatArray
    columns: dict[int, FloatArray]
    figures: TimingFigures


def compare_summary(
    traj: Trajectory,
    name: str,
    columns: tuple[int, ...],
    settings: dict[str, Any] | None = None,
    reference: TimingReference | None = None,
) -> MethodSummary:
    """`compare_one`, keeping of the result only its pose ``columns`` and its figures.

    A comparison in a worker process hands back this, not the result: a capture's result is
    tens of MB, and unpickling it holds the receiving process's interpreter lock throughout.
    """
    result, figures = compare_one(traj, name, settings, reference)
    return summary_of(name, result, figures, columns)


def summary_of(
    name: str, result: MethodResult, figures: TimingFigures, columns: tuple[int, ...]
) -> MethodSummary:
    """The `MethodSummary` of method ``name``'s ``result`` and its ``figures``."""
    motion = result.motion
    shown = {c: np.array(motion.column(c)) for c in columns}
    return MethodSummary(name, dict(result.params), np.array(motion.t), shown, figures)


def compare_each(
    traj: Trajectory,
    settings: dict[str, dict[str, Any]] | None = None,
    reference: TimingReference | None = None,
) -> Iterator[tuple[str, MethodResult, TimingFigures]]:
    """`compare` one method at a time: yields (name, result, figures) as each is measured."""
    settings = settings or {}
    from holdframe.core.metrics import timing_reference

    reference = reference or timing_reference(traj)
    for name in METHODS:
        result, figures = compare_one(traj, name, settings.get(name), reference)
        yield name, result, figures
