//! Closed-form IK of arms whose joint axes 2, 3 and 4 are parallel (Universal Robots
//! type): up to 8 solutions.
//!
//! # Derivation (internal modified DH, base and tool already removed)
//! Link i is `RotX(α_{i-1}) TransX(a_{i-1}) RotZ(θ_i) TransZ(d_i)`. Axes 2, 3, 4 are
//! parallel: `α2, α3 ∈ {0, π}`; write `c2 = cos α2 = ±1`, `c23 = cos α2 cos α3 = ±1`.
//!
//! * Frame 0' = `RotX(α0) TransX(a0)`. The flange pose `(R, p)` there is
//!   `R' = RotX(α0)ᵀ R`, `p' = RotX(α0)ᵀ p − a0 e_x`; axis 6 is `w = R' e_z` and
//!   `o = p' − d6 w`.
//! * Axes 2–4 share the direction `n(θ1) = RotZ(θ1) (0, −sin α1, cos α1)` (frame 0').
//!   Joints 2–4 turn about it, so they leave every point's coordinate along `n`
//!   unchanged: frame 4's origin has `n·o4 = d1 cos α1 + h`, `h = d2 + c2 d3 + c23 d4`,
//!   and axis 4 is `z4 = c23 n`. Writing the flange through frame 4
//!   (`o6 = o4 + R04 p46`, `R = R04 R46`) and projecting on `n` gives two equations in
//!   θ1 and θ5 alone (`sα = sin α`, `cα = cos α`):
//!   ```text
//!   n·w = c23 (cα4 cα5 − sα4 sα5 cos θ5)                                        (A)
//!   n·o = d1 cα1 + h + c23 (d5 cα4 + a5 sα4 sin θ5)  =: k0 + c23 a5 sα4 sin θ5   (H)
//!   ```
//!   (θ6 drops out: `n·R46 p46` is the z-coordinate of `p46` in frame 4.)
//! * `a5 = 0` (every UR arm): (H) reads `A cos θ1 + B sin θ1 = C` with
//!   `A = −sα1 o_y`, `B = sα1 o_x`, `C = k0 − cα1 o_z`: two θ1 roots
//!   `atan2(B, A) ± acos(C / √(A² + B²))` (the **shoulder**). (A) then gives
//!   `cos θ5`; `|sin θ5|` is read from `ν = R'ᵀ n` (axis 2 in frame 6, see below) as
//!   `√(|ν_xy|² − (cα5 cos θ5 sα4 + sα5 cα4)²) / |sα4|`, which stays accurate where
//!   `acos` is not (θ5 near 0 on a UR); the two signs are the **wrist**.
//! * `a5 ≠ 0`: (A) and (H) make `cos θ5 = X(θ1)` and `sin θ5 = Y(θ1)` affine in
//!   `(cos θ1, sin θ1)`; `X² + Y² = 1` is a degree-2 trigonometric polynomial in θ1
//!   (up to 4 real roots, solved like the spherical solver's quartic), each with one θ5
//!   (module `quartic`).
//! * θ6: axis 4 in frame 6 is `c23 ν` and also `RotZ(−θ6) v` with
//!   `v = RotX(−α5) RotZ(−θ5) RotX(−α4) e_z = (sα4 sin θ5, cα5 cos θ5 sα4 + sα5 cα4, ·)`,
//!   so `θ6 = angle(v_xy) − angle(c23 ν_xy)`.
//! * The planar part: in frame P = `T01 RotX(α1) TransX(a1)` (axis 2 = z through the
//!   origin), frame 4's origin lies at `a2 (cos θ2, sin θ2) + a3 (cos(θ2 + c2 θ3),
//!   sin(θ2 + c2 θ3))` in the xy plane and `R_P4 = RotZ(φ) RotX(α2 + α3)` with
//!   `φ = θ2 + c2 θ3 + c23 θ4`. With `(x, y)` and `φ` computed from the known
//!   `o4 = o6 − R R46ᵀ p46`, `cos θ3 = (x² + y² − a2² − a3²) / (2 a2 a3)` (the
//!   **elbow**, `θ3 = ±acos`), `θ2 = atan2(y, x) − atan2(a3 sin(c2 θ3), a2 + a3 cos θ3)`
//!   and `θ4 = c23 (φ − θ2 − c2 θ3)`.
//!
//! Applies when (see [`classify`](crate::ik::classify)) `|sin α2|, |sin α3| ≤ 1e-10`; axis 1 is not
//! parallel to axis 2, nor axis 5 to axis 4, nor axis 6 to axis 5
//! (`|sin α1|, |sin α4|, |sin α5| > 1e-6`: else θ1, θ5 or θ6 leaves the equations and
//! the arm has a continuum at every pose); and `a2, a3 ≠ 0` (else two of the parallel
//! axes coincide). a5 counts as zero below 1e-10·L.
//!
//! # Slots
//! * `a5 = 0`: `slot = 4·b1 + 2·b5 + b3`. `b1` is the shoulder (θ1 root; 0 is the
//!   `+acos` root), `b5` the wrist (0: `sin θ5 ≥ 0`), `b3` the elbow (0: `θ3 ≥ 0`).
//! * `a5 ≠ 0`: `slot = 2·k + b3`, `k` indexing the real θ1 roots sorted ascending
//!   in (−π, π], `b3` the elbow as above.
//!
//! # Singular sets
//! Never NaN. A double root of an equation (shoulder: `|C/R| = 1`, the wrist point on
//! the cylinder about axis 1 that `n·o = k0` allows; wrist: `sin θ5 = 0`; elbow
//! stretched or folded: `θ3 = 0, π`) gives two slots with the same configuration;
//! `closed::finish::finish_lanes` flags those singular from the Jacobian determinant.
//! Continua get representatives, flagged singular here: the wrist point `o` on axis 1
//! with `C = 0` (θ1 free), `v_xy = 0` (axis 6 parallel to axis 2, θ5 = 0 or π on a UR:
//! θ6 free), frame 4's origin on axis 2 (`|a2| = |a3|` folded: θ2 free). The free joint
//! takes its value from `q_ref`, else its zero — or the nearest value for which the
//! other joints exist (θ6: `feasible_theta6`).
//!
//! Near the UR wrist continuum (`|v_xy| < WRIST_NEAR`) the pose still fixes θ6, but
//! only to `e6` (the errors of `v` and `ν` over their lengths, ~1e-14/|sin θ5|): θ6 is
//! the pose's value, or with `q_ref` the value within `±WIDTH·e6` of it nearest the
//! reference (so `q_ref = q` returns q); it is free where turning it all round moves
//! the pose by less than the acceptance (`π |v_xy| ≤ FREE_TOL`) or where `e6` spans
//! the circle. Such slots are marked free (the reference is then used).
//! With `q_ref`, the same rule holds up to `|v_xy| < WRIST_REF` (slots not marked free):
//! near an elbow fold the pose is numerically on the continuum there too.
//!
//! # Evaluation and checks
//! The solver works on `(cos, sin)` pairs throughout (roots of `A cos θ + B sin θ = C`
//! as `φ ± h` by complex products, angle differences as products with conjugates) and
//! takes all 48 angles with one lane-wise atan2 at the end. All 8 candidates are
//! verified at once by a lane-wise FK that also returns the scaled Jacobian
//! determinant, which factorises for parallel axes (see `check_lanes`); the checks go
//! to `closed::finish::finish_lanes`.
//!
//! # Unreachable poses
//! With `approx`, an equation out of range (`|C/R| > 1`, `|cos θ5| > 1`,
//! `|cos θ3| > 1`) is clamped and the candidate marked approximate; the caller
//! (`closed::finish::finish_lanes`) moves it to the nearest reachable configuration. For
//! the `a5 ≠ 0` quartic without real roots, the θ1 where `|X² + Y² − 1|` is locally
//! smallest stand in for the roots (θ5 from the direction of `(X, Y)`).

use crate::frame::Frame;
use crate::ik::angles::{representatives, trig_solve, Cs, FREE_TOL, REACH_TOL, ROUNDING};
use crate::ik::closed::dispatch::ClosedForm;
use crate::ik::closed::finish::LaneCandidates;
use crate::ik::closed::lanes::{self, sub3, triple};
use crate::ik::wrap::wrap;
use crate::robot::{Joints, Link, Robot};
use crate::simd::L8;
use crate::trig;
use nalgebra::{Matrix3, Vector3};
use std::f64::consts::PI;

pub(crate) mod four;
mod quartic;
#[cfg(test)]
mod tests;
#[cfg(test)]
mod wrist_tests;

/// a5 below this times L counts as zero (the UR case).
const A5_ZERO: f64 = 1e-10;
/// `|v_xy|` (≈ |sα4 sin θ5|) below this: near the UR wrist continuum, where θ6 is
/// determined only to `e6` (see `wrist_theta6`); the four-pose kernel leaves these
/// poses to the per-pose solver. det J̃ is below `|v_xy|/4` there, so such slots are
/// flagged singular whatever the rule.
pub(super) const WRIST_NEAR: f64 = 1e-7;
/// `|v_xy|` below this with `q_ref`: θ6 is the value within `±WIDTH·e6` of the pose's
/// nearest the reference (the `WRIST_NEAR` rule without marking the slot free).
/// Near a wrist continuum that is also near an elbow fold, σ_min(J̃) is ~|v_xy| times
/// the fold's, so the pose can be numerically on the continuum (`π σ_min ≤ FREE_TOL`)
/// with `|v_xy|` ≈ 1e-6 ≫ `WRIST_NEAR`: the other joints of the continuum then move
/// ~1e3× θ6's error `e6` (~1e-9 there), and `q_ref = q` came back 1.4e-6 from q. The
/// reference is adopted only within `WIDTH·e6`, a change the pose does not resolve;
/// the four-pose kernel leaves these poses to the per-pose solver.
pub(super) const WRIST_REF: f64 = 1e-4;
/// θ6 is known to `±WIDTH·e6` (e6 its error bound).
const WIDTH: f64 = 4.0;

/// Constants of one arm with parallel axes 2, 3, 4, precomputed from its links.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParallelArm {
    links: [Link; 6],
    ca: [f64; 6],
    sa: [f64; 6],
    a: [f64; 6],
    d: [f64; 6],
    offset: [f64; 6],
    /// cos α2 = ±1.
    c2: f64,
    /// cos α3 = ±1.
    c3: f64,
    /// cos α2 · cos α3 = ±1.
    c23: f64,
    /// `d1 cos α1 + d2 + c2 d3 + c23 d4 + c23 d5 cos α4`.
    k0: f64,
    /// a5 ≠ 0: θ1 from a quartic.
    quartic: bool,
    scale: f64,
    /// Representatives when no `q_ref` is given: the joint zeros (θ = offset).
    fb_zero: [Cs; 6],
    /// Residuals at or below this (length units) are not polished: the arm's own
    /// deviation from its snapped geometry (`closed::deviation`); 0 for exact arms.
    polish_floor: f64,
}

/// One (θ1, θ5) pair.
#[derive(Debug, Clone, Copy)]
struct Pair {
    t1: Cs,
    t5: Cs,
    /// θ1 is free (a representative).
    free: bool,
    clamped: bool,
    /// Error bound of θ1 (radians).
    t1_err: f64,
    /// Absolute error bound of `sin θ5`.
    s5_err: f64,
}

#[inline]
fn dot(u: &Vector3<f64>, v: &Vector3<f64>) -> f64 {
    u.x * v.x + u.y * v.y + u.z * v.z
}

impl ParallelArm {
    /// Precomputes the constants of a chain classified as parallel (axes 2, 3, 4).
    pub fn new(l: &[Link; 6], scale: f64) -> Self {
        let c2 = if l[2].ca < 0.0 { -1.0 } else { 1.0 };
        let c3 = if l[3].ca < 0.0 { -1.0 } else { 1.0 };
        let c23 = c2 * c3;
        let h = l[1].d + c2 * l[2].d + c23 * l[3].d;
        Self {
            links: *l,
            ca: l.map(|x| x.ca),
            sa: l.map(|x| x.sa),
            a: l.map(|x| x.a),
            d: l.map(|x| x.d),
            offset: l.map(|x| x.offset),
            c2,
            c3,
            c23,
            k0: l[0].d * l[1].ca + h + c23 * l[4].d * l[4].ca,
            quartic: l[5].a.abs() > A5_ZERO * scale,
            scale,
            fb_zero: l.map(|x| Cs::of(x.offset)),
            polish_floor: 0.0,
        }
    }

    /// The arm with its polish floor set (see `closed::deviation`).
    pub(crate) fn with_polish_floor(mut self, floor: f64) -> Self {
        self.polish_floor = floor;
        self
    }

    /// True when a5 ≠ 0 and θ1 comes from a quartic (slots `2·k + b3`).
    pub fn is_quartic(&self) -> bool {
        self.quartic
    }

    /// The (θ1, θ5) pairs by pair index (`2·b1 + b5`, or the sorted quartic root).
    #[inline(always)]
    fn pairs(
        &self,
        rp: &Matrix3<f64>,
        w: &Vector3<f64>,
        o: &Vector3<f64>,
        fb: &[Cs; 6],
        approx: bool,
    ) -> [Option<Pair>; 4] {
        let (ca, sa) = (&self.ca, &self.sa);
        let c23 = self.c23;
        let sa45 = sa[4] * sa[5];
        let mut out = [None; 4];
        if !self.quartic {
            let Some(t1) = trig_solve(
                -sa[1] * o.y,
                sa[1] * o.x,
                self.k0 - ca[1] * o.z,
                self.scale,
                0.0,
                fb[0],
                approx,
            ) else {
                return out;
            };
            for (b1, r1) in t1.roots.iter().enumerate() {
                let nv = Vector3::new(sa[1] * r1.s, -sa[1] * r1.c, ca[1]);
                let x5 = (ca[4] * ca[5] - c23 * dot(&nv, w)) / sa45;
                let clamp5 = x5.abs() > 1.0 + REACH_TOL;
                if clamp5 && !approx {
                    continue;
                }
                let cos5 = x5.clamp(-1.0, 1.0);
                // |sin θ5| from ν = R'ᵀ n: accurate where acos(cos θ5) is not.
                let nu = rp.tr_mul(&nv);
                let t = ca[5] * cos5 * sa[4] + sa[5] * ca[4];
                let s5abs = (nu.x * nu.x + nu.y * nu.y - t * t).max(0.0).sqrt() / sa[4].abs();
                let t5 = Cs::unit(cos5, s5abs, 0.0).unwrap_or(Cs { c: 1.0, s: 0.0 });
                // ν's rounding and θ1's error through ν (|∂ν/∂θ1| ≤ |sα1|).
                let s5_err = (ROUNDING + sa[1].abs() * t1.err) / sa[4].abs();
                for (b5, sign) in [1.0, -1.0].iter().enumerate() {
                    out[2 * b1 + b5] = Some(Pair {
                        t1: *r1,
                        t5: t5.times(*sign),
                        free: t1.free,
                        clamped: t1.clamped || clamp5,
                        t1_err: t1.err,
                        s5_err,
                    });
                }
            }
        } else {
            out = self.quartic_pairs(rp, w, o, approx);
        }
        out
    }
}

/// FK residuals and scaled Jacobian determinants of 8 candidates (lane = slot).
///
/// With n the common direction of axes 2–4 (z_2), the scaled Jacobian determinant
/// factorises as `c23 · det_planar · (a0 · [n z4 z5] + a5 · [n z0 z4])` with
/// `det_planar = [n, o1 − o2, o1 − o3] / L²`, `a0 = [n, z0, o4 − o0] / L` and
/// `a5 = [n, z5, o4 − o5] / L` (checked against the full 6×6 determinant in the tests).
///
/// `share[l]` (odd lanes only): lane `l` is the second elbow of lane `l − 1`'s pair
/// with θ2 determined by the pose, and takes its frames 4 on from lane `l − 1`. The two
/// elbows of a pair have the same θ1, θ5 and θ6, hence the same frame 4 in the
/// target's construction (its origin from `(x, y)` and the height along n, its rotation
/// `R_P RotZ(φ) RotX(α2 + α3)` with `φ = θ2 + c2 θ3 + c23 θ4` for both, θ4 being
/// defined from φ); so frames 5, 6 and the tool, the residual, and the wrist factor
/// `a0 [n z4 z5] + a5 [n z0 z4]` of det J̃ are lane `l − 1`'s. Only `det_planar`
/// differs: `o2` (the elbow, axis 3's point) is lane `l`'s own, `o1` (frame 2's origin,
/// independent of θ2) the same in both, `o3` (frame 4's origin) lane `l − 1`'s.
/// Where θ2 is a representative (frame 4's origin on axis 2) the elbows reach frame 4
/// only within the acceptance, each its own way: not shared.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn check_lanes(
    robot: &Robot,
    links: &[Link; 6],
    cth: &[L8; 6],
    sth: &[L8; 6],
    target: &Frame,
    c3: f64,
    share: &[bool; 8],
    out: &mut LaneCandidates,
) {
    let (mut z, mut o) = ([[[0.0; 8]; 3]; 6], [[[0.0; 8]; 3]; 6]);
    let ch = lanes::chain(robot, links, cth, sth, &mut z, &mut o);
    out.residual = lanes::residuals(robot, &ch.cols, &ch.p, target, &out.present);
    let inv_l = 1.0 / robot.scale();
    let mut wrist = [0.0; 8];
    for l in 0..8 {
        let n = ch.axis(1, l);
        let (z0, z4, z5) = (ch.axis(0, l), ch.axis(4, l), ch.axis(5, l));
        let o4 = ch.point(4, l);
        let a0 = triple(&n, &z0, &sub3(&o4, &ch.point(0, l))) * inv_l;
        let a5 = triple(&n, &z5, &sub3(&o4, &ch.point(5, l))) * inv_l;
        wrist[l] = a0 * triple(&n, &z4, &z5) + a5 * triple(&n, &z0, &z4);
    }
    for l in 0..8 {
        let first = if share[l] { l - 1 } else { l };
        let n = ch.axis(1, l);
        let (o1, o2, o3) = (ch.point(1, l), ch.point(2, l), ch.point(3, first));
        let planar = triple(&n, &sub3(&o1, &o2), &sub3(&o1, &o3)) * (inv_l * inv_l);
        out.det[l] = c3 * planar * wrist[first];
        if share[l] {
            out.residual[l] = out.residual[first];
        }
    }
}

impl ParallelArm {
    /// The representative of θ6 on the UR wrist continuum (θ5 ∈ {0, π}, axis 6
    /// parallel to axes 2–4): the reference's value `reference` when the elbow has
    /// roots there, else the nearest value for which it has.
    ///
    /// `xy(cos θ6, sin θ6)` is the planar position (x, y) of frame 4's origin that the
    /// 2R sub-chain (a2, a3) must reach; turning θ6 moves it on a circle, so
    /// `|xy|² = |w|² + ρ² + R cos(θ6 − γ)` (w the centre, ρ the radius,
    /// `R = 2 |w| ρ`, from three evaluations). The elbow has roots where
    /// `(|a2| − |a3|)² ≤ |xy|² ≤ (|a2| + |a3|)²`: `|θ6 − γ|` in
    /// `[acos(hi), acos(lo)]`. The nearest feasible θ6 is on that set's boundary (an
    /// elbow double root, θ3 ∈ {0, π}). Where no θ6 is feasible, or |xy| does not
    /// depend on θ6, the reference stays.
    fn feasible_theta6(&self, reference: Cs, xy: impl Fn(f64, f64) -> (f64, f64)) -> Cs {
        let (a2, a3) = (self.a[2].abs(), self.a[3].abs());
        let (rmin2, rmax2) = ((a2 - a3) * (a2 - a3), (a2 + a3) * (a2 + a3));
        let (xr, yr) = xy(reference.c, reference.s);
        let dd_ref = xr * xr + yr * yr;
        if dd_ref >= rmin2 && dd_ref <= rmax2 {
            return reference;
        }
        let (x0, y0) = xy(1.0, 0.0);
        let (xp, yp) = xy(-1.0, 0.0);
        let (xh, yh) = xy(0.0, 1.0);
        let (wx, wy) = (0.5 * (x0 + xp), 0.5 * (y0 + yp));
        let (p1x, p1y) = (0.5 * (x0 - xp), 0.5 * (y0 - yp));
        let (p2x, p2y) = (xh - wx, yh - wy);
        let rho2 = 0.5 * (p1x * p1x + p1y * p1y + p2x * p2x + p2y * p2y);
        let (wp1, wp2) = (wx * p1x + wy * p1y, wx * p2x + wy * p2y);
        let r = 2.0 * (wp1 * wp1 + wp2 * wp2).sqrt();
        let base = wx * wx + wy * wy + rho2;
        if r.is_nan() || r <= 0.0 {
            return reference;
        }
        let (lo, hi) = ((rmin2 - base) / r, (rmax2 - base) / r);
        if !(lo <= 1.0 && hi >= -1.0) {
            return reference;
        }
        let (amin, amax) = (hi.clamp(-1.0, 1.0).acos(), lo.clamp(-1.0, 1.0).acos());
        let gamma = wp2.atan2(wp1);
        let off = wrap(reference.s.atan2(reference.c) - gamma);
        let a = off.abs();
        let target = if a < amin {
            amin
        } else if a > amax {
            amax
        } else {
            a
        };
        let sign = if off < 0.0 { -1.0 } else { 1.0 };
        Cs::of(gamma + sign * target)
    }
}

/// The θ6 to aim for near the UR wrist continuum: the pose's value `det6`, known to
/// `±width` — where a reference is given (`with_ref`), the value in that interval
/// nearest the reference `fb6`; where it is the whole circle (or `det6` is not
/// defined), `fb6` (the reference, or the joint's zero).
fn wrist_goal(det6: Option<Cs>, width: f64, fb6: Cs, with_ref: bool) -> Cs {
    match det6 {
        Some(d) if width < PI => {
            if !with_ref {
                return d;
            }
            let off = d.c * fb6.s - d.s * fb6.c;
            let off = off.atan2(d.c * fb6.c + d.s * fb6.s);
            if off.abs() <= width {
                fb6
            } else {
                d.add(Cs::of(width.copysign(off)))
            }
        }
        _ => fb6,
    }
}

impl ClosedForm for ParallelArm {
    #[inline(always)]
    fn polish_floor(&self) -> f64 {
        self.polish_floor
    }

    /// All candidates for the world pose `target`, lane = slot, each with its FK
    /// residual and Jacobian determinant; `q_ref` supplies representatives on
    /// continua (else the joint zeros). Compiled for AVX2 where the CPU has it (see
    /// `closed::dispatch::solve_dispatch`).
    #[inline(always)]
    fn solve_impl(
        &self,
        robot: &Robot,
        target: &Frame,
        flange: &Frame,
        q_ref: Option<&Joints>,
        approx: bool,
        out: &mut LaneCandidates,
    ) {
        let (ca, sa, a, d) = (&self.ca, &self.sa, &self.a, &self.d);
        let (c2, c23, l) = (self.c2, self.c23, self.scale);
        // Representatives for free joints: the reference, or q = 0.
        let fb = representatives(&self.fb_zero, &self.offset, q_ref);
        // Frame 0': R' = RotX(α0)ᵀ R, p' = RotX(α0)ᵀ p − a0 e_x.
        let (r, p) = (&flange.rot, &flange.pos);
        let mut rp = *r;
        for j in 0..3 {
            rp[(1, j)] = ca[0] * r[(1, j)] + sa[0] * r[(2, j)];
            rp[(2, j)] = -sa[0] * r[(1, j)] + ca[0] * r[(2, j)];
        }
        let pp = Vector3::new(
            p.x - a[0],
            ca[0] * p.y + sa[0] * p.z,
            -sa[0] * p.y + ca[0] * p.z,
        );
        let w = rp.column(2).into_owned();
        let o = pp - w * d[5];
        let pairs = self.pairs(&rp, &w, &o, &fb, approx);
        // Every slot's (cos, sin) pairs, structure of arrays: cth[j][slot].
        let mut cth = [[1.0; 8]; 6];
        let mut sth = [[0.0; 8]; 6];
        // Second elbows that share their pair's frames 4 on (see `check_lanes`).
        let mut share = [false; 8];
        for (ip, pair) in pairs.iter().enumerate() {
            let Some(pr) = pair else { continue };
            let (t1, t5) = (pr.t1, pr.t5);
            // θ6 from RotZ(−θ6) v = c23 ν, ν = R'ᵀ n: θ6 = angle(v) − angle(c23 ν).
            let nv = Vector3::new(sa[1] * t1.s, -sa[1] * t1.c, ca[1]);
            let nu = rp.tr_mul(&nv);
            let (vx, vy) = (t5.s * sa[4], ca[5] * t5.c * sa[4] + sa[5] * ca[4]);
            let (nx, ny) = (c23 * nu.x, c23 * nu.y);
            let vn = (vx * vx + vy * vy).sqrt();
            let near = vn < WRIST_NEAR;
            let t6 = if near {
                None
            } else {
                Cs::unit(nx, ny, FREE_TOL).and_then(|nn| Cs::unit(vx, vy, 0.0).map(|v| v.sub(nn)))
            };
            let wrist_free = t6.is_none();
            // With a reference, θ6 is also taken within its error of the pose's value
            // up to `WRIST_REF` (the slot stays regular: θ6 is determined there); the
            // reference matters there, so the dispatcher solves again with it.
            let ref_wrist = vn < WRIST_REF;
            out.reference_matters |= ref_wrist;
            let t6 = if q_ref.is_some() && ref_wrist {
                None
            } else {
                t6
            };
            let (c5, s5) = (t5.c, t5.s);
            // Planar part in frame P: rows r0, r1 of (RotZ(θ1) RotX(α1))ᵀ.
            let r0 = Vector3::new(t1.c, t1.s, 0.0);
            let r1 = Vector3::new(-t1.s * ca[1], t1.c * ca[1], sa[1]);
            let m0 = rp.tr_mul(&r0);
            let m1 = rp.tr_mul(&r1);
            // Frame 4's origin in frame 6 (u) and R46ᵀ e_x (g).
            let ux = a[4] * c5 + a[5];
            let uy = -a[4] * ca[5] * s5 + sa[5] * d[4];
            let uz = a[4] * sa[5] * s5 + d[5] + ca[5] * d[4];
            let u_of = |c6: f64, s6: f64| -Vector3::new(c6 * ux + s6 * uy, -s6 * ux + c6 * uy, uz);
            // Near the wrist continuum θ6 is known to ±WIDTH·e6 (free where that is the
            // whole circle) and exists only where the elbow has roots (diagnosis §1b).
            let t6 = match t6 {
                Some(t) => t,
                None => {
                    // e6: v's and ν's errors over their lengths (|ν_xy| ≈ |v_xy|).
                    let nnorm = (nx * nx + ny * ny).sqrt();
                    let ev = sa[4].abs() * pr.s5_err + ROUNDING;
                    let enu = ROUNDING + sa[1].abs() * pr.t1_err;
                    let e6 = ev / vn + enu / nnorm;
                    let det6 = Cs::unit(nx, ny, 0.0)
                        .and_then(|nn| Cs::unit(vx, vy, 0.0).map(|v| v.sub(nn)));
                    // Turning θ6 all round changes the pose by about π·|v_xy|: below
                    // the acceptance it is free (`FREE_TOL`, "numerically on a
                    // continuum"), whatever its rounding.
                    let width = if PI * vn <= FREE_TOL {
                        f64::INFINITY
                    } else {
                        WIDTH * e6
                    };
                    let goal = wrist_goal(det6, width, fb[5], q_ref.is_some());
                    self.feasible_theta6(goal, |c6, s6| {
                        let u = u_of(c6, s6);
                        let x = dot(&r0, &pp) - a[1] + dot(&m0, &u);
                        let y = dot(&r1, &pp) - sa[1] * d[0] + dot(&m1, &u);
                        (x, y)
                    })
                }
            };
            let (c6, s6) = (t6.c, t6.s);
            let u = u_of(c6, s6);
            let g = Vector3::new(
                c5 * c6 - s5 * ca[5] * s6,
                -c5 * s6 - s5 * ca[5] * c6,
                s5 * sa[5],
            );
            let x = dot(&r0, &pp) - a[1] + dot(&m0, &u);
            let y = dot(&r1, &pp) - sa[1] * d[0] + dot(&m1, &u);
            // φ = θ2 + c2 θ3 + c23 θ4 from R_P4 = RotZ(φ) RotX(α2 + α3).
            let phi = Cs::unit(dot(&m0, &g), dot(&m1, &g), 0.0).unwrap_or(Cs { c: 1.0, s: 0.0 });
            let dd = x * x + y * y;
            let k = (dd - a[2] * a[2] - a[3] * a[3]) / (2.0 * a[2] * a[3]);
            let clamp3 = k.abs() > 1.0 + REACH_TOL;
            if clamp3 && !approx {
                continue;
            }
            let ch = k.clamp(-1.0, 1.0);
            let half = Cs {
                c: ch,
                s: ((1.0 - ch) * (1.0 + ch)).sqrt(),
            };
            let on_axis2 = dd.sqrt() <= FREE_TOL * l;
            for (b3, sign) in [1.0, -1.0].iter().enumerate() {
                let t3 = half.times(*sign);
                let e = t3.times(c2); // angle of link 3 relative to link 2 in the plane
                                      // θ2 = angle(x, y) − angle(a2 + a3 cos e, a3 sin e).
                let t2 = if on_axis2 {
                    None
                } else {
                    Cs::unit(x, y, 0.0).and_then(|xy| {
                        Cs::unit(a[2] + a[3] * e.c, a[3] * e.s, 0.0).map(|b| xy.sub(b))
                    })
                };
                let free2 = t2.is_none();
                let t2 = t2.unwrap_or(fb[1]);
                // θ4 = c23 (φ − θ2 − c2 θ3).
                let t4 = phi.sub(t2).sub(e).times(c23);
                let slot = 2 * ip + b3;
                for (j, t) in [t1, t2, t3, t4, t5, t6].iter().enumerate() {
                    cth[j][slot] = t.c;
                    sth[j][slot] = t.s;
                }
                out.present[slot] = true;
                share[slot] = b3 == 1 && !free2;
                out.free[slot] = pr.free || wrist_free || free2;
                out.clamped[slot] = pr.clamped || clamp3;
            }
        }
        if !out.present.iter().any(|p| *p) {
            return;
        }
        check_lanes(robot, &self.links, &cth, &sth, target, self.c3, &share, out);
        // The angles in one lane-wise atan2 of the 32 distinct pairs: the two elbow
        // slots 2·pair + b3 share θ1, θ5 and θ6, and their θ3 differ in sign only
        // (θ3 = ±h; atan2 is odd in y, exactly).
        let mut ys = [0.0; 32];
        let mut xs = [1.0; 32];
        for (n, j) in [0, 4, 5, 2].into_iter().enumerate() {
            for ip in 0..4 {
                ys[4 * n + ip] = sth[j][2 * ip];
                xs[4 * n + ip] = cth[j][2 * ip];
            }
        }
        ys[16..24].copy_from_slice(&sth[1]);
        xs[16..24].copy_from_slice(&cth[1]);
        ys[24..32].copy_from_slice(&sth[3]);
        xs[24..32].copy_from_slice(&cth[3]);
        let angles = trig::atan2_lanes(&ys, &xs);
        for slot in 0..8 {
            let ip = slot / 2;
            out.theta[0][slot] = angles[ip];
            out.theta[4][slot] = angles[4 + ip];
            out.theta[5][slot] = angles[8 + ip];
            out.theta[2][slot] = if slot % 2 == 0 {
                angles[12 + ip]
            } else {
                -angles[12 + ip]
            };
        }
        out.theta[1].copy_from_slice(&angles[16..24]);
        out.theta[3].copy_from_slice(&angles[24..32]);
    }
}
