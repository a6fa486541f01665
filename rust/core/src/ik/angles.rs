//! Angles as (cos, sin) pairs and the trigonometric equations of the closed forms,
//! with the error model that decides when an equation fixes no angle, when it has no
//! root, and how uncertain its roots are.
//!
//! The closed forms carry every angle as the (cos, sin) pair of the equation that
//! fixes it (for a root of `A cos θ + B sin θ = C`: `cos(φ ± h)`, `sin(φ ± h)` from
//! `A/R`, `B/R`, `C/R` and `√(1 − (C/R)²)`; for the angle between two directions:
//! their dot and cross products), so they call no trigonometric function and take
//! every angle with one lane-wise atan2 at the end.
//!
//! # Error model
//! Every equation has a magnitude `mag` (the arm's own scale `L_arm` for an
//! equation in lengths, `L_arm²` for one in squared lengths, 1 for cosines: see
//! [`arm_scale`](crate::ik::classify::arm_scale)); the tolerances below are relative
//! to it.
//!
//! * **Rounding.** A coefficient computed in a few operations from the pose carries
//!   an absolute error below `ROUNDING · mag` (`64 ε`, generous for the ≤ 10
//!   roundings of any coefficient here).
//! * **Upstream error.** An equation whose coefficients are functions of angles solved
//!   before carries in addition `Σ_k |∂(A, B, C)/∂θ_k| · ε_k` (each call site states
//!   its bound of `|∂/∂θ_k|`, the *lever*), ε_k being the error bound of angle k. `δ`
//!   is the sum: the coefficients' absolute uncertainty.
//! * **Roots.** The error of a root of `A cos θ + B sin θ = C` is
//!   `ε_θ = δ/R + min(δ/√(R² − C²), √(2δ/R))` (`root_error`): the direction
//!   `atan2(B, A)` moves by δ/R, the half-angle `acos(C/R)` by `δ/(R sin h)` for a
//!   simple root and by at most `√(2δ/R)` in the double-root zone `|C| > R − δ`.
//! * **Free.** `R ≤ max(δ, FREE_TOL · mag)`: either A and B are noise (below their
//!   own uncertainty), or below the acceptance (see [`FREE_TOL`]): the test of
//!   "numerically on a continuum" for the Jacobian (`π σ_min ≤ ACCEPT`) at the level
//!   of one equation. The joint takes its representative.
//! * **In range.** `|C| ≤ R + max(δ, REACH_TOL · mag)`: beyond the uncertainty, and
//!   beyond a margin of a few times the acceptance, the pose is out of reach for this
//!   branch. A root clamped inside the margin is a candidate like any other: the
//!   FK check and the acceptance decide (after the polish).

use crate::ik::solutions::ACCEPT;
use crate::ik::wrap::wrap;
use crate::robot::Joints;
use crate::trig;
use nalgebra::{Complex, Matrix4};

/// Absolute rounding error of a coefficient per unit of its magnitude: `64 ε`.
pub(crate) const ROUNDING: f64 = 64.0 * f64::EPSILON;
/// A joint is free (a continuum: it takes its representative) when the quantity that
/// fixes it is at most this (relative to its magnitude): the acceptance itself, so a
/// quantity the acceptance cannot tell from zero fixes nothing. Turning the joint then
/// changes the pose by at most `π · lever · FREE_TOL`; at the arms' continua the lever
/// of that quantity on J̃'s smallest singular value is about 1/3 (Puma wrist:
/// σ_min(J̃) = 0.35·|sin θ5|, measured), so this is where `π σ_min ≤ ACCEPT`, the
/// criterion of "numerically on a continuum", holds. (`ACCEPT/π` was tried: it
/// computes θ4 from the noise of a 1e-10 wrist and loses the reference there.)
pub const FREE_TOL: f64 = ACCEPT;
/// An equation out of range by less than this (relative to its magnitude) still gives
/// a (clamped, double) root: a pose that far out of reach may be reached within the
/// acceptance, which then decides. Ten times the acceptance: generous, as a wasted
/// candidate costs only its check.
pub(crate) const REACH_TOL: f64 = 10.0 * ACCEPT;

/// The error bound of a root of `A cos θ + B sin θ = C` (see the module docs) from
/// `R = √(A² + B²)`, `sin h = √(1 − x²)` (`x = C/R` clamped to [−1, 1]) and the
/// coefficients' absolute uncertainty `delta`: `δ/R + min(δ/(R sin h), √(2δ/R))`.
#[inline(always)]
pub(crate) fn root_error(r: f64, sin_h: f64, delta: f64) -> f64 {
    let d = delta / r;
    d + (d / sin_h).min((2.0 * d).sqrt())
}

/// An angle as its cosine and sine.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Cs {
    pub c: f64,
    pub s: f64,
}

impl Cs {
    /// The pair of angle `t`.
    #[inline(always)]
    pub(crate) fn of(t: f64) -> Self {
        let (s, c) = trig::sin_cos(t);
        Self { c, s }
    }
    /// The direction of `(x, y)`, or `None` when `|(x, y)| ≤ tol`.
    #[inline(always)]
    pub(crate) fn unit(x: f64, y: f64, tol: f64) -> Option<Self> {
        let (t, ok) = Self::unit_lane(x, y, tol);
        ok.then_some(t)
    }
    /// [`Cs::unit`] without the branch: the direction (meaningless when not ok) and
    /// whether `|(x, y)| > tol`.
    #[inline(always)]
    pub(crate) fn unit_lane(x: f64, y: f64, tol: f64) -> (Self, bool) {
        let m = (x * x + y * y).sqrt();
        (Self { c: x / m, s: y / m }, m > tol)
    }
    /// The angle `atan2(y, x)` of `(x, y)` and its pair, without a trigonometric call
    /// for the pair; `(0, (1, 0))` for the zero vector (as `atan2(0, 0) = 0`).
    #[inline(always)]
    pub(crate) fn polar(x: f64, y: f64) -> (f64, Self) {
        let (t, ok) = Self::unit_lane(x, y, 0.0);
        (
            trig::atan2(y, x),
            if ok { t } else { Self { c: 1.0, s: 0.0 } },
        )
    }
    /// The angle that turns direction `(ax, ay)` into `(bx, by)`, or `None` when one of
    /// them is (numerically) zero relative to `tol`.
    #[inline(always)]
    pub(crate) fn between(ax: f64, ay: f64, bx: f64, by: f64, tol: f64) -> Option<Self> {
        let (t, na2, nb2) = Self::between_parts(ax, ay, bx, by);
        let tol2 = tol * tol;
        if na2 <= tol2 || nb2 <= tol2 {
            return None;
        }
        Some(t)
    }
    /// [`Cs::between`] without the branch (so that loops over lanes vectorise): the
    /// pair (meaningless when not ok) and whether both directions are longer than
    /// `tol` (false for NaN lengths).
    #[inline(always)]
    pub(crate) fn between_lane(ax: f64, ay: f64, bx: f64, by: f64, tol: f64) -> (Self, bool) {
        let (t, na2, nb2) = Self::between_parts(ax, ay, bx, by);
        let tol2 = tol * tol;
        (t, (na2 > tol2) & (nb2 > tol2))
    }
    /// The arithmetic of every solver's angle between two directions: the pair and
    /// the squared lengths `|a|²`, `|b|²`.
    #[inline(always)]
    fn between_parts(ax: f64, ay: f64, bx: f64, by: f64) -> (Self, f64, f64) {
        let (na2, nb2) = (ax * ax + ay * ay, bx * bx + by * by);
        // One square root: 1/(|a| |b|) = 1/√(|a|² |b|²).
        let k = 1.0 / (na2 * nb2).sqrt();
        let t = Self {
            c: (ax * bx + ay * by) * k,
            s: (ax * by - ay * bx) * k,
        };
        (t, na2, nb2)
    }
    /// The angle sum `self + o`.
    #[inline(always)]
    pub(crate) fn add(self, o: Self) -> Self {
        Self {
            c: self.c * o.c - self.s * o.s,
            s: self.s * o.c + self.c * o.s,
        }
    }
    /// The angle difference `self − o`.
    #[inline(always)]
    pub(crate) fn sub(self, o: Self) -> Self {
        Self {
            c: self.c * o.c + self.s * o.s,
            s: self.s * o.c - self.c * o.s,
        }
    }
    /// `±self` for `sign = ±1`.
    #[inline(always)]
    pub(crate) fn times(self, sign: f64) -> Self {
        Self {
            c: self.c,
            s: sign * self.s,
        }
    }
}

/// Representatives of the joints a singular pose leaves free, as (cos, sin) of the
/// internal angle θ = q + offset: the reference's values when given, else `zero`
/// (the pairs of q = 0, precomputed per arm).
#[inline(always)]
pub(crate) fn representatives(
    zero: &[Cs; 6],
    offset: &[f64; 6],
    q_ref: Option<&Joints>,
) -> [Cs; 6] {
    match q_ref {
        Some(r) => std::array::from_fn(|i| Cs::of(r[i] + offset[i])),
        None => *zero,
    }
}

/// Roots of `A cos θ + B sin θ = C`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct TrigRoots {
    /// `[φ + h, φ − h]` with `(cos φ, sin φ) = (A, B)/R`, `cos h = C/R`, `h ∈ [0, π]`:
    /// branch bit 0 is the `+` root.
    pub roots: [Cs; 2],
    /// The equation fixes no θ: both roots are the representative.
    pub free: bool,
    /// Out of range beyond the margins (`|C| > R + max(δ, REACH_TOL·mag)`): clamped
    /// to the nearest boundary (approximate mode only).
    pub clamped: bool,
    /// The roots' error bound ε_θ (radians, [`root_error`]); π for a free equation.
    pub err: f64,
}

/// The decisions of [`trig_solve`] for `R = √(A² + B²)`, `C`, the equation's
/// magnitude `mag` and its coefficients' uncertainty from upstream `delta`:
/// `(δ, free, in range)` with `δ = ROUNDING·mag + delta` (see the module docs). The
/// four-pose kernels decide with the same function.
#[inline(always)]
pub(crate) fn trig_decide(r: f64, c: f64, mag: f64, delta: f64) -> (f64, bool, bool) {
    let d = ROUNDING * mag + delta;
    // NaN R (a non-finite pose) is not free and not in range.
    let free = r <= d.max(FREE_TOL * mag);
    let in_range = c.abs() <= r + d.max(REACH_TOL * mag);
    (d, free, in_range)
}

/// Solves `A cos θ + B sin θ = C` (see the module docs for the decisions); `None`
/// when out of range and `approx` is off. `mag` is the magnitude of the terms,
/// `delta` the coefficients' uncertainty from angles solved before (0 for an
/// equation read from the pose), `fallback` the representative when the equation
/// fixes no θ.
#[inline]
pub(crate) fn trig_solve(
    a: f64,
    b: f64,
    c: f64,
    mag: f64,
    delta: f64,
    fallback: Cs,
    approx: bool,
) -> Option<TrigRoots> {
    let r = (a * a + b * b).sqrt();
    let (d, free, in_range) = trig_decide(r, c, mag, delta);
    if free {
        // (≈ 0)·cos + (≈ 0)·sin = C: every θ (up to an error ≤ R + |C| that the
        // polish removes) or none. In approximate mode any θ is as near as any other.
        return (in_range || approx).then_some(TrigRoots {
            roots: [fallback, fallback],
            free: true,
            clamped: !in_range,
            err: std::f64::consts::PI,
        });
    }
    regular_roots(a, b, c, r, d, in_range, approx)
}

/// The two roots of an equation that fixes θ ([`trig_solve`]'s regular case, also
/// used where a caller has decided "not free" itself): `r = √(A² + B²)`, `d` and
/// `in_range` from [`trig_decide`]; `None` when out of range and `approx` is off.
#[inline(always)]
pub(crate) fn regular_roots(
    a: f64,
    b: f64,
    c: f64,
    r: f64,
    d: f64,
    in_range: bool,
    approx: bool,
) -> Option<TrigRoots> {
    if !in_range && !approx {
        return None;
    }
    let (roots, sin_h) = trig_roots_of(a, b, c, r);
    Some(TrigRoots {
        roots,
        free: false,
        clamped: !in_range,
        err: root_error(r, sin_h, d),
    })
}

/// The roots `[φ + h, φ − h]` of `A cos θ + B sin θ = C` given `R = √(A² + B²)`
/// (`cos h = C/R` clamped to [−1, 1]), and `sin h`: the arithmetic of
/// [`trig_solve`]'s regular case, shared with the four-pose kernels.
#[inline(always)]
pub(crate) fn trig_roots_of(a: f64, b: f64, c: f64, r: f64) -> ([Cs; 2], f64) {
    let inv_r = 1.0 / r;
    let x = (c * inv_r).clamp(-1.0, 1.0);
    let phi = Cs {
        c: a * inv_r,
        s: b * inv_r,
    };
    let half = Cs {
        c: x,
        s: ((1.0 - x) * (1.0 + x)).sqrt(),
    };
    ([phi.add(half), phi.sub(half)], half.s)
}

/// The roots `[φ + h, φ − h]` of `A cos θ + B sin θ = C` as [`trig_roots_of`], but
/// with `sin h` supplied by the caller from a better-conditioned quantity (near the
/// double root `|C| ≈ R`, `√(1 − (C/R)²)` has the error `ε/sin h`); the pair
/// `(C/R, sin h)` is normalised.
#[inline(always)]
pub(crate) fn trig_roots_with_sin(a: f64, b: f64, c: f64, r: f64, sin_h: f64) -> [Cs; 2] {
    let inv_r = 1.0 / r;
    let x = (c * inv_r).clamp(-1.0, 1.0);
    let phi = Cs {
        c: a * inv_r,
        s: b * inv_r,
    };
    let k = 1.0 / (x * x + sin_h * sin_h).sqrt();
    let half = Cs {
        c: x * k,
        s: sin_h * k,
    };
    [phi.add(half), phi.sub(half)]
}

/// Evaluates `F(θ) = p0 + p1 cos θ + q1 sin θ + p2 cos 2θ + q2 sin 2θ` and `F'(θ)`.
fn trig2_eval(p: &[f64; 5], t: f64) -> (f64, f64) {
    let (s, c) = t.sin_cos();
    let (s2, c2) = (2.0 * t).sin_cos();
    let v = p[0] + p[1] * c + p[2] * s + p[3] * c2 + p[4] * s2;
    let dv = -p[1] * s + p[2] * c - 2.0 * p[3] * s2 + 2.0 * p[4] * c2;
    (v, dv)
}

/// Iteration bound of the companion matrices' Schur decomposition (a 4×4 converges
/// in a few dozen implicit-shift sweeps; 1000 only bounds the loop).
const SCHUR_MAX_ITER: usize = 1000;

/// Real roots of a degree-2 trigonometric polynomial `[p0, p1, q1, p2, q2]` (see
/// [`trig2_eval`]), sorted in (−π, π], with a double-root flag. With `z = e^{iθ}`,
/// `2 z² F(θ)` is the degree-4 polynomial with coefficients
/// `(p2 − i q2, p1 − i q1, 2 p0, p1 + i q1, p2 + i q2)` (highest first); its roots on
/// the unit circle are the real θ. Roots come from the complex companion matrix's
/// eigenvalues, then Newton on F refines each.
pub(crate) fn trig_quadratic_roots(p: &[f64; 5], mag: f64) -> [Option<(f64, bool)>; 4] {
    let coeffs = [
        Complex::new(p[3], -p[4]),
        Complex::new(p[1], -p[2]),
        Complex::new(2.0 * p[0], 0.0),
        Complex::new(p[1], p[2]),
        Complex::new(p[3], p[4]),
    ];
    let norm = p.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let mut out = [None; 4];
    if norm == 0.0 || !norm.is_finite() {
        return out;
    }
    // Drop vanishing leading coefficients (degree < 4 in z: roots at 0 / ∞ are not
    // on the unit circle, but the remaining ones are found from a smaller companion).
    let mut lead = 0;
    while lead < 4 && coeffs[lead].norm() <= 1e-14 * norm {
        lead += 1;
    }
    let deg = 4 - lead;
    let mut zs = [Complex::new(f64::NAN, 0.0); 4];
    if deg == 0 {
        return out;
    }
    let c0 = coeffs[lead];
    let mut comp = Matrix4::<Complex<f64>>::zeros();
    for k in 0..deg {
        comp[(0, k)] = -coeffs[lead + 1 + k] / c0;
    }
    for k in 1..deg {
        comp[(k, k - 1)] = Complex::new(1.0, 0.0);
    }
    // Bounded Schur iterations (nalgebra's `schur()` iterates without a bound): a
    // companion matrix that does not converge gives no roots (the pose's slots of
    // this case stay empty) instead of a hang. Same ε as `schur()`, so converged
    // results are unchanged.
    if deg == 4 {
        if let Some(ev) = comp
            .try_schur(f64::EPSILON, SCHUR_MAX_ITER)
            .and_then(|s| s.eigenvalues())
        {
            zs.copy_from_slice(ev.as_slice());
        }
    } else {
        // Smaller companion: the leading deg×deg block (dynamic size, rare path).
        let sub = comp.view((0, 0), (deg, deg)).clone_owned();
        if let Some(ev) = sub
            .try_schur(f64::EPSILON, SCHUR_MAX_ITER)
            .and_then(|s| s.eigenvalues())
        {
            for (z, e) in zs.iter_mut().zip(ev.iter()) {
                *z = *e;
            }
        }
    }
    let mut roots: [(f64, bool); 4] = [(0.0, false); 4];
    let mut n = 0;
    for z in zs {
        let off_circle = (z.norm() - 1.0).abs();
        if !off_circle.is_finite() || off_circle > 1e-4 {
            continue;
        }
        let mut t = z.im.atan2(z.re);
        for _ in 0..6 {
            let (v, dv) = trig2_eval(p, t);
            if dv.abs() <= 1e-300 {
                break;
            }
            let step = v / dv;
            t -= step.clamp(-0.1, 0.1);
            if step.abs() < 1e-15 {
                break;
            }
        }
        let (v, dv) = trig2_eval(p, t);
        if v.abs() > 1e-9 * norm.max(mag * 1e-12) {
            continue;
        }
        let double = dv.abs() < 1e-7 * norm;
        let t = wrap(t);
        // Merge roots that converged to the same point.
        if roots[..n].iter().any(|(u, _)| (wrap(u - t)).abs() < 1e-9) {
            continue;
        }
        if n < 4 {
            roots[n] = (t, double);
            n += 1;
        }
    }
    roots[..n].sort_by(|a, b| a.0.total_cmp(&b.0));
    for k in 0..n {
        out[k] = Some(roots[k]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Issue 16 §1c: an equation read from the pose (δ = rounding) with R = 1e-9 is
    /// well determined (its root error is ~1e-5 rad, hand derivation: δ/R with
    /// δ = 64 ε): its roots are computed, not a representative (the old fixed 1e-8
    /// called it free). The same equation with coefficients uncertain by 1e-8 from
    /// upstream fixes nothing (free), and a free equation holds exactly when
    /// |C| ≤ R + max(δ, REACH_TOL).
    #[test]
    fn trig_solve_decides_by_the_coefficients_uncertainty() {
        let fb = Cs::of(0.3);
        let (a, b, c) = (6e-10, 8e-10, 5e-10);
        let t = trig_solve(a, b, c, 1.0, 0.0, fb, false).unwrap();
        assert!(!t.free);
        for r in t.roots {
            assert!((a * r.c + b * r.s - c).abs() < 1e-24);
        }
        let bound = ROUNDING / 1e-9;
        assert!(t.err > bound && t.err < 3.0 * bound, "err {}", t.err);
        let t = trig_solve(a, b, c, 1.0, 1e-8, fb, false).unwrap();
        assert!(t.free && t.roots == [fb, fb]);
        // Holds up to R + δ = 1.1e-8.
        assert!(trig_solve(a, b, 1.05e-8, 1.0, 1e-8, fb, false).is_some());
        assert!(trig_solve(a, b, 1.15e-8, 1.0, 1e-8, fb, false).is_none());
        // The double-root zone: |C| within δ of R: the error is √(2δ/R)-bounded.
        let t = trig_solve(1.0, 0.0, 1.0 - 1e-12, 1.0, 1e-12, fb, false).unwrap();
        assert!(t.err <= 1e-12 + (2.0f64 * (1e-12 + ROUNDING)).sqrt() * 1.0000001);
    }

    #[test]
    fn trig_solve_roots_satisfy_the_equation() {
        for (a, b, c) in [
            (1.0, 2.0, 0.5),
            (-3.0, 0.5, 2.0),
            (0.0, 1.0, -1.0),
            (2.0, 0.0, 2.0),
        ] {
            let r = trig_solve(a, b, c, 1.0, 0.0, Cs::of(0.0), false).unwrap();
            for t in r.roots {
                assert!((a * t.c + b * t.s - c).abs() < 1e-14, "{a} {b} {c}");
                assert!((t.c * t.c + t.s * t.s - 1.0).abs() < 1e-15);
            }
        }
        assert!(trig_solve(1.0, 1.0, 2.0, 1.0, 0.0, Cs::of(0.0), false).is_none());
        let clamped = trig_solve(1.0, 1.0, 2.0, 1.0, 0.0, Cs::of(0.0), true).unwrap();
        assert!(clamped.clamped && !clamped.free);
        let free = trig_solve(0.0, 1e-12, 0.0, 1.0, 0.0, Cs::of(0.3), false).unwrap();
        assert!(free.free && free.roots[0] == Cs::of(0.3));
    }

    #[test]
    fn between_and_angle_arithmetic() {
        let t = Cs::between(1.0, 0.0, 0.0, 2.0, 1e-12).unwrap();
        assert!(t.c.abs() < 1e-16 && (t.s - 1.0).abs() < 1e-16);
        let (a, b) = (Cs::of(0.3), Cs::of(-1.1));
        let s = a.add(b);
        assert!((s.c - (-0.8f64).cos()).abs() < 1e-15 && (s.s - (-0.8f64).sin()).abs() < 1e-15);
        let d = a.sub(b);
        assert!((d.s - 1.4f64.sin()).abs() < 1e-15);
        assert!(Cs::between(0.0, 0.0, 1.0, 0.0, 1e-12).is_none());
        assert!(Cs::unit(3.0, 4.0, 0.0) == Some(Cs { c: 0.6, s: 0.8 }));
    }
}
