//! Linear segments with parabolic blends (trapezoidal speed), point to point and
//! through via points.
//!
//! Parameterisation. Every point `i` gets a blend of duration `τ_i = blend · h`, where
//! `h` is the shorter of the adjacent intervals (the only one at the two ends) and
//! `0 < blend ≤ 1/2`; the durations are shared by all joints, so joints stay
//! synchronised and a joint whose start equals its goal simply stays put (no division
//! by the distance: the bug of the popular toolbox formula `tb = (q0 − qf + V T)/V`
//! with `V` proportional to the distance).
//!
//! The construction is Craig's: the path follows the polyline through the points
//! `(c_i, p_i)`, with corners `c_0 = τ_0/2`, `c_i = t_i` inside and
//! `c_{K−1} = T − τ_{K−1}/2`, and at rest before `c_0` and after `c_{K−1}`; each corner
//! is rounded by a parabola over `[c_i − τ_i/2, c_i + τ_i/2]` with the constant
//! acceleration `(v_i − v_{i−1}) / τ_i`, where `v_i = (p_{i+1} − p_i)/(c_{i+1} − c_i)`
//! (and `v = 0` at rest). So the start and goal are reached exactly, at rest; interior
//! via points are passed at the distance `|a_i| τ_i² / 8` (blends cut the corner).
//! With `blend ≤ 1/2` blends never overlap. Point to point, the cruise speed is
//! `Δ / (T (1 − blend))` and the acceleration `Δ / (T² blend (1 − blend))`; `blend = 1/2`
//! is the triangular (bang-bang) profile.

use super::builder::PpBuilder;
use super::pp::Pp;
use super::{check_duration, check_motion, check_points, check_times, check_vec, invalid};
use crate::error::Result;

/// Point-to-point LSPB from `q0` to `qf` (length n) in `duration` seconds; `blend` is
/// the duration of each parabolic blend as a fraction of the duration (0 < blend ≤ 1/2).
pub fn lspb(q0: &[f64], qf: &[f64], duration: f64, blend: f64) -> Result<Pp> {
    let n = q0.len();
    check_vec("q0", q0, n)?;
    check_vec("qf", qf, n)?;
    check_duration("duration", duration, 2)?;
    if blend.is_finite() && blend > 0.0 {
        // The parabolic blends last blend·T: a span the coefficients must carry.
        super::check_span("blend", blend * duration, 2)?;
    }
    let mut pts = q0.to_vec();
    pts.extend_from_slice(qf);
    via_lspb_as(&pts, n, &[0.0, duration], blend, "duration")
}

/// LSPB through `points` (K × n, row-major) at `times` (K values from 0, strictly
/// increasing); `blend` is each blend's duration as a fraction of the shorter adjacent
/// interval (0 < blend ≤ 1/2). See the module docs.
pub fn via_lspb(points: &[f64], n: usize, times: &[f64], blend: f64) -> Result<Pp> {
    via_lspb_as(points, n, times, blend, "times")
}

/// [`via_lspb`], naming `spans` (the caller's argument that set the times) when the
/// motion is too small for a span.
fn via_lspb_as(
    points: &[f64],
    n: usize,
    times: &[f64],
    blend: f64,
    spans: &'static str,
) -> Result<Pp> {
    let k = check_points("points", points, n, 2)?;
    check_times("times", times, 2, 2)?;
    if times.len() != k {
        return Err(invalid(
            "times",
            format!(
                "needs one time per point: {k} points, {} times",
                times.len()
            ),
        ));
    }
    if !(blend > 0.0 && blend <= 0.5) {
        return Err(invalid(
            "blend",
            format!("must be in (0, 0.5], got {blend}"),
        ));
    }
    let h: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
    for (i, hi) in h.iter().enumerate() {
        let row = |r: usize| &points[r * n..(r + 1) * n];
        check_motion(spans, row(i), row(i + 1), *hi, 2)?;
    }
    let duration = times[k - 1];
    let tau: Vec<f64> = (0..k)
        .map(|i| {
            let hl = if i > 0 { h[i - 1] } else { f64::INFINITY };
            let hr = if i + 1 < k { h[i] } else { f64::INFINITY };
            blend * hl.min(hr)
        })
        .collect();
    let corner: Vec<f64> = (0..k)
        .map(|i| match i {
            0 => 0.5 * tau[0],
            _ if i == k - 1 => duration - 0.5 * tau[i],
            _ => times[i],
        })
        .collect();
    let p = |i: usize, j: usize| points[i * n + j];
    // Line velocities v[i][j] of the K − 1 linear pieces.
    let v: Vec<f64> = (0..k - 1)
        .flat_map(|i| (0..n).map(move |j| (i, j)))
        .map(|(i, j)| (p(i + 1, j) - p(i, j)) / (corner[i + 1] - corner[i]))
        .collect();
    let vel = |i: isize, j: usize| -> f64 {
        if i < 0 || i as usize >= k - 1 {
            0.0
        } else {
            v[i as usize * n + j]
        }
    };
    let mut b = PpBuilder::new(n, 4).with_degree(2);
    let mut coefs = vec![0.0; 4 * n];
    for i in 0..k {
        // Blend around corner i.
        let origin = corner[i] - 0.5 * tau[i];
        for j in 0..n {
            let (vin, vout) = (vel(i as isize - 1, j), vel(i as isize, j));
            let c = &mut coefs[4 * j..4 * j + 4];
            c[0] = p(i, j) - vin * 0.5 * tau[i];
            c[1] = vin;
            c[2] = 0.5 * (vout - vin) / tau[i];
            c[3] = 0.0;
        }
        let end = if i == k - 1 {
            duration
        } else {
            corner[i] + 0.5 * tau[i]
        };
        b.piece(origin, end, &coefs);
        if i + 1 < k {
            // Linear piece i, from the end of blend i to the start of blend i + 1.
            for j in 0..n {
                let c = &mut coefs[4 * j..4 * j + 4];
                c[0] = p(i, j);
                c[1] = vel(i as isize, j);
                c[2] = 0.0;
                c[3] = 0.0;
            }
            b.piece(corner[i], corner[i + 1] - 0.5 * tau[i + 1], &coefs);
        }
    }
    b.finish(duration, spans)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn point_to_point_matches_textbook_formulas() {
        let (q0, qf, t, bl) = (10.0, 70.0, 3.0, 0.25);
        let pp = lspb(&[q0, 5.0], &[qf, 5.0], t, bl).unwrap();
        let tb = bl * t;
        let v = (qf - q0) / (t - tb);
        let a = v / tb;
        let (q, qd, qdd, _) = pp.eval(1.5);
        assert!((qd[0] - v).abs() < 1e-12 && qdd[0].abs() < 1e-12);
        assert!((q[0] - 40.0).abs() < 1e-12);
        let (q, qd, qdd, _) = pp.eval(0.5 * tb);
        assert!((q[0] - (q0 + 0.5 * a * (0.5 * tb) * (0.5 * tb))).abs() < 1e-12);
        assert!((qd[0] - a * 0.5 * tb).abs() < 1e-12 && (qdd[0] - a).abs() < 1e-12);
        let (q, qd, _, _) = pp.eval(t);
        assert!((q[0] - qf).abs() < 1e-12 && qd[0].abs() < 1e-12);
        // The joint that does not move stays put, with no NaN.
        for s in [0.0, 0.3, 1.5, 2.9, 3.0] {
            let (q, qd, qdd, _) = pp.eval(s);
            assert_eq!((q[1], qd[1], qdd[1]), (5.0, 0.0, 0.0));
        }
        assert!(pp.jumps()[1] < 1e-12);
    }

    #[test]
    fn triangular_profile_at_half_blend() {
        let pp = lspb(&[0.0], &[1.0], 2.0, 0.5).unwrap();
        let (q, qd, _, _) = pp.eval(1.0);
        assert!((q[0] - 0.5).abs() < 1e-14 && (qd[0] - 1.0).abs() < 1e-14);
        assert!(lspb(&[0.0], &[1.0], 2.0, 0.6).is_err());
        assert!(lspb(&[0.0], &[1.0], 2.0, 0.0).is_err());
    }

    #[test]
    fn via_points_are_c1_and_corner_distance_is_a_tau_sq_over_8() {
        let pts = [0.0, 2.0, 1.0, 4.0];
        let times = [0.0, 1.0, 2.5, 4.0];
        let bl = 0.4;
        let pp = via_lspb(&pts, 1, &times, bl).unwrap();
        let jm = pp.jumps();
        assert!(jm[0] < 1e-12 && jm[1] < 1e-12, "{jm:?}");
        let (q, qd, _, _) = pp.eval(4.0);
        assert!((q[0] - 4.0).abs() < 1e-12 && qd[0].abs() < 1e-12);
        // Interior point 1 at t = 1: slopes (2 − 0)/(1 − τ0/2) and (1 − 2)/1.5.
        let tau0 = bl * 1.0;
        let tau1 = bl * 1.0;
        let v0 = 2.0 / (1.0 - 0.5 * tau0);
        let v1 = -1.0 / 1.5;
        let a1 = (v1 - v0) / tau1;
        let (q, _, qdd, _) = pp.eval(1.0);
        assert!(
            (q[0] - (2.0 + a1 * tau1 * tau1 / 8.0)).abs() < 1e-12,
            "{}",
            q[0]
        );
        assert!((qdd[0] - a1).abs() < 1e-12);
    }
}
