//! Newton on the pose error with a backtracking line search, for the general
//! solver's polish, twin search and perturb-and-track fallback.
//!
//! Near a singular pose a solution sits at the end of a long thin valley of the
//! pose error (along the Jacobian's weakest direction): a candidate from a perturbed
//! arm, or an eigenvalue perturbed by a close root, lands somewhere in that valley.
//! The full Newton step then overshoots (second-order terms dominate), and a plain
//! Newton that stops at the first non-decreasing step stalls there; halving the step
//! until the error decreases slides down the valley to the root.

use crate::fk::forward_with_jacobian;
use crate::frame::Frame;
use crate::ik::polish::{error_residual, normalised_jacobian, pose_error, PerLength};
use crate::robot::{Joints, Robot};
use nalgebra::{Matrix6, Vector6};

/// Largest joint step (radians).
const MAX_STEP: f64 = 0.5;
/// Step halvings tried before giving up.
const HALVINGS: usize = 10;

/// Dimensionless error (position rows ÷ L) and its squared norm.
#[inline]
fn scaled(e: &Vector6<f64>, inv_l: f64) -> (Vector6<f64>, f64) {
    let mut v = *e;
    for r in 0..3 {
        v[r] *= inv_l;
    }
    (v, v.norm_squared())
}

/// Newton step `J̃ Δq = ẽ` (position rows ÷ L), damped least squares where `J̃` is
/// singular, capped at [`MAX_STEP`].
#[inline]
fn step(jac: &Matrix6<f64>, e: &Vector6<f64>, inv_l: f64) -> Option<Vector6<f64>> {
    let j = normalised_jacobian(jac, PerLength::MultiplyBy(inv_l));
    let mut s = match j.lu().solve(e) {
        Some(s) if s.iter().all(|x| x.is_finite()) && s.amax() < 1e6 => s,
        _ => {
            let jjt = j * j.transpose() + Matrix6::identity() * 1e-14;
            j.transpose() * jjt.cholesky()?.solve(e)
        }
    };
    let m = s.amax();
    if !m.is_finite() {
        return None;
    }
    if m > MAX_STEP {
        s *= MAX_STEP / m;
    }
    Some(s)
}

/// Newton iterations with backtracking from `q` (left at the best point found).
/// Stops after `max_iter` Jacobian evaluations, below `tol` (residual in length
/// units, see [`crate::ik::polish::residual`]), or when no step length lowers the
/// error. Returns the residual at `q`.
pub(crate) fn newton_ls(
    robot: &Robot,
    target: &Frame,
    q: &mut Joints,
    max_iter: usize,
    tol: f64,
) -> f64 {
    let start = forward_with_jacobian(robot, q);
    newton_ls_from(robot, target, q, start, max_iter, tol).0
}

/// [`newton_ls`] from a known `(pose, Jacobian)` at `q`; also returns the Jacobian at
/// the returned `q` (so a caller needs no further FK pass).
pub(crate) fn newton_ls_from(
    robot: &Robot,
    target: &Frame,
    q: &mut Joints,
    start: (Frame, Matrix6<f64>),
    max_iter: usize,
    tol: f64,
) -> (f64, Matrix6<f64>) {
    let (res, _, jac) = newton_ls_state(robot, target, q, start, max_iter, tol);
    (res, jac)
}

/// [`newton_ls_from`] that also returns the pose at the returned `q`: the state from
/// which a further call continues the same iteration without an FK pass.
pub(crate) fn newton_ls_state(
    robot: &Robot,
    target: &Frame,
    q: &mut Joints,
    start: (Frame, Matrix6<f64>),
    max_iter: usize,
    tol: f64,
) -> (f64, Frame, Matrix6<f64>) {
    let l = robot.scale();
    let inv_l = 1.0 / l;
    let (mut at, mut jac) = start;
    let e0 = pose_error(target, &at);
    let mut res = error_residual(&e0, l);
    let (mut e, mut cost) = scaled(&e0, inv_l);
    for _ in 0..max_iter {
        if res <= tol || !cost.is_finite() {
            break;
        }
        let Some(dq) = step(&jac, &e, inv_l) else {
            break;
        };
        let mut alpha = 1.0;
        let mut accepted = false;
        for _ in 0..=HALVINGS {
            let next: Joints = std::array::from_fn(|i| q[i] + alpha * dq[i]);
            // Every trial with the Jacobian: its pose is bit-identical to
            // `forward`'s (same operations), the extra cross products cost far less
            // than the FK pass an accepted shortened step would otherwise repeat.
            let (at_n, j2) = forward_with_jacobian(robot, &next);
            let e_raw = pose_error(target, &at_n);
            let (en, cn) = scaled(&e_raw, inv_l);
            if cn < cost {
                *q = next;
                at = at_n;
                jac = j2;
                e = en;
                cost = cn;
                res = error_residual(&e_raw, l);
                accepted = true;
                break;
            }
            alpha *= 0.5;
        }
        if !accepted {
            break;
        }
    }
    (res, at, jac)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fk::forward;
    use crate::ik::polish::residual;
    use crate::models;

    /// A wrist 4e-4 rad from singular (θ5 ≈ 0 of the Puma): starting 0.2 rad away
    /// along the valley (θ4 and θ6 moved oppositely), the line search reaches the
    /// root; the residual is the one of the returned q.
    #[test]
    fn slides_down_a_singular_valley() {
        let robot = Robot::new(models::puma560()).unwrap();
        let q_true = [0.3, -0.6, 0.9, 1.2, 4e-4, 0.4];
        let target = forward(&robot, &q_true);
        let mut q = q_true;
        q[3] += 0.2;
        q[5] -= 0.2;
        let r = newton_ls(&robot, &target, &mut q, 60, 1e-15 * robot.scale());
        assert!(r < 1e-12 * robot.scale(), "residual {r}");
        assert!((residual(&robot, &target, &q) - r).abs() <= 1e-15 * robot.scale());
        let d = q
            .iter()
            .zip(q_true)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(d < 1e-6, "{d}");
    }
}
