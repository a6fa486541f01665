//! Completing a solution set of [`Prepared`] where the pipeline's candidates can
//! miss solutions: along the valleys of an arm with a nearly singular pencil, and
//! from the snapped arm's images (with the curve walks) on a nearly special arm's
//! fallback route.

use super::Prepared;
use crate::frame::Frame;
use crate::ik::general::accept::Accept;
use crate::ik::general::arm::Snapped;
use crate::ik::general::curve;
use crate::ik::general::found::{Candidates, Found, Path};
use crate::ik::general::near;
use crate::ik::pose::flange_target;
use crate::ik::solutions::IkOptions;

impl<'r> Prepared<'r> {
    /// The direct route's solution set `found` of an arm with a nearly singular
    /// pencil (ρ < [`RHO_QZ`](crate::ik::general::RHO_QZ)), completed along the valleys through its solutions
    /// with `σ_min(J̃) <` [`VALLEY_SIGMA`](curve::VALLEY_SIGMA) ([`curve::walk_valleys`]):
    /// next to a continuum of the special arm nearby (the calibrated UR5 with DH
    /// errors 1e-4, ρ = 2.2e-6, 4.3e-5 rad from θ5 = π) the pencil's roots there are
    /// ill-conditioned and its candidates on the valley converge to one root of it
    /// (0.22 rad from q's, `σ_min(J̃(q))` = 1.75e-11), so the others are its roots
    /// along the valley.
    pub(super) fn with_valleys(
        &self,
        target: &Frame,
        mut found: Found,
        stage4: &Accept<'r>,
    ) -> Found {
        if !(0..found.n).any(|k| found.smin[k] < curve::VALLEY_SIGMA) {
            return found;
        }
        let mut visited = curve::Walked::default();
        let mut cands = Candidates::default();
        curve::walk_valleys(self.robot, target, &found, &mut visited, &mut cands);
        if cands.n == 0 {
            return found;
        }
        let extra = stage4.accept(target, &cands, Path::Direct, true);
        if found.add_new(self.robot, target, &extra) > 0 {
            found.merge_blobs(self.robot, target);
        }
        found
    }

    /// The fallback route's solution set `found` of a nearly special arm whose
    /// certificate failed, completed from the snapped arm's images of its solutions
    /// ([`near::images`]; with no solution, of the snapped arm's nearest
    /// configurations): the images through the acceptance (an image near a pair
    /// Newton cannot split stalls, and the twin search starts from it), the new
    /// solutions added (those of `found` are kept as they are), then once more from
    /// the images of the new ones.
    pub(super) fn with_images(
        &self,
        target: &Frame,
        snapped: &Snapped,
        mut found: Found,
        stage4: &Accept<'r>,
    ) -> Found {
        let mut cands = Candidates::default();
        // Points of the nearly free curves already walked (`curve`).
        let mut visited = curve::Walked::default();
        if found.n > 0 {
            let sols = &found.q[..found.n];
            near::images(snapped, sols, sols, &mut cands);
            curve::walk_weak(self.robot, target, &found, 0, &mut visited, &mut cands);
        } else {
            // Nothing found (the snapped arm misses the pose, and perturb-and-track
            // lost every near-singular solution): the snapped arm's nearest
            // configurations (at its fold; they can all lie on one branch) and
            // their images on every branch.
            let approx = IkOptions {
                approximate: true,
                ..IkOptions::default()
            };
            let flange = flange_target(self.robot, target);
            let mut start = Candidates::default();
            snapped
                .closed
                .for_each_solution(&snapped.robot, &flange, None, &approx, |q| start.push(*q));
            for q in &start.q[..start.n] {
                cands.push(*q);
            }
            near::images(snapped, &start.q[..start.n], &[], &mut cands);
        }
        // From the images too: the elbow partner of a point of a curve lies on its
        // other branch (the other θ3 of the same free-joint values), which the walk
        // along the first cannot reach.
        let starts = cands;
        curve::walk_from_candidates(self.robot, target, &mut visited, &mut cands);
        // Two rounds: the images of the first round's new solutions are the second's.
        for _ in 0..2 {
            if cands.n == 0 {
                break;
            }
            let extra = stage4.accept(target, &cands, Path::Fallback, true);
            let n0 = found.n;
            if found.add_new(self.robot, target, &extra) == 0 {
                break;
            }
            let mut added = Candidates::default();
            for q in &found.q[n0..found.n] {
                added.push(*q);
            }
            found.merge_blobs(self.robot, target);
            cands = Candidates::default();
            near::images(
                snapped,
                &added.q[..added.n],
                &found.q[..found.n],
                &mut cands,
            );
            curve::walk_weak(self.robot, target, &found, n0, &mut visited, &mut cands);
            curve::walk_from_candidates(self.robot, target, &mut visited, &mut cands);
        }
        if found.n == 0 && starts.n > 0 {
            // Still nothing: the walks once more from the same start points with
            // relaxed gates (`curve::walk_relaxed`), never UNREACHABLE for a pose
            // whose near-solutions lie on a shallow valley.
            let mut again = starts;
            curve::walk_relaxed(self.robot, target, &mut again);
            let extra = stage4.accept(target, &again, Path::Fallback, true);
            if found.add_new(self.robot, target, &extra) > 0 {
                found.merge_blobs(self.robot, target);
                // One round as above from what it found: their images and the
                // curves through them (with the ordinary gates).
                let mut cands = Candidates::default();
                near::images(
                    snapped,
                    &found.q[..found.n],
                    &found.q[..found.n],
                    &mut cands,
                );
                curve::walk_weak(self.robot, target, &found, 0, &mut visited, &mut cands);
                curve::walk_from_candidates(self.robot, target, &mut visited, &mut cands);
                let extra = stage4.accept(target, &cands, Path::Fallback, true);
                if found.add_new(self.robot, target, &extra) > 0 {
                    found.merge_blobs(self.robot, target);
                }
            }
        }
        found
    }
}
