//! Bit-identity of the general solver's interleaved path: several poses solved
//! together (their eigenproblems' QR iterations interleaved, as batches do) against
//! one pose at a time.
//!
//! Size knob: `SIXR_IK_GENERAL_N` (random arms, default small), fixed seeds.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;
use common::general::{calibrated, knob, near_singular_configs, random_arm};
use common::random_q;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use sixr_core::ik::IkModel;
use sixr_core::{fk, Convention, Joints};
use std::f64::consts::PI;

/// Bit for bit, one slot set against another (NaN slots equal).
fn assert_bits_eq(a: &sixr_core::ik::Solutions, b: &sixr_core::ik::Solutions, what: &str) {
    assert_eq!(a.status, b.status, "{what}: status");
    assert_eq!(a.flags, b.flags, "{what}: flags");
    for s in 0..a.q.len() {
        assert_eq!(
            a.residual[s].to_bits(),
            b.residual[s].to_bits(),
            "{what}: slot {s}"
        );
        for j in 0..6 {
            assert_eq!(
                a.q[s][j].to_bits(),
                b.q[s][j].to_bits(),
                "{what}: slot {s} q{j}"
            );
        }
    }
}

/// Two or four poses solved together (their eigenproblems' QR iterations
/// interleaved) give exactly the one-pose results: `Prepared::solve_many` on random
/// arms (ordinary poses, θ3 at π, near-singular poses, a pose out of reach, the same
/// pose twice) and a calibrated arm (not interleaved), and `ik_batch` (four rows at a
/// time) against one row at a time (N mod 4 = 0…3, an invalid row, per-row
/// references, approximate mode).
#[test]
fn interleaved_solves_match_single_bit_for_bit() {
    use sixr_core::batch::{ik_batch, IkBuffers};
    use sixr_core::ik::{IkOptions, SolverKind};
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    for k in 0..knob(6) {
        let unit = if k % 2 == 0 { 1.0 } else { 1000.0 };
        let robot = random_arm(&mut rng, unit, Convention::Modified);
        let model = IkModel::new(&robot);
        let prep = model.general_solver();
        let mut poses: Vec<sixr_core::Frame> = (0..6)
            .map(|_| fk::forward(&robot, &random_q(&mut rng)))
            .collect();
        let mut q = random_q(&mut rng);
        q[2] = PI - robot.links()[2].offset;
        poses.push(fk::forward(&robot, &q));
        for qs in near_singular_configs(&robot, &mut rng, 2) {
            poses.push(fk::forward(&robot, &qs));
        }
        let mut far = poses[0];
        far.pos *= 10.0;
        poses.push(far);
        poses.push(poses[1]);
        for (i, w) in poses.windows(4).enumerate() {
            let got = prep.solve_many([&w[0], &w[1], &w[2], &w[3]]);
            for (l, t) in w.iter().enumerate() {
                assert_bits_eq(
                    &got[l],
                    &prep.solve(t),
                    &format!("arm {k} group {i} pose {l}"),
                );
            }
            let got = prep.solve_many([&w[0], &w[1]]);
            for (l, t) in w[..2].iter().enumerate() {
                assert_bits_eq(
                    &got[l],
                    &prep.solve(t),
                    &format!("arm {k} pair {i} pose {l}"),
                );
            }
        }
        // The batch driver takes four rows at a time; N mod 4 = 0…3.
        let opts = IkOptions {
            approximate: k % 2 == 1,
            ..IkOptions::default()
        };
        for n in (poses.len() - 3..=poses.len()).rev() {
            let mut rows: Vec<f64> = poses[..n].iter().flat_map(|t| t.to_row_major()).collect();
            rows[3 * 16] = 3.0; // not a rotation: invalid row 3
            let refs: Vec<f64> = (0..n).flat_map(|_| random_q(&mut rng)).collect();
            let m = 16;
            let (mut bq, mut br) = (vec![0.0; n * m * 6], vec![0.0; n * m]);
            let (mut bf, mut bs) = (vec![0u8; n * m], vec![0u8; n]);
            let bufs = IkBuffers {
                q: &mut bq,
                residual: &mut br,
                flags: &mut bf,
                status: &mut bs,
            };
            ik_batch(&model, SolverKind::General, &rows, Some(&refs), &opts, bufs).unwrap();
            let solver = sixr_core::ik::Solver::new(&model, SolverKind::General).unwrap();
            for i in 0..n {
                let row: [f64; 16] = rows[i * 16..i * 16 + 16].try_into().unwrap();
                let qr: Joints = refs[i * 6..i * 6 + 6].try_into().unwrap();
                let one = solver.solve_row(&row, Some(&qr), &opts);
                assert_eq!(bs[i], one.status as u8, "arm {k} n {n} row {i}: status");
                let mut batch = sixr_core::ik::Solutions {
                    status: one.status,
                    ..Default::default()
                };
                for s in 0..m {
                    batch.residual[s] = br[i * m + s];
                    batch.flags[s] = bf[i * m + s];
                    batch.q[s].copy_from_slice(&bq[(i * m + s) * 6..(i * m + s) * 6 + 6]);
                }
                assert_bits_eq(&batch, &one, &format!("arm {k} n {n} row {i}"));
            }
        }
    }
    // A nearly special (calibrated) arm is not interleaved: the same results.
    let robot = calibrated("puma560", 1e-6, &mut rng);
    let model = IkModel::new(&robot);
    let prep = model.general_solver();
    let t: Vec<sixr_core::Frame> = (0..2)
        .map(|_| fk::forward(&robot, &random_q(&mut rng)))
        .collect();
    let got = prep.solve_many([&t[0], &t[1]]);
    for l in 0..2 {
        assert_bits_eq(&got[l], &prep.solve(&t[l]), &format!("calibrated pose {l}"));
    }
}
