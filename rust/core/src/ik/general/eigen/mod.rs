//! Eigenvalues of a real square matrix: balancing, Householder reduction to upper
//! Hessenberg form, and the Francis double-shift QR iteration (eigenvalues only, no
//! Schur vectors). Fixed-size, stack-only, with an iteration cap: a matrix that does
//! not converge (or contains NaN) is reported, never looped on.
//!
//! This is the "shifted standard eigenvalue" route of the general solver: nalgebra
//! has no QZ and its Schur decomposition always forms the orthogonal factor and
//! unwraps on non-convergence.

use crate::ik::general::linalg::Square;
use crate::simd::avx2_dispatch;

/// Largest exponent `|k|` of one row's balancing factor `f = 2^k`: `f` and `1/f`
/// stay finite and normal (2^±1022). For finite sums `c`, `r > 0` the inner loops
/// (`c·4^±1` per step until `c` is within a factor 2 of `r`) end by themselves after
/// at most log₄(f64::MAX / 5e-324) ≈ 1049 steps, and below 1022 for every pair of
/// normal sums; the bound stops the loops where `c` overflows to inf on the way (sums
/// near f64::MAX) and keeps `f` representable for subnormal ones.
const MAX_EXP: i32 = 1022;

/// Balances `a` in place (Parlett–Reinsch, radix 2, so exact): row and column norms
/// become comparable, which improves the accuracy of the computed eigenvalues of
/// badly scaled matrices such as companion matrices.
///
/// Every loop is bounded: at most 40 sweeps, and per row a scale factor `f = 2^k`
/// with `|k| ≤` [`MAX_EXP`].
#[inline(always)]
pub(crate) fn balance<const N: usize>(a: &mut Square<N>, n: usize) {
    const RADIX: f64 = 2.0;
    let sqrdx = RADIX * RADIX;
    let mut done = false;
    let mut sweeps = 0;
    while !done && sweeps < 40 {
        done = true;
        sweeps += 1;
        for i in 0..n {
            let mut r = 0.0;
            let mut c = 0.0;
            for j in 0..n {
                if j != i {
                    c += a[j][i].abs();
                    r += a[i][j].abs();
                }
            }
            // A row or column with a non-finite sum is left as it is (scaling
            // cannot help, and `c /= 4` on inf would never end).
            if c != 0.0 && r != 0.0 && c.is_finite() && r.is_finite() {
                let mut g = r / RADIX;
                let mut f = 1.0;
                let s = c + r;
                // f = 2^k: each step changes k by one.
                let mut k = 0;
                while c < g && k < MAX_EXP {
                    f *= RADIX;
                    c *= sqrdx;
                    k += 1;
                }
                g = r * RADIX;
                while c > g && k > -MAX_EXP {
                    f /= RADIX;
                    c /= sqrdx;
                    k -= 1;
                }
                if (c + r) / f < 0.95 * s {
                    done = false;
                    let g = 1.0 / f;
                    for j in 0..n {
                        a[i][j] *= g;
                    }
                    for j in 0..n {
                        a[j][i] *= f;
                    }
                }
            }
        }
    }
}

/// `Σ x[i] y[i]` with four partial sums (vectorises, unlike one running sum).
#[inline]
fn dot4(x: &[f64], y: &[f64]) -> f64 {
    let (xc, yc) = (x.chunks_exact(4), y.chunks_exact(4));
    let mut s: f64 = xc
        .remainder()
        .iter()
        .zip(yc.remainder())
        .map(|(p, q)| p * q)
        .sum();
    let mut acc = [0.0; 4];
    for (p, q) in xc.zip(yc) {
        for t in 0..4 {
            acc[t] += p[t] * q[t];
        }
    }
    s += (acc[0] + acc[1]) + (acc[2] + acc[3]);
    s
}

/// One Householder similarity `A ← H A H` of [`hessenberg`] (`H = I − τ v vᵀ`, v zero
/// in 0..=k) on whole rows from column `c ≤ k + 1`: in `A ← H A` columns 0..k of rows
/// k+1..N are zero (w vanishes there and they stay zero; column k is overwritten by
/// the caller), in `A ← A H` columns 0..=k are left as they are.
#[inline(always)]
fn reflect_whole<const N: usize>(a: &mut Square<N>, v: &[f64; N], tau: f64, k: usize, c: usize) {
    let mut w = [0.0; N];
    for i in k + 1..N {
        let vi = v[i];
        for (wj, aij) in w[c..].iter_mut().zip(&a[i][c..]) {
            *wj += vi * aij;
        }
    }
    for wj in w[c..].iter_mut() {
        *wj *= tau;
    }
    for i in k + 1..N {
        let vi = v[i];
        for (aij, wj) in a[i][c..].iter_mut().zip(&w[c..]) {
            *aij -= vi * wj;
        }
    }
    for row in a.iter_mut() {
        let s = tau * dot4(&row[c..], &v[c..]);
        for (x, y) in row[c..].iter_mut().zip(&v[c..]) {
            *x -= s * y;
        }
    }
}

/// Reduces the leading `n×n` block of `a` to upper Hessenberg form by Householder
/// similarity transforms (entries below the subdiagonal are set to zero).
#[inline(always)]
pub(crate) fn hessenberg<const N: usize>(a: &mut Square<N>, n: usize) {
    let mut v = [0.0; N];
    for k in 0..n.saturating_sub(2) {
        // v is zero in 0..=k (the whole-row path relies on it): v[k] is left over
        // from the previous step, v[..k] were cleared in earlier steps.
        v[k] = 0.0;
        // Householder vector for a[k+1..n][k].
        let mut alpha = 0.0;
        for i in k + 1..n {
            alpha += a[i][k] * a[i][k];
        }
        let norm = alpha.sqrt();
        if norm == 0.0 {
            continue;
        }
        let x0 = a[k + 1][k];
        let beta = if x0 >= 0.0 { -norm } else { norm };
        // v = x − beta e1, H = I − 2 v vᵀ / (vᵀ v)
        for i in k + 1..n {
            v[i] = a[i][k];
        }
        v[k + 1] -= beta;
        let vtv = alpha - x0 * x0 + v[k + 1] * v[k + 1];
        if vtv == 0.0 {
            continue;
        }
        let tau = 2.0 / vtv;
        if n == N {
            // Rows of fixed length from column c, a compile-time constant in each
            // branch (the largest quarter boundary ≤ k + 1), so every loop has a
            // fixed trip count and is unrolled and vectorised.
            let q = N / 4;
            if k < q {
                reflect_whole::<N>(a, &v, tau, k, 0);
            } else if k < 2 * q {
                reflect_whole::<N>(a, &v, tau, k, q);
            } else if k < 3 * q {
                reflect_whole::<N>(a, &v, tau, k, 2 * q);
            } else {
                reflect_whole::<N>(a, &v, tau, k, 3 * q);
            }
            a[k + 1][k] = beta;
            for i in k + 2..n {
                a[i][k] = 0.0;
            }
            continue;
        }
        // A ← H A (rows k+1..n), columns k..n: w = τ vᵀ A, then A −= v w (row by
        // row, so both passes run along contiguous rows).
        let mut w = [0.0; N];
        for i in k + 1..n {
            let vi = v[i];
            for (wj, aij) in w[k..n].iter_mut().zip(&a[i][k..n]) {
                *wj += vi * aij;
            }
        }
        for wj in w[k..n].iter_mut() {
            *wj *= tau;
        }
        for i in k + 1..n {
            let vi = v[i];
            for (aij, wj) in a[i][k..n].iter_mut().zip(&w[k..n]) {
                *aij -= vi * wj;
            }
        }
        // A ← A H (columns k+1..n), all rows.
        let vk = &v[k + 1..n];
        for row in a[..n].iter_mut() {
            let r = &mut row[k + 1..n];
            let s = tau * r.iter().zip(vk).map(|(x, y)| x * y).sum::<f64>();
            for (x, y) in r.iter_mut().zip(vk) {
                *x -= s * y;
            }
        }
        a[k + 1][k] = beta;
        for i in k + 2..n {
            a[i][k] = 0.0;
        }
    }
}

avx2_dispatch!(
    /// Eigenvalues `(re, im)` of the upper Hessenberg leading `n×n` block of `a` by the
    /// Francis double-shift QR iteration with exceptional shifts (the EISPACK `hqr`
    /// scheme). Complex pairs come out as consecutive conjugates.
    /// Returns `false` if some eigenvalue did not converge within `30·n` sweeps in total,
    /// and for `n > 32`.
    ///
    /// The iteration runs on a padded copy (`hqr_padded`), so that its row and column
    /// updates work in whole chunks of four; on x86-64 CPUs with AVX2 they run as AVX2
    /// kernels (`simd::reflect3`) with the portable code's operations in its order, so
    /// the results are bit-identical on every CPU.
    // Tests call it; the solver calls the stages through `eigenvalues`.
    #[cfg(test)]
    pub(crate) fn hqr[const N: usize](
        a: &Square<N>,
        n: usize,
        wr: &mut [f64; N],
        wi: &mut [f64; N],
    ) -> bool = hqr_with::<N, true>, else hqr_with::<N, false>
);

/// The body of `hqr` (a test-only entry point); `AVX` selects the AVX2 kernels
/// ([`simd`]) and may be true only in code that runs after a check that the CPU has
/// AVX2 (the AVX2 builds of `hqr` and [`eigenvalues`]).
#[inline(always)]
fn hqr_with<const N: usize, const AVX: bool>(
    a: &Square<N>,
    n: usize,
    wr: &mut [f64; N],
    wi: &mut [f64; N],
) -> bool {
    let n = n.min(N);
    if n <= 16 {
        let mut w = padded::<N, 20, 20>(a, n);
        hqr::hqr_padded::<_, _, AVX>(&mut w, n, &mut wr[..n], &mut wi[..n])
    } else if n <= 32 {
        let mut w = padded::<N, 36, 36>(a, n);
        hqr::hqr_padded::<_, _, AVX>(&mut w, n, &mut wr[..n], &mut wi[..n])
    } else {
        false
    }
}

/// Rows 0..n of `a` (their first min(N, P) entries: the block and, right of it,
/// entries [`hqr::hqr_padded`] may update but never reads), zero rows from n. Fixed-length
/// row copies instead of a memset of the whole array.
#[inline(always)]
fn padded<const N: usize, const R: usize, const P: usize>(
    a: &Square<N>,
    n: usize,
) -> [[f64; P]; R] {
    let m = N.min(P);
    std::array::from_fn(|i| {
        let mut row = [0.0; P];
        if i < n {
            row[..m].copy_from_slice(&a[i][..m]);
        }
        row
    })
}

avx2_dispatch!(
    /// Eigenvalues of the leading `n×n` block of `a` (destroyed): balance, reduce, iterate.
    ///
    /// On x86-64 CPUs with AVX2 the same code runs compiled for AVX2 (4-wide vectors, no
    /// FMA contraction), so the results are bit-identical on every CPU.
    pub(crate) fn eigenvalues[const N: usize](
        a: &mut Square<N>,
        n: usize,
        wr: &mut [f64; N],
        wi: &mut [f64; N],
    ) -> bool = eigenvalues_avx2, else eigenvalues_portable
);

#[inline(never)]
fn eigenvalues_portable<const N: usize>(
    a: &mut Square<N>,
    n: usize,
    wr: &mut [f64; N],
    wi: &mut [f64; N],
) -> bool {
    balance(a, n);
    hessenberg(a, n);
    hqr_with::<N, false>(a, n, wr, wi)
}

/// The AVX2 build of [`eigenvalues`]: each stage its own AVX2 function, never
/// inlined (so each compiles and profiles on its own, as measured).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn eigenvalues_avx2<const N: usize>(
    a: &mut Square<N>,
    n: usize,
    wr: &mut [f64; N],
    wi: &mut [f64; N],
) -> bool {
    balance_avx2(a, n);
    hessenberg_avx2(a, n);
    hqr_avx2(a, n, wr, wi)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline(never)]
fn balance_avx2<const N: usize>(a: &mut Square<N>, n: usize) {
    balance(a, n)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline(never)]
fn hessenberg_avx2<const N: usize>(a: &mut Square<N>, n: usize) {
    hessenberg(a, n)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline(never)]
fn hqr_avx2<const N: usize>(a: &Square<N>, n: usize, wr: &mut [f64; N], wi: &mut [f64; N]) -> bool {
    hqr_with::<N, true>(a, n, wr, wi)
}

avx2_dispatch!(
    /// [`eigenvalues`] of `M` independent matrices of the same size `n` at once: each
    /// balanced and reduced as there, then their QR iterations interleaved sweep
    /// position by sweep position (`hqr::hqr_interleaved`), so that the out-of-order
    /// core overlaps the latency-bound chains. Each matrix's results (eigenvalues and
    /// success) are bit-identical to [`eigenvalues`] on it.
    pub(crate) fn eigenvalues_many[const N: usize, const M: usize](
        a: &mut [Square<N>; M],
        n: usize,
        wr: &mut [[f64; N]; M],
        wi: &mut [[f64; N]; M],
    ) -> [bool; M] = eigenvalues_many_avx2, else eigenvalues_many_portable
);

#[inline(never)]
fn eigenvalues_many_portable<const N: usize, const M: usize>(
    a: &mut [Square<N>; M],
    n: usize,
    wr: &mut [[f64; N]; M],
    wi: &mut [[f64; N]; M],
) -> [bool; M] {
    for x in a.iter_mut() {
        balance(x, n);
    }
    for x in a.iter_mut() {
        hessenberg(x, n);
    }
    hqr_many_with::<N, M, false>(a, n, wr, wi)
}

/// The AVX2 build of [`eigenvalues_many`] (the stages of [`eigenvalues_avx2`]).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn eigenvalues_many_avx2<const N: usize, const M: usize>(
    a: &mut [Square<N>; M],
    n: usize,
    wr: &mut [[f64; N]; M],
    wi: &mut [[f64; N]; M],
) -> [bool; M] {
    for x in a.iter_mut() {
        balance_avx2(x, n);
    }
    for x in a.iter_mut() {
        hessenberg_avx2(x, n);
    }
    hqr_many_avx2(a, n, wr, wi)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline(never)]
fn hqr_many_avx2<const N: usize, const M: usize>(
    a: &[Square<N>; M],
    n: usize,
    wr: &mut [[f64; N]; M],
    wi: &mut [[f64; N]; M],
) -> [bool; M] {
    hqr_many_with::<N, M, true>(a, n, wr, wi)
}

/// [`hqr_with`] on `M` matrices of the same size, interleaved
/// (`hqr::hqr_interleaved`).
#[inline(always)]
fn hqr_many_with<const N: usize, const M: usize, const AVX: bool>(
    a: &[Square<N>; M],
    n: usize,
    wr: &mut [[f64; N]; M],
    wi: &mut [[f64; N]; M],
) -> [bool; M] {
    let n = n.min(N);
    let (wr, wi) = (
        wr.each_mut().map(|w| &mut w[..n]),
        wi.each_mut().map(|w| &mut w[..n]),
    );
    if n <= 16 {
        let mut w: [[[f64; 20]; 20]; M] = std::array::from_fn(|i| padded::<N, 20, 20>(&a[i], n));
        hqr::hqr_interleaved::<_, _, AVX, M>(w.each_mut(), n, wr, wi)
    } else if n <= 32 {
        let mut w: [[[f64; 36]; 36]; M] = std::array::from_fn(|i| padded::<N, 36, 36>(&a[i], n));
        hqr::hqr_interleaved::<_, _, AVX, M>(w.each_mut(), n, wr, wi)
    } else {
        [false; M]
    }
}

// The QR iteration, for one problem or several interleaved.
mod hqr;

/// AVX2 kernels of the Hessenberg QR iteration (`hqr::hqr_padded`).
#[cfg(target_arch = "x86_64")]
mod simd;

#[cfg(test)]
mod tests;
