//! IK timing loop for profiling: `cargo run --release --example ik_loop -- ROBOT N`.
use sixr_core::fk::forward;
use sixr_core::ik::IkModel;
use sixr_core::ik::{IkOptions, Solver};
use sixr_core::{models, Robot};
fn main() {
    let mut args = std::env::args().skip(1);
    let name = args.next().unwrap_or_else(|| "seed".into());
    let n: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(100_000);
    let Some(spec) = models::by_name(&name) else {
        return;
    };
    let Ok(robot) = Robot::new(spec) else { return };
    let model = IkModel::new(&robot);
    let Ok(solver) = Solver::new(&model, model.auto_solver()) else {
        return;
    };
    let targets: Vec<_> = (0..n)
        .map(|i| {
            let x = (i % 997) as f64 * 0.0063 - 3.0;
            forward(
                &robot,
                &[0.3 * x, 0.2 * x + 0.3, 0.5 - 0.1 * x, x, 0.7 + 0.2 * x, -x],
            )
        })
        .collect();
    let opts = IkOptions::default();
    let t = std::time::Instant::now();
    let mut count = 0;
    for target in &targets {
        count += solver.solve(target, None, &opts).count();
    }
    let dt = t.elapsed().as_secs_f64();
    println!(
        "{name}: {:.3} µs/pose, {:.2} solutions/pose",
        dt / n as f64 * 1e6,
        count as f64 / n as f64
    );
}
