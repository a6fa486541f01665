"""The outcome of :meth:`sixr.Robot.cartesian_path`: :class:`CartesianResult`."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from .._validate import FloatArray
from .problems import Problem
from .retime import TimedPath, retime

if TYPE_CHECKING:
    from ..robot import Robot
    from .geometry import CartesianPath

__all__ = ["CartesianResult"]


@dataclass(frozen=True, eq=False, repr=False)
class CartesianResult:
    """A followed Cartesian path and its diagnosis.

    Attributes
    ----------
    q : ndarray, shape (M, 6)
        The chosen joint vectors (rad), continuous along each piece (values may leave
        (−π, π] to stay continuous, always inside the joint limits); NaN rows where a
        sample has no solution inside the limits.
    s : ndarray, shape (M,)
        Path parameter of each sample (the planner's grid after refinement).
    poses : ndarray, shape (M, 4, 4)
        The path's poses at ``s`` (``path.sample(s)``).
    slot : ndarray of int64, shape (M,)
        IK slot (branch, for the closed-form solvers) of each sample, −1 where none.
    status : ndarray of uint8, shape (M,)
        Per-sample :class:`PathStatus`.
    gap : ndarray of uint8, shape (M − 1,)
        What joins neighbouring samples: 0 an edge of the continuous sequence, 1 a
        break (jump), 2 a hole (a side without solution).
    rates : ndarray, shape (M, 6)
        ``dq/ds`` (rad per unit of ``s``) along each continuous piece (finite
        differences); NaN where no solution.
    cost : float
        Total weighted joint distance of the sequence (jumps included).
    problems : tuple of Problem
        The diagnosis records, sorted by ``s``.
    path : CartesianPath
        The path.
    robot : Robot
        The robot.
    solver : str
        The IK solver used.
    speed : float or None
        The nominal tool speed of the diagnosis (combined length unit/s).
    notes : tuple of str
        Remarks of the planner (dropped samples, refinement limits).
    stats : dict
        Counters: ``ik_calls``, ``rounds``, ``initial_samples``, ``peak_states``.
    """

    q: FloatArray
    s: FloatArray
    poses: FloatArray
    slot: npt.NDArray[np.int64]
    status: npt.NDArray[np.uint8]
    gap: npt.NDArray[np.uint8]
    rates: FloatArray
    cost: float
    problems: tuple[Problem, ...]
    path: CartesianPath
    robot: Robot
    solver: str
    speed: float | None
    notes: tuple[str, ...]
    stats: dict[str, int] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        """True when the diagnosis found no problem."""
        return len(self.problems) == 0

    @property
    def breaks(self) -> int:
        """Number of breaks (jumps) in the sequence."""
        return int(np.count_nonzero(self.gap == 1))

    def pieces(self) -> list[tuple[int, int]]:
        """Continuous pieces of the sequence as (first, last) sample indices."""
        m = self.s.shape[0]
        cut = np.flatnonzero(self.gap != 0) + 1
        out = []
        for a, b in zip(np.concatenate([[0], cut]), np.concatenate([cut, [m]]), strict=True):
            if b > a and np.isfinite(self.q[a, 0]):
                out.append((int(a), int(b) - 1))
        return out

    def problems_of(self, kind: type[Problem]) -> list[Problem]:
        """The records of one type, e.g. ``res.problems_of(sixr.cartesian.NearSingular)``."""
        return [p for p in self.problems if isinstance(p, kind)]

    def retime(
        self,
        vmax: npt.ArrayLike | None = None,
        amax: npt.ArrayLike | None = None,
        *,
        tool_speed: float | None = None,
        min_stages: int = 2000,
        max_stages: int | None = 2000,
    ) -> TimedPath:
        """Time-optimal motion along the followed path (TOPP-RA, see
        :func:`sixr.cartesian.retime`).

        Parameters
        ----------
        vmax, amax : array-like, shape (6,) or scalar, optional
            Joint speed (rad/s) and acceleration (rad/s²) limits; default the robot's.
        tool_speed : float, optional
            Keep this constant tool speed (combined length unit/s: position length +
            L·angle per second) where the joints allow it; ``slowdowns`` of the result
            say where they do not.
        min_stages, max_stages : int
            Smallest and largest TOPP-RA grid (``max_stages=None``: every sample a
            grid point); see :func:`sixr.cartesian.retime`.

        Returns
        -------
        TimedPath
            ``.sample(t)`` → ``q, qd, qdd``; ``.check(vmax=, amax=)``.

        Raises
        ------
        ValueError
            No limits given and the robot has none; or the sequence is not continuous
            (breaks or holes: the message names the first problem).
        """
        vm = self.robot.vmax if vmax is None else vmax
        am = self.robot.amax if amax is None else amax
        if vm is None or am is None:
            raise ValueError(
                "vmax, amax: re-timing needs joint speed and acceleration limits; pass "
                "vmax=..., amax=... or build the robot with them"
            )
        if self.breaks or np.any(self.gap == 2) or not np.all(np.isfinite(self.q)):
            first = next(
                (p for p in self.problems if p.kind in ("branch", "unreachable", "joint limit")),
                None,
            )
            why = first.describe() if first is not None else "it has breaks"
            raise ValueError(f"the path cannot be re-timed as one continuous motion: {why}")
        return retime(
            self.s,
            self.q,
            vm,
            am,
            tool_speed=tool_speed,
            path_length=self.path.length,
            min_stages=min_stages,
            max_stages=max_stages,
        )

    def summary(self) -> str:
        """The diagnosis in words."""
        unit = "mm" if self.robot.name == "seed" else ""
        head = (
            f"{self.s.shape[0]} samples on a path of combined length {self.path.length:.6g}, "
            f"solver {self.solver}, {self.breaks} break(s), cost {self.cost:.4g} rad"
        )
        if self.ok:
            lines = [head, "ok: one continuous branch sequence, no problem found"]
        else:
            lines = [head, f"{len(self.problems)} problem(s):"]
            lines += [f"  - {p.describe(unit)}" for p in self.problems]
        lines += [f"note: {n}" for n in self.notes]
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.summary()

    def __repr__(self) -> str:
        return (
            f"CartesianResult(samples={self.s.shape[0]}, ok={self.ok}, "
            f"problems={len(self.problems)}, breaks={self.breaks})"
        )
