//! Criterion benches of the closed forms: the spherical-wrist solver on the seed
//! robot, the Puma 560 and the IRB 2400, the three-parallel-axes solver on the UR5.
//! One pose (all 8 slots, FK-verified residuals, the per-pose solver), and a 10^4
//! batch through `ik_batch` (four poses at a time; the path Python calls;
//! multi-threaded: run with `RAYON_NUM_THREADS=1` for one thread).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use sixr_core::batch::{ik_batch, IkBuffers};
use sixr_core::fk::forward;
use sixr_core::ik::IkModel;
use sixr_core::ik::{IkOptions, Solver};
use sixr_core::{models, Frame, Robot};
use std::hint::black_box;

/// Deterministic pseudo-random joint vectors in [−3, 3).
fn joints(n: usize) -> Vec<[f64; 6]> {
    (0..n)
        .map(|i| {
            std::array::from_fn(|j| {
                ((i * 6 + j).wrapping_mul(2_654_435_761) % 10_000) as f64 * 6e-4 - 3.0
            })
        })
        .collect()
}

fn bench_ik_closed(c: &mut Criterion) {
    let mut g = c.benchmark_group("ik_closed");
    let opts = IkOptions::default();
    for name in ["seed", "puma560", "irb2400", "ur5"] {
        let Some(spec) = models::by_name(name) else {
            continue;
        };
        let Ok(robot) = Robot::new(spec) else {
            continue;
        };
        let model = IkModel::new(&robot);
        let kind = model.auto_solver();
        let Ok(solver) = Solver::new(&model, kind) else {
            continue;
        };
        let targets: Vec<Frame> = joints(1024).iter().map(|q| forward(&robot, q)).collect();
        g.throughput(Throughput::Elements(1));
        let mut i = 0;
        g.bench_function(BenchmarkId::new("single", name), |b| {
            b.iter(|| {
                i = (i + 1) % targets.len();
                solver.solve(black_box(&targets[i]), None, &opts)
            })
        });
        let n = 10_000;
        let poses: Vec<f64> = joints(n)
            .iter()
            .flat_map(|q| forward(&robot, q).to_row_major())
            .collect();
        let k = kind.max_solutions();
        let (mut q, mut res) = (vec![0.0; n * k * 6], vec![0.0; n * k]);
        let (mut fl, mut st) = (vec![0u8; n * k], vec![0u8; n]);
        g.throughput(Throughput::Elements(n as u64));
        g.bench_function(BenchmarkId::new("batch_1e4", name), |b| {
            b.iter(|| {
                let bufs = IkBuffers {
                    q: &mut q,
                    residual: &mut res,
                    flags: &mut fl,
                    status: &mut st,
                };
                ik_batch(&model, kind, black_box(&poses), None, &opts, bufs)
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench_ik_closed);
criterion_main!(benches);
