//! Assembly of the Raghavan–Roth equations through the "15-vector".
//!
//! For a point–direction pair `(p, l)` the 15-vector is
//! `v = [p, l, p·p, p·l, p×l, (p·p) l − 2 (p·l) p, 1]`. A rigid motion `x ↦ R x + t`
//! acts on it **linearly** ([`motion`]), and a rotation about z by θ acts as
//! `K0 + cos θ·Kc + sin θ·Ks` ([`kz`]). Splitting the loop `A1⋯A6 = T'` as
//! `Rz(−θ2) H2 Rz(−θ1) v(pT, lT) = G3 Rz(θ3) G4 Rz(θ4) G5 Rz(θ5) v(p6, l6)` and
//! expanding in `m(θ) = (1, cos θ, sin θ)` gives 14 scalar equations
//!
//! ```text
//! P(θ3) · (m4 ⊗ m5) = Q · X12,   P(θ3) = P0 + cos θ3 Pc + sin θ3 Ps  (14×9),
//! X12 = [c2, s2, c1, c1c2, c1s2, s1, s1c2, s1s2]                       (Q 14×8),
//! ```
//!
//! The left side depends on the arm only (computed once in [`Lhs::new`]); the pose
//! enters through `Q` and the first column of `P0` ([`Rhs::new`]).
//!
//! All lengths here are normalised by the robot's scale `L` (see [`Arm`]): the 14
//! quantities mix L⁰, L¹ and L², and unnormalised mm arms give badly scaled matrices.

use crate::frame::Frame;
use crate::ik::angles::Cs;
use crate::robot::{Link, Robot};
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

/// A 15-vector.
pub type V15 = SVector<f64, 15>;
/// A linear map of 15-vectors.
pub type M15 = SMatrix<f64, 15, 15>;
/// One 14×9 block of `P(θ3)`.
pub type P14x9 = SMatrix<f64, 14, 9>;
/// The 14×8 matrix `Q` of the (θ1, θ2) monomials.
pub type Q14x8 = SMatrix<f64, 14, 8>;

/// Offsets of the four 3-vector blocks in a 15-vector (p, l, p×l, w).
const BLOCKS: [usize; 4] = [0, 3, 8, 11];
/// Offsets of the three scalars (p·p, p·l, 1).
const SCALARS: [usize; 3] = [6, 7, 14];

/// The modified-DH arm with lengths divided by the robot's scale `L`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Arm {
    /// α_{i-1} of link i (radians).
    pub alpha: [f64; 6],
    /// a_{i-1} / L.
    pub a: [f64; 6],
    /// d_i / L.
    pub d: [f64; 6],
    /// Joint zero offsets (radians).
    pub offset: [f64; 6],
    /// `(sin α, cos α)` of each twist (so that per-root code needs no `sin_cos`).
    pub alpha_sc: [(f64, f64); 6],
}

impl Arm {
    /// The normalised internal chain of `robot`.
    pub fn of(robot: &Robot) -> Self {
        Self::from_links(robot.links(), robot.scale())
    }

    /// The chain `links` with lengths divided by `l`.
    pub fn from_links(links: &[Link; 6], l: f64) -> Self {
        Self::new(
            links.map(|k| k.alpha),
            links.map(|k| k.a / l),
            links.map(|k| k.d / l),
            links.map(|k| k.offset),
        )
    }

    /// The arm of the given (normalised) parameters.
    pub fn new(alpha: [f64; 6], a: [f64; 6], d: [f64; 6], offset: [f64; 6]) -> Self {
        Self {
            alpha,
            a,
            d,
            offset,
            alpha_sc: alpha.map(f64::sin_cos),
        }
    }
}

/// The 15-vector of a point `p` and a direction `l`.
pub fn v15(p: &Vector3<f64>, l: &Vector3<f64>) -> V15 {
    let pp = p.dot(p);
    let pl = p.dot(l);
    let pxl = p.cross(l);
    let w = l * pp - p * (2.0 * pl);
    let mut v = V15::zeros();
    v.fixed_rows_mut::<3>(0).copy_from(p);
    v.fixed_rows_mut::<3>(3).copy_from(l);
    v[6] = pp;
    v[7] = pl;
    v.fixed_rows_mut::<3>(8).copy_from(&pxl);
    v.fixed_rows_mut::<3>(11).copy_from(&w);
    v[14] = 1.0;
    v
}

fn skew(u: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -u[2], u[1], u[2], 0.0, -u[0], -u[1], u[0], 0.0)
}

/// The 15×15 matrix `G(R, t)` by which the rigid motion `x ↦ R x + t` acts on
/// 15-vectors. With `u = Rᵀ t` (so the motion is `x ↦ R (x + u)`):
///
/// ```text
/// p' = R p + t,  l' = R l,  (p·p)' = p·p + 2 u·p + |u|²,  (p·l)' = p·l + u·l,
/// (p×l)' = R (p×l + u×l),
/// w' = R (w − 2 u×(p×l) + |u|² l − 2 (p·l) u − 2 (u·l) u).
/// ```
pub fn motion(f: &Frame) -> M15 {
    let r = f.rot;
    let u = r.transpose() * f.pos;
    let uu = u.dot(&u);
    let su = skew(&u);
    let mut g = M15::zeros();
    g.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
    g.fixed_view_mut::<3, 1>(0, 14).copy_from(&f.pos);
    g.fixed_view_mut::<3, 3>(3, 3).copy_from(&r);
    g[(6, 6)] = 1.0;
    g.fixed_view_mut::<1, 3>(6, 0)
        .copy_from(&(u.transpose() * 2.0));
    g[(6, 14)] = uu;
    g[(7, 7)] = 1.0;
    g.fixed_view_mut::<1, 3>(7, 3).copy_from(&u.transpose());
    g.fixed_view_mut::<3, 3>(8, 8).copy_from(&r);
    g.fixed_view_mut::<3, 3>(8, 3).copy_from(&(r * su));
    g.fixed_view_mut::<3, 3>(11, 11).copy_from(&r);
    g.fixed_view_mut::<3, 3>(11, 8).copy_from(&(r * su * -2.0));
    let wl = Matrix3::identity() * uu - u * u.transpose() * 2.0;
    g.fixed_view_mut::<3, 3>(11, 3).copy_from(&(r * wl));
    g.fixed_view_mut::<3, 1>(11, 7).copy_from(&(r * u * -2.0));
    g[(14, 14)] = 1.0;
    g
}

/// `K_i v` for the rotation about z: `i = 0` the constant part, `1` the cos part,
/// `2` the sin part (negated when `neg`, i.e. for a rotation by −θ).
pub fn kz(i: usize, v: &V15, neg: bool) -> V15 {
    let mut o = V15::zeros();
    for &b in &BLOCKS {
        let (x, y, z) = (v[b], v[b + 1], v[b + 2]);
        match i {
            0 => o[b + 2] = z,
            1 => {
                o[b] = x;
                o[b + 1] = y;
            }
            _ => {
                let sg = if neg { -1.0 } else { 1.0 };
                o[b] = -y * sg;
                o[b + 1] = x * sg;
            }
        }
    }
    if i == 0 {
        for &s in &SCALARS {
            o[s] = v[s];
        }
    }
    o
}

/// `RotX(α) TransX(a) TransZ(d)` as a frame.
fn xz(alpha: f64, a: f64, d: f64) -> Frame {
    Frame::rot_x(alpha) * Frame::translation(a, 0.0, d)
}

/// The arm-only part of the equations: `P0` (without the pose term), `Pc`, `Ps`.
#[derive(Debug, Clone, PartialEq)]
pub struct Lhs {
    /// `[P0, Pc, Ps]`, each 14×9, column `3j + k` multiplying `m4[j] m5[k]`.
    pub p: [P14x9; 3],
    /// `G(Tz(−d2) X2⁻¹)`, used for the pose side.
    pub h2: M15,
    /// `Tz(−d1) X1⁻¹`.
    pub x1inv: Frame,
}

impl Lhs {
    /// Builds the arm-only matrices.
    pub fn new(arm: &Arm) -> Self {
        let g3 = motion(&xz(arm.alpha[2], arm.a[2], arm.d[2]));
        let g4 = motion(&xz(arm.alpha[3], arm.a[3], arm.d[3]));
        let g5 = motion(&xz(arm.alpha[4], arm.a[4], arm.d[4]));
        let (s5, c5) = arm.alpha[5].sin_cos();
        let p6 = Vector3::new(arm.a[5], -s5 * arm.d[5], c5 * arm.d[5]);
        let l6 = Vector3::new(0.0, -s5, c5);
        let v6 = v15(&p6, &l6);
        let mut p = [P14x9::zeros(); 3];
        for k in 0..3 {
            let w5 = g5 * kz(k, &v6, false);
            for j in 0..3 {
                let w4 = g4 * kz(j, &w5, false);
                for i in 0..3 {
                    let w3 = g3 * kz(i, &w4, false);
                    p[i].column_mut(3 * j + k)
                        .copy_from(&w3.fixed_rows::<14>(0));
                }
            }
        }
        let x2 = xz(arm.alpha[1], arm.a[1], 0.0);
        let h2 = motion(&(Frame::translation(0.0, 0.0, -arm.d[1]) * x2.inverse()));
        let x1 = xz(arm.alpha[0], arm.a[0], 0.0);
        let x1inv = Frame::translation(0.0, 0.0, -arm.d[0]) * x1.inverse();
        Self { p, h2, x1inv }
    }
}

/// The pose-dependent part: `Q` and the constant column moved to the left side.
#[derive(Debug, Clone)]
pub struct Rhs {
    /// `Q` (14×8), columns in the order of `X12`.
    pub q: Q14x8,
    /// `Nc[0,0]` (first 14 entries): subtract from column 0 of `P0`.
    pub n00: SVector<f64, 14>,
}

/// Order of the (a, b) index pairs of `m1[a] m2[b]` in the columns of `Q`.
pub const X12_ORDER: [(usize, usize); 8] = [
    (0, 1),
    (0, 2),
    (1, 0),
    (1, 1),
    (1, 2),
    (2, 0),
    (2, 1),
    (2, 2),
];

impl Rhs {
    /// `target` is the normalised `T' = base⁻¹ T tool⁻¹` (translation divided by L).
    pub fn new(lhs: &Lhs, target: &Frame) -> Self {
        let t = lhs.x1inv * *target;
        let vt = v15(&t.pos, &t.rot.column(2).into_owned());
        let h: [V15; 3] = [0, 1, 2].map(|a| lhs.h2 * kz(a, &vt, true));
        let mut q = Q14x8::zeros();
        for (col, &(a, b)) in X12_ORDER.iter().enumerate() {
            q.column_mut(col)
                .copy_from(&kz(b, &h[a], true).fixed_rows::<14>(0));
        }
        let n00 = kz(0, &h[0], true).fixed_rows::<14>(0).into_owned();
        Self { q, n00 }
    }
}

/// A 6×9 block of the eliminated equations.
pub type S6x9 = SMatrix<f64, 6, 9>;

/// `HALF[j][p]`: coefficient of `x^p` in `(1 + x²)·m(θ)[j]` with `x = tan(θ/2)`
/// (`m = (1, cos θ, sin θ)`): `(1+x²)(α + β c + γ s) = (α+β) + 2γ x + (α−β) x²`.
pub const HALF: [[f64; 3]; 3] = [[1.0, 0.0, 1.0], [1.0, 0.0, -1.0], [0.0, 2.0, 0.0]];

/// The equations after θ1, θ2 are eliminated: `Σ(θ3) y9 = 0` with
/// `Σ(θ3) = Σ0 + cos θ3 Σc + sin θ3 Σs` (each 6×9), `y9[3p+q] = x4^p x5^q`.
#[derive(Debug, Clone)]
pub struct Reduced {
    /// The 8×8 triangular factor `R` of the Householder QR `Q = U [R; 0]`.
    pub r: SMatrix<f64, 8, 8>,
    /// Rows 0..8 of `Uᵀ [P0 P1 P2]` (pose column folded into `P0`), row-major: the
    /// least-squares θ1, θ2 need only `R X12 = U1ᵀ P(θ3) (m4 ⊗ m5)`.
    pub top: [[f64; 27]; 8],
    /// `[Σ0, Σc, Σs]` in half-angle monomials of θ4, θ5.
    pub sigma: [S6x9; 3],
    /// `1 / R[i][i]` (the back-substitution of θ1, θ2 multiplies).
    pub r_inv_diag: [f64; 8],
    /// `|R77| / |R00|`: 0 when `Q` has rank < 8.
    pub rank_ratio: f64,
}

impl Reduced {
    /// Eliminates θ1, θ2 with the orthonormal left null space of `Q` (rows 8..14 of
    /// `Uᵀ` of its QR) and substitutes half-angles for θ4, θ5.
    pub fn new(lhs: &Lhs, rhs: &Rhs) -> Self {
        // [P0 P1 P2] with the pose column folded into column 0 of P0, row-major.
        // Written in place (nested `array::from_fn` built each row apart and copied it).
        let mut st = [[0.0; 27]; 14];
        for (r, row) in st.iter_mut().enumerate() {
            for (c, x) in row.iter_mut().enumerate() {
                *x = lhs.p[c / 9][(r, c % 9)];
            }
            row[0] -= rhs.n00[r];
        }
        // Householder QR of Q (14×8), each reflector H = I − τ v vᵀ applied to the
        // rest of Q and to the stack as it is made (so `st` ends as Uᵀ [P0 P1 P2]).
        let mut qm = [[0.0; 8]; 14];
        for (r, row) in qm.iter_mut().enumerate() {
            for (c, x) in row.iter_mut().enumerate() {
                *x = rhs.q[(r, c)];
            }
        }
        for i in 0..8 {
            let alpha: f64 = qm[i..].iter().map(|row| row[i] * row[i]).sum();
            let norm = alpha.sqrt();
            if norm == 0.0 {
                continue;
            }
            let x0 = qm[i][i];
            let beta = if x0 >= 0.0 { -norm } else { norm };
            let mut v = [0.0; 14];
            for (vr, row) in v[i..].iter_mut().zip(&qm[i..]) {
                *vr = row[i];
            }
            v[i] -= beta;
            // vᵀv = ‖x‖² − x0² + (x0 − β)² = 2‖x‖(‖x‖ + |x0|) > 0.
            let tau = 2.0 / (alpha - x0 * x0 + v[i] * v[i]);
            let mut wq = [0.0; 8];
            let mut ws = [0.0; 27];
            for r in i..14 {
                let vr = v[r];
                for (w, x) in wq[i + 1..].iter_mut().zip(&qm[r][i + 1..]) {
                    *w += vr * x;
                }
                for (w, x) in ws.iter_mut().zip(&st[r]) {
                    *w += vr * x;
                }
            }
            for w in wq.iter_mut().chain(ws.iter_mut()) {
                *w *= tau;
            }
            // The reflector times sign(β), so that R_ii = |β| ≥ 0 (nalgebra's convention).
            // (−(x − v w) = v w − x exactly.)
            let flip = beta < 0.0;
            for r in i..14 {
                let vr = v[r];
                let (qr, sr) = (&mut qm[r][i + 1..], &mut st[r]);
                if flip {
                    for (x, w) in qr.iter_mut().zip(&wq[i + 1..]) {
                        *x = vr * w - *x;
                    }
                    for (x, w) in sr.iter_mut().zip(&ws) {
                        *x = vr * w - *x;
                    }
                } else {
                    for (x, w) in qr.iter_mut().zip(&wq[i + 1..]) {
                        *x -= vr * w;
                    }
                    for (x, w) in sr.iter_mut().zip(&ws) {
                        *x -= vr * w;
                    }
                }
            }
            qm[i][i] = norm;
        }
        let r = SMatrix::<f64, 8, 8>::from_fn(|i, j| if j >= i { qm[i][j] } else { 0.0 });
        let mut sigma = [S6x9::zeros(); 3];
        for (i, sig) in sigma.iter_mut().enumerate() {
            // Σ ← Σ (HALF ⊗ HALF): column 3p+q = Σ_{j,k} Σ[:, 3j+k] HALF[j][p] HALF[k][q].
            for pp in 0..3 {
                for qq in 0..3 {
                    let mut col = [0.0; 6];
                    for j in 0..3 {
                        for k in 0..3 {
                            let f = HALF[j][pp] * HALF[k][qq];
                            if f != 0.0 {
                                let c = 9 * i + 3 * j + k;
                                for (x, row) in col.iter_mut().zip(&st[8..]) {
                                    *x += row[c] * f;
                                }
                            }
                        }
                    }
                    for (rr, x) in col.iter().enumerate() {
                        sig[(rr, 3 * pp + qq)] = *x;
                    }
                }
            }
        }
        let d0 = r[(0, 0)].abs();
        let d7 = r[(7, 7)].abs();
        let rank_ratio = if d0 > 0.0 { d7 / d0 } else { 0.0 };
        let top = std::array::from_fn(|i| st[i]);
        let r_inv_diag = std::array::from_fn(|i| 1.0 / r[(i, i)]);
        Self {
            r,
            top,
            sigma,
            r_inv_diag,
            rank_ratio,
        }
    }

    /// `(A, B, C)` of `M(x) = A x² + B x + C` (12×12) for the shifted variable
    /// `x = tan((θ3 − γ)/2)`. Rows 0–5 hold the 6×9 block in columns 0..9, rows 6–11
    /// the same block times x4, in columns 3..12; `y[3p+q] = x4^p x5^q`, p ≤ 3.
    #[inline(never)]
    pub fn pencil(&self, gamma: f64) -> [[[f64; 12]; 12]; 3] {
        let (sg, cg) = gamma.sin_cos();
        let [s0, sc, ss] = &self.sigma;
        // (1 + x²) Σ = (Σ0 + Σc') + 2 Σs' x + (Σ0 − Σc') x², entry by entry.
        let mut out = [[[0.0; 12]; 12]; 3];
        for i in 0..6 {
            for j in 0..9 {
                let (v0, vc, vs) = (s0[(i, j)], sc[(i, j)], ss[(i, j)]);
                let scp = vc * cg + vs * sg;
                let ssp = vs * cg - vc * sg;
                let b = [v0 - scp, ssp * 2.0, v0 + scp];
                for (m, bk) in out.iter_mut().zip(b) {
                    m[i][j] = bk;
                    m[i + 6][j + 3] = bk;
                }
            }
        }
        out
    }

    /// `A` of [`Reduced::pencil`] alone (`Σ0 − Σc cos γ − Σs sin γ`, stacked): what
    /// the choice of the shift γ needs.
    pub fn leading(&self, gamma: f64) -> [[f64; 12]; 12] {
        let (sg, cg) = gamma.sin_cos();
        let [s0, sc, ss] = &self.sigma;
        let mut m = [[0.0; 12]; 12];
        for i in 0..6 {
            for j in 0..9 {
                let v = s0[(i, j)] - (sc[(i, j)] * cg + ss[(i, j)] * sg);
                m[i][j] = v;
                m[i + 6][j + 3] = v;
            }
        }
        m
    }

    /// Least-squares `X12 = Q⁺ b` with `b = P(θ3) (m4 ⊗ m5)`, from the (cos, sin)
    /// pairs of θ3, θ4, θ5; returns θ1, θ2 with their pairs (the normalised entries of
    /// `X12`, no trigonometric call).
    pub(crate) fn theta12(&self, cs3: Cs, cs4: Cs, cs5: Cs) -> [(f64, Cs); 2] {
        let (s3, c3) = (cs3.s, cs3.c);
        let m4 = [1.0, cs4.c, cs4.s];
        let m5 = [1.0, cs5.c, cs5.s];
        let x45: [f64; 9] = std::array::from_fn(|r| m4[r / 3] * m5[r % 3]);
        // U1ᵀ b = (U1ᵀ P0 + c3 U1ᵀ Pc + s3 U1ᵀ Ps) x45 from the stored rows.
        let mut t = [0.0; 8];
        for (ti, row) in t.iter_mut().zip(&self.top) {
            let (mut a0, mut ac, mut as_) = (0.0, 0.0, 0.0);
            for (k, xk) in x45.iter().enumerate() {
                a0 += row[k] * xk;
                ac += row[9 + k] * xk;
                as_ += row[18 + k] * xk;
            }
            *ti = a0 + ac * c3 + as_ * s3;
        }
        // Back-substitution R x = t (x = 0 when R is singular, as before).
        let mut x = [0.0; 8];
        for i in (0..8).rev() {
            if self.r[(i, i)] == 0.0 {
                return [(0.0, Cs { c: 1.0, s: 0.0 }); 2];
            }
            let mut s = t[i];
            // Oldest unknown first: only the last term waits for x[i + 1].
            for j in (i + 1..8).rev() {
                s -= self.r[(i, j)] * x[j];
            }
            x[i] = s * self.r_inv_diag[i];
        }
        [Cs::polar(x[2], x[5]), Cs::polar(x[0], x[1])]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fk;
    use crate::ik::general::params::{decomp_iters, SVD_EPS};
    use crate::robot::{Convention, RobotSpec};

    fn frame_of(rx: f64, rz: f64, t: [f64; 3]) -> Frame {
        Frame::rot_z(rz)
            * Frame::rot_x(rx)
            * Frame::rot_z(0.3)
            * Frame::translation(t[0], t[1], t[2])
    }

    #[test]
    fn motion_matrix_maps_fifteen_vectors_exactly() {
        let f = frame_of(0.7, -1.9, [0.3, -1.2, 2.5]);
        let p = Vector3::new(0.4, -0.9, 1.7);
        let l = Vector3::new(-0.2, 0.5, 0.3); // not unit: G does not need |l| = 1
        let moved = v15(&(f.rot * p + f.pos), &(f.rot * l));
        let err = (motion(&f) * v15(&p, &l) - moved).abs().max();
        assert!(err < 1e-14, "{err}");
    }

    #[test]
    fn kz_decomposition_is_a_rotation_about_z() {
        let p = Vector3::new(0.4, -0.9, 1.7);
        let l = Vector3::new(-0.2, 0.5, 0.3);
        let v = v15(&p, &l);
        for th in [0.0, 0.8, -2.9] {
            let (s, c) = f64::sin_cos(th);
            let rz = Frame::rot_z(th);
            let want = v15(&(rz.rot * p), &(rz.rot * l));
            let got = kz(0, &v, false) + kz(1, &v, false) * c + kz(2, &v, false) * s;
            assert!((got - want).abs().max() < 1e-14);
            let rzn = Frame::rot_z(-th);
            let want = v15(&(rzn.rot * p), &(rzn.rot * l));
            let got = kz(0, &v, true) + kz(1, &v, true) * c + kz(2, &v, true) * s;
            assert!((got - want).abs().max() < 1e-14);
        }
    }

    /// At FK-generated (q, T) the 14 equations hold to rounding, in mm and m.
    #[test]
    fn fourteen_equations_vanish_at_fk_poses() {
        let mut spec = RobotSpec::new(
            Convention::Modified,
            [0.3, -1.1, 0.7, 1.9, -0.6, 2.2],
            [120.0, 250.0, -40.0, 75.0, 30.0, -55.0],
            [300.0, -60.0, 45.0, 280.0, -25.0, 90.0],
        );
        spec.offset = [0.1, -0.2, 0.3, 0.05, -0.4, 0.6];
        spec.base = frame_of(0.2, 0.9, [10.0, -20.0, 5.0]);
        spec.tool = frame_of(-0.5, 0.1, [3.0, 1.0, 40.0]);
        for scale in [1.0, 1e-3] {
            let mut s = spec.clone();
            s.a = s.a.map(|x| x * scale);
            s.d = s.d.map(|x| x * scale);
            s.base.pos *= scale;
            s.tool.pos *= scale;
            let robot = Robot::new(s).unwrap();
            let arm = Arm::of(&robot);
            let lhs = Lhs::new(&arm);
            for k in 0..20 {
                let q: [f64; 6] = std::array::from_fn(|i| ((k * 6 + i) as f64 * 1.37).sin() * 3.0);
                let t = fk::forward(&robot, &q);
                let mut tp = robot.base().inverse() * t * robot.tool().inverse();
                tp.pos /= robot.scale();
                let rhs = Rhs::new(&lhs, &tp);
                let th: [f64; 6] = std::array::from_fn(|i| q[i] + arm.offset[i]);
                let m = th.map(|x| [1.0, x.cos(), x.sin()]);
                let x45 = SVector::<f64, 9>::from_fn(|r, _| m[3][r / 3] * m[4][r % 3]);
                let x12 = SVector::<f64, 8>::from_fn(|r, _| {
                    let (a, b) = X12_ORDER[r];
                    m[0][a] * m[1][b]
                });
                let mut p = lhs.p[0] + lhs.p[1] * m[2][1] + lhs.p[2] * m[2][2];
                let mut c0 = p.column(0).into_owned();
                c0 -= rhs.n00;
                p.column_mut(0).copy_from(&c0);
                let res = (p * x45 - rhs.q * x12).abs().max();
                assert!(res < 1e-14, "scale {scale} pose {k}: residual {res}");
                let sv = rhs.q.try_svd(false, false, SVD_EPS, decomp_iters(8));
                let Some(sv) = sv.map(|s| s.singular_values) else {
                    panic!("SVD of Q did not converge");
                };
                assert!(sv[7] > 1e-6 * sv[0], "Q rank < 8: {sv:?}");
            }
        }
    }
}
