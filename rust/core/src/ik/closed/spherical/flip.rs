//! The second wrist flip of an arm solution taken from the first, on wrists
//! orthogonal to rounding (every industrial spherical wrist): θ4 and θ6 of the flip
//! from the first flip's angles and two small turns, instead of their own angles
//! between directions and atan2, and the first's FK check for the second's (the
//! per-pose solver and the four-pose kernel both).

use crate::trig;

/// An arm's wrist is orthogonal to rounding when `|cos α4| + |cos α5|` is at most
/// this (α = ±π/2 in floating point has the cosine 6.1e-17): then the second wrist
/// flip of each arm solution is taken from the first ([`flip_turns`]).
pub(super) const ORTHOGONAL_WRIST: f64 = 1e-15;

/// The second wrist flip from the first, for a wrist orthogonal to rounding
/// ([`ORTHOGONAL_WRIST`]) where `|v_xy| > SPLIT_ZONE` (outside the continuum's zone,
/// see `wrist::SPLIT_ZONE`): the turns `(d4, d6)` with `θ4' = θ4 + π + d4`,
/// `θ6' = θ6 + π + d6` ([`flipped`], [`flipped_angle`]), from the first flip's
/// `v_xy = (vx, vy)` and `w = (w1, w2)` (see `SphericalArm::wrists`).
///
/// Derivation (exact for every wrist). θ4 turns `v_xy` onto `(M02, M12)`: `θ4 = ∠m −
/// ∠v`; θ6 turns `n = (M20, M21)` onto `w`: `θ6 = ∠w − ∠n`. The second flip (sin θ5
/// negated, cos θ5 the same) has `v' = (−vx, vy)`, `w' = (−w1, w2)`, the mirror images
/// of v and w in the y axis: `∠v' = π − ∠v`, `∠w' = π − ∠w`. Hence `θ4' = θ4 − π +
/// 2∠v` and `θ6' = θ6 + π − 2∠w`; with `∠v ≡ atan(vy/vx)` (mod π) and likewise for w,
/// `θ4' ≡ θ4 + π + 2 atan(vy/vx)` and `θ6' ≡ θ6 + π − 2 atan(w2/w1)` (mod 2π): on an
/// exactly orthogonal wrist (`vy = w2 = 0`) the classic flip `(θ4 + π, −θ5, θ6 + π)`.
///
/// Size of the turns. `|vy| ≤ |cα4| + |cα5|` and `|w2| ≤ |cα4| + |cα5|`, at most
/// 1e-15 here; `|sα4|`, `|sα5|` are 1 to rounding and `|v_xy| > 5e-5` makes `|sin θ5|
/// > 5e-5`, so `|d| ≤ 4e-11`: `atan(x) = x`, `cos d = 1` and `sin d = d` to below
/// 1e-21 (far below rounding), which is what [`flipped`] uses.
///
/// The FK check. The turns depend on θ5 alone (and the wrist's twists), so the map
/// `(θ4, θ5, θ6) → (θ4 + π + d4, −θ5, θ6 + π + d6)` takes every solution of a wrist
/// rotation to a solution of the same rotation: `RotZ(θ4 + π + d4) RotX(α4)
/// RotZ(−θ5) RotX(α5) RotZ(θ6 + π + d6) = RotZ(θ4) RotX(α4) RotZ(θ5) RotX(α5)
/// RotZ(θ6)` for all angles (exact d). With frames 1–4 shared, the two flips have the
/// same tool frame: the second flip's FK residual is the first's up to the rounding of
/// its turned angles (a few ε: a few ε·L), and the first's check serves both.
#[inline(always)]
pub(super) fn flip_turns(vx: f64, vy: f64, w1: f64, w2: f64) -> (f64, f64) {
    (2.0 * (vy / vx), -(2.0 * (w2 / w1)))
}

/// The pair of `θ + π + d` from the pair `(c, s)` of θ, for a turn `|d| ≤ 4e-11`
/// ([`flip_turns`]): `−(c − d s, s + d c)`.
#[inline(always)]
pub(super) fn flipped(c: f64, s: f64, d: f64) -> (f64, f64) {
    (-(c - d * s), -(s + d * c))
}

/// `θ + π + d` in [−π, π] from the angle θ (in [−π, π], from atan2) and the turn d
/// ([`flip_turns`]).
#[inline(always)]
pub(super) fn flipped_angle(t: f64, d: f64) -> f64 {
    trig::plus_pi(t + d)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ik::angles::Cs;
    use crate::ik::wrap::wrap;
    use crate::{models, Convention, Robot, RobotSpec};
    use nalgebra::Matrix3;
    use std::f64::consts::{FRAC_PI_2, PI};

    fn rot_x(c: f64, s: f64) -> Matrix3<f64> {
        Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
    }

    fn rot_z(t: f64) -> Matrix3<f64> {
        let (s, c) = t.sin_cos();
        Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
    }

    /// Orthogonal wrists in floating point (the seed, Puma 560, IRB 2400 and random
    /// arms with α4, α5 in {±π/2, ±3π/2}), M = RotZ(θ4) RotX(α4) RotZ(θ5) RotX(α5)
    /// RotZ(θ6) for random θ4, θ6 and |θ5| from 1e-4 to π − 1e-4: the second flip
    /// taken from the first ([`flip_turns`], [`flipped`], [`flipped_angle`]) equals
    /// the direct solution of the second flip (θ4 turning its `v_xy` onto M's third
    /// column, θ6 turning M's third row onto its `w`, atan2 of both: what every wrist
    /// computes without this) to 8 ulps of π in the angles and 4 ε in the pairs.
    #[test]
    fn an_orthogonal_wrists_second_flip_equals_the_direct_solution() {
        let mut next = crate::ik::test_uniform(0xF11B_0F1E_57A4_0001);
        let mut specs = vec![models::seed(), models::puma560(), models::irb2400()];
        let quarter = [FRAC_PI_2, -FRAC_PI_2, 3.0 * FRAC_PI_2, -3.0 * FRAC_PI_2];
        for k in 0..4 {
            let mut alpha: [f64; 6] = std::array::from_fn(|_| 3.0 * next());
            (alpha[4], alpha[5]) = (quarter[k], quarter[(k + 1 + k / 2) % 4]);
            let mut a: [f64; 6] = std::array::from_fn(|_| next());
            let d: [f64; 6] = std::array::from_fn(|_| next());
            a[1] = 0.0;
            (a[4], a[5]) = (0.0, 0.0);
            let mut s = RobotSpec::new(Convention::Modified, alpha, a, d);
            s.d[4] = 0.0;
            specs.push(s);
        }
        let mut checked = 0;
        for spec in specs {
            let robot = Robot::new(spec).unwrap();
            let links = robot.links();
            let (ca4, sa4, ca5, sa5) = (links[4].ca, links[4].sa, links[5].ca, links[5].sa);
            assert!(
                ca4.abs() + ca5.abs() <= ORTHOGONAL_WRIST,
                "{}",
                robot.name()
            );
            for _ in 0..500 {
                let t4 = PI * next();
                let t6 = PI * next();
                // |θ5| log-uniform in [1e-4, π − 1e-4], either sign, either end.
                let mag = 1e-4 * (PI / 1e-4).powf(0.5 + 0.5 * next());
                let t5 = if next() > 0.0 {
                    mag.min(PI - 1e-4)
                } else {
                    PI - mag.min(PI - 1e-4)
                };
                let t5 = if next() > 0.0 { t5 } else { -t5 };
                let m = rot_z(t4) * rot_x(ca4, sa4) * rot_z(t5) * rot_x(ca5, sa5) * rot_z(t6);
                let c5 = (ca4 * ca5 - m[(2, 2)]) / (sa4 * sa5);
                let s5 = t5.sin().abs();
                // First flip (sin θ5 ≥ 0) and second (sin θ5 ≤ 0), directly.
                let direct = |s5: f64| {
                    let (vx, vy) = (sa5 * s5, -ca4 * sa5 * c5 - sa4 * ca5);
                    let (w1, w2) = (sa4 * s5, sa4 * c5 * ca5 + ca4 * sa5);
                    let (p4, _) = Cs::between_lane(vx, vy, m[(0, 2)], m[(1, 2)], 0.0);
                    let (p6, _) = Cs::between_lane(m[(2, 0)], m[(2, 1)], w1, w2, 0.0);
                    (p4, p6, (vx, vy, w1, w2))
                };
                let (p4, p6, (vx, vy, w1, w2)) = direct(s5);
                let (q4, q6, _) = direct(-s5);
                let (d4, d6) = flip_turns(vx, vy, w1, w2);
                for (p, q, d) in [(p4, q4, d4), (p6, q6, d6)] {
                    let (c, s) = flipped(p.c, p.s, d);
                    let tol = 4.0 * f64::EPSILON;
                    assert!((c - q.c).abs() <= tol && (s - q.s).abs() <= tol, "pair");
                    let got = flipped_angle(trig::atan2(p.s, p.c), d);
                    let want = trig::atan2(q.s, q.c);
                    let err = wrap(got - want).abs();
                    assert!(
                        err <= 8.0 * f64::EPSILON * PI,
                        "θ5 = {t5:e}: off by {err:e}"
                    );
                    assert!((-PI..=PI).contains(&got), "{got}");
                    checked += 1;
                }
            }
        }
        assert_eq!(checked, 7 * 500 * 2);
    }
}
