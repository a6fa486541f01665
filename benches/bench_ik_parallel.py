"""UR-type closed-form IK (``solver="parallel"``): Rust core vs the numpy reference.

    python benches/bench_ik_parallel.py            # N = 1, 10^3, 10^5 on the UR5
    python benches/bench_ik_parallel.py --quick    # small sizes, short timings

Per size: µs per pose of both (the reference on at most 10^5 poses), their ratio,
the recall of each, solutions per pose, the worst residual / L and the largest joint
difference between the two in slots valid and regular in both.
"""

from __future__ import annotations

import argparse

from sixr._bench import bench_ik_parallel, machine


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="small sizes, short timings")
    args = ap.parse_args()
    print(f"machine: {machine()}\n")
    table, _ = bench_ik_parallel(
        (1, 1_000, 10_000) if args.quick else (1, 1_000, 100_000),
        min_time=0.02 if args.quick else 0.2,
        repeat=2 if args.quick else 5,
    )
    print(table)


if __name__ == "__main__":
    main()
