//! Choosing among IK solutions (the paper's §II.D, made precise).
//!
//! For each valid solution, each joint is first moved to the 2π-equivalent nearest to
//! the reference (a revolute joint may reach a value either way round); with limits
//! on, the equivalent must lie inside `[lower, upper]`, else the solution is dropped
//! (rule a). Among the rest, the one with the lowest cost wins (ties: lowest slot):
//!
//! * [`Criterion::Distance`]: `√Σ (w_i Δq_i)²`, nearest to the reference (rule b:
//!   continuity, when the reference is the previous sample);
//! * [`Criterion::Time`]: `max_i |Δq_i| / v_max,i`, the duration of a synchronised
//!   joint move at full speed (rule c: minimum time).

use crate::error::{Error, Result};
use crate::ik::{flags, nearest_in_limits};
use crate::pool;
use crate::robot::Joints;
use rayon::prelude::*;
use std::f64::consts::PI;

/// Selection criterion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Criterion {
    /// Weighted Euclidean joint distance, weights ≥ 0.
    Distance(Joints),
    /// Minimum move time with joint speed limits (> 0).
    Time(Joints),
}

impl Criterion {
    /// The criterion called `name` (`"distance"`: weights, `"time"`: joint speed
    /// limits, six `params` either way); the error names the argument `criterion`.
    pub fn named(name: &str, params: Joints) -> Result<Self> {
        match name {
            "distance" => Ok(Criterion::Distance(params)),
            "time" => Ok(Criterion::Time(params)),
            other => Err(Error::InvalidArgument {
                param: "criterion",
                reason: format!("expected 'distance' or 'time', got {other:?}"),
            }),
        }
    }

    /// Validates the weights / speed limits.
    ///
    /// Costs must stay finite for joint moves up to [`MAX_MOVE`] rad (far beyond any
    /// joint range): `√6 · w · Δq ≤ f64::MAX` needs `w ≤ MAX / (√6 · 4e9) ≈ 1.8e298`,
    /// and `Δq / v ≤ f64::MAX` needs `v ≥ 4e9 / MAX ≈ 2.2e-299`; weights and speed
    /// limits beyond those bounds are refused.
    pub fn check(&self) -> Result<()> {
        let w_max = f64::MAX / (6f64.sqrt() * MAX_MOVE);
        let v_min = MAX_MOVE / f64::MAX;
        match self {
            Criterion::Distance(w) => {
                if let Some(i) = w.iter().position(|x| !(x.is_finite() && *x >= 0.0)) {
                    return Err(Error::InvalidArgument {
                        param: "weights",
                        reason: format!("joint {}: weight {} must be finite and >= 0", i + 1, w[i]),
                    });
                }
                if let Some(i) = w.iter().position(|x| *x > w_max) {
                    return Err(Error::InvalidArgument {
                        param: "weights",
                        reason: format!(
                            "joint {}: weight {:e} above {w_max:.2e} makes the costs overflow; \
                             only the ratios of the weights matter: scale them down",
                            i + 1,
                            w[i]
                        ),
                    });
                }
            }
            Criterion::Time(v) => {
                if let Some(i) = v.iter().position(|x| x.is_nan() || *x <= 0.0) {
                    return Err(Error::InvalidArgument {
                        param: "vmax",
                        reason: format!("joint {}: speed limit {} must be > 0", i + 1, v[i]),
                    });
                }
                if let Some(i) = v.iter().position(|x| *x < v_min) {
                    return Err(Error::InvalidArgument {
                        param: "vmax",
                        reason: format!(
                            "joint {}: speed limit {:e} below {v_min:.2e} makes the move \
                             times overflow; use a larger time unit",
                            i + 1,
                            v[i]
                        ),
                    });
                }
            }
        }
        Ok(())
    }

    #[inline]
    fn cost(&self, q: &Joints, r: &Joints) -> f64 {
        match self {
            Criterion::Distance(w) => {
                let plain = (0..6)
                    .map(|i| (w[i] * (q[i] - r[i])).powi(2))
                    .sum::<f64>()
                    .sqrt();
                // The squares overflow for w·Δq above ~1e154 (every cost inf: the
                // choice arbitrary) and lose everything below ~1e-154 (costs 0 or
                // subnormal): then the same norm with the weights scaled by the
                // largest one (≤ 1 each), times it. The ordinary path is the plain
                // sum, bit for bit as before.
                let tiny = f64::MIN_POSITIVE.sqrt();
                let exact_zero = || (0..6).all(|i| w[i] * (q[i] - r[i]) == 0.0);
                if plain.is_finite() && (plain >= tiny || plain == 0.0 && exact_zero()) {
                    return plain;
                }
                let wmax = w.iter().fold(0.0, |a: f64, b| a.max(*b));
                if wmax <= 0.0 {
                    return plain;
                }
                wmax * (0..6)
                    .map(|i| (w[i] / wmax * (q[i] - r[i])).powi(2))
                    .sum::<f64>()
                    .sqrt()
            }
            Criterion::Time(v) => (0..6)
                .map(|i| (q[i] - r[i]).abs() / v[i])
                .fold(0.0, f64::max),
        }
    }
}

/// Largest joint move (rad) whose cost must stay finite (see [`Criterion::check`]).
pub const MAX_MOVE: f64 = 4e9;

/// Joint limits for selection; `None` means unlimited (any 2π-equivalent).
pub type JointLimits<'a> = Option<(&'a Joints, &'a Joints)>;

/// The 2π-equivalent of `q` per joint nearest to `r` (inside the limits if given).
#[inline]
pub fn equivalent_near(q: &Joints, r: &Joints, limits: JointLimits<'_>) -> Option<Joints> {
    let mut out = [0.0; 6];
    for i in 0..6 {
        out[i] = match limits {
            Some((lo, hi)) => nearest_in_limits(q[i], lo[i], hi[i], r[i])?,
            None => q[i] + 2.0 * PI * ((r[i] - q[i]) / (2.0 * PI)).round(),
        };
    }
    Some(out)
}

/// The best of the `k` slots of one pose: `(joints, slot, cost)`, or `None` when no
/// valid slot qualifies. `q` holds k·6 values, `flag` k flag bytes.
pub fn best(
    q: &[f64],
    flag: &[u8],
    reference: &Joints,
    crit: &Criterion,
    limits: JointLimits<'_>,
) -> Option<(Joints, usize, f64)> {
    let mut best: Option<(Joints, usize, f64)> = None;
    for (slot, (qs, f)) in q.chunks_exact(6).zip(flag).enumerate() {
        if f & flags::VALID == 0 {
            continue;
        }
        let mut cand = [0.0; 6];
        cand.copy_from_slice(qs);
        let Some(e) = equivalent_near(&cand, reference, limits) else {
            continue;
        };
        let c = crit.cost(&e, reference);
        if best.is_none_or(|(_, _, bc)| c < bc) {
            best = Some((e, slot, c));
        }
    }
    best
}

/// Output of [`select_batch`] for N poses.
#[derive(Debug)]
pub struct Selection<'a> {
    /// N·6 chosen joint values (NaN where nothing qualifies).
    pub q: &'a mut [f64],
    /// N chosen slots (−1 where nothing qualifies).
    pub slot: &'a mut [i64],
    /// N costs (NaN where nothing qualifies).
    pub cost: &'a mut [f64],
}

/// Picks one solution per pose from N×K solutions. `reference` holds 6 values (one
/// reference for all) or N·6; with `sequential`, it holds 6 values, the reference of
/// the first pose, and each later pose's reference is the previous choice (a pose
/// with no qualifying solution keeps the previous reference).
#[allow(clippy::too_many_arguments)]
pub fn select_batch(
    q: &[f64],
    flag: &[u8],
    k: usize,
    reference: &[f64],
    sequential: bool,
    crit: &Criterion,
    limits: JointLimits<'_>,
    out: Selection<'_>,
) -> Result<()> {
    crit.check()?;
    if k == 0 || flag.len() % k != 0 || q.len() != flag.len() * 6 {
        return Err(Error::ShapeMismatch {
            what: "solutions",
            expected: "q of N·K·6 and flags of N·K values".into(),
            found: format!("{} and {} values (K = {k})", q.len(), flag.len()),
        });
    }
    let n = flag.len() / k;
    let per_row = reference.len() == 6 * n && !sequential && n != 1;
    if !(reference.len() == 6 || per_row) {
        return Err(Error::ShapeMismatch {
            what: "q_ref",
            expected: if sequential {
                "6 values (shape (6,))".into()
            } else {
                format!("6 or {} values (shape (6,) or (N, 6))", 6 * n)
            },
            found: format!("{} values", reference.len()),
        });
    }
    if let Some(i) = reference.iter().position(|x| !x.is_finite()) {
        return Err(Error::NonFinite {
            what: "q_ref",
            index: i / 6,
        });
    }
    if out.q.len() != 6 * n || out.slot.len() != n || out.cost.len() != n {
        return Err(Error::ShapeMismatch {
            what: "selection output",
            expected: format!("{} / {n} / {n} values", 6 * n),
            found: format!("{} / {} / {}", out.q.len(), out.slot.len(), out.cost.len()),
        });
    }
    let write =
        |pick: Option<(Joints, usize, f64)>, q: &mut [f64], s: &mut i64, c: &mut f64| match pick {
            Some((qq, slot, cost)) => {
                q.copy_from_slice(&qq);
                *s = slot as i64;
                *c = cost;
            }
            None => {
                q.fill(f64::NAN);
                *s = -1;
                *c = f64::NAN;
            }
        };
    let pick_of = |i: usize, r: &Joints| {
        best(
            &q[i * k * 6..(i + 1) * k * 6],
            &flag[i * k..(i + 1) * k],
            r,
            crit,
            limits,
        )
    };
    if sequential {
        // Each reference is the previous choice: one pass in order.
        let mut r = [0.0; 6];
        r.copy_from_slice(&reference[..6]);
        for i in 0..n {
            let pick = pick_of(i, &r);
            if let Some((qq, _, _)) = pick {
                r = qq;
            }
            write(
                pick,
                &mut out.q[6 * i..6 * i + 6],
                &mut out.slot[i],
                &mut out.cost[i],
            );
        }
        return Ok(());
    }
    // Independent poses: in parallel (chunks of a fixed size).
    const CHUNK: usize = 256;
    let Selection { q: oq, slot, cost } = out;
    let one = |c: usize, qo: &mut [f64], so: &mut [i64], co: &mut [f64]| {
        for (j, (s, cost)) in so.iter_mut().zip(co.iter_mut()).enumerate() {
            let i = c * CHUNK + j;
            let at = if per_row { 6 * i } else { 0 };
            let mut r = [0.0; 6];
            r.copy_from_slice(&reference[at..at + 6]);
            write(pick_of(i, &r), &mut qo[6 * j..6 * j + 6], s, cost);
        }
    };
    match pool::parallel(n > CHUNK) {
        Some(p) => p.install(|| {
            oq.par_chunks_mut(6 * CHUNK)
                .zip(slot.par_chunks_mut(CHUNK))
                .zip(cost.par_chunks_mut(CHUNK))
                .enumerate()
                .for_each(|(c, ((qo, so), co))| one(c, qo, so, co));
        }),
        None => {
            let chunks = oq.chunks_mut(6 * CHUNK).zip(slot.chunks_mut(CHUNK));
            for (c, ((qo, so), co)) in chunks.zip(cost.chunks_mut(CHUNK)).enumerate() {
                one(c, qo, so, co);
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn picks_the_wrapped_equivalent_and_respects_limits() {
        // Two solutions; the reference is near +π, the first solution near −π.
        let q = [
            -3.1, 0.0, 0.0, 0.0, 0.0, 0.0, //
            1.0, 0.0, 0.0, 0.0, 0.0, 0.0,
        ];
        let fl = [flags::VALID, flags::VALID];
        let r = [3.1, 0.0, 0.0, 0.0, 0.0, 0.0];
        let crit = Criterion::Distance([1.0; 6]);
        let (e, slot, c) = best(&q, &fl, &r, &crit, None).unwrap();
        assert_eq!(slot, 0);
        assert!((e[0] - (2.0 * PI - 3.1)).abs() < 1e-12 && c < 0.1);
        // With joint 1 limited to ±π, slot 0 must go the long way and slot 1 wins.
        let lo = [-PI; 6];
        let hi = [PI; 6];
        let (_, slot, _) = best(&q, &fl, &r, &crit, Some((&lo, &hi))).unwrap();
        assert_eq!(slot, 1);
    }

    #[test]
    fn huge_and_tiny_weights_still_order_the_solutions() {
        // Slot 1 is nearer (0.5 vs 1.0 rad on joint 1). With weights 3.9e153 the
        // plain squares overflow (every cost inf); with 1e-200 they vanish (every cost
        // 0). Expected costs by hand: w·Δ (one joint moves).
        let q = [
            1.0, 0.0, 0.0, 0.0, 0.0, 0.0, //
            0.5, 0.0, 0.0, 0.0, 0.0, 0.0,
        ];
        let fl = [flags::VALID, flags::VALID];
        let r = [0.0; 6];
        let huge = Criterion::Distance([1e299; 6]).check().unwrap_err();
        assert!(matches!(
            huge,
            Error::InvalidArgument {
                param: "weights",
                ..
            }
        ));
        let slow = Criterion::Time([1e-300; 6]).check().unwrap_err();
        assert!(matches!(slow, Error::InvalidArgument { param: "vmax", .. }));
        for w in [3.9e153, 1e-200, 1.0, 1e298] {
            let crit = Criterion::Distance([w; 6]);
            let (_, slot, c) = best(&q, &fl, &r, &crit, None).unwrap();
            assert_eq!(slot, 1, "w = {w}");
            assert!((c - 0.5 * w).abs() <= 1e-15 * 0.5 * w, "w = {w}: cost {c}");
        }
    }

    #[test]
    fn time_criterion_uses_the_slowest_joint() {
        let q = [
            0.5, 0.5, 0.0, 0.0, 0.0, 0.0, //
            0.0, 0.0, 0.9, 0.0, 0.0, 0.0,
        ];
        let fl = [flags::VALID, flags::VALID];
        let r = [0.0; 6];
        // Joint 3 is fast: moving it 0.9 rad takes 0.09 s; joints 1–2 take 0.5 s.
        let v = [1.0, 1.0, 10.0, 1.0, 1.0, 1.0];
        let (_, slot, c) = best(&q, &fl, &r, &Criterion::Time(v), None).unwrap();
        assert_eq!(slot, 1);
        assert!((c - 0.09).abs() < 1e-12);
        let (_, slot, _) = best(&q, &fl, &r, &Criterion::Distance([1.0; 6]), None).unwrap();
        assert_eq!(slot, 0);
    }

    #[test]
    fn sequential_references_follow_the_previous_choice() {
        // Pose 0 has a solution at 1.0 and 2.0; pose 1 at 1.9 and 1.1 (equal distance
        // from 1.5 but not from the previous choice 1.0).
        let mk = |a: f64, b: f64| [a, 0., 0., 0., 0., 0., b, 0., 0., 0., 0., 0.];
        let mut q = mk(1.0, 2.0).to_vec();
        q.extend_from_slice(&mk(1.9, 1.1));
        let fl = [flags::VALID; 4];
        let (mut oq, mut os, mut oc) = (vec![0.0; 12], vec![0i64; 2], vec![0.0; 2]);
        select_batch(
            &q,
            &fl,
            2,
            &[0.9, 0., 0., 0., 0., 0.],
            true,
            &Criterion::Distance([1.0; 6]),
            None,
            Selection {
                q: &mut oq,
                slot: &mut os,
                cost: &mut oc,
            },
        )
        .unwrap();
        assert_eq!(os, vec![0, 1]);
        assert!((oq[6] - 1.1).abs() < 1e-15);
    }

    #[test]
    fn bad_weights_and_shapes_are_errors() {
        assert!(Criterion::Distance([1.0, -1.0, 1.0, 1.0, 1.0, 1.0])
            .check()
            .is_err());
        assert!(Criterion::Time([1.0, 0.0, 1.0, 1.0, 1.0, 1.0])
            .check()
            .is_err());
        let (mut oq, mut os, mut oc) = (vec![0.0; 6], vec![0i64; 1], vec![0.0; 1]);
        let r = select_batch(
            &[0.0; 12],
            &[1, 1],
            2,
            &[0.0; 5],
            false,
            &Criterion::Distance([1.0; 6]),
            None,
            Selection {
                q: &mut oq,
                slot: &mut os,
                cost: &mut oc,
            },
        );
        assert!(r.is_err());
    }
}
