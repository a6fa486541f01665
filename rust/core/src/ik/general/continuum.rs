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
//! (residual ≤ [`level`]: 2× its own, at least 2·RESIDUAL_FLOOR·(L + |p|)); when no
//! move (down to 1/16 of it) is, the point stays where it was — the projection is all
//! or nothing:
//! * at a fold (also σ_min ≈ 0, but isolated roots) moving along the null direction
//!   by s raises the pose error by ~κ s²/2, which the corrections over the determined
//!   directions cannot remove (the acceptance ACCEPT·L as the limit let fold points
//!   drift by √(2·ACCEPT/κ) ~ 1e-5 toward the reference, away from their root);
//! * near an exact continuum (δ off it) the null direction is only nearly free: moving
//!   along it by t raises the error by σ_min·L·t (first order, not correctable) and
//!   turns the joints the continuum leaves fixed by O(δ)·t. On the seed's elbow
//!   (σ_min ≈ 0.05·δ² at most) the pose determines the point to the floor over only
//!   `RESIDUAL_FLOOR·(L + |p|)/(σ_min·L)` rad (1e-6 from θ3 = 0: ~0.1 rad). A reference
//!   within that radius is reached (`q_ref = q` gives q back); one beyond it is not,
//!   and the point stays at its root, as the closed form returns it (a partial move
//!   would leave a point neither exact nor nearest the reference). A projection that
//!   turned a joint the null space at its start moves by less than [`NEARLY_FIXED`]
//!   per radian by more than [`DRIFT`] is dropped too (also below the floor, 1e-8 from
//!   θ3 = 0: θ3 turned by 1.4e-7 over 1.1 rad), as the representative of a continuum
//!   differs from its root in the free joints only.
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

/// The residual a point moved along a continuum may end with: twice the start's `r0`
/// or the floor RESIDUAL_FLOOR·(L + |p|) (what FK shows for an exact root; a point at
/// the floor stays there after the corrections, to within the FK rounding, measured
/// ≤ 1.2e-15·L), at most the acceptance ACCEPT·L. Not more: near an exact continuum
/// (the seed's elbow 1e-6 from θ3 = 0, σ_min(J̃) ≈ 5e-14) the null direction is only
/// nearly free, moving along it by t raises the residual by σ_min·L·t, and a level of
/// 10× the floor let the point drift 0.5 rad from its root to a point 30× less exact
/// whose "determined" joints had moved by ~δ per radian (see [`nearest_on_continuum`]).
fn level(r0: f64, l: f64, target: &Frame) -> f64 {
    (2.0 * r0)
        .max(2.0 * RESIDUAL_FLOOR * (l + target.pos.norm()))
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
/// numerically on a continuum or a move toward the reference does not keep it as
/// exact as it was (a fold, or a reference beyond what the pose leaves free: see the
/// module docs).
pub(crate) fn nearest_on_continuum(
    robot: &Robot,
    target: &Frame,
    q0: &Joints,
    reference: &Joints,
) -> Option<(Joints, f64, Matrix6<f64>)> {
    let l = robot.scale();
    let mut q = *q0;
    // From the corrected start: an entry Newton left above the floor (its full steps
    // are ill-posed along the null direction) would otherwise set a loose level.
    let (r0, mut jac) = correct(robot, target, &mut q)?;
    let keep = level(r0, l, target);
    let start = q;
    let fixed = !free_mask(&svd6(scaled_jacobian(&jac, l))?, NEARLY_FIXED) & 0b11_1111;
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
            // The reference's point is farther along than the pose leaves free.
            return None;
        }
    }
    // The joints the continuum leaves fixed must have stayed so (see the module docs).
    let drifted = (0..6).any(|j| fixed & (1 << j) != 0 && (q[j] - start[j]).abs() > DRIFT);
    if drifted {
        return None;
    }
    r.map(|r| (q, r, jac))
}

/// The reference itself carried onto the solution set, when it is that close: the
/// minimum-norm corrections of [`correct`] from `reference`, kept only when they end
/// as exact as an exact root (residual ≤ [`level`] at zero, the floor level) at a
/// point numerically on a continuum (some joint free). A continuum that passes
/// through or beside the reference then has its nearest point among the entries even
/// where the projection from the solver's own point stops at a local nearest point
/// or at a move it cannot keep (a curved continuum: a UR wrist at θ5 = 0 leaves four
/// parallel axes, whose self-motion joins both elbow branches). `None` otherwise,
/// after at most [`CORRECTIONS`] corrections: the reference far from the pose.
pub(crate) fn reference_point(
    robot: &Robot,
    target: &Frame,
    reference: &Joints,
) -> Option<(Joints, f64, Matrix6<f64>)> {
    let l = robot.scale();
    let mut q = *reference;
    let (r, jac) = correct(robot, target, &mut q)?;
    (r <= level(0.0, l, target) && free_joints(robot, &jac) != 0).then_some((q, r, jac))
}

/// How far (rad) the projection may move a joint that the null space at its start
/// moves by less than [`NEARLY_FIXED`] per radian: near an exact continuum the nearly
/// free direction also turns the joints the continuum fixes (the seed's elbow 1e-8
/// from θ3 = 0: θ3 by ~1e-7 per radian; 1e-6 from θ3 = π: θ1, θ5, θ6 by ~3e-6, at
/// residuals still below the floor, from one exact root to another 0.5 rad along),
/// and a point moved that way is no longer a representative of its root's continuum
/// (which differs from the root in the free joints only): it stays at its root. On an
/// exact continuum those joints stay fixed to the rounding. Above 1e-8: 1e-8 from
/// the Puma's elbow fold (σ_min ≈ 9e-13, numerically free) the move from the closed
/// form's double-root point to `q_ref = q` changes θ3 by exactly that.
const DRIFT: f64 = 3e-8;

/// Null-vector components (of a unit vector) below this are checked by [`DRIFT`]: on
/// an exact continuum a component is either rounding (~1e-15, a fixed joint) or of
/// order 0.1 (a free one); between lie the joints a nearly free direction turns.
const NEARLY_FIXED: f64 = 1e-4;

/// A null-vector component below this (of a unit vector) does not move its joint: the
/// rounding of the SVD leaves ~1e-15 in the components of a determined joint.
const MOVES: f64 = 1e-6;

/// The joints (bit j for joint j + 1) that the numerical null space of `J̃` at a point
/// with Jacobian `jac` moves; 0 when the point is not numerically on a continuum (or
/// the SVD does not converge).
pub(crate) fn free_joints(robot: &Robot, jac: &Matrix6<f64>) -> u8 {
    svd6(scaled_jacobian(jac, robot.scale())).map_or(0, |svd| free_mask(&svd, MOVES))
}

/// Whether two exact points of continua that agree on the joints their null vectors
/// leave fixed are on one continuum, not two roots along a nearly free direction:
/// they also agree, to [`DRIFT`], on every joint that neither one's null space moves
/// by [`NEARLY_FIXED`] per radian or more (on an exact continuum those joints are the
/// fixed ones; near one, two roots 0.3–0.9 rad apart along the nearly free direction
/// differ there by 2e-7…3e-6).
pub(crate) fn one_continuum(robot: &Robot, a: &Joints, b: &Joints) -> bool {
    let l = robot.scale();
    let nearly_free = |q: &Joints| {
        let jac = fk::forward_with_jacobian(robot, q).1;
        svd6(scaled_jacobian(&jac, l)).map(|svd| free_mask(&svd, NEARLY_FIXED))
    };
    let (Some(ma), Some(mb)) = (nearly_free(a), nearly_free(b)) else {
        return false;
    };
    (0..6).all(|j| (ma | mb) & (1 << j) != 0 || wrap(a[j] - b[j]).abs() <= DRIFT)
}

/// The joints (bit j for joint j + 1) that the numerical null space (σ ≤
/// [`FREE_SIGMA`]) of the SVD `svd` of `J̃` moves by at least `rate` (rad per rad).
fn free_mask(svd: &SVD<f64, nalgebra::U6, nalgebra::U6>, rate: f64) -> u8 {
    let Some(vt) = svd.v_t.as_ref() else {
        return 0;
    };
    let mut mask = 0;
    for (i, &s) in svd.singular_values.iter().enumerate() {
        if s <= FREE_SIGMA {
            for j in 0..6 {
                if vt[(i, j)].abs() >= rate {
                    mask |= 1 << j;
                }
            }
        }
    }
    mask
}
