"""``sixr traj``: plan a point-to-point joint move, print its peaks, optionally plot it.

Example: ``sixr traj --method hybrid --q0 10 --qf 70 --duration 3 --degrees --plot out.png``.
"""

from __future__ import annotations

import argparse

import numpy as np

from .. import traj
from ._robot import add_robot_arguments, robot_from_args

METHODS = ("cubic", "quintic", "lspb", "bspline", "hybrid")


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg, unused-ignore]
    p = sub.add_parser(
        "traj",
        help="plan a joint-space move (cubic, quintic, lspb, bspline, hybrid) and plot it",
        description="Plans a rest-to-rest move of every joint from --q0 to --qf in --duration "
        "seconds and prints the duration and the peak speed and acceleration per joint. "
        "With --vmax/--amax the move is re-timed to the shortest duration within the limits.",
    )
    p.add_argument("--method", choices=METHODS, default="hybrid", help="trajectory method")
    p.add_argument("--q0", type=float, nargs="+", required=True, help="start joint values")
    p.add_argument("--qf", type=float, nargs="+", required=True, help="goal joint values")
    p.add_argument("--duration", type=float, required=True, help="duration in seconds")
    p.add_argument("--degrees", action="store_true", help="angles (and limits) in degrees")
    p.add_argument("--switch", type=float, default=0.5, help="hybrid: switch speed / cruise speed")
    p.add_argument(
        "--blend", type=float, default=None, help="lspb / hybrid / bspline: ramp fraction"
    )
    p.add_argument("--vmax", type=float, nargs="+", help="speed limits per joint (or one for all)")
    p.add_argument("--amax", type=float, nargs="+", help="acceleration limits per joint (or one)")
    p.add_argument("--plot", metavar="PNG", help="save position/velocity/acceleration profiles")
    add_robot_arguments(p, default=None)
    p.set_defaults(func=run)


def plan(args: argparse.Namespace) -> traj.Trajectory:
    """The trajectory described by the parsed arguments (angles in radians)."""
    conv = np.radians if args.degrees else np.asarray
    q0, qf, T = conv(args.q0), conv(args.qf), args.duration
    if args.method == "cubic":
        return traj.cubic(q0, qf, T)
    if args.method == "quintic":
        return traj.quintic(q0, qf, T)
    if args.method == "lspb":
        return traj.lspb(q0, qf, T, blend=args.blend if args.blend is not None else 1 / 3)
    if args.method == "bspline":
        return traj.bspline_move(q0, qf, T, blend=args.blend if args.blend is not None else 0.25)
    return traj.hybrid(
        q0, qf, T, switch=args.switch, blend=args.blend if args.blend is not None else 0.25
    )


def _limit(values: list[float] | None, n: int, degrees: bool) -> np.ndarray | None:
    if values is None:
        return None
    v = np.asarray(values, dtype=float)
    v = np.radians(v) if degrees else v
    return np.full(n, v[0]) if v.size == 1 else v


def _robot_limits(
    args: argparse.Namespace, tr: traj.Trajectory
) -> tuple[np.ndarray | None, np.ndarray | None]:
    """With --robot: check q0 and qf against its joint limits; its vmax/amax are the
    defaults of --vmax/--amax."""
    if args.robot is None:
        return None, None
    robot = robot_from_args(args)
    if tr.n_joints != 6:
        raise ValueError(f"--robot: a move of a 6R arm has 6 joints, got {tr.n_joints}")
    conv = np.radians if args.degrees else np.asarray
    for name, q in (("--q0", conv(args.q0)), ("--qf", conv(args.qf))):
        bad = [i for i in range(6) if not robot.lower[i] <= q[i] <= robot.upper[i]]
        if bad:
            i = bad[0]
            raise ValueError(
                f"{name}: joint {i + 1} = {args.q0[i] if name == '--q0' else args.qf[i]} is "
                f"outside the limits of {robot.name!r} "
                f"[{robot.lower[i]:.6g}, {robot.upper[i]:.6g}] rad"
            )
    return robot.vmax, robot.amax


def run(args: argparse.Namespace) -> int:
    tr = plan(args)
    robot_vmax, robot_amax = _robot_limits(args, tr)
    vmax = _limit(args.vmax, tr.n_joints, args.degrees)
    amax = _limit(args.amax, tr.n_joints, args.degrees)
    vmax = robot_vmax if vmax is None else vmax
    amax = robot_amax if amax is None else amax
    if vmax is not None or amax is not None:
        before = tr.duration
        tr = tr.scaled(vmax=vmax, amax=amax)
        print(f"re-timed to the limits: {before:.6g} s -> {tr.duration:.6g} s")
    unit = "deg" if args.degrees else "rad"
    scale = 180.0 / np.pi if args.degrees else 1.0
    values, times = tr.peaks()
    print(f"method {tr.method}, {tr.n_joints} joint(s), duration {tr.duration:.6g} s")
    with np.printoptions(precision=6, suppress=True):
        print(f"peak speed        [{unit}/s]:  {values[0] * scale}")
        print(f"  at              [s]:      {times[0]}")
        print(f"peak acceleration [{unit}/s^2]: {values[1] * scale}")
    if vmax is not None or amax is not None:
        print(tr.check(vmax=vmax, amax=amax))
    if args.plot:
        try:
            from ..plot import profiles

            fig = profiles(tr, degrees=args.degrees, title=f"{tr.method}: {tr.duration:.4g} s")
        except ImportError as e:
            print(f"sixr traj: error: {e}")
            return 2
        fig.savefig(args.plot, dpi=120)
        print(f"profiles saved to {args.plot}")
    return 0
