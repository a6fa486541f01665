//! Inverse kinematics: every joint vector that reaches a pose.
//!
//! # Result layout (the contract the Python API documents)
//! A solver of family `kind` fills the first `kind.max_solutions()` slots of a
//! [`Solutions`] (8 for the closed forms, 16 for the general solver). Every slot is
//! always written: empty slots hold NaN joints, NaN residual and flags 0.
//!
//! * Closed-form solvers give each slot a fixed meaning (a branch: see
//!   [`spherical`], [`parallel`]), the same on every call, so a path can follow one branch by slot.
//! * Joint values are wrapped to (−π, π].
//! * `residual` is [`polish::residual`] of the returned joint vector, in the robot's
//!   length unit; a slot is `VALID` when `residual ≤ ACCEPT · L`.
//!
//! Per-pose [`Status`] and per-slot [`flags`] report singular configurations,
//! joint-limit violations, unreachable and invalid poses: a bad row never fails a
//! batch.

mod angles;
pub mod classify;
pub mod general;
mod lanes;
pub mod parallel;
pub mod polish;
pub mod spherical;
pub(crate) mod x4;

use crate::error::{Error, Result};
use crate::frame::{rigid_error, Frame};
use crate::robot::{Joints, Robot};
use angles::PoseIn;
use nalgebra::Matrix3;
use parallel::ParallelArm;
use spherical::SphericalArm;
use std::f64::consts::PI;

/// Capacity of a [`Solutions`] record: the general solver's 16.
pub const MAX_SOLUTIONS: usize = 16;

/// A slot is valid when its residual is at most `ACCEPT · L` (L = `robot.scale()`).
pub const ACCEPT: f64 = 1e-10;

/// Residual (relative to L) above which a closed-form solution is Newton-polished.
pub const POLISH_ABOVE: f64 = 1e-13;

/// A solution is flagged singular when `|det J̃| < SINGULAR_DET`, J̃ being the
/// Jacobian with position rows divided by L (see [`polish::residual_and_det`]).
pub const SINGULAR_DET: f64 = 1e-7;

/// Tolerance on input poses: the rotation block must be orthonormal within this.
pub const POSE_TOLERANCE: f64 = 1e-6;

/// Solver families.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SolverKind {
    /// Closed form for arms whose last three axes meet in a point (Pieper).
    Spherical,
    /// Closed form for arms with three consecutive parallel axes (UR type).
    Parallel,
    /// Eigenvalue solver for any 6R arm.
    General,
}

impl SolverKind {
    /// Slots this family fills.
    pub fn max_solutions(self) -> usize {
        match self {
            SolverKind::Spherical | SolverKind::Parallel => 8,
            SolverKind::General => 16,
        }
    }
    /// Lower-case name used in the Python API.
    pub fn name(self) -> &'static str {
        match self {
            SolverKind::Spherical => "spherical",
            SolverKind::Parallel => "parallel",
            SolverKind::General => "general",
        }
    }
    /// Parses a name of [`SolverKind::name`].
    pub fn from_name(s: &str) -> Option<Self> {
        match s {
            "spherical" => Some(SolverKind::Spherical),
            "parallel" => Some(SolverKind::Parallel),
            "general" => Some(SolverKind::General),
            _ => None,
        }
    }
}

/// Per-pose outcome.
#[repr(u8)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Status {
    /// At least one solution inside the joint limits; none singular.
    Ok = 0,
    /// Solutions found and at least one is at or near a singular configuration
    /// (`|det J̃| < SINGULAR_DET`, or a representative of a continuum).
    Singular = 1,
    /// Solutions exist, but none inside the joint limits.
    OutsideLimits = 2,
    /// No solution: the pose is out of reach.
    Unreachable = 3,
    /// Out of reach; slots hold the nearest reachable configurations (approximate mode).
    Approximate = 4,
    /// The input row is not a finite rigid homogeneous transform.
    Invalid = 5,
}

impl Status {
    /// The status of a pose from the flags of its slots (empty slots have flags 0):
    /// unreachable without a valid slot, else approximate if any slot is, else
    /// outside the limits if no slot is inside, else singular if any slot is.
    pub fn of_slots(slot_flags: &[u8]) -> Self {
        let all = slot_flags.iter().fold(0u8, |acc, f| acc | f);
        if all & flags::VALID == 0 {
            Status::Unreachable
        } else if all & flags::APPROXIMATE != 0 {
            Status::Approximate
        } else if all & flags::IN_LIMITS == 0 {
            Status::OutsideLimits
        } else if all & flags::SINGULAR != 0 {
            Status::Singular
        } else {
            Status::Ok
        }
    }
}

/// Bits of the per-slot flag byte.
pub mod flags {
    /// The slot holds a solution (residual ≤ ACCEPT·L, or an accepted approximation).
    pub const VALID: u8 = 1;
    /// The solution is at or near a singular configuration: `|det J̃| <
    /// SINGULAR_DET`, or a representative of a continuum of solutions.
    pub const SINGULAR: u8 = 2;
    /// Some 2π-equivalent of the solution is inside the joint limits.
    pub const IN_LIMITS: u8 = 4;
    /// The slot is an approximation of an unreachable pose.
    pub const APPROXIMATE: u8 = 8;
}

/// All solutions of one pose (fixed capacity, see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Solutions {
    /// Joint vectors (radians, wrapped to (−π, π]); NaN in empty slots.
    pub q: [Joints; MAX_SOLUTIONS],
    /// Residual of each slot in the robot's length unit; NaN in empty slots.
    pub residual: [f64; MAX_SOLUTIONS],
    /// [`flags`] of each slot.
    pub flags: [u8; MAX_SOLUTIONS],
    /// Per-pose outcome.
    pub status: Status,
}

impl Default for Solutions {
    fn default() -> Self {
        Self::empty(Status::Unreachable)
    }
}

impl Solutions {
    /// All slots empty, with the given status.
    pub fn empty(status: Status) -> Self {
        Self {
            q: [[f64::NAN; 6]; MAX_SOLUTIONS],
            residual: [f64::NAN; MAX_SOLUTIONS],
            flags: [0; MAX_SOLUTIONS],
            status,
        }
    }
    /// All slots as a [`SlotsMut`] view.
    pub fn slots_mut(&mut self) -> SlotsMut<'_> {
        SlotsMut {
            q: self.q.as_flattened_mut(),
            residual: &mut self.residual,
            flags: &mut self.flags,
        }
    }
    /// Number of valid slots.
    pub fn count(&self) -> usize {
        self.flags.iter().filter(|f| *f & flags::VALID != 0).count()
    }
    /// Iterator over `(slot, q)` of the valid slots.
    pub fn valid(&self) -> impl Iterator<Item = (usize, &Joints)> {
        self.q
            .iter()
            .enumerate()
            .filter(|(k, _)| self.flags[*k] & flags::VALID != 0)
    }
}

/// Options of one IK call.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkOptions {
    /// Newton-polish solutions whose residual is above `POLISH_ABOVE · L`.
    pub polish: bool,
    /// For unreachable poses, return the nearest reachable configurations.
    pub approximate: bool,
    /// Largest accepted deviation (length units) of an approximate solution.
    pub max_deviation: f64,
}

impl Default for IkOptions {
    fn default() -> Self {
        Self {
            polish: true,
            approximate: false,
            max_deviation: f64::INFINITY,
        }
    }
}

/// `x` wrapped to (−π, π].
#[inline]
pub fn wrap(x: f64) -> f64 {
    if x > -PI && x <= PI {
        return x;
    }
    if x.abs() < WRAP_FAST_BELOW {
        wrap_fast(x)
    } else {
        let w = x - (2.0 * PI) * (x / (2.0 * PI)).round();
        wrap_fix(w)
    }
}

/// [`wrap_fast`] is exact below this magnitude.
const WRAP_FAST_BELOW: f64 = 1e15;

/// [`wrap`] for `|x| < WRAP_FAST_BELOW` (NaN stays NaN), branch free so that it
/// vectorises: equal to `wrap(x)` bit for bit there (x itself when x ∈ (−π, π]).
#[inline(always)]
fn wrap_fast(x: f64) -> f64 {
    // Round x/2π to an integer with the 1.5·2^52 trick (f64::round is a libm call on
    // baseline x86-64); exact for |x| < 2^50. k = 0 on (−π, π), so w = x there.
    const ROUNDER: f64 = 6_755_399_441_055_744.0;
    let k = (x * (0.5 / PI) + ROUNDER) - ROUNDER;
    wrap_fix(x - (2.0 * PI) * k)
}

/// Moves `w ∈ [−π − ε, π + ε]` into (−π, π].
#[inline(always)]
fn wrap_fix(w: f64) -> f64 {
    let w = if w <= -PI { w + 2.0 * PI } else { w };
    if w > PI {
        w - 2.0 * PI
    } else {
        w
    }
}

/// True when some `q + 2πk` lies in `[lo, hi]`.
#[inline]
pub fn reachable_within(q: f64, lo: f64, hi: f64) -> bool {
    if lo == f64::NEG_INFINITY || hi == f64::INFINITY || hi - lo >= 2.0 * PI {
        return true;
    }
    reachable_within_range(q, lo, hi)
}

/// [`reachable_within`] for a finite range `hi − lo < 2π` (a limited joint), branch
/// free so that it vectorises across lanes.
#[inline(always)]
fn reachable_within_range(q: f64, lo: f64, hi: f64) -> bool {
    // The smallest equivalent ≥ lo is lo + ((q − lo) mod 2π).
    let x = (q - lo) * (0.5 / PI);
    const ROUNDER: f64 = 6_755_399_441_055_744.0;
    let mut fl = (x + ROUNDER) - ROUNDER; // nearest integer (|x| < 2^50 here)
    if fl > x {
        fl -= 1.0;
    }
    lo + (q - lo - 2.0 * PI * fl) <= hi
}

/// `inside &=` [`reachable_within_range`] of 8 wrapped angles `q ∈ (−π, π]` (or NaN:
/// false).
/// Limits inside (−π, π) need one comparison each: the other equivalents of q lie
/// outside (−π, π].
#[inline(always)]
fn lanes_within_range<const N: usize>(q: &[f64; N], lo: f64, hi: f64, inside: &mut [bool; N]) {
    if lo > -PI && hi < PI {
        for l in 0..N {
            inside[l] &= (q[l] >= lo) & (q[l] <= hi);
        }
    } else {
        for l in 0..N {
            inside[l] &= reachable_within_range(q[l], lo, hi);
        }
    }
}

/// True when every joint of `q` has a 2π-equivalent inside the robot's limits.
pub fn within_limits(robot: &Robot, q: &Joints) -> bool {
    let limited = robot.limited();
    (0..6).all(|i| !limited[i] || reachable_within(q[i], robot.lower()[i], robot.upper()[i]))
}

/// The 2π-equivalent of `q` inside `[lo, hi]` nearest to `near`, if any.
#[inline]
pub fn nearest_in_limits(q: f64, lo: f64, hi: f64, near: f64) -> Option<f64> {
    // Fast path: the equivalent nearest to `near` of all (the only one within π of
    // it), when it is inside the limits — what the search below returns then, bit for
    // bit.
    let v = q + 2.0 * PI * round_fast((near - q) * (0.5 / PI));
    if (v - near).abs() < PI && v >= lo && v <= hi {
        return Some(v);
    }
    // The equivalents inside the limits are q + 2πk for k_min ≤ k ≤ k_max; the one
    // nearest to `near` is at the clamped nearest k or next to it (rounding), so try
    // those and the ends of the range. Ties go to the smaller value.
    let tau = 2.0 * PI;
    let (kmin, kmax) = (ceil_fast((lo - q) / tau), floor_fast((hi - q) / tau));
    if kmin > kmax + 2.0 {
        return None; // no k in range, even allowing for rounding at both ends
    }
    let kc = round_fast((near - q) / tau);
    let kc = if kmin <= kmax {
        kc.clamp(kmin, kmax)
    } else {
        kc
    };
    let mut best: Option<f64> = None;
    for k0 in [kc, kmin, kmax] {
        for dk in [-1.0, 0.0, 1.0] {
            let k = k0 + dk;
            if !k.is_finite() {
                continue;
            }
            let v = q + tau * k;
            if v < lo || v > hi {
                continue;
            }
            let better = best.is_none_or(|b| {
                let (dv, db) = ((v - near).abs(), (b - near).abs());
                dv < db || (dv == db && v < b)
            });
            if better {
                best = Some(v);
            }
        }
    }
    best
}

/// `x` rounded to an integer (ties to even below 2^51, else `f64::round`), without
/// the libm call of `f64::round` on baseline x86-64; infinities and NaN pass through.
#[inline(always)]
fn round_fast(x: f64) -> f64 {
    const ROUNDER: f64 = 6_755_399_441_055_744.0; // 1.5 · 2^52
    if x.abs() < 2_251_799_813_685_248.0 {
        (x + ROUNDER) - ROUNDER
    } else {
        x.round()
    }
}

/// `floor(x)` through [`round_fast`].
#[inline(always)]
fn floor_fast(x: f64) -> f64 {
    let r = round_fast(x);
    if r > x {
        r - 1.0
    } else {
        r
    }
}

/// `ceil(x)` through [`round_fast`].
#[inline(always)]
fn ceil_fast(x: f64) -> f64 {
    -floor_fast(-x)
}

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
    /// FK residual of each candidate, in the robot's length unit.
    pub residual: [f64; 8],
    /// det J̃ (position rows divided by L) of each candidate.
    pub det: [f64; 8],
}

impl LaneCandidates {
    /// No candidate in any slot.
    pub fn none() -> Self {
        Self {
            theta: [[0.0; 8]; 6],
            present: [false; 8],
            free: [false; 8],
            clamped: [false; 8],
            residual: [f64::NAN; 8],
            det: [f64::NAN; 8],
        }
    }
}

/// The output slots of one pose: `k` joint vectors (slot-major, `k·6` values), `k`
/// residuals and `k` flag bytes; views into a batch's arrays or into a [`Solutions`].
#[derive(Debug)]
pub struct SlotsMut<'a> {
    /// `k·6` joint values, slot-major.
    pub q: &'a mut [f64],
    /// `k` residuals.
    pub residual: &'a mut [f64],
    /// `k` [`flags`] bytes.
    pub flags: &'a mut [u8],
}

impl SlotsMut<'_> {
    /// Number of slots.
    pub fn len(&self) -> usize {
        self.residual.len()
    }
    /// True when there are no slots.
    pub fn is_empty(&self) -> bool {
        self.residual.is_empty()
    }
    /// Marks slot `s` empty: NaN joints and residual, flags 0.
    #[inline(always)]
    fn clear_slot(&mut self, s: usize) {
        self.q[6 * s..6 * s + 6].fill(f64::NAN);
        self.residual[s] = f64::NAN;
        self.flags[s] = 0;
    }
    /// Marks every slot empty.
    pub fn clear(&mut self) {
        self.q.fill(f64::NAN);
        self.residual.fill(f64::NAN);
        self.flags.fill(0);
    }
    /// Copies the first `len()` slots of `sol`.
    pub fn copy_from(&mut self, sol: &Solutions) {
        let k = self.len();
        self.q.copy_from_slice(&sol.q.as_flattened()[..6 * k]);
        self.residual.copy_from_slice(&sol.residual[..k]);
        self.flags.copy_from_slice(&sol.flags[..k]);
    }
}

/// The flange pose `base⁻¹ · T · tool⁻¹` of a world-frame tool pose.
#[inline(always)]
pub fn flange_target(robot: &Robot, target: &Frame) -> Frame {
    let mut f = *target;
    if !robot.base_is_identity() {
        f = robot.base().inverse().compose(&f);
    }
    if !robot.tool_is_identity() {
        f = f.compose(&robot.tool().inverse());
    }
    f
}

/// Reads one input row: `None` when it is not a finite rigid transform within
/// [`POSE_TOLERANCE`]; otherwise the pose with its rotation re-orthonormalised.
#[inline(always)]
pub fn read_pose(row: &[f64; 16]) -> Option<Frame> {
    let err = rigid_error(row, POSE_TOLERANCE).ok()?;
    let f = Frame::from_row_major(row);
    // Polar Newton steps R ← (R + R⁻ᵀ)/2 converge quadratically (error e → ~e²/2):
    // a 1e-6-orthonormal matrix reaches ~1e-12 in one and eps in two; one already
    // orthonormal to rounding (e ≤ 1e-15, e.g. made by FK) is left as it is.
    let steps = if err <= 1e-15 {
        0
    } else if err <= 1e-8 {
        1
    } else {
        2
    };
    let mut r = f.rot;
    for _ in 0..steps {
        // R⁻ᵀ = cof(R) / det R, the cofactor columns being cross products of columns.
        let (c0, c1, c2) = (r.column(0), r.column(1), r.column(2));
        let det = c0.dot(&c1.cross(&c2));
        if det.abs() < 0.5 {
            return None;
        }
        let inv_t = Matrix3::from_columns(&[c1.cross(&c2), c2.cross(&c0), c0.cross(&c1)]) / det;
        r = (r + inv_t) * 0.5;
    }
    Some(Frame::new(r, f.pos))
}

/// [`read_pose`] of a batch row for a solver: `None` (after emptying `out`) when the
/// row is not a valid pose.
#[inline(always)]
pub(crate) fn read_row(row: &[f64; 16], out: &mut SlotsMut<'_>) -> Option<Frame> {
    let target = read_pose(row);
    if target.is_none() {
        out.clear();
    }
    target
}

/// Turns the lane candidates of a closed-form solver into its output slots (slot =
/// lane; slots past 8 are emptied): offsets removed, angles wrapped, the solver's
/// residual kept, polished where that helps (or moved to the nearest reachable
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
    mut out: SlotsMut<'_>,
) -> Status {
    let scale = robot.scale();
    let accept = ACCEPT * scale;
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
    // The rare path first: polish (or, in approximate mode, move to the nearest
    // configuration) the lanes that need it, one by one.
    let polish_above = if opts.polish {
        POLISH_ABOVE * scale
    } else {
        f64::INFINITY
    };
    let mut start = [false; 8];
    let mut need = [false; 8];
    for l in 0..8 {
        let live = c.present[l] & finite[l];
        start[l] = live & c.clamped[l] & opts.approximate & (res[l] > accept);
        need[l] = start[l] | (live & (res[l] > polish_above));
    }
    if need.iter().any(|x| *x) {
        for l in (0..8).filter(|l| need[*l]) {
            let mut qs: Joints = std::array::from_fn(|j| q[j][l]);
            (res[l], det[l]) = refine(robot, target, &mut qs, (res[l], det[l]), start[l]);
            in_limits[l] = within_limits(robot, &qs);
            for j in 0..6 {
                q[j][l] = qs[j];
            }
        }
    }
    // Flags lane-wise; a slot is kept when exact, or an accepted approximation.
    let mut fl = [0u8; 8];
    for l in 0..8 {
        let exact = res[l] <= accept;
        let approx_ok = opts.approximate & c.clamped[l] & (res[l] <= opts.max_deviation);
        let keep = c.present[l] & finite[l] & (exact | approx_ok);
        let singular = c.free[l] | (det[l].abs() < SINGULAR_DET);
        let f = flags::VALID
            | (u8::from(singular) * flags::SINGULAR)
            | (u8::from(!exact) * flags::APPROXIMATE)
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
    let scale = robot.scale();
    let mut qp = *q;
    let r2 = polish::newton(robot, target, &mut qp, 4, 1e-3 * POLISH_ABOVE * scale);
    if r2 < res {
        *q = qp.map(wrap);
        return polish::residual_and_det(robot, target, q);
    }
    (res, det)
}

/// A solver resolved for one robot (checked once per batch).
#[derive(Debug, Clone, Copy)]
pub enum Solver<'a> {
    /// Pieper closed form.
    Spherical(&'a SphericalArm),
    /// Closed form for three parallel axes 2, 3, 4 (UR type).
    Parallel(&'a ParallelArm),
    /// Eigenvalue solver for any arm.
    General(&'a general::GeneralArm),
}

impl<'a> Solver<'a> {
    /// Resolves `kind` for `robot`; errors when that solver does not apply.
    pub fn new(robot: &'a Robot, kind: SolverKind) -> Result<Self> {
        match kind {
            SolverKind::Spherical => {
                robot
                    .spherical_arm()
                    .map(Solver::Spherical)
                    .ok_or_else(|| Error::InvalidArgument {
                        param: "solver",
                        reason: format!(
                            "'spherical' needs the last three joint axes to meet in one point \
                         (a4 = a5 = d5 = 0); robot {:?} has no spherical wrist. Use one of: {}",
                            robot.name(),
                            names(&robot.solvers())
                        ),
                    })
            }
            SolverKind::Parallel => {
                robot
                    .parallel_arm()
                    .map(Solver::Parallel)
                    .ok_or_else(|| Error::InvalidArgument {
                        param: "solver",
                        reason: format!(
                            "'parallel' needs joint axes 2, 3 and 4 parallel, with a2, a3 != 0 \
                         and axes 1, 5, 6 not parallel to their neighbours; robot {:?} is not \
                         of that type. Use one of: {}",
                            robot.name(),
                            names(&robot.solvers())
                        ),
                    })
            }
            SolverKind::General => Ok(Solver::General(robot.general_arm())),
        }
    }

    /// The family of this solver.
    pub fn kind(&self) -> SolverKind {
        match self {
            Solver::Spherical(_) => SolverKind::Spherical,
            Solver::Parallel(_) => SolverKind::Parallel,
            Solver::General(_) => SolverKind::General,
        }
    }

    /// All solutions of one input row (a row-major 4×4 world pose of the tool).
    /// `q_ref` gives representatives on continua of singular poses.
    pub fn solve_row(
        &self,
        robot: &Robot,
        row: &[f64; 16],
        q_ref: Option<&Joints>,
        opts: &IkOptions,
    ) -> Solutions {
        let mut sol = Solutions::empty(Status::Unreachable);
        sol.status = self.solve_row_into(robot, row, q_ref, opts, sol.slots_mut());
        sol
    }

    /// [`Solver::solve_row`] written straight into `out` (every slot is written);
    /// returns the pose's status.
    pub fn solve_row_into(
        &self,
        robot: &Robot,
        row: &[f64; 16],
        q_ref: Option<&Joints>,
        opts: &IkOptions,
        mut out: SlotsMut<'_>,
    ) -> Status {
        let pose = PoseIn::Row(row);
        match self {
            Solver::Spherical(arm) => angles::solve_dispatch(*arm, robot, pose, q_ref, opts, out),
            Solver::Parallel(arm) => angles::solve_dispatch(*arm, robot, pose, q_ref, opts, out),
            Solver::General(_) => match read_row(row, &mut out) {
                Some(target) => self.solve_into(robot, &target, q_ref, opts, out),
                None => Status::Invalid,
            },
        }
    }

    /// All solutions of one world pose of the tool.
    pub fn solve(
        &self,
        robot: &Robot,
        target: &Frame,
        q_ref: Option<&Joints>,
        opts: &IkOptions,
    ) -> Solutions {
        let mut sol = Solutions::empty(Status::Unreachable);
        sol.status = self.solve_into(robot, target, q_ref, opts, sol.slots_mut());
        sol
    }

    /// [`Solver::solve`] written straight into `out` (every slot is written); returns
    /// the pose's status.
    pub fn solve_into(
        &self,
        robot: &Robot,
        target: &Frame,
        q_ref: Option<&Joints>,
        opts: &IkOptions,
        mut out: SlotsMut<'_>,
    ) -> Status {
        let pose = PoseIn::Frame(target);
        match self {
            Solver::Spherical(arm) => angles::solve_dispatch(*arm, robot, pose, q_ref, opts, out),
            Solver::Parallel(arm) => angles::solve_dispatch(*arm, robot, pose, q_ref, opts, out),
            Solver::General(_) => {
                let sol = general::solve(robot, target, opts);
                out.copy_from(&sol);
                sol.status
            }
        }
    }
}

fn names(kinds: &[SolverKind]) -> String {
    let v: Vec<&str> = kinds.iter().map(|k| k.name()).collect();
    v.join(", ")
}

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_maps_into_half_open_interval() {
        for (x, w) in [
            (PI, PI),
            (-PI, PI),
            (3.0 * PI, PI),
            (0.5, 0.5),
            (-7.0, -7.0 + 2.0 * PI),
        ] {
            assert!((wrap(x) - w).abs() < 1e-12, "{x} -> {} (want {w})", wrap(x));
        }
        for k in -1000..1000 {
            let w = wrap(k as f64 * 0.37);
            assert!(w > -PI && w <= PI);
        }
    }

    #[test]
    fn fast_wrap_equals_wrap_bit_for_bit() {
        let mut xs = vec![PI, -PI, 3.0 * PI, -3.0 * PI, 0.0, -0.0, 1e14, -1e14 + 0.3];
        for k in -40..40 {
            let t = f64::from(k) * PI;
            xs.extend([t, t.next_up(), t.next_down(), t + 0.5, f64::from(k) * 0.77]);
        }
        for x in xs {
            assert_eq!(wrap_fast(x).to_bits(), wrap(x).to_bits(), "x = {x:e}");
            if x.abs() <= PI {
                // The offset-free path of finish_lanes (atan2 output in [−π, π]).
                assert_eq!(wrap_fix(x).to_bits(), wrap(x).to_bits(), "x = {x:e}");
            }
            let w = wrap_fast(x);
            assert!(w > -PI && w <= PI, "{x:e} -> {w:e}");
        }
        assert!(wrap_fast(f64::NAN).is_nan());
        assert!((wrap(1e300).abs() <= PI) && wrap(f64::INFINITY).is_nan());
    }

    #[test]
    fn fast_rounding_equals_std() {
        let mut xs = vec![
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.5,
            2.5,
            -2.5,
            1e15 + 0.5,
            3e15,
            -7e300,
        ];
        for k in -200..200 {
            let x = f64::from(k) * 0.37;
            xs.extend([x, x.next_up(), x.next_down(), f64::from(k) + 0.5]);
        }
        for x in xs {
            assert_eq!(floor_fast(x), x.floor(), "floor {x:e}");
            assert_eq!(ceil_fast(x), x.ceil(), "ceil {x:e}");
            let r = round_fast(x);
            assert!(
                (r - x).abs() <= 0.5 && r.fract() == 0.0,
                "round {x:e} -> {r:e}"
            );
        }
        assert_eq!(floor_fast(f64::NEG_INFINITY), f64::NEG_INFINITY);
        assert_eq!(ceil_fast(f64::INFINITY), f64::INFINITY);
        assert!(round_fast(f64::NAN).is_nan());
    }

    #[test]
    fn nearest_in_limits_matches_a_brute_force_search() {
        let mut next = test_uniform(0x9E37_79B9_7F4A_7C15);
        for _ in 0..20_000 {
            let q = 4.0 * PI * next();
            let near = 3.0 * PI * next();
            let lo = 2.0 * PI * next();
            let hi = lo + 3.0 * PI * (0.5 * next() + 0.5);
            // Every equivalent q + 2πk in [lo, hi]; the nearest to `near`.
            let want = (-8..=8)
                .map(|k| q + 2.0 * PI * f64::from(k))
                .filter(|v| *v >= lo && *v <= hi)
                .min_by(|a, b| (a - near).abs().total_cmp(&(b - near).abs()));
            match (nearest_in_limits(q, lo, hi, near), want) {
                (Some(a), Some(b)) => assert!(
                    (a - near).abs() <= (b - near).abs() + 1e-12 && (a - b).abs() < 1e-9,
                    "q {q} near {near} [{lo}, {hi}]: {a} vs {b}"
                ),
                (None, None) => {}
                (a, b) => panic!("q {q} near {near} [{lo}, {hi}]: {a:?} vs {b:?}"),
            }
        }
    }

    /// The lane-wise limit test equals the numpy reference's rule (some q + 2πk with
    /// k = ⌈(lo − q)/2π⌉ is ≤ hi) for wrapped angles, on random ranges inside and
    /// across ±π, and for ranges inside (−π, π) also at their ends and neighbours.
    #[test]
    fn lane_limit_test_matches_the_reference_rule() {
        let mut next = test_uniform(0x2545_F491_4F6C_DD1D);
        let rule = |q: f64, lo: f64, hi: f64| q + 2.0 * PI * ((lo - q) / (2.0 * PI)).ceil() <= hi;
        let mut narrow = 0;
        for case in 0..20_000 {
            let (lo, hi) = if case % 2 == 0 {
                let a = PI * next();
                let b = PI * next();
                (a.min(b), a.max(b))
            } else {
                let lo = 2.0 * PI * next();
                (lo, lo + 1.9 * PI * (0.5 * next() + 0.5))
            };
            let mut q: [f64; 8] = std::array::from_fn(|_| wrap(PI * next()));
            if lo > -PI && hi < PI {
                // The ends exactly (the wide ranges' general rule and the reference's
                // may round differently within an ulp of a wrapped end).
                narrow += 1;
                (q[0], q[1], q[2], q[3], q[4]) = (lo, hi, lo.next_down(), hi.next_up(), PI);
            }
            let mut got = [true; 8];
            lanes_within_range(&q, lo, hi, &mut got);
            for l in 0..8 {
                assert_eq!(got[l], rule(q[l], lo, hi), "q {} in [{lo}, {hi}]", q[l]);
            }
        }
        assert!(narrow > 9_000, "{narrow} ranges inside (−π, π)");
    }

    #[test]
    fn limits_with_wrap() {
        let d = PI / 180.0;
        // Puma joint 2 range [-45°, 225°]: -170° is reachable as 190°.
        assert!(reachable_within(-170.0 * d, -45.0 * d, 225.0 * d));
        assert!(!reachable_within(-100.0 * d, -45.0 * d, 225.0 * d));
        assert_eq!(
            nearest_in_limits(-170.0 * d, -45.0 * d, 225.0 * d, 0.0).map(|v| (v / d).round()),
            Some(190.0)
        );
        // A ±400° joint reaches 10° three ways; nearest to 300° is 370°.
        let v = nearest_in_limits(10.0 * d, -400.0 * d, 400.0 * d, 300.0 * d).unwrap();
        assert!((v / d - 370.0).abs() < 1e-9);
        assert!(reachable_within(1.0, f64::NEG_INFINITY, f64::INFINITY));
    }

    #[test]
    fn read_pose_rejects_bad_rows_and_orthonormalises_good_ones() {
        let mut m = Frame::rot_z(0.3).to_row_major();
        assert!(read_pose(&m).is_some());
        let orth = |f: &Frame| (f.rot.transpose() * f.rot - Matrix3::identity()).amax();
        // Errors on either side of the one-step (1e-8) and two-step bounds, and at the
        // tolerance (1e-6): always orthonormal to rounding afterwards.
        for e in [3e-16, 2e-15, 1e-9, 9e-9, 2e-8, 1e-7, 9e-7] {
            let mut p = m;
            p[0] += e * 0.5;
            p[5] -= e * 0.3;
            p[1] += e * 0.2;
            let f = read_pose(&p).unwrap();
            assert!(orth(&f) < 1e-15, "perturbation {e:e}: {:e}", orth(&f));
            // The nearest rotation: the input moved by no more than its error.
            let moved = (0..3)
                .flat_map(|i| (0..3).map(move |j| (i, j)))
                .map(|(i, j)| (f.rot[(i, j)] - p[4 * i + j]).abs())
                .fold(0.0, f64::max);
            assert!(
                moved <= 2.0 * e + 1e-16,
                "perturbation {e:e} moved {moved:e}"
            );
        }
        m[0] += 1e-3;
        assert!(read_pose(&m).is_none());
        m = Frame::IDENTITY.to_row_major();
        m[3] = f64::NAN;
        assert!(read_pose(&m).is_none());
    }
}
