"""The Cartesian planner's stages on two builds, calls alternated.

    python benches/alternate_cartesian.py OLD_PYTHON NEW_PYTHON [--rounds 30] [--samples 10001]

Starts one worker process per build (``OLD_PYTHON``, ``NEW_PYTHON``: the interpreters
of two venvs, e.g. the previous landing's and this worktree's), each holding the
benchmark line of ``benches/bench_cartesian.py`` (the seed robot's 150 mm line,
10,001 samples, from q0; limits 2 rad/s, 8 rad/s²) planned once, on one thread
(``RAYON_NUM_THREADS=1``). Each round asks both workers for one call of every stage,
the order of the builds flipped every round, and records the CPU time of each call
(``time.process_time``). On a shared host whose speed changes by 2–3× within minutes,
adjacent calls see the same load: the median of the per-round ratios new/old is the
measure, with its quartiles; best and median times of each build are beside it.
The ``planner layer`` row is ``cartesian_path`` less the ``ik`` and ``search`` calls
of the same round (the planner's own Python and Rust work). Both workers run on one
CPU (``--cpu``, default 0). The ``ik`` row is a control where the IK code of both
builds is the same: on this host it still differs by 10–25% between two worker
processes (even of one build), so ratios that close to 1 are not resolved.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

STAGES = ("ik", "search", "cartesian_path", "retime", "retime_fine", "retime_tool")


def worker(samples: int) -> None:
    """Runs stages named on stdin, one per line; answers with the CPU time (s)."""
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import bench_cartesian as bc
    from sixr import _core

    robot, q0, T, step = bc.setup(samples)
    res = robot.cartesian_path(T, max_step=step, q_start=q0)
    _, _, poses, sol, bound, lo, hi, valid = bc.search_inputs(robot, T, step)
    vmax, amax = np.full(6, 2.0), np.full(6, 8.0)
    calls: dict[str, Callable[[], Any]] = {
        "ik": lambda: robot.ik(poses),
        "search": lambda: _core.cartesian_follow(
            sol.q, valid, bound, lo, hi, [1.0] * 6, list(q0), 1e-3
        ),
        "cartesian_path": lambda: robot.cartesian_path(T, max_step=step, q_start=q0),
        "retime": lambda: res.retime(vmax=vmax, amax=amax, min_stages=1),
        "retime_fine": lambda: res.retime(vmax=vmax, amax=amax, min_stages=1, max_stages=None),
        "retime_tool": lambda: res.retime(vmax=vmax, amax=amax, tool_speed=20.0),
    }
    for fn in calls.values():
        fn()
    print("ready", flush=True)
    for line in sys.stdin:
        fn = calls[line.strip()]
        t0 = time.process_time()
        fn()
        print(f"{time.process_time() - t0:.9f}", flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("old", help="the old build's python")
    ap.add_argument("new", help="the new build's python")
    ap.add_argument("--rounds", type=int, default=30)
    ap.add_argument("--samples", type=int, default=10_001)
    ap.add_argument("--cpu", type=int, default=0, help="the CPU both workers run on")
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        os.sched_setaffinity(0, {args.cpu})
        worker(args.samples)
        return
    env = dict(os.environ, RAYON_NUM_THREADS="1")
    procs = []
    for exe in (args.old, args.new):
        cmd = [exe, str(Path(__file__).resolve()), "x", "x", "--worker"]
        cmd += ["--samples", str(args.samples), "--cpu", str(args.cpu)]
        p = subprocess.Popen(
            cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, env=env, cwd="/"
        )
        procs.append(p)
    for p in procs:
        assert p.stdout is not None and p.stdout.readline().strip() == "ready"

    def call(p: subprocess.Popen[str], stage: str) -> float:
        assert p.stdin is not None and p.stdout is not None
        p.stdin.write(stage + "\n")
        p.stdin.flush()
        return float(p.stdout.readline())

    times: dict[str, tuple[list[float], list[float]]] = {s: ([], []) for s in STAGES}
    for r in range(args.rounds):
        order = (0, 1) if r % 2 == 0 else (1, 0)
        for stage in STAGES:
            for b in order:
                times[stage][b].append(call(procs[b], stage))
    for p in procs:
        assert p.stdin is not None
        p.stdin.close()
        p.wait()
    load = os.getloadavg()[0]
    print(f"{args.rounds} rounds, {args.samples:,} samples, load average {load:.1f} at the end")
    print(
        "stage            old best (median)       new best (median)       "
        "new/old median [quartiles]"
    )
    # The planner's own layer: its call less the IK and search calls of the same round.
    layer = tuple(
        list(np.subtract(times["cartesian_path"][b], np.add(times["ik"][b], times["search"][b])))
        for b in (0, 1)
    )
    times["planner layer"] = (layer[0], layer[1])
    for stage in (*STAGES, "planner layer"):
        old, new = (np.array(t) for t in times[stage])
        ratio = new / old
        q1, med, q3 = np.percentile(ratio, [25, 50, 75])
        print(
            f"{stage:16s} {old.min() * 1e3:7.2f} ms ({np.median(old) * 1e3:6.2f})   "
            f"{new.min() * 1e3:7.2f} ms ({np.median(new) * 1e3:6.2f})   "
            f"{med:.3f} [{q1:.3f}–{q3:.3f}]"
        )


if __name__ == "__main__":
    main()
