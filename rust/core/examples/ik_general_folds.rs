//! Scan of the general solver on calibrated arms at and near their folds (issue 16).
//!
//! `cargo run --release --example ik_general_folds -- [POSES] [DRAWS]` (default 10
//! and 3; `folds old …` runs the same without the near route). Arms: the Puma 560,
//! the IRB 2400 and the UR5 with every DH parameter moved by 1e-7, 1e-6, 1e-5 and
//! 1e-4 (rad, or ·L; the bench's `calibrated_arm`), `DRAWS` random tables each.
//! Sets, derived on the nominal arm and found on the true (calibrated) one as a
//! sign change of `det J̃` along the set's joint (bisection to adjacent floats):
//! - `elbow`: θ3 where the planar chain (a2, u'_xy) of axes 2, 3 is stretched or
//!   folded, `θ3 = −atan2(u'_y, u'_x)` and + π (`tests/singular_cases.py`), u' the
//!   wrist point in frame 3;
//! - `wrist`: θ5 ∈ {0, π};
//! - `shoulder`: a root of `det J̃` along θ2 (the wrist centre on axis 1 for the IRB
//!   2400, on the shoulder cylinder for the Puma and the UR5), from a 361-point scan.
//!
//! Each set point moves by δ ∈ {0, 1e-8, 1e-6, 1e-4, 1e-3} rad (random sign) along
//! its joint; the pose is FK of the true arm. Per arm × set × δ × error: poses tried,
//! no solution, q's branch missing (the harness's rule: a valid slot within
//! `max(1e-9, 1e-13/σ_min(J̃(q)))` of q, and beyond 1e-7 joined to q by solutions,
//! `polish::on_valley`), a valid slot's residual not exact (above `ACCEPT·L`, or not
//! the reported one), the singular flag of the matched slot nearest q wrong against
//! `|det J̃|` (band 0.5–2 × `SINGULAR_DET`, and the status SINGULAR when that slot is
//! singular and inside the limits), and how many poses the near route certified.
//! Each failure goes to stderr with the arm's table and q. `SIXR_FOLDS_ARM`,
//! `SIXR_FOLDS_SET`, `SIXR_FOLDS_EPS` restrict the scan (the streams unchanged).

#[path = "../benches/common/arms.rs"]
#[allow(dead_code)]
mod arms;

use arms::{calibrated_spec, Lcg};
use sixr_core::ik::general::Path;
use sixr_core::ik::polish;
use sixr_core::ik::{flags, wrap, IkModel, Status, ACCEPT, SINGULAR_DET};
use sixr_core::{fk, Frame, Joints, Robot};
use std::f64::consts::PI;
use std::time::Instant;

const ARMS: [&str; 3] = ["puma560", "irb2400", "ur5"];
const EPS: [f64; 4] = [1e-7, 1e-6, 1e-5, 1e-4];
const SETS: [&str; 3] = ["elbow", "wrist", "shoulder"];
const DELTAS: [f64; 5] = [0.0, 1e-8, 1e-6, 1e-4, 1e-3];

/// `det J̃` (position rows over L) at q.
fn det(r: &Robot, q: &Joints) -> f64 {
    polish::residual_and_det(r, &Frame::default(), q).1
}

/// `det J̃` with joint `j` set to `x`.
fn det_at(r: &Robot, q: &Joints, j: usize, x: f64) -> f64 {
    let mut y = *q;
    y[j] = x;
    det(r, &y)
}

/// A root of `det J̃` along joint `j` in `[lo, hi]` (opposite signs at the ends),
/// by bisection to adjacent floats.
fn bisect(r: &Robot, q: &Joints, j: usize, mut lo: f64, mut hi: f64) -> f64 {
    let mut flo = det_at(r, q, j, lo);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        let fm = det_at(r, q, j, mid);
        if fm == 0.0 {
            return mid;
        }
        if (fm < 0.0) == (flo < 0.0) {
            lo = mid;
            flo = fm;
        } else {
            hi = mid;
        }
    }
    if det_at(r, q, j, lo).abs() <= det_at(r, q, j, hi).abs() {
        lo
    } else {
        hi
    }
}

/// The root of `det J̃` along joint `j` nearest `v` (within 0.05 rad), by a bracket
/// widened from 1e-12 by factors of 2.
fn root_near(r: &Robot, q: &Joints, j: usize, v: f64) -> Option<f64> {
    let f0 = det_at(r, q, j, v);
    if f0 == 0.0 {
        return Some(v);
    }
    let mut w = 1e-12;
    while w < 0.05 {
        if (det_at(r, q, j, v + w) < 0.0) != (f0 < 0.0) {
            return Some(bisect(r, q, j, v, v + w));
        }
        if (det_at(r, q, j, v - w) < 0.0) != (f0 < 0.0) {
            return Some(bisect(r, q, j, v - w, v));
        }
        w *= 2.0;
    }
    None
}

/// Roots of `det J̃` along θ2 (361-point scan of [−π, π], then bisection).
fn shoulder_roots(r: &Robot, q: &Joints) -> Vec<f64> {
    let n = 361;
    let x = |k: usize| -PI + 2.0 * PI * k as f64 / (n - 1) as f64;
    let mut out = Vec::new();
    let mut prev = det_at(r, q, 1, x(0));
    for k in 1..n {
        let f = det_at(r, q, 1, x(k));
        if (f < 0.0) != (prev < 0.0) {
            out.push(bisect(r, q, 1, x(k - 1), x(k)));
        }
        prev = f;
    }
    out
}

/// The set's nominal joint values (q, offsets removed) on the nominal arm `nom`.
fn nominal_values(nom: &Robot, set: &str) -> Vec<f64> {
    let l = nom.links();
    match set {
        "elbow" => {
            // u' = the wrist point in frame 3: the origin of X4 Tz(d4).
            let (uy, ux) = (-l[3].sa * l[3].d, l[3].a);
            let t3 = -uy.atan2(ux);
            vec![wrap(t3 - l[2].offset), wrap(t3 + PI - l[2].offset)]
        }
        "wrist" => vec![wrap(-l[4].offset), wrap(PI - l[4].offset)],
        _ => Vec::new(),
    }
}

/// Failure counts of one cell.
#[derive(Default, Clone, Copy)]
struct Cell {
    tried: usize,
    none: usize,
    missing: usize,
    residual: usize,
    flag: usize,
    certified: usize,
}

impl Cell {
    fn failed(&self) -> usize {
        self.none + self.missing + self.residual + self.flag
    }
}

/// The checks of the module docs on the pose of `q`: (no solution, q's branch
/// missing, residual, flag, certified).
fn check(r: &Robot, p: &sixr_core::ik::general::Prepared<'_>, q: &Joints) -> [bool; 5] {
    let t = fk::forward(r, q);
    let found = p.solve_set(&t);
    let certified = found.path == Path::Near;
    let sol = p.write(&found);
    let l = r.scale();
    let tol = (1e-13 / polish::sigma_min(r, q)).max(1e-9);
    let mut bad_res = false;
    let mut best: Option<(f64, usize)> = None;
    for (k, qs) in sol.valid() {
        let res = polish::residual(r, &t, qs);
        bad_res |= res > ACCEPT * l * (1.0 + 1e-9) || (res - sol.residual[k]).abs() > 1e-12 * l;
        let dq: Joints = std::array::from_fn(|j| wrap(qs[j] - q[j]));
        let d = dq.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let matched = d <= tol && (d <= 1e-7 || polish::on_valley(r, &t, q, &dq));
        if matched && best.is_none_or(|(b, _)| d < b) {
            best = Some((d, k));
        }
    }
    let mut bad_flag = false;
    if let Some((_, k)) = best {
        let dm = det(r, &sol.q[k]).abs();
        let flagged = sol.flags[k] & flags::SINGULAR != 0;
        let inside = sol.flags[k] & flags::IN_LIMITS != 0;
        bad_flag = (dm < 0.5 * SINGULAR_DET && !flagged)
            || (dm > 2.0 * SINGULAR_DET && flagged)
            || (dm < 0.5 * SINGULAR_DET && inside && sol.status != Status::Singular);
    }
    let none = sol.count() == 0;
    [none, !none && best.is_none(), bad_res, bad_flag, certified]
}

fn main() {
    let mut args = std::env::args().skip(1).peekable();
    let old = args.peek().is_some_and(|a| a == "old");
    if old {
        args.next();
    }
    let poses: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(10);
    let draws: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(3);
    let only_arm = std::env::var("SIXR_FOLDS_ARM").ok();
    let only_set = std::env::var("SIXR_FOLDS_SET").ok();
    let only_eps: Option<f64> = std::env::var("SIXR_FOLDS_EPS")
        .ok()
        .and_then(|s| s.parse().ok());
    let mut total = Cell::default();
    for (ai, name) in ARMS.iter().enumerate() {
        let Some(nom) = sixr_core::models::by_name(name).and_then(|s| Robot::new(s).ok()) else {
            continue;
        };
        for (ei, eps) in EPS.iter().enumerate() {
            // cells[set][δ], summed over the draws; solve time per pose.
            let mut cells = [[Cell::default(); DELTAS.len()]; SETS.len()];
            let mut time = 0.0;
            let mut g = Lcg(0x5EED_0000 + 100 * ai as u64 + ei as u64);
            for draw in 0..draws {
                let Some(spec) = calibrated_spec(name, *eps, &mut g) else {
                    continue;
                };
                let skip = only_arm.as_deref().is_some_and(|a| a != *name)
                    || only_eps.is_some_and(|e| e != *eps);
                let Ok(r) = Robot::new(spec.clone()) else {
                    continue;
                };
                if skip {
                    continue;
                }
                let model = IkModel::new(&r);
                let p = if old {
                    model.general_solver().without_near_route()
                } else {
                    model.general_solver()
                };
                let mut shown = false;
                for (si, set) in SETS.iter().enumerate() {
                    if only_set.as_deref().is_some_and(|s| s != *set) {
                        continue;
                    }
                    let j = match *set {
                        "elbow" => 2,
                        "wrist" => 4,
                        _ => 1,
                    };
                    let vals = nominal_values(&nom, set);
                    let mut gp =
                        Lcg(0xF01D + 1000 * (ai * 10 + ei) as u64 + 97 * draw as u64 + si as u64);
                    let mut made = 0;
                    for _ in 0..6 * poses {
                        if made == poses {
                            break;
                        }
                        let mut q: Joints = std::array::from_fn(|_| gp.next() * PI);
                        let pick = (0.5 * (gp.next() + 1.0) * 2.0).min(1.999) as usize;
                        let root = if vals.is_empty() {
                            let roots = shoulder_roots(&r, &q);
                            if roots.is_empty() {
                                continue;
                            }
                            let k = ((0.5 * (gp.next() + 1.0)) * roots.len() as f64) as usize;
                            roots.get(k.min(roots.len() - 1)).copied()
                        } else {
                            root_near(&r, &q, j, vals[pick.min(vals.len() - 1)])
                        };
                        let Some(root) = root else {
                            continue;
                        };
                        made += 1;
                        for (di, delta) in DELTAS.iter().enumerate() {
                            let side = if gp.next() < 0.0 { -1.0 } else { 1.0 };
                            q[j] = root + side * delta;
                            let t0 = Instant::now();
                            let [none, missing, bad_res, bad_flag, cert] = check(&r, &p, &q);
                            time += t0.elapsed().as_secs_f64();
                            let c = &mut cells[si][di];
                            c.tried += 1;
                            c.none += usize::from(none);
                            c.missing += usize::from(missing);
                            c.residual += usize::from(bad_res);
                            c.flag += usize::from(bad_flag);
                            c.certified += usize::from(cert);
                            if none || missing || bad_res || bad_flag {
                                if !shown {
                                    eprintln!(
                                        "{name} {eps:e} draw {draw}: alpha {:?} a {:?} d {:?} offset {:?}",
                                        spec.alpha, spec.a, spec.d, spec.offset
                                    );
                                    shown = true;
                                }
                                eprintln!(
                                    "  {name} {eps:e} draw {draw} {set} δ {delta:e}: none {none} missing {missing} \
                                     residual {bad_res} flag {bad_flag} certified {cert}; q {q:?}"
                                );
                            }
                        }
                    }
                }
            }
            let mut n = 0;
            for (si, set) in SETS.iter().enumerate() {
                for (di, delta) in DELTAS.iter().enumerate() {
                    let c = cells[si][di];
                    if c.tried == 0 {
                        continue;
                    }
                    n += c.tried;
                    println!(
                        "{name:8} {eps:5.0e} {set:8} δ {delta:5.0e}: tried {:3}, failed {:3} \
                         (none {}, missing {}, residual {}, flag {}), certified {}",
                        c.tried,
                        c.failed(),
                        c.none,
                        c.missing,
                        c.residual,
                        c.flag,
                        c.certified
                    );
                    total.tried += c.tried;
                    total.none += c.none;
                    total.missing += c.missing;
                    total.residual += c.residual;
                    total.flag += c.flag;
                    total.certified += c.certified;
                }
            }
            if n > 0 {
                println!(
                    "{name:8} {eps:5.0e}: {n} poses, {:.0} µs per pose (solve and checks)",
                    time * 1e6 / n as f64
                );
            }
        }
    }
    println!(
        "total: tried {}, failed {} (none {}, missing {}, residual {}, flag {}), certified {}",
        total.tried,
        total.failed(),
        total.none,
        total.missing,
        total.residual,
        total.flag,
        total.certified
    );
}
