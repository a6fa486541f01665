"""``sixr plan``: follow a straight-line Cartesian path with an arm and diagnose it.

Examples::

    sixr plan --robot seed --start 10 20 40 80 50 0 --goal 10 40 40 80 50 0 --degrees
    sixr plan --robot ur5 --poses poses.npy --q-start 0 -1.5 1.5 0 1.5 0 --plot path.png

The line runs between the FK poses of two joint vectors (``--start``/``--goal``), two
4x4 pose files (``--start-pose``/``--goal-pose``), or through the poses of a file
(``--poses``: ``.npy`` of shape (P, 4, 4), or ``.csv`` with 16 values per row). The
diagnosis is printed in words; ``--plot`` writes joint angles and rates against the
path parameter with the problem stretches shaded. Exit status: 0 no problem, 1
problems found, 2 bad input.
"""

from __future__ import annotations

import argparse

import numpy as np

from ..robot import Robot
from ._io import load_array
from ._robot import add_robot_arguments, robot_from_args


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg, unused-ignore]
    p = sub.add_parser(
        "plan",
        help="follow a Cartesian line (or poses from a file) and diagnose it",
        description="Plans a straight-line tool path (slerp orientation) with one "
        "continuous IK branch sequence chosen globally, and reports the paper's three "
        "problems (unreachable stretches, high joint rates near singularities, branch "
        "switches) and joint-limit stretches. Exit status 0: no problem, 1: problems.",
    )
    add_robot_arguments(p)
    p.add_argument("--start", type=float, nargs=6, metavar="Q", help="start joint vector")
    p.add_argument("--goal", type=float, nargs=6, metavar="Q", help="goal joint vector")
    p.add_argument("--start-pose", metavar="FILE", help="start pose: a 4x4 .npy/.csv file")
    p.add_argument("--goal-pose", metavar="FILE", help="goal pose: a 4x4 .npy/.csv file")
    p.add_argument("--poses", metavar="FILE", help="poses (P, 4, 4) .npy, or .csv of 16 per row")
    p.add_argument(
        "--q-start", type=float, nargs=6, metavar="Q", help="configuration at the first pose"
    )
    p.add_argument("--degrees", action="store_true", help="joint values in degrees")
    p.add_argument("--blend", type=float, default=0.0, help="blend radius at via poses")
    p.add_argument("--max-step", type=float, help="largest position step (length unit)")
    p.add_argument("--max-rot-step", type=float, help="largest rotation step (rad)")
    p.add_argument("--solver", default="auto", choices=("auto", "spherical", "parallel", "general"))
    p.add_argument("--speed", type=float, help="nominal tool speed (length unit/s)")
    p.add_argument("--plot", metavar="PNG", help="write joint angles and rates against s")
    p.set_defaults(func=run)


def _pose_file(path: str, name: str) -> np.ndarray:
    a = load_array(path)
    if a.size != 16:
        raise ValueError(f"{name}: {path} must hold one 4x4 pose (16 values), got shape {a.shape}")
    return a.reshape(4, 4)


def poses_of(args: argparse.Namespace, robot: Robot) -> tuple[np.ndarray, np.ndarray | None]:
    """The poses and the start configuration the arguments describe."""
    conv = np.radians if args.degrees else np.asarray
    q_start = None if args.q_start is None else conv(np.asarray(args.q_start, float))
    if args.poses:
        if args.start or args.goal or args.start_pose or args.goal_pose:
            raise ValueError("--poses: give either --poses or a start and a goal, not both")
        a = load_array(args.poses)
        if a.ndim == 2 and a.shape[1] == 16:
            a = a.reshape(-1, 4, 4)
        if a.ndim != 3 or a.shape[1:] != (4, 4):
            raise ValueError(f"--poses: expected shape (P, 4, 4) or (P, 16), got {a.shape}")
        return a, q_start
    ends = []
    for q, f, name in ((args.start, args.start_pose, "start"), (args.goal, args.goal_pose, "goal")):
        if (q is None) == (f is None):
            raise ValueError(f"--{name}: give exactly one of --{name} (joints) or --{name}-pose")
        if q is not None:
            qv = conv(np.asarray(q, float))
            ends.append(robot.fk(qv))
            if name == "start" and q_start is None:
                q_start = qv
        else:
            ends.append(_pose_file(f, f"--{name}-pose"))
    return np.stack(ends), q_start


def run(args: argparse.Namespace) -> int:
    robot = robot_from_args(args)
    poses, q_start = poses_of(args, robot)
    res = robot.cartesian_path(
        poses,
        q_start=q_start,
        blend=args.blend,
        max_step=args.max_step,
        max_rot_step=args.max_rot_step,
        solver=args.solver,
        speed=args.speed,
    )
    print(f"robot {robot.name}, {poses.shape[0]} poses")
    print(res.summary())
    if args.plot:
        try:
            from ..plot import cartesian

            fig = cartesian(res, degrees=args.degrees, tool_path=False)
        except ImportError as e:
            print(f"sixr plan: error: {e}")
            return 2
        fig.savefig(args.plot, dpi=120)
        print(f"figure saved to {args.plot}")
    return 0 if res.ok else 1
