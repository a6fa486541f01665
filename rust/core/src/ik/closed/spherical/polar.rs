//! The seed robot's elbow near its double roots θ3 = 0, π (issue 16 §1d): θ1–θ3 as
//! the polar angles of the wrist centre about axis 2, to full precision, and the
//! representative of the near-continuum θ2 ∓ θ4 the pose cannot resolve there.

use super::arm::{ArmLanes, REP_BUDGET};
use super::SphericalArm;
use crate::ik::angles::Cs;
use crate::ik::classify::ArmCase;
use crate::robot::Link;
use nalgebra::Vector3;

/// The zone of [`SphericalArm::elbow_zone`]: a polar-elbow arm's θ3 equation within
/// this of its double root (`sin h < ELBOW_ZONE`, h = θ3's distance from it), where
/// `acos` loses the digits that θ2 is made of.
const ELBOW_ZONE: f64 = 1e-3;

impl SphericalArm {
    /// True for the seed robot's elbow geometry (issue 16 §1d): shoulder axes
    /// meeting (a1 = 0), `a2 = 0`, `u'_z = 0`, axes 2 and 3 orthogonal (`cos α2 = 0`),
    /// `d2 ≠ 0`, `u'_xy ≠ 0` (to 1e-14, so the terms neglected below stay under
    /// [`REP_BUDGET`]). Then, with `ψ = θ3 + atan2(u'_y, u'_x)` and `ρu = |u'_xy|`,
    /// `f(θ3) = ρu (cos ψ, 0, sin α2 sin ψ)`: the wrist centre turns about axis 2 at the
    /// radius `ρu |cos ψ|` — θ3 and θ2 are the polar angles of W about axis 2, and W
    /// lies on axis 2 at the θ3 double root (`cos ψ = 0`, a near-continuum θ2 ∓ θ4).
    pub(super) fn polar_elbow_of(
        case: ArmCase,
        l: &[Link; 6],
        a: &[f64; 6],
        d: &[f64; 6],
        up: &Vector3<f64>,
        scale: f64,
    ) -> bool {
        let tiny = 1e-14 * scale;
        let uxy = (up.x * up.x + up.y * up.y).sqrt();
        case == ArmCase::ShoulderIntersecting
            && a[2].abs() <= tiny
            && up.z.abs() <= tiny
            && l[2].ca.abs() <= 1e-14
            && d[1].abs() > 1e-3 * scale
            && uxy > 1e-3 * scale
            && l[1].sa.abs() > 1e-3
    }

    /// A polar-elbow arm's θ3 equation with `x = C/R` is in the zone of its double
    /// root (`sin h < ELBOW_ZONE`; NaN: true), where [`SphericalArm::polar_arm`]
    /// solves θ1–θ3 and the four-pose kernel leaves the pose to the per-pose solver.
    #[inline(always)]
    pub(super) fn elbow_zone(x: f64) -> bool {
        x.is_nan() || 1.0 - x * x < ELBOW_ZONE * ELBOW_ZONE
    }

    /// θ1–θ3 of a polar-elbow arm near the θ3 double root (issue 16 §1d), to full
    /// precision; false (nothing written) where the pose is out of reach beyond
    /// [`REP_BUDGET`] or W is near axis 1 (the general path decides there).
    ///
    /// Derivation. With `s = r − d1 e_z` and `v = RotZ(−θ1) s = (ℓ, v_y, z)` (ℓ the
    /// lateral offset, `ℓ² + v_y² = S² = |s_xy|²`), the wrist centre in frame 2
    /// before θ2 is `w = RotX(α1)ᵀ v − d2 e_z = RotZ(θ2) f(θ3)`:
    /// `w = (ℓ, m, −sα1 v_y + cα1 z − d2)`, `m = cα1 v_y + sα1 z`. Given ℓ this is
    /// solved exactly by polar angles: `θ2` the direction of `σ3 (ℓ, m)`, `ψ` that of
    /// `(σ3 |w_xy|, sgn(sα2) w_z)` (`σ3 = sgn cos ψ`, the θ3 branch), except for the
    /// radial mismatch `E = ||w| − ρu|`, from `|w|² = ρ² + d2² − 2 d2 (cα1 z − sα1 v_y)`
    /// zero at `v_y0 = (ρu² − ρ² − d2² + 2 d2 cα1 z)/(2 d2 sα1)` and at most the budget
    /// for `|v_y − v_y0| ≤ τ = budget ρu/|d2 sα1|`. So ℓ² may be anything in
    /// `[S² − (|v_y0| + τ)², S² − (|v_y0| − τ)²]`: near the double root (ℓ0 =
    /// √(S² − v_y0²) ~ ρu |cos ψ|) a band the pose cannot resolve — where the old
    /// chain took θ3 from `acos` (√ε) and then a near-free θ2 equation. The
    /// representative: ℓ where θ2 = `fb[1]` (`ℓ = m cos θ2 / sin θ2`) when that is
    /// in the band (on the slot of its sign, branch bit `b1`: ℓ ≥ 0 or < 0), else
    /// the roots `±ℓ0` (0 where ℓ0² is below its rounding). θ1 turns `(ℓ, v_y)` onto `s_xy`. Where `|w_xy|` is within
    /// the budget θ2 is free (any value is exact): `fb[1]`.
    pub(super) fn polar_arm(
        &self,
        r: &Vector3<f64>,
        z: f64,
        rho2: f64,
        fb: &[Cs; 6],
        out: &mut ArmLanes,
    ) -> bool {
        let l = self.scale;
        let (ca, sa, d, up) = (&self.ca, &self.sa, &self.d, &self.up);
        let budget = REP_BUDGET * l;
        let rho_u2 = up.x * up.x + up.y * up.y;
        let rho_u = rho_u2.sqrt();
        let d2s1 = d[1] * sa[1];
        let s = (r.x * r.x + r.y * r.y).sqrt();
        let vy0 = (rho_u2 - rho2 - d[1] * d[1] + 2.0 * d[1] * ca[1] * z) / (2.0 * d2s1);
        let av = vy0.abs();
        let tau = budget * rho_u / d2s1.abs();
        if av.is_nan() || av <= 1e-3 * l {
            return false;
        }
        let hi2 = (s - av + tau) * (s + av - tau);
        if hi2.is_nan() || hi2 < 0.0 {
            return false;
        }
        let lo2 = ((s - av - tau) * (s + av + tau)).max(0.0);
        // ℓ0² = (S − |v_y0|)(S + |v_y0|), the first factor without the cancellation:
        // with D = d2 sα1, Z = z − d2 cα1, v_y0 = (ρu² − S² − Z² − D²)/(2D), so
        // S − |v_y0| = ((ρu − S + |D|)(ρu + S − |D|) − Z²)/(2|D|) where v_y0 D < 0 and
        // ((S + |D| − ρu)(S + |D| + ρu) + Z²)/(2|D|) where v_y0 D > 0.
        let (dd, zz) = (d2s1.abs(), z - d[1] * ca[1]);
        let near = if vy0 * d2s1 < 0.0 {
            ((rho_u - s + dd) * (rho_u + s - dd) - zz * zz) / (2.0 * dd)
        } else {
            ((s + dd - rho_u) * (s + dd + rho_u) + zz * zz) / (2.0 * dd)
        };
        // Below its rounding (S carries ε·S from the pose, the factors ε·(S + ρu + |D|))
        // ℓ0 is noise: W on axis 2, ℓ0 = 0 (θ3 then from the exact height alone).
        let l02 = near * (s + av);
        let noise2 = 2.0 * f64::EPSILON * (s + rho_u + dd) * s;
        let l0 = if l02 <= noise2 && lo2 == 0.0 {
            0.0
        } else {
            l02.clamp(lo2, hi2).sqrt()
        };
        let sg = vy0.signum();
        let vy_of = |ell: f64| sg * ((s - ell) * (s + ell)).max(0.0).sqrt();
        let m_of = |vy: f64| ca[1] * vy + sa[1] * z;
        // ℓ of the representative θ2 (m depends on ℓ at second order only).
        let mut lf = l0;
        for _ in 0..2 {
            lf = m_of(vy_of(lf)) * fb[1].c / fb[1].s;
        }
        let fb_ok = lf.is_finite() && lf * lf >= lo2 && lf * lf <= hi2;
        let fb_slot = usize::from(lf < 0.0);
        let beta = Cs {
            c: up.x / rho_u,
            s: up.y / rho_u,
        };
        // The θ3 roots [φ + h, φ − h] have ψ = ±π/2 ± h with φ = atan2 of
        // sgn(d2 sα2) (u'_y, u'_x): cos ψ = −sgn(d2 sα2) sin h for the + root.
        let sign23 = (d[1] * sa[2]).signum();
        let sgn_a2 = sa[2].signum();
        let mut th = [[Cs { c: 1.0, s: 0.0 }; 3]; 4];
        let mut free = [false; 4];
        for b2 in 0..2 {
            let sigma3 = if b2 == 0 { -sign23 } else { sign23 };
            for b1 in 0..2 {
                let ell = if fb_ok && b1 == fb_slot {
                    lf
                } else if b1 == 0 {
                    l0
                } else {
                    -l0
                };
                let vy = vy_of(ell);
                let Some(th1) = Cs::between(ell, vy, r.x, r.y, 0.0) else {
                    return false;
                };
                let m = m_of(vy);
                let wz = -sa[1] * vy + ca[1] * z - d[1];
                let nxy = (ell * ell + m * m).sqrt();
                let (th2, free2) = if nxy <= budget {
                    (fb[1], true)
                } else {
                    let k = sigma3 / nxy;
                    (
                        Cs {
                            c: k * ell,
                            s: k * m,
                        },
                        false,
                    )
                };
                let k = 1.0 / (nxy * nxy + wz * wz).sqrt();
                let psi = Cs {
                    c: sigma3 * nxy * k,
                    s: sgn_a2 * wz * k,
                };
                let k3 = 2 * b1 + b2;
                th[k3] = [th1, th2, psi.sub(beta)];
                free[k3] = free2;
            }
        }
        if !th
            .iter()
            .flatten()
            .all(|t| t.c.is_finite() && t.s.is_finite())
        {
            return false;
        }
        for k in 0..4 {
            out.set(k, th[k], free[k], false);
        }
        out.reference_matters = true;
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fk::forward;
    use crate::ik::closed::spherical::arm::tests::{far, solver_of};
    use crate::ik::{polish, wrap, IkOptions, Solver, SolverKind, ACCEPT};
    use crate::models;
    use crate::robot::Joints;

    /// Issue 16 §1d: the seed robot with θ3 at and 1e-12 … 1e-4 from its double roots
    /// 0 and π (W on or near axis 2, a near-continuum θ2 ∓ θ4). Expected values: the
    /// generating q (FK made the pose). With `q_ref = q` q itself comes back (the
    /// reference picks the point the pose cannot resolve); without one a slot with
    /// q's determined joints θ1, θ3, θ5, θ6 (θ6 to O(δ)); every slot exact by FK. Before the polar
    /// solve: UNREACHABLE at 1e-8 on most poses, q lost with the reference at 1e-6.
    #[test]
    fn seed_elbow_at_its_double_roots_gives_q_back() {
        let (robot, model) = solver_of(models::seed());
        let solver = Solver::new(&model, SolverKind::Spherical).unwrap();
        let opts = IkOptions::default();
        let accept = ACCEPT * robot.scale();
        let mut next = crate::ik::test_uniform(0x5EED_E1B0_0D1D_0001);
        let mut tried = 0;
        for t3 in [0.0, std::f64::consts::PI] {
            for delta in [0.0, 1e-12, 1e-10, 1e-8, 1e-6, 1e-4] {
                for k in 0..12 {
                    let mut q: Joints = std::array::from_fn(|_| 3.0 * next());
                    q[2] = wrap(t3 + if k % 2 == 0 { delta } else { -delta });
                    // The wrist away from its own singularity (θ5 = 0, π), where θ6's
                    // O(δ) share of the null direction is divided by sin θ5.
                    q[4] = (0.5 + 2.0 * next().abs()).copysign(q[4]);
                    let target = forward(&robot, &q);
                    let with_ref = solver.solve(&target, Some(&q), &opts);
                    let plain = solver.solve(&target, None, &opts);
                    for sol in [&with_ref, &plain] {
                        assert!(sol.count() > 0, "θ3 = {}: no solution", q[2]);
                        for (_, qs) in sol.valid() {
                            let res = polish::residual(&robot, &target, qs);
                            assert!(res <= accept, "θ3 = {}: residual {res}", q[2]);
                        }
                    }
                    let best = with_ref
                        .valid()
                        .map(|(_, qs)| far(qs, &q, &[0, 1, 2, 3, 4, 5]))
                        .fold(f64::INFINITY, f64::min);
                    assert!(
                        best <= 1e-9,
                        "θ3 = {}: q with q_ref = q off by {best}",
                        q[2]
                    );
                    // Without one, a representative of q's near-continuum: q's
                    // determined joints θ1, θ3, θ5, θ6 — θ6 to O(δ): off the exact
                    // continuum its null direction turns θ6 by ~20 δ/sin θ5 per radian
                    // of θ2.
                    let on_it = plain.valid().any(|(_, qs)| {
                        far(qs, &q, &[0, 2, 4]) <= 1e-7 && far(qs, &q, &[5]) <= 1e-7 + 100.0 * delta
                    });
                    let seen: Vec<_> = plain
                        .valid()
                        .map(|(_, qs)| (far(qs, &q, &[0, 2, 4]), far(qs, &q, &[5])))
                        .collect();
                    assert!(on_it, "θ3 = {}: no representative of q: {seen:?}", q[2]);
                    tried += 1;
                }
            }
        }
        assert_eq!(tried, 144);
    }

    /// The polar solve by hand on the seed (normalised units, unit 1024; α1 = −90°,
    /// α2 = 90°, d1 = 366.5, d2 = 242, u' = (0, 356, 0)): with θ1–θ3 given,
    /// `g = (−356 s3 c2, 242 + 356 c3, 356 s3 s2)` and `r = RotZ(θ1) g + d1 e_z`
    /// (a0 = α0 = 0). Exactly at θ3 = 0, W is on axis 2: θ3 = 0 to rounding,
    /// θ1 = atan2(r_y, r_x) − π/2, θ2 free (the representative). At θ3 = 1e-9 with
    /// θ2's representative equal to the true θ2 the slot of that θ2 has θ1, θ2 to
    /// rounding and θ3 to full relative precision (acos gave 0 or 1.5e-8 there).
    #[test]
    fn polar_elbow_by_hand() {
        let (_, model) = solver_of(models::seed());
        let arm = model.spherical_arm().unwrap();
        assert!(arm.polar_elbow);
        let u = 1024.0;
        let (d1, d2, a3) = (366.5 / u, 242.0 / u, 356.0 / u);
        let r_of = |t1: f64, t2: f64, t3: f64| {
            let g = Vector3::new(
                -a3 * t3.sin() * t2.cos(),
                d2 + a3 * t3.cos(),
                a3 * t3.sin() * t2.sin(),
            );
            let (s1, c1) = t1.sin_cos();
            Vector3::new(c1 * g.x - s1 * g.y, s1 * g.x + c1 * g.y, g.z + d1)
        };
        let z6 = Vector3::new(0.0, 0.0, 1.0);
        let angle = |c: Cs| c.s.atan2(c.c);
        // On the double root.
        let (t1, t2) = (0.7, -1.1);
        let r = r_of(t1, t2, 0.0);
        let mut fb = arm.fb_zero;
        fb[1] = Cs::of(0.4);
        let mut out = ArmLanes::none();
        arm.arm(&r, &z6, &fb, false, &mut out);
        assert!(out.ok.iter().all(|o| *o) && out.reference_matters);
        for k in 0..4 {
            assert!(out.free[k], "slot {k}");
            assert!(
                out.ts[2][k].abs() < 1e-15 && out.tc[2][k] > 0.0,
                "slot {k}: θ3"
            );
            assert_eq!(
                (out.tc[1][k], out.ts[1][k]),
                (fb[1].c, fb[1].s),
                "slot {k}: θ2"
            );
            let th1 = Cs {
                c: out.tc[0][k],
                s: out.ts[0][k],
            };
            let want = r.y.atan2(r.x) - std::f64::consts::FRAC_PI_2;
            assert!(wrap(angle(th1) - want).abs() < 1e-15, "slot {k}: θ1");
        }
        // 1e-9 from it, the representative at the true θ2.
        let t3 = 1e-9;
        let r = r_of(t1, t2, t3);
        fb[1] = Cs::of(t2);
        let mut out = ArmLanes::none();
        arm.arm(&r, &z6, &fb, false, &mut out);
        let hit = (0..4).find(|&k| {
            let th2 = out.ts[1][k].atan2(out.tc[1][k]);
            wrap(th2 - t2).abs() < 1e-12
        });
        let k = hit.expect("a slot with the representative θ2");
        assert!(!out.free[k]);
        let th1 = out.ts[0][k].atan2(out.tc[0][k]);
        let th3 = out.ts[2][k].atan2(out.tc[2][k]);
        assert!(wrap(th1 - t1).abs() < 1e-14, "θ1 {th1}");
        assert!((th3 - t3).abs() < 1e-6 * t3, "θ3 {th3} vs {t3}");
    }
}
