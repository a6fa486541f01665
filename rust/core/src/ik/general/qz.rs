//! A compact real QZ algorithm: generalized eigenvalues of a real pencil
//! `A − λB` (Moler & Stewart 1973), fixed-size, stack-only, eigenvalues only.
//!
//! 1. [`hessenberg_triangular`]: Householder QR of `B` (applied to `A` too), then
//!    Givens rotations that reduce `A` to upper Hessenberg form while keeping `B`
//!    upper triangular.
//! 2. [`qz_iterate`]: implicit double-shift QZ steps on the active window, with
//!    deflation on negligible subdiagonal entries of `A`, and negligible diagonal
//!    entries of `B` (infinite eigenvalues) either split off at the top of the
//!    window or chased to its bottom. Exceptional shifts after 10 and 20 steps
//!    without deflation; a total cap of `30·n` steps, reported as failure (never a
//!    panic or an endless loop).
//! 3. 1×1 and 2×2 diagonal blocks give the eigenvalues in **homogeneous** form
//!    `λ = (α_re + i α_im) / β` with `β ≥ 0`; `β = 0` is an infinite eigenvalue
//!    (for the IK pencil: θ3 = π). A singular pencil (det(A − λB) ≡ 0) gives
//!    arbitrary values, as any QZ does; callers detect it by other means.
//!
//! Only the active window is updated in each step (no Schur form, no Q, Z), which
//! is all that eigenvalues need.

use crate::ik::general::linalg::Square;

const EPS: f64 = f64::EPSILON;

/// Homogeneous generalized eigenvalues `(α_re + i α_im) / β`, `β ≥ 0`. Complex
/// pairs are stored in consecutive entries (positive imaginary part first).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Eig<const N: usize> {
    /// Real parts of α.
    pub alphar: [f64; N],
    /// Imaginary parts of α.
    pub alphai: [f64; N],
    /// β (≥ 0; 0 for an infinite eigenvalue).
    pub beta: [f64; N],
}

impl<const N: usize> Default for Eig<N> {
    fn default() -> Self {
        Self {
            alphar: [0.0; N],
            alphai: [0.0; N],
            beta: [0.0; N],
        }
    }
}

/// `(c, s, r)` with `[c s; −s c]·[f; g] = [r; 0]`.
#[inline]
fn givens(f: f64, g: f64) -> (f64, f64, f64) {
    if g == 0.0 {
        return (1.0, 0.0, f);
    }
    let mut r = (f * f + g * g).sqrt();
    if !(r.is_normal()) {
        r = f.hypot(g);
        if r == 0.0 {
            return (1.0, 0.0, 0.0);
        }
    }
    (f / r, g / r, r)
}

/// Rows `i`, `j` ← `[c s; −s c]` · rows, on columns `c0..c1`.
#[inline]
fn rot_rows<const N: usize>(
    m: &mut Square<N>,
    i: usize,
    j: usize,
    c: f64,
    s: f64,
    c0: usize,
    c1: usize,
) {
    let (ri, rj) = if i < j {
        let (lo, hi) = m.split_at_mut(j);
        (&mut lo[i], &mut hi[0])
    } else {
        let (lo, hi) = m.split_at_mut(i);
        (&mut hi[0], &mut lo[j])
    };
    for (x, y) in ri[c0..c1].iter_mut().zip(rj[c0..c1].iter_mut()) {
        let (u, v) = (*x, *y);
        *x = c * u + s * v;
        *y = c * v - s * u;
    }
}

/// Columns `i`, `j` ← columns · `[c −s; s c]` (i.e. `x_i' = c x_i + s x_j`,
/// `x_j' = c x_j − s x_i`), on rows `r0..r1`.
#[inline]
fn rot_cols<const N: usize>(
    m: &mut Square<N>,
    i: usize,
    j: usize,
    c: f64,
    s: f64,
    r0: usize,
    r1: usize,
) {
    for row in m[r0..r1].iter_mut() {
        let (u, v) = (row[i], row[j]);
        row[i] = c * u + s * v;
        row[j] = c * v - s * u;
    }
}

/// Column rotation on `(i, j)` that zeroes entry `(r, i)` of `m` (moving its weight
/// into `(r, j)`): returns `(c, s)` for [`rot_cols`].
#[inline]
fn col_zeroing(x_i: f64, x_j: f64) -> (f64, f64) {
    // c x_i + s x_j = 0 with c² + s² = 1 and c x_j − s x_i > 0.
    let (c, s, _) = givens(x_j, x_i);
    (c, -s)
}

/// Householder reflector `H = I − τ v vᵀ`, `v = (1, v1, v2)`, with
/// `H (x, y, z)ᵀ = (β, 0, 0)ᵀ`. Returns `(v1, v2, τ, β)`; `τ = 0` when y = z = 0.
#[inline]
fn house3(x: f64, y: f64, z: f64) -> (f64, f64, f64, f64) {
    let tail = y * y + z * z;
    if tail == 0.0 {
        return (0.0, 0.0, 0.0, x);
    }
    let norm = (x * x + tail).sqrt();
    let beta = if x >= 0.0 { -norm } else { norm };
    let tau = (beta - x) / beta;
    let f = 1.0 / (x - beta);
    (y * f, z * f, tau, beta)
}

/// Reduces the leading `n×n` blocks of `a` to upper Hessenberg and `b` to upper
/// triangular form by orthogonal equivalence (eigenvalues unchanged).
pub fn hessenberg_triangular<const N: usize>(a: &mut Square<N>, b: &mut Square<N>, n: usize) {
    // 1. QR of B by Householder reflections, applied to A as well.
    let mut v = [0.0; N];
    for k in 0..n.saturating_sub(1) {
        let mut tail = 0.0;
        for i in k + 1..n {
            tail += b[i][k] * b[i][k];
        }
        if tail == 0.0 {
            continue;
        }
        let x = b[k][k];
        let norm = (x * x + tail).sqrt();
        let beta = if x >= 0.0 { -norm } else { norm };
        let tau = (beta - x) / beta;
        let f = 1.0 / (x - beta);
        v[k] = 1.0;
        for i in k + 1..n {
            v[i] = b[i][k] * f;
        }
        // M ← (I − τ v vᵀ) M on rows k..n.
        for m in [&mut *b, &mut *a] {
            let mut w = [0.0; N];
            for i in k..n {
                let vi = v[i];
                for (wj, mij) in w[..n].iter_mut().zip(&m[i][..n]) {
                    *wj += vi * mij;
                }
            }
            for i in k..n {
                let f = tau * v[i];
                for (mij, wj) in m[i][..n].iter_mut().zip(&w[..n]) {
                    *mij -= f * wj;
                }
            }
        }
        b[k][k] = beta;
        for i in k + 1..n {
            b[i][k] = 0.0;
        }
    }
    // 2. Zero A below the subdiagonal, column by column, bottom up; each row
    //    rotation creates one fill-in in B, removed by a column rotation.
    for k in 0..n.saturating_sub(2) {
        for l in (k + 2..n).rev() {
            if a[l][k] == 0.0 {
                continue;
            }
            let (c, s, r) = givens(a[l - 1][k], a[l][k]);
            rot_rows(a, l - 1, l, c, s, k + 1, n);
            a[l - 1][k] = r;
            a[l][k] = 0.0;
            rot_rows(b, l - 1, l, c, s, l - 1, n);
            if b[l][l - 1] != 0.0 {
                let (c, s) = col_zeroing(b[l][l - 1], b[l][l]);
                rot_cols(b, l - 1, l, c, s, 0, l + 1);
                b[l][l - 1] = 0.0;
                rot_cols(a, l - 1, l, c, s, 0, n);
            }
        }
    }
}

/// Eigenvalues of the 2×2 pencil `[a11 a12; a21 a22] − λ [b11 b12; 0 b22]` in
/// homogeneous form `(α_re, α_im, β)`, `β ≥ 0`.
fn block2(a: [f64; 4], b: [f64; 3]) -> [(f64, f64, f64); 2] {
    let s = a.iter().chain(b.iter()).fold(0.0f64, |m, x| m.max(x.abs()));
    if s == 0.0 || !s.is_finite() {
        return [(0.0, 0.0, 0.0); 2];
    }
    let [a11, a12, a21, a22] = a.map(|x| x / s);
    let [b11, b12, b22] = b.map(|x| x / s);
    // det(A − λB) = c2 λ² + c1 λ + c0.
    let c2 = b11 * b22;
    let c1 = -(a11 * b22 + a22 * b11 - a21 * b12);
    let c0 = a11 * a22 - a12 * a21;
    let disc = c1 * c1 - 4.0 * c2 * c0;
    let pos = |(x, y, z): (f64, f64, f64)| if z < 0.0 { (-x, -y, -z) } else { (x, y, z) };
    if disc >= 0.0 {
        let q = -0.5 * (c1 + disc.sqrt().copysign(c1));
        if q == 0.0 {
            // c1 = 0 and c0·c2 = 0.
            let r = if c2 != 0.0 {
                (0.0, 0.0, 1.0)
            } else if c0 != 0.0 {
                (1.0, 0.0, 0.0)
            } else {
                (0.0, 0.0, 0.0)
            };
            return [r, r];
        }
        // Roots q/c2 and c0/q, homogeneous: (q, c2) and (c0, q).
        [pos((q, 0.0, c2)), pos((c0, 0.0, q))]
    } else {
        let im = (-disc).sqrt();
        let (x, y, z) = pos((-c1, im, 2.0 * c2));
        [(x, y.abs(), z), (x, -y.abs(), z)]
    }
}

/// Moves a zero diagonal entry `b[j][j]` (`l < j ≤ h`) of the active window
/// `[l, h]` to the bottom and deflates it: on return `b[h][h] = 0` and
/// `a[h][h−1] = 0` (an infinite eigenvalue at `h`).
fn chase_zero<const N: usize>(a: &mut Square<N>, b: &mut Square<N>, l: usize, j: usize, h: usize) {
    for k in j..h {
        // Row rotation (k, k+1) zeroing b[k+1][k+1]; column k of B is zero in both
        // rows, so B stays triangular.
        let (c, s, r) = givens(b[k][k + 1], b[k + 1][k + 1]);
        rot_rows(b, k, k + 1, c, s, k + 2, h + 1);
        b[k][k + 1] = r;
        b[k + 1][k + 1] = 0.0;
        rot_rows(a, k, k + 1, c, s, k - 1, h + 1);
        // Fill a[k+1][k−1]: column rotation (k−1, k) removes it (B keeps its zero
        // column below row k−1 because b[k][k] = b[k][k−1] = 0).
        if a[k + 1][k - 1] != 0.0 {
            let (c, s) = col_zeroing(a[k + 1][k - 1], a[k + 1][k]);
            rot_cols(a, k - 1, k, c, s, l, k + 2);
            a[k + 1][k - 1] = 0.0;
            rot_cols(b, k - 1, k, c, s, l, k);
        }
    }
    // b[h][h] = 0: a column rotation (h−1, h) zeroes a[h][h−1].
    let (c, s) = col_zeroing(a[h][h - 1], a[h][h]);
    rot_cols(a, h - 1, h, c, s, l, h + 1);
    a[h][h - 1] = 0.0;
    rot_cols(b, h - 1, h, c, s, l, h);
}

/// One implicit double-shift QZ step on the window `[l, h]` (`h ≥ l + 2`), with the
/// shift polynomial `λ² − s λ + t`.
fn double_shift_step<const N: usize>(
    a: &mut Square<N>,
    b: &mut Square<N>,
    l: usize,
    h: usize,
    s: f64,
    t: f64,
) {
    // First column of (A B⁻¹)² − s A B⁻¹ + t I (three nonzeros).
    let (a11, a12, a21, a22, a32) = (
        a[l][l],
        a[l][l + 1],
        a[l + 1][l],
        a[l + 1][l + 1],
        a[l + 2][l + 1],
    );
    let (b11, b12, b22) = (b[l][l], b[l][l + 1], b[l + 1][l + 1]);
    let m1 = a11 / b11;
    let m2 = a21 / b11;
    let w2 = m2 / b22;
    let w1 = (m1 - b12 * w2) / b11;
    let mut x = a11 * w1 + a12 * w2 - s * m1 + t;
    let mut y = a21 * w1 + a22 * w2 - s * m2;
    let mut z = a32 * w2;
    for k in l..h - 1 {
        if k > l {
            x = a[k][k - 1];
            y = a[k + 1][k - 1];
            z = a[k + 2][k - 1];
        }
        let sc = x.abs().max(y.abs()).max(z.abs());
        if sc > 0.0 && sc.is_finite() {
            let (v1, v2, tau, beta) = house3(x / sc, y / sc, z / sc);
            if tau != 0.0 {
                let c0 = if k > l { k - 1 } else { l };
                reflect_rows(a, k, v1, v2, tau, c0, h + 1);
                reflect_rows(b, k, v1, v2, tau, k, h + 1);
                if k > l {
                    a[k][k - 1] = beta * sc;
                    a[k + 1][k - 1] = 0.0;
                    a[k + 2][k - 1] = 0.0;
                }
            }
        }
        // Restore B: a column reflector on (k, k+1, k+2) zeroes b[k+2][k], b[k+2][k+1]
        // (reflect row k+2 onto its last entry), then a rotation zeroes b[k+1][k].
        let (r0, r1, r2) = (b[k + 2][k], b[k + 2][k + 1], b[k + 2][k + 2]);
        let sc = r0.abs().max(r1.abs()).max(r2.abs());
        if sc > 0.0 && sc.is_finite() && (r0 != 0.0 || r1 != 0.0) {
            let (u1, u0, tau, beta) = house3(r2 / sc, r1 / sc, r0 / sc);
            // u = (u0, u1, 1) on columns (k, k+1, k+2).
            let rmax = (k + 3).min(h);
            reflect_cols(a, k, u0, u1, tau, l, rmax + 1);
            reflect_cols(b, k, u0, u1, tau, l, k + 2);
            b[k + 2][k] = 0.0;
            b[k + 2][k + 1] = 0.0;
            b[k + 2][k + 2] = beta * sc;
        }
        if b[k + 1][k] != 0.0 {
            let (c, s) = col_zeroing(b[k + 1][k], b[k + 1][k + 1]);
            let rmax = (k + 3).min(h);
            rot_cols(a, k, k + 1, c, s, l, rmax + 1);
            rot_cols(b, k, k + 1, c, s, l, k + 2);
            b[k + 1][k] = 0.0;
        }
    }
    // Last 2×2 step: rows (h−1, h), then columns (h−1, h).
    let (x, y) = (a[h - 1][h - 2], a[h][h - 2]);
    if y != 0.0 {
        let (c, s, r) = givens(x, y);
        rot_rows(a, h - 1, h, c, s, h - 1, h + 1);
        a[h - 1][h - 2] = r;
        a[h][h - 2] = 0.0;
        rot_rows(b, h - 1, h, c, s, h - 1, h + 1);
    }
    if b[h][h - 1] != 0.0 {
        let (c, s) = col_zeroing(b[h][h - 1], b[h][h]);
        rot_cols(a, h - 1, h, c, s, l, h + 1);
        rot_cols(b, h - 1, h, c, s, l, h + 1);
        b[h][h - 1] = 0.0;
    }
}

/// Rows `k..k+3` ← `(I − τ v vᵀ)` · rows, `v = (1, v1, v2)`, on columns `c0..c1`.
#[inline]
fn reflect_rows<const N: usize>(
    m: &mut Square<N>,
    k: usize,
    v1: f64,
    v2: f64,
    tau: f64,
    c0: usize,
    c1: usize,
) {
    let (top, rest) = m[k..k + 3].split_at_mut(1);
    let (mid, bot) = rest.split_at_mut(1);
    let (r0, r1, r2) = (
        &mut top[0][c0..c1],
        &mut mid[0][c0..c1],
        &mut bot[0][c0..c1],
    );
    for ((x, y), z) in r0.iter_mut().zip(r1.iter_mut()).zip(r2.iter_mut()) {
        let w = tau * (*x + v1 * *y + v2 * *z);
        *x -= w;
        *y -= w * v1;
        *z -= w * v2;
    }
}

/// Columns `k..k+3` ← columns · `(I − τ u uᵀ)`, `u = (u0, u1, 1)`, on rows `r0..r1`.
#[inline]
fn reflect_cols<const N: usize>(
    m: &mut Square<N>,
    k: usize,
    u0: f64,
    u1: f64,
    tau: f64,
    r0: usize,
    r1: usize,
) {
    for row in m[r0..r1].iter_mut() {
        let w = tau * (u0 * row[k] + u1 * row[k + 1] + row[k + 2]);
        row[k] -= w * u0;
        row[k + 1] -= w * u1;
        row[k + 2] -= w;
    }
}

/// Generalized eigenvalues of the Hessenberg–triangular pencil in the leading `n×n`
/// blocks of `a`, `b` (both destroyed). Returns `false` when the iteration did not
/// converge within `30·n` double-shift steps or the input is not finite.
pub fn qz_iterate<const N: usize>(
    a: &mut Square<N>,
    b: &mut Square<N>,
    n: usize,
    out: &mut Eig<N>,
) -> bool {
    let (mut anorm, mut bnorm) = (0.0f64, 0.0f64);
    for i in 0..n {
        for j in 0..n {
            anorm += a[i][j] * a[i][j];
            bnorm += b[i][j] * b[i][j];
        }
    }
    let (anorm, bnorm) = (anorm.sqrt(), bnorm.sqrt());
    if !(anorm.is_finite() && bnorm.is_finite()) {
        return false;
    }
    if n == 0 {
        return true;
    }
    let btol = EPS * bnorm;
    let atiny = f64::MIN_POSITIVE / EPS;
    let cap = 30 * n;
    let mut total = 0usize;
    let mut its = 0usize;
    let mut h = n - 1;
    'outer: loop {
        // Start of the active window: the lowest negligible subdiagonal entry.
        let mut l = h;
        while l > 0 {
            let mut s = a[l - 1][l - 1].abs() + a[l][l].abs();
            if s == 0.0 {
                s = anorm;
            }
            let sub = a[l][l - 1].abs();
            if sub <= EPS * s || sub <= atiny {
                a[l][l - 1] = 0.0;
                break;
            }
            l -= 1;
        }
        if l == h {
            let (mut x, mut z) = (a[h][h], b[h][h]);
            if z < 0.0 {
                x = -x;
                z = -z;
            }
            out.alphar[h] = x;
            out.alphai[h] = 0.0;
            out.beta[h] = z;
            if h == 0 {
                return true;
            }
            h -= 1;
            its = 0;
            continue;
        }
        if l + 1 == h {
            let ev = block2(
                [a[l][l], a[l][h], a[h][l], a[h][h]],
                [b[l][l], b[l][h], b[h][h]],
            );
            for (k, (x, y, z)) in [l, h].into_iter().zip(ev) {
                out.alphar[k] = x;
                out.alphai[k] = y;
                out.beta[k] = z;
            }
            if l == 0 {
                return true;
            }
            h = l - 1;
            its = 0;
            continue;
        }
        // Negligible diagonal entries of B: infinite eigenvalues.
        for j in l..=h {
            if b[j][j].abs() <= btol {
                b[j][j] = 0.0;
                if j == l {
                    // Split at the top: a row rotation zeroes a[l+1][l].
                    let (c, s, r) = givens(a[l][l], a[l + 1][l]);
                    rot_rows(a, l, l + 1, c, s, l + 1, h + 1);
                    a[l][l] = r;
                    a[l + 1][l] = 0.0;
                    rot_rows(b, l, l + 1, c, s, l + 1, h + 1);
                } else {
                    chase_zero(a, b, l, j, h);
                }
                continue 'outer;
            }
        }
        if total >= cap {
            return false;
        }
        total += 1;
        its += 1;
        // Shifts: eigenvalues of the trailing 2×2 of A B⁻¹ (from the 2×2 blocks).
        let (b11, b12, b22) = (b[h - 1][h - 1], b[h - 1][h], b[h][h]);
        let (a11, a12, a21, a22) = (a[h - 1][h - 1], a[h - 1][h], a[h][h - 1], a[h][h]);
        let n11 = a11 / b11;
        let n21 = a21 / b11;
        let n12 = (a12 - n11 * b12) / b22;
        let n22 = (a22 - n21 * b12) / b22;
        let (mut s, mut t) = (n11 + n22, n11 * n22 - n12 * n21);
        if its % 10 == 0 {
            // Exceptional shift: a complex pair near the bottom, sized by the
            // subdiagonal entries that refuse to converge.
            let r = (a21 / b11).abs() + (a[h - 1][h - 2] / b[h - 2][h - 2]).abs();
            let c = n22 + 0.75 * r;
            s = 2.0 * c;
            t = c * c + 0.4375 * r * r;
        }
        if !(s.is_finite() && t.is_finite()) {
            return false;
        }
        double_shift_step(a, b, l, h, s, t);
    }
}

/// Generalized eigenvalues of the pencil `A − λB` (leading `n×n` blocks; both
/// destroyed): Hessenberg–triangular reduction, then QZ iteration. Returns `false`
/// on non-finite input or when the iteration cap is reached.
pub fn eigenvalues<const N: usize>(
    a: &mut Square<N>,
    b: &mut Square<N>,
    n: usize,
    out: &mut Eig<N>,
) -> bool {
    for i in 0..n {
        for j in 0..n {
            if !(a[i][j].is_finite() && b[i][j].is_finite()) {
                return false;
            }
        }
    }
    hessenberg_triangular(a, b, n);
    qz_iterate(a, b, n, out)
}

/// `μ = 2|Im(α β̄)| / (|α|² + |β|²)` of an eigenvalue: 0 for real (and infinite)
/// ones, 1 for `±i`.
#[inline]
pub fn imag_measure(ar: f64, ai: f64, beta: f64) -> f64 {
    let d = ar * ar + ai * ai + beta * beta;
    if d > 0.0 {
        2.0 * (ai * beta).abs() / d
    } else {
        f64::INFINITY
    }
}

#[cfg(test)]
mod tests;
