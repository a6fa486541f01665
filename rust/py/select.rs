//! `sixr._core.select`: choose one solution per pose (see `sixr_core::select`).

use crate::arrays::{borrow_nd, shape_text, slice, to_numpy};
use crate::run::{chunked, detached, offset_rows, rows, rows_mut};
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use sixr_core as core;

/// Poses of the first chunk of a long selection (`run::chunked`; about a millisecond).
const FIRST: usize = 1 << 14;
/// Chunks are whole multiples of the core's parallel task.
const ALIGN: usize = 256;

/// Picks one of K solutions per pose: `q` (N, K, 6) float64, `flags` (N, K) uint8,
/// `q_ref` (1, 6) or (N, 6) float64. Returns (q (N, 6), slot (N,) int64, cost (N,)).
/// `threads`: the pool size (None: the default).
#[pyfunction(name = "select")]
#[pyo3(signature = (q, flags, q_ref, sequential, criterion, params, lower=None, upper=None, threads=None))]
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
    threads: Option<usize>,
) -> PyResult<(
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<f64>>,
)> {
    let crit =
        core::select::Criterion::named(criterion, params).map_err(crate::errors::PyCoreError)?;
    let (qa, qshape) = borrow_nd::<f64>(q, "q", 3, Some(6), "(N, K, 6)", "float64")?;
    let (fa, fshape) = borrow_nd::<u8>(flags, "flags", 2, None, "(N, K)", "uint8")?;
    if fshape.get(..2) != qshape.get(..2) {
        return Err(PyValueError::new_err(format!(
            "flags: expected shape (N, K) = {} to match q of shape {}, got {}",
            shape_text(qshape.get(..2).unwrap_or_default()),
            shape_text(&qshape),
            shape_text(&fshape)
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
    let kk = k.max(1);
    // One reference per row is cut with the rows (the core's rule: N·6 values with
    // N ≠ 1, not sequential); a sequential selection carries its last choice on.
    let per_row = rs.len() == 6 * n && !sequential && n != 1;
    let mut carry: Vec<f64> = rs.get(..6).unwrap_or(rs).to_vec();
    chunked(py, n, FIRST, ALIGN, |r| {
        let (a, b) = (r.start, r.end);
        let reference: &[f64] = if per_row {
            rows(rs, 6 * a..6 * b)?
        } else if sequential {
            &carry
        } else {
            rs
        };
        let (oq, os, oc) = (
            rows_mut(&mut out_q, 6 * a..6 * b)?,
            rows_mut(&mut out_slot, a..b)?,
            rows_mut(&mut out_cost, a..b)?,
        );
        let (qi, fi) = (rows(qs, 6 * kk * a..6 * kk * b)?, rows(fs, kk * a..kk * b)?);
        detached(py, "select", threads, || {
            core::select::select_batch(
                qi,
                fi,
                kk,
                reference,
                sequential,
                &crit,
                limits,
                core::select::Selection {
                    q: &mut *oq,
                    slot: &mut *os,
                    cost: oc,
                },
            )
            .map_err(|e| if per_row { offset_rows(e, a) } else { e })
        })?;
        if sequential {
            if let Some(last) = os.iter().rposition(|s| *s >= 0) {
                carry = rows(oq, 6 * last..6 * last + 6)?.to_vec();
            }
        }
        Ok(())
    })?;
    Ok((
        to_numpy(py, out_q, (n, 6))?,
        to_numpy(py, out_slot, n)?,
        to_numpy(py, out_cost, n)?,
    ))
}
