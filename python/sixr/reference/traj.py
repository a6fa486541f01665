"""Pure-numpy reference of :mod:`sixr.traj`: same signatures, inputs, errors and
sampling contract, written with formulations independent of the Rust core.

Where the core builds one piecewise polynomial per method and samples it by Horner,
the reference evaluates each method from its own textbook form:

* cubic / quintic: coefficients from solving the boundary-condition linear system;
* via cubic: Hermite basis functions (given / heuristic velocities) and the
  second-derivative ("moment") formulation of the spline, solved densely;
* LSPB: the polyline through the corner points plus a quadratic bump per blend;
* B-splines: Cox–de Boor recursion for the basis functions and their derivatives,
  and a dense collocation system for interpolation;
* hybrid: the closed-form velocity profile (cubic start, parabolic B-spline ramp,
  cruise), mirrored.

Readable and vectorised over time, not fast.
"""

from __future__ import annotations

from collections.abc import Callable
from math import factorial

import numpy as np
import numpy.typing as npt

from .._traj_common import (
    Sample,
    _as_float64,
    fraction,
    joint_vector,
    optional_vector,
    point_list,
    positive_duration,
    sample_times,
    time_list,
)
from .._validate import FloatArray

__all__ = [
    "RefTrajectory",
    "bspline",
    "bspline_move",
    "cubic",
    "hybrid",
    "lspb",
    "quintic",
    "via_cubic",
    "via_lspb",
]

Derivs = tuple[FloatArray, FloatArray, FloatArray, FloatArray]


class RefTrajectory:
    """A reference trajectory: ``sample(t)`` like :meth:`sixr.traj.Trajectory.sample`
    (times clamped to ``[0, duration]``)."""

    def __init__(
        self, duration: float, n_joints: int, fn: Callable[[FloatArray], Derivs], method: str
    ):
        self.duration = float(duration)
        self.n_joints = int(n_joints)
        self.method = method
        self._fn = fn

    def sample(self, t: npt.ArrayLike) -> Sample:
        """Position, velocity, acceleration, jerk at ``t`` (scalar or ``(M,)``)."""
        ts, single = sample_times(t)
        q, qd, qdd, qddd = self._fn(np.clip(ts, 0.0, self.duration))
        if single:
            return Sample(ts[0], q[0], qd[0], qdd[0], qddd[0])
        return Sample(ts, q, qd, qdd, qddd)

    def __repr__(self) -> str:
        return (
            f"RefTrajectory(method={self.method!r}, n_joints={self.n_joints}, "
            f"duration={self.duration})"
        )


def _move(q0: npt.ArrayLike, qf: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
    a = joint_vector(q0, "q0")
    return a, joint_vector(qf, "qf", a.shape[0])


# ------------------------------------------------------------------ polynomials
def _poly_through(conditions: list[tuple[float, int, FloatArray]], n: int) -> FloatArray:
    """Coefficients ``(d + 1, n)`` of the polynomial of degree d = len(conditions) − 1
    meeting ``q^(k)(time) = value`` for each ``(time, k, value)``."""
    d = len(conditions) - 1
    A = np.zeros((d + 1, d + 1))
    rhs = np.zeros((d + 1, n))
    for row, (time, k, value) in enumerate(conditions):
        for m in range(k, d + 1):
            A[row, m] = factorial(m) // factorial(m - k) * time ** (m - k)
        rhs[row] = value
    return np.asarray(np.linalg.solve(A, rhs), dtype=np.float64)


def _poly_eval(c: FloatArray, t: FloatArray) -> Derivs:
    """q and its first three derivatives, each ``(M, n)``, of coefficients ``(d + 1, n)``."""
    P = np.polynomial.polynomial
    out = []
    for k in range(4):
        ck = P.polyder(c, m=k, axis=0) if k < c.shape[0] else np.zeros((1, c.shape[1]))
        out.append(P.polyval(t, ck).T)
    return out[0], out[1], out[2], out[3]


def cubic(
    q0: npt.ArrayLike,
    qf: npt.ArrayLike,
    duration: float,
    *,
    v0: npt.ArrayLike | None = None,
    vf: npt.ArrayLike | None = None,
) -> RefTrajectory:
    """Reference of :func:`sixr.traj.cubic`: solves the 4×4 boundary system."""
    a, b = _move(q0, qf)
    n = a.shape[0]
    T = positive_duration(duration)
    c = _poly_through(
        [
            (0.0, 0, a),
            (0.0, 1, optional_vector(v0, "v0", n)),
            (T, 0, b),
            (T, 1, optional_vector(vf, "vf", n)),
        ],
        n,
    )
    return RefTrajectory(T, n, lambda t: _poly_eval(c, t), "cubic")


def quintic(
    q0: npt.ArrayLike,
    qf: npt.ArrayLike,
    duration: float,
    *,
    v0: npt.ArrayLike | None = None,
    vf: npt.ArrayLike | None = None,
    a0: npt.ArrayLike | None = None,
    af: npt.ArrayLike | None = None,
) -> RefTrajectory:
    """Reference of :func:`sixr.traj.quintic`: solves the 6×6 boundary system."""
    a, b = _move(q0, qf)
    n = a.shape[0]
    T = positive_duration(duration)
    c = _poly_through(
        [
            (0.0, 0, a),
            (0.0, 1, optional_vector(v0, "v0", n)),
            (0.0, 2, optional_vector(a0, "a0", n)),
            (T, 0, b),
            (T, 1, optional_vector(vf, "vf", n)),
            (T, 2, optional_vector(af, "af", n)),
        ],
        n,
    )
    return RefTrajectory(T, n, lambda t: _poly_eval(c, t), "quintic")


# -------------------------------------------------------------------- via cubic
def _segment_index(t: FloatArray, knots: FloatArray) -> npt.NDArray[np.intp]:
    """Index of the piece ``[knots[i], knots[i+1])`` containing each t (the last piece
    for t == knots[-1])."""
    return np.clip(np.searchsorted(knots, t, side="right") - 1, 0, len(knots) - 2)


def _hermite(p: FloatArray, v: FloatArray, times: FloatArray) -> Callable[[FloatArray], Derivs]:
    """Piecewise cubic Hermite interpolation of values p and slopes v, ``(K, n)``."""

    def fn(t: FloatArray) -> Derivs:
        i = _segment_index(t, times)
        h = (times[i + 1] - times[i])[:, None]
        s = (t - times[i])[:, None]
        s = s / h
        p0, p1, v0, v1 = p[i], p[i + 1], v[i] * h, v[i + 1] * h
        basis = [  # (h00, h10, h01, h11) and their derivatives with respect to s
            (2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2),
            (6 * s**2 - 6 * s, 3 * s**2 - 4 * s + 1, -6 * s**2 + 6 * s, 3 * s**2 - 2 * s),
            (12 * s - 6, 6 * s - 4, -12 * s + 6, 6 * s - 2),
            (12 + 0 * s, 6 + 0 * s, -12 + 0 * s, 6 + 0 * s),
        ]
        out = [
            (b00 * p0 + b10 * v0 + b01 * p1 + b11 * v1) / h**k
            for k, (b00, b10, b01, b11) in enumerate(basis)
        ]
        return out[0], out[1], out[2], out[3]

    return fn


def _moment_spline(
    p: FloatArray, times: FloatArray, bc: str, v0: FloatArray, vf: FloatArray
) -> Callable[[FloatArray], Derivs]:
    """C2 cubic spline in the second-derivative (moment) form, dense solve."""
    k = p.shape[0]
    h = np.diff(times)
    d = np.diff(p, axis=0) / h[:, None]
    A = np.zeros((k, k))
    rhs = np.zeros_like(p)
    for i in range(1, k - 1):
        A[i, i - 1], A[i, i], A[i, i + 1] = h[i - 1], 2 * (h[i - 1] + h[i]), h[i]
        rhs[i] = 6 * (d[i] - d[i - 1])
    if bc == "natural":
        A[0, 0] = A[-1, -1] = 1.0
    else:
        A[0, 0], A[0, 1] = 2 * h[0], h[0]
        rhs[0] = 6 * (d[0] - v0)
        A[-1, -2], A[-1, -1] = h[-1], 2 * h[-1]
        rhs[-1] = 6 * (vf - d[-1])
    M = np.linalg.solve(A, rhs)

    def fn(t: FloatArray) -> Derivs:
        i = _segment_index(t, times)
        hi = h[i][:, None]
        a = (times[i + 1] - t)[:, None]
        b = (t - times[i])[:, None]
        m0, m1, p0, p1 = M[i], M[i + 1], p[i], p[i + 1]
        q = (
            m0 * a**3 / (6 * hi)
            + m1 * b**3 / (6 * hi)
            + (p0 / hi - m0 * hi / 6) * a
            + (p1 / hi - m1 * hi / 6) * b
        )
        qd = (
            -m0 * a**2 / (2 * hi)
            + m1 * b**2 / (2 * hi)
            - (p0 / hi - m0 * hi / 6)
            + (p1 / hi - m1 * hi / 6)
        )
        qdd = m0 * a / hi + m1 * b / hi
        qddd = (m1 - m0) / hi + 0 * a
        return q, qd, qdd, qddd

    return fn


def via_cubic(
    points: npt.ArrayLike,
    times: npt.ArrayLike,
    velocities: str | npt.ArrayLike = "heuristic",
    *,
    v0: npt.ArrayLike | None = None,
    vf: npt.ArrayLike | None = None,
    bc: str = "clamped",
) -> RefTrajectory:
    """Reference of :func:`sixr.traj.via_cubic`."""
    p = point_list(points)
    k, n = p.shape
    t = time_list(times, "times", k)
    v0a, vfa = optional_vector(v0, "v0", n), optional_vector(vf, "vf", n)
    if bc not in ("clamped", "natural"):
        raise ValueError(f"bc: expected 'clamped' or 'natural', got {bc!r}")
    if isinstance(velocities, str):
        if velocities == "continuous":
            return RefTrajectory(
                t[-1], n, _moment_spline(p, t, bc, v0a, vfa), "via_cubic[continuous]"
            )
        if velocities != "heuristic":
            raise ValueError(
                f"velocities: expected 'heuristic', 'continuous' or an array of shape "
                f"({k}, {n}), got {velocities!r}"
            )
        slopes = np.diff(p, axis=0) / np.diff(t)[:, None]
        same_sign = slopes[:-1] * slopes[1:] > 0
        v = np.vstack([v0a, np.where(same_sign, 0.5 * (slopes[:-1] + slopes[1:]), 0.0), vfa])
        return RefTrajectory(t[-1], n, _hermite(p, v, t), "via_cubic[heuristic]")
    v = _as_float64(velocities, "velocities")
    if n == 1 and v.ndim == 1:
        v = v.reshape(-1, 1)
    if v.shape != (k, n):
        raise ValueError(f"velocities: expected shape ({k}, {n}) like points, got {v.shape}")
    if not np.all(np.isfinite(v)):
        raise ValueError("velocities: contains NaN or inf")
    return RefTrajectory(t[-1], n, _hermite(p, v, t), "via_cubic[given]")


# ------------------------------------------------------------------------- LSPB
def via_lspb(points: npt.ArrayLike, times: npt.ArrayLike, *, blend: float = 1 / 3) -> RefTrajectory:
    """Reference of :func:`sixr.traj.via_lspb`: polyline plus one bump per blend.

    With corners ``c_i`` and blend widths ``τ_i``, ``q(t) = ℓ(t) + Σ_i (a_i/2)
    max(0, τ_i/2 − |t − c_i|)²`` where ℓ is the polyline through ``(0, p_0)``,
    ``(c_i, p_i)``, ``(T, p_{K−1})`` and ``a_i`` the change of its slope at ``c_i``
    divided by ``τ_i``.
    """
    p = point_list(points)
    k, n = p.shape
    t = time_list(times, "times", k)
    bl = fraction(blend, "blend", 0.0, 0.5, closed_high=True)
    h = np.diff(t)
    T = t[-1]
    left = np.concatenate([[np.inf], h])
    right = np.concatenate([h, [np.inf]])
    tau = bl * np.minimum(left, right)
    c = t.copy()
    c[0], c[-1] = tau[0] / 2, T - tau[-1] / 2
    nodes = np.concatenate([[0.0], c, [T]])
    values = np.vstack([p[:1], p, p[-1:]])
    slopes = np.diff(values, axis=0) / np.where(np.diff(nodes) > 0, np.diff(nodes), 1.0)[:, None]
    # Slope change at corner i (node i + 1): slope of piece i+1 minus piece i.
    acc = (slopes[1:] - slopes[:-1]) / tau[:, None]

    def fn(tq: FloatArray) -> Derivs:
        j = np.clip(np.searchsorted(nodes, tq, side="right") - 1, 0, len(nodes) - 2)
        q = values[j] + slopes[j] * (tq - nodes[j])[:, None]
        qd = slopes[j].copy()
        qdd = np.zeros_like(q)
        for i in range(k):
            u = tq - c[i]
            w = np.maximum(0.0, tau[i] / 2 - np.abs(u))[:, None]
            side = np.where(u >= 0, 1.0, -1.0)[:, None]
            inside = ((u >= -tau[i] / 2) & (u < tau[i] / 2)) | ((i == k - 1) & (tq == T))
            q = q + 0.5 * acc[i] * w**2
            qd = qd - acc[i] * w * side
            qdd = qdd + np.where(inside[:, None], acc[i], 0.0)
        return q, qd, qdd, np.zeros_like(q)

    return RefTrajectory(T, n, fn, "via_lspb")


def lspb(
    q0: npt.ArrayLike, qf: npt.ArrayLike, duration: float, *, blend: float = 1 / 3
) -> RefTrajectory:
    """Reference of :func:`sixr.traj.lspb`."""
    a, b = _move(q0, qf)
    T = positive_duration(duration)
    fraction(blend, "blend", 0.0, 0.5, closed_high=True)
    tr = via_lspb(np.vstack([a, b]), [0.0, T], blend=blend)
    tr.method = "lspb"
    return tr


# -------------------------------------------------------------------- B-splines
def _basis(t: FloatArray, u: FloatArray, p: int, k: int = 0) -> FloatArray:
    """Cox–de Boor: the k-th derivative of every degree-p basis function at t,
    shape ``(M, len(u) − p − 1)``. The last non-empty span is closed on the right."""
    if k > p:
        return np.zeros((t.shape[0], len(u) - p - 1))
    if p == 0:
        N = ((u[:-1] <= t[:, None]) & (t[:, None] < u[1:])).astype(float)
        last = np.nonzero(u[:-1] < u[1:])[0][-1]
        N[t == u[-1], last] = 1.0
        return N
    d1 = u[p:-1] - u[: -p - 1]  # u_{i+p} − u_i
    d2 = u[p + 1 :] - u[1:-p]  # u_{i+p+1} − u_{i+1}
    inv1 = np.divide(1.0, d1, out=np.zeros_like(d1), where=d1 > 0)
    inv2 = np.divide(1.0, d2, out=np.zeros_like(d2), where=d2 > 0)
    if k == 0:
        lower = _basis(t, u, p - 1, 0)
        w1 = (t[:, None] - u[: -p - 1]) * inv1
        w2 = (u[p + 1 :] - t[:, None]) * inv2
        return w1 * lower[:, :-1] + w2 * lower[:, 1:]
    # N^(k)_{i,p} = p (N^(k−1)_{i,p−1} / (u_{i+p} − u_i)
    #                 − N^(k−1)_{i+1,p−1} / (u_{i+p+1} − u_{i+1}))
    lower = _basis(t, u, p - 1, k - 1)
    return p * (lower[:, :-1] * inv1 - lower[:, 1:] * inv2)


def _spline_fn(u: FloatArray, p: int, C: FloatArray) -> Callable[[FloatArray], Derivs]:
    def fn(t: FloatArray) -> Derivs:
        out = [_basis(t, u, p, k) @ C for k in range(4)]
        return out[0], out[1], out[2], out[3]

    return fn


def _clamped(breaks: FloatArray, p: int) -> FloatArray:
    return np.concatenate([[breaks[0]] * (p + 1), breaks[1:-1], [breaks[-1]] * (p + 1)])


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
) -> RefTrajectory:
    """Reference of :func:`sixr.traj.bspline` (Cox–de Boor, dense collocation)."""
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
        ends = {
            1: (optional_vector(v0, "v0", n), optional_vector(vf, "vf", n)),
            2: (optional_vector(a0, "a0", n), optional_vector(af, "af", n)),
        }
        u = _clamped(t, deg)
        ncp = k + deg - 1
        rows, rhs = [], []
        T0, TE = np.array([0.0]), np.array([t[-1]])
        for d in range((deg - 1) // 2 + 1):
            rows.append(_basis(T0, u, deg, d)[0])
            rhs.append(p[0] if d == 0 else ends[d][0])
            rows.append(_basis(TE, u, deg, d)[0])
            rhs.append(p[-1] if d == 0 else ends[d][1])
        if k > 2:
            B = _basis(t[1:-1], u, deg, 0)
            rows.extend(B)
            rhs.extend(p[1:-1])
        A = np.array(rows)
        assert A.shape == (ncp, ncp)
        C = np.linalg.solve(A, np.array(rhs))
        return RefTrajectory(t[-1], n, _spline_fn(u, deg, C), f"bspline[{deg}]")
    if not 1 <= deg <= 7:
        raise ValueError(f"degree: control-point B-splines need degree 1 to 7, got {deg}")
    if k < deg + 1:
        raise ValueError(
            f"points: a degree-{deg} B-spline needs at least {deg + 1} control points, got {k}"
        )
    if any(x is not None for x in (v0, vf, a0, af)):
        raise ValueError("v0: end conditions apply only with interpolate=True")
    tt = _as_float64(times, "times")
    if tt.ndim == 0:
        tt = np.linspace(0.0, positive_duration(float(tt), "times"), k - deg + 1)
    b = time_list(tt, "times", k - deg + 1)
    return RefTrajectory(b[-1], n, _spline_fn(_clamped(b, deg), deg, p), f"bspline[{deg}, control]")


def bspline_move(
    q0: npt.ArrayLike, qf: npt.ArrayLike, duration: float, *, blend: float = 0.25
) -> RefTrajectory:
    """Reference of :func:`sixr.traj.bspline_move`: the control points from the
    velocity polygon ``[0, V, V, V, 0]`` integrated over the knot spans."""
    a, b = _move(q0, qf)
    T = positive_duration(duration)
    bl = fraction(blend, "blend", 0.0, 0.5, closed_high=False)
    tr = bl * T
    u = _clamped(np.array([0.0, tr, T - tr, T]), 3)
    V = 1.0 / (T - 2 * tr / 3)
    vel = np.array([0.0, V, V, V, 0.0])
    # c_{i+1} = c_i + d_i (u_{i+4} − u_{i+1}) / 3 (integral of the derivative spline).
    s = np.concatenate([[0.0], np.cumsum(vel * (u[4:9] - u[1:6]) / 3)])
    control = a[None, :] + s[:, None] * (b - a)[None, :]
    ref = RefTrajectory(T, a.shape[0], _spline_fn(u, 3, control), "bspline_move")
    return ref


# ----------------------------------------------------------------------- hybrid
def hybrid(
    q0: npt.ArrayLike,
    qf: npt.ArrayLike,
    duration: float,
    *,
    switch: float = 0.5,
    blend: float = 0.25,
) -> RefTrajectory:
    """Reference of :func:`sixr.traj.hybrid` from the closed-form speed profile.

    First half (the second mirrors it: ``s(t) = 1 − s(T − t)``):
    ``ṡ = σV (t/t_s)²`` on ``[0, t_s]``, ``ṡ = V − (1 − σ) V (1 − (t − t_s)/h)²`` on
    ``[t_s, t_r]``, ``ṡ = V`` after; positions are the integrals.
    """
    a, b = _move(q0, qf)
    T = positive_duration(duration)
    sig = fraction(switch, "switch", 0.0, 1.0, closed_high=False)
    bl = fraction(blend, "blend", 0.0, 0.5, closed_high=True)
    tr = bl * T
    ts, h = sig * tr, (1 - sig) * tr
    V = 1.0 / (T - 2 * tr * (1 + sig) / 3)
    s_ts = sig * V * ts / 3
    s_tr = V * tr * (2 - sig) / 3
    dq = b - a

    def half(t: FloatArray) -> Derivs:
        """Profile on the first half (t ≤ T/2)."""
        x = t / ts
        w = 1 - (t - ts) / h
        A = t <= ts
        R = (t > ts) & (t <= tr)
        s = np.where(
            A,
            sig * V * ts * x**3 / 3,
            np.where(
                R, s_ts + V * (t - ts) - (1 - sig) * V * h * (1 - w**3) / 3, s_tr + V * (t - tr)
            ),
        )
        sd = np.where(A, sig * V * x**2, np.where(R, V - (1 - sig) * V * w**2, V))
        sdd = np.where(A, 2 * sig * V * x / ts, np.where(R, 2 * (1 - sig) * V * w / h, 0.0))
        sddd = np.where(A, 2 * sig * V / ts**2, np.where(R, -2 * (1 - sig) * V / h**2, 0.0))
        return s, sd, sdd, sddd

    def fn(t: FloatArray) -> Derivs:
        second = t > T / 2
        s, sd, sdd, sddd = half(np.where(second, T - t, t))
        s = np.where(second, 1 - s, s)
        sdd = np.where(second, -sdd, sdd)
        return (
            a + s[:, None] * dq,
            sd[:, None] * dq,
            sdd[:, None] * dq,
            sddd[:, None] * dq,
        )

    return RefTrajectory(T, a.shape[0], fn, "hybrid")
