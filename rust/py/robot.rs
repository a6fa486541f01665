//! `sixr._core.Robot`: a frozen wrapper of `sixr_core::Robot` (for FK) and its
//! `sixr_core::ik::IkModel` (built on the first IK call) with the batch kernels.

use crate::arrays::{borrow_f64, fixed, fresh_mut, fresh_rw, out_rw, slice, writable_out, zeros};
use crate::errors::PyCoreError;
use crate::run::{chunked, detached, guarded, offset_rows, rows, rows_mut};
use crate::single;
use numpy::{PyArray2, PyArray3, PyArrayDyn};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use sixr_core as core;
use std::sync::OnceLock;

/// Rows of the first chunk of a long FK or Jacobian batch (`run::chunked`): about a
/// millisecond of work, whole kernel chunks.
const FK_FIRST: usize = 16 * core::batch::CHUNK;
/// Poses of the first chunk of a long IK batch: a millisecond (closed forms) to a
/// tenth of a second (the general solver on two cores).
const IK_FIRST: usize = 1024;
/// IK chunks are whole multiples of the kernel's parallel task (64 poses, itself a
/// multiple of the four-pose kernels' groups), so they split the work as one call does.
const IK_ALIGN: usize = core::batch::IK_CHUNK;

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

    /// Runs the batch kernel into the arrays and derives the masks, GIL released,
    /// chunk by chunk (see `run::chunked`).
    #[allow(clippy::too_many_arguments)]
    fn fill(
        &self,
        py: Python<'py>,
        model: &core::ik::IkModel,
        kind: core::ik::SolverKind,
        poses: &[f64],
        q_ref: Option<&[f64]>,
        opts: &core::ik::IkOptions,
        threads: Option<usize>,
    ) -> PyResult<()> {
        let k = kind.max_solutions();
        let n = poses.len() / 16;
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
        // A reference per row is cut with the poses; a single one serves every chunk
        // (the kernel's own rule: 6 values are one reference).
        let per_row = q_ref.is_some_and(|r| r.len() != 6);
        chunked(py, n, IK_FIRST, IK_ALIGN, |r| {
            let (a, b) = (r.start, r.end);
            let refs = match q_ref {
                Some(rr) if per_row => rr.get(6 * a..6 * b).or(Some(rr)),
                other => other,
            };
            let (kq, kr, kf, ks) = (
                rows_mut(q, a * k * 6..b * k * 6)?,
                rows_mut(res, a * k..b * k)?,
                rows_mut(fl, a * k..b * k)?,
                rows_mut(st, a..b)?,
            );
            let masks = core::batch::FlagMasks {
                valid: rows_mut(va, a * k..b * k)?,
                singular: rows_mut(si, a * k..b * k)?,
                in_limits: rows_mut(li, a * k..b * k)?,
                approximate: rows_mut(ap, a * k..b * k)?,
                count: rows_mut(co, a..b)?,
            };
            let part = rows(poses, 16 * a..16 * b)?;
            detached(py, "ik", threads, move || {
                let out = core::batch::IkBuffers {
                    q: kq,
                    residual: kr,
                    flags: &mut *kf,
                    status: ks,
                };
                core::batch::ik_batch(model, kind, part, refs, opts, out)
                    .map_err(|e| offset_rows(e, a))?;
                core::batch::flag_masks(kf, k.max(1), masks)
            })
        })
    }

    /// The result as a `sixr.IKSolutions`.
    fn into_solutions(
        self,
        py: Python<'py>,
        kind: core::ik::SolverKind,
    ) -> PyResult<Bound<'py, PyAny>> {
        single::solutions(
            py,
            [
                self.q.into_any(),
                self.valid.into_any(),
                self.count.into_any(),
                self.residual.into_any(),
                self.status.into_any(),
                self.singular.into_any(),
                self.in_limits.into_any(),
                self.approximate.into_any(),
                single::solver_name(py, kind).clone().into_any(),
                self.flags.into_any(),
            ],
        )
    }
}

#[pyclass(name = "Robot", module = "sixr._core", frozen)]
#[derive(Debug)]
pub struct PyRobot {
    inner: core::Robot,
    /// The IK model, prepared on first use (FK-only robots never build it).
    model: OnceLock<core::ik::IkModel>,
}

impl PyRobot {
    /// The core robot (for kernels in other modules that need its FK).
    pub(crate) fn core(&self) -> &core::Robot {
        &self.inner
    }

    /// The family `solver` ("auto" or a family name) means for this robot.
    fn kind(&self, solver: &str) -> PyResult<core::ik::SolverKind> {
        let choice: core::ik::SolverChoice = solver.parse().map_err(PyCoreError)?;
        Ok(choice.resolve(self.model()?.geometry()))
    }

    fn of(robot: core::Robot) -> Self {
        Self {
            inner: robot,
            model: OnceLock::new(),
        }
    }

    /// The IK model, built on first use (guarded: a panic of its construction is an
    /// error, and the next call tries again).
    fn model(&self) -> PyResult<&core::ik::IkModel> {
        if let Some(m) = self.model.get() {
            return Ok(m);
        }
        let built = guarded("the IK model of this robot", || {
            core::ik::IkModel::new(&self.inner)
        })?;
        Ok(self.model.get_or_init(|| built))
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
        let robot = guarded("Robot.from_dh", || -> core::Result<core::Robot> {
            let robot = core::Robot::new(spec)?;
            core::ik::classify::check_generic_rank(robot.links())?;
            Ok(robot)
        })?;
        Ok(Self::of(robot.map_err(PyCoreError)?))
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
        let robot = guarded("Robot.builtin", || core::Robot::new(spec))?;
        Ok(Self::of(robot.map_err(PyCoreError)?))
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
    /// given (float64, C-contiguous, writeable, shape (N, 4, 4), not overlapping `q`),
    /// else into a new array. `threads`: the pool size (None: the default).
    #[pyo3(signature = (q, out=None, threads=None))]
    fn fk<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
        threads: Option<usize>,
    ) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let (arr, n) = borrow_f64(q, "q", &[6], "(N, 6)")?;
        let qs = slice(&arr, "q")?;
        let out = match out {
            Some(o) => writable_out(o, "out", [n, 4, 4])?,
            None => zeros(py, [n, 4, 4]),
        };
        {
            let mut rw = out_rw(&out, "out", "q")?;
            let o = fresh_mut(&mut rw)?;
            let robot = &self.inner;
            chunked(py, n, FK_FIRST, core::batch::CHUNK, |r| {
                let (qi, oi) = (
                    rows(qs, 6 * r.start..6 * r.end)?,
                    rows_mut(o, 16 * r.start..16 * r.end)?,
                );
                detached(py, "fk", threads, || {
                    core::batch::fk_batch(robot, qi, oi).map_err(|e| offset_rows(e, r.start))
                })
            })?;
        }
        Ok(out)
    }

    /// Batch geometric Jacobian: (N, 6) → (N, 6, 6), rows [v; ω]. `threads`: the
    /// pool size (None: the default).
    #[pyo3(signature = (q, threads=None))]
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        threads: Option<usize>,
    ) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let (arr, n) = borrow_f64(q, "q", &[6], "(N, 6)")?;
        let qs = slice(&arr, "q")?;
        let out = zeros(py, [n, 6, 6]);
        {
            let mut rw = fresh_rw(&out)?;
            let o = fresh_mut(&mut rw)?;
            let robot = &self.inner;
            chunked(py, n, FK_FIRST, core::batch::CHUNK, |r| {
                let (qi, oi) = (
                    rows(qs, 6 * r.start..6 * r.end)?,
                    rows_mut(o, 36 * r.start..36 * r.end)?,
                );
                detached(py, "jacobian", threads, || {
                    core::batch::jacobian_batch(robot, qi, oi).map_err(|e| offset_rows(e, r.start))
                })
            })?;
        }
        Ok(out)
    }

    /// Solver names that apply to this robot, fastest first.
    #[getter]
    fn solvers(&self) -> PyResult<Vec<&'static str>> {
        Ok(self.model()?.solvers().iter().map(|k| k.name()).collect())
    }

    /// The solver `solver="auto"` picks.
    #[getter]
    fn auto_solver(&self) -> PyResult<&'static str> {
        Ok(self.model()?.auto_solver().name())
    }

    /// How the arm part of the spherical-wrist solver works (None if it does not apply).
    #[getter]
    fn spherical_case(&self) -> PyResult<Option<&'static str>> {
        Ok(self.model()?.geometry().spherical.map(|c| c.name()))
    }

    /// Batch IK: `T` (N, 4, 4) → a `sixr.IKSolutions` (q (N, K, 6), residual (N, K),
    /// flags (N, K) uint8, status (N,) uint8, valid, singular, within_limits,
    /// approximate (N, K) bool, count (N,) intp, solver).
    /// `q_ref` is (1, 6) or (N, 6). `threads`: the pool size (None: the default).
    /// Long batches run in chunks with Ctrl-C checks between them (`run::chunked`).
    #[pyo3(signature = (t, solver, q_ref=None, approximate=false, max_deviation=f64::INFINITY, polish=true, threads=None))]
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
        threads: Option<usize>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let model = self.model()?;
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
        if let Some(r) = ref_slice {
            // The kernel's own check, before any chunk runs.
            if r.len() != 6 && r.len() != 6 * n {
                return Err(PyValueError::new_err(format!(
                    "q_ref: expected shape (6,), (1, 6) or ({n}, 6), got {} rows",
                    r.len() / 6
                )));
            }
        }
        let out = IkArrays::new(py, n, kind.max_solutions());
        out.fill(py, model, kind, poses, ref_slice, &opts, threads)?;
        out.into_solutions(py, kind)
    }

    /// IK of one pose: `T` (4, 4) (or a batch of one, (1, 4, 4)) → a
    /// `sixr.IKSolutions` with the leading axis dropped (q (K, 6), residual, flags,
    /// valid, … (K,)) and `status`, `count` ints. `q_ref` is (6,) or (1, 6). Every
    /// argument is checked, with messages naming it (see `ik_one` for the fast path).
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
    ) -> PyResult<Bound<'py, PyAny>> {
        let model = self.model()?;
        let kind = self.kind(solver)?;
        let opts = options(approximate, max_deviation, polish)?;
        let row: [f64; 16] = fixed(t, "T", [4, 4], "(4, 4)")?;
        let reference: Option<[f64; 6]> = match q_ref {
            Some(obj) => Some(fixed(obj, "q_ref", [6], "(6,)")?),
            None => None,
        };
        let mut sol = core::ik::Solutions::default();
        single::ik_one(py, model, kind, &row, reference.as_ref(), &opts, &mut sol)?;
        single::pose_solutions(py, &sol, kind)
    }

    /// The fast path of `sixr.Robot.ik` for one pose (`rust/py/single.rs`): as
    /// [`ik_pose`](Self::ik_pose) with `max_deviation` unbounded, when `t` is a
    /// float64 C-contiguous aligned array of shape (4, 4) and `q_ref` None or such an
    /// array of shape (6,) or (1, 6); `None` for any other input, before any other
    /// argument is looked at, or when `solver`, `approximate`, `polish` are not a str
    /// and bools (the caller then takes the general path, which converts the input or
    /// says what is wrong with it).
    pub(crate) fn ik_one<'py>(
        &self,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
        solver: &Bound<'py, PyAny>,
        q_ref: &Bound<'py, PyAny>,
        approximate: &Bound<'py, PyAny>,
        polish: &Bound<'py, PyAny>,
    ) -> PyResult<Option<Bound<'py, PyAny>>> {
        let Some(row) = single::exact::<16>(t, &[4, 4], false) else {
            return Ok(None);
        };
        let reference = match single::exact::<6>(q_ref, &[6], true) {
            Some(r) => Some(r),
            None if q_ref.is_none() => None,
            None => return Ok(None),
        };
        // Arguments of the wrong type take the general path too, for its messages.
        let (Ok(solver), Ok(approximate), Ok(polish)) = (
            solver.extract::<&str>(),
            approximate.extract::<bool>(),
            polish.extract::<bool>(),
        ) else {
            return Ok(None);
        };
        // The other checks in the general path's order and with its messages.
        let model = self.model()?;
        let kind = self.kind(solver)?;
        let opts = options(approximate, f64::INFINITY, polish)?;
        let mut sol = core::ik::Solutions::default();
        single::ik_one(py, model, kind, &row, reference.as_ref(), &opts, &mut sol)?;
        single::pose_solutions(py, &sol, kind).map(Some)
    }

    /// The fast path of `sixr.Robot.fk` for one joint vector: `q` a float64
    /// C-contiguous aligned array of shape (6,) → a new (4, 4) array, computed on the
    /// calling thread; `None` for any other input (the caller takes the batch path).
    fn fk_one<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Option<Bound<'py, PyArray2<f64>>>> {
        match single::exact::<6>(q, &[6], false) {
            Some(q) => single::fk_one(py, &self.inner, &q).map(Some),
            None => Ok(None),
        }
    }

    fn __repr__(&self) -> String {
        format!(
            "<sixr._core.Robot {:?} ({})>",
            self.inner.name(),
            self.inner.spec().convention.name()
        )
    }
}
