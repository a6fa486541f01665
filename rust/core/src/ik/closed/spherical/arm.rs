//! The position part of the spherical-wrist solver: θ1, θ2, θ3 from the wrist
//! centre, for each [`ArmCase`] (see the derivation in the [parent module](super)).

use super::SphericalArm;
use crate::ik::angles::{
    regular_roots, trig_decide, trig_quadratic_roots, trig_roots_with_sin, trig_solve, Cs,
    TrigRoots, FREE_TOL, ROUNDING,
};
use crate::ik::classify::ArmCase;
use crate::ik::solutions::POLISH_ABOVE;
use nalgebra::Vector3;

/// The (up to 4) solutions of the position part by lane (= arm slot `2·b1 + b2`):
/// θ1–θ3 as cos/sin per lane; absent lanes keep θ = 0.
#[derive(Debug, Clone, Copy)]
pub(super) struct ArmLanes {
    pub(super) tc: [[f64; 4]; 3],
    pub(super) ts: [[f64; 4]; 3],
    pub(super) ok: [bool; 4],
    pub(super) free: [bool; 4],
    pub(super) clamped: [bool; 4],
    /// A bound on the rotation error of frame 3 (radians) from the errors of θ1–θ3
    /// where the equations give one (the sum of their roots' `err`; 0 where not
    /// known): what the wrist's split may attribute to the arm's rounding
    /// (`wrist::split_toward`).
    pub(super) err: [f64; 4],
    /// The representative rule chose among solutions the pose cannot tell apart
    /// (see `LaneCandidates::reference_matters`).
    pub(super) reference_matters: bool,
}

impl ArmLanes {
    pub(super) fn none() -> Self {
        Self {
            tc: [[1.0; 4]; 3],
            ts: [[0.0; 4]; 3],
            ok: [false; 4],
            free: [false; 4],
            clamped: [false; 4],
            err: [0.0; 4],
            reference_matters: false,
        }
    }
    #[inline(always)]
    pub(super) fn set(&mut self, k: usize, th: [Cs; 3], free: bool, clamped: bool) {
        for i in 0..3 {
            (self.tc[i][k], self.ts[i][k]) = (th[i].c, th[i].s);
        }
        self.ok[k] = true;
        self.free[k] = free;
        self.clamped[k] = clamped;
    }
}

/// The zone of [`SphericalArm::height_zone`]: the wrist centre within this fraction
/// of `|f_xy|` from axis 1, where `√(1 − (C/R)²)`'s error `ε/sin h` exceeds the
/// invariant's (`sin h < HEIGHT_ZONE`).
const HEIGHT_ZONE: f64 = 1e-3;

/// The pose error (relative to the arm's scale) a representative may add where the
/// pose cannot tell solutions apart: half the polish threshold, so that such a
/// candidate is exact as it stands (a polish could move it along the near-continuum).
pub(super) const REP_BUDGET: f64 = 0.5 * POLISH_ABOVE;

/// Where [`SphericalArm::theta1_from`] lets a representative choose θ1: the wrist
/// centre so near axis 1 that the range of θ1 within [`REP_BUDGET`] (half-width
/// `REP_BUDGET·L/|r_xy|`) is at least 1e-9 rad (narrower is not worth choosing: the
/// 1e-9 rad to which solutions are compared), and inside the shoulder-height zone
/// ([`SphericalArm::height_zone`], `|r_xy| < HEIGHT_ZONE |f_xy|`), which the
/// four-pose kernel leaves to the per-pose solver.
#[inline(always)]
fn theta1_zone(r: &Vector3<f64>, f: &Vector3<f64>, l: f64) -> bool {
    let rxy2 = r.x * r.x + r.y * r.y;
    let reach = REP_BUDGET * l / 1e-9;
    rxy2 <= reach * reach && SphericalArm::height_zone(rxy2, f.x * f.x + f.y * f.y)
}

/// The lever of θ1 on the parallel-23 θ3 equation (see the error model of
/// [`crate::ik::angles`]): its C contains `dd = |g_xy|²`, g's planar part turning
/// with θ1 at the radius `|r_xy|`, so `|∂dd/∂θ1| ≤ 2 |g_xy| |r_xy|`.
#[inline(always)]
pub(super) fn theta1_lever(dd: f64, rx: f64, ry: f64) -> f64 {
    2.0 * dd.sqrt() * (rx * rx + ry * ry).sqrt()
}

impl SphericalArm {
    /// The lever of θ3 on the shoulder-intersecting θ2 equation (the height, see
    /// [`crate::ik::angles`]'s error model): f turns with θ3 only through
    /// `RotZ(θ3)(u_x, u_y)`, so each of `sα1 f_y`, `sα1 f_x`, `cα1 f_z` moves by at
    /// most `|u_xy|` per radian: `|∂(A, B, C)/∂θ3| ≤ 2 |u_xy|`.
    #[inline(always)]
    pub(super) fn theta3_lever_height(&self) -> f64 {
        2.0 * (self.up.x * self.up.x + self.up.y * self.up.y).sqrt()
    }

    /// The lever of θ3 on the shoulder-parallel θ2 equation (the distance): A, B are
    /// `2 a1 f_x`, `−2 a1 f_y`, C contains `|f|² + 2 d2 f_z` with
    /// `|f|² = |u'|² + a2² + 2 a2 (c3 u_x − s3 u_y)`: `≤ 2 (|a1| + |a2| + |d2|) |u_xy|`.
    #[inline(always)]
    fn theta3_lever_distance(&self) -> f64 {
        let uxy = (self.up.x * self.up.x + self.up.y * self.up.y).sqrt();
        2.0 * (self.a[1].abs() + self.a[2].abs() + self.d[1].abs()) * uxy
    }

    /// f(θ3) = T23 u in frame 2.
    #[inline(always)]
    pub(super) fn f_of(&self, t3: Cs) -> Vector3<f64> {
        let u = &self.up;
        let x = self.a[2] + t3.c * u.x - t3.s * u.y;
        let y = t3.s * u.x + t3.c * u.y;
        Vector3::new(
            x,
            self.ca[2] * y - self.sa[2] * u.z,
            self.sa[2] * y + self.ca[2] * u.z,
        )
    }

    /// g(θ2, θ3) = T12 f in frame 1.
    #[inline(always)]
    fn g_of(&self, t2: Cs, f: &Vector3<f64>) -> Vector3<f64> {
        let x = self.a[1] + t2.c * f.x - t2.s * f.y;
        let y = t2.s * f.x + t2.c * f.y;
        let z = f.z + self.d[1];
        Vector3::new(
            x,
            self.ca[1] * y - self.sa[1] * z,
            self.sa[1] * y + self.ca[1] * z,
        )
    }

    /// θ1 from `r − d1 e_z = RotZ(θ1) g`; free when g (and r) lie on axis 1 (the
    /// shoulder singularity), where θ1 takes its representative made feasible for the
    /// wrist ([`SphericalArm::feasible_theta1`]).
    ///
    /// Near axis 1 (`f` the wrist centre in frame 2, see [`theta1_zone`]) the pose
    /// fixes θ1 only to `~ε L/|r_xy|` (the angle between g_xy and r_xy, each exact to
    /// rounding): there the representative `fallback` is taken when it places W within
    /// [`REP_BUDGET`] of the pose (`|RotZ(fallback) g_xy − r_xy| ≤ REP_BUDGET·L`:
    /// θ1 turns g_xy about axis 1), an exact θ1 the pose cannot tell from the computed
    /// one, as [`SphericalArm::theta1_parallel23`] does for the parallel-23 case.
    /// With `q_ref = q` this gives q's θ1 where the computed one is off by up to
    /// that (a shoulder-intersecting arm with W 1e-8·L from axis 1: θ1 4e-8 off, and
    /// the wrist 1.2e-5 from q's after the polish), and marks `reference_matters`.
    #[inline(always)]
    fn theta1_from(
        &self,
        r: &Vector3<f64>,
        (g, f): (&Vector3<f64>, &Vector3<f64>),
        th23: (Cs, Cs),
        z6: &Vector3<f64>,
        fallback: Cs,
        reference_matters: &mut bool,
    ) -> (Cs, bool) {
        let l = self.scale;
        match Cs::between(g.x, g.y, r.x, r.y, FREE_TOL * l) {
            Some(t) => {
                if !theta1_zone(r, f, l) {
                    return (t, false);
                }
                *reference_matters = true;
                let ex = fallback.c * g.x - fallback.s * g.y - r.x;
                let ey = fallback.s * g.x + fallback.c * g.y - r.y;
                let budget = REP_BUDGET * l;
                if ex * ex + ey * ey <= budget * budget {
                    (fallback, false)
                } else {
                    (t, false)
                }
            }
            None => (self.feasible_theta1(th23.0, th23.1, z6, fallback), true),
        }
    }

    /// The representative of a free θ1 (wrist centre on axis 1, issue 16 §1b): the
    /// wrist reaches axis 6 (`z6`, in frame 0' of `r`) from axis 4 only where
    /// `M33 = z4 · z6 ∈ [cos(α4 + α5), cos(α4 − α5)]` (`c5 ∈ [−1, 1]`), and z4 turns
    /// with θ1 about axis 1: `z4 · z6 = A cos θ1 + B sin θ1 + C0` with
    /// `z4 = RotZ(θ1) v`, `v = RotX(α1) RotZ(θ2) RotX(α2) RotZ(θ3) RotX(α3) e_z`.
    /// The fallback when it is feasible, else the nearer root of the violated bound
    /// (the nearest feasible θ1), else (no θ1 feasible) the fallback.
    fn feasible_theta1(&self, t2: Cs, t3: Cs, z6: &Vector3<f64>, fallback: Cs) -> Cs {
        let (ca, sa) = (&self.ca, &self.sa);
        // RotZ(θ3) RotX(α3) e_z, then RotX(α2), RotZ(θ2), RotX(α1).
        let (x, y, z) = (t3.s * sa[3], -t3.c * sa[3], ca[3]);
        let (y, z) = (ca[2] * y - sa[2] * z, sa[2] * y + ca[2] * z);
        let (x, y) = (t2.c * x - t2.s * y, t2.s * x + t2.c * y);
        let (y, z) = (ca[1] * y - sa[1] * z, sa[1] * y + ca[1] * z);
        let a = x * z6.x + y * z6.y;
        let b = x * z6.y - y * z6.x;
        let c0 = z * z6.z;
        let (p, q) = (ca[4] * ca[5], (sa[4] * sa[5]).abs());
        let (lo, hi) = (p - q, p + q);
        let now = a * fallback.c + b * fallback.s + c0;
        let bound = if now < lo {
            lo
        } else if now > hi {
            hi
        } else {
            return fallback;
        };
        let Some(t) = trig_solve(a, b, bound - c0, 1.0, 0.0, fallback, false) else {
            return fallback;
        };
        // The root nearer the fallback (larger cosine of the difference).
        let [r0, r1] = t.roots;
        if r0.sub(fallback).c >= r1.sub(fallback).c {
            r0
        } else {
            r1
        }
    }

    /// Near the shoulder singularity (wrist centre near axis 1) the height equation of
    /// θ2 has a double root and `sin h = √(1 − (C/R)²)` loses half the digits. The
    /// rotation invariant `|r_xy|² = x2² + g_y²` (g = T12 f in frame 1, θ1 removed:
    /// `x2 = g_x`, `|x2| = |f_xy| sin h`, and `g_y = (cos α1 z − (f_z + d2))/sin α1`
    /// from `g_z = z`) gives `sin h = √(|r_xy|² − g_y²)/|f_xy|` to full relative
    /// precision there (both terms are below `|r_xy|²`). True where this formula is
    /// used: the wrist centre within `HEIGHT_ZONE · |f_xy|` of axis 1
    /// (`|r_xy|² < HEIGHT_ZONE² |f_xy|²`, so `sin h < HEIGHT_ZONE`); the four-pose
    /// kernel leaves those poses to the per-pose solver.
    #[inline(always)]
    pub(super) fn height_zone(rxy2: f64, fxy2: f64) -> bool {
        rxy2 < HEIGHT_ZONE * HEIGHT_ZONE * fxy2
    }

    /// θ1 of the parallel-23 case from `A cos θ1 + B sin θ1 = C` (its coefficients
    /// are the pose's, exact to rounding δ = `ROUNDING·L`; issue 16 §1c). Where
    /// `R = |sin α1| |r_xy| ≤ FREE_TOL·L` (W within the acceptance of axis 1) the
    /// pose may not tell θ1's: the representative `fb` is taken (free) when it
    /// satisfies the equation within [`REP_BUDGET`] (its pose error; θ2, θ3 then
    /// place W exactly), else the roots are computed (determined to δ/R), not a
    /// representative — only below δ is the equation noise (free, as
    /// [`trig_solve`]). Elsewhere [`trig_solve`] unchanged.
    fn theta1_parallel23(
        &self,
        (a, b, c): (f64, f64, f64),
        fb: Cs,
        approx: bool,
        reference_matters: &mut bool,
    ) -> Option<TrigRoots> {
        let l = self.scale;
        let r = (a * a + b * b).sqrt();
        if r.is_nan() || r > FREE_TOL * l || r <= ROUNDING * l {
            return trig_solve(a, b, c, l, 0.0, fb, approx);
        }
        *reference_matters = true;
        if (a * fb.c + b * fb.s - c).abs() <= REP_BUDGET * l {
            return trig_solve(a, b, c, l, 0.0, fb, approx);
        }
        let (d, _, in_range) = trig_decide(r, c, l, 0.0);
        regular_roots(a, b, c, r, d, in_range, approx)
    }

    /// All (up to 4) solutions of the position part, by arm slot `2·b1 + b2`.
    #[inline(always)]
    pub(super) fn arm(
        &self,
        r: &Vector3<f64>,
        z6: &Vector3<f64>,
        fb: &[Cs; 6],
        approx: bool,
        out: &mut ArmLanes,
    ) {
        let l = self.scale;
        let (ca, sa, a, d, up) = (&self.ca, &self.sa, &self.a, &self.d, &self.up);
        let z = r.z - d[0];
        let rho2 = r.x * r.x + r.y * r.y + z * z;
        match self.case {
            ArmCase::Parallel23 => {
                // Axis 2 in frame 1 is RotX(α1) e_z; the wrist centre's coordinate along
                // it is h = f3 + d2 for every θ2, θ3 (α2 = 0 mod π).
                let h = ca[2] * up.z + d[1];
                // The first equation: its coefficients are the pose's (δ = rounding).
                let eq1 = (-sa[1] * r.y, sa[1] * r.x, h - ca[1] * z);
                let Some(t1) =
                    self.theta1_parallel23(eq1, fb[0], approx, &mut out.reference_matters)
                else {
                    return;
                };
                for (b1, th1) in t1.roots.iter().enumerate() {
                    // w = RotZ(−θ1)(r − d1 e_z) = g; (gx, gy) = planar part of RotX(−α1) g.
                    let wx = th1.c * r.x + th1.s * r.y;
                    let wy = -th1.s * r.x + th1.c * r.y;
                    let gx = wx - a[1];
                    let gy = ca[1] * wy + sa[1] * z;
                    let dd = gx * gx + gy * gy;
                    let Some(t3) = trig_solve(
                        2.0 * a[2] * up.x,
                        -2.0 * a[2] * up.y,
                        dd - a[2] * a[2] - up.x * up.x - up.y * up.y,
                        l * l,
                        theta1_lever(dd, r.x, r.y) * t1.err,
                        fb[2],
                        approx,
                    ) else {
                        continue;
                    };
                    for (b2, th3) in t3.roots.iter().enumerate() {
                        let f = self.f_of(*th3);
                        // θ2 turns f's planar part onto (gx, gy).
                        let (th2, free2) = match Cs::between(f.x, f.y, gx, gy, FREE_TOL * l) {
                            Some(t) => (t, false),
                            None => (fb[1], true),
                        };
                        // A free θ1 (W on axis 1) leaves (gx, gy) unchanged to the
                        // acceptance; its representative must let the wrist reach
                        // axis 6, as in the other cases.
                        let th1 = if t1.free {
                            self.feasible_theta1(th2, *th3, z6, *th1)
                        } else {
                            *th1
                        };
                        out.set(
                            2 * b1 + b2,
                            [th1, th2, *th3],
                            t1.free || t3.free || free2,
                            t1.clamped || t3.clamped,
                        );
                        out.err[2 * b1 + b2] = t1.err + t3.err;
                    }
                }
            }
            ArmCase::ShoulderIntersecting | ArmCase::ShoulderParallel => {
                // θ3 first (2 roots), then θ2 (2 roots), then θ1 from the plane angle; the
                // two cases differ only in which equation fixes θ3 and which θ2.
                let intersecting = self.case == ArmCase::ShoulderIntersecting;
                let t3 = if intersecting {
                    // a1 = 0: ρ² = k3(θ3), the wrist centre's distance.
                    let k3c =
                        up.norm_squared() + a[2] * a[2] + d[1] * d[1] + 2.0 * d[1] * ca[2] * up.z;
                    let a3 = 2.0 * a[2] * up.x + 2.0 * d[1] * sa[2] * up.y;
                    let b3 = 2.0 * d[1] * sa[2] * up.x - 2.0 * a[2] * up.y;
                    let c3 = rho2 - k3c;
                    if self.polar_elbow
                        && Self::elbow_zone(c3 / (a3 * a3 + b3 * b3).sqrt())
                        && self.polar_arm(r, z, rho2, fb, out)
                    {
                        return;
                    }
                    trig_solve(a3, b3, c3, l * l, 0.0, fb[2], approx)
                } else {
                    // α1 = 0 or π: g_z = cos α1 (f3 + d2) = z, the height.
                    trig_solve(
                        sa[2] * up.y,
                        sa[2] * up.x,
                        ca[1] * z - d[1] - ca[2] * up.z,
                        l,
                        0.0,
                        fb[2],
                        approx,
                    )
                };
                let Some(t3) = t3 else {
                    return;
                };
                for (b2, th3) in t3.roots.iter().enumerate() {
                    let f = self.f_of(*th3);
                    let t2 = if intersecting {
                        // The height: z = sin α1 (f1 s2 + f2 c2) + cos α1 (f3 + d2).
                        trig_solve(
                            sa[1] * f.y,
                            sa[1] * f.x,
                            z - ca[1] * (f.z + d[1]),
                            l,
                            self.theta3_lever_height() * t3.err,
                            fb[1],
                            approx,
                        )
                    } else {
                        // The distance: ρ² = 2 a1 (f1 c2 − f2 s2) + k3.
                        let k3 = f.norm_squared() + a[1] * a[1] + d[1] * d[1] + 2.0 * d[1] * f.z;
                        trig_solve(
                            2.0 * a[1] * f.x,
                            -2.0 * a[1] * f.y,
                            rho2 - k3,
                            l * l,
                            self.theta3_lever_distance() * t3.err,
                            fb[1],
                            approx,
                        )
                    };
                    let Some(mut t2) = t2 else {
                        continue;
                    };
                    if intersecting && !t2.free && !t2.clamped {
                        let (a2, b2, c2) = (sa[1] * f.y, sa[1] * f.x, z - ca[1] * (f.z + d[1]));
                        let (rxy2, fxy2) = (r.x * r.x + r.y * r.y, f.x * f.x + f.y * f.y);
                        if Self::height_zone(rxy2, fxy2) {
                            let gy = (ca[1] * z - (f.z + d[1])) / sa[1];
                            let fxy = fxy2.sqrt();
                            let x2 = (rxy2 - gy * gy).max(0.0).sqrt();
                            let rr = (a2 * a2 + b2 * b2).sqrt();
                            t2.roots = trig_roots_with_sin(a2, b2, c2, rr, x2 / fxy);
                        }
                    }
                    for (b1, th2) in t2.roots.iter().enumerate() {
                        let g = self.g_of(*th2, &f);
                        let (th1, free1) = self.theta1_from(
                            r,
                            (&g, &f),
                            (*th2, *th3),
                            z6,
                            fb[0],
                            &mut out.reference_matters,
                        );
                        out.set(
                            2 * b1 + b2,
                            [th1, *th2, *th3],
                            t3.free || t2.free || free1,
                            t3.clamped || t2.clamped,
                        );
                        out.err[2 * b1 + b2] = t3.err + t2.err;
                    }
                }
            }
            ArmCase::Quartic => {
                let roots = self.quartic_theta3(rho2, z);
                for (slot, (t3, _double)) in roots.iter().flatten().enumerate() {
                    let th3 = Cs::of(*t3);
                    let f = self.f_of(th3);
                    let k3 = f.norm_squared() + a[1] * a[1] + d[1] * d[1] + 2.0 * d[1] * f.z;
                    let x = (rho2 - k3) / (2.0 * a[1]);
                    let y = (z - ca[1] * (f.z + d[1])) / sa[1];
                    // (f1 c2 − f2 s2, f1 s2 + f2 c2) = (x, y): θ2 turns f_xy onto (x, y).
                    let (th2, free2) = match Cs::between(f.x, f.y, x, y, FREE_TOL * l) {
                        Some(t) => (t, false),
                        None => (fb[1], true),
                    };
                    let g = self.g_of(th2, &f);
                    let (th1, free1) = self.theta1_from(
                        r,
                        (&g, &f),
                        (th2, th3),
                        z6,
                        fb[0],
                        &mut out.reference_matters,
                    );
                    out.set(slot, [th1, th2, th3], free1 || free2, false);
                }
            }
        }
    }

    /// Real roots θ3 of `F(θ3) = X² + Y² − f1² − f2²` (general Pieper arm), sorted, with
    /// a double-root flag. X = (ρ² − k3)/(2 a1), Y = (z − k4)/sin α1.
    fn quartic_theta3(&self, rho2: f64, z: f64) -> [Option<(f64, bool)>; 4] {
        let (ca, sa, a, d, up) = (&self.ca, &self.sa, &self.a, &self.d, &self.up);
        // Linear trigonometric forms α + β cos θ3 + γ sin θ3, as [α, β, γ].
        let f1 = [a[2], up.x, -up.y];
        let f2 = [-sa[2] * up.z, ca[2] * up.y, ca[2] * up.x];
        let f3 = [ca[2] * up.z, sa[2] * up.y, sa[2] * up.x];
        // |f|² = |u'|² + a2² + 2 a2 (c3 u'x − s3 u'y).
        let ff = [
            up.norm_squared() + a[2] * a[2],
            2.0 * a[2] * up.x,
            -2.0 * a[2] * up.y,
        ];
        let k3 = [
            ff[0] + a[1] * a[1] + d[1] * d[1] + 2.0 * d[1] * f3[0],
            ff[1] + 2.0 * d[1] * f3[1],
            ff[2] + 2.0 * d[1] * f3[2],
        ];
        let x = [
            (rho2 - k3[0]) / (2.0 * a[1]),
            -k3[1] / (2.0 * a[1]),
            -k3[2] / (2.0 * a[1]),
        ];
        let y = [
            (z - ca[1] * (f3[0] + d[1])) / sa[1],
            -ca[1] * f3[1] / sa[1],
            -ca[1] * f3[2] / sa[1],
        ];
        // F = p0 + p1 cos + q1 sin + p2 cos 2θ + q2 sin 2θ.
        let mut p = [0.0; 5];
        for (form, sign) in [(&x, 1.0), (&y, 1.0), (&f1, -1.0), (&f2, -1.0)] {
            let [al, be, ga] = *form;
            p[0] += sign * (al * al + 0.5 * (be * be + ga * ga));
            p[1] += sign * 2.0 * al * be;
            p[2] += sign * 2.0 * al * ga;
            p[3] += sign * 0.5 * (be * be - ga * ga);
            p[4] += sign * be * ga;
        }
        trig_quadratic_roots(&p, self.scale * self.scale)
    }
}

#[cfg(test)]
#[path = "arm_tests.rs"]
pub(super) mod tests;
