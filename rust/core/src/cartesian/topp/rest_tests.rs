//! Unit tests of the split of a stage at rest at both ends (`cartesian::topp::rest`)
//! through the re-timing of sampled paths.

use super::*;

const INF: f64 = f64::INFINITY;

/// A random walk of six joints on `m` jittered samples of `s ∈ [0, 1]`, with random
/// limits (the kind of path whose forward pass stops at the last inner grid point).
fn random_walk(seed: u64, m: usize) -> (Vec<f64>, Vec<f64>, [f64; 6], [f64; 6]) {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut s = vec![0.0];
    for _ in 1..m {
        let last = s[s.len() - 1];
        s.push(last + rng.random_range(0.1..1.0));
    }
    let total = s[m - 1];
    s.iter_mut().for_each(|v| *v /= total);
    let mut q = vec![0.0; 6];
    for k in 1..m {
        for j in 0..6 {
            let prev = q[(k - 1) * 6 + j];
            q.push(prev + rng.random_range(-0.017..0.017));
        }
    }
    let vmax = std::array::from_fn(|_| rng.random_range(0.5..3.0));
    let amax = std::array::from_fn(|_| rng.random_range(2.0..10.0));
    (s, q, vmax, amax)
}

#[test]
fn a_stage_at_rest_at_both_ends_is_split_and_keeps_the_limits() {
    // The forward pass may stop the path at the last inner grid point (an
    // acceleration line meets x ≥ 0 at the controllable bound): the last stage is
    // then rest to rest, which one constant s̈ cannot do. It is split in two
    // (`topp/rest.rs`): every path is re-timed, in finite time, within the limits
    // at every point (dense check), from rest at the first sample to rest at the last.
    let mut stops = [0usize; 2];
    for seed in 0..150u64 {
        let (s, q, vmax, amax) = random_walk(seed, 300);
        let sub = vec![1usize; s.len() - 1];
        for (g, grid) in [SampleGrid::Group(50), SampleGrid::Split(&sub)]
            .into_iter()
            .enumerate()
        {
            let (r, spline) = retime_samples(SampledPath {
                s: &s,
                q: &q,
                n: 6,
                grid,
                vmax: &vmax,
                amax: &amax,
                sd_max: INF,
            })
            .unwrap();
            let last = r.x.len() - 1;
            // Without a split, the grid of `retime_samples`.
            let plain = match grid {
                SampleGrid::Group(stages) => {
                    let pieces = s.len() - 1;
                    let d1: Vec<f64> = (0..=pieces)
                        .flat_map(|k| (0..6).map(move |j| (k.min(pieces - 1), j, k)))
                        .map(|(p, j, k)| shift(spline.coef(p, j), s[k] - s[p])[1])
                        .collect();
                    grid_knots(&s, &d1, 6, stages).len()
                }
                SampleGrid::Split(_) => s.len(),
            };
            if r.x.len() == plain + 1 {
                // The split: the stop is at the last stage's start, the split point
                // inside it, at speed.
                stops[g] += 1;
                assert_eq!(r.x[last - 2], 0.0, "seed {seed}");
                assert!(r.x[last - 1] > 0.0 && r.x[last - 1] <= r.x_max[last - 1]);
                assert!(r.grid[last - 2] < r.grid[last - 1] && r.grid[last - 1] < 1.0);
            } else {
                assert_eq!(r.x.len(), plain, "seed {seed}");
            }
            // Any inner stop (the forward pass may stop elsewhere too) restarts.
            for i in 1..last {
                assert!(r.x[i] > 0.0 || r.x[i + 1] > 0.0, "seed {seed} knot {i}");
            }
            assert!(r.times.windows(2).all(|w| w[1] > w[0] && w[1].is_finite()));
            let tr = &r.trajectory;
            let total = tr.duration();
            assert_eq!(total, r.times[last]);
            for i in 0..=4000 {
                let (_, qd, qdd, _) = tr.eval(total * i as f64 / 4000.0);
                for j in 0..6 {
                    assert!(qd[j].abs() <= vmax[j] * (1.0 + 1e-9), "seed {seed}");
                    assert!(qdd[j].abs() <= amax[j] * (1.0 + 1e-9), "seed {seed}");
                }
            }
            for (t, k) in [(0.0, 0), (total, s.len() - 1)] {
                let (qt, qd, _, _) = tr.eval(t);
                let (qs, _, _, _) = spline.eval(s[k] - s[0]);
                for j in 0..6 {
                    assert!((qt[j] - qs[j]).abs() < 1e-9 && qd[j].abs() < 1e-12);
                }
            }
        }
    }
    // Both kernels met the case (main refused these paths).
    assert!(stops[0] >= 1 && stops[1] >= 1, "{stops:?}");
}
