"""The `holdframe` command: the editor, and headless subcommands for batch use.

    holdframe [FILE.json]                 open the editor (optionally on a file)
    holdframe retime IN -o OUT [options]  retime a motion file (animation bilateral filter)

Bad input exits with status 2 and one line on stderr: ``holdframe: error: <what is wrong>``.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from typing import NoReturn

from holdframe import __version__
from holdframe.core.bilateral import FilterParams
from holdframe.core.errors import HoldframeError

PROG = "holdframe"


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are the one-line ``holdframe: error: …`` of every command."""

    def error(self, message: str) -> NoReturn:
        fail(message)


def fail(message: str) -> NoReturn:
    """Print the one-line error and exit with status 2."""
    sys.stderr.write(f"{PROG}: error: {message}\n")
    sys.exit(2)


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number, got {text!r}") from None
    if not math.isfinite(value) or value <= 0:
        raise argparse.ArgumentTypeError(f"must be a positive number, got {text!r}")
    return value


def _sigma_v(text: str) -> float | None:
    if text.strip().lower() == "auto":
        return None
    return _positive_float(text)


def _passes(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a whole number, got {text!r}") from None
    if not 1 <= value <= 20:
        raise argparse.ArgumentTypeError(f"must be between 1 and 20, got {text!r}")
    return value


def _strength(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number, got {text!r}") from None
    if not (math.isfinite(value) and 0.0 <= value <= 2.0):
        raise argparse.ArgumentTypeError(f"must be between 0 and 2, got {text!r}")
    return value


def add_filter_options(parser: argparse.ArgumentParser) -> None:
    """The animation bilateral filter's options, shared by every subcommand that retimes."""
    group = parser.add_argument_group("filter")
    group.add_argument(
        "--sigma-s",
        type=_positive_float,
        metavar="S",
        help="temporal reach of a hold, seconds (default: the file's, else 0.15)",
    )
    group.add_argument(
        "--sigma-v",
        type=_sigma_v,
        metavar="V|auto",
        default=argparse.SUPPRESS,
        help="pose similarity, space units, or 'auto' = 0.5 · median speed · σs (default)",
    )
    group.add_argument(
        "--passes", type=_passes, metavar="N", help="apply the filter N times (default 1)"
    )
    group.add_argument(
        "--strength",
        type=_strength,
        metavar="A",
        help="blend of the warp, 0 (none) to 1 (full) and up to 2 (default 1)",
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
        description="Read the 'original' motion of IN, retime it, and write OUT with 'original', "
        "'retimed' (with 'source_t') and 'filter'. '-' is stdin or stdout.",
    )
    retime.add_argument("input", metavar="IN", help="timed-path JSON file, or - for stdin")
    retime.add_argument(
        "-o", "--output", metavar="OUT", required=True, help="output file, or - for stdout"
    )
    add_filter_options(retime)
    retime.add_argument(
        "--fps",
        type=_positive_float,
        metavar="F",
        help="sample 'retimed' at exactly F frames per second instead of at the original times",
    )
    return parser


def params_from_args(args: argparse.Namespace, base: FilterParams | None) -> FilterParams:
    """Filter parameters from the command line, falling back to ``base`` (a file's settings)."""
    base = base or FilterParams()
    return FilterParams(
        sigma_s=args.sigma_s if args.sigma_s is not None else base.sigma_s,
        sigma_v=args.sigma_v if hasattr(args, "sigma_v") else base.sigma_v,
        passes=args.passes if args.passes is not None else base.passes,
        strength=args.strength if args.strength is not None else base.strength,
    )


def cmd_retime(args: argparse.Namespace) -> int:
    from holdframe.core.bilateral import retime
    from holdframe.core.timed_path import load_timed_path, save_timed_path, timed_path_json

    doc = load_timed_path(args.input)
    params = params_from_args(args, doc.filter)
    result = retime(doc.original, params)
    data = timed_path_json(
        doc.original,
        result,
        fps=args.fps,
        auto_sigma_v=params.sigma_v is None,
        units=doc.units,
        extra=doc.extra,
    )
    save_timed_path(args.output, data)
    return 0


def cmd_edit(file: str | None) -> int:
    try:
        from holdframe.ui.app import run_editor
    except ImportError as exc:
        fail(f"the editor cannot start: {exc}")
    return run_editor(file)


COMMANDS = {"retime": cmd_retime}


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the `holdframe` console script; returns the exit status."""
    args_list = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    first = args_list[0] if args_list else ""
    if first not in {"edit", *COMMANDS} and not first.startswith("-"):
        args_list.insert(0, "edit")
    args = parser.parse_args(args_list)
    try:
        if args.command in (None, "edit"):
            return cmd_edit(getattr(args, "file", None))
        return COMMANDS[args.command](args)
    except HoldframeError as exc:
        fail(str(exc))
    except KeyboardInterrupt:
        sys.stderr.write(f"{PROG}: interrupted\n")
        return 130


if __name__ == "__main__":
    sys.exit(main())
