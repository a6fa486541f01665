"""Helpers for testing code that uses sixr, and sixr itself: random arms of each
solver class, random poses and joint vectors, IK soundness and completeness checks,
and the distance from singular sets.

Everything here needs numpy only (no scipy, no hypothesis, no pytest). The random
generators take a ``numpy.random.Generator`` and draw from it in a documented,
stable order, so that a fixed seed gives the same arm from one release to the next
(sixr's own tests and benchmarks depend on that).

>>> import numpy as np, sixr
>>> from sixr.testing import assert_ik_complete, assert_ik_sound, random_joints
>>> from sixr.testing import singular_distance
>>> robot = sixr.Robot.puma560()
>>> q = random_joints(np.random.default_rng(0), robot, 100)    # (100, 6), in limits
>>> T = robot.fk(q)                                              # (100, 4, 4)
>>> sol = robot.ik(T)
>>> assert_ik_sound(robot, T, sol)                  # every valid slot FKs back to T
>>> assert_ik_complete(sol, q, where=singular_distance(robot, q) > 1e-6)

Conventions: angles in radians, lengths in the robot's unit, ``L = robot.scale`` its
length scale; poses ``(4, 4)`` or ``(N, 4, 4)`` homogeneous transforms; IK results
are :class:`sixr.IKSolutions` (``q`` of shape ``(N, K, 6)``, NaN in empty slots).
Assertion helpers raise ``AssertionError`` naming the first failing pose and slot.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal

import numpy as np
import numpy.typing as npt

from ._validate import FloatArray
from .robot import Robot

if TYPE_CHECKING:
    from .ik import IKSolutions

__all__ = [
    "SPECIAL_ANGLES",
    "SPHERICAL_CASES",
    "angle_diff",
    "assert_ik_complete",
    "assert_ik_sound",
    "calibrated_arm",
    "manocha_canny_case",
    "random_general_arm",
    "random_joints",
    "random_parallel_arm",
    "random_rigid",
    "random_spherical_arm",
    "recall_distance",
    "singular_distance",
]

#: Joint values that put arms on or near singular sets and special branches (rad):
#: :func:`random_joints` mixes them into its draws.
SPECIAL_ANGLES = np.array([0.0, np.pi / 2, -np.pi / 2, np.pi])

#: The four spherical-wrist arm cases of :func:`random_spherical_arm` (the names of
#: ``robot._core.spherical_case`` and :func:`sixr.reference.arm_case`).
SPHERICAL_CASES = ("parallel23", "shoulder-intersecting", "shoulder-parallel", "quartic")


# ------------------------------------------------------------------------ angles
def angle_diff(a: npt.ArrayLike, b: npt.ArrayLike) -> FloatArray:
    """Elementwise distance of angles modulo 2π.

    Parameters
    ----------
    a, b : array-like, broadcastable shapes
        Angles (rad); NaN propagates.

    Returns
    -------
    ndarray, the broadcast shape
        ``|a − b|`` wrapped to ``[0, π]`` (rad).
    """
    diff = np.asarray(a, dtype=np.float64) - np.asarray(b, dtype=np.float64)
    return np.asarray(np.abs(np.angle(np.exp(1j * diff))), dtype=np.float64)


def recall_distance(
    solutions: npt.ArrayLike, q: npt.ArrayLike, valid: npt.ArrayLike | None = None
) -> FloatArray:
    """How far each joint vector is from the nearest of its solutions, modulo 2π.

    Parameters
    ----------
    solutions : array-like, shape (..., K, 6)
        Candidate joint vectors (rad), e.g. ``IKSolutions.q``.
    q : array-like, shape (..., 6)
        The joint vectors to look for (rad), e.g. those that generated the poses.
    valid : array-like of bool, shape (..., K), optional
        Which slots count (e.g. ``IKSolutions.valid``); default: the finite rows.

    Returns
    -------
    ndarray, shape (...)
        ``min`` over valid slots of ``max`` over joints of :func:`angle_diff` (rad);
        ``inf`` where no slot is valid. ``< 1e-7`` means "q is among the solutions".
    """
    s = np.asarray(solutions, dtype=np.float64)
    qq = np.asarray(q, dtype=np.float64)
    ok = np.isfinite(s).all(-1) if valid is None else np.asarray(valid, dtype=bool)
    d = angle_diff(s, qq[..., None, :]).max(-1)
    return np.asarray(np.where(ok, d, np.inf).min(-1), dtype=np.float64)


# ----------------------------------------------------------------- random draws
def random_rigid(rng: np.random.Generator, scale: float = 1.0) -> FloatArray:
    """A random rigid transform.

    Parameters
    ----------
    rng : numpy.random.Generator
        Draws, in order: a 3×3 standard normal block, then the translation.
    scale : float
        Translation range: each component uniform in ``[−scale, scale]``.

    Returns
    -------
    ndarray, shape (4, 4)
        ``[[R, p], [0, 1]]`` with R the Q factor of the block's QR decomposition
        (signs fixed so that it is Haar-distributed, then made proper).
    """
    Q, R = np.linalg.qr(rng.normal(size=(3, 3)))
    Q = Q * np.sign(np.diag(R))
    if np.linalg.det(Q) < 0:
        Q[:, 0] = -Q[:, 0]
    T = np.eye(4)
    T[:3, :3] = Q
    T[:3, 3] = rng.uniform(-scale, scale, 3)
    return T


def random_general_arm(
    rng: np.random.Generator,
    scale: float = 1.0,
    *,
    convention: Literal["modified", "standard"] = "modified",
    offsets: bool = False,
    base_tool: bool = False,
) -> Robot:
    """A random general 6R arm: every twist and length nonzero (``solver == "general"``
    almost surely).

    Parameters
    ----------
    rng : numpy.random.Generator
        Draws, in order: the signs of α, a, d (shape (3, 6)), |α| uniform in
        ``[0.2, π − 0.2]``, |a| and |d| uniform in ``[0.05, 1]·scale``; then, if
        asked, the offsets (signs, then magnitudes uniform in ``[0.1, 1]`` rad) and
        the base (``random_rigid(rng, scale)``) and tool (``random_rigid(rng,
        0.3·scale)``).
    scale : float
        Length unit of a and d (and of the base and tool translations).
    convention : {"modified", "standard"}
        DH convention the table is read in.
    offsets : bool
        Nonzero joint offsets; otherwise zero.
    base_tool : bool
        Random base and tool transforms; otherwise the identity.

    Returns
    -------
    Robot
    """
    sign = rng.choice([-1.0, 1.0], (3, 6))
    alpha = sign[0] * rng.uniform(0.2, np.pi - 0.2, 6)
    a = sign[1] * rng.uniform(0.05, 1.0, 6) * scale
    d = sign[2] * rng.uniform(0.05, 1.0, 6) * scale
    offset = rng.choice([-1.0, 1.0], 6) * rng.uniform(0.1, 1.0, 6) if offsets else None
    base = random_rigid(rng, scale) if base_tool else None
    tool = random_rigid(rng, 0.3 * scale) if base_tool else None
    return Robot.from_dh(alpha, a, d, offset, convention=convention, base=base, tool=tool)


def calibrated_arm(nominal: Robot, deviation: float, rng: np.random.Generator) -> Robot:
    """``nominal`` with a random DH error of size ``deviation``: a calibrated arm.

    Parameters
    ----------
    nominal : Robot
        The nominal arm (e.g. ``Robot.puma560()``); its convention, limits, base and
        tool are kept.
    deviation : float
        Size of the error: every twist and joint offset moves by ``U(±deviation)``
        rad, every length a, d by ``U(±deviation)·L`` (``L = nominal.scale``).
    rng : numpy.random.Generator
        Draws, in order: the α, a, d and offset errors (four arrays of shape (6,)).

    Returns
    -------
    Robot
        Nearly special for a special nominal arm (``solver == "general"`` for any
        ``deviation`` above round-off).
    """
    spec = nominal.spec()
    scale = nominal.scale
    du = rng.uniform(-deviation, deviation, (4, 6))
    spec["alpha"] = np.asarray(spec["alpha"], dtype=float) + du[0]
    spec["a"] = np.asarray(spec["a"], dtype=float) + du[1] * scale
    spec["d"] = np.asarray(spec["d"], dtype=float) + du[2] * scale
    spec["offset"] = np.asarray(spec["offset"], dtype=float) + du[3]
    return Robot.from_dh(**spec)


def random_spherical_arm(
    rng: np.random.Generator,
    case: int | str,
    convention: Literal["modified", "standard"] = "modified",
    scale: float = 500.0,
) -> Robot:
    """A random arm with a spherical wrist (``solver == "spherical"``) of one case.

    Parameters
    ----------
    rng : numpy.random.Generator
        Draws, in order: α uniform in ``[−3, 3]``, a and d uniform in ``[−1, 1]``
        (times ``scale``), offsets uniform in ``[−1, 1]``, the base
        (``random_rigid(rng, 0.6·scale)``) and the tool (``random_rigid(rng,
        0.2·scale)``); the entries the case fixes are then overwritten.
    case : int or str
        Index or name in :data:`SPHERICAL_CASES`, the arm's geometry before the wrist:
        0 ``"parallel23"`` (axes 2 and 3 parallel), 1 ``"shoulder-intersecting"``
        (axes 1 and 2 intersect), 2 ``"shoulder-parallel"`` (axes 1 and 2 parallel),
        3 ``"quartic"`` (none of these: the general quartic in θ3).
    convention : {"modified", "standard"}
        DH convention of the table (the case fixes the same geometry in either).
    scale : float
        Length unit of a and d.

    Returns
    -------
    Robot
        Axes 4, 5, 6 meet in one point (the wrist centre).
    """
    k = SPHERICAL_CASES.index(case) if isinstance(case, str) else int(case)
    if not 0 <= k < len(SPHERICAL_CASES):
        raise ValueError(f"case: expected 0..3 or one of {SPHERICAL_CASES}, got {case!r}")
    alpha = rng.uniform(-3, 3, 6)
    a = rng.uniform(-1, 1, 6)
    d = rng.uniform(-1, 1, 6)
    if convention == "modified":
        a[4] = a[5] = 0.0
        d[4] = 0.0
        if k == 0:
            alpha[2] = 0.0
        elif k == 1:
            a[1] = 0.0
        elif k == 2:
            alpha[1] = 0.0
    else:
        # Standard table: modified α_i, a_i are standard α_{i-1}, a_{i-1}.
        a[3] = a[4] = 0.0
        d[4] = 0.0
        if k == 0:
            alpha[1] = 0.0
        elif k == 1:
            a[0] = 0.0
        elif k == 2:
            alpha[0] = 0.0
    return Robot.from_dh(
        alpha,
        a * scale,
        d * scale,
        rng.uniform(-1, 1, 6),
        convention=convention,
        base=random_rigid(rng, 0.6 * scale),
        tool=random_rigid(rng, 0.2 * scale),
    )


def random_parallel_arm(
    rng: np.random.Generator,
    convention: Literal["modified", "standard"] = "modified",
    a5_zero: bool = False,
) -> Robot:
    """A random arm with axes 2, 3, 4 parallel, UR type (``solver == "parallel"``).

    Parameters
    ----------
    rng : numpy.random.Generator
        Draws, in order: the twists (α2, α3 ∈ {0, π} in the modified indices, the
        others uniform in ``[−π, π]`` redrawn until ``|sin α| > 0.05``), a and d
        uniform in ``[−1, 1]`` (|a2|, |a3| raised to ≥ 0.1), the base
        (``random_rigid(rng)``), the tool (``random_rigid(rng, 0.3)``), for the
        standard convention the last twist and length, then the offsets (uniform in
        ``[−1, 1]``).
    convention : {"modified", "standard"}
        DH convention of the table.
    a5_zero : bool
        Make the last link length of the modified table zero (as on UR arms).

    Returns
    -------
    Robot
        Named ``random-{mod|std}-a5{0|x}``.
    """
    standard = convention == "standard"

    def twist() -> float:
        while True:  # |sin t| > 0.05 has probability 0.97: ends after a few draws
            t = float(rng.uniform(-np.pi, np.pi))
            if abs(np.sin(t)) > 0.05:
                return t

    al = np.array(
        [twist(), twist(), rng.choice([0.0, np.pi]), rng.choice([0.0, np.pi]), twist(), twist()]
    )
    a = rng.uniform(-1, 1, 6)
    d = rng.uniform(-1, 1, 6)
    a[2:4] = np.where(np.abs(a[2:4]) < 0.1, 0.1 * np.sign(a[2:4] + 1e-300), a[2:4])
    if a5_zero:
        a[5] = 0.0
    base = random_rigid(rng)
    tool = random_rigid(rng, 0.3)
    if standard:  # standard (α_i, a_i) = internal (α_{i+1}, a_{i+1}), i < 5
        al = np.concatenate([al[1:], [rng.uniform(-np.pi, np.pi)]])
        a = np.concatenate([a[1:], [rng.uniform(-1, 1)]])
    return Robot.from_dh(
        al,
        a,
        d,
        rng.uniform(-1, 1, 6),
        convention="standard" if standard else "modified",
        base=base,
        tool=tool,
        name=f"random-{'std' if standard else 'mod'}-a5{'0' if a5_zero else 'x'}",
    )


def random_joints(
    rng: np.random.Generator, robot: Robot, n: int, special: float = 0.1
) -> FloatArray:
    """Random joint vectors inside the robot's limits, some entries at special angles.

    Parameters
    ----------
    rng : numpy.random.Generator
        Draws, in order: the uniform values, the mask of special entries, the special
        values.
    robot : Robot
        Its limits, clipped to ``[−π, π]``, bound the uniform draws.
    n : int
        Number of joint vectors.
    special : float
        Fraction of the entries replaced by one of :data:`SPECIAL_ANGLES` (where that
        value is inside the joint's limits): these land on singular sets and branch
        boundaries that uniform draws never hit.

    Returns
    -------
    ndarray, shape (n, 6)
        Joint angles (rad).
    """
    lo = np.maximum(robot.lower, -np.pi)
    hi = np.minimum(robot.upper, np.pi)
    q = rng.uniform(lo, hi, (n, 6))
    mask = rng.random((n, 6)) < special
    s = rng.choice(SPECIAL_ANGLES, (n, 6))
    ok = (s >= robot.lower) & (s <= robot.upper)
    q[mask & ok] = s[mask & ok]
    return q


def manocha_canny_case() -> tuple[Robot, FloatArray]:
    """The Manocha–Canny arm and a pose with 16 real IK solutions.

    Returns
    -------
    robot : Robot
        Standard DH, metres: α = (90°, 1°, 90°, 1°, 90°, 1°), a = (0.3, 1, 0, 1.5, 0,
        0), d = (0, 0, 0.2, 0, 0, 0) (Manocha and Canny, "Efficient inverse kinematics
        for general 6R manipulators", IEEE T-RA 1994).
    T : ndarray, shape (4, 4)
        The FK of their published solution
        (−96.282174°, −6.271594°, 179.968920°, 38.482593°, 52.552947°, −39.403227°).
    """
    robot = Robot.from_dh(
        np.radians([90.0, 1.0, 90.0, 1.0, 90.0, 1.0]),
        [0.3, 1.0, 0.0, 1.5, 0.0, 0.0],
        [0.0, 0.0, 0.2, 0.0, 0.0, 0.0],
        convention="standard",
    )
    q = np.radians([-96.282174, -6.271594, 179.968920, 38.482593, 52.552947, -39.403227])
    return robot, robot.fk(q)


# -------------------------------------------------------------- singular sets
def singular_distance(robot: Robot, q: npt.ArrayLike) -> FloatArray:
    """How far joint vectors are from the arm's singular sets: the inverse condition
    number of its Jacobian with the position rows divided by L.

    Parameters
    ----------
    robot : Robot
    q : array-like, shape (N, 6) or (6,)
        Joint angles (rad).

    Returns
    -------
    ndarray, shape (N,) or ()
        ``σ_min / σ_max`` of ``J̃ = [J_v / L; J_ω]`` (the geometric Jacobian computed
        by the numpy reference, :func:`sixr.reference.jacobian`), in ``[0, 1]``.
        It is 0 exactly where the Jacobian loses rank, the arm's singular sets (for
        a spherical-wrist arm: axes 4 and 6 aligned, the wrist; the arm stretched
        or folded, the elbow; the wrist centre on axis 1 when the shoulder has no
        offset, the shoulder), and, by Eckart–Young, it is the distance from
        ``J̃/σ_max`` to the nearest rank-deficient matrix.

    Notes
    -----
    This is how sixr's tests tell a regular joint vector from one on or near a
    singular set, where IK solutions merge or form a continuum and the generating
    vector need not come back exactly: they call ``singular_distance(robot, q) >
    1e-6`` regular. On the built-in arms 99.7–99.99 % of uniform draws in
    ``[−π, π]⁶`` are regular, 88–98 % of :func:`random_joints` draws (whose special
    angles aim at the singular sets).

    It is not a distance in joint space, and its order in that distance depends on
    the set: on the Puma 560, ``θ5 = ε`` (wrist) gives about ``0.17·ε``; on the seed
    robot, ``θ3 = ε`` (elbow stretched) gives about ``0.1·ε²``.
    """
    from .reference import jacobian

    J = jacobian(robot, q).copy()
    J[..., :3, :] /= robot.scale
    s = np.linalg.svd(J, compute_uv=False)
    return np.asarray(s[..., -1] / s[..., 0], dtype=np.float64)


# ------------------------------------------------------------ IK result checks
def _check(ok: bool | np.bool_, message: str) -> None:
    """Raise AssertionError(message) unless ok (explicit: survives ``python -O``)."""
    if not ok:
        raise AssertionError(message)


def _first(mask: npt.NDArray[np.bool_]) -> tuple[int, int]:
    """(pose, slot) of the first True entry of an (N, K) mask."""
    i, k = np.argwhere(mask)[0]
    return int(i), int(k)


def _batched(
    T: npt.ArrayLike, sol: IKSolutions
) -> tuple[FloatArray, FloatArray, npt.NDArray[np.bool_], FloatArray, npt.NDArray[np.bool_]]:
    """Poses (N, 4, 4), then q (N, K, 6), valid, residual and approximate (N, K) of a
    single-pose or batch result, after checking their shapes and the count."""
    Ts = np.asarray(T, dtype=np.float64)
    single = Ts.shape == (4, 4)
    if not single and (Ts.ndim != 3 or Ts.shape[1:] != (4, 4)):
        raise ValueError(f"T: expected shape (4, 4) or (N, 4, 4), got {Ts.shape}")
    batch: tuple[int, ...] = () if single else (Ts.shape[0],)
    q = np.asarray(sol.q)
    _check(
        q.ndim == len(batch) + 2 and q.shape[: len(batch)] == batch and q.shape[-1] == 6,
        f"sol.q: expected shape {(*batch, 'K', 6)} for T of shape {Ts.shape}, got {q.shape}",
    )
    shape = q.shape[:-1]
    arrays = []
    for name in ("valid", "residual", "approximate"):
        a = np.asarray(getattr(sol, name))
        _check(a.shape == shape, f"sol.{name}: expected shape {shape}, got {a.shape}")
        arrays.append(a.reshape(-1, shape[-1]))
    valid, res, approx = arrays[0].astype(bool), arrays[1].astype(np.float64), arrays[2]
    count = np.asarray(sol.count)
    _check(count.shape == batch, f"sol.count: expected shape {batch}, got {count.shape}")
    count = count.reshape(-1)
    bad = np.flatnonzero(count != valid.sum(-1))
    _check(
        bad.size == 0,
        f"pose {bad[:1].tolist()}: count {count[bad[:1]].tolist()} but "
        f"{valid[bad[:1]].sum(-1).tolist()} valid slots",
    )
    return Ts.reshape(-1, 4, 4), q.reshape(-1, *shape[-1:], 6), valid, res, approx.astype(bool)


def assert_ik_sound(
    robot: Robot,
    T: npt.ArrayLike,
    sol: IKSolutions,
    *,
    tol: float = 1e-10,
    residual_atol: float | None = 1e-12,
    approximate: bool = False,
) -> None:
    """Assert that an IK result keeps its contract: every valid slot is a solution.

    Parameters
    ----------
    robot : Robot
        The arm that was solved.
    T : array-like, shape (N, 4, 4) or (4, 4)
        The poses that were solved.
    sol : IKSolutions
        The result of ``robot.ik(T, ...)`` (any solver).
    tol : float
        Residual bound relative to ``L = robot.scale`` (1e-10 is sixr's contract).
    residual_atol : float or None
        How closely (relative to L) the reported ``sol.residual`` must match the
        re-measured one; None skips that comparison.
    approximate : bool
        Whether approximations were asked for (``approximate=True``): their slots
        are exempt from the bound (their residual is the deviation). Otherwise an
        approximate slot is a failure.

    Raises
    ------
    AssertionError
        On the first violation of, in order: the shapes (``q (N, K, 6)``, ``valid``,
        ``residual``, ``approximate`` ``(N, K)``, ``count (N,)``); ``count ==
        valid.sum(-1)``; empty slots all NaN (q and residual); valid slots finite and
        wrapped to ``(−π, π]``; no approximate slot unless ``approximate``; for each
        valid slot, the pose error ``max(|Δp|, L·|log(R* Rᵀ)|)`` re-measured with the
        numpy reference FK and the reported residual both ``≤ tol·L`` (approximate
        slots exempt), and the two within ``residual_atol·L`` of each other.
    """
    from .reference import residual as reference_residual

    Ts, q, valid, res, approx = _batched(T, sol)
    L = robot.scale
    bad = ~valid & ~(np.isnan(q).all(-1) & np.isnan(res))
    if bad.any():
        i, k = _first(bad)
        _check(False, f"pose {i} slot {k}: empty slot not NaN: q {q[i, k]}, residual {res[i, k]}")
    wrapped = np.isfinite(q).all(-1) & (q > -np.pi).all(-1) & (q <= np.pi).all(-1)
    bad = valid & ~wrapped
    if bad.any():
        i, k = _first(bad)
        _check(False, f"pose {i} slot {k}: valid q not finite in (−π, π]: {q[i, k]}")
    if not approximate and (approx & valid).any():
        i, k = _first(approx & valid)
        _check(False, f"pose {i} slot {k}: approximate slot, but none were asked for")
    idx = np.nonzero(valid)
    measured = np.full(valid.shape, np.nan)
    measured[idx] = reference_residual(robot, Ts[idx[0]], q[idx])
    exact = valid & ~approx
    for name, r in (("re-measured", measured), ("reported", res)):
        bad = exact & ~(r <= tol * L)
        if bad.any():
            i, k = _first(bad)
            _check(
                False,
                f"pose {i} slot {k}: {name} residual {r[i, k]:.3e} > {tol:g}·L "
                f"(L = {L:g}) for q {q[i, k]}",
            )
    if residual_atol is not None:
        bad = valid & ~(np.abs(measured - res) <= residual_atol * L)
        if bad.any():
            i, k = _first(bad)
            _check(
                False,
                f"pose {i} slot {k}: reported residual {res[i, k]:.3e} but re-measured "
                f"{measured[i, k]:.3e} (allowed difference {residual_atol:g}·L)",
            )


def assert_ik_complete(
    sol: IKSolutions,
    q: npt.ArrayLike,
    *,
    tol: float = 1e-7,
    where: npt.ArrayLike | None = None,
) -> None:
    """Assert that the joint vectors that generated the poses are among the valid
    solutions, modulo 2π.

    Parameters
    ----------
    sol : IKSolutions
        The result of ``robot.ik(robot.fk(q))``.
    q : array-like, shape (N, 6) or (6,)
        The generating joint vectors (rad).
    tol : float
        Largest :func:`recall_distance` (rad) that counts as found (strictly less).
    where : array-like of bool, shape (N,) or (), optional
        Which poses must be complete, e.g. ``singular_distance(robot, q) > 1e-6``
        (near singular sets the generating vector may be a member of a continuum of
        which the solver returns another); default all.

    Raises
    ------
    AssertionError
        Naming how many poses lost their generating vector and the first few.
    """
    qq = np.asarray(q, dtype=np.float64)
    dist = np.atleast_1d(recall_distance(sol.q, qq, sol.valid))
    mask = np.ones(dist.shape, bool) if where is None else np.atleast_1d(np.asarray(where, bool))
    if mask.shape != dist.shape:
        raise ValueError(
            f"where: expected one value per pose, shape {dist.shape}, got {mask.shape}"
        )
    bad = np.flatnonzero(mask & ~(dist < tol))
    _check(
        bad.size == 0,
        f"{bad.size} of {int(mask.sum())} poses lost their generating joint vector "
        f"(nearest valid solution {dist[bad[:1]].tolist()} rad away, tolerance {tol:g}); "
        f"poses {bad[:3].tolist()}, q {qq.reshape(-1, 6)[bad[:3]].tolist()}",
    )
