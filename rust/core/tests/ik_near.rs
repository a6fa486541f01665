//! The certified route of nearly special (calibrated) arms against the route it
//! replaces: every solution that the direct candidates, snapped seeds and
//! perturb-and-track on every pose find ([`Prepared::without_near_route`]) is found
//! (within 1e-9 rad), every solution is FK-checked, the generating joint vector
//! comes back wherever that route returns it, where the route's certificate fails
//! its own solutions are still in the result, and the route itself (not its
//! fallback) solved most poses.
//!
//! Size knob: `SIXR_IK_GENERAL_N` (poses per arm and deviation; default 3, 300
//! for the oracle-sized run), fixed seeds.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;
use common::general::{builtin_spec, calibrated, check_sound, knob, same, valid_q};
use common::random_q;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use sixr_core::ik::general::{joint_distance, Path};
use sixr_core::ik::IkModel;
use sixr_core::{fk, Joints, Robot};

#[test]
fn near_route_finds_every_solution_of_the_fallback_route() {
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let n = knob(3);
    let (mut poses, mut by_route, mut both_miss) = (0, 0, 0);
    for name in ["seed", "puma560", "ur5", "irb2400"] {
        for eps in [1e-7, 1e-6, 1e-5, 1e-4] {
            let robot = calibrated(name, eps, &mut rng);
            let model = IkModel::new(&robot);
            let new = model.general_solver();
            let old = model.general_solver().without_near_route();
            for j in 0..n + 3 {
                let mut q = random_q(&mut rng);
                if j >= n {
                    // Wrist 1e-3, 1e-4 and 1e-5 rad from singular (θ5 = 0).
                    q[4] = -robot.links()[4].offset + [1e-3, 1e-4, 1e-5][j - n];
                }
                let t = fk::forward(&robot, &q);
                let what = format!("{name} eps {eps:e} pose {j}");
                let found = new.solve_set(&t);
                let sol = new.write(&found);
                check_sound(&robot, &t, &sol, &what);
                let got = valid_q(&sol);
                let reference = valid_q(&old.solve(&t));
                let has_q = |set: &[Joints]| set.iter().any(|g| joint_distance(g, &q) < 1e-7);
                // Where the certificate fails, the route's own solutions are kept.
                if let Some((route, false)) = new.near_route_set(&t) {
                    for x in &route.q[..route.n] {
                        assert!(
                            got.iter().any(|g| joint_distance(g, x) < 1e-9),
                            "{what}: {x:?} of the route (certificate failed) missing"
                        );
                    }
                }
                if !has_q(&got) {
                    // Known (issue 16): the fallback route itself loses the
                    // generating q near the seed robot's elbow fold (θ3 within
                    // ~3e-3 of 0, where the snapped arm misses the pose: its
                    // solutions all have σ_min(J̃) ~ 1e-7 and lie on a near-
                    // continuum; `ik_general_profile elbow` counts them); the
                    // route must not lose it where that route has it.
                    assert!(!has_q(&reference), "{what}: generating q missing");
                    eprintln!("{what}: generating q missing in both routes");
                    both_miss += 1;
                }
                for x in &reference {
                    assert!(
                        got.iter().any(|g| joint_distance(g, x) < 1e-9),
                        "{what}: {x:?} of the fallback route missing ({} vs {})",
                        got.len(),
                        reference.len()
                    );
                }
                if j < n {
                    poses += 1;
                    by_route += (found.path == Path::Near) as usize;
                }
            }
        }
    }
    assert!(
        both_miss * 50 <= poses,
        "{both_miss} poses lost q in both routes"
    );
    // Not vacuous: the route itself (certificate held) solved most random poses
    // (the near-singular wrist poses fail its certificate by design).
    assert!(
        by_route * 4 >= poses * 3,
        "the route solved {by_route} of {poses} random poses"
    );
}

/// The calibrated seed robot near its elbow fold (θ3 within 3e-4…3e-3 rad of 0,
/// where the snapped arm misses the pose or reaches it at its fold and every
/// solution is nearly singular): the generating joint vector comes back (as the
/// same solution: within 1e-6 rad, or on one near-singular blob) wherever the
/// fallback route alone has it, and on at least 95% of poses; the fallback route
/// alone lost it on 7–28% of such poses (`ik_general_profile elbowold`).
#[test]
fn near_elbow_fold_keeps_the_generating_solution() {
    let mut rng = ChaCha8Rng::seed_from_u64(23);
    let n = knob(3);
    let (mut poses, mut missing) = (0, 0);
    for eps in [1e-7, 1e-6, 1e-5, 1e-4] {
        let robot = calibrated("seed", eps, &mut rng);
        let model = IkModel::new(&robot);
        let new = model.general_solver();
        let old = model.general_solver().without_near_route();
        for d3 in [3e-4, 1e-3, 3e-3] {
            for j in 0..2 * n {
                let mut q = random_q(&mut rng);
                let side = if j % 2 == 0 { 1.0 } else { -1.0 };
                q[2] = -robot.links()[2].offset + side * d3;
                let t = fk::forward(&robot, &q);
                let what = format!("seed eps {eps:e} θ3 {:e} pose {j}", side * d3);
                let sol = new.solve(&t);
                check_sound(&robot, &t, &sol, &what);
                let has_q = |set: &[Joints]| set.iter().any(|g| same(&robot, &t, g, &q));
                poses += 1;
                if !has_q(&valid_q(&sol)) {
                    assert!(
                        !has_q(&valid_q(&old.solve(&t))),
                        "{what}: generating q missing (the fallback route has it)"
                    );
                    missing += 1;
                }
            }
        }
    }
    assert!(
        missing * 20 <= poses,
        "generating q missing on {missing} of {poses} elbow-fold poses"
    );
}

/// One calibrated seed robot and pose with the elbow 1e-4…3e-4 rad from stretched:
/// DH values (twists, offsets, lengths) and the generating joint vector.
struct NearlyFree {
    what: &'static str,
    alpha: [f64; 6],
    offset: [f64; 6],
    a: [f64; 6],
    d: [f64; 6],
    q: Joints,
}

/// Poses of `ik_general_profile elbow 60` (errors 1e-6…1e-4, |θ3| 1e-4 and 3e-4)
/// whose generating joint vector none of the solutions matched (and the first had
/// no solution at all: UNREACHABLE for a pose made by FK) before the curve walk
/// (`ik/general/curve.rs`): there axes 2 and 4 are nearly collinear, the solutions
/// are isolated roots (σ_min(J̃) 1e-11…1e-8) along a curve of near-solutions, 0.05…3
/// rad apart, with a Newton basin below 1e-4 rad.
const NEARLY_FREE: [NearlyFree; 4] = [
    NearlyFree {
        what: "eps 1e-6 θ3 -1e-4 (no solution before)",
        alpha: [
            3.7216797801021914e-7,
            -1.5707965136677162,
            1.5707967646885637,
            -1.570796026238644,
            1.5707970431881688,
            -1.5707968289072527,
        ],
        offset: [
            -5.310538671134949e-7,
            -8.349885714862741e-7,
            -1.3068148369979936e-7,
            3.3110516257729137e-7,
            -8.681644958096593e-7,
            1.5674350146127856e-7,
        ],
        a: [
            0.0006196002647151443,
            0.0008444716348106106,
            0.001084689379298694,
            -0.0001924475167639362,
            -0.0007423959204011311,
            0.0008228605184845322,
        ],
        d: [
            366.5006719600086,
            242.0002979045968,
            0.00013946219092463667,
            356.000577782647,
            -0.0008786504293391567,
            280.00031447692527,
        ],
        q: [
            1.5796573261268247,
            -1.5187740815410118,
            -9.986931851630021e-5,
            2.8500131877111,
            1.7030128436898768,
            -2.440538220337128,
        ],
    },
    NearlyFree {
        what: "eps 1e-5 θ3 1e-4",
        alpha: [
            1.609602398635668e-6,
            -1.570797106543634,
            1.5707909898287034,
            -1.5707949837421031,
            1.5707881158176071,
            -1.570790389301388,
        ],
        offset: [
            -5.459098773985647e-6,
            -7.871841892792071e-6,
            7.826252462906096e-6,
            8.744192053379354e-6,
            6.901752319597092e-6,
            1.261679250413226e-6,
        ],
        a: [
            -0.004954817832405573,
            0.002631312709941186,
            -0.011411979356453408,
            0.011120950603870644,
            0.009758849077018862,
            0.0009079066902290633,
        ],
        d: [
            366.4889243733493,
            242.0079313348384,
            -0.009527626083455995,
            355.99852935412355,
            -0.009118325240144165,
            280.0102080418563,
        ],
        q: [
            2.9687190161752257,
            2.9173019204603716,
            9.217374753709391e-5,
            -1.4075281599010447,
            2.604585902471154,
            0.46451233298473793,
        ],
    },
    NearlyFree {
        what: "eps 1e-4 θ3 -1e-4",
        alpha: CAL_1E4_ALPHA,
        offset: CAL_1E4_OFFSET,
        a: CAL_1E4_A,
        d: CAL_1E4_D,
        q: [
            1.4861484227355788,
            1.5744486591214057,
            -0.0001603678089513728,
            0.7454940573327814,
            1.2089510909442798,
            -2.291198064971338,
        ],
    },
    NearlyFree {
        what: "eps 1e-4 θ3 -3e-4",
        alpha: CAL_1E4_ALPHA,
        offset: CAL_1E4_OFFSET,
        a: CAL_1E4_A,
        d: CAL_1E4_D,
        q: [
            -2.848810688695532,
            -0.7989409946269451,
            -0.0003603678089513728,
            0.4109002756072505,
            -2.8647194906563067,
            -2.788386555416167,
        ],
    },
];

const CAL_1E4_ALPHA: [f64; 6] = [
    -7.48789701536166e-5,
    -1.5707661882427666,
    1.5708858816707068,
    -1.5707744182759904,
    1.5708924174704157,
    -1.5707068256640693,
];
const CAL_1E4_OFFSET: [f64; 6] = [
    9.125226107931248e-5,
    9.849989747471471e-5,
    6.0367808951372793e-5,
    9.005441285998393e-5,
    -4.547543640444354e-5,
    6.743468121025478e-5,
];
const CAL_1E4_A: [f64; 6] = [
    -0.10850394464998833,
    -0.024531887462730873,
    -0.0626030811993403,
    -0.05190290991308275,
    0.06299671142568908,
    -0.013975695617495476,
];
const CAL_1E4_D: [f64; 6] = [
    366.4814037214165,
    241.9319178106849,
    -0.055588848358125234,
    355.8788422871514,
    0.10829556590431329,
    280.00617726992897,
];

/// Issue 16: the generating joint vector of a pose on the calibrated seed robot's
/// nearly free elbow curve comes back (as the same solution), every solution is
/// FK-checked, and the old route's solutions are all kept.
#[test]
fn nearly_free_elbow_curve_keeps_the_generating_solution() {
    for case in &NEARLY_FREE {
        let mut spec = builtin_spec("seed");
        (spec.alpha, spec.offset, spec.a, spec.d) = (case.alpha, case.offset, case.a, case.d);
        let robot = Robot::new(spec).unwrap();
        let model = IkModel::new(&robot);
        let solver = model.general_solver();
        let t = fk::forward(&robot, &case.q);
        let sol = solver.solve(&t);
        check_sound(&robot, &t, &sol, case.what);
        let got = valid_q(&sol);
        assert!(
            got.iter().any(|g| same(&robot, &t, g, &case.q)),
            "{}: generating q missing from {got:?}",
            case.what
        );
        for x in &valid_q(&model.general_solver().without_near_route().solve(&t)) {
            assert!(
                got.iter().any(|g| joint_distance(g, x) < 1e-9),
                "{}: {x:?} of the fallback route missing",
                case.what
            );
        }
    }
}
