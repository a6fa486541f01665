//! The compiled module `sixr._core`: declarations and conversions only. All geometry
//! lives in `sixr-core`; each function here extracts arrays, checks shapes, releases
//! the GIL around one core call, and moves the result into numpy.

#![deny(clippy::unwrap_used, clippy::indexing_slicing)]

mod arrays;
mod cartesian;
mod errors;
mod robot;
mod select;
mod traj;

use pyo3::prelude::*;

#[pymodule(gil_used = false)]
mod _core {
    use super::*;

    #[pymodule_export]
    use super::cartesian::{follow_py, retime_py};
    #[pymodule_export]
    use super::errors::InvalidRobotError;
    #[pymodule_export]
    use super::errors::KinematicsError;
    #[pymodule_export]
    use super::robot::PyRobot;
    #[pymodule_export]
    use super::select::select_py;
    #[pymodule_export]
    use super::traj::{
        bspline_control_py, bspline_interp_py, cubic_py, hybrid_py, hybrid_timing_py, lspb_py,
        quintic_py, via_cubic_py, via_lspb_py, PyTrajectory,
    };

    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        m.add("__version__", env!("CARGO_PKG_VERSION"))?;
        Ok(())
    }
}
