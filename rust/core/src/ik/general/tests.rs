//! Unit tests of the general solver on published and random arms.

use super::*;
use crate::fk;
use crate::frame::Frame;
use crate::ik::general::linalg::{Lu, Square};
use crate::ik::general::params::{decomp_iters, SVD_EPS};
use crate::ik::general::twins::{normalised_jacobian, smallest_singular};
use crate::ik::polish::{self, pose_error};
use crate::ik::{flags, wrap, IkModel, IkOptions, Solutions, Status, ACCEPT};
use crate::robot::{Convention, Joints, Robot, RobotSpec};
use std::f64::consts::PI;

const DEG: f64 = PI / 180.0;

pub(super) fn manocha_canny() -> Robot {
    Robot::new(RobotSpec::new(
        Convention::Standard,
        [90.0, 1.0, 90.0, 1.0, 90.0, 1.0].map(|x| x * DEG),
        [0.3, 1.0, 0.0, 1.5, 0.0, 0.0],
        [0.0, 0.0, 0.2, 0.0, 0.0, 0.0],
    ))
    .unwrap()
}

fn contains(sol: &Solutions, q: &Joints, tol: f64) -> bool {
    sol.valid().any(|(_, s)| joint_distance(s, q) < tol)
}

#[test]
fn manocha_canny_pose_has_sixteen_solutions() {
    let robot = manocha_canny();
    let q0 = [
        -96.282174, -6.271594, 179.968920, 38.482593, 52.552947, -39.403227,
    ]
    .map(|x| x * DEG);
    let t = fk::forward(&robot, &q0);
    let model = IkModel::new(&robot);
    let prep = model.general_solver();
    assert!(!prep.is_special(), "rho {}", prep.rho());
    assert_eq!(prep.solve_set(&t).path, Path::Direct);
    let sol = prep.solve(&t);
    assert_eq!(sol.count(), 16, "{:?}", sol.q);
    assert_eq!(sol.status, Status::Ok);
    for k in 0..16 {
        assert!(sol.residual[k] <= 1e-10, "slot {k}: {}", sol.residual[k]);
        let r = polish::residual(&robot, &t, &sol.q[k]);
        assert!(r <= 1e-10, "slot {k}: FK residual {r}");
    }
    let others = [
        [
            2.516503, 108.072180, 112.047767, -10.522248, 0.007837, -0.106768,
        ],
        [
            -178.126250,
            108.197781,
            -147.738321,
            -5.693457,
            -164.677311,
            179.580674,
        ],
    ];
    // The published values have 6 decimals (degrees): 1e-6° ≈ 2e-8 rad.
    assert!(contains(&sol, &q0, 1e-7));
    for o in others {
        assert!(contains(&sol, &o.map(|x| x * DEG), 1e-6), "{o:?} missing");
    }
    // Slot order: sorted by q1, q2, ...
    for k in 1..16 {
        assert!(sol.q[k - 1][0] <= sol.q[k][0]);
    }
    assert!(sol.q[16..].iter().all(|q| q.iter().all(|v| v.is_nan())));
}

/// A random-ish general arm (modified DH, all lengths and twists nonzero).
fn general_arm(k: u64) -> Robot {
    let f = |i: u64| ((k * 31 + i) as f64 * 1.618_033_988_75).fract();
    let alpha = std::array::from_fn(|i| 0.3 + 2.5 * f(i as u64));
    let a = std::array::from_fn(|i| 0.1 + 0.8 * f(10 + i as u64));
    let d = std::array::from_fn(|i| -0.5 + f(20 + i as u64));
    Robot::new(RobotSpec::new(Convention::Modified, alpha, a, d)).unwrap()
}

/// The deflated 16×16 pencil has exactly the 24 eigenvalues of the companion pencil
/// minus the 8 spurious ±i (chordal distance), for QZ and the shifted-eig matrix.
#[test]
fn deflation_removes_exactly_the_spurious_roots() {
    for k in 0..6 {
        let robot = general_arm(k);
        let model = IkModel::new(&robot);
        let prep = model.general_solver();
        let df = model
            .general_arm()
            .deflation()
            .expect("general arm deflates");
        let q = [0.3, -1.1, 2.0, 0.7, -0.4, 1.9].map(|x: f64| x + 0.1 * k as f64);
        let (_, red) = prep.reduce(&fk::forward(&robot, &q));
        let [a, b, c] = red.pencil(0.0);
        let mut l0 = [[0.0; 24]; 24];
        let mut l1 = [[0.0; 24]; 24];
        for i in 0..12 {
            l0[i][12 + i] = 1.0;
            l1[i][i] = 1.0;
            for j in 0..12 {
                l0[12 + i][j] = -c[i][j];
                l0[12 + i][12 + j] = -b[i][j];
                l1[12 + i][12 + j] = a[i][j];
            }
        }
        let mut full = qz::Eig::<24>::default();
        assert!(qz::eigenvalues(&mut l0, &mut l1, 24, &mut full));
        let (mut p0, mut p1) = df.pencil(&a, &b, &c);
        let mut e16 = qz::Eig::<16>::default();
        assert!(qz::eigenvalues(&mut p0, &mut p1, 16, &mut e16));
        let ev = |ar: f64, ai: f64, be: f64| {
            let n = (ar * ar + ai * ai + be * be).sqrt();
            (ar / n, ai / n, be / n)
        };
        let chord = |x: (f64, f64, f64), y: (f64, f64, f64)| {
            (x.0 * y.2 - y.0 * x.2).hypot(x.1 * y.2 - y.1 * x.2)
        };
        let mut used = [false; 24];
        for j in 0..16 {
            let x = ev(e16.alphar[j], e16.alphai[j], e16.beta[j]);
            let (d, i) = (0..24)
                .filter(|i| !used[*i])
                .map(|i| {
                    (
                        chord(x, ev(full.alphar[i], full.alphai[i], full.beta[i])),
                        i,
                    )
                })
                .fold((f64::INFINITY, 0), |m, v| if v.0 < m.0 { v } else { m });
            assert!(
                d < 1e-7,
                "arm {k}: deflated eigenvalue {j} unmatched ({d:e})"
            );
            used[i] = true;
        }
        for i in (0..24).filter(|i| !used[*i]) {
            let mu = qz::imag_measure(full.alphar[i], full.alphai[i], full.beta[i]);
            assert!(
                (mu - 1.0).abs() < 1e-6,
                "arm {k}: removed eigenvalue with μ = {mu}"
            );
        }
        // Shifted-eig matrix: same 16 finite eigenvalues in x (γ = 0 here).
        let lu = linalg::Lu::new(a);
        let mut h = df.matrix(&lu, &b, &c);
        let (mut wr, mut wi) = ([0.0; 16], [0.0; 16]);
        assert!(eigen::eigenvalues(&mut h, 16, &mut wr, &mut wi));
        for j in 0..16 {
            let x = ev(wr[j], wi[j], 1.0);
            let d = (0..16)
                .map(|i| chord(x, ev(e16.alphar[i], e16.alphai[i], e16.beta[i])))
                .fold(f64::INFINITY, f64::min);
            assert!(
                d < 1e-7,
                "arm {k}: eig eigenvalue {j} not among the QZ ones ({d:e})"
            );
        }
    }
}

/// `polish = false` returns the raw eigenvalue candidates: residuals at least the
/// polished ones, the same solution set on a general arm.
#[test]
fn unpolished_candidates_are_raw_and_complete() {
    let robot = general_arm(3);
    let model = IkModel::new(&robot);
    let prep = model.general_solver();
    let opts = IkOptions {
        polish: false,
        ..IkOptions::default()
    };
    for k in 0..8 {
        let q = [0.3, -1.1, 2.0, 0.7, -0.4, 1.9].map(|x: f64| x * (1.0 + 0.2 * k as f64));
        let t = fk::forward(&robot, &q);
        let raw = prep.solve_opts(&t, &opts);
        let pol = prep.solve(&t);
        assert_eq!(raw.count(), pol.count(), "pose {k}");
        assert!(contains(&raw, &q, 1e-9), "pose {k}");
        for (i, x) in raw.valid() {
            let r = polish::residual(&robot, &t, x);
            assert!((r - raw.residual[i]).abs() <= 1e-14 * robot.scale());
            assert!(r <= 1e-10 * robot.scale());
        }
    }
}

/// Approximate mode on a pose out of reach: status Approximate, every slot a local
/// minimum of the pose error (gradient Jᵀe ≈ 0) whose residual is its FK deviation,
/// sorted by deviation; `max_deviation` below the smallest deviation empties it; a
/// reachable pose is unaffected.
#[test]
fn approximate_mode_returns_nearest_configurations() {
    let robot = general_arm(1);
    let model = IkModel::new(&robot);
    let prep = model.general_solver();
    let l = robot.scale();
    let mut t = fk::forward(&robot, &[0.2, 0.5, -0.3, 1.0, 0.4, -0.8]);
    t.pos *= 3.0 * l / t.pos.norm(); // three times the scale away: out of reach
    assert_eq!(prep.solve(&t).count(), 0);
    let opts = IkOptions {
        approximate: true,
        ..IkOptions::default()
    };
    let sol = prep.solve_opts(&t, &opts);
    assert_eq!(sol.status, Status::Approximate);
    let n = sol.count();
    assert!(n >= 1);
    let dist = t.pos.norm() - l; // no point of the arm is farther than L from the base
    for k in 0..n {
        assert_eq!(
            sol.flags[k] & (flags::VALID | flags::APPROXIMATE),
            flags::VALID | flags::APPROXIMATE
        );
        let q = sol.q[k];
        let r = polish::residual(&robot, &t, &q);
        assert!((r - sol.residual[k]).abs() < 1e-9 * l, "slot {k}");
        assert!(
            r >= dist,
            "slot {k}: deviation {r} below the distance bound {dist}"
        );
        let (at, mut j) = fk::forward_with_jacobian(&robot, &q);
        let mut e = pose_error(&t, &at);
        for i in 0..3 {
            e[i] /= l;
            for c in 0..6 {
                j[(i, c)] /= l;
            }
        }
        let g = j.transpose() * e;
        assert!(
            g.amax() < 1e-6 * e.norm().max(1e-12),
            "slot {k}: gradient {:e}",
            g.amax()
        );
        if k > 0 {
            assert!(sol.residual[k] >= sol.residual[k - 1]);
        }
    }
    let tight = IkOptions {
        max_deviation: 0.5 * sol.residual[0],
        ..opts
    };
    assert_eq!(prep.solve_opts(&t, &tight).count(), 0);
    let reachable = fk::forward(&robot, &[0.2, 0.5, -0.3, 1.0, 0.4, -0.8]);
    let a = prep.solve_opts(&reachable, &opts);
    let b = prep.solve(&reachable);
    assert_eq!(a.count(), b.count());
    assert!(a.flags[..a.count()]
        .iter()
        .all(|f| f & flags::APPROXIMATE == 0));
}

/// A singular configuration of `robot` whose Jacobian null vector has no θ3
/// component (the five columns other than joint 3's are dependent; codimension 2):
/// minimum-norm Gauss–Newton on `J₋₃(q) c = 0`, `c·c₀ = 1` from `q` (J with the
/// position rows ÷ L). Returns `q_s` and the unit null vector `n` (`n[2] = 0`).
fn fold_without_theta3(robot: &Robot, mut q: Joints) -> Option<(Joints, Joints)> {
    use nalgebra::{DMatrix, DVector};
    let sub = |q: &Joints| {
        let j = normalised_jacobian(robot, q);
        DMatrix::from_fn(6, 5, |r, c| j[(r, if c < 2 { c } else { c + 1 })])
    };
    let svd = sub(&q).try_svd(false, true, SVD_EPS, decomp_iters(5))?;
    let vt = svd.v_t?;
    let im = svd.singular_values.imin();
    let c0 = DVector::from_fn(5, |i, _| vt[(im, i)]);
    let mut c = c0.clone();
    let f = |q: &Joints, c: &DVector<f64>| {
        let r = sub(q) * c;
        DVector::from_fn(7, |i, _| if i < 6 { r[i] } else { c.dot(&c0) - 1.0 })
    };
    for _ in 0..40 {
        let r = f(&q, &c);
        if r.norm() < 1e-15 {
            break;
        }
        let h = 1e-7;
        let mut jm = DMatrix::zeros(7, 11);
        for i in 0..11 {
            let (mut qp, mut cp, mut qm, mut cm) = (q, c.clone(), q, c.clone());
            if i < 6 {
                qp[i] += h;
                qm[i] -= h;
            } else {
                cp[i - 6] += h;
                cm[i - 6] -= h;
            }
            jm.set_column(i, &((f(&qp, &cp) - f(&qm, &cm)) / (2.0 * h)));
        }
        let step = jm.pseudo_inverse(1e-12).ok()? * r;
        for i in 0..6 {
            q[i] -= step[i].clamp(-0.3, 0.3);
        }
        for i in 0..5 {
            c[i] -= step[6 + i];
        }
    }
    if f(&q, &c).norm() > 1e-13 {
        return None;
    }
    let cn = c.norm();
    let n: Joints = std::array::from_fn(|i| match i {
        0 | 1 => c[i] / cn,
        2 => 0.0,
        _ => c[i - 1] / cn,
    });
    Some((q, n))
}

/// Fold pairs that share θ3: at 1e-4 along the null vector `n` (n₃ = 0) from a
/// singular configuration `q_s`, the pose has two solutions `q_s ± 1e-4 n` (up to
/// O(1e-8)) whose θ3 differ by O(1e-8) only. The eigenproblem sees one double root,
/// back-substitution one point between the two, where Newton stalls: without the
/// twin search (from stalled candidates as well as from weak solutions) the pair is
/// lost. Expected solutions: `q` itself and its mirror `q_s − 1e-4 n` polished by
/// plain Newton, two distinct solutions by the segment test of the blob merge.
#[test]
fn fold_pairs_sharing_theta3_are_both_found() {
    let (mut poses, mut missed_without) = (0, 0);
    for k in 0..6 {
        let robot = general_arm(k);
        let l = robot.scale();
        let model = IkModel::new(&robot);
        let prep = model.general_solver();
        let bare = model.general_solver().without_twin_search();
        for (start, tilt) in [(0, 0.0), (1, 0.0), (2, 0.1), (3, 0.1)] {
            let f = |i: u64| (((k * 6 + i) * 7 + start) as f64 * 0.913).sin();
            let q0: Joints = std::array::from_fn(|i| 3.0 * f(i as u64));
            let Some((qs, n)) = fold_without_theta3(&robot, q0) else {
                continue;
            };
            let j = normalised_jacobian(&robot, &qs);
            let Some(sv) = j
                .try_svd(false, false, SVD_EPS, decomp_iters(6))
                .map(|s| s.singular_values)
            else {
                panic!("arm {k}: SVD of J̃ did not converge");
            };
            assert!(sv.min() < 1e-12 * sv.max(), "arm {k}: q_s not singular");
            assert!((j * nalgebra::Vector6::from(n)).norm() < 1e-12);
            // q = q_s + off·(n + tilt·w) and its mirror q_s + off·(−n + tilt·w'),
            // w' = w − 2(w·n)n: the same pose up to O(off²·tilt + off³).
            let w: Joints = std::array::from_fn(|i| f(10 + i as u64));
            let wn: f64 = (0..6).map(|i| w[i] * n[i]).sum();
            let off = 1e-4;
            let q: Joints = std::array::from_fn(|i| qs[i] + off * (n[i] + tilt * w[i]));
            let t = fk::forward(&robot, &q);
            let mut twin: Joints =
                std::array::from_fn(|i| qs[i] + off * (-n[i] + tilt * (w[i] - 2.0 * wn * n[i])));
            let r = polish::newton(&robot, &t, &mut twin, 20, 1e-15 * l);
            let what = format!("arm {k} start {start}");
            // q − twin ≈ 2·off·(1 + tilt w·n)·n (to O(tilt·off) relative): the other
            // root of the fold, not q again and not another solution.
            let dq: Joints = std::array::from_fn(|i| wrap(q[i] - twin[i]));
            let sep = dq.iter().map(|x| x * x).sum::<f64>().sqrt();
            if r > 1e-13 * l || sep < 1e-9 {
                continue; // the mirror was outside the twin's basin
            }
            let along = (0..6).map(|i| dq[i] * n[i]).sum::<f64>().abs() / sep;
            assert!(sep > off && sep < 4.0 * off, "{what}: separation {sep:e}");
            assert!(along > 0.99, "{what}: q − twin at cos {along} to n");
            assert!(
                (wrap(q[2] - twin[2])).abs() < 2e-7,
                "{what}: θ3 differ by {:e}",
                wrap(q[2] - twin[2])
            );
            assert!(
                !same_solution(&robot, &t, &q, &twin, ACCEPT * l),
                "{what}: the pair is one blob"
            );
            let sol = prep.solve(&t);
            for (i, x) in sol.valid() {
                assert!(
                    polish::residual(&robot, &t, x) <= ACCEPT * l,
                    "{what}: slot {i}"
                );
            }
            for (name, x) in [("q", &q), ("twin", &twin)] {
                let d = sol
                    .valid()
                    .map(|(_, s)| joint_distance(s, x))
                    .fold(f64::INFINITY, f64::min);
                assert!(d < 1e-8, "{what}: {name} missing (nearest {d:e})");
            }
            let b = bare.solve(&t);
            if !(contains(&b, &q, 1e-8) && contains(&b, &twin, 1e-8)) {
                missed_without += 1;
            }
            poses += 1;
        }
    }
    assert!(poses >= 16, "only {poses} fold poses built");
    // The poses exercise the twin search: the direct candidates alone lose a twin.
    assert!(missed_without >= 3, "{missed_without} of {poses}");
    eprintln!("{poses} fold pairs, {missed_without} incomplete without the twin search");
}

/// `smallest_singular` (inverse and power iteration on LU factors) against
/// nalgebra's SVD on matrices `U diag(σ) Vᵀ` with σ_min/σ_max from 1e-3 to 1e-14
/// (random orthogonal U, V from QR): the right vector to 1e-9 (up to sign), the
/// left vector to 1e-9, the ratio to 1e-4 relative plus 1e-14 (σ_max by power
/// iteration, σ_min to rounding ε σ_max; the threshold it meets is a round 1e-3).
#[test]
fn smallest_singular_matches_the_svd() {
    use nalgebra::Matrix6;
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut rnd = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    for k in 0..40 {
        let u = Matrix6::<f64>::from_fn(|_, _| rnd()).qr().q();
        let v = Matrix6::<f64>::from_fn(|_, _| rnd()).qr().q();
        let ratio = 10f64.powf(-3.0 - 11.0 * (k as f64) / 39.0);
        // σ = 2.0, 1.3, 0.9, 0.5, 0.2 and the small one.
        let s = nalgebra::Vector6::new(2.0, 1.3, 0.9, 0.5, 0.2, 2.0 * ratio);
        let m = u * Matrix6::from_diagonal(&s) * v.transpose();
        let a: Square<6> = std::array::from_fn(|i| std::array::from_fn(|c| m[(i, c)]));
        let (n, uu, r) = smallest_singular(&a, &Lu::new(a)).expect("regular LU");
        let dn = (0..6).map(|i| n[i] * v[(i, 5)]).sum::<f64>().abs();
        let du = (0..6).map(|i| uu[i] * u[(i, 5)]).sum::<f64>().abs();
        assert!(1.0 - dn < 1e-9, "matrix {k}: right vector |cos| {dn}");
        assert!(1.0 - du < 1e-9, "matrix {k}: left vector |cos| {du}");
        assert!(
            (r - ratio).abs() < 1e-4 * ratio + 1e-14,
            "matrix {k}: ratio {r:e} vs {ratio:e}"
        );
    }
}

/// A fold pair 1.5e-6 apart (the harness arm "random general 1" of
/// tests/singular_cases.py, q 1e-6 from its θ5 fold, σ_min(J̃) = 8.2e-8): both roots
/// come back. The eigenproblem's candidate of q's root had a raw residual below the
/// polish bar (1e-13·L) but, that weakly conditioned, lay ~1e-6 from its root; its
/// uncertainty radius then covered the twin and the two were merged into the twin.
/// Expected values: the generating q (its FK is the target) and its twin (a second
/// root within 2e-6 of q, both of residual ≤ 1e-14·L).
#[test]
fn weak_candidates_are_polished_so_fold_twins_stay_apart() {
    let frame = |r: [f64; 9], p: [f64; 3]| {
        Frame::from_row_major(&[
            r[0], r[1], r[2], p[0], r[3], r[4], r[5], p[1], r[6], r[7], r[8], p[2], 0.0, 0.0, 0.0,
            1.0,
        ])
    };
    let mut spec = RobotSpec::new(
        Convention::Modified,
        [
            -2.2657606317718715,
            0.9658587269936407,
            1.8901647414438865,
            2.0030230576294743,
            -0.2596826115329569,
            -1.7586514317943165,
        ],
        [
            -0.4998361168804255,
            0.1009230242620881,
            0.32627581315209364,
            -0.8218157356156446,
            0.9380822529456735,
            -0.46430415989227514,
        ],
        [
            0.1778471629826438,
            -0.9614842916297306,
            0.25876695787951187,
            -0.2947071258816671,
            -0.41467038664905964,
            0.36410552961751186,
        ],
    );
    spec.offset = [
        -0.3609483513799051,
        -0.4831592375293826,
        -0.7640509976480376,
        0.7386739441204174,
        -0.44278332200366843,
        -0.5893432407844027,
    ];
    spec.base = frame(
        [
            -0.15991639367167287,
            0.8699231368307234,
            -0.46654097680872697,
            -0.9858804541205495,
            -0.16452837997511754,
            0.031147108466477898,
            -0.0496636408059835,
            0.464934563341292,
            0.8839510023709098,
        ],
        [
            0.05480654907738036,
            -0.9104770089658498,
            -0.7014714279744423,
        ],
    );
    spec.tool = frame(
        [
            -0.868817889086325,
            0.4367463288446198,
            0.23325548191699497,
            0.23762089643795598,
            0.7810922469325958,
            -0.5774350278237463,
            -0.4343866770282032,
            -0.4462595052461469,
            -0.7824069713377173,
        ],
        [
            0.08122311226325851,
            0.13551229822888833,
            -0.07645605842641112,
        ],
    );
    let robot = Robot::new(spec).unwrap();
    let l = robot.scale();
    let q: Joints = [
        -2.085300036448107,
        1.0518996148545492,
        -1.1410918238405756,
        -2.862591179329237,
        2.118992890586913,
        3.1342962442868334,
    ];
    let t = fk::forward(&robot, &q);
    let model = IkModel::new(&robot);
    let sol = model.general_solver().solve(&t);
    let near: Vec<(f64, f64)> = sol
        .valid()
        .map(|(_, s)| (joint_distance(s, &q), polish::residual(&robot, &t, s)))
        .filter(|(d, _)| *d < 2e-6)
        .collect();
    assert_eq!(near.len(), 2, "fold pair near q: {near:?}");
    assert!(near.iter().any(|(d, _)| *d < 1e-8), "q missing: {near:?}");
    assert!(
        near.iter().any(|(d, _)| *d > 1e-6),
        "twin missing: {near:?}"
    );
    assert!(near.iter().all(|(_, r)| *r <= 1e-14 * l), "{near:?}");
}

/// The seed robot with its elbow exactly at θ3 = π: J̃ has two zero singular values
/// (the elbow continuum θ2 − θ4 = const and a second null direction), so the null
/// vectors move every joint and "agree on the joints the pose fixes" held for any two
/// entries: the general solver merged the two wrist flips into one representative.
/// Expected values: the spherical closed form (another solver) — each of its
/// continua (θ1, θ3, θ5, θ6 and θ2 − θ4 fixed) has a general-solver representative.
#[test]
fn seed_elbow_at_pi_keeps_both_wrist_flips() {
    let robot = Robot::new(crate::models::seed()).unwrap();
    let q: Joints = [
        -2.5355333111529417,
        -1.4101509366218394,
        PI,
        1.8529682264392129,
        -0.6577632855759075,
        -1.9404613246937439,
    ];
    let t = fk::forward(&robot, &q);
    let model = IkModel::new(&robot);
    let closed = crate::ik::Solver::new(&model, crate::ik::SolverKind::Spherical)
        .unwrap()
        .solve(&t, None, &IkOptions::default());
    let general = model.general_solver().solve(&t);
    let key = |s: &Joints| [s[0], s[2], s[4], s[5], s[1] - s[3]];
    let same = |a: &Joints, b: &Joints| {
        key(a)
            .iter()
            .zip(key(b))
            .all(|(x, y)| wrap(x - y).abs() < 1e-6)
    };
    let mut flips = 0;
    for (_, c) in closed.valid() {
        assert!(
            general.valid().any(|(_, g)| same(c, g)),
            "closed-form continuum {c:?} has no general-solver representative"
        );
        flips += usize::from(c[4] > 0.0);
    }
    assert!(
        flips > 0 && closed.valid().any(|(_, c)| c[4] < 0.0),
        "both flips"
    );
    for (_, g) in general.valid() {
        assert!(polish::residual(&robot, &t, g) <= ACCEPT * robot.scale());
    }
}
