"""Issue 16: exact answers at and near singular configurations.

For the built-ins and random arms of every class (see ``singular_cases`` for the
derivation of each arm's singular sets and for what "q's branch is present" means),
poses ``fk(q)`` with q on a singular set or 1e-12 … 1e-3 from it, and q at and near
{0, ±π/2, π} in θ3 and θ5, must come back from every solver:

* with a solution, q's branch present (or, on a continuum, its representative),
  also with ``q_ref = q`` (then q itself), every residual exact;
* flagged singular exactly where |det J̃| is small (and status SINGULAR);
* ``ik_nearest(fk(q), q)`` returns q for q inside the limits;
* ``approximate=True`` changes nothing for them: status from the exact slots;
* every exact solution one solver finds, the other finds too.

Also: out-of-reach poses are approximated by every solver, and degenerate arms are
solved (flagged) or refused at construction. ``SIXR_SINGULAR_N`` sets the points per
family (default 3, each at 6 distances; the general solver on the closed-form arms,
~3 ms per pose, gets 1 point at 3 distances unless it is set). The wrist families also
get that many points in the band θ5 1e-5 … 1e-4 from their set (``WRIST_BAND``; the
closed form only on closed-form arms unless ``SIXR_SINGULAR_N`` is set).
"""

from __future__ import annotations

import os
import zlib
from collections.abc import Callable

import numpy as np
import pytest

import singular_cases as sc
import sixr
from sixr import Status

N = int(os.environ.get("SIXR_SINGULAR_N", "3"))
FULL = "SIXR_SINGULAR_N" in os.environ
ARMS = sc.arms()
#: Distances for the general solver on arms a closed form solves (its fallback path
#: is ~3 ms per pose) in the default run.
GENERAL_DELTAS = (0.0, 1e-8, 1e-3)


def _rng(*key: object) -> np.random.Generator:
    return np.random.default_rng(zlib.crc32(repr(key).encode()))


def _report(lines: list[str], counts: dict[str, dict[str, int]], limit: int = 12) -> str:
    table = "\n".join(
        f"  {k:60s} " + " ".join(f"{n}={v}" for n, v in c.items() if v) for k, c in counts.items()
    )
    more = f"\n  … {len(lines) - limit} more" if len(lines) > limit else ""
    return f"failures by family (tried, then kind=count):\n{table}\nfirst cases:\n  " + (
        "\n  ".join(lines[:limit]) + more
    )


@pytest.mark.parametrize("arm", ARMS, ids=[a.name for a in ARMS])
def test_singular_sets_are_derived_correctly(arm: sc.Arm) -> None:
    """Each derived family's points are singular by the reference Jacobian (regular
    values are not), and its kind (continuum or fold) and determined joints agree
    with the null vector and with solutions along it."""
    rng = _rng("confirm", arm.name)
    problems = []
    for fam in sc.families(arm):
        Q = sc.sample(arm.robot, fam, 4, rng)
        if Q.shape[0] == 0:
            if fam.kind != "regular" and "scan" not in fam.name:
                problems.append(f"{fam.name}: no point found")
            continue
        problems += sc.confirm(arm.robot, fam, Q)
    assert not problems, "\n".join(problems)


def _failures(arm: sc.Arm, results: list, fam: sc.Family) -> list[str]:
    lines = []
    for solver, Q, ds, o in results:
        for kname in sc.KINDS:
            for i in np.flatnonzero(getattr(o, kname)):
                lines.append(sc.describe(arm, fam, float(ds[i]), solver, Q[i], kname))
    return lines


#: Known failures, recorded as strict xfails (arm name → reason) so that a fix shows
#: (XPASS fails the run) and the rest of the arms stay guarded. None at the default
#: `SIXR_SINGULAR_N` (3 points per family); the larger sample of `SIXR_SINGULAR_N=10`
#: still finds cases, mostly of the general solver on special arms (issue 16).
KNOWN_FAILING: dict[str, str] = {}


def _arm_params() -> list[object]:
    return [
        pytest.param(
            a,
            id=a.name,
            marks=[pytest.mark.xfail(strict=True, reason=KNOWN_FAILING[a.name])]
            if a.name in KNOWN_FAILING
            else [],
        )
        for a in ARMS
    ]


@pytest.mark.parametrize("arm", _arm_params())
def test_poses_at_and_near_singular_sets_come_back(arm: sc.Arm) -> None:
    _assert_families_come_back(arm, lambda fam: True)


def _assert_families_come_back(arm: sc.Arm, which: Callable[[sc.Family], bool]) -> None:
    """The checks of `singular_cases` on the families ``which`` selects of ``arm``."""
    rng = _rng("singular", arm.name)
    special = arm.klass != "general" and "general" in arm.robot.solvers
    lines: list[str] = []
    counts: dict[str, dict[str, int]] = {}
    for fam in sc.families(arm):
        if not which(fam):
            continue
        runs = []
        if special and not FULL:
            # The closed form everywhere; both solvers (and their cross-check) on a
            # smaller set.
            runs.append(sc.run_family(arm, fam, N, rng, solvers=[arm.robot.solver]))
            runs.append(sc.run_family(arm, fam, 1, rng, GENERAL_DELTAS))
        else:
            runs.append(sc.run_family(arm, fam, N, rng))
        if fam.joint == 4 and fam.kind != "regular":
            # The wrist band, from its own generator (the draws above keep their points).
            band = _rng("wrist band", arm.name, fam.name)
            solvers = [arm.robot.solver] if special and not FULL else None
            runs.append(sc.run_family(arm, fam, N, band, sc.WRIST_BAND, solvers))
        for res in runs:
            for row in res:
                key = f"{fam.name} [{row[0]}]"
                c = sc.summarize([row])
                prev = counts.get(key, dict.fromkeys(c, 0))
                counts[key] = {k: prev[k] + c[k] for k in c}
            lines += _failures(arm, res, fam)
    bad = {k: c for k, c in counts.items() if any(v for n, v in c.items() if n != "tried")}
    assert not lines, _report(lines, bad)


@pytest.mark.parametrize("name", ["seed", "random shoulder-intersecting (continuum wrist)"])
def test_wrist_centre_on_axis_1_comes_back(name: str) -> None:
    """Issue 16 §1b/§1c at the shoulder singularity of a1 = 0 arms (wrist centre on
    axis 1, θ1 a continuum, and 1e-12…1e-3 from it): guarded on its own while other
    families of these arms are still known failures. The random arm's wrist
    (α4 = −α5 ≠ 90°) reaches only a cone, so a free θ1 needs a feasible
    representative."""
    arm = next(a for a in ARMS if a.name == name)
    assert any("axis 1" in f.name for f in sc.families(arm))
    _assert_families_come_back(arm, lambda fam: "axis 1" in fam.name)


@pytest.mark.parametrize("name", sixr.BUILTIN_MODELS)
def test_approximate_mode_keeps_reachable_poses_exact(name: str) -> None:
    """Item 4: ``approximate=True`` on poses made by FK (random, inside the limits):
    the status comes from the exact slots (never APPROXIMATE) and the generating q
    is among the exact slots, for every solver."""
    robot = sixr.Robot.builtin(name)
    rng = _rng("approx", name)
    lo, hi = np.maximum(robot.lower, -np.pi), np.minimum(robot.upper, np.pi)
    Q = rng.uniform(lo, hi, (40, 6))
    T = robot.fk(Q)
    problems = []
    for solver in robot.solvers:
        sol = robot.ik(T, solver, approximate=True)  # type: ignore[arg-type]
        d = np.abs(sc.wrap(sol.q - Q[:, None])).max(-1)
        exact_hit = (np.where(sol.valid & ~sol.approximate, d, np.inf) < 1e-8).any(-1)
        for i in np.flatnonzero((sol.status == Status.APPROXIMATE) | ~exact_hit):
            problems.append(
                f"[{solver}] status {Status(sol.status[i]).name}, q found exactly: "
                f"{bool(exact_hit[i])}, approximate slots {int(sol.approximate[i].sum())}; "
                f"q = {Q[i].tolist()}"
            )
    assert not problems, f"{len(problems)} of {2 * len(Q)}:\n" + "\n".join(problems[:10])


@pytest.mark.parametrize("name", sixr.BUILTIN_MODELS)
def test_every_solver_approximates_out_of_reach_poses(name: str) -> None:
    """Item 4: poses out of reach (FK poses with the position scaled ×3 from the
    base) get status APPROXIMATE and at least one slot from every solver, and the
    solvers' smallest deviations agree (the nearest configuration, 1e-6·L)."""
    robot = sixr.Robot.builtin(name)
    rng = _rng("reach", name)
    T = robot.fk(rng.uniform(-np.pi, np.pi, (30, 6)))
    T[:, :3, 3] *= 3.0
    plain = robot.ik(T)
    far = plain.count == 0
    assert far.sum() >= 10
    best = {}
    problems = []
    for solver in robot.solvers:
        sol = robot.ik(T[far], solver, approximate=True)  # type: ignore[arg-type]
        for i in np.flatnonzero((sol.status != Status.APPROXIMATE) | (sol.count == 0)):
            problems.append(f"[{solver}] pose {i}: status {Status(sol.status[i]).name}")
        best[solver] = np.where(sol.valid, sol.residual, np.inf).min(-1)
    if len(best) == 2:
        a, b = best.values()
        both = np.isfinite(a) & np.isfinite(b)
        for i in np.flatnonzero(both & (np.abs(a - b) > 1e-6 * robot.scale)):
            problems.append(f"pose {i}: deviations {a[i]:.9g} vs {b[i]:.9g}")
    assert not problems, "\n".join(problems[:12])


PI = np.pi
DEGENERATE = sc.DEGENERATE


@pytest.mark.parametrize("label", list(DEGENERATE))
def test_degenerate_arms_are_solved_or_refused(label: str) -> None:
    """Item 5: an arm that has a continuum of solutions at every pose is refused at
    construction with a ValueError that names what it lacks, or every pose its FK
    makes comes back from every solver with status SINGULAR and a representative:
    a valid slot equal to q on the joints the pose determines (those that no null
    vector of J̃(q) moves)."""
    spec = DEGENERATE[label]
    try:
        robot = sixr.Robot.from_dh(**spec)  # type: ignore[arg-type]
    except ValueError as e:
        assert "internal" not in str(e) and len(str(e)) > 20, str(e)
        return
    problems = sc.degenerate_problems(robot, _rng("degenerate", label).uniform(-PI, PI, (12, 6)))
    flat = [p for ps in problems.values() for p in ps]
    assert not flat, f"{robot.solvers}: " + "\n".join(flat[:10])
