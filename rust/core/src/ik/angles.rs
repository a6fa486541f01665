//! Angles as (cos, sin) pairs, the trigonometric equations of the closed-form
//! solvers, and the dispatch that runs a closed form compiled for AVX2.
//!
//! The closed forms carry every angle as the (cos, sin) pair of the equation that
//! fixes it (for a root of `A cos θ + B sin θ = C`: `cos(φ ± h)`, `sin(φ ± h)` from
//! `A/R`, `B/R`, `C/R` and `√(1 − (C/R)²)`; for the angle between two directions:
//! their dot and cross products), so they call no trigonometric function and take
//! every angle with one lane-wise atan2 at the end.

use super::{finish_lanes, flange_target, read_row, IkOptions, LaneCandidates, SlotsMut, Status};
use crate::frame::Frame;
use crate::robot::{Joints, Robot};
use crate::trig;
use nalgebra::{Complex, Matrix4};

/// A trigonometric equation whose `|C/R|` exceeds 1 by more than this has no root.
pub(crate) const REACH_TOL: f64 = 1e-9;
/// A joint is free (a continuum of solutions: take the representative) when the
/// quantity that fixes it is below this (relative): there the direction that would fix
/// it carries no information, and any value leaves a pose error ≲ 1e-10·L.
pub const FREE_TOL: f64 = 1e-10;
/// `A cos θ + B sin θ = C` with `√(A² + B²)` below this (relative to the terms'
/// magnitude) fixes no θ: at a singular configuration A and B are rounding noise.
pub(crate) const FREE_EQUATION: f64 = 1e-8;

/// An angle as its cosine and sine.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Cs {
    pub c: f64,
    pub s: f64,
}

impl Cs {
    /// The pair of angle `t`.
    #[inline(always)]
    pub fn of(t: f64) -> Self {
        let (s, c) = trig::sin_cos(t);
        Self { c, s }
    }
    /// The direction of `(x, y)`, or `None` when `|(x, y)| ≤ tol`.
    #[inline(always)]
    pub fn unit(x: f64, y: f64, tol: f64) -> Option<Self> {
        let (t, ok) = Self::unit_lane(x, y, tol);
        ok.then_some(t)
    }
    /// [`Cs::unit`] without the branch: the direction (meaningless when not ok) and
    /// whether `|(x, y)| > tol`.
    #[inline(always)]
    pub fn unit_lane(x: f64, y: f64, tol: f64) -> (Self, bool) {
        let m = (x * x + y * y).sqrt();
        (Self { c: x / m, s: y / m }, m > tol)
    }
    /// The angle `atan2(y, x)` of `(x, y)` and its pair, without a trigonometric call
    /// for the pair; `(0, (1, 0))` for the zero vector (as `atan2(0, 0) = 0`).
    #[inline(always)]
    pub fn polar(x: f64, y: f64) -> (f64, Self) {
        let (t, ok) = Self::unit_lane(x, y, 0.0);
        (
            trig::atan2(y, x),
            if ok { t } else { Self { c: 1.0, s: 0.0 } },
        )
    }
    /// The angle that turns direction `(ax, ay)` into `(bx, by)`, or `None` when one of
    /// them is (numerically) zero relative to `tol`.
    #[inline(always)]
    pub fn between(ax: f64, ay: f64, bx: f64, by: f64, tol: f64) -> Option<Self> {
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
    pub fn between_lane(ax: f64, ay: f64, bx: f64, by: f64, tol: f64) -> (Self, bool) {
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
    pub fn add(self, o: Self) -> Self {
        Self {
            c: self.c * o.c - self.s * o.s,
            s: self.s * o.c + self.c * o.s,
        }
    }
    /// The angle difference `self − o`.
    #[inline(always)]
    pub fn sub(self, o: Self) -> Self {
        Self {
            c: self.c * o.c + self.s * o.s,
            s: self.s * o.c - self.c * o.s,
        }
    }
    /// `±self` for `sign = ±1`.
    #[inline(always)]
    pub fn times(self, sign: f64) -> Self {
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
pub(crate) struct Roots {
    /// `[φ + h, φ − h]` with `(cos φ, sin φ) = (A, B)/R`, `cos h = C/R`, `h ∈ [0, π]`:
    /// branch bit 0 is the `+` root.
    pub roots: [Cs; 2],
    /// The equation fixes no θ: both roots are the representative.
    pub free: bool,
    /// `|C/R| > 1`: clamped to the nearest boundary (approximate mode only).
    pub clamped: bool,
}

/// Solves `A cos θ + B sin θ = C`; `None` when out of range and `approx` is off.
/// `mag` is the magnitude of the terms (for the zero tests); `fallback` is the
/// representative when the equation fixes no θ.
#[inline]
pub(crate) fn trig_solve(
    a: f64,
    b: f64,
    c: f64,
    mag: f64,
    fallback: Cs,
    approx: bool,
) -> Option<Roots> {
    let r = (a * a + b * b).sqrt();
    if r <= FREE_EQUATION * mag {
        // (≈ 0)·cos + (≈ 0)·sin = C: every θ (up to an error ≤ 2R that the polish
        // removes) or none. In approximate mode any θ is as near as any other.
        let holds = c.abs() <= r * (1.0 + REACH_TOL) + 1e-9 * mag;
        return (holds || approx).then_some(Roots {
            roots: [fallback, fallback],
            free: true,
            clamped: !holds,
        });
    }
    let (roots, clamped) = trig_roots_of(a, b, c, r);
    if clamped && !approx {
        return None;
    }
    Some(Roots {
        roots,
        free: false,
        clamped,
    })
}

/// The roots `[φ + h, φ − h]` of `A cos θ + B sin θ = C` given `R = √(A² + B²)`
/// (`cos h = C/R` clamped to [−1, 1]), and whether `|C/R|` exceeded `1 + REACH_TOL`:
/// the arithmetic of [`trig_solve`]'s regular case, shared with the four-pose
/// kernels.
#[inline(always)]
pub(crate) fn trig_roots_of(a: f64, b: f64, c: f64, r: f64) -> ([Cs; 2], bool) {
    let inv_r = 1.0 / r;
    let x = c * inv_r;
    let clamped = x.abs() > 1.0 + REACH_TOL;
    let x = x.clamp(-1.0, 1.0);
    let phi = Cs {
        c: a * inv_r,
        s: b * inv_r,
    };
    let half = Cs {
        c: x,
        s: ((1.0 - x) * (1.0 + x)).sqrt(),
    };
    ([phi.add(half), phi.sub(half)], clamped)
}

/// A closed-form solver whose per-pose solve can be compiled for AVX2: `solve_impl`
/// must be `#[inline(always)]` so that [`solve_dispatch`] compiles it twice.
pub(crate) trait ClosedForm {
    /// All candidates for the world pose `target` (`flange` = base and tool removed),
    /// lane = slot, each with its FK residual and Jacobian determinant, into `out`
    /// (which starts as [`LaneCandidates::none`]; filled in place, as returning the
    /// 536-byte record by value cost a copy per pose).
    fn solve_impl(
        &self,
        robot: &Robot,
        target: &Frame,
        flange: &Frame,
        q_ref: Option<&Joints>,
        approx: bool,
        out: &mut LaneCandidates,
    );
}

/// One pose as the closed forms take it: a world pose of the tool, or an input row
/// (row-major 4×4) still to be read and validated.
#[derive(Debug, Clone, Copy)]
pub(crate) enum PoseIn<'a> {
    /// A validated world pose of the tool.
    Frame(&'a Frame),
    /// A batch input row; an invalid one empties `out` with [`Status::Invalid`].
    Row(&'a [f64; 16]),
}

/// Solves one pose with `solver` and finishes it into `out` ([`finish_lanes`]),
/// compiled for AVX2 on x86-64 CPUs that have it (the lane-wise checks, atan2, wrap
/// and limit tests vectorise 4-wide, and so do a row's 16-entry checks; no FMA
/// contraction, so results are the same on every CPU), else the portable build.
/// Returns the pose's status.
#[inline]
pub(crate) fn solve_dispatch<S: ClosedForm>(
    solver: &S,
    robot: &Robot,
    pose: PoseIn<'_>,
    q_ref: Option<&Joints>,
    opts: &IkOptions,
    out: SlotsMut<'_>,
) -> Status {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        #[allow(unsafe_code)]
        // SAFETY: calling a `#[target_feature(enable = "avx2")]` function is sound
        // exactly when the CPU supports AVX2, which the line above just checked.
        return unsafe { solve_avx2(solver, robot, pose, q_ref, opts, out) };
    }
    solve_pose(solver, robot, pose, q_ref, opts, out)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn solve_avx2<S: ClosedForm>(
    solver: &S,
    robot: &Robot,
    pose: PoseIn<'_>,
    q_ref: Option<&Joints>,
    opts: &IkOptions,
    out: SlotsMut<'_>,
) -> Status {
    solve_pose(solver, robot, pose, q_ref, opts, out)
}

#[inline(always)]
fn solve_pose<S: ClosedForm>(
    solver: &S,
    robot: &Robot,
    pose: PoseIn<'_>,
    q_ref: Option<&Joints>,
    opts: &IkOptions,
    mut out: SlotsMut<'_>,
) -> Status {
    let target = match pose {
        PoseIn::Frame(t) => *t,
        PoseIn::Row(row) => match read_row(row, &mut out) {
            Some(t) => t,
            None => return Status::Invalid,
        },
    };
    let flange = flange_target(robot, &target);
    solve_and_finish(solver, robot, &target, &flange, q_ref, opts, out)
}

#[inline(always)]
fn solve_and_finish<S: ClosedForm>(
    solver: &S,
    robot: &Robot,
    target: &Frame,
    flange: &Frame,
    q_ref: Option<&Joints>,
    opts: &IkOptions,
    out: SlotsMut<'_>,
) -> Status {
    // Representatives matter only where a joint is free (every use of them sets
    // `free`): solve with the joint zeros, and again with the reference's values
    // only when some slot is free (their sin/cos cost ~6% of a solve otherwise).
    let mut c = LaneCandidates::none();
    solver.solve_impl(robot, target, flange, None, opts.approximate, &mut c);
    if q_ref.is_some() && c.free.iter().any(|f| *f) {
        c = LaneCandidates::none();
        solver.solve_impl(robot, target, flange, q_ref, opts.approximate, &mut c);
    }
    finish_lanes(robot, target, &c, opts, out)
}

/// Evaluates `F(θ) = p0 + p1 cos θ + q1 sin θ + p2 cos 2θ + q2 sin 2θ` and `F'(θ)`.
fn trig2_eval(p: &[f64; 5], t: f64) -> (f64, f64) {
    let (s, c) = t.sin_cos();
    let (s2, c2) = (2.0 * t).sin_cos();
    let v = p[0] + p[1] * c + p[2] * s + p[3] * c2 + p[4] * s2;
    let dv = -p[1] * s + p[2] * c - 2.0 * p[3] * s2 + 2.0 * p[4] * c2;
    (v, dv)
}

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
    if deg == 4 {
        if let Some(ev) = comp.schur().eigenvalues() {
            zs.copy_from_slice(ev.as_slice());
        }
    } else {
        // Smaller companion: the leading deg×deg block (dynamic size, rare path).
        let sub = comp.view((0, 0), (deg, deg)).clone_owned();
        if let Some(ev) = sub.schur().eigenvalues() {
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
        let t = crate::ik::wrap(t);
        // Merge roots that converged to the same point.
        if roots[..n]
            .iter()
            .any(|(u, _)| (crate::ik::wrap(u - t)).abs() < 1e-9)
        {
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

    #[test]
    fn trig_solve_roots_satisfy_the_equation() {
        for (a, b, c) in [
            (1.0, 2.0, 0.5),
            (-3.0, 0.5, 2.0),
            (0.0, 1.0, -1.0),
            (2.0, 0.0, 2.0),
        ] {
            let r = trig_solve(a, b, c, 1.0, Cs::of(0.0), false).unwrap();
            for t in r.roots {
                assert!((a * t.c + b * t.s - c).abs() < 1e-14, "{a} {b} {c}");
                assert!((t.c * t.c + t.s * t.s - 1.0).abs() < 1e-15);
            }
        }
        assert!(trig_solve(1.0, 1.0, 2.0, 1.0, Cs::of(0.0), false).is_none());
        let clamped = trig_solve(1.0, 1.0, 2.0, 1.0, Cs::of(0.0), true).unwrap();
        assert!(clamped.clamped && !clamped.free);
        let free = trig_solve(0.0, 1e-12, 0.0, 1.0, Cs::of(0.3), false).unwrap();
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
