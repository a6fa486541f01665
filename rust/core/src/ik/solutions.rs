//! The result record of one pose: every slot's joints, residual and [`flags`], and
//! the pose's [`Status`] (the contract of the [module docs](super)), with the
//! tolerances that decide them and the options of a call.

use crate::frame::Frame;
use crate::robot::{Joints, Robot};

/// Capacity of a [`Solutions`] record: the general solver's 16.
pub const MAX_SOLUTIONS: usize = 16;

/// A slot is valid when its residual is at most `ACCEPT · L` (L = `robot.scale()`),
/// or the rounding the input pose itself carries where that is larger (see
/// [`acceptance`]).
pub const ACCEPT: f64 = 1e-10;

/// Residual (relative to L) above which a closed-form solution is Newton-polished
/// (or the input's rounding, where larger: see [`polish_above`]).
pub const POLISH_ABOVE: f64 = 1e-13;

/// A solution is flagged singular when `|det J̃| < SINGULAR_DET`, J̃ being the
/// Jacobian with position rows divided by L (see [`polish::residual_and_det`](super::polish::residual_and_det)).
pub const SINGULAR_DET: f64 = 1e-7;

/// Per unit of position magnitude, the rounding error a world pose made by forward
/// kinematics carries (see [`input_rounding`]): `8 ε`.
///
/// Derivation: the tool position `p = R_b p_c + p_b` of FK (base `(R_b, p_b)`, `p_c`
/// the chain's point, `|p_c| ≤ |p| + |p_b|`) is rounded by its last products and
/// sums to within `4 ε (|p_c| + |p_b|) ≤ 4 ε (|p| + 2 |p_b|)`. The target was made
/// that way (by the user's FK), and the candidate's residual is measured by another
/// such FK: twice that bounds the residual of the exact joint vector.
pub const INPUT_ROUNDING: f64 = 8.0 * f64::EPSILON;

/// The residual that the exact joint vector of the world pose `target` may show from
/// rounding alone: `INPUT_ROUNDING · (|p| + 2 |p_base|)` (length unit). Far from the
/// origin (a base 10⁶·L away) it exceeds `ACCEPT · L`: no joint vector can do better
/// than the input's own rounding there.
#[inline(always)]
pub fn input_rounding(robot: &Robot, target: &Frame) -> f64 {
    INPUT_ROUNDING * (target.pos.norm() + 2.0 * robot.base().pos.norm())
}

/// The acceptance of one pose: a slot is valid (exact) when its residual is at most
/// `max(ACCEPT · L, input_rounding(robot, target))`, i.e. `ACCEPT · L` except where the
/// pose's own rounding is larger. Every solver accepts by this one function.
#[inline(always)]
pub fn acceptance(robot: &Robot, target: &Frame) -> f64 {
    (ACCEPT * robot.scale()).max(input_rounding(robot, target))
}

/// The polish threshold of one pose: solutions with a residual above
/// `max(POLISH_ABOVE · L, input_rounding(robot, target))` are Newton-polished (below
/// the input's rounding a polish cannot lower the residual).
#[inline(always)]
pub fn polish_above(robot: &Robot, target: &Frame) -> f64 {
    (POLISH_ABOVE * robot.scale()).max(input_rounding(robot, target))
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
    /// Out of reach (no exact slot); slots hold the nearest reachable configurations
    /// (approximate mode).
    Approximate = 4,
    /// The input row is not a finite rigid homogeneous transform.
    Invalid = 5,
}

impl Status {
    /// Every status, in code order.
    pub const ALL: [Status; 6] = [
        Status::Ok,
        Status::Singular,
        Status::OutsideLimits,
        Status::Unreachable,
        Status::Approximate,
        Status::Invalid,
    ];

    /// The upper-case name used in the Python API (`sixr.Status`).
    pub fn name(self) -> &'static str {
        match self {
            Status::Ok => "OK",
            Status::Singular => "SINGULAR",
            Status::OutsideLimits => "OUTSIDE_LIMITS",
            Status::Unreachable => "UNREACHABLE",
            Status::Approximate => "APPROXIMATE",
            Status::Invalid => "INVALID",
        }
    }

    /// The status of a pose from the flags of its slots (empty slots have flags 0),
    /// decided by the exact slots (valid, not approximate): unreachable without a
    /// valid slot; approximate when no valid slot is exact; else outside the limits if
    /// no exact slot is inside, else singular if an exact slot is, else OK.
    pub fn of_slots(slot_flags: &[u8]) -> Self {
        let mut any = 0u8;
        let mut exact = 0u8;
        for f in slot_flags {
            any |= f;
            // Branch-free: the flags of exact slots only.
            exact |= f & (u8::from(f & flags::APPROXIMATE == 0) * 0xff);
        }
        if any & flags::VALID == 0 {
            Status::Unreachable
        } else if exact & flags::VALID == 0 {
            Status::Approximate
        } else if exact & flags::IN_LIMITS == 0 {
            Status::OutsideLimits
        } else if exact & flags::SINGULAR != 0 {
            Status::Singular
        } else {
            Status::Ok
        }
    }
}

/// Bits of the per-slot flag byte.
pub mod flags {
    /// The slot holds a solution (residual within [`acceptance`](super::acceptance),
    /// or an accepted approximation).
    pub const VALID: u8 = 1;
    /// The solution is at or near a singular configuration: `|det J̃| <
    /// SINGULAR_DET`, or a representative of a continuum of solutions.
    pub const SINGULAR: u8 = 2;
    /// Some 2π-equivalent of the solution is inside the joint limits.
    pub const IN_LIMITS: u8 = 4;
    /// The slot is an approximation of an unreachable pose.
    pub const APPROXIMATE: u8 = 8;
    /// Every bit with its upper-case name, as the Python API names it (`FLAG_…`).
    pub const ALL: [(&str, u8); 4] = [
        ("VALID", VALID),
        ("SINGULAR", SINGULAR),
        ("IN_LIMITS", IN_LIMITS),
        ("APPROXIMATE", APPROXIMATE),
    ];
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
    pub(crate) fn clear_slot(&mut self, s: usize) {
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

/// The output arrays of a batch of N poses for a solver with K slots: every slot's
/// joints, residual and flags, slot-major, and every pose's status (what
/// [`batch::ik_batch`](crate::batch::ik_batch) fills).
#[derive(Debug)]
pub struct IkBuffers<'a> {
    /// N·K·6 joint values (NaN in empty slots).
    pub q: &'a mut [f64],
    /// N·K residuals (length unit; NaN in empty slots).
    pub residual: &'a mut [f64],
    /// N·K flag bytes ([`flags`]).
    pub flags: &'a mut [u8],
    /// N status bytes (`Status as u8`).
    pub status: &'a mut [u8],
}
