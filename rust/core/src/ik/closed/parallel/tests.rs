//! Unit tests of the parallel solver's equations and lane-wise checks.

use super::*;
use crate::fk::forward;
use crate::ik::polish;
use std::f64::consts::PI;

fn angle(t: Cs) -> f64 {
    t.s.atan2(t.c)
}

#[test]
fn trig_solve_roots_and_edge_cases() {
    let zero = Cs::of(0.0);
    // 2 cos θ + 0 sin θ = 1: θ = ±π/3.
    let t = trig_solve(2.0, 0.0, 1.0, 1.0, 0.0, zero, false).unwrap();
    assert!((angle(t.roots[0]) - PI / 3.0).abs() < 1e-15);
    assert!((angle(t.roots[1]) + PI / 3.0).abs() < 1e-15);
    assert!(!t.free && !t.clamped);
    // Random equations: the roots solve them and are unit vectors.
    for (a, b, c) in [(0.3, -1.2, 0.5), (-2.0, 0.1, -1.9), (1e-3, 1e-3, 1e-3)] {
        let t = trig_solve(a, b, c, 1.0, 0.0, zero, false).unwrap();
        for r in t.roots {
            assert!((a * r.c + b * r.s - c).abs() < 1e-15);
            assert!((r.c * r.c + r.s * r.s - 1.0).abs() < 1e-15);
        }
    }
    // Out of range: none, or clamped in approximate mode.
    assert!(trig_solve(1.0, 1.0, 2.0, 1.0, 0.0, zero, false).is_none());
    let t = trig_solve(1.0, 1.0, 2.0, 1.0, 0.0, zero, true).unwrap();
    assert!(t.clamped && (angle(t.roots[0]) - PI / 4.0).abs() < 1e-15);
    // Tangent: one double root.
    let t = trig_solve(0.0, 3.0, 3.0, 1.0, 0.0, zero, false).unwrap();
    assert!(!t.free && t.roots[0] == t.roots[1]);
    // 0 = 0: every θ; the fallback, free.
    let fb = Cs::of(0.7);
    let t = trig_solve(0.0, 0.0, 0.0, 1.0, 0.0, fb, false).unwrap();
    assert!(t.free && !t.clamped && t.roots == [fb, fb]);
    // (≈ 0) cos + (≈ 0) sin = 1: none, or the fallback (clamped) when approximate.
    assert!(trig_solve(1e-12, 0.0, 1.0, 1.0, 0.0, fb, false).is_none());
    assert!(
        trig_solve(1e-12, 0.0, 1.0, 1.0, 0.0, fb, true)
            .unwrap()
            .clamped
    );
}

/// The lane-wise check equals FK + the full 6×6 determinant (polish's), for the
/// UR5 and random parallel arms with base and tool, α2, α3 ∈ {0, π}.
#[test]
fn lane_checks_match_fk_residual_and_full_determinant() {
    let mut next = crate::ik::test_uniform(0x2545_F491_4F6C_DD1D);
    let mut specs = vec![crate::models::ur5()];
    for k in 0..6 {
        let mut alpha = [0.0; 6];
        let mut a = [0.0; 6];
        let mut d = [0.0; 6];
        for i in 0..6 {
            alpha[i] = 3.0 * next();
            a[i] = next();
            d[i] = next();
        }
        alpha[2] = if k % 2 == 0 { 0.0 } else { PI };
        alpha[3] = if k % 3 == 0 { PI } else { 0.0 };
        let mut spec = crate::RobotSpec::new(crate::Convention::Modified, alpha, a, d);
        spec.base = Frame::rot_z(next()) * Frame::translation(next(), next(), 0.3);
        spec.tool = Frame::translation(0.1, next(), 0.2) * Frame::rot_x(next());
        specs.push(spec);
    }
    for spec in specs {
        let robot = Robot::new(spec).unwrap();
        let links = *robot.links();
        let model = crate::ik::IkModel::new(&robot);
        let arm = model.parallel_arm().unwrap();
        for _ in 0..50 {
            let mut cth = [[0.0; 8]; 6];
            let mut sth = [[0.0; 8]; 6];
            let mut qs = [[0.0; 6]; 8];
            for l in 0..8 {
                for j in 0..6 {
                    qs[l][j] = 3.0 * next();
                    let (s, c) = (qs[l][j] + links[j].offset).sin_cos();
                    cth[j][l] = c;
                    sth[j][l] = s;
                }
            }
            let target = forward(&robot, &qs[0]);
            let mut ch = LaneCandidates::none();
            ch.present = [true; 8];
            check_lanes(
                &robot,
                &links,
                &cth,
                &sth,
                &target,
                arm.c3,
                &[false; 8],
                &mut ch,
            );
            for l in 0..8 {
                let (res, det) = polish::residual_and_det(&robot, &target, &qs[l]);
                assert!(
                    (ch.residual[l] - res).abs() <= 1e-12 * (1.0 + res),
                    "{} {}",
                    ch.residual[l],
                    res
                );
                assert!(
                    (ch.det[l] - det).abs() <= 1e-12,
                    "lane {l}: det {} vs {det}",
                    ch.det[l]
                );
            }
        }
    }
}

/// Lengths ×1e80 and ×1e-100 (issue 16 item 6): the solver's equations are
/// homogeneous in the lengths (θ1's and the elbow's in L and L², the quartic's
/// dimensionless) and its tolerances relative to the arm's scale, so the same poses
/// come back at both extremes as at ×1, for the UR5 and an a5 ≠ 0 arm. Expected:
/// the generating q (1e-6, as the Python scale cases), every slot checked by FK.
#[test]
fn lengths_at_both_extremes_keep_every_generating_q() {
    use crate::ik::solutions::IkOptions;
    use crate::ik::wrap::wrap;
    use crate::ik::{IkModel, Solver, SolverKind};
    let mut next = crate::ik::test_uniform(0x3C6E_F372_FE94_F82B);
    for base in [crate::models::ur5(), super::wrist_tests::a5_spec()] {
        let qs: Vec<[f64; 6]> = (0..200)
            .map(|_| std::array::from_fn(|_| 3.0 * next()))
            .collect();
        let mut lost_at_1 = Vec::new();
        for k in [1.0, 1e80, 1e-100] {
            let mut spec = base.clone();
            spec.a = spec.a.map(|x| x * k);
            spec.d = spec.d.map(|x| x * k);
            let robot = Robot::new(spec).unwrap();
            let model = IkModel::new(&robot);
            let Ok(solver) = Solver::new(&model, SolverKind::Parallel) else {
                panic!("×{k:e}: not a parallel arm");
            };
            let mut lost = Vec::new();
            for (i, q) in qs.iter().enumerate() {
                let target = forward(&robot, q);
                let sol = solver.solve(&target, None, &IkOptions::default());
                let mut hit = false;
                for (_, s) in sol.valid() {
                    let (res, _) = polish::residual_and_det(&robot, &target, s);
                    assert!(res <= 1e-10 * robot.scale(), "×{k:e}: residual {res:e}");
                    hit |= (0..6).all(|j| wrap(s[j] - q[j]).abs() <= 1e-6);
                }
                if !hit {
                    lost.push(i);
                }
            }
            if k == 1.0 {
                assert!(
                    lost.len() <= 2,
                    "×1: {} of 200 generating q lost",
                    lost.len()
                );
                lost_at_1 = lost;
            } else {
                assert_eq!(lost, lost_at_1, "×{k:e}: generating q lost");
            }
        }
    }
}

/// The second elbow of each pair takes frames 4 on from the first (`check_lanes`,
/// `share`): its residual and det J̃ still equal FK and the full 6×6 determinant of
/// its own joint vector (polish's, computed from scratch), on the UR5 and the random
/// arms above, at random poses (every present slot, elbow pairs as the solver makes
/// them).
#[test]
fn second_elbows_check_equals_their_own_fk_and_determinant() {
    let mut next = crate::ik::test_uniform(0x6A09_E667_F3BC_C908);
    let mut specs = vec![crate::models::ur5()];
    for k in 0..6 {
        let mut alpha: [f64; 6] = std::array::from_fn(|_| 3.0 * next());
        let a: [f64; 6] = std::array::from_fn(|i| if i == 5 { 0.0 } else { next() });
        let d: [f64; 6] = std::array::from_fn(|_| next());
        alpha[2] = if k % 2 == 0 { 0.0 } else { PI };
        alpha[3] = if k % 3 == 0 { PI } else { 0.0 };
        let mut spec = crate::RobotSpec::new(crate::Convention::Modified, alpha, a, d);
        spec.base = Frame::rot_z(next()) * Frame::translation(next(), next(), 0.3);
        spec.tool = Frame::translation(0.1, next(), 0.2) * Frame::rot_x(next());
        specs.push(spec);
    }
    let mut shared = 0;
    for spec in specs {
        let robot = Robot::new(spec).unwrap();
        let links = *robot.links();
        let model = crate::ik::IkModel::new(&robot);
        let arm = model.parallel_arm().unwrap();
        assert!(!arm.is_quartic());
        for _ in 0..100 {
            let q: Joints = std::array::from_fn(|_| 3.0 * next());
            let target = forward(&robot, &q);
            let flange = crate::ik::pose::flange_target(&robot, &target);
            let mut c = LaneCandidates::none();
            arm.solve_impl(&robot, &target, &flange, None, false, &mut c);
            for l in 0..8 {
                if !c.present[l] {
                    continue;
                }
                shared += usize::from(l % 2 == 1 && !c.free[l]);
                let ql: Joints = std::array::from_fn(|j| c.theta[j][l] - links[j].offset);
                let (res, det) = polish::residual_and_det(&robot, &target, &ql);
                assert!(
                    (c.residual[l] - res).abs() <= 1e-12 * (1.0 + res),
                    "lane {l}: residual {:e} vs {res:e}",
                    c.residual[l]
                );
                assert!(
                    (c.det[l] - det).abs() <= 1e-12,
                    "lane {l}: det {} vs {det}",
                    c.det[l]
                );
            }
        }
    }
    assert!(shared > 1000, "only {shared} second elbows");
}
