"""Benchmark of the general 6R IK solver (per pose, one thread).

Run: ``python benches/bench_ik_general.py`` (random general arms, Manocha-Canny, a
special arm) or ``python benches/bench_ik_general.py --calibrated`` (calibrated
industrial arms with DH errors of 1e-7 ... 1e-3). Per-stage times (assembly,
eigenproblem, back-substitution, polish; for calibrated arms direct candidates,
snapped seeds, perturb-and-track and the certified route) come from
``cargo bench -p sixr-core --bench ik_general``.
"""

import argparse

from sixr._bench import machine
from sixr._bench.ik_general import bench_ik_calibrated, bench_ik_general

if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--calibrated", action="store_true", help="calibrated arms")
    ap.add_argument("--poses", type=int, default=64, help="poses per case")
    args = ap.parse_args()
    print(machine())
    if args.calibrated:
        table, _ = bench_ik_calibrated(args.poses)
    else:
        table, _ = bench_ik_general(n_poses=args.poses)
    print(table)
