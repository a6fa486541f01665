"""The trajectory object: a piecewise polynomial per joint, its samples, peaks and
limits.

:class:`Trajectory` wraps the core's exact piecewise-polynomial form (shared
breakpoints, per-joint coefficients) and owns sampling (:meth:`Trajectory.sample`,
:meth:`Trajectory.positions`, into fresh or reused arrays), exact peaks and jumps,
the limit check and the re-timing (:meth:`Trajectory.scaled`,
:meth:`Trajectory.retimed`). :class:`Sample` is the sampled state, shared with the
numpy reference and :mod:`sixr.plot`. The constructors live in the sibling modules.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt

from .. import _core
from .._core import Trajectory as _CoreTrajectory
from .._threads import current as _threads
from .._validate import FloatArray
from ._inputs import as_float64, positive_duration, sample_times
from ._limits import LimitReport, Limits, limit_lists, limit_report


class Sample(NamedTuple):
    """Samples of a trajectory.

    Attributes
    ----------
    t : ndarray, shape (M,) or ()
        The requested times (seconds), as given (not clamped).
    q : ndarray, shape (M, n) or (n,)
        Joint positions (the unit of the trajectory's points, radians in sixr).
    qd : ndarray, shape (M, n) or (n,)
        Joint velocities (unit/s).
    qdd : ndarray, shape (M, n) or (n,)
        Joint accelerations (unit/s²).
    qddd : ndarray, shape (M, n) or (n,)
        Joint jerks (unit/s³): the third derivative of the polynomial piece that
        contains ``t``. Where the acceleration jumps (LSPB blends, cubic via points
        with given or heuristic velocities, B-splines of degree ≤ 2) the jerk is a
        Dirac impulse that this value does not show; :meth:`Trajectory.check` reports
        it as unbounded.
    """

    t: FloatArray
    q: FloatArray
    qd: FloatArray
    qdd: FloatArray
    qddd: FloatArray


def _out_arrays(out: Sample | Sequence[FloatArray], shape: tuple[int, int]) -> list[FloatArray]:
    """The four output arrays of ``sample(t, out=...)``, checked."""
    arrays = list(out[1:]) if isinstance(out, Sample) else list(out)
    if len(arrays) != 4:
        raise ValueError(
            f"out: expected a Sample or 4 arrays (q, qd, qdd, qddd), got {len(arrays)}"
        )
    for a in arrays:
        if not isinstance(a, np.ndarray) or a.dtype != np.float64 or a.shape != shape:
            got = (
                f"{a.dtype} array of shape {a.shape}"
                if isinstance(a, np.ndarray)
                else type(a).__name__
            )
            raise ValueError(f"out: expected float64 arrays of shape {shape}, got {got}")
        if not (a.flags.c_contiguous and a.flags.writeable):
            raise ValueError("out: arrays must be C-contiguous and writeable")
    return arrays


class Trajectory:
    """A joint-space trajectory: one exact piecewise polynomial per joint.

    Build one with :func:`cubic`, :func:`quintic`, :func:`via_cubic`, :func:`lspb`,
    :func:`via_lspb`, :func:`bspline`, :func:`bspline_move` or :func:`hybrid`.
    Immutable and picklable.

    Attributes
    ----------
    method : str
        The constructor that built it (e.g. ``"cubic"``).
    """

    __slots__ = ("_core", "method")
    _core: _CoreTrajectory
    method: str

    def __init__(self, core: _CoreTrajectory, method: str = "piecewise") -> None:
        object.__setattr__(self, "_core", core)
        object.__setattr__(self, "method", method)

    def __setattr__(self, name: str, value: object) -> None:
        raise AttributeError("Trajectory is immutable")

    @classmethod
    def from_pieces(
        cls, breakpoints: npt.ArrayLike, coefficients: npt.ArrayLike, method: str = "piecewise"
    ) -> Trajectory:
        """A trajectory from its piecewise-polynomial form.

        Parameters
        ----------
        breakpoints : array-like, shape (S + 1,)
            Segment boundaries in seconds: from 0, strictly increasing.
        coefficients : array-like, shape (S, n, order)
            ``coefficients[s, j, m]`` multiplies ``(t − breakpoints[s])**m`` for joint j on
            segment s (order ≤ 8).
        """
        b = np.ascontiguousarray(as_float64(breakpoints, "breakpoints"))
        c = np.ascontiguousarray(as_float64(coefficients, "coefficients"))
        if b.ndim != 1:
            raise ValueError(f"breakpoints: expected shape (S + 1,), got {b.shape}")
        if c.ndim != 3 or c.shape[0] != b.shape[0] - 1:
            raise ValueError(
                f"coefficients: expected shape (S, n, order) with S = {b.shape[0] - 1}, "
                f"got {c.shape}"
            )
        try:
            core = _core.Trajectory(b, c)
        except ValueError as e:
            # The core names its own arguments: give the user's names.
            msg = str(e).replace("`breaks`", "`breakpoints`").replace("`coefs`", "`coefficients`")
            raise type(e)(msg) from None
        return cls(core, method)

    def __reduce__(self) -> tuple[Any, ...]:
        return (Trajectory.from_pieces, (self.breakpoints, self.coefficients, self.method))

    # ----------------------------------------------------------------- properties
    @property
    def duration(self) -> float:
        """Duration in seconds."""
        return self._core.duration

    @property
    def n_joints(self) -> int:
        """Number of joints n."""
        return self._core.n_joints

    @property
    def breakpoints(self) -> FloatArray:
        """Segment boundaries, shape (S + 1,), seconds (knots, switch points, blend
        ends: every place where the polynomial changes)."""
        return self._core.breaks

    @property
    def coefficients(self) -> FloatArray:
        """Polynomial coefficients, shape (S, n, order): ascending powers of the time
        since the segment's start (order is padded to 4, 6 or 8)."""
        return self._core.coefs

    def __repr__(self) -> str:
        return (
            f"Trajectory(method={self.method!r}, n_joints={self.n_joints}, "
            f"duration={self.duration:.6g}, segments={len(self.breakpoints) - 1})"
        )

    # ------------------------------------------------------------------- sampling
    def sample(
        self, t: npt.ArrayLike, *, out: Sample | Sequence[FloatArray] | None = None
    ) -> Sample:
        """Position, velocity, acceleration and jerk at the times ``t``.

        Parameters
        ----------
        t : float or array-like, shape (M,)
            Times in seconds. Times outside ``[0, duration]`` are clamped: before the
            start you get the start state, after the end the end state (including its
            velocity and acceleration, which are zero for rest-to-rest moves).
        out : Sample or sequence of 4 ndarrays, optional
            Arrays to write ``q, qd, qdd, qddd`` into: float64, C-contiguous,
            writeable, distinct, each of shape ``(M, n)`` (a previous
            :class:`Sample` of the same size works). Reusing them when sampling a long
            trajectory in chunks avoids allocating fresh memory, which dominates the
            cost for large M. Not for scalar ``t``.

        Returns
        -------
        Sample
            ``t`` and ``q, qd, qdd, qddd`` of shape ``(M, n)`` (``(n,)`` for scalar
            ``t``); with ``out`` they are those arrays. ``qddd`` is the jerk of the
            polynomial piece (see :class:`Sample`). At a breakpoint the piece on the
            right is used (the last one at ``duration``), which matters only for
            one-sided quantities.

        Raises
        ------
        ValueError
            ``t`` is not a scalar or 1-D, or contains NaN/inf; ``out`` arrays of the
            wrong shape, dtype or layout.

        Notes
        -----
        Runs in Rust, multi-threaded over chunks of time points for large M, with
        the GIL released (kept with ``out``, whose arrays other threads could see).
        """
        ts, single = sample_times(t)
        if out is not None:
            if single:
                raise ValueError("out: needs times of shape (M,), not a scalar")
            arrays = _out_arrays(out, (ts.shape[0], self.n_joints))
            q, qd, qdd, qddd = arrays
            self._core.sample_into(ts, q, qd, qdd, qddd, _threads())
            return Sample(ts, *arrays)
        q, qd, qdd, qddd = self._core.sample(ts, _threads())
        if single:
            return Sample(ts[0], q[0], qd[0], qdd[0], qddd[0])
        return Sample(ts, q, qd, qdd, qddd)

    def positions(self, t: npt.ArrayLike) -> FloatArray:
        """Joint positions only, at a quarter of :meth:`sample`'s memory traffic.

        Parameters
        ----------
        t : float or array-like, shape (M,)
            Times in seconds, clamped to ``[0, duration]``.

        Returns
        -------
        q : ndarray, shape (M, n) or (n,)
            Equal to ``sample(t).q``.
        """
        ts, single = sample_times(t)
        q = self._core.positions(ts, _threads())
        return q[0] if single else q

    def peaks(self) -> tuple[FloatArray, FloatArray]:
        """Exact peak absolute velocity, acceleration and jerk of every joint.

        Returns
        -------
        values : ndarray, shape (3, n)
            Rows: max ``|qd|``, ``|qdd|``, ``|qddd|`` over the trajectory; ``inf``
            where the order below jumps at a breakpoint.
        times : ndarray, shape (3, n)
            A time (s) where each maximum is attained.

        Notes
        -----
        On each piece the maximum of ``|q^(k)|`` is at an end or at a sign change of
        ``q^(k+1)``, found as polynomial roots, so the values are exact, not sampled.
        """
        return self._core.peaks()

    def jumps(self) -> FloatArray:
        """Largest jump of position, velocity and acceleration across the interior
        breakpoints (shape (3,)); zero entries up to rounding mean continuity."""
        return np.array(self._core.jumps())

    # --------------------------------------------------------------------- limits
    def check(
        self,
        limits: Limits | Any | None = None,
        *,
        vmax: npt.ArrayLike | None = None,
        amax: npt.ArrayLike | None = None,
        jmax: npt.ArrayLike | None = None,
    ) -> LimitReport:
        """Compare the exact peaks with per-joint limits.

        Parameters
        ----------
        limits : Limits or Robot, optional
            Limits object, or anything with ``vmax`` / ``amax`` (``jmax``) attributes
            such as a :class:`sixr.Robot` with limits.
        vmax, amax, jmax : array-like, shape (n,) or scalar, optional
            Speed (rad/s), acceleration (rad/s²) and jerk (rad/s³) limits; they
            override those of ``limits``.

        Returns
        -------
        LimitReport
            Worst ratio per kind with its joint and time, and the time-scaling factor
            that would make the trajectory just respect the limits. Violations are
            data: nothing is raised for them.

        Raises
        ------
        ValueError
            Limits of the wrong length, or not > 0.
        """
        lists = limit_lists(limits, vmax, amax, jmax, self.n_joints)
        return limit_report(*self._core.check(*lists))

    def scaled(
        self,
        limits: Limits | Any | None = None,
        *,
        vmax: npt.ArrayLike | None = None,
        amax: npt.ArrayLike | None = None,
        jmax: npt.ArrayLike | None = None,
    ) -> Trajectory:
        """The same path re-timed to the shortest duration that respects the limits.

        Uniform time scaling ``q_new(t) = q(t / k)`` divides velocity by ``k``,
        acceleration by ``k²`` and jerk by ``k³``; the returned trajectory uses
        ``k = max over joints and kinds of (peak / limit)**(1 / order)``, so one joint
        is exactly at one of its limits (``k < 1`` speeds a slow trajectory up). A
        trajectory that does not move is returned unchanged.

        Parameters
        ----------
        limits, vmax, amax, jmax
            As in :meth:`check`; at least one limit is needed.

        Returns
        -------
        Trajectory
            Duration ``k · duration``.

        Raises
        ------
        ValueError
            No limits given, bad limits, or a limit that no scaling can meet (for
            example ``jmax`` on an LSPB, whose acceleration jumps); the message names
            the limit.
        """
        lists = limit_lists(limits, vmax, amax, jmax, self.n_joints)
        core, _factor = self._core.scaled(*lists)
        return Trajectory(core, self.method)

    def retimed(self, duration: float) -> Trajectory:
        """The same path, uniformly time-scaled to last ``duration`` seconds."""
        d = positive_duration(duration)
        return Trajectory(self._core.time_scaled(d / self.duration), self.method)
