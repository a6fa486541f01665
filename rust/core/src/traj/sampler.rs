//! The sampling loops of [`Pp`]: the segment cursor, the joint-by-joint Horner loops
//! for any number of joints, and the six-joint kernels with the joints in vector
//! lanes (AVX2 where the CPU has it), bit-identical to the joint loops. [`Pp::sample`]
//! and [`Pp::positions`] check the shapes, split the work and pick the loop.

use super::pp::Pp;
use crate::simd::avx2_dispatch;

/// Segment search for a run of time points: sorted times (the usual case) hit the
/// segment of the previous point, anything else falls back to a binary search.
struct Cursor<'a> {
    breaks: &'a [f64],
    tend: f64,
    last: usize,
    seg: usize,
    lo: f64,
    hi: f64,
}

impl<'a> Cursor<'a> {
    fn new(pp: &'a Pp) -> Self {
        let mut c = Self {
            breaks: pp.breaks(),
            tend: pp.duration(),
            last: pp.segments() - 1,
            seg: 0,
            lo: 0.0,
            hi: 0.0,
        };
        c.set(0);
        c
    }

    fn set(&mut self, s: usize) {
        self.seg = s;
        self.lo = self.breaks[s];
        self.hi = if s == self.last {
            f64::INFINITY
        } else {
            self.breaks[s + 1]
        };
    }

    /// The segment of `t` (clamped to `[0, duration]`) and the local time in it.
    #[inline(always)]
    fn locate(&mut self, t: f64) -> (usize, f64) {
        let tc = t.clamp(0.0, self.tend);
        if !(tc >= self.lo && tc < self.hi) {
            let s = self.breaks[1..=self.last].partition_point(|&b| b <= tc);
            self.set(s);
        }
        (self.seg, tc - self.lo)
    }
}

/// The sampling loop for polynomials of `K` coefficients and any number of joints
/// (joint by joint; [`sample_rows`] is the same for a fixed number, lane = joint).
#[inline(never)]
pub(super) fn joint_rows<const K: usize>(pp: &Pp, t: &[f64], out: Outs<'_>) {
    let Outs { q, qd, qdd, qddd } = out;
    let n = pp.n_joints();
    let mut cur = Cursor::new(pp);
    let rows = t
        .iter()
        .zip(q.chunks_exact_mut(n))
        .zip(qd.chunks_exact_mut(n))
        .zip(qdd.chunks_exact_mut(n))
        .zip(qddd.chunks_exact_mut(n));
    for ((((&ti, q), qd), qdd), qddd) in rows {
        let (seg, x) = cur.locate(ti);
        let block = &pp.coefs()[seg * n * K..(seg + 1) * n * K];
        let outs = q.iter_mut().zip(qd).zip(qdd).zip(qddd);
        for (c, (((q, qd), qdd), qddd)) in block.chunks_exact(K).zip(outs) {
            let Ok(c) = <&[f64; K]>::try_from(c) else {
                continue;
            };
            // Horner for p, p', p''/2, p'''/6 in one pass.
            let (mut p0, mut p1, mut p2, mut p3) = (c[K - 1], 0.0, 0.0, 0.0);
            for i in (0..K - 1).rev() {
                p3 = p3 * x + p2;
                p2 = p2 * x + p1;
                p1 = p1 * x + p0;
                p0 = p0 * x + c[i];
            }
            *q = p0;
            *qd = p1;
            *qdd = 2.0 * p2;
            *qddd = 6.0 * p3;
        }
    }
}

/// The positions loop for any number of joints ([`positions_rows`] for a fixed one).
#[inline(never)]
pub(super) fn joint_positions<const K: usize>(pp: &Pp, t: &[f64], q: &mut [f64]) {
    let n = pp.n_joints();
    let mut cur = Cursor::new(pp);
    for (&ti, q) in t.iter().zip(q.chunks_exact_mut(n)) {
        let (seg, x) = cur.locate(ti);
        let block = &pp.coefs()[seg * n * K..(seg + 1) * n * K];
        for (c, q) in block.chunks_exact(K).zip(q) {
            let Ok(c) = <&[f64; K]>::try_from(c) else {
                continue;
            };
            let mut p0 = c[K - 1];
            for i in (0..K - 1).rev() {
                p0 = p0 * x + c[i];
            }
            *q = p0;
        }
    }
}

/// The four outputs of a sampling run, each M × n row-major.
pub(super) struct Outs<'a> {
    pub(super) q: &'a mut [f64],
    pub(super) qd: &'a mut [f64],
    pub(super) qdd: &'a mut [f64],
    pub(super) qddd: &'a mut [f64],
}

/// The coefficient count `K` and joint count `N` of a lane kernel, as an argument (so
/// that the AVX2 dispatch can infer them).
#[derive(Clone, Copy)]
pub(super) struct Dims<const K: usize, const N: usize>;

/// The coefficients of joint `j` on one segment (`block`: n × K values, joint-major)
/// turned power-major, `c[i][j]`, so that one power of every joint is one vector.
#[inline(always)]
fn power_major<const K: usize, const N: usize>(block: &[f64]) -> [[f64; N]; K] {
    let mut c = [[0.0; N]; K];
    for (j, cj) in block.chunks_exact(K).take(N).enumerate() {
        for i in 0..K {
            c[i][j] = cj[i];
        }
    }
    c
}

avx2_dispatch!(
    /// [`Pp::sample`]'s loop for `N` joints (lane = joint), compiled for AVX2 where
    /// the CPU has it: the segment's coefficients are turned power-major when the
    /// segment changes, and each time point's Horner steps run as vectors over the
    /// joints, with each joint's operations those of [`joint_rows`] in its order (no
    /// FMA), so the values are the same bit for bit; rows are written whole.
    pub(super) fn sample_rows[const K: usize, const N: usize](
        dims: Dims<K, N>,
        pp: &Pp,
        t: &[f64],
        out: Outs<'_>,
    ) = sample_rows_impl::<K, N>
);

#[inline(always)]
fn sample_rows_impl<const K: usize, const N: usize>(
    _: Dims<K, N>,
    pp: &Pp,
    t: &[f64],
    out: Outs<'_>,
) {
    let Outs { q, qd, qdd, qddd } = out;
    let mut cur = Cursor::new(pp);
    let mut seg = usize::MAX;
    let mut c = [[0.0; N]; K];
    let rows = t
        .iter()
        .zip(q.chunks_exact_mut(N))
        .zip(qd.chunks_exact_mut(N))
        .zip(qdd.chunks_exact_mut(N))
        .zip(qddd.chunks_exact_mut(N));
    for ((((&ti, q), qd), qdd), qddd) in rows {
        let (s, x) = cur.locate(ti);
        if s != seg {
            c = power_major::<K, N>(&pp.coefs()[s * N * K..(s + 1) * N * K]);
            seg = s;
        }
        let (mut p0, mut p1, mut p2, mut p3) = (c[K - 1], [0.0; N], [0.0; N], [0.0; N]);
        for i in (0..K - 1).rev() {
            for j in 0..N {
                p3[j] = p3[j] * x + p2[j];
                p2[j] = p2[j] * x + p1[j];
                p1[j] = p1[j] * x + p0[j];
                p0[j] = p0[j] * x + c[i][j];
            }
        }
        for j in 0..N {
            p2[j] *= 2.0;
            p3[j] *= 6.0;
        }
        q.copy_from_slice(&p0);
        qd.copy_from_slice(&p1);
        qdd.copy_from_slice(&p2);
        qddd.copy_from_slice(&p3);
    }
}

avx2_dispatch!(
    /// [`Pp::positions`]'s loop for `N` joints, lane = joint (as [`sample_rows`]; the
    /// values of [`joint_positions`] bit for bit).
    pub(super) fn positions_rows[const K: usize, const N: usize](
        dims: Dims<K, N>,
        pp: &Pp,
        t: &[f64],
        q: &mut [f64],
    ) = positions_rows_impl::<K, N>
);

#[inline(always)]
fn positions_rows_impl<const K: usize, const N: usize>(
    _: Dims<K, N>,
    pp: &Pp,
    t: &[f64],
    q: &mut [f64],
) {
    let mut cur = Cursor::new(pp);
    let mut seg = usize::MAX;
    let mut c = [[0.0; N]; K];
    for (&ti, q) in t.iter().zip(q.chunks_exact_mut(N)) {
        let (s, x) = cur.locate(ti);
        if s != seg {
            c = power_major::<K, N>(&pp.coefs()[s * N * K..(s + 1) * N * K]);
            seg = s;
        }
        let mut p0 = c[K - 1];
        for i in (0..K - 1).rev() {
            for j in 0..N {
                p0[j] = p0[j] * x + c[i][j];
            }
        }
        q.copy_from_slice(&p0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The six-joint lane kernels against the any-joint loops (the previous kernels,
    /// joint by joint): the same values bit for bit, for every order, with sorted,
    /// unsorted and clamped times.
    #[test]
    fn lane_kernels_are_bit_identical_to_the_joint_loop() {
        let n = 6;
        let segs = 9;
        let breaks: Vec<f64> = (0..=segs)
            .map(|i| (i as f64 * 0.37).sin().abs() + i as f64)
            .collect();
        let mut breaks = breaks;
        breaks[0] = 0.0;
        let m = 5000;
        let sorted: Vec<f64> = (0..m).map(|i| i as f64 * 10.5 / m as f64 - 0.3).collect();
        let shuffled: Vec<f64> = (0..m)
            .map(|i| ((i * 7919) % m) as f64 * 10.5 / m as f64 - 0.3)
            .collect();
        for order in [2, 4, 5, 6, 7, 8] {
            let coefs: Vec<f64> = (0..segs * n * order)
                .map(|k| ((k as f64) * 0.731).sin() * 3.0)
                .collect();
            let pp = Pp::new(n, order, breaks.clone(), coefs).unwrap();
            for t in [&sorted, &shuffled] {
                let mut lanes = vec![vec![0.0; m * n]; 4];
                let mut joint = vec![vec![0.0; m * n]; 4];
                let [a, b, c, d] = &mut lanes[..] else {
                    panic!()
                };
                pp.sample(t, a, b, c, d).unwrap();
                let [e, f, g, h] = &mut joint[..] else {
                    panic!()
                };
                let out = Outs {
                    q: e,
                    qd: f,
                    qdd: g,
                    qddd: h,
                };
                match pp.order() {
                    4 => joint_rows::<4>(&pp, t, out),
                    6 => joint_rows::<6>(&pp, t, out),
                    _ => joint_rows::<8>(&pp, t, out),
                }
                for (x, y) in lanes.iter().zip(&joint) {
                    assert!(
                        x.iter().zip(y).all(|(u, v)| u.to_bits() == v.to_bits()),
                        "order {order}"
                    );
                }
                let mut pos = vec![0.0; m * n];
                pp.positions(t, &mut pos).unwrap();
                let mut pos_joint = vec![0.0; m * n];
                match pp.order() {
                    4 => joint_positions::<4>(&pp, t, &mut pos_joint),
                    6 => joint_positions::<6>(&pp, t, &mut pos_joint),
                    _ => joint_positions::<8>(&pp, t, &mut pos_joint),
                }
                assert!(pos
                    .iter()
                    .zip(&pos_joint)
                    .all(|(u, v)| u.to_bits() == v.to_bits()));
                // The dispatched (AVX2 where present) and portable builds agree too.
                let mut port = vec![vec![0.0; m * n]; 4];
                let [a, b, c, d] = &mut port[..] else {
                    panic!()
                };
                let out = Outs {
                    q: a,
                    qd: b,
                    qdd: c,
                    qddd: d,
                };
                match pp.order() {
                    4 => sample_rows_impl(Dims::<4, 6>, &pp, t, out),
                    6 => sample_rows_impl(Dims::<6, 6>, &pp, t, out),
                    _ => sample_rows_impl(Dims::<8, 6>, &pp, t, out),
                }
                assert_eq!(port, lanes);
            }
        }
    }
}
