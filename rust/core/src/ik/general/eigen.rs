//! Eigenvalues of a real square matrix: balancing, Householder reduction to upper
//! Hessenberg form, and the Francis double-shift QR iteration (eigenvalues only, no
//! Schur vectors). Fixed-size, stack-only, with an iteration cap: a matrix that does
//! not converge (or contains NaN) is reported, never looped on.
//!
//! This is the "shifted standard eigenvalue" route of the general solver: nalgebra
//! has no QZ and its Schur decomposition always forms the orthogonal factor and
//! unwraps on non-convergence.

/// Square matrix stored row-major as an array of rows.
pub type Square<const N: usize> = [[f64; N]; N];

/// Balances `a` in place (Parlett–Reinsch, radix 2, so exact): row and column norms
/// become comparable, which improves the accuracy of the computed eigenvalues of
/// badly scaled matrices such as companion matrices.
#[inline(always)]
pub fn balance<const N: usize>(a: &mut Square<N>, n: usize) {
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
            if c != 0.0 && r != 0.0 {
                let mut g = r / RADIX;
                let mut f = 1.0;
                let s = c + r;
                while c < g {
                    f *= RADIX;
                    c *= sqrdx;
                }
                g = r * RADIX;
                while c > g {
                    f /= RADIX;
                    c /= sqrdx;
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
pub fn hessenberg<const N: usize>(a: &mut Square<N>, n: usize) {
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

fn sign(a: f64, b: f64) -> f64 {
    if b >= 0.0 {
        a.abs()
    } else {
        -a.abs()
    }
}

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
pub fn hqr<const N: usize>(a: &Square<N>, n: usize, wr: &mut [f64; N], wi: &mut [f64; N]) -> bool {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        #[allow(unsafe_code)]
        // SAFETY: calling a `#[target_feature(enable = "avx2")]` function is sound
        // exactly when the CPU supports AVX2, which the line above just checked.
        return unsafe { hqr_avx2(a, n, wr, wi) };
    }
    hqr_with::<N, false>(a, n, wr, wi)
}

/// [`hqr`]; `AVX` selects the AVX2 kernels ([`simd`]) and may be true only in code
/// that runs after a check that the CPU has AVX2 ([`hqr_avx2`]).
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
        hqr_padded::<_, _, AVX>(&mut w, n, &mut wr[..n], &mut wi[..n])
    } else if n <= 32 {
        let mut w = padded::<N, 36, 36>(a, n);
        hqr_padded::<_, _, AVX>(&mut w, n, &mut wr[..n], &mut wi[..n])
    } else {
        false
    }
}

/// Rows 0..n of `a` (their first min(N, P) entries: the block and, right of it,
/// entries [`hqr_padded`] may update but never reads), zero rows from n. Fixed-length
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

/// [`hqr`] on the leading `n×n` block of `a` (destroyed): `n + 3 ≤ R` rows and
/// `n + 3 ≤ P` columns (else `false`), rows n..R zero; entries right of the block are
/// updated but never read. As in EISPACK the sweeps update rows and columns `l..=nn`
/// of the active block only; the AVX2 kernels' chunks of four also update entries
/// right of it (columns past `nn`, never read again) and apply the column reflector
/// to rows below the bulge, whose entries in the three columns are exact zeros (a
/// no-op: `x − 0 = x`).
#[inline(always)]
fn hqr_padded<const R: usize, const P: usize, const AVX: bool>(
    a: &mut [[f64; P]; R],
    n: usize,
    wr: &mut [f64],
    wi: &mut [f64],
) -> bool {
    if n + 3 > R || n + 3 > P || wr.len() < n || wi.len() < n {
        return false;
    }
    let mut anorm = 0.0;
    for i in 0..n {
        for j in i.saturating_sub(1)..n {
            anorm += a[i][j].abs();
        }
    }
    if !anorm.is_finite() {
        return false;
    }
    // The sweeps read a[i][i − 2] and a[i][i − 3] (the bulge) and leave them zero.
    for i in 2..n {
        a[i][i - 2] = 0.0;
        if i >= 3 {
            a[i][i - 3] = 0.0;
        }
    }
    let mut nn = n as isize - 1;
    let mut t = 0.0;
    let mut total = 0usize;
    let cap = 30 * n.max(1);
    while nn >= 0 {
        let mut its = 0;
        loop {
            // nn < n ≤ min(R, P) − 3; the bound (a no-op) lets the compiler drop the
            // index checks of the sweep.
            let nu = (nn as usize)
                .min(R.saturating_sub(4))
                .min(P.saturating_sub(4));
            // Look for a single small subdiagonal element.
            let mut l = nu;
            while l >= 1 {
                let mut s = a[l - 1][l - 1].abs() + a[l][l].abs();
                if s == 0.0 {
                    s = anorm;
                }
                if a[l][l - 1].abs() + s == s {
                    a[l][l - 1] = 0.0;
                    break;
                }
                l -= 1;
            }
            let mut x = a[nu][nu];
            if l == nu {
                wr[nu] = x + t;
                wi[nu] = 0.0;
                nn -= 1;
                break;
            }
            let mut y = a[nu - 1][nu - 1];
            let mut w = a[nu][nu - 1] * a[nu - 1][nu];
            if l == nu - 1 {
                let p = 0.5 * (y - x);
                let q = p * p + w;
                let mut z = q.abs().sqrt();
                x += t;
                if q >= 0.0 {
                    z = p + sign(z, p);
                    wr[nu - 1] = x + z;
                    wr[nu] = if z != 0.0 { x - w / z } else { x + z };
                    wi[nu - 1] = 0.0;
                    wi[nu] = 0.0;
                } else {
                    wr[nu - 1] = x + p;
                    wr[nu] = x + p;
                    wi[nu - 1] = -z;
                    wi[nu] = z;
                }
                nn -= 2;
                break;
            }
            if total >= cap {
                return false;
            }
            if its == 10 || its == 20 {
                // Exceptional shift.
                t += x;
                for i in 0..=nu {
                    a[i][i] -= x;
                }
                let s = a[nu][nu - 1].abs() + a[nu - 1][nu - 2].abs();
                x = 0.75 * s;
                y = x;
                w = -0.4375 * s * s;
            }
            its += 1;
            total += 1;
            // First column of (H − σ1)(H − σ2) at the top of the active block (÷ a[l+1][l]).
            // The sweep starts at l: EISPACK's search for two consecutive small
            // subdiagonal elements (to start lower) found one in 8% of the sweeps
            // here and cost more than it saved.
            let (mut p, mut q, mut r);
            {
                let z = a[l][l];
                let rr = x - z;
                let ss = y - z;
                p = (rr * ss - w) / a[l + 1][l] + a[l][l + 1];
                q = a[l + 1][l + 1] - z - rr - ss;
                r = a[l + 2][l + 1];
            }
            // Double QR step on rows l..=nu and columns l..=nu.
            for k in l..nu {
                let last = k + 1 == nu;
                if k != l {
                    // The bulge column below the subdiagonal; it is annihilated here, so
                    // the matrix stays exactly Hessenberg between sweeps.
                    p = a[k][k - 1];
                    q = a[k + 1][k - 1];
                    a[k + 1][k - 1] = 0.0;
                    r = 0.0;
                    if !last {
                        r = a[k + 2][k - 1];
                        a[k + 2][k - 1] = 0.0;
                    }
                }
                // Only the direction of (p, q, r) matters; it is rescaled only where
                // the squares could under- or overflow.
                let xk = p.abs() + q.abs() + r.abs();
                let plain = (1e-140..=1e140).contains(&xk);
                if !plain {
                    if xk == 0.0 || !xk.is_finite() {
                        continue;
                    }
                    let inv = 1.0 / xk;
                    p *= inv;
                    q *= inv;
                    r *= inv;
                }
                let s = sign((p * p + q * q + r * r).sqrt(), p);
                if k != l {
                    a[k][k - 1] = if plain { -s } else { -s * xk };
                }
                p += s;
                let (inv_s, inv_p) = (1.0 / s, 1.0 / p);
                let xx = p * inv_s;
                let yy = q * inv_s;
                let zz = r * inv_s;
                q *= inv_p;
                r *= inv_p;
                if last {
                    reflect2(a, l, k, nu, [xx, yy], q);
                } else {
                    reflect3::<R, P, AVX>(a, l, k, nu, [xx, yy, zz], [q, r]);
                }
            }
        }
    }
    true
}

/// The 3×3 reflector `I − u vᵀ` (`u = (x, y, z)`, `v = (1, q, r)`) of sweep position
/// `k` from the left on rows k..=k+2 (columns k..=nu) and from the right on columns
/// k..=k+2 (rows l..=min(k+3, nu)); with `AVX` by [`simd::reflect3`].
#[inline(always)]
fn reflect3<const R: usize, const P: usize, const AVX: bool>(
    a: &mut [[f64; P]; R],
    l: usize,
    k: usize,
    nu: usize,
    u: [f64; 3],
    v: [f64; 2],
) {
    #[cfg(target_arch = "x86_64")]
    if AVX {
        #[allow(unsafe_code)]
        // SAFETY: `AVX` is true only in the instantiation called by `hqr_avx2`
        // (see `hqr_with`), which runs only after the CPU was found to have AVX2.
        unsafe {
            simd::reflect3(a, l, k, nu, u, v)
        };
        return;
    }
    let ([x, y, z], [q, r]) = (u, v);
    if let [r0, r1, r2, ..] = &mut a[k..] {
        for ((x0, x1), x2) in r0[k..=nu]
            .iter_mut()
            .zip(&mut r1[k..=nu])
            .zip(&mut r2[k..=nu])
        {
            let pp = *x0 + q * *x1 + r * *x2;
            *x2 -= pp * z;
            *x1 -= pp * y;
            *x0 -= pp * x;
        }
    }
    for row in a[l..=nu.min(k + 3)].iter_mut() {
        if let [x0, x1, x2] = &mut row[k..k + 3] {
            let pp = x * *x0 + y * *x1 + z * *x2;
            *x2 -= pp * r;
            *x1 -= pp * q;
            *x0 -= pp;
        }
    }
}

/// The 2×2 reflector of the last sweep position `k = nu − 1` (`u = (x, y)`,
/// `v = (1, q)`): rows k, k+1 (columns k..=nu) and columns k, k+1 (rows l..=nu).
#[inline(always)]
fn reflect2<const R: usize, const P: usize>(
    a: &mut [[f64; P]; R],
    l: usize,
    k: usize,
    nu: usize,
    [x, y]: [f64; 2],
    q: f64,
) {
    if let [r0, r1, ..] = &mut a[k..] {
        for (x0, x1) in r0[k..=nu].iter_mut().zip(&mut r1[k..=nu]) {
            let pp = *x0 + q * *x1;
            *x1 -= pp * y;
            *x0 -= pp * x;
        }
    }
    for row in a[l..=nu].iter_mut() {
        if let [x0, x1] = &mut row[k..k + 2] {
            let pp = x * *x0 + y * *x1;
            *x1 -= pp * q;
            *x0 -= pp;
        }
    }
}
/// Eigenvalues of the leading `n×n` block of `a` (destroyed): balance, reduce, iterate.
///
/// On x86-64 CPUs with AVX2 the same code runs compiled for AVX2 (4-wide vectors, no
/// FMA contraction), so the results are bit-identical on every CPU.
pub fn eigenvalues<const N: usize>(
    a: &mut Square<N>,
    n: usize,
    wr: &mut [f64; N],
    wi: &mut [f64; N],
) -> bool {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        #[allow(unsafe_code)]
        // SAFETY: calling a `#[target_feature(enable = "avx2")]` function is sound
        // exactly when the CPU supports AVX2, which the line above just checked.
        return unsafe { eigenvalues_avx2(a, n, wr, wi) };
    }
    eigenvalues_portable(a, n, wr, wi)
}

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

/// AVX2 kernels of [`hqr`].
#[cfg(target_arch = "x86_64")]
mod simd {
    use crate::simd::transpose4;
    use std::arch::x86_64::{
        _mm256_add_pd, _mm256_loadu_pd, _mm256_mul_pd, _mm256_set1_pd, _mm256_storeu_pd,
        _mm256_sub_pd,
    };

    /// The 3×3 reflector of [`super::reflect3`], with the scalar loops' operations in
    /// their order (so bit-identical), four lanes at a time:
    ///
    /// * rows k..=k+2 in chunks of four columns from k: `pp = x0 + q x1 + r x2`,
    ///   `x2 −= pp z`, `x1 −= pp y`, `x0 −= pp x`. Chunks run up to three columns past
    ///   nu: entries right of the active block, which the eigenvalue iteration never
    ///   reads again (or zero padding, which stays zero);
    /// * columns k..=k+2 in blocks of four rows from l: each row's entries k..k+4
    ///   are loaded, transposed into columns `c0..c3`, updated (`pp = (x c0 + y c1)
    ///   + z c2`, `c2 −= pp r`, `c1 −= pp q`, `c0 −= pp`), transposed back (column
    ///   k + 3 unchanged) and stored. Blocks run up to three rows past
    ///   min(k + 3, nu): rows whose entries in columns k..=k+2 are exact zeros
    ///   (Hessenberg, below the bulge; the subdiagonal entry below a deflated block
    ///   is set to zero; zero padding), for which the update is `x − 0 = x`.
    ///
    /// Requires `k + 2 ≤ nu`, `nu + 3 < R` and `nu + 3 < P` (else it does nothing).
    #[target_feature(enable = "avx2")]
    #[inline]
    pub(super) fn reflect3<const R: usize, const P: usize>(
        a: &mut [[f64; P]; R],
        l: usize,
        k: usize,
        nu: usize,
        [x, y, z]: [f64; 3],
        [q, r]: [f64; 2],
    ) {
        if !(l <= k && k + 2 <= nu && nu + 3 < R && nu + 3 < P) {
            return;
        }
        // Columns k..k + 4 nc ⊆ k..=nu + 3; rows l..l + 4 nb ⊆ l..=nu + 3.
        let nc = (nu - k) / 4 + 1;
        let nb = (nu.min(k + 3) - l) / 4 + 1;
        let base = a.as_mut_ptr().cast::<f64>();
        let (vq, vr, vx, vy, vz) = (
            _mm256_set1_pd(q),
            _mm256_set1_pd(r),
            _mm256_set1_pd(x),
            _mm256_set1_pd(y),
            _mm256_set1_pd(z),
        );
        #[allow(unsafe_code)]
        // SAFETY: `a` is `R` rows of `P` f64 stored contiguously (arrays have no
        // padding), so `base.add(i * P + j)` for `i < R`, `j < P` points into it, and
        // a 4-lane unaligned load or store at (i, j) with `j + 4 ≤ P` stays inside
        // row i. Row chunks: rows k..=k+2 ≤ nu < R, columns from k + 4c with
        // `c < nc`, the last ending at `k + 4 nc ≤ nu + 4 ≤ P`. Column blocks: rows
        // `l + 4b + t ≤ l + 4 nb − 1 ≤ min(k + 3, nu) + 3 ≤ nu + 3 < R`, columns
        // k..k + 4 with `k + 4 ≤ nu + 2 < P`. The pointer comes from the `&mut` to
        // the whole array, so no other reference aliases it.
        unsafe {
            let r0 = base.add(k * P + k);
            let (r1, r2) = (r0.add(P), r0.add(2 * P));
            for c in 0..nc {
                let o = 4 * c;
                let x0 = _mm256_loadu_pd(r0.add(o));
                let x1 = _mm256_loadu_pd(r1.add(o));
                let x2 = _mm256_loadu_pd(r2.add(o));
                let pp = _mm256_add_pd(
                    _mm256_add_pd(x0, _mm256_mul_pd(vq, x1)),
                    _mm256_mul_pd(vr, x2),
                );
                _mm256_storeu_pd(r2.add(o), _mm256_sub_pd(x2, _mm256_mul_pd(pp, vz)));
                _mm256_storeu_pd(r1.add(o), _mm256_sub_pd(x1, _mm256_mul_pd(pp, vy)));
                _mm256_storeu_pd(r0.add(o), _mm256_sub_pd(x0, _mm256_mul_pd(pp, vx)));
            }
            for b in 0..nb {
                let pa = base.add((l + 4 * b) * P + k);
                let (pb, pc, pd) = (pa.add(P), pa.add(2 * P), pa.add(3 * P));
                let [c0, c1, c2, c3] = transpose4([
                    _mm256_loadu_pd(pa),
                    _mm256_loadu_pd(pb),
                    _mm256_loadu_pd(pc),
                    _mm256_loadu_pd(pd),
                ]);
                let pp = _mm256_add_pd(
                    _mm256_add_pd(_mm256_mul_pd(vx, c0), _mm256_mul_pd(vy, c1)),
                    _mm256_mul_pd(vz, c2),
                );
                let c2 = _mm256_sub_pd(c2, _mm256_mul_pd(pp, vr));
                let c1 = _mm256_sub_pd(c1, _mm256_mul_pd(pp, vq));
                let c0 = _mm256_sub_pd(c0, pp);
                let [ra, rb, rc, rd] = transpose4([c0, c1, c2, c3]);
                _mm256_storeu_pd(pa, ra);
                _mm256_storeu_pd(pb, rb);
                _mm256_storeu_pd(pc, rc);
                _mm256_storeu_pd(pd, rd);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Matches computed eigenvalues to the expected ones (greedy nearest).
    fn max_mismatch(wr: &[f64], wi: &[f64], want: &[(f64, f64)]) -> f64 {
        let mut used = vec![false; want.len()];
        let mut worst: f64 = 0.0;
        for k in 0..want.len() {
            let mut best = (f64::INFINITY, 0);
            for (j, w) in want.iter().enumerate() {
                if !used[j] {
                    let d = (wr[k] - w.0).hypot(wi[k] - w.1);
                    if d < best.0 {
                        best = (d, j);
                    }
                }
            }
            used[best.1] = true;
            worst = worst.max(best.0);
        }
        worst
    }

    /// `S D S⁻¹` with `D` block diagonal (real eigenvalues and 2×2 rotation-scaling
    /// blocks for complex pairs): a matrix with a known spectrum.
    #[test]
    fn recovers_known_spectra_of_similar_matrices() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        const N: usize = 24;
        for trial in 0..50 {
            let mut want = Vec::new();
            let mut d = nalgebra::SMatrix::<f64, N, N>::zeros();
            let mut k = 0;
            while k < N {
                if k + 1 < N && rng.random_bool(0.5) {
                    let (re, im) = (rng.random_range(-3.0..3.0), rng.random_range(0.01..2.0));
                    d[(k, k)] = re;
                    d[(k + 1, k + 1)] = re;
                    d[(k, k + 1)] = im;
                    d[(k + 1, k)] = -im;
                    want.push((re, im));
                    want.push((re, -im));
                    k += 2;
                } else {
                    let re = rng.random_range(-5.0..5.0);
                    d[(k, k)] = re;
                    want.push((re, 0.0));
                    k += 1;
                }
            }
            let s = nalgebra::SMatrix::<f64, N, N>::from_fn(|_, _| rng.random_range(-1.0..1.0))
                + nalgebra::SMatrix::<f64, N, N>::identity() * 3.0;
            let m = s * d * s.try_inverse().unwrap();
            let mut a: Square<N> = [[0.0; N]; N];
            for i in 0..N {
                for j in 0..N {
                    a[i][j] = m[(i, j)];
                }
            }
            let (mut wr, mut wi) = ([0.0; N], [0.0; N]);
            assert!(eigenvalues(&mut a, N, &mut wr, &mut wi), "trial {trial}");
            let err = max_mismatch(&wr, &wi, &want);
            assert!(err < 1e-8, "trial {trial}: eigenvalue error {err}");
        }
    }

    /// Companion matrix of a polynomial with known roots spanning eight decades.
    #[test]
    fn companion_matrix_roots_over_many_scales() {
        const N: usize = 8;
        let roots = [1e-3, -2e-2, 0.5, -1.0, 7.0, -40.0, 300.0, 3741.0];
        // Coefficients of Π (x − r), monic, low to high.
        let mut c = vec![1.0];
        for r in roots {
            let mut n = vec![0.0; c.len() + 1];
            for (i, ci) in c.iter().enumerate() {
                n[i + 1] += ci;
                n[i] -= r * ci;
            }
            c = n;
        }
        let mut a: Square<N> = [[0.0; N]; N];
        for i in 0..N - 1 {
            a[i][i + 1] = 1.0;
        }
        for j in 0..N {
            a[N - 1][j] = -c[j];
        }
        let (mut wr, mut wi) = ([0.0; N], [0.0; N]);
        assert!(eigenvalues(&mut a, N, &mut wr, &mut wi));
        for r in roots {
            let rel = wr
                .iter()
                .zip(&wi)
                .map(|(x, y)| (x - r).hypot(*y) / r.abs())
                .fold(f64::INFINITY, f64::min);
            assert!(rel < 1e-9, "root {r}: relative error {rel}");
        }
    }

    /// The leading-block path (`n < N`, variable-length loops) against the
    /// fixed-size path (`n = N`) on the same matrix; entries outside the block are
    /// junk that must not leak in.
    #[test]
    fn leading_block_matches_whole_matrix() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        const N: usize = 9;
        let mut full: Square<N> = [[0.0; N]; N];
        for row in full.iter_mut() {
            for x in row.iter_mut() {
                *x = rng.random_range(-1.0..1.0);
            }
        }
        let mut big: Square<12> = [[7.0; 12]; 12];
        for i in 0..N {
            big[i][..N].copy_from_slice(&full[i]);
        }
        let (mut wr, mut wi) = ([0.0; N], [0.0; N]);
        assert!(eigenvalues(&mut full, N, &mut wr, &mut wi));
        let (mut br, mut bi) = ([0.0; 12], [0.0; 12]);
        assert!(eigenvalues(&mut big, N, &mut br, &mut bi));
        let want: Vec<(f64, f64)> = wr.iter().zip(&wi).map(|(r, i)| (*r, *i)).collect();
        let err = max_mismatch(&br[..N], &bi[..N], &want);
        assert!(err < 1e-12, "eigenvalue mismatch {err}");
    }

    /// The AVX2 kernels (where the CPU has them) against the portable loops, bit for
    /// bit, on random Hessenberg matrices: whole (16, 24) and leading blocks (9 of 16).
    #[test]
    fn qr_kernels_match_portable_bit_for_bit() {
        fn check<const N: usize>(rng: &mut ChaCha8Rng, n: usize) {
            let mut a: Square<N> = [[0.0; N]; N];
            for (i, row) in a.iter_mut().enumerate() {
                for (j, x) in row.iter_mut().enumerate() {
                    // Hessenberg inside the block, junk outside it.
                    if j + 1 >= i || i >= n || j >= n {
                        *x = rng.random_range(-1.0..1.0);
                    }
                }
            }
            let (mut wr, mut wi) = ([0.0; N], [0.0; N]);
            let (mut pr, mut pi) = ([0.0; N], [0.0; N]);
            assert!(hqr(&a, n, &mut wr, &mut wi));
            assert!(hqr_with::<N, false>(&a, n, &mut pr, &mut pi));
            for k in 0..n {
                assert_eq!(wr[k].to_bits(), pr[k].to_bits(), "n = {n}, re {k}");
                assert_eq!(wi[k].to_bits(), pi[k].to_bits(), "n = {n}, im {k}");
            }
        }
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for _ in 0..50 {
            check::<16>(&mut rng, 16);
            check::<24>(&mut rng, 24);
            check::<16>(&mut rng, 9);
        }
    }

    #[test]
    fn nan_input_is_reported_not_looped_on() {
        let mut a: Square<4> = [
            [1.0, 2.0, 0.0, 0.0],
            [0.5, f64::NAN, 1.0, 0.0],
            [0.0, 1.0, 2.0, 3.0],
            [0.0, 0.0, 1.0, 1.0],
        ];
        let (mut wr, mut wi) = ([0.0; 4], [0.0; 4]);
        assert!(!eigenvalues(&mut a, 4, &mut wr, &mut wi));
    }
}
