//! Small AVX2 register helpers shared by the explicit-SIMD kernels (`hqr`'s reflector
//! updates, the four-pose batch writes).

use std::arch::x86_64::{__m256d, _mm256_permute2f128_pd, _mm256_unpackhi_pd, _mm256_unpacklo_pd};

/// 4×4 transpose of four registers: `out[j][i] = rows[i][j]`.
#[target_feature(enable = "avx2")]
#[inline]
pub(crate) fn transpose4([a, b, c, d]: [__m256d; 4]) -> [__m256d; 4] {
    // (a0 b0 a2 b2), (a1 b1 a3 b3), (c0 d0 c2 d2), (c1 d1 c3 d3)
    let t0 = _mm256_unpacklo_pd(a, b);
    let t1 = _mm256_unpackhi_pd(a, b);
    let t2 = _mm256_unpacklo_pd(c, d);
    let t3 = _mm256_unpackhi_pd(c, d);
    [
        _mm256_permute2f128_pd::<0x20>(t0, t2),
        _mm256_permute2f128_pd::<0x20>(t1, t3),
        _mm256_permute2f128_pd::<0x31>(t0, t2),
        _mm256_permute2f128_pd::<0x31>(t1, t3),
    ]
}
