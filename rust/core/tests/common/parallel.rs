//! Helpers of the three-parallel-axes tests: the Universal Robots arms, random arms
//! with parallel axes 2–4, and the solver of one pose.

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use sixr_core::ik::{IkModel, IkOptions, Solutions, Solver, SolverKind};
use sixr_core::{Convention, Frame, Joints, Robot, RobotSpec};
use std::f64::consts::PI;

/// Universal Robots arm, standard DH, metres, from Universal Robots' table
/// "DH parameters for calculations of kinematics and dynamics"
/// (universal-robots.com, FAQ 45257: CB3 and e-Series): α = (π/2, 0, 0, π/2, −π/2, 0),
/// a = (0, a2, a3, 0, 0, 0), d = (d1, 0, 0, d4, d5, d6).
pub(crate) fn ur(name: &str, d1: f64, a2: f64, a3: f64, d4: f64, d5: f64, d6: f64) -> RobotSpec {
    let h = PI / 2.0;
    let mut s = RobotSpec::new(
        Convention::Standard,
        [h, 0.0, 0.0, h, -h, 0.0],
        [0.0, a2, a3, 0.0, 0.0, 0.0],
        [d1, 0.0, 0.0, d4, d5, d6],
    );
    s.name = name.into();
    s.lower = [-2.0 * PI; 6];
    s.upper = [2.0 * PI; 6];
    s
}

pub(crate) fn ur3() -> RobotSpec {
    ur("ur3", 0.1519, -0.24365, -0.21325, 0.11235, 0.08535, 0.0819)
}
pub(crate) fn ur10() -> RobotSpec {
    ur("ur10", 0.1273, -0.612, -0.5723, 0.163941, 0.1157, 0.0922)
}
pub(crate) fn ur5e() -> RobotSpec {
    ur("ur5e", 0.1625, -0.425, -0.3922, 0.1333, 0.0997, 0.0996)
}

/// A random arm with parallel axes 2, 3, 4: random twists α0 (modified), α1, α4, α5
/// (kept 0.05 rad away from parallel), α2, α3 ∈ {0, π}, random lengths and offsets
/// (|a2|, |a3| ≥ 0.1), a5 = 0 (UR-like, quadratic θ1) or not (quartic θ1), either
/// convention, mm or m, random base and tool.
pub(crate) fn random_parallel_arm(rng: &mut ChaCha8Rng, trial: u64) -> RobotSpec {
    let scale: f64 = if trial % 2 == 0 { 1.0 } else { 1000.0 };
    let twist = |rng: &mut ChaCha8Rng| loop {
        let a: f64 = rng.random_range(-PI..PI);
        if a.sin().abs() > 0.05 {
            return a;
        }
    };
    let flip = |rng: &mut ChaCha8Rng| if rng.random_bool(0.5) { 0.0 } else { PI };
    let mut alpha = [0.0f64; 6];
    let mut a = [0.0f64; 6];
    let mut d = [0.0; 6];
    for i in 0..6 {
        a[i] = rng.random_range(-1.0..1.0) * scale;
        d[i] = rng.random_range(-1.0..1.0) * scale;
    }
    let standard = trial % 4 >= 2;
    let a5_zero = trial % 3 != 0;
    // Internal (modified) indices: α2, α3 ∈ {0, π}; a2, a3 ≠ 0; a5 optional.
    let mut al_int = [
        twist(rng),
        twist(rng),
        flip(rng),
        flip(rng),
        twist(rng),
        twist(rng),
    ];
    for k in [2, 3] {
        if a[k].abs() < 0.1 * scale {
            a[k] = if a[k] < 0.0 { -0.1 } else { 0.1 } * scale;
        }
    }
    if a5_zero {
        a[5] = 0.0;
    }
    let mut spec = if standard {
        // Standard table: α_std[i] = α_int[i + 1], a_std[i] = a_int[i + 1] (i < 5).
        al_int[0] = 0.0;
        alpha[..5].copy_from_slice(&al_int[1..]);
        alpha[5] = rng.random_range(-PI..PI);
        let mut a_std = [0.0; 6];
        a_std[..5].copy_from_slice(&a[1..]);
        a_std[5] = rng.random_range(-1.0..1.0) * scale;
        RobotSpec::new(Convention::Standard, alpha, a_std, d)
    } else {
        RobotSpec::new(Convention::Modified, al_int, a, d)
    };
    for i in 0..6 {
        spec.offset[i] = rng.random_range(-1.0..1.0);
    }
    if trial % 5 != 0 {
        spec.base = Frame::rot_z(rng.random_range(-PI..PI))
            * Frame::translation(0.3 * scale, -0.1 * scale, 0.2 * scale)
            * Frame::rot_x(rng.random_range(-PI..PI));
        spec.tool = Frame::translation(0.05 * scale, 0.0, 0.1 * scale)
            * Frame::rot_x(rng.random_range(-PI..PI))
            * Frame::rot_z(rng.random_range(-PI..PI));
    }
    spec.name = format!("random{trial}{}", if a5_zero { "" } else { "-quartic" });
    spec
}

/// All solutions of `target` by the parallel solver.
pub(crate) fn solve(robot: &Robot, target: &Frame, q_ref: Option<&Joints>) -> Solutions {
    let model = IkModel::new(robot);
    let solver = Solver::new(&model, SolverKind::Parallel).unwrap();
    solver.solve(target, q_ref, &IkOptions::default())
}
