"""Path geometry of sixr.cartesian: exact segments, slerp, blends, sampling by tolerances.

Expected values come from independent formulas: positions on the segment by hand,
orientations from the quaternion slerp of ``sixr.reference.cartesian``.
"""

from __future__ import annotations

import numpy as np
import pytest

from sixr.cartesian import CartesianPath
from sixr.cartesian.geometry import rotation_angle, rotation_exp, rotation_log
from sixr.reference import cartesian as ref
from sixr.testing import random_rigid


def _poses(rng: np.random.Generator, n: int, scale: float = 1.0) -> np.ndarray:
    return np.stack([random_rigid(rng, scale) for _ in range(n)])


def test_line_samples_lie_on_the_segment_with_slerp_orientation() -> None:
    rng = np.random.default_rng(1)
    for _ in range(20):
        T = _poses(rng, 2, 0.8)
        L = 0.7
        path = CartesianPath(T, rotation_length=L)
        s = np.sort(rng.uniform(0, 1, 200))
        P = path.sample(s)
        p0, p1 = T[0, :3, 3], T[1, :3, 3]
        # Combined length of the one segment, by hand: |Δp| + L·angle.
        q0, q1 = ref.quat_from_matrix(T[0, :3, :3]), ref.quat_from_matrix(T[1, :3, :3])
        ang = 2 * np.arccos(min(1.0, abs(float(q0 @ q1))))
        assert path.length == pytest.approx(np.linalg.norm(p1 - p0) + L * ang, rel=1e-12)
        # On a single segment the local parameter is s itself.
        assert np.abs(P[:, :3, 3] - (p0 + s[:, None] * (p1 - p0))).max() < 1e-12
        expect = ref.quat_to_matrix(ref.quat_slerp(q0[None], q1[None], s))
        assert rotation_angle(P[:, :3, :3], expect).max() < 1e-12
        assert np.allclose(P[:, 3], [0, 0, 0, 1])


def test_via_poses_without_blend_are_passed_exactly_and_s_is_proportional_to_length() -> None:
    rng = np.random.default_rng(2)
    T = _poses(rng, 4)
    path = CartesianPath(T, rotation_length=0.5)
    assert np.abs(path.sample(path.vertex_s) - T).max() < 1e-12
    # Equal steps in s are equal steps of combined length (segment by segment).
    s = np.linspace(0, 1, 2001)
    P = path.sample(s)
    d = np.linalg.norm(np.diff(P[:, :3, 3], axis=0), axis=-1) + 0.5 * rotation_angle(
        P[:-1, :3, :3], P[1:, :3, :3]
    )
    inside = np.ones(d.size, bool)
    for v in path.vertex_s[1:-1]:
        inside &= ~((s[:-1] < v) & (s[1:] > v))
    assert np.allclose(d[inside], path.length / 2000, rtol=1e-6)


def test_reference_and_package_sample_the_same_path_with_blends() -> None:
    rng = np.random.default_rng(3)
    T = _poses(rng, 5)
    for blend in (0.0, 0.05, 0.3):
        path = CartesianPath(T, rotation_length=0.4, blend=blend)
        s = np.linspace(0, 1, 333)
        a = path.sample(s)
        b = ref.path_poses(T, s, 0.4, blend)
        assert np.abs(a[:, :3, 3] - b[:, :3, 3]).max() < 1e-12
        assert rotation_angle(a[:, :3, :3], b[:, :3, :3]).max() < 1e-10


def test_sampling_clamps_s_and_handles_pure_moves_and_turns() -> None:
    """Segments that only translate or only rotate (one of Δp, w zero), parameters
    outside [0, 1] (clamped to the ends), scalar input, and the errors on bad ``s``;
    expected values by hand and from the reference."""
    rng = np.random.default_rng(6)
    A = random_rigid(rng, 1.0)
    B = A.copy()
    B[:3, 3] += [0.3, -0.2, 0.1]  # translate only
    C = B.copy()
    C[:3, :3] = B[:3, :3] @ rotation_exp(np.array([0.0, 0.4, 0.0]))  # rotate only
    T = np.stack([A, B, C])
    for blend in (0.0, 0.05):
        path = CartesianPath(T, rotation_length=0.5, blend=blend)
        s = np.concatenate([[-0.5, 0.0], rng.uniform(0, 1, 300), [1.0, 2.0]])
        P = path.sample(s)
        b = ref.path_poses(T, s, 0.5, blend)
        assert np.abs(P[:, :3, 3] - b[:, :3, 3]).max() < 1e-12
        assert rotation_angle(P[:, :3, :3], b[:, :3, :3]).max() < 1e-12
        assert np.abs(P[0] - A).max() < 1e-15 and np.abs(P[-1] - C).max() < 1e-12
        one = path.sample(0.25)
        assert one.shape == (4, 4)
        assert np.array_equal(one, path.sample(np.array([0.1, 0.25]))[1])
    # On the translate-only segment the orientation stays A's (to rounding: the
    # poses are re-orthonormalised), on the rotate-only one the position C's.
    path = CartesianPath(T, rotation_length=0.5)
    first = path.sample(np.linspace(0, path.vertex_s[1], 50))
    assert rotation_angle(first[:, :3, :3], A[:3, :3]).max() < 1e-15
    second = path.sample(np.linspace(path.vertex_s[1], 1, 50))
    assert np.abs(second[:, :3, 3] - C[:3, 3]).max() < 1e-15
    for bad in (np.nan, np.inf, [[0.1, 0.2]]):
        with pytest.raises(ValueError, match="s:"):
            path.sample(bad)


def test_blend_is_c1_and_stays_on_the_segments_outside_its_window() -> None:
    rng = np.random.default_rng(4)
    T = _poses(rng, 3)
    r = 0.1
    path = CartesianPath(T, rotation_length=0.3, blend=r)
    plain = CartesianPath(T, rotation_length=0.3)
    ((w0, w1),) = path.blend_windows()
    s = np.linspace(0, 1, 4001)
    out = (s <= w0) | (s >= w1)
    assert np.abs(path.sample(s[out]) - plain.sample(s[out])).max() < 1e-12
    assert (w1 - w0) * path.length == pytest.approx(2 * r)
    # C1 at the window ends: one-sided difference quotients of position and of the
    # rotation agree (to the step).
    h = 1e-7
    for e in (w0, w1):
        Pm, P0, Pp = path.sample(np.array([e - h, e, e + h]))
        vl, vr = (P0[:3, 3] - Pm[:3, 3]) / h, (Pp[:3, 3] - P0[:3, 3]) / h
        assert np.abs(vl - vr).max() < 1e-5 * (1 + np.abs(vl).max())
        wl = rotation_log(Pm[:3, :3].T @ P0[:3, :3]) / h
        wr = rotation_log(P0[:3, :3].T @ Pp[:3, :3]) / h
        assert np.abs(wl - wr).max() < 1e-5 * (1 + np.abs(wl).max())
    # The blend leaves the corner: the via point itself is not on the path.
    corner = path.sample(path.vertex_s[1])
    assert np.linalg.norm(corner[:3, 3] - T[1, :3, 3]) > 1e-6 or r == 0


def test_grid_respects_the_steps() -> None:
    rng = np.random.default_rng(5)
    T = _poses(rng, 4, 2.0)
    for blend in (0.0, 0.2):
        path = CartesianPath(T, rotation_length=1.0, blend=blend)
        s = path.grid(0.05, 0.02)
        assert s[0] == 0.0 and s[-1] == 1.0 and np.all(np.diff(s) > 0)
        P = path.sample(s)
        dp = np.linalg.norm(np.diff(P[:, :3, 3], axis=0), axis=-1)
        da = rotation_angle(P[:-1, :3, :3], P[1:, :3, :3])
        assert dp.max() <= 0.05 * (1 + 1e-9) and da.max() <= 0.02 * (1 + 1e-9)
        assert np.all(np.isin(np.round(path.vertex_s, 12), np.round(s, 12)))
    # The reference grid of the unblended path is the same.
    path = CartesianPath(T, rotation_length=1.0)
    assert np.allclose(path.grid(0.05, 0.02), ref.grid(T, 1.0, 0.05, 0.02), atol=1e-12)


def test_so3_helpers_round_trip_including_near_pi() -> None:
    rng = np.random.default_rng(6)
    axes = rng.normal(size=(500, 3))
    axes /= np.linalg.norm(axes, axis=-1, keepdims=True)
    ang = np.concatenate([rng.uniform(0, np.pi, 496), [0.0, 1e-9, np.pi - 1e-9, np.pi]])
    w = axes * ang[:, None]
    back = rotation_log(rotation_exp(w))
    R1, R2 = rotation_exp(w), rotation_exp(back)
    assert np.abs(R1 - R2).max() < 1e-9
    assert np.allclose(np.linalg.norm(back, axis=-1), ang, atol=1e-7)


def test_bad_paths_raise_naming_the_argument() -> None:
    T = np.stack([np.eye(4), np.eye(4)])
    with pytest.raises(ValueError, match="equal"):
        CartesianPath(T, rotation_length=1.0)
    with pytest.raises(ValueError, match="at least 2"):
        CartesianPath(T[:1], rotation_length=1.0)
    with pytest.raises(ValueError, match="rotation_length"):
        CartesianPath(T, rotation_length=0.0)
    bad = np.stack([np.eye(4), np.eye(4)])
    bad[1, :3, 3] = 1.0
    bad[1, 0, 0] = 2.0
    with pytest.raises(ValueError, match="rigid"):
        CartesianPath(bad, rotation_length=1.0)
    good = np.stack([np.eye(4), np.eye(4), np.eye(4)])
    good[1, 0, 3], good[2, 1, 3] = 1.0, 1.0
    with pytest.raises(ValueError, match="blend"):
        CartesianPath(good, rotation_length=1.0, blend=[0.1, 0.2])
    with pytest.raises(ValueError, match="shape"):
        CartesianPath(np.zeros((2, 3, 3)), rotation_length=1.0)
    path = CartesianPath(good, rotation_length=1.0)
    with pytest.raises(ValueError, match="max_step"):
        path.grid(0.0, 0.1)
    with pytest.raises(ValueError, match="s:"):
        path.sample([np.nan])


def test_pose_deviation_kernel_matches_the_numpy_formula() -> None:
    # sixr._core.cartesian_deviation (the planner's midpoint check) against the
    # numpy formula (np.linalg.norm + rotation_angle) and the quaternion angle of
    # sixr.reference.cartesian: tiny, mid-size and near-π rotations, large offsets.
    from sixr import _core

    rng = np.random.default_rng(7)
    n = 3000
    A = _poses(rng, n, 500.0)
    B = A.copy()
    ang = np.concatenate([rng.uniform(0, 1e-7, n // 3), rng.uniform(0, 3, n // 3)])
    ang = np.concatenate([ang, np.pi - rng.uniform(0, 1e-3, n - ang.shape[0])])
    axis = rng.normal(size=(n, 3))
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    B[:, :3, :3] = A[:, :3, :3] @ rotation_exp(axis * ang[:, None])
    B[:, :3, 3] += rng.normal(0, 1.0, (n, 3)) * rng.uniform(0, 1, (n, 1)) ** 4
    L = 700.0
    got = _core.cartesian_deviation(A, B, L)
    dp = np.linalg.norm(A[:, :3, 3] - B[:, :3, 3], axis=-1)
    want = dp + L * rotation_angle(A[:, :3, :3], B[:, :3, :3])
    # Same formula, other summation order and arcsin: a few ulps where the angle is
    # well conditioned (below 2 rad; the planner checks angles of ~1e-3); towards π
    # arcsin near 1 amplifies an ulp of ‖Ra − Rb‖ (up to ~√ulp of angle), in
    # either implementation.
    err = np.abs(got - want)
    well = ang < 2.0
    assert np.all(err[well] <= 8 * np.spacing(want[well]))
    assert np.all(err[~well] <= L * 1e-7)
    assert np.mean(err == 0) > 0.5
    # The angle itself, independently: the quaternions' relative angle.
    qa, qb = ref.quat_from_matrix(A[:, :3, :3]), ref.quat_from_matrix(B[:, :3, :3])
    th = 2 * np.arccos(np.minimum(np.abs(np.sum(qa * qb, -1)), 1.0))
    mid = (ang > 1e-3) & (ang < 3)
    assert np.allclose((got - dp)[mid] / L, th[mid], atol=1e-9)
    with pytest.raises(ValueError, match="a, b"):
        _core.cartesian_deviation(A, B[:-1], L)


def test_midpoint_deviation_is_fk_sample_and_deviation_composed() -> None:
    # sixr._core.cartesian_midpoint_deviation (the planner's shortcut check in one
    # pass) against its three steps as separate calls on gathered arrays: the batch
    # FK of the joint midpoints, the path at the midpoint parameters and
    # cartesian_deviation; bit for bit, on a blended path through three poses with
    # rotation, for every gap and for a scattered subset (blocks and lane remainders).
    import sixr
    from sixr import _core

    robot = sixr.Robot.builtin("ur5")
    rng = np.random.default_rng(11)
    q0 = rng.uniform(-2, 2, 6)
    T = np.stack([robot.fk(q0 + d) for d in (0.0, 0.3, -0.2)])
    path = CartesianPath(T, rotation_length=robot.scale, blend=0.05 * robot.scale)
    m = 1037
    s = np.sort(np.concatenate([[0.0, 1.0], rng.uniform(0, 1, m - 2)]))
    q = q0 + np.cumsum(rng.normal(0, 1e-3, (m, 6)), axis=0)
    for gaps in (np.arange(m - 1), np.flatnonzero(rng.uniform(size=m - 1) < 0.4)):
        got = _core.cartesian_midpoint_deviation(
            robot._core, *path.segment_data(), s, q, gaps, path.rotation_length
        )
        F = robot.fk(0.5 * (q[gaps] + q[gaps + 1]))
        P = path.sample(0.5 * (s[gaps] + s[gaps + 1]))
        want = _core.cartesian_deviation(F, P, path.rotation_length)
        assert got.shape == gaps.shape and np.all(np.isfinite(want)) and want.max() > 1.0
        assert np.array_equal(got.view(np.int64), want.view(np.int64))
    with pytest.raises(ValueError, match="gap index"):
        _core.cartesian_midpoint_deviation(
            robot._core, *path.segment_data(), s, q, np.array([m - 1]), path.rotation_length
        )
