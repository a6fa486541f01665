#![allow(clippy::unwrap_used, clippy::expect_used)]
//! Fuzzing of the core's public entry points (issue 16): seeded random robots, joint
//! rows, poses, selections and trajectories, mixing in the hostile values (NaN, ±inf,
//! 1e±300, subnormals, exact special angles and zero lengths). Every call must return
//! — an error or a sound result — and never panic: a robot is built or refused; FK of
//! finite rows is finite, a NaN row is an error naming `q`; IK of FK poses passes the
//! soundness check of `common::assert_sound` (every valid slot reproduces the pose to
//! 1e-10·L, as an independent FK computes it) and garbage poses are `Invalid`;
//! selection picks a valid slot or none; trajectories end where they should or are
//! refused. `SIXR_FUZZ_N` sets the number of cases per target (default 150: about a
//! second), e.g. `SIXR_FUZZ_N=20000` for a long run.

mod common;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sixr_core::batch::{fk_batch, ik_one};
use sixr_core::ik::{flags, IkModel, IkOptions, Status};
use sixr_core::select::{select_batch, Criterion, Selection};
use sixr_core::{fk, traj, Convention, Error, Robot, RobotSpec};
use std::f64::consts::PI;

fn cases() -> usize {
    common::env_usize("SIXR_FUZZ_N").unwrap_or(150).max(1)
}

/// A hostile float: mostly ordinary, sometimes one of the special values.
fn hostile(rng: &mut ChaCha8Rng, ordinary: f64) -> f64 {
    match rng.random_range(0..20) {
        0 => f64::NAN,
        1 => f64::INFINITY,
        2 => -1e300,
        3 => 1e-310,
        4 => 0.0,
        5 => 10f64.powf(rng.random_range(-300.0..300.0)),
        _ => rng.random_range(-ordinary..ordinary),
    }
}

/// A random DH table with special twists (0, ±π/2, π) and zero lengths, lengths of
/// magnitude 10^[−2, 2] (the IK targets; extreme magnitudes are fuzzed for
/// construction and FK only, their IK accuracy is issue 16 §6's subject).
fn arm(rng: &mut ChaCha8Rng) -> RobotSpec {
    let special = [0.0, PI / 2.0, -PI / 2.0, PI];
    let mut alpha = [0.0; 6];
    let mut a = [0.0; 6];
    let mut d = [0.0; 6];
    let mag = 10f64.powf(rng.random_range(-2.0..2.0));
    for i in 0..6 {
        alpha[i] = if rng.random_bool(0.5) {
            special[rng.random_range(0..4)]
        } else {
            rng.random_range(-PI..PI)
        };
        a[i] = if rng.random_bool(0.4) {
            0.0
        } else {
            mag * rng.random_range(-1.0..1.0)
        };
        d[i] = if rng.random_bool(0.4) {
            0.0
        } else {
            mag * rng.random_range(-1.0..1.0)
        };
    }
    let conv = if rng.random_bool(0.5) {
        Convention::Modified
    } else {
        Convention::Standard
    };
    RobotSpec::new(conv, alpha, a, d)
}

#[test]
fn hostile_robots_are_built_or_refused_and_fk_is_finite_or_an_error() {
    let mut rng = ChaCha8Rng::seed_from_u64(161);
    let mut built = 0;
    for case in 0..cases() {
        let mut spec = arm(&mut rng);
        for i in 0..6 {
            if rng.random_bool(0.1) {
                spec.a[i] = hostile(&mut rng, 1.0);
            }
            if rng.random_bool(0.1) {
                spec.d[i] = hostile(&mut rng, 1.0);
            }
        }
        let Ok(robot) = Robot::new(spec.clone()) else {
            continue;
        };
        built += 1;
        assert!(
            robot.scale().is_finite() && robot.scale() > 0.0,
            "case {case}: {spec:?}"
        );
        let mut q: Vec<f64> = (0..6 * 8).map(|_| rng.random_range(-10.0..10.0)).collect();
        let mut out = vec![0.0; 16 * 8];
        fk_batch(&robot, &q, &mut out).unwrap();
        // A row of finite joints on a finite robot: a finite pose (rotation entries
        // bounded by 1 and translations by L, up to rounding).
        assert!(out.iter().all(|x| x.is_finite()), "case {case}");
        let bad = rng.random_range(0..8);
        q[6 * bad + rng.random_range(0..6)] = if rng.random_bool(0.5) {
            f64::NAN
        } else {
            f64::NEG_INFINITY
        };
        let e = fk_batch(&robot, &q, &mut out).unwrap_err();
        assert!(
            matches!(e, Error::NonFinite { what: "q", index } if index == bad),
            "case {case}: {e}"
        );
    }
    assert!(built > cases() / 3, "only {built} robots built");
}

#[test]
fn ik_of_fuzzed_arms_is_sound_and_garbage_poses_are_invalid() {
    let mut rng = ChaCha8Rng::seed_from_u64(162);
    let opts = IkOptions::default();
    let mut solved = 0;
    for case in 0..cases() {
        let Ok(robot) = Robot::new(arm(&mut rng)) else {
            continue;
        };
        let model = IkModel::new(&robot);
        let q = common::random_q(&mut rng);
        let target = fk::forward(&robot, &q);
        let row = target.to_row_major();
        for kind in model.solvers() {
            let what = format!("case {case} {kind:?}");
            let sol = ik_one(&model, kind, &row, None, &opts).unwrap();
            common::assert_sound(&robot, &target, &sol, kind.max_solutions(), &what);
            solved += usize::from(sol.flags.iter().any(|f| f & flags::VALID != 0));
            // A NaN entry, or a rotation part scaled by 2: not a rigid transform.
            let mut garbage = row;
            if rng.random_bool(0.5) {
                garbage[rng.random_range(0..12)] = f64::NAN;
            } else {
                for r in 0..3 {
                    for c in 0..3 {
                        garbage[4 * r + c] *= 2.0;
                    }
                }
            }
            let sol = ik_one(&model, kind, &garbage, None, &opts).unwrap();
            assert_eq!(sol.status, Status::Invalid, "{what}");
            assert!(sol.flags.iter().all(|f| *f == 0), "{what}");
        }
        // A random rigid pose, reachable or not: sound either way.
        let far = common::random_frame(&mut rng, 3.0 * robot.scale());
        let sol = ik_one(
            &model,
            model.auto_solver(),
            &far.to_row_major(),
            None,
            &opts,
        )
        .unwrap();
        let k = model.auto_solver().max_solutions();
        common::assert_sound(&robot, &far, &sol, k, &format!("case {case} far"));
    }
    assert!(solved > 0);
}

#[test]
fn fuzzed_selections_pick_a_valid_slot_or_none() {
    let mut rng = ChaCha8Rng::seed_from_u64(163);
    let k = 8;
    for case in 0..cases() {
        let n = rng.random_range(1..40);
        let q: Vec<f64> = (0..n * k * 6).map(|_| hostile(&mut rng, 4.0)).collect();
        let fl: Vec<u8> = (0..n * k).map(|_| rng.random_range(0..16u8)).collect();
        let w: [f64; 6] = std::array::from_fn(|_| 10f64.powf(rng.random_range(-300.0..300.0)));
        let crit = if rng.random_bool(0.5) {
            Criterion::Distance(w)
        } else {
            Criterion::Time(w)
        };
        let reference: Vec<f64> = (0..6).map(|_| rng.random_range(-PI..PI)).collect();
        let (mut oq, mut os, mut oc) = (vec![0.0; 6 * n], vec![0i64; n], vec![0.0; n]);
        let r = select_batch(
            &q,
            &fl,
            k,
            &reference,
            rng.random_bool(0.3),
            &crit,
            None,
            Selection {
                q: &mut oq,
                slot: &mut os,
                cost: &mut oc,
            },
        );
        if r.is_err() {
            continue; // e.g. weights refused by Criterion::check: an error, not a panic
        }
        for i in 0..n {
            match usize::try_from(os[i]) {
                Ok(s) => assert!(s < k && fl[i * k + s] & flags::VALID != 0, "case {case}"),
                Err(_) => assert!(
                    oq[6 * i..6 * i + 6].iter().all(|x| x.is_nan()),
                    "case {case}"
                ),
            }
        }
    }
}

#[test]
fn fuzzed_trajectories_end_at_the_goal_or_are_refused() {
    let mut rng = ChaCha8Rng::seed_from_u64(164);
    for case in 0..cases() {
        let duration = 10f64.powf(rng.random_range(-320.0..320.0));
        let q0 = [rng.random_range(-3.0..3.0)];
        let qf = [rng.random_range(-3.0..3.0)];
        let z = [0.0];
        let built = match case % 4 {
            0 => traj::cubic(&q0, &qf, duration, &z, &z),
            1 => traj::quintic(&q0, &qf, duration, &z, &z, &z, &z),
            2 => traj::lspb(&q0, &qf, duration, 0.25),
            _ => traj::hybrid(&q0, &qf, duration, traj::HybridParams::default()),
        };
        let Ok(pp) = built else {
            continue;
        };
        let (q, _, _, _) = pp.eval(pp.duration());
        let span = (qf[0] - q0[0]).abs().max(1e-300);
        assert!(
            (q[0] - qf[0]).abs() <= 1e-9 * span.max(qf[0].abs()),
            "case {case}: over {duration:e} s ends at {} not {}",
            q[0],
            qf[0]
        );
        let (q, _, _, _) = pp.eval(0.0);
        assert!(
            (q[0] - q0[0]).abs() <= 1e-12 * q0[0].abs().max(span),
            "case {case}"
        );
    }
}
