//! `sixr._core.Trajectory` and the trajectory constructors: conversions only, the
//! methods live in `sixr_core::traj`.
//!
//! Inputs are float64 C-contiguous arrays: per-joint vectors `(n,)`, point lists
//! `(K, n)`, times `(K,)`; `sixr.traj` converts everything else first.

use crate::arrays::{borrow_f64, slice, to_numpy};
use crate::errors::PyCoreError;
use crate::run::{chunked, detached, guarded, rows, rows_mut};
use numpy::{
    PyArray1, PyArray2, PyArray3, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn,
    PyReadwriteArray2, PyUntypedArrayMethods,
};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use sixr_core::traj as core;

/// A trajectory: one piecewise polynomial per joint on shared breakpoints.
#[pyclass(name = "Trajectory", module = "sixr._core", frozen)]
#[derive(Debug)]
pub struct PyTrajectory {
    pub inner: core::Pp,
}

/// Time points of the first chunk of a long sampling call (`run::chunked`): whole
/// parallel tasks of the core's sampler.
const SAMPLE_FIRST: usize = 16 * core::SAMPLE_CHUNK;

/// A trajectory from the core constructor `make` (named `what` if it panics).
fn wrap(what: &str, make: impl FnOnce() -> sixr_core::Result<core::Pp>) -> PyResult<PyTrajectory> {
    Ok(PyTrajectory {
        inner: guarded(what, make)?.map_err(PyCoreError)?,
    })
}

/// A 1-D float64 array as an owned vector.
fn vector(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
    let (arr, _) = borrow_f64(obj, name, &[], "(n,)")?;
    Ok(slice(&arr, name)?.to_vec())
}

/// A 2-D float64 array `(K, n)`: the borrowed array and `n`.
fn matrix<'py>(
    obj: &Bound<'py, PyAny>,
    name: &str,
) -> PyResult<(PyReadonlyArrayDyn<'py, f64>, usize)> {
    let cols = obj
        .cast::<PyArrayDyn<f64>>()
        .ok()
        .and_then(|a| (a.ndim() == 2).then(|| a.shape().get(1).copied()).flatten());
    let Some(n) = cols else {
        return Err(PyValueError::new_err(format!(
            "{name}: expected a float64 numpy array of shape (K, n)"
        )));
    };
    let (arr, _) = borrow_f64(obj, name, &[n], "(K, n)")?;
    Ok((arr, n))
}

/// A mutable borrow of an array this module just created.
fn fresh_rw<'py>(a: &Bound<'py, PyArray2<f64>>) -> PyResult<PyReadwriteArray2<'py, f64>> {
    a.try_readwrite()
        .map_err(|e| PyValueError::new_err(format!("internal error: output array: {e}")))
}

/// The contiguous data of a mutably borrowed array.
fn slice_mut<'a>(a: &'a mut PyReadwriteArray2<'_, f64>) -> PyResult<&'a mut [f64]> {
    a.as_slice_mut()
        .map_err(|e| PyValueError::new_err(format!("internal error: output array: {e}")))
}

fn limits(vmax: Option<Vec<f64>>, amax: Option<Vec<f64>>, jmax: Option<Vec<f64>>) -> core::Limits {
    core::Limits { vmax, amax, jmax }
}

/// One kind of limit: (order, worst ratio, joint, time, peak, limit, ratios per joint).
type KindTuple = (usize, f64, usize, f64, f64, f64, Vec<f64>);

#[pymethods]
impl PyTrajectory {
    /// Builds a trajectory from breakpoints `(S + 1,)` and coefficients `(S, n, order)`
    /// (ascending powers of the time since each segment's start).
    #[new]
    fn new(breaks: &Bound<'_, PyAny>, coefs: &Bound<'_, PyAny>) -> PyResult<Self> {
        let b = vector(breaks, "breaks")?;
        let shape = coefs
            .cast::<PyArrayDyn<f64>>()
            .ok()
            .filter(|a| a.ndim() == 3)
            .map(|a| a.shape().to_vec());
        let (n, order) = match shape.as_deref() {
            Some([_, n, o]) => (*n, *o),
            _ => {
                return Err(PyValueError::new_err(
                    "coefs: expected a float64 numpy array of shape (S, n, order)",
                ))
            }
        };
        let (arr, _) = borrow_f64(coefs, "coefs", &[n, order], "(S, n, order)")?;
        let c = slice(&arr, "coefs")?.to_vec();
        wrap("Trajectory", || core::Pp::new(n, order, b, c))
    }

    /// Duration in seconds.
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.duration()
    }
    /// Number of joints.
    #[getter]
    fn n_joints(&self) -> usize {
        self.inner.n_joints()
    }
    /// Coefficients per polynomial (padded to 4, 6 or 8).
    #[getter]
    fn order(&self) -> usize {
        self.inner.order()
    }
    /// Breakpoints `(S + 1,)`, seconds.
    #[getter]
    fn breaks<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let b = self.inner.breaks().to_vec();
        let len = b.len();
        to_numpy(py, b, len)
    }
    /// Coefficients `(S, n, order)`, ascending powers of local time.
    #[getter]
    fn coefs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let p = &self.inner;
        to_numpy(
            py,
            p.coefs().to_vec(),
            (p.segments(), p.n_joints(), p.order()),
        )
    }

    /// Samples at `t` `(M,)`: `(q, qd, qdd, qddd)`, each `(M, n)`. GIL released;
    /// `threads`: the pool size (None: the default).
    ///
    /// The outputs are allocated by numpy (which asks the kernel for huge pages on
    /// large arrays, halving the cost of faulting in fresh memory) and filled while
    /// detached: they are created here and no other reference to them exists until
    /// they are returned, so no other thread can observe the writes.
    #[allow(clippy::type_complexity)]
    #[pyo3(signature = (t, threads=None))]
    fn sample<'py>(
        &self,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
        threads: Option<usize>,
    ) -> PyResult<(
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
    )> {
        let (arr, m) = borrow_f64(t, "t", &[], "(M,)")?;
        let ts = slice(&arr, "t")?;
        let n = self.inner.n_joints();
        let outs: [Bound<'py, PyArray2<f64>>; 4] =
            std::array::from_fn(|_| PyArray2::zeros(py, [m, n], false));
        {
            let mut rw = Vec::with_capacity(4);
            for a in &outs {
                rw.push(fresh_rw(a)?);
            }
            let [a, b, c, d] = &mut rw[..] else {
                return Err(PyValueError::new_err("internal error: output arrays"));
            };
            let (sa, sb, sc, sd) = (slice_mut(a)?, slice_mut(b)?, slice_mut(c)?, slice_mut(d)?);
            let pp = &self.inner;
            chunked(py, m, SAMPLE_FIRST, core::SAMPLE_CHUNK, |r| {
                let (x, y) = (n * r.start, n * r.end);
                let (ta, qa, qb, qc, qe) = (
                    rows(ts, r.start..r.end)?,
                    rows_mut(sa, x..y)?,
                    rows_mut(sb, x..y)?,
                    rows_mut(sc, x..y)?,
                    rows_mut(sd, x..y)?,
                );
                detached(py, "Trajectory.sample", threads, || {
                    pp.sample(ta, qa, qb, qc, qe)
                })
            })?;
        }
        let [q, qd, qdd, qddd] = outs;
        Ok((q, qd, qdd, qddd))
    }

    /// Positions only at `t` `(M,)`: `q` `(M, n)`. GIL released (output allocated
    /// by numpy and filled before anyone else can see it, as in `sample`).
    #[pyo3(signature = (t, threads=None))]
    fn positions<'py>(
        &self,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
        threads: Option<usize>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (arr, m) = borrow_f64(t, "t", &[], "(M,)")?;
        let ts = slice(&arr, "t")?;
        let n = self.inner.n_joints();
        let q = PyArray2::zeros(py, [m, n], false);
        {
            let mut rw = fresh_rw(&q)?;
            let s = slice_mut(&mut rw)?;
            let pp = &self.inner;
            chunked(py, m, SAMPLE_FIRST, core::SAMPLE_CHUNK, |r| {
                let (ta, qa) = (
                    rows(ts, r.start..r.end)?,
                    rows_mut(s, n * r.start..n * r.end)?,
                );
                detached(py, "Trajectory.positions", threads, || pp.positions(ta, qa))
            })?;
        }
        Ok(q)
    }

    /// Samples at `t` `(M,)` into caller-owned float64 C-contiguous `(M, n)` arrays
    /// (distinct, writeable). They are Python-visible, so the GIL is kept while the
    /// core (multi-threaded, `threads`: the pool size) fills them.
    #[pyo3(signature = (t, q, qd, qdd, qddd, threads=None))]
    #[allow(clippy::too_many_arguments)]
    fn sample_into<'py>(
        &self,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
        q: &Bound<'py, PyArray2<f64>>,
        qd: &Bound<'py, PyArray2<f64>>,
        qdd: &Bound<'py, PyArray2<f64>>,
        qddd: &Bound<'py, PyArray2<f64>>,
        threads: Option<usize>,
    ) -> PyResult<()> {
        let (arr, m) = borrow_f64(t, "t", &[], "(M,)")?;
        let ts = slice(&arr, "t")?;
        let borrow = |a: &Bound<'py, PyArray2<f64>>| {
            a.try_readwrite().map_err(|e| {
                PyValueError::new_err(format!(
                    "out: arrays must be writeable, distinct and not in use: {e}"
                ))
            })
        };
        let (mut a, mut b, mut c, mut d) = (borrow(q)?, borrow(qd)?, borrow(qdd)?, borrow(qddd)?);
        let contiguous = |e: numpy::AsSliceError| {
            PyValueError::new_err(format!("out: arrays must be C-contiguous: {e}"))
        };
        let (sa, sb, sc, sd) = (
            a.as_slice_mut().map_err(contiguous)?,
            b.as_slice_mut().map_err(contiguous)?,
            c.as_slice_mut().map_err(contiguous)?,
            d.as_slice_mut().map_err(contiguous)?,
        );
        let n = self.inner.n_joints();
        for (name, out) in [("q", &*sa), ("qd", &*sb), ("qdd", &*sc), ("qddd", &*sd)] {
            if out.len() != m * n {
                return Err(PyValueError::new_err(format!(
                    "out: expected ({m}, {n}) arrays, got {name} with {} values",
                    out.len()
                )));
            }
        }
        let pp = &self.inner;
        chunked(py, m, SAMPLE_FIRST, core::SAMPLE_CHUNK, |r| {
            let (x, y) = (n * r.start, n * r.end);
            let (ta, qa, qb, qc, qe) = (
                rows(ts, r.start..r.end)?,
                rows_mut(sa, x..y)?,
                rows_mut(sb, x..y)?,
                rows_mut(sc, x..y)?,
                rows_mut(sd, x..y)?,
            );
            let run = || {
                sixr_core::pool::with_threads(threads, || pp.sample(ta, qa, qb, qc, qe))
                    .and_then(|r| r)
            };
            guarded("Trajectory.sample", run)?.map_err(|e| PyCoreError(e).into())
        })
    }

    /// Exact peak |velocity|, |acceleration|, |jerk| per joint and their times:
    /// `(values (3, n), times (3, n))`; ∞ where the order below jumps.
    #[allow(clippy::type_complexity)]
    fn peaks<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>)> {
        let pk = guarded("Trajectory.peaks", || core::limits::peaks(&self.inner))?;
        let n = self.inner.n_joints();
        let v: Vec<f64> = pk.value.concat();
        let t: Vec<f64> = pk.time.concat();
        Ok((to_numpy(py, v, (3, n))?, to_numpy(py, t, (3, n))?))
    }

    /// Largest jump of position, velocity and acceleration at interior breakpoints.
    fn jumps(&self) -> PyResult<[f64; 3]> {
        guarded("Trajectory.jumps", || self.inner.jumps())
    }

    /// Checks against per-joint limits (lists of n values or None): one tuple
    /// `(order, ratio, joint, time, peak, limit, ratios)` or None per order 1..3, and
    /// the time-scaling factor of the shortest feasible duration.
    #[pyo3(signature = (vmax=None, amax=None, jmax=None))]
    fn check(
        &self,
        vmax: Option<Vec<f64>>,
        amax: Option<Vec<f64>>,
        jmax: Option<Vec<f64>>,
    ) -> PyResult<(Vec<Option<KindTuple>>, f64)> {
        let lim = limits(vmax, amax, jmax);
        let r = guarded("Trajectory.check", || {
            core::limits::check(&self.inner, &lim)
        })?
        .map_err(PyCoreError)?;
        let kinds = r
            .kinds
            .into_iter()
            .map(|k| k.map(|k| (k.order, k.ratio, k.joint, k.time, k.peak, k.limit, k.ratios)))
            .collect();
        Ok((kinds, r.factor))
    }

    /// Re-timed to the shortest duration within the limits: `(trajectory, factor)`.
    #[pyo3(signature = (vmax=None, amax=None, jmax=None))]
    fn scaled(
        &self,
        vmax: Option<Vec<f64>>,
        amax: Option<Vec<f64>>,
        jmax: Option<Vec<f64>>,
    ) -> PyResult<(PyTrajectory, f64)> {
        let lim = limits(vmax, amax, jmax);
        let (pp, k) = guarded("Trajectory.scaled", || {
            core::limits::scaled(&self.inner, &lim)
        })?
        .map_err(PyCoreError)?;
        Ok((PyTrajectory { inner: pp }, k))
    }

    /// Uniform time scaling by `factor` (new duration `factor · duration`).
    fn time_scaled(&self, factor: f64) -> PyResult<PyTrajectory> {
        wrap("Trajectory.time_scaled", || self.inner.time_scaled(factor))
    }

    fn __repr__(&self) -> String {
        format!(
            "<sixr._core.Trajectory n_joints={} duration={} segments={}>",
            self.inner.n_joints(),
            self.inner.duration(),
            self.inner.segments()
        )
    }
}

/// Cubic with end velocities (eqs. (31)–(33) when they are zero).
#[pyfunction(name = "traj_cubic")]
pub(crate) fn cubic_py(
    q0: &Bound<'_, PyAny>,
    qf: &Bound<'_, PyAny>,
    duration: f64,
    v0: &Bound<'_, PyAny>,
    vf: &Bound<'_, PyAny>,
) -> PyResult<PyTrajectory> {
    let (q0, qf) = (vector(q0, "q0")?, vector(qf, "qf")?);
    let (v0, vf) = (vector(v0, "v0")?, vector(vf, "vf")?);
    wrap("traj.cubic", || core::cubic(&q0, &qf, duration, &v0, &vf))
}

/// Quintic with end velocities and accelerations.
#[pyfunction(name = "traj_quintic")]
#[allow(clippy::too_many_arguments)]
pub(crate) fn quintic_py(
    q0: &Bound<'_, PyAny>,
    qf: &Bound<'_, PyAny>,
    duration: f64,
    v0: &Bound<'_, PyAny>,
    vf: &Bound<'_, PyAny>,
    a0: &Bound<'_, PyAny>,
    af: &Bound<'_, PyAny>,
) -> PyResult<PyTrajectory> {
    let (q0, qf) = (vector(q0, "q0")?, vector(qf, "qf")?);
    let (v0, vf) = (vector(v0, "v0")?, vector(vf, "vf")?);
    let (a0, af) = (vector(a0, "a0")?, vector(af, "af")?);
    wrap("traj.quintic", || {
        core::quintic(&q0, &qf, duration, &v0, &vf, &a0, &af)
    })
}

/// Cubic segments through via points; `mode` is "given" (with `velocities`
/// `(K, n)`), "heuristic" or "continuous" (with `bc` "clamped" or "natural").
#[pyfunction(name = "traj_via_cubic")]
#[pyo3(signature = (points, times, mode, velocities, bc, v0, vf))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn via_cubic_py(
    points: &Bound<'_, PyAny>,
    times: &Bound<'_, PyAny>,
    mode: &str,
    velocities: Option<&Bound<'_, PyAny>>,
    bc: &str,
    v0: &Bound<'_, PyAny>,
    vf: &Bound<'_, PyAny>,
) -> PyResult<PyTrajectory> {
    let (parr, n) = matrix(points, "points")?;
    let p = slice(&parr, "points")?;
    let t = vector(times, "times")?;
    let (v0, vf) = (vector(v0, "v0")?, vector(vf, "vf")?);
    let given = match velocities {
        Some(v) => Some(matrix(v, "velocities")?.0),
        None => None,
    };
    let given_slice = match &given {
        Some(a) => Some(slice(a, "velocities")?),
        None => None,
    };
    let vel = core::ViaVelocities::named(mode, given_slice, bc).map_err(PyCoreError)?;
    wrap("traj.via_cubic", || {
        core::via_cubic(p, n, &t, vel, &v0, &vf)
    })
}

/// Point-to-point linear segments with parabolic blends.
#[pyfunction(name = "traj_lspb")]
pub(crate) fn lspb_py(
    q0: &Bound<'_, PyAny>,
    qf: &Bound<'_, PyAny>,
    duration: f64,
    blend: f64,
) -> PyResult<PyTrajectory> {
    let (q0, qf) = (vector(q0, "q0")?, vector(qf, "qf")?);
    wrap("traj.lspb", || core::lspb(&q0, &qf, duration, blend))
}

/// Linear segments with parabolic blends through via points.
#[pyfunction(name = "traj_via_lspb")]
pub(crate) fn via_lspb_py(
    points: &Bound<'_, PyAny>,
    times: &Bound<'_, PyAny>,
    blend: f64,
) -> PyResult<PyTrajectory> {
    let (parr, n) = matrix(points, "points")?;
    let p = slice(&parr, "points")?;
    let t = vector(times, "times")?;
    wrap("traj.via_lspb", || core::via_lspb(p, n, &t, blend))
}

/// Interpolating B-spline (degree 3 or 5) with end derivatives.
#[pyfunction(name = "traj_bspline_interp")]
#[allow(clippy::too_many_arguments)]
pub(crate) fn bspline_interp_py(
    points: &Bound<'_, PyAny>,
    times: &Bound<'_, PyAny>,
    degree: usize,
    v0: &Bound<'_, PyAny>,
    vf: &Bound<'_, PyAny>,
    a0: &Bound<'_, PyAny>,
    af: &Bound<'_, PyAny>,
) -> PyResult<PyTrajectory> {
    let (parr, n) = matrix(points, "points")?;
    let p = slice(&parr, "points")?;
    let t = vector(times, "times")?;
    let (v0, vf) = (vector(v0, "v0")?, vector(vf, "vf")?);
    let (a0, af) = (vector(a0, "a0")?, vector(af, "af")?);
    wrap("traj.bspline", || {
        core::bspline_interp(p, n, &t, degree, &v0, &vf, &a0, &af)
    })
}

/// B-spline with the points as control points on clamped knots over `breaks`.
#[pyfunction(name = "traj_bspline_control")]
pub(crate) fn bspline_control_py(
    points: &Bound<'_, PyAny>,
    breaks: &Bound<'_, PyAny>,
    degree: usize,
) -> PyResult<PyTrajectory> {
    let (parr, n) = matrix(points, "points")?;
    let p = slice(&parr, "points")?;
    let b = vector(breaks, "times")?;
    wrap("traj.bspline", || core::bspline_control(p, n, &b, degree))
}

/// The hybrid (improved) method.
#[pyfunction(name = "traj_hybrid")]
pub(crate) fn hybrid_py(
    q0: &Bound<'_, PyAny>,
    qf: &Bound<'_, PyAny>,
    duration: f64,
    switch: f64,
    blend: f64,
) -> PyResult<PyTrajectory> {
    let (q0, qf) = (vector(q0, "q0")?, vector(qf, "qf")?);
    wrap("traj.hybrid", || {
        core::hybrid(&q0, &qf, duration, core::HybridParams { switch, blend })
    })
}

/// Timing of a hybrid move per unit distance: `(switch_time, ramp_time,
/// cruise_speed, peak_acceleration)`.
#[pyfunction(name = "traj_hybrid_timing")]
pub(crate) fn hybrid_timing_py(
    duration: f64,
    switch: f64,
    blend: f64,
) -> PyResult<(f64, f64, f64, f64)> {
    let tm = guarded("traj.hybrid_timing", || {
        core::HybridParams { switch, blend }.timing(duration)
    })?
    .map_err(PyCoreError)?;
    Ok((
        tm.switch_time,
        tm.ramp_time,
        tm.cruise_speed,
        tm.peak_acceleration,
    ))
}
