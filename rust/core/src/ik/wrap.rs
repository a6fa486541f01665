//! Joint angles modulo 2π: wrapping to (−π, π], and whether (and where) a
//! 2π-equivalent of an angle lies inside a joint's limits — scalar, and lane-wise
//! for the closed forms' eight slots.

use crate::robot::{Joints, Robot};
use crate::trig::round_small;
use std::f64::consts::PI;

/// `x` wrapped to (−π, π].
#[inline]
pub fn wrap(x: f64) -> f64 {
    if x > -PI && x <= PI {
        return x;
    }
    if x.abs() < WRAP_FAST_BELOW {
        wrap_fast(x)
    } else {
        let w = x - (2.0 * PI) * (x / (2.0 * PI)).round();
        wrap_fix(w)
    }
}

/// [`wrap_fast`] is exact below this magnitude.
pub(crate) const WRAP_FAST_BELOW: f64 = 1e15;

/// [`wrap`] for `|x| < WRAP_FAST_BELOW` (NaN stays NaN), branch free so that it
/// vectorises: equal to `wrap(x)` bit for bit there (x itself when x ∈ (−π, π]).
#[inline(always)]
pub(crate) fn wrap_fast(x: f64) -> f64 {
    // Round x/2π to an integer with the 1.5·2^52 trick (f64::round is a libm call on
    // baseline x86-64); exact for |x| < 2^50. k = 0 on (−π, π), so w = x there.
    let k = round_small(x * (0.5 / PI));
    wrap_fix(x - (2.0 * PI) * k)
}

/// Moves `w ∈ [−π − ε, π + ε]` into (−π, π].
#[inline(always)]
pub(crate) fn wrap_fix(w: f64) -> f64 {
    let w = if w <= -PI { w + 2.0 * PI } else { w };
    if w > PI {
        w - 2.0 * PI
    } else {
        w
    }
}

/// True when some `q + 2πk` lies in `[lo, hi]`.
#[inline]
pub fn reachable_within(q: f64, lo: f64, hi: f64) -> bool {
    if lo == f64::NEG_INFINITY || hi == f64::INFINITY || hi - lo >= 2.0 * PI {
        return true;
    }
    reachable_within_range(q, lo, hi)
}

/// [`reachable_within`] for a finite range `hi − lo < 2π` (a limited joint), branch
/// free so that it vectorises across lanes.
#[inline(always)]
fn reachable_within_range(q: f64, lo: f64, hi: f64) -> bool {
    // The smallest equivalent ≥ lo is lo + ((q − lo) mod 2π).
    let x = (q - lo) * (0.5 / PI);
    let mut fl = round_small(x); // nearest integer (|x| < 2^50 here)
    if fl > x {
        fl -= 1.0;
    }
    lo + (q - lo - 2.0 * PI * fl) <= hi
}

/// `inside &=` [`reachable_within_range`] of 8 wrapped angles `q ∈ (−π, π]` (or NaN:
/// false).
/// Limits inside (−π, π) need one comparison each: the other equivalents of q lie
/// outside (−π, π].
#[inline(always)]
pub(crate) fn lanes_within_range<const N: usize>(
    q: &[f64; N],
    lo: f64,
    hi: f64,
    inside: &mut [bool; N],
) {
    if lo > -PI && hi < PI {
        for l in 0..N {
            inside[l] &= (q[l] >= lo) & (q[l] <= hi);
        }
    } else {
        for l in 0..N {
            inside[l] &= reachable_within_range(q[l], lo, hi);
        }
    }
}

/// True when every joint of `q` has a 2π-equivalent inside the robot's limits.
pub fn within_limits(robot: &Robot, q: &Joints) -> bool {
    let limited = robot.limited();
    (0..6).all(|i| !limited[i] || reachable_within(q[i], robot.lower()[i], robot.upper()[i]))
}

/// The 2π-equivalent of `q` inside `[lo, hi]` nearest to `near`, if any.
#[inline]
pub fn nearest_in_limits(q: f64, lo: f64, hi: f64, near: f64) -> Option<f64> {
    // Fast path: the equivalent nearest to `near` of all (the only one within π of
    // it), when it is inside the limits — what the search below returns then, bit for
    // bit.
    let v = q + 2.0 * PI * round_fast((near - q) * (0.5 / PI));
    if (v - near).abs() < PI && v >= lo && v <= hi {
        return Some(v);
    }
    // The equivalents inside the limits are q + 2πk for k_min ≤ k ≤ k_max; the one
    // nearest to `near` is at the clamped nearest k or next to it (rounding), so try
    // those and the ends of the range. Ties go to the smaller value.
    let tau = 2.0 * PI;
    let (kmin, kmax) = (ceil_fast((lo - q) / tau), floor_fast((hi - q) / tau));
    if kmin > kmax + 2.0 {
        return None; // no k in range, even allowing for rounding at both ends
    }
    let kc = round_fast((near - q) / tau);
    let kc = if kmin <= kmax {
        kc.clamp(kmin, kmax)
    } else {
        kc
    };
    let mut best: Option<f64> = None;
    for k0 in [kc, kmin, kmax] {
        for dk in [-1.0, 0.0, 1.0] {
            let k = k0 + dk;
            if !k.is_finite() {
                continue;
            }
            let v = q + tau * k;
            if v < lo || v > hi {
                continue;
            }
            let better = best.is_none_or(|b| {
                let (dv, db) = ((v - near).abs(), (b - near).abs());
                dv < db || (dv == db && v < b)
            });
            if better {
                best = Some(v);
            }
        }
    }
    best
}

/// `x` rounded to an integer (ties to even below 2^51, else `f64::round`), without
/// the libm call of `f64::round` on baseline x86-64; infinities and NaN pass through.
#[inline(always)]
fn round_fast(x: f64) -> f64 {
    if x.abs() < 2_251_799_813_685_248.0 {
        round_small(x)
    } else {
        x.round()
    }
}

/// `floor(x)` through [`round_fast`].
#[inline(always)]
fn floor_fast(x: f64) -> f64 {
    let r = round_fast(x);
    if r > x {
        r - 1.0
    } else {
        r
    }
}

/// `ceil(x)` through [`round_fast`].
#[inline(always)]
fn ceil_fast(x: f64) -> f64 {
    -floor_fast(-x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ik::test_uniform;

    #[test]
    fn wrap_maps_into_half_open_interval() {
        for (x, w) in [
            (PI, PI),
            (-PI, PI),
            (3.0 * PI, PI),
            (0.5, 0.5),
            (-7.0, -7.0 + 2.0 * PI),
        ] {
            assert!((wrap(x) - w).abs() < 1e-12, "{x} -> {} (want {w})", wrap(x));
        }
        for k in -1000..1000 {
            let w = wrap(k as f64 * 0.37);
            assert!(w > -PI && w <= PI);
        }
    }

    #[test]
    fn fast_wrap_equals_wrap_bit_for_bit() {
        let mut xs = vec![PI, -PI, 3.0 * PI, -3.0 * PI, 0.0, -0.0, 1e14, -1e14 + 0.3];
        for k in -40..40 {
            let t = f64::from(k) * PI;
            xs.extend([t, t.next_up(), t.next_down(), t + 0.5, f64::from(k) * 0.77]);
        }
        for x in xs {
            assert_eq!(wrap_fast(x).to_bits(), wrap(x).to_bits(), "x = {x:e}");
            if x.abs() <= PI {
                // The offset-free path of finish_lanes (atan2 output in [−π, π]).
                assert_eq!(wrap_fix(x).to_bits(), wrap(x).to_bits(), "x = {x:e}");
            }
            let w = wrap_fast(x);
            assert!(w > -PI && w <= PI, "{x:e} -> {w:e}");
        }
        assert!(wrap_fast(f64::NAN).is_nan());
        assert!((wrap(1e300).abs() <= PI) && wrap(f64::INFINITY).is_nan());
    }

    #[test]
    fn fast_rounding_equals_std() {
        let mut xs = vec![
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.5,
            2.5,
            -2.5,
            1e15 + 0.5,
            3e15,
            -7e300,
        ];
        for k in -200..200 {
            let x = f64::from(k) * 0.37;
            xs.extend([x, x.next_up(), x.next_down(), f64::from(k) + 0.5]);
        }
        for x in xs {
            assert_eq!(floor_fast(x), x.floor(), "floor {x:e}");
            assert_eq!(ceil_fast(x), x.ceil(), "ceil {x:e}");
            let r = round_fast(x);
            assert!(
                (r - x).abs() <= 0.5 && r.fract() == 0.0,
                "round {x:e} -> {r:e}"
            );
        }
        assert_eq!(floor_fast(f64::NEG_INFINITY), f64::NEG_INFINITY);
        assert_eq!(ceil_fast(f64::INFINITY), f64::INFINITY);
        assert!(round_fast(f64::NAN).is_nan());
    }

    #[test]
    fn nearest_in_limits_matches_a_brute_force_search() {
        let mut next = test_uniform(0x9E37_79B9_7F4A_7C15);
        for _ in 0..20_000 {
            let q = 4.0 * PI * next();
            let near = 3.0 * PI * next();
            let lo = 2.0 * PI * next();
            let hi = lo + 3.0 * PI * (0.5 * next() + 0.5);
            // Every equivalent q + 2πk in [lo, hi]; the nearest to `near`.
            let want = (-8..=8)
                .map(|k| q + 2.0 * PI * f64::from(k))
                .filter(|v| *v >= lo && *v <= hi)
                .min_by(|a, b| (a - near).abs().total_cmp(&(b - near).abs()));
            match (nearest_in_limits(q, lo, hi, near), want) {
                (Some(a), Some(b)) => assert!(
                    (a - near).abs() <= (b - near).abs() + 1e-12 && (a - b).abs() < 1e-9,
                    "q {q} near {near} [{lo}, {hi}]: {a} vs {b}"
                ),
                (None, None) => {}
                (a, b) => panic!("q {q} near {near} [{lo}, {hi}]: {a:?} vs {b:?}"),
            }
        }
    }

    /// The lane-wise limit test equals the numpy reference's rule (some q + 2πk with
    /// k = ⌈(lo − q)/2π⌉ is ≤ hi) for wrapped angles, on random ranges inside and
    /// across ±π, and for ranges inside (−π, π) also at their ends and neighbours.
    #[test]
    fn lane_limit_test_matches_the_reference_rule() {
        let mut next = test_uniform(0x2545_F491_4F6C_DD1D);
        let rule = |q: f64, lo: f64, hi: f64| q + 2.0 * PI * ((lo - q) / (2.0 * PI)).ceil() <= hi;
        let mut narrow = 0;
        for case in 0..20_000 {
            let (lo, hi) = if case % 2 == 0 {
                let a = PI * next();
                let b = PI * next();
                (a.min(b), a.max(b))
            } else {
                let lo = 2.0 * PI * next();
                (lo, lo + 1.9 * PI * (0.5 * next() + 0.5))
            };
            let mut q: [f64; 8] = std::array::from_fn(|_| wrap(PI * next()));
            if lo > -PI && hi < PI {
                // The ends exactly (the wide ranges' general rule and the reference's
                // may round differently within an ulp of a wrapped end).
                narrow += 1;
                (q[0], q[1], q[2], q[3], q[4]) = (lo, hi, lo.next_down(), hi.next_up(), PI);
            }
            let mut got = [true; 8];
            lanes_within_range(&q, lo, hi, &mut got);
            for l in 0..8 {
                assert_eq!(got[l], rule(q[l], lo, hi), "q {} in [{lo}, {hi}]", q[l]);
            }
        }
        assert!(narrow > 9_000, "{narrow} ranges inside (−π, π)");
    }

    #[test]
    fn limits_with_wrap() {
        let d = PI / 180.0;
        // Puma joint 2 range [-45°, 225°]: -170° is reachable as 190°.
        assert!(reachable_within(-170.0 * d, -45.0 * d, 225.0 * d));
        assert!(!reachable_within(-100.0 * d, -45.0 * d, 225.0 * d));
        assert_eq!(
            nearest_in_limits(-170.0 * d, -45.0 * d, 225.0 * d, 0.0).map(|v| (v / d).round()),
            Some(190.0)
        );
        // A ±400° joint reaches 10° three ways; nearest to 300° is 370°.
        let v = nearest_in_limits(10.0 * d, -400.0 * d, 400.0 * d, 300.0 * d).unwrap();
        assert!((v / d - 370.0).abs() < 1e-9);
        assert!(reachable_within(1.0, f64::NEG_INFINITY, f64::INFINITY));
    }
}
