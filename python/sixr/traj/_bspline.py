"""B-spline trajectories (the paper's §III.C): interpolating (degree 3 or 5) or from
control points (degree 1 to 7), and the paper's B-spline point-to-point move that
:func:`~sixr.traj.hybrid` improves on.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from .. import _core
from ._inputs import (
    as_float64,
    fraction,
    move_ends,
    optional_vector,
    point_list,
    positive_duration,
    time_list,
)
from ._trajectory import Trajectory


def bspline(
    points: npt.ArrayLike,
    times: npt.ArrayLike,
    degree: int = 3,
    interpolate: bool = True,
    *,
    v0: npt.ArrayLike | None = None,
    vf: npt.ArrayLike | None = None,
    a0: npt.ArrayLike | None = None,
    af: npt.ArrayLike | None = None,
) -> Trajectory:
    """B-spline trajectory through, or controlled by, the points (paper §III.C).

    Parameters
    ----------
    points : array-like, shape (K, n) or (K,)
        Points (rad).
    times : array-like or float
        ``interpolate=True``: shape (K,), when each point is passed (s), from 0,
        strictly increasing. ``interpolate=False``: the breakpoints of the clamped knot
        vector, shape (K − degree + 1,), from 0, strictly increasing; or a single
        duration (s) for uniform knots.
    degree : int
        3 or 5 when interpolating; 1 to 7 for control points.
    interpolate : bool
        True: the spline passes through the points at the times (knots at the times,
        end conditions below). False: the points are the control points; the curve
        starts at the first, ends at the last and stays in their convex hull.
    v0, vf : array-like, shape (n,) or scalar, optional
        End velocities (rad/s) when interpolating, default 0.
    a0, af : array-like, shape (n,) or scalar, optional
        End accelerations (rad/s²) when interpolating with degree 5, default 0.

    Returns
    -------
    Trajectory
        The exact piecewise-polynomial form of the spline (one piece per knot span);
        derivatives are those of the spline. Interpolating degree 3 is the clamped
        cubic spline (C2, equal to ``via_cubic(..., "continuous")``), degree 5 the
        quintic spline (C4). Control points of degree p give C^(p−1).

    Raises
    ------
    ValueError
        Bad degree, too few points for the degree (``degree + 1`` control points,
        2 interpolation points), times of the wrong length or not increasing.
    """
    p = point_list(points)
    k, n = p.shape
    deg = int(degree)
    if deg != degree:
        raise ValueError(f"degree: expected an integer, got {degree!r}")
    if interpolate:
        if deg not in (3, 5):
            raise ValueError(f"degree: interpolating B-splines need degree 3 or 5, got {deg}")
        t = time_list(times, "times", k)
        if deg == 3 and (a0 is not None or af is not None):
            raise ValueError("a0: end accelerations can be imposed only with degree=5")
        ends = [
            optional_vector(x, nm, n) for x, nm in ((v0, "v0"), (vf, "vf"), (a0, "a0"), (af, "af"))
        ]
        return Trajectory(_core.traj_bspline_interp(p, t, deg, *ends), f"bspline[{deg}]")
    if not 1 <= deg <= 7:
        raise ValueError(f"degree: control-point B-splines need degree 1 to 7, got {deg}")
    if k < deg + 1:
        raise ValueError(
            f"points: a degree-{deg} B-spline needs at least {deg + 1} control points, got {k}"
        )
    if any(x is not None for x in (v0, vf, a0, af)):
        raise ValueError("v0: end conditions apply only with interpolate=True")
    tt = as_float64(times, "times")
    if tt.ndim == 0:
        tt = np.linspace(0.0, positive_duration(float(tt), "times"), k - deg + 1)
    b = time_list(tt, "times", k - deg + 1)
    return Trajectory(_core.traj_bspline_control(p, b, deg), f"bspline[{deg}, control]")


def bspline_move(
    q0: npt.ArrayLike, qf: npt.ArrayLike, duration: float, *, blend: float = 0.25
) -> Trajectory:
    """The paper's B-spline point-to-point move: fast start, constant-speed middle.

    A clamped cubic B-spline with breakpoints ``[0, t_r, T − t_r, T]``
    (``t_r = blend·T``) whose velocity control polygon is ``[0, V, V, V, 0]``: the speed
    rises along a parabola from 0 to ``V`` over ``t_r``, stays at ``V`` and falls back,
    with ``V = Δ / (T − 2t_r/3)``. Its acceleration jumps from rest to ``2V/t_r`` at the
    start (the "fast start and end" of §III.D); :func:`hybrid` with a small ``switch``
    approaches it.

    Parameters
    ----------
    q0, qf : array-like, shape (n,) or scalar
        Start and goal (rad).
    duration : float
        Duration T (s), > 0.
    blend : float
        Ramp duration as a fraction of T, ``0 < blend < 1/2``.

    Returns
    -------
    Trajectory
        Built with :func:`bspline` (``interpolate=False``) from the control points
        ``q0 + Δ·[0, 0, c, 1 − c, 1, 1]`` with ``c = V(T − t_r)/3``.
    """
    a, b = move_ends(q0, qf)
    T = positive_duration(duration)
    bl = fraction(blend, "blend", 0.0, 0.5, closed_high=False)
    tr = bl * T
    if not 0.0 < tr < T - tr < T:
        raise ValueError(
            f"duration: {T!r} s is too short for blend={bl!r}: the breakpoints 0, "
            f"blend·duration = {tr!r}, duration − blend·duration = {T - tr!r} and "
            f"duration must be strictly increasing in float64"
        )
    # c = V(T − t_r)/3 with V = 1/(T − 2t_r/3) and t_r = blend·T: scale free, so
    # computed from the blend alone (1/T overflows for tiny durations).
    c = (1.0 - bl) / (3.0 - 2.0 * bl)
    s = np.array([0.0, 0.0, c, 1.0 - c, 1.0, 1.0])
    control = a[None, :] + s[:, None] * (b - a)[None, :]
    try:
        tr_ = bspline(control, [0.0, tr, T - tr, T], degree=3, interpolate=False)
    except ValueError as e:
        # The breakpoints are derived from `duration`: name it, not `times`.
        if "`times`" not in str(e):
            raise
        msg = "`duration`/`blend` (breakpoints 0, blend·T, T − blend·T, T)"
        raise type(e)(str(e).replace("`times`", msg, 1)) from None
    return Trajectory(tr_._core, "bspline_move")
