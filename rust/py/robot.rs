//! `sixr._core.Robot`: a frozen wrapper of `sixr_core::Robot` (for FK) and its
//! `sixr_core::ik::IkModel` (built on the first IK call) with the batch kernels.

use crate::arrays::{borrow_f64, fixed, fresh_mut, fresh_rw, slice, to_numpy, writable_out, zeros};
use crate::errors::PyCoreError;
use numpy::{PyArray3, PyArrayDyn};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sixr_core as core;
use std::sync::OnceLock;

/// The arrays of one batch IK call (the keys of `sixr.IKSolutions` but `solver`),
/// allocated by numpy (huge pages for large batches) and filled while detached (see
/// `arrays::fresh_mut`).
struct IkArrays<'py> {
    q: Bound<'py, PyArrayDyn<f64>>,
    residual: Bound<'py, PyArrayDyn<f64>>,
    flags: Bound<'py, PyArrayDyn<u8>>,
    status: Bound<'py, PyArrayDyn<u8>>,
    valid: Bound<'py, PyArrayDyn<bool>>,
    singular: Bound<'py, PyArrayDyn<bool>>,
    in_limits: Bound<'py, PyArrayDyn<bool>>,
    approximate: Bound<'py, PyArrayDyn<bool>>,
    count: Bound<'py, PyArrayDyn<isize>>,
}

impl<'py> IkArrays<'py> {
    /// Arrays for n poses of k slots.
    fn new(py: Python<'py>, n: usize, k: usize) -> Self {
        let shape = |tail: &[usize]| {
            let mut s = vec![n];
            s.extend_from_slice(tail);
            numpy::ndarray::IxDyn(&s)
        };
        Self {
            q: zeros(py, shape(&[k, 6])),
            residual: zeros(py, shape(&[k])),
            flags: zeros(py, shape(&[k])),
            status: zeros(py, shape(&[])),
            valid: zeros(py, shape(&[k])),
            singular: zeros(py, shape(&[k])),
            in_limits: zeros(py, shape(&[k])),
            approximate: zeros(py, shape(&[k])),
            count: zeros(py, shape(&[])),
        }
    }

    /// Runs the batch kernel into the arrays and derives the masks, GIL released.
    fn fill(
        &self,
        py: Python<'py>,
        model: &core::ik::IkModel,
        kind: core::ik::SolverKind,
        poses: &[f64],
        q_ref: Option<&[f64]>,
        opts: &core::ik::IkOptions,
    ) -> PyResult<()> {
        let k = kind.max_solutions();
        let (mut q, mut res, mut fl, mut st) = (
            fresh_rw(&self.q)?,
            fresh_rw(&self.residual)?,
            fresh_rw(&self.flags)?,
            fresh_rw(&self.status)?,
        );
        let (mut va, mut si, mut li, mut ap, mut co) = (
            fresh_rw(&self.valid)?,
            fresh_rw(&self.singular)?,
            fresh_rw(&self.in_limits)?,
            fresh_rw(&self.approximate)?,
            fresh_rw(&self.count)?,
        );
        let (q, res, fl, st) = (
            fresh_mut(&mut q)?,
            fresh_mut(&mut res)?,
            fresh_mut(&mut fl)?,
            fresh_mut(&mut st)?,
        );
        let (va, si, li, ap, co) = (
            fresh_mut(&mut va)?,
            fresh_mut(&mut si)?,
            fresh_mut(&mut li)?,
            fresh_mut(&mut ap)?,
            fresh_mut(&mut co)?,
        );
        py.detach(|| -> Result<(), core::Error> {
            core::batch::ik_batch(
                model,
                kind,
                poses,
                q_ref,
                opts,
                core::batch::IkBuffers {
                    q,
                    residual: res,
                    flags: fl,
                    status: st,
                },
            )?;
            core::batch::flag_masks(
                fl,
                k.max(1),
                core::batch::FlagMasks {
                    valid: va,
                    singular: si,
                    in_limits: li,
                    approximate: ap,
                    count: co,
                },
            )?;
            Ok(())
        })
        .map_err(PyCoreError)?;
        Ok(())
    }

    /// The result as a dict with the field names of `sixr.IKSolutions`.
    fn into_dict(self, py: Python<'py>, solver: &str) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("q", self.q)?;
        d.set_item("valid", self.valid)?;
        d.set_item("count", self.count)?;
        d.set_item("residual", self.residual)?;
        d.set_item("status", self.status)?;
        d.set_item("singular", self.singular)?;
        d.set_item("within_limits", self.in_limits)?;
        d.set_item("approximate", self.approximate)?;
        d.set_item("solver", solver)?;
        d.set_item("flags", self.flags)?;
        Ok(d)
    }
}

/// The solutions of one pose as a dict with the field names of `sixr.IKSolutions`:
/// the first `k` slots' arrays, `status` and `count` as ints.
fn pose_dict<'py>(
    py: Python<'py>,
    sol: &core::ik::Solutions,
    k: usize,
    solver: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let (q, residual, flags) = (
        sol.q.get(..k).unwrap_or_default(),
        sol.residual.get(..k).unwrap_or_default(),
        sol.flags.get(..k).unwrap_or_default(),
    );
    let (mut va, mut si, mut li, mut ap, mut co) = (
        vec![false; k],
        vec![false; k],
        vec![false; k],
        vec![false; k],
        [0isize],
    );
    core::batch::flag_masks(
        flags,
        k.max(1),
        core::batch::FlagMasks {
            valid: &mut va,
            singular: &mut si,
            in_limits: &mut li,
            approximate: &mut ap,
            count: &mut co,
        },
    )
    .map_err(PyCoreError)?;
    let d = PyDict::new(py);
    d.set_item("q", to_numpy(py, q.as_flattened().to_vec(), (k, 6))?)?;
    d.set_item("valid", to_numpy(py, va, k)?)?;
    d.set_item("count", co[0])?;
    d.set_item("residual", to_numpy(py, residual.to_vec(), k)?)?;
    d.set_item("status", sol.status as u8)?;
    d.set_item("singular", to_numpy(py, si, k)?)?;
    d.set_item("within_limits", to_numpy(py, li, k)?)?;
    d.set_item("approximate", to_numpy(py, ap, k)?)?;
    d.set_item("solver", solver)?;
    d.set_item("flags", to_numpy(py, flags.to_vec(), k)?)?;
    Ok(d)
}

#[pyclass(name = "Robot", module = "sixr._core", frozen)]
#[derive(Debug)]
pub struct PyRobot {
    inner: core::Robot,
    /// The IK model, prepared on first use (FK-only robots never build it).
    model: OnceLock<core::ik::IkModel>,
}

impl PyRobot {
    /// The family `solver` ("auto" or a family name) means for this robot.
    fn kind(&self, solver: &str) -> PyResult<core::ik::SolverKind> {
        let choice: core::ik::SolverChoice = solver.parse().map_err(PyCoreError)?;
        Ok(choice.resolve(self.model().geometry()))
    }

    fn of(robot: core::Robot) -> Self {
        Self {
            inner: robot,
            model: OnceLock::new(),
        }
    }

    fn model(&self) -> &core::ik::IkModel {
        self.model
            .get_or_init(|| core::ik::IkModel::new(&self.inner))
    }
}

/// The options of an IK call; `max_deviation` must be a length ≥ 0.
fn options(approximate: bool, max_deviation: f64, polish: bool) -> PyResult<core::ik::IkOptions> {
    if max_deviation.is_nan() || max_deviation < 0.0 {
        return Err(PyValueError::new_err(format!(
            "max_deviation: expected a length >= 0, got {max_deviation}"
        )));
    }
    Ok(core::ik::IkOptions {
        polish,
        approximate,
        max_deviation,
    })
}

fn frame(m: [f64; 16]) -> core::Frame {
    core::Frame::from_row_major(&m)
}

fn limits(v: Option<[f64; 6]>) -> Option<core::Joints> {
    v
}

#[pymethods]
impl PyRobot {
    /// Builds and validates a robot from a DH table (see `sixr.Robot.from_dh`).
    #[new]
    #[pyo3(signature = (convention, alpha, a, d, offset, lower, upper, vmax, amax, base, tool, name))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        convention: &str,
        alpha: [f64; 6],
        a: [f64; 6],
        d: [f64; 6],
        offset: [f64; 6],
        lower: [f64; 6],
        upper: [f64; 6],
        vmax: Option<[f64; 6]>,
        amax: Option<[f64; 6]>,
        base: [f64; 16],
        tool: [f64; 16],
        name: String,
    ) -> PyResult<Self> {
        let convention: core::Convention = convention.parse().map_err(PyCoreError)?;
        let spec = core::RobotSpec {
            name,
            convention,
            alpha,
            a,
            d,
            offset,
            lower,
            upper,
            vmax: limits(vmax),
            amax: limits(amax),
            base: frame(base),
            tool: frame(tool),
        };
        let robot = core::Robot::new(spec).map_err(PyCoreError)?;
        core::ik::classify::check_generic_rank(robot.links()).map_err(PyCoreError)?;
        Ok(Self::of(robot))
    }

    /// A built-in model by name.
    #[staticmethod]
    fn builtin(name: &str) -> PyResult<Self> {
        let spec = core::models::by_name(name).ok_or_else(|| {
            PyValueError::new_err(format!(
                "unknown built-in robot {name:?}; available: {}",
                core::models::NAMES.join(", ")
            ))
        })?;
        Ok(Self::of(core::Robot::new(spec).map_err(PyCoreError)?))
    }

    #[getter]
    fn name(&self) -> &str {
        self.inner.name()
    }
    #[getter]
    fn convention(&self) -> &'static str {
        self.inner.spec().convention.name()
    }
    #[getter]
    fn alpha(&self) -> [f64; 6] {
        self.inner.spec().alpha
    }
    #[getter]
    fn a(&self) -> [f64; 6] {
        self.inner.spec().a
    }
    #[getter]
    fn d(&self) -> [f64; 6] {
        self.inner.spec().d
    }
    #[getter]
    fn offset(&self) -> [f64; 6] {
        self.inner.spec().offset
    }
    #[getter]
    fn lower(&self) -> [f64; 6] {
        self.inner.spec().lower
    }
    #[getter]
    fn upper(&self) -> [f64; 6] {
        self.inner.spec().upper
    }
    #[getter]
    fn vmax(&self) -> Option<[f64; 6]> {
        self.inner.spec().vmax
    }
    #[getter]
    fn amax(&self) -> Option<[f64; 6]> {
        self.inner.spec().amax
    }
    /// World-to-base transform, row-major 16 values (as validated: re-orthonormalised).
    #[getter]
    fn base(&self) -> [f64; 16] {
        self.inner.spec().base.to_row_major()
    }
    /// Flange-to-tool transform (as validated), row-major 16 values.
    #[getter]
    fn tool(&self) -> [f64; 16] {
        self.inner.spec().tool.to_row_major()
    }
    /// Length scale used for relative tolerances.
    #[getter]
    fn scale(&self) -> f64 {
        self.inner.scale()
    }

    /// Batch FK: `q` float64 C-contiguous (N, 6) → (N, 4, 4), written into `out` when
    /// given (float64, C-contiguous, shape (N, 4, 4)), else into a new array.
    #[pyo3(signature = (q, out=None))]
    fn fk<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let (arr, n) = borrow_f64(q, "q", &[6], "(N, 6)")?;
        let qs = slice(&arr, "q")?;
        let out = match out {
            Some(o) => writable_out(o, "out", [n, 4, 4])?,
            None => zeros(py, [n, 4, 4]),
        };
        {
            let mut rw = fresh_rw(&out)?;
            let o = fresh_mut(&mut rw)?;
            py.detach(|| core::batch::fk_batch(&self.inner, qs, o))
                .map_err(PyCoreError)?;
        }
        Ok(out)
    }

    /// Batch geometric Jacobian: (N, 6) → (N, 6, 6), rows [v; ω].
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let (arr, n) = borrow_f64(q, "q", &[6], "(N, 6)")?;
        let qs = slice(&arr, "q")?;
        let out = zeros(py, [n, 6, 6]);
        let mut rw = fresh_rw(&out)?;
        let o = fresh_mut(&mut rw)?;
        py.detach(|| core::batch::jacobian_batch(&self.inner, qs, o))
            .map_err(PyCoreError)?;
        drop(rw);
        Ok(out)
    }

    /// Solver names that apply to this robot, fastest first.
    #[getter]
    fn solvers(&self) -> Vec<&'static str> {
        self.model().solvers().iter().map(|k| k.name()).collect()
    }

    /// The solver `solver="auto"` picks.
    #[getter]
    fn auto_solver(&self) -> &'static str {
        self.model().auto_solver().name()
    }

    /// How the arm part of the spherical-wrist solver works (None if it does not apply).
    #[getter]
    fn spherical_case(&self) -> Option<&'static str> {
        self.model().geometry().spherical.map(|c| c.name())
    }

    /// Batch IK: `T` (N, 4, 4) → a dict of arrays keyed like `sixr.IKSolutions`
    /// (q (N, K, 6), residual (N, K), flags (N, K) uint8, status (N,) uint8, valid,
    /// singular, within_limits, approximate (N, K) bool, count (N,) intp, solver).
    /// `q_ref` is (1, 6) or (N, 6).
    #[pyo3(signature = (t, solver, q_ref=None, approximate=false, max_deviation=f64::INFINITY, polish=true))]
    #[allow(clippy::too_many_arguments)]
    fn ik<'py>(
        &self,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
        solver: &str,
        q_ref: Option<&Bound<'py, PyAny>>,
        approximate: bool,
        max_deviation: f64,
        polish: bool,
    ) -> PyResult<Bound<'py, PyDict>> {
        let model = self.model();
        let kind = self.kind(solver)?;
        let opts = options(approximate, max_deviation, polish)?;
        let (arr, n) = borrow_f64(t, "T", &[4, 4], "(N, 4, 4)")?;
        let poses = slice(&arr, "T")?;
        let refs = match q_ref {
            Some(obj) => Some(borrow_f64(obj, "q_ref", &[6], "(N, 6)")?),
            None => None,
        };
        let ref_slice = match &refs {
            Some((r, _)) => Some(slice(r, "q_ref")?),
            None => None,
        };
        let out = IkArrays::new(py, n, kind.max_solutions());
        out.fill(py, model, kind, poses, ref_slice, &opts)?;
        out.into_dict(py, kind.name())
    }

    /// IK of one pose: `T` (4, 4) (or a batch of one, (1, 4, 4)) → a dict keyed like
    /// `sixr.IKSolutions` with the leading axis dropped (q (K, 6), residual, flags,
    /// valid, … (K,)) and `status`, `count` ints. `q_ref` is (6,) or (1, 6).
    #[pyo3(signature = (t, solver, q_ref=None, approximate=false, max_deviation=f64::INFINITY, polish=true))]
    #[allow(clippy::too_many_arguments)]
    fn ik_pose<'py>(
        &self,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
        solver: &str,
        q_ref: Option<&Bound<'py, PyAny>>,
        approximate: bool,
        max_deviation: f64,
        polish: bool,
    ) -> PyResult<Bound<'py, PyDict>> {
        let model = self.model();
        let kind = self.kind(solver)?;
        let opts = options(approximate, max_deviation, polish)?;
        let row: [f64; 16] = fixed(t, "T", [4, 4], "(4, 4)")?;
        let reference: Option<[f64; 6]> = match q_ref {
            Some(obj) => Some(fixed(obj, "q_ref", [6], "(6,)")?),
            None => None,
        };
        let sol = py
            .detach(|| core::batch::ik_one(model, kind, &row, reference.as_ref(), &opts))
            .map_err(PyCoreError)?;
        pose_dict(py, &sol, kind.max_solutions(), kind.name())
    }

    fn __repr__(&self) -> String {
        format!(
            "<sixr._core.Robot {:?} ({})>",
            self.inner.name(),
            self.inner.spec().convention.name()
        )
    }
}
