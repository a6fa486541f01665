//! Checking 8 IK candidates at once: the FK chain and residual of each candidate,
//! lane by lane (lane = slot), shared by the closed-form solvers. The loops run over
//! lanes and vectorise; the solvers dispatch their whole solve to an AVX2 build.

use crate::fk::{link_row, link_row_turn, link_row_twist};
use crate::frame::Frame;
use crate::ik::polish::{error_residual, pose_error};
use crate::robot::{Link, Robot};
use crate::simd::{Vec3Lanes, L8};
use nalgebra::{Matrix3, Vector3};

/// World frames of 8 candidates: the tool frame (`cols[k]` = rotation column k, `p`
/// origin), and each joint's axis `z[j]` and a point `o[j]` on it (the origin of
/// frame j+1).
#[derive(Debug, Clone, Copy)]
pub(crate) struct LaneChain<'a> {
    pub cols: [Vec3Lanes<8>; 3],
    pub p: Vec3Lanes<8>,
    pub z: &'a [Vec3Lanes<8>; 6],
    pub o: &'a [Vec3Lanes<8>; 6],
}

impl LaneChain<'_> {
    /// Joint `j`'s axis in lane `l`.
    #[inline(always)]
    pub(crate) fn axis(&self, j: usize, l: usize) -> [f64; 3] {
        [self.z[j][0][l], self.z[j][1][l], self.z[j][2][l]]
    }
    /// The point of joint `j` in lane `l`.
    #[inline(always)]
    pub(crate) fn point(&self, j: usize, l: usize) -> [f64; 3] {
        [self.o[j][0][l], self.o[j][1][l], self.o[j][2][l]]
    }
}

/// Rotation columns (`cols[k][row][lane]`) and origins (`p[row][lane]`) of N frames.
pub(crate) type Frames<const N: usize> = ([[[f64; N]; 3]; 3], [[f64; N]; 3]);

/// The base frame in every one of N lanes.
#[inline(always)]
pub(crate) fn base_frames<const N: usize>(robot: &Robot) -> Frames<N> {
    let b = robot.base();
    let mut cols = [[[0.0; N]; 3]; 3];
    let mut p = [[0.0; N]; 3];
    for r in 0..3 {
        for k in 0..3 {
            cols[k][r] = [b.rot[(r, k)]; N];
        }
        p[r] = [b.pos[r]; N];
    }
    (cols, p)
}

/// Appends joint `link` at angles `(c, s)` (per lane) to N frames: the operations of
/// `fk::forward`, in its order.
#[inline(always)]
pub(crate) fn step<const N: usize>(f: &mut Frames<N>, link: &Link, c: &[f64; N], s: &[f64; N]) {
    let (cols, p) = f;
    for r in 0..3 {
        for l in 0..N {
            let row = [cols[0][r][l], cols[1][r][l], cols[2][r][l], p[r][l]];
            [cols[0][r][l], cols[1][r][l], cols[2][r][l], p[r][l]] =
                link_row(link, row, c[l], s[l]);
        }
    }
}

/// [`step`] into new frames: `src` followed by joint `link` at `(c, s)`. Reading
/// `src` in place instead of copying it first: a copy of frames whose parts the
/// compiler holds in half-width registers is stored in halves and then reloaded at
/// full width, which stalls store forwarding (measured on the four-pose kernels).
#[inline(always)]
pub(crate) fn stepped<const N: usize>(
    src: &Frames<N>,
    link: &Link,
    c: &[f64; N],
    s: &[f64; N],
) -> Frames<N> {
    let (cols, p) = src;
    let mut out: Frames<N> = ([[[0.0; N]; 3]; 3], [[0.0; N]; 3]);
    for r in 0..3 {
        for l in 0..N {
            let row = [cols[0][r][l], cols[1][r][l], cols[2][r][l], p[r][l]];
            [out.0[0][r][l], out.0[1][r][l], out.0[2][r][l], out.1[r][l]] =
                link_row(link, row, c[l], s[l]);
        }
    }
    out
}

/// The origins of [`stepped`]`(src, link, ·)`, which do not depend on θ (the
/// operations of `fk::link_row_twist`, bit for bit).
#[inline(always)]
pub(crate) fn stepped_origin<const N: usize>(src: &Frames<N>, link: &Link) -> [[f64; N]; 3] {
    let (cols, p) = src;
    let mut out = [[0.0; N]; 3];
    for r in 0..3 {
        for l in 0..N {
            let row = [cols[0][r][l], cols[1][r][l], cols[2][r][l], p[r][l]];
            out[r][l] = link_row_twist(link, row)[3];
        }
    }
    out
}

/// The θ-independent part of [`stepped`] (see `fk::link_row_twist`): frames whose
/// column 0 is `src`'s, columns 1 and 2 twisted, and the new origins; [`turned`]
/// completes them for any θ, so that candidates sharing `src` share this part
/// (reading `src` in place, as [`stepped`]).
#[inline(always)]
pub(crate) fn twisted<const N: usize>(src: &Frames<N>, link: &Link) -> Frames<N> {
    let (cols, p) = src;
    let mut out: Frames<N> = ([[[0.0; N]; 3]; 3], [[0.0; N]; 3]);
    for r in 0..3 {
        for l in 0..N {
            let row = [cols[0][r][l], cols[1][r][l], cols[2][r][l], p[r][l]];
            [out.0[0][r][l], out.0[1][r][l], out.0[2][r][l], out.1[r][l]] =
                link_row_twist(link, row);
        }
    }
    out
}

/// [`stepped`] from its [`twisted`] part `tw` at angles `(c, s)`: equal to it bit for
/// bit (the operations of `fk::link_row`).
#[inline(always)]
pub(crate) fn turned<const N: usize>(tw: &Frames<N>, c: &[f64; N], s: &[f64; N]) -> Frames<N> {
    let (cols, p) = tw;
    let mut out: Frames<N> = ([[[0.0; N]; 3]; 3], [[0.0; N]; 3]);
    for r in 0..3 {
        for l in 0..N {
            [out.0[0][r][l], out.0[1][r][l]] =
                link_row_turn(cols[0][r][l], cols[1][r][l], c[l], s[l]);
        }
        out.0[2][r] = cols[2][r];
        out.1[r] = p[r];
    }
    out
}

/// `base · A_1 ⋯ A_6 · tool` of 8 joint configurations given as cos/sin per joint and
/// lane (`cth[j][lane]`), the same operations in the same order as `fk::forward`.
/// The joint axes and points go to the caller's `z` and `o` (moving 2.3 kB of
/// them out in a returned value cost a copy).
#[inline(always)]
pub(crate) fn chain<'a>(
    robot: &Robot,
    links: &[Link; 6],
    cth: &[L8; 6],
    sth: &[L8; 6],
    z: &'a mut [Vec3Lanes<8>; 6],
    o: &'a mut [Vec3Lanes<8>; 6],
) -> LaneChain<'a> {
    chain_from(robot, links, 0, base_frames(robot), cth, sth, z, o)
}

/// [`chain`] from joint `first` on, given the frames of joint `first − 1` (and its
/// `z[..first]`, `o[..first]` already filled).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn chain_from<'a>(
    robot: &Robot,
    links: &[Link; 6],
    first: usize,
    mut f: Frames<8>,
    cth: &[L8; 6],
    sth: &[L8; 6],
    z: &'a mut [Vec3Lanes<8>; 6],
    o: &'a mut [Vec3Lanes<8>; 6],
) -> LaneChain<'a> {
    for j in first..6 {
        step(&mut f, &links[j], &cth[j], &sth[j]);
        z[j] = f.0[2];
        o[j] = f.1;
    }
    with_tool(robot, &mut f);
    LaneChain {
        cols: f.0,
        p: f.1,
        z,
        o,
    }
}

/// The tool frames of [`chain_from`] without the joint axes and points, in place.
#[inline(always)]
pub(crate) fn tool_frames_from<const N: usize>(
    robot: &Robot,
    links: &[Link; 6],
    first: usize,
    f: &mut Frames<N>,
    cth: &[[f64; N]; 6],
    sth: &[[f64; N]; 6],
) {
    for j in first..6 {
        step(f, &links[j], &cth[j], &sth[j]);
    }
    with_tool(robot, f);
}

/// Composes flange frames with the robot's tool, in place: `(R, p) ∘ (Rt, pt) =
/// (R·Rt, R·pt + p)`, as `Frame::compose` computes it.
#[inline(always)]
pub(crate) fn with_tool<const N: usize>(robot: &Robot, f: &mut Frames<N>) {
    if robot.tool_is_identity() {
        return;
    }
    let (cols, p) = f;
    let t = robot.tool();
    let mut cn = [[[0.0; N]; 3]; 3];
    for r in 0..3 {
        for l in 0..N {
            for k in 0..3 {
                cn[k][r][l] = cols[0][r][l] * t.rot[(0, k)]
                    + cols[1][r][l] * t.rot[(1, k)]
                    + cols[2][r][l] * t.rot[(2, k)];
            }
            p[r][l] +=
                cols[0][r][l] * t.pos[0] + cols[1][r][l] * t.pos[1] + cols[2][r][l] * t.pos[2];
        }
    }
    *cols = cn;
}

/// Residuals (length unit, see `polish::residual`) of the tool frames (`cols`, `p`) for the
/// world pose `target`. Lanes with a small rotation error use `θ = asin(|w|/2)` to
/// third order (exact to rounding below 1e-6 rad); the others (rejected candidates)
/// get the exact logarithm, computed only where `present`.
#[inline(always)]
pub(crate) fn residuals(
    robot: &Robot,
    cols: &[Vec3Lanes<8>; 3],
    p: &Vec3Lanes<8>,
    target: &Frame,
    present: &[bool; 8],
) -> L8 {
    let scale = robot.scale();
    let mut res = [0.0; 8];
    let mut small = [false; 8];
    for l in 0..8 {
        (res[l], small[l]) = small_residual(scale, &target.rot, &target.pos, cols, p, l);
    }
    for l in 0..8 {
        if !small[l] && present[l] {
            let rot = Matrix3::from_fn(|r, k| cols[k][r][l]);
            let f = Frame::new(rot, Vector3::new(p[0][l], p[1][l], p[2][l]));
            res[l] = error_residual(&pose_error(target, &f), scale);
        }
    }
    res
}

/// The residual of lane `l` of the tool frames (`cols`, `p`) for the pose `(tr, tp)`
/// when its rotation error is small (the flag), from `θ = asin(|w|/2)` to third order;
/// the flag is false when the exact logarithm is needed.
#[inline(always)]
pub(crate) fn small_residual<const N: usize>(
    scale: f64,
    tr: &Matrix3<f64>,
    tp: &Vector3<f64>,
    cols: &[[[f64; N]; 3]; 3],
    p: &[[f64; N]; 3],
    l: usize,
) -> (f64, bool) {
    small_residual_by(scale, |i, k| tr[(i, k)], [tp[0], tp[1], tp[2]], cols, p, l)
}

/// [`small_residual`] with the target rotation's entries given by `tr(i, k)` (the
/// four-pose kernels keep each entry across their poses): the one formula both paths
/// use.
#[inline(always)]
pub(crate) fn small_residual_by<const N: usize>(
    scale: f64,
    tr: impl Fn(usize, usize) -> f64,
    tp: [f64; 3],
    cols: &[[[f64; N]; 3]; 3],
    p: &[[f64; N]; 3],
    l: usize,
) -> (f64, bool) {
    let dp0 = tp[0] - p[0][l];
    let dp1 = tp[1] - p[1][l];
    let dp2 = tp[2] - p[2][l];
    let dpn2 = dp0 * dp0 + dp1 * dp1 + dp2 * dp2;
    // E = T* Rᵀ: E_ij = Σ_k T*_ik R_jk with R_jk = cols[k][j][l].
    let e = |i: usize, j: usize| {
        tr(i, 0) * cols[0][j][l] + tr(i, 1) * cols[1][j][l] + tr(i, 2) * cols[2][j][l]
    };
    let wx = e(2, 1) - e(1, 2);
    let wy = e(0, 2) - e(2, 0);
    let wz = e(1, 0) - e(0, 1);
    let trace = e(0, 0) + e(1, 1) + e(2, 2);
    let n2 = wx * wx + wy * wy + wz * wz;
    // |w| = 2 sin θ: θ ≈ (|w|/2)(1 + |w|²/24); the larger of the position and
    // rotation errors from their squares, with one square root.
    let small = n2 < 1e-12 && trace > 2.9;
    let g = 1.0 + n2 * (1.0 / 24.0);
    let rot = n2 * g * g;
    (dpn2.max((0.25 * scale * scale) * rot).sqrt(), small)
}

/// `a · (b × c)`.
#[inline(always)]
pub(crate) fn triple(a: &[f64; 3], b: &[f64; 3], c: &[f64; 3]) -> f64 {
    a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
        + a[2] * (b[0] * c[1] - b[1] * c[0])
}

/// `a − b`.
#[inline(always)]
pub(crate) fn sub3(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// `a × b`.
#[inline(always)]
pub(crate) fn cross3(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
