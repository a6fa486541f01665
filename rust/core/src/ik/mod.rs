//! Inverse kinematics: every joint vector that reaches a pose.
//!
//! # Result layout (the contract the Python API documents)
//! A solver of family `kind` fills the first `kind.max_solutions()` slots of a
//! [`Solutions`] (8 for the closed forms, 16 for the general solver). Every slot is
//! always written: empty slots hold NaN joints, NaN residual and flags 0.
//!
//! * Closed-form solvers give each slot a fixed meaning (a branch: see
//!   [`closed::spherical`], [`closed::parallel`]), the same on every call, so a path
//!   can follow one branch by slot.
//! * Joint values are wrapped to (−π, π].
//! * `residual` is [`polish::residual`] of the returned joint vector, in the robot's
//!   length unit; a slot is `VALID` when `residual ≤` [`acceptance`] (`ACCEPT · L`,
//!   or the input pose's own rounding where that is larger).
//! * In approximate mode, approximations are returned only for poses with no exact
//!   slot (out of reach): a pose with an exact solution gets its exact slots only.
//!
//! Per-pose [`Status`] and per-slot [`flags`] report singular configurations,
//! joint-limit violations, unreachable and invalid poses: a bad row never fails a
//! batch.
//!
//! # Layers
//! From the bottom: [`solutions`] (the result record), [`wrap`](mod@wrap) (angles modulo 2π),
//! [`pose`] (reading input poses), [`polish`] (pose error, Newton), [`angles`]
//! ((cos, sin) pairs and trigonometric equations), [`classify`] (geometry classes);
//! then the solver families, [`closed`] (spherical wrist, three parallel axes) and
//! [`general`] (any arm, which seeds special arms from closed forms); then
//! [`model`] ([`IkModel`]: what is prepared for one robot) and [`solver`]
//! ([`Solver`]: one family bound to a model). A call goes down this list: a batch
//! row through `Solver` → `closed::dispatch` (read the pose, run the family) →
//! `closed::spherical` or `closed::parallel` (eight candidates, checked in lanes) →
//! `closed::finish` (wrap, limits, polish, flags).

pub mod angles;
pub mod classify;
pub mod closed;
pub mod general;
pub mod model;
pub mod polish;
pub mod pose;
pub mod solutions;
pub mod solver;
pub mod wrap;

pub use classify::{SolverChoice, SolverKind};
pub use model::IkModel;
pub use pose::{flange_target, read_pose, POSE_TOLERANCE};
pub use solutions::{
    acceptance, flags, input_rounding, polish_above, IkOptions, SlotsMut, Solutions, Status,
    ACCEPT, INPUT_ROUNDING, MAX_SOLUTIONS, POLISH_ABOVE, SINGULAR_DET,
};
pub use solver::Solver;
pub use wrap::{nearest_in_limits, reachable_within, within_limits, wrap};

/// Uniform values in [−1, 1) from a xorshift64 stream seeded with `seed`: the inputs
/// of the unit tests (reproducible, no dependency).
#[cfg(test)]
pub(crate) fn test_uniform(seed: u64) -> impl FnMut() -> f64 {
    let mut state = seed;
    move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}
