//! The lane vocabulary of the explicit-SIMD kernels, their one AVX2 dispatch, and
//! the AVX2 register helpers they share.
//!
//! # Lanes
//! A kernel that works on N items at once keeps each quantity as an array over the
//! items, lane `l` holding item `l` (structure of arrays), so that every loop over
//! lanes vectorises: [`Lanes<N>`] (one number per lane), [`Vec3Lanes<N>`] (a
//! 3-vector, `v[component][lane]`), [`Mat3Lanes<N>`] (a 3×3 matrix,
//! `m[row][col][lane]`) and [`Mask<N>`] (one flag per lane). The FK batch runs
//! 8 poses in lanes, the closed forms 8 slots of one pose or 4 poses of a group, the
//! general solver 4 roots or candidates.
//!
//! # Dispatch
//! [`avx2_dispatch!`] writes a function that runs its kernel compiled for AVX2 on
//! x86-64 CPUs that have it, else the portable build. Wider vectors only: no FMA
//! contraction and no reordering, so the results are bit-identical on every CPU.

/// One number per lane.
pub(crate) type Lanes<const N: usize> = [f64; N];
/// Four lanes.
pub(crate) type L4 = Lanes<4>;
/// Eight lanes.
pub(crate) type L8 = Lanes<8>;
/// A 3-vector per lane: `v[component][lane]`.
pub(crate) type Vec3Lanes<const N: usize> = [Lanes<N>; 3];
/// A 3×3 matrix per lane: `m[row][col][lane]`.
pub(crate) type Mat3Lanes<const N: usize> = [[Lanes<N>; 3]; 3];
/// One flag per lane.
pub(crate) type Mask<const N: usize> = [bool; N];

/// `$vis fn $name[generics](args) -> R = $avx2_body[, else $portable_body]`: a
/// function that calls `$avx2_body(args)` compiled for AVX2 on x86-64 CPUs that have
/// it (inside a nested `#[target_feature(enable = "avx2")]` function, so an
/// `#[inline(always)]` kernel is compiled there with AVX2), else
/// `$portable_body(args)` (by default the same kernel). The generics go in square
/// brackets (`[const N: usize]`, `[S: Trait]`, or `[]`); both bodies are paths, and
/// may name the generics (`kernel::<N, true>`).
macro_rules! avx2_dispatch {
    (
        $(#[$m:meta])*
        $vis:vis fn $name:ident [$($gen:tt)*] ($($arg:ident: $ty:ty),* $(,)?) $(-> $ret:ty)?
            = $avx:path, else $portable:path
    ) => {
        $(#[$m])*
        $vis fn $name<$($gen)*>($($arg: $ty),*) $(-> $ret)? {
            #[cfg(target_arch = "x86_64")]
            if std::arch::is_x86_feature_detected!("avx2") {
                #[target_feature(enable = "avx2")]
                fn with_avx2<$($gen)*>($($arg: $ty),*) $(-> $ret)? {
                    $avx($($arg),*)
                }
                #[allow(unsafe_code)]
                // SAFETY: calling a `#[target_feature(enable = "avx2")]` function is
                // sound exactly when the CPU supports AVX2, which was just checked.
                return unsafe { with_avx2($($arg),*) };
            }
            $portable($($arg),*)
        }
    };
    (
        $(#[$m:meta])*
        $vis:vis fn $name:ident [$($gen:tt)*] ($($arg:ident: $ty:ty),* $(,)?) $(-> $ret:ty)?
            = $body:path
    ) => {
        $crate::simd::avx2_dispatch!(
            $(#[$m])*
            $vis fn $name [$($gen)*] ($($arg: $ty),*) $(-> $ret)? = $body, else $body
        );
    };
}
pub(crate) use avx2_dispatch;

/// 4×4 transpose of four registers: `out[j][i] = rows[i][j]`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
pub(crate) fn transpose4(
    [a, b, c, d]: [std::arch::x86_64::__m256d; 4],
) -> [std::arch::x86_64::__m256d; 4] {
    use std::arch::x86_64::{_mm256_permute2f128_pd, _mm256_unpackhi_pd, _mm256_unpacklo_pd};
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
