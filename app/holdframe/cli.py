"""The `holdframe` command: the editor, and headless subcommands for batch use.

    holdframe [FILE]                      open the editor (optionally on a .json or .bvh file)
    holdframe retime IN -o OUT [options]  retime a motion file (timed-path JSON or BVH)
    holdframe simulate SCENE -o OUT.json  record a rigid-body simulation (and retime it)
    holdframe compare IN -o REPORT.json   every method on one motion, measured alike
    holdframe holds IN                    the extremes and holds of every track, as JSON lines
    holdframe perform PATH --timing TAKE -o OUT   time a motion by a rough take along its path
    holdframe batch IN... -o OUTDIR       retime many files (folders expanded), locally or on Dask

Bad input exits with status 2 and one line on stderr: ``holdframe: error: <what is wrong>``.
"""

from __future__ import annotations

import argparse
import contextlib
import math
import os
import re
import signal
import sys
from collections.abc import Callable, Sequence
from typing import Any, NoReturn

from holdframe import __version__
from holdframe.core.errors import HoldframeError
from holdframe.core.limits import MAX_FPS, MIN_FPS
from holdframe.core.params import Param, validate_params

ABF = "animation-bilateral"

PROG = "holdframe"


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are the one-line ``holdframe: error: …`` of every command."""

    def error(self, message: str) -> NoReturn:
        fail(message)

    def _print_message(self, message: str, file=None) -> None:
        # argparse drops a failed write of its help or version without a word (exit status 0)
        if message and (file is None or file is sys.stdout):
            try:
                sys.stdout.write(message)
            except OSError as exc:
                _could_not_write_stdout(exc)
        else:
            super()._print_message(message, file)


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


_finite_float = _number()
_fps = _number(minimum=MIN_FPS, maximum=MAX_FPS)


def _param_type(owner: str, param: Param) -> Callable[[str], Any]:
    """An argparse type for a method's parameter, checked by that parameter's one validator
    (`core.params.validate_params`), so the command line accepts exactly what a file and the
    editor's panel accept."""

    def parse(text: str) -> Any:
        value: Any
        if param.choices:
            value = text.strip().lower()
        elif param.auto and text.strip().lower() == "auto":
            value = None
        else:
            try:
                value = float(text)
            except ValueError:
                raise argparse.ArgumentTypeError(f"must be a number, got {text!r}") from None
            if param.integer and math.isfinite(value) and value == int(value):
                value = int(value)
        try:
            return validate_params(owner, (param,), {param.key: value})[param.key]
        except HoldframeError as exc:
            message = str(exc).removeprefix(f"{owner}.{param.key}: ")
            raise argparse.ArgumentTypeError(message) from None

    return parse


def _param_help(param: Param) -> str:
    if param.choices:
        return (
            f"{param.label}: {', '.join(param.choices)} (default: the file's, else {param.default})"
        )
    unit = "" if param.unit in ("", "space") else f" {param.unit}"
    space = " space units" if param.unit == "space" else ""
    auto = " or 'auto'" if param.auto else ""
    default = "auto" if param.default is None else f"{param.default:g}"
    return (
        f"{param.label}, {param.minimum:g} to {param.maximum:g}{unit}{space}{auto} "
        f"(default: the file's, else {default})"
    )


def _metavar(param: Param) -> str:
    if param.choices:
        return "|".join(param.choices)
    return "V|auto" if param.auto else "N" if param.integer else "X"


def filter_options() -> tuple[Param, ...]:
    """The animation bilateral filter's parameters: each is a command-line option."""
    from holdframe.core.methods import METHODS

    return METHODS[ABF].params


def add_filter_options(parser: argparse.ArgumentParser) -> None:
    """The animation bilateral filter's options, one per parameter of the method (the same
    ranges as the panel and the file), shared by every subcommand that retimes."""
    group = parser.add_argument_group("filter (the animation bilateral filter's settings)")
    for param in filter_options():
        group.add_argument(
            "--" + param.key.replace("_", "-"),
            dest=f"filter_{param.key}",
            type=_param_type(ABF, param),
            metavar=_metavar(param),
            default=argparse.SUPPRESS,
            help=_param_help(param),
        )


def filter_changes(args: argparse.Namespace) -> dict[str, Any]:
    """The filter settings given on the command line, by parameter key."""
    return {
        p.key: getattr(args, f"filter_{p.key}")
        for p in filter_options()
        if hasattr(args, f"filter_{p.key}")
    }


def filter_argv(args: argparse.Namespace) -> list[str]:
    """The filter options given on the command line, as ``holdframe retime`` arguments again
    (numbers with all their digits; automatic σv as ``auto``)."""
    out: list[str] = []
    for key, value in filter_changes(args).items():
        text = "auto" if value is None else repr(value) if isinstance(value, float) else str(value)
        out += ["--" + key.replace("_", "-"), text]
    return out


class _Once(argparse.Action):
    """An option given at most once (a second ``--track`` silently replaced the first)."""

    def __call__(self, parser, namespace, values, option_string=None) -> None:
        if getattr(namespace, self.dest, None) is not None:
            parser.error(f"{option_string}: given twice (it picks one track)")
        setattr(namespace, self.dest, values)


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
        description="Read every track of IN (a timed path of any version, or a BVH capture), "
        "retime each exactly as it would be alone, and write OUT in the format its suffix (or "
        "--format) names: a timed path with 'original', 'retimed' (with 'source_t') and "
        "'filter' per track, BVH, or an export (Lottie, SVG, CSS, WAAPI, CSV, frame list, GIF, "
        "MP4). '-' is stdin or stdout. OUT is never one of the inputs.",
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
    retime.add_argument(
        "--track",
        metavar="NAME",
        action=_Once,
        help="write only this track (default: every shown track; a timed path keeps them all)",
    )
    retime.add_argument(
        "--method",
        metavar="NAME",
        help="time every track with this method (default: each track's own, else the animation "
        "bilateral filter; the filter options below choose it)",
    )
    add_filter_options(retime)
    from holdframe.look_options import add_look_options

    add_look_options(retime)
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
    simulate.add_argument(
        "-o",
        "--output",
        metavar="OUT",
        help="output file, or - for stdout; its suffix chooses the format, as for retime",
    )
    simulate.add_argument("--format", metavar="NAME", help="write in this format (see retime)")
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
        "--track",
        metavar="NAME",
        action=_Once,
        help="the track to compare (default: the first in the file: the bottom row of the "
        "editor's Tracks list)",
    )
    compare.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="METHOD.KEY=VALUE",
        help="a method's parameter, e.g. --set cartoon.amount=2 (repeatable)",
    )
    holds = sub.add_parser(
        "holds",
        help="list the extremes and holds of a motion, as JSON lines",
        description="Retime every track of IN (or --track NAME) and print one JSON object per "
        "extreme pose and hold of its result, in output order: track, kind ('hold': it rests "
        "there; 'extreme': it passes the pose without resting), source (the original time, s, "
        "that a timing.weights entry names; any time from source_start to source_end names it "
        "too), start and end (output times, s, in the track's own time; offset: where the track "
        "starts on the scene timeline), frames (at the chart rate), weight, and inserted (true "
        "for a hold a timing.inserted entry made: no weight names it).",
    )
    holds.add_argument("input", metavar="IN", help="timed-path JSON or BVH, or - for stdin")
    holds.add_argument(
        "--track", metavar="NAME", action=_Once, help="only this track (default: every track)"
    )
    holds.add_argument(
        "-o", "--output", metavar="OUT", default="-", help="where the lines go (default stdout)"
    )
    add_filter_options(holds)
    add_perform_parser(sub)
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
    batch.check_scheduler(args.scheduler)
    jobs = batch.plan(args.inputs, outdir, args.format)
    summary_path = args.summary or os.path.join(outdir, batch.SUMMARY_NAME)
    batch.refuse_summary_over_files(summary_path, jobs, "--summary")
    options = batch.retime_options(args.format, args.fps) + filter_argv(args)
    batch.check_rate(args.format, args.fps)
    made_with = batch.last_options(outdir, summary_path)
    if made_with is not None and made_with != options and not args.force:
        why = (
            "did not finish every file"
            if made_with == list(batch.UNFINISHED)
            else f"had other options ({' '.join(made_with) or 'none'})"
        )
        _stderr_line(f"{PROG}: note: the last run into {outdir} {why}: every file is retimed")
    show = sys.stderr.isatty() if args.progress is None else args.progress
    bar = batch.Progress(len(jobs)) if show else None

    def report(result) -> None:
        if result.status == batch.FAILED:
            message = result.error.removeprefix(f"{PROG}: error: ")
            if not message.startswith(f"{result.input}:"):  # (most errors name the file)
                message = f"{result.input}: {message}"
            if bar is not None:
                _stderr_line("")
            _stderr_line(f"{PROG}: failed: {message}")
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
        on_interrupted=lambda done: batch.write_summary(done, summary_path),
        made_with=made_with,
    )
    batch.write_summary(summary, summary_path)
    return 1 if summary.failed else 0


def add_perform_parser(sub) -> None:
    """``holdframe perform``: act out a track's timing (issue 19)."""
    from holdframe.core.limits import MAX_EMPHASIS

    perform = sub.add_parser(
        "perform",
        help="time a motion by acting it out: a rough take along its path",
        description="Give a track of PATH the timing of TAKE, a timed path dragged roughly along "
        "its path (performance timing, Terra & Metoyer 2004): the take's progress along the "
        "path, never backwards, its pauses as holds, becomes the motion's timing; every pose "
        "stays on the path. A capture's take is drawn along its root in the ground plane (x, "
        "z). OUT holds the scene with the performance kept as the track's active take (and its "
        "result), or the track in another format its suffix names.",
    )
    perform.add_argument("input", metavar="PATH", help="timed-path JSON or BVH, or - for stdin")
    perform.add_argument(
        "--timing",
        metavar="TAKE",
        required=True,
        help="a timed path drawn roughly along PATH's path (its first track's original: times "
        "in seconds and (x, y) points, with pen pressure if it has any)",
    )
    perform.add_argument("-o", "--output", metavar="OUT", required=True, help="output file or -")
    perform.add_argument("--format", metavar="NAME", help="write in this format (see retime)")
    perform.add_argument(
        "--track",
        metavar="NAME",
        action=_Once,
        help="the track to perform (default: the first in the file: the bottom row of the "
        "editor's Tracks list)",
    )
    perform.add_argument(
        "--fps", type=_fps, metavar="F", help="sample the result at exactly F frames per second"
    )
    perform.add_argument(
        "--speed",
        type=_number(positive=True),
        default=1.0,
        metavar="S",
        help="the capture speed TAKE was made at: 0.25, 0.5, 1, 2 or 4 (a take dragged at "
        "0.25 of real time plays four times faster; default 1)",
    )
    perform.add_argument(
        "--emphasis",
        type=_number(minimum=0.0, maximum=MAX_EMPHASIS),
        default=0.0,
        metavar="X",
        help=f"pen pressure lengthens the take's pauses by up to X times (0 to {MAX_EMPHASIS:g};"
        " default 0, off)",
    )


def io_format_names() -> list[str]:
    """The names in the format table (holdframe.io), for --help."""
    from holdframe import io

    return list(io.FORMATS)


def _read_scene(path: str, explicit: str | None = None) -> Any:
    """`scene.file.read_scene`, with a note on stderr where tracks were read under another
    name (two of one name: the second numbered)."""
    from holdframe.scene.file import read_scene

    read = read_scene(path, explicit)
    note = read.renamed_note()
    if note:
        _stderr_line(f"{PROG}: note: {os.path.basename(path) if path != '-' else 'stdin'}: {note}")
    return read


def refuse_overwriting_inputs(inputs: Sequence[str], output: str, what: str = "IN") -> None:
    """Refuse (`HoldframeError`) an output that is one of the inputs, whatever the name: the
    same path, a link to it, a hard link, or a file that standard input is redirected from.
    ``what`` names the inputs in the message ("IN", "a track's sprite").

    No command ever replaces what it reads: a timed path written over its own input would
    still hold the original motion, but a capture, a report or an export would not, and a
    failure half-way would leave neither.
    """
    if output == "-":
        return
    try:
        out = os.stat(output)
    except (OSError, ValueError):
        return  # a new file: nothing to lose
    for name in inputs:
        try:
            info = os.fstat(sys.stdin.fileno()) if name == "-" else os.stat(name)
        except (OSError, ValueError, AttributeError):
            continue
        if (info.st_dev, info.st_ino) == (out.st_dev, out.st_ino):
            which = "standard input's file" if name == "-" else what
            raise HoldframeError(
                f"{output}: is {which}; writing there would replace the input (write to "
                "another file)"
            )


def _apply_options(track, args: argparse.Namespace):
    """``track`` with the command line's method and filter settings (validated)."""
    from dataclasses import replace

    from holdframe.core.methods import method

    changes = filter_changes(args)
    chosen = getattr(args, "method", None)
    if changes:
        track = track.with_settings(ABF, **changes)
        chosen = chosen or ABF  # the filter's options ask for the filter
    if chosen:
        method(chosen)
        track = replace(track, method=chosen)
    from holdframe.look_options import with_look_options

    return with_look_options(track, args)


def cmd_retime(args: argparse.Namespace) -> int:
    """Retime every track of IN and write OUT in the format the table (holdframe.io) picks."""
    from dataclasses import replace

    from holdframe import io
    from holdframe.scene.retime import retime_and_write, written_version

    refuse_overwriting_inputs([args.input], args.output)
    read = _read_scene(args.input)
    fmt = io.writer_for(args.output, args.format, default="bvh" if read.capture else "json")
    scene = replace(read.scene, tracks=tuple(_apply_options(t, args) for t in read.scene.tracks))
    version = written_version(read.version, len(scene.tracks))
    export = retime_and_write(scene, args.output, fmt, args.fps, args.track, version)
    if export is not None:
        _note_left_out(fmt.name, export, args.output)
    return 0


def _note_left_out(format_name: str, export, output: str) -> None:
    """Say on stderr which tracks the file written does not hold (a BVH: all but its
    capture), so none goes missing silently."""
    from holdframe.io.formats import left_out

    note = left_out(format_name, export)
    if note:
        _stderr_line(f"{PROG}: note: {output} holds {note}")


def cmd_simulate(args: argparse.Namespace) -> int:
    from holdframe import io
    from holdframe.core.timed_path import write_json_atomic
    from holdframe.motion import Motion
    from holdframe.scene.file import scene_json
    from holdframe.scene.model import Scene, Track
    from holdframe.scene.pipeline import evaluate, scene_export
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
    refuse_overwriting_inputs([], args.output)
    fmt = io.writer_for(args.output, args.format)
    if args.no_retime and fmt.name != "json":
        fail(
            f"simulate: --no-retime writes the simulated motion alone, as a timed path (.json); "
            f"a {fmt.name} export shows a retimed one (leave --no-retime out)"
        )
    sim = simulate(spec.name, values)
    body = Motion.from_rigid(sim.angle, sim.xy, sim.t, rigid_body_info(sim))
    track = _apply_options(Track(name=spec.name, motion=body), args)
    results = {} if args.no_retime else {track.id: evaluate(track).result}
    if fmt.name == "json":
        write_json_atomic(args.output, scene_json(Scene((track,)), results, version=1, arrays=True))
    else:
        fmt.save(scene_export(Scene((track,)), results or {track.id: None}), args.output)
    return 0


def cmd_compare(args: argparse.Namespace) -> int:
    import json

    from holdframe.core.methods import compare, method
    from holdframe.core.timed_path import write_text_atomic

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
    refuse_overwriting_inputs([args.input], args.output)
    if args.output != "-" and not args.output.lower().endswith(".json"):
        # (the report is JSON: a report.csv of JSON would mislead a pipeline)
        fail(f"{args.output}: the comparison is a JSON report; name it .json (or - for stdout)")
    scene = _read_scene(args.input).scene
    track = scene.named(args.track) if args.track else scene.tracks[0]
    motion = track.motion.trajectory
    # each method with the file's settings for it (its filter block, the editor's), --set over
    settings = {
        name: {**track.settings.get(name, {}), **settings.get(name, {})}
        for name in {*track.settings, *settings}
    }
    from holdframe.core.metrics import timing_reference

    reference = timing_reference(motion)  # (measured once, for every row)
    report = compare(motion, settings, reference)
    if not track.timing.empty and track.method in report:
        # the file's timing edits are its own method's: that row measures the result they give
        from holdframe.scene.pipeline import with_edits

        base, _ = report[track.method]
        report[track.method] = (base, with_edits(track, base, reference, scene.chart_fps)[1])
    data = {
        "format": "holdframe.comparison",
        "version": 1,
        "input": "stdin" if args.input == "-" else args.input,
        "track": track.name,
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


#: What `holds` may write its JSON Lines to (a file named for another format is refused).
HOLDS_SUFFIXES = (".jsonl", ".ndjson", ".json", ".txt")


def cmd_holds(args: argparse.Namespace) -> int:
    """Print the extremes and holds of every track (or one) as JSON lines."""
    import json

    from holdframe.core.timed_path import write_text_atomic
    from holdframe.scene.pipeline import edits_allowed, holds
    from holdframe.scene.retime import about_track

    refuse_overwriting_inputs([args.input], args.output)
    suffix = os.path.splitext(args.output)[1].lower()
    if args.output != "-" and suffix not in HOLDS_SUFFIXES:
        # (JSON Lines in h.svg or h.csv would mislead a pipeline, as a report does)
        fail(
            f"{args.output}: the holds are JSON Lines; name it {' or '.join(HOLDS_SUFFIXES)} "
            "(or - for stdout)"
        )
    scene = _read_scene(args.input).scene
    tracks = [scene.named(args.track)] if args.track else list(scene.tracks)
    lines = []
    for track in tracks:
        track = _apply_options(track, args)
        edits_allowed(track)
        with about_track(scene.index(track.id), len(scene.tracks)):
            found = holds(track, scene.chart_fps)
        if not found and track.method != ABF:
            _stderr_line(
                f"{PROG}: note: track {track.name!r} uses the {track.method} method, which makes "
                "new poses: it has no holds to list (retime it with --method "
                "animation-bilateral first, or give a filter option such as --sigma-s)"
            )
        for item in found:  # (start and end in the track's own time; offset: where it starts)
            row = {"track": track.name, "offset": track.offset, **item}
            lines.append(json.dumps(row, allow_nan=False))
    write_text_atomic(args.output, "".join(line + "\n" for line in lines))
    return 0


def _finite_or_none(value: float) -> float | None:
    """``value``, or None (JSON null) when it is NaN: a figure that does not apply."""
    return None if math.isnan(value) else value


def cmd_perform(args: argparse.Namespace) -> int:
    """Give a track of PATH the timing of the take TAKE; write the scene (or the track)."""
    from datetime import datetime

    from holdframe import io
    from holdframe.core.perform import perform_track
    from holdframe.core.timed_path import write_json_atomic
    from holdframe.scene.file import scene_json
    from holdframe.scene.pipeline import evaluate, track_export

    if args.input == "-" and args.timing == "-":
        raise HoldframeError("PATH and --timing TAKE cannot both be standard input")
    refuse_overwriting_inputs([args.input, args.timing], args.output)
    read = _read_scene(args.input)
    scene = read.scene
    fmt = io.writer_for(args.output, args.format, default="bvh" if read.capture else "json")
    takes = _read_scene(args.timing).scene
    if read_scene_is_capture(takes):
        raise HoldframeError(f"{args.timing}: TAKE must be a timed path, not a capture")
    take = takes.tracks[0].motion
    track = scene.named(args.track) if args.track else scene.tracks[0]
    when = datetime.now().isoformat(timespec="seconds")
    try:
        performed, _timing = perform_track(
            track, take.trajectory, args.speed, take.pressure, args.emphasis, when
        )
    except HoldframeError as exc:
        raise HoldframeError(f"{track.name}: {exc}") from None
    if not track.timing.empty and performed.timing.empty:
        _stderr_line(
            f"{PROG}: note: {track.name}: its timing edits were dropped (they named poses of "
            "the timing the performance replaces)"
        )
    from holdframe.scene.retime import check_budget

    check_budget(performed, args.fps)
    scene = scene.with_track(performed)
    if fmt.name == "json":
        results = {t.id: evaluate(t, scene.chart_fps).result for t in scene.tracks}
        from holdframe.scene.retime import written_version

        version = written_version(read.version, len(scene.tracks))
        data = scene_json(scene, results, fps=args.fps, version=version, arrays=True)
        write_json_atomic(args.output, data)
        return 0
    result = evaluate(performed, scene.chart_fps).result
    fmt.write(track_export(performed, result, args.fps, scene.chart_fps), args.output)
    return 0


def read_scene_is_capture(scene) -> bool:
    """Whether a scene's first track is a capture (a take is drawn, never captured)."""
    return scene.tracks[0].motion.spec.draws_skeleton


def cmd_edit(file: str | None) -> int:
    if file is not None and not os.path.exists(file) and _a_word(file):
        fail(f"{file!r} is no command and no file (the commands: {_command_names()})")
    if sys.platform.startswith("linux") and not os.environ.get("QT_QPA_PLATFORM"):
        display = os.environ.get("DISPLAY", "")
        local = re.fullmatch(r":(\d+)(\.\d+)?", display)
        if not (display or os.environ.get("WAYLAND_DISPLAY")):
            fail(
                "the editor needs a display (neither DISPLAY nor WAYLAND_DISPLAY is set); "
                "retime, holds, batch and the other commands need none"
            )
        if (
            local
            and not os.environ.get("WAYLAND_DISPLAY")
            and not os.path.exists(f"/tmp/.X11-unix/X{local.group(1)}")
        ):
            fail(f"the editor needs a display, and there is no X server at DISPLAY={display}")
    try:
        from holdframe.ui.app import run_editor
    except ImportError as exc:
        fail(f"the editor cannot start: {exc}")
    return run_editor(file)


COMMANDS = {
    "holds": cmd_holds,
    "retime": cmd_retime,
    "simulate": cmd_simulate,
    "compare": cmd_compare,
    "batch": cmd_batch,
    "perform": cmd_perform,
}


def _a_word(name: str) -> bool:
    """Whether ``name`` reads as a word (a command, mistyped) rather than a file's name: no
    suffix, no folder (``-`` is standard input)."""
    return name != "-" and "." not in os.path.basename(name) and os.sep not in name


def _command_names() -> str:
    return ", ".join(["edit", *COMMANDS])


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the `holdframe` console script; returns the exit status."""
    args_list = list(sys.argv[1:] if argv is None else argv)
    first = args_list[0] if args_list else ""
    if first not in {"edit", *COMMANDS} and not first.startswith("-"):
        if len(args_list) > 1 and _a_word(first):
            # `holdframe retme IN -o OUT`: not a file for the editor with stray arguments
            fail(f"unknown command {first!r} (the commands: {_command_names()})")
        args_list.insert(0, "edit")
    if (
        args_list[0] == "edit"
        and len(args_list) <= 2
        and not any(a.startswith("-") for a in args_list)
    ):
        # `holdframe [FILE]`: nothing for the parser to check, and building it imports the
        # filter and every format (numpy included) before the editor's window could show
        return cmd_edit(args_list[1] if len(args_list) == 2 else None)
    parser = build_parser()
    try:
        args = parser.parse_args(args_list)
    except SystemExit:  # --help or --version, printed: said only once it is written
        _flush_stdout_or_fail()
        raise
    if args.command in (None, "edit"):
        return cmd_edit(getattr(args, "file", None))
    output = getattr(args, "output", None)
    if args.command != "batch" and isinstance(output, str):  # (batch's -o is its folder)
        from holdframe.core.timed_path import refuse_folder_name

        try:
            refuse_folder_name(output)
        except HoldframeError as exc:
            fail(str(exc))
    if argv is None and args.command in EXIT_AT_ONCE:
        # a process that ends with the command: no cycles worth collecting in between (the
        # collector's passes over a parsed file's lists took 12 ms of a 0.45 s retime)
        import gc

        gc.disable()
    with _terminate_like_interrupt():
        try:
            with np_errstate():
                status = COMMANDS[args.command](args)
            if argv is None and args.command in EXIT_AT_ONCE:
                _exit_at_once(status)
            return status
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


#: Commands that, run as the `holdframe` command, end the process as soon as their output is
#: written: nothing is left to clean up (every file is closed and renamed into place), and the
#: interpreter's own teardown — freeing every module and array one by one — took 40 ms of a
#: 0.45 s retime. (`batch` shuts its workers down first; called as a function, `main` returns.)
EXIT_AT_ONCE = frozenset({"retime", "holds", "compare", "perform", "simulate"})


def _flush_stdout_or_fail() -> None:
    """Flush what was printed; output that cannot be written is the usual one-line error and
    status 2, never an exit status that says all went well."""
    try:
        if sys.stdout is not None:
            sys.stdout.flush()
    except (OSError, ValueError) as exc:
        _could_not_write_stdout(exc)


def _could_not_write_stdout(exc: Exception) -> NoReturn:
    if sys.stdout is sys.__stdout__:
        sys.stdout = None  # (nothing left to flush at exit: the error is said once)
    fail(f"stdout: could not write ({getattr(exc, 'strerror', None) or exc})")


def _exit_at_once(status: int) -> NoReturn:
    """Flush what the command printed and end the process with ``status``, skipping teardown
    (output that cannot be flushed is the usual one-line error and status 2, never lost)."""
    try:
        _flush_stdout_or_fail()
    except SystemExit as failed:
        status = int(failed.code)
    with contextlib.suppress(Exception):
        if sys.stderr is not None:
            sys.stderr.flush()
    os._exit(status)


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
