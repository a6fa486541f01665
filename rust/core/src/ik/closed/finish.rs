//! Finishing a closed form's candidates: the eight lane candidates of one pose
//! (internal angles, the solver's own residual and det J̃) into output slots —
//! offsets removed, angles wrapped, limits tested, polished where needed, flags set.

use crate::frame::Frame;
use crate::ik::polish;
use crate::ik::solutions::{acceptance, flags, polish_above, IkOptions, SlotsMut, Status};
use crate::ik::solutions::{POLISH_ABOVE, SINGULAR_DET};
use crate::ik::wrap::{
    lanes_within_range, within_limits, wrap, wrap_fast, wrap_fix, WRAP_FAST_BELOW,
};
use crate::robot::{Joints, Robot};

/// The candidates of a closed-form solver for one pose, lane = slot: internal joint
/// angles θ (offsets included) and the solver's own FK check of each, computed from
/// its intermediate results the same way as [`polish::residual_and_det`].
#[derive(Debug, Clone, Copy)]
pub(crate) struct LaneCandidates {
    /// `θ[j][slot]`, radians (offsets included, not wrapped).
    pub theta: [[f64; 8]; 6],
    /// The slot holds a candidate.
    pub present: [bool; 8],
    /// A free joint (undetermined by the pose) was set to its representative.
    pub free: [bool; 8],
    /// An equation was clamped: the pose is out of reach and this is an approximation.
    pub clamped: [bool; 8],
    /// Some joints were chosen among values the pose cannot tell apart (a numerical
    /// continuum whose joints are not free, or a joint the pose fixes only within a
    /// range of exact values near a continuum: the representative rule picked them),
    /// so the per-pose solve is repeated with the reference (as for a free joint).
    pub reference_matters: bool,
    /// FK residual of each candidate, in the robot's length unit.
    pub residual: [f64; 8],
    /// det J̃ (position rows divided by L) of each candidate.
    pub det: [f64; 8],
}

impl LaneCandidates {
    /// No candidate in any slot.
    pub(crate) fn none() -> Self {
        Self {
            theta: [[0.0; 8]; 6],
            present: [false; 8],
            free: [false; 8],
            clamped: [false; 8],
            reference_matters: false,
            residual: [f64::NAN; 8],
            det: [f64::NAN; 8],
        }
    }
}

/// Turns the lane candidates of a closed-form solver into its output slots (slot =
/// lane; slots past 8 are emptied): offsets removed, angles wrapped, the solver's
/// residual kept, polished where that helps (above the polish bar and the arm's
/// `polish_floor`, see `closed::deviation`; or moved to the nearest reachable
/// configuration in approximate mode), flags set; returns the pose's status.
///
/// The wrap and the joint-limit test run lane-wise (they vectorise); the polish is a
/// rare out-of-line path.
#[inline(always)]
pub(crate) fn finish_lanes(
    robot: &Robot,
    target: &Frame,
    c: &LaneCandidates,
    opts: &IkOptions,
    polish_floor: f64,
    mut out: SlotsMut<'_>,
) -> Status {
    let accept = acceptance(robot, target);
    let links = robot.links();
    let (limited, lower, upper) = (robot.limited(), robot.lower(), robot.upper());
    let mut q = [[0.0; 8]; 6];
    let mut in_limits = [true; 8];
    let mut finite = [true; 8];
    for j in 0..6 {
        let off = links[j].offset;
        // θ from atan2 is in [−π, π], so θ − offset is below WRAP_FAST_BELOW unless
        // the offset is huge (or θ not finite: NaN passes through either way).
        let fast = off.abs() < 0.5 * WRAP_FAST_BELOW;
        if off == 0.0 {
            // θ ∈ [−π, π]: only −π moves (to π), as wrap_fast would do.
            for l in 0..8 {
                q[j][l] = wrap_fix(c.theta[j][l]);
            }
        } else if fast {
            for l in 0..8 {
                q[j][l] = wrap_fast(c.theta[j][l] - off);
            }
        } else {
            for l in 0..8 {
                q[j][l] = wrap(c.theta[j][l] - off);
            }
        }
        for l in 0..8 {
            finite[l] &= q[j][l].is_finite();
        }
        if limited[j] {
            lanes_within_range(&q[j], lower[j], upper[j], &mut in_limits);
        }
    }
    let mut res = c.residual;
    let mut det = c.det;
    // The rare path first: polish the lanes that need it, one by one; then, in
    // approximate mode and only when no slot is exact (the pose is out of reach),
    // move the clamped candidates to the nearest reachable configurations.
    let polish_above = if opts.polish {
        polish_above(robot, target).max(polish_floor)
    } else {
        f64::INFINITY
    };
    let mut live = [false; 8];
    let mut start = [false; 8];
    let mut need = [false; 8];
    for l in 0..8 {
        live[l] = c.present[l] & finite[l];
        start[l] = live[l] & c.clamped[l] & opts.approximate & (res[l] > accept);
        need[l] = !start[l] & live[l] & (res[l] > polish_above);
    }
    let mut finish_lane = |l: usize, approx_start: bool, res: &mut [f64; 8]| {
        let mut qs: Joints = std::array::from_fn(|j| q[j][l]);
        (res[l], det[l]) = refine(robot, target, &mut qs, (res[l], det[l]), approx_start);
        in_limits[l] = within_limits(robot, &qs);
        for j in 0..6 {
            q[j][l] = qs[j];
        }
    };
    if need.iter().any(|x| *x) {
        for l in (0..8).filter(|l| need[*l]) {
            finish_lane(l, false, &mut res);
        }
    }
    // Flags lane-wise; a slot is kept when exact, or an accepted approximation of a
    // pose that has no exact slot (approximations are for poses out of reach; beside
    // an exact slot they are at best duplicates of it).
    let mut exact = [false; 8];
    for l in 0..8 {
        exact[l] = live[l] & (res[l] <= accept);
    }
    let mut reachable = exact.iter().any(|x| *x);
    if !reachable && start.iter().any(|x| *x) {
        for l in (0..8).filter(|l| start[*l]) {
            finish_lane(l, true, &mut res);
            exact[l] = res[l] <= accept;
        }
        reachable = exact.iter().any(|x| *x);
    }
    let mut fl = [0u8; 8];
    for l in 0..8 {
        // An approximation kept only while no slot is exact (an approximation that
        // converged onto a solution is exact itself).
        let approx_ok =
            opts.approximate & !reachable & c.clamped[l] & (res[l] <= opts.max_deviation);
        let keep = exact[l] | (live[l] & approx_ok);
        let singular = c.free[l] | (det[l].abs() < SINGULAR_DET);
        let f = flags::VALID
            | (u8::from(singular) * flags::SINGULAR)
            | (u8::from(!exact[l]) * flags::APPROXIMATE)
            | (u8::from(in_limits[l]) * flags::IN_LIMITS);
        fl[l] = u8::from(keep) * f;
    }
    for (slot, f) in fl.iter().enumerate() {
        if *f == 0 {
            out.clear_slot(slot);
            continue;
        }
        let qo = &mut out.q[6 * slot..6 * slot + 6];
        for j in 0..6 {
            qo[j] = q[j][slot];
        }
        out.residual[slot] = res[slot];
        out.flags[slot] = *f;
    }
    for slot in 8..out.len() {
        out.clear_slot(slot);
    }
    Status::of_slots(&fl)
}

/// The rare path of [`finish_lanes`]: an approximate candidate of an unreachable
/// pose moves to the nearest configuration (a local minimum, `approx_start`);
/// otherwise Newton polishes `q`, kept when it lowers the residual. Returns the
/// residual and det J̃ of the final `q` (the given ones when `q` is unchanged).
#[cold]
#[inline(never)]
fn refine(
    robot: &Robot,
    target: &Frame,
    q: &mut Joints,
    (res, det): (f64, f64),
    approx_start: bool,
) -> (f64, f64) {
    if approx_start {
        polish::least_squares(robot, target, q, 300);
        *q = q.map(wrap);
        return polish::residual_and_det(robot, target, q);
    }
    let mut qp = *q;
    let r2 = polish::newton(
        robot,
        target,
        &mut qp,
        4,
        1e-3 * POLISH_ABOVE * robot.scale(),
    );
    if r2 < res {
        *q = qp.map(wrap);
        return polish::residual_and_det(robot, target, q);
    }
    (res, det)
}
