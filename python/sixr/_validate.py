"""Input coercion policy of the Python layer.

The compiled core accepts only float64, C-contiguous arrays of the exact shape. Here
everything else a user may pass (lists, ints, float32, Fortran order, strided views)
is converted once; wrong shapes raise ``ValueError`` naming the expected shape.
Good input (float64, C-contiguous) passes through without a copy.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]
_F64 = np.dtype(np.float64)


def as_float64(x: npt.ArrayLike, name: str) -> FloatArray:
    """Real numbers as an aligned, C-contiguous float64 array of the same rank (scalars
    stay 0-D, unlike ``np.ascontiguousarray``, so that a scalar can broadcast)."""
    if type(x) is np.ndarray and x.dtype == _F64 and x.flags.carray:
        # Already so (the common case): 0.2 µs here against 1.3 µs for np.require.
        return x
    arr = np.asarray(x)
    if arr.dtype.kind not in "iuf":
        raise ValueError(f"{name}: expected real numbers, got an array of dtype {arr.dtype}")
    # Buffers unpickled from another process (e.g. a dask worker's task arguments) can
    # be C-contiguous yet misaligned, which the core refuses: "A" copies those.
    return np.require(arr, dtype=np.float64, requirements=["C", "A"])


_as_float64 = as_float64


def as_batch(x: npt.ArrayLike, name: str, tail: tuple[int, ...]) -> tuple[FloatArray, bool]:
    """Coerce ``x`` to a float64 C-contiguous ``(N, *tail)`` array.

    Returns the array and whether the input was a single item of shape ``tail``
    (promoted to ``(1, *tail)``; the caller squeezes the result back).
    """
    arr = _as_float64(x, name)
    if arr.shape == tail:
        return arr.reshape((1, *tail)), True
    if arr.ndim == len(tail) + 1 and arr.shape[1:] == tail:
        return arr, False
    t = ", ".join(str(k) for k in tail)
    raise ValueError(f"{name}: expected shape {tail} or (N, {t}), got {arr.shape}")


def as_joints(q: npt.ArrayLike, name: str = "q") -> tuple[FloatArray, bool]:
    """``(6,)`` or ``(N, 6)`` joint angles (radians) → ``(N, 6)`` float64, single flag."""
    return as_batch(q, name, (6,))


def as_poses(T: npt.ArrayLike, name: str = "T") -> tuple[FloatArray, bool]:
    """``(4, 4)`` or ``(N, 4, 4)`` homogeneous poses → ``(N, 4, 4)`` float64, single flag."""
    return as_batch(T, name, (4, 4))


def as_six(x: npt.ArrayLike | None, name: str, default: float) -> list[float]:
    """Six per-joint values as a list (``None`` → six times ``default``)."""
    if x is None:
        return [default] * 6
    arr = _as_float64(x, name)
    if arr.shape == ():
        arr = np.full(6, float(arr))
    if arr.shape != (6,):
        raise ValueError(f"{name}: expected 6 values (one per joint), got shape {arr.shape}")
    return [float(v) for v in arr]


def as_transform(x: npt.ArrayLike | None, name: str) -> list[float]:
    """A 4×4 homogeneous transform as 16 row-major values (``None`` → identity)."""
    if x is None:
        return [float(v) for v in np.eye(4).ravel()]
    arr = _as_float64(x, name)
    if arr.shape != (4, 4):
        raise ValueError(f"{name}: expected a (4, 4) homogeneous transform, got shape {arr.shape}")
    return [float(v) for v in arr.ravel()]


def describe_array(x: object) -> str:
    """What ``x`` is, for an error message: "a float32 array of shape (3, 4, 4)", "a
    Fortran-order float64 array of shape …", "a list"."""
    if not isinstance(x, np.ndarray):
        return f"a {type(x).__name__}"
    layout = "" if x.flags.c_contiguous else "non-C-contiguous "
    return f"a {layout}{x.dtype} array of shape {x.shape}"
