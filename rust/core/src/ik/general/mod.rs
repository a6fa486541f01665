//! General 6R inverse kinematics: every real solution (up to 16) of any arm, by the
//! Raghavan–Roth / Manocha–Canny eigenvalue formulation.
//!
//! Pipeline per pose (each stage is a public method of [`Prepared`], so benches can
//! time them one by one):
//!
//! 1. **Assembly** ([`Prepared::reduce`]): `T' = base⁻¹ T tool⁻¹`, lengths divided by
//!    the robot scale `L`; the 14 equations `P(θ3)(m4⊗m5) = Q X12` through the
//!    15-vector ([`assembly`]); θ1, θ2 eliminated with the orthonormal left null space
//!    of `Q`; half-angle substitution for θ4, θ5, θ3 → `M(x) y = 0`,
//!    `M(x) = A x² + B x + C` (12×12, `det M` of degree 24).
//! 2. **Eigenproblem** ([`Prepared::roots`]): the 8 spurious roots `x = ±i` span an
//!    arm-only deflating subspace of the 24×24 companion pencil, removed once per
//!    arm ([`deflate`]); the remaining 16 eigenvalues come from either
//!    * [`Method::ShiftedEig`]: θ3 origin shifted by γ (best-conditioned `A`, Hager
//!      estimate), eigenvalues of the deflated 16×16 `Z2ᵀ [[0, I], [−A⁻¹C, −A⁻¹B]] Z2`
//!      by balanced Hessenberg QR ([`eigen`]); or
//!    * [`Method::Qz`]: real QZ ([`qz`]) on the deflated 16×16 pencil, no inverse,
//!      θ3 = π is β = 0, backward stable near singular pencils.
//!
//!    [`Method::Auto`] (the default) takes the first for regular pencils and QZ for
//!    nearly special arms (pencil regularity ρ < [`RHO_QZ`]), inside the fallback,
//!    and whenever the first fails. Near-real eigenvalues
//!    (`μ = 2|Im x| / (|x|² + 1) < 1e-3`) are candidates.
//! 3. **Back-substitution** ([`Prepared::candidates`]): per candidate θ3, the null
//!    vector of `Σ(θ3)` (stacked 12×12; computed from its block structure as a 6×6
//!    null vector, four roots at a time in AVX2 lanes, [`lanes4`]) gives θ4, θ5
//!    (homogeneous, exact at π; the rank-one pair of a two-dimensional null space at
//!    double roots), least squares on the 14 equations gives θ1, θ2, and θ6 follows
//!    from the pose ([`recover`]).
//! 4. **Polish and finalize** ([`Prepared::polish`]): where the residual is above
//!    1e-13·L (as the closed forms), one plain Newton step for a candidate within
//!    1e-8·L of a well-conditioned root, else Newton with line search ([`newton`]);
//!    the start points are evaluated (det J̃, conditioning) four at a time; accept
//!    residual ≤ 1e-10·L, wrap to (−π, π], de-duplicate at 1e-6 rad, search for the
//!    lost twin of near-singular roots, merge near-singular "blobs". The twin search
//!    ([`twin_seeds`]) starts from weakly conditioned solutions and from candidates
//!    where Newton stalled below 1e-4·L: near a fold whose singular direction has no
//!    θ3 component the two roots share θ3 to second order, the eigenproblem sees one
//!    (nearly semisimple) double root and back-substitution returns one point between
//!    the two roots, where Newton stalls, so without it both roots can be lost.
//!    It is skipped when the predicted twin is already a solution (the eigenproblem
//!    resolved the pair) and stops at the first new solution (two for a stalled
//!    point).
//!
//! Special arms (spherical wrist, three parallel axes: the pencil `M(x)` is singular
//! for every pose) are detected when the arm is prepared (pencil regularity ρ) and
//! solved by perturb-and-track ([`fallback`], QZ with ε = 1e-5, two perturbations,
//! steps along t, all candidates carried), seeded in addition with the solutions of
//! a closed form that applies to the arm (the fallback alone cannot follow solutions
//! through near-singular poses). Nearly special arms (1e-13 ≤ ρ < 1e-6, e.g. an
//! industrial arm with 1e-6…1e-4 calibration error) get both the direct QZ
//! candidates and the fallback's.
//!
//! Options ([`Prepared::solve_opts`]): `polish = false` returns the raw eigenvalue
//! candidates that already meet 1e-10·L (no Newton, no twin search; the fallback's
//! candidates are Newton-made and always polished). `approximate = true` turns an
//! empty solution set (pose out of reach) into the distinct local minima of the pose
//! error reached by Levenberg–Marquardt from the best candidates, within
//! `max_deviation`, flagged `APPROXIMATE` (status `Approximate`).
//!
//! **Slot order**: valid solutions first, sorted by q1, then q2, …, q6 (each wrapped to
//! (−π, π]); approximations sorted by deviation, smallest first; empty slots are NaN.
//! Unlike the closed forms, a slot has no fixed branch meaning (a general arm has no
//! named branches). A solution is flagged `SINGULAR` when `|det J̃| < 1e-7` (as the
//! closed forms).

pub mod assembly;
pub mod deflate;
pub mod eigen;
pub mod fallback;
pub mod lanes4;
pub mod linalg;
pub mod newton;
pub mod qz;
pub mod recover;

use super::angles::Cs;
use super::polish::{self, pose_error};
use super::{
    flags, within_limits, wrap, IkOptions, Solutions, Status, ACCEPT, MAX_SOLUTIONS, POLISH_ABOVE,
    SINGULAR_DET,
};
use crate::fk;
use crate::frame::Frame;
use crate::robot::{Joints, Link, Robot};
use assembly::{Arm, Lhs, Reduced, Rhs};
use linalg::{cond2_bound, Lu, Square};

/// Candidates: direct roots, closed-form seeds, twins and two fallback runs.
pub const MAX_CANDIDATES: usize = 96;
/// Two solutions closer than this (rad, max over joints, modulo 2π) are one.
pub const SAME: f64 = 1e-6;
/// Eigenvalues with `μ = 2|Im x|/(|x|² + 1)` below this are candidates (μ = 0 for
/// real roots, exactly 1 for the spurious ±i). Loose on purpose: near-double real
/// roots come out as complex pairs with a small imaginary part; the residual after
/// Newton decides.
pub const MU_MAX: f64 = 1e-3;
/// `cond₁(A)` at or above this for every shift: the pencil is treated as singular.
pub const COND_MAX: f64 = 1e10;
/// Pencil regularity below which [`Method::Auto`] uses QZ instead of the shifted-eig
/// route (whose `A⁻¹` loses accuracy as the pencil approaches a singular one).
pub const RHO_QZ: f64 = 1e-4;
/// Pencil regularity below this: the arm is special (singular pencil).
pub const RHO_MIN: f64 = 1e-6;
/// Pencil regularity below this: exactly special (1e-18…4e-17 measured); between this
/// and [`RHO_MIN`] the direct candidates are kept alongside the fallback's.
pub const RHO_EXACT: f64 = 1e-13;
/// σ_min/σ_max of the (normalised) Jacobian below which a solution is near-singular
/// and its twin is searched.
pub const TWIN_SIGMA: f64 = 1e-3;
/// Predicted twin farther than this (rad, max over joints) from a solution: no twin
/// search. The quadratic model (fitted over ±1e-3) is not valid there, and a pair
/// that far apart is resolved by the eigenproblem: measured on 60 random arms and
/// Manocha–Canny, fold pairs 1e-2 apart (every class, including singular
/// directions without a θ3 component) were always complete without the search.
pub const TWIN_FAR: f64 = 0.05;
/// Nearly special arms: lengths (÷ L) and twist deviations (rad) below this are
/// snapped to the special geometry for closed-form seeds.
pub const SNAP: f64 = 1e-3;
/// Candidates (by residual) from which approximate mode starts Levenberg–Marquardt.
pub const APPROX_SEEDS: usize = 8;
/// θ3 shifts γ tried, in order (radians).
pub const SHIFTS: [f64; 6] = [0.0, 1.1, -2.3, 2.9, -0.7, 1.9];
/// Stop trying shifts once `cond₁(A)` is below this.
pub const COND_GOOD: f64 = 1e3;
/// Stalled candidates (residual between 1e-10·L and 1e-4·L after Newton) from which
/// the twin search starts.
const MAX_STALLED: usize = 8;
/// Newton stops below this relative residual (÷ L).
const POLISH_TOL: f64 = 2e-15;

/// How a pose was solved.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Path {
    /// The eigenvalue formulation on the arm itself.
    Direct,
    /// Perturb-and-track (special arm, or singular pencil at this pose).
    Fallback,
}

/// The arm-only data of the general solver, computed once per robot
/// ([`Robot::general_arm`]).
#[derive(Debug, Clone, PartialEq)]
pub struct GeneralArm {
    arm: Arm,
    lhs: Lhs,
    rho: f64,
    defl: Option<deflate::Deflation>,
    /// For a nearly special arm without a closed form: the snapped special arm that
    /// has one (see [`Prepared::snapped_seeds`]).
    snapped: Option<Box<Robot>>,
}

impl GeneralArm {
    /// Prepares the arm-only matrices of the internal chain `links` (scale `l`) and
    /// measures the pencil regularity ρ.
    pub fn new(links: &[Link; 6], l: f64) -> Self {
        let mut g = Self::unchecked(links, l);
        g.rho = g.regularity();
        if g.rho < RHO_MIN {
            g.snapped = snapped_robot(links, l);
        }
        g
    }

    /// As [`GeneralArm::new`] without the regularity measurement (ρ = 1).
    pub fn unchecked(links: &[Link; 6], l: f64) -> Self {
        let arm = Arm::from_links(links, l);
        let lhs = Lhs::new(&arm);
        let defl = deflate::Deflation::new(&lhs);
        Self {
            arm,
            lhs,
            rho: 1.0,
            defl,
            snapped: None,
        }
    }

    /// The arm-only deflating subspace of the spurious roots ±i (`None`: the solver
    /// works on the full 24×24 pencil).
    pub fn deflation(&self) -> Option<&deflate::Deflation> {
        self.defl.as_ref()
    }

    /// The normalised arm.
    pub fn arm(&self) -> &Arm {
        &self.arm
    }

    /// Pencil regularity ρ: the minimum over two fixed test poses of the maximum over
    /// two fixed complex points x0 of σ_min/σ_max of `M(x0)`. About 1e-17 for special
    /// arms (singular pencil: spherical wrist, three parallel axes), 1e-6…1e-2 for
    /// general ones.
    pub fn regularity(&self) -> f64 {
        use nalgebra::{Complex, SMatrix};
        let qs = [
            [0.31, -0.72, 1.13, 0.47, -1.29, 0.83],
            [-1.9, 0.6, -0.4, 2.2, 0.9, -2.7],
        ];
        let x0s = [Complex::new(0.37, 0.81), Complex::new(-0.64, 0.29)];
        let mut rho = f64::INFINITY;
        for q in qs {
            let mut tp = Frame::IDENTITY;
            for i in 0..6 {
                tp = tp * recover::link(&self.arm, i, q[i]);
            }
            let red = Reduced::new(&self.lhs, &Rhs::new(&self.lhs, &tp));
            let pen = red.pencil(0.0);
            let mut best: f64 = 0.0;
            for x0 in x0s {
                let m = SMatrix::<Complex<f64>, 12, 12>::from_fn(|i, j| {
                    (x0 * pen[0][i][j] + pen[1][i][j]) * x0 + pen[2][i][j]
                });
                let sv = m.singular_values();
                let r = sv[11] / sv[0];
                if r.is_finite() {
                    best = best.max(r);
                }
            }
            rho = rho.min(best);
        }
        rho
    }

    /// The pencil regularity measured when the robot was built.
    pub fn rho(&self) -> f64 {
        self.rho
    }

    /// True when the pencil is singular (special geometry): every pose goes to the
    /// fallback.
    pub fn is_special(&self) -> bool {
        self.rho < RHO_MIN
    }
}

/// How the eigenvalues of the pencil are computed (stage 2).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Real QZ on the companion pencil ([`qz`]), the default: no inverse of `A`, a
    /// root at θ3 = π is simply β = 0, backward stable also near singular pencils.
    Qz,
    /// θ3 shift + standard eigenvalues of `[[0, I], [−A⁻¹C, −A⁻¹B]]` ([`eigen`]),
    /// with the `cond₁(A)` check: faster on regular pencils, but its `A⁻¹` degrades
    /// near singular pencils (special and calibrated arms).
    ShiftedEig,
    /// The default: [`Method::ShiftedEig`] for regular pencils (ρ ≥ [`RHO_QZ`]),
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
pub struct Roots {
    /// θ3 (radians) of each candidate eigenvalue.
    pub theta3: [f64; 24],
    /// Number of candidates in `theta3`.
    pub n: usize,
    /// `cond₁(A)` at the chosen shift (shifted-eig route; 0 for QZ).
    pub cond: f64,
}

/// Raw joint-vector candidates.
#[derive(Debug, Clone, Copy)]
pub struct Candidates {
    /// Joint values (radians).
    pub q: [Joints; MAX_CANDIDATES],
    /// Number of entries in `q`.
    pub n: usize,
}

impl Default for Candidates {
    fn default() -> Self {
        Self {
            q: [[0.0; 6]; MAX_CANDIDATES],
            n: 0,
        }
    }
}

impl Candidates {
    /// Appends (ignored when full).
    pub fn push(&mut self, q: Joints) {
        if self.n < MAX_CANDIDATES {
            self.q[self.n] = q;
            self.n += 1;
        }
    }
}

/// The solution set before it is written into slots.
#[derive(Debug, Clone, Copy)]
pub struct Found {
    /// Joint values (wrapped).
    pub q: [Joints; MAX_CANDIDATES],
    /// Residuals (length unit).
    pub r: [f64; MAX_CANDIDATES],
    /// `det J̃` (Jacobian with position rows ÷ L) of each entry.
    pub det: [f64; MAX_CANDIDATES],
    /// Entries whose Jacobian may have σ_min/σ_max below [`TWIN_SIGMA`].
    pub weak: [bool; MAX_CANDIDATES],
    /// Number of entries.
    pub n: usize,
    /// Which path produced them.
    pub path: Path,
    /// Approximations of an unreachable pose (approximate mode).
    pub approx: bool,
}

/// Residual, Jacobian determinant and conditioning of one joint vector (one FK pass).
#[derive(Debug, Clone, Copy)]
struct Eval {
    res: f64,
    det: f64,
    weak: bool,
}

impl Eval {
    fn at(robot: &Robot, target: &Frame, q: &Joints) -> Self {
        let (at, j) = fk::forward_with_jacobian(robot, q);
        let res = polish::error_residual(&pose_error(target, &at), robot.scale());
        Self::from_jacobian(robot, res, j)
    }

    /// From the residual and the (unnormalised) Jacobian at the point.
    fn from_jacobian(robot: &Robot, res: f64, j: nalgebra::Matrix6<f64>) -> Self {
        let a = Self::normalised(robot, &j);
        let lu = Lu::new(a);
        let det = lu.determinant();
        // σ_min/σ_max = 1/κ₂ ≥ 1/√(κ₁ κ∞).
        let weak = 1.0 / cond2_bound(&a, &lu) < TWIN_SIGMA;
        Self { res, det, weak }
    }

    /// `J̃`: the Jacobian with its position rows ÷ L, row-major.
    fn normalised(robot: &Robot, j: &nalgebra::Matrix6<f64>) -> Square<6> {
        let inv_l = 1.0 / robot.scale();
        std::array::from_fn(|i| {
            let f = if i < 3 { inv_l } else { 1.0 };
            std::array::from_fn(|k| j[(i, k)] * f)
        })
    }

    /// [`Eval::from_jacobian`]'s determinant and flag (bit-identical) of four points
    /// at once, with the LU factors of their `J̃` for a Newton step.
    fn four(robot: &Robot, at: &[(Frame, nalgebra::Matrix6<f64>); 4]) -> lanes4::Eval4 {
        let js = at.each_ref().map(|(_, j)| Self::normalised(robot, j));
        let a =
            std::array::from_fn(|i| std::array::from_fn(|k| std::array::from_fn(|g| js[g][i][k])));
        lanes4::evaluate4(&a, TWIN_SIGMA)
    }
}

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

/// `joint_distance(a, b) < tol`, stopping at the first joint that is `tol` or more
/// apart (a NaN difference counts as near, as `joint_distance`'s max ignores it).
#[inline]
fn within(a: &Joints, b: &Joints, tol: f64) -> bool {
    for (x, y) in a.iter().zip(b) {
        if wrap(x - y).abs() >= tol {
            return false;
        }
    }
    true
}

/// Largest joint difference modulo 2π.
pub fn joint_distance(a: &Joints, b: &Joints) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| wrap(x - y).abs())
        .fold(0.0, f64::max)
}

/// The general solver bound to one robot.
#[derive(Debug, Clone, Copy)]
pub struct Prepared<'r> {
    robot: &'r Robot,
    g: &'r GeneralArm,
    method: Method,
    cf_seeds: bool,
    deflate: bool,
    twins: bool,
}

impl<'r> Prepared<'r> {
    /// Binds the robot's precomputed general-solver data.
    pub fn new(robot: &'r Robot) -> Self {
        Self::with_method(robot, Method::Auto)
    }

    /// As [`Prepared::new`] with a given eigenvalue method.
    pub fn with_method(robot: &'r Robot, method: Method) -> Self {
        Self {
            robot,
            g: robot.general_arm(),
            method,
            cf_seeds: true,
            deflate: true,
            twins: true,
        }
    }

    /// Without the deflation of the spurious roots (the full 24×24 pencil).
    pub fn without_deflation(mut self) -> Self {
        self.deflate = false;
        self
    }

    /// Without the twin search of near-singular solutions (for cross-checks).
    pub fn without_twin_search(mut self) -> Self {
        self.twins = false;
        self
    }

    /// Special arms without the closed-form seeds: the perturb-and-track fallback
    /// alone (for cross-checks of the fallback against the closed forms).
    pub fn without_closed_form_seeds(mut self) -> Self {
        self.cf_seeds = false;
        self
    }

    /// Seeds for a nearly special arm (calibrated industrial arm) that has no closed
    /// form itself: the closed-form solutions of its "snapped" arm (lengths below
    /// [`SNAP`]·L set to zero, twists within [`SNAP`] of 0 or π set to it; built once
    /// with the robot) for the same flange pose. Each nonsingular solution of the
    /// snapped arm continues to one of the true arm, and the polish (Newton with line
    /// search) follows it, also near singular poses where perturb-and-track cannot.
    pub fn snapped_seeds(&self, target: &Frame, out: &mut Candidates) {
        if let Some(snapped) = &self.g.snapped {
            let flange = super::flange_target(self.robot, target);
            Prepared::new(snapped).closed_form_seeds(&flange, out);
        }
    }

    /// Seeds from the closed-form solvers that apply to a special arm. Perturb-and-
    /// track cannot follow solutions through a near-singular pose (the perturbed
    /// arm's close real pairs turn complex, and every solution moves by ~ε/σ_min), so
    /// special arms that have a closed form also start from its solutions; the
    /// fallback's candidates are kept as well, and all go through the same polish.
    fn closed_form_seeds(&self, target: &Frame, out: &mut Candidates) {
        for kind in self.robot.solvers() {
            if kind == super::SolverKind::General {
                continue;
            }
            if let Ok(s) = super::Solver::new(self.robot, kind) {
                let sol = s.solve(self.robot, target, None, &IkOptions::default());
                for (_, q) in sol.valid() {
                    out.push(*q);
                }
            }
        }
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
        let mut tp = super::flange_target(self.robot, target);
        tp.pos /= self.robot.scale();
        tp
    }

    /// Stage 1, assembly: the normalised target and the eliminated equations.
    pub fn reduce(&self, target: &Frame) -> (Frame, Reduced) {
        let tp = self.normalised_target(target);
        let red = Reduced::new(&self.g.lhs, &Rhs::new(&self.g.lhs, &tp));
        (tp, red)
    }

    /// Stage 2, eigenproblem: the near-real roots θ3 of the pencil, or `None` when
    /// the eigenvalue iteration fails (or, shifted-eig route, no shift gives
    /// `cond₁(A) < 1e10`: singular pencil).
    pub fn roots(&self, red: &Reduced) -> Option<Roots> {
        self.roots_mu(red, MU_MAX)
    }

    /// [`Prepared::roots`] keeping eigenvalues with `μ < mu_max`.
    pub fn roots_mu(&self, red: &Reduced, mu_max: f64) -> Option<Roots> {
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
    pub fn candidates(&self, red: &Reduced, roots: &Roots, tp: &Frame, out: &mut Candidates) {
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

    /// Stages 1–3 on the arm itself, or `None` when the pencil is singular at this
    /// pose (rank of `Q` below 8, or no well-conditioned `A`).
    pub fn direct_candidates(&self, target: &Frame, out: &mut Candidates) -> Option<()> {
        self.direct_candidates_mu(target, MU_MAX, out)
    }

    /// [`Prepared::direct_candidates`] with candidates from every eigenvalue with
    /// `μ < mu_max`.
    pub fn direct_candidates_mu(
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

    /// Stage 4: polish every candidate (Newton, only where the residual is above
    /// [`POLISH_ABOVE`]·L, as the closed forms do), accept residual ≤ 1e-10·L,
    /// de-duplicate, search twins of near-singular solutions, merge near-singular
    /// blobs.
    pub fn polish(&self, target: &Frame, cands: &Candidates, path: Path) -> Found {
        self.accept(target, cands, path, true)
    }

    /// [`Prepared::polish`], or with `polish = false` the raw candidates only (no
    /// Newton, no twin search): a candidate is kept when its raw residual is at most
    /// 1e-10·L.
    pub fn accept(&self, target: &Frame, cands: &Candidates, path: Path, polish: bool) -> Found {
        let robot = self.robot;
        let l = robot.scale();
        let tol = POLISH_TOL * l;
        let mut acc = Found::empty(path);
        // Candidates Newton left at a small but unaccepted residual: near a fold whose
        // two roots share θ3 (the singular direction has no θ3 component) the
        // eigenproblem sees one semisimple double root and back-substitution returns
        // one point between the two roots, where Newton stalls.
        let mut stalled = [[0.0; 6]; MAX_STALLED];
        let mut n_stalled = 0;
        for group in cands.q[..cands.n].chunks(4) {
            // One FK pass per point: Newton starts from it and hands back the
            // Jacobian at its result, from which det J̃ and the conditioning follow.
            // The start points' evaluations (used unless Newton moves the point far)
            // run four at a time in lanes (missing lanes repeat the last point).
            let mut starts = [(Frame::IDENTITY, nalgebra::Matrix6::zeros()); 4];
            for g in 0..4 {
                starts[g] = match group.get(g) {
                    Some(q) => fk::forward_with_jacobian(robot, q),
                    None => starts[group.len() - 1],
                };
            }
            let ev4 = Eval::four(robot, &starts);
            for (g, q0) in group.iter().enumerate() {
                let mut q = *q0;
                let (at, jac) = starts[g];
                let err = pose_error(target, &at);
                let res = polish::error_residual(&err, l);
                let start_eval = Eval {
                    res,
                    det: ev4.det[g],
                    weak: ev4.weak[g],
                };
                if polish && res > POLISH_ABOVE * l && res < ONE_STEP_BELOW * l && !start_eval.weak
                {
                    // Near a well-conditioned root one Newton step converges (the error
                    // squares); its flags are those of the start, 1e-8·L away at most.
                    let solve = |b: &mut [f64; 6]| ev4.lu.solve_lane(g, b);
                    if let Some((next, r)) = one_newton_step(robot, target, &q, &err, solve) {
                        acc.insert(
                            next.map(wrap),
                            &Eval {
                                res: r,
                                ..start_eval
                            },
                        );
                        continue;
                    }
                }
                let e = if polish && res > POLISH_ABOVE * l {
                    let (mut r, at, mut jac) =
                        newton::newton_ls_state(robot, target, &mut q, (at, jac), 6, tol);
                    if r > ACCEPT * l && r < 1e-4 * l {
                        // Near-singular roots converge slowly.
                        (r, _, jac) =
                            newton::newton_ls_state(robot, target, &mut q, (at, jac), 30, tol);
                    }
                    if r > ACCEPT * l {
                        if r < 1e-4 * l && n_stalled < MAX_STALLED {
                            stalled[n_stalled] = q;
                            n_stalled += 1;
                        }
                        continue;
                    }
                    Eval::from_jacobian(robot, r, jac)
                } else {
                    start_eval
                };
                if e.res <= ACCEPT * l {
                    acc.insert(q.map(wrap), &e);
                }
            }
        }
        if polish && self.twins {
            let n0 = acc.n;
            // Entries another entry's twin search converged to: the fold pair is
            // complete, so their own search would only re-find its partner.
            let mut paired = [false; MAX_CANDIDATES];
            for k in 0..n0 + n_stalled {
                let from = if k < n0 {
                    if !acc.weak[k] || paired[k] {
                        continue;
                    }
                    acc.q[k]
                } else {
                    stalled[k - n0]
                };
                let Some(seeds) = twin_seeds(robot, target, &from) else {
                    continue;
                };
                if k < n0 {
                    // A predicted twin seeds[0] beyond TWIN_FAR, or already a solution
                    // (the eigenproblem resolved the pair): nothing to search.
                    let sep = joint_distance(&from, &seeds[0]);
                    if sep > TWIN_FAR {
                        continue;
                    }
                    let near = (0.25 * sep).max(SAME);
                    let complete = (0..acc.n).any(|j| j != k && within(&acc.q[j], &seeds[0], near));
                    if complete {
                        continue;
                    }
                }
                // Done once one seed reaches a solution other than the source (a
                // stalled source: once two distinct solutions are reached).
                let need = if k < n0 { 1 } else { 2 };
                let mut got = [[0.0; 6]; 2];
                let mut n_got = 0;
                for s in seeds {
                    let mut qs = s;
                    let start = fk::forward_with_jacobian(robot, &qs);
                    let (r, jac) = newton::newton_ls_from(robot, target, &mut qs, start, 30, tol);
                    if r > ACCEPT * l {
                        continue;
                    }
                    let qw = qs.map(wrap);
                    for (j, p) in paired[..n0].iter_mut().enumerate() {
                        if j != k && within(&acc.q[j], &qw, SAME) {
                            *p = true;
                        }
                    }
                    // Newton's residual and Jacobian are those at `qs`.
                    acc.insert(qw, &Eval::from_jacobian(robot, r, jac));
                    let new = (k >= n0 || !within(&from, &qw, SAME))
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
        }
        acc.merge_blobs(robot, target);
        acc
    }

    /// Approximate mode for a pose with no exact solution: Levenberg–Marquardt
    /// ([`polish::least_squares`]) from the best [`APPROX_SEEDS`] candidates; the
    /// distinct local minima with deviation ≤ `max_deviation` (length units), best
    /// first, flagged approximate.
    pub fn approximate(&self, target: &Frame, cands: &Candidates, max_deviation: f64) -> Found {
        let robot = self.robot;
        let mut ranked: [(f64, usize); MAX_CANDIDATES] = [(f64::INFINITY, 0); MAX_CANDIDATES];
        for (k, q) in cands.q[..cands.n].iter().enumerate() {
            ranked[k] = (polish::residual(robot, target, q), k);
        }
        let ranked = &mut ranked[..cands.n];
        ranked.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
        let mut acc = Found::empty(Path::Direct);
        acc.approx = true;
        for &(_, k) in ranked.iter().take(APPROX_SEEDS) {
            let mut q = cands.q[k];
            polish::least_squares(robot, target, &mut q, 300);
            let q = q.map(wrap);
            let e = Eval::at(robot, target, &q);
            if e.res <= max_deviation && !acc.q[..acc.n].iter().any(|x| within(x, &q, 1e-4)) {
                acc.insert(q, &e);
            }
        }
        acc
    }

    /// Writes a solution set into slots, with flags and status. Exact solutions:
    /// sorted by q1, then q2, …; approximations: by deviation, smallest first.
    pub fn write(&self, found: &Found) -> Solutions {
        let robot = self.robot;
        let mut out = Solutions::empty(Status::Unreachable);
        let mut idx: [usize; MAX_CANDIDATES] = std::array::from_fn(|i| i);
        let idx = &mut idx[..found.n];
        if found.approx {
            idx.sort_unstable_by(|&a, &b| found.r[a].total_cmp(&found.r[b]));
        } else {
            idx.sort_unstable_by(|&a, &b| {
                found.q[a]
                    .iter()
                    .zip(&found.q[b])
                    .map(|(x, y)| x.total_cmp(y))
                    .find(|o| o.is_ne())
                    .unwrap_or(std::cmp::Ordering::Equal)
            });
        }
        let accept = ACCEPT * robot.scale();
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
        let mut cands = Candidates::default();
        // Nearly special arms (RHO_EXACT ≤ ρ < RHO_MIN) get the direct candidates too.
        let direct =
            self.g.rho >= RHO_EXACT && self.direct_candidates(target, &mut cands).is_some();
        let found = if direct && !self.is_special() {
            self.accept(target, &cands, Path::Direct, opts.polish)
        } else {
            if !direct {
                cands = Candidates::default();
            }
            if self.cf_seeds && self.is_special() {
                if self.robot.solvers().len() > 1 {
                    self.closed_form_seeds(target, &mut cands);
                } else {
                    self.snapped_seeds(target, &mut cands);
                }
            }
            fallback::candidates(self.robot, target, self.method, &mut cands);
            self.accept(target, &cands, Path::Fallback, true)
        };
        if found.n > 0 || !opts.approximate {
            return found;
        }
        // Out of reach: seeds from every eigenvalue but the spurious ±i.
        let mut seeds = Candidates::default();
        if self.g.rho >= RHO_EXACT {
            let _ = self.direct_candidates_mu(target, fallback::MU_FALLBACK, &mut seeds);
        }
        if seeds.n == 0 || self.is_special() {
            fallback::candidates(self.robot, target, self.method, &mut seeds);
        }
        self.approximate(target, &seeds, opts.max_deviation)
    }

    /// All solutions of one world pose of the tool, in slots.
    pub fn solve(&self, target: &Frame) -> Solutions {
        self.write(&self.solve_set(target))
    }

    /// [`Prepared::solve`] with the options of an IK call.
    pub fn solve_opts(&self, target: &Frame, opts: &IkOptions) -> Solutions {
        self.write(&self.solve_set_opts(target, opts))
    }
}

/// The special arm next to `links` (lengths below [`SNAP`]·L zeroed, twists within
/// [`SNAP`] of 0 or π snapped), when snapping changes something and the result has
/// a closed form; identity base and tool, the same joint offsets.
fn snapped_robot(links: &[Link; 6], l: f64) -> Option<Box<Robot>> {
    use std::f64::consts::PI;
    let snap_len = |x: f64| if x.abs() < SNAP * l { 0.0 } else { x };
    let snap_ang = |x: f64| {
        let k = (x / PI).round();
        if (x - k * PI).abs() < SNAP {
            k * PI
        } else {
            x
        }
    };
    let alpha = links.map(|k| snap_ang(k.alpha));
    let a = links.map(|k| snap_len(k.a));
    let d = links.map(|k| snap_len(k.d));
    let changed =
        (0..6).any(|i| alpha[i] != links[i].alpha || a[i] != links[i].a || d[i] != links[i].d);
    if !changed {
        return None;
    }
    let mut spec = crate::robot::RobotSpec::new(crate::robot::Convention::Modified, alpha, a, d);
    spec.offset = links.map(|k| k.offset);
    Robot::new(spec)
        .ok()
        .filter(|r| r.solvers().len() > 1)
        .map(Box::new)
}

fn fro<const N: usize>(m: &Square<N>) -> f64 {
    m.iter().flatten().map(|x| x * x).sum::<f64>().sqrt()
}

/// QZ route. With the deflation ([`deflate`]): the 16×16 pencil of the companion
/// pencil `[[0, I], [−C, −B]] − x [[I, 0], [0, A]]` of `M(x) = A x² + B x + C`
/// (unshifted; coefficients divided by a common norm, a row scaling that keeps the
/// deflating subspace). Without: the 24×24 companion pencil with `x = s·w`,
/// `s = √(‖C‖/‖A‖)` (Fan–Lin–Van Dooren scaling). θ3 = 2 atan2(s α, β).
fn roots_qz(red: &Reduced, defl: Option<&deflate::Deflation>, mu_max: f64) -> Option<Roots> {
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
    let mut roots = Roots {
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

/// Shifted-eig route (GENERAL6R.md §5b): the θ3 origin shifted by the γ of
/// [`SHIFTS`] with the best-conditioned `A`, then the eigenvalues of the deflated
/// 16×16 matrix `Z2ᵀ [[0, I], [−A⁻¹C, −A⁻¹B]] Z2` (or of the 24×24 companion matrix)
/// by balanced Hessenberg QR.
fn roots_eig(red: &Reduced, defl: Option<&deflate::Deflation>, mu_max: f64) -> Option<Roots> {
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
    let (cond, gamma, lu) = best?;
    if cond.partial_cmp(&COND_MAX) != Some(std::cmp::Ordering::Less) {
        return None;
    }
    let pencil = red.pencil(gamma);
    let (mut wr, mut wi) = ([0.0; 24], [0.0; 24]);
    let n = if let Some(df) = defl {
        let mut h = df.matrix(&lu, &pencil[1], &pencil[2]);
        let (mut wr16, mut wi16) = ([0.0; 16], [0.0; 16]);
        if !eigen::eigenvalues(&mut h, 16, &mut wr16, &mut wi16) {
            return None;
        }
        wr[..16].copy_from_slice(&wr16);
        wi[..16].copy_from_slice(&wi16);
        16
    } else {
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
        if !eigen::eigenvalues(&mut comp, 24, &mut wr, &mut wi) {
            return None;
        }
        24
    };
    let mut roots = Roots {
        theta3: [0.0; 24],
        n: 0,
        cond,
    };
    for k in 0..n {
        let (re, im) = (wr[k], wi[k]);
        if im < 0.0 || !re.is_finite() {
            continue;
        }
        if qz::imag_measure(re, im, 1.0) < mu_max {
            roots.theta3[roots.n] = gamma + 2.0 * re.atan();
            roots.n += 1;
        }
    }
    Some(roots)
}

/// All solutions of `target` (a world pose of the tool) for `robot`.
pub fn solve(robot: &Robot, target: &Frame, opts: &IkOptions) -> Solutions {
    Prepared::new(robot).solve_opts(target, opts)
}

impl Found {
    fn empty(path: Path) -> Self {
        Self {
            q: [[0.0; 6]; MAX_CANDIDATES],
            r: [0.0; MAX_CANDIDATES],
            det: [0.0; MAX_CANDIDATES],
            weak: [false; MAX_CANDIDATES],
            n: 0,
            path,
            approx: false,
        }
    }

    fn set(&mut self, k: usize, q: Joints, e: &Eval) {
        self.q[k] = q;
        self.r[k] = e.res;
        self.det[k] = e.det;
        self.weak[k] = e.weak;
    }

    /// Inserts unless a solution within [`SAME`] exists (then keeps the better one).
    fn insert(&mut self, q: Joints, e: &Eval) {
        for k in 0..self.n {
            if within(&self.q[k], &q, SAME) {
                if e.res < self.r[k] {
                    self.set(k, q, e);
                }
                return;
            }
        }
        if self.n < MAX_CANDIDATES {
            self.set(self.n, q, e);
            self.n += 1;
        }
    }

    fn remove(&mut self, k: usize) {
        for j in k..self.n - 1 {
            self.q[j] = self.q[j + 1];
            self.r[j] = self.r[j + 1];
            self.det[j] = self.det[j + 1];
            self.weak[j] = self.weak[j + 1];
        }
        self.n -= 1;
    }

    /// Near a singular pose `{q : residual < 1e-10 L}` is a small blob, not a point:
    /// two solutions closer than 1e-3 rad whose segment stays below the acceptance
    /// residual (at 1/4, 1/2, 3/4) are one solution.
    fn merge_blobs(&mut self, robot: &Robot, target: &Frame) {
        let tol = ACCEPT * robot.scale();
        let mut i = 0;
        while i < self.n {
            let mut j = i + 1;
            while j < self.n {
                if within(&self.q[i], &self.q[j], 1e-3)
                    && same_solution(robot, target, &self.q[i], &self.q[j], tol)
                {
                    if self.r[j] < self.r[i] {
                        self.q[i] = self.q[j];
                        self.r[i] = self.r[j];
                        self.det[i] = self.det[j];
                        self.weak[i] = self.weak[j];
                    }
                    self.remove(j);
                } else {
                    j += 1;
                }
            }
            i += 1;
        }
    }
}

/// True when the residual stays below `tol` at 1/4, 1/2, 3/4 of the segment a → b
/// (differences taken modulo 2π): the test of "the same solution" near singular poses.
pub fn same_solution(robot: &Robot, target: &Frame, a: &Joints, b: &Joints, tol: f64) -> bool {
    [0.25, 0.5, 0.75].iter().all(|&t| {
        let q: Joints = std::array::from_fn(|i| a[i] + t * wrap(b[i] - a[i]));
        polish::residual(robot, target, &q) < tol
    })
}

/// Jacobian with the position rows divided by L (dimensionless).
fn normalised_jacobian(robot: &Robot, q: &Joints) -> nalgebra::Matrix6<f64> {
    let (_, mut j) = fk::forward_with_jacobian(robot, q);
    let l = robot.scale();
    for i in 0..3 {
        for k in 0..6 {
            j[(i, k)] /= l;
        }
    }
    j
}

/// σ_min/σ_max of the normalised Jacobian.
pub fn sigma_ratio(robot: &Robot, q: &Joints) -> f64 {
    let sv = normalised_jacobian(robot, q).singular_values();
    let (mx, mn) = (sv.max(), sv.min());
    if mx > 0.0 {
        mn / mx
    } else {
        0.0
    }
}

/// The smallest singular triple of `a` from its LU factors, for a matrix already
/// known to be ill-conditioned: inverse iteration `x ← A⁻¹ A⁻ᵀ x` (4 steps; the
/// error along the next singular vector shrinks by (σ₆/σ₅)² per step) gives the
/// right vector `n`, then `u ∝ A⁻ᵀ n` and σ_min = ‖A n‖; σ_max by 8 steps of power iteration on
/// `AᵀA` from the largest row. Returns `(n, u, σ_min/σ_max)`, or `None` when the
/// factors are exactly singular.
fn smallest_singular(a: &Square<6>, lu: &Lu<6>) -> Option<([f64; 6], [f64; 6], f64)> {
    let unit = |x: &mut [f64; 6]| -> Option<()> {
        let nrm = x.iter().map(|v| v * v).sum::<f64>().sqrt();
        if !(nrm.is_finite() && nrm > 0.0) {
            return None;
        }
        x.iter_mut().for_each(|v| *v /= nrm);
        Some(())
    };
    let mul = |x: &[f64; 6]| -> [f64; 6] {
        std::array::from_fn(|i| (0..6).map(|k| a[i][k] * x[k]).sum())
    };
    let mul_t = |y: &[f64; 6]| -> [f64; 6] {
        std::array::from_fn(|k| (0..6).map(|i| a[i][k] * y[i]).sum())
    };
    let mut n = [0.41, -0.27, 0.83, 0.12, -0.66, 0.35];
    for _ in 0..4 {
        lu.solve_transpose(&mut n);
        lu.solve(&mut n);
        unit(&mut n)?;
    }
    let smin = mul(&n).iter().map(|v| v * v).sum::<f64>().sqrt();
    // Aᵀ u = σ n: u from one more inverse step (A n / σ would carry the rounding
    // error ε σ_max / σ_min).
    let mut u = n;
    lu.solve_transpose(&mut u);
    unit(&mut u)?;
    let big = (0..6)
        .max_by(|&x, &y| {
            let nx: f64 = a[x].iter().map(|v| v * v).sum();
            let ny: f64 = a[y].iter().map(|v| v * v).sum();
            nx.total_cmp(&ny)
        })
        .unwrap_or(0);
    let mut x = a[big];
    let mut smax = 0.0;
    for _ in 0..8 {
        unit(&mut x)?;
        let y = mul(&x);
        smax = y.iter().map(|v| v * v).sum::<f64>().sqrt();
        x = mul_t(&y);
    }
    (smax > 0.0).then_some((n, u, smin / smax))
}

/// Seeds for the two roots of a fold near `q` (two real roots close together may come
/// out of the eigen solver as one). Along the singular direction `n` (right singular
/// vector of σ_min, `u` the left one) fit `g(t) = u·e(q + t n) ≈ g₀ + g′ t + g″ t²/2`
/// from three evaluations. For a solution `q` (g₀ ≈ 0) its roots are `t ≈ 0` and the
/// twin `t* = −2 g′/g″`; seeds `q + t* n`, `q + t*/2 n`, `q ± 1e-2 n`. For a point
/// between the two roots (a stalled candidate) the seeds are both roots (the vertex
/// when they are complex) and `q ± 1e-2 n`.
pub fn twin_seeds(robot: &Robot, target: &Frame, q: &Joints) -> Option<[Joints; 4]> {
    let j = normalised_jacobian(robot, q);
    let a: Square<6> = std::array::from_fn(|i| std::array::from_fn(|k| j[(i, k)]));
    let lu = Lu::new(a);
    // σ_min/σ_max = 1/κ₂ ≥ 1/√(κ₁ κ∞): most well-conditioned points stop here.
    if 1.0 / cond2_bound(&a, &lu) >= TWIN_SIGMA {
        return None;
    }
    let (n, uu) = match smallest_singular(&a, &lu) {
        Some((n, u, ratio)) => {
            if ratio >= TWIN_SIGMA {
                return None;
            }
            (n, nalgebra::Vector6::from(u))
        }
        None => {
            // Exactly singular LU (a zero pivot): the SVD.
            let svd = j.svd(true, true);
            let (u, vt) = (svd.u?, svd.v_t?);
            let k = svd.singular_values.imin();
            let n: Joints = std::array::from_fn(|i| vt[(k, i)]);
            (n, u.column(k).into_owned())
        }
    };
    let l = robot.scale();
    let g = |t: f64| {
        let qt: Joints = std::array::from_fn(|i| q[i] + t * n[i]);
        let mut e = pose_error(target, &fk::forward(robot, &qt));
        for r in 0..3 {
            e[r] /= l;
        }
        e.dot(&uu)
    };
    let h = 1e-3;
    let (gm, g0, gp) = (g(-h), g(0.0), g(h));
    let d1 = (gp - gm) / (2.0 * h);
    let d2 = (gp - 2.0 * g0 + gm) / (h * h);
    // Roots of g0 + d1 t + d2 t²/2 (cancellation-free form); the vertex if complex.
    let disc = d1 * d1 - 2.0 * d2 * g0;
    let (far, near) = if disc >= 0.0 {
        let w = -(d1 + d1.signum() * disc.sqrt());
        let (t1, t2) = (w / d2, 2.0 * g0 / w);
        if t1.abs() >= t2.abs() {
            (t1, t2)
        } else {
            (t2, t1)
        }
    } else {
        let v = -d1 / d2;
        (v, v)
    };
    let clamp = |t: f64| {
        if t.is_finite() {
            t.clamp(-0.5, 0.5)
        } else {
            1e-2
        }
    };
    let far = clamp(far);
    // A solution is its own near root: seed halfway to the twin instead.
    let near = if near.abs() < SAME || !near.is_finite() {
        0.5 * far
    } else {
        clamp(near)
    };
    let at = |s: f64| -> Joints { std::array::from_fn(|i| q[i] + s * n[i]) };
    Some([at(far), at(near), at(1e-2), at(-1e-2)])
}

#[cfg(test)]
mod tests;
