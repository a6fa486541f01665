//! θ1 and θ5 of the three-parallel-axes closed form when a5 ≠ 0: θ1 from a degree-2
//! trigonometric polynomial (a quartic in `e^{iθ1}`), each root with one θ5.
//!
//! With `X(θ1)`, `Y(θ1)` the affine forms of (A) and (H) in the `parallel` module docs
//! (`cos θ5 = X`, `sin θ5 = Y`), `F = X² + Y² − 1 = 0` is the equation for θ1.

use super::{Pair, ParallelArm};
use crate::ik::angles::{trig_quadratic_roots, Cs, ROUNDING};
use nalgebra::Vector3;

/// `[c, cos θ, sin θ]` form `f0 + f1 cos θ + f2 sin θ` and its two derivatives.
#[inline]
fn affine(f: &[f64; 3], t: Cs) -> (f64, f64, f64) {
    let v = f[0] + f[1] * t.c + f[2] * t.s;
    (v, -f[1] * t.s + f[2] * t.c, f[0] - v)
}

/// `F(θ)`, `F'(θ)`, `F''(θ)` of `p0 + p1 cos θ + p2 sin θ + p3 cos 2θ + p4 sin 2θ`.
fn trig2_derivs(p: &[f64; 5], t: Cs) -> (f64, f64, f64) {
    let (c, s) = (t.c, t.s);
    let (c2, s2) = (c * c - s * s, 2.0 * s * c);
    let f = p[0] + p[1] * c + p[2] * s + p[3] * c2 + p[4] * s2;
    let f1 = -p[1] * s + p[2] * c - 2.0 * p[3] * s2 + 2.0 * p[4] * c2;
    let f2 = -p[1] * c - p[2] * s - 4.0 * p[3] * c2 - 4.0 * p[4] * s2;
    (f, f1, f2)
}

/// The error bound of a root of a function with rounding `df`, slope `f1` and
/// curvature `f2` there: `df/|f1|`, at most `√(2 df/|f2|)` (the double-root zone).
fn root_error(df: f64, f1: f64, f2: f64) -> f64 {
    let e = (df / f1.abs()).min((2.0 * df / f2.abs()).sqrt());
    if e.is_finite() {
        e
    } else {
        1.0
    }
}

impl ParallelArm {
    /// The (θ1, θ5) pairs of an a5 ≠ 0 arm, by θ1 root sorted ascending in (−π, π]
    /// (`w` axis 6, `o` the wrist point, both in frame 0'). With `approx` and no
    /// real root, the θ1 where `|F|` is locally smallest stand in (clamped).
    #[inline(always)]
    pub(super) fn quartic_pairs(
        &self,
        w: &Vector3<f64>,
        o: &Vector3<f64>,
        approx: bool,
    ) -> [Option<Pair>; 4] {
        let (ca, sa, a) = (&self.ca, &self.sa, &self.a);
        let c23 = self.c23;
        let sa45 = sa[4] * sa[5];
        let mut out = [None; 4];
        // cos θ5 = X(θ1), sin θ5 = Y(θ1) as [const, cos θ1, sin θ1] forms.
        let x = [
            (ca[4] * ca[5] - c23 * ca[1] * w.z) / sa45,
            c23 * sa[1] * w.y / sa45,
            -c23 * sa[1] * w.x / sa45,
        ];
        let ka = c23 * a[5] * sa[4];
        let y = [
            (ca[1] * o.z - self.k0) / ka,
            -sa[1] * o.y / ka,
            sa[1] * o.x / ka,
        ];
        // X² + Y² − 1 = p0 + p1 cos + p2 sin + p3 cos 2θ + p4 sin 2θ.
        let mut p = [-1.0, 0.0, 0.0, 0.0, 0.0];
        for [al, be, ga] in [x, y] {
            p[0] += al * al + 0.5 * (be * be + ga * ga);
            p[1] += 2.0 * al * be;
            p[2] += 2.0 * al * ga;
            p[3] += 0.5 * (be * be - ga * ga);
            p[4] += be * ga;
        }
        let mut roots = trig_quadratic_roots(&p, 1.0);
        let norm = p.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let mut clamped = false;
        if approx && roots[0].is_none() {
            // No real root: X² + Y² − 1 keeps one sign. Take the θ1 where |F| is
            // locally smallest (critical points with F·F'' > 0), then θ5 from the
            // direction of (X, Y): the nearest configurations to refine.
            let dp = [0.0, p[2], -p[1], 2.0 * p[4], -2.0 * p[3]];
            let crit = trig_quadratic_roots(&dp, 1.0);
            roots = [None; 4];
            let mut n = 0;
            for (t, _) in crit.iter().flatten() {
                let (s, c) = t.sin_cos();
                let (s2, c2) = (2.0 * t).sin_cos();
                let f = p[0] + p[1] * c + p[2] * s + p[3] * c2 + p[4] * s2;
                let f2 = -p[1] * c - p[2] * s - 4.0 * p[3] * c2 - 4.0 * p[4] * s2;
                if f * f2 > 0.0 {
                    roots[n] = Some((*t, false));
                    n += 1;
                }
            }
            clamped = true;
        }
        let ymag = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (k, (th1, _double)) in roots.iter().flatten().enumerate() {
            let t1 = Cs::of(*th1);
            let cos5 = x[0] + x[1] * t1.c + x[2] * t1.s;
            let (sin5, dsin5, _) = affine(&y, t1);
            // θ1's error from F's (its rounding, or the residual the root was
            // accepted with where larger); sin θ5 = Y(θ1) inherits |Y'|·ε1.
            let (f, f1, f2) = trig2_derivs(&p, t1);
            let t1_err = root_error((ROUNDING * norm).max(f.abs()), f1, f2);
            out[k] = Some(Pair {
                t1,
                t5: Cs::unit(cos5, sin5, 0.0).unwrap_or(Cs { c: 1.0, s: 0.0 }),
                free: false,
                clamped,
                t1_err,
                s5_err: dsin5.abs() * t1_err + ROUNDING * ymag,
            });
        }
        out
    }
}
