//! Deflation of the 8 spurious eigenvalues `x = ±i` (24 → 16).
//!
//! With `x = tan(θ3/2)`, `(1 + x²)·Σ(θ3)` at `x = ±i` is `2 (Σc ± i Σs)`, and
//! `Σc + i Σs = N (Pc + i Ps) (HALF ⊗ HALF)`. Per 3-vector block of the 15-vector the
//! rotation part `Kc + i Ks` has rank one, so `Pc + i Ps` (arm-only, 14×9) has rank
//! ≤ 4 and its null space `K` (dimension 5) does not depend on the pose (the pose
//! enters through the left factor `N` and through `P0`, which does not appear here).
//! The null space of `M(i)` — `y` with `y[0..9] ∈ K` and `y[3..12] ∈ K` — is then
//! arm-only too, of dimension 4 for general arms, and the companion pencil's
//! eigenvectors `z = [u; i u]` at `x = i` (with their conjugates at `−i`) span a real
//! 8-dimensional right deflating subspace `Z1`, the same for every pose (and every θ3
//! shift γ, which maps ±i to themselves and keeps the null space).
//!
//! Per pose, with `Z = [Z1 Z2]` orthogonal (arm-only) and `Q2` an orthonormal basis of
//! the complement of `L1 Z1` (QZ route), the 16×16 pencil `(Q2ᵀ L0 Z2, Q2ᵀ L1 Z2)`
//! has exactly the 16 remaining eigenvalues; for the standard-eigenvalue route the
//! 16×16 matrix is `Z2ᵀ L1⁻¹ L0 Z2` (`L1⁻¹ L0 Z1 = Z1 Λ`, so `Z2ᵀ L1⁻¹ L0 Z1 = 0`).

use super::assembly::{Lhs, HALF};
use crate::ik::general::linalg::{Lu, Square};
use crate::ik::general::params::{decomp_iters, EIG_EPS, SVD_EPS};
use crate::simd::avx2_dispatch;
use nalgebra::{Complex, SMatrix};

/// The arm-only deflating subspace of the spurious roots.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Deflation {
    /// Orthonormal basis of the spurious subspace: `z1[k]` is column k (24 entries).
    pub z1: [[f64; 24]; 8],
    /// Orthonormal basis of its complement: `z2[k]` is column k.
    pub z2: [[f64; 24]; 16],
    /// `Z2` by rows: `z2t[p][k] = z2[k][p]`.
    z2t: [[f64; 16]; 24],
    /// `Z2topᵀ Z2bot` (arm-only part of the shifted-eig matrix, see
    /// [`Deflation::matrix`]).
    g: [[f64; 16]; 16],
}

avx2_dispatch!(
    fn matrix_avx2[](
        d: &Deflation,
        lu: &Lu<12>,
        b: &Square<12>,
        c: &Square<12>,
        h: &mut Square<16>,
    ) = Deflation::matrix_impl
);

/// `y ← M x` for a 12×12 row-major `M`, accumulated with sign `sg`.
#[inline]
fn mul_acc(m: &Square<12>, x: &[f64], y: &mut [f64], sg: f64) {
    for (yi, row) in y.iter_mut().zip(m.iter()) {
        let mut s = 0.0;
        for (a, b) in row.iter().zip(x) {
            s += a * b;
        }
        *yi += sg * s;
    }
}

impl Deflation {
    /// The deflating subspace of an arm, or `None` when `M(i)` does not have a
    /// clean four-dimensional null space (then the solver uses the 24×24 pencil).
    pub(crate) fn new(lhs: &Lhs) -> Option<Self> {
        // F = (Pc + i Ps)(HALF ⊗ HALF), 14×9 complex.
        let mut f = SMatrix::<Complex<f64>, 14, 9>::zeros();
        for r in 0..14 {
            for pp in 0..3 {
                for qq in 0..3 {
                    let mut v = Complex::new(0.0, 0.0);
                    for j in 0..3 {
                        for k in 0..3 {
                            let h = HALF[j][pp] * HALF[k][qq];
                            if h != 0.0 {
                                v += Complex::new(
                                    lhs.p[1][(r, 3 * j + k)],
                                    lhs.p[2][(r, 3 * j + k)],
                                ) * h;
                            }
                        }
                    }
                    f[(r, 3 * pp + qq)] = v;
                }
            }
        }
        // G y = 0 ⇔ F y[0..9] = 0 and F y[3..12] = 0.
        let mut g = SMatrix::<Complex<f64>, 28, 12>::zeros();
        for r in 0..14 {
            for j in 0..9 {
                g[(r, j)] = f[(r, j)];
                g[(14 + r, 3 + j)] = f[(r, j)];
            }
        }
        let svd = g.try_svd(false, true, SVD_EPS, decomp_iters(12))?;
        let vt = svd.v_t?;
        let sv = svd.singular_values;
        let mut idx: [usize; 12] = std::array::from_fn(|i| i);
        idx.sort_unstable_by(|&a, &b| sv[b].total_cmp(&sv[a]));
        let s0 = sv[idx[0]];
        if !(s0 > 0.0 && sv[idx[7]] > 1e-6 * s0 && sv[idx[8]] < 1e-11 * s0) {
            return None;
        }
        // Real basis of span{[u; i u], conj}: [Re u; −Im u], [Im u; Re u].
        let mut v = SMatrix::<f64, 24, 8>::zeros();
        for k in 0..4 {
            let row = idx[8 + k];
            for j in 0..12 {
                let u = vt[(row, j)].conj();
                v[(j, 2 * k)] = u.re;
                v[(12 + j, 2 * k)] = -u.im;
                v[(j, 2 * k + 1)] = u.im;
                v[(12 + j, 2 * k + 1)] = u.re;
            }
        }
        let qr = v.qr();
        let r = qr.r();
        let dmax = (0..8).map(|k| r[(k, k)].abs()).fold(0.0, f64::max);
        if (0..8).any(|k| r[(k, k)].abs() < 1e-8 * dmax) {
            return None;
        }
        let q1 = qr.q();
        let proj = SMatrix::<f64, 24, 24>::identity() - q1 * q1.transpose();
        let eig = proj.try_symmetric_eigen(EIG_EPS, decomp_iters(24))?;
        let mut order: [usize; 24] = std::array::from_fn(|i| i);
        order.sort_unstable_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
        if eig.eigenvalues[order[15]] < 0.5 || eig.eigenvalues[order[16]] > 0.5 {
            return None;
        }
        let z1 = std::array::from_fn(|k| std::array::from_fn(|i| q1[(i, k)]));
        let z2 = std::array::from_fn(|k| std::array::from_fn(|i| eig.eigenvectors[(i, order[k])]));
        let z2: [[f64; 24]; 16] = z2;
        let z2t = std::array::from_fn(|p| std::array::from_fn(|k| z2[k][p]));
        let g = std::array::from_fn(|i| {
            std::array::from_fn(|k| (0..12).map(|p| z2[i][p] * z2[k][12 + p]).sum())
        });
        Some(Self { z1, z2, z2t, g })
    }

    /// The deflated 16×16 pencil `(Q2ᵀ L0 Z2, Q2ᵀ L1 Z2)` of the companion pencil
    /// `L0 = [[0, I], [−C, −B]]`, `L1 = [[I, 0], [0, A]]` of `A x² + B x + C`.
    #[inline(never)]
    pub(crate) fn pencil(
        &self,
        a: &Square<12>,
        b: &Square<12>,
        c: &Square<12>,
    ) -> (Square<16>, Square<16>) {
        // X = L1 Z1 (columns), W0 = L0 Z2, W1 = L1 Z2 (columns).
        let mut x = [[0.0; 24]; 8];
        for (xk, zk) in x.iter_mut().zip(&self.z1) {
            xk[..12].copy_from_slice(&zk[..12]);
            mul_acc(a, &zk[12..], &mut xk[12..], 1.0);
        }
        let mut w0 = [[0.0; 24]; 16];
        let mut w1 = [[0.0; 24]; 16];
        for k in 0..16 {
            let z = &self.z2[k];
            w0[k][..12].copy_from_slice(&z[12..]);
            mul_acc(c, &z[..12], &mut w0[k][12..], -1.0);
            mul_acc(b, &z[12..], &mut w0[k][12..], -1.0);
            w1[k][..12].copy_from_slice(&z[..12]);
            mul_acc(a, &z[12..], &mut w1[k][12..], 1.0);
        }
        // Householder QR of X; apply each reflector to W0, W1 (Qᵀ from the left).
        let mut v = [0.0; 24];
        for k in 0..8 {
            let col = x[k];
            let tail: f64 = col[k + 1..].iter().map(|t| t * t).sum();
            if tail == 0.0 {
                continue;
            }
            let x0 = col[k];
            let norm = (x0 * x0 + tail).sqrt();
            let beta = if x0 >= 0.0 { -norm } else { norm };
            let tau = (beta - x0) / beta;
            let f = 1.0 / (x0 - beta);
            v[k] = 1.0;
            for i in k + 1..24 {
                v[i] = col[i] * f;
            }
            let apply = |w: &mut [f64; 24]| {
                let mut s = 0.0;
                for i in k..24 {
                    s += v[i] * w[i];
                }
                s *= tau;
                for i in k..24 {
                    w[i] -= s * v[i];
                }
            };
            for xj in x[k + 1..].iter_mut() {
                apply(xj);
            }
            for w in w0.iter_mut().chain(w1.iter_mut()) {
                apply(w);
            }
        }
        let mut p0 = [[0.0; 16]; 16];
        let mut p1 = [[0.0; 16]; 16];
        for i in 0..16 {
            for k in 0..16 {
                p0[i][k] = w0[k][8 + i];
                p1[i][k] = w1[k][8 + i];
            }
        }
        (p0, p1)
    }

    /// The deflated 16×16 matrix `Z2ᵀ L1⁻¹ L0 Z2`, `L1⁻¹ L0 = [[0, I], [−A⁻¹C, −A⁻¹B]]`
    /// (`lu` factorises A). With `Z2 = [Zt; Zb]` (top and bottom 12 rows) this is
    /// `Ztᵀ Zb + Zbᵀ A⁻¹ R`, `R = −C Zt − B Zb`; `Ztᵀ Zb` is arm-only (precomputed).
    /// Every product runs along contiguous rows of 16 (compiled for AVX2 where
    /// available).
    pub(crate) fn matrix(&self, lu: &Lu<12>, b: &Square<12>, c: &Square<12>) -> Square<16> {
        let mut h = [[0.0; 16]; 16];
        self.matrix_into(lu, b, c, &mut h);
        h
    }

    /// [`Deflation::matrix`] written into `h` (the four-pose path builds each pose's
    /// matrix in its slot of the group's storage instead of copying it there).
    pub(crate) fn matrix_into(
        &self,
        lu: &Lu<12>,
        b: &Square<12>,
        c: &Square<12>,
        h: &mut Square<16>,
    ) {
        matrix_avx2(self, lu, b, c, h)
    }

    #[inline(always)]
    fn matrix_impl(&self, lu: &Lu<12>, b: &Square<12>, c: &Square<12>, h: &mut Square<16>) {
        let mut r = [[0.0; 16]; 12];
        for (ri, (ci, bi)) in r.iter_mut().zip(c.iter().zip(b)) {
            // The columns where row i of B or C is nonzero: a quarter of each row of
            // the stacked pencil is structurally zero.
            let nz = |p: &usize| ci[*p] != 0.0 || bi[*p] != 0.0;
            let lo = (0..12).find(nz).unwrap_or(12);
            let hi = (lo..12).rfind(nz).map_or(lo, |p| p + 1);
            // Accumulated in a local row (registers), not through memory.
            let mut acc = [0.0; 16];
            for p in lo..hi {
                let (cp, bp) = (ci[p], bi[p]);
                let (zt, zb) = (&self.z2t[p], &self.z2t[12 + p]);
                for k in 0..16 {
                    acc[k] -= cp * zt[k] + bp * zb[k];
                }
            }
            *ri = acc;
        }
        lu.solve_rows(&mut r);
        *h = self.g;
        for (hi, zi) in h.iter_mut().zip(&self.z2) {
            let mut acc = *hi;
            for (&zp, rp) in zi[12..].iter().zip(&r) {
                for (hk, rk) in acc.iter_mut().zip(rp) {
                    *hk += zp * rk;
                }
            }
            *hi = acc;
        }
    }
}
