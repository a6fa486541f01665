"""``sixr fk``: forward kinematics of joint vectors read from a file."""

from __future__ import annotations

import argparse

import numpy as np

from .. import stream
from ._io import load_array
from ._robot import add_robot_arguments, robot_from_args


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "fk",
        help="forward kinematics of joint vectors in a .npy/.csv file",
        description="Reads q of shape (N, 6) (radians, or degrees with --degrees) and writes "
        "poses: (N, 4, 4) to .npy, or N rows of 16 row-major values to .csv. Files of any "
        "size are processed in chunks (--chunk rows at a time).",
    )
    p.add_argument("input", help="joint vectors, .npy or .csv")
    p.add_argument("-o", "--output", help="output file (.npy or .csv); default: print")
    add_robot_arguments(p)
    p.add_argument("--degrees", action="store_true", help="input angles are in degrees")
    p.add_argument("--chunk", type=int, default=stream.CHUNK, help="rows per chunk")
    p.add_argument("--progress", action="store_true", help="show a progress bar on stderr")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    robot = robot_from_args(args)
    if not args.output:
        q = load_array(args.input)
        T = robot.fk(np.radians(q) if args.degrees else q)
        with np.printoptions(precision=6, suppress=True):
            print(T)
        return 0
    src = stream.open_source(args.input, (6,), args.input)
    if args.degrees:
        src = stream.Mapped(src, np.radians)
    stream.fk(robot, src, args.output, chunk=args.chunk, progress=args.progress or None)
    return 0
