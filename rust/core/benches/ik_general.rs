//! Criterion benches of the general 6R solver, per stage: assembly (reduce),
//! eigenproblem (roots), back-substitution (candidates), polish + finalize, and the
//! whole solve (one pose at a time, and four at a time with the eigenproblems
//! interleaved, `solve_fours`, as the batch driver) — on random general arms, for
//! each eigenvalue method (`auto`: the deflated shifted-eig route, `qz`: the deflated QZ route, `qz24`: QZ without the
//! deflation), plus the Manocha–Canny 16-solution pose, a special arm (seed robot)
//! through the perturb-and-track fallback, and calibrated arms (seed, Puma, UR5,
//! IRB 2400 with DH errors of 1e-7…1e-3): the whole solve with and without the
//! certified route of nearly special arms, and its stages (direct candidates of
//! every root, snapped seeds, perturb-and-track, the route's polish).

mod common;

use common::arms::{calibrated_arm, manocha_canny, random_arm, Lcg};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use sixr_core::ik::general::{Candidates, Method, Path, Prepared};
use sixr_core::ik::IkModel;
use sixr_core::{fk, Frame, Robot};
use std::f64::consts::PI;
use std::hint::black_box;

fn cases() -> Vec<(IkModel, Vec<Frame>)> {
    let mut g = Lcg(12345);
    let mut out = Vec::new();
    for _ in 0..8 {
        let Some(r) = random_arm(&mut g) else {
            continue;
        };
        let poses = (0..16)
            .map(|_| fk::forward(&r, &std::array::from_fn(|_| g.next() * PI)))
            .collect();
        out.push((IkModel::new(&r), poses));
    }
    out
}

fn bench_general(c: &mut Criterion) {
    let mut grp = c.benchmark_group("ik_general");
    let data = cases();
    let npose: usize = data.iter().map(|p| p.1.len()).sum();
    // Each iteration runs all `npose` poses: divide the reported time by npose.
    for (label, method, deflate) in [
        ("auto", Method::Auto, true),
        ("qz", Method::Qz, true),
        ("qz24", Method::Qz, false),
    ] {
        let preps: Vec<(Prepared<'_>, &Vec<Frame>)> = data
            .iter()
            .map(|(model, p)| {
                let pr = model.general_solver_with(method);
                (if deflate { pr } else { pr.without_deflation() }, p)
            })
            .collect();
        let id = |s: &str| BenchmarkId::new(format!("{label}/{s}"), format!("x{npose}"));
        grp.bench_function(id("solve"), |b| {
            b.iter(|| {
                let mut n = 0;
                for (p, poses) in &preps {
                    for t in poses.iter() {
                        n += p.solve(black_box(t)).count();
                    }
                }
                n
            })
        });
        // Four poses at a time (eigenproblems interleaved), as the batch driver.
        grp.bench_function(id("solve_fours"), |b| {
            b.iter(|| {
                let mut n = 0;
                for (p, poses) in &preps {
                    for w in poses.chunks_exact(4) {
                        let sols = p.solve_many(black_box([&w[0], &w[1], &w[2], &w[3]]));
                        n += sols.iter().map(|s| s.count()).sum::<usize>();
                    }
                }
                n
            })
        });
        grp.bench_function(id("1_assembly"), |b| {
            b.iter(|| {
                for (p, poses) in &preps {
                    for t in poses.iter() {
                        black_box(p.reduce(black_box(t)));
                    }
                }
            })
        });
        let reduced: Vec<_> = preps
            .iter()
            .flat_map(|(p, poses)| poses.iter().map(move |t| (p, t, p.reduce(t))))
            .collect();
        grp.bench_function(id("2_eigen"), |b| {
            b.iter(|| {
                for (p, _, (_, red)) in &reduced {
                    black_box(p.roots(black_box(red)));
                }
            })
        });
        let rooted: Vec<_> = reduced
            .iter()
            .filter_map(|(p, t, (tp, red))| Some((*p, *t, *tp, red, p.roots(red)?)))
            .collect();
        grp.bench_function(id("3_backsubst"), |b| {
            b.iter(|| {
                for (p, _, tp, red, roots) in &rooted {
                    let mut c = Candidates::default();
                    p.candidates(red, roots, tp, &mut c);
                    black_box(c);
                }
            })
        });
        let cands: Vec<_> = rooted
            .iter()
            .map(|(p, t, tp, red, roots)| {
                let mut c = Candidates::default();
                p.candidates(red, roots, tp, &mut c);
                (*p, *t, c)
            })
            .collect();
        grp.bench_function(id("4_polish_finalize"), |b| {
            b.iter(|| {
                for (p, t, c) in &cands {
                    black_box(p.write(&p.polish(t, c, Path::Direct)));
                }
            })
        });
    }
    if let Some((r, t)) = manocha_canny() {
        let model = IkModel::new(&r);
        let p = model.general_solver();
        grp.bench_function("manocha_canny_solve", |b| {
            b.iter(|| p.solve(black_box(&t)).count())
        });
        // Four copies at a time (as a batch of copies): divide by 4.
        grp.bench_function("manocha_canny_solve_fours", |b| {
            b.iter(|| p.solve_many(black_box([&t; 4])).map(|s| s.count()))
        });
    }
    if let Ok(seed) = Robot::new(sixr_core::models::seed()) {
        let seed_model = IkModel::new(&seed);
        let p = seed_model.general_solver().without_closed_form_seeds();
        let t = fk::forward(&seed, &[0.3, -0.5, 0.9, 1.1, -0.7, 0.2]);
        grp.sample_size(10);
        grp.bench_function("seed_fallback_solve", |b| {
            b.iter(|| p.solve(black_box(&t)).count())
        });
    }
    grp.finish();
}

/// Calibrated arms: per pose, the whole solve with the certified route (`near`) and
/// without it (`old`: direct candidates, snapped seeds and perturb-and-track on every
/// pose), and the stages: `direct` (assembly, QZ, back-substitution of every root),
/// `snapped` (the snapped arm's closed form), `fallback` (perturb-and-track's
/// candidates), `route` (the route alone: seeds carried by Newton, unmatched roots,
/// acceptance, certificate). Each iteration runs 8 poses.
fn bench_calibrated(c: &mut Criterion) {
    let mut grp = c.benchmark_group("ik_calibrated");
    grp.sample_size(10)
        .warm_up_time(std::time::Duration::from_millis(500))
        .measurement_time(std::time::Duration::from_secs(2));
    for name in ["seed", "puma560", "ur5", "irb2400"] {
        for eps in [1e-7, 1e-6, 1e-5, 1e-4, 1e-3] {
            let mut g = Lcg(777);
            let Some(r) = calibrated_arm(name, eps, &mut g) else {
                continue;
            };
            let poses: Vec<Frame> = (0..8)
                .map(|_| fk::forward(&r, &std::array::from_fn(|_| g.next() * PI)))
                .collect();
            let model = IkModel::new(&r);
            let new = model.general_solver();
            let old = model.general_solver().without_near_route();
            let id = |s: &str| BenchmarkId::new(format!("{name}/{eps:e}"), s);
            grp.bench_function(id("near"), |b| {
                b.iter(|| {
                    poses
                        .iter()
                        .map(|t| new.solve(black_box(t)).count())
                        .sum::<usize>()
                })
            });
            grp.bench_function(id("old"), |b| {
                b.iter(|| {
                    poses
                        .iter()
                        .map(|t| old.solve(black_box(t)).count())
                        .sum::<usize>()
                })
            });
            grp.bench_function(id("direct"), |b| {
                b.iter(|| {
                    for t in &poses {
                        let mut c = Candidates::default();
                        black_box(new.direct_candidates(black_box(t), &mut c));
                    }
                })
            });
            grp.bench_function(id("snapped"), |b| {
                b.iter(|| {
                    for t in &poses {
                        let mut c = Candidates::default();
                        new.snapped_seeds(black_box(t), &mut c);
                        black_box(c);
                    }
                })
            });
            grp.bench_function(id("fallback"), |b| {
                b.iter(|| {
                    for t in &poses {
                        let mut c = Candidates::default();
                        new.fallback_candidates(black_box(t), &mut c);
                        black_box(c);
                    }
                })
            });
            grp.bench_function(id("route"), |b| {
                b.iter(|| {
                    for t in &poses {
                        black_box(new.near_route_set(black_box(t)));
                    }
                })
            });
        }
    }
    grp.finish();
}

criterion_group!(benches, bench_general, bench_calibrated);
criterion_main!(benches);
