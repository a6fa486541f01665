"""Scale-out with Dask (extra ``dask``): FK, IK and nearest-solution IK of chunked dask
arrays, one task per block running the same Rust kernels as the in-memory calls.

>>> import dask.array as da, numpy as np, sixr, sixr.dask
>>> robot = sixr.Robot.ur5()
>>> T = da.from_array(robot.fk(np.zeros((1000, 6))), chunks=(250, 4, 4))
>>> sol = sixr.dask.ik(robot, T)              # lazy: DaskIKSolutions of dask arrays
>>> sol.q.shape, sol.q.numblocks
((1000, 8, 6), (4, 1, 1))
>>> int(sol.count.sum().compute())
6000

The robot enters the graph once, as one key that every block task depends on (a
distributed scheduler sends it to each worker once), not inside every task. Each
block's result is bit for bit the in-memory call's on the same rows: each pose is
solved independently of its neighbours.

Rows may be chunked freely; the trailing axes (4, 4) and (6,) are made one chunk.
The IK fields come from one task per block: computing several of them together
(``sol.compute()``, ``dask.compute(sol.q, sol.count)``, one ``da.store``/``to_npy``
call) runs the IK once.

Threads: each task's core call releases the GIL and runs on the worker process's
pool: all cores, or ``RAYON_NUM_THREADS``, or the ``sixr.threads(n)`` in effect when
the graph is built (``with sixr.threads(4): sol = sixr.dask.ik(robot, T)``: every
block task then runs on 4 threads). Run workers with one dask thread each
(``threads_per_worker=1``, ``dask worker --nthreads 1``) so the pools do not compete.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np
import numpy.typing as npt

try:
    import dask
    import dask.array as da
    from dask.base import tokenize
    from dask.delayed import Delayed
except ImportError as e:  # pragma: no cover - the extra is installed in the test runs
    raise ImportError(f"sixr.dask needs the 'dask' extra: pip install 'sixr[dask]' ({e})") from e

from ._stream_io import FIELD_DTYPES
from ._threads import threads
from .ik import IKSolutions
from .stream import CHUNK, NpyRows, slots

if TYPE_CHECKING:
    from .robot import Criterion, Robot, SolverName

__all__ = ["CHUNK", "DaskIKSolutions", "fk", "from_npy", "ik", "ik_nearest", "to_npy"]


class DaskIKSolutions(NamedTuple):
    """:class:`~sixr.IKSolutions` as lazy dask arrays (same fields, shapes, dtypes;
    chunked like the poses along the first axis)."""

    q: da.Array
    valid: da.Array
    count: da.Array  # type: ignore[assignment]  # shadows tuple.count
    residual: da.Array
    status: da.Array
    singular: da.Array
    within_limits: da.Array
    approximate: da.Array
    solver: str
    flags: da.Array

    def arrays(self) -> dict[str, da.Array]:
        """The array fields by name."""
        return {f: getattr(self, f) for f in ARRAY_FIELDS}

    def compute(self, **kwargs: Any) -> IKSolutions:
        """Compute every field (the IK runs once per block) into an IKSolutions;
        ``kwargs`` go to ``dask.compute`` (e.g. ``scheduler=``)."""
        values = dask.compute(*self.arrays().values(), **kwargs)
        return IKSolutions(**dict(zip(ARRAY_FIELDS, values, strict=True)), solver=self.solver)


#: The array fields of :class:`DaskIKSolutions` (all but ``solver``), in order.
ARRAY_FIELDS = tuple(f for f in DaskIKSolutions._fields if f != "solver")


def robot_in_graph(robot: Robot) -> Delayed:
    """The robot as one graph key (named by a token of its parameters)."""
    token = tokenize(robot.to_dict())
    robot_key: Delayed = dask.delayed(robot, name=f"sixr-robot-{token}", traverse=False)
    return robot_key


def _rows(x: Any, tail: tuple[int, ...], name: str) -> da.Array:
    """A dask array of shape (N, *tail) with one chunk along the trailing axes."""
    if not isinstance(x, da.Array):
        x = np.asarray(x, dtype=np.float64)
        if x.ndim == len(tail) + 1:
            x = da.from_array(x, chunks=(CHUNK, *tail))
    if x.ndim != len(tail) + 1 or tuple(x.shape[1:]) != tail:
        t = ", ".join(map(str, tail))
        raise ValueError(f"{name}: expected a dask array of shape (N, {t}), got {x.shape}")
    if x.dtype != np.float64:
        x = x.astype(np.float64)
    return x.rechunk({i + 1: -1 for i in range(len(tail))})


# ----------------------------------------------------------------- block functions
# ``n_threads``: the ``sixr.threads`` request when the graph was built (a worker runs
# in another thread or process, where the caller's context does not reach).
def _fk_block(
    q: npt.NDArray[np.float64], *, robot: Robot, n_threads: int | None = None
) -> npt.NDArray[np.float64]:
    with threads(n_threads):
        return robot.fk(q)


def _ik_block(
    T: npt.NDArray[np.float64],
    *args: Any,
    robot: Robot,
    q_ref: Any = None,
    n_threads: int | None = None,
    **kw: Any,
) -> tuple[Any, ...]:
    with threads(n_threads):
        sol = robot.ik(T, q_ref=args[0] if args else q_ref, **kw)
    return tuple(getattr(sol, f) for f in ARRAY_FIELDS)


def _nearest_block(
    T: npt.NDArray[np.float64],
    *args: Any,
    robot: Robot,
    q_ref: Any = None,
    n_threads: int | None = None,
    **kw: Any,
) -> npt.NDArray[np.float64]:
    with threads(n_threads):
        return robot.ik_nearest(T, args[0] if args else q_ref, **kw)


# ---------------------------------------------------------------------------- API
def fk(robot: Robot, q: Any) -> da.Array:
    """Lazy FK: ``q`` dask array (N, 6), radians → dask array (N, 4, 4)."""
    qs = _rows(q, (6,), "q")
    out: da.Array = da.apply_gufunc(
        _fk_block,
        "(j)->(a,b)",
        qs,
        robot=robot_in_graph(robot),
        n_threads=threads.current(),
        output_dtypes=np.float64,
        output_sizes={"a": 4, "b": 4},
    )
    return out


def _ref_args(q_ref: Any, poses: da.Array) -> tuple[tuple[da.Array, ...], dict[str, Any]]:
    """A (6,) reference goes to every task as a small constant, an (N, 6) one is a
    second gufunc input chunked like the poses."""
    if q_ref is None:
        return (), {}
    if not isinstance(q_ref, da.Array) and np.shape(q_ref) == (6,):
        return (), {"q_ref": np.ascontiguousarray(q_ref, dtype=np.float64)}
    ref = _rows(q_ref, (6,), "q_ref")
    if ref.shape[0] != poses.shape[0]:
        raise ValueError(f"q_ref: expected shape (6,) or ({poses.shape[0]}, 6), got {ref.shape}")
    return (ref.rechunk({0: poses.chunks[0]}),), {}


def ik(
    robot: Robot,
    T: Any,
    *,
    solver: SolverName = "auto",
    q_ref: Any = None,
    approximate: bool = False,
    max_deviation: float | None = None,
    polish: bool = True,
) -> DaskIKSolutions:
    """Lazy IK of every pose: ``T`` dask array (N, 4, 4) → :class:`DaskIKSolutions`.

    ``solver``, ``q_ref`` ((6,) or a dask/numpy (N, 6) array), ``approximate``,
    ``max_deviation`` and ``polish`` are those of :meth:`sixr.Robot.ik`.
    """
    poses = _rows(T, (4, 4), "T")
    k = slots(robot, solver, approximate)
    name = robot.solver if solver == "auto" else solver
    refs, const = _ref_args(q_ref, poses)
    cores = {"q": "(k,l)", "count": "()", "status": "()"}
    signature = (
        "(i,j)" + ",(m)" * len(refs) + "->" + ",".join(cores.get(f, "(k)") for f in ARRAY_FIELDS)
    )
    outs = da.apply_gufunc(
        _ik_block,
        signature,
        poses,
        *refs,
        robot=robot_in_graph(robot),
        solver=solver,
        approximate=approximate,
        max_deviation=max_deviation,
        polish=polish,
        n_threads=threads.current(),
        **const,
        output_dtypes=[FIELD_DTYPES[f] for f in ARRAY_FIELDS],
        output_sizes={"k": k, "l": 6},
    )
    return DaskIKSolutions(**dict(zip(ARRAY_FIELDS, outs, strict=True)), solver=name)


def ik_nearest(
    robot: Robot,
    T: Any,
    q_ref: Any,
    weights: npt.ArrayLike | None = None,
    *,
    criterion: Criterion = "distance",
    vmax: npt.ArrayLike | None = None,
    limits: bool = True,
    solver: SolverName = "auto",
) -> da.Array:
    """Lazy :meth:`sixr.Robot.ik_nearest`: ``T`` (N, 4, 4), ``q_ref`` (6,) or (N, 6) →
    dask array (N, 6), NaN rows where no solution qualifies. Poses are independent
    here; to follow one branch along a path (``sequential=True``) use
    :func:`sixr.stream.ik_nearest`, which is sequential by nature."""
    poses = _rows(T, (4, 4), "T")
    refs, const = _ref_args(q_ref, poses)
    if not refs and not const:
        raise ValueError("q_ref: expected shape (6,) or (N, 6), got None")
    out: da.Array = da.apply_gufunc(
        _nearest_block,
        "(i,j)" + ",(m)" * len(refs) + "->(l)",
        poses,
        *refs,
        robot=robot_in_graph(robot),
        weights=None if weights is None else np.asarray(weights, dtype=np.float64),
        criterion=criterion,
        vmax=None if vmax is None else np.asarray(vmax, dtype=np.float64),
        limits=limits,
        solver=solver,
        n_threads=threads.current(),
        **const,
        output_dtypes=np.float64,
        output_sizes={"l": 6},
    )
    return out


# ------------------------------------------------------------------------- files
def from_npy(path: str | os.PathLike[str], chunk: int = CHUNK) -> da.Array:
    """A ``.npy`` file as a dask array chunked by ``chunk`` rows. The tasks hold the
    path, not the data: each worker reads its rows, so the file must be on storage
    the workers see (the same machine, or a shared filesystem)."""
    rows = NpyRows(Path(path))
    return da.from_array(rows, chunks=(chunk, *rows.shape[1:]), asarray=True)


class _NpyTarget:
    """Slice assignment into a preallocated ``.npy`` file (for ``da.store``): rows
    written with seek + write by whichever worker computed them."""

    def __init__(self, path: Path, shape: tuple[int, ...], dtype: np.dtype[Any]) -> None:
        self.path, self.shape, self.dtype = path, shape, dtype
        self.row = int(np.prod(shape[1:])) * dtype.itemsize
        header = {
            "descr": np.lib.format.dtype_to_descr(dtype),
            "fortran_order": False,
            "shape": shape,
        }
        with open(path, "wb") as f:
            np.lib.format.write_array_header_1_0(f, header)
            self.offset = f.tell()
            f.truncate(self.offset + shape[0] * self.row)

    def __setitem__(self, region: tuple[slice, ...], value: npt.NDArray[Any]) -> None:
        rows = region[0]
        for ax, sl in enumerate(region[1:], start=1):
            if (sl.start or 0) != 0 or (sl.stop is not None and sl.stop != self.shape[ax]):
                raise ValueError("to_npy: arrays must be chunked along the first axis only")
        with open(self.path, "r+b") as f:
            f.seek(self.offset + (rows.start or 0) * self.row)
            f.write(np.ascontiguousarray(value, dtype=self.dtype).data)


def to_npy(
    arrays: da.Array | Mapping[str, da.Array],
    path: str | os.PathLike[str],
    *,
    compute: bool = True,
) -> Any:
    """Write a dask array to a ``.npy`` file, or a mapping of them to ``<dir>/<name>.npy``
    files, from the workers (which must see ``path``). Arrays of one IK (the fields of
    a :class:`DaskIKSolutions`) stored in one call share their IK tasks.

    Returns what ``dask.array.store`` returns: None, or a Delayed with
    ``compute=False`` (to compute together with other results).
    """
    p = Path(path)
    if isinstance(arrays, da.Array):
        items = {p.name: (arrays, p)}
    else:
        p.mkdir(parents=True, exist_ok=True)
        items = {name: (a, p / f"{name}.npy") for name, a in arrays.items()}
    sources: list[da.Array] = []
    targets: list[Any] = []
    for a, file in items.values():
        a = a.rechunk({i: -1 for i in range(1, a.ndim)})
        sources.append(a)
        targets.append(_NpyTarget(file, tuple(int(s) for s in a.shape), np.dtype(a.dtype)))
    return da.store(sources, targets, lock=False, compute=compute)
