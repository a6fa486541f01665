//! The closed forms' batch driver: groups of four valid rows through a four-pose
//! kernel ([`FourPoses::solve4`]), every other row through the per-pose solver, and
//! the group's results transposed into the batch's slot-major outputs.

use crate::frame::Frame;
use crate::ik::closed::dispatch::{solve_dispatch, PoseIn};
use crate::ik::closed::four::{FourPoses, Group};
use crate::ik::closed::parallel::ParallelArm;
use crate::ik::closed::spherical::SphericalArm;
use crate::ik::pose::{flange_target, read_pose};
use crate::ik::solutions::{IkBuffers, IkOptions, SlotsMut, Status};
use crate::robot::{Joints, Robot};
use crate::simd::avx2_dispatch;

/// The four-pose kernel of a batch's solver, where it has one.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Kernel<'a> {
    robot: &'a Robot,
    arm: KernelArm<'a>,
}

#[derive(Debug, Clone, Copy)]
enum KernelArm<'a> {
    Spherical(&'a SphericalArm),
    Parallel(&'a ParallelArm),
}

impl<'a> Kernel<'a> {
    /// The spherical-wrist kernel for `robot`, where its arm case has one.
    pub(crate) fn spherical(robot: &'a Robot, arm: &'a SphericalArm) -> Option<Self> {
        arm.has_solve4().then_some(Self {
            robot,
            arm: KernelArm::Spherical(arm),
        })
    }

    /// The three-parallel-axes kernel for `robot`, where the arm has one (a5 = 0).
    pub(crate) fn parallel(robot: &'a Robot, arm: &'a ParallelArm) -> Option<Self> {
        arm.has_solve4().then_some(Self {
            robot,
            arm: KernelArm::Parallel(arm),
        })
    }

    /// [`solve_rows`] with this kernel.
    pub(crate) fn solve_rows(
        self,
        rows: &[f64],
        refs: Refs<'_>,
        opts: &IkOptions,
        out: IkBuffers<'_>,
    ) {
        match self.arm {
            KernelArm::Spherical(arm) => solve_rows(arm, self.robot, rows, refs, opts, out),
            KernelArm::Parallel(arm) => solve_rows(arm, self.robot, rows, refs, opts, out),
        }
    }
}

avx2_dispatch!(
    /// Batch IK of `rows` (N row-major 4×4 world poses) by a closed form, not in
    /// approximate mode, into slot-major outputs of 8 slots per pose (`q`: N·48,
    /// `residual`, `flags`: N·8, `status`: N): groups of four valid rows through
    /// [`FourPoses::solve4`], every other row (invalid, irregular, the last
    /// `N mod 4`) through the per-pose solver with its reference. A reference changes
    /// only the representatives of free joints, and a regular pose has none, so the
    /// four-pose path ignores it. Compiled for AVX2 where the CPU has it.
    pub(crate) fn solve_rows[S: FourPoses](
        arm: &S,
        robot: &Robot,
        rows: &[f64],
        refs: Refs<'_>,
        opts: &IkOptions,
        out: IkBuffers<'_>,
    ) = solve_rows_impl::<S, true>, else solve_rows_impl::<S, false>
);

/// References of the rows of [`solve_rows`] (for representatives at singular poses,
/// which only the per-pose solver meets): none, one for every row, or one per row
/// (`values[6·i..6·i + 6]` for row i).
#[derive(Debug, Clone, Copy)]
pub(crate) enum Refs<'a> {
    None,
    Same(Joints),
    PerRow(&'a [f64]),
}

impl Refs<'_> {
    #[inline(always)]
    pub(crate) fn of(&self, i: usize) -> Option<Joints> {
        match self {
            Refs::None => None,
            Refs::Same(q) => Some(*q),
            Refs::PerRow(v) => {
                let mut q = [0.0; 6];
                q.copy_from_slice(&v[6 * i..6 * i + 6]);
                Some(q)
            }
        }
    }
}

/// With `AVX` (only in the AVX2 build of [`solve_rows`]) a group's results are
/// transposed to the outputs by [`simd::write_group`].
#[inline(always)]
fn solve_rows_impl<S: FourPoses, const AVX: bool>(
    arm: &S,
    robot: &Robot,
    rows: &[f64],
    refs: Refs<'_>,
    opts: &IkOptions,
    out: IkBuffers<'_>,
) {
    let n = rows.len() / 16;
    let row = |i: usize| -> [f64; 16] {
        let mut m = [0.0; 16];
        m.copy_from_slice(&rows[16 * i..16 * i + 16]);
        m
    };
    let IkBuffers {
        q,
        residual,
        flags,
        status,
    } = out;
    // Row i by the per-pose solver, from the row or from its already validated pose.
    let one_by_one = |i: usize, pose: PoseIn<'_>, q: &mut [f64], res: &mut [f64], fl: &mut [u8]| {
        let slots = SlotsMut {
            q: &mut q[48 * i..48 * i + 48],
            residual: &mut res[8 * i..8 * i + 8],
            flags: &mut fl[8 * i..8 * i + 8],
        };
        let q_ref = refs.of(i);
        solve_dispatch(arm, robot, pose, q_ref.as_ref(), opts, slots) as u8
    };
    let mut group = Group {
        q: [[0.0; 32]; 6],
        residual: [[0.0; 4]; 8],
        flags: [[0; 8]; 4],
        status: [Status::Invalid; 4],
        irregular: [true; 4],
    };
    let mut i = 0;
    while i + 4 <= n {
        let mut targets = [Frame::IDENTITY; 4];
        let mut flanges = [Frame::IDENTITY; 4];
        let mut invalid = [false; 4];
        for p in 0..4 {
            match read_pose(&row(i + p)) {
                Some(t) => {
                    flanges[p] = flange_target(robot, &t);
                    targets[p] = t;
                }
                // Solved as the identity pose here, then by the per-pose solver
                // (which reports it invalid).
                None => invalid[p] = true,
            }
        }
        arm.solve4(robot, &targets, &flanges, &mut group);
        #[cfg(target_arch = "x86_64")]
        if AVX && !invalid.iter().chain(&group.irregular).any(|&b| b) {
            let qs = &mut q[48 * i..48 * i + 192];
            let rs = &mut residual[8 * i..8 * i + 32];
            if let (Ok(qs), Ok(rs)) = (qs.try_into(), rs.try_into()) {
                #[allow(unsafe_code)]
                // SAFETY: `AVX` is true only in the instantiation that `solve_rows`
                // calls in its AVX2 build, after the CPU was found to have AVX2.
                unsafe {
                    simd::write_group(&group, qs, rs)
                };
                for p in 0..4 {
                    let r = i + p;
                    flags[8 * r..8 * r + 8].copy_from_slice(&group.flags[p]);
                    status[r] = group.status[p] as u8;
                }
                i += 4;
                continue;
            }
        }
        for p in 0..4 {
            let r = i + p;
            if invalid[p] {
                status[r] = one_by_one(r, PoseIn::Row(&row(r)), q, residual, flags);
                continue;
            }
            if group.irregular[p] {
                let pose = PoseIn::Frame(&targets[p]);
                status[r] = one_by_one(r, pose, q, residual, flags);
                continue;
            }
            let qo = &mut q[48 * r..48 * r + 48];
            let (ro, fo) = (
                &mut residual[8 * r..8 * r + 8],
                &mut flags[8 * r..8 * r + 8],
            );
            for slot in 0..8 {
                for j in 0..6 {
                    qo[6 * slot + j] = group.q[j][4 * slot + p];
                }
                ro[slot] = group.residual[slot][p];
                fo[slot] = group.flags[p][slot];
            }
            status[r] = group.status[p] as u8;
        }
        i += 4;
    }
    for r in i..n {
        status[r] = one_by_one(r, PoseIn::Row(&row(r)), q, residual, flags);
    }
}

#[cfg(target_arch = "x86_64")]
mod simd {
    use super::Group;
    use crate::simd::transpose4;
    use std::arch::x86_64::*;

    /// A group's joints and residuals into the batch layout of its four poses:
    /// `q[48·pose + 6·slot + joint] = group.q[joint][4·slot + pose]` and
    /// `residual[8·pose + slot] = group.residual[slot][pose]`, by 4×4 (joints 0–3,
    /// slots 0–3 and 4–7) and 2×4 (joints 4, 5) register transposes instead of 224
    /// scalar loads and stores.
    #[target_feature(enable = "avx2")]
    #[inline]
    pub(super) fn write_group(group: &Group, q: &mut [f64; 192], residual: &mut [f64; 32]) {
        let qo = q.as_mut_ptr();
        let ro = residual.as_mut_ptr();
        #[allow(unsafe_code)]
        // SAFETY: every pointer is into one of the fixed-size arrays: loads of four
        // f64 at `group.q[j][4 s..4 s + 4]` (4 s + 4 ≤ 32) and `group.residual[s]`
        // (four entries); stores of four at `q[48 p + 6 s..+4]` and of two at
        // `q[48 p + 6 s + 4..+2]` (p ≤ 3, s ≤ 7: at most 144 + 42 + 6 = 192), and of
        // four at `residual[8 p + 4 h..+4]` (h ≤ 1: at most 24 + 4 + 4 = 32).
        // Unaligned loads and stores need no alignment; `q` and `residual` are
        // exclusive borrows, and `group` is not written.
        unsafe {
            for s in 0..8 {
                let a: [__m256d; 6] =
                    std::array::from_fn(|j| _mm256_loadu_pd(group.q[j].as_ptr().add(4 * s)));
                let rows = transpose4([a[0], a[1], a[2], a[3]]);
                let lo = _mm256_unpacklo_pd(a[4], a[5]);
                let hi = _mm256_unpackhi_pd(a[4], a[5]);
                let tails = [
                    _mm256_castpd256_pd128(lo),
                    _mm256_castpd256_pd128(hi),
                    _mm256_extractf128_pd::<1>(lo),
                    _mm256_extractf128_pd::<1>(hi),
                ];
                for p in 0..4 {
                    let at = qo.add(48 * p + 6 * s);
                    _mm256_storeu_pd(at, rows[p]);
                    _mm_storeu_pd(at.add(4), tails[p]);
                }
            }
            for h in 0..2 {
                let r: [__m256d; 4] =
                    std::array::from_fn(|k| _mm256_loadu_pd(group.residual[4 * h + k].as_ptr()));
                let cols = transpose4(r);
                for p in 0..4 {
                    _mm256_storeu_pd(ro.add(8 * p + 4 * h), cols[p]);
                }
            }
        }
    }
}

/// The test of every four-pose kernel: on rows of FK poses (random joints, joints at
/// 0, ±π/2, π — the singular sets —, θ5 = 0 or π in a fifth of the rows, poses out of
/// reach, invalid rows), with no
/// reference, one for all rows and one per row, [`solve_rows`] returns bit for bit
/// what the per-pose solver returns; and how many rows the kernel itself solved.
#[cfg(test)]
pub(crate) mod testing {
    use super::*;
    use crate::fk::forward;
    use crate::ik::Solver;

    fn rows(robot: &Robot, n: usize, next: &mut impl FnMut() -> f64) -> Vec<f64> {
        let special = [
            0.0,
            std::f64::consts::FRAC_PI_2,
            -std::f64::consts::FRAC_PI_2,
            std::f64::consts::PI,
        ];
        let mut rows = Vec::with_capacity(16 * n);
        for i in 0..n {
            let mut q: Joints = std::array::from_fn(|_| 3.2 * next());
            if i % 5 == 1 {
                let j = (i / 5) % 6;
                q[j] = special[(i / 30) % 4];
            }
            if i % 5 == 2 {
                // The wrist singular sets (θ5 = 0, π for the usual wrists).
                q[4] = special[3 * ((i / 5) % 2)];
            }
            let mut t = forward(robot, &q);
            if i % 17 == 3 {
                t.pos *= 5.0; // out of reach
            }
            let mut m = t.to_row_major();
            if i % 23 == 7 {
                m[5] += 0.1; // not a rotation
            }
            rows.extend_from_slice(&m);
        }
        rows
    }

    /// `spec` mounted on a base, with a tool and joint offsets (every frame of the chain
    /// then differs from the bare arm's).
    pub(crate) fn mounted(spec: &crate::RobotSpec) -> crate::RobotSpec {
        let mut s = spec.clone();
        s.base = Frame::rot_z(0.3) * Frame::translation(0.1, -0.2, 0.3);
        s.tool = Frame::translation(0.01, 0.02, 0.1) * Frame::rot_x(0.4);
        s.offset = [0.1, -0.2, 0.3, 0.0, 2.5, -3.0];
        s
    }

    /// Asserts the agreement on `n` rows for `arm` (whose per-pose solver is
    /// `solver`); returns the number of rows the kernel solved (regular ones).
    pub(crate) fn agrees_bit_for_bit<S: FourPoses>(
        robot: &Robot,
        arm: &S,
        solver: Solver<'_>,
        n: usize,
        next: &mut impl FnMut() -> f64,
    ) -> usize {
        let rows = rows(robot, n, next);
        agrees_on_rows(robot, arm, solver, &rows, None, next)
    }

    /// [`agrees_bit_for_bit`] on the given `rows` (N row-major 4×4 poses), with the
    /// references none, one random for all rows, and `per_row` (N·6; random where
    /// `None`).
    pub(crate) fn agrees_on_rows<S: FourPoses>(
        robot: &Robot,
        arm: &S,
        solver: Solver<'_>,
        rows: &[f64],
        per_row: Option<&[f64]>,
        next: &mut impl FnMut() -> f64,
    ) -> usize {
        let opts = IkOptions::default();
        let n = rows.len() / 16;
        let random: Vec<f64> = (0..6 * n).map(|_| 3.0 * next()).collect();
        let per_row = per_row.unwrap_or(&random);
        let same: Joints = std::array::from_fn(|_| 3.0 * next());
        let name = robot.name();
        for refs in [Refs::None, Refs::Same(same), Refs::PerRow(per_row)] {
            let (mut q, mut res) = (vec![0.0; 48 * n], vec![0.0; 8 * n]);
            let (mut fl, mut st) = (vec![0u8; 8 * n], vec![0u8; n]);
            let out = IkBuffers {
                q: &mut q,
                residual: &mut res,
                flags: &mut fl,
                status: &mut st,
            };
            solve_rows(arm, robot, rows, refs, &opts, out);
            for i in 0..n {
                let mut m = [0.0; 16];
                m.copy_from_slice(&rows[16 * i..16 * i + 16]);
                let one = solver.solve_row(&m, refs.of(i).as_ref(), &opts);
                let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                assert_eq!(st[i], one.status as u8, "{name} row {i} {refs:?}");
                assert_eq!(&fl[8 * i..8 * i + 8], &one.flags[..8], "{name} row {i}");
                let (r8, q48) = (&res[8 * i..8 * i + 8], &q[48 * i..48 * i + 48]);
                assert_eq!(bits(r8), bits(&one.residual[..8]), "{name} row {i}");
                assert_eq!(
                    bits(q48),
                    bits(&one.q.as_flattened()[..48]),
                    "{name} row {i}"
                );
            }
        }
        let mut regular = 0;
        for g in 0..n / 4 {
            let mut targets = [Frame::IDENTITY; 4];
            let mut flanges = [Frame::IDENTITY; 4];
            let mut ok = true;
            for p in 0..4 {
                let mut m = [0.0; 16];
                m.copy_from_slice(&rows[16 * (4 * g + p)..16 * (4 * g + p) + 16]);
                match read_pose(&m) {
                    Some(t) => (targets[p], flanges[p]) = (t, flange_target(robot, &t)),
                    None => ok = false,
                }
            }
            if ok {
                let mut group = Group {
                    q: [[0.0; 32]; 6],
                    residual: [[0.0; 4]; 8],
                    flags: [[0; 8]; 4],
                    status: [Status::Invalid; 4],
                    irregular: [true; 4],
                };
                arm.solve4(robot, &targets, &flanges, &mut group);
                regular += group.irregular.iter().filter(|x| !**x).count();
            }
        }
        regular
    }
}
