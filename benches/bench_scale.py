"""Scale benchmark: IK of 10^7 poses in memory, streamed, and on a Dask LocalCluster.

    python benches/bench_scale.py                # N = 10^7 (needs ~6 GB RAM, ~7 GB disk)
    python benches/bench_scale.py --quick        # N = 20000 (smoke run, used by CI)

Every variant runs in its own child process on the same input file (UR5 poses,
``(N, 4, 4)`` ``.npy``), and reports its wall time and its peak resident memory
(VmHWM from /proc, the high-water mark of that process alone; for Dask, the client's
and each worker's). Variants:

* in memory: ``np.load`` then ``robot.ik(T)`` (the whole result in RAM);
* stream → files: ``sixr.stream.ik(robot, path, directory)`` writing q, valid,
  count, residual, status as ``.npy`` files (disk-bound: 5.6 GB at 10^7);
* stream → reduce: the same with a callback that only counts (the compute alone);
* dask → reduce / → files: ``sixr.dask.ik`` on ``from_npy(path)`` chunks, on a
  LocalCluster of 2 worker processes with 1 thread each (RAYON_NUM_THREADS=1),
  computing the counts, or writing the same files with ``to_npy``.

In-memory and stream variants use sixr's default rayon pool (all cores).
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import sixr
from sixr._bench import format_table, machine

CHILD = r"""
import json, sys, time
from pathlib import Path
import numpy as np
import sixr

def vmhwm():
    with open("/proc/self/status") as f:
        return next(int(l.split()[1]) * 1024 for l in f if l.startswith("VmHWM"))

variant, path, out, chunk = sys.argv[1], Path(sys.argv[2]), Path(sys.argv[3]), int(sys.argv[4])
robot = sixr.Robot.ur5()
robot.ik(robot.fk(np.zeros((8, 6))))
result = {}
t0 = time.perf_counter()
if variant == "memory":
    T = np.load(path)
    t1 = time.perf_counter()
    sol = robot.ik(T)
    result["solutions"] = int(sol.count.sum())
    result["load_s"] = t1 - t0
elif variant.startswith("stream"):
    if variant == "stream-files":
        s = sixr.stream.ik(robot, path, out, chunk=chunk)
    else:
        s = sixr.stream.ik(robot, path, lambda a, b, sol: None, chunk=chunk)
    result["solutions"] = s.solutions
else:
    import dask
    import sixr.dask as sd
    from distributed import Client, LocalCluster
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=":0", env={"RAYON_NUM_THREADS": "1"}) as cluster:
        with Client(cluster) as client:
            client.run(lambda: sixr.Robot.ur5())  # workers import sixr before the clock
            t0 = time.perf_counter()
            sol = sd.ik(robot, sd.from_npy(path, chunk))
            if variant == "dask-files":
                store = sd.to_npy({f: getattr(sol, f) for f in sixr.stream.DEFAULT_FIELDS},
                                  out, compute=False)
                _, total = dask.compute(store, sol.count.sum())
            else:
                total = sol.count.sum().compute()
            result["solutions"] = int(total)
            result["wall_s"] = time.perf_counter() - t0
            result["workers_rss"] = sorted(client.run(vmhwm).values())
result.setdefault("wall_s", time.perf_counter() - t0)
result["rss"] = vmhwm()
print(json.dumps(result))
"""

VARIANTS = ("memory", "stream-files", "stream-reduce", "dask-reduce", "dask-files")
LABELS = {
    "memory": "in memory (robot.ik)",
    "stream-files": "stream → .npy files",
    "stream-reduce": "stream → reduce (callback)",
    "dask-reduce": "dask LocalCluster 2×1 → reduce",
    "dask-files": "dask LocalCluster 2×1 → .npy files (to_npy)",
}


def run(variant: str, path: Path, work: Path, chunk: int) -> dict[str, object]:
    out = work / f"out-{variant}"
    r = subprocess.run(
        [sys.executable, "-c", CHILD, variant, str(path), str(out), str(chunk)],
        capture_output=True,
        text=True,
        check=False,
    )
    shutil.rmtree(out, ignore_errors=True)
    if r.returncode != 0:
        raise RuntimeError(f"{variant} failed:\n{r.stderr[-3000:]}")
    result: dict[str, object] = json.loads(r.stdout.strip().splitlines()[-1])
    return result


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=10_000_000, help="poses")
    ap.add_argument("--chunk", type=int, default=sixr.stream.CHUNK, help="stream/dask chunk")
    ap.add_argument("--quick", action="store_true", help="N = 20000 (smoke run)")
    ap.add_argument("--dir", help="work directory (default: a temporary one)")
    ap.add_argument("--variants", default=",".join(VARIANTS), help="comma-separated")
    args = ap.parse_args()
    n = 20_000 if args.quick else args.n
    chunk = min(args.chunk, max(1000, n // 8))
    work = Path(args.dir or tempfile.mkdtemp(prefix="sixr-bench-scale-"))
    work.mkdir(parents=True, exist_ok=True)
    print(f"machine: {machine()}")
    print(f"N = {n:,} UR5 poses, chunk {chunk:,}, work dir {work}\n")
    robot = sixr.Robot.ur5()
    path = work / "poses.npy"
    rng = np.random.default_rng(0)
    header = {"descr": "<f8", "fortran_order": False, "shape": (n, 4, 4)}
    with open(path, "wb") as f:  # written in pieces: the parent stays small
        np.lib.format.write_array_header_1_0(f, header)
        for start in range(0, n, 1 << 20):
            m = min(n, start + (1 << 20)) - start
            f.write(robot.fk(rng.uniform(-np.pi, np.pi, (m, 6))).data)
    rows, expect = [], None
    try:
        for variant in args.variants.split(","):
            t0 = time.perf_counter()
            r = run(variant, path, work, chunk)
            wall = float(r["wall_s"])  # type: ignore[arg-type]
            if expect is None:
                expect = r["solutions"]
            assert r["solutions"] == expect, (variant, r["solutions"], expect)
            rss = f"{int(r['rss']) / 2**20:,.0f}"  # type: ignore[call-overload]
            if "workers_rss" in r:
                workers = " + ".join(f"{int(w) / 2**20:,.0f}" for w in r["workers_rss"])  # type: ignore[attr-defined]
                rss = f"{rss} (client) + {workers} (workers)"
            note = f"load {float(r['load_s']):.1f} s excluded" if "load_s" in r else ""  # type: ignore[arg-type]
            rows.append([LABELS[variant], f"{n / wall / 1e6:.2f} M/s", f"{wall:.1f}", rss, note])
            print(f"  {variant}: {time.perf_counter() - t0:.1f} s", file=sys.stderr)
    finally:
        if not args.dir:
            shutil.rmtree(work, ignore_errors=True)
    print(format_table(["variant", "poses/s", "wall [s]", "peak RSS [MiB]", ""], rows))
    print(f"\nsolutions in all: {expect:,} (the same in every variant)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
