//! A stage that the forward pass leaves at rest at both ends, split in two.
//!
//! The forward pass can leave `x = 0` at the last inner grid point: from the
//! controllable bound `X_{S−2}` the only admissible `u` may stop the path exactly
//! there (an acceleration line of the stage before meets the link `x_{S−1} ≥ 0`;
//! the greedy pass rides `X_{S−2}` because `x_{S−1} = 0` is in `K_{S−1}`). The last
//! stage is then rest to rest, which one constant `s̈` cannot do in finite time.
//! In floating point the stop is often not exactly 0 but a rounding residue
//! (`x_{S−1}` ≈ 10⁻¹⁶ `x_{S−2}`): the last stage then lasts 10⁷ s or more. A stage
//! that ends at rest and starts below [`REST`] times its start's controllable bound
//! counts as at rest at both ends ([`at_rest`]); its start is set to 0 (a change of
//! the stage before's `s̈` by the residue over `2Δ`, within the rounding the exact
//! peaks and the uniform correction cover).
//! (Elsewhere a stage from rest always moves: its largest `u` at `x = 0` is
//! `min(c, X_{i+1}/(2Δ)) > 0`.) Such a stage `[0, Δ]` (in `σ` from its start) is
//! split at a point `σ_m` into an acceleration from rest with constant `s̈` and a
//! deceleration to rest: with `w(σ) = σ/σ_m` before the split and
//! `(Δ − σ)/(Δ − σ_m)` after it, `x(σ) = x_m w(σ)` and `u = ±x_m/(2σ_m)` resp.
//! `−x_m/(2(Δ − σ_m))`, so every limit at a point of the stage is linear in the
//! speed `x_m` at the split:
//!
//! * velocity: `q′² x_m w ≤ v²` (and `x_m w ≤ ṡ_max²`);
//! * acceleration: `|q′ u + q″ x| = x_m |q′ u₁ + q″ w| ≤ a`, with `u₁ = u/x_m`;
//!
//! imposed at the stage's points on both sub-stages they belong to (the split point
//! on both, as the interpolation discretisation does at a grid point). [`rest_peak`]
//! is the smallest of these bounds: the fastest such motion, exact on the refined
//! grid. The profile elsewhere is the forward pass's, unchanged.

use super::{invalid, Cubic, RetimeParams};
use crate::error::Result;

/// Below this fraction of its controllable bound, the start of a stage that ends at
/// rest is a rounding residue of 0 (see the module docs).
const REST: f64 = 1e-12;

/// Whether a stage from `x0` (controllable bound `x0_max`) to `x1` is at rest at
/// both ends (see the module docs).
pub(super) fn at_rest(x0: f64, x0_max: f64, x1: f64) -> bool {
    x1 == 0.0 && x0 <= REST * x0_max
}

/// The velocity bound on `x` at a point with tangent `d1` (n values): `ṡ_max²`
/// and `v_j²/q′_j²` of every joint that moves and has a finite limit.
pub(super) fn vel_bound(d1: &[f64], vmax: &[f64], sd2: f64) -> f64 {
    let mut v = sd2;
    for (&a, &vm) in d1.iter().zip(vmax) {
        let v2 = vm * vm;
        if a != 0.0 && v2.is_finite() {
            v = v.min(v2 / (a * a));
        }
    }
    v
}

/// A point where the limits of a rest-to-rest stage hold: `σ` from the stage's
/// start, `q′` and `q″` of every joint there.
pub(super) struct Point<'a> {
    pub sigma: f64,
    pub d1: &'a [f64],
    pub d2: &'a [f64],
}

/// The largest `x_m` at the split `split` (`0 < split < delta`) of a stage of
/// length `delta` at rest at both ends, under the limits at `points` (see the
/// module docs); `inf` when nothing bounds it.
pub(super) fn rest_peak(
    delta: f64,
    split: f64,
    points: &[Point<'_>],
    vmax: &[f64],
    amax: &[f64],
    sd2: f64,
) -> f64 {
    let mut xm = f64::INFINITY;
    for pt in points {
        // The sub-stages the point belongs to: (w, u₁).
        let before = (pt.sigma <= split).then(|| (pt.sigma / split, 0.5 / split));
        let after = (pt.sigma >= split).then(|| {
            let rest = delta - split;
            ((delta - pt.sigma) / rest, -0.5 / rest)
        });
        for (w, u1) in before.into_iter().chain(after) {
            if w > 0.0 {
                xm = xm.min(vel_bound(pt.d1, vmax, sd2) / w);
            }
            for ((&q1, &q2), &a) in pt.d1.iter().zip(pt.d2).zip(amax) {
                let k = (q1 * u1 + q2 * w).abs();
                if k > 0.0 && a.is_finite() {
                    xm = xm.min(a / k);
                }
            }
        }
    }
    xm
}

/// `x` at the middle of a stage of [`super::retime`] of length `delta` at rest at both
/// ends, from the cubics at its start, middle and end.
pub(super) fn split_rest_stage(
    p: &RetimeParams<'_>,
    s0: f64,
    delta: f64,
    at: &[&[Cubic]; 3],
) -> Result<f64> {
    let derivs: Vec<(Vec<f64>, Vec<f64>)> = at
        .iter()
        .map(|cs| {
            (
                cs.iter().map(|c| c[1]).collect(),
                cs.iter().map(|c| 2.0 * c[2]).collect(),
            )
        })
        .collect();
    let points: Vec<Point<'_>> = derivs
        .iter()
        .zip([0.0, 0.5 * delta, delta])
        .map(|((d1, d2), sigma)| Point { sigma, d1, d2 })
        .collect();
    let xm = rest_peak(
        delta,
        0.5 * delta,
        &points,
        p.vmax,
        p.amax,
        p.sd_max * p.sd_max,
    );
    rest_speed(xm, s0)
}

/// The speed [`rest_peak`] found at the split of the stage starting at `at`, or why
/// there is none.
pub(super) fn rest_speed(xm: f64, at: f64) -> Result<f64> {
    if xm.is_finite() && xm > 0.0 {
        Ok(xm)
    } else if xm.is_finite() {
        Err(invalid(
            "path",
            format!("the path cannot move from rest at s = {at} (x = {xm} at the split)"),
        ))
    } else {
        Err(invalid(
            "vmax",
            format!(
                "nothing bounds the path speed at s = {at}: give finite joint speed \
                 limits (or a tool speed)"
            ),
        ))
    }
}
