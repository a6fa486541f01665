"""General 6R IK through the Python API: the Manocha-Canny 16-solution pose, random
general arms (round trip, completeness) and set equality with an independent
multi-start Newton solver written here (numpy, using only FK and the Jacobian).

Size knob: ``SIXR_IK_GENERAL_N`` (random poses), fixed seeds.
"""

from __future__ import annotations

import os

import numpy as np
import numpy.typing as npt
import pytest

import sixr
from sixr.testing import (
    angle_diff,
    assert_ik_complete,
    assert_ik_sound,
    manocha_canny_case,
    random_general_arm,
    recall_distance,
)

N = int(os.environ.get("SIXR_IK_GENERAL_N", "20"))


def _contains(qs: npt.NDArray[np.float64], q: npt.NDArray[np.float64], tol: float) -> bool:
    """Whether q is among the joint vectors qs (K, 6), modulo 2π, within tol (rad)."""
    return bool(recall_distance(qs, q) < tol)


def _pose_error(
    robot: sixr.Robot, T: npt.NDArray[np.float64], q: npt.NDArray[np.float64]
) -> npt.NDArray[np.float64]:
    """(M, 6) error [dp / L; rotation vector of R* R^T] for M joint vectors."""
    F = robot.fk(q)
    dp = (T[:3, 3] - F[:, :3, 3]) / robot.scale
    Re = T[:3, :3] @ np.transpose(F[:, :3, :3], (0, 2, 1))
    w = 0.5 * np.stack(
        [Re[:, 2, 1] - Re[:, 1, 2], Re[:, 0, 2] - Re[:, 2, 0], Re[:, 1, 0] - Re[:, 0, 1]], axis=-1
    )
    s = np.linalg.norm(w, axis=-1)
    c = np.clip((np.trace(Re, axis1=1, axis2=2) - 1) / 2, -1, 1)
    th = np.arctan2(s, c)
    f = np.where(s > 1e-12, th / np.maximum(s, 1e-300), 1.0)
    return np.concatenate([dp, w * f[:, None]], axis=-1)


def multistart(
    robot: sixr.Robot, T: npt.NDArray[np.float64], starts: int, seed: int
) -> npt.NDArray[np.float64]:
    """Independent solver: vectorised damped Newton from random starts."""
    rng = np.random.default_rng(seed)
    q = rng.uniform(-np.pi, np.pi, (starts, 6))
    for it in range(60):
        e = _pose_error(robot, T, q)
        J = robot.jacobian(q)
        J[:, :3, :] /= robot.scale
        lam = 1e-6 if it < 25 else 0.0
        H = np.transpose(J, (0, 2, 1)) @ J + lam * np.eye(6)
        g = np.einsum("nji,nj->ni", J, e)
        try:
            dq = np.linalg.solve(H, g[..., None])[..., 0]
        except np.linalg.LinAlgError:
            dq = np.linalg.lstsq(H[0], g[0], rcond=None)[0][None].repeat(starts, 0)
        m = np.max(np.abs(dq), axis=-1, keepdims=True)
        q = q + dq * np.minimum(1.0, 0.3 / np.maximum(m, 1e-300))
    e = _pose_error(robot, T, q)
    ok = np.max(np.abs(e), axis=-1) < 1e-11
    found: list[npt.NDArray[np.float64]] = []
    for x in (q[ok] + np.pi) % (2 * np.pi) - np.pi:
        if not any(np.max(angle_diff(x, y)) < 1e-5 for y in found):
            found.append(x)
    return np.array(found).reshape(-1, 6)


def test_manocha_canny_sixteen_solutions() -> None:
    robot, T = manocha_canny_case()
    sol = robot.ik(T, solver="general")
    assert sol.q.shape == (16, 6)
    assert int(sol.count) == 16
    assert np.all(sol.valid)
    assert np.max(sol.residual) <= 1e-10
    qs = sol.q[sol.valid]
    for q_deg in (
        [2.516503, 108.072180, 112.047767, -10.522248, 0.007837, -0.106768],
        [-178.126250, 108.197781, -147.738321, -5.693457, -164.677311, 179.580674],
    ):
        assert _contains(qs, np.radians(q_deg), 1e-6)
    # Every returned solution reproduces the pose by FK.
    assert np.max(np.abs(robot.fk(qs) - T)) < 1e-10


@pytest.mark.parametrize("unit", [1.0, 1000.0])
def test_random_general_arms_round_trip(unit: float) -> None:
    rng = np.random.default_rng(42 if unit == 1.0 else 43)
    for _ in range(max(1, N // 5)):
        robot = random_general_arm(rng, unit)
        q = rng.uniform(-np.pi, np.pi, (5, 6))
        T = robot.fk(q)
        sol = robot.ik(T, solver="general")
        assert sol.q.shape == (5, 16, 6)
        # Every generating joint vector is found (within 1e-7 rad) ...
        assert_ik_complete(sol, q, tol=1e-7)
        # ... and every valid slot FKs back (numpy FK: |Δp| ≤ 1e-10·L and the
        # rotation within 1e-10 rad, so every entry within 1e-10·L and 1e-10), with
        # its reported residual ≤ 1e-10·L; empty slots are NaN.
        assert_ik_sound(robot, T, sol)


def test_random_arms_match_independent_multistart() -> None:
    rng = np.random.default_rng(7)
    for k in range(max(1, N // 5)):
        robot = random_general_arm(rng, 1.0 if k % 2 == 0 else 500.0)
        q = rng.uniform(-np.pi, np.pi, 6)
        T = robot.fk(q)
        sol = robot.ik(T, solver="general")
        qs = sol.q[sol.valid]
        ms = multistart(robot, T, 1500, 100 + k)
        for m in ms:
            assert _contains(qs, m, 1e-6), f"multistart solution {m} missing"
        assert len(ms) == int(sol.count)


def _newton(
    robot: sixr.Robot, T: npt.NDArray[np.float64], q: npt.NDArray[np.float64], iters: int = 30
) -> npt.NDArray[np.float64]:
    """Plain Newton on the pose error (numpy), for reference sets."""
    q = np.array(q, dtype=float).reshape(-1, 6)
    for _ in range(iters):
        e = _pose_error(robot, T, q)
        J = robot.jacobian(q)
        J[:, :3, :] /= robot.scale
        dq = np.array([np.linalg.lstsq(Ji, ei, rcond=None)[0] for Ji, ei in zip(J, e, strict=True)])
        q = q + dq.reshape(q.shape)
    return q


@pytest.mark.parametrize("name", ["seed", "puma560", "irb2400"])
def test_special_arms_forced_general_match_closed_form(name: str) -> None:
    """Special arms (singular pencil) through solver="general" give exactly the
    closed-form solution sets, also with the wrist 1e-5 rad from singular."""
    robot = sixr.Robot.builtin(name)
    rng = np.random.default_rng(3)
    q = rng.uniform(-np.pi, np.pi, (max(2, N // 4), 6))
    wrist = q.copy()
    wrist[:, 4] = 1e-5 - robot.offset[4]
    T = robot.fk(np.concatenate([q, wrist]))
    gen = robot.ik(T, solver="general")
    cf = robot.ik(T, solver="spherical")
    assert np.all(gen.count == cf.count)
    for i in range(T.shape[0]):
        g, c = gen.q[i][gen.valid[i]], cf.q[i][cf.valid[i]]
        for x in c:
            assert _contains(g, x, 1e-6), f"pose {i}: closed-form solution {x} missing"
        assert np.all(gen.residual[i][gen.valid[i]] <= 1e-10 * robot.scale)


@pytest.mark.parametrize("eps", [1e-6, 1e-5, 1e-4, 1e-3])
def test_calibrated_arm_keeps_every_solution(eps: float) -> None:
    """A Puma with a random DH error of size eps is a general arm: every solution of
    the nominal arm, carried over by Newton, is found at full accuracy."""
    nominal = sixr.Robot.builtin("puma560")
    rng = np.random.default_rng(11)
    spec = nominal.spec()
    L = nominal.scale
    spec["alpha"] = np.asarray(spec["alpha"]) + rng.uniform(-eps, eps, 6)
    spec["a"] = np.asarray(spec["a"]) + rng.uniform(-eps, eps, 6) * L
    spec["d"] = np.asarray(spec["d"]) + rng.uniform(-eps, eps, 6) * L
    spec["offset"] = np.asarray(spec["offset"]) + rng.uniform(-eps, eps, 6)
    cal = sixr.Robot.from_dh(**spec)
    assert cal.solver == "general"
    q = rng.uniform(-np.pi, np.pi, (3, 6))
    T = cal.fk(q)
    sol = cal.ik(T)
    for i in range(3):
        got = sol.q[i][sol.valid[i]]
        assert _contains(got, q[i], 1e-7)
        nom = nominal.ik(T[i])
        ref = _newton(cal, T[i], nom.q[nom.valid])
        err = np.max(np.abs(_pose_error(cal, T[i], ref)), axis=-1)
        for x in ref[err < 1e-12]:
            assert _contains(got, x, 1e-6), f"eps {eps} pose {i}: solution {x} missing"
        assert np.max(sol.residual[i][sol.valid[i]]) <= 1e-12 * cal.scale


def test_general_polish_false_and_approximate() -> None:
    """polish=False keeps the raw eigenvalue candidates (same set, residuals at
    least the polished ones); approximate=True on a pose out of reach returns the
    nearest configurations, flagged approximate, best first."""
    rng = np.random.default_rng(5)
    robot = random_general_arm(rng)
    q = rng.uniform(-np.pi, np.pi, (4, 6))
    T = robot.fk(q)
    pol = robot.ik(T, solver="general")
    raw = robot.ik(T, solver="general", polish=False)
    assert np.array_equal(pol.count, raw.count)
    assert np.all(raw.residual[raw.valid] <= 1e-10 * robot.scale)
    far = T[0].copy()
    far[:3, 3] *= 3.0 * robot.scale / np.linalg.norm(far[:3, 3])
    assert int(robot.ik(far, solver="general").count) == 0
    app = robot.ik(far, solver="general", approximate=True)
    assert app.status == sixr.Status.APPROXIMATE
    n = int(app.count)
    assert n >= 1 and np.all(app.approximate[:n])
    dev = app.residual[:n]
    assert np.all(np.diff(dev) >= 0)
    F = robot.fk(app.q[:n])
    assert np.all(np.linalg.norm(F[:, :3, 3] - far[:3, 3], axis=-1) <= dev + 1e-9)
    tight = robot.ik(far, solver="general", approximate=True, max_deviation=0.5 * dev[0])
    assert int(tight.count) == 0
