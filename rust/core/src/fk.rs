//! Forward kinematics and the geometric Jacobian of one joint vector.

use crate::frame::Frame;
use crate::robot::{Joints, Link, Robot};
use crate::simd::{avx2_dispatch, Lanes, Vec3Lanes};
use crate::trig::sin_cos_lanes;
use nalgebra::{Matrix3, Matrix6, Vector3};

/// Applies one modified-DH link `RotX(α) TransX(a) RotZ(θ) TransZ(d)` to the frame
/// with rotation columns `c` and origin `p`, in place. Afterwards `c[2]` is the joint
/// axis and `p` a point on it.
#[inline(always)]
fn apply_link(c: &mut [Vector3<f64>; 3], p: &mut Vector3<f64>, link: &Link, theta: f64) {
    let (s, co) = crate::trig::sin_cos(theta);
    apply_link_cs(c, p, link, co, s);
}

/// [`apply_link`] with `cos θ`, `sin θ` given.
#[inline(always)]
pub(crate) fn apply_link_cs(
    c: &mut [Vector3<f64>; 3],
    p: &mut Vector3<f64>,
    link: &Link,
    co: f64,
    s: f64,
) {
    // RotX(α): columns 1 and 2 mix.
    let c1 = c[1] * link.ca + c[2] * link.sa;
    let c2 = c[2] * link.ca - c[1] * link.sa;
    // TransX(a): along column 0, which RotX leaves alone.
    *p += c[0] * link.a;
    // RotZ(θ): columns 0 and 1 mix.
    let c0 = c[0] * co + c1 * s;
    let c1 = c1 * co - c[0] * s;
    // TransZ(d).
    *p += c2 * link.d;
    *c = [c0, c1, c2];
}

/// One row `r` of [`apply_link_cs`] on plain numbers: the row's entries `(c0, c1, c2)`
/// of the three rotation columns and `p` of the origin, in, and the new ones out, with
/// the same operations in the same order (the lane kernels' link step).
#[inline(always)]
pub(crate) fn link_row(link: &Link, row: [f64; 4], co: f64, s: f64) -> [f64; 4] {
    let [c0, c1x, c2x, pr] = link_row_twist(link, row);
    let [n0, n1] = link_row_turn(c0, c1x, co, s);
    [n0, n1, c2x, pr]
}

/// The part of [`link_row`] that does not depend on θ (`RotX(α) TransX(a) TransZ(d)`,
/// TransZ commuting with RotZ): the row's entries `(c0, c1', c2', p')` of column 0,
/// the twisted columns 1 and 2, and the new origin. Candidates that share a frame
/// and differ in θ share it.
#[inline(always)]
pub(crate) fn link_row_twist(link: &Link, [c0, c1, c2, p]: [f64; 4]) -> [f64; 4] {
    let c1x = c1 * link.ca + c2 * link.sa;
    let c2x = c2 * link.ca - c1 * link.sa;
    let mut pr = p + c0 * link.a;
    pr += c2x * link.d;
    [c0, c1x, c2x, pr]
}

/// The rest of [`link_row`]: `RotZ(θ)` mixing column 0 and the twisted column 1.
#[inline(always)]
pub(crate) fn link_row_turn(c0: f64, c1x: f64, co: f64, s: f64) -> [f64; 2] {
    [c0 * co + c1x * s, c1x * co - c0 * s]
}

#[inline(always)]
fn start(robot: &Robot) -> ([Vector3<f64>; 3], Vector3<f64>) {
    let b = robot.base();
    (
        [
            b.rot.column(0).into_owned(),
            b.rot.column(1).into_owned(),
            b.rot.column(2).into_owned(),
        ],
        b.pos,
    )
}

#[inline(always)]
fn finish(robot: &Robot, c: &[Vector3<f64>; 3], p: Vector3<f64>) -> Frame {
    let f = Frame::new(Matrix3::from_columns(c), p);
    if robot.tool_is_identity() {
        f
    } else {
        f.compose(robot.tool())
    }
}

/// Pose of the tool in the world frame: `base · A_1(q_1) ⋯ A_6(q_6) · tool`.
///
/// ```
/// use sixr_core::{fk::forward, models, Robot};
/// let robot = Robot::new(models::seed()).unwrap();
/// let deg = std::f64::consts::PI / 180.0;
/// let t = forward(&robot, &[0.0, 0.0, 30.0 * deg, 30.0 * deg, 30.0 * deg, 0.0]);
/// assert!((t.pos[0] - -404.2436).abs() < 1e-4); // the paper's printed matrix
/// ```
#[inline]
pub fn forward(robot: &Robot, q: &Joints) -> Frame {
    let (mut c, mut p) = start(robot);
    for (link, qi) in robot.links().iter().zip(q) {
        apply_link(&mut c, &mut p, link, qi + link.offset);
    }
    finish(robot, &c, p)
}

/// Poses per block of the lane-wise batch kernel [`forward_rows`] (8 measured best
/// on SSE2 and AVX2: fewer lanes spill less but amortise less).
pub const LANES: usize = 8;

/// FK of [`LANES`] joint vectors at once, structure-of-arrays, writing row-major 4×4
/// poses. The same operations in the same order as [`forward`], so results are
/// bit-identical to it; each inner loop runs over lanes and vectorises.
#[inline(always)]
fn forward_lanes(robot: &Robot, q: &[f64], out: &mut [f64]) {
    let b = robot.base();
    // c[k][r][l]: row r of rotation column k, lane l.
    let mut c: [Vec3Lanes<LANES>; 3] = [[[0.0; LANES]; 3]; 3];
    let mut p: Vec3Lanes<LANES> = [[0.0; LANES]; 3];
    for r in 0..3 {
        for k in 0..3 {
            c[k][r] = [b.rot[(r, k)]; LANES];
        }
        p[r] = [b.pos[r]; LANES];
    }
    for (j, link) in robot.links().iter().enumerate() {
        let mut th: Lanes<LANES> = [0.0; LANES];
        for (l, t) in th.iter_mut().enumerate() {
            *t = q[6 * l + j] + link.offset;
        }
        let (s, co) = sin_cos_lanes(&th);
        for r in 0..3 {
            for l in 0..LANES {
                let row = [c[0][r][l], c[1][r][l], c[2][r][l], p[r][l]];
                let [n0, n1, n2, pr] = link_row(link, row, co[l], s[l]);
                p[r][l] = pr;
                c[0][r][l] = n0;
                c[1][r][l] = n1;
                c[2][r][l] = n2;
            }
        }
    }
    if !robot.tool_is_identity() {
        // (R, p) ∘ (Rt, pt) = (R·Rt, R·pt + p), as nalgebra computes it in `compose`.
        let t = robot.tool();
        let mut cn = [[[0.0; LANES]; 3]; 3];
        for r in 0..3 {
            for l in 0..LANES {
                for k in 0..3 {
                    cn[k][r][l] = c[0][r][l] * t.rot[(0, k)]
                        + c[1][r][l] * t.rot[(1, k)]
                        + c[2][r][l] * t.rot[(2, k)];
                }
                p[r][l] += c[0][r][l] * t.pos[0] + c[1][r][l] * t.pos[1] + c[2][r][l] * t.pos[2];
            }
        }
        c = cn;
    }
    for (l, o) in out.chunks_exact_mut(16).enumerate() {
        for r in 0..3 {
            o[4 * r] = c[0][r][l];
            o[4 * r + 1] = c[1][r][l];
            o[4 * r + 2] = c[2][r][l];
            o[4 * r + 3] = p[r][l];
        }
        o[12..16].copy_from_slice(&[0.0, 0.0, 0.0, 1.0]);
    }
}

avx2_dispatch!(
    /// FK of consecutive rows: `q` holds N×6 joint values, `out` N×16 row-major
    /// poses (lengths are the caller's contract). Blocks of [`LANES`] rows run
    /// lane-wise. Returns the index of the first row with a non-finite joint value,
    /// if any: the rows before its block are written, it and later ones are not (each
    /// block is checked just before it is computed, while it is in the L1 cache,
    /// instead of in a pass of its own over the input).
    ///
    /// On x86-64 CPUs with AVX2 the same code runs compiled for AVX2 (wider vectors,
    /// no FMA contraction), so results are bit-identical on every CPU.
    pub fn forward_rows[](robot: &Robot, q: &[f64], out: &mut [f64]) -> Option<usize>
        = forward_rows_generic
);

/// True when every value of `x` is finite (branch-free, so it vectorises).
#[inline(always)]
pub(crate) fn all_finite(x: &[f64]) -> bool {
    x.iter().fold(true, |ok, v| ok & v.is_finite())
}

#[inline(always)]
fn forward_rows_generic(robot: &Robot, q: &[f64], out: &mut [f64]) -> Option<usize> {
    let mut qb = q.chunks_exact(6 * LANES);
    let mut ob = out.chunks_exact_mut(16 * LANES);
    for (b, (qi, oi)) in (&mut qb).zip(&mut ob).enumerate() {
        if !all_finite(qi) {
            let k = qi.chunks_exact(6).position(|r| !all_finite(r)).unwrap_or(0);
            return Some(b * LANES + k);
        }
        forward_lanes(robot, qi, oi);
    }
    let first = q.len() / (6 * LANES) * LANES;
    for (i, (qi, oi)) in qb
        .remainder()
        .chunks_exact(6)
        .zip(ob.into_remainder().chunks_exact_mut(16))
        .enumerate()
    {
        if !all_finite(qi) {
            return Some(first + i);
        }
        let mut j = [0.0; 6];
        j.copy_from_slice(qi);
        let mut m = [0.0; 16];
        forward(robot, &j).write_row_major(&mut m);
        oi.copy_from_slice(&m);
    }
    None
}

/// Frames of all links: `frames[i]` is the world pose of frame i+1 (after joint i+1),
/// `frames[6]` the tool.
pub fn forward_all(robot: &Robot, q: &Joints) -> [Frame; 7] {
    let (mut c, mut p) = start(robot);
    let mut out = [Frame::IDENTITY; 7];
    for (i, (link, qi)) in robot.links().iter().zip(q).enumerate() {
        apply_link(&mut c, &mut p, link, qi + link.offset);
        out[i] = Frame::new(Matrix3::from_columns(&c), p);
    }
    out[6] = finish(robot, &c, p);
    out
}

/// Tool pose and geometric Jacobian in the world frame.
///
/// Row order of the Jacobian: linear velocity of the tool point (rows 0–2, length
/// unit per radian), then angular velocity (rows 3–5, rad/rad); column j is joint j.
/// Column j is `[z_j × (p_tool − o_j); z_j]` with `z_j` the joint axis and `o_j` a point on it.
pub fn forward_with_jacobian(robot: &Robot, q: &Joints) -> (Frame, Matrix6<f64>) {
    let (mut c, mut p) = start(robot);
    let mut axes = [Vector3::zeros(); 6];
    let mut origins = [Vector3::zeros(); 6];
    for (i, (link, qi)) in robot.links().iter().zip(q).enumerate() {
        apply_link(&mut c, &mut p, link, qi + link.offset);
        // The joint axis is the z column (unchanged by RotZ); the origin after TransZ
        // is still on that axis.
        axes[i] = c[2];
        origins[i] = p;
    }
    let tool = finish(robot, &c, p);
    let mut j = Matrix6::zeros();
    for i in 0..6 {
        let lin = axes[i].cross(&(tool.pos - origins[i]));
        j.fixed_view_mut::<3, 1>(0, i).copy_from(&lin);
        j.fixed_view_mut::<3, 1>(3, i).copy_from(&axes[i]);
    }
    (tool, j)
}

/// The geometric Jacobian alone; see [`forward_with_jacobian`] for its layout.
pub fn jacobian(robot: &Robot, q: &Joints) -> Matrix6<f64> {
    forward_with_jacobian(robot, q).1
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    #[test]
    fn seed_reproduces_paper_matrix() {
        let r = Robot::new(models::seed()).unwrap();
        let d = std::f64::consts::PI / 180.0;
        let t = forward(&r, &[0.0, 0.0, 30.0 * d, 30.0 * d, 30.0 * d, 0.0]).to_row_major();
        #[rustfmt::skip]
        let paper = [
            0.3995, -0.4330, -0.8080, -404.2436,
            0.8080, -0.2500, 0.5335, 699.6833,
            -0.4330, -0.8660, 0.2500, 436.5000,
        ];
        for (k, v) in paper.iter().enumerate() {
            assert!(close(t[k], *v, 5e-5), "entry {k}: {} vs paper {v}", t[k]);
        }
    }

    #[test]
    fn builtin_home_poses_match_published_values() {
        let cases: [(crate::robot::RobotSpec, [f64; 3]); 3] = [
            (models::puma560(), [0.4521, -0.15005, 0.4318]),
            (models::ur5(), [-0.81725, -0.19145, -0.005491]),
            (models::irb2400(), [0.940, 0.0, 1.455]),
        ];
        for (spec, want) in cases {
            let name = spec.name.clone();
            let t = forward(&Robot::new(spec).unwrap(), &[0.0; 6]);
            for k in 0..3 {
                assert!(
                    close(t.pos[k], want[k], 5e-5),
                    "{name}: {:?} vs {want:?}",
                    t.pos
                );
            }
        }
    }

    #[test]
    fn lane_kernel_is_bit_identical_to_scalar() {
        let mut spec = models::puma560();
        spec.base = Frame::rot_x(0.3) * Frame::translation(0.1, -0.2, 0.3);
        spec.tool = Frame::rot_z(-0.7) * Frame::translation(0.0, 0.05, 0.12);
        for robot in [
            Robot::new(spec).unwrap(),
            Robot::new(models::seed()).unwrap(),
        ] {
            let n = 4 * LANES + 3;
            let q: Vec<f64> = (0..n * 6).map(|k| (k as f64 * 0.731).sin() * 4.0).collect();
            let mut out = vec![0.0; n * 16];
            assert_eq!(forward_rows(&robot, &q, &mut out), None);
            let mut generic = vec![0.0; n * 16];
            assert_eq!(forward_rows_generic(&robot, &q, &mut generic), None);
            assert_eq!(out, generic, "dispatched and portable kernels differ");
            for i in 0..n {
                let mut j = [0.0; 6];
                j.copy_from_slice(&q[6 * i..6 * i + 6]);
                assert_eq!(
                    &out[16 * i..16 * i + 16],
                    &forward(&robot, &j).to_row_major()[..]
                );
            }
        }
    }

    #[test]
    fn first_non_finite_row_is_reported_in_blocks_and_the_remainder() {
        let robot = Robot::new(models::seed()).unwrap();
        let n = 3 * LANES + 5;
        for (bad, also) in [
            (0, n - 1),
            (LANES + 3, LANES + 6),
            (3 * LANES + 2, 3 * LANES + 4),
        ] {
            for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                let mut q = vec![0.25; n * 6];
                q[6 * bad + 5] = v;
                q[6 * also] = f64::NAN;
                let mut out = vec![0.0; n * 16];
                assert_eq!(forward_rows(&robot, &q, &mut out), Some(bad));
                assert_eq!(forward_rows_generic(&robot, &q, &mut out), Some(bad));
            }
        }
    }

    #[test]
    fn forward_all_ends_with_forward() {
        let r = Robot::new(models::puma560()).unwrap();
        let q = [0.1, -0.7, 1.3, 2.0, -0.4, 0.9];
        let all = forward_all(&r, &q);
        let t = forward(&r, &q);
        assert!((all[6].pos - t.pos).abs().max() < 1e-15);
        assert!((all[6].rot - t.rot).abs().max() < 1e-15);
    }
}
