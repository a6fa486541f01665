"""IK of a pose file on a Dask cluster; results written by the workers.

    python examples/dask_run.py OUT_DIR                       # a local cluster, 10^6 poses
    python examples/dask_run.py OUT_DIR --scheduler tcp://HEAD:8786 --n 100000000

Makes a random pose file (OUT_DIR/poses.npy) for a built-in robot, solves it on the
cluster with sixr.dask (one task per block of --chunk poses), writes every field to
OUT_DIR/solutions/*.npy from the workers (OUT_DIR must be on storage they share),
and checks a block against the in-memory call bit for bit.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import dask
import dask.array as da
import numpy as np
from distributed import Client, LocalCluster

import sixr
import sixr.dask


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", help="output directory (shared with the workers)")
    ap.add_argument("--scheduler", help="address of a running cluster (default: a local one)")
    ap.add_argument("--robot", default="irb2400", help="built-in name or robot file")
    ap.add_argument("--n", type=int, default=1_000_000, help="poses")
    ap.add_argument("--chunk", type=int, default=200_000, help="poses per task")
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    robot = sixr.Robot.load(args.robot)
    q = np.random.default_rng(0).uniform(robot.lower, robot.upper, (args.n, 6))
    np.save(out / "poses.npy", robot.fk(q))

    if args.scheduler:
        client = Client(args.scheduler)
    else:  # one single-threaded worker process per core; sixr's pool gets one thread each
        cluster = LocalCluster(
            threads_per_worker=1, dashboard_address=":0", env={"RAYON_NUM_THREADS": "1"}
        )
        client = Client(cluster)
    with client:
        print(f"cluster: {len(client.scheduler_info()['workers'])} workers")
        poses = sixr.dask.from_npy(out / "poses.npy", chunk=args.chunk)
        sol = sixr.dask.ik(robot, poses)
        t0 = time.perf_counter()
        store = sixr.dask.to_npy(sol.arrays(), out / "solutions", compute=False)
        _, total, statuses = dask.compute(store, sol.count.sum(), da.bincount(sol.status))
        dt = time.perf_counter() - t0
        names = {sixr.Status(i).name: int(c) for i, c in enumerate(statuses) if c}
        print(f"{args.n:,} poses in {dt:.1f} s ({args.n / dt:,.0f}/s): {int(total):,} solutions")
        print(f"statuses: {names}")

    block = robot.ik(robot.fk(q[: min(args.n, args.chunk)]))
    written = np.load(out / "solutions" / "q.npy", mmap_mode="r")
    assert np.array_equal(written[: block.q.shape[0]], block.q, equal_nan=True)
    print("first block equal to the in-memory call bit for bit")


if __name__ == "__main__":
    main()
