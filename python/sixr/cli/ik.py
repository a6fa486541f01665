"""``sixr ik``: inverse kinematics of poses read from a file, of any size.

Without ``--scheduler`` the poses stream through :mod:`sixr.stream` (a chunk in
memory at a time); with ``--scheduler ADDRESS`` they are solved on a Dask cluster
through :mod:`sixr.dask`, whose workers read the input and write the output files
themselves (so both must be on storage the workers see).
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from .. import stream
from ..ik import IKSolutions, Status
from ..robot import Robot
from ._robot import add_robot_arguments, robot_from_args

#: Fields the CLI writes unless --fields says otherwise.
CLI_FIELDS = ("q", "valid", "count", "residual", "status", "singular", "within_limits")


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "ik",
        help="inverse kinematics of poses in a .npy/.csv file",
        description="Reads poses: (N, 4, 4) or (N, 16) from .npy, or N rows of 16 row-major "
        "values from .csv. Without --nearest, writes every solution (q (N, K, 6), valid, "
        "count, residual, status, ...) to an .npz file, a directory of .npy files, or a "
        ".zarr group. With --nearest Q_REF, writes the best solution per pose (N, 6) to "
        ".npy/.csv (NaN rows where none is inside the joint limits). Files of any size: "
        "--chunk poses are in memory at a time; --scheduler runs on a Dask cluster.",
    )
    p.add_argument("input", help="poses, .npy or .csv")
    p.add_argument(
        "-o", "--output", required=True, help="output: .npz, a directory, .zarr (or .npy/.csv)"
    )
    add_robot_arguments(p)
    p.add_argument("--solver", default="auto", choices=["auto", "spherical", "parallel", "general"])
    p.add_argument("--nearest", metavar="Q_REF", help="six comma-separated reference angles")
    p.add_argument(
        "--sequential",
        action="store_true",
        help="with --nearest: follow one branch along the poses (a path)",
    )
    p.add_argument("--degrees", action="store_true", help="angles in and out are in degrees")
    p.add_argument(
        "--fields",
        default=",".join(CLI_FIELDS),
        help=f"comma-separated solution fields to write (of {', '.join(stream.IK_FIELDS)})",
    )
    p.add_argument("--chunk", type=int, default=stream.CHUNK, help="poses per chunk")
    p.add_argument("--progress", action="store_true", help="show progress on stderr")
    p.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run on the Dask cluster at ADDRESS (e.g. tcp://10.0.0.5:8786; needs the 'dask' "
        "extra); the workers read the .npy input and write the output",
    )
    p.set_defaults(func=run)


def _reference(args: argparse.Namespace) -> np.ndarray:
    ref = np.array([float(v) for v in args.nearest.split(",")])
    if ref.shape != (6,):
        raise ValueError(f"--nearest: expected 6 comma-separated values, got {args.nearest!r}")
    return np.radians(ref) if args.degrees else ref


def _fields(args: argparse.Namespace) -> tuple[str, ...]:
    fields = tuple(f.strip() for f in args.fields.split(",") if f.strip())
    bad = [f for f in fields if f not in stream.IK_FIELDS]
    if bad or not fields:
        raise ValueError(f"--fields: expected some of {', '.join(stream.IK_FIELDS)}, got {bad}")
    return fields


def _summary(n: int, solver: str, solutions: int, status_counts: dict[str, int]) -> str:
    per = solutions / n if n else 0.0
    none = sum(v for k, v in status_counts.items() if k in ("UNREACHABLE", "INVALID"))
    return (
        f"{n} poses, solver {solver}: {solutions} solutions ({per:.2f} per pose), "
        f"{none} without any"
    )


def run(args: argparse.Namespace) -> int:
    robot = robot_from_args(args)
    out = Path(args.output)
    if args.nearest is not None:
        if out.suffix not in (".npy", ".csv"):
            raise ValueError(f"{out}: with --nearest the output is a .npy or .csv file")
    elif out.suffix in (".npy", ".csv"):
        raise ValueError(
            f"{out}: all solutions are written to an .npz file, a directory or a .zarr group "
            "(or use --nearest)"
        )
    if args.scheduler:
        return _run_dask(args, robot, out)
    src = stream.open_source(args.input, (4, 4), args.input)
    progress = args.progress or None
    if args.nearest is not None:
        s = stream.ik_nearest(
            robot,
            src,
            _reference(args),
            out if not args.degrees else _degrees_writer(out, src.n),
            chunk=args.chunk,
            sequential=args.sequential,
            solver=args.solver,
            progress=progress,
        )
        print(f"{s.n} poses: a solution inside the limits for {s.solutions}")
        return 0
    k = stream.slots(robot, args.solver)
    writer = stream.IKWriter(out, src.n, k, _fields(args), args.chunk)

    def emit(start: int, stop: int, sol: IKSolutions) -> None:
        writer.write(start, stop, sol._replace(q=np.degrees(sol.q)) if args.degrees else sol)

    ok = False
    try:
        s = stream.ik(robot, src, emit, chunk=args.chunk, solver=args.solver, progress=progress)
        ok = True
    finally:
        writer.close(ok)
    name = robot.solver if args.solver == "auto" else args.solver
    print(_summary(s.n, name, s.solutions, s.status_counts))
    return 0


def _degrees_writer(out: Path, n: int) -> Any:
    """An (N, 6) output that converts each chunk to degrees."""
    writer = stream.array_writer(out, (n, 6), np.float64)

    class Degrees:
        def __call__(self, start: int, stop: int, q: np.ndarray) -> None:
            writer.write(start, stop, np.degrees(q))

        def close(self) -> None:
            writer.close()

    return Degrees()


def _run_dask(args: argparse.Namespace, robot: Robot, out: Path) -> int:
    try:
        import dask.array as da
        from distributed import Client, progress
    except ImportError:
        raise ValueError("--scheduler needs the 'dask' extra: pip install 'sixr[dask]'") from None
    from .. import dask as sd

    if Path(args.input).suffix != ".npy":
        raise ValueError(f"{args.input}: --scheduler reads .npy input (the workers read its rows)")
    if args.sequential:
        raise ValueError("--sequential follows the poses in order: run it without --scheduler")
    T = sd.from_npy(args.input, args.chunk)
    if T.ndim == 2 and T.shape[1] == 16:
        T = T.reshape((T.shape[0], 4, 4))
    with Client(args.scheduler) as client:
        tmp: Path | None = None
        if args.nearest is not None:
            q = sd.ik_nearest(robot, T, _reference(args), solver=args.solver)
            q = da.degrees(q) if args.degrees else q
            if out.suffix == ".csv":
                raise ValueError(f"{out}: --scheduler writes .npy files")
            jobs = [sd.to_npy(q, out, compute=False), da.isfinite(q).all(-1).sum()]
        else:
            sol = sd.ik(robot, T, solver=args.solver)
            sol = sol._replace(q=da.degrees(sol.q)) if args.degrees else sol
            arrays = {f: getattr(sol, f) for f in _fields(args)}
            if out.suffix == ".zarr":
                store = [
                    da.to_zarr(a, str(out), component=f, compute=False, overwrite=True)
                    for f, a in arrays.items()
                ]
            else:
                directory = out
                if out.suffix == ".npz":
                    tmp = directory = Path(tempfile.mkdtemp(prefix=f".{out.name}-", dir=out.parent))
                store = [sd.to_npy(arrays, directory, compute=False)]
            status = da.bincount(sol.status, minlength=len(Status))
            jobs = [*store, sol.count.sum(), status]
        try:
            futures = client.compute(jobs)
            if args.progress:
                progress(futures)
            results = client.gather(futures)
            if tmp is not None:
                stream.pack_npz(tmp, list(arrays), out)
        finally:
            if tmp is not None:
                shutil.rmtree(tmp, ignore_errors=True)
        n = int(T.shape[0])
        if args.nearest is not None:
            print(f"{n} poses: a solution inside the limits for {int(results[-1])}")
            return 0
        counts = {Status(i).name: int(c) for i, c in enumerate(results[-1]) if c}
        print(_summary(n, sol.solver, int(results[-2]), counts))
    return 0
