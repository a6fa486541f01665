#![allow(clippy::unwrap_used, clippy::expect_used)]
// The robot file's truncated values of π/2 and π are the point of these arms.
#![allow(clippy::approx_constant)]
//! Round-off arms (issue 17): arms that are special only to rounding — the Kinova
//! Jaco URDF of example-robot-data converted to DH (wrist offsets 2e-14 … 5e-13 m,
//! sin α2 ≈ 2.1e-13; the values below are `sixr.Robot.from_urdf(kinova.urdf)`'s,
//! written out), a spherical-wrist arm and a UR5 with round-off of the same size —
//! are solved by their closed form, which leaves residuals up to four times the
//! arm's deviation from its snapped geometry unpolished (`closed::deviation`).
//!
//! Every pose: every valid slot FKs back to the pose (≤ 1e-10·L, re-measured, equal
//! to the reported residual) and within the polish floor's cap (1e-11·L); the
//! generating q comes back away from singular sets (within 4e-12 / σ_min(J̃): an
//! unpolished slot is off by its residual over σ_min); the batch (four-pose kernels)
//! gives the per-pose solver's results bit for bit; and on a subset the solution set
//! equals the general eigenvalue solver's (an independent solver), both ways.
//! `SIXR_TEST_N` sets the poses per arm.

mod common;
use common::general::{assert_same_set, valid_q};
use common::{angle_dist, assert_sound, conditioning, n_poses, sample};

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use sixr_core::batch::{ik_batch, IkBuffers};
use sixr_core::fk::forward;
use sixr_core::ik::{IkModel, IkOptions, Solver, SolverKind};
use sixr_core::{models, Convention, Frame, Robot, RobotSpec};
use std::f64::consts::PI;

/// The Kinova Jaco (j2n6s300) of example-robot-data's `kinova.urdf`, as
/// `Robot.from_urdf` converts it (modified DH, metres; base and tool without their
/// 1e-13 round-off, which the solvers remove exactly).
fn jaco() -> RobotSpec {
    let mut s = RobotSpec::new(
        Convention::Modified,
        [
            0.0,
            -1.57079632679,
            3.1415926535895866,
            1.57079632679,
            1.57079632679,
            1.57079632679,
        ],
        [
            0.0,
            0.0,
            0.41,
            4.287443010394744e-14,
            0.0,
            2.1457897362684756e-14,
        ],
        [
            -0.27549999999999214,
            0.0,
            -0.009799999998984937,
            -0.31105000000000005,
            5.080207088337119e-13,
            -0.10375,
        ],
    );
    s.offset = [
        -1.5707963267897933,
        -1.5707963267948966,
        1.5707963267951035,
        2.068231071102134e-13,
        2.0682310711021447e-13,
        0.0,
    ];
    s.base = Frame::rot_x(PI);
    s.tool = Frame::rot_z(PI);
    s.name = "jaco".into();
    s
}

/// A shoulder-intersecting spherical-wrist arm (modified DH) whose a1 and wrist
/// offsets are round-off (1e-13 … 4e-13 of its 1.5 m).
fn roundoff_shoulder() -> RobotSpec {
    let h = PI / 2.0;
    let mut s = RobotSpec::new(
        Convention::Modified,
        [0.0, -h, 0.4, h, -h, h],
        [0.0, 2e-13, 0.55, 0.08, -3e-13, 1e-13],
        [0.35, 0.12, -0.03, 0.45, 4e-13, 0.09],
    );
    s.offset = [0.1, -0.2, 0.3, 0.0, 0.5, -1.0];
    s.name = "round-off shoulder".into();
    s
}

/// The UR5 with its parallel axes 2, 3, 4 off by round-off (3e-14, 2e-14 rad).
fn roundoff_ur5() -> RobotSpec {
    let mut s = models::ur5();
    s.alpha[1] = 3e-14;
    s.alpha[2] = -2e-14;
    s.name = "round-off ur5".into();
    s
}

fn check_arm(spec: RobotSpec, kind: SolverKind, n: usize, seed: u64) {
    let robot = Robot::new(spec).unwrap();
    let model = IkModel::new(&robot);
    assert_eq!(model.auto_solver(), kind, "{}", robot.name());
    let solver = Solver::new(&model, kind).unwrap();
    let general = Solver::new(&model, SolverKind::General).unwrap();
    let opts = IkOptions::default();
    let l = robot.scale();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut recalled, mut compared, mut worst) = (0usize, 0usize, 0.0f64);
    let mut rows = Vec::with_capacity(16 * n);
    let mut sols = Vec::with_capacity(n);
    for i in 0..n {
        let q = sample(&mut rng, &robot);
        let target = forward(&robot, &q);
        let sol = solver.solve(&target, None, &opts);
        let what = format!("{} q {q:?}", robot.name());
        worst = worst.max(assert_sound(&robot, &target, &sol, 8, &what));
        let cond = conditioning(&robot, &q);
        if cond >= 1e-6 {
            let best = sol
                .valid()
                .map(|(_, s)| angle_dist(s, &q))
                .fold(f64::INFINITY, f64::min);
            // Unpolished, a slot is off its exact solution by its residual (≤ the
            // floor, ≤ 2.7e-12·L on these arms) over σ_min(J̃) ≥ cond (σ_max ≥ 1: the
            // rotation rows are unit axes).
            assert!(
                best * cond <= 4e-12 + 1e-12 * cond,
                "{what}: generating q not found ({best:e}, cond {cond:e})"
            );
            recalled += 1;
            // The general eigenvalue solver (an independent solver) on a subset.
            if i % 25 == 0 {
                let g = general.solve(&target, None, &opts);
                let (got, want) = (valid_q(&sol), valid_q(&g));
                assert_same_set(&robot, &target, &got, &want, true, &what);
                compared += 1;
            }
        }
        rows.extend_from_slice(&target.to_row_major());
        sols.push(sol);
    }
    // Unpolished slots are still far inside the acceptance: at most the floor's cap.
    assert!(
        worst <= 1e-11,
        "{}: worst residual {worst:e}·L",
        robot.name()
    );
    assert!(
        recalled > n * 8 / 10,
        "{}: {recalled} recalled",
        robot.name()
    );
    assert!(compared >= n / 40, "{}: {compared} compared", robot.name());
    // The batch path (four-pose kernels on regular groups) equals the per-pose
    // solver bit for bit.
    let (mut q, mut res) = (vec![0.0; 48 * n], vec![0.0; 8 * n]);
    let (mut fl, mut st) = (vec![0u8; 8 * n], vec![0u8; n]);
    let out = IkBuffers {
        q: &mut q,
        residual: &mut res,
        flags: &mut fl,
        status: &mut st,
    };
    ik_batch(&model, kind, &rows, None, &opts, out).unwrap();
    for (i, sol) in sols.iter().enumerate() {
        assert_eq!(st[i], sol.status as u8, "{} row {i}", robot.name());
        for s in 0..8 {
            assert_eq!(fl[8 * i + s], sol.flags[s], "row {i} slot {s}");
            assert_eq!(res[8 * i + s].to_bits(), sol.residual[s].to_bits());
            for j in 0..6 {
                assert_eq!(q[48 * i + 6 * s + j].to_bits(), sol.q[s][j].to_bits());
            }
        }
    }
    eprintln!(
        "{}: {n} poses, {recalled} recalled, {compared} compared with the general \
         solver, worst residual {worst:.1e}·L (L = {l})",
        robot.name()
    );
}

#[test]
fn jaco_file_arm() {
    check_arm(jaco(), SolverKind::Spherical, n_poses(2_000), 21);
}

#[test]
fn roundoff_shoulder_intersecting_arm() {
    check_arm(
        roundoff_shoulder(),
        SolverKind::Spherical,
        n_poses(2_000),
        22,
    );
}

#[test]
fn roundoff_ur5_arm() {
    check_arm(roundoff_ur5(), SolverKind::Parallel, n_poses(2_000), 23);
}
