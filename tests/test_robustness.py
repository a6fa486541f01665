"""No input crashes the core: garbage poses get a status, extreme robots still answer.

A Rust panic would surface as ``pyo3_runtime.PanicException`` (a BaseException); these
tests fail on any exception at all.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import sixr

FLOATS = st.floats(allow_nan=True, allow_infinity=True, width=64)
ROBOTS = [sixr.Robot.builtin(n) for n in sixr.BUILTIN_MODELS]


@given(T=arrays(np.float64, (3, 4, 4), elements=FLOATS), which=st.integers(0, len(ROBOTS) - 1))
def test_garbage_poses_get_a_status(T: np.ndarray, which: int) -> None:
    robot = ROBOTS[which]
    for solver in robot.solvers:
        sol = robot.ik(T, solver)  # type: ignore[arg-type]
        assert sol.status.shape == (3,)
        assert set(sol.status.tolist()) <= {int(s) for s in sixr.Status}
        # Whatever is returned as valid is a genuine solution of a rigid pose.
        for i, k in zip(*np.nonzero(sol.valid), strict=True):
            assert np.isfinite(sol.q[i, k]).all() and sol.residual[i, k] <= 1e-10 * robot.scale


@given(
    T=arrays(np.float64, (2, 4, 4), elements=st.floats(-1e3, 1e3)),
    approx=st.booleans(),
)
def test_near_rigid_random_poses(T: np.ndarray, approx: bool) -> None:
    # Random rotations (QR of the random block) with random translations.
    P = np.zeros_like(T)
    for i in range(2):
        M = T[i, :3, :3] + np.eye(3) * 1e-3
        Q, R = np.linalg.qr(M)
        Q = Q * np.sign(np.diag(R) + 1e-300)
        if np.linalg.det(Q) < 0:
            Q[:, 0] *= -1
        P[i, :3, :3] = Q
        P[i, :3, 3] = T[i, :3, 3]
        P[i, 3] = [0, 0, 0, 1]
    robot = sixr.Robot.seed()
    sol = robot.ik(P, approximate=approx)
    assert ((sol.count == 0) == (sol.status == sixr.Status.UNREACHABLE)).all()


@given(
    scale=st.sampled_from([1e-200, 1e-139, 1e-8, 1.0, 1e8, 1e149, 1e200]),
    seed=st.integers(0, 2**32 - 1),
)
def test_extreme_robot_scales_answer(scale: float, seed: int) -> None:
    rng = np.random.default_rng(seed)
    args = (rng.uniform(-3, 3, 6), rng.uniform(-1, 1, 6) * scale, rng.uniform(-1, 1, 6) * scale)
    if not 1e-140 <= scale <= 1e150:
        # Beyond what the residuals' squares carry in float64: refused, naming the lengths.
        with pytest.raises(sixr.InvalidRobotError, match=r"parameter `(a|d)`.*outside"):
            sixr.Robot.from_dh(*args)
        return
    robot = sixr.Robot.from_dh(*args)
    q = rng.uniform(-3, 3, (4, 6))
    T = robot.fk(q)
    J = robot.jacobian(q)
    assert T.shape == (4, 4, 4) and J.shape == (4, 6, 6)
    sol = robot.ik(T)
    assert sol.q.shape[:1] == (4,)
