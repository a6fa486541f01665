//! The closed-form solvers: the spherical-wrist ([`spherical`]) and the
//! three-parallel-axes ([`parallel`]) families, and [`ClosedForms`], the set of them
//! prepared for one arm (part of an [`IkModel`](super::IkModel), and of the general
//! solver's snapped arm, whose closed-form solutions seed a nearly special arm).
//!
//! One pose goes down this path: `dispatch` reads it and runs the family's
//! `solve_impl` (eight candidates in lanes, checked by `lanes`), then `finish`
//! turns the candidates into slots. Batches take `rows`, which runs the
//! families' four-pose kernels (`four`) on regular groups of poses.

pub(crate) mod deviation;
pub(crate) mod dispatch;
pub(crate) mod finish;
pub(crate) mod four;
pub(crate) mod lanes;
pub mod parallel;
pub(crate) mod rows;
pub mod spherical;

use crate::frame::Frame;
use crate::ik::classify::Geometry;
use crate::ik::solutions::{IkOptions, Solutions, Status};
use crate::robot::{Joints, Robot};
use dispatch::{solve_dispatch, PoseIn};
use parallel::ParallelArm;
use spherical::SphericalArm;

/// The prepared closed-form solvers of one arm (none, one or both).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosedForms {
    spherical: Option<SphericalArm>,
    parallel: Option<ParallelArm>,
}

impl ClosedForms {
    /// The closed forms of `robot` that its `geometry` (see
    /// [`classify`](super::classify::classify)) admits.
    pub fn new(robot: &Robot, geometry: &Geometry) -> Self {
        // Internal tolerances relative to the arm's own scale (not the tool's).
        let links = robot.links();
        let scale = crate::ik::classify::arm_scale(links, robot.scale());
        // The polish floor of a round-off arm (see `deviation`), relative to L.
        let l = robot.scale();
        let floor = |dev: f64| deviation::polish_floor(dev, l);
        Self {
            spherical: geometry.spherical.map(|case| {
                let dev = deviation::spherical_deviation(links, case, l);
                SphericalArm::new(links, scale, case).with_polish_floor(floor(dev))
            }),
            parallel: geometry.parallel.then(|| {
                let arm = ParallelArm::new(links, scale);
                let dev = deviation::parallel_deviation(links, !arm.is_quartic(), l);
                arm.with_polish_floor(floor(dev))
            }),
        }
    }

    /// The spherical-wrist solver, when it applies.
    pub fn spherical(&self) -> Option<&SphericalArm> {
        self.spherical.as_ref()
    }

    /// The three-parallel-axes solver, when it applies.
    pub fn parallel(&self) -> Option<&ParallelArm> {
        self.parallel.as_ref()
    }

    /// True when some closed form applies.
    pub fn any(&self) -> bool {
        self.spherical.is_some() || self.parallel.is_some()
    }

    /// The smallest FK residual (length units) among the candidates of the world pose
    /// `target` (`flange`: base and tool removed) that are not solutions (above
    /// `accept`): a branch whose equation a closed form clamped, or a representative
    /// on a continuum that misses the pose; about how far that branch is from
    /// reaching it (∞ when every candidate is a solution).
    pub(crate) fn nearest_miss(
        &self,
        robot: &Robot,
        target: &Frame,
        flange: &Frame,
        accept: f64,
    ) -> f64 {
        use dispatch::ClosedForm;
        let miss = |c: &finish::LaneCandidates| {
            (0..8)
                .filter(|&l| c.present[l] && c.residual[l] > accept)
                .map(|l| c.residual[l])
                .fold(f64::INFINITY, f64::min)
        };
        let mut best = f64::INFINITY;
        if let Some(arm) = &self.spherical {
            let mut c = finish::LaneCandidates::none();
            arm.solve_impl(robot, target, flange, None, true, &mut c);
            best = best.min(miss(&c));
        }
        if let Some(arm) = &self.parallel {
            let mut c = finish::LaneCandidates::none();
            arm.solve_impl(robot, target, flange, None, true, &mut c);
            best = best.min(miss(&c));
        }
        best
    }

    /// Calls `f` with the joint vector and FK residual (length units) of every
    /// candidate of the world pose `target` (`flange`: base and tool removed) that is
    /// not a solution (above `accept`): the candidates [`ClosedForms::nearest_miss`]
    /// takes its minimum over.
    pub(crate) fn for_each_miss(
        &self,
        robot: &Robot,
        target: &Frame,
        flange: &Frame,
        accept: f64,
        mut f: impl FnMut(&Joints, f64),
    ) {
        use dispatch::ClosedForm;
        let links = robot.links();
        let mut each = |c: &finish::LaneCandidates| {
            for l in (0..8).filter(|&l| c.present[l] && c.residual[l] > accept) {
                let q: Joints = std::array::from_fn(|j| c.theta[j][l] - links[j].offset);
                f(&q, c.residual[l]);
            }
        };
        if let Some(arm) = &self.spherical {
            let mut c = finish::LaneCandidates::none();
            arm.solve_impl(robot, target, flange, None, true, &mut c);
            each(&c);
        }
        if let Some(arm) = &self.parallel {
            let mut c = finish::LaneCandidates::none();
            arm.solve_impl(robot, target, flange, None, true, &mut c);
            each(&c);
        }
    }

    /// Calls `f` with every valid slot (in approximate mode also the approximations)
    /// of the world pose `target` by each closed form that applies (spherical first,
    /// then parallel; slot order), solved with `q_ref` and `opts`.
    pub(crate) fn for_each_solution(
        &self,
        robot: &Robot,
        target: &Frame,
        q_ref: Option<&Joints>,
        opts: &IkOptions,
        mut f: impl FnMut(&Joints),
    ) {
        let mut each = |sol: &Solutions| {
            for (_, q) in sol.valid() {
                f(q);
            }
        };
        let pose = PoseIn::Frame(target);
        if let Some(arm) = &self.spherical {
            let mut sol = Solutions::empty(Status::Unreachable);
            sol.status = solve_dispatch(arm, robot, pose, q_ref, opts, sol.slots_mut());
            each(&sol);
        }
        if let Some(arm) = &self.parallel {
            let mut sol = Solutions::empty(Status::Unreachable);
            sol.status = solve_dispatch(arm, robot, pose, q_ref, opts, sol.slots_mut());
            each(&sol);
        }
    }
}
