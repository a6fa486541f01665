"""IK benchmark: Rust core vs the numpy reference, and other IK libraries if installed.

    python benches/bench_ik.py            # N = 1, 10^3, 10^6 (a few minutes)
    python benches/bench_ik.py --quick    # small sizes (smoke run, used by CI)

Every row is measured in the same run on the same machine (named in the output).
Other libraries (ik-geo, eaik, py-opw-kinematics) run on the same poses, one call
per pose from Python; their recall is the fraction of poses whose generating joint
vector is among their non-least-squares solutions.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

import sixr
from sixr._bench import bench_ik_closed, format_table, machine, recall

sys.path.insert(0, str(Path(__file__).parent))
from _external import ADAPTERS


def external(robots: list[str], n: int) -> str:
    rng = np.random.default_rng(5)
    rows = []
    for name in robots:
        robot = sixr.Robot.builtin(name)
        lo, hi = np.maximum(robot.lower, -np.pi), np.minimum(robot.upper, np.pi)
        q = rng.uniform(lo, hi, (n, 6))
        T = robot.fk(q)
        t0 = time.perf_counter()
        for Ti in T:
            robot.ik(Ti)
        ours = (time.perf_counter() - t0) / n
        sol = robot.ik(T)
        rows.append(
            [
                name,
                "sixr (one call per pose)",
                f"{ours * 1e6:.3g} µs",
                f"{recall(sol.q, sol.valid, q):.3f}",
                f"{sol.count.mean():.2f}",
            ]
        )
        for lib, make in ADAPTERS.items():
            solve = make(robot)
            if solve is None:
                rows.append([name, lib, "n/a (not installed, or cannot model this arm)", "", ""])
                continue
            t0 = time.perf_counter()
            outs = [solve(Ti) for Ti in T]
            dt = (time.perf_counter() - t0) / n
            K = max(1, max(len(o) for o in outs))
            Q = np.full((n, K, 6), np.nan)
            for i, o in enumerate(outs):
                for k, x in enumerate(o):
                    Q[i, k] = x
            valid = np.isfinite(Q).all(-1)
            rows.append(
                [
                    name,
                    lib,
                    f"{dt * 1e6:.3g} µs",
                    f"{recall(Q, valid, q):.3f}",
                    f"{valid.sum(-1).mean():.2f}",
                ]
            )
    return f"Other libraries, {n} poses per robot, one Python call per pose\n" + format_table(
        ["robot", "library", "per pose", "recall", "solutions/pose"], rows
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    print(f"machine: {machine()}\n")
    sizes = (1, 1_000, 10_000) if args.quick else (1, 1_000, 1_000_000)
    table, _ = bench_ik_closed(
        sizes=sizes,
        min_time=0.02 if args.quick else 0.2,
        repeat=2 if args.quick else 5,
        ref_max=10_000 if args.quick else 100_000,
    )
    print(table, "\n")
    print(external(["seed", "puma560", "irb2400", "ur5"], 50 if args.quick else 1000))
    try:
        from sixr._bench import bench_ik_general
    except ImportError:
        return
    print()
    general, _ = bench_ik_general(
        n_arms=2 if args.quick else 8,
        n_poses=8 if args.quick else 64,
        min_time=0.02 if args.quick else 0.2,
    )
    print(general)


if __name__ == "__main__":
    main()
