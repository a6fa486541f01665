//! The general solver bound to one arm ([`Prepared`]): its options, and the pipeline
//! of the [module docs](super) stage by stage — assembly, eigenproblem,
//! back-substitution, then `accept` — with the fallback for
//! special arms and singular pencils, and the solution set written into slots.

use crate::frame::Frame;
use crate::ik::closed::ClosedForms;
use crate::ik::general::accept::Accept;
use crate::ik::general::arm::GeneralArm;
use crate::ik::general::assembly::Reduced;
use crate::ik::general::direct::{Direct, Staged};
use crate::ik::general::fallback;
use crate::ik::general::found::{Candidates, Found, Path};
use crate::ik::general::near;
use crate::ik::general::params::{MAX_CANDIDATES, MU_MAX, RHO_EXACT, RHO_QZ};
use crate::ik::general::roots::{Method, PencilRoots};
use crate::ik::solutions::{
    flags, IkOptions, Solutions, Status, ACCEPT, MAX_SOLUTIONS, SINGULAR_DET,
};
use crate::ik::wrap::within_limits;
use crate::robot::{Joints, Robot};

mod complete;
mod seeds;

/// The general solver bound to one robot.
#[derive(Debug, Clone, Copy)]
pub struct Prepared<'r> {
    robot: &'r Robot,
    g: &'r GeneralArm,
    /// Stages 1–3.
    direct: Direct<'r>,
    /// The arm's own closed forms (seeds for a special arm), where it has a model.
    closed: Option<&'r ClosedForms>,
    method: Method,
    cf_seeds: bool,
    twins: bool,
    /// Nearly special arms: the certified route of [`near`] before the fallback.
    near: bool,
}

impl<'r> Prepared<'r> {
    /// The solver for `robot` with its general-solver data `g`, its closed forms
    /// (seeds for a special arm) and the eigenvalue method; what
    /// [`IkModel::general_solver`](crate::ik::IkModel::general_solver) binds.
    pub(crate) fn from_parts(
        robot: &'r Robot,
        g: &'r GeneralArm,
        closed: Option<&'r ClosedForms>,
        method: Method,
    ) -> Self {
        Self {
            robot,
            g,
            direct: Direct::new(robot, g, method),
            closed,
            method,
            cf_seeds: true,
            twins: true,
            near: true,
        }
    }

    /// Without the deflation of the spurious roots (the full 24×24 pencil).
    pub fn without_deflation(mut self) -> Self {
        self.direct.deflate = false;
        self
    }

    /// Without the twin search of near-singular solutions (for cross-checks).
    pub fn without_twin_search(mut self) -> Self {
        self.twins = false;
        self
    }

    /// Nearly special arms without the certified route (`near`): direct
    /// candidates, snapped seeds and perturb-and-track for every pose, the reference
    /// the route is checked against.
    pub fn without_near_route(mut self) -> Self {
        self.near = false;
        self
    }

    /// Special arms without the closed-form seeds: the perturb-and-track fallback
    /// alone (for cross-checks of the fallback against the closed forms).
    pub fn without_closed_form_seeds(mut self) -> Self {
        self.cf_seeds = false;
        self
    }

    /// The eigenvalue method.
    pub fn method(&self) -> Method {
        self.method
    }

    /// The robot.
    pub fn robot(&self) -> &Robot {
        self.robot
    }

    /// Pencil regularity of the arm.
    pub fn rho(&self) -> f64 {
        self.g.rho
    }

    /// True when the arm is special (singular pencil).
    pub fn is_special(&self) -> bool {
        self.g.is_special()
    }

    /// `T' = base⁻¹ T tool⁻¹` with the translation divided by L.
    pub fn normalised_target(&self, target: &Frame) -> Frame {
        self.direct.normalised_target(target)
    }

    /// Stage 1, assembly: the normalised target and the eliminated equations.
    pub fn reduce(&self, target: &Frame) -> (Frame, Reduced) {
        self.direct.reduce(target)
    }

    /// Stage 2, eigenproblem: the near-real roots θ3 of the pencil, or `None` when
    /// the eigenvalue iteration fails (or, shifted-eig route, no shift gives
    /// `cond₁(A) < 1e10`: singular pencil).
    pub fn roots(&self, red: &Reduced) -> Option<PencilRoots> {
        self.direct.roots_mu(red, MU_MAX)
    }

    /// [`Prepared::roots`] keeping eigenvalues with `μ < mu_max`.
    pub fn roots_mu(&self, red: &Reduced, mu_max: f64) -> Option<PencilRoots> {
        self.direct.roots_mu(red, mu_max)
    }

    /// Stage 3, back-substitution: the joint vector of each candidate root.
    pub fn candidates(&self, red: &Reduced, roots: &PencilRoots, tp: &Frame, out: &mut Candidates) {
        self.direct.candidates(red, roots, tp, out)
    }

    /// Stages 1–3 on the arm itself, or `None` when the pencil is singular at this
    /// pose (rank of `Q` below 8, or no well-conditioned `A`).
    pub fn direct_candidates(&self, target: &Frame, out: &mut Candidates) -> Option<()> {
        self.direct.candidates_mu(target, MU_MAX, out)
    }

    /// [`Prepared::direct_candidates`] with candidates from every eigenvalue with
    /// `μ < mu_max`.
    pub fn direct_candidates_mu(
        &self,
        target: &Frame,
        mu_max: f64,
        out: &mut Candidates,
    ) -> Option<()> {
        self.direct.candidates_mu(target, mu_max, out)
    }

    /// Stage 4: polish every candidate (Newton, only where the residual is above
    /// [`POLISH_ABOVE`](crate::ik::POLISH_ABOVE)·L, as the closed forms do), accept
    /// residual ≤ 1e-10·L, de-duplicate, search twins of near-singular solutions,
    /// merge near-singular blobs (`accept`).
    pub fn polish(&self, target: &Frame, cands: &Candidates, path: Path) -> Found {
        self.stage4(None).accept(target, cands, path, true)
    }

    /// [`Prepared::polish`], or with `polish = false` the raw candidates only (no
    /// Newton, no twin search): a candidate is kept when its raw residual is at most
    /// 1e-10·L.
    pub fn accept(&self, target: &Frame, cands: &Candidates, path: Path, polish: bool) -> Found {
        self.stage4(None).accept(target, cands, path, polish)
    }

    /// Approximate mode for a pose with no exact solution: Levenberg–Marquardt
    /// ([`polish::least_squares`](crate::ik::polish::least_squares)) from the best
    /// [`APPROX_SEEDS`](super::APPROX_SEEDS) candidates; the distinct local minima
    /// with deviation ≤ `max_deviation` (length units), best first, flagged
    /// approximate.
    pub fn approximate(&self, target: &Frame, cands: &Candidates, max_deviation: f64) -> Found {
        self.stage4(None).approximate(target, cands, max_deviation)
    }

    /// Stage 4 with the reference of the call (the joint zeros without one).
    fn stage4(&self, q_ref: Option<&Joints>) -> Accept<'r> {
        Accept {
            robot: self.robot,
            twins: self.twins,
            reference: q_ref.copied().unwrap_or([0.0; 6]),
        }
    }

    /// Writes a solution set into slots, with flags and status. Exact solutions:
    /// sorted by q1, then q2, …; approximations: by deviation, smallest first. When
    /// there are more than [`MAX_SOLUTIONS`], the regular solutions are kept first,
    /// then the representatives of continua.
    pub fn write(&self, found: &Found) -> Solutions {
        let robot = self.robot;
        let mut out = Solutions::empty(Status::Unreachable);
        let mut idx: [usize; MAX_CANDIDATES] = std::array::from_fn(|i| i);
        let idx = &mut idx[..found.n];
        let by_q = |&a: &usize, &b: &usize| {
            found.q[a]
                .iter()
                .zip(&found.q[b])
                .map(|(x, y)| x.total_cmp(y))
                .find(|o| o.is_ne())
                .unwrap_or(std::cmp::Ordering::Equal)
        };
        if found.approx {
            idx.sort_unstable_by(|&a, &b| found.r[a].total_cmp(&found.r[b]));
        } else if found.n > MAX_SOLUTIONS {
            idx.sort_unstable_by(|a, b| {
                (found.free[*a] != 0)
                    .cmp(&(found.free[*b] != 0))
                    .then(by_q(a, b))
            });
            idx[..MAX_SOLUTIONS].sort_unstable_by(by_q);
        } else {
            idx.sort_unstable_by(by_q);
        }
        let accept = found.accept.max(ACCEPT * robot.scale());
        for (slot, &k) in idx.iter().take(MAX_SOLUTIONS).enumerate() {
            let q = found.q[k];
            let mut f = flags::VALID;
            if found.det[k].abs() < SINGULAR_DET {
                f |= flags::SINGULAR;
            }
            if found.r[k] > accept {
                f |= flags::APPROXIMATE;
            }
            if within_limits(robot, &q) {
                f |= flags::IN_LIMITS;
            }
            out.q[slot] = q;
            out.residual[slot] = found.r[k];
            out.flags[slot] = f;
        }
        out.status = Status::of_slots(&out.flags);
        out
    }

    /// The solution set of one pose (direct path, or the fallback for special arms
    /// and singular pencils), polished.
    pub fn solve_set(&self, target: &Frame) -> Found {
        self.solve_set_opts(target, &IkOptions::default())
    }

    /// [`Prepared::solve_set`] with the options of an IK call: `polish = false`
    /// keeps the raw candidates (direct path; the fallback's candidates are made by
    /// Newton tracking and are always polished on the true arm), `approximate` turns
    /// an empty set into the nearest reachable configurations.
    pub fn solve_set_opts(&self, target: &Frame, opts: &IkOptions) -> Found {
        self.solve_set_with(target, None, opts)
    }

    /// [`Prepared::solve_set_opts`] with a reference: a solution on a continuum of a
    /// singular pose is the point of that continuum nearest `q_ref` (joint differences
    /// modulo 2π; without a reference, nearest the joint zeros), and a special arm's
    /// closed-form seeds take the reference's values for their free joints.
    pub fn solve_set_with(
        &self,
        target: &Frame,
        q_ref: Option<&Joints>,
        opts: &IkOptions,
    ) -> Found {
        self.solve_set_staged(target, q_ref, opts, None)
    }

    /// [`Prepared::solve_set_with`] of `M` poses (the batch driver passes four): on a
    /// regular arm their eigenproblems are solved together (the QR iterations
    /// interleaved, which the out-of-order core overlaps), the rest pose by pose;
    /// each result is bit-identical to [`Prepared::solve_set_with`]'s.
    pub fn solve_set_many<const M: usize>(
        &self,
        targets: [&Frame; M],
        q_refs: [Option<&Joints>; M],
        opts: &IkOptions,
    ) -> [Found; M] {
        self.solve_many_map(targets, q_refs, opts, |found| found)
    }

    /// [`Prepared::solve_set_many`] with each pose's set handed to `f` as soon as it
    /// is found, so that only `f`'s results are collected (a [`Found`] is ≈ 8 kB:
    /// an array of four, built and then mapped, cost ≈ 1 µs of copies per pose).
    #[inline(always)]
    fn solve_many_map<const M: usize, T>(
        &self,
        targets: [&Frame; M],
        q_refs: [Option<&Joints>; M],
        opts: &IkOptions,
        mut f: impl FnMut(Found) -> T,
    ) -> [T; M] {
        if self.is_special() || self.g.rho < RHO_EXACT {
            return std::array::from_fn(|i| f(self.solve_set_with(targets[i], q_refs[i], opts)));
        }
        let (reduced, roots) = self.direct.stage_many(targets, MU_MAX);
        std::array::from_fn(|i| {
            let st = Staged {
                tp: &reduced[i].0,
                red: &reduced[i].1,
                roots: roots[i].as_ref(),
            };
            f(self.solve_set_staged(targets[i], q_refs[i], opts, Some(st)))
        })
    }

    /// [`Prepared::solve_set_with`], with the direct stages 1–2 already done
    /// (`staged`, by [`Direct::stage_many`]; only for arms that are not special and have
    /// `ρ ≥` [`RHO_EXACT`], which take no near route and always run them) or not.
    fn solve_set_staged(
        &self,
        target: &Frame,
        q_ref: Option<&Joints>,
        opts: &IkOptions,
        staged: Option<Staged<'_>>,
    ) -> Found {
        let stage4 = self.stage4(q_ref);
        let near = self.near_route(target, q_ref, &stage4);
        if let Some((found, true)) = near {
            return found;
        }
        // Certificate failed (or no route): direct candidates, seeds and
        // perturb-and-track, as for every pose without the route; the route's own
        // solutions first (exact already, they need no polish), so that nothing it
        // found is lost (perturb-and-track loses near-singular pairs the route's
        // twin search found).
        let mut cands = Candidates::default();
        if let Some((found, false)) = &near {
            for q in &found.q[..found.n] {
                cands.push(*q);
            }
        }
        let from_near = cands.n;
        // Nearly special arms (RHO_EXACT ≤ ρ < RHO_MIN) get the direct candidates too.
        let direct = self.g.rho >= RHO_EXACT
            && match staged {
                Some(st) => self.direct.staged_candidates(st, &mut cands),
                None => self.direct_candidates(target, &mut cands),
            }
            .is_some();
        let found = if direct && !self.is_special() {
            if self.cf_seeds && self.closed.is_some_and(ClosedForms::any) {
                // Where a closed form applies, its solutions (one closed-form solve,
                // ~1 µs) join the eigenvalue candidates: at and near a continuum the
                // regular pencil's eigenproblem degenerates and gives the roots there
                // only as candidates Newton does not bring back (the UR-type arms
                // 1e-12…1e-6 from their wrist continuum θ5 = 0: candidates 1e-4·L
                // off, status OK with q's branches missing; at it, no exact candidate
                // at all).
                self.closed_form_seeds(target, q_ref, &IkOptions::default(), &mut cands);
            }
            let found = stage4.accept(target, &cands, Path::Direct, opts.polish);
            if opts.polish && self.g.rho < RHO_QZ {
                self.with_valleys(target, found, &stage4)
            } else {
                found
            }
        } else {
            if !direct {
                cands.n = from_near;
            }
            if self.cf_seeds && self.is_special() {
                self.special_seeds(target, q_ref, &IkOptions::default(), &mut cands);
            }
            fallback::candidates(self.robot, target, self.method, &mut cands);
            let found = stage4.accept(target, &cands, Path::Fallback, true);
            match (&near, self.g.snapped.as_deref()) {
                (Some(_), Some(snapped)) => self.with_images(target, snapped, found, &stage4),
                _ => found,
            }
        };
        if found.n > 0 || !opts.approximate {
            return found;
        }
        self.approximate_set(target, q_ref, opts, &stage4)
    }

    /// Approximate mode of [`Prepared::solve_set_with`] for a pose without an exact
    /// solution.
    fn approximate_set(
        &self,
        target: &Frame,
        q_ref: Option<&Joints>,
        opts: &IkOptions,
        stage4: &Accept<'r>,
    ) -> Found {
        // Out of reach: seeds from every eigenvalue but the spurious ±i (start points
        // only, so also for a special arm, whose pencil is singular: whatever roots
        // it gives are tried), a special arm's closed-form approximations (the
        // perturbed arm of the fallback often gives no candidate at all there), and
        // the fallback's for special arms or when nothing else seeds.
        let mut seeds = Candidates::default();
        let _ = self.direct_candidates_mu(target, fallback::MU_FALLBACK, &mut seeds);
        if self.cf_seeds && self.is_special() {
            self.special_seeds(target, q_ref, opts, &mut seeds);
        }
        if seeds.n == 0 || self.is_special() {
            fallback::candidates(self.robot, target, self.method, &mut seeds);
        }
        stage4.approximate(target, &seeds, opts.max_deviation)
    }

    /// The certified route of a nearly special arm with a snapped arm (`near`): the
    /// snapped seeds carried to the arm, the pencil roots they do not account for,
    /// the acceptance. Returns its solution set, whether the certificate held (else
    /// the caller adds perturb-and-track) and its candidates, or `None` where the
    /// route does not apply.
    fn near_route(
        &self,
        target: &Frame,
        q_ref: Option<&Joints>,
        stage4: &Accept<'r>,
    ) -> Option<(Found, bool)> {
        self.g.snapped.as_ref()?;
        if !(self.near && self.cf_seeds && self.is_special()) {
            return None;
        }
        let mut seeds = Candidates::default();
        self.snapped_seeds_with(target, q_ref, &IkOptions::default(), &mut seeds);
        let mut cands = Candidates::default();
        let cert = near::candidates(self.robot, &self.direct, target, &seeds, &mut cands);
        let (found, stalled) = stage4.accept_counted(target, &cands, Path::Near, true);
        let holds = cert.holds(self.robot, &found, stalled)
            && !self
                .g
                .snapped
                .as_deref()
                .is_some_and(|sn| near::near_miss(sn, self.robot, target));
        Some((found, holds))
    }

    /// The certified route of a nearly special arm alone (see
    /// [`Prepared::solve_set_with`]), for benches and cross-checks: its solution set
    /// and whether its certificate held (the solver runs the fallback route when
    /// not), or `None` for an arm it does not apply to.
    pub fn near_route_set(&self, target: &Frame) -> Option<(Found, bool)> {
        self.near_route(target, None, &self.stage4(None))
    }

    /// All solutions of one world pose of the tool, in slots.
    pub fn solve(&self, target: &Frame) -> Solutions {
        self.write(&self.solve_set(target))
    }

    /// [`Prepared::solve`] with the options of an IK call.
    pub fn solve_opts(&self, target: &Frame, opts: &IkOptions) -> Solutions {
        self.write(&self.solve_set_opts(target, opts))
    }

    /// [`Prepared::solve_with`] of `M` poses (see [`Prepared::solve_set_many`]):
    /// bit-identical to it pose by pose.
    pub fn solve_many_with<const M: usize>(
        &self,
        targets: [&Frame; M],
        q_refs: [Option<&Joints>; M],
        opts: &IkOptions,
    ) -> [Solutions; M] {
        self.solve_many_map(targets, q_refs, opts, |found| self.write(&found))
    }

    /// [`Prepared::solve`] of `M` poses (see [`Prepared::solve_set_many`]).
    pub fn solve_many<const M: usize>(&self, targets: [&Frame; M]) -> [Solutions; M] {
        self.solve_many_with(targets, [None; M], &IkOptions::default())
    }

    /// [`Prepared::solve_opts`] with a reference (see [`Prepared::solve_set_with`]).
    pub fn solve_with(
        &self,
        target: &Frame,
        q_ref: Option<&Joints>,
        opts: &IkOptions,
    ) -> Solutions {
        self.write(&self.solve_set_with(target, q_ref, opts))
    }
}
