//! Time-optimal re-timing along a fixed joint path: TOPP by reachability analysis.
//!
//! The path is a piecewise cubic `q(s)` (the caller passes a spline through the
//! followed joint samples). With `x = ṡ²` and `u = s̈`, joint velocity and
//! acceleration are `q̇ = q′ ṡ` and `q̈ = q′ u + q″ x`, so box limits become, at each
//! grid point `s_i`,
//!
//! * velocity: `q′_j² x ≤ v_j²`, a bound on `x` alone (the maximum velocity curve);
//! * acceleration: `|q′_j u + q″_j x| ≤ a_j`, two half-planes in `(x, u)`.
//!
//! On stage `i` (`[s_i, s_{i+1}]`, length `Δ`) `u` is constant and
//! `x_{i+1} = x_i + 2Δ u`. Following Pham & Pham (TOPP-RA, 2018) with toppra's default
//! "interpolation" discretisation, the acceleration constraints of stage `i` hold at
//! both its ends (at `s_{i+1}` with `x_{i+1} = x + 2Δu`). A backward pass computes the
//! controllable sets `K_i = [0, X_i]` (the speeds from which the end can still be
//! reached at rest), a forward pass from rest takes the largest admissible `u` at each
//! stage. Per stage the constraints are half-planes `u ≥ p − r x` / `u ≤ p′ − r′ x`;
//! every lower-upper pair with `r′ > r` bounds `x ≤ (p′ − p)/(r′ − r)`, and the
//! smallest of these bounds (with the velocity bounds) is `X_i` — a closed form, 90
//! pairs for six joints, O(N) overall. Written as bands `u ∈ [−c − d x, c − d x]`,
//! a constraint's pairs are skipped when a test with the stage's smallest `c` and
//! largest `|d|` shows that none can bind (exact: rounding is monotone, so the skip
//! never changes `X_i`). `x = 0` is always
//! admissible, so `K_i` starts at 0 and the problem is always feasible; but the pass
//! can stop the path at the last inner grid point, leaving a last stage from rest to
//! rest, which is then split in two (`topp/rest.rs`).
//!
//! The result is exact in time: on each stage `s(τ) = s_i + ṡ_i τ + u τ²/2`, so the
//! cubic `q(s)` composed with it is a polynomial of degree 6 in `τ`, and the stage
//! lasts `2Δ/(ṡ_i + ṡ_{i+1})`. Between grid points the limits are not enforced (as in
//! any TOPP-RA); the caller checks the exact peaks of the result.
//!
//! [`retime_grouped`] (`topp/grouped.rs`) is the same on a grid coarser than the
//! spline's knots, with the constraints of every knot of a stage.
//!
//! The unit tests are in `topp/tests.rs`.

use crate::error::{Error, Result};
use crate::traj::{via_cubic, EndCondition, Pp, ViaVelocities};

mod compose;
mod grouped;
mod rest;
use compose::{compose_all, peak_ratios, slow_down, PieceMotion};
pub use grouped::{grid_knots, retime_grouped, GroupedParams};

/// Coefficients per joint and stage of the re-timed polynomials (degree 6).
pub const ORDER: usize = 7;

/// Coefficients per joint and stage as the trajectory stores them: [`ORDER`] padded
/// to the next order [`Pp`] keeps (8; the last is 0), so the coefficients are
/// written once, in place, and moved into the trajectory without a copy.
const STRIDE: usize = 8;

/// Inputs of [`retime`].
#[derive(Debug, Clone, Copy)]
pub struct RetimeParams<'a> {
    /// Knots of the path spline in `s`, S + 1 values, strictly increasing.
    pub breaks: &'a [f64],
    /// Spline coefficients, S·n·4: piece `p`, joint `j`, ascending powers of
    /// `s − breaks[p]`.
    pub coefs: &'a [f64],
    /// Joints n.
    pub n: usize,
    /// Grid stages of each spline piece (S values, each ≥ 1).
    pub sub: &'a [usize],
    /// Joint speed limits (n values, > 0, `inf` for none).
    pub vmax: &'a [f64],
    /// Joint acceleration limits (n values, > 0, `inf` for none).
    pub amax: &'a [f64],
    /// Largest path speed `ṡ` (> 0, `inf` for none): a constant tool speed where the
    /// joints allow it.
    pub sd_max: f64,
}

/// The time-optimal parametrisation and its trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct Retimed {
    /// Grid points `s_i`, N + 1 (with the split point of a stage at rest at both
    /// ends, `topp/rest.rs`).
    pub grid: Vec<f64>,
    /// Squared path speed `ṡ²` at the grid points (after the correction).
    pub x: Vec<f64>,
    /// Upper ends `X_i` of the controllable sets (before the correction).
    pub x_max: Vec<f64>,
    /// The bound on `ṡ²` from the joint speed limits and `sd_max` alone.
    pub x_vel: Vec<f64>,
    /// Time of each grid point (s), from 0.
    pub times: Vec<f64>,
    /// `q(t)`: one polynomial of degree 6 per stage and joint on the breakpoints
    /// `times` (ascending powers of `t − times[i]`, order padded to 8); with
    /// [`retime_grouped`], one per spline piece, on the times of every knot.
    pub trajectory: Pp,
    /// `max |q̇_j| / v_j` over the whole motion (not only at the grid points),
    /// exact: see [`retime`]'s code (per stage, `q̈` is a quadratic in `s` and the
    /// speed peaks where it vanishes).
    pub speed_ratio: f64,
    /// `max |q̈_j| / a_j` over the whole motion, exact.
    pub accel_ratio: f64,
    /// The uniform slow-down `k = max(1, speed_ratio, √accel_ratio)` already applied
    /// to `x`, `times` and `coefs` (TOPP-RA enforces the limits at the grid points
    /// only; after it the exact peaks are within the limits).
    pub correction: f64,
}

fn invalid(param: &'static str, reason: String) -> Error {
    Error::InvalidArgument { param, reason }
}

fn validate(p: &RetimeParams<'_>) -> Result<usize> {
    validate_path(p.breaks, p.coefs, p.n, p.vmax, p.amax, p.sd_max)?;
    let s = p.breaks.len() - 1;
    if p.sub.len() != s {
        return Err(Error::ShapeMismatch {
            what: "sub",
            expected: format!("{s} values (one per spline piece)"),
            found: format!("{} values", p.sub.len()),
        });
    }
    if let Some(i) = p.sub.iter().position(|&k| k == 0 || k > 1 << 20) {
        return Err(invalid(
            "sub",
            format!("piece {i}: {} must be in 1 ..= 2^20", p.sub[i]),
        ));
    }
    let stages: usize = p.sub.iter().sum();
    if stages > 1 << 26 {
        return Err(invalid(
            "sub",
            format!("at most 2^26 stages in all, got {stages}"),
        ));
    }
    Ok(stages)
}

/// The checks of the spline and the limits shared by [`retime`] and
/// [`retime_grouped`].
fn validate_path(
    breaks: &[f64],
    coefs: &[f64],
    n: usize,
    vmax: &[f64],
    amax: &[f64],
    sd_max: f64,
) -> Result<()> {
    if n == 0 || breaks.len() < 2 {
        return Err(invalid(
            "path",
            format!(
                "needs n ≥ 1 joints and ≥ 2 knots, got n = {n} and {} knots",
                breaks.len()
            ),
        ));
    }
    let s = breaks.len() - 1;
    if coefs.len() != s * n * 4 {
        return Err(Error::ShapeMismatch {
            what: "coefs",
            expected: format!("{} values (shape ({s}, {n}, 4))", s * n * 4),
            found: format!("{} values", coefs.len()),
        });
    }
    if breaks.iter().any(|b| !b.is_finite()) || breaks.windows(2).any(|w| w[1] <= w[0]) {
        return Err(invalid(
            "breaks",
            "must be finite and strictly increasing".into(),
        ));
    }
    // One pass without an early exit (vectorised): the path is finite but for errors.
    if !crate::traj::all_finite(coefs) {
        return Err(invalid("coefs", "contain NaN or inf".into()));
    }
    for (name, v) in [("vmax", vmax), ("amax", amax)] {
        if v.len() != n {
            return Err(Error::ShapeMismatch {
                what: name,
                expected: format!("{n} values"),
                found: format!("{} values", v.len()),
            });
        }
        if let Some(j) = v.iter().position(|x| x.is_nan() || *x <= 0.0) {
            return Err(invalid(
                name,
                format!("joint {}: {} must be > 0 (inf for none)", j + 1, v[j]),
            ));
        }
    }
    if sd_max.is_nan() || sd_max <= 0.0 {
        return Err(invalid(
            "sd_max",
            format!("must be > 0 (inf for none), got {}", sd_max),
        ));
    }
    Ok(())
}

/// One two-sided acceleration constraint `|α u + β x| ≤ a` in the pair form:
/// `u ∈ [−c − d x, c − d x]`, or, when `α` is (nearly) zero, the bound `x ≤ a/|β|`.
#[derive(Debug, Clone, Copy)]
enum Accel {
    Band { c: f64, d: f64 },
    Bound(f64),
    Free,
}

#[inline]
fn accel(alpha: f64, beta: f64, a: f64, tiny: f64) -> Accel {
    if !a.is_finite() {
        return Accel::Free;
    }
    if alpha.abs() <= tiny {
        if beta == 0.0 {
            Accel::Free
        } else {
            Accel::Bound(a / beta.abs())
        }
    } else {
        Accel::Band {
            c: a / alpha.abs(),
            d: beta / alpha,
        }
    }
}

/// Real roots of `a + b x + c x²` (none, one or two; a linear equation when `c = 0`),
/// as a pair and how many of it are set.
#[inline]
fn quadratic_roots(a: f64, b: f64, c: f64) -> ([f64; 2], usize) {
    if c == 0.0 {
        return if b != 0.0 {
            ([-a / b, 0.0], 1)
        } else {
            ([0.0; 2], 0)
        };
    }
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return ([0.0; 2], 0);
    }
    // The stable pair: q = −(b + sign(b)√disc)/2, roots q/c and a/q.
    let q = -0.5 * (b + b.signum() * disc.sqrt());
    if q != 0.0 {
        ([q / c, a / q], 2)
    } else {
        ([q / c, 0.0], 1)
    }
}

/// Shifted cubic of one joint at one grid point: `[q, q′, q″/2, q‴/6]`.
type Cubic = [f64; 4];

fn shift(c: &[f64], delta: f64) -> Cubic {
    let (c0, c1, c2, c3) = (c[0], c[1], c[2], c[3]);
    [
        c0 + delta * (c1 + delta * (c2 + delta * c3)),
        c1 + delta * (2.0 * c2 + 3.0 * delta * c3),
        c2 + 3.0 * delta * c3,
        c3,
    ]
}

/// Re-times the path `q(s)` to the shortest duration under the limits, from rest to
/// rest (see the module docs).
///
/// ```
/// use sixr_core::cartesian::{retime, RetimeParams};
/// // One joint, q(s) = s on [0, 1]: a bang-bang move of 1 rad at amax = 1 rad/s²
/// // (no speed limit binds) takes 2 s.
/// let r = retime(RetimeParams {
///     breaks: &[0.0, 1.0],
///     coefs: &[0.0, 1.0, 0.0, 0.0],
///     n: 1,
///     sub: &[1000],
///     vmax: &[10.0],
///     amax: &[1.0],
///     sd_max: f64::INFINITY,
/// })
/// .unwrap();
/// assert!((r.times[1000] - 2.0).abs() < 1e-9);
/// ```
pub fn retime(p: RetimeParams<'_>) -> Result<Retimed> {
    let stages = validate(&p)?;
    let n = p.n;
    let pieces = p.breaks.len() - 1;
    // Grid and the shifted cubics at the start and end of every stage.
    let mut grid = Vec::with_capacity(stages + 1);
    let mut start: Vec<Cubic> = Vec::with_capacity(stages * n);
    let mut end: Vec<Cubic> = Vec::with_capacity(stages * n);
    for piece in 0..pieces {
        let (b0, b1) = (p.breaks[piece], p.breaks[piece + 1]);
        let h = b1 - b0;
        let c = &p.coefs[piece * n * 4..(piece + 1) * n * 4];
        let sub = p.sub[piece];
        for k in 0..sub {
            let d0 = h * k as f64 / sub as f64;
            let d1 = if k + 1 == sub {
                h
            } else {
                h * (k + 1) as f64 / sub as f64
            };
            grid.push(b0 + d0);
            for j in 0..n {
                start.push(shift(&c[4 * j..4 * j + 4], d0));
                end.push(shift(&c[4 * j..4 * j + 4], d1));
            }
        }
    }
    grid.push(p.breaks[pieces]);
    // Scale of q′ below which a joint counts as not moving (its acceleration
    // constraint then bounds x directly).
    let qscale = start
        .iter()
        .map(|c| c[1].abs())
        .fold(0.0f64, f64::max)
        .max(1e-300);
    let tiny = 1e-12 * qscale;
    // Velocity bound on x at every grid point (both one-sided derivatives).
    let sd2 = p.sd_max * p.sd_max;
    let mut x_vel = vec![sd2; stages + 1];
    for i in 0..stages {
        for j in 0..n {
            let v2 = p.vmax[j] * p.vmax[j];
            for (at, c) in [(i, &start[i * n + j]), (i + 1, &end[i * n + j])] {
                let a = c[1];
                if a != 0.0 && v2.is_finite() {
                    x_vel[at] = x_vel[at].min(v2 / (a * a));
                }
            }
        }
    }
    // Backward pass: X_i. The 2n acceleration constraints of every stage, kept for
    // the forward pass as `u ∈ [−c − d x, c − d x]` in two flat arrays (`c = ∞`,
    // `d = 0` for a joint whose constraint is not a band: no bound on `u`).
    let m = 2 * n;
    let mut x_max = vec![0.0; stages + 1];
    let mut band_c = vec![f64::INFINITY; m * stages];
    let mut band_d = vec![0.0; m * stages];
    // Per stage: the direct bounds on x (`Accel::Bound`, ∞ otherwise) and which
    // constraints are bands.
    let mut direct = vec![f64::INFINITY; m];
    let mut is_band = vec![false; m];
    for i in (0..stages).rev() {
        let delta = grid[i + 1] - grid[i];
        let e = 0.5 / delta;
        let next = x_max[i + 1];
        let mut bound = x_vel[i];
        let cs = &mut band_c[m * i..m * (i + 1)];
        let ds = &mut band_d[m * i..m * (i + 1)];
        for j in 0..n {
            let (s, t) = (&start[i * n + j], &end[i * n + j]);
            // At s_{i+1}: q′′ u + q″′ (x + 2Δu) = (q′′ + 2Δ q″′) u + q″′ x.
            let pair = [
                accel(s[1], 2.0 * s[2], p.amax[j], tiny),
                accel(t[1] + 2.0 * delta * 2.0 * t[2], 2.0 * t[2], p.amax[j], tiny),
            ];
            for (k, ba) in [j, n + j].into_iter().zip(pair) {
                (cs[k], ds[k], direct[k], is_band[k]) = match ba {
                    Accel::Band { c, d } => (c, d, f64::INFINITY, true),
                    Accel::Bound(b) => (f64::INFINITY, 0.0, b, false),
                    Accel::Free => (f64::INFINITY, 0.0, f64::INFINITY, false),
                };
            }
        }
        // For the exact skip of a constraint's pairs below: the smallest `c` and the
        // largest `|d|` of the stage's bands.
        let (c_min, d_max) = cs
            .iter()
            .zip(ds.iter())
            .fold((f64::INFINITY, 0.0f64), |(c0, d0), (&c, &d)| {
                (c0.min(c), d0.max(d.abs()))
            });
        let (cs, ds) = (&band_c[m * i..m * (i + 1)], &band_d[m * i..m * (i + 1)]);
        for a in 0..m {
            if !is_band[a] {
                bound = bound.min(direct[a]);
                continue;
            }
            let (c, d) = (cs[a], ds[a]);
            // With the link constraint 0 ≤ x + 2Δu ≤ X_{i+1}:
            // (link lower, this upper): x ≤ c / (d − e) when d > e;
            // (this lower, link upper): x ≤ (X e + c) / (e − d) when e > d.
            if d > e {
                bound = bound.min(c / (d - e));
            } else if e > d {
                bound = bound.min((next * e + c) / (e - d));
            }
            // Every later band: x ≤ (c + c₂)/|d − d₂|, taken where
            // `c + c₂ < bound·|d − d₂|` (a non-band has c₂ = ∞: never). Skipped
            // exactly when no pair can pass: rounding is monotone, so
            // fl(c + c₂) ≥ fl(c + c_min) and fl(|d − d₂|) ≤ fl(|d| + d_max).
            if c + c_min >= bound * (d.abs() + d_max) {
                continue;
            }
            for (&c2, &d2) in cs[a + 1..].iter().zip(&ds[a + 1..]) {
                let gap = (d - d2).abs();
                if gap > 0.0 && c + c2 < bound * gap {
                    bound = (c + c2) / gap;
                }
            }
        }
        if !bound.is_finite() {
            return Err(invalid(
                "vmax",
                format!(
                    "nothing bounds the path speed at s = {}: give finite joint speed \
                     limits (or a tool speed)",
                    grid[i]
                ),
            ));
        }
        x_max[i] = bound.max(0.0);
    }
    // Forward pass from rest (a non-band has c = ∞, d = 0: no bound on u).
    let mut x = vec![0.0; stages + 1];
    for i in 0..stages {
        let delta = grid[i + 1] - grid[i];
        let xi = x[i];
        let mut u = (x_max[i + 1] - xi) / (2.0 * delta);
        for (&c, &d) in band_c[m * i..m * (i + 1)]
            .iter()
            .zip(&band_d[m * i..m * (i + 1)])
        {
            u = u.min(c - d * xi);
        }
        x[i + 1] = (xi + 2.0 * delta * u).clamp(0.0, x_max[i + 1]);
    }
    // A stage at rest at both ends (the last, when the pass stopped before it) is
    // split at its middle (`topp/rest.rs`).
    let mut stages = stages;
    for i in (0..stages).rev() {
        if rest::at_rest(x[i], x_max[i], x[i + 1]) {
            x[i] = 0.0;
            let half = 0.5 * (grid[i + 1] - grid[i]);
            let mid: Vec<Cubic> = start[i * n..(i + 1) * n]
                .iter()
                .map(|c| shift(c, half))
                .collect();
            let xm = rest::split_rest_stage(
                &p,
                grid[i],
                grid[i + 1] - grid[i],
                &[&start[i * n..(i + 1) * n], &mid, &end[i * n..(i + 1) * n]],
            )?;
            let d1: Vec<f64> = mid.iter().map(|c| c[1]).collect();
            grid.insert(i + 1, grid[i] + half);
            x.insert(i + 1, xm);
            x_max.insert(i + 1, xm);
            x_vel.insert(i + 1, rest::vel_bound(&d1, p.vmax, sd2));
            end.splice(i * n..i * n, mid.iter().copied());
            start.splice((i + 1) * n..(i + 1) * n, mid);
            stages += 1;
        }
    }
    // Times and the composed polynomials.
    let mut times = Vec::with_capacity(stages + 1);
    times.push(0.0);
    let mut coefs = vec![0.0; stages * n * STRIDE];
    // Per joint, the largest squared speed and |q̈| over the motion (the ratios to
    // the limits follow at the end: √ and division by a positive limit are
    // monotone, so the maximum of the ratios is the ratio of the maxima).
    let mut v_peaks = vec![0.0f64; n];
    let mut a_peaks = vec![0.0f64; n];
    let mut motion: Vec<PieceMotion> = Vec::with_capacity(stages);
    for i in 0..stages {
        let delta = grid[i + 1] - grid[i];
        let (r0, r1) = (x[i].sqrt(), x[i + 1].sqrt());
        let dt = 2.0 * delta / (r0 + r1);
        if !(dt.is_finite() && dt > 0.0) {
            return Err(invalid(
                "path",
                format!("the path speed is zero on a whole stage at s = {}", grid[i]),
            ));
        }
        let prev = times[i];
        times.push(prev + dt);
        let e2 = 0.5 * (x[i + 1] - x[i]) / (2.0 * delta);
        motion.push([x[i], r0, e2, delta]);
    }
    compose_all(
        start.as_flattened(),
        &motion,
        n,
        &mut coefs,
        &mut v_peaks,
        &mut a_peaks,
    );
    let (speed_ratio, accel_ratio, correction) = peak_ratios(&v_peaks, &a_peaks, p.vmax, p.amax);
    slow_down(correction, &mut [&mut times], &mut coefs, &mut x);
    let trajectory = Pp::new(n, STRIDE, times.clone(), coefs)?;
    Ok(Retimed {
        grid,
        x,
        x_max,
        x_vel,
        times,
        trajectory,
        speed_ratio,
        accel_ratio,
        correction,
    })
}

/// The grid of [`retime_samples`].
#[derive(Debug, Clone, Copy)]
pub enum SampleGrid<'a> {
    /// Grid stages of each of the M − 1 spline pieces (each ≥ 1): every sample is
    /// a grid point ([`retime`]).
    Split(&'a [usize]),
    /// At most this many stages (≥ 1), each a run of consecutive pieces chosen by
    /// [`grid_knots`], with the constraints of every sample ([`retime_grouped`]);
    /// every sample is a grid point when M − 1 is not larger.
    Group(usize),
}

/// Inputs of [`retime_samples`].
#[derive(Debug, Clone, Copy)]
pub struct SampledPath<'a> {
    /// Path parameters of the samples, M ≥ 2 values, strictly increasing.
    pub s: &'a [f64],
    /// Joint samples, M·n values (sample-major).
    pub q: &'a [f64],
    /// Joints n.
    pub n: usize,
    /// The TOPP-RA grid.
    pub grid: SampleGrid<'a>,
    /// Joint speed limits (n values, > 0, `inf` for none).
    pub vmax: &'a [f64],
    /// Joint acceleration limits (n values, > 0, `inf` for none).
    pub amax: &'a [f64],
    /// Largest path speed `ṡ` (> 0, `inf` for none).
    pub sd_max: f64,
}

/// [`retime`] (or [`retime_grouped`]) of the natural cubic spline through joint
/// samples, and that spline.
///
/// The spline is [`via_cubic`] of `q` at `s − s[0]` with continuous acceleration,
/// zero at the ends (its time axis is `s − s[0]`); its pieces go to the kernel as
/// they are, on the breakpoints `s`, without a copy.
pub fn retime_samples(p: SampledPath<'_>) -> Result<(Retimed, Pp)> {
    let s0 = p.s.first().copied().unwrap_or(0.0);
    let t: Vec<f64> = p.s.iter().map(|&v| v - s0).collect();
    let zeros = vec![0.0; p.n];
    let spline = via_cubic(
        p.q,
        p.n,
        &t,
        ViaVelocities::Continuous(EndCondition::Natural),
        &zeros,
        &zeros,
    )?;
    if spline.order() != 4 {
        return Err(invalid(
            "q",
            format!(
                "internal: the path spline has order {}, not 4",
                spline.order()
            ),
        ));
    }
    let r = match p.grid {
        SampleGrid::Split(sub) => retime(RetimeParams {
            breaks: p.s,
            coefs: spline.coefs(),
            n: p.n,
            sub,
            vmax: p.vmax,
            amax: p.amax,
            sd_max: p.sd_max,
        })?,
        SampleGrid::Group(stages) => grouped::retime_auto(
            GroupedParams {
                breaks: p.s,
                coefs: spline.coefs(),
                n: p.n,
                knots: &[],
                vmax: p.vmax,
                amax: p.amax,
                sd_max: p.sd_max,
            },
            stages,
        )?,
    };
    Ok((r, spline))
}

#[cfg(test)]
mod rest_tests;
#[cfg(test)]
mod tests;
