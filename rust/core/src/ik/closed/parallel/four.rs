//! The three-parallel-axes closed form four poses at a time (see `closed::four`),
//! for arms with a5 = 0 (every UR arm); the quartic case (a5 ≠ 0) takes the per-pose
//! solver.

use super::{ParallelArm, WRIST_REF};
use crate::frame::Frame;
use crate::ik::angles::{Cs, FREE_TOL, REACH_TOL};
use crate::ik::closed::four::{finish4, trig_roots, Cs4, FinishArm, FourPoses, Group, Targets4};
use crate::ik::closed::lanes::{self, sub3, triple, Frames};
use crate::robot::Robot;
use crate::simd::{Mask, L4};

/// `Cs::unit(x, y, tol)` per pose: the direction of `(x, y)`, and whether it is longer
/// than `tol` (where it is not, the per-pose solver takes a fallback or a
/// representative).
#[inline(always)]
fn unit(x: &L4, y: &L4, tol: f64) -> (Cs4, Mask<4>) {
    let mut t = Cs4 {
        c: [0.0; 4],
        s: [0.0; 4],
    };
    let mut ok = [false; 4];
    for p in 0..4 {
        let (tp, okp) = Cs::unit_lane(x[p], y[p], tol);
        (t.c[p], t.s[p], ok[p]) = (tp.c, tp.s, okp);
    }
    (t, ok)
}

/// `Cs::sub` per pose.
#[inline(always)]
fn sub(a: &Cs4, b: &Cs4) -> Cs4 {
    let mut t = Cs4 {
        c: [0.0; 4],
        s: [0.0; 4],
    };
    for p in 0..4 {
        t.c[p] = a.c[p] * b.c[p] + a.s[p] * b.s[p];
        t.s[p] = a.s[p] * b.c[p] - a.c[p] * b.s[p];
    }
    t
}

/// `rᵀ v` per pose as nalgebra's `tr_mul` computes it (each entry `(a + b) + c`).
#[inline(always)]
fn tr_mul(r: &[[L4; 3]; 3], v: &[L4; 3]) -> [L4; 3] {
    let mut out = [[0.0; 4]; 3];
    for i in 0..3 {
        for p in 0..4 {
            out[i][p] = r[0][i][p] * v[0][p] + r[1][i][p] * v[1][p] + r[2][i][p] * v[2][p];
        }
    }
    out
}

/// `u · v` per pose, as the per-pose solver's `dot`.
#[inline(always)]
fn dot(u: &[L4; 3], v: &[L4; 3]) -> L4 {
    let mut out = [0.0; 4];
    for p in 0..4 {
        out[p] = u[0][p] * v[0][p] + u[1][p] * v[1][p] + u[2][p] * v[2][p];
    }
    out
}

impl ParallelArm {
    /// True when the four-pose kernel handles this arm (a5 = 0).
    pub(crate) fn has_solve4(&self) -> bool {
        !self.quartic
    }
}

impl FourPoses for ParallelArm {
    /// The per-pose solver's `solve_impl` (a5 = 0) step by step.
    #[inline(always)]
    fn solve4(&self, robot: &Robot, targets: &[Frame; 4], flanges: &[Frame; 4], out: &mut Group) {
        let (ca, sa, a, d) = (&self.ca, &self.sa, &self.a, &self.d);
        let (c2, c23, l) = (self.c2, self.c23, self.scale);
        let goal = Targets4::of(targets);
        let mut irregular = [false; 4];
        // Frame 0': R' = RotX(α0)ᵀ R, p' = RotX(α0)ᵀ p − a0 e_x; rp[i][j][pose].
        let mut rp = [[[0.0; 4]; 3]; 3];
        let mut pp = [[0.0; 4]; 3];
        for p in 0..4 {
            let (r, t) = (&flanges[p].rot, &flanges[p].pos);
            for j in 0..3 {
                rp[0][j][p] = r[(0, j)];
                rp[1][j][p] = ca[0] * r[(1, j)] + sa[0] * r[(2, j)];
                rp[2][j][p] = -sa[0] * r[(1, j)] + ca[0] * r[(2, j)];
            }
            pp[0][p] = t.x - a[0];
            pp[1][p] = ca[0] * t.y + sa[0] * t.z;
            pp[2][p] = -sa[0] * t.y + ca[0] * t.z;
        }
        let w = [rp[0][2], rp[1][2], rp[2][2]];
        let mut o = [[0.0; 4]; 3];
        for i in 0..3 {
            for p in 0..4 {
                o[i][p] = pp[i][p] - w[i][p] * d[5];
            }
        }
        // The shoulder: θ1 from (H).
        let (mut a1, mut b1, mut c1) = ([0.0; 4], [0.0; 4], [0.0; 4]);
        for p in 0..4 {
            a1[p] = -sa[1] * o[1][p];
            b1[p] = sa[1] * o[0][p];
            c1[p] = self.k0 - ca[1] * o[2][p];
        }
        let (t1s, ok1, _) = trig_roots(
            &a1,
            &b1,
            &c1,
            self.scale,
            &[0.0; 4],
            &[true; 4],
            &mut irregular,
        );
        let sa45 = sa[4] * sa[5];
        // Per pair 2·b1 + b5: θ1, θ5 and presence.
        let zero = Cs4 {
            c: [1.0; 4],
            s: [0.0; 4],
        };
        let mut pair_t1 = [zero; 4];
        let mut pair_t5 = [zero; 4];
        // ν = R'ᵀ n of each pair (it depends on θ1 only).
        let mut pair_nu = [[[0.0; 4]; 3]; 4];
        let mut present = [[false; 4]; 4];
        let mut bad = [[false; 4]; 4];
        for (b1, r1) in t1s.iter().enumerate() {
            let nv = [
                r1.s.map(|s| sa[1] * s),
                r1.c.map(|c| -sa[1] * c),
                [ca[1]; 4],
            ];
            let nw = dot(&nv, &w);
            let nu = tr_mul(&rp, &nv);
            let (mut cos5, mut s5abs, mut live) = ([0.0; 4], [0.0; 4], [false; 4]);
            for p in 0..4 {
                let x5 = (ca[4] * ca[5] - c23 * nw[p]) / sa45;
                let clamped = x5.abs() > 1.0 + REACH_TOL;
                live[p] = ok1[p] & !clamped;
                let c = x5.clamp(-1.0, 1.0);
                cos5[p] = c;
                let t = ca[5] * c * sa[4] + sa[5] * ca[4];
                s5abs[p] = (nu[0][p] * nu[0][p] + nu[1][p] * nu[1][p] - t * t)
                    .max(0.0)
                    .sqrt()
                    / sa[4].abs();
            }
            let (mut t5, ok5) = unit(&cos5, &s5abs, 0.0);
            for p in 0..4 {
                // `unwrap_or(Cs { c: 1.0, s: 0.0 })`.
                if !ok5[p] {
                    (t5.c[p], t5.s[p]) = (1.0, 0.0);
                }
            }
            for (b5, sign) in [1.0, -1.0].into_iter().enumerate() {
                let ip = 2 * b1 + b5;
                pair_t1[ip] = *r1;
                pair_nu[ip] = nu;
                pair_t5[ip] = Cs4 {
                    c: t5.c,
                    s: t5.s.map(|s| sign * s),
                };
                present[ip] = live;
            }
        }
        // The atan2 inputs, angle vector i at 4i..4i + 4: θ1 and θ5 per θ1 root b1 (the
        // pair 2·b1 + 1 has the same θ1 and the negated θ5, see below), θ6 and θ3 per
        // pair, θ2 and θ4 per slot.
        let mut ys = [0.0; 112];
        let mut xs = [1.0; 112];
        let put = |v: &mut [f64; 112], i: usize, x: &L4| v[4 * i..4 * i + 4].copy_from_slice(x);
        // Frame 1 (and its axis and point) of each θ1 root, shared by its pairs' slots:
        // the chain's first step, computed once per root instead of once per slot.
        let base = lanes::base_frames::<4>(robot);
        let frame1: [Frames<4>; 2] =
            std::array::from_fn(|b1| lanes::stepped(&base, &self.links[0], &t1s[b1].c, &t1s[b1].s));
        let mut det = [[0.0; 4]; 8];
        // Per pair: θ6 free, and the pair's presence before the elbow equation.
        let (mut live6, mut free6s) = ([[false; 4]; 4], [[false; 4]; 4]);
        let inv_l = 1.0 / robot.scale();
        for ip in 0..4 {
            let (t1, t5, nu) = (&pair_t1[ip], &pair_t5[ip], &pair_nu[ip]);
            let bad = &mut bad[ip];
            // θ6 from RotZ(−θ6) v = c23 ν.
            let (mut vx, mut vy, mut nx, mut ny) = ([0.0; 4], [0.0; 4], [0.0; 4], [0.0; 4]);
            for p in 0..4 {
                vx[p] = t5.s[p] * sa[4];
                vy[p] = ca[5] * t5.c[p] * sa[4] + sa[5] * ca[4];
                nx[p] = c23 * nu[0][p];
                ny[p] = c23 * nu[1][p];
            }
            let (nn, ok_n) = unit(&nx, &ny, FREE_TOL);
            let (v, _) = unit(&vx, &vy, 0.0);
            let t6 = sub(&v, &nn);
            // θ6 free or near the wrist continuum (the per-pose solver's rules, see
            // `WRIST_NEAR` and, with a reference, `WRIST_REF`): irregular wherever the
            // pair exists — the elbow equation below depends on the representative's
            // value, so its range test must not mask this.
            let mut free6 = [false; 4];
            for p in 0..4 {
                let vn = (vx[p] * vx[p] + vy[p] * vy[p]).sqrt();
                free6[p] = (vn < WRIST_REF) | !ok_n[p];
            }
            (live6[ip], free6s[ip]) = (present[ip], free6);
            let (c5, s5, c6, s6) = (&t5.c, &t5.s, &t6.c, &t6.s);
            // Planar part in frame P: rows r0, r1 of (RotZ(θ1) RotX(α1))ᵀ.
            let r0 = [t1.c, t1.s, [0.0; 4]];
            let r1 = [
                t1.s.map(|s| -s * ca[1]),
                t1.c.map(|c| c * ca[1]),
                [sa[1]; 4],
            ];
            let m0 = tr_mul(&rp, &r0);
            let m1 = tr_mul(&rp, &r1);
            let mut u = [[0.0; 4]; 3];
            let mut g = [[0.0; 4]; 3];
            for p in 0..4 {
                let ux = a[4] * c5[p] + a[5];
                let uy = -a[4] * ca[5] * s5[p] + sa[5] * d[4];
                let uz = a[4] * sa[5] * s5[p] + d[5] + ca[5] * d[4];
                u[0][p] = -(c6[p] * ux + s6[p] * uy);
                u[1][p] = -(-s6[p] * ux + c6[p] * uy);
                u[2][p] = -uz;
                g[0][p] = c5[p] * c6[p] - s5[p] * ca[5] * s6[p];
                g[1][p] = -c5[p] * s6[p] - s5[p] * ca[5] * c6[p];
                g[2][p] = s5[p] * sa[5];
            }
            let (r0p, m0u, r1p, m1u) = (dot(&r0, &pp), dot(&m0, &u), dot(&r1, &pp), dot(&m1, &u));
            let (mut x, mut y) = ([0.0; 4], [0.0; 4]);
            for p in 0..4 {
                x[p] = r0p[p] - a[1] + m0u[p];
                y[p] = r1p[p] - sa[1] * d[0] + m1u[p];
            }
            // φ = θ2 + c2 θ3 + c23 θ4.
            let (mut phi, ok_phi) = unit(&dot(&m0, &g), &dot(&m1, &g), 0.0);
            for p in 0..4 {
                if !ok_phi[p] {
                    (phi.c[p], phi.s[p]) = (1.0, 0.0);
                }
            }
            let mut half = Cs4 {
                c: [0.0; 4],
                s: [0.0; 4],
            };
            for p in 0..4 {
                let dd = x[p] * x[p] + y[p] * y[p];
                let k = (dd - a[2] * a[2] - a[3] * a[3]) / (2.0 * a[2] * a[3]);
                let clamped = k.abs() > 1.0 + REACH_TOL;
                present[ip][p] &= !clamped;
                let ch = k.clamp(-1.0, 1.0);
                half.c[p] = ch;
                half.s[p] = ((1.0 - ch) * (1.0 + ch)).sqrt();
                // Frame 4's origin on axis 2: θ2 free.
                bad[p] |= dd.sqrt() <= FREE_TOL * l;
            }
            let (xy, ok_xy) = unit(&x, &y, 0.0);
            // The first elbow's frame 4 origin and det J̃ wrist factor, for the second.
            let mut o3_first = [[0.0; 4]; 3];
            let mut wrist_first = [0.0; 4];
            for (b3, sign) in [1.0, -1.0].into_iter().enumerate() {
                let slot = 2 * ip + b3;
                let t3 = Cs4 {
                    c: half.c,
                    s: half.s.map(|s| sign * s),
                };
                let e = Cs4 {
                    c: t3.c,
                    s: t3.s.map(|s| c2 * s),
                };
                let (mut bx, mut by) = ([0.0; 4], [0.0; 4]);
                for p in 0..4 {
                    bx[p] = a[2] + a[3] * e.c[p];
                    by[p] = a[3] * e.s[p];
                }
                let (b, ok_b) = unit(&bx, &by, 0.0);
                let t2 = sub(&xy, &b);
                for p in 0..4 {
                    bad[p] |= !(ok_xy[p] & ok_b[p]);
                }
                let t4c = sub(&sub(&phi, &t2), &e);
                let t4 = Cs4 {
                    c: t4c.c,
                    s: t4c.s.map(|s| c23 * s),
                };
                let th = [t1, &t2, &t3, &t4, t5, &t6];
                // The atan2 inputs (the layout at `ys`).
                if b3 == 0 {
                    if ip % 2 == 0 {
                        for (n, j) in [0, 4].into_iter().enumerate() {
                            put(&mut ys, 2 * n + ip / 2, &th[j].s);
                            put(&mut xs, 2 * n + ip / 2, &th[j].c);
                        }
                    }
                    for (n, j) in [5, 2].into_iter().enumerate() {
                        put(&mut ys, 4 + 4 * n + ip, &th[j].s);
                        put(&mut xs, 4 + 4 * n + ip, &th[j].c);
                    }
                }
                put(&mut ys, 12 + slot, &t2.s);
                put(&mut xs, 12 + slot, &t2.c);
                put(&mut ys, 20 + slot, &t4.s);
                put(&mut xs, 20 + slot, &t4.c);
                // The check: the whole chain (axes and points for det J̃), the residual;
                // frame 1 is the θ1 root's. The second elbow takes frames 4 on, its
                // residual and det J̃'s wrist factor from the first (see
                // `super::check_lanes`; θ2 free is irregular here).
                let f1 = &frame1[ip / 2];
                let f2 = lanes::stepped(f1, &self.links[1], &t2.c, &t2.s);
                if b3 == 1 {
                    let o2 = lanes::stepped_origin(&f2, &self.links[2]);
                    out.residual[slot] = out.residual[slot - 1];
                    for p in 0..4 {
                        let n = [f2.0[2][0][p], f2.0[2][1][p], f2.0[2][2][p]];
                        let o1 = [f2.1[0][p], f2.1[1][p], f2.1[2][p]];
                        let o2 = [o2[0][p], o2[1][p], o2[2][p]];
                        let o3 = [o3_first[0][p], o3_first[1][p], o3_first[2][p]];
                        let planar = triple(&n, &sub3(&o1, &o2), &sub3(&o1, &o3)) * (inv_l * inv_l);
                        det[slot][p] = self.c3 * planar * wrist_first[p];
                    }
                    continue;
                }
                let mut z = [[[0.0; 4]; 3]; 6];
                let mut o = [[[0.0; 4]; 3]; 6];
                (z[0], o[0]) = (f1.0[2], f1.1);
                (z[1], o[1]) = (f2.0[2], f2.1);
                let mut f = f2;
                for j in 2..6 {
                    lanes::step(&mut f, &self.links[j], &th[j].c, &th[j].s);
                    z[j] = f.0[2];
                    o[j] = f.1;
                }
                lanes::with_tool(robot, &mut f);
                let (res, small) = goal.residuals(robot.scale(), &f);
                out.residual[slot] = res;
                o3_first = o[3];
                for p in 0..4 {
                    bad[p] |= !small[p];
                    let axis = |j: usize| [z[j][0][p], z[j][1][p], z[j][2][p]];
                    let point = |j: usize| [o[j][0][p], o[j][1][p], o[j][2][p]];
                    let n = axis(1);
                    let (o1, o2, o3, o4) = (point(1), point(2), point(3), point(4));
                    let planar = triple(&n, &sub3(&o1, &o2), &sub3(&o1, &o3)) * (inv_l * inv_l);
                    let (z0, z4, z5) = (axis(0), axis(4), axis(5));
                    let a0 = triple(&n, &z0, &sub3(&o4, &point(0))) * inv_l;
                    let a5 = triple(&n, &z5, &sub3(&o4, &point(5))) * inv_l;
                    wrist_first[p] = a0 * triple(&n, &z4, &z5) + a5 * triple(&n, &z0, &z4);
                    det[slot][p] = self.c3 * planar * wrist_first[p];
                }
            }
        }
        for ip in 0..4 {
            for p in 0..4 {
                irregular[p] |= (present[ip][p] & bad[ip][p]) | (live6[ip][p] & free6s[ip][p]);
            }
        }

        let ang = crate::trig::atan2_lanes(&ys, &xs);
        let at = |i: usize| -> L4 { [ang[4 * i], ang[4 * i + 1], ang[4 * i + 2], ang[4 * i + 3]] };
        // θ[joint][4·slot + pose].
        let mut theta = [[0.0; 32]; 6];
        for slot in 0..8 {
            let ip = slot / 2;
            let sign = if slot % 2 == 0 { 1.0 } else { -1.0 };
            // θ5 of pair 2·b1 + 1 is that of 2·b1 negated: atan2 is odd in y, so this
            // is its atan2 exactly (its inputs are finite: `unit`'s or (1, 0)).
            let sign5 = if ip % 2 == 0 { 1.0 } else { -1.0 };
            let (t1, t5, t6, t3) = (at(ip / 2), at(2 + ip / 2), at(4 + ip), at(8 + ip));
            let (t2, t4) = (at(12 + slot), at(20 + slot));
            for p in 0..4 {
                let lane = 4 * slot + p;
                theta[0][lane] = t1[p];
                theta[4][lane] = sign5 * t5[p];
                theta[5][lane] = t6[p];
                // θ3 = ±h (atan2 is odd in y: the negation, exactly).
                theta[2][lane] = sign * t3[p];
                theta[1][lane] = t2[p];
                theta[3][lane] = t4[p];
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
            &present,
            irregular,
            out,
        );
    }
}

#[cfg(test)]
mod tests {
    use crate::ik::closed::rows::testing::{agrees_bit_for_bit, mounted};
    use crate::ik::{IkModel, Solver, SolverKind};
    use crate::{models, Convention, Frame, Robot, RobotSpec};

    /// The UR5, a UR10, both with base, tool and offsets, and random arms with axes
    /// 2–4 parallel (a5 = 0, twists of either sign).
    fn arms() -> Vec<Robot> {
        let mut next = crate::ik::test_uniform(0x2F8D_0C55_AE13_77B1);
        let h = std::f64::consts::FRAC_PI_2;
        let mut ur10 = RobotSpec::new(
            Convention::Standard,
            [h, 0.0, 0.0, h, -h, 0.0],
            [0.0, -0.612, -0.5723, 0.0, 0.0, 0.0],
            [0.1273, 0.0, 0.0, 0.163941, 0.1157, 0.0922],
        );
        ur10.name = "ur10".into();
        let mut specs = vec![models::ur5(), ur10];
        for k in 0..2 {
            specs.push(mounted(&specs[k]));
        }
        for k in 0..6 {
            let mut alpha: [f64; 6] = std::array::from_fn(|_| 3.0 * next());
            let a: [f64; 6] = std::array::from_fn(|_| next());
            let d: [f64; 6] = std::array::from_fn(|_| next());
            alpha[2] = if k % 2 == 0 {
                0.0
            } else {
                std::f64::consts::PI
            };
            alpha[3] = if k % 3 == 0 {
                0.0
            } else {
                std::f64::consts::PI
            };
            let mut a = a;
            a[5] = 0.0;
            let mut s = RobotSpec::new(Convention::Modified, alpha, a, d);
            s.tool = Frame::translation(0.0, 0.0, 0.2) * Frame::rot_z(next());
            specs.push(s);
        }
        // A round-off UR5 (issue 17): axes 2–4 parallel only to 2e-14 … 3e-14 rad; its
        // rows are regular (residuals within its polish floor, `closed::deviation`).
        let mut s = models::ur5();
        (s.alpha[1], s.alpha[2]) = (3e-14, -2e-14);
        s.name = "ur5 round-off".into();
        specs.push(s);
        specs.into_iter().map(|s| Robot::new(s).unwrap()).collect()
    }

    /// Four at a time equals one by one, bit for bit, on every row, and the four-pose
    /// path is what ran for most rows.
    #[test]
    fn four_at_a_time_equals_one_by_one_bit_for_bit() {
        let mut next = crate::ik::test_uniform(0x94D0_49BB_1331_11EB);
        let mut total_regular = 0;
        for robot in arms() {
            let model = IkModel::new(&robot);
            let Ok(solver) = Solver::new(&model, SolverKind::Parallel) else {
                panic!("{}: not a parallel-axes arm", robot.name());
            };
            let Some(arm) = model.parallel_arm() else {
                panic!("{}: no parallel arm", robot.name());
            };
            assert!(arm.has_solve4(), "{}", robot.name());
            let regular = agrees_bit_for_bit(&robot, arm, solver, 2003, &mut next);
            let builtin = robot.name() != "custom";
            assert!(
                !builtin || regular > 2003 / 2,
                "{}: only {regular} regular rows",
                robot.name()
            );
            total_regular += regular;
        }
        assert!(total_regular > 7500, "{total_regular} regular rows");
    }
}
