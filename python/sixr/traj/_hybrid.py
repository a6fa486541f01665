"""The paper's improved method (§III.D), made precise: cubic start from rest,
B-spline cruise, cubic stop; and its timing (:class:`HybridTiming`).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy.typing as npt

from .. import _core
from ._inputs import fraction, move_ends, positive_duration
from ._trajectory import Trajectory


class HybridTiming(NamedTuple):
    """Timing of a :func:`hybrid` move, per unit distance (multiply speeds and
    accelerations by the joint's distance ``qf − q0``)."""

    switch_time: float
    """End of the cubic start ``t_s`` (s); the mirror switch is at ``duration − t_s``."""
    ramp_time: float
    """End of the speed ramp ``t_r`` (s): constant speed on ``[t_r, duration − t_r]``."""
    cruise_speed: float
    """Cruise (peak) speed ``V`` (1/s)."""
    peak_acceleration: float
    """Peak acceleration ``2V / t_r`` (1/s²), reached at the switch points."""


def hybrid_timing(duration: float, *, switch: float = 0.5, blend: float = 0.25) -> HybridTiming:
    """The timing of :func:`hybrid` for a move of ``duration`` seconds (per unit
    distance)."""
    T = positive_duration(duration)
    sw = fraction(switch, "switch", 0.0, 1.0, closed_high=False)
    bl = fraction(blend, "blend", 0.0, 0.5, closed_high=True)
    return HybridTiming(*_core.traj_hybrid_timing(T, sw, bl))


def hybrid(
    q0: npt.ArrayLike,
    qf: npt.ArrayLike,
    duration: float,
    *,
    switch: float = 0.5,
    blend: float = 0.25,
) -> Trajectory:
    """The paper's improved method (§III.D), made precise: cubic start from rest,
    B-spline middle once the speed reaches the switch level, cubic stop at the goal.

    Parameters
    ----------
    q0, qf : array-like, shape (n,) or scalar
        Start and goal (rad). All joints share one normalised profile, so they start,
        switch and stop together; a joint with ``q0 == qf`` stays put.
    duration : float
        Duration T (s), > 0.
    switch : float
        The switch level σ: the speed at which the cubic start hands over to the
        B-spline, as a fraction of the cruise (peak) speed, ``0 < switch < 1``. It is
        also where the acceleration peaks.
    blend : float
        Duration of each speed ramp (cubic + B-spline ramp) as a fraction of T,
        ``0 < blend ≤ 1/2`` (1/2: no cruise).

    Returns
    -------
    Trajectory
        Every joint follows ``q0 + Δ·s(t)``; with ``t_r = blend·T``, ``t_s = σ·t_r``,
        ``h = t_r − t_s`` and the cruise speed ``V = 1/(T − 2t_r(1 + σ)/3)``:

        * ``[0, t_s]``: the cubic from rest ``s = σV t³/(3t_s²)`` (zero velocity and
          acceleration at 0; speed σV and acceleration ``2V/t_r`` at ``t_s``);
        * ``[t_s, T − t_s]``: the clamped cubic B-spline with knots
          ``[t_s×4, t_s + h, T − t_s − h, (T − t_s)×4]`` whose velocity control polygon
          is ``[σV, V, V, V, σV]``: the speed finishes its rise along a parabola to V
          with zero acceleration at ``t_r``, is exactly V until ``T − t_r``, then
          mirrors; it matches the cubic's position, speed and acceleration at ``t_s``;
        * ``[T − t_s, T]``: the mirror cubic ``s = 1 − σV(T − t)³/(3t_s²)``.

    Notes
    -----
    Why this shape. The paper contrasts the cubic (slow start, steep middle: peak
    speed ``1.5·Δ/T``) with the B-spline (fast start and end, smooth middle) and
    proposes polynomial → B-spline → polynomial switched at a speed level. The cubic
    start removes the B-spline's acceleration jump from rest; the B-spline keeps the
    constant-speed middle; making the switch a fraction of the cruise speed makes
    every phase scale with T and Δ, so every choice in the documented ranges is
    feasible for every T.

    Guarantees (each tested): q, qd, qdd continuous everywhere (C2), the jerk jumps
    at the switch points (except at σ = 1/2, where the profile is the symmetric
    constant-jerk S-curve); zero velocity and acceleration at both ends; exactly
    constant speed ``V·Δ`` on ``[t_r, T − t_r]``; peak speed
    ``V·Δ = Δ/(T(1 − 2·blend·(1 + σ)/3))``, below the cubic's ``1.5·Δ/T`` exactly when
    ``blend·(1 + σ) < 1/2`` (defaults: ``4/3·Δ/T``). The price is a higher peak
    acceleration, ``2VΔ/t_r`` (``10.7·Δ/T²`` at the defaults, the cubic has
    ``6·Δ/T²``), reached at the switch points. See :func:`hybrid_timing`.

    Raises
    ------
    ValueError
        ``switch`` outside (0, 1), ``blend`` outside (0, 1/2], bad q0/qf/duration.
    """
    a, b = move_ends(q0, qf)
    T = positive_duration(duration)
    sw = fraction(switch, "switch", 0.0, 1.0, closed_high=False)
    bl = fraction(blend, "blend", 0.0, 0.5, closed_high=True)
    return Trajectory(_core.traj_hybrid(a, b, T, sw, bl), "hybrid")
