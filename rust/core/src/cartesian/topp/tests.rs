//! Unit tests of the TOPP-RA re-timing (`cartesian::topp`).

use super::*;

const INF: f64 = f64::INFINITY;

fn line(sub: usize, vmax: f64, amax: f64, sd_max: f64) -> Retimed {
    retime(RetimeParams {
        breaks: &[0.0, 1.0],
        coefs: &[0.0, 2.0, 0.0, 0.0],
        n: 1,
        sub: &[sub],
        vmax: &[vmax],
        amax: &[amax],
        sd_max,
    })
    .unwrap()
}

#[test]
fn trapezoid_of_a_straight_joint_move() {
    // q = 2s: a 2 rad move at vmax 1, amax 2: ramps of 0.5 s (0.25 rad each),
    // cruise of 1.5 rad at 1 rad/s: 2.5 s. The grid is exact for constant q′.
    let r = line(4000, 1.0, 2.0, INF);
    let t = r.times[r.times.len() - 1];
    assert!((t - 2.5).abs() < 1e-3, "{t}");
    // Peak path speed ṡ = 0.5 (joint speed 1 rad/s).
    let peak = r.x.iter().cloned().fold(0.0, f64::max).sqrt();
    assert!((peak - 0.5).abs() < 1e-12);
    // Rest at both ends; q′ is constant, so the bounds are the exact peaks.
    assert!((r.speed_ratio - 1.0).abs() < 1e-9, "{}", r.speed_ratio);
    assert!((r.accel_ratio - 1.0).abs() < 1e-9, "{}", r.accel_ratio);
    assert_eq!(r.x[0], 0.0);
    assert_eq!(*r.x.last().unwrap(), 0.0);
}

#[test]
fn tool_speed_cap_and_composition() {
    // Cap ṡ at 0.25 (joint speed 0.5): ramps of 0.25 s, cruise 1.75 rad at
    // 0.5 rad/s = 3.5 s − … : total 2/0.5 + 0.5/2 = 4.25 s.
    let r = line(2000, 1.0, 2.0, 0.25);
    let t = *r.times.last().unwrap();
    assert!((t - 4.25).abs() < 1e-3, "{t}");
    // The composed polynomial of each stage ends where the next begins.
    for i in 0..r.times.len() - 2 {
        let c = r.trajectory.coef(i, 0);
        let dt = r.times[i + 1] - r.times[i];
        let q_end: f64 = c.iter().rev().fold(0.0, |acc, &v| acc * dt + v);
        let q_next = r.trajectory.coef(i + 1, 0)[0];
        assert!(
            (q_end - q_next).abs() < 1e-12,
            "stage {i}: {q_end} vs {q_next}"
        );
    }
}

#[test]
fn sampled_path_passes_its_samples_at_the_grid_times() {
    // Samples of q1 = sin(3s), q2 = s² on s ∈ [0.5, 1.5]: the re-timed
    // trajectory is at every sample when the clock reaches its grid point, and it
    // equals the re-timing of the spline built on its own.
    let m = 41;
    let s: Vec<f64> = (0..m).map(|i| 0.5 + i as f64 / (m - 1) as f64).collect();
    let q: Vec<f64> = s.iter().flat_map(|&v| [(3.0 * v).sin(), v * v]).collect();
    let sub = vec![3usize; m - 1];
    let (r, spline) = retime_samples(SampledPath {
        s: &s,
        q: &q,
        n: 2,
        grid: SampleGrid::Split(&sub),
        vmax: &[2.0, 3.0],
        amax: &[5.0, 4.0],
        sd_max: INF,
    })
    .unwrap();
    assert_eq!(r.trajectory.order(), 8);
    assert_eq!(r.trajectory.breaks(), &r.times[..]);
    for i in 0..m {
        let (qt, _, _, _) = r.trajectory.eval(r.times[3 * i]);
        for j in 0..2 {
            assert!((qt[j] - q[2 * i + j]).abs() < 1e-12, "sample {i} joint {j}");
        }
    }
    for seg in 0..r.times.len() - 1 {
        for j in 0..2 {
            assert_eq!(r.trajectory.coef(seg, j)[7], 0.0);
        }
    }
    let t: Vec<f64> = s.iter().map(|&v| v - s[0]).collect();
    let alone = via_cubic(
        &q,
        2,
        &t,
        ViaVelocities::Continuous(EndCondition::Natural),
        &[0.0; 2],
        &[0.0; 2],
    )
    .unwrap();
    assert_eq!(spline, alone);
    let direct = retime(RetimeParams {
        breaks: &s,
        coefs: alone.coefs(),
        n: 2,
        sub: &sub,
        vmax: &[2.0, 3.0],
        amax: &[5.0, 4.0],
        sd_max: INF,
    })
    .unwrap();
    assert_eq!(r, direct);
}

#[test]
fn curved_path_respects_acceleration_at_the_grid() {
    // q1 = s, q2 = s² on [0, 1]: check |q̈| ≤ amax at every grid point from the
    // stage polynomials.
    let r = retime(RetimeParams {
        breaks: &[0.0, 1.0],
        coefs: &[0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0],
        n: 2,
        sub: &[500],
        vmax: &[2.0, 2.0],
        amax: &[1.0, 1.5],
        sd_max: INF,
    })
    .unwrap();
    for i in 0..500 {
        for j in 0..2 {
            let c = r.trajectory.coef(i, j);
            let qdd = 2.0 * c[2];
            assert!(
                qdd.abs() <= [1.0, 1.5][j] * (1.0 + 1e-9),
                "stage {i} joint {j}: {qdd}"
            );
            let qd = c[1];
            assert!(qd.abs() <= 2.0 * (1.0 + 1e-9));
        }
    }
}

/// The controllable-set bound of one stage by every pair of constraints in turn
/// (the kernel's order, without its skip): the kernel must give the same `X_i`.
/// Also counts the pairs that set the bound.
fn all_pairs_bound(
    s: &[Cubic],
    t: &[Cubic],
    amax: &[f64],
    delta: f64,
    x_vel: f64,
    next: f64,
    tiny: f64,
) -> (f64, usize) {
    let n = s.len();
    let e = 0.5 / delta;
    let mut bands = Vec::with_capacity(2 * n);
    for j in 0..n {
        bands.push(accel(s[j][1], 2.0 * s[j][2], amax[j], tiny));
    }
    for j in 0..n {
        bands.push(accel(
            t[j][1] + 2.0 * delta * 2.0 * t[j][2],
            2.0 * t[j][2],
            amax[j],
            tiny,
        ));
    }
    let mut bound = x_vel;
    let mut binding = 0;
    for (a, ba) in bands.iter().enumerate() {
        match *ba {
            Accel::Free => {}
            Accel::Bound(b) => bound = bound.min(b),
            Accel::Band { c, d } => {
                if d > e {
                    bound = bound.min(c / (d - e));
                } else if e > d {
                    bound = bound.min((next * e + c) / (e - d));
                }
                for bb in &bands[a + 1..] {
                    if let Accel::Band { c: c2, d: d2 } = *bb {
                        let gap = (d - d2).abs();
                        if gap > 0.0 && c + c2 < bound * gap {
                            bound = (c + c2) / gap;
                            binding += 1;
                        }
                    }
                }
            }
        }
    }
    (bound.max(0.0), binding)
}

#[test]
fn controllable_sets_equal_the_all_pairs_bound() {
    // Random cubic pieces (a fixed LCG), four joints, two stages per piece,
    // uneven limits: every X_i bit for bit as the plain all-pairs procedure.
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut rnd = move || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1);
        (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let (pieces, n) = (300, 4);
    let breaks: Vec<f64> = (0..=pieces).map(|i| i as f64 / pieces as f64).collect();
    let coefs: Vec<f64> = (0..pieces * n * 4)
        .map(|k| rnd() * [1.0, 3.0, 20.0, 200.0][k % 4])
        .collect();
    let (vmax, amax) = ([1.0, 2.0, INF, 0.5], [3.0, 1.0, 8.0, INF]);
    let sub = vec![2; pieces];
    let r = retime(RetimeParams {
        breaks: &breaks,
        coefs: &coefs,
        n,
        sub: &sub,
        vmax: &vmax,
        amax: &amax,
        sd_max: INF,
    })
    .unwrap();
    // The kernel's scale of q′: the largest |q′| at the stage starts.
    let stage_start = |i: usize, j: usize| {
        let (p, k) = (i / 2, i % 2);
        let h = breaks[p + 1] - breaks[p];
        shift(
            &coefs[(p * n + j) * 4..(p * n + j) * 4 + 4],
            h * k as f64 / 2.0,
        )
    };
    let qscale = (0..2 * pieces)
        .flat_map(|i| (0..n).map(move |j| (i, j)))
        .map(|(i, j)| stage_start(i, j)[1].abs())
        .fold(0.0f64, f64::max);
    let tiny = 1e-12 * qscale;
    let mut pair_bound = 0;
    for i in 0..2 * pieces {
        let (p, k) = (i / 2, i % 2);
        let h = breaks[p + 1] - breaks[p];
        let (d0, d1) = (h * k as f64 / 2.0, if k == 1 { h } else { h / 2.0 });
        let c = &coefs[p * n * 4..(p + 1) * n * 4];
        let s: Vec<Cubic> = (0..n).map(|j| shift(&c[4 * j..4 * j + 4], d0)).collect();
        let t: Vec<Cubic> = (0..n).map(|j| shift(&c[4 * j..4 * j + 4], d1)).collect();
        let delta = r.grid[i + 1] - r.grid[i];
        let (want, binding) =
            all_pairs_bound(&s, &t, &amax, delta, r.x_vel[i], r.x_max[i + 1], tiny);
        pair_bound += usize::from(binding > 0);
        assert_eq!(
            r.x_max[i].to_bits(),
            want.to_bits(),
            "stage {i}: {} vs {want}",
            r.x_max[i]
        );
    }
    // The pairwise bounds bind on some stages, not on all.
    assert!(pair_bound > 0 && pair_bound < 2 * pieces, "{pair_bound}");
}

#[test]
fn bad_inputs() {
    let ok = RetimeParams {
        breaks: &[0.0, 1.0],
        coefs: &[0.0, 1.0, 0.0, 0.0],
        n: 1,
        sub: &[10],
        vmax: &[1.0],
        amax: &[1.0],
        sd_max: INF,
    };
    assert!(retime(ok).is_ok());
    assert!(retime(RetimeParams { vmax: &[0.0], ..ok }).is_err());
    assert!(retime(RetimeParams {
        breaks: &[1.0, 0.0],
        ..ok
    })
    .is_err());
    assert!(retime(RetimeParams {
        coefs: &[0.0; 3],
        ..ok
    })
    .is_err());
    assert!(retime(RetimeParams { sub: &[0], ..ok }).is_err());
    assert!(retime(RetimeParams { sub: &[1, 1], ..ok }).is_err());
    // q = s with only an acceleration limit and q″ = 0: nothing bounds ṡ... except
    // the end; the backward pass from rest bounds it. Without any limit: error.
    assert!(retime(RetimeParams {
        vmax: &[INF],
        amax: &[INF],
        ..ok
    })
    .is_err());
}

/// The natural spline through `m` samples of a smooth 3-joint path with a fast
/// stretch (joint 2 turns quickly near s = 0.6): knots, coefficients.
fn wavy_spline(m: usize) -> (Vec<f64>, Pp) {
    let s: Vec<f64> = (0..m).map(|i| i as f64 / (m - 1) as f64).collect();
    let q: Vec<f64> = s
        .iter()
        .flat_map(|&v| {
            [
                (2.0 * v).sin(),
                (40.0 * (v - 0.6)).atan(),
                0.3 * v * v - 0.5 * v,
            ]
        })
        .collect();
    let spline = via_cubic(
        &q,
        3,
        &s,
        ViaVelocities::Continuous(EndCondition::Natural),
        &[0.0; 3],
        &[0.0; 3],
    )
    .unwrap();
    (s, spline)
}

const WAVY_V: [f64; 3] = [2.0, 3.0, 1.0];
const WAVY_A: [f64; 3] = [5.0, 4.0, 3.0];

fn wavy_grouped(s: &[f64], spline: &Pp, knots: &[usize]) -> Retimed {
    retime_grouped(GroupedParams {
        breaks: s,
        coefs: spline.coefs(),
        n: 3,
        knots,
        vmax: &WAVY_V,
        amax: &WAVY_A,
        sd_max: INF,
    })
    .unwrap()
}

#[test]
fn grouped_kernel_with_every_knot_equals_the_one_piece_kernel() {
    // With every knot a grid point the constraints are the one-piece kernel's (the
    // bands at both ends of each stage), solved by Newton's method instead of all
    // pairs: the same X_i, x and times up to rounding.
    let (s, spline) = wavy_spline(301);
    let knots: Vec<usize> = (0..s.len()).collect();
    let g = wavy_grouped(&s, &spline, &knots);
    let f = retime(RetimeParams {
        breaks: &s,
        coefs: spline.coefs(),
        n: 3,
        sub: &vec![1; s.len() - 1],
        vmax: &WAVY_V,
        amax: &WAVY_A,
        sd_max: INF,
    })
    .unwrap();
    assert_eq!(g.grid, f.grid);
    let xs = f.x_max.iter().fold(0.0f64, |a, &v| a.max(v));
    for i in 0..s.len() {
        assert!((g.x_max[i] - f.x_max[i]).abs() <= 1e-9 * xs, "X_{i}");
        assert!((g.x[i] - f.x[i]).abs() <= 1e-9 * xs, "x_{i}");
        assert!((g.times[i] - f.times[i]).abs() <= 1e-9 * f.times[s.len() - 1]);
    }
    assert_eq!(g.trajectory.breaks(), &g.times[..]);
}

#[test]
fn grouped_kernel_keeps_every_knots_limits_and_approaches_the_fine_grid() {
    let (s, spline) = wavy_spline(2001);
    let pieces = s.len() - 1;
    let d1: Vec<f64> = (0..=pieces)
        .flat_map(|k| {
            let (p, h) = if k < pieces {
                (k, 0.0)
            } else {
                (k - 1, s[k] - s[k - 1])
            };
            (0..3).map(move |j| (p, j, h))
        })
        .map(|(p, j, h)| shift(spline.coef(p, j), h)[1])
        .collect();
    let fine = retime(RetimeParams {
        breaks: &s,
        coefs: spline.coefs(),
        n: 3,
        sub: &vec![1; pieces],
        vmax: &WAVY_V,
        amax: &WAVY_A,
        sd_max: INF,
    })
    .unwrap();
    let t_fine = fine.times[pieces];
    let mut excess = Vec::new();
    for stages in [50, 200, 800] {
        let knots = grid_knots(&s, &d1, 3, stages);
        assert_eq!((knots[0], knots[knots.len() - 1]), (0, pieces));
        assert!(knots.len() - 1 <= stages && knots.windows(2).all(|w| w[1] > w[0]));
        let r = wavy_grouped(&s, &spline, &knots);
        let tr = &r.trajectory;
        assert_eq!(tr.segments(), pieces);
        // At every sample (the trajectory's breakpoints, in order) the motion is at
        // the sample, and within the limits (before the uniform correction too: the
        // correction only slows down).
        for (k, &t) in tr.breaks().iter().enumerate() {
            let (q, qd, qdd, _) = tr.eval(t);
            let (qs, _, _, _) = spline.eval(s[k]);
            for j in 0..3 {
                assert!((q[j] - qs[j]).abs() < 1e-9, "sample {k} joint {j}");
                assert!(qd[j].abs() <= WAVY_V[j] * (1.0 + 1e-9), "speed at {k}");
                assert!(qdd[j].abs() <= WAVY_A[j] * (1.0 + 1e-9), "accel at {k}");
            }
        }
        // Between the samples: the exact peaks are within the limits after the
        // correction (dense check, independent of the kernel's peak formulas).
        let total = tr.duration();
        for i in 0..=20_000 {
            let (_, qd, qdd, _) = tr.eval(total * i as f64 / 20_000.0);
            for j in 0..3 {
                assert!(qd[j].abs() <= WAVY_V[j] * (1.0 + 1e-9));
                assert!(qdd[j].abs() <= WAVY_A[j] * (1.0 + 1e-9));
            }
        }
        assert!(r.correction >= 1.0 && r.correction < 1.01);
        // Fewer switching points: never faster than the fine grid, and closer to it
        // on a finer grid.
        let t = r.times[r.times.len() - 1];
        assert!(
            t >= t_fine * (1.0 - 1e-9),
            "{stages} stages: {t} < {t_fine}"
        );
        excess.push(t / t_fine - 1.0);
    }
    // First order in the stage length (the best constant s̈ of a stage is held back
    // by its worst sample): 5.4%, 1.2%, 0.20% here.
    assert!(
        excess[0] > excess[1] && excess[1] > excess[2] && excess[2] < 3e-3,
        "{excess:?}"
    );
}

#[test]
fn grid_knots_follow_the_turning_of_the_tangent() {
    let (s, spline) = wavy_spline(2001);
    let pieces = s.len() - 1;
    let d1: Vec<f64> = (0..=pieces)
        .flat_map(|k| (0..3).map(move |j| (k.min(pieces - 1), j, if k == pieces { 1 } else { 0 })))
        .map(|(p, j, end)| shift(spline.coef(p, j), end as f64 * (s[p + 1] - s[p]))[1])
        .collect();
    let knots = grid_knots(&s, &d1, 3, 100);
    assert!(knots.len() > 60 && knots.len() <= 101, "{}", knots.len());
    // Joint 2's tangent turns fast around s = 0.6: stages are shorter there than on
    // average.
    let near = knots
        .windows(2)
        .filter(|w| (s[w[0]] - 0.6).abs() < 0.05)
        .count();
    assert!(near as f64 > 3.0 * 0.1 * (knots.len() - 1) as f64, "{near}");
    // At least as many stages as pieces: every knot.
    assert_eq!(
        grid_knots(&s, &d1, 3, pieces),
        (0..=pieces).collect::<Vec<_>>()
    );
}

#[test]
fn grouped_bad_inputs() {
    let (s, spline) = wavy_spline(11);
    let ok = GroupedParams {
        breaks: &s,
        coefs: spline.coefs(),
        n: 3,
        knots: &[0, 5, 10],
        vmax: &WAVY_V,
        amax: &WAVY_A,
        sd_max: INF,
    };
    assert!(retime_grouped(ok).is_ok());
    for knots in [&[0usize][..], &[1, 10], &[0, 9], &[0, 5, 5, 10], &[0, 11]] {
        assert!(
            retime_grouped(GroupedParams { knots, ..ok }).is_err(),
            "{knots:?}"
        );
    }
    assert!(retime_grouped(GroupedParams {
        amax: &[1.0, 0.0, 1.0],
        ..ok
    })
    .is_err());
    // A straight joint line without any limit: nothing bounds the path speed (with
    // acceleration limits alone the stop at the end does).
    let q: Vec<f64> = s.iter().flat_map(|&v| [v, 0.0, 0.0]).collect();
    let line = via_cubic(
        &q,
        3,
        &s,
        ViaVelocities::Continuous(EndCondition::Natural),
        &[0.0; 3],
        &[0.0; 3],
    )
    .unwrap();
    let free = GroupedParams {
        coefs: line.coefs(),
        vmax: &[INF; 3],
        amax: &[INF; 3],
        ..ok
    };
    assert!(retime_grouped(GroupedParams {
        amax: &WAVY_A,
        ..free
    })
    .is_ok());
    assert!(retime_grouped(free).is_err());
    assert!(retime_grouped(GroupedParams {
        sd_max: 1.0,
        ..free
    })
    .is_ok());
    let grouped = |stages| {
        retime_samples(SampledPath {
            s: &s,
            q: &q,
            n: 3,
            grid: SampleGrid::Group(stages),
            vmax: &WAVY_V,
            amax: &WAVY_A,
            sd_max: INF,
        })
    };
    assert!(grouped(0).is_err());
    assert_eq!(grouped(3).unwrap().0.grid.len(), 4);
}
