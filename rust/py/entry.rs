//! The C-level entry of `sixr.Robot.ik`: a method descriptor of the Python class
//! (CPython's `method_descriptor`, as a C type's methods are), installed over the
//! documented Python method, which it calls for every call it does not take itself.
//!
//! A Python method with keyword-only parameters costs about 1,250 instructions per
//! call in CPython 3.11 before its body runs (no call specialisation for such
//! signatures, and one dict look-up per absent keyword default), and its call of the
//! binding with five arguments about 600 more — together a tenth of a single IK call.
//! The descriptor is called by CPython's vectorcall without a frame or a bound
//! method, so `robot.ik(T)` and `robot.ik(T, solver)` go straight to the binding's
//! fast path (`PyRobot::ik_one` with the Python method's defaults, the very call that
//! method makes first). Every other call (keywords, other inputs, errors of argument
//! binding) goes to the Python method (`Robot._ik`, the same function object, so its
//! messages and results are the same), with the arguments as given.
//!
//! The descriptor's `__doc__` and `__text_signature__` are those of the Python method
//! (passed in by `robot.py`), so `help`, `inspect.signature` and documentation tools
//! show the same method; type checkers read the Python definition.

use crate::robot::PyRobot;
use pyo3::exceptions::{PyRuntimeError, PyTypeError};
use pyo3::ffi;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString, PyTuple, PyType};
use pyo3::{intern, IntoPyObjectExt};
use std::ffi::CString;

/// `robot.ik(...)` from CPython: `slf` the `Robot`, `args[..nargs]` the positional
/// arguments, then one value per name of `kwnames` (a tuple, or NULL).
#[allow(unsafe_code)]
unsafe extern "C" fn ik_entry(
    slf: *mut ffi::PyObject,
    args: *const *mut ffi::PyObject,
    nargs: ffi::Py_ssize_t,
    kwnames: *mut ffi::PyObject,
) -> *mut ffi::PyObject {
    // SAFETY: CPython calls a method descriptor's C function with the GIL held (the
    // thread is attached), `slf` a live object that is an instance of the
    // descriptor's class (checked by the descriptor), `args` pointing to `nargs`
    // positional values followed by `len(kwnames)` keyword values, all borrowed for
    // the call, and `kwnames` NULL or a tuple of str. No panic crosses this frame:
    // the body runs under `catch_unwind`, its error or panic becomes the raised
    // exception and NULL.
    #[allow(unsafe_code)]
    unsafe {
        let py = Python::assume_attached();
        let slf = Bound::from_borrowed_ptr(py, slf);
        let kw = Bound::from_borrowed_ptr_or_opt(py, kwnames);
        let nargs = usize::try_from(nargs).unwrap_or(0);
        let nkw = kw.as_ref().map_or(0, |k| k.len().unwrap_or(0));
        let arg = |i: usize| Bound::from_borrowed_ptr(py, *args.add(i));
        let run = std::panic::AssertUnwindSafe(|| {
            if kw.is_none() && (nargs == 1 || nargs == 2) {
                let solver = (nargs == 2).then(|| arg(1));
                if let Some(sol) = fast(py, &slf, &arg(0), solver.as_ref())? {
                    return Ok(sol);
                }
            }
            let argv: Vec<Bound<'_, PyAny>> = (0..nargs + nkw).map(arg).collect();
            general(py, &slf, &argv, nargs, kw.as_ref())
        });
        let result = match std::panic::catch_unwind(run) {
            Ok(r) => r,
            Err(_) => Err(pyo3::panic::PanicException::new_err(
                "internal error in sixr.Robot.ik (a Rust panic); please report",
            )),
        };
        match result {
            Ok(obj) => obj.into_ptr(),
            Err(e) => {
                e.restore(py);
                std::ptr::null_mut()
            }
        }
    }
}

/// The fast path of [`ik_entry`] for `robot.ik(t)` and `robot.ik(t, solver)`: the
/// first call of the Python method, `robot._core.ik_one(t, solver, None, False,
/// True)` (`None` when it does not take the input).
fn fast<'py>(
    py: Python<'py>,
    slf: &Bound<'py, PyAny>,
    t: &Bound<'py, PyAny>,
    solver: Option<&Bound<'py, PyAny>>,
) -> PyResult<Option<Bound<'py, PyAny>>> {
    let Ok(core) = slf.getattr(intern!(py, "_core")) else {
        return Ok(None);
    };
    let Ok(robot) = core.cast::<PyRobot>() else {
        return Ok(None);
    };
    let auto = intern!(py, "auto").as_any();
    let (none, no, yes) = (
        py.None().into_bound(py),
        false.into_bound_py_any(py)?,
        true.into_bound_py_any(py)?,
    );
    robot
        .get()
        .ik_one(py, t, solver.unwrap_or(auto), &none, &no, &yes)
}

/// The general path of [`ik_entry`]: `type(robot)._ik(robot, *args, **kwargs)` with
/// `argv` the positional values (`nargs`) and then the keyword values.
fn general<'py>(
    py: Python<'py>,
    slf: &Bound<'py, PyAny>,
    argv: &[Bound<'py, PyAny>],
    nargs: usize,
    kwnames: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let method = slf.get_type().getattr(intern!(py, "_ik"))?;
    let mut items = Vec::with_capacity(nargs + 1);
    items.push(slf.clone());
    items.extend(argv.iter().take(nargs).cloned());
    let positional = PyTuple::new(py, items)?;
    let kwargs = match kwnames {
        None => None,
        Some(names) => {
            let d = PyDict::new(py);
            for (name, value) in names.try_iter()?.zip(argv.iter().skip(nargs)) {
                d.set_item(name?, value)?;
            }
            Some(d)
        }
    };
    method.call(positional, kwargs.as_ref())
}

/// `_core.ik_entry(cls, text_signature, doc)`: the method descriptor of
/// [`ik_entry`] for the class `cls` (a `sixr.Robot`), named `ik`, with
/// `__text_signature__` from `text_signature` (`"($self, T, ...)"`) and `__doc__`.
/// Made once per class (its method table entry lives for the process).
#[pyfunction]
#[pyo3(name = "ik_entry")]
pub(crate) fn ik_entry_py<'py>(
    cls: &Bound<'py, PyType>,
    text_signature: &Bound<'py, PyString>,
    doc: &Bound<'py, PyString>,
) -> PyResult<Bound<'py, PyAny>> {
    let py = cls.py();
    let text = format!("ik{}\n--\n\n{}", text_signature.to_str()?, doc.to_str()?);
    let doc = CString::new(text)
        .map_err(|_| PyTypeError::new_err("ik_entry: the doc contains a NUL character"))?;
    let def = Box::leak(Box::new(ffi::PyMethodDef {
        ml_name: c"ik".as_ptr(),
        ml_meth: ffi::PyMethodDefPointer {
            PyCFunctionFastWithKeywords: ik_entry,
        },
        ml_flags: ffi::METH_FASTCALL | ffi::METH_KEYWORDS,
        ml_doc: doc.into_raw(),
    }));
    // SAFETY: `def` is a leaked (never freed, never moved) method table entry whose
    // name and doc are NUL-terminated strings that live as long, and whose function
    // has the METH_FASTCALL | METH_KEYWORDS signature its flags declare.
    // `PyDescr_NewMethod` keeps the pointer and a reference to `cls` (a live type),
    // and returns a new reference (or NULL with an exception set).
    #[allow(unsafe_code)]
    unsafe {
        let d = ffi::PyDescr_NewMethod(cls.as_type_ptr(), def);
        Bound::from_owned_ptr_or_err(py, d)
            .map_err(|e| PyRuntimeError::new_err(format!("ik_entry: {e}")))
    }
}
