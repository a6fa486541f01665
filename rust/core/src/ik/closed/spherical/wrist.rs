//! The wrist part of the spherical-wrist solver: θ4, θ5, θ6 from the rotation that
//! is left once the arm part is known, for the four arm solutions at once.

use super::SphericalArm;
use crate::ik::angles::{Cs, FREE_TOL, REACH_TOL};
use crate::simd::{Mat3Lanes, L8};
use nalgebra::Matrix3;

/// Per-slot (cos, sin) of every joint and the slot flags, while a pose is solved.
pub(super) struct Slots8 {
    pub(super) cth: [L8; 6],
    pub(super) sth: [L8; 6],
    pub(super) present: [bool; 8],
    pub(super) free: [bool; 8],
    pub(super) clamped: [bool; 8],
}

impl SphericalArm {
    /// The wrist solutions of `M = RotZ(θ4) RotX(α4) RotZ(θ5) RotX(α5) RotZ(θ6)` of
    /// the four arm solutions at once (lane = arm slot, `m[i][j][lane]` = M_ij), into
    /// the slots `2·arm + b3` of `out` (θ4–θ6 pairs; flip b3 = 0 first: θ5 = +acos).
    /// Lanes whose wrist is on a continuum (θ5 = 0 or π: θ4 set to its
    /// representative) get θ6 from the rest of the rotation, one by one.
    #[inline(always)]
    pub(super) fn wrists(
        &self,
        m: &Mat3Lanes<4>,
        arm_ok: &[bool; 4],
        fb: &[Cs; 6],
        approx: bool,
        out: &mut Slots8,
    ) {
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

#[inline(always)]
fn rot_x(c: f64, s: f64) -> Matrix3<f64> {
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}

#[inline(always)]
fn rot_z(t: Cs) -> Matrix3<f64> {
    Matrix3::new(t.c, -t.s, 0.0, t.s, t.c, 0.0, 0.0, 0.0, 1.0)
}
