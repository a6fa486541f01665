"""The inputs and outputs of :mod:`sixr.stream`: row sources (arrays, ``.npy``,
memmaps, CSV) read a chunk at a time, and writers of IK/FK chunks (arrays, ``.npy``
directories, ``.npz``, zarr, CSV, callbacks). Public names are re-exported by
:mod:`sixr.stream`."""

from __future__ import annotations

import io
import itertools
import os
import shutil
import tempfile
import zipfile
from collections.abc import Callable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np
import numpy.typing as npt

from ._validate import FloatArray
from .ik import IKSolutions

if TYPE_CHECKING:
    pass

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

#: The dtype of each field (shared by the stream writers and the Dask outputs).
FIELD_DTYPES: dict[str, npt.DTypeLike] = {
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
            dtype=FIELD_DTYPES[f],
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
                f: _ArrayWriter(a, field_shape(f, n, k), FIELD_DTYPES[f], f) for f, a in out.items()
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
                f: _ArrayWriter(a, shapes[f], FIELD_DTYPES[f], f)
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
            f: _NpyWriter(directory / f"{f}.npy", shapes[f], FIELD_DTYPES[f]) for f in chosen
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
