"""Adapters for other IK libraries, used only by the benchmarks (never a dependency).

Each adapter takes a :class:`sixr.Robot` and returns a callable ``solve(T) -> list of
joint vectors`` (radians, sixr's joint convention) for one pose, or ``None`` when the
library is missing or cannot model the robot. Libraries: ik-geo, EAIK,
py-opw-kinematics (pip-installable; install them to see their rows in the table).

``solve.raw`` is ``(prepare, call)``: ``call(prepare(T))`` is the library's own IK
call on the pose already in its input form, the part a user who keeps poses in that
form pays per call (benches/bench_single.py times it; ``prepare`` can cost far more,
e.g. scipy's ``RigidTransform.from_matrix`` for py-opw-kinematics).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

import sixr
from sixr import reference

Solve = Callable[[np.ndarray], list[np.ndarray]]


def poe(robot: sixr.Robot) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Product-of-exponentials model at q = 0: axes H (6, 3), offsets P (7, 3) and the
    tool rotation R0 (3, 3) at q = 0, with each joint's reference point snapped onto the
    previous one where the two axes intersect (so intersections are exact zeros)."""
    # Modified-DH frame i has its origin on axis i at the common normal to axis i+1,
    # so intersecting axes share a point; build the chain in that form.
    ch = reference.modified_chain(robot)
    mod = sixr.Robot.from_dh(
        ch["alpha"],
        ch["a"],
        ch["d"],
        ch["offset"],
        convention="modified",
        base=ch["base"],
        tool=ch["tool"],
    )
    F = reference.frames(mod, np.zeros((1, 6)))[0]
    axes, pts = F[1:7, :3, 2], F[1:7, :3, 3].copy()
    tol = 1e-12 * robot.scale
    for i in range(1, 6):
        # Distance from the previous point to axis i: if ~0, use that point for joint i.
        d = pts[i - 1] - pts[i]
        off_axis = d - axes[i] * (d @ axes[i])
        if np.linalg.norm(off_axis) <= tol:
            pts[i] = pts[i - 1]
    tool = F[7, :3, 3]
    # The tool point: snap onto the wrist point when it lies on axis 6 there.
    P = np.zeros((7, 3))
    P[0] = pts[0]
    P[1:6] = pts[1:6] - pts[0:5]
    P[6] = tool - pts[5]
    return axes, P, F[7, :3, :3]


def solves(robot: sixr.Robot, solve: Solve) -> bool:
    """True when ``solve`` finds a finite solution that FKs back (to 1e-9 of the reach)
    for each of three FK-made poses: a library can accept an arm's model and still
    return nothing, least-squares points or NaNs for it (ik-geo on the seed robot and
    UR5), which is "cannot model this arm", not a recall of 0."""
    rng = np.random.default_rng(7)
    for q in rng.uniform(-1.0, 1.0, (3, 6)):
        T = robot.fk(q)
        good = False
        for s in solve(T):
            if np.isfinite(s).all():
                E = robot.fk(s)
                if np.abs(E - T).max() <= 1e-9 * robot.scale:
                    good = True
                    break
        if not good:
            return False
    return True


def ik_geo_solver(robot: sixr.Robot) -> Solve | None:
    try:
        import ik_geo
    except ImportError:
        return None
    H, P, R0 = poe(robot)
    family = {"spherical": "spherical_two_parallel"}.get(robot.solver, "three_parallel")
    if robot.solver == "spherical" and robot._core.spherical_case == "shoulder-intersecting":
        family = "spherical_two_intersecting"
    try:
        bot = getattr(ik_geo.Robot, family)(H.tolist(), P.tolist())
    except Exception:
        return None

    def prepare(T: np.ndarray) -> tuple[list[list[float]], list[float]]:
        R = T[:3, :3] @ R0.T
        return R.T.tolist(), T[:3, 3].tolist()  # column-major rotation

    def call(arg: tuple[list[list[float]], list[float]]) -> object:
        return bot.get_ik(*arg)

    def solve(T: np.ndarray) -> list[np.ndarray]:
        out = bot.get_ik(*prepare(T))
        return [np.asarray(q) for q, is_ls in out if not is_ls]

    solve.raw = (prepare, call)  # type: ignore[attr-defined]
    return solve if solves(robot, solve) else None


def eaik_solver(robot: sixr.Robot) -> Solve | None:
    try:
        from eaik.IK_HP import HPRobot
    except ImportError:
        return None
    H, P, R0 = poe(robot)
    try:
        bot = HPRobot(H, P)
    except Exception:
        return None
    if not bot.hasKnownDecomposition():
        return None
    Rt = np.eye(4)
    Rt[:3, :3] = R0.T

    def solve(T: np.ndarray) -> list[np.ndarray]:
        sol = bot.IK(T @ Rt)
        return [np.asarray(q) for q, ls in zip(sol.Q, sol.is_LS, strict=True) if not ls]

    solve.raw = (lambda T: T @ Rt, bot.IK)  # type: ignore[attr-defined]
    return solve if solves(robot, solve) else None


ADAPTERS: dict[str, Callable[[sixr.Robot], Solve | None]] = {
    "ik-geo": ik_geo_solver,
    "eaik": eaik_solver,
}


# OPW parameters (Brandstötter et al. 2014) of built-in models that are OPW arms.
OPW_PARAMS = {
    "irb2400": [dict(a1=0.100, a2=-0.135, b=0.0, c1=0.615, c2=0.705, c3=0.755, c4=0.085)],
    "puma560": [
        dict(a1=0.0, a2=a2, b=b, c1=0.0, c2=0.4318, c3=0.4318, c4=0.0)
        for a2 in (-0.0203, 0.0203)
        for b in (-0.15005, 0.15005)
    ],
}


def opw_solver(robot: sixr.Robot) -> Solve | None:
    """py-opw-kinematics, with the joint offsets/directions and the flange rotation
    that map its model onto the sixr model found by matching FK (to 1e-12)."""
    try:
        import itertools

        import py_opw_kinematics as po
        from scipy.spatial.transform import RigidTransform
    except ImportError:
        return None
    rng = np.random.default_rng(1)
    qs = rng.uniform(-1, 1, (6, 6))
    Ts = robot.fk(qs)
    for params in OPW_PARAMS.get(robot.name, []):
        for flips in itertools.product([False, True], repeat=6):
            for off in itertools.product([0.0, np.pi / 2, -np.pi / 2], repeat=2):
                km = po.KinematicModel(
                    **params, offsets=(0, off[0], off[1], 0, 0, 0), flip_axes=flips
                )
                bot = po.Robot(km, degrees=False)
                Ms = np.array([bot.forward(tuple(q)).as_matrix() for q in qs])
                if np.abs(Ms[:, :3, 3] - Ts[:, :3, 3]).max() > 1e-12:
                    continue
                C = Ts[0, :3, :3].T @ Ms[0, :3, :3]
                if np.abs(Ts[:, :3, :3] @ C - Ms[:, :3, :3]).max() > 1e-12:
                    continue
                Cm = np.eye(4)
                Cm[:3, :3] = C

                def solve(T: np.ndarray, bot=bot, Cm=Cm) -> list[np.ndarray]:
                    sols = bot.inverse(RigidTransform.from_matrix(T @ Cm))
                    return [np.asarray(q) for q in sols]

                solve.raw = (  # type: ignore[attr-defined]
                    lambda T, Cm=Cm: RigidTransform.from_matrix(T @ Cm),
                    bot.inverse,
                )
                return solve
    return None


ADAPTERS["py-opw-kinematics"] = opw_solver
