//! Stage 4 of the general solver, candidates to solutions: polish each candidate
//! (one Newton step where that suffices, else Newton with line search), accept
//! residual ≤ 1e-10·L, de-duplicate, search the twins of near-singular solutions,
//! merge near-singular blobs; and approximate mode for poses out of reach.

use crate::fk;
use crate::frame::Frame;
use crate::ik::general::continuum::{self, FREE_SIGMA};
use crate::ik::general::found::{joint_distance, within, Candidates, Eval, Found, Path};
use crate::ik::general::newton;
use crate::ik::general::params::{
    APPROX_SEEDS, MAX_CANDIDATES, MAX_STALLED, POLISH_TOL, RESIDUAL_FLOOR, SAME, TWIN_FAR,
    TWIN_SIGMA,
};
use crate::ik::general::twins::twin_seeds;
use crate::ik::polish::{self, pose_error};
use crate::ik::solutions::{acceptance, polish_above, POLISH_ABOVE};
use crate::ik::wrap::wrap;
use crate::robot::{Joints, Robot};
use nalgebra::Matrix6;

/// Candidates closer than this (residual ÷ L) try one plain Newton step with the LU
/// their evaluation already made before the full Newton with line search.
const ONE_STEP_BELOW: f64 = 1e-8;

/// One Newton step `J̃ Δq = ẽ` from `q` (pose error `e` there, `solve` by the
/// factors of `J̃`), checked by FK: the new point and its residual when that is at most
/// [`POLISH_ABOVE`]·L (as good as a candidate that needs no polish), else `None`.
fn one_newton_step(
    robot: &Robot,
    target: &Frame,
    q: &Joints,
    e: &nalgebra::Vector6<f64>,
    solve: impl Fn(&mut [f64; 6]),
) -> Option<(Joints, f64)> {
    let l = robot.scale();
    let inv_l = 1.0 / l;
    let mut dq: [f64; 6] = std::array::from_fn(|i| if i < 3 { e[i] * inv_l } else { e[i] });
    solve(&mut dq);
    if !dq.iter().all(|x| x.abs() < 1e-3) {
        // Also NaN; a far step is the full Newton's (it caps and searches).
        return None;
    }
    let next: Joints = std::array::from_fn(|i| q[i] + dq[i]);
    let r = polish::error_residual(&pose_error(target, &fk::forward(robot, &next)), l);
    (r <= POLISH_ABOVE * l).then_some((next, r))
}

/// Candidates Newton left at a small but unaccepted residual: near a fold whose two
/// roots share θ3 (the singular direction has no θ3 component) the eigenproblem sees
/// one semisimple double root and back-substitution returns one point between the
/// two roots, where Newton stalls. The twin search starts from them too.
#[derive(Debug)]
struct Stalled {
    q: [Joints; MAX_STALLED],
    n: usize,
}

impl Default for Stalled {
    fn default() -> Self {
        Self {
            q: [[0.0; 6]; MAX_STALLED],
            n: 0,
        }
    }
}

impl Stalled {
    /// Keeps `q` (ignored when full).
    fn push(&mut self, q: Joints) {
        if self.n < MAX_STALLED {
            self.q[self.n] = q;
            self.n += 1;
        }
    }
}

/// True when the twin predicted for solution `k` (`from`) needs no search: farther
/// than [`TWIN_FAR`] (the quadratic model does not hold, and the eigenproblem resolves
/// such pairs), or already a solution that determines its root ([`unresolved`] ones
/// do not: near a continuum, a calibrated IRB 2400 1e-8 rad from θ5 = π, a point
/// Newton left at 6e-12·L with σ_min 1e-9 lay within 0.25·sep of the predicted
/// twin, the search was skipped and the exact root 1.1e-3 rad away, q's, was lost).
fn twin_known(acc: &Found, k: usize, from: &Joints, twin: &Joints, l: f64) -> bool {
    let sep = joint_distance(from, twin);
    if sep > TWIN_FAR {
        return true;
    }
    let near = (0.25 * sep).max(SAME);
    (0..acc.n).any(|j| j != k && !unresolved(acc, j, l) && within(&acc.q[j], twin, near))
}

/// True when solution `k` does not determine its root to [`SAME`]: its uncertainty
/// radius `(r + floor)/(L·σ_min(J̃))` is larger. Back-substitution at a fold whose
/// roots share θ3 can return the point between the two roots (the minimum of the pose
/// error along the singular direction, where Newton makes no progress), and that
/// point passes the acceptance: 1e-6 from a θ3 fold of a general arm, a point 2e-6
/// from both roots at residual 1.2e-11·L, σ_min 7.6e-8, radius 2.5e-5 — a twin search
/// that took it for a root stopped at the first root it reached (which replaced it in
/// the set) and lost the other. A point at the rounding floor (2× [`Found::floor`])
/// is a root itself, however weak (an exact point of a continuum: its radius is
/// unbounded), and keeps the one-twin search.
fn unresolved(acc: &Found, k: usize, l: f64) -> bool {
    acc.r[k] > 2.0 * acc.floor && acc.uncertainty_of(k, l) > SAME
}

/// Stage 4 for one robot (see [`Prepared::polish`](super::Prepared::polish)).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Accept<'r> {
    pub(crate) robot: &'r Robot,
    /// Search the twins of near-singular solutions.
    pub(crate) twins: bool,
    /// The reference a solution on a continuum moves toward (`q_ref`, or the joint
    /// zeros), see [`continuum`].
    pub(crate) reference: Joints,
}

impl Accept<'_> {
    /// Polishes every candidate (Newton, only where the residual is above
    /// [`POLISH_ABOVE`]·L, as the closed forms do; not at all without `polish`),
    /// accepts residual ≤ 1e-10·L, de-duplicates, searches twins of near-singular
    /// solutions (with `polish`), merges near-singular blobs, and (with `polish`)
    /// replaces the solutions on each continuum by one representative, the point
    /// nearest the reference.
    pub(crate) fn accept(
        &self,
        target: &Frame,
        cands: &Candidates,
        path: Path,
        polish: bool,
    ) -> Found {
        self.accept_counted(target, cands, path, polish).0
    }

    /// [`Accept::accept`], also returning the number of candidates Newton left
    /// stalled below 1e-4·L (for the certificate of the nearly special route).
    pub(crate) fn accept_counted(
        &self,
        target: &Frame,
        cands: &Candidates,
        path: Path,
        polish: bool,
    ) -> (Found, usize) {
        let mut acc = Found::empty(path);
        acc.floor = RESIDUAL_FLOOR * (self.robot.scale() + target.pos.norm());
        acc.accept = acceptance(self.robot, target);
        let mut stalled = Stalled::default();
        for group in cands.q[..cands.n].chunks(4) {
            self.accept_group(target, group, polish, &mut acc, &mut stalled);
        }
        if polish && self.twins {
            self.search_twins(target, &mut acc, &stalled);
        }
        acc.merge_blobs(self.robot, target);
        if polish {
            self.settle_continua(target, &mut acc);
        }
        acc.merge_valleys(self.robot, target);
        (acc, stalled.n)
    }

    /// Moves every solution numerically on a continuum (`σ_min(J̃) ≤`
    /// [`FREE_SIGMA`]) to the point of it nearest the reference
    /// ([`continuum::nearest_on_continuum`]), records the joints it leaves free
    /// ([`Found::free`]), and keeps one representative per continuum
    /// ([`Found::merge_continua`]).
    fn settle_continua(&self, target: &Frame, acc: &mut Found) {
        let robot = self.robot;
        let mut any = false;
        for k in 0..acc.n {
            if !(acc.weak[k] && acc.smin[k] <= FREE_SIGMA) {
                continue;
            }
            // Moved: on a continuum; not moved: a fold, or already nearest the
            // reference (the probe tells).
            let (q, e, jac) =
                match continuum::nearest_on_continuum(robot, target, &acc.q[k], &self.reference) {
                    Some((q, r, jac)) => (q.map(wrap), Eval::from_jacobian(robot, r, jac), jac),
                    None if continuum::is_continuum(robot, target, &acc.q[k], acc.r[k]) => (
                        acc.q[k],
                        acc.eval(k),
                        fk::forward_with_jacobian(robot, &acc.q[k]).1,
                    ),
                    None => continue,
                };
            let free = continuum::free_joints(robot, &jac);
            if free != 0 {
                acc.set_on_continuum(k, q, &e, free);
                any = true;
            }
        }
        if any {
            // The reference's own point of a continuum through it: the nearest point
            // where the projections above stop short of it (see
            // `continuum::reference_point`); the merge keeps the nearer.
            if let Some((q, r, jac)) = continuum::reference_point(robot, target, &self.reference) {
                let free = continuum::free_joints(robot, &jac);
                acc.push_on_continuum(q.map(wrap), &Eval::from_jacobian(robot, r, jac), free);
            }
            // As exact as an exact root: the level of `continuum::level`.
            let exact = 2.0 * acc.floor;
            // Points already within SAME need no move (the projection then reports
            // none: `None`).
            acc.merge_continua(
                &self.reference,
                exact,
                |a, b| {
                    within(a, b, SAME)
                        || continuum::nearest_on_continuum(robot, target, a, b)
                            .is_some_and(|(p, _, _)| within(&p.map(wrap), b, SAME))
                },
                |a, b| continuum::one_continuum(robot, a, b),
            );
        }
    }

    /// Polishes (where needed) and accepts up to four candidates. One FK pass per
    /// point: Newton starts from it and hands back the Jacobian at its result, from
    /// which det J̃ and the conditioning follow. The start points' evaluations (used
    /// unless Newton moves the point far) run four at a time in lanes (missing lanes
    /// repeat the last point).
    fn accept_group(
        &self,
        target: &Frame,
        group: &[Joints],
        polish: bool,
        acc: &mut Found,
        stalled: &mut Stalled,
    ) {
        let robot = self.robot;
        let l = robot.scale();
        let mut starts = [(Frame::IDENTITY, Matrix6::zeros()); 4];
        for g in 0..4 {
            starts[g] = match group.get(g) {
                Some(q) => fk::forward_with_jacobian(robot, q),
                None => starts[group.len() - 1],
            };
        }
        let ev4 = Eval::four(robot, &starts);
        for (g, q0) in group.iter().enumerate() {
            let err = pose_error(target, &starts[g].0);
            let start = Eval {
                res: polish::error_residual(&err, l),
                det: ev4.det[g],
                weak: ev4.weak[g],
                smin: TWIN_SIGMA,
            };
            let solve = |b: &mut [f64; 6]| ev4.lu.solve_lane(g, b);
            // A weakly conditioned candidate is within r/(L·σ_min) of its root only
            // (σ_min ≪ 1 near a fold): below the polish bar it can still be ~1e-6
            // from its root, and its uncertainty radius then swallows its fold twin
            // when the two are merged. So it is polished down to the rounding floor.
            let needs =
                start.res > polish_above(robot, target) || (start.weak && start.res > acc.floor);
            let polished = if polish && needs {
                self.polish_one(target, q0, starts[g], &err, start, solve, stalled)
            } else {
                Some((*q0, start.with_smin(robot, &starts[g].1)))
            };
            if let Some((q, e)) = polished {
                if e.res <= acc.accept {
                    acc.insert(self.robot, target, q.map(wrap), &e);
                }
            }
        }
    }

    /// Polishes the candidate `q0` (its FK pose and Jacobian `start`, pose error `err`
    /// and evaluation `eval`, `solve` by the LU factors of its J̃): one plain Newton
    /// step near a well-conditioned root (the error squares; the flags are the
    /// start's, 1e-8·L away at most), else Newton with line search (30 more
    /// iterations for the slow convergence near singular roots). Returns the point and
    /// its evaluation, or `None` when it is not accepted (a point stalled below
    /// 1e-4·L is kept in `stalled` for the twin search).
    #[allow(clippy::too_many_arguments)]
    fn polish_one(
        &self,
        target: &Frame,
        q0: &Joints,
        start: (Frame, Matrix6<f64>),
        err: &nalgebra::Vector6<f64>,
        eval: Eval,
        solve: impl Fn(&mut [f64; 6]),
        stalled: &mut Stalled,
    ) -> Option<(Joints, Eval)> {
        let robot = self.robot;
        let l = robot.scale();
        if eval.res < ONE_STEP_BELOW * l && !eval.weak {
            if let Some((next, r)) = one_newton_step(robot, target, q0, err, solve) {
                return Some((next, Eval { res: r, ..eval }));
            }
        }
        let tol = POLISH_TOL * l;
        let mut q = *q0;
        let (mut r, at, mut jac) = newton::newton_ls_state(robot, target, &mut q, start, 6, tol);
        let accept = acceptance(robot, target);
        if r > accept && r < 1e-4 * l {
            // Near-singular roots converge slowly.
            (r, _, jac) = newton::newton_ls_state(robot, target, &mut q, (at, jac), 30, tol);
        }
        if r > accept {
            if r < 1e-4 * l {
                stalled.push(q);
            }
            return None;
        }
        Some((q, Eval::from_jacobian(robot, r, jac)))
    }

    /// The twin search: from every weakly conditioned solution not yet paired, and
    /// from every stalled point, Newton from the [`twin_seeds`]; new solutions join
    /// `acc`.
    fn search_twins(&self, target: &Frame, acc: &mut Found, stalled: &Stalled) {
        let n0 = acc.n;
        // Entries another entry's twin search converged to: the fold pair is
        // complete, so their own search would only re-find its partner.
        let mut paired = [false; MAX_CANDIDATES];
        for k in 0..n0 + stalled.n {
            let from = if k < n0 {
                if !acc.weak[k] || paired[k] {
                    continue;
                }
                acc.q[k]
            } else {
                stalled.q[k - n0]
            };
            let Some(seeds) = twin_seeds(self.robot, target, &from) else {
                continue;
            };
            if k < n0 && twin_known(acc, k, &from, &seeds[0], self.robot.scale()) {
                continue;
            }
            self.follow_seeds(target, acc, &mut paired, (k, n0), &from, &seeds);
        }
    }

    /// Newton from each seed of the twin search from `from` (entry `k` of the first
    /// `n0` solutions, or a stalled point for `k ≥ n0`); marks the entries reached as
    /// `paired`. Done once one seed reaches a solution other than the source (a
    /// stalled source: once two distinct solutions are reached).
    fn follow_seeds(
        &self,
        target: &Frame,
        acc: &mut Found,
        paired: &mut [bool; MAX_CANDIDATES],
        (k, n0): (usize, usize),
        from: &Joints,
        seeds: &[Joints; 4],
    ) {
        let robot = self.robot;
        let l = robot.scale();
        let tol = POLISH_TOL * l;
        // A source that is not its own root to SAME lies between the two roots of
        // its pair (see `unresolved`): both are searched, as from a stalled point.
        let between = k >= n0 || unresolved(acc, k, l);
        let need = if between { 2 } else { 1 };
        let mut got = [[0.0; 6]; 2];
        let mut n_got = 0;
        for s in seeds {
            let mut qs = *s;
            let start = fk::forward_with_jacobian(robot, &qs);
            let (r, jac) = newton::newton_ls_from(robot, target, &mut qs, start, 30, tol);
            if r > acc.accept {
                continue;
            }
            let qw = qs.map(wrap);
            for (j, p) in paired[..n0].iter_mut().enumerate() {
                if j != k && within(&acc.q[j], &qw, SAME) {
                    *p = true;
                }
            }
            // Newton's residual and Jacobian are those at `qs`.
            acc.insert(robot, target, qw, &Eval::from_jacobian(robot, r, jac));
            let new = (between || !within(from, &qw, SAME))
                && got[..n_got].iter().all(|g| !within(g, &qw, SAME));
            if new {
                got[n_got] = qw;
                n_got += 1;
                if n_got >= need {
                    break;
                }
            }
        }
    }

    /// Approximate mode for a pose with no exact solution: Levenberg–Marquardt
    /// ([`polish::least_squares`]) from the best [`APPROX_SEEDS`] candidates; the
    /// distinct local minima with deviation ≤ `max_deviation` (length units), best
    /// first, flagged approximate.
    pub(crate) fn approximate(
        &self,
        target: &Frame,
        cands: &Candidates,
        max_deviation: f64,
    ) -> Found {
        let robot = self.robot;
        let mut ranked: [(f64, usize); MAX_CANDIDATES] = [(f64::INFINITY, 0); MAX_CANDIDATES];
        for (k, q) in cands.q[..cands.n].iter().enumerate() {
            ranked[k] = (polish::residual(robot, target, q), k);
        }
        let ranked = &mut ranked[..cands.n];
        ranked.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
        let mut acc = Found::empty(Path::Direct);
        acc.floor = RESIDUAL_FLOOR * (self.robot.scale() + target.pos.norm());
        acc.accept = acceptance(self.robot, target);
        acc.approx = true;
        for &(_, k) in ranked.iter().take(APPROX_SEEDS) {
            let mut q = cands.q[k];
            polish::least_squares(robot, target, &mut q, 300);
            let q = q.map(wrap);
            let e = Eval::at(robot, target, &q);
            if e.res <= max_deviation && !acc.q[..acc.n].iter().any(|x| within(x, &q, 1e-4)) {
                acc.insert(robot, target, q, &e);
            }
        }
        acc
    }
}
