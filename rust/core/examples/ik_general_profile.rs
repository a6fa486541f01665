//! Profiling driver of the general 6R solver on random general arms (the arms and
//! poses of the criterion bench `ik_general`) and the Manocha–Canny pose.
//!
//! `cargo build --profile profiling --example ik_general_profile`, then
//! `target/profiling/examples/ik_general_profile STAGE [ARMS] [POSES]` where STAGE is
//! `0` (setup only), `1` (assembly), `2` (+ eigenproblem), `3` (+ back-substitution),
//! `4` (+ polish: the whole solve), `mc` (Manocha–Canny, whole solve), `time`
//! (native wall time per pose: best of 7 per pose, then mean, median, p90 and worst
//! per stage, and the five slowest poses of the whole solve; then the Manocha–Canny
//! solve and its stages, best of 20 and 200; and the whole solve four poses at a
//! time, `solve_many`, per pose), `fours` (the whole solve four poses at a time, as
//! the batch driver runs it, for `perf` and callgrind)
//! or `dump` (every solution, for comparing two builds, and the worst FK residual),
//! `mcres` (the raw back-substitution residuals ÷ L of the Manocha–Canny pose),
//! `calib [POSES]` (calibrated arms — seed, Puma, UR5, IRB 2400 with DH errors of
//! 1e-7…1e-3 — every solution of POSES random poses and three near-singular wrist
//! poses per arm and error, for comparing two builds; then per arm and error how
//! many poses the near route certified, how many lost the generating joint vector,
//! the worst FK residual, and the mean solve time of the certified poses and of the
//! others (one solve each, wall time: compare within a run); `calibold`: the same
//! without the near route; `SIXR_CALIB_ARM` and `SIXR_CALIB_EPS` restrict both to
//! one arm and error, the random stream unchanged),
//! `elbow [POSES]` (the calibrated seed robot with the elbow 1e-4…3e-2 rad from
//! stretched, θ3 = 0, where the snapped arm misses the pose or reaches it at its
//! fold: per error and distance, how many poses the near route certified, how many
//! lost the generating joint vector (within 1e-7 rad), how many have no solution
//! that is the same as it (within 1e-6 rad, or on one blob within 1e-3 rad), and
//! how many got no solution at all; `elbowold` without the near route). `mc`
//! repeats its solve `SIXR_MC_REPS` times (default 1; e.g. 20000 for `perf record`).
//! Under callgrind the instruction count of stage k minus that of stage k − 1, divided
//! by the number of poses, is the cost of stage k per pose.

#[path = "../benches/common/arms.rs"]
mod arms;

use arms::{calibrated_arm, manocha_canny, random_arm, Lcg};
use sixr_core::ik::general::{Candidates, Path, Prepared};
use sixr_core::ik::IkModel;
use sixr_core::{fk, Frame};
use std::f64::consts::PI;
use std::hint::black_box;
use std::time::Instant;

/// Runs stages 1..=stage on one pose; returns the solution count (stage 4).
fn run(p: &Prepared<'_>, t: &Frame, stage: u32) -> usize {
    let (tp, red) = p.reduce(t);
    if stage < 2 {
        black_box(&red);
        return 0;
    }
    let Some(roots) = p.roots(&red) else {
        return 0;
    };
    if stage < 3 {
        black_box(&roots);
        return 0;
    }
    let mut c = Candidates::default();
    p.candidates(&red, &roots, &tp, &mut c);
    if stage < 4 {
        black_box(&c);
        return 0;
    }
    p.write(&p.polish(t, &c, Path::Direct)).count()
}

fn main() {
    let mut args = std::env::args().skip(1);
    let mode = args.next().unwrap_or_else(|| "4".into());
    let arms: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(8);
    let poses: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(16);
    if mode == "mcres" {
        // Raw candidate residuals (÷ L) of the Manocha–Canny pose.
        if let Some((r, t)) = manocha_canny() {
            let model = IkModel::new(&r);
            let p = model.general_solver();
            let (tp, red) = p.reduce(&t);
            if let Some(roots) = p.roots(&red) {
                let mut c = Candidates::default();
                p.candidates(&red, &roots, &tp, &mut c);
                for q in &c.q[..c.n] {
                    let res = sixr_core::ik::polish::residual(&r, &t, q) / r.scale();
                    println!("{res:.3e}");
                }
            }
        }
        return;
    }
    if mode == "calib" || mode == "calibold" {
        calib(arms, mode == "calibold");
        return;
    }
    if mode == "elbow" || mode == "elbowold" {
        elbow(arms, mode == "elbowold");
        return;
    }
    if mode == "mc" {
        if let Some((r, t)) = manocha_canny() {
            let model = IkModel::new(&r);
            let p = model.general_solver();
            let reps: usize = std::env::var("SIXR_MC_REPS")
                .ok()
                .and_then(|s| s.parse().ok())
                .unwrap_or(1);
            let mut n = 0;
            for _ in 0..reps {
                n = p.solve(black_box(&t)).count();
            }
            println!("Manocha-Canny: {n} solutions");
        }
        return;
    }
    let mut g = Lcg(12345);
    let mut data = Vec::new();
    for _ in 0..arms {
        let Some(r) = random_arm(&mut g) else {
            continue;
        };
        let ts: Vec<Frame> = (0..poses)
            .map(|_| fk::forward(&r, &std::array::from_fn(|_| g.next() * PI)))
            .collect();
        data.push((r, ts));
    }
    let npose: usize = data.iter().map(|d| d.1.len()).sum();
    if mode == "time" {
        for stage in 1..=4 {
            let mut per = Vec::with_capacity(npose);
            let mut slow = Vec::with_capacity(npose);
            for (a, (r, ts)) in data.iter().enumerate() {
                let model = IkModel::new(r);
                let p = model.general_solver();
                for (k, t) in ts.iter().enumerate() {
                    let mut best = f64::INFINITY;
                    for _ in 0..7 {
                        let t0 = Instant::now();
                        black_box(run(&p, black_box(t), stage));
                        best = best.min(t0.elapsed().as_secs_f64());
                    }
                    per.push(best);
                    slow.push((best, a, k));
                }
            }
            per.sort_by(f64::total_cmp);
            let mean = per.iter().sum::<f64>() / npose as f64;
            println!(
                "stages 1..={stage}: mean {:.1} µs, median {:.1} µs, p90 {:.1} µs, worst {:.1} µs",
                mean * 1e6,
                per[npose / 2] * 1e6,
                per[npose * 9 / 10] * 1e6,
                per[npose - 1] * 1e6
            );
            if stage == 4 {
                slow.sort_by(|x, y| y.0.total_cmp(&x.0));
                let top: Vec<String> = slow
                    .iter()
                    .take(5)
                    .map(|(b, a, k)| format!("arm {a} pose {k} {:.1} µs", b * 1e6))
                    .collect();
                println!("slowest: {}", top.join(", "));
            }
        }
        // The whole solve four poses at a time (`solve_many`, eigenproblems
        // interleaved; what the batch driver runs): a quarter of the group's time per
        // pose.
        let mut per = Vec::with_capacity(npose);
        for (r, ts) in &data {
            let model = IkModel::new(r);
            let p = model.general_solver();
            for w in ts.chunks_exact(4) {
                let mut best = f64::INFINITY;
                for _ in 0..7 {
                    let t0 = Instant::now();
                    black_box(p.solve_many(black_box([&w[0], &w[1], &w[2], &w[3]])));
                    best = best.min(t0.elapsed().as_secs_f64());
                }
                per.extend([best / 4.0; 4]);
            }
        }
        if !per.is_empty() {
            per.sort_by(f64::total_cmp);
            let m = per.len();
            println!(
                "whole solve in fours, per pose: mean {:.1} µs, median {:.1} µs, p90 {:.1} µs, worst {:.1} µs",
                per.iter().sum::<f64>() / m as f64 * 1e6,
                per[m / 2] * 1e6,
                per[m * 9 / 10] * 1e6,
                per[m - 1] * 1e6
            );
        }
        if let Some((r, t)) = manocha_canny() {
            let model = IkModel::new(&r);
            let p = model.general_solver();
            let mut best = f64::INFINITY;
            for _ in 0..20 {
                let t0 = Instant::now();
                black_box(p.solve_many(black_box([&t; 4])));
                best = best.min(t0.elapsed().as_secs_f64());
            }
            println!(
                "Manocha-Canny solve in fours, per pose: {:.1} µs",
                best / 4.0 * 1e6
            );
            let mut best = f64::INFINITY;
            for _ in 0..20 {
                let t0 = Instant::now();
                black_box(p.solve(black_box(&t)).count());
                best = best.min(t0.elapsed().as_secs_f64());
            }
            println!("Manocha-Canny solve: {:.1} µs", best * 1e6);
            // Its stages 1..=k (best of 200 each).
            let stages: Vec<String> = (1..=4)
                .map(|stage| {
                    let mut best = f64::INFINITY;
                    for _ in 0..200 {
                        let t0 = Instant::now();
                        black_box(run(&p, black_box(&t), stage));
                        best = best.min(t0.elapsed().as_secs_f64());
                    }
                    format!("1..={stage} {:.1} µs", best * 1e6)
                })
                .collect();
            println!("Manocha-Canny stages: {}", stages.join(", "));
        }
        return;
    }
    if mode == "dump" {
        // Every solution of every pose (for comparing two builds) and the worst
        // residual ÷ L, checked by FK.
        let mut worst: f64 = 0.0;
        for (r, ts) in &data {
            let model = IkModel::new(r);
            let p = model.general_solver();
            for (k, t) in ts.iter().enumerate() {
                let sol = p.solve(t);
                for (_, q) in sol.valid() {
                    let at = fk::forward(r, q);
                    let dp = (at.pos - t.pos).norm() / r.scale();
                    let dr = (at.rot - t.rot).abs().max();
                    worst = worst.max(dp.max(dr));
                    let qs: Vec<String> = q.iter().map(|x| format!("{x:.9}")).collect();
                    println!("{k} {}", qs.join(" "));
                }
            }
        }
        println!("worst FK residual (÷ L, rotation entries): {worst:.3e}");
        return;
    }
    if mode == "fours" {
        // The whole solve four poses at a time (as the batch driver), for perf.
        let mut count = 0;
        for (r, ts) in &data {
            let model = IkModel::new(r);
            let p = model.general_solver();
            for w in ts.chunks(4) {
                match w {
                    [a, b, c, d] => {
                        count += p
                            .solve_many(black_box([a, b, c, d]))
                            .iter()
                            .map(|s| s.count())
                            .sum::<usize>();
                    }
                    _ => count += w.iter().map(|t| run(&p, black_box(t), 4)).sum::<usize>(),
                }
            }
        }
        println!("{npose} poses in fours: {count} solutions");
        return;
    }
    let stage: u32 = mode.parse().unwrap_or(4);
    let mut count = 0;
    for (r, ts) in &data {
        let model = IkModel::new(r);
        let p = model.general_solver();
        for t in ts {
            if stage > 0 {
                count += run(&p, black_box(t), stage);
            }
        }
    }
    println!("{npose} poses, stage {stage}: {count} solutions");
}

/// The `calib` / `calibold` modes (see the module docs): `poses` random poses per
/// calibrated arm and error, plus the wrist 1e-3, 1e-5 and 1e-7 rad from θ5 = 0.
fn calib(poses: usize, old: bool) {
    let mut g = Lcg(2026);
    let mut summary = Vec::new();
    // Optional filters (for callgrind runs of one case): SIXR_CALIB_ARM, SIXR_CALIB_EPS.
    let only_arm = std::env::var("SIXR_CALIB_ARM").ok();
    let only_eps: Option<f64> = std::env::var("SIXR_CALIB_EPS")
        .ok()
        .and_then(|s| s.parse().ok());
    for name in ["seed", "puma560", "ur5", "irb2400"] {
        for eps in [1e-7, 1e-6, 1e-5, 1e-4, 1e-3] {
            let Some(r) = calibrated_arm(name, eps, &mut g) else {
                continue;
            };
            let skip = only_arm.as_deref().is_some_and(|a| a != name)
                || only_eps.is_some_and(|e| e != eps);
            let model = IkModel::new(&r);
            let p = if old {
                model.general_solver().without_near_route()
            } else {
                model.general_solver()
            };
            let (mut near, mut lost, mut worst) = (0, 0, 0.0f64);
            // Solve time (s) of the poses the route certified and of the others.
            let (mut t_near, mut t_other) = (0.0, 0.0);
            for k in 0..poses + 3 {
                let mut q: [f64; 6] = std::array::from_fn(|_| g.next() * PI);
                if k >= poses {
                    q[4] = -r.links()[4].offset + [1e-3, 1e-5, 1e-7][k - poses];
                }
                if skip {
                    continue;
                }
                let t = fk::forward(&r, &q);
                let t0 = Instant::now();
                let found = black_box(p.solve_set(black_box(&t)));
                let dt = t0.elapsed().as_secs_f64();
                if found.path == Path::Near {
                    t_near += dt;
                } else {
                    t_other += dt;
                }
                near += usize::from(found.path == Path::Near);
                let sol = p.write(&found);
                let mut has = false;
                for (_, x) in sol.valid() {
                    let at = fk::forward(&r, x);
                    let dp = (at.pos - t.pos).norm() / r.scale();
                    let dr = (at.rot - t.rot).abs().max();
                    worst = worst.max(dp.max(dr));
                    has |= sixr_core::ik::general::joint_distance(x, &q) < 1e-7;
                    let qs: Vec<String> = x.iter().map(|v| format!("{v:.9}")).collect();
                    println!("{name} {eps:e} {k} {}", qs.join(" "));
                }
                if !has {
                    lost += 1;
                    eprintln!("{name} {eps:e} pose {k}: generating q missing ({q:?})");
                }
            }
            if skip {
                continue;
            }
            let others = poses + 3 - near;
            summary.push(format!(
                "{name} {eps:e}: {} poses, near route {near}, q lost {lost}, worst FK {worst:.1e}; \
                 time certified {:.0} µs/pose, others {:.0} µs/pose ({others} poses, {:.0}% of the time)",
                poses + 3,
                t_near * 1e6 / near.max(1) as f64,
                t_other * 1e6 / others.max(1) as f64,
                100.0 * t_other / (t_near + t_other)
            ));
        }
    }
    for line in summary {
        eprintln!("{line}");
    }
}

/// The `elbow` / `elbowold` modes (see the module docs).
fn elbow(poses: usize, old: bool) {
    let mut g = Lcg(99);
    for eps in [1e-7, 1e-6, 1e-5, 1e-4] {
        let Some(r) = calibrated_arm("seed", eps, &mut g) else {
            continue;
        };
        let model = IkModel::new(&r);
        let p = if old {
            model.general_solver().without_near_route()
        } else {
            model.general_solver()
        };
        for d3 in [1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 3e-2] {
            let (mut near, mut lost, mut unsolved, mut empty) = (0, 0, 0, 0);
            for k in 0..poses {
                let mut q: [f64; 6] = std::array::from_fn(|_| g.next() * PI);
                let side = if k % 2 == 0 { 1.0 } else { -1.0 };
                q[2] = -r.links()[2].offset + side * d3;
                let t = fk::forward(&r, &q);
                let found = p.solve_set(&t);
                near += usize::from(found.path == Path::Near);
                let sol = p.write(&found);
                let l = r.scale();
                // Strictly (1e-7 rad), and as the same solution: within 1e-6 rad, or
                // within 1e-3 rad on one near-singular blob (residual ≤ 1e-10·L along
                // the segment, as the solver's blob merge).
                let (mut strict, mut same) = (false, false);
                for (_, x) in sol.valid() {
                    let d = sixr_core::ik::general::joint_distance(x, &q);
                    strict |= d < 1e-7;
                    same |= d < 1e-6
                        || (d < 1e-3
                            && sixr_core::ik::general::same_solution(&r, &t, x, &q, 1e-10 * l));
                }
                lost += usize::from(!strict);
                unsolved += usize::from(!same);
                if !same {
                    eprintln!(
                        "seed {eps:e} |θ3| {d3:e} pose {k}: no same solution ({} found, path {:?}, q {q:?})",
                        sol.count(),
                        found.path
                    );
                }
                empty += usize::from(sol.count() == 0);
            }
            println!(
                "seed {eps:e} |θ3| {d3:e}: {poses} poses, near route {near}, q lost {lost} \
                 (no same solution {unsolved}, no solution at all {empty})"
            );
        }
    }
}
