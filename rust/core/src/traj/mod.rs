//! Joint-space trajectories (paper section III, SPEC §6).
//!
//! Every method builds an exact [`Pp`]: one piecewise polynomial per joint over a
//! breakpoint grid shared by all joints (all joints of a move share its duration). One
//! sampler ([`Pp::sample`]) serves all methods: a segment search per time point and a
//! Horner pass per joint that yields position, velocity, acceleration and jerk.
//!
//! | method | module | continuity |
//! |---|---|---|
//! | [`cubic`], [`quintic`] | [`poly`] | C∞ inside, end states as given |
//! | [`via_cubic`] | [`via`] | C1 (given / heuristic velocities), C2 (spline) |
//! | [`lspb`](fn@lspb), [`via_lspb`] | [`lspb`](mod@lspb) | C1 |
//! | [`bspline_interp`], [`bspline_control`] | [`bspline`] | C^(p−1) |
//! | [`hybrid`](fn@hybrid) | [`hybrid`](mod@hybrid) | C2, zero velocity and acceleration at both ends |
//!
//! Limits ([`limits`]) use exact extrema of the derivative polynomials, and uniform
//! time scaling ([`Pp::time_scaled`]).
//!
//! Conventions: times in seconds from 0 to the duration; joint values in any unit
//! (radians in the Python API); per-joint arrays have length `n` (any number of
//! joints); point lists are row-major `(K, n)`.

mod band;
pub mod bspline;
mod builder;
pub mod hybrid;
pub mod limits;
pub mod lspb;
mod piece;
pub mod poly;
mod pp;
mod sampler;
pub mod via;

pub use bspline::{bspline_control, bspline_interp, BSpline};
pub use hybrid::{hybrid, HybridParams, HybridTiming};
pub use limits::{KindReport, LimitReport, Limits, Peaks};
pub use lspb::{lspb, via_lspb};
pub use poly::{cubic, quintic};
pub use pp::{Pp, PARALLEL_MIN_SAMPLES, SAMPLE_CHUNK};
pub use via::{via_cubic, EndCondition, ViaVelocities};

use crate::error::{Error, Result};

fn invalid(param: &'static str, reason: impl Into<String>) -> Error {
    Error::InvalidArgument {
        param,
        reason: reason.into(),
    }
}

/// All values finite, or an error naming `param` and the first bad index.
pub(crate) fn check_finite(param: &'static str, x: &[f64]) -> Result<()> {
    // One pass without an early exit first, the index only on failure.
    if all_finite(x) {
        return Ok(());
    }
    match x.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(invalid(
            param,
            format!("contains NaN or inf (at flat index {i})"),
        )),
        None => Ok(()),
    }
}

/// Whether every value is finite, in one pass without an early exit: `v · 0` is ±0
/// for a finite `v` and NaN for ±inf or NaN, and a sum of ±0 is ±0 while NaN
/// propagates, so eight running sums of `v · 0` are all zero exactly when every
/// value is finite (eight independent sums: it vectorises, about one instruction
/// per value).
pub(crate) fn all_finite(x: &[f64]) -> bool {
    let mut acc = [0.0f64; 8];
    let mut chunks = x.chunks_exact(8);
    for c in &mut chunks {
        for (a, &v) in acc.iter_mut().zip(c) {
            *a += v * 0.0;
        }
    }
    for (a, &v) in acc.iter_mut().zip(chunks.remainder()) {
        *a += v * 0.0;
    }
    acc.iter().all(|&a| a == 0.0)
}

/// `x` has exactly `n` values, all finite.
pub(crate) fn check_vec(param: &'static str, x: &[f64], n: usize) -> Result<()> {
    if x.len() != n {
        return Err(Error::ShapeMismatch {
            what: param,
            expected: format!("{n} values (one per joint)"),
            found: format!("{} values", x.len()),
        });
    }
    check_finite(param, x)
}

/// Range of `h^m` for a polynomial piece of degree `m` over a span of `h` seconds.
///
/// Pieces are stored as monomials in time since the piece start, so their
/// coefficients are `c_k ∝ Δ/h^k` (k ≤ m) for a move of size Δ, and the sampler
/// multiplies them back by `t^k ≤ h^k` and by up to `m! ≤ 120` for the derivatives.
/// For every coefficient to be a finite, normal float64 for moves of 1e-18 to 1e18
/// (radians or any unit), `Δ/h^m ≤ MAX/120` and `Δ/h^m ≥ MIN_POSITIVE`:
/// `h^m ∈ [1e18·120/1.8e308, 1e-18/2.2e-308] ⊃ [1e-288, 1e289]`. Outside that the
/// arithmetic silently loses the move (`cubic(0, 1, 1e103)` ended at 3), so the
/// constructors refuse it, naming their argument.
const SPAN_POW: (f64, f64) = (1e-288, 1e289);

/// A span of `h` seconds that a piece of degree `degree` can carry (see
/// [`SPAN_POW`]); the error names `param` and the usable range.
pub(crate) fn check_span(param: &'static str, h: f64, degree: i32) -> Result<()> {
    if degree <= 0 {
        return Ok(());
    }
    let hm = h.powi(degree);
    if hm >= SPAN_POW.0 && hm <= SPAN_POW.1 {
        return Ok(());
    }
    let m = f64::from(degree);
    Err(invalid(
        param,
        format!(
            "a span of {h:e} s is outside what this trajectory's float64 arithmetic carries \
             (its pieces of degree {degree} need spans from {:.1e} to {:.1e} s: the \
             coefficients scale as 1/span^{degree}); rescale the time unit",
            SPAN_POW.0.powf(1.0 / m),
            SPAN_POW.1.powf(1.0 / m)
        ),
    ))
}

/// A move from `a` to `b` (per joint) over a span of `h` seconds whose pieces of
/// degree `degree` float64 can carry: the coefficients of such a move are of size
/// up to `|b − a|/h^k` (k = 1 … degree), and the smallest of those bounds must be a
/// normal float64, or the coefficients are subnormal or zero and the move ends
/// elsewhere (a cubic 0 → 1e-300 over 1.1e12 s stood still). Joints that do not move
/// pass. The error names `param`, the argument that set the span.
pub(crate) fn check_motion(
    param: &'static str,
    a: &[f64],
    b: &[f64],
    h: f64,
    degree: i32,
) -> Result<()> {
    let top = if h < 1.0 { h } else { h.powi(degree.max(1)) };
    for (j, (x, y)) in a.iter().zip(b).enumerate() {
        let d = (y - x).abs();
        if d > 0.0 && d / top < f64::MIN_POSITIVE {
            return Err(invalid(
                param,
                format!(
                    "joint {j} moves by {d:e} over a span of {h:e} s: its coefficients \
                     (of size move/span^k, down to {:e}) fall below float64's normal \
                     range ({:e}) and would lose the move; move by more, over less time, \
                     or rescale the position or time unit",
                    d / top,
                    f64::MIN_POSITIVE
                ),
            ));
        }
    }
    Ok(())
}

/// A finite, strictly positive duration that pieces of degree `degree` can carry.
pub(crate) fn check_duration(param: &'static str, t: f64, degree: i32) -> Result<()> {
    if !t.is_finite() || t <= 0.0 {
        return Err(invalid(param, format!("must be finite and > 0, got {t}")));
    }
    check_span(param, t, degree)
}

/// Point times: at least `min` values, finite, starting at 0, strictly increasing,
/// each interval a span pieces of degree `degree` can carry ([`check_span`]).
pub(crate) fn check_times(param: &'static str, t: &[f64], min: usize, degree: i32) -> Result<()> {
    if t.len() < min {
        return Err(invalid(
            param,
            format!("needs at least {min} values, got {}", t.len()),
        ));
    }
    check_finite(param, t)?;
    if t.first() != Some(&0.0) {
        return Err(invalid(
            param,
            format!(
                "must start at 0, got {}",
                t.first().copied().unwrap_or(f64::NAN)
            ),
        ));
    }
    for (i, w) in t.windows(2).enumerate() {
        if let [a, b] = w {
            if b <= a {
                return Err(invalid(
                    param,
                    format!(
                        "must be strictly increasing: {param}[{}] = {b} <= {param}[{i}] = {a}",
                        i + 1
                    ),
                ));
            }
            check_span(param, b - a, degree)?;
        }
    }
    Ok(())
}

/// `points` is a row-major `(K, n)` block with `K >= min` rows and finite values;
/// returns `K`.
pub(crate) fn check_points(
    param: &'static str,
    points: &[f64],
    n: usize,
    min: usize,
) -> Result<usize> {
    if n == 0 {
        return Err(invalid("n_joints", "must be at least 1"));
    }
    if points.len() % n != 0 {
        return Err(Error::ShapeMismatch {
            what: param,
            expected: format!("a multiple of {n} values (shape (K, {n}))"),
            found: format!("{} values", points.len()),
        });
    }
    let k = points.len() / n;
    if k < min {
        return Err(invalid(
            param,
            format!("needs at least {min} points, got {k}"),
        ));
    }
    check_finite(param, points)?;
    Ok(k)
}
