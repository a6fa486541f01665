"""Bit-identity of two builds: digests of every output array of the batch paths.

    python benches/compare_builds.py dump OUT.json [--n 100000] [--quick]
    python benches/compare_builds.py compare A.json B.json

``dump`` runs, on the build of the interpreter that runs it, batch FK and Jacobians
of ``n`` random joint vectors per built-in arm; batch IK of their FK poses (plus
poses near the arms' singular sets and a few out of reach) with every solver that
applies, exact and approximate, polished or not, with and without a per-row
``q_ref`` (the general solver on arms that have a closed form on fewer poses: it
takes milliseconds per pose there); and the sampling of every trajectory method
(``sample`` and ``positions``, 6 joints and 3 joints, sorted and unsorted times);
and the Cartesian planner (``benches/_cartesian_digests.py``: every array, record
and note of about 170 ``cartesian_path`` results and their re-timings). It
writes one SHA-256 digest per output array (its dtype, shape and bytes) to OUT.json.
``compare`` lists the arrays whose digests differ between two dumps (exit status 1
if any). Run ``dump`` with each build's interpreter (e.g. the previous landing's
venv and this worktree's), then ``compare``.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
from typing import cast

import numpy as np

import sixr
from _cartesian_digests import cartesian_digests
from sixr.robot import SolverName


def digest(a: object) -> str:
    arr = np.ascontiguousarray(np.asarray(a))
    h = hashlib.sha256()
    h.update(f"{arr.dtype.str}{arr.shape}".encode())
    h.update(arr.tobytes())
    return h.hexdigest()


def ik_digests(out: dict[str, str], key: str, sol: object) -> None:
    for field in getattr(sol, "_fields", ()):
        value = getattr(sol, field)
        if isinstance(value, np.ndarray):
            out[f"{key}.{field}"] = digest(value)
        else:
            out[f"{key}.{field}"] = repr(value)


def poses_for(robot: sixr.Robot, q: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """FK poses of `q`, with some rows moved onto singular sets and out of reach."""
    q = q.copy()
    m = len(q)
    k = max(m // 50, 4)
    q[:k, 4] = 0.0  # wrist singular (θ5 = 0)
    q[k : 2 * k, 2] = np.round(q[k : 2 * k, 2] / (np.pi / 2)) * (np.pi / 2)  # elbow-ish
    q[2 * k : 3 * k, 1:5] = 0.0
    T = robot.fk(q)
    far = T[3 * k : 4 * k].copy()
    far[:, :3, 3] *= 10.0  # out of reach
    T[3 * k : 4 * k] = far
    return T


def dump(path: str, n: int, quick: bool) -> None:
    rng = np.random.default_rng(20261221)
    out: dict[str, str] = {}
    for name in sixr.BUILTIN_MODELS:
        robot = sixr.Robot.builtin(name)
        q = rng.uniform(-np.pi, np.pi, (n, 6))
        out[f"{name}.fk"] = digest(robot.fk(q))
        buf = np.full((n, 4, 4), 7.0)
        robot.fk(q, out=buf)
        out[f"{name}.fk_out"] = digest(buf)
        out[f"{name}.fk_small"] = digest(robot.fk(q[:37]))
        out[f"{name}.jacobian"] = digest(robot.jacobian(q[: n // 4]))
        T = poses_for(robot, q, rng)
        q_ref = rng.uniform(-np.pi, np.pi, (n, 6))
        for solver in cast("tuple[SolverName, ...]", ("auto", *robot.solvers)):
            slow = solver == "general" and robot.solver != "general"
            m = (40 if quick else 400) if slow else n
            for approximate in (False, True):
                for polish in (True, False):
                    key = f"{name}.ik.{solver}.approx={approximate}.polish={polish}"
                    sol = robot.ik(T[:m], solver, approximate=approximate, polish=polish)
                    ik_digests(out, key, sol)
            sol = robot.ik(T[:m], solver, q_ref=q_ref[:m])
            ik_digests(out, f"{name}.ik.{solver}.q_ref", sol)
            sol = robot.ik(T[:7], solver)
            ik_digests(out, f"{name}.ik.{solver}.small", sol)
            one = robot.ik(T[5], solver)
            ik_digests(out, f"{name}.ik.{solver}.one", one)
        print(f"{name}: done", file=sys.stderr)
    m = 50_000 if quick else 1_000_000
    t_sorted = np.linspace(-0.2, 3.3, m)
    t_shuffled = rng.permutation(t_sorted)
    for joints in (6, 3):
        q0 = rng.uniform(-1, 1, joints)
        qf = rng.uniform(-1, 1, joints)
        pts = rng.uniform(-1, 1, (8, joints))
        times = np.linspace(0.0, 3.0, 8)
        trajs = {
            "cubic": sixr.traj.cubic(q0, qf, 3.0),
            "quintic": sixr.traj.quintic(q0, qf, 3.0),
            "lspb": sixr.traj.lspb(q0, qf, 3.0),
            "via_cubic": sixr.traj.via_cubic(pts, times),
            "via_lspb": sixr.traj.via_lspb(pts, times),
            "bspline3": sixr.traj.bspline(pts, times, 3),
            "bspline5": sixr.traj.bspline(pts, times, 5),
            "bspline7": sixr.traj.bspline(pts, 3.0, 7, interpolate=False),
            "bspline_move": sixr.traj.bspline_move(q0, qf, 3.0),
            "hybrid": sixr.traj.hybrid(q0, qf, 3.0),
        }
        for tname, tr in trajs.items():
            for order, t in (("sorted", t_sorted), ("shuffled", t_shuffled)):
                s = tr.sample(t)
                for field in ("q", "qd", "qdd", "qddd"):
                    out[f"traj{joints}.{tname}.{order}.{field}"] = digest(getattr(s, field))
                out[f"traj{joints}.{tname}.{order}.positions"] = digest(tr.positions(t))
    cartesian_digests(out, digest, quick)
    print("cartesian: done", file=sys.stderr)
    with open(path, "w") as f:
        json.dump(out, f, indent=0, sort_keys=True)
    print(f"{len(out)} digests written to {path}", file=sys.stderr)


def compare(a: str, b: str) -> int:
    with open(a) as f:
        da = json.load(f)
    with open(b) as f:
        db = json.load(f)
    keys = sorted(set(da) | set(db))
    bad = [k for k in keys if da.get(k) != db.get(k)]
    for k in bad:
        print(f"differs: {k}")
    print(f"{len(keys)} arrays compared, {len(bad)} differ")
    return 1 if bad else 0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    d = sub.add_parser("dump")
    d.add_argument("path")
    d.add_argument("--n", type=int, default=100_000)
    d.add_argument("--quick", action="store_true")
    c = sub.add_parser("compare")
    c.add_argument("a")
    c.add_argument("b")
    args = ap.parse_args()
    if args.cmd == "dump":
        dump(args.path, args.n, args.quick)
    else:
        sys.exit(compare(args.a, args.b))


if __name__ == "__main__":
    main()
