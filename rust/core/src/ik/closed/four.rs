//! Closed-form IK four poses at a time (lane = pose): what the four-pose kernels of
//! the closed forms ([`FourPoses`]) share. The batch driver that runs them is
//! [`rows`](super::rows).
//!
//! The per-pose solvers (`ClosedForm::solve_impl`) run their slot work 4 or 8 lanes
//! wide, but the arm equations, the set-up and the packing around them are scalar and
//! about a quarter of their instructions. A four-pose kernel makes every quantity a
//! vector over four poses and every slot a separate vector, so that work vectorises
//! too.
//!
//! Only the regular case is computed this way: no free joint (no continuum), no
//! candidate that needs a polish (residual above `POLISH_ABOVE·L`) or has a large
//! rotation error. Equations out of range (fewer than 8 solutions, or none) are
//! regular: their slots are empty. Any other pose of a group — references only matter
//! there, and approximate mode is not taken here at all — goes through the per-pose
//! solver. The kernels perform the per-pose solver's operations in its order (no FMA
//! contraction), so a regular pose's result is the same bit for bit either way
//! (tested for every kernel).

use crate::frame::Frame;
use crate::ik::angles::{root_error, trig_decide, trig_roots_of, Cs};
use crate::ik::closed::dispatch::ClosedForm;
use crate::ik::closed::lanes::{small_residual_by, Frames};
use crate::ik::solutions::{flags, Status, POLISH_ABOVE, SINGULAR_DET};
use crate::ik::wrap::{lanes_within_range, wrap, wrap_fast, wrap_fix, WRAP_FAST_BELOW};
use crate::robot::{Link, Robot};
use crate::simd::{Mask, L4};

/// A closed form with a four-pose kernel.
pub(crate) trait FourPoses: ClosedForm {
    /// Solves four validated world poses (`targets`, with their flange poses
    /// `flanges`) into `out`, marking the poses that are not regular.
    fn solve4(&self, robot: &Robot, targets: &[Frame; 4], flanges: &[Frame; 4], out: &mut Group);
}

/// Angles as (cos, sin) per pose.
#[derive(Clone, Copy)]
pub(crate) struct Cs4 {
    pub c: L4,
    pub s: L4,
}

/// The results of a group of four poses: `q[joint][4·slot + pose]` (wrapped, offsets
/// removed), residuals, flags (`flags[pose][slot]`: each pose's 8 bytes as the batch
/// stores them) and statuses, and which poses are not regular (their results here are
/// meaningless: solve them one by one).
pub(crate) struct Group {
    pub q: [[f64; 32]; 6],
    pub residual: [L4; 8],
    pub flags: [[u8; 8]; 4],
    pub status: [Status; 4],
    pub irregular: [bool; 4],
}

/// The world poses of a group, entry by entry across the poses (`rot[i][k][pose]`,
/// `pos[i][pose]`), so that the check's residuals run lane = pose.
pub(crate) struct Targets4 {
    rot: [[L4; 3]; 3],
    pos: [L4; 3],
}

impl Targets4 {
    #[inline(always)]
    pub(crate) fn of(targets: &[Frame; 4]) -> Self {
        let mut t = Targets4 {
            rot: [[[0.0; 4]; 3]; 3],
            pos: [[0.0; 4]; 3],
        };
        for p in 0..4 {
            for i in 0..3 {
                for k in 0..3 {
                    t.rot[i][k][p] = targets[p].rot[(i, k)];
                }
                t.pos[i][p] = targets[p].pos[i];
            }
        }
        t
    }

    /// `lanes::small_residual` of the tool frames `f` (lane = pose): the residuals, and
    /// which poses' rotation errors are small (the others need the exact logarithm).
    #[inline(always)]
    pub(crate) fn residuals(&self, scale: f64, f: &Frames<4>) -> (L4, Mask<4>) {
        let (cols, pos) = f;
        let (tr, tp) = (&self.rot, &self.pos);
        let (mut res, mut small) = ([0.0; 4], [false; 4]);
        for l in 0..4 {
            let at = [tp[0][l], tp[1][l], tp[2][l]];
            (res[l], small[l]) = small_residual_by(scale, |i, k| tr[i][k][l], at, cols, pos, l);
        }
        (res, small)
    }
}

/// Roots `[φ + h, φ − h]` of `A cos θ + B sin θ = C` per pose, as `trig_solve` computes
/// them (the same decisions, [`trig_decide`], with the upstream uncertainty `delta`),
/// which poses have them (`live` and in range), and their error bounds
/// ([`root_error`]). A `live` pose whose equation fixes no θ, or whose roots are in
/// the double-root zone `|C| > R − δ` (there the per-pose solver's candidate may need
/// the polish), is marked irregular.
#[inline(always)]
pub(crate) fn trig_roots(
    a: &L4,
    b: &L4,
    c: &L4,
    mag: f64,
    delta: &L4,
    live: &Mask<4>,
    irregular: &mut Mask<4>,
) -> ([Cs4; 2], Mask<4>, L4) {
    let mut ok = [false; 4];
    let mut err = [0.0; 4];
    let mut roots = [Cs4 {
        c: [0.0; 4],
        s: [0.0; 4],
    }; 2];
    for p in 0..4 {
        let r = (a[p] * a[p] + b[p] * b[p]).sqrt();
        let (d, free, in_range) = trig_decide(r, c[p], mag, delta[p]);
        let (t, sin_h) = trig_roots_of(a[p], b[p], c[p], r);
        err[p] = root_error(r, sin_h, d);
        // R = 0 (NaN roots) is irregular through `free`, a NaN C or R through `double`.
        let double = (c[p].abs() > r - d) | (c[p] - r).is_nan();
        irregular[p] |= live[p] & (free | double);
        ok[p] = live[p] & in_range;
        for (root, tk) in roots.iter_mut().zip(t) {
            (root.c[p], root.s[p]) = (tk.c, tk.s);
        }
    }
    (roots, ok, err)
}

/// The angle turning `(ax, ay)` into `(bx, by)` per pose (`Cs::between`); a `live`
/// pose where one of them is shorter than `tol` is marked irregular.
#[inline(always)]
pub(crate) fn between(
    ax: &L4,
    ay: &L4,
    bx: &L4,
    by: &L4,
    tol: f64,
    live: &Mask<4>,
    irregular: &mut Mask<4>,
) -> Cs4 {
    let mut t = Cs4 {
        c: [0.0; 4],
        s: [0.0; 4],
    };
    for p in 0..4 {
        let (tp, ok) = Cs::between_lane(ax[p], ay[p], bx[p], by[p], tol);
        irregular[p] |= live[p] & !ok;
        (t.c[p], t.s[p]) = (tp.c, tp.s);
    }
    t
}

/// What [`finish4`] needs of the arm: its links (for the joint offsets) and its
/// polish floor (`closed::deviation`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct FinishArm<'a> {
    pub links: &'a [Link; 6],
    pub polish_floor: f64,
}

/// Offsets removed, angles wrapped, limits tested and flags set, as `finish_lanes`
/// does for a pose without a polish (which makes it irregular); `irregular` (with the
/// poses found so here) becomes `out.irregular`. `theta[j][4·slot +
/// pose]`; a slot is present where its pair (`slot / 2`) is.
#[inline(always)]
pub(crate) fn finish4(
    robot: &Robot,
    arm: FinishArm<'_>,
    theta: &[[f64; 32]; 6],
    det: &[L4; 8],
    pair_present: &[Mask<4>; 4],
    mut irregular: Mask<4>,
    out: &mut Group,
) {
    let FinishArm {
        links,
        polish_floor,
    } = arm;
    // Slot present per lane 4·slot + pose, and as a bit mask (all ones where present)
    // for the joint loop: selecting by bits there keeps it in vector registers (bools
    // are repacked for every joint).
    let mut present = [false; 32];
    let mut keep = [0u64; 32];
    for l in 0..32 {
        present[l] = pair_present[l / 8][l % 4];
        keep[l] = 0u64.wrapping_sub(u64::from(present[l]));
    }
    let nan = f64::NAN.to_bits();
    let scale = robot.scale();
    // The per-pose solver's bar without the input's rounding (which can only raise
    // it: a pose between the two goes to the per-pose solver, which keeps it).
    let polish_above = (POLISH_ABOVE * scale).max(polish_floor);
    let (limited, lower, upper) = (robot.limited(), robot.lower(), robot.upper());
    let mut in_limits = [true; 32];
    // Σ_j (q_j − q_j) per lane: 0 where every joint is finite, NaN otherwise.
    let mut not_finite = [0.0; 32];
    for j in 0..6 {
        let off = links[j].offset;
        let fast = off.abs() < 0.5 * WRAP_FAST_BELOW;
        let (t, q) = (&theta[j], &mut out.q[j]);
        if off == 0.0 {
            for l in 0..32 {
                q[l] = wrap_fix(t[l]);
            }
        } else if fast {
            for l in 0..32 {
                q[l] = wrap_fast(t[l] - off);
            }
        } else {
            for l in 0..32 {
                q[l] = wrap(t[l] - off);
            }
        }
        for l in 0..32 {
            // q − q: 0 for a finite q, NaN for ±∞ and NaN (a float test, not a no-op).
            #[allow(clippy::eq_op)]
            {
                not_finite[l] += q[l] - q[l];
            }
            // An empty slot holds NaN joints (as `SlotsMut::clear_slot`).
            q[l] = f64::from_bits((q[l].to_bits() & keep[l]) | (nan & !keep[l]));
        }
        if limited[j] {
            lanes_within_range(q, lower[j], upper[j], &mut in_limits);
        }
    }
    for slot in 0..8 {
        for p in 0..4 {
            let l = 4 * slot + p;
            let res = out.residual[slot][p];
            // An empty slot's residual is NaN (as `SlotsMut::clear_slot`).
            out.residual[slot][p] = if present[l] { res } else { f64::NAN };
            // Above `polish_above` the per-pose solver polishes (above ACCEPT·L
            // it also drops the slot): irregular.
            let finite = not_finite[l] == 0.0;
            irregular[p] |= present[l] & (!finite | (res > polish_above));
            let singular = det[slot][p].abs() < SINGULAR_DET;
            let f = flags::VALID
                | (u8::from(singular) * flags::SINGULAR)
                | (u8::from(in_limits[l]) * flags::IN_LIMITS);
            out.flags[p][slot] = u8::from(present[l]) * f;
        }
    }
    for p in 0..4 {
        out.status[p] = Status::of_slots(&out.flags[p]);
    }
    out.irregular = irregular;
}
