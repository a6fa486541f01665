"""The three-parallel-axes closed form (UR type): Rust core vs the numpy reference.

Slot by slot (same branch contract), on random poses of the UR5, other UR arms and
random arms with parallel axes 2-4 (either convention, a5 = 0 or not, base and tool);
plus round trips, bad input rows and the error for a forced solver that does not
apply. ``SIXR_TEST_N`` scales the random runs (fixed seeds; this module uses a tenth
of it per robot), ``HYPOTHESIS_PROFILE`` the property runs (see ``conftest.py``).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import sixr
from conftest import N_POSES
from sixr.reference import ik_parallel
from sixr.reference.ik_parallel import applies
from sixr.testing import (
    angle_diff,
    assert_ik_complete,
    assert_ik_sound,
    random_joints,
    random_parallel_arm,
    recall_distance,
    singular_distance,
)

N = max(200, N_POSES // 10)
HALF_PI = np.pi / 2


def ur(d1: float, a2: float, a3: float, d4: float, d5: float, d6: float, name: str) -> sixr.Robot:
    """A UR arm from Universal Robots' published DH table (standard DH, metres;
    universal-robots.com FAQ 45257, "DH parameters for calculations of kinematics and
    dynamics")."""
    return sixr.Robot.from_dh(
        alpha=[HALF_PI, 0, 0, HALF_PI, -HALF_PI, 0],
        a=[0, a2, a3, 0, 0, 0],
        d=[d1, 0, 0, d4, d5, d6],
        convention="standard",
        name=name,
    )


def assert_slotwise_equal(
    robot: sixr.Robot, T: np.ndarray, q_ref: np.ndarray | None = None
) -> None:
    """Rust and the numpy reference agree slot by slot on poses T (N, 4, 4).

    Same valid mask, same joints (within 1e-8 rad) and flags in every slot, same status
    per pose. A slot may differ only where one implementation flags it singular: there
    a threshold (a root within 1e-7 of a double root) can fall either way by rounding.
    """
    rust = robot.ik(T, solver="parallel", q_ref=q_ref)
    ref = ik_parallel(robot, T, q_ref=q_ref)
    assert rust.q.shape == ref.q.shape == (T.shape[0], 8, 6)
    near_singular = rust.singular | ref.singular
    # On the wrist continuum (θ5 ∈ {0, π}) the free θ6 takes a feasible value where
    # the reference's fixed representative leaves the elbow without roots (issue 16
    # §1b): there Rust has extra slots, singular and exact by an independent FK check.
    # They are improvements, not disagreements; everything else must still agree.
    extra = rust.valid & ~ref.valid & rust.singular
    if extra.any():
        i, k = np.nonzero(extra)
        Tk = robot.fk(rust.q[i, k])
        dp = np.linalg.norm(Tk[:, :3, 3] - T[i, :3, 3], axis=-1)
        dr = np.abs(Tk[:, :3, :3] - T[i, :3, :3]).max(axis=(-1, -2))
        assert (np.maximum(dp, robot.scale * dr) <= 1e-10 * robot.scale).all()
    differ = ((rust.valid != ref.valid) & ~extra) | ((rust.singular != ref.singular) & ~extra)
    assert not np.any(differ & ~near_singular), (
        f"{robot.name}: slots differ away from singular sets"
    )
    assert differ.mean() < 1e-3, f"{robot.name}: {differ.sum()} slots differ"
    assert_same_joints(robot, rust, ref)
    loose = differ | extra
    assert np.array_equal(rust.within_limits, ref.within_limits | (rust.within_limits & loose))
    rows = ~loose.any(axis=1)
    assert np.array_equal(rust.status[rows], ref.status[rows])
    assert np.all(np.isnan(rust.q[~rust.valid]))
    assert np.all(rust.residual[rust.valid] <= 1e-10 * robot.scale)
    assert np.all(ref.residual[ref.valid] <= 1e-10 * robot.scale)


def assert_same_joints(robot: sixr.Robot, rust: sixr.IKSolutions, ref: sixr.IKSolutions) -> None:
    """Joints of slots valid in both agree within 1e-8 rad where the arm is well
    conditioned (σ_min/σ_max ≥ 1e-6), and within 1e-4 rad where it is not (there the
    joints are only determined to about √ACCEPT: the pose error grows quadratically
    along the degenerate direction). Slots flagged singular may hold different members
    of a (near-)continuum; their soundness is checked through the residuals."""
    both = rust.valid & ref.valid & ~rust.singular & ~ref.singular
    good = np.zeros_like(both)
    good[both] = singular_distance(robot, rust.q[both]) >= 1e-6
    tol = np.where(good, 1e-8, 1e-4)
    diff = np.where(both[..., None], angle_diff(rust.q, ref.q), 0.0).max(axis=-1)
    assert np.all(diff < tol), f"slot joints differ by {diff.max():.1e} rad"


ROBOTS = {
    "ur5": sixr.Robot.ur5,
    "ur3": lambda: ur(0.1519, -0.24365, -0.21325, 0.11235, 0.08535, 0.0819, "ur3"),
    "ur10": lambda: ur(0.1273, -0.612, -0.5723, 0.163941, 0.1157, 0.0922, "ur10"),
    "ur5e": lambda: ur(0.1625, -0.425, -0.3922, 0.1333, 0.0997, 0.0996, "ur5e"),
}


@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_ur_arms_match_reference_and_round_trip(name: str) -> None:
    robot = ROBOTS[name]()
    assert robot.solver == "parallel"
    assert applies(robot)
    rng = np.random.default_rng(11)
    q = random_joints(rng, robot, N)  # 10% special angles 0, ±π/2, π
    T = robot.fk(q)
    assert_slotwise_equal(robot, T)
    sol = robot.ik(T)
    assert sol.solver == "parallel"
    # Completeness away from singular sets: the generating joints are valid slots.
    regular = singular_distance(robot, q) >= 1e-6
    assert regular.mean() > 0.8
    assert_ik_complete(sol, q, tol=1e-7, where=regular)
    # Soundness, by the independent numpy FK: max(|Δp|, L·|log(R* Rᵀ)|) ≤ 1e-10·L,
    # which bounds every entry of the FK difference by 1e-10·max(1, L).
    assert_ik_sound(robot, T, sol)


@pytest.mark.parametrize("standard", [False, True])
@pytest.mark.parametrize("a5_zero", [True, False])
def test_random_parallel_arms_match_reference(standard: bool, a5_zero: bool) -> None:
    rng = np.random.default_rng(12 + 2 * standard + a5_zero)
    for _ in range(4):
        robot = random_parallel_arm(rng, "standard" if standard else "modified", a5_zero)
        assert robot.solver == "parallel", robot.name
        q = rng.uniform(-np.pi, np.pi, (N // 4, 6))
        T = robot.fk(q)
        assert_slotwise_equal(robot, T)
        sol = robot.ik(T)
        d = recall_distance(sol.q, q, sol.valid)
        # Random arms meet singular sets only by accident: allow a handful.
        assert np.count_nonzero(d >= 1e-7) <= max(1, N // 1000), robot.name


@given(arrays(np.float64, (6,), elements=st.floats(-np.pi, np.pi)))
def test_hypothesis_ur5_slots_match_reference(q: np.ndarray) -> None:
    robot = sixr.Robot.ur5()
    T = robot.fk(q)
    rust, ref = robot.ik(T), ik_parallel(robot, T)
    assert rust.q.shape == (8, 6)
    non_singular = ~rust.singular & ~ref.singular
    assert np.array_equal(rust.valid[non_singular], ref.valid[non_singular])
    assert_same_joints(robot, rust, ref)
    assert np.all(rust.residual[rust.valid] <= 1e-10 * robot.scale)
    # The generating q is found, away from singular sets.
    if singular_distance(robot, q) > 1e-6:
        assert angle_diff(rust.q[rust.valid], q).max(-1).min() < 1e-7


def test_wrist_singular_representative_follows_q_ref() -> None:
    robot = sixr.Robot.ur5()
    q = np.array([0.3, -0.9, 1.1, -0.7, 0.0, -0.2])  # θ5 = 0: θ6 free
    T = robot.fk(q)
    for q_ref in (None, q, np.array([0, 0, 0, 0, 0, 1.0])):
        rust = robot.ik(T, q_ref=q_ref)
        ref = ik_parallel(robot, T, q_ref=q_ref)
        assert rust.status == sixr.Status.SINGULAR == ref.status
        assert np.array_equal(rust.valid, ref.valid)
        assert np.all(angle_diff(rust.q[rust.valid], ref.q[rust.valid]) < 1e-9)
        want = 0.0 if q_ref is None else q_ref[5]
        reps = rust.singular & (np.abs(rust.q[..., 4]) < 1e-9)
        assert reps.any() and np.allclose(rust.q[reps][:, 5], want, atol=1e-12)
    assert angle_diff(robot.ik(T, q_ref=q).q, q).max(-1)[robot.ik(T, q_ref=q).valid].min() < 1e-9


def test_bad_rows_are_invalid_and_the_rest_is_solved() -> None:
    robot = sixr.Robot.ur5()
    rng = np.random.default_rng(13)
    T = robot.fk(rng.uniform(-np.pi, np.pi, (6, 6)))
    T[1, 0, 3] = np.nan
    T[2, :3, :3] *= 1.01  # not a rotation
    T[3, 3] = [0, 0, 1, 1]  # bottom row
    T[4, :3, :3] = np.diag([1.0, 1.0, -1.0])  # reflection
    for sol in (robot.ik(T), ik_parallel(robot, T)):
        for i in (1, 2, 3, 4):
            assert sol.status[i] == sixr.Status.INVALID
            assert sol.count[i] == 0 and np.isnan(sol.q[i]).all()
        for i in (0, 5):
            assert sol.status[i] in (sixr.Status.OK, sixr.Status.SINGULAR)
            assert sol.count[i] > 0


def test_unreachable_pose_is_empty() -> None:
    robot = sixr.Robot.ur5()
    T = robot.fk(np.array([0.2, -0.9, 0.8, 0.3, 0.5, 0.1]))
    T[:3, 3] *= 4.0
    for sol in (robot.ik(T), ik_parallel(robot, T)):
        assert sol.status == sixr.Status.UNREACHABLE and sol.count == 0
        assert np.isnan(sol.q).all()
    approx = robot.ik(T, approximate=True)
    assert approx.status == sixr.Status.APPROXIMATE and approx.count > 0
    assert np.all(approx.approximate[approx.valid])


def test_single_and_empty_batches() -> None:
    robot = sixr.Robot.ur5()
    T = robot.fk(np.array([0.1, -1.0, 1.2, 0.4, 0.8, -0.3]))
    sol = robot.ik(T)
    assert sol.q.shape == (8, 6) and sol.valid.shape == (8,)
    assert np.array_equal(sol.valid, ik_parallel(robot, T).valid)
    empty = robot.ik(np.zeros((0, 4, 4)))
    assert empty.q.shape == (0, 8, 6) and empty.count.shape == (0,)
    assert ik_parallel(robot, np.zeros((0, 4, 4))).q.shape == (0, 8, 6)


@pytest.mark.parametrize("make", [sixr.Robot.puma560, sixr.Robot.seed, sixr.Robot.irb2400])
def test_forcing_parallel_on_other_arms_raises(make: object) -> None:
    robot = make()  # type: ignore[operator]
    assert "parallel" not in robot.solvers
    with pytest.raises(ValueError, match="'parallel'"):
        robot.ik(np.eye(4), solver="parallel")
    with pytest.raises(ValueError, match="'parallel'"):
        ik_parallel(robot, np.eye(4))
