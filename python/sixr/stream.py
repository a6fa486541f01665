"""Bounded-memory batch jobs: IK, nearest-solution IK and FK of inputs of any size,
chunk by chunk, into a caller-given output.

>>> import numpy as np, sixr
>>> robot = sixr.Robot.ur5()
>>> T = robot.fk(np.random.default_rng(0).uniform(-3, 3, (1000, 6)))
>>> out = {"q": np.empty((1000, 8, 6)), "count": np.empty(1000, np.int64)}
>>> summary = sixr.stream.ik(robot, T, out, chunk=256)
>>> summary.n, summary.chunks
(1000, 4)

Inputs (``poses`` / ``q``): any array-like with a leading axis that can be sliced —
numpy arrays, ``np.load(path, mmap_mode="r")``, zarr or h5py arrays — or the path of
a ``.npy`` file (read a chunk at a time with plain reads, so its pages do not stay
resident) or a ``.csv`` file (poses as 16 row-major values per row, joint vectors as
6). Poses may also be given as ``(N, 16)`` rows.

Outputs (``out``) of :func:`ik`:

* a mapping ``{field: array}`` with any subset of :data:`IK_FIELDS`, each an array
  of the field's full shape — numpy arrays, memmaps from
  ``numpy.lib.format.open_memmap``, zarr arrays (anything with ``shape``, ``dtype``
  and slice assignment);
* a directory path: one ``.npy`` file per field (``fields=``, default
  :data:`DEFAULT_FIELDS`), written sequentially;
* a path ending in ``.npz`` (the same files, zipped uncompressed at the end) or
  ``.zarr`` (a zarr group; needs the ``zarr`` package);
* a callable ``out(start, stop, sol)``, called with each chunk's
  :class:`~sixr.IKSolutions` of the rows ``start:stop`` in order.

:func:`ik_nearest` and :func:`fk` write one array: an array-like of the full shape, a
``.npy`` or ``.csv`` path, or a callable ``out(start, stop, chunk)``.

Memory: sixr holds one chunk of input and one chunk of results at a time; at most
:func:`peak_bytes` ``(chunk, K)`` bytes above the interpreter's own (44 MB for the
default chunk of 65536 poses and the 8 slots of the closed forms, 76 MB for the 16
of the general solver). Results are identical for every chunk size: each pose is
solved independently (sequential :func:`ik_nearest` rounds the chunk to a multiple of
65536 poses, where the in-memory call restarts its continuity reference).
"""

from __future__ import annotations

import os
import time
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np
import numpy.typing as npt

from ._progress import Progress, chunks
from ._validate import FloatArray
from .ik import Status

if TYPE_CHECKING:
    from .robot import Criterion, Robot, SolverName

from ._stream_io import (  # re-exported: the public names of sixr.stream
    CHUNK,
    DEFAULT_FIELDS,
    IK_FIELDS,
    IKWriter,
    Mapped,
    NpyRows,
    Source,
    array_writer,
    field_shape,
    open_source,
    pack_npz,
    peak_bytes,
)


class StreamSummary(NamedTuple):
    """What a stream did."""

    n: int
    """Rows processed."""
    chunks: int
    """Chunks written."""
    solutions: int
    """IK: valid solutions in all; ik_nearest: rows with a solution; fk: rows."""
    status_counts: dict[str, int]
    """IK: poses per :class:`~sixr.Status` name (only the ones that occur)."""
    peak_bytes: int
    """The working-memory bound of this run (:func:`peak_bytes`), bytes."""
    seconds: float
    """Wall time."""


# ---------------------------------------------------------------------------- jobs
def _check_chunk(chunk: int) -> int:
    if int(chunk) != chunk or chunk < 1:
        raise ValueError(f"chunk: expected a positive number of rows, got {chunk!r}")
    return int(chunk)


def _reference(q_ref: Any, n: int, name: str = "q_ref") -> tuple[FloatArray | None, Source | None]:
    """A (6,) reference as an array, an (N, 6) one as a Source."""
    if q_ref is None:
        return None, None
    if not isinstance(q_ref, str | os.PathLike) and np.shape(q_ref) == (6,):
        return np.ascontiguousarray(q_ref, dtype=np.float64), None
    src = open_source(q_ref, (6,), name)
    if src.n != n:
        raise ValueError(f"{name}: expected shape (6,) or ({n}, 6), got ({src.n}, 6)")
    return None, src


def slots(robot: Robot, solver: SolverName = "auto", approximate: bool = False) -> int:
    """The number of IK slots ``K`` of ``robot.ik(..., solver, approximate=...)``."""
    return int(robot.ik(np.eye(4)[None], solver, approximate=approximate).q.shape[1])


def ik(
    robot: Robot,
    poses: Any,
    out: Any,
    *,
    chunk: int = CHUNK,
    fields: Sequence[str] | None = None,
    solver: SolverName = "auto",
    q_ref: Any = None,
    approximate: bool = False,
    max_deviation: float | None = None,
    polish: bool = True,
    progress: Progress = None,
) -> StreamSummary:
    """Every IK solution of every pose, written to ``out`` chunk by chunk.

    Parameters
    ----------
    robot : Robot
    poses : array-like (N, 4, 4) or (N, 16), or a .npy / .csv path
        Tool poses (see the module doc for what is accepted).
    out : mapping, path, or callable
        Where the results go (see the module doc).
    chunk : int
        Poses per chunk; bounds the memory (:func:`peak_bytes`).
    fields : sequence of str, optional
        For directory/.npz/.zarr outputs: the :data:`IK_FIELDS` to write (default
        :data:`DEFAULT_FIELDS`).
    solver, q_ref, approximate, max_deviation, polish
        As in :meth:`sixr.Robot.ik`; ``q_ref`` (N, 6) may be a path or array-like too.
    progress : bool or callable, optional
        ``True`` prints a bar to stderr; a callable gets ``(done, total)`` per chunk.

    Returns
    -------
    StreamSummary
        Counts of solutions and of poses per status.

    Notes
    -----
    Identical to ``robot.ik(poses, ...)`` row for row, whatever the chunk size.
    """
    chunk = _check_chunk(chunk)
    src = open_source(poses, (4, 4), "poses")
    ref_fixed, ref_src = _reference(q_ref, src.n)
    k = slots(robot, solver, approximate)
    writer = IKWriter(out, src.n, k, fields, chunk)
    status = np.zeros(256, np.int64)
    solutions = count = 0
    t0 = time.perf_counter()
    ok = False
    try:
        for sl in chunks(src.n, progress, "sixr ik", chunk, always=True):
            T = src.read(sl.start, sl.stop)
            ref = ref_fixed if ref_src is None else ref_src.read(sl.start, sl.stop)
            sol = robot.ik(
                T,
                solver,
                q_ref=ref,
                approximate=approximate,
                max_deviation=max_deviation,
                polish=polish,
            )
            writer.write(sl.start, sl.stop, sol)
            solutions += int(sol.count.sum())
            status += np.bincount(sol.status, minlength=256)
            count += 1
        ok = True
    finally:
        writer.close(ok)
    counts = {Status(int(s)).name: int(status[s]) for s in np.flatnonzero(status)}
    return StreamSummary(
        src.n, count, solutions, counts, peak_bytes(chunk, k), time.perf_counter() - t0
    )


def ik_nearest(
    robot: Robot,
    poses: Any,
    q_ref: Any,
    out: Any,
    *,
    chunk: int = CHUNK,
    weights: npt.ArrayLike | None = None,
    criterion: Criterion = "distance",
    vmax: npt.ArrayLike | None = None,
    limits: bool = True,
    sequential: bool = False,
    solver: SolverName = "auto",
    progress: Progress = None,
) -> StreamSummary:
    """The best solution of each pose (:meth:`sixr.Robot.ik_nearest`) written to
    ``out``: an array-like of shape (N, 6), a .npy/.csv path, or a callable
    ``out(start, stop, q)``. NaN rows where no solution qualifies.

    With ``sequential=True`` the chunk is rounded up to a multiple of 65536 poses
    (``Robot.ik_nearest``'s own chunk, where it refreshes the continuity reference),
    so the result equals the in-memory call's.
    """
    from .robot import NEAREST_CHUNK

    chunk = _check_chunk(chunk)
    if sequential:
        chunk = -(-chunk // NEAREST_CHUNK) * NEAREST_CHUNK
    src = open_source(poses, (4, 4), "poses")
    ref_fixed, ref_src = _reference(q_ref, src.n)
    if ref_fixed is None and ref_src is None:
        raise ValueError("q_ref: expected shape (6,) or (N, 6), got None")
    if sequential and ref_src is not None:
        raise ValueError("q_ref: sequential selection takes one start reference (6,)")
    writer = array_writer(out, (src.n, 6), np.float64)
    carry = ref_fixed
    found = count = 0
    t0 = time.perf_counter()
    try:
        for sl in chunks(src.n, progress, "sixr ik_nearest", chunk, always=True):
            T = src.read(sl.start, sl.stop)
            ref = carry if ref_src is None else ref_src.read(sl.start, sl.stop)
            assert ref is not None
            q = robot.ik_nearest(
                T,
                ref,
                weights,
                criterion=criterion,
                vmax=vmax,
                limits=limits,
                sequential=sequential,
                solver=solver,
            )
            writer.write(sl.start, sl.stop, q)
            ok = np.flatnonzero(np.isfinite(q).all(-1))
            found += ok.size
            if sequential and ok.size:
                carry = q[ok[-1]]
            count += 1
    finally:
        writer.close()
    # The stream's chunk of poses, references and choices, and ik_nearest's own chunk of
    # IK results.
    peak = chunk * (128 + 48 + 48) + peak_bytes(min(chunk, NEAREST_CHUNK), slots(robot, solver))
    return StreamSummary(src.n, count, found, {}, peak, time.perf_counter() - t0)


def fk(
    robot: Robot, q: Any, out: Any, *, chunk: int = CHUNK, progress: Progress = None
) -> StreamSummary:
    """FK of joint vectors (array-like (N, 6) or a .npy/.csv path) written to ``out``:
    an array-like of shape (N, 4, 4), a .npy path (N, 4, 4), a .csv path (16 values
    per row), or a callable ``out(start, stop, T)``."""
    chunk = _check_chunk(chunk)
    src = open_source(q, (6,), "q")
    writer = array_writer(out, (src.n, 4, 4), np.float64)
    count = 0
    t0 = time.perf_counter()
    try:
        for sl in chunks(src.n, progress, "sixr fk", chunk, always=True):
            writer.write(sl.start, sl.stop, robot.fk(src.read(sl.start, sl.stop)))
            count += 1
    finally:
        writer.close()
    return StreamSummary(src.n, count, src.n, {}, chunk * (48 + 128), time.perf_counter() - t0)


__all__ = [
    "CHUNK",
    "DEFAULT_FIELDS",
    "IK_FIELDS",
    "IKWriter",
    "Mapped",
    "NpyRows",
    "Source",
    "StreamSummary",
    "array_writer",
    "field_shape",
    "fk",
    "ik",
    "ik_nearest",
    "open_source",
    "pack_npz",
    "peak_bytes",
    "slots",
]
