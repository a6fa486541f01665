#![allow(clippy::unwrap_used, clippy::expect_used)]
//! Round trips of the three-parallel-axes closed form (UR type): random q → FK → IK.
//!
//! Soundness: every valid slot FKs back to the pose (residual ≤ 1e-10·L, re-measured
//! here). Completeness: the generating q is among the valid slots (modulo 2π) for
//! every pose away from singular sets, and every solution that Newton finds from
//! random starts (an independent method) is among them too. `SIXR_TEST_N` sets the
//! poses per robot.

mod common;
use common::parallel::{random_parallel_arm, solve, ur10, ur3, ur5e};
use common::{angle_dist, assert_sound, conditioning, n_poses, sample};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sixr_core::batch::{ik_batch, IkBuffers};
use sixr_core::fk::forward;
use sixr_core::ik::IkModel;
use sixr_core::ik::{flags, polish, wrap, IkOptions, Solutions, Solver, SolverKind, Status};
use sixr_core::{models, Convention, Frame, Joints, Robot, RobotSpec};
use std::f64::consts::PI;

fn round_trip(spec: RobotSpec, n: usize, seed: u64) {
    let robot = Robot::new(spec).unwrap();
    assert!(
        IkModel::new(&robot).geometry().parallel,
        "{} not classified parallel",
        robot.name()
    );
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut checked, mut skipped, mut worst, mut total) = (0usize, 0usize, 0.0f64, 0usize);
    for _ in 0..n {
        let q = sample(&mut rng, &robot);
        let target = forward(&robot, &q);
        let sol = solve(&robot, &target, None);
        let what = format!("{} q {q:?}", robot.name());
        worst = worst.max(assert_sound(&robot, &target, &sol, 8, &what));
        total += sol.count();
        let cond = conditioning(&robot, &q);
        if cond < 1e-6 {
            skipped += 1;
            continue;
        }
        checked += 1;
        let best = sol
            .valid()
            .map(|(_, s)| angle_dist(s, &q))
            .fold(f64::INFINITY, f64::min);
        assert!(
            best < 1e-7,
            "{what}: generating q not found (closest {best:e}, cond {cond:e}, status {:?}, count {})",
            sol.status,
            sol.count()
        );
    }
    assert!(checked > n * 8 / 10, "too many singular samples: {skipped}");
    eprintln!(
        "{}: {checked} poses recalled, {skipped} near-singular skipped, {:.2} solutions/pose, \
         worst residual {worst:.1e}·L",
        robot.name(),
        total as f64 / n as f64
    );
}

#[test]
fn ur5_round_trip() {
    round_trip(models::ur5(), n_poses(20_000), 1);
}

#[test]
fn ur3_ur10_ur5e_round_trip() {
    round_trip(ur3(), n_poses(20_000) / 2, 2);
    round_trip(ur10(), n_poses(20_000) / 2, 3);
    round_trip(ur5e(), n_poses(20_000) / 2, 4);
}

#[test]
fn ur5_in_millimetres_with_base_and_tool() {
    let mut spec = models::ur5();
    spec.a = spec.a.map(|x| x * 1000.0);
    spec.d = spec.d.map(|x| x * 1000.0);
    spec.base = Frame::rot_z(0.7) * Frame::translation(300.0, -200.0, 100.0) * Frame::rot_x(0.2);
    spec.tool = Frame::translation(10.0, 20.0, 150.0) * Frame::rot_x(-0.4) * Frame::rot_z(1.1);
    spec.offset = [0.1, -0.2, 0.3, -0.4, 0.5, -0.6];
    round_trip(spec, n_poses(20_000) / 2, 5);
}

#[test]
fn random_parallel_arms_round_trip() {
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    let (mut quartic, mut quadratic) = (0, 0);
    for trial in 0..48 {
        let spec = random_parallel_arm(&mut rng, trial);
        let robot = Robot::new(spec.clone()).unwrap();
        match IkModel::new(&robot).parallel_arm().map(|p| p.is_quartic()) {
            Some(true) => quartic += 1,
            Some(false) => quadratic += 1,
            None => panic!("{} not parallel", robot.name()),
        }
        round_trip(spec, n_poses(20_000) / 40, 100 + trial);
    }
    assert!(
        quartic >= 10 && quadratic >= 20,
        "{quartic} quartic, {quadratic} quadratic"
    );
}

/// Completeness against an independent method: every solution Newton's method
/// reaches from random starts is among the valid slots.
#[test]
fn newton_from_random_starts_finds_nothing_new() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut specs = vec![models::ur5(), ur10()];
    for trial in 0..6 {
        specs.push(random_parallel_arm(&mut rng, 200 + trial));
    }
    let mut found_total = 0;
    for spec in specs {
        let robot = Robot::new(spec).unwrap();
        let l = robot.scale();
        for _ in 0..n_poses(20_000) / 500 {
            let q = sample(&mut rng, &robot);
            if conditioning(&robot, &q) < 1e-6 {
                continue;
            }
            let target = forward(&robot, &q);
            let sol = solve(&robot, &target, None);
            for _ in 0..40 {
                let mut qn = sample(&mut rng, &robot);
                let r = polish::newton(&robot, &target, &mut qn, 40, 1e-13 * l);
                if r > 1e-11 * l || conditioning(&robot, &qn) < 1e-6 {
                    continue;
                }
                found_total += 1;
                let qn = qn.map(wrap);
                let best = sol
                    .valid()
                    .map(|(_, s)| angle_dist(s, &qn))
                    .fold(f64::INFINITY, f64::min);
                assert!(
                    best < 1e-6,
                    "{}: Newton solution {qn:?} of the pose of {q:?} is missing (closest {best:e})",
                    robot.name()
                );
            }
        }
    }
    assert!(
        found_total > 100,
        "Newton converged only {found_total} times"
    );
}

/// An arm that has both three parallel axes (2, 3, 4) and a spherical wrist
/// (a4 = a5 = d5 = 0): the two closed forms must return the same solution set.
#[test]
fn agrees_with_the_spherical_solver_where_both_apply() {
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    for trial in 0..8 {
        let h = PI / 2.0;
        let mut spec = RobotSpec::new(
            Convention::Modified,
            [0.0, h, 0.0, 0.0, -h, h],
            [0.0, 0.1, 0.5, 0.4, 0.0, 0.0],
            [0.3, 0.1, -0.05, 0.12, 0.0, 0.09],
        );
        if trial > 0 {
            spec.alpha[1] = rng.random_range(0.3..2.8);
            spec.alpha[4] = rng.random_range(0.3..2.8);
            spec.alpha[5] = -rng.random_range(0.3..2.8);
            spec.alpha[2] = if trial % 2 == 0 { PI } else { 0.0 };
            for i in [0, 1, 2, 3, 5] {
                spec.d[i] = rng.random_range(-0.3..0.3);
            }
        }
        let robot = Robot::new(spec).unwrap();
        assert!(
            IkModel::new(&robot).geometry().parallel
                && IkModel::new(&robot).geometry().spherical.is_some()
        );
        let model = IkModel::new(&robot);
        let sph = Solver::new(&model, SolverKind::Spherical).unwrap();
        let mut compared = 0;
        for _ in 0..200 {
            let q = sample(&mut rng, &robot);
            if conditioning(&robot, &q) < 1e-5 {
                continue;
            }
            let target = forward(&robot, &q);
            let a = solve(&robot, &target, None);
            let b = sph.solve(&target, None, &IkOptions::default());
            assert_eq!(a.count(), b.count(), "counts differ for {q:?}");
            for (_, qa) in a.valid() {
                let best = b
                    .valid()
                    .map(|(_, qb)| angle_dist(qa, qb))
                    .fold(f64::INFINITY, f64::min);
                assert!(
                    best < 1e-8,
                    "parallel solution {qa:?} not in the spherical set"
                );
            }
            compared += 1;
        }
        assert!(compared > 150);
    }
}

/// Slot meaning on the UR5 (no offsets, so θ = q): 4·b1 + 2·b5 + b3 with b5 = 0 for
/// sin θ5 ≥ 0 and b3 = 0 for θ3 ≥ 0; and a smooth path away from singular sets stays
/// in one slot.
#[test]
fn ur5_slots_are_branches() {
    let robot = Robot::new(models::ur5()).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    for _ in 0..2000 {
        let q = sample(&mut rng, &robot);
        let sol = solve(&robot, &forward(&robot, &q), None);
        for (k, s) in sol.valid() {
            if sol.flags[k] & flags::SINGULAR != 0 {
                continue;
            }
            assert_eq!(s[4] < 0.0, k & 2 != 0, "slot {k}: θ5 = {}", s[4]);
            assert_eq!(s[2] < 0.0, k & 1 != 0, "slot {k}: θ3 = {}", s[2]);
        }
    }
    // Follow the generating configuration along a path: its slot never changes.
    let q0 = [0.3, -1.1, 1.4, -0.6, 1.2, 0.4];
    let dq = [0.002, 0.001, -0.0015, 0.002, 0.001, -0.003];
    let mut slot = None;
    for step in 0..400 {
        let q: Joints = std::array::from_fn(|i| q0[i] + dq[i] * step as f64);
        let sol = solve(&robot, &forward(&robot, &q), None);
        let (k, d) = sol
            .valid()
            .map(|(k, s)| (k, angle_dist(s, &q)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        assert!(d < 1e-9);
        assert_eq!(
            *slot.get_or_insert(k),
            k,
            "branch changed slot at step {step}"
        );
    }
}

#[test]
fn unreachable_and_approximate() {
    let robot = Robot::new(models::ur5()).unwrap();
    let model = IkModel::new(&robot);
    let solver = Solver::new(&model, SolverKind::Parallel).unwrap();
    let mut target = forward(&robot, &[0.2, -0.9, 0.8, 0.3, 0.5, 0.1]);
    target.pos *= 4.0; // far out of reach
    let sol = solver.solve(&target, None, &IkOptions::default());
    assert_eq!(sol.status, Status::Unreachable);
    assert_eq!(sol.count(), 0);
    assert!(sol.q.iter().flatten().all(|x| x.is_nan()));
    assert!(sol.residual.iter().all(|x| x.is_nan()));
    let opts = IkOptions {
        approximate: true,
        ..IkOptions::default()
    };
    let sol = solver.solve(&target, None, &opts);
    assert_eq!(sol.status, Status::Approximate);
    assert!(sol.count() > 0);
    // The best deviation is at least the distance beyond the reach sphere about the
    // shoulder and not far above it.
    let shoulder = nalgebra::Vector3::new(0.0, 0.0, 0.089159);
    let reach = 0.425 + 0.39225 + 0.10915 + 0.09465 + 0.0823;
    let gap = (target.pos - shoulder).norm() - reach;
    let dev = sol
        .valid()
        .map(|(k, _)| sol.residual[k])
        .fold(f64::INFINITY, f64::min);
    assert!(
        gap > 0.0 && dev >= gap * 0.999 && dev < gap + robot.scale(),
        "dev {dev}, gap {gap}"
    );
    for (k, _) in sol.valid() {
        assert!(sol.flags[k] & flags::APPROXIMATE != 0);
    }
    // max_deviation below the achievable deviation: nothing accepted.
    let strict = IkOptions {
        approximate: true,
        max_deviation: gap * 0.5,
        ..IkOptions::default()
    };
    assert_eq!(solver.solve(&target, None, &strict).count(), 0);
}

#[test]
fn forcing_parallel_on_other_arms_is_an_error_naming_it() {
    for spec in [models::puma560(), models::seed(), models::irb2400()] {
        let robot = Robot::new(spec).unwrap();
        let model = IkModel::new(&robot);
        let e = Solver::new(&model, SolverKind::Parallel).unwrap_err();
        assert!(e.to_string().contains("'parallel'"), "{e}");
    }
    let ur5 = Robot::new(models::ur5()).unwrap();
    let ur5_model = IkModel::new(&ur5);
    assert_eq!(ur5_model.auto_solver(), SolverKind::Parallel);
    assert_eq!(
        Solver::new(&ur5_model, SolverKind::Parallel)
            .unwrap()
            .kind(),
        SolverKind::Parallel
    );
}

#[test]
fn batch_equals_single_and_marks_bad_rows() {
    let robot = Robot::new(models::ur5()).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(10);
    let n = 300;
    let mut poses = vec![0.0; n * 16];
    let mut targets = Vec::new();
    for i in 0..n {
        let t = forward(&robot, &sample(&mut rng, &robot));
        poses[i * 16..i * 16 + 16].copy_from_slice(&t.to_row_major());
        targets.push(t);
    }
    poses[5 * 16 + 3] = f64::NAN;
    poses[77 * 16] = 3.0; // not a rotation
    let k = 8;
    let (mut q, mut res) = (vec![0.0; n * k * 6], vec![0.0; n * k]);
    let (mut fl, mut st) = (vec![0u8; n * k], vec![0u8; n]);
    let bufs = IkBuffers {
        q: &mut q,
        residual: &mut res,
        flags: &mut fl,
        status: &mut st,
    };
    ik_batch(
        &IkModel::new(&robot),
        SolverKind::Parallel,
        &poses,
        None,
        &IkOptions::default(),
        bufs,
    )
    .unwrap();
    for i in 0..n {
        if i == 5 || i == 77 {
            assert_eq!(st[i], Status::Invalid as u8);
            assert!(q[i * k * 6..(i + 1) * k * 6].iter().all(|x| x.is_nan()));
            continue;
        }
        let row: [f64; 16] = poses[i * 16..i * 16 + 16].try_into().unwrap();
        let model = IkModel::new(&robot);
        let sol = Solver::new(&model, SolverKind::Parallel)
            .unwrap()
            .solve_row(&row, None, &IkOptions::default());
        assert_sound(&robot, &targets[i], &sol, 8, "batch row");
        assert_eq!(st[i], sol.status as u8);
        for s in 0..k {
            assert_eq!(fl[i * k + s], sol.flags[s]);
            for j in 0..6 {
                let (a, b) = (q[(i * k + s) * 6 + j], sol.q[s][j]);
                assert!(a == b || (a.is_nan() && b.is_nan()), "row {i} slot {s}");
            }
        }
    }
}

/// Poses out of reach through the shoulder equation (the wrist point inside the
/// cylinder |o_xy| < d4 about axis 1 on a UR) and through the quartic (a5 ≠ 0): empty,
/// or approximations in approximate mode.
#[test]
fn approximate_mode_through_every_clamped_equation() {
    let approx = IkOptions {
        approximate: true,
        ..IkOptions::default()
    };
    // UR5: o = p − d6 z6 at 2 cm from axis 1, inside the d4 = 10.9 cm cylinder.
    let robot = Robot::new(models::ur5()).unwrap();
    let mut target = forward(&robot, &[0.3, -1.2, 1.0, 0.4, 0.9, 0.2]);
    let z6 = target.rot.column(2).into_owned();
    target.pos = nalgebra::Vector3::new(0.02, 0.0, 0.4) + z6 * 0.0823;
    let model = IkModel::new(&robot);
    let solver = Solver::new(&model, SolverKind::Parallel).unwrap();
    let sol = solver.solve(&target, None, &IkOptions::default());
    assert_eq!(sol.status, Status::Unreachable);
    let sol = solver.solve(&target, None, &approx);
    assert_eq!(sol.status, Status::Approximate);
    let dev = sol
        .valid()
        .map(|(k, _)| sol.residual[k])
        .fold(f64::INFINITY, f64::min);
    // At least the distance to the cylinder minus the wrist's own give; well below L.
    assert!(dev > 1e-6 && dev < 0.2, "deviation {dev}");
    // A quartic arm (a5 ≠ 0), far out of reach.
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let spec = random_parallel_arm(&mut rng, 0);
    let robot = Robot::new(spec).unwrap();
    assert!(IkModel::new(&robot).parallel_arm().unwrap().is_quartic());
    let model = IkModel::new(&robot);
    let solver = Solver::new(&model, SolverKind::Parallel).unwrap();
    let mut target = forward(&robot, &[0.3, -1.2, 1.0, 0.4, 0.9, 0.2]);
    target.pos *= 10.0;
    let sol = solver.solve(&target, None, &IkOptions::default());
    assert_eq!(sol.status, Status::Unreachable);
    let sol = solver.solve(&target, None, &approx);
    assert_eq!(sol.status, Status::Approximate);
    assert!(sol.count() > 0);
    let best = sol
        .valid()
        .map(|(k, _)| sol.residual[k])
        .fold(f64::INFINITY, f64::min);
    let gap = target.pos.norm() - 2.0 * robot.scale();
    assert!(
        best >= gap && best < target.pos.norm() + robot.scale(),
        "{best} vs {gap}"
    );
}

/// The cross-check on UR arms: the general eigenvalue solver and this closed
/// form (two independent algorithms) return the same solution sets, both directions,
/// away from singular poses.
#[test]
fn agrees_with_the_general_solver_on_ur_arms() {
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    for spec in [models::ur5(), ur10()] {
        let robot = Robot::new(spec).unwrap();
        let model = IkModel::new(&robot);
        let general = Solver::new(&model, SolverKind::General).unwrap();
        let (mut compared, mut total) = (0, 0usize);
        for _ in 0..n_poses(20_000) / 100 {
            let q = sample(&mut rng, &robot);
            if conditioning(&robot, &q) < 1e-5 {
                continue;
            }
            let target = forward(&robot, &q);
            let a = solve(&robot, &target, None);
            let b = general.solve(&target, None, &IkOptions::default());
            let close = |x: &Joints, sol: &Solutions| {
                sol.valid()
                    .map(|(_, y)| angle_dist(x, y))
                    .fold(f64::INFINITY, f64::min)
            };
            for (_, qb) in b.valid() {
                let d = close(qb, &a);
                assert!(
                    d < 1e-7,
                    "{}: general {qb:?} not in the closed form ({d:e})",
                    robot.name()
                );
            }
            let m = a.valid().filter(|(_, qa)| close(qa, &b) >= 1e-7).count();
            assert!(
                m == 0,
                "{}: general misses {m} closed-form solutions of the pose of {q:?}",
                robot.name()
            );
            total += a.count();
            compared += 1;
        }
        assert!(compared > n_poses(20_000) / 200);
        eprintln!(
            "{}: {compared} poses, {total} closed-form solutions, all found by the general solver",
            robot.name()
        );
    }
}
