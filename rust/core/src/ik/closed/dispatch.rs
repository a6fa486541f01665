//! The per-pose closed-form solve: the [`ClosedForm`] trait every closed form
//! implements, and [`solve_dispatch`], which reads the pose, runs the solver (compiled
//! for AVX2 where the CPU has it) and finishes its candidates into slots.

use crate::frame::Frame;
use crate::ik::closed::finish::{finish_lanes, LaneCandidates};
use crate::ik::pose::{flange_target, read_row};
use crate::ik::solutions::{IkOptions, SlotsMut, Status};
use crate::robot::{Joints, Robot};
use crate::simd::avx2_dispatch;

/// A closed-form solver whose per-pose solve can be compiled for AVX2: `solve_impl`
/// must be `#[inline(always)]` so that [`solve_dispatch`] compiles it twice (portable
/// and AVX2).
pub(crate) trait ClosedForm {
    /// Residuals at or below this (length units) are not polished (the arm's
    /// deviation from its snapped geometry, `closed::deviation`; 0 for exact arms).
    fn polish_floor(&self) -> f64;

    /// All candidates for the world pose `target` (`flange` = base and tool removed),
    /// lane = slot, each with its FK residual and Jacobian determinant, into `out`
    /// (which starts as [`LaneCandidates::none`]; filled in place, as returning the
    /// 536-byte record by value cost a copy per pose).
    fn solve_impl(
        &self,
        robot: &Robot,
        target: &Frame,
        flange: &Frame,
        q_ref: Option<&Joints>,
        approx: bool,
        out: &mut LaneCandidates,
    );
}

/// One pose as the closed forms take it: a world pose of the tool, or an input row
/// (row-major 4×4) still to be read and validated.
#[derive(Debug, Clone, Copy)]
pub(crate) enum PoseIn<'a> {
    /// A validated world pose of the tool.
    Frame(&'a Frame),
    /// A batch input row; an invalid one empties `out` with [`Status::Invalid`].
    Row(&'a [f64; 16]),
}

avx2_dispatch!(
    /// Solves one pose with `solver` and finishes it into `out` ([`finish_lanes`]),
    /// compiled for AVX2 on x86-64 CPUs that have it (the lane-wise checks, atan2,
    /// wrap and limit tests vectorise 4-wide, and so do a row's 16-entry checks; no
    /// FMA contraction, so results are the same on every CPU), else the portable
    /// build. Returns the pose's status.
    #[inline]
    pub(crate) fn solve_dispatch[S: ClosedForm](
        solver: &S,
        robot: &Robot,
        pose: PoseIn<'_>,
        q_ref: Option<&Joints>,
        opts: &IkOptions,
        out: SlotsMut<'_>,
    ) -> Status = solve_pose
);

#[inline(always)]
fn solve_pose<S: ClosedForm>(
    solver: &S,
    robot: &Robot,
    pose: PoseIn<'_>,
    q_ref: Option<&Joints>,
    opts: &IkOptions,
    mut out: SlotsMut<'_>,
) -> Status {
    let target = match pose {
        PoseIn::Frame(t) => *t,
        PoseIn::Row(row) => match read_row(row, &mut out) {
            Some(t) => t,
            None => return Status::Invalid,
        },
    };
    let flange = flange_target(robot, &target);
    solve_and_finish(solver, robot, &target, &flange, q_ref, opts, out)
}

#[inline(always)]
fn solve_and_finish<S: ClosedForm>(
    solver: &S,
    robot: &Robot,
    target: &Frame,
    flange: &Frame,
    q_ref: Option<&Joints>,
    opts: &IkOptions,
    out: SlotsMut<'_>,
) -> Status {
    // Representatives matter only where a joint is free or the pose cannot tell
    // solutions apart (every use of them sets `free` or `reference_matters`, e.g. the
    // elbow's polar zone and the wrist split near its continuum): solve
    // with the joint zeros, and again with the reference's values only then (their
    // sin/cos cost ~6% of a solve otherwise) or when no slot is present (a zero
    // representative may leave the rest of a chain without roots where the
    // reference's value has them: diagnosis §1b).
    let mut c = LaneCandidates::none();
    solver.solve_impl(robot, target, flange, None, opts.approximate, &mut c);
    let again = c.reference_matters || c.free.iter().any(|f| *f) || !c.present.iter().any(|p| *p);
    if q_ref.is_some() && again {
        c = LaneCandidates::none();
        solver.solve_impl(robot, target, flange, q_ref, opts.approximate, &mut c);
    }
    finish_lanes(robot, target, &c, opts, solver.polish_floor(), out)
}
