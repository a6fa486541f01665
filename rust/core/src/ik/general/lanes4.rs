//! Four at a time, lane `l` of every array holding item `l`: the structured null
//! vectors of back-substitution (`recover::null_vectors4`, four roots) and the
//! polish's evaluation of four candidates ([`evaluate4`]: det J̃, the
//! conditioning flag, the LU for a Newton step).
//!
//! Per item these are short chains of dependent operations (pivot search, division,
//! square root): one item leaves most of the core idle, four in lanes fill its
//! vectors. Every lane performs the operations of the scalar algorithm in their
//! order; its branches (pivot choice, row swap, a zero pivot, a failed
//! normalisation) become per-lane selections. So the results are bit-identical to one
//! at a time: the lane kernels are tested bit for bit against
//! [`super::linalg::null_vector`], `Lu::determinant`, `cond2_bound` and `Lu::solve`,
//! and the general solver's solutions on 60 arms × 200 poses did not change by a bit
//! when the per-item code was replaced.

use crate::ik::general::params::BLOCK_COND_MAX;
use crate::simd::{avx2_dispatch, Mask, L4};

#[inline(always)]
fn lanes(f: impl Fn(usize) -> f64) -> L4 {
    std::array::from_fn(f)
}

/// Lane-wise `if m { a } else { b }`.
#[inline(always)]
fn select(m: Mask<4>, a: L4, b: L4) -> L4 {
    std::array::from_fn(|l| if m[l] { a[l] } else { b[l] })
}

/// Swaps `a` and `b` in the lanes where `m` holds.
#[inline(always)]
fn swap_where(m: Mask<4>, a: &mut L4, b: &mut L4) {
    let (x, y) = (*a, *b);
    *a = select(m, y, x);
    *b = select(m, x, y);
}

/// 1-norm per lane: column sums accumulated row by row, then their maximum (the
/// operations of [`super::linalg::norm1`]).
#[inline(always)]
fn norm1<const C: usize, const R: usize>(m: &[[L4; C]; R]) -> L4 {
    let mut col = [[0.0; 4]; C];
    for row in m {
        for (c, x) in col.iter_mut().zip(row) {
            for l in 0..4 {
                c[l] += x[l].abs();
            }
        }
    }
    lanes(|l| col.iter().fold(0.0, |m: f64, c| f64::max(m, c[l])))
}

/// Partial pivoting on column `k` of `rows[k..]`: per lane, the first row with the
/// largest |entry| (the scalar `if |a[i][k]| > |a[piv][k]|` scan), swapped into row
/// `k`. Returns the chosen row index per lane (as f64).
#[inline(always)]
fn pivot<const C: usize, const R: usize>(rows: &mut [[L4; C]; R], k: usize) -> L4 {
    let mut best = lanes(|l| rows[k][k][l].abs());
    let mut piv = [k as f64; 4];
    for i in k + 1..R {
        for l in 0..4 {
            let v = rows[i][k][l].abs();
            if v > best[l] {
                best[l] = v;
                piv[l] = i as f64;
            }
        }
    }
    // At most one i matches per lane, so row k takes that row's old contents.
    for i in k + 1..R {
        let m: Mask<4> = std::array::from_fn(|l| piv[l] == i as f64);
        if m.iter().any(|&b| b) {
            let (top, rest) = rows.split_at_mut(i);
            for (a, b) in top[k].iter_mut().zip(rest[0].iter_mut()) {
                swap_where(m, a, b);
            }
        }
    }
    piv
}

/// Three unknowns eliminated from six equations in nine (see [`eliminate3`]).
struct Eliminated {
    /// Inverse of the 3×3 upper triangular pivot block `U` (NaN or ∞ entries when
    /// singular).
    u_inv: [[L4; 3]; 3],
    /// The pivot rows' last six columns `C`: the three unknowns are `−U⁻¹ C z`.
    pivot_tail: [[L4; 6]; 3],
    /// The three reduced equations on the last six unknowns `z`.
    reduced: [[L4; 6]; 3],
}

/// The first three unknowns eliminated from six equations (rows `[b | c]`, `b` their
/// first three columns) by Gaussian elimination with partial pivoting.
#[inline(always)]
fn eliminate3(mut rows: [[L4; 9]; 6]) -> Eliminated {
    for k in 0..3 {
        pivot(&mut rows, k);
        let inv = lanes(|l| 1.0 / rows[k][k][l]);
        let p = rows[k];
        for row in &mut rows[k + 1..] {
            let f = lanes(|l| row[k][l] * inv[l]);
            for (x, pj) in row.iter_mut().zip(&p) {
                for l in 0..4 {
                    x[l] -= f[l] * pj[l];
                }
            }
        }
    }
    let u = |i: usize, j: usize| rows[i][j];
    let d: [L4; 3] = std::array::from_fn(|k| lanes(|l| 1.0 / u(k, k)[l]));
    let (u01, u02, u12, u11) = (u(0, 1), u(0, 2), u(1, 2), u(1, 1));
    let z = [0.0; 4];
    let u_inv = [
        [
            d[0],
            lanes(|l| -u01[l] * d[0][l] * d[1][l]),
            lanes(|l| (u01[l] * u12[l] - u02[l] * u11[l]) * d[0][l] * d[1][l] * d[2][l]),
        ],
        [z, d[1], lanes(|l| -u12[l] * d[1][l] * d[2][l])],
        [z, z, d[2]],
    ];
    let tail = |i: usize| -> [L4; 6] { std::array::from_fn(|j| rows[i][3 + j]) };
    Eliminated {
        u_inv,
        pivot_tail: [tail(0), tail(1), tail(2)],
        reduced: [tail(3), tail(4), tail(5)],
    }
}

/// LU factors `P A = L U` of four `N×N` matrices with partial pivoting (lanes), as
/// [`super::linalg::Lu`]'s factorisation for `N < 10` (rows with a zero multiplier
/// are updated by `x − 0·p = x` instead of skipped: the same for finite `p`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Lu4<const N: usize> {
    /// `L` (unit lower, below the diagonal) and `U` (on and above it).
    lu: [[L4; N]; N],
    /// Row `i` of `P A` is row `perm[i]` of `A` (as f64).
    perm: [L4; N],
    /// Sign of the permutation.
    sign: L4,
}

#[inline(always)]
fn factor<const N: usize>(a: [[L4; N]; N]) -> Lu4<N> {
    let mut lu = a;
    let mut perm: [L4; N] = std::array::from_fn(|i| [i as f64; 4]);
    let mut sign = [1.0; 4];
    for k in 0..N {
        let piv = pivot(&mut lu, k);
        for l in 0..4 {
            if piv[l] != k as f64 {
                sign[l] = -sign[l];
            }
        }
        // The permutation follows the row swaps (the scalar `perm.swap(piv, k)`).
        for i in k + 1..N {
            let m: Mask<4> = std::array::from_fn(|l| piv[l] == i as f64);
            let (top, rest) = perm.split_at_mut(i);
            swap_where(m, &mut top[k], &mut rest[0]);
        }
        let d = lu[k][k];
        let nz: [bool; 4] = std::array::from_fn(|l| d[l] != 0.0);
        let inv = lanes(|l| 1.0 / d[l]);
        let p = lu[k];
        for row in &mut lu[k + 1..] {
            let f = lanes(|l| row[k][l] * inv[l]);
            // The scalar code skips rows with f = 0 and pivots d = 0; x − 0·p = x
            // for finite p, so only the zero pivot needs a selection.
            let f_eff = select(nz, f, [0.0; 4]);
            row[k] = select(nz, f, row[k]);
            for (x, pj) in row[k + 1..].iter_mut().zip(&p[k + 1..]) {
                for l in 0..4 {
                    x[l] -= f_eff[l] * pj[l];
                }
            }
        }
    }
    Lu4 { lu, perm, sign }
}

impl<const N: usize> Lu4<N> {
    /// `1 / U[k][k]` per lane.
    #[inline(always)]
    fn inv_diag(&self) -> [L4; N] {
        std::array::from_fn(|k| lanes(|l| 1.0 / self.lu[k][k][l]))
    }

    /// Pivots smaller than `tiny` (per lane, in absolute value) become ±`tiny`
    /// ([`super::linalg::Lu::regularise`]).
    #[inline(always)]
    fn regularise(&mut self, tiny: L4) {
        for k in 0..N {
            for l in 0..4 {
                let u = self.lu[k][k][l];
                if u.abs() < tiny[l] {
                    self.lu[k][k][l] = if u < 0.0 { -tiny[l] } else { tiny[l] };
                }
            }
        }
    }

    /// `U x = b` in place, every lane (`inv_diag` from [`Lu4::inv_diag`]; the
    /// operations of `Lu::back_substitute`).
    #[inline(always)]
    fn back_substitute(&self, x: &mut [L4; N], inv_diag: &[L4; N]) {
        for i in (0..N).rev() {
            let mut s = x[i];
            for j in (i + 1..N).rev() {
                for l in 0..4 {
                    s[l] -= self.lu[i][j][l] * x[j][l];
                }
            }
            x[i] = lanes(|l| s[l] * inv_diag[i][l]);
        }
    }

    /// `A x = b` in place, every lane (the operations of `Lu::solve`).
    #[inline(always)]
    fn solve(&self, x: &mut [L4; N], inv_diag: &[L4; N]) {
        // Pᵀ: row i of P A is row perm[i] of A.
        let mut t = [[0.0; 4]; N];
        for (i, ti) in t.iter_mut().enumerate() {
            for l in 0..4 {
                ti[l] = x[self.perm[i][l] as usize][l];
            }
        }
        for i in 0..N {
            let mut s = t[i];
            for j in 0..i {
                for l in 0..4 {
                    s[l] -= self.lu[i][j][l] * t[j][l];
                }
            }
            t[i] = s;
        }
        self.back_substitute(&mut t, inv_diag);
        *x = t;
    }

    /// Solves `A x = b` in place for lane `l` ([`super::linalg::Lu::solve`]'s
    /// operations in their order).
    pub(crate) fn solve_lane(&self, l: usize, b: &mut [f64; N]) {
        let lu = |i: usize, j: usize| self.lu[i][j][l];
        let mut x: [f64; N] = std::array::from_fn(|i| b[self.perm[i][l] as usize]);
        for i in 0..N {
            let mut s = x[i];
            for j in 0..i {
                s -= lu(i, j) * x[j];
            }
            x[i] = s;
        }
        for i in (0..N).rev() {
            let mut s = x[i];
            for j in (i + 1..N).rev() {
                s -= lu(i, j) * x[j];
            }
            x[i] = s * (1.0 / lu(i, i));
        }
        *b = x;
    }
}

/// [`super::linalg::null_vector`] of `N×N` matrices in lanes (N < 10: the
/// factorisation's small-matrix path): LU with partial pivoting, the pivots
/// regularised, `U x = x0`, normalise, a full solve, normalise.
#[inline(always)]
fn null_vector<const N: usize>(a: &[[L4; N]; N]) -> [L4; N] {
    let n1 = norm1(a);
    let scale = lanes(|l| n1[l].max(f64::MIN_POSITIVE));
    let mut lu = factor(*a);
    lu.regularise(lanes(|l| scale[l] * 1e-300_f64.max(f64::EPSILON * 1e-3)));
    let inv_diag = lu.inv_diag();
    let mut x: [L4; N] = std::array::from_fn(|i| [1.0 + 0.3 * ((i * 7 % 11) as f64) / 11.0; 4]);
    // Lanes whose normalisation failed keep their vector and stop (the scalar break).
    let mut live = [true; 4];
    for step in 0..2 {
        let mut y = x;
        if step == 0 {
            lu.back_substitute(&mut y, &inv_diag);
        } else {
            lu.solve(&mut y, &inv_diag);
        }
        let n = lanes(|l| y.iter().map(|v| v[l] * v[l]).sum::<f64>().sqrt());
        for l in 0..4 {
            if !live[l] {
                continue;
            }
            for (xi, yi) in x.iter_mut().zip(&y) {
                xi[l] = yi[l];
            }
            if !(n[l].is_finite() && n[l] > 0.0) {
                live[l] = false;
                continue;
            }
            let inv = 1.0 / n[l];
            for xi in x.iter_mut() {
                xi[l] *= inv;
            }
        }
    }
    x
}

/// Determinant, conditioning flag and LU factors of four 6×6 matrices (lanes).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Eval4 {
    /// `det A` per lane.
    pub det: L4,
    /// `1 / √(κ₁ κ∞) < TWIN_SIGMA` per lane (the bound of
    /// [`super::linalg::cond2_bound`]).
    pub weak: Mask<4>,
    /// The factors, for a Newton step ([`Lu4::solve_lane`]).
    pub lu: Lu4<6>,
}

avx2_dispatch!(
    /// The general polish's evaluation of four normalised Jacobians `J̃` (lanes):
    /// `det J̃` and whether `σ_min/σ_max` may be below `twin_sigma`, by
    /// [`super::linalg::Lu`], `Lu::inverse` and `cond2_bound`'s operations in their
    /// order (so bit-identical per lane). Compiled for AVX2 where available.
    pub(crate) fn evaluate4[](a: &[[L4; 6]; 6], twin_sigma: f64) -> Eval4 = evaluate4_impl
);

#[inline(always)]
fn evaluate4_impl(a: &[[L4; 6]; 6], twin_sigma: f64) -> Eval4 {
    const N: usize = 6;
    let lu = factor(*a);
    let det = lanes(|l| (0..N).fold(lu.sign[l], |d, k| d * lu.lu[k][k][l]));
    let inv_diag = lu.inv_diag();
    // A⁻¹: the permuted identity through the substitutions (rows of N, lanes).
    let mut y: [[L4; N]; N] = std::array::from_fn(|i| {
        std::array::from_fn(|j| lanes(|l| f64::from(lu.perm[i][l] == j as f64)))
    });
    for i in 0..N {
        let mut acc = y[i];
        for j in 0..i {
            let f = lu.lu[i][j];
            for (x, b) in acc.iter_mut().zip(&y[j]) {
                for l in 0..4 {
                    x[l] -= f[l] * b[l];
                }
            }
        }
        y[i] = acc;
    }
    for i in (0..N).rev() {
        let mut acc = y[i];
        for j in (i + 1..N).rev() {
            let f = lu.lu[i][j];
            for (x, b) in acc.iter_mut().zip(&y[j]) {
                for l in 0..4 {
                    x[l] -= f[l] * b[l];
                }
            }
        }
        for x in acc.iter_mut() {
            for l in 0..4 {
                x[l] *= inv_diag[i][l];
            }
        }
        y[i] = acc;
    }
    // cond2_bound per lane: ‖·‖₁ and ‖·‖∞ (row sums) of A⁻¹ and A.
    let (n1_inv, n1_a) = (norm1(&y), norm1(a));
    let weak = std::array::from_fn(|l| {
        let mut row_max: f64 = 0.0;
        for r in &y {
            let s: f64 = r.iter().map(|x| x[l].abs()).sum();
            if !s.is_finite() {
                // Also a NaN entry (which `max` would skip): κ = ∞.
                return 0.0 < twin_sigma;
            }
            row_max = row_max.max(s);
        }
        let col_max = n1_inv[l];
        let norm_inf = a
            .iter()
            .map(|r| r.iter().map(|x| x[l].abs()).sum::<f64>())
            .fold(0.0, f64::max);
        let c = (n1_a[l] * norm_inf * col_max * row_max).sqrt();
        let c = if c.is_finite() { c } else { f64::INFINITY };
        1.0 / c < twin_sigma
    });
    Eval4 { det, weak, lu }
}

avx2_dispatch!(
    /// The structured null vectors of four stacked `Σ(θ3)` (rows of the 6×9 blocks
    /// `S`, lane l = root l); `None` in a lane whose block `Sa` or `Sc` is far from
    /// full rank. Compiled for AVX2 where available.
    pub(crate) fn structured_null_vectors[](s: &[[L4; 9]; 6]) -> [Option<[f64; 12]>; 4] = structured_impl
);

#[inline(always)]
fn structured_impl(s: &[[L4; 9]; 6]) -> [Option<[f64; 12]>; 4] {
    let norm_s = norm1(s);
    let ea = eliminate3(*s);
    // Second block row: columns (Sc | Sa Sb) for unknowns (Y3 | Y1 Y2).
    let mut rot = [[[0.0; 4]; 9]; 6];
    for (r, row) in rot.iter_mut().zip(s) {
        r[..3].copy_from_slice(&row[6..]);
        r[3..].copy_from_slice(&row[..6]);
    }
    let ec = eliminate3(rot);
    let inv_norm = |e: &Eliminated, l: usize| {
        (0..3)
            .map(|j| (0..=j).map(|i| e.u_inv[i][j][l].abs()).sum::<f64>())
            .fold(
                0.0,
                |m: f64, c| if c.is_nan() { f64::INFINITY } else { m.max(c) },
            )
    };
    let ok: [bool; 4] = std::array::from_fn(|l| {
        norm_s[l] * inv_norm(&ea, l) <= BLOCK_COND_MAX
            && norm_s[l] * inv_norm(&ec, l) <= BLOCK_COND_MAX
    });
    let [a0, a1, a2] = ea.reduced;
    let [c0, c1, c2] = ec.reduced;
    let k: [[L4; 6]; 6] = [a0, a1, a2, c0, c1, c2];
    let z = null_vector(&k);
    // −U⁻¹ (C z).
    let solve = |e: &Eliminated, l: usize| -> [f64; 3] {
        let t: [f64; 3] =
            std::array::from_fn(|i| (0..6).map(|j| e.pivot_tail[i][j][l] * z[j][l]).sum());
        std::array::from_fn(|i| -(i..3).map(|j| e.u_inv[i][j][l] * t[j]).sum::<f64>())
    };
    std::array::from_fn(|l| {
        if !ok[l] {
            return None;
        }
        let y0 = solve(&ea, l);
        let y3 = solve(&ec, l);
        let mut y = [0.0; 12];
        y[..3].copy_from_slice(&y0);
        for j in 0..6 {
            y[3 + j] = z[j][l];
        }
        y[9..].copy_from_slice(&y3);
        let n = y.iter().map(|v| v * v).sum::<f64>().sqrt();
        (n.is_finite() && n > 0.0).then(|| {
            let inv = 1.0 / n;
            y.map(|v| v * inv)
        })
    })
}

#[cfg(test)]
mod tests {
    use super::super::linalg::Square;
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Lane `l` of four matrices.
    fn lane<const N: usize>(a: &[[L4; N]; N], l: usize) -> Square<N> {
        std::array::from_fn(|i| std::array::from_fn(|j| a[i][j][l]))
    }

    /// The polish's evaluation in lanes against the scalar one (determinant, the
    /// cond2 bound's flag, a solve), bit for bit: random 6×6 matrices scaled so that
    /// some are weak, one lane exactly singular, one with a zero column.
    #[test]
    fn evaluations_in_lanes_match_scalar_bit_for_bit() {
        use super::super::linalg::{cond2_bound, Lu};
        let mut rng = ChaCha8Rng::seed_from_u64(13);
        let mut weak = 0;
        for case in 0..300 {
            let mut a = [[[0.0; 4]; 6]; 6];
            for row in a.iter_mut() {
                for x in row.iter_mut() {
                    *x = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
                }
            }
            // Lane 0: one column shrunk by up to 1e-6 (weak for small factors).
            let shrink = 10f64.powf(-6.0 * rng.random_range(0.0..1.0));
            for row in a.iter_mut() {
                row[3][0] *= shrink;
            }
            for j in 0..6 {
                a[5][j][1] = a[0][j][1] - 2.0 * a[2][j][1];
                a[j][0][2] = 0.0;
            }
            let ev = evaluate4(&a, 1e-3);
            for l in 0..4 {
                let m = lane(&a, l);
                let lu = Lu::new(m);
                assert_eq!(
                    ev.det[l].to_bits(),
                    lu.determinant().to_bits(),
                    "case {case} lane {l}"
                );
                let w = 1.0 / cond2_bound(&m, &lu) < 1e-3;
                assert_eq!(ev.weak[l], w, "case {case} lane {l}");
                weak += usize::from(w);
                let b: [f64; 6] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
                let (mut x1, mut x2) = (b, b);
                lu.solve(&mut x1);
                ev.lu.solve_lane(l, &mut x2);
                assert_eq!(
                    x1.map(f64::to_bits),
                    x2.map(f64::to_bits),
                    "case {case} lane {l}"
                );
            }
        }
        assert!(weak > 600 && weak < 1200, "{weak} weak of 1200");
    }

    /// The portable build of the four-root kernel against the dispatched (AVX2)
    /// one, bit for bit, on random blocks with an exact null vector per lane.
    #[test]
    fn portable_and_dispatched_kernels_agree_bit_for_bit() {
        let mut rng = ChaCha8Rng::seed_from_u64(12);
        for case in 0..200 {
            let s: [[L4; 9]; 6] = std::array::from_fn(|_| {
                std::array::from_fn(|_| std::array::from_fn(|_| rng.random_range(-1.0..1.0)))
            });
            let (a, b) = (structured_impl(&s), structured_null_vectors(&s));
            for l in 0..4 {
                let bits = |y: Option<[f64; 12]>| y.map(|v| v.map(f64::to_bits));
                assert_eq!(bits(a[l]), bits(b[l]), "case {case} lane {l}");
            }
        }
    }

    /// Lanes against the scalar null vector, bit for bit, on random 6×6 matrices
    /// made nearly singular (and one lane exactly singular, one with a zero column).
    #[test]
    fn null_vector_lanes_match_scalar_bit_for_bit() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        for case in 0..200 {
            let mut a = [[[0.0; 4]; 6]; 6];
            for row in a.iter_mut() {
                for x in row.iter_mut() {
                    *x = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
                }
            }
            // Lane 1: row 5 = row 0 + row 1 (singular); lane 2: column 0 zero.
            for j in 0..6 {
                a[5][j][1] = a[0][j][1] + a[1][j][1];
                a[j][0][2] = 0.0;
            }
            let got = null_vector(&a);
            for l in 0..4 {
                let want = super::super::linalg::null_vector(&lane(&a, l));
                for i in 0..6 {
                    assert_eq!(
                        got[i][l].to_bits(),
                        want[i].to_bits(),
                        "case {case} lane {l} entry {i}: {} vs {}",
                        got[i][l],
                        want[i]
                    );
                }
            }
        }
    }
}
