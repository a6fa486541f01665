//! The spherical-wrist closed form for four poses at once (lane = pose), for batches.
//!
//! The per-pose solver (`ClosedForm::solve_impl`) runs its slot work 4 or 8 lanes
//! wide, but the arm equations, the set-up and the packing around them are scalar and
//! about a quarter of its instructions. Here every quantity is a vector over four
//! poses and every slot a separate vector, so that work vectorises too.
//!
//! Only the regular case is computed this way: no free joint (no continuum), no
//! candidate that needs a polish (residual above `POLISH_ABOVE·L`) or has a large
//! rotation error, no wrist equation out of range. Arm equations out of range (fewer
//! than 8 solutions, or none) are regular: their slots are empty. Any other pose of
//! the group — and arms of the other [`ArmCase`]s, references, approximate
//! mode — is reported back and goes through the per-pose solver. The operations are
//! those of the per-pose solver in its order (no FMA contraction), so a regular
//! pose's result is the same bit for bit either way (tested).

use super::super::angles::{solve_dispatch, PoseIn, FREE_EQUATION, REACH_TOL};
use super::super::lanes::{self, cross3, small_residual, sub3, triple, Frames};
use super::super::{
    flags, flange_target, lanes_within_range, read_pose, wrap, wrap_fast, wrap_fix, IkOptions,
    SlotsMut, Status, POLISH_ABOVE, SINGULAR_DET, WRAP_FAST_BELOW,
};
use super::{ArmCase, SphericalArm, FREE_TOL};
use crate::frame::Frame;
use crate::robot::{Joints, Robot};
use nalgebra::Matrix3;

/// One value per pose of the group.
type P = [f64; 4];

/// Angles as (cos, sin) per pose.
#[derive(Clone, Copy)]
struct Cs4 {
    c: P,
    s: P,
}

/// The results of a group of four poses: `q[joint][4·slot + pose]` (wrapped, offsets
/// removed), residuals, flags and statuses, and which poses are not regular (their
/// results here are meaningless: solve them one by one).
pub(crate) struct Group {
    pub q: [[f64; 32]; 6],
    pub residual: [P; 8],
    pub flags: [[u8; 4]; 8],
    pub status: [Status; 4],
    pub irregular: [bool; 4],
}

/// A mask per pose.
type M = [bool; 4];

/// Roots `[φ + h, φ − h]` of `A cos θ + B sin θ = C` per pose, as `trig_solve` computes
/// them, and which poses have them (`live` and `|C/R| ≤ 1`, as `trig_solve` clamps);
/// a `live` pose whose equation fixes no θ is marked irregular.
#[inline(always)]
fn trig_roots(a: &P, b: &P, c: &P, mag: f64, live: &M, irregular: &mut M) -> ([Cs4; 2], M) {
    let mut ok = [false; 4];
    let mut roots = [Cs4 {
        c: [0.0; 4],
        s: [0.0; 4],
    }; 2];
    for p in 0..4 {
        let r = (a[p] * a[p] + b[p] * b[p]).sqrt();
        let free = r <= FREE_EQUATION * mag;
        let x = c[p] / r;
        let clamped = x.abs() > 1.0 + REACH_TOL;
        // NaN (r = 0) is irregular through `free`.
        irregular[p] |= live[p] & free;
        ok[p] = live[p] & !clamped;
        let x = x.clamp(-1.0, 1.0);
        let (pc, ps) = (a[p] / r, b[p] / r);
        let (hc, hs) = (x, ((1.0 - x) * (1.0 + x)).sqrt());
        // Cs::add and Cs::sub.
        roots[0].c[p] = pc * hc - ps * hs;
        roots[0].s[p] = ps * hc + pc * hs;
        roots[1].c[p] = pc * hc + ps * hs;
        roots[1].s[p] = ps * hc - pc * hs;
    }
    (roots, ok)
}

/// The angle turning `(ax, ay)` into `(bx, by)` per pose (`Cs::between`); a `live`
/// pose where one of them is shorter than `tol` is marked irregular.
#[inline(always)]
fn between(ax: &P, ay: &P, bx: &P, by: &P, tol: f64, live: &M, irregular: &mut M) -> Cs4 {
    let mut t = Cs4 {
        c: [0.0; 4],
        s: [0.0; 4],
    };
    for p in 0..4 {
        let na = (ax[p] * ax[p] + ay[p] * ay[p]).sqrt();
        let nb = (bx[p] * bx[p] + by[p] * by[p]).sqrt();
        irregular[p] |= live[p] & !((na > tol) & (nb > tol));
        let k = 1.0 / (na * nb);
        t.c[p] = (ax[p] * bx[p] + ay[p] * by[p]) * k;
        t.s[p] = (ax[p] * by[p] - ay[p] * bx[p]) * k;
    }
    t
}

impl SphericalArm {
    /// True when [`SphericalArm::solve4`] handles this arm's case.
    pub(crate) fn has_solve4(&self) -> bool {
        matches!(
            self.case,
            ArmCase::ShoulderIntersecting | ArmCase::Parallel23
        )
    }

    /// f(θ3) per pose ([`SphericalArm::f_of`]).
    #[inline(always)]
    fn f4(&self, t3: &Cs4) -> [P; 3] {
        let u = &self.up;
        let mut f = [[0.0; 4]; 3];
        for p in 0..4 {
            let x = self.a[2] + t3.c[p] * u.x - t3.s[p] * u.y;
            let y = t3.s[p] * u.x + t3.c[p] * u.y;
            f[0][p] = x;
            f[1][p] = self.ca[2] * y - self.sa[2] * u.z;
            f[2][p] = self.sa[2] * y + self.ca[2] * u.z;
        }
        f
    }

    /// The arm solutions (θ1, θ2, θ3 per arm slot `2·b1 + b2`) of four wrist-centre
    /// positions `r` (see `SphericalArm::arm`), for the two cases of
    /// [`SphericalArm::has_solve4`], and which poses have each.
    #[inline(always)]
    fn arm4(&self, r: &[P; 3], th: &mut [[Cs4; 3]; 4], present: &mut [M; 4], irregular: &mut M) {
        let all = [true; 4];
        let l = self.scale;
        let (ca, sa, a, d, up) = (&self.ca, &self.sa, &self.a, &self.d, &self.up);
        let mut z = [0.0; 4];
        let mut rho2 = [0.0; 4];
        for p in 0..4 {
            z[p] = r[2][p] - d[0];
            rho2[p] = r[0][p] * r[0][p] + r[1][p] * r[1][p] + z[p] * z[p];
        }
        if self.case == ArmCase::Parallel23 {
            let h = ca[2] * up.z + d[1];
            let (mut a1, mut b1, mut c1) = ([0.0; 4], [0.0; 4], [0.0; 4]);
            for p in 0..4 {
                a1[p] = -sa[1] * r[1][p];
                b1[p] = sa[1] * r[0][p];
                c1[p] = h - ca[1] * z[p];
            }
            let (t1, ok1) = trig_roots(&a1, &b1, &c1, l, &all, irregular);
            for (k1, th1) in t1.iter().enumerate() {
                let (mut gx, mut gy, mut c3) = ([0.0; 4], [0.0; 4], [0.0; 4]);
                for p in 0..4 {
                    let wx = th1.c[p] * r[0][p] + th1.s[p] * r[1][p];
                    let wy = -th1.s[p] * r[0][p] + th1.c[p] * r[1][p];
                    gx[p] = wx - a[1];
                    gy[p] = ca[1] * wy + sa[1] * z[p];
                    let dd = gx[p] * gx[p] + gy[p] * gy[p];
                    c3[p] = dd - a[2] * a[2] - up.x * up.x - up.y * up.y;
                }
                let a3 = [2.0 * a[2] * up.x; 4];
                let b3 = [-2.0 * a[2] * up.y; 4];
                let (t3, ok3) = trig_roots(&a3, &b3, &c3, l * l, &ok1, irregular);
                for (k2, th3) in t3.iter().enumerate() {
                    let f = self.f4(th3);
                    let th2 = between(&f[0], &f[1], &gx, &gy, FREE_TOL * l, &ok3, irregular);
                    th[2 * k1 + k2] = [*th1, th2, *th3];
                    present[2 * k1 + k2] = ok3;
                }
            }
        } else {
            // ShoulderIntersecting.
            let k3c = up.norm_squared() + a[2] * a[2] + d[1] * d[1] + 2.0 * d[1] * ca[2] * up.z;
            let a3 = [2.0 * a[2] * up.x + 2.0 * d[1] * sa[2] * up.y; 4];
            let b3 = [2.0 * d[1] * sa[2] * up.x - 2.0 * a[2] * up.y; 4];
            let mut c3 = [0.0; 4];
            for p in 0..4 {
                c3[p] = rho2[p] - k3c;
            }
            let (t3, ok3) = trig_roots(&a3, &b3, &c3, l * l, &all, irregular);
            for (k2, th3) in t3.iter().enumerate() {
                let f = self.f4(th3);
                let (mut a2, mut b2, mut c2) = ([0.0; 4], [0.0; 4], [0.0; 4]);
                for p in 0..4 {
                    a2[p] = sa[1] * f[1][p];
                    b2[p] = sa[1] * f[0][p];
                    c2[p] = z[p] - ca[1] * (f[2][p] + d[1]);
                }
                let (t2, ok2) = trig_roots(&a2, &b2, &c2, l, &ok3, irregular);
                for (k1, th2) in t2.iter().enumerate() {
                    // g(θ2, θ3) = T12 f, then θ1 turns g's planar part onto r's.
                    let (mut gx, mut gy) = ([0.0; 4], [0.0; 4]);
                    for p in 0..4 {
                        gx[p] = a[1] + th2.c[p] * f[0][p] - th2.s[p] * f[1][p];
                        let y = th2.s[p] * f[0][p] + th2.c[p] * f[1][p];
                        let zz = f[2][p] + d[1];
                        gy[p] = ca[1] * y - sa[1] * zz;
                    }
                    let th1 = between(&gx, &gy, &r[0], &r[1], FREE_TOL * l, &ok2, irregular);
                    th[2 * k1 + k2] = [th1, *th2, *th3];
                    present[2 * k1 + k2] = ok2;
                }
            }
        }
    }

    /// Solves four validated world poses (`targets`, with their flange poses
    /// `flanges`); see the module docs. Only for [`SphericalArm::has_solve4`] arms.
    #[inline(always)]
    pub(crate) fn solve4(
        &self,
        robot: &Robot,
        targets: &[Frame; 4],
        flanges: &[Frame; 4],
        out: &mut Group,
    ) {
        let links = &self.links;
        let mut irregular = [false; 4];
        // r = RotX(α0)ᵀ W − a0 e_x with the wrist centre W = p − d6 R e_z.
        let mut r = [[0.0; 4]; 3];
        for p in 0..4 {
            let w = flanges[p].pos - flanges[p].rot.column(2) * self.d[5];
            r[0][p] = w.x - self.a[0];
            r[1][p] = self.ca[0] * w.y + self.sa[0] * w.z;
            r[2][p] = -self.sa[0] * w.y + self.ca[0] * w.z;
        }
        let zero = Cs4 {
            c: [1.0; 4],
            s: [0.0; 4],
        };
        let mut th = [[zero; 3]; 4];
        let mut arm_present = [[false; 4]; 4];
        self.arm4(&r, &mut th, &mut arm_present, &mut irregular);
        // R_world = base · R_flange per pose, entry by entry across the poses.
        let mut rw = [[[0.0; 4]; 3]; 3];
        for p in 0..4 {
            let m: Matrix3<f64> = robot.base().rot * flanges[p].rot;
            for i in 0..3 {
                for j in 0..3 {
                    rw[i][j][p] = m[(i, j)];
                }
            }
        }
        let (ca4, sa4, ca5, sa5) = (self.ca[4], self.sa[4], self.ca[5], self.sa[5]);
        let inv_l = 1.0 / robot.scale();
        let wrist = links[4].sa * links[5].sa;
        // Per slot: (cos, sin) of θ4, θ5, θ6, and the angles' atan2 inputs.
        // The atan2 inputs, angle i of pose p at 4i + p (the angle order of
        // `solve_impl`'s 32-lane call).
        let mut ys = [0.0; 128];
        let mut xs = [1.0; 128];
        let put = |v: &mut [f64; 128], i: usize, x: &P| v[4 * i..4 * i + 4].copy_from_slice(x);
        let mut det = [[0.0; 4]; 8];
        let mut bads = [[false; 4]; 4];
        for (k, thk) in th.iter().enumerate() {
            for i in 0..3 {
                put(&mut ys, 4 * i + k, &thk[i].s);
                put(&mut xs, 4 * i + k, &thk[i].c);
            }
            // Frames 1–3 (then 4 at θ4 = 0) of arm solution k, as the per-pose solver.
            let mut arm_frames: Frames<4> = lanes::base_frames::<4>(robot);
            let mut zj = [[[0.0; 4]; 3]; 3];
            let mut oj = [[[0.0; 4]; 3]; 3];
            for j in 0..3 {
                lanes::step(&mut arm_frames, &links[j], &thk[j].c, &thk[j].s);
                zj[j] = arm_frames.0[2];
                oj[j] = arm_frames.1;
            }
            let mut frame4 = arm_frames;
            lanes::step(&mut frame4, &links[3], &[1.0; 4], &[0.0; 4]);
            let r3 = &frame4.0;
            // M = R3ᵀ R_world; the wrist reads its third row and column only (the
            // rest serves the continuum, which is irregular here).
            let mut m = [[[0.0; 4]; 3]; 3];
            for (i, j) in [(0, 2), (1, 2), (2, 0), (2, 1), (2, 2)] {
                for p in 0..4 {
                    m[i][j][p] = r3[i][0][p] * rw[0][j][p]
                        + r3[i][1][p] * rw[1][j][p]
                        + r3[i][2][p] * rw[2][j][p];
                }
            }
            // The arm factor of det J̃ (see `check_lanes`).
            let mut det_arm = [0.0; 4];
            for p in 0..4 {
                let w = [frame4.1[0][p], frame4.1[1][p], frame4.1[2][p]];
                let col = |j: usize| {
                    let axis = [zj[j][0][p], zj[j][1][p], zj[j][2][p]];
                    let point = [oj[j][0][p], oj[j][1][p], oj[j][2][p]];
                    let c = cross3(&axis, &sub3(&w, &point));
                    [c[0] * inv_l, c[1] * inv_l, c[2] * inv_l]
                };
                det_arm[p] = triple(&col(0), &col(1), &col(2));
            }
            // The wrist (see `SphericalArm::wrists`).
            // Irregular conditions of this arm solution's slots, masked by its presence
            // after the loop.
            let all = [true; 4];
            let bad = &mut bads[k];
            let mut c5 = [0.0; 4];
            let mut s5abs = [0.0; 4];
            for p in 0..4 {
                let c = (ca4 * ca5 - m[2][2][p]) / (sa4 * sa5);
                // Out of range (possible for non-orthogonal wrists): the per-pose
                // solver drops the slot; irregular (rare).
                bad[p] |= c.abs() > 1.0 + REACH_TOL;
                let c = c.clamp(-1.0, 1.0);
                c5[p] = c;
                s5abs[p] = ((1.0 - c) * (1.0 + c)).sqrt();
            }
            for (b3, sign) in [1.0, -1.0].into_iter().enumerate() {
                let slot = 2 * k + b3;
                let (mut vx, mut vy, mut w1, mut w2) = ([0.0; 4], [0.0; 4], [0.0; 4], [0.0; 4]);
                let mut s5 = [0.0; 4];
                for p in 0..4 {
                    let c = c5[p];
                    s5[p] = sign * s5abs[p];
                    vx[p] = sa5 * s5[p];
                    vy[p] = -ca4 * sa5 * c - sa4 * ca5;
                    w1[p] = sa4 * s5[p];
                    w2[p] = sa4 * c * ca5 + ca4 * sa5;
                }
                let th4 = between(&vx, &vy, &m[0][2], &m[1][2], FREE_TOL, &all, bad);
                let th6 = between(&m[2][0], &m[2][1], &w1, &w2, FREE_TOL, &all, bad);
                put(&mut ys, 16 + slot, &th4.s);
                put(&mut xs, 16 + slot, &th4.c);
                put(&mut ys, 24 + slot, &th6.s);
                put(&mut xs, 24 + slot, &th6.c);
                if b3 == 0 {
                    put(&mut ys, 12 + k, &s5);
                    put(&mut xs, 12 + k, &c5);
                }
                // The check: frames 4–6 and the tool from the arm frames, the residual.
                let mut cth = [[1.0; 4]; 6];
                let mut sth = [[0.0; 4]; 6];
                (cth[3], sth[3]) = (th4.c, th4.s);
                (cth[4], sth[4]) = (c5, s5);
                (cth[5], sth[5]) = (th6.c, th6.s);
                let mut f = arm_frames;
                lanes::tool_frames_from(robot, links, 3, &mut f, &cth, &sth);
                for p in 0..4 {
                    let t = &targets[p];
                    let (res, small) = small_residual(robot.scale(), &t.rot, &t.pos, &f.0, &f.1, p);
                    out.residual[slot][p] = res;
                    bad[p] |= !small;
                    det[slot][p] = det_arm[p] * (wrist * s5[p]);
                }
            }
        }
        for k in 0..4 {
            for p in 0..4 {
                irregular[p] |= arm_present[k][p] & bads[k][p];
            }
        }
        let a = crate::trig::atan2_lanes(&ys, &xs);
        // θ[joint][4·slot + pose].
        let mut theta = [[0.0; 32]; 6];
        for slot in 0..8 {
            let k = slot / 2;
            let lanes = 4 * slot..4 * slot + 4;
            for i in 0..3 {
                theta[i][lanes.clone()].copy_from_slice(&a[16 * i + 4 * k..16 * i + 4 * k + 4]);
            }
            // atan2 is odd in y: the flip's θ5 is the negation, exactly.
            let sign = if slot % 2 == 0 { 1.0 } else { -1.0 };
            for p in 0..4 {
                theta[4][4 * slot + p] = sign * a[4 * (12 + k) + p];
            }
            theta[3][lanes.clone()].copy_from_slice(&a[4 * (16 + slot)..4 * (16 + slot) + 4]);
            theta[5][lanes].copy_from_slice(&a[4 * (24 + slot)..4 * (24 + slot) + 4]);
        }
        self.finish4(robot, &theta, &det, &arm_present, &mut irregular, out);
        out.irregular = irregular;
    }

    /// Offsets removed, angles wrapped, limits tested and flags set, as `finish_lanes`
    /// does for a pose without a polish (which makes it irregular).
    #[inline(always)]
    fn finish4(
        &self,
        robot: &Robot,
        theta: &[[f64; 32]; 6],
        det: &[P; 8],
        arm_present: &[M; 4],
        irregular: &mut M,
        out: &mut Group,
    ) {
        // Slot present per lane 4·slot + pose (both flips of an arm solution).
        let mut present = [false; 32];
        for l in 0..32 {
            present[l] = arm_present[l / 8][l % 4];
        }
        let scale = robot.scale();
        let polish_above = POLISH_ABOVE * scale;
        let (limited, lower, upper) = (robot.limited(), robot.lower(), robot.upper());
        let mut in_limits = [true; 32];
        let mut finite = [true; 32];
        for j in 0..6 {
            let off = self.links[j].offset;
            let fast = off.abs() < 0.5 * WRAP_FAST_BELOW;
            let (t, q) = (&theta[j], &mut out.q[j]);
            if off == 0.0 {
                for l in 0..32 {
                    q[l] = wrap_fix(t[l]);
                }
            } else if fast {
                for l in 0..32 {
                    q[l] = wrap_fast(t[l] - off);
                }
            } else {
                for l in 0..32 {
                    q[l] = wrap(t[l] - off);
                }
            }
            for l in 0..32 {
                finite[l] &= q[l].is_finite();
                // An empty slot holds NaN joints (as `SlotsMut::clear_slot`).
                q[l] = if present[l] { q[l] } else { f64::NAN };
            }
            if limited[j] {
                lanes_within_range(q, lower[j], upper[j], &mut in_limits);
            }
        }
        for slot in 0..8 {
            for p in 0..4 {
                let l = 4 * slot + p;
                let res = out.residual[slot][p];
                // An empty slot's residual is NaN (as `SlotsMut::clear_slot`).
                out.residual[slot][p] = if present[l] { res } else { f64::NAN };
                // Above `polish_above` the per-pose solver polishes (above ACCEPT·L
                // it also drops the slot): irregular.
                irregular[p] |= present[l] & (!finite[l] | (res > polish_above));
                let singular = det[slot][p].abs() < SINGULAR_DET;
                let f = flags::VALID
                    | (u8::from(singular) * flags::SINGULAR)
                    | (u8::from(in_limits[l]) * flags::IN_LIMITS);
                out.flags[slot][p] = u8::from(present[l]) * f;
            }
        }
        for p in 0..4 {
            let mut f = [0u8; 8];
            for slot in 0..8 {
                f[slot] = out.flags[slot][p];
            }
            out.status[p] = Status::of_slots(&f);
        }
    }
}

/// Batch IK of `rows` (N row-major 4×4 world poses), not in approximate mode, into
/// slot-major outputs of 8 slots per pose (`q`: N·48,
/// `residual`, `flags`: N·8, `status`: N): groups of four valid rows through
/// [`SphericalArm::solve4`], every other row (invalid, irregular, the last
/// `N mod 4`) through the per-pose solver with its reference. A reference changes
/// only the representatives of free joints, and a regular pose has none, so the
/// four-pose path ignores it. Compiled for AVX2 where the CPU has it.
pub(crate) fn solve_rows(
    arm: &SphericalArm,
    robot: &Robot,
    rows: &[f64],
    refs: Refs<'_>,
    opts: &IkOptions,
    out: RowsOut<'_>,
) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        #[allow(unsafe_code)]
        // SAFETY: calling a `#[target_feature(enable = "avx2")]` function is sound
        // exactly when the CPU supports AVX2, which the line above just checked.
        return unsafe { solve_rows_avx2(arm, robot, rows, refs, opts, out) };
    }
    solve_rows_impl(arm, robot, rows, refs, opts, out)
}

/// References of the rows of [`solve_rows`] (for representatives at singular poses,
/// which only the per-pose solver meets): none, one for every row, or one per row
/// (`values[6·i..6·i + 6]` for row i).
#[derive(Debug, Clone, Copy)]
pub(crate) enum Refs<'a> {
    None,
    Same(Joints),
    PerRow(&'a [f64]),
}

impl Refs<'_> {
    #[inline(always)]
    fn of(&self, i: usize) -> Option<Joints> {
        match self {
            Refs::None => None,
            Refs::Same(q) => Some(*q),
            Refs::PerRow(v) => {
                let mut q = [0.0; 6];
                q.copy_from_slice(&v[6 * i..6 * i + 6]);
                Some(q)
            }
        }
    }
}

/// The output buffers of [`solve_rows`] (8 slots per pose).
pub(crate) struct RowsOut<'a> {
    pub q: &'a mut [f64],
    pub residual: &'a mut [f64],
    pub flags: &'a mut [u8],
    pub status: &'a mut [u8],
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn solve_rows_avx2(
    arm: &SphericalArm,
    robot: &Robot,
    rows: &[f64],
    refs: Refs<'_>,
    opts: &IkOptions,
    out: RowsOut<'_>,
) {
    solve_rows_impl(arm, robot, rows, refs, opts, out)
}

#[inline(always)]
fn solve_rows_impl(
    arm: &SphericalArm,
    robot: &Robot,
    rows: &[f64],
    refs: Refs<'_>,
    opts: &IkOptions,
    out: RowsOut<'_>,
) {
    let n = rows.len() / 16;
    let row = |i: usize| -> [f64; 16] {
        let mut m = [0.0; 16];
        m.copy_from_slice(&rows[16 * i..16 * i + 16]);
        m
    };
    let RowsOut {
        q,
        residual,
        flags,
        status,
    } = out;
    let one_by_one = |i: usize, q: &mut [f64], residual: &mut [f64], flags: &mut [u8]| {
        let m = row(i);
        let slots = SlotsMut {
            q: &mut q[48 * i..48 * i + 48],
            residual: &mut residual[8 * i..8 * i + 8],
            flags: &mut flags[8 * i..8 * i + 8],
        };
        let q_ref = refs.of(i);
        solve_dispatch(arm, robot, PoseIn::Row(&m), q_ref.as_ref(), opts, slots) as u8
    };
    let mut group = Group {
        q: [[0.0; 32]; 6],
        residual: [[0.0; 4]; 8],
        flags: [[0; 4]; 8],
        status: [Status::Invalid; 4],
        irregular: [true; 4],
    };
    let mut i = 0;
    while i + 4 <= n {
        let mut targets = [Frame::IDENTITY; 4];
        let mut flanges = [Frame::IDENTITY; 4];
        let mut invalid = [false; 4];
        for p in 0..4 {
            match read_pose(&row(i + p)) {
                Some(t) => {
                    flanges[p] = flange_target(robot, &t);
                    targets[p] = t;
                }
                // Solved as the identity pose here, then by the per-pose solver
                // (which reports it invalid).
                None => invalid[p] = true,
            }
        }
        arm.solve4(robot, &targets, &flanges, &mut group);
        for p in 0..4 {
            group.irregular[p] |= invalid[p];
        }
        for p in 0..4 {
            let r = i + p;
            if group.irregular[p] {
                status[r] = one_by_one(r, q, residual, flags);
                continue;
            }
            let qo = &mut q[48 * r..48 * r + 48];
            let (ro, fo) = (
                &mut residual[8 * r..8 * r + 8],
                &mut flags[8 * r..8 * r + 8],
            );
            for slot in 0..8 {
                for j in 0..6 {
                    qo[6 * slot + j] = group.q[j][4 * slot + p];
                }
                ro[slot] = group.residual[slot][p];
                fo[slot] = group.flags[slot][p];
            }
            status[r] = group.status[p] as u8;
        }
        i += 4;
    }
    for r in i..n {
        status[r] = one_by_one(r, q, residual, flags);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fk::forward;
    use crate::ik::{Solver, SolverKind};
    use crate::robot::Joints;
    use crate::{models, Convention, RobotSpec};

    /// Arms of both cases: the built-ins (with and without base/tool, and with joint
    /// offsets), random ones.
    fn arms() -> Vec<Robot> {
        let mut next = crate::ik::test_uniform(0x51ED_2701_93A4_4C0F);
        let mut specs = vec![models::seed(), models::puma560(), models::irb2400()];
        for k in 0..3 {
            let mut s = specs[k].clone();
            s.base = Frame::rot_z(0.3) * Frame::translation(0.1, -0.2, 0.3);
            s.tool = Frame::translation(0.01, 0.02, 0.1) * Frame::rot_x(0.4);
            s.offset = [0.1, -0.2, 0.3, 0.0, 2.5, -3.0];
            specs.push(s);
        }
        for k in 0..8 {
            let mut alpha: [f64; 6] = std::array::from_fn(|_| 3.0 * next());
            let mut a: [f64; 6] = std::array::from_fn(|_| next());
            let d: [f64; 6] = std::array::from_fn(|_| next());
            if k % 2 == 0 {
                a[1] = 0.0; // shoulder intersecting
            } else {
                alpha[2] = 0.0; // axes 2 and 3 parallel
            }
            (a[4], a[5]) = (0.0, 0.0);
            let mut d = d;
            d[4] = 0.0;
            let mut s = RobotSpec::new(Convention::Modified, alpha, a, d);
            s.tool = Frame::translation(0.0, 0.0, 0.2) * Frame::rot_z(next());
            specs.push(s);
        }
        specs.into_iter().map(|s| Robot::new(s).unwrap()).collect()
    }

    /// Poses: FK of random joints, of joints at 0, ±π/2, π (singular sets: wrist,
    /// elbow, shoulder), out of reach, and invalid rows.
    fn rows(robot: &Robot, n: usize, next: &mut impl FnMut() -> f64) -> Vec<f64> {
        let special = [
            0.0,
            std::f64::consts::FRAC_PI_2,
            -std::f64::consts::FRAC_PI_2,
            std::f64::consts::PI,
        ];
        let mut rows = Vec::with_capacity(16 * n);
        for i in 0..n {
            let mut q: Joints = std::array::from_fn(|_| 3.2 * next());
            if i % 5 == 1 {
                let j = (i / 5) % 6;
                q[j] = special[(i / 30) % 4];
            }
            let mut t = forward(robot, &q);
            if i % 17 == 3 {
                t.pos *= 5.0; // out of reach
            }
            let mut m = t.to_row_major();
            if i % 23 == 7 {
                m[5] += 0.1; // not a rotation
            }
            rows.extend_from_slice(&m);
        }
        rows
    }

    /// Four at a time equals one by one, bit for bit, on every row; and most random
    /// rows are regular (the four-pose path is what ran).
    #[test]
    fn four_at_a_time_equals_one_by_one_bit_for_bit() {
        let mut next = crate::ik::test_uniform(0xA076_1D64_78BD_642F);
        let opts = IkOptions::default();
        let mut total_regular = 0;
        for robot in arms() {
            let Ok(Solver::Spherical(arm)) = Solver::new(&robot, SolverKind::Spherical) else {
                panic!("{}: not spherical", robot.name());
            };
            assert!(arm.has_solve4(), "{}: {:?}", robot.name(), arm.case());
            let n = 403;
            let rows = rows(&robot, n, &mut next);
            let per_row: Vec<f64> = (0..6 * n).map(|_| 3.0 * next()).collect();
            let same: Joints = std::array::from_fn(|_| 3.0 * next());
            for refs in [Refs::None, Refs::Same(same), Refs::PerRow(&per_row)] {
                let (mut q, mut res, mut fl, mut st) = (
                    vec![0.0; 48 * n],
                    vec![0.0; 8 * n],
                    vec![0u8; 8 * n],
                    vec![0u8; n],
                );
                let out = RowsOut {
                    q: &mut q,
                    residual: &mut res,
                    flags: &mut fl,
                    status: &mut st,
                };
                solve_rows(arm, &robot, &rows, refs, &opts, out);
                let solver = Solver::Spherical(arm);
                for i in 0..n {
                    let mut m = [0.0; 16];
                    m.copy_from_slice(&rows[16 * i..16 * i + 16]);
                    let one = solver.solve_row(&robot, &m, refs.of(i).as_ref(), &opts);
                    let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                    let name = robot.name();
                    assert_eq!(st[i], one.status as u8, "{name} row {i} {refs:?}");
                    assert_eq!(&fl[8 * i..8 * i + 8], &one.flags[..8], "{name} row {i}");
                    let (r8, q48) = (&res[8 * i..8 * i + 8], &q[48 * i..48 * i + 48]);
                    assert_eq!(bits(r8), bits(&one.residual[..8]), "{name} row {i}");
                    assert_eq!(
                        bits(q48),
                        bits(&one.q.as_flattened()[..48]),
                        "{name} row {i}"
                    );
                }
            }
            // How many groups of the random rows were regular: the path was exercised.
            let mut regular = 0;
            for g in 0..n / 4 {
                let mut targets = [Frame::IDENTITY; 4];
                let mut flanges = [Frame::IDENTITY; 4];
                let mut ok = true;
                for p in 0..4 {
                    let mut m = [0.0; 16];
                    m.copy_from_slice(&rows[16 * (4 * g + p)..16 * (4 * g + p) + 16]);
                    match read_pose(&m) {
                        Some(t) => (targets[p], flanges[p]) = (t, flange_target(&robot, &t)),
                        None => ok = false,
                    }
                }
                if ok {
                    let mut group = Group {
                        q: [[0.0; 32]; 6],
                        residual: [[0.0; 4]; 8],
                        flags: [[0; 4]; 8],
                        status: [Status::Invalid; 4],
                        irregular: [true; 4],
                    };
                    arm.solve4(&robot, &targets, &flanges, &mut group);
                    regular += group.irregular.iter().filter(|x| !**x).count();
                }
            }
            // Random arms often have fewer than 8 solutions (then a pose is irregular).
            let builtin = robot.name() != "custom";
            assert!(
                !builtin || regular > n / 2,
                "{}: only {regular} regular rows",
                robot.name()
            );
            total_regular += regular;
        }
        assert!(total_regular > 1800, "{total_regular} regular rows");
    }
}
