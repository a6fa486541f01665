//! Special arms: perturb and track.
//!
//! Spherical wrists and three parallel axes make the pencil `M(x)` singular for
//! every pose (`det M ≡ 0`), so its eigenvalues mean nothing. Every nonsingular real
//! solution of the true arm continues to a nearby real solution of a slightly
//! perturbed arm, which is general. So:
//!
//! 1. draw a DH perturbation δ (twists and offsets by U(±ε) rad, lengths a, d by
//!    U(±ε)·L, on the internal modified chain);
//! 2. solve the perturbed arm `arm + δ` directly; keep **all** its candidates after
//!    Newton, converged or not (a close pair of real roots of the true arm may be a
//!    complex pair of the perturbed one);
//! 3. carry them back along `arm + t·δ`, t = 0.3, 0.1, …, 0.001, with 3 Newton steps
//!    at each t;
//! 4. the caller polishes them on the true arm and keeps residual ≤ 1e-10·L.
//!
//! Two independent δ; the perturbed arm's extra solutions (16 − 8) fail the final
//! residual test. ε = [`Method::fallback_eps`]: 1e-5 with QZ, which is backward
//! stable on the nearly singular perturbed pencil (ρ ≈ ε²); 1e-3 with the
//! shifted-eig route, which needs `cond(A) ≈ 1/ε²` small. A larger ε turns close
//! real pairs complex or makes Newton jump (GENERAL6R.md §8).

use crate::frame::Frame;
use crate::ik::general::arm::GeneralArm;
use crate::ik::general::direct::Direct;
use crate::ik::general::found::Candidates;
use crate::ik::general::newton::newton_ls;
use crate::ik::general::roots::Method;
use crate::robot::{Joints, Robot};

/// Continuation parameters from the perturbed arm (t = 1) back to the true one.
pub const STEPS: [f64; 6] = [0.3, 0.1, 0.03, 0.01, 0.003, 0.001];
/// Candidates from every eigenvalue of the perturbed arm but the spurious ±i (μ = 1):
/// a close real pair of the true arm may be a clearly complex pair of the perturbed one.
pub const MU_FALLBACK: f64 = 0.9;
/// Independent perturbations.
pub const TRIALS: [u64; 2] = [0x9e37_79b9_7f4a_7c15, 0xd1b5_4a32_d192_ed03];

/// Deterministic uniform numbers in [−1, 1) (SplitMix64).
struct SplitMix(u64);
impl SplitMix {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        ((z >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

fn scaled(d: &[Joints; 4], t: f64) -> [Joints; 4] {
    d.map(|v| v.map(|x| x * t))
}

/// Candidates (unpolished on the true arm) for a pose of a special arm.
pub(crate) fn candidates(robot: &Robot, target: &Frame, method: Method, out: &mut Candidates) {
    candidates_with(robot, target, method, method.fallback_eps(), &STEPS, 3, out);
}

/// [`candidates`] with a given perturbation size and continuation steps.
pub(crate) fn candidates_with(
    robot: &Robot,
    target: &Frame,
    method: Method,
    eps: f64,
    steps: &[f64],
    iters: usize,
    out: &mut Candidates,
) {
    let l = robot.scale();
    for seed in TRIALS {
        let mut rng = SplitMix(seed);
        let mut draw = |unit: f64| -> Joints { std::array::from_fn(|_| rng.next() * eps * unit) };
        let delta = [draw(1.0), draw(l), draw(l), draw(1.0)];
        let arm = |t: f64| {
            let d = scaled(&delta, t);
            robot.perturbed(&d[0], &d[1], &d[2], &d[3])
        };
        let r1 = arm(1.0);
        // The perturbed arm is general: its own eigenvalue data, without the
        // regularity check (its ρ is about ε², below the special-arm threshold).
        let g1 = GeneralArm::unchecked(r1.links(), r1.scale());
        // The perturbed pencil is nearly singular (ρ ≈ ε²): QZ unless told otherwise.
        let m1 = if method == Method::Auto {
            Method::Qz
        } else {
            method
        };
        let p1 = Direct::new(&r1, &g1, m1);
        let mut c = Candidates::default();
        if p1.candidates_mu(target, MU_FALLBACK, &mut c).is_none() {
            continue;
        }
        let tol = 1e-15 * l;
        for q in c.q[..c.n].iter_mut() {
            newton_ls(&r1, target, q, 6, tol);
        }
        for &t in steps {
            let rt = arm(t);
            for q in c.q[..c.n].iter_mut() {
                newton_ls(&rt, target, q, iters, tol);
            }
        }
        for q in &c.q[..c.n] {
            out.push(*q);
        }
    }
}
