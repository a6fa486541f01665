"""Issue 16 survey: per class of the issue, how many poses or cases were tried and how
many failed. Fixed seed, so the same command gives the "before" and "after" counts.

    python benches/singular_survey.py            # 4 points per family (a few minutes)
    python benches/singular_survey.py --n 20     # larger
    python benches/singular_survey.py --quick    # 1 point per family, no subprocess cases

The checks are those of ``tests/test_singular_sets.py`` and ``tests/test_fuzz_public.py``
(shared code: ``tests/singular_cases.py``, ``tests/hostile_cases.py``); see their docs
for what counts as a failure.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections import defaultdict
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))

import hostile_cases as hc
import singular_cases as sc
import sixr
from sixr import Status
from sixr._bench import machine


def singular_sets(n: int, seed: int) -> tuple[list[tuple], list[tuple]]:
    """Every family of every arm with every solver: rows (arm, klass, family, kind,
    solver, δ array, outcome), and the random reachable / out-of-reach pose rows for
    item 4."""
    rows = []
    rng = np.random.default_rng(seed)
    for arm in sc.arms():
        t0 = time.perf_counter()
        for fam in sc.families(arm):
            for solver, _Q, ds, o in sc.run_family(arm, fam, n, rng):
                rows.append((arm.name, arm.klass, fam.name, fam.kind, solver, ds, o))
        print(f"  {arm.name}: {time.perf_counter() - t0:.1f} s", file=sys.stderr)
    approx_rows = []
    for name in sixr.BUILTIN_MODELS:
        robot = sixr.Robot.builtin(name)
        lo, hi = np.maximum(robot.lower, -np.pi), np.minimum(robot.upper, np.pi)
        Q = rng.uniform(lo, hi, (25 * n, 6))
        T = robot.fk(Q)
        far = robot.fk(rng.uniform(-np.pi, np.pi, (25 * n, 6)))
        far[:, :3, 3] *= 3.0
        far = far[robot.ik(far).count == 0]
        for solver in robot.solvers:
            sol = robot.ik(T, solver, approximate=True)  # type: ignore[arg-type]
            d = np.abs(sc.wrap(sol.q - Q[:, None])).max(-1)
            hit = (np.where(sol.valid & ~sol.approximate, d, np.inf) < 1e-8).any(-1)
            mislabel = (sol.status == Status.APPROXIMATE) | ~hit
            fa = robot.ik(far, solver, approximate=True)  # type: ignore[arg-type]
            no_approx = (fa.status != Status.APPROXIMATE) | (fa.count == 0)
            approx_rows.append(
                (name, solver, len(Q), int(mislabel.sum()), len(far), int(no_approx.sum()))
            )
    return rows, approx_rows


def table(title: str, header: list[str], body: list[list[object]]) -> str:
    w = [max(len(str(x)) for x in col) for col in zip(header, *body, strict=True)]
    line = lambda r: "  ".join(str(x).ljust(k) for x, k in zip(r, w, strict=True))  # noqa: E731
    return "\n".join(
        [f"\n## {title}", line(header), line(["-" * k for k in w])] + [line(r) for r in body]
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=4, help="points per singular family (each at 6 δ)")
    ap.add_argument("--seed", type=int, default=16)
    ap.add_argument("--quick", action="store_true", help="n = 1, no subprocess cases")
    args = ap.parse_args()
    n = 1 if args.quick else args.n
    t0 = time.perf_counter()
    print(f"# sixr issue 16 survey — {machine()}; n = {n} per family, seed {args.seed}")
    rows, approx_rows = singular_sets(n, args.seed)

    # Items 1–3 and the cross-checks, by kind of failure.
    kinds = sc.KINDS
    per_item = {
        "1 UNREACHABLE for a pose made by fk (no q_ref / q_ref = q)": (
            "unreachable",
            "unreachable_ref",
        ),
        "2 q's branch missing while solutions are returned (no q_ref / q_ref = q)": (
            "missing",
            "missing_ref",
        ),
        "2 singular flag or status wrong for q's slot": ("flag",),
        "2 exact solution of the other solver missing": ("lost",),
        "3 ik_nearest(fk(q), q) ≠ q, q inside the limits": ("nearest",),
        "4 approximate=True on poses made by fk: APPROXIMATE/UNREACHABLE or q lost": ("approx",),
        "- a valid slot whose residual is not exact": ("residual",),
    }
    body = []
    for label, ks in per_item.items():
        tried = sum(
            int(o.nearest_tried.sum()) if ks == ("nearest",) else len(ds) for *_, ds, o in rows
        )
        fails = [sum(int(getattr(o, k).sum()) for *_, ds, o in rows) for k in ks]
        body.append([label, tried, " / ".join(str(f) for f in fails)])
    print(
        table(
            "Items 1–4 on poses at and near singular sets (all arms, all solvers)",
            ["class", "poses tried", "failed"],
            body,
        )
    )

    # By arm class and solver.
    agg: dict[tuple[str, str], dict[str, int]] = defaultdict(lambda: defaultdict(int))
    for name, _klass, _fam, _kind, solver, ds, o in rows:
        c = agg[(name, solver)]
        c["tried"] += len(ds)
        for k in kinds:
            c[k] += int(getattr(o, k).sum())
    body = [[a, s, c["tried"], *[c[k] for k in kinds]] for (a, s), c in agg.items()]
    print(
        table(
            "By arm and solver (poses at and near singular sets)",
            ["arm", "solver", "tried", *kinds],
            body,
        )
    )

    # By distance from the singular set (singular families only).
    byd: dict[tuple[str, float], dict[str, int]] = defaultdict(lambda: defaultdict(int))
    for _name, _klass, _fam, kind, solver, ds, o in rows:
        if kind == "regular":
            continue
        for d in sc.DELTAS:
            m = ds == d
            c = byd[(solver, d)]
            c["tried"] += int(m.sum())
            for k in kinds:
                c[k] += int(getattr(o, k)[m].sum())
    body = [[s, f"{d:g}", c["tried"], *[c[k] for k in kinds]] for (s, d), c in sorted(byd.items())]
    print(
        table(
            "By solver and distance δ from the set (singular families only)",
            ["solver", "δ", "tried", *kinds],
            body,
        )
    )

    # By family kind.
    byk: dict[tuple[str, str], dict[str, int]] = defaultdict(lambda: defaultdict(int))
    for _name, klass, fam, _kind, solver, ds, o in rows:
        c = byk[(f"{klass}: {fam}", solver)]
        c["tried"] += len(ds)
        for k in kinds:
            c[k] += int(getattr(o, k).sum())
    body = [
        [f, s, c["tried"], *[c[k] for k in kinds]]
        for (f, s), c in sorted(byk.items())
        if any(c[k] for k in kinds)
    ]
    print(table("Families with failures", ["arm class: family", "solver", "tried", *kinds], body))

    body = [[a, s, t1, f1, t2, f2] for a, s, t1, f1, t2, f2 in approx_rows]
    print(
        table(
            "Item 4: approximate=True on random poses",
            [
                "robot",
                "solver",
                "reachable tried",
                "APPROXIMATE or q lost",
                "out of reach tried",
                "not APPROXIMATE",
            ],
            body,
        )
    )

    # Item 5.
    body = []
    for label, spec in sc.DEGENERATE.items():
        try:
            robot = sixr.Robot.from_dh(**spec)
        except ValueError as e:
            body.append([label, "refused", 0, 0, str(e)[:60]])
            continue
        Q = np.random.default_rng(args.seed).uniform(-np.pi, np.pi, (12 * n, 6))
        for solver, problems in sc.degenerate_problems(robot, Q).items():
            body.append([label, solver, len(Q), len(problems), ""])
    print(
        table(
            "Item 5: degenerate arms (poses made by fk)",
            ["arm", "solver", "tried", "failed", "refused with"],
            body,
        )
    )

    # Items 6, 7 and the error messages; 8–10 (subprocesses).
    groups = [("6 scale and placement", hc.scale_cases(n=50 * n, seed=args.seed))]
    groups.append(("7 trajectories at extreme durations", hc.traj_cases()))
    groups.append(("errors that name the argument", hc.error_cases()))
    if not args.quick:
        groups.append(("8–10 hangs and panics", hc.slow_cases()))
    body = []
    details = []
    for label, cases in groups:
        by_item: dict[str, list[int]] = defaultdict(lambda: [0, 0])
        for c in cases:
            problem = c.run()
            by_item[c.item][0] += 1
            if problem:
                by_item[c.item][1] += 1
                details.append(f"  [{c.item}] {c.name}: {problem}")
        for item, (tried, failed) in by_item.items():
            body.append([label, item, tried, failed])
    print(
        table(
            "Items 6–10 and error messages (cases)",
            ["class", "item", "cases tried", "failed"],
            body,
        )
    )
    print("\nFailed cases:\n" + "\n".join(details))
    print(f"\n(survey took {time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
