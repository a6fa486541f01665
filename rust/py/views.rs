//! Several small numpy arrays made as views into one new numpy array: the arrays of
//! one pose's `sixr.IKSolutions` (`single::pose_solutions`).
//!
//! A fresh numpy array of a few bytes costs about 540 instructions to make (the type's
//! allocation, the dimensions, the data buffer through numpy's memory handler, which
//! is looked up in a context variable per array) and 220 to free, so the seven arrays
//! of one result were a third of a single IK call. A view onto memory that numpy does
//! not allocate skips the handler and the buffer on both sides, and a dtype held here
//! skips its look-up: one uint8 array (the owner) holds every array's values, and
//! each array is a writeable, C-contiguous, aligned view with the owner as its
//! `base`, as `np.split` or a row of a 2-D array is. The owner is reachable only as
//! the views' `base`; numpy refuses to resize an array that others reference.
//! (A `bytes` owner would be cheaper still, but numpy 2 then refuses to set a view's
//! `WRITEABLE` flag again once it was cleared.)

use numpy::npyffi::{self, npy_intp, PyArrayObject, PY_ARRAY_API};
use numpy::{PyArrayDescr, PyArrayDescrMethods};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use std::os::raw::{c_int, c_void};

/// The dtypes of the views: float64, uint8 and bool (numpy's own descriptors,
/// fetched once).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Kind {
    F64,
    U8,
    Bool,
}

impl Kind {
    fn size(self) -> usize {
        match self {
            Kind::F64 => 8,
            Kind::U8 | Kind::Bool => 1,
        }
    }
}

static DTYPES: PyOnceLock<[Py<PyArrayDescr>; 3]> = PyOnceLock::new();

fn dtype(py: Python<'_>, kind: Kind) -> &Py<PyArrayDescr> {
    let all = DTYPES.get_or_init(py, || {
        [
            numpy::dtype::<f64>(py).unbind(),
            numpy::dtype::<u8>(py).unbind(),
            numpy::dtype::<bool>(py).unbind(),
        ]
    });
    match kind {
        Kind::F64 => &all[0],
        Kind::U8 => &all[1],
        Kind::Bool => &all[2],
    }
}

/// One array of a [`Block`]: its dtype and shape (C order).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Part<'a> {
    pub kind: Kind,
    pub shape: &'a [usize],
}

impl Part<'_> {
    fn bytes(&self) -> usize {
        self.shape.iter().product::<usize>() * self.kind.size()
    }
}

/// The bytes a part takes in the block: its own, rounded up to 8 (the next part's
/// alignment).
fn padded(p: &Part<'_>) -> usize {
    p.bytes().div_ceil(8) * 8
}

/// A new uint8 numpy array (the owner) with room for `parts` (each at an
/// 8-byte-aligned offset), their values written in by the caller (`fill`), then one
/// numpy view per part with the owner as its base.
pub(crate) fn arrays<'py, const N: usize>(
    py: Python<'py>,
    parts: [Part<'_>; N],
    fill: impl FnOnce([&mut [u8]; N]),
) -> PyResult<[Bound<'py, PyAny>; N]> {
    let mut offsets = [0usize; N];
    let mut end = 0usize;
    for (off, p) in offsets.iter_mut().zip(&parts) {
        *off = end;
        end += padded(p);
    }
    // 7 bytes of slack so that the first part can start 8-byte aligned wherever the
    // owner's buffer starts (numpy's allocator aligns to 16: no shift in practice).
    let len = end + 7;
    let owner = new_array(py, Kind::U8, &[len], std::ptr::null_mut())?;
    // SAFETY: `owner` is a new C-contiguous uint8 numpy array of `len` elements
    // (checked: `new_array` made it), so its data pointer addresses `len` bytes
    // that numpy allocated for it and frees with it. It is not shared yet
    // (reference count 1, not reachable from Python), so writing its buffer once
    // through the slices below is allowed; they end before the views are made. The
    // buffer is zeroed first (every byte initialised).
    #[allow(unsafe_code)]
    let base = unsafe {
        let raw = (*npyffi::_PyArray_GET_ITEM_DATA(owner.as_ptr().cast::<PyArrayObject>()))
            .data
            .cast::<u8>();
        if !raw.is_null() {
            std::slice::from_raw_parts_mut(raw, len).fill(0);
        }
        raw
    };
    if base.is_null() {
        return Err(pyo3::exceptions::PyMemoryError::new_err(
            "no buffer for a result",
        ));
    }
    let shift = base.align_offset(8).min(7);
    {
        #[allow(unsafe_code)]
        // SAFETY: as above: the buffer is `len` bytes, initialised, not shared; this
        // is the only live reference into it while `fill` runs.
        let buf = unsafe { std::slice::from_raw_parts_mut(base, len) };
        let mut rest = buf.get_mut(shift..shift + end).unwrap_or_default();
        let slices = parts.map(|p| {
            let (head, tail) = std::mem::take(&mut rest)
                .split_at_mut_checked(padded(&p))
                .unwrap_or_default();
            rest = tail;
            head.get_mut(..p.bytes()).unwrap_or_default()
        });
        fill(slices);
    }
    let mut out: [Option<Bound<'py, PyAny>>; N] = std::array::from_fn(|_| None);
    for ((slot, off), p) in out.iter_mut().zip(&offsets).zip(&parts) {
        // SAFETY: `shift + off + bytes ≤ len` (the offsets were laid out in `end`), so
        // the view covers bytes of the owner's buffer, aligned to 8 (the dtype's
        // alignment at most), alive while the view holds the owner as its base.
        #[allow(unsafe_code)]
        let data = unsafe { base.add(shift + off).cast::<c_void>() };
        let arr = new_array(py, p.kind, p.shape, data)?;
        // SAFETY: `arr` is a numpy array (made above) without a base; the call
        // steals the reference to the owner in every case (decref'd on failure).
        #[allow(unsafe_code)]
        let failed = unsafe {
            PY_ARRAY_API.PyArray_SetBaseObject(
                py,
                arr.as_ptr().cast::<PyArrayObject>(),
                owner.clone().into_ptr(),
            ) != 0
        };
        if failed {
            return Err(PyErr::fetch(py));
        }
        *slot = Some(arr);
    }
    // Every entry is `Some` here (a failure returned above).
    Ok(out.map(|a| a.unwrap_or_else(|| owner.clone().into_any())))
}

/// A new C-contiguous numpy array of `kind` and `shape` (at most 2 dimensions): over
/// `data` when it is not null (not owned: the caller sets a base that keeps it
/// alive), else over a buffer numpy allocates (uninitialised).
fn new_array<'py>(
    py: Python<'py>,
    kind: Kind,
    shape: &[usize],
    data: *mut c_void,
) -> PyResult<Bound<'py, PyAny>> {
    let mut dims = [0 as npy_intp; 2];
    if shape.len() > dims.len() {
        return Err(pyo3::exceptions::PyRuntimeError::new_err(
            "internal error: a result view of more than 2 dimensions; please report",
        ));
    }
    for (d, s) in dims.iter_mut().zip(shape) {
        *d = npy_intp::try_from(*s)
            .map_err(|_| pyo3::exceptions::PyOverflowError::new_err("result too large"))?;
    }
    let descr = dtype(py, kind).clone_ref(py).into_bound(py);
    // SAFETY: `PyArray_NewFromDescr` steals the descriptor reference (also on
    // failure), reads `shape.len() ≤ 2` dimensions from `dims`, computes C strides
    // (strides NULL, no Fortran flag) and allocates the buffer when `data` is null,
    // else takes `data` without owning it (the caller's contract); NULL is an error
    // with an exception set. The API table and the array type come from
    // rust-numpy's capsule import (numpy is imported: `dtype` fetched from it).
    #[allow(unsafe_code)]
    unsafe {
        let ptr = PY_ARRAY_API.PyArray_NewFromDescr(
            py,
            npyffi::get_type_object(py, npyffi::NpyTypes::PyArray_Type),
            descr.into_dtype_ptr(),
            shape.len() as c_int,
            dims.as_mut_ptr(),
            std::ptr::null_mut(),
            data,
            npyffi::NPY_ARRAY_CARRAY,
            std::ptr::null_mut(),
        );
        Bound::from_owned_ptr_or_err(py, ptr)
    }
}
