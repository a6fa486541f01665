"""One pose / one joint vector per call (the binding's fast paths, rust/py/single.rs).

The single-call paths must give, bit for bit, what the batch path gives for the same
row, return the same types, and fall back to the general path (same values, same
messages) for every input they do not take as it is.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

import sixr
from sixr.ik import IKSolutions

FLOAT_FIELDS = ("q", "residual")
ARRAY_FIELDS = ("valid", "singular", "within_limits", "approximate", "flags")


def _poses(robot: sixr.Robot, n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    lo, hi = np.maximum(robot.lower, -np.pi), np.minimum(robot.upper, np.pi)
    q = rng.uniform(lo, hi, (n, 6))
    return q, robot.fk(q)


def _same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    return a.shape == b.shape and a.dtype == b.dtype and a.tobytes() == b.tobytes()


def _assert_row(single: IKSolutions, batch: IKSolutions, i: int) -> None:
    assert type(single) is IKSolutions
    for name in FLOAT_FIELDS + ARRAY_FIELDS:
        got, want = getattr(single, name), getattr(batch, name)[i]
        assert _same_bits(got, want), (name, i, got, want)
    assert type(single.count) is int and single.count == batch.count[i]
    assert type(single.status) is int and single.status == batch.status[i]
    assert single.solver == batch.solver


@pytest.mark.parametrize("name", sixr.BUILTIN_MODELS)
def test_ik_single_equals_batch_row(name: str) -> None:
    robot = sixr.Robot.builtin(name)
    q, T = _poses(robot, 24, 11)
    # Rows that are not ordinary: out of reach, not rigid, NaN.
    far = T[0].copy()
    far[:3, 3] *= 3.0
    skew = T[1].copy()
    skew[0, 0] += 1e-3
    bad = T[2].copy()
    bad[1, 2] = np.nan
    T = np.concatenate([T, [far, skew, bad]])
    batch = robot.ik(T)
    for i in range(T.shape[0]):
        _assert_row(robot.ik(T[i]), batch, i)
    # Every generating joint vector comes back from the single call (checked by FK).
    for i in range(q.shape[0]):
        sol = robot.ik(T[i])
        found = sol.for_pose()
        assert np.abs(robot.fk(found) - T[i]).max() <= 1e-9 * robot.scale
        d = np.abs(np.angle(np.exp(1j * (found - q[i])))).max(axis=1)
        assert d.min() < 1e-7
    assert batch.status[-3] == sixr.Status.UNREACHABLE
    assert batch.status[-1] == sixr.Status.INVALID


@pytest.mark.parametrize("name", ["seed", "ur5"])
def test_ik_single_options_equal_batch_row(name: str) -> None:
    robot = sixr.Robot.builtin(name)
    _, T = _poses(robot, 6, 3)
    ref = np.full(6, 0.25)
    far = T.copy()
    far[:, :3, 3] *= 3.0
    cases = [
        (T, dict(q_ref=ref)),
        (T, dict(q_ref=ref[None])),
        (T, dict(polish=False)),
        (T[:3], dict(solver="general")),
        (far[:2], dict(approximate=True)),
    ]
    for poses, kw in cases:
        batch = robot.ik(poses, **kw)  # type: ignore[arg-type]
        kw1 = dict(kw)
        for i in range(poses.shape[0]):
            _assert_row(robot.ik(poses[i], **kw1), batch, i)  # type: ignore[arg-type]


def test_ik_inputs_the_fast_path_does_not_take_give_the_same_result() -> None:
    robot = sixr.Robot.seed()
    _, T = _poses(robot, 1, 5)
    t = np.ascontiguousarray(T[0])
    want = robot.ik(t)
    assert robot._core.ik_one(t, "auto", None, False, True) is not None
    ro = t.copy()
    ro.flags.writeable = False
    strided = np.zeros((4, 8))[:, ::2]
    strided[...] = t
    others = [t.tolist(), np.asfortranarray(t), strided, ro, t.astype(">f8")]
    for other in others[:3] + others[4:]:
        assert robot._core.ik_one(other, "auto", None, False, True) is None
    for other in others:
        got = robot.ik(other)
        for name in FLOAT_FIELDS + ARRAY_FIELDS:
            assert _same_bits(getattr(got, name), getattr(want, name)), name
        assert (got.count, got.status, got.solver) == (want.count, want.status, want.solver)
    # A reference the fast path does not take (a list) goes the general way, same values.
    a = robot.ik(t, q_ref=[0.1] * 6)
    b = robot.ik(t, q_ref=np.full(6, 0.1))
    assert _same_bits(a.q, b.q)
    # A batch of one stays a batch.
    assert robot.ik(t[None]).q.shape == (1, 8, 6)


@pytest.mark.parametrize("name", sixr.BUILTIN_MODELS)
def test_fk_single_equals_batch_row(name: str) -> None:
    robot = sixr.Robot.builtin(name)
    q, T = _poses(robot, 50, 2)
    for i in range(q.shape[0]):
        one = robot.fk(q[i])
        assert _same_bits(one, T[i])
        assert one.flags.c_contiguous and one.flags.writeable and one.flags.owndata
    # Independent check of the values: the numpy reference.
    from sixr import reference

    assert np.abs(reference.fk(robot, q) - T).max() <= 1e-12 * robot.scale


def test_fk_inputs_the_fast_path_does_not_take_give_the_same_result() -> None:
    robot = sixr.Robot.ur5()
    q = np.array([0.1, -0.4, 0.9, 0.3, -1.2, 2.0])
    want = robot.fk(q)
    assert robot._core.fk_one(q) is not None
    ro = q.copy()
    ro.flags.writeable = False
    strided = np.zeros(12)[::2]
    strided[...] = q
    for other in [q.tolist(), tuple(q), strided, q.astype(">f8"), q[None]]:
        assert robot._core.fk_one(other) is None
    for other in [q.tolist(), tuple(q), strided, q.astype(">f8"), ro]:
        assert _same_bits(robot.fk(other), want)
    assert robot.fk(q[None]).shape == (1, 4, 4)
    out = np.empty((1, 4, 4))
    assert robot.fk(q, out=out) is not None and _same_bits(out[0], want)


def _message(f: Callable[..., object], *args: object, **kwargs: object) -> tuple[type, str]:
    with pytest.raises(Exception) as info:
        f(*args, **kwargs)
    return info.type, str(info.value)


def test_single_call_errors_are_the_general_paths() -> None:
    robot = sixr.Robot.seed()
    _, T = _poses(robot, 1, 9)
    t = T[0]
    core = robot._core
    nan_q = np.array([0.0, np.nan, 0.0, 0.0, 0.0, 0.0])
    kind, msg = _message(robot.fk, nan_q)
    assert kind is sixr.KinematicsError
    assert msg == _message(core.fk, nan_q[None])[1]
    assert "q: row 0 contains NaN or inf" in msg
    # A bad solver name, a solver that does not apply, a NaN reference: the messages
    # of the general single-pose path (ik_pose), which the fast path shares.
    for solver, ref in [("bogus", None), ("parallel", None), ("auto", nan_q)]:
        got = _message(robot.ik, t, solver, q_ref=ref)
        want = _message(core.ik_pose, t, solver, ref, False, np.inf, True)
        assert got == want
    assert "solver" in _message(robot.ik, t, "bogus")[1]
    assert "q_ref: row 0 contains NaN or inf" in _message(robot.ik, t, "auto", q_ref=nan_q)[1]
    # Arguments of the wrong type take the general path and its messages.
    assert core.ik_one(t, None, None, False, True) is None
    assert core.ik_one(t, "auto", None, "yes", True) is None
    assert _message(robot.ik, t, None)[0] is TypeError
    with pytest.raises(ValueError, match=r"q_ref: expected shape \(6,\) or \(1, 6\)"):
        robot.ik(t, q_ref=np.zeros((2, 6)))
    with pytest.raises(ValueError, match=r"T: expected shape \(4, 4\) or \(N, 4, 4\)"):
        robot.ik(np.zeros((3, 3)), "bogus")


def test_single_calls_inside_a_threads_scope() -> None:
    robot = sixr.Robot.irb2400()
    q, T = _poses(robot, 4, 1)
    with sixr.threads(2):
        for i in range(4):
            assert _same_bits(robot.fk(q[i]), T[i])
            assert _same_bits(robot.ik(T[i]).q, robot.ik(T[i : i + 1]).q[0])


def test_batch_results_are_iksolutions() -> None:
    robot = sixr.Robot.puma560()
    _, T = _poses(robot, 3, 4)
    sol = robot.ik(T)
    assert type(sol) is IKSolutions
    assert sol._replace(solver="x").solver == "x"
    chunked = robot.ik(T, progress=lambda done, total: None)
    for name in IKSolutions._fields:
        a, b = getattr(sol, name), getattr(chunked, name)
        assert a == b if name == "solver" else _same_bits(a, b)


def test_ik_entry_is_the_python_method_for_every_call() -> None:
    """`Robot.ik` is the C-level entry (rust/py/entry.rs): same signature and doc as
    the Python method `Robot._ik`, and the same result or error for every call."""
    import inspect

    robot = sixr.Robot.seed()
    _, T = _poses(robot, 3, 8)
    assert type(sixr.Robot.ik).__name__ == "method_descriptor"
    assert inspect.isfunction(sixr.Robot._ik)  # type: ignore[attr-defined]
    want = inspect.signature(sixr.Robot._ik)  # type: ignore[attr-defined]
    got = inspect.signature(sixr.Robot.ik)
    assert [(p.name, p.kind, p.default) for p in got.parameters.values()][1:] == [
        (p.name, p.kind, p.default) for p in want.parameters.values()
    ][1:]
    assert sixr.Robot.ik.__doc__ == sixr.Robot._ik.__doc__  # type: ignore[attr-defined]
    slow = sixr.Robot._ik  # type: ignore[attr-defined]
    calls: list[tuple[tuple[object, ...], dict[str, object]]] = [
        ((T[0],), {}),
        ((T[1], "spherical"), {}),
        ((T[1], "general"), {}),
        ((T[2],), {"solver": "auto"}),
        ((T[0],), {"q_ref": np.full(6, 0.2), "polish": False}),
        ((T,), {}),
        ((T[0].tolist(),), {}),
        ((np.asfortranarray(T[0]),), {"approximate": True, "max_deviation": 1.0}),
    ]
    for args, kw in calls:
        a, b = robot.ik(*args, **kw), slow(robot, *args, **kw)  # type: ignore[arg-type]
        assert type(a) is IKSolutions
        for name in FLOAT_FIELDS + ARRAY_FIELDS:
            assert _same_bits(np.asarray(getattr(a, name)), np.asarray(getattr(b, name))), name
        assert (a.solver, np.all(a.count == b.count), np.all(a.status == b.status)) == (
            b.solver,
            True,
            True,
        )
    bad: list[tuple[tuple[object, ...], dict[str, object]]] = [
        ((), {}),
        ((T[0], "nope"), {}),
        ((T[0], 3), {}),
        ((T[0],), {"bogus": 1}),
        ((T[0], "auto", None), {}),
        ((np.zeros((3, 3)),), {}),
    ]
    for args, kw in bad:
        with pytest.raises(Exception) as e1:
            robot.ik(*args, **kw)  # type: ignore[arg-type]
        with pytest.raises(Exception) as e2:
            slow(robot, *args, **kw)
        assert (type(e1.value), str(e1.value)) == (type(e2.value), str(e2.value))
    # The descriptor checks its instance (a Robot), as C methods do.
    with pytest.raises(TypeError):
        sixr.Robot.ik(object(), T[0])  # type: ignore[arg-type]
