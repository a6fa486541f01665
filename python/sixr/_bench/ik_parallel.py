"""UR-type closed-form IK suite: ``solver="parallel"``, Rust vs the numpy reference."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from .timing import format_table, measure, recall, threads


def bench_ik_parallel(
    sizes: Sequence[int] = (1, 1_000, 100_000),
    robot_name: str = "ur5",
    *,
    min_time: float = 0.2,
    repeat: int = 5,
    ref_max: int = 100_000,
) -> tuple[str, list[dict[str, Any]]]:
    """Three-parallel-axes closed-form IK (``solver="parallel"``), Rust vs the numpy
    reference :func:`sixr.reference.ik_parallel`, on the same FK-generated poses.

    Per size N: µs per pose of the Rust call (best and median of the repeats; batches
    above 128 poses run on every core, so the per-pose·thread column multiplies by the
    thread count), of the reference (on at most ``ref_max`` poses), their ratio, the
    recall of each (fraction of poses whose generating joints are among the valid
    slots), solutions per pose, the worst residual / L, and the largest joint
    difference between the two in non-singular slots valid in both.
    """
    from ..reference import ik_parallel
    from ..robot import Robot

    robot = Robot.builtin(robot_name)
    rng = np.random.default_rng(20261215)
    rows: list[list[str]] = []
    records: list[dict[str, Any]] = []
    for n in sizes:
        q = rng.uniform(-np.pi, np.pi, (n, 6))
        T = robot.fk(q)
        arg = T[0] if n == 1 else T
        m = min(n, ref_max)
        Tr = T[0] if m == 1 else T[:m]

        def run_rust(arg: np.ndarray = arg) -> object:
            return robot.ik(arg, solver="parallel")

        def run_ref(Tr: np.ndarray = Tr) -> object:
            return ik_parallel(robot, Tr)

        rust = measure(run_rust, min_time=min_time, repeat=repeat)
        ref = measure(run_ref, min_time=min_time, repeat=repeat if m < 100_000 else 1)
        a = robot.ik(T, solver="parallel")
        b = ik_parallel(robot, T[:m])
        rec_rust = recall(a.q, a.valid, q, 1e-7)
        rec_ref = recall(b.q, b.valid, q[:m], 1e-7)
        both = a.valid[:m] & b.valid & ~a.singular[:m] & ~b.singular
        diff = np.abs(np.angle(np.exp(1j * (a.q[:m] - b.q))))[both]
        err = float(diff.max()) if diff.size else 0.0
        worst = float(np.nanmax(a.residual) / robot.scale) if a.valid.any() else np.nan
        per, ref_per = rust.best / n, ref.best / m
        rec = {
            "robot": robot_name,
            "n": n,
            "us_per_pose": per * 1e6,
            "us_per_pose_median": rust.median / n * 1e6,
            "us_per_pose_thread": per * 1e6 * (threads() if n > 128 else 1),
            "ref_us_per_pose": ref_per * 1e6,
            "ratio": ref_per / per,
            "recall": rec_rust,
            "ref_recall": rec_ref,
            "solutions_per_pose": float(a.count.mean()),
            "worst_residual_rel": worst,
            "max_abs_diff": err,
        }
        records.append(rec)
        rows.append(
            [
                f"{n:,}",
                f"{per * 1e6:.3g} µs",
                f"{rust.median / n * 1e6:.3g} µs",
                f"{rec['us_per_pose_thread']:.3g} µs",
                f"{ref_per * 1e6:.3g} µs",
                f"{ref_per / per:.1f}x",
                f"{rec_rust:.4f} / {rec_ref:.4f}",
                f"{rec['solutions_per_pose']:.2f}",
                f"{worst:.1e}",
                f"{err:.1e}",
            ]
        )
    table = format_table(
        [
            "N",
            "per pose",
            "median",
            "per pose·thread",
            "numpy ref/pose",
            "ratio",
            "recall rust / ref",
            "solutions",
            "max res/L",
            "max |Δq| (rad)",
        ],
        rows,
    )
    return f"IK, closed form 'parallel' (UR type), robot {robot_name!r}\n{table}", records
