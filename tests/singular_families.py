"""Singular sets of 6R arms, the test arms, and joint vectors at and near those sets.

The arms and families of issue 16's checks (``singular_cases``); shared by
``tests/test_singular_sets.py`` and ``benches/singular_survey.py`` through it.
Expected values never come from the solver under test: the singular sets come from
the derivations below, each confirmed by the reference Jacobian (``confirm``).

Singular sets (internal modified-DH angles θ = q + offset; ``det J̃`` is the Jacobian
determinant with position rows divided by L)
------------------------------------------------------------------------------------
* **Spherical wrist** (axes 4, 5, 6 meet at W): ``det J = det_arm · sin α4 sin α5
  sin θ5``, so θ5 ∈ {0, π} is singular for every such arm. At θ5 = 0 axis 6 is
  ``RotX(α4 + α5)·z4`` and at θ5 = π it is ``RotX(α4 − α5)·z4``: when that angle is
  0 mod π, axes 4 and 6 are collinear and the pose fixes only θ4 ± θ6, a
  **continuum** (determined joints θ1, θ2, θ3, θ5). Otherwise the two wrist flips
  merge: a **fold** (a double root), every joint determined.
* **Spherical arm part**, ``det_arm = det[z_i × (W − o_i)]_{i=1..3} = 0``:
  - elbow: the θ3 equation has a double root. Axes 2, 3 parallel (Puma, ABB): the
    planar 2R chain (a2, u'_xy) stretched or folded, ``θ3 = −atan2(u'_y, u'_x)`` and
    that + π. Axes 1, 2 meeting (a1 = 0, the seed robot): the wrist centre's distance
    from the shoulder point is extremal, ``θ3 = atan2(B, A)`` (+ π) with
    ``A = a2 u'_x + d2 sin α2 u'_y``, ``B = d2 sin α2 u'_x − a2 u'_y``; on the seed
    (a2 = a3 = d3 = 0, α2 = −α3 = 90°) that is θ3 ∈ {0, π}, where W lies on axis 2 and
    axes 2 and 4 are collinear: a continuum (θ2 ∓ θ4 free; determined θ1, θ3, θ5,
    θ6). Axes 1, 2 parallel: the height equation ``sin α2 (u'_y c3 + u'_x s3) = C``,
    ``θ3 = atan2(u'_x, u'_y)`` (+ π). General Pieper arms: a root of the quartic's
    discriminant, found by the scan below.
  - shoulder: W on the cylinder (or line) where θ1's equation has a double root —
    no closed value in one joint, found by scanning ``det J̃`` along θ2. With a1 = 0
    the wrist centre can lie on axis 1 itself (θ1 free, a continuum; determined θ2,
    θ3): found by solving ``W_x = W_y = 0`` (frame 1) for (θ2, θ3).
* **Three parallel axes 2, 3, 4** (UR type): ``det J̃ = c23 · det_planar · (a0·[n z5 z6]
  + a5·[n z1 z5])`` (``parallel.rs``):
  - wrist ``[n z5 z6] = 0``: θ5 ∈ {0, π}. When axis 6 becomes parallel to axes 2–4
    (sin(α4 ± α5) = 0, every UR) the four parallel axes leave a continuum
    (determined θ1, θ5); otherwise a fold.
  - elbow ``det_planar = 0``: θ3 ∈ {0, π} (links a2, a3 stretched or folded): a fold.
  - shoulder ``a0 = 0`` (the wrist point in the plane of axis 1 and n): a fold, found
    by scanning ``det J̃`` along θ2.
* **General 6R**: ``det J̃`` does not depend on θ1 and θ6; its zero set is found by
  scanning θ3 and θ5 (sign changes, then Brent's method on the reference
  determinant). Generically folds.

Every family is also tested at the values {0, ±π/2, π} (and 1e-12 … 1e-3 from them)
of the joints that carry the wrist and elbow sets (θ3, θ5), whether or not those
values are singular for the arm: where they are not, the checks still apply.

"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterable
from typing import Any

import numpy as np
import numpy.typing as npt
from scipy.optimize import brentq, least_squares

import sixr
from sixr.reference.fk import fk as ref_fk
from sixr.reference.fk import frames as ref_frames
from sixr.reference.fk import jacobian as ref_jacobian
from sixr.reference.ik import modified_chain, scaled_det
from sixr.testing import random_rigid

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]

ACCEPT = 1e-10
SINGULAR_DET = 1e-7
#: Distances from the singular value (radians; 0 = exactly on it).
DELTAS = (0.0, 1e-12, 1e-10, 1e-8, 1e-6, 1e-3)
#: The band between the near-continuum route and the ordinary one of the wrist
#: (θ5 1e-5 … 1e-4 from its singular set; issue 16), sampled for the wrist families
#: with a generator of their own so that the other draws keep their points.
WRIST_BAND = (1e-5, 3e-5, 1e-4)
#: The special joint values of the issue.
SPECIAL = (0.0, np.pi / 2, -np.pi / 2, np.pi)
ALL = (0, 1, 2, 3, 4, 5)


def wrap(x: npt.ArrayLike) -> FloatArray:
    """Angles wrapped to (−π, π]."""
    return np.asarray(-(np.remainder(-np.asarray(x) + np.pi, 2 * np.pi) - np.pi), dtype=float)


# ----------------------------------------------------------------------------- arms
@dataclasses.dataclass(frozen=True)
class Arm:
    """A robot and its class: ``spherical:<case>``, ``parallel`` or ``general``."""

    name: str
    robot: sixr.Robot
    klass: str


def _signed(rng: np.random.Generator, lo: float, hi: float, n: int = 6) -> FloatArray:
    return rng.uniform(lo, hi, n) * rng.choice([-1.0, 1.0], n)


def random_spherical(rng: np.random.Generator, case: str, continuum_wrist: bool) -> sixr.Robot:
    """A random modified-DH arm with a spherical wrist whose arm part is ``case``
    (``parallel23``, ``shoulder-intersecting``, ``shoulder-parallel``, ``quartic``).
    ``continuum_wrist``: α5 = −α4, so θ5 = 0 is a continuum (θ5 = π a fold)."""
    alpha = _signed(rng, 0.3, 2.8)
    a = _signed(rng, 0.1, 1.0)
    d = _signed(rng, 0.1, 1.0)
    a[4] = a[5] = d[4] = 0.0
    if continuum_wrist:
        alpha[5] = -alpha[4]
    if case == "parallel23":
        alpha[2] = 0.0
    elif case == "shoulder-intersecting":
        a[1] = 0.0
    elif case == "shoulder-parallel":
        alpha[1] = 0.0
    return sixr.Robot.from_dh(
        alpha,
        a,
        d,
        _signed(rng, 0.1, 1.0),
        base=random_rigid(rng, 1.0),
        tool=random_rigid(rng, 0.3),
        name=f"random {case}",
    )


def random_parallel(rng: np.random.Generator, a5: bool, ur_wrist: bool) -> sixr.Robot:
    """A random modified-DH arm with axes 2, 3, 4 parallel (α2, α3 ∈ {0, π}).
    ``a5``: a link length between axes 5 and 6; ``ur_wrist``: α5 = −α4 (axis 6
    parallel to axes 2–4 at θ5 = 0, as on every UR)."""
    alpha = _signed(rng, 0.3, 2.8)
    alpha[2] = rng.choice([0.0, np.pi])
    alpha[3] = rng.choice([0.0, np.pi])
    if ur_wrist:
        alpha[5] = -alpha[4]
    a = _signed(rng, 0.2, 1.0)
    d = _signed(rng, 0.1, 1.0)
    if not a5:
        a[5] = 0.0
    return sixr.Robot.from_dh(
        alpha,
        a,
        d,
        _signed(rng, 0.1, 1.0),
        base=random_rigid(rng, 1.0),
        tool=random_rigid(rng, 0.3),
        name="random parallel",
    )


def random_general(rng: np.random.Generator) -> sixr.Robot:
    """A random general 6R arm (every twist, length and offset generic)."""
    return sixr.Robot.from_dh(
        _signed(rng, 0.2, 2.9),
        _signed(rng, 0.1, 1.0),
        _signed(rng, 0.1, 1.0),
        _signed(rng, 0.1, 1.0),
        base=random_rigid(rng, 1.0),
        tool=random_rigid(rng, 0.3),
        name="random general",
    )


def arms(seed: int = 16) -> list[Arm]:
    """The built-ins and random arms of every class (fixed seed)."""
    rng = np.random.default_rng(seed)
    out = []
    for name in sixr.BUILTIN_MODELS:
        r = sixr.Robot.builtin(name)
        klass = "parallel" if r.solver == "parallel" else f"spherical:{r._core.spherical_case}"
        out.append(Arm(name, r, klass))
    for case, cont in [
        ("parallel23", True),
        ("parallel23", False),
        ("shoulder-intersecting", True),
        ("shoulder-parallel", True),
        ("quartic", False),
    ]:
        r = random_spherical(rng, case, cont)
        assert r._core.spherical_case == case, (case, r._core.spherical_case)
        wrist = "continuum" if cont else "fold"
        out.append(Arm(f"random {case} ({wrist} wrist)", r, f"spherical:{case}"))
    for a5, ur in [(False, True), (False, False), (True, True)]:
        r = random_parallel(rng, a5, ur)
        assert r.solver == "parallel", r.solvers
        label = f"random parallel (a5 {'≠' if a5 else '='} 0, {'UR' if ur else 'fold'} wrist)"
        out.append(Arm(label, r, "parallel"))
    for k in range(2):
        r = random_general(rng)
        assert r.solver == "general"
        out.append(Arm(f"random general {k}", r, "general"))
    return out


#: Arms with a continuum of solutions at every pose (issue item 5 and relatives).
DEGENERATE: dict[str, dict[str, Any]] = {
    "concurrent shoulder axes + spherical wrist (issue)": dict(
        alpha=[0, -np.pi / 2, np.pi / 2, -np.pi / 2, np.pi / 2, -np.pi / 2],
        a=[0] * 6,
        d=[0.3, 0, 0, 0.4, 0, 0.1],
    ),
    "planar, twists π (issue)": dict(alpha=[np.pi] * 6, a=[0, 1, 1, 1, 0.5, 0.2], d=[0] * 6),
    "planar, twists 0": dict(alpha=[0] * 6, a=[0, 1, 1, 1, 0.5, 0.2], d=[0] * 6),
    "UR5 with α1 = 0 (four parallel axes)": dict(
        alpha=[0, 0, 0, np.pi / 2, -np.pi / 2, 0],
        a=[0, -0.425, -0.39225, 0, 0, 0],
        d=[0.089159, 0, 0, 0.10915, 0.09465, 0.0823],
        convention="standard",
    ),
    "UR5 with a3 = 0 (axes 3, 4 coincide)": dict(
        alpha=[np.pi / 2, 0, 0, np.pi / 2, -np.pi / 2, 0],
        a=[0, -0.425, 0, 0, 0, 0],
        d=[0.089159, 0, 0, 0.10915, 0.09465, 0.0823],
        convention="standard",
    ),
    "UR5 with α5 = 0 (axes 5, 6 parallel)": dict(
        alpha=[np.pi / 2, 0, 0, np.pi / 2, 0, 0],
        a=[0, -0.425, -0.39225, 0, 0, 0],
        d=[0.089159, 0, 0, 0.10915, 0.09465, 0.0823],
        convention="standard",
    ),
    "axes 1 and 2 collinear": dict(
        alpha=[0, 0, -np.pi / 2, np.pi / 2, -np.pi / 2, np.pi / 2],
        a=[0, 0, 0.4, 0.1, 0, 0],
        d=[0.2, 0, 0, 0.4, 0, 0.1],
    ),
}


# ------------------------------------------------------------------------- families
@dataclasses.dataclass(frozen=True)
class Family:
    """A singular set (or special value) of one joint.

    ``values(q)`` gives the internal angles θ_joint that put ``q`` (its other joints
    fixed) on the set — a constant, a closed form, or the roots of a scan — or an
    empty list. ``kind``: ``continuum`` (the pose leaves the joints outside
    ``determined`` free), ``fold`` (a double root) or ``regular``.
    """

    name: str
    joint: int
    kind: str
    determined: tuple[int, ...]
    values: Callable[[sixr.Robot, FloatArray], list[float]]
    #: Other joints to set first (e.g. θ3 for the wrist-on-axis-1 continuum).
    setup: Callable[[sixr.Robot, FloatArray, np.random.Generator], bool] | None = None


def _const(v: float) -> Callable[[sixr.Robot, FloatArray], list[float]]:
    return lambda robot, q: [v]


def _chain(robot: sixr.Robot) -> dict[str, FloatArray]:
    ch = modified_chain(robot)
    return ch


def _u_prime(ch: dict[str, FloatArray]) -> FloatArray:
    """u' = (a3, −sin α3 d4, cos α3 d4 + d3): frame 3's view of the wrist centre."""
    a, d, al = ch["a"], ch["d"], ch["alpha"]
    return np.array([a[3], -np.sin(al[3]) * d[3], np.cos(al[3]) * d[3] + d[2]])


def det_along(robot: sixr.Robot, q: FloatArray, joint: int, t: FloatArray) -> FloatArray:
    """``det J̃`` of ``q`` with q[joint] replaced by each value of ``t``, by the core's
    Jacobian (fast; it is tested against the reference elsewhere)."""
    qs = np.repeat(q[None], t.shape[0], axis=0)
    qs[:, joint] = t
    J = robot.jacobian(qs)
    J[:, :3] /= robot.scale
    return np.asarray(np.linalg.det(J))


def scan_roots(robot: sixr.Robot, q: FloatArray, joint: int, grid: int = 361) -> list[float]:
    """Internal angles θ_joint in (−π, π] where ``det J̃`` changes sign along the joint
    (the others fixed at ``q``), refined by Brent's method; each root is kept only
    if the reference ``|det J̃|`` there is below 1e-13 (so the core's Jacobian only
    locates, the reference confirms)."""
    off = robot.offset[joint]
    t = np.linspace(-np.pi, np.pi, grid) - off
    f = det_along(robot, q, joint, t)
    roots = []
    for k in np.flatnonzero(np.sign(f[:-1]) * np.sign(f[1:]) < 0):
        g = lambda x: float(det_along(robot, q, joint, np.array([x]))[0])  # noqa: E731
        x = brentq(g, t[k], t[k + 1], xtol=1e-16, rtol=1e-15, maxiter=200)
        qq = q.copy()
        qq[joint] = x
        if abs(scaled_det(robot, qq[None])[0]) < 1e-13:
            roots.append(float(wrap(x + off)))
    return roots


def _wrist_on_axis1(robot: sixr.Robot, q: FloatArray, rng: np.random.Generator) -> bool:
    """Set (θ2, θ3) of ``q`` so that the wrist centre lies on axis 1 (a1 = 0 arms):
    least squares on its (x, y) in frame 1 from random starts; False if none."""
    L = robot.scale

    def wxy(x: FloatArray) -> FloatArray:
        qq = q.copy()
        qq[1:3] = x
        F = ref_frames(robot, qq[None])[0]
        # Frame 1 (after joint 1) and frame 4's origin (W): W in frame 1 coordinates.
        w = np.linalg.solve(F[1], F[4][:, 3])
        return w[:2] / L

    for _ in range(12):
        x0 = rng.uniform(-np.pi, np.pi, 2)
        sol = least_squares(wxy, x0, xtol=1e-15, ftol=1e-15, gtol=1e-15)
        if np.abs(sol.fun).max() < 1e-14:
            q[1:3] = sol.x
            return True
    return False


def families(arm: Arm) -> list[Family]:
    """The singular families of ``arm`` (see the module docs), then the special
    values {0, ±π/2, π} of θ3 and θ5 not already covered."""
    robot, klass = arm.robot, arm.klass
    ch = _chain(robot)
    al, a, d = ch["alpha"], ch["a"], ch["d"]
    fams: list[Family] = []
    derived: dict[int, list[float]] = {2: [], 4: []}

    def scan(j: int) -> Callable[[sixr.Robot, FloatArray], list[float]]:
        # Roots of det J̃ along joint j other than the derived constant sets of j.
        def roots(r: sixr.Robot, q: FloatArray) -> list[float]:
            known = derived.get(j, [])
            return [x for x in scan_roots(r, q, j) if all(abs(wrap(x - v)) > 1e-9 for v in known)]

        return roots

    def add(f: Family, const: float | None = None) -> None:
        fams.append(f)
        if const is not None and f.joint in derived:
            derived[f.joint].append(const)

    a5_zero = abs(a[5]) <= 1e-10 * robot.scale
    if klass.startswith("spherical") or klass == "parallel":
        for t5, twist in [(0.0, al[4] + al[5]), (np.pi, al[4] - al[5])]:
            cont = abs(np.sin(twist)) < 1e-9
            det5 = (0, 1, 2, 4) if klass.startswith("spherical") else (0, 4)
            if not cont and klass == "parallel" and not a5_zero:
                continue  # the a5 term of det J̃ remains: not singular there (scan below)
            kind = "continuum" if cont else "fold"
            add(
                Family(f"wrist θ5={t5:g}", 4, kind, det5 if cont else ALL, _const(t5)),
                t5,
            )
    if klass.startswith("spherical"):
        case = klass.split(":")[1]
        up = _u_prime(ch)
        elbow: list[float] = []
        if case == "parallel23":
            elbow = [-np.arctan2(up[1], up[0])]
        elif case == "shoulder-intersecting":
            A = a[2] * up[0] + d[1] * np.sin(al[2]) * up[1]
            B = d[1] * np.sin(al[2]) * up[0] - a[2] * up[1]
            elbow = [np.arctan2(B, A)]
        elif case == "shoulder-parallel":
            elbow = [np.arctan2(up[0], up[1])]
        for t3 in elbow:
            for v in (float(wrap(t3)), float(wrap(t3 + np.pi))):
                # W on axis 2 at the extremum (f_xy = 0): axes 2 and 4 collinear when
                # also u'_xy = 0 and α2 = −α3 (the seed): θ2 ∓ θ4 free.
                cont = _elbow_is_continuum(ch, v)
                kind = "continuum" if cont else "fold"
                add(
                    Family(f"elbow θ3={v:.6g}", 2, kind, (0, 2, 4, 5) if cont else ALL, _const(v)),
                    v,
                )
        if case == "quartic":
            add(Family("elbow (scan θ3)", 2, "fold", ALL, scan(2)))
        # Axes 2, 3 parallel without a lateral offset (h = cos α2 u'_z + d2 = 0, the
        # ABB): θ1's equation is A cos θ1 + B sin θ1 = 0, singular only where
        # A = B = 0, i.e. W on axis 1 (θ1 free). Otherwise a double root (a fold).
        h = np.cos(al[2]) * up[2] + d[1]
        if case == "parallel23" and abs(h) <= 1e-10 * robot.scale:
            add(Family("shoulder: W on axis 1 (scan θ2)", 1, "continuum", (1, 2), scan(1)))
        else:
            add(Family("shoulder (scan θ2)", 1, "fold", ALL, scan(1)))
        if case == "shoulder-intersecting":
            add(
                Family(
                    "wrist centre on axis 1",
                    1,
                    "continuum",
                    (1, 2),
                    lambda r, q: [float(q[1] + r.offset[1])],
                    setup=_wrist_on_axis1,
                )
            )
    elif klass == "parallel":
        for t3 in (0.0, np.pi):
            add(Family(f"elbow θ3={t3:g}", 2, "fold", ALL, _const(t3)), t3)
        if not a5_zero:
            add(Family("wrist (scan θ5)", 4, "fold", ALL, scan(4)))
        add(Family("shoulder (scan θ2)", 1, "fold", ALL, scan(1)))
    else:
        add(Family("scan θ3", 2, "fold", ALL, scan(2)))
        add(Family("scan θ5", 4, "fold", ALL, scan(4)))
        add(Family("scan θ2", 1, "fold", ALL, scan(1)))
    # The special values of θ3 and θ5 (as joint values q, offsets removed).
    for j in (2, 4):
        for v in SPECIAL:
            th = float(wrap(v + robot.offset[j]))
            if any(abs(wrap(th - s)) < 1e-12 for s in derived[j]):
                continue
            fams.append(Family(f"θ{j + 1}=q {v:+.4g}", j, "regular", ALL, _const(th)))
    return fams


def _elbow_is_continuum(ch: dict[str, FloatArray], t3: float) -> bool:
    """At the elbow value θ3 of a spherical arm: W on axis 2 (f_xy = 0) and axis 4
    collinear with axis 2, so that θ2 and θ4 turn about one line."""
    al, a = ch["alpha"], ch["a"]
    up = _u_prime(ch)
    L = np.abs(ch["a"]).sum() + np.abs(ch["d"]).sum()
    c3, s3 = np.cos(t3), np.sin(t3)
    fx = a[2] + c3 * up[0] - s3 * up[1]
    fy = np.cos(al[2]) * (s3 * up[0] + c3 * up[1]) - np.sin(al[2]) * up[2]
    on_axis2 = np.hypot(fx, fy) < 1e-12 * L
    # Axis 4 in frame 2: RotX(α2) RotZ(θ3) RotX(α3) e_z; collinear with e_z (and
    # through W on it) when it is ±e_z.
    z4 = (
        np.array([[1, 0, 0], [0, np.cos(al[2]), -np.sin(al[2])], [0, np.sin(al[2]), np.cos(al[2])]])
        @ np.array([[c3, -s3, 0], [s3, c3, 0], [0, 0, 1]])
        @ np.array([0, -np.sin(al[3]), np.cos(al[3])])
    )
    return bool(on_axis2 and np.hypot(z4[0], z4[1]) < 1e-12)


# ------------------------------------------------------------------------- sampling
def inside(robot: sixr.Robot, q: FloatArray) -> BoolArray:
    """Rows of q (N, 6) inside the joint limits as given (no 2π wrap: a reference
    outside its range is measured from its own value, so ``ik_nearest`` may rightly
    prefer another solution)."""
    return np.asarray(((q >= robot.lower) & (q <= robot.upper)).all(-1))


def sample(robot: sixr.Robot, fam: Family, n: int, rng: np.random.Generator) -> FloatArray:
    """Up to ``n`` joint vectors exactly on the family's set (δ = 0); the other joints
    uniform inside the limits (clipped to ±π). Fewer when the set is rarely met (a
    scan with no root)."""
    lo = np.maximum(robot.lower, -np.pi)
    hi = np.minimum(robot.upper, np.pi)
    out: list[FloatArray] = []
    for _ in range(6 * n):
        if len(out) == n:
            break
        q = rng.uniform(lo, hi)
        if fam.setup is not None and not fam.setup(robot, q, rng):
            continue
        vals = fam.values(robot, q)
        if not vals:
            continue
        th = vals[int(rng.integers(len(vals)))]
        q[fam.joint] = float(wrap(th - robot.offset[fam.joint]))
        out.append(q)
    return np.array(out).reshape(-1, 6)


def displaced(
    base: FloatArray, fam: Family, deltas: Iterable[float], rng: np.random.Generator
) -> tuple[FloatArray, FloatArray]:
    """Every point of ``base`` moved by each δ (random sign) along the family's
    joint: the stacked joint vectors (M, 6) and the δ of each row (M,)."""
    qs, ds = [], []
    for d in deltas:
        q = base.copy()
        q[:, fam.joint] += d * rng.choice([-1.0, 1.0], base.shape[0])
        qs.append(q)
        ds.append(np.full(base.shape[0], d))
    return np.concatenate(qs).reshape(-1, 6), np.concatenate(ds)


def confirm(robot: sixr.Robot, fam: Family, Q: FloatArray) -> list[str]:
    """Problems with the derivation of ``fam`` on the exact samples ``Q``: a singular
    family whose points are not singular (reference ``|det J̃| > 1e-12``), a regular
    one whose points are, or a continuum whose Jacobian null vector moves a joint of
    ``determined`` or whose neighbours along it are not solutions (and the reverse
    for a fold)."""
    bad = []
    det = np.abs(scaled_det(robot, Q))
    if fam.kind == "regular":
        return [f"{fam.name}: det {x:.2e} at a 'regular' value" for x in det if x < 1e-12][:3]
    bad += [f"{fam.name}: |det J̃| = {x:.2e} (not singular)" for x in det if x > 1e-12]
    for q in Q[:3]:
        J = ref_jacobian(robot, q).copy()
        J[:3] /= robot.scale
        _, _s, vt = np.linalg.svd(J)
        nvec = vt[-1]
        cont = on_continuum(robot, q, nvec)
        if (fam.kind == "continuum") != cont:
            bad.append(f"{fam.name}: kind {fam.kind} but the continuum test says {cont}")
        if fam.kind == "continuum":
            moved = [j for j in fam.determined if abs(nvec[j]) > 1e-6]
            if moved:
                bad.append(f"{fam.name}: null vector {np.round(nvec, 6)} moves joints {moved}")
    return bad


def on_continuum(robot: sixr.Robot, q: FloatArray, nvec: FloatArray, t: float = 0.1) -> bool:
    """True when the pose of ``q`` has solutions along the null vector: from
    ``q + t·n``, Gauss–Newton steps orthogonal to n reach the pose to 1e-13 (a fold's
    neighbours at offset t along n are not solutions: the error stays ~κ t², and
    κ can be small — the Puma's folded elbow leaves W 0.5 mm from axis 2, κ ~ 3e-7)."""
    T = ref_fk(robot, q)
    basis = np.linalg.svd(nvec[None])[2][1:]  # (5, 6), orthogonal to n
    x = q + t * nvec
    for _ in range(30):
        e = pose_error(robot, T, x)
        if np.abs(e).max() < 1e-15:
            return True
        J = ref_jacobian(robot, x).copy()
        J[:3] /= robot.scale
        step = np.linalg.lstsq(J @ basis.T, e, rcond=None)[0]
        x = x + basis.T @ step
    return bool(np.abs(pose_error(robot, T, x)).max() < 1e-13)


def pose_error(robot: sixr.Robot, T: FloatArray, q: FloatArray) -> FloatArray:
    """[Δp / L; rotation vector of T R(q)ᵀ] (first order) by the reference FK."""
    F = ref_fk(robot, q)
    E = T[:3, :3] @ F[:3, :3].T
    w = 0.5 * np.array([E[2, 1] - E[1, 2], E[0, 2] - E[2, 0], E[1, 0] - E[0, 1]])
    return np.concatenate([(T[:3, 3] - F[:3, 3]) / robot.scale, w])
