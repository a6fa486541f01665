//! Joint rates `dq/ds` of a chosen joint sequence by finite differences, numpy's
//! `np.gradient` (first-order edges) bit for bit, one continuous piece at a time.
//!
//! A piece is a maximal run of samples joined by continuous gaps (`gap == 0`). On a
//! piece of `n ≥ 3` samples with spacings `h_i = s_{i+1} − s_i`, the interior
//! rate is the second-order central difference of non-uniform spacing,
//! `a f_{i−1} + b f_i + c f_{i+1}` with `a = −h_i / (h_{i−1}(h_{i−1} + h_i))`,
//! `b = (h_i − h_{i−1}) / (h_{i−1} h_i)`, `c = h_{i−1} / (h_i (h_{i−1} + h_i))`, or
//! `(f_{i+1} − f_{i−1}) / (2h)` when every spacing of the piece is the same `h`
//! (numpy reduces equal spacings to that scalar case); the ends are one-sided,
//! `(f_1 − f_0)/h_0` and `(f_{n−1} − f_{n−2})/h_{n−2}`. A piece of two samples gets
//! its one slope at both, an isolated sample 0, and a piece whose first sample has
//! no joint vector (NaN) stays NaN. Each operation is numpy's, in numpy's order, so
//! the result is the same to the bit.

use crate::error::{Error, Result};

/// Joints per sample.
const J: usize = 6;

/// `dq/ds` (M × 6, sample-major) of the joint samples `q` (M × 6) at the path
/// parameters `s` (M, increasing) with the gap kinds `gap` (M − 1: 0 continuous,
/// else a break) into `out` (M × 6); see the module docs.
///
/// ```
/// use sixr_core::cartesian::joint_rates;
/// // q = s² on s = 0, 1, 3 (non-uniform): interior 2·s = 2 exactly, ends one-sided.
/// let s = [0.0, 1.0, 3.0];
/// let q: Vec<f64> = s.iter().flat_map(|&v| [v * v; 6]).collect();
/// let mut out = [0.0; 18];
/// joint_rates(&s, &q, &[0, 0], &mut out).unwrap();
/// assert_eq!((out[0], out[6], out[12]), (1.0, 2.0, 4.0));
/// ```
pub fn joint_rates(s: &[f64], q: &[f64], gap: &[u8], out: &mut [f64]) -> Result<()> {
    let m = s.len();
    let shape = |what: &'static str, expected: usize, found: usize| Error::ShapeMismatch {
        what,
        expected: format!("{expected} values"),
        found: format!("{found} values"),
    };
    if q.len() != m * J {
        return Err(shape("q", m * J, q.len()));
    }
    if gap.len() != m.saturating_sub(1) {
        return Err(shape("gap", m.saturating_sub(1), gap.len()));
    }
    if out.len() != m * J {
        return Err(shape("out", m * J, out.len()));
    }
    out.fill(f64::NAN);
    let mut a = 0;
    while a < m {
        let mut b = a + 1;
        while b < m && gap[b - 1] == 0 {
            b += 1;
        }
        piece(&s[a..b], &q[a * J..b * J], &mut out[a * J..b * J]);
        a = b;
    }
    Ok(())
}

/// The rates of one continuous piece (`s`: n ≥ 1 values, `q`, `out`: n × 6).
fn piece(s: &[f64], q: &[f64], out: &mut [f64]) {
    let n = s.len();
    if !q[..J].iter().all(|v| v.is_finite()) {
        return;
    }
    if n == 1 {
        out.fill(0.0);
        return;
    }
    if n == 2 {
        let h = s[1] - s[0];
        for j in 0..J {
            let d = (q[J + j] - q[j]) / h;
            (out[j], out[J + j]) = (d, d);
        }
        return;
    }
    let h0 = s[1] - s[0];
    let uniform = s.windows(2).all(|w| w[1] - w[0] == h0);
    for i in 1..n - 1 {
        let (f0, f1, f2) = (
            &q[(i - 1) * J..i * J],
            &q[i * J..(i + 1) * J],
            &q[(i + 1) * J..(i + 2) * J],
        );
        let o = &mut out[i * J..(i + 1) * J];
        if uniform {
            let den = 2.0 * h0;
            for ((o, &x0), &x2) in o.iter_mut().zip(f0).zip(f2) {
                *o = (x2 - x0) / den;
            }
        } else {
            let (d1, d2) = (s[i] - s[i - 1], s[i + 1] - s[i]);
            let a = -d2 / (d1 * (d1 + d2));
            let b = (d2 - d1) / (d1 * d2);
            let c = d1 / (d2 * (d1 + d2));
            for (((o, &x0), &x1), &x2) in o.iter_mut().zip(f0).zip(f1).zip(f2) {
                *o = a * x0 + b * x1 + c * x2;
            }
        }
    }
    let hn = s[n - 1] - s[n - 2];
    for j in 0..J {
        out[j] = (q[J + j] - q[j]) / h0;
        out[(n - 1) * J + j] = (q[(n - 1) * J + j] - q[(n - 2) * J + j]) / hn;
    }
}

/// What makes a joint rate a problem, for [`rate_ratio`]: the trigger is
/// `|dq/ds| · per_length / threshold` (the rate per unit of tool travel over its
/// threshold), and, with `speed = Some((c, vmax))`, the larger of that and
/// `|dq/ds| · c / vmax_j` (the joint speed at the nominal tool speed over its limit).
#[derive(Debug, Clone, Copy)]
pub struct RateTrigger {
    /// `L / Λ`: the robot's scale over the path's combined length.
    pub per_length: f64,
    /// The rate threshold (per unit of tool travel, times `L`).
    pub threshold: f64,
    /// `speed / Λ` and the joint speed limits, when both are given.
    pub speed: Option<(f64, [f64; 6])>,
}

/// Per sample and joint the trigger ratio of the joint rates `rates` (M × 6, from
/// [`joint_rates`]; ≥ 1: flagged) into `ratio` (M × 6), and its largest value per
/// sample into `row_max` (M).
///
/// The numpy expression it replaces, operation for operation (so bit for bit):
/// `r = abs(rates) * per_length / threshold`, with a speed
/// `r = maximum(r, abs(rates) * c / vmax)` (NaN if either is NaN), then
/// `nan_to_num(r)` (NaN → 0, ±∞ → ±`f64::MAX`) and `r.max(-1)`.
///
/// ```
/// use sixr_core::cartesian::{rate_ratio, RateTrigger};
/// let rates = [4.0, -8.0, 0.0, f64::NAN, 1.0, 2.0];
/// let (mut ratio, mut row_max) = ([0.0; 6], [0.0; 1]);
/// let t = RateTrigger { per_length: 0.5, threshold: 2.0, speed: None };
/// rate_ratio(&rates, t, &mut ratio, &mut row_max).unwrap();
/// assert_eq!(ratio, [1.0, 2.0, 0.0, 0.0, 0.25, 0.5]);
/// assert_eq!(row_max, [2.0]);
/// ```
pub fn rate_ratio(
    rates: &[f64],
    t: RateTrigger,
    ratio: &mut [f64],
    row_max: &mut [f64],
) -> Result<()> {
    let m = row_max.len();
    for (what, len) in [("rates", rates.len()), ("ratio", ratio.len())] {
        if len != m * J {
            return Err(Error::ShapeMismatch {
                what,
                expected: format!("{} values", m * J),
                found: format!("{len} values"),
            });
        }
    }
    let rows = rates
        .chunks_exact(J)
        .zip(ratio.chunks_exact_mut(J))
        .zip(row_max.iter_mut());
    for ((r, o), mx) in rows {
        for j in 0..J {
            let a = r[j].abs();
            let mut x = a * t.per_length / t.threshold;
            if let Some((c, vmax)) = t.speed {
                let y = a * c / vmax[j];
                // numpy's `maximum`: the first where it is ≥ or NaN, else the second.
                if !(x >= y || x.is_nan()) {
                    x = y;
                }
            }
            o[j] = if x.is_nan() {
                0.0
            } else if x.is_infinite() {
                f64::MAX.copysign(x)
            } else {
                x
            };
        }
        // numpy's max of six finite values (no NaN left): exact, any order.
        *mx = o.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    }
    Ok(())
}
