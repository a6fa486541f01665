//! The composed polynomials of the re-timed motion, their exact peaks and the
//! uniform slow-down: shared by [`super::retime`] and [`super::retime_grouped`].

use super::{quadratic_roots, ORDER, STRIDE};

/// One spline piece composed with the stage's motion: `c` is the cubic
/// `[q, q′, q″/2, q‴/6]` at the piece's start, `x0 = ṡ²` there, `e1 = √x0`,
/// `e2 = s̈/2` (constant over the stage), `delta` the piece's length in `s`. Writes
/// the degree-6 polynomial in `τ` (ascending powers, [`ORDER`] values) to `out` and
/// returns the exact peaks over the piece: the largest squared speed `q̇²` and the
/// largest `|q̈|`.
#[inline]
pub(super) fn compose(
    c: &[f64],
    x0: f64,
    e1: f64,
    e2: f64,
    delta: f64,
    out: &mut [f64],
) -> (f64, f64) {
    let u = 2.0 * e2;
    let (c0, c1, c2, c3) = (c[0], c[1], c[2], c[3]);
    // Exact peaks over the piece. In σ = s − s_i ∈ [0, Δ]: q′ is a parabola, q″
    // linear and x = ṡ² = x_i + 2uσ linear, so q̈ = q′u + q″x is the quadratic
    // A0 + A1 σ + A2 σ² (peak at the ends or its vertex), and the squared speed
    // g = q′² x has dg/ds = 2 q′ q̈: its interior maxima are at the roots of that
    // quadratic (q′ = 0 are minima).
    let (q0, q1, q2) = (
        u * c1 + 2.0 * c2 * x0,
        6.0 * u * c2 + 6.0 * c3 * x0,
        15.0 * u * c3,
    );
    let acc = |sg: f64| (q0 + sg * (q1 + sg * q2)).abs();
    let speed2 = |sg: f64| {
        let d = c1 + sg * (2.0 * c2 + 3.0 * c3 * sg);
        d * d * (x0 + 2.0 * u * sg).max(0.0)
    };
    let mut a_peak = acc(0.0).max(acc(delta));
    let mut v_peak = speed2(0.0).max(speed2(delta));
    let (roots, count) = quadratic_roots(q0, q1, q2);
    for &r in &roots[..count] {
        if r > 0.0 && r < delta {
            v_peak = v_peak.max(speed2(r));
        }
    }
    if q2 != 0.0 {
        let v = -q1 / (2.0 * q2);
        if v > 0.0 && v < delta {
            a_peak = a_peak.max(acc(v));
        }
    }
    out[0] = c0;
    out[1] = c1 * e1;
    out[2] = c1 * e2 + c2 * e1 * e1;
    out[3] = 2.0 * c2 * e1 * e2 + c3 * e1 * e1 * e1;
    out[4] = c2 * e2 * e2 + 3.0 * c3 * e1 * e1 * e2;
    out[5] = 3.0 * c3 * e1 * e2 * e2;
    out[6] = c3 * e2 * e2 * e2;
    (v_peak, a_peak)
}

/// The exact peak ratios `max |q̇_j|/v_j`, `max |q̈_j|/a_j` from the per-joint peaks
/// (largest squared speed, largest `|q̈|`) and the uniform slow-down
/// `k = max(1, speed_ratio, √accel_ratio)`. √ and division by a positive limit are
/// monotone: the maximum of the ratios is the ratio of the maxima.
pub(super) fn peak_ratios(
    v_peaks: &[f64],
    a_peaks: &[f64],
    vmax: &[f64],
    amax: &[f64],
) -> (f64, f64, f64) {
    let (mut speed_ratio, mut accel_ratio) = (0.0f64, 0.0f64);
    for j in 0..v_peaks.len() {
        speed_ratio = speed_ratio.max(v_peaks[j].sqrt() / vmax[j]);
        accel_ratio = accel_ratio.max(a_peaks[j] / amax[j]);
    }
    let correction = speed_ratio.max(accel_ratio.sqrt()).max(1.0);
    (speed_ratio, accel_ratio, correction)
}

/// Uniform slow-down by `k` so that the exact peaks respect the limits: times × k,
/// coefficient of τ^m × k^(−m) (blocks of [`STRIDE`], the padding stays 0),
/// ṡ² × k^(−2). Nothing changes for `k = 1`.
pub(super) fn slow_down(k: f64, times: &mut [&mut Vec<f64>], coefs: &mut [f64], x: &mut [f64]) {
    if k <= 1.0 {
        return;
    }
    let inv = 1.0 / k;
    let scale: [f64; ORDER] = std::array::from_fn(|m| inv.powi(m as i32));
    for ts in times.iter_mut() {
        for t in ts.iter_mut() {
            *t *= k;
        }
    }
    for c in coefs.chunks_exact_mut(STRIDE) {
        // The zip stops at ORDER: the padding stays 0.
        for (v, f) in c.iter_mut().zip(&scale) {
            *v *= f;
        }
    }
    for v in x.iter_mut() {
        *v *= inv * inv;
    }
}
