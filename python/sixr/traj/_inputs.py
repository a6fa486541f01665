"""Input policy of the trajectory constructors, shared by :mod:`sixr.traj` and its
numpy reference :mod:`sixr.reference.traj`.

Both implementations accept the same inputs and raise the same ``ValueError`` for bad
ones, naming the argument; the checks live here so that the contracts cannot drift.
Each function returns the checked value (float64 arrays, C-contiguous) or raises.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from .._validate import FloatArray, as_float64


def _finite(arr: FloatArray, name: str) -> FloatArray:
    if not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(arr))[0]
        where = tuple(int(i) for i in bad)
        raise ValueError(
            f"{name}: contains NaN or inf (at index {where[0] if len(where) == 1 else where})"
        )
    return arr


def joint_vector(x: npt.ArrayLike, name: str, n: int | None = None) -> FloatArray:
    """One value per joint: a scalar (one joint) or shape ``(n,)``, finite."""
    arr = as_float64(x, name)
    if arr.ndim == 0:
        arr = arr.reshape(1)
    if arr.ndim != 1:
        raise ValueError(f"{name}: expected one value per joint, shape (n,), got shape {arr.shape}")
    if arr.size == 0:
        raise ValueError(f"{name}: needs at least one joint, got shape {arr.shape}")
    if n is not None and arr.shape[0] != n:
        raise ValueError(
            f"{name}: expected {n} values (one per joint, like q0), got shape {arr.shape}"
        )
    return _finite(arr, name)


def move_ends(q0: npt.ArrayLike, qf: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Start and goal of a point-to-point move: two joint vectors of one length n."""
    a = joint_vector(q0, "q0")
    return a, joint_vector(qf, "qf", a.shape[0])


def optional_vector(x: npt.ArrayLike | None, name: str, n: int) -> FloatArray:
    """Per-joint values that default to zeros; a scalar applies to every joint."""
    if x is None:
        return np.zeros(n)
    arr = as_float64(x, name)
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    return joint_vector(arr, name, n)


def positive_duration(T: object, name: str = "duration") -> float:
    """A finite duration > 0 in seconds."""
    try:
        if isinstance(T, (str, bytes)):
            raise TypeError
        value = float(T)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a number of seconds, got {T!r}") from None
    if not np.isfinite(value) or value <= 0.0:
        raise ValueError(f"{name}: must be finite and > 0 seconds, got {value}")
    return value


def point_list(x: npt.ArrayLike, name: str = "points", min_k: int = 2) -> FloatArray:
    """Points as ``(K, n)`` with K ≥ ``min_k``; a 1-D array is K points of one joint."""
    arr = as_float64(x, name)
    if arr.ndim == 1:
        arr = arr.reshape(-1, 1)
    if arr.ndim != 2 or arr.shape[1] == 0:
        raise ValueError(f"{name}: expected shape (K, n) (K points of n joints), got {arr.shape}")
    if arr.shape[0] < min_k:
        raise ValueError(f"{name}: needs at least {min_k} points, got shape {arr.shape}")
    return _finite(np.ascontiguousarray(arr), name)


def time_list(x: npt.ArrayLike, name: str = "times", k: int | None = None) -> FloatArray:
    """Point times ``(K,)``: finite, starting at 0, strictly increasing."""
    arr = as_float64(x, name)
    if arr.ndim != 1:
        raise ValueError(f"{name}: expected shape (K,), got {arr.shape}")
    if k is not None and arr.shape[0] != k:
        raise ValueError(f"{name}: expected {k} values (one per point), got {arr.shape[0]}")
    if arr.shape[0] < 2:
        raise ValueError(f"{name}: needs at least 2 values, got {arr.shape[0]}")
    _finite(arr, name)
    if arr[0] != 0.0:
        raise ValueError(f"{name}: must start at 0 (trajectories run from t = 0), got {arr[0]}")
    steps = np.diff(arr)
    if np.any(steps <= 0):
        i = int(np.argmax(steps <= 0))
        raise ValueError(
            f"{name}: must be strictly increasing, got {name}[{i + 1}] = {arr[i + 1]} "
            f"after {name}[{i}] = {arr[i]}"
        )
    return arr


def sample_times(t: npt.ArrayLike) -> tuple[FloatArray, bool]:
    """Times to sample: a scalar (single flag set) or shape ``(M,)``, finite."""
    arr = as_float64(t, "t")
    single = arr.ndim == 0
    if single:
        arr = arr.reshape(1)
    if arr.ndim != 1:
        raise ValueError(f"t: expected a scalar or shape (M,), got shape {arr.shape}")
    return _finite(arr, "t"), single


def fraction(x: object, name: str, low: float, high: float, *, closed_high: bool) -> float:
    """A number in ``(low, high)`` or ``(low, high]``."""
    try:
        if isinstance(x, (str, bytes)):
            raise TypeError
        value = float(x)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a number, got {x!r}") from None
    ok = value > low and (value <= high if closed_high else value < high)
    if not ok:
        bracket = "]" if closed_high else ")"
        raise ValueError(f"{name}: must be in ({low}, {high}{bracket}, got {value}")
    return value
