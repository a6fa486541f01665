"""Time-optimal re-timing along a joint path (TOPP-RA in Rust).

Expected values: closed-form bang-bang/trapezoid durations, exact peaks from
``sixr.traj`` (polynomial roots, independent code), and toppra (PyPI) on the same
spline and grid.
"""

from __future__ import annotations

import logging

import numpy as np
import pytest

import sixr
from sixr.cartesian import retime


def _random_path(rng: np.random.Generator, m: int = 30) -> tuple[np.ndarray, np.ndarray]:
    # Jittered uniform knots (spacings between 0.5 and 1.5 times the mean).
    s = np.linspace(0, 1, m)
    s[1:-1] += rng.uniform(-0.25, 0.25, m - 2) / (m - 1)
    q = np.cumsum(rng.normal(0, 0.1, (m, 6)), 0)
    return s, q


def test_straight_joint_move_is_the_trapezoid() -> None:
    # q = s·Δ on every joint: a trapezoid at the slowest joint's limits.
    d = np.array([2.0, 1.0, 0.5, 0.2, 0.1, 0.05])
    s = np.linspace(0, 1, 11)
    vmax, amax = np.full(6, 1.0), np.full(6, 2.0)
    tp = retime(s, s[:, None] * d, vmax, amax)
    # Joint 1 binds: ramps of v/a = 0.5 s covering 0.25 rad each, cruise 1.5 rad at 1.
    assert tp.duration == pytest.approx(2.5, rel=1e-3)
    rep = tp.check(vmax=vmax, amax=amax)
    assert (
        rep.ok and rep.velocity is not None and rep.velocity.ratio == pytest.approx(1.0, abs=1e-3)
    )
    # Rest to rest, through every sample.
    end = tp.sample([0.0, tp.duration])
    assert np.allclose(end.qd, 0) and np.allclose(end.q[1], d)


def test_limits_hold_at_the_exact_peaks_and_one_is_active() -> None:
    rng = np.random.default_rng(11)
    for _ in range(10):
        s, q = _random_path(rng)
        vmax, amax = rng.uniform(0.5, 2, 6), rng.uniform(1, 5, 6)
        tp = retime(s, q, vmax, amax)
        rep = tp.check(vmax=vmax, amax=amax)  # exact peaks: polynomial roots
        assert rep.ok, rep
        assert tp.correction >= 1.0 and tp.correction < 1.01
        worst = max(rep.velocity.ratio, rep.acceleration.ratio)  # type: ignore[union-attr]
        assert worst > 0.995  # time-optimal: some limit is (nearly) reached
        # Dense sampling agrees with the exact peaks (never above them).
        t = np.linspace(0, tp.duration, 20001)
        smp = tp.sample(t)
        assert np.all(np.abs(smp.qd) <= vmax * (1 + 1e-9))
        assert np.all(np.abs(smp.qdd) <= amax * (1 + 1e-9))
        # The motion passes through the joint samples, at increasing times.
        t_k = np.interp(s, tp.grid, tp.times)
        assert np.abs(tp.sample(t_k).q - q).max() < 1e-9
        sk, sdk = tp.path_parameter(t_k)
        assert (
            np.allclose(sk, s, atol=1e-9) and sdk[0] == 0 and sdk[-1] == pytest.approx(0, abs=1e-12)
        )


def _toppra_duration(
    s: np.ndarray, q: np.ndarray, vmax: np.ndarray, amax: np.ndarray, grid: np.ndarray
) -> float:
    ta = pytest.importorskip("toppra", reason="toppra (test extra) is not installed here")
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    logging.getLogger("toppra").setLevel(logging.ERROR)
    path = ta.SplineInterpolator(s, q, bc_type="natural")  # the same interpolant
    cons = [
        constraint.JointVelocityConstraint(np.stack([-vmax, vmax], 1)),
        constraint.JointAccelerationConstraint(np.stack([-amax, amax], 1)),
    ]
    inst = algo.TOPPRA(cons, path, gridpoints=grid, parametrizer="ParametrizeConstAccel")
    return float(inst.compute_trajectory(0, 0).duration)


def test_duration_matches_toppra_on_20_random_paths() -> None:
    rng = np.random.default_rng(12)
    robot = sixr.Robot.seed()
    cases = []
    for _ in range(10):  # random joint paths
        s, q = _random_path(rng)
        cases.append((s, q))
    while len(cases) < 20:  # followed Cartesian lines of the seed robot
        q0 = rng.uniform(robot.lower, robot.upper) * 0.5
        T0 = robot.fk(q0)
        T1 = T0.copy()
        T1[:3, 3] += rng.normal(0, 60.0, 3)
        res = robot.cartesian_path([T0, T1], q_start=q0)
        if res.breaks == 0 and np.all(np.isfinite(res.q)):
            cases.append((res.s, res.q))
    for s, q in cases:
        vmax, amax = rng.uniform(0.5, 2, 6), rng.uniform(1, 5, 6)
        tp = retime(s, q, vmax, amax)
        ref = _toppra_duration(s, q, vmax, amax, tp.grid)
        assert tp.duration == pytest.approx(ref, rel=1e-2)
        assert tp.duration >= ref * (1 - 1e-4)  # same grid: sixr differs by its safety factor


def test_constant_tool_speed_and_where_it_must_slow() -> None:
    base = sixr.Robot.seed()
    robot = sixr.Robot.from_dh(**{**base.spec(), "vmax": np.full(6, 1.0), "amax": np.full(6, 20.0)})
    q0 = np.array([0.3, 0.2, 0.5, 0.4, 0.0, 0.1])
    T0 = robot.fk(q0)
    T = np.stack([T0.copy(), T0.copy()])
    T[0, :3, 3] += [-1.0, 0.0, -40.0]  # 1 mm beside the wrist singularity
    T[1, :3, 3] += [-1.0, 0.0, 40.0]
    q_start = robot.ik(T[0]).q[4]
    res = robot.cartesian_path(T, q_start=q_start)
    (sing,) = res.problems_of(sixr.cartesian.NearSingular)
    assert isinstance(sing, sixr.cartesian.NearSingular)
    speed = 20.0  # mm/s, far above what joints 4 and 6 allow near the singularity
    tp = res.retime(tool_speed=speed)
    assert tp.check(robot).ok
    slow = [d for d in tp.slowdowns if d.kind not in ("start", "stop")]
    assert len(slow) == 1, tp.slowdowns
    d = slow[0]
    assert d.s[0] <= sing.peak_s <= d.s[1]
    assert d.joint in (3, 5) and d.min_speed < speed
    # At the peak, the binding joint runs at its speed limit: tool speed × rate ≈ vmax.
    assert d.min_speed == pytest.approx(1.0 * res.path.length / sing.peak_rate, rel=0.05)
    # Elsewhere the tool moves at the requested speed (less the uniform safety factor).
    sd = tp.path_speed * res.path.length
    mid = (tp.grid > 0.1) & (tp.grid < d.s[0] - 0.05)
    assert tp.correction < 1.001
    assert np.allclose(sd[mid], speed / tp.correction, rtol=1e-9)


def test_retime_rejects_bad_input() -> None:
    s = np.linspace(0, 1, 5)
    q = np.zeros((5, 6))
    q[:, 0] = s
    with pytest.raises(ValueError, match="vmax"):
        retime(s, q, None, 1.0)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="amax"):
        retime(s, q, 1.0, -1.0)
    with pytest.raises(ValueError, match="strictly increasing"):
        retime(s[::-1], q, 1.0, 1.0)
    bad = q.copy()
    bad[2, 0] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        retime(s, bad, 1.0, 1.0)
    with pytest.raises(ValueError, match="tool_speed"):
        retime(s, q, 1.0, 1.0, tool_speed=0.0)


def _wavy(m: int) -> tuple[np.ndarray, np.ndarray]:
    """A smooth 6-joint path with a fast stretch (joint 2 turns near s = 0.6)."""
    s = np.linspace(0.0, 1.0, m)
    q = np.stack(
        [
            np.sin(2 * s),
            np.arctan(40 * (s - 0.6)),
            0.3 * s**2 - 0.5 * s,
            0.2 * np.cos(5 * s),
            s,
            -0.4 * s**3,
        ],
        1,
    )
    return s, q


def test_grouped_grid_keeps_the_limits_at_every_sample_and_between() -> None:
    # 6,001 samples > max_stages: runs of samples as stages, the limits of every
    # sample imposed; checked at the samples, at the exact peaks (polynomial roots
    # in sixr.traj) and densely.
    s, q = _wavy(6001)
    vmax, amax = np.array([2.0, 3.0, 1.0, 1.5, 2.5, 1.0]), np.array([5.0, 4.0, 3.0, 6.0, 8.0, 2.0])
    fine = retime(s, q, vmax, amax, max_stages=None)
    assert np.array_equal(fine.grid, s)
    for stages in (500, 2000):
        tp = retime(s, q, vmax, amax, max_stages=stages)
        assert tp.grid.shape[0] - 1 <= stages and np.all(np.isin(tp.grid, s))
        rep = tp.check(vmax=vmax, amax=amax)
        assert rep.ok, rep
        worst = max(rep.velocity.ratio, rep.acceleration.ratio)  # type: ignore[union-attr]
        assert worst > 0.995
        t = np.linspace(0, tp.duration, 40001)
        smp = tp.sample(t)
        assert np.all(np.abs(smp.qd) <= vmax * (1 + 1e-9))
        assert np.all(np.abs(smp.qdd) <= amax * (1 + 1e-9))
        # One polynomial per sample gap: at the samples' times the motion is at the
        # samples, and within the limits there.
        tk = tp.trajectory.breakpoints
        assert tk.shape == s.shape
        at = tp.sample(tk)
        assert np.abs(at.q - q).max() < 1e-9
        assert np.all(np.abs(at.qd) <= vmax * (1 + 1e-9))
        assert np.all(np.abs(at.qdd) <= amax * (1 + 1e-9))
        # The path parameter at the grid times is the grid.
        assert np.allclose(tp.path_parameter(tp.times)[0], tp.grid, atol=1e-12)
        # Fewer switching points: slower than the fine grid, by little.
        assert fine.duration * (1 - 1e-9) <= tp.duration <= fine.duration * 1.02


def test_grouped_grid_default_and_fine_grid_argument() -> None:
    s, q = _wavy(2500)
    vmax, amax = np.full(6, 2.0), np.full(6, 6.0)
    default = retime(s, q, vmax, amax)
    assert default.grid.shape[0] - 1 <= 2000
    same = retime(s, q, vmax, amax, max_stages=2000)
    assert default.duration == same.duration
    fine = retime(s, q, vmax, amax, max_stages=None)
    assert fine.grid.shape[0] == 2500
    # At most max_stages pieces: the fine grid unchanged (bit for bit).
    small_s, small_q = s[::2], q[::2]
    a = retime(small_s, small_q, vmax, amax)
    b = retime(small_s, small_q, vmax, amax, max_stages=None)
    assert a.duration == b.duration and np.array_equal(a.times, b.times)
    with pytest.raises(ValueError, match="max_stages"):
        retime(s, q, vmax, amax, max_stages=0)
    tp = retime(s, q, vmax, amax, max_stages=10)
    assert tp.grid.shape[0] - 1 <= 10 and tp.check(vmax=vmax, amax=amax).ok
    # Fewer pieces than max_stages: split to at most max_stages (min_stages = 2000).
    few = retime(s[::250], q[::250], vmax, amax, max_stages=100)
    assert 100 <= few.grid.shape[0] - 1 <= 110


def test_grouped_grid_against_toppra() -> None:
    # toppra on the same spline and the same (coarse) grid enforces the limits at
    # the grid points only: the grouped grid, which keeps every sample's, is slower.
    s, q = _wavy(3001)
    vmax, amax = np.full(6, 2.0), np.full(6, 6.0)
    tp = retime(s, q, vmax, amax, max_stages=300)
    ref = _toppra_duration(s, q, vmax, amax, tp.grid)
    fine = retime(s, q, vmax, amax, max_stages=None)
    assert tp.duration >= ref * (1 - 1e-4) and tp.duration >= fine.duration
    assert tp.duration == pytest.approx(fine.duration, rel=2e-2)


def _issue13_paths() -> list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
    # The 40 random walks of issue 13; main refused cases 14 and 18 ("the path speed
    # is zero on a whole stage"): the forward pass stopped at the last inner grid
    # point, leaving a rest-to-rest last stage.
    rng = np.random.default_rng(11)
    out = []
    for _ in range(19):
        m = int(rng.integers(2500, 12000))
        s = np.cumsum(rng.uniform(0.1, 1, m))
        s = (s - s[0]) / (s[-1] - s[0])
        q = np.cumsum(rng.normal(0, 0.01, (m, 6)), axis=0)
        out.append((s, q, rng.uniform(0.5, 3, 6), rng.uniform(2, 10, 6)))
    return [out[14], out[18]]


def test_path_stopped_before_its_last_stage_is_retimed() -> None:
    (s14, q14, v14, a14), (s18, q18, v18, a18) = _issue13_paths()
    # Fine grid (case 14 stops there too): toppra on the same spline and grid (with
    # the split point of the last stage). The comparison is before the uniform
    # correction, which these jagged paths need (≈ 2: the peaks between samples).
    fine = retime(s14, q14, v14, a14, max_stages=None)
    assert fine.grid.shape[0] == s14.shape[0] + 1  # the last piece split at its middle
    assert fine.path_speed[-3] == 0 and fine.path_speed[-2] > 0
    assert fine.check(vmax=v14, amax=a14).ok
    ref = _toppra_duration(s14, q14, v14, a14, fine.grid)
    bare = fine.duration / fine.correction
    assert bare == pytest.approx(ref, rel=1e-2) and bare >= ref * (1 - 1e-4)
    # The default grid (2,000 stages, every sample's limits): within the limits at
    # the exact peaks, and no faster than toppra on the fine grid (a grouped profile
    # is admissible there).
    for s, q, vmax, amax in [(s14, q14, v14, a14), (s18, q18, v18, a18)]:
        tp = retime(s, q, vmax, amax)
        assert tp.grid.shape[0] == 2002 and tp.path_speed[-3] == 0
        rep = tp.check(vmax=vmax, amax=amax)
        assert rep.ok, rep
        assert np.all(np.diff(tp.times) > 0) and np.isfinite(tp.duration)
        assert np.abs(tp.sample(tp.duration).q - q[-1]).max() < 1e-9
        lower = _toppra_duration(s, q, vmax, amax, np.unique(np.concatenate([s, tp.grid])))
        assert tp.duration / tp.correction >= lower * (1 - 1e-4)
