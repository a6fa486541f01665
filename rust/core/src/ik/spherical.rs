//! Closed-form IK of arms whose last three axes meet in one point (Pieper's class).
//!
//! # Derivation (internal modified DH, base and tool already removed)
//! The wrist centre `W` is the origin of frame 4 (= origin of frame 5, because
//! a4 = a5 = d5 = 0). With the flange pose `(R, p)`, `W = p − d6 · R e_z`, and
//! `W = T01 T12 T23 · u` with `u = (a3, −sin α3 · d4, cos α3 · d4)`.
//!
//! Writing `u' = u + d3 e_z`,
//! `f(θ3) = T23 u = RotX(α2) (a2 + c3 u'x − s3 u'y, s3 u'x + c3 u'y, u'z)` and
//! `g(θ2, θ3) = T12 f = RotX(α1) (a1 + c2 f1 − s2 f2, s2 f1 + c2 f2, f3 + d2)`.
//! With `r = RotX(α0)ᵀ W − a0 e_x` we have `r − d1 e_z = RotZ(θ1) g`, hence
//! * `|g|² = ρ² := |r − d1 e_z|²`, i.e. `ρ² = 2 a1 (f1 c2 − f2 s2) + k3(θ3)` with
//!   `k3 = |f|² + a1² + d2² + 2 d2 f3`;
//! * `g_z = z := r_z − d1`, i.e. `z = sin α1 (f1 s2 + f2 c2) + cos α1 (f3 + d2)`;
//! * `θ1 = atan2(r_y, r_x) − atan2(g_y, g_x)`.
//!
//! Every equation met below has the form `A cos θ + B sin θ = C`, solved as
//! `θ = atan2(B, A) ± acos(C / √(A² + B²))`; the `+` root is branch bit 0.
//!
//! The wrist: `M = RotX(α3)ᵀ R03ᵀ R = RotZ(θ4) RotX(α4) RotZ(θ5) RotX(α5) RotZ(θ6)`.
//! Its (3,3) entry gives `cos θ5 = (cos α4 cos α5 − M33) / (sin α4 sin α5)`; then θ4
//! from the third column and θ6 from the remaining rotation.
//!
//! # Slots
//! `slot = 4·b1 + 2·b2 + b3`: `b3` is the wrist flip (0: the root with sin θ5 ≥ 0,
//! i.e. θ5 = +acos, 1: θ5 = −acos); `b2` is the θ3 ("elbow") root; `b1` is the
//! other arm root, which depends on the arm's [`ArmCase`]:
//! * `Parallel23`: b1 picks the θ1 root ("shoulder"), b2 the θ3 root;
//! * `ShoulderIntersecting` / `ShoulderParallel`: b1 picks the θ2 root, b2 the θ3 root;
//! * `Quartic`: `2·b1 + b2` indexes the real θ3 roots sorted ascending in (−π, π].
//!
//! At a singular pose two slots may hold the same configuration (a double root), or a
//! representative of a continuum (θ5 = 0: θ4 is set from the reference, else to its
//! zero; axis 1 through the wrist centre: θ1 likewise). Singular flags come from the
//! Jacobian determinant of each solution (see `ik::SINGULAR_DET`).

//! # Computation
//! Every angle is carried as its (cos, sin) pair from the equation that fixes it (for
//! a root of `A cos θ + B sin θ = C`: `cos(φ ± h)`, `sin(φ ± h)` from `A/R`, `B/R`,
//! `C/R` and `√(1 − (C/R)²)`; for an angle between two vectors: their dot and cross
//! products), so the closed form calls no trigonometric function; angles come from
//! one `atan2` each at the end. Each solution is then checked by an FK chain built
//! from the same pairs (frames 1–3 shared by the two wrist flips), and its Jacobian
//! determinant comes from the spherical-wrist factorisation
//! `det J = det[z_i × (W − o_i)]_{i=1..3} · det[z4 z5 z6]`, whose wrist factor is
//! `sin α4 sin α5 sin θ5`.

pub use super::angles::FREE_TOL;
use super::angles::{representatives, trig_quadratic_roots, trig_solve, ClosedForm, Cs, REACH_TOL};
use super::classify::ArmCase;
use super::lanes::{self, cross3, sub3, triple, L8};
use super::LaneCandidates;
use crate::frame::Frame;
use crate::robot::{Joints, Link, Robot};
use crate::trig;
use nalgebra::{Matrix3, Vector3};

pub(crate) mod x4;

/// The (up to 4) solutions of the position part by lane (= arm slot `2·b1 + b2`):
/// θ1–θ3 as cos/sin per lane; absent lanes keep θ = 0.
#[derive(Debug, Clone, Copy)]
struct ArmLanes {
    tc: [[f64; 4]; 3],
    ts: [[f64; 4]; 3],
    ok: [bool; 4],
    free: [bool; 4],
    clamped: [bool; 4],
}

impl ArmLanes {
    fn none() -> Self {
        Self {
            tc: [[1.0; 4]; 3],
            ts: [[0.0; 4]; 3],
            ok: [false; 4],
            free: [false; 4],
            clamped: [false; 4],
        }
    }
    #[inline(always)]
    fn set(&mut self, k: usize, th: [Cs; 3], free: bool, clamped: bool) {
        for i in 0..3 {
            (self.tc[i][k], self.ts[i][k]) = (th[i].c, th[i].s);
        }
        self.ok[k] = true;
        self.free[k] = free;
        self.clamped[k] = clamped;
    }
}

/// Constants of one spherical-wrist arm, precomputed from its links.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SphericalArm {
    case: ArmCase,
    links: [Link; 6],
    ca: [f64; 6],
    sa: [f64; 6],
    a: [f64; 6],
    d: [f64; 6],
    offset: [f64; 6],
    /// u' = (a3, −sin α3 d4, cos α3 d4 + d3).
    up: Vector3<f64>,
    scale: f64,
    /// Representatives without a reference: every joint at q = 0.
    fb_zero: [Cs; 6],
}

impl SphericalArm {
    /// Precomputes the constants of a chain classified as spherical with `case`.
    pub fn new(l: &[Link; 6], scale: f64, case: ArmCase) -> Self {
        let up = Vector3::new(l[3].a, -l[3].sa * l[3].d, l[3].ca * l[3].d + l[2].d);
        Self {
            case,
            links: *l,
            ca: l.map(|x| x.ca),
            sa: l.map(|x| x.sa),
            a: l.map(|x| x.a),
            d: l.map(|x| x.d),
            offset: l.map(|x| x.offset),
            up,
            scale,
            fb_zero: l.map(|x| Cs::of(x.offset)),
        }
    }

    /// The arm case (how θ1–θ3 are solved).
    pub fn case(&self) -> ArmCase {
        self.case
    }

    /// f(θ3) = T23 u in frame 2.
    #[inline(always)]
    fn f_of(&self, t3: Cs) -> Vector3<f64> {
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

    /// θ1 from `r − d1 e_z = RotZ(θ1) g`; free when g (and r) lie on axis 1.
    #[inline(always)]
    fn theta1_from(&self, r: &Vector3<f64>, g: &Vector3<f64>, fallback: Cs) -> (Cs, bool) {
        match Cs::between(g.x, g.y, r.x, r.y, FREE_TOL * self.scale) {
            Some(t) => (t, false),
            None => (fallback, true),
        }
    }

    /// All (up to 4) solutions of the position part, by arm slot `2·b1 + b2`.
    #[inline(always)]
    fn arm(&self, r: &Vector3<f64>, fb: &[Cs; 6], approx: bool, out: &mut ArmLanes) {
        let l = self.scale;
        let (ca, sa, a, d, up) = (&self.ca, &self.sa, &self.a, &self.d, &self.up);
        let z = r.z - d[0];
        let rho2 = r.x * r.x + r.y * r.y + z * z;
        match self.case {
            ArmCase::Parallel23 => {
                // Axis 2 in frame 1 is RotX(α1) e_z; the wrist centre's coordinate along
                // it is h = f3 + d2 for every θ2, θ3 (α2 = 0 mod π).
                let h = ca[2] * up.z + d[1];
                let Some(t1) =
                    trig_solve(-sa[1] * r.y, sa[1] * r.x, h - ca[1] * z, l, fb[0], approx)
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
                        out.set(
                            2 * b1 + b2,
                            [*th1, th2, *th3],
                            t1.free || t3.free || free2,
                            t1.clamped || t3.clamped,
                        );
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
                    trig_solve(
                        2.0 * a[2] * up.x + 2.0 * d[1] * sa[2] * up.y,
                        2.0 * d[1] * sa[2] * up.x - 2.0 * a[2] * up.y,
                        rho2 - k3c,
                        l * l,
                        fb[2],
                        approx,
                    )
                } else {
                    // α1 = 0 or π: g_z = cos α1 (f3 + d2) = z, the height.
                    trig_solve(
                        sa[2] * up.y,
                        sa[2] * up.x,
                        ca[1] * z - d[1] - ca[2] * up.z,
                        l,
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
                            fb[1],
                            approx,
                        )
                    };
                    let Some(t2) = t2 else {
                        continue;
                    };
                    for (b1, th2) in t2.roots.iter().enumerate() {
                        let g = self.g_of(*th2, &f);
                        let (th1, free1) = self.theta1_from(r, &g, fb[0]);
                        out.set(
                            2 * b1 + b2,
                            [th1, *th2, *th3],
                            t3.free || t2.free || free1,
                            t3.clamped || t2.clamped,
                        );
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
                    let (th1, free1) = self.theta1_from(r, &g, fb[0]);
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

    /// The wrist solutions of `M = RotZ(θ4) RotX(α4) RotZ(θ5) RotX(α5) RotZ(θ6)` of
    /// the four arm solutions at once (lane = arm slot, `m[i][j][lane]` = M_ij), into
    /// the slots `2·arm + b3` of `out` (θ4–θ6 pairs; flip b3 = 0 first: θ5 = +acos).
    /// Lanes whose wrist is on a continuum (θ5 = 0 or π: θ4 set to its
    /// representative) get θ6 from the rest of the rotation, one by one.
    #[inline(always)]
    fn wrists(&self, m: &M4, arm_ok: &[bool; 4], fb: &[Cs; 6], approx: bool, out: &mut Slots8) {
        let (ca4, sa4, ca5, sa5) = (self.ca[4], self.sa[4], self.ca[5], self.sa[5]);
        let mut c5 = [0.0; 4];
        let mut s5abs = [0.0; 4];
        let mut clamped = [false; 4];
        for l in 0..4 {
            let c = (ca4 * ca5 - m[2][2][l]) / (sa4 * sa5);
            clamped[l] = c.abs() > 1.0 + REACH_TOL;
            let c = c.clamp(-1.0, 1.0);
            c5[l] = c;
            s5abs[l] = ((1.0 - c) * (1.0 + c)).sqrt();
        }
        for (b3, sign) in [1.0, -1.0].into_iter().enumerate() {
            let mut th4 = [Cs { c: 1.0, s: 0.0 }; 4];
            let mut th6 = [Cs { c: 1.0, s: 0.0 }; 4];
            let mut ok4 = [false; 4];
            let mut ok6 = [false; 4];
            for l in 0..4 {
                let (c, s5) = (c5[l], sign * s5abs[l]);
                // z6 seen before θ4 is v = RotX(α4) RotZ(θ5) RotX(α5) e_z; in M it is
                // M e_z: θ4 turns v_xy onto M's third column.
                let vx = sa5 * s5;
                let vy = -ca4 * sa5 * c - sa4 * ca5;
                (th4[l], ok4[l]) = Cs::between_lane(vx, vy, m[0][2][l], m[1][2][l], FREE_TOL);
                // θ6: the third row of M is (w1 c6 + w2 s6, −w1 s6 + w2 c6, ·) = R(−θ6)·w
                // with w = (sα4 s5, sα4 c5 cα5 + cα4 sα5), so θ6 turns that row onto w.
                let w1 = sa4 * s5;
                let w2 = sa4 * c * ca5 + ca4 * sa5;
                (th6[l], ok6[l]) = Cs::between_lane(m[2][0][l], m[2][1][l], w1, w2, FREE_TOL);
            }
            // Every lane first (branch-free selects), then the rare continuum lanes.
            let mut slow = [false; 4];
            for l in 0..4 {
                let keep = arm_ok[l] & (!clamped[l] | approx);
                let free = !ok4[l];
                slow[l] = keep & (free | !ok6[l]);
                let t4 = if free { fb[3] } else { th4[l] };
                let slot = 2 * l + b3;
                out.cth[3][slot] = t4.c;
                out.sth[3][slot] = t4.s;
                out.cth[4][slot] = c5[l];
                out.sth[4][slot] = sign * s5abs[l];
                out.cth[5][slot] = th6[l].c;
                out.sth[5][slot] = th6[l].s;
                out.present[slot] = keep;
                out.free[slot] |= keep & free;
                out.clamped[slot] |= keep & clamped[l];
            }
            for l in (0..4).filter(|&l| slow[l]) {
                // On a continuum (w ≈ 0) θ6 comes from the rest of the rotation,
                // N = (RotZ(θ4) RotX(α4) RotZ(θ5) RotX(α5))ᵀ M = RotZ(θ6).
                let slot = 2 * l + b3;
                let t4 = Cs {
                    c: out.cth[3][slot],
                    s: out.sth[3][slot],
                };
                let th5 = Cs {
                    c: c5[l],
                    s: sign * s5abs[l],
                };
                let ml = Matrix3::from_fn(|i, j| m[i][j][l]);
                let pre = rot_z(t4) * rot_x(ca4, sa4) * rot_z(th5) * rot_x(ca5, sa5);
                let n = pre.transpose() * ml;
                let t6 = match Cs::between(1.0, 0.0, n[(0, 0)], n[(1, 0)], 0.0) {
                    Some(t) => t,
                    None => {
                        out.free[slot] = true;
                        fb[5]
                    }
                };
                out.cth[5][slot] = t6.c;
                out.sth[5][slot] = t6.s;
            }
        }
    }
}

/// The rotations of the four arm solutions, `m[i][j][lane]`.
type M4 = [[[f64; 4]; 3]; 3];

/// Per-slot (cos, sin) of every joint and the slot flags, while a pose is solved.
struct Slots8 {
    cth: [L8; 6],
    sth: [L8; 6],
    present: [bool; 8],
    free: [bool; 8],
    clamped: [bool; 8],
}

/// The world frames 1–3 of the four arm solutions (lane = arm slot) and their joint
/// axes and points (joints 1–3).
struct ArmFrames<'a> {
    frames: &'a lanes::Frames<4>,
    z: &'a [[[f64; 4]; 3]; 3],
    o: &'a [[[f64; 4]; 3]; 3],
    /// The wrist centre W (origin 4) of each arm solution.
    w: &'a [[f64; 4]; 3],
}

/// Lane `l` of 4 arm lanes copied to the slots `2l`, `2l + 1` of its wrist flips.
#[inline(always)]
fn to_slots(x: &[f64; 4]) -> L8 {
    std::array::from_fn(|s| x[s / 2])
}

/// FK residuals and scaled Jacobian determinants of 8 candidates (lane = slot),
/// continuing the chain of the arm frames (`2·arm + b3` = slot) through the wrist.
///
/// The determinant uses the spherical-wrist factorisation: with W the wrist centre
/// (origin 4) and z_j, o_j the joint axes and points,
/// `det J̃ = det[z_j × (W − o_j) / L]_{j=1..3} · det[z4 z5 z6]`. The wrist factor is
/// rotation invariant, so in frame 4 (z4 = e_z, z5 = RotX(α4) e_z,
/// z6 = RotX(α4) RotZ(θ5) RotX(α5) e_z) it is `sin α4 · sin α5 · sin θ5`.
#[inline(always)]
fn check_lanes(
    robot: &Robot,
    links: &[Link; 6],
    arm: &ArmFrames<'_>,
    cth: &[L8; 6],
    sth: &[L8; 6],
    target: &Frame,
    out: &mut LaneCandidates,
) {
    let mut f: lanes::Frames<8> = ([[[0.0; 8]; 3]; 3], [[0.0; 8]; 3]);
    for r in 0..3 {
        for k in 0..3 {
            f.0[k][r] = to_slots(&arm.frames.0[k][r]);
        }
        f.1[r] = to_slots(&arm.frames.1[r]);
    }
    lanes::tool_frames_from(robot, links, 3, &mut f, cth, sth);
    out.residual = lanes::residuals(robot, &f.0, &f.1, target, &out.present);
    // The arm factor depends on joints 1–3 and W only: once per arm solution.
    let inv_l = 1.0 / robot.scale();
    let mut det_arm = [0.0; 4];
    for l in 0..4 {
        let w = [arm.w[0][l], arm.w[1][l], arm.w[2][l]];
        let col = |j: usize| {
            let axis = [arm.z[j][0][l], arm.z[j][1][l], arm.z[j][2][l]];
            let point = [arm.o[j][0][l], arm.o[j][1][l], arm.o[j][2][l]];
            let c = cross3(&axis, &sub3(&w, &point));
            [c[0] * inv_l, c[1] * inv_l, c[2] * inv_l]
        };
        det_arm[l] = triple(&col(0), &col(1), &col(2));
    }
    let wrist = links[4].sa * links[5].sa;
    for l in 0..8 {
        out.det[l] = det_arm[l / 2] * (wrist * sth[4][l]);
    }
}

#[inline(always)]
fn rot_x(c: f64, s: f64) -> Matrix3<f64> {
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}

#[inline(always)]
fn rot_z(t: Cs) -> Matrix3<f64> {
    Matrix3::new(t.c, -t.s, 0.0, t.s, t.c, 0.0, 0.0, 0.0, 1.0)
}

impl ClosedForm for SphericalArm {
    /// All candidates for the world pose `target`, lane = slot, each with its FK
    /// residual and Jacobian determinant; `q_ref` supplies representatives on
    /// continua (else the joint zeros). Compiled for AVX2 where the CPU has it (see
    /// `angles::solve_dispatch`).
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
        // Representatives for free joints: the reference, or q = 0.
        let fb = representatives(&self.fb_zero, &self.offset, q_ref);
        let w = flange.pos - flange.rot.column(2) * self.d[5];
        // r = RotX(α0)ᵀ W − a0 e_x.
        let r = Vector3::new(
            w.x - self.a[0],
            self.ca[0] * w.y + self.sa[0] * w.z,
            -self.sa[0] * w.y + self.ca[0] * w.z,
        );
        let mut arms = ArmLanes::none();
        self.arm(&r, &fb, approx, &mut arms);
        let (tc, ts, arm_ok) = (&arms.tc, &arms.ts, &arms.ok);
        let mut slots = Slots8 {
            cth: [[1.0; 8]; 6],
            sth: [[0.0; 8]; 6],
            present: [false; 8],
            free: std::array::from_fn(|s| arms.free[s / 2]),
            clamped: std::array::from_fn(|s| arms.clamped[s / 2]),
        };
        for i in 0..3 {
            slots.cth[i] = to_slots(&tc[i]);
            slots.sth[i] = to_slots(&ts[i]);
        }
        // World frames 1–3 of each arm solution (lane = arm slot) by the FK chain's
        // own steps (the check below continues them for the 8 slots); then
        // M = (R3 RotX(α3))ᵀ R_world with R_world = base · R_flange, R3 RotX(α3) being
        // the rotation of frame 4 at θ4 = 0 (whose origin, the wrist centre W, does not
        // depend on θ4).
        let mut arm_frames = lanes::base_frames::<4>(robot);
        // A compiler barrier, no instruction: it keeps the frames in memory. Promoted
        // to 48 scalars, LLVM vectorised the lane steps worse (+6–17% instructions
        // per pose under callgrind, varying with unrelated edits).
        std::hint::black_box(&mut arm_frames);
        let mut z4 = [[[0.0; 4]; 3]; 3];
        let mut o4 = [[[0.0; 4]; 3]; 3];
        for j in 0..3 {
            lanes::step(&mut arm_frames, &self.links[j], &tc[j], &ts[j]);
            z4[j] = arm_frames.0[2];
            o4[j] = arm_frames.1;
        }
        let mut frame4 = arm_frames;
        lanes::step(&mut frame4, &self.links[3], &[1.0; 4], &[0.0; 4]);
        let r3 = &frame4.0;
        let rw = robot.base().rot * flange.rot;
        let mut m: M4 = [[[0.0; 4]; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                for l in 0..4 {
                    m[i][j][l] = r3[i][0][l] * rw[(0, j)]
                        + r3[i][1][l] * rw[(1, j)]
                        + r3[i][2][l] * rw[(2, j)];
                }
            }
        }
        self.wrists(&m, arm_ok, &fb, approx, &mut slots);
        let (cth, sth) = (&slots.cth, &slots.sth);
        out.present = slots.present;
        out.free = slots.free;
        out.clamped = slots.clamped;
        if !out.present.iter().any(|p| *p) {
            return;
        }
        let arm = ArmFrames {
            frames: &arm_frames,
            z: &z4,
            o: &o4,
            w: &frame4.1,
        };
        check_lanes(robot, &self.links, &arm, cth, sth, target, out);
        // The angles in one lane-wise atan2 of the 32 distinct pairs: the two wrist
        // flips of an arm solution share θ1–θ3, and their θ5 differ in sign only
        // (sin θ5 = ±√(1 − c5²); atan2 is odd in y, exactly).
        let mut ys = [0.0; 32];
        let mut xs = [1.0; 32];
        for i in 0..3 {
            ys[4 * i..4 * i + 4].copy_from_slice(&ts[i]);
            xs[4 * i..4 * i + 4].copy_from_slice(&tc[i]);
        }
        for k in 0..4 {
            ys[12 + k] = sth[4][2 * k];
            xs[12 + k] = cth[4][2 * k];
        }
        ys[16..24].copy_from_slice(&sth[3]);
        xs[16..24].copy_from_slice(&cth[3]);
        ys[24..32].copy_from_slice(&sth[5]);
        xs[24..32].copy_from_slice(&cth[5]);
        let angles = trig::atan2_lanes(&ys, &xs);
        for slot in 0..8 {
            let k = slot / 2;
            for i in 0..3 {
                out.theta[i][slot] = angles[4 * i + k];
            }
            out.theta[4][slot] = if slot % 2 == 0 {
                angles[12 + k]
            } else {
                -angles[12 + k]
            };
        }
        out.theta[3].copy_from_slice(&angles[16..24]);
        out.theta[5].copy_from_slice(&angles[24..32]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fk::forward;
    use crate::ik::{flange_target, polish};
    use crate::{models, Convention, RobotSpec};

    /// Every candidate's lane-wise residual and determinant (the analytic wrist
    /// factor included) equal FK + the full 6×6 determinant of polish, for the
    /// built-in spherical arms (with and without base/tool) and random ones.
    #[test]
    fn lane_checks_match_fk_residual_and_full_determinant() {
        let mut next = crate::ik::test_uniform(0x9E37_79B9_7F4A_7C15);
        let mut specs = vec![models::seed(), models::puma560(), models::irb2400()];
        for k in 0..3 {
            let mut s = specs[k].clone();
            s.base = Frame::rot_z(0.3) * Frame::translation(0.1, -0.2, 0.3);
            s.tool = Frame::translation(0.01, 0.02, 0.1) * Frame::rot_x(0.4);
            specs.push(s);
        }
        for _ in 0..6 {
            let alpha = std::array::from_fn(|_| 3.0 * next());
            let mut a: [f64; 6] = std::array::from_fn(|_| next());
            let mut d: [f64; 6] = std::array::from_fn(|_| next());
            (a[4], a[5], d[4]) = (0.0, 0.0, 0.0);
            let mut s = RobotSpec::new(Convention::Modified, alpha, a, d);
            s.tool = Frame::translation(0.0, 0.0, 0.2) * Frame::rot_z(next());
            specs.push(s);
        }
        let mut checked = 0;
        for spec in specs {
            let robot = Robot::new(spec).unwrap();
            let arm = robot.spherical_arm().expect("a spherical arm");
            let offsets = robot.links().map(|l| l.offset);
            for _ in 0..100 {
                let q: Joints = std::array::from_fn(|_| 3.0 * next());
                let target = forward(&robot, &q);
                let mut c = LaneCandidates::none();
                let flange = flange_target(&robot, &target);
                arm.solve_impl(&robot, &target, &flange, None, false, &mut c);
                for l in (0..8).filter(|&l| c.present[l]) {
                    let ql: Joints = std::array::from_fn(|j| c.theta[j][l] - offsets[j]);
                    let (res, det) = polish::residual_and_det(&robot, &target, &ql);
                    // Equal to rounding (q = θ − offset re-rounds the angles).
                    assert!(
                        (c.residual[l] - res).abs() <= 1e-12 * (robot.scale() + res),
                        "slot {l}: residual {} vs {res}",
                        c.residual[l]
                    );
                    assert!(
                        (c.det[l] - det).abs() <= 1e-12 * (1.0 + det.abs()),
                        "slot {l}: det {} vs {det}",
                        c.det[l]
                    );
                    checked += 1;
                }
            }
        }
        assert!(checked > 4000, "only {checked} candidates checked");
    }
}
