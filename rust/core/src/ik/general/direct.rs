//! Stages 1–3 of the general solver on one arm: assembly of the reduced equations,
//! the eigenproblem of the pencil, and back-substitution of each root into joint
//! vectors — what both the direct path and the fallback's perturbed arms run.

use crate::frame::Frame;
use crate::ik::angles::Cs;
use crate::ik::general::arm::GeneralArm;
use crate::ik::general::assembly::{Reduced, Rhs};
use crate::ik::general::found::Candidates;
use crate::ik::general::params::RHO_QZ;
use crate::ik::general::recover;
use crate::ik::general::roots::{roots_eig, roots_eig_many, roots_qz, Method, PencilRoots};
use crate::ik::pose::flange_target;
use crate::robot::{Joints, Robot};

/// Stages 1–2 of one pose, done elsewhere (by [`Direct::stage_many`]): the
/// normalised target, the eliminated equations, and the pencil roots (`None` where
/// the pencil is singular at the pose — rank of `Q` below 8 — or no shift gives a
/// usable `A`, or the eigenproblem failed).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Staged<'s> {
    pub(crate) tp: &'s Frame,
    pub(crate) red: &'s Reduced,
    pub(crate) roots: Option<&'s PencilRoots>,
}

/// Stages 1–3 bound to one arm's general-solver data.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Direct<'r> {
    robot: &'r Robot,
    g: &'r GeneralArm,
    method: Method,
    /// Deflate the spurious roots (else the full 24×24 pencil).
    pub(crate) deflate: bool,
}

impl<'r> Direct<'r> {
    /// The stages for `robot` with its data `g` and eigenvalue method `method`.
    pub(crate) fn new(robot: &'r Robot, g: &'r GeneralArm, method: Method) -> Self {
        Self {
            robot,
            g,
            method,
            deflate: true,
        }
    }

    /// `T' = base⁻¹ T tool⁻¹` with the translation divided by L.
    pub(crate) fn normalised_target(&self, target: &Frame) -> Frame {
        let mut tp = flange_target(self.robot, target);
        tp.pos /= self.robot.scale();
        tp
    }

    /// The joint offset of joint 3 (pencil roots θ3 are internal angles, joint value
    /// + offset).
    pub(crate) fn offset3(&self) -> f64 {
        self.g.arm.offset[2]
    }

    /// Stage 1, assembly: the normalised target and the eliminated equations.
    pub(crate) fn reduce(&self, target: &Frame) -> (Frame, Reduced) {
        let tp = self.normalised_target(target);
        let red = Reduced::new(&self.g.lhs, &Rhs::new(&self.g.lhs, &tp));
        (tp, red)
    }

    /// Stage 2, eigenproblem: the near-real roots θ3 of the pencil with `μ < mu_max`,
    /// or `None` when the eigenvalue iteration fails (or, shifted-eig route, no shift
    /// gives `cond₁(A) < 1e10`: singular pencil).
    pub(crate) fn roots_mu(&self, red: &Reduced, mu_max: f64) -> Option<PencilRoots> {
        let defl = if self.deflate {
            self.g.defl.as_ref()
        } else {
            None
        };
        match self.method {
            Method::Qz => roots_qz(red, defl, mu_max),
            Method::ShiftedEig => roots_eig(red, defl, mu_max),
            Method::Auto if self.g.rho >= RHO_QZ => {
                roots_eig(red, defl, mu_max).or_else(|| roots_qz(red, defl, mu_max))
            }
            Method::Auto => roots_qz(red, defl, mu_max),
        }
    }

    /// Stage 3, back-substitution: the joint vector of each candidate root.
    pub(crate) fn candidates(
        &self,
        red: &Reduced,
        roots: &PencilRoots,
        tp: &Frame,
        out: &mut Candidates,
    ) {
        let mut th = [[0.0; 6]; 3];
        // Null vectors four roots at a time (AVX2 lanes), the rest per root.
        for group in roots.theta3[..roots.n].chunks(4) {
            let mut cs = [Cs { c: 1.0, s: 0.0 }; 4];
            for l in 0..4 {
                // A short group repeats its last root.
                cs[l] = match group.get(l) {
                    Some(&t3) => Cs::of(t3),
                    None => cs[group.len() - 1],
                };
            }
            let ys = recover::null_vectors4(red, &cs);
            for (l, &t3) in group.iter().enumerate() {
                let n = recover::angles(red, t3, cs[l], ys[l], &self.g.arm, tp, &mut th);
                for t in &th[..n] {
                    let q: Joints = std::array::from_fn(|i| t[i] - self.g.arm.offset[i]);
                    if q.iter().all(|v| v.is_finite()) {
                        out.push(q);
                    }
                }
            }
        }
    }

    /// Stages 1–2 of `M` poses: the normalised targets and eliminated equations, and
    /// the roots with `μ < mu_max` (`None` where [`Direct::candidates_mu`] stops
    /// before stage 3), bit-identical to [`Direct::reduce`] and [`Direct::roots_mu`]
    /// pose by pose: on the shifted-eig route (`Auto` on a regular arm,
    /// `ShiftedEig`) their eigenproblems are solved together ([`roots_eig_many`];
    /// QZ, for `Auto`, where one fails).
    pub(crate) fn stage_many<const M: usize>(
        &self,
        targets: [&Frame; M],
        mu_max: f64,
    ) -> ([(Frame, Reduced); M], [Option<PencilRoots>; M]) {
        let reduced = targets.map(|t| self.reduce(t));
        let ranked = |i: usize| (reduced[i].1.rank_ratio >= 1e-9).then_some(&reduced[i].1);
        let eig = match self.method {
            Method::ShiftedEig => true,
            Method::Auto => self.g.rho >= RHO_QZ,
            Method::Qz => false,
        };
        if !eig {
            let roots = std::array::from_fn(|i| self.roots_mu(ranked(i)?, mu_max));
            return (reduced, roots);
        }
        let defl = if self.deflate {
            self.g.defl.as_ref()
        } else {
            None
        };
        let mut roots = roots_eig_many(std::array::from_fn(ranked), defl, mu_max);
        if self.method == Method::Auto {
            for (i, r) in roots.iter_mut().enumerate() {
                if let (None, Some(red)) = (&r, ranked(i)) {
                    *r = roots_qz(red, defl, mu_max);
                }
            }
        }
        (reduced, roots)
    }

    /// Stage 3 of a staged pose: its candidates, or `None` when it has no roots (see
    /// [`Staged`]).
    pub(crate) fn staged_candidates(&self, st: Staged<'_>, out: &mut Candidates) -> Option<()> {
        self.candidates(st.red, st.roots?, st.tp, out);
        Some(())
    }

    /// Stages 1–3 on the arm itself, candidates from every eigenvalue with
    /// `μ < mu_max`, or `None` when the pencil is singular at this pose (rank of `Q`
    /// below 8, or no well-conditioned `A`).
    pub(crate) fn candidates_mu(
        &self,
        target: &Frame,
        mu_max: f64,
        out: &mut Candidates,
    ) -> Option<()> {
        let (tp, red) = self.reduce(target);
        if red.rank_ratio < 1e-9 {
            return None;
        }
        let roots = self.roots_mu(&red, mu_max)?;
        self.candidates(&red, &roots, &tp, out);
        Some(())
    }
}
