//! Point-to-point polynomials: the cubic of eqs. (31)–(33) and the quintic.
//!
//! Cubic (Hermite form, derived from the four end conditions
//! `q(0) = q0, q(T) = qf, q'(0) = v0, q'(T) = vf`, with `Δ = qf − q0`):
//!
//! ```text
//! a0 = q0,  a1 = v0,
//! a2 = (3Δ − (2 v0 + vf) T) / T²,
//! a3 = (−2Δ + (v0 + vf) T) / T³.
//! ```
//!
//! With zero end velocities `a2 = 3Δ/T²` and `a3 = −2Δ/T³`: the paper's eq. (33)
//! prints `+2/t_f³ (θf − θ0)`, which would end at `q0 + 2Δ` with velocity `12Δ/T`.
//!
//! Quintic (six conditions, adding `q''(0) = a0s`, `q''(T) = afs`):
//!
//! ```text
//! c0 = q0,  c1 = v0,  c2 = a0s / 2,
//! c3 = (20Δ − (8 vf + 12 v0) T − (3 a0s − afs) T²) / (2 T³),
//! c4 = (−30Δ + (14 vf + 16 v0) T + (3 a0s − 2 afs) T²) / (2 T⁴),
//! c5 = (12Δ − 6 (vf + v0) T + (afs − a0s) T²) / (2 T⁵).
//! ```

use super::builder::PpBuilder;
use super::pp::Pp;
use super::{check_duration, check_motion, check_vec};
use crate::error::Result;

/// Coefficients of the Hermite cubic on `[0, h]` from end values and velocities.
pub(crate) fn hermite3(p0: f64, p1: f64, v0: f64, v1: f64, h: f64) -> [f64; 4] {
    let d = p1 - p0;
    [
        p0,
        v0,
        (3.0 * d - (2.0 * v0 + v1) * h) / (h * h),
        (-2.0 * d + (v0 + v1) * h) / (h * h * h),
    ]
}

/// Coefficients of the quintic on `[0, h]` from end values, velocities and
/// accelerations.
pub(crate) fn hermite5(p: [f64; 2], v: [f64; 2], a: [f64; 2], h: f64) -> [f64; 6] {
    let d = p[1] - p[0];
    let (h2, h3) = (h * h, h * h * h);
    [
        p[0],
        v[0],
        0.5 * a[0],
        (20.0 * d - (8.0 * v[1] + 12.0 * v[0]) * h - (3.0 * a[0] - a[1]) * h2) / (2.0 * h3),
        (-30.0 * d + (14.0 * v[1] + 16.0 * v[0]) * h + (3.0 * a[0] - 2.0 * a[1]) * h2)
            / (2.0 * h3 * h),
        (12.0 * d - 6.0 * (v[1] + v[0]) * h + (a[1] - a[0]) * h2) / (2.0 * h3 * h2),
    ]
}

/// Cubic from `q0` to `qf` in `duration` seconds with end velocities `v0`, `vf`
/// (all per joint, length n; zeros give eqs. (31)–(33)).
pub fn cubic(q0: &[f64], qf: &[f64], duration: f64, v0: &[f64], vf: &[f64]) -> Result<Pp> {
    let n = q0.len();
    check_vec("q0", q0, n)?;
    check_vec("qf", qf, n)?;
    check_vec("v0", v0, n)?;
    check_vec("vf", vf, n)?;
    check_duration("duration", duration, 3)?;
    check_motion("duration", q0, qf, duration, 3)?;
    let mut coefs = Vec::with_capacity(4 * n);
    for j in 0..n {
        coefs.extend(hermite3(q0[j], qf[j], v0[j], vf[j], duration));
    }
    let mut b = PpBuilder::new(n, 4);
    b.piece(0.0, duration, &coefs);
    b.finish(duration, "duration")
}

/// Quintic from `q0` to `qf` in `duration` seconds with end velocities `v0`, `vf`
/// and end accelerations `a0`, `af` (per joint, length n).
#[allow(clippy::too_many_arguments)]
pub fn quintic(
    q0: &[f64],
    qf: &[f64],
    duration: f64,
    v0: &[f64],
    vf: &[f64],
    a0: &[f64],
    af: &[f64],
) -> Result<Pp> {
    let n = q0.len();
    for (name, x) in [
        ("q0", q0),
        ("qf", qf),
        ("v0", v0),
        ("vf", vf),
        ("a0", a0),
        ("af", af),
    ] {
        check_vec(name, x, n)?;
    }
    check_duration("duration", duration, 5)?;
    check_motion("duration", q0, qf, duration, 5)?;
    let mut coefs = Vec::with_capacity(6 * n);
    for j in 0..n {
        coefs.extend(hermite5(
            [q0[j], qf[j]],
            [v0[j], vf[j]],
            [a0[j], af[j]],
            duration,
        ));
    }
    let mut b = PpBuilder::new(n, 6);
    b.piece(0.0, duration, &coefs);
    b.finish(duration, "duration")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_cubic_example() {
        // 10° → 70° in 3 s: a2 = 20 °/s², a3 = −40/9 °/s³, q(1.5) = 40°, peak 30 °/s.
        let pp = cubic(&[10.0], &[70.0], 3.0, &[0.0], &[0.0]).unwrap();
        let c = pp.coef(0, 0);
        assert!((c[2] - 20.0).abs() < 1e-12);
        assert!((c[3] + 40.0 / 9.0).abs() < 1e-12);
        let (q, qd, qdd, _) = pp.eval(1.5);
        assert!((q[0] - 40.0).abs() < 1e-12);
        assert!((qd[0] - 30.0).abs() < 1e-12);
        assert!(qdd[0].abs() < 1e-12);
        let (q, qd, _, _) = pp.eval(3.0);
        assert!((q[0] - 70.0).abs() < 1e-12 && qd[0].abs() < 1e-12);
    }

    #[test]
    fn quintic_meets_all_six_conditions() {
        let (q0, qf, v0, vf, a0, af, t) = (0.3, -1.2, 0.4, -0.2, 1.5, -0.7, 1.7);
        let pp = quintic(&[q0], &[qf], t, &[v0], &[vf], &[a0], &[af]).unwrap();
        let (q, qd, qdd, _) = pp.eval(0.0);
        assert!(
            (q[0] - q0).abs() < 1e-13 && (qd[0] - v0).abs() < 1e-13 && (qdd[0] - a0).abs() < 1e-13
        );
        let (q, qd, qdd, _) = pp.eval(t);
        assert!((q[0] - qf).abs() < 1e-12, "{}", q[0]);
        assert!((qd[0] - vf).abs() < 1e-12, "{}", qd[0]);
        assert!((qdd[0] - af).abs() < 1e-11, "{}", qdd[0]);
    }

    #[test]
    fn moves_too_small_for_their_span_are_refused() {
        // Hand derivation: a quintic 0 → 1e-300 over 80,462 s has c5 = 6Δ/T⁵ ≈ 1.8e-324
        // and c3 = 10Δ/T³ ≈ 1.9e-314, both subnormal: refused, naming `duration`.
        let e = quintic(&[0.0], &[1e-300], 80_462.0, &[0.0], &[0.0], &[0.0], &[0.0]);
        let e = e.unwrap_err().to_string();
        assert!(e.contains("duration") && e.contains("normal range"), "{e}");
        let e = cubic(&[0.0], &[1e-300], 80_462.0, &[0.0], &[0.0]).unwrap_err();
        assert!(e.to_string().contains("duration"), "{e}");
        // The same move over 1 s has normal coefficients (3e-300, −2e-300) and ends
        // at qf to rounding; a joint that does not move at all is exact at any scale.
        let pp = cubic(&[0.0, 5.0], &[1e-300, 5.0], 1.0, &[0.0; 2], &[0.0; 2]).unwrap();
        let (q, _, _, _) = pp.eval(1.0);
        assert!(
            (q[0] - 1e-300).abs() <= 4.0 * f64::EPSILON * 1e-300,
            "{}",
            q[0]
        );
        assert_eq!(q[1], 5.0);
        // 1e300 in 2^-9 s: a3 = −2Δ/T³ overflows.
        let e = cubic(&[0.0], &[1e300], 0.001953125, &[0.0], &[0.0]).unwrap_err();
        assert!(e.to_string().contains("duration") && e.to_string().contains("range"));
        let pp = cubic(&[1e-300], &[1e-300], 80_462.0, &[0.0], &[0.0]).unwrap();
        assert_eq!(pp.eval(80_462.0).0, vec![1e-300]);
    }

    #[test]
    fn bad_input_names_the_argument() {
        let e = cubic(&[0.0], &[1.0, 2.0], 1.0, &[0.0], &[0.0]).unwrap_err();
        assert!(e.to_string().contains("qf"), "{e}");
        let e = cubic(&[0.0], &[1.0], 0.0, &[0.0], &[0.0]).unwrap_err();
        assert!(e.to_string().contains("duration"), "{e}");
        let e = cubic(&[f64::NAN], &[1.0], 1.0, &[0.0], &[0.0]).unwrap_err();
        assert!(e.to_string().contains("q0"), "{e}");
        assert!(cubic(&[], &[], 1.0, &[], &[]).is_err());
    }
}
