//! A small banded linear solver (Gaussian elimination with partial pivoting) for the
//! spline systems: tridiagonal for the continuous-acceleration cubic, bandwidth ≤ p
//! for B-spline interpolation. Cost O(N · kl · (kl + ku)) per right-hand side.
//!
//! [`solve_tridiagonal`] is the tridiagonal case without the band's index arithmetic:
//! the same operations as [`Band::solve`] (row interchanges included), so the same
//! result bit for bit.

use crate::error::{Error, Result};

/// A square band matrix: entry (i, j) is stored when `-kl <= j - i <= ku + kl` (the
/// upper part has room for the fill-in of row interchanges).
#[derive(Debug, Clone)]
pub(crate) struct Band {
    n: usize,
    kl: usize,
    ku: usize,
    w: usize,
    ab: Vec<f64>,
}

impl Band {
    /// An N × N zero matrix with lower bandwidth `kl` and upper bandwidth `ku`.
    pub(crate) fn new(n: usize, kl: usize, ku: usize) -> Self {
        let w = 2 * kl + ku + 1;
        Self {
            n,
            kl,
            ku,
            w,
            ab: vec![0.0; n * w],
        }
    }

    fn idx(&self, i: usize, j: usize) -> Option<usize> {
        let off = j as isize - i as isize + self.kl as isize;
        (i < self.n && j < self.n && off >= 0 && (off as usize) < self.w)
            .then(|| i * self.w + off as usize)
    }

    fn get(&self, i: usize, j: usize) -> f64 {
        self.idx(i, j).map_or(0.0, |k| self.ab[k])
    }

    /// Sets entry (i, j); it must lie inside the declared band.
    pub(crate) fn set(&mut self, i: usize, j: usize, v: f64) -> Result<()> {
        let off = j as isize - i as isize;
        if off < -(self.kl as isize) || off > self.ku as isize {
            return Err(internal("band matrix entry outside its declared band"));
        }
        match self.idx(i, j) {
            Some(k) => {
                self.ab[k] = v;
                Ok(())
            }
            None => Err(internal("band matrix entry out of range")),
        }
    }

    /// Solves `A X = B` in place for `B` of N rows × `m` columns (row-major); the
    /// matrix is destroyed. A zero pivot (singular system) is an error.
    pub(crate) fn solve(mut self, b: &mut [f64], m: usize) -> Result<()> {
        let n = self.n;
        if b.len() != n * m {
            return Err(internal("band solve: right-hand side has the wrong size"));
        }
        let reach = self.kl + self.ku;
        for k in 0..n {
            let rmax = (k + self.kl).min(n - 1);
            let mut p = k;
            let mut best = self.get(k, k).abs();
            for r in k + 1..=rmax {
                let v = self.get(r, k).abs();
                if v > best {
                    best = v;
                    p = r;
                }
            }
            if best == 0.0 || !best.is_finite() {
                return Err(internal("band solve: singular system"));
            }
            let cmax = (k + reach).min(n - 1);
            if p != k {
                for j in k..=cmax {
                    if let (Some(a), Some(c)) = (self.idx(k, j), self.idx(p, j)) {
                        self.ab.swap(a, c);
                    }
                }
                for c in 0..m {
                    b.swap(k * m + c, p * m + c);
                }
            }
            let pivot = self.get(k, k);
            for r in k + 1..=rmax {
                let f = self.get(r, k) / pivot;
                if f == 0.0 {
                    continue;
                }
                for j in k..=cmax {
                    let v = self.get(r, j) - f * self.get(k, j);
                    if let Some(i) = self.idx(r, j) {
                        self.ab[i] = v;
                    }
                }
                for c in 0..m {
                    b[r * m + c] -= f * b[k * m + c];
                }
            }
        }
        for k in (0..n).rev() {
            let cmax = (k + reach).min(n - 1);
            let pivot = self.get(k, k);
            for c in 0..m {
                let mut s = b[k * m + c];
                for j in k + 1..=cmax {
                    s -= self.get(k, j) * b[j * m + c];
                }
                b[k * m + c] = s / pivot;
            }
        }
        Ok(())
    }
}

/// Solves the tridiagonal system `lower[i] x[i−1] + diag[i] x[i] + upper[i] x[i+1] =
/// b[i]` (N rows; `lower[0]` and `upper[N−1]` are ignored) in place for `b` of N rows
/// × `m` columns (row-major). A zero or non-finite pivot (singular system) is an
/// error.
///
/// Bit for bit the result of [`Band::solve`] on the same matrix: its elimination with
/// partial pivoting specialised to one lower diagonal, with the same row
/// interchanges (`|lower[k+1]|` larger than the reduced `|diag[k]|`), the one fill-in
/// entry per row they create, and the band's zero fill-in terms kept where they can
/// change a result (`u − f · 0`, and the `0 · x[k+2]` of the back substitution, which
/// flip the sign of a zero or turn an infinity into NaN). Cost per row: one division
/// and a few operations on the matrix, then 2 + 5 per right-hand-side column, without
/// the band's index arithmetic.
pub(crate) fn solve_tridiagonal(
    lower: &[f64],
    diag: &[f64],
    upper: &[f64],
    b: &mut [f64],
    m: usize,
) -> Result<()> {
    let n = diag.len();
    if lower.len() != n || upper.len() != n || b.len() != n * m {
        return Err(internal("tridiagonal solve: inconsistent sizes"));
    }
    if n == 0 {
        return Ok(());
    }
    let singular = || internal("band solve: singular system");
    // Row k after its elimination step: pivot, first and second upper entries.
    let mut pivots = vec![0.0; n];
    let mut up1 = vec![0.0; n];
    let mut up2 = vec![0.0; n];
    // Row k before its step: its diagonal and upper entry (its fill-in is still 0).
    let (mut dk, mut uk) = (diag[0], upper[0]);
    for k in 0..n {
        if k + 1 == n {
            let best = dk.abs();
            if best == 0.0 || !best.is_finite() {
                return Err(singular());
            }
            pivots[k] = dk;
            break;
        }
        let (l, d1, v1) = (lower[k + 1], diag[k + 1], upper[k + 1]);
        let swap = l.abs() > dk.abs();
        let best = if swap { l.abs() } else { dk.abs() };
        if best == 0.0 || !best.is_finite() {
            return Err(singular());
        }
        // Rows k and k + 1 as (k, k+1, k+2) entries after the interchange, if any.
        let ((pk, u1, u2), (ln, mut dn, mut vn)) = if swap {
            let (head, tail) = b.split_at_mut((k + 1) * m);
            head[k * m..].swap_with_slice(&mut tail[..m]);
            ((l, d1, v1), (dk, uk, 0.0))
        } else {
            ((dk, uk, 0.0), (l, d1, v1))
        };
        let f = ln / pk;
        if f != 0.0 {
            dn -= f * u1;
            vn -= f * u2;
            let (head, tail) = b.split_at_mut((k + 1) * m);
            for (x, &y) in tail[..m].iter_mut().zip(&head[k * m..]) {
                *x -= f * y;
            }
        }
        (pivots[k], up1[k], up2[k]) = (pk, u1, u2);
        (dk, uk) = (dn, vn);
    }
    for k in (0..n).rev() {
        let (pivot, u1, u2) = (pivots[k], up1[k], up2[k]);
        let (head, tail) = b.split_at_mut((k + 1) * m);
        let row = &mut head[k * m..];
        if tail.len() >= 2 * m {
            let (next, next2) = tail.split_at(m);
            for ((x, &y), &z) in row.iter_mut().zip(next).zip(&next2[..m]) {
                let mut s = *x;
                s -= u1 * y;
                s -= u2 * z;
                *x = s / pivot;
            }
        } else if tail.len() >= m {
            for (x, &y) in row.iter_mut().zip(&tail[..m]) {
                let mut s = *x;
                s -= u1 * y;
                *x = s / pivot;
            }
        } else {
            for x in row.iter_mut() {
                *x /= pivot;
            }
        }
    }
    Ok(())
}

fn internal(reason: &str) -> Error {
    Error::InvalidArgument {
        param: "points",
        reason: format!("internal linear-system error ({reason}); please report"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_pivoting_band_system() {
        // 5×5 with kl = 1, ku = 2 and a zero leading diagonal entry (needs a swap).
        let a = [
            [0.0, 2.0, 1.0, 0.0, 0.0],
            [1.0, 1.0, 3.0, 1.0, 0.0],
            [0.0, 4.0, 1.0, 2.0, 1.0],
            [0.0, 0.0, 1.0, 5.0, 1.0],
            [0.0, 0.0, 0.0, 2.0, 3.0],
        ];
        let x = [1.0, -2.0, 0.5, 3.0, -1.0];
        let mut band = Band::new(5, 1, 2);
        let mut b = vec![0.0; 5];
        for i in 0..5 {
            for j in 0..5 {
                if a[i][j] != 0.0 {
                    band.set(i, j, a[i][j]).unwrap();
                }
                b[i] += a[i][j] * x[j];
            }
        }
        band.solve(&mut b, 1).unwrap();
        for i in 0..5 {
            assert!((b[i] - x[i]).abs() < 1e-13, "{b:?}");
        }
        let mut bad = Band::new(2, 1, 1);
        bad.set(0, 0, 1.0).unwrap();
        bad.set(1, 0, 1.0).unwrap();
        assert!(bad.solve(&mut [1.0, 1.0], 1).is_err());
        assert!(Band::new(3, 1, 1).set(0, 2, 1.0).is_err());
    }

    /// A tridiagonal `Band` and the product `A x` for `x`.
    fn tri_band(lower: &[f64], diag: &[f64], upper: &[f64]) -> Band {
        let n = diag.len();
        let mut band = Band::new(n, 1, 1);
        for i in 0..n {
            if i > 0 {
                band.set(i, i - 1, lower[i]).unwrap();
            }
            band.set(i, i, diag[i]).unwrap();
            if i + 1 < n {
                band.set(i, i + 1, upper[i]).unwrap();
            }
        }
        band
    }

    fn tri_mul(lower: &[f64], diag: &[f64], upper: &[f64], x: &[f64], m: usize) -> Vec<f64> {
        let n = diag.len();
        let mut b = vec![0.0; n * m];
        for i in 0..n {
            for c in 0..m {
                let mut s = diag[i] * x[i * m + c];
                if i > 0 {
                    s += lower[i] * x[(i - 1) * m + c];
                }
                if i + 1 < n {
                    s += upper[i] * x[(i + 1) * m + c];
                }
                b[i * m + c] = s;
            }
        }
        b
    }

    #[test]
    fn tridiagonal_equals_the_band_solve_bit_for_bit() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let mut pivoted = 0;
        for trial in 0..400 {
            let n = 1 + trial % 37;
            let m = 1 + trial % 7;
            // Spline-like (diagonally dominant) systems, then general ones where
            // partial pivoting interchanges rows; some zero entries and right-hand
            // sides with zeros of both signs.
            let dominant = trial % 2 == 0;
            let mut lower = vec![0.0; n];
            let mut diag = vec![0.0; n];
            let mut upper = vec![0.0; n];
            for i in 0..n {
                let (l, u): (f64, f64) = (rng.random_range(0.0..3.0), rng.random_range(0.0..3.0));
                lower[i] = if rng.random_bool(0.1) { 0.0 } else { l };
                upper[i] = if rng.random_bool(0.1) { 0.0 } else { u };
                diag[i] = if dominant {
                    2.0 * (l + u) + rng.random_range(0.0..0.1)
                } else {
                    rng.random_range(-3.0..3.0)
                };
            }
            let x: Vec<f64> = (0..n * m).map(|_| rng.random_range(-5.0..5.0)).collect();
            let mut b = tri_mul(&lower, &diag, &upper, &x, m);
            for (i, v) in b.iter_mut().enumerate() {
                if i % 11 == 3 {
                    *v = if i % 2 == 0 { 0.0 } else { -0.0 };
                }
            }
            let mut want = b.clone();
            let band = tri_band(&lower, &diag, &upper);
            let band_ok = band.solve(&mut want, m).is_ok();
            let mut got = b.clone();
            let ok = solve_tridiagonal(&lower, &diag, &upper, &mut got, m).is_ok();
            assert_eq!(ok, band_ok, "trial {trial}");
            if !ok {
                continue;
            }
            let same = got
                .iter()
                .zip(&want)
                .all(|(a, b)| a.to_bits() == b.to_bits());
            assert!(same, "trial {trial}: {got:?} vs {want:?}");
            // Independently: the residual of the solution (partial pivoting is
            // backward stable; the entries are at most 6.1 in size).
            let back = tri_mul(&lower, &diag, &upper, &got, m);
            let scale = 1.0 + got.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
            for (r, v) in back.iter().zip(&b) {
                assert!((r - v).abs() < 1e-10 * scale, "trial {trial}");
            }
            if !dominant {
                pivoted += 1;
            }
        }
        assert!(pivoted > 100);
        // A right-hand side with infinities: the band's 0 · inf = NaN terms too.
        let (lower, diag, upper) = ([0.0, 1.0, 1.0], [4.0, 4.0, 4.0], [1.0, 1.0, 0.0]);
        let mut want = [1.0, 2.0, f64::INFINITY];
        tri_band(&lower, &diag, &upper).solve(&mut want, 1).unwrap();
        let mut got = [1.0, 2.0, f64::INFINITY];
        solve_tridiagonal(&lower, &diag, &upper, &mut got, 1).unwrap();
        for (a, b) in got.iter().zip(&want) {
            assert!(
                a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()),
                "{got:?}"
            );
        }
        assert!(got[0].is_nan());
        // Singular, and inconsistent sizes.
        let e = solve_tridiagonal(&[0.0, 1.0], &[1.0, 1.0], &[1.0, 0.0], &mut [1.0, 1.0], 1);
        assert!(e.is_err());
        assert!(solve_tridiagonal(&[0.0], &[1.0, 1.0], &[0.0, 0.0], &mut [1.0, 1.0], 1).is_err());
    }
}
