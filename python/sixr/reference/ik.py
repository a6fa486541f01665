"""Pure-numpy closed-form IK of spherical-wrist arms (Pieper), vectorised over poses.

Same derivation, slots, flags and statuses as the Rust solver (``sixr.Robot.ik`` with
``solver="spherical"``), written for reading. See the Rust module
``rust/core/src/ik/spherical.rs`` for the derivation; in short, with the flange pose
``(R, p)`` the wrist centre is ``W = p − d6·R e_z = T01 T12 T23 · u``, which gives the
position joints θ1–θ3 from trigonometric equations ``A cos θ + B sin θ = C``; the wrist
``RotZ(θ4) RotX(α4) RotZ(θ5) RotX(α5) RotZ(θ6)`` gives θ4–θ6.

Slots: ``slot = 4·b1 + 2·b2 + b3`` (b3: wrist flip, θ5 = ±acos; b2: the θ3 root;
b1: the θ1 root for ``parallel23`` arms, the θ2 root for ``shoulder-intersecting`` and
``shoulder-parallel`` arms; for ``quartic`` arms ``2·b1 + b2`` indexes the sorted θ3
roots).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from .._validate import FloatArray, as_poses
from ..ik import (
    FLAG_APPROXIMATE,
    FLAG_IN_LIMITS,
    FLAG_SINGULAR,
    FLAG_VALID,
    IKSolutions,
    Status,
    make_solutions,
)
from .fk import fk as ref_fk
from .fk import jacobian as ref_jacobian

if TYPE_CHECKING:
    from ..robot import Robot

LENGTH_TOL = 1e-10
ANGLE_TOL = 1e-10
MIN_TWIST = 1e-6
REACH_TOL = 1e-9
FREE_TOL = 1e-10
FREE_EQUATION = 1e-8
SINGULAR_DET = 1e-7
ACCEPT = 1e-10
POLISH_ABOVE = 1e-13
POSE_TOLERANCE = 1e-6


# ----------------------------------------------------------------------------- model
def modified_chain(robot: Robot) -> dict[str, FloatArray]:
    """The robot as a modified-DH chain: alpha, a, d, offset (6,), base, tool (4, 4).

    A standard table ``Π RotZ(θ) TransZ(d) TransX(a) RotX(α)`` is the modified chain
    with ``α'_0 = a'_0 = 0``, ``α'_i = α_{i-1}``, ``a'_i = a_{i-1}``, and the last
    factor ``TransX(a_6) RotX(α_6)`` moved into the tool.
    """
    alpha, a = robot.alpha.copy(), robot.a.copy()
    tool = robot.tool
    if robot.convention == "standard":
        ca, sa = np.cos(alpha[5]), np.sin(alpha[5])
        flange = np.array([[1, 0, 0, a[5]], [0, ca, -sa, 0], [0, sa, ca, 0], [0, 0, 0, 1.0]])
        tool = flange @ tool
        alpha = np.concatenate([[0.0], alpha[:5]])
        a = np.concatenate([[0.0], a[:5]])
    return {
        "alpha": alpha,
        "a": a,
        "d": robot.d,
        "offset": robot.offset,
        "base": robot.base,
        "tool": tool,
    }


def scale_of(chain: dict[str, FloatArray]) -> float:
    """Length scale L = Σ|a| + Σ|d| + |tool translation|."""
    return float(
        np.abs(chain["a"]).sum() + np.abs(chain["d"]).sum() + np.linalg.norm(chain["tool"][:3, 3])
    )


def arm_case(robot: Robot) -> str | None:
    """How the arm part is solved (same tolerances as the core), or None."""
    ch = modified_chain(robot)
    L = scale_of(ch)
    a, d, sa = ch["a"], ch["d"], np.abs(np.sin(ch["alpha"]))

    def zero(x: float) -> bool:
        return abs(x) <= LENGTH_TOL * L

    if not (zero(a[4]) and zero(a[5]) and zero(d[4]) and sa[4] > MIN_TWIST and sa[5] > MIN_TWIST):
        return None
    if sa[2] <= ANGLE_TOL and sa[1] > MIN_TWIST and not zero(a[2]):
        return "parallel23"
    if zero(a[1]) and sa[1] > MIN_TWIST:
        return "shoulder-intersecting"
    if sa[1] <= ANGLE_TOL and not zero(a[1]) and sa[2] > MIN_TWIST:
        return "shoulder-parallel"
    if sa[1] > MIN_TWIST and sa[2] > MIN_TWIST:
        return "quartic"
    return None


# ------------------------------------------------------------------------ equations
def trig_solve(
    A: FloatArray, B: FloatArray, C: FloatArray, mag: float, fallback: float, approximate: bool
) -> tuple[
    FloatArray, FloatArray, npt.NDArray[np.bool_], npt.NDArray[np.bool_], npt.NDArray[np.bool_]
]:
    """Roots of ``A cos θ + B sin θ = C`` elementwise.

    Returns ``(θ+, θ−, exists, singular, clamped)``: θ± = atan2(B, A) ± acos(C/R).
    """
    R = np.hypot(A, B)
    degenerate = R <= FREE_EQUATION * mag
    holds = np.abs(C) <= R * (1 + REACH_TOL) + 1e-9 * mag
    with np.errstate(divide="ignore", invalid="ignore"):
        x = np.where(degenerate, 0.0, C / np.where(degenerate, 1.0, R))
    beyond = np.abs(x) > 1 + REACH_TOL
    half = np.arccos(np.clip(x, -1, 1))
    phi = np.arctan2(B, A)
    plus = np.where(degenerate, fallback, phi + half)
    minus = np.where(degenerate, fallback, phi - half)
    exists = np.where(degenerate, holds | approximate, ~beyond | approximate)
    singular = degenerate
    clamped = np.where(degenerate, ~holds, beyond)
    return plus, minus, exists, singular, clamped


def rot_x(c: FloatArray | float, s: FloatArray | float) -> FloatArray:
    c, s = np.broadcast_arrays(np.asarray(c, float), np.asarray(s, float))
    R = np.zeros((*c.shape, 3, 3))
    R[..., 0, 0] = 1
    R[..., 1, 1], R[..., 1, 2], R[..., 2, 1], R[..., 2, 2] = c, -s, s, c
    return R


def rot_z(t: FloatArray) -> FloatArray:
    c, s = np.cos(t), np.sin(t)
    R = np.zeros((*np.shape(t), 3, 3))
    R[..., 2, 2] = 1
    R[..., 0, 0], R[..., 0, 1], R[..., 1, 0], R[..., 1, 1] = c, -s, s, c
    return R


class _Arm:
    """Constants of one spherical arm; methods vectorised over poses."""

    def __init__(self, robot: Robot, case: str) -> None:
        ch = modified_chain(robot)
        self.case = case
        self.ca, self.sa = np.cos(ch["alpha"]), np.sin(ch["alpha"])
        self.a, self.d, self.offset = ch["a"], ch["d"], ch["offset"]
        self.L = scale_of(ch)
        self.up = np.array([self.a[3], -self.sa[3] * self.d[3], self.ca[3] * self.d[3] + self.d[2]])

    def f_of(self, c3: FloatArray, s3: FloatArray) -> FloatArray:
        """f(θ3) = T23 u, shape (..., 3)."""
        u = self.up
        x = self.a[2] + c3 * u[0] - s3 * u[1]
        y = s3 * u[0] + c3 * u[1]
        return np.stack(
            [x, self.ca[2] * y - self.sa[2] * u[2], self.sa[2] * y + self.ca[2] * u[2]], -1
        )

    def g_of(self, c2: FloatArray, s2: FloatArray, f: FloatArray) -> FloatArray:
        """g(θ2, θ3) = T12 f, shape (..., 3)."""
        x = self.a[1] + c2 * f[..., 0] - s2 * f[..., 1]
        y = s2 * f[..., 0] + c2 * f[..., 1]
        z = f[..., 2] + self.d[1]
        return np.stack([x, self.ca[1] * y - self.sa[1] * z, self.sa[1] * y + self.ca[1] * z], -1)

    def theta1(
        self, r: FloatArray, g: FloatArray, fallback: float
    ) -> tuple[FloatArray, npt.NDArray[np.bool_]]:
        gxy = np.hypot(g[..., 0], g[..., 1])
        sing = gxy <= FREE_TOL * self.L
        t = np.arctan2(r[..., 1], r[..., 0]) - np.arctan2(g[..., 1], g[..., 0])
        return np.where(sing, fallback, t), sing


def _arm_solutions(arm: _Arm, r: FloatArray, fb: FloatArray, approximate: bool) -> list[tuple]:
    """Position solutions per arm slot 0..3: (θ1, θ2, θ3, exists, singular, clamped)."""
    ca, sa, a, d, up, L = arm.ca, arm.sa, arm.a, arm.d, arm.up, arm.L
    rho2 = r[:, 0] ** 2 + r[:, 1] ** 2 + (r[:, 2] - d[0]) ** 2
    z = r[:, 2] - d[0]
    n = r.shape[0]
    out: list[tuple] = [None] * 4  # type: ignore[list-item]
    if arm.case == "parallel23":
        h = ca[2] * up[2] + d[1]
        t1 = trig_solve(-sa[1] * r[:, 1], sa[1] * r[:, 0], h - ca[1] * z, L, fb[0], approximate)
        for b1 in range(2):
            th1 = t1[b1]
            c1, s1 = np.cos(th1), np.sin(th1)
            wx = c1 * r[:, 0] + s1 * r[:, 1]
            wy = -s1 * r[:, 0] + c1 * r[:, 1]
            gx = wx - a[1]
            gy = ca[1] * wy + sa[1] * z
            dd = gx**2 + gy**2
            t3 = trig_solve(
                np.full(n, 2 * a[2] * up[0]),
                np.full(n, -2 * a[2] * up[1]),
                dd - a[2] ** 2 - up[0] ** 2 - up[1] ** 2,
                L * L,
                fb[2],
                approximate,
            )
            for b2 in range(2):
                th3 = t3[b2]
                f = arm.f_of(np.cos(th3), np.sin(th3))
                fxy = np.hypot(f[:, 0], f[:, 1])
                sing2 = (fxy <= FREE_TOL * L) | (np.sqrt(dd) <= FREE_TOL * L)
                th2 = np.where(sing2, fb[1], np.arctan2(gy, gx) - np.arctan2(f[:, 1], f[:, 0]))
                out[2 * b1 + b2] = (
                    th1,
                    th2,
                    th3,
                    t1[2] & t3[2],
                    t1[3] | t3[3] | sing2,
                    t1[4] | t3[4],
                )
    elif arm.case in ("shoulder-intersecting", "shoulder-parallel"):
        if arm.case == "shoulder-intersecting":
            k3c = up @ up + a[2] ** 2 + d[1] ** 2 + 2 * d[1] * ca[2] * up[2]
            t3 = trig_solve(
                np.full(n, 2 * a[2] * up[0] + 2 * d[1] * sa[2] * up[1]),
                np.full(n, 2 * d[1] * sa[2] * up[0] - 2 * a[2] * up[1]),
                rho2 - k3c,
                L * L,
                fb[2],
                approximate,
            )
        else:
            t3 = trig_solve(
                np.full(n, sa[2] * up[1]),
                np.full(n, sa[2] * up[0]),
                ca[1] * z - d[1] - ca[2] * up[2],
                L,
                fb[2],
                approximate,
            )
        for b2 in range(2):
            th3 = t3[b2]
            f = arm.f_of(np.cos(th3), np.sin(th3))
            if arm.case == "shoulder-intersecting":
                t2 = trig_solve(
                    sa[1] * f[:, 1],
                    sa[1] * f[:, 0],
                    z - ca[1] * (f[:, 2] + d[1]),
                    L,
                    fb[1],
                    approximate,
                )
            else:
                k3 = (f**2).sum(-1) + a[1] ** 2 + d[1] ** 2 + 2 * d[1] * f[:, 2]
                t2 = trig_solve(
                    2 * a[1] * f[:, 0], -2 * a[1] * f[:, 1], rho2 - k3, L * L, fb[1], approximate
                )
            for b1 in range(2):
                th2 = t2[b1]
                g = arm.g_of(np.cos(th2), np.sin(th2), f)
                th1, sing1 = arm.theta1(r, g, fb[0])
                out[2 * b1 + b2] = (
                    th1,
                    th2,
                    th3,
                    t3[2] & t2[2],
                    t3[3] | t2[3] | sing1,
                    t3[4] | t2[4],
                )
    else:  # quartic
        roots = [_quartic_theta3(arm, rho2[i], z[i]) for i in range(n)]
        for slot in range(4):
            th3 = np.array([rt[slot][0] if slot < len(rt) else 0.0 for rt in roots])
            exists = np.array([slot < len(rt) for rt in roots])
            f = arm.f_of(np.cos(th3), np.sin(th3))
            k3 = (f**2).sum(-1) + a[1] ** 2 + d[1] ** 2 + 2 * d[1] * f[:, 2]
            x = (rho2 - k3) / (2 * a[1])
            y = (z - ca[1] * (f[:, 2] + d[1])) / sa[1]
            th2 = np.arctan2(y, x) - np.arctan2(f[:, 1], f[:, 0])
            g = arm.g_of(np.cos(th2), np.sin(th2), f)
            th1, sing1 = arm.theta1(r, g, fb[0])
            out[slot] = (th1, th2, th3, exists, sing1, np.zeros(n, bool))
    return out


def _quartic_theta3(arm: _Arm, rho2: float, z: float) -> list[tuple[float, bool]]:
    """Real roots θ3 of X² + Y² − f1² − f2² = 0 for one pose (np.roots on e^{iθ})."""
    ca, sa, a, d, up = arm.ca, arm.sa, arm.a, arm.d, arm.up
    f1 = np.array([a[2], up[0], -up[1]])
    f2 = np.array([-sa[2] * up[2], ca[2] * up[1], ca[2] * up[0]])
    f3 = np.array([ca[2] * up[2], sa[2] * up[1], sa[2] * up[0]])
    ff = np.array([up @ up + a[2] ** 2, 2 * a[2] * up[0], -2 * a[2] * up[1]])
    k3 = ff + np.array([a[1] ** 2 + d[1] ** 2, 0, 0]) + 2 * d[1] * f3
    X = np.array([rho2, 0, 0]) - k3
    X = X / (2 * a[1])
    Y = (np.array([z, 0, 0]) - ca[1] * (f3 + np.array([d[1], 0, 0]))) / sa[1]
    p = np.zeros(5)
    for form, sign in ((X, 1), (Y, 1), (f1, -1), (f2, -1)):
        al, be, ga = form
        p += sign * np.array(
            [
                al * al + 0.5 * (be * be + ga * ga),
                2 * al * be,
                2 * al * ga,
                0.5 * (be * be - ga * ga),
                be * ga,
            ]
        )
    coeffs = np.array(
        [p[3] - 1j * p[4], p[1] - 1j * p[2], 2 * p[0], p[1] + 1j * p[2], p[3] + 1j * p[4]]
    )
    norm = np.abs(p).max()
    if norm == 0:
        return []
    while coeffs.size > 1 and abs(coeffs[0]) <= 1e-14 * norm:
        coeffs = coeffs[1:]

    def F(t: float) -> tuple[float, float]:
        v = p[0] + p[1] * np.cos(t) + p[2] * np.sin(t) + p[3] * np.cos(2 * t) + p[4] * np.sin(2 * t)
        dv = (
            -p[1] * np.sin(t)
            + p[2] * np.cos(t)
            - 2 * p[3] * np.sin(2 * t)
            + 2 * p[4] * np.cos(2 * t)
        )
        return v, dv

    out: list[tuple[float, bool]] = []
    for zr in np.roots(coeffs):
        if abs(abs(zr) - 1) > 1e-4:
            continue
        t = float(np.angle(zr))
        for _ in range(6):
            v, dv = F(t)
            if abs(dv) <= 1e-300:
                break
            step = v / dv
            t -= float(np.clip(step, -0.1, 0.1))
            if abs(step) < 1e-15:
                break
        v, dv = F(t)
        if abs(v) > 1e-9 * max(norm, arm.L**2 * 1e-12):
            continue
        t = float(_wrap(np.array(t)))
        if any(abs(_wrap(np.array(u - t))) < 1e-9 for u, _ in out):
            continue
        out.append((t, bool(abs(dv) < 1e-7 * norm)))
    return sorted(out)[:4]


def _wrap(x: FloatArray) -> FloatArray:
    """Wrap to (−π, π]."""
    w = np.asarray(x) - 2 * np.pi * np.round(np.asarray(x) / (2 * np.pi))
    w = np.where(w <= -np.pi, w + 2 * np.pi, w)
    return np.where(w > np.pi, w - 2 * np.pi, w)


def _wrist(arm: _Arm, M: FloatArray, fb: FloatArray, approximate: bool) -> list[tuple]:
    """The two wrist solutions (θ4, θ5, θ6, exists, singular, clamped) of M (n, 3, 3)."""
    ca4, sa4, ca5, sa5 = arm.ca[4], arm.sa[4], arm.ca[5], arm.sa[5]
    c5 = (ca4 * ca5 - M[:, 2, 2]) / (sa4 * sa5)
    beyond = np.abs(c5) > 1 + REACH_TOL
    half = np.arccos(np.clip(c5, -1, 1))
    out = []
    for th5 in (half, -half):
        s5, c5b = np.sin(th5), np.cos(th5)
        vx = sa5 * s5
        vy = -ca4 * sa5 * c5b - sa4 * ca5
        mxy = np.hypot(M[:, 0, 2], M[:, 1, 2])
        sing = (np.hypot(vx, vy) < FREE_TOL) | (mxy < FREE_TOL)
        th4 = np.where(sing, fb[3], np.arctan2(M[:, 1, 2], M[:, 0, 2]) - np.arctan2(vy, vx))
        pre = rot_z(th4) @ rot_x(ca4, sa4) @ rot_z(th5) @ rot_x(ca5, sa5)
        N = np.swapaxes(pre, -1, -2) @ M
        th6 = np.arctan2(N[:, 1, 0], N[:, 0, 0])
        out.append((th4, th5, th6, ~beyond | approximate, sing, beyond))
    return out


# ------------------------------------------------------------------------- checks
def _log_norm(R: FloatArray) -> FloatArray:
    """|log(R)| (rotation angle) of (..., 3, 3) rotations."""
    w = np.stack(
        [R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], R[..., 1, 0] - R[..., 0, 1]], -1
    )
    tr = np.trace(R, axis1=-2, axis2=-1)
    return np.arctan2(np.linalg.norm(w, axis=-1), tr - 1)


def residual(robot: Robot, T: FloatArray, q: FloatArray) -> FloatArray:
    """Residual ``max(|Δp|, L·|log(R* Rᵀ)|)`` of joints q (..., 6) for poses T (..., 4, 4)."""
    L = robot.scale
    flat = q.reshape(-1, 6)
    F = ref_fk(robot, flat).reshape(*q.shape[:-1], 4, 4)
    # Divided by L, so that the squares of lengths near 1e300 do not overflow.
    dp = L * np.linalg.norm((T[..., :3, 3] - F[..., :3, 3]) / L, axis=-1)
    ang = _log_norm(T[..., :3, :3] @ np.swapaxes(F[..., :3, :3], -1, -2))
    return np.maximum(dp, L * ang)


def _newton(robot: Robot, T: FloatArray, q: FloatArray, iters: int) -> FloatArray:
    """Newton on the pose error for rows q (m, 6) against T (m, 4, 4); keeps the best."""
    L = robot.scale
    best = q.copy()
    best_r = residual(robot, T, best)
    cur = q.copy()
    for _ in range(iters):
        F = ref_fk(robot, cur)
        J = ref_jacobian(robot, cur).copy()
        dp = T[:, :3, 3] - F[:, :3, 3]
        E = T[:, :3, :3] @ np.swapaxes(F[:, :3, :3], -1, -2)
        w = np.stack(
            [E[:, 2, 1] - E[:, 1, 2], E[:, 0, 2] - E[:, 2, 0], E[:, 1, 0] - E[:, 0, 1]], -1
        )
        ang = _log_norm(E)
        sin2 = np.linalg.norm(w, axis=-1)
        with np.errstate(divide="ignore", invalid="ignore"):
            k = np.where(sin2 > 1e-300, ang / sin2, 0.5)
        e = np.concatenate([dp / L, w * k[:, None]], -1)
        J[:, :3, :] /= L
        try:
            step = np.linalg.solve(J, e[..., None])[..., 0]
        except np.linalg.LinAlgError:
            break
        m = np.abs(step).max(-1, keepdims=True)
        step = np.where(m > 0.5, step * 0.5 / np.maximum(m, 1e-300), step)
        cur = cur + np.nan_to_num(step)
        r = residual(robot, T, cur)
        better = r < best_r
        best[better], best_r[better] = cur[better], r[better]
    return best


def scaled_det(robot: Robot, q: FloatArray) -> FloatArray:
    """det of the Jacobian with position rows divided by L, for q (..., 6)."""
    J = ref_jacobian(robot, q.reshape(-1, 6)).copy()
    J[:, :3] /= robot.scale
    return np.linalg.det(J).reshape(q.shape[:-1])


def _valid_pose(T: FloatArray) -> npt.NDArray[np.bool_]:
    finite = np.isfinite(T).all(axis=(-1, -2))
    Tz = np.where(np.isfinite(T), T, 0.0)
    bottom = np.abs(Tz[:, 3] - np.array([0, 0, 0, 1.0])).max(-1) <= POSE_TOLERANCE
    R = Tz[:, :3, :3]
    orth = np.abs(np.swapaxes(R, -1, -2) @ R - np.eye(3)).max(axis=(-1, -2)) <= POSE_TOLERANCE
    det = np.abs(np.linalg.det(R) - 1) <= POSE_TOLERANCE
    return finite & bottom & orth & det


def _in_limits(q: FloatArray, lo: FloatArray, hi: FloatArray) -> npt.NDArray[np.bool_]:
    two_pi = 2 * np.pi
    with np.errstate(invalid="ignore"):
        k = np.ceil((lo - q) / two_pi)
        ok = (q + two_pi * k <= hi) | np.isinf(lo) | np.isinf(hi)
    return np.asarray(ok.all(-1))


# ----------------------------------------------------------------------- solver
def ik(
    robot: Robot,
    T: npt.ArrayLike,
    *,
    q_ref: npt.ArrayLike | None = None,
    approximate: bool = False,
    max_deviation: float | None = None,
    polish: bool = True,
) -> IKSolutions:
    """All solutions of spherical-wrist arms; same contract as ``robot.ik(T, "spherical")``.

    Approximate mode clamps the equations like the core but does not run the core's
    Levenberg–Marquardt step, so approximate residuals may be larger than the core's.
    """
    case = arm_case(robot)
    if case is None:
        raise ValueError("solver: 'spherical' needs the last three joint axes to meet in one point")
    arm = _Arm(robot, case)
    poses, single = as_poses(T)
    n = poses.shape[0]
    good = _valid_pose(poses)
    P = np.where(good[:, None, None], poses, np.eye(4))
    # Re-orthonormalise the rotation (two polar steps), as the core does.
    R = P[:, :3, :3]
    for _ in range(2):
        R = 0.5 * (R + np.swapaxes(np.linalg.inv(R), -1, -2))
    P = P.copy()
    P[:, :3, :3] = R
    ch = modified_chain(robot)
    flange = np.linalg.inv(ch["base"]) @ P @ np.linalg.inv(ch["tool"])
    fb = arm.offset.copy()
    if q_ref is not None:
        fb = np.asarray(q_ref, float).reshape(6) + arm.offset  # one reference for all
    Rf, pf = flange[:, :3, :3], flange[:, :3, 3]
    W = pf - arm.d[5] * Rf[:, :, 2]
    r = np.stack(
        [
            W[:, 0] - arm.a[0],
            arm.ca[0] * W[:, 1] + arm.sa[0] * W[:, 2],
            -arm.sa[0] * W[:, 1] + arm.ca[0] * W[:, 2],
        ],
        -1,
    )
    K = 8
    theta = np.full((n, K, 6), np.nan)
    exists = np.zeros((n, K), bool)
    singular = np.zeros((n, K), bool)
    clamped = np.zeros((n, K), bool)
    for arm_slot, sol in enumerate(_arm_solutions(arm, r, fb, approximate)):
        th1, th2, th3, ex, sg, cl = sol
        R03 = np.eye(3)
        for i, th in enumerate((th1, th2, th3)):
            R03 = R03 @ rot_x(arm.ca[i], arm.sa[i]) @ rot_z(th)
        M = rot_x(arm.ca[3], -arm.sa[3]) @ np.swapaxes(R03, -1, -2) @ Rf
        for b3, (th4, th5, th6, ex2, sg2, cl2) in enumerate(_wrist(arm, M, fb, approximate)):
            k = 2 * arm_slot + b3
            theta[:, k] = np.stack([th1, th2, th3, th4, th5, th6], -1)
            exists[:, k] = ex & ex2 & good
            singular[:, k] = sg | sg2
            clamped[:, k] = cl | cl2
    q = _wrap(theta - arm.offset)
    q = np.where(exists[..., None], q, np.nan)
    L = robot.scale
    Tk = np.broadcast_to(P[:, None], (n, K, 4, 4))
    res = np.where(exists, residual(robot, Tk, np.nan_to_num(q)), np.nan)
    if polish:
        redo = exists & (res > POLISH_ABOVE * L) & ~(clamped & approximate)
        if redo.any():
            idx = np.nonzero(redo)
            qp = _newton(robot, np.ascontiguousarray(Tk[idx]), q[idx], 4)
            rp = residual(robot, np.ascontiguousarray(Tk[idx]), qp)
            better = rp < res[idx]
            q[idx[0][better], idx[1][better]] = _wrap(qp[better])
            res[idx[0][better], idx[1][better]] = residual(
                robot, np.ascontiguousarray(Tk[idx][better]), _wrap(qp[better])
            )
    exact = exists & (res <= ACCEPT * L)
    dev = np.inf if max_deviation is None else max_deviation
    approx_ok = exists & approximate & clamped & ~exact & (res <= dev)
    valid = exact | approx_ok
    q = np.where(valid[..., None], q, np.nan)
    res = np.where(valid, res, np.nan)
    det = np.where(valid, scaled_det(robot, np.nan_to_num(q)), np.inf)
    singular = valid & (singular | (np.abs(det) < SINGULAR_DET))
    flags = valid.astype(np.uint8) * FLAG_VALID
    flags |= singular.astype(np.uint8) * FLAG_SINGULAR
    flags |= (valid & approx_ok).astype(np.uint8) * FLAG_APPROXIMATE
    inlim = valid & _in_limits(np.nan_to_num(q), robot.lower, robot.upper)
    flags |= inlim.astype(np.uint8) * FLAG_IN_LIMITS
    status = np.full(n, Status.OK, np.uint8)
    status[~(valid & inlim).any(-1)] = Status.OUTSIDE_LIMITS
    status[(valid & singular).any(-1) & (valid & inlim).any(-1)] = Status.SINGULAR
    status[approx_ok.any(-1)] = Status.APPROXIMATE
    status[~valid.any(-1)] = Status.UNREACHABLE
    status[~good] = Status.INVALID
    return make_solutions(q, res, flags, status, "spherical", single)
