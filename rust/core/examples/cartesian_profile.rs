//! Times the Cartesian kernels on synthetic input of the benchmark's size, for
//! profiling (`perf record`, callgrind): `cargo run --release --example
//! cartesian_profile [-- layers [follow|retime]]` (both kernels by default).
//!
//! The search gets M layers of K = 8 slots: one smooth branch (steps of 1e-3 rad)
//! and seven others far from it, started at the smooth branch; the re-timing a
//! 6-joint natural-cubic-like path with M − 1 pieces, one stage each.

use sixr_core::cartesian::{
    follow, grid_knots, retime, retime_grouped, retime_samples, FollowParams, GroupedParams,
    Layers, RetimeParams, SampleGrid, SampledPath,
};
use std::time::Instant;

fn main() {
    let m: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(10_000);
    let only = std::env::args().nth(2).unwrap_or_default();
    let reps = if only.is_empty() { 20 } else { 1 };
    let k = 8;
    let mut q = vec![0.0; m * k * 6];
    for l in 0..m {
        for s in 0..k {
            for j in 0..6 {
                let base = if s == 0 { 0.0 } else { 0.7 * s as f64 - 2.5 };
                q[(l * k + s) * 6 + j] = base + 1e-3 * l as f64 * (1.0 + 0.1 * j as f64);
            }
        }
    }
    let valid = vec![1u8; m * k];
    let bound = vec![0.05; (m - 1) * 6];
    let inf = f64::INFINITY;
    let params = FollowParams {
        bound: &bound,
        lower: [-4.0; 6],
        upper: [4.0 + inf; 6],
        weights: [1.0; 6],
        start: Some([0.0; 6]),
        start_tolerance: 1e-6,
    };
    let t0 = Instant::now();
    let mut breaks = 0;
    for _ in 0..reps * usize::from(only.is_empty() || only == "follow") {
        let out = follow(
            Layers {
                q: &q,
                valid: &valid,
                k,
            },
            params,
        )
        .unwrap_or_else(|e| panic!("{e}"));
        breaks += out.breaks;
    }
    let dt = t0.elapsed().as_secs_f64() / reps as f64;
    println!(
        "follow: {m} layers x {k} slots: {:.3} ms ({:.1} ns per layer), breaks {breaks}",
        dt * 1e3,
        dt * 1e9 / m as f64
    );

    let n = 6;
    let breaks_s: Vec<f64> = (0..m).map(|i| i as f64 / (m - 1) as f64).collect();
    let mut coefs = vec![0.0; (m - 1) * n * 4];
    for p in 0..m - 1 {
        for j in 0..n {
            let c = &mut coefs[(p * n + j) * 4..(p * n + j) * 4 + 4];
            let s0 = breaks_s[p];
            c[0] = (s0 * (j + 1) as f64).sin();
            c[1] = (j + 1) as f64 * (s0 * (j + 1) as f64).cos();
            c[2] = -0.5 * ((j + 1) as f64).powi(2) * (s0 * (j + 1) as f64).sin();
        }
    }
    let sub = vec![1usize; m - 1];
    let t0 = Instant::now();
    let mut total = 0.0;
    for _ in 0..reps * usize::from(only.is_empty() || only == "retime") {
        let r = retime(RetimeParams {
            breaks: &breaks_s,
            coefs: &coefs,
            n,
            sub: &sub,
            vmax: &[2.0; 6],
            amax: &[8.0; 6],
            sd_max: inf,
        })
        .unwrap_or_else(|e| panic!("{e}"));
        total += r.times[r.times.len() - 1];
    }
    let dt = t0.elapsed().as_secs_f64() / reps as f64;
    println!(
        "retime: {} stages: {:.3} ms ({:.1} ns per stage), duration {:.4} s",
        m - 1,
        dt * 1e3,
        dt * 1e9 / (m - 1) as f64,
        total / reps as f64
    );
    if only == "grouped" {
        let stages: usize = std::env::args()
            .nth(3)
            .and_then(|a| a.parse().ok())
            .unwrap_or(2000);
        let d1: Vec<f64> = (0..m)
            .flat_map(|k| {
                let piece = k.min(m - 2);
                let h = if k == m - 1 {
                    breaks_s[k] - breaks_s[k - 1]
                } else {
                    0.0
                };
                let c = &coefs[piece * n * 4..(piece + 1) * n * 4];
                (0..n)
                    .map(move |j| c[4 * j + 1] + h * (2.0 * c[4 * j + 2] + 3.0 * h * c[4 * j + 3]))
            })
            .collect();
        let knots = grid_knots(&breaks_s, &d1, n, stages);
        let t0 = Instant::now();
        let r = retime_grouped(GroupedParams {
            breaks: &breaks_s,
            coefs: &coefs,
            n,
            knots: &knots,
            vmax: &[2.0; 6],
            amax: &[8.0; 6],
            sd_max: inf,
        })
        .unwrap_or_else(|e| panic!("{e}"));
        let dt = t0.elapsed().as_secs_f64();
        println!(
            "retime_grouped: {} pieces, {} stages: {:.3} ms ({:.1} ns per piece), duration {:.4} s",
            m - 1,
            knots.len() - 1,
            dt * 1e3,
            dt * 1e9 / (m - 1) as f64,
            r.times[r.times.len() - 1]
        );
    }
    if only == "samples" {
        let stages: usize = std::env::args()
            .nth(3)
            .and_then(|a| a.parse().ok())
            .unwrap_or(2000);
        let qs: Vec<f64> = breaks_s
            .iter()
            .flat_map(|&v| (0..n).map(move |j| (v * (j + 1) as f64).sin()))
            .collect();
        let ones = vec![1usize; m - 1];
        let grid = if stages == 0 {
            SampleGrid::Split(&ones)
        } else {
            SampleGrid::Group(stages)
        };
        let t0 = Instant::now();
        let (r, _) = retime_samples(SampledPath {
            s: &breaks_s,
            q: &qs,
            n,
            grid,
            vmax: &[2.0; 6],
            amax: &[8.0; 6],
            sd_max: inf,
        })
        .unwrap_or_else(|e| panic!("{e}"));
        let dt = t0.elapsed().as_secs_f64();
        println!(
            "retime_samples: {m} samples, {} stages: {:.3} ms, duration {:.4} s",
            r.grid.len() - 1,
            dt * 1e3,
            r.times[r.times.len() - 1]
        );
    }
}
