//! The planner's shortcut check: how far the arm leaves the path between two samples.
//!
//! For each gap `g` of a sampled path, the tool pose of the joint-space midpoint
//! `FK((q_g + q_{g+1}) / 2)` is compared with the path's pose at the midpoint parameter
//! `(s_g + s_{g+1}) / 2` by [`pose_deviation`]. It is the composition of the batch
//! FK ([`fk_batch`](crate::batch::fk_batch)'s row kernel), [`sample_path`] and
//! [`pose_deviation`], evaluated in blocks that stay in the cache instead of through
//! two (M, 4, 4) arrays: each value is the one those three calls give, bit for bit
//! (the FK's lane blocks and its scalar remainder cover the same rows, because a block
//! here is a multiple of the lane count, as the batch FK's parallel chunks are).

use super::path::{pose_deviation, sample_path, PathGeometry};
use crate::error::{Error, Result};
use crate::fk;
use crate::Robot;

/// Gaps per block (a multiple of the FK's lane count; 2 × 16 × 256 values of scratch).
const BLOCK: usize = 256;
const _: () = assert!(BLOCK % fk::LANES == 0);

/// Deviation (combined length: position + `rotation_length` · angle) of the tool at
/// the joint-space midpoint of each gap in `gaps` from the path `g` at the midpoint
/// parameter, into `out` (one value per entry of `gaps`).
///
/// `s` holds the M path parameters, `q` the M × 6 joint values of the chosen
/// sequence; every gap index must be below M − 1 and its two joint vectors finite.
pub fn midpoint_deviation(
    robot: &Robot,
    g: PathGeometry<'_>,
    s: &[f64],
    q: &[f64],
    gaps: &[i64],
    rotation_length: f64,
    out: &mut [f64],
) -> Result<()> {
    let m = s.len();
    let shape = |what: &'static str, expected: usize, found: usize| Error::ShapeMismatch {
        what,
        expected: format!("{expected} values"),
        found: format!("{found} values"),
    };
    if q.len() != 6 * m {
        return Err(shape("q", 6 * m, q.len()));
    }
    if out.len() != gaps.len() {
        return Err(shape("out", gaps.len(), out.len()));
    }
    if let Some(bad) = gaps.iter().position(|&k| k < 0 || k as u64 + 1 >= m as u64) {
        return Err(Error::InvalidArgument {
            param: "gaps",
            reason: format!(
                "gap index {} at position {bad} is outside [0, {})",
                gaps[bad],
                m.saturating_sub(1)
            ),
        });
    }
    let mut qm = [0.0; 6 * BLOCK];
    let mut sm = [0.0; BLOCK];
    let mut fk_out = vec![0.0; 16 * BLOCK];
    let mut path_out = vec![0.0; 16 * BLOCK];
    for (block, o) in gaps.chunks(BLOCK).zip(out.chunks_mut(BLOCK)) {
        let n = block.len();
        for (i, &k) in block.iter().enumerate() {
            // In range: checked above.
            let k = k as usize;
            let (a, b) = (&q[6 * k..6 * k + 6], &q[6 * k + 6..6 * k + 12]);
            for j in 0..6 {
                qm[6 * i + j] = 0.5 * (a[j] + b[j]);
            }
            sm[i] = 0.5 * (s[k] + s[k + 1]);
        }
        let (fq, fo) = (&qm[..6 * n], &mut fk_out[..16 * n]);
        if let Some(bad) = fk::forward_rows(robot, fq, fo) {
            return Err(Error::NonFinite {
                what: "q (gap midpoint)",
                index: block.get(bad).map_or(0, |&k| k as usize),
            });
        }
        sample_path(g, &sm[..n], &mut path_out[..16 * n])?;
        pose_deviation(&fk_out[..16 * n], &path_out[..16 * n], rotation_length, o)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::batch::fk_batch;
    use crate::models;

    #[test]
    fn equals_fk_sample_and_deviation_of_the_gathered_midpoints() {
        let robot = Robot::new(models::by_name("seed").unwrap()).unwrap();
        // A line with a quarter turn (so the path's rotation is sampled) and an odd
        // number of samples (so blocks and the FK's lane remainder both occur).
        let h = std::f64::consts::FRAC_PI_2;
        let l = 200.0 + 300.0 * h;
        let poses = [
            1.0, 0.0, 0.0, 300.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 400.0, 0.0, 0.0, 0.0,
            1.0, //
            0.0, -1.0, 0.0, 500.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 400.0, 0.0, 0.0, 0.0, 1.0,
        ];
        let g = PathGeometry {
            vertex_lam: &[0.0, l],
            seg_len: &[l],
            poses: &poses,
            dp: &[200.0, 0.0, 0.0],
            w: &[0.0, 0.0, h],
            blend: &[],
        };
        let m = 2 * BLOCK + 7;
        let s: Vec<f64> = (0..m)
            .map(|i| (i as f64 / (m - 1) as f64).powf(1.3))
            .collect();
        let q: Vec<f64> = (0..6 * m)
            .map(|i| (0.37 * i as f64).sin() + 0.01 * (i / 6) as f64)
            .collect();
        let gaps: Vec<i64> = (0..m as i64 - 1).filter(|k| k % 3 != 1).collect();
        let mut got = vec![0.0; gaps.len()];
        midpoint_deviation(&robot, g, &s, &q, &gaps, 300.0, &mut got).unwrap();
        // The same through the batch calls on gathered arrays.
        let mut qm = Vec::new();
        let mut sm = Vec::new();
        for &k in &gaps {
            let k = k as usize;
            qm.extend((0..6).map(|j| 0.5 * (q[6 * k + j] + q[6 * k + 6 + j])));
            sm.push(0.5 * (s[k] + s[k + 1]));
        }
        let mut f = vec![0.0; 16 * gaps.len()];
        fk_batch(&robot, &qm, &mut f).unwrap();
        let mut p = vec![0.0; 16 * gaps.len()];
        sample_path(g, &sm, &mut p).unwrap();
        let mut want = vec![0.0; gaps.len()];
        pose_deviation(&f, &p, 300.0, &mut want).unwrap();
        assert!(want.iter().all(|v| v.is_finite() && *v > 0.0));
        assert_eq!(
            got.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            want.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
        );
        // An index past the last gap is refused, not a panic.
        let e =
            midpoint_deviation(&robot, g, &s, &q, &[m as i64 - 1], 300.0, &mut [0.0]).unwrap_err();
        assert!(e.to_string().contains("gap index"), "{e}");
    }
}
