//! The wrist part of the spherical-wrist solver: θ4, θ5, θ6 from the rotation that
//! is left once the arm part is known, for the four arm solutions at once.

use super::flip::{flip_turns, flipped};
use super::SphericalArm;
use crate::ik::angles::{Cs, FREE_TOL, REACH_TOL};
use crate::ik::solutions::{ACCEPT, POLISH_ABOVE};
use crate::simd::{Mat3Lanes, L8};
use crate::trig;
use nalgebra::Matrix3;

/// Near a continuum of the wrist (θ5 near 0 or π with axes 4 and 6 nearly collinear)
/// the pose fixes θ4 + θ6 (or θ4 − θ6) to rounding but θ4 itself only within a range
/// of exact splits; with a reference, θ4 is the split of that range nearest the
/// reference's θ4 (see [`split_toward`]). The range is the one whose candidates stay
/// this far (relative to L) below the polish threshold, so that the polish (which would
/// move the split back to the column's value wherever J̃ is not numerically singular)
/// does not run: half of it, the other half left for the candidate's own rounding.
const SPLIT_BUDGET: f64 = POLISH_ABOVE / 2.0;

/// A split narrower than this (radians) is not worth choosing: the reference would
/// move θ4 by less than the 1e-9 rad to which solutions are compared.
const SPLIT_SPAN_MIN: f64 = 1e-9;

/// The wrist is near its continuum when the horizontal part `|v_xy|` of axis 6 in
/// frame 4 (the sine of the angle between axes 4 and 6) is at most this: there the
/// range of exact splits (half-width `SPLIT_BUDGET / |v_xy|`, see [`split_toward`])
/// reaches [`SPLIT_SPAN_MIN`]. The four-pose kernel leaves these poses to the per-pose
/// solver (which alone sees a reference).
pub(super) const SPLIT_ZONE: f64 = SPLIT_BUDGET / SPLIT_SPAN_MIN;

/// The wrist is on its continuum (θ4 free, set to its representative) only where
/// `|v_xy| ≤` this: where every split is exact. Derivation: a θ4 `Δ` (wrapped,
/// `|Δ| ≤ π`) from the exact split, with θ6 from the rest of the rotation, adds at
/// most `|Δ| |v_xy| L ≤ π |v_xy| L` to the residual (see [`split_toward`]), so any θ4
/// keeps the candidate within [`SPLIT_BUDGET`] of the exact one exactly when
/// `π |v_xy| ≤ SPLIT_BUDGET` — the range of exact splits, of half-width
/// `SPLIT_BUDGET / |v_xy|`, is then the whole circle. Above it the pose still tells
/// θ4 apart (to `~ε/|v_xy|`, below the half-width) and each wrist flip takes its own
/// θ4 from the third column: a shared representative was exact for at most one of
/// them and the polish moved the other onto it (issue 16, IRB 2400 at θ5 = π ± 1e-10,
/// `π σ_min ≈ 1.2e-10`). (`FREE_TOL` = 1e-10 was the line before: at
/// `|v_xy| = 1e-10` a representative is off by up to `π·1e-10·L`, above the acceptance.)
pub(super) const WRIST_FREE: f64 = SPLIT_BUDGET / std::f64::consts::PI;

/// Per-slot (cos, sin) of every joint and the slot flags, while a pose is solved.
pub(super) struct Slots8 {
    pub(super) cth: [L8; 6],
    pub(super) sth: [L8; 6],
    pub(super) present: [bool; 8],
    pub(super) free: [bool; 8],
    pub(super) clamped: [bool; 8],
    /// Some present slot's wrist is near its continuum ([`SPLIT_ZONE`]): a reference
    /// would choose its θ4.
    pub(super) near_free: bool,
    /// The slot is a second wrist flip taken from the first ([`flip_turns`]): its θ4
    /// and θ6 are `flipped_angle` of the first's with the turns `turn[0]`, `turn[1]`.
    pub(super) flip: [bool; 8],
    pub(super) turn: [L8; 2],
}

/// The split of a wrist near its continuum nearest the reference (diagnosis §1a):
/// θ4 is `t4` (from the third column, with the error `~ε/|v_xy|`) moved toward the
/// reference's θ4 `reference`, by at most the half-width of the range of exact splits;
/// the reference itself where it is within `(SPLIT_BUDGET + slack) / |v_xy|` of `t4`.
///
/// Derivation. In frame 4 axis 4 is e_z and axis 6 is `v = RotX(α4) RotZ(θ5) RotX(α5)
/// e_z`. Turning θ4 by Δ and θ6 back (the best θ6 for the new θ4, as the continuum
/// lanes compute it from the rest of the rotation) leaves the rotation error of axis 6
/// only: it moves by `2 |sin(Δ/2)| |v_xy| ≤ |Δ| |v_xy|` radians, about the wrist centre
/// W. The tool point lies `|d6 e_z + p_tool| ≤ |d6| + |p_tool| ≤ L` from W (L sums
/// them), so the residual `max(|Δp|, L |Δω|)` grows by at most `|Δ| |v_xy| L`: the
/// splits within `SPLIT_BUDGET / |v_xy|` of the exact one keep the candidate below
/// the polish threshold. The exact split is not known better than `t4` is; the range
/// is centred there, which costs its error `~ε/|v_xy|` out of the half-width
/// `SPLIT_BUDGET/|v_xy|`: the reference is still reached whenever it is itself an
/// exact split (`q_ref = q` gives q), as the column's absolute error is below
/// `SPLIT_BUDGET` (a few ε; ~90 ε measured after an ill-conditioned θ2 of the seed).
///
/// The arm's rounding. M (and with it `v_xy`'s image, hence `t4`) is that of the
/// computed θ1–θ3, whose frame 3 is off the exact arm's by up to `slack` radians
/// (the arm's error bound, [`super::arm::ArmLanes::err`]), and the wrist of the
/// computed arm compensates: the reference's misfit `~|Δ| |v_xy|` may be that much
/// larger than with the exact arm (Puma 560 near its elbow fold, θ3 off by 1.7e-13:
/// at θ5 = 0 the computed `|v_xy|` = 8.5e-14 is rounding, `t4` arbitrary, and the
/// reference q4 1.3 rad from it; at θ5 = 1e-8 `t4` is off by 1.7e-13/1e-8 = 1.7e-5,
/// beyond the half-width 5e-6). So the reference is taken where
/// `|Δ| |v_xy| ≤ SPLIT_BUDGET + slack`: the pose cannot tell it from an exact split.
/// Its candidate is then within `SPLIT_BUDGET + slack` of exact (`slack` is capped
/// at [`ARM_SLACK_MAX`]: below the acceptance) and polished if above the polish
/// threshold (the polish corrects the arm too). Farther, the split stops at the
/// edge of the range certainly exact for the computed arm (half-width
/// `SPLIT_BUDGET / |v_xy|`).
#[inline]
pub(super) fn split_toward(t4: Cs, reference: Cs, v_len: f64, slack: f64) -> Cs {
    let half = SPLIT_BUDGET / v_len;
    let d = reference.sub(t4);
    let delta = trig::atan2(d.s, d.c);
    if delta.abs() * v_len <= SPLIT_BUDGET + slack.min(ARM_SLACK_MAX) {
        return reference;
    }
    t4.add(Cs::of(half.copysign(delta)))
}

/// The largest arm error [`split_toward`] attributes a reference's misfit to
/// (radians, relative to L as a residual): half the acceptance, so that the
/// candidate of a reference taken is accepted even where the polish cannot improve
/// it (an error bound above it, e.g. a double root's `√(2δ/R)`, is capped).
const ARM_SLACK_MAX: f64 = 0.5 * ACCEPT;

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
    /// Lanes whose wrist is on a continuum (`|v_xy| ≤` [`WRIST_FREE`]: θ4 set to its
    /// representative) get θ6 from the rest of the rotation, one by one; so do the
    /// lanes near it ([`SPLIT_ZONE`]), each flip with its own θ4 from the third
    /// column, or with a reference (`reference`: the arm's error bounds; `fb` then
    /// holds the reference's values) the exact split nearest the reference
    /// ([`split_toward`]).
    #[inline(always)]
    pub(super) fn wrists(
        &self,
        m: &Mat3Lanes<4>,
        arm_ok: &[bool; 4],
        fb: &[Cs; 6],
        reference: Option<&[f64; 4]>,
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
        // The first flip's turns toward the second ([`flip_turns`]).
        let mut turns = [[0.0; 4]; 2];
        for (b3, sign) in [1.0, -1.0].into_iter().enumerate() {
            let mut th4 = [Cs { c: 1.0, s: 0.0 }; 4];
            let mut th6 = [Cs { c: 1.0, s: 0.0 }; 4];
            let mut ok4 = [false; 4];
            let mut ok6 = [false; 4];
            let mut v2 = [0.0; 4];
            for l in 0..4 {
                let (c, s5) = (c5[l], sign * s5abs[l]);
                // z6 seen before θ4 is v = RotX(α4) RotZ(θ5) RotX(α5) e_z; in M it is
                // M e_z: θ4 turns v_xy onto M's third column.
                let vx = sa5 * s5;
                let vy = -ca4 * sa5 * c - sa4 * ca5;
                v2[l] = vx * vx + vy * vy;
                (th4[l], ok4[l]) = Cs::between_lane(vx, vy, m[0][2][l], m[1][2][l], WRIST_FREE);
                // θ6: the third row of M is (w1 c6 + w2 s6, −w1 s6 + w2 c6, ·) = R(−θ6)·w
                // with w = (sα4 s5, sα4 c5 cα5 + cα4 sα5), so θ6 turns that row onto w.
                let w1 = sa4 * s5;
                let w2 = sa4 * c * ca5 + ca4 * sa5;
                (th6[l], ok6[l]) = Cs::between_lane(m[2][0][l], m[2][1][l], w1, w2, FREE_TOL);
                if b3 == 0 {
                    (turns[0][l], turns[1][l]) = flip_turns(vx, vy, w1, w2);
                }
            }
            // Every lane first (branch-free selects), then the rare continuum lanes and
            // those near it: there θ4 carries the error ~ε/|v_xy| and θ6 from the rest
            // of the rotation compensates it (θ4 ± θ6 is what the pose fixes to
            // rounding); θ6 from the third row would not (error ~ε/|w| of its own).
            let mut slow = [false; 4];
            let mut split = [false; 4];
            for l in 0..4 {
                let keep = arm_ok[l] & (!clamped[l] | approx);
                let free = !ok4[l];
                let near = keep & !free & (v2[l] <= SPLIT_ZONE * SPLIT_ZONE);
                out.near_free |= near;
                split[l] = near & reference.is_some();
                slow[l] = (keep & (free | !ok6[l])) | near;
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
            // The second flip of an orthogonal wrist from the first, outside the
            // continuum's zone (the four-pose kernel's regular lanes).
            if b3 == 1 && self.orthogonal_wrist {
                for l in (0..4).filter(|&l| !slow[l]) {
                    let (first, slot) = (2 * l, 2 * l + 1);
                    let (d4, d6) = (turns[0][l], turns[1][l]);
                    (out.cth[3][slot], out.sth[3][slot]) =
                        flipped(out.cth[3][first], out.sth[3][first], d4);
                    (out.cth[5][slot], out.sth[5][slot]) =
                        flipped(out.cth[5][first], out.sth[5][first], d6);
                    out.flip[slot] = true;
                    (out.turn[0][slot], out.turn[1][slot]) = (d4, d6);
                }
            }
            for l in (0..4).filter(|&l| slow[l]) {
                // On a continuum (w ≈ 0) θ6 comes from the rest of the rotation,
                // N = (RotZ(θ4) RotX(α4) RotZ(θ5) RotX(α5))ᵀ M = RotZ(θ6).
                let slot = 2 * l + b3;
                if let (true, Some(err)) = (split[l], reference) {
                    let t4 = split_toward(th4[l], fb[3], v2[l].sqrt(), err[l]);
                    out.cth[3][slot] = t4.c;
                    out.sth[3][slot] = t4.s;
                }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fk::forward;
    use crate::ik::polish::residual;
    use crate::ik::solutions::{IkOptions, Solutions};
    use crate::ik::wrap::wrap;
    use crate::ik::{IkModel, Solver, SolverKind};
    use crate::robot::{Joints, Robot};
    use crate::{models, Convention, Frame, RobotSpec};
    use std::f64::consts::PI;

    /// Hand values: the half-width is `SPLIT_BUDGET / |v_xy|`; a reference
    /// inside it comes back exactly, one outside it is reached up to it (the shorter
    /// way round), and a range wider than π takes any reference.
    #[test]
    fn split_toward_clamps_the_reference_to_the_exact_range() {
        let angle = |t: Cs| t.s.atan2(t.c);
        let t4 = Cs::of(0.3);
        // |v_xy| = 2e-9: half-width 5e-14 / 2e-9 = 2.5e-5 rad.
        let inside = Cs::of(0.3 + 2e-5);
        assert_eq!(split_toward(t4, inside, 2e-9, 0.0), inside);
        let got = angle(split_toward(t4, Cs::of(1.3), 2e-9, 0.0));
        assert!((got - (0.3 + 2.5e-5)).abs() < 1e-15, "{got}");
        let got = angle(split_toward(t4, Cs::of(-0.7), 2e-9, 0.0));
        assert!((got - (0.3 - 2.5e-5)).abs() < 1e-15, "{got}");
        // Across ±π: from 3.1 toward −3.1 is +0.083 (mod 2π), not −6.2.
        let got = angle(split_toward(Cs::of(3.1), Cs::of(-3.1), 1e-9, 0.0));
        assert!((got - (3.1 + 5e-5)).abs() < 1e-14, "{got}");
        // |v_xy| = 1e-14: half-width 5 rad > π, every split is exact.
        let any = Cs::of(-2.0);
        assert_eq!(split_toward(t4, any, 1e-14, 0.0), any);
    }

    fn solve(robot: &Robot, target: &Frame, q_ref: Option<&Joints>) -> Solutions {
        let model = IkModel::new(robot);
        let Ok(solver) = Solver::new(&model, SolverKind::Spherical) else {
            panic!("{}: not spherical", robot.name());
        };
        solver.solve(target, q_ref, &IkOptions::default())
    }

    fn dist(a: &Joints, b: &Joints) -> f64 {
        (0..6).map(|j| wrap(a[j] - b[j]).abs()).fold(0.0, f64::max)
    }

    /// The seed, Puma 560 and random arms with α5 = −α4 (θ5 = 0 a continuum), at
    /// θ5 = 0 (and π for the built-ins) plus 1e-12 … 1e-5: with `q_ref = q` the
    /// generating q comes back (to 1e-9 rad on every joint, where the column alone
    /// gives θ4 only to ~ε/|sin θ5|, up to 1e-4 rad here), with a residual below the
    /// polish threshold by FK.
    #[test]
    fn near_the_wrist_continuum_q_ref_brings_back_q() {
        let mut next = crate::ik::test_uniform(0x7E57_5EED_0000_0016);
        let mut specs = vec![models::seed(), models::puma560()];
        for _ in 0..4 {
            let mut alpha: [f64; 6] = std::array::from_fn(|_| 3.0 * next());
            let mut a: [f64; 6] = std::array::from_fn(|_| next());
            let d: [f64; 6] = std::array::from_fn(|_| next());
            (a[1], a[4], a[5]) = (0.0, 0.0, 0.0);
            alpha[5] = -alpha[4];
            let mut s = RobotSpec::new(Convention::Modified, alpha, a, d);
            s.d[4] = 0.0;
            s.tool = Frame::translation(0.1, 0.0, 0.2) * Frame::rot_z(next());
            specs.push(s);
        }
        let mut checked = 0;
        for (k, spec) in specs.into_iter().enumerate() {
            let robot = Robot::new(spec).unwrap();
            let centres: &[f64] = if k < 2 { &[0.0, PI] } else { &[0.0] };
            let l = robot.scale();
            for &c in centres {
                for delta in [1e-12, -1e-10, 3e-10, -1e-9, 1e-8, -1e-7, 1e-6, -1e-5] {
                    for _ in 0..3 {
                        let mut q: Joints = std::array::from_fn(|_| 3.0 * next());
                        // θ5 (internal, offsets are zero here) near the continuum.
                        q[4] = wrap(c + delta);
                        let target = forward(&robot, &q);
                        let sol = solve(&robot, &target, Some(&q));
                        let best = sol
                            .valid()
                            .map(|(_, s)| dist(s, &q))
                            .fold(f64::INFINITY, f64::min);
                        assert!(best < 1e-9, "{} θ5 {c}+{delta:e}: {best:e}", robot.name());
                        let (slot, _) = sol.valid().find(|(_, s)| dist(s, &q) == best).unwrap();
                        let r = residual(&robot, &target, &sol.q[slot]);
                        assert!(r <= POLISH_ABOVE * l, "residual {r:e}");
                        checked += 1;
                    }
                }
            }
        }
        assert_eq!(checked, 2 * 2 * 24 + 4 * 24);
    }

    /// Nearest valid slot to `want`: (distance, slot).
    fn nearest(sol: &Solutions, want: &Joints) -> (f64, usize) {
        sol.valid()
            .map(|(s, x)| (dist(x, want), s))
            .fold((f64::INFINITY, 0), |a, b| if b.0 < a.0 { b } else { a })
    }

    /// Issue 16, IRB 2400 at θ5 = π ± 1e-10 (harness family "wrist θ5=π", N = 10):
    /// |v_xy| ≈ 1e-10 is above [`WRIST_FREE`], so the pose tells θ4 apart (to
    /// ~ε/1e-10 ≈ 2e-6 rad) and a shared representative θ4 was exact for at most one
    /// wrist flip (π·σ_min ≈ 1.2e-10: a θ4 off by up to π costs up to 1.4e-10·L); the
    /// polish moved the other flip onto it and q's own flip was lost. Expected
    /// without a reference: q and its flip (θ4 + π, −θ5, θ6 + π) both within 1e-5
    /// rad (the column's error, 2e-6, with margin), both exact by FK without the
    /// polish.
    #[test]
    fn near_the_wrist_continuum_each_flip_takes_its_own_theta4() {
        let robot = Robot::new(models::irb2400()).unwrap();
        let accept = crate::ik::ACCEPT * robot.scale();
        let cases: [Joints; 3] = [
            [
                -0.4746375597089809,
                -0.9164804262309707,
                -0.8897884370154923,
                -2.8839947965587314,
                3.141592653689793,
                -2.4903139130832264,
            ],
            [
                -2.5292463156652554,
                0.6043486624439802,
                0.537775075383063,
                2.9471995825083726,
                3.141592653489793,
                -3.021422997293296,
            ],
            [
                -0.540641219776925,
                1.0014910909159098,
                -0.6836292937525414,
                2.919113156245034,
                3.141592653689793,
                0.4895386689619592,
            ],
        ];
        let model = IkModel::new(&robot);
        let solver = Solver::new(&model, SolverKind::Spherical).unwrap();
        for q in cases {
            let target = forward(&robot, &q);
            let flip: Joints = [q[0], q[1], q[2], q[3] + PI, -q[4], q[5] + PI];
            for polish in [true, false] {
                let opts = IkOptions {
                    polish,
                    ..IkOptions::default()
                };
                let sol = solver.solve(&target, None, &opts);
                for want in [&q, &flip] {
                    let (d, slot) = nearest(&sol, want);
                    assert!(d < 1e-5, "q {q:?} polish {polish}: {d:e} from {want:?}");
                    let r = residual(&robot, &target, &sol.q[slot]);
                    assert!(r <= accept, "residual {r:e}");
                }
            }
        }
    }

    /// Issue 16, Puma 560 near its elbow fold (θ3 = −1.518, the two elbow roots
    /// 0.012 apart: θ3 comes out 1.7e-13 off) with the wrist at θ5 = 0 and 1e-12 …
    /// 1e-8 (harness family "wrist θ5=0", N = 20): M is the computed arm's, so at
    /// θ5 = 0 its `|v_xy|` = 8.5e-14 is rounding and the column's θ4 arbitrary (1.3
    /// rad from q4), at 1e-8 off by 1.7e-13/1e-8 = 1.7e-5 (beyond the exact range's
    /// half-width 5e-6): the split stopped short of the reference. Expected with
    /// `q_ref = q`: q within 1e-7 rad (σ_min ≤ 1e-8·L here: the pose determines no
    /// more), exact by FK (the split may leave the arm's error to the polish).
    #[test]
    fn the_split_allows_for_the_arms_rounding() {
        let robot = Robot::new(models::puma560()).unwrap();
        let accept = crate::ik::ACCEPT * robot.scale();
        let base: Joints = [
            2.0189019506000547,
            0.42613369563395453,
            -1.517828187630943,
            -1.315413053986242,
            0.0,
            -2.3930691677099007,
        ];
        for t5 in [0.0, -1e-12, 1e-10, -1e-8] {
            let mut q = base;
            q[4] = t5;
            let target = forward(&robot, &q);
            let sol = solve(&robot, &target, Some(&q));
            let (d, slot) = nearest(&sol, &q);
            assert!(d < 1e-7, "θ5 = {t5:e}: q off by {d:e}");
            let r = residual(&robot, &target, &sol.q[slot]);
            assert!(r <= accept, "residual {r:e}");
        }
    }

    /// The seed (α4 = −α5 = −π/2: |v_xy| = |sin θ5|) at θ5 = 1e-8: a
    /// reference off q in θ4 by less than the half-width 5e-14/1e-8 = 5e-6 rad gives
    /// θ4 = the reference's, θ6 = q6 ∓ the same offset (θ4 + θ6 is what the pose fixes);
    /// one farther off gives θ4 = q4 ± 5e-6 (to the column's error, ~ε/1e-8); the
    /// residual by FK stays below the polish threshold. Without a reference the
    /// determined value comes back (q, to ~ε/1e-8).
    #[test]
    fn a_reference_moves_the_split_within_the_exact_range_only() {
        let robot = Robot::new(models::seed()).unwrap();
        // The harness case of issue 16 (seed, wrist family), at θ5 = 1e-8.
        let q: Joints = [0.9503, -0.1472, -1.3053, -1.0207, 1e-8, 1.7550];
        let target = forward(&robot, &q);
        let half = SPLIT_BUDGET / 1e-8;
        let slot_near = |sol: &Solutions, want: &Joints| {
            sol.valid()
                .map(|(s, x)| (dist(x, want), s))
                .fold((f64::INFINITY, 0), |a, b| if b.0 < a.0 { b } else { a })
        };
        let plain = solve(&robot, &target, None);
        let (d, _) = slot_near(&plain, &q);
        assert!(d < 1e-6, "no reference: {d:e}");
        for (offset, moved) in [(3e-6, 3e-6), (-4e-6, -4e-6), (1e-3, half), (-0.5, -half)] {
            let mut q_ref = q;
            q_ref[3] += offset;
            q_ref[5] -= 0.7; // θ6 of the reference plays no part
            let sol = solve(&robot, &target, Some(&q_ref));
            let mut want = q;
            want[3] += moved;
            // The seed's continuum at θ5 = 0 fixes θ4 + θ6.
            want[5] -= moved;
            let (d, slot) = slot_near(&sol, &want);
            let tol = if offset.abs() < half { 1e-12 } else { 1e-7 };
            assert!(d < tol, "offset {offset:e}: {d:e} from the expected split");
            let r = residual(&robot, &target, &sol.q[slot]);
            assert!(r <= POLISH_ABOVE * robot.scale(), "residual {r:e}");
        }
    }
}
