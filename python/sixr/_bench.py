"""Timing helpers shared by ``benches/*.py`` and ``sixr bench``.

Wall-clock numbers on shared machines are noisy: each measurement repeats the call,
reports the best and the median, and every comparison (Rust vs numpy reference) is
measured in the same run, interleaved, so that ratios are meaningful.
"""

from __future__ import annotations

import os
import platform
import statistics
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import partial
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from .robot import Robot, SolverName


@dataclass(frozen=True)
class Timing:
    """Seconds per call: best and median over the repeats."""

    best: float
    median: float
    calls: int


def measure(fn: Callable[[], object], *, min_time: float = 0.2, repeat: int = 5) -> Timing:
    """Time ``fn()``: calibrate a loop count so one repeat takes about ``min_time``."""
    fn()  # warm-up (page faults, caches, thread pool start)
    loops = 1
    while True:
        t0 = time.perf_counter()
        for _ in range(loops):
            fn()
        dt = time.perf_counter() - t0
        if dt >= min_time / 4 or loops >= 1 << 20:
            break
        loops *= 4
    loops = max(1, int(loops * min_time / max(dt, 1e-9)))
    samples = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(loops):
            fn()
        samples.append((time.perf_counter() - t0) / loops)
    return Timing(min(samples), statistics.median(samples), loops * repeat)


def machine() -> str:
    """One line naming the machine: CPU, cores, OS, Python and numpy versions."""
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    threads = os.environ.get("RAYON_NUM_THREADS", str(os.cpu_count()))
    return (
        f"{cpu}, {os.cpu_count()} cores ({threads} threads used), {platform.system()} "
        f"{platform.release()}, Python {platform.python_version()}, numpy {np.__version__}"
    )


def format_table(headers: Sequence[str], rows: Sequence[Sequence[object]]) -> str:
    """A plain-text table with right-aligned columns."""
    cells = [[str(h) for h in headers]] + [[str(c) for c in r] for r in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(headers))]
    lines = ["  ".join(c.rjust(w) for c, w in zip(r, widths, strict=True)) for r in cells]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def si_time(seconds: float) -> str:
    """``1.2 µs``-style formatting."""
    for unit, scale in (("s", 1.0), ("ms", 1e-3), ("µs", 1e-6), ("ns", 1e-9)):
        if seconds >= scale:
            return f"{seconds / scale:.3g} {unit}"
    return f"{seconds / 1e-9:.3g} ns"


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
    from . import reference
    from .robot import Robot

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


def _random_general_arm(rng: np.random.Generator, unit: float = 1.0) -> Robot:
    """A random arm with every a, alpha, d nonzero (|alpha| in [0.2, pi - 0.2])."""
    from .robot import Robot

    sign = rng.choice([-1.0, 1.0], (3, 6))
    alpha = sign[0] * rng.uniform(0.2, np.pi - 0.2, 6)
    a = sign[1] * rng.uniform(0.05, 1.0, 6) * unit
    d = sign[2] * rng.uniform(0.05, 1.0, 6) * unit
    return Robot.from_dh(alpha, a, d, convention="modified")


def manocha_canny_case() -> tuple[Robot, np.ndarray]:
    """The Manocha-Canny 16-solution arm (standard DH, metres) and its pose."""
    from .robot import Robot

    robot = Robot.from_dh(
        np.radians([90.0, 1.0, 90.0, 1.0, 90.0, 1.0]),
        [0.3, 1.0, 0.0, 1.5, 0.0, 0.0],
        [0.0, 0.0, 0.2, 0.0, 0.0, 0.0],
        convention="standard",
    )
    q = np.radians([-96.282174, -6.271594, 179.968920, 38.482593, 52.552947, -39.403227])
    return robot, robot.fk(q)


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
    from .robot import Robot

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
        robot = _random_general_arm(rng)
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


def threads() -> int:
    """Worker threads the Rust core uses (RAYON_NUM_THREADS or the CPU count)."""
    return int(os.environ.get("RAYON_NUM_THREADS", os.cpu_count() or 1))


def recall(sol_q: np.ndarray, valid: np.ndarray, q: np.ndarray, tol: float = 1e-6) -> float:
    """Fraction of poses whose generating joint vector q is among the valid solutions."""
    d = np.abs(np.angle(np.exp(1j * (sol_q - q[:, None, :])))).max(-1)
    return float((np.where(valid, d, np.inf).min(-1) < tol).mean())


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
    from . import reference
    from .robot import Robot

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
    from .reference import ik_parallel
    from .robot import Robot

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
