"""Benchmark suites, private: used by ``benches/*.py`` and ``sixr bench``.

One module per suite, each a function returning its printed table and one record
per row:

* ``fk``: :func:`bench_fk`, FK, Rust vs the numpy reference;
* ``ik_closed``: :func:`bench_ik_closed`, closed-form IK of the built-in arms, Rust
  vs the numpy reference;
* ``ik_parallel``: :func:`bench_ik_parallel`, the UR-type closed form, Rust vs
  :func:`sixr.reference.ik_parallel`;
* ``ik_general``: :func:`bench_ik_general`, the general 6R solver per pose, and
  ``bench_ik_calibrated``, the same on calibrated industrial arms;
* ``timing``: :func:`measure` and the table formatting they share.

The random arms and the Manocha–Canny case come from the public
:mod:`sixr.testing`.
"""

from .fk import bench_fk
from .ik_closed import bench_ik_closed
from .ik_general import bench_ik_general
from .ik_parallel import bench_ik_parallel
from .timing import Timing, format_table, machine, measure, recall, si_time, threads

__all__ = [
    "Timing",
    "bench_fk",
    "bench_ik_closed",
    "bench_ik_general",
    "bench_ik_parallel",
    "format_table",
    "machine",
    "measure",
    "recall",
    "si_time",
    "threads",
]
