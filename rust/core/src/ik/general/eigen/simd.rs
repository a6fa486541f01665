//! AVX2 kernels of the Hessenberg QR iteration (`super::hqr::hqr_padded`): the
//! double-shift reflector applied four columns at a time (the operations of the
//! portable loop, in its order).

use crate::simd::transpose4;
use std::arch::x86_64::{
    _mm256_add_pd, _mm256_loadu_pd, _mm256_mul_pd, _mm256_set1_pd, _mm256_storeu_pd, _mm256_sub_pd,
};

/// The 3×3 reflector of [`super::hqr`]'s `reflect3`, with the scalar loops' operations in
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
