//! The IK model of one robot: its geometry class and the solvers prepared for it.
//!
//! A [`Robot`] is geometry only; everything the IK solvers precompute from it lives
//! here: the classification ([`Geometry`]), the closed forms that apply
//! ([`ClosedForms`]) and the general solver's arm-only matrices ([`GeneralArm`]),
//! are built on first use (their set-up, with the pencil-regularity check of four
//! complex 12×12 SVDs, is what a closed-form user never needs).

use crate::ik::classify::{arm_scale, classify, Geometry, SolverKind};
use crate::ik::closed::parallel::ParallelArm;
use crate::ik::closed::spherical::SphericalArm;
use crate::ik::closed::ClosedForms;
use crate::ik::general::{GeneralArm, Method, Prepared};
use crate::robot::Robot;
use std::sync::OnceLock;

/// A robot with its IK solvers prepared (`Send + Sync`; the general solver's data is
/// built once, on first use, by whichever thread needs it first).
#[derive(Debug, Clone)]
pub struct IkModel {
    robot: Robot,
    geometry: Geometry,
    closed: ClosedForms,
    general: OnceLock<GeneralArm>,
}

impl IkModel {
    /// Classifies `robot` and prepares the closed forms that apply to it (a copy of
    /// the robot is kept).
    pub fn new(robot: &Robot) -> Self {
        let geometry = classify(robot.links(), arm_scale(robot.links(), robot.scale()));
        Self {
            closed: ClosedForms::new(robot, &geometry),
            robot: robot.clone(),
            geometry,
            general: OnceLock::new(),
        }
    }

    /// The robot.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// What is special about the arm's geometry.
    pub fn geometry(&self) -> &Geometry {
        &self.geometry
    }

    /// The exact solver families that apply to this arm, fastest first.
    pub fn solvers(&self) -> Vec<SolverKind> {
        self.geometry.solvers()
    }

    /// The solver `solver="auto"` uses: the fastest exact one that applies.
    pub fn auto_solver(&self) -> SolverKind {
        self.geometry.auto_solver()
    }

    /// The prepared closed forms.
    pub fn closed_forms(&self) -> &ClosedForms {
        &self.closed
    }

    /// The spherical-wrist solver's constants, when it applies.
    pub fn spherical_arm(&self) -> Option<&SphericalArm> {
        self.closed.spherical()
    }

    /// The three-parallel-axes solver's constants, when it applies.
    pub fn parallel_arm(&self) -> Option<&ParallelArm> {
        self.closed.parallel()
    }

    /// The general solver's arm-only data (always applies), built on first call.
    pub fn general_arm(&self) -> &GeneralArm {
        self.general
            .get_or_init(|| GeneralArm::new(self.robot.links(), self.robot.scale()))
    }

    /// The general solver bound to this model (its data built on first use), with
    /// the default eigenvalue method ([`Method::Auto`]); stage by stage, for benches
    /// and cross-checks ([`Solver`](crate::ik::Solver) is the per-pose interface).
    pub fn general_solver(&self) -> Prepared<'_> {
        self.general_solver_with(Method::Auto)
    }

    /// [`IkModel::general_solver`] with a given eigenvalue method.
    pub fn general_solver_with(&self, method: Method) -> Prepared<'_> {
        Prepared::from_parts(&self.robot, self.general_arm(), Some(&self.closed), method)
    }
}
