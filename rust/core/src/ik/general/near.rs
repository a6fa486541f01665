//! Nearly special arms (a calibrated industrial arm: DH errors of 1e-7…1e-4 from a
//! spherical wrist or three parallel axes; pencil regularity
//! [`RHO_EXACT`](super::RHO_EXACT) ≤ ρ < [`RHO_MIN`](super::RHO_MIN)) without the
//! perturb-and-track fallback, when a certificate holds.
//!
//! 1. **Branches.** The closed-form solutions of the snapped arm are
//!    carried to the true arm by Newton with line search. Kantorovich: with `δ` the
//!    arm's deviation from the snapped one, the pose of every joint vector moves by
//!    at most `c·δ·L`; a true solution `q*` with `σ_min(J̃(q*)) = s` and
//!    `h = K c δ / s² ≤ 1/2` (`K` the Lipschitz constant of `J̃`) has a nominal
//!    solution within `2cδ/s`, and each nominal solution with such an `s` has exactly
//!    one true solution near it, which Newton from the nominal one reaches. So every
//!    true solution is reached from a seed unless it is near-singular,
//!    `σ_min ≲ √(2Kcδ)`: the extra solutions of a nearly special arm (10 instead of
//!    8) are born at the nominal arm's singular sets.
//! 2. **Extras.** The pencil of the true arm is regular; QZ still resolves its
//!    roots, but the eigenvalues of its nearly singular part are ill-conditioned.
//!    Every near-real root θ3 that is not accounted for by a branch solution (a
//!    multiset match on θ3: two roots near one solution's θ3 leave one unmatched) is
//!    back-substituted and polished like a direct candidate; the twin search of the
//!    acceptance follows near-singular ones. Roots matched to a converged branch are
//!    not back-substituted (their candidate would be that branch again): that is the
//!    saving over the direct path, where every root of the nearly singular pencil
//!    makes several candidates, most of which Newton cannot bring to a root.
//! 3. **Certificate** ([`Certificate::holds`]): the eigenproblem succeeded, every
//!    seed converged to its own solution (the branch count is the nominal one, so
//!    the closed form saw no near-miss of its own) or is **absent**: a seed at a
//!    fold of the arm (`σ_min/σ_max <` [`TWIN_SIGMA`] there) that Newton left
//!    above 1e-4·L, where the snapped arm's pair at its fold has no real
//!    counterpart (the pair went complex on the true arm; a real pair there would
//!    have near-real roots θ3 that no branch matched, which are back-substituted
//!    and polished like every unmatched root — the route relies on QZ there as for
//!    near-miss extras). Measured: `calib 300` gives byte-identical output with
//!    and without the absent clause, which certifies 14 more of its 6,060 poses
//!    (seed ± 1e-3 272 → 279, Puma ± 1e-4 292 → 295 and ± 1e-3 275 → 277, UR5
//!    ± 1e-4 293 → 295: larger deviations, where such pairs go complex), and
//!    `tests/ik_near.rs` passes with `SIXR_IK_GENERAL_N=300`. No candidate
//!    stalled (Newton stalled below 1e-4·L: a close pair, or an extra that the
//!    search may have split badly), and no solution is near-singular (`σ_min(J̃) ≥` [`NEAR_SIGMA`]).
//!    The solution count is even (real roots of the degree-16 polynomial come in
//!    pairs unless double: nine found on the calibrated Puma 560 at θ5 ≈ π, q the
//!    lost one), and no branch of the snapped arm misses the pose by at most
//!    [`NEAR_MISS`] × its deviation ([`near_miss`]): a true solution is a solution
//!    of the snapped arm for a pose within that deviation, so such a branch can
//!    hold true solutions that no seed reaches (the calibrated UR5 at its elbow
//!    folds and at θ5 = π: misses of 0.1–1.5 deviations, no near-real root giving
//!    a candidate Newton brings back; `ik_general_folds` 9 certified poses with
//!    q's branch missing → 2, `calib 300` byte-identical output with 10 more of
//!    its 6,060 poses uncertified, 9 of them UR5 ± 1e-4). A branch's candidate
//!    next to a continuum of the snapped arm overstates its miss (the calibrated
//!    UR5 with its wrist 5e-6 rad from θ5 = 0: θ6 is ill-determined there, the
//!    elbow clamps on the planar target it leaves, and the miss was 127
//!    deviations), so a missed candidate is also corrected over the determined
//!    directions of `J̃` (`curve::across`) and its corrected residual compared
//!    (3.5e-3 deviations there: the last 2 certified poses of `ik_general_folds`
//!    with q's branch missing → 0).
//!    Otherwise the caller runs the route the arm had without this one: direct
//!    candidates, seeds and perturb-and-track (`fallback`) — a route's candidates
//!    plus perturb-and-track's alone lost near-singular solutions at a singular
//!    pose that the direct candidates of the matched roots give — with the route's
//!    own solutions as the first candidates (exact already): perturb-and-track
//!    (ε = 1e-5, above the arm's deviation) loses near-singular solutions that the
//!    route's twin search found.
//!
//!    The last condition is where the bound of step 1 and the measurements part:
//!    the bound `√(2Kcδ)` with the crude constants (`K ≈ c ≈ 6`) is 0.03 at
//!    δ = 1e-5 and 0.1 at δ = 1e-4, which most ordinary poses fail (σ_min of a
//!    normalised Jacobian is typically 0.02…0.3). [`NEAR_SIGMA`] = 1e-5 is
//!    calibrated instead. Solutions with `σ_min(J̃) <` [`TWIN_SIGMA`](super::TWIN_SIGMA)
//!    = 1e-3 already get the twin search of the acceptance, which finds the partner
//!    of a fold; below 1e-5 a pose is numerically on a singular set (a blob, a
//!    continuum) and the old route's direct candidates are kept. Measured against
//!    the old route (direct candidates, seeds and perturb-and-track on every pose):
//!    6,000 oracle poses (seed, Puma, UR5 and IRB 2400 with DH errors of 1e-7…1e-3,
//!    300 random poses each) and `tests/ik_near.rs` with `SIXR_IK_GENERAL_N=300`
//!    (4,848 poses, a quarter of them with the wrist 1e-3, 1e-4 or 1e-5 rad from
//!    singular): every solution of the old route found, every generating joint
//!    vector the old route returns. With the threshold at 1e-3 instead, the
//!    certificate failed on 4–12% of random poses (all of them for a solution
//!    with σ_min(J̃) < 1e-3), each paying the fallback's milliseconds, and the
//!    route alone had found every solution on nearly all of them. It is a measured
//!    rule, not a proof: an extra pair of a near-miss (a pose just outside the
//!    nominal arm's fold, where the nominal arm has no solution but the true arm has
//!    two) is found only by the pencil roots, which is where the route relies on QZ.
//! 4. **Images** ([`images`]), after that route: near a singular set of the
//!    snapped arm (the calibrated seed robot within ~3e-3 rad of its stretched
//!    elbow θ3 = 0) the snapped arm misses the pose or reaches it at its fold, so
//!    there are no seeds; every solution has `σ_min(J̃)` ~ 1e-7, the pencil's
//!    back-substitution is garbage (candidates 1e-2…1 L off although the roots θ3
//!    are right to 1e-7), and perturb-and-track finds about half of them (on 92 of
//!    1,440 such poses none of its solutions was the generating joint vector, 27
//!    got no solution at all). But each solution found is a solution of the
//!    snapped arm for a pose within `c·δ·L` of the target, and the snapped arm's
//!    closed form at that pose gives its other branches: those images, Newton
//!    (stalled ones start the twin search), the new solutions added, then their
//!    images once more. Where nothing was found, the snapped arm's nearest configurations
//!    (approximate mode) and their images. Measured (`ik_general_profile elbow
//!    60`, 1,440 poses at DH errors 1e-7…1e-4): poses whose generating joint
//!    vector is not among the solutions (within 1e-6 rad or on its blob) 92 → 4,
//!    poses with no solution 27 → 1; such poses cost ~40% more (they already pay
//!    perturb-and-track's milliseconds).
//! 5. **Curves** ([`curve`](super::curve)), with the images: within ~3e-4 rad of the
//!    stretched elbow axes 2 and 4 are nearly collinear, and the true arm's
//!    solutions are isolated roots (`σ_min(J̃)` 1e-11…1e-8) along a curve of
//!    near-solutions on which only θ2 ∓ θ4 is well determined, 0.05…3 rad apart
//!    along it, each with a Newton basin below 1e-4 rad; the snapped arm's closed
//!    form puts the free joint of its continuum anywhere, so neither its images
//!    nor the pencil's candidates nor perturb-and-track reach them reliably (the 4
//!    poses above; one of them had no solution at all). From every solution with
//!    `σ_min(J̃) <` [`CURVE_SIGMA`](super::CURVE_SIGMA), every image and every
//!    pencil candidate that lies near such a curve, the curve is walked (each
//!    curve once) and the sign changes of its uncorrectable error bracket its
//!    roots, which go through the acceptance with the images. `elbow 60`: poses
//!    with no solution the same as the generating one 4 → 0, no solution at all
//!    1 → 0. Next to a continuum of the snapped arm (the UR5's wrist at θ5 = π)
//!    the true arm's solutions lie in a valley with `σ_min(J̃)` above
//!    [`CURVE_SIGMA`](super::CURVE_SIGMA) (8e-7…7e-6 at DH errors 1e-6) whose
//!    error grows about as `σ_min` per radian along it: start points below
//!    [`VALLEY_SIGMA`](super::VALLEY_SIGMA) walk it with a residual gate tied to
//!    their `σ_min` (`curve::walk`).

use crate::fk;
use crate::frame::Frame;
use crate::ik::general::arm::Snapped;
use crate::ik::general::curve;
use crate::ik::general::direct::Direct;
use crate::ik::general::found::{within, Candidates, Found};
use crate::ik::general::newton::newton_ls;
use crate::ik::general::params::{
    decomp_iters, MAX_CANDIDATES, MU_MAX, POLISH_TOL, SAME, SVD_EPS, TWIN_SIGMA,
};
use crate::ik::general::roots::PencilRoots;
use crate::ik::general::twins::{normalised_jacobian, sigma_ratio};
use crate::ik::pose::flange_target;
use crate::ik::solutions::{acceptance, IkOptions};
use crate::ik::wrap::wrap;
use crate::robot::{Joints, Robot};

/// `σ_min(J̃)` (the Jacobian with position rows ÷ L) below which a solution of a
/// nearly special arm fails the certificate: an extra partner that neither a seed
/// nor a root found could sit next to it (module docs: a measured threshold; the
/// twin search already follows every solution below
/// [`TWIN_SIGMA`](super::TWIN_SIGMA)).
pub const NEAR_SIGMA: f64 = 1e-5;
/// A root θ3 within this (rad) of a branch solution's θ3 is accounted for by it.
pub const NEAR_MATCH: f64 = 1e-6;
/// A seed that Newton leaves above this (× L) has no real counterpart nearby.
const FAR: f64 = 1e-4;
/// A branch of the snapped arm that misses the pose by at most this multiple of the
/// arm's deviation from it ([`Snapped::deviation`]) may be reached by the true arm:
/// the certificate fails ([`near_miss`]).
pub(crate) const NEAR_MISS: f64 = 4.0;
/// Newton iterations that carry a snapped seed to the true arm.
const SEED_ITERS: usize = 12;

/// What the route saw, for the certificate.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Certificate {
    /// Snapped seeds.
    pub(crate) seeds: usize,
    /// Seeds that converged to distinct solutions.
    pub(crate) branches: usize,
    /// Seeds at a fold of the arm (`σ_min/σ_max <` [`TWIN_SIGMA`]) that Newton left
    /// above [`FAR`]·L: the pair there went complex on the true arm.
    pub(crate) absent: usize,
    /// The eigenproblem of the true arm gave roots.
    pub(crate) roots: bool,
    /// `σ_min(J̃)` below which a solution fails the certificate.
    pub(crate) sigma: f64,
}

impl Certificate {
    /// True when the solution set `found` (after the acceptance) is certified
    /// complete (see the module docs).
    pub(crate) fn holds(&self, robot: &Robot, found: &Found, stalled: usize) -> bool {
        self.roots
            && self.seeds > 0
            && self.branches + self.absent == self.seeds
            && stalled == 0
            && found.n % 2 == 0
            && (0..found.n).all(|k| self.strong(robot, found, k))
    }

    /// True when solution `k` has `σ_min(J̃) ≥` [`Certificate::sigma`]: by its
    /// bound ([`Found::smin`]) where that suffices, else by an SVD.
    fn strong(&self, robot: &Robot, found: &Found, k: usize) -> bool {
        if found.smin[k] >= self.sigma {
            return true;
        }
        if found.weak[k] {
            return false; // smin is the SVD value
        }
        let j = normalised_jacobian(robot, &found.q[k]);
        j.try_svd(false, false, SVD_EPS, decomp_iters(6))
            .is_some_and(|s| s.singular_values.min() >= self.sigma)
    }
}

/// The candidates of the route: the seeds carried to the true arm (converged ones
/// first), then the back-substituted unmatched roots.
pub(crate) fn candidates(
    robot: &Robot,
    direct: &Direct<'_>,
    target: &Frame,
    seeds: &Candidates,
    out: &mut Candidates,
) -> Certificate {
    let l = robot.scale();
    let accept = acceptance(robot, target);
    let mut cert = Certificate {
        seeds: seeds.n,
        sigma: NEAR_SIGMA,
        ..Certificate::default()
    };
    // The distinct converged branches (θ3 is their column 2).
    let mut branch = [[0.0; 6]; MAX_CANDIDATES];
    let mut nb = 0;
    for q0 in &seeds.q[..seeds.n] {
        let mut q = *q0;
        let r = newton_ls(robot, target, &mut q, SEED_ITERS, POLISH_TOL * l);
        if r <= accept {
            let qw = q.map(wrap);
            if nb < MAX_CANDIDATES && !branch[..nb].iter().any(|p| within(p, &qw, SAME)) {
                branch[nb] = qw;
                nb += 1;
            }
            out.push(qw);
        } else if r > FAR * l && sigma_ratio(robot, q0) < TWIN_SIGMA {
            cert.absent += 1;
        }
    }
    cert.branches = nb;
    let (tp, red) = direct.reduce(target);
    if red.rank_ratio < 1e-9 {
        return cert;
    }
    let Some(roots) = direct.roots_mu(&red, MU_MAX) else {
        return cert;
    };
    cert.roots = true;
    let offset = direct.offset3();
    let mut used = [false; MAX_CANDIDATES];
    let mut rest = PencilRoots {
        theta3: [0.0; 24],
        n: 0,
        cond: roots.cond,
    };
    for &t3 in &roots.theta3[..roots.n] {
        let q3 = t3 - offset;
        // The nearest unused branch within NEAR_MATCH.
        let best = (0..nb)
            .filter(|&b| !used[b])
            .map(|b| (wrap(q3 - branch[b][2]).abs(), b))
            .filter(|&(d, _)| d <= NEAR_MATCH)
            .min_by(|x, y| x.0.total_cmp(&y.0));
        match best {
            Some((_, b)) => used[b] = true,
            None => {
                rest.theta3[rest.n] = t3;
                rest.n += 1;
            }
        }
    }
    direct.candidates(&red, &rest, &tp, out);
    cert
}

/// True when a branch of the snapped arm misses the pose `target` by at most
/// [`NEAR_MISS`] times the arm's deviation from it: a true solution `q*` is a
/// solution of the snapped arm for a pose within that deviation of the target, so
/// such a branch can hold true solutions that no seed reaches (the calibrated UR5
/// with its elbow 1e-6 rad from folded or stretched, or its wrist at θ5 = π: the
/// snapped arm's pair there is complex, its candidates miss by 0.1–1.5 deviations,
/// and the pencil's roots gave no candidate Newton could bring back). The miss of
/// a branch is its candidate's residual, or that residual after the candidate is
/// corrected over the determined directions of `J̃` where the plain one is larger
/// (next to a continuum, where the free direction amplifies the candidate's error).
pub(crate) fn near_miss(snapped: &Snapped, robot: &Robot, target: &Frame) -> bool {
    let flange = flange_target(robot, target);
    let accept = acceptance(&snapped.robot, &flange);
    let miss = snapped
        .closed
        .nearest_miss(&snapped.robot, &flange, &flange, accept);
    let bound = NEAR_MISS * snapped.deviation;
    if miss <= bound {
        return true;
    }
    // Next to a continuum of the snapped arm (the UR5's wrist 5e-6 rad from θ5 = 0)
    // a candidate's free direction amplifies its error (θ6 there is ill-determined,
    // and the elbow clamps on the planar target it leaves): the miss overstates how
    // far the branch is. Corrected over the determined directions of `J̃` its
    // residual is that distance (127 deviations → 3.5e-3 of one there).
    let mut near = false;
    let mut last: Option<Joints> = None;
    snapped
        .closed
        .for_each_miss(&snapped.robot, &flange, &flange, accept, |q, _| {
            if near || last.is_some_and(|p| p == *q) {
                return;
            }
            last = Some(*q);
            near = curve::across(&snapped.robot, &flange, q).is_some_and(|(_, r, _)| r <= bound);
        });
    near
}

/// The snapped arm's images of the joint vectors `from`, for the fallback route of
/// a pose whose certificate failed: for each `q`, the closed-form solutions of the
/// snapped arm at its own pose `FK_snapped(q)` (which it reaches, `q` being one of
/// them), those not within [`SAME`] of an entry of `skip`. From a solution `q`, the
/// snapped arm's pose of `q` is within `c·δ·L` of the target, so each image starts
/// near a true solution of another branch, also where the snapped arm misses the
/// target itself (near its singular sets: there the route has no seeds, and
/// perturb-and-track, with ε above the arm's deviation, loses most of the
/// near-singular solutions).
pub(crate) fn images(snapped: &Snapped, from: &[Joints], skip: &[Joints], out: &mut Candidates) {
    let opts = IkOptions::default();
    for q in from {
        let pose = fk::forward(&snapped.robot, q);
        snapped
            .closed
            .for_each_solution(&snapped.robot, &pose, None, &opts, |x| {
                if !skip.iter().any(|p| within(p, x, SAME)) {
                    out.push(*x);
                }
            });
    }
}
