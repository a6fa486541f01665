"""``sixr robot``: show a robot's DH table, limits and solver; convert robot files."""

from __future__ import annotations

import argparse

import numpy as np

from ._robot import add_robot_arguments, robot_from_args


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "robot",
        help="show a robot (built-in or file) and convert robot files",
        description="Prints the modified or standard DH table, offsets, joint limits, base "
        "and tool of a built-in model or a robot file (.json, .toml, .urdf), and the IK "
        "solver it gets. With -o, writes it as a sixr robot file (.json or .toml), e.g. to "
        "turn a URDF into a DH table: sixr robot --robot arm.urdf -o arm.toml",
    )
    add_robot_arguments(p)
    p.add_argument("-o", "--output", help="write the robot to this .json or .toml file")
    p.add_argument("--degrees", action="store_true", help="show angles in degrees")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    robot = robot_from_args(args)
    unit = robot.length_unit or "length unit"
    conv = np.degrees if args.degrees else np.asarray
    au = "deg" if args.degrees else "rad"
    print(f"robot {robot.name!r}: {robot.convention} DH, lengths in {unit}, solver {robot.solver}")
    cols = ("joint", "alpha", "a", "d", "offset", "lower", "upper")
    print("".join(f"{c:>12}" for c in cols))
    for i in range(6):
        row = (
            conv(robot.alpha[i]),
            robot.a[i],
            robot.d[i],
            conv(robot.offset[i]),
            conv(robot.lower[i]),
            conv(robot.upper[i]),
        )
        print(f"{i + 1:>12}" + "".join(f"{v:12.6g}" for v in row))
    print(f"(angles in {au})")
    for name, v in (("vmax", robot.vmax), ("amax", robot.amax)):
        if v is not None:
            per = "/s" if name == "vmax" else "/s^2"
            print(f"{name} [{au}{per}]: {np.array2string(conv(v), precision=6)}")
    with np.printoptions(precision=6, suppress=True):
        for name, M in (("base", robot.base), ("tool", robot.tool)):
            print(f"{name}: identity" if np.array_equal(M, np.eye(4)) else f"{name}:\n{M}")
    if args.output:
        print(f"written to {robot.save(args.output)}")
    return 0
