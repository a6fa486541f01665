"""Issue 16: hostile input to every public function.

The rule for every call: a correct result — checked against the numpy reference, FK,
or the documented closed forms — or a ``ValueError``/``TypeError`` whose message
names the user's argument (``hostile_cases.refused_well``); never a hang, a panic
(``pyo3_runtime.PanicException``, a ``BaseException``), or a wrong result.

Hypothesis generates shapes, dtypes, NaN/inf, subnormal and extreme magnitudes and
degenerate robots (profile ``ci``: fixed seed; ``HYPOTHESIS_PROFILE=thorough`` for
more). Calls that could hang run under a watchdog thread (a hang fails the test;
later calls of the same kind are not retried). The explicit cases of items 6–10 and
of the issue's list of error messages are in ``hostile_cases``.
"""

from __future__ import annotations

import pickle
import threading
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from hypothesis import Phase, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import hostile_cases as hc
import sixr
from sixr import reference

# ------------------------------------------------------------------- strategies
EXTREME = [0.0, -0.0, 5e-324, -5e-324, 1e-300, 1e-154, 1e154, 1e300, 1e308, -1e308]
ANY_FLOAT = st.floats(allow_nan=True, allow_infinity=True, width=64) | st.sampled_from(EXTREME)
FINITE = st.floats(-1e6, 1e6, allow_nan=False) | st.sampled_from([0.0, 1e-300, -1e-300, 1e300])
ROBOTS = [sixr.Robot.builtin(n) for n in sixr.BUILTIN_MODELS]
NO_SHRINK = (Phase.explicit, Phase.reuse, Phase.generate)


def values(shapes: list[tuple[int, ...]], elements: st.SearchStrategy[float] = ANY_FLOAT) -> Any:
    """Arrays of the shapes (float64, float32, int64 or complex), lists, or junk."""
    shape = st.sampled_from(shapes)
    return st.one_of(
        shape.flatmap(lambda s: arrays(np.float64, s, elements=elements)),
        shape.flatmap(lambda s: arrays(np.float32, s, elements=st.floats(-1e6, 1e6, width=32))),
        shape.flatmap(lambda s: arrays(np.int64, s, elements=st.integers(-5, 5))),
        shape.flatmap(
            lambda s: arrays(np.complex128, s, elements=st.complex_numbers(max_magnitude=2))
        ),
        st.lists(elements, min_size=0, max_size=8),
        st.sampled_from([None, "abc", b"x", object()]),
    )


def six(elements: st.SearchStrategy[float] = ANY_FLOAT) -> Any:
    """Six values per joint — often well-formed (finite, extreme or not), else junk."""
    good = arrays(np.float64, (6,), elements=st.floats(-3, 3) | st.sampled_from(EXTREME[:8]))
    return good | values([(6,), (6,), (5,), (7,), (), (2, 6), (0,)], elements)


# --------------------------------------------------------------------- watchdog
class Hang(AssertionError):
    """A call did not return within its time limit."""


_HUNG: dict[str, str] = {}


def bounded(what: str, fn: Callable[[], Any], timeout: float = 20.0) -> Any:
    """``fn()`` in a daemon thread; :class:`Hang` if it has not returned after
    ``timeout`` s (the thread is left running; later ``what`` calls fail at once)."""
    if what in _HUNG:
        raise Hang(f"{what}: an earlier call hung ({_HUNG[what]}); not retried")
    box: dict[str, Any] = {}

    def target() -> None:
        try:
            box["out"] = fn()
        except BaseException as e:
            box["err"] = e

    t = threading.Thread(target=target, daemon=True)
    t.start()
    t.join(timeout)
    if t.is_alive():
        _HUNG[what] = repr(fn)[:200]
        raise Hang(f"{what} did not return within {timeout:g} s")
    if "err" in box:
        raise box["err"]
    return box["out"]


def ok(call: Callable[[], Any], names: str, check: Callable[[Any], str | None]) -> None:
    """Asserts the rule of the module docs for one call."""
    problem = hc.attempt(call, names, check)
    assert problem is None, problem


def _finite_rows(x: Any) -> bool:
    try:
        a = np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        return False
    return bool(np.isfinite(a).all())


# ------------------------------------------------------------------------ robots
ROBOT_ARGS = r"\b(alpha|a|d|offset|lower|upper|vmax|amax|base|tool|convention|name)\b"


def _check_robot(r: sixr.Robot) -> str | None:
    """A built robot: finite positive scale; FK equal to the reference; IK of two of
    its own poses returns (watchdog) with every valid slot an exact solution."""
    if not (np.isfinite(r.scale) and r.scale > 0):
        return f"accepted a robot with scale {r.scale}"
    q = np.random.default_rng(0).uniform(-3, 3, (2, 6))
    T = r.fk(q)
    ref = reference.fk(r, q)
    if not np.isfinite(T).all():
        return "FK of a valid robot is not finite"
    if np.abs(T - ref).max() > 1e-9 * max(1.0, r.scale):
        return f"FK differs from the reference by {np.abs(T - ref).max():.3g}"
    for solver in r.solvers:
        sol = bounded(f"ik[{solver}] of a fuzzed robot", lambda s=solver: r.ik(T, s), 20.0)
        i, k = np.nonzero(sol.valid)
        res = reference.residual(r, T[i], sol.q[i, k])
        if (res > 1e-10 * r.scale * (1 + 1e-9)).any():
            return f"[{solver}] valid slot with residual {res.max():.3g} (L = {r.scale:.3g})"
    return None


@settings(phases=NO_SHRINK)
@given(
    alpha=six(),
    a=six(),
    d=six(),
    offset=st.none() | six(),
    convention=st.sampled_from(["modified", "standard", "craig", "", 3]),
)
def test_from_dh_fuzzed_tables(alpha: Any, a: Any, d: Any, offset: Any, convention: Any) -> None:
    ok(
        lambda: sixr.Robot.from_dh(alpha, a, d, offset, convention=convention),
        ROBOT_ARGS,
        _check_robot,
    )


@settings(phases=NO_SHRINK)
@given(
    scale=st.sampled_from([1e-300, 1e-150, 1e-100, 1e-30, 1e30, 1e100, 1e150, 1e300]),
    kind=st.sampled_from(["general", "spherical", "parallel"]),
    seed=st.integers(0, 2**32 - 1),
)
def test_extreme_scales_give_exact_answers(scale: float, kind: str, seed: int) -> None:
    """Every length × 1e±30 … 1e±300: refused (naming the lengths) or exact — and the
    generating q comes back (item 6)."""
    rng = np.random.default_rng(seed)
    alpha = rng.uniform(0.3, 2.8, 6) * rng.choice([-1, 1], 6)
    a, d = rng.uniform(0.1, 1, 6), rng.uniform(0.1, 1, 6)
    if kind == "spherical":
        a[4] = a[5] = d[4] = 0.0
    elif kind == "parallel":
        alpha[2] = alpha[3] = 0.0
        a[5] = 0.0

    def check(r: sixr.Robot) -> str | None:
        bad = _check_robot(r)
        if bad:
            return bad
        Q = rng.uniform(-3, 3, (8, 6))
        tried, lost = bounded("ik of a scaled robot", lambda: hc.generating_found(r, Q, r.solver))
        return f"{lost} of {tried} generating q lost ({r.solver})" if lost else None

    ok(lambda: sixr.Robot.from_dh(alpha, a * scale, d * scale), r"\b(a|d)\b", check)


@given(
    lower=st.none() | six(FINITE),
    upper=st.none() | six(FINITE),
    vmax=st.none() | six(),
    amax=st.none() | six(),
)
def test_from_dh_fuzzed_limits(lower: Any, upper: Any, vmax: Any, amax: Any) -> None:
    def check(r: sixr.Robot) -> str | None:
        lo, hi = r.lower, r.upper
        if not (lo <= hi).all():
            return f"accepted lower {lo} > upper {hi}"
        for given_, got in ((lower, lo), (upper, hi)):
            if given_ is not None and np.asarray(given_, float).shape == ():
                if not np.all(got == float(given_)):
                    return f"scalar limit {given_} not broadcast: {got}"
        return None

    ok(
        lambda: sixr.Robot.from_dh(
            [0.3] * 6, [0.5] * 6, [0.2] * 6, lower=lower, upper=upper, vmax=vmax, amax=amax
        ),
        ROBOT_ARGS,
        check,
    )


@given(base=values([(4, 4), (4, 4), (3, 3), (16,), (4, 4, 1)]), tool=values([(4, 4), (3, 4)]))
def test_from_dh_fuzzed_base_and_tool(base: Any, tool: Any) -> None:
    ok(
        lambda: sixr.Robot.from_dh([0.3] * 6, [0.5] * 6, [0.2] * 6, base=base, tool=tool),
        ROBOT_ARGS,
        _check_robot,
    )


@given(name=st.text(max_size=12) | st.sampled_from(list(sixr.BUILTIN_MODELS)) | st.integers())
def test_builtin_names(name: Any) -> None:
    def check(r: sixr.Robot) -> str | None:
        return None if name in sixr.BUILTIN_MODELS else f"accepted builtin {name!r}"

    ok(lambda: sixr.Robot.builtin(name), r"seed|name|model|builtin", check)


# --------------------------------------------------------------- fk / jacobian
JOINT_SHAPES = [(6,), (3, 6), (0, 6), (1, 6), (), (5,), (3, 5), (2, 3, 6)]


@given(q=values(JOINT_SHAPES), which=st.integers(0, len(ROBOTS) - 1))
def test_fk_and_jacobian_fuzzed(q: Any, which: int) -> None:
    robot = ROBOTS[which]

    def same_as(ref_fn: Callable[..., Any]) -> Callable[[Any], str | None]:
        def check(out: Any) -> str | None:
            want = ref_fn(robot, np.asarray(q, dtype=float))
            if out.shape != want.shape:
                return f"shape {out.shape}, want {want.shape}"
            err = np.abs(out - want).max(initial=0.0)
            return None if err <= 1e-12 * max(1.0, robot.scale) else f"differs by {err:.3g}"

        return check

    ok(lambda: robot.fk(q), r"\bq\b", same_as(reference.fk))
    ok(lambda: robot.jacobian(q), r"\bq\b", same_as(reference.jacobian))


# ------------------------------------------------------------------------- ik
POSE_SHAPES = [(4, 4), (3, 4, 4), (0, 4, 4), (4, 3), (16,), (2, 4, 4, 1)]


def _check_solutions(robot: sixr.Robot, T: Any) -> Callable[[Any], str | None]:
    def check(sol: sixr.IKSolutions) -> str | None:
        Ts = np.asarray(T, dtype=float).reshape(-1, 4, 4)
        k = sol.q.shape[-2]  # not -1 in reshape: ambiguous for N = 0 poses
        q = sol.q.reshape(Ts.shape[0], k, 6)
        valid = sol.valid.reshape(Ts.shape[0], k)
        approx = sol.approximate.reshape(valid.shape)
        res = sol.residual.reshape(valid.shape)
        i, k = np.nonzero(valid)
        r = reference.residual(robot, Ts[i], q[i, k])
        L = robot.scale
        exact = ~approx[i, k]
        if (r[exact] > 1e-10 * L * (1 + 1e-9)).any():
            return f"valid slot with reference residual {r[exact].max():.3g}"
        if (np.abs(r - res[i, k]) > 1e-9 * L + 1e-9 * r).any():
            return "reported residual differs from the reference's"
        count = np.asarray(sol.count).reshape(-1)
        if (count != valid.sum(-1)).any():
            return "count is not the number of valid slots"
        return None

    return check


@settings(phases=NO_SHRINK)
@given(
    T=values(POSE_SHAPES, st.floats(-2, 2) | st.sampled_from(EXTREME)),
    which=st.integers(0, len(ROBOTS) - 1),
    solver=st.sampled_from(["auto", "spherical", "parallel", "general", "magic"]),
    approximate=st.booleans(),
    max_deviation=st.none() | ANY_FLOAT,
    polish=st.booleans(),
)
def test_ik_fuzzed_poses_and_options(
    T: Any, which: int, solver: str, approximate: bool, max_deviation: Any, polish: bool
) -> None:
    robot = ROBOTS[which]

    def call() -> Any:
        return bounded(
            f"ik[{solver}]",
            lambda: robot.ik(
                T, solver, approximate=approximate, max_deviation=max_deviation, polish=polish
            ),  # type: ignore[arg-type]
        )

    ok(call, r"\b(T|solver|max_deviation)\b", _check_solutions(robot, T))


@given(
    q_ref=values([(6,), (3, 6), (1, 6), (2, 6), (5,), ()]),
    which=st.integers(0, len(ROBOTS) - 1),
)
def test_ik_and_nearest_fuzzed_references(q_ref: Any, which: int) -> None:
    robot = ROBOTS[which]
    q = np.random.default_rng(1).uniform(-2, 2, (3, 6))
    T = robot.fk(q)
    ok(lambda: robot.ik(T, q_ref=q_ref), r"\bq_ref\b", _check_solutions(robot, T))

    def nearest(out: Any) -> str | None:
        rows = np.asarray(out).reshape(-1, 6)
        good = np.isfinite(rows).all(-1)
        r = reference.residual(robot, T[good], rows[good])
        if (r > 1e-10 * robot.scale * (1 + 1e-9)).any():
            return f"ik_nearest row with residual {r.max():.3g}"
        if not ((rows[good] >= robot.lower) & (rows[good] <= robot.upper)).all():
            return "ik_nearest row outside the joint limits"
        return None

    ok(lambda: robot.ik_nearest(T, q_ref), r"\bq_ref\b", nearest)


@given(
    weights=st.none() | six(),
    vmax=st.none() | six(),
    criterion=st.sampled_from(["distance", "time", "fastest"]),
    limits=st.booleans(),
    sequential=st.booleans(),
)
def test_select_fuzzed_criteria(
    weights: Any, vmax: Any, criterion: Any, limits: bool, sequential: bool
) -> None:
    robot = sixr.Robot.puma560()
    q = np.random.default_rng(2).uniform(-2, 2, (4, 6))
    T = robot.fk(q)
    sol = robot.ik(T)

    def check(sel: sixr.Selection) -> str | None:
        good = sel.slot >= 0
        if not np.allclose(sixr.reference.fk(robot, sel.q[good]), T[good], atol=1e-9 * robot.scale):
            return "selected joint vector does not reach its pose"
        cost = sel.cost[good]
        if not (np.isfinite(cost) & (cost >= 0)).all():
            return f"cost {cost}"
        return None

    ok(
        lambda: robot.select(
            sol,
            q[0],
            weights,
            criterion=criterion,
            vmax=vmax,
            limits=limits,
            sequential=sequential,
        ),  # type: ignore[arg-type]
        r"\b(weights|vmax|criterion|q_ref)\b",
        check,
    )


@given(q=values([(6,), (6,), (2, 6), (5,)], ANY_FLOAT), limits=st.booleans())
def test_equivalents_fuzzed(q: Any, limits: bool) -> None:
    robot = sixr.Robot.irb2400()  # joint 6 spans ±400°: several equivalents

    def check(out: Any) -> str | None:
        v = np.asarray(q, dtype=float)
        d = (out - v) / (2 * np.pi)
        if not np.allclose(d, np.round(d), atol=1e-9):
            return "an 'equivalent' differs from q by a non-multiple of 2π"
        if limits and not ((out >= robot.lower) & (out <= robot.upper)).all():
            return "an equivalent outside the limits"
        return None

    ok(lambda: robot.equivalents(q, limits=limits), r"\bq\b", check)


def test_pickle_round_trip_of_fuzzed_robot() -> None:
    r = sixr.Robot.from_dh([0.1, 1e-300, -3.0, 2.0, 0.0, 1.0], [1e-9, 2, 0, 1e9, 3, 0], [0] * 6)
    clone = pickle.loads(pickle.dumps(r))
    q = np.random.default_rng(0).uniform(-3, 3, (5, 6))
    np.testing.assert_array_equal(clone.fk(q), r.fk(q))


# ---------------------------------------------------------------- trajectories
TRAJ_ARGS = r"\b(q0|qf|duration|blend|switch|v0|vf|a0|af|points|times|degree|velocities|bc)\b"


def _ends(q0: Any, qf: Any) -> Callable[[Any], str | None]:
    """Starts at q0 and ends at qf (1e-9 relative to the move and the values)."""

    def check(tr: Any) -> str | None:
        a = np.atleast_1d(np.asarray(q0, float))
        b = np.atleast_1d(np.asarray(qf, float))
        tol = 1e-9 * np.maximum(np.abs(b - a), 1e-300) + 4e-16 * np.maximum(np.abs(a), np.abs(b))
        s = tr.sample(np.array([0.0, tr.duration]))
        if not (np.abs(s.q[0] - a) <= tol).all() or not (np.abs(s.q[1] - b) <= tol).all():
            return f"runs {s.q[0]} → {s.q[1]}, want {a} → {b}"
        mid = tr.sample(np.linspace(0, tr.duration, 7))
        if not np.isfinite(mid.q).all():
            return "non-finite positions"
        return None

    return check


PTP = ["cubic", "quintic", "lspb", "bspline_move", "hybrid"]


@given(
    method=st.sampled_from(PTP),
    q0=values([(), (3,), (2,)], FINITE | ANY_FLOAT),
    qf=values([(), (3,)], FINITE | ANY_FLOAT),
    duration=ANY_FLOAT | st.sampled_from([-1.0, 0.0, "2", None]),
)
def test_point_to_point_fuzzed(method: str, q0: Any, qf: Any, duration: Any) -> None:
    make = getattr(sixr.traj, method)
    # A move is built and runs q0 → qf, or it is refused naming its argument (moves
    # too small for their duration included: their coefficients would be subnormal).
    problem = hc.attempt(lambda: make(q0, qf, duration), TRAJ_ARGS, _ends(q0, qf))
    assert problem is None, problem


@given(
    method=st.sampled_from(["lspb", "bspline_move", "hybrid"]),
    frac=ANY_FLOAT | st.sampled_from([0.5, 1 / 3, 1.0, 0.0, -0.1]),
)
def test_blend_and_switch_fuzzed(method: str, frac: Any) -> None:
    make = getattr(sixr.traj, method)
    problem = hc.attempt(lambda: make(0.0, 1.0, 2.0, blend=frac), TRAJ_ARGS, _ends(0.0, 1.0))
    assert problem is None, f"blend={frac!r}: {problem}"
    if method == "hybrid":
        problem = hc.attempt(lambda: make(0.0, 1.0, 2.0, switch=frac), TRAJ_ARGS, _ends(0.0, 1.0))
        assert problem is None, f"switch={frac!r}: {problem}"


def _through(points: Any, times: Any) -> Callable[[Any], str | None]:
    def check(tr: Any) -> str | None:
        p = np.asarray(points, float).reshape(len(np.asarray(times)), -1)
        s = tr.sample(np.asarray(times, float)).q
        # Rounding is relative to the size of the curve, which can exceed the points'
        # (a continuous spline through [0, 1.75, 0] at [0, 1e-5, 63] s leaves point 1
        # at 1.75e5 rad/s and rises to ~1e6 rad): ε times its polynomial terms.
        t = np.linspace(0.0, float(np.asarray(times, float)[-1]), 257)
        curve = np.abs(tr.sample(t).q).max(initial=0.0)
        scale = max(np.abs(p).max(initial=0.0) + np.abs(np.diff(p, axis=0)).max(initial=0.0), curve)
        err = np.abs(s - p).max(initial=0.0)
        return None if err <= 1e-9 * max(scale, 1e-300) else f"misses a point by {err:.3g}"

    return check


@given(
    points=values([(3,), (4, 2), (1,), (3, 0)], FINITE | ANY_FLOAT),
    times=values([(3,), (4,)], st.floats(0, 1e6) | st.sampled_from(EXTREME)),
    method=st.sampled_from(["heuristic", "continuous", "bspline3", "bspline5", "via_lspb"]),
)
def test_via_point_constructors_fuzzed(points: Any, times: Any, method: str) -> None:
    tj = sixr.traj
    if method in ("heuristic", "continuous"):
        make = lambda: tj.via_cubic(points, times, method)  # noqa: E731
    elif method == "via_lspb":
        make = lambda: tj.via_lspb(points, times)  # noqa: E731
    else:
        make = lambda: tj.bspline(points, times, int(method[-1]))  # noqa: E731
    check = (lambda tr: None) if method == "via_lspb" else _through(points, times)
    ok(make, TRAJ_ARGS, check)


@given(
    t=values([(), (5,), (0,), (2, 2)], ANY_FLOAT),
    method=st.sampled_from(PTP),
)
def test_sample_fuzzed_times(t: Any, method: str) -> None:
    tr = getattr(sixr.traj, method)([0.0, 1.0], [2.0, -1.0], 3.0)

    def check(s: Any) -> str | None:
        tt = np.clip(np.asarray(t, float), 0, 3.0)
        want = sixr.traj.cubic if method == "cubic" else None
        if want is not None:
            ref = reference.traj.cubic([0.0, 1.0], [2.0, -1.0], 3.0).sample(np.atleast_1d(tt))
            if not np.allclose(np.atleast_2d(s.q), ref.q, atol=1e-12):
                return "cubic samples differ from the reference"
        return None if np.isfinite(s.q).all() else "non-finite samples"

    ok(lambda: tr.sample(t), r"\bt\b", check)


@given(
    vmax=st.none() | values([(), (2,), (3,)], ANY_FLOAT),
    amax=st.none() | values([(), (2,)], ANY_FLOAT),
    jmax=st.none() | values([(), (2,)], ANY_FLOAT),
    method=st.sampled_from(PTP),
)
def test_scaled_fuzzed_limits(vmax: Any, amax: Any, jmax: Any, method: str) -> None:
    tr = getattr(sixr.traj, method)([0.0, 1.0], [2.0, -1.0], 3.0)

    def check(new: Any) -> str | None:
        bad = _ends([0.0, 1.0], [2.0, -1.0])(new)
        if bad:
            return bad
        peaks = new.peaks()[0]
        for row, lim in zip(peaks, (vmax, amax, jmax), strict=True):
            if lim is None:
                continue
            lv = np.broadcast_to(np.asarray(lim, float), (2,))
            if (row > lv * (1 + 1e-9)).any():
                return f"peak {row} over the limit {lv}"
        return None

    ok(lambda: tr.scaled(vmax=vmax, amax=amax, jmax=jmax), r"\b(vmax|amax|jmax|limits)\b", check)


@given(
    breaks=values([(3,), (2,), (1,), (3, 1)], st.floats(0, 10) | st.sampled_from(EXTREME)),
    coefs=values([(2, 1, 4), (1, 1, 4), (2, 2, 9), (2, 1)], ANY_FLOAT),
)
def test_from_pieces_fuzzed(breaks: Any, coefs: Any) -> None:
    def check(tr: Any) -> str | None:
        s = tr.sample(np.asarray(breaks, float)[:1])
        return None if np.isfinite(s.q).all() else "non-finite samples"

    ok(
        lambda: sixr.traj.Trajectory.from_pieces(breaks, coefs),
        r"\b(breakpoints|coefficients)\b",
        check,
    )


# ------------------------------------------------------------ explicit issue cases
SCALE = hc.scale_cases(n=100)
TRAJ = hc.traj_cases()
ERRORS = hc.error_cases()
SLOW = hc.slow_cases()


@pytest.mark.parametrize("case", SCALE, ids=[c.name for c in SCALE])
def test_scale_and_placement(case: hc.Case) -> None:
    """Item 6: base 10^6·L away, tool offset 10^6·L, lengths × 1e80 / 1e-100."""
    problem = case.run()
    assert problem is None, problem


@pytest.mark.parametrize("case", TRAJ, ids=[c.name for c in TRAJ])
def test_trajectories_at_extreme_durations(case: hc.Case) -> None:
    """Item 7."""
    problem = case.run()
    assert problem is None, problem


@pytest.mark.parametrize("case", ERRORS, ids=[c.name for c in ERRORS])
def test_error_messages_name_the_argument(case: hc.Case) -> None:
    """The issue's list of messages."""
    problem = case.run()
    assert problem is None, problem


@pytest.mark.parametrize("case", SLOW, ids=[c.name for c in SLOW])
def test_no_hang_and_no_panic(case: hc.Case) -> None:
    """Items 8–10, each in a subprocess with a time limit."""
    problem = case.run()
    assert problem is None, problem
