//! B-spline trajectories (paper §III.C), converted exactly to piecewise-polynomial
//! form per knot span.
//!
//! A clamped B-spline of degree `p` with control points `c_0 … c_{N−1}` and knots
//! `u_0 = … = u_p = 0 < … < u_N = … = u_{N+p} = T` starts at `c_0` and ends at
//! `c_{N−1}`. Its k-th derivative is a B-spline of degree `p − k` with control points
//! `c^{(k)}_i = (p − k + 1) (c^{(k−1)}_{i+1} − c^{(k−1)}_i) / (u_{i+p+1} − u_{i+k})`.
//! On span `[u_s, u_{s+1})` only `c_{s−p} … c_s` matter, and the denominators inside
//! that window are at least `u_{s+1} − u_s > 0`. The polynomial of the span is its
//! Taylor expansion at `u_s`: the derivatives there come from de Boor's algorithm
//! applied to each derivative's control points, so the conversion is exact (up to
//! rounding) and derivatives of the trajectory are those of the spline.
//!
//! Two constructions:
//! * [`bspline_control`]: the points are the control points (the curve starts and ends
//!   at the first and last one and stays in their convex hull; it passes near, not
//!   through, the others);
//! * [`bspline_interp`]: the curve passes through the points at the given times. Odd
//!   degree, knots at the point times; `K` points leave `p − 1` conditions, taken at
//!   the ends: velocities (degree 3), velocities and accelerations (degree 5). The
//!   banded collocation system is solved once for all joints. Degree 3 gives the
//!   clamped cubic spline (C2), degree 5 the quintic spline (C4).

use super::band::Band;
use super::builder::PpBuilder;
use super::pp::Pp;
use super::{check_finite, check_points, check_times, check_vec, invalid};
use crate::error::Result;

/// A clamped B-spline curve for `n` joints.
#[derive(Debug, Clone, PartialEq)]
pub struct BSpline {
    degree: usize,
    knots: Vec<f64>,
    n: usize,
    control: Vec<f64>,
}

/// Derivatives `f, f', …, f^{(nd)}` at `x` of the degree-`p` spline on span `s`, from
/// the local control points `w = c_{s−p} … c_s` (see the module docs).
fn local_derivs(u: &[f64], p: usize, s: usize, x: f64, w: &[f64], nd: usize) -> Vec<f64> {
    let mut out = vec![0.0; nd + 1];
    let mut c = w.to_vec();
    for (k, o) in out.iter_mut().enumerate() {
        if k > p {
            break;
        }
        let q = p - k;
        // de Boor on the degree-q spline with control points c (len q + 1).
        let mut d = c.clone();
        for r in 1..=q {
            for t in (r..=q).rev() {
                let lo = u[t + s - p + k];
                let hi = u[t + 1 + s - r];
                let a = (x - lo) / (hi - lo);
                d[t] = (1.0 - a) * d[t - 1] + a * d[t];
            }
        }
        *o = d[q];
        if q == 0 {
            break;
        }
        // Control points of the next derivative, still local to the span.
        c = (0..q)
            .map(|t| {
                let i = s - p + t;
                q as f64 * (c[t + 1] - c[t]) / (u[i + p + 1] - u[i + k + 1])
            })
            .collect();
    }
    out
}

/// The clamped knot vector of degree `p` on the breakpoints `breaks` (strictly
/// increasing): the two end breakpoints repeated `p + 1` times, the others once.
pub fn clamped_knots(breaks: &[f64], p: usize) -> Vec<f64> {
    let (first, last) = (breaks.first().copied(), breaks.last().copied());
    let mut u = Vec::with_capacity(breaks.len() + 2 * p);
    u.extend(std::iter::repeat_n(first.unwrap_or(0.0), p + 1));
    if breaks.len() > 2 {
        u.extend_from_slice(&breaks[1..breaks.len() - 1]);
    }
    u.extend(std::iter::repeat_n(last.unwrap_or(0.0), p + 1));
    u
}

impl BSpline {
    /// A clamped B-spline: `degree` 1..=7, `control` N × n row-major, `knots` of
    /// length N + degree + 1, non-decreasing, the first degree + 1 equal to 0 and the
    /// last degree + 1 equal to the duration T > 0, interior multiplicity ≤ degree.
    pub fn new(degree: usize, knots: Vec<f64>, control: Vec<f64>, n: usize) -> Result<Self> {
        if !(1..=7).contains(&degree) {
            return Err(invalid("degree", format!("must be 1..=7, got {degree}")));
        }
        let ncp = check_points("control", &control, n, degree + 1)?;
        let p = degree;
        if knots.len() != ncp + p + 1 {
            return Err(invalid(
                "knots",
                format!(
                    "needs {} values for {ncp} control points of degree {p}, got {}",
                    ncp + p + 1,
                    knots.len()
                ),
            ));
        }
        check_finite("knots", &knots)?;
        if knots.windows(2).any(|w| w[1] < w[0]) {
            return Err(invalid("knots", "must be non-decreasing"));
        }
        let t = knots[ncp];
        if knots[..=p].iter().any(|&v| v != 0.0)
            || knots[ncp..].iter().any(|&v| v != t)
            || t <= 0.0
            || knots[p + 1] <= 0.0
            || knots[ncp - 1] >= t
        {
            return Err(invalid(
                "knots",
                format!(
                    "must be clamped: {} zeros first and {} equal values T > 0 last",
                    p + 1,
                    p + 1
                ),
            ));
        }
        let mut run = 1;
        for w in knots[p..=ncp].windows(2) {
            run = if w[1] == w[0] { run + 1 } else { 1 };
            if run > p && w[1] != t {
                return Err(invalid(
                    "knots",
                    format!(
                        "interior knot {} repeated more than degree = {p} times",
                        w[1]
                    ),
                ));
            }
        }
        Ok(Self {
            degree,
            knots,
            n,
            control,
        })
    }

    /// The degree.
    pub fn degree(&self) -> usize {
        self.degree
    }
    /// The knot vector.
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }
    /// The control points, N × n row-major.
    pub fn control(&self) -> &[f64] {
        &self.control
    }

    /// The exact piecewise-polynomial form: one segment per non-empty knot span.
    ///
    /// Errors (naming `times`): a span whose motion is too small for float64
    /// coefficients (below float64's normal range).
    pub fn to_pp(&self) -> Result<Pp> {
        self.to_pp_as("times")
    }

    /// [`BSpline::to_pp`] with errors naming `param`, the caller's argument that set
    /// the knots.
    pub(crate) fn to_pp_as(&self, param: &'static str) -> Result<Pp> {
        let (p, n, u) = (self.degree, self.n, &self.knots);
        let ncp = self.control.len() / n;
        let duration = u[ncp];
        let mut b = PpBuilder::new(n, p + 1);
        let mut coefs = vec![0.0; n * (p + 1)];
        let mut w = vec![0.0; p + 1];
        for s in p..ncp {
            if u[s + 1] <= u[s] {
                continue;
            }
            for j in 0..n {
                for (t, wt) in w.iter_mut().enumerate() {
                    *wt = self.control[(s - p + t) * n + j];
                }
                let d = local_derivs(u, p, s, u[s], &w, p);
                let mut fact = 1.0;
                for (m, dm) in d.iter().enumerate() {
                    if m > 1 {
                        fact *= m as f64;
                    }
                    coefs[j * (p + 1) + m] = dm / fact;
                }
            }
            b.piece(u[s], u[s + 1], &coefs);
        }
        b.finish(duration, param)
    }
}

/// B-spline of `degree` (1..=7) with the `K` rows of `control` (K × n) as control
/// points on the clamped knot vector over `breaks` (K − degree + 1 values from 0,
/// strictly increasing; the last is the duration).
pub fn bspline_control(control: &[f64], n: usize, breaks: &[f64], degree: usize) -> Result<Pp> {
    if !(1..=7).contains(&degree) {
        return Err(invalid("degree", format!("must be 1..=7, got {degree}")));
    }
    let k = check_points("points", control, n, degree + 1)?;
    check_times("times", breaks, 2, degree as i32)?;
    if breaks.len() != k - degree + 1 {
        return Err(invalid(
            "times",
            format!(
                "with {k} control points of degree {degree} the breakpoints need K − degree + 1 = {} values, got {}",
                k - degree + 1,
                breaks.len()
            ),
        ));
    }
    BSpline::new(degree, clamped_knots(breaks, degree), control.to_vec(), n)?.to_pp()
}

/// Interpolating B-spline of odd `degree` (3 or 5) through `points` (K × n) at
/// `times` (K values from 0, strictly increasing), with end velocities `v0`, `vf` and,
/// for degree 5, end accelerations `a0`, `af` (per joint; for degree 3 they must be
/// zero).
#[allow(clippy::too_many_arguments)]
pub fn bspline_interp(
    points: &[f64],
    n: usize,
    times: &[f64],
    degree: usize,
    v0: &[f64],
    vf: &[f64],
    a0: &[f64],
    af: &[f64],
) -> Result<Pp> {
    Ok(interpolating(points, n, times, degree, v0, vf, a0, af)?.1)
}

/// The interpolating spline and its piecewise-polynomial form.
#[allow(clippy::too_many_arguments)]
pub(crate) fn interpolating(
    points: &[f64],
    n: usize,
    times: &[f64],
    degree: usize,
    v0: &[f64],
    vf: &[f64],
    a0: &[f64],
    af: &[f64],
) -> Result<(BSpline, Pp)> {
    if degree != 3 && degree != 5 {
        return Err(invalid(
            "degree",
            format!("interpolating B-splines need degree 3 or 5, got {degree}"),
        ));
    }
    let k = check_points("points", points, n, 2)?;
    check_times("times", times, 2, degree as i32)?;
    if times.len() != k {
        return Err(invalid(
            "times",
            format!(
                "needs one time per point: {k} points, {} times",
                times.len()
            ),
        ));
    }
    for (name, x) in [("v0", v0), ("vf", vf), ("a0", a0), ("af", af)] {
        check_vec(name, x, n)?;
    }
    if degree == 3 {
        for (name, x) in [("a0", a0), ("af", af)] {
            if x.iter().any(|&v| v != 0.0) {
                return Err(invalid(
                    name,
                    "end accelerations can be imposed only with degree=5",
                ));
            }
        }
    }
    let p = degree;
    let u = clamped_knots(times, p);
    let ncp = k + p - 1;
    let duration = times[k - 1];
    // Rows: (span, x, derivative order, right-hand side per joint).
    let mut rows: Vec<(usize, f64, usize, Vec<f64>)> = Vec::with_capacity(ncp);
    let ends = (p - 1) / 2;
    let start_vals = [&points[..n], v0, a0];
    let end_vals = [&points[(k - 1) * n..], vf, af];
    for (d, vals) in start_vals.iter().enumerate().take(ends + 1) {
        rows.push((p, 0.0, d, vals.to_vec()));
    }
    for i in 1..k - 1 {
        rows.push((p + i, times[i], 0, points[i * n..(i + 1) * n].to_vec()));
    }
    for d in (0..=ends).rev() {
        rows.push((ncp - 1, duration, d, end_vals[d].to_vec()));
    }
    // Matrix entries: derivative `d` at `x` of each basis function of the span.
    let mut entries = Vec::new();
    let (mut kl, mut ku) = (0usize, 0usize);
    let mut unit = vec![0.0; p + 1];
    for (r, (s, x, d, _)) in rows.iter().enumerate() {
        for t in 0..=p {
            unit.iter_mut().for_each(|v| *v = 0.0);
            unit[t] = 1.0;
            let val = local_derivs(&u, p, *s, *x, &unit, *d)[*d];
            if val != 0.0 {
                let col = s - p + t;
                kl = kl.max(r.saturating_sub(col));
                ku = ku.max(col.saturating_sub(r));
                entries.push((r, col, val));
            }
        }
    }
    let mut band = Band::new(ncp, kl, ku);
    for (r, c, v) in entries {
        band.set(r, c, v)?;
    }
    let mut rhs: Vec<f64> = rows.iter().flat_map(|r| r.3.iter().copied()).collect();
    band.solve(&mut rhs, n)?;
    if let Some(i) = rhs.iter().position(|x| !x.is_finite()) {
        // The control points are ~ the points times the spans' ratios: beyond float64
        // for huge points with very uneven times.
        return Err(invalid(
            "points",
            format!(
                "the interpolating spline through these points at these times has \
                 control points beyond float64's range (control point {} of joint {}): \
                 use smaller values or more even times",
                i / n,
                i % n
            ),
        ));
    }
    let spline = BSpline::new(p, u, rhs, n)?;
    let pp = spline.to_pp()?;
    Ok((spline, pp))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::traj::{via_cubic, EndCondition, ViaVelocities};

    #[test]
    fn control_mode_end_interpolation_and_end_slope() {
        let c = [0.0, 1.0, 3.0, 2.0, 5.0, 4.0];
        let breaks = [0.0, 1.0, 2.5, 4.0];
        let pp = bspline_control(&c, 1, &breaks, 3).unwrap();
        let (q, qd, _, _) = pp.eval(0.0);
        assert!((q[0] - 0.0).abs() < 1e-14);
        assert!((qd[0] - 3.0 * (1.0 - 0.0) / 1.0).abs() < 1e-12); // p (c1 − c0)/(u4 − u1)
        let (q, qd, _, _) = pp.eval(4.0);
        assert!((q[0] - 4.0).abs() < 1e-12);
        assert!((qd[0] - 3.0 * (4.0 - 5.0) / 1.5).abs() < 1e-12);
        let jm = pp.jumps();
        assert!(jm[0] < 1e-12 && jm[1] < 1e-12 && jm[2] < 1e-11, "{jm:?}");
        assert!(bspline_control(&c, 1, &[0.0, 4.0], 3).is_err());
    }

    #[test]
    fn interpolating_cubic_equals_the_clamped_spline() {
        let pts = [0.0, 1.0, 0.5, 2.0, -1.0, 3.0, 0.2, 0.0, 1.0, 1.0];
        let times = [0.0, 0.7, 1.5, 2.0, 3.1];
        let (v0, vf) = ([0.3, 0.0], [0.0, -1.0]);
        let z = [0.0, 0.0];
        let a = bspline_interp(&pts, 2, &times, 3, &v0, &vf, &z, &z).unwrap();
        let b = via_cubic(
            &pts,
            2,
            &times,
            ViaVelocities::Continuous(EndCondition::Clamped),
            &v0,
            &vf,
        )
        .unwrap();
        for i in 0..=310 {
            let t = i as f64 * 0.01;
            let (qa, qda, qdda, _) = a.eval(t);
            let (qb, qdb, qddb, _) = b.eval(t);
            for j in 0..2 {
                assert!((qa[j] - qb[j]).abs() < 1e-12);
                assert!((qda[j] - qdb[j]).abs() < 1e-11);
                assert!((qdda[j] - qddb[j]).abs() < 1e-10);
            }
        }
    }

    #[test]
    fn interpolating_quintic_meets_points_and_end_conditions() {
        let pts = [0.0, 2.0, 1.0, 4.0, 3.0];
        let times = [0.0, 1.0, 1.5, 3.0, 4.0];
        let pp = bspline_interp(&pts, 1, &times, 5, &[0.5], &[0.0], &[0.0], &[-1.0]).unwrap();
        for (t, p) in times.iter().zip(pts) {
            assert!((pp.eval(*t).0[0] - p).abs() < 1e-12);
        }
        let (_, qd, qdd, _) = pp.eval(0.0);
        assert!((qd[0] - 0.5).abs() < 1e-11 && qdd[0].abs() < 1e-10);
        let (_, qd, qdd, _) = pp.eval(4.0);
        assert!(qd[0].abs() < 1e-11 && (qdd[0] + 1.0).abs() < 1e-10);
        let jm = pp.jumps();
        assert!(jm[2] < 1e-10, "{jm:?}");
        assert!(bspline_interp(&pts, 1, &times, 4, &[0.0], &[0.0], &[0.0], &[0.0]).is_err());
        assert!(bspline_interp(&pts, 1, &times, 3, &[0.0], &[0.0], &[1.0], &[0.0]).is_err());
    }

    #[test]
    fn knots_are_validated() {
        let c = vec![0.0; 4];
        assert!(BSpline::new(
            3,
            vec![0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0],
            c.clone(),
            1
        )
        .is_ok());
        assert!(BSpline::new(
            3,
            vec![0.0, 0.0, 0.0, 0.1, 1.0, 1.0, 1.0, 1.0],
            c.clone(),
            1
        )
        .is_err());
        assert!(BSpline::new(3, vec![0.0; 8], c, 1).is_err());
    }
}
