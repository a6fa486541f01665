//! The paper's improved method (§III.D), made precise: a cubic start from rest, a
//! B-spline middle once the speed reaches the switch level, and the mirror-image cubic
//! stop at the goal.
//!
//! The paper contrasts the cubic (slow start, steep middle) with the B-spline (fast
//! start and end, smooth constant-speed middle) and proposes to start with a
//! polynomial, switch to the B-spline when the speed reaches a set level, and finish
//! with a polynomial. Here every joint follows `q0 + Δ·s(t)` with one normalised
//! profile `s` (0 → 1), so the joints stay synchronised and a joint with `Δ = 0` stays
//! put. With duration `T`, `blend` `b` and `switch` `σ`:
//!
//! * ramp time `t_r = b·T` (each end), switch time `t_s = σ·t_r`, B-spline ramp
//!   `h = (1 − σ)·t_r`, cruise `L = T − 2 t_r`;
//! * cruise (peak) speed `V = 1 / (T − 2 t_r (1 + σ)/3)` (times `Δ`): this is what makes
//!   the distance come out at exactly 1, see below;
//! * **start** `[0, t_s]`: the cubic from rest `s = σV t³ / (3 t_s²)`: zero velocity and
//!   zero acceleration at `t = 0`, speed `σV` (the switch level) and acceleration
//!   `2V/t_r` at `t_s`;
//! * **middle** `[t_s, T − t_s]`: the clamped cubic B-spline with knots
//!   `[t_s ×4, t_s + h, T − t_s − h, (T − t_s) ×4]` whose velocity (a quadratic
//!   B-spline) has control points `[σV, V, V, V, σV]`: on its first span the speed rises
//!   along the parabola `V − (1 − σ)V (1 − y/h)²` from `σV` (slope `2V/t_r`, matching the
//!   cubic: C2 at the switch) to `V` with zero acceleration, then is exactly `V` (a
//!   B-spline with equally spaced control points is a straight line), then mirrors;
//! * **stop** `[T − t_s, T]`: `s = 1 − σV (T − t)³ / (3 t_s²)`.
//!
//! The ramp covers `V t_r (2 − σ)/3` (cubic `σ² V t_r / 3` plus B-spline ramp
//! `V h (2 + σ)/3`), so the total is `V (T − 2 t_r (1 + σ)/3) = 1`.
//!
//! Properties (tested): q, q', q'' continuous everywhere (C2; the jerk jumps at the
//! switch points unless σ = 1/2, where the profile is the symmetric constant-jerk
//! S-curve); zero velocity and acceleration at both ends; exactly constant speed `V·Δ`
//! on `[t_r, T − t_r]`; peak speed `V·Δ = Δ / (T (1 − 2b(1 + σ)/3))`, below the cubic's
//! `1.5·Δ/T` exactly when `b (1 + σ) < 1/2` (defaults σ = 1/2, b = 1/4: `4/3·Δ/T`). The
//! price is the peak acceleration `2VΔ/t_r` (10.7·Δ/T² at the defaults, against the
//! cubic's 6·Δ/T²) and the peak jerk `2VΔ/t_r² · max(1/σ, 1/(1 − σ))`.

use super::bspline::BSpline;
use super::builder::PpBuilder;
use super::pp::Pp;
use super::{check_duration, check_motion, check_span, check_vec, invalid};
use crate::error::Result;

/// Shape parameters of [`hybrid`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HybridParams {
    /// Switch level: the speed at which the cubic start hands over to the B-spline,
    /// as a fraction of the cruise (peak) speed; `0 < switch < 1`.
    pub switch: f64,
    /// Duration of each speed ramp (cubic + B-spline ramp) as a fraction of the
    /// duration; `0 < blend ≤ 1/2` (1/2: no cruise).
    pub blend: f64,
}

impl Default for HybridParams {
    fn default() -> Self {
        Self {
            switch: 0.5,
            blend: 0.25,
        }
    }
}

/// Timing of a hybrid move (see the module docs); speeds and accelerations are per
/// unit distance (multiply by `Δ`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HybridTiming {
    /// End of the cubic start `t_s`.
    pub switch_time: f64,
    /// End of the speed ramp `t_r` (start of the constant-speed phase).
    pub ramp_time: f64,
    /// Cruise (peak) speed `V`.
    pub cruise_speed: f64,
    /// Peak acceleration `2V / t_r` (at the switch points).
    pub peak_acceleration: f64,
}

impl HybridParams {
    /// Validates the parameters.
    pub fn check(&self) -> Result<()> {
        if !(self.switch > 0.0 && self.switch < 1.0) {
            return Err(invalid(
                "switch",
                format!(
                    "is the switch speed as a fraction of the cruise speed and must be in (0, 1), got {}",
                    self.switch
                ),
            ));
        }
        if !(self.blend > 0.0 && self.blend <= 0.5) {
            return Err(invalid(
                "blend",
                format!("is the ramp duration as a fraction of the duration and must be in (0, 0.5], got {}", self.blend),
            ));
        }
        Ok(())
    }

    /// The timing for a move of `duration` seconds.
    pub fn timing(&self, duration: f64) -> Result<HybridTiming> {
        self.check()?;
        check_duration("duration", duration, 3)?;
        let (sigma, tr) = (self.switch, self.blend * duration);
        // The ramps are cubic pieces of tr·σ and tr·(1 − σ) seconds: spans that the
        // coefficients must carry too (see `check_span`).
        check_span("blend", tr, 3)?;
        if sigma > 0.0 {
            check_span("switch", sigma * tr, 3)?;
        }
        if sigma < 1.0 {
            check_span("blend", tr - sigma * tr, 3)?;
        }
        // The knots t_s, t_r, T − t_r, T must stay distinct in float64: pieces shorter
        // than a few ulps of T vanish when added to it (blend 6.7e-72 over 2 s).
        let resolution = 8.0 * f64::EPSILON * duration;
        for (name, piece) in [("blend", tr - sigma * tr), ("switch", sigma * tr)] {
            if piece > 0.0 && piece < resolution {
                return Err(invalid(
                    name,
                    format!(
                        "gives a ramp piece of {piece:e} s, below float64's resolution of the \
                         {duration} s duration ({resolution:e} s)"
                    ),
                ));
            }
        }
        let v = 1.0 / (duration - 2.0 * tr * (1.0 + sigma) / 3.0);
        Ok(HybridTiming {
            switch_time: sigma * tr,
            ramp_time: tr,
            cruise_speed: v,
            peak_acceleration: 2.0 * v / tr,
        })
    }
}

/// The hybrid trajectory from `q0` to `qf` (length n) in `duration` seconds.
pub fn hybrid(q0: &[f64], qf: &[f64], duration: f64, params: HybridParams) -> Result<Pp> {
    let n = q0.len();
    check_vec("q0", q0, n)?;
    check_vec("qf", qf, n)?;
    let tm = params.timing(duration)?;
    check_motion("duration", q0, qf, duration, 3)?;
    let (sigma, v, ts, tr) = (params.switch, tm.cruise_speed, tm.switch_time, tm.ramp_time);
    let h = tr - ts;
    let cruise = (duration - 2.0 * tr).max(0.0);
    let k3 = sigma * v / (3.0 * ts * ts);
    let dq: Vec<f64> = q0.iter().zip(qf).map(|(a, b)| b - a).collect();

    // Normalised control points of the B-spline middle (local time from t_s).
    let span = 2.0 * h + cruise;
    let knots = vec![0.0, 0.0, 0.0, 0.0, h, h + cruise, span, span, span, span];
    let vel = [sigma * v, v, v, v, sigma * v];
    let mut c = [0.0; 6];
    c[0] = k3 * ts * ts * ts;
    for i in 0..5 {
        c[i + 1] = c[i] + vel[i] * (knots[i + 4] - knots[i + 1]) / 3.0;
    }
    let mut control = Vec::with_capacity(6 * n);
    for ci in c {
        control.extend((0..n).map(|j| q0[j] + dq[j] * ci));
    }
    let middle = BSpline::new(3, knots, control, n)?.to_pp_as("duration")?;

    let mut b = PpBuilder::new(n, 4);
    let start: Vec<f64> = (0..n).flat_map(|j| [q0[j], 0.0, 0.0, dq[j] * k3]).collect();
    b.piece(0.0, ts, &start);
    let mut coefs = vec![0.0; 4 * n];
    for s in 0..middle.segments() {
        for j in 0..n {
            coefs[4 * j..4 * j + 4].copy_from_slice(middle.coef(s, j));
        }
        b.piece(ts + middle.breaks()[s], ts + middle.breaks()[s + 1], &coefs);
    }
    let t3 = duration - ts;
    let stop: Vec<f64> = (0..n)
        .flat_map(|j| {
            let d = dq[j];
            [
                q0[j] + d * (1.0 - k3 * ts * ts * ts),
                d * 3.0 * k3 * ts * ts,
                -d * 3.0 * k3 * ts,
                d * k3,
            ]
        })
        .collect();
    b.piece(t3, duration, &stop);
    b.finish(duration, "duration")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn c2_rest_to_rest_with_constant_cruise() {
        for (sigma, blend) in [(0.5, 0.25), (0.2, 0.1), (0.8, 0.4), (0.5, 0.5), (0.05, 0.3)] {
            let p = HybridParams {
                switch: sigma,
                blend,
            };
            let (q0, qf, t) = ([10.0, -3.0, 2.0], [70.0, 5.0, 2.0], 3.0);
            let pp = hybrid(&q0, &qf, t, p).unwrap();
            let jm = pp.jumps();
            assert!(
                jm[0] < 1e-12 && jm[1] < 1e-11 && jm[2] < 1e-9,
                "{sigma} {blend} {jm:?}"
            );
            let (q, qd, qdd, _) = pp.eval(0.0);
            assert_eq!(q, q0.to_vec());
            assert!(qd.iter().chain(&qdd).all(|v| v.abs() < 1e-12));
            let (q, qd, qdd, _) = pp.eval(t);
            for j in 0..3 {
                assert!((q[j] - qf[j]).abs() < 1e-12, "{sigma} {blend} {q:?}");
                assert!(
                    qd[j].abs() < 1e-11 && qdd[j].abs() < 1e-10,
                    "{qd:?} {qdd:?}"
                );
            }
            let tm = p.timing(t).unwrap();
            // Constant speed V·Δ during the cruise, and the switch speed at t_s.
            for i in 0..=10 {
                let s = tm.ramp_time + (t - 2.0 * tm.ramp_time) * i as f64 / 10.0;
                let (_, qd, qdd, _) = pp.eval(s);
                assert!((qd[0] - 60.0 * tm.cruise_speed).abs() < 1e-11, "{}", qd[0]);
                assert!(qdd[0].abs() < 1e-9);
            }
            let (_, qd, qdd, _) = pp.eval(tm.switch_time);
            assert!((qd[0] - sigma * 60.0 * tm.cruise_speed).abs() < 1e-11);
            assert!((qdd[0] - 60.0 * tm.peak_acceleration).abs() < 1e-9);
        }
    }

    #[test]
    fn peak_speed_below_the_cubic() {
        let p = HybridParams::default();
        let tm = p.timing(3.0).unwrap();
        assert!((tm.cruise_speed * 3.0 - 4.0 / 3.0).abs() < 1e-14);
        assert!(tm.cruise_speed * 3.0 < 1.5);
    }

    #[test]
    fn parameters_are_checked() {
        for (s, b) in [
            (0.0, 0.25),
            (1.0, 0.25),
            (0.5, 0.0),
            (0.5, 0.51),
            (f64::NAN, 0.2),
        ] {
            let e = hybrid(
                &[0.0],
                &[1.0],
                1.0,
                HybridParams {
                    switch: s,
                    blend: b,
                },
            )
            .unwrap_err();
            let msg = e.to_string();
            assert!(
                msg.contains(if s > 0.0 && s < 1.0 {
                    "blend"
                } else {
                    "switch"
                }),
                "{msg}"
            );
        }
    }
}
