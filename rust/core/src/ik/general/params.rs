//! The general solver's tolerances and limits (all of them, in one place).

/// Candidates: direct roots, closed-form seeds, twins and two fallback runs.
pub const MAX_CANDIDATES: usize = 96;
/// Two well-conditioned solutions (`σ_min/σ_max ≥` [`TWIN_SIGMA`]) closer than this
/// (rad, max over joints, modulo 2π) are one (distinct roots that well conditioned are
/// ≳ 1e-3 apart); near-singular ones are one within their uncertainty (see
/// [`RESIDUAL_FLOOR`]).
pub const SAME: f64 = 1e-6;
/// Near-singular solutions closer than this (rad, max over joints) may be one
/// solution (a blob of the pose error's valley): they are merged when within their
/// uncertainty, or when the pose error between them stays at their own level.
pub const BLOB: f64 = 1e-3;
/// The residual (÷ L) that evaluating an exact root by FK can show: its rounding
/// error. Measured on the harness arms (tests/singular_cases.py, 14 arms, Newton-
/// polished roots): at most 1.2e-15; 16ε = 3.6e-15 leaves a 3× margin. A point with
/// residual r is within `(r + RESIDUAL_FLOOR·L)/(L·σ_min(J̃))` of its root (first
/// order): the uncertainty radius that de-duplicates near-singular solutions.
pub const RESIDUAL_FLOOR: f64 = 16.0 * f64::EPSILON;
/// Eigenvalues with `μ = 2|Im x|/(|x|² + 1)` below this are candidates (μ = 0 for
/// real roots, exactly 1 for the spurious ±i). Loose on purpose: near-double real
/// roots come out as complex pairs with a small imaginary part; the residual after
/// Newton decides.
pub const MU_MAX: f64 = 1e-3;
/// `cond₁(A)` at or above this for every shift: the pencil is treated as singular.
pub const COND_MAX: f64 = 1e10;
/// Pencil regularity below which [`Method::Auto`](super::Method::Auto) uses QZ instead of the shifted-eig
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
/// the twin search starts: every candidate can stall, so as many as there are
/// candidates. With 8, the fallback route of a calibrated arm at its folds (route
/// solutions, direct candidates and snapped seeds before perturb-and-track's) kept
/// only the first sources' stalled points, and the one of perturb-and-track next to
/// the generating joint vector was dropped (`ik_general_folds`: 9 of the 12 poses
/// that missed q's branch without a certificate; `tests/ik_folds.rs`).
pub(crate) const MAX_STALLED: usize = MAX_CANDIDATES;
/// Newton stops below this relative residual (÷ L).
pub(crate) const POLISH_TOL: f64 = 2e-15;
/// `‖S‖₁ ‖U⁻¹‖₁` above which the structured null vector (`recover::null_vectors4`)
/// declines: solving for the eliminated block amplifies the rounding error of the
/// reduced null vector by about this. Measured over 11,549 roots of 60 random arms:
/// 99.6% below 1e3, 0.03% above 1e4; Manocha–Canny ≤ 190.
pub const BLOCK_COND_MAX: f64 = 1e4;
/// Convergence tolerance of the bounded SVDs (`try_svd`): nalgebra's `svd()` uses
/// 5·ε, so the bounded form gives bit-identical results wherever that converges.
pub(crate) const SVD_EPS: f64 = 5.0 * f64::EPSILON;
/// Convergence tolerance of the bounded symmetric eigendecompositions
/// (`try_symmetric_eigen`): ε, as nalgebra's `symmetric_eigen()`.
pub(crate) const EIG_EPS: f64 = f64::EPSILON;

/// Iteration bound of nalgebra's implicit-shift QR decompositions (SVD, symmetric
/// eigen) of a matrix with `n` columns: a converging run needs about two sweeps per
/// singular value or eigenvalue (Golub–Van Loan, §8.3 and §8.6: the shifts converge
/// quadratically to cubically), so 100·n is ~50× the need and never reached by a
/// finite matrix, while one with NaN or inf entries, which never converges (the
/// convenience forms `svd()`, `singular_values()`, `symmetric_eigen()` pass no
/// limit and loop forever), ends with `None`.
pub(crate) const fn decomp_iters(n: usize) -> usize {
    100 * n
}
