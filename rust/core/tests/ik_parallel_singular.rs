#![allow(clippy::unwrap_used, clippy::expect_used)]
//! The three-parallel-axes closed form (UR type) at its singular sets: the wrist
//! continuum (θ5 = 0: θ6 free, representatives flagged singular and taken from the
//! reference where it is feasible), the stretched elbow (a double root) and the
//! shoulder (a double θ1 root, and with d2 + d3 + d4 = 0 a θ1 continuum). Soundness
//! is re-measured by FK; the generating q must come back. Regular poses are in
//! `ik_parallel.rs`.

mod common;
use common::parallel::solve;
use common::{angle_dist, assert_sound};

use sixr_core::fk::forward;
use sixr_core::ik::IkModel;
use sixr_core::ik::{flags, polish, wrap, IkOptions, Solver, SolverKind, Status};
use sixr_core::{models, Robot};
use std::f64::consts::PI;

#[test]
fn wrist_singular_pose_gives_representatives() {
    let robot = Robot::new(models::ur5()).unwrap();
    let q = [0.3, -0.9, 1.1, -0.7, 0.0, -0.2]; // θ5 = 0: axis 6 ∥ axes 2–4, θ6 free
    let target = forward(&robot, &q);
    let l = robot.scale();
    // Without a reference: θ6 = 0 (the joint zero) in the continuum slots.
    let sol = solve(&robot, &target, None);
    assert_eq!(sol.status, Status::Singular);
    assert!(sol.count() >= 2);
    assert_sound(&robot, &target, &sol, 8, "wrist singular");
    let mut reps = 0;
    for (k, s) in sol.valid() {
        if s[4].abs() < 1e-9 {
            assert!(sol.flags[k] & flags::SINGULAR != 0);
            assert_eq!(s[5], 0.0, "slot {k}: representative θ6 {}", s[5]);
            reps += 1;
        }
    }
    assert!(reps >= 2);
    // With the generating q as reference, it is returned exactly.
    let sol = solve(&robot, &target, Some(&q));
    assert_sound(&robot, &target, &sol, 8, "wrist singular with q_ref");
    let best = sol
        .valid()
        .map(|(_, s)| angle_dist(s, &q))
        .fold(f64::INFINITY, f64::min);
    assert!(
        best < 1e-9,
        "reference configuration not returned ({best:e})"
    );
    // Another reference θ6 gives another genuine member of the continuum.
    let mut r = q;
    r[5] = 1.0;
    let sol = solve(&robot, &target, Some(&r));
    assert_sound(
        &robot,
        &target,
        &sol,
        8,
        "wrist singular with another q_ref",
    );
    assert!(sol
        .valid()
        .any(|(_, s)| (s[5] - 1.0).abs() < 1e-12 && s[4].abs() < 1e-9));
    assert!(polish::residual(&robot, &target, &q) <= 1e-12 * l);
}

#[test]
fn elbow_and_shoulder_singular_poses() {
    let robot = Robot::new(models::ur5()).unwrap();
    // Elbow stretched: θ3 = 0, a double root.
    let q = [0.4, -0.8, 0.0, 0.9, 1.1, 0.3];
    let target = forward(&robot, &q);
    let sol = solve(&robot, &target, None);
    assert_eq!(sol.status, Status::Singular);
    assert_sound(&robot, &target, &sol, 8, "elbow");
    assert!(sol
        .valid()
        .any(|(k, s)| sol.flags[k] & flags::SINGULAR != 0 && angle_dist(s, &q) < 1e-6));
    // Shoulder: the point o = p − d6 z6 on the cylinder |o_xy| = d4 about axis 1
    // (double θ1 root): its horizontal coordinate in the arm plane, o·(cos θ1,
    // sin θ1, 0), vanishes. Find θ3 for that by bisection on FK.
    let d6 = 0.0823;
    let q1 = 0.2;
    let rho = |q3: f64| {
        let t = forward(&robot, &[q1, -PI / 2.0, q3, 0.5, 0.7, 0.1]);
        let o = t.pos - t.rot.column(2) * d6;
        o.x * q1.cos() + o.y * q1.sin()
    };
    let (mut lo, mut hi) = (-1.0, 1.0);
    assert!(rho(lo) * rho(hi) < 0.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if rho(lo) * rho(mid) <= 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let q = [q1, -PI / 2.0, 0.5 * (lo + hi), 0.5, 0.7, 0.1];
    let target = forward(&robot, &q);
    let sol = solve(&robot, &target, None);
    assert_sound(&robot, &target, &sol, 8, "shoulder");
    assert_eq!(sol.status, Status::Singular);
    let best = sol
        .valid()
        .map(|(_, s)| angle_dist(s, &q))
        .fold(f64::INFINITY, f64::min);
    assert!(best < 1e-6, "shoulder-singular q not recovered ({best:e})");
}

/// With d2 + d3 + d4 = 0 the wrist point can sit on axis 1 with C = 0: θ1 is free.
#[test]
fn shoulder_continuum_takes_the_reference() {
    let mut spec = models::ur5();
    spec.d[3] = 0.0; // standard d4
    let robot = Robot::new(spec).unwrap();
    // o on axis 1: with d4 = 0 the arm lies in the plane of axis 1; choose θ2, θ3 so
    // that the horizontal reach of o is zero: find θ3 by bisection.
    let d6 = 0.0823;
    let reach = |q3: f64| {
        let t = forward(&robot, &[0.0, -1.2, q3, 0.3, 0.9, 0.2]);
        let o = t.pos - t.rot.column(2) * d6;
        o.x
    };
    let (mut lo, mut hi) = (0.0, PI);
    assert!(reach(lo) * reach(hi) < 0.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if reach(lo) * reach(mid) <= 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let q = [0.0, -1.2, 0.5 * (lo + hi), 0.3, 0.9, 0.2];
    let target = forward(&robot, &q);
    let mut r = q;
    r[0] = 0.75;
    let sol = solve(&robot, &target, Some(&r));
    assert_sound(&robot, &target, &sol, 8, "shoulder continuum");
    assert_eq!(sol.status, Status::Singular);
    assert!(
        sol.valid()
            .any(|(k, s)| sol.flags[k] & flags::SINGULAR != 0 && (s[0] - 0.75).abs() < 1e-12),
        "no representative with θ1 from q_ref: {:?}",
        sol.q
    );
}

/// Issue 16 §1b: at the UR wrist continuum (θ5 = 0) θ6 is free only where the elbow
/// has roots. q = [0, 0, 0, −π/2, 0, π/2] (θ6 = 0 leaves the elbow out of reach):
/// without a reference the slots come back on the feasible arc (FK-exact, flagged
/// singular); with `q_ref = q` q itself comes back (its θ6 is feasible).
#[test]
fn wrist_continuum_representative_is_feasible() {
    let robot = Robot::new(models::ur5()).unwrap();
    let model = IkModel::new(&robot);
    let solver = Solver::new(&model, SolverKind::Parallel).unwrap();
    let opts = IkOptions::default();
    let q = [0.0, 0.0, 0.0, -PI / 2.0, 0.0, PI / 2.0];
    let target = forward(&robot, &q);
    let sol = solver.solve(&target, None, &opts);
    assert_eq!(sol.status, Status::Singular, "{sol:?}");
    assert!(sol.count() > 0);
    for (_, s) in sol.valid() {
        assert!(polish::residual(&robot, &target, s) <= 1e-10 * robot.scale());
    }
    // q is also at the elbow fold (θ3 = 0, a double root): θ2, θ3, θ4 are determined
    // only to √ε ≈ 1.5e-8 there (hand derivation: acos near 1), hence 1e-7.
    let sol = solver.solve(&target, Some(&q), &opts);
    assert!(
        sol.valid()
            .any(|(_, s)| (0..6).all(|j| wrap(s[j] - q[j]).abs() < 1e-7)),
        "{sol:?}"
    );
}
