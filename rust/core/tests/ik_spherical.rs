#![allow(clippy::unwrap_used, clippy::expect_used)]
//! Round trips of the spherical-wrist closed form: random q → FK → IK.
//!
//! Soundness: every valid slot FKs back to the pose (residual ≤ 1e-10·L, re-measured
//! here). Completeness: the generating q is among the valid slots (modulo 2π) for
//! every pose away from singular sets. `SIXR_TEST_N` sets the poses per robot.

mod common;
use common::{angle_dist, assert_sound, conditioning, n_poses, sample};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sixr_core::fk::forward;
use sixr_core::ik::IkModel;
use sixr_core::ik::{flags, polish, wrap, IkOptions, Solver, SolverKind, Status};
use sixr_core::{models, Frame, Robot, RobotSpec};
use std::f64::consts::PI;

fn round_trip(spec: RobotSpec, n: usize, seed: u64) {
    let robot = Robot::new(spec).unwrap();
    let model = IkModel::new(&robot);
    let solver = Solver::new(&model, SolverKind::Spherical).unwrap();
    let opts = IkOptions::default();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut checked, mut skipped_singular, mut worst) = (0usize, 0usize, 0.0f64);
    for _ in 0..n {
        let q = sample(&mut rng, &robot);
        let target = forward(&robot, &q);
        let sol = solver.solve(&target, None, &opts);
        assert_ne!(sol.status, Status::Invalid);
        // Soundness: every valid slot reproduces the pose.
        let what = format!("{} q {q:?}", robot.name());
        worst = worst.max(assert_sound(&robot, &target, &sol, 8, &what));
        for (k, qs) in sol.valid() {
            // The singular flag agrees with the full Jacobian determinant (away from
            // the threshold SINGULAR_DET = 1e-7).
            let (_, det) = polish::residual_and_det(&robot, &target, qs);
            let singular = sol.flags[k] & flags::SINGULAR != 0;
            let clearly = if singular {
                det.abs() <= 2e-7
            } else {
                det.abs() >= 0.5e-7
            };
            assert!(
                clearly,
                "{}: slot {k} det {det:e}, singular flag {singular}",
                robot.name()
            );
        }
        // Completeness away from singular sets.
        let cond = conditioning(&robot, &q);
        if cond < 1e-6 {
            skipped_singular += 1;
            continue;
        }
        checked += 1;
        let best = sol
            .valid()
            .map(|(_, s)| angle_dist(s, &q))
            .fold(f64::INFINITY, f64::min);
        assert!(
            best < 1e-7,
            "{}: generating q {q:?} not found (closest {best:e}, cond {cond:e}, status {:?}, count {})",
            robot.name(),
            sol.status,
            sol.count()
        );
    }
    assert!(
        checked > n * 8 / 10,
        "too many singular samples: {skipped_singular}"
    );
    eprintln!(
        "{}: {checked} poses recalled, {skipped_singular} near-singular skipped, worst residual {worst:.1e}·L",
        robot.name()
    );
}

#[test]
fn seed_round_trip() {
    round_trip(models::seed(), n_poses(100_000), 1);
}

#[test]
fn puma_round_trip() {
    round_trip(models::puma560(), n_poses(100_000), 2);
}

#[test]
fn irb2400_round_trip() {
    round_trip(models::irb2400(), n_poses(100_000), 3);
}

#[test]
fn with_base_and_tool() {
    let mut spec = models::irb2400();
    spec.base = Frame::rot_z(0.7) * Frame::translation(0.3, -0.2, 0.1) * Frame::rot_x(0.2);
    spec.tool = Frame::translation(0.01, 0.02, 0.15) * Frame::rot_x(-0.4);
    round_trip(spec, n_poses(5_000), 4);
}

/// Random spherical-wrist arms of every arm case, both conventions, mm and m scales.
#[test]
fn random_spherical_arms() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut cases = std::collections::HashMap::new();
    for trial in 0..60 {
        let scale = if trial % 2 == 0 { 1.0 } else { 1000.0 };
        let mut alpha = [0.0; 6];
        let mut a = [0.0; 6];
        let mut d = [0.0; 6];
        for i in 0..6 {
            alpha[i] = rng.random_range(-PI..PI);
            a[i] = rng.random_range(-1.0..1.0) * scale;
            d[i] = rng.random_range(-1.0..1.0) * scale;
        }
        // Spherical wrist, then force one of the arm cases.
        a[4] = 0.0;
        a[5] = 0.0;
        d[4] = 0.0;
        match trial % 4 {
            0 => alpha[2] = if rng.random_bool(0.5) { 0.0 } else { PI },
            1 => a[1] = 0.0,
            2 => alpha[1] = 0.0,
            _ => {}
        }
        let mut spec = RobotSpec::new(sixr_core::Convention::Modified, alpha, a, d);
        for i in 0..6 {
            spec.offset[i] = rng.random_range(-1.0..1.0);
        }
        let robot = Robot::new(spec.clone()).unwrap();
        let case = IkModel::new(&robot)
            .geometry()
            .spherical
            .expect("spherical");
        *cases.entry(case.name()).or_insert(0) += 1;
        round_trip(spec, n_poses(20_000) / 50, 100 + trial);
    }
    assert_eq!(cases.len(), 4, "{cases:?}");
}

#[test]
fn paper_experiment_is_recovered_exactly() {
    let robot = Robot::new(models::seed()).unwrap();
    let d = PI / 180.0;
    let q = [0.0, 0.0, 30.0 * d, 30.0 * d, 30.0 * d, 0.0];
    let target = forward(&robot, &q);
    let model = IkModel::new(&robot);
    let solver = Solver::new(&model, SolverKind::Spherical).unwrap();
    let sol = solver.solve(&target, None, &IkOptions::default());
    let (k, best) = sol
        .valid()
        .map(|(k, s)| (k, angle_dist(s, &q)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap();
    assert!(best < 1e-12, "closest solution {best:e} rad away");
    assert!(sol.residual[k] < 1e-9, "residual {} mm", sol.residual[k]);
    // The paper's answer (1, 0, 30.004, 16.3524, 35.9501, 1.1968)° is ~50 mm off.
    let paper = [
        1.0 * d,
        0.0,
        30.004 * d,
        16.3524 * d,
        35.9501 * d,
        1.1968 * d,
    ];
    let r_paper = polish::residual(&robot, &target, &paper);
    assert!(r_paper > 10.0, "paper residual {r_paper}");
}

#[test]
fn wrist_singular_pose_gives_representatives_not_nan() {
    let robot = Robot::new(models::puma560()).unwrap();
    let q = [0.3, -0.5, 0.4, 0.7, 0.0, -0.2]; // θ5 = 0: only θ4 + θ6 is determined
    let target = forward(&robot, &q);
    let model = IkModel::new(&robot);
    let solver = Solver::new(&model, SolverKind::Spherical).unwrap();
    let sol = solver.solve(&target, None, &IkOptions::default());
    assert_eq!(sol.status, Status::Singular);
    assert!(sol.count() >= 2);
    for (k, qs) in sol.valid() {
        assert!(qs.iter().all(|x| x.is_finite()));
        assert!(polish::residual(&robot, &target, qs) <= 1e-10 * robot.scale());
        let _ = k;
    }
    // The generating configuration's arm part and θ4 + θ6 are recovered.
    let found = sol.valid().any(|(k, s)| {
        sol.flags[k] & flags::SINGULAR != 0
            && (0..3).all(|i| wrap(s[i] - q[i]).abs() < 1e-9)
            && wrap(s[3] + s[5] - q[3] - q[5]).abs() < 1e-9
    });
    assert!(found);
}

#[test]
fn unreachable_and_approximate() {
    let robot = Robot::new(models::seed()).unwrap();
    let model = IkModel::new(&robot);
    let solver = Solver::new(&model, SolverKind::Spherical).unwrap();
    let mut target = forward(&robot, &[0.2, 0.3, 0.1, 0.0, 0.5, 0.0]);
    target.pos *= 3.0; // far outside the reach
    let sol = solver.solve(&target, None, &IkOptions::default());
    assert_eq!(sol.status, Status::Unreachable);
    assert_eq!(sol.count(), 0);
    assert!(sol.q.iter().flatten().all(|x| x.is_nan()));
    let opts = IkOptions {
        approximate: true,
        ..IkOptions::default()
    };
    let sol = solver.solve(&target, None, &opts);
    assert_eq!(sol.status, Status::Approximate);
    assert!(sol.count() > 0);
    // The deviation is the distance beyond reach, not zero and not absurd.
    let dev = sol
        .valid()
        .map(|(k, _)| sol.residual[k])
        .fold(f64::INFINITY, f64::min);
    let reach_gap = target.pos.norm() - robot.scale();
    assert!(
        dev > 0.0 && dev < 2.0 * target.pos.norm(),
        "deviation {dev}, gap {reach_gap}"
    );
}

/// A reference changes only the free joints of singular slots: every other slot is
/// bit-identical with and without it; at a wrist-singular pose (θ5 = 0)
/// the singular slots take θ4 from the reference.
#[test]
fn reference_sets_only_the_free_joints() {
    let robot = Robot::new(models::puma560()).unwrap();
    let model = IkModel::new(&robot);
    let solver = Solver::new(&model, SolverKind::Spherical).unwrap();
    let opts = IkOptions::default();
    let r = [0.25, -0.35, 0.45, -0.55, 0.65, -0.75];
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for _ in 0..500 {
        let q = sample(&mut rng, &robot);
        let target = forward(&robot, &q);
        let a = solver.solve(&target, None, &opts);
        let b = solver.solve(&target, Some(&r), &opts);
        assert_eq!(a.flags, b.flags);
        for k in (0..8).filter(|&k| a.flags[k] & flags::SINGULAR == 0) {
            for j in 0..6 {
                assert_eq!(
                    a.q[k][j].to_bits(),
                    b.q[k][j].to_bits(),
                    "slot {k} joint {j}"
                );
            }
        }
    }
    // θ5 = 0: θ4 from the reference in every singular slot, θ4 + θ6 as generated.
    let q = [0.3, -0.5, 0.4, 0.7, 0.0, -0.2];
    let target = forward(&robot, &q);
    let sol = solver.solve(&target, Some(&r), &opts);
    let mut hits = 0;
    for (k, s) in sol.valid() {
        assert!(polish::residual(&robot, &target, s) <= 1e-10 * robot.scale());
        if sol.flags[k] & flags::SINGULAR != 0 && wrap(s[4]).abs() < 1e-9 {
            assert!(
                wrap(s[3] - r[3]).abs() < 1e-9,
                "slot {k}: θ4 {} not from q_ref",
                s[3]
            );
            hits += 1;
        }
    }
    assert!(hits >= 1, "no wrist-singular slot");
}

/// Issue 16 §1a: near θ5 = 0 (below 1.5e-8 `cos θ5` rounds to 1), |sin θ5| comes from
/// M's third column: the generating q (FK made the target) comes back in its own
/// branch, with its wrist flip beside it, and not as a representative.
#[test]
fn near_wrist_singular_poses_keep_their_branch() {
    for spec in [models::puma560(), models::irb2400()] {
        let robot = Robot::new(spec).unwrap();
        let model = IkModel::new(&robot);
        let solver = Solver::new(&model, SolverKind::Spherical).unwrap();
        let opts = IkOptions::default();
        for t5 in [1e-8, -3e-9, 1e-9, 2e-8, 1e-7] {
            let q = [0.274, -0.46, -0.918, -0.967, t5, 0.826];
            let target = forward(&robot, &q);
            let sol = solver.solve(&target, None, &opts);
            for (_, s) in sol.valid() {
                assert!(polish::residual(&robot, &target, s) <= 1e-10 * robot.scale());
            }
            let near =
                |s: &[f64; 6], want: &[f64; 6]| (0..6).all(|j| wrap(s[j] - want[j]).abs() < 1e-6);
            // The flip of q: θ4 + π, −θ5, θ6 + π.
            let flip = [q[0], q[1], q[2], q[3] + PI, -t5, q[5] + PI];
            assert!(
                sol.valid().any(|(_, s)| near(s, &q)),
                "θ5 {t5}: q missing: {sol:?}"
            );
            assert!(
                sol.valid().any(|(_, s)| near(s, &flip)),
                "θ5 {t5}: flip missing"
            );
            assert!(sol.status == Status::Ok || sol.status == Status::Singular);
        }
    }
}

/// Issue 16 §6: the spherical solver solves the arm normalised by a power of two, so
/// lengths ×1e80 (squares overflow) and ×1e-100 (squares underflow) are solved like
/// the unscaled arm: the generating q (FK made the target) comes back.
#[test]
fn extreme_length_scales_are_solved() {
    let q = [0.3, -0.6, 0.9, 1.2, -0.7, 0.4];
    for k in [1e80, 1e-100, 1.0] {
        let mut spec = models::puma560();
        spec.a = spec.a.map(|x| x * k);
        spec.d = spec.d.map(|x| x * k);
        let robot = Robot::new(spec).unwrap();
        let model = IkModel::new(&robot);
        let solver = Solver::new(&model, SolverKind::Spherical).unwrap();
        let target = forward(&robot, &q);
        let sol = solver.solve(&target, None, &IkOptions::default());
        assert_eq!(sol.count(), 8, "scale {k}");
        assert!(
            sol.valid()
                .any(|(_, s)| (0..6).all(|j| wrap(s[j] - q[j]).abs() < 1e-9)),
            "scale {k}: {sol:?}"
        );
    }
}
