//! The closed forms prepared for one arm: the spherical-wrist and the
//! three-parallel-axes solvers' constants, where the arm's geometry class admits
//! them. Part of an [`IkModel`](super::IkModel), and of the general solver's snapped
//! arm (whose closed-form solutions seed a nearly special arm).

use super::angles::{solve_dispatch, PoseIn};
use super::classify::Geometry;
use super::parallel::ParallelArm;
use super::spherical::SphericalArm;
use super::{IkOptions, Solutions, Status};
use crate::frame::Frame;
use crate::robot::{Joints, Robot};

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
        let (links, scale) = (robot.links(), robot.scale());
        Self {
            spherical: geometry
                .spherical
                .map(|case| SphericalArm::new(links, scale, case)),
            parallel: geometry.parallel.then(|| ParallelArm::new(links, scale)),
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

    /// Calls `f` with every valid solution of the world pose `target` by each closed
    /// form that applies (spherical first, then parallel; slot order; default
    /// options, no reference).
    pub(crate) fn for_each_solution(
        &self,
        robot: &Robot,
        target: &Frame,
        mut f: impl FnMut(&Joints),
    ) {
        let opts = IkOptions::default();
        let mut each = |sol: &Solutions| {
            for (_, q) in sol.valid() {
                f(q);
            }
        };
        let pose = PoseIn::Frame(target);
        if let Some(arm) = &self.spherical {
            let mut sol = Solutions::empty(Status::Unreachable);
            sol.status = solve_dispatch(arm, robot, pose, None, &opts, sol.slots_mut());
            each(&sol);
        }
        if let Some(arm) = &self.parallel {
            let mut sol = Solutions::empty(Status::Unreachable);
            sol.status = solve_dispatch(arm, robot, pose, None, &opts, sol.slots_mut());
            each(&sol);
        }
    }
}
