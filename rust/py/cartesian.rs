//! `sixr._core.cartesian_sample`, `sixr._core.cartesian_deviation`,
//! `sixr._core.cartesian_follow`, `sixr._core.cartesian_rates`,
//! `sixr._core.cartesian_rate_ratio`, `sixr._core.cartesian_midpoint_deviation` and
//! `sixr._core.cartesian_retime`: conversions only; the path sampling, the
//! deviations, the search, the joint rates, their trigger ratios and the re-timing
//! live in `sixr_core::cartesian`.

use crate::arrays::{borrow_nd, fresh_mut, fresh_rw, slice, to_numpy, zeros};
use crate::robot::PyRobot;
use crate::run::{attached, detached};
use crate::traj::PyTrajectory;
use numpy::{PyArray1, PyArray2, PyArray3, PyReadonlyArrayDyn};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use sixr_core::cartesian as core;

/// Poses (M, 4, 4) of a tool path at the parameters `s` (M,), from the segment data
/// that `sixr.cartesian.CartesianPath` builds (all float64, C-contiguous):
/// `vertex_lam` (P,), `seg_len` (P − 1,), `poses` (P, 4, 4), `dp` and `w` (P − 1, 3),
/// `blend` (P − 2,). See `sixr_core::cartesian::sample_path`. On the calling thread:
/// sampling costs tens of nanoseconds per pose.
#[pyfunction(name = "cartesian_sample")]
#[allow(clippy::too_many_arguments)]
pub(crate) fn sample_py<'py>(
    py: Python<'py>,
    vertex_lam: &Bound<'py, PyAny>,
    seg_len: &Bound<'py, PyAny>,
    poses: &Bound<'py, PyAny>,
    dp: &Bound<'py, PyAny>,
    w: &Bound<'py, PyAny>,
    blend: &Bound<'py, PyAny>,
    s: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray3<f64>>> {
    let arrays = GeometryArrays::borrow([vertex_lam, seg_len, poses, dp, w, blend])?;
    let geometry = arrays.geometry()?;
    let (sa, sshape) = borrow_nd::<f64>(s, "s", 1, None, "(M,)", "float64")?;
    let m = sshape.first().copied().unwrap_or(0);
    let ss = slice(&sa, "s")?;
    let out = zeros(py, [m, 4, 4]);
    {
        let mut rw = fresh_rw(&out)?;
        let o = fresh_mut(&mut rw)?;
        attached("cartesian_sample", || core::sample_path(geometry, ss, o))?;
    }
    Ok(out)
}

/// The borrowed segment data of a path (see `cartesian_sample`).
struct GeometryArrays<'py>([PyReadonlyArrayDyn<'py, f64>; 6]);

impl<'py> GeometryArrays<'py> {
    fn borrow(objs: [&Bound<'py, PyAny>; 6]) -> PyResult<Self> {
        // (name, axes, last axis, expected shape) of each array.
        let spec: [(&str, usize, Option<usize>, &str); 6] = [
            ("vertex_lam", 1, None, "(P,)"),
            ("seg_len", 1, None, "(P - 1,)"),
            ("poses", 3, Some(4), "(P, 4, 4)"),
            ("dp", 2, Some(3), "(P - 1, 3)"),
            ("w", 2, Some(3), "(P - 1, 3)"),
            ("blend", 1, None, "(P - 2,)"),
        ];
        let mut out = Vec::with_capacity(6);
        for (obj, (name, ndim, last, expected)) in objs.into_iter().zip(spec) {
            out.push(borrow_nd::<f64>(obj, name, ndim, last, expected, "float64")?.0);
        }
        let arrays: [PyReadonlyArrayDyn<'py, f64>; 6] = out
            .try_into()
            .map_err(|_| PyValueError::new_err("internal error: path segment data"))?;
        Ok(Self(arrays))
    }

    fn geometry(&self) -> PyResult<core::PathGeometry<'_>> {
        let [a, b, c, d, e, f] = &self.0;
        Ok(core::PathGeometry {
            vertex_lam: slice(a, "vertex_lam")?,
            seg_len: slice(b, "seg_len")?,
            poses: slice(c, "poses")?,
            dp: slice(d, "dp")?,
            w: slice(e, "w")?,
            blend: slice(f, "blend")?,
        })
    }
}

/// Deviation (M − 1 or fewer values) of the tool at the joint-space midpoints of the
/// gaps `gaps` (int64 indices) of the joint samples `q` (M, 6) float64 at `s` (M,)
/// from the path (its segment data as for `cartesian_sample`), with `rotation_length`
/// weighting the angle: `FK` of the midpoints, the path at the midpoint parameters
/// and `cartesian_deviation` in one pass. See
/// `sixr_core::cartesian::midpoint_deviation`. On the calling thread.
#[pyfunction(name = "cartesian_midpoint_deviation")]
#[allow(clippy::too_many_arguments)]
pub(crate) fn midpoint_deviation_py<'py>(
    py: Python<'py>,
    robot: PyRef<'py, PyRobot>,
    vertex_lam: &Bound<'py, PyAny>,
    seg_len: &Bound<'py, PyAny>,
    poses: &Bound<'py, PyAny>,
    dp: &Bound<'py, PyAny>,
    w: &Bound<'py, PyAny>,
    blend: &Bound<'py, PyAny>,
    s: &Bound<'py, PyAny>,
    q: &Bound<'py, PyAny>,
    gaps: &Bound<'py, PyAny>,
    rotation_length: f64,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let arrays = GeometryArrays::borrow([vertex_lam, seg_len, poses, dp, w, blend])?;
    let geometry = arrays.geometry()?;
    let (sa, sshape) = borrow_nd::<f64>(s, "s", 1, None, "(M,)", "float64")?;
    let (qa, qshape) = borrow_nd::<f64>(q, "q", 2, Some(6), "(M, 6)", "float64")?;
    if qshape.first() != sshape.first() {
        return Err(PyValueError::new_err(format!(
            "q: expected {} rows (one per s), got {qshape:?}",
            sshape.first().copied().unwrap_or(0)
        )));
    }
    let (ga, gshape) = borrow_nd::<i64>(gaps, "gaps", 1, None, "(G,)", "int64")?;
    let n = gshape.first().copied().unwrap_or(0);
    let (ss, qs, gs) = (slice(&sa, "s")?, slice(&qa, "q")?, slice(&ga, "gaps")?);
    let out = zeros(py, [n]);
    {
        let mut rw = fresh_rw(&out)?;
        let o = fresh_mut(&mut rw)?;
        let r = robot.core();
        attached("cartesian_midpoint_deviation", || {
            core::midpoint_deviation(r, geometry, ss, qs, gs, rotation_length, o)
        })?;
    }
    Ok(out)
}

/// Combined distance (position + `rotation_length` · angle) of pose pairs `a`, `b`
/// (M, 4, 4) float64: (M,). See `sixr_core::cartesian::pose_deviation`. On the
/// calling thread (tens of nanoseconds per pair).
#[pyfunction(name = "cartesian_deviation")]
pub(crate) fn deviation_py<'py>(
    py: Python<'py>,
    a: &Bound<'py, PyAny>,
    b: &Bound<'py, PyAny>,
    rotation_length: f64,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (aa, ashape) = borrow_nd::<f64>(a, "a", 3, Some(4), "(M, 4, 4)", "float64")?;
    let (ba, bshape) = borrow_nd::<f64>(b, "b", 3, Some(4), "(M, 4, 4)", "float64")?;
    if ashape != bshape {
        return Err(PyValueError::new_err(format!(
            "a, b: expected the same shape (M, 4, 4), got {ashape:?} and {bshape:?}"
        )));
    }
    let m = ashape.first().copied().unwrap_or(0);
    let (sa, sb) = (slice(&aa, "a")?, slice(&ba, "b")?);
    let out = zeros(py, [m]);
    {
        let mut rw = fresh_rw(&out)?;
        let o = fresh_mut(&mut rw)?;
        attached("cartesian_deviation", || {
            core::pose_deviation(sa, sb, rotation_length, o)
        })?;
    }
    Ok(out)
}

/// Output of `cartesian_follow`: (q (M, 6), slot (M,), gap (M − 1,) uint8,
/// step (M − 1,), cost, breaks, peak states per layer, truncated).
type FollowOut<'py> = (
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<u8>>,
    Bound<'py, PyArray1<f64>>,
    f64,
    usize,
    usize,
    bool,
);

/// The global branch choice along M samples: `q` (M, K, 6) float64 (NaN-padded IK
/// slots), `valid` (M, K) uint8, `bound` (M − 1, 6) float64 (largest joint step per
/// gap). See `sixr_core::cartesian::follow`.
#[pyfunction(name = "cartesian_follow")]
#[pyo3(signature = (q, valid, bound, lower, upper, weights, start=None, start_tolerance=1e-6))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn follow_py<'py>(
    py: Python<'py>,
    q: &Bound<'py, PyAny>,
    valid: &Bound<'py, PyAny>,
    bound: &Bound<'py, PyAny>,
    lower: [f64; 6],
    upper: [f64; 6],
    weights: [f64; 6],
    start: Option<[f64; 6]>,
    start_tolerance: f64,
) -> PyResult<FollowOut<'py>> {
    let (qa, qshape) = borrow_nd::<f64>(q, "q", 3, Some(6), "(M, K, 6)", "float64")?;
    let (va, vshape) = borrow_nd::<u8>(valid, "valid", 2, None, "(M, K)", "uint8")?;
    if vshape.get(..2) != qshape.get(..2) {
        return Err(PyValueError::new_err(format!(
            "valid: expected shape {:?} to match q, got {vshape:?}",
            qshape.get(..2)
        )));
    }
    let (ba, _) = borrow_nd::<f64>(bound, "bound", 2, Some(6), "(M - 1, 6)", "float64")?;
    let m = qshape.first().copied().unwrap_or(0);
    let k = qshape.get(1).copied().unwrap_or(0).max(1);
    let (qs, vs, bs) = (slice(&qa, "q")?, slice(&va, "valid")?, slice(&ba, "bound")?);
    let out = detached(py, "cartesian_follow", None, || {
        core::follow(
            core::Layers {
                q: qs,
                valid: vs,
                k,
            },
            core::FollowParams {
                bound: bs,
                lower,
                upper,
                weights,
                start,
                start_tolerance,
            },
        )
    })?;
    let gaps = m.saturating_sub(1);
    let gap: Vec<u8> = out.gap.iter().map(|g| *g as u8).collect();
    Ok((
        to_numpy(py, out.q, (m, 6))?,
        to_numpy(py, out.slot, m)?,
        to_numpy(py, gap, gaps)?,
        to_numpy(py, out.step, gaps)?,
        out.cost,
        out.breaks,
        out.peak_states,
        out.truncated,
    ))
}

/// Joint rates `dq/ds` (M, 6) of the joint samples `q` (M, 6) float64 at `s` (M,)
/// float64 along the gaps `gap` (M − 1,) uint8 (0 continuous): `np.gradient` per
/// continuous piece, bit for bit. See `sixr_core::cartesian::joint_rates`. On the
/// calling thread (nanoseconds per sample).
#[pyfunction(name = "cartesian_rates")]
pub(crate) fn rates_py<'py>(
    py: Python<'py>,
    s: &Bound<'py, PyAny>,
    q: &Bound<'py, PyAny>,
    gap: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let (sa, sshape) = borrow_nd::<f64>(s, "s", 1, None, "(M,)", "float64")?;
    let (qa, _) = borrow_nd::<f64>(q, "q", 2, Some(6), "(M, 6)", "float64")?;
    let (ga, _) = borrow_nd::<u8>(gap, "gap", 1, None, "(M - 1,)", "uint8")?;
    let m = sshape.first().copied().unwrap_or(0);
    let (ss, qs, gs) = (slice(&sa, "s")?, slice(&qa, "q")?, slice(&ga, "gap")?);
    let out = zeros(py, [m, 6]);
    {
        let mut rw = fresh_rw(&out)?;
        let o = fresh_mut(&mut rw)?;
        attached("cartesian_rates", || core::joint_rates(ss, qs, gs, o))?;
    }
    Ok(out)
}

/// Output of `cartesian_rate_ratio`: (ratio (M, 6), row maxima (M,)).
type RatioOut<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray1<f64>>);

/// Trigger ratios of the joint rates `rates` (M, 6) float64 (from `cartesian_rates`):
/// `(ratio (M, 6), row_max (M,))` with `per_length` = L/Λ, `threshold` the rate
/// threshold and, optionally, `speed_per_length` = speed/Λ with `vmax` (6,). See
/// `sixr_core::cartesian::rate_ratio`. On the calling thread (nanoseconds per sample).
#[pyfunction(name = "cartesian_rate_ratio")]
#[pyo3(signature = (rates, per_length, threshold, speed_per_length=None, vmax=None))]
pub(crate) fn rate_ratio_py<'py>(
    py: Python<'py>,
    rates: &Bound<'py, PyAny>,
    per_length: f64,
    threshold: f64,
    speed_per_length: Option<f64>,
    vmax: Option<[f64; 6]>,
) -> PyResult<RatioOut<'py>> {
    let (ra, rshape) = borrow_nd::<f64>(rates, "rates", 2, Some(6), "(M, 6)", "float64")?;
    let m = rshape.first().copied().unwrap_or(0);
    let rs = slice(&ra, "rates")?;
    let speed = match (speed_per_length, vmax) {
        (Some(c), Some(v)) => Some((c, v)),
        (None, None) => None,
        _ => {
            return Err(PyValueError::new_err(
                "speed_per_length, vmax: expected both or neither",
            ))
        }
    };
    let trigger = core::RateTrigger {
        per_length,
        threshold,
        speed,
    };
    let ratio = zeros(py, [m, 6]);
    let row_max = zeros(py, [m]);
    {
        let (mut rw, mut mw) = (fresh_rw(&ratio)?, fresh_rw(&row_max)?);
        let (o, mx) = (fresh_mut(&mut rw)?, fresh_mut(&mut mw)?);
        attached("cartesian_rate_ratio", || {
            core::rate_ratio(rs, trigger, o, mx)
        })?;
    }
    Ok((ratio, row_max))
}

/// Output of `cartesian_retime`: (grid (N + 1,), x, x_vel, times (N + 1,), the
/// re-timed trajectory, the path spline, correction).
type RetimeOut<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyTrajectory>,
    Bound<'py, PyTrajectory>,
    f64,
);

/// Time-optimal re-timing of the natural cubic spline through joint samples: `s`
/// (M,) and `q` (M, n) float64; the grid either `sub` (M − 1,) uint64 grid stages
/// per piece or, with `sub=None`, at most `stages` stages grouping the samples. See
/// `sixr_core::cartesian::retime_samples`.
#[pyfunction(name = "cartesian_retime")]
#[pyo3(signature = (s, q, sub, vmax, amax, sd_max, stages=None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn retime_py<'py>(
    py: Python<'py>,
    s: &Bound<'py, PyAny>,
    q: &Bound<'py, PyAny>,
    sub: Option<&Bound<'py, PyAny>>,
    vmax: Vec<f64>,
    amax: Vec<f64>,
    sd_max: f64,
    stages: Option<usize>,
) -> PyResult<RetimeOut<'py>> {
    let (sarr, _) = borrow_nd::<f64>(s, "s", 1, None, "(M,)", "float64")?;
    let (qarr, qshape) = borrow_nd::<f64>(q, "q", 2, None, "(M, n)", "float64")?;
    let n = qshape.get(1).copied().unwrap_or(0);
    let (ss, qs) = (slice(&sarr, "s")?, slice(&qarr, "q")?);
    let subs: Vec<usize> = match (sub, stages) {
        (Some(sub), None) => {
            let (suba, _) = borrow_nd::<u64>(sub, "sub", 1, None, "(M - 1,)", "uint64")?;
            slice(&suba, "sub")?
                .iter()
                .map(|&k| usize::try_from(k).unwrap_or(usize::MAX))
                .collect()
        }
        (None, Some(_)) => Vec::new(),
        _ => {
            return Err(PyValueError::new_err(
                "sub, stages: expected exactly one of them (stages per piece, or the \
                 largest stage count of a grouped grid)",
            ))
        }
    };
    let grid = match stages {
        Some(k) => core::SampleGrid::Group(k),
        None => core::SampleGrid::Split(&subs),
    };
    let (r, spline) = detached(py, "cartesian_retime", None, || {
        core::retime_samples(core::SampledPath {
            s: ss,
            q: qs,
            n,
            grid,
            vmax: &vmax,
            amax: &amax,
            sd_max,
        })
    })?;
    let pts = r.grid.len();
    Ok((
        to_numpy(py, r.grid, pts)?,
        to_numpy(py, r.x, pts)?,
        to_numpy(py, r.x_vel, pts)?,
        to_numpy(py, r.times, pts)?,
        Bound::new(
            py,
            PyTrajectory {
                inner: r.trajectory,
            },
        )?,
        Bound::new(py, PyTrajectory { inner: spline })?,
        r.correction,
    ))
}
