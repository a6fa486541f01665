//! Sampling a tool path through poses: straight-line position, short-way slerp
//! orientation, optional parabolic blends at the via poses.
//!
//! The geometry (what the path is, how `s` maps to combined length, the blend
//! formula) is defined and documented in the Python `sixr.cartesian.geometry`
//! module, which builds the segment data once per path and passes it here; this
//! kernel only evaluates it at many `s`, with the same arithmetic, one pose at a
//! time. On segment `i` (combined length `ℓ_i`, from `λ_i`), at `u = (λ − λ_i)/ℓ_i`:
//!
//! * `p = p_i + u Δp_i`, `R = R_i exp(u w_i)` (`w_i = log(R_iᵀ R_{i+1})`);
//! * inside the blend of via pose `v` (`|λ − λ_v| < τ_v`), with `δ = λ − λ_v`,
//!   `k = (δ + τ)²/(4τ)` and the rates `a = Δp/ℓ`, `ω = w/ℓ` of the two segments:
//!   `p = p_v + a_1 δ + (a_2 − a_1) k`, `R = R_v exp(ω_1 δ + (ω_2 − ω_1) k)`.
//!
//! `exp` is Rodrigues' formula `I + a K + b K²` (`K² = w wᵀ − θ² I`) with
//! `a = sin θ/θ`, `b = (1 − cos θ)/θ²`, by their series below θ = 1e-6.

use crate::error::{Error, Result};

/// Below this angle (rad) Rodrigues' coefficients come from their series.
const SERIES_BELOW: f64 = 1e-6;

/// The segment data of a path through P ≥ 2 poses (all row-major, float64).
#[derive(Debug, Clone, Copy)]
pub struct PathGeometry<'a> {
    /// Combined length `λ_v` of each pose along the path, P values, from 0,
    /// increasing; the last is the total length `Λ`.
    pub vertex_lam: &'a [f64],
    /// Combined length `ℓ_i` of each segment, P − 1 values, > 0.
    pub seg_len: &'a [f64],
    /// The poses, P × 16 (4 × 4 row-major; the rotation part orthonormal).
    pub poses: &'a [f64],
    /// Position change `Δp_i` of each segment, (P − 1) × 3.
    pub dp: &'a [f64],
    /// Body-frame rotation vector `w_i` of each segment, (P − 1) × 3.
    pub w: &'a [f64],
    /// Blend half-width `τ_v` (combined length, ≥ 0; 0 = no blend) of each via pose
    /// 1 … P − 2, P − 2 values.
    pub blend: &'a [f64],
}

fn invalid(param: &'static str, reason: String) -> Error {
    Error::InvalidArgument { param, reason }
}

impl PathGeometry<'_> {
    /// Number of segments, after checking every array's length against it.
    fn segments(&self) -> Result<usize> {
        let p = self.vertex_lam.len();
        if p < 2 {
            return Err(invalid(
                "vertex_lam",
                format!("expected at least 2 poses, got {p}"),
            ));
        }
        let checks: [(&'static str, usize, usize); 5] = [
            ("seg_len", self.seg_len.len(), p - 1),
            ("poses", self.poses.len(), 16 * p),
            ("dp", self.dp.len(), 3 * (p - 1)),
            ("w", self.w.len(), 3 * (p - 1)),
            ("blend", self.blend.len(), p - 2),
        ];
        for (name, got, want) in checks {
            if got != want {
                return Err(invalid(
                    name,
                    format!("expected {want} values for {p} poses, got {got}"),
                ));
            }
        }
        if self.seg_len.iter().any(|l| !(l.is_finite() && *l > 0.0)) {
            return Err(invalid(
                "seg_len",
                "every segment length must be finite and > 0".into(),
            ));
        }
        Ok(p - 1)
    }

    fn vec3(v: &[f64], i: usize) -> [f64; 3] {
        [v[3 * i], v[3 * i + 1], v[3 * i + 2]]
    }

    fn position(&self, v: usize) -> [f64; 3] {
        let t = &self.poses[16 * v..16 * v + 16];
        [t[3], t[7], t[11]]
    }

    fn rotation(&self, v: usize) -> [[f64; 3]; 3] {
        let t = &self.poses[16 * v..16 * v + 16];
        [[t[0], t[1], t[2]], [t[4], t[5], t[6]], [t[8], t[9], t[10]]]
    }
}

/// Rodrigues' rotation matrix of the rotation vector `w` (see the module docs).
fn rotation_exp(w: [f64; 3]) -> [[f64; 3]; 3] {
    let th2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
    let th = th2.sqrt();
    let (a, b) = if th < SERIES_BELOW {
        (1.0 - th2 / 6.0, 0.5 - th2 / 24.0)
    } else {
        (th.sin() / th, (1.0 - th.cos()) / (th * th))
    };
    let diag = 1.0 - b * th2;
    let [x, y, z] = w;
    [
        [
            b * (x * x) + diag,
            b * (x * y) + a * -z,
            b * (x * z) + a * y,
        ],
        [
            b * (y * x) + a * z,
            b * (y * y) + diag,
            b * (y * z) + a * -x,
        ],
        [
            b * (z * x) + a * -y,
            b * (z * y) + a * x,
            b * (z * z) + diag,
        ],
    ]
}

fn matmul(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum()))
}

/// The segment `λ` lies on (the last one past the end), as `searchsorted(right) − 1`.
fn segment_of(vertex_lam: &[f64], lam: f64, segments: usize) -> usize {
    let right = vertex_lam.partition_point(|v| *v <= lam);
    right.saturating_sub(1).min(segments - 1)
}

/// Poses (M × 16, 4 × 4 row-major) of the path at the parameters `s` (M values in
/// [0, 1], clamped; finite).
pub fn sample_path(g: PathGeometry<'_>, s: &[f64], out: &mut [f64]) -> Result<()> {
    let segments = g.segments()?;
    if out.len() != 16 * s.len() {
        return Err(invalid(
            "out",
            format!("expected {} values, got {}", 16 * s.len(), out.len()),
        ));
    }
    if let Some(bad) = s.iter().position(|v| !v.is_finite()) {
        return Err(invalid(
            "s",
            format!("expected finite path parameters, s[{bad}] = {}", s[bad]),
        ));
    }
    let length = g.vertex_lam[segments];
    let any_blend = g.blend.iter().any(|t| *t > 0.0);
    for (sv, o) in s.iter().zip(out.chunks_exact_mut(16)) {
        let lam = sv.clamp(0.0, 1.0) * length;
        let i = segment_of(g.vertex_lam, lam, segments);
        let u = (lam - g.vertex_lam[i]) / g.seg_len[i];
        let (p0, dp, w) = (
            g.position(i),
            PathGeometry::vec3(g.dp, i),
            PathGeometry::vec3(g.w, i),
        );
        let mut p: [f64; 3] = std::array::from_fn(|k| p0[k] + u * dp[k]);
        let mut r = g.rotation(i);
        if w.iter().any(|c| *c != 0.0) {
            r = matmul(&r, &rotation_exp(w.map(|c| u * c)));
        }
        if any_blend {
            // The nearest via pose (by the local parameter) and its blend.
            let v = (if u > 0.5 { i + 1 } else { i }).clamp(1, segments - 1);
            let tau = g.blend.get(v - 1).copied().unwrap_or(0.0);
            let delta = lam - g.vertex_lam[v];
            if tau > 0.0 && delta.abs() < tau {
                let k = (delta + tau) * (delta + tau) / (4.0 * tau);
                let (l1, l2) = (g.seg_len[v - 1], g.seg_len[v]);
                let (d1, d2) = (PathGeometry::vec3(g.dp, v - 1), PathGeometry::vec3(g.dp, v));
                let (w1, w2) = (PathGeometry::vec3(g.w, v - 1), PathGeometry::vec3(g.w, v));
                let pv = g.position(v);
                let mut phi = [0.0; 3];
                for c in 0..3 {
                    let (a1, a2) = (d1[c] / l1, d2[c] / l2);
                    p[c] = pv[c] + a1 * delta + (a2 - a1) * k;
                    let (o1, o2) = (w1[c] / l1, w2[c] / l2);
                    phi[c] = o1 * delta + (o2 - o1) * k;
                }
                r = matmul(&g.rotation(v), &rotation_exp(phi));
            }
        }
        for row in 0..3 {
            o[4 * row..4 * row + 3].copy_from_slice(&r[row]);
            o[4 * row + 3] = p[row];
        }
        o[12..16].copy_from_slice(&[0.0, 0.0, 0.0, 1.0]);
    }
    Ok(())
}

/// Combined distance of pose pairs: `‖p_a − p_b‖ + rotation_length · θ`, with `θ`
/// the angle of `R_aᵀ R_b` from `‖R_a − R_b‖_F = 2√2 sin(θ/2)` (elementwise,
/// accurate for small angles where the trace formula loses half the digits). `a`
/// and `b` are M × 16 (4 × 4 row-major), `out` M values. The formula of the Python
/// `sixr.cartesian.geometry.rotation_angle` and `np.linalg.norm`, summed in row-major
/// order: the last bit may differ from numpy's reductions (its summation order and
/// `arcsin`), within a few ulps (tested against them).
pub fn pose_deviation(a: &[f64], b: &[f64], rotation_length: f64, out: &mut [f64]) -> Result<()> {
    if a.len() != 16 * out.len() || b.len() != a.len() {
        return Err(invalid(
            "poses",
            format!(
                "expected two arrays of {} values (M = {} poses of 4 × 4), got {} and {}",
                16 * out.len(),
                out.len(),
                a.len(),
                b.len()
            ),
        ));
    }
    let scale = 2.0 * 2f64.sqrt();
    for ((pa, pb), o) in a
        .chunks_exact(16)
        .zip(b.chunks_exact(16))
        .zip(out.iter_mut())
    {
        let (mut pos, mut rot) = (0.0, 0.0);
        for r in 0..3 {
            for c in 0..3 {
                let d = pa[4 * r + c] - pb[4 * r + c];
                rot += d * d;
            }
            let d = pa[4 * r + 3] - pb[4 * r + 3];
            pos += d * d;
        }
        let f = rot.sqrt() / scale;
        *o = pos.sqrt() + rotation_length * (2.0 * f.min(1.0).asin());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The segment data of one path, owned.
    struct Owned {
        lam: Vec<f64>,
        seg: Vec<f64>,
        poses: Vec<f64>,
        dp: Vec<f64>,
        w: Vec<f64>,
    }

    impl Owned {
        fn geometry(&self) -> PathGeometry<'_> {
            PathGeometry {
                vertex_lam: &self.lam,
                seg_len: &self.seg,
                poses: &self.poses,
                dp: &self.dp,
                w: &self.w,
                blend: &[],
            }
        }
    }

    /// A straight line along x of length 2 with a quarter turn about z (rotation
    /// length 1).
    fn line() -> Owned {
        let h = std::f64::consts::FRAC_PI_2;
        let l = 2.0 + h;
        Owned {
            lam: vec![0.0, l],
            seg: vec![l],
            poses: vec![
                1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0,
                1.0, //
                0.0, -1.0, 0.0, 2.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
            ],
            dp: vec![2.0, 0.0, 0.0],
            w: vec![0.0, 0.0, h],
        }
    }

    #[test]
    fn a_line_is_linear_in_position_and_uniform_in_angle() {
        let owned = line();
        let g = owned.geometry();
        let s = [0.0, 0.25, 0.5, 1.0, 1.5, -1.0];
        let mut out = vec![0.0; 16 * s.len()];
        sample_path(g, &s, &mut out).unwrap();
        for (k, sv) in s.iter().enumerate() {
            let u = sv.clamp(0.0, 1.0);
            let t = &out[16 * k..16 * k + 16];
            let th = u * std::f64::consts::FRAC_PI_2;
            let want = [
                th.cos(),
                -th.sin(),
                0.0,
                2.0 * u,
                th.sin(),
                th.cos(),
                0.0,
                0.0,
                0.0,
                0.0,
                1.0,
                0.0,
                0.0,
                0.0,
                0.0,
                1.0,
            ];
            for (a, b) in t.iter().zip(want) {
                assert!((a - b).abs() < 1e-15, "s = {sv}: {t:?} vs {want:?}");
            }
        }
    }

    #[test]
    fn bad_lengths_and_parameters_are_refused() {
        let owned = line();
        let g = owned.geometry();
        let mut out = vec![0.0; 16];
        let e = sample_path(g, &[f64::NAN], &mut out).unwrap_err();
        assert!(e.to_string().contains("s[0]"), "{e}");
        let e = sample_path(PathGeometry { dp: &[1.0], ..g }, &[0.5], &mut out).unwrap_err();
        assert!(e.to_string().contains("dp"), "{e}");
        let e = sample_path(g, &[0.5, 0.6], &mut out).unwrap_err();
        assert!(e.to_string().contains("out"), "{e}");
    }
}
