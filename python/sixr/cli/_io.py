"""Array files for the CLI: ``.npy`` and ``.csv`` (one row per item)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import numpy.typing as npt

from .._validate import FloatArray


def load_array(path: str | Path) -> FloatArray:
    """Read a ``.npy`` file, or a ``.csv`` file of comma-separated rows (``#`` comments)."""
    p = Path(path)
    if p.suffix not in (".npy", ".csv", ".txt"):
        raise ValueError(f"{p}: expected a .npy or .csv file")
    try:
        if p.suffix == ".npy":
            return np.asarray(np.load(p, allow_pickle=False), dtype=np.float64)
        return np.atleast_2d(np.loadtxt(p, delimiter=",", dtype=np.float64, comments="#"))
    except (OSError, EOFError, ValueError) as e:
        # Missing, unreadable, empty or malformed: one error naming the file.
        what = "empty file" if p.is_file() and p.stat().st_size == 0 else str(e)
        raise ValueError(f"{p}: cannot read an array from it ({what})") from e


def save_array(path: str | Path, a: npt.ArrayLike) -> None:
    """Write ``a`` as ``.npy``, or as ``.csv`` with one row per leading index."""
    p = Path(path)
    arr = np.asarray(a)
    if p.suffix == ".npy":
        np.save(p, arr)
    elif p.suffix in (".csv", ".txt"):
        np.savetxt(
            p,
            arr.reshape(arr.shape[0], -1) if arr.ndim > 1 else arr[None],
            delimiter=",",
            fmt="%.17g",
        )
    else:
        raise ValueError(f"{p}: expected a .npy or .csv file")
