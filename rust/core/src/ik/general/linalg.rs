//! Small dense kernels on stack arrays: LU with partial pivoting, solves, a 1-norm
//! condition number, and the null vector of a nearly singular matrix. The
//! factorisation, the condition estimates and the null vector run compiled for AVX2
//! on CPUs that have it (`crate::simd::avx2_dispatch!`; bit-identical results).

/// `N×N` matrix, row-major array of rows.
pub(crate) type Square<const N: usize> = [[f64; N]; N];

use crate::simd::avx2_dispatch;

avx2_dispatch!(
    /// [`Lu::new`], compiled for AVX2 where available.
    fn lu_factor[const N: usize](a: Square<N>) -> Lu<N> = Lu::factor
);

/// An LU factorisation `P A = L U` with partial pivoting, in place.
#[derive(Debug, Clone)]
pub(crate) struct Lu<const N: usize> {
    /// `L` (unit lower, below the diagonal) and `U` (on and above it).
    pub lu: Square<N>,
    /// Row `i` of `P A` is row `perm[i]` of `A`.
    pub perm: [usize; N],
    /// Sign of the permutation.
    pub sign: f64,
    /// `1 / U[k][k]` (±∞ for a zero pivot): the substitutions multiply, so no
    /// division sits on their chains of dependent operations.
    pub inv_diag: [f64; N],
}

impl<const N: usize> Lu<N> {
    /// Factorises `a`. Zero pivots are kept (solves then produce inf/NaN, which
    /// callers test); use [`Lu::regularise`] for inverse iteration. Compiled for
    /// AVX2 where available (`avx2_dispatch!`).
    pub(crate) fn new(a: Square<N>) -> Self {
        lu_factor(a)
    }

    #[inline(always)]
    fn factor(mut a: Square<N>) -> Self {
        let mut perm: [usize; N] = std::array::from_fn(|i| i);
        let mut sign = 1.0;
        for k in 0..N {
            let mut piv = k;
            let mut best = a[k][k].abs();
            for i in k + 1..N {
                if a[i][k].abs() > best {
                    best = a[i][k].abs();
                    piv = i;
                }
            }
            if piv != k {
                a.swap(piv, k);
                perm.swap(piv, k);
                sign = -sign;
            }
            let d = a[k][k];
            if d != 0.0 && N < 10 {
                // Small matrices: rows k+1..N only.
                let inv = 1.0 / d;
                let (top, bottom) = a.split_at_mut(k + 1);
                let pivot = &top[k][k + 1..];
                for row in bottom.iter_mut() {
                    let f = row[k] * inv;
                    row[k] = f;
                    if f != 0.0 {
                        for (x, p) in row[k + 1..].iter_mut().zip(pivot) {
                            *x -= f * p;
                        }
                    }
                }
            } else if d != 0.0 {
                let inv = 1.0 / d;
                // The pivot row padded with zeros in columns 0..=k, so that every
                // update runs over a whole row of fixed length N (unrolled and
                // vectorised); columns 0..k of a row are left as they are
                // (x − f·0 = x), column k then receives the multiplier.
                let pivot: [f64; N] = std::array::from_fn(|j| if j > k { a[k][j] } else { 0.0 });
                for row in a[k + 1..].iter_mut() {
                    let f = row[k] * inv;
                    if f != 0.0 {
                        for (x, p) in row.iter_mut().zip(&pivot) {
                            *x -= f * p;
                        }
                    }
                    row[k] = f;
                }
            }
        }
        let inv_diag = std::array::from_fn(|k| 1.0 / a[k][k]);
        Self {
            lu: a,
            perm,
            sign,
            inv_diag,
        }
    }

    /// Replaces pivots smaller than `tiny` (in absolute value) by `tiny`, so that a
    /// solve with an exactly singular matrix still returns a (huge) null-vector
    /// direction.
    pub(crate) fn regularise(&mut self, tiny: f64) {
        for k in 0..N {
            if self.lu[k][k].abs() < tiny {
                self.lu[k][k] = if self.lu[k][k] < 0.0 { -tiny } else { tiny };
                self.inv_diag[k] = 1.0 / self.lu[k][k];
            }
        }
    }

    /// `det A`.
    pub(crate) fn determinant(&self) -> f64 {
        (0..N).fold(self.sign, |d, k| d * self.lu[k][k])
    }

    /// Solves `A x = b` in place.
    #[inline(always)]
    pub(crate) fn solve(&self, b: &mut [f64; N]) {
        let mut x = [0.0; N];
        for i in 0..N {
            x[i] = b[self.perm[i]];
        }
        for i in 0..N {
            let mut s = x[i];
            for j in 0..i {
                s -= self.lu[i][j] * x[j];
            }
            x[i] = s;
        }
        self.back_substitute(&mut x);
        *b = x;
    }

    /// Solves `U x = b` in place (`U` the upper factor). Row `i` subtracts its terms
    /// oldest unknown first (j = N−1 down to i+1), so that only the last term waits
    /// for the unknown just computed: the chain of dependent operations is two per
    /// row, not N − i.
    #[inline(always)]
    pub(crate) fn back_substitute(&self, x: &mut [f64; N]) {
        for i in (0..N).rev() {
            let mut s = x[i];
            for j in (i + 1..N).rev() {
                s -= self.lu[i][j] * x[j];
            }
            x[i] = s * self.inv_diag[i];
        }
    }

    /// Solves `A X = B` in place for the `M` columns of `x` (`N` rows of `M`): the
    /// substitutions run along rows of `M`, so they vectorise.
    #[inline(always)]
    pub(crate) fn solve_rows<const M: usize>(&self, x: &mut [[f64; M]; N]) {
        *x = self.substitute_rows(std::array::from_fn(|i| x[self.perm[i]]));
    }

    /// `A⁻¹` (by [`Lu::solve_rows`] of the identity, whose permuted rows are made
    /// directly).
    #[inline(always)]
    pub(crate) fn inverse(&self) -> Square<N> {
        self.substitute_rows(std::array::from_fn(|i| {
            std::array::from_fn(|j| f64::from(self.perm[i] == j))
        }))
    }

    /// `U⁻¹ L⁻¹ y` for the already permuted rows `y`.
    #[inline(always)]
    fn substitute_rows<const M: usize>(&self, mut y: [[f64; M]; N]) -> [[f64; M]; N] {
        // Each row accumulates in a local copy (registers), not through memory.
        for i in 0..N {
            let mut acc = y[i];
            for (yj, &f) in y[..i].iter().zip(&self.lu[i][..i]) {
                for (a, b) in acc.iter_mut().zip(yj) {
                    *a -= f * b;
                }
            }
            y[i] = acc;
        }
        for i in (0..N).rev() {
            let mut acc = y[i];
            // Oldest rows first (see `back_substitute`).
            for (yj, &f) in y[i + 1..].iter().zip(&self.lu[i][i + 1..]).rev() {
                for (a, b) in acc.iter_mut().zip(yj) {
                    *a -= f * b;
                }
            }
            let d = self.inv_diag[i];
            for a in acc.iter_mut() {
                *a *= d;
            }
            y[i] = acc;
        }
        y
    }

    /// Solves `Uᵀ Lᵀ P x = b`, i.e. `Aᵀ x = b`, in place.
    #[inline(always)]
    pub(crate) fn solve_transpose(&self, b: &mut [f64; N]) {
        let mut x = *b;
        for i in 0..N {
            let mut s = x[i];
            for j in 0..i {
                s -= self.lu[j][i] * x[j];
            }
            x[i] = s * self.inv_diag[i];
        }
        for i in (0..N).rev() {
            let mut s = x[i];
            // Oldest unknown first (see `back_substitute`).
            for j in (i + 1..N).rev() {
                s -= self.lu[j][i] * x[j];
            }
            x[i] = s;
        }
        for i in 0..N {
            b[self.perm[i]] = x[i];
        }
    }
}

/// 1-norm of a matrix.
pub(crate) fn norm1<const N: usize>(a: &Square<N>) -> f64 {
    // Column sums accumulated row by row (contiguous, vectorised).
    let mut col = [0.0; N];
    for row in a {
        for (c, x) in col.iter_mut().zip(row) {
            *c += x.abs();
        }
    }
    col.iter().fold(0.0, |m, &c| f64::max(m, c))
}

/// Exact 1-norm condition number `‖A‖₁ ‖A⁻¹‖₁` from a factorisation (N solves);
/// infinite for a singular or non-finite matrix.
#[cfg(test)]
pub(crate) fn cond1<const N: usize>(a: &Square<N>, lu: &Lu<N>) -> f64 {
    let mut inv_norm: f64 = 0.0;
    for j in 0..N {
        let mut e = [0.0; N];
        e[j] = 1.0;
        lu.solve(&mut e);
        let s: f64 = e.iter().map(|x| x.abs()).sum();
        if !s.is_finite() {
            return f64::INFINITY;
        }
        inv_norm = inv_norm.max(s);
    }
    let c = norm1(a) * inv_norm;
    if c.is_finite() {
        c
    } else {
        f64::INFINITY
    }
}

avx2_dispatch!(
    /// Upper bound `√(κ₁ κ∞) ≥ κ₂` of the 2-norm condition number from a factorisation
    /// (N solves; `‖X‖₂ ≤ √(‖X‖₁ ‖X‖∞)` for `A` and `A⁻¹`); infinite for a singular or
    /// non-finite matrix. At least as tight as `N·κ₁` (since `κ∞ ≤ N² κ₁`).
    pub(crate) fn cond2_bound[const N: usize](a: &Square<N>, lu: &Lu<N>) -> f64 = cond2_bound_impl
);

#[inline(always)]
fn cond2_bound_impl<const N: usize>(a: &Square<N>, lu: &Lu<N>) -> f64 {
    // A⁻¹ by one multi-column solve (its substitutions run along rows of N, so they
    // vectorise), then its 1- and ∞-norms.
    let inv = lu.inverse();
    let mut row_max: f64 = 0.0;
    for r in &inv {
        let s: f64 = r.iter().map(|x| x.abs()).sum();
        if !s.is_finite() {
            // Also a NaN entry (which `max` would skip).
            return f64::INFINITY;
        }
        row_max = row_max.max(s);
    }
    let col_max = norm1(&inv);
    let norm_inf = a
        .iter()
        .map(|r| r.iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let c = (norm1(a) * norm_inf * col_max * row_max).sqrt();
    if c.is_finite() {
        c
    } else {
        f64::INFINITY
    }
}

avx2_dispatch!(
    /// Estimate of `‖A‖₁ ‖A⁻¹‖₁` from a factorisation: Hager's (Higham's LAPACK
    /// `dlacon`) estimator of `‖A⁻¹‖₁`, a lower bound that is usually within a factor
    /// of ~3, with 4–10 solves instead of N; infinite for a singular or non-finite
    /// matrix.
    pub(crate) fn cond1_est[const N: usize](a: &Square<N>, lu: &Lu<N>) -> f64 = cond1_est_impl
);

#[inline(always)]
fn cond1_est_impl<const N: usize>(a: &Square<N>, lu: &Lu<N>) -> f64 {
    let mut x = [1.0 / N as f64; N];
    let mut est = 0.0f64;
    for it in 0..5 {
        let mut y = x;
        lu.solve(&mut y);
        let ny: f64 = y.iter().map(|v| v.abs()).sum();
        if !ny.is_finite() {
            return f64::INFINITY;
        }
        if it > 0 && ny <= est {
            break;
        }
        est = ny;
        let mut z: [f64; N] = std::array::from_fn(|i| if y[i] >= 0.0 { 1.0 } else { -1.0 });
        lu.solve_transpose(&mut z);
        let (mut jmax, mut zmax) = (0, 0.0f64);
        for (j, v) in z.iter().enumerate() {
            if v.abs() > zmax {
                zmax = v.abs();
                jmax = j;
            }
        }
        let ztx: f64 = z.iter().zip(&x).map(|(p, q)| p * q).sum();
        if it > 0 && zmax <= ztx {
            break;
        }
        x = [0.0; N];
        x[jmax] = 1.0;
    }
    let c = norm1(a) * est;
    if c.is_finite() {
        c
    } else {
        f64::INFINITY
    }
}

avx2_dispatch!(
    /// A unit null vector of a nearly singular `a` by two steps of inverse iteration
    /// (the factorisation is regularised, so an exactly singular `a` works too).
    pub(crate) fn null_vector[const N: usize](a: &Square<N>) -> [f64; N] = null_vector_impl
);

#[inline(always)]
fn null_vector_impl<const N: usize>(a: &Square<N>) -> [f64; N] {
    let scale = norm1(a).max(f64::MIN_POSITIVE);
    let mut lu = Lu::factor(*a);
    lu.regularise(scale * 1e-300_f64.max(f64::EPSILON * 1e-3));
    // A fixed start with no special structure. The first step solves `U x = x0`
    // only (the start `Pᵀ L x0` of a full solve, as EISPACK's `invit`: the same
    // amplification of the null direction without the forward substitution).
    let mut x: [f64; N] = std::array::from_fn(|i| 1.0 + 0.3 * ((i * 7 % 11) as f64) / 11.0);
    // Unit length after each step; a step whose result cannot be normalised ends it.
    let normalise = |x: &mut [f64; N]| {
        let n = x.iter().map(|v| v * v).sum::<f64>().sqrt();
        let ok = n.is_finite() && n > 0.0;
        if ok {
            let inv = 1.0 / n;
            for v in x.iter_mut() {
                *v *= inv;
            }
        }
        ok
    };
    lu.back_substitute(&mut x);
    if normalise(&mut x) {
        lu.solve(&mut x);
        normalise(&mut x);
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ik::general::params::{decomp_iters, SVD_EPS};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn lu_solves_and_transposed_solves() {
        let a: Square<4> = [
            [2.0, -1.0, 0.5, 3.0],
            [0.1, 4.0, -2.0, 1.0],
            [7.0, 0.0, 1.0, -1.0],
            [-3.0, 2.0, 2.0, 0.5],
        ];
        let x = [1.0, -2.0, 0.25, 3.0];
        let mut b = [0.0; 4];
        let mut bt = [0.0; 4];
        for i in 0..4 {
            for j in 0..4 {
                b[i] += a[i][j] * x[j];
                bt[i] += a[j][i] * x[j];
            }
        }
        let lu = Lu::new(a);
        let det = nalgebra::Matrix4::from_fn(|i, j| a[i][j]).determinant();
        assert!((lu.determinant() - det).abs() < 1e-12 * det.abs());
        lu.solve(&mut b);
        lu.solve_transpose(&mut bt);
        for i in 0..4 {
            assert!((b[i] - x[i]).abs() < 1e-14);
            assert!((bt[i] - x[i]).abs() < 1e-14);
        }
        let c = cond1(&a, &lu);
        assert!(c > 1.0 && c < 1e3, "{c}");
        let nm = nalgebra::Matrix4::from_fn(|i, j| a[i][j]);
        let sv = nm
            .try_svd(false, false, SVD_EPS, decomp_iters(4))
            .map(|s| s.singular_values);
        let Some(sv) = sv else {
            panic!("SVD of a finite 4×4 matrix did not converge");
        };
        let c2 = sv.max() / sv.min();
        let cb = cond2_bound(&a, &lu);
        assert!(
            cb >= c2 * (1.0 - 1e-12) && cb <= 4.0 * c * (1.0 + 1e-12),
            "{cb} vs κ₂ {c2}"
        );
        let ce = cond1_est(&a, &lu);
        assert!(ce <= c * (1.0 + 1e-12) && ce >= c / 3.0, "{ce} vs {c}");
    }

    /// `solve_rows` against column-by-column `solve` and against `A X = B`.
    #[test]
    fn multi_column_solve_matches_single_solves() {
        let a: Square<4> = [
            [0.2, -1.0, 0.5, 3.0],
            [0.1, 4.0, -2.0, 1.0],
            [7.0, 0.0, 1.0, -1.0],
            [-3.0, 2.0, 2.0, 0.5],
        ];
        let b: [[f64; 3]; 4] = [
            [1.0, 0.0, -2.0],
            [0.5, 3.0, 1.0],
            [-1.0, 2.0, 0.25],
            [4.0, -0.5, 0.0],
        ];
        let lu = Lu::new(a);
        let mut x = b;
        lu.solve_rows(&mut x);
        for j in 0..3 {
            let mut col: [f64; 4] = std::array::from_fn(|i| b[i][j]);
            lu.solve(&mut col);
            for i in 0..4 {
                assert!((x[i][j] - col[i]).abs() < 1e-14);
                let ax: f64 = (0..4).map(|k| a[i][k] * x[k][j]).sum();
                assert!((ax - b[i][j]).abs() < 1e-13, "{ax} vs {}", b[i][j]);
            }
        }
    }

    #[test]
    fn null_vector_of_exactly_singular_matrix() {
        // Rank 2: third row = row0 + 2 row1.
        let a: Square<3> = [[1.0, 2.0, 3.0], [-1.0, 0.5, 2.0], [-1.0, 3.0, 7.0]];
        let v = null_vector(&a);
        for r in a {
            let s: f64 = r.iter().zip(&v).map(|(x, y)| x * y).sum();
            assert!(s.abs() < 1e-13, "{s}");
        }
        assert!((v.iter().map(|x| x * x).sum::<f64>() - 1.0).abs() < 1e-14);
        let lu = Lu::new(a);
        assert!(cond1(&a, &lu) > 1e14);
    }

    /// A nearly singular 6×6 (σ_min/σ_max = 1e-12, the others ≥ 0.1) with random
    /// singular vectors: the two inverse-iteration steps leave `‖A x‖ ≤ 1e-9` (the
    /// direction error is about `σ_min / (σ_5 |u_minᵀ b|)` for the last step's right
    /// side `b`, so it varies from matrix to matrix: LAPACK's `dgesv` twice from
    /// ones gives a median of 3e-12, 99% below 1.4e-10 and at worst 6e-9 over 2,000
    /// such matrices; here the worst of 50 is 3.5e-10).
    #[test]
    fn null_vector_of_nearly_singular_matrix() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for _ in 0..50 {
            // A = U diag(σ) Vᵀ with random orthogonal U, V (QR of random matrices).
            let rand6 = |rng: &mut ChaCha8Rng| {
                nalgebra::Matrix6::<f64>::from_fn(|_, _| rng.random_range(-1.0..1.0))
                    .qr()
                    .q()
            };
            let (u, v) = (rand6(&mut rng), rand6(&mut rng));
            let sig = nalgebra::Vector6::new(1.0, 0.7, 0.4, 0.2, 0.1, 1e-12);
            let m = u * nalgebra::Matrix6::from_diagonal(&sig) * v.transpose();
            let a: Square<6> = std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)]));
            let d = null_vector(&a);
            let dn = nalgebra::Vector6::from_iterator(d.iter().copied());
            assert!((dn.norm() - 1.0).abs() < 1e-15);
            assert!((m * dn).norm() < 1e-9, "{}", (m * dn).norm());
        }
    }
}
