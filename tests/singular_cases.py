"""Singular sets of 6R arms, and the checks of issue 16 on poses made at and near them.

Shared by ``tests/test_singular_sets.py`` (which asserts that nothing fails) and
``benches/singular_survey.py`` (which counts the failures per class of the issue).
Expected values never come from the solver under test: poses are made by FK of a
joint vector ``q`` whose value puts the arm on (or ``delta`` away from) a singular
set, residuals and Jacobian determinants are recomputed with the pure-numpy
reference (:mod:`sixr.reference`), and the singular sets themselves come from the
derivations below, each confirmed by the reference Jacobian (``confirm``).

The arms, their singular sets and the sampling of joint vectors at and near them are
in ``singular_families`` (re-exported here for the harness and the survey).

What "q's branch is present" means (``match``)
-----------------------------------------------
A valid slot q' (residual ≤ 1e-10·L by the reference) matches the generating q when

* it is ``q`` to the accuracy the pose's conditioning allows:
  ``|wrap(q' − q)|∞ ≤ max(1e-9, 1e-13 / σ_min(J̃(q)))``, and, when q' is more than 1e-7
  away, q and q' are joined by solutions (``on_valley``: the points at 1/4, 1/2, 3/4 of
  the segment, carried back onto the pose within their hyperplane orthogonal to it,
  reach a reference residual ≤ 1e-10·L) — two roots of a near-double pair closer than
  their conditioning count as one; or
* it is a **representative** of q's continuum: the family is a continuum, q is
  numerically on it (``π·σ_min(J̃(q)) ≤ 1e-10``: moving along the free direction by any
  amount changes the pose by at most the acceptance, to first order), and q' has q's
  values on the joints the pose determines (the family's ``determined``; 1e-7 rad), the
  free joints any value.

With ``q_ref = q`` the free joints take the reference's value (documented), so there only
the first kind counts, and where q is numerically on a continuum it must be q within
1e-7 rad (no conditioning allowance: the reference fixes the free direction); the same holds
for ``ik_nearest(fk(q), q)`` for q inside the limits (as given, no 2π wrap).

The cross-solver check (``cross_check``) asks every exact, clearly regular solution
(σ_min > 1e-6) of one solver to match a slot of the other, by the first rule.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable
from typing import Any

import numpy as np

import sixr
from singular_families import (
    ACCEPT,
    DEGENERATE,
    DELTAS,
    SINGULAR_DET,
    WRIST_BAND,
    Arm,
    BoolArray,
    Family,
    FloatArray,
    arms,
    confirm,
    displaced,
    families,
    inside,
    pose_error,
    sample,
    wrap,
)
from sixr import Status
from sixr.reference.fk import jacobian as ref_jacobian
from sixr.reference.ik import residual as ref_residual
from sixr.reference.ik import scaled_det

__all__ = [
    "ACCEPT",
    "DEGENERATE",
    "DELTAS",
    "KINDS",
    "SINGULAR_DET",
    "WRIST_BAND",
    "Arm",
    "Family",
    "Outcome",
    "arms",
    "confirm",
    "cross_check",
    "degenerate_problems",
    "describe",
    "evaluate",
    "families",
    "run_family",
    "sample",
    "summarize",
    "wrap",
]


# --------------------------------------------------------------------------- checks
def sigma_min(robot: sixr.Robot, Q: FloatArray) -> FloatArray:
    """Smallest singular value of the reference J̃ (position rows / L), per row."""
    J = ref_jacobian(robot, Q.reshape(-1, 6)).copy()
    J[:, :3] /= robot.scale
    return np.linalg.svd(J, compute_uv=False)[:, -1]


def near_mask(
    robot: sixr.Robot,
    T: FloatArray,
    Q: FloatArray,
    cand: FloatArray,
    smin: FloatArray,
    strict: BoolArray | None = None,
) -> BoolArray:
    """``cand`` (N, K, 6) slots that are q to its conditioning (see the module docs);
    ``strict`` rows (numerically on a continuum, with the reference fixing the free
    joints) must be q within 1e-7 rad."""
    dq = wrap(cand - Q[:, None, :])
    dist = np.abs(dq).max(-1)
    tol = np.maximum(1e-9, 1e-13 / np.maximum(smin, 1e-300))
    if strict is not None:
        tol = np.where(strict, 1e-7, tol)
    ok = np.isfinite(dist) & (dist <= tol[:, None])
    far = ok & (dist > 1e-7)
    for i, k in zip(*np.nonzero(far), strict=True):
        ok[i, k] = on_valley(robot, T[i], Q[i], dq[i, k])
    return ok


def on_valley(robot: sixr.Robot, T: FloatArray, q: FloatArray, dq: FloatArray) -> bool:
    """True when q and q + dq are joined by solutions of the pose T: at 1/4, 1/2 and
    3/4 of the segment, Gauss–Newton steps orthogonal to dq (at most |dq| in all)
    reach a reference residual ≤ 1e-10·L.

    Two roots of a near-double pair (a fold, or a nearly continuous valley) closer
    than the pose determines them are one: between them the pose error along the
    pair is at most the acceptance. The valley is curved (the other joints move
    nonlinearly along it: the Puma's folded elbow at δ = 1e-8 leaves a slot 1e-4 from
    q whose straight-segment midpoint is 1.1e-10·L off the pose), so each point of the
    segment is carried back onto the solution set within its orthogonal hyperplane; a
    genuinely distinct root keeps the fold's depth there (the hyperplane holds no
    solution) and fails."""
    L = robot.scale
    n = float(np.linalg.norm(dq))
    basis = np.linalg.svd(dq[None] / n)[2][1:]  # (5, 6), orthogonal to dq
    for t in (0.25, 0.5, 0.75):
        x = q + t * dq
        for _ in range(8):
            if ref_residual(robot, T, x) <= ACCEPT * L:
                break
            J = ref_jacobian(robot, x).copy()
            J[:3] /= L
            step = np.linalg.lstsq(J @ basis.T, pose_error(robot, T, x), rcond=None)[0]
            x = x + basis.T @ step
        moved = np.linalg.norm(x - (q + t * dq))
        if not (ref_residual(robot, T, x) <= ACCEPT * L and moved <= n):
            return False
    return True


def rep_mask(Q: FloatArray, cand: FloatArray, determined: Iterable[int]) -> BoolArray:
    """``cand`` slots equal to q on the ``determined`` joints (1e-7 rad)."""
    idx = list(determined)
    if not idx:
        return np.ones(cand.shape[:-1], bool)
    dq = np.abs(wrap(cand[..., idx] - Q[:, None, idx]))
    with np.errstate(invalid="ignore"):
        return np.asarray(np.nan_to_num(dq, nan=np.inf).max(-1) <= 1e-7)


@dataclasses.dataclass
class Outcome:
    """Per-pose failures of one solver on one batch (each a bool array (N,))."""

    unreachable: BoolArray  # no solution for a pose made by FK (no q_ref)
    missing: BoolArray  # solutions, but q's branch (or representative) not among them
    unreachable_ref: BoolArray  # the same with q_ref = q
    missing_ref: BoolArray
    residual: BoolArray  # a valid slot whose reference residual is above 1e-10·L
    # (or whose reported residual differs from the reference's)
    flag: BoolArray  # matched slot's singular flag against |det J̃| (band 0.5–2e-7),
    # or status not SINGULAR although the matched in-limits slot is singular
    nearest: BoolArray  # ik_nearest(fk(q), q) is not q (q inside the limits)
    nearest_tried: BoolArray
    approx: BoolArray  # approximate=True: status APPROXIMATE/UNREACHABLE, or q's
    # branch missing or flagged approximate
    solutions: sixr.IKSolutions  # the plain call's result (for cross-solver checks)
    lost: BoolArray  # an exact, regular (σ_min > 1e-6) solution another solver found
    # is missing (set by ``cross_check``)

    def any(self) -> BoolArray:
        return (
            self.unreachable
            | self.missing
            | self.unreachable_ref
            | self.missing_ref
            | self.residual
            | self.flag
            | self.nearest
            | self.approx
            | self.lost
        )


KINDS = (
    "unreachable",
    "missing",
    "unreachable_ref",
    "missing_ref",
    "residual",
    "flag",
    "nearest",
    "approx",
    "lost",
)


def evaluate(
    robot: sixr.Robot, Q: FloatArray, fam: Family, solver: str, nearest: bool = True
) -> Outcome:
    """Runs the checks of the module docs for the poses ``fk(Q)`` with ``solver``."""
    n = Q.shape[0]
    L = robot.scale
    T = robot.fk(Q)
    smin = sigma_min(robot, Q)
    on_cont = (fam.kind == "continuum") & (np.pi * smin <= ACCEPT)

    def matches(sol: sixr.IKSolutions, allow_rep: bool) -> tuple[BoolArray, FloatArray]:
        valid = sol.valid
        # With q_ref = q (no representatives) the free joints must take q's values.
        strict = None if allow_rep else on_cont
        ok = near_mask(robot, T, Q, sol.q, smin, strict) & valid
        if allow_rep:
            ok |= rep_mask(Q, sol.q, fam.determined) & valid & on_cont[:, None]
        dist = np.where(ok, np.abs(wrap(sol.q - Q[:, None])).max(-1), np.inf)
        return ok, dist

    sol = robot.ik(T, solver)  # type: ignore[arg-type]
    ok, dist = matches(sol, True)
    # Exact residuals of every valid slot (reference FK), and the reported ones.
    i, k = np.nonzero(sol.valid)
    r = ref_residual(robot, T[i], sol.q[i, k])
    bad_res = (r > ACCEPT * L * (1 + 1e-9)) | (np.abs(r - sol.residual[i, k]) > 1e-12 * L)
    residual = np.zeros(n, bool)
    residual[i[bad_res]] = True
    # The singular flag of the matched slot nearest to q.
    flag = np.zeros(n, bool)
    has = ok.any(-1)
    rows = np.flatnonzero(has)
    if rows.size:
        best = np.argmin(dist[rows], -1)
        qm = sol.q[rows, best]
        det = np.abs(scaled_det(robot, qm))
        flagged = sol.singular[rows, best]
        wrong = ((det < 0.5 * SINGULAR_DET) & ~flagged) | ((det > 2 * SINGULAR_DET) & flagged)
        status_wrong = (
            (det < 0.5 * SINGULAR_DET)
            & sol.within_limits[rows, best]
            & (sol.status[rows] != Status.SINGULAR)
        )
        flag[rows] = wrong | status_wrong
    solr = robot.ik(T, solver, q_ref=Q)  # type: ignore[arg-type]
    ok_r, _ = matches(solr, False)
    sola = robot.ik(T, solver, approximate=True)  # type: ignore[arg-type]
    ok_a, _ = matches(sola, True)
    exact_a = ok_a & ~sola.approximate
    approx = (
        (sola.status == Status.APPROXIMATE) | (sola.status == Status.UNREACHABLE) | ~exact_a.any(-1)
    )
    near_fail = np.zeros(n, bool)
    tried = inside(robot, Q) if nearest else np.zeros(n, bool)
    if tried.any():
        qn = robot.ik_nearest(T[tried], Q[tried], solver=solver)  # type: ignore[arg-type]
        m = near_mask(robot, T[tried], Q[tried], qn[:, None], smin[tried], on_cont[tried])[:, 0]
        near_fail[tried] = ~m
    return Outcome(
        unreachable=sol.count == 0,
        missing=(sol.count > 0) & ~ok.any(-1),
        unreachable_ref=solr.count == 0,
        missing_ref=(solr.count > 0) & ~ok_r.any(-1),
        residual=residual,
        flag=flag,
        nearest=near_fail,
        nearest_tried=tried,
        approx=approx,
        solutions=sol,
        lost=np.zeros(n, bool),
    )


def cross_check(robot: sixr.Robot, Q: FloatArray, mine: Outcome, other: Outcome) -> None:
    """Sets ``mine.lost``: poses where an exact, regular solution of ``other``
    (reference residual ≤ 1e-10·L, σ_min(J̃) > 1e-6) has no match in ``mine`` (the
    match of the module docs, to that solution's conditioning)."""
    a, b = mine.solutions, other.solutions
    T = robot.fk(Q)
    i, k = np.nonzero(b.valid & ~b.approximate)
    if i.size == 0:
        return
    qb = b.q[i, k]
    ok = ref_residual(robot, T[i], qb) <= ACCEPT * robot.scale
    smin = sigma_min(robot, qb)
    # Only clearly regular solutions: near a singular set the other solver may
    # return another point of the same (numerical) continuum or blob, and losing q's
    # own root there is what ``missing`` checks.
    ok &= smin > 1e-6
    i, qb, smin = i[ok], qb[ok], smin[ok]
    if i.size == 0:
        return
    found = (near_mask(robot, T[i], qb, a.q[i], smin) & a.valid[i]).any(-1)
    mine.lost[i[~found]] = True


def describe(arm: Arm, fam: Family, delta: float, solver: str, q: FloatArray, why: str) -> str:
    """One failure as a reproducer line."""
    return (
        f"{arm.name} [{solver}] {fam.name} δ={delta:g} ({fam.kind}): {why}; "
        f"q = {np.array2string(q, precision=17, separator=', ', max_line_width=400)}"
    )


def run_family(
    arm: Arm,
    fam: Family,
    n: int,
    rng: np.random.Generator,
    deltas: Iterable[float] = DELTAS,
    solvers: Iterable[str] | None = None,
) -> list[tuple[str, FloatArray, FloatArray, Outcome]]:
    """``n`` points of one family, each at every δ, solved by every solver (or
    ``solvers``): a list of (solver, Q (M, 6), δ (M,), outcome)."""
    base = sample(arm.robot, fam, n, rng)
    if base.shape[0] == 0:
        return []
    Q, ds = displaced(base, fam, deltas, rng)
    out = []
    for solver in arm.robot.solvers if solvers is None else solvers:
        out.append((solver, Q, ds, evaluate(arm.robot, Q, fam, solver)))
    for _, _, _, mine in out:
        for _, _, _, other in out:
            if other is not mine:
                cross_check(arm.robot, Q, mine, other)
    return out


def summarize(results: Iterable[tuple[Any, ...]]) -> dict[str, int]:
    """Failure counts by kind over (…, outcome) tuples, plus ``tried``."""
    counts = dict.fromkeys(("tried", *KINDS), 0)
    for *_, o in results:
        counts["tried"] += o.unreachable.shape[0]
        for kname in KINDS:
            counts[kname] += int(getattr(o, kname).sum())
    return counts


def degenerate_problems(robot: sixr.Robot, Q: FloatArray) -> dict[str, list[str]]:
    """Per solver, the poses ``fk(Q)`` of a degenerate arm that do not come back with
    status SINGULAR and a representative: a valid slot equal to q on the joints the
    pose determines (those no null vector of J̃(q), σ < 1e-10·σ_max, moves)."""
    T = robot.fk(Q)
    J = ref_jacobian(robot, Q).copy()
    J[:, :3] /= robot.scale
    _, s, vt = np.linalg.svd(J)
    out: dict[str, list[str]] = {}
    for solver in robot.solvers:
        sol = robot.ik(T, solver)  # type: ignore[arg-type]
        problems = []
        for i in range(Q.shape[0]):
            null = vt[i][s[i] < 1e-10 * s[i][0]]
            determined = [j for j in range(6) if np.abs(null[:, j]).max(initial=0.0) < 1e-8]
            rep = rep_mask(Q[i : i + 1], sol.q[i : i + 1], determined)[0] & sol.valid[i]
            why = []
            if sol.count[i] == 0:
                why.append(f"status {Status(sol.status[i]).name}, no solution")
            elif not rep.any():
                why.append(f"no representative (determined joints {determined})")
            if null.shape[0] and sol.status[i] not in (Status.SINGULAR, Status.OUTSIDE_LIMITS):
                why.append(f"status {Status(sol.status[i]).name} on a continuum")
            if why:
                problems.append(f"[{solver}] q = {Q[i].tolist()}: {'; '.join(why)}")
        out[solver] = problems
    return out
