//! The arms and poses of the general solver's bench (`benches/ik_general.rs`) and
//! its profiling driver (`examples/ik_general_profile.rs`, whose `dump` is the
//! bit-identity reference of the general solver): random general arms from a fixed
//! LCG stream (no rand dependency) and the Manocha–Canny 16-solution pose.

use sixr_core::{fk, Convention, Frame, Robot, RobotSpec};
use std::f64::consts::PI;

/// Deterministic pseudo-random numbers in [−1, 1).
pub(crate) struct Lcg(pub(crate) u64);

impl Lcg {
    pub(crate) fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

/// A random modified-DH arm with every |α| in [0.2, π − 0.2] and |a|, |d| in
/// [0.05, 1], and a fixed tool.
pub(crate) fn random_arm(g: &mut Lcg) -> Option<Robot> {
    let mut nz = |lo: f64, hi: f64| {
        let x = g.next();
        x.signum() * (lo + (hi - lo) * x.abs())
    };
    let alpha = std::array::from_fn(|_| nz(0.2, PI - 0.2));
    let a = std::array::from_fn(|_| nz(0.05, 1.0));
    let d = std::array::from_fn(|_| nz(0.05, 1.0));
    let mut s = RobotSpec::new(Convention::Modified, alpha, a, d);
    s.tool = Frame::rot_x(0.4) * Frame::translation(0.05, -0.02, 0.1);
    Robot::new(s).ok()
}

/// A calibrated industrial arm: the built-in `name` (seed, puma560, ur5, irb2400)
/// with every twist and joint offset moved by `eps·U(−1, 1)` rad and every length
/// by `eps·U(−1, 1)·L` (nearly special: classified general).
#[allow(dead_code)] // used by the bench, not by the profiling driver
pub(crate) fn calibrated_arm(name: &str, eps: f64, g: &mut Lcg) -> Option<Robot> {
    Robot::new(calibrated_spec(name, eps, g)?).ok()
}

/// The table of [`calibrated_arm`] (the same draws from `g`).
#[allow(dead_code)] // used by the fold scan, not by the bench
pub(crate) fn calibrated_spec(name: &str, eps: f64, g: &mut Lcg) -> Option<RobotSpec> {
    let mut s = sixr_core::models::by_name(name)?;
    let l: f64 = s.a.iter().chain(&s.d).map(|x| x.abs()).sum();
    for i in 0..6 {
        s.alpha[i] += g.next() * eps;
        s.offset[i] += g.next() * eps;
        s.a[i] += g.next() * eps * l;
        s.d[i] += g.next() * eps * l;
    }
    Some(s)
}

/// The Manocha–Canny arm and its pose with 16 real solutions.
pub(crate) fn manocha_canny() -> Option<(Robot, Frame)> {
    let deg = PI / 180.0;
    let r = Robot::new(RobotSpec::new(
        Convention::Standard,
        [90.0, 1.0, 90.0, 1.0, 90.0, 1.0].map(|x| x * deg),
        [0.3, 1.0, 0.0, 1.5, 0.0, 0.0],
        [0.0, 0.0, 0.2, 0.0, 0.0, 0.0],
    ))
    .ok()?;
    let q = [
        -96.282174, -6.271594, 179.968920, 38.482593, 52.552947, -39.403227,
    ]
    .map(|x| x * deg);
    let t = fk::forward(&r, &q);
    Some((r, t))
}
