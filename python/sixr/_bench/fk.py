"""FK suite: Rust vs the numpy reference at several batch sizes."""

from __future__ import annotations

from collections.abc import Sequence
from functools import partial
from typing import Any

import numpy as np

from .timing import format_table, measure, si_time


def bench_fk(
    sizes: Sequence[int] = (1, 1_000, 1_000_000),
    robot_name: str = "seed",
    *,
    min_time: float = 0.2,
    repeat: int = 5,
) -> tuple[str, list[dict[str, Any]]]:
    """Rust FK vs the numpy reference on the same random joint vectors.

    Returns the printed table and one record per size with the per-call times, the
    throughput, the ratio reference/Rust and the max abs difference between the two.
    """
    from .. import reference
    from ..robot import Robot

    robot = Robot.builtin(robot_name)
    rng = np.random.default_rng(20261213)
    records = []
    rows = []
    for n in sizes:
        q = rng.uniform(-np.pi, np.pi, (n, 6))
        if n == 1:
            q = q[0]
        rust = measure(partial(robot.fk, q), min_time=min_time, repeat=repeat)
        ref_repeat = repeat if n < 100_000 else max(1, repeat // 2)
        ref = measure(partial(reference.fk, robot, q), min_time=min_time, repeat=ref_repeat)
        err = float(np.max(np.abs(robot.fk(q) - reference.fk(robot, q))))
        rec = {
            "n": n,
            "rust_s": rust.best,
            "rust_median_s": rust.median,
            "ref_s": ref.best,
            "ratio": ref.best / rust.best,
            "rust_poses_per_s": n / rust.best,
            "max_abs_diff": err,
        }
        records.append(rec)
        rows.append(
            [
                f"{n:,}",
                si_time(rust.best),
                si_time(rust.median),
                f"{n / rust.best / 1e6:.2f} M/s",
                si_time(ref.best),
                f"{ref.best / rust.best:.1f}x",
                f"{err:.1e}",
            ]
        )
    table = format_table(
        ["N", "rust best", "rust median", "rust poses/s", "numpy ref", "ratio", "max |diff|"],
        rows,
    )
    return f"FK, robot {robot_name!r} (lengths in its unit)\n{table}", records
