//! Tests of the eigenvalue solver: known spectra of similar matrices, companion
//! matrices over many scales, the leading block, the AVX2 kernels bit for bit, NaN.

use super::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Matches computed eigenvalues to the expected ones (greedy nearest).
fn max_mismatch(wr: &[f64], wi: &[f64], want: &[(f64, f64)]) -> f64 {
    let mut used = vec![false; want.len()];
    let mut worst: f64 = 0.0;
    for k in 0..want.len() {
        let mut best = (f64::INFINITY, 0);
        for (j, w) in want.iter().enumerate() {
            if !used[j] {
                let d = (wr[k] - w.0).hypot(wi[k] - w.1);
                if d < best.0 {
                    best = (d, j);
                }
            }
        }
        used[best.1] = true;
        worst = worst.max(best.0);
    }
    worst
}

/// `S D S⁻¹` with `D` block diagonal (real eigenvalues and 2×2 rotation-scaling
/// blocks for complex pairs): a matrix with a known spectrum.
#[test]
fn recovers_known_spectra_of_similar_matrices() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    const N: usize = 24;
    for trial in 0..50 {
        let mut want = Vec::new();
        let mut d = nalgebra::SMatrix::<f64, N, N>::zeros();
        let mut k = 0;
        while k < N {
            if k + 1 < N && rng.random_bool(0.5) {
                let (re, im) = (rng.random_range(-3.0..3.0), rng.random_range(0.01..2.0));
                d[(k, k)] = re;
                d[(k + 1, k + 1)] = re;
                d[(k, k + 1)] = im;
                d[(k + 1, k)] = -im;
                want.push((re, im));
                want.push((re, -im));
                k += 2;
            } else {
                let re = rng.random_range(-5.0..5.0);
                d[(k, k)] = re;
                want.push((re, 0.0));
                k += 1;
            }
        }
        let s = nalgebra::SMatrix::<f64, N, N>::from_fn(|_, _| rng.random_range(-1.0..1.0))
            + nalgebra::SMatrix::<f64, N, N>::identity() * 3.0;
        let m = s * d * s.try_inverse().unwrap();
        let mut a: Square<N> = [[0.0; N]; N];
        for i in 0..N {
            for j in 0..N {
                a[i][j] = m[(i, j)];
            }
        }
        let (mut wr, mut wi) = ([0.0; N], [0.0; N]);
        assert!(eigenvalues(&mut a, N, &mut wr, &mut wi), "trial {trial}");
        let err = max_mismatch(&wr, &wi, &want);
        assert!(err < 1e-8, "trial {trial}: eigenvalue error {err}");
    }
}

/// Companion matrix of a polynomial with known roots spanning eight decades.
#[test]
fn companion_matrix_roots_over_many_scales() {
    const N: usize = 8;
    let roots = [1e-3, -2e-2, 0.5, -1.0, 7.0, -40.0, 300.0, 3741.0];
    // Coefficients of Π (x − r), monic, low to high.
    let mut c = vec![1.0];
    for r in roots {
        let mut n = vec![0.0; c.len() + 1];
        for (i, ci) in c.iter().enumerate() {
            n[i + 1] += ci;
            n[i] -= r * ci;
        }
        c = n;
    }
    let mut a: Square<N> = [[0.0; N]; N];
    for i in 0..N - 1 {
        a[i][i + 1] = 1.0;
    }
    for j in 0..N {
        a[N - 1][j] = -c[j];
    }
    let (mut wr, mut wi) = ([0.0; N], [0.0; N]);
    assert!(eigenvalues(&mut a, N, &mut wr, &mut wi));
    for r in roots {
        let rel = wr
            .iter()
            .zip(&wi)
            .map(|(x, y)| (x - r).hypot(*y) / r.abs())
            .fold(f64::INFINITY, f64::min);
        assert!(rel < 1e-9, "root {r}: relative error {rel}");
    }
}

/// The leading-block path (`n < N`, variable-length loops) against the
/// fixed-size path (`n = N`) on the same matrix; entries outside the block are
/// junk that must not leak in.
#[test]
fn leading_block_matches_whole_matrix() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    const N: usize = 9;
    let mut full: Square<N> = [[0.0; N]; N];
    for row in full.iter_mut() {
        for x in row.iter_mut() {
            *x = rng.random_range(-1.0..1.0);
        }
    }
    let mut big: Square<12> = [[7.0; 12]; 12];
    for i in 0..N {
        big[i][..N].copy_from_slice(&full[i]);
    }
    let (mut wr, mut wi) = ([0.0; N], [0.0; N]);
    assert!(eigenvalues(&mut full, N, &mut wr, &mut wi));
    let (mut br, mut bi) = ([0.0; 12], [0.0; 12]);
    assert!(eigenvalues(&mut big, N, &mut br, &mut bi));
    let want: Vec<(f64, f64)> = wr.iter().zip(&wi).map(|(r, i)| (*r, *i)).collect();
    let err = max_mismatch(&br[..N], &bi[..N], &want);
    assert!(err < 1e-12, "eigenvalue mismatch {err}");
}

/// The AVX2 kernels (where the CPU has them) against the portable loops, bit for
/// bit, on random Hessenberg matrices: whole (16, 24) and leading blocks (9 of 16).
#[test]
fn qr_kernels_match_portable_bit_for_bit() {
    fn check<const N: usize>(rng: &mut ChaCha8Rng, n: usize) {
        let mut a: Square<N> = [[0.0; N]; N];
        for (i, row) in a.iter_mut().enumerate() {
            for (j, x) in row.iter_mut().enumerate() {
                // Hessenberg inside the block, junk outside it.
                if j + 1 >= i || i >= n || j >= n {
                    *x = rng.random_range(-1.0..1.0);
                }
            }
        }
        let (mut wr, mut wi) = ([0.0; N], [0.0; N]);
        let (mut pr, mut pi) = ([0.0; N], [0.0; N]);
        assert!(hqr(&a, n, &mut wr, &mut wi));
        assert!(hqr_with::<N, false>(&a, n, &mut pr, &mut pi));
        for k in 0..n {
            assert_eq!(wr[k].to_bits(), pr[k].to_bits(), "n = {n}, re {k}");
            assert_eq!(wi[k].to_bits(), pi[k].to_bits(), "n = {n}, im {k}");
        }
    }
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for _ in 0..50 {
        check::<16>(&mut rng, 16);
        check::<24>(&mut rng, 24);
        check::<16>(&mut rng, 9);
    }
}

/// Two and four problems through `eigenvalues_many` (QR iterations interleaved)
/// against each through `eigenvalues`, bit for bit: random dense matrices of
/// different scales (so the iterations deflate at different sweeps and end at
/// different times), whole (16, 24) and leading blocks (9 of 16), tiny blocks, and a
/// failing problem (NaN) beside regular ones.
#[test]
fn interleaved_iterations_match_single_bit_for_bit() {
    fn random<const N: usize>(rng: &mut ChaCha8Rng, scale: f64) -> Square<N> {
        std::array::from_fn(|_| std::array::from_fn(|_| scale * rng.random_range(-1.0..1.0)))
    }
    fn check<const N: usize, const M: usize>(a: [Square<N>; M], n: usize) -> [bool; M] {
        let mut single = a;
        let (mut wr, mut wi) = ([[0.0; N]; M], [[0.0; N]; M]);
        let ok: [bool; M] =
            std::array::from_fn(|i| eigenvalues(&mut single[i], n, &mut wr[i], &mut wi[i]));
        let mut many = a;
        let (mut pr, mut pi) = ([[0.0; N]; M], [[0.0; N]; M]);
        let got = eigenvalues_many(&mut many, n, &mut pr, &mut pi);
        assert_eq!(got, ok, "n = {n}");
        for i in 0..M {
            if ok[i] {
                for k in 0..n {
                    assert_eq!(
                        wr[i][k].to_bits(),
                        pr[i][k].to_bits(),
                        "n = {n}, re {i} {k}"
                    );
                    assert_eq!(
                        wi[i][k].to_bits(),
                        pi[i][k].to_bits(),
                        "n = {n}, im {i} {k}"
                    );
                }
            }
        }
        got
    }
    let mut rng = ChaCha8Rng::seed_from_u64(23);
    for t in 0..30 {
        let s: [f64; 4] = std::array::from_fn(|i| 10f64.powi((t * (i as i32 + 1)) % 7 - 3));
        let r16 = |rng: &mut ChaCha8Rng| -> [Square<16>; 4] {
            std::array::from_fn(|i| random(rng, s[i]))
        };
        let m = r16(&mut rng);
        assert_eq!(check::<16, 2>([m[0], m[1]], 16), [true; 2]);
        assert_eq!(check::<16, 4>(m, 16), [true; 4]);
        assert_eq!(check::<16, 4>(r16(&mut rng), 9), [true; 4]);
        let m24 = [random::<24>(&mut rng, s[0]), random::<24>(&mut rng, s[1])];
        assert_eq!(check::<24, 2>(m24, 24), [true; 2]);
        for n in 0..4 {
            check::<4, 4>(std::array::from_fn(|i| random(&mut rng, s[i])), n);
        }
    }
    let mut bad: Square<16> = random(&mut rng, 1.0);
    bad[3][5] = f64::NAN;
    let good: Square<16> = random(&mut rng, 1.0);
    assert_eq!(check::<16, 2>([bad, good], 16), [false, true]);
    assert_eq!(
        check::<16, 4>([good, good, bad, good], 16),
        [true, true, false, true]
    );
}

#[test]
fn nan_input_is_reported_not_looped_on() {
    let mut a: Square<4> = [
        [1.0, 2.0, 0.0, 0.0],
        [0.5, f64::NAN, 1.0, 0.0],
        [0.0, 1.0, 2.0, 3.0],
        [0.0, 0.0, 1.0, 1.0],
    ];
    let (mut wr, mut wi) = ([0.0; 4], [0.0; 4]);
    assert!(!eigenvalues(&mut a, 4, &mut wr, &mut wi));
}

/// The inner scaling loops of the balancing are bounded: an infinite off-diagonal
/// entry (whose column sum `c /= 4` stayed inf forever) is left alone, and a row and
/// column sum 2^2100 apart keep the scale factor finite.
#[test]
fn balancing_ends_on_infinite_and_extreme_entries() {
    let mut a: Square<3> = [[1.0, f64::INFINITY, 0.0], [1.0, 2.0, 1.0], [0.0, 1.0, 3.0]];
    balance(&mut a, 3);
    assert!(a[0][1].is_infinite() && a[1][0] == 1.0, "{a:?}");
    let (mut wr, mut wi) = ([0.0; 3], [0.0; 3]);
    let mut a2 = a;
    // Reported (non-finite entries) or not, but it returns.
    let _ = eigenvalues(&mut a2, 3, &mut wr, &mut wi);

    // [[0, x], [y, 0]] with x = 1e308, y = 5e-324 (subnormal): eigenvalues ±√(x y),
    // which balancing must not change (before, f = 2^1049 overflowed to inf and the
    // entries became 0 and inf).
    let (x, y) = (1e308, 5e-324);
    let mut b: Square<2> = [[0.0, x], [y, 0.0]];
    balance(&mut b, 2);
    assert!(b.iter().flatten().all(|v| v.is_finite()), "{b:?}");
    assert_eq!(
        b[0][1] * b[1][0],
        x * y,
        "diagonal similarity by powers of 2"
    );
    let (mut wr, mut wi) = ([0.0; 2], [0.0; 2]);
    let mut b = [[0.0, x], [y, 0.0]];
    assert!(eigenvalues(&mut b, 2, &mut wr, &mut wi));
    let want = (x * y).sqrt();
    let mut got = wr;
    got.sort_by(f64::total_cmp);
    assert!(
        (got[0] + want).abs() <= 1e-15 * want && (got[1] - want).abs() <= 1e-15 * want,
        "{wr:?} {wi:?} vs ±{want}"
    );
}
