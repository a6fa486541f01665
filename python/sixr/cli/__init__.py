"""The ``sixr`` command line: ``sixr --help`` lists the subcommands.

Each subcommand lives in its own module of this package and exposes
``register(subparsers)``, which adds its parser and sets ``func`` to a callable
``(args) -> int`` (the exit status).
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from .._core import __version__

# Modules of this package that define subcommands, in --help order.
SUBCOMMANDS = ("demo", "robot", "fk", "ik", "traj", "plan", "bench")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="sixr",
        description=(
            "Kinematics and path planning of 6R robot arms: batch FK, every IK "
            "solution, trajectories. Angles are radians unless --degrees is given."
        ),
    )
    parser.add_argument("--version", action="version", version=f"sixr {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in SUBCOMMANDS:
        importlib.import_module(f"{__name__}.{name}").register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``sixr`` console script."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if getattr(args, "func", None) is None:
        parser.print_help()
        return 0
    try:
        return int(args.func(args))
    except (ValueError, OSError) as e:
        print(f"sixr {args.command}: error: {e}", file=sys.stderr)
        return 2
