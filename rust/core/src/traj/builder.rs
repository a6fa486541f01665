//! Building a [`Pp`] piece by piece, with the check that float64 carries every
//! piece's coefficients (the constructors of every trajectory method use it).

use super::invalid;
use super::piece::shift;
use super::pp::Pp;
use crate::error::Result;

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
}
