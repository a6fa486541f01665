//! # sixr-core
//!
//! Kinematics of six-revolute-joint arms, free of any Python dependency: robot models
//! in either Denavit–Hartenberg convention, forward kinematics and Jacobians, and
//! slice-based batch kernels that the `sixr` Python package calls.
//!
//! Conventions: angles in radians, lengths in the robot's own unit, poses as rigid
//! [`Frame`]s (row-major 4×4 at the batch boundary).

pub mod batch;
pub mod cartesian;
pub mod error;
pub mod fk;
pub mod frame;
pub mod ik;
pub mod models;
pub mod robot;
pub mod select;
#[cfg(target_arch = "x86_64")]
mod simd;
pub mod traj;
pub mod trig;

pub use error::{Error, Result};
pub use frame::Frame;
pub use nalgebra;
pub use robot::{Convention, Joints, Robot, RobotSpec};
