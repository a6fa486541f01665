"""Closed-form batch IK of two builds in one process, calls alternated.

    python benches/alternate_builds.py OLD_CORE.so NEW_CORE.so [--n 10000] [--rounds 200]

Loads two copies of the extension module (``sixr/_core.abi3.so`` of two builds, e.g.
the previous landing's venv and this worktree; copy each file first if a rebuild may
replace it) under different package names, and times ``Robot.ik`` of the same poses
on one thread with each, alternately (the order flips every round), on the seed,
Puma 560, IRB 2400 and UR5 (10,000 random poses within the limits each), and the
round-off arm of issue 17 where example-robot-data is installed: ``jaco`` is the
Kinova Jaco of its ``kinova.urdf`` as ``Robot.from_urdf`` converts it (spherical to
~1e-13 m), ``jaco-snapped`` the same arm with that round-off removed (wrist offsets
zero, α2 = π: the exact arm its closed form solves). On a shared host whose speed
changes by 2–3× within minutes, adjacent calls see the same load: the median of the
per-round ratios new/old is the measure, with its quartiles; best and median times
per pose of each build are printed beside it.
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


# The core constructor's arguments, in order (`sixr.Robot.spec` keys).
SPEC_KEYS = (
    "convention",
    "alpha",
    "a",
    "d",
    "offset",
    "lower",
    "upper",
    "vmax",
    "amax",
    "base",
    "tool",
    "name",
)


def round_off_specs() -> dict[str, dict[str, Any]]:
    """The Jaco of example-robot-data's kinova.urdf and its snapped arm (module
    docs), as `sixr.Robot.spec` dicts; none without example-robot-data."""
    import importlib.metadata

    import sixr

    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        return {}
    hits = [f for f in dist.files or () if str(f).endswith("/kinova.urdf")]
    if not hits:
        return {}
    jaco = sixr.Robot.from_urdf(str(dist.locate_file(hits[0]))).spec()
    jaco["name"] = "jaco"
    snapped = dict(jaco, name="jaco-snapped")
    a, d, alpha = jaco["a"].copy(), jaco["d"].copy(), jaco["alpha"].copy()
    a[3], a[5], d[4], alpha[2] = 0.0, 0.0, 0.0, np.pi
    snapped.update(a=a, d=d, alpha=alpha)
    return {"jaco": jaco, "jaco-snapped": snapped}


def core_robot(module: ModuleType, name: str, specs: dict[str, dict[str, Any]]) -> Any:
    """A built-in robot of `module`, or one of `specs` built by its constructor."""
    if name not in specs:
        return module.Robot.builtin(name)
    spec = specs[name]
    args = [
        np.asarray(v, dtype=float).ravel().tolist() if isinstance(v, np.ndarray) else v
        for v in (spec[k] for k in SPEC_KEYS)
    ]
    return module.Robot(*args)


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
    print(
        "       robot  old best / median  new best / median  new/old: median of rounds (quartiles)"
    )
    specs = round_off_specs()
    for name in ["seed", "puma560", "irb2400", "ur5", *specs]:
        ra, rb = core_robot(old, name, specs), core_robot(new, name, specs)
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
            f"{name:>12}  {ta[0]:6.0f} / {ta[k // 2]:4.0f} ns"
            f"     {tb[0]:6.0f} / {tb[k // 2]:4.0f} ns"
            f"     {ratios[k // 2]:.3f} ({ratios[k // 4]:.3f}–{ratios[3 * k // 4]:.3f})"
        )
    if specs:
        print("\n  jaco / jaco-snapped (the same joint vectors), each build, calls alternated")
        for label, module in (("old", old), ("new", new)):
            ratios = []
            ra, rb = (core_robot(module, k, specs) for k in ("jaco", "jaco-snapped"))
            q = np.random.default_rng(3).uniform(-np.pi, np.pi, (args.n, 6))
            # Each arm's own poses of the same joint vectors.
            Ta, Tb = (np.ascontiguousarray(r.fk(q)) for r in (ra, rb))
            for i in range(args.rounds):
                if i % 2 == 0:
                    a = ns_per_pose(ra, Ta, ra.auto_solver)
                    b = ns_per_pose(rb, Tb, rb.auto_solver)
                else:
                    b = ns_per_pose(rb, Tb, rb.auto_solver)
                    a = ns_per_pose(ra, Ta, ra.auto_solver)
                ratios.append(a / b)
            ratios.sort()
            k = len(ratios)
            print(
                f"{label:>12}  {ratios[k // 2]:.3f} ({ratios[k // 4]:.3f}–{ratios[3 * k // 4]:.3f})"
            )


if __name__ == "__main__":
    main()
