"""Point-to-point moves from ``q0`` to ``qf`` in a given duration: the cubic (the
paper's eqs. (31)–(33)), the quintic and the LSPB (linear segment with parabolic
blends). Each returns a :class:`~sixr.traj.Trajectory` built by the core.
"""

from __future__ import annotations

import numpy.typing as npt

from .. import _core
from ._inputs import fraction, move_ends, optional_vector, positive_duration
from ._trajectory import Trajectory


def cubic(
    q0: npt.ArrayLike,
    qf: npt.ArrayLike,
    duration: float,
    *,
    v0: npt.ArrayLike | None = None,
    vf: npt.ArrayLike | None = None,
) -> Trajectory:
    """Cubic polynomial from ``q0`` to ``qf`` (the paper's eqs. (31)–(33)).

    Parameters
    ----------
    q0, qf : array-like, shape (n,) or scalar
        Start and goal joint values (rad).
    duration : float
        Duration T (s), > 0.
    v0, vf : array-like, shape (n,) or scalar, optional
        End velocities (rad/s), default zero.

    Returns
    -------
    Trajectory
        ``q(t) = q0 + v0 t + a2 t² + a3 t³`` with
        ``a2 = (3Δ − (2v0 + vf)T)/T²`` and ``a3 = (−2Δ + (v0 + vf)T)/T³``, ``Δ = qf − q0``.

    Notes
    -----
    With zero end velocities ``a2 = 3Δ/T²`` and ``a3 = −2Δ/T³`` (the paper prints
    ``+2/t_f³``, a misprint: that cubic would end at ``q0 + 2Δ``). The speed peaks at
    ``T/2`` with ``1.5·Δ/T``; the acceleration is ``±6Δ/T²`` at the ends, so it jumps
    there from rest. The paper's example, 10° → 70° in 3 s: ``a2 = 20 °/s²``,
    ``a3 = −40/9 °/s³``, ``q(1.5 s) = 40°``, peak speed 30 °/s.
    """
    a, b = move_ends(q0, qf)
    n = a.shape[0]
    T = positive_duration(duration)
    return Trajectory(
        _core.traj_cubic(a, b, T, optional_vector(v0, "v0", n), optional_vector(vf, "vf", n)),
        "cubic",
    )


def quintic(
    q0: npt.ArrayLike,
    qf: npt.ArrayLike,
    duration: float,
    *,
    v0: npt.ArrayLike | None = None,
    vf: npt.ArrayLike | None = None,
    a0: npt.ArrayLike | None = None,
    af: npt.ArrayLike | None = None,
) -> Trajectory:
    """Quintic polynomial with end velocities and accelerations.

    Parameters
    ----------
    q0, qf : array-like, shape (n,) or scalar
        Start and goal (rad).
    duration : float
        Duration T (s), > 0.
    v0, vf : array-like, shape (n,) or scalar, optional
        End velocities (rad/s), default zero.
    a0, af : array-like, shape (n,) or scalar, optional
        End accelerations (rad/s²), default zero.

    Returns
    -------
    Trajectory
        The unique quintic meeting the six end conditions. Rest to rest it is
        ``q0 + Δ(10x³ − 15x⁴ + 6x⁵)``, ``x = t/T``: peak speed ``15/8·Δ/T``, peak
        acceleration ``10/√3·Δ/T²``, C2 with the rest states at both ends.
    """
    a, b = move_ends(q0, qf)
    n = a.shape[0]
    T = positive_duration(duration)
    vs = [
        optional_vector(x, name, n) for x, name in ((v0, "v0"), (vf, "vf"), (a0, "a0"), (af, "af"))
    ]
    return Trajectory(_core.traj_quintic(a, b, T, *vs), "quintic")


def lspb(
    q0: npt.ArrayLike, qf: npt.ArrayLike, duration: float, *, blend: float = 1 / 3
) -> Trajectory:
    """Linear segment with parabolic blends (trapezoidal speed), point to point.

    Parameters
    ----------
    q0, qf : array-like, shape (n,) or scalar
        Start and goal (rad). Joints with ``q0 == qf`` stay put (no NaN).
    duration : float
        Duration T (s), > 0.
    blend : float
        Duration of each blend as a fraction of T, ``0 < blend ≤ 1/2``; shared by all
        joints. The default 1/3 gives the cruise speed ``1.5·Δ/T`` (the cubic's peak).

    Returns
    -------
    Trajectory
        Cruise speed ``Δ/(T(1 − blend))``, blend acceleration
        ``Δ/(T² blend (1 − blend))``; ``blend = 1/2`` is the triangular profile. C1: the
        acceleration jumps at the blend ends.
    """
    a, b = move_ends(q0, qf)
    T = positive_duration(duration)
    bl = fraction(blend, "blend", 0.0, 0.5, closed_high=True)
    return Trajectory(_core.traj_lspb(a, b, T, bl), "lspb")
