//! The roots along a nearly free curve: near an exact continuum of the snapped arm
//! (the calibrated seed robot with its elbow within ~3e-4 rad of stretched, θ3 = 0,
//! where axes 2 and 4 are nearly collinear and only θ2 ∓ θ4 is well determined) the
//! true arm's solutions are isolated points on a curve of near-solutions, several
//! of them per wrist branch, 0.05…3 rad apart along the curve, each with
//! `σ_min(J̃)` ~ 1e-11…1e-8 and a Newton basin narrower than 1e-4 rad (measured on
//! `ik_general_profile elbow` poses: Newton from 1e-4 off the generating joint
//! vector converged elsewhere or nowhere). Neither the pencil's back-substitution
//! (the roots θ3 are right, the candidates 1e-3…1 rad off along the curve) nor the
//! snapped arm's images (its closed form puts the free joint of its continuum at
//! an arbitrary value) nor perturb-and-track reach them reliably.
//!
//! So from one point near the curve ([`walk`]): corrections over the five
//! determined directions of `J̃` (the truncated pseudo-inverse without the smallest
//! singular value) put it on the curve, where the pose error is `g·u` (`u` the left
//! singular vector of `σ_min`, `g` a scalar); steps of [`STEP`] rad along the right
//! singular vector `n` (its sign kept continuous, which fixes the sign of `g`), each
//! corrected, follow the curve around (it closes on the torus of joint angles, the
//! free joints turning by 2π) or until the error leaves it; every sign change of
//! `g` between two steps brackets a root, refined by regula falsi (Illinois) on the
//! corrected points and handed to the acceptance as a candidate. Roots closer along
//! the curve than one step leave no sign change (a double root where the true arm
//! is at its fold, or a close pair: the calibrated Puma 560 1e-6 rad from its
//! folded elbow, two roots 1.9e-3 rad apart, of which only one was found; the
//! calibrated IRB 2400 with the wrist centre nearest axis 1, a double root on the
//! curve along θ1): where `|g|` dips
//! between two steps towards zero ([`dips`]), its extremum is found by golden
//! section ([`fold`]) and, past zero, both roots by regula falsi, else the extremum
//! itself goes to the acceptance (its twin search splits a pair). A walk stops
//! where the curve turns back sharply (its two branches, the two elbow values θ3 of
//! the same free-joint values 1e-4…1e-3 rad apart, meet): the other branch is
//! walked from its own start points (the snapped arm's images give the elbow
//! partner of every point).
//!
//! Valleys: next to a continuum of the snapped arm whose solutions are less weak
//! (the calibrated UR5 within ~5e-6 rad of its wrist continuum θ5 = 0 or π,
//! `σ_min(J̃)` ~ 1e-6 along it) the error grows by about `σ_min` per radian along
//! the curve, beyond [`OFF_CURVE`] within a radian: start points with `σ_min(J̃)`
//! below [`VALLEY_SIGMA`] are walked with a residual gate in proportion to theirs
//! ([`VALLEY_SPAN`]). At a fold the error grows as the square of the distance along
//! the curve, and such a walk stops within a few steps. A valley is walked once
//! per pose: a start on a valley already walked ([`Walked::on_curve`]) is sampled
//! only within [`LOCAL`] steps of itself, and a walk's backward sense stops where it
//! meets its forward sense's points (next to the IRB 2400's shoulder continuum its
//! valleys are loops longer than one sense's span, walked 5–10 times each).

use crate::fk;
use crate::frame::Frame;
use crate::ik::general::found::{within, Candidates, Found};
use crate::ik::general::params::{decomp_iters, POLISH_TOL, SVD_EPS};
use crate::ik::polish::{error_residual, normalised_jacobian, pose_error, PerLength};
use crate::robot::{Joints, Robot};
use nalgebra::Vector6;

mod walked;
pub(crate) use walked::Walked;

/// `σ_min(J̃)` below which a solution of a nearly special arm's fallback route (or
/// a corrected start point) starts a walk: the roots near the seed's stretched elbow
/// (1e-4…3e-4 rad from it) have 1e-11…1e-8; the elbow fold at 3e-3 rad and most
/// near-singular wrists have more (a wrist 1e-7 rad from θ5 = 0 is walked too, along
/// its θ4/θ6 curve, and adds nothing there: `ik_general_profile calib 300` gives the
/// same output as without the walk).
pub const CURVE_SIGMA: f64 = 1e-7;
/// Step along the curve (rad, 2-norm of the joint move).
pub(crate) const STEP: f64 = 0.05;
/// Steps per direction: 8 rad, more than one turn of the free joints (2π·√2 for
/// θ2 and θ4 turning together).
const STEPS: usize = 180;
/// Steps per direction from a start on a curve already walked ([`walk`]).
const LOCAL: usize = 4;
/// Corrections over the determined directions after each step.
const CORRECTIONS: usize = 4;
/// Regula falsi iterations per bracket.
const REFINE: usize = 12;
/// A dip of `|g|` ([`dips`]) whose parabola's vertex stays above this fraction of
/// the sampled minimum is taken as no fold.
const DIP: f64 = 0.5;
/// Golden-section iterations on a dip ([`fold`]): the bracket of two steps shrinks
/// to 0.618²⁴ ≈ 1e-5 of itself, 1e-6 rad.
const GOLDEN: usize = 24;
/// The walk stops where the corrected residual exceeds this (× L): the point has
/// left the curve of near-solutions.
const OFF_CURVE: f64 = 1e-6;

/// `σ_min(J̃)` at a start point (before the corrections) above which it is taken
/// as not near a curve: one evaluation instead of five. Most start points are
/// images of near-singular solutions that are not nearly free (σ_min 1e-6…1e-3);
/// `elbow 60` and `calib 300` find the same solutions with 1e-3 here.
const GATE: f64 = 1e-5;
/// Correction tolerances (rad): the start and the refined roots, the steps along.
const EXACT: f64 = 1e-14;
const ALONG: f64 = 1e-7;
/// Capacity of [`Walked`]: every third point of a few walks.
const WALKED: usize = 256;
/// Capacity of [`Walked`]'s record of every point: a few dozen walks.
const DENSE: usize = 8192;
/// A start point is on a walked curve when it is within this (rad) of the curve's
/// tangent line at one of its points within 2·[`STEP`] (max over joints), or (a
/// valley's start) of the curve ([`Walked::on_curve`]): the elbow partner of a
/// point (the other θ3 of the same free-joint values) is 1e-4…1e-3 rad off the
/// curve.
const ON_WALKED: f64 = 1e-5;

/// The gates of a walk: `σ_min(J̃)` at a start point before ([`GATE`]) and after
/// ([`CURVE_SIGMA`]) its corrections, and the corrected residual (× L) beyond which
/// a point has left the curve ([`OFF_CURVE`]).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Gates {
    start: f64,
    sigma: f64,
    off: f64,
    /// `σ_min(J̃)` after the corrections below which (and at or above `sigma`) a
    /// start walks a valley ([`VALLEY_SIGMA`]).
    valley: f64,
}

/// `σ_min(J̃)` of a corrected start point, at or above [`CURVE_SIGMA`], below which
/// it lies in a valley next to a continuum of the snapped arm and the curve is
/// walked all the same: the calibrated UR5 (DH errors 1e-6) at θ5 = π, whose
/// candidates on q's shoulder branch stall 1.4–2.4 rad along the valley from q's
/// root at σ_min 8e-7…7e-6 (`tests/ik_near_wrist.rs`). The error along such a
/// valley grows by about `σ_min` per radian, so the walk leaves it only where the
/// corrected residual exceeds `VALLEY_SPAN`·σ_min·L (and `OFF_CURVE`·L); at a
/// fold instead it grows as the square of the step and the walk stops within a
/// few steps.
pub const VALLEY_SIGMA: f64 = 1e-5;
/// The span (rad) of a valley walk's residual gate, in units of the start's
/// `σ_min(J̃)`: more than one turn of the free joints (8 rad, [`STEPS`]·[`STEP`])
/// with `σ_min` up to ten times the start's along the valley.
const VALLEY_SPAN: f64 = 100.0;

/// The gates of every walk.
const GATES: Gates = Gates {
    start: GATE,
    sigma: CURVE_SIGMA,
    off: OFF_CURVE,
    valley: VALLEY_SIGMA,
};

/// The second pass of a pose where nothing was found ([`walk_relaxed`]): the
/// calibrated Puma 560 (DH errors 1e-7) at its folded elbow, q a double root in a
/// shallow valley, whose corrected start points have `σ_min(J̃)` 4e-5…9e-5 and
/// residuals 1.3e-6…2e-6·L, above [`GATES`].
const RELAXED: Gates = Gates {
    start: 1e-3,
    sigma: 1e-3,
    off: 1e-4,
    valley: 1e-3,
};

/// A point on the curve: the joints, the signed error `g` along `u`, the tangent
/// `n` (unit), `σ_min` and the residual.
#[derive(Debug, Clone, Copy)]
struct OnCurve {
    q: Joints,
    g: f64,
    n: Vector6<f64>,
    u: Vector6<f64>,
    sigma: f64,
    r: f64,
}

/// Corrects `q` over the five determined directions of `J̃` (until the correction
/// is below `tol` rad: the sign of `g` does not depend on a remaining offset across
/// the curve to first order) and returns the point with the signs of its singular
/// vectors continuous from `prev`, or `None` when an SVD fails, the values are not
/// finite, or (a start point, `prev = None`) `σ_min(J̃)` at `q` is at least
/// `gate` ([`GATE`]): far from every curve.
fn settle(
    robot: &Robot,
    target: &Frame,
    q: Joints,
    prev: Option<&OnCurve>,
    tol: f64,
    gate: f64,
) -> Option<OnCurve> {
    let l = robot.scale();
    let mut q = q;
    let mut last = None;
    for it in 0..=CORRECTIONS {
        let (at, jac) = fk::forward_with_jacobian(robot, &q);
        let e0 = pose_error(target, &at);
        let r = error_residual(&e0, l);
        let mut e = e0;
        for k in 0..3 {
            e[k] /= l;
        }
        let svd = normalised_jacobian(&jac, PerLength::DivideBy(l)).try_svd(
            true,
            true,
            SVD_EPS,
            decomp_iters(6),
        )?;
        let (u, vt) = (svd.u.as_ref()?, svd.v_t.as_ref()?);
        let k = svd.singular_values.imin();
        if it == 0 && prev.is_none() && svd.singular_values[k] >= gate {
            return None;
        }
        let mut n: Vector6<f64> = vt.row(k).transpose();
        let mut uk: Vector6<f64> = u.column(k).into_owned();
        if let Some(p) = prev {
            if n.dot(&p.n) < 0.0 {
                n = -n;
            }
            if uk.dot(&p.u) < 0.0 {
                uk = -uk;
            }
        }
        let g = uk.dot(&e);
        if !(r.is_finite() && g.is_finite()) {
            return None;
        }
        last = Some(OnCurve {
            q,
            g,
            n,
            u: uk,
            sigma: svd.singular_values[k],
            r,
        });
        if it == CORRECTIONS {
            break;
        }
        let mut step = Vector6::zeros();
        for (i, &s) in svd.singular_values.iter().enumerate() {
            if i != k && s > 0.0 {
                step += vt.row(i).transpose() * (u.column(i).dot(&e) / s);
            }
        }
        let m = step.amax();
        if !m.is_finite() || m <= tol || r <= POLISH_TOL * l {
            break;
        }
        if m > STEP {
            step *= STEP / m;
        }
        q = std::array::from_fn(|i| q[i] + step[i]);
    }
    last
}

/// `q` corrected over the five determined directions of `J̃` (no gate): the
/// corrected point's residual (× L) and `σ_min(J̃)` there, or `None` when an SVD
/// fails or the values are not finite.
pub(crate) fn across(robot: &Robot, target: &Frame, q: &Joints) -> Option<(Joints, f64, f64)> {
    settle(robot, target, *q, None, EXACT, f64::INFINITY).map(|p| (p.q, p.r, p.sigma))
}

/// The root between `a` and `b` (signs of `g` opposite): regula falsi (Illinois) on
/// the segment, each trial corrected onto the curve.
fn refine(robot: &Robot, target: &Frame, a: OnCurve, b: OnCurve) -> Joints {
    let (mut a, mut b) = (a, b);
    let (mut ga, mut gb) = (a.g, b.g);
    let mut best = if a.g.abs() <= b.g.abs() { a } else { b };
    let mut side = 0i8;
    for _ in 0..REFINE {
        let t = ga / (ga - gb);
        if !t.is_finite() {
            break;
        }
        let q: Joints = std::array::from_fn(|i| a.q[i] + t * (b.q[i] - a.q[i]));
        let Some(c) = settle(robot, target, q, Some(&a), EXACT, GATE) else {
            break;
        };
        if c.g.abs() < best.g.abs() {
            best = c;
        }
        if c.g == 0.0 {
            break;
        }
        if (c.g < 0.0) == (ga < 0.0) {
            a = c;
            ga = c.g;
            if side == -1 {
                gb *= 0.5;
            }
            side = -1;
        } else {
            b = c;
            gb = c.g;
            if side == 1 {
                ga *= 0.5;
            }
            side = 1;
        }
    }
    best.q
}

/// True when `|g|` has a local minimum at `p` between `b` and `c` (all three of one
/// sign) that the parabola through the three points takes to, or towards, zero:
/// its vertex value has the other sign or is below [`DIP`]·`|g(p)|`. A pair of roots
/// closer along the curve than one [`STEP`] (or a double root: the true arm at its
/// fold) leaves no sign change between two steps.
fn dips(b: &OnCurve, p: &OnCurve, c: &OnCurve) -> bool {
    let same = (b.g < 0.0) == (p.g < 0.0) && (c.g < 0.0) == (p.g < 0.0);
    if !(same && p.g.abs() < b.g.abs() && p.g.abs() <= c.g.abs()) {
        return false;
    }
    // Equal steps: g(x) = p + (c − b)/2·x + (b − 2p + c)/2·x², x ∈ {−1, 0, 1}.
    let curv = b.g - 2.0 * p.g + c.g;
    let slope = 0.5 * (c.g - b.g);
    let vertex = p.g - slope * slope / (2.0 * curv);
    !(vertex.is_finite() && (vertex < 0.0) == (p.g < 0.0) && vertex.abs() > DIP * p.g.abs())
}

/// The extremum of `g` between `b` and `c` (a dip, [`dips`]) by golden-section
/// search on the segment, each trial corrected onto the curve; where it reaches the
/// other sign, the two roots on either side by [`refine`], else the extremum itself
/// as a candidate (a double root, or the centre of a pair for the acceptance's twin
/// search).
fn fold(robot: &Robot, target: &Frame, b: OnCurve, c: OnCurve, out: &mut Candidates) {
    let sign = if b.g < 0.0 { -1.0 } else { 1.0 };
    let at = |t: f64, near: &OnCurve| {
        let q: Joints = std::array::from_fn(|i| b.q[i] + t * (c.q[i] - b.q[i]));
        settle(robot, target, q, Some(near), EXACT, GATE)
    };
    let phi = 0.5 * (5f64.sqrt() - 1.0);
    let (mut lo, mut hi) = (0.0, 1.0);
    let (mut t1, mut t2) = (hi - phi * (hi - lo), lo + phi * (hi - lo));
    let (Some(mut p1), Some(mut p2)) = (at(t1, &b), at(t2, &b)) else {
        return;
    };
    for _ in 0..GOLDEN {
        let best = if sign * p1.g <= sign * p2.g { &p1 } else { &p2 };
        if sign * best.g <= 0.0 {
            break;
        }
        if sign * p1.g <= sign * p2.g {
            hi = t2;
            t2 = t1;
            p2 = p1;
            t1 = hi - phi * (hi - lo);
            let Some(x) = at(t1, &p2) else {
                return;
            };
            p1 = x;
        } else {
            lo = t1;
            t1 = t2;
            p1 = p2;
            t2 = lo + phi * (hi - lo);
            let Some(x) = at(t2, &p1) else {
                return;
            };
            p2 = x;
        }
    }
    let m = if sign * p1.g <= sign * p2.g { p1 } else { p2 };
    if sign * m.g <= 0.0 && m.g != 0.0 {
        out.push(refine(robot, target, b, m));
        out.push(refine(robot, target, m, c));
    } else {
        out.push(m.q);
    }
}

/// The roots along the nearly free curve through (or near) `start`, as candidates
/// in `out`; the corrected points of the walk are appended to `visited` (up to its
/// capacity), and the walk is skipped when the corrected start lies on a curve
/// already there ([`ON_WALKED`]). Returns false when `start` is not near such
/// a curve (`σ_min(J̃) ≥` [`CURVE_SIGMA`] after the corrections) nor in a valley
/// (`σ_min(J̃) ≥` [`VALLEY_SIGMA`]).
pub(crate) fn walk(
    robot: &Robot,
    target: &Frame,
    start: &Joints,
    visited: &mut Walked,
    out: &mut Candidates,
) -> bool {
    walk_gated(robot, target, start, &GATES, visited, out)
}

/// [`walk`] with the given gates.
fn walk_gated(
    robot: &Robot,
    target: &Frame,
    start: &Joints,
    gates: &Gates,
    visited: &mut Walked,
    out: &mut Candidates,
) -> bool {
    let l = robot.scale();
    let Some(p0) = settle(robot, target, *start, None, ALONG, gates.start) else {
        return false;
    };
    if visited.on_tangent(&p0.q) {
        return true;
    }
    let off = if p0.sigma < gates.sigma {
        gates.off
    } else if p0.sigma < gates.valley {
        gates.off.max(VALLEY_SPAN * p0.sigma)
    } else {
        return false;
    };
    if p0.r > off * l {
        return false;
    }
    let valley = p0.sigma >= gates.sigma;
    let walk = Walk {
        robot,
        target,
        gate: gates.start,
        off: off * l,
    };
    if valley && visited.on_curve(robot, target, &p0) {
        // A valley walked from another start (the only start that gets this test:
        // a valley is walked in full from every point of it that is not on a
        // recorded tangent line, 5–10 times per pose next to the IRB 2400's
        // shoulder continuum, 65% of the fold scan's time, while the curves, whose
        // roots lie 1e-11…1e-8 from singular, keep the rule they had). Its sign
        // changes and dips were sampled in that walk's phase, and a pair of roots
        // closer than a step can show in one phase and not in another: the valley
        // is sampled again in this start's phase within [`LOCAL`] steps of it
        // (start points are solutions and their images, next to roots).
        walk.span(&p0, LOCAL, None, out);
        return true;
    }
    walk.span(&p0, STEPS, Some((visited, valley)), out);
    true
}

/// One walk's arm, pose, `σ_min(J̃)` gate of its settled points and residual gate
/// (length units).
struct Walk<'a> {
    robot: &'a Robot,
    target: &'a Frame,
    gate: f64,
    off: f64,
}

impl Walk<'_> {
    /// The steps from `p0` in both senses, at most `steps` each: the sign changes
    /// of `g` refined ([`refine`]) and the dips searched ([`fold`]) into `out`.
    /// With `record = (visited, valley)` its points are recorded there and a sense
    /// stops where the curve closes on `p0`; in a valley the backward sense also
    /// stops where it reaches the forward sense's points (the valley is a closed
    /// loop on the torus longer than one sense's span, and the backward sense
    /// walked it again: the IRB 2400's next to its shoulder continuum, θ1 free
    /// with θ4 and θ6).
    fn span(
        &self,
        p0: &OnCurve,
        steps: usize,
        mut record: Option<(&mut Walked, bool)>,
        out: &mut Candidates,
    ) {
        let (robot, target) = (self.robot, self.target);
        let first = record.as_ref().map_or(0, |(v, _)| v.dense_q.len());
        if let Some((v, _)) = record.as_mut() {
            v.push(p0, None);
        }
        let mut ahead = first + 1..first + 1;
        for sense in [1.0, -1.0] {
            let mut p = *p0;
            p.n *= sense;
            let mut before: Option<OnCurve> = None;
            for k in 0..steps {
                let q: Joints = std::array::from_fn(|i| p.q[i] + STEP * p.n[i]);
                let Some(next) = settle(robot, target, q, Some(&p), ALONG, self.gate) else {
                    break;
                };
                if next.r > self.off {
                    break;
                }
                if (next.g < 0.0) != (p.g < 0.0) {
                    out.push(refine(robot, target, p, next));
                } else if let Some(b) = before.filter(|b| dips(b, &p, &next)) {
                    fold(robot, target, b, next, out);
                }
                if let Some((v, valley)) = record.as_mut() {
                    v.push(&next, Some(k));
                    if k > 2 && within(&next.q, &p0.q, 0.5 * STEP) {
                        return;
                    }
                    if *valley
                        && sense < 0.0
                        && k > 2
                        && v.reaches(&next.q, ahead.start + 3, ahead.end)
                    {
                        return;
                    }
                }
                before = Some(p);
                p = next;
            }
            ahead.end = record.as_ref().map_or(0, |(v, _)| v.dense_q.len());
        }
    }
}

/// The roots along the nearly free curves near the points already in `cands`
/// ([`walk`] from each), appended to `cands` (`visited`: the curves already walked).
pub(crate) fn walk_from_candidates(
    robot: &Robot,
    target: &Frame,
    visited: &mut Walked,
    cands: &mut Candidates,
) {
    let starts = *cands;
    for q in &starts.q[..starts.n] {
        walk(robot, target, q, visited, cands);
    }
}

/// [`walk_from_candidates`] with the [`RELAXED`] gates and a fresh record of the
/// curves walked: the second pass of a pose where nothing was found, so that a pose
/// within reach is not called unreachable.
pub(crate) fn walk_relaxed(robot: &Robot, target: &Frame, cands: &mut Candidates) {
    let starts = *cands;
    let mut visited = Walked::default();
    for q in &starts.q[..starts.n] {
        walk_gated(robot, target, q, &RELAXED, &mut visited, cands);
    }
}

/// The roots along the nearly free curves through the entries `from..` of `found`
/// with `σ_min(J̃) <` [`CURVE_SIGMA`], as candidates in `out` (`visited`: the curves
/// already walked).
pub(crate) fn walk_weak(
    robot: &Robot,
    target: &Frame,
    found: &Found,
    from: usize,
    visited: &mut Walked,
    out: &mut Candidates,
) {
    walk_below(robot, target, found, from, CURVE_SIGMA, visited, out);
}

/// [`walk_weak`] from the entries with `σ_min(J̃) <` [`VALLEY_SIGMA`]: the valleys
/// too.
pub(crate) fn walk_valleys(
    robot: &Robot,
    target: &Frame,
    found: &Found,
    visited: &mut Walked,
    out: &mut Candidates,
) {
    walk_below(robot, target, found, 0, VALLEY_SIGMA, visited, out);
}

/// [`walk`] from the entries `from..` of `found` with `σ_min(J̃) < below`.
fn walk_below(
    robot: &Robot,
    target: &Frame,
    found: &Found,
    from: usize,
    below: f64,
    visited: &mut Walked,
    out: &mut Candidates,
) {
    for k in from..found.n {
        if found.smin[k] < below {
            walk(robot, target, &found.q[k], visited, out);
        }
    }
}

#[cfg(test)]
mod tests;
