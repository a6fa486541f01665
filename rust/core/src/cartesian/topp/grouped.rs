//! TOPP-RA on a grid coarser than the spline's knots, with the constraints of every
//! knot.
//!
//! A stage `i` runs from knot `a = knots[i]` to knot `b = knots[i + 1]` (length `Δ`)
//! and may hold several spline pieces. Its path acceleration `u` is constant, so at
//! a knot `k` of the stage, `σ_k = s_k − s_a` from its start, the squared path speed
//! is `x + 2σ_k u` (`x` that of the stage's start) and the box limits there become
//! half-planes in the stage's own variables `(x, u)`:
//!
//! * velocity: `q′_k² (x + 2σ_k u) ≤ v²`, i.e. `u ≤ V_k/(2σ_k) − x/(2σ_k)` with
//!   `V_k = min_j v_j²/q′_kj²` (at `σ = 0` the bound `x ≤ V_a`);
//! * acceleration: `q̈ = q′_k u + q″_k (x + 2σ_k u) = (q′_k + 2σ_k q″_k) u + q″_k x`,
//!   so `|α u + β x| ≤ a` with `α = q′_k + 2σ_k q″_k`, `β = q″_k`: the same band as
//!   the one-piece kernel's, which is this with the stage's two ends only
//!   (`σ = 0` and `σ = Δ`);
//!
//! plus the link `0 ≤ x + 2Δu ≤ X_{i+1}`. (The spline is C², so `q′` and `q″` at
//! an inner knot are the same from both pieces; `x ≥ 0` at the inner knots follows
//! from the ends, `x` being linear in `s` on the stage.) The controllable set
//! `[0, X_i]` is the largest `x` for which the upper lines `u ≤ c − d x` lie above
//! the lower ones `u ≥ −c − d x`: `g(x) = min(upper) − max(lower)` is concave and
//! piecewise linear with `g(0) ≥ 0` (every `c ≥ 0`: `x = u = 0` is admissible), and
//! Newton's method from the right on it — the root of the two lines active at the
//! current point, a line above `g` — decreases monotonically to `X_i` in a few
//! steps (at most one per line of `g`), O(lines) each, where the all-pairs closed
//! form of the one-piece kernel would cost O(lines²). The forward pass takes the
//! largest `u` the upper lines allow at each stage.
//!
//! The trajectory keeps one polynomial per spline piece: on a piece the motion is
//! still `s(τ) = s_p + ṡ_p τ + u τ²/2`, composed with the piece's cubic exactly as
//! in the one-piece kernel (`topp/compose.rs`, with its exact peaks), so the
//! uniform correction after it covers everything between the knots. A stage at rest
//! at both ends (`topp/rest.rs`) is split at the inner knot nearest its middle, or,
//! if it is one piece, at the piece's middle, which then is a knot of the trajectory
//! too.

use super::rest::{self, rest_speed, Point};
use super::{
    accel, compose_all, invalid, peak_ratios, shift, slow_down, validate_path, Accel, PieceMotion,
    Retimed, STRIDE,
};
use crate::error::{Error, Result};
use crate::traj::Pp;

/// Inputs of [`retime_grouped`].
#[derive(Debug, Clone, Copy)]
pub struct GroupedParams<'a> {
    /// Knots of the path spline in `s`, S + 1 values, strictly increasing.
    pub breaks: &'a [f64],
    /// Spline coefficients, S·n·4: piece `p`, joint `j`, ascending powers of
    /// `s − breaks[p]`. The spline must be C² (q′ and q″ continuous at the knots),
    /// as the natural spline of [`super::retime_samples`] is.
    pub coefs: &'a [f64],
    /// Joints n.
    pub n: usize,
    /// The knots that are grid points: N + 1 indices into `breaks`, strictly
    /// increasing, from 0 to S.
    pub knots: &'a [usize],
    /// Joint speed limits (n values, > 0, `inf` for none).
    pub vmax: &'a [f64],
    /// Joint acceleration limits (n values, > 0, `inf` for none).
    pub amax: &'a [f64],
    /// Largest path speed `ṡ` (> 0, `inf` for none).
    pub sd_max: f64,
}

/// `q′` and `q″` of every joint at every knot (S + 1 rows of n): at knot `k < S`
/// from piece `k`'s own coefficients, at the last knot from the last piece's end.
fn knot_derivatives(breaks: &[f64], coefs: &[f64], n: usize) -> (Vec<f64>, Vec<f64>) {
    let pieces = breaks.len() - 1;
    let mut d1 = Vec::with_capacity((pieces + 1) * n);
    let mut d2 = Vec::with_capacity((pieces + 1) * n);
    for c in coefs.chunks_exact(4) {
        d1.push(c[1]);
        d2.push(2.0 * c[2]);
    }
    let h = breaks[pieces] - breaks[pieces - 1];
    for c in coefs[(pieces - 1) * n * 4..].chunks_exact(4) {
        d1.push(c[1] + h * (2.0 * c[2] + 3.0 * h * c[3]));
        d2.push(2.0 * (c[2] + 3.0 * h * c[3]));
    }
    (d1, d2)
}

/// A stage's lower constraint lines `u ≥ −c − d x` in `(x, u)` and its direct
/// bound on `x` (the upper lines `u ≤ c − d x` of every stage are kept in one
/// array for the forward pass).
#[derive(Debug, Default)]
struct Lines {
    lower: Vec<(f64, f64)>,
    direct: f64,
}

/// What the constraints of one stage need.
struct Stage<'a> {
    breaks: &'a [f64],
    d1: &'a [f64],
    d2: &'a [f64],
    v_knot: &'a [f64],
    amax: &'a [f64],
    n: usize,
    tiny: f64,
}

impl Stage<'_> {
    /// Appends the lines of the stage from knot `a` to knot `b`, with
    /// `next = X_{i+1}`, to `upper` and (cleared first) `out.lower`; sets
    /// `out.direct`.
    fn lines(&self, a: usize, b: usize, next: f64, upper: &mut Vec<(f64, f64)>, out: &mut Lines) {
        let n = self.n;
        out.lower.clear();
        out.direct = self.v_knot[a];
        let delta = self.breaks[b] - self.breaks[a];
        let e = 0.5 / delta;
        upper.push((next * e, e));
        out.lower.push((0.0, e));
        for k in a..=b {
            let sigma = if k == b {
                delta
            } else {
                self.breaks[k] - self.breaks[a]
            };
            if k > a && k < b && self.v_knot[k].is_finite() {
                let f = 0.5 / sigma;
                upper.push((self.v_knot[k] * f, f));
            }
            let (d1, d2) = (&self.d1[k * n..(k + 1) * n], &self.d2[k * n..(k + 1) * n]);
            for ((&q1, &q2), &amax) in d1.iter().zip(d2).zip(self.amax) {
                match accel(q1 + 2.0 * sigma * q2, q2, amax, self.tiny) {
                    Accel::Band { c, d } => {
                        upper.push((c, d));
                        out.lower.push((c, d));
                    }
                    Accel::Bound(x) => out.direct = out.direct.min(x),
                    Accel::Free => {}
                }
            }
        }
    }
}

/// The active upper line at `x` (value, index into `upper`) and the active lower
/// line of `lower`.
#[inline]
fn active(upper: &[(f64, f64)], lower: &[(f64, f64)], x: f64) -> ((f64, usize), (f64, usize)) {
    let mut up = (f64::INFINITY, 0);
    for (i, &(c, d)) in upper.iter().enumerate() {
        let v = c - d * x;
        if v < up.0 {
            up = (v, i);
        }
    }
    let mut lo = (f64::NEG_INFINITY, 0);
    for (i, &(c, d)) in lower.iter().enumerate() {
        let v = -c - d * x;
        if v > lo.0 {
            lo = (v, i);
        }
    }
    (up, lo)
}

/// `X = max {x ≥ 0 : min(upper) ≥ max(lower), x ≤ direct}` by Newton's method from
/// the right (see the module docs); `inf` when nothing bounds `x`.
fn controllable(upper: &[(f64, f64)], lower: &[(f64, f64)], direct: f64) -> f64 {
    // A start at or above X: the direct bound, or else the root of the steepest
    // upper and the flattest lower line (a line pair lies above g everywhere).
    let mut x = direct;
    if !x.is_finite() {
        let up = upper.iter().fold(
            (0.0, f64::NEG_INFINITY),
            |a, &b| {
                if b.1 > a.1 {
                    b
                } else {
                    a
                }
            },
        );
        let lo = lower
            .iter()
            .fold((0.0, f64::INFINITY), |a, &b| if b.1 < a.1 { b } else { a });
        if up.1 <= lo.1 {
            return f64::INFINITY;
        }
        x = (up.0 + lo.0) / (up.1 - lo.1);
    }
    // Each step moves to the root of a different supporting line pair, so it ends
    // within one step per line; the cap only guards against rounding.
    let cap = upper.len() + lower.len() + 4;
    for _ in 0..cap {
        let ((u, iu), (v, il)) = active(upper, lower, x);
        if u >= v {
            return x.max(0.0);
        }
        let ((cu, du), (cl, dl)) = (upper[iu], lower[il]);
        let den = du - dl;
        let next = (cu + cl) / den;
        if den <= 0.0 || next.is_nan() || next >= x {
            // No progress (in exact arithmetic den > 0 and next < x, since the pair
            // is ≥ 0 at x = 0 and < 0 at x): x is the root up to rounding.
            return x.max(0.0);
        }
        x = next.max(0.0);
        if x == 0.0 {
            return 0.0;
        }
    }
    x.max(0.0)
}

/// Checks the grid knots against the spline's S + 1 knots.
fn validate_knots(knots: &[usize], pieces: usize) -> Result<()> {
    if knots.len() < 2 {
        return Err(Error::ShapeMismatch {
            what: "knots",
            expected: "at least 2 grid knots".into(),
            found: format!("{} values", knots.len()),
        });
    }
    if knots[0] != 0 || knots[knots.len() - 1] != pieces || knots.windows(2).any(|w| w[1] <= w[0]) {
        return Err(invalid(
            "knots",
            format!("must increase strictly from 0 to {pieces} (the last knot)"),
        ));
    }
    Ok(())
}

/// [`super::retime`] on the grid `knots` (a subset of the spline's knots), with the
/// velocity and acceleration constraints of every knot of each stage expressed in
/// the stage's variables (see the module docs). `Retimed::grid`, `x`, `x_max`,
/// `x_vel` and `times` are those of the N + 1 grid points; the trajectory has one
/// piece per spline piece (S; S + 1 when a one-piece stage at rest at both ends is
/// split, see the module docs), on the knots' times.
///
/// ```
/// use sixr_core::cartesian::{retime_grouped, GroupedParams};
/// // One joint, q(s) = s on four pieces of [0, 1] grouped into two stages: the
/// // bang-bang move of 1 rad at amax = 1 rad/s² switches at the grid point s = 0.5
/// // and takes 2 s, as on the fine grid; the trajectory keeps the four pieces.
/// let r = retime_grouped(GroupedParams {
///     breaks: &[0.0, 0.25, 0.5, 0.75, 1.0],
///     coefs: &[0.0, 1.0, 0.0, 0.0, 0.25, 1.0, 0.0, 0.0, 0.5, 1.0, 0.0, 0.0, 0.75, 1.0, 0.0, 0.0],
///     n: 1,
///     knots: &[0, 2, 4],
///     vmax: &[10.0],
///     amax: &[1.0],
///     sd_max: f64::INFINITY,
/// })
/// .unwrap();
/// assert!((r.times[2] - 2.0).abs() < 1e-9);
/// assert_eq!(r.trajectory.segments(), 4);
/// ```
pub fn retime_grouped(p: GroupedParams<'_>) -> Result<Retimed> {
    validate_path(p.breaks, p.coefs, p.n, p.vmax, p.amax, p.sd_max)?;
    validate_knots(p.knots, p.breaks.len() - 1)?;
    let (d1, d2) = knot_derivatives(p.breaks, p.coefs, p.n);
    kernel(p, &d1, &d2)
}

/// [`retime_grouped`] on the grid [`grid_knots`] chooses with at most `stages`
/// stages (≥ 1), for [`super::retime_samples`]: the knot derivatives once for both.
pub(super) fn retime_auto(p: GroupedParams<'_>, stages: usize) -> Result<Retimed> {
    if stages == 0 {
        return Err(invalid("stages", "must be ≥ 1".into()));
    }
    validate_path(p.breaks, p.coefs, p.n, p.vmax, p.amax, p.sd_max)?;
    let (d1, d2) = knot_derivatives(p.breaks, p.coefs, p.n);
    let knots = grid_knots(p.breaks, &d1, p.n, stages);
    kernel(GroupedParams { knots: &knots, ..p }, &d1, &d2)
}

/// The grouped kernel on checked inputs, with `q′`, `q″` at every knot.
fn kernel(p: GroupedParams<'_>, d1: &[f64], d2: &[f64]) -> Result<Retimed> {
    let n = p.n;
    let pieces = p.breaks.len() - 1;
    let stages = p.knots.len() - 1;
    let qscale = d1.iter().fold(0.0f64, |a, &v| a.max(v.abs())).max(1e-300);
    // Velocity bound on x at every knot.
    let sd2 = p.sd_max * p.sd_max;
    let v_knot: Vec<f64> = d1
        .chunks_exact(n)
        .map(|d| rest::vel_bound(d, p.vmax, sd2))
        .collect();
    let st = Stage {
        breaks: p.breaks,
        d1,
        d2,
        v_knot: &v_knot,
        amax: p.amax,
        n,
        tiny: 1e-12 * qscale,
    };
    let mut grid: Vec<f64> = p.knots.iter().map(|&k| p.breaks[k]).collect();
    let mut x_vel: Vec<f64> = p.knots.iter().map(|&k| v_knot[k]).collect();
    // Backward pass: X_i. The upper lines of every stage are kept (stage i's from
    // upper_at[i]) for the forward pass.
    let mut lines = Lines::default();
    let mut upper: Vec<(f64, f64)> = Vec::with_capacity((pieces + stages) * (n + 1));
    let mut upper_at = vec![0usize; stages + 1];
    let mut x_max = vec![0.0; stages + 1];
    for i in (0..stages).rev() {
        let from = upper.len();
        st.lines(
            p.knots[i],
            p.knots[i + 1],
            x_max[i + 1],
            &mut upper,
            &mut lines,
        );
        let bound = controllable(&upper[from..], &lines.lower, lines.direct);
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
        x_max[i] = bound;
        upper_at[i] = from;
    }
    // Forward pass from rest: the largest u the upper lines allow (stage i's lines
    // end where stage i − 1's, appended after them, begin).
    let mut x = vec![0.0; stages + 1];
    for i in 0..stages {
        let end = if i == 0 { upper.len() } else { upper_at[i - 1] };
        let delta = grid[i + 1] - grid[i];
        let xi = x[i];
        let u = upper[upper_at[i]..end]
            .iter()
            .fold(f64::INFINITY, |u, &(c, d)| u.min(c - d * xi));
        x[i + 1] = (xi + 2.0 * delta * u).clamp(0.0, x_max[i + 1]);
    }
    // Stages at rest at both ends (`topp/rest.rs`) are split in two.
    let mut rest_at = Vec::new();
    for i in (0..stages).rev() {
        if rest::at_rest(x[i], x_max[i], x[i + 1]) {
            x[i] = 0.0;
            rest_at.push(i);
        }
    }
    rest_at.reverse();
    let split = if rest_at.is_empty() {
        None
    } else {
        let mut prof = Profile {
            grid: &mut grid,
            x: &mut x,
            x_max: &mut x_max,
            x_vel: &mut x_vel,
        };
        Some(split_rest(&p, d1, d2, &rest_at, &mut prof)?)
    };
    let (breaks, cubics, knots) = match &split {
        Some(e) => (&e.breaks[..], &e.coefs[..], &e.knots[..]),
        None => (p.breaks, p.coefs, p.knots),
    };
    let pieces = breaks.len() - 1;
    let stages = knots.len() - 1;
    // Times of every knot and one composed polynomial per spline piece.
    let mut knot_times = Vec::with_capacity(pieces + 1);
    knot_times.push(0.0);
    let mut coefs = vec![0.0; pieces * n * STRIDE];
    let mut v_peaks = vec![0.0f64; n];
    let mut a_peaks = vec![0.0f64; n];
    let mut motion: Vec<PieceMotion> = Vec::with_capacity(pieces);
    for i in 0..stages {
        let (a, b) = (knots[i], knots[i + 1]);
        let delta = grid[i + 1] - grid[i];
        // s̈/2 from the clamped ends, as in the one-piece kernel.
        let e2 = 0.5 * (x[i + 1] - x[i]) / (2.0 * delta);
        let x_at = |k: usize| {
            if k == a {
                x[i]
            } else if k == b {
                x[i + 1]
            } else {
                (x[i] + 4.0 * e2 * (breaks[k] - breaks[a])).max(0.0)
            }
        };
        let mut x0 = x[i];
        for piece in a..b {
            let x1 = x_at(piece + 1);
            let h = breaks[piece + 1] - breaks[piece];
            let r0 = x0.sqrt();
            let dt = 2.0 * h / (r0 + x1.sqrt());
            if !(dt.is_finite() && dt > 0.0) {
                return Err(invalid(
                    "path",
                    format!(
                        "the path speed is zero on a whole stage at s = {}",
                        breaks[piece]
                    ),
                ));
            }
            let prev = knot_times[piece];
            knot_times.push(prev + dt);
            motion.push([x0, r0, e2, h]);
            x0 = x1;
        }
    }
    compose_all(cubics, &motion, n, &mut coefs, &mut v_peaks, &mut a_peaks);
    let (speed_ratio, accel_ratio, correction) = peak_ratios(&v_peaks, &a_peaks, p.vmax, p.amax);
    slow_down(correction, &mut [&mut knot_times], &mut coefs, &mut x);
    let times: Vec<f64> = knots.iter().map(|&k| knot_times[k]).collect();
    let trajectory = Pp::new(n, STRIDE, knot_times, coefs)?;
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

/// The grid-point values [`split_rest`] extends.
struct Profile<'a> {
    grid: &'a mut Vec<f64>,
    x: &'a mut Vec<f64>,
    x_max: &'a mut Vec<f64>,
    x_vel: &'a mut Vec<f64>,
}

/// The spline and grid knots after [`split_rest`].
struct Split {
    breaks: Vec<f64>,
    coefs: Vec<f64>,
    knots: Vec<usize>,
}

/// Splits the stages `rest_at` (ascending), at rest at both ends, in two
/// (`topp/rest.rs`): at the inner knot nearest the stage's middle, or, for a stage
/// of one piece, at the piece's middle, which becomes a knot of the spline (the
/// piece's cubic shifted there: the same polynomial). Inserts the split points
/// into `prof`; returns the spline and the grid knots with them.
fn split_rest(
    p: &GroupedParams<'_>,
    d1: &[f64],
    d2: &[f64],
    rest_at: &[usize],
    prof: &mut Profile<'_>,
) -> Result<Split> {
    let n = p.n;
    let sd2 = p.sd_max * p.sd_max;
    // Grid knots as (knot, false), or (piece, true) for the middle of a piece.
    let mut marks: Vec<(usize, bool)> = p.knots.iter().map(|&k| (k, false)).collect();
    for &i in rest_at.iter().rev() {
        let (a, b) = (p.knots[i], p.knots[i + 1]);
        let (s0, delta) = (p.breaks[a], p.breaks[b] - p.breaks[a]);
        let mut points: Vec<Point<'_>> = (a..=b)
            .map(|k| Point {
                sigma: if k == b { delta } else { p.breaks[k] - s0 },
                d1: &d1[k * n..(k + 1) * n],
                d2: &d2[k * n..(k + 1) * n],
            })
            .collect();
        let half = 0.5 * delta;
        let (xm, at, vel, mark) = if b - a >= 2 {
            let centre = s0 + half;
            let dist = |k: usize| (p.breaks[k] - centre).abs();
            let k = (a + 1..b).fold(a + 1, |m, k| if dist(k) < dist(m) { k } else { m });
            let sigma = p.breaks[k] - s0;
            let xm = rest::rest_peak(delta, sigma, &points, p.vmax, p.amax, sd2);
            let vel = rest::vel_bound(&d1[k * n..(k + 1) * n], p.vmax, sd2);
            (xm, p.breaks[k], vel, (k, false))
        } else {
            let mid: Vec<_> = p.coefs[a * n * 4..(a + 1) * n * 4]
                .chunks_exact(4)
                .map(|c| shift(c, half))
                .collect();
            let md1: Vec<f64> = mid.iter().map(|c| c[1]).collect();
            let md2: Vec<f64> = mid.iter().map(|c| 2.0 * c[2]).collect();
            points.push(Point {
                sigma: half,
                d1: &md1,
                d2: &md2,
            });
            let xm = rest::rest_peak(delta, half, &points, p.vmax, p.amax, sd2);
            let vel = rest::vel_bound(&md1, p.vmax, sd2);
            (xm, s0 + half, vel, (a, true))
        };
        let xm = rest_speed(xm, s0)?;
        prof.grid.insert(i + 1, at);
        prof.x.insert(i + 1, xm);
        prof.x_max.insert(i + 1, xm);
        prof.x_vel.insert(i + 1, vel);
        marks.insert(i + 1, mark);
    }
    // The spline with the split pieces, and the knots renumbered on it.
    let pieces = p.breaks.len() - 1;
    let halves: Vec<usize> = marks.iter().filter(|m| m.1).map(|m| m.0).collect();
    let mut breaks = Vec::with_capacity(pieces + 1 + halves.len());
    let mut coefs = Vec::with_capacity((pieces + halves.len()) * n * 4);
    let mut next = halves.iter().peekable();
    for piece in 0..pieces {
        let c = &p.coefs[piece * n * 4..(piece + 1) * n * 4];
        breaks.push(p.breaks[piece]);
        coefs.extend_from_slice(c);
        if next.next_if(|&&h| h == piece).is_some() {
            let half = 0.5 * (p.breaks[piece + 1] - p.breaks[piece]);
            breaks.push(p.breaks[piece] + half);
            for cj in c.chunks_exact(4) {
                coefs.extend_from_slice(&shift(cj, half));
            }
        }
    }
    breaks.push(p.breaks[pieces]);
    let before = |k: usize| halves.iter().filter(|&&h| h < k).count();
    let knots = marks
        .iter()
        .map(|&(k, half)| {
            if half {
                k + 1 + before(k)
            } else {
                k + before(k)
            }
        })
        .collect();
    Ok(Split {
        breaks,
        coefs,
        knots,
    })
}

/// The grid of [`super::retime_samples`] with at most `stages` stages: knots at
/// equal steps of a weight per piece that is half its length in `s` and half the
/// change of the joint-space tangent `q′` over it (max over joints), each as a
/// fraction of the path's total, so that stages are shorter where `q′` turns or
/// grows fast (near-singular stretches) and the speed profile bends. Every piece
/// belongs to one stage; all knots are grid points when `stages ≥ S`.
pub fn grid_knots(breaks: &[f64], d1: &[f64], n: usize, stages: usize) -> Vec<usize> {
    let pieces = breaks.len().saturating_sub(1);
    if stages >= pieces || n == 0 {
        return (0..=pieces).collect();
    }
    let turn: Vec<f64> = (0..pieces)
        .map(|p| {
            (0..n).fold(0.0f64, |m, j| {
                m.max((d1[(p + 1) * n + j] - d1[p * n + j]).abs())
            })
        })
        .collect();
    let total_s = breaks[pieces] - breaks[0];
    let total_t: f64 = turn.iter().sum();
    let weight = |p: usize| {
        let w = 0.5 * (breaks[p + 1] - breaks[p]) / total_s;
        if total_t > 0.0 && total_t.is_finite() {
            w + 0.5 * turn[p] / total_t
        } else {
            2.0 * w
        }
    };
    let step = 1.0 / stages.max(1) as f64;
    let mut knots = Vec::with_capacity(stages + 1);
    knots.push(0);
    let (mut cum, mut target) = (0.0, step);
    for p in 0..pieces - 1 {
        cum += weight(p);
        if cum >= target {
            knots.push(p + 1);
            while target <= cum {
                target += step;
            }
        }
    }
    knots.push(pieces);
    knots
}
