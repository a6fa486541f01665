"""Inverse-kinematics results: :class:`IKSolutions` and the per-pose :class:`Status`."""

from __future__ import annotations

import enum
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from . import _core
from ._validate import FloatArray

#: Bits of the per-slot flag byte returned by the core (values defined by the core).
FLAG_VALID: int = _core.FLAG_BITS["VALID"]
FLAG_SINGULAR: int = _core.FLAG_BITS["SINGULAR"]
FLAG_IN_LIMITS: int = _core.FLAG_BITS["IN_LIMITS"]
FLAG_APPROXIMATE: int = _core.FLAG_BITS["APPROXIMATE"]


class Status(enum.IntEnum):
    """Outcome of one pose (``IKSolutions.status``); the codes are the core's."""

    OK = _core.STATUS_CODES["OK"]
    """At least one solution inside the joint limits; none singular."""
    SINGULAR = _core.STATUS_CODES["SINGULAR"]
    """Solutions found; at least one is at (or within 1e-7 of) a singular configuration:
    a representative of a continuum of solutions or of a double root."""
    OUTSIDE_LIMITS = _core.STATUS_CODES["OUTSIDE_LIMITS"]
    """Solutions exist, but none inside the joint limits."""
    UNREACHABLE = _core.STATUS_CODES["UNREACHABLE"]
    """No solution: the pose is out of reach (``count == 0``)."""
    APPROXIMATE = _core.STATUS_CODES["APPROXIMATE"]
    """Out of reach; the slots hold the nearest reachable configurations
    (``approximate=True``), their residual is the deviation."""
    INVALID = _core.STATUS_CODES["INVALID"]
    """The input pose is not a finite rigid transform (within 1e-6)."""


class IKSolutions(NamedTuple):
    """All IK solutions of a batch of poses, in fixed-size arrays.

    For ``N`` poses and a solver with ``K`` slots (8 closed form, 16 general); a single
    ``(4, 4)`` pose drops the leading ``N`` axis.

    Attributes
    ----------
    q : ndarray, shape (N, K, 6)
        Joint angles in radians, wrapped to (−π, π]; NaN in empty slots.
    valid : ndarray of bool, shape (N, K)
        The slot holds a solution (residual ≤ 1e-10·L, or an accepted approximation).
    count : ndarray of int, shape (N,)
        Number of valid slots.
    residual : ndarray, shape (N, K)
        Pose error of each solution in the robot's length unit,
        ``max(|p − p*|, L·|log(R* Rᵀ)|)`` with ``L = robot.scale``; NaN in empty slots.
    status : ndarray of uint8, shape (N,)
        Per-pose :class:`Status`.
    singular : ndarray of bool, shape (N, K)
        The solution is at or near a singular configuration.
    within_limits : ndarray of bool, shape (N, K)
        Some 2π-equivalent of the solution is inside the joint limits.
    approximate : ndarray of bool, shape (N, K)
        The slot approximates an unreachable pose.
    solver : str
        The solver family used (``"spherical"``, ``"parallel"`` or ``"general"``).
    flags : ndarray of uint8, shape (N, K)
        The same per-slot facts as bits: ``FLAG_VALID | FLAG_SINGULAR |
        FLAG_IN_LIMITS | FLAG_APPROXIMATE``.
    """

    q: FloatArray
    valid: npt.NDArray[np.bool_]
    count: npt.NDArray[np.intp]  # type: ignore[assignment]  # shadows tuple.count
    residual: FloatArray
    status: npt.NDArray[np.uint8]
    singular: npt.NDArray[np.bool_]
    within_limits: npt.NDArray[np.bool_]
    approximate: npt.NDArray[np.bool_]
    solver: str
    flags: npt.NDArray[np.uint8]

    def for_pose(self, i: int | None = None) -> FloatArray:
        """The valid solutions of pose ``i`` (or of the single pose), shape (count, 6)."""
        if self.q.ndim == 2:
            if i not in (None, 0):
                raise IndexError("single-pose result: use for_pose() or for_pose(0)")
            return self.q[self.valid]
        if i is None:
            raise ValueError("for_pose: give the pose index i for a batch result")
        return self.q[i][self.valid[i]]


class Selection(NamedTuple):
    """One chosen solution per pose (see :meth:`sixr.Robot.select`).

    Attributes
    ----------
    q : ndarray, shape (N, 6)
        Chosen joint angles (radians), each joint the 2π-equivalent nearest to the
        reference (inside the limits when they apply); NaN where nothing qualifies.
    slot : ndarray of int64, shape (N,)
        Slot of the chosen solution in the :class:`IKSolutions`, −1 where none.
    cost : ndarray, shape (N,)
        Its cost (weighted distance in rad, or move time in s); NaN where none.
    """

    q: FloatArray
    slot: npt.NDArray[np.int64]
    cost: FloatArray


def make_solutions(
    q: FloatArray,
    residual: FloatArray,
    flags: npt.NDArray[np.uint8],
    status: npt.NDArray[np.uint8],
    solver: str,
    single: bool,
) -> IKSolutions:
    """:class:`IKSolutions` from slot arrays and flag bits (``single`` drops axis 0);
    numpy-based, for the reference implementations."""
    valid = (flags & FLAG_VALID) != 0
    sol = IKSolutions(
        q=q,
        valid=valid,
        count=valid.sum(axis=-1).astype(np.intp),
        residual=residual,
        status=status,
        singular=(flags & FLAG_SINGULAR) != 0,
        within_limits=(flags & FLAG_IN_LIMITS) != 0,
        approximate=(flags & FLAG_APPROXIMATE) != 0,
        solver=solver,
        flags=flags,
    )
    if single:
        return IKSolutions._make(f[0] if isinstance(f, np.ndarray) else f for f in sol)
    return sol
