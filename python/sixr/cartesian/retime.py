"""Time-optimal re-timing along a fixed joint path (TOPP-RA, in Rust).

:func:`retime` takes joint samples ``q (M, n)`` at path parameters ``s (M,)``, puts a
natural cubic spline through them (:func:`sixr.traj.via_cubic`, ``bc="natural"``:
the same interpolant as scipy's and toppra's ``bc_type="natural"``) and computes the
fastest rest-to-rest motion along it under box joint speed and acceleration limits
(``sixr._core.cartesian_retime``: TOPP by reachability analysis, toppra's
interpolation discretisation). The grid: every sample a grid point, with pieces split
to at least ``min_stages`` stages; or, for paths of more than ``max_stages`` pieces
(default 2,000), ``max_stages`` stages that are runs of samples, each with a constant
path acceleration and the speed and acceleration limits of every one of its samples
imposed (``sixr_core::cartesian::retime_grouped``: the constraints at a sample are
linear in the stage's start speed and acceleration). The result is an exact
piecewise polynomial of degree 6 in time (one piece per stage or per sample gap),
wrapped as a :class:`sixr.traj.Trajectory`. Where the forward pass stops the path at
the last inner grid point, the last stage (rest to rest, which one constant path
acceleration cannot do) is split into an acceleration and a deceleration at an inner
sample near its middle (or the middle of its piece): that point is then in ``grid``.

TOPP-RA enforces the limits at the grid points only. The Rust kernel then computes
each joint's exact peak speed and acceleration over every stage (in ``s``, ``q̈`` is a
quadratic on a stage and the speed peaks where it vanishes) and slows the whole motion
uniformly by the factor that brings the worst back to its limit
(``TimedPath.correction``, typically 1 + 10⁻³ or less): the returned trajectory
respects every limit at its exact peaks (as :meth:`sixr.traj.Trajectory.check`, which
computes them from polynomial roots, confirms in the tests).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from .. import _core, traj
from .._validate import FloatArray

__all__ = ["Slowdown", "TimedPath", "retime"]


@dataclass(frozen=True)
class Slowdown:
    """A stretch where the tool runs below the requested constant speed.

    Attributes
    ----------
    s, t : tuple of float
        Path parameter and time range (s) of the stretch.
    min_speed : float
        Lowest tool speed there (combined length unit/s).
    at_s : float
        Where the lowest speed is.
    joint : int
        The joint whose limit binds there (0-based).
    kind : str
        ``"velocity"`` or ``"acceleration"`` (which limit binds), or ``"start"`` /
        ``"stop"`` for the ramps from and to rest.
    """

    s: tuple[float, float]
    t: tuple[float, float]
    min_speed: float
    at_s: float
    joint: int
    kind: str

    def describe(self, unit: str = "") -> str:
        if self.kind in ("start", "stop"):
            return f"{self.kind} ramp for s = {self.s[0]:.6g} … {self.s[1]:.6g}"
        return (
            f"slows to {self.min_speed:.4g} {unit}/s for s = {self.s[0]:.6g} … {self.s[1]:.6g} "
            f"(t = {self.t[0]:.4g} … {self.t[1]:.4g} s): {self.kind} limit of joint "
            f"{self.joint + 1}"
        ).replace("  ", " ")


@dataclass(frozen=True, eq=False, repr=False)
class TimedPath:
    """A time-optimal trajectory along a joint path (see :func:`retime`).

    Attributes
    ----------
    trajectory : sixr.traj.Trajectory
        The motion ``q(t)``: exact piecewise polynomials (degree 6).
    duration : float
        Its duration (s).
    correction : float
        The uniform slow-down applied after TOPP-RA so that the exact peaks respect
        the limits (≥ 1; 1 when none was needed).
    grid : ndarray, shape (N + 1,)
        The TOPP-RA grid in ``s``.
    path_speed : ndarray, shape (N + 1,)
        ``ṡ`` at the grid points (1/s), after the correction.
    times : ndarray, shape (N + 1,)
        Time of each grid point (s).
    tool_speed : float or None
        The requested constant tool speed (combined length unit/s), if any.
    slowdowns : tuple of Slowdown
        Where the tool runs below ``tool_speed`` (empty without one).
    path_length : float
        Combined length per unit of ``s`` (converts ``ṡ`` to tool speed).
    """

    trajectory: traj.Trajectory
    duration: float
    correction: float
    grid: FloatArray
    path_speed: FloatArray
    times: FloatArray
    tool_speed: float | None
    slowdowns: tuple[Slowdown, ...]
    path_length: float

    def __repr__(self) -> str:
        return (
            f"TimedPath(duration={self.duration:.6g} s, stages={self.grid.shape[0] - 1}, "
            f"correction={self.correction:.6g})"
        )

    def sample(self, t: npt.ArrayLike) -> traj.Sample:
        """``q, qd, qdd, qddd`` at times ``t`` (clamped to ``[0, duration]``), like
        :meth:`sixr.traj.Trajectory.sample`."""
        return self.trajectory.sample(t)

    def check(
        self,
        limits: Any = None,
        *,
        vmax: npt.ArrayLike | None = None,
        amax: npt.ArrayLike | None = None,
        jmax: npt.ArrayLike | None = None,
    ) -> traj.LimitReport:
        """Exact peaks against limits, like :meth:`sixr.traj.Trajectory.check`."""
        return self.trajectory.check(limits, vmax=vmax, amax=amax, jmax=jmax)

    def path_parameter(self, t: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Path parameter ``s(t)`` and path speed ``ṡ(t)`` at times ``t`` (clamped).

        Returns
        -------
        s, sd : ndarray, shape (M,) (or scalars for scalar ``t``)
        """
        ta = np.asarray(t, dtype=np.float64)
        single = ta.ndim == 0
        ta = np.clip(np.atleast_1d(ta), 0.0, self.duration)
        i = np.clip(np.searchsorted(self.times, ta, side="right") - 1, 0, self.times.shape[0] - 2)
        tau = ta - self.times[i]
        sd0, sd1 = self.path_speed[i], self.path_speed[i + 1]
        dt = self.times[i + 1] - self.times[i]
        acc = (sd1 - sd0) / dt
        s = self.grid[i] + sd0 * tau + 0.5 * acc * tau**2
        sd = sd0 + acc * tau
        return (s[0], sd[0]) if single else (s, sd)


def _limit_vector(x: npt.ArrayLike | None, name: str, n: int) -> list[float]:
    if x is None:
        raise ValueError(f"{name}: re-timing needs joint limits; pass {name}=... (one per joint)")
    arr = np.asarray(x, dtype=np.float64)
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,) or np.any(np.isnan(arr)) or np.any(arr <= 0):
        raise ValueError(f"{name}: expected {n} limits > 0 (inf for none), got {x!r}")
    return [float(v) for v in arr]


def _slowdowns(
    grid: FloatArray,
    x: FloatArray,
    x_vel: FloatArray,
    times: FloatArray,
    cap2: float,
    speed: float,
    length: float,
    dq: FloatArray,
    vmax: list[float],
    correction: float,
) -> tuple[Slowdown, ...]:
    """Stretches below the cap, from the path speed ``x`` before the uniform
    correction (in which the cap and the velocity bound ``x_vel`` are expressed)."""
    below = x < cap2 * (1 - 1e-6)
    out = []
    d = np.diff(np.concatenate([[0], below.astype(np.int8), [0]]))
    for a, b in zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1) - 1, strict=True):
        seg = slice(a, b + 1)
        inner = np.arange(a, b + 1)
        interior = inner[(inner > 0) & (inner < grid.shape[0] - 1)]
        vel_bound = interior[x_vel[interior] < cap2 * (1 - 1e-6)] if interior.size else interior
        if vel_bound.size:
            k = int(vel_bound[np.argmin(x[vel_bound])])
            j = int(np.argmax(np.abs(dq[k]) / np.asarray(vmax)))
            kind = "velocity"
        elif a == 0 and b < grid.shape[0] - 1 and np.all(np.diff(x[seg]) >= -1e-15 * cap2):
            k, j, kind = int(a), 0, "start"
        elif b == grid.shape[0] - 1 and a > 0 and np.all(np.diff(x[seg]) <= 1e-15 * cap2):
            k, j, kind = int(b), 0, "stop"
        else:
            k = int(interior[np.argmin(x[interior])]) if interior.size else int(a)
            kind = "acceleration"
            j = 0
        out.append(
            Slowdown(
                s=(float(grid[a]), float(grid[b])),
                t=(float(times[a]), float(times[b])),
                min_speed=float(
                    np.sqrt(max(x[interior].min() if interior.size else x[k], 0.0))
                    * length
                    / correction
                ),
                at_s=float(grid[k]),
                joint=j,
                kind=kind,
            )
        )
    return tuple(out)


def retime(
    s: npt.ArrayLike,
    q: npt.ArrayLike,
    vmax: npt.ArrayLike,
    amax: npt.ArrayLike,
    *,
    tool_speed: float | None = None,
    path_length: float = 1.0,
    min_stages: int = 2000,
    max_stages: int | None = 2000,
) -> TimedPath:
    """The fastest rest-to-rest motion along the joint path ``q(s)`` within the limits.

    Parameters
    ----------
    s : array-like, shape (M,)
        Path parameters of the samples, strictly increasing, M ≥ 2.
    q : array-like, shape (M, n)
        Joint samples (rad), continuous (no jumps; no NaN).
    vmax, amax : array-like, shape (n,) or scalar
        Joint speed (rad/s) and acceleration (rad/s²) limits, > 0 (``inf`` for none).
    tool_speed : float, optional
        A constant tool speed (combined length unit/s) to keep where the joints allow
        it; the result's ``slowdowns`` say where it must slow down. (The uniform
        safety ``correction`` applies to it too: the cruise is ``tool_speed /
        correction``.)
    path_length : float
        Combined length per unit of ``s`` (``path.length``), to convert
        ``tool_speed``.
    min_stages : int
        Smallest TOPP-RA grid (stages): a path with fewer pieces (M − 1) has its pieces
        split, about uniformly in ``s`` (every sample is a grid point).
    max_stages : int or None
        Largest TOPP-RA grid: a path with more pieces is re-timed on this many stages,
        each a run of consecutive samples (shorter where the joint-space tangent turns
        fast), with the speed and acceleration limits of every sample still imposed
        (in the stage's constant path acceleration: see
        ``sixr_core::cartesian::retime_grouped``). The motion is then slightly slower
        than on the fine grid (by design: fewer switching points) and cheaper to
        compute. ``None``: every sample a grid point (the fine grid). A path with
        fewer pieces is split to ``min(min_stages, max_stages)`` stages.

    Returns
    -------
    TimedPath
    """
    sa = np.ascontiguousarray(np.asarray(s, dtype=np.float64))
    qa = np.asarray(q, dtype=np.float64)
    if qa.ndim == 1:
        qa = qa[:, None]
    if sa.ndim != 1 or qa.ndim != 2 or qa.shape[0] != sa.shape[0] or sa.shape[0] < 2:
        raise ValueError(
            f"s, q: expected shapes (M,) and (M, n) with M ≥ 2, got {sa.shape} and {qa.shape}"
        )
    if not (np.all(np.isfinite(sa)) and np.all(np.diff(sa) > 0)):
        raise ValueError("s: expected finite, strictly increasing path parameters")
    if not np.all(np.isfinite(qa)):
        raise ValueError("q: contains NaN or inf (a path with holes cannot be re-timed)")
    n = qa.shape[1]
    vl, al = _limit_vector(vmax, "vmax", n), _limit_vector(amax, "amax", n)
    if int(min_stages) < 1:
        raise ValueError(f"min_stages: expected an integer ≥ 1, got {min_stages!r}")
    if max_stages is not None and int(max_stages) < 1:
        raise ValueError(f"max_stages: expected None or an integer ≥ 1, got {max_stages!r}")
    length = float(path_length)
    sd_max = np.inf
    if tool_speed is not None:
        v = float(tool_speed)
        if not (np.isfinite(v) and v > 0):
            raise ValueError(f"tool_speed: expected a speed > 0, got {tool_speed!r}")
        sd_max = v / length
    # One call: the natural spline through the samples (at s − s[0]), TOPP-RA on its
    # pieces and the re-timed trajectory, built once in Rust (no coefficient copies).
    # The kernel has already slowed the motion uniformly by `correction` (≥ 1) so that
    # the exact peaks between grid points respect the limits.
    q_c = np.ascontiguousarray(qa)
    if max_stages is not None and sa.shape[0] - 1 > int(max_stages):
        # Runs of samples as stages, the limits of every sample imposed.
        out = _core.cartesian_retime(sa, q_c, None, vl, al, sd_max, int(max_stages))
    else:
        # Stages per spline piece: about uniform in s, at least min_stages in all
        # (at most max_stages).
        least = int(min_stages) if max_stages is None else min(int(min_stages), int(max_stages))
        h = np.diff(sa)
        sub = np.maximum(1, np.ceil(h * (least / (sa[-1] - sa[0])) - 1e-9))
        out = _core.cartesian_retime(sa, q_c, sub.astype(np.uint64), vl, al, sd_max)
    grid, x, x_vel, times, tr_core, spline_core, correction = out
    tr = traj.Trajectory(tr_core, "topp-ra")
    path_speed = np.sqrt(np.maximum(x, 0.0))
    slow: tuple[Slowdown, ...] = ()
    if tool_speed is not None:
        spline = traj.Trajectory(spline_core, "via_cubic[continuous]")
        dq = spline.sample(grid - sa[0]).qd
        slow = _slowdowns(
            grid,
            x * correction**2,
            x_vel,
            times,
            sd_max**2,
            float(tool_speed),
            length,
            dq,
            vl,
            correction,
        )
    return TimedPath(
        trajectory=tr,
        duration=float(tr.duration),
        correction=float(correction),
        grid=grid,
        path_speed=path_speed,
        times=times,
        tool_speed=None if tool_speed is None else float(tool_speed),
        slowdowns=slow,
        path_length=length,
    )
