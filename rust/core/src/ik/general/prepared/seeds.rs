//! Start points of the special-arm routes of [`Prepared`]: the closed-form solutions
//! of a special arm, of a nearly special arm's snapped arm, and perturb-and-track's
//! candidates.

use super::Prepared;
use crate::frame::Frame;
use crate::ik::closed::ClosedForms;
use crate::ik::general::fallback;
use crate::ik::general::found::Candidates;
use crate::ik::pose::flange_target;
use crate::ik::solutions::IkOptions;
use crate::robot::Joints;

impl Prepared<'_> {
    /// Seeds for a nearly special arm (calibrated industrial arm) that has no closed
    /// form itself: the closed-form solutions of its "snapped" arm (lengths below
    /// [`SNAP`](crate::ik::general::SNAP)·L set to zero, twists within [`SNAP`](crate::ik::general::SNAP) of 0 or π set to it; built once
    /// with the robot) for the same flange pose. Each nonsingular solution of the
    /// snapped arm continues to one of the true arm, and the polish (Newton with line
    /// search) follows it, also near singular poses where perturb-and-track cannot.
    pub fn snapped_seeds(&self, target: &Frame, out: &mut Candidates) {
        self.snapped_seeds_with(target, None, &IkOptions::default(), out);
    }

    /// [`Prepared::snapped_seeds`] with the reference and options of the call.
    pub(super) fn snapped_seeds_with(
        &self,
        target: &Frame,
        q_ref: Option<&Joints>,
        opts: &IkOptions,
        out: &mut Candidates,
    ) {
        if let Some(snapped) = &self.g.snapped {
            let flange = flange_target(self.robot, target);
            snapped
                .closed
                .for_each_solution(&snapped.robot, &flange, q_ref, opts, |q| out.push(*q));
        }
    }

    /// Seeds from the closed-form solvers that apply to a special arm. Perturb-and-
    /// track cannot follow solutions through a near-singular pose (the perturbed
    /// arm's close real pairs turn complex, and every solution moves by ~ε/σ_min), so
    /// special arms that have a closed form also start from its solutions; the
    /// fallback's candidates are kept as well, and all go through the same polish.
    /// With the call's `q_ref` (the closed forms' representatives on a continuum are
    /// then the reference's values) and options (in approximate mode, the closed
    /// forms' approximations are seeds too).
    pub(super) fn closed_form_seeds(
        &self,
        target: &Frame,
        q_ref: Option<&Joints>,
        opts: &IkOptions,
        out: &mut Candidates,
    ) {
        if let Some(closed) = self.closed {
            closed.for_each_solution(self.robot, target, q_ref, opts, |q| out.push(*q));
        }
    }

    /// The seeds of a special arm (those of [`Prepared::closed_form_seeds`], or of the
    /// snapped arm), with the reference and options of the call.
    pub(super) fn special_seeds(
        &self,
        target: &Frame,
        q_ref: Option<&Joints>,
        opts: &IkOptions,
        out: &mut Candidates,
    ) {
        if self.closed.is_some_and(ClosedForms::any) {
            self.closed_form_seeds(target, q_ref, opts, out);
        } else {
            self.snapped_seeds_with(target, q_ref, opts, out);
        }
    }

    /// The perturb-and-track candidates of the fallback (`fallback`; unpolished on
    /// the true arm), for benches and cross-checks.
    pub fn fallback_candidates(&self, target: &Frame, out: &mut Candidates) {
        fallback::candidates(self.robot, target, self.method, out);
    }
}
