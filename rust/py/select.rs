//! `sixr._core.select`: choose one solution per pose (see `sixr_core::select`).

use crate::arrays::{borrow_nd, slice, to_numpy};
use crate::errors::PyCoreError;
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use sixr_core as core;

/// Picks one of K solutions per pose: `q` (N, K, 6) float64, `flags` (N, K) uint8,
/// `q_ref` (1, 6) or (N, 6) float64. Returns (q (N, 6), slot (N,) int64, cost (N,)).
#[pyfunction(name = "select")]
#[pyo3(signature = (q, flags, q_ref, sequential, criterion, params, lower=None, upper=None))]
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
pub(crate) fn select_py<'py>(
    py: Python<'py>,
    q: &Bound<'py, PyAny>,
    flags: &Bound<'py, PyAny>,
    q_ref: &Bound<'py, PyAny>,
    sequential: bool,
    criterion: &str,
    params: [f64; 6],
    lower: Option<[f64; 6]>,
    upper: Option<[f64; 6]>,
) -> PyResult<(
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<f64>>,
)> {
    let crit = core::select::Criterion::named(criterion, params).map_err(PyCoreError)?;
    let (qa, qshape) = borrow_nd::<f64>(q, "q", 3, Some(6), "(N, K, 6)", "float64")?;
    let (fa, fshape) = borrow_nd::<u8>(flags, "flags", 2, None, "(N, K)", "uint8")?;
    if fshape.get(..2) != qshape.get(..2) {
        return Err(PyValueError::new_err(format!(
            "flags: expected shape {:?} to match q, got {fshape:?}",
            qshape.get(..2)
        )));
    }
    let (ra, _) = borrow_nd::<f64>(q_ref, "q_ref", 2, Some(6), "(N, 6)", "float64")?;
    let (n, k) = (
        qshape.first().copied().unwrap_or(0),
        qshape.get(1).copied().unwrap_or(0),
    );
    let (qs, fs, rs) = (slice(&qa, "q")?, slice(&fa, "flags")?, slice(&ra, "q_ref")?);
    let mut out_q = vec![0.0; n * 6];
    let mut out_slot = vec![0i64; n];
    let mut out_cost = vec![0.0; n];
    let limits = match (&lower, &upper) {
        (Some(lo), Some(hi)) => Some((lo, hi)),
        _ => None,
    };
    py.detach(|| {
        core::select::select_batch(
            qs,
            fs,
            k.max(1),
            rs,
            sequential,
            &crit,
            limits,
            core::select::Selection {
                q: &mut out_q,
                slot: &mut out_slot,
                cost: &mut out_cost,
            },
        )
    })
    .map_err(PyCoreError)?;
    Ok((
        to_numpy(py, out_q, (n, 6))?,
        to_numpy(py, out_slot, n)?,
        to_numpy(py, out_cost, n)?,
    ))
}
