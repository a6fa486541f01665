"""Moves through via points at given times: cubic segments with given, heuristic or
spline (C2) via velocities (the paper's §III.B), and linear segments with parabolic
blends (Craig's scheme).
"""

from __future__ import annotations

from typing import Literal

import numpy as np
import numpy.typing as npt

from .. import _core
from ._inputs import as_float64, fraction, optional_vector, point_list, time_list
from ._trajectory import Trajectory


def via_cubic(
    points: npt.ArrayLike,
    times: npt.ArrayLike,
    velocities: Literal["heuristic", "continuous"] | npt.ArrayLike = "heuristic",
    *,
    v0: npt.ArrayLike | None = None,
    vf: npt.ArrayLike | None = None,
    bc: Literal["clamped", "natural"] = "clamped",
) -> Trajectory:
    """Cubic segments through via points (paper §III.B).

    Parameters
    ----------
    points : array-like, shape (K, n) or (K,)
        The path points (start, vias, goal), rad; K ≥ 2. 1-D means one joint.
    times : array-like, shape (K,)
        When each point is reached (s): from 0, strictly increasing.
    velocities : {"heuristic", "continuous"} or array-like, shape (K, n)
        How the via velocities are chosen, the paper's three ways:

        * an array: given by the user at every point (rad/s), ends included;
        * ``"heuristic"``: ``(d_{i−1} + d_i)/2`` of the adjacent slopes
          ``d_i = (p_{i+1} − p_i)/(t_{i+1} − t_i)``, and 0 where the slope changes sign
          (or either slope is 0), so the path does not overshoot a via point that is a
          local extremum;
        * ``"continuous"``: the velocities that make the acceleration continuous, i.e.
          the cubic spline (C2) with the end condition ``bc``.
    v0, vf : array-like, shape (n,) or scalar, optional
        End velocities (rad/s) for ``"heuristic"`` and ``bc="clamped"``, default 0.
    bc : {"clamped", "natural"}
        Spline end condition: given end velocities, or zero end accelerations.

    Returns
    -------
    Trajectory
        C1 (given / heuristic velocities, the acceleration jumps at via points) or C2
        (``"continuous"``), through every point at its time.
    """
    p = point_list(points)
    k, n = p.shape
    t = time_list(times, "times", k)
    v0a, vfa = optional_vector(v0, "v0", n), optional_vector(vf, "vf", n)
    if bc not in ("clamped", "natural"):
        raise ValueError(f"bc: expected 'clamped' or 'natural', got {bc!r}")
    if isinstance(velocities, str):
        if velocities not in ("heuristic", "continuous"):
            raise ValueError(
                f"velocities: expected 'heuristic', 'continuous' or an array of shape ({k}, {n}), "
                f"got {velocities!r}"
            )
        core = _core.traj_via_cubic(p, t, velocities, None, bc, v0a, vfa)
        return Trajectory(core, f"via_cubic[{velocities}]")
    v = as_float64(velocities, "velocities")
    if n == 1 and v.ndim == 1:
        v = v.reshape(-1, 1)
    if v.shape != (k, n):
        raise ValueError(f"velocities: expected shape ({k}, {n}) like points, got {v.shape}")
    if not np.all(np.isfinite(v)):
        raise ValueError("velocities: contains NaN or inf")
    core = _core.traj_via_cubic(p, t, "given", np.ascontiguousarray(v), bc, v0a, vfa)
    return Trajectory(core, "via_cubic[given]")


def via_lspb(points: npt.ArrayLike, times: npt.ArrayLike, *, blend: float = 1 / 3) -> Trajectory:
    """Linear segments with parabolic blends through via points (Craig's scheme).

    Parameters
    ----------
    points : array-like, shape (K, n) or (K,)
        Start, vias and goal (rad), K ≥ 2.
    times : array-like, shape (K,)
        Point times (s), from 0, strictly increasing.
    blend : float
        Each point's blend duration as a fraction of the shorter adjacent interval,
        ``0 < blend ≤ 1/2`` (blends then never overlap).

    Returns
    -------
    Trajectory
        Starts at rest at the first point and stops at rest at the last, exactly.
        The linear pieces lie on the lines through consecutive points at their times
        (the first and last through the point at the middle of the end blend), and
        each via point's corner is rounded by a parabola that passes it at the
        distance ``|a| τ²/8`` (blends cut corners; use :func:`via_cubic` or
        :func:`bspline` to pass through the points).
    """
    p = point_list(points)
    t = time_list(times, "times", p.shape[0])
    bl = fraction(blend, "blend", 0.0, 0.5, closed_high=True)
    return Trajectory(_core.traj_via_lspb(p, t, bl), "via_lspb")
