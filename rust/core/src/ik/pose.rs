//! Reading input poses: validation of a row-major 4×4 row, re-orthonormalisation of
//! its rotation, and the flange pose (base and tool removed) that the solvers work on.

use crate::frame::{polar_orthonormalize, rigid_error, Frame, InverseTranspose};
use crate::ik::solutions::SlotsMut;
use crate::robot::Robot;

/// Tolerance on input poses: the rotation block must be orthonormal within this.
pub const POSE_TOLERANCE: f64 = 1e-6;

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
    let r = polar_orthonormalize(&f.rot, steps, InverseTranspose::Cofactor)?;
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

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix3;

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
