//! Batch IK for profiling: `cargo run --release --example ik_batch -- ROBOT N`.
use sixr_core::batch::{ik_batch, IkBuffers};
use sixr_core::fk::forward;
use sixr_core::ik::{IkModel, IkOptions};
use sixr_core::{models, Robot};
fn main() {
    let mut args = std::env::args().skip(1);
    let name = args.next().unwrap_or_else(|| "seed".into());
    let n: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(10_000);
    let Some(spec) = models::by_name(&name) else {
        return;
    };
    let Ok(robot) = Robot::new(spec) else { return };
    let model = IkModel::new(&robot);
    let kind = model.auto_solver();
    let k = kind.max_solutions();
    let mut poses = Vec::with_capacity(n * 16);
    for i in 0..n {
        let x = (i % 997) as f64 * 0.0063 - 3.0;
        let t = forward(
            &robot,
            &[0.3 * x, 0.2 * x + 0.3, 0.5 - 0.1 * x, x, 0.7 + 0.2 * x, -x],
        );
        poses.extend_from_slice(&t.to_row_major());
    }
    let (mut q, mut r, mut f, mut s) = (
        vec![0.0; n * k * 6],
        vec![0.0; n * k],
        vec![0u8; n * k],
        vec![0u8; n],
    );
    for run in 0..3 {
        let t = std::time::Instant::now();
        let res = ik_batch(
            &model,
            kind,
            &poses,
            None,
            &IkOptions::default(),
            IkBuffers {
                q: &mut q,
                residual: &mut r,
                flags: &mut f,
                status: &mut s,
            },
        );
        let dt = t.elapsed().as_secs_f64();
        println!(
            "{name} run {run}: {:?} {:.3} µs/pose (wall, all threads; run 0 faults the buffers in)",
            res.is_ok(),
            dt / n as f64 * 1e6
        );
    }
}
