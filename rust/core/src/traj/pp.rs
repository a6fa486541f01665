//! Piecewise polynomials over a shared breakpoint grid, and the one sampler that
//! serves every trajectory method.

use super::piece::{deriv, eval};
use super::sampler::{joint_positions, joint_rows, positions_rows, sample_rows, Dims, Outs};
use super::{check_finite, invalid};
use crate::error::{Error, Result};
use crate::pool;
use rayon::prelude::*;

/// Time points per parallel task when sampling.
pub const SAMPLE_CHUNK: usize = 4096;
/// Below this many joint-samples (time points × joints) sampling runs on the
/// calling thread.
pub const PARALLEL_MIN_SAMPLES: usize = 1 << 16;

/// Supported coefficient counts per polynomial; smaller ones are zero-padded so that
/// the sampler is monomorphised for a few fixed sizes.
const ORDERS: [usize; 3] = [4, 6, 8];

/// A trajectory as one piecewise polynomial per joint.
///
/// Segment `s` covers `[breaks[s], breaks[s + 1]]`; on it joint `j` is
/// `q_j(t) = Σ_m c[s][j][m] · (t − breaks[s])^m`. The breakpoints are shared by all
/// joints, start at 0 and increase strictly; the last one is the duration.
///
/// ```
/// use sixr_core::traj;
/// // The paper's example: 10° → 70° in 3 s (values in degrees here).
/// let tr = traj::cubic(&[10.0], &[70.0], 3.0, &[0.0], &[0.0]).unwrap();
/// let (q, qd, _, _) = tr.eval(1.5);
/// assert!((q[0] - 40.0).abs() < 1e-12 && (qd[0] - 30.0).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Pp {
    n: usize,
    order: usize,
    breaks: Vec<f64>,
    coefs: Vec<f64>,
}

impl Pp {
    /// Builds and validates a piecewise polynomial: `breaks` (S + 1 values, from 0,
    /// strictly increasing), `coefs` (S × n × order values, ascending powers of the
    /// local time, segment-major then joint-major). `order` ≤ 8.
    pub fn new(n: usize, order: usize, breaks: Vec<f64>, coefs: Vec<f64>) -> Result<Self> {
        if n == 0 {
            return Err(invalid("n_joints", "must be at least 1"));
        }
        if order == 0 || order > 8 {
            return Err(invalid(
                "order",
                format!("coefficients per polynomial must be 1..=8, got {order}"),
            ));
        }
        if breaks.len() < 2 {
            return Err(invalid("breaks", "needs at least 2 values (one segment)"));
        }
        check_finite("breaks", &breaks)?;
        if breaks.first() != Some(&0.0) {
            return Err(invalid("breaks", "must start at 0"));
        }
        if breaks.windows(2).any(|w| w[1] <= w[0]) {
            return Err(invalid("breaks", "must be strictly increasing"));
        }
        let segs = breaks.len() - 1;
        if coefs.len() != segs * n * order {
            return Err(Error::ShapeMismatch {
                what: "coefs",
                expected: format!("{segs} × {n} × {order} values"),
                found: format!("{} values", coefs.len()),
            });
        }
        check_finite("coefs", &coefs)?;
        let padded = ORDERS.iter().copied().find(|&k| k >= order).unwrap_or(8);
        let coefs = if padded == order {
            coefs
        } else {
            let mut out = vec![0.0; segs * n * padded];
            for (dst, src) in out.chunks_exact_mut(padded).zip(coefs.chunks_exact(order)) {
                dst[..order].copy_from_slice(src);
            }
            out
        };
        Ok(Self {
            n,
            order: padded,
            breaks,
            coefs,
        })
    }

    /// A trajectory that stays at `q` for `duration`.
    pub fn constant(q: &[f64], duration: f64) -> Result<Self> {
        super::check_finite("q", q)?;
        super::check_duration("duration", duration, 0)?;
        let mut coefs = vec![0.0; q.len() * 4];
        for (c, &v) in coefs.chunks_exact_mut(4).zip(q) {
            c[0] = v;
        }
        Self::new(q.len(), 4, vec![0.0, duration], coefs)
    }

    /// Number of joints.
    pub fn n_joints(&self) -> usize {
        self.n
    }
    /// Coefficients per polynomial (degree + 1, padded to 4, 6 or 8).
    pub fn order(&self) -> usize {
        self.order
    }
    /// Number of segments.
    pub fn segments(&self) -> usize {
        self.breaks.len() - 1
    }
    /// The breakpoints, from 0 to the duration.
    pub fn breaks(&self) -> &[f64] {
        &self.breaks
    }
    /// All coefficients, segment-major, then joint, then ascending power.
    pub fn coefs(&self) -> &[f64] {
        &self.coefs
    }
    /// The duration (the last breakpoint).
    pub fn duration(&self) -> f64 {
        self.breaks.last().copied().unwrap_or(0.0)
    }
    /// Coefficients of joint `j` on segment `s` (ascending powers of local time).
    pub fn coef(&self, s: usize, j: usize) -> &[f64] {
        let k = self.order;
        let start = (s * self.n + j) * k;
        &self.coefs[start..start + k]
    }
    /// Length of segment `s`.
    pub fn segment_len(&self, s: usize) -> f64 {
        self.breaks[s + 1] - self.breaks[s]
    }

    /// Position, velocity, acceleration and jerk of every joint at one time
    /// (clamped to `[0, duration]`).
    pub fn eval(&self, t: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) {
        let n = self.n;
        let (mut q, mut qd, mut qdd, mut qddd) =
            (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        // A single finite time cannot fail; a NaN one yields NaN outputs.
        if self
            .sample(&[t], &mut q, &mut qd, &mut qdd, &mut qddd)
            .is_err()
        {
            for v in q.iter_mut().chain(&mut qd).chain(&mut qdd).chain(&mut qddd) {
                *v = f64::NAN;
            }
        }
        (q, qd, qdd, qddd)
    }

    /// Samples at the times `t` (M values, seconds). Writes `q`, `qd`, `qdd` and
    /// `qddd` (each M × n, row-major). Times outside `[0, duration]` are clamped, so
    /// they give the end states. At a breakpoint the segment on the right is used (the
    /// last segment at the duration), which matters only for one-sided quantities:
    /// `qddd` where the acceleration has a corner, `qdd` where it jumps.
    ///
    /// Runs multi-threaded in chunks of [`SAMPLE_CHUNK`] time points when
    /// `M × n ≥` [`PARALLEL_MIN_SAMPLES`].
    pub fn sample(
        &self,
        t: &[f64],
        q: &mut [f64],
        qd: &mut [f64],
        qdd: &mut [f64],
        qddd: &mut [f64],
    ) -> Result<()> {
        let n = self.n;
        let m = t.len();
        for (what, out) in [("q", &*q), ("qd", &*qd), ("qdd", &*qdd), ("qddd", &*qddd)] {
            if out.len() != m * n {
                return Err(Error::ShapeMismatch {
                    what,
                    expected: format!("{} values ({m} × {n})", m * n),
                    found: format!("{} values", out.len()),
                });
            }
        }
        check_finite("t", t)?;
        let run = |t: &[f64], q: &mut [f64], qd: &mut [f64], qdd: &mut [f64], qddd: &mut [f64]| {
            let out = Outs { q, qd, qdd, qddd };
            match (self.order, self.n) {
                (4, 6) => sample_rows(Dims::<4, 6>, self, t, out),
                (6, 6) => sample_rows(Dims::<6, 6>, self, t, out),
                (8, 6) => sample_rows(Dims::<8, 6>, self, t, out),
                (4, _) => joint_rows::<4>(self, t, out),
                (6, _) => joint_rows::<6>(self, t, out),
                _ => joint_rows::<8>(self, t, out),
            }
        };
        let c = SAMPLE_CHUNK;
        match pool::parallel(m * n >= PARALLEL_MIN_SAMPLES) {
            Some(p) => p.install(|| {
                t.par_chunks(c)
                    .zip(q.par_chunks_mut(c * n))
                    .zip(qd.par_chunks_mut(c * n))
                    .zip(qdd.par_chunks_mut(c * n))
                    .zip(qddd.par_chunks_mut(c * n))
                    .for_each(|((((t, q), qd), qdd), qddd)| run(t, q, qd, qdd, qddd));
            }),
            None => run(t, q, qd, qdd, qddd),
        }
        Ok(())
    }

    /// Positions only at the times `t` (M values): writes `q` (M × n), with the same
    /// clamping and threading as [`Pp::sample`] at a quarter of the memory traffic.
    pub fn positions(&self, t: &[f64], q: &mut [f64]) -> Result<()> {
        let n = self.n;
        if q.len() != t.len() * n {
            return Err(Error::ShapeMismatch {
                what: "q",
                expected: format!("{} values ({} × {n})", t.len() * n, t.len()),
                found: format!("{} values", q.len()),
            });
        }
        check_finite("t", t)?;
        let run = |t: &[f64], q: &mut [f64]| match (self.order, self.n) {
            (4, 6) => positions_rows(Dims::<4, 6>, self, t, q),
            (6, 6) => positions_rows(Dims::<6, 6>, self, t, q),
            (8, 6) => positions_rows(Dims::<8, 6>, self, t, q),
            (4, _) => joint_positions::<4>(self, t, q),
            (6, _) => joint_positions::<6>(self, t, q),
            _ => joint_positions::<8>(self, t, q),
        };
        let c = SAMPLE_CHUNK;
        match pool::parallel(q.len() >= PARALLEL_MIN_SAMPLES) {
            Some(p) => p.install(|| {
                t.par_chunks(c)
                    .zip(q.par_chunks_mut(c * n))
                    .for_each(|(t, q)| run(t, q));
            }),
            None => run(t, q),
        }
        Ok(())
    }

    /// The same path re-timed by the factor `k` (> 0): the new trajectory lasts
    /// `k · duration` and `q_new(t) = q(t / k)`, so velocity scales by `1/k`,
    /// acceleration by `1/k²` and jerk by `1/k³`. Exact: the breakpoints are multiplied
    /// by `k` and coefficient `m` is divided by `k^m`.
    ///
    /// Errors (naming `factor`): `k` not finite and > 0, or so far from 1 that a
    /// coefficient overflows or underflows (`c_m / k^m`).
    pub fn time_scaled(&self, k: f64) -> Result<Self> {
        self.time_scaled_as(k, "factor")
    }

    /// [`Pp::time_scaled`] with errors naming `param` (the caller's argument that
    /// determined `k`).
    pub(crate) fn time_scaled_as(&self, k: f64, param: &'static str) -> Result<Self> {
        if !k.is_finite() || k <= 0.0 {
            return Err(invalid(
                param,
                format!("the time scaling factor must be finite and > 0, got {k}"),
            ));
        }
        let breaks: Vec<f64> = self.breaks.iter().map(|b| b * k).collect();
        let mut coefs = self.coefs.clone();
        let inv = 1.0 / k;
        for c in coefs.chunks_exact_mut(self.order) {
            let mut f = 1.0;
            for (m, cm) in c.iter_mut().enumerate() {
                let before = *cm;
                *cm *= f;
                f *= inv;
                // A coefficient that overflows, or that was not 0 and underflows to 0
                // or a subnormal (lost precision), no longer describes the motion.
                if !cm.is_finite() || (before.is_normal() && !cm.is_normal()) {
                    return Err(invalid(
                        param,
                        format!(
                            "time scaling by {k:e} is beyond float64: the degree-{m} \
                             coefficients scale as 1/factor^{m} and {} (new duration \
                             {:e} s)",
                            if cm.is_finite() {
                                "underflow"
                            } else {
                                "overflow"
                            },
                            self.duration() * k
                        ),
                    ));
                }
            }
        }
        Self::new(self.n, self.order, breaks, coefs)
    }

    /// Largest jump, over joints and interior breakpoints, of the derivative of order
    /// 0 (position), 1 (velocity) and 2 (acceleration) between the two sides of a
    /// breakpoint.
    pub fn jumps(&self) -> [f64; 3] {
        let mut out = [0.0f64; 3];
        for s in 1..self.segments() {
            let h = self.segment_len(s - 1);
            for j in 0..self.n {
                let mut left = self.coef(s - 1, j).to_vec();
                let mut right = self.coef(s, j).to_vec();
                for o in out.iter_mut() {
                    let d = (eval(&left, h) - eval(&right, 0.0)).abs();
                    *o = o.max(d);
                    left = deriv(&left);
                    right = deriv(&right);
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::traj::piece::shift;

    #[test]
    fn taylor_shift_matches_reevaluation() {
        let c = [1.0, -2.0, 0.5, 3.0, -1.25];
        let mut s = c;
        shift(&mut s, 0.7);
        for x in [-1.0, 0.0, 0.3, 2.0] {
            assert!((eval(&s, x) - eval(&c, x + 0.7)).abs() < 1e-12);
        }
    }

    #[test]
    fn new_validates_and_pads() {
        assert!(Pp::new(1, 2, vec![0.0, 1.0], vec![1.0, 2.0]).is_ok());
        let pp = Pp::new(1, 2, vec![0.0, 1.0], vec![1.0, 2.0]).unwrap();
        assert_eq!(pp.order(), 4);
        assert!(Pp::new(1, 2, vec![0.0, 0.0], vec![1.0, 2.0]).is_err());
        assert!(Pp::new(1, 2, vec![0.5, 1.0], vec![1.0, 2.0]).is_err());
        assert!(Pp::new(1, 2, vec![0.0, 1.0], vec![1.0]).is_err());
        assert!(Pp::new(1, 2, vec![0.0, 1.0], vec![f64::NAN, 1.0]).is_err());
    }

    #[test]
    fn sampling_clamps_and_checks() {
        let pp = Pp::new(
            2,
            2,
            vec![0.0, 1.0, 3.0],
            vec![0.0, 1.0, 5.0, 0.0, 1.0, 2.0, 5.0, 0.0],
        )
        .unwrap();
        let t = [-1.0, 0.0, 0.5, 1.0, 2.0, 3.0, 9.0];
        let m = t.len();
        let (mut q, mut qd, mut qdd, mut qddd) = (
            vec![0.0; 2 * m],
            vec![0.0; 2 * m],
            vec![0.0; 2 * m],
            vec![0.0; 2 * m],
        );
        pp.sample(&t, &mut q, &mut qd, &mut qdd, &mut qddd).unwrap();
        let expect0 = [0.0, 0.0, 0.5, 1.0, 3.0, 5.0, 5.0];
        for (i, e) in expect0.iter().enumerate() {
            assert!((q[2 * i] - e).abs() < 1e-15);
            assert_eq!(q[2 * i + 1], 5.0);
        }
        assert!(pp
            .sample(
                &[f64::NAN],
                &mut [0.0; 2],
                &mut [0.0; 2],
                &mut [0.0; 2],
                &mut [0.0; 2]
            )
            .is_err());
        assert!(pp
            .sample(
                &[0.0],
                &mut [0.0; 1],
                &mut [0.0; 2],
                &mut [0.0; 2],
                &mut [0.0; 2]
            )
            .is_err());
    }

    #[test]
    fn parallel_and_serial_sampling_agree() {
        let n = 6;
        let breaks: Vec<f64> = (0..=7).map(|i| i as f64 * 0.5).collect();
        let coefs: Vec<f64> = (0..7 * n * 6)
            .map(|k| ((k * 37) % 11) as f64 - 5.0)
            .collect();
        let pp = Pp::new(n, 6, breaks, coefs).unwrap();
        let m = 50_000;
        let t: Vec<f64> = (0..m).map(|i| (i as f64 * 7.3) % 3.6 - 0.05).collect();
        let mut a = vec![vec![0.0; m * n]; 4];
        let [q, qd, qdd, qddd] = &mut a[..] else {
            panic!()
        };
        pp.sample(&t, q, qd, qdd, qddd).unwrap();
        for (i, &ti) in t.iter().enumerate().step_by(997) {
            let (eq, eqd, eqdd, eqddd) = pp.eval(ti);
            for j in 0..n {
                assert_eq!(q[i * n + j], eq[j]);
                assert_eq!(qd[i * n + j], eqd[j]);
                assert_eq!(qdd[i * n + j], eqdd[j]);
                assert_eq!(qddd[i * n + j], eqddd[j]);
            }
        }
    }

    #[test]
    fn positions_equal_sampled_positions() {
        let coefs = (0..36).map(|k| (k % 7) as f64 - 3.0).collect();
        let pp = Pp::new(3, 6, vec![0.0, 0.4, 1.0], coefs).unwrap();
        let t: Vec<f64> = (0..100_000)
            .map(|i| (i as f64 * 0.37) % 1.3 - 0.1)
            .collect();
        let m = t.len();
        let mut q = vec![0.0; 3 * m];
        pp.positions(&t, &mut q).unwrap();
        let mut a = vec![vec![0.0; 3 * m]; 4];
        let [sq, sqd, sqdd, sqddd] = &mut a[..] else {
            panic!()
        };
        pp.sample(&t, sq, sqd, sqdd, sqddd).unwrap();
        assert_eq!(&q, sq);
        assert!(pp.positions(&t, &mut q[1..]).is_err());
    }

    #[test]
    fn time_scaling_is_exact() {
        let pp = Pp::new(1, 4, vec![0.0, 2.0], vec![1.0, 2.0, 3.0, 4.0]).unwrap();
        let k = 2.5;
        let s = pp.time_scaled(k).unwrap();
        assert_eq!(s.duration(), 5.0);
        let (q, qd, qdd, qddd) = pp.eval(0.8);
        let (sq, sqd, sqdd, sqddd) = s.eval(0.8 * k);
        assert!((q[0] - sq[0]).abs() < 1e-13);
        assert!((qd[0] / k - sqd[0]).abs() < 1e-13);
        assert!((qdd[0] / (k * k) - sqdd[0]).abs() < 1e-13);
        assert!((qddd[0] / (k * k * k) - sqddd[0]).abs() < 1e-13);
        assert!(pp.time_scaled(0.0).is_err());
    }
}
