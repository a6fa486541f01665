//! One pose or one joint vector per call: the fast paths of `Robot.ik(T)` with `T`
//! `(4, 4)` and `Robot.fk(q)` with `q` `(6,)`, and the `sixr.IKSolutions` built here.
//!
//! A closed-form IK of one pose is about half a microsecond of core work and an FK a
//! tenth of that, so everything around it counts. Measured on the developers' 2-core
//! host (Python 3.11, per call): releasing and re-taking the GIL 0.2 µs, a borrow of
//! rust-numpy's tracked kind (`try_readonly`/`try_readwrite`) about as much per array,
//! `np.require` in the Python layer 1.3 µs, a dict of results turned into the named
//! tuple by `IKSolutions._make` 0.5 µs more than `tuple.__new__`. Hence:
//!
//! * inputs are taken only when they already are what the core reads — a float64,
//!   C-contiguous, aligned numpy array of the exact shape ([`exact`]); anything else
//!   returns `None` and the Python layer takes the general path, which converts once
//!   and words every error. No check is made twice.
//! * the row is solved on the calling thread ([`crate::run::attached`]): no pool, no
//!   rayon, and the GIL kept for the closed forms; the general solver and
//!   approximate mode (tens of microseconds to milliseconds) release it.
//! * the result is copied into fresh numpy arrays (new, so never borrowed elsewhere)
//!   and the named tuple is made as `tuple.__new__(IKSolutions, fields)` makes it
//!   (the type's `tp_alloc`, then the items: [`solutions`]).
//!
//! The values are those of the batch path for the same row, bit for bit: the same
//! core functions (the four-pose kernels equal the per-pose solver, a core test), the
//! same flag masks (`core::batch::flag_masks`); tests/test_single.py compares them.

use crate::errors::KinematicsError;
use crate::run::{attached, detached};
use crate::views;
use numpy::ndarray::ArrayView2;
use numpy::{PyArray2, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods, ToPyArray};
use pyo3::ffi;
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyTuple, PyType};
use pyo3::{intern, IntoPyObjectExt};
use sixr_core as core;

/// The field names of `sixr.IKSolutions`, in order (checked once against the class).
pub(crate) const FIELDS: [&str; 10] = [
    "q",
    "valid",
    "count",
    "residual",
    "status",
    "singular",
    "within_limits",
    "approximate",
    "solver",
    "flags",
];

/// The `M` values of `obj` when it is a float64 numpy array of exactly `shape` (or,
/// with `batch_of_one`, of `(1, *shape)`), C-contiguous and aligned; `None` for
/// anything else (then the caller takes the general path). Copied out with the GIL
/// held (rust-numpy's untracked `to_vec`, a plain read).
pub(crate) fn exact<const M: usize>(
    obj: &Bound<'_, PyAny>,
    shape: &[usize],
    batch_of_one: bool,
) -> Option<[f64; M]> {
    let arr = obj.cast::<PyArrayDyn<f64>>().ok()?;
    let got = arr.shape();
    let fits = got == shape
        || (batch_of_one
            && got
                .split_first()
                .is_some_and(|(n, rest)| *n == 1 && rest == shape));
    if !fits || !arr.is_c_contiguous() {
        return None;
    }
    // `to_vec` fails on a misaligned buffer (the general path copies those).
    arr.to_vec().ok()?.try_into().ok()
}

/// FK of one joint vector into a new `(4, 4)` array, by the batch kernel on one row
/// (serial below its parallel threshold): the batch path's values and its error for
/// a NaN/inf joint ("q: row 0 …").
pub(crate) fn fk_one<'py>(
    py: Python<'py>,
    robot: &core::Robot,
    q: &[f64; 6],
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let mut t = [0.0; 16];
    attached("fk", || core::batch::fk_batch(robot, q, &mut t))?;
    pose_array(py, &t, 4)
}

/// A new `(rows, len / rows)` float64 array holding `values` (row-major).
fn pose_array<'py>(
    py: Python<'py>,
    values: &[f64],
    rows: usize,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let view = ArrayView2::from_shape((rows, values.len() / rows.max(1)), values)
        .map_err(|e| KinematicsError::new_err(format!("internal shape error: {e}")))?;
    Ok(view.to_pyarray(py))
}

/// Whether a single IK call with `kind` and `opts` releases the GIL: only where the
/// work is long against the release (≈ 0.2 µs): the general solver (≥ 30 µs) and
/// approximate mode (a minimisation); the closed forms (≈ 0.5 µs, tens of µs at
/// most with polish) keep it.
pub(crate) fn releases_gil(kind: core::ik::SolverKind, opts: &core::ik::IkOptions) -> bool {
    opts.approximate || kind == core::ik::SolverKind::General
}

/// IK of one pose into `sol` on the calling thread (see [`releases_gil`]), with the
/// checks of `core::batch::ik_one`.
pub(crate) fn ik_one(
    py: Python<'_>,
    model: &core::ik::IkModel,
    kind: core::ik::SolverKind,
    row: &[f64; 16],
    reference: Option<&[f64; 6]>,
    opts: &core::ik::IkOptions,
    sol: &mut core::ik::Solutions,
) -> PyResult<()> {
    let solve = || core::batch::ik_one_into(model, kind, row, reference, opts, sol);
    if releases_gil(kind, opts) {
        detached(py, "ik", Some(1), solve)
    } else {
        attached("ik", solve)
    }
}

static IK_SOLUTIONS: PyOnceLock<Py<PyType>> = PyOnceLock::new();

/// `sixr.ik.IKSolutions`, imported on first use, with its fields checked against
/// [`FIELDS`] (a mismatch is a build error of the package: reported, not guessed).
fn solutions_type(py: Python<'_>) -> PyResult<&Bound<'_, PyType>> {
    IK_SOLUTIONS
        .get_or_try_init(py, || {
            let cls = py
                .import("sixr.ik")?
                .getattr("IKSolutions")?
                .cast_into::<PyType>()?;
            let fields: Vec<String> = cls.getattr("_fields")?.extract()?;
            if fields != FIELDS || !cls.is_subclass_of::<PyTuple>()? {
                return Err(KinematicsError::new_err(format!(
                    "internal error: sixr.IKSolutions has fields {fields:?} (a tuple \
                     subclass expected), the binding builds {FIELDS:?}; please report"
                )));
            }
            Ok(cls.unbind())
        })
        .map(|t| t.bind(py))
}

/// A `sixr.IKSolutions` from its fields in [`FIELDS`] order, made as
/// `tuple.__new__(IKSolutions, fields)` makes it (CPython's `tuple_subtype_new`:
/// the type's `tp_alloc` for `FIELDS.len()` items, then each item set), without the
/// call through `tuple.__new__`, its argument tuple and the temporary tuple (about
/// 1,000 of the call's 18,000 instructions).
pub(crate) fn solutions<'py>(
    py: Python<'py>,
    fields: [Bound<'py, PyAny>; 10],
) -> PyResult<Bound<'py, PyAny>> {
    let cls = solutions_type(py)?;
    let n = fields.len() as ffi::Py_ssize_t;
    // SAFETY: `cls` is a live `type` object (held by `IK_SOLUTIONS` for the life of
    // the interpreter) and a subclass of `tuple` (checked in `solutions_type`), so
    // its `tp_alloc` slot (inherited from `tuple`: `PyType_GenericAlloc`; the slot is
    // read with `PyType_GetSlot`, valid for heap types such as `NamedTuple` classes
    // and, from 3.10, every type) allocates a tuple object of `n` items, all NULL,
    // with reference count 1 and GC tracking as the type requires — a NULL item is
    // allowed while it is filled (tuple traversal skips NULL). The pointer is owned
    // by the `Bound` at once, so it is released on every exit. `PyTuple_SetItem`
    // accepts a tuple subclass whose reference count is 1 (ours: it was not shared
    // yet), steals the item's reference in all cases, and reports a bad index by
    // returning -1 (then the error is fetched); indices are 0..n.
    #[allow(unsafe_code)]
    unsafe {
        let alloc = ffi::PyType_GetSlot(cls.as_type_ptr(), ffi::Py_tp_alloc);
        if alloc.is_null() {
            return Err(KinematicsError::new_err(
                "internal error: sixr.IKSolutions has no tp_alloc slot; please report",
            ));
        }
        let alloc = std::mem::transmute::<*mut std::ffi::c_void, ffi::allocfunc>(alloc);
        let obj = Bound::from_owned_ptr_or_err(py, alloc(cls.as_type_ptr(), n))?;
        for (i, item) in fields.into_iter().enumerate() {
            if ffi::PyTuple_SetItem(obj.as_ptr(), i as ffi::Py_ssize_t, item.into_ptr()) != 0 {
                return Err(PyErr::fetch(py));
            }
        }
        Ok(obj)
    }
}

/// The solver's name as an interned Python string.
pub(crate) fn solver_name(
    py: Python<'_>,
    kind: core::ik::SolverKind,
) -> &Bound<'_, pyo3::types::PyString> {
    match kind {
        core::ik::SolverKind::Spherical => intern!(py, "spherical"),
        core::ik::SolverKind::Parallel => intern!(py, "parallel"),
        core::ik::SolverKind::General => intern!(py, "general"),
    }
}

/// The `sixr.IKSolutions` of one pose: the first `k` slots of `sol` (q `(k, 6)`,
/// the others `(k,)`), `status` and `count` ints; the seven arrays are views into one
/// `bytes` object ([`views::arrays`]: a third of the instructions of fresh arrays).
pub(crate) fn pose_solutions<'py>(
    py: Python<'py>,
    sol: &core::ik::Solutions,
    kind: core::ik::SolverKind,
) -> PyResult<Bound<'py, PyAny>> {
    use views::{Kind, Part};
    let k = kind.max_solutions();
    let (q, residual, flags) = (
        sol.q.get(..k).unwrap_or_default(),
        sol.residual.get(..k).unwrap_or_default(),
        sol.flags.get(..k).unwrap_or_default(),
    );
    let count: isize = flags
        .iter()
        .map(|f| isize::from(f & core::ik::flags::VALID != 0))
        .sum();
    let (slots, joints) = ([k], [k, 6]);
    let mask = Part {
        kind: Kind::Bool,
        shape: &slots,
    };
    let parts = [
        Part {
            kind: Kind::F64,
            shape: &joints,
        },
        Part {
            kind: Kind::F64,
            shape: &slots,
        },
        Part {
            kind: Kind::U8,
            shape: &slots,
        },
        mask,
        mask,
        mask,
        mask,
    ];
    // The four masks and the count of `core::batch::flag_masks`, for one row of `k`
    // slots (its shape checks and chunking are for batches).
    let [q_a, res_a, fl_a, va, si, li, ap] = views::arrays(py, parts, |bufs| {
        let [qb, rb, fb, masks @ ..] = bufs;
        for (b, x) in qb.chunks_exact_mut(8).zip(q.as_flattened()) {
            b.copy_from_slice(&x.to_ne_bytes());
        }
        for (b, x) in rb.chunks_exact_mut(8).zip(residual) {
            b.copy_from_slice(&x.to_ne_bytes());
        }
        fb.copy_from_slice(flags);
        for (m, bit) in masks.into_iter().zip(core::batch::MASK_BITS) {
            for (b, f) in m.iter_mut().zip(flags) {
                *b = u8::from(f & bit != 0);
            }
        }
    })?;
    solutions(
        py,
        [
            q_a,
            va,
            count.into_bound_py_any(py)?,
            res_a,
            (sol.status as u8).into_bound_py_any(py)?,
            si,
            li,
            ap,
            solver_name(py, kind).clone().into_any(),
            fl_a,
        ],
    )
}
