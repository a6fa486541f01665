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

import io
import itertools
import os
import shutil
import tempfile
import time
import zipfile
from collections.abc import Callable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, NamedTuple, Protocol

import numpy as np
import numpy.typing as npt

from ._progress import Progress, chunks
from ._validate import FloatArray
from .ik import IKSolutions, Status

if TYPE_CHECKING:
    from .robot import Criterion, Robot, SolverName

#: Rows per chunk by default (a multiple of ``Robot.ik_nearest``'s chunk).
CHUNK = 1 << 16
#: Every field of :class:`~sixr.IKSolutions` that a stream can write.
IK_FIELDS = (
    "q",
    "valid",
    "count",
    "residual",
    "status",
    "singular",
    "within_limits",
    "approximate",
    "flags",
)
#: Fields written to a directory/``.npz``/``.zarr`` output when ``fields`` is not given.
DEFAULT_FIELDS = ("q", "valid", "count", "residual", "status")

_FIELD_DTYPES: dict[str, npt.DTypeLike] = {
    "q": np.float64,
    "valid": np.bool_,
    "count": np.int64,
    "residual": np.float64,
    "status": np.uint8,
    "singular": np.bool_,
    "within_limits": np.bool_,
    "approximate": np.bool_,
    "flags": np.uint8,
}


def field_shape(name: str, n: int, k: int) -> tuple[int, ...]:
    """Shape of IK field ``name`` for ``n`` poses and ``k`` slots."""
    if name == "q":
        return (n, k, 6)
    if name in ("count", "status"):
        return (n,)
    return (n, k)


def peak_bytes(chunk: int, slots: int) -> int:
    """Bound on the working memory of a stream, bytes: one chunk of input poses and
    reference joints (128 + 48 B per row) and one chunk of every IK field (61 B per
    slot + 9 B per pose)."""
    return chunk * (128 + 48 + 9 + 61 * slots)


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


# --------------------------------------------------------------------------- inputs
class Source(Protocol):
    """Rows of an input, read a chunk at a time."""

    n: int

    def read(self, start: int, stop: int) -> FloatArray: ...


class _ArraySource:
    def __init__(self, arr: Any, tail: tuple[int, ...], name: str) -> None:
        shape = tuple(getattr(arr, "shape", ()))
        flat = int(np.prod(tail))
        if shape[1:] == tail or (len(tail) > 1 and shape[1:] == (flat,)):
            self.arr, self.n, self.tail = arr, int(shape[0]), tail
        else:
            t = ", ".join(map(str, tail))
            raise ValueError(f"{name}: expected shape (N, {t}), got {shape}")

    def read(self, start: int, stop: int) -> FloatArray:
        a = np.asarray(self.arr[start:stop], dtype=np.float64)
        return np.ascontiguousarray(a.reshape((stop - start, *self.tail)))


class NpyRows:
    """A ``.npy`` file read a few rows at a time with seek + read (no memory map, so
    pages read do not stay in the process). Array-like: ``shape``, ``dtype``,
    ``ndim`` and ``rows[a:b]`` (what ``dask.array.from_array`` needs); picklable,
    holding only the path."""

    def __init__(self, path: Path, name: str = "input") -> None:
        self.path = Path(path)
        with open(self.path, "rb") as f:
            version = np.lib.format.read_magic(f)
            if version == (1, 0):
                shape, fortran, dtype = np.lib.format.read_array_header_1_0(f)
            else:
                shape, fortran, dtype = np.lib.format.read_array_header_2_0(f)
            self.offset = f.tell()
        if fortran and len(shape) > 1:
            raise ValueError(f"{name}: {path} is Fortran-ordered; save it C-ordered")
        if dtype.kind not in "iuf" or len(shape) == 0:
            raise ValueError(f"{name}: {path}: expected an array of real numbers, got {dtype}")
        self.shape: tuple[int, ...] = tuple(shape)
        self.dtype: np.dtype[Any] = dtype
        self.ndim = len(shape)
        self.n = int(shape[0])
        self.row = int(np.prod(shape[1:]))

    def rows(self, start: int, stop: int) -> npt.NDArray[Any]:
        """Rows ``start:stop`` in the file's dtype."""
        count = max(0, stop - start) * self.row
        with open(self.path, "rb") as f:
            f.seek(self.offset + start * self.row * self.dtype.itemsize)
            a = np.fromfile(f, dtype=self.dtype, count=count)
        if a.size != count:
            raise ValueError(f"{self.path}: the file is shorter than its header says")
        return a.reshape((max(0, stop - start), *self.shape[1:]))

    def __getitem__(self, index: Any) -> npt.NDArray[Any]:
        if not isinstance(index, tuple):
            index = (index,)
        first = index[0] if index else slice(None)
        if not isinstance(first, slice) or first.step not in (None, 1):
            raise IndexError("NpyRows: the first index must be a contiguous slice")
        start, stop, _ = first.indices(self.n)
        key = (slice(None), *index[1:])
        return self.rows(start, stop)[key]


class _NpySource:
    """Rows of a ``.npy`` file as float64 items of shape ``tail``."""

    def __init__(self, path: Path, tail: tuple[int, ...], name: str) -> None:
        self.file = NpyRows(path, name)
        flat = int(np.prod(tail))
        shape = self.file.shape
        if not (shape[1:] == tail or (len(tail) > 1 and shape[1:] == (flat,))):
            t = ", ".join(map(str, tail))
            raise ValueError(f"{name}: {path}: expected shape (N, {t}), got {shape}")
        self.n, self.tail = self.file.n, tail

    def read(self, start: int, stop: int) -> FloatArray:
        a = self.file.rows(start, stop).reshape((stop - start, *self.tail))
        return np.ascontiguousarray(a, dtype=np.float64)


class _CsvSource:
    """A ``.csv`` file of one item per row (``#`` comments), read sequentially."""

    def __init__(self, path: Path, tail: tuple[int, ...], name: str) -> None:
        self.path, self.tail, self.name = path, tail, name
        self.width = int(np.prod(tail))
        with open(path, encoding="utf-8") as f:
            self.n = sum(1 for _ in self._rows(f))
        self._file: io.TextIOWrapper | None = None
        self._lines: Iterator[str] = iter(())
        self._next = 0

    @staticmethod
    def _rows(f: io.TextIOWrapper) -> Iterator[str]:
        for line in f:
            text = line.split("#", 1)[0].strip()
            if text:
                yield text

    def read(self, start: int, stop: int) -> FloatArray:
        if self._file is None or start != self._next:
            if self._file is not None:
                self._file.close()
            self._file = open(self.path, encoding="utf-8")
            self._lines = itertools.islice(self._rows(self._file), start, None)
        lines = list(itertools.islice(self._lines, stop - start))
        self._next = stop
        if stop >= self.n:
            self._file.close()
            self._file = None
        a = np.loadtxt(lines, delimiter=",", dtype=np.float64, ndmin=2)
        if a.shape[1] != self.width:
            raise ValueError(
                f"{self.name}: {self.path}: expected {self.width} values per row, got {a.shape[1]}"
            )
        return a.reshape((stop - start, *self.tail))


class Mapped:
    """A :class:`Source` whose chunks pass through ``fn`` (e.g. ``np.radians``)."""

    def __init__(self, src: Source, fn: Callable[[FloatArray], FloatArray]) -> None:
        self.src, self.fn, self.n = src, fn, src.n

    def read(self, start: int, stop: int) -> FloatArray:
        return np.ascontiguousarray(self.fn(self.src.read(start, stop)), dtype=np.float64)


def open_source(x: Any, tail: tuple[int, ...], name: str) -> Source:
    """An input as a :class:`Source` of rows of shape ``tail`` (see the module doc); a
    :class:`Source` passes through."""
    if isinstance(x, _ArraySource | _NpySource | _CsvSource | Mapped):
        return x
    if isinstance(x, str | os.PathLike):
        p = Path(x)
        if p.suffix == ".npy":
            return _NpySource(p, tail, name)
        if p.suffix in (".csv", ".txt"):
            return _CsvSource(p, tail, name)
        raise ValueError(f"{name}: {p}: expected a .npy or .csv file")
    if not hasattr(x, "shape"):
        x = np.asarray(x, dtype=np.float64)
    if len(x.shape) == len(tail) and tuple(x.shape) == tail:
        x = np.asarray(x)[None]
    return _ArraySource(x, tail, name)


# -------------------------------------------------------------------------- outputs
class _NpyWriter:
    """A ``.npy`` file written front to back."""

    def __init__(self, path: Path, shape: tuple[int, ...], dtype: npt.DTypeLike) -> None:
        self.path, self.dtype = path, np.dtype(dtype)
        header = {
            "descr": np.lib.format.dtype_to_descr(self.dtype),
            "fortran_order": False,
            "shape": shape,
        }
        self.f = open(path, "wb")
        np.lib.format.write_array_header_1_0(self.f, header)

    def write(self, start: int, stop: int, a: npt.ArrayLike) -> None:
        self.f.write(np.ascontiguousarray(a, dtype=self.dtype).data)

    def close(self) -> None:
        self.f.close()


class _CsvWriter:
    def __init__(self, path: Path) -> None:
        self.f = open(path, "w", encoding="utf-8")

    def write(self, start: int, stop: int, a: npt.ArrayLike) -> None:
        arr = np.asarray(a)
        np.savetxt(self.f, arr.reshape(arr.shape[0], -1), delimiter=",", fmt="%.17g")

    def close(self) -> None:
        self.f.close()


class _ArrayWriter:
    def __init__(self, target: Any, shape: tuple[int, ...], dtype: npt.DTypeLike, name: str):
        got = tuple(getattr(target, "shape", ()))
        if got != shape:
            raise ValueError(f"out[{name!r}]: expected shape {shape}, got {got}")
        have = getattr(target, "dtype", None)
        if have is not None and np.dtype(have) != np.dtype(dtype):
            raise ValueError(
                f"out[{name!r}]: expected dtype {np.dtype(dtype)}, got {np.dtype(have)} "
                "(values are not cast silently)"
            )
        self.target = target

    def write(self, start: int, stop: int, a: npt.ArrayLike) -> None:
        self.target[start:stop] = a

    def close(self) -> None:
        flush = getattr(self.target, "flush", None)
        if callable(flush):
            flush()


class _CallbackWriter:
    """A callable output; its ``close()``, if it has one, is called at the end."""

    def __init__(self, fn: Callable[[int, int, Any], object]) -> None:
        self.fn = fn

    def write(self, start: int, stop: int, a: Any) -> None:
        self.fn(start, stop, a)

    def close(self) -> None:
        close = getattr(self.fn, "close", None)
        if callable(close):
            close()


class _Writer(Protocol):
    def write(self, start: int, stop: int, a: Any) -> None: ...
    def close(self) -> None: ...


def array_writer(
    out: Any, shape: tuple[int, ...], dtype: npt.DTypeLike, name: str = "out"
) -> _Writer:
    """The writer of a one-array output (an array-like of ``shape``, a .npy/.csv
    path, or a callable ``out(start, stop, chunk)``)."""
    if callable(out) and not hasattr(out, "shape"):
        return _CallbackWriter(out)
    if isinstance(out, str | os.PathLike):
        p = Path(out)
        if p.suffix == ".npy":
            return _NpyWriter(p, shape, dtype)
        if p.suffix in (".csv", ".txt"):
            return _CsvWriter(p)
        raise ValueError(f"{name}: {p}: expected a .npy or .csv path")
    return _ArrayWriter(out, shape, dtype, name)


def _zarr_arrays(path: Path, shapes: dict[str, tuple[int, ...]], chunk: int) -> dict[str, Any]:
    try:
        import zarr
    except ImportError:
        raise ValueError(f"out: {path}: writing .zarr needs the zarr package") from None
    group = zarr.open_group(str(path), mode="w")
    make = getattr(group, "create_array", None) or group.create_dataset  # zarr 3 / zarr 2
    return {
        f: make(
            name=f,
            shape=shape,
            chunks=(min(chunk, max(shape[0], 1)), *shape[1:]),
            dtype=_FIELD_DTYPES[f],
        )
        for f, shape in shapes.items()
    }


class IKWriter:
    """The IK output of :func:`ik` (see the module doc): per-field writers, or one
    callback taking an IKSolutions. ``close(ok)`` finishes the files (an ``.npz`` is
    zipped only when ``ok``)."""

    def __init__(self, out: Any, n: int, k: int, fields: Sequence[str] | None, chunk: int):
        self.callback: Callable[[int, int, IKSolutions], object] | None = None
        self.writers: dict[str, _Writer] = {}
        self.npz: tuple[Path, Path] | None = None
        if fields is not None:
            bad = [f for f in fields if f not in IK_FIELDS]
            if bad:
                raise ValueError(f"fields: unknown {bad}; expected some of {', '.join(IK_FIELDS)}")
        if callable(out) and not isinstance(out, Mapping):
            self.callback = out
            return
        if isinstance(out, Mapping):
            if fields is not None:
                raise ValueError("fields: give the fields as the keys of out, not both")
            bad = [f for f in out if f not in IK_FIELDS]
            if bad:
                raise ValueError(f"out: unknown fields {bad}; expected some of {IK_FIELDS}")
            self.writers = {
                f: _ArrayWriter(a, field_shape(f, n, k), _FIELD_DTYPES[f], f)
                for f, a in out.items()
            }
            return
        if not isinstance(out, str | os.PathLike):
            raise ValueError(
                "out: expected a mapping {field: array}, a directory, a .npz or .zarr path, "
                f"or a callable; got {type(out).__name__}"
            )
        chosen = tuple(fields) if fields is not None else DEFAULT_FIELDS
        shapes = {f: field_shape(f, n, k) for f in chosen}
        p = Path(out)
        if p.suffix == ".zarr":
            self.writers = {
                f: _ArrayWriter(a, shapes[f], _FIELD_DTYPES[f], f)
                for f, a in _zarr_arrays(p, shapes, chunk).items()
            }
            return
        if p.suffix == ".npz":
            tmp = Path(tempfile.mkdtemp(prefix=f".{p.name}-", dir=p.parent))
            self.npz, directory = (p, tmp), tmp
        elif p.suffix:
            raise ValueError(f"out: {p}: expected a directory, a .npz or a .zarr path")
        else:
            p.mkdir(parents=True, exist_ok=True)
            directory = p
        self.writers = {
            f: _NpyWriter(directory / f"{f}.npy", shapes[f], _FIELD_DTYPES[f]) for f in chosen
        }

    def write(self, start: int, stop: int, sol: IKSolutions) -> None:
        if self.callback is not None:
            self.callback(start, stop, sol)
            return
        for f, w in self.writers.items():
            w.write(start, stop, getattr(sol, f))

    def close(self, ok: bool) -> None:
        for w in self.writers.values():
            w.close()
        if self.npz is None:
            return
        target, tmp = self.npz
        try:
            if ok:
                pack_npz(tmp, list(self.writers), target)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)


def pack_npz(directory: Path, names: Sequence[str], target: Path) -> None:
    """Zip ``<directory>/<name>.npy`` files into the ``.npz`` ``target`` (stored, not
    compressed: ``np.load`` reads it as if ``np.savez`` had written it)."""
    with zipfile.ZipFile(target, "w", zipfile.ZIP_STORED, allowZip64=True) as z:
        for name in names:
            z.write(directory / f"{name}.npy", f"{name}.npy")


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
