"""Closed-form IK suite: the built-in arms, Rust vs the numpy reference."""

from __future__ import annotations

from collections.abc import Sequence
from functools import partial
from typing import Any

import numpy as np

from .timing import format_table, measure, recall, si_time, threads


def bench_ik_closed(
    robots: Sequence[str] = ("seed", "puma560", "irb2400", "ur5"),
    sizes: Sequence[int] = (1, 1_000, 1_000_000),
    *,
    min_time: float = 0.2,
    repeat: int = 5,
    ref_max: int = 100_000,
) -> tuple[str, list[dict[str, Any]]]:
    """Closed-form IK, Rust vs the numpy reference, on FK-generated poses.

    The reference runs on at most ``ref_max`` poses of each batch (its per-pose time is
    what the ratio compares). Recall is measured on every pose of the Rust batch.
    """
    from .. import reference
    from ..robot import Robot

    rng = np.random.default_rng(20261214)
    rows, records = [], []
    for name in robots:
        robot = Robot.builtin(name)
        ref_ik = {"spherical": reference.ik, "parallel": reference.ik_parallel}.get(robot.solver)
        for n in sizes:
            lo, hi = np.maximum(robot.lower, -np.pi), np.minimum(robot.upper, np.pi)
            q = rng.uniform(lo, hi, (n, 6))
            T = robot.fk(q)
            arg = T[0] if n == 1 else T
            rust = measure(partial(robot.ik, arg), min_time=min_time, repeat=repeat)
            sol = robot.ik(T)
            rec = recall(sol.q, sol.valid, q)
            worst = float(np.nanmax(sol.residual) / robot.scale) if sol.valid.any() else np.nan
            m = min(n, ref_max)
            if ref_ik is not None:
                Tr = T[0] if m == 1 else T[:m]
                ref = measure(
                    partial(ref_ik, robot, Tr), min_time=min_time, repeat=max(1, repeat // 2)
                )
                ref_per = ref.best / m
            else:
                ref_per = np.nan
            per = rust.best / n
            rec_d = {
                "robot": name,
                "n": n,
                "us_per_pose": per * 1e6,
                "us_per_pose_thread": per * 1e6 * (threads() if n > 100 else 1),
                "poses_per_s": 1 / per,
                "ref_us_per_pose": ref_per * 1e6,
                "ratio": ref_per / per,
                "recall": rec,
                "worst_residual_rel": worst,
            }
            records.append(rec_d)
            rows.append(
                [
                    name,
                    f"{n:,}",
                    si_time(rust.best),
                    f"{per * 1e6:.3g} µs",
                    f"{rec_d['us_per_pose_thread']:.3g} µs",
                    f"{1 / per / 1e6:.3g} M/s",
                    f"{ref_per * 1e6:.3g} µs",
                    f"{ref_per / per:.1f}x",
                    f"{rec:.4f}",
                    f"{worst:.1e}",
                ]
            )
    table = format_table(
        [
            "robot",
            "N",
            "rust call",
            "per pose",
            "per pose·thread",
            "poses/s",
            "numpy ref/pose",
            "ratio",
            "recall",
            "max res/L",
        ],
        rows,
    )
    return "IK, closed form (all solutions, FK-verified residuals)\n" + table, records
