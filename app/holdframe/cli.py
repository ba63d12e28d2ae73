"""The `holdframe` command: the editor, and headless subcommands for batch use.

    holdframe [FILE]                      open the editor (optionally on a .json or .bvh file)
    holdframe retime IN -o OUT [options]  retime a motion file (timed-path JSON or BVH)
    holdframe simulate SCENE -o OUT.json  record a rigid-body simulation (and retime it)
    holdframe compare IN -o REPORT.json   every method on one motion, measured alike
    holdframe batch IN... -o OUTDIR       retime many files (folders expanded), locally or on Dask

Bad input exits with status 2 and one line on stderr: ``holdframe: error: <what is wrong>``.
"""

from __future__ import annotations

import argparse
import contextlib
import math
import os
import signal
import sys
from collections.abc import Callable, Sequence
from dataclasses import replace
from typing import NoReturn

from holdframe import __version__
from holdframe.core.bilateral import DEFAULT_EASE, MAX_EASE, FilterParams
from holdframe.core.errors import HoldframeError
from holdframe.core.limits import (
    MAX_FPS,
    MAX_PASSES,
    MAX_STRENGTH,
    MIN_FPS,
    SIGMA_S_MAX,
    SIGMA_S_MIN,
    SIGMA_V_MAX,
    SIGMA_V_MIN,
)

PROG = "holdframe"


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are the one-line ``holdframe: error: …`` of every command."""

    def error(self, message: str) -> NoReturn:
        fail(message)


def fail(message: str) -> NoReturn:
    """Print the one-line error and exit with status 2 (also when stderr is closed or full)."""
    line = " ".join(f"{PROG}: error: {message}".split())  # one line, whatever the message
    with contextlib.suppress(Exception):  # a closed or full stderr must not change the status
        sys.stderr.write(line + "\n")
        sys.stderr.flush()
    sys.exit(2)


class Terminated(BaseException):
    """SIGTERM arrived: unwind like Ctrl+C, so temporaries are removed on the way out."""


def _number(
    whole: bool = False,
    positive: bool = False,
    minimum: float | None = None,
    maximum: float | None = None,
) -> Callable[[str], float]:
    """An argparse type: a finite number, optionally whole, positive or within [min, max]."""

    def parse(text: str) -> float:
        try:
            value = int(text) if whole else float(text)
        except ValueError:
            kind = "a whole number" if whole else "a number"
            raise argparse.ArgumentTypeError(f"must be {kind}, got {text!r}") from None
        if not math.isfinite(value):
            raise argparse.ArgumentTypeError(f"must be a finite number, got {text!r}")
        if positive and value <= 0:
            raise argparse.ArgumentTypeError(f"must be a positive number, got {text!r}")
        if (minimum is not None and value < minimum) or (maximum is not None and value > maximum):
            if minimum is None:
                raise argparse.ArgumentTypeError(f"must be at most {maximum:g}, got {text!r}")
            raise argparse.ArgumentTypeError(
                f"must be between {minimum:g} and {maximum:g}, got {text!r}"
            )
        return value

    return parse


_positive_float = _number(positive=True)
_finite_float = _number()
_passes = _number(whole=True, minimum=1, maximum=MAX_PASSES)
_strength = _number(minimum=0.0, maximum=MAX_STRENGTH)
_sigma_s = _number(minimum=SIGMA_S_MIN, maximum=SIGMA_S_MAX)
_fps = _number(minimum=MIN_FPS, maximum=MAX_FPS)
_sigma_v_number = _number(minimum=SIGMA_V_MIN, maximum=SIGMA_V_MAX)
_ease = _number(minimum=0.0, maximum=MAX_EASE)


def _sigma_v(text: str) -> float | None:
    if text.strip().lower() == "auto":
        return None
    return _sigma_v_number(text)


def add_filter_options(parser: argparse.ArgumentParser) -> None:
    """The animation bilateral filter's options, shared by every subcommand that retimes."""
    group = parser.add_argument_group("filter")
    group.add_argument(
        "--sigma-s",
        type=_sigma_s,
        metavar="S",
        help=f"temporal reach of a hold, {SIGMA_S_MIN:g} to {SIGMA_S_MAX:g} seconds "
        "(default: the file's, else 0.15)",
    )
    group.add_argument(
        "--sigma-v",
        type=_sigma_v,
        metavar="V|auto",
        default=argparse.SUPPRESS,
        help=f"pose similarity, {SIGMA_V_MIN:g} to {SIGMA_V_MAX:g} space units, or 'auto' = "
        "typical moving speed × 75 ms (default)",
    )
    group.add_argument(
        "--passes",
        type=_passes,
        metavar="N",
        help=f"apply the filter N times, 1 to {MAX_PASSES} (default 1)",
    )
    group.add_argument(
        "--strength",
        type=_strength,
        metavar="A",
        help="blend of the warp, 0 (none) to 1 (full) and up to 2 (default 1)",
    )
    group.add_argument(
        "--ease",
        type=_ease,
        metavar="S",
        help=f"how long the motion slows into and out of a hold, seconds, 0 to {MAX_EASE:g} "
        f"(default: the file's, else {DEFAULT_EASE:g}; 0 is the paper's filter without the ease)",
    )


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog=PROG,
        description="Slow-in and slow-out for sketched motion (animation bilateral filter).",
    )
    parser.add_argument("--version", action="version", version=f"{PROG} {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    edit = sub.add_parser("edit", help="open the editor (the default without a command)")
    edit.add_argument("file", nargs="?", help="a timed-path JSON file to open")

    retime = sub.add_parser(
        "retime",
        help="retime a motion file",
        description="Read the 'original' motion of IN, retime it, and write OUT in the format "
        "its suffix (or --format) names: a timed path with 'original', 'retimed' (with "
        "'source_t') and 'filter', BVH, or an export (Lottie, SVG, CSS, WAAPI, CSV, frame list, "
        "GIF, MP4). '-' is stdin or stdout.",
    )
    retime.add_argument(
        "input", metavar="IN", help="timed-path JSON or BVH motion capture, or - for stdin"
    )
    retime.add_argument(
        "-o",
        "--output",
        metavar="OUT",
        required=True,
        help="output file, or - for stdout; its suffix chooses the format (see --format); a BVH "
        "input writes BVH unless OUT ends in another format's suffix",
    )
    retime.add_argument(
        "--format",
        metavar="NAME",
        help="write in this format whatever OUT's suffix: "
        + ", ".join(io_format_names())
        + " (see README, Formats)",
    )
    add_filter_options(retime)
    retime.add_argument(
        "--fps",
        type=_fps,
        metavar="F",
        help="sample the retimed motion at exactly F frames per second (BVH: the new frame rate)",
    )

    from holdframe.sources.physics import COMMON, SCENES

    simulate = sub.add_parser(
        "simulate",
        help="record a rigid-body simulation",
        description="Simulate a scene with the pymunk physics engine and write the body's "
        "motion (x, y, angle · L) as a timed path, retimed with the filter options.",
    )
    simulate.add_argument("scene", metavar="SCENE", nargs="?", help="scene name (see --list)")
    simulate.add_argument("--list", action="store_true", help="list the scenes and exit")
    simulate.add_argument("-o", "--output", metavar="OUT", help="output file, or - for stdout")
    seen: set[str] = set()
    for spec in [*SCENES.values()]:
        for p in spec.params + COMMON:
            if p.key in seen:
                continue
            seen.add(p.key)
            simulate.add_argument(
                "--" + p.key.replace("_", "-"),
                type=_finite_float,
                metavar="X",
                help=f"scene parameter, {p.unit}" if p.unit else "scene parameter",
            )
    simulate.add_argument("--no-retime", action="store_true", help="write only the original motion")
    add_filter_options(simulate)

    compare = sub.add_parser(
        "compare",
        help="compare the retiming methods on one motion",
        description="Run every method on IN and write their figures, measured the same way: "
        "largest distance from the original path, share of time near extreme poses, peak "
        "speed, whether time ever runs backwards, speed at hold edges and speed spikes.",
    )
    compare.add_argument("input", metavar="IN", help="timed-path JSON or BVH, or - for stdin")
    compare.add_argument("-o", "--output", metavar="OUT", required=True, help="report JSON")
    compare.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="METHOD.KEY=VALUE",
        help="a method's parameter, e.g. --set cartoon.amount=2 (repeatable)",
    )
    _add_batch_parser(sub)
    return parser


def _add_batch_parser(sub) -> None:
    batch = sub.add_parser(
        "batch",
        help="retime many motion files",
        description="Retime every IN (folders: their .json and .bvh files, recursively) into "
        "OUTDIR, each exactly as 'holdframe retime' would, on a local pool of processes or a "
        "Dask cluster. An output newer than its input is kept (rerun to resume). A file that "
        "fails is one line on stderr naming it while the others go on; the exit status is 1 "
        "when any failed. Writes a JSON summary (per file: status, seconds, figures).",
    )
    batch.add_argument("inputs", metavar="IN", nargs="+", help="motion files or folders")
    batch.add_argument("-o", "--output", metavar="OUTDIR", required=True, help="output folder")
    batch.add_argument(
        "--format",
        metavar="NAME",
        help="write every output in this format (default: a BVH stays BVH, a timed path JSON)",
    )
    batch.add_argument(
        "--fps", type=_fps, metavar="F", help="sample each retimed motion at exactly F fps"
    )
    add_filter_options(batch)
    batch.add_argument(
        "--jobs",
        type=_number(whole=True, minimum=1, maximum=1024),
        metavar="N",
        help="local worker processes (default: the CPU count)",
    )
    batch.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run on the Dask cluster whose scheduler is at ADDRESS (tcp://HOST:PORT; needs "
        "the 'dask' extra; every worker must have holdframe and see the paths)",
    )
    batch.add_argument(
        "--force", action="store_true", help="retime every file, even when its output is newer"
    )
    batch.add_argument(
        "--summary",
        metavar="FILE",
        help="where the JSON summary goes (default OUTDIR/holdframe-batch.json; - for stdout)",
    )
    progress = batch.add_mutually_exclusive_group()
    progress.add_argument(
        "--progress",
        dest="progress",
        action="store_true",
        default=None,
        help="show a progress bar on stderr (the default when stderr is a terminal)",
    )
    progress.add_argument(
        "--no-progress", dest="progress", action="store_false", help="no progress bar"
    )


def cmd_batch(args: argparse.Namespace) -> int:
    """Retime every input into OUTDIR (see holdframe.batch); exit 1 when any file failed."""
    import importlib

    batch = importlib.import_module("holdframe.batch")  # the module, not the API function

    outdir = args.output
    if os.path.exists(outdir) and not os.path.isdir(outdir):
        fail(f"{outdir}: is not a folder (-o names the output folder)")
    jobs = batch.plan(args.inputs, outdir, args.format)
    sigma_v = getattr(args, "sigma_v", ...)
    options = batch.retime_options(
        args.format,
        args.fps,
        args.sigma_s,
        None if sigma_v is ... else ("auto" if sigma_v is None else sigma_v),
        args.passes,
        args.strength,
        args.ease,
    )
    show = sys.stderr.isatty() if args.progress is None else args.progress
    bar = batch.Progress(len(jobs)) if show else None

    def report(result) -> None:
        if result.status == batch.FAILED:
            message = result.error.removeprefix(f"{PROG}: error: ")
            if bar is not None:
                _stderr_line("")
            _stderr_line(f"{PROG}: failed: {result.input}: {message}")
        if bar is not None:
            bar.update(result)

    try:
        os.makedirs(outdir, exist_ok=True)
    except OSError as exc:
        fail(f"{outdir}: cannot make the folder ({exc.strerror or exc})")
    summary = batch.run(
        jobs,
        options,
        workers=args.jobs or os.cpu_count() or 1,
        scheduler=args.scheduler,
        force=args.force,
        on_result=report,
        outdir=outdir,
    )
    batch.write_summary(summary, args.summary or os.path.join(outdir, batch.SUMMARY_NAME))
    return 1 if summary.failed else 0


def params_from_args(args: argparse.Namespace, base: FilterParams | None) -> FilterParams:
    """Filter parameters from the command line, falling back to ``base`` (a file's settings)."""
    base = base or FilterParams()
    return FilterParams(
        sigma_s=args.sigma_s if args.sigma_s is not None else base.sigma_s,
        sigma_v=args.sigma_v if hasattr(args, "sigma_v") else base.sigma_v,
        passes=args.passes if args.passes is not None else base.passes,
        strength=args.strength if args.strength is not None else base.strength,
        ease=args.ease if args.ease is not None else base.ease,
    )


def io_format_names() -> list[str]:
    """The names in the format table (holdframe.io), for --help."""
    from holdframe import io

    return list(io.FORMATS)


def _read_motion(path: str):  # -> TimedPath | BVH
    """Read IN as a timed path or a BVH capture, by its name or, for stdin, its contents."""
    from holdframe import io

    return io.read(path)


def _same_file(a: str, b: str) -> bool:
    """True when paths ``a`` and ``b`` name one existing file (links followed)."""
    if "-" in (a, b):
        return False
    try:
        return os.path.samefile(a, b)
    except (OSError, ValueError):
        return False


def cmd_retime(args: argparse.Namespace) -> int:
    """Retime IN and write OUT in the format the table (holdframe.io) picks for it."""
    from holdframe import io
    from holdframe.core.bilateral import retime
    from holdframe.core.timed_path import check_output_budget
    from holdframe.core.trajectory import frame_times
    from holdframe.sources.bvh import BVH, bvh_trajectory

    doc = _read_motion(args.input)
    mocap = isinstance(doc, BVH)
    fmt = io.writer_for(args.output, args.format, default="bvh" if mocap else "json")
    if fmt.name != "json" and _same_file(args.input, args.output):
        # only a timed path keeps the original beside the result
        fail(
            f"{args.output}: is IN; writing {fmt.name} there would replace the original "
            f"{'capture' if mocap else 'motion'} (write to another file, or to a .json, which "
            "keeps both)"
        )
    if mocap:
        if args.fps is not None:  # the frame budget, before any work
            frame_times(0.0, doc.duration, args.fps, max(doc.channel_count, 3 * len(doc.joints)))
        params = params_from_args(args, None)
        motion = bvh_trajectory(doc)
        result = retime(motion, params)
        from holdframe.motion import MOCAP

        export = io.Export(motion, result, args.fps, MOCAP.units, bvh=doc)
    else:
        from holdframe.core.timing import TIMING_KEY, timed_result, timing_from_json, timing_json

        edits, chart_fps = timing_from_json(doc.extra.get(TIMING_KEY))
        params = params_from_args(args, doc.filter)
        check_output_budget(doc.original, True, args.fps)  # before any work
        result = retime(doc.original, params)
        if TIMING_KEY in doc.extra:  # the file's hold weights, inserted holds and pins apply too
            from holdframe.core.metrics import extreme_times

            extremes = extreme_times(doc.original)
            result, _ = timed_result(result, edits, extremes=extremes, fps=chart_fps)
            doc = replace(doc, extra={**doc.extra, TIMING_KEY: timing_json(edits, chart_fps)})
        export = io.export_of(doc, result, args.fps)
    export = replace(export, auto_sigma_v=params.sigma_v is None)
    fmt.write(export, args.output)
    return 0


def cmd_simulate(args: argparse.Namespace) -> int:
    from holdframe.core.bilateral import retime
    from holdframe.core.timed_path import save_timed_path, timed_path_json
    from holdframe.motion import RIGID
    from holdframe.sources.physics import COMMON, SCENES, rigid_body_info, scene, simulate

    if args.list:
        for spec in SCENES.values():
            print(f"{spec.name:10s} {spec.description}")
            for p in spec.params + COMMON:
                unit = f" {p.unit}" if p.unit else ""
                print(
                    f"{'':10s}   --{p.key.replace('_', '-'):12s} {p.label}, {p.minimum:g} to "
                    f"{p.maximum:g}{unit} (default {p.default:g})"
                )
        return 0
    if not args.scene:
        fail("simulate: name a SCENE (see holdframe simulate --list)")
    if not args.output:
        fail("simulate: -o OUT is required")
    spec = scene(args.scene)
    values = {}
    for p in spec.params + COMMON:
        value = getattr(args, p.key)
        if value is not None:
            values[p.key] = value
    for key in {p.key for s in SCENES.values() for p in s.params} - set(values):
        if getattr(args, key, None) is not None:
            fail(f"simulate: scene {spec.name!r} has no option --{key.replace('_', '-')}")
    sim = simulate(spec.name, values)
    motion = sim.trajectory()
    params = params_from_args(args, None)
    result = None if args.no_retime else retime(motion, params)
    data = timed_path_json(
        motion,
        result,
        auto_sigma_v=params.sigma_v is None,
        units=RIGID.units,
        extra={RIGID.extra_key: rigid_body_info(sim)},
    )
    save_timed_path(args.output, data)
    return 0


def cmd_compare(args: argparse.Namespace) -> int:
    import json

    from holdframe.core.methods import compare, method
    from holdframe.core.timed_path import write_text_atomic
    from holdframe.sources.bvh import BVH, bvh_trajectory

    settings: dict[str, dict[str, object]] = {}
    for item in args.set:
        name, _, rest = item.partition(".")
        key, eq, value = rest.partition("=")
        if not (name and key and eq):
            fail(f"--set {item!r}: expected METHOD.KEY=VALUE")
        spec = method(name)
        param = next((p for p in spec.params if p.key == key), None)
        if param is None:
            fail(f"--set {item!r}: {name} has no parameter {key!r}")
        if param.choices:
            parsed: object = value
        elif param.auto and value.lower() == "auto":
            parsed = None
        else:
            try:
                parsed = float(value)
            except ValueError:
                fail(f"--set {item!r}: {value!r} is not a number")
        settings.setdefault(name, {})[key] = parsed
    doc = _read_motion(args.input)
    motion = bvh_trajectory(doc) if isinstance(doc, BVH) else doc.original
    report = compare(motion, settings)
    data = {
        "format": "holdframe.comparison",
        "version": 1,
        "input": "stdin" if args.input == "-" else args.input,
        "samples": len(motion),
        "duration": motion.duration,
        "methods": {
            name: {
                "label": method(name).label,
                "params": result.params,
                "figures": {
                    "path_deviation": figures.path_deviation,
                    "share_near_extremes_before": figures.share_near_extremes_before,
                    "share_near_extremes_after": figures.share_near_extremes_after,
                    "peak_speed_before": figures.peak_speed_before,
                    "peak_speed_after": figures.peak_speed_after,
                    "runs_backwards": figures.runs_backwards,
                    "hold_edge_speed_before": _finite_or_none(figures.hold_edge_speed_before),
                    "hold_edge_speed_after": _finite_or_none(figures.hold_edge_speed_after),
                    "speed_spikes_before": figures.speed_spikes_before,
                    "speed_spikes_after": figures.speed_spikes_after,
                },
            }
            for name, (result, figures) in report.items()
        },
    }
    try:
        text = json.dumps(data, indent=2, allow_nan=False) + "\n"
    except ValueError:
        fail("compare: a figure is not a finite number; the input is too extreme to measure")
    write_text_atomic(args.output, text)
    return 0


def _finite_or_none(value: float) -> float | None:
    """``value``, or None (JSON null) when it is NaN: a figure that does not apply."""
    return None if math.isnan(value) else value


def cmd_edit(file: str | None) -> int:
    try:
        from holdframe.ui.app import run_editor
    except ImportError as exc:
        fail(f"the editor cannot start: {exc}")
    return run_editor(file)


COMMANDS = {
    "retime": cmd_retime,
    "simulate": cmd_simulate,
    "compare": cmd_compare,
    "batch": cmd_batch,
}


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the `holdframe` console script; returns the exit status."""
    args_list = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    first = args_list[0] if args_list else ""
    if first not in {"edit", *COMMANDS} and not first.startswith("-"):
        args_list.insert(0, "edit")
    args = parser.parse_args(args_list)
    if args.command in (None, "edit"):
        return cmd_edit(getattr(args, "file", None))
    with _terminate_like_interrupt():
        try:
            with np_errstate():
                return COMMANDS[args.command](args)
        except HoldframeError as exc:
            fail(str(exc))
        except MemoryError:
            fail(f"{args.command}: out of memory; the input is too large for this machine")
        except RecursionError:
            fail(f"{args.command}: the input is nested too deeply")
        except OSError as exc:  # one that no reader or writer turned into a clear message
            fail(f"{getattr(exc, 'filename', None) or args.command}: {exc.strerror or exc}")
        except KeyboardInterrupt:
            _stderr_line(f"{PROG}: interrupted")
            return 130
        except Terminated:
            _stderr_line(f"{PROG}: terminated")
            return 128 + signal.SIGTERM


def _stderr_line(line: str) -> None:
    with contextlib.suppress(Exception):
        sys.stderr.write(line + "\n")
        sys.stderr.flush()


@contextlib.contextmanager
def _terminate_like_interrupt():
    """While a command runs, SIGTERM raises `Terminated` (so writes clean up as on Ctrl+C)."""
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def on_term(_signum, _frame):
        raise Terminated

    previous = signal.signal(signal.SIGTERM, on_term)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def np_errstate():
    """Numerical warnings are not messages for the user: results are checked for finiteness."""
    import numpy as np

    return np.errstate(all="ignore")


if __name__ == "__main__":
    sys.exit(main())
