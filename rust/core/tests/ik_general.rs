//! Integration tests of the general 6R solver: random general arms (round trip,
//! completeness, agreement with an independent multi-start Newton solver written
//! here), special and near-special arms, θ3 ≈ π and near-singular poses.
//!
//! Size knob: `SIXR_IK_GENERAL_N` (poses per random-arm test, default small), fixed seeds.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;
use common::general::{
    assert_same_set, builtin, calibrated, check_sound, contains, knob, multistart,
    near_singular_configs, random_arm, same, valid_q,
};
use common::random_q;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sixr_core::ik::general::{joint_distance, sigma_ratio, Path};
use sixr_core::ik::IkModel;
use sixr_core::{fk, Convention, Joints, Robot, RobotSpec};
use std::f64::consts::PI;

#[test]
fn random_general_arms_round_trip_and_completeness() {
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    let n = knob(40);
    let mut total = 0;
    let mut direct = 0;
    for k in 0..n {
        let unit = if k % 2 == 0 { 1.0 } else { 1000.0 };
        let conv = if k % 3 == 0 {
            Convention::Standard
        } else {
            Convention::Modified
        };
        let robot = random_arm(&mut rng, unit, conv);
        let model = IkModel::new(&robot);
        let prep = model.general_solver();
        for _ in 0..5 {
            let q = random_q(&mut rng);
            let t = fk::forward(&robot, &q);
            let sol = prep.solve(&t);
            let what = format!("arm {k} (unit {unit}, rho {:.1e}) q {q:?}", prep.rho());
            check_sound(&robot, &t, &sol, &what);
            assert!(
                contains(&sol, &q, 1e-7),
                "{what}: generating q missing from {:?}",
                &sol.q[..sol.count()]
            );
            // Odd counts only where two roots merged into one near-singular blob.
            let near_singular = (0..sol.count()).any(|i| sigma_ratio(&robot, &sol.q[i]) < 1e-4);
            assert!(
                sol.count() % 2 == 0 || near_singular,
                "{what}: odd count {}",
                sol.count()
            );
            total += 1;
            direct += (prep.solve_set(&t).path == Path::Direct) as usize;
        }
    }
    assert_eq!(
        direct, total,
        "random general arms must use the direct path"
    );
}

#[test]
fn random_arms_agree_with_independent_multistart_solver() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let n = knob(6);
    for k in 0..n {
        let unit = if k % 2 == 0 { 1.0 } else { 500.0 };
        let robot = random_arm(&mut rng, unit, Convention::Modified);
        let model = IkModel::new(&robot);
        let prep = model.general_solver();
        let q = random_q(&mut rng);
        let t = fk::forward(&robot, &q);
        let sol = prep.solve(&t);
        check_sound(&robot, &t, &sol, &format!("arm {k}"));
        let ms = multistart(&robot, &t, 1500, 100 + k as u64);
        for m in &ms {
            assert!(
                contains(&sol, m, 1e-6),
                "arm {k}: multistart solution {m:?} missing"
            );
        }
        assert_eq!(
            sol.count(),
            ms.len(),
            "arm {k}: solver {} vs multistart {}",
            sol.count(),
            ms.len()
        );
    }
}

/// Special arms (singular pencil: spherical wrist, or three parallel axes for the
/// UR5) forced onto the general solver find exactly the closed-form solution sets
/// (spherical, or parallel closed form), on random and near-singular poses
/// (1e-3…1e-7 rad from det J = 0).
#[test]
fn special_arms_match_closed_form_solutions() {
    special_arms(true, knob(40), 11);
}

/// The perturb-and-track fallback alone (no closed-form seeds), QZ with ε = 1e-5,
/// against the closed forms, on random and near-singular poses: every solution with
/// σ_min/σ_max ≥ 1e-3 is found (the fallback cannot follow ill-conditioned solutions
/// through a near-singular pose: their close pairs turn complex under the
/// perturbation, and each moves by ~ε/σ_min); every returned solution is genuine.
/// The losses among the ill-conditioned ones are printed.
#[test]
fn special_arms_fallback_alone_matches_closed_form() {
    special_arms(false, knob(20), 21);
}

fn special_arms(seeds: bool, n: usize, seed: u64) {
    use sixr_core::ik::{IkOptions, Solver, SolverKind};
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut lost, mut total_sing, mut lost_rand, mut total_rand) = (0, 0, 0, 0);
    for name in ["seed", "puma560", "irb2400", "ur5"] {
        let robot = builtin(name);
        let model = IkModel::new(&robot);
        let mut prep = model.general_solver();
        if !seeds {
            prep = prep.without_closed_form_seeds();
        }
        assert!(prep.is_special(), "{name}: rho {:e}", prep.rho());
        let kind = model.solvers()[0];
        assert_ne!(kind, SolverKind::General, "{name}: no closed form");
        let cf = Solver::new(&model, kind).unwrap();
        let mut qs: Vec<(Joints, bool)> = (0..n).map(|_| (random_q(&mut rng), false)).collect();
        qs.extend(
            near_singular_configs(&robot, &mut rng, (n / 4).max(3))
                .into_iter()
                .map(|q| (q, true)),
        );
        let n_sing = qs.iter().filter(|x| x.1).count();
        assert!(n_sing >= 9, "{name}: only {n_sing} near-singular poses");
        for (i, (q, near)) in qs.iter().enumerate() {
            let t = fk::forward(&robot, q);
            let sol = prep.solve(&t);
            let what = format!("{name} pose {i} (near-singular {near}, seeds {seeds}) q {q:?}");
            check_sound(&robot, &t, &sol, &what);
            let got = valid_q(&sol);
            let reference = valid_q(&cf.solve(&t, None, &IkOptions::default()));
            if seeds {
                assert!(
                    got.iter().any(|g| same(&robot, &t, g, q)),
                    "{what}: generating q missing"
                );
                assert_same_set(&robot, &t, &got, &reference, true, &what);
            } else {
                let good: Vec<Joints> = reference
                    .iter()
                    .filter(|r| sigma_ratio(&robot, r) >= 1e-3)
                    .copied()
                    .collect();
                assert_same_set(&robot, &t, &got, &good, false, &what);
                let n_lost = reference
                    .iter()
                    .filter(|r| !got.iter().any(|g| same(&robot, &t, g, r)))
                    .count();
                if *near {
                    total_sing += reference.len();
                    lost += n_lost;
                } else {
                    total_rand += reference.len();
                    lost_rand += n_lost;
                }
            }
        }
    }
    if !seeds {
        println!(
            "fallback alone: random poses {lost_rand} of {total_rand}, near-singular poses \
             {lost} of {total_sing} solutions lost (all with σ-ratio < 1e-3)"
        );
    }
}

/// UR5 (three parallel axes: singular pencil) also against the independent
/// multi-start solver: the exact set on random poses, the well-conditioned solutions
/// (σ_min/σ_max ≥ 1e-3) on near-singular ones.
#[test]
fn special_arm_ur5_matches_multistart() {
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let robot = builtin("ur5");
    let model = IkModel::new(&robot);
    let prep = model.general_solver();
    assert!(prep.is_special(), "ur5: rho {:e}", prep.rho());
    let n = knob(8);
    let mut qs: Vec<Joints> = (0..n).map(|_| random_q(&mut rng)).collect();
    qs.extend(near_singular_configs(&robot, &mut rng, 3));
    for (i, q) in qs.iter().enumerate() {
        let t = fk::forward(&robot, q);
        let sol = prep.solve(&t);
        let what = format!("ur5 pose {i} q {q:?}");
        check_sound(&robot, &t, &sol, &what);
        let got = valid_q(&sol);
        let ms = multistart(&robot, &t, 1500, i as u64);
        if i < n {
            assert!(
                got.iter().any(|g| same(&robot, &t, g, q)),
                "{what}: generating q missing"
            );
            assert_same_set(&robot, &t, &got, &ms, true, &what);
        } else {
            let good: Vec<Joints> = ms
                .iter()
                .filter(|r| sigma_ratio(&robot, r) >= 1e-3)
                .copied()
                .collect();
            assert_same_set(&robot, &t, &got, &good, false, &what);
        }
    }
}

/// Calibrated arms: an industrial arm plus a random DH error of 1e-6…1e-3 (rad, and
/// ×L for lengths) is general but nearly special (pencil regularity 1e-14…1e-5). All
/// solutions at full accuracy (residual ≤ 1e-13·L where σ_min/σ_max > 1e-4), on
/// random poses and with the wrist 1e-3 and 1e-5 rad from singular: the reference
/// set is the nominal arm's closed-form solutions Newton-polished on the calibrated
/// arm, plus a multi-start run.
#[test]
fn calibrated_arms_keep_every_solution() {
    use sixr_core::ik::{IkOptions, Solver, SolverKind};
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let n = knob(4);
    for name in ["seed", "puma560", "irb2400", "ur5"] {
        let nominal = builtin(name);
        for eps in [1e-6, 1e-5, 1e-4, 1e-3] {
            let robot = calibrated(name, eps, &mut rng);
            let model = IkModel::new(&robot);
            assert_eq!(model.auto_solver(), SolverKind::General, "{name} {eps}");
            let prep = model.general_solver();
            let lr = robot.scale();
            for j in 0..n + 2 {
                let mut q = random_q(&mut rng);
                if j >= n {
                    // Wrist 1e-3 and 1e-5 rad from singular (θ5 = 0).
                    q[4] = -robot.links()[4].offset + [1e-3, 1e-5][j - n];
                }
                let t = fk::forward(&robot, &q);
                let sol = prep.solve(&t);
                let what = format!("{name} eps {eps} (rho {:.1e}) pose {j}", prep.rho());
                check_sound(&robot, &t, &sol, &what);
                for (k, x) in sol.valid() {
                    if sigma_ratio(&robot, x) > 1e-4 {
                        assert!(
                            sol.residual[k] <= 1e-13 * lr,
                            "{what}: slot {k} residual {:e}",
                            sol.residual[k]
                        );
                    }
                }
                let got = valid_q(&sol);
                assert!(
                    got.iter().any(|g| same(&robot, &t, g, &q)),
                    "{what}: generating q missing"
                );
                let mut reference: Vec<Joints> = Vec::new();
                if name != "ur5" {
                    let nominal_model = IkModel::new(&nominal);
                    let cf = Solver::new(&nominal_model, SolverKind::Spherical).unwrap();
                    for (_, q0) in cf.solve(&t, None, &IkOptions::default()).valid() {
                        let mut x = *q0;
                        let r = sixr_core::ik::polish::newton(&robot, &t, &mut x, 30, 1e-15 * lr);
                        if r < 1e-12 * lr {
                            reference.push(x);
                        }
                    }
                }
                reference.extend(multistart(&robot, &t, 400, j as u64));
                assert_same_set(&robot, &t, &got, &reference, false, &what);
            }
        }
    }
}

/// θ3 ≈ π: x3 = tan(θ3/2) is huge and A nearly singular; the θ3 shift handles it.
#[test]
fn theta3_near_pi() {
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    for k in 0..knob(10) {
        let robot = random_arm(
            &mut rng,
            if k % 2 == 0 { 1.0 } else { 1000.0 },
            Convention::Modified,
        );
        let model = IkModel::new(&robot);
        let prep = model.general_solver();
        for dev in [0.0, 1e-9, 1e-5, 1e-2] {
            let mut q = random_q(&mut rng);
            q[2] = PI - robot.links()[2].offset + dev;
            let t = fk::forward(&robot, &q);
            let sol = prep.solve(&t);
            let what = format!("arm {k} dev {dev}");
            check_sound(&robot, &t, &sol, &what);
            assert!(contains(&sol, &q, 1e-7), "{what}: generating q missing");
        }
    }
}

/// Near-singular poses: move along a singular direction to distance 1e-3…1e-7 from
/// det J = 0. Every returned solution is genuine and the generating one is found,
/// and no solution of a well-separated pair is lost (multi-start reference).
#[test]
fn near_singular_poses() {
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    let mut checked = 0;
    for k in 0..knob(6) {
        let robot = random_arm(&mut rng, 1.0, Convention::Modified);
        let model = IkModel::new(&robot);
        let prep = model.general_solver();
        let q0 = random_q(&mut rng);
        // Find a singular configuration: Newton on det J along a random direction.
        let dir: Joints = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
        let det = |s: f64| {
            let q: Joints = std::array::from_fn(|i| q0[i] + s * dir[i]);
            fk::jacobian(&robot, &q).determinant()
        };
        let mut s = 0.0;
        for _ in 0..50 {
            let h = 1e-6;
            let d = (det(s + h) - det(s - h)) / (2.0 * h);
            if d == 0.0 {
                break;
            }
            s -= (det(s) / d).clamp(-0.3, 0.3);
        }
        if det(s).abs() > 1e-12 {
            continue;
        }
        for off in [1e-3, 1e-5, 1e-7] {
            let q: Joints = std::array::from_fn(|i| q0[i] + (s + off) * dir[i]);
            let t = fk::forward(&robot, &q);
            let sol = prep.solve(&t);
            let what = format!("arm {k} off {off}");
            check_sound(&robot, &t, &sol, &what);
            let tol = 1e-10 * robot.scale();
            // The generating q, up to the near-singular blob of equivalent solutions.
            assert!(
                sol.valid().any(|(_, x)| joint_distance(x, &q) < 1e-7
                    || (joint_distance(x, &q) < 1e-3
                        && sixr_core::ik::general::same_solution(&robot, &t, x, &q, tol))),
                "{what}: generating q missing"
            );
            let ms = multistart(&robot, &t, 800, k as u64);
            for m in &ms {
                let found = sol.valid().any(|(_, x)| {
                    joint_distance(x, m) < 1e-6
                        || (joint_distance(x, m) < 1e-3
                            && sixr_core::ik::general::same_solution(&robot, &t, x, m, tol))
                });
                assert!(found, "{what}: multistart solution {m:?} missing");
            }
            checked += 1;
        }
    }
    assert!(checked >= 6, "only {checked} near-singular poses built");
}

/// Approximate mode returns local minima of the pose error: at every approximate slot
/// the gradient Jᵀe (position rows over L) vanishes relative to |e|, for poses 1.3–3.3
/// reaches out on general arms (general solver) and on the seed, Puma and UR5
/// (closed forms, whose clamped candidates go through the same minimisation).
#[test]
fn approximate_slots_are_stationary_points_of_the_pose_error() {
    use sixr_core::ik::polish::pose_error;
    use sixr_core::ik::{flags, IkOptions, Solver};
    let mut robots: Vec<Robot> = Vec::new();
    for k in 0..6u64 {
        let f = |i: u64| ((k * 31 + i) as f64 * 1.618_033_988_75).fract();
        let alpha = std::array::from_fn(|i| 0.3 + 2.5 * f(i as u64));
        let a = std::array::from_fn(|i| 0.1 + 0.8 * f(10 + i as u64));
        let d = std::array::from_fn(|i| -0.5 + f(20 + i as u64));
        robots.push(Robot::new(RobotSpec::new(Convention::Modified, alpha, a, d)).unwrap());
    }
    for name in ["seed", "puma560", "ur5"] {
        robots.push(Robot::new(sixr_core::models::by_name(name).unwrap()).unwrap());
    }
    let opts = IkOptions {
        approximate: true,
        ..IkOptions::default()
    };
    let (mut slots, mut worst) = (0usize, 0.0f64);
    for robot in &robots {
        let model = IkModel::new(robot);
        let solver = Solver::new(&model, model.auto_solver()).unwrap();
        let l = robot.scale();
        for i in 0..40 {
            let x = f64::from(i) * 0.37;
            let q = [0.2 + x, 0.5 - x, -0.3 + 0.5 * x, 1.0, 0.4 + x, -0.8];
            let mut t = fk::forward(robot, &q);
            t.pos *= (1.3 + 0.05 * f64::from(i)) * l / t.pos.norm();
            let sol = solver.solve(&t, None, &opts);
            for k in 0..16 {
                if sol.flags[k] & flags::APPROXIMATE == 0 {
                    continue;
                }
                slots += 1;
                let (at, mut j) = fk::forward_with_jacobian(robot, &sol.q[k]);
                let mut e = pose_error(&t, &at);
                for r in 0..3 {
                    e[r] /= l;
                    for c in 0..6 {
                        j[(r, c)] /= l;
                    }
                }
                let g = (j.transpose() * e).amax() / e.norm();
                worst = worst.max(g);
                assert!(
                    g < 1e-5,
                    "{} pose {i} slot {k}: |Jᵀe|/|e| = {g:e}",
                    robot.name()
                );
            }
        }
    }
    assert!(slots > 500, "only {slots} approximate slots");
    eprintln!("{slots} approximate slots, worst |Jᵀe|/|e| = {worst:e}");
}

/// Issue 16 §2c/§3c: Puma at θ5 = 0 (axes 4 and 6 collinear: θ4 + θ6 fixed, a
/// continuum) with the general solver. With `q_ref = q` the generating q itself
/// comes back (the representative is the point of the continuum nearest the
/// reference, 1e-7 rad); without a reference every solution of the closed form that
/// is not on the continuum is present, and each continuum is one slot (the solution
/// count equals the closed form's, which has one representative per continuum).
#[test]
fn general_solver_continuum_uses_q_ref_and_keeps_regular_solutions() {
    use sixr_core::ik::{IkOptions, Solver, SolverKind};
    let robot = builtin("puma560");
    let model = IkModel::new(&robot);
    let general = Solver::new(&model, SolverKind::General).unwrap();
    let cf = Solver::new(&model, model.solvers()[0]).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(165);
    let opts = IkOptions::default();
    for k in 0..6 {
        let mut q = random_q(&mut rng);
        q[4] = -robot.links()[4].offset;
        let t = fk::forward(&robot, &q);
        let what = format!("pose {k} q {q:?}");
        let sol = general.solve(&t, Some(&q), &opts);
        check_sound(&robot, &t, &sol, &what);
        assert!(
            contains(&sol, &q, 1e-7),
            "{what}: q_ref = q not returned: {:?}",
            valid_q(&sol)
        );
        let free = general.solve(&t, None, &opts);
        check_sound(&robot, &t, &free, &what);
        // On the pose's continuum: θ5 (with its offset) = 0 (the wrist flip maps it
        // to itself).
        let off5 = robot.links()[4].offset;
        let on = |r: &Joints| (r[4] + off5).sin().abs() < 1e-7 && (r[4] + off5).cos() > 0.0;
        let reference = cf.solve(&t, None, &opts);
        let regular: Vec<Joints> = valid_q(&reference).into_iter().filter(|r| !on(r)).collect();
        for r in &regular {
            assert!(
                contains(&free, r, 1e-7),
                "{what}: regular solution {r:?} missing"
            );
        }
        let got = valid_q(&free);
        assert_eq!(got.iter().filter(|r| on(r)).count(), 1, "{what}: {got:?}");
        assert_eq!(got.len(), regular.len() + 1, "{what}: {got:?}");
    }
}

/// Issue 16 §4b: out-of-reach poses (the position of an FK pose × 3) of the special
/// arms with `solver = general, approximate = true` come back approximate (before,
/// the fallback's perturbed arm gave no candidate for many of them).
#[test]
fn general_solver_approximates_far_poses_of_special_arms() {
    use sixr_core::ik::{IkOptions, Solver, SolverKind, Status};
    let mut rng = ChaCha8Rng::seed_from_u64(164);
    let opts = IkOptions {
        approximate: true,
        ..IkOptions::default()
    };
    for name in ["puma560", "irb2400"] {
        let robot = builtin(name);
        let model = IkModel::new(&robot);
        let general = Solver::new(&model, SolverKind::General).unwrap();
        let cf = Solver::new(&model, model.solvers()[0]).unwrap();
        let mut tried = 0;
        for k in 0..8 {
            let mut t = fk::forward(&robot, &random_q(&mut rng));
            let p0 = robot.base().pos;
            t.pos = p0 + (t.pos - p0) * 3.0;
            // Out of reach by the closed form (independent solver).
            if cf.solve(&t, None, &IkOptions::default()).count() > 0 {
                continue;
            }
            tried += 1;
            let sol = general.solve(&t, None, &opts);
            assert_eq!(sol.status, Status::Approximate, "{name} pose {k}");
            assert!(sol.count() > 0, "{name} pose {k}");
        }
        assert!(tried >= 4, "{name}: only {tried} poses out of reach");
    }
}
