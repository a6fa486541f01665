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
    /// `(cos θ5, |sin θ5|, out of range)` of the wrist from M's third column
    /// `(m02, m12, m22)`: the per-pose solver and the four-pose kernel share it.
    ///
    /// `cos θ5 = (cα4 cα5 − M22)/(sα4 sα5)`. `|sin θ5|` from `√(1 − cos²θ5)` has the
    /// error `ε/|sin θ5|` (below |θ5| ≈ 1.5e-8, M22 = 1 − θ5²/2 rounds to 1: θ5 comes
    /// out 0 or 1.49e-8 whatever it is). The third column gives it to full relative
    /// precision where that matters: its rotation invariant (θ4 unknown) is
    /// `M02² + M12² = sα5² sin²θ5 + t²`, `t = cα4 sα5 cos θ5 + sα4 cα5`, so
    /// `|sin θ5| = √(M02² + M12² − t²)/|sα5|` with the error `ε (t² + 2|t|)/(sα5² |sin θ5|)`
    /// (plus `ε |sin θ5|`): at the wrists where θ5 = 0 or π is a continuum (α4 ± α5 ≡ 0
    /// mod π, every industrial wrist) t → 0 there, and the error is relative. It is
    /// used where `cos²θ5 > 1/2` (away from θ5 = ±π/2, where the two agree to
    /// rounding) and `|t| < |sα5|`, and the pair is then normalised (the FK check uses
    /// both). Where t ≠ 0 at θ5 = 0 the wrist set is a fold and θ5 is determined only
    /// to √ε by the pose: intrinsic (diagnosis §1a).
    #[inline(always)]
    pub(super) fn theta5_abs(&self, m02: f64, m12: f64, m22: f64) -> (f64, f64, bool) {
        let (ca4, sa4, ca5, sa5) = (self.ca[4], self.sa[4], self.ca[5], self.sa[5]);
        let c = (ca4 * ca5 - m22) / (sa4 * sa5);
        let clamped = c.abs() > 1.0 + REACH_TOL;
        let c = c.clamp(-1.0, 1.0);
        let s_acos = ((1.0 - c) * (1.0 + c)).sqrt();
        let t = ca4 * sa5 * c + sa4 * ca5;
        let s_col = (m02 * m02 + m12 * m12 - t * t).max(0.0).sqrt() / sa5.abs();
        let use_col = (c * c > 0.5) & (t.abs() < sa5.abs());
        let k = 1.0 / (c * c + s_col * s_col).sqrt();
        if use_col {
            (c * k, s_col * k, clamped)
        } else {
            (c, s_acos, clamped)
        }
    }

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
            (c5[l], s5abs[l], clamped[l]) = self.theta5_abs(m[0][2][l], m[1][2][l], m[2][2][l]);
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
