"""Forward kinematics and Jacobian: published values, numpy reference, finite differences."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import sixr
from sixr import reference
from sixr.testing import random_general_arm

# The paper's printed matrix (Guo et al., §II.E) for q = (0, 0, 30, 30, 30, 0) degrees.
PAPER_T = np.array(
    [
        [0.3995, -0.4330, -0.8080, -404.2436],
        [0.8080, -0.2500, 0.5335, 699.6833],
        [-0.4330, -0.8660, 0.2500, 436.5000],
        [0.0, 0.0, 0.0, 1.0],
    ]
)


def test_seed_reproduces_the_papers_printed_matrix() -> None:
    T = sixr.Robot.seed().fk(np.radians([0, 0, 30, 30, 30, 0]))
    # The paper prints 4 decimals: agreement to half a unit of the last digit.
    np.testing.assert_allclose(T, PAPER_T, atol=5e-5, rtol=0)


@pytest.mark.parametrize(
    ("name", "position"),
    [
        # Corke, Robotics Toolbox: p560.fkine(qz) = transl(0.4521, -0.15005, 0.4318).
        ("puma560", [0.4521, -0.15005, 0.4318]),
        # Universal Robots' DH calculator at q = 0.
        ("ur5", [-0.81725, -0.19145, -0.005491]),
        # ABB IRB 2400/10 calibration pose: (a1 + c3 + c4, 0, c1 + c2 − a2).
        ("irb2400", [0.940, 0.0, 1.455]),
    ],
)
def test_builtin_home_pose_matches_published_value(name: str, position: list[float]) -> None:
    T = sixr.Robot.builtin(name).fk(np.zeros(6))
    np.testing.assert_allclose(T[:3, 3], position, atol=5e-5)
    if name == "puma560":
        np.testing.assert_allclose(T[:3, :3], np.eye(3), atol=1e-12)


@pytest.mark.parametrize("convention", ["modified", "standard"])
@pytest.mark.parametrize("scale", [1.0, 1000.0])
def test_rust_equals_reference_on_random_robots(convention: str, scale: float) -> None:
    rng = np.random.default_rng(7)
    for _ in range(20):
        robot = random_general_arm(rng, scale, convention=convention, offsets=True, base_tool=True)
        q = rng.uniform(-np.pi, np.pi, (200, 6))
        q[:40] = rng.choice([0.0, np.pi / 2, -np.pi / 2, np.pi], (40, 6))
        T = robot.fk(q)
        T_ref = reference.fk(robot, q)
        # 1e-12 relative to the arm's length scale (positions) and absolute (rotations).
        np.testing.assert_allclose(T[:, :3, 3], T_ref[:, :3, 3], rtol=0, atol=1e-12 * robot.scale)
        np.testing.assert_allclose(T[:, :3, :3], T_ref[:, :3, :3], rtol=0, atol=1e-12)
        np.testing.assert_array_equal(T[:, 3], np.tile([0.0, 0, 0, 1], (200, 1)))


@given(
    q=st.lists(st.floats(-20.0, 20.0), min_size=6, max_size=6),
    seed=st.integers(0, 2**31),
    convention=st.sampled_from(["modified", "standard"]),
)
def test_property_rust_equals_reference(q: list[float], seed: int, convention: str) -> None:
    robot = random_general_arm(
        np.random.default_rng(seed), convention=convention, offsets=True, base_tool=True
    )
    np.testing.assert_allclose(
        robot.fk(q), reference.fk(robot, q), rtol=0, atol=1e-12 * robot.scale
    )


def test_batch_equals_single(builtin: sixr.Robot, rng: np.random.Generator) -> None:
    q = rng.uniform(-np.pi, np.pi, (5000, 6))  # crosses the parallel chunk boundaries
    T = builtin.fk(q)
    for i in (0, 1, 2047, 2048, 4095, 4999):
        np.testing.assert_array_equal(T[i], builtin.fk(q[i]))


def test_jacobian_equals_finite_differences_of_fk(rng: np.random.Generator) -> None:
    for convention in ("modified", "standard"):
        robot = random_general_arm(rng, convention=convention, offsets=True, base_tool=True)
        q = rng.uniform(-np.pi, np.pi, 6)
        J = robot.jacobian(q)
        h = 1e-6
        T0 = robot.fk(q)
        for j in range(6):
            dq = np.zeros(6)
            dq[j] = h
            Tp, Tm = robot.fk(q + dq), robot.fk(q - dq)
            v = (Tp[:3, 3] - Tm[:3, 3]) / (2 * h)
            dR = (Tp[:3, :3] - Tm[:3, :3]) / (2 * h)
            W = dR @ T0[:3, :3].T  # skew matrix of the angular velocity
            w = np.array([W[2, 1], W[0, 2], W[1, 0]])
            np.testing.assert_allclose(J[:3, j], v, atol=1e-7 * robot.scale)
            np.testing.assert_allclose(J[3:, j], w, atol=1e-7)


def test_jacobian_equals_reference(builtin: sixr.Robot, rng: np.random.Generator) -> None:
    q = rng.uniform(-np.pi, np.pi, (300, 6))
    np.testing.assert_allclose(
        builtin.jacobian(q), reference.jacobian(builtin, q), rtol=0, atol=1e-12 * builtin.scale
    )
    assert builtin.jacobian(q[0]).shape == (6, 6)


def test_base_and_tool_compose_as_documented(rng: np.random.Generator) -> None:
    base = np.array([[0, -1, 0, 0.5], [1, 0, 0, -0.2], [0, 0, 1, 0.1], [0, 0, 0, 1.0]])
    tool = np.array([[1, 0, 0, 0], [0, 0, -1, 0.05], [0, 1, 0, 0.2], [0, 0, 0, 1.0]])
    plain = sixr.Robot.puma560()
    spec = plain.spec()
    spec.update(base=base, tool=tool)
    framed = sixr.Robot.from_dh(**spec)
    q = rng.uniform(-np.pi, np.pi, (50, 6))
    np.testing.assert_allclose(framed.fk(q), base @ plain.fk(q) @ tool, atol=1e-14)


def test_standard_table_equals_its_modified_rewrite(rng: np.random.Generator) -> None:
    std = random_general_arm(rng, convention="standard", offsets=True)
    # Standard link i = modified link i+1 shifted: α'_i = α_{i-1}, a'_i = a_{i-1}.
    tail = np.eye(4)
    ca, sa = np.cos(std.alpha[5]), np.sin(std.alpha[5])
    tail[:3, :3] = [[1, 0, 0], [0, ca, -sa], [0, sa, ca]]
    tail[0, 3] = std.a[5]
    mod = sixr.Robot.from_dh(
        alpha=np.r_[0.0, std.alpha[:5]],
        a=np.r_[0.0, std.a[:5]],
        d=std.d,
        offset=std.offset,
        convention="modified",
        tool=tail,
    )
    q = rng.uniform(-np.pi, np.pi, (100, 6))
    np.testing.assert_allclose(std.fk(q), mod.fk(q), atol=1e-14)
