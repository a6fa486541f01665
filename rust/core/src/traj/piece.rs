//! Arithmetic on the coefficients of one polynomial piece `Σ c[m] x^m`: evaluation,
//! derivative, origin shift, real roots on an interval, and the largest magnitude on
//! `[0, h]` — what the piecewise polynomials ([`Pp`](super::Pp)) and the limit
//! checks are built from.

/// Evaluates `Σ c[m] x^m` (Horner).
pub(crate) fn eval(c: &[f64], x: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, &cm| acc * x + cm)
}

/// Coefficients of the derivative of `Σ c[m] x^m`.
pub(crate) fn deriv(c: &[f64]) -> Vec<f64> {
    c.iter()
        .enumerate()
        .skip(1)
        .map(|(m, &cm)| m as f64 * cm)
        .collect()
}

/// Coefficients of `p(x + delta)` given those of `p(x)` (Taylor shift, exact in
/// exact arithmetic: repeated synthetic division).
pub(crate) fn shift(c: &mut [f64], delta: f64) {
    if delta == 0.0 {
        return;
    }
    let k = c.len();
    for i in 0..k {
        for j in (i..k.saturating_sub(1)).rev() {
            c[j] += delta * c[j + 1];
        }
    }
}

/// Real roots of `Σ c[m] x^m` strictly inside `(a, b)` where the polynomial changes
/// sign (plus any point where it evaluates to exactly zero between monotone pieces),
/// in increasing order. Recursive: the roots of the derivative split `[a, b]`
/// into intervals on which the polynomial is monotone, and each sign change there is
/// bracketed and bisected to full precision.
pub(crate) fn sign_change_roots(c: &[f64], a: f64, b: f64) -> Vec<f64> {
    let deg = match c.iter().rposition(|&v| v != 0.0) {
        Some(d) => d,
        None => return Vec::new(),
    };
    let c = &c[..=deg];
    if deg == 0 {
        return Vec::new();
    }
    if deg == 1 {
        let x = -c[0] / c[1];
        return if x > a && x < b { vec![x] } else { Vec::new() };
    }
    let mut knots = vec![a];
    knots.extend(sign_change_roots(&deriv(c), a, b));
    knots.push(b);
    let mut roots = Vec::new();
    for w in knots.windows(2) {
        let (mut lo, mut hi) = (w[0], w[1]);
        let (mut flo, fhi) = (eval(c, lo), eval(c, hi));
        if flo == 0.0 {
            if lo > a && roots.last() != Some(&lo) {
                roots.push(lo);
            }
            continue;
        }
        if fhi == 0.0 || (flo < 0.0) == (fhi < 0.0) {
            continue;
        }
        // Bisection on a monotone bracket: converges to adjacent floats.
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            let fm = eval(c, mid);
            if fm == 0.0 {
                lo = mid;
                hi = mid;
                break;
            }
            if (fm < 0.0) == (flo < 0.0) {
                lo = mid;
                flo = fm;
            } else {
                hi = mid;
            }
        }
        let x = if hi == lo { lo } else { 0.5 * (lo + hi) };
        if x > a && x < b {
            roots.push(x);
        }
    }
    roots
}

/// `max |p(x)|` over `[0, h]` and where it is attained: the end points and the
/// sign changes of `p'` are the candidates.
pub(crate) fn max_abs_on(c: &[f64], h: f64) -> (f64, f64) {
    let mut best = (eval(c, 0.0).abs(), 0.0);
    let mut consider = |x: f64| {
        let v = eval(c, x).abs();
        if v > best.0 {
            best = (v, x);
        }
    };
    consider(h);
    for x in sign_change_roots(&deriv(c), 0.0, h) {
        consider(x);
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roots_of_product_of_linear_factors() {
        // (x - 0.1)(x - 0.4)(x - 0.75)(x + 2) expanded.
        let r = [0.1, 0.4, 0.75, -2.0];
        let mut c = vec![1.0];
        for &ri in &r {
            let mut next = vec![0.0; c.len() + 1];
            for (i, &ci) in c.iter().enumerate() {
                next[i] -= ri * ci;
                next[i + 1] += ci;
            }
            c = next;
        }
        let found = sign_change_roots(&c, 0.0, 1.0);
        assert_eq!(found.len(), 3);
        for (f, e) in found.iter().zip([0.1, 0.4, 0.75]) {
            assert!((f - e).abs() < 1e-14, "{f} vs {e}");
        }
        // A double root that is hit exactly is reported; one that is not is skipped
        // (no sign change), which is harmless for extrema.
        let sq = [0.25, -1.0, 1.0]; // (x - 0.5)^2
        assert_eq!(sign_change_roots(&sq, 0.0, 1.0), vec![0.5]);
        let sq = [0.09, -0.6, 1.0]; // (x - 0.3)^2, 0.3 not exact in binary
        assert!(sign_change_roots(&sq, 0.0, 1.0)
            .iter()
            .all(|&x| eval(&sq, x).abs() < 1e-15));
        let (v, x) = max_abs_on(&[0.0, 1.0, -1.0], 1.0); // x - x^2, max 1/4 at 1/2
        assert!((v - 0.25).abs() < 1e-15 && (x - 0.5).abs() < 1e-8);
    }
}
