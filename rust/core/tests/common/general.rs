//! Helpers of the general-solver tests: random general arms, an independent solver
//! (Newton from many random starts), solution-set comparison, near-singular
//! configurations, the built-in arms.

use super::{random_frame, random_q};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sixr_core::ik::general::joint_distance;
use sixr_core::ik::polish::residual;
use sixr_core::ik::{polish, wrap, IkModel, Solutions};
use sixr_core::nalgebra::Vector3;
use sixr_core::{fk, Convention, Frame, Joints, Robot, RobotSpec};
use std::f64::consts::PI;

/// Poses per random-arm test: `SIXR_IK_GENERAL_N`, else `default`.
pub(crate) fn knob(default: usize) -> usize {
    super::env_usize("SIXR_IK_GENERAL_N").unwrap_or(default)
}

pub(crate) fn random_arm(rng: &mut ChaCha8Rng, unit: f64, conv: Convention) -> Robot {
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

fn wrap_pi(x: f64) -> f64 {
    (x + PI).rem_euclid(2.0 * PI) - PI
}

pub(crate) fn contains(sol: &Solutions, q: &Joints, tol: f64) -> bool {
    sol.valid().any(|(_, s)| joint_distance(s, q) < tol)
}

pub(crate) fn check_sound(robot: &Robot, t: &Frame, sol: &Solutions, what: &str) {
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
    // Two slots closer than 1e-6 rad are one solution unless the pose error rises
    // between them (FK at the midpoint above 10× both slots' residuals plus the
    // rounding of FK, 16ε·L): the two roots of a fold s apart are separated by a
    // ridge ~κ s²/4 and can be closer than 1e-6 (the closed forms return Puma
    // shoulder pairs 8.8e-7 apart at 1e-7 rad from the fold).
    for i in 0..sol.count() {
        for j in 0..i {
            let (a, b) = (&sol.q[i], &sol.q[j]);
            if joint_distance(a, b) > 1e-6 {
                continue;
            }
            let mid: Joints = std::array::from_fn(|k| a[k] + 0.5 * wrap_pi(b[k] - a[k]));
            let level =
                10.0 * residual(robot, t, a).max(residual(robot, t, b)) + 16.0 * f64::EPSILON * l;
            assert!(
                residual(robot, t, &mid) > level,
                "{what}: duplicate slots {i}, {j}"
            );
        }
    }
}

/// An independent solver: Newton (damped least squares) from many random starts.
pub(crate) fn multistart(robot: &Robot, t: &Frame, starts: usize, seed: u64) -> Vec<Joints> {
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

pub(crate) fn builtin_spec(name: &str) -> RobotSpec {
    match name {
        "seed" => sixr_core::models::seed(),
        "puma560" => sixr_core::models::puma560(),
        "ur5" => sixr_core::models::ur5(),
        _ => sixr_core::models::irb2400(),
    }
}

/// Built-in `name` with every twist and offset moved by U(±eps) rad and every length
/// by U(±eps)·L (a calibrated arm).
pub(crate) fn calibrated(name: &str, eps: f64, rng: &mut ChaCha8Rng) -> Robot {
    let mut spec = builtin_spec(name);
    let l: f64 = spec.a.iter().chain(&spec.d).map(|x| x.abs()).sum();
    for i in 0..6 {
        spec.alpha[i] += rng.random_range(-eps..eps);
        spec.offset[i] += rng.random_range(-eps..eps);
        spec.a[i] += rng.random_range(-eps..eps) * l;
        spec.d[i] += rng.random_range(-eps..eps) * l;
    }
    Robot::new(spec).unwrap()
}

pub(crate) fn builtin(name: &str) -> Robot {
    Robot::new(builtin_spec(name)).unwrap()
}

/// The same solution: within 1e-6 rad, or (near a singular pose, where the solution
/// set is a small blob) within 1e-3 rad with the residual below 1e-10·L along the
/// segment (GENERAL6R.md §7).
pub(crate) fn same(robot: &Robot, t: &Frame, x: &Joints, y: &Joints) -> bool {
    let d = joint_distance(x, y);
    d < 1e-6
        || (d < 1e-3
            && sixr_core::ik::general::same_solution(robot, t, x, y, 1e-10 * robot.scale()))
}

/// Every element of `want` is in `got` and (when `both`) every element of `got` in
/// `want`, with [`same`].
pub(crate) fn assert_same_set(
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

pub(crate) fn valid_q(sol: &Solutions) -> Vec<Joints> {
    sol.valid().map(|(_, q)| *q).collect()
}

/// Configurations 1e-3, 1e-5 and 1e-7 rad from a singular one (det J = 0): Newton
/// on det J along a random direction from a random start finds a singular q_s, then
/// q_s is moved along the gradient of det J (the normal of the singular set, so that
/// σ_min grows linearly with the offset). Every third start instead puts the wrist
/// (θ5) at the offset from 0.
pub(crate) fn near_singular_configs(
    robot: &Robot,
    rng: &mut ChaCha8Rng,
    starts: usize,
) -> Vec<Joints> {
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

/// True when a valid slot of the general solver's solution of `fk(q)` is q's branch,
/// by the rule of `examples/ik_general_folds.rs`: within `max(1e-9, 1e-13/σ_min(J̃(q)))`
/// of q and, beyond 1e-7, joined to q by solutions ([`polish::on_valley`]). Every slot
/// is FK-checked first ([`check_sound`], `what` names the pose in its messages).
pub(crate) fn has_branch(robot: &Robot, q: &Joints, what: &str) -> bool {
    let t = fk::forward(robot, q);
    let sol = IkModel::new(robot).general_solver().solve(&t);
    check_sound(robot, &t, &sol, what);
    let tol = (1e-13 / polish::sigma_min(robot, q)).max(1e-9);
    let found = sol.valid().any(|(_, s)| {
        let dq: Joints = std::array::from_fn(|j| wrap(s[j] - q[j]));
        let d = dq.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        d <= tol && (d <= 1e-7 || polish::on_valley(robot, &t, q, &dq))
    });
    found
}
