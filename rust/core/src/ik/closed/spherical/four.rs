//! The spherical-wrist closed form four poses at a time (see `closed::four`), for
//! the shoulder-intersecting and parallel-23 arm cases (the seed robot, Puma 560,
//! IRB 2400 and most industrial arms); the other cases take the per-pose solver.

use super::arm::theta1_lever;
use super::flip::{flip_turns, flipped_angle};
use super::wrist::SPLIT_ZONE;
use super::SphericalArm;
use crate::frame::Frame;
use crate::ik::angles::FREE_TOL;
use crate::ik::classify::ArmCase;
use crate::ik::closed::four::{between, finish4, trig_roots, Cs4, FinishArm, FourPoses};
use crate::ik::closed::four::{Group, Targets4};
use crate::ik::closed::lanes::{self, cross3, sub3, triple, Frames};
use crate::robot::Robot;
use crate::simd::{Mask, L4};
use nalgebra::Matrix3;

impl SphericalArm {
    /// True when the four-pose kernel handles this arm's case.
    pub(crate) fn has_solve4(&self) -> bool {
        matches!(
            self.case,
            ArmCase::ShoulderIntersecting | ArmCase::Parallel23
        )
    }

    /// f(θ3) per pose ([`SphericalArm::f_of`]).
    #[inline(always)]
    fn f4(&self, t3: &Cs4) -> [L4; 3] {
        let u = &self.up;
        let mut f = [[0.0; 4]; 3];
        for p in 0..4 {
            let x = self.a[2] + t3.c[p] * u.x - t3.s[p] * u.y;
            let y = t3.s[p] * u.x + t3.c[p] * u.y;
            f[0][p] = x;
            f[1][p] = self.ca[2] * y - self.sa[2] * u.z;
            f[2][p] = self.sa[2] * y + self.ca[2] * u.z;
        }
        f
    }

    /// The arm solutions (θ1, θ2, θ3 per arm slot `2·b1 + b2`) of four wrist-centre
    /// positions `r` (see `SphericalArm::arm`), for the two cases of
    /// [`SphericalArm::has_solve4`], and which poses have each.
    #[inline(always)]
    fn arm4(
        &self,
        r: &[L4; 3],
        th: &mut [[Cs4; 3]; 4],
        present: &mut [Mask<4>; 4],
        irregular: &mut Mask<4>,
    ) {
        let all = [true; 4];
        let l = self.scale;
        let (ca, sa, a, d, up) = (&self.ca, &self.sa, &self.a, &self.d, &self.up);
        let mut z = [0.0; 4];
        let mut rho2 = [0.0; 4];
        for p in 0..4 {
            z[p] = r[2][p] - d[0];
            rho2[p] = r[0][p] * r[0][p] + r[1][p] * r[1][p] + z[p] * z[p];
        }
        if self.case == ArmCase::Parallel23 {
            let h = ca[2] * up.z + d[1];
            let (mut a1, mut b1, mut c1) = ([0.0; 4], [0.0; 4], [0.0; 4]);
            for p in 0..4 {
                a1[p] = -sa[1] * r[1][p];
                b1[p] = sa[1] * r[0][p];
                c1[p] = h - ca[1] * z[p];
            }
            let (t1, ok1, err1) = trig_roots(&a1, &b1, &c1, l, &[0.0; 4], &all, irregular);
            for (k1, th1) in t1.iter().enumerate() {
                let (mut gx, mut gy, mut c3) = ([0.0; 4], [0.0; 4], [0.0; 4]);
                let mut delta3 = [0.0; 4];
                for p in 0..4 {
                    let wx = th1.c[p] * r[0][p] + th1.s[p] * r[1][p];
                    let wy = -th1.s[p] * r[0][p] + th1.c[p] * r[1][p];
                    gx[p] = wx - a[1];
                    gy[p] = ca[1] * wy + sa[1] * z[p];
                    let dd = gx[p] * gx[p] + gy[p] * gy[p];
                    c3[p] = dd - a[2] * a[2] - up.x * up.x - up.y * up.y;
                    delta3[p] = theta1_lever(dd, r[0][p], r[1][p]) * err1[p];
                }
                let a3 = [2.0 * a[2] * up.x; 4];
                let b3 = [-2.0 * a[2] * up.y; 4];
                let (t3, ok3, _) = trig_roots(&a3, &b3, &c3, l * l, &delta3, &ok1, irregular);
                for (k2, th3) in t3.iter().enumerate() {
                    let f = self.f4(th3);
                    let th2 = between(&f[0], &f[1], &gx, &gy, FREE_TOL * l, &ok3, irregular);
                    th[2 * k1 + k2] = [*th1, th2, *th3];
                    present[2 * k1 + k2] = ok3;
                }
            }
        } else {
            // ShoulderIntersecting.
            let k3c = up.norm_squared() + a[2] * a[2] + d[1] * d[1] + 2.0 * d[1] * ca[2] * up.z;
            let a3 = [2.0 * a[2] * up.x + 2.0 * d[1] * sa[2] * up.y; 4];
            let b3 = [2.0 * d[1] * sa[2] * up.x - 2.0 * a[2] * up.y; 4];
            let mut c3 = [0.0; 4];
            for p in 0..4 {
                c3[p] = rho2[p] - k3c;
            }
            let (t3, ok3, err3) = trig_roots(&a3, &b3, &c3, l * l, &[0.0; 4], &all, irregular);
            // Near a polar elbow's double root the per-pose solver takes θ1–θ3 from
            // polar angles (`SphericalArm::polar_arm`): leave those poses to it.
            if self.polar_elbow {
                for p in 0..4 {
                    let x = c3[p] / (a3[p] * a3[p] + b3[p] * b3[p]).sqrt();
                    irregular[p] |= Self::elbow_zone(x);
                }
            }
            let lever = self.theta3_lever_height();
            for (k2, th3) in t3.iter().enumerate() {
                let f = self.f4(th3);
                let (mut a2, mut b2, mut c2) = ([0.0; 4], [0.0; 4], [0.0; 4]);
                let mut delta2 = [0.0; 4];
                for p in 0..4 {
                    a2[p] = sa[1] * f[1][p];
                    b2[p] = sa[1] * f[0][p];
                    c2[p] = z[p] - ca[1] * (f[2][p] + d[1]);
                    delta2[p] = lever * err3[p];
                }
                let (t2, ok2, _) = trig_roots(&a2, &b2, &c2, l, &delta2, &ok3, irregular);
                // Near the shoulder singularity the per-pose solver takes sin h from
                // the invariant (`SphericalArm::height_zone`): leave those poses to it.
                for p in 0..4 {
                    let rxy2 = r[0][p] * r[0][p] + r[1][p] * r[1][p];
                    let fxy2 = f[0][p] * f[0][p] + f[1][p] * f[1][p];
                    irregular[p] |= ok2[p] & Self::height_zone(rxy2, fxy2);
                }
                for (k1, th2) in t2.iter().enumerate() {
                    // g(θ2, θ3) = T12 f, then θ1 turns g's planar part onto r's.
                    let (mut gx, mut gy) = ([0.0; 4], [0.0; 4]);
                    for p in 0..4 {
                        gx[p] = a[1] + th2.c[p] * f[0][p] - th2.s[p] * f[1][p];
                        let y = th2.s[p] * f[0][p] + th2.c[p] * f[1][p];
                        let zz = f[2][p] + d[1];
                        gy[p] = ca[1] * y - sa[1] * zz;
                    }
                    let th1 = between(&gx, &gy, &r[0], &r[1], FREE_TOL * l, &ok2, irregular);
                    th[2 * k1 + k2] = [th1, *th2, *th3];
                    present[2 * k1 + k2] = ok2;
                }
            }
        }
    }
}

impl FourPoses for SphericalArm {
    /// Only for [`SphericalArm::has_solve4`] arms.
    #[inline(always)]
    fn solve4(&self, robot: &Robot, targets: &[Frame; 4], flanges: &[Frame; 4], out: &mut Group) {
        let links = &self.links;
        let goal = Targets4::of(targets);
        let mut irregular = [false; 4];
        // r = RotX(α0)ᵀ W − a0 e_x with the wrist centre W = p − d6 R e_z.
        let mut r = [[0.0; 4]; 3];
        for p in 0..4 {
            let w = flanges[p].pos * self.inv_unit - flanges[p].rot.column(2) * self.d[5];
            r[0][p] = w.x - self.a[0];
            r[1][p] = self.ca[0] * w.y + self.sa[0] * w.z;
            r[2][p] = -self.sa[0] * w.y + self.ca[0] * w.z;
        }
        let zero = Cs4 {
            c: [1.0; 4],
            s: [0.0; 4],
        };
        let mut th = [[zero; 3]; 4];
        let mut arm_present = [[false; 4]; 4];
        self.arm4(&r, &mut th, &mut arm_present, &mut irregular);
        // R_world = base · R_flange per pose, entry by entry across the poses.
        let mut rw = [[[0.0; 4]; 3]; 3];
        for p in 0..4 {
            let m: Matrix3<f64> = robot.base().rot * flanges[p].rot;
            for i in 0..3 {
                for j in 0..3 {
                    rw[i][j][p] = m[(i, j)];
                }
            }
        }
        let (ca4, sa4, ca5, sa5) = (self.ca[4], self.sa[4], self.ca[5], self.sa[5]);
        let inv_l = 1.0 / robot.scale();
        let wrist = links[4].sa * links[5].sa;
        let shared = self.orthogonal_wrist;
        // The atan2 inputs, angle i of pose p at 4i + p: θ1–θ3 of arm solution k at
        // i = 4j + k (j = 0, 1, 2), θ5 of its first flip at 12 + k, θ4 and θ6 of its
        // first flip at 16 + k and 20 + k; the second flips' θ4 and θ6 (where they are
        // not taken from the first, `shared`) in `ys2`, `xs2` at k and 4 + k.
        let mut ys = [0.0; 96];
        let mut xs = [1.0; 96];
        let mut ys2 = [0.0; 32];
        let mut xs2 = [1.0; 32];
        let put = |v: &mut [f64], i: usize, x: &L4| v[4 * i..4 * i + 4].copy_from_slice(x);
        // The second flips' turns (`flip::flip_turns`), where `shared`.
        let mut turns = [[[0.0; 4]; 2]; 4];
        let mut det = [[0.0; 4]; 8];
        let mut bads = [[false; 4]; 4];
        for (k, thk) in th.iter().enumerate() {
            for i in 0..3 {
                put(&mut ys, 4 * i + k, &thk[i].s);
                put(&mut xs, 4 * i + k, &thk[i].c);
            }
            // Frames 1–3 (then 4 at θ4 = 0) of arm solution k, as the per-pose solver.
            let mut arm_frames: Frames<4> = lanes::base_frames::<4>(robot);
            let mut zj = [[[0.0; 4]; 3]; 3];
            let mut oj = [[[0.0; 4]; 3]; 3];
            for j in 0..3 {
                lanes::step(&mut arm_frames, &links[j], &thk[j].c, &thk[j].s);
                zj[j] = arm_frames.0[2];
                oj[j] = arm_frames.1;
            }
            // Joint 4's θ-independent part, shared by frame 4 at θ4 = 0 and the two
            // flips' frames 4.
            let twist4 = lanes::twisted(&arm_frames, &links[3]);
            let frame4 = lanes::turned(&twist4, &[1.0; 4], &[0.0; 4]);
            let r3 = &frame4.0;
            // M = R3ᵀ R_world; the wrist reads its third row and column only (the
            // rest serves the continuum, which is irregular here).
            let mut m = [[[0.0; 4]; 3]; 3];
            for (i, j) in [(0, 2), (1, 2), (2, 0), (2, 1), (2, 2)] {
                for p in 0..4 {
                    m[i][j][p] = r3[i][0][p] * rw[0][j][p]
                        + r3[i][1][p] * rw[1][j][p]
                        + r3[i][2][p] * rw[2][j][p];
                }
            }
            // The arm factor of det J̃ (see `check_lanes`).
            let mut det_arm = [0.0; 4];
            for p in 0..4 {
                let w = [frame4.1[0][p], frame4.1[1][p], frame4.1[2][p]];
                let col = |j: usize| {
                    let axis = [zj[j][0][p], zj[j][1][p], zj[j][2][p]];
                    let point = [oj[j][0][p], oj[j][1][p], oj[j][2][p]];
                    let c = cross3(&axis, &sub3(&w, &point));
                    [c[0] * inv_l, c[1] * inv_l, c[2] * inv_l]
                };
                det_arm[p] = triple(&col(0), &col(1), &col(2));
            }
            // The wrist (see `SphericalArm::wrists`).
            // Irregular conditions of this arm solution's slots, masked by its presence
            // after the loop.
            let all = [true; 4];
            let bad = &mut bads[k];
            let mut c5 = [0.0; 4];
            let mut s5abs = [0.0; 4];
            let mut clamped = [false; 4];
            // Results and flags into separate arrays, merged after the loop: with the
            // flag merged inside, the four poses' square roots and divisions ran
            // scalar.
            for p in 0..4 {
                (c5[p], s5abs[p], clamped[p]) = self.theta5_abs(m[0][2][p], m[1][2][p], m[2][2][p]);
            }
            for p in 0..4 {
                // Out of range (possible for non-orthogonal wrists): the per-pose
                // solver drops the slot; irregular (rare).
                bad[p] |= clamped[p];
            }
            put(&mut ys, 12 + k, &s5abs);
            put(&mut xs, 12 + k, &c5);
            for (b3, sign) in [1.0, -1.0].into_iter().enumerate() {
                let slot = 2 * k + b3;
                let mut s5 = [0.0; 4];
                for p in 0..4 {
                    s5[p] = sign * s5abs[p];
                    det[slot][p] = det_arm[p] * (wrist * s5[p]);
                }
                if b3 == 1 && shared {
                    // The second flip from the first (`flip`): its θ4 and θ6 from the
                    // first's after the atan2, its tool frame the first's, and so its
                    // check; its angles' flags are the first's (the same lengths).
                    out.residual[slot] = out.residual[slot - 1];
                    continue;
                }
                let (mut vx, mut vy, mut w1, mut w2) = ([0.0; 4], [0.0; 4], [0.0; 4], [0.0; 4]);
                for p in 0..4 {
                    let c = c5[p];
                    vx[p] = sa5 * s5[p];
                    vy[p] = -ca4 * sa5 * c - sa4 * ca5;
                    w1[p] = sa4 * s5[p];
                    w2[p] = sa4 * c * ca5 + ca4 * sa5;
                }
                // Near the wrist's continuum a reference chooses θ4 (`split_toward`):
                // irregular, like the continuum itself.
                let th4 = between(&vx, &vy, &m[0][2], &m[1][2], SPLIT_ZONE, &all, bad);
                let th6 = between(&m[2][0], &m[2][1], &w1, &w2, FREE_TOL, &all, bad);
                if b3 == 0 {
                    put(&mut ys, 16 + k, &th4.s);
                    put(&mut xs, 16 + k, &th4.c);
                    put(&mut ys, 20 + k, &th6.s);
                    put(&mut xs, 20 + k, &th6.c);
                    if shared {
                        for p in 0..4 {
                            (turns[k][0][p], turns[k][1][p]) =
                                flip_turns(vx[p], vy[p], w1[p], w2[p]);
                        }
                    }
                } else {
                    put(&mut ys2, k, &th4.s);
                    put(&mut xs2, k, &th4.c);
                    put(&mut ys2, 4 + k, &th6.s);
                    put(&mut xs2, 4 + k, &th6.c);
                }
                // The check: frames 4–6 and the tool from the arm frames, the residual.
                let mut cth = [[1.0; 4]; 6];
                let mut sth = [[0.0; 4]; 6];
                (cth[3], sth[3]) = (th4.c, th4.s);
                (cth[4], sth[4]) = (c5, s5);
                (cth[5], sth[5]) = (th6.c, th6.s);
                let mut f = lanes::turned(&twist4, &cth[3], &sth[3]);
                lanes::tool_frames_from(robot, links, 4, &mut f, &cth, &sth);
                let (res, small) = goal.residuals(robot.scale(), &f);
                out.residual[slot] = res;
                for p in 0..4 {
                    bad[p] |= !small[p];
                }
            }
        }
        for k in 0..4 {
            for p in 0..4 {
                irregular[p] |= arm_present[k][p] & bads[k][p];
            }
        }
        let a = crate::trig::atan2_lanes(&ys, &xs);
        let a2 = if shared {
            [0.0; 32]
        } else {
            crate::trig::atan2_lanes(&ys2, &xs2)
        };
        // θ[joint][4·slot + pose].
        let mut theta = [[0.0; 32]; 6];
        for slot in 0..8 {
            let k = slot / 2;
            let lanes = 4 * slot..4 * slot + 4;
            for i in 0..3 {
                theta[i][lanes.clone()].copy_from_slice(&a[16 * i + 4 * k..16 * i + 4 * k + 4]);
            }
            // atan2 is odd in y: the flip's θ5 is the negation, exactly.
            let sign = if slot % 2 == 0 { 1.0 } else { -1.0 };
            for p in 0..4 {
                theta[4][4 * slot + p] = sign * a[4 * (12 + k) + p];
            }
        }
        for k in 0..4 {
            let (first, second) = (8 * k, 8 * k + 4);
            let (t4, t6) = (4 * (16 + k), 4 * (20 + k));
            theta[3][first..first + 4].copy_from_slice(&a[t4..t4 + 4]);
            theta[5][first..first + 4].copy_from_slice(&a[t6..t6 + 4]);
            if shared {
                for p in 0..4 {
                    theta[3][second + p] = flipped_angle(a[t4 + p], turns[k][0][p]);
                    theta[5][second + p] = flipped_angle(a[t6 + p], turns[k][1][p]);
                }
            } else {
                theta[3][second..second + 4].copy_from_slice(&a2[4 * k..4 * k + 4]);
                theta[5][second..second + 4].copy_from_slice(&a2[4 * (4 + k)..4 * (4 + k) + 4]);
            }
        }
        finish4(
            robot,
            FinishArm {
                links: &self.links,
                polish_floor: self.polish_floor,
            },
            &theta,
            &det,
            &arm_present,
            irregular,
            out,
        );
    }
}

#[cfg(test)]
mod tests {
    use crate::fk::forward;
    use crate::ik::closed::rows::testing::{agrees_bit_for_bit, agrees_on_rows, mounted};
    use crate::ik::{IkModel, Solver, SolverKind};
    use crate::robot::Joints;
    use crate::{models, Convention, Frame, Robot, RobotSpec};

    /// Arms of both cases: the built-ins (with and without base/tool, and with joint
    /// offsets), random ones.
    fn arms() -> Vec<Robot> {
        let mut next = crate::ik::test_uniform(0x51ED_2701_93A4_4C0F);
        let mut specs = vec![models::seed(), models::puma560(), models::irb2400()];
        for k in 0..3 {
            specs.push(mounted(&specs[k]));
        }
        for k in 0..8 {
            let mut alpha: [f64; 6] = std::array::from_fn(|_| 3.0 * next());
            let mut a: [f64; 6] = std::array::from_fn(|_| next());
            let mut d: [f64; 6] = std::array::from_fn(|_| next());
            if k % 2 == 0 {
                a[1] = 0.0; // shoulder intersecting
            } else {
                alpha[2] = 0.0; // axes 2 and 3 parallel
            }
            (a[4], a[5], d[4]) = (0.0, 0.0, 0.0);
            let mut s = RobotSpec::new(Convention::Modified, alpha, a, d);
            s.tool = Frame::translation(0.0, 0.0, 0.2) * Frame::rot_z(next());
            specs.push(s);
        }
        // A round-off arm (issue 17): wrist offsets and sin α2 of 1e-14 … 3e-13; its
        // rows are regular (residuals within its polish floor, `closed::deviation`).
        let mut s = models::irb2400();
        (s.a[4], s.a[5], s.d[4], s.alpha[2]) = (3e-13, -1e-13, -2e-13, 2e-14);
        s.name = "irb2400 round-off".into();
        specs.push(s);
        specs.into_iter().map(|s| Robot::new(s).unwrap()).collect()
    }

    /// Four at a time equals one by one, bit for bit, on every row (see
    /// `agrees_bit_for_bit`), and the four-pose path is what ran for most rows.
    #[test]
    fn four_at_a_time_equals_one_by_one_bit_for_bit() {
        let mut next = crate::ik::test_uniform(0xA076_1D64_78BD_642F);
        let mut total_regular = 0;
        for robot in arms() {
            let model = IkModel::new(&robot);
            let Ok(solver) = Solver::new(&model, SolverKind::Spherical) else {
                panic!("{}: not spherical", robot.name());
            };
            let Some(arm) = model.spherical_arm() else {
                panic!("{}: no spherical arm", robot.name());
            };
            assert!(arm.has_solve4(), "{}: {:?}", robot.name(), arm.case());
            let regular = agrees_bit_for_bit(&robot, arm, solver, 403, &mut next);
            // Random arms often have several solutions at a singular configuration or
            // an orientation their wrist reaches only approximately (irregular).
            let builtin = robot.name() != "custom";
            assert!(
                !builtin || regular > 403 / 2,
                "{}: only {regular} regular rows",
                robot.name()
            );
            total_regular += regular;
        }
        assert!(total_regular > 1800, "{total_regular} regular rows");
    }

    /// The same near the wrists' continua (θ5 = 0, π plus 1e-12 … 1e-4, where a
    /// reference chooses θ4 among the exact splits): the generating q of each row as
    /// its reference, a random one, none. (These rows are irregular already by their
    /// candidates' residuals, θ4 and θ6 carrying uncorrelated errors ~ε/|sin θ5|
    /// there; the kernel's `SPLIT_ZONE` test guarantees it.)
    #[test]
    fn near_the_wrist_continuum_four_at_a_time_equals_one_by_one() {
        let mut next = crate::ik::test_uniform(0x0DD5_EED5_0016_0005);
        for robot in arms().into_iter().take(6) {
            let model = IkModel::new(&robot);
            let Ok(solver) = Solver::new(&model, SolverKind::Spherical) else {
                panic!("{}: not spherical", robot.name());
            };
            let Some(arm) = model.spherical_arm() else {
                panic!("{}: no spherical arm", robot.name());
            };
            let (mut rows, mut refs) = (Vec::new(), Vec::new());
            for c in [0.0, std::f64::consts::PI] {
                for delta in [1e-12, -1e-10, 1e-9, -1e-8, 1e-7, -1e-6, 1e-5, -1e-4] {
                    for _ in 0..2 {
                        let mut q: Joints = std::array::from_fn(|_| 3.0 * next());
                        q[4] = c + delta - robot.links()[4].offset;
                        rows.extend_from_slice(&forward(&robot, &q).to_row_major());
                        refs.extend_from_slice(&q);
                    }
                }
            }
            agrees_on_rows(&robot, arm, solver, &rows, Some(&refs), &mut next);
        }
    }
}
