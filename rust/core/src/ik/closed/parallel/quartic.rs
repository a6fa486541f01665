//! θ1 and θ5 of the three-parallel-axes closed form when a5 ≠ 0: θ1 from a degree-2
//! trigonometric polynomial (a quartic in `e^{iθ1}`), each root with one θ5.
//!
//! With `X(θ1)`, `Y(θ1)` the affine forms of (A) and (H) in the `parallel` module docs
//! (`cos θ5 = X`, `sin θ5 = Y`), `F = X² + Y² − 1 = 0` is the equation for θ1.

//!
//! # Near the UR wrist continuum
//! Where axis 6 can be parallel to axes 2–4 (θ5 = 0 with `sin(α4 + α5) = 0`, every UR
//! wrist), the pose puts `n(θ1) ∥ w` at θ5 = 0: X is stationary there (X = 1 is its
//! maximum) and the two θ1 roots of the two wrist flips (θ5 = ±δ) are O(δ) apart. F
//! computes `X² − 1 ≈ −θ5²` from X ≈ 1 with an absolute error ε, so the pair's roots
//! carry ε/δ (≈ 1e-8 at δ = 1e-8, where sin θ5 = Y(θ1) is then all error), and below
//! δ ≈ 1e-8 they turn into a complex pair (no slot). The same function scaled,
//! `G = sα4² F = sα4² Y² − (|ν_xy|² − t²)` with `ν = R'ᵀ n` (axis 2 in frame 6) and
//! `t = cα5 sα4 X + sα5 cα4` (the rotation invariant of `parallel::pairs`: `|ν_xy|² =
//! sα4² sin²θ5 + t²`), is computed from first-order quantities: every term is O(δ²)
//! with an error O(εδ) there, so its roots are exact to ε. Roots of F with
//! `|sin θ5| ≤ NEAR_Y`, and critical points of F where `|F|` is within the roots'
//! acceptance (a double root lost to rounding), seed a local quadratic model of G at
//! its critical point θc: the pair `θc ± √(−2 G(θc)/G''(θc))`, each polished by Newton
//! on G, or the double root θc itself where `G(θc)` is within its rounding of 0.
//!
//! # Small θ5 (`|sin θ5| ≤ NEWTON_Y`, outside the near pairs above)
//! G ≡ sα4² F for every θ1 (with `ν_z = n·w = c23 (cα4 cα5 − sα4 sα5 X)`, `|ν_xy|² =
//! 1 − ν_z²` and `ν_z² + t² = cα4² + sα4² X²`), so both have the same roots; they differ
//! in rounding. Near the pair of a wrist flip (θ5 = ±δ, θ1 roots `θc ± h`, `h ∝ δ`),
//! `|F'| ≈ |F''| h` while F's rounding stays `ε |p|`: F's root carries `ε |p| /
//! (|F''| h)` — 5e-10 rad at δ = 3e-5 on the harness arm, which θ6 (error `/δ`) and the
//! planar joints cannot absorb. G's rounding there is `O(ε δ)` and `|G'| = O(δ)`, so
//! its root is exact to `O(ε)`. F's root is far inside the basin of G's root (its
//! error over h is `ε |p| / (|F''| h²)`, below 1e-5 for δ ≥ NEAR_Y), so a few Newton
//! steps on G from it converge quadratically; each step is kept only when it is
//! shorter than a quarter of the distance to the pair's centre (`|Y / Y'|`, Y ≈ 0
//! there) and does not increase |G|, so no root can jump to its twin. The crossover
//! at NEAR_Y is where the quadratic model takes over (below it F's pair can merge
//! into a complex pair); above NEWTON_Y F's own error (`≲ 1e-12·|p|`) is below what
//! the downstream joints need, and ordinary poses are left untouched. A simple root
//! of F that merely has `|sin θ5| ≤ NEAR_Y` (no critical point of G within reach:
//! Newton on G' from it does not converge) is not a pair's centre; it is refined
//! here too (before, its quadratic model replaced it by two spurious roots and the
//! pose could come back UNREACHABLE).

use super::{Pair, ParallelArm};
use crate::ik::angles::{trig_quadratic_roots, Cs, ROUNDING};
use crate::ik::wrap::wrap;
use nalgebra::{Matrix3, Vector3};

/// Roots of F with `|Y| = |sin θ5|` at most this are refined on G (module docs).
const NEAR_Y: f64 = 1e-5;
/// `1 − |X|` below which X's range reaches a root with `|sin θ5| ≤ NEAR_Y`
/// (`NEAR_Y²/2` = 5e-11, with room for X's rounding).
const NEAR_X: f64 = 1e-9;
/// Critical points of F with `|F|` at most this (relative to F's coefficients, the
/// acceptance of `trig_quadratic_roots`) may be double roots lost to rounding.
const DOUBLE_F: f64 = 1e-9;
/// Seeds whose critical points of G are closer than this are one pair.
const SAME_PAIR: f64 = 1e-6;
/// A Newton step on G' at most this: the seed's critical point is found (a pair's
/// centre, quadratic convergence from ~h ≤ 1e-5 makes the last steps ≲ 1e-10).
const CENTRE_STEP: f64 = 1e-9;
/// Roots of F with `|sin θ5|` up to this (and not a near pair's) are refined by Newton on G
/// (module docs, "Small θ5").
const NEWTON_Y: f64 = 1e-2;
/// `1 − |X|` below which X's range reaches a root with `|sin θ5| ≤ NEWTON_Y`
/// (`NEWTON_Y²/2` = 5e-5, with room for X's rounding).
const NEWTON_X: f64 = 1e-4;
/// Newton steps on G from a root of F.
const NEWTON_STEPS: usize = 3;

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
        rp: &Matrix3<f64>,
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
        let mut errs = [f64::NAN; 4];
        self.refine_near_wrist(rp, &x, &y, &p, norm, &mut roots, &mut errs);
        self.newton_small_wrist(rp, &x, &y, &mut roots, &mut errs);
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
            // θ1's error: from G where refined, else from F (its rounding, or the
            // residual the root was accepted with where larger); sin θ5 = Y(θ1)
            // inherits |Y'|·ε1.
            let t1_err = if errs[k].is_nan() {
                let (f, f1, f2) = trig2_derivs(&p, t1);
                root_error((ROUNDING * norm).max(f.abs()), f1, f2)
            } else {
                errs[k]
            };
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

    /// `G = sα4² Y² − (|ν_xy|² − t²)` (= sα4² F, from first-order quantities: module
    /// docs), `G'`, `G''` at θ1 = `t`, and G's rounding bound there.
    fn g_derivs(
        &self,
        rp: &Matrix3<f64>,
        x: &[f64; 3],
        y: &[f64; 3],
        t: Cs,
    ) -> (f64, f64, f64, f64) {
        let (ca, sa) = (&self.ca, &self.sa);
        let s4 = sa[4] * sa[4];
        let (yv, y1, y2) = affine(y, t);
        let (xv, x1, x2) = affine(x, t);
        let k = ca[5] * sa[4];
        let (tv, t1, t2) = (k * xv + sa[5] * ca[4], k * x1, k * x2);
        // ν, ν', ν'' (xy only) from n = (sα1 s, −sα1 c, cα1) and its derivatives.
        let nu = rp.tr_mul(&Vector3::new(sa[1] * t.s, -sa[1] * t.c, ca[1]));
        let nu1 = rp.tr_mul(&Vector3::new(sa[1] * t.c, sa[1] * t.s, 0.0));
        let nu2 = rp.tr_mul(&Vector3::new(-sa[1] * t.s, sa[1] * t.c, 0.0));
        let nn = nu.x * nu.x + nu.y * nu.y;
        let g = s4 * yv * yv - nn + tv * tv;
        let g1 = 2.0 * (s4 * yv * y1 - (nu.x * nu1.x + nu.y * nu1.y) + tv * t1);
        let g2 = 2.0
            * (s4 * (y1 * y1 + yv * y2)
                - (nu1.x * nu1.x + nu1.y * nu1.y + nu.x * nu2.x + nu.y * nu2.y)
                + t1 * t1
                + tv * t2);
        let ymag = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let xmag = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let dg = ROUNDING * (s4 * yv.abs() * ymag + nn.sqrt() + tv.abs() * (1.0 + xmag))
            + ROUNDING * ROUNDING;
        (g, g1, g2, dg)
    }

    /// Refines by Newton on G the roots of F with `|sin θ5| ≤ NEWTON_Y` (module docs,
    /// "Small θ5"), setting their error bounds `errs[k]`; the roots of near pairs
    /// (`errs[k]` not NaN, from `refine_near_wrist`) and ordinary poses (X's range far
    /// from ±1) are left untouched. Roots stay sorted ascending.
    fn newton_small_wrist(
        &self,
        rp: &Matrix3<f64>,
        x: &[f64; 3],
        y: &[f64; 3],
        roots: &mut [Option<(f64, bool)>; 4],
        errs: &mut [f64; 4],
    ) {
        let r = x[1].hypot(x[2]);
        if 1.0 - (x[0] + r).max(r - x[0]) > NEWTON_X {
            return;
        }
        let mut moved = false;
        for (k, root) in roots.iter_mut().enumerate() {
            let Some((t0, double)) = *root else { continue };
            if !errs[k].is_nan() {
                continue;
            }
            let (yv, y1, _) = affine(y, Cs::of(t0));
            if yv.abs() > NEWTON_Y {
                continue;
            }
            // Steps shorter than a quarter of the distance to the pair's centre.
            let limit = 0.25 * (yv / y1).abs();
            let mut t = t0;
            let (mut g, mut g1, mut g2, mut dg) = self.g_derivs(rp, x, y, Cs::of(t));
            for _ in 0..NEWTON_STEPS {
                let step = g / g1;
                if step.is_nan() || step.abs() > limit || step == 0.0 {
                    break;
                }
                let tn = t - step;
                let next = self.g_derivs(rp, x, y, Cs::of(tn));
                if next.0.abs() > g.abs() {
                    break;
                }
                t = tn;
                (g, g1, g2, dg) = next;
            }
            *root = Some((wrap(t), double));
            errs[k] = root_error(dg.max(g.abs()), g1, g2).min(1.0);
            moved = true;
        }
        if moved {
            // A step may cross ±π: restore the ascending order (with the errors).
            let mut list = [(f64::INFINITY, f64::NAN, false); 4];
            let mut n = 0;
            for (k, root) in roots.iter().enumerate() {
                if let Some((t, dbl)) = root {
                    list[n] = (*t, errs[k], *dbl);
                    n += 1;
                }
            }
            list[..n].sort_by(|a, b| a.0.total_cmp(&b.0));
            for (k, (t, e, dbl)) in list[..n].iter().enumerate() {
                roots[k] = Some((*t, *dbl));
                errs[k] = *e;
            }
        }
    }

    /// Replaces the roots of F near the UR wrist continuum (`|sin θ5| ≤ NEAR_Y`) by
    /// those of G, adding double roots rounding turned into a complex pair (module
    /// docs); `errs[k]` is then root k's error bound (NaN where F's root stays).
    /// Roots stay sorted ascending; ordinary poses (no seed) are left untouched.
    #[allow(clippy::too_many_arguments)]
    fn refine_near_wrist(
        &self,
        rp: &Matrix3<f64>,
        x: &[f64; 3],
        y: &[f64; 3],
        p: &[f64; 5],
        norm: f64,
        roots: &mut [Option<(f64, bool)>; 4],
        errs: &mut [f64; 4],
    ) {
        // A root with |sin θ5| ≤ NEAR_Y has |X| ≥ 1 − NEAR_Y²/2: where X's range
        // `x0 ± √(x1² + x2²)` stays farther from ±1 (every ordinary pose), no seed exists.
        let r = x[1].hypot(x[2]);
        if 1.0 - (x[0] + r).max(r - x[0]) > NEAR_X {
            return;
        }
        let near = |t: f64| affine(y, Cs::of(t)).0.abs() <= NEAR_Y;
        let mut seeds = [0.0; 8];
        let mut ns = 0;
        for (t, _) in roots.iter().flatten() {
            if near(*t) {
                seeds[ns] = *t;
                ns += 1;
            }
        }
        // Critical points of F near zero (a double root, or one lost to rounding):
        // only where fewer than four roots came back.
        if roots.iter().flatten().count() < 4 {
            let dp = [0.0, p[2], -p[1], 2.0 * p[4], -2.0 * p[3]];
            for (t, _) in trig_quadratic_roots(&dp, 1.0).iter().flatten() {
                let (f, _, _) = trig2_derivs(p, Cs::of(*t));
                if f.abs() <= DOUBLE_F * norm && near(*t) && ns < seeds.len() {
                    seeds[ns] = *t;
                    ns += 1;
                }
            }
        }
        if ns == 0 {
            return;
        }
        // Critical points of G from the seeds (Newton on G'), one per pair. A seed
        // whose Newton does not converge is a simple root of F that merely has a small
        // sin θ5 (no critical point of G near it): it stays F's root (refined by
        // `newton_small_wrist`), not a pair's centre.
        let mut centres = [0.0; 8];
        let mut nc = 0;
        for &s0 in &seeds[..ns] {
            let mut t = s0;
            let mut converged = false;
            for _ in 0..4 {
                let (_, g1, g2, _) = self.g_derivs(rp, x, y, Cs::of(t));
                let step = g1 / g2;
                if !step.is_finite() || step.abs() > 1e-3 {
                    break;
                }
                t -= step;
                converged |= step.abs() <= CENTRE_STEP;
            }
            if !converged {
                continue;
            }
            if nc < centres.len() && centres[..nc].iter().all(|c| wrap(c - t).abs() > SAME_PAIR) {
                centres[nc] = t;
                nc += 1;
            }
        }
        // The new root list: each pair's roots, then F's roots away from every pair —
        // farther than 1e-4 from its centre and than h/2 from each of its roots (the
        // pair's roots are 2h apart, and h can exceed 1e-4: F's copy of a pair root
        // kept beside G's took a slot, and the fifth root, q's, was dropped).
        let mut list = [(0.0, f64::NAN, false); 8];
        let mut halves = [0.0; 8];
        let mut n = 0;
        for &c in &centres[..nc] {
            let (g, _, g2, dg) = self.g_derivs(rp, x, y, Cs::of(c));
            let h2 = -2.0 * g / g2;
            if h2.is_nan() || h2 <= 0.0 {
                // No real pair: the continuum itself (G within its rounding of 0), or
                // out of reach.
                if g.abs() <= 4.0 * dg && n < list.len() {
                    list[n] = (wrap(c), (2.0 * dg / g2.abs()).sqrt().min(1.0), true);
                    n += 1;
                }
                continue;
            }
            let h = h2.sqrt();
            for sign in [-1.0, 1.0] {
                let mut t = c + sign * h;
                let mut err = (2.0 * dg / g2.abs()).sqrt().min(1.0);
                for _ in 0..3 {
                    let (gv, g1, g2v, dgv) = self.g_derivs(rp, x, y, Cs::of(t));
                    let step = gv / g1;
                    err = root_error(dgv, g1, g2v).min(1.0);
                    if !step.is_finite() || step.abs() > 0.5 * h {
                        break;
                    }
                    t -= step;
                }
                if n < list.len() {
                    list[n] = (wrap(t), err, false);
                    halves[n] = 0.5 * h;
                    n += 1;
                }
            }
        }
        let paired = n;
        for (t, _) in roots.iter().flatten() {
            let off_centres = centres[..nc].iter().all(|c| wrap(c - t).abs() > 1e-4);
            let off_roots = (0..paired).all(|k| wrap(list[k].0 - t).abs() > halves[k]);
            if off_centres && off_roots && n < list.len() {
                list[n] = (*t, f64::NAN, false);
                n += 1;
            }
        }
        let list = &mut list[..n];
        list.sort_by(|a, b| a.0.total_cmp(&b.0));
        *roots = [None; 4];
        *errs = [f64::NAN; 4];
        for (k, (t, e, double)) in list.iter().take(4).enumerate() {
            roots[k] = Some((*t, *double));
            errs[k] = *e;
        }
    }
}
