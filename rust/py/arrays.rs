//! Array intake and output for the binding: strict float64 + C-contiguous inputs
//! (the Python layer converts everything else once), outputs moved into numpy.

use numpy::ndarray::{Array, Dimension, IntoDimension};
use numpy::{
    Element, IntoPyArray, PyArray, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn,
    PyUntypedArrayMethods,
};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// Short description of a Python object for error messages: dtype and shape of an
/// array, or the type name.
fn describe(obj: &Bound<'_, PyAny>) -> String {
    let shape = obj.getattr("shape").ok().map(|s| s.to_string());
    let dtype = obj.getattr("dtype").ok().map(|s| s.to_string());
    match (shape, dtype) {
        (Some(s), Some(d)) => format!("array of dtype {d} and shape {s}"),
        _ => obj
            .get_type()
            .name()
            .map(|n| n.to_string())
            .unwrap_or_else(|_| "object".into()),
    }
}

/// A borrowed float64 C-contiguous array whose trailing axes are `tail`, with any
/// leading batch axis; returns it with the batch length N. `expected` is how the
/// shape reads in messages, e.g. "(N, 6)".
pub(crate) fn borrow_f64<'py>(
    obj: &Bound<'py, PyAny>,
    name: &str,
    tail: &[usize],
    expected: &str,
) -> PyResult<(PyReadonlyArrayDyn<'py, f64>, usize)> {
    borrow(obj, name, tail, expected, "float64")
}

/// [`borrow_f64`] for any element type (`dtype` names it in messages).
pub(crate) fn borrow<'py, T: Element>(
    obj: &Bound<'py, PyAny>,
    name: &str,
    tail: &[usize],
    expected: &str,
    dtype: &str,
) -> PyResult<(PyReadonlyArrayDyn<'py, T>, usize)> {
    let arr = obj.cast::<PyArrayDyn<T>>().map_err(|_| {
        PyValueError::new_err(format!(
            "{name}: expected a {dtype} numpy array of shape {expected}, got {}; \
             convert with np.ascontiguousarray({name}, dtype=np.{dtype})",
            describe(obj)
        ))
    })?;
    let ro = arr.try_readonly().map_err(|e| {
        PyValueError::new_err(format!("{name}: array is mutably borrowed elsewhere: {e}"))
    })?;
    let shape = ro.shape();
    let n = match shape.split_first() {
        Some((n, rest)) if rest == tail => *n,
        _ => 0,
    };
    if shape.len() != tail.len() + 1 || shape.get(1..) != Some(tail) {
        return Err(PyValueError::new_err(format!(
            "{name}: expected shape {expected}, got {}",
            shape_text(shape)
        )));
    }
    if !ro.is_c_contiguous() {
        return Err(PyValueError::new_err(format!(
            "{name}: array is not C-contiguous; pass np.ascontiguousarray({name})"
        )));
    }
    Ok((ro, n))
}

/// A borrowed C-contiguous array of exactly `ndim` axes whose last axis is `last`
/// (`None`: any); returns it with its shape.
pub(crate) fn borrow_nd<'py, T: Element>(
    obj: &Bound<'py, PyAny>,
    name: &str,
    ndim: usize,
    last: Option<usize>,
    expected: &str,
    dtype: &str,
) -> PyResult<(PyReadonlyArrayDyn<'py, T>, Vec<usize>)> {
    let arr = obj.cast::<PyArrayDyn<T>>().map_err(|_| {
        PyValueError::new_err(format!(
            "{name}: expected a {dtype} numpy array of shape {expected}, got {}",
            describe(obj)
        ))
    })?;
    let ro = arr.try_readonly().map_err(|e| {
        PyValueError::new_err(format!("{name}: array is mutably borrowed elsewhere: {e}"))
    })?;
    let shape = ro.shape().to_vec();
    if shape.len() != ndim || last.is_some_and(|l| shape.last() != Some(&l)) {
        return Err(PyValueError::new_err(format!(
            "{name}: expected shape {expected}, got {}",
            shape_text(&shape)
        )));
    }
    if !ro.is_c_contiguous() {
        return Err(PyValueError::new_err(format!(
            "{name}: array is not C-contiguous; pass np.ascontiguousarray({name})"
        )));
    }
    Ok((ro, shape))
}

/// The `M` values of one item: a float64 C-contiguous array of `shape`, or of a batch
/// of one (`(1, *shape)`); `expected` is how the shape reads in messages, e.g.
/// "(4, 4)". Copied out.
pub(crate) fn fixed<const M: usize, const D: usize>(
    obj: &Bound<'_, PyAny>,
    name: &str,
    shape: [usize; D],
    expected: &str,
) -> PyResult<[f64; M]> {
    let arr = obj.cast::<PyArrayDyn<f64>>().map_err(|_| {
        PyValueError::new_err(format!(
            "{name}: expected a float64 numpy array of shape {expected}, got {}",
            describe(obj)
        ))
    })?;
    let arr = arr.try_readonly().map_err(|e| {
        PyValueError::new_err(format!("{name}: array is mutably borrowed elsewhere: {e}"))
    })?;
    let got = arr.shape();
    let one = got.len() == D + 1 && got.first() == Some(&1) && got.get(1..) == Some(&shape[..]);
    if got != shape && !one {
        return Err(PyValueError::new_err(format!(
            "{name}: expected shape {expected}, got {}",
            shape_text(got)
        )));
    }
    slice(&arr, name)?.try_into().map_err(|_| {
        PyValueError::new_err(format!("{name}: expected {M} values of shape {expected}"))
    })
}

/// The contiguous data of a borrowed array (always succeeds after [`borrow`]).
pub(crate) fn slice<'a, T: Element>(
    arr: &'a PyReadonlyArrayDyn<'_, T>,
    name: &str,
) -> PyResult<&'a [T]> {
    arr.as_slice()
        .map_err(|e| PyValueError::new_err(format!("{name}: {e}")))
}

/// Moves `data` into a new numpy array of `shape` without copying.
pub(crate) fn to_numpy<'py, T, D>(
    py: Python<'py>,
    data: Vec<T>,
    shape: D,
) -> PyResult<Bound<'py, PyArray<T, D::Dim>>>
where
    T: numpy::Element,
    D: IntoDimension,
    D::Dim: Dimension,
{
    let a = Array::from_shape_vec(shape, data)
        .map_err(|e| PyValueError::new_err(format!("internal shape error: {e}")))?;
    Ok(a.into_pyarray(py))
}

/// A new zero-filled array allocated by numpy (which asks the kernel for huge pages
/// on large arrays: far fewer page faults than a fresh `Vec`), for a kernel to fill.
pub(crate) fn zeros<'py, T: Element, D: IntoDimension>(
    py: Python<'py>,
    dims: D,
) -> Bound<'py, PyArray<T, D::Dim>>
where
    D::Dim: Dimension,
{
    PyArray::zeros(py, dims, false)
}

/// The writable contiguous data of an array this call created. Filling it with the
/// GIL released is sound: no other reference to the array exists until it is returned.
pub(crate) fn fresh_mut<'a, 'py, T: Element, D: Dimension>(
    rw: &'a mut numpy::PyReadwriteArray<'py, T, D>,
) -> PyResult<&'a mut [T]> {
    rw.as_slice_mut()
        .map_err(|e| PyValueError::new_err(format!("internal error: output array: {e}")))
}

/// A writable borrow of an array this call created.
pub(crate) fn fresh_rw<'py, T: Element, D: Dimension>(
    a: &Bound<'py, PyArray<T, D>>,
) -> PyResult<numpy::PyReadwriteArray<'py, T, D>> {
    a.try_readwrite()
        .map_err(|e| PyValueError::new_err(format!("internal error: output array: {e}")))
}

/// A caller-given output array: float64, C-contiguous, writeable, exactly of shape
/// `dims`; the message says what the array is instead.
pub(crate) fn writable_out<'py, const N: usize>(
    obj: &Bound<'py, PyAny>,
    name: &str,
    dims: [usize; N],
) -> PyResult<Bound<'py, PyArray<f64, numpy::ndarray::Dim<[usize; N]>>>>
where
    [usize; N]: IntoDimension<Dim = numpy::ndarray::Dim<[usize; N]>>,
    numpy::ndarray::Dim<[usize; N]>: Dimension,
{
    let want = format!(
        "a writeable C-contiguous float64 array of shape {}",
        shape_text(&dims)
    );
    let arr = obj
        .cast::<PyArray<f64, numpy::ndarray::Dim<[usize; N]>>>()
        .map_err(|_| {
            PyValueError::new_err(format!("{name}: expected {want}, got {}", describe(obj)))
        })?;
    if arr.shape() != dims.as_slice() {
        return Err(PyValueError::new_err(format!(
            "{name}: expected {want}, got shape {}",
            shape_text(arr.shape())
        )));
    }
    if !arr.is_c_contiguous() {
        return Err(PyValueError::new_err(format!(
            "{name}: expected {want}, got a non-C-contiguous array (a strided view or \
             Fortran order)"
        )));
    }
    Ok(arr.clone())
}

/// A writable borrow of the caller-given output `name` (checked by [`writable_out`]);
/// the error says why it cannot be written: read-only, or sharing memory with the
/// input `input` (or in use by another call).
pub(crate) fn out_rw<'py, T: Element, D: Dimension>(
    a: &Bound<'py, PyArray<T, D>>,
    name: &str,
    input: &str,
) -> PyResult<numpy::PyReadwriteArray<'py, T, D>> {
    a.try_readwrite().map_err(|e| {
        PyValueError::new_err(match e {
            numpy::BorrowError::NotWriteable => format!(
                "{name}: the array is read-only (flags.writeable is False); pass a writeable array"
            ),
            _ => format!(
                "{name}: the array overlaps {input} (shares its memory) or is in use by \
                 another call; pass a separate array"
            ),
        })
    })
}

/// A shape as Python prints it: `(3, 4, 4)`, `(5,)`.
pub(crate) fn shape_text(shape: &[usize]) -> String {
    match shape {
        [one] => format!("({one},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}
