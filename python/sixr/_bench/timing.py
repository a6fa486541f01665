"""Timing and formatting helpers of the benchmark suites.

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

import numpy as np

from ..testing import recall_distance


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


def threads() -> int:
    """Worker threads the Rust core uses (RAYON_NUM_THREADS or the CPU count)."""
    return int(os.environ.get("RAYON_NUM_THREADS", os.cpu_count() or 1))


def recall(sol_q: np.ndarray, valid: np.ndarray, q: np.ndarray, tol: float = 1e-6) -> float:
    """Fraction of poses whose generating joint vector q (N, 6) is among the valid
    solutions ``sol_q`` (N, K, 6) within ``tol`` rad, modulo 2π."""
    return float((recall_distance(sol_q, q, valid) < tol).mean())
