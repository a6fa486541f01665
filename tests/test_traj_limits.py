"""Joint-space trajectories: joint limits and time scaling, bad input, the CLI.

Expected values come from closed forms derived in the docstrings, the numpy reference
(``sixr.reference.traj``) and sampling (never from the piecewise form under test
alone). Size knob: ``SIXR_TRAJ_EXAMPLES`` or the hypothesis profile (``traj_cases``).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

import sixr
from sixr import traj
from traj_cases import IMPLS, assert_close, random_move, random_points


# ------------------------------------------------------------------- limits
class TestLimits:
    def test_exact_peaks_bound_dense_samples(self) -> None:
        rng = np.random.default_rng(3)
        pts, times = random_points(rng, 6, 5)
        for tr in (
            traj.bspline(pts, times, 5),
            traj.via_cubic(pts, times, "continuous"),
            traj.hybrid(pts[0], pts[-1], 2.0),
            traj.quintic(pts[0], pts[-1], 1.5),
        ):
            values, when = tr.peaks()
            t = np.linspace(0, tr.duration, 200001)
            s = tr.sample(t)
            for k, y in enumerate((s.qd, s.qdd, s.qddd)):
                dense = np.max(np.abs(y), axis=0)
                assert np.all(values[k] >= dense - 1e-12 * (1 + dense))
                # Dense sampling misses an interior peak only by O(step²).
                assert np.all(values[k] <= dense + 1e-3 * (1 + dense)), (tr.method, k)
                if k < 2:  # continuous orders: the value at the reported time is the peak
                    at = np.abs(np.diag(tr.sample(when[k])[k + 2]))  # joint j at its own time
                    np.testing.assert_allclose(at, values[k], rtol=1e-9, atol=1e-15)

    def test_zigzag_heuristic_has_finite_acceleration(self) -> None:
        # Every via point is an extremum: all via velocities are zero, and the velocity
        # vanishes at every breakpoint; its peaks are still finite, the jerk is not.
        pts = np.array([0.0, 1.0, -1.0, 2.0, 0.0])
        tr = traj.via_cubic(pts, [0.0, 1.0, 2.0, 3.0, 4.0], "heuristic")
        values, _ = tr.peaks()
        dense = tr.sample(np.linspace(0, 4, 40001))
        assert values[0, 0] == pytest.approx(np.max(np.abs(dense.qd)), rel=1e-6)
        assert values[1, 0] == pytest.approx(np.max(np.abs(dense.qdd)), rel=1e-9)
        assert np.isinf(values[2, 0])
        assert tr.check(vmax=10.0, amax=100.0).ok

    def test_check_reports_worst_violation(self) -> None:
        q0, qf, T = np.zeros(3), np.array([1.0, -2.0, 0.5]), 2.0
        tr = traj.cubic(q0, qf, T)
        rep = tr.check(vmax=[1.0, 1.0, 1.0], amax=[10.0, 2.0, np.inf])
        assert isinstance(rep, traj.LimitReport)
        v, a = rep.velocity, rep.acceleration
        assert v is not None and a is not None and rep.jerk is None
        # Peak speeds 1.5 |Δ| / T = 0.75, 1.5, 0.375 at T/2: joint 1 violates.
        np.testing.assert_allclose(v.ratios, [0.75, 1.5, 0.375], rtol=1e-12)
        assert (v.joint, v.ratio, v.ok) == (1, pytest.approx(1.5), False)
        assert v.time == pytest.approx(1.0, rel=1e-8)
        # Accelerations 6|Δ|/T² = 1.5, 3, 0.75 at the ends; joint 2 unlimited.
        np.testing.assert_allclose(a.ratios, [0.15, 1.5, 0.0], rtol=1e-12)
        assert a.joint == 1 and a.time in (0.0, 2.0)
        assert not rep.ok and rep.worst is not None
        assert rep.factor == pytest.approx(1.5, rel=1e-12)  # max(1.5, sqrt(1.5))
        assert "VIOLATED" in str(rep)
        assert traj.cubic(q0, qf, 4.0).check(vmax=1.0).ok

    @pytest.mark.parametrize("method", ["cubic", "quintic", "hybrid", "bspline5", "lspb"])
    def test_scaled_meets_limits_tightly(self, method: str) -> None:
        rng = np.random.default_rng(5)
        q0, qf = random_move(rng, 6)
        pts, times = random_points(rng, 5, 6)
        tr = {
            "cubic": lambda: traj.cubic(q0, qf, 1.0),
            "quintic": lambda: traj.quintic(q0, qf, 7.0),
            "hybrid": lambda: traj.hybrid(q0, qf, 2.0),
            "bspline5": lambda: traj.bspline(pts, times, 5),
            "lspb": lambda: traj.lspb(q0, qf, 3.0),
        }[method]()
        vmax, amax = rng.uniform(0.5, 2, 6), rng.uniform(1, 5, 6)
        jmax = None if method == "lspb" else rng.uniform(5, 30, 6)
        fast = tr.scaled(vmax=vmax, amax=amax, jmax=jmax)
        k = fast.duration / tr.duration
        # Independent: sampled derivatives of the scaled path stay within the limits…
        s = fast.sample(np.linspace(0, fast.duration, 100001))
        assert np.all(np.max(np.abs(s.qd), axis=0) <= vmax * (1 + 1e-9))
        assert np.all(np.max(np.abs(s.qdd), axis=0) <= amax * (1 + 1e-9))
        if jmax is not None:
            assert np.all(np.max(np.abs(s.qddd), axis=0) <= jmax * (1 + 1e-9))
        # …and one joint is at one of its limits (tight), to sampling accuracy.
        ratios = [np.max(np.abs(s.qd), axis=0) / vmax, np.max(np.abs(s.qdd), axis=0) / amax]
        if jmax is not None:
            ratios.append(np.max(np.abs(s.qddd), axis=0) / jmax)
        assert max(float(np.max(r)) for r in ratios) == pytest.approx(1.0, abs=1e-6)
        rep = fast.check(vmax=vmax, amax=amax, jmax=jmax)
        assert rep.ok and rep.factor == pytest.approx(1.0, rel=1e-9)
        # Same path: q_new(k t) = q(t).
        t = np.linspace(0, tr.duration, 50)
        assert_close(fast.sample(k * t).q, tr.sample(t).q, 1e-12)
        assert_close(fast.sample(k * t).qd * k, tr.sample(t).qd, 1e-10)

    def test_unboundable_jerk_and_missing_limits(self) -> None:
        tr = traj.lspb([0.0, 0.0], [1.0, 2.0], 1.0)
        rep = tr.check(jmax=100.0)
        assert rep.jerk is not None and np.isinf(rep.jerk.ratio) and not rep.ok
        with pytest.raises(ValueError, match="jmax"):
            tr.scaled(jmax=100.0)
        with pytest.raises(ValueError, match="vmax"):
            tr.check(vmax=[1.0, 0.0])
        with pytest.raises(ValueError, match="amax"):
            tr.check(amax=[1.0, 2.0, 3.0])
        with pytest.raises(ValueError, match="limits"):
            tr.scaled()

    def test_robot_limits_and_still_move(self) -> None:
        robot = sixr.Robot.from_dh(
            alpha=[0, -np.pi / 2, 0, -np.pi / 2, np.pi / 2, -np.pi / 2],
            a=[0, 0, 0.4, 0.03, 0, 0],
            d=[0.3, 0, 0, 0.4, 0, 0.08],
            vmax=np.full(6, 2.0),
            amax=np.full(6, 8.0),
        )
        q0, qf = np.zeros(6), np.array([1.0, -0.5, 2.0, 0.0, 0.3, 3.0])
        tr = traj.hybrid(q0, qf, 0.5).scaled(robot)
        assert tr.check(robot).ok and tr.check(traj.Limits.from_robot(robot)).ok
        assert tr.duration > 0.5
        still = traj.cubic(q0, q0, 1.0)
        assert still.scaled(vmax=1.0).duration == 1.0
        assert still.check(vmax=1.0).factor == 0.0


# ----------------------------------------------------------------- bad input
@pytest.mark.parametrize("m", IMPLS)
class TestBadInput:
    def test_durations(self, m: Any) -> None:
        for T in (0.0, -1.0, np.nan, np.inf, "3"):
            with pytest.raises(ValueError, match="duration"):
                m.cubic(0.0, 1.0, T)
            with pytest.raises(ValueError, match="duration"):
                m.hybrid(0.0, 1.0, T)

    def test_nan_and_lengths(self, m: Any) -> None:
        with pytest.raises(ValueError, match="q0"):
            m.quintic([0.0, np.nan], [1.0, 1.0], 1.0)
        with pytest.raises(ValueError, match="qf"):
            m.lspb([0.0, 1.0], [1.0, 2.0, 3.0], 1.0)
        with pytest.raises(ValueError, match="v0"):
            m.cubic([0.0, 1.0], [1.0, 2.0], 1.0, v0=[1.0, 2.0, 3.0])
        with pytest.raises(ValueError, match="points"):
            m.via_cubic([[0.0, np.nan], [1.0, 1.0]], [0.0, 1.0])
        with pytest.raises(ValueError, match="q0"):
            m.cubic(np.zeros(0), np.zeros(0), 1.0)
        with pytest.raises(ValueError, match="q0"):
            m.cubic(np.zeros((2, 2)), np.zeros((2, 2)), 1.0)

    def test_times(self, m: Any) -> None:
        pts = np.zeros((3, 2))
        for times in (
            [0.0, 1.0, 1.0],
            [0.0, 2.0, 1.0],
            [0.0, 1.0],
            [0.5, 1.0, 2.0],
            [0.0, np.nan, 1.0],
        ):
            with pytest.raises(ValueError, match="times"):
                m.via_cubic(pts, times)
            with pytest.raises(ValueError, match="times"):
                m.bspline(pts, times)
            with pytest.raises(ValueError, match="times"):
                m.via_lspb(pts, times)

    def test_degrees_and_point_counts(self, m: Any) -> None:
        pts = np.zeros((4, 2))
        with pytest.raises(ValueError, match="degree"):
            m.bspline(pts, [0, 1, 2, 3], degree=4)
        with pytest.raises(ValueError, match="points"):
            m.bspline(pts, 1.0, degree=5, interpolate=False)  # needs 6 control points
        with pytest.raises(ValueError, match="times"):
            m.bspline(np.zeros((6, 2)), [0.0, 1.0, 2.0], degree=3, interpolate=False)  # needs 4
        with pytest.raises(ValueError, match="points"):
            m.via_cubic(np.zeros((1, 2)), [0.0])
        with pytest.raises(ValueError, match="velocities"):
            m.via_cubic(pts, [0, 1, 2, 3], np.zeros((3, 2)))
        with pytest.raises(ValueError, match="velocities"):
            m.via_cubic(pts, [0, 1, 2, 3], "spline")
        with pytest.raises(ValueError, match="a0"):
            m.bspline(pts, [0, 1, 2, 3], degree=3, a0=1.0)
        with pytest.raises(ValueError, match="blend"):
            m.lspb(0.0, 1.0, 1.0, blend=0.7)

    def test_zero_length_move_is_constant(self, m: Any) -> None:
        q = np.array([0.3, -1.2, 2.0])
        t = np.linspace(-1, 3, 41)
        for tr in (
            m.cubic(q, q, 2.0),
            m.quintic(q, q, 2.0),
            m.lspb(q, q, 2.0),
            m.hybrid(q, q, 2.0),
            m.bspline_move(q, q, 2.0),
            m.via_cubic(np.vstack([q, q, q]), [0, 1, 2], "continuous"),
            m.bspline(np.vstack([q, q]), [0, 2.0], 5),
        ):
            s = tr.sample(t)
            np.testing.assert_allclose(s.q, np.broadcast_to(q, s.q.shape), atol=1e-14)
            for y in s[2:]:
                assert np.all(np.abs(y) < 1e-12)


# ----------------------------------------------------------------------- CLI
def test_cli_traj(tmp_path: Any, capsys: pytest.CaptureFixture[str]) -> None:
    from sixr.cli import main

    argv = ["traj", "--method", "cubic", "--q0", "10", "--qf", "70", "--duration", "3", "--degrees"]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "duration 3 s" in out and "30." in out  # peak 30 °/s
    assert main([*argv, "--vmax", "20"]) == 0
    out = capsys.readouterr().out
    assert "3 s -> 4.5 s" in out  # 1.5 · 60° / 20 °/s
    assert main(["traj", "--q0", "0", "--qf", "1", "--duration", "0"]) == 2
    assert "duration" in capsys.readouterr().err
