"""Thread control (issue 14) and the crate's own pools (issue 16 §8, §10): results
bit for bit equal on 1, 2 and 7 threads for every batch call; ``sixr.threads``
scoping and argument errors; a core panic is a KinematicsError; forked workers and a
pool that cannot start (the harness cases of tests/hostile_cases.py)."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
import pytest

import hostile_cases as hc
import sixr
from sixr import _core

COUNTS = (1, 2, 7)


def _each(fn):  # type: ignore[no-untyped-def]
    """``fn()`` under each thread count: the list of results."""
    out = []
    for n in COUNTS:
        with sixr.threads(n):
            assert sixr.threads.current() == n
            out.append(fn())
    return out


def _differences(results: list[object]) -> list[str]:
    """Where the results of the runs differ from the first one (values bit for bit,
    NaN equal to NaN, and dtypes and shapes)."""

    def items(r: object) -> list[object]:
        return list(r) if isinstance(r, tuple | list) else [r]

    first = items(results[0])
    out = []
    for i, r in enumerate(results[1:], 1):
        other = items(r)
        if len(other) != len(first):
            out.append(f"run {i}: {len(other)} fields, not {len(first)}")
            continue
        for j, (a, b) in enumerate(zip(first, other, strict=True)):
            x, y = np.asarray(a), np.asarray(b)
            same = x.dtype == y.dtype and x.shape == y.shape
            if not (same and np.array_equal(x, y, equal_nan=x.dtype.kind in "fc")):
                out.append(f"run {i}, field {j}")
    return out


def _joints(n: int, seed: int = 1) -> npt.NDArray[np.float64]:
    return np.random.default_rng(seed).uniform(-np.pi, np.pi, (n, 6))


def test_pools_of_the_requested_size_run_the_calls() -> None:
    for n in COUNTS:
        with sixr.threads(n):
            assert sixr.threads.in_use() == n
    assert sixr.threads.current() is None


def test_fk_and_jacobian_identical_for_any_thread_count() -> None:
    robot = sixr.Robot.ur5()
    q = _joints(20_000)  # above the parallel minimum (4096 rows), several chunks
    assert not _differences(_each(lambda: robot.fk(q)))
    assert not _differences(_each(lambda: robot.jacobian(q)))


@pytest.mark.parametrize(
    ("name", "solver", "n"), [("ur5", "auto", 3000), ("puma560", "general", 300)]
)
def test_ik_identical_for_any_thread_count(name: str, solver: str, n: int) -> None:
    robot = sixr.Robot.builtin(name)
    T = robot.fk(_joints(n, 2))
    fields = ("q", "residual", "flags", "status", "count")

    def run() -> list[object]:
        sol = robot.ik(T, solver=solver)  # type: ignore[arg-type]
        return [getattr(sol, f) for f in fields]

    assert not _differences(_each(run))


def test_select_and_nearest_identical_for_any_thread_count() -> None:
    robot = sixr.Robot.ur5()
    q = _joints(5000, 3)
    T = robot.fk(q)
    sol = robot.ik(T)
    ref = q + 0.1
    assert not _differences(_each(lambda: tuple(robot.select(sol, ref))))
    assert not _differences(_each(lambda: robot.ik_nearest(T, ref)))
    assert not _differences(_each(lambda: tuple(robot.select(sol, q[0], sequential=True))))


def test_sampling_identical_for_any_thread_count() -> None:
    traj = sixr.traj.quintic(np.zeros(6), np.ones(6), 2.0)
    t = np.linspace(0.0, 2.0, 40_000)  # 240 000 samples: parallel, several chunks
    assert not _differences(_each(lambda: traj.sample(t)))
    assert not _differences(_each(lambda: traj.positions(t)))


def test_stream_and_ik_identical_for_any_thread_count() -> None:
    robot = sixr.Robot.ur5()
    T = robot.fk(_joints(3000, 4))

    def streamed() -> object:
        out: dict[str, npt.NDArray[np.float64]] = {}
        sixr.stream.fk(robot, _joints(3000, 4), lambda a, b, x: out.setdefault(str(a), x))
        return np.concatenate(list(out.values()))

    assert not _differences(_each(streamed))
    assert not _differences(_each(lambda: robot.ik(T).q))


def test_scopes_nest_and_restore() -> None:
    with sixr.threads(2):
        with sixr.threads(None):
            assert sixr.threads.current() is None
        assert sixr.threads.current() == 2
        with pytest.raises(RuntimeError), sixr.threads(3):
            raise RuntimeError
        assert sixr.threads.current() == 2
    assert sixr.threads.current() is None


@pytest.mark.parametrize("bad", [0, -1, 1025, 10**30])
def test_thread_counts_out_of_range_name_threads(bad: int) -> None:
    with pytest.raises(ValueError, match=r"^threads: expected 1 to 1024"):
        sixr.threads(bad)
    if 0 <= bad <= 2**32:  # the binding's own check (a usize argument)
        with pytest.raises(ValueError, match="threads"):
            sixr.Robot.ur5()._core.fk(np.zeros((1, 6)), None, bad)


@pytest.mark.parametrize("bad", [2.0, "2", True])
def test_thread_counts_of_other_types_name_threads(bad: object) -> None:
    with pytest.raises(TypeError, match=r"^threads: expected an int"):
        sixr.threads(bad)  # type: ignore[arg-type]


@pytest.mark.parametrize("attached", [False, True])
def test_a_core_panic_is_a_kinematics_error(attached: bool) -> None:
    # attached=True: the guard of the single-call path (GIL kept, calling thread).
    assert _core.panic_guard_check(False, attached) == 0
    with pytest.raises(sixr.KinematicsError, match=r"internal error in panic_guard_check.*report"):
        _core.panic_guard_check(True, attached)
    assert _core.panic_guard_check(False, attached) == 0


def test_forked_workers_answer() -> None:
    problem = hc.fork_case().run()
    assert problem is None, problem


def test_a_pool_that_cannot_start_falls_back() -> None:
    problem = hc.thread_pool_case().run()
    assert problem is None, problem
