"""Closed-form IK of spherical-wrist arms: soundness, completeness, reference, singularities."""

from __future__ import annotations

import zlib
from typing import Literal

import numpy as np
import pytest

import sixr
from conftest import N_POSES
from sixr import Status, reference
from sixr.testing import (
    angle_diff,
    assert_ik_complete,
    assert_ik_sound,
    random_joints,
    random_spherical_arm,
    singular_distance,
)

SPHERICAL = ("seed", "puma560", "irb2400")


def check_round_trip(robot: sixr.Robot, q: np.ndarray, cond_min: float = 1e-6) -> None:
    T = robot.fk(q)
    sol = robot.ik(T)
    # Soundness: every valid slot FKs back to its pose (re-measured by the numpy FK,
    # ≤ 1e-10·L, and equal to the reported residual within 1e-12·L), joints wrapped
    # to (−π, π], empty slots NaN, count == valid.sum(-1).
    assert_ik_sound(robot, T, sol)
    # Completeness away from singular sets: the generating vector is always found.
    regular = singular_distance(robot, q) > cond_min
    assert regular.mean() > 0.8
    assert_ik_complete(sol, q, tol=1e-7, where=regular)


@pytest.mark.parametrize("name", SPHERICAL)
def test_round_trip_builtin(name: str) -> None:
    robot = sixr.Robot.builtin(name)
    # One fixed seed per arm (str hash() changes between runs: PYTHONHASHSEED).
    q = random_joints(np.random.default_rng(zlib.crc32(name.encode())), robot, N_POSES)
    check_round_trip(robot, q)


@pytest.mark.parametrize("name", SPHERICAL)
def test_rust_equals_reference_slot_by_slot(name: str) -> None:
    robot = sixr.Robot.builtin(name)
    rng = np.random.default_rng(11)
    q = random_joints(rng, robot, 3000)
    T = robot.fk(q)
    a, b = robot.ik(T), reference.ik(robot, T)
    np.testing.assert_array_equal(a.valid, b.valid)
    # On a continuum of solutions (flagged singular) each returns a representative;
    # elsewhere the slots hold the same solution.
    regular = ~(a.singular | b.singular)
    np.testing.assert_array_equal(a.within_limits[regular], b.within_limits[regular])
    # The singular flag is a threshold (1e-7 rad from a singular set): the two
    # implementations may round across it, but only at poses on a singular set.
    differ = a.status != b.status
    assert set(a.status[differ]) | set(b.status[differ]) <= {Status.OK, Status.SINGULAR}
    assert (singular_distance(robot, q[differ]) < 1e-6).all()
    both = a.valid & b.valid & regular
    # Same branch in the same slot: equal up to the conditioning of the solution.
    assert np.percentile(angle_diff(a.q[both], b.q[both]).max(-1), 99) < 1e-9
    # Where they differ more, both are genuine solutions of the same pose.
    idx = np.nonzero(both)
    assert reference.residual(robot, T[idx[0]], b.q[idx]).max() <= 1e-10 * robot.scale


@pytest.mark.parametrize("convention", ["modified", "standard"])
@pytest.mark.parametrize("case", [0, 1, 2, 3])
def test_random_spherical_arms(case: int, convention: Literal["modified", "standard"]) -> None:
    rng = np.random.default_rng(100 + case)
    expected = ["parallel23", "shoulder-intersecting", "shoulder-parallel", "quartic"][case]
    for _ in range(4):
        robot = random_spherical_arm(rng, case, convention)
        assert robot.solver == "spherical"
        assert reference.arm_case(robot) == robot._core.spherical_case == expected
        q = random_joints(rng, robot, max(200, N_POSES // 40))
        check_round_trip(robot, q)
        T = robot.fk(q[:300])
        a, b = robot.ik(T), reference.ik(robot, T)
        np.testing.assert_array_equal(a.valid, b.valid)


def test_paper_experiment_recovers_the_generating_angles() -> None:
    robot = sixr.Robot.seed()
    q_true = np.radians([0, 0, 30, 30, 30, 0])
    T = robot.fk(q_true)
    sol = robot.ik(T)
    d = angle_diff(sol.q, q_true).max(-1)
    k = int(np.nanargmin(np.where(sol.valid, d, np.inf)))
    assert d[k] < 1e-12
    assert sol.residual[k] < 1e-9  # mm
    # The paper's answer: θ4 = 16.35°, θ5 = 35.95°, θ6 = 1.20° — about 50 mm off.
    paper = np.radians([1.0, 0.0, 30.004, 16.3524, 35.9501, 1.1968])
    err = np.linalg.norm(robot.fk(paper)[:3, 3] - T[:3, 3])
    assert 30 < err < 70, err


def test_slots_are_branches_stable_along_a_path() -> None:
    robot = sixr.Robot.puma560()
    t = np.linspace(0, 1, 200)[:, None]
    q = np.array([0.2, -0.6, 0.4, 0.5, 0.9, -0.3]) + t * np.array([0.5, 0.4, -0.3, 0.8, -0.4, 0.6])
    sol = robot.ik(robot.fk(q))
    assert sol.valid.all()
    # Each slot moves continuously (no branch swaps between neighbouring samples).
    step = angle_diff(sol.q[1:], sol.q[:-1]).max(-1)
    assert step.max() < 0.05
    again = robot.ik(robot.fk(q))
    np.testing.assert_array_equal(sol.q, again.q)


@pytest.mark.parametrize("eps", [1e-3, 1e-5, 1e-7, 0.0])
def test_wrist_singularity(eps: float) -> None:
    robot = sixr.Robot.puma560()
    q = np.array([0.4, -0.5, 0.3, 0.9, eps, -0.6])
    T = robot.fk(q)
    sol = robot.ik(T)
    assert sol.count >= 2 and np.isfinite(sol.q[sol.valid]).all()
    assert (reference.residual(robot, T[None], sol.q[sol.valid][None]) <= 1e-10 * robot.scale).all()
    if eps <= 1e-7:
        assert sol.status == Status.SINGULAR  # |det J̃| ~ eps
    if eps == 0.0:
        # Only θ4 + θ6 is determined: the arm and that sum are recovered, θ4 from q_ref.
        hit = (angle_diff(sol.q[:, :3], q[:3]).max(-1) < 1e-9) & (
            angle_diff(sol.q[:, 3] + sol.q[:, 5], q[3] + q[5]) < 1e-9
        )
        assert (hit & sol.valid & sol.singular).any()
        ref_sol = robot.ik(T, q_ref=q)
        assert (angle_diff(ref_sol.q, q).max(-1)[ref_sol.valid] < 1e-9).any()
    else:
        # Near but off the singular set both wrist flips are distinct solutions, and
        # the generating vector is found to the accuracy its conditioning allows.
        assert sol.count == 8
        cond = singular_distance(robot, q)
        assert np.nanmin(angle_diff(sol.q, q).max(-1)) < max(1e-9, 1e-14 / cond)


@pytest.mark.parametrize("eps", [1e-3, 1e-5, 1e-7, 0.0])
def test_elbow_singularity_stretched(eps: float) -> None:
    robot = sixr.Robot.seed()  # elbow singular at θ3 = 0 (d4 along the upper arm)
    q = np.array([0.3, 0.4, eps, 0.5, 0.7, 0.2])
    T = robot.fk(q)
    sol = robot.ik(T)
    assert sol.count >= 2
    assert (
        reference.residual(robot, np.broadcast_to(T, (sol.count, 4, 4)), sol.q[sol.valid])
        <= 1e-10 * robot.scale
    ).all()
    cond = singular_distance(robot, q)
    if eps <= 1e-7:
        assert sol.singular[sol.valid].any()
    # At θ3 = eps the wrist centre is eps·d4 from axis 2 and axes 2 and 4 are nearly
    # collinear: σ_min ~ eps², so the pose fixes θ2 − θ4 only to ~1e-16/cond. The
    # generating vector is found to that accuracy (θ2 + θ4 exactly).
    err = np.nanmin(angle_diff(sol.q, q).max(-1))
    assert err < max(1e-9, 1e-14 / cond)
    best = sol.q[np.nanargmin(angle_diff(sol.q, q).max(-1))]
    assert angle_diff(best[1] + best[3], q[1] + q[3]) < (1e-9 if eps >= 1e-5 else 1e-7)


def test_shoulder_singularity_wrist_on_axis_one() -> None:
    robot = sixr.Robot.irb2400()

    # Find θ2 that puts the wrist centre on axis 1 (x = y = 0), by bisection.
    def wrist_x(t2: float) -> float:
        T = robot.fk([0.0, t2, 0.0, 0.0, 0.0, 0.0])
        w = T[:3, 3] - 0.085 * T[:3, 2]
        return float(w[0])

    lo, hi = -1.7, -0.2
    assert wrist_x(lo) * wrist_x(hi) < 0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if wrist_x(lo) * wrist_x(mid) <= 0:
            hi = mid
        else:
            lo = mid
    t2 = 0.5 * (lo + hi)
    q = np.array([0.7, t2, 0.0, 0.4, 0.8, 0.1])
    T = robot.fk(q)
    sol = robot.ik(T, q_ref=q)
    assert sol.status == Status.SINGULAR
    assert (
        reference.residual(robot, np.broadcast_to(T, (sol.count, 4, 4)), sol.q[sol.valid])
        <= 1e-10 * robot.scale
    ).all()
    # θ1 is free: with the reference, the generating vector is among the representatives.
    assert np.nanmin(angle_diff(sol.q, q).max(-1)) < 1e-6


def test_unreachable_poses_give_no_solution_and_approximate_mode(rng: np.random.Generator) -> None:
    robot = sixr.Robot.seed()
    T = robot.fk(random_joints(rng, robot, 50))
    far = T.copy()
    direction = T[:, :3, 3] / np.linalg.norm(T[:, :3, 3], axis=-1, keepdims=True)
    far[:, :3, 3] = 2.0 * robot.scale * direction  # twice the total link length away
    sol = robot.ik(far)
    assert (sol.status == Status.UNREACHABLE).all() and (sol.count == 0).all()
    assert np.isnan(sol.q).all()
    approx = robot.ik(far, approximate=True)
    assert (approx.status == Status.APPROXIMATE).all() and (approx.count > 0).all()
    assert approx.approximate[approx.valid].all()
    # The deviation is the residual of the returned configuration ...
    idx = np.nonzero(approx.valid)
    np.testing.assert_allclose(
        reference.residual(robot, far[idx[0]], approx.q[idx]), approx.residual[idx], rtol=1e-9
    )

    # ... at a local minimum of the pose error |Δp|²/L² + |log(R* Rᵀ)|²: no
    # single-joint nudge lowers it.
    def objective(qq: np.ndarray, Tt: np.ndarray) -> float:
        F = robot.fk(qq)
        dp = np.linalg.norm(F[:3, 3] - Tt[:3, 3]) / robot.scale
        E = Tt[:3, :3] @ F[:3, :3].T
        ang = np.arccos(np.clip((np.trace(E) - 1) / 2, -1, 1))
        return float(dp**2 + ang**2)

    for i, k in list(zip(*idx, strict=True))[:10]:
        q0 = approx.q[i, k]
        base = objective(q0, far[i])
        for j in range(6):
            for h in (1e-4, -1e-4):
                dq = q0.copy()
                dq[j] += h
                assert objective(dq, far[i]) >= base * (1 - 1e-9)
    tight = robot.ik(far, approximate=True, max_deviation=1.0)
    assert (tight.status == Status.UNREACHABLE).all()


def test_within_limits_uses_2pi_wrap() -> None:
    robot = sixr.Robot.puma560()  # joint 2 range [−45°, 225°]
    q = np.radians([10, -170, -20, 30, 40, 50])  # −170° is 190°: reachable
    sol = robot.ik(robot.fk(q))
    k = int(np.nanargmin(angle_diff(sol.q, q).max(-1)))
    assert sol.within_limits[k]
    q2 = np.radians([10, -100, -20, 30, 40, 50])  # −100° = 260°: outside
    sol2 = robot.ik(robot.fk(q2))
    k2 = int(np.nanargmin(angle_diff(sol2.q, q2).max(-1)))
    assert not sol2.within_limits[k2]


def test_forcing_a_solver_that_does_not_apply_raises() -> None:
    with pytest.raises(ValueError, match="spherical"):
        sixr.Robot.ur5().ik(np.eye(4), solver="spherical")
    with pytest.raises(ValueError, match="solver"):
        sixr.Robot.seed().ik(np.eye(4), solver="magic")  # type: ignore[arg-type]


def test_for_pose_compacts_valid_solutions(rng: np.random.Generator) -> None:
    robot = sixr.Robot.seed()
    T = robot.fk(random_joints(rng, robot, 3))
    sol = robot.ik(T)
    assert sol.for_pose(1).shape == (sol.count[1], 6)
    single = robot.ik(T[0])
    assert single.q.shape == (8, 6) and single.for_pose().shape == (single.count, 6)
    with pytest.raises(ValueError):
        sol.for_pose()


def test_status_flags_and_model_names_come_from_the_core() -> None:
    # The documented codes (README, SPEC): Status 0..5, flag bits 1, 2, 4, 8; the
    # Python names are exactly the core's, with its values.
    from sixr import _core, ik

    documented = {
        "OK": 0,
        "SINGULAR": 1,
        "OUTSIDE_LIMITS": 2,
        "UNREACHABLE": 3,
        "APPROXIMATE": 4,
        "INVALID": 5,
    }
    assert {s.name: int(s) for s in Status} == documented == _core.STATUS_CODES
    bits = (ik.FLAG_VALID, ik.FLAG_SINGULAR, ik.FLAG_IN_LIMITS, ik.FLAG_APPROXIMATE)
    assert bits == (1, 2, 4, 8)
    names = ("VALID", "SINGULAR", "IN_LIMITS", "APPROXIMATE")
    assert dict(zip(names, bits, strict=True)) == _core.FLAG_BITS
    assert sixr.BUILTIN_MODELS == _core.BUILTIN_MODELS == ("seed", "puma560", "ur5", "irb2400")
    for name in sixr.BUILTIN_MODELS:
        assert sixr.Robot.builtin(name).name == name


def test_single_pose_result_equals_the_batch_row(rng: np.random.Generator) -> None:
    # One pose goes through the binding's one-pose path; the batch path must agree.
    robot = sixr.Robot.puma560()
    q = random_joints(rng, robot, 20)
    T = robot.fk(q)
    for solver in ("auto", "general"):
        batch = robot.ik(T, solver, q_ref=q)
        for i in range(3):
            one = robot.ik(T[i], solver, q_ref=q[i])
            assert isinstance(one.status, int) and isinstance(one.count, int)
            assert one.status == batch.status[i] and one.count == batch.count[i]
            assert one.solver == batch.solver
            for f in ("q", "residual", "flags", "valid", "singular", "within_limits"):
                np.testing.assert_array_equal(getattr(one, f), getattr(batch, f)[i])
