//! Cubic segments through via points (paper §III.B): one Hermite cubic per interval,
//! with the velocity at each via point chosen in one of the three ways the paper lists.
//!
//! With `h_i = t_{i+1} − t_i` and slopes `d_i = (p_{i+1} − p_i) / h_i`:
//!
//! * **given**: the user supplies a velocity at every point (C1);
//! * **heuristic**: `v_i = (d_{i−1} + d_i) / 2` when the two slopes have the same
//!   sign, `v_i = 0` when the slope changes sign or either slope is zero (C1; the
//!   trajectory then never overshoots a via point that is a local extremum);
//! * **continuous**: the velocities that make the acceleration continuous (the cubic
//!   spline, C2). Equating the end acceleration of segment `i−1`,
//!   `(2v_{i−1} + 4v_i − 6d_{i−1}) / h_{i−1}`, with the start acceleration of segment
//!   `i`, `(6d_i − 4v_i − 2v_{i+1}) / h_i`, gives the tridiagonal system
//!   `h_i v_{i−1} + 2(h_{i−1} + h_i) v_i + h_{i−1} v_{i+1} = 3(h_i d_{i−1} + h_{i−1} d_i)`,
//!   closed by the end condition: clamped (`v_0`, `v_{K−1}` given) or natural (zero
//!   acceleration at both ends: `2v_0 + v_1 = 3d_0`, `v_{K−2} + 2v_{K−1} = 3d_{K−2}`).

use super::band::solve_tridiagonal;
use super::builder::PpBuilder;
use super::poly::hermite3;
use super::pp::Pp;
use super::{check_motion, check_points, check_times, check_vec, invalid};
use crate::error::Result;

/// End conditions of the continuous-acceleration spline.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EndCondition {
    /// End velocities given (`v0`, `vf`).
    Clamped,
    /// Zero acceleration at both ends (`v0`, `vf` ignored).
    Natural,
}

impl std::str::FromStr for EndCondition {
    type Err = crate::error::Error;
    /// Parses `"clamped"` or `"natural"`; the error names the argument `bc`.
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "clamped" => Ok(EndCondition::Clamped),
            "natural" => Ok(EndCondition::Natural),
            other => Err(invalid(
                "bc",
                format!("expected 'clamped' or 'natural', got {other:?}"),
            )),
        }
    }
}

/// How the velocities at the via points are chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ViaVelocities<'a> {
    /// Given at every point: K × n values, row-major.
    Given(&'a [f64]),
    /// Mean of the adjacent slopes, zero where the slope changes sign; end
    /// velocities `v0`, `vf`.
    Heuristic,
    /// Continuous acceleration (cubic spline) with the given end condition.
    Continuous(EndCondition),
}

impl<'a> ViaVelocities<'a> {
    /// The rule called `mode`: `"given"` (with `given` velocities), `"heuristic"`, or
    /// `"continuous"` with the end condition called `bc` (see [`EndCondition`]'s
    /// `FromStr`); the error names the argument `velocities` (or `bc`).
    pub fn named(mode: &str, given: Option<&'a [f64]>, bc: &str) -> Result<Self> {
        match (mode, given) {
            ("given", Some(v)) => Ok(ViaVelocities::Given(v)),
            ("heuristic", _) => Ok(ViaVelocities::Heuristic),
            ("continuous", _) => Ok(ViaVelocities::Continuous(bc.parse()?)),
            _ => Err(invalid(
                "velocities",
                format!(
                    "expected an array of shape (K, n), 'heuristic' or 'continuous', got mode {mode:?}"
                ),
            )),
        }
    }
}

/// Cubic segments through `points` (K × n, row-major) at `times` (K values from 0,
/// strictly increasing). `v0`, `vf` (length n) are the end velocities used by the
/// heuristic and the clamped spline.
pub fn via_cubic(
    points: &[f64],
    n: usize,
    times: &[f64],
    velocities: ViaVelocities<'_>,
    v0: &[f64],
    vf: &[f64],
) -> Result<Pp> {
    let k = check_points("points", points, n, 2)?;
    check_times("times", times, 2, 3)?;
    if times.len() != k {
        return Err(invalid(
            "times",
            format!(
                "needs one time per point: {k} points, {} times",
                times.len()
            ),
        ));
    }
    check_vec("v0", v0, n)?;
    check_vec("vf", vf, n)?;
    let p = |i: usize, j: usize| points[i * n + j];
    let h: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
    for (i, hi) in h.iter().enumerate() {
        check_motion(
            "times",
            &points[i * n..(i + 1) * n],
            &points[(i + 1) * n..(i + 2) * n],
            *hi,
            3,
        )?;
    }
    let slope = |i: usize, j: usize| (p(i + 1, j) - p(i, j)) / h[i];
    let v = match velocities {
        ViaVelocities::Given(v) => {
            if v.len() != k * n {
                return Err(invalid(
                    "velocities",
                    format!(
                        "expected shape ({k}, {n}) like points, got {} values",
                        v.len()
                    ),
                ));
            }
            super::check_finite("velocities", v)?;
            v.to_vec()
        }
        ViaVelocities::Heuristic => {
            let mut v = vec![0.0; k * n];
            for j in 0..n {
                v[j] = v0[j];
                v[(k - 1) * n + j] = vf[j];
                for i in 1..k - 1 {
                    let (a, b) = (slope(i - 1, j), slope(i, j));
                    v[i * n + j] = if a * b > 0.0 { 0.5 * (a + b) } else { 0.0 };
                }
            }
            v
        }
        ViaVelocities::Continuous(ends) => spline_velocities(points, n, &h, ends, v0, vf)?,
    };
    // Every piece starts where the previous one ended (the times increase
    // strictly from 0), so the pieces go into one array as they are: what
    // `PpBuilder::piece` would append, without its per-piece copy and re-centring.
    let mut coefs = Vec::with_capacity((k - 1) * n * 4);
    for (i, &hi) in h.iter().enumerate() {
        let (p0, p1) = (
            &points[i * n..(i + 1) * n],
            &points[(i + 1) * n..(i + 2) * n],
        );
        let (v0, v1) = (&v[i * n..(i + 1) * n], &v[(i + 1) * n..(i + 2) * n]);
        for (((&a, &b), &va), &vb) in p0.iter().zip(p1).zip(v0).zip(v1) {
            coefs.extend_from_slice(&hermite3(a, b, va, vb, hi));
        }
    }
    PpBuilder::from_pieces(n, 4, times, coefs).finish(times[k - 1], "times")
}

/// Velocities of the C2 cubic spline (see the module docs), all joints at once: the
/// tridiagonal system (strictly diagonally dominant by rows: `2(h_{i−1} + h_i)`
/// against `h_i + h_{i−1}`, 2 against 1 at natural ends, 1 against 0 at clamped
/// ends) solved by [`solve_tridiagonal`], which gives [`Band::solve`]'s result bit for
/// bit.
///
/// [`Band::solve`]: super::band::Band::solve
fn spline_velocities(
    points: &[f64],
    n: usize,
    h: &[f64],
    ends: EndCondition,
    v0: &[f64],
    vf: &[f64],
) -> Result<Vec<f64>> {
    let k = h.len() + 1;
    // Slopes d_i = (p_{i+1} − p_i) / h_i, (K − 1) × n.
    let mut d = vec![0.0; (k - 1) * n];
    for (i, row) in d.chunks_exact_mut(n).enumerate() {
        let (a, b) = (
            &points[i * n..(i + 1) * n],
            &points[(i + 1) * n..(i + 2) * n],
        );
        for ((x, &pa), &pb) in row.iter_mut().zip(a).zip(b) {
            *x = (pb - pa) / h[i];
        }
    }
    let mut lower = vec![0.0; k];
    let mut diag = vec![0.0; k];
    let mut upper = vec![0.0; k];
    let mut rhs = vec![0.0; k * n];
    match ends {
        EndCondition::Clamped => {
            diag[0] = 1.0;
            diag[k - 1] = 1.0;
            rhs[..n].copy_from_slice(&v0[..n]);
            rhs[(k - 1) * n..].copy_from_slice(&vf[..n]);
        }
        EndCondition::Natural => {
            diag[0] = 2.0;
            upper[0] = 1.0;
            lower[k - 1] = 1.0;
            diag[k - 1] = 2.0;
            for j in 0..n {
                rhs[j] = 3.0 * d[j];
                rhs[(k - 1) * n + j] = 3.0 * d[(k - 2) * n + j];
            }
        }
    }
    for i in 1..k - 1 {
        lower[i] = h[i];
        diag[i] = 2.0 * (h[i - 1] + h[i]);
        upper[i] = h[i - 1];
        let (dl, dr) = (&d[(i - 1) * n..i * n], &d[i * n..(i + 1) * n]);
        for ((x, &a), &b) in rhs[i * n..(i + 1) * n].iter_mut().zip(dl).zip(dr) {
            *x = 3.0 * (h[i] * a + h[i - 1] * b);
        }
    }
    solve_tridiagonal(&lower, &diag, &upper, &mut rhs, n)?;
    Ok(rhs)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn jumps(pp: &Pp) -> [f64; 3] {
        pp.jumps()
    }

    #[test]
    fn spline_is_c2_and_interpolates() {
        let pts = [0.0, 1.0, 0.5, 2.0, -1.0, 3.0, 0.2, 0.0, 1.0, 1.0];
        let times = [0.0, 0.7, 1.5, 2.0, 3.1];
        for ends in [EndCondition::Clamped, EndCondition::Natural] {
            let pp = via_cubic(
                &pts,
                2,
                &times,
                ViaVelocities::Continuous(ends),
                &[0.0, 0.5],
                &[0.0, -0.5],
            )
            .unwrap();
            let jm = jumps(&pp);
            assert!(jm[0] < 1e-12 && jm[1] < 1e-12 && jm[2] < 1e-10, "{jm:?}");
            for (i, &t) in times.iter().enumerate() {
                let (q, _, _, _) = pp.eval(t);
                assert!((q[0] - pts[2 * i]).abs() < 1e-12 && (q[1] - pts[2 * i + 1]).abs() < 1e-12);
            }
            let (_, qd0, qdd0, _) = pp.eval(0.0);
            let (_, qdf, qddf, _) = pp.eval(3.1);
            match ends {
                EndCondition::Clamped => {
                    assert!(qd0[0].abs() < 1e-12 && (qd0[1] - 0.5).abs() < 1e-12);
                    assert!(qdf[0].abs() < 1e-12 && (qdf[1] + 0.5).abs() < 1e-12);
                }
                EndCondition::Natural => {
                    assert!(qdd0[0].abs() < 1e-10 && qddf[1].abs() < 1e-10);
                }
            }
        }
    }

    #[test]
    fn heuristic_zero_at_sign_change() {
        let pts = [0.0, 10.0, 5.0, 8.0];
        let times = [0.0, 1.0, 2.0, 3.0];
        let pp = via_cubic(&pts, 1, &times, ViaVelocities::Heuristic, &[0.0], &[0.0]).unwrap();
        let (_, qd, _, _) = pp.eval(1.0);
        assert_eq!(qd[0], 0.0); // slope +10 then −5
        let (_, qd, _, _) = pp.eval(2.0);
        assert_eq!(qd[0], 0.0); // slope −5 then +3
        let pts = [0.0, 1.0, 3.0];
        let pp = via_cubic(
            &pts,
            1,
            &[0.0, 1.0, 2.0],
            ViaVelocities::Heuristic,
            &[0.0],
            &[0.0],
        )
        .unwrap();
        let (_, qd, _, _) = pp.eval(1.0);
        assert!((qd[0] - 1.5).abs() < 1e-14);
    }

    #[test]
    fn bad_times_are_rejected() {
        let pts = [0.0, 1.0, 2.0];
        let e = via_cubic(
            &pts,
            1,
            &[0.0, 1.0, 1.0],
            ViaVelocities::Heuristic,
            &[0.0],
            &[0.0],
        );
        assert!(e.unwrap_err().to_string().contains("times"));
        let e = via_cubic(
            &pts,
            1,
            &[0.0, 1.0],
            ViaVelocities::Heuristic,
            &[0.0],
            &[0.0],
        );
        assert!(e.unwrap_err().to_string().contains("times"));
        let e = via_cubic(
            &pts,
            1,
            &[0.0, 1.0, 2.0],
            ViaVelocities::Given(&[0.0]),
            &[0.0],
            &[0.0],
        );
        assert!(e.unwrap_err().to_string().contains("velocities"));
    }
}
