//! How the binding runs core calls: with the GIL released, in the thread pool the caller
//! asked for (`threads=`), chunk by chunk with a Ctrl-C check between chunks, and
//! without ever letting a panic cross into Python.
//!
//! * [`guarded`] is the last line of defence: a panic of the core (a bug) becomes a
//!   `KinematicsError` ("internal error in …; please report"), a normal exception, not
//!   pyo3's `PanicException` (a `BaseException` that `except Exception` misses).
//! * [`detached`] runs one core call without the GIL, inside
//!   `sixr_core::pool::with_threads`, guarded.
//! * [`attached`] runs a short core call (one pose, one joint vector) on the calling
//!   thread with the GIL kept: releasing and re-taking it costs about 0.2 µs
//!   (measured), as much as half the work of a closed-form IK.
//! * [`chunked`] splits a long batch into runs of rows sized to about
//!   [`CHUNK_SECONDS`] of work each and calls `py.check_signals()` between them, so
//!   Ctrl-C raises `KeyboardInterrupt` within about that long; batches that fit in the
//!   first chunk are one call, as before. Chunks are whole multiples of the kernels'
//!   own chunk sizes, so results are identical to one call.

use crate::errors::{KinematicsError, PyCoreError};
use pyo3::prelude::*;
use sixr_core as core;
use std::ops::Range;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::time::Instant;

/// Wall time one chunk of a long batch should take (seconds): the delay before
/// Ctrl-C is seen, against the cost of one more round trip into Python per chunk
/// (microseconds) and of the pool's tail at the end of each chunk (at most one task).
pub(crate) const CHUNK_SECONDS: f64 = 0.1;

/// The error for a panic of the core in `what`.
fn internal(what: &str) -> PyErr {
    KinematicsError::new_err(format!(
        "internal error in {what} (the Rust core panicked; the message above, if any, \
         says where); please report it with the call that caused it"
    ))
}

/// `f()`, with a panic turned into a `KinematicsError` naming `what`.
pub(crate) fn guarded<T>(what: &str, f: impl FnOnce() -> T) -> PyResult<T> {
    catch_unwind(AssertUnwindSafe(f)).map_err(|_| internal(what))
}

/// Runs the core call `f` with the GIL released, its parallel loops on `threads`
/// threads (`None`: the default pool), guarded against panics; a core error becomes
/// the matching Python exception.
pub(crate) fn detached<T: Send>(
    py: Python<'_>,
    what: &str,
    threads: Option<usize>,
    f: impl FnOnce() -> core::Result<T> + Send,
) -> PyResult<T> {
    let out = py.detach(|| {
        catch_unwind(AssertUnwindSafe(|| {
            core::pool::with_threads(threads, f).and_then(|r| r)
        }))
    });
    match out {
        Ok(r) => r.map_err(|e| PyCoreError(e).into()),
        Err(_) => Err(internal(what)),
    }
}

/// Runs the short core call `f` on the calling thread (no pool: a one-thread scope)
/// with the GIL held, guarded against panics; a core error becomes the matching
/// Python exception. For calls of a few microseconds at most: other Python threads
/// wait meanwhile.
pub(crate) fn attached<T>(what: &str, f: impl FnOnce() -> core::Result<T>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(|| {
        core::pool::with_threads(Some(1), f).and_then(|r| r)
    })) {
        Ok(r) => r.map_err(|e| PyCoreError(e).into()),
        Err(_) => Err(internal(what)),
    }
}

/// Calls `step` on consecutive row ranges covering `0..n` (once, with `0..0`, when
/// `n = 0`), checking for signals between them. The first range has `first` rows;
/// later ones are sized from the time the previous one took to last about
/// [`CHUNK_SECONDS`] (growing at most fourfold per step). Every range but the last
/// is a multiple of `align` rows long and starts at a multiple of it.
pub(crate) fn chunked(
    py: Python<'_>,
    n: usize,
    first: usize,
    align: usize,
    mut step: impl FnMut(Range<usize>) -> PyResult<()>,
) -> PyResult<()> {
    let align = align.max(1);
    let round = |rows: usize| rows.div_ceil(align).max(1) * align;
    let mut len = round(first);
    let mut start = 0;
    loop {
        let stop = n.min(start + len);
        let t0 = Instant::now();
        step(start..stop)?;
        if stop >= n {
            return Ok(());
        }
        py.check_signals()?;
        let took = t0.elapsed().as_secs_f64();
        let rows = (stop - start) as f64;
        let want = if took > 0.0 {
            rows * CHUNK_SECONDS / took
        } else {
            rows * 4.0
        };
        // Rounded down to whole kernel chunks, between one of them and 4× the last.
        let capped = want.min(rows * 4.0).max(align as f64) as usize;
        len = (capped / align).max(1) * align;
        start = stop;
    }
}

/// `s[r]`. The binding's chunk ranges come from lengths it checked, so this never
/// fails; it is here because the binding does not index without a check.
pub(crate) fn rows<T>(s: &[T], r: Range<usize>) -> PyResult<&[T]> {
    let len = s.len();
    s.get(r.clone()).ok_or_else(|| out_of_range(&r, len))
}

/// `&mut s[r]` (see [`rows`]).
pub(crate) fn rows_mut<T>(s: &mut [T], r: Range<usize>) -> PyResult<&mut [T]> {
    let len = s.len();
    s.get_mut(r.clone()).ok_or_else(|| out_of_range(&r, len))
}

fn out_of_range(r: &Range<usize>, len: usize) -> PyErr {
    KinematicsError::new_err(format!(
        "internal error: chunk {}..{} of {len} values; please report",
        r.start, r.end
    ))
}

/// A core error of the rows `offset..` with its row index made absolute.
pub(crate) fn offset_rows(e: core::Error, offset: usize) -> core::Error {
    match e {
        core::Error::NonFinite { what, index } => core::Error::NonFinite {
            what,
            index: index + offset,
        },
        other => other,
    }
}

/// The number of threads a batch call with `threads` (None: the default) runs on
/// right now: as many as asked for, or fewer when the system could not start them
/// (1: the calling thread). Builds that pool if needed.
#[pyfunction]
#[pyo3(signature = (threads=None))]
pub(crate) fn thread_count(py: Python<'_>, threads: Option<usize>) -> PyResult<usize> {
    detached(py, "thread_count", threads, || {
        Ok(core::pool::current_threads())
    })
}

/// Test hook of the panic guards: panics inside the guarded region when `panic` is
/// true (else returns 0), so that the test suite can check a core panic becomes a
/// `KinematicsError`, never a `PanicException` — in [`detached`], or in [`attached`]
/// (the single-call path) when `attached` is true.
#[pyfunction]
#[pyo3(signature = (panic, attached=false))]
pub(crate) fn panic_guard_check(py: Python<'_>, panic: bool, attached: bool) -> PyResult<usize> {
    let f = || {
        if panic {
            panic!("panic_guard_check: the deliberate panic of the test hook");
        }
        Ok(0)
    };
    if attached {
        self::attached("panic_guard_check", f)
    } else {
        detached(py, "panic_guard_check", None, f)
    }
}
