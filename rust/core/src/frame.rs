//! Rigid transforms `x ↦ R x + p`, stored as a rotation matrix and a translation.
//!
//! Poses cross the core boundary as row-major 4×4 homogeneous matrices (16 `f64`),
//! numpy's layout. nalgebra stores matrices column-major, so every conversion goes
//! through [`Frame::from_row_major`] and [`Frame::write_row_major`], which index
//! explicitly by (row, column).

use nalgebra::{Matrix3, Vector3};

/// A rigid transform: rotation `rot` (orthonormal, det +1) and translation `pos`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// Rotation matrix.
    pub rot: Matrix3<f64>,
    /// Translation, in the robot's length unit.
    pub pos: Vector3<f64>,
}

impl Default for Frame {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Frame {
    /// The identity transform.
    pub const IDENTITY: Frame = Frame {
        rot: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        pos: Vector3::new(0.0, 0.0, 0.0),
    };

    /// Builds a frame from a rotation and a translation.
    pub fn new(rot: Matrix3<f64>, pos: Vector3<f64>) -> Self {
        Self { rot, pos }
    }

    /// Reads the top three rows of a row-major 4×4 homogeneous matrix.
    /// The bottom row is not read; see [`check_homogeneous`] to validate it.
    pub fn from_row_major(m: &[f64; 16]) -> Self {
        Self {
            rot: Matrix3::new(m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10]),
            pos: Vector3::new(m[3], m[7], m[11]),
        }
    }

    /// Writes the frame as a row-major 4×4 homogeneous matrix.
    pub fn write_row_major(&self, out: &mut [f64; 16]) {
        let r = &self.rot;
        *out = [
            r[(0, 0)],
            r[(0, 1)],
            r[(0, 2)],
            self.pos[0],
            r[(1, 0)],
            r[(1, 1)],
            r[(1, 2)],
            self.pos[1],
            r[(2, 0)],
            r[(2, 1)],
            r[(2, 2)],
            self.pos[2],
            0.0,
            0.0,
            0.0,
            1.0,
        ];
    }

    /// The row-major 4×4 matrix of this frame.
    pub fn to_row_major(&self) -> [f64; 16] {
        let mut out = [0.0; 16];
        self.write_row_major(&mut out);
        out
    }

    /// Composition `self ∘ other` (apply `other` first).
    #[inline]
    pub fn compose(&self, other: &Frame) -> Frame {
        Frame {
            rot: self.rot * other.rot,
            pos: self.rot * other.pos + self.pos,
        }
    }

    /// The inverse transform.
    #[inline]
    pub fn inverse(&self) -> Frame {
        let rt = self.rot.transpose();
        Frame {
            rot: rt,
            pos: -(rt * self.pos),
        }
    }

    /// Rotation about x by `angle` radians.
    pub fn rot_x(angle: f64) -> Frame {
        let (s, c) = angle.sin_cos();
        Frame::new(
            Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c),
            Vector3::zeros(),
        )
    }

    /// Rotation about z by `angle` radians.
    pub fn rot_z(angle: f64) -> Frame {
        let (s, c) = angle.sin_cos();
        Frame::new(
            Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0),
            Vector3::zeros(),
        )
    }

    /// Translation by `(x, y, z)`.
    pub fn translation(x: f64, y: f64, z: f64) -> Frame {
        Frame::new(Matrix3::identity(), Vector3::new(x, y, z))
    }

    /// True when this is exactly the identity.
    pub fn is_identity(&self) -> bool {
        *self == Self::IDENTITY
    }
}

impl std::ops::Mul for Frame {
    type Output = Frame;
    fn mul(self, rhs: Frame) -> Frame {
        self.compose(&rhs)
    }
}

/// Why a 4×4 matrix is not a rigid homogeneous transform, or `None` when it is.
///
/// Checks finiteness, the bottom row `[0, 0, 0, 1]` (exactly up to `tol`), and that the
/// rotation block is orthonormal with determinant +1 (each entry of `RᵀR − I` and
/// `det R − 1` within `tol`).
pub fn check_homogeneous(m: &[f64; 16], tol: f64) -> Option<&'static str> {
    rigid_error(m, tol).err()
}

/// `max |RᵀR − I|` of a rigid homogeneous transform (row-major), or why the matrix is
/// not one within `tol` (see [`check_homogeneous`]).
#[inline(always)]
pub fn rigid_error(m: &[f64; 16], tol: f64) -> Result<f64, &'static str> {
    if !m.iter().fold(true, |ok, x| ok & x.is_finite()) {
        return Err("contains NaN or inf");
    }
    if m[12].abs() > tol || m[13].abs() > tol || m[14].abs() > tol || (m[15] - 1.0).abs() > tol {
        return Err("bottom row is not [0, 0, 0, 1]");
    }
    // Columns of R: c_k = (m[k], m[4 + k], m[8 + k]).
    let col = |k: usize| [m[k], m[4 + k], m[8 + k]];
    let (c0, c1, c2) = (col(0), col(1), col(2));
    let dot = |a: &[f64; 3], b: &[f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let err = (dot(&c0, &c0) - 1.0)
        .abs()
        .max((dot(&c1, &c1) - 1.0).abs())
        .max((dot(&c2, &c2) - 1.0).abs())
        .max(dot(&c0, &c1).abs())
        .max(dot(&c0, &c2).abs())
        .max(dot(&c1, &c2).abs());
    if err > tol {
        return Err("rotation block is not orthonormal");
    }
    let det = c0[0] * (c1[1] * c2[2] - c1[2] * c2[1]) - c0[1] * (c1[0] * c2[2] - c1[2] * c2[0])
        + c0[2] * (c1[0] * c2[1] - c1[1] * c2[0]);
    if (det - 1.0).abs() > tol {
        return Err("rotation block has determinant -1 (a reflection)");
    }
    Ok(err)
}

/// How a polar Newton step forms `R⁻ᵀ` (see [`polar_orthonormalize`]); the two differ
/// in their arithmetic, so each caller keeps its own for bit identity.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum InverseTranspose {
    /// nalgebra's `try_inverse`, transposed; a step fails where it finds no inverse.
    TryInverse,
    /// `cof(R) / det R`, the cofactor columns being cross products of the columns; a
    /// step fails where `|det R| < 0.5` (far from a rotation).
    Cofactor,
}

/// The nearest rotation to a nearly orthonormal `r`, by `steps` Newton steps of the
/// polar decomposition `R ← (R + R⁻ᵀ) / 2` (quadratic convergence: an error e becomes
/// about e²/2), `R⁻ᵀ` formed as `how` says; `None` when a step fails.
#[inline(always)]
pub(crate) fn polar_orthonormalize(
    r: &Matrix3<f64>,
    steps: usize,
    how: InverseTranspose,
) -> Option<Matrix3<f64>> {
    let mut m = *r;
    for _ in 0..steps {
        let inv_t = match how {
            InverseTranspose::TryInverse => m.try_inverse()?.transpose(),
            InverseTranspose::Cofactor => {
                let (c0, c1, c2) = (m.column(0), m.column(1), m.column(2));
                let det = c0.dot(&c1.cross(&c2));
                if det.abs() < 0.5 {
                    return None;
                }
                Matrix3::from_columns(&[c1.cross(&c2), c2.cross(&c0), c0.cross(&c1)]) / det
            }
        };
        m = (m + inv_t) * 0.5;
    }
    Some(m)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn row_major_round_trip_keeps_translation_in_last_column() {
        let m = [
            0.0, -1.0, 0.0, 1.0, 1.0, 0.0, 0.0, 2.0, 0.0, 0.0, 1.0, 3.0, 0.0, 0.0, 0.0, 1.0,
        ];
        let f = Frame::from_row_major(&m);
        assert_eq!(f.pos, Vector3::new(1.0, 2.0, 3.0));
        assert_eq!(f.rot[(0, 1)], -1.0);
        assert_eq!(f.rot[(1, 0)], 1.0);
        assert_eq!(f.to_row_major(), m);
    }

    #[test]
    fn inverse_composes_to_identity() {
        let f = Frame::rot_x(0.3) * Frame::translation(1.0, -2.0, 0.5) * Frame::rot_z(-1.1);
        let g = f * f.inverse();
        assert!((g.rot - Matrix3::identity()).abs().max() < 1e-15);
        assert!(g.pos.abs().max() < 1e-15);
    }

    #[test]
    fn check_homogeneous_rejects_bad_matrices() {
        let good = Frame::rot_z(0.4).to_row_major();
        assert_eq!(check_homogeneous(&good, 1e-9), None);
        let mut bad = good;
        bad[15] = 2.0;
        assert!(check_homogeneous(&bad, 1e-9).is_some());
        let mut scaled = good;
        scaled[0] *= 1.01;
        assert!(check_homogeneous(&scaled, 1e-9).is_some());
        let mut refl = Frame::IDENTITY.to_row_major();
        refl[10] = -1.0;
        assert_eq!(
            check_homogeneous(&refl, 1e-9),
            Some("rotation block has determinant -1 (a reflection)")
        );
        let mut nan = good;
        nan[3] = f64::NAN;
        assert!(check_homogeneous(&nan, 1e-9).is_some());
    }
}
