"""The cases of issue 16 items 6–10 and of its error-message list, each with its check.

Shared by ``tests/test_fuzz_public.py`` (which asserts that every case passes) and
``benches/singular_survey.py`` (which counts the failures). A case passes when the
call gives a correct result, or refuses with a ``ValueError``/``TypeError`` whose
message names the user's argument; it fails on a wrong result, another exception
(``pyo3_runtime.PanicException`` is a ``BaseException``), a message that names no
argument ("internal error", "please report", Rust debug output, numpy internals), a
hang, or a traceback from the CLI. Calls that can hang run in a subprocess with a
time limit.
"""

from __future__ import annotations

import dataclasses
import os
import re
import signal
import subprocess
import sys
import tempfile
import textwrap
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

import sixr
from sixr import reference

FloatArray = npt.NDArray[np.float64]

#: Phrases that show a message does not speak to the user about their argument.
UNHELPFUL = re.compile(
    r"internal error|please report|Some\(|arange|cannot compute length|"
    r"already borrowed|ThreadPoolBuildError|panicked",
)


@dataclasses.dataclass(frozen=True)
class Case:
    """One hostile call: ``run()`` returns None when it passes, else why it failed."""

    item: str
    name: str
    run: Callable[[], str | None]


def refused_well(e: BaseException, names: str) -> str | None:
    """None when ``e`` is a ValueError/TypeError whose message matches the regex
    ``names`` (the argument) and has no unhelpful phrase; else the problem."""
    msg = str(e)
    if not isinstance(e, (ValueError, TypeError)):
        return f"{type(e).__module__}.{type(e).__name__}: {msg[:160]}"
    if UNHELPFUL.search(msg):
        return f"unhelpful message: {msg[:160]!r}"
    if not re.search(names, msg):
        return f"message does not name {names!r}: {msg[:160]!r}"
    return None


def attempt(call: Callable[[], Any], names: str, check: Callable[[Any], str | None]) -> str | None:
    """Runs ``call``: a result must pass ``check``; an exception must be
    :func:`refused_well` with ``names``."""
    try:
        out = call()
    except BaseException as e:
        if isinstance(e, (KeyboardInterrupt, SystemExit)):
            raise
        return refused_well(e, names)
    return check(out)


# ------------------------------------------------------------------ scale (item 6)
def _translation(x: float, y: float, z: float) -> FloatArray:
    T = np.eye(4)
    T[:3, 3] = (x, y, z)
    return T


def _wrap(x: npt.ArrayLike) -> FloatArray:
    return np.asarray(-(np.remainder(-np.asarray(x) + np.pi, 2 * np.pi) - np.pi), dtype=float)


def generating_found(
    robot: sixr.Robot, Q: FloatArray, solver: str, arm: sixr.Robot | None = None
) -> tuple[int, int]:
    """(poses, poses whose generating q is not among the valid solutions) for
    ``ik(fk(Q))``: within 1e-6 rad, or within what the input's own rounding allows.

    A pose T = fk(q) whose position is far from the origin (a base or a tool 1e6·L
    away) carries its flange pose only to e ≈ 4ε(|p_T| + |p_base| + |p_tool|)/L
    (relative to the arm's length L: FK rounds it there, and the solver's
    base⁻¹·T·tool⁻¹ again), so q itself is determined only to e/σ_min(J̃(q)), J̃ the
    flange Jacobian of ``arm`` (the same robot without base and tool) with its
    position rows over L. The tolerance is max(1e-6, 8·e/σ_min)."""
    T = robot.fk(Q)
    sol = robot.ik(T, solver)  # type: ignore[arg-type]
    d = np.abs(_wrap(sol.q - Q[:, None])).max(-1)
    tol = np.full(Q.shape[0], 1e-6)
    if arm is not None:
        L = arm.scale
        far = np.linalg.norm(T[:, :3, 3], axis=-1)
        far = far + np.linalg.norm(robot.base[:3, 3]) + np.linalg.norm(robot.tool[:3, 3])
        e = 4 * np.finfo(float).eps * far / L
        J = reference.jacobian(arm, Q).copy()
        J[:, :3] /= L
        smin = np.linalg.svd(J, compute_uv=False)[:, -1]
        tol = np.maximum(tol, 8 * e / np.maximum(smin, 1e-300))
    hit = (np.where(sol.valid, d, np.inf) <= tol[:, None]).any(-1)
    return Q.shape[0], int((~hit).sum())


def scale_variants(name: str) -> list[tuple[str, dict[str, Any]]]:
    """Item 6: the built-in ``name`` with its base 10^6·L from the origin, a tool
    offset of 10^6·L, and every length scaled by 1e80 and by 1e-100."""
    r = sixr.Robot.builtin(name)
    spec = r.spec()
    L = r.scale
    out: list[tuple[str, dict[str, Any]]] = []
    out.append(("base 1e6·L away", {**spec, "base": _translation(1e6 * L, -0.5e6 * L, 0.3e6 * L)}))
    out.append(("tool offset 1e6·L", {**spec, "tool": _translation(0.0, 0.0, 1e6 * L)}))
    for k in (1e80, 1e-100):
        out.append((f"lengths × {k:g}", {**spec, "a": spec["a"] * k, "d": spec["d"] * k}))
    return out


def scale_cases(n: int = 200, seed: int = 6) -> list[Case]:
    """One case per (built-in, variant, solver): every generating q comes back, or
    the robot is refused at construction with a message naming a parameter."""
    cases = []
    for name in sixr.BUILTIN_MODELS:
        for label, spec in scale_variants(name):
            try:
                robot = sixr.Robot.from_dh(**spec)
            except ValueError as e:
                why = refused_well(e, r"`?(a|d|base|tool)`?")
                cases.append(Case("6", f"{name}, {label}: refused", lambda why=why: why))
                continue
            lo = np.maximum(robot.lower, -np.pi)
            hi = np.minimum(robot.upper, np.pi)
            Q = np.random.default_rng(seed).uniform(lo, hi, (n, 6))
            for solver in robot.solvers:

                def run(
                    robot: sixr.Robot = robot,
                    Q: FloatArray = Q,
                    s: str = solver,
                    # The conditioning tolerance only where a far base or tool
                    # makes the input's rounding exceed the arm's own.
                    arm: sixr.Robot | None = sixr.Robot.builtin(name)
                    if label.startswith(("base", "tool"))
                    else None,
                ) -> str | None:
                    tried, lost = generating_found(robot, Q, s, arm)
                    return f"{lost} of {tried} generating q lost" if lost else None

                cases.append(Case("6", f"{name}, {label} [{solver}]", run))
    return cases


# ----------------------------------------------------------- trajectories (item 7)
def _traj_check(
    tr: Any, q0: float, qf: float, peak_v: float | None, vmax: float | None = None
) -> str | None:
    """The trajectory starts at q0, ends at qf (1e-9 relative to |qf − q0|), and its
    exact peak speed is ``peak_v`` (1e-6) and, with ``vmax``, at most vmax·(1 + 1e-9)."""
    d = abs(qf - q0)
    T = tr.duration
    if not np.isfinite(T) or T <= 0:
        return f"duration {T}"
    s0 = tr.sample(np.array([0.0]))
    s1 = tr.sample(np.array([T]))
    if abs(float(s0.q[0, 0]) - q0) > 1e-9 * d or abs(float(s1.q[0, 0]) - qf) > 1e-9 * d:
        return f"ends {float(s0.q[0, 0])!r} → {float(s1.q[0, 0])!r}, want {q0} → {qf}"
    v = float(tr.peaks()[0][0, 0])
    if peak_v is not None and not abs(v - peak_v) <= 1e-6 * peak_v:
        return f"peak speed {v!r}, want {peak_v!r}"
    if vmax is not None and not v <= vmax * (1 + 1e-9):
        return f"peak speed {v!r} over vmax {vmax!r} ({v / vmax:.3g}×)"
    return None


DURATIONS = (1e-300, 1e-200, 1e-100, 1e-30, 1e30, 1e100, 1e103, 1e200, 1e300)


def traj_cases() -> list[Case]:
    """Item 7: each point-to-point constructor at extreme durations (0 → 1 rad, exact
    peak speeds from their documented closed forms), via-point and spline
    constructors with extreme time spans, and time scaling to extreme limits."""
    tj = sixr.traj
    cases = []
    # Documented peak speeds per unit distance and duration.
    ptp: list[tuple[str, Callable[[float], Any], float]] = [
        ("cubic", lambda T: tj.cubic(0.0, 1.0, T), 1.5),
        ("quintic", lambda T: tj.quintic(0.0, 1.0, T), 15 / 8),
        ("lspb", lambda T: tj.lspb(0.0, 1.0, T), 1.5),
        ("bspline_move", lambda T: tj.bspline_move(0.0, 1.0, T), 1 / (1 - 2 * 0.25 / 3)),
        ("hybrid", lambda T: tj.hybrid(0.0, 1.0, T), 1 / (1 - 2 * 0.25 * 1.5 / 3)),
    ]
    for label, make, k in ptp:
        for T in DURATIONS:
            cases.append(
                Case(
                    "7",
                    f"{label}(0, 1, {T:g})",
                    lambda make=make, T=T, k=k: attempt(
                        lambda: make(T), "duration", lambda tr: _traj_check(tr, 0.0, 1.0, k / T)
                    ),
                )
            )
    spans: list[tuple[str, Callable[[FloatArray], Any]]] = [
        ("via_cubic heuristic", lambda t: tj.via_cubic([0.0, 0.4, 1.0], t)),
        ("via_cubic continuous", lambda t: tj.via_cubic([0.0, 0.4, 1.0], t, "continuous")),
        ("via_lspb", lambda t: tj.via_lspb([0.0, 0.4, 1.0], t)),
        ("bspline interp 3", lambda t: tj.bspline([0.0, 0.4, 1.0], t, 3)),
        ("bspline interp 5", lambda t: tj.bspline([0.0, 0.4, 1.0], t, 5)),
    ]
    for label, make in spans:
        for T in DURATIONS:
            t = np.array([0.0, 0.5 * T, T])
            cases.append(
                Case(
                    "7",
                    f"{label} over {T:g} s",
                    lambda make=make, t=t: attempt(
                        lambda: make(t), "times", lambda tr: _traj_check(tr, 0.0, 1.0, None)
                    ),
                )
            )
    for vmax in (1e-100, 1e-30, 1e30, 1e100):
        for label, make, _k in ptp:
            cases.append(
                Case(
                    "7",
                    f"{label}(0, 1, 1).scaled(vmax={vmax:g})",
                    lambda make=make, vmax=vmax: attempt(
                        lambda: make(1.0).scaled(vmax=[vmax]),
                        "vmax",
                        lambda tr: _traj_check(tr, 0.0, 1.0, vmax, vmax),
                    ),
                )
            )
    return cases


# --------------------------------------------------------- subprocess-run cases
def run_python(code: str, timeout: float, env: dict[str, str] | None = None) -> tuple[str, str]:
    """Runs ``code`` in a fresh interpreter: ('ok' | 'timeout' | 'rc=N', output).
    On timeout the whole process group is killed."""
    full_env = {**os.environ, **(env or {})}
    p = subprocess.Popen(
        [sys.executable, "-c", textwrap.dedent(code)],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        env=full_env,
        start_new_session=True,
    )
    try:
        out, _ = p.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)
        out, _ = p.communicate()
        return "timeout", out
    return ("ok" if p.returncode == 0 else f"rc={p.returncode}"), out


FORK_CODE = """
    import multiprocessing as mp, numpy as np, sixr
    robot = sixr.Robot.puma560()
    Q = np.random.default_rng(0).uniform(-3, 3, (20000, 6))   # over the parallel threshold
    want = robot.fk(Q)                                          # the parent's pool starts
    sol = robot.ik(want[:300])
    def work(k):
        T = robot.fk(Q)
        s = robot.ik(T[:300])
        return bool(np.array_equal(T, want)) and bool(np.array_equal(s.q, sol.q, equal_nan=True))
    if __name__ == "__main__":
        with mp.get_context("fork").Pool(2) as pool:
            print("RESULT", pool.map_async(work, range(4)).get(timeout=__TIMEOUT__))
"""


def fork_case(timeout: float = 8.0) -> Case:
    """Item 8: batch calls in forked ``multiprocessing`` workers after the parent
    used the thread pool: they must return the parent's results."""

    def run() -> str | None:
        status, out = run_python(FORK_CODE.replace("__TIMEOUT__", str(timeout)), timeout + 10)
        if "RESULT [True, True, True, True]" in out:
            return None
        if "TimeoutError" in out or status == "timeout":
            return f"forked workers hung (no answer in {timeout:g} s)"
        return f"{status}: {out[-300:]}"

    return Case("8", "fk/ik in forked multiprocessing workers", run)


HUGE_CODE = """
    import numpy as np, sixr
    try:
        robot = sixr.Robot.from_dh([0.3, -1.1, 0.7, 1.3, -0.6, 0.9], [1e308] * 6, [0.0] * 6)
    except ValueError as e:
        print("REFUSED", e)
        raise SystemExit(0)
    print("ACCEPTED scale", robot.scale, "solver", robot.solver, flush=True)
    for solver in robot.solvers:
        sol = robot.ik(np.eye(4), solver)
        print("RETURNED", solver, int(sol.status), flush=True)
"""


def huge_lengths_case(timeout: float = 5.0) -> Case:
    """Item 9: link lengths of 1e308 (L overflows): refused at construction naming
    the lengths, or every solver returns (a status) within the time limit."""

    def run() -> str | None:
        status, out = run_python(HUGE_CODE, timeout)
        if "REFUSED" in out:
            e = out.split("REFUSED", 1)[1].strip()
            return refused_well(ValueError(e), r"`?(a|d|scale)`?")
        if status == "timeout":
            acc = out.strip().splitlines()[:1]
            return f"ik did not return in {timeout:g} s ({'; '.join(acc)})"
        if "inf" in out.split("ACCEPTED", 1)[-1].split("solver")[0]:
            return f"accepted with robot.scale = inf: {out.strip()[:200]}"
        return None if status == "ok" else f"{status}: {out[-300:]}"

    return Case("9", "link lengths 1e308", run)


INTERRUPT_CODE = """
    import numpy as np, signal, sixr, time
    # A process started with SIGINT ignored (`cmd &` from a non-interactive shell, some
    # CI launchers) inherits SIG_IGN, and Python then keeps it: no Ctrl-C could reach
    # any Python program. What is tested is that sixr raises it between chunks, so the
    # child installs Python's own handler whatever its launcher did.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    robot = sixr.Robot.from_dh([0.3, -1.1, 0.7, 1.3, -0.6, 0.9], [0.2, 0.5, 0.4, 0.3, 0.2, 0.1],
                               [0.1, 0.2, 0.3, 0.2, 0.1, 0.3])
    T = robot.fk(np.random.default_rng(0).uniform(-3, 3, (__N__, 6)))
    robot.ik(T[:64])  # the thread pool is up before the clock starts
    print("START", flush=True)
    t, calls = time.time(), 0
    try:
        # Calls back to back for up to a minute, so that the signal lands inside a
        # batch however fast the machine is (one call takes about a second here).
        while time.time() - t < 60:
            robot.ik(T)
            calls += 1
        print("COMPLETED", calls, time.time() - t, flush=True)
    except KeyboardInterrupt:
        print("INTERRUPTED", calls, time.time() - t, flush=True)
"""


def interrupt_case(n: int = 50_000, after: float = 0.5, within: float = 1.5) -> Case:
    """Item 9: Ctrl-C (SIGINT) during a long general-solver batch raises
    KeyboardInterrupt within ``within`` seconds. The child repeats the batch for up to
    a minute, so the signal arrives during a batch on any machine."""

    def run() -> str | None:
        p = subprocess.Popen(
            [sys.executable, "-c", textwrap.dedent(INTERRUPT_CODE.replace("__N__", str(n)))],
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
            start_new_session=True,
        )
        try:
            assert p.stdout is not None
            first = p.stdout.readline()
            if "START" not in first:
                p.kill()
                return f"did not start: {first!r}"
            time.sleep(after)
            sent = time.time()
            p.send_signal(signal.SIGINT)
            out, _ = p.communicate(timeout=120)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            return "no answer 120 s after SIGINT"
        took = time.time() - sent
        if "INTERRUPTED" in out and took <= within:
            return None
        if "INTERRUPTED" in out:
            return (
                f"KeyboardInterrupt only {took:.1f} s after SIGINT (chunks should be about 0.1 s)"
            )
        return f"no KeyboardInterrupt ({took:.1f} s after SIGINT): {out.strip()[-160:]!r}"

    return Case("9", "KeyboardInterrupt during a long batch", run)


POOL_CODE = """
    import resource, numpy as np, sixr
    resource.setrlimit(resource.RLIMIT_AS, (__LIMIT__, __LIMIT__))
    robot = sixr.Robot.puma560()
    q = np.random.default_rng(0).uniform(-3, 3, (100000, 6))
    try:
        T = robot.fk(q)
        ok = np.allclose(T[:5], sixr.reference.fk(robot, q[:5]))
        print("RESULT", ok)
    except BaseException as e:
        print("RAISED", type(e).__module__, type(e).__name__, e)
"""


def thread_pool_case(limit: int = 1 << 30) -> Case:
    """Item 10: a thread pool that cannot start (RAYON_NUM_THREADS=3000 under a
    1 GiB address-space limit): a correct result (fewer threads) or a normal
    exception — never ``PanicException``."""

    def run() -> str | None:
        code = POOL_CODE.replace("__LIMIT__", str(limit))
        status, out = run_python(code, 60, env={"RAYON_NUM_THREADS": "3000"})
        if "RESULT True" in out:
            return None
        if "RAISED" in out:
            line = out.split("RAISED", 1)[1].strip().splitlines()[0]
            if "PanicException" in line or "BaseException" in line:
                return f"raised {line[:200]}"
            _mod, cls, *_ = line.split()
            return None if cls in ("RuntimeError", "OSError", "MemoryError") else line[:200]
        return f"{status}: {out[-300:]}"

    return Case("10", "RAYON_NUM_THREADS=3000 under a memory limit", run)


# ----------------------------------------------------------------- error messages
def _fk_out_cases() -> list[Case]:
    robot = sixr.Robot.puma560()
    q = np.random.default_rng(1).uniform(-3, 3, (3, 6))
    want = robot.fk(q)

    def same(out: Any) -> str | None:
        return None if np.array_equal(out, want) else "wrong poses"

    def read_only() -> str | None:
        out = np.zeros((3, 4, 4))
        out.flags.writeable = False
        return attempt(lambda: robot.fk(q, out=out), r"\bout\b.*(read-only|writ)", same)

    def overlapping() -> str | None:
        buf = np.zeros(48)
        qq = buf[:18].reshape(3, 6)
        qq[:] = q
        return attempt(lambda: robot.fk(qq, out=buf.reshape(3, 4, 4)), r"\bout\b.*overlap", same)

    def float32() -> str | None:
        out = np.zeros((3, 4, 4), np.float32)
        return attempt(lambda: robot.fk(q, out=out), r"\bout\b.*float32", same)

    return [
        Case("errors", "fk(out=read-only array)", read_only),
        Case("errors", "fk(out=array overlapping q)", overlapping),
        Case("errors", "fk(out=float32 array)", float32),
    ]


def _cli_case() -> Case:
    def run() -> str | None:
        with tempfile.TemporaryDirectory() as d:
            path = Path(d) / "empty.npy"
            path.write_bytes(b"")
            p = subprocess.run(
                [sys.executable, "-m", "sixr.cli", "fk", str(path)],
                capture_output=True,
                text=True,
                timeout=60,
            )
        text = p.stdout + p.stderr
        if "Traceback" in text:
            return f"traceback: {text.strip().splitlines()[-1][:160]}"
        if p.returncode == 0 or "empty.npy" not in text:
            return f"rc={p.returncode}, message does not name the file: {text[:160]!r}"
        return None

    return Case("errors", "sixr fk empty.npy (zero-byte file)", run)


def error_cases() -> list[Case]:
    """The issue's list of messages that do not name the user's argument."""
    robot = sixr.Robot.puma560()
    tj = sixr.traj
    sol = robot.ik(robot.fk(np.zeros((2, 6))))

    def bad_select() -> str | None:
        # A solution set whose flags do not match its q (the raw binding's check).
        q = np.ascontiguousarray(sol.q[:1])
        flags = np.zeros((2, 8), np.uint8)
        return attempt(
            lambda: sixr._core.select(q, flags, np.zeros((1, 6)), False, "distance", [1.0] * 6),
            r"flags.*\(1, 8\)",
            lambda out: "accepted mismatched flags",
        )

    def lower_scalar() -> str | None:
        # A scalar is meant to broadcast to every joint (``as_six`` has the branch): a
        # refusal is a failure here, however well worded.
        try:
            r = sixr.Robot.from_dh([0.3] * 6, [1.0] * 6, [0.0] * 6, lower=-1.0)
        except ValueError as e:
            return f"refused: {e}"
        return None if np.array_equal(r.lower, [-1.0] * 6) else f"lower {r.lower}"

    def equivalents_nan() -> str | None:
        return attempt(
            lambda: robot.equivalents([np.nan, 0, 0, 0, 0, 0]),
            r"\bq\b.*(NaN|finite)",
            lambda out: f"returned {out!r}",
        )

    def equivalents_wide() -> str | None:
        # ±1000 rad: 319 equivalents per joint, 319^6 ≈ 1e15 rows (petabytes).
        wide = sixr.Robot.from_dh(
            [0.3] * 6, [0.5] * 6, [0.2] * 6, lower=[-1e3] * 6, upper=[1e3] * 6
        )
        return attempt(
            lambda: wide.equivalents(np.zeros(6)),
            r"\b(lower|upper|limits|q)\b",
            lambda out: None if out.shape[1] == 6 else f"shape {out.shape}",
        )

    def traj_extreme(make: Callable[[], Any], names: str) -> Callable[[], str | None]:
        return lambda: attempt(make, names, lambda tr: _traj_check(tr, 0.0, 2.0, None))

    return [
        *_fk_out_cases(),
        Case("errors", "from_dh(lower=-1.0) (a scalar broadcasts)", lower_scalar),
        Case("errors", "equivalents with NaN", equivalents_nan),
        Case("errors", "equivalents of joints with ±1000 rad ranges", equivalents_wide),
        Case("errors", "select with flags of another shape", bad_select),
        Case(
            "errors",
            "via_cubic with times 1e-300 apart",
            traj_extreme(lambda: tj.via_cubic([0, 1, 2], [0, 1e-300, 2e-300]), "times"),
        ),
        Case(
            "errors",
            "bspline with times 1e-300 apart",
            traj_extreme(lambda: tj.bspline([0, 1, 2], [0, 1e-300, 2e-300]), "times"),
        ),
        Case(
            "errors",
            "bspline degree 5 over 1e200 s",
            traj_extreme(
                lambda: tj.bspline([0, 0.5, 1, 1.5, 2], [0, 1e200, 2e200, 3e200, 4e200], 5),
                "times",
            ),
        ),
        Case(
            "errors",
            "hybrid over 1e-300 s",
            traj_extreme(lambda: tj.hybrid(0.0, 2.0, 1e-300), "duration"),
        ),
        _cli_case(),
    ]


def slow_cases() -> list[Case]:
    """The subprocess cases (items 8–10), a few seconds each."""
    return [fork_case(), huge_lengths_case(), interrupt_case(), thread_pool_case()]
