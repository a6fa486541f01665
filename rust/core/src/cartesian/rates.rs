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
