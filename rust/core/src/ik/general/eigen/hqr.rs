//! The Francis double-shift QR iteration of [`super`] (EISPACK `hqr`) as a resumable
//! state ([`Qr`]): the search for a small subdiagonal entry, deflation and the shift
//! of the next sweep ([`Qr::next_sweep`]) apart from the sweep's positions
//! ([`Qr::reflector`], [`Qr::apply`]), so that one problem runs its sweeps one after
//! the other ([`hqr_padded`]) and several independent problems run theirs interleaved
//! position by position ([`hqr_interleaved`]).
//!
//! A sweep is a chain of dependent reflector steps (each reads the bulge the previous
//! one left), so one problem's iteration is bound by that chain's latency; several
//! problems' chains interleaved give the out-of-order core independent work to
//! overlap (measured on random 16×16 Hessenberg matrices, AMD EPYC: 1.25× for two
//! problems, 1.5× for four). Each problem performs exactly its own operations, in its own order, so
//! the results of either entry point are bit-identical to each other.

#[cfg(target_arch = "x86_64")]
use super::simd;

fn sign(a: f64, b: f64) -> f64 {
    if b >= 0.0 {
        a.abs()
    } else {
        -a.abs()
    }
}

/// The reflector of one sweep position `k` (`I − u vᵀ`, `u = (x, y, z)`,
/// `v = (1, q, r)`; 2×2 at the sweep's last position).
struct Reflector {
    k: usize,
    last: bool,
    u: [f64; 3],
    v: [f64; 2],
}

/// What [`Qr::next_sweep`] found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Next {
    /// Every eigenvalue has converged.
    Done,
    /// The sweep cap was reached (some eigenvalue did not converge).
    Failed,
    /// A sweep on rows and columns `l..=nu` is set up: run [`Qr::position`] for
    /// `k` in `l..nu`.
    Sweep,
}

/// The state of `hqr` on the leading `n×n` block of one padded matrix (see
/// [`hqr_padded`]): the active block's last row `nn`, the accumulated exceptional
/// shift `t`, the sweep counts, and the current sweep's window and first column.
pub(super) struct Qr<'a, const R: usize, const P: usize, const AVX: bool> {
    a: &'a mut [[f64; P]; R],
    wr: &'a mut [f64],
    wi: &'a mut [f64],
    anorm: f64,
    nn: isize,
    t: f64,
    total: usize,
    cap: usize,
    its: usize,
    /// The current sweep: rows and columns `l..=nu`, first column `(p, q, r)`.
    l: usize,
    nu: usize,
    pqr: [f64; 3],
}

impl<'a, const R: usize, const P: usize, const AVX: bool> Qr<'a, R, P, AVX> {
    /// The iteration on the leading `n×n` block of `a` (destroyed): `n + 3 ≤ R` rows
    /// and `n + 3 ≤ P` columns, rows n..R zero; entries right of the block are
    /// updated but never read. `None` (the iteration fails) when the sizes do not
    /// fit or the block's norm is not finite.
    #[inline(always)]
    pub(super) fn new(
        a: &'a mut [[f64; P]; R],
        n: usize,
        wr: &'a mut [f64],
        wi: &'a mut [f64],
    ) -> Option<Self> {
        if n + 3 > R || n + 3 > P || wr.len() < n || wi.len() < n {
            return None;
        }
        let mut anorm = 0.0;
        for i in 0..n {
            for j in i.saturating_sub(1)..n {
                anorm += a[i][j].abs();
            }
        }
        if !anorm.is_finite() {
            return None;
        }
        // The sweeps read a[i][i − 2] and a[i][i − 3] (the bulge) and leave them zero.
        for i in 2..n {
            a[i][i - 2] = 0.0;
            if i >= 3 {
                a[i][i - 3] = 0.0;
            }
        }
        Some(Self {
            a,
            wr,
            wi,
            anorm,
            nn: n as isize - 1,
            t: 0.0,
            total: 0,
            cap: 30 * n.max(1),
            its: 0,
            l: 0,
            nu: 0,
            pqr: [0.0; 3],
        })
    }

    /// Deflates converged eigenvalues (one or a pair at the bottom of the active
    /// block, written to `wr`, `wi`) until a sweep is needed, then sets it up: the
    /// exceptional shift after 10 and 20 sweeps on one eigenvalue, and the first
    /// column of `(H − σ1)(H − σ2)` at the top of the active block.
    #[inline(always)]
    pub(super) fn next_sweep(&mut self) -> Next {
        let a = &mut *self.a;
        // Bounded: each pass deflates one or two eigenvalues (nn falls) or returns.
        while self.nn >= 0 {
            // nn < n ≤ min(R, P) − 3; the bound (a no-op) lets the compiler drop the
            // index checks.
            let nu = (self.nn as usize)
                .min(R.saturating_sub(4))
                .min(P.saturating_sub(4));
            // Look for a single small subdiagonal element.
            let mut l = nu;
            while l >= 1 {
                let mut s = a[l - 1][l - 1].abs() + a[l][l].abs();
                if s == 0.0 {
                    s = self.anorm;
                }
                if a[l][l - 1].abs() + s == s {
                    a[l][l - 1] = 0.0;
                    break;
                }
                l -= 1;
            }
            let t = self.t;
            let mut x = a[nu][nu];
            if l == nu {
                self.wr[nu] = x + t;
                self.wi[nu] = 0.0;
                self.nn -= 1;
                self.its = 0;
                continue;
            }
            let mut y = a[nu - 1][nu - 1];
            let mut w = a[nu][nu - 1] * a[nu - 1][nu];
            if l == nu - 1 {
                let p = 0.5 * (y - x);
                let q = p * p + w;
                let mut z = q.abs().sqrt();
                x += t;
                if q >= 0.0 {
                    z = p + sign(z, p);
                    self.wr[nu - 1] = x + z;
                    self.wr[nu] = if z != 0.0 { x - w / z } else { x + z };
                    self.wi[nu - 1] = 0.0;
                    self.wi[nu] = 0.0;
                } else {
                    self.wr[nu - 1] = x + p;
                    self.wr[nu] = x + p;
                    self.wi[nu - 1] = -z;
                    self.wi[nu] = z;
                }
                self.nn -= 2;
                self.its = 0;
                continue;
            }
            if self.total >= self.cap {
                return Next::Failed;
            }
            if self.its == 10 || self.its == 20 {
                // Exceptional shift.
                self.t += x;
                for i in 0..=nu {
                    a[i][i] -= x;
                }
                let s = a[nu][nu - 1].abs() + a[nu - 1][nu - 2].abs();
                x = 0.75 * s;
                y = x;
                w = -0.4375 * s * s;
            }
            self.its += 1;
            self.total += 1;
            // First column of (H − σ1)(H − σ2) at the top of the active block (÷ a[l+1][l]).
            // The sweep starts at l: EISPACK's search for two consecutive small
            // subdiagonal elements (to start lower) found one in 8% of the sweeps
            // here and cost more than it saved.
            let z = a[l][l];
            let rr = x - z;
            let ss = y - z;
            self.pqr = [
                (rr * ss - w) / a[l + 1][l] + a[l][l + 1],
                a[l + 1][l + 1] - z - rr - ss,
                a[l + 2][l + 1],
            ];
            self.l = l;
            self.nu = nu;
            return Next::Sweep;
        }
        Next::Done
    }

    /// The number of positions of the current sweep (`k` in `l..nu`).
    #[inline(always)]
    pub(super) fn len(&self) -> usize {
        self.nu - self.l
    }

    /// Position `l + j` (`j <` [`Qr::len`]) of the current double QR step on rows and
    /// columns `l..=nu`: its reflector ([`Qr::reflector`]) applied ([`Qr::apply`]).
    #[inline(always)]
    pub(super) fn position(&mut self, j: usize) {
        if let Some(h) = self.reflector(j) {
            self.apply(&h);
        }
    }

    /// The reflector of position `l + j` (`None`: nothing to do there, a zero or
    /// non-finite bulge column): from the bulge the previous position left (the
    /// sweep's first column at `l`), which is annihilated here, so the matrix stays
    /// exactly Hessenberg between sweeps. A chain of scalar operations (a square
    /// root, two divisions); [`hqr_interleaved`] runs every problem's reflector
    /// before their updates, so that the chains overlap.
    #[inline(always)]
    fn reflector(&mut self, j: usize) -> Option<Reflector> {
        let (l, nu) = (
            self.l,
            self.nu.min(R.saturating_sub(4)).min(P.saturating_sub(4)),
        );
        let k = l + j;
        if k >= nu {
            return None;
        }
        let a = &mut *self.a;
        let last = k + 1 == nu;
        let [mut p, mut q, mut r] = self.pqr;
        if k != l {
            p = a[k][k - 1];
            q = a[k + 1][k - 1];
            a[k + 1][k - 1] = 0.0;
            r = 0.0;
            if !last {
                r = a[k + 2][k - 1];
                a[k + 2][k - 1] = 0.0;
            }
        }
        // Only the direction of (p, q, r) matters; it is rescaled only where
        // the squares could under- or overflow.
        let xk = p.abs() + q.abs() + r.abs();
        let plain = (1e-140..=1e140).contains(&xk);
        if !plain {
            if xk == 0.0 || !xk.is_finite() {
                return None;
            }
            let inv = 1.0 / xk;
            p *= inv;
            q *= inv;
            r *= inv;
        }
        let s = sign((p * p + q * q + r * r).sqrt(), p);
        if k != l {
            a[k][k - 1] = if plain { -s } else { -s * xk };
        }
        p += s;
        let (inv_s, inv_p) = (1.0 / s, 1.0 / p);
        Some(Reflector {
            k,
            last,
            u: [p * inv_s, q * inv_s, r * inv_s],
            v: [q * inv_p, r * inv_p],
        })
    }

    /// The update of one position by its reflector `h`: rows k..=k+2 from the left,
    /// columns k..=k+2 from the right (two of each at the sweep's last position).
    #[inline(always)]
    fn apply(&mut self, h: &Reflector) {
        let (l, nu) = (
            self.l,
            self.nu.min(R.saturating_sub(4)).min(P.saturating_sub(4)),
        );
        let [xx, yy, zz] = h.u;
        let [q, r] = h.v;
        if h.last {
            reflect2(self.a, l, h.k, nu, [xx, yy], q);
        } else {
            reflect3::<R, P, AVX>(self.a, l, h.k, nu, [xx, yy, zz], [q, r]);
        }
    }

    /// The current sweep, position by position.
    #[inline(always)]
    fn sweep(&mut self) {
        for j in 0..self.len() {
            self.position(j);
        }
    }

    /// The iteration to its end: `true` when every eigenvalue converged.
    #[inline(always)]
    fn run(&mut self) -> bool {
        // Bounded: at most `cap` sweeps, then `Failed`.
        loop {
            match self.next_sweep() {
                Next::Sweep => self.sweep(),
                Next::Done => return true,
                Next::Failed => return false,
            }
        }
    }
}

/// `hqr` on the leading `n×n` block of `a` (destroyed): `n + 3 ≤ R` rows and
/// `n + 3 ≤ P` columns (else `false`), rows n..R zero; entries right of the block are
/// updated but never read. As in EISPACK the sweeps update rows and columns `l..=nu`
/// of the active block only; the AVX2 kernels' chunks of four also update entries
/// right of it (columns past `nu`, never read again) and apply the column reflector
/// to rows below the bulge, whose entries in the three columns are exact zeros (a
/// no-op: `x − 0 = x`). Returns `false` if some eigenvalue did not converge within
/// `30·n` sweeps in total.
#[inline(always)]
pub(super) fn hqr_padded<const R: usize, const P: usize, const AVX: bool>(
    a: &mut [[f64; P]; R],
    n: usize,
    wr: &mut [f64],
    wi: &mut [f64],
) -> bool {
    Qr::<R, P, AVX>::new(a, n, wr, wi).is_some_and(|mut qr| qr.run())
}

/// The 3×3 reflector `I − u vᵀ` (`u = (x, y, z)`, `v = (1, q, r)`) of sweep position
/// `k` from the left on rows k..=k+2 (columns k..=nu) and from the right on columns
/// k..=k+2 (rows l..=min(k+3, nu)); with `AVX` by [`simd::reflect3`].
#[inline(always)]
fn reflect3<const R: usize, const P: usize, const AVX: bool>(
    a: &mut [[f64; P]; R],
    l: usize,
    k: usize,
    nu: usize,
    u: [f64; 3],
    v: [f64; 2],
) {
    #[cfg(target_arch = "x86_64")]
    if AVX {
        #[allow(unsafe_code)]
        // SAFETY: `AVX` is true only in the instantiation of `hqr_with` that the
        // AVX2 builds of `hqr` and `eigenvalues` call, after the dispatch found that
        // the CPU has AVX2.
        unsafe {
            simd::reflect3(a, l, k, nu, u, v)
        };
        return;
    }
    let ([x, y, z], [q, r]) = (u, v);
    if let [r0, r1, r2, ..] = &mut a[k..] {
        for ((x0, x1), x2) in r0[k..=nu]
            .iter_mut()
            .zip(&mut r1[k..=nu])
            .zip(&mut r2[k..=nu])
        {
            let pp = *x0 + q * *x1 + r * *x2;
            *x2 -= pp * z;
            *x1 -= pp * y;
            *x0 -= pp * x;
        }
    }
    for row in a[l..=nu.min(k + 3)].iter_mut() {
        if let [x0, x1, x2] = &mut row[k..k + 3] {
            let pp = x * *x0 + y * *x1 + z * *x2;
            *x2 -= pp * r;
            *x1 -= pp * q;
            *x0 -= pp;
        }
    }
}

/// The 2×2 reflector of the last sweep position `k = nu − 1` (`u = (x, y)`,
/// `v = (1, q)`): rows k, k+1 (columns k..=nu) and columns k, k+1 (rows l..=nu).
#[inline(always)]
fn reflect2<const R: usize, const P: usize>(
    a: &mut [[f64; P]; R],
    l: usize,
    k: usize,
    nu: usize,
    [x, y]: [f64; 2],
    q: f64,
) {
    if let [r0, r1, ..] = &mut a[k..] {
        for (x0, x1) in r0[k..=nu].iter_mut().zip(&mut r1[k..=nu]) {
            let pp = *x0 + q * *x1;
            *x1 -= pp * y;
            *x0 -= pp * x;
        }
    }
    for row in a[l..=nu].iter_mut() {
        if let [x0, x1] = &mut row[k..k + 2] {
            let pp = x * *x0 + y * *x1;
            *x1 -= pp * q;
            *x0 -= pp;
        }
    }
}

/// [`hqr_padded`] on `M` independent problems of the same size `n`, their sweeps
/// interleaved position by position: at each position every iterating problem's
/// reflector (independent scalar chains), then their updates. Each problem's
/// results are bit-identical to [`hqr_padded`]'s on it.
#[inline(always)]
pub(super) fn hqr_interleaved<const R: usize, const P: usize, const AVX: bool, const M: usize>(
    a: [&mut [[f64; P]; R]; M],
    n: usize,
    wr: [&mut [f64]; M],
    wi: [&mut [f64]; M],
) -> [bool; M] {
    let mut it = a.into_iter().zip(wr).zip(wi);
    let mut qrs: [Option<Qr<'_, R, P, AVX>>; M] = std::array::from_fn(|_| {
        let ((a, wr), wi) = it.next()?;
        Qr::new(a, n, wr, wi)
    });
    let mut ok = [false; M];
    let mut len = [0usize; M];
    // Bounded: each pass runs one sweep of every problem still iterating (at most
    // `cap` each) and ends when none is.
    loop {
        let mut most = 0;
        for i in 0..M {
            len[i] = 0;
            if let Some(q) = &mut qrs[i] {
                match q.next_sweep() {
                    Next::Sweep => {
                        len[i] = q.len();
                        most = most.max(len[i]);
                    }
                    done => {
                        ok[i] = done == Next::Done;
                        qrs[i] = None;
                    }
                }
            }
        }
        if most == 0 {
            return ok;
        }
        for j in 0..most {
            let h: [Option<Reflector>; M] = std::array::from_fn(|i| match &mut qrs[i] {
                Some(q) if j < len[i] => q.reflector(j),
                _ => None,
            });
            for (q, h) in qrs.iter_mut().zip(&h) {
                if let (Some(q), Some(h)) = (q, h) {
                    q.apply(h);
                }
            }
        }
    }
}
