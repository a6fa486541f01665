"""Solution choice: the :class:`~sixr.Robot` methods that pick one IK solution per
pose (:meth:`select`, :meth:`ik_nearest`) and enumerate 2π-equivalents."""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal, cast

import numpy as np
import numpy.typing as npt

from . import _core
from ._equivalents import equivalents
from ._progress import Progress, chunks
from ._threads import current as _threads
from ._validate import FloatArray, as_joints, as_poses, as_six
from .ik import IKSolutions, Selection

if TYPE_CHECKING:
    from .robot import Robot, SolverName

Criterion = Literal["distance", "time"]

#: Poses per chunk in :meth:`Robot.ik_nearest` (bounds the memory of a huge batch).
NEAREST_CHUNK = 1 << 16


class SolutionChoice:
    """Mixin of :class:`~sixr.Robot`: one solution per pose, and 2π-equivalents."""

    __slots__ = ()

    def select(
        self,
        sol: IKSolutions,
        q_ref: npt.ArrayLike,
        weights: npt.ArrayLike | None = None,
        *,
        criterion: Criterion = "distance",
        vmax: npt.ArrayLike | None = None,
        limits: bool = True,
        sequential: bool = False,
    ) -> Selection:
        """Choose one solution per pose (the paper's §II.D rules a–c).

        Parameters
        ----------
        sol : IKSolutions
            Result of :meth:`ik` (single or batch).
        q_ref : array-like, shape (6,) or (N, 6)
            Reference joint vector(s), radians: the current or previous configuration.
        weights : array-like, shape (6,), optional
            Per-joint weights of the distance (default all 1).
        criterion : {"distance", "time"}
            ``"distance"``: minimise ``√Σ (w_i Δq_i)²`` (continuity, rule b).
            ``"time"``: minimise ``max_i |Δq_i| / vmax_i``, the duration of a
            synchronised move at full joint speed (optimal time, rule c).
        vmax : array-like, shape (6,), optional
            Joint speed limits (rad/s) for ``criterion="time"``; default
            :attr:`vmax` of the robot.
        limits : bool
            Drop solutions with no 2π-equivalent inside the joint limits (rule a); each
            joint is moved to its equivalent inside the limits nearest the reference.
            A joint whose range exceeds 2π can reach a value two ways: the nearer one
            is chosen. With ``limits=False`` any equivalent is allowed.
        sequential : bool
            Treat the poses as a path: ``q_ref`` (6,) is the reference of the first
            pose, and each later pose's reference is the previous choice (a pose with
            no solution keeps the previous reference).

        Returns
        -------
        Selection
            ``q (N, 6)`` NaN where nothing qualifies, ``slot (N,)``, ``cost (N,)``;
            without the leading axis for a single-pose ``sol``.
        """
        single = sol.q.ndim == 2
        q = sol.q[None] if single else sol.q
        flags = _flags_of(sol)
        ref, _ = as_joints(q_ref, "q_ref")
        if sequential and ref.shape[0] != 1:
            raise ValueError(
                f"q_ref: sequential selection takes one start reference (6,), got {ref.shape}"
            )
        if not sequential and ref.shape[0] not in (1, q.shape[0]):
            raise ValueError(f"q_ref: expected shape (6,) or ({q.shape[0]}, 6), got {ref.shape}")
        robot = cast("Robot", self)
        params = self._criterion_params(criterion, weights, vmax)
        lo, hi = (list(robot._core.lower), list(robot._core.upper)) if limits else (None, None)
        out_q, slot, cost = _core.select(
            np.ascontiguousarray(q, dtype=np.float64),
            flags,
            ref,
            sequential,
            criterion,
            params,
            lo,
            hi,
            _threads(),
        )
        if single:
            return Selection(out_q[0], slot[0], cost[0])
        return Selection(out_q, slot, cost)

    def ik_nearest(
        self,
        T: npt.ArrayLike,
        q_ref: npt.ArrayLike,
        weights: npt.ArrayLike | None = None,
        *,
        criterion: Criterion = "distance",
        vmax: npt.ArrayLike | None = None,
        limits: bool = True,
        sequential: bool = False,
        solver: SolverName = "auto",
        progress: Progress = None,
    ) -> FloatArray:
        """The best IK solution of each pose: :meth:`ik` then :meth:`select`.

        Parameters
        ----------
        T : array-like, shape (4, 4) or (N, 4, 4)
            Tool poses.
        q_ref : array-like, shape (6,) or (N, 6)
            Reference joint vector(s), radians (with ``sequential=True``: the start).
        weights, criterion, vmax, limits, sequential
            As in :meth:`select`.
        solver : str
            As in :meth:`ik`.
        progress : bool or callable, optional
            As in :meth:`ik`.

        Returns
        -------
        q : ndarray, shape (6,) or (N, 6)
            Chosen joint angles, radians; NaN rows where no solution qualifies
            (unreachable, invalid, or outside the limits).

        Notes
        -----
        Large batches are processed in chunks of 65536 poses, so memory stays bounded
        (the full ``(N, K, 6)`` solution array is never held).
        """
        poses, single = as_poses(T)
        ref, _ = as_joints(q_ref, "q_ref")
        n = poses.shape[0]
        robot = cast("Robot", self)
        if sequential and ref.shape[0] != 1:
            raise ValueError(
                f"q_ref: sequential selection takes one start reference (6,), got {ref.shape}"
            )
        if ref.shape[0] not in (1, n):
            raise ValueError(f"q_ref: expected shape (6,) or ({n}, 6), got {ref.shape}")
        out = np.full((n, 6), np.nan)
        carry = ref[:1]
        for sl in chunks(n, progress, "sixr ik_nearest", NEAREST_CHUNK, always=True):
            start, stop = sl.start, sl.stop
            chunk_ref = ref if ref.shape[0] == 1 else ref[start:stop]
            sol = robot.ik(poses[start:stop], solver, q_ref=carry if sequential else chunk_ref)
            pick = self.select(
                sol,
                carry if sequential else chunk_ref,
                weights,
                criterion=criterion,
                vmax=vmax,
                limits=limits,
                sequential=sequential,
            )
            out[start:stop] = pick.q
            if sequential:
                found = np.flatnonzero(pick.slot >= 0)
                if found.size:
                    carry = np.ascontiguousarray(pick.q[found[-1]][None])
        return out[0] if single else out

    def equivalents(self, q: npt.ArrayLike, *, limits: bool = True) -> FloatArray:
        """All 2π-equivalents of one joint vector inside the joint limits.

        A joint whose range exceeds 2π reaches a value in more than one way (e.g. a
        ±400° joint reaches 30° as 30°, 390° and −330°); this lists every combination.

        Parameters
        ----------
        q : array-like, shape (6,)
            Joint angles, radians.
        limits : bool
            With ``False``, only ``q`` itself is returned (no limits to enumerate).

        Returns
        -------
        ndarray, shape (M, 6)
            ``M = 0`` when some joint has no equivalent inside its range.

        Raises
        ------
        ValueError
            ``q`` not finite, or limits allowing more than
            ``sixr._equivalents.MAX_ROWS`` (2²⁰) combinations.
        """
        qs, single = as_joints(q)
        if not single:
            raise ValueError(f"q: expected one joint vector of shape (6,), got {qs.shape}")
        free = np.full(6, np.inf)
        robot = cast("Robot", self)
        return equivalents(qs[0], *((robot.lower, robot.upper) if limits else (-free, free)))

    def _criterion_params(
        self, criterion: str, weights: npt.ArrayLike | None, vmax: npt.ArrayLike | None
    ) -> list[float]:
        if criterion == "distance":
            return as_six(weights, "weights", 1.0)
        if criterion == "time":
            if vmax is None:
                vmax_robot = cast("Robot", self).vmax
                if vmax_robot is None:
                    raise ValueError(
                        "vmax: criterion='time' needs joint speed limits; pass vmax=... or "
                        "build the robot with vmax"
                    )
                return [float(v) for v in vmax_robot]
            return as_six(vmax, "vmax", 1.0)
        raise ValueError(f"criterion: expected 'distance' or 'time', got {criterion!r}")


def _flags_of(sol: IKSolutions) -> npt.NDArray[np.uint8]:
    """The core's flag bytes of an :class:`IKSolutions`, batch form (N, K)."""
    f = sol.flags[None] if sol.q.ndim == 2 else sol.flags
    return np.ascontiguousarray(f, dtype=np.uint8)
