//! The solver of one family bound to one [`IkModel`]: what a batch resolves once and
//! then calls per pose.

use crate::error::{Error, Result};
use crate::frame::Frame;
use crate::ik::classify::SolverKind;
use crate::ik::closed::dispatch::{solve_dispatch, PoseIn};
use crate::ik::closed::parallel::ParallelArm;
use crate::ik::closed::rows::Kernel;
use crate::ik::closed::spherical::SphericalArm;
use crate::ik::general::{GeneralArm, Method, Prepared};
use crate::ik::model::IkModel;
use crate::ik::pose::read_row;
use crate::ik::solutions::{IkOptions, SlotsMut, Solutions, Status};
use crate::robot::{Joints, Robot};

/// A solver family resolved for one [`IkModel`] (checked once per batch).
#[derive(Debug, Clone, Copy)]
pub struct Solver<'a> {
    model: &'a IkModel,
    family: Family<'a>,
}

/// The prepared data of a resolved solver family.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Family<'a> {
    /// Pieper closed form.
    Spherical(&'a SphericalArm),
    /// Closed form for three parallel axes 2, 3, 4 (UR type).
    Parallel(&'a ParallelArm),
    /// Eigenvalue solver for any arm.
    General(&'a GeneralArm),
}

impl<'a> Solver<'a> {
    /// Resolves `kind` for `model`; errors when that solver does not apply.
    pub fn new(model: &'a IkModel, kind: SolverKind) -> Result<Self> {
        let robot = model.robot();
        let family = match kind {
            SolverKind::Spherical => {
                model
                    .spherical_arm()
                    .map(Family::Spherical)
                    .ok_or_else(|| Error::InvalidArgument {
                        param: "solver",
                        reason: format!(
                            "'spherical' needs the last three joint axes to meet in one point \
                         (a4 = a5 = d5 = 0); robot {:?} has no spherical wrist. Use one of: {}",
                            robot.name(),
                            names(&model.solvers())
                        ),
                    })?
            }
            SolverKind::Parallel => {
                model.parallel_arm().map(Family::Parallel).ok_or_else(|| {
                    Error::InvalidArgument {
                        param: "solver",
                        reason: format!(
                            "'parallel' needs joint axes 2, 3 and 4 parallel, with a2, a3 != 0 \
                         and axes 1, 5, 6 not parallel to their neighbours; robot {:?} is not \
                         of that type. Use one of: {}",
                            robot.name(),
                            names(&model.solvers())
                        ),
                    }
                })?
            }
            SolverKind::General => Family::General(model.general_arm()),
        };
        Ok(Self { model, family })
    }

    /// The family of this solver.
    pub fn kind(&self) -> SolverKind {
        match self.family {
            Family::Spherical(_) => SolverKind::Spherical,
            Family::Parallel(_) => SolverKind::Parallel,
            Family::General(_) => SolverKind::General,
        }
    }

    /// The model this solver belongs to.
    pub fn model(&self) -> &'a IkModel {
        self.model
    }

    /// The robot this solver solves.
    pub fn robot(&self) -> &'a Robot {
        self.model.robot()
    }

    /// The four-pose kernel for a batch with `opts`: none in approximate mode, for
    /// the general solver and for the closed forms' cases without one.
    pub(crate) fn kernel(&self, opts: &IkOptions) -> Option<Kernel<'a>> {
        match self.family {
            _ if opts.approximate => None,
            Family::Spherical(arm) => Kernel::spherical(self.robot(), arm),
            Family::Parallel(arm) => Kernel::parallel(self.robot(), arm),
            Family::General(_) => None,
        }
    }

    /// All solutions of one input row (a row-major 4×4 world pose of the tool).
    /// `q_ref` gives representatives on continua of singular poses.
    pub fn solve_row(
        &self,
        row: &[f64; 16],
        q_ref: Option<&Joints>,
        opts: &IkOptions,
    ) -> Solutions {
        let mut sol = Solutions::empty(Status::Unreachable);
        sol.status = self.solve_row_into(row, q_ref, opts, sol.slots_mut());
        sol
    }

    /// [`Solver::solve_row`] written straight into `out` (every slot is written);
    /// returns the pose's status.
    pub fn solve_row_into(
        &self,
        row: &[f64; 16],
        q_ref: Option<&Joints>,
        opts: &IkOptions,
        mut out: SlotsMut<'_>,
    ) -> Status {
        let robot = self.robot();
        let pose = PoseIn::Row(row);
        match self.family {
            Family::Spherical(arm) => solve_dispatch(arm, robot, pose, q_ref, opts, out),
            Family::Parallel(arm) => solve_dispatch(arm, robot, pose, q_ref, opts, out),
            Family::General(_) => match read_row(row, &mut out) {
                Some(target) => self.solve_into(&target, q_ref, opts, out),
                None => Status::Invalid,
            },
        }
    }

    /// [`Solver::solve_row_into`] of `M` input rows: the general solver solves their
    /// eigenproblems together (`Prepared::solve_many_with`, where every row is a
    /// valid pose), bit-identical to one row at a time; the closed forms row by row.
    pub fn solve_rows_many_into<const M: usize>(
        &self,
        rows: [&[f64; 16]; M],
        q_refs: [Option<&Joints>; M],
        opts: &IkOptions,
        mut outs: [SlotsMut<'_>; M],
    ) -> [Status; M] {
        let Family::General(g) = self.family else {
            let mut it = outs.into_iter().enumerate();
            return std::array::from_fn(|_| match it.next() {
                Some((i, out)) => self.solve_row_into(rows[i], q_refs[i], opts, out),
                None => Status::Invalid,
            });
        };
        let targets: [Option<Frame>; M] = std::array::from_fn(|i| read_row(rows[i], &mut outs[i]));
        if targets.iter().any(Option::is_none) {
            let mut it = outs.into_iter().zip(targets).enumerate();
            return std::array::from_fn(|_| match it.next() {
                Some((i, (out, Some(t)))) => self.solve_into(&t, q_refs[i], opts, out),
                _ => Status::Invalid,
            });
        }
        let identity = Frame::default();
        // Every entry is `Some` (checked above).
        let t: [&Frame; M] = std::array::from_fn(|i| targets[i].as_ref().unwrap_or(&identity));
        let prepared = Prepared::from_parts(
            self.robot(),
            g,
            Some(self.model.closed_forms()),
            Method::Auto,
        );
        let sols = prepared.solve_many_with(t, q_refs, opts);
        for (out, sol) in outs.iter_mut().zip(&sols) {
            out.copy_from(sol);
        }
        sols.map(|s| s.status)
    }

    /// All solutions of one world pose of the tool.
    pub fn solve(&self, target: &Frame, q_ref: Option<&Joints>, opts: &IkOptions) -> Solutions {
        let mut sol = Solutions::empty(Status::Unreachable);
        sol.status = self.solve_into(target, q_ref, opts, sol.slots_mut());
        sol
    }

    /// [`Solver::solve`] written straight into `out` (every slot is written); returns
    /// the pose's status.
    pub fn solve_into(
        &self,
        target: &Frame,
        q_ref: Option<&Joints>,
        opts: &IkOptions,
        mut out: SlotsMut<'_>,
    ) -> Status {
        let robot = self.robot();
        let pose = PoseIn::Frame(target);
        match self.family {
            Family::Spherical(arm) => solve_dispatch(arm, robot, pose, q_ref, opts, out),
            Family::Parallel(arm) => solve_dispatch(arm, robot, pose, q_ref, opts, out),
            Family::General(g) => {
                let prepared =
                    Prepared::from_parts(robot, g, Some(self.model.closed_forms()), Method::Auto);
                let sol = prepared.solve_with(target, q_ref, opts);
                out.copy_from(&sol);
                sol.status
            }
        }
    }
}

fn names(kinds: &[SolverKind]) -> String {
    let v: Vec<&str> = kinds.iter().map(|k| k.name()).collect();
    v.join(", ")
}
