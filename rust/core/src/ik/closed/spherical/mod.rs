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
//! zero; axis 1 through the wrist centre: θ1 likewise; the seed's elbow at θ3 = 0, π:
//! θ2, see `polar`). Singular flags come from the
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

use crate::frame::Frame;
pub use crate::ik::angles::FREE_TOL;
use crate::ik::angles::{representatives, Cs};
use crate::ik::classify::ArmCase;
use crate::ik::closed::dispatch::ClosedForm;
use crate::ik::closed::finish::LaneCandidates;
use crate::ik::closed::lanes::{self, cross3, sub3, triple};
use crate::robot::{Joints, Link, Robot};
use crate::simd::{Mat3Lanes, L8};
use crate::trig;
use arm::ArmLanes;
use nalgebra::Vector3;
use wrist::Slots8;

mod arm;
mod flip;
pub(crate) mod four;
mod polar;
mod wrist;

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
    /// The arm's scale in normalised units (in [1/√2, √2]).
    scale: f64,
    /// 1 / the normalisation unit (a power of two): world lengths to normalised.
    inv_unit: f64,
    /// Representatives without a reference: every joint at q = 0.
    fb_zero: [Cs; 6],
    /// The seed robot's elbow geometry (see [`SphericalArm::polar_elbow_of`]): near
    /// its double root θ3 and θ2 are the polar angles of the wrist centre about axis 2.
    polar_elbow: bool,
    /// Residuals at or below this (length units) are not polished: the arm's own
    /// deviation from its snapped geometry (`closed::deviation`); 0 for exact arms.
    polish_floor: f64,
    /// `|cos α4| + |cos α5| ≤ ORTHOGONAL_WRIST`: each arm solution's second wrist flip
    /// is taken from the first (`flip::flip_turns`).
    orthogonal_wrist: bool,
}

impl SphericalArm {
    /// Precomputes the constants of a chain classified as spherical with `case`.
    ///
    /// The position equations solve the arm normalised by `unit`, the power of two
    /// nearest the arm's scale (issue 16 §6): lengths and the wrist centre are divided
    /// by it, so the squared lengths of the equations neither overflow (lengths 1e80)
    /// nor underflow (1e-100), and since dividing by a power of two is exact, every
    /// rounding is the unnormalised one scaled: results are bit-identical for arms of
    /// ordinary size. Angles are scale free; the FK checks use the true links.
    pub fn new(l: &[Link; 6], scale: f64, case: ArmCase) -> Self {
        let unit = power_of_two_near(scale);
        let a = l.map(|x| x.a / unit);
        let d = l.map(|x| x.d / unit);
        let up = Vector3::new(a[3], -l[3].sa * d[3], l[3].ca * d[3] + d[2]);
        let polar_elbow = Self::polar_elbow_of(case, l, &a, &d, &up, scale / unit);
        Self {
            case,
            links: *l,
            ca: l.map(|x| x.ca),
            sa: l.map(|x| x.sa),
            a,
            d,
            offset: l.map(|x| x.offset),
            up,
            scale: scale / unit,
            inv_unit: 1.0 / unit,
            fb_zero: l.map(|x| Cs::of(x.offset)),
            polar_elbow,
            polish_floor: 0.0,
            orthogonal_wrist: l[4].ca.abs() + l[5].ca.abs() <= flip::ORTHOGONAL_WRIST,
        }
    }

    /// The arm with its polish floor set (see `closed::deviation`).
    pub(crate) fn with_polish_floor(mut self, floor: f64) -> Self {
        self.polish_floor = floor;
        self
    }

    /// The arm case (how θ1–θ3 are solved).
    pub fn case(&self) -> ArmCase {
        self.case
    }
}

/// The power of two nearest `x` (1 where `x` is not a positive normal number): a
/// unit that divides lengths exactly.
fn power_of_two_near(x: f64) -> f64 {
    if !(x.is_finite() && x >= f64::MIN_POSITIVE) {
        return 1.0;
    }
    // Exponent clamped so that the unit and its inverse are normal numbers.
    let e = (x.log2().round() as i32).clamp(-1000, 1000);
    2f64.powi(e)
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

impl ClosedForm for SphericalArm {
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
        // Representatives for free joints: the reference, or q = 0.
        let fb = representatives(&self.fb_zero, &self.offset, q_ref);
        let w = flange.pos * self.inv_unit - flange.rot.column(2) * self.d[5];
        // r = RotX(α0)ᵀ W − a0 e_x.
        let r = Vector3::new(
            w.x - self.a[0],
            self.ca[0] * w.y + self.sa[0] * w.z,
            -self.sa[0] * w.y + self.ca[0] * w.z,
        );
        // Axis 6 in the same frame (for a free θ1's representative).
        let e6 = flange.rot.column(2);
        let z6 = Vector3::new(
            e6.x,
            self.ca[0] * e6.y + self.sa[0] * e6.z,
            -self.sa[0] * e6.y + self.ca[0] * e6.z,
        );
        let mut arms = ArmLanes::none();
        self.arm(&r, &z6, &fb, approx, &mut arms);
        let (tc, ts, arm_ok) = (&arms.tc, &arms.ts, &arms.ok);
        let mut slots = Slots8 {
            cth: [[1.0; 8]; 6],
            sth: [[0.0; 8]; 6],
            present: [false; 8],
            free: std::array::from_fn(|s| arms.free[s / 2]),
            clamped: std::array::from_fn(|s| arms.clamped[s / 2]),
            near_free: false,
            flip: [false; 8],
            turn: [[0.0; 8]; 2],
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
        let mut m: Mat3Lanes<4> = [[[0.0; 4]; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                for l in 0..4 {
                    m[i][j][l] = r3[i][0][l] * rw[(0, j)]
                        + r3[i][1][l] * rw[(1, j)]
                        + r3[i][2][l] * rw[(2, j)];
                }
            }
        }
        // With a reference, a wrist near its continuum takes the split nearest it.
        let reference = q_ref.map(|_| &arms.err);
        self.wrists(&m, arm_ok, &fb, reference, approx, &mut slots);
        let (cth, sth) = (&slots.cth, &slots.sth);
        out.present = slots.present;
        out.free = slots.free;
        out.clamped = slots.clamped;
        out.reference_matters = arms.reference_matters || slots.near_free;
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
        // A second flip taken from the first has the first's tool frame (`flip`): the
        // first's check, as in the four-pose kernel (which skips the flip's FK).
        for slot in (1..8).step_by(2).filter(|&s| slots.flip[s]) {
            out.residual[slot] = out.residual[slot - 1];
        }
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
        // Second flips taken from the first (their own atan2 lanes are not used).
        for slot in (1..8).step_by(2).filter(|&s| slots.flip[s]) {
            let (d4, d6) = (slots.turn[0][slot], slots.turn[1][slot]);
            out.theta[3][slot] = flip::flipped_angle(angles[16 + slot - 1], d4);
            out.theta[5][slot] = flip::flipped_angle(angles[24 + slot - 1], d6);
        }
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
            let model = crate::ik::IkModel::new(&robot);
            let arm = model.spherical_arm().expect("a spherical arm");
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
