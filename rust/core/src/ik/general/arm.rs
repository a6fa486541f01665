//! The general solver's arm-only data, computed once per arm: the normalised arm,
//! the pose-independent half of the equations, the deflation of the spurious roots,
//! the pencil regularity ρ and, for a nearly special arm, the snapped special arm
//! whose closed forms seed it.

use crate::frame::Frame;
use crate::ik::classify::classify;
use crate::ik::closed::ClosedForms;
use crate::ik::general::assembly::{Arm, Lhs, Reduced, Rhs};
use crate::ik::general::deflate;
use crate::ik::general::params::{decomp_iters, RHO_MIN, SNAP, SVD_EPS};
use crate::ik::general::recover;
use crate::robot::{Link, Robot};

/// The arm-only data of the general solver, computed once per robot (on first use,
/// [`IkModel::general_arm`](crate::ik::IkModel::general_arm)).
#[derive(Debug, Clone, PartialEq)]
pub struct GeneralArm {
    pub(crate) arm: Arm,
    pub(crate) lhs: Lhs,
    pub(crate) rho: f64,
    pub(crate) defl: Option<deflate::Deflation>,
    /// For a nearly special arm without a closed form: the snapped special arm that
    /// has one (see [`Prepared::snapped_seeds`](crate::ik::general::Prepared::snapped_seeds)).
    pub(crate) snapped: Option<Box<Snapped>>,
}

/// The special arm next to a nearly special one: its geometry and its closed forms
/// (see [`Prepared::snapped_seeds`](crate::ik::general::Prepared::snapped_seeds)).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Snapped {
    pub(crate) robot: Robot,
    pub(crate) closed: ClosedForms,
    /// A bound (length units) of how far the true arm's forward kinematics is from
    /// the snapped arm's at any joint vector: `Σ |Δa| + |Δd| + L·Σ |Δα|` over the
    /// snapped links (each snapped length a translation inside the chain, each
    /// snapped twist a rotation about a line of it; `closed::deviation`).
    pub(crate) deviation: f64,
}

impl GeneralArm {
    /// Prepares the arm-only matrices of the internal chain `links` (scale `l`) and
    /// measures the pencil regularity ρ.
    pub fn new(links: &[Link; 6], l: f64) -> Self {
        let mut g = Self::unchecked(links, l);
        g.rho = g.regularity();
        if g.rho < RHO_MIN {
            g.snapped = snapped_arm(links, l);
        }
        g
    }

    /// As [`GeneralArm::new`] without the regularity measurement (ρ = 1).
    pub fn unchecked(links: &[Link; 6], l: f64) -> Self {
        let arm = Arm::from_links(links, l);
        let lhs = Lhs::new(&arm);
        let defl = deflate::Deflation::new(&lhs);
        Self {
            arm,
            lhs,
            rho: 1.0,
            defl,
            snapped: None,
        }
    }

    /// The arm-only deflating subspace of the spurious roots ±i (`None`: the solver
    /// works on the full 24×24 pencil).
    #[cfg(test)]
    pub(crate) fn deflation(&self) -> Option<&deflate::Deflation> {
        self.defl.as_ref()
    }

    /// The normalised arm.
    pub fn arm(&self) -> &Arm {
        &self.arm
    }

    /// Pencil regularity ρ: the minimum over two fixed test poses of the maximum over
    /// two fixed complex points x0 of σ_min/σ_max of `M(x0)`. About 1e-17 for special
    /// arms (singular pencil: spherical wrist, three parallel axes), 1e-6…1e-2 for
    /// general ones.
    pub fn regularity(&self) -> f64 {
        use nalgebra::{Complex, SMatrix};
        let qs = [
            [0.31, -0.72, 1.13, 0.47, -1.29, 0.83],
            [-1.9, 0.6, -0.4, 2.2, 0.9, -2.7],
        ];
        let x0s = [Complex::new(0.37, 0.81), Complex::new(-0.64, 0.29)];
        let mut rho = f64::INFINITY;
        for q in qs {
            let mut tp = Frame::IDENTITY;
            for i in 0..6 {
                tp = tp * recover::link(&self.arm, i, q[i]);
            }
            let red = Reduced::new(&self.lhs, &Rhs::new(&self.lhs, &tp));
            let pen = red.pencil(0.0);
            let mut best: f64 = 0.0;
            for x0 in x0s {
                let m = SMatrix::<Complex<f64>, 12, 12>::from_fn(|i, j| {
                    (x0 * pen[0][i][j] + pen[1][i][j]) * x0 + pen[2][i][j]
                });
                // A matrix whose SVD does not converge (NaN or inf entries) counts
                // as singular at this point.
                let Some(svd) = m.try_svd(false, false, SVD_EPS, decomp_iters(12)) else {
                    continue;
                };
                let sv = svd.singular_values;
                let r = sv[11] / sv[0];
                if r.is_finite() {
                    best = best.max(r);
                }
            }
            rho = rho.min(best);
        }
        rho
    }

    /// The pencil regularity measured when the robot was built.
    pub fn rho(&self) -> f64 {
        self.rho
    }

    /// True when the pencil is singular (special geometry): every pose goes to the
    /// fallback.
    pub fn is_special(&self) -> bool {
        self.rho < RHO_MIN
    }
}

/// The special arm next to `links` (lengths below [`SNAP`]·L zeroed, twists within
/// [`SNAP`] of 0 or π snapped), when snapping changes something and the result has
/// a closed form; identity base and tool, the same joint offsets.
fn snapped_arm(links: &[Link; 6], l: f64) -> Option<Box<Snapped>> {
    use std::f64::consts::PI;
    let snap_len = |x: f64| if x.abs() < SNAP * l { 0.0 } else { x };
    let snap_ang = |x: f64| {
        let k = (x / PI).round();
        if (x - k * PI).abs() < SNAP {
            k * PI
        } else {
            x
        }
    };
    let alpha = links.map(|k| snap_ang(k.alpha));
    let a = links.map(|k| snap_len(k.a));
    let d = links.map(|k| snap_len(k.d));
    let changed =
        (0..6).any(|i| alpha[i] != links[i].alpha || a[i] != links[i].a || d[i] != links[i].d);
    if !changed {
        return None;
    }
    let mut spec = crate::robot::RobotSpec::new(crate::robot::Convention::Modified, alpha, a, d);
    spec.offset = links.map(|k| k.offset);
    let robot = Robot::new(spec).ok()?;
    let closed = ClosedForms::new(&robot, &classify(robot.links(), robot.scale()));
    let deviation = (0..6)
        .map(|i| {
            (a[i] - links[i].a).abs()
                + (d[i] - links[i].d).abs()
                + l * (alpha[i] - links[i].alpha).abs()
        })
        .sum();
    closed.any().then(|| {
        Box::new(Snapped {
            robot,
            closed,
            deviation,
        })
    })
}
