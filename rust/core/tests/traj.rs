#![allow(clippy::unwrap_used, clippy::expect_used)]
//! Invariants of every trajectory method on seeded random moves: positive duration,
//! no NaN, end states met, continuity at every breakpoint as promised, sampling equal
//! to pointwise evaluation, exact peaks bounding dense samples, and time scaling that
//! meets the limits with one joint exactly at one of them. `SIXR_TEST_N` sets the
//! number of random cases per method (default 300); failures print the case.

mod common;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sixr_core::traj::{self, limits, EndCondition, HybridParams, Limits, Pp, ViaVelocities};

/// Random cases per test: `SIXR_TEST_N` / 100, else `default` (at least 1).
fn cases(default: usize) -> usize {
    common::env_usize("SIXR_TEST_N")
        .map(|n| n / 100)
        .unwrap_or(default)
        .max(1)
}

fn vec(rng: &mut ChaCha8Rng, n: usize, r: f64) -> Vec<f64> {
    (0..n).map(|_| rng.random_range(-r..r)).collect()
}

fn times(rng: &mut ChaCha8Rng, k: usize) -> Vec<f64> {
    let mut t = vec![0.0];
    for _ in 1..k {
        let last = *t.last().unwrap();
        t.push(last + rng.random_range(0.1..1.5));
    }
    t
}

/// One random trajectory of `method`, its continuity class (derivative orders that
/// must be continuous: 1 = position, 2 = velocity, 3 = acceleration), and the rest
/// states it must meet: (q at 0, q at T) when it is rest to rest, or the points.
struct Case {
    what: String,
    pp: Pp,
    continuous: usize,
    ends: Option<(Vec<f64>, Vec<f64>)>,
    points: Option<(Vec<f64>, Vec<f64>)>,
}

fn build(method: usize, rng: &mut ChaCha8Rng) -> Case {
    let n = rng.random_range(1..8);
    let z = vec![0.0; n];
    let (q0, qf) = (vec(rng, n, 3.0), vec(rng, n, 3.0));
    let dur = rng.random_range(0.2..8.0);
    let k = rng.random_range(2..8);
    let pts = vec(rng, k * n, 3.0);
    let ts = times(rng, k);
    let blend = rng.random_range(0.01..0.5);
    let switch = rng.random_range(0.01..0.99);
    let what = format!("method {method}, n {n}, q0 {q0:?}, qf {qf:?}, T {dur}, points {pts:?}, times {ts:?}, blend {blend}, switch {switch}");
    let rest = Some((q0.clone(), qf.clone()));
    let through = Some((pts.clone(), ts.clone()));
    let (pp, continuous, ends, points) = match method {
        0 => (traj::cubic(&q0, &qf, dur, &z, &z).unwrap(), 3, rest, None),
        1 => (
            traj::quintic(&q0, &qf, dur, &z, &z, &z, &z).unwrap(),
            3,
            rest,
            None,
        ),
        2 => (traj::lspb(&q0, &qf, dur, blend).unwrap(), 2, rest, None),
        3 => (
            traj::hybrid(&q0, &qf, dur, HybridParams { switch, blend }).unwrap(),
            3,
            rest,
            None,
        ),
        4 => {
            let pp = traj::via_cubic(&pts, n, &ts, ViaVelocities::Heuristic, &z, &z).unwrap();
            (pp, 2, None, through)
        }
        5 => {
            let v = ViaVelocities::Continuous(EndCondition::Clamped);
            (
                traj::via_cubic(&pts, n, &ts, v, &z, &z).unwrap(),
                3,
                None,
                through,
            )
        }
        6 => (
            traj::bspline_interp(&pts, n, &ts, 5, &z, &z, &z, &z).unwrap(),
            3,
            None,
            through,
        ),
        _ => {
            let deg = rng.random_range(1..8);
            let extra = rng.random_range(0..4);
            let ctrl = vec(rng, (deg + 1 + extra) * n, 3.0);
            let nb = ctrl.len() / n - deg + 1;
            let breaks = times(rng, nb);
            (
                traj::bspline_control(&ctrl, n, &breaks, deg).unwrap(),
                deg.min(3),
                None,
                None,
            )
        }
    };
    Case {
        what,
        pp,
        continuous,
        ends,
        points,
    }
}

#[test]
fn invariants_of_random_trajectories() {
    let mut rng = ChaCha8Rng::seed_from_u64(20261213);
    for method in 0..8 {
        for _ in 0..cases(300) {
            let c = build(method, &mut rng);
            let (pp, what) = (&c.pp, &c.what);
            let n = pp.n_joints();
            assert!(pp.duration() > 0.0, "{what}");
            // Dense sampling: no NaN, and the same as pointwise evaluation.
            let m = 501;
            let t: Vec<f64> = (0..m)
                .map(|i| -0.1 + 1.2 * pp.duration() * i as f64 / (m - 1) as f64)
                .collect();
            let mut out = vec![vec![0.0; m * n]; 4];
            {
                let [q, qd, qdd, qddd] = &mut out[..] else {
                    unreachable!()
                };
                pp.sample(&t, q, qd, qdd, qddd).unwrap();
            }
            assert!(out.iter().flatten().all(|v| v.is_finite()), "{what}");
            for i in [0, 37, 250, 500] {
                let e = pp.eval(t[i]);
                for (k, ek) in [e.0, e.1, e.2, e.3].iter().enumerate() {
                    assert_eq!(&out[k][i * n..(i + 1) * n], &ek[..], "{what}");
                }
            }
            // End states.
            if let Some((q0, qf)) = &c.ends {
                let (a, ad, add, _) = pp.eval(0.0);
                let (b, bd, bdd, _) = pp.eval(pp.duration());
                for j in 0..n {
                    assert!(
                        (a[j] - q0[j]).abs() < 1e-12 && (b[j] - qf[j]).abs() < 1e-11,
                        "{what}"
                    );
                    assert!(ad[j].abs() < 1e-10 && bd[j].abs() < 1e-9, "{what}");
                    if method == 1 || method == 3 {
                        let scale = (qf[j] - q0[j]).abs() / (pp.duration() * pp.duration());
                        assert!(add[j].abs() < 1e-9 * (1.0 + scale), "{what}");
                        assert!(bdd[j].abs() < 1e-9 * (1.0 + scale), "{what}");
                    }
                }
            }
            if let Some((pts, ts)) = &c.points {
                for (i, &ti) in ts.iter().enumerate() {
                    let (q, _, _, _) = pp.eval(ti);
                    for j in 0..n {
                        assert!((q[j] - pts[i * n + j]).abs() < 1e-10, "{what}");
                    }
                }
            }
            // Continuity as promised, relative to the size of each derivative.
            let pk = limits::peaks(pp);
            let jm = pp.jumps();
            let qmax = out[0].iter().fold(1.0f64, |a, v| a.max(v.abs()));
            let mags = [qmax, max_of(&pk.value[0]), max_of(&pk.value[1])];
            for o in 0..c.continuous {
                assert!(
                    jm[o] <= 1e-9 * (1.0 + mags[o]),
                    "order {o} jump {} {what}",
                    jm[o]
                );
            }
            // Exact peaks bound the dense samples (and are finite where continuous).
            for o in 0..3 {
                for j in 0..n {
                    let dense = (0..m)
                        .map(|i| out[o + 1][i * n + j].abs())
                        .fold(0.0, f64::max);
                    assert!(pk.value[o][j] >= dense * (1.0 - 1e-12) - 1e-12, "{what}");
                    if o < c.continuous {
                        assert!(pk.value[o][j].is_finite(), "{what}");
                    }
                }
            }
        }
    }
}

fn max_of(v: &[f64]) -> f64 {
    v.iter()
        .copied()
        .filter(|x| x.is_finite())
        .fold(0.0, f64::max)
}

#[test]
fn scaling_meets_limits_tightly() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for method in 0..8 {
        for _ in 0..cases(100) {
            let c = build(method, &mut rng);
            let (pp, what) = (&c.pp, &c.what);
            let n = pp.n_joints();
            let lim = Limits {
                vmax: Some((0..n).map(|_| rng.random_range(0.1..3.0)).collect()),
                amax: (c.continuous >= 2)
                    .then(|| (0..n).map(|_| rng.random_range(0.5..10.0)).collect()),
                jmax: (c.continuous >= 3)
                    .then(|| (0..n).map(|_| rng.random_range(1.0..50.0)).collect()),
            };
            let moves = limits::peaks(pp).value[0].iter().any(|v| *v > 0.0);
            let (s, k) = limits::scaled(pp, &lim).unwrap();
            if !moves {
                assert_eq!(k, 1.0, "{what}");
                continue;
            }
            assert!(
                (s.duration() - k * pp.duration()).abs() <= 1e-12 * s.duration(),
                "{what}"
            );
            let r = limits::check(&s, &lim).unwrap();
            let worst = r
                .kinds
                .iter()
                .flatten()
                .map(|kr| kr.ratio)
                .fold(0.0, f64::max);
            assert!(worst <= 1.0 + 1e-9, "worst {worst} {what}");
            assert!(worst >= 1.0 - 1e-9, "not tight: {worst} {what}");
        }
    }
}

/// Issue 16 §7: durations and time spans that the monomial coefficients cannot carry
/// are refused naming the argument; within the documented range (`h^m` in [1e-288,
/// 1e289], traj::check_span) the move still ends where it should.
#[test]
fn extreme_spans_are_refused_by_name_or_exact() {
    let param = |e: sixr_core::Error| match e {
        sixr_core::Error::InvalidArgument { param, .. } => param,
        other => panic!("{other}"),
    };
    // cubic: degree 3, spans 1e-96 … 1e96; quintic: degree 5, 1e-57.6 … 1e57.8.
    for t in [1e-300, 1e-100, 1e103, 1e200] {
        let e = traj::cubic(&[0.0], &[1.0], t, &[0.0], &[0.0]).unwrap_err();
        assert_eq!(param(e), "duration", "cubic over {t}");
    }
    for t in [1e-60, 1e60, 1e100] {
        let e = traj::quintic(&[0.0], &[1.0], t, &[0.0], &[0.0], &[0.0], &[0.0]).unwrap_err();
        assert_eq!(param(e), "duration", "quintic over {t}");
    }
    for t in [1e-90, 1e-30, 1e30, 1e90] {
        let pp = traj::cubic(&[0.0], &[1.0], t, &[0.0], &[0.0]).unwrap();
        let (q, qd, _, _) = pp.eval(t);
        assert!(
            (q[0] - 1.0).abs() <= 1e-12,
            "cubic over {t} ends at {}",
            q[0]
        );
        assert!(
            qd[0].abs() <= 1e-12 / t,
            "cubic over {t}: end speed {}",
            qd[0]
        );
    }
    let e = traj::via_cubic(
        &[0.0, 1.0, 2.0],
        1,
        &[0.0, 1e-300, 2e-300],
        ViaVelocities::Heuristic,
        &[0.0],
        &[0.0],
    )
    .unwrap_err();
    assert_eq!(param(e), "times");
}
