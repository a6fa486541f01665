"""Tool paths through poses: straight lines, slerp orientation, optional blends.

A :class:`CartesianPath` through poses ``T_0 … T_{P−1}`` is made of segments. On
segment ``i`` the tool position moves on the straight line from ``p_i`` to ``p_{i+1}``
and its orientation by the short-way slerp ``R_i · exp(u · log(R_iᵀ R_{i+1}))``, both
uniformly in the segment's local parameter ``u ∈ [0, 1]``.

The path parameter ``s ∈ [0, 1]`` is proportional to the *combined length*
``λ = Σ (|Δp| + L · |Δθ|)`` along the segments, with ``L`` the rotation length (the
robot's scale by default), so a segment of ``ℓ_i = |Δp_i| + L θ_i`` occupies a share
``ℓ_i / Λ`` of ``s``.

Blends (``blend=r``): at a via pose the tool leaves segment ``i − 1`` at combined
distance ``τ = min(r, ℓ_{i−1}/2, ℓ_i/2)`` before the corner and joins segment ``i`` at
``τ`` after it, on the parabolic blend (Lloyd & Hayward; the LSPB via-point blend in
space): with ``δ = λ − λ_v`` and the segments' rates ``a_1 = Δp_{i−1}/ℓ_{i−1}``,
``a_2 = Δp_i/ℓ_i``,

``p(δ) = p_v + a_1 δ + (a_2 − a_1)(δ + τ)² / (4τ)``,

and the same formula for the orientation in exponential coordinates at the via pose,
``R(δ) = R_v exp(φ(δ))`` with the segments' rotation rates ``w_1, w_2`` (in ``R_v``'s
frame) in place of ``a_1, a_2``. Position and orientation are C1 in ``s``, the blend
stays on neither segment, and everywhere else the path is exactly on the segments.
Inside a blend ``s`` keeps advancing as on the unblended corner.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from .. import _core
from .._validate import FloatArray, as_poses

__all__ = ["CartesianPath", "rotation_angle", "rotation_exp", "rotation_log"]

#: Poses must be rigid to this tolerance (as the IK accepts them).
RIGID_TOL = 1e-6


# ------------------------------------------------------------------ SO(3) helpers
def _hat(w: FloatArray) -> FloatArray:
    """Skew matrices of rotation vectors, shape (..., 3) → (..., 3, 3)."""
    K = np.zeros((*w.shape[:-1], 3, 3))
    K[..., 0, 1], K[..., 0, 2] = -w[..., 2], w[..., 1]
    K[..., 1, 0], K[..., 1, 2] = w[..., 2], -w[..., 0]
    K[..., 2, 0], K[..., 2, 1] = -w[..., 1], w[..., 0]
    return K


def rotation_exp(w: npt.ArrayLike) -> FloatArray:
    """Rotation matrices of rotation vectors (Rodrigues), shape (..., 3) → (..., 3, 3).

    ``R = I + a K + b K²`` with ``K²  = w wᵀ − |w|² I``, elementwise (no batched
    matrix products); ``a = sin θ/θ``, ``b = (1 − cos θ)/θ²`` by series below 1e-6.
    """
    w = np.asarray(w, dtype=np.float64)
    th2 = np.sum(w * w, axis=-1)
    th = np.sqrt(th2)
    small = th < 1e-6
    t = np.where(small, 1.0, th)
    a = np.where(small, 1.0 - th2 / 6.0, np.sin(t) / t)[..., None, None]
    b = np.where(small, 0.5 - th2 / 24.0, (1.0 - np.cos(t)) / t**2)[..., None, None]
    R = b * (w[..., :, None] * w[..., None, :]) + a * _hat(w)
    diag = (1.0 - b[..., 0, 0] * th2)[..., None]
    R[..., [0, 1, 2], [0, 1, 2]] += diag
    return R


def rotation_log(R: npt.ArrayLike) -> FloatArray:
    """Rotation vectors of rotation matrices, angle in [0, π], shape (..., 3, 3) → (..., 3).

    Accurate near 0 and π (at π the axis comes from the symmetric part).
    """
    R = np.asarray(R, dtype=np.float64)
    v = 0.5 * np.stack(
        [R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], R[..., 1, 0] - R[..., 0, 1]],
        -1,
    )
    s = np.linalg.norm(v, axis=-1)
    c = 0.5 * (np.trace(R, axis1=-2, axis2=-1) - 1.0)
    th = np.arctan2(s, c)
    out = np.where(
        (s > 1e-12)[..., None],
        v * (th / np.where(s > 0, s, 1.0))[..., None],
        v * (1.0 + th**2 / 6)[..., None],
    )
    near_pi = c < -0.99
    if np.any(near_pi):
        # Axis from the symmetric part: (R + Rᵀ)/2 − cos θ·I = (1 − cos θ) n nᵀ; the
        # sign from v = sin θ · n.
        Rp = R[near_pi]
        B = 0.5 * (Rp + np.swapaxes(Rp, -1, -2)) - c[near_pi][:, None, None] * np.eye(3)
        i = np.argmax(np.diagonal(B, axis1=-2, axis2=-1), -1)
        col = np.take_along_axis(B, i[:, None, None], -1)[..., 0]
        n = col / np.linalg.norm(col, axis=-1, keepdims=True)
        vp = v[near_pi]
        sign = np.where(np.einsum("ij,ij->i", n, vp) < 0, -1.0, 1.0)
        out[near_pi] = n * (sign * th[near_pi])[:, None]
    return out


def rotation_angle(Ra: npt.ArrayLike, Rb: npt.ArrayLike) -> FloatArray:
    """Angle (rad, in [0, π]) of ``Raᵀ Rb``; arrays of shape (..., 3, 3).

    From ``‖Ra − Rb‖_F = 2√2 · sin(θ/2)``: elementwise, and accurate for small angles
    (where the trace formula loses half the digits).
    """
    d = np.asarray(Ra, dtype=np.float64) - np.asarray(Rb, dtype=np.float64)
    f = np.sqrt(np.sum(d * d, axis=(-2, -1))) / (2.0 * np.sqrt(2.0))
    return 2.0 * np.arcsin(np.minimum(f, 1.0))


def _rigid(T: FloatArray) -> FloatArray:
    """Checks that every pose is rigid (within 1e-6) and re-orthonormalises it."""
    R = T[:, :3, :3]
    err_orth = np.abs(np.swapaxes(R, -1, -2) @ R - np.eye(3)).max(axis=(-2, -1))
    bottom = np.abs(T[:, 3] - np.array([0.0, 0.0, 0.0, 1.0])).max(axis=-1)
    bad = ~np.isfinite(T).all(axis=(-2, -1)) | (err_orth > RIGID_TOL) | (bottom > RIGID_TOL)
    bad |= np.linalg.det(R) <= 0
    if np.any(bad):
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(
            f"poses: pose {i} is not a rigid transform (rotation orthonormal within "
            f"{RIGID_TOL:g}, bottom row [0, 0, 0, 1]); got\n{T[i]}"
        )
    U, _, Vt = np.linalg.svd(R)
    out = T.copy()
    out[:, :3, :3] = U @ Vt
    out[:, 3] = (0.0, 0.0, 0.0, 1.0)
    return out


# --------------------------------------------------------------------------- path
class CartesianPath:
    """A tool path through two or more poses (see the module docs).

    Parameters
    ----------
    poses : array-like, shape (P, 4, 4)
        World-to-tool rigid transforms, P ≥ 2; neighbouring poses must differ.
    rotation_length : float
        ``L`` (length unit per radian) of the combined length ``|Δp| + L·|Δθ|``; the
        robot's :attr:`~sixr.Robot.scale` is the natural choice (what
        :meth:`sixr.Robot.cartesian_path` uses).
    blend : float or array-like, shape (P − 2,)
        Blend radius at each via pose, in combined length (for a segment without
        rotation: the distance from the via point where the tool leaves the
        segment); 0 (default) goes through the via poses exactly. Capped at half of
        each adjacent segment.

    Attributes
    ----------
    poses : ndarray, shape (P, 4, 4)
        The poses (re-orthonormalised).
    length : float
        Total combined length ``Λ`` (the length unit).
    vertex_s : ndarray, shape (P,)
        Path parameter of each pose (of the corner, for blended via poses).
    """

    __slots__ = (
        "_blend_tau",
        "_dp",
        "_lam",
        "_rates_p",
        "_rates_w",
        "_seg_len",
        "_w",
        "blend",
        "length",
        "poses",
        "rotation_length",
        "vertex_s",
    )

    def __init__(
        self, poses: npt.ArrayLike, *, rotation_length: float, blend: npt.ArrayLike = 0.0
    ) -> None:
        T, _ = as_poses(poses, "poses")
        if T.shape[0] < 2:
            raise ValueError(f"poses: expected at least 2 poses (P, 4, 4), got {T.shape[0]}")
        L = float(rotation_length)
        if not (np.isfinite(L) and L > 0):
            raise ValueError(f"rotation_length: expected a length > 0, got {rotation_length!r}")
        T = _rigid(T)
        p = T[:, :3, 3]
        R = T[:, :3, :3]
        dp = np.diff(p, axis=0)
        w = rotation_log(np.swapaxes(R[:-1], -1, -2) @ R[1:])  # body-frame rotation vectors
        seg = np.linalg.norm(dp, axis=-1) + L * np.linalg.norm(w, axis=-1)
        tiny = 1e-12 * max(1.0, float(np.abs(p).max()), L)
        if np.any(seg <= tiny):
            i = int(np.flatnonzero(seg <= tiny)[0])
            raise ValueError(
                f"poses: poses {i} and {i + 1} are equal; every segment must move the tool"
            )
        P = T.shape[0]
        b = np.asarray(blend, dtype=np.float64)
        if b.ndim == 0:
            b = np.full(P - 2, float(b))
        if b.shape != (P - 2,) or not np.all(np.isfinite(b)) or np.any(b < 0):
            raise ValueError(
                f"blend: expected a radius ≥ 0 or one per via pose (shape ({P - 2},)), "
                f"got {blend!r}"
            )
        lam = np.concatenate([[0.0], np.cumsum(seg)])
        tau = np.minimum(b, np.minimum(seg[:-1], seg[1:]) / 2) if P > 2 else np.zeros(0)
        self.poses = T
        self.rotation_length = L
        self.blend = b
        self.length = float(lam[-1])
        self.vertex_s = lam / lam[-1]
        self._lam = lam
        self._seg_len = seg
        self._dp = np.ascontiguousarray(dp)
        self._w = np.ascontiguousarray(w)
        self._rates_p = dp / seg[:, None]
        self._rates_w = w / seg[:, None]
        self._blend_tau = tau  # per via pose 1 … P−2, in combined length

    def __setattr__(self, name: str, value: object) -> None:
        if hasattr(self, name):
            raise AttributeError("CartesianPath is immutable")
        object.__setattr__(self, name, value)

    def __repr__(self) -> str:
        return (
            f"CartesianPath(poses={self.poses.shape[0]}, length={self.length:.6g}, "
            f"blends={int(np.count_nonzero(self._blend_tau))})"
        )

    @classmethod
    def line(
        cls, start: npt.ArrayLike, goal: npt.ArrayLike, *, rotation_length: float
    ) -> CartesianPath:
        """The straight line (with slerp orientation) from pose ``start`` to ``goal``,
        each of shape (4, 4)."""
        return cls(np.stack([np.asarray(start), np.asarray(goal)]), rotation_length=rotation_length)

    @property
    def segments(self) -> int:
        """Number of segments P − 1."""
        return self.poses.shape[0] - 1

    def blend_windows(self) -> FloatArray:
        """The ``s`` range ``[start, end]`` of each blend, shape (B, 2) (blends with
        radius 0 omitted)."""
        v = np.flatnonzero(self._blend_tau > 0)
        lam_v = self._lam[v + 1]
        tau = self._blend_tau[v]
        return np.stack([lam_v - tau, lam_v + tau], -1) / self.length

    # ------------------------------------------------------------------ sampling
    def sample(self, s: npt.ArrayLike) -> FloatArray:
        """Poses at path parameters ``s``.

        Parameters
        ----------
        s : float or array-like, shape (M,)
            Path parameters in [0, 1] (clamped).

        Returns
        -------
        ndarray, shape (M, 4, 4) or (4, 4)
            World-to-tool poses.
        """
        sa = np.asarray(s, dtype=np.float64)
        single = sa.ndim == 0
        sa = np.atleast_1d(sa)
        if sa.ndim != 1 or not np.all(np.isfinite(sa)):
            raise ValueError(f"s: expected finite path parameters of shape (M,), got {sa.shape}")
        T = _core.cartesian_sample(*self.segment_data(), np.ascontiguousarray(sa))
        return T[0] if single else T

    def segment_data(
        self,
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
        """The arrays the Rust kernels evaluate the path from (``vertex_lam``,
        ``seg_len``, ``poses``, ``dp``, ``w``, ``blend``; see
        ``sixr._core.cartesian_sample``)."""
        return (self._lam, self._seg_len, self.poses, self._dp, self._w, self._blend_tau)

    def grid(self, max_step: float, max_rot_step: float) -> FloatArray:
        """Path parameters whose neighbours are at most ``max_step`` apart in position
        and ``max_rot_step`` in rotation angle.

        Every corner and blend end is a grid point; in between the spacing is uniform
        per piece. Inside a blend the tool's speed per unit of ``s`` is bounded by the
        larger of the two segments' (the blend's rates are convex combinations of
        theirs), so the bounds hold there too.

        Parameters
        ----------
        max_step : float
            Largest position step (length unit), > 0.
        max_rot_step : float
            Largest rotation step (rad), > 0.

        Returns
        -------
        ndarray, shape (M,)
            Increasing, from 0 to 1.
        """
        h, a = float(max_step), float(max_rot_step)
        if not (np.isfinite(h) and h > 0):
            raise ValueError(f"max_step: expected a length > 0, got {max_step!r}")
        if not (np.isfinite(a) and a > 0):
            raise ValueError(f"max_rot_step: expected an angle > 0 (rad), got {max_rot_step!r}")
        pos_rate = np.linalg.norm(self._rates_p, axis=-1)  # per unit λ, per segment
        rot_rate = np.linalg.norm(self._rates_w, axis=-1)
        tau = np.concatenate([[0.0], self._blend_tau, [0.0]])  # per pose
        pieces: list[tuple[float, float, float, float]] = []  # (λ0, λ1, pos rate, rot rate)
        for i in range(self.segments):
            lo, hi = self._lam[i] + tau[i], self._lam[i + 1] - tau[i + 1]
            if hi > lo:
                pieces.append((lo, hi, pos_rate[i], rot_rate[i]))
            if i + 1 < self.segments and tau[i + 1] > 0:
                v = i + 1
                pieces.append(
                    (
                        self._lam[v] - tau[v],
                        self._lam[v] + tau[v],
                        max(pos_rate[i], pos_rate[i + 1]),
                        max(rot_rate[i], rot_rate[i + 1]),
                    )
                )
        parts = []
        for lo, hi, pr, rr in pieces:
            n = max(1, int(np.ceil(max((hi - lo) * pr / h, (hi - lo) * rr / a) * (1 - 1e-12))))
            parts.append(np.linspace(lo, hi, n + 1)[:-1])
        parts.append(np.array([self.length]))
        return np.concatenate(parts) / self.length
