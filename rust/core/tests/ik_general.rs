//! Integration tests of the general 6R solver: random general arms (round trip,
//! completeness, agreement with an independent multi-start Newton solver written
//! here), special and near-special arms, θ3 ≈ π and near-singular poses.
//!
//! Size knob: `SIXR_IK_GENERAL_N` (poses per random-arm test, default small), fixed seeds.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sixr_core::ik::general::{joint_distance, sigma_ratio, Path};
use sixr_core::ik::polish::residual;
use sixr_core::ik::IkModel;
use sixr_core::ik::Solutions;
use sixr_core::nalgebra::Vector3;
use sixr_core::{fk, Convention, Frame, Joints, Robot, RobotSpec};
use std::f64::consts::PI;

fn knob(default: usize) -> usize {
    std::env::var("SIXR_IK_GENERAL_N")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

fn random_frame(rng: &mut ChaCha8Rng, len: f64) -> Frame {
    let r = Frame::rot_z(rng.random_range(-PI..PI))
        * Frame::rot_x(rng.random_range(-PI..PI))
        * Frame::rot_z(rng.random_range(-PI..PI));
    Frame::new(
        r.rot,
        Vector3::new(
            rng.random_range(-len..len),
            rng.random_range(-len..len),
            rng.random_range(-len..len),
        ),
    )
}

/// A random arm with every a, α, d nonzero (|α| ≥ 0.2 rad from 0 and π).
fn random_arm(rng: &mut ChaCha8Rng, unit: f64, conv: Convention) -> Robot {
    let mut ang = || {
        let x: f64 = rng.random_range(0.2..PI - 0.2);
        if rng.random_bool(0.5) {
            x
        } else {
            -x
        }
    };
    let alpha: Joints = std::array::from_fn(|_| ang());
    let mut len = |lo: f64, hi: f64| {
        let x: f64 = rng.random_range(lo..hi) * unit;
        if rng.random_bool(0.5) {
            x
        } else {
            -x
        }
    };
    let a: Joints = std::array::from_fn(|_| len(0.05, 1.0));
    let d: Joints = std::array::from_fn(|_| len(0.05, 1.0));
    let mut spec = RobotSpec::new(conv, alpha, a, d);
    spec.offset = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
    spec.base = random_frame(rng, unit);
    spec.tool = random_frame(rng, 0.3 * unit);
    Robot::new(spec).unwrap()
}

fn random_q(rng: &mut ChaCha8Rng) -> Joints {
    std::array::from_fn(|_| rng.random_range(-PI..PI))
}

fn contains(sol: &Solutions, q: &Joints, tol: f64) -> bool {
    sol.valid().any(|(_, s)| joint_distance(s, q) < tol)
}

fn check_sound(robot: &Robot, t: &Frame, sol: &Solutions, what: &str) {
    let l = robot.scale();
    let n = sol.count();
    for k in 0..n {
        let r = residual(robot, t, &sol.q[k]);
        assert!(r <= 1e-10 * l, "{what}: slot {k} FK residual {r} (L = {l})");
        assert!(
            sol.residual[k] <= 1e-10 * l,
            "{what}: slot {k} residual {}",
            sol.residual[k]
        );
    }
    for k in n..16 {
        assert!(
            sol.q[k].iter().all(|v| v.is_nan()),
            "{what}: slot {k} not NaN"
        );
    }
    for i in 0..sol.count() {
        for j in 0..i {
            assert!(
                joint_distance(&sol.q[i], &sol.q[j]) > 1e-6,
                "{what}: duplicate"
            );
        }
    }
}

/// An independent solver: Newton (damped least squares) from many random starts.
fn multistart(robot: &Robot, t: &Frame, starts: usize, seed: u64) -> Vec<Joints> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let l = robot.scale();
    let mut found: Vec<Joints> = Vec::new();
    for _ in 0..starts {
        let mut q = random_q(&mut rng);
        for it in 0..80 {
            let (f, j) = fk::forward_with_jacobian(robot, &q);
            let dp = (t.pos - f.pos) / l;
            let re = t.rot * f.rot.transpose();
            // Small-angle-safe rotation error: vee of the skew part, scaled by θ/sin θ.
            let w = Vector3::new(
                re[(2, 1)] - re[(1, 2)],
                re[(0, 2)] - re[(2, 0)],
                re[(1, 0)] - re[(0, 1)],
            ) * 0.5;
            let c = ((re.trace() - 1.0) / 2.0).clamp(-1.0, 1.0);
            let s = w.norm();
            let th = s.atan2(c);
            let dr = if s > 1e-12 { w * (th / s) } else { w };
            if dp.norm().max(dr.norm()) < 1e-14 {
                break;
            }
            let mut jn = j;
            for r in 0..3 {
                for k in 0..6 {
                    jn[(r, k)] /= l;
                }
            }
            let e = sixr_core::nalgebra::Vector6::new(dp[0], dp[1], dp[2], dr[0], dr[1], dr[2]);
            // Damped least squares far away, plain Newton near a root (damping would
            // slow convergence to a crawl at near-singular roots).
            let dq = if it >= 30 || dp.norm().max(dr.norm()) < 1e-6 {
                jn.lu().solve(&e)
            } else {
                let jt = jn.transpose();
                let h = jt * jn + sixr_core::nalgebra::Matrix6::identity() * 1e-6;
                h.lu().solve(&(jt * e))
            };
            let Some(dq) = dq else { break };
            let m = dq.amax();
            let f = if m > 0.3 { 0.3 / m } else { 1.0 };
            for k in 0..6 {
                q[k] += f * dq[k];
            }
        }
        if residual(robot, t, &q) < 1e-11 * l {
            let qw = q.map(|x| (x + PI).rem_euclid(2.0 * PI) - PI);
            if !found.iter().any(|s| joint_distance(s, &qw) < 1e-5) {
                found.push(qw);
            }
        }
    }
    found
}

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

fn builtin_spec(name: &str) -> RobotSpec {
    match name {
        "seed" => sixr_core::models::seed(),
        "puma560" => sixr_core::models::puma560(),
        "ur5" => sixr_core::models::ur5(),
        _ => sixr_core::models::irb2400(),
    }
}

fn builtin(name: &str) -> Robot {
    Robot::new(builtin_spec(name)).unwrap()
}

/// The same solution: within 1e-6 rad, or (near a singular pose, where the solution
/// set is a small blob) within 1e-3 rad with the residual below 1e-10·L along the
/// segment (GENERAL6R.md §7).
fn same(robot: &Robot, t: &Frame, x: &Joints, y: &Joints) -> bool {
    let d = joint_distance(x, y);
    d < 1e-6
        || (d < 1e-3
            && sixr_core::ik::general::same_solution(robot, t, x, y, 1e-10 * robot.scale()))
}

/// Every element of `want` is in `got` and (when `both`) every element of `got` in
/// `want`, with [`same`].
fn assert_same_set(
    robot: &Robot,
    t: &Frame,
    got: &[Joints],
    want: &[Joints],
    both: bool,
    what: &str,
) {
    for w in want {
        assert!(
            got.iter().any(|g| same(robot, t, g, w)),
            "{what}: reference solution {w:?} missing from {got:?}"
        );
    }
    if both {
        for g in got {
            assert!(
                want.iter().any(|w| same(robot, t, g, w)),
                "{what}: solution {g:?} not in the reference set {want:?}"
            );
        }
    }
}

fn valid_q(sol: &Solutions) -> Vec<Joints> {
    sol.valid().map(|(_, q)| *q).collect()
}

/// Configurations 1e-3, 1e-5 and 1e-7 rad from a singular one (det J = 0): Newton
/// on det J along a random direction from a random start finds a singular q_s, then
/// q_s is moved along the gradient of det J (the normal of the singular set, so that
/// σ_min grows linearly with the offset). Every third start instead puts the wrist
/// (θ5) at the offset from 0.
fn near_singular_configs(robot: &Robot, rng: &mut ChaCha8Rng, starts: usize) -> Vec<Joints> {
    let mut out = Vec::new();
    let det = |q: &Joints| fk::jacobian(robot, q).determinant() / robot.scale().powi(3);
    for k in 0..starts {
        let q0 = random_q(rng);
        let dir: Joints = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
        if k % 3 == 2 {
            for off in [1e-3, 1e-5, 1e-7] {
                let mut q = q0;
                q[4] = -robot.links()[4].offset + off;
                out.push(q);
            }
            continue;
        }
        let at = |s: f64| -> Joints { std::array::from_fn(|i| q0[i] + s * dir[i]) };
        let mut s = 0.0;
        for _ in 0..60 {
            let h = 1e-6;
            let d = (det(&at(s + h)) - det(&at(s - h))) / (2.0 * h);
            if d == 0.0 || !d.is_finite() {
                break;
            }
            s -= (det(&at(s)) / d).clamp(-0.3, 0.3);
        }
        let qs = at(s);
        if det(&qs).abs() > 1e-13 {
            continue;
        }
        let h = 1e-6;
        let grad: Joints = std::array::from_fn(|i| {
            let (mut a, mut b) = (qs, qs);
            a[i] += h;
            b[i] -= h;
            (det(&a) - det(&b)) / (2.0 * h)
        });
        let gn = grad.iter().map(|x| x * x).sum::<f64>().sqrt();
        if gn < 1e-6 {
            continue; // a degenerate (higher-order) singular point
        }
        for off in [1e-3, 1e-5, 1e-7] {
            out.push(std::array::from_fn(|i| qs[i] + off * grad[i] / gn));
        }
    }
    out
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
            let mut spec = builtin_spec(name);
            let l: f64 = spec.a.iter().chain(&spec.d).map(|x| x.abs()).sum();
            for i in 0..6 {
                spec.alpha[i] += rng.random_range(-eps..eps);
                spec.offset[i] += rng.random_range(-eps..eps);
                spec.a[i] += rng.random_range(-eps..eps) * l;
                spec.d[i] += rng.random_range(-eps..eps) * l;
            }
            let robot = Robot::new(spec).unwrap();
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
