"""Joint-space trajectories: analytic values, Rust vs the numpy reference, continuity,
the hybrid method's guarantees, scipy's splines, sampling (limits, time scaling, bad
input and the CLI: ``test_traj_limits.py``).

Expected values come from closed forms derived in the docstrings, from the independent
numpy reference (``sixr.reference.traj``), from scipy's splines when scipy is installed,
and from sampling (never from the piecewise form under test alone).

Size knob: the hypothesis profile of ``conftest.py`` (``HYPOTHESIS_PROFILE``), or
``SIXR_TRAJ_EXAMPLES`` to set the examples per property here.
"""

from __future__ import annotations

import pickle
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from sixr import reference as R
from sixr import traj
from traj_cases import DEG, assert_close, prop, random_move, random_points


# --------------------------------------------------------------------- analytic
class TestAnalytic:
    def test_paper_cubic_example(self) -> None:
        # 10° → 70° in 3 s: a2 = 3Δ/T² = 20 °/s², a3 = −2Δ/T³ = −40/9 °/s³.
        tr = traj.cubic(10 * DEG, 70 * DEG, 3.0)
        c = tr.coefficients[0, 0] / DEG
        np.testing.assert_allclose(c, [10, 0, 20, -40 / 9], rtol=1e-13, atol=1e-12)
        s = tr.sample([0.0, 1.5, 3.0])
        np.testing.assert_allclose(s.q[:, 0] / DEG, [10, 40, 70], rtol=1e-13)
        np.testing.assert_allclose(s.qd[:, 0] / DEG, [0, 30, 0], atol=1e-12)
        values, times = tr.peaks()
        assert values[0, 0] / DEG == pytest.approx(30.0, rel=1e-13)
        assert times[0, 0] == pytest.approx(1.5, rel=1e-8)
        # The acceleration jumps from rest: ±6Δ/T² = ±40 °/s² at the ends.
        assert s.qdd[0, 0] / DEG == pytest.approx(40.0, rel=1e-13)
        assert s.qdd[2, 0] / DEG == pytest.approx(-40.0, rel=1e-13)

    def test_quintic_rest_to_rest_closed_form(self) -> None:
        d, T = 1.3, 2.0
        tr = traj.quintic(0.0, d, T)
        t = np.linspace(0, T, 101)
        x = t / T
        s = tr.sample(t)
        assert_close(s.q[:, 0], d * (10 * x**3 - 15 * x**4 + 6 * x**5), 1e-13)
        assert_close(s.qd[:, 0], d / T * (30 * x**2 - 60 * x**3 + 30 * x**4), 1e-13)
        values, _ = tr.peaks()
        np.testing.assert_allclose(
            values[:, 0], [15 / 8 * d / T, 10 / np.sqrt(3) * d / T**2, 60 * d / T**3], rtol=1e-12
        )

    def test_lspb_textbook(self) -> None:
        d, T, b = 2.0, 4.0, 0.25
        tr = traj.lspb([0.0, 1.0], [d, 1.0], T, blend=b)
        v, a = d / (T * (1 - b)), d / (T**2 * b * (1 - b))
        s = tr.sample([0.5, 2.0, 3.5, 4.0])
        np.testing.assert_allclose(s.qd[:, 0], [a * 0.5, v, a * 0.5, 0.0], atol=1e-13)
        np.testing.assert_allclose(s.qdd[:3, 0], [a, 0.0, -a], atol=1e-13)
        assert s.q[1, 0] == pytest.approx(d / 2, abs=1e-14)
        # The joint with start == goal stays put, without NaN (the toolbox bug).
        assert np.all(s.q[:, 1] == 1.0) and np.all(s.qd[:, 1] == 0.0)

    def test_hybrid_timing_formulas(self) -> None:
        T, sig, b = 3.0, 0.5, 0.25
        tm = traj.hybrid_timing(T, switch=sig, blend=b)
        V = 1 / (T - 2 * b * T * (1 + sig) / 3)
        assert tm.cruise_speed == pytest.approx(V, rel=1e-15)
        assert tm.cruise_speed * T == pytest.approx(4 / 3, rel=1e-15)
        assert tm.switch_time == pytest.approx(sig * b * T)
        assert tm.ramp_time == pytest.approx(b * T)
        assert tm.peak_acceleration == pytest.approx(2 * V / (b * T))
        tr = traj.hybrid(10 * DEG, 70 * DEG, T)
        values, _ = tr.peaks()
        assert values[0, 0] / DEG == pytest.approx(60 * V, rel=1e-12)  # 26.67 °/s
        assert values[1, 0] / DEG == pytest.approx(60 * tm.peak_acceleration, rel=1e-12)


# ----------------------------------------------------------- Rust vs reference
Builder = Callable[[Any], Any]


def cases(rng: np.random.Generator, n: int) -> dict[str, Builder]:
    q0, qf = random_move(rng, n)
    T = float(rng.uniform(0.5, 6.0))
    k = int(rng.integers(2, 7))
    pts, times = random_points(rng, k, n)
    vel = rng.uniform(-2, 2, (k, n))
    v0, vf, a0, af = (rng.uniform(-1, 1, n) for _ in range(4))
    sw, bl = float(rng.uniform(0.05, 0.95)), float(rng.uniform(0.05, 0.5))
    deg_c = int(rng.integers(1, 6))
    ctrl = rng.uniform(-3, 3, (deg_c + 1 + int(rng.integers(0, 4)), n))
    return {
        "cubic": lambda m: m.cubic(q0, qf, T, v0=v0, vf=vf),
        "quintic": lambda m: m.quintic(q0, qf, T, v0=v0, vf=vf, a0=a0, af=af),
        "via_given": lambda m: m.via_cubic(pts, times, vel),
        "via_heuristic": lambda m: m.via_cubic(pts, times, "heuristic", v0=v0, vf=vf),
        "via_clamped": lambda m: m.via_cubic(pts, times, "continuous", v0=v0, vf=vf),
        "via_natural": lambda m: m.via_cubic(pts, times, "continuous", bc="natural"),
        "lspb": lambda m: m.lspb(q0, qf, T, blend=bl),
        "via_lspb": lambda m: m.via_lspb(pts, times, blend=bl),
        "bspline3": lambda m: m.bspline(pts, times, 3, v0=v0, vf=vf),
        "bspline5": lambda m: m.bspline(pts, times, 5, v0=v0, vf=vf, a0=a0, af=af),
        "bspline_control": lambda m: m.bspline(ctrl, T, deg_c, interpolate=False),
        "bspline_move": lambda m: m.bspline_move(q0, qf, T, blend=min(bl, 0.49)),
        "hybrid": lambda m: m.hybrid(q0, qf, T, switch=sw, blend=bl),
    }


METHODS = list(cases(np.random.default_rng(0), 2))


@pytest.mark.parametrize("method", METHODS)
@prop
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(1, 7))
def test_rust_matches_reference(method: str, seed: int, n: int) -> None:
    rng = np.random.default_rng(seed)
    build = cases(rng, n)[method]
    rust, ref = build(traj), build(R.traj)
    assert rust.duration == pytest.approx(ref.duration, rel=1e-14)
    assert rust.n_joints == ref.n_joints == n
    # Random times, inside and outside [0, T] (clamped), avoiding exact breakpoints.
    t = rng.uniform(-0.1 * rust.duration, 1.1 * rust.duration, 300)
    a, b = rust.sample(t), ref.sample(t)
    for x, y in zip(a[1:], b[1:], strict=True):
        assert_close(x, y, 1e-9)


# ------------------------------------------------------------------ continuity
def one_sided(tr: Any, t: float, eps: float) -> tuple[Any, Any]:
    return tr.sample(t - eps), tr.sample(t + eps)


def assert_continuous(tr: Any, orders: int, points: np.ndarray | None = None) -> None:
    """Sampled just left and right of every breakpoint (and `points`), the derivatives
    of order < `orders` agree to first order in the step."""
    T = tr.duration
    eps = 1e-7 * T
    dense = tr.sample(np.linspace(0, T, 4001))
    mags = [np.max(np.abs(x)) + 1e-300 for x in (dense.q, dense.qd, dense.qdd, dense.qddd)]
    ts = list(tr.breakpoints[1:-1]) + ([] if points is None else list(points))
    for b in ts:
        left, right = one_sided(tr, b, eps)
        for k in range(orders):
            jump = np.max(np.abs(left[k + 1] - right[k + 1]))
            # Continuous: |f(b+ε) − f(b−ε)| ≤ 2ε max|f'| (+ rounding); the jerk's own
            # derivative is not sampled, so it gets a relative bound.
            bound = 4 * eps * mags[k + 1] if k < 3 else 1e-4 * mags[3]
            assert jump <= bound + 1e-9 * mags[k], (tr.method, b, k, jump)


def assert_jumps(tr: Any, order: int) -> None:
    """Some breakpoint has a visible jump of derivative `order` (the check can fail)."""
    eps = 1e-7 * tr.duration
    dense = tr.sample(np.linspace(0, tr.duration, 2001))
    mag = np.max(np.abs(dense[order + 1]))
    jumps = [
        np.max(np.abs(np.subtract(*[s[order + 1] for s in one_sided(tr, b, eps)])))
        for b in tr.breakpoints[1:-1]
    ]
    assert max(jumps) > 1e-3 * mag


class TestContinuity:
    rng = np.random.default_rng(7)
    pts, times = random_points(rng, 6, 4)

    def test_via_cubic_c1_or_c2(self) -> None:
        for velocities, orders in (("heuristic", 2), ("continuous", 3)):
            tr = traj.via_cubic(self.pts, self.times, velocities)
            assert_continuous(tr, orders, self.times)
            s = tr.sample(self.times)
            assert_close(s.q, self.pts, 1e-13)  # passes through the points at their times
        assert_jumps(traj.via_cubic(self.pts, self.times, "heuristic"), 2)
        tr = traj.via_cubic(self.pts, self.times, "continuous", bc="natural")
        assert_continuous(tr, 3, self.times)
        s = tr.sample([0.0, self.times[-1]])
        assert_close(s.qdd, np.zeros_like(s.qdd), 1e-10)

    def test_given_velocities_are_met(self) -> None:
        vel = self.rng.uniform(-1, 1, self.pts.shape)
        tr = traj.via_cubic(self.pts, self.times, vel)
        assert_continuous(tr, 2, self.times)
        assert_close(tr.sample(self.times).qd, vel, 1e-12)

    def test_heuristic_rule(self) -> None:
        pts = np.array([0.0, 10.0, 5.0, 8.0, 11.0])
        times = np.array([0.0, 1.0, 2.0, 3.0, 5.0])
        qd = traj.via_cubic(pts, times, "heuristic").sample(times).qd[:, 0]
        # Slopes 10, −5, 3, 1.5: sign changes at points 1 and 2, mean at point 3.
        np.testing.assert_allclose(qd, [0.0, 0.0, 0.0, 2.25, 0.0], atol=1e-14)

    def test_lspb_c1_with_acceleration_jumps(self) -> None:
        tr = traj.via_lspb(self.pts, self.times, blend=0.4)
        assert_continuous(tr, 2)
        assert_jumps(tr, 2)
        s = tr.sample([0.0, self.times[-1]])
        assert_close(s.q, self.pts[[0, -1]], 1e-13)
        assert_close(s.qd, np.zeros_like(s.qd), 1e-13)

    def test_bsplines(self) -> None:
        for deg, orders in ((3, 3), (5, 4)):
            tr = traj.bspline(self.pts, self.times, deg)
            assert_continuous(tr, orders, self.times)
            assert_close(tr.sample(self.times).q, self.pts, 1e-12)
        for deg in range(1, 6):
            tr = traj.bspline(self.pts, 3.0, deg, interpolate=False)
            assert_continuous(tr, min(deg, 4))
            if deg <= 3:
                assert_jumps(tr, deg)

    def test_hybrid_c2_everywhere(self) -> None:
        for sw, bl in ((0.5, 0.25), (0.1, 0.5), (0.9, 0.05), (0.3, 0.4)):
            tr = traj.hybrid(self.pts[0], self.pts[-1], 2.7, switch=sw, blend=bl)
            tm = traj.hybrid_timing(2.7, switch=sw, blend=bl)
            switch_points = [tm.switch_time, tm.ramp_time, 2.7 - tm.ramp_time, 2.7 - tm.switch_time]
            np.testing.assert_allclose(
                tr.breakpoints[1:-1], np.unique(np.round(switch_points, 14)), rtol=1e-12
            )
            assert_continuous(tr, 3, np.array(switch_points))
            dense = tr.sample(np.linspace(0, 2.7, 1001))
            mags = [np.max(np.abs(y)) for y in dense[1:4]]
            assert np.all(tr.jumps() <= 1e-12 * np.array(mags))
            if sw != 0.5:
                assert_jumps(tr, 3)  # the jerk jumps at the switch (C2, not C3)


# -------------------------------------------------------- hybrid guarantees
class TestHybrid:
    def test_rest_to_rest_and_cubic_contrast(self) -> None:
        q0, qf, T = np.array([0.2, -1.0, 0.5]), np.array([1.4, 0.3, 0.5]), 3.0
        tr = traj.hybrid(q0, qf, T)
        s = tr.sample([0.0, T])
        assert_close(s.q, np.vstack([q0, qf]), 1e-14)
        assert np.max(np.abs(s.qd)) < 1e-13 and np.max(np.abs(s.qdd)) < 1e-12
        c = traj.cubic(q0, qf, T).sample([0.0, T])
        expect = np.broadcast_to(6 * np.abs(qf - q0)[:2] / T**2, (2, 2))
        np.testing.assert_allclose(np.abs(c.qdd[:, :2]), expect, rtol=1e-13)

    @pytest.mark.parametrize(
        ("sw", "bl"), [(0.5, 0.25), (0.2, 0.3), (0.8, 0.2), (0.5, 0.33), (0.05, 0.1)]
    )
    def test_constant_cruise_and_peak_below_cubic(self, sw: float, bl: float) -> None:
        d, T = 1.7, 2.0
        tr = traj.hybrid(0.0, d, T, switch=sw, blend=bl)
        tm = traj.hybrid_timing(T, switch=sw, blend=bl)
        cruise = tr.sample(np.linspace(tm.ramp_time, T - tm.ramp_time, 257))
        np.testing.assert_allclose(cruise.qd, d * tm.cruise_speed, rtol=1e-12)
        dense = tr.sample(np.linspace(0, T, 20001))
        peak = np.max(np.abs(dense.qd))
        assert peak == pytest.approx(d / (T * (1 - 2 * bl * (1 + sw) / 3)), rel=1e-12)
        assert bl * (1 + sw) < 0.5 and peak < 1.5 * d / T
        # Speed at the switch is the switch level; the speed never exceeds the cruise.
        assert tr.sample(tm.switch_time).qd[0] == pytest.approx(sw * d * tm.cruise_speed, rel=1e-12)
        assert np.all(np.diff(dense.qd[: len(dense.qd) // 2, 0]) >= -1e-12)

    def test_middle_is_the_documented_bspline(self) -> None:
        interpolate = pytest.importorskip("scipy.interpolate")
        T, sw, bl, d = 3.0, 0.4, 0.3, 2.5
        tm = traj.hybrid_timing(T, switch=sw, blend=bl)
        ts, tr_, V = tm.switch_time, tm.ramp_time, tm.cruise_speed * d
        h = tr_ - ts
        knots = np.r_[[ts] * 4, ts + h, T - ts - h, [T - ts] * 4]
        vel = np.array([sw * V, V, V, V, sw * V])
        c0 = sw * V * ts / 3  # the cubic start's distance at t_s
        ctrl = c0 + np.concatenate([[0.0], np.cumsum(vel * (knots[4:9] - knots[1:6]) / 3)])
        spl = interpolate.BSpline(knots, ctrl, 3)
        t = np.linspace(ts, T - ts, 301)
        s = traj.hybrid(0.0, d, T, switch=sw, blend=bl).sample(t)
        for k, y in enumerate((s.q, s.qd, s.qdd)):
            assert_close(y[:, 0], spl(t, nu=k), 1e-12)

    def test_bad_switch_and_blend(self) -> None:
        for sw in (0.0, 1.0, -0.2, 1.5, float("nan")):
            with pytest.raises(ValueError, match="switch"):
                traj.hybrid(0.0, 1.0, 1.0, switch=sw)
            with pytest.raises(ValueError, match="switch"):
                R.traj.hybrid(0.0, 1.0, 1.0, switch=sw)
        for bl in (0.0, 0.51):
            with pytest.raises(ValueError, match="blend"):
                traj.hybrid(0.0, 1.0, 1.0, blend=bl)


# ------------------------------------------------------------- scipy checks
class TestAgainstScipy:
    interpolate = pytest.importorskip("scipy.interpolate")
    rng = np.random.default_rng(11)
    pts, times = random_points(rng, 7, 3)

    def test_spline_matches_cubic_spline(self) -> None:
        v0, vf = np.array([0.1, 0.0, -0.3]), np.array([0.0, 0.5, 0.0])
        t = np.linspace(0, self.times[-1], 500)
        ref = self.interpolate.CubicSpline(self.times, self.pts, bc_type=((1, v0), (1, vf)))
        for tr in (
            traj.via_cubic(self.pts, self.times, "continuous", v0=v0, vf=vf),
            traj.bspline(self.pts, self.times, 3, v0=v0, vf=vf),
        ):
            s = tr.sample(t)
            assert_close(s.q, ref(t), 1e-12)
            assert_close(s.qd, ref(t, 1), 1e-11)
            assert_close(s.qdd, ref(t, 2), 1e-10)
        ref = self.interpolate.CubicSpline(self.times, self.pts, bc_type="natural")
        assert_close(
            traj.via_cubic(self.pts, self.times, "continuous", bc="natural").sample(t).q,
            ref(t),
            1e-12,
        )

    def test_quintic_spline_matches_make_interp_spline(self) -> None:
        ends = [
            np.array([0.2, -0.1, 0.0]),
            np.array([0.0, 0.3, 0.0]),
            np.array([1.0, 0.0, -1.0]),
            np.array([0.0, 0.0, 0.5]),
        ]
        ref = self.interpolate.make_interp_spline(
            self.times,
            self.pts,
            k=5,
            bc_type=([(1, ends[0]), (2, ends[2])], [(1, ends[1]), (2, ends[3])]),
        )
        t = np.linspace(0, self.times[-1], 500)
        s = traj.bspline(
            self.pts, self.times, 5, v0=ends[0], vf=ends[1], a0=ends[2], af=ends[3]
        ).sample(t)
        for k, y in enumerate(s[1:]):
            assert_close(y, ref(t, k), 1e-10 * 10**k)

    @pytest.mark.parametrize("deg", [1, 2, 3, 4, 5, 7])
    def test_control_points_match_bspline(self, deg: int) -> None:
        ctrl = self.rng.uniform(-2, 2, (deg + 4, 3))
        breaks = np.concatenate([[0.0], np.cumsum(self.rng.uniform(0.2, 1.0, 4))])
        knots = np.r_[[0.0] * deg, breaks, [breaks[-1]] * deg]
        ref = self.interpolate.BSpline(knots, ctrl, deg)
        t = np.linspace(0, breaks[-1], 400)
        s = traj.bspline(ctrl, breaks, deg, interpolate=False).sample(t)
        for k, y in enumerate(s[1:]):
            if k <= deg:
                assert_close(y, ref(t, k), 1e-11 * 10**k)


# ------------------------------------------------------------------- sampling
class TestSampling:
    tr = traj.hybrid([0.0, 1.0, 2.0], [1.0, -1.0, 2.0], 2.0)

    def test_shapes_scalar_and_empty(self) -> None:
        s = self.tr.sample(0.7)
        assert s.q.shape == s.qd.shape == s.qdd.shape == s.qddd.shape == (3,)
        assert np.ndim(s.t) == 0
        batch = self.tr.sample(np.array([0.7]))
        assert batch.q.shape == (1, 3) and np.array_equal(batch.q[0], s.q)
        assert self.tr.sample(np.zeros(0)).q.shape == (0, 3)
        assert self.tr.sample([0, 1, 2]).q.shape == (3, 3)  # lists, ints

    def test_clamping(self) -> None:
        s = self.tr.sample([-5.0, 0.0, 2.0, 7.0])
        np.testing.assert_array_equal(s.q[0], s.q[1])
        np.testing.assert_array_equal(s.q[2], s.q[3])
        np.testing.assert_array_equal(s.t, [-5.0, 0.0, 2.0, 7.0])

    def test_bad_times(self) -> None:
        for bad in ([0.0, np.nan], [[0.0, 1.0]], [np.inf]):
            with pytest.raises(ValueError, match=r"^t:"):
                self.tr.sample(bad)

    def test_large_batch_is_the_same_as_small(self) -> None:
        # Above the parallel threshold the work is split over threads.
        t = np.random.default_rng(1).uniform(0, 2, 300_000)
        big = self.tr.sample(t)
        for i in (0, 4097, 150_001, 299_999):
            one = self.tr.sample(t[i])
            for x, y in zip(big[1:], one[1:], strict=True):
                np.testing.assert_array_equal(x[i], y)

    def test_out_buffers_and_positions(self) -> None:
        t = np.linspace(-0.5, 2.5, 5000)
        ref = self.tr.sample(t)
        out = traj.Sample(t, *(np.full((5000, 3), np.nan) for _ in range(4)))
        got = self.tr.sample(t, out=out)
        for x, y, o in zip(got[1:], ref[1:], out[1:], strict=True):
            assert x is o
            np.testing.assert_array_equal(x, y)
        back = self.tr.sample(t[::-1], out=got)  # reuse, unsorted times
        np.testing.assert_array_equal(back.qd, ref.qd[::-1])
        np.testing.assert_array_equal(self.tr.positions(t), ref.q)
        np.testing.assert_array_equal(self.tr.positions(0.3), self.tr.sample(0.3).q)
        big = np.random.default_rng(2).uniform(0, 2, 200_000)
        np.testing.assert_array_equal(self.tr.positions(big), self.tr.sample(big).q)
        a = np.empty((5000, 3))
        bad = [
            [a, a, a, a],  # not distinct
            [np.empty((5000, 3)) for _ in range(3)],
            [np.empty((4999, 3)) for _ in range(4)],
            [np.empty((5000, 3), dtype=np.float32) for _ in range(4)],
            [np.empty((3, 5000)).T for _ in range(4)],
        ]
        for o in bad:
            with pytest.raises(ValueError, match="out"):
                self.tr.sample(t, out=o)
        with pytest.raises(ValueError, match="out"):
            self.tr.sample(0.5, out=out)

    def test_strided_and_float32_input(self) -> None:
        t32 = np.linspace(0, 2, 21, dtype=np.float32)
        ref = self.tr.sample(np.ascontiguousarray(t32[::2], dtype=np.float64))
        np.testing.assert_array_equal(self.tr.sample(t32[::2]).q, ref.q)
        np.testing.assert_array_equal(self.tr.sample(list(t32[::2])).q, ref.q)

    def test_pickle_and_pieces(self) -> None:
        back = pickle.loads(pickle.dumps(self.tr))
        assert back.method == "hybrid" and back.duration == self.tr.duration
        t = np.linspace(0, 2, 33)
        np.testing.assert_array_equal(back.sample(t).q, self.tr.sample(t).q)
        assert "hybrid" in repr(self.tr)
        with pytest.raises(AttributeError):
            self.tr.method = "x"  # type: ignore[misc]

    def test_retimed(self) -> None:
        slow = self.tr.retimed(4.0)
        assert slow.duration == 4.0
        assert_close(slow.sample(2.0).q, self.tr.sample(1.0).q, 1e-14)
        assert_close(slow.sample(2.0).qd, self.tr.sample(1.0).qd / 2, 1e-14)


@pytest.mark.parametrize("n", [1, 2, 6, 9, 13])
def test_any_number_of_joints_share_the_duration(n: int) -> None:
    rng = np.random.default_rng(n)
    q0, qf = random_move(rng, n)
    pts, times = random_points(rng, 4, n)
    for tr in (
        traj.cubic(q0, qf, 2.0),
        traj.hybrid(q0, qf, 2.0),
        traj.lspb(q0, qf, 2.0),
        traj.via_cubic(pts, times, "continuous"),
        traj.bspline(pts, times, 5),
    ):
        assert tr.n_joints == n
        s = tr.sample([0.0, tr.duration])
        assert s.q.shape == (2, n)
        # Every joint starts and ends together: all are at rest at both ends.
        if tr.method in ("cubic", "hybrid", "lspb"):
            assert_close(s.q, np.vstack([q0, qf]), 1e-13)
            assert_close(s.qd, np.zeros((2, n)), 1e-12)
