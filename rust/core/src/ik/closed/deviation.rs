//! How far an arm is from the exactly special geometry its closed form solves, and
//! the polish floor that deviation sets.
//!
//! The classification counts lengths below `LENGTH_TOL·L` as zero and twists within
//! `ANGLE_TOL` of 0 or π as parallel, and each closed form then solves the *snapped*
//! arm (those lengths zero, those twists exact). A real robot file carries round-off
//! there: the Kinova Jaco URDF converted to DH has wrist offsets of 2e-14 … 5e-13 m
//! and sin α2 ≈ 2.1e-13 (issue 17). The snapped arm's exact solution is then off the
//! true arm's by the perturbation of its forward kinematics, which is bounded by the
//! snapped lengths themselves (each a translation of that length inside the chain:
//! the flange moves by at most its size, the orientation not at all) plus, for each
//! snapped twist ε, a rotation by ε about a line of the chain (orientation by ε, the
//! tool point by at most ε times its distance, ≤ L). In residual units
//! (`max(|Δp|, L·|Δω|)`, see [`polish`](crate::ik::polish)) the closed form's residual
//! is therefore at most `deviation = Σ snapped |length| + L · Σ snapped |sin α|` plus
//! its own rounding.
//!
//! The Newton polish (residuals above `POLISH_ABOVE·L`) exists to remove that
//! rounding; on a round-off arm every slot carries the deviation instead (measured on
//! the Jaco file: 4.0e-13 … 5e-13·L in 90% of the slots), and polishing all eight slots of
//! every pose cost 85× the closed form. Residuals up to [`FLOOR_PER_DEVIATION`] ×
//! the deviation are therefore left as they are (still FK-verified on the true arm,
//! reported, and far below the acceptance `ACCEPT·L`); the floor is capped at
//! [`FLOOR_CAP`]·L, and an arm whose floor would not exceed `POLISH_ABOVE·L` gets none,
//! so exactly special arms (and arms within rounding of one) are solved as before,
//! bit for bit.

use crate::ik::classify::ArmCase;
use crate::ik::solutions::POLISH_ABOVE;
use crate::robot::Link;

/// Residuals up to this multiple of the arm's deviation from its snapped geometry are
/// not polished: the deviation bounds the perturbation (module docs), the factor
/// leaves room for the closed form's own rounding on top of it.
pub(crate) const FLOOR_PER_DEVIATION: f64 = 4.0;

/// The polish floor is at most `FLOOR_CAP · L`: two orders below the acceptance
/// `ACCEPT · L`, so that a slot left unpolished is valid with a wide margin (the
/// four-pose kernels accept a slot at or below the floor without testing the
/// acceptance).
pub(crate) const FLOOR_CAP: f64 = 1e-11;

/// Deviation (length units) of a spherical-wrist arm of `case` from its snapped
/// geometry: the wrist offsets a4, a5, d5, and the arm case's snapped quantity (a1
/// for a shoulder-intersecting arm, `L·|sin α2|` for parallel axes 2, 3,
/// `L·|sin α1|` for a parallel shoulder); `scale` is `L = robot.scale()`.
pub(crate) fn spherical_deviation(links: &[Link; 6], case: ArmCase, scale: f64) -> f64 {
    let wrist = links[4].a.abs() + links[5].a.abs() + links[4].d.abs();
    let arm = match case {
        ArmCase::Parallel23 => scale * links[2].sa.abs(),
        ArmCase::ShoulderIntersecting => links[1].a.abs(),
        ArmCase::ShoulderParallel => scale * links[1].sa.abs(),
        ArmCase::Quartic => 0.0,
    };
    wrist + arm
}

/// Deviation (length units) of an arm with parallel axes 2, 3, 4 from its snapped
/// geometry: `L·(|sin α2| + |sin α3|)`, and a5 where the closed form takes it as zero
/// (`a5_zero`); `scale` is `L = robot.scale()`.
pub(crate) fn parallel_deviation(links: &[Link; 6], a5_zero: bool, scale: f64) -> f64 {
    let twists = scale * (links[2].sa.abs() + links[3].sa.abs());
    twists + if a5_zero { links[5].a.abs() } else { 0.0 }
}

/// The polish floor (length units) of an arm `deviation` from its snapped geometry:
/// `min(FLOOR_PER_DEVIATION · deviation, FLOOR_CAP · L)`, or 0 where that is not above
/// `POLISH_ABOVE · L` (the ordinary polish bar then decides alone).
pub(crate) fn polish_floor(deviation: f64, scale: f64) -> f64 {
    let floor = (FLOOR_PER_DEVIATION * deviation).min(FLOOR_CAP * scale);
    if floor > POLISH_ABOVE * scale {
        floor
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{models, Robot};

    #[test]
    fn exact_arms_have_no_floor() {
        for spec in [models::seed(), models::puma560(), models::irb2400()] {
            let robot = Robot::new(spec).unwrap();
            let model = crate::ik::IkModel::new(&robot);
            let arm = model.spherical_arm().expect("spherical");
            let dev = spherical_deviation(robot.links(), arm.case(), robot.scale());
            assert!(dev <= 1e-15 * robot.scale(), "{}: {dev}", robot.name());
            assert_eq!(polish_floor(dev, robot.scale()), 0.0);
        }
        let robot = Robot::new(models::ur5()).unwrap();
        let dev = parallel_deviation(robot.links(), true, robot.scale());
        assert!(dev <= 1e-15 * robot.scale(), "{dev}");
        assert_eq!(polish_floor(dev, robot.scale()), 0.0);
    }

    #[test]
    fn the_floor_is_the_deviation_times_four_up_to_the_cap() {
        let l = 2.0;
        assert_eq!(polish_floor(5e-13, l), 2e-12);
        // 4 · deviation at or below POLISH_ABOVE · L: none.
        assert_eq!(polish_floor(0.5e-13, l), 0.0);
        // Capped two orders below the acceptance.
        assert_eq!(polish_floor(1e-9, l), FLOOR_CAP * l);
    }
}
