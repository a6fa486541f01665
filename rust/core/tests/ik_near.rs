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
use common::general::{calibrated, check_sound, knob, same, valid_q};
use common::random_q;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use sixr_core::ik::general::{joint_distance, Path};
use sixr_core::ik::IkModel;
use sixr_core::{fk, Joints};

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
