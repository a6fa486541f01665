//! The twin search of near-singular solutions: near a fold the two roots can come
//! out of the eigenproblem as one; from a weakly conditioned solution (or a point
//! where Newton stalled) a quadratic model along the Jacobian's singular direction
//! predicts the lost twin ([`twin_seeds`]).

use crate::fk;
use crate::frame::Frame;
use crate::ik::general::linalg::{cond2_bound, Lu, Square};
use crate::ik::general::params::{decomp_iters, SAME, SVD_EPS, TWIN_SIGMA};
use crate::ik::polish::{self, pose_error, PerLength};
use crate::robot::{Joints, Robot};

/// Jacobian with the position rows divided by L (dimensionless).
pub(crate) fn normalised_jacobian(robot: &Robot, q: &Joints) -> nalgebra::Matrix6<f64> {
    let (_, j) = fk::forward_with_jacobian(robot, q);
    polish::normalised_jacobian(&j, PerLength::DivideBy(robot.scale()))
}

/// σ_min/σ_max of the normalised Jacobian (NaN when its SVD does not converge: a
/// Jacobian with NaN or inf entries).
pub fn sigma_ratio(robot: &Robot, q: &Joints) -> f64 {
    let Some(svd) = normalised_jacobian(robot, q).try_svd(false, false, SVD_EPS, decomp_iters(6))
    else {
        return f64::NAN;
    };
    let sv = svd.singular_values;
    let (mx, mn) = (sv.max(), sv.min());
    if mx > 0.0 {
        mn / mx
    } else {
        0.0
    }
}

/// The smallest singular triple of `a` from its LU factors, for a matrix already
/// known to be ill-conditioned: inverse iteration `x ← A⁻¹ A⁻ᵀ x` (4 steps; the
/// error along the next singular vector shrinks by (σ₆/σ₅)² per step) gives the
/// right vector `n`, then `u ∝ A⁻ᵀ n` and σ_min = ‖A n‖; σ_max by 8 steps of power iteration on
/// `AᵀA` from the largest row. Returns `(n, u, σ_min/σ_max)`, or `None` when the
/// factors are exactly singular.
pub(crate) fn smallest_singular(a: &Square<6>, lu: &Lu<6>) -> Option<([f64; 6], [f64; 6], f64)> {
    let unit = |x: &mut [f64; 6]| -> Option<()> {
        let nrm = x.iter().map(|v| v * v).sum::<f64>().sqrt();
        if !(nrm.is_finite() && nrm > 0.0) {
            return None;
        }
        x.iter_mut().for_each(|v| *v /= nrm);
        Some(())
    };
    let mul = |x: &[f64; 6]| -> [f64; 6] {
        std::array::from_fn(|i| (0..6).map(|k| a[i][k] * x[k]).sum())
    };
    let mul_t = |y: &[f64; 6]| -> [f64; 6] {
        std::array::from_fn(|k| (0..6).map(|i| a[i][k] * y[i]).sum())
    };
    let mut n = [0.41, -0.27, 0.83, 0.12, -0.66, 0.35];
    for _ in 0..4 {
        lu.solve_transpose(&mut n);
        lu.solve(&mut n);
        unit(&mut n)?;
    }
    let smin = mul(&n).iter().map(|v| v * v).sum::<f64>().sqrt();
    // Aᵀ u = σ n: u from one more inverse step (A n / σ would carry the rounding
    // error ε σ_max / σ_min).
    let mut u = n;
    lu.solve_transpose(&mut u);
    unit(&mut u)?;
    let big = (0..6)
        .max_by(|&x, &y| {
            let nx: f64 = a[x].iter().map(|v| v * v).sum();
            let ny: f64 = a[y].iter().map(|v| v * v).sum();
            nx.total_cmp(&ny)
        })
        .unwrap_or(0);
    let mut x = a[big];
    let mut smax = 0.0;
    for _ in 0..8 {
        unit(&mut x)?;
        let y = mul(&x);
        smax = y.iter().map(|v| v * v).sum::<f64>().sqrt();
        x = mul_t(&y);
    }
    (smax > 0.0).then_some((n, u, smin / smax))
}

/// Seeds for the two roots of a fold near `q` (two real roots close together may come
/// out of the eigen solver as one). Along the singular direction `n` (right singular
/// vector of σ_min, `u` the left one) fit `g(t) = u·e(q + t n) ≈ g₀ + g′ t + g″ t²/2`
/// from three evaluations. For a solution `q` (g₀ ≈ 0) its roots are `t ≈ 0` and the
/// twin `t* = −2 g′/g″`; seeds `q + t* n`, `q + t*/2 n`, `q ± 1e-2 n`. For a point
/// between the two roots (a stalled candidate) the seeds are both roots (the vertex
/// when they are complex) and `q ± 1e-2 n`.
pub fn twin_seeds(robot: &Robot, target: &Frame, q: &Joints) -> Option<[Joints; 4]> {
    let j = normalised_jacobian(robot, q);
    let a: Square<6> = std::array::from_fn(|i| std::array::from_fn(|k| j[(i, k)]));
    let lu = Lu::new(a);
    // σ_min/σ_max = 1/κ₂ ≥ 1/√(κ₁ κ∞): most well-conditioned points stop here.
    if 1.0 / cond2_bound(&a, &lu) >= TWIN_SIGMA {
        return None;
    }
    let (n, uu) = match smallest_singular(&a, &lu) {
        Some((n, u, ratio)) => {
            if ratio >= TWIN_SIGMA {
                return None;
            }
            (n, nalgebra::Vector6::from(u))
        }
        None => {
            // Exactly singular LU (a zero pivot): the SVD.
            let svd = j.try_svd(true, true, SVD_EPS, decomp_iters(6))?;
            let (u, vt) = (svd.u?, svd.v_t?);
            let k = svd.singular_values.imin();
            let n: Joints = std::array::from_fn(|i| vt[(k, i)]);
            (n, u.column(k).into_owned())
        }
    };
    let l = robot.scale();
    let g = |t: f64| {
        let qt: Joints = std::array::from_fn(|i| q[i] + t * n[i]);
        let mut e = pose_error(target, &fk::forward(robot, &qt));
        for r in 0..3 {
            e[r] /= l;
        }
        e.dot(&uu)
    };
    let h = 1e-3;
    let (gm, g0, gp) = (g(-h), g(0.0), g(h));
    let d1 = (gp - gm) / (2.0 * h);
    let d2 = (gp - 2.0 * g0 + gm) / (h * h);
    // Roots of g0 + d1 t + d2 t²/2 (cancellation-free form); the vertex if complex.
    let disc = d1 * d1 - 2.0 * d2 * g0;
    let (far, near) = if disc >= 0.0 {
        let w = -(d1 + d1.signum() * disc.sqrt());
        let (t1, t2) = (w / d2, 2.0 * g0 / w);
        if t1.abs() >= t2.abs() {
            (t1, t2)
        } else {
            (t2, t1)
        }
    } else {
        let v = -d1 / d2;
        (v, v)
    };
    let clamp = |t: f64| {
        if t.is_finite() {
            t.clamp(-0.5, 0.5)
        } else {
            1e-2
        }
    };
    let far = clamp(far);
    // A solution is its own near root: seed halfway to the twin instead.
    let near = if near.abs() < SAME || !near.is_finite() {
        0.5 * far
    } else {
        clamp(near)
    };
    let at = |s: f64| -> Joints { std::array::from_fn(|i| q[i] + s * n[i]) };
    Some([at(far), at(near), at(1e-2), at(-1e-2)])
}
