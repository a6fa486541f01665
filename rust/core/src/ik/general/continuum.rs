//! Solutions on a continuum: at some singular poses the solution set is a curve (or a
//! surface) instead of isolated points — a wrist whose axes 4 and 6 are collinear
//! fixes only θ4 + θ6, the seed robot's stretched elbow only θ2 ∓ θ4, a UR wrist at
//! θ5 = 0 leaves four parallel axes. The pose does not determine where on it a
//! solution is, so the solver returns one representative per continuum: the point of
//! the continuum nearest the reference (`q_ref`, or the joint zeros without one), as
//! the closed forms give the free joint the reference's value.
//!
//! **Numerically on a continuum**: `π·σ_min(J̃) ≤ ACCEPT` ([`FREE_SIGMA`]). Moving
//! along the null direction by up to π (any joint value) then changes the pose by at
//! most ACCEPT·L to first order: inside the acceptance, so the pose does not fix the
//! point along it (also 1e-12 from an exact continuum, where the roots still exist but
//! are determined only to ~1e-13/σ_min rad).
//!
//! **Nearest point** ([`nearest_on_continuum`]): repeat `Δ = −P_N wrap(q − q_ref)`
//! (`P_N` the projector on the numerical null space of `J̃`, directions with σ ≤
//! [`FREE_SIGMA`]), capped at [`MAX_MOVE`], each move followed by minimum-norm Newton
//! corrections over the determined directions only (a full Newton step would move
//! along the null direction by rounding noise ÷ σ_min), until the move is below
//! [`SETTLED`]. A move is kept only when the corrected point is as exact as the start
//! (residual ≤ [`level`]: 10× its own, at least 10·RESIDUAL_FLOOR·L): at a fold (also
//! σ_min ≈ 0, but isolated roots) moving along the null direction by s raises the pose
//! error by ~κ s²/2, which the corrections over the determined directions cannot
//! remove, so the point stays (the acceptance ACCEPT·L as the limit let fold points
//! drift by √(2·ACCEPT/κ) ~ 1e-5 toward the reference, away from their root).
//!
//! **Continuum or fold** ([`is_continuum`]): a point that did not move (already nearest
//! the reference, or a fold) is on a continuum when a probe move of [`PROBE`] rad along
//! a null direction, corrected, stays at that level; only then are its free joints
//! recorded (and it is grouped with the other points of its continuum).

use crate::fk;
use crate::frame::Frame;
use crate::ik::general::params::{decomp_iters, POLISH_TOL, RESIDUAL_FLOOR, SVD_EPS};
use crate::ik::polish::{error_residual, normalised_jacobian, pose_error, PerLength};
use crate::ik::solutions::ACCEPT;
use crate::ik::wrap::wrap;
use crate::robot::{Joints, Robot};
use nalgebra::{Matrix6, Vector6, SVD};
use std::cmp::Ordering;
use std::f64::consts::PI;

/// Singular values of `J̃` at or below this span the numerical null space: moving
/// along such a direction by π changes the pose by at most ACCEPT·L (first order).
pub(crate) const FREE_SIGMA: f64 = ACCEPT / PI;
/// Largest move toward the reference per step (rad, max over joints): a curved
/// continuum is followed along its tangent, each move corrected back onto it.
const MAX_MOVE: f64 = 0.5;
/// Moves per projection: 16 × [`MAX_MOVE`] = 8 rad covers the largest wrapped distance
/// (π·√6 ≈ 7.7 rad).
const MAX_MOVES: usize = 16;
/// Halvings of a move whose corrected point is not a solution (a strongly curved
/// continuum), before the projection stops there.
const HALVINGS: usize = 4;
/// Minimum-norm Newton corrections after each move (quadratic convergence from the
/// tangent's second-order offset).
const CORRECTIONS: usize = 4;
/// The projection has converged when the move is below this (rad).
const SETTLED: f64 = 1e-12;

/// `J̃` (position rows ÷ L) of the Jacobian `jac`.
fn scaled_jacobian(jac: &Matrix6<f64>, l: f64) -> Matrix6<f64> {
    normalised_jacobian(jac, PerLength::DivideBy(l))
}

/// The SVD of a 6×6 matrix with both factors, bounded (`None`: not converged).
fn svd6(m: Matrix6<f64>) -> Option<SVD<f64, nalgebra::U6, nalgebra::U6>> {
    m.try_svd(true, true, SVD_EPS, decomp_iters(6))
}

/// The minimum-norm least-squares solution of `J̃ Δq = ẽ` over the directions the pose
/// determines (σ > [`FREE_SIGMA`]): the truncated pseudo-inverse.
fn determined_step(
    svd: &SVD<f64, nalgebra::U6, nalgebra::U6>,
    e: &Vector6<f64>,
) -> Option<Vector6<f64>> {
    let (u, vt) = (svd.u.as_ref()?, svd.v_t.as_ref()?);
    let mut step = Vector6::zeros();
    for (i, &s) in svd.singular_values.iter().enumerate() {
        if s > FREE_SIGMA {
            let c = u.column(i).dot(e) / s;
            step += vt.row(i).transpose() * c;
        }
    }
    Some(step)
}

/// The component of `d` in the numerical null space (σ ≤ [`FREE_SIGMA`]); `None`
/// when there is none (the point is not on a continuum).
fn free_part(svd: &SVD<f64, nalgebra::U6, nalgebra::U6>, d: &Vector6<f64>) -> Option<Vector6<f64>> {
    let vt = svd.v_t.as_ref()?;
    let mut p = Vector6::zeros();
    let mut any = false;
    for (i, &s) in svd.singular_values.iter().enumerate() {
        if s <= FREE_SIGMA {
            let v = vt.row(i).transpose();
            p += v * v.dot(d);
            any = true;
        }
    }
    any.then_some(p)
}

/// Probe move (rad) of [`is_continuum`]: at a fold of curvature κ ≳ 1e-3 (the Puma's
/// shoulder pairs: κ ≈ 0.1) it raises the pose error by κ·PROBE²/2 ≳ 5e-8·L, far above
/// [`level`]; on a continuum the corrected point is exact.
const PROBE: f64 = 0.01;

/// The residual a point moved along a continuum may end with: 10× the start's `r0`
/// (the ridge test of `Found::merge_blobs`), at least 10·RESIDUAL_FLOOR·(L + |p|) (a point at
/// the floor stays at the floor after the corrections, to within the FK rounding), at
/// most the acceptance ACCEPT·L.
fn level(r0: f64, l: f64, target: &Frame) -> f64 {
    (10.0 * r0)
        .max(10.0 * RESIDUAL_FLOOR * (l + target.pos.norm()))
        .min(ACCEPT * l)
}

/// Whether the solution `q` (residual `r0`) is on a continuum, not at a fold: a move of
/// [`PROBE`] along some null direction of `J̃` (σ ≤ [`FREE_SIGMA`]), corrected, stays
/// within [`level`].
pub(crate) fn is_continuum(robot: &Robot, target: &Frame, q: &Joints, r0: f64) -> bool {
    let l = robot.scale();
    let jac = fk::forward_with_jacobian(robot, q).1;
    let Some(svd) = svd6(scaled_jacobian(&jac, l)) else {
        return false;
    };
    let Some(vt) = svd.v_t.as_ref() else {
        return false;
    };
    svd.singular_values.iter().enumerate().any(|(i, &s)| {
        s <= FREE_SIGMA && {
            let mut next: Joints = std::array::from_fn(|j| q[j] + PROBE * vt[(i, j)]);
            correct(robot, target, &mut next).is_some_and(|(rn, _)| rn <= level(r0, l, target))
        }
    })
}

/// The dimensionless pose error (position rows ÷ L) and the residual of `q`.
fn error_at(target: &Frame, at: &Frame, l: f64) -> (Vector6<f64>, f64) {
    let e = pose_error(target, at);
    let r = error_residual(&e, l);
    let mut v = e;
    for k in 0..3 {
        v[k] /= l;
    }
    (v, r)
}

/// Minimum-norm Newton corrections of `q` back onto the solution set (at most
/// [`CORRECTIONS`], while the residual falls, until below POLISH_TOL·L); returns the
/// residual and the Jacobian at the final `q`.
fn correct(robot: &Robot, target: &Frame, q: &mut Joints) -> Option<(f64, Matrix6<f64>)> {
    let l = robot.scale();
    let (at, mut jac) = fk::forward_with_jacobian(robot, q);
    let (mut e, mut r) = error_at(target, &at, l);
    for _ in 0..CORRECTIONS {
        if r.partial_cmp(&(POLISH_TOL * l)) != Some(Ordering::Greater) {
            break;
        }
        let mut step = determined_step(&svd6(scaled_jacobian(&jac, l))?, &e)?;
        let m = step.amax();
        if !m.is_finite() {
            break;
        }
        if m > MAX_MOVE {
            step *= MAX_MOVE / m;
        }
        let next: Joints = std::array::from_fn(|i| q[i] + step[i]);
        let (at2, j2) = fk::forward_with_jacobian(robot, &next);
        let (e2, r2) = error_at(target, &at2, l);
        if r2.partial_cmp(&r) != Some(Ordering::Less) {
            break;
        }
        (*q, jac, e, r) = (next, j2, e2, r2);
    }
    r.is_finite().then_some((r, jac))
}

/// The point of the continuum through the solution `q0` nearest `reference` (joint
/// differences modulo 2π), with its residual and Jacobian; `None` when `q0` is not
/// numerically on a continuum or no move toward the reference keeps it a solution
/// (see the module docs).
pub(crate) fn nearest_on_continuum(
    robot: &Robot,
    target: &Frame,
    q0: &Joints,
    reference: &Joints,
) -> Option<(Joints, f64, Matrix6<f64>)> {
    let l = robot.scale();
    let mut q = *q0;
    let (at, mut jac) = fk::forward_with_jacobian(robot, &q);
    let keep = level(error_at(target, &at, l).1, l, target);
    let mut r = None;
    for _ in 0..MAX_MOVES {
        let svd = svd6(scaled_jacobian(&jac, l))?;
        let d = Vector6::from_fn(|i, _| wrap(q[i] - reference[i]));
        let Some(mut delta) = free_part(&svd, &d).map(|p| -p) else {
            break;
        };
        let m = delta.amax();
        if m.partial_cmp(&SETTLED) != Some(Ordering::Greater) {
            break;
        }
        if m > MAX_MOVE {
            delta *= MAX_MOVE / m;
        }
        let mut kept = false;
        for _ in 0..=HALVINGS {
            let mut next: Joints = std::array::from_fn(|i| q[i] + delta[i]);
            if let Some((rn, jn)) = correct(robot, target, &mut next) {
                if rn <= keep {
                    (q, jac, r) = (next, jn, Some(rn));
                    kept = true;
                    break;
                }
            }
            delta *= 0.5;
        }
        if !kept {
            break;
        }
    }
    r.map(|r| (q, r, jac))
}

/// A null-vector component below this (of a unit vector) does not move its joint: the
/// rounding of the SVD leaves ~1e-15 in the components of a determined joint.
const MOVES: f64 = 1e-6;

/// The joints (bit j for joint j + 1) that the numerical null space of `J̃` at a point
/// with Jacobian `jac` moves; 0 when the point is not numerically on a continuum (or
/// the SVD does not converge).
pub(crate) fn free_joints(robot: &Robot, jac: &Matrix6<f64>) -> u8 {
    let Some(svd) = svd6(scaled_jacobian(jac, robot.scale())) else {
        return 0;
    };
    let Some(vt) = svd.v_t.as_ref() else {
        return 0;
    };
    let mut mask = 0;
    for (i, &s) in svd.singular_values.iter().enumerate() {
        if s <= FREE_SIGMA {
            for j in 0..6 {
                if vt[(i, j)].abs() >= MOVES {
                    mask |= 1 << j;
                }
            }
        }
    }
    mask
}
