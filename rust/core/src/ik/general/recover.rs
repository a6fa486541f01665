//! Recovering θ1..θ6 from one real eigenvalue `x = tan((θ3 − γ)/2)`.

use super::assembly::{Arm, Reduced};
use super::lanes4;
use super::linalg::{null_vector, Square};
use super::params::{decomp_iters, EIG_EPS, SVD_EPS};
use crate::frame::Frame;
use crate::ik::angles::Cs;
use crate::trig::atan2;

/// `(C, S)` with `C² + S² = 1` minimising `Σ_k (u[k+1] C − u[k] S)²`, the homogeneous
/// form of `u[k] ∝ C^{n−k} S^k` (so `tan(θ/2) = S/C`). Exact for θ = π (C = 0), where
/// ratio formulas break down.
/// Returns the angle and its (cos, sin) pair.
fn half_angle_of_powers(u: &[f64]) -> (f64, Cs) {
    let (mut n11, mut n12, mut n22) = (0.0, 0.0, 0.0);
    for k in 0..u.len() - 1 {
        n11 += u[k + 1] * u[k + 1];
        n12 -= u[k + 1] * u[k];
        n22 += u[k] * u[k];
    }
    // The principal axis (largest eigenvalue) is at φ = ½ atan2(2 n12, n11 − n22) and
    // the null direction (C, S) = (−sin φ, cos φ) ⟂ to it, so θ = 2 atan2(S, C) =
    // 2φ + π (mod 2π): one atan2, no half-angle round trip.
    Cs::polar(n22 - n11, -2.0 * n12)
}

/// θ4, θ5 and their (cos, sin) pairs from the null vector `y[3p+q] ∝ x4^p x5^q` (a
/// rank-one 4×3 array).
pub(crate) fn theta45(y: &[f64; 12]) -> [(f64, Cs); 2] {
    let mut best = (0usize, -1.0);
    for p in 0..4 {
        let n: f64 = (0..3).map(|q| y[3 * p + q] * y[3 * p + q]).sum();
        if n > best.1 {
            best = (p, n);
        }
    }
    let u5 = [y[3 * best.0], y[3 * best.0 + 1], y[3 * best.0 + 2]];
    let u4: [f64; 4] = std::array::from_fn(|p| (0..3).map(|q| y[3 * p + q] * u5[q]).sum());
    [half_angle_of_powers(&u4), half_angle_of_powers(&u5)]
}

/// Link transform `RotX(α) TransX(a) RotZ(θ) TransZ(d)` of the normalised arm.
pub(crate) fn link(arm: &Arm, i: usize, theta: f64) -> Frame {
    Frame::rot_x(arm.alpha[i])
        * Frame::translation(arm.a[i], 0.0, 0.0)
        * Frame::rot_z(theta)
        * Frame::translation(0.0, 0.0, arm.d[i])
}

/// θ6 from θ1..θ5: `M56 = (A1⋯A5)⁻¹ T' = RotX(α5) TransX(a5) RotZ(θ6) TransZ(d6)`.
/// Only rotations matter: the first column of `RotX(−α5) R5ᵀ⋯R1ᵀ R'` (with
/// `Ri = RotX(α_{i−1}) RotZ(θi)`) is `(cos θ6, sin θ6, 0)`, so one vector is rotated
/// back through the chain instead of forming the five link frames. Takes the
/// (cos, sin) pairs of θ1..θ5.
#[inline(never)]
pub(crate) fn theta6(arm: &Arm, tp: &Frame, cs: &[Cs; 5]) -> f64 {
    let c0 = tp.rot.column(0);
    let mut v = [c0[0], c0[1], c0[2]];
    // v ← RotX(−α) v and v ← RotZ(−θ) v.
    let rot_x = |v: &mut [f64; 3], (s, c): (f64, f64)| {
        let (y, z) = (v[1], v[2]);
        v[1] = c * y + s * z;
        v[2] = -s * y + c * z;
    };
    let rot_z = |v: &mut [f64; 3], Cs { c, s }: Cs| {
        let (x, y) = (v[0], v[1]);
        v[0] = c * x + s * y;
        v[1] = -s * x + c * y;
    };
    for i in 0..5 {
        rot_x(&mut v, arm.alpha_sc[i]);
        rot_z(&mut v, cs[i]);
    }
    rot_x(&mut v, arm.alpha_sc[5]);
    atan2(v[1], v[0])
}

/// Relative distance of the 4×3 array `y` from rank one (Frobenius norm of the part
/// outside its best rank-one approximation along its largest row).
fn rank_one_defect(y: &[f64; 12]) -> f64 {
    let mut best = (0usize, -1.0);
    for p in 0..4 {
        let n: f64 = (0..3).map(|q| y[3 * p + q] * y[3 * p + q]).sum();
        if n > best.1 {
            best = (p, n);
        }
    }
    if best.1 <= 0.0 {
        return 1.0;
    }
    let u5 = [y[3 * best.0], y[3 * best.0 + 1], y[3 * best.0 + 2]];
    let (mut off, mut all) = (0.0, 0.0);
    for p in 0..4 {
        let c: f64 = (0..3).map(|q| y[3 * p + q] * u5[q]).sum::<f64>() / best.1;
        for q in 0..3 {
            let r = y[3 * p + q] - c * u5[q];
            off += r * r;
            all += y[3 * p + q] * y[3 * p + q];
        }
    }
    (off / all).sqrt()
}

/// Rank-one combinations `α ya + β yb` of a two-dimensional null space (a double or
/// near-double root: e.g. the two wrist flips of a spherical-wrist arm share θ3).
/// Every 2×2 minor of `α Ya + β Yb` is a quadratic form `c0 α² + c1 αβ + c2 β²`
/// vanishing at the same two roots, so the 18×3 matrix of their coefficients has
/// rank one: its dominant right singular vector gives the quadratic. The second
/// vector is `None` when the two coincide (a double root of the quadratic, or a
/// complex pair replaced by its real part).
fn rank_one_pair(ya: &[f64; 12], yb: &[f64; 12]) -> ([f64; 12], Option<[f64; 12]>) {
    let mut n = nalgebra::Matrix3::<f64>::zeros();
    for p1 in 0..4 {
        for p2 in p1 + 1..4 {
            for q1 in 0..3 {
                for q2 in q1 + 1..3 {
                    let (a11, a12, a21, a22) = (
                        ya[3 * p1 + q1],
                        ya[3 * p1 + q2],
                        ya[3 * p2 + q1],
                        ya[3 * p2 + q2],
                    );
                    let (b11, b12, b21, b22) = (
                        yb[3 * p1 + q1],
                        yb[3 * p1 + q2],
                        yb[3 * p2 + q1],
                        yb[3 * p2 + q2],
                    );
                    let c = nalgebra::Vector3::new(
                        a11 * a22 - a12 * a21,
                        a11 * b22 + b11 * a22 - a12 * b21 - b12 * a21,
                        b11 * b22 - b12 * b21,
                    );
                    n += c * c.transpose();
                }
            }
        }
    }
    let Some(eig) = n.try_symmetric_eigen(EIG_EPS, decomp_iters(3)) else {
        // Not converged (NaN entries): no combination.
        return (*ya, None);
    };
    let k = eig.eigenvalues.imax();
    let c = eig.eigenvectors.column(k);
    let (c0, c1, c2) = (c[0], c[1], c[2]);
    // Roots in homogeneous form; a complex pair (a split real pair) gives its real part.
    let disc = (c1 * c1 - 4.0 * c0 * c2).max(0.0).sqrt();
    let pairs = if c0.abs() >= c2.abs() {
        // α/β = (−c1 ± disc) / (2 c0)
        [(-c1 + disc, 2.0 * c0), (-c1 - disc, 2.0 * c0)]
    } else {
        // β/α = (−c1 ± disc) / (2 c2)
        [(2.0 * c2, -c1 + disc), (2.0 * c2, -c1 - disc)]
    };
    let [p0, p1] = pairs.map(|(al, be)| std::array::from_fn(|i| al * ya[i] + be * yb[i]));
    (p0, if disc > 0.0 { Some(p1) } else { None })
}

/// Rows of the 6×9 block `S(θ3) = Σ0 + cos θ3 Σc + sin θ3 Σs` (given θ3's (cos, sin)
/// pair).
fn sigma_rows(red: &Reduced, Cs { c: c3, s: s3 }: Cs) -> [[f64; 9]; 6] {
    let [s0, sc, ss] = &red.sigma;
    std::array::from_fn(|i| std::array::from_fn(|j| s0[(i, j)] + c3 * sc[(i, j)] + s3 * ss[(i, j)]))
}

/// The stacked 12×12 matrix `Σ(θ3)` of the eliminated equations ([`sigma_rows`] in
/// rows 0–5, columns 0..9, and again in rows 6–11, columns 3..12):
/// `cos²(θ3/2)·M(tan(θ3/2))` of any shifted pencil, finite also at θ3 = π.
fn sigma_stack(red: &Reduced, cs3: Cs) -> Square<12> {
    let rows = sigma_rows(red, cs3);
    let mut m = [[0.0; 12]; 12];
    for (i, row) in rows.iter().enumerate() {
        m[i][..9].copy_from_slice(row);
        m[i + 6][3..].copy_from_slice(row);
    }
    m
}

/// The null vectors of the stacked `Σ(θ3)` of four roots θ3 (given by their (cos,
/// sin) pairs; pad a short group by repeating a root), from its block structure, in
/// AVX2 lanes ([`lanes4`]). With `S = [Sa Sb Sc]` (6×3 blocks) and `y = (Y0, Y1, Y2,
/// Y3)`, the two block rows read `Sa Y0 + [Sb Sc] Z = 0` and `Sc Y3 + [Sa Sb] Z = 0`
/// with `Z = (Y1, Y2)`. Eliminating `Y0` from the first six equations and `Y3` from
/// the second (Gaussian elimination with partial pivoting on three columns) leaves
/// three equations each on `Z` alone: `Z` is the null vector of their 6×6 stack, and
/// `Y0 = −Ua⁻¹ Ca Z`, `Y3 = −Uc⁻¹ Cc Z` from the pivot rows — two 3-column
/// eliminations and a 6×6 null vector in place of the 12×12 one. `None` (use the full
/// null vector) when `Sa` or `Sc` is far from full rank (`‖S‖₁ ‖U⁻¹‖₁` above
/// [`BLOCK_COND_MAX`](crate::ik::general::BLOCK_COND_MAX)).
pub(crate) fn null_vectors4(red: &Reduced, cs: &[Cs; 4]) -> [Option<[f64; 12]>; 4] {
    let (c3, s3): ([f64; 4], [f64; 4]) = (cs.map(|t| t.c), cs.map(|t| t.s));
    let [s0, sc, ss] = &red.sigma;
    // The rows of `sigma_rows`, lane by lane (the same operations); loops, not
    // nested `from_fn`, which copied its temporaries.
    let mut s4 = [[[0.0; 4]; 9]; 6];
    for (i, row) in s4.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            let (a, b, c) = (s0[(i, j)], sc[(i, j)], ss[(i, j)]);
            for l in 0..4 {
                x[l] = a + c3[l] * b + s3[l] * c;
            }
        }
    }
    lanes4::structured_null_vectors(&s4)
}

/// The DH angles θ (not joint values) for a real root θ3: one set, plus the two
/// rank-one combinations of the two-dimensional near-null space of `Σ(θ3)` when the
/// null vector is not rank one (double or near-double root; one when the two
/// coincide). Returns the number written to `out`. Takes θ3's (cos, sin) pair and
/// its structured null vector from [`null_vectors4`] (`None`: the 12×12 inverse
/// iteration).
pub(crate) fn angles(
    red: &Reduced,
    th3: f64,
    cs3: Cs,
    y: Option<[f64; 12]>,
    arm: &Arm,
    tp: &Frame,
    out: &mut [[f64; 6]; 3],
) -> usize {
    // The 12×12 stack only where the structured null vector declined or the null
    // space is two-dimensional, made once.
    let mut stack = None;
    let y = y.unwrap_or_else(|| null_vector(stack.get_or_insert_with(|| sigma_stack(red, cs3))));
    let mut ys = [y; 3];
    let n = if rank_one_defect(&y) < 1e-5 {
        1
    } else {
        let m = stack.unwrap_or_else(|| sigma_stack(red, cs3));
        let mm = nalgebra::SMatrix::<f64, 12, 12>::from_fn(|i, j| m[i][j]);
        let Some(svd) = mm.try_svd(false, true, SVD_EPS, decomp_iters(12)) else {
            return 0;
        };
        let Some(vt) = svd.v_t else {
            return 0;
        };
        let sv = svd.singular_values;
        let mut idx: [usize; 12] = std::array::from_fn(|i| i);
        idx.sort_unstable_by(|&a, &b| sv[a].total_cmp(&sv[b]));
        let ya: [f64; 12] = std::array::from_fn(|i| vt[(idx[0], i)]);
        let yb: [f64; 12] = std::array::from_fn(|i| vt[(idx[1], i)]);
        // Identical combinations would only be polished twice.
        let (p0, p1) = rank_one_pair(&ya, &yb);
        ys[1] = p0;
        match p1 {
            Some(p1) => {
                ys[2] = p1;
                3
            }
            None => 2,
        }
    };
    for k in 0..n {
        let [(th4, cs4), (th5, cs5)] = theta45(&ys[k]);
        let [(th1, cs1), (th2, cs2)] = red.theta12(cs3, cs4, cs5);
        let th6 = theta6(arm, tp, &[cs1, cs2, cs3, cs4, cs5]);
        out[k] = [th1, th2, th3, th4, th5, th6];
    }
    n
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The structured null vector of one 6×9 block `S` (all four lanes the same).
    fn structured_null_vector(s: &[[f64; 9]; 6]) -> Option<[f64; 12]> {
        lanes4::structured_null_vectors(&s.map(|row| row.map(|v| [v; 4])))[0]
    }

    /// A random 6×9 `S` whose stacked `Σ` has the exact null vector `y[3p+q] = x4^p
    /// x5^q` (each random row projected off `y[0..9]`; `y[3..12] = x4 y[0..9]`), and
    /// that `y` normalised.
    fn singular_stack(rng: &mut ChaCha8Rng, x4: f64, x5: f64) -> ([[f64; 9]; 6], [f64; 12]) {
        let y: [f64; 12] =
            std::array::from_fn(|i| x4.powi((i / 3) as i32) * x5.powi((i % 3) as i32));
        let ya: [f64; 9] = std::array::from_fn(|j| y[j]);
        let dot = |a: &[f64; 9], b: &[f64; 9]| a.iter().zip(b).map(|(p, q)| p * q).sum::<f64>();
        let na = dot(&ya, &ya).sqrt();
        let e = ya.map(|v| v / na);
        let s = std::array::from_fn(|_| {
            let r: [f64; 9] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
            let c = dot(&r, &e);
            std::array::from_fn(|j| r[j] - c * e[j])
        });
        let n = y.iter().map(|v| v * v).sum::<f64>().sqrt();
        (s, y.map(|v| v / n))
    }

    fn stack(s: &[[f64; 9]; 6]) -> Square<12> {
        let mut m = [[0.0; 12]; 12];
        for i in 0..6 {
            for j in 0..9 {
                m[i][j] = s[i][j];
                m[i + 6][j + 3] = s[i][j];
            }
        }
        m
    }

    /// The block-structured null vector against the constructed one and against the
    /// 12×12 inverse iteration, over x4, x5 from 0 to ±60 (θ near π).
    #[test]
    fn structured_null_vector_matches_constructed_and_full() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut declined = 0;
        for k in 0..400 {
            let big = if k % 4 == 0 { 60.0 } else { 2.0 };
            let (x4, x5) = (rng.random_range(-big..big), rng.random_range(-2.0..2.0));
            let (s, want) = singular_stack(&mut rng, x4, x5);
            let full = null_vector(&stack(&s));
            let Some(got) = structured_null_vector(&s) else {
                declined += 1;
                continue;
            };
            for (name, other) in [("constructed", want), ("12×12", full)] {
                let c: f64 = got.iter().zip(&other).map(|(a, b)| a * b).sum();
                assert!(
                    (1.0 - c.abs()) < 1e-12,
                    "case {k} (x4 {x4}, x5 {x5}): |cos| = {} against the {name}",
                    c.abs()
                );
            }
            let m = stack(&s);
            let res = m
                .iter()
                .map(|row| row.iter().zip(&got).map(|(a, b)| a * b).sum::<f64>().abs())
                .fold(0.0, f64::max);
            assert!(res < 1e-13, "case {k}: ‖Σ y‖∞ = {res:e}");
        }
        assert!(declined < 20, "{declined} of 400 declined");
    }

    /// A rank-deficient first block (column 2 = 2 × column 0): declined, so that
    /// the caller takes the full 12×12 null vector.
    #[test]
    fn structured_null_vector_declines_a_rank_deficient_block() {
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        let (mut s, _) = singular_stack(&mut rng, 0.7, -0.4);
        for row in &mut s {
            row[2] = 2.0 * row[0];
        }
        assert!(structured_null_vector(&s).is_none());
        let (mut s, _) = singular_stack(&mut rng, 0.7, -0.4);
        for row in &mut s {
            row[8] = 0.0;
        }
        assert!(structured_null_vector(&s).is_none());
    }

    /// θ6 recovered from FK-made `T'` of a general normalised arm, against the
    /// joint value that made it (the link frames of [`link`] are the reference).
    #[test]
    fn theta6_from_the_rotation_chain() {
        let arm = Arm::new(
            [0.3, -1.1, 0.7, 1.9, -0.6, 2.2],
            [0.1, 0.5, -0.2, 0.3, 0.15, -0.25],
            [0.4, -0.1, 0.2, 0.6, -0.3, 0.35],
            [0.0; 6],
        );
        for k in 0..10 {
            let th: [f64; 6] = std::array::from_fn(|i| ((k * 6 + i) as f64 * 1.37).sin() * 3.1);
            let mut tp = Frame::IDENTITY;
            for (i, &t) in th.iter().enumerate() {
                tp = tp * link(&arm, i, t);
            }
            let got = theta6(&arm, &tp, &std::array::from_fn(|i| Cs::of(th[i])));
            let d = (got - th[5]).rem_euclid(2.0 * std::f64::consts::PI);
            let d = d.min(2.0 * std::f64::consts::PI - d);
            assert!(d < 1e-13, "pose {k}: θ6 {got} vs {}", th[5]);
        }
    }

    #[test]
    fn half_angles_from_power_vectors_including_pi() {
        for th in [0.0, 0.4, -1.3, 2.9, std::f64::consts::PI, -3.1] {
            let (s, c) = (th / 2.0f64).sin_cos();
            let u4 = [c * c * c, c * c * s, c * s * s, s * s * s].map(|v| v * -2.7);
            let u5 = [c * c, c * s, s * s];
            for (got, cs) in [half_angle_of_powers(&u4), half_angle_of_powers(&u5)] {
                assert!((cs.c - got.cos()).abs() < 1e-14 && (cs.s - got.sin()).abs() < 1e-14);
                let d = (got - th).rem_euclid(2.0 * std::f64::consts::PI);
                let d = d.min(2.0 * std::f64::consts::PI - d);
                assert!(d < 1e-14, "θ = {th}: got {got}");
            }
        }
    }
}
