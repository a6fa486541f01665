"""General 6R IK suite: per-pose times of the eigenvalue solver (one thread)."""

from __future__ import annotations

import time
from functools import partial
from typing import TYPE_CHECKING, Any

import numpy as np

from ..testing import manocha_canny_case, random_general_arm
from .timing import format_table, measure, si_time

if TYPE_CHECKING:
    from ..robot import Robot, SolverName


def bench_ik_general(
    n_arms: int = 8, n_poses: int = 64, *, min_time: float = 0.2, repeat: int = 5
) -> tuple[str, list[dict[str, Any]]]:
    """Time the general 6R solver per pose (one thread: batches below 128 rows run
    on the calling thread).

    Cases: ``n_arms`` random general arms with ``n_poses`` FK poses each (batch call:
    best and median over repeats; then one call per pose: median and worst pose,
    which include the Python call overhead), the Manocha-Canny 16-solution pose (a
    batch of ``n_poses`` copies of it), the closed-form spherical solver on the seed
    robot for scale, and the seed robot forced onto the general solver (singular
    pencil: perturb-and-track fallback).
    Per-stage times are measured by the criterion bench
    ``cargo bench -p sixr-core --bench ik_general``.
    """
    from ..robot import Robot

    rng = np.random.default_rng(20261214)
    rows = []
    records: list[dict[str, Any]] = []

    def record(name: str, robot: Robot, T: np.ndarray, solver: SolverName) -> None:
        t = measure(partial(robot.ik, T, solver=solver), min_time=min_time, repeat=repeat)
        sol = robot.ik(T, solver=solver)
        n = 1 if T.ndim == 2 else T.shape[0]
        count = np.atleast_1d(sol.count)
        worst = float(np.nanmax(sol.residual)) if np.any(sol.valid) else float("nan")
        # One call per pose (best of 3 each): the per-pose distribution.
        per = []
        for Ti in T.reshape(-1, 4, 4):
            best = np.inf
            for _ in range(3):
                t0 = time.perf_counter()
                robot.ik(Ti, solver=solver)
                best = min(best, time.perf_counter() - t0)
            per.append(best)
        rec = {
            "case": name,
            "n": n,
            "s_per_pose": t.best / n,
            "median_s_per_pose": t.median / n,
            "single_median_s": float(np.median(per)),
            "single_worst_s": float(np.max(per)),
            "mean_count": float(count.mean()),
            "worst_residual": worst,
        }
        records.append(rec)
        rows.append(
            [
                name,
                solver,
                f"{n}",
                si_time(t.best / n),
                si_time(t.median / n),
                si_time(float(np.median(per))),
                si_time(float(np.max(per))),
                f"{count.mean():.2f}",
                f"{worst:.1e}",
            ]
        )

    per_arm = []
    for _ in range(n_arms):
        robot = random_general_arm(rng)
        T = robot.fk(rng.uniform(-np.pi, np.pi, (n_poses, 6)))
        per_arm.append((robot, T))
    for k, (robot, T) in enumerate(per_arm):
        record(f"random arm {k}", robot, T, "general")
    robot, T = manocha_canny_case()
    # A batch of copies of its one pose: per pose, the call overhead is shared as
    # for the random arms (nothing is cached between poses).
    record("Manocha-Canny", robot, np.repeat(T[None], n_poses, axis=0), "general")
    seed = Robot.seed()
    Ts = seed.fk(rng.uniform(-1.0, 1.0, (n_poses, 6)))
    record("seed (closed form)", seed, Ts, "spherical")
    record("seed (general, fallback)", seed, Ts[:8], "general")
    table = format_table(
        [
            "case",
            "solver",
            "N",
            "batch best / pose",
            "batch median / pose",
            "single median",
            "single worst",
            "mean count",
            "worst residual",
        ],
        rows,
    )
    return f"IK, general 6R solver (one thread)\n{table}", records


#: Arms and DH-error sizes of :func:`bench_ik_calibrated`.
CALIBRATED_ARMS = ("seed", "puma560", "ur5", "irb2400")
CALIBRATED_DEVIATIONS = (1e-7, 1e-6, 1e-5, 1e-4, 1e-3)


def bench_ik_calibrated(
    n_poses: int = 64, *, min_time: float = 0.2, repeat: int = 3
) -> tuple[str, list[dict[str, Any]]]:
    """Time the general solver on calibrated arms per pose (one thread: batches
    below 128 rows run on the calling thread).

    Cases: the built-in seed, Puma 560, UR5 and IRB 2400 with a random DH error
    (:func:`sixr.testing.calibrated_arm`) of each size in
    :data:`CALIBRATED_DEVIATIONS` (fixed seeds), ``n_poses`` FK poses of random
    joint vectors each, and a random general arm for scale. Per case: best and
    median batch time per pose, the mean solution count, and how many generating
    joint vectors did not come back (must be 0). Per-stage times (direct
    candidates, snapped seeds, perturb-and-track, the certified route) come from
    ``cargo bench -p sixr-core --bench ik_general -- ik_calibrated``.
    """
    from ..robot import Robot
    from ..testing import calibrated_arm

    rows = []
    records: list[dict[str, Any]] = []

    def record(name: str, robot: Robot, q: np.ndarray) -> None:
        T = robot.fk(q)
        t = measure(partial(robot.ik, T), min_time=min_time, repeat=repeat)
        sol = robot.ik(T)
        missing = 0
        for i in range(q.shape[0]):
            got = sol.q[i][sol.valid[i]]
            d = np.abs((got - q[i] + np.pi) % (2 * np.pi) - np.pi).max(axis=-1)
            missing += int(got.shape[0] == 0 or d.min() > 1e-7)
        n = q.shape[0]
        rec = {
            "case": name,
            "n": n,
            "solver": robot.solver,
            "s_per_pose": t.best / n,
            "median_s_per_pose": t.median / n,
            "mean_count": float(np.mean(sol.count)),
            "generating_missing": missing,
        }
        records.append(rec)
        rows.append(
            [
                name,
                robot.solver,
                f"{n}",
                si_time(t.best / n),
                si_time(t.median / n),
                f"{rec['mean_count']:.2f}",
                f"{missing}",
            ]
        )

    rng = np.random.default_rng(20261221)
    general = random_general_arm(rng)
    record("random general arm", general, rng.uniform(-np.pi, np.pi, (n_poses, 6)))
    for name in CALIBRATED_ARMS:
        for dev in CALIBRATED_DEVIATIONS:
            robot = calibrated_arm(Robot.builtin(name), dev, rng)
            record(f"{name} ± {dev:.0e}", robot, rng.uniform(-np.pi, np.pi, (n_poses, 6)))
    table = format_table(
        [
            "case",
            "solver",
            "N",
            "batch best / pose",
            "batch median / pose",
            "mean count",
            "q missing",
        ],
        rows,
    )
    return f"IK, calibrated arms (one thread)\n{table}", records
