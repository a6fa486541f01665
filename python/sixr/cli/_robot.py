"""The ``--robot NAME_OR_FILE`` option every robot command shares."""

from __future__ import annotations

import argparse

from ..robot import BUILTIN_MODELS, Robot


def add_robot_arguments(p: argparse.ArgumentParser, default: str | None = "seed") -> None:
    """``--robot`` (a built-in name or a .json/.toml/.urdf file) and, for URDF files,
    ``--base-link`` and ``--tip-link``."""
    p.add_argument(
        "--robot",
        default=default,
        metavar="NAME_OR_FILE",
        help=f"a built-in model ({', '.join(BUILTIN_MODELS)}) or a robot file "
        f"(.json, .toml, .urdf){'' if default is None else f'; default {default}'}",
    )
    p.add_argument("--base-link", help="URDF: the link the arm stands on (default: the root)")
    p.add_argument(
        "--tip-link",
        help="URDF: the tool link (default: the child link of the sixth revolute joint)",
    )


def robot_from_args(args: argparse.Namespace) -> Robot:
    """The robot the parsed ``--robot``/``--base-link``/``--tip-link`` name."""
    return Robot.load(args.robot, base_link=args.base_link, tip_link=args.tip_link)
