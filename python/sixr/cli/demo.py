"""``sixr demo``: the paper's experiment on the built-in seed robot, and throughput."""

from __future__ import annotations

import argparse
import time

import numpy as np

from ..robot import Robot

# The paper's printed FK matrix for q = (0, 0, 30, 30, 30, 0) degrees (Guo et al., §II.E).
PAPER_Q_DEG = (0.0, 0.0, 30.0, 30.0, 30.0, 0.0)
PAPER_T = np.array(
    [
        [0.3995, -0.4330, -0.8080, -404.2436],
        [0.8080, -0.2500, 0.5335, 699.6833],
        [-0.4330, -0.8660, 0.2500, 436.5000],
        [0.0, 0.0, 0.0, 1.0],
    ]
)


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("demo", help="reproduce the paper's experiment on the seed robot")
    p.add_argument("--n", type=int, default=1_000_000, help="poses for the throughput run")
    p.add_argument("--outdir", default=".", help="where figures are written")
    p.set_defaults(func=run)


def section(title: str) -> None:
    print(f"\n== {title} " + "=" * max(0, 70 - len(title)))


def fk_paper(robot: Robot) -> float:
    section("Forward kinematics: the paper's example, q = (0, 0, 30, 30, 30, 0) deg")
    T = robot.fk(np.radians(PAPER_Q_DEG))
    with np.printoptions(precision=4, suppress=True, floatmode="fixed"):
        print("sixr:")
        print(T[:3])
        print("paper (printed to 4 decimals):")
        print(PAPER_T[:3])
    err = float(np.max(np.abs(T - PAPER_T)))
    print(f"max |sixr - paper| = {err:.2e} (the paper rounds to 5e-5)")
    return err


# The paper's IK answer for that pose (§II.E), degrees.
PAPER_IK_DEG = (1.000, 0.0, 30.004, 16.3524, 35.9501, 1.1968)


def pose_error(robot: Robot, q: np.ndarray, T: np.ndarray) -> tuple[float, float]:
    """Position error (mm) and rotation error (degrees) of FK(q) against T."""
    F = robot.fk(q)
    dp = float(np.linalg.norm(F[:3, 3] - T[:3, 3]))
    c = (np.trace(T[:3, :3] @ F[:3, :3].T) - 1) / 2
    return dp, float(np.degrees(np.arccos(np.clip(c, -1, 1))))


def ik_paper(robot: Robot) -> float:
    section("Inverse kinematics of that pose: all solutions, and the paper's answer")
    T = robot.fk(np.radians(PAPER_Q_DEG))
    sol = robot.ik(T)
    print(f"{sol.count} solutions (slot: q1..q6 in degrees, residual in mm):")
    for k in range(sol.q.shape[0]):
        if sol.valid[k]:
            angles = " ".join(f"{v:9.4f}" for v in np.degrees(sol.q[k]))
            lim = "" if sol.within_limits[k] else "  (outside joint limits)"
            print(f"  slot {k}: {angles}   residual {sol.residual[k]:.1e}{lim}")
    d = np.abs(np.angle(np.exp(1j * (sol.q - np.radians(PAPER_Q_DEG))))).max(-1)
    k = int(np.nanargmin(np.where(sol.valid, d, np.inf)))
    ours = sol.q[k]
    dp_ours, dr_ours = pose_error(robot, ours, T)
    dp_paper, dr_paper = pose_error(robot, np.radians(PAPER_IK_DEG), T)
    print("\n                 q1        q2        q3        q4        q5        q6   pose error")
    print("  generating" + "".join(f"{v:10.4f}" for v in PAPER_Q_DEG))
    print(
        "  sixr      "
        + "".join(f"{v:10.4f}" for v in np.degrees(ours))
        + f"   {dp_ours:.1e} mm, {dr_ours:.1e} deg"
    )
    print(
        "  paper     "
        + "".join(f"{v:10.4f}" for v in PAPER_IK_DEG)
        + f"   {dp_paper:.1f} mm, {dr_paper:.1f} deg"
    )
    print("The paper's own experiment misses theta4 by 14 deg; sixr recovers the pose exactly.")
    return dp_ours


def fk_throughput(robot: Robot, n: int) -> None:
    section(f"Batch FK throughput: {n:,} random joint vectors")
    q = np.random.default_rng(0).uniform(robot.lower, robot.upper, (n, 6))
    robot.fk(q[: min(n, 1000)])
    t0 = time.perf_counter()
    T = robot.fk(q)
    dt = time.perf_counter() - t0
    print(f"{T.shape} poses in {dt * 1e3:.1f} ms: {n / dt / 1e6:.2f} million poses/s")


def traj_paper(outdir: str) -> None:
    """The paper's §III move, 10° → 70° in 3 s: cubic, B-spline and hybrid; figure."""
    from pathlib import Path

    from .. import traj

    section("Trajectories: 10° → 70° in 3 s (paper §III), cubic vs B-spline vs hybrid")
    q0, qf, T = np.radians(10.0), np.radians(70.0), 3.0
    cub = traj.cubic(q0, qf, T)
    a2, a3 = np.degrees(cub.coefficients[0, 0, 2:4])
    print(
        f"cubic: a2 = {a2:.6g} °/s² (3Δ/T² = 20), a3 = {a3:.6g} °/s³ (−2Δ/T³ = −40/9; "
        "the paper's eq. (33) misprints the sign)"
    )
    for name, tr in (
        ("cubic", cub),
        ("B-spline", traj.bspline_move(q0, qf, T)),
        ("hybrid", traj.hybrid(q0, qf, T)),
    ):
        s = tr.sample([0.0, 1.5, 3.0])
        peak = np.degrees(tr.peaks()[0][:, 0])
        print(
            f"{name:>9}: q(1.5 s) = {np.degrees(s.q[1, 0]):7.3f}°, "
            f"peak speed {peak[0]:6.3f} °/s, peak acc {peak[1]:6.3f} °/s², "
            f"acc at start {np.degrees(s.qdd[0, 0]):6.3f} °/s²"
        )
    try:
        from ..plot import paper_comparison

        path = paper_comparison(Path(outdir) / "traj_comparison.png")
        print(f"figure (like the paper's Fig. 3): {path}")
    except ImportError as e:
        print(f"figure skipped: {e}")


def run(args: argparse.Namespace) -> int:
    robot = Robot.seed()
    print(f"robot: {robot.name} (modified DH, mm), the arm of Guo et al., Table I")
    err = fk_paper(robot)
    ik_err = ik_paper(robot)
    fk_throughput(robot, args.n)
    ik_throughput(robot, max(1, args.n // 10))
    traj_paper(args.outdir)
    found = cartesian_problems(robot, args.outdir)
    return 0 if err < 5e-5 and ik_err < 1e-9 and found else 1


def cartesian_problems(robot: Robot, outdir: str) -> bool:
    """The paper's three problems of Cartesian paths (§III), each on a straight line of
    the seed robot, diagnosed by ``robot.cartesian_path``; True when each is found."""
    from pathlib import Path

    from ..cartesian import BranchProblem, NearSingular, Unreachable

    section("Cartesian paths: the paper's three problems (§III), found and measured")
    # 1. Intermediate points unreachable: the wrist centre runs out of the torus
    #    (ρ − 242)² + (z − 366.5)² = 356² (from Table I) at ρ = 583.7 mm.
    down = np.diag([1.0, -1.0, -1.0])
    a, b = np.eye(4), np.eye(4)
    a[:3, :3] = b[:3, :3] = down
    a[:3, 3], b[:3, 3] = (300.0, 0.0, 186.5), (700.0, 0.0, 186.5)
    # 2. High joint rates near a singularity: 1 mm beside the wrist singularity of
    #    q = (0.3, 0.2, 0.5, 0.4, 0, 0.1), at a nominal tool speed of 50 mm/s.
    T0 = robot.fk(np.array([0.3, 0.2, 0.5, 0.4, 0.0, 0.1]))
    c, d = T0.copy(), T0.copy()
    c[:3, 3] += (-1.0, 0.0, -40.0)
    d[:3, 3] += (-1.0, 0.0, 40.0)
    # 3. Start and goal reachable only in different branches: 10 mm on the other side
    #    of that singularity, joint 4 would have to turn past its 120° limit.
    e, f = T0.copy(), T0.copy()
    e[:3, 3] += (10.0, 0.0, -40.0)
    f[:3, 3] += (10.0, 0.0, 40.0)
    cases = [
        ("1. intermediate points out of reach", np.stack([a, b]), None, None, Unreachable),
        ("2. high joint rates near a singularity", np.stack([c, d]), 4, 50.0, NearSingular),
        ("3. start and goal in different branches", np.stack([e, f]), 4, None, BranchProblem),
    ]
    ok = True
    for (title, poses, slot, speed, kind), name in zip(
        cases, ("unreachable", "singular", "branch"), strict=True
    ):
        q_start = None if slot is None else robot.ik(poses[0]).q[slot]
        res = robot.cartesian_path(poses, q_start=q_start, speed=speed)
        print(f"\n{title}:")
        for line in res.summary().splitlines():
            print(f"  {line}")
        ok &= bool(res.problems_of(kind))
        try:
            from ..plot import cartesian

            out = Path(outdir) / f"cartesian_{name}.png"
            cartesian(res, title=title).savefig(out, dpi=100)
            print(f"  figure: {out}")
        except ImportError as err:
            print(f"  figure skipped: {err}")
    return ok


def ik_throughput(robot: Robot, n: int) -> None:
    section(f"Batch IK throughput: {n:,} random poses, all solutions")
    q = np.random.default_rng(1).uniform(robot.lower, robot.upper, (n, 6))
    T = robot.fk(q)
    robot.ik(T[: min(n, 100)])
    t0 = time.perf_counter()
    sol = robot.ik(T)
    dt = time.perf_counter() - t0
    d = np.abs(np.angle(np.exp(1j * (sol.q - q[:, None])))).max(-1)
    found = (np.where(sol.valid, d, np.inf).min(-1) < 1e-6).mean()
    print(
        f"{n:,} poses in {dt * 1e3:.1f} ms: {n / dt / 1e6:.3f} million poses/s, "
        f"{sol.count.mean():.2f} solutions per pose, generating q found for "
        f"{100 * found:.2f}% of poses, max residual {np.nanmax(sol.residual):.1e} mm"
    )
