//! Building a [`Pp`] piece by piece, with the check that float64 carries every
//! piece's coefficients (the constructors of every trajectory method use it).

use super::invalid;
use super::piece::shift;
use super::pp::Pp;
use crate::error::Result;
use crate::simd::avx2_dispatch;

/// Incremental construction of a [`Pp`] from consecutive pieces.
#[derive(Debug)]
pub(crate) struct PpBuilder {
    n: usize,
    order: usize,
    /// The pieces' true degree (≤ order − 1: LSPB stores parabolas as cubics).
    degree: usize,
    breaks: Vec<f64>,
    coefs: Vec<f64>,
}

impl PpBuilder {
    /// A builder for `n` joints and polynomials of `order` coefficients (degree + 1).
    pub(crate) fn new(n: usize, order: usize) -> Self {
        Self {
            n,
            order,
            degree: order.saturating_sub(1),
            breaks: vec![0.0],
            coefs: Vec::new(),
        }
    }

    /// A builder holding consecutive pieces already: `times` (from 0, strictly
    /// increasing) are their breaks and `coefs` their `(times.len() − 1) × n × order`
    /// coefficients, each piece in powers of the time since its start — what
    /// [`PpBuilder::piece`] would have built from them one by one (a first break of
    /// −0 is stored as +0, as `piece` stores it).
    pub(crate) fn from_pieces(n: usize, order: usize, times: &[f64], coefs: Vec<f64>) -> Self {
        let mut breaks = times.to_vec();
        if let Some(first) = breaks.first_mut() {
            *first = 0.0;
        }
        Self {
            n,
            order,
            degree: order.saturating_sub(1),
            breaks,
            coefs,
        }
    }

    /// The same builder for pieces of at most `degree` (their higher coefficients
    /// are zero by construction), for [`PpBuilder::check_normal`].
    pub(crate) fn with_degree(mut self, degree: usize) -> Self {
        self.degree = degree.min(self.order.saturating_sub(1));
        self
    }

    /// The end of the pieces so far.
    pub(crate) fn end(&self) -> f64 {
        self.breaks.last().copied().unwrap_or(0.0)
    }

    /// Appends the piece that runs from the current end to `t_end`; `coefs` holds
    /// `n × order` coefficients in powers of `t − origin` (joint-major). The piece is
    /// re-centred exactly on the current end when `origin` differs from it, and
    /// skipped when `t_end` is not after the current end (an empty piece).
    pub(crate) fn piece(&mut self, origin: f64, t_end: f64, coefs: &[f64]) {
        let start = self.end();
        if t_end <= start || coefs.len() != self.n * self.order {
            return;
        }
        let base = self.coefs.len();
        self.coefs.extend_from_slice(coefs);
        for c in self.coefs[base..].chunks_exact_mut(self.order) {
            shift(c, start - origin);
        }
        self.breaks.push(t_end);
    }

    /// The finished trajectory; `duration` is the expected end (the last break is
    /// set to it exactly, absorbing rounding). `param` names the caller's argument
    /// that set the spans (`duration`, `times`), for the error of
    /// [`PpBuilder::check_normal`].
    pub(crate) fn finish(mut self, duration: f64, param: &'static str) -> Result<Pp> {
        let segs = self.breaks.len() - 1;
        if let Some(last) = self.breaks.last_mut() {
            if segs > 0 && (*last - duration).abs() <= 1e-9 * duration.abs() {
                *last = duration;
            }
        }
        self.check_normal(param)?;
        Pp::new(self.n, self.order, self.breaks, self.coefs)
    }

    /// Refuses a piece whose motion is too small for its span to be carried by
    /// float64 coefficients.
    ///
    /// A piece of joint `j` over `h` seconds moves by at most `M = Σ_{1≤k≤m} |c_k| h^k`
    /// (position units; `m` the pieces' degree). Its degree-`k` coefficient is of size up to `M/h^k`, and is
    /// computed to `ε·M/h^k` only while that is a normal float64: below
    /// `f64::MIN_POSITIVE` (2.2e-308) it is subnormal or zero, its absolute error is
    /// fixed at 4.9e-324 and the piece no longer ends where it should (a quintic
    /// from 0 to 1e-300 over 80,462 s ended at −5e-300). A piece that does not move
    /// (`M = 0`) is exact and passes; a coefficient that overflowed is refused too.
    /// The spans themselves are checked by [`super::check_span`] before.
    fn check_normal(&self, param: &'static str) -> Result<()> {
        if self.all_normal() {
            return Ok(());
        }
        self.check_each(param)
    }

    /// [`PpBuilder::check_normal`] piece by piece, with the error of the first
    /// piece that fails.
    fn check_each(&self, param: &'static str) -> Result<()> {
        for (s, w) in self.breaks.windows(2).enumerate() {
            let [a, b] = w else { continue };
            let h = b - a;
            let piece = &self.coefs[s * self.n * self.order..(s + 1) * self.n * self.order];
            for (j, c) in piece.chunks_exact(self.order).enumerate() {
                let mut hk = 1.0;
                let mut motion = 0.0f64;
                for ck in c.iter().take(self.degree + 1).skip(1) {
                    hk *= h;
                    motion += ck.abs() * hk;
                }
                if !motion.is_finite() || !c.iter().all(|x| x.is_finite()) {
                    return Err(invalid(
                        param,
                        format!(
                            "joint {j}'s piece over a span of {h:e} s needs coefficients \
                             beyond float64's range (they scale as move/span^{}): move by \
                             less, over more time, or rescale the position or time unit",
                            self.degree
                        ),
                    ));
                }
                if motion == 0.0 {
                    continue;
                }
                // The smallest coefficient bound M/h^k over k ≥ 1: at k = 1 for
                // spans below 1 s, at the top degree above.
                let (deg, top) = if h < 1.0 { (1, h) } else { (self.degree, hk) };
                let smallest = motion / top;
                if smallest < f64::MIN_POSITIVE {
                    return Err(invalid(
                        param,
                        format!(
                            "joint {j} moves by {motion:e} over a span of {h:e} s, so its \
                             degree-{deg} coefficient is of size {smallest:e}, below float64's \
                             normal range ({:e}): it would lose its precision; move by \
                             more, over less time, or rescale the position or time unit",
                            f64::MIN_POSITIVE
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    /// Whether [`PpBuilder::check_normal`] passes, for cubic pieces (order 4,
    /// degree 3: the splines): the same arithmetic in the same order (`M` from
    /// `|c₁|h`, `h² = h·h`, `h³ = h²·h`; `M/top` against `f64::MIN_POSITIVE`) for every
    /// joint, without an early exit (it vectorises); `false` for other orders, no joints, or when
    /// any piece fails (the full check then finds and words the failure).
    fn all_normal(&self) -> bool {
        if self.order != 4 || self.degree != 3 || self.n == 0 {
            return false;
        }
        let width = self.n * 4;
        if self.coefs.len() != (self.breaks.len() - 1) * width {
            return false;
        }
        if self.n == 6 {
            return cubics_normal6(&self.breaks, &self.coefs);
        }
        let mut bad = false;
        for (w, piece) in self.breaks.windows(2).zip(self.coefs.chunks_exact(width)) {
            let h = w[1] - w[0];
            let (h2, h3) = (h * h, h * h * h);
            let top = if h < 1.0 { h } else { h3 };
            for c in piece.chunks_exact(4) {
                bad |= !cubic_normal(c, h, h2, h3, top);
            }
        }
        !bad
    }
}

/// One joint's cubic piece passes [`PpBuilder::check_normal`] (`h2 = h·h`,
/// `h3 = h2·h`, `top` = `h` below 1 s, else `h3`).
#[inline(always)]
fn cubic_normal(c: &[f64], h: f64, h2: f64, h3: f64, top: f64) -> bool {
    let motion = c[1].abs() * h + c[2].abs() * h2 + c[3].abs() * h3;
    let finite = motion.is_finite()
        & c[0].is_finite()
        & c[1].is_finite()
        & c[2].is_finite()
        & c[3].is_finite();
    finite & ((motion == 0.0) | (motion / top >= f64::MIN_POSITIVE))
}

avx2_dispatch!(
    /// [`PpBuilder::all_normal`] for six joints, compiled for AVX2 where the CPU
    /// has it: [`cubic_normal`] of every joint of a piece in one straight pass.
    fn cubics_normal6[](breaks: &[f64], coefs: &[f64]) -> bool = cubics_normal6_impl
);

#[inline(always)]
fn cubics_normal6_impl(breaks: &[f64], coefs: &[f64]) -> bool {
    let mut ok = [true; 6];
    for (w, piece) in breaks.windows(2).zip(coefs.chunks_exact(24)) {
        let h = w[1] - w[0];
        let (h2, h3) = (h * h, h * h * h);
        let top = if h < 1.0 { h } else { h3 };
        for (o, c) in ok.iter_mut().zip(piece.chunks_exact(4)) {
            *o &= cubic_normal(c, h, h2, h3, top);
        }
    }
    ok.iter().all(|&o| o)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fast_check_agrees_with_the_piece_by_piece_one() {
        // Cubic pieces at the edges of float64's range: subnormal motions, zero
        // motion, overflow, NaN and spans on both sides of 1 s.
        let tiny = f64::MIN_POSITIVE;
        let cases: [(f64, [f64; 4]); 10] = [
            (0.5, [1.0, 2.0, -3.0, 4.0]),
            (2.0, [1.0, 2.0, -3.0, 4.0]),
            (0.5, [7.0, 0.0, 0.0, 0.0]),
            (0.5, [0.0, tiny, 0.0, 0.0]),
            (0.5, [0.0, tiny * 0.25, 0.0, 0.0]),
            (4.0, [0.0, 0.0, 0.0, tiny]),
            (4.0, [0.0, tiny, 0.0, 0.0]),
            (1e-3, [0.0, 1e308, 1e308, 1e308]),
            (0.5, [f64::NAN, 1.0, 0.0, 0.0]),
            (1e200, [0.0, 1.0, 0.0, 0.0]),
        ];
        for (h, c) in cases {
            for n in [1usize, 3, 6] {
                let mut coefs = Vec::new();
                for j in 0..n {
                    // The case on the last joint, an ordinary piece on the others.
                    coefs.extend(if j + 1 == n { c } else { [0.0, 1.0, 0.5, 0.25] });
                }
                let b = PpBuilder::from_pieces(n, 4, &[0.0, h], coefs);
                let each = b.check_each("times").is_ok();
                assert_eq!(b.all_normal(), each, "h = {h:e}, {c:?}");
                assert_eq!(b.check_normal("times").is_ok(), each);
            }
        }
        // No joints (refused later by `Pp::new`): the piece-by-piece check, no panic.
        let none = PpBuilder::from_pieces(0, 4, &[0.0, 1.0], Vec::new());
        assert!(!none.all_normal() && none.check_normal("times").is_ok());
        // Other orders take the piece-by-piece check.
        let q = PpBuilder::from_pieces(1, 6, &[0.0, 1.0], vec![0.0, 1.0, 0.0, 0.0, 0.0, 0.0]);
        assert!(!q.all_normal() && q.check_normal("times").is_ok());
    }

    #[test]
    fn all_finite_finds_every_nan_and_inf() {
        let mut x = vec![1.5; 37];
        assert!(super::super::all_finite(&x) && super::super::all_finite(&[]));
        for i in [0, 7, 8, 31, 32, 36] {
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                x[i] = bad;
                assert!(!super::super::all_finite(&x), "{i} {bad}");
                x[i] = -0.0;
                assert!(super::super::all_finite(&x));
                x[i] = 1.5;
            }
        }
        x[3] = f64::MAX;
        x[4] = -f64::MAX;
        x[5] = 5e-324;
        assert!(super::super::all_finite(&x));
    }
}
