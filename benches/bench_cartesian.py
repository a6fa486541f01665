"""Cartesian path planning: a 10,000-sample line, stage by stage, with RTB and toppra.

    RAYON_NUM_THREADS=1 python benches/bench_cartesian.py   # the issue's measurement
    python benches/bench_cartesian.py --quick               # smoke run (1,000 samples)

The line: 150 mm straight down from q0 = (10, 20, 40, 30, 50, 20)° on the seed robot
(spherical wrist), sampled every 0.015 mm (10,001 samples), followed from q0. Rows:

* ``sample``: the path grid and its poses (numpy);
* ``IK``: ``robot.ik`` of all samples (one batch call);
* ``search``: the Rust graph search (``_core.cartesian_follow``) on those solutions;
* ``cartesian_path``: the whole planner (sampling, IK, search, midpoint checks,
  diagnosis) as a user calls it, and its own layer (best times: the whole minus the
  IK and search rows);
* ``retime``: time-optimal re-timing of the result (natural spline, TOPP-RA, exact
  peaks) on the default grid (2,000 stages of five samples each, every sample's
  limits imposed: ``max_stages=2000``) and on the fine grid (every sample a grid
  point, 10,000 stages: ``max_stages=None``), with their durations, and the Rust
  call alone (spline, TOPP-RA and the re-timed trajectory:
  ``_core.cartesian_retime``);
* ``solver="general"``: on the seed robot itself (its special geometry sends the
  general solver down its slow degenerate-case path, ~2.7 ms per pose), and on a
  generic 6R arm (random DH, no special geometry: the solver's usual ~50 µs per pose)
  for a line of the same sample count;
* RTB (roboticstoolbox-python, if installed): ``ctraj`` + ``ikine_LM`` per sample
  (seeded with the previous sample), timed on the first 200 samples and scaled;
* toppra (if installed): the same spline and grid, ``compute_trajectory``.

Best of the repeats; the machine is printed first.
"""

from __future__ import annotations

import argparse
import logging
import sys
import time
import warnings
from typing import Any

import numpy as np

import sixr
from sixr import _core
from sixr._bench import format_table, machine, measure, si_time
from sixr.cartesian import CartesianPath
from sixr.testing import random_general_arm

Q0_DEG = (10.0, 20.0, 40.0, 30.0, 50.0, 20.0)
DROP = 150.0  # mm


def setup(samples: int) -> tuple[sixr.Robot, np.ndarray, np.ndarray, float]:
    robot = sixr.Robot.seed()
    q0 = np.radians(Q0_DEG)
    T0 = robot.fk(q0)
    T1 = T0.copy()
    T1[:3, 3] += (0.0, 0.0, -DROP)
    return robot, q0, np.stack([T0, T1]), DROP / (samples - 1)


def search_inputs(robot: sixr.Robot, T: np.ndarray, step: float) -> tuple[Any, ...]:
    """The graph search's inputs for the line ``T``: its path, samples ``s``, their
    poses, their IK, the continuity bound per gap and joint, the limits and the valid mask."""
    path = CartesianPath(T, rotation_length=robot.scale)
    s = path.grid(step, 0.01)
    poses = path.sample(s)
    sol = robot.ik(poses)
    gap = path.length * np.diff(s) / (0.01 * robot.scale)
    bound = np.ascontiguousarray(np.repeat(np.minimum(3.0, 0.3 * np.sqrt(gap))[:, None], 6, 1))
    lo, hi = [float(v) for v in robot.lower], [float(v) for v in robot.upper]
    return path, s, poses, sol, bound, lo, hi, sol.valid.astype(np.uint8)


def generic_arm() -> tuple[sixr.Robot, np.ndarray, np.ndarray]:
    """A fixed random 6R arm (every a, α, d nonzero: ``sixr.testing.random_general_arm``
    with seed 1) and a line of 5.4% of its scale that it follows without problems."""
    arm = random_general_arm(np.random.default_rng(1), offsets=True, base_tool=True)
    q0 = np.radians([10.0, 20.0, 40.0, 30.0, 50.0, 20.0])
    T0 = arm.fk(q0)
    T1 = T0.copy()
    T1[:3, 3] += np.array([0.03, -0.02, 0.04]) * arm.scale
    return arm, q0, np.stack([T0, T1])


def rtb_row(
    robot: sixr.Robot, T: np.ndarray, q0: np.ndarray, n: int, total: int
) -> list[Any] | None:
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            import roboticstoolbox as rtb
            from spatialmath import SE3
    except ImportError:
        return None
    links = [
        rtb.RevoluteMDH(alpha=a, a=aa, d=d)
        for a, aa, d in zip(robot.alpha, robot.a, robot.d, strict=True)
    ]
    bot = rtb.DHRobot(links, name="seed")
    poses = rtb.ctraj(SE3(T[0], check=False), SE3(T[1], check=False), total)
    t0 = time.perf_counter()
    q = q0
    out = []
    for k in range(n):
        sol = bot.ikine_LM(poses[k], q0=q)
        q = sol.q
        out.append(q)
    dt = (time.perf_counter() - t0) / n
    steps = np.abs(np.diff(np.array(out), axis=0)).max()
    return [
        "RTB ctraj + ikine_LM per sample",
        si_time(dt * total),
        f"{dt * 1e6:.0f} µs/sample (timed on {n}, scaled); largest joint step {steps:.2g} rad",
    ]


def toppra_row(
    s: np.ndarray, q: np.ndarray, vmax: np.ndarray, amax: np.ndarray, grid: np.ndarray
) -> list[Any] | None:
    try:
        import toppra as ta
        import toppra.algorithm as algo
        import toppra.constraint as constraint
    except ImportError:
        return None
    logging.getLogger("toppra").setLevel(logging.ERROR)

    def run() -> float:
        path = ta.SplineInterpolator(s, q, bc_type="natural")
        cons = [
            constraint.JointVelocityConstraint(np.stack([-vmax, vmax], 1)),
            constraint.JointAccelerationConstraint(np.stack([-amax, amax], 1)),
        ]
        inst = algo.TOPPRA(cons, path, gridpoints=grid, parametrizer="ParametrizeConstAccel")
        return float(inst.compute_trajectory(0, 0).duration)

    t0 = time.perf_counter()
    dur = run()
    dt = time.perf_counter() - t0
    return ["toppra (same spline, fine grid)", si_time(dt), f"duration {dur:.6g} s"]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="1,000 samples, short timings")
    ap.add_argument("--samples", type=int, default=10_001)
    args = ap.parse_args(argv)
    samples = 1_001 if args.quick else args.samples
    min_time, repeat = (0.02, 2) if args.quick else (0.3, 7)
    robot, q0, T, step = setup(samples)
    print(machine())
    print(f"seed robot, {DROP:g} mm line, {samples:,} samples ({step:.3g} mm apart), from q0\n")
    path, s, poses, sol, bound, lo, hi, valid = search_inputs(robot, T, step)

    def search() -> Any:
        return _core.cartesian_follow(sol.q, valid, bound, lo, hi, [1.0] * 6, list(q0), 1e-3)

    plan = {
        "max_step": step,
        "q_start": q0,
    }
    res = robot.cartesian_path(T, **plan)  # type: ignore[arg-type]
    assert res.ok and res.s.shape[0] == samples, res.summary()
    vmax, amax = np.full(6, 2.0), np.full(6, 8.0)
    tp = res.retime(vmax=vmax, amax=amax, min_stages=1, max_stages=None)
    tg = res.retime(vmax=vmax, amax=amax, min_stages=1)
    assert tp.check(vmax=vmax, amax=amax).ok and tg.check(vmax=vmax, amax=amax).ok
    ones = np.ones(samples - 1, np.uint64)
    stages = tg.grid.shape[0] - 1

    def kernel() -> Any:
        return _core.cartesian_retime(res.s, res.q, ones, list(vmax), list(amax), np.inf)

    def kernel_grouped() -> Any:
        return _core.cartesian_retime(res.s, res.q, None, list(vmax), list(amax), np.inf, 2000)

    timed = [
        ("sample (grid + poses)", lambda: path.sample(path.grid(step, 0.01)), ""),
        ("IK, all samples (spherical)", lambda: robot.ik(poses), ""),
        ("search (Rust)", search, f"{sol.q.shape[1]} slots per sample"),
        ("cartesian_path (all of the planner)", lambda: robot.cartesian_path(T, **plan), "ok"),  # type: ignore[arg-type]
        (
            "retime (spline + TOPP-RA + exact peaks)",
            lambda: res.retime(vmax=vmax, amax=amax, min_stages=1),
            f"{stages:,} stages, {tg.duration:.6g} s "
            f"({tg.duration / tp.duration - 1:+.2e} vs the fine grid)",
        ),
        ("retime in Rust (spline, TOPP-RA, trajectory)", kernel_grouped, f"{stages:,} stages"),
        (
            "retime, fine grid (max_stages=None)",
            lambda: res.retime(vmax=vmax, amax=amax, min_stages=1, max_stages=None),
            f"{samples - 1:,} stages, {tp.duration:.6g} s",
        ),
        ("retime in Rust, fine grid", kernel, f"{samples - 1:,} stages"),
    ]
    rows = []
    best: dict[str, float] = {}
    for name, fn, note in timed:
        t = measure(fn, min_time=min_time, repeat=repeat)
        best[name] = t.best
        rows.append([name, si_time(t.best), f"median {si_time(t.median)}; {note}".rstrip("; ")])
        if name.startswith("cartesian_path"):
            own = t.best - best["IK, all samples (spherical)"] - best["search (Rust)"]
            rows.append(["planner's own layer (that − IK − search)", si_time(own), ""])
    # The general solver: on the seed robot (timed on a tenth of the line, scaled),
    # and on a generic arm for the full sample count.
    part = max(11, samples // 10)
    Tp = np.stack([T[0], path.sample(s[part - 1])])
    t0 = time.perf_counter()
    gen = robot.cartesian_path(Tp, solver="general", **plan)  # type: ignore[arg-type]
    dt = (time.perf_counter() - t0) * (samples - 1) / (part - 1)
    rows.append(
        [
            "cartesian_path, solver='general', seed",
            si_time(dt),
            f"timed on {part:,} samples, scaled; {'ok' if gen.ok else 'PROBLEMS'}",
        ]
    )
    arm, qa, Ta = generic_arm()
    length = float(np.linalg.norm(Ta[1, :3, 3] - Ta[0, :3, 3]))
    t0 = time.perf_counter()
    ga = arm.cartesian_path(Ta, q_start=qa, solver="general", max_step=length / (samples - 1))
    dt = time.perf_counter() - t0
    note = f"{ga.s.shape[0]:,} samples, {'ok' if ga.ok else 'PROBLEMS'}"
    rows.append(["cartesian_path, solver='general', generic arm", si_time(dt), note])
    for extra in (
        rtb_row(robot, T, q0, 20 if args.quick else 200, samples),
        toppra_row(res.s, res.q, vmax, amax, tp.grid),  # the fine grid
    ):
        if extra is not None:
            rows.append(extra)
    print(format_table(["stage", "best", "notes"], rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
