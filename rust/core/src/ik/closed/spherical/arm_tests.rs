//! Tests of the position part of the spherical-wrist solver ([`super`]; a file of its
//! own so that arm.rs stays within the line budget), and helpers shared with
//! polar.rs's tests.

use super::*;
use crate::fk::forward;
use crate::ik::{polish, wrap, IkModel, IkOptions, Solver, SolverKind, ACCEPT};
use crate::robot::{Joints, Robot};
use crate::{models, RobotSpec};

/// The robot of `spec` and its IK model (shared with polar.rs's tests).
pub(in crate::ik::closed::spherical) fn solver_of(spec: RobotSpec) -> (Robot, IkModel) {
    let robot = Robot::new(spec).unwrap();
    let model = IkModel::new(&robot);
    (robot, model)
}

/// Largest wrapped difference of `a` and `b` over `joints`.
pub(in crate::ik::closed::spherical) fn far(a: &Joints, b: &Joints, joints: &[usize]) -> f64 {
    joints
        .iter()
        .map(|&j| wrap(a[j] - b[j]).abs())
        .fold(0.0, f64::max)
}

/// Issue 16 §1c on the IRB 2400 (harness family "shoulder: W on axis 1", δ =
/// 1e-10): the wrist centre ~4.7e-11·L from axis 1, so θ1's equation (exact to
/// rounding) fixes θ1 to ~1e-5 rad: it was called free below 1e-10·L and its
/// representative θ1 = 0 left W ~1e-10·L off (q's branch lost). Expected: the
/// generating q with `q_ref = q`, and without a reference a slot within 1e-4 rad
/// of q (θ1's conditioning), every slot exact by FK.
#[test]
fn irb2400_wrist_centre_near_axis_1_keeps_q() {
    let (robot, model) = solver_of(models::irb2400());
    let solver = Solver::new(&model, SolverKind::Spherical).unwrap();
    let opts = IkOptions::default();
    let q: Joints = [
        -0.08449332108859275,
        2.4996158538836744,
        -0.00305655097569457,
        -2.2708726735300178,
        0.9295643882678419,
        -0.7414766929946373,
    ];
    let target = forward(&robot, &q);
    let accept = ACCEPT * robot.scale();
    for q_ref in [Some(&q), None] {
        let sol = solver.solve(&target, q_ref, &opts);
        for (_, qs) in sol.valid() {
            assert!(polish::residual(&robot, &target, qs) <= accept);
        }
        let best = sol
            .valid()
            .map(|(_, qs)| far(qs, &q, &[0, 1, 2, 3, 4, 5]))
            .fold(f64::INFINITY, f64::min);
        let tol = if q_ref.is_some() { 1e-9 } else { 1e-4 };
        assert!(best <= tol, "q_ref {}: q off by {best}", q_ref.is_some());
    }
}

/// Issue 16 on a random shoulder-intersecting arm (harness family "wrist centre
/// on axis 1", δ = 1e-8; base and tool dropped, same failure): W ~1e-8·L from
/// axis 1, where θ1 from the plane angle is determined only to ~ε·L/|r_xy| and
/// came out 4e-8 off q's, so the wrist (polished) 1.2e-5 off with `q_ref = q`.
/// Expected with `q_ref = q`: q within 1e-7 rad (the harness's rule on a
/// numerical continuum), every slot exact by FK.
#[test]
fn shoulder_intersecting_wrist_centre_near_axis_1_takes_the_reference() {
    let mut spec = RobotSpec::new(
        crate::Convention::Modified,
        [
            2.634484359170079,
            -0.44555732675458676,
            1.8801828128029252,
            1.4313418464684209,
            2.0796614813008705,
            -2.0796614813008705,
        ],
        [
            0.41887681102198115,
            0.0,
            0.9579110167781743,
            -0.5632414509525492,
            0.0,
            0.0,
        ],
        [
            -0.5455936469290021,
            -0.15708422088373158,
            0.1491287309629099,
            0.6058947118463724,
            0.0,
            0.686364276269027,
        ],
    );
    spec.offset = [
        -0.16496077877279786,
        0.33980481000364055,
        -0.8930620070257687,
        0.7144744703087288,
        0.23117964443091002,
        -0.6438348114611758,
    ];
    let (robot, model) = solver_of(spec);
    assert_eq!(
        model.spherical_arm().unwrap().case,
        ArmCase::ShoulderIntersecting
    );
    let solver = Solver::new(&model, SolverKind::Spherical).unwrap();
    let accept = ACCEPT * robot.scale();
    let base: Joints = [
        2.0322160363825725,
        1.3621726299058274,
        0.8437383246567792,
        2.104928800727344,
        -0.22973016432185078,
        -0.5968359409270585,
    ];
    for dq in [0.0, 1e-9, -1e-9, 5e-9] {
        let mut q = base;
        q[1] += dq;
        let target = forward(&robot, &q);
        let sol = solver.solve(&target, Some(&q), &IkOptions::default());
        for (_, qs) in sol.valid() {
            assert!(polish::residual(&robot, &target, qs) <= accept);
        }
        let best = sol
            .valid()
            .map(|(_, qs)| far(qs, &q, &[0, 1, 2, 3, 4, 5]))
            .fold(f64::INFINITY, f64::min);
        assert!(best <= 1e-7, "θ2 {dq:e} off: q off by {best:e}");
    }
}

/// θ1's equation near axis 1 (hand values, L = 1 after normalisation of the
/// scale 1): `R = 5e-11` is above the rounding (64 ε) but below FREE_TOL: a
/// representative satisfying the equation within the budget is taken (free);
/// one that does not gets the computed roots, which satisfy it to rounding;
/// below the rounding the equation is noise (free).
#[test]
fn theta1_near_axis_1_is_free_only_for_a_representative_the_pose_allows() {
    let (_, model) = solver_of(models::irb2400());
    let arm = model.spherical_arm().unwrap();
    let l = arm.scale;
    let (a, b, c) = (3e-11 * l, 4e-11 * l, 0.0);
    let fits = Cs { c: 0.8, s: -0.6 }; // 0.8·3e-11 − 0.6·4e-11 = 0
    let mut matters = false;
    let t = arm
        .theta1_parallel23((a, b, c), fits, false, &mut matters)
        .unwrap();
    assert!(t.free && t.roots == [fits, fits] && matters);
    let off = Cs::of(0.0); // 3e-11 ≫ the budget
    let t = arm
        .theta1_parallel23((a, b, c), off, false, &mut matters)
        .unwrap();
    assert!(!t.free);
    for root in t.roots {
        assert!((a * root.c + b * root.s - c).abs() < 1e-25);
    }
    let mut matters = false;
    let t = arm
        .theta1_parallel23((1e-16, 0.0, 0.0), off, false, &mut matters)
        .unwrap();
    assert!(t.free && !matters);
}

/// q's branch is among the valid slots of `fk(q)` by the harness's rule
/// (`tests/singular_cases.py`): a slot within `max(1e-9, 1e-13/σ_min(J̃(q)))` of q and,
/// beyond 1e-7, joined to q by solutions ([`polish::on_valley`]); every valid slot
/// exact by FK. With and without `q_ref = q`.
fn assert_branch_present(robot: &Robot, model: &IkModel, q: &Joints, label: &str) {
    let solver = Solver::new(model, SolverKind::Spherical).unwrap();
    let target = forward(robot, q);
    let tol = (1e-13 / polish::sigma_min(robot, q)).max(1e-9);
    for q_ref in [None, Some(q)] {
        let sol = solver.solve(&target, q_ref, &IkOptions::default());
        let mut found = false;
        for (k, qs) in sol.valid() {
            let res = polish::residual(robot, &target, qs);
            assert!(
                res <= ACCEPT * robot.scale(),
                "{label}: slot {k} residual {res:e}"
            );
            let dq: Joints = std::array::from_fn(|j| wrap(qs[j] - q[j]));
            let d = dq.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            found |= d <= tol && (d <= 1e-7 || polish::on_valley(robot, &target, q, &dq));
        }
        assert!(
            found,
            "{label} (q_ref {}): q's branch missing",
            q_ref.is_some()
        );
    }
}

/// Issue 16 at the elbow folds of parallel-23 arms (θ3 = −atan2(u'_y, u'_x) and + π,
/// the planar 2R chain (a2, u'_xy) stretched or folded). At a fold the pose fixes the
/// pair only to where the pose error along it, `~κ t²`, reaches the acceptance: the
/// Puma 560's folded elbow leaves the wrist centre 0.5 mm from axis 2 (κ ~ 3e-7), so at
/// δ = 1e-8 the pose determines q only to ~1e-4 and the solver's one (flagged) slot
/// for the near-double pair lies 9.9e-5 from q, exact to 3e-14; the valley between is
/// curved, and the straight segment's midpoint is 1.1e-10·L off the pose (the harness
/// counted q's branch missing). Expected: q's branch by the rule above, at the
/// harness's pose and on random fold poses of the Puma, the IRB 2400 and a random
/// parallel-23 arm (δ = 0 … 1e-6 from each fold).
#[test]
fn parallel23_elbow_folds_keep_q_to_what_the_pose_determines() {
    let (puma, puma_model) = solver_of(models::puma560());
    let example: Joints = [
        -2.42359615913476,
        0.8819105647394558,
        1.6177742331429796,
        1.5506276260790082,
        0.09167468935533973,
        -0.5793725856391565,
    ];
    assert_branch_present(&puma, &puma_model, &example, "Puma example");
    let mut random = RobotSpec::new(
        crate::Convention::Modified,
        [0.9, -1.3, 0.0, 2.1, -0.7, 1.9],
        [0.2, 0.35, 0.6, -0.15, 0.0, 0.0],
        [0.3, -0.25, 0.4, 0.5, 0.0, 0.2],
    );
    random.offset = [0.1, -0.3, 0.25, 0.6, -0.4, 0.2];
    let mut next = crate::ik::test_uniform(0x6E1B_0D93_47AC_25F8);
    for spec in [models::puma560(), models::irb2400(), random] {
        let (robot, model) = solver_of(spec);
        let arm = model.spherical_arm().unwrap();
        assert_eq!(arm.case, ArmCase::Parallel23);
        let fold = -arm.up.y.atan2(arm.up.x);
        for i in 0..12 {
            let q0: Joints = std::array::from_fn(|_| 3.0 * next());
            for t3 in [fold, fold + std::f64::consts::PI] {
                for delta in [0.0, 1e-10, -1e-8, 1e-8, -1e-6] {
                    let mut q = q0;
                    q[2] = wrap(t3 + delta - robot.links()[2].offset);
                    if delta == 0.0 {
                        let (_, det) = polish::residual_and_det(&robot, &forward(&robot, &q), &q);
                        assert!(det.abs() < 1e-12, "{i}: not a fold (det {det:e})");
                    }
                    assert_branch_present(&robot, &model, &q, &format!("{i}: {t3} + {delta:e}"));
                }
            }
        }
    }
}

/// Joint values θ2, θ3 (internal, offsets zero) that put the wrist centre (frame 4's
/// origin) on axis 1, by Newton on its coordinates across axis 1 from `q`'s; `None`
/// when that does not converge.
fn wrist_on_axis_1(robot: &Robot, q: &Joints) -> Option<Joints> {
    let across = |q: &Joints| {
        let f = crate::fk::forward_all(robot, q);
        let w = f[0].rot.transpose() * (f[3].pos - f[0].pos);
        (w.x, w.y)
    };
    let mut q = *q;
    for _ in 0..40 {
        let (x, y) = across(&q);
        if x.hypot(y) < 1e-15 * robot.scale() {
            return Some(q);
        }
        let h = 1e-7;
        let mut j = [[0.0; 2]; 2];
        for (c, joint) in [1, 2].into_iter().enumerate() {
            let mut qh = q;
            qh[joint] += h;
            let (xh, yh) = across(&qh);
            j[0][c] = (xh - x) / h;
            j[1][c] = (yh - y) / h;
        }
        let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
        let s2 = (j[1][1] * x - j[0][1] * y) / det;
        let s3 = (j[0][0] * y - j[1][0] * x) / det;
        if !(s2.is_finite() && s3.is_finite()) {
            return None;
        }
        q[1] -= s2.clamp(-0.3, 0.3);
        q[2] -= s3.clamp(-0.3, 0.3);
    }
    None
}

/// Issue 16 on parallel-23 arms without a lateral offset (`h = cos α2 u'_z + d2 = 0`)
/// and with a non-orthogonal wrist: with the wrist centre on axis 1 θ1 is free, and
/// its representative (the joint's zero without a reference) was not checked: the
/// wrist reaches axis 6 from axis 4 only where `z4 · z6 ∈ [cos(α4 + α5), cos(α4 −
/// α5)]`, an interval of θ1 (`SphericalArm::feasible_theta1`), and the zero could lie
/// outside it: no slot at all. Expected, for poses `fk(q)` with W on axis 1: without a
/// reference a valid slot with q's θ2, θ3 (the joints the pose determines, 1e-7);
/// with `q_ref = q`, q itself (1e-7); every slot exact by FK.
#[test]
fn parallel23_free_theta1_representative_reaches_the_wrist() {
    let mut spec = RobotSpec::new(
        crate::Convention::Modified,
        [0.9, -1.3, 0.0, 2.1, -0.7, 1.9],
        [0.2, 0.35, 0.6, -0.15, 0.0, 0.0],
        [0.3, 0.0, 0.4, 0.5, 0.0, 0.2],
    );
    // h = 0: d2 = −(cos α3 d4 + d3).
    spec.d[1] = -(spec.alpha[3].cos() * spec.d[3] + spec.d[2]);
    let (robot, model) = solver_of(spec);
    assert_eq!(model.spherical_arm().unwrap().case, ArmCase::Parallel23);
    let solver = Solver::new(&model, SolverKind::Spherical).unwrap();
    let opts = IkOptions::default();
    let accept = ACCEPT * robot.scale();
    let mut next = crate::ik::test_uniform(0x2F84_C1E6_5B09_D3A7);
    let mut tried = 0;
    for i in 0..40 {
        let q0: Joints = std::array::from_fn(|_| 3.0 * next());
        let Some(q) = wrist_on_axis_1(&robot, &q0) else {
            continue;
        };
        tried += 1;
        let target = forward(&robot, &q);
        for q_ref in [None, Some(&q)] {
            let sol = solver.solve(&target, q_ref, &opts);
            for (k, qs) in sol.valid() {
                let res = polish::residual(&robot, &target, qs);
                assert!(res <= accept, "{i}: slot {k} residual {res:e}");
            }
            let best = sol
                .valid()
                .map(|(_, qs)| match q_ref {
                    Some(_) => far(qs, &q, &[0, 1, 2, 3, 4, 5]),
                    None => far(qs, &q, &[1, 2]),
                })
                .fold(f64::INFINITY, f64::min);
            assert!(
                best <= 1e-7,
                "{i} (q_ref {}): q's branch off by {best:e}, q = {q:?}",
                q_ref.is_some()
            );
        }
    }
    assert!(tried >= 20, "only {tried} poses with W on axis 1");
}
