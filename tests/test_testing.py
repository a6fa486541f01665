"""The public test helpers (sixr.testing): each check fails on what it must catch,
each generator draws its documented class of arm in its documented order."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import sixr
from sixr import reference
from sixr.reference.ik_parallel import applies
from sixr.testing import (
    SPHERICAL_CASES,
    angle_diff,
    assert_ik_complete,
    assert_ik_sound,
    calibrated_arm,
    random_general_arm,
    random_joints,
    random_parallel_arm,
    random_rigid,
    random_spherical_arm,
    recall_distance,
    singular_distance,
)


def test_imports_with_numpy_only() -> None:
    code = (
        "import sys\n"
        "class Block:\n"
        "    def find_spec(self, name, path=None, target=None):\n"
        "        if name.split('.')[0] in ('scipy', 'hypothesis', 'pytest', 'matplotlib'):\n"
        "            raise ImportError(name)\n"
        "sys.meta_path.insert(0, Block())\n"
        "import numpy as np, sixr, sixr.testing as t\n"
        "r = t.random_general_arm(np.random.default_rng(0))\n"
        "q = t.random_joints(np.random.default_rng(1), r, 4)\n"
        "T = r.fk(q)\n"
        "s = r.ik(T)\n"
        "t.assert_ik_sound(r, T, s); t.assert_ik_complete(s, q)\n"
        "print(t.singular_distance(r, q).shape)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "(4,)"


def test_angle_diff_and_recall_distance_by_hand() -> None:
    assert angle_diff(np.pi - 0.1, -np.pi + 0.1) == pytest.approx(0.2, abs=1e-15)
    assert angle_diff(0.0, 2 * np.pi) == pytest.approx(0.0, abs=1e-15)
    q = np.zeros(6)
    sols = np.full((3, 6), np.nan)
    sols[0] = 0.5  # 0.5 rad away in every joint
    sols[1] = 2 * np.pi + 0.01  # the same as q up to 2π, 0.01 away
    assert recall_distance(sols, q) == pytest.approx(0.01, abs=1e-12)
    assert recall_distance(sols, q, [True, False, False]) == pytest.approx(0.5)
    assert recall_distance(sols, q, [False, False, False]) == np.inf
    batch = recall_distance(np.stack([sols, sols]), np.stack([q, q + 0.5]))
    np.testing.assert_allclose(batch, [0.01, 0.0], atol=1e-12)


@pytest.fixture
def round_trip() -> tuple[sixr.Robot, np.ndarray, np.ndarray, sixr.IKSolutions]:
    robot = sixr.Robot.puma560()
    q = random_joints(np.random.default_rng(3), robot, 20, special=0.0)
    T = robot.fk(q)
    return robot, q, T, robot.ik(T)


def test_soundness_check_passes_a_true_result_and_fails_each_corruption(
    round_trip: tuple[sixr.Robot, np.ndarray, np.ndarray, sixr.IKSolutions],
) -> None:
    robot, _, T, _ = round_trip
    T = np.concatenate([T, T[:1]])
    T[-1, :3, 3] *= 5.0  # out of reach: eight empty slots
    sol = robot.ik(T)
    assert_ik_sound(robot, T, sol)
    assert_ik_sound(robot, T[0], robot.ik(T[0]))  # a single pose
    i, k = np.argwhere(sol.valid)[5]
    empty = np.argwhere(~sol.valid)
    assert empty.size

    def corrupt(field: str, value: object, at: tuple[int, ...] = (i, k)) -> sixr.IKSolutions:
        arr = np.array(getattr(sol, field))
        arr[at] = value
        return sol._replace(**{field: arr})

    cases = {
        "residual": corrupt("q", sol.q[i, k] + 1e-6),  # no longer a solution
        "count": corrupt("count", sol.count[i] + 1, (i,)),
        "not NaN": corrupt("q", 0.0, tuple(empty[0])),  # an empty slot with a value
        "(−π, π]": corrupt("q", sol.q[i, k] + [2 * np.pi, 0, 0, 0, 0, 0]),  # same pose
        "reported residual": corrupt("residual", sol.residual[i, k] + 1e-11 * robot.scale),
        "approximate": corrupt("approximate", True),
    }
    for expected, bad in cases.items():
        with pytest.raises(AssertionError, match=expected.replace("(", r"\(")):
            assert_ik_sound(robot, T, bad)
    with pytest.raises(AssertionError, match="expected shape"):
        assert_ik_sound(robot, T[:3], sol)
    # The reported-residual comparison can be switched off, not the bound.
    assert_ik_sound(robot, T, cases["reported residual"], residual_atol=None)


def test_soundness_check_of_approximations() -> None:
    robot = sixr.Robot.seed()
    T = robot.fk(np.array([0.3, 0.2, 0.1, 0.4, 0.5, 0.6]))
    T[:3, 3] *= 3.0  # out of reach
    sol = robot.ik(T, approximate=True)
    assert sol.count > 0
    assert_ik_sound(robot, T, sol, approximate=True)  # deviations exempt from the bound
    with pytest.raises(AssertionError, match="approximate"):
        assert_ik_sound(robot, T, sol)


def test_completeness_check_fails_when_the_generating_slot_is_dropped(
    round_trip: tuple[sixr.Robot, np.ndarray, np.ndarray, sixr.IKSolutions],
) -> None:
    _, q, _, sol = round_trip
    assert_ik_complete(sol, q)
    k = int(np.argmin(angle_diff(sol.q[7], q[7]).max(-1)))
    valid = sol.valid.copy()
    valid[7, k] = False
    dropped = sol._replace(valid=valid)
    with pytest.raises(AssertionError, match="1 of 20 poses"):
        assert_ik_complete(dropped, q)
    where = np.ones(20, bool)
    where[7] = False
    assert_ik_complete(dropped, q, where=where)
    with pytest.raises(AssertionError):
        assert_ik_complete(sol, q + 1e-6)  # a joint vector that is not the generating one


def test_singular_distance_vanishes_on_the_wrist_set_linearly() -> None:
    robot = sixr.Robot.puma560()
    q = np.array([0.4, -0.5, 0.3, 0.9, 0.0, -0.6])  # θ5 = 0: axes 4 and 6 aligned
    assert singular_distance(robot, q) < 1e-15
    near = q + np.array([[0, 0, 0, 0, e, 0] for e in (1e-4, 2e-4)])
    d = singular_distance(robot, near)
    assert d.shape == (2,) and d[1] / d[0] == pytest.approx(2.0, rel=1e-3)
    regular = random_joints(np.random.default_rng(0), robot, 1000, special=0.0)
    assert (singular_distance(robot, regular) > 1e-6).mean() > 0.99


def test_generators_draw_their_class() -> None:
    rng = np.random.default_rng(0)
    T = random_rigid(rng, 2.0)
    np.testing.assert_allclose(T[:3, :3] @ T[:3, :3].T, np.eye(3), atol=1e-14)
    assert np.linalg.det(T[:3, :3]) == pytest.approx(1.0)
    assert np.all(np.abs(T[:3, 3]) <= 2.0) and np.array_equal(T[3], [0, 0, 0, 1])
    for convention in ("modified", "standard"):
        assert random_general_arm(rng, convention=convention).solver == "general"
        for case, name in enumerate(SPHERICAL_CASES):
            arm = random_spherical_arm(rng, case, convention)
            assert arm.solver == "spherical" and reference.arm_case(arm) == name
        assert random_spherical_arm(rng, "quartic", convention).solver == "spherical"
        for a5_zero in (False, True):
            arm = random_parallel_arm(rng, convention, a5_zero)
            assert arm.solver == "parallel" and applies(arm)
    with pytest.raises(ValueError, match="case"):
        random_spherical_arm(rng, 4)


def test_general_arm_draws_in_the_documented_order() -> None:
    # The benchmarks and test_ik_general depend on these exact arms.
    robot = random_general_arm(np.random.default_rng(5), 2.0)
    rng = np.random.default_rng(5)
    sign = rng.choice([-1.0, 1.0], (3, 6))
    np.testing.assert_array_equal(robot.alpha, sign[0] * rng.uniform(0.2, np.pi - 0.2, 6))
    np.testing.assert_array_equal(robot.a, sign[1] * rng.uniform(0.05, 1.0, 6) * 2.0)
    np.testing.assert_array_equal(robot.d, sign[2] * rng.uniform(0.05, 1.0, 6) * 2.0)
    np.testing.assert_array_equal(robot.offset, np.zeros(6))


def test_random_joints_respect_limits_and_mix_special_angles() -> None:
    robot = sixr.Robot.puma560()
    q = random_joints(np.random.default_rng(1), robot, 2000, special=0.5)
    assert q.shape == (2000, 6)
    assert np.all((q >= robot.lower) & (q <= robot.upper))
    special = np.isin(q, [0.0, np.pi / 2, -np.pi / 2, np.pi])
    assert 0.3 < special.mean() < 0.5  # half drawn special, fewer where out of limits


def test_calibrated_arm_draws_its_documented_error() -> None:
    """calibrated_arm moves α, a, d, offset by U(±dev) (lengths ×L) in that order,
    keeps everything else, and a spherical-wrist arm becomes general."""
    nominal = sixr.Robot.puma560()
    dev = 1e-5
    cal = calibrated_arm(nominal, dev, np.random.default_rng(4))
    du = np.random.default_rng(4).uniform(-dev, dev, (4, 6))
    s0, s1 = nominal.spec(), cal.spec()
    L = nominal.scale
    assert np.array_equal(s1["alpha"], np.asarray(s0["alpha"]) + du[0])
    assert np.array_equal(s1["a"], np.asarray(s0["a"]) + du[1] * L)
    assert np.array_equal(s1["d"], np.asarray(s0["d"]) + du[2] * L)
    assert np.array_equal(s1["offset"], np.asarray(s0["offset"]) + du[3])
    assert np.array_equal(s1["base"], s0["base"]) and s1["convention"] == s0["convention"]
    assert nominal.solver == "spherical" and cal.solver == "general"
    # Every solution found (the generating q among them), FK-checked.
    q = np.random.default_rng(5).uniform(-np.pi, np.pi, (4, 6))
    T = cal.fk(q)
    sol = cal.ik(T)
    assert_ik_sound(cal, T, sol)
    assert_ik_complete(sol, q)
