//! Helpers shared by the integration tests (each test file is its own crate and
//! includes this module with `mod common;`): the size knobs, the angle distance,
//! the Jacobian's conditioning, random joints and frames, and the soundness check
//! of a solution record. [`general`] and [`parallel`] hold the helpers of the
//! general-solver and three-parallel-axes tests.

// Each test crate uses a part of the helpers.
#![allow(dead_code)]

pub(crate) mod general;
pub(crate) mod parallel;

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use sixr_core::fk::jacobian;
use sixr_core::ik::{flags, polish, wrap, Solutions, Status};
use sixr_core::nalgebra::Vector3;
use sixr_core::{Frame, Joints, Robot};
use std::f64::consts::PI;

/// The value of the environment variable `var` as a count, if set.
pub(crate) fn env_usize(var: &str) -> Option<usize> {
    std::env::var(var).ok().and_then(|s| s.parse().ok())
}

/// Poses per robot of the round-trip tests: `SIXR_TEST_N`, else `default`.
pub(crate) fn n_poses(default: usize) -> usize {
    env_usize("SIXR_TEST_N").unwrap_or(default)
}

/// Largest joint difference modulo 2π.
pub(crate) fn angle_dist(a: &Joints, b: &Joints) -> f64 {
    (0..6).map(|i| wrap(a[i] - b[i]).abs()).fold(0.0, f64::max)
}

/// σ_min / σ_max of the Jacobian with position rows divided by L.
pub(crate) fn conditioning(robot: &Robot, q: &Joints) -> f64 {
    let mut j = jacobian(robot, q);
    for r in 0..3 {
        for c in 0..6 {
            j[(r, c)] /= robot.scale();
        }
    }
    let sv = j.singular_values();
    sv.min() / sv.max()
}

/// Special angles (0, ±π/2, π) mixed into random samples inside the limits (clipped
/// to ±π), to hit the divide-by-zero paths of the closed forms.
pub(crate) fn sample(rng: &mut ChaCha8Rng, robot: &Robot) -> Joints {
    let mut q = [0.0; 6];
    for i in 0..6 {
        let lo = robot.lower()[i].max(-PI);
        let hi = robot.upper()[i].min(PI);
        q[i] = if rng.random_bool(0.1) {
            [0.0, PI / 2.0, -PI / 2.0, PI][rng.random_range(0..4)]
        } else {
            rng.random_range(lo..hi)
        };
    }
    q
}

/// Uniform random joints in [−π, π).
pub(crate) fn random_q(rng: &mut ChaCha8Rng) -> Joints {
    std::array::from_fn(|_| rng.random_range(-PI..PI))
}

/// A random rigid frame: rotation by random ZXZ angles, translation in `[−len, len)³`.
pub(crate) fn random_frame(rng: &mut ChaCha8Rng, len: f64) -> Frame {
    let r = Frame::rot_z(rng.random_range(-PI..PI))
        * Frame::rot_x(rng.random_range(-PI..PI))
        * Frame::rot_z(rng.random_range(-PI..PI));
    Frame::new(
        r.rot,
        Vector3::new(
            rng.random_range(-len..len),
            rng.random_range(-len..len),
            rng.random_range(-len..len),
        ),
    )
}

/// Soundness of every slot of a solver with `k` slots: no slot past `k` is used,
/// empty slots hold NaN, every valid slot reproduces the pose (FK residual ≤ 1e-10·L,
/// equal to the reported one within 1e-12·L) with joints in (−π, π]. Returns the
/// worst residual ÷ L.
pub(crate) fn assert_sound(
    robot: &Robot,
    target: &Frame,
    sol: &Solutions,
    k: usize,
    what: &str,
) -> f64 {
    let l = robot.scale();
    let mut worst = 0.0f64;
    assert_ne!(sol.status, Status::Invalid);
    for s in k..16 {
        assert_eq!(sol.flags[s], 0, "{what}: slot {s} beyond the solver's {k}");
    }
    for k in 0..k {
        if sol.flags[k] & flags::VALID == 0 {
            assert!(
                sol.q[k].iter().all(|x| x.is_nan()),
                "{what}: empty slot {k} not NaN"
            );
            continue;
        }
        let qs = &sol.q[k];
        let r = polish::residual(robot, target, qs);
        assert!(r <= 1e-10 * l, "{what}: slot {k} residual {r:e}·L");
        assert!((r - sol.residual[k]).abs() <= 1e-12 * l);
        assert!(qs.iter().all(|x| *x > -PI && *x <= PI));
        worst = worst.max(r / l);
    }
    worst
}
