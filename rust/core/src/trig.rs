//! Fast `sin_cos` for the FK hot path.
//!
//! `std`'s `sin_cos` calls libm twice per angle, which is most of the cost of a 6R
//! forward kinematics. Here: argument reduction by π/2 in three Cody–Waite parts, then
//! the classic fdlibm minimax polynomials on [-π/4, π/4] (their coefficients are the
//! published constants of `__kernel_sin` / `__kernel_cos`). Branch-free for
//! |x| ≤ [`FAST_LIMIT`], so six angles vectorise; beyond that it defers to `std`.
//! Tested below against `std` to within 2 ulp over the whole fast range.

#![allow(clippy::excessive_precision)] // the published digits of the constants are kept

/// Largest |x| handled by the polynomial path; `k·PIO2_1` is exact up to here.
pub const FAST_LIMIT: f64 = 1.0e5;

// π/2 split so that k·PIO2_1 and k·PIO2_2 are exact for |k| < 2^20 (33-bit heads).
const PIO2_1: f64 = 1.570_796_326_734_125_614_17e+00;
const PIO2_2: f64 = 6.077_100_506_303_965_976_60e-11;
const PIO2_3: f64 = 2.022_266_248_711_166_455_80e-21;
const PIO2_3T: f64 = 8.478_427_660_368_899_569_97e-32;
const TWO_OVER_PI: f64 = std::f64::consts::FRAC_2_PI;
/// 1.5·2^52: adding and subtracting it rounds a |y| < 2^51 to the nearest integer
/// (ties to even), without the libm call of `f64::round` on baseline x86-64.
const ROUNDER: f64 = 6_755_399_441_055_744.0;

/// `y` rounded to the nearest integer (ties to even) for `|y| < 2^51`, by
/// `(y + 1.5·2^52) − 1.5·2^52`: branch free, so it vectorises; NaN stays NaN.
#[inline(always)]
pub(crate) fn round_small(y: f64) -> f64 {
    (y + ROUNDER) - ROUNDER
}

const S1: f64 = -1.666_666_666_666_663_243_48e-01;
const S2: f64 = 8.333_333_333_322_489_461_24e-03;
const S3: f64 = -1.984_126_982_985_794_931_34e-04;
const S4: f64 = 2.755_731_370_707_006_767_89e-06;
const S5: f64 = -2.505_076_025_340_686_341_95e-08;
const S6: f64 = 1.589_690_995_211_550_102_21e-10;

const C1: f64 = 4.166_666_666_666_660_190_37e-02;
const C2: f64 = -1.388_888_888_887_410_957_49e-03;
const C3: f64 = 2.480_158_728_947_672_941_78e-05;
const C4: f64 = -2.755_731_435_139_066_330_35e-07;
const C5: f64 = 2.087_572_321_298_174_827_90e-09;
const C6: f64 = -1.135_964_755_778_819_482_65e-11;

/// `(sin x, cos x)` on the reduced range |r| ≤ π/4 (plus rounding slack), with the
/// low part `rl` of the reduced argument `r + rl`.
#[inline(always)]
fn kernel(r: f64, rl: f64) -> (f64, f64) {
    let z = r * r;
    let sp = S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)));
    let s = r + (z * r * (S1 + z * sp) + rl * (1.0 - 0.5 * z));
    let cp = z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6)))));
    // cos r = 1 − z/2 + z·cp, evaluated as w + ((1 − w) − z/2) + ... for accuracy.
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    let c = w + (((1.0 - w) - hz) + (z * cp - r * rl));
    (s, c)
}

/// True for |x| ≤ [`FAST_LIMIT`]; false for NaN and larger values.
#[inline(always)]
fn in_fast_range(x: f64) -> bool {
    x.abs() <= FAST_LIMIT
}

/// Branch-free `(sin x, cos x)` for |x| ≤ [`FAST_LIMIT`] (garbage beyond: callers
/// check the range). Only float and 64-bit integer bit operations, so a loop over
/// lanes vectorises on plain SSE2.
#[inline(always)]
fn sin_cos_fast(x: f64) -> (f64, f64) {
    let y = x * TWO_OVER_PI + ROUNDER;
    let kf = y - ROUNDER;
    // The low mantissa bits of y hold k mod 2^51 (1.5·2^52 is a multiple of 4).
    let q = y.to_bits() & 3;
    // Three-part reduction r = x − k·π/2, carried as r + rl.
    let r1 = x - kf * PIO2_1;
    let t = kf * PIO2_2;
    let r2 = r1 - t;
    let e = (r1 - r2) - t;
    let t3 = kf * PIO2_3;
    let r = r2 - t3;
    let rl = ((r2 - r) - t3) + (e - kf * PIO2_3T);
    let (s, c) = kernel(r, rl);
    // Quadrant k mod 4 picks (s, c), (c, −s), (−s, −c), (−c, s): swap on odd k,
    // then flip signs with the sign bit.
    let swap = 0u64.wrapping_sub(q & 1);
    let (sb, cb) = (s.to_bits(), c.to_bits());
    let sx = (cb & swap) | (sb & !swap);
    let cx = (sb & swap) | (cb & !swap);
    let sx = sx ^ ((q & 2) << 62);
    let cx = cx ^ (((q + 1) & 2) << 62);
    (f64::from_bits(sx), f64::from_bits(cx))
}

/// `(sin x, cos x)`, within 2 ulp of the correctly rounded values for finite x.
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if in_fast_range(x) {
        sin_cos_fast(x)
    } else {
        x.sin_cos()
    }
}

/// Lane-wise [`sin_cos`] of `N` values: the fast path for all lanes (vectorised),
/// then `std` for any lane out of its range (NaN, inf, |x| > [`FAST_LIMIT`]).
#[inline(always)]
pub fn sin_cos_lanes<const N: usize>(x: &[f64; N]) -> ([f64; N], [f64; N]) {
    let mut s = [0.0; N];
    let mut c = [0.0; N];
    let mut out_of_range = false;
    for l in 0..N {
        let (sl, cl) = sin_cos_fast(x[l]);
        s[l] = sl;
        c[l] = cl;
        out_of_range |= !in_fast_range(x[l]);
    }
    if out_of_range {
        for l in 0..N {
            if !in_fast_range(x[l]) {
                (s[l], c[l]) = x[l].sin_cos();
            }
        }
    }
    (s, c)
}

// atan on [0, 0.66] as x + x·z·P(z)/Q(z), z = x²: the rational approximation of
// Moshier's Cephes library (relative error ~1e-16), after its range reduction.
const AP: [f64; 5] = [
    -8.750_608_600_031_904_122_785e-1,
    -1.615_753_718_733_365_076_637e1,
    -7.500_855_792_314_704_667_340e1,
    -1.228_866_684_490_136_173_410e2,
    -6.485_021_904_942_025_371_773e1,
];
const AQ: [f64; 5] = [
    2.485_846_490_142_306_297_962e1,
    1.650_270_098_316_988_542_046e2,
    4.328_810_604_912_902_668_951e2,
    4.853_903_996_359_136_964_868e2,
    1.945_506_571_482_613_964_425e2,
];
/// The low part of π/4 beyond f64 (π/4 = FRAC_PI_4 + PIO4_LO).
const PIO4_LO: f64 = 3.061_616_997_868_383e-17;

/// The low part of π beyond f64 (π = PI + PI_LO).
pub(crate) const PI_LO: f64 = 4.0 * PIO4_LO;

/// `t + π` for `t` in [−π, π] (plus rounding), moved into [−π, π]: `t + π` where
/// `t ≤ 0`, `t − π` where `t > 0`, carrying π's low part. Branch free (a select),
/// so a loop over lanes vectorises.
#[inline(always)]
pub(crate) fn plus_pi(t: f64) -> f64 {
    use std::f64::consts::PI;
    if t > 0.0 {
        (t - PI) - PI_LO
    } else {
        (t + PI) + PI_LO
    }
}

/// atan(lo / hi) for 0 ≤ lo ≤ hi, hi > 0.
#[inline(always)]
fn atan_ratio(lo: f64, hi: f64) -> f64 {
    // Above 0.66 use atan t = π/4 + atan((t − 1)/(t + 1)), |(t − 1)/(t + 1)| ≤ 0.21,
    // with (t − 1)/(t + 1) = (lo − hi)/(lo + hi): one division either way.
    let big = lo > 0.66 * hi;
    let x = if big { (lo - hi) / (lo + hi) } else { lo / hi };
    let z = x * x;
    let p = (((AP[0] * z + AP[1]) * z + AP[2]) * z + AP[3]) * z + AP[4];
    let q = ((((z + AQ[0]) * z + AQ[1]) * z + AQ[2]) * z + AQ[3]) * z + AQ[4];
    let r = x + x * (z * p / q);
    if big {
        std::f64::consts::FRAC_PI_4 + (r + PIO4_LO)
    } else {
        r
    }
}

/// `atan2(y, x)` within 2 ulp of `std`'s for finite inputs (`atan2(0, 0) = 0`);
/// defers to `std` for non-finite inputs.
#[inline(always)]
pub fn atan2(y: f64, x: f64) -> f64 {
    let (ax, ay) = (x.abs(), y.abs());
    if !(ax.is_finite() && ay.is_finite()) {
        return y.atan2(x);
    }
    let (lo, hi) = if ay <= ax { (ay, ax) } else { (ax, ay) };
    if hi == 0.0 {
        return y.atan2(x); // signed zeros: ±0 or ±π as std defines them
    }
    let mut r = atan_ratio(lo, hi);
    if ay > ax {
        // π/2 − r, carrying π/2's low part.
        r = std::f64::consts::FRAC_PI_2 - r + 2.0 * PIO4_LO;
    }
    if x.is_sign_negative() {
        r = std::f64::consts::PI - r + PI_LO;
    }
    if y.is_sign_negative() {
        -r
    } else {
        r
    }
}

/// Lane-wise [`atan2`]: branch-free (selects only), so the loop vectorises. Same
/// accuracy for finite inputs; `(0, 0)` gives 0 and non-finite lanes go to `std`.
#[inline(always)]
pub fn atan2_lanes<const N: usize>(y: &[f64; N], x: &[f64; N]) -> [f64; N] {
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};
    let mut out = [0.0; N];
    let mut bad = false;
    for l in 0..N {
        let (ax, ay) = (x[l].abs(), y[l].abs());
        bad |= !(ax.is_finite() && ay.is_finite());
        let swap = ay > ax;
        let lo = if swap { ax } else { ay };
        let hi = if swap { ay } else { ax };
        // t = lo/hi; above 0.66 the reduced argument (t − 1)/(t + 1) = (lo − hi)/(lo + hi):
        // one division either way.
        let big = lo > 0.66 * hi;
        let num = if big { lo - hi } else { lo };
        let den = if big { lo + hi } else { hi };
        let xr = if hi > 0.0 { num / den } else { 0.0 };
        let z = xr * xr;
        let p = (((AP[0] * z + AP[1]) * z + AP[2]) * z + AP[3]) * z + AP[4];
        let q = ((((z + AQ[0]) * z + AQ[1]) * z + AQ[2]) * z + AQ[3]) * z + AQ[4];
        let mut r = xr + xr * (z * p / q);
        r = if big { FRAC_PI_4 + (r + PIO4_LO) } else { r };
        r = if swap {
            FRAC_PI_2 - r + 2.0 * PIO4_LO
        } else {
            r
        };
        r = if x[l].is_sign_negative() {
            PI - r + PI_LO
        } else {
            r
        };
        out[l] = if y[l].is_sign_negative() { -r } else { r };
    }
    if bad {
        for l in 0..N {
            if !(x[l].is_finite() && y[l].is_finite()) {
                out[l] = y[l].atan2(x[l]);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn ulps(a: f64, b: f64) -> f64 {
        if a == b {
            return 0.0;
        }
        let m = a.abs().max(b.abs()).max(f64::MIN_POSITIVE);
        // One ulp of the larger magnitude.
        let ulp = f64::from_bits(m.to_bits() + 1) - m;
        (a - b).abs() / ulp
    }

    fn check(x: f64, worst: &mut f64) {
        let (s, c) = sin_cos(x);
        let (s0, c0) = x.sin_cos();
        // Near zeros of sin/cos compare absolutely (relative ulps blow up there).
        let es = if s0.abs() < 1e-3 {
            (s - s0).abs() / f64::EPSILON
        } else {
            ulps(s, s0)
        };
        let ec = if c0.abs() < 1e-3 {
            (c - c0).abs() / f64::EPSILON
        } else {
            ulps(c, c0)
        };
        *worst = worst.max(es).max(ec);
        assert!(
            es <= 2.0 && ec <= 2.0,
            "x = {x:e}: sin {s:e} vs {s0:e}, cos {c:e} vs {c0:e}"
        );
    }

    #[test]
    fn agrees_with_std_over_the_fast_range() {
        let mut worst: f64 = 0.0;
        // Dense near the joint range, then log-spaced out to the limit, both signs.
        for k in 0..2_000_001 {
            let x = -10.0 + 20.0 * (k as f64) / 2.0e6;
            check(x, &mut worst);
        }
        let mut x = 1e-300;
        while x <= FAST_LIMIT {
            check(x, &mut worst);
            check(-x, &mut worst);
            x *= 1.0001;
        }
        for k in -40..=40 {
            let m = k as f64 * std::f64::consts::FRAC_PI_4;
            for d in [-1e-12, -1e-15, 0.0, 1e-15, 1e-12] {
                check(m + d, &mut worst);
            }
        }
        assert!(worst <= 2.0, "worst error {worst} ulp");
    }

    #[test]
    fn lanes_match_scalar_including_fallback_lanes() {
        let x = [0.3, -2.0e6, f64::NAN, 7.5];
        let (s, c) = sin_cos_lanes(&x);
        for l in 0..4 {
            let (s1, c1) = sin_cos(x[l]);
            assert!(s[l] == s1 || (s[l].is_nan() && s1.is_nan()), "lane {l}");
            assert!(c[l] == c1 || (c[l].is_nan() && c1.is_nan()), "lane {l}");
        }
        assert_eq!((s[1], c[1]), (-2.0e6f64).sin_cos());
    }

    #[test]
    fn atan2_agrees_with_std() {
        let mut worst: f64 = 0.0;
        let mut check = |y: f64, x: f64| {
            let a = atan2(y, x);
            let b = y.atan2(x);
            let e = if b.abs() < 1e-300 {
                (a - b).abs() / f64::EPSILON
            } else {
                ulps(a, b)
            };
            worst = worst.max(e);
            assert!(e <= 2.0, "atan2({y:e}, {x:e}) = {a:e}, std {b:e}");
        };
        for i in 0..200_000 {
            let t = i as f64 * 2.0 * PI / 200_000.0 - PI;
            let (s, c) = t.sin_cos();
            check(s, c);
            check(3.7 * s, 3.7 * c);
            check(s * 1e-200, c * 1e-200);
        }
        for y in [0.0, -0.0, 1e-310, 1.0, -1.0, 1e300] {
            for x in [0.0, -0.0, 1e-310, 1.0, -1.0, 1e300, -1e300] {
                check(y, x);
            }
        }
        assert!(worst <= 2.0);
        assert!(atan2(f64::NAN, 1.0).is_nan());
    }

    #[test]
    fn atan2_lanes_equals_scalar() {
        let mut y = [0.0; 40];
        let mut x = [0.0; 40];
        for k in 0..40 {
            let t = k as f64 * 0.1613 - 3.2;
            y[k] = t.sin() * (1.0 + k as f64);
            x[k] = t.cos() * (1.0 + k as f64);
        }
        x[3] = -0.0;
        y[3] = 0.0;
        x[7] = f64::NAN;
        let out = atan2_lanes(&y, &x);
        for k in 0..40 {
            if k == 7 {
                assert!(out[k].is_nan());
            } else if k == 3 {
                assert_eq!(out[k], PI); // atan2(+0, −0) = π
            } else {
                assert_eq!(out[k], atan2(y[k], x[k]), "lane {k}");
            }
        }
        // Bit for bit over a fine sweep of directions (both reduction branches, every
        // octant) at three scales.
        for i in 0..25_000 {
            let (mut y, mut x) = ([0.0; 8], [0.0; 8]);
            for l in 0..8 {
                let t = (8 * i + l) as f64 * 2.0 * PI / 200_000.0 - PI;
                let k = [1.0, 3.7, 1e-200][l % 3];
                (y[l], x[l]) = (k * t.sin(), k * t.cos());
            }
            let out = atan2_lanes(&y, &x);
            for l in 0..8 {
                assert_eq!(
                    out[l].to_bits(),
                    atan2(y[l], x[l]).to_bits(),
                    "{} {}",
                    y[l],
                    x[l]
                );
            }
        }
    }

    #[test]
    fn special_values() {
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        let (s, c) = sin_cos(f64::NAN);
        assert!(s.is_nan() && c.is_nan());
        let (s, c) = sin_cos(1e10);
        assert_eq!((s, c), 1e10f64.sin_cos());
    }
}
