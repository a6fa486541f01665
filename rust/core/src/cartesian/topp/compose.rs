//! The composed polynomials of the re-timed motion, their exact peaks and the
//! uniform slow-down: shared by [`super::retime`] and [`super::retime_grouped`].
//!
//! [`compose_all`] runs [`compose`] over every piece; for six joints it runs the
//! joints of a piece as lanes ([`compose_lanes`], compiled for AVX2 where the CPU
//! has it): each lane does [`compose`]'s operations in its order (no FMA), the
//! root cases of [`quadratic_roots`] become selects, and the peaks are the maxima
//! of the same candidates, so the polynomials and the peaks are the same bit for
//! bit.

use super::{quadratic_roots, ORDER, STRIDE};
use crate::simd::avx2_dispatch;

/// What [`compose`] needs of one piece besides its cubic: `[x0, e1, e2, delta]`.
pub(super) type PieceMotion = [f64; 4];

/// [`compose`] of every piece `p` (its cubics `cubics[p·n·4 ..][j·4 ..]`, its
/// motion `motion[p]`) into `coefs[(p·n + j)·STRIDE ..]`, the per-joint peaks
/// folded into `v_peaks`, `a_peaks` (n values each) in piece order.
pub(super) fn compose_all(
    cubics: &[f64],
    motion: &[PieceMotion],
    n: usize,
    coefs: &mut [f64],
    v_peaks: &mut [f64],
    a_peaks: &mut [f64],
) {
    if n == LANES {
        let (mut vp, mut ap) = ([0.0; LANES], [0.0; LANES]);
        vp.copy_from_slice(v_peaks);
        ap.copy_from_slice(a_peaks);
        compose_lanes(cubics, motion, coefs, &mut vp, &mut ap);
        v_peaks.copy_from_slice(&vp);
        a_peaks.copy_from_slice(&ap);
        return;
    }
    let pieces = cubics.chunks_exact(n * 4).zip(motion);
    for ((c, &[x0, e1, e2, delta]), out) in pieces.zip(coefs.chunks_exact_mut(n * STRIDE)) {
        for j in 0..n {
            let o = &mut out[j * STRIDE..j * STRIDE + ORDER];
            let (v_peak, a_peak) = compose(&c[4 * j..4 * j + 4], x0, e1, e2, delta, o);
            v_peaks[j] = v_peaks[j].max(v_peak);
            a_peaks[j] = a_peaks[j].max(a_peak);
        }
    }
}

/// Joints run as lanes by [`compose_lanes`].
const LANES: usize = 6;

avx2_dispatch!(
    /// [`compose_all`] for six joints, lane = joint (see the module docs).
    fn compose_lanes[](
        cubics: &[f64],
        motion: &[PieceMotion],
        coefs: &mut [f64],
        v_peaks: &mut [f64; LANES],
        a_peaks: &mut [f64; LANES],
    ) = compose_lanes_impl
);

#[inline(always)]
fn compose_lanes_impl(
    cubics: &[f64],
    motion: &[PieceMotion],
    coefs: &mut [f64],
    v_peaks: &mut [f64; LANES],
    a_peaks: &mut [f64; LANES],
) {
    const N: usize = LANES;
    let pieces = cubics.chunks_exact(N * 4).zip(motion);
    for ((c, &[x0, e1, e2, delta]), out) in pieces.zip(coefs.chunks_exact_mut(N * STRIDE)) {
        let mut k = [[0.0; N]; 4];
        for (j, cj) in c.chunks_exact(4).enumerate() {
            for (i, &v) in cj.iter().enumerate() {
                k[i][j] = v;
            }
        }
        let [c0, c1, c2, c3] = k;
        let u = 2.0 * e2;
        let mut o = [[0.0; N]; ORDER];
        for j in 0..N {
            let (c0, c1, c2, c3) = (c0[j], c1[j], c2[j], c3[j]);
            // `compose`'s expressions, one lane each.
            let (q0, q1, q2) = accel_quadratic(c1, c2, c3, x0, u);
            let acc = |sg: f64| (q0 + sg * (q1 + sg * q2)).abs();
            let speed2 = |sg: f64| speed_squared(c1, c2, c3, x0, u, sg);
            let mut a_peak = acc(0.0).max(acc(delta));
            let mut v_peak = speed2(0.0).max(speed2(delta));
            // `quadratic_roots(q0, q1, q2)` as selects: linear when q2 = 0 (one root
            // if q1 ≠ 0), else none when disc < 0, the stable pair otherwise (the
            // second only when q ≠ 0).
            let linear = q2 == 0.0;
            let disc = q1 * q1 - 4.0 * q0 * q2;
            let q = -0.5 * (q1 + q1.signum() * disc.sqrt());
            // Not `disc < 0` (NaN included, as `quadratic_roots` lets it through).
            let real = disc >= 0.0 || disc.is_nan();
            let (first, has_first) = if linear {
                (-q0 / q1, q1 != 0.0)
            } else {
                (q / q2, real)
            };
            let (second, has_second) = (q0 / q, !linear & real & (q != 0.0));
            let s1 = speed2(first);
            if has_first & (first > 0.0) & (first < delta) {
                v_peak = v_peak.max(s1);
            }
            let s2 = speed2(second);
            if has_second & (second > 0.0) & (second < delta) {
                v_peak = v_peak.max(s2);
            }
            let vertex = -q1 / (2.0 * q2);
            let av = acc(vertex);
            if !linear & (vertex > 0.0) & (vertex < delta) {
                a_peak = a_peak.max(av);
            }
            v_peaks[j] = v_peaks[j].max(v_peak);
            a_peaks[j] = a_peaks[j].max(a_peak);
            let poly = composed(c0, c1, c2, c3, e1, e2);
            for m in 0..ORDER {
                o[m][j] = poly[m];
            }
        }
        for (j, dst) in out.chunks_exact_mut(STRIDE).enumerate() {
            for (m, om) in o.iter().enumerate() {
                dst[m] = om[j];
            }
        }
    }
}

/// One spline piece composed with the stage's motion: `c` is the cubic
/// `[q, q′, q″/2, q‴/6]` at the piece's start, `x0 = ṡ²` there, `e1 = √x0`,
/// `e2 = s̈/2` (constant over the stage), `delta` the piece's length in `s`. Writes
/// the degree-6 polynomial in `τ` (ascending powers, [`ORDER`] values) to `out` and
/// returns the exact peaks over the piece: the largest squared speed `q̇²` and the
/// largest `|q̈|`.
#[inline]
pub(super) fn compose(
    c: &[f64],
    x0: f64,
    e1: f64,
    e2: f64,
    delta: f64,
    out: &mut [f64],
) -> (f64, f64) {
    let u = 2.0 * e2;
    let (c0, c1, c2, c3) = (c[0], c[1], c[2], c[3]);
    // Exact peaks over the piece. In σ = s − s_i ∈ [0, Δ]: q′ is a parabola, q″
    // linear and x = ṡ² = x_i + 2uσ linear, so q̈ = q′u + q″x is the quadratic
    // A0 + A1 σ + A2 σ² (peak at the ends or its vertex), and the squared speed
    // g = q′² x has dg/ds = 2 q′ q̈: its interior maxima are at the roots of that
    // quadratic (q′ = 0 are minima).
    let (q0, q1, q2) = accel_quadratic(c1, c2, c3, x0, u);
    let acc = |sg: f64| (q0 + sg * (q1 + sg * q2)).abs();
    let speed2 = |sg: f64| speed_squared(c1, c2, c3, x0, u, sg);
    let mut a_peak = acc(0.0).max(acc(delta));
    let mut v_peak = speed2(0.0).max(speed2(delta));
    let (roots, count) = quadratic_roots(q0, q1, q2);
    for &r in &roots[..count] {
        if r > 0.0 && r < delta {
            v_peak = v_peak.max(speed2(r));
        }
    }
    if q2 != 0.0 {
        let v = -q1 / (2.0 * q2);
        if v > 0.0 && v < delta {
            a_peak = a_peak.max(acc(v));
        }
    }
    out[..ORDER].copy_from_slice(&composed(c0, c1, c2, c3, e1, e2));
    (v_peak, a_peak)
}

/// `q̈ = q′u + q″x` on a piece as the quadratic `A0 + A1 σ + A2 σ²` in
/// `σ = s − s_i` (see [`compose`]), from the cubic's `c1, c2, c3`, `x0 = ṡ²` at the
/// piece's start and `u = s̈`.
#[inline(always)]
fn accel_quadratic(c1: f64, c2: f64, c3: f64, x0: f64, u: f64) -> (f64, f64, f64) {
    (
        u * c1 + 2.0 * c2 * x0,
        6.0 * u * c2 + 6.0 * c3 * x0,
        15.0 * u * c3,
    )
}

/// The squared joint speed `q′(σ)² · x(σ)` at `σ` into a piece, with `x` clamped at 0.
#[inline(always)]
fn speed_squared(c1: f64, c2: f64, c3: f64, x0: f64, u: f64, sg: f64) -> f64 {
    let d = c1 + sg * (2.0 * c2 + 3.0 * c3 * sg);
    d * d * (x0 + 2.0 * u * sg).max(0.0)
}

/// The cubic `c0 + c1 σ + c2 σ² + c3 σ³` composed with `σ(τ) = e1 τ + e2 τ²`:
/// the degree-6 polynomial in `τ`, ascending powers.
#[inline(always)]
fn composed(c0: f64, c1: f64, c2: f64, c3: f64, e1: f64, e2: f64) -> [f64; ORDER] {
    [
        c0,
        c1 * e1,
        c1 * e2 + c2 * e1 * e1,
        2.0 * c2 * e1 * e2 + c3 * e1 * e1 * e1,
        c2 * e2 * e2 + 3.0 * c3 * e1 * e1 * e2,
        3.0 * c3 * e1 * e2 * e2,
        c3 * e2 * e2 * e2,
    ]
}

/// The exact peak ratios `max |q̇_j|/v_j`, `max |q̈_j|/a_j` from the per-joint peaks
/// (largest squared speed, largest `|q̈|`) and the uniform slow-down
/// `k = max(1, speed_ratio, √accel_ratio)`. √ and division by a positive limit are
/// monotone: the maximum of the ratios is the ratio of the maxima.
pub(super) fn peak_ratios(
    v_peaks: &[f64],
    a_peaks: &[f64],
    vmax: &[f64],
    amax: &[f64],
) -> (f64, f64, f64) {
    let (mut speed_ratio, mut accel_ratio) = (0.0f64, 0.0f64);
    for j in 0..v_peaks.len() {
        speed_ratio = speed_ratio.max(v_peaks[j].sqrt() / vmax[j]);
        accel_ratio = accel_ratio.max(a_peaks[j] / amax[j]);
    }
    let correction = speed_ratio.max(accel_ratio.sqrt()).max(1.0);
    (speed_ratio, accel_ratio, correction)
}

/// Uniform slow-down by `k` so that the exact peaks respect the limits: times × k,
/// coefficient of τ^m × k^(−m) (blocks of [`STRIDE`], the padding stays 0),
/// ṡ² × k^(−2). Nothing changes for `k = 1`.
pub(super) fn slow_down(k: f64, times: &mut [&mut Vec<f64>], coefs: &mut [f64], x: &mut [f64]) {
    if k <= 1.0 {
        return;
    }
    let inv = 1.0 / k;
    let scale: [f64; ORDER] = std::array::from_fn(|m| inv.powi(m as i32));
    for ts in times.iter_mut() {
        for t in ts.iter_mut() {
            *t *= k;
        }
    }
    for c in coefs.chunks_exact_mut(STRIDE) {
        // The zip stops at ORDER: the padding stays 0.
        for (v, f) in c.iter_mut().zip(&scale) {
            *v *= f;
        }
    }
    for v in x.iter_mut() {
        *v *= inv * inv;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic stream of floats in [−1, 1) (64-bit LCG, top 53 bits).
    fn stream(seed: u64) -> impl FnMut() -> f64 {
        let mut s = seed;
        move || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        }
    }

    #[test]
    fn lanes_equal_the_scalar_composition_bit_for_bit() {
        // Random cubics and motions, with the root cases of the peaks forced on
        // some joints: no quadratic term (q2 = 0: c3 = 0), no linear one either
        // (q1 = q2 = 0: c2 = c3 = 0 and x0 = 0 or u = 0), a constant joint,
        // negative discriminants and roots on both sides of the piece.
        let mut r = stream(17);
        let pieces = 4000;
        let n = LANES;
        let mut cubics = vec![0.0; pieces * n * 4];
        let mut motion = Vec::with_capacity(pieces);
        for p in 0..pieces {
            let x0 = if p % 7 == 0 { 0.0 } else { (r() + 1.0) * 3.0 };
            let e2 = if p % 11 == 0 { 0.0 } else { r() * 2.0 };
            let delta = (r() + 1.5) * 1e-3;
            motion.push([x0, x0.sqrt(), e2, delta]);
            for j in 0..n {
                let c = &mut cubics[(p * n + j) * 4..(p * n + j) * 4 + 4];
                for v in c.iter_mut() {
                    *v = r() * 10f64.powi((r() * 3.0) as i32);
                }
                match (p + j) % 9 {
                    0 => c[3] = 0.0,
                    1 => (c[2], c[3]) = (0.0, 0.0),
                    2 => (c[1], c[2], c[3]) = (0.0, 0.0, 0.0),
                    3 => c[1] = -c[1].abs() * 1e-4,
                    _ => {}
                }
            }
        }
        let mut lanes = vec![0.0; pieces * n * STRIDE];
        let (mut lv, mut la) = (vec![0.0; n], vec![0.0; n]);
        compose_all(&cubics, &motion, n, &mut lanes, &mut lv, &mut la);
        let mut scalar = vec![0.0; pieces * n * STRIDE];
        let (mut sv, mut sa) = (vec![0.0f64; n], vec![0.0f64; n]);
        for (p, &[x0, e1, e2, delta]) in motion.iter().enumerate() {
            for j in 0..n {
                let k = p * n + j;
                let out = &mut scalar[k * STRIDE..k * STRIDE + ORDER];
                let (v, a) = compose(&cubics[k * 4..k * 4 + 4], x0, e1, e2, delta, out);
                // Per piece too: the lanes' peaks of this piece alone.
                let (mut pv, mut pa) = (vec![0.0; n], vec![0.0; n]);
                let mut one = vec![0.0; n * STRIDE];
                let c = &cubics[p * n * 4..(p + 1) * n * 4];
                compose_all(c, &motion[p..p + 1], n, &mut one, &mut pv, &mut pa);
                assert_eq!(
                    (pv[j].to_bits(), pa[j].to_bits()),
                    (v.to_bits(), a.to_bits()),
                    "piece {p}, joint {j}"
                );
                sv[j] = sv[j].max(v);
                sa[j] = sa[j].max(a);
            }
        }
        let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&lanes), bits(&scalar));
        assert_eq!(bits(&lv), bits(&sv));
        assert_eq!(bits(&la), bits(&sa));
        assert!(la.iter().all(|&a| a > 0.0) && lv.iter().all(|&v| v > 0.0));
    }
}
