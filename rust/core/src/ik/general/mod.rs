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
//!    arm (`deflate`); the remaining 16 eigenvalues come from either
//!    * [`Method::ShiftedEig`]: θ3 origin shifted by γ (best-conditioned `A`, Hager
//!      estimate), eigenvalues of the deflated 16×16 `Z2ᵀ [[0, I], [−A⁻¹C, −A⁻¹B]] Z2`
//!      by balanced Hessenberg QR (`eigen`); or
//!    * [`Method::Qz`]: real QZ ([`qz`]) on the deflated 16×16 pencil, no inverse,
//!      θ3 = π is β = 0, backward stable near singular pencils.
//!
//!    [`Method::Auto`] (the default) takes the first for regular pencils and QZ for
//!    nearly special arms (pencil regularity ρ < [`RHO_QZ`]), inside the fallback,
//!    and whenever the first fails. Near-real eigenvalues
//!    (`μ = 2|Im x| / (|x|² + 1) < 1e-3`) are candidates.
//! 3. **Back-substitution** ([`Prepared::candidates`]): per candidate θ3, the null
//!    vector of `Σ(θ3)` (stacked 12×12; computed from its block structure as a 6×6
//!    null vector, four roots at a time in AVX2 lanes, `lanes4`) gives θ4, θ5
//!    (homogeneous, exact at π; the rank-one pair of a two-dimensional null space at
//!    double roots), least squares on the 14 equations gives θ1, θ2, and θ6 follows
//!    from the pose (`recover`).
//! 4. **Polish and finalize** ([`Prepared::polish`]): where the residual is above
//!    1e-13·L (as the closed forms), one plain Newton step for a candidate within
//!    1e-8·L of a well-conditioned root, else Newton with line search (`newton`);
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
//! solved by perturb-and-track (`fallback`, QZ with ε = 1e-5, two perturbations,
//! steps along t, all candidates carried), seeded in addition with the solutions of
//! a closed form that applies to the arm (the fallback alone cannot follow solutions
//! through near-singular poses). Nearly special arms (ρ < 1e-6 without being
//! special, e.g. an industrial arm with 1e-7…1e-4 calibration error) first take
//! the certified route of `near`: the closed-form solutions of the snapped arm
//! carried to the arm by Newton, the pencil roots (QZ) they do not account for,
//! the usual acceptance, and a certificate (every seed its own solution or, at a
//! fold, left far off: its pair went complex, nothing
//! stalled, no solution with `σ_min(J̃) <` [`NEAR_SIGMA`]); where it fails they get
//! the route's own solutions, the direct QZ candidates (for 1e-13 ≤ ρ), the snapped
//! seeds and the fallback's, then the snapped arm's images of the solutions found
//! (its closed-form solutions at its own pose of each; of its nearest
//! configurations where nothing was found), with the roots along the nearly free
//! curves through them (`curve`: near the seed-type elbow's continuum, and the
//! valleys next to the UR-type wrist continuum), two rounds
//! (without the route,
//! [`Prepared::without_near_route`]: the fallback route alone, no route solutions,
//! no images). Regular arms with a nearly singular pencil (ρ < [`RHO_QZ`], e.g. a
//! UR5 with 1e-4 calibration error) walk the valleys through their direct
//! solutions with `σ_min(J̃) <` [`VALLEY_SIGMA`] (`curve`), whose other roots the
//! ill-conditioned eigenvalues there miss.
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

//!
//! # Files
//! `arm`: the arm-only data ([`GeneralArm`]: matrices, deflation, regularity, the
//! snapped arm); `prepared`: the pipeline bound to one arm ([`Prepared`]), stage by
//! stage; `direct`: stages 1–3; `roots`: stage 2 ([`Method`], [`PencilRoots`]);
//! `found`: candidates and the solution set ([`Candidates`], [`Found`]); `accept`:
//! stage 4 and approximate mode; `twins`: the twin search of near-singular
//! solutions; [`assembly`], `deflate`, `eigen`, [`qz`], `linalg`, `lanes4`,
//! `recover`, `newton`, `fallback`: the numerical pieces; `near`: the route of
//! nearly special arms, `curve` its walk along nearly free curves; `params`: the
//! tolerances
//! and limits (re-exported here).

pub(crate) mod accept;
pub(crate) mod arm;
// The reduced equations appear in the stage-by-stage API of `Prepared` (benches).
#[doc(hidden)]
pub mod assembly;
pub(crate) mod continuum;
pub(crate) mod curve;
pub(crate) mod deflate;
pub(crate) mod direct;
pub(crate) mod eigen;
pub(crate) mod fallback;
pub(crate) mod found;
pub(crate) mod lanes4;
pub(crate) mod linalg;
pub(crate) mod near;
pub(crate) mod newton;
pub(crate) mod params;
pub(crate) mod prepared;
// Public for the cross-check against SciPy's QZ (tests/qz_scipy.rs) only.
#[doc(hidden)]
pub mod qz;
pub(crate) mod recover;
pub(crate) mod roots;
pub(crate) mod twins;

pub use arm::GeneralArm;
pub use found::{joint_distance, same_solution, Candidates, Found, Path};
pub use prepared::Prepared;
pub use roots::{Method, PencilRoots};
pub use twins::{sigma_ratio, twin_seeds};

pub use curve::{CURVE_SIGMA, VALLEY_SIGMA};
pub use fallback::{MU_FALLBACK, STEPS, TRIALS};
pub use near::{NEAR_MATCH, NEAR_SIGMA};
pub use params::*;

#[cfg(test)]
mod found_tests;
#[cfg(test)]
mod singular_tests;
#[cfg(test)]
mod tests;
