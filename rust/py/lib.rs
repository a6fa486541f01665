//! The compiled module `sixr._core`: declarations and conversions only. All geometry
//! lives in `sixr-core`; each function here extracts arrays, checks shapes, releases
//! the GIL around one core call, and moves the result into numpy.

#![deny(clippy::unwrap_used, clippy::indexing_slicing)]

mod arrays;
mod cartesian;
mod entry;
mod errors;
mod robot;
mod run;
mod select;
mod single;
mod traj;
mod views;

use pyo3::prelude::*;

#[pymodule(gil_used = false)]
mod _core {
    use super::*;

    #[pymodule_export]
    use super::cartesian::{
        deviation_py, follow_py, midpoint_deviation_py, rate_ratio_py, rates_py, retime_py,
        sample_py,
    };
    #[pymodule_export]
    use super::entry::ik_entry_py;
    #[pymodule_export]
    use super::errors::InvalidRobotError;
    #[pymodule_export]
    use super::errors::KinematicsError;
    #[pymodule_export]
    use super::robot::PyRobot;
    #[pymodule_export]
    use super::run::{panic_guard_check, thread_count};
    #[pymodule_export]
    use super::select::select_py;
    #[pymodule_export]
    use super::traj::{
        bspline_control_py, bspline_interp_py, cubic_py, hybrid_py, hybrid_timing_py, lspb_py,
        quintic_py, via_cubic_py, via_lspb_py, PyTrajectory,
    };

    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        use pyo3::types::PyDict;
        use sixr_core as core;
        m.add("__version__", env!("CARGO_PKG_VERSION"))?;
        // The core's names and codes, so that Python declares none of them again.
        let status = PyDict::new(m.py());
        for s in core::ik::Status::ALL {
            status.set_item(s.name(), s as u8)?;
        }
        m.add("STATUS_CODES", status)?;
        let flags = PyDict::new(m.py());
        for (name, bit) in core::ik::flags::ALL {
            flags.set_item(name, bit)?;
        }
        m.add("FLAG_BITS", flags)?;
        m.add(
            "BUILTIN_MODELS",
            pyo3::types::PyTuple::new(m.py(), core::models::NAMES)?,
        )?;
        Ok(())
    }
}
