"""Closed-form batch IK of two builds in one process, calls alternated.

    python benches/alternate_builds.py OLD_CORE.so NEW_CORE.so [--n 10000] [--rounds 200]

Loads two copies of the extension module (``sixr/_core.abi3.so`` of two builds, e.g.
the previous landing's venv and this worktree; copy each file first if a rebuild may
replace it) under different package names, and times ``Robot.ik`` of the same poses
on one thread with each, alternately (the order flips every round), on the seed,
Puma 560, IRB 2400 and UR5 (10,000 random poses within the limits each). On a shared
host whose speed changes by 2–3× within minutes, adjacent calls see the same load:
the median of the per-round ratios new/old is the measure, with its quartiles; best
and median times per pose of each build are printed beside it.
"""

from __future__ import annotations

import argparse
import importlib.util
import time
from types import ModuleType
from typing import Any

import numpy as np

from sixr._bench import machine


def load(package: str, path: str) -> ModuleType:
    """The extension module at `path`, imported as `package._core`."""
    spec = importlib.util.spec_from_file_location(f"{package}._core", path)
    if spec is None or spec.loader is None:
        raise SystemExit(f"{path}: not an extension module")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def ns_per_pose(robot: Any, T: np.ndarray, solver: str) -> float:
    t0 = time.perf_counter()
    robot.ik(T, solver, threads=1)
    return (time.perf_counter() - t0) / len(T) * 1e9


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("old", help="the old build's _core .so")
    ap.add_argument("new", help="the new build's _core .so")
    ap.add_argument("--n", type=int, default=10_000, help="poses per call")
    ap.add_argument("--rounds", type=int, default=200, help="calls of each build per arm")
    args = ap.parse_args()
    old, new = load("sixr_old", args.old), load("sixr_new", args.new)
    print(f"machine: {machine()}; {args.rounds} alternated calls of {args.n} poses, one thread\n")
    print("  robot  old best / median  new best / median  new/old: median of rounds (quartiles)")
    for name in ["seed", "puma560", "irb2400", "ur5"]:
        ra, rb = old.Robot.builtin(name), new.Robot.builtin(name)
        rng = np.random.default_rng(3)
        lo = np.maximum(np.array(ra.lower), -np.pi)
        hi = np.minimum(np.array(ra.upper), np.pi)
        T = np.ascontiguousarray(ra.fk(rng.uniform(lo, hi, (args.n, 6))))
        solver = ra.auto_solver
        ta, tb, ratios = [], [], []
        for i in range(args.rounds):
            if i % 2 == 0:
                a = ns_per_pose(ra, T, solver)
                b = ns_per_pose(rb, T, solver)
            else:
                b = ns_per_pose(rb, T, solver)
                a = ns_per_pose(ra, T, solver)
            ta.append(a)
            tb.append(b)
            ratios.append(b / a)
        ta.sort()
        tb.sort()
        ratios.sort()
        k = len(ratios)
        print(
            f"{name:>7}  {ta[0]:6.0f} / {ta[k // 2]:4.0f} ns"
            f"     {tb[0]:6.0f} / {tb[k // 2]:4.0f} ns"
            f"     {ratios[k // 2]:.3f} ({ratios[k // 4]:.3f}–{ratios[3 * k // 4]:.3f})"
        )


if __name__ == "__main__":
    main()
