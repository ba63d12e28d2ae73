"""The command line's look options (``--sprite IMAGE``, ``--orient``, ``--squash A``): every
track's sprite, orientation along the path and squash and stretch (`scene.model.Look`),
checked by the same validators as the file and the editor's panel. No Qt."""

from __future__ import annotations

import argparse
from dataclasses import replace
from typing import Any

from holdframe.core.deform import check_squash
from holdframe.core.errors import HoldframeError
from holdframe.core.limits import SQUASH_MAX, SQUASH_MIN


def _sprite(text: str) -> str:
    from holdframe.io.picture import read_picture

    try:
        read_picture(text)
    except HoldframeError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return text


def _squash(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number, got {text!r}") from None
    try:
        return check_squash(value)
    except HoldframeError:
        raise argparse.ArgumentTypeError(
            f"must be a number from {SQUASH_MIN:g} to {SQUASH_MAX:g}, got {text}"
        ) from None


def add_look_options(parser: argparse.ArgumentParser) -> None:
    """``--sprite``, ``--orient`` and ``--squash`` in their own group of ``parser``."""
    group = parser.add_argument_group(
        "look (every track's sprite, orientation and squash and stretch, in the exports)"
    )
    group.add_argument(
        "--sprite",
        metavar="IMAGE",
        type=_sprite,
        default=argparse.SUPPRESS,
        dest="look_sprite",
        help="draw this PNG or SVG picture for every track (default: the file's, else the "
        "built-in disc)",
    )
    group.add_argument(
        "--orient",
        action="store_true",
        default=argparse.SUPPRESS,
        dest="look_orient",
        help="turn every sprite's +x axis along its direction of travel (kept through holds)",
    )
    group.add_argument(
        "--squash",
        metavar="A",
        type=_squash,
        default=argparse.SUPPRESS,
        dest="look_squash",
        help=f"squash and stretch, {SQUASH_MIN:g} to {SQUASH_MAX:g}: stretched along the travel "
        "with speed, squashed as it slows or on a rigid body's contacts, area kept (default: "
        "the file's, else 0)",
    )


def look_changes(args: argparse.Namespace) -> dict[str, Any]:
    """The look fields the command line sets, by `Look` field name."""
    names = {"look_sprite": "sprite", "look_orient": "orient", "look_squash": "squash"}
    return {field: getattr(args, dest) for dest, field in names.items() if hasattr(args, dest)}


def with_look_options(track: Any, args: argparse.Namespace) -> Any:
    """``track`` with the command line's look options applied."""
    changes = look_changes(args)
    return replace(track, look=replace(track.look, **changes)) if changes else track
