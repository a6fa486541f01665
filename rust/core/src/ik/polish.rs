//! Pose error, residual and Newton polishing of IK solutions.
//!
//! The pose error of a joint vector `q` for a target `T* = (R*, p*)` is the 6-vector
//! `e = [p* − p(q); log(R* R(q)ᵀ)]` (world frame; the rotation part is the rotation
//! vector that takes the current orientation to the target). The **residual** is one
//! number in the robot's length unit:
//!
//! `residual = max(|p* − p|, L · |log(R* Rᵀ)|)`, with `L = robot.scale()`,
//!
//! so `residual / L` is the dimensionless error the tests bound (1e-10 and below).

use crate::fk::forward_with_jacobian;
use crate::frame::Frame;
use crate::robot::{Joints, Robot};
use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

/// Rotation vector (axis × angle, angle in [0, π]) of a rotation matrix.
pub fn log_so3(r: &Matrix3<f64>) -> Vector3<f64> {
    let w = Vector3::new(
        r[(2, 1)] - r[(1, 2)],
        r[(0, 2)] - r[(2, 0)],
        r[(1, 0)] - r[(0, 1)],
    );
    let tr = r[(0, 0)] + r[(1, 1)] + r[(2, 2)];
    // Small rotations (every accepted IK solution): |w| = 2 sin θ and the diagonal is
    // near 1, so θ/(2 sin θ) = 1/2 + θ²/12 + O(θ⁴) with θ ≈ |w|/2: no atan2 needed.
    let n2 = w.norm_squared();
    if n2 < 1e-12 && tr > 2.9 {
        return w * (0.5 + n2 / 48.0);
    }
    let cos = ((tr - 1.0) * 0.5).clamp(-1.0, 1.0);
    let sin_2 = w.norm(); // = 2 sin θ
    let angle = sin_2.atan2(tr - 1.0); // atan2(2 sin θ, 2 cos θ): accurate at all θ
    if angle < 1e-6 {
        // θ/(2 sin θ) ≈ 1/2 + θ²/12.
        return w * (0.5 + angle * angle / 12.0);
    }
    if cos > -0.99 {
        return w * (angle / sin_2);
    }
    // Near π the antisymmetric part vanishes: take the axis from the symmetric part
    // (R + Rᵀ)/2 − cos θ·I = (1 − cos θ) a aᵀ, sign fixed by w.
    let s = (r + r.transpose()) * 0.5 - Matrix3::identity() * cos;
    let mut k = 0;
    for i in 1..3 {
        if s[(i, i)] > s[(k, k)] {
            k = i;
        }
    }
    let mut axis = s.column(k).into_owned();
    let n = axis.norm();
    if n == 0.0 {
        return Vector3::zeros();
    }
    axis /= n;
    if axis.dot(&w) < 0.0 {
        axis = -axis;
    }
    axis * angle
}

/// Pose error `e = [p* − p; log(R* Rᵀ)]` of a computed frame against the target.
#[inline]
pub fn pose_error(target: &Frame, at: &Frame) -> Vector6<f64> {
    let dp = target.pos - at.pos;
    let dw = log_so3(&(target.rot * at.rot.transpose()));
    Vector6::new(dp[0], dp[1], dp[2], dw[0], dw[1], dw[2])
}

/// The residual of a pose error vector, in length units (see the module docs).
#[inline]
pub fn error_residual(e: &Vector6<f64>, scale: f64) -> f64 {
    let p = (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt();
    let w = (e[3] * e[3] + e[4] * e[4] + e[5] * e[5]).sqrt();
    p.max(scale * w)
}

/// How the position rows of a Jacobian are made dimensionless (see
/// [`normalised_jacobian`]): divided by L, or multiplied by a precomputed 1/L. The two
/// round differently, so each solver keeps the one its results were made with.
#[derive(Debug, Clone, Copy)]
pub(crate) enum PerLength {
    /// `x / L`, with L given.
    DivideBy(f64),
    /// `x · (1/L)`, with 1/L given.
    MultiplyBy(f64),
}

/// `J̃`: the Jacobian `jac` with its position rows (0–2) divided by L, as `by`
/// says; dimensionless, like [`scaled_error`].
#[inline]
pub(crate) fn normalised_jacobian(jac: &Matrix6<f64>, by: PerLength) -> Matrix6<f64> {
    let mut j = *jac;
    for r in 0..3 {
        for c in 0..6 {
            match by {
                PerLength::DivideBy(l) => j[(r, c)] /= l,
                PerLength::MultiplyBy(inv_l) => j[(r, c)] *= inv_l,
            }
        }
    }
    j
}

/// [`normalised_jacobian`] divided by `scale`: the Newton polish's J̃.
#[inline]
fn scaled_jacobian(jac: &Matrix6<f64>, scale: f64) -> Matrix6<f64> {
    normalised_jacobian(jac, PerLength::DivideBy(scale))
}

/// A pose error with its position rows divided by L.
#[inline]
fn scaled_error(e: &Vector6<f64>, scale: f64) -> Vector6<f64> {
    let mut v = *e;
    for r in 0..3 {
        v[r] /= scale;
    }
    v
}

/// Residual and scaled Jacobian determinant of `q` for `target`, from one FK pass.
///
/// The determinant is that of the geometric Jacobian with its position rows divided
/// by L: dimensionless, at most 8 in magnitude, zero exactly on singular sets.
pub fn residual_and_det(robot: &Robot, target: &Frame, q: &Joints) -> (f64, f64) {
    let (at, j) = forward_with_jacobian(robot, q);
    let scale = robot.scale();
    (
        error_residual(&pose_error(target, &at), scale),
        scaled_jacobian(&j, scale).determinant(),
    )
}

/// Residual of joint vector `q` for `target`, in the robot's length unit.
pub fn residual(robot: &Robot, target: &Frame, q: &Joints) -> f64 {
    let at = crate::fk::forward(robot, q);
    error_residual(&pose_error(target, &at), robot.scale())
}

/// Largest joint step of one Newton iteration (radians).
const MAX_STEP: f64 = 0.5;

/// Newton iterations on the pose error, `Δq = J⁻¹ e` with the geometric Jacobian (a
/// damped least-squares step where J is near singular), each step capped at 0.5 rad.
///
/// Stops after `max_iter` iterations, when the residual is below `tol` (length
/// units), or when a step no longer lowers it. `q` is left at the best point seen, so
/// the returned residual is never worse than the starting one.
pub fn newton(robot: &Robot, target: &Frame, q: &mut Joints, max_iter: usize, tol: f64) -> f64 {
    let scale = robot.scale();
    let (at, mut jac) = forward_with_jacobian(robot, q);
    let mut e = pose_error(target, &at);
    let mut best = error_residual(&e, scale);
    let mut best_q = *q;
    let mut cur = *q;
    for _ in 0..max_iter {
        if best <= tol {
            break;
        }
        let Some(step) = solve_step(&jac, &e, scale) else {
            break;
        };
        let mut next = cur;
        for (qi, di) in next.iter_mut().zip(step.iter()) {
            *qi += di;
        }
        let (at, j2) = forward_with_jacobian(robot, &next);
        let e2 = pose_error(target, &at);
        let r2 = error_residual(&e2, scale);
        if r2.is_nan() || r2 >= best {
            break;
        }
        best = r2;
        best_q = next;
        cur = next;
        jac = j2;
        e = e2;
    }
    *q = best_q;
    best
}

/// Levenberg–Marquardt minimisation of the pose error (position rows divided by L),
/// for poses out of reach: finds a local minimum of the deviation from `q` (restarted
/// with fresh damping until `|Jᵀe|∞ ≤ 1e-9·|e|` or no further progress, at most
/// `max_iter` iterations in all). Returns the residual at the best point, never worse
/// than at the start.
pub fn least_squares(robot: &Robot, target: &Frame, q: &mut Joints, max_iter: usize) -> f64 {
    let (at, jac) = forward_with_jacobian(robot, q);
    let scale = robot.scale();
    let e = scaled_error(&pose_error(target, &at), scale);
    let mut lm = Lm {
        q: *q,
        jac: scaled_jacobian(&jac, scale),
        e,
        cost: e.norm_squared(),
        lambda: 1e-3,
        iter: 0,
    };
    // A run can stop short of a stationary point (a damping grown large on a curved
    // stretch, then a "settled" step): restart with fresh damping while the gradient
    // is not negligible and the restart still lowers the cost.
    for _restart in 0..LM_RESTARTS {
        let start_cost = lm.cost;
        lm.lambda = lm.lambda.min(1e-3);
        lm.run(robot, target, max_iter);
        let g = lm.jac.transpose() * lm.e;
        if g.amax() <= STATIONARY * lm.e.norm() || lm.cost >= start_cost || lm.iter >= max_iter {
            break;
        }
    }
    *q = lm.q;
    residual(robot, target, q)
}

/// Restarts of [`least_squares`] (each with fresh damping).
const LM_RESTARTS: usize = 8;

/// [`least_squares`] stops when `|Jᵀe|∞ ≤ STATIONARY · |e|` (dimensionless).
const STATIONARY: f64 = 1e-9;

/// The state of [`least_squares`]: the point, its dimensionless Jacobian and error,
/// the cost |e|², the damping and the iterations used.
struct Lm {
    q: Joints,
    jac: Matrix6<f64>,
    e: Vector6<f64>,
    cost: f64,
    lambda: f64,
    iter: usize,
}

impl Lm {
    /// One Levenberg–Marquardt run from the current point, up to `max_iter`
    /// iterations in all.
    fn run(&mut self, robot: &Robot, target: &Frame, max_iter: usize) {
        let scale = robot.scale();
        while self.iter < max_iter {
            self.iter += 1;
            let j = self.jac;
            let jt = j.transpose();
            let g = jt * self.e;
            if g.amax() < 1e-15 {
                break;
            }
            let mut improved = false;
            for _ in 0..8 {
                let h = jt * j + Matrix6::identity() * self.lambda;
                let Some(step) = h.cholesky().map(|c| c.solve(&g)) else {
                    self.lambda *= 10.0;
                    continue;
                };
                let mut next = self.q;
                let m = step.amax();
                let k = if m > MAX_STEP { MAX_STEP / m } else { 1.0 };
                for (qi, di) in next.iter_mut().zip(step.iter()) {
                    *qi += k * di;
                }
                let (at2, j2) = forward_with_jacobian(robot, &next);
                let e2 = scaled_error(&pose_error(target, &at2), scale);
                let c2 = e2.norm_squared();
                if c2 < self.cost {
                    let settled = self.cost - c2 <= 1e-15 * self.cost;
                    self.q = next;
                    self.jac = scaled_jacobian(&j2, scale);
                    self.e = e2;
                    self.cost = c2;
                    self.lambda = (self.lambda * 0.3).max(1e-12);
                    improved = !settled;
                    break;
                }
                self.lambda *= 10.0;
            }
            if !improved {
                break;
            }
        }
    }
}

/// Singular values of J̃ (position rows over L) at or below this are left out of the
/// Newton step: moving the joints by any step allowed (≤ π in each direction) along
/// such a direction changes the pose by at most `π · NULL_SIGMA · L = ACCEPT · L`, what
/// the acceptance cannot see. At a continuum of solutions that direction is the
/// continuum itself: stepping along it (by the rounding noise of `e` divided by
/// σ ≈ 1e-17, as a plain `J⁻¹e` does) would move the free joints off their
/// representative while leaving the residual unchanged (diagnosis §3b).
pub const NULL_SIGMA: f64 = crate::ik::solutions::ACCEPT / std::f64::consts::PI;

/// Iteration bound of the polish step's 6×6 SVD (implicit-shift QR sweeps; it
/// converges in well under 100 for any finite 6×6 matrix): a matrix that does not
/// converge (non-finite entries) ends the polish instead of looping.
const SVD_MAX_ITER: usize = 1000;

/// One Newton step: the minimum-norm least-squares solution of `J̃ Δq = ẽ` (rows
/// scaled to be dimensionless) over the directions the pose determines — the
/// pseudo-inverse truncated at [`NULL_SIGMA`] — or, when that step is large (some
/// σ small but above the truncation), the damped least-squares step over the same
/// directions; caps the step length. `None` when the SVD fails (non-finite input).
///
/// Where J̃ is well conditioned this is `J̃⁻¹ẽ` to rounding.
fn solve_step(jac: &Matrix6<f64>, e: &Vector6<f64>, scale: f64) -> Option<Vector6<f64>> {
    let j = scaled_jacobian(jac, scale);
    let rhs = scaled_error(e, scale);
    let svd = j.try_svd(true, true, f64::EPSILON, SVD_MAX_ITER)?;
    let (u, v_t) = (svd.u?, svd.v_t?);
    let sigma = svd.singular_values;
    let ut_e = u.transpose() * rhs;
    // Σ_i f(σ_i) (u_iᵀ e) v_i over σ_i > NULL_SIGMA.
    let along = |f: &dyn Fn(f64) -> f64| {
        let mut s = Vector6::zeros();
        for i in 0..6 {
            if sigma[i] > NULL_SIGMA {
                s += v_t.row(i).transpose() * (f(sigma[i]) * ut_e[i]);
            }
        }
        s
    };
    let mut step = along(&|s| 1.0 / s);
    if !(step.iter().all(|x| x.is_finite()) && step.amax() < 1e3) {
        // Damped least squares: Δq = Σ σ/(σ² + λ²) (uᵀe) v, λ² = 1e-10.
        let lambda2 = 1e-10;
        step = along(&|s| s / (s * s + lambda2));
    }
    let m = step.amax();
    if !m.is_finite() {
        return None;
    }
    if m > MAX_STEP {
        step *= MAX_STEP / m;
    }
    Some(step)
}

/// True when `q` and `q + dq` are joined by solutions of `target` (the rule of
/// `tests/singular_cases.py`, `on_valley`): the points at 1/4, 1/2 and 3/4 of the
/// segment, carried back onto the pose by Gauss–Newton steps orthogonal to `dq` (at
/// most `|dq|` in all), reach a residual ≤ `ACCEPT·L`. Two roots of a near-double pair
/// closer than the pose determines them are one; the valley between them is curved,
/// so the straight segment alone can leave it. A distinct root keeps the fold's depth
/// on the orthogonal hyperplane (no solution there) and fails.
pub fn on_valley(robot: &Robot, target: &Frame, q: &Joints, dq: &Joints) -> bool {
    let scale = robot.scale();
    let accept = crate::ik::solutions::ACCEPT * scale;
    let d = Vector6::from_column_slice(dq);
    let n = d.norm();
    let u = d / n;
    let proj = Matrix6::identity() - u * u.transpose();
    [0.25, 0.5, 0.75].iter().all(|t| {
        let start = Vector6::from_column_slice(q) + d * *t;
        let mut x = start;
        for _ in 0..8 {
            let xj: Joints = std::array::from_fn(|j| x[j]);
            let (at, jac) = forward_with_jacobian(robot, &xj);
            let e = pose_error(target, &at);
            if error_residual(&e, scale) <= accept {
                break;
            }
            let jp = scaled_jacobian(&jac, scale) * proj;
            let Ok(s) = jp.svd(true, true).solve(&scaled_error(&e, scale), 1e-14) else {
                return false;
            };
            x += proj * s;
        }
        let xj: Joints = std::array::from_fn(|j| x[j]);
        residual(robot, target, &xj) <= accept && (x - start).norm() <= n
    })
}

/// σ_min of J̃ (position rows over L) at q.
pub fn sigma_min(robot: &Robot, q: &Joints) -> f64 {
    let (_, jac) = forward_with_jacobian(robot, q);
    scaled_jacobian(&jac, robot.scale()).singular_values().min()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fk::forward;
    use crate::models;

    fn rot(axis: Vector3<f64>, angle: f64) -> Matrix3<f64> {
        *nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), angle).matrix()
    }

    #[test]
    fn log_so3_inverts_axis_angle_everywhere() {
        let axis = Vector3::new(0.3, -0.5, 0.81).normalize();
        for angle in [
            0.0,
            1e-9,
            1e-4,
            0.5,
            2.0,
            3.0,
            3.1,
            std::f64::consts::PI - 1e-9,
        ] {
            let w = log_so3(&rot(axis, angle));
            assert!((w - axis * angle).norm() < 1e-9, "angle {angle}: {w:?}");
        }
    }

    #[test]
    fn newton_converges_from_a_nearby_start() {
        let robot = Robot::new(models::puma560()).unwrap();
        let q_true = [0.3, -0.6, 0.9, 1.2, -0.7, 0.4];
        let target = forward(&robot, &q_true);
        let mut q = q_true.map(|x| x + 0.05);
        let r = newton(&robot, &target, &mut q, 20, 1e-14);
        assert!(r < 1e-13, "residual {r}");
        assert!(q.iter().zip(q_true).all(|(a, b)| (a - b).abs() < 1e-10));
        assert!(residual(&robot, &target, &q) <= r * 1.0000001);
    }

    #[test]
    fn newton_stays_on_the_representative_at_a_continuum() {
        // Puma at θ5 = 0: θ4 + θ6 is a continuum (J̃ singular to rounding). A start
        // off the target in the determined joints only must come back to the
        // generating q (FK made the target) without moving along the continuum: a
        // plain J⁻¹e step moves θ4, θ6 by the step cap (0.5) there.
        let robot = Robot::new(models::puma560()).unwrap();
        let q_true = [0.274, -0.46, -0.918, -0.967, 0.0, 0.826];
        let target = forward(&robot, &q_true);
        let mut q = q_true;
        q[0] += 1e-7;
        q[2] -= 2e-7;
        let r = newton(&robot, &target, &mut q, 4, 1e-16 * robot.scale());
        assert!(r <= 1e-10 * robot.scale(), "residual {r}");
        for j in 0..6 {
            assert!(
                (q[j] - q_true[j]).abs() < 1e-6,
                "joint {j}: {} vs {}",
                q[j],
                q_true[j]
            );
        }
    }

    #[test]
    fn newton_never_makes_things_worse() {
        let robot = Robot::new(models::seed()).unwrap();
        // Unreachable target: far outside the workspace.
        let target = Frame::translation(1e4, 0.0, 0.0);
        let mut q = [0.1; 6];
        let before = residual(&robot, &target, &q);
        let after = newton(&robot, &target, &mut q, 10, 0.0);
        assert!(after <= before);
    }
}
