//! # sixr-core
//!
//! Kinematics of six-revolute-joint arms, free of any Python dependency: robot models
//! in either Denavit–Hartenberg convention, forward kinematics and Jacobians, and
//! slice-based batch kernels that the `sixr` Python package calls.
//!
//! Conventions: angles in radians, lengths in the robot's own unit, poses as rigid
//! [`Frame`]s (row-major 4×4 at the batch boundary).
//!
//! # Layers
//! Each module uses only modules of the layers below it (`grep -rn "^use crate"`
//! shows it):
//!
//! 1. [`error`], [`frame`], [`trig`], `simd` and [`pool`]: the vocabulary (errors,
//!    rigid transforms and their orthonormalisation, bit-exact sin/cos/atan2 and
//!    rounding, the lane types of the SIMD kernels and their one AVX2 dispatch, the
//!    thread pools every parallel loop runs in).
//! 2. [`robot`]: the validated DH chain, its limits, base and tool — geometry only;
//!    [`models`]: the built-in robots.
//! 3. [`fk`]: forward kinematics and the Jacobian.
//! 4. [`ik`]: everything the IK solvers prepare from a robot ([`ik::IkModel`]) and
//!    the solvers themselves.
//! 5. [`select`] (one solution per pose) and [`batch`] (the slice kernels the
//!    binding calls).
//!
//! [`traj`] (joint trajectories) and [`cartesian`] (the branch choice and re-timing
//! of Cartesian paths, on joint arrays the binding prepares) are independent of all
//! of them but [`error`] (and, for `traj`'s sampling, [`pool`]).
//!
//! Within a module directory, a file that implements part of its parent's type (the
//! wrist of [`SphericalArm`](ik::closed::spherical::SphericalArm), say) names that
//! type with `use super::…`; every other import names its module from the crate
//! root, so the `grep` above shows the whole graph.

pub mod batch;
pub mod cartesian;
pub mod error;
pub mod fk;
pub mod frame;
pub mod ik;
pub mod models;
pub mod pool;
pub mod robot;
pub mod select;
mod simd;
pub mod traj;
pub mod trig;

pub use error::{Error, Result};
pub use frame::Frame;
pub use nalgebra;
pub use robot::{Convention, Joints, Robot, RobotSpec};
