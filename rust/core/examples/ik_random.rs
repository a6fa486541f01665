//! IK of uniformly random poses (FK of random joints inside the limits), per-pose
//! loop on one thread, with the number of Newton polishes:
//! `cargo run --release --example ik_random -- ROBOT N`.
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
    let mut state = 0x2545F4914F6CDD1Du64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let targets: Vec<_> = (0..n)
        .map(|_| {
            let mut q = [0.0; 6];
            for (i, v) in q.iter_mut().enumerate() {
                let lo = robot.lower()[i].max(-std::f64::consts::PI);
                let hi = robot.upper()[i].min(std::f64::consts::PI);
                *v = lo + (hi - lo) * next();
            }
            forward(&robot, &q)
        })
        .collect();
    let opts = IkOptions::default();
    let t = std::time::Instant::now();
    let mut count = 0;
    // A third argument "setup" skips the solves (to subtract the setup in callgrind);
    // "ref" solves with a reference (q_ref = 0.1 rad on every joint).
    let mode = args.next();
    let solve = mode.as_deref() != Some("setup");
    let q_ref = (mode.as_deref() == Some("ref")).then_some([0.1; 6]);
    for target in targets.iter().filter(|_| solve) {
        count += solver.solve(target, q_ref.as_ref(), &opts).count();
    }
    let dt = t.elapsed().as_secs_f64();
    println!(
        "{name}: {:.3} µs/pose, {:.2} solutions/pose",
        dt / n as f64 * 1e6,
        count as f64 / n as f64
    );
}
