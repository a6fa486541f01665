//! Velocity, acceleration and jerk limits: exact peaks, reports and uniform time
//! scaling.
//!
//! Peaks are exact: on each segment the maximum of `|q^{(k)}|` is attained at an end
//! or at a sign change of `q^{(k+1)}`, found as polynomial roots (not by sampling).
//! Where the derivative of order `k − 1` jumps at a breakpoint (an acceleration jump
//! of an LSPB, say) the peak of order `k` is infinite, located at that breakpoint.
//!
//! Uniform time scaling by `k` (duration `k·T`) divides velocity by `k`, acceleration
//! by `k²` and jerk by `k³`, so the shortest duration that respects all limits has
//! `k = max over joints and orders of (peak / limit)^(1/order)`; with that `k` one
//! joint is exactly at one of its limits.

use super::invalid;
use super::piece::{deriv, eval, max_abs_on};
use super::pp::Pp;
use crate::error::{Error, Result};

/// Names of the derivative orders 1, 2, 3.
pub const KINDS: [&str; 3] = ["velocity", "acceleration", "jerk"];
/// Names of the limit arguments of orders 1, 2, 3.
pub const LIMIT_NAMES: [&str; 3] = ["vmax", "amax", "jmax"];

/// Relative size of a jump at a breakpoint that counts as a discontinuity.
const JUMP_RTOL: f64 = 1e-9;

/// Peak absolute velocity, acceleration and jerk of each joint, and when they occur.
#[derive(Debug, Clone, PartialEq)]
pub struct Peaks {
    /// `value[k − 1][j]`: max over the trajectory of `|q_j^{(k)}|` (∞ where order
    /// `k − 1` jumps).
    pub value: [Vec<f64>; 3],
    /// `time[k − 1][j]`: a time where that maximum is attained.
    pub time: [Vec<f64>; 3],
}

/// Exact peaks of a trajectory (see the module docs).
pub fn peaks(pp: &Pp) -> Peaks {
    let n = pp.n_joints();
    let mut value = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
    let mut time = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
    // Scale of each order (0..=2) for the jump test: max |value| at segment ends.
    let mut scale = [0.0f64; 3];
    for s in 0..pp.segments() {
        let (t0, h) = (pp.breaks()[s], pp.segment_len(s));
        for j in 0..n {
            let mut c = pp.coef(s, j).to_vec();
            for o in 0..=3 {
                if o < 3 {
                    scale[o] = scale[o].max(eval(&c, 0.0).abs()).max(eval(&c, h).abs());
                }
                if o > 0 {
                    let (v, x) = max_abs_on(&c, h);
                    if v > value[o - 1][j] {
                        value[o - 1][j] = v;
                        time[o - 1][j] = t0 + x;
                    }
                }
                c = deriv(&c);
            }
        }
    }
    // Derivatives may vanish at every segment end (heuristic via velocities): the
    // interior peaks are part of the scale too.
    for o in 1..3 {
        scale[o] = scale[o].max(max_finite(&value[o - 1]));
    }
    for s in 1..pp.segments() {
        let h = pp.segment_len(s - 1);
        for j in 0..n {
            let mut left = pp.coef(s - 1, j).to_vec();
            let mut right = pp.coef(s, j).to_vec();
            for o in 0..3 {
                let jump = (eval(&left, h) - eval(&right, 0.0)).abs();
                if jump > JUMP_RTOL * scale[o] && value[o][j].is_finite() {
                    value[o][j] = f64::INFINITY;
                    time[o][j] = pp.breaks()[s];
                }
                left = deriv(&left);
                right = deriv(&right);
            }
        }
    }
    Peaks { value, time }
}

fn max_finite(v: &[f64]) -> f64 {
    v.iter()
        .copied()
        .filter(|x| x.is_finite())
        .fold(0.0, f64::max)
}

/// Per-joint limits of velocity, acceleration and jerk (each optional; values > 0,
/// `inf` means unlimited).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Limits {
    /// Velocity limits, one per joint.
    pub vmax: Option<Vec<f64>>,
    /// Acceleration limits, one per joint.
    pub amax: Option<Vec<f64>>,
    /// Jerk limits, one per joint.
    pub jmax: Option<Vec<f64>>,
}

impl Limits {
    /// The limits of derivative order `k` (1, 2 or 3).
    pub fn order(&self, k: usize) -> Option<&[f64]> {
        match k {
            1 => self.vmax.as_deref(),
            2 => self.amax.as_deref(),
            3 => self.jmax.as_deref(),
            _ => None,
        }
    }

    /// Checks lengths (n) and values (> 0, not NaN).
    pub fn validate(&self, n: usize) -> Result<()> {
        for k in 1..=3 {
            let name = LIMIT_NAMES[k - 1];
            if let Some(l) = self.order(k) {
                if l.len() != n {
                    return Err(Error::ShapeMismatch {
                        what: name,
                        expected: format!("{n} values (one per joint)"),
                        found: format!("{} values", l.len()),
                    });
                }
                if let Some(i) = l.iter().position(|v| v.is_nan() || *v <= 0.0) {
                    return Err(invalid(
                        name,
                        format!("limits must be > 0 (inf: none), got {} at joint {i}", l[i]),
                    ));
                }
            }
        }
        Ok(())
    }
}

/// The worst use of one kind of limit.
#[derive(Debug, Clone, PartialEq)]
pub struct KindReport {
    /// Derivative order: 1 velocity, 2 acceleration, 3 jerk.
    pub order: usize,
    /// Worst `peak / limit` over the joints (> 1: violated; ∞: unbounded).
    pub ratio: f64,
    /// The joint of the worst ratio.
    pub joint: usize,
    /// When that joint's peak occurs.
    pub time: f64,
    /// That joint's peak `|q^{(order)}|`.
    pub peak: f64,
    /// That joint's limit.
    pub limit: f64,
    /// `peak / limit` of every joint (0 where unlimited).
    pub ratios: Vec<f64>,
}

/// The outcome of checking a trajectory against limits.
#[derive(Debug, Clone, PartialEq)]
pub struct LimitReport {
    /// One report per order 1, 2, 3 for which limits were given.
    pub kinds: [Option<KindReport>; 3],
    /// The time-scaling factor of the shortest duration that respects the limits
    /// (`duration · factor`); < 1 means the trajectory could be faster, 0 that it does
    /// not move, ∞ that no scaling helps (a jump).
    pub factor: f64,
}

/// Checks `pp` against `limits`.
pub fn check(pp: &Pp, limits: &Limits) -> Result<LimitReport> {
    limits.validate(pp.n_joints())?;
    let pk = peaks(pp);
    let mut kinds: [Option<KindReport>; 3] = [None, None, None];
    let mut factor: f64 = 0.0;
    for (k, slot) in kinds.iter_mut().enumerate() {
        let Some(lim) = limits.order(k + 1) else {
            continue;
        };
        let ratios: Vec<f64> = pk.value[k]
            .iter()
            .zip(lim)
            .map(|(&p, &l)| if l.is_infinite() { 0.0 } else { p / l })
            .collect();
        let mut joint = 0;
        for (j, r) in ratios.iter().enumerate() {
            if *r > ratios[joint] {
                joint = j;
            }
        }
        let ratio = ratios[joint];
        factor = factor.max(ratio.powf(1.0 / (k + 1) as f64));
        *slot = Some(KindReport {
            order: k + 1,
            ratio,
            joint,
            time: pk.time[k][joint],
            peak: pk.value[k][joint],
            limit: lim[joint],
            ratios,
        });
    }
    Ok(LimitReport { kinds, factor })
}

/// The same path re-timed (uniform time scaling) to the shortest duration that
/// respects `limits`, and the factor applied. A trajectory that does not move is
/// returned unchanged (factor 1). An unbounded peak (a jump of the order below) is an
/// error naming that limit.
pub fn scaled(pp: &Pp, limits: &Limits) -> Result<(Pp, f64)> {
    if (1..=3).all(|k| limits.order(k).is_none()) {
        return Err(invalid("limits", "give at least one of vmax, amax, jmax"));
    }
    let report = check(pp, limits)?;
    for kr in report.kinds.iter().flatten() {
        if kr.ratio.is_infinite() {
            let below = ["position", "velocity", "acceleration"][kr.order - 1];
            return Err(invalid(
                LIMIT_NAMES[kr.order - 1],
                format!(
                    "the {below} of joint {} jumps at t = {}, so its {} is unbounded and no time scaling can respect {}",
                    kr.joint, kr.time, KINDS[kr.order - 1], LIMIT_NAMES[kr.order - 1]
                ),
            ));
        }
    }
    if report.factor == 0.0 {
        return Ok((pp.clone(), 1.0));
    }
    // The limit that sets the factor (largest ratio^(1/order)) names the error.
    let binding = report
        .kinds
        .iter()
        .flatten()
        .max_by(|a, b| {
            let r = |k: &KindReport| k.ratio.powf(1.0 / k.order as f64);
            r(a).total_cmp(&r(b))
        })
        .map_or("limits", |k| LIMIT_NAMES[k.order - 1]);
    Ok((pp.time_scaled_as(report.factor, binding)?, report.factor))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::traj::{cubic, lspb, quintic};

    #[test]
    fn cubic_and_quintic_peaks_are_analytic() {
        let (d, t) = (60.0, 3.0);
        let pk = peaks(&cubic(&[10.0], &[70.0], t, &[0.0], &[0.0]).unwrap());
        assert!((pk.value[0][0] - 1.5 * d / t).abs() < 1e-12);
        assert!((pk.time[0][0] - 1.5).abs() < 1e-9);
        assert!((pk.value[1][0] - 6.0 * d / (t * t)).abs() < 1e-12);
        assert!((pk.value[2][0] - 12.0 * d / (t * t * t)).abs() < 1e-12);
        let z = [0.0];
        let pk = peaks(&quintic(&[10.0], &[70.0], t, &z, &z, &z, &z).unwrap());
        assert!((pk.value[0][0] - 15.0 / 8.0 * d / t).abs() < 1e-12);
        assert!((pk.value[1][0] - 10.0 / 3f64.sqrt() * d / (t * t)).abs() < 1e-11);
        assert!((pk.value[2][0] - 60.0 * d / (t * t * t)).abs() < 1e-11);
    }

    #[test]
    fn lspb_jerk_is_unbounded_and_scaling_is_tight() {
        let pp = lspb(&[0.0, 1.0], &[2.0, 1.0], 2.0, 0.25).unwrap();
        let pk = peaks(&pp);
        assert!(pk.value[2][0].is_infinite());
        assert_eq!(pk.value[0][1], 0.0);
        let lim = Limits {
            vmax: Some(vec![0.5, 0.5]),
            amax: Some(vec![10.0, 10.0]),
            jmax: None,
        };
        let (s, k) = scaled(&pp, &lim).unwrap();
        let r = check(&s, &lim).unwrap();
        let v = r.kinds[0].as_ref().unwrap();
        assert!((v.ratio - 1.0).abs() < 1e-12 && v.joint == 0);
        assert!((s.duration() - 2.0 * k).abs() < 1e-12);
        assert!((r.factor - 1.0).abs() < 1e-12);
        let lim = Limits {
            jmax: Some(vec![1.0, 1.0]),
            ..Limits::default()
        };
        assert!(scaled(&pp, &lim).unwrap_err().to_string().contains("jmax"));
        let bad = Limits {
            vmax: Some(vec![0.0, 1.0]),
            ..Limits::default()
        };
        assert!(check(&pp, &bad).unwrap_err().to_string().contains("vmax"));
    }
}
