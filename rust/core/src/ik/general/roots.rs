//! Stage 2: the real (and near-real) eigenvalues θ3 of the pencil `M(x)`, by the
//! shifted-eig route or by QZ ([`Method`]).

use crate::ik::general::assembly::Reduced;
use crate::ik::general::deflate;
use crate::ik::general::eigen;
use crate::ik::general::linalg::{self, Lu, Square};
use crate::ik::general::params::{COND_GOOD, COND_MAX, SHIFTS};
use crate::ik::general::qz;

/// How the eigenvalues of the pencil are computed (stage 2).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Real QZ on the companion pencil ([`qz`]), the default: no inverse of `A`, a
    /// root at θ3 = π is simply β = 0, backward stable also near singular pencils.
    Qz,
    /// θ3 shift + standard eigenvalues of `[[0, I], [−A⁻¹C, −A⁻¹B]]` (`eigen`),
    /// with the `cond₁(A)` check: faster on regular pencils, but its `A⁻¹` degrades
    /// near singular pencils (special and calibrated arms).
    ShiftedEig,
    /// The default: [`Method::ShiftedEig`] for regular pencils (ρ ≥ [`RHO_QZ`](super::RHO_QZ)),
    /// with [`Method::Qz`] as backup when no shift gives a usable `A`; QZ for nearly
    /// special arms and for the perturbed arms of the fallback.
    Auto,
}

impl Method {
    /// Perturbation size of the special-arm fallback (GENERAL6R.md §8): 1e-5 with
    /// QZ, 1e-3 with the shifted-eig route (which needs `cond(A) ≈ 1/ε²` small).
    pub fn fallback_eps(self) -> f64 {
        match self {
            Method::Qz | Method::Auto => 1e-5,
            Method::ShiftedEig => 1e-3,
        }
    }
}

/// The real (and near-real) roots of the pencil.
#[derive(Debug, Clone)]
pub struct PencilRoots {
    /// θ3 (radians) of each candidate eigenvalue.
    pub theta3: [f64; 24],
    /// Number of candidates in `theta3`.
    pub n: usize,
    /// `cond₁(A)` at the chosen shift (shifted-eig route; 0 for QZ).
    pub cond: f64,
}

fn fro<const N: usize>(m: &Square<N>) -> f64 {
    m.iter().flatten().map(|x| x * x).sum::<f64>().sqrt()
}

/// QZ route. With the deflation (`deflate`): the 16×16 pencil of the companion
/// pencil `[[0, I], [−C, −B]] − x [[I, 0], [0, A]]` of `M(x) = A x² + B x + C`
/// (unshifted; coefficients divided by a common norm, a row scaling that keeps the
/// deflating subspace). Without: the 24×24 companion pencil with `x = s·w`,
/// `s = √(‖C‖/‖A‖)` (Fan–Lin–Van Dooren scaling). θ3 = 2 atan2(s α, β).
pub(crate) fn roots_qz(
    red: &Reduced,
    defl: Option<&deflate::Deflation>,
    mu_max: f64,
) -> Option<PencilRoots> {
    let [a, b, c] = red.pencil(0.0);
    let (na, nb, nc) = (fro(&a), fro(&b), fro(&c));
    let mut e = qz::Eig::<24>::default();
    let (s, n) = if let Some(df) = defl {
        let d = 3.0 / (na + nb + nc).max(f64::MIN_POSITIVE);
        let sc = |m: &Square<12>| m.map(|r| r.map(|x| x * d));
        let (mut p0, mut p1) = df.pencil(&sc(&a), &sc(&b), &sc(&c));
        let mut e16 = qz::Eig::<16>::default();
        if !qz::eigenvalues(&mut p0, &mut p1, 16, &mut e16) {
            return None;
        }
        e.alphar[..16].copy_from_slice(&e16.alphar);
        e.alphai[..16].copy_from_slice(&e16.alphai);
        e.beta[..16].copy_from_slice(&e16.beta);
        (1.0, 16)
    } else {
        let s = if na > 0.0 && nc > 0.0 {
            (nc / na).sqrt()
        } else {
            1.0
        };
        let d = 1.0 / (nc + nb * s).max(f64::MIN_POSITIVE);
        let mut l0: Square<24> = [[0.0; 24]; 24];
        let mut l1: Square<24> = [[0.0; 24]; 24];
        for i in 0..12 {
            l0[i][12 + i] = 1.0;
            l1[i][i] = 1.0;
            for j in 0..12 {
                l0[12 + i][j] = -c[i][j] * d;
                l0[12 + i][12 + j] = -b[i][j] * (s * d);
                l1[12 + i][12 + j] = a[i][j] * (s * s * d);
            }
        }
        if !qz::eigenvalues(&mut l0, &mut l1, 24, &mut e) {
            return None;
        }
        (s, 24)
    };
    let mut roots = PencilRoots {
        theta3: [0.0; 24],
        n: 0,
        cond: 0.0,
    };
    for k in 0..n {
        let (ar, ai, be) = (e.alphar[k] * s, e.alphai[k] * s, e.beta[k]);
        if ai < 0.0 || !(ar.is_finite() && be.is_finite()) || (ar == 0.0 && be == 0.0) {
            continue; // conjugate pairs: keep one of each
        }
        if qz::imag_measure(ar, ai, be) < mu_max {
            roots.theta3[roots.n] = 2.0 * ar.atan2(be);
            roots.n += 1;
        }
    }
    Some(roots)
}

/// The shift of the shifted-eig route: the γ of [`SHIFTS`] with the best-conditioned
/// `A` (the first with `cond₁(A) <` [`COND_GOOD`]), its `cond₁(A)` and LU, or `None`
/// when none reaches `cond₁(A) <` [`COND_MAX`].
fn best_shift(red: &Reduced) -> Option<(f64, f64, Lu<12>)> {
    // Only `A` decides the shift; `B` and `C` are formed for the chosen one.
    let mut best: Option<(f64, f64, Lu<12>)> = None;
    for &g in &SHIFTS {
        let a = red.leading(g);
        let lu = Lu::new(a);
        let c = linalg::cond1_est(&a, &lu);
        let better = match &best {
            None => true,
            Some(b) => c < b.0,
        };
        if better {
            best = Some((c, g, lu));
        }
        if c < COND_GOOD {
            break;
        }
    }
    let best = best?;
    if best.0.partial_cmp(&COND_MAX) != Some(std::cmp::Ordering::Less) {
        return None;
    }
    Some(best)
}

/// The candidates among the eigenvalues `(wr, wi)[..n]` of the shifted route (shift
/// `gamma`): one of each conjugate pair, `μ < mu_max`, as θ3.
fn eig_roots(wr: &[f64], wi: &[f64], gamma: f64, cond: f64, mu_max: f64) -> PencilRoots {
    let mut roots = PencilRoots {
        theta3: [0.0; 24],
        n: 0,
        cond,
    };
    for (&re, &im) in wr.iter().zip(wi) {
        if im < 0.0 || !re.is_finite() {
            continue;
        }
        if qz::imag_measure(re, im, 1.0) < mu_max {
            roots.theta3[roots.n] = gamma + 2.0 * re.atan();
            roots.n += 1;
        }
    }
    roots
}

/// Shifted-eig route (GENERAL6R.md §5b): the θ3 origin shifted by the γ of
/// [`SHIFTS`] with the best-conditioned `A`, then the eigenvalues of the deflated
/// 16×16 matrix `Z2ᵀ [[0, I], [−A⁻¹C, −A⁻¹B]] Z2` (or of the 24×24 companion matrix)
/// by balanced Hessenberg QR.
pub(crate) fn roots_eig(
    red: &Reduced,
    defl: Option<&deflate::Deflation>,
    mu_max: f64,
) -> Option<PencilRoots> {
    let (cond, gamma, lu) = best_shift(red)?;
    let pencil = red.pencil(gamma);
    if let Some(df) = defl {
        let mut h = df.matrix(&lu, &pencil[1], &pencil[2]);
        let (mut wr, mut wi) = ([0.0; 16], [0.0; 16]);
        if !eigen::eigenvalues(&mut h, 16, &mut wr, &mut wi) {
            return None;
        }
        return Some(eig_roots(&wr, &wi, gamma, cond, mu_max));
    }
    let mut comp: Square<24> = [[0.0; 24]; 24];
    for i in 0..12 {
        comp[i][i + 12] = 1.0;
    }
    for j in 0..12 {
        let mut cc: [f64; 12] = std::array::from_fn(|i| pencil[2][i][j]);
        let mut bb: [f64; 12] = std::array::from_fn(|i| pencil[1][i][j]);
        lu.solve(&mut cc);
        lu.solve(&mut bb);
        for i in 0..12 {
            comp[12 + i][j] = -cc[i];
            comp[12 + i][12 + j] = -bb[i];
        }
    }
    let (mut wr, mut wi) = ([0.0; 24], [0.0; 24]);
    if !eigen::eigenvalues(&mut comp, 24, &mut wr, &mut wi) {
        return None;
    }
    Some(eig_roots(&wr, &wi, gamma, cond, mu_max))
}

/// [`roots_eig`] of `M` poses of one arm (`None`: no pose, result `None`), with the
/// deflation: their 16×16 eigenproblems solved together
/// ([`eigen::eigenvalues_many`], the QR iterations interleaved), each result
/// bit-identical to [`roots_eig`]'s. A pose without a usable shift gets `None` (as
/// there; its slot in the interleaved iteration is a zero matrix, done at once).
/// Without the deflation, pose by pose.
pub(crate) fn roots_eig_many<const M: usize>(
    reds: [Option<&Reduced>; M],
    defl: Option<&deflate::Deflation>,
    mu_max: f64,
) -> [Option<PencilRoots>; M] {
    let Some(df) = defl else {
        return reds.map(|r| roots_eig(r?, None, mu_max));
    };
    let shifts = reds.map(|r| best_shift(r?));
    // Each pose's matrix is built in its slot (no copy of a returned one).
    let mut h = [[[0.0; 16]; 16]; M];
    for ((hi, red), shift) in h.iter_mut().zip(reds).zip(&shifts) {
        if let (Some(red), Some((_, gamma, lu))) = (red, shift) {
            let pencil = red.pencil(*gamma);
            df.matrix_into(lu, &pencil[1], &pencil[2], hi);
        }
    }
    let (mut wr, mut wi) = ([[0.0; 16]; M], [[0.0; 16]; M]);
    let ok = eigen::eigenvalues_many(&mut h, 16, &mut wr, &mut wi);
    std::array::from_fn(|i| {
        let (cond, gamma, _) = shifts[i].as_ref()?;
        ok[i].then(|| eig_roots(&wr[i], &wi[i], *gamma, *cond, mu_max))
    })
}
